//! Any bytes given as a scenario for the shipped robot: when they parse, the mission's
//! pre-run checks (fire, calibrations, plan, top spray) accept them or refuse them naming
//! the file, never panic.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use firetwin::mission::{Mission, MissionError};
use firetwin::robot::RobotModel;
use firetwin::scenario::{decode, Scenario};
use libfuzzer_sys::fuzz_target;

/// The shipped URDF, compiled in so that the target reads no file.
fn robot() -> &'static RobotModel {
    static MODEL: OnceLock<RobotModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let text = include_str!("../../urdf/fire_manipulator.urdf");
        RobotModel::from_text(Path::new("fire_manipulator.urdf"), text).expect("shipped URDF")
    })
}

fuzz_target!(|data: &[u8]| {
    let file = Path::new("fuzz.toml");
    let Ok(scenario) = decode(file, data).and_then(|text| Scenario::parse(file, text)) else {
        return;
    };
    let prepared = scenario
        .validate(file)
        .map_err(MissionError::from)
        .and_then(|valid| Mission::from_parts(valid, file, robot().clone()));
    if let Err(e) = prepared {
        assert!(e.to_string().starts_with("fuzz.toml"), "{e}");
    }
});
