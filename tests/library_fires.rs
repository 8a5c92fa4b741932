//! Every test fire of the library, with the shipped robot, with the shipped extinguisher
//! (6 kg powder, 15 s) and with one 2.5× larger (15 kg powder, 20 s): the mission plans and
//! runs and ends with a verdict (`firetwin run`'s exit 0 or 1) and a reason, never a refusal
//! (exit 2). On the model-only plant for the whole library (class A 5A–144A, class B
//! 8B–377B, the ISO 11601 sizes included); on the Rapier plant for a subset (8B, 34B, 233B,
//! the ISO 11601 sizes 377B and 144A), since a physics mission costs seconds of wall time.
//!
//! What the verdicts are is not pinned here (the scenarios' `.expect.toml` bands pin the
//! shipped ones): this is the planner's promise that a library fire is attempted.

mod common;

use std::path::{Path, PathBuf};

use common::{repo_path, with_absolute_robot_paths};
use firetwin::fire::{valid_ratings, FireClass};
use firetwin::mission::physics::{MissionPlant, PlantKind};
use firetwin::mission::{Mission, Quiet};
use firetwin::rate::{ladder, Rate, RungVerdict};
use firetwin::report::{Report, Verdict};

/// An extinguisher: charge (kg) and discharge time (s).
type Extinguisher = (f64, f64);
const SHIPPED: Extinguisher = (6.0, 15.0);
const LARGER: Extinguisher = (15.0, 20.0);

/// `scenarios/class_20a.toml` with `[fire]` and `[extinguisher]` changed, in `dir`.
fn scenario(dir: &Path, class: FireClass, rating: u32, ex: Extinguisher) -> PathBuf {
    let text = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    let changed = with_absolute_robot_paths(&text)
        .replace("class = \"A\"", &format!("class = \"{class}\""))
        .replace("rating = 20", &format!("rating = {rating}"))
        .replace("charge_kg = 6.0", &format!("charge_kg = {:?}", ex.0))
        .replace(
            "discharge_time_s = 15.0",
            &format!("discharge_time_s = {:?}", ex.1),
        );
    let file = dir.join(format!("{rating}{class}_{}kg.toml", ex.0));
    std::fs::write(&file, changed).unwrap();
    file
}

/// Plans and runs one fire; the verdict and its reason, or the refusal's message.
fn attempt(file: &Path, plant: PlantKind) -> Result<(Verdict, String), String> {
    let mission = Mission::prepare(file).map_err(|e| e.to_string())?;
    let mut p = MissionPlant::build(&mission, plant).map_err(|e| e.to_string())?;
    let outcome = p.run(&mission, &mut Quiet);
    let report = Report::new(&mission, &outcome, p.kind().label(), 0.0);
    Ok((report.verdict, report.reason))
}

fn every_fire_is_attempted(fires: &[(FireClass, u32)], plant: PlantKind) {
    let dir = tempfile::tempdir().unwrap();
    let mut refused = Vec::new();
    let mut table = String::new();
    let started = std::time::Instant::now();
    for &(class, rating) in fires {
        for ex in [SHIPPED, LARGER] {
            let file = scenario(dir.path(), class, rating, ex);
            let t0 = std::time::Instant::now();
            match attempt(&file, plant) {
                Ok((verdict, reason)) => {
                    assert!(
                        !reason.is_empty(),
                        "{rating}{class}: a verdict without a reason"
                    );
                    table.push_str(&format!(
                        "{rating:>4}{class} {:>4} kg  {verdict:?}  {reason}  ({:.1} s wall)\n",
                        ex.0,
                        t0.elapsed().as_secs_f64()
                    ));
                }
                Err(message) => refused.push(format!("{rating}{class}, {} kg: {message}", ex.0)),
            }
        }
    }
    println!(
        "── {} missions on the {plant:?} plant in {:.1} s wall:\n{table}",
        2 * fires.len(),
        started.elapsed().as_secs_f64()
    );
    assert!(refused.is_empty(), "refused:\n{}", refused.join("\n"));
}

fn library(class: FireClass) -> Vec<(FireClass, u32)> {
    valid_ratings(class).iter().map(|&r| (class, r)).collect()
}

#[test]
fn every_class_a_crib_is_attempted_on_the_model_plant() {
    every_fire_is_attempted(&library(FireClass::A), PlantKind::Model);
}

#[test]
fn every_class_b_tray_is_attempted_on_the_model_plant() {
    every_fire_is_attempted(&library(FireClass::B), PlantKind::Model);
}

#[test]
fn trays_and_the_largest_fires_are_attempted_on_the_physics_plant() {
    every_fire_is_attempted(
        &[
            (FireClass::B, 8),
            (FireClass::B, 34),
            (FireClass::B, 233),
            (FireClass::B, 377),
            (FireClass::A, 144),
        ],
        PlantKind::Physics,
    );
}

/// Every rung of the standard's ladder with the shipped scenario, one mission each with
/// nothing varied (`rate --trials 1 --vary scenario`): the verdict of each, pinned, so that a
/// rung that flips (as 21A did when the shipped plan was chosen on 20A) fails here. Regression
/// values, measured, not validation: they move with the calibrations, and a deliberate change
/// re-pins them with the reason. The trials' pass rates are in docs/ratings.md.
fn ladder_verdicts(plant: PlantKind) -> Vec<(String, RungVerdict)> {
    let rungs = ladder(&[FireClass::A, FireClass::B], None).unwrap();
    let rate = Rate::new(
        &repo_path("scenarios/class_20a.toml"),
        rungs,
        plant,
        1,
        false,
    )
    .unwrap();
    let result = rate.run(2, &indicatif::ProgressBar::hidden()).unwrap();
    result
        .rungs
        .iter()
        .map(|r| (r.fire.clone(), r.rule))
        .collect()
}

fn assert_ladder(plant: PlantKind, passes: &[&str]) {
    let got = ladder_verdicts(plant);
    let passed: Vec<&str> = got
        .iter()
        .filter(|(_, v)| *v == RungVerdict::Pass)
        .map(|(f, _)| f.as_str())
        .collect();
    assert!(
        got.iter().all(|(_, v)| *v != RungVerdict::Refused),
        "{plant:?}: a rung refused: {got:?}"
    );
    assert_eq!(passed, passes, "{plant:?}: the rungs that pass");
}

#[test]
fn the_standard_s_ladder_gives_pinned_verdicts_on_the_model_plant() {
    // A regression pin, measured 2026-12-25 with the powder calibrated on 27A 183B (on the
    // paced unit; this scenario's laps keep the paper's speeds): 43A 183B with nothing varied.
    assert_ladder(
        PlantKind::Model,
        &[
            "5A", "8A", "13A", "21A", "27A", "34A", "43A", "8B", "13B", "21B", "34B", "55B", "70B",
            "89B", "113B", "144B", "183B",
        ],
    );
}

#[test]
fn the_standard_s_ladder_gives_pinned_verdicts_on_the_physics_plant() {
    // A regression pin, measured 2026-12-25 with the powder calibrated on 27A 183B: 43A 183B
    // with nothing varied, as on the model plant (27A and up pass over the 15 s discharge).
    assert_ladder(
        PlantKind::Physics,
        &[
            "5A", "8A", "13A", "21A", "27A", "34A", "43A", "8B", "13B", "21B", "34B", "55B", "70B",
            "89B", "113B", "144B", "183B",
        ],
    );
}
