//! The chassis' sliding-mode controller, Eq. 8–11, after reference \[6\] of the paper (Chung, Bui,
//! Nguyen and Kim, KSME Int. J. 18(7), 2004: a welding mobile robot whose welding point sits
//! a distance l to the side of the wheel axis' centre).
//!
//! # Errors (Fig. 13)
//!
//! The tracked point W is at lateral offset l (to the left) from the chassis origin C:
//! W = C + l n(φ), n(φ) = (−sin φ, cos φ). Its reference is the same offset from the
//! reference pose, W_R = C_R + l n(φ_R), which moves along φ_R at V = v_R − l w_R. Then
//!
//! ```text
//! [e1 e2]ᵀ = T_z(φ) (W_R − W),   e3 = φ_R − φ          (T_z: world → chassis rotation)
//! ė1 = (e2 + l) w − v + V cos e3
//! ė2 = −e1 w + V sin e3
//! ė3 = w_R − w
//! ```
//!
//! The (e2 + l) of Eq. 10 comes from here. **l = 0 is the default**: Fig. 13 tracks the
//! chassis' C.G. (here its geometric centre, where the arm base stands), and nothing on this
//! robot needs to follow the path at a side offset. Any l keeps the derivation below exact.
//!
//! # Surfaces (Eq. 8) and the control law (Eq. 10)
//!
//! ```text
//! σ  = ė2 + k2 e2
//! s1 = ė1 + k1 e1 + sgn(e1) |σ|
//! s2 = ė3 + k3 e3 + σ
//! ```
//!
//! Differentiating along Eq. 9 (v̇ = a_v − f1, ẇ = a_w − f2 for commanded accelerations a)
//! gives, with c = sgn(e1) sgn(σ),
//!
//! ```text
//! ṡ1 = −v̇ + (e2 + l − c e1) ẇ + r1,   r1 = β1 + k1 ė1 + c (β2 + k2 ė2)
//! ṡ2 = −(1 + e1) ẇ + r2,              r2 = ẇ_R + k3 ė3 + β2 + k2 ė2
//! β1 = ė2 w + V̇ cos e3 − V ė3 sin e3  (the rest of ë1)
//! β2 = −ė1 w + V̇ sin e3 + V ė3 cos e3 (the rest of ë2)
//! ```
//!
//! and the law solves ṡ_i = −Q_i s_i − P_i sat(s_i/Φ_i) for a:
//!
//! ```text
//! a_w = (r2 + Q2 s2 + P2 sat(s2/Φ2)) / (1 + e1)
//! a_v = r1 + Q1 s1 + P1 sat(s1/Φ1) + (e2 + l − c e1) a_w
//! u   = a − ż_R   (the input of Eq. 9, ż_R = [V̇, ẇ_R])
//! ```
//!
//! so that ṡ = −Q s − P sat(s/Φ) + f̃ (Eq. 11) with f̃1 = f1 − (e2 + l − c e1) f2,
//! f̃2 = (1 + e1) f2. With l = 0 and small errors f̃ ≈ f, and P_i ≥ f_mi is the paper's
//! condition; with l ≠ 0 it becomes P1 ≥ f_m1 + |l| f_m2.
//!
//! This is Eq. 10 term by term — Q s + P sgn s, then [ė2 w + (e2 + l) ẇ − v_R ė3 sin e3],
//! then [k1 ė1 + sgn(e1)(…), k3 ė3 + ë2 + k2 ė2], then the reference terms — with three
//! differences, each needed for Eq. 11 to hold exactly: (i) the ẇ inside the first row and the
//! ẇ hidden in ë2 are the *commanded* a_w, solved together with a_v (the printed law uses the
//! measured ẇ, which is not known at the instant it is applied); (ii) d|σ|/dt = sgn(σ) σ̇,
//! where the paper prints |σ̇|; (iii) the reference terms reduce to V̇ cos e3 in a_v and ẇ_R in
//! a_w (the paper's last column, written with world-frame reference velocities v_dx, v_dy,
//! carries −ẇ_d in u2, which has the wrong sign for Eq. 9 as printed).
//!
//! # Two smoothings, both switchable off
//!
//! * `boundary_layer` Φ: sat(s/Φ) for sgn(s), as for the arm (see [`super::arm`]); 0 gives
//!   the sign function.
//! * `sign_width_e1_m` ε: sgn(e1) inside s1 becomes sat(e1/ε). With the bare sign, s1 jumps by
//!   2|σ| whenever e1 changes sign, which makes e1 = 0 a second, discontinuous switching
//!   surface and the commanded acceleration chatter around it. With sat(e1/ε), s1 is
//!   continuous and its derivative gains the known term |σ| ė1/ε inside |e1| < ε (added to r1).
//!   0 gives the paper's sgn(e1).
//!
//! # To the tracks
//!
//! The law commands accelerations (Eq. 9 is an acceleration-level model). A plant that takes
//! track speeds gets them from [`SpeedIntegrator`]: z_cmd += a Δt each control period, then
//! v_l = v − w·gauge/2, v_r = v + w·gauge/2.

