//! The test fire as trajectory II sees it: its footprint on the ground ([`Footprint`], the
//! fire module's), centred on the world origin, and the check that trajectory II can go round
//! it. A class A crib is a rectangle with its long axis along world x; a class B tray is a
//! circle.

use super::error::PlanError;

pub use crate::fire::Footprint;

/// Refuses a footprint with a side or radius that is not a finite length > 0 m (the fire
/// library's never has one; a footprint written by hand may).
pub fn check(footprint: &Footprint) -> Result<(), PlanError> {
    let fields: &[(&'static str, f64)] = match footprint {
        Footprint::Rectangle { half_x, half_y } => {
            &[("footprint.half_x", *half_x), ("footprint.half_y", *half_y)]
        }
        Footprint::Circle { radius } => &[("footprint.radius", *radius)],
    };
    for &(field, value) in fields {
        if !(value > 0.0 && value.is_finite()) {
            return Err(PlanError::Invalid {
                field,
                value,
                expected: "a finite length > 0 m",
            });
        }
    }
    Ok(())
}
