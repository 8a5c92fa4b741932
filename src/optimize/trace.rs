//! The search trace: one row per evaluation — the key values, the objective, the verdict,
//! each constraint's value — as CSV or JSON (with the problem's definition). Nothing here
//! depends on the wall clock or the number of jobs, so the same run gives the same bytes.

use serde::Serialize;

use super::constraints::Constraints;
use super::{Objective, Vary};
use crate::mission::physics::PlantKind;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Every mission ran and every constraint holds.
    Feasible,
    /// Every mission ran; a constraint does not hold (see `reason`).
    Infeasible,
    /// A mission could not start: the planner (out of reach, over a rate or torque limit)
    /// or the loader refused the design. Infeasible too.
    Refused,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Feasible => "feasible",
            Status::Infeasible => "infeasible",
            Status::Refused => "refused",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Order of evaluation, from 0 (0 is the user's design, clamped into the bounds).
    pub index: usize,
    /// Swarm round, from 0 (the start).
    pub round: usize,
    /// One value per `--vary`, in order.
    pub values: Vec<f64>,
    /// The objective's value (absent when it needs a run that did not happen).
    pub objective: Option<f64>,
    pub status: Status,
    /// What the swarm minimised (see the module's ranking).
    pub cost: f64,
    pub violation: Option<f64>,
    pub constraints: Option<Constraints>,
    /// Why the point is infeasible or refused; empty when feasible.
    pub reason: String,
}

/// What was searched, for the JSON file.
#[derive(Debug, Clone, Serialize)]
pub struct Definition {
    pub firetwin: String,
    pub scenarios: Vec<String>,
    pub urdf: String,
    pub vary: Vec<Vary>,
    pub objective: Objective,
    pub seed: u64,
    pub budget: usize,
    pub particles: usize,
    pub rounds: usize,
    pub plant: PlantKind,
    pub min_tip_margin_m: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TraceFile {
    pub optimize: Definition,
    /// The best evaluation's index (feasible first), if any evaluation ran.
    pub best: Option<usize>,
    pub feasible: bool,
    pub evaluations: Vec<Evaluation>,
}

const CONSTRAINT_COLUMNS: [&str; 7] = [
    "fires_failed",
    "time_margin_s",
    "rate_ratio",
    "effort_ratio",
    "tip_margin_m",
    "unreachable_flames",
    "reach_margin_deg",
];

impl TraceFile {
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("the trace serializes");
        s.push('\n');
        s
    }

    /// Header `index, round, KEY…, objective NAME, status, cost, violation, <constraints>,
    /// reason`.
    pub fn to_csv(&self) -> String {
        let n = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let mut header: Vec<String> = vec!["index".into(), "round".into()];
        header.extend(self.optimize.vary.iter().map(|v| v.key.clone()));
        header.push(self.optimize.objective.name().into());
        header.extend(["status", "cost", "violation"].map(String::from));
        header.extend(CONSTRAINT_COLUMNS.map(String::from));
        header.push("reason".into());
        let mut out = csv_line(&header);
        for e in &self.evaluations {
            let mut cells = vec![e.index.to_string(), e.round.to_string()];
            cells.extend(e.values.iter().map(f64::to_string));
            cells.push(n(e.objective));
            cells.push(e.status.name().into());
            cells.push(e.cost.to_string());
            cells.push(n(e.violation));
            match &e.constraints {
                Some(c) => cells.extend([
                    c.fires_failed.to_string(),
                    c.time_margin_s.to_string(),
                    c.rate_ratio.to_string(),
                    c.effort_ratio.to_string(),
                    c.tip_margin_m.to_string(),
                    c.unreachable_flames.to_string(),
                    c.reach_margin_deg.to_string(),
                ]),
                None => cells.extend(CONSTRAINT_COLUMNS.map(|_| String::new())),
            }
            cells.push(e.reason.clone());
            out.push_str(&csv_line(&cells));
        }
        out
    }
}

/// One RFC 4180 line (as the sweep's table).
fn csv_line(cells: &[String]) -> String {
    crate::sweep::table::csv_line(cells)
}
