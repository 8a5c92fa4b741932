//! The fault matrix: each fault injected from the scenario into the class 20A run,
//! on the Rapier plant (the default) except the disturbance at its bounds, which only the
//! model-only plant has, and the camera's dropout, which needs a run whose Stage II has work
//! (the model-only one's with a weaker powder; on the Rapier plant nothing burns after Stage I).
//! Every run completes with a verdict and a reason, the report and the recording hold no NaN
//! or infinity, and the verdict is the one this table expects (with the reason it expects).

mod common;

use std::path::{Path, PathBuf};

use common::{firetwin, python_check, repo_path};
use rayon::prelude::*;

/// The 20A scenario with `edit` applied, the URDF path made absolute.
fn variant(dir: &Path, name: &str, edit: &dyn Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml"))
        .unwrap()
        .replace(
            "\"../urdf/",
            &format!("\"{}/urdf/", env!("CARGO_MANIFEST_DIR")),
        );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn appended(extra: &'static str) -> impl Fn(String) -> String + Send + Sync {
    move |t| format!("{t}\n{extra}")
}

/// A powder half as effective on the crib as the fitted one (0.25 kg/m², the value class A
/// was given before the powder was fitted on 27A 183B), as an `[agent]` override: with it a
/// cell of the -x end survives Stage I on the model-only plant, so Stage II has work.
const WEAKER_POWDER: &str = "[agent]\nextinguish_kg_m2 = 0.25\nhold_kg_m2 = 0.15\n";

/// Every number of the report is finite; `null` only where the report means "none".
fn assert_finite(v: &serde_json::Value, at: &str) {
    match v {
        serde_json::Value::Number(n) => {
            assert!(n.as_f64().is_some_and(f64::is_finite), "{at} = {n}")
        }
        serde_json::Value::Null => assert!(
            [
                "reignited_at_s",
                "settle_s",
                "settle_reason",
                "fire_out_s",
                "not_reached",
                "k1_not_reached",
            ]
            .iter()
            .any(|k| at.ends_with(k)),
            "{at} is null (NaN or infinity in the report?)"
        ),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                assert_finite(x, &format!("{at}[{i}]"));
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                assert_finite(x, &format!("{at}.{k}"));
            }
        }
        _ => {}
    }
}

