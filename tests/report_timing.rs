//! The report's K times are measured on the chassis' motion, never the plan's in their
//! place: on the shipped 20A every K is crossed and measured, and a chassis stopped by a box
//! on the floor before K3 reports K3 and the later K as not reached, with the reason.

mod common;

use common::{firetwin, repo_path, with_absolute_robot_paths};

fn report_of(scenario: &std::path::Path) -> serde_json::Value {
    let out = firetwin(&["run", scenario.to_str().unwrap(), "--quiet", "--json"]);
    assert!(
        matches!(out.status.code(), Some(0) | Some(1)),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the report is JSON")
}

#[test]
fn every_k_of_the_shipped_20a_is_measured() {
    let r = report_of(&repo_path("scenarios/class_20a.toml"));
    let t = &r["timing_s"];
    let k1 = t["chassis_at_k1"].as_f64().expect("K1 measured");
    assert_ne!(k1, t["planned_k1"].as_f64().unwrap());
    for (i, e) in t["edges"].as_array().unwrap().iter().enumerate() {
        let at = e["chassis_at_k"]
            .as_f64()
            .unwrap_or_else(|| panic!("K{} {e}", i + 2));
        let planned = e["planned_k"].as_f64().unwrap();
        assert!(
            at != planned && (at - planned).abs() < 0.01,
            "K{}: {e}",
            i + 2
        );
        assert!(e["not_reached"].is_null(), "K{}: {e}", i + 2);
    }
    let stage1 = t["stage1"].as_f64().unwrap();
    let k5 = t["edges"][3]["chassis_at_k"].as_f64().unwrap();
    assert!((stage1 - (k5 - k1)).abs() < 1e-12, "{t}");
}

/// The shipped 20A with a board across the +x end, where side 2 runs from K2 to K3 (the
/// chassis drives +y along x ≈ 1.86 m there), clear of the crib (x within ±1.0 m), written
/// into `dir`.
fn blocked_before_k3(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    let text = format!(
        "{}\n[faults.obstacle]\ncenter_m = [1.86, 0.6, 0.3]\nhalf_extents_m = [0.8, 0.1, 0.3]\n",
        with_absolute_robot_paths(&text)
    );
    let scenario = dir.join("blocked.toml");
    std::fs::write(&scenario, text).unwrap();
    scenario
}

#[test]
fn a_chassis_stopped_before_k3_reports_k3_and_later_as_not_reached() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = blocked_before_k3(dir.path());
    let r = report_of(&scenario);
    assert_eq!(r["verdict"], "fail", "{}", r["reason"]);
    let t = &r["timing_s"];
    let edges = t["edges"].as_array().unwrap();
    // K2 is reached before the board.
    assert!(edges[0]["chassis_at_k"].as_f64().is_some(), "{}", edges[0]);
    for (i, e) in edges.iter().enumerate().skip(1) {
        let k = i + 2;
        assert!(e["chassis_at_k"].is_null(), "K{k}: {e}");
        assert!(e["duration"].is_null(), "K{k}: {e}");
        let reason = e["not_reached"].as_str().unwrap_or_default();
        assert!(
            reason.starts_with("not reached") && reason.contains(&format!("K{k}")),
            "K{k}: {e}"
        );
    }
    assert!(t["stage1"].is_null() && t["stage2"].is_null() && t["mean_edge"].is_null());
    // The summary names them too.
    let out = firetwin(&["run", scenario.to_str().unwrap(), "--quiet"]);
    let summary = String::from_utf8_lossy(&out.stdout);
    for k in 3..=5 {
        assert!(summary.contains(&format!("K{k}: not reached")), "{summary}");
    }
}

#[test]
fn the_model_only_plant_refuses_an_obstacle() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = blocked_before_k3(dir.path());
    let report = dir.path().join("r.json");
    let out = firetwin(&[
        "run",
        scenario.to_str().unwrap(),
        "--plant",
        "model",
        "--quiet",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("faults.obstacle") && err.contains("blocked.toml"),
        "{err}"
    );
    assert!(out.stdout.is_empty() && !report.exists());
}
