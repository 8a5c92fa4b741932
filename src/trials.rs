//! Trials: one scenario run N times, each trial with its own seed and every source of the
//! scenario's [`variation`](crate::scenario::variation) drawn from it (`firetwin run
//! --trials N`), and the statistics a test engineer reads of them: passes / N, the pass
//! probability with its 95 % Wilson interval, and the spread of the main figures.
//!
//! A trial is a plain run of the scenario with `seed` set to the trial's seed and
//! `[variation] vary = ["all"]`: the report lists both, and `firetwin run` on that scenario
//! gives the same report. Trials run through the sweep's machinery ([`crate::sweep::Base`]):
//! the same variant files and checks as `firetwin run`, in parallel, the rows in trial order
//! whatever the number of jobs.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::mission::physics::PlantKind;
use crate::report::{Report, Verdict};
use crate::sweep::{Base, Outcome, SweepError};

/// The two-sided 95 % quantile of the standard normal.
const Z95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval of a pass probability after `passes` of `n` trials
/// (Wilson 1927; it stays inside [0, 1] and is not degenerate at 0 or n passes, unlike the
/// normal approximation). `None` for no trials.
pub fn wilson_interval(passes: usize, n: usize) -> Option<[f64; 2]> {
    if n == 0 {
        return None;
    }
    let (k, n) = (passes as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    Some([(centre - half).max(0.0), (centre + half).min(1.0)])
}

/// The seed of trial `trial` (0-based) of a scenario whose seed is `seed`: the first trial is
/// the scenario's own seed (so that one trial with nothing varied is the plain run), the
/// others SplitMix64 of the pair, kept to 31 bits so that they read (and are written into a
/// scenario) as plain integers.
pub fn trial_seed(seed: u64, trial: usize) -> u64 {
    if trial == 0 {
        return seed;
    }
    let mut z = seed
        .wrapping_mul(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(trial as u64 + 1);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) >> 33
}

/// What trials varied, as the summaries say it.
pub fn vary_text(vary_all: bool) -> &'static str {
    if vary_all {
        "every source of [variation] varied"
    } else {
        "only the scenario's own [variation] vary"
    }
}

/// The scenario edits that make a trial: its seed and, unless `vary_all` is false (the
/// scenario's own `[variation] vary` then stands), every source varied.
pub fn trial_edits(seed: u64, vary_all: bool) -> Vec<(Vec<String>, toml_edit::Value)> {
    let mut edits = vec![(
        vec!["seed".to_string()],
        toml_edit::Value::from(seed as i64),
    )];
    if vary_all {
        let all: toml_edit::Array = ["all"].into_iter().collect();
        edits.push((
            vec!["variation".to_string(), "vary".to_string()],
            toml_edit::Value::Array(all),
        ));
    }
    edits
}

/// Trial `trial` (0-based) of the scenario of `base` with `values` set as well (a rung's fire):
/// its seed, and its report or why the mission refused it (the reason without the user's
/// scenario name in front: every trial names the same file).
pub fn run_trial(
    base: &Base,
    dir: &Path,
    values: &[(&[String], toml_edit::Value)],
    trial: usize,
    vary_all: bool,
) -> Result<(u64, Result<Box<Report>, String>), SweepError> {
    let seed = trial_seed(base.scenario.seed, trial);
    let edits = trial_edits(seed, vary_all);
    let mut all = values.to_vec();
    all.extend(edits.iter().map(|(k, v)| (k.as_slice(), v.clone())));
    let prefix = format!("{}: ", base.scenario_name);
    Ok((
        seed,
        match base.run_variant(dir, base.urdf(), &all)? {
            Outcome::Refused { reason, .. } => Err(reason
                .strip_prefix(&prefix)
                .map(str::to_string)
                .unwrap_or(reason)),
            Outcome::Ran { report, .. } => Ok(report),
        },
    ))
}

/// One trial's result: its seed, verdict and main figures (absent for a refused trial).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRow {
    /// 1-based.
    pub trial: usize,
    pub seed: u64,
    /// "pass", "fail" or "refused" (the mission's checks refused what this trial drew).
    pub verdict: String,
    pub reason: String,
    #[serde(flatten)]
    pub figures: BTreeMap<String, f64>,
}

