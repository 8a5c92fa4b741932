//! The mission of Figs. 4–9: parameters → Home → Stage I (trajectory II with trajectory I on
//! each edge, the top spray at K5) → Stage II (thermal camera, Algorithm I.1 and I.2) → End,
//! then the verdict. The agent running out ends the test.
//!
//! [`Mission::prepare`] reads the scenario (checked by [`Scenario::validate`]) and the URDF,
//! builds the test fire and checks Stage I's reach/limits/torques and the top spray's aim,
//! failing with a message that names what is wrong; [`Mission::run`] then drives any
//! [`Plant`] (the [`runner`]) and returns the [`Outcome`]; a failed mission is a verdict, not
//! an error. Observers ([`observer`]) watch the run; the [`extinguisher`] keeps the valve
//! and the agent.

pub mod aim;
pub mod extinguisher;
pub mod faults;
pub mod look;
pub mod observer;
pub mod outcome;
pub mod physics;
mod runner;
pub mod stage2;
pub mod timeline;

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3, Vector4};

use crate::control_loop::{LoopConfig, Plant};
use crate::fire::{AgentEffect, FireModel, TestFire};
use crate::modelsim::{DisturbanceSignal, ModelPlant};
use crate::plan::{AttackPlan, ChassisMotion, Cone, Pace, PlanKind, Stage1Config, Stage1Plan};
use crate::robot::RobotModel;
use crate::scenario::{Scenario, ScenarioError, ValidParts, ValidScenario, ValveMode};
use aim::aim_at;
pub use observer::{Observer, Quiet, StepView};
pub use outcome::{Ending, Outcome, SurfaceTally};
use runner::Runner;
use timeline::{AimedSpray, Stage};

/// Why a mission cannot start. These are input errors (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    #[error("{file}: {source}")]
    Fire {
        file: PathBuf,
        #[source]
        source: crate::fire::FireError,
    },
    #[error("{file}: the robot cannot do Stage I on this fire: {source}")]
    Plan {
        file: PathBuf,
        #[source]
        source: crate::plan::PlanError,
    },
    #[error("{file}: {message}")]
    Invalid { file: PathBuf, message: String },
}

/// How far at a time the chassis' stop after K5 is moved on along side 1 looking for a place
/// the top spray can reach the fire's middle from (m).
const TOP_SPRAY_RUN_ON_STEP_M: f64 = 0.1;

/// A scenario made ready to run: the robot, the fire, Stage I's plan and the top spray.
pub struct Mission {
    pub scenario: Scenario,
    pub scenario_path: PathBuf,
    pub model: RobotModel,
    pub fire: TestFire,
    pub fire_model: FireModel,
    pub agent_effect: AgentEffect,
    /// The powder and its file, for `agent = "powder"`.
    pub powder: Option<crate::scenario::PowderInUse>,
    /// Stage I: a lap around a crib, or sweeps over a tray from a station beside it.
    pub stage1: AttackPlan,
    /// The spray from the top at K5 after a lap; none after a tray's sweeps (they cover the
    /// whole surface, and a jet aimed down into the middle of a pool would plunge into it).
    pub top_spray: Option<AimedSpray>,
    pub run_config: LoopConfig,
    /// The same for the Rapier plant (with the chassis' skid factor).
    pub physics_run_config: LoopConfig,
    /// Agent mass flow while the valve is open (charge / discharge time).
    pub flow_kg_s: f64,
    /// What this run drew of the scenario's `[variation]`.
    pub draw: crate::scenario::Draw,
}

/// The top spray's blend into its aim after K5: from the carry pose in the paper's plan; none
/// in the plans for time, whose last return ends in the aim.
fn top_spray_blend_s(plan: PlanKind, sp: &crate::scenario::SprayConfig) -> f64 {
    match plan {
        PlanKind::Paper => sp.blend_s.get(),
        PlanKind::Fast | PlanKind::Horseshoe => 0.0,
    }
}

/// How long the top spray after a lap keeps the valve open past the last K: its blend and
/// the spray itself.
fn top_spray_segment_s(scenario: &Scenario) -> f64 {
    let sp = &scenario.spray;
    top_spray_blend_s(scenario.stage1.plan, sp) + sp.top_spray_s.get()
}

