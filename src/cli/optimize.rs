//! `firetwin optimize SCENARIO… --vary KEY=LO:HI … --objective NAME --out FILE [--seed N]
//! [--budget EVALS] [--jobs N] [--plant physics|model] [--min-tip-margin M] [--quiet]`.
//!
//! Exit code 0 once the search ran, even if no design was feasible (the summary says so);
//! 2 on bad input, before anything runs and with no file written. The trace (`--out`, CSV or
//! JSON by its extension) and the best URDF (`FILE.best.urdf` beside it) are written at the
//! end, both in one step as far as SIGINT and SIGTERM are concerned.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::{outln, CliError};
use firetwin::optimize::trace::{Definition, Status, TraceFile};
use firetwin::optimize::{best, Objective, Optimize, Settings};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenarios every design must pass (one mission each per evaluation; one URDF)
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Search KEY between LO and HI (LO < HI). KEY is a sweep key: a URDF dimension
    /// (arm.a1 … arm.a5, arm.d1, arm.y5p, chassis.track_gauge; m), a link mass (mass.LINK;
    /// kg) or a scenario value by its TOML path. Repeat for more keys.
    #[arg(long = "vary", value_name = "KEY=LO:HI", required = true)]
    pub vary: Vec<String>,
    /// What to minimise
    #[arg(long, value_enum, value_name = "NAME")]
    pub objective: Objective,
    /// Seed of the swarm's random numbers: the same seed gives the same trace
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Evaluations at most (each is one mission per scenario)
    #[arg(long, value_name = "EVALS", default_value_t = 40)]
    pub budget: usize,
    /// Evaluations run at the same time (default: one per core); the trace does not depend
    /// on it
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// The plant the missions run on (`model`: the paper's equations, for fast loops)
    #[arg(long, value_enum, default_value = "physics")]
    pub plant: firetwin::mission::physics::PlantKind,
    /// The tipping margin every design must keep (m; see `optimize::constraints`)
    #[arg(long, value_name = "M", default_value_t = firetwin::optimize::MIN_TIP_MARGIN_M)]
    pub min_tip_margin: f64,
    /// The trace: `.csv` or `.json`; the best URDF is written beside it as
    /// `STEM.best.urdf`
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// No progress bar on stderr
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Clone, Copy)]
enum Format {
    Json,
    Csv,
}

