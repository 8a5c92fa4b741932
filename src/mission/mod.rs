//! The mission of Figs. 4–9: parameters → Home → Stage I (trajectory II with trajectory I on
//! each edge, the top spray at K5) → Stage II (thermal camera, Algorithm I.1 and I.2) → End,
//! then the verdict. The agent running out ends the test.
//!
//! [`Mission::prepare`] does every check that can be done before simulating (scenario, URDF,
//! test fire, Stage I's reach/limit/torque check, the top spray's aim) and fails with a
//! message that names what is wrong; [`Mission::run`] then drives any [`Plant`] and returns
//! the [`Outcome`]; a failed mission is a verdict, not an error.

pub mod aim;
pub mod faults;
pub mod physics;
pub mod stage2;
pub mod timeline;

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3, Vector4};

use crate::control_loop::{
    ControlMetrics, Controllers, Lookahead, LoopConfig, Plant, RunLog, Sample, Sensed,
};
use crate::fire::{
    detect_flames, detect_flames_in_frames, AgentEffect, FireField, FireModel, Flame, Spray,
    TestFire, ThermalCamera, ThermalImage,
};
use crate::modelsim::{DisturbanceSignal, ModelPlant};
use crate::plan::{
    AttackPlan, ChassisMotion, ChassisReference, Cone, PlanKind, Stage1Config, Stage1Plan,
};
use crate::robot::RobotModel;
use crate::scenario::{Scenario, ScenarioError, ValveMode};
use aim::{aim_at, nozzle_world};
use stage2::{plan_stops, SprayStop};
use timeline::{AimedSpray, Drive, Hold, Segment, Stage};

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

/// How the mission ended, before the verdict's hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// Every segment ran.
    Completed,
    AgentExhausted,
    TimeLimit,
    Diverged,
}

/// Watches a run; never steers it. The recorder and the progress bar implement it.
pub trait Observer {
    fn stage(&mut self, _t: f64, _stage: Stage, _message: &str) {}
    fn step(&mut self, _step: &StepView) {}
    fn camera(&mut self, _t: f64, _image: &ThermalImage, _flames: &[Flame]) {}
    /// Algorithm I.1's spray positions C_i, once planned.
    fn stops(&mut self, _t: f64, _stops: &[SprayStop]) {}
}

/// No observer.
pub struct Quiet;
impl Observer for Quiet {}

/// What an observer sees of one control period.
pub struct StepView<'a> {
    pub t: f64,
    /// The plant, for what an observer draws of it ([`Plant::bodies`]).
    pub plant: &'a dyn Plant,
    pub stage: Stage,
    pub sample: &'a Sample,
    pub sensed: &'a Sensed,
    pub spray: Option<&'a Spray>,
    pub field: &'a FireField,
    pub fire: &'a TestFire,
    pub agent_remaining_kg: f64,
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
}

/// Everything a finished run measured.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub ending: Ending,
    pub ended_at_s: f64,
    pub stage1_metrics: ControlMetrics,
    /// Global times at which K1 and K5 were passed by the reference, and the end.
    pub t_k1: f64,
    pub t_k5: f64,
    pub t_end: f64,
    /// Time of the last control step of the Stage I plan (its metrics cover [0, this]).
    pub stage1_end_s: f64,
    pub agent_used_kg: f64,
    pub valve_open_s: f64,
    pub cells: usize,
    pub flames_initial: usize,
    pub flames_detected_stage2: usize,
    /// Hot spots the Stage II look's first frame shows by temperature alone (flames and
    /// glowing char); `flames_detected_stage2` are those that flicker.
    pub hot_spots_stage2: usize,
    /// Flame clusters still burning at the end (truth, not the camera).
    pub flames_remaining: usize,
    pub burning_cells_end: usize,
    /// Burning cells per surface after Stage I (with the top spray) and at the end.
    pub surfaces: Vec<SurfaceTally>,
    pub stops: Vec<SprayStop>,
    pub unreachable_flames: usize,
    pub hold_s: f64,
    pub hold_shortened: bool,
    pub reignited_at_s: Option<f64>,
    pub steps: u64,
    pub sim_s: f64,
    pub ledger: crate::fire::AgentLedger,
    pub samples: Vec<Sample>,
}

