//! Errors of controller configuration.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("{field}[{index}] = {value}: expected {expected}")]
    Gain {
        field: &'static str,
        index: usize,
        value: f64,
        expected: &'static str,
    },
    #[error(
        "chassis.smc.p{index} = {p} is below the disturbance it must dominate ({needed}, from \
         disturbances.chassis_max): Eq. 11 needs P_i ≥ f_mi"
    )]
    DisturbanceBound { index: usize, p: f64, needed: f64 },
}
