//! The fast plan of Stage I (`[stage1] plan = "fast"`, issue #18): passes placed along the lap
//! by the chain optimisation, one blend from each pass straight to the next, the top spray
//! begun during the last edge. The paper's plan stays the default.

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