use serde::{Deserialize, Serialize};

use super::arm::sat;
use super::error::ControlError;
use super::slip::SlipModel;
use crate::angle::wrap_angle;
use crate::plan::ChassisReference;

/// Gains of Eq. 8 and Eq. 10 (scenario `[chassis.smc]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ChassisSmcGains {
    /// Slope of e1 on s1 (1/s).
    pub k1: f64,
    /// Slope of e2 in σ (1/s).
    pub k2: f64,
    /// Slope of e3 on s2 (1/s).
    pub k3: f64,
    /// Q1: proportional reaching gain on s1 (1/s), > 0.
    pub q1: f64,
    /// Q2: proportional reaching gain on s2 (1/s), > 0.
    pub q2: f64,
    /// P1: switching gain on s1 (m/s²); must be ≥ the disturbance bound f_m1.
    pub p1: f64,
    /// P2: switching gain on s2 (rad/s²); must be ≥ the disturbance bound f_m2.
    pub p2: f64,
    /// Φ1 (m/s) and Φ2 (rad/s, s2's units): the boundary layers of s1 and s2; 0 selects the
    /// sign function.
    pub boundary_layer: [f64; 2],
    /// l: lateral offset (m, + left) of the tracked point from the chassis origin.
    pub offset_l_m: f64,
    /// ε: width of sgn(e1) inside s1 (m); 0 keeps the paper's sign function.
    pub sign_width_e1_m: f64,
}

impl Default for ChassisSmcGains {
    /// Design: k1 = 10 1/s puts e1's time constant on the surface at 0.1 s (settled in about
    /// 0.4 s, the paper's figure taken as the specification); k2 = 60 1/s and k3 = 10 1/s give
    /// the lateral error on the surface ë2 + (V + k3) ė2 + k2 V e2 ≈ 0, at V = 0.88 m/s poles
    /// −5.4 ± 4.8j (about 0.75 s to settle; a non-holonomic chassis corrects a lateral error only
    /// by turning). Q = 20 1/s reaches the surface in ≈ 50 ms. P = 1.5 × the default
    /// disturbance bounds of [`crate::modelsim::Disturbances`]; Φ so that P/Φ ≈ 30–45 1/s.
    fn default() -> Self {
        Self {
            k1: 10.0,
            k2: 60.0,
            k3: 10.0,
            q1: 20.0,
            q2: 20.0,
            p1: 0.3,
            p2: 0.45,
            boundary_layer: [0.01, 0.01],
            offset_l_m: 0.0,
            sign_width_e1_m: 0.005,
        }
    }
}

