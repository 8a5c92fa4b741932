//! The figures the paper reports for its simulation, measured on a run's log, with the
//! paper's own beside them.
//!
//! Definitions:
//! * chassis errors e1, e2, e3: those of the chassis controller (Fig. 13), max |·| over Stage
//!   I from K1 on; `settle_s` is the earliest time after which all three stay inside
//!   [`SettleBand`] for the rest of the run-up from Home to K1 (the ramp from rest on a
//!   straight, then the path at cruise up to K1): the convergence from the start-up error,
//!   as the paper's Fig. 15 (over the lap for a reference that starts at K1);
//!   `after_settle_max_*` are the maxima from the later of settle and K1;
//! * nozzle errors: world-frame |p − p_R| per axis while a pass is running (that is when the
//!   agent goes onto the fire), mean and max; `all_phases_max_abs_mm` over the whole run;
//! * torques: peak |τ| applied, against the URDF effort limits;
//! * timing: when the real chassis crosses the line through K(i) normal to the path (linear
//!   interpolation between samples); edge i = K(i) → K(i+1), Stage I = K1 → K5;
//! * sliding: first time each |s_i| is inside its boundary layer, and the largest |s_i|
//!   after that (for the sign function, Φ = 0: the first sign change, and the chattering
//!   amplitude after it).

use serde::{Deserialize, Serialize};

use super::run::{RunLog, Sample};
use crate::control::chatter::{Chatter, ChatterMeter};
use crate::plan::ArmPhase;
use crate::robot::RobotModel;

/// "Approximately zero" for the settle time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettleBand {
    pub e1_m: f64,
    pub e2_m: f64,
    pub e3_deg: f64,
}

impl Default for SettleBand {
    /// 1 mm, 1 mm, 0.05°: about 5 % of the paper's largest e1, and well inside the nozzle
    /// tolerance.
    fn default() -> Self {
        Self {
            e1_m: 0.001,
            e2_m: 0.001,
            e3_deg: 0.05,
        }
    }
}

/// The paper's figures for class 20A at 0.88 m/s (chassis) and 1.4 m/s (nozzle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperFigures {
    pub max_e1_mm: f64,
    pub max_e2_mm: f64,
    pub max_e3_deg: f64,
    pub settle_s: f64,
    pub nozzle_mean_abs_mm: Xyz,
    pub edge_s: f64,
    pub stage1_s: f64,
}

