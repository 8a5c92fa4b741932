//! Trajectory planning: trajectory II (the chassis lap around the fire, Fig. 14) and
//! trajectory I (the nozzle pass on each side, Fig. 10–11), combined into Stage I's plan.
//!
//! | module | owns |
//! |---|---|
//! | [`end_spray`] | the horseshoe's sweeps of a crib's end faces, and whether a sweep's axis strikes its face |
//! | [`footprint`] | the fire's ground footprint (the fire module's [`Footprint`]) and the check that trajectory II can go round it |
//! | [`path`] | the closed anticlockwise path at a standoff: straights, arcs, curvature transitions, A1…A8 |
//! | [`profile`] | the time law along it (sin² ramps, cruise) |
//! | [`chassis`] | trajectory II in time: X_R, Y_R, φ_R, v_R, w_R, v̇_R, ẇ_R |
//! | [`nozzle`] | trajectory I: the world-frame pass of one side at the nozzle speed |
//! | [`joint_ref`] | q_R, q̇_R, q̈_R from the chassis motion and the nozzle path (Fig. 10) |
//! | [`stage1`] | the whole of Stage I around a crib: K1…K5, the arm timeline, the pre-run check |
//! | [`tray`] | Stage I on a class B tray: the standoff from the reach, the sweeps over the liquid |
//! | [`turret_blend`] | the turret's part of a return or approach shaped for least reaction on the turning chassis |
//! | [`attack`] | Stage I's plan whichever the fire (lap or tray), as the mission sees it |
//!
//! Everything here is immutable once built and queried by time; nothing reads a plant. The
//! same plan drives the model-only mode ([`crate::modelsim`]) and the physics plant.

pub mod attack;
pub mod chassis;
pub mod end_spray;
pub mod error;
pub mod footprint;
pub mod joint_ref;
pub mod nozzle;
pub mod path;
pub mod profile;
pub mod stage1;
pub mod tray;
pub mod turret_blend;

pub use attack::AttackPlan;
pub use chassis::{ChassisPathConfig, ChassisReference, ChassisTrajectory};
pub use error::PlanError;
pub use footprint::Footprint;
pub use joint_ref::{joint_reference, ChassisMotion, JointReference, NozzleTarget};
pub use nozzle::{NozzlePass, PassConfig, PassPath};
pub use path::{ChassisPath, PathPoint, Segment, SegmentKind, SideSpan};
pub use profile::SpeedProfile;
pub use stage1::{
    ArmPhase, ArmSample, ChassisStart, Landmark, LayoutConfig, Pace, PassOffset, PassSides,
    PlanKind, SideTiming, Stage1Config, Stage1Plan,
};
pub use tray::{Cone, TrayPlan};
pub use turret_blend::TurretBlends;
