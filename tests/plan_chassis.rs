//! Trajectory II: the closed path around the fire, its time law, its references.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

use firetwin::plan::{
    ChassisPath, ChassisPathConfig, ChassisStart, Footprint, PlanError, SegmentKind, Stage1Config,
    Stage1Plan,
};
use firetwin::robot::{RobotModel, DEFAULT_URDF};

/// Class 20A crib: 2.0 m × 0.5 m.
const CRIB_20A: Footprint = Footprint::Rectangle {
    half_x: 1.0,
    half_y: 0.25,
};

fn model() -> RobotModel {
    RobotModel::load(DEFAULT_URDF).expect("shipped URDF loads")
}

fn default_path(footprint: &Footprint) -> ChassisPath {
    ChassisPathConfig::default()
        .build_path(footprint, &model().chassis)
        .expect("default path builds")
}

fn footprints() -> [Footprint; 3] {
    [
        CRIB_20A,
        // 55A: 5.5 m × 0.5 m
        Footprint::Rectangle {
            half_x: 2.75,
            half_y: 0.25,
        },
        // 34B tray: 0.2 √34 ≈ 1.17 m diameter
        Footprint::Circle { radius: 0.583 },
    ]
}

#[test]
fn path_closes_on_itself_anticlockwise() {
    for fp in footprints() {
        let path = default_path(&fp);
        // Integrated end of the last segment against the start (A1).
        let last = path.segments.last().unwrap();
        let end = path.at(last.s0 + last.length * (1.0 - 1e-15));
        let a1 = path.a_point(1);
        assert!(
            (end.x - a1.x).hypot(end.y - a1.y) < 1e-9,
            "{fp:?}: the path does not close: end ({}, {}) vs A1 ({}, {})",
            end.x,
            end.y,
            a1.x,
            a1.y
        );
        assert!(
            (end.heading - (a1.heading + TAU)).abs() < 1e-9,
            "{fp:?}: heading gain"
        );
        // Anticlockwise: positive signed area and never turning right.
        let n = 4000;
        let pts: Vec<_> = (0..n)
            .map(|i| path.at(path.perimeter * i as f64 / n as f64))
            .collect();
        let area: f64 = (0..n)
            .map(|i| {
                let (a, b) = (&pts[i], &pts[(i + 1) % n]);
                a.x * b.y - b.x * a.y
            })
            .sum::<f64>()
            * 0.5;
        assert!(area > 0.0, "{fp:?}: signed area {area} must be > 0");
        assert!(
            pts.iter().all(|p| p.curvature >= 0.0),
            "{fp:?}: turns right"
        );
        // The fire is on the left: the inward normal points at the footprint.
        for p in &pts {
            let left = [p.x - 0.01 * p.heading.sin(), p.y + 0.01 * p.heading.cos()];
            assert!(
                fp.signed_distance(left) < fp.signed_distance([p.x, p.y]),
                "{fp:?}: at s = {} the fire is not on the left",
                p.s
            );
        }
    }
}