impl ChassisSmcGains {
    /// Gains for a skid-steered plant (scenario `[chassis.physics_smc]`). Design rule: keep
    /// the SMC's bandwidth well below the lag between a commanded twist and the course it
    /// produces, and its corrections within the drives' spare acceleration. On the Rapier
    /// plant that lag is τ ≈ 0.1 s: the twist loop's τ ≈ 0.05 s (see [`TwistLoopGains`]) plus
    /// the 50 ms filter on the sideslip that the course is computed from. The defaults' Q =
    /// 20 1/s would lose atan(Qτ) ≈ 63° of phase to it; here Q·τ = 0.4 (22°):
    ///
    /// * Q1 = Q2 = 1/(2.5 τ) = 4 1/s;
    /// * k1 = k3 = Q/2 = 2 1/s: the error slopes an octave below the reaching rate;
    /// * k2 = (V + k3)² / (4V) = 2.36 1/s at V = 0.88 m/s: the lateral error on the surface,
    ///   ë2 + (V + k3) ė2 + k2 V e2 = 0, critically damped;
    /// * P as the defaults (the disturbance bounds do not change), Φ = P/Q, so that the
    ///   boundary layer's slope P/Φ is no stiffer than Q;
    /// * ε = 50 mm: the e1 loop's extra stiffness |σ|/ε stays near k1 for |σ| ≈ 0.1 m/s, the
    ///   lateral rates of a corner entry with slip.
    ///
    /// A correction of a 5 cm lateral error then asks ≈ Q k2 e2 ≈ 0.5 m/s² of the tracks,
    /// inside the ≈ 1.4 m/s² the drives have beyond what trajectory II itself asks.
    pub fn physics() -> Self {
        let (q, k, v) = (4.0, 2.0, 0.88);
        let d = Self::default();
        Self {
            k1: k,
            k2: (v + k) * (v + k) / (4.0 * v),
            k3: k,
            q1: q,
            q2: q,
            boundary_layer: [d.p1 / q, d.p2 / q],
            sign_width_e1_m: 0.05,
            ..d
        }
    }

    pub fn validate(&self) -> Result<(), ControlError> {
        let positive = [
            ("k1", self.k1),
            ("k2", self.k2),
            ("k3", self.k3),
            ("q1", self.q1),
            ("q2", self.q2),
            ("p1", self.p1),
            ("p2", self.p2),
        ];
        for (field, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err(ControlError::Gain {
                    section: None,
                    field,
                    index: 0,
                    value,
                    expected: "> 0",
                });
            }
        }
        let non_negative = [
            ("boundary_layer", 0, self.boundary_layer[0]),
            ("boundary_layer", 1, self.boundary_layer[1]),
            ("sign_width_e1_m", 0, self.sign_width_e1_m),
        ];
        for (field, index, value) in non_negative {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(ControlError::Gain {
                    section: None,
                    field,
                    index,
                    value,
                    expected: "≥ 0",
                });
            }
        }
        if !self.offset_l_m.is_finite() {
            return Err(ControlError::Gain {
                section: None,
                field: "offset_l_m",
                index: 0,
                value: self.offset_l_m,
                expected: "a finite length",
            });
        }
        Ok(())
    }

    /// The Lyapunov condition of Eq. 11 for disturbance bounds (f_m1, f_m2), at zero error:
    /// P1 ≥ f_m1 + |l| f_m2 and P2 ≥ f_m2.
    pub fn check_disturbance_bound(&self, f_max: [f64; 2]) -> Result<(), ControlError> {
        let need = [f_max[0] + self.offset_l_m.abs() * f_max[1], f_max[1]];
        for (i, (p, need)) in [self.p1, self.p2].into_iter().zip(need).enumerate() {
            if p < need {
                return Err(ControlError::DisturbanceBound {
                    section: None,
                    index: i + 1,
                    p,
                    needed: need,
                });
            }
        }
        Ok(())
    }
}

/// Measured chassis state: pose of the chassis origin and its forward speed and yaw rate, as
/// both plants report it and the chassis SMC's errors (Eq. 8) read it.
///
/// First order only; [`crate::plan::ChassisMotion`] is the motion to second order (with the
/// accelerations and the sideways drift) that the joint reference's IK derivatives need, built
/// from this state where the arm compensates the measured chassis.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ChassisState {
    pub x: f64,
    pub y: f64,
    pub phi: f64,
    pub v: f64,
    pub w: f64,
}

/// Left and right track speeds (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TrackSpeeds {
    pub left: f64,
    pub right: f64,
}

impl TrackSpeeds {
    /// Skid-steer kinematics: v_l = v − w·gauge/2, v_r = v + w·gauge/2.
    pub fn from_twist(v: f64, w: f64, gauge: f64) -> Self {
        Self {
            left: v - 0.5 * w * gauge,
            right: v + 0.5 * w * gauge,
        }
    }
}

