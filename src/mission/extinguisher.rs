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

#[cfg(test)]
mod tests {
    use super::*;

    /// 1 kg at 0.5 kg/s behind a 0.1 s delay, in 0.1 s control periods.
    fn extinguisher(mode: ValveMode) -> Extinguisher {
        Extinguisher::new(1.0, 0.5, 0.1, mode)
    }

    #[test]
    fn the_valve_opens_after_its_delay_and_books_the_charge_until_it_is_spent() {
        let mut e = extinguisher(ValveMode::OnTarget);
        assert_eq!(e.open(0.0, 0.1, true), None, "within the delay");
        let (mut t, mut open_s) = (0.1, 0.0);
        while let Some(open) = e.open(t, 0.1, true) {
            open_s += open;
            t += 0.1;
            assert!(t < 10.0, "the charge never ran out");
        }
        // 1 kg / 0.5 kg/s: 2 s open, then nothing is left.
        assert!((open_s - 2.0).abs() < 1e-9, "{open_s}");
        assert!((e.open_s() - 2.0).abs() < 1e-9);
        assert!(e.exhausted());
        assert!(e.remaining_kg().abs() < 1e-12);
        assert_eq!(e.open(t, 0.1, true), None);
    }

    #[test]
    fn closing_the_valve_restarts_its_delay() {
        let mut e = extinguisher(ValveMode::OnTarget);
        assert_eq!(e.open(0.0, 0.1, true), None);
        assert!(e.open(0.1, 0.1, true).is_some());
        assert_eq!(e.open(0.2, 0.1, false), None);
        assert_eq!(e.open(0.3, 0.1, true), None, "the delay again");
        assert!(e.open(0.4, 0.1, true).is_some());
    }

    #[test]
    fn continuous_mode_keeps_the_valve_asked_open_from_the_plans_first_opening() {
        let mut continuous = extinguisher(ValveMode::Continuous);
        let mut on_target = extinguisher(ValveMode::OnTarget);
        for (plan_open, continuous_asked, on_target_asked) in [
            (false, false, false),
            (true, true, true),
            (false, true, false),
        ] {
            assert_eq!(continuous.requested(plan_open), continuous_asked);
            assert_eq!(on_target.requested(plan_open), on_target_asked);
        }
    }

    #[test]
    fn the_pending_spray_is_handed_over_once() {
        let mut e = extinguisher(ValveMode::OnTarget);
        let spray = Spray {
            origin: nalgebra::Point3::origin(),
            axis: nalgebra::Vector3::x_axis(),
            half_angle_rad: 0.2,
            range_m: 5.0,
            flow_kg_s: 0.5,
        };
        e.sprayed(spray, 0.1);
        e.sprayed(spray, 0.05);
        let (given, open_s) = e.take_pending();
        assert!(given.is_some());
        assert!((open_s - 0.15).abs() < 1e-12);
        let (again, none_s) = e.take_pending();
        assert!(again.is_none());
        assert_eq!(none_s, 0.0);
    }
}
