//! The fast plan of Stage I (`[stage1] plan = "fast"`, docs/horseshoe.md): passes placed along the lap
//! by the chain optimisation, one blend from each pass straight to the next, the top spray
//! begun during the last edge. The paper's plan stays the default.

use firetwin::fire::{FireClass, HitTarget, SurfaceKind, TestFire};
use firetwin::plan::{
    ArmPhase, Footprint, LayoutConfig, PlanError, PlanKind, Stage1Config, Stage1Plan,
};
use firetwin::robot::{RobotModel, DEFAULT_URDF};
use nalgebra::Vector4;

const CRIB_20A: Footprint = Footprint::Rectangle {
    half_x: 1.0,
    half_y: 0.25,
};

fn model() -> RobotModel {
    RobotModel::load(DEFAULT_URDF).expect("shipped URDF loads")
}

fn config(plan: PlanKind) -> Stage1Config {
    let mut cfg = Stage1Config {
        payload_kg: 1.5,
        ..Default::default()
    };
    cfg.layout.plan = plan;
    cfg
}

fn plan(model: &RobotModel, cfg: &Stage1Config) -> Stage1Plan {
    Stage1Plan::new(model, &CRIB_20A, cfg).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_paper_plan_is_the_default_and_has_no_placed_passes() {
    let model = model();
    assert_eq!(Stage1Config::default().layout.plan, PlanKind::Paper);
    let paper = plan(&model, &config(PlanKind::Paper));
    assert!(paper.pass_offsets_s.is_none());
    // One full lap K1 → K5 at cruise speed, the arm in its carry pose at every K.
    let lap = paper.chassis.path.perimeter / paper.speed_mps;
    assert!(
        (paper.stage1_s() - lap).abs() < 1e-9,
        "{}",
        paper.stage1_s()
    );
    for k in &paper.k {
        let q = paper.arm_reference(&model, k.t).unwrap().joint.q;
        assert!((q - paper.q_carry).norm() < 1e-9, "{} at {}", k.name, k.t);
    }
}

#[test]
fn the_passes_are_placed_within_their_reach_and_the_chain_is_optimal() {
    let model = model();
    let cfg = config(PlanKind::Fast);
    let fast = plan(&model, &cfg);
    let offsets = fast
        .pass_offsets_s
        .expect("the fast plan places its passes");
    let v = fast.speed_mps;
    let blend = cfg.layout.blend_s / fast.time_scale;
    for (i, o) in offsets.iter().enumerate() {
        assert!(
            o.earliest_s - 1e-9 <= o.offset_s && o.offset_s <= o.latest_s + 1e-9,
            "side {}: {o:?}",
            i + 1
        );
        // Where the chassis is at the pass's middle, against abeam its face's middle.
        let p = &fast.passes[i];
        let mid_t = p.t_start + 0.5 * p.duration();
        let s_mid = fast.chassis.path.sides[i].s_mid();
        let s_at_mid = fast.chassis.reference(mid_t).s;
        let moved = (s_at_mid - s_mid).rem_euclid(fast.chassis.path.perimeter);
        let moved = if moved > 0.5 * fast.chassis.path.perimeter {
            moved - fast.chassis.path.perimeter
        } else {
            moved
        };
        assert!(
            (moved - v * o.offset_s).abs() < 1e-6,
            "side {}: the chassis is {moved:.4} m from abeam at the pass's middle, not {:.4}",
            i + 1,
            v * o.offset_s
        );
    }
    // Every gap between two passes leaves at least the blend.
    let gaps: Vec<f64> = (0..3)
        .map(|i| fast.passes[i + 1].t_start - fast.passes[i].t_end())
        .collect();
    for (i, g) in gaps.iter().enumerate() {
        assert!(*g >= blend - 1e-9, "gap {} → {}: {g:.3} s", i + 1, i + 2);
    }
    // Optimal for the ranges as used (the reach's ranges, shrunk towards abeam by a share λ
    // where the blends at their ends would cross a joint limit): the first pass cannot come
    // later, nor the last earlier, without leaving its range or squeezing a blend below its
    // shortest.
    let tight = |i: usize| gaps[i] <= blend + 1e-6;
    let optimal_for = |lambda: f64| {
        let lo = |j: usize| lambda * offsets[j].earliest_s;
        let hi = |j: usize| lambda * offsets[j].latest_s;
        let inside = (0..4)
            .all(|j| lo(j) - 1e-6 <= offsets[j].offset_s && offsets[j].offset_s <= hi(j) + 1e-6);
        let at_hi = |j: usize| (offsets[j].offset_s - hi(j)).abs() < 1e-6;
        let first = at_hi(0) || (1..4).any(|j| (0..j).all(tight) && at_hi(j));
        let last = (offsets[3].offset_s - lo(3)).abs() < 1e-6 || tight(2);
        inside && first && last
    };
    let candidates: Vec<f64> = (0..4)
        .flat_map(|j| {
            let o = &offsets[j];
            [o.offset_s / o.latest_s, o.offset_s / o.earliest_s]
        })
        .filter(|l| l.is_finite() && (0.0..=1.0 + 1e-9).contains(l))
        .collect();
    assert!(
        candidates.iter().any(|&l| optimal_for(l)),
        "not the chain's optimum for any share of the ranges: {offsets:?}, gaps {gaps:?}"
    );
    // K1 is the shortest approach before the first pass; K2…K4 the blends' middles.
    assert!((fast.passes[0].t_start - fast.k[0].t - cfg.pass.approach_s).abs() < 1e-9);
    for i in 1..4 {
        let middle = 0.5 * (fast.passes[i - 1].t_end() + fast.passes[i].t_start);
        assert!((fast.k[i].t - middle).abs() < 1e-9, "K{}", i + 1);
    }
    // Shorter than the paper's lap: by the placed offsets and the single blends.
    let paper = plan(&model, &config(PlanKind::Paper));
    assert!(
        fast.stage1_s() < paper.stage1_s() - 1.0,
        "fast {:.3} s, paper {:.3} s",
        fast.stage1_s(),
        paper.stage1_s()
    );
}

#[test]
fn the_direct_blends_and_the_finish_are_smooth_and_end_where_asked() {
    let model = model();
    let fast = plan(&model, &config(PlanKind::Fast));
    let h = 1e-6;
    let at = |t: f64| fast.arm_reference(&model, t).unwrap().joint;
    // q and q̇ continuous across every seam of the passes and the blends.
    for tm in &fast.timing {
        for t in [tm.t_k, tm.t_pass_start, tm.t_pass_end] {
            let (a, b) = (at(t - h), at(t + h));
            assert!((a.q - b.q).norm() < 1e-4, "q jumps at {t:.3}: {a:?} {b:?}");
            assert!(
                (a.qd - b.qd).norm() < 1e-2,
                "q̇ jumps at {t:.3}: {a:?} {b:?}"
            );
        }
    }
    // Between two passes the arm never stops in the carry pose: one blend, no rest.
    for i in 1..4 {
        let t = fast.k[i].t;
        assert!(matches!(
            fast.phase(t),
            ArmPhase::Approach(_) | ArmPhase::Return(_)
        ));
        assert!(at(t).qd.norm() > 1e-3, "the arm rests at K{}", i + 1);
    }
    // The last return ends in the pose asked (here a pose of the lap itself, reachable),
    // at K5, and the plan is checked again.
    let q_end: Vector4<f64> = at(fast.passes[1].t_start).q;
    let finished = fast.finishing_at(&model, q_end).unwrap();
    let k5 = finished.k[4].t;
    assert!((finished.timing[3].t_return_end - k5).abs() < 1e-12);
    let end = finished.arm_reference(&model, k5 + 0.1).unwrap().joint;
    assert!((end.q - q_end).norm() < 1e-12 && end.qd.norm() < 1e-12);
    assert!(k5 >= fast.passes[3].t_end() + fast.config.pass.return_s - 1e-9);
    let r = finished.chassis.reference(k5);
    assert!((finished.k[4].x - r.x).abs() < 1e-12 && (finished.k[4].y - r.y).abs() < 1e-12);
}

#[test]
fn bad_fast_plan_settings_are_refused_naming_the_field() {
    let model = model();
    for (layout, field) in [
        (
            LayoutConfig {
                blend_s: 0.0,
                ..LayoutConfig::default()
            },
            "stage1.blend_s",
        ),
        (
            LayoutConfig {
                blend_s: f64::NAN,
                ..LayoutConfig::default()
            },
            "stage1.blend_s",
        ),
        (
            LayoutConfig {
                reach_margin_m: -0.1,
                ..LayoutConfig::default()
            },
            "stage1.reach_margin_m",
        ),
    ] {
        let mut cfg = config(PlanKind::Fast);
        cfg.layout = LayoutConfig {
            plan: PlanKind::Fast,
            ..layout
        };
        let err = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_err();
        assert!(matches!(err, PlanError::Invalid { .. }), "{err}");
        assert!(err.to_string().contains(field), "{err}");
    }
}

// The horseshoe (`[stage1] plan = "horseshoe"`): side 1's pass and a sweep of the +x end
// face, round the +x end, side 3's pass and a sweep of the −x end face.

fn crib_20a() -> TestFire {
    TestFire::new(FireClass::A, 20).expect("20A is in the library")
}

fn horseshoe_config() -> Stage1Config {
    let crib = *crib_20a().crib().expect("a crib");
    Stage1Config {
        crib_faces_z_m: Some([crib.bottom_z(), crib.top_z()]),
        ..config(PlanKind::Horseshoe)
    }
}

/// Where along the lap (0 ≤ s < perimeter) the chassis reference is at time t.
fn lap_s(plan: &Stage1Plan, t: f64) -> f64 {
    plan.chassis
        .reference(t)
        .s
        .rem_euclid(plan.chassis.path.perimeter)
}

#[test]
fn the_horseshoe_leaves_the_minus_x_end_undriven_and_its_time_follows_from_the_placement() {
    let model = model();
    let cfg = horseshoe_config();
    let hs = plan(&model, &cfg);
    let path = &hs.chassis.path;
    let v = hs.speed_mps;
    // Stage I never puts the chassis on side 4's straight (the −x end's).
    let side4 = &path.sides[3];
    let n = ((hs.k[4].t - hs.k[0].t) / 0.01).ceil() as usize;
    for i in 0..=n {
        let t = (hs.k[0].t + i as f64 * 0.01).min(hs.k[4].t);
        let s = lap_s(&hs, t);
        assert!(
            !(side4.s_start..=side4.s_end).contains(&s),
            "on side 4's straight at t = {t:.2} s (s = {s:.3} m)"
        );
    }
    // K1 → K5 from the geometry: the chassis at cruise from K1 (one approach before the
    // first pass) to the end of the last pass is the path between the two passes' anchors,
    // the offsets and the half passes; then the last return. The anchors: side 1's middle,
    // and side 3's middle + the sweep's lag behind its pass, v (blend + (T₃ + T₄)/2).
    let offsets = hs.pass_offsets_s.expect("placed");
    let dur = |i: usize| hs.passes[i].duration();
    let s1 = path.sides[0].s_mid();
    let s4 = path.sides[2].s_mid() + v * (cfg.layout.end_spray_blend_s + 0.5 * (dur(2) + dur(3)));
    let to_last_end =
        (s4 - s1) / v + offsets[3].offset_s - offsets[0].offset_s + 0.5 * (dur(0) + dur(3));
    let expected = cfg.pass.approach_s + to_last_end + (hs.k[4].t - hs.passes[3].t_end());
    assert!(
        (hs.stage1_s() - expected).abs() < 1e-6,
        "Stage I {:.4} s, from the geometry {expected:.4} s",
        hs.stage1_s()
    );
    // The chassis drives less than a lap: at most the perimeter less side 4's straight.
    let driven = v * (hs.passes[3].t_end() - hs.k[0].t);
    assert!(
        driven < path.perimeter - (side4.s_end - side4.s_start),
        "{driven:.3} m of a {:.3} m lap",
        path.perimeter
    );
    // Each sweep follows its side's pass after at least its blend; the gap round the +x end
    // holds a return and an approach through the carry pose.
    for (i, least) in [
        (0, cfg.layout.end_spray_blend_s),
        (1, cfg.pass.return_s + cfg.pass.approach_s),
        (2, cfg.layout.end_spray_blend_s),
    ] {
        let gap = hs.passes[i + 1].t_start - hs.passes[i].t_end();
        assert!(gap >= least - 1e-9, "gap {} → {}: {gap:.3} s", i + 1, i + 2);
    }
    let carry = hs.arm_reference(&model, hs.k[2].t).unwrap().joint.q;
    assert!(
        (carry - hs.q_carry).norm() < 1e-9,
        "K3 is not in the carry pose"
    );
    // Shorter than the fast plan's lap.
    let fast = plan(&model, &config(PlanKind::Fast));
    assert!(
        hs.stage1_s() < fast.stage1_s(),
        "horseshoe {:.3} s, fast {:.3} s",
        hs.stage1_s(),
        fast.stage1_s()
    );
}

#[test]
fn the_horseshoe_sweeps_aim_the_spray_at_the_end_faces() {
    let model = model();
    let fire = crib_20a();
    let hs = plan(&model, &horseshoe_config());
    let base = nalgebra::Translation3::from(nalgebra::Vector3::from(model.chassis.arm_base));
    // The spray's axis from the planned joints (the URDF's nozzle frame, not the plan's own
    // geometry), cast into the fire's scene (stand and all): the first thing it meets.
    let axis_hits = |t: f64| {
        let q = hs.arm_reference(&model, t).unwrap().joint.q;
        let r = hs.chassis.reference(t);
        let chassis = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(r.x, r.y, 0.0),
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), r.phi),
        );
        let nozzle = chassis * base * model.nozzle_pose(&q);
        let origin = nalgebra::Point3::from(nozzle.translation.vector);
        let axis = nalgebra::Unit::new_normalize(nozzle.rotation * nalgebra::Vector3::x());
        match fire.cast_ray(&origin, &axis, 5.0).map(|h| h.target) {
            Some(HitTarget::Cell(c)) => Some(fire.cells()[c].surface),
            _ => None,
        }
    };
    for (pass, face) in [(1, SurfaceKind::CribPlusX), (3, SurfaceKind::CribMinusX)] {
        let p = &hs.passes[pass];
        for k in 0..=20 {
            let t = p.t_start + p.duration() * k as f64 / 20.0;
            assert_eq!(
                axis_hits(t),
                Some(face),
                "pass {} at t = {t:.3} s",
                pass + 1
            );
        }
    }
}

