//! The slip model of the tracked chassis: instantaneous centres of rotation (ICR), after
//! Martínez et al. 2005 ("Approximating kinematics for tracked mobile robots", IJRR 24(10)).
//!
//! # Kinematics
//!
//! For a chassis moving with forward speed v, sideways speed v_y (to the left) and yaw rate w,
//! and belts whose ground-facing runs move backwards at v_l, v_r relative to the chassis, the
//! three ICRs in the chassis frame (x forward, y left) are
//!
//! ```text
//! body:        (x_v, v / w),   x_v = −v_y / w
//! left track:  (x_v, y_l),     y_l = (v − v_l) / w
//! right track: (x_v, y_r),     y_r = (v − v_r) / w
//! ```
//!
//! so that, the other way round,
//!
//! ```text
//! v_l = v − w y_l,   v_r = v − w y_r,   v_y = −x_v w.
//! ```
//!
//! A chassis without slip has y_l = gauge/2, y_r = −gauge/2 and x_v = 0 (Eq. 9). A skid-steered
//! chassis has |y_l − y_r| > gauge (the tracks scrub sideways, so it turns slower than its belts
//! say), y_l + y_r ≠ 0 where its mass is off the centre line, and x_v > 0 in a turn: the
//! centripetal force comes from the tracks' lateral friction, which the contact patches only
//! give when the ICRs move ahead of the centre of pressure, so the chassis drifts outwards.
//!
//! # The model
//!
//! Martínez et al. take the ICRs as constant for a terrain; on this robot they move with the
//! lateral acceleration a_y = v w (the drift) and with the yaw rate (the scrub). Each ICR
//! coordinate is therefore a linear combination of the basis
//!
//! ```text
//! φ(v, w) = [1, a_y, |a_y|, a_y |a_y|, w, |w|]
//! ```
//!
//! whose coefficients come from steady circles driven on the Rapier plant
//! ([`crate::sim::identify`], `firetwin identify-slip`), never typed in. The controllers use
//! the model in two places: the track speeds for a wanted twist (the inverse kinematics
//! above), and the sideslip angle β = atan(v_y / v) that turns the chassis heading into its
//! course, anticipated along the reference (see [`super::SideslipFeedForward`]); what the
//! model gets wrong, the feedback corrects.

use serde::{Deserialize, Serialize};

use super::chassis::TrackSpeeds;
use super::error::ControlError;

/// Number of basis functions of each ICR coordinate.
pub const BASIS_LEN: usize = 6;

/// Names of the basis functions, for files and reports.
pub const BASIS_NAMES: [&str; BASIS_LEN] = ["1", "a_y", "|a_y|", "a_y*|a_y|", "w", "|w|"];

/// Below this forward speed the sideslip angle is faded out (m/s): atan(v_y / v) is
/// ill-defined at rest.
pub const SIDESLIP_MIN_SPEED_MPS: f64 = 0.2;

/// The basis φ(v, w) (see the module docs).
pub fn basis(v: f64, w: f64) -> [f64; BASIS_LEN] {
    let ay = v * w;
    [1.0, ay, ay.abs(), ay * ay.abs(), w, w.abs()]
}

/// The ICR model: each coordinate's coefficients on [`basis`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlipModel {
    /// x_v, the longitudinal position of the ICRs (m, + forward).
    pub x_icr_m: [f64; BASIS_LEN],
    /// y_l, the left track's ICR (m, + left).
    pub y_left_m: [f64; BASIS_LEN],
    /// y_r, the right track's ICR (m, + left; negative on a normal chassis).
    pub y_right_m: [f64; BASIS_LEN],
}

/// One evaluation of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Icr {
    pub x: f64,
    pub y_left: f64,
    pub y_right: f64,
}

fn dot(c: &[f64; BASIS_LEN], phi: &[f64; BASIS_LEN]) -> f64 {
    c.iter().zip(phi).map(|(a, b)| a * b).sum()
}

impl SlipModel {
    /// A chassis whose tracks do not slip (Eq. 9): the track ICRs on the tracks, no drift.
    pub fn no_slip(gauge_m: f64) -> Self {
        let mut y_left_m = [0.0; BASIS_LEN];
        let mut y_right_m = [0.0; BASIS_LEN];
        y_left_m[0] = gauge_m / 2.0;
        y_right_m[0] = -gauge_m / 2.0;
        Self {
            x_icr_m: [0.0; BASIS_LEN],
            y_left_m,
            y_right_m,
        }
    }

    pub fn validate(&self, field: &'static str) -> Result<(), ControlError> {
        let all = self
            .x_icr_m
            .iter()
            .chain(&self.y_left_m)
            .chain(&self.y_right_m);
        if let Some(bad) = all.copied().find(|v| !v.is_finite()) {
            return Err(ControlError::Gain {
                section: None,
                field,
                index: 0,
                value: bad,
                expected: "finite coefficients",
            });
        }
        // The track ICRs must lie either side of the centre line at rest, or the inverse
        // kinematics would ask both belts to run the same way for a turn in place.
        if !(self.y_left_m[0] > 0.0 && self.y_right_m[0] < 0.0) {
            return Err(ControlError::Gain {
                section: None,
                field,
                index: 0,
                value: self.y_left_m[0] - self.y_right_m[0],
                expected: "y_left_m[0] > 0 > y_right_m[0] (the tracks' ICRs either side)",
            });
        }
        Ok(())
    }

    /// The ICRs for a chassis moving at forward speed `v` and yaw rate `w`.
    pub fn icr(&self, v: f64, w: f64) -> Icr {
        let phi = basis(v, w);
        Icr {
            x: dot(&self.x_icr_m, &phi),
            y_left: dot(&self.y_left_m, &phi),
            y_right: dot(&self.y_right_m, &phi),
        }
    }

