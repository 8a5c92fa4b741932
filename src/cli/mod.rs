//! Command-line commands. Exit codes: 0 ran (and passed), 1 the mission verdict is fail,
//! 2 bad input or usage.

mod calibrate;
mod check;
mod completions;
mod defaults;
mod dynamics;
mod identify;
mod inspect;
mod optimize;
mod rate;
mod reference;
pub mod run;
mod sweep;
mod track_theory;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use firetwin::robot::{RobotModel, DEFAULT_URDF};

#[derive(Debug, Parser)]
#[command(
    name = "firetwin",
    version,
    about = "Digital twin of a mobile manipulator for fire-extinguisher testing"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Arm geometry derived from the URDF, joint limits, reach and workspace.
    #[command(after_help = "Example:\n  firetwin inspect --point A=2.0,0.5,1.1,0 --json")]
    Inspect(inspect::Args),
    /// M, C, G and the static torque at one state, in paper coordinates.
    #[command(after_help = "Example:\n  firetwin dynamics --q 0,0.5,-0.2,0 --payload 1.5 --json")]
    Dynamics(dynamics::Args),
    /// Run a scenario: Stage I, Stage II, the verdict and the report.
    #[command(
        after_help = "Example:\n  firetwin run scenarios/class_20a.toml --rrd class_20a.rrd --report report.json"
    )]
    Run(run::Args),
    /// Run many variants of a scenario: URDF dimensions, masses and scenario values.
    #[command(
        after_help = "Example:\n  firetwin sweep scenarios/class_20a.toml --set arm.a3=1.5:1.9:5 --set chassis.speed_mps=0.8:0.9:3 --out sweep.csv"
    )]
    Sweep(sweep::Args),
    /// Join the JSON files of a sharded sweep into the unsharded result.
    #[command(
        after_help = "Example:\n  firetwin sweep-merge shard-1.json shard-2.json --out sweep.csv"
    )]
    SweepMerge(sweep::MergeArgs),
    /// Search URDF dimensions, masses and scenario values for the best design that passes
    /// the given fires (argmin's particle swarm; writes the trace and the best URDF).
    #[command(
        after_help = "Example:\n  firetwin optimize scenarios/class_13a.toml --vary arm.a2=0.8:1.2 --vary arm.a3=1.4:2.0 --objective link_length_sum --plant model --budget 16 --out a2a3.csv"
    )]
    Optimize(optimize::Args),
    /// Scenario regression: run every scenario with a NAME.expect.toml and compare.
    #[command(
        after_help = "Example:\n  firetwin check scenarios/class_20a.toml --junit check-results.xml"
    )]
    Check(check::Args),
    /// The standard's rating ladder for the scenario's extinguisher ("27A 89B").
    #[command(
        after_help = "Example:\n  firetwin rate scenarios/class_20a.toml --plant model --class both"
    )]
    Rate(rate::Args),
    /// Fit the powder's knock-down doses so that the scenario's extinguisher earns one real
    /// label ("27A 183B"), and write the powder file with the range that earns it.
    #[command(
        after_help = "Example:\n  firetwin calibrate scenarios/unit_6kg.toml --label \"27A 183B\" --trials 3 --out my_powder.toml"
    )]
    Calibrate(calibrate::Args),
    /// Identify the tracked chassis' slip model from steady circles on the Rapier plant.
    #[command(
        after_help = "Example:\n  firetwin identify-slip scenarios/class_20a.toml --out urdf/fire_manipulator.slip.toml"
    )]
    IdentifySlip(identify::Args),
    /// The track force model and the Rapier plant against skid-steer theory (Wong).
    #[command(after_help = "Example:\n  firetwin track-theory --markdown docs/track-theory.md")]
    TrackTheory(track_theory::Args),
    /// Write the references generated from the code: the scenario keys, the scenario file's
    /// JSON Schema, the man pages.
    #[command(
        after_help = "Example:\n  firetwin reference scenario --markdown docs/scenario-keys.md",
        subcommand
    )]
    Reference(reference::Reference),
    /// Print a shell completion script (bash, zsh or fish).
    #[command(
        after_help = "Example:\n  firetwin completions bash > ~/.local/share/bash-completion/completions/firetwin"
    )]
    Completions(completions::Args),
}

