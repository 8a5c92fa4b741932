//! The standard's rating ladder for a scenario's extinguisher (`firetwin rate`).
//!
//! Each rung is a test fire of the library ([`valid_ratings`]), in ascending order per class.
//! A rung is the user's scenario with only `fire.class` and `fire.rating` changed, built and
//! run through the sweep's machinery ([`crate::sweep::Base`]): the same variant files, the
//! same checks as `firetwin run`, one mission per rung, in parallel. A rung the robot cannot
//! attempt (the planner refuses the fire) is *refused*: not passed, and shown with the reason;
//! it never ends the ladder.
//!
//! The rating of a class is the largest fire the extinguisher put out, as the standard awards
//! it ("27A 89B"). The ladder is expected to be monotone — a smaller fire of the same
//! construction is no harder — so a pass above a failed rung is reported ([`Inversion`]), not
//! hidden: it points at the model, the plan or the calibration, not at the extinguisher.
//! Refused rungs are not failures of the extinguisher and take no part in that check.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::fire::{rating_source, valid_ratings, RatingSource};
use crate::fire::{AgentKind, FireClass};
use crate::mission::physics::PlantKind;
use crate::mission::{Mission, MissionError};
use crate::report::{Report, Verdict};
use crate::scenario::{Scenario, ScenarioError};
use crate::sweep::{Base, Outcome, SweepError};

#[derive(Debug, thiserror::Error)]
pub enum RateError {
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error(transparent)]
    Mission(#[from] MissionError),
}

/// One test fire of the ladder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rung {
    pub class: FireClass,
    pub rating: u32,
}

impl Rung {
    /// "27A", "89B".
    pub fn label(&self) -> String {
        format!("{}{}", self.rating, self.class.letter())
    }
}

/// The library's fires of `classes`, each class ascending, the classes in the order given.
/// With `only`, just those ratings: each must be a library rating of at least one of the
/// classes (the error says which is not).
pub fn ladder(classes: &[FireClass], only: Option<&[u32]>) -> Result<Vec<Rung>, String> {
    if let Some(only) = only {
        for &r in only {
            if !classes.iter().any(|&c| valid_ratings(c).contains(&r)) {
                let names: Vec<String> = classes.iter().map(|c| c.to_string()).collect();
                return Err(format!(
                    "{r} is not a rating of the library for class {} (see `firetwin rate --help`)",
                    names.join(" or ")
                ));
            }
        }
    }
    Ok(classes
        .iter()
        .flat_map(|&class| {
            valid_ratings(class)
                .iter()
                .filter(move |r| only.is_none_or(|o| o.contains(r)))
                .map(move |&rating| Rung { class, rating })
        })
        .collect())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RungVerdict {
    Pass,
    Fail,
    /// The robot could not attempt the fire (the mission's checks or the planner refused
    /// it, as `firetwin run` does with exit 2): not passed.
    Refused,
}

impl RungVerdict {
    pub fn name(self) -> &'static str {
        match self {
            RungVerdict::Pass => "pass",
            RungVerdict::Fail => "fail",
            RungVerdict::Refused => "refused",
        }
    }
}

/// One rung's result. The figures are absent for a refused rung (and a non-finite figure of a
/// diverged run is absent too).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RungRow {
    /// "27A".
    pub fire: String,
    pub class: FireClass,
    pub rating: u32,
    /// Where the library's fire comes from (the ISO 11601 sizes are extrapolated).
    pub source: RatingSource,
    pub verdict: RungVerdict,
    pub reason: String,
    /// K1 → K5.
    pub stage1_s: Option<f64>,
    /// K1 → End, the figure compared with the discharge time.
    pub total_s: Option<f64>,
    pub discharge_s: Option<f64>,
    pub agent_used_kg: Option<f64>,
    /// Cells of the fire still burning at the end (the fire's truth, not the camera's).
    pub burning_cells: Option<usize>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn source_of(rung: Rung) -> RatingSource {
    rating_source(rung.class, rung.rating).expect("ladder rungs are library ratings")
}

