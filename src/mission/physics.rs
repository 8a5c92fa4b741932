//! The Rapier plant built for a mission: the robot at Home with the arm in its carry pose,
//! the test fire's solid parts as obstacles.

use super::{Mission, MissionError, Observer, Outcome};
use crate::sim::{self, InitialState, Obstacle, PlantConfig};

/// The fire's box-shaped solid parts (crib, stand rails, tray walls) as static boxes.
fn obstacles(mission: &Mission) -> Vec<Obstacle> {
    mission
        .fire
        .colliders()
        .filter_map(|part| {
            let cuboid = part.shape.as_cuboid()?;
            let pose = part.isometry();
            let (_, _, yaw) = pose.rotation.euler_angles();
            let h = cuboid.half_extents;
            let c = pose.translation.vector;
            Some(Obstacle {
                center_m: [c.x, c.y, c.z],
                yaw_rad: yaw,
                half_extents_m: [h.x as f64, h.y as f64, h.z as f64],
            })
        })
        .collect()
}

/// The Rapier plant at Home with the arm in its carry pose. It drives through the control
/// loop's [`crate::control_loop::Plant`] interface (see `sim::control_loop`).
pub fn plant(mission: &Mission) -> Result<sim::Plant, MissionError> {
    let home = mission.home_pose(PlantKind::Physics);
    let q = mission.stage1.q_carry();
    let config = plant_config(mission);
    // A slip model identified on another robot, or outside its friction and payload range,
    // warns once per command (see `sim::slip_record`).
    if let Some(slip) = mission.scenario.slip_model_path(&mission.scenario_path) {
        sim::slip_record::warn_if_stale(&slip, &actuated_model(mission), &config, &q);
    }
    let initial = InitialState {
        chassis_x_m: home.x,
        chassis_y_m: home.y,
        chassis_phi_rad: home.phi,
        q_rad: [q[0], q[1], q[2], q[3]],
    };
    sim::Plant::new(&actuated_model(mission), &config, &initial).map_err(|e| {
        MissionError::Invalid {
            file: mission.scenario_path.clone(),
            message: format!("plant: {e}"),
        }
    })
}

/// The robot as the plant has it: actuators that deliver less than their rating
/// (`faults.effort_scale`).
pub fn actuated_model(mission: &Mission) -> crate::robot::RobotModel {
    let mut model = mission.model.clone();
    let scale = mission.scenario.faults.effort_scale;
    model.limits.tau_max = model.limits.tau_max.map(|t| t * scale);
    model
}

/// The scenario's `[plant]` with what the mission sets: the control period, the seed, the
/// gravity, the fire's solid parts and the robot's payload.
pub fn plant_config(mission: &Mission) -> PlantConfig {
    PlantConfig {
        control_period_s: mission.scenario.time.control_period_s,
        obstacles: obstacles(mission)
            .into_iter()
            .chain(mission.scenario.faults.obstacle)
            .collect(),
        seed: mission.scenario.seed,
        // The controllers' gravity (`gravity_mps2`).
        gravity_mps2: mission.run_config.gravity_mps2,
        // The robot's payload (`robot.payload_kg`), the one the controllers model: without it
        // Eq. 7's G overshoots the wrist's gravity by the payload's and drives θ4 to its limit.
        payload_kg: mission.run_config.payload_kg,
        extinguisher_mass_change_kg: extinguisher_mass_kg(
            mission.scenario.extinguisher.charge_kg.get(),
        ) - extinguisher_mass_kg(URDF_EXTINGUISHER_CHARGE_KG),
        ..mission.scenario.plant.clone()
    }
}

/// The charge of the extinguisher whose mass the URDF's chassis holds (kg): the paper's 6 kg.
pub const URDF_EXTINGUISHER_CHARGE_KG: f64 = 6.0;

/// A charged stored-pressure powder extinguisher's mass (kg) by its charge: 1.5 × charge +
/// 0.5 kg. Chosen from typical datasheets (2 kg units weigh about 3.5 kg, 6 kg about 9.5 kg,
/// 9 kg about 14 kg, 12 kg about 18.5 kg); the mass stays as charged through the run.
pub fn extinguisher_mass_kg(charge_kg: f64) -> f64 {
    1.5 * charge_kg + 0.5
}

/// Which plant the controllers drive.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// The Rapier physics plant: contacts, track slip, joint limits, actuator saturation.
    Physics,
    /// The paper's own equations (Eq. 5 and Eq. 9), integrated with RK4: fast design loops.
    Model,
}

impl PlantKind {
    /// The name the report and the summary give the plant.
    pub fn label(self) -> &'static str {
        match self {
            PlantKind::Physics => "Rapier physics",
            PlantKind::Model => "model-only",
        }
    }
}

/// A mission's plant, built before anything runs (so that a bad `[plant]` is refused first).
pub enum MissionPlant {
    Physics(Box<sim::Plant>),
    Model(Box<crate::modelsim::ModelPlant>),
}

impl MissionPlant {
    pub fn build(mission: &Mission, kind: PlantKind) -> Result<Self, MissionError> {
        Ok(match kind {
            PlantKind::Physics => MissionPlant::Physics(Box::new(plant(mission)?)),
            PlantKind::Model => {
                if mission.scenario.faults.obstacle.is_some() {
                    return Err(MissionError::Invalid {
                        file: mission.scenario_path.clone(),
                        message: "faults.obstacle: the model-only plant has no contacts; \
                                  run it on the Rapier plant (--plant physics)"
                            .into(),
                    });
                }
                MissionPlant::Model(Box::new(mission.model_plant()))
            }
        })
    }

    pub fn kind(&self) -> PlantKind {
        match self {
            MissionPlant::Physics(_) => PlantKind::Physics,
            MissionPlant::Model(_) => PlantKind::Model,
        }
    }

    /// Runs the mission on this plant with the controllers set up for it.
    pub fn run(&mut self, mission: &Mission, observer: &mut dyn Observer) -> Outcome {
        match self {
            MissionPlant::Physics(plant) => {
                mission.run(plant.as_mut(), &mission.physics_run_config, observer)
            }
            MissionPlant::Model(plant) => {
                mission.run(plant.as_mut(), &mission.run_config, observer)
            }
        }
    }
}
