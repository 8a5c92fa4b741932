//! A dry powder as data (`[extinguisher] powder = "…"`): how much of it a burning cell's flame
//! must take up to be knocked down, what it leaves against re-ignition, how long it lasts, and
//! what `firetwin calibrate` fitted of it and on which label.
//!
//! Powder acts in the flame (it decomposes there and breaks the chain reaction), not by
//! settling: the dose that counts is what reaches a burning cell's flame zone, where the flame
//! uses it up in `flame_residence_s`. What lands on a cell that is out is a residue: it holds
//! the cell against re-ignition while it lasts. Both live in the cell's agent density ρ of
//! [`AgentEffect`], which this file fills per fire class.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::{AgentEffect, FireClass};
use crate::toml_text::{key_span, line_column};

/// The ABC powder shipped with firetwin (`powders/abc.toml`), used when a powder scenario
/// names none.
pub const SHIPPED_ABC: &str = include_str!("../../powders/abc.toml");

/// Where the shipped powder lives in the repository (named in reports when it is used).
pub const SHIPPED_ABC_PATH: &str = "powders/abc.toml";

/// The bounds `firetwin calibrate` searches a knock-down dose in (kg/m²): a tenth of to ten
/// times the order of magnitude of the minimum extinguishing amounts measured on small
/// heptane pans (about 0.1 kg/m², see `powders/abc.toml`).
pub const KNOCKDOWN_BOUNDS_KG_M2: (f64, f64) = (0.01, 1.0);

/// One powder: its effect on each fire class, its cloud, and its calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Powder {
    /// What the powder is ("ABC powder, mono-ammonium phosphate").
    pub name: String,
    /// Where its values come from, in a sentence or two.
    #[serde(default)]
    pub description: String,
    /// The cloud raised where the jet strikes the fuel.
    pub cloud: PowderCloud,
    /// On a class A wood crib.
    pub class_a: PowderOnClass,
    /// On a class B heptane tray.
    pub class_b: PowderOnClass,
    /// What `firetwin calibrate` fitted, on which label (absent: not calibrated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<Calibration>,
}

/// The cloud of powder that rebounds from the fuel where the jet strikes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowderCloud {
    /// Share of the powder striking the fuel that rebounds as a cloud (0..1).
    pub fraction: f64,
    /// Spread of the cloud around the strike (m, Gaussian σ, cut at 3σ).
    pub radius_m: f64,
}

/// The powder on one fire class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowderOnClass {
    /// Dose in a burning cell's flame zone that knocks its flame down (kg/m²).
    pub knockdown_kg_m2: f64,
    /// Residue that holds an out cell against re-ignition, as a share of the knock-down dose.
    pub hold_fraction: f64,
    /// How long powder lasts in a cell's flame zone at full intensity before the flame has
    /// decomposed it (s).
    pub flame_residence_s: f64,
    /// Loss rate of powder on any cell (1/s): blown off, drained, sunk into the liquid.
    pub residue_decay_per_s: f64,
    /// Extra cooling of an out cell per unit of residue (1/s per kg/m²).
    pub cooling_per_kg_m2_s: f64,
}

/// What `firetwin calibrate` fitted and on what.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// The label the extinguisher earns with this powder ("27A 183B").
    pub label: String,
    /// The charge (kg) and discharge time (s) of the extinguisher it was fitted on.
    pub charge_kg: f64,
    pub discharge_time_s: f64,
    /// The scenario it was fitted on (as given to `firetwin calibrate`).
    pub scenario: String,
    /// The plant the trials ran on ("physics" or "model").
    pub plant: String,
    /// Trials per rung, by the standard's two-of-three rule.
    pub trials: u32,
    /// What the trials varied (`all` or `scenario`).
    pub vary: String,
    /// Each fitted parameter: its name, the range of values that earn the label, and the
    /// value shipped (the range's middle).
    pub fitted: Vec<FittedParameter>,
}

/// One fitted parameter and the range that earns the label.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FittedParameter {
    /// `class_a.knockdown_kg_m2`.
    pub key: String,
    /// The smallest and largest value found to earn the label.
    pub low: f64,
    pub high: f64,
    /// The value the powder holds (the middle of the range).
    pub value: f64,
}

/// A powder file that cannot be used: the file, where in it, and why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{file}{at}: {message}", file = file.display(), at = at.map_or(String::new(), |(l, c)| format!(":{l}:{c}")))]
pub struct PowderError {
    pub file: PathBuf,
    /// Line and column (1-based) of what is wrong, when known.
    pub at: Option<(usize, usize)>,
    pub message: String,
}

