//! The extinguisher on the arm: the valve (its delay, continuous or on-target opening) and the
//! agent's ledger (what was sprayed, what is left, what awaits deposit on the fire).

use crate::fire::Spray;
use crate::scenario::ValveMode;

/// The valve and the agent of one run.
pub struct Extinguisher {
    charge_kg: f64,
    /// Agent mass flow while the valve is open (charge / discharge time).
    flow_kg_s: f64,
    valve_delay_s: f64,
    mode: ValveMode,
    used_kg: f64,
    open_s: f64,
    /// Valve-open time accumulated since the last fire update, and the spray then.
    pending_open_s: f64,
    pending_spray: Option<Spray>,
    requested_since: Option<f64>,
    /// The first request to open has come (the valve then stays open in continuous mode).
    started: bool,
}

impl Extinguisher {
    pub fn new(charge_kg: f64, flow_kg_s: f64, valve_delay_s: f64, mode: ValveMode) -> Self {
        Self {
            charge_kg,
            flow_kg_s,
            valve_delay_s,
            mode,
            used_kg: 0.0,
            open_s: 0.0,
            pending_open_s: 0.0,
            pending_spray: None,
            requested_since: None,
            started: false,
        }
    }

    /// Whether the valve is asked open, given whether the plan's reference has it open now:
    /// in continuous mode, from the plan's first opening on.
    pub fn requested(&mut self, plan_open: bool) -> bool {
        if plan_open {
            self.started = true;
        }
        match self.mode {
            ValveMode::OnTarget => plan_open,
            ValveMode::Continuous => self.started,
        }
    }

    /// The valve over one control period from `t` of `dt`: open (after its delay) while asked
    /// and agent is left. Books the agent and returns how long the valve was open (s).
    pub fn open(&mut self, t: f64, dt: f64, requested: bool) -> Option<f64> {
        if !requested {
            self.requested_since = None;
            return None;
        }
        let since = *self.requested_since.get_or_insert(t);
        if t - since < self.valve_delay_s {
            return None;
        }
        let left = self.remaining_kg();
        if left <= 0.0 {
            return None;
        }
        let open = dt.min(left / self.flow_kg_s);
        self.used_kg = (self.used_kg + open * self.flow_kg_s).min(self.charge_kg);
        self.open_s += open;
        Some(open)
    }

    /// Keeps `open_s` of spray through `spray` for the next deposit on the fire.
    pub fn sprayed(&mut self, spray: Spray, open_s: f64) {
        self.pending_open_s += open_s;
        self.pending_spray = Some(spray);
    }

    /// The spray since the last deposit (its latest cone) and its valve-open time; clears it.
    pub fn take_pending(&mut self) -> (Option<Spray>, f64) {
        let open_s = std::mem::take(&mut self.pending_open_s);
        (self.pending_spray.take(), open_s)
    }

    pub fn flow_kg_s(&self) -> f64 {
        self.flow_kg_s
    }

    pub fn used_kg(&self) -> f64 {
        self.used_kg
    }

    pub fn remaining_kg(&self) -> f64 {
        self.charge_kg - self.used_kg
    }

    /// Total valve-open time (s).
    pub fn open_s(&self) -> f64 {
        self.open_s
    }

    pub fn exhausted(&self) -> bool {
        self.used_kg >= self.charge_kg
    }
}
