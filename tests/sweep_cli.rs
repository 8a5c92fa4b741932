//! `firetwin sweep` and `firetwin sweep-merge` as a designer and a batch scheduler use them.
//! Mission results are not pinned here (the planner evolves); the relations are.

mod common;

use std::path::Path;

use common::{firetwin, json, ok, repo_path, s};
use serde_json::Value;

const SCENARIO: &str = "scenarios/class_20a.toml";

fn sweep(args: &[&str]) -> std::process::Output {
    // The model-only plant: these tests check the sweep's mechanics, not the missions.
    let mut all = vec!["sweep", SCENARIO, "--quiet", "--plant", "model"];
    all.extend_from_slice(args);
    firetwin(&all)
}

#[test]
fn an_a3_sweep_gives_r_max_by_the_formula_and_the_torques_follow() {
    let urdf_before = std::fs::read(repo_path("urdf/fire_manipulator.urdf")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a3.json");
    let csv = dir.path().join("a3.csv");
    ok(&sweep(&[
        "--set",
        "arm.a3=1.2:1.8:5",
        "--jobs",
        "2",
        "--out",
        s(&out),
        "--out",
        s(&csv),
    ]));
    let result = json(&out);
    let rows = result["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    // The shipped arm's a2 and ψ range (Table 2; ψ between links 2 and 3 in [30°, 165°],
    // which the URDF gives to 8 digits: hence µm, not nm).
    let a2: f64 = 1.0;
    let span = |a3: f64, psi_deg: f64| {
        (a2 * a2 + a3 * a3 - 2.0 * a2 * a3 * psi_deg.to_radians().cos()).sqrt()
    };
    let mut ran = Vec::new();
    for (i, (row, a3)) in rows.iter().zip([1.2, 1.35, 1.5, 1.65, 1.8]).enumerate() {
        assert_eq!(row["index"], i);
        assert_eq!(row["values"][0].as_f64().unwrap(), a3);
        let r_max = row["r_max_m"].as_f64().unwrap();
        let r_min = row["r_min_m"].as_f64().unwrap();
        assert!(
            (r_max - span(a3, 165.0)).abs() < 1e-6,
            "a3 {a3}: r_max {r_max}"
        );
        assert!(
            (r_min - span(a3, 30.0)).abs() < 1e-6,
            "a3 {a3}: r_min {r_min}"
        );
        match row["verdict"].as_str().unwrap() {
            "pass" | "fail" => {
                let r = &row["results"];
                assert!(r["total_s"].as_f64().unwrap() > 0.0);
                ran.push((a3, r["tau3_peak_nm"].as_f64().unwrap()));
            }
            "invalid" => {
                assert!(row["results"].is_null());
                assert!(!row["reason"].as_str().unwrap().is_empty());
            }
            v => panic!("verdict {v}"),
        }
    }
    // The shipped a3 = 1.7 runs, so the neighbours 1.5 and 1.65 do too.
    assert!(ran.len() >= 2, "{ran:?}");
    // Joint D carries link 3: its peak torque changes with the link's length.
    for pair in ran.windows(2) {
        assert!((pair[0].1 - pair[1].1).abs() > 1.0, "{ran:?}");
    }
    // The CSV holds the same rows: header + 5 lines, the key as a column.
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 6);
    assert!(lines[0].starts_with("index,arm.a3,verdict,reason,r_min_m,r_max_m,"));
    assert!(lines[0].contains("total_s") && lines[0].contains("tau2_peak_nm"));
    assert!(lines[3].starts_with("2,1.5,"));
    // The user's URDF was never written.
    assert_eq!(
        std::fs::read(repo_path("urdf/fire_manipulator.urdf")).unwrap(),
        urdf_before
    );
}

#[test]
fn the_product_counts_the_first_key_slowest_and_speed_changes_the_mission_time() {
    let out = sweep(&[
        "--set",
        "chassis.speed_mps=0.7:0.88:2",
        "--set",
        "arm.a3=1.5:1.7:2",
        "--jobs",
        "2",
    ]);
    ok(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<Vec<&str>> = text.lines().map(csv_fields).collect();
    assert_eq!(
        lines[0][..4],
        ["index", "chassis.speed_mps", "arm.a3", "verdict"]
    );
    let keys: Vec<(&str, &str)> = lines[1..].iter().map(|l| (l[1], l[2])).collect();
    assert_eq!(
        keys,
        [
            ("0.7", "1.5"),
            ("0.7", "1.7"),
            ("0.88", "1.5"),
            ("0.88", "1.7")
        ]
    );
    let column = |name: &str| lines[0].iter().position(|c| *c == name).unwrap();
    let stage1 = |row: usize| lines[row][column("stage1_s")].parse::<f64>().unwrap();
    // Same path, slower chassis: a longer Stage I, whatever the arm.
    assert!(
        stage1(1) > stage1(3) + 0.5,
        "{} vs {}",
        stage1(1),
        stage1(3)
    );
    assert!(
        stage1(2) > stage1(4) + 0.5,
        "{} vs {}",
        stage1(2),
        stage1(4)
    );
}

#[test]
fn variants_the_robot_cannot_do_are_rows_with_their_reason() {
    let out = sweep(&[
        "--set",
        "mass.link_3=22:2022:2",
        "--set",
        "arm.a2=-0.5:1:2",
        "--jobs",
        "1",
    ]);
    ok(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 4);
    // a2 < 0: the loader's message, naming the user's URDF and its line, not a temporary file.
    let urdf = std::fs::read_to_string(repo_path("urdf/fire_manipulator.urdf")).unwrap();
    let line = 1 + urdf
        .lines()
        .position(|l| l.contains(r#"<joint name="joint_d""#))
        .unwrap();
    let expected = format!("fire_manipulator.urdf:{line}: joint 'joint_d'");
    for row in [rows[0], rows[2]] {
        assert!(row.contains(",invalid,"), "{row}");
        assert!(row.contains(&expected), "{row}");
        assert!(!row.contains("firetwin-sweep-"), "{row}");
    }
    // 2 t on link 3: over the effort limit, refused before simulating.
    assert!(rows[3].contains(",invalid,"), "{}", rows[3]);
    assert!(rows[3].contains("N·m"), "{}", rows[3]);
    assert!(!rows[1].contains(",invalid,"), "{}", rows[1]);
}

/// A finished sweep leaves nothing in the temp folder: not its own folder, not a variant's
/// URDF or scenario, whether the variant ran or was refused.
#[test]
fn a_finished_sweep_leaves_no_temp_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_firetwin"))
        .args([
            "sweep", SCENARIO, "--quiet", "--plant", "model", "--jobs", "2",
        ])
        // A URDF key (each variant writes its URDF) over a value the loader refuses.
        .args([
            "--set",
            "arm.a2=-0.5:1:2",
            "--set",
            "chassis.speed_mps=0.8:0.88:2",
        ])
        .env("TMPDIR", tmp.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    ok(&out);
    let rows = String::from_utf8(out.stdout).unwrap();
    assert_eq!(rows.matches(",invalid,").count(), 2, "{rows}");
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(left.is_empty(), "left in the temp folder: {left:?}");
}

#[test]
fn shards_merged_equal_the_unsharded_sweep_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let axes = [
        "--set",
        "mass.link_3=22:2022:2",
        "--set",
        "chassis.speed_mps=0.8:0.9:3",
    ];
    let run = |extra: &[&str]| {
        let mut args = axes.to_vec();
        args.extend_from_slice(extra);
        ok(&sweep(&args));
    };
    run(&[
        "--jobs",
        "1",
        "--out",
        s(&p("whole.json")),
        "--out",
        s(&p("whole.csv")),
    ]);
    run(&["--jobs", "2", "--out", s(&p("jobs2.json"))]);
    for i in 1..=3 {
        let shard = format!("{i}/3");
        run(&[
            "--jobs",
            "2",
            "--shard",
            &shard,
            "--out",
            s(&p(&format!("s{i}.json"))),
        ]);
    }
    let whole = std::fs::read(p("whole.json")).unwrap();
    assert_eq!(
        std::fs::read(p("jobs2.json")).unwrap(),
        whole,
        "--jobs changes nothing"
    );
    assert_eq!(json(&p("s2.json"))["rows"].as_array().unwrap().len(), 2);

    let merge = |files: &[&Path], out: &Path| {
        let mut args = vec!["sweep-merge"];
        args.extend(files.iter().map(|f| s(f)));
        args.extend(["--out", s(out)]);
        firetwin(&args)
    };
    let (s1, s2, s3) = (p("s1.json"), p("s2.json"), p("s3.json"));
    ok(&merge(&[&s3, &s1, &s2], &p("merged.json")));
    ok(&merge(&[&s1, &s2, &s3], &p("merged.csv")));
    assert_eq!(std::fs::read(p("merged.json")).unwrap(), whole);
    assert_eq!(
        std::fs::read(p("merged.csv")).unwrap(),
        std::fs::read(p("whole.csv")).unwrap()
    );

    // A shard missing, given twice, from another sweep, or cut short: refused, nothing written.
    let mut other = json(&s3);
    other["sweep"]["axes"][1]["to"] = 0.95.into();
    std::fs::write(p("other.json"), other.to_string()).unwrap();
    let mut short = json(&s3);
    short["rows"].as_array_mut().unwrap().pop();
    std::fs::write(p("short.json"), short.to_string()).unwrap();
    let (other, short) = (p("other.json"), p("short.json"));
    for (files, message) in [
        (vec![&s1, &s2], "shard 3/3 is missing"),
        (vec![&s1, &s2, &s2], "shard 2/3 is also"),
        (vec![&s1, &s2, &other], "different sweep"),
        (vec![&s1, &s2, &short], "not the variants of shard 3/3"),
        (vec![&p("whole.json")], "not a shard"),
    ] {
        let files: Vec<&Path> = files.iter().map(|f| f.as_path()).collect();
        let bad = p("bad.json");
        let out = merge(&files, &bad);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{message}: {stderr}");
        assert!(stderr.contains(message), "{message}: {stderr}");
        assert!(!bad.exists());
    }
}

#[test]
fn bad_input_exits_2_with_a_message_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    for (args, message) in [
        (vec!["--set", "arm.a9=1:2:2"], "unknown field `a9`"),
        (
            vec!["--set", "chassis.speedd_mps=1:2:2"],
            "unknown field `speedd_mps`",
        ),
        (vec!["--set", "arm.a3=1:2"], "expected FROM:TO:N"),
        (
            vec!["--set", "arm.a3=1:2:0"],
            "N must be a whole number ≥ 1",
        ),
        (vec!["--set", "arm.a3=1:2:1"], "FROM and TO must be equal"),
        (vec!["--set", "arm.a3=1:x:2"], "'x' is not a finite number"),
        (vec!["--set", "mass.link_9=1:2:2"], "no link 'link_9'"),
        (
            vec!["--set", "fire.rating=13:34:3"],
            "takes whole numbers; 23.5",
        ),
        (vec!["--set", "fire.class=1:1:1"], "fire.class is a string"),
        (vec!["--set", "chassis.smc=1:2:2"], "chassis.smc is a table"),
        (
            vec!["--set", "chassis.speed_mps.x=1:2:2"],
            "chassis.speed_mps is a value",
        ),
        (vec!["--set", "robot.urdf=1:1:1"], "set by the sweep itself"),
        (
            vec!["--set", "arm.a3=1:2:2", "--set", "arm.a3=1:2:2"],
            "given twice",
        ),
        (
            vec!["--set", "arm.a3=1:2:2", "--shard", "4/3"],
            "--shard 4/3",
        ),
        (vec!["--set", "arm.a3=1:2:2", "--jobs", "0"], "--jobs"),
    ] {
        let mut args = args.clone();
        args.extend(["--out", s(&out)]);
        let result = sweep(&args);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let txt = dir.path().join("out.txt");
    let result = sweep(&["--set", "arm.a3=1:2:2", "--out", s(&txt)]);
    assert_eq!(result.status.code(), Some(2));
    assert!(!txt.exists());
}

/// The fields of one CSV line; a quoted field (a reason with commas) is one field, quotes off.
fn csv_fields(line: &str) -> Vec<&str> {
    let mut fields = Vec::new();
    let mut rest = line;
    loop {
        if let Some(quoted) = rest.strip_prefix('"') {
            let end = quoted.find('"').expect("closing quote");
            fields.push(&quoted[..end]);
            rest = &quoted[end + 1..];
        } else {
            let end = rest.find(',').unwrap_or(rest.len());
            fields.push(&rest[..end]);
            rest = &rest[end..];
        }
        match rest.strip_prefix(',') {
            Some(r) => rest = r,
            None => return fields,
        }
    }
}

/// The default plant is the Rapier one: a one-variant sweep runs its mission there, with the
/// scenario's slip model found from the variant's own folder (its path is made absolute), and
/// gives the verdict and the figures `run` gives.
#[test]
fn a_physics_sweep_runs_the_rapier_mission_with_the_slip_model() {
    let dir = tempfile::tempdir().unwrap();
    let out_json = dir.path().join("rows.json");
    let out = firetwin(&[
        "sweep",
        SCENARIO,
        "--quiet",
        "--set",
        "chassis.speed_mps=0.88:0.88:1",
        "--out",
        s(&out_json),
    ]);
    ok(&out);
    let rows = json(&out_json);
    assert_eq!(rows["sweep"]["plant"], "physics");
    let row = &rows["rows"][0];
    let run = firetwin(&["run", SCENARIO, "--quiet", "--json"]);
    let report: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(row["verdict"], report["verdict"], "{row}");
    let e2 = report["chassis_tracking"]["max_e2_mm"].as_f64().unwrap();
    assert!(
        (row["results"]["max_e2_mm"].as_f64().unwrap() - e2).abs() < 1e-9,
        "{row} vs e2 {e2}"
    );
}

#[test]
fn a_shard_run_with_another_slip_model_does_not_merge() {
    // The scenario, its URDF and its slip model copied, so that the slip model can change.
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    for sub in ["scenarios", "urdf"] {
        std::fs::create_dir(p(sub)).unwrap();
    }
    for file in [
        "scenarios/class_20a.toml",
        "urdf/fire_manipulator.urdf",
        "urdf/fire_manipulator.slip.toml",
    ] {
        std::fs::copy(repo_path(file), p(file)).unwrap();
    }
    let scenario = p("scenarios/class_20a.toml");
    let shard = |i: usize| {
        let out = p(&format!("s{i}.json"));
        let shard = format!("{i}/2");
        ok(&firetwin(&[
            "sweep",
            s(&scenario),
            "--quiet",
            "--plant",
            "model",
            "--set",
            "chassis.speed_mps=0.8:0.9:2",
            "--shard",
            &shard,
            "--out",
            s(&out),
        ]));
        out
    };
    let s1 = shard(1);
    let slip = p("urdf/fire_manipulator.slip.toml");
    let mut text = std::fs::read_to_string(&slip).unwrap();
    text.push_str("# re-identified\n");
    std::fs::write(&slip, text).unwrap();
    let s2 = shard(2);
    let merged = p("merged.csv");
    let out = firetwin(&["sweep-merge", s(&s1), s(&s2), "--out", s(&merged)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("different sweep"), "{stderr}");
    assert!(!merged.exists());
}

#[test]
fn a_sweep_with_rrd_charts_each_variants_figures_against_the_swept_axis() {
    let dir = tempfile::tempdir().unwrap();
    let (rows, rrd) = (dir.path().join("a3.json"), dir.path().join("a3.rrd"));
    ok(&sweep(&[
        "--set",
        "arm.a3=1.5:1.9:3",
        "--out",
        s(&rows),
        "--rrd",
        s(&rrd),
    ]));
    assert!(!dir.path().join("a3.rrd.partial").exists());
    common::python_check(
        "tests/reference/check_sweep_recording.py",
        &[rrd.as_os_str(), rows.as_os_str()],
    );
    // A recording that cannot be created is refused before any variant runs: exit 2, the
    // file named, no --out file.
    let (rows, missing) = (
        dir.path().join("second.json"),
        dir.path().join("no_such_dir").join("a3.rrd"),
    );
    let out = sweep(&[
        "--set",
        "arm.a3=1.5:1.9:3",
        "--out",
        s(&rows),
        "--rrd",
        s(&missing),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(s(&missing)), "{stderr}");
    assert!(!rows.exists() && !missing.exists());
}
