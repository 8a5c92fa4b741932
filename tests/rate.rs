//! `firetwin rate`: the rating ladder as a test engineer uses it. On the model-only plant
//! with a few rungs (`--ratings`), so that it stays quick; the missions' results are not
//! pinned here (`tests/library_fires.rs` pins them), only their agreement with `firetwin
//! run` (one trial a rung with the scenario's own variation, none: exactly `run`'s mission),
//! and the standard's two-of-three rule over the trials.

mod common;

use std::path::{Path, PathBuf};

use common::{firetwin, json, ok, repo_path, s, with_absolute_robot_paths};
use firetwin::fire::{FireClass, RatingSource};
use firetwin::rate::{
    rating_text, rule_verdict, ClassRating, Inversion, RungRow, RungSummary, RungVerdict,
};

const SCENARIO: &str = "scenarios/class_20a.toml";

/// One trial a rung, nothing varied: each rung is exactly `firetwin run`'s mission.
fn rate(args: &[&str]) -> std::process::Output {
    let mut all = vec![
        "rate", SCENARIO, "--quiet", "--plant", "model", "--trials", "1", "--vary", "scenario",
    ];
    all.extend_from_slice(args);
    firetwin(&all)
}

/// Trials as a user runs them: every source of `[variation]` varied.
fn rate_trials(args: &[&str]) -> std::process::Output {
    let mut all = vec!["rate", SCENARIO, "--quiet", "--plant", "model"];
    all.extend_from_slice(args);
    firetwin(&all)
}

/// `scenarios/class_20a.toml` with only `[fire]` changed, written into `dir` with its robot
/// files named absolutely: what a user does to run one fire of the ladder.
fn single_fire_scenario(dir: &Path, class: &str, rating: u32) -> PathBuf {
    let text = std::fs::read_to_string(repo_path(SCENARIO)).unwrap();
    let changed = with_absolute_robot_paths(&text)
        .replace("class = \"A\"", &format!("class = \"{class}\""))
        .replace("rating = 20", &format!("rating = {rating}"));
    assert_ne!(changed, text);
    let file = dir.join(format!("{rating}{class}.toml"));
    std::fs::write(&file, changed).unwrap();
    file
}

