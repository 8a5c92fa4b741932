//! The control loop of a Stage-I-like run: plan → controllers → plant, one control period at
//! a time, with a log of everything the metrics need.

use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::disturbance::{DisturbanceSignal, Disturbances};
use super::error::ModelSimError;
use super::metrics::{ControlMetrics, SettleBand};
use super::plant::{Actuation, ModelPlant, Plant, Sensed};
use crate::control::{
    ArmSmc, ArmSmcGains, ChassisSmc, ChassisSmcGains, ChassisState, SideslipFeedForward, SlipModel,
    TrackSpeeds, TwistLoop, TwistLoopGains,
};
use crate::plan::{
    ArmPhase, ArmSample, AttackPlan, ChassisMotion, ChassisReference, Footprint, Stage1Config,
    Stage1Plan,
};
use crate::robot::{ArmDynamics, RobotModel};

/// Settings of a model-only run. The mission fills it from the scenario: the gains from
/// `[arm.smc]` and `[chassis.smc]`, the bounds from `[disturbances]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelRunConfig {
    /// Control period; the command is held over it (default 1 ms, the plant's control rate).
    pub control_period_s: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    pub arm_smc: ArmSmcGains,
    pub chassis_smc: ChassisSmcGains,
    pub disturbances: Disturbances,
    /// Chassis start pose relative to the reference at t = 0, as [e1 (m), e2 (m), e3 (rad)]
    /// in the reference's own frame.
    pub initial_error: [f64; 3],
    /// Arm start relative to its reference at t = 0: q(0) = q_R(0) − this (rad).
    pub initial_q_error_rad: [f64; 4],
    /// Saturate the joint torques at the URDF effort limits (as the physics plant does).
    pub saturate_torque: bool,
    pub settle_band: SettleBand,
    /// Payload at the nozzle, in both the plant and the controller's model (kg).
    pub payload_kg: f64,
    /// Gravitational acceleration, in both the plant and the controller's model (m/s²).
    pub gravity_mps2: f64,
    /// The chassis' slip model (track speeds for a twist, sideslip); `None`: a chassis that
    /// does not slip (Eq. 9), whose tracks sit at the URDF's gauge.
    pub slip: Option<SlipModel>,
    /// The inner loop from the SMC's accelerations to track speeds (see [`TwistLoop`]).
    pub twist_loop: TwistLoopGains,
}

impl Default for ModelRunConfig {
    fn default() -> Self {
        Self {
            control_period_s: 0.001,
            substeps: 1,
            arm_smc: ArmSmcGains::default(),
            chassis_smc: ChassisSmcGains::default(),
            disturbances: Disturbances::default(),
            initial_error: [0.0; 3],
            initial_q_error_rad: [0.0; 4],
            saturate_torque: true,
            settle_band: SettleBand::default(),
            payload_kg: 0.0,
            gravity_mps2: crate::robot::GRAVITY,
            slip: None,
            twist_loop: TwistLoopGains::default(),
        }
    }
}

impl ModelRunConfig {
    pub fn validate(&self) -> Result<(), ModelSimError> {
        if !(self.control_period_s > 0.0 && self.control_period_s <= 0.1) {
            return Err(ModelSimError::Invalid {
                field: "model_only.control_period_s",
                value: self.control_period_s,
                expected: "a period in (0, 0.1] s",
            });
        }
        if self.substeps == 0 {
            return Err(ModelSimError::Invalid {
                field: "model_only.substeps",
                value: 0.0,
                expected: "at least 1",
            });
        }
        let mut initial = self.initial_error.iter().chain(&self.initial_q_error_rad);
        if !initial.all(|v| v.is_finite()) {
            return Err(ModelSimError::Invalid {
                field: "model_only.initial_error",
                value: f64::NAN,
                expected: "finite values",
            });
        }
        if !(self.payload_kg >= 0.0 && self.payload_kg.is_finite()) {
            return Err(ModelSimError::Invalid {
                field: "model_only.payload_kg",
                value: self.payload_kg,
                expected: "a finite mass ≥ 0 kg",
            });
        }
        if !(self.gravity_mps2 >= 0.0 && self.gravity_mps2.is_finite()) {
            return Err(ModelSimError::Invalid {
                field: "model_only.gravity_mps2",
                value: self.gravity_mps2,
                expected: "a finite acceleration ≥ 0 m/s²",
            });
        }
        self.disturbances.validate()?;
        self.arm_smc.validate()?;
        self.chassis_smc.validate()?;
        self.twist_loop.validate()?;
        if let Some(slip) = &self.slip {
            slip.validate("chassis.slip_model")?;
        }
        self.chassis_smc
            .check_disturbance_bound(self.disturbances.chassis_max)?;
        Ok(())
    }
}

