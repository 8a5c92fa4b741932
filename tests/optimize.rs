//! `firetwin optimize` as a designer uses it, on the model-only plant with small budgets: a
//! problem whose answer is known, determinism, bad input, and the URDF it writes.

mod common;

use std::collections::BTreeSet;

use common::{firetwin, json, ok, repo_path, s, shipped_model};
use firetwin::robot::RobotModel;

/// On the model-only plant the shipped 13A design is feasible (the 20A mission there ends
/// after its discharge time since the arm runs in sync with the chassis; see its expect file).
const SCENARIO: &str = "scenarios/class_13a.toml";

fn optimize(args: &[&str]) -> std::process::Output {
    let mut all = vec!["optimize", "--quiet", "--plant", "model"];
    all.extend_from_slice(args);
    firetwin(&all)
}

/// The arm's mass (turret to nozzle) of a URDF, summed from its links independently of the
/// optimiser's own sum.
fn arm_links_mass(model: &RobotModel) -> f64 {
    ["link_1", "link_2", "link_3", "link_4", "link_5", "nozzle"]
        .iter()
        .map(|name| {
            model
                .urdf
                .links
                .iter()
                .find(|l| &l.name == name)
                .unwrap()
                .inertial
                .mass
                .value
        })
        .sum()
}

#[test]
fn the_lightest_link_3_is_the_lower_bound_and_the_arm_mass_follows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mass.json");
    let (lo, hi) = (10.0, 30.0);
    let run = optimize(&[
        SCENARIO,
        "--vary",
        &format!("mass.link_3={lo}:{hi}"),
        "--objective",
        "arm_mass",
        "--budget",
        "18",
        "--jobs",
        "2",
        "--out",
        s(&out),
    ]);
    ok(&run);
    let trace = json(&out);
    let evaluations = trace["evaluations"].as_array().unwrap();
    assert_eq!(evaluations.len(), 18, "6 particles × 3 rounds");
    assert_eq!(trace["feasible"], true);
    let best = &evaluations[trace["best"].as_u64().unwrap() as usize];
    assert_eq!(best["status"], "feasible");
    // A lighter link only lowers the torques, so the lower bound is feasible and optimal.
    let value = best["values"][0].as_f64().unwrap();
    assert!(
        value - lo <= 0.05 * (hi - lo),
        "best mass.link_3 = {value}, expected ≈ {lo}"
    );
    let shipped = shipped_model();
    let link_3 = shipped
        .urdf
        .links
        .iter()
        .find(|l| l.name == "link_3")
        .unwrap()
        .inertial
        .mass
        .value;
    let expected = arm_links_mass(&shipped) - link_3 + value;
    let objective = best["objective"].as_f64().unwrap();
    assert!(
        (objective - expected).abs() < 1e-9,
        "arm_mass {objective}, by the URDF's links {expected}"
    );
    // The start is the user's design: link_3's shipped mass.
    assert_eq!(evaluations[0]["values"][0].as_f64().unwrap(), link_3);
    let written = RobotModel::load(dir.path().join("mass.best.urdf")).unwrap();
    assert!((arm_links_mass(&written) - expected).abs() < 1e-9);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("best    evaluation"), "{stdout}");
}

#[test]
fn the_same_seed_gives_the_same_trace_and_urdf_whatever_the_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let run = |jobs: &str, seed: &str, name: &str| {
        let out = dir.path().join(format!("{name}.csv"));
        ok(&optimize(&[
            SCENARIO,
            "--vary",
            "arm.a3=1.5:1.9",
            "--vary",
            "mass.link_2=20:35",
            "--objective",
            "peak_joint_torque",
            "--budget",
            "16",
            "--seed",
            seed,
            "--jobs",
            jobs,
            "--out",
            s(&out),
        ]));
        let urdf = std::fs::read(dir.path().join(format!("{name}.best.urdf"))).ok();
        (std::fs::read_to_string(&out).unwrap(), urdf)
    };
    let (one, urdf_one) = run("1", "7", "one");
    let (two, urdf_two) = run("2", "7", "two");
    assert_eq!(one.lines().count(), 1 + 16, "{one}");
    assert_eq!(one, two, "the trace depends on --jobs");
    assert_eq!(urdf_one, urdf_two);
    assert!(urdf_one.is_some(), "no feasible design:\n{one}");
    let (other, _) = run("2", "8", "other");
    assert_ne!(one, other, "the seed changes nothing");
}