/// A figure of a trial row: its name and how it is read from the report.
pub type Figure = (&'static str, fn(&Report) -> f64);

/// The figures a trial row holds.
pub const FIGURES: [Figure; 8] = [
    ("total_s", |r| r.timing_s.total),
    ("stage1_s", |r| r.timing_s.stage1.unwrap_or(f64::NAN)),
    ("agent_on_fire_kg", |r| r.agent.on_fire_kg),
    ("agent_used_kg", |r| r.agent.used_kg),
    ("burning_cells", |r| r.flames.burning_cells as f64),
    ("max_e1_mm", |r| r.chassis_tracking.max_e1_mm),
    ("max_e2_mm", |r| r.chassis_tracking.max_e2_mm),
    ("max_e3_deg", |r| r.chassis_tracking.max_e3_deg),
];

impl TrialRow {
    pub fn ran(trial: usize, seed: u64, report: &Report) -> Self {
        Self {
            trial,
            seed,
            verdict: match report.verdict {
                Verdict::Pass => "pass",
                Verdict::Fail => "fail",
            }
            .into(),
            reason: report.reason.clone(),
            figures: FIGURES
                .iter()
                .map(|(name, get)| (name.to_string(), get(report)))
                .filter(|(_, v)| v.is_finite())
                .collect(),
        }
    }

    pub fn refused(trial: usize, seed: u64, reason: String) -> Self {
        Self {
            trial,
            seed,
            verdict: "refused".into(),
            reason,
            figures: BTreeMap::new(),
        }
    }

    pub fn passed(&self) -> bool {
        self.verdict == "pass"
    }
}

/// Smallest, median and largest of a figure over the trials that have it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Some(Self {
            min: v[0],
            median,
            max: v[n - 1],
        })
    }
}

/// What was tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    pub firetwin: String,
    pub scenario: String,
    /// FNV-1a (64 bit) of the scenario's, the URDF's and the slip model's bytes.
    pub inputs_fnv1a: String,
    pub plant: PlantKind,
    /// The scenario's own seed, from which each trial's is derived ([`trial_seed`]).
    pub seed: u64,
    pub trials: usize,
    /// Whether every source of `[variation]` was varied (else only the scenario's `vary`).
    pub vary_all: bool,
}

/// The trials' result; nothing here depends on the wall clock or the number of jobs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialsFile {
    pub trials: Definition,
    pub passes: usize,
    pub pass_probability: f64,
    /// 95 % Wilson interval of the pass probability.
    pub interval_95: [f64; 2],
    /// Each figure's spread over the trials that ran.
    pub spread: BTreeMap<String, Spread>,
    pub rows: Vec<TrialRow>,
}