#[test]
fn the_horseshoe_needs_a_crib_and_refuses_bad_sweep_settings_naming_the_field() {
    let model = model();
    let err = Stage1Plan::new(&model, &CRIB_20A, &config(PlanKind::Horseshoe)).unwrap_err();
    assert!(err.to_string().contains("end faces"), "{err}");
    let bad = [
        (
            "stage1.end_spray_s",
            LayoutConfig {
                end_spray_s: 0.0,
                ..LayoutConfig::default()
            },
        ),
        (
            "stage1.end_spray_blend_s",
            LayoutConfig {
                end_spray_blend_s: f64::NAN,
                ..LayoutConfig::default()
            },
        ),
        (
            "stage1.end_spray_beyond_m",
            LayoutConfig {
                end_spray_beyond_m: -0.1,
                ..LayoutConfig::default()
            },
        ),
        (
            "stage1.end_spray_offset_m",
            LayoutConfig {
                end_spray_offset_m: 2.0,
                ..LayoutConfig::default()
            },
        ),
        (
            "stage1.end_spray_height_m",
            LayoutConfig {
                end_spray_height_m: 0.0,
                ..LayoutConfig::default()
            },
        ),
        (
            "stage1.end_spray_pitch_deg",
            LayoutConfig {
                end_spray_pitch_deg: 190.0,
                ..LayoutConfig::default()
            },
        ),
    ];
    for (field, layout) in bad {
        let mut cfg = horseshoe_config();
        cfg.layout = LayoutConfig {
            plan: PlanKind::Horseshoe,
            ..layout
        };
        let err = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_err();
        assert!(matches!(err, PlanError::Invalid { .. }), "{err}");
        assert!(err.to_string().contains(field), "{err}");
    }
}
