//! `firetwin check [PATH…] [--junit FILE] [--markdown FILE] [--bless] [--jobs N] [--plant P]
//! [--quiet]`
//!
//! Exit code 0 when every verdict and figure is inside its band, 1 when any is outside
//! (REGRESSED or IMPROVED: an improvement is accepted with `--bless`, not silently), 2 on bad
//! input (an expect file that does not parse, a malformed band, an unknown figure, a path that
//! is neither a scenario, an expect file nor a folder). With `--bless` the regression values
//! are rewritten from the run and the exit code is 1 only if a specification limit is broken.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::CliError;
use firetwin::check::{self, bless, junit, markdown, FigureCheck, Status};

/// The shipped scenarios.
pub const DEFAULT_DIR: &str = "scenarios";

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario files, expect files or folders (default: scenarios/)
    pub paths: Vec<PathBuf>,
    /// Write a JUnit XML file: one testcase per scenario and plant
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Write the runs' figures as a Markdown page (docs/status.md): one row per scenario and
    /// plant, the paper's case beside the paper
    #[arg(long, value_name = "FILE")]
    pub markdown: Option<PathBuf>,
    /// Rewrite the expected regression values from this run (tolerances kept)
    #[arg(long)]
    pub bless: bool,
    /// Runs at the same time (default: one per core)
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Check only this plant's expectations (default: every plant each file names)
    #[arg(long, value_enum)]
    pub plant: Option<firetwin::mission::physics::PlantKind>,
    /// No closing line on stderr
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let jobs = super::jobs(args.jobs)?;
    for (flag, file) in [("--junit", &args.junit), ("--markdown", &args.markdown)] {
        if let Some(file) = file.as_deref().filter(|f| super::missing_dir(f).is_some()) {
            return Err(CliError::BadArgument {
                flag,
                problem: format!(
                    "{}: the folder does not exist (the check would run for nothing)",
                    file.display()
                ),
            });
        }
    }
    let paths = if args.paths.is_empty() {
        vec![super::defaults::shipped(DEFAULT_DIR)?]
    } else {
        args.paths.clone()
    };
    let mut selection = check::select(&paths)?;
    if let Some(plant) = args.plant {
        selection.only(plant);
    }
    let started = Instant::now();
    let result = check::run(selection, jobs)?;
    let unknown = result.unknown_figures();
    if !unknown.is_empty() {
        for e in &unknown[1..] {
            eprintln!("firetwin: error: {e}");
        }
        return Err(check::CheckError::Expect(unknown[0].clone()).into());
    }
    print!("{}", result.table());
    print!("{}", result.summary());
    if let Some(file) = &args.junit {
        bless::write_atomically(file, &junit::to_xml(&result))?;
    }
    if let Some(file) = &args.markdown {
        bless::write_atomically(file, &markdown::to_markdown(&result))?;
    }
    let mut inside = result.all_inside();
    if args.bless {
        let changes = bless::bless(&result)?;
        if changes.is_empty() {
            println!("bless: nothing changed");
        }
        for c in &changes {
            println!("bless: {c}");
        }
        // What bless cannot accept: a broken specification limit, a refusal it did not write.
        inside = result.cases.iter().all(|c| {
            c.outside().all(|r| match &r.source {
                Some((f, _)) => matches!(f.check, FigureCheck::Regression { .. }),
                None => !matches!(c.ran, check::Ran::Refused(_)) || r.status == Status::Ok,
            })
        });
    }
    if !args.quiet {
        eprintln!(
            "firetwin: check: {} run(s) in {:.1} s with {jobs} job(s)",
            result.cases.len(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(if inside {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
