//! The turret's part of a joint-space blend, shaped for the chassis' sake.
//!
//! While the chassis turns, the turret's reaction moment on it, −dh/dt with h the arm's
//! angular momentum about the turret axis relative to the chassis, takes part of the tracks'
//! friction budget and drives the sideways speed away from the slip model
//! (docs/lateral-error.md: the departure regresses on the moment times the yaw rate w).
//! With the turret axis vertical and M independent of θ1, dh/dt = (M q̈ + C q̇)₀ is the
//! turret's torque of perfect tracking τ₀, and it is linear in a change δ(t) of θ1:
//! τ₀ + M₀₀ δ̈ + Ṁ₀₀ δ̇. The blend's θ1 gets the δ, a sum of bumps that vanish with their
//! rate and acceleration at both ends (so q_R stays C² and meets the passes), that
//! minimises ∫ (w² + w_floor²) τ₀² dt over the blend: least squares, exact.

use nalgebra::{DMatrix, DVector, Vector4};
use serde::{Deserialize, Serialize};

use super::joint_ref::JointReference;
use crate::robot::ArmDynamics;

/// How the turret moves in the paper plan's returns and approaches (scenario `[stage1]
/// turret_blends`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum TurretBlends {
    /// The quintic of every joint (minimum jerk).
    #[default]
    Quintic,
    /// The quintic with the turret's least-reaction change ([`TurretShaping::least_reaction`]).
    LeastReaction,
}

/// Bumps u³(1 − u)³ (2u − 1)^k, k < this, span the turret's change. Measured on the 20A
/// Rapier run (with the run-up): 2 / 4 / 6 bumps give max e2 23.7 / 23.2 / 22.7 mm.
pub const TURRET_BUMPS: usize = 6;
/// The yaw rate added (in quadrature) to the chassis' w in the weight (rad/s): it keeps the
/// turret's torque bounded where the chassis runs straight (w = 0), a tenth of trajectory
/// II's corner rate (≈ 1 rad/s). A design choice; the 20A Rapier run's max e2 barely moves
/// with it (0.02 / 0.05 / 0.1 / 0.3 rad/s: 22.6 / 22.6 / 22.7 / 22.9 mm).
pub const YAW_RATE_FLOOR_RPS: f64 = 0.1;
/// Samples of the blend the least squares is taken over.
const SAMPLES: usize = 200;

/// A change of θ1 over [t0, t0 + duration], zero with its rate and acceleration at both ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurretShaping {
    pub t0: f64,
    pub duration: f64,
    coefficients: [f64; TURRET_BUMPS],
}

/// u³(1 − u)³ (2u − 1)^k and its first two derivatives in u.
fn bump(k: usize, u: f64) -> (f64, f64, f64) {
    // p = u³(1−u)³ = (u − u²)³, g = (2u − 1)^k.
    let a = u - u * u;
    let ad = 1.0 - 2.0 * u;
    let p = a * a * a;
    let pd = 3.0 * a * a * ad;
    let pdd = 6.0 * a * ad * ad - 6.0 * a * a;
    let s = 2.0 * u - 1.0;
    let kf = k as f64;
    let g = s.powi(k as i32);
    let gd = if k >= 1 {
        2.0 * kf * s.powi(k as i32 - 1)
    } else {
        0.0
    };
    let gdd = if k >= 2 {
        4.0 * kf * (kf - 1.0) * s.powi(k as i32 - 2)
    } else {
        0.0
    };
    (p * g, pd * g + p * gd, pdd * g + 2.0 * pd * gd + p * gdd)
}

impl TurretShaping {
    /// No change.
    pub fn none(t0: f64) -> Self {
        Self {
            t0,
            duration: 0.0,
            coefficients: [0.0; TURRET_BUMPS],
        }
    }

    /// The δ that minimises ∫ (w(t)² + [`YAW_RATE_FLOOR_RPS`]²) τ₀(t)² dt over the blend
    /// `joint` (its reference at each time, over [t0, t0 + duration]), with `yaw_rate` the
    /// chassis reference's w.
    pub fn least_reaction(
        dynamics: &ArmDynamics,
        t0: f64,
        duration: f64,
        joint: impl Fn(f64) -> JointReference,
        yaw_rate: impl Fn(f64) -> f64,
    ) -> Self {
        if duration <= 0.0 {
            return Self::none(t0);
        }
        // Ṁ₀₀ by central differences along the blend.
        const H: f64 = 1e-4;
        let m00 = |q: &Vector4<f64>| dynamics.evaluate(q, &Vector4::zeros()).m[(0, 0)];
        let mut a = DMatrix::<f64>::zeros(SAMPLES, TURRET_BUMPS);
        let mut b = DVector::<f64>::zeros(SAMPLES);
        for n in 0..SAMPLES {
            let u = (n as f64 + 0.5) / SAMPLES as f64;
            let t = t0 + u * duration;
            let j = joint(t);
            let d = dynamics.evaluate(&j.q, &j.qd);
            let tau0 = (d.m * j.qdd + d.c * j.qd)[0];
            let m = d.m[(0, 0)];
            let m_rate = (m00(&joint(t + H).q) - m00(&joint(t - H).q)) / (2.0 * H);
            let weight = yaw_rate(t).hypot(YAW_RATE_FLOOR_RPS);
            for k in 0..TURRET_BUMPS {
                let (_, bd, bdd) = bump(k, u);
                a[(n, k)] = weight * (m * bdd / (duration * duration) + m_rate * bd / duration);
            }
            b[n] = -weight * tau0;
        }
        let mut coefficients = [0.0; TURRET_BUMPS];
        if let Ok(x) = a.svd(true, true).solve(&b, 1e-12) {
            coefficients.copy_from_slice(x.as_slice());
        }
        Self {
            t0,
            duration,
            coefficients,
        }
    }

    /// `joint` with the turret's change added at time t.
    pub fn apply(&self, t: f64, mut joint: JointReference) -> JointReference {
        if self.duration <= 0.0 {
            return joint;
        }
        let u = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        let (mut d, mut dd, mut ddd) = (0.0, 0.0, 0.0);
        for (k, c) in self.coefficients.iter().enumerate() {
            let (p, pd, pdd) = bump(k, u);
            d += c * p;
            dd += c * pd;
            ddd += c * pdd;
        }
        joint.q[0] += d;
        joint.qd[0] += dd / self.duration;
        joint.qdd[0] += ddd / (self.duration * self.duration);
        joint
    }
}
