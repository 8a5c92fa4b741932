//! `firetwin identify-slip [SCENARIO] [--out FILE] [--friction LO:HI] [--payload LO:HI]`: the
//! chassis' slip model from steady circles on the Rapier plant (see
//! [`firetwin::sim::identify`]), with the robot it was identified on and the range of ground
//! friction and payload it was checked over (see [`firetwin::sim::slip_record`]).

use std::path::PathBuf;

use super::CliError;
use firetwin::mission::{physics, Mission};
use firetwin::scenario::Scenario;
use firetwin::sim::identify::{
    check_range, identify_slip, SlipFile, FRICTION_HALF_RANGE, RADII_M, RANGE_CHECK_CIRCLES,
    SPEEDS_MPS,
};
use firetwin::sim::slip_record::IdentifiedOn;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario whose robot, payload and `[plant]` are identified (default:
    /// scenarios/class_20a.toml); the arm is held in its carry pose
    pub scenario: Option<PathBuf>,
    /// Write the slip file here (TOML) instead of stdout
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Ground friction range the model is checked over and valid for (default: the
    /// scenario's ± 0.1, the dry-ground band)
    #[arg(long, value_name = "LO:HI")]
    pub friction: Option<String>,
    /// Payload range (kg) the model is checked over and valid for (default: 0 to twice the
    /// scenario's)
    #[arg(long, value_name = "LO:HI")]
    pub payload: Option<String>,
}

/// `LO:HI` with 0 ≤ LO ≤ `nominal` ≤ HI.
fn range(
    flag: &'static str,
    given: Option<&str>,
    default: [f64; 2],
    nominal: f64,
) -> Result<[f64; 2], CliError> {
    let Some(text) = given else {
        return Ok(default);
    };
    let bad = |problem: String| CliError::BadArgument { flag, problem };
    let (lo, hi) = text
        .split_once(':')
        .ok_or_else(|| bad(format!("expected LO:HI, found '{text}'")))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| bad(format!("'{s}' is not a finite number ≥ 0")))
    };
    let (lo, hi) = (number(lo)?, number(hi)?);
    if !(lo <= nominal && nominal <= hi) {
        return Err(bad(format!(
            "{lo}:{hi} must contain the scenario's value {nominal}, where the model is fitted"
        )));
    }
    Ok([lo, hi])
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
    let mu = config.ground_friction;
    let friction = range(
        "--friction",
        args.friction.as_deref(),
        // Rounded to 1e-6, so that 0.7 ± 0.1 reads 0.6..0.8.
        [mu - FRICTION_HALF_RANGE, mu + FRICTION_HALF_RANGE]
            .map(|x: f64| ((x * 1e6).round() / 1e6).max(0.0)),
        mu,
    )?;
    let p = config.payload_kg;
    let payload = range("--payload", args.payload.as_deref(), [0.0, 2.0 * p], p)?;
    let started = std::time::Instant::now();
    eprintln!(
        "identify-slip: {} steady circles ({} speeds × {} radii × 2 directions) on the Rapier plant…",
        SPEEDS_MPS.len() * RADII_M.len() * 2,
        SPEEDS_MPS.len(),
        RADII_M.len()
    );
    let model = physics::actuated_model(&mission);
    let q = mission.stage1.q_carry();
    let plant_err = |e: firetwin::sim::SimError| CliError::BadArgument {
        flag: "SCENARIO",
        problem: format!("{}: plant: {e}", path.display()),
    };
    let id = identify_slip(&model, &config, &q).map_err(plant_err)?;
    eprintln!(
        "identify-slip: checking the model at the ends of friction {}–{} and payload {}–{} kg ({} circles each)…",
        friction[0],
        friction[1],
        payload[0],
        payload[1],
        2 * RANGE_CHECK_CIRCLES.len()
    );
    let checked =
        check_range(&model, &config, &q, &id.model, friction, payload).map_err(plant_err)?;
    for c in &checked.checks {
        eprintln!(
            "identify-slip:   friction {}, payload {} kg: sideways speed error max {:.1} mm/s, belt speed error max {:.1} mm/s",
            c.ground_friction,
            c.payload_kg,
            1e3 * c.lateral_max_mps,
            1e3 * c.belt_max_mps
        );
    }
    let identified_on = IdentifiedOn::new(&model, &config, &q, checked);
    let made_by = format!(
        "firetwin identify-slip {}{}{}{}",
        path.display(),
        args.out
            .as_ref()
            .map(|o| format!(" --out {}", o.display()))
            .unwrap_or_default(),
        args.friction
            .as_ref()
            .map(|f| format!(" --friction {f}"))
            .unwrap_or_default(),
        args.payload
            .as_ref()
            .map(|f| format!(" --payload {f}"))
            .unwrap_or_default()
    );
    let text = format!(
        "# The tracked chassis' ICR slip model, identified from steady circles on the Rapier\n\
         # plant (src/sim/identify.rs). Regenerate with the command in `made_by`.\n{}",
        SlipFile::new(&made_by, &id, identified_on).to_toml()
    );
    eprintln!(
        "identify-slip: sideways speed residual rms {:.2} mm/s (max {:.2}), belt speed residual rms {:.2} mm/s (max {:.2})",
        1e3 * id.lateral_rms_mps,
        1e3 * id.lateral_max_mps,
        1e3 * id.belt_rms_mps,
        1e3 * id.belt_max_mps
    );
    eprintln!(
        "identify-slip: {:.0} s wall",
        started.elapsed().as_secs_f64()
    );
    match &args.out {
        Some(file) => super::run::write_atomically(file, &text),
        None => super::emit(&text),
    }
}
