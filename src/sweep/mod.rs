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

/// The user's scenario and robot, read and checked once: what every variant starts from.
/// `sweep` and `rate` both run their variants through it.
pub struct Base {
    template: ScenarioTemplate,
    /// The user's scenario, parsed.
    pub scenario: Scenario,
    /// The user's scenario with every default filled in: the kind of each value.
    defaults: Option<toml::Value>,
    pub urdf_text: String,
    /// The user's URDF, loaded.
    pub model: RobotModel,
    /// The user's URDF, absolute, for variants that change nothing in it.
    urdf_abs: PathBuf,
    /// The scenario's slip model, absolute (the variants are written elsewhere).
    slip_abs: Option<PathBuf>,
    /// The user's files as messages should name them.
    pub scenario_name: String,
    pub urdf_name: String,
    /// FNV-1a (64 bit) of the scenario's, the URDF's and the slip model's bytes, in hex.
    pub inputs_fnv1a: String,
    pub plant: PlantKind,
}

/// What became of one variant.
pub enum Outcome {
    /// The variant could not be run; the reason names the user's files, not the variant's.
    Refused {
        reason: String,
        /// The variant arm's shoulder-to-wrist span, when its URDF loads (m).
        reach: Option<(f64, f64)>,
    },
    Ran {
        report: Box<Report>,
        reach: (f64, f64),
    },
}

/// One variant's mission and what it gave, for searches that need more than the report.
pub enum VariantRun {
    /// As [`Outcome::Refused`]; `planning` when the planner refused it (a geometric or
    /// limit problem of the design, not a bad value).
    Refused {
        reason: String,
        reach: Option<(f64, f64)>,
        planning: bool,
    },
    Ran(Box<Ran>),
}

/// A variant's mission, its outcome (with the log) and its report.
pub struct Ran {
    pub mission: Mission,
    pub outcome: crate::mission::Outcome,
    pub report: Report,
}

/// A temporary directory for variants, removed on SIGINT or SIGTERM (see `interrupt`); give
/// it back to [`done_with`].
pub fn temp_dir(prefix: &str) -> Result<tempfile::TempDir, SweepError> {
    // Created and registered as one step: a signal removes it.
    crate::interrupt::locked(|cleanup| {
        let dir = tempfile::Builder::new()
            .prefix(prefix)
            .tempdir()
            .map_err(io_err(&std::env::temp_dir()))?;
        cleanup.remove_on_signal(dir.path());
        Ok::<_, SweepError>(dir)
    })
}

/// Removes a [`temp_dir`] and forgets it.
pub fn done_with(dir: tempfile::TempDir) {
    crate::interrupt::locked(|cleanup| {
        cleanup.forget(dir.path());
        drop(dir);
    });
}

/// A rayon pool of `jobs` threads.
pub fn thread_pool(jobs: usize) -> Result<rayon::ThreadPool, SweepError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| SweepError::Usage(format!("--jobs {jobs}: {e}")))
}

