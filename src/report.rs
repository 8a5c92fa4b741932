//! The report of one mission: the verdict, the paper's figures beside ours, and where the agent
//! went. Everything outside `perf` is deterministic for a scenario and seed.

use serde::Serialize;

use crate::control_loop::metrics::Xyz;
use crate::mission::physics::PlantKind;
use crate::mission::{Ending, Mission, Outcome};

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub scenario: String,
    pub fire: String,
    pub plant: String,
    /// The standard's answer: the fire out and no re-ignition within the hold.
    pub verdict: Verdict,
    pub reason: String,
    /// When the fire went out for good (s from K1; absent while it burns at the end or when
    /// it re-ignited in the hold).
    pub fire_out_s: Option<f64>,
    /// The paper's claim: the mission done within the discharge time and every rated limit
    /// (each of `limits` ok), whatever the verdict.
    pub within_spec: bool,
    /// Each rated limit the run was held to, with its measured peak.
    pub limits: Vec<Limit>,
    pub plan: PlanSpeeds,
    pub timing_s: Timing,
    pub chassis_tracking: ChassisTracking,
    pub arm_tracking: ArmTracking,
    pub torque: Torque,
    pub peaks: Peaks,
    pub agent: Agent,
    pub flames: Flames,
    pub hold: Hold,
    /// What this run drew of the scenario's `[variation]` (absent: nothing was varied).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variation: Option<Variation>,
    pub sim: Sim,
    pub paper: Paper,
    pub perf: Perf,
}

/// One rated limit: the measured peak, the limit, and whether the peak is within it allowing
/// `tolerance` (a share of the limit) for the plant's numerical overshoot.
#[derive(Debug, Clone, Serialize)]
pub struct Limit {
    pub name: String,
    pub peak: f64,
    pub limit: f64,
    pub unit: &'static str,
    pub tolerance: f64,
    pub ok: bool,
}

/// The overshoot allowed on a measured speed or rate: the peaks are central differences of
/// measured positions over [`PEAK_WINDOW_S`], and a controller correcting an error runs a
/// little above its reference.
pub const SPEED_TOLERANCE: f64 = 0.01;

impl Limit {
    fn new(name: impl Into<String>, peak: f64, limit: f64, unit: &'static str, tol: f64) -> Self {
        Self {
            name: name.into(),
            peak,
            limit,
            unit,
            tolerance: tol,
            ok: peak.is_finite() && peak <= limit * (1.0 + tol),
        }
    }

    /// Every rated limit of a run: the chassis' and the nozzle's speeds, each joint's rate and
    /// torque, and the mission's total (Stage I + Stage II) against the discharge time, which
    /// is allowed one control period (the end is known to a step).
    fn all(report_total_s: f64, discharge_s: f64, dt: f64, p: &Peaks, t: &Torque) -> Vec<Self> {
        let mut out = vec![
            Self::new(
                "total (Stage I + Stage II) against the discharge",
                report_total_s,
                discharge_s,
                "s",
                dt / discharge_s,
            ),
            Self::new(
                "chassis ground speed",
                p.chassis_speed_mps,
                p.chassis_speed_limit_mps,
                "m/s",
                SPEED_TOLERANCE,
            ),
            Self::new(
                "nozzle speed in the passes",
                p.nozzle_pass_speed_mps,
                p.nozzle_speed_limit_mps,
                "m/s",
                SPEED_TOLERANCE,
            ),
        ];
        for j in 0..4 {
            out.push(Self::new(
                format!("θ{} rate", j + 1),
                p.joint_rate_rps[j],
                p.joint_rate_limit_rps[j],
                "rad/s",
                SPEED_TOLERANCE,
            ));
        }
        for j in 0..4 {
            // Applied torques: the drives saturate at the rating, so none is allowed over.
            out.push(Self::new(
                format!("θ{} torque", j + 1),
                t.peak_nm[j],
                t.limit_nm[j],
                "N·m",
                0.0,
            ));
        }
        out
    }
}

/// The run's seed and what it drew (see [`crate::scenario::variation`]).
#[derive(Debug, Clone, Serialize)]
pub struct Variation {
    pub seed: u64,
    #[serde(flatten)]
    pub drawn: crate::scenario::Draw,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Pass,
    Fail,
}

