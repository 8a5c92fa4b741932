//! `[stage1] pace = "discharge"`: a class A lap slowed until the charge lasts from the first
//! pass (where the continuous valve opens) to the end of the top spray, and left alone when
//! its lap is longer than that already.

mod common;

use std::path::{Path, PathBuf};

use common::{repo_path, with_absolute_robot_paths};
use firetwin::mission::physics::{MissionPlant, PlantKind};
use firetwin::mission::{Mission, Quiet};

/// `scenarios/unit_6kg.toml` (the rated 6 kg / 15 s unit, paced) with each `(from, to)`
/// replaced, its robot paths made absolute, written into `dir`.
fn unit_file(dir: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = with_absolute_robot_paths(
        &std::fs::read_to_string(repo_path("scenarios/unit_6kg.toml")).unwrap(),
    );
    for (from, to) in edits {
        assert!(text.contains(from), "{from:?} not in the unit's scenario");
        text = text.replace(from, to);
    }
    let file = dir.join("unit.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// The unit on a crib of `rating`, with `edits`.
fn unit_mission(rating: u32, edits: &[(&str, &str)]) -> Mission {
    let dir = tempfile::tempdir().unwrap();
    let rating = format!("rating = {rating}");
    let mut all = vec![("rating = 27", rating.as_str())];
    all.extend_from_slice(edits);
    Mission::prepare(&unit_file(dir.path(), &all)).unwrap_or_else(|e| panic!("{e}"))
}

fn lap(m: &Mission) -> &firetwin::plan::Stage1Plan {
    m.stage1.lap().expect("a crib's plan is a lap")
}

#[test]
fn a_paced_lap_spends_the_charge_from_the_first_pass_to_the_top_sprays_end() {
    let m = unit_mission(13, &[]);
    let plan = lap(&m);
    let discharge = m.scenario.extinguisher.discharge_time_s.get();
    let top = m.scenario.spray.blend_s.get() + m.scenario.spray.top_spray_s.get();
    let valve_s = plan.k[4].t - plan.first_opening();
    assert!(
        (valve_s - (discharge - top)).abs() < 1e-3,
        "first pass to K5 {valve_s} s, asked {} s",
        discharge - top
    );
    assert_eq!(plan.paced_valve_s, Some(discharge - top));
    assert!(plan.time_scale < 0.9, "scale {}", plan.time_scale);
    assert!(plan.speed_mps < m.scenario.chassis.speed_mps.get());

    // On the model plant the valve then runs the whole discharge and the charge is spent as
    // the top spray ends.
    let mut plant = MissionPlant::build(&m, PlantKind::Model).unwrap();
    let out = plant.run(&m, &mut Quiet);
    let charge = m.scenario.extinguisher.charge_kg.get();
    println!(
        "13A paced: {:.3} of {charge} kg used, valve open {:.3} s, mission ends {:.3} s after K5",
        out.agent_used_kg,
        out.valve_open_s,
        out.t_end - out.t_k5
    );
    assert!((out.agent_used_kg - charge).abs() < 1e-6);
    assert!((out.valve_open_s - discharge).abs() < 0.01);
    assert!(
        (out.t_end - out.t_k5 - top).abs() < 0.05,
        "the charge ran out {:.3} s after K5, the top spray ends {top} s after it",
        out.t_end - out.t_k5
    );
}

#[test]
fn at_the_scenarios_speeds_the_same_crib_leaves_agent_unused() {
    let m = unit_mission(13, &[("pace = \"discharge\"", "pace = \"fixed\"")]);
    assert_eq!(lap(&m).time_scale, 1.0);
    assert_eq!(lap(&m).paced_valve_s, None);
    let mut plant = MissionPlant::build(&m, PlantKind::Model).unwrap();
    let out = plant.run(&m, &mut Quiet);
    println!("13A at 0.88 m/s: {:.3} kg used", out.agent_used_kg);
    assert!(out.agent_used_kg < m.scenario.extinguisher.charge_kg.get() - 0.5);
}

#[test]
fn a_lap_longer_than_the_discharge_keeps_the_scenarios_speeds() {
    // 34A's lap at 0.88 m/s outlasts the 15 s charge already: pacing never speeds a lap up.
    let paced = unit_mission(34, &[]);
    let plan = lap(&paced);
    assert_eq!(plan.time_scale, 1.0);
    assert_eq!(plan.paced_valve_s, None);
    let sp = &paced.scenario.spray;
    let top = sp.blend_s.get() + sp.top_spray_s.get();
    assert!(
        plan.k[4].t - plan.first_opening()
            > paced.scenario.extinguisher.discharge_time_s.get() - top
    );
}

#[test]
fn pace_refuses_an_on_target_valve_and_a_discharge_shorter_than_the_top_spray() {
    for (edit, words) in [
        (
            (
                "discharge_time_s = 15.0",
                "discharge_time_s = 15.0\nvalve = \"on_target\"",
            ),
            "continuous valve",
        ),
        (
            ("discharge_time_s = 15.0", "discharge_time_s = 1.5"),
            "leaves no time for a lap",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let file = unit_file(dir.path(), &[edit]);
        let out = common::firetwin(&["run", file.to_str().unwrap(), "--quiet"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("stage1.pace") && stderr.contains(words),
            "{stderr}"
        );
    }
}
