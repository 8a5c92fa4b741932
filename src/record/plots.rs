//! Time series like the paper's Figs. 11, 12 and 15, buffered and sent as columns.
//!
//! Each plot is one entity whose rows hold all of its series (one scalar per series), named
//! and coloured once by a static [`rerun::SeriesLines`]: one row id and one time per step
//! instead of one per series, which keeps a 1 kHz recording small.
//!
//! A plot may be gated ([`PlotSpec::gate`]): logged only while its condition holds, with a
//! `Clear` where it stops, which the viewer draws as a break in the line (a recording holds
//! no NaN). The nozzle error
//! is two such plots in one view: during the passes the report's error (world frame), outside
//! them the error against the arm's pose in the chassis frame.
//!
//! Colours come from one fixed palette ([`PALETTE`]): the first series of every plot (x, θ1,
//! τa, e1, left track) in red, the second (y, θ2, …) in green, the third (z, θ3, …) in blue,
//! the fourth in amber. A reference is its measured series' colour, lighter and thinner.

use rerun::RecordingStream;

use nalgebra::Vector4;

use crate::mission::timeline::Stage;
use crate::mission::StepView;
use crate::plan::ArmPhase;
use crate::robot::RobotModel;

/// Rows buffered before a flush (about 2 s at 1 kHz), so a live viewer keeps up.
pub const FLUSH_ROWS: usize = 2000;

/// x / θ1 / first, y / θ2 / second, z / θ3 / third, fourth: the same in every view.
pub const PALETTE: [[u8; 3]; 4] = [[228, 26, 28], [77, 175, 74], [55, 126, 224], [255, 160, 0]];

/// A measured series' line width (UI points); references are drawn thinner.
const MEASURED_WIDTH: f32 = 2.0;
const REFERENCE_WIDTH: f32 = 1.0;

/// A reference's colour: its measured series' colour mixed halfway with white.
pub fn lighter([r, g, b]: [u8; 3]) -> [u8; 3] {
    let mix = |c: u8| ((u16::from(c) + 255) / 2) as u8;
    [mix(r), mix(g), mix(b)]
}

/// One line of a plot: its legend name, palette slot and whether it is a reference.
#[derive(Clone, Copy)]
pub struct Line {
    pub name: &'static str,
    pub slot: usize,
    pub reference: bool,
}

const fn m(name: &'static str, slot: usize) -> Line {
    Line {
        name,
        slot,
        reference: false,
    }
}

const fn r(name: &'static str, slot: usize) -> Line {
    Line {
        name,
        slot,
        reference: true,
    }
}

/// One plot: entity path, the view it is drawn in and that view's title (with units), its
/// lines and how to read them.
pub struct PlotSpec {
    pub path: &'static str,
    /// The view's origin: the plot's own path, or a parent's that several plots share.
    pub view: &'static str,
    pub title: &'static str,
    pub lines: &'static [Line],
    /// Logged every this many plotted steps: 1 for what changes within a control period
    /// (the errors the report states, the chattering torques), [`SLOW`] for the rest.
    every: u64,
    /// Logged only while this holds (None: always).
    gate: Option<fn(&StepView) -> bool>,
    value: fn(&Model, &StepView, &mut Vec<f64>),
}

/// What a plot's values are computed with besides the step.
pub struct Model {
    pub robot: RobotModel,
}

/// A pass of Stage I is running: the samples the report's `arm_tracking` is taken over.
pub fn in_pass(s: &StepView) -> bool {
    s.stage == Stage::StageI && matches!(s.sample.phase, ArmPhase::Pass(_))
}

fn q4(q: &[f64; 4]) -> Vector4<f64> {
    Vector4::new(q[0], q[1], q[2], q[3])
}

/// Smooth series are plotted at 1/5 of the control rate (200 Hz at 1 kHz): the eye sees no
/// difference, the file is a third smaller.
pub const SLOW: u64 = 5;

fn deg(v: f64) -> f64 {
    v.to_degrees()
}

/// The nozzle error view's title: which series is which.
pub const NOZZLE_ERROR_TITLE: &str =
    "Fig. 12 · nozzle error (mm) · pass: P_ref − P, world (report) · off-pass: chassis frame";