fn invalid(file: &Path, message: impl Into<String>) -> MissionError {
    MissionError::Invalid {
        file: file.to_path_buf(),
        message: message.into(),
    }
}

/// A mission's error placed at the line and column of what it is about in the scenario text
/// (see [`Scenario::locate_message`]): the test fire, the plan, the top spray's aim.
/// Unchanged when the message names nothing the text holds.
fn at_key(e: MissionError, text: &str) -> MissionError {
    let file = match &e {
        MissionError::Invalid { file, .. }
        | MissionError::Fire { file, .. }
        | MissionError::Plan { file, .. } => file.clone(),
        MissionError::Scenario(_) | MissionError::Robot(_) => return e,
    };
    let whole = e.to_string();
    let message = whole
        .strip_prefix(&format!("{}: ", file.display()))
        .unwrap_or(&whole);
    match Scenario::locate_message(&file, text, message) {
        Some(located) => MissionError::Scenario(located),
        None => e,
    }
}

impl Mission {
    /// Loads and checks everything; no simulation runs here.
    pub fn prepare(scenario_path: &Path) -> Result<Self, MissionError> {
        let mut scenario = Scenario::load(scenario_path)?;
        let model = RobotModel::load(scenario.urdf_path(scenario_path))?;
        // After the URDF, so that a broken robot is named first; the file was read above.
        let bytes = std::fs::read(scenario_path).map_err(|source| ScenarioError::Io {
            file: scenario_path.to_path_buf(),
            source,
        })?;
        let text = crate::scenario::decode(scenario_path, &bytes)?;
        scenario.load_slip_model(scenario_path, text)?;
        let scenario = scenario
            .validate(scenario_path)
            .map_err(|e| e.located(text))?;
        Self::from_parts(scenario, scenario_path, model).map_err(|e| at_key(e, text))
    }

    /// Builds the test fire and plans Stage I and the top spray for a checked scenario and a
    /// loaded robot, without touching the file system; `file` names the scenario in errors.
    pub fn from_parts(
        scenario: ValidScenario,
        file: &Path,
        model: RobotModel,
    ) -> Result<Self, MissionError> {
        let ValidParts {
            scenario,
            draw,
            fire_model,
            agent_effect,
            powder,
            run_config,
            physics_run_config,
        } = scenario.into_parts();
        let fire = TestFire::new(scenario.fire.class, *scenario.fire.rating.get_ref()).map_err(
            |source| MissionError::Fire {
                file: file.to_path_buf(),
                source,
            },
        )?;
        let sp = &scenario.spray;
        let defaults = Stage1Config::default();
        // `chassis.path.speed_mps` and `arm.pass.speed_mps`, if set, agree with the speeds
        // used here (`Scenario::parse`, `SAME_SETTING`).
        let mut chassis_path = scenario.chassis.path;
        chassis_path.speed_mps = scenario.chassis.speed_mps.get();
        let mut pass = scenario.arm.pass;
        pass.speed_mps = scenario.arm.nozzle_speed_mps.get();
        // Paced: the charge lasts from the first pass to the end of the top spray.
        let discharge_s = scenario.extinguisher.discharge_time_s.get();
        let top_spray_s = top_spray_segment_s(&scenario);
        let paced_valve_s = match scenario.stage1.pace {
            Pace::Fixed => None,
            Pace::Discharge if scenario.extinguisher.valve != ValveMode::Continuous => {
                return Err(invalid(
                    file,
                    "stage1.pace = \"discharge\" paces a continuous valve (extinguisher.valve = \
                     \"continuous\"): an on-target valve's agent lasts the passes, not the lap",
                ))
            }
            Pace::Discharge if discharge_s > top_spray_s => Some(discharge_s - top_spray_s),
            Pace::Discharge => {
                return Err(invalid(
                    file,
                    format!(
                        "stage1.pace = \"discharge\": the {discharge_s} s discharge \
                         (extinguisher.discharge_time_s) leaves no time for a lap before the \
                         top spray ({top_spray_s} s with its blend)"
                    ),
                ))
            }
        };
        let stage_config = Stage1Config {
            chassis: chassis_path,
            pass,
            layout: scenario.stage1,
            payload_kg: scenario.robot.payload_kg.get(),
            gravity_mps2: scenario.gravity_mps2,
            paced_valve_s,
            ..defaults
        };
        let plan_err = |source| MissionError::Plan {
            file: file.to_path_buf(),
            source,
        };
        let cone = Cone {
            half_angle_rad: sp.half_angle_deg.to_radians(),
            range_m: sp.range_m.get(),
        };
        let (stage1, top_spray) = match AttackPlan::for_fire(
            &model,
            &fire,
            &stage_config,
            &cone,
            scenario.extinguisher.discharge_time_s.get(),
        )
        .map_err(plan_err)?
        {
            AttackPlan::Lap(lap) => {
                let (lap, top) = Self::top_spray(&model, &fire, lap, sp, file)?;
                (AttackPlan::Lap(lap), Some(top))
            }
            tray => (tray, None),
        };
        let flow_kg_s =
            scenario.extinguisher.charge_kg.get() / scenario.extinguisher.discharge_time_s.get();
        Ok(Self {
            scenario_path: file.to_path_buf(),
            model,
            fire,
            fire_model,
            agent_effect,
            powder,
            stage1,
            top_spray,
            run_config,
            physics_run_config,
            flow_kg_s,
            scenario,
            draw,
        })
    }

