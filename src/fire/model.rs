//! The fire model calibration (`[fire.model]`): how cells burn, cool and re-ignite, independent of
//! the extinguishing agent.
//!
//! These are named calibrations, not measured data: plausible values for the visible behaviour
//! of an EN 3-7 test fire, chosen so that the class A crib behaves like char that glows and can
//! re-ignite for about a minute after knockdown, and the class B tray like a liquid that only
//! re-ignites from a flame next to it (flash-back). Defaults differ per class; get them with
//! [`FireModel::for_class`] and override individual fields with a [`FireModelPatch`].

use super::{check_min, check_range, FireClass, FireError};

/// A re-ignition hold (s; EN 3 asks 180 s for class A): at most an hour, as it is simulated
/// in 0.1 s steps after the mission (`time.hold_s`, `fire.model.hold_s`).
pub const HOLD_S: (f64, f64) = (0.0, 3600.0);

calibration! {
    /// Burning, cooling and re-ignition calibration of a test fire (per class defaults:
    /// [`FireModel::for_class`]).
    ///
    /// Cell temperature is what the thermal camera sees: `ambient_k + intensity·(flame_temp_k −
    /// ambient_k)` while burning; at extinction it drops to `min(T, out_temp_k)` and then relaxes
    /// to ambient with rate `1/cooling_time_s + agent.cooling_per_kg_m2_s · ρ` (ρ: agent areal
    /// density on the cell).
    ///
    /// An out cell with ρ < `agent.hold_kg_m2` starts a re-ignition timer of `reignite_delay_s`
    /// when a neighbour burns or when it is still hotter than `reignite_temp_k`; the timer is
    /// cancelled when neither holds any more or ρ rises to the hold density. When it runs out
    /// the cell burns again with fuel intensity `reignite_intensity`, which grows back to 1 with
    /// time constant `regrowth_time_s`.
    pub struct FireModel, patch FireModelPatch {
        /// Ambient temperature (K): ground, stand, sky and cold cells. Default 293.15 K.
        pub ambient_k: f64,
        /// Apparent temperature of a fully involved cell (K). A: 1000 K (flames over glowing
        /// wood), B: 1100 K (heptane pool flame).
        pub flame_temp_k: f64,
        /// Temperature a cell drops to at the moment it goes out (K). A: 900 K (char keeps
        /// glowing under the agent), B: 371 K (heptane's boiling point: the liquid surface).
        pub out_temp_k: f64,
        /// Time constant of dry cooling to ambient (s). A: 90 s (thick char), B: 10 s.
        pub cooling_time_s: f64,
        /// An out cell hotter than this can re-ignite by itself when too little agent holds it
        /// (K). A: 620 K (piloted ignition of wood, ~350 °C), B: 500 K (heptane auto-ignition
        /// ~223 °C; never reached after extinction with the default `out_temp_k`).
        pub reignite_temp_k: f64,
        /// Delay from the start of re-ignition conditions to flames (s). A: 5 s, B: 1 s
        /// (flash-back over heptane vapour is fast).
        pub reignite_delay_s: f64,
        /// Fuel intensity (0..1] of a cell when it re-ignites. Default 0.3.
        pub reignite_intensity: f64,
        /// Time constant of fuel intensity growing back to 1 after re-ignition (s). A: 20 s,
        /// B: 3 s.
        pub regrowth_time_s: f64,
        /// Agent areal density below which a cell counts as dry (kg/m²); the residue is booked as
        /// decayed. Default 1e-4 kg/m² (0.1 g/m²).
        pub dry_kg_m2: f64,
        /// Rays cast per [`FireField::deposit`](super::FireField::deposit) call (numerical
        /// resolution of the cone; the pattern rotates from call to call, so the time average
        /// converges much faster than one call's). Default 128: by a convergence test on every
        /// shipped scenario (BENCHMARKS.md), 512, 256 and 128 rays give the same verdicts and
        /// the agent on the fire to 0.1 %, 64 turns the model-only 20A run to a fail.
        pub spray_rays: u32,
        /// Preburn before attack (s), informational for the mission: the field starts fully
        /// involved, as after the preburn. A: 480 s (about 8 min), B: 60 s (1–2 min).
        pub preburn_s: f64,
        /// Time after extinction during which no re-ignition is allowed (s), for
        /// [`FireField::hold`](super::FireField::hold). A: 180 s (3 min); B: 0 s (no hold
        /// requirement is given for class B in DESIGN). A scenario may shorten it for speed and
        /// must then say so in the report.
        pub hold_s: f64,
    }
}