/// `trace.csv` → `trace.best.urdf`.
fn urdf_out(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "optimize".into());
    out.with_file_name(format!("{stem}.best.urdf"))
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let bad = |flag: &'static str, problem: String| CliError::BadArgument { flag, problem };
    let format = match args.out.extension().and_then(|e| e.to_str()) {
        Some("json") => Format::Json,
        Some("csv") => Format::Csv,
        _ => {
            return Err(bad(
                "--out",
                format!("{}: the name must end in .json or .csv", args.out.display()),
            ))
        }
    };
    if super::missing_dir(&args.out).is_some() {
        return Err(bad(
            "--out",
            format!(
                "{}: the folder does not exist (the search would run for nothing)",
                args.out.display()
            ),
        ));
    }
    let jobs = super::jobs(args.jobs)?;
    let settings = Settings {
        objective: args.objective,
        seed: args.seed,
        budget: args.budget,
        jobs,
        plant: args.plant,
        min_tip_margin_m: args.min_tip_margin,
    };
    let problem = Optimize::new(&args.scenarios, &args.vary, settings)?;
    let urdf_file = urdf_out(&args.out);
    if same_file(&urdf_file, problem.urdf_abs()) || same_file(&args.out, problem.urdf_abs()) {
        return Err(bad(
            "--out",
            format!(
                "{} would overwrite the scenario's URDF; choose another name",
                urdf_file.display()
            ),
        ));
    }
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(problem.evaluations() as u64).with_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} evaluations, eta {eta}",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        )
    };
    let started = Instant::now();
    let trace = problem.run(&progress)?;
    progress.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();

    let best = best(&trace);
    let feasible = best.is_some_and(|b| b.status == Status::Feasible);
    let s = &problem.settings;
    let file = TraceFile {
        optimize: Definition {
            firetwin: env!("CARGO_PKG_VERSION").to_string(),
            scenarios: problem.scenario_names(),
            urdf: problem.urdf_name().to_string(),
            vary: problem.vary.clone(),
            objective: s.objective,
            seed: s.seed,
            budget: s.budget,
            particles: problem.particles(),
            rounds: problem.rounds(),
            plant: s.plant,
            min_tip_margin_m: s.min_tip_margin_m,
        },
        best: best.map(|b| b.index),
        feasible,
        evaluations: trace.clone(),
    };
    let text = match format {
        Format::Json => file.to_json(),
        Format::Csv => file.to_csv(),
    };
    let best_urdf = match best {
        Some(b) if feasible => Some(
            problem
                .urdf_for(&b.values)
                .map_err(|p| CliError::Optimize(firetwin::optimize::OptimizeError::Solver(p)))?,
        ),
        _ => None,
    };
    let mut files: Vec<(&Path, &str)> = vec![(&args.out, &text)];
    if let Some(u) = &best_urdf {
        files.push((&urdf_file, u));
    }
    super::write_all_atomically(&files)?;

    let mut out = String::new();
    let objective = s.objective;
    let keys: Vec<String> = problem
        .vary
        .iter()
        .map(|v| format!("{} in [{}, {}]", v.key, v.lo, v.hi))
        .collect();
    outln!(
        out,
        "optimize: minimise {} over {}; {} scenario(s) on the {} plant, seed {}",
        objective.name(),
        keys.join(", "),
        problem.scenario_names().len(),
        s.plant.label(),
        s.seed
    );
    let count = |st: Status| trace.iter().filter(|e| e.status == st).count();
    outln!(
        out,
        "{} evaluations ({} particles × {} rounds, argmin particle swarm): {} feasible, {} infeasible, {} refused; {:.1} s with {} job(s)",
        trace.len(),
        problem.particles(),
        problem.rounds(),
        count(Status::Feasible),
        count(Status::Infeasible),
        count(Status::Refused),
        wall_s,
        s.jobs
    );
    let show = |e: &firetwin::optimize::trace::Evaluation| {
        let values: Vec<String> = problem
            .vary
            .iter()
            .zip(&e.values)
            .map(|(v, x)| format!("{} = {x}", v.key))
            .collect();
        let obj = e.objective.map_or("—".to_string(), |o| {
            format!("{o:.4} {}", objective.unit())
        });
        format!(
            "evaluation {}: {}; {} {obj}",
            e.index,
            values.join(", "),
            objective.name()
        )
    };
    if let Some(start) = trace.first() {
        outln!(
            out,
            "start   {} ({}; the user's design, clamped into the bounds)",
            show(start),
            start.status.name()
        );
    }
    match best {
        Some(b) if feasible => {
            outln!(out, "best    {}", show(b));
            if let Some(c) = &b.constraints {
                outln!(
                    out,
                    "  constraints: all missions pass, time margin {:.3} s, joint rate {:.3} and torque command {:.3} of their limits, tipping margin {:.3} m (≥ {}), {} flame(s) out of reach, reach margin {:.2}°",
                    c.time_margin_s,
                    c.rate_ratio,
                    c.effort_ratio,
                    c.tip_margin_m,
                    s.min_tip_margin_m,
                    c.unreachable_flames,
                    c.reach_margin_deg
                );
            }
            outln!(
                out,
                "wrote {} (the trace) and {} (the best design's URDF)",
                args.out.display(),
                urdf_file.display()
            );
        }
        _ => {
            outln!(
                out,
                "no feasible design found in {} evaluations; no URDF written",
                trace.len()
            );
            if let Some(b) = best {
                outln!(out, "least infeasible {}: {}", show(b), b.reason);
            }
            outln!(out, "wrote {} (the trace)", args.out.display());
        }
    }
    super::emit(&out)?;
    Ok(ExitCode::SUCCESS)
}