pub const PLOTS: &[PlotSpec] = &[
    PlotSpec {
        path: "plots/joints",
        view: "plots/joints",
        title: "Fig. 11 · joint angles θ and θ_ref (°)",
        lines: &[
            m("θ1", 0),
            m("θ2", 1),
            m("θ3", 2),
            m("θ4", 3),
            r("θ1_ref", 0),
            r("θ2_ref", 1),
            r("θ3_ref", 2),
            r("θ4_ref", 3),
        ],
        every: SLOW,
        gate: None,
        value: |_, s, out| {
            out.extend(s.sample.q.iter().map(|q| deg(*q)));
            out.extend(s.sample.q_ref.iter().map(|q| deg(*q)));
        },
    },
    PlotSpec {
        path: "plots/nozzle",
        view: "plots/nozzle",
        title: "Fig. 11 · nozzle position P and P_ref (m, world)",
        lines: &[
            m("x", 0),
            m("y", 1),
            m("z", 2),
            r("x_ref", 0),
            r("y_ref", 1),
            r("z_ref", 2),
        ],
        every: SLOW,
        gate: None,
        value: |_, s, out| {
            out.extend_from_slice(&s.sample.nozzle);
            out.extend_from_slice(&s.sample.nozzle_ref);
        },
    },
    PlotSpec {
        path: "plots/nozzle_error/in_pass",
        view: "plots/nozzle_error",
        title: NOZZLE_ERROR_TITLE,
        lines: &[m("e_x pass", 0), m("e_y pass", 1), m("e_z pass", 2)],
        every: 1,
        gate: Some(in_pass),
        value: |_, s, out| {
            for k in 0..3 {
                out.push(1e3 * (s.sample.nozzle_ref[k] - s.sample.nozzle[k]));
            }
        },
    },
    PlotSpec {
        path: "plots/nozzle_error/off_pass",
        view: "plots/nozzle_error",
        title: NOZZLE_ERROR_TITLE,
        lines: &[
            r("e_x off-pass (chassis)", 0),
            r("e_y off-pass (chassis)", 1),
            r("e_z off-pass (chassis)", 2),
        ],
        every: SLOW,
        gate: Some(|s| !in_pass(s)),
        value: |m, s, out| {
            // Outside the passes the arm follows a pose in the chassis frame (the carry pose,
            // or the approach and return between it and a pass): its error there, FK(θ_ref) −
            // FK(θ) in frame {0}, whose axes are the chassis'.
            let e = m.robot.fk(&q4(&s.sample.q_ref)) - m.robot.fk(&q4(&s.sample.q));
            out.extend(e.iter().map(|v| 1e3 * v));
        },
    },
    PlotSpec {
        path: "plots/passes",
        view: "plots/passes",
        title: "Passes (1: the report's nozzle figures are taken) and valve (1: open)",
        // The pass drawn over the valve.
        lines: &[m("valve open", 2), m("pass", 3)],
        every: 1,
        gate: None,
        value: |_, s, out| {
            out.push(if s.spray.is_some() { 1.0 } else { 0.0 });
            out.push(if in_pass(s) { 1.0 } else { 0.0 });
        },
    },
    PlotSpec {
        path: "plots/joint_error",
        view: "plots/joint_error",
        title: "Fig. 12 · joint error θ_ref − θ (°)",
        lines: &[m("e_θ1", 0), m("e_θ2", 1), m("e_θ3", 2), m("e_θ4", 3)],
        every: SLOW,
        gate: None,
        value: |_, s, out| {
            for k in 0..4 {
                out.push(deg(s.sample.q_ref[k] - s.sample.q[k]));
            }
        },
    },
    PlotSpec {
        path: "plots/torque",
        view: "plots/torque",
        title: "Fig. 12 · joint torques τ (N·m)",
        lines: &[m("τ_a", 0), m("τ_b", 1), m("τ_d", 2), m("τ_g", 3)],
        every: 1,
        gate: None,
        value: |_, s, out| out.extend_from_slice(&s.sample.tau),
    },
    PlotSpec {
        path: "plots/chassis_error",
        view: "plots/chassis_error",
        title: "Fig. 15 · chassis errors e1, e2 (mm)",
        lines: &[m("e1", 0), m("e2", 1)],
        every: 1,
        gate: None,
        value: |_, s, out| out.extend([1e3 * s.sample.e[0], 1e3 * s.sample.e[1]]),
    },
    PlotSpec {
        path: "plots/heading_error",
        view: "plots/heading_error",
        title: "Fig. 15 · heading error e3 (°)",
        lines: &[m("e3", 2)],
        every: 1,
        gate: None,
        value: |_, s, out| out.push(deg(s.sample.e[2])),
    },
    PlotSpec {
        path: "plots/tracks",
        view: "plots/tracks",
        title: "Fig. 15 · track speed commands (m/s)",
        lines: &[m("left", 0), m("right", 1)],
        every: SLOW,
        gate: None,
        value: |_, s, out| out.extend([s.sample.tracks.left, s.sample.tracks.right]),
    },
    PlotSpec {
        path: "plots/chassis",
        view: "plots/chassis",
        title: "Chassis speed v and v_ref (m/s)",
        lines: &[m("v", 0), r("v_ref", 0)],
        every: SLOW,
        gate: None,
        value: |_, s, out| out.extend([s.sample.chassis[3], s.sample.chassis_ref[3]]),
    },
    PlotSpec {
        path: "plots/agent",
        view: "plots/agent",
        title: "Agent remaining (kg)",
        lines: &[m("agent", 2)],
        every: SLOW,
        gate: None,
        value: |_, s, out| out.push(s.agent_remaining_kg),
    },
    PlotSpec {
        path: "plots/fire",
        view: "plots/fire",
        title: "Burning cells (count)",
        lines: &[m("burning", 0)],
        every: SLOW,
        gate: None,
        value: |_, s, out| out.push(s.field.burning_count() as f64),
    },
];

