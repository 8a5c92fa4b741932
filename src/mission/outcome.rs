//! What a finished run measured, and how it ended.

use crate::control_loop::{ControlMetrics, Sample};
use crate::fire::{FireField, TestFire};

use super::stage2::SprayStop;

/// How the mission ended, before the verdict's hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// Every segment ran.
    Completed,
    AgentExhausted,
    TimeLimit,
    Diverged,
}

/// Everything a finished run measured.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub ending: Ending,
    pub ended_at_s: f64,
    pub stage1_metrics: ControlMetrics,
    /// Global times at which K1 and K5 were passed by the reference, and the end.
    pub t_k1: f64,
    pub t_k5: f64,
    pub t_end: f64,
    /// How many of `samples` are the Stage I plan's (the ones its metrics are taken over).
    pub stage1_samples: usize,
    pub agent_used_kg: f64,
    pub valve_open_s: f64,
    pub cells: usize,
    pub flames_initial: usize,
    pub flames_detected_stage2: usize,
    /// Hot spots the Stage II look's first frame shows by temperature alone (flames and
    /// glowing char); `flames_detected_stage2` are those that flicker.
    pub hot_spots_stage2: usize,
    /// Flame clusters still burning at the end (truth, not the camera).
    pub flames_remaining: usize,
    pub burning_cells_end: usize,
    /// Burning cells per surface after Stage I (with the top spray) and at the end.
    pub surfaces: Vec<SurfaceTally>,
    pub stops: Vec<SprayStop>,
    pub unreachable_flames: usize,
    pub hold_s: f64,
    pub hold_shortened: bool,
    pub reignited_at_s: Option<f64>,
    /// When the last burning cell went out with none burning after it (mission time, s):
    /// absent while the fire burns at the end or when it re-ignited in the hold.
    pub fire_out_at_s: Option<f64>,
    pub steps: u64,
    pub sim_s: f64,
    pub ledger: crate::fire::AgentLedger,
    /// Where the agent was at the end of the mission (before the hold).
    pub fate: crate::fire::AgentFate,
    /// Share of the burning area whose flame the agent knocked down before the charge ran
    /// out (or the mission ended).
    pub coverage: f64,
    pub samples: Vec<Sample>,
}

impl Outcome {
    /// Time of the last control step of the Stage I plan (its metrics cover [0, this]).
    pub fn stage1_end_s(&self) -> f64 {
        self.samples[..self.stage1_samples]
            .last()
            .map_or(0.0, |s| s.t)
    }
}

/// One burning surface's cells: how many, and how many still burn after Stage I and at the end.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct SurfaceTally {
    pub surface: &'static str,
    pub cells: usize,
    pub burning_after_stage1: usize,
    pub burning_end: usize,
}

/// Counts cells and burning cells per surface, in the fire's surface order.
pub(super) fn count_by_surface(
    fire: &TestFire,
    field: &FireField,
) -> Vec<(&'static str, usize, usize)> {
    let mut tally: Vec<(&'static str, usize, usize)> = Vec::new();
    for (i, cell) in fire.cells().iter().enumerate() {
        let name = cell.surface.name();
        let burning = usize::from(field.cell(i).phase.is_burning());
        match tally.iter_mut().find(|t| t.0 == name) {
            Some(t) => {
                t.1 += 1;
                t.2 += burning;
            }
            None => tally.push((name, 1, burning)),
        }
    }
    tally
}
