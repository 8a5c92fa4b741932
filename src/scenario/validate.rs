//! The checks of a parsed scenario's values, and the typed settings they give: the one place
//! where user input is judged. Each lower layer checks its own config with names relative to
//! it (`substeps`, `k1`, `ambient_k`); this module says where that config sits in the
//! scenario (`plant.substeps`). The mission takes the [`ValidScenario`] and checks nothing
//! of it again.

use std::path::Path;

use crate::control_loop::LoopConfig;
use crate::fire::{AgentEffect, FireModel};

use super::{At, KeyPrefix, Scenario, ScenarioError};

/// `gravity_mps2` (m/s²): from the Moon's 1.6 to beyond Jupiter's 24.8; the tracks need
/// weight to grip, so 0 is not a test ground.
pub const GRAVITY_MPS2: (f64, f64) = (1.0, 30.0);
/// Upper bound of `time.max_sim_s` (s).
pub const MAX_SIM_S: f64 = 3600.0;
/// `time.control_period_s` (s): 0.1 ms to 10 ms. With `MAX_SIM_S` this bounds a run at
/// 3.6·10⁷ control steps.
pub const CONTROL_PERIOD_S: (f64, f64) = (1e-4, 0.01);
/// `time.fire_period_s` (s): a whole multiple of the control period, at most 1 s.
pub const MAX_FIRE_PERIOD_S: f64 = 1.0;
/// `time.hold_s` (s): as the fire model's own hold.
pub use crate::fire::HOLD_S;
/// `record.rate_3d_hz` (Hz).
pub const RATE_3D_HZ: (f64, f64) = (0.1, 1000.0);
/// `record.thermal_hz` (Hz; 0: frames at the looks only).
pub const THERMAL_HZ: (f64, f64) = (0.0, 100.0);
/// `record.plot_every` (control steps).
pub const PLOT_EVERY: (u32, u32) = (1, 10_000);
/// `disturbances.knot_s` (s): the disturbance signal holds `max_sim_s / knot_s` knots.
pub const KNOT_S: (f64, f64) = (1e-3, 10.0);

/// Where a key's allowed values end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    Unbounded,
    Inclusive(f64),
    Exclusive(f64),
}

/// The values a scenario key may take, as validation checks them and as the reference and
/// the JSON Schema state them (units are [`super::units::of`]'s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyRange {
    pub key: &'static str,
    pub min: Bound,
    pub max: Bound,
}

impl KeyRange {
    const fn closed(key: &'static str, (lo, hi): (f64, f64)) -> Self {
        Self {
            key,
            min: Bound::Inclusive(lo),
            max: Bound::Inclusive(hi),
        }
    }

    const fn new(key: &'static str, min: Bound, max: Bound) -> Self {
        Self { key, min, max }
    }

    /// Whether `v` is finite and lies in the range (NaN does not).
    pub fn contains(&self, v: f64) -> bool {
        let above = match self.min {
            Bound::Unbounded => true,
            Bound::Inclusive(lo) => v >= lo,
            Bound::Exclusive(lo) => v > lo,
        };
        let below = match self.max {
            Bound::Unbounded => true,
            Bound::Inclusive(hi) => v <= hi,
            Bound::Exclusive(hi) => v < hi,
        };
        v.is_finite() && above && below
    }

    /// `[1, 30]`, `(0, 90)`, `[0, ∞)`.
    pub fn interval(&self) -> String {
        let lo = match self.min {
            Bound::Unbounded => "(−∞".to_string(),
            Bound::Inclusive(v) => format!("[{}", num(v)),
            Bound::Exclusive(v) => format!("({}", num(v)),
        };
        let hi = match self.max {
            Bound::Unbounded => "∞)".to_string(),
            Bound::Inclusive(v) => format!("{}]", num(v)),
            Bound::Exclusive(v) => format!("{})", num(v)),
        };
        format!("{lo}, {hi}")
    }
}

