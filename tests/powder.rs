//! The powder as data: bad powder files are refused with the file, line and key; the agent's
//! fate sums to what was discharged; `firetwin calibrate` refuses a label out of reach and
//! writes nothing.

mod common;

use common::{firetwin, repo_path, with_absolute_robot_paths};

/// A scenario (the shipped 20A's, robot paths absolute) naming `powder` as its powder file.
fn scenario_with_powder(dir: &std::path::Path, powder: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    let text = with_absolute_robot_paths(&text);
    let powder_file = dir.join("powder.toml");
    std::fs::write(&powder_file, powder).unwrap();
    let text = text.replace(
        "[extinguisher]\n",
        &format!(
            "[extinguisher]\npowder = {:?}\n",
            powder_file.to_str().unwrap()
        ),
    );
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, text).unwrap();
    scenario
}

fn shipped_powder() -> String {
    std::fs::read_to_string(repo_path("powders/abc.toml")).unwrap()
}

#[test]
fn bad_powder_files_are_refused_naming_the_file_line_and_key() {
    let good = shipped_powder();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "a negative dose",
            good.replacen("knockdown_kg_m2 = ", "knockdown_kg_m2 = -", 1),
            "class_a.knockdown_kg_m2",
        ),
        (
            "NaN",
            good.replacen("flame_residence_s = ", "flame_residence_s = nan #", 1),
            "class_a.flame_residence_s",
        ),
        (
            "an unknown key",
            good.replacen("[class_b]\n", "[class_b]\nknockdown_g = 1.0\n", 1),
            "knockdown_g",
        ),
        (
            "a missing class",
            good[..good.find("[class_b]").unwrap()].to_string(),
            "class_b",
        ),
    ];
    for (what, text, key) in cases {
        let dir = tempfile::tempdir().unwrap();
        let scenario = scenario_with_powder(dir.path(), &text);
        let report = dir.path().join("report.json");
        let out = firetwin(&[
            "run",
            scenario.to_str().unwrap(),
            "--quiet",
            "--report",
            report.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert!(
            err.contains("powder.toml:"),
            "{what}: names the file: {err}"
        );
        assert!(err.contains(key), "{what}: names {key}: {err}");
        // file:line:column of the powder file.
        let after = &err[err.find("powder.toml:").unwrap() + "powder.toml:".len()..];
        assert!(
            after.chars().next().is_some_and(|c| c.is_ascii_digit()),
            "{what}: a line number after the file: {err}"
        );
        assert!(!report.exists(), "{what}: no report written");
    }
}

#[test]
fn a_powder_file_on_another_agent_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario_with_powder(dir.path(), &shipped_powder());
    let text = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("agent = \"powder\"", "agent = \"foam\"");
    std::fs::write(&scenario, text).unwrap();
    let out = firetwin(&["run", scenario.to_str().unwrap(), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("extinguisher.powder"), "{err}");
}

#[test]
fn the_agents_fate_on_233b_sums_to_the_discharge_and_coverage_is_a_share() {
    let out = firetwin(&["run", "scenarios/class_233b.toml", "--json", "--quiet"]);
    assert!(out.status.code().is_some_and(|c| c <= 1), "{out:?}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let fate = &r["agent"]["fate"];
    let part = |k: &str| fate[k].as_f64().unwrap_or_else(|| panic!("{k} in {fate}"));
    let parts = [
        "reached_flames_kg",
        "on_fuel_kg",
        "structure_kg",
        "beside_kg",
        "out_of_range_kg",
        "decayed_kg",
        "airborne_kg",
    ];
    let sum: f64 = parts.iter().map(|k| part(k)).sum();
    let discharged = part("discharged_kg");
    assert!((sum - discharged).abs() < 1e-9, "{sum} vs {discharged}");
    // What left the nozzle is what the extinguisher used.
    let used = r["agent"]["used_kg"].as_f64().unwrap();
    assert!((discharged - used).abs() < 1e-9, "{discharged} vs {used}");
    for k in parts {
        assert!(part(k) >= 0.0, "{k}");
    }
    assert!(part("reached_flames_kg") > 0.0 && part("on_fuel_kg") > 0.0);
    let coverage = r["agent"]["coverage"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&coverage), "{coverage}");
    // Cells still burn at the end of this run, so some were never knocked down or flashed
    // back: coverage is below 1 exactly when a cell was never reached.
    assert!(r["agent"]["powder"]["standing"].is_string());
}

/// `firetwin calibrate SCENARIO --label LABEL --trials N --plant model --quiet --out OUT`, which
/// must be refused (exit 2) without writing OUT: its error text.
fn refused_calibration(scenario: &str, label: &str, trials: &str, out: &std::path::Path) -> String {
    let run = firetwin(&[
        "calibrate",
        scenario,
        "--label",
        label,
        "--trials",
        trials,
        "--plant",
        "model",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&run.stderr).into_owned();
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(!out.exists(), "{err}");
    err
}

#[test]
fn calibrate_refuses_a_label_out_of_reach_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let text = with_absolute_robot_paths(
        &std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap(),
    )
    .replace("charge_kg = 6.0", "charge_kg = 1.0");
    let scenario = dir.path().join("one_kg.toml");
    std::fs::write(&scenario, text).unwrap();
    let out_file = dir.path().join("powder.toml");
    let err = refused_calibration(scenario.to_str().unwrap(), "233B", "1", &out_file);
    assert!(err.contains("233B is out of reach"), "{err}");
    assert!(err.contains("lower bound"), "{err}");
    // A label that is not a rung of the standard's ladder is refused before anything runs.
    let out = firetwin(&[
        "calibrate",
        scenario.to_str().unwrap(),
        "--label",
        "377B",
        "--out",
        out_file.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("not a rung"), "{err}");
    assert!(!out_file.exists());
}

/// On the paper's fixed-speed lap (`scenarios/class_20a.toml`) 27A cannot be the label: 34A
/// stands wherever 27A does (model-only plant, three trials a probe, every source varied; with
/// nothing varied the lap's length alone fails 34A), and the refusal says why and what would
/// make it fittable.
#[test]
fn calibrate_refuses_27a_on_a_fixed_speed_lap_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("powder.toml");
    let err = refused_calibration("scenarios/class_20a.toml", "27A", "3", &out_file);
    assert!(err.contains("no dose earns exactly 27A"), "{err}");
    assert!(err.contains("pace = \"discharge\""), "{err}");
}

/// A regression check on the calibration, not a validation: the shipped powder, on the unit it
/// was fitted on (`scenarios/unit_6kg.toml`, Rapier plant, 3 trials, every source varied, as
/// `[calibration]` records), earns its label at the boundary rungs by the standard's
/// two-of-three rule: 27A stands and 34A falls, 183B stands and 233B falls. It fails when a plan
/// rule, a variation magnitude or the fire model moves without the powder being calibrated
/// again.
#[test]
fn the_shipped_powder_earns_its_label_on_the_unit_it_was_fitted_on() {
    use firetwin::fire::FireClass;
    use firetwin::mission::physics::PlantKind;
    use firetwin::rate::{ladder, Rate, RungVerdict};
    let unit = repo_path("scenarios/unit_6kg.toml");
    for (class, ratings) in [(FireClass::A, [27, 34]), (FireClass::B, [183, 233])] {
        let rungs = ladder(&[class], Some(&ratings)).unwrap();
        let rate = Rate::new(&unit, rungs, PlantKind::Physics, 3, true).unwrap();
        let result = rate.run(2, &indicatif::ProgressBar::hidden()).unwrap();
        let rules: Vec<(String, RungVerdict)> = result
            .rungs
            .iter()
            .map(|r| (r.fire.clone(), r.rule))
            .collect();
        println!("{class}: {rules:?}");
        assert_eq!(
            rules.iter().map(|(_, v)| *v).collect::<Vec<_>>(),
            [RungVerdict::Pass, RungVerdict::Fail],
            "{class}: {rules:?}"
        );
    }
}
