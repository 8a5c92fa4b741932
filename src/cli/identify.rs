//! `firetwin identify-slip [SCENARIO] [--out FILE]`: the chassis' slip model from steady
//! circles on the Rapier plant (see [`firetwin::sim::identify`]).

use std::path::PathBuf;

use super::CliError;
use firetwin::mission::{physics, Mission};
use firetwin::scenario::Scenario;
use firetwin::sim::identify::{identify_slip, SlipFile, RADII_M, SPEEDS_MPS};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario whose robot, payload and `[plant]` are identified (default:
    /// scenarios/class_20a.toml); the arm is held in its carry pose
    pub scenario: Option<PathBuf>,
    /// Write the slip file here (TOML) instead of stdout
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let path = super::run::scenario_path(args.scenario.as_deref())?;
    // The scenario's own slip model is not read: it may be the file being made.
    let text = std::fs::read(&path).map_err(|source| {
        firetwin::mission::MissionError::Scenario(firetwin::scenario::ScenarioError::Io {
            file: path.clone(),
            source,
        })
    })?;
    let text =
        firetwin::scenario::decode(&path, &text).map_err(firetwin::mission::MissionError::from)?;
    let scenario = Scenario::parse(&path, text).map_err(firetwin::mission::MissionError::from)?;
    let model = firetwin::robot::RobotModel::load(scenario.urdf_path(&path))?;
    let scenario = scenario
        .validate(&path)
        .map_err(firetwin::mission::MissionError::from)?;
    let mission = Mission::from_parts(scenario, &path, model)?;
    let config = physics::plant_config(&mission);
    eprintln!(
        "identify-slip: {} steady circles ({} speeds × {} radii × 2 directions) on the Rapier plant…",
        SPEEDS_MPS.len() * RADII_M.len() * 2,
        SPEEDS_MPS.len(),
        RADII_M.len()
    );
    let id = identify_slip(
        &physics::actuated_model(&mission),
        &config,
        &mission.stage1.q_carry(),
    )
    .map_err(|e| CliError::BadArgument {
        flag: "SCENARIO",
        problem: format!("{}: plant: {e}", path.display()),
    })?;
    let made_by = format!(
        "firetwin identify-slip {}{}",
        path.display(),
        args.out
            .as_ref()
            .map(|o| format!(" --out {}", o.display()))
            .unwrap_or_default()
    );
    let text = format!(
        "# The tracked chassis' ICR slip model, identified from steady circles on the Rapier\n\
         # plant (src/sim/identify.rs). Regenerate with the command in `made_by`.\n{}",
        SlipFile::new(&made_by, &id).to_toml()
    );
    eprintln!(
        "identify-slip: sideways speed residual rms {:.2} mm/s (max {:.2}), belt speed residual rms {:.2} mm/s (max {:.2})",
        1e3 * id.lateral_rms_mps,
        1e3 * id.lateral_max_mps,
        1e3 * id.belt_rms_mps,
        1e3 * id.belt_max_mps
    );
    match &args.out {
        Some(file) => super::run::write_atomically(file, &text),
        None => super::emit(&text),
    }
}
