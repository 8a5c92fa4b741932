//! Trials and the variation between test fires (`firetwin run --trials N`, `[variation]`): a
//! seed changes the run, the same seed repeats it byte for byte, a trial is the plain run of
//! its seed with every source varied, and the tracking figures are the true pose's.

mod common;

use std::path::{Path, PathBuf};

use common::{firetwin, json, ok, repo_path, s, with_absolute_robot_paths};

/// `scenarios/class_20a.toml` with its seed set and `extra` appended, its robot files named
/// absolutely, in `dir`.
fn scenario(dir: &Path, name: &str, seed: u64, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    let changed = with_absolute_robot_paths(&text).replace("seed = 20", &format!("seed = {seed}"));
    assert!(changed.contains(&format!("seed = {seed}\n")));
    let file = dir.join(name);
    std::fs::write(&file, format!("{changed}\n{extra}")).unwrap();
    file
}

/// `run … --trials 1 --json` on the Rapier plant: the trials' JSON.
fn one_trial(file: &Path) -> String {
    let out = firetwin(&["run", s(file), "--trials", "1", "--quiet", "--json"]);
    ok(&out);
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn two_seeds_give_two_runs_and_one_seed_the_same_run_twice() {
    let dir = tempfile::tempdir().unwrap();
    let three = scenario(dir.path(), "s3.toml", 3, "");
    let twenty = scenario(dir.path(), "s20.toml", 20, "");
    let a = one_trial(&three);
    assert_eq!(a, one_trial(&three), "the same seed twice");
    let b = one_trial(&twenty);
    let (ra, rb) = (
        serde_json::from_str::<serde_json::Value>(&a).unwrap(),
        serde_json::from_str::<serde_json::Value>(&b).unwrap(),
    );
    assert_ne!(ra["rows"][0]["seed"], rb["rows"][0]["seed"]);
    // Not only the seed: what the trial measured differs.
    assert_ne!(ra["rows"][0]["total_s"], rb["rows"][0]["total_s"]);
    assert_ne!(ra["rows"][0]["max_e1_mm"], rb["rows"][0]["max_e1_mm"]);
}

#[test]
fn a_trial_is_the_plain_run_of_its_seed_with_every_source_varied() {
    let dir = tempfile::tempdir().unwrap();
    let base = scenario(dir.path(), "base.toml", 7, "");
    let out = firetwin(&[
        "run",
        s(&base),
        "--trials",
        "2",
        "--quiet",
        "--json",
        "--plant",
        "model",
    ]);
    ok(&out);
    let trials: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = &trials["rows"][1];
    let seed = row["seed"].as_u64().unwrap();
    let plain = scenario(
        dir.path(),
        "plain.toml",
        seed,
        "[variation]\nvary = [\"all\"]\n",
    );
    let report = dir.path().join("report.json");
    let run = firetwin(&[
        "run",
        s(&plain),
        "--quiet",
        "--plant",
        "model",
        "--report",
        s(&report),
    ]);
    assert!(matches!(run.status.code(), Some(0 | 1)));
    let r = json(&report);
    assert_eq!(r["verdict"], row["verdict"]);
    assert_eq!(r["reason"], row["reason"]);
    assert_eq!(r["timing_s"]["total"], row["total_s"]);
    assert_eq!(r["chassis_tracking"]["max_e1_mm"], row["max_e1_mm"]);
    assert_eq!(r["agent"]["on_fire_kg"], row["agent_on_fire_kg"]);
    // The report says what was drawn, and with which seed.
    let drawn = &r["variation"];
    assert_eq!(drawn["seed"].as_u64(), Some(seed));
    assert_eq!(drawn["sensors"], true);
    for key in ["placement", "ground_friction", "wind", "valve_delay_s"] {
        assert!(!drawn[key].is_null(), "{key} not drawn: {drawn}");
    }
    // A plain run of the shipped scenario varies nothing and says so.
    let shipped = firetwin(&["run", "--quiet", "--json", "--plant", "model"]);
    let shipped: serde_json::Value = serde_json::from_slice(&shipped.stdout).unwrap();
    assert!(
        shipped.get("variation").is_none(),
        "{}",
        shipped["variation"]
    );
}

#[test]
fn the_summary_gives_passes_the_interval_and_the_spread() {
    let out = firetwin(&["run", "--trials", "3", "--quiet", "--plant", "model"]);
    ok(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("passes: "), "{text}");
    assert!(text.contains("95 % Wilson interval"), "{text}");
    for figure in ["total_s", "agent_on_fire_kg", "burning_cells", "max_e2_mm"] {
        assert!(
            text.lines().any(|l| l.starts_with(figure)),
            "{figure}: {text}"
        );
    }
}

#[test]
fn rrd_charts_the_spread_of_the_figures_and_the_pass_probability() {
    let dir = tempfile::tempdir().unwrap();
    let (report, rrd) = (dir.path().join("t.json"), dir.path().join("t.rrd"));
    let out = firetwin(&[
        "run",
        "--trials",
        "3",
        "--quiet",
        "--plant",
        "model",
        "--report",
        s(&report),
        "--rrd",
        s(&rrd),
    ]);
    ok(&out);
    assert!(!dir.path().join("t.rrd.partial").exists());
    common::python_check(
        "tests/reference/check_trials_recording.py",
        &[rrd.as_os_str(), report.as_os_str()],
    );
}

/// A chassis sensor that reads 50 mm to the side steers the real chassis 50 mm off its path:
/// the report's errors are the true pose's, so they show it (the controllers, reading their
/// biased sensor, see none of it).
#[test]
fn tracking_figures_are_the_true_pose_s_not_the_sensed_one() {
    let dir = tempfile::tempdir().unwrap();
    let clean = scenario(dir.path(), "clean.toml", 20, "");
    let biased = scenario(
        dir.path(),
        "biased.toml",
        20,
        "[faults.sensor_bias]\nchassis_xy_m = [0.0, 0.05]\n",
    );
    let e = |file: &Path| {
        let out = firetwin(&["run", s(file), "--quiet", "--json", "--plant", "model"]);
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let c = &r["chassis_tracking"];
        (
            c["max_e1_mm"].as_f64().unwrap(),
            c["max_e2_mm"].as_f64().unwrap(),
        )
    };
    let (e1, e2) = e(&clean);
    assert!(e1 < 1.0 && e2 < 1.0, "clean: {e1} {e2}");
    let (e1, e2) = e(&biased);
    assert!(e1.max(e2) > 40.0, "biased by 50 mm: e1 {e1} mm, e2 {e2} mm");
}

#[test]
fn bad_trials_are_refused_before_anything_runs() {
    for (args, flag) in [
        (vec!["run", "--trials", "0"], "--trials"),
        (vec!["run", "--trials", "2", "--jobs", "0"], "--jobs"),
    ] {
        let out = firetwin(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}

/// docs/variation.md's table of sources holds the code's defaults, key by key.
#[test]
fn the_variation_doc_states_the_code_s_magnitudes() {
    let doc = std::fs::read_to_string(repo_path("docs/variation.md")).unwrap();
    let defaults = toml::Value::try_from(firetwin::scenario::Variation::default()).unwrap();
    let table = defaults.as_table().unwrap();
    let mut checked = 0;
    for (key, value) in table {
        if key == "vary" {
            continue;
        }
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{key}` |")))
            .unwrap_or_else(|| panic!("docs/variation.md has no row for `{key}`"));
        let cell = row.split('|').nth(2).unwrap().trim();
        let stated: toml::Value = toml::from_str::<toml::Table>(&format!("v = {cell}"))
            .unwrap_or_else(|e| panic!("`{key}`: {cell}: {e}"))["v"]
            .clone();
        let as_f64 = |v: &toml::Value| match v {
            toml::Value::Float(f) => vec![*f],
            toml::Value::Integer(i) => vec![*i as f64],
            toml::Value::Array(a) => a
                .iter()
                .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)).unwrap())
                .collect(),
            other => panic!("{other}"),
        };
        assert_eq!(as_f64(&stated), as_f64(value), "`{key}`");
        checked += 1;
    }
    assert_eq!(checked, table.len() - 1);
}
