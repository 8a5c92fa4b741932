//! `firetwin calibrate SCENARIO --label "27A 183B" [--trials N] --out POWDER.toml [--plant P]
//! [--vary all|scenario] [--jobs N] [--quiet]`
//!
//! Exit code 0 once the powder file is written, 2 when the label cannot be earned within the
//! dose bounds, or on bad input (the label, the scenario, `--out`), with no file written.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::CliError;
use firetwin::calibrate::{calibrate, Request};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario whose extinguisher, robot and powder are calibrated (its powder file, or the
    /// shipped one, is the starting point; its comments are kept)
    pub scenario: PathBuf,
    /// The real label the extinguisher carries, e.g. "27A 183B" (one class or both; each
    /// rating a rung of the standard's ladder)
    #[arg(long)]
    pub label: String,
    /// Trials per rung (the standard's rule takes two of the first three)
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub trials: usize,
    /// The powder file to write (only once the fit is found)
    #[arg(long, value_name = "POWDER.toml")]
    pub out: PathBuf,
    /// What the trials vary: every source of `[variation]` (`all`), or only what the
    /// scenario's own `[variation] vary` lists (`scenario`)
    #[arg(long, value_enum, default_value = "all")]
    pub vary: super::run::VaryChoice,
    /// Which plant the trials run on
    #[arg(long, value_enum, default_value = "physics")]
    pub plant: firetwin::mission::physics::PlantKind,
    /// Trials run at the same time (default: one per core)
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// No progress lines on stderr
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let jobs = super::jobs(args.jobs)?;
    if !(1..=100).contains(&args.trials) {
        return Err(CliError::BadArgument {
            flag: "--trials",
            problem: format!("{} is not a number of trials in 1..=100", args.trials),
        });
    }
    if let Some(dir) = super::missing_dir(&args.out) {
        return Err(CliError::BadArgument {
            flag: "--out",
            problem: format!("the folder {} does not exist", dir.display()),
        });
    }
    let started = Instant::now();
    let quiet = args.quiet;
    let progress = move |line: &str| {
        if !quiet {
            eprintln!(
                "firetwin: calibrate: {:7.1} s  {line}",
                started.elapsed().as_secs_f64()
            );
        }
    };
    let fit = calibrate(
        &Request {
            scenario: &args.scenario,
            label: &args.label,
            trials: args.trials,
            plant: args.plant,
            vary_all: args.vary == super::run::VaryChoice::All,
            jobs,
        },
        &progress,
    )?;
    super::write_all_atomically(&[(args.out.as_path(), fit.powder_text.as_str())])?;
    println!(
        "firetwin calibrate: {} — label {}, {} trial(s) a rung",
        args.scenario.display(),
        args.label,
        args.trials
    );
    for c in &fit.classes {
        println!(
            "  {}: {}{} stands and the next rung falls for {} in [{:.4}, {:.4}] kg/m²; shipped {:.4} (the middle), {} probes",
            c.class,
            c.rating,
            c.class,
            c.fitted.key,
            c.fitted.low,
            c.fitted.high,
            c.fitted.value,
            c.probes.len()
        );
    }
    println!(
        "  the whole ladder at the shipped values: {}",
        firetwin::rate::rating_text(&fit.check)
    );
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