    /// The predicted sideways speed v_y = −x_v w (m/s, + left).
    pub fn lateral_speed(&self, v: f64, w: f64) -> f64 {
        -dot(&self.x_icr_m, &basis(v, w)) * w
    }

    /// The predicted sideslip angle β = atan(v_y / v) (rad), faded out below
    /// [`SIDESLIP_MIN_SPEED_MPS`].
    pub fn sideslip(&self, v: f64, w: f64) -> f64 {
        (self.lateral_speed(v, w) / v.max(SIDESLIP_MIN_SPEED_MPS)).atan()
    }

    /// The rate of the predicted sideslip along a motion with accelerations `v_dot`, `w_dot`
    /// (rad/s).
    pub fn sideslip_rate(&self, v: f64, w: f64, v_dot: f64, w_dot: f64) -> f64 {
        let (dv, dw) = self.sideslip_partials(v, w);
        dv * v_dot + dw * w_dot
    }

    /// ∂β/∂v and ∂β/∂w (rad per m/s, rad per rad/s), differentiated in closed form (the
    /// anticipation asks for them 60 times a computation). At a kink of the basis (a_y = 0 or
    /// w = 0) |·| is taken as flat, as a central difference across it gives.
    pub fn sideslip_partials(&self, v: f64, w: f64) -> (f64, f64) {
        let c = &self.x_icr_m;
        let ay = v * w;
        let sgn = |x: f64| if x == 0.0 { 0.0 } else { x.signum() };
        let x = dot(c, &basis(v, w));
        // ∂x_v/∂a_y, and ∂x_v/∂w at a fixed a_y.
        let x_ay = c[1] + c[2] * sgn(ay) + c[3] * 2.0 * ay.abs();
        let x_w_direct = c[4] + c[5] * sgn(w);
        let (x_v, x_w) = (x_ay * w, x_ay * v + x_w_direct);
        // v_y = −x w and its partials.
        let vy = -x * w;
        let (vy_v, vy_w) = (-x_v * w, -(x_w * w + x));
        let (vm, vm_v) = if v > SIDESLIP_MIN_SPEED_MPS {
            (v, 1.0)
        } else {
            (SIDESLIP_MIN_SPEED_MPS, 0.0)
        };
        let u = vy / vm;
        let datan = 1.0 / (1.0 + u * u);
        (
            datan * (vy_v * vm - vy * vm_v) / (vm * vm),
            datan * vy_w / vm,
        )
    }

    /// The belt speeds that give forward speed `v` and yaw rate `w` (the inverse kinematics).
    pub fn track_speeds(&self, v: f64, w: f64) -> TrackSpeeds {
        let icr = self.icr(v, w);
        TrackSpeeds {
            left: v - w * icr.y_left,
            right: v - w * icr.y_right,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_slip_is_the_unicycle() {
        let m = SlipModel::no_slip(1.0);
        let t = m.track_speeds(0.8, 0.5);
        assert!((t.left - 0.55).abs() < 1e-12 && (t.right - 1.05).abs() < 1e-12);
        assert_eq!(m.lateral_speed(0.8, 0.5), 0.0);
        assert_eq!(m.sideslip(0.8, 0.5), 0.0);
    }

    #[test]
    fn drift_outwards_gives_a_negative_sideslip_in_a_left_turn() {
        let mut m = SlipModel::no_slip(1.0);
        m.x_icr_m[2] = 0.1; // x_v = 0.1 |a_y|
        let (v, w) = (0.88, 1.0);
        assert!((m.lateral_speed(v, w) + 0.1 * 0.88).abs() < 1e-12);
        assert!(m.sideslip(v, w) < 0.0);
        // The rate by differences matches the analytic one: β = atan(−0.1 v w² / v).
        let analytic = -0.2 * w / (1.0 + (0.1 * w * w).powi(2));
        assert!((m.sideslip_rate(v, w, 0.0, 1.0) - analytic).abs() < 1e-6);
    }
    #[test]
    fn closed_form_partials_match_central_differences() {
        let mut m = SlipModel::no_slip(1.0);
        m.x_icr_m = [0.01, 0.05, 0.12, -0.03, 0.02, 0.04];
        let h = 1e-6;
        for &(v, w) in &[
            (0.88, 1.0),
            (0.5, -0.7),
            (0.1, 0.9),
            (0.88, -0.05),
            (0.3, 2.0),
        ] {
            let (dv, dw) = m.sideslip_partials(v, w);
            let fd_v = (m.sideslip(v + h, w) - m.sideslip(v - h, w)) / (2.0 * h);
            let fd_w = (m.sideslip(v, w + h) - m.sideslip(v, w - h)) / (2.0 * h);
            assert!(
                (dv - fd_v).abs() < 1e-7,
                "∂β/∂v at ({v}, {w}): {dv} vs {fd_v}"
            );
            assert!(
                (dw - fd_w).abs() < 1e-7,
                "∂β/∂w at ({v}, {w}): {dw} vs {fd_w}"
            );
        }
        // On a straight the kinks of |w| and |a_y| add nothing (w |w| is flat at 0); a central
        // difference across them is off by O(h).
        let (dv, dw) = m.sideslip_partials(0.88, 0.0);
        let fd_w = (m.sideslip(0.88, h) - m.sideslip(0.88, -h)) / (2.0 * h);
        assert!(
            dv.abs() < 1e-12 && (dw - fd_w).abs() < 1e-6,
            "{dv} {dw} {fd_w}"
        );
    }
}
