//! Extinguishing agents and their effect on a burning cell (`[agent]`).
//!
//! The effect of an agent is a named calibration, per agent and per fire class: the areal
//! density of agent (kg/m²) that puts a burning cell out, the density that keeps an out cell
//! from re-igniting, how fast the agent is used up by the flames or disappears by itself, and
//! how strongly it cools. The defaults are plausible values, not measurements; they were chosen
//! so that an extinguisher of the usual EN 3 charge for a rating (e.g. 6 kg ABC powder, 0.4 kg/s
//! for 15 s, for 20A–43A) just suffices when roughly half of its charge lands on the fire, and
//! so that the well-known qualitative differences show:
//!
//! | agent | class A | class B |
//! |---|---|---|
//! | powder (ABC) | knocks down with little mass, barely cools: char stays hot and re-ignites where the powder layer thins | very fast knockdown, but the powder does not blanket the liquid: neighbours of a remaining flame flash back |
//! | foam (AFFF) | moderate mass, cools and holds | forms a lasting blanket: the best hold |
//! | water | needs the most mass, cools strongly: no glowing char afterwards | ineffective on heptane (the water sinks): thresholds set out of reach (1000 kg/m²) |
//! | CO₂ | poor (CO₂ extinguishers carry no class A rating): large threshold, gone in seconds | good knockdown, but sublimates in seconds, so no hold |

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use super::{check_min, FireClass, FireError};

/// The four extinguishing agents modelled.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum AgentKind {
    /// Dry chemical powder (ABC, mono-ammonium phosphate based).
    Powder,
    /// Aqueous film-forming foam.
    Foam,
    /// Water (spray).
    Water,
    /// Carbon dioxide.
    Co2,
}

impl AgentKind {
    /// All kinds, in a fixed order.
    pub const ALL: [AgentKind; 4] = [
        AgentKind::Powder,
        AgentKind::Foam,
        AgentKind::Water,
        AgentKind::Co2,
    ];

    /// Name as in scenarios ("powder", "foam", "water", "co2").
    pub fn name(self) -> &'static str {
        match self {
            AgentKind::Powder => "powder",
            AgentKind::Foam => "foam",
            AgentKind::Water => "water",
            AgentKind::Co2 => "co2",
        }
    }
}

impl fmt::Display for AgentKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AgentKind {
    type Err = FireError;
    fn from_str(s: &str) -> Result<Self, FireError> {
        let t = s.trim().to_ascii_lowercase();
        AgentKind::ALL
            .into_iter()
            .find(|k| k.name() == t)
            .ok_or_else(|| FireError::UnknownAgent(s.to_string()))
    }
}

calibration! {
    /// Effect of one agent on one class of fire (defaults: [`AgentEffect::defaults`]).
    ///
    /// ρ is the agent's areal density on a cell (kg/m²). A burning cell's intensity is
    /// `fuel · (1 − ρ/extinguish_kg_m2)`, and the cell goes out when ρ reaches
    /// `extinguish_kg_m2`. Agent mass m on a cell decays as `dm/dt = −(decay_per_s +
    /// consumption_per_s · intensity) · m`; what decays is booked in the ledger as *decayed*.
    pub struct AgentEffect, patch AgentEffectPatch {
        /// Areal density that puts a burning cell out (kg/m²).
        pub extinguish_kg_m2: f64,
        /// Areal density that keeps an out cell from re-igniting (kg/m²).
        pub hold_kg_m2: f64,
        /// Loss rate of agent on a burning cell at full intensity (1/s): evaporation and
        /// decomposition in the flames; scaled by the cell's intensity.
        pub consumption_per_s: f64,
        /// Loss rate of agent on any cell (1/s): evaporation, drainage, sublimation, blow-off.
        pub decay_per_s: f64,
        /// Extra cooling rate of an out cell per unit areal density (1/s per kg/m²).
        pub cooling_per_kg_m2_s: f64,
        /// Share of the agent striking the fuel that does not stay where it strikes but
        /// disperses as a cloud (powder rebounding off the sticks, spray splashing, CO₂ gas)
        /// and settles over the fuel surfaces nearby, on faces the jet does not see as well.
        pub cloud_fraction: f64,
        /// Spread of that cloud: its share on a cell falls off as exp(−d²/2σ²) with the
        /// distance d from where the jet struck, up to 3σ (m).
        pub cloud_radius_m: f64,
    }
}