impl Powder {
    /// Reads and checks the powder file at `path`.
    pub fn load(path: &Path) -> Result<Powder, PowderError> {
        let text = std::fs::read_to_string(path).map_err(|e| PowderError {
            file: path.to_path_buf(),
            at: None,
            message: format!("cannot read the powder file: {e}"),
        })?;
        Powder::parse(path, &text)
    }

    /// The shipped ABC powder.
    pub fn shipped() -> Powder {
        Powder::parse(Path::new(SHIPPED_ABC_PATH), SHIPPED_ABC).expect("the shipped powder")
    }

    /// Parses and checks powder text; `file` names it in errors.
    pub fn parse(file: &Path, text: &str) -> Result<Powder, PowderError> {
        let powder: Powder = toml::from_str(text).map_err(|e| PowderError {
            file: file.to_path_buf(),
            at: e.span().map(|s| line_column(text, s.start)),
            message: e.message().to_string(),
        })?;
        if let Err((key, message)) = powder.check() {
            return Err(PowderError {
                file: file.to_path_buf(),
                at: key_span(text, &key).map(|s| line_column(text, s.start)),
                message: format!("{key}: {message}"),
            });
        }
        Ok(powder)
    }

    /// The powder as TOML text (what `firetwin calibrate` writes).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a powder serialises")
    }

    /// The first value out of its range: its dotted key and what is wrong.
    pub fn check(&self) -> Result<(), (String, String)> {
        let share = |key: &str, v: f64| -> Result<(), (String, String)> {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err((key.into(), format!("{v} is not a share in [0, 1]")))
            }
        };
        let positive = |key: &str, v: f64, unit: &str| -> Result<(), (String, String)> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((
                    key.into(),
                    format!("{v} must be a finite number > 0 {unit}"),
                ))
            }
        };
        let non_negative = |key: &str, v: f64, unit: &str| -> Result<(), (String, String)> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err((
                    key.into(),
                    format!("{v} must be a finite number ≥ 0 {unit}"),
                ))
            }
        };
        share("cloud.fraction", self.cloud.fraction)?;
        positive("cloud.radius_m", self.cloud.radius_m, "m")?;
        for (name, c) in [("class_a", &self.class_a), ("class_b", &self.class_b)] {
            let key = |k: &str| format!("{name}.{k}");
            positive(&key("knockdown_kg_m2"), c.knockdown_kg_m2, "kg/m²")?;
            share(&key("hold_fraction"), c.hold_fraction)?;
            positive(&key("flame_residence_s"), c.flame_residence_s, "s")?;
            non_negative(&key("residue_decay_per_s"), c.residue_decay_per_s, "1/s")?;
            non_negative(
                &key("cooling_per_kg_m2_s"),
                c.cooling_per_kg_m2_s,
                "1/s per kg/m²",
            )?;
        }
        if let Some(cal) = &self.calibration {
            positive("calibration.charge_kg", cal.charge_kg, "kg")?;
            positive("calibration.discharge_time_s", cal.discharge_time_s, "s")?;
            for f in &cal.fitted {
                if !(f.low.is_finite()
                    && f.high.is_finite()
                    && f.low <= f.value
                    && f.value <= f.high)
                {
                    return Err((
                        "calibration.fitted".into(),
                        format!(
                            "{}: the value {} must lie in its range [{}, {}]",
                            f.key, f.value, f.low, f.high
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The powder on `class`.
    pub fn on(&self, class: FireClass) -> &PowderOnClass {
        match class {
            FireClass::A => &self.class_a,
            FireClass::B => &self.class_b,
        }
    }

    /// The powder on `class`, for changing (calibration).
    pub fn on_mut(&mut self, class: FireClass) -> &mut PowderOnClass {
        match class {
            FireClass::A => &mut self.class_a,
            FireClass::B => &mut self.class_b,
        }
    }

    /// Its effect on a fire of `class`, as the fire field uses it.
    pub fn effect(&self, class: FireClass) -> AgentEffect {
        let c = self.on(class);
        AgentEffect {
            extinguish_kg_m2: c.knockdown_kg_m2,
            hold_kg_m2: c.hold_fraction * c.knockdown_kg_m2,
            consumption_per_s: 1.0 / c.flame_residence_s,
            decay_per_s: c.residue_decay_per_s,
            cooling_per_kg_m2_s: c.cooling_per_kg_m2_s,
            cloud_fraction: self.cloud.fraction,
            cloud_radius_m: self.cloud.radius_m,
        }
    }

    /// What a run with this powder and an extinguisher of `charge_kg` / `discharge_time_s`
    /// is: fitted on it ("calibrated on 6 kg / 15 s 27A 183B"), a prediction, or neither.
    pub fn standing(&self, class: FireClass, charge_kg: f64, discharge_time_s: f64) -> Standing {
        let fitted_on = |cal: &Calibration| {
            let key = format!("class_{}.", class.to_string().to_lowercase());
            cal.fitted.iter().any(|f| f.key.starts_with(&key))
        };
        match &self.calibration {
            None => Standing::Uncalibrated,
            Some(cal) if !fitted_on(cal) => Standing::Unfitted {
                class,
                on: format!(
                    "{} kg / {} s {}",
                    cal.charge_kg, cal.discharge_time_s, cal.label
                ),
            },
            Some(cal) => {
                let same = (cal.charge_kg - charge_kg).abs() < 1e-9
                    && (cal.discharge_time_s - discharge_time_s).abs() < 1e-9;
                let on = format!(
                    "{} kg / {} s {}",
                    cal.charge_kg, cal.discharge_time_s, cal.label
                );
                if same {
                    Standing::Calibrated { on }
                } else {
                    Standing::Predicted { on }
                }
            }
        }
    }
}

/// Whether a run's extinguisher is the one its powder was fitted on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Standing {
    /// The powder was fitted on this charge and discharge time: its ratings are fitted.
    Calibrated { on: String },
    /// Another charge or discharge time of a calibrated powder: a prediction.
    Predicted { on: String },
    /// The powder carries no calibration.
    Uncalibrated,
    /// The powder was calibrated, but not on this fire class: its values for it are chosen.
    Unfitted { class: FireClass, on: String },
}

impl std::fmt::Display for Standing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Standing::Calibrated { on } => write!(f, "calibrated on {on}"),
            Standing::Predicted { on } => write!(f, "predicted (powder calibrated on {on})"),
            Standing::Uncalibrated => f.write_str("uncalibrated powder"),
            Standing::Unfitted { class, on } => write!(
                f,
                "class {class} uncalibrated (the powder is calibrated on {on} only)"
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_powder_parses_and_maps_onto_the_agent_effect() {
        let p = Powder::shipped();
        let e = p.effect(FireClass::B);
        assert_eq!(e.extinguish_kg_m2, p.class_b.knockdown_kg_m2);
        assert!((e.hold_kg_m2 - p.class_b.hold_fraction * p.class_b.knockdown_kg_m2).abs() < 1e-15);
        assert!((e.consumption_per_s * p.class_b.flame_residence_s - 1.0).abs() < 1e-12);
        assert!(e.validate().is_ok());
    }

    #[test]
    fn a_bad_value_is_named_with_its_line() {
        let text = SHIPPED_ABC.replacen("knockdown_kg_m2 =", "knockdown_kg_m2 = -1.0 #", 1);
        let e = Powder::parse(Path::new("p.toml"), &text).unwrap_err();
        let (line, _) = e.at.expect("a line");
        let expected = text
            .lines()
            .position(|l| l.starts_with("knockdown_kg_m2 = -1.0"))
            .unwrap()
            + 1;
        assert_eq!(line, expected, "{e}");
        assert!(e.to_string().contains("class_a.knockdown_kg_m2"), "{e}");
    }

    #[test]
    fn the_standing_follows_the_charge_and_discharge_time() {
        let mut p = Powder::shipped();
        p.calibration = Some(Calibration {
            label: "27A 183B".into(),
            charge_kg: 6.0,
            discharge_time_s: 15.0,
            scenario: "s.toml".into(),
            plant: "physics".into(),
            trials: 3,
            vary: "all".into(),
            fitted: vec![FittedParameter {
                key: "class_b.knockdown_kg_m2".into(),
                low: 0.1,
                high: 0.2,
                value: 0.15,
            }],
        });
        assert_eq!(
            p.standing(FireClass::B, 6.0, 15.0).to_string(),
            "calibrated on 6 kg / 15 s 27A 183B"
        );
        assert!(matches!(
            p.standing(FireClass::B, 9.0, 15.0),
            Standing::Predicted { .. }
        ));
        assert!(matches!(
            p.standing(FireClass::A, 6.0, 15.0),
            Standing::Unfitted { .. }
        ));
        p.calibration = None;
        assert_eq!(p.standing(FireClass::B, 6.0, 15.0), Standing::Uncalibrated);
    }
}