/// Logs each plot's names, colours and widths once.
pub fn log_styles(rec: &RecordingStream) -> Result<(), rerun::RecordingStreamError> {
    for plot in PLOTS {
        let colors = plot.lines.iter().map(|l| {
            let c = PALETTE[l.slot];
            let [r, g, b] = if l.reference { lighter(c) } else { c };
            rerun::Color::from_rgb(r, g, b)
        });
        let widths = plot.lines.iter().map(|l| {
            if l.reference {
                REFERENCE_WIDTH
            } else {
                MEASURED_WIDTH
            }
        });
        rec.log_static(
            plot.path,
            &rerun::SeriesLines::new()
                .with_names(plot.lines.iter().map(|l| l.name))
                .with_colors(colors)
                .with_widths(widths),
        )?;
    }
    Ok(())
}

pub struct Plots {
    model: Model,
    /// Plotted steps so far.
    steps: u64,
    /// Per plot, the times and its rows flattened (`lines.len()` values a row).
    times: Vec<Vec<f64>>,
    values: Vec<Vec<f64>>,
    /// Per plot, whether its gate held at its last plotted step, and the times it closed
    /// since the last flush.
    open: Vec<bool>,
    closed: Vec<Vec<f64>>,
    /// Per plot, the smallest and largest finite value logged.
    ranges: Vec<Option<(f64, f64)>>,
}

impl Plots {
    pub fn new(robot: &RobotModel) -> Self {
        Self {
            model: Model {
                robot: robot.clone(),
            },
            steps: 0,
            times: PLOTS
                .iter()
                .map(|_| Vec::with_capacity(FLUSH_ROWS))
                .collect(),
            values: PLOTS
                .iter()
                .map(|p| Vec::with_capacity(FLUSH_ROWS * p.lines.len()))
                .collect(),
            open: vec![false; PLOTS.len()],
            closed: vec![Vec::new(); PLOTS.len()],
            ranges: vec![None; PLOTS.len()],
        }
    }

    /// Rows buffered since the last flush (of the plot that is logged every step).
    pub fn len(&self) -> usize {
        self.times.iter().map(Vec::len).max().unwrap_or(0)
    }

    pub fn push(&mut self, step: &StepView) {
        let k = self.steps;
        self.steps += 1;
        for (i, plot) in PLOTS.iter().enumerate() {
            if let Some(gate) = plot.gate {
                let open = gate(step);
                let was = std::mem::replace(&mut self.open[i], open);
                if !open {
                    // Where it stops, a clear: the viewer breaks the line there.
                    if was {
                        self.closed[i].push(step.t);
                    }
                    continue;
                }
                // Where it starts, a row whatever the period, so no stretch loses its start.
                if !was {
                    self.push_row(i, step);
                    continue;
                }
            }
            if !k.is_multiple_of(plot.every) {
                continue;
            }
            self.push_row(i, step);
        }
    }

    fn push_row(&mut self, i: usize, step: &StepView) {
        let plot = &PLOTS[i];
        let column = &mut self.values[i];
        self.times[i].push(step.t);
        let from = column.len();
        (plot.value)(&self.model, step, column);
        debug_assert_eq!(column.len() - from, plot.lines.len());
        let range = &mut self.ranges[i];
        for v in column[from..].iter().copied().filter(|v| v.is_finite()) {
            *range = Some(match *range {
                Some((lo, hi)) => (lo.min(v), hi.max(v)),
                None => (v, v),
            });
        }
    }

    /// Per plot (in [`PLOTS`] order), the range of the values logged so far.
    pub fn ranges(&self) -> &[Option<(f64, f64)>] {
        &self.ranges
    }

    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), rerun::RecordingStreamError> {
        for (plot, closed) in PLOTS.iter().zip(&mut self.closed) {
            if closed.is_empty() {
                continue;
            }
            let n = closed.len();
            let time = rerun::TimeColumn::new_duration_secs(super::TIMELINE, closed.drain(..));
            let clears = rerun::Clear::update_fields()
                .with_many_is_recursive(std::iter::repeat_n(false, n))
                .columns_of_unit_batches()
                .map_err(rerun::RecordingStreamError::from)?;
            rec.send_columns(plot.path, [time], clears)?;
        }
        for ((plot, times), column) in PLOTS.iter().zip(&mut self.times).zip(&mut self.values) {
            if times.is_empty() {
                continue;
            }
            let rows = times.len();
            let time = rerun::TimeColumn::new_duration_secs(super::TIMELINE, times.drain(..));
            let scalars = rerun::Scalars::new(column.drain(..))
                .columns(std::iter::repeat_n(plot.lines.len(), rows))
                .map_err(rerun::RecordingStreamError::from)?;
            rec.send_columns(plot.path, [time], scalars)?;
        }
        Ok(())
    }
}