impl AgentEffect {
    /// Default effect of `agent` on a fire of `class` (see the module table for the reasons).
    pub fn defaults(agent: AgentKind, class: FireClass) -> AgentEffect {
        let (ext, hold, cons, decay, cool) = match (agent, class) {
            (AgentKind::Powder, FireClass::A) => (0.25, 0.15, 0.05, 0.002, 0.02),
            (AgentKind::Powder, FireClass::B) => (0.15, 0.10, 0.30, 0.10, 0.0),
            (AgentKind::Foam, FireClass::A) => (0.50, 0.25, 0.20, 0.003, 0.10),
            (AgentKind::Foam, FireClass::B) => (0.25, 0.12, 0.30, 0.002, 0.05),
            (AgentKind::Water, FireClass::A) => (0.60, 0.30, 0.50, 0.01, 0.20),
            (AgentKind::Water, FireClass::B) => (1000.0, 1000.0, 1.0, 0.05, 0.0),
            (AgentKind::Co2, FireClass::A) => (1.50, 1.00, 2.0, 0.5, 0.05),
            (AgentKind::Co2, FireClass::B) => (0.30, 0.20, 1.0, 0.5, 0.02),
        };
        // The cloud: powder and CO₂ disperse widely, foam and water mostly stay where they
        // strike (some splash). Per agent, not per class: it is how the agent leaves the jet.
        let (cloud_fraction, cloud_radius_m) = match agent {
            AgentKind::Powder => (0.5, 0.3),
            AgentKind::Foam => (0.1, 0.1),
            AgentKind::Water => (0.1, 0.1),
            AgentKind::Co2 => (0.8, 0.4),
        };
        AgentEffect {
            extinguish_kg_m2: ext,
            hold_kg_m2: hold,
            consumption_per_s: cons,
            decay_per_s: decay,
            cooling_per_kg_m2_s: cool,
            cloud_fraction,
            cloud_radius_m,
        }
    }

    /// Defaults for `agent` on `class` with the fields set in `patch` replaced, validated.
    pub fn resolve(
        agent: AgentKind,
        class: FireClass,
        patch: &AgentEffectPatch,
    ) -> Result<AgentEffect, FireError> {
        let effect = patch.apply(&AgentEffect::defaults(agent, class));
        effect.validate()?;
        Ok(effect)
    }

    /// Checks every field; the error names the field as in the `[agent]` table (`hold_kg_m2`).
    pub fn validate(&self) -> Result<(), FireError> {
        check_min(
            "extinguish_kg_m2",
            self.extinguish_kg_m2,
            0.0,
            true,
            "a finite areal density > 0 kg/m²",
        )?;
        check_min(
            "hold_kg_m2",
            self.hold_kg_m2,
            0.0,
            false,
            "a finite areal density >= 0 kg/m²",
        )?;
        check_min(
            "consumption_per_s",
            self.consumption_per_s,
            0.0,
            false,
            "a finite rate >= 0 1/s",
        )?;
        check_min(
            "decay_per_s",
            self.decay_per_s,
            0.0,
            false,
            "a finite rate >= 0 1/s",
        )?;
        check_min(
            "cooling_per_kg_m2_s",
            self.cooling_per_kg_m2_s,
            0.0,
            false,
            "a finite rate >= 0 1/s per kg/m²",
        )?;
        if !(0.0..=1.0).contains(&self.cloud_fraction) {
            return Err(FireError::InvalidParameter {
                field: "cloud_fraction".into(),
                value: self.cloud_fraction,
                expected: "a share in [0, 1]",
            });
        }
        check_min(
            "cloud_radius_m",
            self.cloud_radius_m,
            0.0,
            true,
            "a finite length > 0 m",
        )?;
        Ok(())
    }
}