pub const PAPER_20A: PaperFigures = PaperFigures {
    max_e1_mm: 18.7,
    max_e2_mm: 0.06,
    max_e3_deg: 0.59,
    settle_s: 0.4,
    nozzle_mean_abs_mm: Xyz {
        x: 2.6,
        y: 1.8,
        z: 1.2,
    },
    edge_s: 2.956,
    stage1_s: 11.824,
};

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Xyz {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Xyz {
    fn from_array(a: [f64; 3]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            z: a[2],
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChassisTracking {
    pub max_e1_mm: f64,
    pub max_e2_mm: f64,
    pub max_e3_deg: f64,
    /// When e1, e2 and e3 entered [`SettleBand`] to stay inside it until `settle_until_s`
    /// (None: they were outside it at the last sample before then; `settle_reason` says how
    /// far).
    pub settle_s: Option<f64>,
    /// The end of the window settle is measured over: K1, the end of the run-up from Home
    /// (K5 for a reference that starts at K1).
    pub settle_until_s: f64,
    /// Why there is no `settle_s`: the errors where the window ends.
    pub settle_reason: Option<String>,
    pub after_settle_max_e1_mm: f64,
    pub after_settle_max_e2_mm: f64,
    pub after_settle_max_e3_deg: f64,
    /// The band `settle_s` is measured with.
    pub settle_band: SettleBand,
    /// Largest measured sideslip angle |atan(v_y / v)| (°), and the largest the slip model
    /// predicted from the measured twist.
    pub max_sideslip_deg: f64,
    pub max_sideslip_model_deg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArmTracking {
    pub mean_abs_mm: Xyz,
    pub max_abs_mm: Xyz,
    pub all_phases_max_abs_mm: Xyz,
    /// Largest joint error |q_R − q| during the passes (mrad).
    pub max_joint_error_mrad: [f64; 4],
    pub pass_samples: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TorqueUse {
    pub peak_nm: [f64; 4],
    pub limit_nm: [f64; 4],
    /// Samples where Eq. 7 asked for more than the limit on some joint.
    pub saturated_samples: usize,
}

impl TorqueUse {
    pub fn within_limits(&self) -> bool {
        self.saturated_samples == 0
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    /// Measured on the chassis' actual motion (four edges of a lap; one at a tray's station,
    /// where the chassis stands still and the plan's times are taken); None when the chassis
    /// did not reach one of the edge's K.
    pub edge_s: Vec<Option<f64>>,
    /// When the chassis actually reached K1…K5 (K1, K2 at a tray), or None with
    /// `k_not_reached`'s reason. Never the plan's time in place of a measured one.
    pub k_reached_s: Vec<Option<f64>>,
    /// Why each K that was not reached is not (None: reached).
    pub k_not_reached: Vec<Option<String>>,
    /// K1 → K(n+1) over the edges (None unless both were reached).
    pub mean_edge_s: Option<f64>,
    pub stage1_s: Option<f64>,
    /// From the plan (the reference's K times).
    pub planned_edge_s: Vec<f64>,
    pub planned_stage1_s: f64,
    /// Whole run, Home to stop.
    pub run_s: f64,
}

/// How long before its planned time, and after Stage I's last K, the crossing of a K's line
/// is looked for (s); a K other than the last must be crossed before the plan reaches the
/// next one.
pub const K_SEARCH_S: f64 = 1.0;

/// A run whose first sample lies this close to a K's line starts on it (m).
const ON_THE_LINE_M: f64 = 1e-9;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChatterReport {
    /// τ per joint (N·m/s and N·m).
    pub arm_tau: [Chatter; 4],
    /// Commanded [v̇, ẇ] (m/s³ and m/s², rad/s³ and rad/s²).
    pub chassis_accel: [Chatter; 2],
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlidingReport {
    pub chassis_boundary: [f64; 2],
    pub chassis_reach_s: [Option<f64>; 2],
    pub chassis_max_abs_s_after_reach: [f64; 2],
    pub arm_boundary: [f64; 4],
    pub arm_reach_s: [Option<f64>; 4],
    pub arm_max_abs_s_after_reach: [f64; 4],
}

/// Everything a model-only (or physics) run is judged by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlMetrics {
    pub chassis_tracking: ChassisTracking,
    pub arm_tracking: ArmTracking,
    pub torque: TorqueUse,
    pub timing_s: Timing,
    pub chatter: ChatterReport,
    pub sliding: SlidingReport,
    pub paper: PaperFigures,
}

/// First time the signal is inside ±phi (Φ = 0: first sign change), and the largest |x| from
/// then on.
fn reaching(samples: &[Sample], phi: f64, get: impl Fn(&Sample) -> f64) -> (Option<f64>, f64) {
    let mut reached = None;
    let mut prev: Option<f64> = None;
    let mut max_after: f64 = 0.0;
    for s in samples {
        let x = get(s);
        if reached.is_none() {
            let inside = if phi > 0.0 {
                x.abs() <= phi
            } else {
                x == 0.0 || prev.is_some_and(|p| p * x < 0.0)
            };
            if inside {
                reached = Some(s.t);
            }
            prev = Some(x);
        }
        if reached.is_some() {
            max_after = max_after.max(x.abs());
        }
    }
    (reached, max_after)
}

/// When the chassis crosses the line through (px, py) normal to heading `phi` in the
/// direction of `phi`, searching [t0, t1] of `track` ((t, x, y) per sample).
fn crossing(
    track: &[(f64, f64, f64)],
    px: f64,
    py: f64,
    phi: f64,
    t0: f64,
    t1: f64,
) -> Option<f64> {
    let (s, c) = phi.sin_cos();
    let g = |&(_, x, y): &(f64, f64, f64)| (x - px) * c + (y - py) * s;
    track
        .windows(2)
        .filter(|w| w[0].0 >= t0 && w[1].0 <= t1)
        .find_map(|w| {
            let (g0, g1) = (g(&w[0]), g(&w[1]));
            (g0 < 0.0 && g1 >= 0.0).then(|| w[0].0 + (w[1].0 - w[0].0) * (-g0) / (g1 - g0))
        })
        .or_else(|| {
            // A run that starts on the line (the reference leaving K1 with the chassis there).
            track
                .first()
                .filter(|x| x.0 >= t0 && g(x).abs() <= ON_THE_LINE_M)
                .map(|x| x.0)
        })
}

impl ControlMetrics {
    pub fn from_log(model: &RobotModel, log: &RunLog) -> Self {
        let samples = &log.samples;
        let plan = &log.plan;
        let cfg = &log.config;
        let dt = cfg.control_period_s;
        let t_k5 = plan.t_last_k();

        // Chassis errors.
        let band = &cfg.settle_band;
        let outside = |x: &Sample| {
            x.e[0].abs() > band.e1_m
                || x.e[1].abs() > band.e2_m
                || x.e[2].abs().to_degrees() > band.e3_deg
        };
        let t_k1 = plan.k()[0].t;
        // The run-up from Home to K1; a reference that starts at K1 has none, and settles
        // over the lap.
        let settle_until_s = if t_k1 > 0.0 { t_k1 } else { t_k5 };
        let window = || samples.iter().filter(|x| x.t < settle_until_s);
        let last_outside = window().rev().find(|x| outside(x)).map(|x| x.t);
        // Settled only if some sample after the last one outside the band is inside it.
        let last = window().next_back();
        let settle_s = match (last_outside, last) {
            (None, Some(_)) => Some(0.0),
            (Some(t), Some(last)) if t < last.t => Some(t + dt),
            _ => None,
        };
        let settle_reason = match (settle_s, last) {
            (Some(_), _) => None,
            (None, Some(x)) => Some(format!(
                "outside the band where the window ends ({:.3} s): e1 {:.3} mm, e2 {:.3} mm, \
                 e3 {:.3}°",
                x.t,
                1e3 * x.e[0],
                1e3 * x.e[1],
                x.e[2].to_degrees()
            )),
            (None, None) => Some("no sample before K1".into()),
        };
        let max_e = |from: f64| {
            samples
                .iter()
                .filter(|x| x.t >= from)
                .fold([0.0f64; 3], |m, x| {
                    std::array::from_fn(|i| m[i].max(x.e[i].abs()))
                })
        };
        // The max figures are Stage I's from K1 on: the start from Home, and the placement's
        // error there, are settle's to report, not theirs.
        let all = max_e(t_k1);
        let after = max_e(settle_s.unwrap_or(f64::INFINITY).max(t_k1));
        let chassis_tracking = ChassisTracking {
            max_e1_mm: 1e3 * all[0],
            max_e2_mm: 1e3 * all[1],
            max_e3_deg: all[2].to_degrees(),
            settle_s,
            settle_until_s,
            settle_reason,
            after_settle_max_e1_mm: 1e3 * after[0],
            after_settle_max_e2_mm: 1e3 * after[1],
            after_settle_max_e3_deg: after[2].to_degrees(),
            settle_band: *band,
            max_sideslip_deg: samples
                .iter()
                .filter(|x| x.t >= t_k1)
                .fold(0.0f64, |m, x| m.max(x.sideslip.abs()))
                .to_degrees(),
            max_sideslip_model_deg: samples
                .iter()
                .filter(|x| x.t >= t_k1)
                .fold(0.0f64, |m, x| m.max(x.sideslip_model.abs()))
                .to_degrees(),
        };

        // Nozzle errors.
        let mut sum = [0.0; 3];
        let mut max = [0.0f64; 3];
        let mut all_max = [0.0f64; 3];
        let mut joint = [0.0f64; 4];
        let mut n = 0usize;
        for x in samples {
            let err: [f64; 3] = std::array::from_fn(|i| (x.nozzle[i] - x.nozzle_ref[i]).abs());
            for i in 0..3 {
                all_max[i] = all_max[i].max(err[i]);
            }
            if matches!(x.phase, ArmPhase::Pass(_)) {
                n += 1;
                for i in 0..3 {
                    sum[i] += err[i];
                    max[i] = max[i].max(err[i]);
                }
                for i in 0..4 {
                    joint[i] = joint[i].max((x.q_ref[i] - x.q[i]).abs());
                }
            }
        }
        let mean = sum.map(|s| if n > 0 { 1e3 * s / n as f64 } else { 0.0 });
        let arm_tracking = ArmTracking {
            mean_abs_mm: Xyz::from_array(mean),
            max_abs_mm: Xyz::from_array(max.map(|m| 1e3 * m)),
            all_phases_max_abs_mm: Xyz::from_array(all_max.map(|m| 1e3 * m)),
            max_joint_error_mrad: joint.map(|j| 1e3 * j),
            pass_samples: n,
        };

        // Torques.
        let limit = model.limits.tau_max;
        let mut peak = [0.0f64; 4];
        let mut saturated = 0;
        for x in samples {
            for i in 0..4 {
                peak[i] = peak[i].max(x.tau[i].abs());
            }
            if (0..4).any(|i| x.tau_cmd[i].abs() > limit[i]) {
                saturated += 1;
            }
        }
        let torque = TorqueUse {
            peak_nm: peak,
            limit_nm: limit,
            saturated_samples: saturated,
        };

        // Timing on the actual motion: the log's samples and, for a K the chassis reaches
        // late, the ones the run logged after the plan's last K.
        let track: Vec<(f64, f64, f64)> = samples
            .iter()
            .chain(&log.after)
            .map(|x| (x.t, x.chassis[0], x.chassis[1]))
            .collect();
        let logged_until = track.last().map_or(0.0, |x| x.0);
        let ks = plan.k();
        let (k_reached_s, k_not_reached): (Vec<Option<f64>>, Vec<Option<String>>) = ks
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let t_end_search = ks.get(i + 1).map_or(t_k5 + K_SEARCH_S, |next| next.t);
                if !plan.drives_through_k() {
                    // At a tray the chassis stands still at its station: the K are the plan's.
                    return (Some(k.t), None);
                }
                match crossing(&track, k.x, k.y, k.phi, k.t - K_SEARCH_S, t_end_search) {
                    Some(t) => (Some(t), None),
                    None if logged_until < k.t - K_SEARCH_S => (
                        None,
                        Some(format!(
                            "not reached: the run ended at {logged_until:.3} s, before K{} \
                             (planned {:.3} s)",
                            i + 1,
                            k.t
                        )),
                    ),
                    None => (
                        None,
                        Some(format!(
                            "not reached: the chassis did not cross the line through K{} \
                             normal to its path between {:.3} s and {:.3} s (planned {:.3} s)",
                            i + 1,
                            k.t - K_SEARCH_S,
                            t_end_search.min(logged_until),
                            k.t
                        )),
                    ),
                }
            })
            .unzip();
        let edges = plan.edges();
        let between = |a: usize, b: usize| Some(k_reached_s[b]? - k_reached_s[a]?);
        let edge_s: Vec<Option<f64>> = (0..edges).map(|i| between(i, i + 1)).collect();
        let stage1_s = between(0, edges);
        let timing_s = Timing {
            edge_s,
            mean_edge_s: stage1_s.map(|s| s / edges as f64),
            stage1_s,
            k_reached_s,
            k_not_reached,
            planned_edge_s: (1..=edges).map(|i| plan.edge_s(i)).collect(),
            planned_stage1_s: plan.stage1_s(),
            run_s: samples.last().map_or(0.0, |x| x.t),
        };

        // Chattering.
        let meter = || ChatterMeter::new(dt);
        let mut arm_m = [meter(); 4];
        let mut ch_m = [meter(); 2];
        for x in samples {
            for i in 0..4 {
                arm_m[i].push(x.tau[i]);
            }
            for i in 0..2 {
                ch_m[i].push(x.chassis_accel[i]);
            }
        }
        let chatter = ChatterReport {
            arm_tau: arm_m.map(|m| m.result()),
            chassis_accel: ch_m.map(|m| m.result()),
        };

        // Sliding surfaces.
        let cb = cfg.chassis_smc.boundary_layer;
        let ab = cfg.arm_smc.boundary_layer;
        let ch: [(Option<f64>, f64); 2] =
            std::array::from_fn(|i| reaching(samples, cb[i], |x| x.s_chassis[i]));
        let arm: [(Option<f64>, f64); 4] =
            std::array::from_fn(|i| reaching(samples, ab[i], |x| x.s_arm[i]));
        let sliding = SlidingReport {
            chassis_boundary: cb,
            chassis_reach_s: ch.map(|c| c.0),
            chassis_max_abs_s_after_reach: ch.map(|c| c.1),
            arm_boundary: ab,
            arm_reach_s: arm.map(|a| a.0),
            arm_max_abs_s_after_reach: arm.map(|a| a.1),
        };

        Self {
            chassis_tracking,
            arm_tracking,
            torque,
            timing_s,
            chatter,
            sliding,
            paper: PAPER_20A,
        }
    }

    /// A table of these figures beside the paper's, for people.
    pub fn paper_table(&self) -> String {
        let c = &self.chassis_tracking;
        let a = &self.arm_tracking;
        let t = &self.timing_s;
        let p = &self.paper;
        let settle = c
            .settle_s
            .map_or_else(|| "never".to_string(), |s| format!("{s:.3}"));
        let mut rows: Vec<(String, String, String)> = vec![
            (
                "chassis max e1 (mm)".into(),
                format!("{:.3}", c.max_e1_mm),
                format!("{}", p.max_e1_mm),
            ),
            (
                "chassis max e2 (mm)".into(),
                format!("{:.3}", c.max_e2_mm),
                format!("{}", p.max_e2_mm),
            ),
            (
                "chassis max e3 (deg)".into(),
                format!("{:.3}", c.max_e3_deg),
                format!("{}", p.max_e3_deg),
            ),
            (
                "chassis settle (s)".into(),
                settle,
                format!("{}", p.settle_s),
            ),
        ];
        for (axis, mean, max, paper) in [
            ("X", a.mean_abs_mm.x, a.max_abs_mm.x, p.nozzle_mean_abs_mm.x),
            ("Y", a.mean_abs_mm.y, a.max_abs_mm.y, p.nozzle_mean_abs_mm.y),
            ("Z", a.mean_abs_mm.z, a.max_abs_mm.z, p.nozzle_mean_abs_mm.z),
        ] {
            rows.push((
                format!("nozzle mean |error| {axis} (mm)"),
                format!("{mean:.3}"),
                format!("{paper}"),
            ));
            rows.push((
                format!("nozzle max |error| {axis} (mm)"),
                format!("{max:.3}"),
                "—".into(),
            ));
        }
        for i in 0..4 {
            rows.push((
                format!(
                    "peak |τ{}| (N·m, limit {:.0})",
                    i + 1,
                    self.torque.limit_nm[i]
                ),
                format!("{:.1}", self.torque.peak_nm[i]),
                "—".into(),
            ));
        }
        let measured =
            |x: Option<f64>| x.map_or_else(|| "not reached".into(), |e| format!("{e:.3}"));
        for (i, e) in t.edge_s.iter().enumerate() {
            rows.push((format!("edge {} (s)", i + 1), measured(*e), "—".into()));
        }
        rows.push((
            "mean edge (s)".into(),
            measured(t.mean_edge_s),
            format!("{}", p.edge_s),
        ));
        rows.push((
            "Stage I, K1 → K5 (s)".into(),
            measured(t.stage1_s),
            format!("{}", p.stage1_s),
        ));
        let mut out = format!("{:<34} {:>12} {:>8}\n", "figure", "firetwin", "paper");
        for (name, ours, theirs) in rows {
            out.push_str(&format!("{name:<34} {ours:>12} {theirs:>8}\n"));
        }
        out
    }
}
