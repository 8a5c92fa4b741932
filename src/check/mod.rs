//! Scenario regression (`firetwin check`): every scenario with a `NAME.expect.toml` is run on
//! each plant the file names, and its report compared with the expected verdict, the
//! regression bands (today's values ± a tolerance) and the specification limits.
//!
//! A figure outside its band is REGRESSED, or IMPROVED when it is outside on the figure's
//! good side ([`expect::Better`]); both count as outside (exit 1): an improvement is
//! accepted by `--bless`, not silently.

pub mod bless;
pub mod expect;
pub mod junit;
pub mod markdown;

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use crate::mission::physics::{MissionPlant, PlantKind};
use crate::mission::{Mission, Quiet};
use crate::report::Report;
pub use expect::{Better, ExpectError, ExpectFile, ExpectedVerdict, Figure, FigureCheck};

/// Bad input: exit 2.
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error(transparent)]
    Expect(#[from] ExpectError),
    #[error("{}: {problem}", path.display())]
    Path { path: PathBuf, problem: String },
    #[error("{0}")]
    Usage(String),
    #[error("cannot write {}: {source}", file.display())]
    Write {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// What to check: the expect files found, and the scenarios without one.
#[derive(Debug, Default)]
pub struct Selection {
    pub files: Vec<ExpectFile>,
    pub unchecked: Vec<PathBuf>,
}

impl Selection {
    /// Keeps only `plant`'s expectations; a file that names no expectation for it is not
    /// checked.
    pub fn only(&mut self, plant: PlantKind) {
        for f in &mut self.files {
            f.plants.retain(|p| p.plant == plant);
        }
        let (keep, drop): (Vec<_>, Vec<_>) = std::mem::take(&mut self.files)
            .into_iter()
            .partition(|f| !f.plants.is_empty());
        self.files = keep;
        self.unchecked.extend(drop.into_iter().map(|f| f.scenario));
        self.unchecked.sort();
    }
}

fn is_expect(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.ends_with(".expect.toml"))
}

fn is_toml(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "toml")
}

/// Finds the scenarios under `paths` (files: a scenario or an expect file; folders: every
/// `*.toml` in them) and reads their expect files. Every expect file is checked before
/// anything runs.
pub fn select(paths: &[PathBuf]) -> Result<Selection, CheckError> {
    let mut scenarios: Vec<PathBuf> = Vec::new();
    for path in paths {
        if path.is_dir() {
            let entries = std::fs::read_dir(path).map_err(|e| CheckError::Path {
                path: path.clone(),
                problem: e.to_string(),
            })?;
            let mut found: Vec<PathBuf> = Vec::new();
            for entry in entries {
                let entry = entry.map_err(|e| CheckError::Path {
                    path: path.clone(),
                    problem: format!("cannot read an entry of the folder: {e}"),
                })?;
                let p = entry.path();
                if is_toml(&p) && !p.is_file() {
                    // A dangling link or a folder named like a scenario: not silently skipped.
                    return Err(CheckError::Path {
                        path: p,
                        problem: "named like a scenario but not a readable file".into(),
                    });
                }
                if is_toml(&p) {
                    found.push(p);
                }
            }
            found.sort();
            for p in found {
                if is_expect(&p) {
                    let scenario = expect::scenario_of(&p).expect("an expect file's name");
                    if !scenario.exists() {
                        return Err(CheckError::Path {
                            path: p,
                            problem: format!("no scenario {} beside it", scenario.display()),
                        });
                    }
                } else {
                    scenarios.push(p);
                }
            }
        } else if path.is_file() && is_expect(path) {
            let scenario = expect::scenario_of(path).expect("an expect file's name");
            if !scenario.exists() {
                return Err(CheckError::Path {
                    path: path.clone(),
                    problem: format!("no scenario {} beside it", scenario.display()),
                });
            }
            scenarios.push(scenario);
        } else if path.is_file() && is_toml(path) {
            scenarios.push(path.clone());
        } else if path.exists() {
            return Err(CheckError::Path {
                path: path.clone(),
                problem: "not a scenario (.toml), an expect file or a folder".into(),
            });
        } else {
            return Err(CheckError::Path {
                path: path.clone(),
                problem: "no such file or folder".into(),
            });
        }
    }
    let mut seen = std::collections::HashSet::new();
    scenarios.retain(|s| seen.insert(s.clone()));
    let mut selection = Selection::default();
    for scenario in scenarios {
        let expect = expect::expect_path(&scenario);
        if expect.exists() {
            selection.files.push(ExpectFile::load(&expect, &scenario)?);
        } else {
            selection.unchecked.push(scenario);
        }
    }
    Ok(selection)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Regressed,
    Improved,
}

impl Status {
    pub fn label(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Regressed => "REGRESSED",
            Status::Improved => "IMPROVED",
        }
    }
}

/// What the run gave for a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum Got {
    Number(f64),
    /// Not a number in the report (unknown key, or null): bad input.
    Missing,
}

