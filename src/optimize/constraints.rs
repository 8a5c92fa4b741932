//! What one evaluation measures on its missions: the objective's figures and the design
//! constraints — every fire out within its discharge time, joint rates and efforts within the
//! URDF's limits, the tipping margin, and the reach.
//!
//! Definitions (on the logged control steps of the whole mission, Stage I and II):
//! * joint rate: |q̇_i| / q̇_max,i, q̇ by central differences of the measured q over
//!   [`WINDOW_S`] (sustained speed, not one step's noise); the planner also refuses a
//!   reference above the limits before anything runs;
//! * effort: |τ_cmd,i| / τ_max,i, the torque the arm controller asks for before the actuator
//!   saturates it (an applied torque never exceeds the limit, so it cannot show a violation);
//! * tipping margin: the distance from the zero-moment point of the whole robot (every URDF
//!   link, the arm at the measured q, the payload at the nozzle) to the nearest edge of the
//!   tracks' ground rectangle, quasi-static: the chassis' forward acceleration (from the
//!   measured speed over [`WINDOW_S`]) and its centripetal acceleration v·ω shift it, the
//!   arm's own accelerations relative to the chassis are left out;
//! * reach: the planner refuses a pass or a stop the arm cannot reach (an infeasible point);
//!   a run must also leave no Stage II flame unreachable, and `reach_margin_deg` is the
//!   reference's smallest distance to a joint limit of θ2, θ3 or to ψ's range.

use std::collections::BTreeMap;

use nalgebra::{Point3, Vector3, Vector4};
use serde::Serialize;

use crate::mission::{Mission, Outcome};
use crate::report::{Report, Verdict};
use crate::robot::model::{ARM_JOINTS, NOZZLE_LINK, TRACK_LINKS};
use crate::robot::{ArmLimits, RobotModel};

/// Window of the central differences (s).
pub const WINDOW_S: f64 = 0.05;
/// The tipping margin is evaluated every this many seconds of the log.
const TIP_STEP_S: f64 = 0.02;

/// One scenario's run, reduced to the figures the constraints and objectives need.
#[derive(Debug, Clone, Serialize)]
pub struct MissionFigures {
    pub pass: bool,
    pub reason: String,
    /// Discharge time − (K1 → End) (s).
    pub time_margin_s: f64,
    pub total_s: f64,
    pub rate_ratio: f64,
    pub effort_ratio: f64,
    pub peak_torque_nm: f64,
    pub tip_margin_m: f64,
    pub unreachable_flames: usize,
    pub reach_margin_deg: f64,
}

/// The robot's mass distribution for the tipping margin.
struct MassModel {
    /// Each link with a mass: (name, mass, centre of mass in the link frame).
    links: Vec<(String, f64, Vector3<f64>)>,
    payload_kg: f64,
    /// The tracks' ground rectangle in the chassis frame: x and y ranges.
    x: (f64, f64),
    y: (f64, f64),
}

impl MassModel {
    fn new(model: &RobotModel, payload_kg: f64) -> Self {
        let links = model
            .urdf
            .links
            .iter()
            .filter(|l| l.inertial.mass.value > 0.0)
            .map(|l| {
                (
                    l.name.clone(),
                    l.inertial.mass.value,
                    Vector3::from(l.inertial.origin.xyz.0),
                )
            })
            .collect();
        let poses = model.link_poses(&BTreeMap::new());
        let c = &model.chassis;
        let mut x = (f64::INFINITY, f64::NEG_INFINITY);
        let mut y = (f64::INFINITY, f64::NEG_INFINITY);
        for track in TRACK_LINKS {
            let p = poses
                .get(track)
                .map_or(Vector3::zeros(), |p| p.translation.vector);
            x = (
                x.0.min(p.x - c.track_length / 2.0),
                x.1.max(p.x + c.track_length / 2.0),
            );
            y = (
                y.0.min(p.y - c.track_width / 2.0),
                y.1.max(p.y + c.track_width / 2.0),
            );
        }
        Self {
            links,
            payload_kg,
            x,
            y,
        }
    }

