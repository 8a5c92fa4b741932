//! A rating ladder as charts (`firetwin rate … --rrd FILE`): each rung's figures against
//! its rating, one series per fire class, so that the viewer shows, say, the total time over
//! the rating of the class A cribs beside the discharge time.
//!
//! The timeline is `rating` (a sequence: the rung's rating, 5 … 144 for A, 8 … 377 for B).
//! Each chart is an entity `rate/CHART` with one child per class (`rate/time_s/A`), whose
//! series are named with the class (`total (A)`). A refused rung has no figures (gaps) and
//! the verdict −1.

use std::path::Path;

use super::chart::{grid, log_figures, style_series, ChartFile};
use super::RecordError;
use crate::rate::{Definition, RateFile, RungRow, RungVerdict};

/// The timeline the rungs are logged on.
pub const TIMELINE: &str = "rating";

/// A chart's series: its legend name and how to read it from a rung's row.
type Figure = (&'static str, fn(&RungRow) -> Option<f64>);

/// One chart: entity name, title (with units) and its series.
struct Chart {
    name: &'static str,
    title: &'static str,
    series: &'static [Figure],
}

fn verdict(row: &RungRow) -> Option<f64> {
    Some(match row.verdict {
        RungVerdict::Pass => 1.0,
        RungVerdict::Fail => 0.0,
        RungVerdict::Refused => -1.0,
    })
}

const CHARTS: &[Chart] = &[
    Chart {
        name: "time_s",
        title: "Mission times (s)",
        series: &[
            ("total (K1 → End)", |r| r.total_s),
            ("Stage I", |r| r.stage1_s),
            ("discharge", |r| r.discharge_s),
        ],
    },
    Chart {
        name: "agent_kg",
        title: "Agent used (kg)",
        series: &[("agent used", |r| r.agent_used_kg)],
    },
    Chart {
        name: "burning_cells",
        title: "Cells still burning at the end (count)",
        series: &[("burning cells", |r| r.burning_cells.map(|c| c as f64))],
    },
    Chart {
        name: "verdict",
        title: "Verdict (pass 1, fail 0, refused −1)",
        series: &[("verdict", verdict)],
    },
];

/// Opens the ladder's chart file before the rungs run (see [`ChartFile`]).
pub fn create(file: &Path, rate: &Definition) -> Result<ChartFile, RecordError> {
    ChartFile::create(file, "firetwin_rate", format!("rate {}", rate.inputs_fnv1a))
}

/// Writes the ladder's charts into `chart` and puts the file in place.
pub fn write(chart: ChartFile, result: &RateFile) -> Result<(), RecordError> {
    chart.finish(|rec| log(rec, result))
}

fn log(rec: &rerun::RecordingStream, result: &RateFile) -> Result<(), RecordError> {
    let timeline =
        rerun::TimelineName::try_new(TIMELINE).map_err(|e| super::chart::err("rate chart", e))?;
    for row in &result.rows {
        rec.set_time_sequence(timeline, i64::from(row.rating));
        for chart in CHARTS {
            let figures: Vec<Option<f64>> = chart.series.iter().map(|(_, f)| f(row)).collect();
            log_figures(rec, &format!("rate/{}/{}", chart.name, row.class), &figures)?;
        }
    }
    rec.reset_time();
    for (g, class) in result.rate.classes.iter().enumerate() {
        for chart in CHARTS {
            let names: Vec<String> = chart
                .series
                .iter()
                .map(|(n, _)| format!("{n} ({class})"))
                .collect();
            let slots: Vec<usize> = (0..chart.series.len()).collect();
            style_series(
                rec,
                &format!("rate/{}/{class}", chart.name),
                &names,
                &slots,
                g,
            )?;
        }
    }
    let views = CHARTS.iter().map(|c| {
        (
            format!("{} over {TIMELINE}", c.title),
            format!("rate/{}", c.name),
        )
    });
    grid(rec, views, TIMELINE)
}