    /// The top spray at K5 after a lap: aimed at the middle of the fire's top from where the
    /// lap stops, the lap run on along side 1 where that is too far. Returns the lap as run.
    fn top_spray(
        model: &RobotModel,
        fire: &TestFire,
        lap: Stage1Plan,
        sp: &crate::scenario::SprayConfig,
        file: &Path,
    ) -> Result<(Stage1Plan, AimedSpray), MissionError> {
        // The top spray aims at the middle of the fire's top from where Stage I stops, a
        // ramp's length after K5. On a long crib that may be too far from the middle for the
        // arm: the chassis then runs on along side 1 (towards the middle) until it can.
        let centre_top = Point3::new(0.0, 0.0, fire.top_z());
        let max_miss = sp.aim_distance_m.get() * sp.half_angle_deg.to_radians().tan();
        let aim_from = |plan: &Stage1Plan| {
            let end = plan.chassis_reference(plan.duration());
            aim_at(
                model,
                &ChassisMotion::from(&end),
                &centre_top,
                sp.aim_distance_m.get(),
                max_miss,
            )
            .map(|aim| (end, aim))
        };
        let side1 = &lap.chassis.path.sides[0];
        let run_on_max = side1.s_end - side1.s_start;
        let steps = (run_on_max / TOP_SPRAY_RUN_ON_STEP_M).ceil() as usize;
        let found = (0..=steps).find_map(|k| {
            let plan = lap.running_on(k as f64 * TOP_SPRAY_RUN_ON_STEP_M);
            aim_from(&plan).map(|found| (plan, found))
        });
        let Some((stage1, (end, top))) = found else {
            let end = lap.chassis_reference(lap.duration());
            return Err(invalid(
                file,
                format!(
                    "the top spray at K5 cannot reach the top of the {} fire from ({:.2}, {:.2}) m, \
                     nor from further along side 1: the nozzle cannot be aimed within {:.2} m of its centre",
                    fire.label(),
                    end.x,
                    end.y,
                    max_miss
                ),
            ));
        };
        // The fast plan begins the top spray during the last edge: its last return ends in
        // the aim (at K5), and the valve opens there.
        let blend_s = top_spray_blend_s(stage1.config.layout.plan, sp);
        let (stage1, q_from) = match stage1.config.layout.plan {
            PlanKind::Paper => {
                let q_carry = stage1.q_carry;
                (stage1, q_carry)
            }
            PlanKind::Fast | PlanKind::Horseshoe => {
                let plan =
                    stage1
                        .finishing_at(model, top.q)
                        .map_err(|source| MissionError::Plan {
                            file: file.to_path_buf(),
                            source,
                        })?;
                (plan, top.q)
            }
        };
        let top = AimedSpray::new(
            Stage::TopSpray,
            end,
            centre_top,
            q_from,
            top.q,
            blend_s,
            sp.top_spray_s.get(),
        )
        .arriving(stage1.chassis.clone(), stage1.k[4].t)
        .without_return();
        Ok((stage1, top))
    }