/// One burning surface's cells: how many, and how many still burn after Stage I and at the end.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct SurfaceTally {
    pub surface: &'static str,
    pub cells: usize,
    pub burning_after_stage1: usize,
    pub burning_end: usize,
}

/// Counts cells and burning cells per surface, in the fire's surface order.
fn count_by_surface(fire: &TestFire, field: &FireField) -> Vec<(&'static str, usize, usize)> {
    let mut tally: Vec<(&'static str, usize, usize)> = Vec::new();
    for (i, cell) in fire.cells().iter().enumerate() {
        let name = cell.surface.name();
        let burning = usize::from(field.cell(i).phase.is_burning());
        match tally.iter_mut().find(|t| t.0 == name) {
            Some(t) => {
                t.1 += 1;
                t.2 += burning;
            }
            None => tally.push((name, 1, burning)),
        }
    }
    tally
}

/// `gravity_mps2` (m/s²): from the Moon's 1.6 to beyond Jupiter's 24.8; the tracks need
/// weight to grip, so 0 is not a test ground.
pub const GRAVITY_MPS2: (f64, f64) = (1.0, 30.0);
/// Upper bound of `time.max_sim_s` (s).
pub const MAX_SIM_S: f64 = 3600.0;

/// `time.control_period_s` (s): 0.1 ms to 10 ms. With `MAX_SIM_S` this bounds a run at
/// 3.6·10⁷ control steps.
pub const CONTROL_PERIOD_S: (f64, f64) = (1e-4, 0.01);
/// `time.fire_period_s` (s): a whole multiple of the control period, at most 1 s.
pub const MAX_FIRE_PERIOD_S: f64 = 1.0;
/// `time.hold_s` (s): as the fire model's own hold.
pub use crate::fire::HOLD_S;
/// `record.rate_3d_hz` (Hz).
pub const RATE_3D_HZ: (f64, f64) = (0.1, 1000.0);
/// `record.thermal_hz` (Hz; 0: frames at the looks only).
pub const THERMAL_HZ: (f64, f64) = (0.0, 100.0);
/// `record.plot_every` (control steps).
pub const PLOT_EVERY: (u32, u32) = (1, 10_000);
/// `disturbances.knot_s` (s): the disturbance signal holds `max_sim_s / knot_s` knots.
pub const KNOT_S: (f64, f64) = (1e-3, 10.0);

fn invalid(file: &Path, message: impl Into<String>) -> MissionError {
    MissionError::Invalid {
        file: file.to_path_buf(),
        message: message.into(),
    }
}

/// A number as a person reads it: `1e-9`, `1e300`, `0.001`.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `KEY: v is outside [lo, hi] UNIT` unless `lo ≤ v ≤ hi` (NaN is outside).
fn in_range(
    file: &Path,
    key: &str,
    v: f64,
    (lo, hi): (f64, f64),
    unit: &str,
) -> Result<(), MissionError> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(
            file,
            format!(
                "{key}: {} is outside the range [{}, {}] {unit}",
                num(v),
                num(lo),
                num(hi)
            ),
        ))
    }
}

