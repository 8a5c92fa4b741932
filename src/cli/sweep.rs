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

use super::outln;
use super::run::write_atomically;
use super::CliError;
use firetwin::sweep::shard::{self, Shard};
use firetwin::sweep::slurm::{self, ShardState};
use firetwin::sweep::table::{Definition, RowVerdict, SweepFile};
use firetwin::sweep::{Sweep, SweepError};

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
    pub plant: firetwin::mission::physics::PlantKind,
    /// Do not run here: submit the sweep to Slurm as a job array of --shards tasks and a
    /// merge job, all files under DIR (the merged result in DIR/sweep.csv and
    /// DIR/sweep.json). Run the same command again to redo only the shards whose file is
    /// missing or not this sweep's.
    #[arg(long, value_name = "DIR", requires = "shards", conflicts_with_all = ["shard", "out"])]
    pub slurm: Option<PathBuf>,
    /// With --slurm: the number of array tasks, one shard each
    #[arg(long, value_name = "N", requires = "slurm")]
    pub shards: Option<usize>,
    /// With --slurm: an option for sbatch on both jobs (`--sbatch=--partition=long`); repeat
    #[arg(
        long = "sbatch",
        value_name = "OPTION",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    pub sbatch: Vec<String>,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' JSON files (`firetwin sweep … --shard I/N --out FILE.json`)
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Write the merged rows to FILE (`.json` or `.csv`); without it, CSV on stdout
    #[arg(long, value_name = "FILE")]
    pub out: Vec<PathBuf>,
    /// The sweep's definition (`DIR/definition.json` of `sweep --slurm DIR`): every shard
    /// must be of that sweep
    #[arg(long, value_name = "FILE")]
    pub definition: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy)]
pub(super) enum Format {
    Json,
    Csv,
}

