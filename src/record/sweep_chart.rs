//! A sweep's results as charts (`firetwin sweep … --rrd FILE`): each variant's figures
//! against the swept axes, so that the viewer shows, say, r_max over `arm.a3` or the total
//! time over `chassis.speed_mps`.
//!
//! Rerun plots against a timeline, and a timeline counts in integers: each axis is a
//! sequence timeline of its values times a power of ten (`arm.a3 × 1000` for metres given
//! to the millimetre). With more than one axis, each combination of the other axes' values is
//! a series of its own (`sweep/total_s/chassis.speed_mps=0.8`).

use std::path::Path;

use super::chart::{err, grid, log_figures, part, style_series, ChartFile};
use super::RecordError;
use crate::sweep::table::{Definition, Results, RowVerdict, SweepFile};

/// A chart's series: its legend name and how to read it from a row's figures.
type Figure = (&'static str, fn(&Results) -> Option<f64>);

/// One chart: entity name, title (with units) and its series (name, value of a row).
struct Chart {
    name: &'static str,
    title: &'static str,
    series: &'static [Figure],
}

const CHARTS: &[Chart] = &[
    Chart {
        name: "time_s",
        title: "Mission times (s)",
        series: &[
            ("total (K1 → End)", |r| r.total_s),
            ("Stage I", |r| r.stage1_s),
            ("Stage II", |r| r.stage2_s),
        ],
    },
    Chart {
        name: "chassis_error",
        title: "Chassis max errors e1, e2 (mm)",
        series: &[("max e1", |r| r.max_e1_mm), ("max e2", |r| r.max_e2_mm)],
    },
    Chart {
        name: "heading_error_deg",
        title: "Chassis max heading error e3 (°)",
        series: &[("max e3", |r| r.max_e3_deg)],
    },
    Chart {
        name: "arm_error_mm",
        title: "Nozzle mean |error| x, y, z (mm)",
        series: &[
            ("mean x", |r| r.arm_mean_x_mm),
            ("mean y", |r| r.arm_mean_y_mm),
            ("mean z", |r| r.arm_mean_z_mm),
        ],
    },
    Chart {
        name: "torque_peak_nm",
        title: "Peak joint torques (N·m)",
        series: &[
            ("τ_a", |r| r.tau1_peak_nm),
            ("τ_b", |r| r.tau2_peak_nm),
            ("τ_d", |r| r.tau3_peak_nm),
            ("τ_g", |r| r.tau4_peak_nm),
        ],
    },
    Chart {
        name: "agent_kg",
        title: "Agent used (kg)",
        series: &[("agent used", |r| r.agent_used_kg)],
    },
    Chart {
        name: "flames_remaining",
        title: "Flames remaining (count)",
        series: &[("flames", |r| Some(r.flames_remaining as f64))],
    },
];

/// The power of ten that makes every value of an axis a whole number (at most 10⁶).
fn decimals(values: &[f64]) -> u32 {
    (0..=6)
        .find(|d| {
            let k = 10f64.powi(*d as i32);
            values
                .iter()
                .all(|v| ((v * k).round() - v * k).abs() <= 1e-6 * (v * k).abs().max(1.0))
        })
        .unwrap_or(6)
}

fn timeline_name(key: &str, d: u32) -> String {
    if d == 0 {
        key.to_string()
    } else {
        format!("{key} × {}", 10u64.pow(d))
    }
}

/// Opens the sweep's chart file before the sweep runs (see [`ChartFile`]).
pub fn create(file: &Path, sweep: &Definition) -> Result<ChartFile, RecordError> {
    ChartFile::create(
        file,
        "firetwin_sweep",
        format!("sweep {}", sweep.inputs_fnv1a),
    )
}

/// Writes the sweep's charts into `chart` and puts the file in place.
pub fn write(chart: ChartFile, result: &SweepFile) -> Result<(), RecordError> {
    chart.finish(|rec| log(rec, result))
}

fn log(rec: &rerun::RecordingStream, result: &SweepFile) -> Result<(), RecordError> {
    let axes = &result.sweep.axes;
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); axes.len()];
    for row in &result.rows {
        for (k, v) in row.values.iter().enumerate() {
            if let Some(column) = values.get_mut(k) {
                column.push(*v);
            }
        }
    }
    let scales: Vec<(String, f64)> = axes
        .iter()
        .zip(&values)
        .map(|(a, v)| {
            let d = decimals(v);
            (timeline_name(&a.key, d), 10f64.powi(d as i32))
        })
        .collect();
    // The series of one chart for a row: by the values of the axes other than `k`.
    let others = |row_values: &[f64], k: usize| -> String {
        axes.iter()
            .zip(row_values)
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, (a, v))| format!("{}_{v}", a.key))
            .collect::<Vec<_>>()
            .join("_")
    };
    let charts = |row: &crate::sweep::table::Row| {
        let mut out: Vec<(&'static str, Vec<Option<f64>>)> = CHARTS
            .iter()
            .map(|c| {
                let r = row.results.as_ref();
                (
                    c.name,
                    c.series
                        .iter()
                        .map(|(_, f)| r.and_then(f).filter(|v| v.is_finite()))
                        .collect(),
                )
            })
            .collect();
        out.push(("reach_m", vec![row.r_min_m, row.r_max_m]));
        out.push((
            "verdict",
            vec![Some(if row.verdict == RowVerdict::Pass {
                1.0
            } else {
                0.0
            })],
        ));
        out
    };
    // (entity, chart, group's place among its axis' groups, group label)
    let mut entities: Vec<(String, &'static str, usize, String)> = Vec::new();
    for (k, (timeline, scale)) in scales.iter().enumerate() {
        let mut groups: Vec<String> = Vec::new();
        for row in &result.rows {
            rec.reset_time();
            let Some(v) = row.values.get(k) else { continue };
            let name = rerun::TimelineName::try_new(timeline).map_err(|e| err("sweep chart", e))?;
            rec.set_time_sequence(name, (v * scale).round() as i64);
            let group = others(&row.values, k);
            let g = groups.iter().position(|x| *x == group).unwrap_or_else(|| {
                groups.push(group.clone());
                groups.len() - 1
            });
            let axis = part(&axes[k].key);
            for (name, figures) in charts(row) {
                let entity = if group.is_empty() {
                    format!("sweep/{axis}/{name}")
                } else {
                    format!("sweep/{axis}/{name}/{}", part(&group))
                };
                log_figures(rec, &entity, &figures)?;
                if !entities.iter().any(|(e, ..)| *e == entity) {
                    entities.push((entity, name, g, group.clone()));
                }
            }
        }
    }
    rec.reset_time();
    for (entity, name, g, group) in &entities {
        let (base, slots): (Vec<&str>, Vec<usize>) = match *name {
            "reach_m" => (vec!["r_min", "r_max"], vec![0, 1]),
            "verdict" => (vec!["pass (1) / fail (0)"], vec![1]),
            _ => {
                let chart = CHARTS.iter().find(|c| c.name == *name).expect("a chart");
                (
                    chart.series.iter().map(|(n, _)| *n).collect(),
                    (0..chart.series.len()).collect(),
                )
            }
        };
        let names: Vec<String> = base
            .iter()
            .map(|n| {
                if group.is_empty() {
                    n.to_string()
                } else {
                    format!("{n} ({group})")
                }
            })
            .collect();
        style_series(rec, entity, &names, &slots, *g)?;
    }
    // One grid of charts against the first axis; the timeline menu picks another.
    let (Some((first_timeline, _)), Some(first_axis)) = (scales.first(), axes.first()) else {
        return Ok(());
    };
    let first_axis = part(&first_axis.key);
    let title = |name: &str| -> String {
        match name {
            "reach_m" => "Arm reach r_min, r_max (m)".into(),
            "verdict" => "Verdict (pass 1, fail 0)".into(),
            _ => CHARTS
                .iter()
                .find(|c| c.name == name)
                .map_or(name.to_string(), |c| c.title.to_string()),
        }
    };
    let names = CHARTS.iter().map(|c| c.name).chain(["reach_m", "verdict"]);
    let views = names.map(|name| {
        (
            format!("{} over {first_timeline}", title(name)),
            format!("sweep/{first_axis}/{name}"),
        )
    });
    grid(rec, views, first_timeline)
}
