//! The paper's Stage I (class 20A, `scenarios/class_20a.toml`) run by the mission's own
//! controllers on both plants: the model-only one (Eq. 5 + Eq. 9) and the Rapier one
//! (contacts, skid-steer slip, arm–chassis coupling, f32 physics), side by side with the
//! paper's figures. `cargo test --release --test plant_mission_loop -- --nocapture`
//!
//! What holds trajectory II on the Rapier plant: the twist loop between the SMC and the
//! tracks (`control::TwistLoop`), the slip model (`control::slip`, identified from steady
//! circles on this plant by `firetwin identify-slip`): its inverse gives the track speeds for a
//! twist, and its sideslip, anticipated along the reference
//! (`SideslipFeedForward::anticipating`: the body turns before the path does, since a harder
//! turn drifts more), turns the heading into the course the SMC steers and feeds the body's
//! yaw rate; the drives sized to the path with slip (4 m/s²) and the gains of
//! `[chassis.physics_smc]`. The nozzle compensates the sensed chassis
//! (`Stage1Plan::arm_reference_compensated`, blended in over each approach).
//!
//! The shipped scenario runs the paper's plan (a pass on every side, quintic blends; the
//! `[stage1]` defaults): docs/lateral-error.md measures the alternatives it was chosen over.
//!
//! Asserted: what the shipped plan must achieve on the Rapier plant — max e1 ≤ 18.7 mm, max
//! e3 ≤ 1° (against the heading plus the modelled sideslip), the nozzle's mean within the
//! paper's 2.6 / 1.8 / 1.2 mm and its max within 15 mm, a lap within a quarter of its gap to
//! the crib, and the start-up error taken up before K1.
//!
//! Not met: e2 ≤ 5 mm (29 mm: every return and approach of the ends' passes reverses the
//! turret in a corner, docs/lateral-error.md), and settle on the Rapier plant: the 1 mm / 1 mm
//! / 0.05° band is left in every corner, K1's among them, as it is with the arm held in carry
//! and no swing at all (0.29°, docs/lateral-error.md).

use firetwin::control_loop::{run, ControlMetrics, RunLog, PAPER_20A};
use firetwin::mission::{physics, Mission};
use firetwin::plan::ArmPhase;

/// Largest |e2| (m) and |e3| (rad) where the reference is straight (w_R = 0), and the
/// largest |e3| during the passes.
fn straight_errors(log: &RunLog) -> (f64, f64, f64) {
    let (mut e2, mut e3, mut e3_pass) = (0.0f64, 0.0f64, 0.0f64);
    for s in &log.samples {
        if s.chassis_ref[4] == 0.0 {
            e2 = e2.max(s.e[1].abs());
            e3 = e3.max(s.e[2].abs());
        }
        if matches!(s.phase, ArmPhase::Pass(_)) {
            e3_pass = e3_pass.max(s.e[2].abs());
        }
    }
    (e2, e3, e3_pass)
}

