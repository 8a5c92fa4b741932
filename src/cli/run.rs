//! `firetwin run [SCENARIO] [--report FILE] [--log FILE] [--json] [--quiet] [--plant physics|model]`

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::CliError;
use firetwin::control_loop::log_csv::samples_csv;
use firetwin::fire::{Flame, ThermalImage};
use firetwin::mission::physics::MissionPlant;
use firetwin::mission::stage2::SprayStop;
use firetwin::mission::timeline::Stage;
use firetwin::mission::{Mission, Observer, StepView};
use firetwin::record::{Recorder, Target};
use firetwin::report::Report;

/// The shipped class 20A scenario, the paper's case.
pub const DEFAULT_SCENARIO: &str = "scenarios/class_20a.toml";

pub use firetwin::mission::physics::PlantKind;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (default: scenarios/class_20a.toml)
    pub scenario: Option<PathBuf>,
    /// Write the report as JSON to this file
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Print the report as JSON on stdout instead of the summary
    #[arg(long)]
    pub json: bool,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
    /// Which plant the controllers drive
    #[arg(long, value_enum, default_value = "physics")]
    pub plant: PlantKind,
    /// Write the control log as CSV to this file: one row per control period, with the
    /// chassis and arm references, measurements, errors, sideslip, torques and nozzle
    /// (columns: firetwin::control_loop::log_csv::COLUMNS)
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Save a Rerun recording to this file (written only if the run completes)
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Stream the recording to a running Rerun viewer
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = firetwin::record::DEFAULT_VIEWER_URL)]
    pub connect: Option<String>,
    /// Run N trials, each with its own seed drawn from the scenario's and every source of
    /// `[variation]` varied: passes / N with its 95 % Wilson interval and the spread of the
    /// main figures (`--report FILE` / `--json`: the trials as JSON; `--rrd FILE`: the
    /// spread and the pass probability as charts over the trials). Exit 0 once they ran
    #[arg(long, value_name = "N", conflicts_with_all = ["log", "connect"])]
    pub trials: Option<usize>,
    /// What the trials vary: every source of `[variation]` (`all`), or only what the
    /// scenario's own `[variation] vary` lists (`scenario`)
    #[arg(long, value_enum, default_value = "all", requires = "trials")]
    pub vary: VaryChoice,
    /// Trials run at the same time (default: one per core)
    #[arg(long, value_name = "N", requires = "trials")]
    pub jobs: Option<usize>,
}

/// What trials vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VaryChoice {
    /// Every source of `[variation]`.
    All,
    /// Only the sources the scenario's `[variation] vary` lists.
    Scenario,
}

/// Progress on stderr (simulated time and stage), and the recording if one was asked for.
struct Watchers {
    bar: Option<ProgressBar>,
    last_update: f64,
    recorders: Vec<Recorder>,
}

impl Observer for Watchers {
    fn stage(&mut self, t: f64, stage: Stage, message: &str) {
        if let Some(bar) = &self.bar {
            bar.set_message(format!("{stage}: {message}"));
        }
        for r in &mut self.recorders {
            r.stage(t, stage, message);
        }
    }
    fn step(&mut self, step: &StepView) {
        if step.t - self.last_update >= 0.05 {
            self.last_update = step.t;
            if let Some(bar) = &self.bar {
                bar.set_position((step.t * 1000.0) as u64);
            }
        }
        for r in &mut self.recorders {
            r.step(step);
        }
    }
    fn wants_frames(&self) -> bool {
        !self.recorders.is_empty()
    }
    fn camera(&mut self, t: f64, image: &ThermalImage, flames: &[Flame]) {
        for r in &mut self.recorders {
            r.camera(t, image, flames);
        }
    }
    fn stops(&mut self, t: f64, stops: &[SprayStop]) {
        for r in &mut self.recorders {
            r.stops(t, stops);
        }
    }
}

pub fn scenario_path(given: Option<&Path>) -> Result<PathBuf, CliError> {
    match given {
        Some(p) => Ok(p.to_path_buf()),
        None => super::defaults::shipped(DEFAULT_SCENARIO),
    }
}

pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let path = scenario_path(args.scenario.as_deref())?;
    check_outputs(args)?;
    if let Some(n) = args.trials {
        return run_trials(args, &path, n);
    }
    let mission = Mission::prepare(&path)?;
    let bar = (!args.quiet).then(|| {
        let bar = ProgressBar::new((mission.scenario.time.max_sim_s.get() * 1000.0) as u64);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} sim {pos:>6} ms {wide_msg}")
                .expect("a valid template"),
        );
        bar
    });
    // The plant is built (and its configuration checked) before any recording is opened, so
    // that a bad plant configuration leaves no file behind.
    let mut plant = MissionPlant::build(&mission, args.plant)?;
    let mut recorders = Vec::new();
    let rates = mission.scenario.record;
    for target in args
        .rrd
        .iter()
        .map(|f| Target::File(f.clone()))
        .chain(args.connect.iter().map(|u| Target::Connect(u.clone())))
    {
        match Recorder::start(target, &mission, rates) {
            Ok(r) => recorders.push(r),
            Err(e) => {
                recorders.into_iter().for_each(Recorder::abort);
                return Err(e.into());
            }
        }
    }
    let mut progress = Watchers {
        bar,
        last_update: f64::NEG_INFINITY,
        recorders,
    };
    let started = Instant::now();
    let outcome = plant.run(&mission, &mut progress);
    let plant_name = plant.kind().label();
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(bar) = &progress.bar {
        bar.finish_and_clear();
    }
    let report = Report::new(&mission, &outcome, plant_name, wall_s);
    let mut recorders = std::mem::take(&mut progress.recorders).into_iter();
    while let Some(mut recorder) = recorders.next() {
        recorder.log_sync(&report.timing_s.edges);
        match recorder.finish() {
            Ok(None) => {}
            Ok(Some(warning)) => eprintln!("firetwin: warning: {warning}"),
            Err(e) => {
                recorders.for_each(Recorder::abort);
                return Err(e.into());
            }
        }
    }
    let json = serde_json::to_string_pretty(&report).expect("the report serializes");
    // The report and the log land together or not at all.
    let log = args
        .log
        .as_ref()
        .map(|file| (file, samples_csv(&outcome.samples, outcome.stage1_samples)));
    let files: Vec<(&Path, &str)> = args
        .report
        .iter()
        .map(|f| (f.as_path(), json.as_str()))
        .chain(log.iter().map(|(f, text)| (f.as_path(), text.as_str())))
        .collect();
    super::write_all_atomically(&files)?;
    if args.json {
        super::emit(&format!("{json}\n"))?;
    } else {
        super::emit(&report.summary())?;
    }
    Ok(ExitCode::from(report.exit_code()))
}

/// `run --trials N`: the trials' summary (or JSON), exit 0 once they ran.
fn run_trials(args: &Args, path: &Path, n: usize) -> Result<ExitCode, CliError> {
    if !(1..=100_000).contains(&n) {
        return Err(CliError::BadArgument {
            flag: "--trials",
            problem: format!("{n} is not a number of trials in 1..=100000"),
        });
    }
    let jobs = super::jobs(args.jobs)?;
    let trials = firetwin::trials::Trials::new(path, n, args.plant, args.vary == VaryChoice::All)?;
    // Opened before the trials run: a path that cannot be written is refused first.
    let chart = args
        .rrd
        .as_deref()
        .map(|file| firetwin::record::trials_chart::create(file, &trials.definition))
        .transpose()?;
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(n as u64).with_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} trials, eta {eta}",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        )
    };
    let result = trials.run(jobs, &progress)?;
    progress.finish_and_clear();
    if let Some(chart) = chart {
        firetwin::record::trials_chart::write(chart, &result)?;
    }
    let json = result.to_json();
    if let Some(file) = &args.report {
        write_atomically(file, &json)?;
    }
    if args.json {
        super::emit(&json)?;
    } else {
        super::emit(&result.text())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The output files are checked before anything runs, so that a mistyped directory costs no
/// run and leaves no recording behind: each must lie in an existing directory, and no two
/// may be the same file.
fn check_outputs(args: &Args) -> Result<(), CliError> {
    let outputs = [
        ("--report", &args.report),
        ("--log", &args.log),
        ("--rrd", &args.rrd),
    ];
    let given: Vec<(&'static str, &PathBuf)> = outputs
        .iter()
        .filter_map(|(flag, file)| file.as_ref().map(|f| (*flag, f)))
        .collect();
    for (k, (flag, file)) in given.iter().enumerate() {
        if let Some(dir) = super::missing_dir(file) {
            return Err(CliError::BadArgument {
                flag,
                problem: format!(
                    "{}: the directory {} does not exist",
                    file.display(),
                    dir.display()
                ),
            });
        }
        if let Some((other, _)) = given[..k].iter().find(|(_, f)| f == file) {
            return Err(CliError::BadArgument {
                flag,
                problem: format!("{} is also the {other} file", file.display()),
            });
        }
    }
    Ok(())
}

/// Writes next to the target and renames (see [`firetwin::interrupt::write_atomically`]).
pub fn write_atomically(file: &Path, text: &str) -> Result<(), CliError> {
    super::write_all_atomically(&[(file, text)])
}