/// The range of every scenario key whose bounds this module checks (other keys are checked
/// by the layer they configure, which states its bounds in the key's doc comment).
pub const RANGES: [KeyRange; 16] = [
    KeyRange::closed("gravity_mps2", GRAVITY_MPS2),
    KeyRange::closed("time.control_period_s", CONTROL_PERIOD_S),
    // Also a whole multiple of the control period.
    KeyRange::closed(
        "time.fire_period_s",
        (CONTROL_PERIOD_S.0, MAX_FIRE_PERIOD_S),
    ),
    KeyRange::new(
        "time.max_sim_s",
        Bound::Exclusive(0.0),
        Bound::Inclusive(MAX_SIM_S),
    ),
    KeyRange::closed("time.hold_s", HOLD_S),
    KeyRange::closed("record.rate_3d_hz", RATE_3D_HZ),
    KeyRange::closed("record.thermal_hz", THERMAL_HZ),
    KeyRange::closed(
        "record.plot_every",
        (PLOT_EVERY.0 as f64, PLOT_EVERY.1 as f64),
    ),
    KeyRange::closed("disturbances.knot_s", KNOT_S),
    KeyRange::new(
        "spray.half_angle_deg",
        Bound::Exclusive(0.0),
        Bound::Exclusive(90.0),
    ),
    KeyRange::closed("spray.jet_speed_mps", (1.0, 200.0)),
    KeyRange::closed("stage2.detect.frames", (1.0, 20.0)),
    // Also at least `time.control_period_s`.
    KeyRange::closed("stage2.detect.frame_interval_s", (CONTROL_PERIOD_S.0, 1.0)),
    KeyRange::new(
        "stage2.detect.min_flicker_k",
        Bound::Inclusive(0.0),
        Bound::Unbounded,
    ),
    KeyRange::new(
        "stage2.detect.threshold_k",
        Bound::Exclusive(0.0),
        Bound::Unbounded,
    ),
    KeyRange::new(
        "faults.effort_scale",
        Bound::Exclusive(0.0),
        Bound::Inclusive(1.0),
    ),
];

/// The range [`RANGES`] holds for `key`.
///
/// # Panics
/// When `key` has none: a check that names a key the table lacks is a bug, which any
/// validation of a scenario finds.
pub fn range_of(key: &str) -> &'static KeyRange {
    RANGES
        .iter()
        .find(|r| r.key == key)
        .unwrap_or_else(|| panic!("validate::RANGES has no range for {key}"))
}

/// A scenario whose every value has been checked, with the settings resolved from it.
/// Made only by [`Scenario::validate`].
#[derive(Debug, Clone)]
pub struct ValidScenario {
    scenario: Scenario,
    draw: super::Draw,
    fire_model: FireModel,
    agent_effect: AgentEffect,
    powder: Option<PowderInUse>,
    run_config: LoopConfig,
    physics_run_config: LoopConfig,
}

/// The powder a scenario uses, and where it was read from.
#[derive(Debug, Clone)]
pub struct PowderInUse {
    pub powder: crate::fire::Powder,
    /// The file as the scenario names it, or the shipped powder's path.
    pub source: String,
}

/// The parts of a [`ValidScenario`], for the mission that runs it.
pub struct ValidParts {
    pub scenario: Scenario,
    /// What this run drew of the scenario's `[variation]` (already applied to the plant's
    /// friction, the valve's delay, the sensors, the fire and agent calibrations; the
    /// placement, the pre-burn and the wind are the mission's to apply).
    pub draw: super::Draw,
    /// The fire class's burning calibration with `[fire.model]` applied.
    pub fire_model: FireModel,
    /// The agent's effect on this fire class with `[agent]` applied.
    pub agent_effect: AgentEffect,
    /// The powder, for `agent = "powder"`.
    pub powder: Option<PowderInUse>,
    /// The control loop on the model-only plant.
    pub run_config: LoopConfig,
    /// The same for the Rapier plant (its chassis gains, the slip model, the twist loop).
    pub physics_run_config: LoopConfig,
}

impl ValidScenario {
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// What this run drew of the scenario's `[variation]`.
    pub fn draw(&self) -> &super::Draw {
        &self.draw
    }

    pub fn into_parts(self) -> ValidParts {
        ValidParts {
            scenario: self.scenario,
            draw: self.draw,
            fire_model: self.fire_model,
            agent_effect: self.agent_effect,
            powder: self.powder,
            run_config: self.run_config,
            physics_run_config: self.physics_run_config,
        }
    }
}

