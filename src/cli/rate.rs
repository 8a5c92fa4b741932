//! `firetwin rate [SCENARIO] [--class A|B|both] [--ratings N,…] [--plant P] [--jobs N]
//! [--out FILE …] [--rrd FILE] [--quiet]`
//!
//! Exit code 0 once the ladder ran, whatever its verdicts (they are the result), 2 on bad
//! input: the scenario (parse error, unknown field, a value `run` refuses whatever the fire),
//! `--ratings`, `--jobs`, `--out` or `--rrd` (a file that cannot be created), before anything
//! runs and with no output file.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::sweep::{formats, Format};
use super::CliError;
use firetwin::fire::FireClass;
use firetwin::rate::{ladder, Rate, RungVerdict};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ClassChoice {
    #[value(name = "A", alias = "a")]
    A,
    #[value(name = "B", alias = "b")]
    B,
    Both,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario whose extinguisher, robot and settings every rung uses; only `[fire] class`
    /// and `rating` change (default: scenarios/class_20a.toml)
    pub scenario: Option<PathBuf>,
    /// Which ladder: the class A cribs, the class B trays, or both (default: the scenario's
    /// own fire class)
    #[arg(long, value_enum)]
    pub class: Option<ClassChoice>,
    /// Only these rungs of the standard's ladder, e.g. `13,21,27` (default: every rung —
    /// A: 5 8 13 21 27 34 43 55, B: 8 13 21 34 55 70 89 113 144 183 233; the paper's 20A and
    /// the ISO 11601 sizes are run with `firetwin run`)
    #[arg(long, value_name = "N,…", value_delimiter = ',')]
    pub ratings: Option<Vec<u32>>,
    /// Trials per rung, each with its own seed; a rung stands when two of its first three
    /// are put out (the standard's rule). From 5 trials each rung's pass probability is
    /// given with its 95 % Wilson interval
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub trials: usize,
    /// What the trials vary: every source of `[variation]` (`all`), or only what the
    /// scenario's own `[variation] vary` lists (`scenario`)
    #[arg(long, value_enum, default_value = "all")]
    pub vary: super::run::VaryChoice,
    /// Rungs run at the same time (default: one per core)
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Write the table to FILE: `.json` (with the ratings and the definition) or `.csv`;
    /// repeat for both
    #[arg(long, value_name = "FILE")]
    pub out: Vec<PathBuf>,
    /// Also write the rows as charts to a Rerun recording: each rung's figures (times,
    /// agent, cells still burning, verdict) against its rating, one series per class
    #[arg(long, value_name = "FILE.rrd")]
    pub rrd: Option<PathBuf>,
    /// No progress bar and no closing line on stderr
    #[arg(long)]
    pub quiet: bool,
    /// Which plant the rungs run on (`model`: the paper's equations, for fast design loops)
    #[arg(long, value_enum, default_value = "physics")]
    pub plant: firetwin::mission::physics::PlantKind,
}

pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let outs = formats(&args.out)?;
    let jobs = super::jobs(args.jobs)?;
    let path = super::run::scenario_path(args.scenario.as_deref())?;
    let classes = match args.class {
        Some(ClassChoice::A) => vec![FireClass::A],
        Some(ClassChoice::B) => vec![FireClass::B],
        Some(ClassChoice::Both) => vec![FireClass::A, FireClass::B],
        // Without --class the scenario's own fire class chooses the ladder.
        None => vec![
            firetwin::scenario::Scenario::load(&path)
                .map_err(firetwin::sweep::SweepError::from)?
                .fire
                .class,
        ],
    };
    let rungs =
        ladder(&classes, args.ratings.as_deref()).map_err(|problem| CliError::BadArgument {
            flag: "--ratings",
            problem,
        })?;
    if !(1..=10_000).contains(&args.trials) {
        return Err(CliError::BadArgument {
            flag: "--trials",
            problem: format!("{} is not a number of trials in 1..=10000", args.trials),
        });
    }
    let rate = Rate::new(
        &path,
        rungs,
        args.plant,
        args.trials,
        args.vary == super::run::VaryChoice::All,
    )?;
    // Opened before the rungs run: a path that cannot be written is refused first.
    let chart = args
        .rrd
        .as_deref()
        .map(|file| firetwin::record::rate_chart::create(file, &rate.definition))
        .transpose()?;
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(rate.missions() as u64).with_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} trials, eta {eta}",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        )
    };
    let started = Instant::now();
    let result = rate.run(jobs, &progress)?;
    progress.finish_and_clear();
    if !args.quiet {
        let count = |v: RungVerdict| result.rows.iter().filter(|r| r.verdict == v).count();
        eprintln!(
            "firetwin: rate: {} rungs, {} trials ({} pass, {} fail, {} refused) in {:.2} s with {jobs} job(s)",
            result.rungs.len(),
            result.rows.len(),
            count(RungVerdict::Pass),
            count(RungVerdict::Fail),
            count(RungVerdict::Refused),
            started.elapsed().as_secs_f64()
        );
    }
    for (file, format) in &outs {
        let text = match format {
            Format::Json => result.to_json(),
            Format::Csv => result.to_csv(),
        };
        super::run::write_atomically(file, &text)?;
    }
    if let Some(chart) = chart {
        firetwin::record::rate_chart::write(chart, &result)?;
    }
    super::emit(&result.text())?;
    Ok(ExitCode::SUCCESS)
}