/// One row of the table.
#[derive(Debug, Clone)]
pub struct Row {
    /// `verdict`, or the figure's report key (with ` (spec)` for a specification limit).
    pub figure: String,
    pub expected: String,
    pub got: String,
    pub status: Status,
    /// The figure this row compares (none for the verdict).
    pub source: Option<(Figure, Got)>,
}

/// How a scenario ended on one plant.
#[derive(Debug, Clone)]
pub enum Ran {
    Report {
        verdict: String,
        reason: String,
        json: serde_json::Value,
    },
    Refused(String),
}

/// One scenario on one plant.
#[derive(Debug, Clone)]
pub struct Case {
    pub scenario: PathBuf,
    pub expect_file: PathBuf,
    pub plant: PlantKind,
    pub ran: Ran,
    /// The run's human summary, as `firetwin run` prints it (none when refused).
    pub summary: Option<String>,
    pub rows: Vec<Row>,
    pub wall_s: f64,
}

impl Case {
    pub fn outside(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.status != Status::Ok)
    }

    /// Figures that are not numbers in the report, named with the expect file's line.
    pub fn unknown_figures(&self) -> Vec<ExpectError> {
        self.rows
            .iter()
            .filter_map(|r| match &r.source {
                Some((f, Got::Missing)) => Some(ExpectError {
                    file: self.expect_file.clone(),
                    line: f.line,
                    message: format!(
                        "unknown figure '{}': not a number in the {} report",
                        f.key,
                        self.plant.label()
                    ),
                }),
                _ => None,
            })
            .collect()
    }
}

/// The value at a dotted path of the report.
pub fn lookup<'a>(json: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    path.split('.').try_fold(json, |v, key| match v {
        serde_json::Value::Array(items) => key.parse::<usize>().ok().and_then(|i| items.get(i)),
        _ => v.get(key),
    })
}

/// A number for the table: five significant digits, no exponent for the usual magnitudes.
pub fn fmt_num(v: f64) -> String {
    fmt_sig(v, 5)
}

