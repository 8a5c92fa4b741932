//! The run configurations a mission builds from its scenario: the scenario's own
//! `[disturbances]` are what the chassis gains are checked against, and each plant's run
//! logs the configuration it ran with.

mod common;

use common::repo_path;
use firetwin::mission::physics::{MissionPlant, PlantKind};
use firetwin::mission::{Mission, Quiet};

/// The 20A scenario with `extra` appended, written beside a copy of the robot's files.
fn scenario_with(extra: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("scenarios")).unwrap();
    std::fs::create_dir(dir.path().join("urdf")).unwrap();
    for f in ["fire_manipulator.urdf", "fire_manipulator.slip.toml"] {
        std::fs::copy(
            repo_path(&format!("urdf/{f}")),
            dir.path().join("urdf").join(f),
        )
        .unwrap();
    }
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    let file = dir.path().join("scenarios/class_20a.toml");
    std::fs::write(&file, format!("{text}\n{extra}")).unwrap();
    (dir, file)
}

#[test]
fn a_disturbance_above_what_the_chassis_gains_reject_is_refused() {
    // P1 = 0.3 and P2 = 0.45 by default (chassis.smc): a 5 m/s² bound is far above them.
    let (_dir, file) = scenario_with("[disturbances]\nchassis_max = [5.0, 5.0]\n");
    let e = Mission::prepare(&file).err().expect("refused");
    let message = e.to_string();
    assert!(message.contains("class_20a.toml"), "{message}");
    assert!(message.contains("disturbance"), "{message}");
    // Within the bounds the gains are sized for, the same scenario is accepted.
    let (_dir, file) = scenario_with("[disturbances]\nchassis_max = [0.1, 0.1]\n");
    Mission::prepare(&file).expect("accepted");
}

#[test]
fn the_physics_run_logs_the_physics_configuration() {
    let mission = Mission::prepare(&repo_path("scenarios/class_20a.toml")).unwrap();
    let physics = mission.physics_run_config.chassis_smc.boundary_layer;
    let model = mission.run_config.chassis_smc.boundary_layer;
    assert_ne!(physics, model, "the test needs gains that differ");
    for (kind, want) in [(PlantKind::Physics, physics), (PlantKind::Model, model)] {
        let outcome = MissionPlant::build(&mission, kind)
            .unwrap()
            .run(&mission, &mut Quiet);
        assert_eq!(
            outcome.stage1_metrics.sliding.chassis_boundary, want,
            "{kind:?}"
        );
    }
}
