//! The physics plant: the robot of [`crate::robot::RobotModel`] in the Rapier physics engine.
//!
//! ```text
//!   ArmCommand τ = [τA, τB, τD, τG] ──┐                 ┌──► Sensors: q, q̇ (paper coords),
//!   TrackCommand [v_left, v_right] ───┼─► Plant::step ──┤    chassis (X, Y, φ, v, w),
//!                                     │   (substeps)    │    nozzle pose, track speeds
//!                                     └─ saturation,    └──► StepReport: τ applied, drive refs
//!                                        drive limits
//! ```
//!
//! # The world
//! * **Ground**: a fixed box whose top is z = 0 (z up, as in the URDF), friction
//!   `ground_friction`; **obstacles**: fixed boxes from [`PlantConfig::obstacles`] (the test
//!   fire's solid parts from the fire module, `mission::physics`; [`Obstacle::class_a_crib`]
//!   is one box for plant tests without a fire).
//! * **Chassis**: one dynamic rigid body holding every URDF link fixed to the root (chassis,
//!   tracks, camera mast), and the root of one Rapier multibody. Its frame sits at its centre
//!   of mass because Rapier integrates a free multibody root about its body origin.
//! * **Arm**: five revolute multibody links (joint_a .. joint_g with the URDF's limits) on
//!   the chassis; the parallelogram is a loop-closing impulse joint (see [`arm`]).
//! * **Tracks**: a contact station under each road wheel whose ground force (a stiff
//!   spring–damper normal load from a ray cast against the ground, regularised Coulomb
//!   friction against the belt's slip) firetwin computes each step and applies to the chassis;
//!   each belt's speed is a state driven by a force-limited, acceleration-limited speed servo
//!   and solved implicitly against the friction (see [`tracks`]). No track bodies or joints.
//!
//! # Determinism
//! Rapier runs single-threaded (the `parallel` feature is off), the world is built in a
//! fixed order, nothing iterates a hash map, and the sensor noise comes from a ChaCha8
//! generator seeded by [`PlantConfig::seed`]: the same inputs give bit-identical states.
//!
//! # Units
//! f64 and SI units in the API; Rapier's f32 only inside this module ([`convert`]).

pub mod arm;
pub mod config;
pub mod control_loop;
mod convert;
pub mod error;
pub mod identify;
pub mod plant;
pub mod sensors;
pub mod slip_record;
mod stops;
pub mod track_report;
pub mod track_theory;
pub mod tracks;
mod world;

pub use config::{ArmMode, FrictionPatch, Obstacle, PlantConfig, SensorNoise};
pub use error::SimError;
pub use plant::{ArmCommand, InitialState, Plant, StationState, StepReport, TrackCommand};
pub use sensors::{ChassisState, Sensors};