struct Case {
    name: &'static str,
    plant: &'static str,
    edit: Box<dyn Fn(String) -> String + Send + Sync>,
    verdict: &'static str,
    reason: &'static str,
    /// Report figures the fault must drive at least this far (the clean physics 20A run has
    /// max e1 5.3 mm, a largest sideslip of 14.9° and the nozzle 0.22 mm off in x on average).
    shows: &'static [(&'static str, f64)],
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            // A low-friction patch (μ = 0.15) across side 1 of the lap, on the Rapier plant
            // (the model-only plant has no friction). The tracks lose their grip there: with
            // the track force model and the long sides' plan the chassis falls 15.9 mm behind
            // its reference (5× the clean run's 3.0 mm; 40 mm against 5.3 with four passes;
            // the shoe model lost 0.43 m, see BENCHMARKS.md), is pushed 216 mm off its line
            // and drifts by 22° (the report shows it), while the nozzle,
            // compensating the sensed chassis, still covers the side and the fire goes out.
            name: "low_friction_patch",
            plant: "physics",
            edit: Box::new(appended(
                "[[plant.friction_patches]]\ncenter_m = [0.0, -1.12]\nhalf_extents_m = [1.2, 0.6]\nfriction = 0.15\n",
            )),
            verdict: "pass",
            reason: "fire out",
            shows: &[
                // 4× the clean run's e1 (3.0 mm): the patch visibly costs tracking.
                ("chassis_tracking.max_e1_mm", 12.0),
                ("chassis_tracking.max_sideslip_deg", 20.0),
            ],
        },
        Case {
            // Half the rated torque is still more than Stage I needs (peak 339 N·m of 1400).
            name: "effort_half",
            plant: "physics",
            edit: Box::new(appended("[faults]\neffort_scale = 0.5\n")),
            verdict: "pass",
            reason: "fire out",
            shows: &[],
        },
        Case {
            // A fifth of the rating cannot hold the arm up (joint D needs ≈ 340 N·m): the
            // nozzle sags off its passes and the fire survives.
            name: "effort_fifth",
            plant: "physics",
            edit: Box::new(appended("[faults]\neffort_scale = 0.2\n")),
            verdict: "fail",
            reason: "still burning",
            shows: &[("arm_tracking.mean_abs_mm.x", 100.0)],
        },
        Case {
            name: "sensor_noise_and_bias",
            plant: "physics",
            edit: Box::new(appended(
                "[faults.sensor_noise]\nq_rad = 0.001\nqd_radps = 0.01\nchassis_xy_m = 0.005\nchassis_phi_rad = 0.002\nchassis_v_mps = 0.01\nchassis_w_radps = 0.01\n[faults.sensor_bias]\nq_rad = [0.002, -0.002, 0.002, 0.0]\nchassis_xy_m = [0.01, -0.01]\nchassis_phi_rad = 0.003\n",
            )),
            verdict: "pass",
            reason: "fire out",
            // The controllers see the chassis 1 cm and 0.17° off, and noisy: e1 grows to 26 mm.
            shows: &[("chassis_tracking.max_e1_mm", 15.0)],
        },
        Case {
            name: "disturbance_at_its_bounds",
            plant: "model",
            edit: Box::new(appended("[disturbances]\nat_bounds = true\n")),
            verdict: "pass",
            reason: "fire out",
            shows: &[],
        },
        Case {
            // The clean model-only run with the weaker powder, the camera dropout's reference:
            // Stage II has a flame.
            name: "clean_model_only",
            plant: "model",
            edit: Box::new(appended(WEAKER_POWDER)),
            verdict: "pass",
            reason: "fire out",
            shows: &[("flames.detected_stage2", 1.0)],
        },
        Case {
            // On the model-only plant, where Stage II has work (a cell of the -x end survives
            // Stage I; the clean run's camera finds 1 flame among 2 hot spots): with 30 % of
            // the pixels dropped, the bad-pixel replacement shows a third hot spot and a second
            // flickering flame, which Stage II sprays too; the charge runs out (6.000 of 6 kg
            // used, 5.79 clean) and Stage II takes 4.07 s (3.55 clean; measured 2026-12-25).
            name: "camera_dropout",
            plant: "model",
            edit: Box::new(|t: String| format!("{t}\n{WEAKER_POWDER}[camera]\ndropout_prob = 0.3\n")),
            verdict: "pass",
            reason: "fire out",
            shows: &[
                ("flames.detected_stage2", 2.0),
                ("flames.hot_spots_stage2", 3.0),
                ("timing_s.stage2", 3.9),
            ],
        },
        Case {
            // The valve opens 1 s late: side 1's pass goes dry; with the weaker powder Stage
            // II's two stops use all but 30 g of the charge and the +y side keeps 7 cells
            // burning (the fitted powder puts the fire out even so).
            name: "valve_one_second_late",
            plant: "physics",
            edit: Box::new(|t: String| {
                t.replace(
                    "discharge_time_s = 15.0",
                    "discharge_time_s = 15.0\nvalve_delay_s = 1.0",
                ) + "\n"
                    + WEAKER_POWDER
            }),
            verdict: "fail",
            reason: "still burning",
            shows: &[],
        },
    ]
}

#[test]
fn each_fault_on_the_20a_run_gives_its_expected_verdict_and_no_nan() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases();
    // The missions are independent: one per core.
    let runs: Vec<(PathBuf, std::process::Output)> = cases
        .par_iter()
        .map(|case| {
            let scenario = variant(dir.path(), case.name, &case.edit);
            let rrd = dir.path().join(format!("{}.rrd", case.name));
            let out = firetwin(&[
                "run",
                scenario.to_str().unwrap(),
                "--plant",
                case.plant,
                "--quiet",
                "--json",
                "--rrd",
                rrd.to_str().unwrap(),
            ]);
            (rrd, out)
        })
        .collect();
    let mut wrong = Vec::new();
    for (case, (_, out)) in cases.iter().zip(&runs) {
        let code = out.status.code();
        assert!(
            matches!(code, Some(0) | Some(1)),
            "{}: exit {code:?}: {}",
            case.name,
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_finite(&report, case.name);
        let (verdict, reason) = (
            report["verdict"].as_str().unwrap(),
            report["reason"].as_str().unwrap(),
        );
        assert!(!reason.is_empty(), "{}: no reason", case.name);
        println!("{}: {verdict}: {reason}", case.name);
        if verdict != case.verdict || !reason.contains(case.reason) {
            wrong.push(format!(
                "{}: expected {} ({}), got {verdict} ({reason})",
                case.name, case.verdict, case.reason
            ));
        }
        for (key, at_least) in case.shows {
            let got = key
                .split('.')
                .try_fold(&report, |v, k| v.get(k))
                .and_then(|v| v.as_f64());
            if !got.is_some_and(|g| g >= *at_least) {
                wrong.push(format!(
                    "{}: expected {key} ≥ {at_least}, got {got:?}",
                    case.name
                ));
            }
        }
    }
    // One Python process for every recording (its start-up costs more than a file).
    let rrds: Vec<&std::ffi::OsStr> = runs.iter().map(|(rrd, _)| rrd.as_os_str()).collect();
    python_check("tests/reference/check_finite.py", &rrds);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
