//! The paper's sliding-mode controllers: the arm (Eq. 5–7) and the chassis (Eq. 8–11).
//!
//! Both are stateless: `update` maps a measured state and a reference from [`crate::plan`] to
//! a command. The arm controller reads M, C, G from [`crate::robot::ArmDynamics`], never from
//! a physics engine, so the same controller runs in the model-only mode
//! ([`crate::modelsim`]) and against the Rapier plant.
//!
//! | module | owns |
//! |---|---|
//! | [`arm`] | Eq. 6–7 with a boundary layer, [`ArmSmcGains`] |
//! | [`chassis`] | Eq. 8–10 for a point at offset l, [`ChassisSmcGains`], track speeds |
//! | [`slip`] | the tracked chassis' ICR slip model (track speeds for a twist, sideslip) |
//! | [`chatter`] | chattering measures of a sampled control signal |

pub mod arm;
pub mod chassis;
pub mod chatter;
pub mod error;
pub mod slip;

pub use arm::{sat, ArmSmc, ArmSmcGains, ArmSmcOutput};
pub use chassis::{
    ChassisSmc, ChassisSmcGains, ChassisSmcOutput, ChassisState, SideslipFeedForward,
    SpeedIntegrator, TrackSpeeds, TwistLoop, TwistLoopGains,
};
pub use chatter::{Chatter, ChatterMeter};
pub use error::ControlError;
pub use slip::SlipModel;