#[test]
fn bad_input_is_refused_naming_the_flag_with_no_file_written() {
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["--vary", "arm.a3=1.9:1.5"],
            "--vary",
            "LO must be below HI",
        ),
        (
            &["--vary", "arm.a3=1.5:1.5"],
            "--vary",
            "LO must be below HI",
        ),
        (&["--vary", "arm.a3=1.5"], "--vary", "LO:HI"),
        (&["--vary", "arm.zz=1:2"], "--vary", "not a scenario value"),
        (
            &["--vary", "mass.no_link=1:2"],
            "--vary",
            "no link 'no_link'",
        ),
        (
            &["--vary", "mass.link_3=-5:30"],
            "--vary",
            "LO = -5 is outside mass.link_3's valid range",
        ),
        (
            &["--vary", "arm.a2=0:1.2"],
            "--vary",
            "LO = 0 is outside arm.a2's valid range",
        ),
        (
            &["--vary", "chassis.speed_mps=-1:1"],
            "--vary",
            "LO = -1 is outside chassis.speed_mps's valid range",
        ),
        (
            &["--vary", "arm.a3=1.5:1.9", "--objective", "fastest"],
            "--objective",
            "arm_mass",
        ),
        (
            &["--vary", "arm.a3=1.5:1.9", "--budget", "0"],
            "--budget",
            "at least 1",
        ),
        (
            &["--vary", "arm.a3=1.5:1.9", "--jobs", "0"],
            "--jobs",
            "at least 1",
        ),
    ];
    for (args, flag, message) in cases {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("trace.csv");
        let mut all = vec![SCENARIO];
        all.extend_from_slice(args);
        if !args.contains(&"--objective") {
            all.extend_from_slice(&["--objective", "arm_mass"]);
        }
        if !args.contains(&"--budget") {
            all.extend_from_slice(&["--budget", "4"]);
        }
        all.extend_from_slice(&["--out", s(&out)]);
        let run = optimize(&all);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(run.stdout.is_empty(), "{args:?}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
    // An --out in a folder that does not exist is refused before the search.
    let dir = tempfile::tempdir().unwrap();
    let run = optimize(&[
        SCENARIO,
        "--vary",
        "arm.a3=1.5:1.9",
        "--objective",
        "arm_mass",
        "--out",
        s(&dir.path().join("missing/t.csv")),
    ]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--out"));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    // The unknown objective's message lists every valid one.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    let run = optimize(&[
        SCENARIO,
        "--vary",
        "arm.a3=1.5:1.9",
        "--objective",
        "fastest",
        "--out",
        s(&out),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    for name in ["arm_mass", "peak_joint_torque", "link_length_sum"] {
        assert!(stderr.contains(name), "{stderr}");
    }
}

/// Line numbers (1-based, inclusive) of the named top-level elements of a URDF.
fn element_lines(text: &str, names: &[&str]) -> BTreeSet<usize> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let line = |pos: usize| text[..pos].matches('\n').count() + 1;
    let mut lines = BTreeSet::new();
    for node in doc.root_element().children().filter(|n| n.is_element()) {
        if node.attribute("name").is_some_and(|n| names.contains(&n)) {
            let r = node.range();
            lines.extend(line(r.start)..=line(r.end));
        }
    }
    lines
}

#[test]
fn the_written_urdf_loads_and_differs_only_in_the_varied_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("design.json");
    let input = std::fs::read_to_string(repo_path("urdf/fire_manipulator.urdf")).unwrap();
    ok(&optimize(&[
        SCENARIO,
        "--vary",
        "arm.a3=1.5:1.9",
        "--vary",
        "mass.link_2=20:35",
        "--objective",
        "link_length_sum",
        "--budget",
        "8",
        "--out",
        s(&out),
    ]));
    assert_eq!(
        std::fs::read_to_string(repo_path("urdf/fire_manipulator.urdf")).unwrap(),
        input,
        "the user's URDF was written"
    );
    let trace = json(&out);
    let best = &trace["evaluations"][trace["best"].as_u64().unwrap() as usize];
    let (a3, m2) = (
        best["values"][0].as_f64().unwrap(),
        best["values"][1].as_f64().unwrap(),
    );
    let file = dir.path().join("design.best.urdf");
    let written = RobotModel::load(&file).unwrap();
    let shipped = shipped_model();
    // Table 2's dimensions: a3 as found, the rest as shipped.
    let (g, h) = (written.geometry, shipped.geometry);
    assert_eq!(g.a3, a3);
    assert_eq!(
        [g.a1, g.a2, g.a4, g.a5, g.d1, g.y5p],
        [h.a1, h.a2, h.a4, h.a5, h.d1, h.y5p]
    );
    for (w, s) in written.urdf.links.iter().zip(&shipped.urdf.links) {
        let expected = if w.name == "link_2" {
            m2
        } else {
            s.inertial.mass.value
        };
        assert_eq!(w.inertial.mass.value, expected, "{}", w.name);
    }
    assert_eq!(written.limits, shipped.limits);
    // Text: the same lines, changed only inside link_2 (its mass and inertia), link_3 (the
    // beam a3 stretches) and joint_level (whose origin is a3).
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(text.lines().count(), input.lines().count());
    let allowed = element_lines(&input, &["link_2", "link_3", "joint_level"]);
    let changed: Vec<usize> = input
        .lines()
        .zip(text.lines())
        .enumerate()
        .filter(|(_, (a, b))| a != b)
        .map(|(i, _)| i + 1)
        .collect();
    assert!(!changed.is_empty());
    for line in &changed {
        assert!(
            allowed.contains(line),
            "line {line} changed outside the varied elements"
        );
    }
}
