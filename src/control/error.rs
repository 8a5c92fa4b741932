//! Errors of controller configuration. Field names are relative to the gains' own table
//! (`k1`, `lambda`); whoever reads the table says where it sits ([`ControlError::in_section`]).

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("{}{field}[{index}] = {value}: expected {expected}", prefix(.section))]
    Gain {
        /// Where the gains sit in the input (`chassis.smc`), if the reader said.
        section: Option<String>,
        field: &'static str,
        index: usize,
        value: f64,
        expected: &'static str,
    },
    #[error(
        "{}p{index} = {p} is below the disturbance it must dominate ({needed}, from \
         disturbances.chassis_max): Eq. 11 needs P_i ≥ f_mi",
        prefix(.section)
    )]
    DisturbanceBound {
        section: Option<String>,
        index: usize,
        p: f64,
        needed: f64,
    },
}

fn prefix(section: &Option<String>) -> String {
    section
        .as_ref()
        .map(|s| format!("{s}."))
        .unwrap_or_default()
}

impl ControlError {
    /// The same error, its field named as `section.field`.
    pub fn in_section(mut self, name: &str) -> Self {
        let (ControlError::Gain { section, .. } | ControlError::DisturbanceBound { section, .. }) =
            &mut self;
        *section = Some(match section.take() {
            Some(inner) => format!("{name}.{inner}"),
            None => name.to_string(),
        });
        self
    }
}