/// One evaluation of Eq. 8–10.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ChassisSmcOutput {
    /// e1, e2 (m), e3 (rad).
    pub e: [f64; 3],
    pub e_dot: [f64; 3],
    pub s: [f64; 2],
    /// Commanded accelerations [v̇ (m/s²), ẇ (rad/s²)].
    pub accel: [f64; 2],
    /// u of Eq. 9: accel − ż_R.
    pub u: [f64; 2],
}

/// Smallest value used for 1 + e1 when dividing by it (the law is meant for |e1| ≪ 1 m).
const MIN_ONE_PLUS_E1: f64 = 0.1;

/// The chassis controller: stateless, the gains only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChassisSmc {
    pub gains: ChassisSmcGains,
}

impl ChassisSmc {
    pub fn new(gains: ChassisSmcGains) -> Result<Self, ControlError> {
        gains.validate()?;
        Ok(Self { gains })
    }

    /// Errors and their rates for the tracked point (see the module docs).
    pub fn errors(&self, x: &ChassisState, r: &ChassisReference) -> ([f64; 3], [f64; 3]) {
        let l = self.gains.offset_l_m;
        let (sr, cr) = r.phi.sin_cos();
        let (s, c) = x.phi.sin_cos();
        let dx = (r.x - l * sr) - (x.x - l * s);
        let dy = (r.y + l * cr) - (x.y + l * c);
        let e1 = c * dx + s * dy;
        let e2 = -s * dx + c * dy;
        let e3 = wrap_angle(r.phi - x.phi);
        let big_v = r.v - l * r.w;
        let e1d = (e2 + l) * x.w - x.v + big_v * e3.cos();
        let e2d = -e1 * x.w + big_v * e3.sin();
        let e3d = r.w - x.w;
        ([e1, e2, e3], [e1d, e2d, e3d])
    }

    pub fn update(&self, x: &ChassisState, r: &ChassisReference) -> ChassisSmcOutput {
        let g = &self.gains;
        let l = g.offset_l_m;
        let ([e1, e2, e3], [e1d, e2d, e3d]) = self.errors(x, r);
        let big_v = r.v - l * r.w;
        let big_v_dot = r.v_dot - l * r.w_dot;
        let (sin3, cos3) = e3.sin_cos();
        let sigma = e2d + g.k2 * e2;
        let sgn_e1 = sat(e1, g.sign_width_e1_m);
        let s1 = e1d + g.k1 * e1 + sgn_e1 * sigma.abs();
        let s2 = e3d + g.k3 * e3 + sigma;
        let beta1 = e2d * x.w + big_v_dot * cos3 - big_v * e3d * sin3;
        let beta2 = -e1d * x.w + big_v_dot * sin3 + big_v * e3d * cos3;
        let c = sgn_e1 * sat(sigma, 0.0);
        let inside = g.sign_width_e1_m > 0.0 && e1.abs() < g.sign_width_e1_m;
        let layer_rate = if inside {
            e1d / g.sign_width_e1_m * sigma.abs()
        } else {
            0.0
        };
        let r1 = beta1 + g.k1 * e1d + c * (beta2 + g.k2 * e2d) + layer_rate;
        let r2 = r.w_dot + g.k3 * e3d + beta2 + g.k2 * e2d;
        let rho1 = g.q1 * s1 + g.p1 * sat(s1, g.boundary_layer[0]);
        let rho2 = g.q2 * s2 + g.p2 * sat(s2, g.boundary_layer[1]);
        let a_w = (r2 + rho2) / (1.0 + e1).max(MIN_ONE_PLUS_E1);
        let a_v = r1 + rho1 + (e2 + l - c * e1) * a_w;
        ChassisSmcOutput {
            e: [e1, e2, e3],
            e_dot: [e1d, e2d, e3d],
            s: [s1, s2],
            accel: [a_v, a_w],
            u: [a_v - big_v_dot, a_w - r.w_dot],
        }
    }
}

/// How far the integrated speed command may lead the measured speed (m/s): a quarter of a
/// second at the drives' 2 m/s² is 0.5 m/s; 0.3 m/s leaves room for ramps and corrections.
pub const LEASH_V_MPS: f64 = 0.3;
/// The same for the yaw rate (rad/s): 0.3 m/s of differential track speed on the 1.05 m gauge
/// is ≈ 0.57 rad/s.
pub const LEASH_W_RPS: f64 = 0.6;

