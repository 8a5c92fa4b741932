//! `NAME.expect.toml`: what `firetwin check` compares a scenario's report with.
//!
//! ```toml
//! [physics]                       # one table per plant the scenario is checked on
//! verdict = "pass"                # "pass", "fail" or "refused" (exit 2 before running)
//! reason = "fire out"             # must be contained in the report's reason (or the error)
//!
//! [physics.regression]            # today's values: a regression check, not a validation
//! "timing_s.stage1" = { value = 11.8263, rel = 0.005, abs = 0.005 }
//!
//! [physics.spec]                  # specification limits (the paper's figures, the discharge)
//! "timing_s.total" = { max = 15.1, source = "the 15 s discharge" }
//! ```
//!
//! A regression band is `value ± max(rel·|value|, abs)`: relative, with an absolute floor.
//! `--bless` rewrites `value` only; `rel`, `abs`, `better` and the `[spec]` limits are the
//! user's and are kept. Figures are report keys by dotted path (`arm_tracking.mean_abs_mm.x`).

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::mission::physics::PlantKind;

/// A bad expect file, named with its line.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}:{line}: {message}", file.display())]
pub struct ExpectError {
    pub file: PathBuf,
    pub line: usize,
    pub message: String,
}

/// The line (1-based) of byte `offset` in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// Which side of a band is the good one: the table's IMPROVED is outside on that side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Better {
    /// Smaller is better: errors, times, burning cells, agent lost, torques, sideslip.
    Lower,
    /// Larger is better: agent on the fire, agent left.
    Higher,
    /// No good side: outside either way is REGRESSED.
    Neither,
}

