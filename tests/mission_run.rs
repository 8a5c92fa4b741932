//! `firetwin run` as a test engineer uses it: determinism, a charge too small, a fire the
//! robot cannot do, the summary beside the paper's figures.

mod common;

use std::path::{Path, PathBuf};

use common::{firetwin, python_check, repo_path as repo};

/// The 20A scenario with `edit` applied, written next to a temporary copy of nothing else
/// (the URDF path is made absolute).
fn variant(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo("scenarios/class_20a.toml"))
        .unwrap()
        .replace(
            "\"../urdf/",
            &format!("\"{}/urdf/", env!("CARGO_MANIFEST_DIR")),
        );
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn without_perf(json: &[u8]) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(json).unwrap();
    v.as_object_mut().unwrap().remove("perf");
    v
}

/// `firetwin run` of the shipped 20A scenario with `RAYON_NUM_THREADS` set (Rerun's encoder
/// is the only user of a thread pool); the report and recording go into `dir` as NAME.json
/// and NAME.rrd.
fn run_with_threads(dir: &Path, name: &str, plant: &str, threads: &str) -> serde_json::Value {
    let report = dir.join(format!("{name}.json"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_firetwin"))
        .args([
            "run",
            "scenarios/class_20a.toml",
            "--quiet",
            "--plant",
            plant,
        ])
        .arg("--report")
        .arg(&report)
        .arg("--rrd")
        .arg(dir.join(format!("{name}.rrd")))
        .env("RAYON_NUM_THREADS", threads)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("firetwin runs");
    assert!(
        matches!(out.status.code(), Some(0) | Some(1)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    without_perf(&std::fs::read(report).unwrap())
}

#[test]
fn same_scenario_and_seed_give_the_same_report_and_recording_whatever_the_threads() {
    let dir = tempfile::tempdir().unwrap();
    let a = run_with_threads(dir.path(), "a", "model", "1");
    let b = run_with_threads(dir.path(), "b", "model", "2");
    let c = run_with_threads(dir.path(), "c", "model", "2");
    assert_eq!(a, b, "1 thread against 2");
    assert_eq!(b, c, "run after run");
    // Every recorded value, compared through rerun-sdk's reader: the files' bytes differ
    // by the ids and wall-clock times Rerun stamps on each recording.
    for (x, y) in [("a", "b"), ("b", "c")] {
        python_check(
            "tests/reference/compare_recordings.py",
            &[
                dir.path().join(format!("{x}.rrd")).as_os_str(),
                dir.path().join(format!("{y}.rrd")).as_os_str(),
            ],
        );
    }
    let p = run_with_threads(dir.path(), "p", "physics", "1");
    let q = run_with_threads(dir.path(), "q", "physics", "2");
    assert_eq!(p, q, "the Rapier plant, 1 thread against 2");
    for key in [
        "verdict",
        "reason",
        "timing_s",
        "chassis_tracking",
        "arm_tracking",
        "agent",
        "flames",
        "sim",
    ] {
        assert!(a.get(key).is_some(), "report has no {key}");
    }
    let t = &a["timing_s"];
    for key in ["stage1", "stage2", "total", "discharge"] {
        assert!(t[key].as_f64().unwrap().is_finite(), "timing_s.{key}");
    }
}

/// A recording only watches: a run with `--rrd` gives the report of the same run without
/// one. The Home frame of the fully involved fire is captured only for a recording, with
/// camera noise of its own; the 233B tray's Stage II detections turn on the noise.
#[test]
fn a_recording_does_not_change_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, rrd: bool| {
        let report = dir.path().join(format!("{name}.json"));
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_firetwin"));
        cmd.args([
            "run",
            "scenarios/class_233b.toml",
            "--quiet",
            "--plant",
            "model",
        ])
        .arg("--report")
        .arg(&report)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
        if rrd {
            cmd.arg("--rrd").arg(dir.path().join(format!("{name}.rrd")));
        }
        let out = cmd.output().expect("firetwin runs");
        assert!(
            matches!(out.status.code(), Some(0) | Some(1)),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        without_perf(&std::fs::read(report).unwrap())
    };
    let recorded = run("recorded", true);
    let unrecorded = run("unrecorded", false);
    assert_eq!(recorded, unrecorded, "with --rrd against without");
}

#[test]
fn too_little_charge_fails_with_agent_exhausted() {
    let dir = tempfile::tempdir().unwrap();
    let path = variant(dir.path(), "small.toml", |t| {
        // A 1 kg extinguisher empties in 2.5 s at the 20A case's 0.4 kg/s.
        t.replace("charge_kg = 6.0", "charge_kg = 1.0")
            .replace("discharge_time_s = 15.0", "discharge_time_s = 2.5")
    });
    let out = firetwin(&["run", path.to_str().unwrap(), "--quiet", "--json"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = without_perf(&out.stdout);
    assert_eq!(json["verdict"], "fail");
    assert!(
        json["reason"]
            .as_str()
            .unwrap()
            .starts_with("agent exhausted"),
        "{}",
        json["reason"]
    );
    assert!((json["agent"]["used_kg"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(json["agent"]["remaining_kg"].as_f64().unwrap(), 0.0);
    // The run ends in Stage I, before K5: its total is K1 → End (shorter than Home → End, and
    // at least the 2.5 s the valve was open); it has no Stage I or Stage II time, and the K it
    // did not reach are reported so, not the plan's 11.8 s Stage I.
    let t = &json["timing_s"];
    let f = |k: &str| t[k].as_f64().unwrap();
    assert!(
        f("total") <= f("run") && f("total") >= f("valve_open") && f("total") < 6.0,
        "{t}"
    );
    assert!(t["stage1"].is_null() && t["stage2"].is_null(), "{t}");
    let last = &t["edges"][3];
    assert!(last["chassis_at_k"].is_null(), "{t}");
    assert!(
        last["not_reached"]
            .as_str()
            .is_some_and(|r| r.contains("the run ended")),
        "{t}"
    );
}

#[test]
fn a_fire_the_arm_cannot_do_is_refused_before_any_simulation() {
    // A 60 m/s nozzle: even the plan slowed to a quarter of the scenario's speeds asks a joint
    // for more than its rated speed; the pre-run check names the phase and the point.
    let dir = tempfile::tempdir().unwrap();
    let path = variant(dir.path(), "fast.toml", |t| {
        t.replace("nozzle_speed_mps = 1.4", "nozzle_speed_mps = 60.0")
    });
    let report = dir.path().join("r.json");
    let out = firetwin(&[
        "run",
        path.to_str().unwrap(),
        "--quiet",
        "--report",
        report.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the robot cannot do Stage I on this fire"),
        "{stderr}"
    );
    assert!(stderr.contains("nozzle at ("), "names the point: {stderr}");
    assert!(
        stderr.contains("even at 0.25 of the scenario's speeds"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
    assert!(!report.exists());
}

#[test]
fn the_summary_puts_the_papers_figures_beside_ours() {
    let out = firetwin(&["run", "--quiet"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for (row, paper) in [
        ("mean edge (s)", "2.956"),
        ("Stage I (s)", "11.824"),
        ("Stage II (s)", "3.000"),
        ("total (s)", "14.824"),
    ] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(row))
            .unwrap_or_else(|| panic!("no {row} in {text}"));
        assert!(line.contains(paper), "{line}");
    }
    assert!(text.contains("verdict: "));
}

/// The summary says what each comparison with the paper is: the timing by construction, the
/// tracking predicted on the Rapier plant and no check of the controllers on the model-only
/// one (docs/model.md, "What each figure is").
#[test]
fn the_summary_says_what_each_paper_figure_is() {
    let label = |plant: &str, row: &str| -> String {
        let out = firetwin(&["run", "--quiet", "--plant", plant]);
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        text.lines()
            .find(|l| l.trim_start().starts_with(row))
            .unwrap_or_else(|| panic!("no {row} in {text}"))
            .to_string()
    };
    assert!(label("physics", "Stage I (s)").contains("by construction"));
    assert!(label("physics", "chassis max e2 (mm)").contains("predicted"));
    assert!(label("model", "chassis max e2 (mm)").contains("no check"));
}

/// `firetwin run scenarios/class_20a.toml --quiet --plant model`, from the repository (the
/// output flags added by the caller).
fn run_20a_model() -> std::process::Command {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_firetwin"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR")).args([
        "run",
        "scenarios/class_20a.toml",
        "--quiet",
        "--plant",
        "model",
    ]);
    cmd
}

/// `firetwin run … --log FILE` into `dir`, with its report beside it: (CSV text, report).
fn run_with_log(dir: &Path, name: &str) -> (String, serde_json::Value) {
    let (log, report) = (
        dir.join(format!("{name}.csv")),
        dir.join(format!("{name}.json")),
    );
    let out = run_20a_model()
        .arg("--log")
        .arg(&log)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        std::fs::read_to_string(log).unwrap(),
        without_perf(&std::fs::read(report).unwrap()),
    )
}

#[test]
fn the_control_log_holds_every_control_period_and_gives_back_the_reports_figures() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, report) = run_with_log(dir.path(), "a");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len() as u64, report["sim"]["steps"].as_u64().unwrap());
    let num = |row: &[&str], name: &str| row[col(name)].parse::<f64>().unwrap();
    let stage1: Vec<&Vec<&str>> = rows.iter().filter(|r| r[col("stage1")] == "1").collect();
    assert!(stage1.len() > 1000 && stage1.len() < rows.len());
    // The report's figures, recomputed from the log by their definitions: the chassis' from
    // K1 on.
    let k1 = report["sim"]["stage1_start_s"].as_f64().unwrap();
    let max_abs = |name: &str| {
        stage1
            .iter()
            .filter(|r| num(r, "t_s") >= k1)
            .fold(0.0f64, |m, r| m.max(num(r, name).abs()))
    };
    let chassis = &report["chassis_tracking"];
    assert_eq!(
        1e3 * max_abs("e2_m"),
        chassis["max_e2_mm"].as_f64().unwrap()
    );
    assert_eq!(
        max_abs("e3_rad").to_degrees(),
        chassis["max_e3_deg"].as_f64().unwrap()
    );
    let passes: Vec<_> = stage1
        .iter()
        .filter(|r| r[col("arm_phase")] == "pass")
        .collect();
    let mean_x = passes
        .iter()
        .map(|r| (num(r, "nozzle_x_m") - num(r, "nozzle_ref_x_m")).abs())
        .sum::<f64>()
        / passes.len() as f64;
    let reported = report["arm_tracking"]["mean_abs_mm"]["x"].as_f64().unwrap();
    assert!((1e3 * mean_x - reported).abs() < 1e-9 * reported.max(1e-3));
    // One pass per side that has one, each an unbroken run of control periods over more than
    // half a second (the 20A passes last 1.714 s on the long sides, 0.643 s on the ends), on
    // two sides at least.
    let mut sides = Vec::new();
    for side in ["1", "2", "3", "4"] {
        let t: Vec<f64> = passes
            .iter()
            .filter(|r| r[col("side")] == side)
            .map(|r| num(r, "t_s"))
            .collect();
        if let (Some(first), Some(last)) = (t.first(), t.last()) {
            assert!(last - first > 0.5, "side {side}: {first} … {last}");
            assert!(
                ((last - first) / 0.001 + 1.0 - t.len() as f64).abs() < 0.5,
                "side {side}"
            );
            sides.push(side);
        }
    }
    assert!(sides.len() >= 2, "{sides:?}");
    // Same scenario and seed, same log.
    let (again, _) = run_with_log(dir.path(), "b");
    assert!(csv == again, "the log differs between two runs");
}

#[test]
fn a_log_in_a_missing_directory_is_refused_before_the_run_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("r.json");
    let rrd = dir.path().join("r.rrd");
    let out = run_20a_model()
        .arg("--log")
        .arg(dir.path().join("missing/log.csv"))
        .arg("--report")
        .arg(&report)
        .arg("--rrd")
        .arg(&rrd)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--log") && err.contains("missing"), "{err}");
    assert!(!report.exists() && !rrd.exists());
    // The same file for two outputs is refused too, naming both flags.
    let out = run_20a_model()
        .arg("--log")
        .arg(&report)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--log") && err.contains("--report"), "{err}");
    assert!(!report.exists());
}
