//! The slip model follows the robot it was identified on: the slip file records the URDF
//! values, carry pose and plant settings it depends on and the friction and payload range it
//! was checked over; a mission on another robot, or outside the range, warns once per
//! command and names what changed. A sweep or optimisation that varies what the model rests
//! on is refused on the Rapier plant.

mod common;

use std::path::{Path, PathBuf};

use common::{firetwin, repo_path, s};
use firetwin::mission::{physics, Mission};
use firetwin::sim::slip_record::findings;

/// What `physics::plant` compares for the scenario at `path`.
fn findings_of(path: &Path, edit: impl Fn(&mut firetwin::sim::PlantConfig)) -> Vec<String> {
    let m = Mission::prepare(path).expect("scenario prepares");
    let slip = m
        .scenario
        .slip_model_path(&m.scenario_path)
        .expect("names a slip model");
    let mut config = physics::plant_config(&m);
    edit(&mut config);
    findings(
        &slip,
        &physics::actuated_model(&m),
        &config,
        &m.stage1.q_carry(),
    )
    .into_iter()
    .map(|(_, message)| message)
    .collect()
}

fn shipped_scenarios() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(repo_path("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "toml")
                && !p.to_string_lossy().ends_with(".expect.toml")
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_shipped_scenarios_match_the_shipped_slip_model() {
    let scenarios = shipped_scenarios();
    assert!(scenarios.len() >= 5);
    for path in scenarios {
        let found = findings_of(&path, |_| {});
        assert!(found.is_empty(), "{}: {found:?}", path.display());
    }
}

#[test]
fn friction_and_payload_warn_outside_the_identified_range_only() {
    let path = repo_path("scenarios/class_20a.toml");
    // The variation's trials: ground friction 0.6..0.8 around the 0.7 default.
    for mu in [0.6, 0.65, 0.7, 0.75, 0.8] {
        let found = findings_of(&path, |c| c.ground_friction = mu);
        assert!(found.is_empty(), "μ {mu}: {found:?}");
    }
    let found = findings_of(&path, |c| c.ground_friction = 0.5);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].contains("plant.ground_friction 0.5"),
        "{}",
        found[0]
    );
    let found = findings_of(&path, |c| c.payload_kg = 4.0);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].contains("robot.payload_kg 4"), "{}", found[0]);
}

/// A copy of the shipped scenario, URDF and slip file in a temporary folder; `edit` changes
/// the URDF text.
fn copied(edit: impl Fn(&str) -> String) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    for sub in ["scenarios", "urdf", "assets"] {
        std::fs::create_dir(p(sub)).unwrap();
    }
    for file in [
        "scenarios/class_20a.toml",
        "urdf/fire_manipulator.urdf",
        "urdf/fire_manipulator.slip.toml",
    ] {
        std::fs::copy(repo_path(file), p(file)).unwrap();
    }
    let urdf = p("urdf/fire_manipulator.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(&urdf, edit(&text)).unwrap();
    let scenario = p("scenarios/class_20a.toml");
    (dir, scenario)
}

const WARNING: &str = "warning: slip model";

#[test]
fn a_heavier_chassis_warns_once_naming_the_field_and_the_shipped_robot_does_not() {
    let (_dir, scenario) = copied(|t| {
        let edited = t.replacen(r#"<mass value="300"/>"#, r#"<mass value="350"/>"#, 1);
        assert_ne!(edited, t, "the chassis mass is in the URDF");
        edited
    });
    let out = firetwin(&["run", s(&scenario), "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.matches(WARNING).count(), 1, "{stderr}");
    assert!(
        stderr.contains("link chassis mass_kg 300 → 350"),
        "{stderr}"
    );
    assert!(stderr.contains("identify-slip"), "{stderr}");
    let out = firetwin(&["run", "scenarios/class_20a.toml", "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains(WARNING), "{stderr}");
}

#[test]
fn a_wider_track_names_the_gauge() {
    // Both track joints moved out by 5 cm: a gauge of 1.15 m.
    let (_dir, scenario) = copied(|t| {
        t.replacen(r#"xyz="0 0.525 0.20""#, r#"xyz="0 0.575 0.20""#, 1)
            .replacen(r#"xyz="0 -0.525 0.20""#, r#"xyz="0 -0.575 0.20""#, 1)
    });
    let m = Mission::prepare(&scenario).unwrap();
    let found = findings(
        &m.scenario.slip_model_path(&m.scenario_path).unwrap(),
        &physics::actuated_model(&m),
        &physics::plant_config(&m),
        &m.stage1.q_carry(),
    );
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].1.contains("track gauge_m 1.05 → 1.15"),
        "{}",
        found[0].1
    );
}

/// A sweep over a mass on the Rapier plant identifies each variant's own slip model first,
/// says so once with the cost, and runs the mission with it (no stale-model warning).
#[test]
fn sweeping_a_mass_on_the_rapier_plant_reidentifies_the_variant() {
    let dir = tempfile::tempdir().unwrap();
    let rows = dir.path().join("rows.json");
    let out = firetwin(&[
        "sweep",
        "scenarios/class_20a.toml",
        "--quiet",
        "--set",
        "mass.chassis=330:330:1",
        "--out",
        s(&rows),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(stderr.matches("note: ").count(), 1, "{stderr}");
    assert!(stderr.contains("link chassis mass_kg"), "{stderr}");
    assert!(stderr.contains("identified on its own robot"), "{stderr}");
    assert!(!stderr.contains(WARNING), "{stderr}");
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rows).unwrap()).unwrap();
    let row = &rows["rows"][0];
    assert!(row["results"]["max_e2_mm"].as_f64().is_some(), "{row}");
}
