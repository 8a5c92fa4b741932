//! What the result charts of `sweep --rrd` ([`super::sweep_chart`]) and `rate --rrd`
//! ([`super::rate_chart`]) share: the file, the series' style and the layout.
//!
//! * [`ChartFile`] is opened before anything runs, so that a path that cannot be written is
//!   refused (exit 2) before the work and before any other output; it writes into
//!   `FILE.partial` (removed on SIGINT / SIGTERM, on an error and when dropped unfinished) and
//!   is renamed into place at the end.
//! * [`style_series`]: each series named, coloured from the one palette of the plots
//!   ([`super::plots::PALETTE`]); each group of series (the other swept axes' values, a fire
//!   class) shifts the palette and alternates the shade.
//! * [`grid`]: one time-series view per chart, in a grid, on one timeline.

use std::path::{Path, PathBuf};

use rerun::blueprint::{Blueprint, Grid, TimePanel, TimeSeriesView};
use rerun::{RecordingStream, RecordingStreamBuilder};

use super::plots::{lighter, PALETTE};
use super::RecordError;

pub(crate) fn err(what: &str, e: impl std::fmt::Display) -> RecordError {
    super::rerun_err(what, e)
}

/// A chart recording being written: `FILE.partial` until [`ChartFile::finish`] renames it.
pub struct ChartFile {
    rec: Option<RecordingStream>,
    partial: PathBuf,
    file: PathBuf,
}

impl ChartFile {
    /// Creates `FILE.partial` (an error names `file`) and registers it for removal on a
    /// signal.
    pub fn create(
        file: &Path,
        app_id: &'static str,
        recording_id: String,
    ) -> Result<Self, RecordError> {
        let partial = super::partial_path(file);
        let rec = crate::interrupt::locked(|cleanup| {
            let rec = RecordingStreamBuilder::new(app_id)
                .recording_id(recording_id)
                .save(&partial)
                .map_err(|e| err(&format!("cannot create {}", file.display()), e))?;
            cleanup.remove_on_signal(&partial);
            Ok::<_, RecordError>(rec)
        })?;
        Ok(Self {
            rec: Some(rec),
            partial,
            file: file.to_path_buf(),
        })
    }

    /// Logs with `log`, flushes and renames the file into place; on an error nothing is
    /// left.
    pub fn finish(
        mut self,
        log: impl FnOnce(&RecordingStream) -> Result<(), RecordError>,
    ) -> Result<(), RecordError> {
        let rec = self.rec.take().expect("finished once");
        if let Err(e) = log(&rec).and_then(|()| rec.flush_blocking().map_err(|e| err("flush", e))) {
            drop(rec);
            crate::interrupt::remove(&self.partial);
            return Err(e);
        }
        drop(rec);
        crate::interrupt::rename(&self.partial, &self.file).map_err(|source| RecordError::Io {
            file: self.file.clone(),
            source,
        })
    }
}

impl Drop for ChartFile {
    /// Unfinished (the command failed before its results): nothing is left.
    fn drop(&mut self) {
        if let Some(rec) = self.rec.take() {
            drop(rec);
            crate::interrupt::remove(&self.partial);
        }
    }
}

/// An entity path part: letters, digits, `.`, `_` and `-`; anything else becomes `_`.
pub fn part(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One point of a chart's series at the current time: a missing or non-finite figure is
/// logged as NaN (a gap in the plot).
pub fn log_figures(
    rec: &RecordingStream,
    entity: &str,
    figures: &[Option<f64>],
) -> Result<(), RecordError> {
    let values: Vec<f64> = figures
        .iter()
        .map(|f| f.filter(|v| v.is_finite()).unwrap_or(f64::NAN))
        .collect();
    rec.log(entity, &rerun::Scalars::new(values))
        .map_err(|e| err("chart", e))
}

/// The series of `entity`, static: `names[k]` at palette slot `slots[k]`, shifted by the
/// group's place `group` among its chart's groups, the lighter shade for odd groups; points
/// joined by lines.
pub fn style_series(
    rec: &RecordingStream,
    entity: &str,
    names: &[String],
    slots: &[usize],
    group: usize,
) -> Result<(), RecordError> {
    let colors = slots.iter().map(|s| {
        let c = PALETTE[(*s + group) % PALETTE.len()];
        let [r, g, b] = if group.is_multiple_of(2) {
            c
        } else {
            lighter(c)
        };
        rerun::Color::from_rgb(r, g, b)
    });
    rec.log_static(
        entity,
        &rerun::SeriesPoints::new()
            .with_names(names.iter().cloned())
            .with_colors(colors.clone())
            .with_marker_sizes(slots.iter().map(|_| 4.0f32)),
    )
    .map_err(|e| err("chart", e))?;
    rec.log_static(
        entity,
        &rerun::SeriesLines::new()
            .with_names(names.iter().cloned())
            .with_colors(colors)
            .with_widths(slots.iter().map(|_| 1.5f32)),
    )
    .map_err(|e| err("chart", e))
}

/// The layout: one time-series view per `(title, origin)`, three to a row, with `timeline`
/// selected.
pub fn grid(
    rec: &RecordingStream,
    views: impl IntoIterator<Item = (String, String)>,
    timeline: &str,
) -> Result<(), RecordError> {
    let views = views
        .into_iter()
        .map(|(title, origin)| TimeSeriesView::new(title).with_origin(origin).into());
    Blueprint::new(Grid::new(views).with_grid_columns(3))
        .with_time_panel(TimePanel::new().with_timeline(timeline.to_string()))
        .send(rec, Default::default())
        .map_err(|e| err("chart", e))
}
