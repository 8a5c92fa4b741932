//! Trajectory I: the nozzle pass of each side, q_R from the IK on the moving chassis, its
//! derivatives, the seams, and the pre-run check.

use nalgebra::Vector3;
use proptest::prelude::*;

use firetwin::plan::stage1::MIN_TIME_SCALE;
use firetwin::plan::{
    joint_reference, ArmPhase, ChassisMotion, ChassisStart, Footprint, NozzleTarget, PassConfig,
    PlanError, Stage1Config, Stage1Plan,
};
use firetwin::robot::{RobotModel, DEFAULT_URDF};

const CRIB_20A: Footprint = Footprint::Rectangle {
    half_x: 1.0,
    half_y: 0.25,
};

fn model() -> RobotModel {
    RobotModel::load(DEFAULT_URDF).expect("shipped URDF loads")
}

fn plan_20a(model: &RobotModel, start: ChassisStart) -> Stage1Plan {
    let cfg = Stage1Config {
        start,
        ..Default::default()
    };
    Stage1Plan::new(model, &CRIB_20A, &cfg).unwrap_or_else(|e| panic!("{e}"))
}

fn base(model: &RobotModel) -> Vector3<f64> {
    Vector3::from(model.chassis.arm_base)
}

#[test]
fn fk_of_the_joint_reference_is_the_pass() {
    let model = model();
    let plan = plan_20a(&model, ChassisStart::FromRest);
    let mut checked = 0;
    for pass in &plan.passes {
        let n = 400;
        for i in 0..=n {
            let t = pass.t_start + pass.duration() * i as f64 / n as f64;
            let sample = plan.arm_reference(&model, t).unwrap();
            assert_eq!(sample.phase, ArmPhase::Pass(pass.side));
            let target = sample.nozzle_target.unwrap();
            let chassis = ChassisMotion::from(&plan.chassis_reference(t));
            let p = chassis.to_world(&base(&model), &model.fk(&sample.joint.q));
            assert!(
                (p - target).norm() < 1e-9,
                "side {} t = {t}: FK(q_R) = {p:?} vs p_R = {target:?}",
                pass.side
            );
            assert!(
                (sample.joint.q[3] + pass.pitch).abs() < 1e-12,
                "θ4 = −pitch"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 4 * 401);
}

#[test]
fn passes_run_along_the_faces_at_the_nozzle_speed() {
    let model = model();
    let plan = plan_20a(&model, ChassisStart::FromRest);
    let cfg = PassConfig::default();
    let faces = [2.0, 0.5, 2.0, 0.5];
    // Face i from this corner, in the direction of travel.
    let corners = [[-1.0, -0.25], [1.0, -0.25], [1.0, 0.25], [-1.0, 0.25]];
    let m = cfg.margin_m;
    for ((pass, face), corner) in plan.passes.iter().zip(faces).zip(corners) {
        let length = face + 2.0 * m;
        assert!((pass.duration() - length / cfg.speed_mps).abs() < 1e-12);
        let (a, b) = (pass.target(pass.t_start), pass.target(pass.t_end()));
        assert!(((b.p - a.p).norm() - length).abs() < 1e-12);
        let dir = (b.p - a.p) / length;
        let inward = Vector3::new(-dir.y, dir.x, 0.0);
        for (target, along) in [(a, -m), (b, face + m)] {
            assert!((target.v - cfg.speed_mps * dir).norm() < 1e-12);
            assert!((target.p.z - cfg.height_m).abs() < 1e-12);
            let rel = target.p - Vector3::new(corner[0], corner[1], target.p.z);
            assert!(
                (rel.dot(&inward) - cfg.inset_m).abs() < 1e-12,
                "side {}",
                pass.side
            );
            assert!((rel.dot(&dir) - along).abs() < 1e-12, "side {}", pass.side);
        }
    }
    // Each pass is centred on the chassis passing the middle of its side, starts after its K
    // point and is back in the carry pose before the next one.
    for (i, tm) in plan.timing.iter().enumerate() {
        let mid = 0.5 * (tm.t_pass_start + tm.t_pass_end);
        let s_mid = plan
            .chassis_reference(mid)
            .s
            .rem_euclid(plan.chassis.path.perimeter);
        assert!((s_mid - plan.chassis.path.sides[i].s_mid()).abs() < 1e-9);
        assert!(tm.t_pass_start - tm.t_k >= cfg.approach_s - 1e-12);
        assert!(
            (tm.t_return_end - plan.k[i + 1].t).abs() < 1e-9,
            "side {} overruns K{}",
            i + 1,
            i + 2
        );
    }
}

#[test]
fn joint_rates_match_finite_differences_over_the_whole_run() {
    let model = model();
    for start in [ChassisStart::FromRest, ChassisStart::Cruise] {
        let plan = plan_20a(&model, start);
        let h = 1e-6;
        let n = 6000;
        let (mut worst_qd, mut worst_qdd) = (0.0f64, 0.0f64);
        for i in 1..n {
            let t = plan.duration() * i as f64 / n as f64;
            let at = |t: f64| plan.arm_reference(&model, t).unwrap().joint;
            let (a, r, b) = (at(t - h), at(t), at(t + h));
            for j in 0..4 {
                let qd = (b.q[j] - a.q[j]) / (2.0 * h);
                let qdd = (b.qd[j] - a.qd[j]) / (2.0 * h);
                worst_qd = worst_qd.max((qd - r.qd[j]).abs());
                worst_qdd = worst_qdd.max((qdd - r.qdd[j]).abs());
                assert!(
                    (qd - r.qd[j]).abs() < 1e-6,
                    "{start:?} t = {t}: q̇{} numeric {qd} vs {}",
                    j + 1,
                    r.qd[j]
                );
                assert!(
                    (qdd - r.qdd[j]).abs() < 1e-4,
                    "{start:?} t = {t}: q̈{} numeric {qdd} vs {}",
                    j + 1,
                    r.qdd[j]
                );
            }
        }
        assert!(worst_qd > 0.0 && worst_qdd > 0.0);
    }
}

#[test]
fn the_seams_are_c2() {
    let model = model();
    let plan = plan_20a(&model, ChassisStart::FromRest);
    let eps = 1e-9;
    for tm in &plan.timing {
        for t in [tm.t_k, tm.t_pass_start, tm.t_pass_end, tm.t_return_end] {
            let before = plan.arm_reference(&model, t - eps).unwrap();
            let after = plan.arm_reference(&model, t + eps).unwrap();
            assert_ne!(before.phase, after.phase, "t = {t} is a seam");
            let (a, b) = (before.joint, after.joint);
            assert!((a.q - b.q).norm() < 1e-7, "q jumps at {t}");
            assert!((a.qd - b.qd).norm() < 1e-6, "q̇ jumps at {t}");
            assert!(
                (a.qdd - b.qdd).norm() < 1e-6,
                "q̈ jumps at {t}: {a:?} vs {b:?}"
            );
        }
    }
}

/// A chassis motion with closed-form pose: constant v̇ and ẇ from (x0, y0, φ0, v0, w0) is not
/// closed-form in general, so each case uses one of three that are: a straight line with
/// constant acceleration, a turn in place with constant yaw acceleration, a circle at constant
/// speed. The target moves with constant acceleration.
fn motion(kind: u8, p: [f64; 4], t: f64) -> ChassisMotion {
    let [x0, y0, phi0, rate] = p;
    match kind {
        0 => {
            let (v0, a) = (0.6 * rate, 0.8);
            let s = v0 * t + 0.5 * a * t * t;
            ChassisMotion {
                x: x0 + s * phi0.cos(),
                y: y0 + s * phi0.sin(),
                phi: phi0,
                v: v0 + a * t,
                w: 0.0,
                v_dot: a,
                w_dot: 0.0,
                v_lat: 0.0,
            }
        }
        1 => {
            let (w0, alpha) = (rate, -1.5);
            ChassisMotion {
                x: x0,
                y: y0,
                phi: phi0 + w0 * t + 0.5 * alpha * t * t,
                v: 0.0,
                w: w0 + alpha * t,
                v_dot: 0.0,
                w_dot: alpha,
                v_lat: 0.0,
            }
        }
        2 => {
            let (radius, w) = (1.2, rate);
            let phi = phi0 + w * t;
            ChassisMotion {
                x: x0 + radius * (phi.sin() - phi0.sin()),
                y: y0 - radius * (phi.cos() - phi0.cos()),
                phi,
                v: radius * w,
                w,
                v_dot: 0.0,
                w_dot: 0.0,
                v_lat: 0.0,
            }
        }
        _ => {
            // A circle driven with a constant sideslip β (a skid-steered chassis drifting out
            // of its turn): the course is the circle's tangent, the heading is turned by −β,
            // so the body moves forward at R w cos β and sideways at R w sin β.
            let (radius, w, beta) = (1.2, rate, -0.12);
            let course = phi0 + w * t;
            ChassisMotion {
                x: x0 + radius * (course.sin() - phi0.sin()),
                y: y0 - radius * (course.cos() - phi0.cos()),
                phi: course - beta,
                v: radius * w * beta.cos(),
                w,
                v_dot: 0.0,
                w_dot: 0.0,
                v_lat: radius * w * beta.sin(),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]
    #[test]
    fn ik_derivatives_on_a_moving_chassis(
        kind in 0u8..4,
        x0 in -2.0..2.0f64, y0 in -2.0..2.0f64, phi0 in -3.0..3.0f64, rate in -1.0..1.0f64,
        lateral in 1.5..2.2f64, ahead in -0.5..0.5f64, height in 0.9..1.6f64,
        vx in -1.5..1.5f64, vy in -1.0..1.0f64, ax in -1.0..1.0f64, pitch in 0.3..1.2f64,
    ) {
        let model = model();
        let b = base(&model);
        // Target: ahead/lateral of the chassis at t = 0, moving with constant acceleration.
        let c0 = motion(kind, [x0, y0, phi0, rate], 0.0);
        let p0 = c0.to_world(&b, &(Vector3::new(ahead, lateral, height - b.z)));
        let target = |t: f64| NozzleTarget {
            p: p0 + Vector3::new(vx, vy, 0.1) * t + 0.5 * Vector3::new(ax, -ax, 0.0) * t * t,
            v: Vector3::new(vx, vy, 0.1) + Vector3::new(ax, -ax, 0.0) * t,
            a: Vector3::new(ax, -ax, 0.0),
            pitch,
            pitch_rate: 0.0,
            pitch_acc: 0.0,
        };
        let at = |t: f64| {
            joint_reference(&model, &motion(kind, [x0, y0, phi0, rate], t), &target(t), false)
        };
        let h = 1e-5;
        let (Ok(a), Ok(r), Ok(c)) = (at(-h), at(0.0), at(h)) else {
            // out of reach for this draw: nothing to differentiate
            return Ok(());
        };
        let world = motion(kind, [x0, y0, phi0, rate], 0.0).to_world(&b, &model.fk(&r.q));
        prop_assert!((world - target(0.0).p).norm() < 1e-9);
        for j in 0..4 {
            let qd = (c.q[j] - a.q[j]) / (2.0 * h);
            let qdd = (c.q[j] - 2.0 * r.q[j] + a.q[j]) / (h * h);
            prop_assert!((qd - r.qd[j]).abs() < 1e-7, "kind {} q̇{}: {} vs {}", kind, j, qd, r.qd[j]);
            prop_assert!((qdd - r.qdd[j]).abs() < 2e-3, "kind {} q̈{}: {} vs {}", kind, j, qdd, r.qdd[j]);
        }
    }
}

#[test]
fn an_unreachable_pass_names_the_point() {
    let model = model();
    // Outside the near face: the nozzle would have to come within 0.4 m of the turret axis.
    let cfg = Stage1Config {
        pass: PassConfig {
            inset_m: -0.5,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_err();
    let PlanError::Unreachable(u) = &err else {
        panic!("expected an unreachable point, got {err:?}")
    };
    let msg = err.to_string();
    assert!(msg.contains("not reachable"), "{msg}");
    assert!(msg.contains(&format!("{:.3}", u.x)) && msg.contains(&format!("{:.3}", u.z)));
    // The point named is the carry pose, the first thing checked, in frame {0}.
    assert!(u.name.contains("carry pose"), "{msg}");
}

#[test]
fn a_pass_out_of_reach_is_refused_naming_its_point() {
    let model = model();
    // Reachable carry pose, unreachable pass: the 55A crib's long pass at the scenario's
    // 1.4 m/s but held at 0.4 m inset with the chassis' standoff doubled, too far for the arm.
    let crib_55a = Footprint::Rectangle {
        half_x: 2.75,
        half_y: 0.25,
    };
    let mut cfg = Stage1Config::default();
    cfg.chassis.standoff_m = 1.4;
    cfg.pass.inset_m = 0.3;
    cfg.pass.height_m = 2.2;
    let err = Stage1Plan::new(&model, &crib_55a, &cfg).unwrap_err();
    let msg = err.to_string();
    let PlanError::Unreachable(u) = &err else {
        panic!("expected an unreachable point, got {err:?}")
    };
    assert!(
        u.name.contains("side 1") || u.name.contains("carry"),
        "{msg}"
    );
    assert!(
        msg.contains("out of reach") || msg.contains("not reachable"),
        "{msg}"
    );
}

#[test]
fn a_plan_too_fast_for_a_joint_is_slowed_to_the_fastest_that_keeps_its_limits() {
    let model = model();
    // A 6 m/s nozzle makes the turret outrun its rated speed: the whole plan is slowed.
    let cfg = Stage1Config {
        pass: PassConfig {
            speed_mps: 6.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let plan = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_or_else(|e| panic!("{e}"));
    assert!(plan.time_scale < 1.0 && plan.time_scale >= MIN_TIME_SCALE);
    let why = plan.slowed_by.clone().expect("the limit is named");
    assert!(why.contains("rad/s"), "{why}");
    // Time scaling: the nozzle and the chassis slow by the same factor ...
    assert!((plan.nozzle_speed_mps - 6.0 * plan.time_scale).abs() < 1e-9);
    assert!(plan.speed_mps <= 0.88 * plan.time_scale + 1e-12);
    // ... to the fastest plan that keeps the limits: one joint at its rated speed (the
    // bisection's resolution is 2⁻¹² of the range).
    let peak = (0..4)
        .map(|i| plan.check.peak_qd[i] / model.limits.qd_max[i])
        .fold(0.0, f64::max);
    assert!(peak <= 1.0 && peak > 0.995, "peak {peak}");
    // Beyond what even the slowest plan can do: refused, naming the limit.
    let cfg = Stage1Config {
        pass: PassConfig {
            speed_mps: 60.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_err();
    assert!(matches!(err, PlanError::NoSlowerPlan { .. }), "{err:?}");
    assert!(err.to_string().contains("rad/s"), "{err}");
}

#[test]
fn long_blends_slow_the_lap_and_the_arm_is_back_at_each_k() {
    let model = model();
    let cfg = Stage1Config {
        pass: PassConfig {
            approach_s: 1.2,
            return_s: 1.2,
            ..Default::default()
        },
        ..Default::default()
    };
    let plan = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        plan.speed_mps < 0.88 && plan.time_scale == 1.0,
        "{}",
        plan.speed_mps
    );
    assert_in_sync(&plan, &cfg);
}

/// On every edge the arm is back in its carry pose exactly when the chassis' reference
/// reaches the next K, with blends no shorter than asked.
fn assert_in_sync(plan: &Stage1Plan, cfg: &Stage1Config) {
    for (i, tm) in plan.timing.iter().enumerate() {
        assert!(
            (tm.t_return_end - plan.k[i + 1].t).abs() < 1e-9,
            "side {}: arm back at {}, K{} at {}",
            i + 1,
            tm.t_return_end,
            i + 2,
            plan.k[i + 1].t
        );
        assert!((tm.t_k - plan.k[i].t).abs() < 1e-12);
        let scale = plan.time_scale;
        assert!(tm.t_pass_start - tm.t_k >= cfg.pass.approach_s / scale - 1e-9);
        assert!(tm.t_return_end - tm.t_pass_end >= cfg.pass.return_s / scale - 1e-9);
    }
    assert!(plan.speed_mps <= cfg.chassis.speed_mps + 1e-12);
    assert!(plan
        .passes
        .iter()
        .all(|p| p.speed <= cfg.pass.speed_mps + 1e-12));
}

#[test]
fn pre_run_check_reports_the_peaks() {
    let model = model();
    let plan = plan_20a(&model, ChassisStart::FromRest);
    let c = &plan.check;
    assert!(c.samples > 3000);
    for i in 0..4 {
        assert!(c.peak_qd[i] <= model.limits.qd_max[i]);
        assert!(c.peak_tau_ff[i] <= model.limits.tau_max[i]);
    }
    // The turret turns and joints B and D hold the arm up against gravity.
    assert!(c.peak_qd[0] > 0.1 && c.peak_tau_ff[1] > 100.0 && c.peak_tau_ff[2] > 100.0);
}

#[test]
fn a_tray_plans_when_the_arm_can_reach_it() {
    let model = model();
    // 34B tray (r ≈ 0.58 m). An inset larger than the tray leaves no pass at all ...
    let tray = Footprint::Circle { radius: 0.583 };
    let mut cfg = Stage1Config::default();
    cfg.pass.inset_m = 0.6;
    let err = Stage1Plan::new(&model, &tray, &cfg).unwrap_err();
    assert!(
        matches!(err, PlanError::PassGeometry { side: 1, .. }),
        "{err}"
    );
    // ... the crib's defaults (0.5 m inset) leave an 8 cm circle that the nozzle cannot run
    // at 1.4 m/s ...
    let err = Stage1Plan::new(&model, &tray, &Stage1Config::default()).unwrap_err();
    assert!(err.to_string().contains("side 1"), "{err}");
    // ... and with a wider standoff and a smaller inset it plans and checks.
    let mut cfg = Stage1Config::default();
    cfg.chassis.standoff_m = 1.2;
    cfg.pass.inset_m = 0.1;
    let plan = Stage1Plan::new(&model, &tray, &cfg).unwrap_or_else(|e| panic!("{e}"));
    let pass = &plan.passes[0];
    let mid = pass.target(0.5 * (pass.t_start + pass.t_end()));
    assert!((mid.p.x.hypot(mid.p.y) - (0.583 - 0.1)).abs() < 1e-12);
    assert!(
        mid.p.x.abs() < 1e-12 && mid.p.y < 0.0,
        "side 1 is the −y side"
    );
}

#[test]
fn every_class_a_crib_of_the_library_plans_in_sync_with_the_defaults() {
    let model = model();
    let cfg = Stage1Config::default();
    for &rating in firetwin::fire::CLASS_A_RATINGS {
        // n A: 0.5 m wide, n × 0.1 m long.
        let crib = Footprint::Rectangle {
            half_x: 0.05 * rating as f64,
            half_y: 0.25,
        };
        let plan =
            Stage1Plan::new(&model, &crib, &cfg).unwrap_or_else(|e| panic!("{rating}A: {e}"));
        assert_in_sync(&plan, &cfg);
        for i in 0..4 {
            assert!(plan.check.peak_qd[i] <= model.limits.qd_max[i], "{rating}A");
        }
        // 5A's and 8A's short sides leave too little time at 0.88 m/s for the blends and the
        // passes either side of a corner: the lap slows; from 13A it runs at the scenario's.
        if rating <= 8 {
            assert!(plan.speed_mps < 0.88, "{rating}A: {}", plan.speed_mps);
        } else {
            assert!(
                (plan.speed_mps - 0.88).abs() < 1e-12,
                "{rating}A: {}",
                plan.speed_mps
            );
        }
        // A long crib's passes are slowed to keep the nozzle within reach; short ones not.
        if rating >= 144 {
            let long = &plan.passes[0];
            assert!(long.speed < 1.4, "{rating}A");
            // Its lead (L/2)(1 − v/v_n) at the pass's ends stays within the arm's reach.
            let lead = 0.5 * long.path.length() * (1.0 - plan.speed_mps / long.speed);
            assert!(lead > 1.5 && lead < 2.6, "{rating}A: lead {lead}");
        } else if rating <= 55 {
            assert!(plan.passes.iter().all(|p| p.speed == 1.4), "{rating}A");
        }
    }
}

/// ∫ (w² + w_floor²) τ₀² dt over [t0, t1] of a plan's arm reference: the turret's torque of
/// perfect tracking weighted by the chassis' yaw rate (what the least-reaction blends minimise).
fn turret_reaction(model: &RobotModel, plan: &Stage1Plan, t0: f64, t1: f64) -> f64 {
    use firetwin::plan::turret_blend::YAW_RATE_FLOOR_RPS;
    let dynamics = firetwin::robot::ArmDynamics::new(model, plan.config.payload_kg);
    let n = 400;
    let dt = (t1 - t0) / n as f64;
    (0..n)
        .map(|k| {
            let t = t0 + (k as f64 + 0.5) * dt;
            let j = plan.arm_reference(model, t).unwrap().joint;
            let d = dynamics.evaluate(&j.q, &j.qd);
            let tau0 = (d.m * j.qdd + d.c * j.qd)[0];
            let w = plan.chassis_reference(t).w;
            (w * w + YAW_RATE_FLOOR_RPS * YAW_RATE_FLOOR_RPS) * tau0 * tau0 * dt
        })
        .sum()
}

/// Least-reaction turret blends: every return and approach asks the turning chassis for no
/// more of the turret's reaction than the quintic, the seams stay C², the arm is in its carry
/// pose at rest at every K, and only the turret's reference differs from the quintic plan's.
#[test]
fn least_reaction_turret_blends_take_less_of_the_turning_chassis() {
    use firetwin::plan::{LayoutConfig, TurretBlends};
    let model = model();
    let quintic = plan_20a(&model, ChassisStart::FromRest);
    let cfg = Stage1Config {
        layout: LayoutConfig {
            turret_blends: TurretBlends::LeastReaction,
            ..Default::default()
        },
        ..Default::default()
    };
    let shaped = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(shaped.timing, quintic.timing);
    let (mut before, mut after) = (0.0, 0.0);
    for tm in &shaped.timing {
        for (t0, t1) in [(tm.t_k, tm.t_pass_start), (tm.t_pass_end, tm.t_return_end)] {
            let (q, s) = (
                turret_reaction(&model, &quintic, t0, t1),
                turret_reaction(&model, &shaped, t0, t1),
            );
            assert!(
                s <= q,
                "side {} [{t0:.2}, {t1:.2}] s: {s} > quintic {q}",
                tm.side
            );
            before += q;
            after += s;
            let mid = 0.5 * (t0 + t1);
            let (a, b) = (
                quintic.arm_reference(&model, mid).unwrap().joint,
                shaped.arm_reference(&model, mid).unwrap().joint,
            );
            for i in 1..4 {
                assert_eq!((a.q[i], a.qd[i], a.qdd[i]), (b.q[i], b.qd[i], b.qdd[i]));
            }
        }
    }
    assert!(
        after < 0.9 * before,
        "reaction {after} against the quintic's {before}"
    );
    let eps = 1e-9;
    for tm in &shaped.timing {
        for t in [tm.t_k, tm.t_pass_start, tm.t_pass_end, tm.t_return_end] {
            let (a, b) = (
                shaped.arm_reference(&model, t - eps).unwrap().joint,
                shaped.arm_reference(&model, t + eps).unwrap().joint,
            );
            assert!((a.q - b.q).norm() < 1e-7, "q jumps at {t}");
            assert!((a.qd - b.qd).norm() < 1e-6, "q̇ jumps at {t}");
            assert!((a.qdd - b.qdd).norm() < 1e-6, "q̈ jumps at {t}");
        }
    }
    for k in &shaped.k[1..] {
        let j = shaped.arm_reference(&model, k.t).unwrap().joint;
        assert!(
            (j.q - shaped.q_carry).norm() < 1e-9 && j.qd.norm() < 1e-9,
            "{}",
            k.name
        );
    }
}

/// `[stage1] passes = "long_sides"`: the crib's ends get no pass and the arm rests in its
/// carry pose over their whole edges (K2 → K3, K4 → K5), so that no blend swings the turret
/// in the ends' corners; the lap, K1…K5 and the long sides' arm reference are the four-pass
/// plan's.
#[test]
fn long_side_passes_rest_the_arm_in_carry_over_the_ends() {
    use firetwin::plan::{LayoutConfig, PassSides};
    let model = model();
    let four = plan_20a(&model, ChassisStart::FromRest);
    let cfg = Stage1Config {
        layout: LayoutConfig {
            passes: PassSides::LongSides,
            ..Default::default()
        },
        ..Default::default()
    };
    let long = Stage1Plan::new(&model, &CRIB_20A, &cfg).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(long.k, four.k);
    assert_eq!(
        (long.speed_mps, long.time_scale),
        (four.speed_mps, four.time_scale)
    );
    for i in [0, 2] {
        assert_eq!(long.timing[i], four.timing[i]);
    }
    assert!(!long.timing[1].sprayed && !long.timing[3].sprayed);
    let over_an_end = |t: f64| {
        (long.k[1].t..=long.k[2].t).contains(&t) || (long.k[3].t..=long.k[4].t).contains(&t)
    };
    let n = (long.duration() / 0.005).ceil() as usize;
    let mut carried = 0;
    for k in 0..=n {
        let t = (k as f64 * 0.005).min(long.duration());
        let a = long.arm_reference(&model, t).unwrap();
        if over_an_end(t) {
            assert_eq!(a.phase, ArmPhase::Carry, "t = {t}");
            let j = a.joint;
            assert!(
                j.q == long.q_carry && j.qd.norm() == 0.0 && j.qdd.norm() == 0.0,
                "t = {t}: {j:?}"
            );
            carried += 1;
        } else {
            let b = four.arm_reference(&model, t).unwrap();
            assert_eq!((a.phase, a.joint), (b.phase, b.joint), "t = {t}");
        }
    }
    // The two ends' edges, 2.42 s each on this crib.
    assert!(carried as f64 * 0.005 > 4.8, "{carried} samples in carry");
}

/// Refused on the fast plan and on the horseshoe, naming the key and the plan the user set.
#[test]
fn long_side_passes_are_refused_on_the_fast_plan_naming_the_key() {
    use firetwin::plan::{LayoutConfig, PassSides, PlanKind};
    let model = model();
    for (plan, name) in [(PlanKind::Fast, "fast"), (PlanKind::Horseshoe, "horseshoe")] {
        let cfg = Stage1Config {
            layout: LayoutConfig {
                plan,
                passes: PassSides::LongSides,
                ..Default::default()
            },
            ..Default::default()
        };
        let err = Stage1Plan::new(&model, &CRIB_20A, &cfg)
            .expect_err("refused")
            .to_string();
        assert!(err.contains("stage1.passes"), "{err}");
        assert!(err.contains(&format!("stage1.plan = \"{name}\"")), "{err}");
    }
}
