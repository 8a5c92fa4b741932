//! The model-only mode: the paper's own equations as the plant — Eq. 5 for the arm
//! (q̈ = M⁻¹(τ − C q̇ − G)) and Eq. 9 for the chassis (ż − ż_R = u − f, with Ẋ = v cos φ,
//! Ẏ = v sin φ, φ̇ = w), integrated with RK4, no physics engine. It runs Stage I's plan with
//! both sliding-mode controllers through the loop of [`crate::control_loop`] and measures what
//! the paper reports, so the physics run can be put beside it.
//!
//! | module | owns |
//! |---|---|
//! | [`plant`] | [`ModelPlant`], the loop's [`crate::control_loop::Plant`] for Eq. 5 + Eq. 9 |
//! | [`disturbance`] | seeded bounded disturbances f (Eq. 9) and τ_d (Eq. 5) |
//! | [`mod@run`] | [`ModelRunConfig`] and the model-only runs of Stage I |
//!
//! ```no_run
//! use firetwin::modelsim::{stage1_metrics, ModelRunConfig};
//! use firetwin::plan::{Footprint, Stage1Config};
//! use firetwin::robot::RobotModel;
//!
//! let model = RobotModel::load("urdf/fire_manipulator.urdf").unwrap();
//! let crib_20a = Footprint::Rectangle { half_x: 1.0, half_y: 0.25 };
//! let m = stage1_metrics(&model, &crib_20a, &Stage1Config::default(), &ModelRunConfig::default())
//!     .unwrap();
//! print!("{}", m.paper_table());
//! ```

pub mod disturbance;
pub mod plant;
pub mod run;

pub use disturbance::{DisturbanceSignal, Disturbances};
pub use plant::ModelPlant;
pub use run::{model_plant, run_model_only, stage1_metrics, ModelRunConfig};
