//! Errors of a control-loop run (either plant) and of its settings.

use crate::control::ControlError;
use crate::plan::PlanError;
use crate::robot::IkError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopError {
    #[error("{field} = {value}: expected {expected}")]
    Invalid {
        /// Relative to the settings checked, unless a reader named where they sit
        /// ([`LoopError::in_section`]).
        field: String,
        value: f64,
        expected: &'static str,
    },
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The arm reference could not be evaluated during the run.
    #[error("arm reference at t = {t:.3} s: {source}")]
    Reference {
        t: f64,
        #[source]
        source: IkError,
    },
    #[error("the simulation diverged at t = {t:.3} s (a state became non-finite)")]
    Diverged { t: f64 },
}

impl LoopError {
    /// The same error, its field named as `section.field`.
    pub fn in_section(self, section: &str) -> Self {
        match self {
            LoopError::Invalid {
                field,
                value,
                expected,
            } => LoopError::Invalid {
                field: format!("{section}.{field}"),
                value,
                expected,
            },
            LoopError::Control(e) => LoopError::Control(e.in_section(section)),
            other => other,
        }
    }
}
