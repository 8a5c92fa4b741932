//! Trials as charts (`firetwin run SCENARIO --trials N --rrd FILE`): the spread of the main
//! figures over the trials, and how many passed.
//!
//! The timeline is `trial` (a sequence, 1 … N). Each figure of [`crate::trials::FIGURES`] is
//! an entity `trials/FIGURE` with four series: the trial's value (points) and the spread's
//! minimum, median and maximum over all the trials (lines across every trial). A refused
//! trial has no figures (gaps). `trials/verdict` holds each trial's verdict (pass 1, fail 0,
//! refused −1), and `trials/pass_probability` the pass probability with its 95 % Wilson
//! interval over all the trials (lines across every trial).

use std::path::Path;

use super::chart::{grid, log_figures, style_series, ChartFile};
use super::RecordError;
use crate::trials::{Definition, TrialsFile, FIGURES};

/// The timeline the trials are logged on.
pub const TIMELINE: &str = "trial";

/// A figure's title (with units), by its name in [`FIGURES`].
fn title(name: &str) -> String {
    let (what, unit) = match name {
        "total_s" => ("Total time K1 → End", "s"),
        "stage1_s" => ("Stage I", "s"),
        "agent_on_fire_kg" => ("Agent on the fire", "kg"),
        "agent_used_kg" => ("Agent used", "kg"),
        "burning_cells" => ("Cells still burning at the end", "count"),
        "max_e1_mm" => ("Chassis max e1", "mm"),
        "max_e2_mm" => ("Chassis max e2", "mm"),
        "max_e3_deg" => ("Chassis max e3", "°"),
        other => (other, ""),
    };
    format!("{what} ({unit}) per trial, with min / median / max")
}

/// Opens the trials' chart file before the trials run (see [`ChartFile`]).
pub fn create(file: &Path, trials: &Definition) -> Result<ChartFile, RecordError> {
    ChartFile::create(
        file,
        "firetwin_trials",
        format!("trials {}", trials.inputs_fnv1a),
    )
}

/// Writes the trials' charts into `chart` and puts the file in place.
pub fn write(chart: ChartFile, result: &TrialsFile) -> Result<(), RecordError> {
    chart.finish(|rec| log(rec, result))
}

fn log(rec: &rerun::RecordingStream, result: &TrialsFile) -> Result<(), RecordError> {
    let timeline =
        rerun::TimelineName::try_new(TIMELINE).map_err(|e| super::chart::err("trials chart", e))?;
    let [lo, hi] = result.interval_95;
    for row in &result.rows {
        rec.set_time_sequence(timeline, row.trial as i64);
        for (name, _) in FIGURES.iter() {
            let spread = result.spread.get(*name);
            log_figures(
                rec,
                &format!("trials/{name}"),
                &[
                    row.figures.get(*name).copied(),
                    spread.map(|s| s.min),
                    spread.map(|s| s.median),
                    spread.map(|s| s.max),
                ],
            )?;
        }
        let verdict = match row.verdict.as_str() {
            "pass" => 1.0,
            "fail" => 0.0,
            _ => -1.0,
        };
        log_figures(rec, "trials/verdict", &[Some(verdict)])?;
        log_figures(
            rec,
            "trials/pass_probability",
            &[Some(result.pass_probability), Some(lo), Some(hi)],
        )?;
    }
    rec.reset_time();
    for (name, _) in FIGURES.iter() {
        style_series(
            rec,
            &format!("trials/{name}"),
            &[
                (*name).to_string(),
                "min".to_string(),
                "median".to_string(),
                "max".to_string(),
            ],
            &[0, 1, 2, 3],
            0,
        )?;
    }
    style_series(
        rec,
        "trials/verdict",
        &["verdict (pass 1, fail 0, refused −1)".to_string()],
        &[0],
        0,
    )?;
    style_series(
        rec,
        "trials/pass_probability",
        &[
            format!(
                "pass probability ({} of {})",
                result.passes,
                result.rows.len()
            ),
            "interval low".to_string(),
            "interval high".to_string(),
        ],
        &[0, 1, 2],
        0,
    )?;
    let mut views: Vec<(String, String)> = vec![
        (
            "Pass probability, with its 95 % Wilson interval".to_string(),
            "trials/pass_probability".to_string(),
        ),
        (
            "Verdict per trial (pass 1, fail 0, refused −1)".to_string(),
            "trials/verdict".to_string(),
        ),
    ];
    views.extend(
        FIGURES
            .iter()
            .map(|(name, _)| (title(name), format!("trials/{name}"))),
    );
    grid(rec, views, TIMELINE)
}
