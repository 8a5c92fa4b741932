//! `firetwin track-theory [SCENARIO] [--markdown FILE] [--json]`: the track force model and
//! the Rapier plant against skid-steer theory, and the slip model outside its grid (see
//! [`firetwin::sim::track_report`]); `docs/track-theory.md` is its output.

use std::path::PathBuf;

use super::CliError;
use firetwin::mission::{physics, Mission};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario whose robot, payload, ground friction, `[plant]` and slip model are used
    /// (default: scenarios/class_20a.toml); the arm is held in its carry pose
    pub scenario: Option<PathBuf>,
    /// Write the tables as Markdown here (else they go to stdout)
    #[arg(long, value_name = "FILE")]
    pub markdown: Option<PathBuf>,
    /// Print the figures as JSON on stdout
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let path = super::run::scenario_path(args.scenario.as_deref())?;
    if let Some(dir) = args.markdown.as_deref().and_then(super::missing_dir) {
        return Err(CliError::BadArgument {
            flag: "--markdown",
            problem: format!("the folder {} does not exist", dir.display()),
        });
    }
    let mission = Mission::prepare(&path)?;
    let config = physics::plant_config(&mission);
    let model = physics::actuated_model(&mission);
    let q = mission.stage1.q_carry();
    if let Some(slip) = mission.scenario.slip_model_path(&mission.scenario_path) {
        // The out-of-sample checks use the scenario's slip model.
        firetwin::sim::slip_record::warn_if_stale(&slip, &model, &config, &q);
    }
    eprintln!("track-theory: about 20 steady circles and 3 open-loop paths on the Rapier plant…");
    let report = firetwin::sim::track_report::run(
        &path.display().to_string(),
        &model,
        &config,
        &q,
        mission.scenario.robot.slip.as_ref(),
    )
    .map_err(|e| CliError::BadArgument {
        flag: "SCENARIO",
        problem: format!("{}: plant: {e}", path.display()),
    })?;
    let command = format!(
        "firetwin track-theory {}{}",
        path.display(),
        args.markdown
            .as_ref()
            .map(|m| format!(" --markdown {}", m.display()))
            .unwrap_or_default()
    );
    let markdown = report.to_markdown(&command);
    if args.json {
        super::print_json(&report)?;
    }
    match &args.markdown {
        Some(file) => super::write_all_atomically(&[(file.as_path(), markdown.as_str())]),
        None if !args.json => super::emit(&markdown),
        None => Ok(()),
    }
}
