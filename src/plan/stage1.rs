//! Stage I of the mission as one plan: trajectory II (the chassis lap) with trajectory I (the
//! nozzle pass) on each of the four sides, the landmarks K1…K5 of Fig. 14, and the check
//! that the arm can do it all before anything runs.
//!
//! # Timeline
//!
//! ```text
//! Home ──ramp──► run-up ──► K1 ─ side 1 ─► K2 ─ side 2 ─► K3 ─ side 3 ─► K4 ─ side 4 ─► K5 ──ramp──► stop
//!        (arm in its carry pose)                  one lap at cruise speed
//! ```
//!
//! The chassis runs one lap of the closed path at cruise speed from K1 to K5 (K5 is K1's place
//! one lap later, where the mission sprays from the top). With [`ChassisStart::FromRest`] it
//! starts at rest at Home and ramps to cruise speed on the last straight before K1 that holds
//! the ramp whole, then runs up to K1 at cruise, so that it enters every corner at cruise
//! speed; with [`ChassisStart::Cruise`] the reference starts at K1 already at cruise speed
//! (the paper's Fig. 15 case). It ramps to rest after K5.
//!
//! On side i the arm leaves its carry pose at K(i), blends in joint space to the start of the
//! pass, runs the pass in the world at the nozzle speed, and blends back to the carry pose,
//! arriving exactly as the chassis reaches K(i+1): the arm and the chassis are in sync on
//! every edge. The pass is centred in time on the chassis passing the middle of side i's
//! straight (abeam the middle of the face), which keeps the nozzle's reach from the turret
//! symmetric. The blends last at least `approach_s` and `return_s`; the time left between two
//! passes is shared between them. With `[stage1] passes = "long_sides"` ([`PassSides`]) the
//! crib's ends (sides 2 and 4) get no pass and the arm stays in its carry pose from K2 to K3
//! and from K4 to K5. The lap runs at the scenario's chassis speed, or slower
//! where a small fire's short side leaves too little time for the shortest blends and the
//! half passes either side of its corner. Edge i is K(i) → K(i+1); Stage I is K1 → K5,
//! exactly one lap at cruise speed.
//!
//! A plan that would ask a joint for more than its rated speed or torque is slowed as a
//! whole (chassis and nozzle speeds × s, blend durations ÷ s) to the fastest s ≥
//! [`MIN_TIME_SCALE`] that keeps every limit; only a plan that breaks one even then, or one
//! the arm cannot reach at all, is refused.
//!
//! # Seams
//!
//! The carry pose is fixed in the chassis frame (q̇ = q̈ = 0). During the pass q_R, q̇_R, q̈_R
//! come from the analytic IK and its exact derivatives ([`super::joint_ref`]) with the chassis
//! reference motion compensated. The blends are quintics per joint that match q, q̇ and q̈ at
//! both ends, so q_R is C² over the whole run. With `[stage1] turret_blends =
//! "least_reaction"` the turret's part of each return and approach also gets the change of
//! [`super::turret_blend`], which vanishes with its rate and acceleration at both ends. The
//! chassis reference itself has continuous v̇_R and ẇ_R (sin² ramps, smoothstep curvature
//! transitions), so q̈_R is continuous inside the pass as well.

use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::chassis::{ChassisPathConfig, ChassisReference, ChassisTrajectory};
use super::end_spray::{EndSpray, SWEEP_LENGTH_M};
use super::error::PlanError;
use super::footprint::Footprint;
use super::joint_ref::{joint_reference, ChassisMotion, JointReference, NozzleTarget};
use super::nozzle::{NozzlePass, PassConfig, PassPath};
use super::profile::SpeedProfile;
use super::turret_blend::{TurretBlends, TurretShaping};
use crate::robot::kinematics::Q_NAMES;
use crate::robot::{ArmDynamics, IkError, RobotModel, Unreachable};

/// Where the chassis reference starts.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum ChassisStart {
    /// At rest at Home, reaching cruise speed at K1; in the paper's plan already on the last
    /// straight before K1 (the run-up), so that no corner is taken while it accelerates.
    #[default]
    FromRest,
    /// At K1, already at cruise speed (the paper's Fig. 15: "moving at constant velocity").
    Cruise,
}

/// Which timeline Stage I follows (scenario `[stage1] plan`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum PlanKind {
    /// The paper's: each pass centred abeam its face, the arm back in its carry pose at every
    /// K, one full lap K1 → K5, the top spray from the carry pose after K5.
    #[default]
    Paper,
    /// Planned for time ([`Stage1Plan`]'s "fast plan"): the passes placed along the lap by
    /// optimisation, one blend straight from each pass to the next, and the top spray begun
    /// during the last edge.
    Fast,
    /// The fast plan on a horseshoe instead of a lap: side 1's pass and a sweep of the +x end
    /// face with the nozzle led past it, round the +x end, side 3's pass and a sweep of the
    /// −x end face led past it ([`super::end_spray`]); Stage I runs from the corner before
    /// side 1 to the end of side 3, so the −x end's straight is not driven in it, nor the end
    /// faces' own passes made.
    Horseshoe,
}

impl PlanKind {
    /// The name a scenario gives it (`[stage1] plan`).
    pub fn name(self) -> &'static str {
        match self {
            PlanKind::Paper => "paper",
            PlanKind::Fast => "fast",
            PlanKind::Horseshoe => "horseshoe",
        }
    }

    /// Planned for time: one blend from each pass to the next, and the top spray begun during
    /// the last edge (the fast plan and the horseshoe).
    pub fn for_time(self) -> bool {
        matches!(self, PlanKind::Fast | PlanKind::Horseshoe)
    }
}

/// Which sides of the crib the paper's plan sweeps with a pass (scenario `[stage1] passes`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum PassSides {
    /// A pass on each of the four sides, the arm in its carry pose at every K (the paper's).
    #[default]
    EverySide,
    /// Passes on the long sides 1 and 3 only; the arm rests in its carry pose over the edges
    /// of the crib's ends (K2 → K3, K4 → K5), which on a small crib are almost all corner.
    /// Their approaches and returns are what reverses the turret while the chassis turns
    /// hardest (docs/lateral-error.md, "No passes on the crib's ends"). The lap, its speed, K1…K5 and the long
    /// sides' blends are the four-pass plan's; the ends are then sprayed only from the carry
    /// pose and the long passes' ends.
    LongSides,
}

/// How fast the lap runs (scenario `[stage1] pace`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum Pace {
    /// At the scenario's speeds (the paper's: 0.88 m/s and 1.4 m/s, chosen for 20A in 15 s),
    /// whatever the crib and the extinguisher.
    #[default]
    Fixed,
    /// Slowed as a whole (never sped up) until the charge lasts from the first pass, where
    /// the continuous valve opens, to the end of the top spray: the charge spread over the
    /// crib, as an operator paces an attack to the unit in hand, so that a smaller crib takes
    /// more agent per square metre. A lap that lasts that long already keeps the scenario's
    /// speeds. Stage II then has no agent in reserve, and the total counted from K1 runs past
    /// the discharge by the first pass's start. Over a tray it changes nothing: the sweeps
    /// already fill the discharge.
    Discharge,
}

/// `[stage1]`: the plan's timeline and the fast plan's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LayoutConfig {
    pub plan: PlanKind,
    /// Fast plan: the shortest joint-space blend from the end of one pass to the start of
    /// the next (s; the paper's plan takes a return and an approach, 0.8 s each).
    pub blend_s: f64,
    /// Fast plan: what a placed pass keeps in hand of the arm's reach along its line, ahead
    /// and behind the nozzle, for the chassis' errors that the compensation takes up (m).
    pub reach_margin_m: f64,
    /// The paper's plan: how the turret moves in the returns and approaches.
    pub turret_blends: TurretBlends,
    /// The paper's plan: which sides get a pass.
    pub passes: PassSides,
    /// How fast the lap runs: at the scenario's speeds, or paced to the discharge.
    pub pace: Pace,
    /// Horseshoe: how long each end-face sweep lasts (s).
    pub end_spray_s: f64,
    /// Horseshoe: how far beyond the end face the nozzle sweeps (m).
    pub end_spray_beyond_m: f64,
    /// Horseshoe: the sweep's middle, from the crib's long axis towards the long face far
    /// from the chassis (m).
    pub end_spray_offset_m: f64,
    /// Horseshoe: the shortest blend from a side's pass to its end-face sweep (s).
    pub end_spray_blend_s: f64,
    /// Horseshoe: the nozzle's height during the sweep (m).
    pub end_spray_height_m: f64,
    /// Horseshoe: the sweep's spray pitch below the outward horizontal (°; past 90°: back
    /// towards the turret).
    pub end_spray_pitch_deg: f64,
}