/// One control period of the log (SI units; positions in the world).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    pub t: f64,
    pub phase: ArmPhase,
    /// Reference and measured chassis [x, y, φ, v, w].
    pub chassis_ref: [f64; 5],
    pub chassis: [f64; 5],
    /// The chassis controller's errors e1, e2 (m), e3 (rad): against the chassis' course,
    /// its heading turned by the slip model's sideslip (the heading itself without slip).
    pub e: [f64; 3],
    /// The sideslip angle measured (atan of the sideways over the forward speed, rad; 0
    /// below [`crate::control::slip::SIDESLIP_MIN_SPEED_MPS`]) and the one the slip model
    /// predicts from the measured twist.
    pub sideslip: f64,
    pub sideslip_model: f64,
    pub s_chassis: [f64; 2],
    pub chassis_accel: [f64; 2],
    pub tracks: TrackSpeeds,
    pub q_ref: [f64; 4],
    pub q: [f64; 4],
    pub s_arm: [f64; 4],
    /// Torque computed by Eq. 7 and torque applied (after saturation).
    pub tau_cmd: [f64; 4],
    pub tau: [f64; 4],
    /// Where the nozzle should be and where it is.
    pub nozzle_ref: [f64; 3],
    pub nozzle: [f64; 3],
}

/// A finished run: the plan it followed, its log and its settings.
#[derive(Debug, Clone)]
pub struct RunLog {
    pub plan: AttackPlan,
    pub config: ModelRunConfig,
    pub samples: Vec<Sample>,
}

impl RunLog {
    pub fn metrics(&self, model: &RobotModel) -> ControlMetrics {
        ControlMetrics::from_log(model, self)
    }
}

/// The chassis pose that has error `e` (in the reference frame) against `r`.
fn offset_start(r: &crate::plan::ChassisReference, e: [f64; 3]) -> ChassisState {
    let phi = r.phi - e[2];
    let (s, c) = phi.sin_cos();
    ChassisState {
        x: r.x - (c * e[0] - s * e[1]),
        y: r.y - (s * e[0] + c * e[1]),
        phi,
        v: 0.0,
        w: 0.0,
    }
}

/// How far ahead the body's anticipation of the sideslip looks (s): several of its time
/// constant c = −∂β/∂w (≈ 0.2 s in trajectory II's corners; the neglected tail is e^(−3)).
pub const ANTICIPATION_HORIZON_S: f64 = 0.6;
/// The anticipation's integration step (s).
pub const ANTICIPATION_STEP_S: f64 = 0.01;

/// Both sliding-mode controllers and the track-speed integrator: one control period from a
/// measurement and the references to a command applied to the plant. The mission's loop and
/// [`run`] share it.
#[derive(Debug, Clone)]
pub struct Controllers {
    arm_smc: ArmSmc,
    chassis_smc: ChassisSmc,
    dynamics: ArmDynamics,
    twist_loop: TwistLoop,
    slip: SlipModel,
    base: Vector3<f64>,
    dt: f64,
    model: RobotModel,
}

