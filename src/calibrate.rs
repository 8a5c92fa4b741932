//! `firetwin calibrate`: fits a powder's knock-down dose per fire class so that the scenario's
//! extinguisher earns one real label ("27A 183B") by the standard's two-of-three rule, and
//! reports the range of doses that earn it.
//!
//! One parameter per class: `class_a.knockdown_kg_m2` and `class_b.knockdown_kg_m2` (the
//! hold against re-ignition follows it as `hold_fraction` of it). A larger dose is harder to
//! deliver, so a rung passes below some dose and fails above it; the label's rung must pass
//! and the next rung up must fail. Each boundary is found by bisection (in log dose) between
//! [`KNOCKDOWN_BOUNDS_KG_M2`], then the whole ladder is run at the range's middle to check
//! that it gives exactly the label.

use std::path::{Path, PathBuf};

use crate::fire::{
    Calibration, FireClass, FittedParameter, Powder, KNOCKDOWN_BOUNDS_KG_M2, SHIPPED_ABC,
};
use crate::mission::physics::PlantKind;
use crate::plan::Pace;
use crate::rate::{
    ladder, standard_ratings, ClassRating, Rate, RateError, Rung, RungSummary, RungVerdict,
};
use crate::scenario::Scenario;

/// Bisection steps per boundary: the range's ends to within (100×)^(1/2¹⁰) ≈ 0.45 %.
pub const BISECTION_STEPS: usize = 10;

/// What went wrong: a bad request (exit 2), or a run that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// The label, the scenario or the options; nothing was written.
    #[error("{0}")]
    Refused(String),
    #[error(transparent)]
    Rate(#[from] RateError),
    #[error("{file}: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// The request.
pub struct Request<'a> {
    pub scenario: &'a Path,
    /// "27A 183B", "27A" or "183B".
    pub label: &'a str,
    pub trials: usize,
    pub plant: PlantKind,
    pub vary_all: bool,
    pub jobs: usize,
}

/// The fit of one class.
#[derive(Debug, Clone)]
pub struct ClassFit {
    pub class: FireClass,
    pub rating: u32,
    pub fitted: FittedParameter,
    /// Each dose tried, the rung and its verdict by the rule, in order.
    pub probes: Vec<(f64, u32, RungVerdict)>,
}

/// The result: the powder to write and what was found.
pub struct Fit {
    pub powder_text: String,
    pub classes: Vec<ClassFit>,
    /// The whole ladder at the shipped values, per class.
    pub check: Vec<ClassRating>,
}