    /// The whole robot's centre of mass in the chassis frame with the arm at `q`.
    fn com(&self, model: &RobotModel, q: &[f64; 4]) -> Vector3<f64> {
        let u = crate::robot::coords::to_urdf(&Vector4::from(*q));
        let values: BTreeMap<&str, f64> =
            ARM_JOINTS.iter().copied().zip(u.iter().copied()).collect();
        let poses = model.link_poses(&values);
        let mut sum = Vector3::zeros();
        let mut mass = 0.0;
        for (name, m, com) in &self.links {
            if let Some(pose) = poses.get(name) {
                sum += *m * (pose * Point3::from(*com)).coords;
                mass += m;
            }
        }
        if self.payload_kg > 0.0 {
            if let Some(pose) = poses.get(NOZZLE_LINK) {
                sum += self.payload_kg * pose.translation.vector;
                mass += self.payload_kg;
            }
        }
        sum / mass
    }

    /// Distance from (x, y) to the nearest edge of the ground rectangle; negative outside.
    fn margin(&self, x: f64, y: f64) -> f64 {
        (x - self.x.0)
            .min(self.x.1 - x)
            .min(y - self.y.0)
            .min(self.y.1 - y)
    }
}

/// Central difference of `f` over the samples around `i`, `half` samples each side.
fn rate(
    samples: &[crate::control_loop::Sample],
    i: usize,
    half: usize,
    f: impl Fn(usize) -> f64,
) -> f64 {
    let a = i.saturating_sub(half);
    let b = (i + half).min(samples.len() - 1);
    let dt = samples[b].t - samples[a].t;
    if dt > 0.0 {
        (f(b) - f(a)) / dt
    } else {
        0.0
    }
}

impl MissionFigures {
    pub fn of(mission: &Mission, outcome: &Outcome, report: &Report) -> Self {
        let model = &mission.model;
        let limits: &ArmLimits = &model.limits;
        let samples = &outcome.samples;
        let dt = mission.scenario.time.control_period_s;
        let half = ((WINDOW_S / 2.0 / dt).round() as usize).max(1);
        let tip_every = ((TIP_STEP_S / dt).round() as usize).max(1);
        let mass = MassModel::new(model, mission.scenario.robot.payload_kg.get());
        let mut rate_ratio: f64 = 0.0;
        let mut effort_ratio: f64 = 0.0;
        let mut tip = f64::INFINITY;
        let mut reach = f64::INFINITY;
        let gravity = mission.scenario.gravity_mps2;
        for (i, s) in samples.iter().enumerate() {
            for j in 0..4 {
                let qd = rate(samples, i, half, |k| samples[k].q[j]);
                rate_ratio = rate_ratio.max(qd.abs() / limits.qd_max[j]);
                effort_ratio = effort_ratio.max(s.tau_cmd[j].abs() / limits.tau_max[j]);
            }
            let q = &s.q_ref;
            let psi = ArmLimits::psi(&Vector4::from(*q));
            for m in [
                q[1] - limits.q_lower[1],
                limits.q_upper[1] - q[1],
                q[2] - limits.q_lower[2],
                limits.q_upper[2] - q[2],
                psi - limits.psi_min,
                limits.psi_max - psi,
            ] {
                reach = reach.min(m.to_degrees());
            }
            if i % tip_every == 0 {
                let com = mass.com(model, &s.q);
                let (v, w) = (s.chassis[3], s.chassis[4]);
                let a_forward = rate(samples, i, half, |k| samples[k].chassis[3]);
                let a_side = v * w;
                let zmp_x = com.x - com.z * a_forward / gravity;
                let zmp_y = com.y - com.z * a_side / gravity;
                tip = tip.min(mass.margin(zmp_x, zmp_y));
            }
        }
        let t = &report.timing_s;
        let finite_or = |x: f64, bad: f64| if x.is_finite() { x } else { bad };
        Self {
            pass: report.verdict == Verdict::Pass,
            reason: report.reason.clone(),
            time_margin_s: finite_or(t.discharge - t.total, -t.discharge),
            total_s: finite_or(t.total, f64::INFINITY),
            rate_ratio: finite_or(rate_ratio, f64::INFINITY),
            effort_ratio: finite_or(effort_ratio, f64::INFINITY),
            peak_torque_nm: report
                .torque
                .peak_nm
                .iter()
                .fold(0.0, |a: f64, &b| a.max(b)),
            tip_margin_m: finite_or(tip, f64::NEG_INFINITY),
            unreachable_flames: report.flames.unreachable_stage2,
            reach_margin_deg: finite_or(reach, f64::NEG_INFINITY),
        }
    }
}

