//! `firetwin sweep SCENARIO --set KEY=FROM:TO:N … [--jobs N] [--shard I/N] [--out FILE …]`
//! and `firetwin sweep-merge SHARD.json … [--out FILE …]`.
//!
//! Exit code 0 when the sweep ran, whatever the variants' verdicts (they are the result, in
//! the rows; a batch scheduler must not count a sweep with failing designs as a failed job),
//! 2 on bad input. Output files are written only at the end.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::run::write_atomically;
use super::CliError;
use crate::sweep::shard::{self, Shard};
use crate::sweep::table::{RowVerdict, SweepFile};
use crate::sweep::{Sweep, SweepError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file the variants start from
    pub scenario: PathBuf,
    /// N values from FROM to TO, both included. KEY is a URDF dimension (arm.a1 … arm.a5,
    /// arm.d1, arm.y5p, chassis.track_gauge; metres), a link mass (mass.LINK; kg) or a
    /// scenario value by its TOML path (chassis.speed_mps, fire.rating). Repeat for the
    /// cartesian product.
    #[arg(long = "set", value_name = "KEY=FROM:TO:N", required = true)]
    pub set: Vec<String>,
    /// Variants run at the same time (default: one per core)
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only shard I of N: the variants whose index ≡ I − 1 (mod N)
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Write the rows to FILE: `.json` (with the sweep's definition; sweep-merge reads it)
    /// or `.csv`; repeat for both. Without it, CSV on stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Vec<PathBuf>,
    /// Also write the results as charts to a Rerun recording: each figure against each swept
    /// axis (pick the axis in the viewer's timeline menu)
    #[arg(long, value_name = "FILE.rrd")]
    pub rrd: Option<PathBuf>,
    /// No progress bar and no closing line on stderr
    #[arg(long)]
    pub quiet: bool,
    /// Which plant the variants run on (`model`: the paper's equations, for fast design
    /// loops)
    #[arg(long, value_enum, default_value = "physics")]
    pub plant: crate::mission::physics::PlantKind,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' JSON files (`firetwin sweep … --shard I/N --out FILE.json`)
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Write the merged rows to FILE (`.json` or `.csv`); without it, CSV on stdout
    #[arg(long, value_name = "FILE")]
    pub out: Vec<PathBuf>,
}

#[derive(Debug, Clone, Copy)]
enum Format {
    Json,
    Csv,
}

fn formats(outs: &[PathBuf]) -> Result<Vec<(PathBuf, Format)>, CliError> {
    outs.iter()
        .map(|file| {
            let format = match file.extension().and_then(|e| e.to_str()) {
                Some("json") => Format::Json,
                Some("csv") => Format::Csv,
                _ => {
                    return Err(CliError::BadArgument {
                        flag: "--out",
                        problem: format!("{}: the name must end in .json or .csv", file.display()),
                    })
                }
            };
            Ok((file.clone(), format))
        })
        .collect()
}

fn write(result: &SweepFile, outs: &[(PathBuf, Format)]) -> Result<(), CliError> {
    if outs.is_empty() {
        super::emit(&result.to_csv())?;
    }
    for (file, format) in outs {
        let text = match format {
            Format::Json => result.to_json(),
            Format::Csv => result.to_csv(),
        };
        write_atomically(file, &text)?;
    }
    Ok(())
}

pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let outs = formats(&args.out)?;
    let jobs = super::jobs(args.jobs)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let sweep = Sweep::new(&args.scenario, &args.set, args.plant)?;
    let variants = match shard {
        Some(s) => s.variants(sweep.count()),
        None => (0..sweep.count()).collect(),
    };
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(variants.len() as u64).with_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} variants, eta {eta}",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        )
    };
    let started = Instant::now();
    let rows = sweep.run(&variants, jobs, &progress)?;
    progress.finish_and_clear();
    if !args.quiet {
        let count = |v: RowVerdict| rows.iter().filter(|r| r.verdict == v).count();
        eprintln!(
            "firetwin: sweep: {} of {} variants ({} pass, {} fail, {} invalid) in {:.2} s with {jobs} job(s)",
            rows.len(),
            sweep.count(),
            count(RowVerdict::Pass),
            count(RowVerdict::Fail),
            count(RowVerdict::Invalid),
            started.elapsed().as_secs_f64()
        );
    }
    let result = SweepFile {
        sweep: sweep.definition.clone(),
        shard,
        rows,
    };
    write(&result, &outs)?;
    if let Some(file) = &args.rrd {
        crate::record::sweep_chart::write(file, &result)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn read_piece(file: &Path) -> Result<SweepFile, SweepError> {
    let text = std::fs::read_to_string(file).map_err(|source| SweepError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| SweepError::Merge {
        file: file.to_path_buf(),
        problem: format!("not a sweep's JSON file: {e}"),
    })
}

pub fn merge(args: &MergeArgs) -> Result<ExitCode, CliError> {
    let outs = formats(&args.out)?;
    let pieces = args
        .shards
        .iter()
        .map(|f| read_piece(f).map(|p| (f.clone(), p)))
        .collect::<Result<Vec<_>, _>>()?;
    let merged = shard::merge(pieces)?;
    write(&merged, &outs)?;
    Ok(ExitCode::SUCCESS)
}
