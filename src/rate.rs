//! The standard's rating ladder for a scenario's extinguisher (`firetwin rate`).
//!
//! Each rung is a test fire of the standard's ladder ([`standard_ratings`]: EN 3-7 / ISO
//! 7165's class A cribs 5A…55A and class B trays 8B…233B), in ascending order per class; the
//! paper's 20A and the ISO 11601 wheeled sizes are runnable scenarios, not rungs. A rung is
//! the user's scenario with only `fire.class`, `fire.rating` and each trial's seed changed
//! (and, unless the user asks otherwise, every source of `[variation]` varied), built and run
//! through the sweep's machinery ([`crate::sweep::Base`]): the same variant files, the same
//! checks as `firetwin run`, in parallel. A rung the robot cannot attempt (the planner
//! refuses the fire) is *refused*: not passed, and shown with the reason; it never ends the
//! ladder.
//!
//! Each rung is tried `trials` times, and the trials share their seeds across rungs (trial i
//! of every rung draws from the same seed: common random numbers, so that two rungs differ
//! by their fire). A rung stands by the standard's rule: two of three test fires put out,
//! applied to its first three trials ([`rule_verdict`]). The rating of a class is the largest
//! fire that stands ("27A 89B"); beside it, the point estimate is the largest fire passed in
//! at least 90 % of its trials. The ladder is expected to be monotone — a smaller fire of the
//! same construction is no harder — so a rung standing above a fallen one is reported
//! ([`Inversion`]), not hidden, and so is a larger fire whose pass rate lies above a smaller
//! one's beyond their intervals: either points at the model, the plan or the calibration,
//! not at the extinguisher. Refused rungs take no part in those checks.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::fire::{rating_source, RatingSource};
use crate::fire::{AgentKind, FireClass};
use crate::mission::physics::PlantKind;
use crate::mission::{Mission, MissionError};
use crate::report::{Report, Verdict};
use crate::scenario::{Scenario, ScenarioError};
use crate::sweep::{Base, SweepError};
use crate::trials::{run_trial, wilson_interval, Spread};

/// EN 3-7 / ISO 7165 class A ratings (the crib's length in decimetres).
pub const LADDER_A: &[u32] = &[5, 8, 13, 21, 27, 34, 43, 55];
/// EN 3-7 / ISO 7165 class B ratings (the tray's litres).
pub const LADDER_B: &[u32] = &[8, 13, 21, 34, 55, 70, 89, 113, 144, 183, 233];

/// The standard's rungs of `class`, ascending.
pub fn standard_ratings(class: FireClass) -> &'static [u32] {
    match class {
        FireClass::A => LADDER_A,
        FireClass::B => LADDER_B,
    }
}

/// A rung's share of passes that makes it the point estimate.
pub const POINT_ESTIMATE_SHARE: f64 = 0.9;
/// Trials from which a rung's pass probability is given with its interval.
pub const INTERVAL_FROM_TRIALS: usize = 5;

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