#[test]
fn each_rung_agrees_with_a_single_run_of_the_same_fire() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ladder.json");
    // On the model-only plant 8A passes and 55A fails; every tray is attempted (a refused rung,
    // should one come back, must agree with `run`'s exit 2).
    ok(&rate(&[
        "--class",
        "both",
        "--ratings",
        "8,21,55",
        "--jobs",
        "2",
        "--out",
        s(&out),
    ]));
    let result = json(&out);
    let rows = result["rows"].as_array().unwrap();
    let fires: Vec<&str> = rows.iter().map(|r| r["fire"].as_str().unwrap()).collect();
    assert_eq!(fires, ["8A", "21A", "55A", "8B", "21B", "55B"]);
    let mut verdicts = Vec::new();
    for row in rows {
        let fire = row["fire"].as_str().unwrap();
        let class = row["class"].as_str().unwrap();
        let rating = row["rating"].as_u64().unwrap() as u32;
        let scenario = single_fire_scenario(dir.path(), class, rating);
        let report = dir.path().join(format!("{fire}.json"));
        let run = firetwin(&[
            "run",
            s(&scenario),
            "--quiet",
            "--plant",
            "model",
            "--report",
            s(&report),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        let verdict = row["verdict"].as_str().unwrap();
        verdicts.push(verdict.to_string());
        match verdict {
            "refused" => {
                assert_eq!(run.status.code(), Some(2), "{fire}: {stderr}");
                let reason = row["reason"].as_str().unwrap();
                assert!(!reason.is_empty());
                assert!(
                    stderr.contains(reason),
                    "{fire}: {reason:?} not in {stderr}"
                );
                assert!(row["total_s"].is_null());
            }
            _ => {
                let r = json(&report);
                assert_eq!(r["verdict"].as_str().unwrap(), verdict, "{fire}");
                assert_eq!(
                    run.status.code(),
                    Some(if verdict == "pass" { 0 } else { 1 })
                );
                assert_eq!(row["reason"], r["reason"], "{fire}");
                assert_eq!(row["total_s"], r["timing_s"]["total"], "{fire}");
                assert_eq!(row["stage1_s"], r["timing_s"]["stage1"], "{fire}");
                assert_eq!(row["agent_used_kg"], r["agent"]["used_kg"], "{fire}");
                assert_eq!(row["burning_cells"], r["flames"]["burning_cells"], "{fire}");
            }
        }
    }
    for v in ["pass", "fail"] {
        assert!(verdicts.iter().any(|x| x == v), "no {v} in {verdicts:?}");
    }
    // The ratings follow from the rows: the highest pass of each class.
    for (i, class) in ["A", "B"].iter().enumerate() {
        let of = |v: &str| -> Vec<u64> {
            rows.iter()
                .filter(|r| r["class"] == *class && r["verdict"] == v)
                .map(|r| r["rating"].as_u64().unwrap())
                .collect()
        };
        let c = &result["classes"][i];
        assert_eq!(c["class"], *class);
        assert_eq!(c["highest_passed"].as_u64(), of("pass").into_iter().max());
        assert_eq!(c["refused"], serde_json::json!(of("refused")));
    }
}

#[test]
fn the_output_is_the_same_with_one_job_or_two() {
    let dir = tempfile::tempdir().unwrap();
    let mut texts = Vec::new();
    for jobs in ["1", "2"] {
        let json = dir.path().join(format!("jobs{jobs}.json"));
        let csv = dir.path().join(format!("jobs{jobs}.csv"));
        let out = rate(&[
            "--class",
            "both",
            "--ratings",
            "8,13,21",
            "--jobs",
            jobs,
            "--out",
            s(&json),
            "--out",
            s(&csv),
        ]);
        ok(&out);
        texts.push((
            std::fs::read(&json).unwrap(),
            std::fs::read(&csv).unwrap(),
            out.stdout,
        ));
    }
    assert!(texts[0] == texts[1], "--jobs 1 and --jobs 2 differ");
    // The ladder's order: class A ascending, then class B.
    let fires: Vec<String> = json(&dir.path().join("jobs2.json"))["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["fire"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(fires, ["8A", "13A", "21A", "8B", "13B", "21B"]);
}

#[test]
fn csv_and_json_hold_the_same_rows_and_stdout_the_rating() {
    let dir = tempfile::tempdir().unwrap();
    let json_file = dir.path().join("r.json");
    let csv_file = dir.path().join("r.csv");
    let out = rate(&[
        "--ratings",
        "8,21",
        "--out",
        s(&json_file),
        "--out",
        s(&csv_file),
    ]);
    ok(&out);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let result = json(&json_file);
    assert!(
        stdout.contains(&format!("rating: {}\n", result["rating"].as_str().unwrap())),
        "{stdout}"
    );
    for row in result["rows"].as_array().unwrap() {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("{} ", row["fire"].as_str().unwrap())))
            .unwrap_or_else(|| panic!("no line for {} in {stdout}", row["fire"]));
        assert!(line.contains(row["verdict"].as_str().unwrap()), "{line}");
    }
    // Python's csv module reads the CSV back; every cell equals the JSON's.
    let script = r#"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
ref = json.load(open(sys.argv[2]))["rows"]
assert len(rows) == len(ref), (len(rows), len(ref))
for got, want in zip(rows, ref):
    for key in ["fire", "class", "verdict", "reason"]:
        assert got[key] == str(want[key]), (key, got[key], want[key])
    assert int(got["rating"]) == want["rating"]
    for key in ["stage1_s", "total_s", "discharge_s", "agent_used_kg", "burning_cells"]:
        if want[key] is None:
            assert got[key] == "", (key, got[key])
        else:
            assert float(got[key]) == want[key], (key, got[key], want[key])
print("ok")
"#;
    let check = std::process::Command::new("python3")
        .args(["-c", script, s(&csv_file), s(&json_file)])
        .output()
        .expect("python3 runs");
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    // Reasons with commas, quotes and a line break, written by the library, read the same way.
    let mut rows = vec![
        row(FireClass::A, 8, RungVerdict::Refused),
        row(FireClass::A, 13, RungVerdict::Fail),
    ];
    rows[0].reason = "side 1, \"approach\": out of reach,\nsee the plan".into();
    rows[1].total_s = Some(12.5);
    rows[1].burning_cells = Some(3);
    let file = firetwin::rate::RateFile::new(
        serde_json::from_value(result["rate"].clone()).unwrap(),
        rows,
    );
    std::fs::write(&csv_file, file.to_csv()).unwrap();
    std::fs::write(&json_file, file.to_json()).unwrap();
    let check = std::process::Command::new("python3")
        .args(["-c", script, s(&csv_file), s(&json_file)])
        .output()
        .expect("python3 runs");
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}