impl Better {
    /// The good side of a report figure when the file does not say (`better = …`).
    pub fn for_figure(key: &str) -> Better {
        const HIGHER: [&str; 2] = ["agent.on_fire_kg", "agent.remaining_kg"];
        const LOWER_PREFIXES: [&str; 5] = [
            "timing_s.",
            "chassis_tracking.",
            "arm_tracking.",
            "torque.peak_nm",
            "agent.lost",
        ];
        const LOWER: [&str; 5] = [
            "flames.burning_cells",
            "flames.remaining",
            "agent.used_kg",
            "agent.decayed_kg",
            "flames.unreachable_stage2",
        ];
        if HIGHER.contains(&key) {
            Better::Higher
        } else if LOWER.contains(&key) || LOWER_PREFIXES.iter().any(|p| key.starts_with(p)) {
            Better::Lower
        } else {
            Better::Neither
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExpectedVerdict {
    Pass,
    Fail,
    Refused,
}

impl ExpectedVerdict {
    pub fn as_str(self) -> &'static str {
        match self {
            ExpectedVerdict::Pass => "pass",
            ExpectedVerdict::Fail => "fail",
            ExpectedVerdict::Refused => "refused",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum FigureCheck {
    /// Today's value ± max(rel·|value|, abs).
    Regression {
        value: f64,
        rel: f64,
        abs: f64,
        better: Better,
    },
    /// A specification limit; `source` says whose.
    Spec {
        min: Option<f64>,
        max: Option<f64>,
        source: String,
    },
}

impl FigureCheck {
    /// The band [lo, hi] the figure must lie in.
    pub fn band(&self) -> (f64, f64) {
        match self {
            FigureCheck::Regression {
                value, rel, abs, ..
            } => {
                let tol = (rel * value.abs()).max(*abs);
                (value - tol, value + tol)
            }
            FigureCheck::Spec { min, max, .. } => (
                min.unwrap_or(f64::NEG_INFINITY),
                max.unwrap_or(f64::INFINITY),
            ),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The report key, by dotted path.
    pub key: String,
    /// Where the figure is in the expect file.
    pub line: usize,
    pub check: FigureCheck,
}

/// One plant's expectations.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantExpect {
    pub plant: PlantKind,
    pub verdict: ExpectedVerdict,
    pub reason: String,
    pub figures: Vec<Figure>,
}

/// A parsed expect file and the scenario it belongs to.
#[derive(Debug, Clone)]
pub struct ExpectFile {
    pub path: PathBuf,
    pub scenario: PathBuf,
    pub plants: Vec<PlantExpect>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    model: Option<RawPlant>,
    physics: Option<RawPlant>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlant {
    verdict: Spanned<String>,
    reason: String,
    #[serde(default)]
    regression: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    spec: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegression {
    value: f64,
    rel: f64,
    abs: f64,
    better: Option<Better>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    min: Option<f64>,
    max: Option<f64>,
    source: String,
}

/// `scenarios/NAME.expect.toml` for `scenarios/NAME.toml`.
pub fn expect_path(scenario: &Path) -> PathBuf {
    scenario.with_extension("expect.toml")
}

/// `scenarios/NAME.toml` for `scenarios/NAME.expect.toml`, if the name says so.
pub fn scenario_of(expect: &Path) -> Option<PathBuf> {
    let name = expect.file_name()?.to_str()?;
    let stem = name.strip_suffix(".expect.toml")?;
    Some(expect.with_file_name(format!("{stem}.toml")))
}

impl ExpectFile {
    /// Reads and checks `path`, the expect file of `scenario`.
    pub fn load(path: &Path, scenario: &Path) -> Result<Self, ExpectError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExpectError {
            file: path.to_path_buf(),
            line: 0,
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(path, scenario, &text)
    }

    pub fn parse(path: &Path, scenario: &Path, text: &str) -> Result<Self, ExpectError> {
        let err = |span: Option<Range<usize>>, message: String| ExpectError {
            file: path.to_path_buf(),
            line: span.map_or(1, |s| line_of(text, s.start)),
            message,
        };
        let raw: RawFile =
            toml::from_str(text).map_err(|e| err(e.span(), e.message().trim().to_string()))?;
        let mut plants = Vec::new();
        for (kind, raw) in [
            (PlantKind::Model, raw.model),
            (PlantKind::Physics, raw.physics),
        ] {
            let Some(raw) = raw else { continue };
            let verdict = match raw.verdict.get_ref().as_str() {
                "pass" => ExpectedVerdict::Pass,
                "fail" => ExpectedVerdict::Fail,
                "refused" => ExpectedVerdict::Refused,
                other => {
                    return Err(err(
                        Some(raw.verdict.span()),
                        format!("verdict '{other}': expected \"pass\", \"fail\" or \"refused\""),
                    ))
                }
            };
            let mut figures = Vec::new();
            for (key, band) in &raw.regression {
                let line = line_of(text, key.span().start);
                let bad = |what: &str| err(Some(band.span()), format!("{}: {what}", key.get_ref()));
                if band.get_ref().is_array() {
                    return Err(bad(
                        "a [min, max] pair is no regression band: write today's value and its \
                         tolerance, { value = …, rel = …, abs = … } (a limit goes in [PLANT.spec])",
                    ));
                }
                let b: RawRegression = band.get_ref().clone().try_into().map_err(|e| {
                    bad(&format!(
                        "{}: a regression band is {{ value = …, rel = …, abs = … }} \
                         (optional better = \"lower\", \"higher\" or \"neither\")",
                        e.message().trim()
                    ))
                })?;
                if !b.value.is_finite() {
                    return Err(bad("value must be a finite number"));
                }
                if !(b.rel >= 0.0 && b.rel.is_finite() && b.abs >= 0.0 && b.abs.is_finite()) {
                    return Err(bad("rel and abs must be finite and not negative"));
                }
                figures.push(Figure {
                    key: key.get_ref().clone(),
                    line,
                    check: FigureCheck::Regression {
                        value: b.value,
                        rel: b.rel,
                        abs: b.abs,
                        better: b
                            .better
                            .unwrap_or_else(|| Better::for_figure(key.get_ref())),
                    },
                });
            }
            for (key, limit) in &raw.spec {
                let line = line_of(text, key.span().start);
                let bad =
                    |what: &str| err(Some(limit.span()), format!("{}: {what}", key.get_ref()));
                let s: RawSpec = limit.get_ref().clone().try_into().map_err(|e| {
                    bad(&format!(
                        "{}: a specification limit is {{ min = …, max = …, source = \"…\" }}",
                        e.message().trim()
                    ))
                })?;
                if s.min.is_none() && s.max.is_none() {
                    return Err(bad("a spec limit needs min, max or both"));
                }
                if s.min.is_some_and(|v| !v.is_finite()) || s.max.is_some_and(|v| !v.is_finite()) {
                    return Err(bad("min and max must be finite numbers"));
                }
                if let (Some(lo), Some(hi)) = (s.min, s.max) {
                    if lo > hi {
                        return Err(bad(&format!("min {lo} is above max {hi}")));
                    }
                }
                figures.push(Figure {
                    key: key.get_ref().clone(),
                    line,
                    check: FigureCheck::Spec {
                        min: s.min,
                        max: s.max,
                        source: s.source.clone(),
                    },
                });
            }
            figures.sort_by_key(|f| f.line);
            if verdict == ExpectedVerdict::Refused {
                if let Some(f) = figures.first() {
                    return Err(ExpectError {
                        file: path.to_path_buf(),
                        line: f.line,
                        message: format!(
                            "{}: a refused scenario has no report, so no figures",
                            f.key
                        ),
                    });
                }
            }
            plants.push(PlantExpect {
                plant: kind,
                verdict,
                reason: raw.reason,
                figures,
            });
        }
        if plants.is_empty() {
            return Err(err(
                None,
                "names no plant: expected a [model] or [physics] table".into(),
            ));
        }
        Ok(ExpectFile {
            path: path.to_path_buf(),
            scenario: scenario.to_path_buf(),
            plants,
        })
    }
}
