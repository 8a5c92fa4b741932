//! A rating ladder as charts (`firetwin rate … --rrd FILE`): each rung's figures over its
//! trials against its rating, one series per fire class: the pass probability with its 95 %
//! interval (where there are enough trials), and the median total time beside the discharge
//! time, agent and cells still burning.
//!
//! The timeline is `rating` (a sequence: the rung's rating, 5 … 144 for A, 8 … 377 for B).
//! Each chart is an entity `rate/CHART` with one child per class (`rate/time_s/A`), whose
//! series are named with the class (`total (A)`). A refused rung has no figures (gaps) and
//! the verdict −1.

use std::path::Path;

use super::chart::{grid, log_figures, style_series, ChartFile};
use super::RecordError;
use crate::rate::{Definition, RateFile, RungSummary, RungVerdict};

/// The timeline the rungs are logged on.
pub const TIMELINE: &str = "rating";

/// A chart's series: its legend name and how to read it from a rung's summary.
type Figure = (&'static str, fn(&RungSummary) -> Option<f64>);

/// One chart: entity name, title (with units) and its series.
struct Chart {
    name: &'static str,
    title: &'static str,
    series: &'static [Figure],
}

fn verdict(row: &RungSummary) -> Option<f64> {
    Some(match row.rule {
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
            ("total (K1 → End), median", |r| {
                r.total_s.map(|s| s.median)
            }),
            ("total, slowest trial", |r| r.total_s.map(|s| s.max)),
            ("discharge", |r| r.discharge_s),
        ],
    },
    Chart {
        name: "agent_kg",
        title: "Agent used (kg)",
        series: &[("agent used, median", |r| r.agent_used_kg.map(|s| s.median))],
    },
    Chart {
        name: "burning_cells",
        title: "Cells still burning at the end (count)",
        series: &[("burning cells, median", |r| {
            r.burning_cells.map(|s| s.median)
        })],
    },
    Chart {
        name: "pass_probability",
        title: "Pass probability, with its 95 % Wilson interval",
        series: &[
            ("pass probability", |r| Some(r.pass_probability)),
            ("interval low", |r| r.interval_95.map(|[lo, _]| lo)),
            ("interval high", |r| r.interval_95.map(|[_, hi]| hi)),
        ],
    },
    Chart {
        name: "verdict",
        title: "Rung by the two-of-three rule (stands 1, falls 0, refused −1)",
        series: &[("rule", verdict)],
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
    for row in &result.rungs {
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