impl std::ops::Deref for ValidScenario {
    type Target = Scenario;
    fn deref(&self) -> &Scenario {
        &self.scenario
    }
}

/// An error about the scenario `file` whose place in the text is not known yet
/// ([`ScenarioError::located`] finds it).
fn invalid(file: &Path, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        file: file.to_path_buf(),
        at: At(None),
        key: KeyPrefix(None),
        message: message.into(),
    }
}

/// A number as a person reads it: `1e-9`, `1e300`, `0.001`.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `KEY: v is outside the range [lo, hi] UNIT` unless `v` lies in `KEY`'s range in
/// [`RANGES`] (NaN is outside).
fn in_range(file: &Path, key: &str, v: f64) -> Result<(), ScenarioError> {
    let range = range_of(key);
    if range.contains(v) {
        Ok(())
    } else {
        Err(invalid(
            file,
            format!(
                "{key}: {} is outside the range {} {}",
                num(v),
                range.interval(),
                super::units::of(key).unwrap_or_default()
            )
            .trim_end()
            .to_string(),
        ))
    }
}

impl ScenarioError {
    /// An error of [`Scenario::validate`] placed at the line and column of what it is about
    /// in the scenario `text` (see [`Scenario::locate_message`]); unchanged when it is
    /// placed already or names nothing the text holds.
    pub fn located(self, text: &str) -> Self {
        match &self {
            ScenarioError::Invalid {
                file,
                at: At(None),
                key: KeyPrefix(None),
                message,
            } => Scenario::locate_message(file, text, message).unwrap_or(self),
            _ => self,
        }
    }
}

