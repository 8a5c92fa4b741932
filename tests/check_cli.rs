//! `firetwin check` as a user runs it: the shipped scenarios pass with a JUnit file CI can
//! read (here on the model-only plant: tests/scenario_regression.rs checks both plants through
//! the same code); a 2 % slower chassis in one scenario of a copy fails that scenario's timing
//! figures; `--bless` accepts the new values and keeps the tolerance rules; bad expect
//! files are named with their line; a scenario without an expect file is not checked; the
//! committed docs/status.md is what `check --markdown` writes.

mod common;

use std::path::{Path, PathBuf};

use common::{firetwin, repo_path};

/// `scenarios/` (or only `names` of it, with their expect files) and `urdf/` copied into a
/// fresh temporary folder, so that the scenarios' relative paths still resolve.
fn copy_of_scenarios(names: Option<&[&str]>) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["scenarios", "urdf"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap();
        for entry in std::fs::read_dir(repo_path(sub)).unwrap() {
            let path = entry.unwrap().path();
            let file = path.file_name().unwrap().to_str().unwrap().to_string();
            let wanted = sub == "urdf"
                || names.is_none_or(|n| n.iter().any(|n| file.starts_with(&format!("{n}."))));
            if wanted {
                std::fs::copy(&path, dir.path().join(sub).join(&file)).unwrap();
            }
        }
    }
    let scenarios = dir.path().join("scenarios");
    (dir, scenarios)
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = firetwin(args);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// (classname, name, failure messages) of each testcase, read by Python's xml.etree.
fn junit_testcases(file: &Path) -> Vec<(String, String, Vec<String>)> {
    let script = "import json, sys, xml.etree.ElementTree as ET\n\
                  root = ET.parse(sys.argv[1]).getroot()\n\
                  print(json.dumps([[c.get('classname'), c.get('name'), \
                  [f.get('message') for f in c.findall('failure')]] for c in root.iter('testcase')]))";
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .arg(file)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_shipped_scenarios_pass_and_the_junit_file_has_one_testcase_per_scenario_and_plant() {
    let dir = tempfile::tempdir().unwrap();
    let junit = dir.path().join("check.xml");
    let (code, stdout, stderr) = run(&[
        "check",
        "--plant",
        "model",
        "--jobs",
        "2",
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(
        stdout.lines().any(|l| l.ends_with("  ok"))
            && !stdout
                .lines()
                .any(|l| l.contains(".toml ")
                    && (l.ends_with("REGRESSED") || l.ends_with("IMPROVED"))),
        "{stdout}"
    );
    assert!(stdout.contains("0 REGRESSED, 0 IMPROVED"), "{stdout}");
    let cases = junit_testcases(&junit);
    let mut names: Vec<(String, String)> = cases
        .iter()
        .map(|(c, n, _)| (c.clone(), n.clone()))
        .collect();
    names.sort();
    let mut want = Vec::new();
    for s in [
        "class_13a",
        "class_20a",
        "class_20a_fast",
        "class_233b",
        "class_34b",
        "class_55a",
        "class_5a",
        "class_8b",
        "iso11601_89a",
        "unit_6kg",
    ] {
        want.push((format!("scenarios/{s}.toml"), "model".to_string()));
    }
    assert_eq!(names, want);
    assert!(cases.iter().all(|(_, _, f)| f.is_empty()), "{cases:?}");
}

#[test]
fn a_2_percent_slower_chassis_fails_that_scenarios_timing_figures_and_bless_accepts_it() {
    // The changed scenario and one left alone, which must stay inside its bands.
    let (_dir, scenarios) = copy_of_scenarios(Some(&["class_20a", "class_13a"]));
    let file = scenarios.join("class_20a.toml");
    let mut doc: toml_edit::DocumentMut = std::fs::read_to_string(&file).unwrap().parse().unwrap();
    let speed = doc["chassis"]["speed_mps"].as_float().unwrap();
    doc["chassis"]["speed_mps"] = toml_edit::value(speed * 0.98);
    std::fs::write(&file, doc.to_string()).unwrap();

    let junit = scenarios.join("check.xml");
    let dir_arg = scenarios.to_str().unwrap();
    let (code, stdout, stderr) = run(&[
        "check",
        dir_arg,
        "--jobs",
        "2",
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    let outside: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains(".toml ") && (l.ends_with("REGRESSED") || l.ends_with("IMPROVED")))
        .collect();
    assert!(
        outside.iter().all(|l| l.contains("class_20a.toml")),
        "only the changed scenario is outside:\n{stdout}"
    );
    for plant in ["model", "physics"] {
        for figure in ["timing_s.stage1", "timing_s.mean_edge"] {
            assert!(
                outside.iter().any(|l| {
                    let cells: Vec<&str> = l.split_whitespace().collect();
                    cells[1] == plant && cells[2] == figure && cells.last() == Some(&"REGRESSED")
                }),
                "{plant} {figure} REGRESSED:\n{stdout}"
            );
        }
    }
    let cases = junit_testcases(&junit);
    assert_eq!(cases.len(), 4);
    for (class, name, failures) in &cases {
        if class.ends_with("class_20a.toml") {
            assert!(
                failures.iter().any(|f| f.starts_with("timing_s.stage1:")),
                "{name}: {failures:?}"
            );
        } else {
            assert!(failures.is_empty(), "{class} {name}: {failures:?}");
        }
    }

    // --bless takes the new values, keeps the rules and the comments, and says what changed.
    let expect = scenarios.join("class_20a.expect.toml");
    let before = std::fs::read_to_string(&expect).unwrap();
    let one = file.to_str().unwrap();
    let (code, stdout, stderr) = run(&["check", one, "--jobs", "2", "--bless"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let blessed: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("bless: "))
        .collect();
    for plant in ["model", "physics"] {
        assert!(
            blessed
                .iter()
                .any(|l| l.contains(&format!("[{plant}] timing_s.stage1: 11.8"))
                    && l.contains("(+2.0")),
            "{blessed:?}"
        );
    }
    let after = std::fs::read_to_string(&expect).unwrap();
    assert_ne!(after, before);
    let rules = |t: &str| -> Vec<String> {
        t.lines()
            .map(|l| match l.find("value = ") {
                Some(i) => {
                    let rest = &l[i..];
                    let end = rest.find(',').unwrap_or(rest.len());
                    format!("{}{}", &l[..i], &rest[end..])
                }
                None => l.to_string(),
            })
            .collect()
    };
    assert_eq!(rules(&after), rules(&before), "only the values change");
    let (code, stdout, stderr) = run(&["check", one, "--jobs", "2"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
}

#[test]
fn an_unknown_figure_is_bad_input_named_with_its_file_and_line() {
    let (_dir, scenarios) = copy_of_scenarios(Some(&["class_13a"]));
    let expect = scenarios.join("class_13a.expect.toml");
    std::fs::write(
        &expect,
        "[model]\nverdict = \"pass\"\nreason = \"fire out\"\n\n[model.regression]\n\
         \"timing_s.stage1\" = { value = 10.2346, rel = 0.005, abs = 0.005 }\n\
         \"timing_s.stage_one\" = { value = 10.2346, rel = 0.005, abs = 0.005 }\n",
    )
    .unwrap();
    let (code, stdout, stderr) = run(&["check", scenarios.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    let at = format!("{}:7:", expect.display());
    assert!(
        stderr.contains(&at) && stderr.contains("timing_s.stage_one"),
        "{stderr}"
    );
}

#[test]
fn a_malformed_expect_file_is_bad_input_named_with_its_file_and_line() {
    let head = "# a comment\n[physics]\nverdict = \"pass\"\nreason = \"fire out\"\n\n";
    let cases = [
        (
            "[physics.regression]\n\"timing_s.stage1\" = [11.77, 11.89]\n",
            7,
            "timing_s.stage1: a [min, max] pair",
        ),
        (
            "[physics.regression]\n\"timing_s.stage1\" = { value = \"11.8\", rel = 0.005, abs = 0.005 }\n",
            7,
            "timing_s.stage1",
        ),
        (
            "[physics.regression]\n\"a.b\" = { value = 1.0, rel = 0.1, abs = 0 }\n\"timing_s.stage1\" = { value = 11.8, rel = -0.005, abs = 0.005 }\n",
            8,
            "not negative",
        ),
        (
            "[physics.regression]\n\"timing_s.stage1\" = { value = 11.8, rel = 0.005 }\n",
            7,
            "abs",
        ),
        (
            "[physics.spec]\n\"timing_s.total\" = { source = \"the discharge\" }\n",
            7,
            "min, max",
        ),
        ("[physical]\nverdict = \"pass\"\nreason = \"\"\n", 6, "physical"),
        ("[model]\nverdict = \"passed\"\nreason = \"\"\n", 7, "passed"),
    ];
    for (tail, line, words) in cases {
        let (_dir, scenarios) = copy_of_scenarios(Some(&["class_13a"]));
        let expect = scenarios.join("class_13a.expect.toml");
        std::fs::write(&expect, format!("{head}{tail}")).unwrap();
        let (code, stdout, stderr) = run(&["check", scenarios.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{tail}: {stdout}{stderr}");
        assert!(stdout.is_empty(), "{tail}: {stdout}");
        let at = format!("{}:{line}:", expect.display());
        assert!(
            stderr.contains(&at) && stderr.contains(words),
            "{tail}: {stderr}"
        );
    }
}

/// A folder entry named like a scenario that cannot be read as one (here a link to nothing)
/// is bad input named with its path, not skipped: the check would otherwise pass without it.
#[test]
#[cfg(unix)]
fn a_scenario_entry_that_is_not_a_readable_file_is_bad_input() {
    let (_dir, scenarios) = copy_of_scenarios(Some(&["class_13a"]));
    let link = scenarios.join("class_99a.toml");
    std::os::unix::fs::symlink(scenarios.join("nowhere.toml"), &link).unwrap();
    let (code, stdout, stderr) = run(&["check", scenarios.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert!(
        stderr.contains("class_99a.toml") && stderr.contains("not a readable file"),
        "{stderr}"
    );
}

#[test]
fn a_scenario_without_an_expect_file_is_not_checked_and_the_run_says_so() {
    let (_dir, scenarios) = copy_of_scenarios(Some(&["class_13a"]));
    std::fs::remove_file(scenarios.join("class_13a.expect.toml")).unwrap();
    let (code, stdout, stderr) = run(&["check", scenarios.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(
        stdout.contains("class_13a.toml: not checked (no "),
        "{stdout}"
    );
    assert!(stdout.contains("0 run(s)"), "{stdout}");
}

#[test]
fn plant_restricts_the_check_to_that_plants_expectations() {
    let (code, stdout, stderr) = run(&["check", "scenarios/class_13a.toml", "--plant", "model"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let rows: Vec<&str> = stdout.lines().filter(|l| l.contains(".toml ")).collect();
    assert!(!rows.is_empty(), "{stdout}");
    assert!(
        rows.iter()
            .all(|l| l.split_whitespace().nth(1) == Some("model")),
        "{stdout}"
    );
    assert!(stdout.contains("1 run(s)"), "{stdout}");
}

/// The committed `docs/status.md` is what `firetwin check --markdown` writes today: every
/// shipped scenario on both plants. A figure changed by hand, or a change of the twin without
/// the page regenerated, fails here (regenerate with the command the page names).
#[test]
fn the_committed_status_page_is_what_check_markdown_writes() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("status.md");
    let (code, stdout, stderr) =
        run(&["check", "--jobs", "2", "--markdown", page.to_str().unwrap()]);
    assert!(matches!(code, Some(0 | 1)), "{stdout}{stderr}");
    let written = std::fs::read_to_string(&page).unwrap();
    assert!(
        written.contains(firetwin::check::markdown::REGENERATE),
        "{written}"
    );
    let committed = std::fs::read_to_string(repo_path("docs/status.md")).unwrap();
    if written != committed {
        let differ: Vec<String> = committed
            .lines()
            .zip(written.lines())
            .filter(|(a, b)| a != b)
            .take(5)
            .map(|(a, b)| format!("committed: {a}\nbinary:    {b}"))
            .collect();
        panic!(
            "docs/status.md differs from what the binary writes ({} lines committed, {} \
             written); regenerate it with `{}`:\n{}",
            committed.lines().count(),
            written.lines().count(),
            firetwin::check::markdown::REGENERATE,
            differ.join("\n")
        );
    }
}

#[test]
fn markdown_into_a_missing_folder_is_refused_before_anything_runs() {
    let (code, stdout, stderr) = run(&[
        "check",
        "scenarios/class_13a.toml",
        "--markdown",
        "/nonexistent-folder/status.md",
    ]);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(stderr.contains("--markdown"), "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
}
