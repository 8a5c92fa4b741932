//! `firetwin check --bless`: the regression values (and a changed verdict) rewritten from this
//! run, in place, with toml_edit so that comments, layout, the tolerance rules (`rel`, `abs`,
//! `better`) and the `[spec]` limits stay as the user wrote them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{fmt_num, plant_name, CheckError, CheckRun, FigureCheck, Got, Ran, Status};

/// A value as the file keeps it: six significant digits (far inside any tolerance).
pub fn rounded(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

fn set_keeping_decor(item: &mut toml_edit::Item, new: toml_edit::Value) {
    match item.as_value_mut() {
        Some(old) => {
            let decor = old.decor().clone();
            *old = new;
            *old.decor_mut() = decor;
        }
        None => *item = toml_edit::Item::Value(new),
    }
}

/// Rewrites the expect files of `run` and says what changed, one line per change. Nothing is
/// written for a file whose values all stay.
pub fn bless(run: &CheckRun) -> Result<Vec<String>, CheckError> {
    let mut by_file: BTreeMap<&PathBuf, Vec<&super::Case>> = BTreeMap::new();
    for case in &run.cases {
        by_file.entry(&case.expect_file).or_default().push(case);
    }
    let mut changes = Vec::new();
    for (file, cases) in by_file {
        let text = std::fs::read_to_string(file).map_err(|source| CheckError::Write {
            file: file.clone(),
            source,
        })?;
        let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| CheckError::Path {
            path: file.clone(),
            problem: format!("{e}"),
        })?;
        let before = changes.len();
        for case in cases {
            let plant = plant_name(case.plant);
            let verdict_row = &case.rows[0];
            if verdict_row.status != Status::Ok {
                match &case.ran {
                    Ran::Report {
                        verdict, reason, ..
                    } => {
                        set_keeping_decor(&mut doc[plant]["verdict"], verdict.as_str().into());
                        set_keeping_decor(&mut doc[plant]["reason"], reason.as_str().into());
                        changes.push(format!(
                            "{} [{plant}] verdict: {} → {verdict} ({reason})",
                            file.display(),
                            verdict_row.expected
                        ));
                    }
                    Ran::Refused(message) => changes.push(format!(
                        "{} [{plant}] verdict: {} → refused ({message}): not blessed (a refused \
                         scenario has no figures; edit the file)",
                        file.display(),
                        verdict_row.expected
                    )),
                }
            }
            for row in &case.rows {
                let Some((figure, Got::Number(got))) = &row.source else {
                    continue;
                };
                let FigureCheck::Regression { value, .. } = figure.check else {
                    continue;
                };
                let new = rounded(*got);
                if new == value {
                    continue;
                }
                set_keeping_decor(
                    &mut doc[plant]["regression"][figure.key.as_str()]["value"],
                    new.into(),
                );
                let change = if value != 0.0 {
                    format!(" ({:+.2} %)", 100.0 * (new - value) / value.abs())
                } else {
                    String::new()
                };
                // Every value that moved is rewritten; the ones that had left their band say so.
                let was = match row.status {
                    Status::Ok => "",
                    Status::Regressed => ", was REGRESSED",
                    Status::Improved => ", was IMPROVED",
                };
                changes.push(format!(
                    "{} [{plant}] {}: {} → {}{change}{was}",
                    file.display(),
                    figure.key,
                    fmt_num(value),
                    fmt_num(new)
                ));
            }
        }
        if changes.len() > before {
            write_atomically(file, &doc.to_string())?;
        }
    }
    Ok(changes)
}

/// Writes next to the target and renames, so that a failure leaves the old file whole (see
/// [`crate::interrupt::write_atomically`]).
pub fn write_atomically(file: &Path, text: &str) -> Result<(), CheckError> {
    crate::interrupt::write_atomically(file, text).map_err(|source| CheckError::Write {
        file: file.to_path_buf(),
        source,
    })
}