/// The speeds Stage I was planned at, and why they are below the scenario's.
#[derive(Debug, Clone, Serialize)]
pub struct PlanSpeeds {
    /// The timeline: the paper's or the fast plan (`[stage1] plan`).
    pub kind: crate::plan::PlanKind,
    /// The fraction of the scenario's speeds (1: as asked).
    pub time_scale: f64,
    pub chassis_speed_mps: f64,
    pub nozzle_speed_mps: f64,
    /// The limit a faster plan would break (absent: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slowed_by: Option<String>,
    /// `[stage1] pace = "discharge"`: the valve time from the first pass to the last K (s)
    /// the lap was slowed to, the discharge less the top spray and its blend (absent: not
    /// paced, or already as long).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paced_valve_s: Option<f64>,
    /// The fast plan: each pass's offset from abeam its face's middle (chassis time, s), and
    /// the range the arm's reach allowed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pass_offsets_s: Option<[crate::plan::PassOffset; 4]>,
}

/// One edge K(i) → K(i+1) of Stage I (mission times, s).
#[derive(Debug, Clone, Serialize)]
pub struct Edge {
    /// K(i) → K(i+1), measured on the chassis' motion (null: it did not reach one of them).
    pub duration: Option<f64>,
    /// When the arm's plan is back in its carry pose after side i's pass.
    pub arm_done: f64,
    /// When the chassis' reference reaches K(i+1), and when the chassis itself did (null:
    /// not reached, and `not_reached` says why).
    pub planned_k: f64,
    pub chassis_at_k: Option<f64>,
    pub not_reached: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Timing {
    /// K1 → K5, measured on the chassis' actual motion (null: it did not reach K1 or K5).
    pub stage1: Option<f64>,
    /// K5 → End: the top spray, the camera, Algorithm I's stops (null: K5 not reached).
    pub stage2: Option<f64>,
    /// K1 → End: from when the chassis crossed K1 (from the plan's K1, which the mission's
    /// clock starts at, when it did not).
    pub total: f64,
    pub discharge: f64,
    /// When the chassis' reference reaches K1, and when the chassis did (null: not reached,
    /// and `k1_not_reached` says why).
    pub planned_k1: f64,
    pub chassis_at_k1: Option<f64>,
    pub k1_not_reached: Option<String>,
    /// Each edge K(i) → K(i+1): how long it took, and the arm and the chassis at its end.
    pub edges: Vec<Edge>,
    /// Stage I over its edges (null with `stage1`).
    pub mean_edge: Option<f64>,
    /// Home → End.
    pub run: f64,
    pub valve_open: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ChassisTracking {
    /// The chassis controller's errors; e3 is against the course it steers (the heading plus
    /// the slip model's sideslip; the heading itself on a chassis without slip model).
    pub max_e1_mm: f64,
    pub max_e2_mm: f64,
    pub max_e3_deg: f64,
    /// When e1, e2 and e3, on the true pose, entered `settle_band` to stay inside it for the
    /// rest of the run-up from Home to K1 (null: they were outside it at its end, and
    /// `settle_reason` says how far).
    pub settle_s: Option<f64>,
    pub settle_band: crate::control_loop::SettleBand,
    /// Where the run-up ends (K1): the window of `settle_s`.
    pub settle_until_s: f64,
    pub settle_reason: Option<String>,
    /// The error the chassis starts from at Home: the scenario's `chassis.startup_error`
    /// plus the placement this run drew of `[variation]`.
    pub startup_error: crate::scenario::StartupError,
    /// The largest measured sideslip angle (°): how far the chassis drifted off its heading.
    pub max_sideslip_deg: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ArmTracking {
    /// Nozzle error in the world during the Stage I passes.
    pub mean_abs_mm: Xyz,
    pub max_abs_mm: Xyz,
}

#[derive(Debug, Clone, Serialize)]
pub struct Torque {
    pub peak_nm: [f64; 4],
    pub limit_nm: [f64; 4],
}

/// Over how long the measured positions are differenced for the peak speeds (s): sustained
/// speeds, not one control step's sensor noise (the window of `optimize`'s joint rates).
pub const PEAK_WINDOW_S: f64 = 0.05;

/// The largest speeds measured over the whole mission (Home → End), by central differences
/// of the measured positions over [`PEAK_WINDOW_S`], beside what they are held to: the
/// scenario's chassis and nozzle speeds and the URDF's joint rates.
#[derive(Debug, Clone, Serialize)]
pub struct Peaks {
    /// The chassis' ground speed (m/s), and what it is held to: the scenario's
    /// `chassis.speed_limit_mps`, else its `chassis.speed_mps`.
    pub chassis_speed_mps: f64,
    pub chassis_speed_limit_mps: f64,
    /// The nozzle point P in the world during the Stage I passes (m/s), and what it is held
    /// to: the scenario's `arm.nozzle_speed_limit_mps`, else its `arm.nozzle_speed_mps`.
    pub nozzle_pass_speed_mps: f64,
    pub nozzle_speed_limit_mps: f64,
    /// The nozzle in the world at any time, blends and aimed sprays included (m/s).
    pub nozzle_speed_mps: f64,
    /// |q̇| per joint (θ1…θ4, rad/s), and the URDF's rated speeds.
    pub joint_rate_rps: [f64; 4],
    pub joint_rate_limit_rps: [f64; 4],
}

impl Peaks {
    pub fn of(mission: &Mission, samples: &[crate::control_loop::Sample]) -> Self {
        let dt = mission.scenario.time.control_period_s;
        let half = ((PEAK_WINDOW_S / 2.0 / dt).round() as usize).max(1);
        // |Δp| / Δt over the window around sample i, for a point p of up to three coordinates.
        let rate = |i: usize, f: fn(&crate::control_loop::Sample) -> [f64; 3]| -> f64 {
            let (a, b) = (i.saturating_sub(half), (i + half).min(samples.len() - 1));
            let span = samples[b].t - samples[a].t;
            let (pa, pb) = (f(&samples[a]), f(&samples[b]));
            let d = (0..3).map(|k| (pb[k] - pa[k]).powi(2)).sum::<f64>().sqrt();
            if span > 0.0 {
                d / span
            } else {
                0.0
            }
        };
        const JOINTS: [fn(&crate::control_loop::Sample) -> [f64; 3]; 4] = [
            |x| [x.q[0], 0.0, 0.0],
            |x| [x.q[1], 0.0, 0.0],
            |x| [x.q[2], 0.0, 0.0],
            |x| [x.q[3], 0.0, 0.0],
        ];
        let mut peaks = Self {
            chassis_speed_mps: 0.0,
            chassis_speed_limit_mps: mission.scenario.chassis.speed_limit(),
            nozzle_pass_speed_mps: 0.0,
            nozzle_speed_limit_mps: mission.scenario.arm.nozzle_speed_limit(),
            nozzle_speed_mps: 0.0,
            joint_rate_rps: [0.0; 4],
            joint_rate_limit_rps: mission.model.limits.qd_max,
        };
        let in_pass = |k: usize| matches!(samples[k].phase, crate::plan::ArmPhase::Pass(_));
        for i in 0..samples.len() {
            let chassis = rate(i, |x| [x.chassis[0], x.chassis[1], 0.0]);
            peaks.chassis_speed_mps = peaks.chassis_speed_mps.max(chassis);
            let nozzle = rate(i, |x| x.nozzle);
            peaks.nozzle_speed_mps = peaks.nozzle_speed_mps.max(nozzle);
            // A window that reaches outside the pass measures the blend beside it.
            if in_pass(i.saturating_sub(half)) && in_pass((i + half).min(samples.len() - 1)) {
                peaks.nozzle_pass_speed_mps = peaks.nozzle_pass_speed_mps.max(nozzle);
            }
            for (j, joint) in JOINTS.iter().enumerate() {
                peaks.joint_rate_rps[j] = peaks.joint_rate_rps[j].max(rate(i, *joint));
            }
        }
        peaks
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Agent {
    pub kind: String,
    pub charge_kg: f64,
    pub used_kg: f64,
    pub remaining_kg: f64,
    pub on_fire_kg: f64,
    pub lost_kg: f64,
    /// The lost agent by where it went: ground, structure (stand, tray wall), out of range.
    pub lost_ground_kg: f64,
    pub lost_structure_kg: f64,
    pub lost_range_kg: f64,
    pub decayed_kg: f64,
    /// Where every kilogram discharged was at the end of the mission, before the hold; the
    /// parts sum to `fate.discharged_kg`.
    pub fate: crate::fire::AgentFate,
    /// Share of the burning area whose flame the agent knocked down before the charge ran
    /// out or the mission ended (0..1).
    pub coverage: f64,
    /// The powder, for a powder extinguisher: what it is, its file, and whether this
    /// extinguisher is the one it was calibrated on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub powder: Option<PowderReport>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PowderReport {
    pub name: String,
    pub file: String,
    /// "calibrated on 6 kg / 15 s 27A 183B", "predicted (powder calibrated on …)" or
    /// "uncalibrated powder".
    pub standing: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Flames {
    /// Connected burning regions at the start (fully involved: 1).
    pub initial: usize,
    /// Hot spots in the Stage II look by temperature alone (flames and glowing char), and the
    /// flames among them (those that flicker over the look's frames).
    pub hot_spots_stage2: usize,
    pub detected_stage2: usize,
    pub attacked_stage2: usize,
    pub unreachable_stage2: usize,
    /// Burning regions at the end (the fire's truth, not the camera's).
    pub remaining: usize,
    pub burning_cells: usize,
    pub cells: usize,
    /// Per burning surface: where the fire survived Stage I and the end.
    pub by_surface: Vec<crate::mission::SurfaceTally>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Hold {
    pub hold_s: f64,
    /// True when the scenario holds for less than the standard (EN 3: 3 min for class A).
    pub shortened: bool,
    pub reignited_at_s: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Sim {
    pub steps: u64,
    pub sim_s: f64,
    /// The chassis' max figures cover the control steps in [stage1_start_s, stage1_end_s]:
    /// from K1 (the start from Home is settle's) to the end of Stage I; the nozzle's, the
    /// passes in it.
    pub stage1_start_s: f64,
    pub stage1_end_s: f64,
    pub control_period_s: f64,
}

/// The paper's figures for class 20A.
#[derive(Debug, Clone, Serialize)]
pub struct Paper {
    pub edge_s: f64,
    pub stage1_s: f64,
    pub stage2_s: f64,
    pub total_s: f64,
    pub max_e1_mm: f64,
    pub max_e2_mm: f64,
    pub max_e3_deg: f64,
    pub settle_s: f64,
    pub nozzle_mean_abs_mm: Xyz,
}

/// Wall-clock figures: the only part of the report that changes from run to run.
#[derive(Debug, Clone, Serialize)]
pub struct Perf {
    pub wall_s: f64,
    pub real_time_factor: f64,
}

impl Report {
    pub fn new(mission: &Mission, outcome: &Outcome, plant: &str, wall_s: f64) -> Self {
        let s = &mission.scenario;
        let o = outcome;
        let metrics = &o.stage1_metrics;
        let charge = s.extinguisher.charge_kg.get();
        let (verdict, reason) = verdict(o);
        // Measured K1 and K5: a run whose chassis did not reach K5 (stopped on the way, or
        // the agent ran out in Stage I) has no Stage I or Stage II time; its total is K1 → End.
        let reached = &metrics.timing_s.k_reached_s;
        let k1 = reached[0].unwrap_or(o.t_k1);
        let k5 = reached[reached.len() - 1];
        let stage1 = metrics.timing_s.stage1_s;
        let stage2 = k5.map(|k5| (o.t_end - k5).max(0.0));
        let total = (o.t_end - k1).max(0.0);
        let a = &metrics.arm_tracking;
        let c = &metrics.chassis_tracking;
        let ledger = &o.ledger;
        let paper = &metrics.paper;
        let peaks = Peaks::of(mission, &o.samples);
        let torque = Torque {
            peak_nm: metrics.torque.peak_nm,
            limit_nm: metrics.torque.limit_nm,
        };
        let limits = Limit::all(
            total,
            s.extinguisher.discharge_time_s.get(),
            s.time.control_period_s,
            &peaks,
            &torque,
        );
        Report {
            scenario: mission.scenario_path.display().to_string(),
            fire: mission.fire.label(),
            plant: plant.to_string(),
            verdict,
            reason,
            fire_out_s: o.fire_out_at_s.map(|t| t - o.t_k1),
            within_spec: limits.iter().all(|l| l.ok),
            limits,
            plan: PlanSpeeds {
                kind: mission.stage1.config().layout.plan,
                pass_offsets_s: mission.stage1.lap().and_then(|p| p.pass_offsets_s),
                time_scale: mission.stage1.time_scale(),
                chassis_speed_mps: mission.stage1.speed_mps(),
                nozzle_speed_mps: mission.stage1.nozzle_speed_mps(),
                slowed_by: mission.stage1.slowed_by().map(str::to_string),
                paced_valve_s: mission.stage1.paced_valve_s(),
            },
            timing_s: Timing {
                stage1,
                stage2,
                total,
                discharge: s.extinguisher.discharge_time_s.get(),
                planned_k1: o.t_k1,
                chassis_at_k1: reached[0],
                k1_not_reached: metrics.timing_s.k_not_reached[0].clone(),
                edges: (0..mission.stage1.edges())
                    .map(|i| Edge {
                        duration: metrics.timing_s.edge_s[i],
                        arm_done: mission.stage1.arm_done(i),
                        planned_k: mission.stage1.k()[i + 1].t,
                        chassis_at_k: metrics.timing_s.k_reached_s[i + 1],
                        not_reached: metrics.timing_s.k_not_reached[i + 1].clone(),
                    })
                    .collect(),
                mean_edge: metrics.timing_s.mean_edge_s,
                run: o.t_end,
                valve_open: o.valve_open_s,
            },
            chassis_tracking: ChassisTracking {
                max_e1_mm: c.max_e1_mm,
                max_e2_mm: c.max_e2_mm,
                max_e3_deg: c.max_e3_deg,
                settle_s: c.settle_s,
                settle_band: c.settle_band,
                settle_until_s: c.settle_until_s,
                settle_reason: c.settle_reason.clone(),
                startup_error: mission.startup_error(
                    if plant == PlantKind::Model.label() || plant == "model" {
                        PlantKind::Model
                    } else {
                        PlantKind::Physics
                    },
                ),
                max_sideslip_deg: c.max_sideslip_deg,
            },
            arm_tracking: ArmTracking {
                mean_abs_mm: a.mean_abs_mm,
                max_abs_mm: a.max_abs_mm,
            },
            torque,
            peaks,
            agent: Agent {
                kind: s.extinguisher.agent.name().to_string(),
                charge_kg: charge,
                used_kg: o.agent_used_kg,
                remaining_kg: (charge - o.agent_used_kg).max(0.0),
                on_fire_kg: ledger.discharged_kg - ledger.lost_kg() - ledger.decayed_kg,
                lost_kg: ledger.lost_kg(),
                lost_ground_kg: ledger.lost_ground_kg,
                lost_structure_kg: ledger.lost_structure_kg,
                lost_range_kg: ledger.lost_range_kg,
                decayed_kg: ledger.decayed_kg,
                fate: o.fate,
                coverage: o.coverage,
                powder: mission.powder.as_ref().map(|p| PowderReport {
                    name: p.powder.name.clone(),
                    file: p.source.clone(),
                    standing: p
                        .powder
                        .standing(s.fire.class, charge, s.extinguisher.discharge_time_s.get())
                        .to_string(),
                }),
            },
            flames: Flames {
                initial: o.flames_initial,
                hot_spots_stage2: o.hot_spots_stage2,
                detected_stage2: o.flames_detected_stage2,
                attacked_stage2: o.stops.len(),
                unreachable_stage2: o.unreachable_flames,
                remaining: o.flames_remaining,
                burning_cells: o.burning_cells_end,
                by_surface: o.surfaces.clone(),
                cells: o.cells,
            },
            hold: Hold {
                hold_s: o.hold_s,
                shortened: o.hold_shortened,
                reignited_at_s: o.reignited_at_s,
            },
            variation: (!mission.draw.is_empty()).then_some(Variation {
                seed: s.seed,
                drawn: mission.draw,
            }),
            sim: Sim {
                steps: o.steps,
                sim_s: o.sim_s,
                stage1_start_s: o.t_k1,
                stage1_end_s: o.stage1_end_s(),
                control_period_s: s.time.control_period_s,
            },
            paper: Paper {
                edge_s: paper.edge_s,
                stage1_s: paper.stage1_s,
                stage2_s: 3.0,
                total_s: 14.824,
                max_e1_mm: paper.max_e1_mm,
                max_e2_mm: paper.max_e2_mm,
                max_e3_deg: paper.max_e3_deg,
                settle_s: paper.settle_s,
                nozzle_mean_abs_mm: paper.nozzle_mean_abs_mm,
            },
            perf: Perf {
                wall_s,
                real_time_factor: if wall_s > 0.0 { o.sim_s / wall_s } else { 0.0 },
            },
        }
    }

    /// Exit code of `firetwin run`: 0 pass, 1 fail.
    pub fn exit_code(&self) -> u8 {
        match self.verdict {
            Verdict::Pass => 0,
            Verdict::Fail => 1,
        }
    }

    /// The human summary, with the paper's figures beside ours.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let t = &self.timing_s;
        let p = &self.paper;
        let c = &self.chassis_tracking;
        let a = &self.arm_tracking;
        let verdict = match self.verdict {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
        };
        let _ = writeln!(
            out,
            "{} — {} fire, {} plant",
            self.scenario, self.fire, self.plant
        );
        let _ = writeln!(
            out,
            "verdict: {verdict}: {} (rests on the fire and agent calibrations, docs/assumptions.md){}",
            self.reason,
            self.fire_out_s
                .map(|t| format!("; fire out {t:.3} s after K1"))
                .unwrap_or_default()
        );
        let plan = &self.plan;
        if let Some(valve_s) = plan.paced_valve_s {
            let _ = writeln!(
                out,
                "plan: paced to the discharge at {:.3} of the scenario's speeds (chassis {:.3} m/s, nozzle {:.3} m/s): the valve runs {valve_s:.3} s from the first pass to K5, then the top spray{}",
                plan.time_scale,
                plan.chassis_speed_mps,
                plan.nozzle_speed_mps,
                plan.slowed_by
                    .as_deref()
                    .map(|why| format!("; no faster, {why}"))
                    .unwrap_or_default()
            );
        } else if plan.time_scale < 1.0 || plan.slowed_by.is_some() {
            let _ = writeln!(
                out,
                "plan: slowed to {:.3} of the scenario's speeds (chassis {:.3} m/s, nozzle {:.3} m/s): faster, {}",
                plan.time_scale,
                plan.chassis_speed_mps,
                plan.nozzle_speed_mps,
                plan.slowed_by.as_deref().unwrap_or("a limit would break")
            );
        }
        if let Some(offsets) = &plan.pass_offsets_s {
            // The horseshoe's passes 2 and 4 are the end faces' sweeps, not sides 2 and 4.
            let (title, names) = match plan.kind {
                crate::plan::PlanKind::Horseshoe => (
                    "horseshoe — placed from abeam",
                    [
                        "side 1",
                        "+x end from side 1",
                        "side 3",
                        "-x end from side 3",
                    ],
                ),
                _ => (
                    "fast — passes placed from abeam",
                    ["side 1", "side 2", "side 3", "side 4"],
                ),
            };
            let placed: Vec<String> = offsets
                .iter()
                .zip(names)
                .map(|(o, name)| {
                    format!(
                        "{name} {:+.2} s (reach {:+.2}…{:+.2})",
                        o.offset_s, o.earliest_s, o.latest_s
                    )
                })
                .collect();
            let _ = writeln!(out, "plan: {title}: {}", placed.join(", "));
        }
        // What each comparison with the paper is (see docs/model.md): the timing follows
        // from the standoff chosen from the paper's timing; the tracking is predicted on the
        // Rapier plant, and no check of the controllers on the model-only one (they track their
        // own equations there); Stage II and the verdict rest on the fire model's calibrations.
        let tracking = if self.plant.starts_with("model") {
            "no check: the plant is the controllers' own model"
        } else {
            "predicted"
        };
        let _ = writeln!(
            out,
            "                          firetwin      paper   what it is"
        );
        let _ = writeln!(
            out,
            "  mean edge (s)         {:>10} {:>10.3}   by construction (standoff from the paper's timing)",
            measured(t.mean_edge), p.edge_s
        );
        let _ = writeln!(
            out,
            "  Stage I (s)           {:>10} {:>10.3}   by construction",
            measured(t.stage1),
            p.stage1_s
        );
        let _ = writeln!(
            out,
            "  Stage II (s)          {:>10} {:>10.3}   rests on the fire and agent calibrations",
            measured(t.stage2),
            p.stage2_s
        );
        let _ = writeln!(
            out,
            "  total (s)             {:>10.3} {:>10.3}   discharge {:.3} s",
            t.total, p.total_s, t.discharge
        );
        let not_reached = std::iter::once(&t.k1_not_reached)
            .chain(t.edges.iter().map(|e| &e.not_reached))
            .enumerate()
            .filter_map(|(i, r)| r.as_ref().map(|r| (i + 1, r)));
        for (k, reason) in not_reached {
            let _ = writeln!(out, "  K{k}: {reason}");
        }
        let _ = writeln!(
            out,
            "  chassis max e1 (mm)   {:>10.3} {:>10.3}   {tracking}",
            c.max_e1_mm, p.max_e1_mm
        );
        let _ = writeln!(
            out,
            "  chassis max e2 (mm)   {:>10.3} {:>10.3}   {tracking}",
            c.max_e2_mm, p.max_e2_mm
        );
        let _ = writeln!(
            out,
            "  chassis max e3 (°)    {:>10.3} {:>10.3}   {tracking}; against heading + modelled sideslip",
            c.max_e3_deg, p.max_e3_deg
        );
        let settle = c
            .settle_s
            .map_or("never".to_string(), |s| format!("{s:.3}"));
        let e0 = &c.startup_error;
        let _ = writeln!(
            out,
            "  settle (s)            {:>10} {:>10.3}   predicted; from {} mm / {} mm / {}° at Home \
             into {} mm / {} mm / {}° before K1 ({:.3} s)",
            settle,
            p.settle_s,
            fmt_g(1e3 * e0.along_m),
            fmt_g(1e3 * e0.across_m),
            fmt_g(e0.heading_deg),
            1e3 * c.settle_band.e1_m,
            1e3 * c.settle_band.e2_m,
            c.settle_band.e3_deg,
            c.settle_until_s
        );
        if let Some(reason) = &c.settle_reason {
            let _ = writeln!(out, "    not settled: {reason}");
        }
        let _ = writeln!(
            out,
            "  max sideslip (°)      {:>10.3}          —   measured",
            c.max_sideslip_deg
        );
        let _ = writeln!(
            out,
            "  nozzle mean |e| (mm)  {:>4.2}/{:.2}/{:.2} {:>5.1}/{:.1}/{:.1}   (X/Y/Z) {tracking}",
            a.mean_abs_mm.x,
            a.mean_abs_mm.y,
            a.mean_abs_mm.z,
            p.nozzle_mean_abs_mm.x,
            p.nozzle_mean_abs_mm.y,
            p.nozzle_mean_abs_mm.z
        );
        let k = &self.peaks;
        let _ = writeln!(
            out,
            "peak speeds: chassis {:.3} m/s (limit {:.3}), nozzle {:.3} m/s in the passes (limit {:.3}), {:.3} m/s overall; joints {} rad/s",
            k.chassis_speed_mps,
            k.chassis_speed_limit_mps,
            k.nozzle_pass_speed_mps,
            k.nozzle_speed_limit_mps,
            k.nozzle_speed_mps,
            (0..4)
                .map(|j| format!("{:.2}/{:.2}", k.joint_rate_rps[j], k.joint_rate_limit_rps[j]))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let over: Vec<String> = self
            .limits
            .iter()
            .filter(|l| !l.ok)
            .map(|l| {
                format!(
                    "{} {:.3} of {:.3} {} OVER (+{:.1} %)",
                    l.name,
                    l.peak,
                    l.limit,
                    l.unit,
                    100.0 * (l.peak / l.limit - 1.0)
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "within spec: {} (the paper's claim: within the discharge and every rated limit, {} checked; speeds allow {:.0} %){}",
            if self.within_spec { "yes" } else { "NO" },
            self.limits.len(),
            100.0 * SPEED_TOLERANCE,
            if over.is_empty() {
                String::new()
            } else {
                format!(":\n  {}", over.join("\n  "))
            }
        );
        let g = &self.agent;
        let _ = writeln!(
            out,
            "agent: {:.3} of {:.3} kg {} used ({:.3} kg on the fire, {:.3} kg lost), valve open {:.3} s",
            g.used_kg, g.charge_kg, g.kind, g.on_fire_kg, g.lost_kg, t.valve_open
        );
        let fate = &g.fate;
        let on_fuel = if self.fire.ends_with('B') {
            "on the liquid"
        } else {
            "on the crib"
        };
        let _ = writeln!(
            out,
            "agent fate at the end: {:.3} kg reached the flames, {:.3} {on_fuel}, {:.3} on the structure, {:.3} beside, {:.3} out of range, {:.3} decayed, {:.3} airborne; coverage {:.1} % of the burning area knocked down",
            fate.reached_flames_kg,
            fate.on_fuel_kg,
            fate.structure_kg,
            fate.beside_kg,
            fate.out_of_range_kg,
            fate.decayed_kg,
            fate.airborne_kg,
            100.0 * g.coverage
        );
        if let Some(p) = &g.powder {
            let _ = writeln!(out, "powder: {} ({}), {}", p.name, p.file, p.standing);
        }
        let f = &self.flames;
        let _ = writeln!(
            out,
            "flames: Stage II camera found {} flickering of {} hot spot(s), attacked {}, {} remain ({} of {} cells burning)",
            f.detected_stage2,
            f.hot_spots_stage2,
            f.attacked_stage2,
            f.remaining,
            f.burning_cells,
            f.cells
        );
        if f.by_surface.len() > 1 {
            let faces: Vec<String> = f
                .by_surface
                .iter()
                .map(|s| {
                    format!(
                        "{} {}/{}→{}",
                        s.surface, s.burning_after_stage1, s.cells, s.burning_end
                    )
                })
                .collect();
            let _ = writeln!(
                out,
                "  burning after Stage I → at the end: {}",
                faces.join(", ")
            );
        }
        let h = &self.hold;
        let _ = writeln!(
            out,
            "hold: {:.0} s{}{}",
            h.hold_s,
            if h.shortened {
                " (shortened from the standard's; said so here)"
            } else {
                ""
            },
            h.reignited_at_s
                .map_or(String::new(), |t| format!(", re-ignited at {t:.1} s"))
        );
        let _ = writeln!(
            out,
            "sim: {} steps, {:.3} s simulated in {:.2} s wall ({:.1}× real time)",
            self.sim.steps, self.sim.sim_s, self.perf.wall_s, self.perf.real_time_factor
        );
        out
    }
}

fn verdict(o: &Outcome) -> (Verdict, String) {
    let out = o.burning_cells_end == 0;
    match o.ending {
        Ending::Diverged => (
            Verdict::Fail,
            format!("the simulation diverged at {:.3} s", o.ended_at_s),
        ),
        Ending::TimeLimit => (
            Verdict::Fail,
            format!("time limit reached at {:.3} s", o.ended_at_s),
        ),
        Ending::AgentExhausted if !out => (
            Verdict::Fail,
            format!(
                "agent exhausted at {:.3} s with {} flame(s) ({} cells) still burning",
                o.ended_at_s, o.flames_remaining, o.burning_cells_end
            ),
        ),
        _ if !out => (
            Verdict::Fail,
            format!(
                "{} flame(s) ({} cells) still burning at the end",
                o.flames_remaining, o.burning_cells_end
            ),
        ),
        _ => match o.reignited_at_s {
            Some(t) => (
                Verdict::Fail,
                format!(
                    "the fire re-ignited during the {:.0} s hold (at {t:.1} s)",
                    o.hold_s
                ),
            ),
            None => (
                Verdict::Pass,
                format!("fire out, no re-ignition within the {:.0} s hold", o.hold_s),
            ),
        },
    }
}

/// A figure as a person reads it: up to three decimals, trailing zeros dropped.
fn fmt_g(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// A measured time to three decimals, or "not reached".
fn measured(v: Option<f64>) -> String {
    v.map_or_else(|| "not reached".into(), |v| format!("{v:.3}"))
}