/// Parses a label: "27A 183B" → [(A, 27), (B, 183)], each rung on the standard's ladder.
pub fn parse_label(label: &str) -> Result<Vec<(FireClass, u32)>, String> {
    let mut out: Vec<(FireClass, u32)> = Vec::new();
    for word in label.split_whitespace() {
        let (digits, class) = word.split_at(word.len().saturating_sub(1));
        let class = match class {
            "A" | "a" => FireClass::A,
            "B" | "b" => FireClass::B,
            _ => return Err(format!("{word:?} is not a rating such as 27A or 183B")),
        };
        let rating: u32 = digits
            .parse()
            .map_err(|_| format!("{word:?} is not a rating such as 27A or 183B"))?;
        let ladder = standard_ratings(class);
        if !ladder.contains(&rating) {
            return Err(format!(
                "{word} is not a rung of the standard's class {class} ladder ({})",
                ladder
                    .iter()
                    .map(|r| format!("{r}{class}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            ));
        }
        if out.iter().any(|(c, _)| *c == class) {
            return Err(format!("{label:?} gives class {class} twice"));
        }
        out.push((class, rating));
    }
    if out.is_empty() {
        return Err("the label is empty: give it as \"27A 183B\"".into());
    }
    Ok(out)
}

/// The scenario's extinguisher and the powder it uses, with the powder's text (to edit,
/// keeping its comments), and how its laps are paced.
fn scenario_powder(
    path: &Path,
) -> Result<(crate::scenario::Extinguisher, Powder, String, Pace), CalibrateError> {
    let scenario = Scenario::load(path).map_err(|e| CalibrateError::Refused(e.to_string()))?;
    if scenario.extinguisher.agent != crate::fire::AgentKind::Powder {
        return Err(CalibrateError::Refused(format!(
            "{}: extinguisher.agent is \"{}\": only a powder is calibrated",
            path.display(),
            scenario.extinguisher.agent
        )));
    }
    let pace = scenario.stage1.pace;
    let ext = scenario.extinguisher;
    match &ext.powder {
        None => Ok((
            ext.clone(),
            Powder::shipped(),
            SHIPPED_ABC.to_string(),
            pace,
        )),
        Some(given) => {
            let file = crate::scenario::resolve(path, given.get_ref());
            let text = std::fs::read_to_string(&file).map_err(|source| CalibrateError::Io {
                file: file.clone(),
                source,
            })?;
            let powder =
                Powder::parse(&file, &text).map_err(|e| CalibrateError::Refused(e.to_string()))?;
            Ok((ext.clone(), powder, text, pace))
        }
    }
}

/// Runs the calibration. Nothing is written here; [`write_powder`] writes the result.
pub fn calibrate(req: &Request, progress: &dyn Fn(&str)) -> Result<Fit, CalibrateError> {
    let label = parse_label(req.label).map_err(CalibrateError::Refused)?;
    let (ext, mut powder, text, pace) = scenario_powder(req.scenario)?;
    let scratch = tempfile::tempdir().map_err(|source| CalibrateError::Io {
        file: std::env::temp_dir(),
        source,
    })?;
    let mut written = 0usize;
    // Writes a candidate powder and gives the value that names it in a rung's scenario.
    let mut candidate = |powder: &Powder| -> Result<toml_edit::Value, CalibrateError> {
        written += 1;
        let file = scratch.path().join(format!("powder-{written}.toml"));
        std::fs::write(&file, powder.to_toml()).map_err(|source| CalibrateError::Io {
            file: file.clone(),
            source,
        })?;
        Ok(toml_edit::Value::from(file.display().to_string()))
    };
    let key = vec!["extinguisher".to_string(), "powder".to_string()];
    let hidden = indicatif::ProgressBar::hidden();
    let mut classes = Vec::new();
    for &(class, rating) in &label {
        let rungs = standard_ratings(class);
        let next = rungs.iter().copied().find(|&r| r > rating);
        let rate_of = |rating: u32| {
            Rate::new(
                req.scenario,
                vec![Rung { class, rating }],
                req.plant,
                req.trials.min(3),
                req.vary_all,
            )
        };
        let at_rung = rate_of(rating)?;
        let above = next.map(rate_of).transpose()?;
        let mut probes: Vec<(f64, u32, RungVerdict)> = Vec::new();
        // The rule's verdict on `rate`'s one rung with the dose `k`.
        let mut verdict = |rate: &mut Rate, k: f64| -> Result<RungVerdict, CalibrateError> {
            let mut trial = powder.clone();
            trial.on_mut(class).knockdown_kg_m2 = k;
            rate.extra = vec![(key.clone(), candidate(&trial)?)];
            let file = rate.run(req.jobs, &hidden)?;
            let rule = RungSummary::all(&file.rows)[0].rule;
            probes.push((k, rate.rungs[0].rating, rule));
            progress(&format!(
                "{}{class} at {k:.4} kg/m²: {}",
                rate.rungs[0].rating,
                rule.name()
            ));
            Ok(rule)
        };
        let (lo, hi) = KNOCKDOWN_BOUNDS_KG_M2;
        let name = |r: u32| format!("{r}{class}");
        let mut at_rung = at_rung;
        // The largest dose at which the label's rung still stands.
        if verdict(&mut at_rung, lo)? != RungVerdict::Pass {
            return Err(CalibrateError::Refused(format!(
                "{} is out of reach of this extinguisher: it does not stand even with the \
                 most effective powder allowed (class_{}.knockdown_kg_m2 = {lo} kg/m², the \
                 lower bound)",
                name(rating),
                class.to_string().to_lowercase()
            )));
        }
        let high = if verdict(&mut at_rung, hi)? == RungVerdict::Pass {
            hi
        } else {
            bisect(lo, hi, |k| {
                Ok(verdict(&mut at_rung, k)? == RungVerdict::Pass)
            })?
        };
        // The smallest dose at which the next rung up falls.
        let low = match above {
            None => lo,
            Some(mut above) => {
                let r = above.rungs[0].rating;
                if verdict(&mut above, hi)? == RungVerdict::Pass {
                    return Err(CalibrateError::Refused(format!(
                        "{} cannot be the label: {} stands even with the least effective \
                         powder allowed (class_{}.knockdown_kg_m2 = {hi} kg/m², the upper bound)",
                        name(rating),
                        name(r),
                        class.to_string().to_lowercase()
                    )));
                }
                if verdict(&mut above, lo)? != RungVerdict::Pass {
                    lo
                } else {
                    bisect(lo, hi, |k| Ok(verdict(&mut above, k)? == RungVerdict::Pass))?
                }
            }
        };
        if low >= high {
            // At fixed speeds every crib's lap leaves the same dose per square metre.
            let hint = if class == FireClass::A && pace == Pace::Fixed {
                "; the laps run at the scenario's fixed speeds, which leave every crib the same \
                 dose per square metre: pace them to the discharge ([stage1] pace = \
                 \"discharge\", as scenarios/unit_6kg.toml does)"
            } else {
                ""
            };
            return Err(CalibrateError::Refused(format!(
                "no dose earns exactly {}: {} falls only above {low:.4} kg/m² and {} stands \
                 only below {high:.4} kg/m²{hint}",
                name(rating),
                next.map_or_else(String::new, name),
                name(rating)
            )));
        }
        let value = 0.5 * (low + high);
        powder.on_mut(class).knockdown_kg_m2 = value;
        classes.push(ClassFit {
            class,
            rating,
            fitted: FittedParameter {
                key: format!("class_{}.knockdown_kg_m2", class.to_string().to_lowercase()),
                low,
                high,
                value,
            },
            probes,
        });
    }
    // The whole ladder at the values shipped: the label, exactly.
    let fit_classes: Vec<FireClass> = label.iter().map(|&(c, _)| c).collect();
    let mut whole = Rate::new(
        req.scenario,
        ladder(&fit_classes, None).map_err(CalibrateError::Refused)?,
        req.plant,
        req.trials,
        req.vary_all,
    )?;
    whole.extra = vec![(key.clone(), candidate(&powder)?)];
    progress("the whole ladder at the fitted values");
    let file = whole.run(req.jobs, &hidden)?;
    let summaries = RungSummary::all(&file.rows);
    let check: Vec<ClassRating> = fit_classes
        .iter()
        .map(|&c| ClassRating::of(c, &summaries))
        .collect();
    for (&(class, rating), got) in label.iter().zip(&check) {
        if got.highest_passed != Some(rating) {
            return Err(CalibrateError::Refused(format!(
                "at the fitted class {class} dose the ladder gives {} instead of {rating}{class}: \
                 the rungs are not monotone in the dose ({})",
                got.highest_passed
                    .map_or_else(|| "no rating".to_string(), |r| format!("{r}{class}")),
                got.non_monotone_lines().join("; ")
            )));
        }
    }
    let calibration = Calibration {
        label: label
            .iter()
            .map(|&(c, r)| format!("{r}{c}"))
            .collect::<Vec<_>>()
            .join(" "),
        charge_kg: ext.charge_kg.get(),
        discharge_time_s: ext.discharge_time_s.get(),
        scenario: req.scenario.display().to_string(),
        plant: match req.plant {
            PlantKind::Physics => "physics",
            PlantKind::Model => "model",
        }
        .to_string(),
        trials: req.trials as u32,
        vary: if req.vary_all { "all" } else { "scenario" }.into(),
        fitted: classes.iter().map(|c| c.fitted.clone()).collect(),
    };
    let powder_text = edited_powder(&text, &classes, &calibration)?;
    Ok(Fit {
        powder_text,
        classes,
        check,
    })
}

/// The base powder's text with the fitted values set and its `[calibration]` replaced,
/// keeping its comments; checked by parsing it back.
fn edited_powder(
    text: &str,
    classes: &[ClassFit],
    calibration: &Calibration,
) -> Result<String, CalibrateError> {
    let bad = |e: String| CalibrateError::Refused(format!("the base powder file: {e}"));
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| bad(format!("{e}")))?;
    for fit in classes {
        let (table, leaf) = fit.fitted.key.split_once('.').expect("a dotted key");
        doc[table][leaf] = toml_edit::value(fit.fitted.value);
    }
    doc.remove("calibration");
    #[derive(serde::Serialize)]
    struct Wrapper<'a> {
        calibration: &'a Calibration,
    }
    let written = toml::to_string(&Wrapper { calibration })
        .map_err(|e| bad(format!("cannot write the calibration: {e}")))?;
    let out = format!(
        "{}\n# Written by `firetwin calibrate`: the label this powder earns on the extinguisher\n\
         # below, the trials, and each fitted value's range (the value shipped is its middle).\n{written}",
        doc.to_string().trim_end()
    );
    Powder::parse(Path::new("calibrated powder"), &out).map_err(|e| bad(e.to_string()))?;
    Ok(out)
}

/// The boundary between `pass(k)` true (small k) and false (large k), bisected in log k.
fn bisect(
    lo: f64,
    hi: f64,
    mut pass: impl FnMut(f64) -> Result<bool, CalibrateError>,
) -> Result<f64, CalibrateError> {
    let (mut a, mut b) = (lo.ln(), hi.ln());
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (a + b);
        if pass(mid.exp())? {
            a = mid;
        } else {
            b = mid;
        }
    }
    Ok((0.5 * (a + b)).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_rungs_of_the_standards_ladder() {
        assert_eq!(
            parse_label("27A 183B").unwrap(),
            vec![(FireClass::A, 27), (FireClass::B, 183)]
        );
        assert_eq!(parse_label("183B").unwrap(), vec![(FireClass::B, 183)]);
        assert!(parse_label("377B").unwrap_err().contains("not a rung"));
        assert!(parse_label("20A").unwrap_err().contains("not a rung"));
        assert!(parse_label("27A 34A").unwrap_err().contains("twice"));
        assert!(parse_label("27C").is_err());
        assert!(parse_label("").is_err());
    }

    #[test]
    fn bisection_finds_a_threshold_in_log_dose() {
        let threshold = 0.137;
        let k = bisect(0.01, 1.0, |k| Ok(k <= threshold)).unwrap();
        assert!((k / threshold - 1.0).abs() < 0.005, "{k}");
    }
}
