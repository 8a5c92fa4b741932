//! The interface between the control loop and a plant.
//!
//! Once per control period the loop ([`super::run()`], and the mission's runner) reads
//! [`Plant::sense`] (chassis pose and twist, joint angles and rates in paper coordinates),
//! computes both controllers, and hands [`Actuation`] to [`Plant::step`], which must advance
//! the plant by exactly that period. Two plants implement it: the model-only plant of
//! [`crate::modelsim`] (Eq. 5 + Eq. 9 with RK4) and the Rapier plant of [`crate::sim`], whose
//! `sense` reads its sensors (with their noise) and whose `step` applies `tau` through S to
//! the URDF joints (saturating at the effort limits and reporting what it applied in
//! [`Plant::applied_tau`]), sends `tracks` to its track motor model and runs its substeps.
//! The Rapier plant ignores `chassis_accel`, which only the model-only plant consumes (Eq. 9
//! is an acceleration-level model); the track speeds are the same command integrated once and
//! closed on the measured twist ([`crate::control::TwistLoop`]).

use nalgebra::Vector4;

use crate::control::{ChassisState, TrackSpeeds};

/// What the controllers read each period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    pub t: f64,
    pub chassis: ChassisState,
    /// Sideways speed of the chassis reference point (m/s, + left): 0 without slip (Eq. 9);
    /// a skid-steered chassis drifts out of its turns.
    pub v_lateral: f64,
    pub q: Vector4<f64>,
    pub qd: Vector4<f64>,
}

/// What the controllers command for one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    /// Joint torques, paper coordinates (N·m).
    pub tau: Vector4<f64>,
    /// Commanded chassis accelerations [v̇, ẇ] (Eq. 9's ż_R + u).
    pub chassis_accel: [f64; 2],
    /// The same command as track speeds.
    pub tracks: TrackSpeeds,
}

/// A plant the control loop can drive.
pub trait Plant {
    fn sense(&self) -> Sensed;
    /// Applies `command` for `dt` seconds and advances the plant's clock by `dt`.
    fn step(&mut self, command: &Actuation, dt: f64);
    /// The joint torques actually applied during the last step (after saturation).
    fn applied_tau(&self) -> Vector4<f64>;
    /// What a recording draws of the plant beyond its sensors: `None` for a plant without
    /// bodies (the model-only plant).
    fn bodies(&self) -> Option<BodyView> {
        None
    }
}

/// The simulated bodies as a viewer shows them (world frame, m and N).
#[derive(Debug, Clone)]
pub struct BodyView {
    /// The URDF chassis frame: 6-DoF (it pitches, rolls and rides up and down on its tracks).
    pub chassis: nalgebra::Isometry3<f64>,
    /// The world pose of each URDF link the plant simulates, by name.
    pub links: std::collections::BTreeMap<String, nalgebra::Isometry3<f64>>,
    /// The track contacts: where the ground touches and the force it exerts there.
    pub contacts: Vec<ContactView>,
}

#[derive(Debug, Clone, Copy)]
pub struct ContactView {
    pub point: nalgebra::Point3<f64>,
    pub force_n: nalgebra::Vector3<f64>,
}
