//! Parameter sweeps: the cartesian product of `--set KEY=FROM:TO:N` axes over URDF dimensions
//! and masses and scenario values, each variant run as a model-only mission, one row each.
//!
//! Variant files (URDF and scenario) are written into a temporary directory, never over the
//! user's. Every check that does not depend on a variant's values (key syntax, unknown keys,
//! value types, the URDF structure an edit needs) is done before anything runs and is an
//! input error; a variant the mission refuses (out of reach, over an effort limit, a value
//! out of range) becomes a row with verdict `invalid` and the reason.

pub mod keys;
pub mod scenario_variant;
pub mod shard;
pub mod slurm;
pub mod table;
pub mod urdf_variant;

use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::mission::physics::{MissionPlant, PlantKind};
use crate::mission::{Mission, Quiet};
use crate::report::Report;
use crate::robot::{RobotError, RobotModel};
use crate::scenario::{Scenario, ScenarioError};
use keys::{Axis, Grid, Target, UrdfKey};
use scenario_variant::ScenarioTemplate;
use table::{Definition, Row};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("--set {arg}: {problem}")]
    Set { arg: String, problem: String },
    #[error("--shard {arg}: {problem}")]
    Shard { arg: String, problem: String },
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error("{file}: {problem}")]
    Merge { file: PathBuf, problem: String },
    #[error("{file}: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn io_err(file: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// For messages about unknown keys.
const URDF_KEYS: &str = "arm.a1 … arm.a5, arm.d1, arm.y5p, chassis.track_gauge and mass.LINK";

/// The value at a dotted path.
fn lookup<'a>(value: &'a toml::Value, path: &[String]) -> Option<&'a toml::Value> {
    path.iter().try_fold(value, |v, part| v.get(part.as_str()))
}

/// A checked sweep, ready to run any share of its variants.
pub struct Sweep {
    pub definition: Definition,
    grid: Grid,
    targets: Vec<Target>,
    template: ScenarioTemplate,
    /// The user's scenario with every default filled in: the kind of each value.
    defaults: Option<toml::Value>,
    urdf_text: String,
    /// The user's URDF, absolute, for variants that change nothing in it.
    urdf_abs: PathBuf,
    /// The scenario's slip model, absolute (the variants are written elsewhere).
    slip_abs: Option<PathBuf>,
    /// The user's files as messages should name them.
    scenario_name: String,
    urdf_name: String,
}