/// The standard's fires of `classes`, each class ascending, the classes in the order given.
/// With `only`, just those ratings: each must be a rung of at least one of the classes (the
/// error says which is not, and that the library's other fires are run with `firetwin run`).
/// A rating given twice is refused.
pub fn ladder(classes: &[FireClass], only: Option<&[u32]>) -> Result<Vec<Rung>, String> {
    if let Some(only) = only {
        for (i, &r) in only.iter().enumerate() {
            if only[..i].contains(&r) {
                return Err(format!("{r} is given twice"));
            }
            if !classes.iter().any(|&c| standard_ratings(c).contains(&r)) {
                let names: Vec<String> = classes.iter().map(|c| c.to_string()).collect();
                return Err(format!(
                    "{r} is not a rung of the standard's ladder for class {} (A: 5 8 13 21 27 34 43 55, \
                     B: 8 13 21 34 55 70 89 113 144 183 233; the paper's 20A and the ISO 11601 \
                     sizes are run as scenarios with `firetwin run`)",
                    names.join(" or ")
                ));
            }
        }
    }
    Ok(classes
        .iter()
        .flat_map(|&class| {
            standard_ratings(class)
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

/// One trial of one rung. The figures are absent for a refused trial (and a non-finite
/// figure of a diverged run is absent too).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RungRow {
    /// "27A".
    pub fire: String,
    pub class: FireClass,
    pub rating: u32,
    /// 1-based, and the trial's seed ([`trial_seed`]).
    pub trial: usize,
    pub seed: u64,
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
    /// The paper's claim beside the verdict: within the discharge and every rated limit.
    pub within_spec: Option<bool>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn source_of(rung: Rung) -> RatingSource {
    rating_source(rung.class, rung.rating).expect("ladder rungs are library ratings")
}

impl RungRow {
    pub fn refused(rung: Rung, trial: usize, seed: u64, reason: String) -> Self {
        Self {
            fire: rung.label(),
            class: rung.class,
            rating: rung.rating,
            trial,
            seed,
            source: source_of(rung),
            verdict: RungVerdict::Refused,
            reason,
            stage1_s: None,
            total_s: None,
            discharge_s: None,
            agent_used_kg: None,
            burning_cells: None,
            within_spec: None,
        }
    }

    pub fn ran(rung: Rung, trial: usize, seed: u64, report: &Report) -> Self {
        Self {
            fire: rung.label(),
            class: rung.class,
            rating: rung.rating,
            trial,
            seed,
            source: source_of(rung),
            verdict: match report.verdict {
                Verdict::Pass => RungVerdict::Pass,
                Verdict::Fail => RungVerdict::Fail,
            },
            reason: report.reason.clone(),
            stage1_s: report.timing_s.stage1.and_then(finite),
            total_s: finite(report.timing_s.total),
            discharge_s: finite(report.timing_s.discharge),
            agent_used_kg: finite(report.agent.used_kg),
            burning_cells: Some(report.flames.burning_cells),
            within_spec: Some(report.within_spec),
        }
    }
}

/// The standard's rule on a rung's trials: it stands when two of its first three test fires
/// are put out (a third is not needed after two, and cannot help after two failures). With
/// fewer than three trials every one must pass (not the standard's rule: the text says so).
/// A rung whose first trials were all refused is refused.
pub fn rule_verdict(trials: &[RungVerdict]) -> RungVerdict {
    let first: &[RungVerdict] = &trials[..trials.len().min(3)];
    if first.is_empty() || first.iter().all(|&v| v == RungVerdict::Refused) {
        return RungVerdict::Refused;
    }
    let passes = first.iter().filter(|&&v| v == RungVerdict::Pass).count();
    let needed = if first.len() == 3 { 2 } else { first.len() };
    if passes >= needed {
        RungVerdict::Pass
    } else {
        RungVerdict::Fail
    }
}

/// One rung over its trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RungSummary {
    /// "27A".
    pub fire: String,
    pub class: FireClass,
    pub rating: u32,
    pub source: RatingSource,
    pub trials: usize,
    pub passes: usize,
    /// The standard's rule on the first three trials ([`rule_verdict`]).
    pub rule: RungVerdict,
    pub pass_probability: f64,
    /// 95 % Wilson interval of the pass probability, from [`INTERVAL_FROM_TRIALS`] trials.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interval_95: Option<[f64; 2]>,
    /// Over the trials that ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_s: Option<Spread>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agent_used_kg: Option<Spread>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burning_cells: Option<Spread>,
    pub discharge_s: Option<f64>,
    /// Trials within the discharge and every rated limit (the paper's claim; a rung is
    /// counted by the verdict, not by this).
    pub within_spec: usize,
    /// The first trial's reason when the rung stands, else the first not passed.
    pub reason: String,
}

impl RungSummary {
    /// From the rows of one rung, in trial order.
    pub fn of(rows: &[&RungRow]) -> Self {
        let first = rows[0];
        let verdicts: Vec<RungVerdict> = rows.iter().map(|r| r.verdict).collect();
        let rule = rule_verdict(&verdicts);
        let passes = verdicts.iter().filter(|&&v| v == RungVerdict::Pass).count();
        let n = rows.len();
        let spread = |f: fn(&RungRow) -> Option<f64>| {
            Spread::of(&rows.iter().filter_map(|r| f(r)).collect::<Vec<f64>>())
        };
        let reason = match rule {
            RungVerdict::Pass => first.reason.clone(),
            _ => rows
                .iter()
                .find(|r| r.verdict != RungVerdict::Pass)
                .map_or_else(String::new, |r| r.reason.clone()),
        };
        Self {
            fire: first.fire.clone(),
            class: first.class,
            rating: first.rating,
            source: first.source,
            trials: n,
            passes,
            rule,
            pass_probability: passes as f64 / n as f64,
            interval_95: (n >= INTERVAL_FROM_TRIALS)
                .then(|| wilson_interval(passes, n))
                .flatten(),
            total_s: spread(|r| r.total_s),
            agent_used_kg: spread(|r| r.agent_used_kg),
            burning_cells: spread(|r| r.burning_cells.map(|c| c as f64)),
            discharge_s: first.discharge_s,
            within_spec: rows.iter().filter(|r| r.within_spec == Some(true)).count(),
            reason,
        }
    }

    /// One summary per rung of `rows` (a rung's trials together), in the order rungs first
    /// appear.
    pub fn all(rows: &[RungRow]) -> Vec<Self> {
        let mut rungs: Vec<(FireClass, u32)> = Vec::new();
        for r in rows {
            if !rungs.contains(&(r.class, r.rating)) {
                rungs.push((r.class, r.rating));
            }
        }
        rungs
            .into_iter()
            .map(|(class, rating)| {
                let own: Vec<&RungRow> = rows
                    .iter()
                    .filter(|r| r.class == class && r.rating == rating)
                    .collect();
                Self::of(&own)
            })
            .collect()
    }
}

/// A rung standing above a fallen one of the same class, or (with intervals) a larger fire
/// whose pass rate's interval lies wholly above a smaller one's.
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
    /// The largest fire that stands by the standard's rule: the rating it would award.
    pub highest_passed: Option<u32>,
    /// The largest fire passed in at least [`POINT_ESTIMATE_SHARE`] of its trials.
    pub point_estimate: Option<u32>,
    /// Every rung standing above a fallen one, with the highest such fall below it.
    pub non_monotone: Vec<Inversion>,
    /// Pairs of rungs whose pass rates are inverted beyond their 95 % intervals (the larger
    /// fire's lower bound above the smaller's upper bound).
    pub inverted_rates: Vec<Inversion>,
    /// Rungs the robot could not attempt.
    pub refused: Vec<u32>,
}

impl ClassRating {
    /// From the summaries of any classes: those of `class` taken in ascending rating.
    pub fn of(class: FireClass, rungs: &[RungSummary]) -> Self {
        let mut own: Vec<&RungSummary> = rungs.iter().filter(|r| r.class == class).collect();
        own.sort_by_key(|r| r.rating);
        let mut highest_fail: Option<u32> = None;
        let mut rating = Self {
            class,
            highest_passed: None,
            point_estimate: None,
            non_monotone: Vec::new(),
            inverted_rates: Vec::new(),
            refused: Vec::new(),
        };
        for (k, row) in own.iter().enumerate() {
            match row.rule {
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
            if row.rule != RungVerdict::Refused && row.pass_probability >= POINT_ESTIMATE_SHARE {
                rating.point_estimate = Some(row.rating);
            }
            if let Some([larger_lo, _]) = row.interval_95 {
                let inverted = own[..k]
                    .iter()
                    .filter(|smaller| smaller.rule != RungVerdict::Refused)
                    .filter(|smaller| smaller.interval_95.is_some_and(|[_, hi]| larger_lo > hi))
                    .map(|smaller| smaller.rating)
                    .max();
                if let Some(failed) = inverted {
                    rating.inverted_rates.push(Inversion {
                        passed: row.rating,
                        failed,
                    });
                }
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
        let by_rule = self.non_monotone.iter().map(|i| {
            format!(
                "non-monotone: {} passes above a failed {}",
                self.label(i.passed),
                self.label(i.failed)
            )
        });
        let by_rate = self.inverted_rates.iter().map(|i| {
            format!(
                "non-monotone: {}'s pass rate lies above {}'s beyond their 95 % intervals",
                self.label(i.passed),
                self.label(i.failed)
            )
        });
        by_rule.chain(by_rate).collect()
    }
}

/// The ratings in the usual form, "27A 89B"; a class without a pass is left out, and with no
/// pass at all it is "none".
pub fn rating_text(classes: &[ClassRating]) -> String {
    ratings_of(classes, |c| c.highest_passed)
}

fn ratings_of(classes: &[ClassRating], pick: fn(&ClassRating) -> Option<u32>) -> String {
    let parts: Vec<String> = classes
        .iter()
        .filter_map(|c| pick(c).map(|r| c.label(r)))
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
    /// Trials per rung, and the seed they are derived from (the scenario's).
    pub trials: usize,
    pub seed: u64,
    /// Whether every source of `[variation]` was varied (else only the scenario's `vary`).
    pub vary_all: bool,
    /// The powder and what its ratings are: "calibrated on 6 kg / 15 s 27A 183B" (fitted)
    /// or "predicted (…)" for any other charge or discharge time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub powder: Option<String>,
}

/// The ladder's result: the definition, the ratings, one summary per rung and one row per
/// trial, in ladder order. Nothing here depends on the wall clock or the number of jobs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RateFile {
    pub rate: Definition,
    /// "27A 89B" by the standard's two-of-three rule (see [`rating_text`]).
    pub rating: String,
    /// The largest fire of each class passed in at least 90 % of its trials.
    pub point_estimate: String,
    pub classes: Vec<ClassRating>,
    pub rungs: Vec<RungSummary>,
    pub rows: Vec<RungRow>,
}

impl RateFile {
    pub fn new(rate: Definition, rows: Vec<RungRow>) -> Self {
        let rungs = RungSummary::all(&rows);
        let classes: Vec<ClassRating> = rate
            .classes
            .iter()
            .map(|&c| ClassRating::of(c, &rungs))
            .collect();
        Self {
            rating: rating_text(&classes),
            point_estimate: ratings_of(&classes, |c| c.point_estimate),
            rate,
            classes,
            rungs,
            rows,
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("rate results serialize");
        s.push('\n');
        s
    }

    /// One line per trial; a refused trial leaves the figures empty.
    pub fn to_csv(&self) -> String {
        let header = [
            "fire",
            "class",
            "rating",
            "source",
            "trial",
            "seed",
            "verdict",
            "reason",
            "stage1_s",
            "total_s",
            "discharge_s",
            "agent_used_kg",
            "burning_cells",
            "within_spec",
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
                r.trial.to_string(),
                r.seed.to_string(),
                r.verdict.name().into(),
                r.reason.clone(),
                n(r.stage1_s),
                n(r.total_s),
                n(r.discharge_s),
                n(r.agent_used_kg),
                r.burning_cells.map(|c| c.to_string()).unwrap_or_default(),
                r.within_spec.map(|w| w.to_string()).unwrap_or_default(),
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
            "firetwin rate: {} — {} {} kg, {} s discharge, {} plant, {} trial(s) a rung, {}",
            d.scenario,
            d.agent.name(),
            d.charge_kg,
            d.discharge_time_s,
            d.plant.label(),
            d.trials,
            crate::trials::vary_text(d.vary_all)
        );
        if let Some(p) = &d.powder {
            let _ = writeln!(out, "powder: {p}");
        }
        let _ = writeln!(
            out,
            "{:<5} {:<7} {:>6} {:<13} {:>8} {:>8} {:>7} {:>6}  reason",
            "fire", "rule", "passes", "p (95 %)", "total_s", "agent_kg", "burning", "spec"
        );
        let median = |v: &Option<Spread>, digits: usize| match v {
            Some(s) => format!("{:.digits$}", s.median),
            None => "-".into(),
        };
        for r in &self.rungs {
            let p = match r.interval_95 {
                Some([lo, hi]) => format!("{:.2} {:.2}–{:.2}", r.pass_probability, lo, hi),
                None => format!("{:.2}", r.pass_probability),
            };
            let _ = writeln!(
                out,
                "{:<5} {:<7} {:>6} {:<13} {:>8} {:>8} {:>7} {:>6}  {}",
                r.fire,
                r.rule.name(),
                format!("{}/{}", r.passes, r.trials),
                p,
                median(&r.total_s, 3),
                median(&r.agent_used_kg, 2),
                median(&r.burning_cells, 0),
                format!("{}/{}", r.within_spec, r.trials),
                r.reason
            );
        }
        let _ = writeln!(out, "rating: {}", self.rating);
        let rule = if d.trials >= 3 {
            "two of the first three trials of each rung put out (the standard's rule)"
        } else {
            "every trial put out: fewer than three trials, not the standard's two-of-three rule"
        };
        let _ = writeln!(out, "  by {rule}");
        let _ = writeln!(
            out,
            "  spec: trials within the discharge and every rated limit (the paper's claim; not what a rung is counted by)"
        );
        let _ = writeln!(
            out,
            "point estimate: {} (the largest fire passed in at least 90 % of its trials)",
            self.point_estimate
        );
        if d.trials < INTERVAL_FROM_TRIALS {
            let _ = writeln!(
                out,
                "  pass probabilities from {} trial(s): intervals from {INTERVAL_FROM_TRIALS} trials (--trials)",
                d.trials
            );
        }
        for c in &self.classes {
            if c.highest_passed.is_none() {
                let _ = writeln!(out, "class {}: no rung stands", c.class);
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
    /// Values set in every rung's scenario besides its fire (`firetwin calibrate`'s powder).
    pub extra: Vec<(Vec<String>, toml_edit::Value)>,
}

impl Rate {
    /// Reads and checks the user's scenario: what `firetwin run` refuses in it whatever the
    /// fire (a parse error, an unknown field, a value out of range, a broken URDF) is an
    /// error here, before anything runs; the message is `run`'s for the scenario as it is.
    /// What depends on the fire (the planner, the top spray's reach) is left to the rungs.
    /// Each rung is tried `trials` times, varying every source of `[variation]` when
    /// `vary_all`.
    pub fn new(
        scenario: &Path,
        rungs: Vec<Rung>,
        plant: PlantKind,
        trials: usize,
        vary_all: bool,
    ) -> Result<Self, RateError> {
        let base = Base::load(scenario, plant)?;
        let prepared = Mission::prepare(scenario);
        let mut powder = None;
        match prepared {
            Err(e) => {
                if refused_whatever_the_fire(scenario, &rungs)? {
                    return Err(e.into());
                }
            }
            Ok(m) => {
                let ex = &m.scenario.extinguisher;
                powder = m.powder.as_ref().map(|p| {
                    let per_class: Vec<String> = classes_of(&rungs)
                        .into_iter()
                        .map(|class| {
                            format!(
                                "{class}: {}",
                                p.powder.standing(
                                    class,
                                    ex.charge_kg.get(),
                                    ex.discharge_time_s.get()
                                )
                            )
                        })
                        .collect();
                    format!("{} ({}); {}", p.powder.name, p.source, per_class.join("; "))
                });
            }
        }
        let classes = classes_of(&rungs);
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
            trials,
            seed: base.scenario.seed,
            vary_all,
            powder,
        };
        Ok(Self {
            base,
            rungs,
            definition,
            extra: Vec::new(),
        })
    }

    /// The missions the ladder runs (rungs × trials).
    pub fn missions(&self) -> usize {
        self.rungs.len() * self.definition.trials
    }

    /// Runs every trial of every rung on `jobs` threads; the rows come in ladder order, a
    /// rung's trials together.
    pub fn run(
        &self,
        jobs: usize,
        progress: &indicatif::ProgressBar,
    ) -> Result<RateFile, RateError> {
        let class_key: Vec<String> = vec!["fire".into(), "class".into()];
        let rating_key: Vec<String> = vec!["fire".into(), "rating".into()];
        let d = &self.definition;
        let items: Vec<(Rung, usize)> = self
            .rungs
            .iter()
            .flat_map(|&rung| (0..d.trials).map(move |i| (rung, i)))
            .collect();
        let rows = self
            .base
            .run_each(&items, jobs, progress, |&(rung, i), dir| {
                let fire = [
                    (
                        class_key.as_slice(),
                        toml_edit::Value::from(rung.class.to_string()),
                    ),
                    (
                        rating_key.as_slice(),
                        toml_edit::Value::from(i64::from(rung.rating)),
                    ),
                ];
                let mut values: Vec<(&[String], toml_edit::Value)> = fire.to_vec();
                values.extend(self.extra.iter().map(|(k, v)| (k.as_slice(), v.clone())));
                let (seed, run) = run_trial(&self.base, dir, &values, i, d.vary_all)?;
                Ok(match run {
                    Ok(report) => RungRow::ran(rung, i + 1, seed, &report),
                    Err(reason) => RungRow::refused(rung, i + 1, seed, reason),
                })
            })?;
        Ok(RateFile::new(self.definition.clone(), rows))
    }
}

/// The fire classes of `rungs`, in the order they first appear.
fn classes_of(rungs: &[Rung]) -> Vec<FireClass> {
    let mut classes: Vec<FireClass> = Vec::new();
    for r in rungs {
        if !classes.contains(&r.class) {
            classes.push(r.class);
        }
    }
    classes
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