impl RungRow {
    pub fn refused(rung: Rung, reason: String) -> Self {
        Self {
            fire: rung.label(),
            class: rung.class,
            rating: rung.rating,
            source: source_of(rung),
            verdict: RungVerdict::Refused,
            reason,
            stage1_s: None,
            total_s: None,
            discharge_s: None,
            agent_used_kg: None,
            burning_cells: None,
        }
    }

    pub fn ran(rung: Rung, report: &Report) -> Self {
        Self {
            fire: rung.label(),
            class: rung.class,
            rating: rung.rating,
            source: source_of(rung),
            verdict: match report.verdict {
                Verdict::Pass => RungVerdict::Pass,
                Verdict::Fail => RungVerdict::Fail,
            },
            reason: report.reason.clone(),
            stage1_s: finite(report.timing_s.stage1),
            total_s: finite(report.timing_s.total),
            discharge_s: finite(report.timing_s.discharge),
            agent_used_kg: finite(report.agent.used_kg),
            burning_cells: Some(report.flames.burning_cells),
        }
    }
}

/// A pass above a failed rung of the same class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Inversion {
    pub passed: u32,
    /// The highest failed rating below `passed`.
    pub failed: u32,
}

/// One class's outcome of the ladder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassRating {
    pub class: FireClass,
    /// The largest fire passed: the rating the standard would award.
    pub highest_passed: Option<u32>,
    /// Every pass that lies above a failed rung, with the highest such fail below it.
    pub non_monotone: Vec<Inversion>,
    /// Rungs the robot could not attempt.
    pub refused: Vec<u32>,
}

impl ClassRating {
    /// From the rows of any classes: those of `class` taken in ascending rating.
    pub fn of(class: FireClass, rows: &[RungRow]) -> Self {
        let mut own: Vec<&RungRow> = rows.iter().filter(|r| r.class == class).collect();
        own.sort_by_key(|r| r.rating);
        let mut highest_fail: Option<u32> = None;
        let mut rating = Self {
            class,
            highest_passed: None,
            non_monotone: Vec::new(),
            refused: Vec::new(),
        };
        for row in own {
            match row.verdict {
                RungVerdict::Pass => {
                    rating.highest_passed = Some(row.rating);
                    if let Some(failed) = highest_fail {
                        rating.non_monotone.push(Inversion {
                            passed: row.rating,
                            failed,
                        });
                    }
                }
                RungVerdict::Fail => highest_fail = Some(row.rating),
                RungVerdict::Refused => rating.refused.push(row.rating),
            }
        }
        rating
    }

    fn label(&self, rating: u32) -> String {
        Rung {
            class: self.class,
            rating,
        }
        .label()
    }

    /// "non-monotone: 34A passes above a failed 27A", one line per inversion.
    pub fn non_monotone_lines(&self) -> Vec<String> {
        self.non_monotone
            .iter()
            .map(|i| {
                format!(
                    "non-monotone: {} passes above a failed {}",
                    self.label(i.passed),
                    self.label(i.failed)
                )
            })
            .collect()
    }
}

/// The ratings in the usual form, "27A 89B"; a class without a pass is left out, and with no
/// pass at all it is "none".
pub fn rating_text(classes: &[ClassRating]) -> String {
    let parts: Vec<String> = classes
        .iter()
        .filter_map(|c| c.highest_passed.map(|r| c.label(r)))
        .collect();
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join(" ")
    }
}

/// What was rated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    pub firetwin: String,
    /// The scenario as given on the command line.
    pub scenario: String,
    /// FNV-1a (64 bit) of the scenario's and the URDF's bytes.
    pub inputs_fnv1a: String,
    pub plant: PlantKind,
    pub agent: AgentKind,
    pub charge_kg: f64,
    pub discharge_time_s: f64,
    pub classes: Vec<FireClass>,
}

