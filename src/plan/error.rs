//! Errors of planning: a bad configuration value, or a plan the robot cannot perform. Each
//! names the field, or the point and the time at fault.

use crate::robot::Unreachable;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("{field} = {value}: expected {expected}")]
    Invalid {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The corner transitions do not fit on a side of the footprint.
    #[error(
        "trajectory II: the curvature transitions ({transition_m:.3} m each) do not fit on side \
         {side} ({side_m:.3} m long); lower the chassis speed or raise max_yaw_accel_rps2"
    )]
    TransitionTooLong {
        side: usize,
        transition_m: f64,
        side_m: f64,
    },
    /// The chassis body would come closer to the fire than the configured clearance.
    #[error(
        "trajectory II: at s = {s_m:.3} m the chassis is {clearance_m:.3} m from the fire, \
         less than min_clearance_m = {min_clearance_m:.3} m; raise the standoff"
    )]
    Clearance {
        s_m: f64,
        clearance_m: f64,
        min_clearance_m: f64,
    },
    /// The inward-offset pass path of a side is degenerate.
    #[error("trajectory I, side {side}: {problem}")]
    PassGeometry { side: usize, problem: String },
    /// A nozzle point the arm cannot reach, or a joint limit it would cross.
    #[error("{0}")]
    Unreachable(#[from] Unreachable),
    /// A joint would have to move faster than its rated speed.
    #[error(
        "{at}: {joint} would move at {value:.3} rad/s, above its limit {limit:.3} rad/s \
         (nozzle at ({x:.3}, {y:.3}, {z:.3}) m)"
    )]
    JointSpeed {
        at: String,
        joint: &'static str,
        value: f64,
        limit: f64,
        x: f64,
        y: f64,
        z: f64,
    },
    /// The inverse-dynamics torque of the reference exceeds an actuator limit.
    #[error(
        "{at}: {joint} needs {value:.1} N·m to follow the reference, above its limit \
         {limit:.1} N·m"
    )]
    JointTorque {
        at: String,
        joint: &'static str,
        value: f64,
        limit: f64,
    },
    /// The nozzle would move faster than the scenario's nozzle speed (a tray's sweeps).
    #[error(
        "{at}: the nozzle would move at {value:.3} m/s, above the nozzle speed {limit:.3} m/s"
    )]
    NozzleSpeed { at: String, value: f64, limit: f64 },
    /// A tray the sweeps cannot be designed for.
    #[error("trajectory I on the tray: {problem}")]
    TrayGeometry { problem: String },
    /// Even the slowest plan breaks a rate or torque limit.
    #[error("even at {scale} of the scenario's speeds: {source}")]
    NoSlowerPlan { scale: f64, source: Box<PlanError> },
    /// The fast plan or the horseshoe cannot place its passes (`plan`: the one the user set).
    #[error("stage1.plan = \"{}\": {problem}", plan.name())]
    Layout {
        plan: super::PlanKind,
        problem: String,
    },
    /// Trajectory I on one side does not finish before the chassis reaches the next K point.
    #[error(
        "trajectory I on side {side} ends at t = {ends_s:.3} s, after the chassis reaches \
         K{next} at t = {next_k_s:.3} s"
    )]
    PassOverlap {
        side: usize,
        next: usize,
        ends_s: f64,
        next_k_s: f64,
    },
}

impl PlanError {
    /// A joint's rated speed or torque: a slower plan may keep it.
    pub fn is_rate_limit(&self) -> bool {
        matches!(
            self,
            PlanError::JointSpeed { .. }
                | PlanError::JointTorque { .. }
                | PlanError::NozzleSpeed { .. }
        )
    }
}
