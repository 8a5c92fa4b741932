//! The control loop, apart from any plant: the [`Plant`] interface (what the controllers read
//! and command each period), both sliding-mode controllers stepped together ([`Controllers`]),
//! the loop's settings ([`LoopConfig`]), its log and the metrics computed from it. The
//! model-only plant ([`crate::modelsim`]) and the Rapier plant ([`crate::sim`]) implement
//! [`Plant`] and depend on this module, not on each other.
//!
//! | module | owns |
//! |---|---|
//! | [`plant`] | [`Plant`], [`Sensed`], [`Actuation`], [`BodyView`] |
//! | [`mod@run`] | [`Controllers`] (one control step), [`run()`], [`LoopConfig`], [`RunLog`] |
//! | [`noise`] | [`SensorNoise`]: the deviations of the readings' noise (the plant's and the faults') |
//! | [`metrics`] | [`ControlMetrics`]: errors, settle time, torques, timing, chattering, the paper's figures |
//! | [`log_csv`] | the log as CSV, one row per control period (`firetwin run --log`) |
//! | [`error`] | [`LoopError`] |

pub mod error;
pub mod log_csv;
pub mod metrics;
pub mod noise;
pub mod plant;
pub mod run;

pub use error::LoopError;
pub use metrics::{ControlMetrics, PaperFigures, SettleBand, PAPER_20A};
pub use noise::SensorNoise;
pub use plant::{Actuation, BodyView, ContactView, Plant, Sensed};
pub use run::{
    dynamics, offset_start, run, Controllers, Lookahead, LoopConfig, RunLog, Sample,
    ANTICIPATION_HORIZON_S, ANTICIPATION_STEP_S,
};