/// A post-parse error placed at the line and column of what it is about in the scenario
/// text (see [`Scenario::locate_message`]): the checks of `[time]`, `[plant]`, `[fire]`,
/// `[camera]`, `[agent]`, the gains, the faults, the plan. Unchanged when the message names
/// nothing the text holds.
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
        Self::from_parts(scenario, scenario_path, model).map_err(|e| at_key(e, text))
    }

    /// Checks a parsed scenario against a loaded robot, without touching the file system;
    /// `file` names the scenario in errors.
    pub fn from_parts(
        scenario: Scenario,
        file: &Path,
        model: RobotModel,
    ) -> Result<Self, MissionError> {
        let fire_err = |source| MissionError::Fire {
            file: file.to_path_buf(),
            source,
        };
        let class = scenario.fire.class;
        let fire = TestFire::new(class, *scenario.fire.rating.get_ref()).map_err(fire_err)?;
        let fire_model = FireModel::resolve(class, &scenario.fire.model).map_err(fire_err)?;
        let agent_effect =
            AgentEffect::resolve(scenario.extinguisher.agent, class, &scenario.agent)
                .map_err(fire_err)?;
        scenario.camera.validate().map_err(fire_err)?;
        // Checked whichever plant runs, so that a bad `[plant]` table is refused every time.
        scenario.plant.validate().map_err(|e| match e {
            crate::sim::SimError::Config { field, problem } => {
                invalid(file, format!("plant.{field}: {problem}"))
            }
            other => invalid(file, format!("plant: {other}")),
        })?;
        in_range(
            file,
            "gravity_mps2",
            scenario.gravity_mps2,
            GRAVITY_MPS2,
            "m/s²",
        )?;
        let t = &scenario.time;
        in_range(
            file,
            "time.control_period_s",
            t.control_period_s,
            CONTROL_PERIOD_S,
            "s",
        )?;
        let ratio = t.fire_period_s / t.control_period_s;
        if !(ratio >= 1.0
            && (ratio - ratio.round()).abs() < 1e-9
            && t.fire_period_s <= MAX_FIRE_PERIOD_S)
        {
            return Err(invalid(
                file,
                format!(
                    "time.fire_period_s: {} must be a whole multiple (≥ 1) of time.control_period_s, at most {MAX_FIRE_PERIOD_S} s",
                    num(t.fire_period_s)
                ),
            ));
        }
        // An hour is far beyond any extinguisher's discharge; the bound keeps the buffers
        // sized by it (the disturbance signal) finite.
        if !(t.max_sim_s > 0.0 && t.max_sim_s <= MAX_SIM_S) {
            return Err(invalid(
                file,
                format!("time.max_sim_s: must be in (0, {MAX_SIM_S}] s"),
            ));
        }
        if let Some(hold) = t.hold_s {
            in_range(file, "time.hold_s", hold, HOLD_S, "s")?;
        }
        let rec = &scenario.record;
        in_range(file, "record.rate_3d_hz", rec.rate_3d_hz, RATE_3D_HZ, "Hz")?;
        in_range(file, "record.thermal_hz", rec.thermal_hz, THERMAL_HZ, "Hz")?;
        if !(PLOT_EVERY.0..=PLOT_EVERY.1).contains(&rec.plot_every) {
            return Err(invalid(
                file,
                format!(
                    "record.plot_every: {} is outside the range [{}, {}] control steps",
                    rec.plot_every, PLOT_EVERY.0, PLOT_EVERY.1
                ),
            ));
        }
        in_range(
            file,
            "disturbances.knot_s",
            scenario.disturbances.knot_s,
            KNOT_S,
            "s",
        )?;
        let sp = &scenario.spray;
        if !(sp.half_angle_deg > 0.0 && sp.half_angle_deg < 90.0) {
            return Err(invalid(file, "spray.half_angle_deg: must be in (0, 90)"));
        }
        for (key, v) in [
            ("spray.range_m", sp.range_m),
            ("spray.aim_distance_m", sp.aim_distance_m),
            ("spray.blend_s", sp.blend_s),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(file, format!("{key}: must be a finite number > 0")));
            }
        }
        if !(sp.top_spray_s >= 0.0 && sp.top_spray_s.is_finite()) {
            return Err(invalid(
                file,
                "spray.top_spray_s: must be a finite time ≥ 0 s",
            ));
        }
        if !(scenario.stage2.dwell_s >= 0.0 && scenario.stage2.dwell_s.is_finite()) {
            return Err(invalid(file, "stage2.dwell_s: must be a finite time ≥ 0 s"));
        }
        let det = &scenario.stage2.detection;
        if !(1..=20).contains(&det.frames) {
            return Err(invalid(file, "stage2.detect.frames: must be in 1..=20"));
        }
        if !(det.frame_interval_s >= t.control_period_s && det.frame_interval_s <= 1.0) {
            return Err(invalid(
                file,
                "stage2.detect.frame_interval_s: must be in [time.control_period_s, 1] s",
            ));
        }
        if !(det.min_flicker_k >= 0.0 && det.min_flicker_k.is_finite()) {
            return Err(invalid(
                file,
                "stage2.detect.min_flicker_k: must be a finite temperature span ≥ 0 K",
            ));
        }
        if !(det.threshold_k.is_finite() && det.threshold_k > 0.0) {
            return Err(invalid(
                file,
                "stage2.detect.threshold_k: must be a finite temperature > 0 K",
            ));
        }
        let defaults = Stage1Config::default();
        // `chassis.path.speed_mps` and `arm.pass.speed_mps`, if set, agree with the speeds
        // used here (`Scenario::parse`, `SAME_SETTING`).
        let payload_kg = scenario.robot.payload_kg.0;
        let mut chassis_path = scenario.chassis.path;
        chassis_path.speed_mps = scenario.chassis.speed_mps.0;
        let mut pass = scenario.arm.pass;
        pass.speed_mps = scenario.arm.nozzle_speed_mps.0;
        let stage_config = Stage1Config {
            chassis: chassis_path,
            pass,
            layout: scenario.stage1,
            payload_kg,
            gravity_mps2: scenario.gravity_mps2,
            ..defaults
        };
        let plan_err = |source| MissionError::Plan {
            file: file.to_path_buf(),
            source,
        };
        let cone = Cone {
            half_angle_rad: sp.half_angle_deg.to_radians(),
            range_m: sp.range_m,
        };
        let (stage1, top_spray) = match AttackPlan::for_fire(
            &model,
            &fire,
            &stage_config,
            &cone,
            scenario.extinguisher.discharge_time_s.0,
        )
        .map_err(plan_err)?
        {
            AttackPlan::Lap(lap) => {
                let (lap, top) = Self::top_spray(&model, &fire, lap, sp, file)?;
                (AttackPlan::Lap(lap), Some(top))
            }
            tray => (tray, None),
        };
        let run_config = LoopConfig {
            control_period_s: t.control_period_s,
            arm_smc: scenario.arm.smc,
            chassis_smc: scenario.chassis.smc,
            payload_kg,
            gravity_mps2: scenario.gravity_mps2,
            ..LoopConfig::default()
        };
        // The slip model belongs to the tracked chassis; the model-only plant (Eq. 9) has no
        // slip and gets its accelerations directly.
        // The Rapier plant's chassis has its own gains, and the twist loop ramps the tracks
        // at the plant's drive limit.
        let mut physics_run_config = LoopConfig {
            slip: scenario.robot.slip,
            chassis_smc: scenario.chassis.physics_smc,
            twist_loop: scenario.chassis.twist_loop,
            ..run_config
        };
        physics_run_config.twist_loop.track_accel_mps2 = scenario.plant.track_max_accel_mps2;
        scenario
            .faults
            .check()
            .map_err(|message| invalid(file, message))?;
        scenario
            .disturbances
            .validate()
            .map_err(|e| invalid(file, e.in_section("disturbances").to_string()))?;
        // Each gain table named where it sits in the scenario.
        let control = |checked: Result<(), crate::control::ControlError>, section: &str| {
            checked.map_err(|e| invalid(file, e.in_section(section).to_string()))
        };
        control(scenario.arm.smc.validate(), "arm.smc")?;
        for (gains, section) in [
            (&scenario.chassis.smc, "chassis.smc"),
            (&scenario.chassis.physics_smc, "chassis.physics_smc"),
        ] {
            control(gains.validate(), section)?;
            // Eq. 11 against the bounds the model-only plant injects.
            control(
                gains.check_disturbance_bound(scenario.disturbances.chassis_max),
                section,
            )?;
        }
        control(
            physics_run_config.twist_loop.validate(),
            "chassis.twist_loop",
        )?;
        if let Some(slip) = &scenario.robot.slip {
            control(slip.validate("slip_model"), "chassis")?;
        }
        // What is left to check is the loop's own (period, payload, gravity), from the
        // scenario's checked values.
        for config in [&run_config, &physics_run_config] {
            config
                .validate()
                .map_err(|e| invalid(file, e.to_string()))?;
        }
        let flow_kg_s =
            scenario.extinguisher.charge_kg.0 / scenario.extinguisher.discharge_time_s.0;
        Ok(Self {
            scenario_path: file.to_path_buf(),
            model,
            fire,
            fire_model,
            agent_effect,
            stage1,
            top_spray,
            run_config,
            physics_run_config,
            flow_kg_s,
            scenario,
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
        let max_miss = sp.aim_distance_m * sp.half_angle_deg.to_radians().tan();
        let aim_from = |plan: &Stage1Plan| {
            let end = plan.chassis_reference(plan.duration());
            aim_at(
                model,
                &ChassisMotion::from(&end),
                &centre_top,
                sp.aim_distance_m,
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
        let (stage1, q_from, blend_s) = match stage1.config.layout.plan {
            PlanKind::Paper => {
                let q_carry = stage1.q_carry;
                (stage1, q_carry, sp.blend_s)
            }
            PlanKind::Fast => {
                let plan =
                    stage1
                        .finishing_at(model, top.q)
                        .map_err(|source| MissionError::Plan {
                            file: file.to_path_buf(),
                            source,
                        })?;
                (plan, top.q, 0.0)
            }
        };
        let top = AimedSpray::new(
            Stage::TopSpray,
            end,
            centre_top,
            q_from,
            top.q,
            blend_s,
            sp.top_spray_s,
        )
        .arriving(stage1.chassis.clone(), stage1.k[4].t)
        .without_return();
        Ok((stage1, top))
    }

    /// The model-only plant (Eq. 5 + Eq. 9) at Home with the arm in its carry pose.
    pub fn model_plant(&self) -> ModelPlant {
        let start = self.stage1.chassis_reference(0.0);
        ModelPlant::new(
            crate::control_loop::dynamics(&self.model, &self.run_config),
            crate::control::ChassisState {
                x: start.x,
                y: start.y,
                phi: start.phi,
                v: 0.0,
                w: 0.0,
            },
            self.stage1.q_carry(),
            Vector4::zeros(),
            DisturbanceSignal::new(
                &self.scenario.disturbances,
                self.scenario.seed,
                self.scenario.time.max_sim_s + 1.0,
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

/// The mutable state of one run.
struct Runner<'a, P: Plant> {
    m: &'a Mission,
    plant: &'a mut P,
    observer: &'a mut dyn Observer,
    controllers: Controllers,
    field: FireField,
    camera: ThermalCamera,
    dt: f64,
    fire_every: u64,
    steps: u64,
    t: f64,
    agent_used_kg: f64,
    valve_open_s: f64,
    /// Valve-open time accumulated since the last fire update, and the spray then.
    pending_open_s: f64,
    pending_spray: Option<Spray>,
    valve_requested_since: Option<f64>,
    /// The first request to open has come (the valve then stays open in continuous mode).
    valve_started: bool,
    samples: Vec<Sample>,
    ending: Option<Ending>,
    last_reference: ChassisReference,
    /// The configuration the controllers were set up with (logged with the samples).
    config: LoopConfig,
    sensors: faults::FaultySensors,
}

impl<'a, P: Plant> Runner<'a, P> {
    fn new(
        m: &'a Mission,
        plant: &'a mut P,
        config: &LoopConfig,
        observer: &'a mut dyn Observer,
    ) -> Self {
        let dt = m.scenario.time.control_period_s;
        let start = plant.sense();
        let controllers = Controllers::new(&m.model, config, &start)
            .expect("the run configuration was validated in prepare");
        let field = FireField::new(&m.fire, m.fire_model.clone(), m.agent_effect.clone())
            .expect("the calibrations were validated in prepare");
        let camera = ThermalCamera::new(m.scenario.camera.clone(), m.scenario.seed)
            .expect("the camera was validated in prepare");
        Self {
            m,
            plant,
            observer,
            controllers,
            field,
            camera,
            dt,
            fire_every: (m.scenario.time.fire_period_s / dt).round() as u64,
            steps: 0,
            t: 0.0,
            agent_used_kg: 0.0,
            valve_open_s: 0.0,
            pending_open_s: 0.0,
            pending_spray: None,
            valve_requested_since: None,
            valve_started: false,
            samples: Vec::new(),
            ending: None,
            last_reference: m.stage1.chassis_reference(0.0),
            config: *config,
            sensors: faults::FaultySensors::new(&m.scenario.faults, m.scenario.seed),
        }
    }

    fn charge(&self) -> f64 {
        self.m.scenario.extinguisher.charge_kg.0
    }

    /// Runs one segment from its start; returns false once the test has ended.
    fn segment(&mut self, segment: Segment) -> bool {
        let n = (segment.duration() / self.dt).round() as u64;
        let stage = segment.stage();
        // Numbers the segment for the controllers' look ahead: no two segments start at the
        // same step (an empty one runs none).
        let segment_number = self.steps;
        for k in 0..n {
            if self.t >= self.m.scenario.time.max_sim_s {
                self.ending = Some(Ending::TimeLimit);
                return false;
            }
            let local = k as f64 * self.dt;
            let sensed = self.plant.sense();
            let read = if self.m.scenario.faults.sensors_exact() {
                sensed
            } else {
                self.sensors.read(&sensed)
            };
            // The nozzle compensates the chassis as the controllers see it.
            let actual = ChassisMotion {
                x: read.chassis.x,
                y: read.chassis.y,
                phi: read.chassis.phi,
                v: read.chassis.v,
                w: read.chassis.w,
                v_lat: read.v_lateral,
                ..ChassisMotion::default()
            };
            let Ok(reference) = segment.at(&self.m.model, local, Some(&actual)) else {
                self.ending = Some(Ending::Diverged);
                return false;
            };
            self.last_reference = reference.chassis;
            let (now, start) = (self.t, local);
            let chassis_ahead = move |tau: f64| segment.chassis_at(tau - now + start);
            let ahead = Lookahead {
                segment: segment_number,
                reference: &chassis_ahead,
            };
            let mut sample = match self.controllers.step(
                self.t,
                &read,
                &reference.chassis,
                &reference.arm,
                Some(ahead),
                self.plant,
            ) {
                Ok(s) => s,
                Err(_) => {
                    self.ending = Some(Ending::Diverged);
                    return false;
                }
            };
            sample.phase = reference.arm.phase;
            if reference.valve_open {
                self.valve_started = true;
            }
            let requested = match self.m.scenario.extinguisher.valve {
                ValveMode::OnTarget => reference.valve_open,
                ValveMode::Continuous => self.valve_started,
            };
            let spray = self.valve(requested, &sensed);
            self.steps += 1;
            self.t = self.steps as f64 * self.dt;
            if self.steps.is_multiple_of(self.fire_every) {
                self.update_fire();
            }
            self.observer.step(&StepView {
                t: sample.t,
                plant: &*self.plant,
                stage,
                sample: &sample,
                sensed: &sensed,
                spray: spray.as_ref(),
                field: &self.field,
                fire: &self.m.fire,
                agent_remaining_kg: self.charge() - self.agent_used_kg,
            });
            self.samples.push(sample);
            if self.agent_used_kg >= self.charge() {
                self.update_fire();
                self.ending = Some(Ending::AgentExhausted);
                self.observer
                    .stage(self.t, stage, "agent exhausted: the test ends");
                return false;
            }
        }
        true
    }

    /// Opens the valve (after its delay) while asked and agent is left; books the agent.
    fn valve(&mut self, requested: bool, sensed: &Sensed) -> Option<Spray> {
        if !requested {
            self.valve_requested_since = None;
            return None;
        }
        let since = *self.valve_requested_since.get_or_insert(self.t);
        if self.t - since < self.m.scenario.extinguisher.valve_delay_s.0 {
            return None;
        }
        let left = self.charge() - self.agent_used_kg;
        if left <= 0.0 {
            return None;
        }
        let open = self.dt.min(left / self.m.flow_kg_s);
        self.agent_used_kg = (self.agent_used_kg + open * self.m.flow_kg_s).min(self.charge());
        self.valve_open_s += open;
        let c = &sensed.chassis;
        let motion = ChassisMotion {
            x: c.x,
            y: c.y,
            phi: c.phi,
            ..Default::default()
        };
        let (origin, axis) = nozzle_world(&self.m.model, &motion, &sensed.q);
        let sp = &self.m.scenario.spray;
        let spray = Spray {
            origin,
            axis: nalgebra::Unit::new_normalize(axis),
            half_angle_rad: sp.half_angle_deg.to_radians(),
            range_m: sp.range_m,
            flow_kg_s: self.m.flow_kg_s,
        };
        self.pending_open_s += open;
        self.pending_spray = Some(spray);
        Some(spray)
    }

    /// Deposits the agent sprayed since the last update (with the latest cone) and advances
    /// the fire by the time since then.
    fn update_fire(&mut self) {
        let elapsed = self.t - self.field.time_s();
        if let Some(spray) = self.pending_spray.take() {
            self.field
                .deposit(&self.m.fire, &spray, self.pending_open_s)
                .expect("spray from a validated cone");
        }
        self.pending_open_s = 0.0;
        if elapsed > 0.0 {
            self.field
                .step(&self.m.fire, elapsed)
                .expect("fire step with a positive time");
        }
    }

    /// A thermal frame from where the chassis is now: the flames it shows.
    fn look(&mut self) -> Vec<Flame> {
        let m = self.m;
        let Some(pose) = m.camera_pose(&self.chassis_motion()) else {
            return Vec::new();
        };
        let image = self
            .camera
            .capture(&m.fire, &self.field, &pose)
            .expect("camera on a validated fire");
        let flames = detect_flames(&image, &m.fire, &m.scenario.stage2.detection);
        self.observer.camera(self.t, &image, &flames);
        flames
    }

    /// Stage II's look: frames from where the chassis stopped, `detection.frames` of them
    /// `frame_interval_s` apart while the robot holds still, and the flames among their hot
    /// spots (what flickers; see [`detect_flames_in_frames`]). Also returns how many hot
    /// spots the first frame's temperature alone shows (flames and glowing char).
    fn look_for_flames(&mut self) -> (Vec<Flame>, usize) {
        let m = self.m;
        let opts = m.scenario.stage2.detection;
        let Some(pose) = m.camera_pose(&self.chassis_motion()) else {
            return (Vec::new(), 0);
        };
        let hold = Hold {
            chassis: self.last_reference,
            q_hold: m.stage1_end_pose(),
            duration_s: opts.frame_interval_s,
        };
        let mut frames = Vec::new();
        for k in 0..opts.frames.max(1) {
            if k > 0 {
                if !self.segment(Segment::Hold(&hold)) {
                    break;
                }
                self.update_fire();
            }
            let image = self
                .camera
                .capture(&m.fire, &self.field, &pose)
                .expect("camera on a validated fire");
            // Every frame of the look is shown; the flames with the last, once told apart.
            if k + 1 < opts.frames.max(1) {
                self.observer.camera(self.t, &image, &[]);
            }
            frames.push(image);
        }
        let hot_spots = detect_flames(&frames[0], &m.fire, &opts).len();
        let flames = detect_flames_in_frames(&frames, &m.fire, &opts);
        let last = frames.last().expect("at least one frame");
        self.observer.camera(self.t, last, &flames);
        (flames, hot_spots)
    }

    fn chassis_motion(&self) -> ChassisMotion {
        let c = self.plant.sense().chassis;
        ChassisMotion {
            x: c.x,
            y: c.y,
            phi: c.phi,
            ..Default::default()
        }
    }

    fn run(mut self) -> Outcome {
        let m = self.m;
        let flames_initial = self
            .field
            .burning_clusters(&m.fire)
            .map(|c| c.len())
            .unwrap_or(0);
        self.observer
            .stage(0.0, Stage::StageI, "Home: Stage I starts");
        // A first thermal frame from Home: what the camera sees of the fully involved fire.
        self.look();
        let mut alive = self.segment(Segment::StageI(&m.stage1));
        let stage1_samples = self.samples.len();
        let t_k1 = m.stage1.k()[0].t;
        let t_k5 = m.stage1.t_last_k();
        if let (true, Some(top)) = (alive, &m.top_spray) {
            self.observer
                .stage(self.t, Stage::TopSpray, "K5: spraying the top (point A)");
            alive = self.segment(Segment::Spray(top));
        }
        self.update_fire();
        let after_stage1 = count_by_surface(&m.fire, &self.field);
        let mut stops = Vec::new();
        let mut unreachable = 0;
        let mut detected = 0;
        let mut hot_spots_stage2 = 0;
        if alive {
            let (flames, hot_spots) = self.look_for_flames();
            detected = flames.len();
            hot_spots_stage2 = hot_spots;
            alive = self.ending.is_none();
            let sp = &m.scenario.spray;
            let max_miss = sp.aim_distance_m * sp.half_angle_deg.to_radians().tan();
            let points: Vec<Point3<f64>> = flames
                .iter()
                .take(m.scenario.stage2.max_flames)
                .map(|f| f.world)
                .collect();
            let (planned, missed) = plan_stops(
                &m.model,
                m.stage1.path(),
                &points,
                self.last_reference.s,
                sp.aim_distance_m,
                max_miss,
            );
            unreachable = missed.len();
            self.observer.stops(self.t, &planned);
            self.observer.stage(
                self.t,
                Stage::StageII,
                &format!(
                    "Stage II: the camera finds {detected} flame(s); {} spray position(s) C_i",
                    planned.len()
                ),
            );
            let mut s_now = self.last_reference.s;
            let path_cfg = &m.stage1.config().chassis;
            // Between stops the arm holds its last aimed pose: the drives are short, and a
            // return to the carry pose and back would cost two blends per flame.
            let mut q_arm = m.stage1_end_pose();
            for stop in &planned {
                if !alive {
                    break;
                }
                let drive = Drive::new(
                    &m.stage1,
                    s_now,
                    stop.s,
                    path_cfg.speed_mps,
                    path_cfg.max_accel_mps2,
                    q_arm,
                );
                alive = self.segment(Segment::Drive(&drive));
                if !alive {
                    break;
                }
                let chassis = ChassisReference {
                    s: stop.s,
                    x: stop.c.x,
                    y: stop.c.y,
                    phi: stop.c.phi,
                    ..ChassisReference::default()
                };
                let spray = AimedSpray::new(
                    Stage::StageII,
                    chassis,
                    stop.flame,
                    q_arm,
                    stop.aim.q,
                    sp.blend_s,
                    m.scenario.stage2.dwell_s,
                )
                .without_return();
                q_arm = stop.aim.q;
                alive = self.segment(Segment::Spray(&spray));
                s_now = stop.s;
            }
            stops = planned;
            if alive {
                self.observer.stage(self.t, Stage::StageII, "End");
            }
        }
        self.update_fire();
        let t_end = self.t;
        let ending = self.ending.unwrap_or(Ending::Completed);
        let burning_cells_end = self.field.burning_count();
        let surfaces = count_by_surface(&m.fire, &self.field)
            .into_iter()
            .zip(after_stage1)
            .map(|((surface, cells, end), (_, _, stage1))| SurfaceTally {
                surface,
                cells,
                burning_after_stage1: stage1,
                burning_end: end,
            })
            .collect();
        let flames_remaining = self
            .field
            .burning_clusters(&m.fire)
            .map(|c| c.len())
            .unwrap_or(0);
        // The hold: EN 3's 3 minutes for class A unless the scenario shortens it.
        let model_hold = self.field.model().hold_s;
        let hold_s = m.scenario.time.hold_s.unwrap_or(model_hold);
        let reignited_at_s = if burning_cells_end == 0 {
            self.field
                .hold(&m.fire, hold_s, 0.1)
                .expect("validated hold")
                .reignited_at_s
        } else {
            None
        };
        let log = RunLog {
            plan: m.stage1.clone(),
            config: self.config,
            samples: self.samples[..stage1_samples].to_vec(),
        };
        Outcome {
            ending,
            ended_at_s: t_end,
            stage1_metrics: ControlMetrics::from_log(&m.model, &log),
            t_k1,
            t_k5,
            t_end,
            stage1_end_s: self.samples[..stage1_samples].last().map_or(0.0, |s| s.t),
            agent_used_kg: self.agent_used_kg,
            valve_open_s: self.valve_open_s,
            cells: m.fire.cell_count(),
            flames_initial,
            flames_detected_stage2: detected,
            hot_spots_stage2,
            flames_remaining,
            burning_cells_end,
            surfaces,
            stops,
            unreachable_flames: unreachable,
            hold_s,
            hold_shortened: hold_s < model_hold,
            reignited_at_s,
            steps: self.steps,
            sim_s: t_end,
            ledger: self.field.ledger(),
            samples: self.samples,
        }
    }
}