/// Turns the commanded accelerations into track speed commands for a plant with speed-
/// controlled tracks: the commanded twist is integrated once per control period.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SpeedIntegrator {
    pub v: f64,
    pub w: f64,
}

impl SpeedIntegrator {
    /// Starts from the measured twist (no jump at the first command).
    pub fn start(state: &ChassisState) -> Self {
        Self {
            v: state.v,
            w: state.w,
        }
    }

    /// Advances by one control period and returns the track speeds to command.
    pub fn step(&mut self, accel: [f64; 2], dt: f64, gauge: f64) -> TrackSpeeds {
        self.v += accel[0] * dt;
        self.w += accel[1] * dt;
        TrackSpeeds::from_twist(self.v, self.w, gauge)
    }

    /// As [`Self::step`], but the integrated twist is kept within a leash of the measured
    /// one. A real drive lags its command (acceleration and force limits) and a skid-steered
    /// chassis turns slower than its track speeds say; integrating the commanded
    /// acceleration open-loop then winds up (the command runs away from the motion and the
    /// loop goes unstable). On a plant that follows its command, as Eq. 9 assumes, the leash
    /// never acts.
    pub fn step_leashed(
        &mut self,
        accel: [f64; 2],
        dt: f64,
        gauge: f64,
        measured: &ChassisState,
    ) -> TrackSpeeds {
        self.advance_leashed(accel, dt, measured);
        TrackSpeeds::from_twist(self.v, self.w, gauge)
    }

    fn advance_leashed(&mut self, accel: [f64; 2], dt: f64, measured: &ChassisState) {
        self.v = (self.v + accel[0] * dt).clamp(measured.v - LEASH_V_MPS, measured.v + LEASH_V_MPS);
        self.w = (self.w + accel[1] * dt).clamp(measured.w - LEASH_W_RPS, measured.w + LEASH_W_RPS);
    }
}

/// Gains of the twist loop ([`TwistLoop`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TwistLoopGains {
    /// Proportional gain on the twist error [v, w] (dimensionless: track-speed command per
    /// unit of twist error, on top of the feed-forward).
    pub kp: [f64; 2],
    /// Integral time (s); the integral removes what the slip model gets wrong in steady motion.
    pub ti_s: [f64; 2],
    /// Bound on the integral's correction [m/s, rad/s]: the slip model's error it may cover.
    pub i_max: [f64; 2],
    /// The track drives' acceleration limit (m/s²): the track commands change at most this
    /// fast, both by the same fraction of their wanted change, so that a change the drives
    /// cannot make at once keeps its mix of speed and yaw rate. A drive that ramps each
    /// track on its own would, when asked to speed up and turn harder at the same time,
    /// spend its whole ramp on the turn and none on the speed. 0: no limit.
    pub track_accel_mps2: f64,
    /// How far the desired twist may lead the measured one [m/s, rad/s]. The feedback
    /// multiplies a lead by 1 + kp, so a loose leash winds the command up when the drives
    /// cannot keep up.
    pub leash: [f64; 2],
}

impl Default for TwistLoopGains {
    /// Design: the Rapier chassis answers a track-speed step with a lag of τ ≈ 0.05 s (its
    /// yaw rate, and its speed in a turn, settle on the Coulomb balance of the track stations' slip).
    /// kp = 2 cuts that lag to τ/(1 + kp) ≈ 17 ms, 3× faster than the SMC's reaching rate
    /// Q = 20 1/s, so Eq. 9's ż = u + ż_R holds at the SMC's time scale. ti = 0.1 s (2τ) puts
    /// the integral's zero below the loop's corner. i_max: the skid factor varies by ±8 %
    /// with the arm's pose and the speed (1.53 … 1.68 measured), and a turning chassis runs
    /// up to 7 % slower than its tracks' mean; at 0.88 m/s and 1.02 rad/s (trajectory II's
    /// corners) that is 0.06 m/s and 0.08 rad/s, doubled. track_accel_mps2: the Rapier
    /// plant's drive limit (`PlantConfig::track_max_accel_mps2`; the mission copies the
    /// scenario's value).
    fn default() -> Self {
        Self {
            kp: [2.0, 2.0],
            ti_s: [0.1, 0.1],
            i_max: [0.12, 0.16],
            track_accel_mps2: 4.0,
            leash: [0.1, 0.2],
        }
    }
}

