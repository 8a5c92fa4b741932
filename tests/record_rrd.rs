//! Recordings of every shipped scenario pass `rerun rrd verify`, hold the entities a test
//! engineer looks for, and plot the same maximum error the report states.

mod common;

use std::path::PathBuf;

use common::{firetwin, python_check, repo_path as repo};
use rayon::prelude::*;

#[test]
fn every_shipped_scenario_records_a_verified_recording_that_matches_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenarios: Vec<PathBuf> = std::fs::read_dir(repo("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| !p.to_string_lossy().ends_with(".expect.toml"))
        // Scenarios the robot cannot do are refused before any recording starts.
        .filter(|p| {
            let expect = p.with_extension("expect.toml");
            !std::fs::read_to_string(expect).is_ok_and(|t| t.contains("verdict = \"refused\""))
        })
        .collect();
    scenarios.sort();
    assert!(!scenarios.is_empty());
    // Each scenario's run and check are independent of the others': one per core.
    scenarios.par_iter().for_each(|scenario| {
        let name = scenario.file_stem().unwrap().to_string_lossy().to_string();
        let rrd = dir.path().join(format!("{name}.rrd"));
        let report = dir.path().join(format!("{name}.json"));
        let out = firetwin(&[
            "run",
            scenario.to_str().unwrap(),
            "--quiet",
            "--rrd",
            rrd.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ]);
        let code = out.status.code();
        assert!(
            matches!(code, Some(0) | Some(1)),
            "{name}: exit {code:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(rrd.exists(), "{name}: no recording");
        assert!(!dir.path().join(format!("{name}.rrd.partial")).exists());
        python_check(
            "tests/reference/check_recording.py",
            &[rrd.as_os_str(), report.as_os_str()],
        );
    });
}

#[test]
fn a_bad_scenario_leaves_no_recording_and_no_report() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(repo("scenarios/class_20a.toml"))
        .unwrap()
        .replace("charge_kg = 6.0", "charge_kg = -1.0")
        .replace("../urdf/", &format!("{}/urdf/", env!("CARGO_MANIFEST_DIR")));
    std::fs::write(&bad, text).unwrap();
    let rrd = dir.path().join("bad.rrd");
    let report = dir.path().join("bad.json");
    let out = firetwin(&[
        "run",
        bad.to_str().unwrap(),
        "--quiet",
        "--rrd",
        rrd.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("extinguisher.charge_kg"));
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("bad.toml")],
        "files left behind: {left:?}"
    );
}