    /// Where the chassis is put down at Home, at rest: its reference there, off it by the
    /// scenario's start-up error and the placement this run drew around it (along and across
    /// the reference's heading, and in heading).
    pub fn home_pose(&self, plant: physics::PlantKind) -> crate::control::ChassisState {
        let home = self.stage1.chassis_reference(0.0);
        let [along, across, heading_deg] = self.startup_error(plant).as_array();
        let (s, c) = home.phi.sin_cos();
        crate::control::ChassisState {
            x: home.x + along * c - across * s,
            y: home.y + along * s + across * c,
            phi: home.phi + heading_deg.to_radians(),
            v: 0.0,
            w: 0.0,
        }
    }

    /// The error the chassis is put down with at Home on `plant` ([`Self::home_pose`] against
    /// the reference): the scenario's start-up error plus this run's drawn placement. Without
    /// a `[chassis.startup_error]` table, the default before a lap on the Rapier plant; none
    /// at a tray's station (Home is the station, and the chassis does not drive to correct
    /// it) and none on the model-only plant, whose equations have no drive limits: from 50 mm
    /// at rest they back the chassis up at 1.6 m/s within 45 ms (35 m/s², the tipping margin
    /// −1.4 m), an artefact of the model, not a figure of the controller.
    pub fn startup_error(&self, plant: physics::PlantKind) -> crate::scenario::StartupError {
        use crate::scenario::StartupError;
        let startup = match self.scenario.chassis.startup_error {
            Some(e) => e,
            None if self.stage1.drives_through_k() && plant == physics::PlantKind::Physics => {
                StartupError::default()
            }
            None => StartupError::NONE,
        }
        .as_array();
        let drawn = self.draw.placement.unwrap_or([0.0; 3]);
        let [along_m, across_m, heading_deg] = std::array::from_fn(|i| startup[i] + drawn[i]);
        crate::scenario::StartupError {
            along_m,
            across_m,
            heading_deg,
        }
    }

    /// The model-only plant (Eq. 5 + Eq. 9) at Home with the arm in its carry pose.
    pub fn model_plant(&self) -> ModelPlant {
        ModelPlant::new(
            crate::control_loop::dynamics(&self.model, &self.run_config),
            self.home_pose(physics::PlantKind::Model),
            self.stage1.q_carry(),
            Vector4::zeros(),
            DisturbanceSignal::new(
                &self.scenario.disturbances,
                self.scenario.seed,
                self.scenario.time.max_sim_s.get() + 1.0,
            ),
            Some(
                self.model
                    .limits
                    .tau_max
                    .map(|t| t * self.scenario.faults.effort_scale),
            ),
            1,
        )
    }

    /// The arm's pose as Stage I ends: aimed at the top after a lap, as the last sweep left
    /// it over a tray.
    pub fn stage1_end_pose(&self) -> Vector4<f64> {
        match (&self.top_spray, &self.stage1) {
            (Some(top), _) => top.q_aim,
            (None, AttackPlan::Tray(tray)) => tray.q_end(),
            (None, plan) => plan.q_carry(),
        }
    }

    /// The thermal camera's pose in the world for a chassis at (x, y, φ).
    pub fn camera_pose(&self, chassis: &ChassisMotion) -> Option<Isometry3<f64>> {
        let mount = self.model.camera_mount?;
        let chassis_pose = Isometry3::from_parts(
            Translation3::new(chassis.x, chassis.y, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), chassis.phi),
        );
        Some(chassis_pose * mount)
    }

    /// Stage II's candidate look stations after the first look from arc length `s_first`
    /// (see [`look::LookStations`]): none after a lap.
    pub fn look_stations(&self, s_first: f64) -> look::LookStations {
        look::LookStations::new(
            &self.stage1,
            &self.fire,
            &self.scenario.camera,
            |c| self.camera_pose(c),
            s_first,
        )
    }

    /// Runs the whole mission on `plant` (which must start at Home) with the controllers set
    /// up by `config` ([`Self::run_config`] or [`Self::physics_run_config`]).
    pub fn run<P: Plant>(
        &self,
        plant: &mut P,
        config: &LoopConfig,
        observer: &mut dyn Observer,
    ) -> Outcome {
        Runner::new(self, plant, config, observer).run()
    }
}