/// The constraints of one evaluation over all its scenarios: the worst of each.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraints {
    /// Scenarios whose mission failed (fire not out, re-ignition, agent exhausted, …).
    pub fires_failed: usize,
    /// Smallest discharge time − mission time (s); must be ≥ 0.
    pub time_margin_s: f64,
    /// Largest joint rate over its limit; must be ≤ 1.
    pub rate_ratio: f64,
    /// Largest commanded torque over its limit; must be ≤ 1.
    pub effort_ratio: f64,
    /// Smallest tipping margin (m); must be ≥ the required one.
    pub tip_margin_m: f64,
    /// Stage II flames the arm could not reach; must be 0.
    pub unreachable_flames: usize,
    /// Smallest distance of the reference to a joint limit (°); must be ≥ 0.
    pub reach_margin_deg: f64,
}

impl Constraints {
    pub fn of(figures: &[MissionFigures]) -> Self {
        let min =
            |f: fn(&MissionFigures) -> f64| figures.iter().map(f).fold(f64::INFINITY, f64::min);
        let max =
            |f: fn(&MissionFigures) -> f64| figures.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        Self {
            fires_failed: figures.iter().filter(|f| !f.pass).count(),
            time_margin_s: min(|f| f.time_margin_s),
            rate_ratio: max(|f| f.rate_ratio),
            effort_ratio: max(|f| f.effort_ratio),
            tip_margin_m: min(|f| f.tip_margin_m),
            unreachable_flames: figures.iter().map(|f| f.unreachable_flames).sum(),
            reach_margin_deg: min(|f| f.reach_margin_deg),
        }
    }

    /// How far outside the constraints, each term scaled to about 1 for a clear violation;
    /// 0 when all hold.
    pub fn violation(&self, min_tip_margin_m: f64) -> f64 {
        let over = |x: f64| if x > 0.0 { x } else { 0.0 };
        self.fires_failed as f64
            + over(-self.time_margin_s) / 10.0
            + over(self.rate_ratio - 1.0)
            + over(self.effort_ratio - 1.0)
            + over(min_tip_margin_m - self.tip_margin_m) / 0.1
            + self.unreachable_flames as f64
            + over(-self.reach_margin_deg) / 10.0
    }

    /// The first constraint that does not hold, in words; None when all hold.
    pub fn broken(&self, min_tip_margin_m: f64) -> Option<String> {
        if self.fires_failed > 0 {
            return Some(format!("{} mission(s) failed", self.fires_failed));
        }
        if !(self.time_margin_s >= 0.0) {
            return Some(format!(
                "the mission takes {:.3} s longer than the discharge",
                -self.time_margin_s
            ));
        }
        if !(self.rate_ratio <= 1.0) {
            return Some(format!(
                "a joint rate reaches {:.3} × its limit",
                self.rate_ratio
            ));
        }
        if !(self.effort_ratio <= 1.0) {
            return Some(format!(
                "a joint torque command reaches {:.3} × its limit",
                self.effort_ratio
            ));
        }
        if !(self.tip_margin_m >= min_tip_margin_m) {
            return Some(format!(
                "tipping margin {:.3} m, below {min_tip_margin_m} m",
                self.tip_margin_m
            ));
        }
        if self.unreachable_flames > 0 {
            return Some(format!(
                "{} Stage II flame(s) out of reach",
                self.unreachable_flames
            ));
        }
        if !(self.reach_margin_deg >= 0.0) {
            return Some(format!(
                "the reference crosses a joint limit by {:.3}°",
                -self.reach_margin_deg
            ));
        }
        None
    }
}
