//! The report's two answers kept apart: the verdict is the standard's (the fire out, no
//! re-ignition within the hold, with the time the fire went out), `within_spec` the paper's
//! claim (done within the discharge and every rated limit), each limit listed with its
//! measured peak and flagged OVER in the summary when broken.

mod common;

use common::firetwin;

fn report(args: &[&str]) -> (serde_json::Value, String) {
    let mut json_args = vec!["run", "--quiet", "--json"];
    json_args.extend_from_slice(args);
    let json: serde_json::Value =
        serde_json::from_slice(&firetwin(&json_args).stdout).expect("a report");
    let mut text_args = vec!["run", "--quiet"];
    text_args.extend_from_slice(args);
    let text = String::from_utf8(firetwin(&text_args).stdout).unwrap();
    (json, text)
}

fn limit<'a>(r: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    r["limits"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == name)
        .unwrap_or_else(|| panic!("no limit {name}: {}", r["limits"]))
}

/// Two runs that pass by the standard and are not within spec (measured 2026-12-25): the
/// paced 6 kg unit on 27A, whose total counted from K1 (16.02 s) runs past the 15 s discharge
/// by design, and the paper's 20A on the Rapier plant, whose chassis (0.921 of 0.88 m/s) and
/// nozzle (1.507 of 1.4 m/s) peak over their rated speeds.
#[test]
fn a_run_over_its_limits_passes_the_standard_but_is_not_within_spec() {
    let over = [
        (
            ["scenarios/unit_6kg.toml", "--plant", "model"],
            vec![(
                "total (Stage I + Stage II) against the discharge",
                ("timing_s", "total"),
                ("timing_s", "discharge"),
            )],
        ),
        (
            ["scenarios/class_20a.toml", "--plant", "physics"],
            vec![
                (
                    "chassis ground speed",
                    ("peaks", "chassis_speed_mps"),
                    ("peaks", "chassis_speed_limit_mps"),
                ),
                (
                    "nozzle speed in the passes",
                    ("peaks", "nozzle_pass_speed_mps"),
                    ("peaks", "nozzle_speed_limit_mps"),
                ),
            ],
        ),
    ];
    for (args, broken) in over {
        let (r, text) = report(&args);
        assert_eq!(r["verdict"], "pass", "{args:?}");
        assert_eq!(r["within_spec"], false, "{args:?}");
        for (name, (ps, pk), (ls, lk)) in broken {
            let l = limit(&r, name);
            assert_eq!(l["ok"], false, "{args:?}: {name}");
            assert_eq!(l["peak"], r[ps][pk], "{args:?}: {name}");
            assert_eq!(l["limit"], r[ls][lk], "{args:?}: {name}");
            let line = text
                .lines()
                .find(|l| l.trim_start().starts_with(name))
                .unwrap_or_else(|| panic!("{name} not in {text}"));
            assert!(line.contains("OVER"), "{line}");
        }
        assert!(text.contains("within spec: NO"), "{text}");
        // Every limit that holds is not flagged.
        let ok = limit(&r, "θ2 torque");
        assert_eq!(ok["ok"], true);
        assert!(!text.contains("θ2 torque"), "{text}");
    }
}

/// The horseshoe is planned below its rated speeds so that its measured peaks stay within
/// them: within spec, every limit listed and ok.
#[test]
fn a_run_planned_with_its_margins_is_within_spec() {
    let (r, text) = report(&["scenarios/class_20a_fast.toml", "--plant", "model"]);
    assert_eq!(r["within_spec"], true, "{}", r["limits"]);
    let limits = r["limits"].as_array().unwrap();
    assert_eq!(limits.len(), 11, "total, 2 speeds, 4 rates, 4 torques");
    assert!(limits.iter().all(|l| l["ok"] == true));
    assert!(text.contains("within spec: yes"), "{text}");
    assert!(!text.contains("OVER"), "{text}");
}

/// The time the fire went out: within the run for a fire put out, absent for one that burns
/// at the end.
#[test]
fn the_report_says_when_the_fire_went_out() {
    let (r, text) = report(&["scenarios/class_5a.toml", "--plant", "model"]);
    assert_eq!(r["verdict"], "pass");
    let out = r["fire_out_s"]
        .as_f64()
        .expect("a fire put out has its time");
    assert!(out > 0.0 && out <= r["timing_s"]["total"].as_f64().unwrap());
    assert!(text.contains("fire out "), "{text}");
    let (r, _) = report(&["scenarios/class_233b.toml", "--plant", "model"]);
    assert_eq!(r["verdict"], "fail");
    assert!(r["fire_out_s"].is_null());
}