/// The class A calibration (a wood crib): char that glows under the agent and re-ignites by
/// itself for about a minute after knockdown where too little agent holds it; EN 3's 3 min
/// hold. A calibration, not measured data (see the field docs for each value's reason).
pub const CLASS_A_CALIBRATION: FireModel = FireModel {
    ambient_k: 293.15,
    flame_temp_k: 1000.0,
    out_temp_k: 900.0,
    cooling_time_s: 90.0,
    reignite_temp_k: 620.0,
    reignite_delay_s: 5.0,
    reignite_intensity: 0.3,
    regrowth_time_s: 20.0,
    dry_kg_m2: 1e-4,
    spray_rays: 128,
    preburn_s: 480.0,
    hold_s: 180.0,
};

/// The class B calibration (a heptane pool): the surface drops to heptane's boiling point
/// when it goes out and never re-ignites by itself; an out cell that too little agent holds
/// flashes back from a burning neighbour within [`FireModel::reignite_delay_s`] = 1 s
/// (re-flash), at 0.3 of full intensity, and burns back to full intensity with a 3 s time
/// constant (burn-back); no hold time after extinction (DESIGN gives none for class B). What
/// holds an out cell is the agent's `hold_kg_m2` for class B (`src/fire/agent.rs`). A
/// calibration, not measured data: these values shape every class B verdict.
pub const CLASS_B_CALIBRATION: FireModel = FireModel {
    ambient_k: 293.15,
    flame_temp_k: 1100.0,
    out_temp_k: 371.0,
    cooling_time_s: 10.0,
    reignite_temp_k: 500.0,
    reignite_delay_s: 1.0,
    reignite_intensity: 0.3,
    regrowth_time_s: 3.0,
    dry_kg_m2: 1e-4,
    spray_rays: 128,
    preburn_s: 60.0,
    hold_s: 0.0,
};

impl FireModel {
    /// The calibration of a fire class: [`CLASS_A_CALIBRATION`] or [`CLASS_B_CALIBRATION`].
    pub fn for_class(class: FireClass) -> FireModel {
        match class {
            FireClass::A => CLASS_A_CALIBRATION,
            FireClass::B => CLASS_B_CALIBRATION,
        }
    }

    /// Defaults for `class` with the fields set in `patch` (the `[fire.model]` table)
    /// replaced, validated.
    pub fn resolve(class: FireClass, patch: &FireModelPatch) -> Result<FireModel, FireError> {
        let model = patch.apply(&FireModel::for_class(class));
        model.validate()?;
        Ok(model)
    }

    /// Checks every field; the error names the field as in the `[fire.model]` table (`hold_s`).
    pub fn validate(&self) -> Result<(), FireError> {
        check_min(
            "ambient_k",
            self.ambient_k,
            0.0,
            true,
            "a finite temperature > 0 K",
        )?;
        check_min(
            "flame_temp_k",
            self.flame_temp_k,
            self.ambient_k,
            true,
            "a finite temperature above ambient_k",
        )?;
        check_min(
            "out_temp_k",
            self.out_temp_k,
            self.ambient_k,
            false,
            "a finite temperature >= ambient_k",
        )?;
        check_min(
            "cooling_time_s",
            self.cooling_time_s,
            0.0,
            true,
            "a finite time > 0 s",
        )?;
        check_min(
            "reignite_temp_k",
            self.reignite_temp_k,
            self.ambient_k,
            true,
            "a finite temperature above ambient_k",
        )?;
        check_min(
            "reignite_delay_s",
            self.reignite_delay_s,
            0.0,
            false,
            "a finite time >= 0 s",
        )?;
        check_range(
            "reignite_intensity",
            self.reignite_intensity,
            f64::MIN_POSITIVE,
            1.0,
            "a fraction in (0, 1]",
        )?;
        check_min(
            "regrowth_time_s",
            self.regrowth_time_s,
            0.0,
            true,
            "a finite time > 0 s",
        )?;
        check_min(
            "dry_kg_m2",
            self.dry_kg_m2,
            0.0,
            false,
            "a finite areal density >= 0 kg/m²",
        )?;
        if self.spray_rays == 0 || self.spray_rays > 1 << 20 {
            return Err(FireError::InvalidParameter {
                field: "spray_rays".into(),
                value: self.spray_rays as f64,
                expected: "an integer in 1..=1048576",
            });
        }
        check_min(
            "preburn_s",
            self.preburn_s,
            0.0,
            false,
            "a finite time >= 0 s",
        )?;
        // The hold is simulated in 0.1 s steps after the mission: bounded as `time.hold_s`.
        if !(self.hold_s >= 0.0 && self.hold_s <= HOLD_S.1) {
            return Err(FireError::InvalidParameter {
                field: "hold_s".into(),
                value: self.hold_s,
                expected: "a time in [0, 3600] s",
            });
        }
        Ok(())
    }
}