impl Default for LayoutConfig {
    fn default() -> Self {
        Self {
            plan: PlanKind::Paper,
            blend_s: 0.8,
            reach_margin_m: PASS_LEAD_MARGIN_M,
            turret_blends: TurretBlends::default(),
            passes: PassSides::default(),
            pace: Pace::default(),
            // The horseshoe's sweeps: chosen inputs, picked on the 20A Rapier run from a grid
            // (docs/horseshoe.md); not derived.
            end_spray_s: 0.5,
            end_spray_blend_s: 0.3,
            end_spray_beyond_m: 0.2,
            end_spray_offset_m: 0.4,
            end_spray_height_m: 1.1,
            end_spray_pitch_deg: 132.5,
        }
    }
}

impl LayoutConfig {
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(self.blend_s > 0.0 && self.blend_s.is_finite()) {
            return Err(PlanError::Invalid {
                field: "stage1.blend_s",
                value: self.blend_s,
                expected: "a finite time > 0 s",
            });
        }
        if !(self.reach_margin_m >= 0.0 && self.reach_margin_m <= 1.0) {
            return Err(PlanError::Invalid {
                field: "stage1.reach_margin_m",
                value: self.reach_margin_m,
                expected: "a distance in [0, 1] m",
            });
        }
        if self.passes != PassSides::EverySide && self.plan != PlanKind::Paper {
            return Err(PlanError::Layout {
                plan: self.plan,
                problem: "stage1.passes = \"long_sides\" is a setting of the paper's plan; the \
                          fast plan and the horseshoe place their own passes (set stage1.plan = \"paper\")"
                    .into(),
            });
        }
        for (field, value, lo, hi, expected) in [
            (
                "stage1.end_spray_s",
                self.end_spray_s,
                1e-3,
                5.0,
                "a time in (0, 5] s",
            ),
            (
                "stage1.end_spray_blend_s",
                self.end_spray_blend_s,
                1e-3,
                5.0,
                "a time in (0, 5] s",
            ),
            (
                "stage1.end_spray_beyond_m",
                self.end_spray_beyond_m,
                0.0,
                1.0,
                "a distance in [0, 1] m",
            ),
            (
                "stage1.end_spray_offset_m",
                self.end_spray_offset_m,
                -1.0,
                1.0,
                "a distance in [-1, 1] m",
            ),
            (
                "stage1.end_spray_height_m",
                self.end_spray_height_m,
                1e-3,
                3.0,
                "a height in (0, 3] m",
            ),
            (
                "stage1.end_spray_pitch_deg",
                self.end_spray_pitch_deg,
                0.0,
                180.0,
                "a spray pitch in [0°, 180°] below the outward horizontal",
            ),
        ] {
            if !(value >= lo && value <= hi) {
                return Err(PlanError::Invalid {
                    field,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// Everything Stage I's plan needs besides the robot and the fire.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Stage1Config {
    pub chassis: ChassisPathConfig,
    pub pass: PassConfig,
    pub start: ChassisStart,
    /// The timeline: the paper's (default) or the fast plan.
    pub layout: LayoutConfig,
    /// Point mass at the nozzle for the torque check (kg).
    pub payload_kg: f64,
    /// Gravitational acceleration for the torque check (m/s²).
    pub gravity_mps2: f64,
    /// A crib's end faces' bottom and top (m; the horseshoe's end-face sprays aim at them).
    pub crib_faces_z_m: Option<[f64; 2]>,
    /// With `[stage1] pace = "discharge"`: how long the valve may run from its first opening
    /// (the first pass's start) to the last K (s); the plan is slowed until that lasts this,
    /// if it is shorter. None: not paced.
    pub paced_valve_s: Option<f64>,
}

impl Stage1Config {
    /// The arm's dynamics the plan is checked with: the payload at the nozzle, the gravity.
    pub fn dynamics(&self, model: &RobotModel) -> ArmDynamics {
        let mut dynamics = ArmDynamics::new(model, self.payload_kg);
        dynamics.gravity = self.gravity_mps2;
        dynamics
    }
}

impl Default for Stage1Config {
    fn default() -> Self {
        Self {
            chassis: ChassisPathConfig::default(),
            pass: PassConfig::default(),
            start: ChassisStart::default(),
            layout: LayoutConfig::default(),
            payload_kg: 0.0,
            gravity_mps2: crate::robot::GRAVITY,
            crib_faces_z_m: None,
            paced_valve_s: None,
        }
    }
}

/// The slowest a plan may be made, as a fraction of the scenario's speeds, before a rate or
/// torque limit is reported as one no plan can keep.
pub const MIN_TIME_SCALE: f64 = 0.25;
/// The share of the spare time between two passes given to the next approach (the rest
/// lengthens the return before it). Half and half: both blends as gentle as the spare time
/// allows. A design choice, not a derived value: on the 20A Rapier run the share moves max e3
/// from 0.79° (all to the approach, but one cell then survives Stage I) through 0.98° (half)
/// to 1.18° (all to the return).
const SPARE_TO_APPROACH: f64 = 0.5;
/// What the nozzle keeps in hand of its reach along a pass line, for the chassis' errors that
/// the compensation takes up (m).
const PASS_LEAD_MARGIN_M: f64 = 0.15;
/// The fast plan's last return to the top spray's aim may last up to this many times its
/// shortest before a rate or torque limit is reported.
const FINISH_MAX_STRETCH: usize = 4;
/// The share of a joint's rated speed a pass placed by the fast plan may ask for: the rest is
/// left for the controller's corrections (a design choice).
const PLACED_RATE_SHARE: f64 = 0.9;
/// Step of the search for the range of a pass's offset along the lap (s of chassis time).
const OFFSET_STEP_S: f64 = 0.02;
/// The farthest a pass is moved from abeam its face's middle (s of chassis time).
const MAX_OFFSET_S: f64 = 3.0;
/// The horseshoe's passes' ranges are shrunk towards abeam in steps of 1/this.
const HORSESHOE_SHARE_STEPS: usize = 20;
/// Bisection steps for the fastest plan that keeps the limits (2⁻¹² of the range).
const TIME_SCALE_BISECTIONS: usize = 12;

/// The fastest plan `at` gives at a time scale in [[`MIN_TIME_SCALE`], 1], and, when it is
/// slowed, the limit the fastest failing scale broke. At the scenario's speeds (scale 1) a
/// plan that asks a joint for more than its rating is slowed down whole by one factor (time
/// scaling: q̇ scales with it, q̈ with its square) until it fits; the fastest such factor is
/// found by bisection. Class A laps and class B sweeps share it.
pub(crate) fn time_scaled<P>(
    at: impl Fn(f64) -> Result<P, PlanError>,
) -> Result<(P, Option<String>), PlanError> {
    let mut limit = match at(1.0) {
        Ok(plan) => return Ok((plan, None)),
        Err(e) if e.is_rate_limit() => e.to_string(),
        Err(e) => return Err(e),
    };
    let mut slow = at(MIN_TIME_SCALE).map_err(|e| match e {
        e if e.is_rate_limit() => PlanError::NoSlowerPlan {
            scale: MIN_TIME_SCALE,
            source: Box::new(e),
        },
        e => e,
    })?;
    let (mut lo, mut hi) = (MIN_TIME_SCALE, 1.0);
    for _ in 0..TIME_SCALE_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        match at(mid) {
            Ok(plan) => (slow, lo) = (plan, mid),
            Err(e) if e.is_rate_limit() => (limit, hi) = (e.to_string(), mid),
            Err(e) => return Err(e),
        }
    }
    Ok((slow, Some(limit)))
}

/// Fixed-point steps of [`paced`]; each takes the error in the paced time down by the share
/// the corners' transition lengths (∝ v²) add to it, well under 1 %.
const PACE_STEPS: usize = 6;

/// `plan`, slowed as a whole until the time from its first pass's start (where a continuous
/// valve opens) to the last K lasts `valve_s`; unchanged when it lasts that already or
/// longer. The plan's durations scale as 1/scale but for the corner transitions, whose
/// lengths follow v²: a few fixed-point steps take that up. A slower plan keeps every rate
/// and torque limit the faster one kept (rates scale with the scale, accelerations with its
/// square), down to [`MIN_TIME_SCALE`].
fn paced(
    mut plan: Stage1Plan,
    valve_s: f64,
    at: impl Fn(f64) -> Result<Stage1Plan, PlanError>,
) -> Result<Stage1Plan, PlanError> {
    let lasts = |p: &Stage1Plan| p.k[4].t - p.first_opening();
    if lasts(&plan) >= valve_s {
        return Ok(plan);
    }
    for _ in 0..PACE_STEPS {
        let scale = (plan.time_scale * lasts(&plan) / valve_s).max(MIN_TIME_SCALE);
        let slowed_by = plan.slowed_by.take();
        plan = at(scale)?;
        plan.slowed_by = slowed_by;
        if scale == MIN_TIME_SCALE || (lasts(&plan) - valve_s).abs() < 1e-4 {
            break;
        }
    }
    plan.paced_valve_s = Some(valve_s);
    Ok(plan)
}

/// Sampling step of the pre-run check of the arm reference.
pub const CHECK_STEP_S: f64 = 0.005;

/// A named point of the chassis path, with the time the reference passes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Landmark {
    pub name: String,
    pub s: f64,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub phi: f64,
}

/// The arm's timeline on one side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SideTiming {
    pub side: usize,
    /// The chassis reference passes K(side): the approach starts.
    pub t_k: f64,
    pub t_pass_start: f64,
    pub t_pass_end: f64,
    /// Back in the carry pose.
    pub t_return_end: f64,
    /// Whether the side gets its pass ([`PassSides`]); a side without one has all four
    /// times at K(side), and the arm rests in its carry pose until the next K.
    pub sprayed: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "phase", content = "side", rename_all = "snake_case")]
