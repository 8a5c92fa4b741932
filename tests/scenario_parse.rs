//! Scenario files: the shipped ones parse; bad ones are refused naming file, line, column and key.

mod common;

use std::path::Path;

use common::repo_path;
use firetwin::scenario::Scenario;

#[test]
fn the_shipped_20a_scenario_parses() {
    let path = repo_path("scenarios/class_20a.toml");
    let s = Scenario::load(&path).unwrap();
    assert_eq!(*s.fire.rating.get_ref(), 20);
    assert_eq!(s.extinguisher.discharge_time_s.get(), 15.0);
    assert!(s.urdf_path(&path).ends_with("urdf/fire_manipulator.urdf"));
}

fn error_of(edit: impl Fn(&str) -> String) -> String {
    let path = repo_path("scenarios/class_20a.toml");
    let text = edit(&std::fs::read_to_string(&path).unwrap());
    Scenario::from_text(&path, &text).unwrap_err().to_string()
}

fn line_of(needle: &str) -> usize {
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn bad_values_are_refused_with_file_line_column_and_key() {
    let file = repo_path("scenarios/class_20a.toml").display().to_string();
    for (old, new, needle, fragment) in [
        (
            "charge_kg = 6.0",
            "charge_kg = -6.0",
            "charge_kg",
            "extinguisher.charge_kg: must be a finite number > 0, found -6",
        ),
        (
            "charge_kg = 6.0",
            "charge_kg = 0.0",
            "charge_kg",
            "extinguisher.charge_kg: must be a finite number > 0, found 0",
        ),
        (
            "discharge_time_s = 15.0",
            "discharge_time_s = \"fifteen\"",
            "discharge_time_s",
            "extinguisher.discharge_time_s: invalid type: string \"fifteen\", expected f64",
        ),
        (
            "speed_mps = 0.88",
            "speed_mps = 0.88\nspeed_kph = 3",
            "speed_mps",
            "unknown field `speed_kph`",
        ),
        ("rating = 20", "rating = 19", "rating", "fire.rating: "),
        (
            "agent = \"powder\"",
            "agent = \"sand\"",
            "agent",
            "extinguisher.agent: unknown variant `sand`",
        ),
        (
            "urdf = \"../urdf/fire_manipulator.urdf\"",
            "urdf = \"../urdf/nope.urdf\"",
            "urdf =",
            "robot.urdf: no URDF file at",
        ),
    ] {
        let message = error_of(|t| t.replace(old, new));
        let mut line = line_of(needle);
        if old.starts_with("speed_mps") {
            line += 1; // the unknown key is on the line after
        }
        assert!(message.starts_with(&format!("{file}:{line}:")), "{message}");
        assert!(
            message.contains(fragment),
            "expected '{fragment}' in: {message}"
        );
    }
}

#[test]
fn an_unknown_rating_lists_the_valid_ones() {
    let path = repo_path("scenarios/class_20a.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("rating = 20", "rating = 21");
    assert!(
        Scenario::from_text(&path, &text).is_ok(),
        "21A is a standard rating"
    );
    let message = error_of(|t| t.replace("rating = 20", "rating = 19"));
    assert!(message.contains("13"), "{message}");
    assert!(message.contains("55"), "{message}");
}

#[test]
fn a_missing_scenario_file_names_it() {
    let err = Scenario::load(Path::new("scenarios/none.toml")).unwrap_err();
    assert!(err
        .to_string()
        .starts_with("scenarios/none.toml: cannot read the scenario"));
}

/// Two keys that say the same thing (`scenario::SAME_SETTING`): the second is refused when it
/// disagrees with the first, naming both and where each is set; when it agrees it is accepted.
#[test]
fn two_keys_for_one_setting_must_agree() {
    let path = repo_path("scenarios/class_20a.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let with = |table: &str| format!("{text}\n{table}\n");
    let speed_at = line_of("speed_mps = 0.88");
    let e = Scenario::from_text(&path, &with("[chassis.path]\nspeed_mps = 0.5"))
        .unwrap_err()
        .to_string();
    let last = with("").lines().count();
    assert!(
        e.contains(&format!(
            ":{}:1: chassis.path.speed_mps: 0.5 disagrees with `chassis.speed_mps` = 0.88 (set at line {speed_at}, column 1)",
            last + 1
        )),
        "{e}"
    );
    let e = Scenario::from_text(&path, &with("[chassis.twist_loop]\ntrack_accel_mps2 = 3.0"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`plant.track_max_accel_mps2` = 4.0 (by default)"),
        "{e}"
    );
    for agreeing in [
        "[chassis.path]\nspeed_mps = 0.88",
        "[arm.pass]\nspeed_mps = 1.4",
        "[plant]\ntrack_max_accel_mps2 = 3.0\n[chassis.twist_loop]\ntrack_accel_mps2 = 3.0",
    ] {
        Scenario::from_text(&path, &with(agreeing)).unwrap_or_else(|e| panic!("{agreeing}: {e}"));
    }
}

#[test]
fn positive_and_non_negative_are_made_only_from_checked_values() {
    use firetwin::scenario::{NonNegative, Positive};
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(Positive::new(bad), None, "{bad}");
    }
    assert_eq!(Positive::new(1e-300).map(Positive::get), Some(1e-300));
    for bad in [-1e-300, f64::NAN, f64::INFINITY] {
        assert_eq!(NonNegative::new(bad), None, "{bad}");
    }
    assert_eq!(NonNegative::new(0.0).map(NonNegative::get), Some(0.0));
}