impl Controllers {
    pub fn new(
        model: &RobotModel,
        config: &ModelRunConfig,
        start: &Sensed,
    ) -> Result<Self, ModelSimError> {
        let slip = config
            .slip
            .unwrap_or_else(|| SlipModel::no_slip(model.chassis.track_gauge));
        Ok(Self {
            arm_smc: ArmSmc::new(config.arm_smc)?,
            chassis_smc: ChassisSmc::new(config.chassis_smc)?,
            dynamics: dynamics(model, config),
            twist_loop: TwistLoop::start(&start.chassis, config.twist_loop, &slip),
            slip,
            base: Vector3::from(model.chassis.arm_base),
            dt: config.control_period_s,
            model: model.clone(),
        })
    }

    /// Computes both controllers at `sensed` against the references, steps the plant by one
    /// control period, and returns the period's log entry (its `phase` is the caller's to
    /// set; it defaults to the carry pose).
    ///
    /// `ahead`, the chassis reference at later times (`t` is the time it is asked at), lets
    /// the sideslip be anticipated ([`SideslipFeedForward::anticipating`]); without it the
    /// sideslip is fed forward at the reference's own yaw rate.
    pub fn step<P: Plant>(
        &mut self,
        t: f64,
        sensed: &Sensed,
        cref: &ChassisReference,
        aref: &ArmSample,
        ahead: Option<&dyn Fn(f64) -> ChassisReference>,
        plant: &mut P,
    ) -> Result<Sample, ModelSimError> {
        let c = sensed.chassis;
        if !(c.x.is_finite() && c.phi.is_finite() && sensed.q.iter().all(|v| v.is_finite())) {
            return Err(ModelSimError::Diverged { t });
        }
        // The SMC steers the course: the heading turned by the sideslip the slip model
        // predicts along the reference (not at the measured twist: a harder turn drifts more,
        // so the course would answer a yaw-rate command first the wrong way); the twist loop
        // turns the body so that the course follows, the sideslip's rate fed forward. What
        // the model gets wrong shows in e2 and the SMC corrects it.
        let ff = match ahead {
            Some(reference) => SideslipFeedForward::anticipating(
                &self.slip,
                t,
                ANTICIPATION_HORIZON_S,
                ANTICIPATION_STEP_S,
                reference,
            ),
            None => SideslipFeedForward::along(&self.slip, cref),
        };
        let course = ff.course_of(&c);
        let chassis_out = self.chassis_smc.update(&course, cref);
        let arm_out = self
            .arm_smc
            .update(&self.dynamics, &sensed.q, &sensed.qd, &aref.joint);
        let tracks = self
            .twist_loop
            .step(chassis_out.accel, self.dt, &self.slip, &course, &ff);
        let command = Actuation {
            tau: arm_out.tau,
            chassis_accel: chassis_out.accel,
            tracks,
        };
        let model = &self.model;
        let nozzle_ref = aref.nozzle_target.unwrap_or_else(|| {
            ChassisMotion::from(cref).to_world(&self.base, &model.fk(&aref.joint.q))
        });
        let actual = ChassisMotion {
            x: c.x,
            y: c.y,
            phi: c.phi,
            ..Default::default()
        };
        let nozzle = actual.to_world(&self.base, &model.fk(&sensed.q));
        let arr4 = |v: &Vector4<f64>| [v[0], v[1], v[2], v[3]];
        let arr3 = |v: &Vector3<f64>| [v[0], v[1], v[2]];
        // The command always runs, so that every logged torque is one the plant applied.
        plant.step(&command, self.dt);
        let applied = plant.applied_tau();
        Ok(Sample {
            t,
            phase: ArmPhase::Carry,
            chassis_ref: [cref.x, cref.y, cref.phi, cref.v, cref.w],
            chassis: [c.x, c.y, c.phi, c.v, c.w],
            e: chassis_out.e,
            sideslip: (sensed.v_lateral / c.v.max(crate::control::slip::SIDESLIP_MIN_SPEED_MPS))
                .atan(),
            sideslip_model: course.phi - c.phi,
            s_chassis: chassis_out.s,
            chassis_accel: chassis_out.accel,
            tracks,
            q_ref: arr4(&aref.joint.q),
            q: arr4(&sensed.q),
            s_arm: arr4(&arm_out.s),
            tau_cmd: arr4(&arm_out.tau),
            tau: arr4(&applied),
            nozzle_ref: arr3(&nozzle_ref),
            nozzle: arr3(&nozzle),
        })
    }
}