pub enum ArmPhase {
    Carry,
    Approach(usize),
    Pass(usize),
    Return(usize),
}

impl std::fmt::Display for ArmPhase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArmPhase::Carry => write!(f, "carry pose"),
            ArmPhase::Approach(i) => write!(f, "trajectory I, side {i}, approach"),
            ArmPhase::Pass(i) => write!(f, "trajectory I, side {i}, pass"),
            ArmPhase::Return(i) => write!(f, "trajectory I, side {i}, return"),
        }
    }
}

/// The arm reference at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSample {
    pub phase: ArmPhase,
    pub joint: JointReference,
    /// The world nozzle point the pass asks for (None outside a pass).
    pub nozzle_target: Option<Vector3<f64>>,
}

/// Quintic in time per joint, matching position, velocity and acceleration at both ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    pub t0: f64,
    pub duration: f64,
    c: [Vector4<f64>; 6],
}

impl Quintic {
    pub fn new(t0: f64, t1: f64, from: &JointReference, to: &JointReference) -> Self {
        let t = t1 - t0;
        if t <= 0.0 {
            // No time to move: `to` at once.
            return Self {
                t0,
                duration: 0.0,
                c: [
                    to.q,
                    to.qd,
                    0.5 * to.qdd,
                    Vector4::zeros(),
                    Vector4::zeros(),
                    Vector4::zeros(),
                ],
            };
        }
        let (q0, v0, a0) = (from.q, from.qd, from.qdd);
        let (q1, v1, a1) = (to.q, to.qd, to.qdd);
        let d = q1 - q0;
        let (t2, t3) = (t * t, t * t * t);
        let c3 = (20.0 * d - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t2) / (2.0 * t3);
        let c4 =
            (-30.0 * d + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t2) / (2.0 * t3 * t);
        let c5 = (12.0 * d - 6.0 * (v1 + v0) * t + (a1 - a0) * t2) / (2.0 * t3 * t2);
        Self {
            t0,
            duration: t,
            c: [q0, v0, 0.5 * a0, c3, c4, c5],
        }
    }

    pub fn at(&self, t: f64) -> JointReference {
        let x = (t - self.t0).clamp(0.0, self.duration);
        let c = &self.c;
        let q = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
        let qd = c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])));
        let qdd = 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
        JointReference { q, qd, qdd }
    }
}

/// Peak values met by the pre-run check.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PlanCheck {
    pub samples: usize,
    /// max |q̇_R| per joint (rad/s).
    pub peak_qd: [f64; 4],
    /// max |M q̈_R + C q̇_R + G| per joint (N·m): the torque of perfect tracking.
    pub peak_tau_ff: [f64; 4],
}