impl Base {
    /// Reads the scenario, its URDF and slip model; an error here is the user's input.
    pub fn load(scenario: &Path, plant: PlantKind) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(scenario).map_err(io_err(scenario))?;
        let base = Scenario::from_text(scenario, &text)?;
        let urdf = base.urdf_path(scenario);
        let urdf_text = std::fs::read_to_string(&urdf).map_err(io_err(&urdf))?;
        let model = RobotModel::from_text(&urdf, &urdf_text)?;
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
        let mut template = ScenarioTemplate::parse(&text)
            .map_err(|problem| SweepError::Usage(format!("{}: {problem}", scenario.display())))?;
        // The powder file is an input of every mission too, named absolutely in the variants.
        let mut powder_bytes = Vec::new();
        if let Some(given) = &base.extinguisher.powder {
            let p = crate::scenario::resolve(scenario, given.get_ref());
            let abs = std::fs::canonicalize(&p).map_err(io_err(&p))?;
            powder_bytes = std::fs::read(&abs).map_err(io_err(&abs))?;
            template = template.with_powder(&abs).map_err(|problem| {
                SweepError::Usage(format!("{}: {problem}", scenario.display()))
            })?;
        }
        Ok(Self {
            template,
            defaults: toml::Value::try_from(&base).ok(),
            scenario: base,
            inputs_fnv1a: format!(
                "{:016x}",
                fnv1a(&{
                    let mut parts = vec![text.as_bytes(), urdf_text.as_bytes(), &slip_bytes];
                    if !powder_bytes.is_empty() {
                        parts.push(&powder_bytes);
                    }
                    parts
                })
            ),
            urdf_text,
            model,
            urdf_abs,
            slip_abs,
            scenario_name: scenario.display().to_string(),
            urdf_name: urdf.display().to_string(),
            plant,
        })
    }

    /// The user's URDF, absolute.
    pub fn urdf(&self) -> &Path {
        &self.urdf_abs
    }

    /// Runs `f` on each item on `jobs` threads, each with a fresh directory of its own for its
    /// files (removed after it, and all of them on SIGINT or SIGTERM); results come back in
    /// the order of `items`, whatever the number of jobs. `progress` counts the items done.
    pub fn run_each<T: Sync, R: Send>(
        &self,
        items: &[T],
        jobs: usize,
        progress: &ProgressBar,
        f: impl Fn(&T, &Path) -> Result<R, SweepError> + Sync,
    ) -> Result<Vec<R>, SweepError> {
        let dir = temp_dir("firetwin-sweep-")?;
        let pool = thread_pool(jobs)?;
        let results = pool.install(|| {
            items
                .par_iter()
                .enumerate()
                .map(|(i, item)| {
                    let sub = dir.path().join(format!("v{i}"));
                    std::fs::create_dir(&sub).map_err(io_err(&sub))?;
                    let result = f(item, &sub);
                    let _ = std::fs::remove_dir_all(&sub);
                    progress.inc(1);
                    result
                })
                .collect()
        });
        done_with(dir);
        results
    }

    /// Writes the scenario with `values` set into `dir` (naming `urdf` as its robot), checks
    /// it as `firetwin run` would, and runs its mission on the plant.
    pub fn run_variant(
        &self,
        dir: &Path,
        urdf: &Path,
        values: &[(&[String], toml_edit::Value)],
    ) -> Result<Outcome, SweepError> {
        Ok(match self.run_mission(dir, urdf, values)? {
            VariantRun::Refused { reason, reach, .. } => Outcome::Refused { reason, reach },
            VariantRun::Ran(ran) => Outcome::Ran {
                reach: ran.mission.model.reach(),
                report: Box::new(ran.report),
            },
        })
    }

    /// [`Base::run_variant`] with the mission and its log kept.
    pub fn run_mission(
        &self,
        dir: &Path,
        urdf: &Path,
        values: &[(&[String], toml_edit::Value)],
    ) -> Result<VariantRun, SweepError> {
        let scenario = dir.join("scenario.toml");
        match self
            .template
            .render_values(values, urdf, self.slip_abs.as_deref())
        {
            Ok(text) => std::fs::write(&scenario, text).map_err(io_err(&scenario))?,
            Err(reason) => {
                return Ok(VariantRun::Refused {
                    reason,
                    reach: None,
                    planning: false,
                })
            }
        }
        let reach = RobotModel::load(urdf).ok().map(|m| m.reach());
        // Name the user's files, not the temporary ones: results must not depend on where
        // the variant was written.
        let users = |e: String| {
            e.replace(&scenario.display().to_string(), &self.scenario_name)
                .replace(&urdf.display().to_string(), &self.urdf_name)
        };
        Ok(match Mission::prepare(&scenario) {
            Err(e) => VariantRun::Refused {
                planning: matches!(e, crate::mission::MissionError::Plan { .. }),
                reason: users(e.to_string()),
                reach,
            },
            Ok(mission) => match self
                .own_slip_model(dir, &scenario, urdf, values, mission)
                .and_then(|m| MissionPlant::build(&m, self.plant).map(|p| (m, p)))
            {
                Err(e) => VariantRun::Refused {
                    reason: users(e.to_string()),
                    reach,
                    planning: false,
                },
                Ok((mission, mut plant)) => {
                    let outcome = plant.run(&mission, &mut Quiet);
                    let report = Report::new(&mission, &outcome, plant.kind().label(), 0.0);
                    VariantRun::Ran(Box::new(Ran {
                        mission,
                        outcome,
                        report,
                    }))
                }
            },
        })
    }

    /// On the Rapier plant, a variant whose robot is not the one the scenario's slip model
    /// was identified on (a mass, the track gauge, an arm dimension that moves the carry
    /// pose's centre of mass beyond the record's tolerance: see `sim::slip_record`) gets a
    /// model of its own: identified on the variant's robot and plant ([`identify_slip`]'s 40
    /// steady circles, 3–4 s on one core), written beside the variant's scenario, which then
    /// names it. The range the base model states is kept (not re-checked). Once per command
    /// stderr says so, with the cost.
    fn own_slip_model(
        &self,
        dir: &Path,
        scenario: &Path,
        urdf: &Path,
        values: &[(&[String], toml_edit::Value)],
        mission: Mission,
    ) -> Result<Mission, crate::mission::MissionError> {
        use crate::mission::physics;
        use crate::sim::identify::{identify_slip, SlipFile};
        use crate::sim::slip_record::{findings, note_once, IdentifiedOn, IdentifiedRange};
        let (Some(slip), PlantKind::Physics) = (&self.slip_abs, self.plant) else {
            return Ok(mission);
        };
        let model = physics::actuated_model(&mission);
        let config = physics::plant_config(&mission);
        let q = mission.stage1.q_carry();
        let Some((key, _)) = findings(slip, &model, &config, &q)
            .into_iter()
            .find(|(key, _)| key.contains(" robot: "))
        else {
            return Ok(mission);
        };
        let what = key.split(" robot: ").nth(1).unwrap_or_default();
        note_once(
            &format!("re-identify {key}"),
            &format!(
                "variants change what the slip model {} was identified on ({what}): each such \
                 variant's slip model is identified on its own robot before its mission (40 \
                 steady circles on the Rapier plant, about 3–4 s a variant)",
                slip.display()
            ),
        );
        let invalid = |message: String| crate::mission::MissionError::Invalid {
            file: scenario.to_path_buf(),
            message,
        };
        let id = identify_slip(&model, &config, &q)
            .map_err(|e| invalid(format!("the variant's slip model: plant: {e}")))?;
        let range = std::fs::read_to_string(slip)
            .ok()
            .and_then(|t| toml::from_str::<SlipFile>(&t).ok())
            .and_then(|f| f.identified_on)
            .map_or(
                IdentifiedRange {
                    ground_friction: [config.ground_friction; 2],
                    payload_kg: [config.payload_kg; 2],
                    checks: Vec::new(),
                },
                |on| IdentifiedRange {
                    checks: Vec::new(),
                    ..on.range
                },
            );
        let file = dir.join("slip.toml");
        let made_by = format!(
            "firetwin sweep: the variant's own, from {}",
            self.scenario_name
        );
        let text =
            SlipFile::new(&made_by, &id, IdentifiedOn::new(&model, &config, &q, range)).to_toml();
        std::fs::write(&file, text).map_err(|e| invalid(format!("{}: {e}", file.display())))?;
        let text = self
            .template
            .render_values(values, urdf, Some(&file))
            .map_err(invalid)?;
        std::fs::write(scenario, text)
            .map_err(|e| invalid(format!("{}: {e}", scenario.display())))?;
        Mission::prepare(scenario)
    }

    /// Writes a variant with `values` (one per target: URDF keys into `dir/robot.urdf`,
    /// scenario keys into its scenario) and runs it.
    pub fn run_targets(
        &self,
        dir: &Path,
        targets: &[Target],
        values: &[f64],
    ) -> Result<VariantRun, SweepError> {
        let mut urdf_changes: Vec<(&UrdfKey, f64)> = Vec::new();
        let mut scenario_values: Vec<(&[String], toml_edit::Value)> = Vec::new();
        for (target, &v) in targets.iter().zip(values) {
            match target {
                Target::Urdf(key) => urdf_changes.push((key, v)),
                Target::Scenario(path) => scenario_values.push((path, scenario_variant::number(v))),
            }
        }
        let urdf = if urdf_changes.is_empty() {
            self.urdf_abs.clone()
        } else {
            let file = dir.join("robot.urdf");
            match urdf_variant::write_variant(&self.urdf_text, &urdf_changes) {
                Ok(text) => std::fs::write(&file, text).map_err(io_err(&file))?,
                Err(reason) => {
                    return Ok(VariantRun::Refused {
                        reason,
                        reach: None,
                        planning: false,
                    })
                }
            }
            file
        };
        self.run_mission(dir, &urdf, &scenario_values)
    }

    /// The scenario value at a dotted path, with the defaults filled in.
    pub fn scenario_value(&self, path: &[String]) -> Option<&toml::Value> {
        self.defaults.as_ref().and_then(|d| lookup(d, path))
    }

    /// The scenario's text with `values` set and `robot.urdf` = `urdf`.
    pub fn render_scenario(
        &self,
        values: &[(&[String], f64)],
        urdf: &Path,
    ) -> Result<String, String> {
        self.template.render(values, urdf, self.slip_abs.as_deref())
    }

    /// A URDF key must find the elements it edits; a scenario key must be in the scenario's
    /// schema and take numbers (whole ones for an integer value). `values` are those the
    /// key will take; values out of range are not judged here.
    pub fn check_target(&self, key: &str, target: &Target, values: &[f64]) -> Result<(), String> {
        match target {
            Target::Urdf(urdf_key) => {
                let v = values.first().copied().unwrap_or(0.0);
                urdf_variant::write_variant(&self.urdf_text, &[(urdf_key, v)])?;
            }
            Target::Scenario(path) => {
                match self.scenario_value(path) {
                    Some(toml::Value::Float(_)) | None => {}
                    Some(toml::Value::Integer(_)) => {
                        if let Some(v) = values.iter().find(|v| v.fract() != 0.0) {
                            return Err(format!("{key} takes whole numbers; {v} is not one"));
                        }
                    }
                    Some(other) => {
                        return Err(format!(
                            "{key} is a {} in the scenario; a sweep sets numbers",
                            other.type_str()
                        ))
                    }
                }
                // A key that is not in the serialized scenario is either an optional value
                // or not in the schema: the parser tells which.
                for &v in values {
                    let text = self.render_scenario(&[(path, v)], &self.urdf_abs)?;
                    let name = Path::new(&self.scenario_name);
                    if let Err(ScenarioError::Invalid { message, .. }) =
                        Scenario::from_text(name, &text)
                    {
                        if message.contains("unknown field") {
                            return Err(format!(
                                "not a scenario value ({message}); the URDF keys are {URDF_KEYS}"
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// A checked sweep, ready to run any share of its variants.
pub struct Sweep {
    pub definition: Definition,
    grid: Grid,
    targets: Vec<Target>,
    base: Base,
}

impl Sweep {
    /// Parses the axes and checks everything that can be checked before running.
    pub fn new(scenario: &Path, sets: &[String], plant: PlantKind) -> Result<Self, SweepError> {
        let axes = sets
            .iter()
            .map(|s| Axis::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        let grid = Grid::new(axes)?;
        let base = Base::load(scenario, plant)?;
        let definition = Definition {
            firetwin: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.display().to_string(),
            inputs_fnv1a: base.inputs_fnv1a.clone(),
            axes: grid.axes.clone(),
            variants: grid.count(),
            plant,
        };
        let sweep = Self {
            definition,
            targets: grid.axes.iter().map(Axis::target).collect(),
            grid,
            base,
        };
        for (axis, target) in sweep.grid.axes.iter().zip(&sweep.targets) {
            sweep.check_axis(axis, target)?;
        }
        Ok(sweep)
    }

    pub fn count(&self) -> usize {
        self.grid.count()
    }

    fn check_axis(&self, axis: &Axis, target: &Target) -> Result<(), SweepError> {
        let values = match target {
            Target::Urdf(_) => vec![axis.from],
            Target::Scenario(_) => axis.values(),
        };
        self.base
            .check_target(&axis.key, target, &values)
            .map_err(|problem| SweepError::Set {
                arg: format!("{}={}:{}:{}", axis.key, axis.from, axis.to, axis.n),
                problem,
            })
    }

    /// Runs `variants` on `jobs` threads; rows come back in the order given.
    pub fn run(
        &self,
        variants: &[usize],
        jobs: usize,
        progress: &ProgressBar,
    ) -> Result<Vec<Row>, SweepError> {
        self.base.run_each(variants, jobs, progress, |&index, dir| {
            self.variant(index, dir)
        })
    }

    /// Writes variant `index`'s files into `dir` and runs it.
    fn variant(&self, index: usize, dir: &Path) -> Result<Row, SweepError> {
        let values = self.grid.values_at(index);
        Ok(match self.base.run_targets(dir, &self.targets, &values)? {
            VariantRun::Refused { reason, reach, .. } => Row::invalid(index, values, reason, reach),
            VariantRun::Ran(ran) => {
                let reach = ran.mission.model.reach();
                Row::ran(index, values, &ran.report, reach)
            }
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