/// `v` to `sig` significant digits (at most 8 decimals).
pub fn fmt_sig(v: f64, sig: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (sig - 1 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
    format!("{v:.digits$}")
}

/// Runs `scenario` on `plant`: the report as JSON, or the refusal's message.
pub fn run_scenario(scenario: &Path, plant: PlantKind) -> Ran {
    run_scenario_with_summary(scenario, plant).0
}

/// [`run_scenario`], and the report's human summary when it ran.
pub fn run_scenario_with_summary(scenario: &Path, plant: PlantKind) -> (Ran, Option<String>) {
    let started = Instant::now();
    let mission = match Mission::prepare(scenario) {
        Ok(m) => m,
        Err(e) => return (Ran::Refused(e.to_string()), None),
    };
    let mut built = match MissionPlant::build(&mission, plant) {
        Ok(p) => p,
        Err(e) => return (Ran::Refused(e.to_string()), None),
    };
    let outcome = built.run(&mission, &mut Quiet);
    let report = Report::new(
        &mission,
        &outcome,
        plant.label(),
        started.elapsed().as_secs_f64(),
    );
    let json = serde_json::to_value(&report).expect("the report serializes");
    let ran = Ran::Report {
        verdict: json["verdict"].as_str().unwrap_or_default().to_string(),
        reason: report.reason.clone(),
        json,
    };
    (ran, Some(report.summary()))
}

/// Compares one run with its expectations.
pub fn compare(expect: &expect::PlantExpect, ran: &Ran) -> Vec<Row> {
    let want = format!("{} ({})", expect.verdict.as_str(), expect.reason);
    let (got_verdict, got_reason) = match ran {
        Ran::Report {
            verdict, reason, ..
        } => (verdict.as_str(), reason.as_str()),
        Ran::Refused(message) => ("refused", message.as_str()),
    };
    let verdict_ok = got_verdict == expect.verdict.as_str() && got_reason.contains(&expect.reason);
    let verdict_status = if verdict_ok {
        Status::Ok
    } else if expect.verdict == ExpectedVerdict::Fail && got_verdict == "pass" {
        Status::Improved
    } else {
        Status::Regressed
    };
    let mut rows = vec![Row {
        figure: "verdict".into(),
        expected: want,
        // The whole reason only when it does not match: the table stays readable.
        got: if verdict_ok {
            got_verdict.to_string()
        } else {
            format!("{got_verdict} ({got_reason})")
        },
        status: verdict_status,
        source: None,
    }];
    let Ran::Report { json, .. } = ran else {
        return rows;
    };
    for figure in &expect.figures {
        let got = match lookup(json, &figure.key).and_then(|v| v.as_f64()) {
            Some(v) => Got::Number(v),
            None => Got::Missing,
        };
        let (lo, hi) = figure.check.band();
        let (label, expected, better) = match &figure.check {
            FigureCheck::Regression {
                value,
                rel,
                abs,
                better,
            } => (
                figure.key.clone(),
                format!(
                    "{} ± {}",
                    fmt_num(*value),
                    fmt_sig((rel * value.abs()).max(*abs), 2)
                ),
                *better,
            ),
            FigureCheck::Spec { min, max, source } => (
                format!("{} (spec)", figure.key),
                match (min, max) {
                    (Some(lo), Some(hi)) => format!("{lo} … {hi} ({source})"),
                    (Some(lo), None) => format!("≥ {lo} ({source})"),
                    (None, Some(hi)) => format!("≤ {hi} ({source})"),
                    (None, None) => unreachable!("checked when the file is read"),
                },
                // Beating a specification limit is no news; only failing it is.
                Better::Neither,
            ),
        };
        let (got_text, status) = match got {
            Got::Number(v) if v >= lo && v <= hi => (fmt_num(v), Status::Ok),
            Got::Number(v) => {
                let good = match better {
                    Better::Lower => v < lo,
                    Better::Higher => v > hi,
                    Better::Neither => false,
                };
                (
                    fmt_num(v),
                    if good {
                        Status::Improved
                    } else {
                        Status::Regressed
                    },
                )
            }
            Got::Missing => ("not in the report".into(), Status::Regressed),
        };
        rows.push(Row {
            figure: label,
            expected,
            got: got_text,
            status,
            source: Some((figure.clone(), got)),
        });
    }
    rows
}

/// The result of a check.
#[derive(Debug)]
pub struct CheckRun {
    pub cases: Vec<Case>,
    pub unchecked: Vec<PathBuf>,
}

impl CheckRun {
    pub fn all_inside(&self) -> bool {
        self.cases.iter().all(|c| c.outside().next().is_none())
    }

    /// Figures that are not numbers in the reports: bad input.
    pub fn unknown_figures(&self) -> Vec<ExpectError> {
        self.cases.iter().flat_map(Case::unknown_figures).collect()
    }

    /// The table: scenario, plant, figure, expected, got, ok / REGRESSED / IMPROVED.
    pub fn table(&self) -> String {
        let header = ["scenario", "plant", "figure", "expected", "got", ""];
        let mut lines: Vec<[String; 6]> = vec![header.map(String::from)];
        for case in &self.cases {
            for row in &case.rows {
                lines.push([
                    case.scenario.display().to_string(),
                    plant_name(case.plant).to_string(),
                    row.figure.clone(),
                    row.expected.clone(),
                    row.got.clone(),
                    row.status.label().to_string(),
                ]);
            }
        }
        let mut widths = [0usize; 6];
        for line in &lines {
            for (w, cell) in widths.iter_mut().zip(line) {
                *w = (*w).max(cell.chars().count());
            }
        }
        let mut out = String::new();
        for line in &lines {
            let mut text = String::new();
            for (i, (cell, w)) in line.iter().zip(widths).enumerate() {
                if i > 0 {
                    text.push_str("  ");
                }
                text.push_str(cell);
                if i + 1 < line.len() {
                    text.extend(std::iter::repeat_n(' ', w - cell.chars().count()));
                }
            }
            out.push_str(text.trim_end());
            out.push('\n');
        }
        out
    }

    /// The closing lines: counts, and the scenarios not checked.
    pub fn summary(&self) -> String {
        let rows: usize = self.cases.iter().map(|c| c.rows.len()).sum();
        let count = |s: Status| {
            self.cases
                .iter()
                .flat_map(|c| &c.rows)
                .filter(|r| r.status == s)
                .count()
        };
        let mut out = format!(
            "{} run(s), {rows} check(s): {} ok, {} REGRESSED, {} IMPROVED\n",
            self.cases.len(),
            count(Status::Ok),
            count(Status::Regressed),
            count(Status::Improved)
        );
        for s in &self.unchecked {
            let why = if expect::expect_path(s).exists() {
                "no expectation for this plant in its expect file".to_string()
            } else {
                format!("no {}", expect::expect_path(s).display())
            };
            out.push_str(&format!("{}: not checked ({why})\n", s.display()));
        }
        out
    }
}

/// The plant's name on the command line (`--plant`).
pub fn plant_name(plant: PlantKind) -> &'static str {
    match plant {
        PlantKind::Physics => "physics",
        PlantKind::Model => "model",
    }
}

/// Runs every scenario × plant of `selection` on `jobs` threads; cases in file order.
pub fn run(selection: Selection, jobs: usize) -> Result<CheckRun, CheckError> {
    let work: Vec<(&ExpectFile, &expect::PlantExpect)> = selection
        .files
        .iter()
        .flat_map(|f| f.plants.iter().map(move |p| (f, p)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CheckError::Usage(format!("--jobs {jobs}: {e}")))?;
    let cases = pool.install(|| {
        work.par_iter()
            .map(|(file, plant)| {
                let started = Instant::now();
                let (ran, summary) = run_scenario_with_summary(&file.scenario, plant.plant);
                let rows = compare(plant, &ran);
                Case {
                    scenario: file.scenario.clone(),
                    expect_file: file.path.clone(),
                    plant: plant.plant,
                    ran,
                    summary,
                    rows,
                    wall_s: started.elapsed().as_secs_f64(),
                }
            })
            .collect()
    });
    Ok(CheckRun {
        cases,
        unchecked: selection.unchecked,
    })
}