#[test]
fn rrd_charts_each_rungs_figures_against_its_rating_per_class() {
    let dir = tempfile::tempdir().unwrap();
    let (rows, rrd) = (
        dir.path().join("ladder.json"),
        dir.path().join("ladder.rrd"),
    );
    // Five trials a rung: the pass probability is charted with its interval.
    ok(&rate_trials(&[
        "--class",
        "both",
        "--ratings",
        "8,13",
        "--trials",
        "5",
        "--out",
        s(&rows),
        "--rrd",
        s(&rrd),
    ]));
    assert!(!dir.path().join("ladder.rrd.partial").exists());
    common::python_check(
        "tests/reference/check_rate_recording.py",
        &[rrd.as_os_str(), rows.as_os_str()],
    );
    // A recording that cannot be created is refused before any rung runs: exit 2, the file
    // named, and no output at all (no --out file, no table).
    let (rows, missing) = (
        dir.path().join("second.json"),
        dir.path().join("no_such_dir").join("ladder.rrd"),
    );
    let run = rate(&["--ratings", "8", "--out", s(&rows), "--rrd", s(&missing)]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(s(&missing)), "{stderr}");
    assert!(run.stdout.is_empty());
    assert!(!rows.exists() && !missing.exists());
    assert!(!dir.path().join("no_such_dir").exists());
}

#[test]
fn bad_input_exits_2_names_the_file_and_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ladder.json");
    let text = std::fs::read_to_string(repo_path(SCENARIO)).unwrap();
    let absolute = with_absolute_robot_paths(&text);
    let cases = [
        (
            "unknown_field.toml",
            absolute.replace("[chassis]\n", "[chassis]\nspeeed_mps = 0.9\n"),
            "speeed_mps",
        ),
        (
            "parse_error.toml",
            absolute.replace("charge_kg = 6.0", "charge_kg = = 6.0"),
            "charge_kg",
        ),
        (
            "out_of_range.toml",
            absolute.replace("[chassis]\n", "[time]\nmax_sim_s = -1.0\n\n[chassis]\n"),
            "time.max_sim_s",
        ),
    ];
    for (name, content, field) in cases {
        assert_ne!(content, absolute, "{name}");
        let file = dir.path().join(name);
        std::fs::write(&file, content).unwrap();
        let run = firetwin(&[
            "rate",
            s(&file),
            "--quiet",
            "--plant",
            "model",
            "--ratings",
            "13",
            "--out",
            s(&out),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{name}: {stderr}");
        assert!(stderr.contains(name), "{name}: {stderr}");
        assert!(stderr.contains(field), "{name}: {stderr}");
        assert!(run.stdout.is_empty(), "{name}");
        assert!(!out.exists(), "{name}: wrote {}", out.display());
    }
    let txt = dir.path().join("ladder.txt");
    for (args, flag) in [
        (vec!["--out", s(&txt)], "--out"),
        (vec!["--ratings", "7"], "--ratings"),
        (vec!["--class", "B", "--ratings", "20"], "--ratings"),
        // The paper's 20A is a scenario, not a rung of the standard's ladder.
        (vec!["--ratings", "20"], "--ratings"),
        (vec!["--ratings", "8,8"], "--ratings"),
        (vec!["--trials", "0"], "--trials"),
        (vec!["--jobs", "0"], "--jobs"),
    ] {
        let mut all = args.clone();
        all.extend(["--out", s(&out)]);
        let run = rate(&all);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?}");
        assert!(!txt.exists(), "{args:?}");
    }
}

