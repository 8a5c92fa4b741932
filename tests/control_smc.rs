//! The sliding-mode laws on their own: Eq. 7 against the arm model, Eq. 10 against Eq. 9 and
//! Eq. 11, gains, track speeds, the chattering meter.

use nalgebra::Vector4;
use proptest::prelude::*;

use firetwin::control::{
    sat, ArmSmc, ArmSmcGains, ChassisSmc, ChassisSmcGains, ChassisState, ChatterMeter,
    ControlError, SideslipFeedForward, SlipModel, SpeedIntegrator, TrackSpeeds, TwistLoop,
    TwistLoopGains,
};
use firetwin::control_loop::LoopError;
use firetwin::modelsim::{Disturbances, ModelRunConfig};
use firetwin::plan::{ChassisReference, Footprint, JointReference, Stage1Config, Stage1Plan};
use firetwin::robot::{ArmDynamics, RobotModel, DEFAULT_URDF};

fn model() -> RobotModel {
    RobotModel::load(DEFAULT_URDF).expect("shipped URDF loads")
}

fn plan_20a(model: &RobotModel) -> Stage1Plan {
    let crib = Footprint::Rectangle {
        half_x: 1.0,
        half_y: 0.25,
    };
    Stage1Plan::new(model, &crib, &Stage1Config::default()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// With the plant equal to the model, Eq. 7 makes ṡ = −K sat(s/Φ) exactly.
    #[test]
    fn arm_law_gives_the_reaching_law(
        q in prop::array::uniform4(-0.3..0.3f64), qd in prop::array::uniform4(-1.0..1.0f64),
        er in prop::array::uniform4(-0.05..0.05f64), erd in prop::array::uniform4(-0.3..0.3f64),
        qdd_r in prop::array::uniform4(-2.0..2.0f64), sign in proptest::bool::ANY,
        payload in 0.0..20.0f64,
    ) {
        let model = model();
        let dynamics = ArmDynamics::new(&model, payload);
        let mut gains = ArmSmcGains::default();
        if sign {
            gains.boundary_layer = [0.0; 4];
        }
        let smc = ArmSmc::new(gains).unwrap();
        // Around a pose inside the limits (θ2 = 100°, θ3 = −10°, θ4 = −60°).
        let q = Vector4::new(1.5, 1.745, -0.175, -1.05) + Vector4::from(q);
        let qd = Vector4::from(qd);
        let reference = JointReference {
            q: q + Vector4::from(er),
            qd: qd + Vector4::from(erd),
            qdd: Vector4::from(qdd_r),
        };
        let out = smc.update(&dynamics, &q, &qd, &reference);
        let qdd = dynamics.acceleration(&q, &qd, &out.tau).unwrap();
        let lambda = Vector4::from(gains.lambda);
        let s_dot = (reference.qdd - qdd) + lambda.component_mul(&(reference.qd - qd));
        for i in 0..4 {
            let expected = -gains.k[i] * sat(out.s[i], gains.boundary_layer[i]);
            prop_assert!((s_dot[i] - expected).abs() < 1e-8, "joint {}: ṡ {} vs {}", i, s_dot[i], expected);
        }
    }
}

/// Propagates the chassis by `h` (negative: backwards) with constant accelerations, RK4.
fn propagate(x: &ChassisState, accel: [f64; 2], h: f64) -> ChassisState {
    let n = 20;
    let dt = h / n as f64;
    let f = |s: [f64; 5]| {
        [
            s[3] * s[2].cos(),
            s[3] * s[2].sin(),
            s[4],
            accel[0],
            accel[1],
        ]
    };
    let mut s = [x.x, x.y, x.phi, x.v, x.w];
    for _ in 0..n {
        let k1 = f(s);
        let k2 = f(std::array::from_fn(|i| s[i] + 0.5 * dt * k1[i]));
        let k3 = f(std::array::from_fn(|i| s[i] + 0.5 * dt * k2[i]));
        let k4 = f(std::array::from_fn(|i| s[i] + dt * k3[i]));
        s = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    ChassisState {
        x: s[0],
        y: s[1],
        phi: s[2],
        v: s[3],
        w: s[4],
    }
}

/// Offsets the chassis from a reference by errors in the reference frame and a twist.
fn state_near(r: &ChassisReference, e: [f64; 3], dv: f64, dw: f64) -> ChassisState {
    let phi = r.phi - e[2];
    let (s, c) = phi.sin_cos();
    ChassisState {
        x: r.x - (c * e[0] - s * e[1]),
        y: r.y - (s * e[0] + c * e[1]),
        phi,
        v: r.v + dv,
        w: r.w + dw,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Eq. 10 applied to Eq. 9 gives Eq. 11: ṡ = −Q s − P sat(s/Φ) + f̃, with
    /// f̃1 = f1 − (e2 + l − c e1) f2 and f̃2 = (1 + e1) f2. ṡ is measured by finite differences
    /// of s along the real motion (the chassis under a − f, the reference along the plan).
    #[test]
    fn chassis_law_gives_eq_11(
        t_frac in 0.0..1.0f64, e1 in -0.05..0.05f64, e2 in -0.05..0.05f64, e3 in -0.05..0.05f64,
        dv in -0.2..0.2f64, dw in -0.2..0.2f64, f1 in -0.3..0.3f64, f2 in -0.3..0.3f64,
        offset in prop::sample::select(vec![0.0, 0.3]),
        sign_width in prop::sample::select(vec![0.0, 0.005]),
    ) {
        let model = model();
        let plan = plan_20a(&model);
        let gains = ChassisSmcGains { offset_l_m: offset, sign_width_e1_m: sign_width, ..Default::default() };
        let smc = ChassisSmc::new(gains).unwrap();
        // Anywhere in the run, ramps and curvature transitions included.
        let t = 0.05 + t_frac * (plan.duration() - 0.1);
        let r = plan.chassis_reference(t);
        let x = state_near(&r, [e1, e2, e3], dv, dw);
        let out = smc.update(&x, &r);
        let h = 1e-5;
        let actual = [out.accel[0] - f1, out.accel[1] - f2];
        let s_at = |dt: f64| {
            smc.update(&propagate(&x, actual, dt), &plan.chassis_reference(t + dt)).s
        };
        let (before, after) = (s_at(-h), s_at(h));
        let [e1, e2, _] = out.e;
        let sigma = out.e_dot[1] + gains.k2 * e2;
        // Skip draws that sit on a switching point of the law (ṡ is discontinuous there).
        let near = |x: f64, at: f64| (x - at).abs() < 1e-3;
        let [s1, s2] = out.s;
        let [phi1, phi2] = gains.boundary_layer;
        prop_assume!(!(near(s1, phi1) || near(s1, -phi1) || near(s2, phi2) || near(s2, -phi2)));
        prop_assume!(sigma.abs() > 1e-3 && e1.abs() > 1e-4);
        prop_assume!(!(near(e1, sign_width) || near(e1, -sign_width)));
        let c = sat(e1, sign_width) * sigma.signum();
        let f_eff = [f1 - (e2 + offset - c * e1) * f2, (1.0 + e1) * f2];
        let q = [gains.q1, gains.q2];
        let p = [gains.p1, gains.p2];
        for i in 0..2 {
            let numeric = (after[i] - before[i]) / (2.0 * h);
            let law = -q[i] * out.s[i] - p[i] * sat(out.s[i], gains.boundary_layer[i]) + f_eff[i];
            prop_assert!(
                (numeric - law).abs() < 2e-4 * (1.0 + law.abs()),
                "t = {} s{}: ṡ numeric {} vs Eq. 11 {}", t, i + 1, numeric, law
            );
        }
    }
}

#[test]
fn errors_are_those_of_fig_13() {
    let model = model();
    let plan = plan_20a(&model);
    let smc = ChassisSmc::new(ChassisSmcGains::default()).unwrap();
    let r = plan.chassis_reference(5.0);
    // On the reference: no error.
    let on = state_near(&r, [0.0; 3], 0.0, 0.0);
    let out = smc.update(&on, &r);
    assert!(
        out.e.iter().chain(&out.e_dot).all(|v| v.abs() < 1e-12),
        "{out:?}"
    );
    assert!(out.s.iter().all(|v| v.abs() < 1e-12));
    // T_z(φ) turns world differences into the chassis frame: e1 ahead, e2 to the left.
    let at_origin = ChassisReference {
        v: 0.88,
        ..Default::default()
    };
    let behind_right = ChassisState {
        x: -0.02,
        y: -0.01,
        ..Default::default()
    };
    let e = smc.update(&behind_right, &at_origin).e;
    assert!((e[0] - 0.02).abs() < 1e-15 && (e[1] - 0.01).abs() < 1e-15 && e[2] == 0.0);
    let facing_north = ChassisState {
        y: -0.02,
        phi: std::f64::consts::FRAC_PI_2,
        ..Default::default()
    };
    let e = smc.update(&facing_north, &at_origin).e;
    assert!((e[0] - 0.02).abs() < 1e-15 && e[1].abs() < 1e-15);
    assert!((e[2] + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // With the paper's l: the tracked point's reference moves at v_R − l w_R on a curve.
    let on_curve = plan.chassis_reference(plan.k[1].t);
    assert!(on_curve.w > 0.1, "K2 lies on a curve");
    let offset = ChassisSmc::new(ChassisSmcGains {
        offset_l_m: 0.3,
        ..Default::default()
    })
    .unwrap();
    let out = offset.update(&state_near(&on_curve, [0.0; 3], 0.0, 0.0), &on_curve);
    assert!(
        out.e.iter().chain(&out.e_dot).all(|v| v.abs() < 1e-12),
        "{out:?}"
    );
}

#[test]
fn p_must_dominate_the_disturbance() {
    let g = ChassisSmcGains::default();
    assert!(g.check_disturbance_bound([g.p1, g.p2]).is_ok());
    let err = g.check_disturbance_bound([g.p1 + 0.01, 0.0]).unwrap_err();
    assert!(matches!(
        err,
        ControlError::DisturbanceBound { index: 1, .. }
    ));
    assert!(err.to_string().contains("p1"), "{err}");
    // With l ≠ 0 the yaw disturbance leaks into s1: P1 ≥ f_m1 + |l| f_m2.
    let offset = ChassisSmcGains {
        offset_l_m: 0.5,
        ..g
    };
    assert!(offset.check_disturbance_bound([g.p1, g.p2]).is_err());
    assert!(offset
        .check_disturbance_bound([g.p1 - 0.5 * g.p2, g.p2])
        .is_ok());
    // A run whose declared disturbance exceeds P is refused before it starts.
    let cfg = ModelRunConfig {
        disturbances: Disturbances {
            chassis_max: [1.0, 0.1],
            ..Default::default()
        },
        ..Default::default()
    };
    let err = cfg.validate().unwrap_err();
    assert!(matches!(err, LoopError::Control(_)), "{err:?}");
}

#[test]
fn gains_come_from_toml_with_defaults_and_checks() {
    let arm: ArmSmcGains = toml::from_str("lambda = [10.0, 10.0, 10.0, 10.0]\n").unwrap();
    assert_eq!(arm.lambda, [10.0; 4]);
    assert_eq!(
        arm.k,
        ArmSmcGains::default().k,
        "missing keys take the defaults"
    );
    assert!(toml::from_str::<ArmSmcGains>("lamda = [1.0, 1.0, 1.0, 1.0]\n").is_err());
    let chassis: ChassisSmcGains = toml::from_str("q1 = 5.0\noffset_l_m = 0.1\n").unwrap();
    assert_eq!((chassis.q1, chassis.offset_l_m), (5.0, 0.1));
    assert!(toml::from_str::<ChassisSmcGains>("Q1 = 5.0\n").is_err());
    let bad = ArmSmcGains {
        k: [2.0, -1.0, 2.0, 2.0],
        ..Default::default()
    };
    // The gains name their own fields; the reader says where the table sits.
    let err = ArmSmc::new(bad).unwrap_err();
    assert!(err.to_string().starts_with("k[1] = -1"), "{err}");
    let err = err.in_section("arm.smc");
    assert!(err.to_string().starts_with("arm.smc.k[1] = -1"), "{err}");
    let bad = ChassisSmcGains {
        boundary_layer: [0.01, f64::NAN],
        ..Default::default()
    };
    let err = ChassisSmc::new(bad).unwrap_err();
    assert!(err.to_string().contains("boundary_layer[1]"), "{err}");
    // The defaults round-trip.
    let text = toml::to_string(&ChassisSmcGains::default()).unwrap();
    assert_eq!(
        toml::from_str::<ChassisSmcGains>(&text).unwrap(),
        ChassisSmcGains::default()
    );
}

#[test]
fn track_speeds_follow_the_skid_steer_kinematics() {
    let gauge = model().chassis.track_gauge;
    let t = TrackSpeeds::from_twist(0.88, 1.0, gauge);
    assert!((t.left - (0.88 - 0.525)).abs() < 1e-12 && (t.right - (0.88 + 0.525)).abs() < 1e-12);
    assert!((0.5 * (t.left + t.right) - 0.88).abs() < 1e-12);
    assert!(((t.right - t.left) / gauge - 1.0).abs() < 1e-12);
    let mut integ = SpeedIntegrator::start(&ChassisState {
        v: 0.5,
        w: 0.1,
        ..Default::default()
    });
    for _ in 0..1000 {
        integ.step([0.2, -0.1], 0.001, gauge);
    }
    assert!((integ.v - 0.7).abs() < 1e-12 && (integ.w - 0.0).abs() < 1e-12);
}

#[test]
fn chatter_meter_separates_chattering_from_motion() {
    let dt = 0.001;
    let mut smooth = ChatterMeter::new(dt);
    let mut flip = ChatterMeter::new(dt);
    for k in 0..2000 {
        let t = k as f64 * dt;
        smooth.push(100.0 * (2.0 * t).sin());
        flip.push(100.0 * (2.0 * t).sin() + if k % 2 == 0 { 3.0 } else { -3.0 });
    }
    let (s, f) = (smooth.result(), flip.result());
    assert!(s.alternation_rms < 1e-3, "{s:?}");
    assert!((f.alternation_rms - 3.0).abs() < 1e-2, "{f:?}");
    // ∫₀² |d/dt 100 sin 2t| dt = 100 (1 + 1 − sin 4), per second; the flips add 6 per sample.
    let expected = 100.0 * (2.0 - 4f64.sin()) / 2.0;
    assert!(
        (s.total_variation_per_s - expected).abs() < 0.5,
        "{s:?} vs {expected}"
    );
    assert!(f.total_variation_per_s > 5000.0);
}

/// The twist loop on a plant that turns slower than its tracks say (skid factor 1.66 where
/// the loop assumes 1.57, and a 10 % speed loss) and answers with a 50 ms lag: the measured
/// twist settles on the integrated command, which open-loop track speeds would miss by the
/// model's error.
#[test]
fn twist_loop_closes_on_the_measured_twist() {
    let gauge = model().chassis.track_gauge;
    let gains = TwistLoopGains::default();
    let mut state = ChassisState::default();
    let slip = SlipModel::no_slip(1.57 * gauge);
    let mut lp = TwistLoop::start(&state, gains, &slip);
    let (dt, tau) = (0.001, 0.05);
    for k in 0..3000 {
        // Ramp to 0.88 m/s and 1.02 rad/s (a trajectory II corner) at 1 m/s², 1 rad/s².
        let accel = if k < 1000 { [0.88, 1.02] } else { [0.0, 0.0] };
        let t = lp.step(accel, dt, &slip, &state, &SideslipFeedForward::default());
        let (v_ss, w_ss) = (
            0.9 * 0.5 * (t.left + t.right),
            (t.right - t.left) / (1.66 * gauge),
        );
        state.v += (v_ss - state.v) * dt / tau;
        state.w += (w_ss - state.w) * dt / tau;
    }
    assert!((state.v - 0.88).abs() < 1e-3, "v {}", state.v);
    assert!((state.w - 1.02).abs() < 1e-3, "w {}", state.w);
    assert!(lp
        .integral
        .iter()
        .zip(gains.i_max)
        .all(|(i, m)| i.abs() < m));
}

/// A change beyond the drives' acceleration limit is made at the limit, both tracks by the
/// same fraction, so the command keeps the wanted mix of speed and yaw rate.
#[test]
fn twist_loop_keeps_the_mix_at_the_drive_limit() {
    let gauge = model().chassis.track_gauge;
    let gains = TwistLoopGains::default();
    let state = ChassisState::default();
    let slip = SlipModel::no_slip(gauge);
    let mut lp = TwistLoop::start(&state, gains, &slip);
    let t = lp.step(
        [50.0, 100.0],
        0.001,
        &slip,
        &state,
        &SideslipFeedForward::default(),
    );
    let room = gains.track_accel_mps2 * 0.001;
    assert!(
        (t.left.abs().max(t.right.abs()) - room).abs() < 1e-12,
        "{t:?}"
    );
    let want = TrackSpeeds::from_twist(1.0, 2.0, gauge);
    assert!(
        (t.left / t.right - want.left / want.right).abs() < 1e-9,
        "{t:?}"
    );
}

/// Along the course: the heading turns by the sideslip, the speed is the one whose forward
/// part is measured, and the course turns at the yaw rate plus the sideslip's rate; no
/// sideslip leaves the state as it is.
#[test]
fn course_of_turns_heading_speed_and_rate_by_the_sideslip() {
    let x = ChassisState {
        phi: 0.3,
        v: 0.8,
        w: 1.0,
        ..Default::default()
    };
    assert_eq!(SideslipFeedForward::default().course_of(&x), x);
    let ff = SideslipFeedForward {
        angle: -0.11,
        rate: -0.25,
    };
    let c = ff.course_of(&x);
    assert!((c.phi - (0.3 - 0.11)).abs() < 1e-12);
    assert!((c.v - 0.8 / 0.11f64.cos()).abs() < 1e-12);
    assert!((c.w - 0.75).abs() < 1e-12);
}

/// `ChassisSmcGains::physics` follows its stated rule: reaching rate 1/(2.5 τ) for the Rapier
/// plant's τ = 0.1 s, error slopes an octave below it, the on-surface lateral dynamics
/// s² + (V + k3) s + k2 V critically damped at 0.88 m/s, boundary layers no stiffer than Q.
#[test]
fn physics_gains_follow_their_design_rule() {
    let g = ChassisSmcGains::physics();
    g.validate().expect("valid gains");
    let tau = 0.1;
    assert!((g.q1 - 1.0 / (2.5 * tau)).abs() < 1e-12 && g.q2 == g.q1);
    assert!(g.k1 == g.q1 / 2.0 && g.k3 == g.q1 / 2.0);
    let v = 0.88;
    let discriminant = (v + g.k3).powi(2) - 4.0 * g.k2 * v;
    assert!(discriminant.abs() < 1e-9, "discriminant {discriminant}");
    assert!((g.p1 / g.boundary_layer[0] - g.q1).abs() < 1e-9);
    assert!((g.p2 / g.boundary_layer[1] - g.q2).abs() < 1e-9);
    // The disturbance bounds of the model-only plant still hold.
    g.check_disturbance_bound(Disturbances::default().chassis_max)
        .expect("P ≥ f_m");
}

/// `[chassis.physics_smc]` in a scenario: the table is read into the physics run's gains
/// (the model-only gains untouched), an unknown key is refused, a bad gain is named there.
#[test]
fn scenario_physics_smc_table_reaches_the_physics_run() {
    use firetwin::mission::Mission;
    use firetwin::scenario::Scenario;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let base = std::fs::read_to_string(dir.join("class_20a.toml")).expect("shipped scenario");
    let file = dir.join("physics_smc_test.toml");
    let with = |table: &str| format!("{base}\n[chassis.physics_smc]\n{table}\n");
    let prepare = |text: &str| {
        let scenario = Scenario::parse(&file, text)?.validate(&file)?;
        Ok::<_, Box<dyn std::error::Error>>(Mission::from_parts(
            scenario,
            &file,
            RobotModel::load(DEFAULT_URDF)?,
        )?)
    };
    let m = prepare(&with("k1 = 3.0")).expect("a valid table");
    assert_eq!(m.physics_run_config.chassis_smc.k1, 3.0);
    assert_eq!(
        m.physics_run_config.chassis_smc.q1,
        ChassisSmcGains::physics().q1
    );
    assert_eq!(m.run_config.chassis_smc, ChassisSmcGains::default());
    let plain = prepare(&base).expect("the shipped scenario");
    assert_eq!(
        plain.physics_run_config.chassis_smc,
        ChassisSmcGains::physics()
    );
    let unknown = prepare(&with("kk = 1.0"))
        .err()
        .expect("unknown key refused");
    assert!(unknown.to_string().contains("kk"), "{unknown}");
    let bad = prepare(&with("q1 = -1.0"))
        .err()
        .expect("negative gain refused");
    assert!(bad.to_string().contains("chassis.physics_smc.q1"), "{bad}");
}

/// The anticipated sideslip on a corner entry (0.88 m/s, the yaw rate rising from 0 to
/// 1 rad/s over 0.5 s as a smoothstep) with a drift x_v = 0.12 |a_y|: the body's yaw rate
/// w_b = w_R − β̇ runs ahead of the path's while it rises (the drift grows as w², so there is
/// nothing to anticipate at w = 0), the drift is the one of the body's own yaw rate, and the
/// course it gives turns exactly at the reference's rate: d/dt β(v, w_b(t)) (by differences of
/// the returned angle) equals the returned β̇ = w_R − w_b.
#[test]
fn anticipated_sideslip_turns_the_body_first_and_keeps_the_course() {
    let mut slip = SlipModel::no_slip(1.05);
    slip.x_icr_m[2] = 0.12;
    let reference = |t: f64| {
        let u = ((t - 1.0) / 0.5).clamp(0.0, 1.0);
        let du = if (0.0..1.0).contains(&((t - 1.0) / 0.5)) {
            2.0
        } else {
            0.0
        };
        ChassisReference {
            t,
            v: 0.88,
            w: u * u * (3.0 - 2.0 * u),
            w_dot: du * 6.0 * u * (1.0 - u),
            ..ChassisReference::default()
        }
    };
    let ff = |t: f64| SideslipFeedForward::anticipating(&slip, t, 0.6, 0.001, &reference);
    // While the path's yaw rate rises, the body turns faster (w_b − w_R = −β̇ > 0).
    for t in [1.1, 1.2, 1.3] {
        let f = ff(t);
        assert!(f.rate < -0.02, "t {t}: w_b − w_R = {}", -f.rate);
        // The drift is the one of the body's own yaw rate, not of the path's.
        let w_b = reference(t).w - f.rate;
        assert!((f.angle - slip.sideslip(0.88, w_b)).abs() < 1e-9, "t {t}");
    }
    // Consistency: the angle's rate is the returned rate.
    for t in [0.9, 1.1, 1.25, 1.4, 1.6] {
        let h = 1e-3;
        let d_angle = (ff(t + h).angle - ff(t - h).angle) / (2.0 * h);
        assert!(
            (d_angle - ff(t).rate).abs() < 0.02 * (1.0 + ff(t).rate.abs()) + 1e-3,
            "t {t}: dβ/dt {d_angle} vs β̇ {}",
            ff(t).rate
        );
    }
    // On the arc the body turns at the path's rate and drifts as the model says.
    let steady = ff(2.5);
    assert!(steady.rate.abs() < 1e-6);
    assert!((steady.angle - slip.sideslip(0.88, 1.0)).abs() < 1e-9);
}