/// Runs `plan` on any plant, from its current state to the end of the plan.
pub fn run<P: Plant>(
    model: &RobotModel,
    plan: &Stage1Plan,
    config: &ModelRunConfig,
    plant: &mut P,
) -> Result<RunLog, ModelSimError> {
    config.validate()?;
    let mut controllers = Controllers::new(model, config, &plant.sense())?;
    let dt = config.control_period_s;
    let steps = (plan.duration() / dt).round() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let sensed = plant.sense();
        let cref = plan.chassis_reference(t);
        // The nozzle compensates the sensed chassis (accelerations from the reference).
        let actual = ChassisMotion {
            x: sensed.chassis.x,
            y: sensed.chassis.y,
            phi: sensed.chassis.phi,
            v: sensed.chassis.v,
            w: sensed.chassis.w,
            v_dot: cref.v_dot,
            w_dot: cref.w_dot,
            v_lat: sensed.v_lateral,
        };
        let aref = plan
            .arm_reference_compensated(model, t, &actual)
            .map_err(|source| ModelSimError::Reference { t, source })?;
        let ahead = |tau: f64| plan.chassis_reference(tau);
        let mut sample = controllers.step(t, &sensed, &cref, &aref, Some(&ahead), plant)?;
        sample.phase = aref.phase;
        samples.push(sample);
    }
    Ok(RunLog {
        plan: AttackPlan::Lap(plan.clone()),
        config: *config,
        samples,
    })
}

/// The model-only plant at the start of `plan`: chassis at the reference pose offset by
/// `initial_error`, at rest; arm at rest at its reference offset by `initial_q_error_rad`.
pub fn model_plant(
    model: &RobotModel,
    plan: &Stage1Plan,
    config: &ModelRunConfig,
) -> Result<ModelPlant, ModelSimError> {
    config.validate()?;
    let start = offset_start(&plan.chassis_reference(0.0), config.initial_error);
    let arm = plan
        .arm_reference(model, 0.0)
        .map_err(|source| ModelSimError::Reference { t: 0.0, source })?;
    Ok(ModelPlant::new(
        dynamics(model, config),
        start,
        arm.joint.q - Vector4::from(config.initial_q_error_rad),
        Vector4::zeros(),
        DisturbanceSignal::new(&config.disturbances, plan.duration() + 1.0),
        config.saturate_torque.then_some(model.limits.tau_max),
        config.substeps,
    ))
}

/// The arm's model with the run's payload and gravity (the plant's and the controller's).
pub fn dynamics(model: &RobotModel, config: &ModelRunConfig) -> ArmDynamics {
    let mut dynamics = ArmDynamics::new(model, config.payload_kg);
    dynamics.gravity = config.gravity_mps2;
    dynamics
}

/// Plans Stage I and runs it in model-only mode (the run's payload is also the one the
/// plan's torque check uses).
pub fn run_model_only(
    model: &RobotModel,
    footprint: &Footprint,
    stage: &Stage1Config,
    config: &ModelRunConfig,
) -> Result<RunLog, ModelSimError> {
    let stage = Stage1Config {
        payload_kg: config.payload_kg,
        gravity_mps2: config.gravity_mps2,
        ..*stage
    };
    let plan = Stage1Plan::new(model, footprint, &stage)?;
    let mut plant = model_plant(model, &plan, config)?;
    run(model, &plan, config, &mut plant)
}

/// The metrics of a model-only Stage I run, for the report and the CLI.
pub fn stage1_metrics(
    model: &RobotModel,
    footprint: &Footprint,
    stage: &Stage1Config,
    config: &ModelRunConfig,
) -> Result<ControlMetrics, ModelSimError> {
    Ok(run_model_only(model, footprint, stage, config)?.metrics(model))
}