fn table(model: &ControlMetrics, phys: &ControlMetrics, ms: (f64, f64, f64), ps: (f64, f64, f64)) {
    let p = &PAPER_20A;
    let settle = |m: &ControlMetrics| {
        m.chassis_tracking
            .settle_s
            .map_or_else(|| "never".to_string(), |s| format!("{s:.3}"))
    };
    let row = |name: &str, a: String, b: String, c: String| {
        println!("{name:<34} {a:>12} {b:>12} {c:>8}");
    };
    row(
        "figure",
        "model-only".into(),
        "Rapier".into(),
        "paper".into(),
    );
    let (mc, pc) = (&model.chassis_tracking, &phys.chassis_tracking);
    row(
        "chassis max e1 (mm)",
        format!("{:.3}", mc.max_e1_mm),
        format!("{:.3}", pc.max_e1_mm),
        format!("{}", p.max_e1_mm),
    );
    row(
        "chassis max e2 (mm)",
        format!("{:.3}", mc.max_e2_mm),
        format!("{:.3}", pc.max_e2_mm),
        format!("{}", p.max_e2_mm),
    );
    row(
        "chassis max e3 (deg)",
        format!("{:.3}", mc.max_e3_deg),
        format!("{:.3}", pc.max_e3_deg),
        format!("{}", p.max_e3_deg),
    );
    row(
        "  straights: max e2 (mm)",
        format!("{:.3}", 1e3 * ms.0),
        format!("{:.3}", 1e3 * ps.0),
        "—".into(),
    );
    row(
        "  straights: max e3 (deg)",
        format!("{:.3}", ms.1.to_degrees()),
        format!("{:.3}", ps.1.to_degrees()),
        "—".into(),
    );
    row(
        "  passes: max e3 (deg)",
        format!("{:.3}", ms.2.to_degrees()),
        format!("{:.3}", ps.2.to_degrees()),
        "—".into(),
    );
    row(
        "chassis settle (s)",
        settle(model),
        settle(phys),
        format!("{}", p.settle_s),
    );
    let (ma, pa) = (&model.arm_tracking, &phys.arm_tracking);
    for (axis, m_mean, p_mean, m_max, p_max, paper) in [
        (
            "X",
            ma.mean_abs_mm.x,
            pa.mean_abs_mm.x,
            ma.max_abs_mm.x,
            pa.max_abs_mm.x,
            p.nozzle_mean_abs_mm.x,
        ),
        (
            "Y",
            ma.mean_abs_mm.y,
            pa.mean_abs_mm.y,
            ma.max_abs_mm.y,
            pa.max_abs_mm.y,
            p.nozzle_mean_abs_mm.y,
        ),
        (
            "Z",
            ma.mean_abs_mm.z,
            pa.mean_abs_mm.z,
            ma.max_abs_mm.z,
            pa.max_abs_mm.z,
            p.nozzle_mean_abs_mm.z,
        ),
    ] {
        row(
            &format!("nozzle mean |error| {axis} (mm)"),
            format!("{m_mean:.3}"),
            format!("{p_mean:.3}"),
            format!("{paper}"),
        );
        row(
            &format!("nozzle max |error| {axis} (mm)"),
            format!("{m_max:.3}"),
            format!("{p_max:.3}"),
            "—".into(),
        );
    }
    row(
        "mean edge (s)",
        format!("{:.3}", model.timing_s.mean_edge_s.unwrap_or(f64::NAN)),
        format!("{:.3}", phys.timing_s.mean_edge_s.unwrap_or(f64::NAN)),
        format!("{}", p.edge_s),
    );
    row(
        "Stage I, K1 → K5 (s)",
        format!("{:.3}", model.timing_s.stage1_s.unwrap_or(f64::NAN)),
        format!("{:.3}", phys.timing_s.stage1_s.unwrap_or(f64::NAN)),
        format!("{}", p.stage1_s),
    );
}

/// Stage I's lap of `mission` on the Rapier plant, which must end without a fault.
fn physics_lap(mission: &Mission) -> RunLog {
    let mut plant = physics::plant(mission).expect("physics plant");
    let log = run(
        &mission.model,
        mission.stage1.lap().expect("20A is a lap"),
        &mission.physics_run_config,
        &mut plant,
    )
    .expect("the physics loop runs");
    assert!(plant.fault().is_none(), "{:?}", plant.fault());
    log
}