impl Scenario {
    /// Checks every value against its range and the settings of the layers below (fire,
    /// camera, plant, gains, faults, disturbances), in the order a reader meets them; `file`
    /// names the scenario in errors. The first problem is returned, without its place in
    /// the text ([`ScenarioError::located`] adds it).
    pub fn validate(self, file: &Path) -> Result<ValidScenario, ScenarioError> {
        let mut scenario = self;
        let class = scenario.fire.class;
        // Each calibration named where its table sits in the scenario.
        let fire_err = |section: &'static str| {
            move |e: crate::fire::FireError| invalid(file, e.in_section(section).to_string())
        };
        let mut fire_model =
            FireModel::resolve(class, &scenario.fire.model).map_err(fire_err("fire.model"))?;
        let powder = scenario.powder(file)?;
        let mut agent_effect = match &powder {
            // `[agent]` overrides the powder's values for this scenario.
            Some(p) => {
                let effect = scenario.agent.apply(&p.powder.effect(class));
                effect.validate().map_err(fire_err("agent"))?;
                effect
            }
            None => AgentEffect::resolve(scenario.extinguisher.agent, class, &scenario.agent)
                .map_err(fire_err("agent"))?,
        };
        // This run's draw of `[variation]`, applied before the values it changes are checked
        // (each drawn value lies in its range by construction).
        let variation = &scenario.variation;
        variation.check().map_err(|m| invalid(file, m))?;
        if let Some(e) = &scenario.chassis.startup_error {
            e.check().map_err(|m| invalid(file, m))?;
        }
        let draw = variation.draw(&variation.vary, scenario.seed);
        if let Some(mu) = draw.ground_friction {
            scenario.plant.ground_friction = mu;
        }
        if let Some(extra) = draw.valve_delay_s {
            let delay = scenario.extinguisher.valve_delay_s.get() + extra;
            scenario.extinguisher.valve_delay_s =
                super::NonNegative::new(delay).expect("a sum of delays ≥ 0");
        }
        if let Some(factor) = draw.burning_rate {
            agent_effect.consumption_per_s *= factor;
        }
        if let Some(factor) = draw.spread_delay {
            fire_model.reignite_delay_s *= factor;
        }
        if draw.sensors {
            // Variances add to whatever sensor fault the scenario already has.
            let add = |a: f64, b: f64| a.hypot(b);
            let v = variation.sensor_noise();
            let n = &mut scenario.faults.sensor_noise;
            n.q_rad = add(n.q_rad, v.q_rad);
            n.qd_radps = add(n.qd_radps, v.qd_radps);
            n.chassis_xy_m = add(n.chassis_xy_m, v.chassis_xy_m);
            n.chassis_phi_rad = add(n.chassis_phi_rad, v.chassis_phi_rad);
            n.chassis_v_mps = add(n.chassis_v_mps, v.chassis_v_mps);
            n.chassis_w_radps = add(n.chassis_w_radps, v.chassis_w_radps);
        }
        scenario.camera.validate().map_err(fire_err("camera"))?;
        // Checked whichever plant runs, so that a bad `[plant]` table is refused every time.
        scenario.plant.validate().map_err(|e| match e {
            crate::sim::SimError::Config { field, problem } => {
                invalid(file, format!("plant.{field}: {problem}"))
            }
            other => invalid(file, format!("plant: {other}")),
        })?;
        in_range(file, "gravity_mps2", scenario.gravity_mps2)?;
        let t = &scenario.time;
        in_range(file, "time.control_period_s", t.control_period_s)?;
        let ratio = t.fire_period_s / t.control_period_s;
        if !(ratio >= 1.0
            && (ratio - ratio.round()).abs() < 1e-9
            && range_of("time.fire_period_s").contains(t.fire_period_s))
        {
            return Err(invalid(
                file,
                format!(
                    "time.fire_period_s: {} must be a whole multiple (≥ 1) of time.control_period_s, at most {MAX_FIRE_PERIOD_S} s",
                    num(t.fire_period_s)
                ),
            ));
        }
        // An hour is far beyond any extinguisher's discharge; the bound keeps the buffers
        // sized by it (the disturbance signal) finite.
        let max_sim = range_of("time.max_sim_s");
        if !max_sim.contains(t.max_sim_s.get()) {
            return Err(invalid(
                file,
                format!("time.max_sim_s: must be in {} s", max_sim.interval()),
            ));
        }
        if let Some(hold) = t.hold_s {
            in_range(file, "time.hold_s", hold)?;
        }
        let rec = &scenario.record;
        in_range(file, "record.rate_3d_hz", rec.rate_3d_hz)?;
        in_range(file, "record.thermal_hz", rec.thermal_hz)?;
        in_range(file, "record.plot_every", f64::from(rec.plot_every))?;
        in_range(file, "disturbances.knot_s", scenario.disturbances.knot_s)?;
        // A rated speed below the plan's would make every run exceed it by construction.
        for (key, limit, plan) in [
            (
                "chassis.speed_limit_mps",
                scenario.chassis.speed_limit_mps,
                scenario.chassis.speed_mps,
            ),
            (
                "arm.nozzle_speed_limit_mps",
                scenario.arm.nozzle_speed_limit_mps,
                scenario.arm.nozzle_speed_mps,
            ),
        ] {
            if let Some(limit) = limit.filter(|l| l.get() < plan.get()) {
                return Err(invalid(
                    file,
                    format!(
                        "{key}: {} is below the planned speed {} m/s",
                        num(limit.get()),
                        num(plan.get())
                    ),
                ));
            }
        }
        let sp = &scenario.spray;
        let half_angle = range_of("spray.half_angle_deg");
        if !half_angle.contains(sp.half_angle_deg) {
            return Err(invalid(
                file,
                format!("spray.half_angle_deg: must be in {}", half_angle.interval()),
            ));
        }
        in_range(file, "spray.jet_speed_mps", sp.jet_speed_mps.get())?;
        let det = &scenario.stage2.detection;
        let frames = range_of("stage2.detect.frames");
        if !frames.contains(det.frames as f64) {
            return Err(invalid(
                file,
                format!("stage2.detect.frames: must be in {}", frames.interval()),
            ));
        }
        if !(det.frame_interval_s >= t.control_period_s
            && range_of("stage2.detect.frame_interval_s").contains(det.frame_interval_s))
        {
            return Err(invalid(
                file,
                "stage2.detect.frame_interval_s: must be in [time.control_period_s, 1] s",
            ));
        }
        if !range_of("stage2.detect.min_flicker_k").contains(det.min_flicker_k) {
            return Err(invalid(
                file,
                "stage2.detect.min_flicker_k: must be a finite temperature span ≥ 0 K",
            ));
        }
        if !range_of("stage2.detect.threshold_k").contains(det.threshold_k) {
            return Err(invalid(
                file,
                "stage2.detect.threshold_k: must be a finite temperature > 0 K",
            ));
        }
        let run_config = LoopConfig {
            control_period_s: t.control_period_s,
            arm_smc: scenario.arm.smc,
            chassis_smc: scenario.chassis.smc,
            payload_kg: scenario.robot.payload_kg.get(),
            gravity_mps2: scenario.gravity_mps2,
            ..LoopConfig::default()
        };
        // The slip model belongs to the tracked chassis; the model-only plant (Eq. 9) has no
        // slip and gets its accelerations directly.
        // The Rapier plant's chassis has its own gains, and the twist loop ramps the tracks
        // at the plant's drive limit.
        let mut physics_run_config = LoopConfig {
            slip: scenario.robot.slip,
            chassis_smc: scenario.chassis.physics_smc,
            twist_loop: scenario.chassis.twist_loop,
            ..run_config
        };
        physics_run_config.twist_loop.track_accel_mps2 = scenario.plant.track_max_accel_mps2;
        scenario
            .faults
            .check()
            .map_err(|message| invalid(file, message))?;
        scenario
            .disturbances
            .validate()
            .map_err(|e| invalid(file, e.in_section("disturbances").to_string()))?;
        // Each gain table named where it sits in the scenario.
        let control = |checked: Result<(), crate::control::ControlError>, section: &str| {
            checked.map_err(|e| invalid(file, e.in_section(section).to_string()))
        };
        control(scenario.arm.smc.validate(), "arm.smc")?;
        for (gains, section) in [
            (&scenario.chassis.smc, "chassis.smc"),
            (&scenario.chassis.physics_smc, "chassis.physics_smc"),
        ] {
            control(gains.validate(), section)?;
            // Eq. 11 against the bounds the model-only plant injects.
            control(
                gains.check_disturbance_bound(scenario.disturbances.chassis_max),
                section,
            )?;
        }
        control(
            physics_run_config.twist_loop.validate(),
            "chassis.twist_loop",
        )?;
        if let Some(slip) = &scenario.robot.slip {
            control(slip.validate("slip_model"), "chassis")?;
        }
        // What is left to check is the loop's own (period, payload, gravity), from the
        // scenario's checked values.
        for config in [&run_config, &physics_run_config] {
            config
                .validate()
                .map_err(|e| invalid(file, e.to_string()))?;
        }
        Ok(ValidScenario {
            scenario,
            draw,
            fire_model,
            agent_effect,
            powder,
            run_config,
            physics_run_config,
        })
    }

    /// The powder of a powder scenario: the one a program gave, the file the scenario names
    /// (relative to `file`), or the shipped ABC powder. A powder file on another agent is an
    /// error.
    fn powder(&self, file: &Path) -> Result<Option<PowderInUse>, ScenarioError> {
        let ext = &self.extinguisher;
        if ext.agent != crate::fire::AgentKind::Powder {
            if ext.powder.is_some() {
                return Err(invalid(
                    file,
                    format!(
                        "extinguisher.powder: names a powder file, but the agent is \"{}\"",
                        ext.agent
                    ),
                ));
            }
            return Ok(None);
        }
        if let Some(given) = &ext.powder_given {
            return Ok(Some(PowderInUse {
                powder: given.clone(),
                source: ext.powder.as_ref().map_or_else(
                    || crate::fire::SHIPPED_ABC_PATH.to_string(),
                    |p| p.get_ref().display().to_string(),
                ),
            }));
        }
        match &ext.powder {
            None => Ok(Some(PowderInUse {
                powder: crate::fire::Powder::shipped(),
                source: crate::fire::SHIPPED_ABC_PATH.to_string(),
            })),
            Some(given) => {
                let path = super::resolve(file, given.get_ref());
                let powder = crate::fire::Powder::load(&path)
                    .map_err(|e| invalid(file, format!("extinguisher.powder: {e}")))?;
                Ok(Some(PowderInUse {
                    powder,
                    source: given.get_ref().display().to_string(),
                }))
            }
        }
    }
}