impl TwistLoopGains {
    pub fn validate(&self) -> Result<(), ControlError> {
        let fields = [
            ("kp", self.kp, "≥ 0", 0.0),
            ("ti_s", self.ti_s, "> 0", f64::MIN_POSITIVE),
            ("i_max", self.i_max, "≥ 0", 0.0),
            ("leash", self.leash, "> 0", f64::MIN_POSITIVE),
        ];
        for (field, values, expected, min) in fields {
            for (index, value) in values.into_iter().enumerate() {
                if !(value >= min && value.is_finite()) {
                    return Err(ControlError::Gain {
                        section: None,
                        field,
                        index,
                        value,
                        expected,
                    });
                }
            }
        }
        if !(self.track_accel_mps2 >= 0.0 && self.track_accel_mps2.is_finite()) {
            return Err(ControlError::Gain {
                section: None,
                field: "track_accel_mps2",
                index: 0,
                value: self.track_accel_mps2,
                expected: "≥ 0",
            });
        }
        Ok(())
    }
}

/// The inner loop between the SMC and a plant whose tracks slip: it turns the commanded
/// accelerations into track speed commands so that the chassis' measured twist follows
/// them, as Eq. 9 assumes.
///
/// The desired twist z_d integrates the SMC's accelerations ([`SpeedIntegrator`], leashed to
/// the measured twist). The track speeds are the slip model's inverse of
/// z_d + kp (z_d − z) + ∫(z_d − z)/ti: the slip model is the skid factor χ inside
/// `gauge` (a yaw rate w needs tracks χ·gauge·w apart), so z_d carries the reference's
/// curvature through it as a feed-forward; the feedback closes on the measured speed and yaw
/// rate, so the chassis follows z_d whatever χ's error and the longitudinal slip in a turn.
/// On a plant that follows its tracks exactly the feedback stays at zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TwistLoop {
    pub desired: SpeedIntegrator,
    /// The integral's correction [m/s, rad/s].
    pub integral: [f64; 2],
    /// The last track command.
    pub tracks: TrackSpeeds,
    gains: TwistLoopGains,
}

impl TwistLoop {
    /// Starts from the measured twist with an empty integral.
    pub fn start(state: &ChassisState, gains: TwistLoopGains, slip: &SlipModel) -> Self {
        Self {
            desired: SpeedIntegrator::start(state),
            integral: [0.0; 2],
            tracks: slip.track_speeds(state.v, state.w),
            gains,
        }
    }

    /// One control period: the track speeds to command.
    ///
    /// `accel` are the SMC's accelerations of the chassis' course (speed along the course and
    /// course rate), `measured` the measured chassis along its course
    /// ([`SideslipFeedForward::course_of`]: its `w` is the course rate) and `ff` the sideslip
    /// fed forward: the body must turn at the course rate less the sideslip's rate, and run at
    /// the course speed times cos β.
    pub fn step(
        &mut self,
        accel: [f64; 2],
        dt: f64,
        slip: &SlipModel,
        measured: &ChassisState,
        ff: &SideslipFeedForward,
    ) -> TrackSpeeds {
        let g = self.gains;
        let d = &mut self.desired;
        let w_course = measured.w;
        d.v = (d.v + accel[0] * dt).clamp(measured.v - g.leash[0], measured.v + g.leash[0]);
        d.w = (d.w + accel[1] * dt).clamp(w_course - g.leash[1], w_course + g.leash[1]);
        let err = [d.v - measured.v, d.w - w_course];
        let cmd: [f64; 2] = std::array::from_fn(|i| g.kp[i] * err[i] + self.integral[i]);
        let cos_beta = ff.angle.cos();
        let want = slip.track_speeds(
            (self.desired.v + cmd[0]) * cos_beta,
            self.desired.w - ff.rate + cmd[1],
        );
        let (dl, dr) = (want.left - self.tracks.left, want.right - self.tracks.right);
        let room = g.track_accel_mps2 * dt;
        let scale = if g.track_accel_mps2 > 0.0 && dl.abs().max(dr.abs()) > room {
            room / dl.abs().max(dr.abs())
        } else {
            1.0
        };
        self.tracks = TrackSpeeds {
            left: self.tracks.left + scale * dl,
            right: self.tracks.right + scale * dr,
        };
        // Anti-windup: the integral stands still while the drives are at their limit.
        if scale == 1.0 {
            for i in 0..2 {
                let lim = g.i_max[i];
                self.integral[i] = (self.integral[i] + err[i] * dt / g.ti_s[i]).clamp(-lim, lim);
            }
        }
        self.tracks
    }
}

