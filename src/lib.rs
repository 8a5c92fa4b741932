//! firetwin: a physics-engine-backed digital twin of a mobile manipulator for
//! fire-extinguisher testing (ISO 7165 / ISO 11601).
//!
//! SI units inside (m, s, rad, kg, N·m); f64 for the model and controllers.

// `!(x > 0.0)` is how input checks here reject NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Per-joint tables index several parallel arrays by joint number.
#![allow(clippy::needless_range_loop)]

pub mod check;
pub mod cli;
pub mod control;
pub mod fire;
pub mod interrupt;
pub mod mission;
pub mod modelsim;
pub mod optimize;
pub mod plan;
pub mod rate;
pub mod record;
pub mod report;
pub mod robot;
pub mod scenario;
pub mod sim;
pub mod sweep;
