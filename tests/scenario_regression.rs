//! Every shipped scenario against its `scenarios/NAME.expect.toml`, through the same code as
//! `firetwin check` (`firetwin::check`): the verdict on each plant the file names, the
//! regression bands (today's values ± the file's tolerance: regression checks, not
//! validation) and the specification limits.

mod common;

use common::repo_path;
use firetwin::check::{self, expect::PlantExpect, FigureCheck, Ran, Status};
use firetwin::mission::physics::PlantKind;

#[test]
fn every_shipped_scenario_has_its_expected_verdict_and_stays_in_its_bands() {
    let selection = check::select(&[repo_path("scenarios")]).expect("the expect files parse");
    assert!(
        selection.unchecked.is_empty(),
        "scenarios without an expect file: {:?}",
        selection.unchecked
    );
    assert!(selection.files.len() >= 5, "{:?}", selection.files);
    for file in &selection.files {
        let plants: Vec<PlantKind> = file.plants.iter().map(|p| p.plant).collect();
        assert_eq!(
            plants,
            [PlantKind::Model, PlantKind::Physics],
            "{}",
            file.path.display()
        );
    }
    let run = check::run(selection, 2).unwrap();
    assert_eq!(
        run.unknown_figures().len(),
        0,
        "{:?}",
        run.unknown_figures()
    );
    assert!(run.all_inside(), "\n{}{}", run.table(), run.summary());
}

fn shipped() -> Vec<(String, PlantExpect)> {
    check::select(&[repo_path("scenarios")])
        .unwrap()
        .files
        .into_iter()
        .flat_map(|f| {
            let name = f.path.display().to_string();
            f.plants.into_iter().map(move |p| (name.clone(), p))
        })
        .collect()
}

/// A report whose figures are `f(expected value)`, every other figure absent.
fn report_with(expect: &PlantExpect, f: impl Fn(&str, f64) -> f64) -> Ran {
    let mut json = serde_json::json!({});
    // The limits first, so that a figure with a regression value gets that.
    let mut figures: Vec<_> = expect.figures.iter().collect();
    figures.sort_by_key(|f| matches!(f.check, FigureCheck::Regression { .. }));
    for figure in figures {
        let value = match figure.check {
            FigureCheck::Regression { value, .. } => f(&figure.key, value),
            FigureCheck::Spec { min, max, .. } => max.or(min).unwrap(),
        };
        let mut at = &mut json;
        let parts: Vec<&str> = figure.key.split('.').collect();
        for part in &parts[..parts.len() - 1] {
            at = at
                .as_object_mut()
                .unwrap()
                .entry(part.to_string())
                .or_insert(serde_json::json!({}));
        }
        at[parts[parts.len() - 1]] = serde_json::json!(value);
    }
    Ran::Report {
        verdict: expect.verdict.as_str().into(),
        reason: expect.reason.clone(),
        json,
    }
}

fn is_timing(key: &str) -> bool {
    key == "timing_s.stage1" || key == "timing_s.mean_edge"
}

fn is_tracking(key: &str) -> bool {
    key.starts_with("chassis_tracking.max_e") || key.starts_with("arm_tracking.")
}

/// A regression band whose absolute floor is wider than 20 % of its value.
fn at_the_floor(r: &check::Row) -> bool {
    matches!(
        r.source,
        Some((
            check::expect::Figure {
                check: FigureCheck::Regression { value, abs, .. },
                ..
            },
            _
        )) if 0.2 * value.abs() <= abs
    )
}

/// Regression check of the shipped tolerance rules: a 2 % change of a timing figure either
/// way and a 20 % worse tracking figure (unless 20 % of it is within the band's absolute floor) fall
/// outside their bands, as REGRESSED on the bad
/// side and IMPROVED on the good one; the expected values themselves are inside.
#[test]
fn the_shipped_bands_catch_a_2_percent_timing_change_and_a_20_percent_worse_tracking_figure() {
    let mut timing = 0;
    let mut tracking = 0;
    for (name, expect) in shipped() {
        if expect.figures.is_empty() {
            continue;
        }
        let same = check::compare(&expect, &report_with(&expect, |_, v| v));
        assert!(
            same.iter().all(|r| r.status == Status::Ok),
            "{name}: {same:?}"
        );
        for (factor, want) in [(1.02, Status::Regressed), (0.98, Status::Improved)] {
            let rows = check::compare(
                &expect,
                &report_with(&expect, |k, v| if is_timing(k) { v * factor } else { v }),
            );
            for r in rows.iter().filter(|r| is_timing(&r.figure)) {
                assert_eq!(
                    r.status, want,
                    "{name} ({:?}) ×{factor}: {r:?}",
                    expect.plant
                );
                timing += 1;
            }
        }
        let rows = check::compare(
            &expect,
            &report_with(&expect, |k, v| if is_tracking(k) { v * 1.2 } else { v }),
        );
        // (A limit may or may not hold 20 % worse: not asked here.)
        for r in rows.iter().filter(|r| !r.figure.ends_with("(spec)")) {
            if at_the_floor(r) {
                // 20 % of a figure this small is inside its band's absolute floor (the
                // nozzle's 1 µm mean Z on the Rapier 20A): no change the floor is for.
                continue;
            }
            let want = if is_tracking(&r.figure) {
                tracking += 1;
                Status::Regressed
            } else {
                Status::Ok
            };
            assert_eq!(r.status, want, "{name} ({:?}): {r:?}", expect.plant);
        }
    }
    // Three scenarios run on two plants, each with both timing figures and at least the
    // chassis' three and the nozzle's three mean errors.
    assert!(timing >= 2 * 2 * 6, "{timing}");
    assert!(tracking >= 6 * 6, "{tracking}");
}

#[test]
fn a_verdict_or_reason_other_than_expected_is_outside() {
    let (_, expect) = shipped()
        .into_iter()
        .find(|(n, p)| n.ends_with("class_20a.expect.toml") && p.plant == PlantKind::Physics)
        .unwrap();
    let good = report_with(&expect, |_, v| v);
    let Ran::Report { json, .. } = good else {
        unreachable!()
    };
    let cases = [
        (
            Ran::Report {
                verdict: "fail".into(),
                reason: "agent exhausted".into(),
                json: json.clone(),
            },
            Status::Regressed,
        ),
        (
            Ran::Report {
                verdict: "pass".into(),
                reason: "something else".into(),
                json: json.clone(),
            },
            Status::Regressed,
        ),
        (Ran::Refused("x: refused".into()), Status::Regressed),
    ];
    for (ran, want) in cases {
        let rows = check::compare(&expect, &ran);
        assert_eq!(rows[0].figure, "verdict");
        assert_eq!(rows[0].status, want, "{ran:?}");
    }
    // A fail that now passes is outside too, on the good side.
    let (_, expect_fail) = shipped()
        .into_iter()
        .find(|(n, p)| n.ends_with("class_233b.expect.toml") && p.plant == PlantKind::Model)
        .unwrap();
    let Ran::Report { json, .. } = report_with(&expect_fail, |_, v| v) else {
        unreachable!()
    };
    let rows = check::compare(
        &expect_fail,
        &Ran::Report {
            verdict: "pass".into(),
            reason: "fire out".into(),
            json,
        },
    );
    assert_eq!(rows[0].status, Status::Improved);
}