impl PlanCheck {
    /// One sample's joint rates against the URDF's ratings, keeping the peaks; `at` and
    /// `nozzle` (the nozzle's world point) are asked for only to name a failure.
    pub(crate) fn joint_rates(
        &mut self,
        model: &RobotModel,
        j: &JointReference,
        at: impl Fn() -> String,
        nozzle: impl Fn() -> Vector3<f64>,
    ) -> Result<(), PlanError> {
        for i in 0..4 {
            let limit = model.limits.qd_max[i];
            if j.qd[i].abs() > limit {
                let p = nozzle();
                return Err(PlanError::JointSpeed {
                    at: at(),
                    joint: Q_NAMES[i],
                    value: j.qd[i],
                    limit,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
            self.peak_qd[i] = self.peak_qd[i].max(j.qd[i].abs());
        }
        Ok(())
    }

    /// One sample's torque of perfect tracking (M q̈ + C q̇ + G) against the URDF's effort
    /// limits, keeping the peaks.
    pub(crate) fn joint_torques(
        &mut self,
        model: &RobotModel,
        dynamics: &ArmDynamics,
        j: &JointReference,
        at: impl Fn() -> String,
    ) -> Result<(), PlanError> {
        let d = dynamics.evaluate(&j.q, &j.qd);
        let tau = d.m * j.qdd + d.c * j.qd + d.g;
        for i in 0..4 {
            let limit = model.limits.tau_max[i];
            if tau[i].abs() > limit {
                return Err(PlanError::JointTorque {
                    at: at(),
                    joint: Q_NAMES[i],
                    value: tau[i],
                    limit,
                });
            }
            self.peak_tau_ff[i] = self.peak_tau_ff[i].max(tau[i].abs());
        }
        Ok(())
    }
}

/// Stage I: trajectory II with trajectory I on each side. Immutable; query it by time.
#[derive(Debug, Clone)]
pub struct Stage1Plan {
    /// The scenario's settings (the plan may run slower: see `time_scale`).
    pub config: Stage1Config,
    /// The fraction of the scenario's speeds the plan runs at (1: as asked).
    pub time_scale: f64,
    /// The lap's cruise speed (m/s): the scenario's × `time_scale`, or less where the arm's
    /// moves on a short side need more time.
    pub speed_mps: f64,
    /// The nozzle's speed along the passes (m/s).
    pub nozzle_speed_mps: f64,
    /// Why the plan is slower than the scenario asks: the limit a faster plan would break.
    pub slowed_by: Option<String>,
    /// The valve time from the first pass to the last K the plan was paced to (`[stage1]
    /// pace = "discharge"`), when pacing slowed it.
    pub paced_valve_s: Option<f64>,
    pub chassis: ChassisTrajectory,
    pub passes: [NozzlePass; 4],
    pub timing: [SideTiming; 4],
    /// K1…K5 (index 0 is K1).
    pub k: [Landmark; 5],
    /// Fixed arm pose between passes.
    pub q_carry: Vector4<f64>,
    /// The pose the last return ends in: the carry pose, or the top spray's aim when the fast
    /// plan begins it during the last edge ([`Stage1Plan::finishing_at`]).
    pub q_end: Vector4<f64>,
    /// Fast plan: how far each pass's middle is moved from abeam its face's middle, in the
    /// chassis' time (s; > 0: later, with the chassis further along), and the range the
    /// arm's reach allowed for it.
    pub pass_offsets_s: Option<[PassOffset; 4]>,
    pub check: PlanCheck,
    approach: [Quintic; 4],
    retreat: [Quintic; 4],
    approach_turret: [TurretShaping; 4],
    retreat_turret: [TurretShaping; 4],
}

/// One thing a time-planned plan sprays: a side's pass or an end-face sweep, with where along
/// the path its middle is anchored (before its offset).
#[derive(Debug, Clone, Copy)]
struct Element {
    path: PassPath,
    speed: f64,
    /// The link pitch the IK is asked for (the spray pitch less the nozzle's tilt).
    pitch: f64,
    s_anchor: f64,
    end_spray: Option<EndSpray>,
}

impl Element {
    /// The element as the pass of `side` that starts at `t_start`.
    fn pass(&self, side: usize, t_start: f64) -> NozzlePass {
        NozzlePass {
            side,
            path: self.path,
            speed: self.speed,
            pitch: self.pitch,
            t_start,
        }
    }
}

/// Fast plan: where one pass was placed, and the range its reach allowed (chassis time, s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PassOffset {
    pub offset_s: f64,
    pub earliest_s: f64,
    pub latest_s: f64,
}

/// How far ahead of and behind the chassis the nozzle can run along a side's pass line, at
/// the pass's height and pitch, with the chassis on its path (m, in 5 cm steps).
fn pass_lead_reach(model: &RobotModel, path: &super::path::ChassisPath, pass: &PassConfig) -> f64 {
    const STEP_M: f64 = 0.05;
    let base = Vector3::from(model.chassis.arm_base);
    let lateral = path.line_offset + pass.inset_m;
    let pitch = pass.pitch() - model.spray_tilt();
    let reaches = |x: f64| {
        let p = Vector3::new(pass.lead_m + x, lateral, pass.height_m) - base;
        model.ik(&p, pitch).is_ok()
    };
    let mut lead = 0.0;
    while lead < 20.0 && reaches(lead + STEP_M) && reaches(-(lead + STEP_M)) {
        lead += STEP_M;
    }
    lead
}

/// Fast plan: the range of a pass's offset δ (chassis time, s) around abeam its face's
/// middle, with the chassis at cruise speed `v` on its path: the offsets, in steps of
/// [`OFFSET_STEP_S`] out from 0 each way up to [`MAX_OFFSET_S`], at which every point of the
/// pass (sampled every 2 % of it and at its ends) and the point `margin_m` ahead and behind
/// it along the pass are within reach and the joint limits, and the pass asks no joint for
/// more than [`PLACED_RATE_SHARE`] of its rated speed. (0, 0) when abeam already fails (the
/// check of the plan then names the point).
///
/// `aims` is an end-face spray's test of where its axis strikes ([`EndSpray::axis_strikes`]);
/// for such a sweep, when abeam misses, the range is the run of offsets nearest abeam that
/// strike (still (0, 0) when none does).
fn pass_range(
    model: &RobotModel,
    path: &super::path::ChassisPath,
    pass: &NozzlePass,
    v: f64,
    s_mid: f64,
    margin_m: f64,
    aims: Option<&EndSpray>,
) -> (f64, f64) {
    const SAMPLES: usize = 50;
    let base = Vector3::from(model.chassis.arm_base);
    let fits = |delta: f64| {
        (0..=SAMPLES).all(|k| {
            let u = pass.duration() * k as f64 / SAMPLES as f64;
            let s = s_mid + v * (delta + u - 0.5 * pass.duration());
            let p = path.at(s);
            let motion = ChassisMotion {
                x: p.x,
                y: p.y,
                phi: p.heading,
                v,
                w: v * p.curvature,
                v_dot: 0.0,
                w_dot: v * v * p.dcurvature_ds,
                v_lat: 0.0,
            };
            let target = pass.target(pass.t_start + u);
            if let Some(end_spray) = aims {
                let turret = motion.to_world(&base, &Vector3::zeros());
                if !end_spray.axis_strikes(&target.p, [turret.x, turret.y]) {
                    return false;
                }
            }
            let Ok(j) = joint_reference(model, &motion, &target, true) else {
                return false;
            };
            let rates_ok =
                (0..4).all(|i| j.qd[i].abs() <= PLACED_RATE_SHARE * model.limits.qd_max[i]);
            let along = target.v.normalize() * margin_m;
            rates_ok
                && [along, -along].iter().all(|d| {
                    let shifted = NozzleTarget {
                        p: target.p + d,
                        ..target
                    };
                    joint_reference(model, &motion, &shifted, true).is_ok()
                })
        })
    };
    let steps = (MAX_OFFSET_S / OFFSET_STEP_S).round() as usize;
    if !fits(0.0) {
        if aims.is_none() {
            return (0.0, 0.0);
        }
        // The run of striking offsets nearest abeam: the first found walking out both ways.
        let at = |k: i64| k as f64 * OFFSET_STEP_S;
        let Some(first) = (1..=steps as i64)
            .flat_map(|k| [k, -k])
            .find(|&k| fits(at(k)))
        else {
            return (0.0, 0.0);
        };
        let dir = first.signum();
        let last = (1..)
            .map(|n| first + dir * n)
            .take_while(|&k| k.abs() <= steps as i64 && fits(at(k)))
            .last()
            .unwrap_or(first);
        let (a, b) = (at(first), at(last));
        return (a.min(b), a.max(b));
    }
    let reach = |sign: f64| {
        (1..=steps)
            .take_while(|&k| fits(sign * k as f64 * OFFSET_STEP_S))
            .last()
            .map_or(0.0, |k| sign * k as f64 * OFFSET_STEP_S)
    };
    (reach(-1.0), reach(1.0))
}

/// How far before K1 the chassis reaches cruise speed (the run-up, m): the ramp from rest,
/// `ramp_m` long, is put on the last straight before K1 that holds it whole, ending where
/// that straight ends, so that the chassis enters every corner at cruise. The slip model is
/// identified on steady circles and has no term for the forward acceleration: accelerating
/// from rest through the 20A crib's first corner the chassis drifted 29 mm inwards
/// (docs/lateral-error.md). 0 where no straight holds the ramp (K1's own straight does, or
/// the path has none).
fn run_up_m(path: &super::path::ChassisPath, s_k1: f64, ramp_m: f64) -> f64 {
    const STEP_M: f64 = 0.01;
    let straight = |s: f64| {
        let p = path.at(s);
        p.curvature == 0.0 && p.dcurvature_ds == 0.0
    };
    let steps = (path.perimeter / STEP_M).ceil() as usize;
    // Walking back from K1: where the current straight's forward end lies before K1.
    let mut straight_end: Option<usize> = None;
    for k in 0..steps {
        if straight(s_k1 - k as f64 * STEP_M) {
            let end = *straight_end.get_or_insert(k);
            if (k - end) as f64 * STEP_M >= ramp_m {
                return end as f64 * STEP_M;
            }
        } else {
            straight_end = None;
        }
    }
    0.0
}

/// [`PassSides::LongSides`]'s arm timeline from the four-pass one: sides 2 and 4 lose their
/// pass, and the arm rests in its carry pose over their whole edges (K2 → K3, K4 → K5).
fn long_sides_timing(mut timing: [SideTiming; 4]) -> [SideTiming; 4] {
    for tm in timing.iter_mut().skip(1).step_by(2) {
        *tm = SideTiming {
            t_pass_start: tm.t_k,
            t_pass_end: tm.t_k,
            t_return_end: tm.t_k,
            sprayed: false,
            ..*tm
        };
    }
    timing
}

/// The least-reaction change of the turret over `blend` ([`TurretShaping::least_reaction`]),
/// or none where the shaped blend would leave a joint's range, rated speed or torque: the
/// shaping never slows the plan.
fn least_reaction_turret(
    model: &RobotModel,
    dynamics: &ArmDynamics,
    chassis: &ChassisTrajectory,
    blend: &Quintic,
) -> TurretShaping {
    let shaping = TurretShaping::least_reaction(
        dynamics,
        blend.t0,
        blend.duration,
        |t| blend.at(t),
        |t| chassis.reference(t).w,
    );
    let mut check = PlanCheck::default();
    let n = (blend.duration / CHECK_STEP_S).ceil() as usize;
    let fits = (0..=n).all(|k| {
        let t = blend.t0 + (k as f64 * CHECK_STEP_S).min(blend.duration);
        let j = shaping.apply(t, blend.at(t));
        model.limits.check(&j.q).is_ok()
            && check
                .joint_rates(model, &j, String::new, Vector3::zeros)
                .is_ok()
            && check
                .joint_torques(model, dynamics, &j, String::new)
                .is_ok()
    });
    if fits {
        shaping
    } else {
        TurretShaping::none(blend.t0)
    }
}

impl Stage1Plan {
    /// Builds and checks the plan: every sampled arm reference must be reachable, inside the
    /// joint limits and rated speeds, and need less than the rated torque to follow.
    pub fn new(
        model: &RobotModel,
        footprint: &Footprint,
        config: &Stage1Config,
    ) -> Result<Self, PlanError> {
        config.pass.validate()?;
        config.layout.validate()?;
        if !(config.payload_kg >= 0.0 && config.payload_kg.is_finite()) {
            return Err(PlanError::Invalid {
                field: "payload_kg",
                value: config.payload_kg,
                expected: "a finite mass ≥ 0 kg",
            });
        }
        let path = config.chassis.build_path(footprint, &model.chassis)?;
        let pass_paths: [PassPath; 4] = [1, 2, 3, 4]
            .map(|side| PassPath::for_side(footprint, side, &config.pass))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?
            .try_into()
            .expect("four sides");
        let at = |scale: f64| Self::timed(model, footprint, config, &path, &pass_paths, scale);
        let (mut plan, slowed_by) = time_scaled(at)?;
        plan.slowed_by = slowed_by;
        match config.paced_valve_s {
            Some(valve_s) => paced(plan, valve_s, at),
            None => Ok(plan),
        }
    }

    /// The plan with every speed of the scenario scaled by `scale` ≤ 1 (the chassis' and the
    /// nozzle's; the blends' durations divided by it), checked.
    ///
    /// The lap runs at one speed: the scenario's, or less where a side's approach, pass and
    /// return would not fit between its K points (a small fire's short sides). Each return
    /// then ends exactly at the next K: the arm is back in its carry pose as the chassis
    /// reaches it, on every edge (the paper's future work: "the velocity of the chassis is
    /// modified so that when the manipulator finishes trajectory I, the chassis is at K2").
    fn timed(
        model: &RobotModel,
        footprint: &Footprint,
        config: &Stage1Config,
        path: &super::path::ChassisPath,
        pass_paths: &[PassPath; 4],
        scale: f64,
    ) -> Result<Self, PlanError> {
        if config.layout.plan.for_time() {
            return Self::timed_fast(model, footprint, config, path, pass_paths, scale);
        }
        let pass_cfg = &PassConfig {
            speed_mps: config.pass.speed_mps * scale,
            approach_s: config.pass.approach_s / scale,
            return_s: config.pass.return_s / scale,
            ..config.pass
        };
        let perimeter = path.perimeter;
        let s_mid: [f64; 4] = std::array::from_fn(|i| path.sides[i].s_mid() - pass_cfg.lead_m);
        // From the middle of side i to the middle of side i + 1 the chassis must leave time
        // for half of each pass, side i's return and side i + 1's approach.
        let fitting_speed = |nozzle: &[f64; 4]| {
            (0..4)
                .map(|i| {
                    let next_mid = if i == 3 {
                        s_mid[0] + perimeter
                    } else {
                        s_mid[i + 1]
                    };
                    let pass = |j: usize| pass_paths[j % 4].length() / nozzle[j % 4];
                    let arm_s =
                        pass_cfg.approach_s + pass_cfg.return_s + 0.5 * (pass(i) + pass(i + 1));
                    (next_mid - s_mid[i]) / arm_s
                })
                .fold(f64::INFINITY, f64::min)
        };
        // A pass centred abeam runs ahead of the turret at its start and behind it at its
        // end by (L/2)(1 − v/v_n): on a long face the nozzle runs no faster than keeps that
        // within the arm's reach along the pass line.
        let lead = pass_lead_reach(model, path, pass_cfg) - PASS_LEAD_MARGIN_M;
        let nozzle_for = |v: f64| -> [f64; 4] {
            std::array::from_fn(|i| {
                let length = pass_paths[i].length();
                let bound = if lead > 0.0 && length > 2.0 * lead {
                    v / (1.0 - 2.0 * lead / length)
                } else {
                    f64::INFINITY
                };
                pass_cfg.speed_mps.min(bound)
            })
        };
        // A slower lap slows the long passes, which may slow the lap: iterate to the fixed
        // point (both only decrease).
        let mut v = config.chassis.speed_mps * scale;
        let mut nozzle = nozzle_for(v);
        for _ in 0..20 {
            let next = (config.chassis.speed_mps * scale).min(fitting_speed(&nozzle));
            nozzle = nozzle_for(next);
            if (next - v).abs() < 1e-12 {
                break;
            }
            v = next;
        }
        let v = v.min(fitting_speed(&nozzle));
        let pass_s = |i: usize| pass_paths[i % 4].length() / nozzle[i % 4];
        // The time left over between side i − 1's pass and side i's, beyond the shortest
        // return and approach: shared between the two blends, so that the arm is never idle.
        let spare = |i: usize| {
            let (prev, prev_mid) = if i == 0 {
                (3, s_mid[3] - perimeter)
            } else {
                (i - 1, s_mid[i - 1])
            };
            (s_mid[i] - prev_mid) / v
                - 0.5 * (pass_s(prev) + pass_s(i))
                - pass_cfg.approach_s
                - pass_cfg.return_s
        };
        let approach_s: [f64; 4] =
            std::array::from_fn(|i| pass_cfg.approach_s + SPARE_TO_APPROACH * spare(i).max(0.0));
        let s_k_side: [f64; 4] =
            std::array::from_fn(|i| s_mid[i] - v * (0.5 * pass_s(i) + approach_s[i]));
        let s_k1 = s_k_side[0];
        let from_rest = config.start == ChassisStart::FromRest;
        // After K5 the chassis stops where the top spray follows: a ramp's length after where
        // K5 would be with side 1's shortest approach (a longer one moves K1 and K5 back).
        let run_on = v * (approach_s[0] - pass_cfg.approach_s);
        let ramp_m =
            SpeedProfile::new(v, config.chassis.max_accel_mps2, 0.0, from_rest).ramp_up_m();
        let run_up = if from_rest {
            run_up_m(path, s_k1, ramp_m)
        } else {
            0.0
        };
        let profile = SpeedProfile::new(
            v,
            config.chassis.max_accel_mps2,
            run_up + perimeter + run_on,
            from_rest,
        );
        let chassis = ChassisTrajectory {
            s_start: s_k1 - run_up - profile.ramp_up_m(),
            path: path.clone(),
            profile,
        };
        let t_k1 = profile.ramp_up_s + run_up / v;
        let t_at = |s: f64| t_k1 + (s - s_k1) / v;
        let landmark = |name: String, s: f64| {
            let r = chassis.reference(t_at(s));
            Landmark {
                name,
                s,
                t: t_at(s),
                x: r.x,
                y: r.y,
                phi: r.phi,
            }
        };
        let k: [Landmark; 5] = std::array::from_fn(|i| {
            let s = if i < 4 { s_k_side[i] } else { s_k1 + perimeter };
            landmark(format!("K{}", i + 1), s)
        });
        let passes: [NozzlePass; 4] = std::array::from_fn(|i| NozzlePass {
            side: i + 1,
            path: pass_paths[i],
            speed: nozzle[i],
            pitch: pass_cfg.pitch() - model.spray_tilt(),
            t_start: t_at(s_mid[i]) - 0.5 * pass_s(i),
        });
        let timing: [SideTiming; 4] = std::array::from_fn(|i| SideTiming {
            side: i + 1,
            t_k: k[i].t,
            t_pass_start: passes[i].t_start,
            t_pass_end: passes[i].t_end(),
            t_return_end: k[i + 1].t,
            sprayed: true,
        });
        for i in 0..4 {
            let shortest_return = timing[i].t_pass_end + pass_cfg.return_s;
            if shortest_return > k[i + 1].t + 1e-9 {
                return Err(PlanError::PassOverlap {
                    side: i + 1,
                    next: i + 2,
                    ends_s: shortest_return,
                    next_k_s: k[i + 1].t,
                });
            }
        }
        let timing = match config.layout.passes {
            PassSides::EverySide => timing,
            PassSides::LongSides => long_sides_timing(timing),
        };

        Self::assemble(
            model, config, pass_cfg, scale, v, nozzle, chassis, passes, timing, k, [false; 4],
        )
    }

    /// The arm's blends for a timeline, and the check. `direct[i]` (i ≥ 1): one blend from
    /// pass i − 1 straight to pass i (the fast plan's) instead of a return to the carry pose
    /// and an approach from it, K(i) between them.
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        model: &RobotModel,
        config: &Stage1Config,
        pass_cfg: &PassConfig,
        scale: f64,
        v: f64,
        nozzle: [f64; 4],
        chassis: ChassisTrajectory,
        passes: [NozzlePass; 4],
        timing: [SideTiming; 4],
        k: [Landmark; 5],
        direct: [bool; 4],
    ) -> Result<Self, PlanError> {
        // The carry pose: at the pass's lead, lateral offset, height and pitch.
        let base = Vector3::from(model.chassis.arm_base);
        let lateral = chassis.path.line_offset + pass_cfg.inset_m;
        let carry0 = Vector3::new(pass_cfg.lead_m, lateral, pass_cfg.height_m) - base;
        let q_carry = model
            .ik(&carry0, pass_cfg.pitch() - model.spray_tilt())
            .map_err(|source| Unreachable {
                name: "carry pose (frame {0})".into(),
                x: carry0.x,
                y: carry0.y,
                z: carry0.z,
                source,
            })?;
        let carry = JointReference::hold(q_carry);
        let mut approach = [Quintic::new(0.0, 1.0, &carry, &carry); 4];
        let mut retreat = approach;
        // The turret's part of each return and approach (not of the fast plan's direct
        // blends), shaped if the scenario asks.
        let mut approach_turret = [TurretShaping::none(0.0); 4];
        let mut retreat_turret = approach_turret;
        let shape = config.layout.turret_blends == TurretBlends::LeastReaction
            && !direct.iter().any(|&d| d);
        let dynamics = config.dynamics(model);
        let shaped = |blend: &Quintic| {
            if shape {
                least_reaction_turret(model, &dynamics, &chassis, blend)
            } else {
                TurretShaping::none(blend.t0)
            }
        };
        for i in 0..4 {
            if !timing[i].sprayed {
                // No pass: the arm rests in its carry pose, and the side's blends (carry to
                // carry) are never asked for.
                continue;
            }
            let ends = [timing[i].t_pass_start, timing[i].t_pass_end].map(|t| {
                let target = passes[i].target(t);
                let motion = ChassisMotion::from(&chassis.reference(t));
                joint_reference(model, &motion, &target, true).map_err(|source| {
                    PlanError::from(Unreachable {
                        name: format!("{} at t = {t:.3} s (world)", ArmPhase::Pass(i + 1)),
                        x: target.p.x,
                        y: target.p.y,
                        z: target.p.z,
                        source,
                    })
                })
            });
            let [start, end] = ends;
            let (start, end) = (start?, end?);
            approach[i] = Quintic::new(timing[i].t_k, timing[i].t_pass_start, &carry, &start);
            retreat[i] = Quintic::new(timing[i].t_pass_end, timing[i].t_return_end, &end, &carry);
            approach_turret[i] = shaped(&approach[i]);
            retreat_turret[i] = shaped(&retreat[i]);
            if direct[i] && i > 0 {
                // From the end of the last pass straight to this one's start, over both
                // halves of the gap (K(i) is its middle).
                let from = retreat[i - 1];
                let end_prev = from.at(from.t0);
                let blend = Quintic::new(from.t0, timing[i].t_pass_start, &end_prev, &start);
                retreat[i - 1] = blend;
                approach[i] = blend;
            }
        }
        let mut plan = Self {
            config: *config,
            time_scale: scale,
            speed_mps: v,
            nozzle_speed_mps: nozzle.iter().copied().fold(0.0, f64::max),
            slowed_by: None,
            paced_valve_s: None,
            chassis,
            passes,
            timing,
            k,
            q_carry,
            q_end: q_carry,
            pass_offsets_s: None,
            check: PlanCheck::default(),
            approach,
            retreat,
            approach_turret,
            retreat_turret,
        };
        plan.check = plan.verify(model)?;
        Ok(plan)
    }

    /// The fast plan with every speed scaled by `scale` ≤ 1 (see [`Self::timed`]).
    ///
    /// The lap runs at the scenario's chassis speed and the passes at the nozzle speed (long
    /// faces slower, as in the paper's plan). What is planned for time:
    /// * each pass's middle is moved from abeam its face's middle by an offset δᵢ of the
    ///   chassis' time ([`pass_range`]: the range in which the whole pass, and its
    ///   target `reach_margin_m` ahead and behind, is within the arm's reach and at most
    ///   [`PLACED_RATE_SHARE`] of each joint's rated speed);
    /// * between two passes the arm blends straight from one to the next, in at least
    ///   `stage1.blend_s` (K2…K4 are the blends' middles);
    /// * K1 is `arm.pass.approach_s` before the first pass; after the last pass the chassis
    ///   ramps to rest and the arm blends to the top spray's aim ([`Self::finishing_at`]; K5
    ///   is where it arrives), so Stage I is less than a lap.
    ///
    /// K1 → K5 is `approach_s + T₁/2 + (τ₄ − τ₁) + δ₄ − δ₁ + T₄/2 + return`, with τᵢ the
    /// chassis' time abeam face i's middle and Tᵢ the passes' durations: the offsets minimise
    /// δ₄ − δ₁ subject to lo_i ≤ δᵢ ≤ hi_i and δᵢ₊₁ − δᵢ ≥ gᵢ (each gap between passes at
    /// least the blend), a chain of difference constraints whose optimum is exact: the
    /// latest δ₁ that leaves the chain feasible, each later δ as early as the chain and its
    /// range allow. The middle passes then share the slack of the chain evenly.
    fn timed_fast(
        model: &RobotModel,
        footprint: &Footprint,
        config: &Stage1Config,
        path: &super::path::ChassisPath,
        pass_paths: &[PassPath; 4],
        scale: f64,
    ) -> Result<Self, PlanError> {
        let layout = &config.layout;
        let pass_cfg = &PassConfig {
            speed_mps: config.pass.speed_mps * scale,
            approach_s: config.pass.approach_s / scale,
            return_s: config.pass.return_s / scale,
            ..config.pass
        };
        let blend = layout.blend_s / scale;
        let v = config.chassis.speed_mps * scale;
        let lead = pass_lead_reach(model, path, pass_cfg) - PASS_LEAD_MARGIN_M;
        let nozzle: [f64; 4] = std::array::from_fn(|i| {
            let length = pass_paths[i].length();
            let bound = if lead > 0.0 && length > 2.0 * lead {
                v / (1.0 - 2.0 * lead / length)
            } else {
                f64::INFINITY
            };
            pass_cfg.speed_mps.min(bound)
        });
        let elements = Self::elements(model, footprint, config, path, pass_paths, &nozzle, scale)?;
        let dur: [f64; 4] = std::array::from_fn(|i| elements[i].path.length() / elements[i].speed);
        let s_mid: [f64; 4] = elements.map(|e| e.s_anchor);
        let ranges: [(f64, f64); 4] = std::array::from_fn(|i| {
            let e = &elements[i];
            let pass = e.pass(i + 1, 0.0);
            pass_range(
                model,
                path,
                &pass,
                v,
                s_mid[i],
                layout.reach_margin_m,
                e.end_spray.as_ref(),
            )
        });
        if let Some(i) =
            (0..4).find(|&i| elements[i].end_spray.is_some() && ranges[i] == (0.0, 0.0))
        {
            return Err(PlanError::Layout {
                plan: layout.plan,
                problem: format!(
                    "pass {}, the end-face sweep, strikes its face nowhere within reach along the \
                     side (stage1.end_spray_*)",
                    i + 1
                ),
            });
        }
        // Between passes the arm blends straight from one to the next; the horseshoe's arm
        // goes through the carry pose while the chassis rounds the +x end (from the +x sweep to
        // side 3's pass: a straight blend over that long a gap leaves θ2's range).
        let direct: [bool; 4] = std::array::from_fn(|i| {
            layout.plan != PlanKind::Horseshoe || elements[i].end_spray.is_some()
        });
        // The shortest time between each element and the next: a sweep follows its side's
        // pass in `end_spray_blend_s`, a gap through the carry pose lasts at least a return
        // and an approach.
        let gap_blend: [f64; 3] = std::array::from_fn(|i| match elements[i + 1].end_spray {
            Some(_) => layout.end_spray_blend_s / scale,
            None if !direct[i + 1] => pass_cfg.return_s + pass_cfg.approach_s,
            None => blend,
        });
        // Where each range is shrunk towards: abeam, or the nearest offset of a range that
        // does not hold it (an end-face sweep's).
        let home: [f64; 4] = ranges.map(|(lo, hi)| 0.0_f64.clamp(lo, hi));
        // The offsets used: the reach's ranges shrunk towards abeam by `share`.
        let place = |share: f64| -> Result<Self, PlanError> {
            let used: [(f64, f64); 4] = std::array::from_fn(|i| {
                let (lo, hi) = ranges[i];
                if elements[i].end_spray.is_some() {
                    // A sweep's range is where it strikes its face: used whole.
                    return (lo, hi);
                }
                (
                    home[i] + share * (lo - home[i]),
                    home[i] + share * (hi - home[i]),
                )
            });
            // gᵢ: the least δᵢ₊₁ − δᵢ that leaves the blend between passes i and i + 1.
            let g: [f64; 3] = std::array::from_fn(|i| {
                gap_blend[i] + 0.5 * (dur[i] + dur[i + 1]) - (s_mid[i + 1] - s_mid[i]) / v
            });
            let chain = |i: usize, j: usize| g[i..j].iter().sum::<f64>();
            let mut d1 = used[0].1;
            for (j, range) in used.iter().enumerate().skip(1) {
                d1 = d1.min(range.1 - chain(0, j));
            }
            let mut delta = [d1; 4];
            for j in 1..4 {
                delta[j] = used[j].0.max(delta[j - 1] + g[j - 1]);
            }
            if let Some(j) =
                (0..4).find(|&j| delta[j] > used[j].1 + 1e-9 || delta[j] < used[j].0 - 1e-9)
            {
                return Err(PlanError::Layout {
                    plan: layout.plan,
                    problem: format!(
                        "the passes cannot be placed: side {}'s would have to move {:.3} s from abeam \
                         its face, and its reach allows [{:.3}, {:.3}] s (lower stage1.blend_s or \
                         the chassis speed)",
                        j + 1,
                        delta[j],
                        used[j].0,
                        used[j].1
                    ),
                });
            }
            // The middle passes share the chain's slack evenly where their ranges allow.
            let slack = (delta[3] - delta[0] - chain(0, 3)).max(0.0);
            for j in 1..3 {
                let even = delta[j - 1] + g[j - 1] + slack / 3.0;
                let latest = used[j].1.min(delta[3] - chain(j, 3));
                delta[j] = even.clamp(delta[j - 1] + g[j - 1], latest.max(delta[j - 1] + g[j - 1]));
                delta[j] = delta[j].max(used[j].0);
            }
            // Times from K1 (chassis at s_k1, at cruise from the end of the ramp up).
            let s_pass_start0 = s_mid[0] + v * (delta[0] - 0.5 * dur[0]);
            let s_k1 = s_pass_start0 - v * pass_cfg.approach_s;
            let s_last_end = s_mid[3] + v * (delta[3] + 0.5 * dur[3]);
            let from_rest = config.start == ChassisStart::FromRest;
            let profile = SpeedProfile::new(
                v,
                config.chassis.max_accel_mps2,
                s_last_end - s_k1,
                from_rest,
            );
            let chassis = ChassisTrajectory {
                s_start: s_k1 - profile.ramp_up_m(),
                path: path.clone(),
                profile,
            };
            let t_k1 = profile.ramp_up_s;
            let t_at = |s: f64| t_k1 + (s - s_k1) / v;
            let passes: [NozzlePass; 4] = std::array::from_fn(|i| {
                elements[i].pass(i + 1, t_at(s_mid[i]) + delta[i] - 0.5 * dur[i])
            });
            let t_k: [f64; 5] = std::array::from_fn(|i| match i {
                0 => t_k1,
                4 => passes[3].t_end() + pass_cfg.return_s,
                _ => 0.5 * (passes[i - 1].t_end() + passes[i].t_start),
            });
            let landmark = |name: String, t: f64| {
                let r = chassis.reference(t);
                Landmark {
                    name,
                    s: r.s,
                    t,
                    x: r.x,
                    y: r.y,
                    phi: r.phi,
                }
            };
            let k: [Landmark; 5] = std::array::from_fn(|i| landmark(format!("K{}", i + 1), t_k[i]));
            let timing: [SideTiming; 4] = std::array::from_fn(|i| SideTiming {
                side: i + 1,
                t_k: t_k[i],
                t_pass_start: passes[i].t_start,
                t_pass_end: passes[i].t_end(),
                t_return_end: t_k[i + 1],
                sprayed: true,
            });
            let speeds = elements.map(|e| e.speed);
            let mut plan = Self::assemble(
                model, config, pass_cfg, scale, v, speeds, chassis, passes, timing, k, direct,
            )?;
            plan.pass_offsets_s = Some(std::array::from_fn(|i| PassOffset {
                offset_s: delta[i],
                earliest_s: ranges[i].0,
                latest_s: ranges[i].1,
            }));
            Ok(plan)
        };
        // The ranges keep each pass within reach; the blends between passes placed at their
        // ends may still cross a joint limit or rate. Then the offsets are shrunk towards
        // abeam, by bisection, to the largest share of the ranges whose blends keep them too.
        let blocked = |e: &PlanError| e.is_rate_limit() || matches!(e, PlanError::Unreachable(_));
        let mut best = match place(1.0) {
            Err(e) if blocked(&e) && layout.plan == PlanKind::Horseshoe => {
                // The sweeps keep their ranges, and near abeam the passes leave the sweeps no
                // room: the bisection's lower end need not hold. The passes' ranges are
                // shrunk in steps instead, to the largest share that keeps the limits.
                let shares = (1..HORSESHOE_SHARE_STEPS).rev();
                let share = |k: usize| k as f64 / HORSESHOE_SHARE_STEPS as f64;
                return shares
                    .map(|k| place(share(k)))
                    .find(|p| !matches!(p, Err(e) if blocked(e) || matches!(e, PlanError::Layout { .. })))
                    .unwrap_or(Err(e));
            }
            Err(e) if blocked(&e) => None,
            done => return done,
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for step in 0..=TIME_SCALE_BISECTIONS {
            let share = if step == 0 { 0.0 } else { 0.5 * (lo + hi) };
            match place(share) {
                Ok(plan) => {
                    best = Some(plan);
                    lo = share;
                }
                Err(e) if blocked(&e) && step == 0 => return Err(e),
                Err(e) if blocked(&e) => hi = share,
                Err(e) => return Err(e),
            }
        }
        Ok(best.expect("abeam placement checked"))
    }

    /// What the time-planned plans spray, in order: the fast plan's four passes, anchored
    /// abeam each side's middle; the horseshoe's side 1 pass, its sweep of the +x end face,
    /// side 3's pass and its sweep of the −x end face (each sweep anchored where it would
    /// follow its pass placed abeam; its range is where its axis strikes the face).
    #[allow(clippy::too_many_arguments)]
    fn elements(
        model: &RobotModel,
        footprint: &Footprint,
        config: &Stage1Config,
        path: &super::path::ChassisPath,
        pass_paths: &[PassPath; 4],
        nozzle: &[f64; 4],
        scale: f64,
    ) -> Result<[Element; 4], PlanError> {
        let layout = &config.layout;
        let pitch = config.pass.pitch() - model.spray_tilt();
        let side_pass = |i: usize| Element {
            path: pass_paths[i],
            speed: nozzle[i],
            pitch,
            s_anchor: path.sides[i].s_mid(),
            end_spray: None,
        };
        if layout.plan != PlanKind::Horseshoe {
            return Ok(std::array::from_fn(side_pass));
        }
        let face_z = config.crib_faces_z_m.ok_or_else(|| PlanError::Layout {
            plan: layout.plan,
            problem: "it needs a crib's end faces to aim at".into(),
        })?;
        // A sweep follows its side's pass after `end_spray_blend_s`: anchored where it comes
        // after that pass placed abeam.
        let sweep = |end: f64, far: f64, pass: &Element| -> Result<Element, PlanError> {
            let spray = EndSpray::new(
                footprint,
                end,
                far,
                face_z,
                layout.end_spray_beyond_m,
                layout.end_spray_offset_m,
                layout.end_spray_height_m,
                layout.end_spray_pitch_deg,
            )
            .ok_or_else(|| PlanError::Layout {
                plan: layout.plan,
                problem: "it goes round a crib, not a tray".into(),
            })?;
            let duration = layout.end_spray_s / scale;
            let pass_s = pass.path.length() / pass.speed;
            let v = config.chassis.speed_mps * scale;
            Ok(Element {
                path: spray.path,
                speed: SWEEP_LENGTH_M / duration,
                pitch: spray.pitch - model.spray_tilt(),
                s_anchor: pass.s_anchor
                    + v * (layout.end_spray_blend_s / scale + 0.5 * (pass_s + duration)),
                end_spray: Some(spray),
            })
        };
        let (side1, side3) = (side_pass(0), side_pass(2));
        Ok([
            side1,
            sweep(1.0, 1.0, &side1)?,
            side3,
            sweep(-1.0, -1.0, &side3)?,
        ])
    }

    pub fn duration(&self) -> f64 {
        self.chassis.duration()
    }

    /// When the plan first asks the valve open: the start of the first pass it sprays.
    pub fn first_opening(&self) -> f64 {
        self.timing
            .iter()
            .filter(|t| t.sprayed)
            .map(|t| t.t_pass_start)
            .fold(self.k[4].t, f64::min)
    }

    /// The same plan with the chassis running on `extra_m` further at cruise speed before it
    /// ramps to rest (after K5, where the arm is in its carry pose; in the fast plan after the
    /// last pass, which moves K5 with the chassis).
    pub fn running_on(&self, extra_m: f64) -> Self {
        let mut plan = self.clone();
        plan.chassis.profile.cruise_m += extra_m.max(0.0);
        if plan.config.layout.plan.for_time() {
            plan.k[4] = plan.landmark_at("K5", plan.k[4].t);
        }
        plan
    }

    /// The landmark `name` where the chassis reference is at time t.
    fn landmark_at(&self, name: &str, t: f64) -> Landmark {
        let r = self.chassis.reference(t);
        Landmark {
            name: name.into(),
            s: r.s,
            t,
            x: r.x,
            y: r.y,
            phi: r.phi,
        }
    }

    /// Fast plan: the last return ends in `q_end` (the top spray's aim) instead of the carry
    /// pose, so that the top spray begins during the last edge. The return lasts at least
    /// `arm.pass.return_s` (scaled as the plan), longer by quarters of it where that is too
    /// fast for a joint (K5, its end, moves with it); the plan is checked again.
    pub fn finishing_at(&self, model: &RobotModel, q_end: Vector4<f64>) -> Result<Self, PlanError> {
        let shortest = self.config.pass.return_s / self.time_scale;
        let mut last = None;
        for quarter in 0..=(4 * FINISH_MAX_STRETCH) {
            let mut plan = self.clone();
            let t0 = plan.timing[3].t_pass_end;
            let t1 = t0 + shortest * (1.0 + 0.25 * quarter as f64);
            let end = self.retreat[3].at(t0);
            plan.retreat[3] = Quintic::new(t0, t1, &end, &JointReference::hold(q_end));
            plan.retreat_turret[3] = TurretShaping::none(t0);
            plan.timing[3].t_return_end = t1;
            plan.k[4] = plan.landmark_at("K5", t1);
            plan.q_end = q_end;
            match plan.verify(model) {
                Ok(check) => {
                    plan.check = check;
                    return Ok(plan);
                }
                Err(e) if e.is_rate_limit() => last = Some(e),
                Err(e) => return Err(e),
            }
        }
        Err(last.expect("at least one try"))
    }

    pub fn chassis_reference(&self, t: f64) -> ChassisReference {
        self.chassis.reference(t)
    }

    /// Which part of trajectory I is active at time t.
    pub fn phase(&self, t: f64) -> ArmPhase {
        for tm in self.timing.iter().filter(|tm| tm.sprayed) {
            if t >= tm.t_k && t < tm.t_pass_start {
                return ArmPhase::Approach(tm.side);
            }
            if t >= tm.t_pass_start && t <= tm.t_pass_end {
                return ArmPhase::Pass(tm.side);
            }
            if t > tm.t_pass_end && t < tm.t_return_end {
                return ArmPhase::Return(tm.side);
            }
        }
        ArmPhase::Carry
    }

    /// The arm reference at time t (limits were checked when the plan was built).
    pub fn arm_reference(&self, model: &RobotModel, t: f64) -> Result<ArmSample, IkError> {
        self.arm_sample(model, t, false)
    }

    fn arm_sample(&self, model: &RobotModel, t: f64, check: bool) -> Result<ArmSample, IkError> {
        let phase = self.phase(t);
        let (joint, nozzle_target) = match phase {
            ArmPhase::Carry if t >= self.timing[3].t_return_end => {
                (JointReference::hold(self.q_end), None)
            }
            ArmPhase::Carry => (JointReference::hold(self.q_carry), None),
            ArmPhase::Approach(i) => (
                self.approach_turret[i - 1].apply(t, self.approach[i - 1].at(t)),
                None,
            ),
            ArmPhase::Return(i) => (
                self.retreat_turret[i - 1].apply(t, self.retreat[i - 1].at(t)),
                None,
            ),
            ArmPhase::Pass(i) => {
                let target = self.passes[i - 1].target(t);
                let motion = ChassisMotion::from(&self.chassis.reference(t));
                (
                    joint_reference(model, &motion, &target, check)?,
                    Some(target.p),
                )
            }
        };
        Ok(ArmSample {
            phase,
            joint,
            nozzle_target,
        })
    }

    /// The arm reference at time t for the chassis as it actually moves (`actual`, e.g. the
    /// sensed pose and twist with the reference's accelerations): the nozzle compensates the
    /// chassis' error, so that it follows its planned path in the world.
    ///
    /// During a pass q_R is solved from the pass's world target and `actual` (exact q̇_R,
    /// q̈_R for that motion). Outside the passes the planned joint reference is carried to
    /// the world with the reference chassis and solved back from `actual`. The compensation
    /// is blended in over each approach and out over each return with a quintic smoothstep
    /// w(τ) (zero rate and acceleration at both ends), so that the reference has no step:
    /// q = q_plan + w (q_comp − q_plan), with q̇ and q̈ by the product rule. In the carry
    /// pose the arm is left alone.
    pub fn arm_reference_compensated(
        &self,
        model: &RobotModel,
        t: f64,
        actual: &ChassisMotion,
    ) -> Result<ArmSample, IkError> {
        let plan = self.arm_sample(model, t, false)?;
        let (w, wd, wdd) = self.compensation_weight(plan.phase, t);
        if w == 0.0 && wd == 0.0 && wdd == 0.0 {
            return Ok(plan);
        }
        let target = match plan.phase {
            ArmPhase::Pass(i) => self.passes[i - 1].target(t),
            _ => self.planned_world_target(model, t)?,
        };
        let comp = joint_reference(model, actual, &target, false)?;
        let p = &plan.joint;
        let dq = comp.q - p.q;
        let dqd = comp.qd - p.qd;
        let dqdd = comp.qdd - p.qdd;
        Ok(ArmSample {
            joint: JointReference {
                q: p.q + w * dq,
                qd: p.qd + w * dqd + wd * dq,
                qdd: p.qdd + w * dqdd + 2.0 * wd * dqd + wdd * dq,
            },
            ..plan
        })
    }

    /// The compensation's weight and its first two time derivatives at time t.
    fn compensation_weight(&self, phase: ArmPhase, t: f64) -> (f64, f64, f64) {
        // Quintic smoothstep over [t0, t0 + d], rising (or falling).
        let step = |t0: f64, d: f64, rising: bool| {
            let u = ((t - t0) / d).clamp(0.0, 1.0);
            let w = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
            let wd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / d;
            let wdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (d * d);
            if rising {
                (w, wd, wdd)
            } else {
                (1.0 - w, -wd, -wdd)
            }
        };
        match phase {
            ArmPhase::Carry => (0.0, 0.0, 0.0),
            ArmPhase::Pass(_) => (1.0, 0.0, 0.0),
            ArmPhase::Approach(i) => {
                let tm = &self.timing[i - 1];
                step(tm.t_k, tm.t_pass_start - tm.t_k, true)
            }
            ArmPhase::Return(i) => {
                let tm = &self.timing[i - 1];
                step(tm.t_pass_end, tm.t_return_end - tm.t_pass_end, false)
            }
        }
    }

    /// Where the planned joint reference puts the nozzle in the world with the chassis on its
    /// reference, with its velocity and acceleration (central differences of the plan, which
    /// is C² and free of measurement noise) and its pitch.
    fn planned_world_target(&self, model: &RobotModel, t: f64) -> Result<NozzleTarget, IkError> {
        const H: f64 = 1e-3;
        let base = Vector3::from(model.chassis.arm_base);
        let at = |t: f64| -> Result<(Vector3<f64>, f64), IkError> {
            let joint = self.arm_sample(model, t, false)?.joint;
            let motion = ChassisMotion::from(&self.chassis.reference(t));
            Ok((motion.to_world(&base, &model.fk(&joint.q)), -joint.q[3]))
        };
        let (p0, pitch0) = at(t)?;
        let (pm, pitch_m) = at(t - H)?;
        let (pp, pitch_p) = at(t + H)?;
        Ok(NozzleTarget {
            p: p0,
            v: (pp - pm) / (2.0 * H),
            a: (pp - 2.0 * p0 + pm) / (H * H),
            pitch: pitch0,
            pitch_rate: (pitch_p - pitch_m) / (2.0 * H),
            pitch_acc: (pitch_p - 2.0 * pitch0 + pitch_m) / (H * H),
        })
    }

    /// Planned time of edge i (K(i) → K(i+1)), i = 1…4.
    pub fn edge_s(&self, i: usize) -> f64 {
        self.k[i].t - self.k[i - 1].t
    }

    /// Planned Stage I time, K1 → K5.
    pub fn stage1_s(&self) -> f64 {
        self.k[4].t - self.k[0].t
    }

    /// Samples the arm reference every [`CHECK_STEP_S`] and at every seam.
    fn verify(&self, model: &RobotModel) -> Result<PlanCheck, PlanError> {
        let dynamics = self.config.dynamics(model);
        let base = Vector3::from(model.chassis.arm_base);
        let mut times: Vec<f64> = Vec::new();
        let n = (self.duration() / CHECK_STEP_S).ceil() as usize;
        times.extend((0..=n).map(|i| (i as f64 * CHECK_STEP_S).min(self.duration())));
        for tm in &self.timing {
            times.extend([tm.t_k, tm.t_pass_start, tm.t_pass_end, tm.t_return_end]);
        }
        let mut check = PlanCheck {
            samples: times.len(),
            ..PlanCheck::default()
        };
        for &t in &times {
            let sample_err = |sample: Option<&ArmSample>, source: IkError| {
                let motion = ChassisMotion::from(&self.chassis.reference(t));
                // The point asked for: the pass target, else where q_R puts the nozzle.
                let p = match (sample, self.phase(t)) {
                    (Some(s), _) => s
                        .nozzle_target
                        .unwrap_or_else(|| motion.to_world(&base, &model.fk(&s.joint.q))),
                    (None, ArmPhase::Pass(i)) => self.passes[i - 1].target(t).p,
                    (None, _) => motion.to_world(&base, &model.fk(&self.q_carry)),
                };
                PlanError::from(Unreachable {
                    name: format!("{} at t = {t:.3} s (world)", self.phase(t)),
                    x: p.x,
                    y: p.y,
                    z: p.z,
                    source,
                })
            };
            let sample = self
                .arm_sample(model, t, true)
                .map_err(|e| sample_err(None, e))?;
            // The blends are not IK solutions: check their limits here.
            model
                .limits
                .check(&sample.joint.q)
                .map_err(|e| sample_err(Some(&sample), e))?;
            let at = || format!("{} at t = {t:.3} s", sample.phase);
            let j = &sample.joint;
            let nozzle = || {
                let motion = ChassisMotion::from(&self.chassis.reference(t));
                motion.to_world(&base, &model.fk(&j.q))
            };
            check.joint_rates(model, j, at, nozzle)?;
            check.joint_torques(model, &dynamics, j, at)?;
        }
        Ok(check)
    }
}