pub(super) fn formats(outs: &[PathBuf]) -> Result<Vec<(PathBuf, Format)>, CliError> {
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
    if let Some(dir) = &args.slurm {
        return slurm(args, dir);
    }
    let jobs = super::jobs(args.jobs)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let sweep = Sweep::new(&args.scenario, &args.set, args.plant)?;
    // Opened before the sweep runs: a path that cannot be written is refused first.
    let chart = args
        .rrd
        .as_deref()
        .map(|file| firetwin::record::sweep_chart::create(file, &sweep.definition))
        .transpose()?;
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
    if let Some(chart) = chart {
        firetwin::record::sweep_chart::write(chart, &result)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn read_piece(file: &Path) -> Result<SweepFile, SweepError> {
    let text = std::fs::read_to_string(file).map_err(|source| match source.kind() {
        // A shard whose task failed or was cancelled: say so, with the file.
        std::io::ErrorKind::NotFound => SweepError::Merge {
            file: file.to_path_buf(),
            problem: "missing: the shard has not run (or its task failed)".into(),
        },
        _ => SweepError::Io {
            file: file.to_path_buf(),
            source,
        },
    })?;
    serde_json::from_str(&text).map_err(|e| SweepError::Merge {
        file: file.to_path_buf(),
        problem: format!("not a sweep's JSON file: {e}"),
    })
}

pub fn merge(args: &MergeArgs) -> Result<ExitCode, CliError> {
    let outs = formats(&args.out)?;
    let reference = args
        .definition
        .as_deref()
        .map(read_definition)
        .transpose()?;
    let pieces = args
        .shards
        .iter()
        .map(|f| read_piece(f).map(|p| (f.clone(), p)))
        .collect::<Result<Vec<_>, _>>()?;
    let merged = shard::merge(pieces, reference.as_ref())?;
    write(&merged, &outs)?;
    Ok(ExitCode::SUCCESS)
}

fn read_definition(file: &Path) -> Result<Definition, SweepError> {
    let text = std::fs::read_to_string(file).map_err(|source| SweepError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| SweepError::Merge {
        file: file.to_path_buf(),
        problem: format!("not a sweep's definition (--definition): {e}"),
    })
}

/// `--slurm DIR --shards N`: writes the scripts, finds the shards still to do, submits
/// them as one array and the merge after it. Nothing runs here.
fn slurm(args: &Args, dir: &Path) -> Result<ExitCode, CliError> {
    let count = args.shards.expect("clap requires --shards with --slurm");
    let bad = |flag: &'static str, problem: String| CliError::BadArgument { flag, problem };
    if count == 0 {
        return Err(bad("--shards", "must be at least 1".into()));
    }
    // Each array task asks Slurm for --jobs CPUs and runs that many variants at a time.
    let jobs = args.jobs.map_or(Ok(1), |j| super::jobs(Some(j)))?;
    let sweep = Sweep::new(&args.scenario, &args.set, args.plant)?;
    if count > sweep.count() {
        return Err(bad(
            "--shards",
            format!(
                "{count} shards for {} variants: some would be empty",
                sweep.count()
            ),
        ));
    }
    let write_err = |file: &Path| {
        let file = file.to_path_buf();
        move |source| CliError::Write { file, source }
    };
    let created = !dir.exists();
    for sub in ["shards", "logs"] {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).map_err(write_err(&d))?;
    }
    let dir = std::fs::canonicalize(dir).map_err(write_err(dir))?;
    let cwd = std::env::current_dir().map_err(write_err(Path::new(".")))?;
    let exe = std::env::current_exe().map_err(write_err(Path::new("firetwin")))?;

    let queued = slurm::still_queued(&dir)?;
    if !queued.is_empty() {
        if created {
            let _ = std::fs::remove_dir_all(&dir);
        }
        return Err(bad(
            "--slurm",
            format!(
                "{}: the last submission still has jobs in Slurm ({}); wait for them or scancel them, then submit again",
                dir.display(),
                queued.join(", ")
            ),
        ));
    }
    let mut todo = Vec::new();
    let mut stale = Vec::new();
    for index in 1..=count {
        let shard = Shard { index, count };
        let file = slurm::shard_file(&dir, shard);
        match slurm::shard_state(&file, &sweep.definition, shard) {
            ShardState::Done => {}
            ShardState::Missing => todo.push(index),
            ShardState::Stale(why) => {
                todo.push(index);
                stale.push(format!("{}: {why}", file.display()));
            }
        }
    }

    let mut sweep_args = vec![args.scenario.display().to_string()];
    for set in &args.set {
        sweep_args.push("--set".into());
        sweep_args.push(set.clone());
    }
    let plant = clap::ValueEnum::to_possible_value(&args.plant).expect("plants have names");
    sweep_args.extend([
        "--plant".to_string(),
        plant.get_name().to_string(),
        "--jobs".into(),
        jobs.to_string(),
    ]);
    let scripts = slurm::scripts(&exe, &sweep_args, &dir, count);
    let shard_script = dir.join("shard.sbatch");
    let merge_script = dir.join("merge.sbatch");
    let definition = dir.join("definition.json");
    let mut def_json =
        serde_json::to_string_pretty(&sweep.definition).expect("definitions serialize");
    def_json.push('\n');
    for (file, text) in [
        (&shard_script, &scripts.shard),
        (&merge_script, &scripts.merge),
        (&definition, &def_json),
    ] {
        write_atomically(file, text)?;
    }
    // A merged result of an earlier submission is not this one's.
    for old in ["sweep.csv", "sweep.json"] {
        let _ = std::fs::remove_file(dir.join(old));
    }

    let common = |name: &str, log: &str| {
        let mut a = vec![
            format!("--job-name={name}"),
            format!("--chdir={}", cwd.display()),
            format!("--output={}", dir.join("logs").join(log).display()),
        ];
        a.extend(args.sbatch.iter().cloned());
        a
    };
    let mut submitted = Vec::new();
    let array = if todo.is_empty() {
        None
    } else {
        let mut a = common("firetwin-sweep", "shard-%a.log");
        a.push(format!("--array={}", slurm::array_spec(&todo)));
        a.push(format!("--cpus-per-task={jobs}"));
        a.push(shard_script.display().to_string());
        match slurm::sbatch(&a) {
            Ok(id) => Some(id),
            Err(e) => {
                if created {
                    let _ = std::fs::remove_dir_all(&dir);
                }
                return Err(e.into());
            }
        }
    };
    if let Some(id) = array {
        submitted.push(id);
        record(&dir, &submitted)?;
    }
    let mut m = common("firetwin-sweep-merge", "merge.log");
    if let Some(id) = array {
        m.push(format!("--dependency=afterok:{id}"));
        // A cancelled or failed shard: the merge leaves the queue instead of waiting.
        m.push("--kill-on-invalid-dep=yes".into());
    }
    m.push(merge_script.display().to_string());
    let merge_id = slurm::sbatch(&m).map_err(|e| match array {
        Some(id) => CliError::Sweep(SweepError::Usage(format!(
            "{e} (the array job {id} is submitted: scancel {id} before submitting again)"
        ))),
        None => e.into(),
    })?;
    submitted.push(merge_id);
    record(&dir, &submitted)?;

    let mut out = String::new();
    let done = count - todo.len();
    outln!(
        out,
        "firetwin: sweep --slurm: {} variants in {count} shards under {}: {} to run, {done} done",
        sweep.count(),
        dir.display(),
        todo.len()
    );
    if !args.quiet {
        for line in &stale {
            eprintln!("firetwin: sweep --slurm: redoing {line}");
        }
    }
    if let Some(id) = array {
        outln!(
            out,
            "array job {id}: shards {} (logs in {})",
            slurm::array_spec(&todo),
            dir.join("logs").display()
        );
    }
    outln!(
        out,
        "merge job {merge_id}{}: {} and {}",
        if array.is_some() { " after it" } else { "" },
        dir.join("sweep.csv").display(),
        dir.join("sweep.json").display()
    );
    super::emit(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// The job ids of this submission, so that the next one can see whether they still run.
fn record(dir: &Path, ids: &[u64]) -> Result<(), CliError> {
    let text: String = ids.iter().map(|id| format!("{id}\n")).collect();
    write_atomically(&dir.join("submitted"), &text)
}