/// A failure that ends the command with exit code 2.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Robot(#[from] firetwin::robot::RobotError),
    #[error(transparent)]
    Mission(#[from] firetwin::mission::MissionError),
    #[error(transparent)]
    Record(#[from] firetwin::record::RecordError),
    #[error(transparent)]
    Check(#[from] firetwin::check::CheckError),
    #[error(transparent)]
    Sweep(#[from] firetwin::sweep::SweepError),
    #[error(transparent)]
    Rate(#[from] firetwin::rate::RateError),
    #[error(transparent)]
    Trials(#[from] firetwin::trials::TrialsError),
    #[error(transparent)]
    Optimize(#[from] firetwin::optimize::OptimizeError),
    #[error(transparent)]
    Calibrate(#[from] firetwin::calibrate::CalibrateError),
    #[error("{flag}: {problem}")]
    BadArgument { flag: &'static str, problem: String },
    #[error("cannot write to stdout: {0}")]
    Stdout(#[source] std::io::Error),
    #[error("cannot write {file}: {source}")]
    Write {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

pub fn execute(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command {
        Command::Inspect(args) => inspect::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Dynamics(args) => dynamics::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Run(args) => run::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::SweepMerge(args) => sweep::merge(&args),
        Command::Optimize(args) => optimize::run(&args),
        Command::Check(args) => check::run(&args),
        Command::Rate(args) => rate::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::IdentifySlip(args) => identify::run(&args).map(|()| ExitCode::SUCCESS),
        Command::TrackTheory(args) => track_theory::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Reference(which) => reference::run(&which).map(|()| ExitCode::SUCCESS),
        Command::Completions(args) => completions::run(&args).map(|()| ExitCode::SUCCESS),
    }
}

/// The URDF to use: the one given, else the shipped one (from the current folder, or the
/// built-in copy).
pub fn urdf_path(given: Option<&Path>) -> Result<PathBuf, CliError> {
    match given {
        Some(p) => Ok(p.to_path_buf()),
        None => defaults::shipped(DEFAULT_URDF),
    }
}

pub fn load_robot(given: Option<&Path>) -> Result<RobotModel, CliError> {
    Ok(RobotModel::load(urdf_path(given)?)?)
}

/// `--jobs N`: at least 1; without it, one per core.
/// The directory an output file is to be written in, when it does not exist (checked before
/// a command does its work, so that a mistyped path costs nothing).
pub fn missing_dir(file: &Path) -> Option<&Path> {
    file.parent()
        .filter(|d| !d.as_os_str().is_empty() && !d.is_dir())
}

/// [`firetwin::interrupt::write_all_atomically`], its failure naming the file.
pub fn write_all_atomically(files: &[(&Path, &str)]) -> Result<(), CliError> {
    firetwin::interrupt::write_all_atomically(files).map_err(|(file, source)| CliError::Write {
        file: file.to_path_buf(),
        source,
    })
}

pub fn jobs(given: Option<usize>) -> Result<usize, CliError> {
    match given {
        Some(0) => Err(CliError::BadArgument {
            flag: "--jobs",
            problem: "must be at least 1".into(),
        }),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// Parses `a,b,c,d` into exactly `N` finite numbers.
pub fn parse_numbers<const N: usize>(flag: &'static str, text: &str) -> Result<[f64; N], CliError> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    if values.len() != N {
        return Err(CliError::BadArgument {
            flag,
            problem: format!(
                "expected {N} comma-separated numbers, found {}",
                values.len()
            ),
        });
    }
    let mut out = [0.0; N];
    for (slot, v) in out.iter_mut().zip(values) {
        *slot = v
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| CliError::BadArgument {
                flag,
                problem: format!("'{v}' is not a finite number"),
            })?;
    }
    Ok(out)
}

/// Prints JSON to stdout (see [`emit`]).
fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    let mut text = serde_json::to_string_pretty(value).expect("report types serialize");
    text.push('\n');
    emit(&text)
}

/// Writes a command's output to stdout. A reader that went away (`… | head`) ends the
/// output quietly, as Unix tools do: the rest is not written and the command ends with the
/// exit code it would have had. Any other failure to write is an error (exit 2).
pub fn emit(text: &str) -> Result<(), CliError> {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Stdout(e)),
        _ => Ok(()),
    }
}

/// `writeln!` into a `String` buffer (the command's output, written by [`emit`]).
macro_rules! outln {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        writeln!($out, $($arg)*).expect("writing to a String cannot fail")
    }};
}
pub(crate) use outln;