#[test]
fn junction_points_are_the_tangency_points_of_the_straights() {
    let path = default_path(&CRIB_20A);
    let d = path.line_offset;
    for side in 1..=4 {
        let a = path.a_point(2 * side - 1);
        let b = path.a_point(2 * side);
        let heading = ChassisPath::side_heading(side);
        for p in [a, b] {
            // On the straight at the line offset from face `side`, tangent to it.
            assert!(
                (p.heading - heading).abs() < 1e-12,
                "A heading on side {side}"
            );
            assert!(p.curvature.abs() < 1e-12, "A curvature on side {side}");
            assert!(
                (CRIB_20A.signed_distance([p.x, p.y]) - d).abs() < 1e-12,
                "A on side {side} is not at the line offset"
            );
        }
        // A(2i) is where a straight ends and the corner's curve begins, A(2i+1) where the next
        // straight begins: the path's segments start exactly there.
        let starts: Vec<f64> = path.segments.iter().map(|g| g.s0).collect();
        for s in [a.s, b.s] {
            assert!(
                starts.iter().any(|s0| (s0 - s).abs() < 1e-12),
                "A at s = {s}"
            );
        }
        let after_b = path.at(b.s + 1e-3);
        assert!(
            after_b.curvature > 0.0,
            "curvature starts after A{}",
            2 * side
        );
        let kind = path
            .segments
            .iter()
            .find(|g| (g.s0 - a.s).abs() < 1e-12)
            .unwrap()
            .kind;
        assert_eq!(
            kind,
            SegmentKind::Line,
            "A{} starts a straight",
            2 * side - 1
        );
    }
    // Sides and A points are in order along the path.
    assert!(path.a_s.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn standoff_is_kept_everywhere() {
    for fp in footprints() {
        let path = default_path(&fp);
        let (d, excess) = (path.standoff, path.standoff_excess());
        let n = (path.perimeter / 0.001) as usize;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let p = path.at(path.perimeter * i as f64 / n as f64);
            let dist = fp.signed_distance([p.x, p.y]);
            lo = lo.min(dist);
            hi = hi.max(dist);
        }
        assert!(lo >= d - 1e-9, "{fp:?}: closest {lo} < standoff {d}");
        assert!(
            hi <= d + excess + 1e-9,
            "{fp:?}: farthest {hi} > {d} + {excess}"
        );
        if let Footprint::Rectangle { .. } = fp {
            // The shift of a smoothstep transition, ≈ L²/(40 R) (a clothoid's is L²/(24 R)).
            let small_angle = path.transition.powi(2) / (40.0 * d);
            assert!(
                (excess / small_angle - 1.0).abs() < 0.02,
                "shift {excess} vs L²/40R = {small_angle}"
            );
            assert!(excess < 0.01, "straights {excess} m beyond the standoff");
        } else {
            assert!(hi - lo < 1e-9, "circle: the distance must be constant");
        }
    }
    // Without transitions the path is the exact offset curve.
    let exact = ChassisPath::new(&CRIB_20A, 0.86, 0.0).unwrap();
    for i in 0..10_000 {
        let p = exact.at(exact.perimeter * i as f64 / 10_000.0);
        let dist = CRIB_20A.signed_distance([p.x, p.y]);
        assert!(
            (dist - 0.86).abs() < 1e-12,
            "offset curve at s = {}: {dist}",
            p.s
        );
    }
}

#[test]
fn curvature_and_its_slope_are_continuous() {
    let path = default_path(&CRIB_20A);
    let max_rate = path.max_curvature_rate();
    let h = 1e-4;
    let n = (path.perimeter / h) as usize;
    let mut prev = path.at(0.0);
    for i in 1..=n {
        let p = path.at(i as f64 * h);
        let jump = (p.curvature - prev.curvature).abs();
        assert!(
            jump <= max_rate * h * 1.001 + 1e-12,
            "κ jumps by {jump} at s = {}",
            p.s
        );
        let slope_jump = (p.dcurvature_ds - prev.dcurvature_ds).abs();
        // |d²κ/ds²| ≤ 6 κ/L² on a smoothstep.
        let bound = 6.0 * path.max_curvature() / path.transition.powi(2) * h * 1.001 + 1e-12;
        assert!(
            slope_jump <= bound,
            "dκ/ds jumps by {slope_jump} at s = {}",
            p.s
        );
        prev = p;
    }
    // The pure offset curve really has the steps the transitions remove.
    let exact = ChassisPath::new(&CRIB_20A, 0.86, 0.0).unwrap();
    let a2 = exact.a_s[1];
    assert!((exact.at(a2 + 1e-9).curvature - exact.at(a2 - 1e-9).curvature).abs() > 1.0);
}

#[test]
fn circle_has_eight_equal_arcs() {
    let fp = Footprint::Circle { radius: 0.583 };
    let path = default_path(&fp);
    let rc = 0.583 + path.standoff;
    assert!((path.perimeter - TAU * rc).abs() < 1e-12);
    for i in 1..=8 {
        let a = path.a_point(i);
        let angle = a.y.atan2(a.x);
        let expected = -FRAC_PI_2 - 0.5 * FRAC_PI_4 + (i - 1) as f64 * FRAC_PI_4;
        let diff = (angle - expected).rem_euclid(TAU);
        assert!(diff.min(TAU - diff) < 1e-12, "A{i} at {angle}");
        assert!((a.x.hypot(a.y) - rc).abs() < 1e-12);
    }
    // Side 1 is centred on −y and heads +x there.
    let mid = path.at(path.sides[0].s_mid());
    assert!(mid.x.abs() < 1e-12 && (mid.y + rc).abs() < 1e-12 && mid.heading.abs() < 1e-12);
}

#[test]
fn speed_profile_stays_within_its_limits() {
    let model = model();
    let cfg = Stage1Config::default();
    let plan = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap();
    let c = &cfg.chassis;
    let (k1, k5) = (plan.k[0].t, plan.k[4].t);
    let n = (plan.duration() / 0.001) as usize;
    let mut prev_v = 0.0;
    for i in 0..=n {
        let t = i as f64 * 0.001;
        let r = plan.chassis_reference(t);
        assert!(
            r.v >= -1e-12 && r.v <= c.speed_mps + 1e-12,
            "v = {} at {t}",
            r.v
        );
        assert!(
            r.v_dot.abs() <= c.max_accel_mps2 + 1e-12,
            "v̇ = {} at {t}",
            r.v_dot
        );
        // ẇ_R = v̇ κ + v² κ': the transitions bound the second term at cruise.
        let kappa_max = 1.0 / c.standoff_m;
        assert!(
            r.w_dot.abs() <= c.max_yaw_accel_rps2 + c.max_accel_mps2 * kappa_max + 1e-9,
            "ẇ = {} at {t}",
            r.w_dot
        );
        if t >= k1 && t <= k5 {
            assert!((r.v - c.speed_mps).abs() < 1e-12, "not cruising at {t}");
            assert!(
                r.w_dot.abs() <= c.max_yaw_accel_rps2 * (1.0 + 1e-9),
                "ẇ = {} at {t} in cruise",
                r.w_dot
            );
        }
        // Continuous speed: no step larger than a_max·dt.
        assert!((r.v - prev_v).abs() <= c.max_accel_mps2 * 0.001 + 1e-12);
        prev_v = r.v;
    }
    assert_eq!(plan.chassis_reference(0.0).v, 0.0, "starts at rest");
    assert!(
        plan.chassis_reference(plan.duration()).v.abs() < 1e-12,
        "ends at rest"
    );
    // The paper's start: already at cruise speed at K1.
    let cruise = Stage1Config {
        start: ChassisStart::Cruise,
        ..cfg
    };
    let plan = Stage1Plan::new(&model, &CRIB_20A, &cruise).unwrap();
    assert_eq!(plan.k[0].t, 0.0);
    assert_eq!(plan.chassis_reference(0.0).v, c.speed_mps);
}

#[test]
fn references_are_consistent_with_finite_differences() {
    let model = model();
    for start in [ChassisStart::FromRest, ChassisStart::Cruise] {
        let cfg = Stage1Config {
            start,
            ..Default::default()
        };
        let plan = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap();
        let h = 1e-5;
        let n = 3000;
        for i in 1..n {
            let t = plan.duration() * i as f64 / n as f64;
            let (a, r, b) = (
                plan.chassis_reference(t - h),
                plan.chassis_reference(t),
                plan.chassis_reference(t + h),
            );
            let d = |f: fn(&firetwin::plan::ChassisReference) -> f64| (f(&b) - f(&a)) / (2.0 * h);
            let checks = [
                ("Ẋ = v cos φ", d(|r| r.x), r.v * r.phi.cos(), 1e-7),
                ("Ẏ = v sin φ", d(|r| r.y), r.v * r.phi.sin(), 1e-7),
                ("φ̇ = w", d(|r| r.phi), r.w, 1e-7),
                ("v̇", d(|r| r.v), r.v_dot, 1e-6),
                ("ẇ", d(|r| r.w), r.w_dot, 1e-5),
            ];
            for (what, numeric, analytic, tol) in checks {
                assert!(
                    (numeric - analytic).abs() < tol,
                    "{start:?} t = {t:.4}: {what}: numeric {numeric} vs analytic {analytic}"
                );
            }
        }
    }
}

#[test]
fn landmarks_and_stage1_time_follow_from_the_lap() {
    let model = model();
    let cfg = Stage1Config::default();
    let plan = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap();
    let path = &plan.chassis.path;
    let v = cfg.chassis.speed_mps;
    // K5 is K1's place one lap later.
    let (k1, k5) = (&plan.k[0], &plan.k[4]);
    assert!((k1.x - k5.x).hypot(k1.y - k5.y) < 1e-9);
    assert!((k5.phi - k1.phi - TAU).abs() < 1e-9);
    assert!((k5.s - k1.s - path.perimeter).abs() < 1e-9);
    assert!(plan.k.windows(2).all(|w| w[0].t < w[1].t));
    // Stage I is one lap at cruise speed; the edges add up to it.
    assert!((plan.stage1_s() - path.perimeter / v).abs() < 1e-9);
    let edges: f64 = (1..=4).map(|i| plan.edge_s(i)).sum();
    assert!((edges - plan.stage1_s()).abs() < 1e-9);
    // The default standoff was inferred from the paper's 11.824 s lap of a 20A crib (see
    // ChassisPathConfig::standoff_m); the transitions change the perimeter by under 0.1 %.
    let offset_curve = 2.0 * (2.0 + 0.5) + TAU * cfg.chassis.standoff_m;
    assert!((path.perimeter / offset_curve - 1.0).abs() < 1e-3);
    assert!(
        (plan.stage1_s() - 11.824).abs() < 0.012,
        "Stage I {}",
        plan.stage1_s()
    );
    assert!((plan.stage1_s() / 4.0 - 2.956).abs() < 0.003);
    // Long and short sides do not take the same time: the paper's 2.956 s is a mean.
    assert!(plan.edge_s(1) > 3.0 && plan.edge_s(2) < 2.6);
}

#[test]
fn too_small_a_standoff_is_refused_with_the_clearance() {
    let chassis = model().chassis;
    // (slower, so that the transitions still fit on the crib's 0.5 m ends)
    let cfg = ChassisPathConfig {
        standoff_m: 0.6,
        speed_mps: 0.5,
        ..Default::default()
    };
    match cfg.build_path(&CRIB_20A, &chassis) {
        Err(PlanError::Clearance {
            clearance_m,
            min_clearance_m,
            ..
        }) => {
            // Half the chassis width is 0.65 m: at 0.6 m it overlaps the crib.
            assert!(clearance_m < min_clearance_m);
            assert!(clearance_m < 0.01);
        }
        other => panic!("expected a clearance error, got {other:?}"),
    }
    // The default leaves about 0.21 m.
    let path = ChassisPathConfig::default()
        .build_path(&CRIB_20A, &chassis)
        .unwrap();
    let (_, gap) = path.min_clearance(
        chassis.track_length,
        chassis.track_gauge + chassis.track_width,
    );
    assert!((gap - 0.21).abs() < 0.01, "gap {gap}");
}

#[test]
fn transitions_that_do_not_fit_name_the_side() {
    let chassis = model().chassis;
    let cfg = ChassisPathConfig {
        max_yaw_accel_rps2: 1.0,
        ..Default::default()
    };
    let err = cfg.build_path(&CRIB_20A, &chassis).unwrap_err();
    assert!(
        matches!(err, PlanError::TransitionTooLong { side: 2, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("side 2"), "{err}");
}

#[test]
fn configs_reject_unknown_keys_and_bad_values() {
    let toml_err = toml::from_str::<ChassisPathConfig>("standoff_m = 1.0\nspeed = 2.0\n");
    assert!(toml_err.is_err(), "unknown key accepted");
    let fp: Footprint = toml::from_str("shape = \"rectangle\"\nhalf_x = 1.0\nhalf_y = 0.25\n")
        .expect("footprint parses");
    assert_eq!(fp, CRIB_20A);
    assert!(toml::from_str::<Footprint>("shape = \"circle\"\nradius = 1.0\nr = 2.0\n").is_err());
    let bad = ChassisPathConfig {
        speed_mps: -0.88,
        ..Default::default()
    };
    let err = bad.validate().unwrap_err();
    assert!(err.to_string().contains("chassis.speed_mps"), "{err}");
    let err = firetwin::plan::footprint::check(&Footprint::Circle { radius: 0.0 }).unwrap_err();
    assert!(err.to_string().contains("footprint.radius"), "{err}");
}

/// From rest, the paper's plan ramps to cruise on a straight and runs up to K1: the chassis
/// enters every corner at cruise speed (on a crib, K1 lies in the corner before side 1).
#[test]
fn from_rest_the_chassis_takes_every_corner_at_cruise() {
    let model = model();
    for footprint in &footprints()[..2] {
        let cfg = Stage1Config::default();
        let plan = Stage1Plan::new(&model, footprint, &cfg).unwrap();
        let cruise = plan.speed_mps;
        let ramp_s = plan.chassis.profile.ramp_up_s;
        assert!(plan.k[0].t > ramp_s, "K1 at {} s", plan.k[0].t);
        let n = 20_000;
        let mut turning = 0;
        for i in 0..=n {
            let t = plan.k[4].t * i as f64 / n as f64;
            let r = plan.chassis_reference(t);
            if r.w != 0.0 {
                turning += 1;
                assert!(
                    (r.v - cruise).abs() < 1e-12,
                    "{footprint:?}: turning at {t:.3} s (w = {:.3} rad/s) at {:.3} m/s",
                    r.w,
                    r.v
                );
            }
        }
        assert!(turning > n / 10, "{turning} turning samples");
    }
}
