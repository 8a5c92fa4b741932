//! Model-only runs: Stage I's plan on the model-only plant, with its own settings (RK4 steps,
//! the seeded disturbances, the start offsets) beside the loop's.

use nalgebra::Vector4;
use serde::{Deserialize, Serialize};

use super::disturbance::{DisturbanceSignal, Disturbances};
use super::plant::ModelPlant;
use crate::control_loop::{
    dynamics, offset_start, run, ControlMetrics, LoopConfig, LoopError, RunLog,
};
use crate::plan::{Footprint, Stage1Config, Stage1Plan};
use crate::robot::RobotModel;

/// Settings of a model-only run: the loop's, and the model-only plant's own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelRunConfig {
    /// The control loop's settings (gains, period, payload, gravity, slip, twist loop).
    pub control: LoopConfig,
    /// RK4 steps per control period.
    pub substeps: usize,
    pub disturbances: Disturbances,
    /// Seed of the disturbances' random knots.
    pub seed: u64,
    /// Chassis start pose relative to the reference at t = 0, as [e1 (m), e2 (m), e3 (rad)]
    /// in the reference's own frame.
    pub initial_error: [f64; 3],
    /// Arm start relative to its reference at t = 0: q(0) = q_R(0) − this (rad).
    pub initial_q_error_rad: [f64; 4],
    /// Saturate the joint torques at the URDF effort limits (as the physics plant does).
    pub saturate_torque: bool,
}

impl Default for ModelRunConfig {
    fn default() -> Self {
        Self {
            control: LoopConfig::default(),
            substeps: 1,
            disturbances: Disturbances::default(),
            seed: 7165,
            initial_error: [0.0; 3],
            initial_q_error_rad: [0.0; 4],
            saturate_torque: true,
        }
    }
}

impl ModelRunConfig {
    pub fn validate(&self) -> Result<(), LoopError> {
        self.control
            .validate()
            .map_err(|e| e.in_section("control"))?;
        if self.substeps == 0 {
            return Err(LoopError::Invalid {
                field: "substeps".into(),
                value: 0.0,
                expected: "at least 1",
            });
        }
        let mut initial = self.initial_error.iter().chain(&self.initial_q_error_rad);
        if !initial.all(|v| v.is_finite()) {
            return Err(LoopError::Invalid {
                field: "initial_error".into(),
                value: f64::NAN,
                expected: "finite values",
            });
        }
        self.disturbances
            .validate()
            .map_err(|e| e.in_section("disturbances"))?;
        self.control
            .chassis_smc
            .check_disturbance_bound(self.disturbances.chassis_max)
            .map_err(|e| e.in_section("control.chassis_smc"))?;
        Ok(())
    }
}

/// The model-only plant at the start of `plan`: chassis at the reference pose offset by
/// `initial_error`, at rest; arm at rest at its reference offset by `initial_q_error_rad`.
pub fn model_plant(
    model: &RobotModel,
    plan: &Stage1Plan,
    config: &ModelRunConfig,
) -> Result<ModelPlant, LoopError> {
    config.validate()?;
    let start = offset_start(&plan.chassis_reference(0.0), config.initial_error);
    let arm = plan
        .arm_reference(model, 0.0)
        .map_err(|source| LoopError::Reference { t: 0.0, source })?;
    Ok(ModelPlant::new(
        dynamics(model, &config.control),
        start,
        arm.joint.q - Vector4::from(config.initial_q_error_rad),
        Vector4::zeros(),
        DisturbanceSignal::new(&config.disturbances, config.seed, plan.duration() + 1.0),
        config.saturate_torque.then_some(model.limits.tau_max),
        config.substeps,
    ))
}

/// Plans Stage I and runs it in model-only mode (the run's payload is also the one the
/// plan's torque check uses).
pub fn run_model_only(
    model: &RobotModel,
    footprint: &Footprint,
    stage: &Stage1Config,
    config: &ModelRunConfig,
) -> Result<RunLog, LoopError> {
    let stage = Stage1Config {
        payload_kg: config.control.payload_kg,
        gravity_mps2: config.control.gravity_mps2,
        ..*stage
    };
    let plan = Stage1Plan::new(model, footprint, &stage)?;
    let mut plant = model_plant(model, &plan, config)?;
    run(model, &plan, &config.control, &mut plant)
}

/// The metrics of a model-only Stage I run, for the report and the CLI.
pub fn stage1_metrics(
    model: &RobotModel,
    footprint: &Footprint,
    stage: &Stage1Config,
    config: &ModelRunConfig,
) -> Result<ControlMetrics, LoopError> {
    Ok(run_model_only(model, footprint, stage, config)?.metrics(model))
}
