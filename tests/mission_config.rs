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

/// The 20A scenario with top-level `keys` written before its first table.
fn scenario_with_top(keys: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let (dir, file) = scenario_with("");
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, format!("{keys}\n{text}")).unwrap();
    (dir, file)
}

/// `gravity_mps2` is the one gravity: the Rapier world, the model-only plant, the
/// controllers' Eq. 7 and the plan's torque check all take it from the scenario.
#[test]
fn gravity_comes_from_the_scenario_for_both_plants_and_the_controllers() {
    use firetwin::control_loop::{Controllers, Plant};
    use firetwin::robot::{ArmDynamics, GRAVITY};
    let g = 3.71;
    let (_dir, file) = scenario_with_top(&format!("gravity_mps2 = {g}"));
    // No disturbance torque on the model-only plant, so that its arm moves by gravity alone.
    let text = std::fs::read_to_string(&file).unwrap();
    let calm = "[disturbances]\narm_max_nm = [0.0, 0.0, 0.0, 0.0]\n";
    std::fs::write(&file, format!("{text}\n{calm}")).unwrap();
    let mission = Mission::prepare(&file).unwrap();
    // The Rapier plant and both run configurations.
    let physics = firetwin::mission::physics::plant(&mission).unwrap();
    assert_eq!(physics.config().gravity_mps2, g);
    assert_eq!(mission.run_config.gravity_mps2, g);
    assert_eq!(mission.physics_run_config.gravity_mps2, g);
    assert_eq!(mission.stage1.config().gravity_mps2, g);
    // The controllers: with the arm at rest on its reference, Eq. 7's torque is G(q) at this
    // gravity (at Mars' it is well apart from Earth's).
    let mut plant = mission.model_plant();
    let start = plant.sense();
    let mut controllers = Controllers::new(&mission.model, &mission.run_config, &start).unwrap();
    let q = start.q;
    let at = |g| {
        let mut d = ArmDynamics::new(&mission.model, mission.run_config.payload_kg);
        d.gravity = g;
        d.gravity_torque(&q)
    };
    let (mars, earth) = (at(g), at(GRAVITY));
    let cref = mission.stage1.chassis_reference(0.0);
    let aref = mission.stage1.arm_reference(&mission.model, 0.0).unwrap();
    let sample = controllers
        .step(0.0, &start, &cref, &aref, None, &mut plant)
        .unwrap();
    let tau = nalgebra::Vector4::from(sample.tau_cmd);
    assert!(
        (tau - mars).norm() < 1e-3 * mars.norm(),
        "τ {tau:?}, G at {g}: {mars:?}"
    );
    assert!((tau - earth).norm() > 0.5 * earth.norm());
    // The model-only plant: that torque holds the arm still (at Earth's gravity in the plant
    // the arm would start to fall).
    let qd = plant.sense().qd;
    assert!(qd.norm() < 1e-6, "q̇ after one period: {qd:?}");
}

#[test]
fn gravity_out_of_range_or_in_plant_is_refused_at_its_line() {
    let (_dir, file) = scenario_with_top("gravity_mps2 = 0.0");
    let e = Mission::prepare(&file).err().expect("refused").to_string();
    assert!(
        e.contains("class_20a.toml:1:1: gravity_mps2: 0 is outside the range [1, 30] m/s²"),
        "{e}"
    );
    let (_dir, file) = scenario_with("[plant]\ngravity_mps2 = 3.71\n");
    let e = Mission::prepare(&file).err().expect("refused").to_string();
    assert!(
        e.contains("plant.gravity_mps2: the mission sets this from the scenario's `gravity_mps2`"),
        "{e}"
    );
}