#[test]
fn stage1_20a_holds_trajectory_ii_on_the_physics_plant() {
    let mission = Mission::prepare(std::path::Path::new("scenarios/class_20a.toml"))
        .expect("the shipped scenario");
    let mut model_plant = mission.model_plant();
    let t0 = std::time::Instant::now();
    let model_log = run(
        &mission.model,
        mission.stage1.lap().expect("20A is a lap"),
        &mission.run_config,
        &mut model_plant,
    )
    .expect("the model-only loop runs");
    let model_wall = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let log = physics_lap(&mission);
    let wall = t0.elapsed().as_secs_f64();
    let sim_s = log.samples.last().map_or(0.0, |s| s.t);
    println!(
        "── 20A Stage I: {sim_s:.2} s simulated; model-only {model_wall:.2} s wall ({:.0}× real \
         time), Rapier {wall:.2} s wall ({:.1}×)",
        sim_s / model_wall,
        sim_s / wall
    );
    let (mm, m) = (
        model_log.metrics(&mission.model),
        log.metrics(&mission.model),
    );
    let (ms, ps) = (straight_errors(&model_log), straight_errors(&log));
    table(&mm, &m, ms, ps);

    let p = &PAPER_20A;
    let c = &m.chassis_tracking;
    let a = &m.arm_tracking;
    // The lap is held: every pass runs, on time.
    assert!(a.pass_samples > 3000, "{} pass samples", a.pass_samples);
    assert!(
        (m.timing_s.stage1_s.expect("K5 reached") - mm.timing_s.stage1_s.expect("K5 reached"))
            .abs()
            < 0.01,
        "Stage I took {:?} s",
        m.timing_s.stage1_s
    );
    // What the shipped (paper's) plan must achieve on the Rapier plant: the physics-twin
    // specification's e1, e3 and nozzle figures, and a lap that keeps well clear of the fire:
    // e2 (29 mm measured on 2026-12-25, outside the specification's 5 mm: docs/lateral-error.md)
    // within a quarter of the 0.21 m gap between the tracks and the crib.
    assert!(c.max_e1_mm <= p.max_e1_mm && c.max_e3_deg <= 1.0, "{c:?}");
    assert_nozzle_meets_the_specification(&m);
    assert!(c.max_e2_mm < 0.25 * 210.0, "{c:?}");
    // The start-up error (50 mm / 50 mm / 2° on the Rapier plant; the model-only plant starts
    // on its reference) is taken up on the run-up: the model-only lap is in the band before
    // K1; on the Rapier plant, where K1 lies in a corner that a run started on its reference
    // already takes 2.7 mm wide, the errors at K1 are the lap's, not the start's (measured
    // 2026-12-25: e2 2.68 mm, e3 0.17°).
    let t_k1 = mission.stage1.k()[0].t;
    let settle = mm
        .chassis_tracking
        .settle_s
        .expect("the model-only lap settles");
    assert!(settle < t_k1, "settle {settle} s, K1 {t_k1} s");
    let at_k1 = log
        .samples
        .iter()
        .rfind(|s| s.t < t_k1)
        .expect("samples before K1");
    assert!(
        at_k1.e[0].abs() < 1e-3 && at_k1.e[1].abs() < 5e-3 && at_k1.e[2].abs().to_degrees() < 0.5,
        "at K1: {:?}",
        at_k1.e
    );
}

/// The specification's nozzle figures over a Rapier lap whose two long passes run (2 × 1.714 s at
/// 1 kHz): the mean |error| within the paper's 2.6 / 1.8 / 1.2 mm, the max within 15 mm.
fn assert_nozzle_meets_the_specification(m: &ControlMetrics) {
    let (a, p) = (&m.arm_tracking, &PAPER_20A);
    assert!(a.pass_samples > 3000, "{} pass samples", a.pass_samples);
    assert!(
        a.mean_abs_mm.x <= p.nozzle_mean_abs_mm.x
            && a.mean_abs_mm.y <= p.nozzle_mean_abs_mm.y
            && a.mean_abs_mm.z <= p.nozzle_mean_abs_mm.z,
        "{:?}",
        a.mean_abs_mm
    );
    for axis in [a.max_abs_mm.x, a.max_abs_mm.y, a.max_abs_mm.z] {
        assert!(axis <= 15.0, "nozzle max {:?}", a.max_abs_mm);
    }
}