impl Sweep {
    /// Parses the axes and checks everything that can be checked before running.
    pub fn new(scenario: &Path, sets: &[String], plant: PlantKind) -> Result<Self, SweepError> {
        let axes = sets
            .iter()
            .map(|s| Axis::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        let grid = Grid::new(axes)?;
        let text = std::fs::read_to_string(scenario).map_err(io_err(scenario))?;
        let base = Scenario::from_text(scenario, &text)?;
        let urdf = base.urdf_path(scenario);
        let urdf_text = std::fs::read_to_string(&urdf).map_err(io_err(&urdf))?;
        RobotModel::from_text(&urdf, &urdf_text)?;
        let urdf_abs = std::fs::canonicalize(&urdf).map_err(io_err(&urdf))?;
        let slip_abs = match base.slip_model_path(scenario) {
            Some(p) => Some(std::fs::canonicalize(&p).map_err(io_err(&p))?),
            None => None,
        };
        // The slip model is an input of every variant's mission too: a shard run with
        // another one must not merge.
        let slip_bytes = match &slip_abs {
            Some(p) => std::fs::read(p).map_err(io_err(p))?,
            None => Vec::new(),
        };
        let template = ScenarioTemplate::parse(&text)
            .map_err(|problem| SweepError::Usage(format!("{}: {problem}", scenario.display())))?;
        let definition = Definition {
            firetwin: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.display().to_string(),
            inputs_fnv1a: format!(
                "{:016x}",
                fnv1a(&[text.as_bytes(), urdf_text.as_bytes(), &slip_bytes])
            ),
            axes: grid.axes.clone(),
            variants: grid.count(),
            plant,
        };
        let sweep = Self {
            definition,
            targets: grid.axes.iter().map(Axis::target).collect(),
            grid,
            template,
            defaults: toml::Value::try_from(&base).ok(),
            urdf_text,
            urdf_abs,
            slip_abs,
            scenario_name: scenario.display().to_string(),
            urdf_name: urdf.display().to_string(),
        };
        for (axis, target) in sweep.grid.axes.iter().zip(&sweep.targets) {
            sweep.check_axis(axis, target)?;
        }
        Ok(sweep)
    }

    pub fn count(&self) -> usize {
        self.grid.count()
    }

    /// A URDF key must find the elements it edits; a scenario key must be in the scenario's
    /// schema and take numbers. Values out of range are left to the variants' rows.
    fn check_axis(&self, axis: &Axis, target: &Target) -> Result<(), SweepError> {
        let bad = |problem: String| SweepError::Set {
            arg: format!("{}={}:{}:{}", axis.key, axis.from, axis.to, axis.n),
            problem,
        };
        match target {
            Target::Urdf(key) => {
                urdf_variant::write_variant(&self.urdf_text, &[(key, axis.from)]).map_err(bad)?;
            }
            Target::Scenario(path) => {
                match self.defaults.as_ref().and_then(|d| lookup(d, path)) {
                    Some(toml::Value::Float(_)) | None => {}
                    Some(toml::Value::Integer(_)) => {
                        if let Some(v) = axis.values().into_iter().find(|v| v.fract() != 0.0) {
                            return Err(bad(format!(
                                "{} takes whole numbers; {v} is not one",
                                axis.key
                            )));
                        }
                    }
                    Some(other) => {
                        return Err(bad(format!(
                            "{} is a {} in the scenario; a sweep sets numbers",
                            axis.key,
                            other.type_str()
                        )))
                    }
                }
                // A key that is not in the serialized scenario is either an optional value
                // or not in the schema: the parser tells which.
                for v in axis.values() {
                    let text = self
                        .template
                        .render(&[(path, v)], &self.urdf_abs, self.slip_abs.as_deref())
                        .map_err(bad)?;
                    let name = Path::new(&self.scenario_name);
                    if let Err(ScenarioError::Invalid { message, .. }) =
                        Scenario::from_text(name, &text)
                    {
                        if message.contains("unknown field") {
                            return Err(bad(format!(
                                "not a scenario value ({message}); the URDF keys are {URDF_KEYS}"
                            )));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Runs `variants` on `jobs` threads; rows come back in the order given.
    pub fn run(
        &self,
        variants: &[usize],
        jobs: usize,
        progress: &ProgressBar,
    ) -> Result<Vec<Row>, SweepError> {
        // Created and registered as one step: a signal removes it (see `interrupt`).
        let dir = crate::interrupt::locked(|cleanup| {
            let dir = tempfile::Builder::new()
                .prefix("firetwin-sweep-")
                .tempdir()
                .map_err(io_err(&std::env::temp_dir()))?;
            cleanup.remove_on_signal(dir.path());
            Ok::<_, SweepError>(dir)
        })?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| SweepError::Usage(format!("--jobs {jobs}: {e}")))?;
        let rows = pool.install(|| {
            variants
                .par_iter()
                .map(|&index| {
                    let row = self.variant(index, dir.path());
                    progress.inc(1);
                    row
                })
                .collect()
        });
        crate::interrupt::locked(|cleanup| {
            cleanup.forget(dir.path());
            drop(dir);
        });
        rows
    }

    /// Writes variant `index`'s files under `root`, runs it, and removes them.
    fn variant(&self, index: usize, root: &Path) -> Result<Row, SweepError> {
        let dir = root.join(format!("v{index}"));
        std::fs::create_dir(&dir).map_err(io_err(&dir))?;
        let row = self.variant_in(index, &dir);
        let _ = std::fs::remove_dir_all(&dir);
        row
    }

    fn variant_in(&self, index: usize, dir: &Path) -> Result<Row, SweepError> {
        let values = self.grid.values_at(index);
        let mut urdf_changes: Vec<(&UrdfKey, f64)> = Vec::new();
        let mut scenario_values: Vec<(&[String], f64)> = Vec::new();
        for (target, &v) in self.targets.iter().zip(&values) {
            match target {
                Target::Urdf(key) => urdf_changes.push((key, v)),
                Target::Scenario(path) => scenario_values.push((path, v)),
            }
        }
        let urdf = if urdf_changes.is_empty() {
            self.urdf_abs.clone()
        } else {
            let file = dir.join("robot.urdf");
            match urdf_variant::write_variant(&self.urdf_text, &urdf_changes) {
                Ok(text) => std::fs::write(&file, text).map_err(io_err(&file))?,
                Err(reason) => return Ok(Row::invalid(index, values, reason, None)),
            }
            file
        };
        let scenario = dir.join("scenario.toml");
        match self
            .template
            .render(&scenario_values, &urdf, self.slip_abs.as_deref())
        {
            Ok(text) => std::fs::write(&scenario, text).map_err(io_err(&scenario))?,
            Err(reason) => return Ok(Row::invalid(index, values, reason, None)),
        }
        let reach = RobotModel::load(&urdf).ok().map(|m| m.reach());
        Ok(match Mission::prepare(&scenario) {
            Err(e) => {
                // Name the user's files, not the temporary ones: rows must not depend on
                // where the variant was written.
                let reason = e
                    .to_string()
                    .replace(&scenario.display().to_string(), &self.scenario_name)
                    .replace(&urdf.display().to_string(), &self.urdf_name);
                Row::invalid(index, values, reason, reach)
            }
            Ok(mission) => match MissionPlant::build(&mission, self.definition.plant) {
                Err(e) => Row::invalid(
                    index,
                    values,
                    e.to_string()
                        .replace(&scenario.display().to_string(), &self.scenario_name),
                    reach,
                ),
                Ok(mut plant) => {
                    let outcome = plant.run(&mission, &mut Quiet);
                    let report = Report::new(&mission, &outcome, plant.kind().label(), 0.0);
                    Row::ran(index, values, &report, mission.model.reach())
                }
            },
        })
    }
}

/// FNV-1a, 64 bit, over the parts with a separator byte between them: a cheap identity of
/// the inputs, so that shards run on different files are refused.
fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (i, part) in parts.iter().enumerate() {
        if i > 0 {
            h = (h ^ 0xff).wrapping_mul(0x0100_0000_01b3);
        }
        for &b in *part {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}