#[test]
fn a_scenario_whose_own_fire_is_refused_still_rates_the_others() {
    // The shipped 34B tray is refused by today's planner (`run` exits 2); rate runs the
    // ladder and shows each rung as it comes, whatever the planner does with 34B later.
    let out = firetwin(&[
        "rate",
        "scenarios/class_34b.toml",
        "--quiet",
        "--plant",
        "model",
        "--class",
        "both",
        "--ratings",
        "13,34",
        "--trials",
        "1",
        "--vary",
        "scenario",
    ]);
    ok(&out);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let fires: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|w| ["13A", "34A", "13B", "34B"].contains(w))
        .collect();
    assert_eq!(fires, ["13A", "34A", "13B", "34B"], "{stdout}");
    assert!(stdout.contains("\n13A   pass"), "{stdout}");
}

fn row(class: FireClass, rating: u32, verdict: RungVerdict) -> RungRow {
    trial(class, rating, 1, verdict)
}

fn trial(class: FireClass, rating: u32, trial: usize, verdict: RungVerdict) -> RungRow {
    let mut r = RungRow::refused(
        firetwin::rate::Rung { class, rating },
        trial,
        trial as u64,
        "synthetic".into(),
    );
    r.verdict = verdict;
    r
}

#[test]
fn the_ladder_reports_the_highest_pass_and_every_pass_above_a_fail() {
    use FireClass::{A, B};
    use RungVerdict::{Fail, Pass, Refused};
    assert_eq!(row(A, 20, Pass).source, RatingSource::Paper);
    // Out of order on purpose: the ladder sorts by rating.
    let rows = vec![
        row(A, 34, Pass),
        row(A, 5, Refused),
        row(A, 13, Pass),
        row(A, 21, Fail),
        row(A, 27, Fail),
        row(A, 43, Fail),
        row(A, 55, Pass),
        row(B, 8, Pass),
        row(B, 13, Refused),
        row(B, 21, Pass),
        row(B, 34, Fail),
    ];
    let rungs = RungSummary::all(&rows);
    let a = ClassRating::of(A, &rungs);
    assert_eq!(a.highest_passed, Some(55));
    assert_eq!(
        a.non_monotone,
        [
            Inversion {
                passed: 34,
                failed: 27
            },
            Inversion {
                passed: 55,
                failed: 43
            }
        ]
    );
    assert_eq!(
        a.non_monotone_lines(),
        [
            "non-monotone: 34A passes above a failed 27A",
            "non-monotone: 55A passes above a failed 43A"
        ]
    );
    assert_eq!(a.refused, [5]);
    // A refused rung below a pass is not a failure of the extinguisher: monotone.
    let b = ClassRating::of(B, &rungs);
    assert_eq!(b.highest_passed, Some(21));
    assert!(b.non_monotone.is_empty());
    assert_eq!(b.refused, [13]);
    assert_eq!(rating_text(&[a.clone(), b]), "55A 21B");
    // A class with no pass is left out of the rating; none at all is "none".
    let none = ClassRating::of(
        B,
        &RungSummary::all(&[row(B, 8, Fail), row(B, 13, Refused)]),
    );
    assert_eq!(none.highest_passed, None);
    assert_eq!(rating_text(&[a, none.clone()]), "55A");
    assert_eq!(rating_text(&[none]), "none");
}