/// The slip model's sideslip along the chassis reference: what the body's heading must lead
/// (or lag) the course by, and how fast that changes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SideslipFeedForward {
    /// β (rad): course = heading + β.
    pub angle: f64,
    /// β̇ (rad/s).
    pub rate: f64,
}

impl SideslipFeedForward {
    /// The chassis seen along the course this sideslip gives it: heading + β, the speed
    /// along that course whose forward part is the measured forward speed, and the course's
    /// rate, the yaw rate + β̇.
    pub fn course_of(&self, state: &ChassisState) -> ChassisState {
        ChassisState {
            phi: state.phi + self.angle,
            v: state.v / self.angle.cos(),
            w: state.w + self.rate,
            ..*state
        }
    }

    /// The sideslip along the reference when the body anticipates it: a skid-steered chassis
    /// that turns harder drifts more (β = β(v, w), ∂β/∂w < 0), so for its course to turn at
    /// the reference's w_R the body must turn at w_b with
    ///
    /// ```text
    /// w_b + ∂β/∂w ẇ_b + ∂β/∂v v̇_R = w_R,   i.e.   c ẇ_b = w_b − w_R + ∂β/∂v v̇_R,  c = −∂β/∂w ≥ 0,
    /// ```
    ///
    /// whose bounded solution is anticipatory: w_b is w_R averaged over the next few c (≈ 0.2 s
    /// in a corner, 0 on a straight), so the body starts to turn before the path does. It is
    /// integrated backwards from `horizon_s` ahead (where w_b = w_R) to `t` in steps of
    /// `step_s` with the implicit Euler rule (stable for any c ≥ 0). `reference(τ)` is the
    /// chassis reference at time τ ≥ t. The result: β = β(v_R, w_b) and β̇ = w_R − w_b.
    pub fn anticipating(
        slip: &SlipModel,
        t: f64,
        horizon_s: f64,
        step_s: f64,
        reference: &dyn Fn(f64) -> ChassisReference,
    ) -> Self {
        let n = Self::anticipation_steps(horizon_s, step_s);
        Self::anticipating_at_nodes(slip, step_s, n, |k| reference(t + k as f64 * step_s))
    }

    /// How many integration steps of `step_s` the anticipation takes to look `horizon_s` ahead.
    pub fn anticipation_steps(horizon_s: f64, step_s: f64) -> usize {
        (horizon_s / step_s).ceil().max(1.0) as usize
    }

    /// [`Self::anticipating`] with the reference given at its integration nodes: `node(k)` is
    /// the reference `k` steps of `step_s` ahead (k = 0 now, up to `n`), each asked for once,
    /// so that a caller can keep them from one computation to the next.
    pub fn anticipating_at_nodes(
        slip: &SlipModel,
        step_s: f64,
        n: usize,
        mut node: impl FnMut(usize) -> ChassisReference,
    ) -> Self {
        let now = node(0);
        let mut w_b = node(n).w;
        for k in (0..n).rev() {
            let r = if k == 0 { now } else { node(k) };
            let (beta_v, beta_w) = slip.sideslip_partials(r.v, w_b);
            let c = (-beta_w).max(0.0);
            let target = r.w - beta_v * r.v_dot;
            w_b = (c * w_b + step_s * target) / (c + step_s);
        }
        Self {
            angle: slip.sideslip(now.v, w_b),
            rate: now.w - w_b,
        }
    }

    /// The model's sideslip at the reference's speed and yaw rate, and its rate along the
    /// reference's accelerations.
    pub fn along(slip: &SlipModel, r: &ChassisReference) -> Self {
        Self {
            angle: slip.sideslip(r.v, r.w),
            rate: slip.sideslip_rate(r.v, r.w, r.v_dot, r.w_dot),
        }
    }
}