/// The ladder's result: the definition, the ratings, and one row per rung in ladder order.
/// Nothing here depends on the wall clock or the number of jobs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RateFile {
    pub rate: Definition,
    /// "27A 89B" (see [`rating_text`]).
    pub rating: String,
    pub classes: Vec<ClassRating>,
    pub rows: Vec<RungRow>,
}

impl RateFile {
    pub fn new(rate: Definition, rows: Vec<RungRow>) -> Self {
        let classes: Vec<ClassRating> = rate
            .classes
            .iter()
            .map(|&c| ClassRating::of(c, &rows))
            .collect();
        Self {
            rating: rating_text(&classes),
            rate,
            classes,
            rows,
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("rate results serialize");
        s.push('\n');
        s
    }

    /// One line per rung; a refused rung leaves the figures empty.
    pub fn to_csv(&self) -> String {
        let header = [
            "fire",
            "class",
            "rating",
            "source",
            "verdict",
            "reason",
            "stage1_s",
            "total_s",
            "discharge_s",
            "agent_used_kg",
            "burning_cells",
        ]
        .map(String::from);
        let n = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let mut out = crate::sweep::table::csv_line(&header);
        for r in &self.rows {
            out.push_str(&crate::sweep::table::csv_line(&[
                r.fire.clone(),
                r.class.to_string(),
                r.rating.to_string(),
                source_name(r.source).into(),
                r.verdict.name().into(),
                r.reason.clone(),
                n(r.stage1_s),
                n(r.total_s),
                n(r.discharge_s),
                n(r.agent_used_kg),
                r.burning_cells.map(|c| c.to_string()).unwrap_or_default(),
            ]));
        }
        out
    }

    /// The table and the ratings as a person reads them.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let d = &self.rate;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "firetwin rate: {} — {} {} kg, {} s discharge, {} plant",
            d.scenario,
            d.agent.name(),
            d.charge_kg,
            d.discharge_time_s,
            d.plant.label()
        );
        let _ = writeln!(
            out,
            "{:<5} {:<7} {:>8} {:>8} {:>8} {:>7}  reason",
            "fire", "verdict", "stage1_s", "total_s", "agent_kg", "burning"
        );
        let f = |v: Option<f64>, digits: usize| match v {
            Some(x) => format!("{x:.digits$}"),
            None => "-".into(),
        };
        for r in &self.rows {
            let _ = writeln!(
                out,
                "{:<5} {:<7} {:>8} {:>8} {:>8} {:>7}  {}",
                r.fire,
                r.verdict.name(),
                f(r.stage1_s, 3),
                f(r.total_s, 3),
                f(r.agent_used_kg, 2),
                r.burning_cells.map_or("-".into(), |c| c.to_string()),
                r.reason
            );
        }
        let _ = writeln!(out, "rating: {}", self.rating);
        for c in &self.classes {
            if c.highest_passed.is_none() {
                let _ = writeln!(out, "class {}: no rung passed", c.class);
            }
            for line in c.non_monotone_lines() {
                let _ = writeln!(out, "{line}");
            }
            if !c.refused.is_empty() {
                let names: Vec<String> = c.refused.iter().map(|&r| c.label(r)).collect();
                let _ = writeln!(
                    out,
                    "refused (not attempted, not passed): {}",
                    names.join(", ")
                );
            }
        }
        out
    }
}

/// The rating source as a person reads it.
pub fn source_name(source: RatingSource) -> &'static str {
    match source {
        RatingSource::En3Iso7165 => "EN 3-7 / ISO 7165",
        RatingSource::Paper => "paper",
        RatingSource::Iso11601Assumed => "ISO 11601 (assumed)",
    }
}

/// A checked ladder, ready to run.
pub struct Rate {
    base: Base,
    pub rungs: Vec<Rung>,
    pub definition: Definition,
}

