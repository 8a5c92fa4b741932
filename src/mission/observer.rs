//! What watches a mission: the observer API the recorder and the progress bar implement.
//! Observers see every control period and every stage; they never steer the run.

use crate::control_loop::{Plant, Sample, Sensed};
use crate::fire::{FireField, Flame, Spray, TestFire, ThermalImage};

use super::stage2::SprayStop;
use super::timeline::Stage;

/// Watches a run; never steers it. The recorder and the progress bar implement it.
pub trait Observer {
    fn stage(&mut self, _t: f64, _stage: Stage, _message: &str) {}
    fn step(&mut self, _step: &StepView) {}
    fn camera(&mut self, _t: f64, _image: &ThermalImage, _flames: &[Flame]) {}
    /// Whether it shows the frames the mission takes only to be seen (the Home frame of the
    /// fully involved fire): a run nobody watches skips them. They come from a camera noise
    /// stream of their own, so that the run is the same either way.
    fn wants_frames(&self) -> bool {
        false
    }
    /// Algorithm I.1's spray positions C_i, once planned.
    fn stops(&mut self, _t: f64, _stops: &[SprayStop]) {}
}

/// No observer.
pub struct Quiet;
impl Observer for Quiet {}

/// What an observer sees of one control period.
pub struct StepView<'a> {
    pub t: f64,
    /// The plant, for what an observer draws of it ([`Plant::bodies`]).
    pub plant: &'a dyn Plant,
    pub stage: Stage,
    pub sample: &'a Sample,
    pub sensed: &'a Sensed,
    pub spray: Option<&'a Spray>,
    pub field: &'a FireField,
    pub fire: &'a TestFire,
    pub agent_remaining_kg: f64,
}