#[test]
fn a_rung_stands_by_two_of_its_first_three_trials() {
    use RungVerdict::{Fail, Pass, Refused};
    assert_eq!(rule_verdict(&[Pass, Fail, Pass]), Pass);
    assert_eq!(rule_verdict(&[Fail, Pass, Fail]), Fail);
    // Only the first three count: two passes there stand whatever follows, and the rest
    // cannot lift two failures.
    assert_eq!(rule_verdict(&[Pass, Pass, Fail, Fail, Fail, Fail]), Pass);
    assert_eq!(rule_verdict(&[Fail, Fail, Pass, Pass, Pass, Pass]), Fail);
    // A refused trial is not a pass.
    assert_eq!(rule_verdict(&[Pass, Refused, Fail]), Fail);
    assert_eq!(rule_verdict(&[Refused, Refused, Refused]), Refused);
    // Fewer than three: every one must pass.
    assert_eq!(rule_verdict(&[Pass, Pass]), Pass);
    assert_eq!(rule_verdict(&[Pass, Fail]), Fail);
}

#[test]
fn the_point_estimate_and_inverted_pass_rates_come_from_all_trials() {
    use FireClass::A;
    use RungVerdict::{Fail, Pass};
    // 10 trials each: 13A 10/10, 21A 3/10, 27A 10/10 (inverted beyond the intervals),
    // 34A 9/10 with its first three 2 of 3.
    let mut rows = Vec::new();
    for (rating, passes) in [(13, 10), (21, 3), (27, 10), (34, 9)] {
        for i in 0..10 {
            // 34A's one failure is its second trial.
            let pass = if rating == 34 { i != 1 } else { i < passes };
            rows.push(trial(A, rating, i + 1, if pass { Pass } else { Fail }));
        }
    }
    let rungs = RungSummary::all(&rows);
    assert_eq!(rungs.len(), 4);
    assert_eq!((rungs[1].passes, rungs[1].trials), (3, 10));
    assert_eq!(rungs[1].rule, Pass, "21A's first three trials pass");
    let [lo, hi] = rungs[1].interval_95.unwrap();
    assert!(
        (lo - 0.1078).abs() < 1e-3 && (hi - 0.6032).abs() < 1e-3,
        "{lo} {hi}"
    );
    let a = ClassRating::of(A, &rungs);
    assert_eq!(a.highest_passed, Some(34));
    assert_eq!(a.point_estimate, Some(34), "9 of 10 is the 90 % share");
    assert_eq!(
        a.inverted_rates,
        [Inversion {
            passed: 27,
            failed: 21
        }]
    );
    // Four trials: no interval.
    let few = RungSummary::all(&rows[..4]);
    assert!(few[0].interval_95.is_none());
}

#[test]
fn trials_give_the_rule_s_rating_with_each_rung_s_passes_and_intervals_from_five() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("trials.json");
    let three = rate_trials(&["--ratings", "5,8", "--out", s(&out)]);
    ok(&three);
    let stdout = String::from_utf8(three.stdout).unwrap();
    let result = json(&out);
    assert_eq!(result["rate"]["trials"], 3);
    assert_eq!(result["rate"]["vary_all"], true);
    assert_eq!(result["rows"].as_array().unwrap().len(), 6);
    assert!(
        stdout.contains("by two of the first three trials"),
        "{stdout}"
    );
    assert!(stdout.contains("point estimate: "), "{stdout}");
    for rung in result["rungs"].as_array().unwrap() {
        let fire = rung["fire"].as_str().unwrap();
        let passes = format!("{}/3", rung["passes"]);
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("{fire} ")))
            .unwrap();
        assert!(line.contains(&passes), "{line}");
        assert!(rung["interval_95"].is_null(), "no interval from 3 trials");
    }
    // Trials of one rung differ (each its own seed), and a rung's trial i has the seed of
    // trial i of every other rung.
    let rows = result["rows"].as_array().unwrap();
    assert_ne!(rows[0]["seed"], rows[1]["seed"]);
    assert_eq!(rows[0]["seed"], rows[3]["seed"]);
    assert!(!stdout.contains("20A"), "{stdout}");
    let five = rate_trials(&["--ratings", "5", "--trials", "5", "--out", s(&out)]);
    ok(&five);
    let result = json(&out);
    let interval = result["rungs"][0]["interval_95"].as_array().unwrap();
    assert_eq!(interval.len(), 2);
    let stdout = String::from_utf8(five.stdout).unwrap();
    assert!(stdout.contains("–"), "{stdout}");
}