impl Rate {
    /// Reads and checks the user's scenario: what `firetwin run` refuses in it whatever the
    /// fire (a parse error, an unknown field, a value out of range, a broken URDF) is an
    /// error here, before anything runs; the message is `run`'s for the scenario as it is.
    /// What depends on the fire (the planner, the top spray's reach) is left to the rungs.
    pub fn new(scenario: &Path, rungs: Vec<Rung>, plant: PlantKind) -> Result<Self, RateError> {
        let base = Base::load(scenario, plant)?;
        if let Err(e) = Mission::prepare(scenario) {
            if refused_whatever_the_fire(scenario, &rungs)? {
                return Err(e.into());
            }
        }
        let mut classes: Vec<FireClass> = Vec::new();
        for r in &rungs {
            if !classes.contains(&r.class) {
                classes.push(r.class);
            }
        }
        let ex = &base.scenario.extinguisher;
        let definition = Definition {
            firetwin: env!("CARGO_PKG_VERSION").to_string(),
            scenario: base.scenario_name.clone(),
            inputs_fnv1a: base.inputs_fnv1a.clone(),
            plant,
            agent: ex.agent,
            charge_kg: ex.charge_kg.get(),
            discharge_time_s: ex.discharge_time_s.get(),
            classes,
        };
        Ok(Self {
            base,
            rungs,
            definition,
        })
    }

    /// Runs every rung on `jobs` threads; the rows come in ladder order.
    pub fn run(
        &self,
        jobs: usize,
        progress: &indicatif::ProgressBar,
    ) -> Result<RateFile, RateError> {
        let class_key: Vec<String> = vec!["fire".into(), "class".into()];
        let rating_key: Vec<String> = vec!["fire".into(), "rating".into()];
        let urdf = self.base.urdf();
        // Every rung names the same file; its reason does not repeat it.
        let prefix = format!("{}: ", self.base.scenario_name);
        let rows = self
            .base
            .run_each(&self.rungs, jobs, progress, |&rung, dir| {
                let values = [
                    (
                        class_key.as_slice(),
                        toml_edit::Value::from(rung.class.to_string()),
                    ),
                    (
                        rating_key.as_slice(),
                        toml_edit::Value::from(i64::from(rung.rating)),
                    ),
                ];
                Ok(match self.base.run_variant(dir, urdf, &values)? {
                    Outcome::Refused { reason, .. } => {
                        let reason = reason
                            .strip_prefix(&prefix)
                            .map(str::to_string)
                            .unwrap_or(reason);
                        RungRow::refused(rung, reason)
                    }
                    Outcome::Ran { report, .. } => RungRow::ran(rung, &report),
                })
            })?;
        Ok(RateFile::new(self.definition.clone(), rows))
    }
}

/// Whether `firetwin run` refuses the scenario whatever its fire: a parse error, a broken URDF
/// or slip model, or the same refusal for every rung's fire (set in the parsed scenario; the
/// checks only, nothing is simulated).
fn refused_whatever_the_fire(path: &Path, rungs: &[Rung]) -> Result<bool, MissionError> {
    let mut scenario = Scenario::load(path)?;
    let model = crate::robot::RobotModel::load(scenario.urdf_path(path))?;
    let bytes = std::fs::read(path).map_err(|source| ScenarioError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    let text = crate::scenario::decode(path, &bytes)?;
    scenario.load_slip_model(path, text)?;
    let mut first: Option<String> = None;
    for rung in rungs {
        let mut variant = scenario.clone();
        variant.fire.class = rung.class;
        *variant.fire.rating.get_mut() = rung.rating;
        let prepared = variant
            .validate(path)
            .map_err(MissionError::from)
            .and_then(|valid| Mission::from_parts(valid, path, model.clone()));
        let message = match prepared {
            Ok(_) => return Ok(false),
            Err(e) => e.to_string(),
        };
        match &first {
            Some(m) if *m != message => return Ok(false),
            Some(_) => {}
            None => first = Some(message),
        }
    }
    Ok(first.is_some())
}