impl TrialsFile {
    pub fn new(trials: Definition, rows: Vec<TrialRow>) -> Self {
        let n = rows.len();
        let passes = rows.iter().filter(|r| r.passed()).count();
        let spread = FIGURES
            .iter()
            .filter_map(|(name, _)| {
                let values: Vec<f64> = rows
                    .iter()
                    .filter_map(|r| r.figures.get(*name).copied())
                    .collect();
                Spread::of(&values).map(|s| (name.to_string(), s))
            })
            .collect();
        Self {
            trials,
            passes,
            pass_probability: passes as f64 / n.max(1) as f64,
            interval_95: wilson_interval(passes, n).unwrap_or([0.0, 1.0]),
            spread,
            rows,
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("trials serialize");
        s.push('\n');
        s
    }

    /// The summary as a person reads it.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let d = &self.trials;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "firetwin run --trials {}: {} on the {} plant, seeds from {} ({})",
            d.trials,
            d.scenario,
            d.plant.label(),
            d.seed,
            vary_text(d.vary_all)
        );
        let [lo, hi] = self.interval_95;
        let _ = writeln!(
            out,
            "passes: {} / {}, pass probability {:.2} (95 % Wilson interval {:.2}–{:.2})",
            self.passes,
            self.rows.len(),
            self.pass_probability,
            lo,
            hi
        );
        let _ = writeln!(
            out,
            "{:<18} {:>10} {:>10} {:>10}",
            "figure", "min", "median", "max"
        );
        for (name, s) in &self.spread {
            let _ = writeln!(
                out,
                "{:<18} {:>10.3} {:>10.3} {:>10.3}",
                name, s.min, s.median, s.max
            );
        }
        let failed: Vec<&TrialRow> = self.rows.iter().filter(|r| !r.passed()).collect();
        for r in failed.iter().take(10) {
            let _ = writeln!(
                out,
                "trial {} (seed {}): {}: {}",
                r.trial, r.seed, r.verdict, r.reason
            );
        }
        if failed.len() > 10 {
            let _ = writeln!(out, "… and {} more not passed", failed.len() - 10);
        }
        out
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TrialsError {
    #[error(transparent)]
    Mission(#[from] crate::mission::MissionError),
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// Checked trials of one scenario, ready to run.
pub struct Trials {
    base: Base,
    pub definition: Definition,
}

impl Trials {
    /// Reads and checks the scenario as `firetwin run` does (a refusal is an error here,
    /// before any trial runs).
    pub fn new(
        scenario: &Path,
        trials: usize,
        plant: PlantKind,
        vary_all: bool,
    ) -> Result<Self, TrialsError> {
        crate::mission::Mission::prepare(scenario)?;
        let base = Base::load(scenario, plant)?;
        let definition = Definition {
            firetwin: env!("CARGO_PKG_VERSION").to_string(),
            scenario: base.scenario_name.clone(),
            inputs_fnv1a: base.inputs_fnv1a.clone(),
            plant,
            seed: base.scenario.seed,
            trials,
            vary_all,
        };
        Ok(Self { base, definition })
    }

    /// Runs every trial on `jobs` threads; the rows come in trial order.
    pub fn run(
        &self,
        jobs: usize,
        progress: &indicatif::ProgressBar,
    ) -> Result<TrialsFile, SweepError> {
        let d = &self.definition;
        let indices: Vec<usize> = (0..d.trials).collect();
        let rows = self.base.run_each(&indices, jobs, progress, |&i, dir| {
            let (seed, run) = run_trial(&self.base, dir, &[], i, d.vary_all)?;
            Ok(match run {
                Ok(report) => TrialRow::ran(i + 1, seed, &report),
                Err(reason) => TrialRow::refused(i + 1, seed, reason),
            })
        })?;
        Ok(TrialsFile::new(d.clone(), rows))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against values computed by hand from Wilson's formula (and tabulated in e.g. Newcombe
    /// 1998, Table I: 81/263 → 0.2553–0.3662).
    #[test]
    fn wilson_interval_matches_the_formula() {
        let [lo, hi] = wilson_interval(9, 10).unwrap();
        assert!(
            (lo - 0.5958).abs() < 1e-4 && (hi - 0.9821).abs() < 1e-4,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson_interval(81, 263).unwrap();
        assert!(
            (lo - 0.2553).abs() < 1e-4 && (hi - 0.3662).abs() < 1e-4,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson_interval(0, 5).unwrap();
        assert!(lo == 0.0 && (hi - 0.4345).abs() < 1e-4, "{lo} {hi}");
        assert!(wilson_interval(0, 0).is_none());
    }

    #[test]
    fn trial_seeds_differ_and_repeat() {
        let seeds: Vec<u64> = (0..100).map(|i| trial_seed(20, i)).collect();
        let mut unique = seeds.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 100);
        assert_eq!(seeds[3], trial_seed(20, 3));
        assert_ne!(trial_seed(3, 0), trial_seed(20, 0));
        assert!(seeds.iter().all(|&s| s < 1 << 31));
        assert_eq!(
            trial_seed(20, 0),
            20,
            "the first trial is the scenario's own seed"
        );
    }

    #[test]
    fn spread_takes_the_median_of_an_even_count() {
        let s = Spread::of(&[4.0, 1.0, 3.0, 2.0, f64::NAN]).unwrap();
        assert_eq!((s.min, s.median, s.max), (1.0, 2.5, 4.0));
        assert!(Spread::of(&[]).is_none());
    }
}
