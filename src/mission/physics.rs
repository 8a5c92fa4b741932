//! The Rapier plant built for a mission: the robot at Home with the arm in its carry pose,
//! the test fire's solid parts as obstacles.

use super::{Mission, MissionError};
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
/// loop's [`crate::modelsim::Plant`] interface (see `sim::control_loop`).
pub fn plant(mission: &Mission) -> Result<sim::Plant, MissionError> {
    let home = mission.stage1.chassis_reference(0.0);
    let q = mission.stage1.q_carry;
    let config = plant_config(mission);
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
/// fire's solid parts and the robot's payload.
pub fn plant_config(mission: &Mission) -> PlantConfig {
    PlantConfig {
        control_period_s: mission.scenario.time.control_period_s,
        obstacles: obstacles(mission),
        seed: mission.scenario.seed,
        // The robot's payload (`robot.payload_kg`), the one the controllers model: without it
        // Eq. 7's G overshoots the wrist's gravity by the payload's and drives θ4 to its limit.
        payload_kg: mission.run_config.payload_kg,
        ..mission.scenario.plant.clone()
    }
}
