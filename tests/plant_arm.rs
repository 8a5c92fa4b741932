//! The arm in the physics plant against the robot model's own kinematics and dynamics
//! (`RobotModel::fk`, `ArmDynamics`, verified against Pinocchio): poses, the parallelogram,
//! gravity, the torque map and the joint limits.

mod plant_support;

use firetwin::robot::{ArmDynamics, RobotModel};
use firetwin::sim::{ArmCommand, InitialState, Plant, PlantConfig, SimError, TrackCommand};
use nalgebra::{Vector3, Vector4};
use plant_support::{model, ComputedTorque};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The chassis on a 2 m test stand: the arm swings freely without meeting the floor.
fn test_stand() -> PlantConfig {
    PlantConfig {
        chassis_fixed: true,
        stand_height_m: 2.0,
        ..PlantConfig::default()
    }
}

/// The nozzle point P in the world from the analytic model: frame {0} as the physics places
/// it (chassis pose × arm base) composed with `RobotModel::fk`.
fn fk_world(plant: &Plant, q: &Vector4<f64>) -> Vector3<f64> {
    (plant.arm_base_pose() * nalgebra::Point3::from(plant.model().fk(q))).coords
}

/// Random reachable arm poses: inside every joint limit and the ψ range with a 2° margin,
/// reproduced by the elbow-up IK from their own nozzle pose, with the wrist and the nozzle
/// at least 0.3 m above the ground.
fn random_reachable_poses(model: &RobotModel, n: usize, seed: u64) -> Vec<Vector4<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = model.q_bounds();
    let margin = 2.0 * DEG;
    let g = model.geometry;
    let base_z = model.chassis.arm_base[2];
    let mut out = Vec::new();
    while out.len() < n {
        let q = Vector4::from_fn(|i, _| rng.random_range(lo[i] + margin..hi[i] - margin));
        let psi = std::f64::consts::PI - (q[1] - q[2]);
        if !(psi > model.limits.psi_min + margin && psi < model.limits.psi_max - margin) {
            continue;
        }
        let p = model.fk(&q);
        let wrist_z = g.d1 + g.a2 * q[1].sin() + g.a3 * q[2].sin();
        if base_z + p.z < 0.3 || base_z + wrist_z < 0.3 {
            continue;
        }
        let Ok(back) = model.ik(&p, -q[3]) else {
            continue;
        };
        if (back - q).amax() > 1e-9 {
            continue;
        }
        out.push(q);
    }
    out
}

/// Orders the poses greedily by nearest neighbour (time-weighted by the joint speed
/// limits), so the moves between them stay short.
fn tour(
    model: &RobotModel,
    start: Vector4<f64>,
    mut poses: Vec<Vector4<f64>>,
) -> Vec<Vector4<f64>> {
    let qd = Vector4::from(model.limits.qd_max);
    let mut at = start;
    let mut out = Vec::new();
    while !poses.is_empty() {
        let (i, _) = poses
            .iter()
            .enumerate()
            .map(|(i, q)| (i, (q - at).component_div(&qd).amax()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("non-empty");
        at = poses.swap_remove(i);
        out.push(at);
    }
    out
}

/// Quintic rest-to-rest blend: position, velocity, acceleration factors at s = t / T.
fn quintic(s: f64, t_total: f64) -> (f64, f64, f64) {
    let s = s.clamp(0.0, 1.0);
    let p = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    let v = 30.0 * s * s * (1.0 - s) * (1.0 - s) / t_total;
    let a = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (t_total * t_total);
    (p, v, a)
}

struct HoldStats {
    max_err_target_mm: f64,
    max_err_measured_mm: f64,
    max_q_err_rad: f64,
    max_level_settled_deg: f64,
    max_level_moving_deg: f64,
    poses: usize,
    saturated_steps: usize,
}

/// Moves through `poses` with computed torque (quintic moves within the speed and torque
/// limits), holds each for `hold_s`, and compares the physics nozzle with the analytic FK.
fn visit(
    plant: &mut Plant,
    ctl: &ComputedTorque,
    poses: &[Vector4<f64>],
    hold_s: f64,
) -> HoldStats {
    let dt = plant.config().control_period_s;
    let qd_max = Vector4::from(plant.model().limits.qd_max);
    let tau_max = Vector4::from(plant.model().limits.tau_max);
    let mut stats = HoldStats {
        max_err_target_mm: 0.0,
        max_err_measured_mm: 0.0,
        max_q_err_rad: 0.0,
        max_level_settled_deg: 0.0,
        max_level_moving_deg: 0.0,
        poses: 0,
        saturated_steps: 0,
    };
    let mut from = plant.sense().q;
    for target in poses {
        let delta = target - from;
        // Quintic peaks: speed 1.875 Δ/T, acceleration 5.77 Δ/T². Keep them under 80 % of
        // the speed limits and under the acceleration half the actuator torque gives the
        // joint's largest inertia along the way (the other half is for gravity and coupling).
        let m_diag = ctl
            .dynamics
            .mass_matrix(&from)
            .diagonal()
            .sup(&ctl.dynamics.mass_matrix(target).diagonal());
        let a_max = (0.5 * tau_max).component_div(&m_diag);
        let t_speed = 1.875 * delta.component_div(&(0.8 * qd_max)).amax();
        let t_accel = (5.77 * delta.abs().component_div(&a_max)).amax().sqrt();
        let t_move = t_speed.max(t_accel).max(0.3);
        let steps = ((t_move + hold_s) / dt).round() as usize;
        for k in 0..steps {
            let t = (k + 1) as f64 * dt;
            let (p, v, a) = quintic(t / t_move, t_move);
            let cmd = ctl.command(
                plant.sense(),
                &(from + delta * p),
                &(delta * v),
                &(delta * a),
            );
            let r = plant
                .step(&cmd, &TrackCommand::default())
                .expect("plant step");
            if r.tau_saturated.iter().any(|s| *s) {
                stats.saturated_steps += 1;
            }
            let level = plant
                .link4_level_error_rad()
                .expect("articulated arm")
                .abs()
                / DEG;
            stats.max_level_moving_deg = stats.max_level_moving_deg.max(level);
        }
        let truth = plant.truth();
        let nozzle = truth.nozzle.translation.vector;
        let err = (nozzle - fk_world(plant, target)).norm() * 1e3;
        if err > 1.0 {
            println!(
                "pose {}: target {:?}, q {:?}, qd {:?}, move {t_move:.2} s, err {err:.2} mm",
                stats.poses,
                target.as_slice(),
                truth.q.as_slice(),
                truth.qd.as_slice()
            );
        }
        stats.max_err_target_mm = stats.max_err_target_mm.max(err);
        stats.max_err_measured_mm = stats
            .max_err_measured_mm
            .max((nozzle - fk_world(plant, &truth.q)).norm() * 1e3);
        stats.max_q_err_rad = stats.max_q_err_rad.max((truth.q - target).amax());
        let level = plant
            .link4_level_error_rad()
            .expect("articulated arm")
            .abs()
            / DEG;
        stats.max_level_settled_deg = stats.max_level_settled_deg.max(level);
        stats.poses += 1;
        from = *target;
    }
    stats
}

fn report(name: &str, s: &HoldStats) {
    println!(
        "{name}: {} poses; nozzle vs FK(q target) max {:.4} mm, vs FK(q measured) max {:.4} mm; \
         |q − q target| max {:.2e} rad; link 4 level max {:.5}° settled, {:.5}° while moving; \
         {} steps with a saturated torque",
        s.poses,
        s.max_err_target_mm,
        s.max_err_measured_mm,
        s.max_q_err_rad,
        s.max_level_settled_deg,
        s.max_level_moving_deg,
        s.saturated_steps
    );
}

/// 200 random reachable poses on the test stand (chassis fixed): the nozzle of the physics
/// matches the analytic FK within 1 mm and link 4 stays level within 0.1°, also while the arm
/// moves between the poses.
#[test]
fn arm_held_at_200_random_poses_matches_fk_on_the_test_stand() {
    let model = model();
    let mut plant = Plant::new(&model, &test_stand(), &InitialState::default()).unwrap();
    let ctl = ComputedTorque::new(&model, 25.0);
    let poses = tour(
        &model,
        plant.sense().q,
        random_reachable_poses(&model, 200, 7),
    );
    let s = visit(&mut plant, &ctl, &poses, 0.3);
    report("test stand", &s);
    assert_eq!(s.poses, 200);
    assert!(
        s.max_err_target_mm < 1.0,
        "nozzle {:.4} mm from FK(q target)",
        s.max_err_target_mm
    );
    assert!(
        s.max_err_measured_mm < 1.0,
        "nozzle {:.4} mm from FK(q)",
        s.max_err_measured_mm
    );
    assert!(
        s.max_level_settled_deg < 0.1,
        "link 4 off level by {:.4}°",
        s.max_level_settled_deg
    );
    assert!(
        s.max_level_moving_deg < 0.1,
        "link 4 off level by {:.4}° while moving",
        s.max_level_moving_deg
    );
}

/// The same on the ground: the chassis rests on its tracks and rocks as the arm swings, so
/// the FK is composed with the chassis pose the physics gives (pitch and roll included).
#[test]
fn arm_held_at_random_poses_matches_fk_with_the_chassis_on_the_ground() {
    let model = model();
    let mut plant = Plant::new(&model, &PlantConfig::default(), &InitialState::default()).unwrap();
    let ctl = ComputedTorque::new(&model, 25.0);
    let poses = tour(
        &model,
        plant.sense().q,
        random_reachable_poses(&model, 25, 11),
    );
    let s = visit(&mut plant, &ctl, &poses, 0.3);
    report("on the ground", &s);
    let tilt = (plant.chassis_pose().rotation * Vector3::z()).angle(&Vector3::z());
    println!("chassis tilt at the end: {:.4}°", tilt / DEG);
    assert!(
        s.max_err_target_mm < 1.0,
        "nozzle {:.4} mm from FK(q target)",
        s.max_err_target_mm
    );
    assert!(
        s.max_err_measured_mm < 1.0,
        "nozzle {:.4} mm from FK(q)",
        s.max_err_measured_mm
    );
    assert!(
        s.max_level_moving_deg < 0.1,
        "link 4 off level by {:.4}°",
        s.max_level_moving_deg
    );
}

/// Open-loop: the gravity torque G(q0) of ArmDynamics alone holds the arm (no feedback). Any
/// mismatch between Rapier's link inertials and the model's shows up as drift. A static pose
/// held open loop is an unstable equilibrium where the links lean over their joints, and
/// round-off then grows as e^{λt}. Rapier's f32 state carries ≈ 1e-7 rad of round-off, so
/// poses are tested where the model's own linearised dynamics (eigenvalues of M⁻¹ ∂G/∂q)
/// amplify it by less than 2000× in 2 s: at most ≈ 0.5 mm at the 2.5 m reach, from round-off.
#[test]
fn gravity_torque_alone_holds_static_poses() {
    let model = model();
    let dynamics = ArmDynamics::new(&model, 0.0);
    let config = test_stand();
    let candidates = [
        Vector4::new(0.0, 60.0 * DEG, -20.0 * DEG, -30.0 * DEG), // the default start
        Vector4::new(0.3, 1.0, -0.3, -0.5),
        Vector4::new(0.0, 1.5, 0.1, -1.0),
        Vector4::new(-1.2, 0.8, -0.3, -0.8),
        Vector4::new(2.5, 1.9, -0.2, -1.3),
        Vector4::new(1.0, 0.4, -1.2, -0.2),
        Vector4::new(0.5, 1.3, 0.0, -1.1),
        Vector4::new(-0.6, 1.7, 0.15, -1.4),
    ];
    let mut tested = 0;
    for q0 in candidates {
        let growth = open_loop_growth_rate(&dynamics, &q0);
        let amplification = (2.0 * growth).exp();
        if amplification > 2000.0 {
            println!(
                "q0 = {:?}: skipped, open loop amplifies {amplification:.1e}× in 2 s",
                q0.as_slice()
            );
            continue;
        }
        let initial = InitialState {
            q_rad: q0.into(),
            ..InitialState::default()
        };
        let mut plant = Plant::new(&model, &config, &initial).unwrap();
        let p0 = plant.truth().nozzle.translation.vector;
        let tau = dynamics.gravity_torque(&q0);
        let mut max_drift: f64 = 0.0;
        for _ in 0..2000 {
            plant
                .step(&ArmCommand { tau }, &TrackCommand::default())
                .unwrap();
            max_drift = max_drift.max((plant.truth().nozzle.translation.vector - p0).norm());
        }
        println!(
            "q0 = {:?}: nozzle drift {:.4} mm over 2 s (open-loop amplification {amplification:.1})",
            q0.as_slice(),
            max_drift * 1e3
        );
        assert!(
            max_drift < 1e-3,
            "drift {:.4} mm at q0 = {q0:?}",
            max_drift * 1e3
        );
        tested += 1;
    }
    assert!(tested >= 4, "only {tested} poses were testable");
}

/// Largest real eigenvalue of the open-loop linearisation M δq̈ = −∂G/∂q δq (1/s).
fn open_loop_growth_rate(dynamics: &ArmDynamics, q: &Vector4<f64>) -> f64 {
    let h = 1e-6;
    let mut dg = nalgebra::Matrix4::zeros();
    for j in 0..4 {
        let mut e = Vector4::zeros();
        e[j] = h;
        dg.set_column(
            j,
            &((dynamics.gravity_torque(&(q + e)) - dynamics.gravity_torque(&(q - e))) / (2.0 * h)),
        );
    }
    let a = -dynamics.mass_matrix(q).try_inverse().expect("M invertible") * dg;
    a.complex_eigenvalues()
        .iter()
        .map(|l| {
            if l.im.abs() < 1e-9 * (1.0 + l.re.abs()) && l.re > 0.0 {
                l.re.sqrt()
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

/// The physics and the reduced model agree on the dynamics: from rest at q0, the same
/// open-loop torque history (gravity plus a sine on every joint) drives both; Rapier's
/// trajectory follows an RK4 integration of M q̈ + C q̇ + G = τ. Halving the physics step
/// halves the difference: what remains is the integrator's first-order error, not a model
/// mismatch.
#[test]
fn arm_dynamics_match_the_reduced_model() {
    let model = model();
    let dynamics = ArmDynamics::new(&model, 0.0);
    let q0 = Vector4::new(0.2, 1.1, -0.4, -0.9);
    let g0 = dynamics.gravity_torque(&q0);
    let tau = |t: f64| {
        g0 + Vector4::new(
            150.0 * (6.0 * t).sin(),
            60.0 * (5.0 * t).sin(),
            50.0 * (7.0 * t).sin(),
            0.3 * (9.0 * t).sin(),
        )
    };
    let horizon = 0.4;
    // Reference: RK4 at 0.1 ms with the torque of each control period held (zero-order hold).
    let reference = |period: f64| {
        let (mut q, mut qd) = (q0, Vector4::zeros());
        let n = (horizon / period).round() as usize;
        let sub = 20;
        let h = period / sub as f64;
        let f = |q: &Vector4<f64>, qd: &Vector4<f64>, u: &Vector4<f64>| {
            dynamics.acceleration(q, qd, u).expect("M invertible")
        };
        for k in 0..n {
            let u = tau(k as f64 * period);
            for _ in 0..sub {
                let k1 = (qd, f(&q, &qd, &u));
                let k2 = (
                    qd + k1.1 * h / 2.0,
                    f(&(q + k1.0 * h / 2.0), &(qd + k1.1 * h / 2.0), &u),
                );
                let k3 = (
                    qd + k2.1 * h / 2.0,
                    f(&(q + k2.0 * h / 2.0), &(qd + k2.1 * h / 2.0), &u),
                );
                let k4 = (qd + k3.1 * h, f(&(q + k3.0 * h), &(qd + k3.1 * h), &u));
                q += (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) * h / 6.0;
                qd += (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1) * h / 6.0;
            }
        }
        q
    };
    let physics = |substeps: u32| {
        let config = PlantConfig {
            substeps,
            ..test_stand()
        };
        let initial = InitialState {
            q_rad: q0.into(),
            ..InitialState::default()
        };
        let mut plant = Plant::new(&model, &config, &initial).unwrap();
        let n = (horizon / config.control_period_s).round() as usize;
        for k in 0..n {
            let cmd = ArmCommand {
                tau: tau(k as f64 * config.control_period_s),
            };
            let report = plant.step(&cmd, &TrackCommand::default()).unwrap();
            assert!(!report.tau_saturated.iter().any(|s| *s), "torque saturated");
        }
        plant.truth().q
    };
    let q_ref = reference(1e-3);
    let moved = (q_ref - q0).amax();
    // The model has no joint limits: the motion must stay well inside them.
    model
        .limits
        .check(&q_ref)
        .expect("the reference stays inside the limits");
    let e1 = (physics(1) - q_ref).amax();
    let e4 = (physics(4) - q_ref).amax();
    println!(
        "open loop over {horizon} s: joints moved up to {moved:.3} rad; physics − model: \
         {e1:.2e} rad at 1 ms, {e4:.2e} rad at 0.25 ms"
    );
    assert!(
        moved > 0.05,
        "the test torque hardly moves the arm ({moved} rad)"
    );
    assert!(e1 < 0.02 * moved, "1 ms physics differs by {e1:.2e} rad");
    assert!(
        e4 < 0.5 * e1,
        "the difference does not shrink with the step: {e1:.2e} → {e4:.2e}"
    );
}

/// Each paper-coordinate torque drives its own coordinate as the model says: from rest at
/// q0 with gravity compensated, a torque step on one motor gives the joint accelerations
/// M⁻¹ e_i Δτ (sign, magnitude and the cross-coupling to the other joints).
#[test]
fn each_motor_torque_produces_the_modelled_acceleration() {
    let model = model();
    let dynamics = ArmDynamics::new(&model, 0.0);
    let q0 = Vector4::new(0.4, 0.9, -0.5, -0.7);
    let config = PlantConfig {
        substeps: 4,
        ..test_stand()
    };
    let m_inv = dynamics.mass_matrix(&q0).try_inverse().unwrap();
    for (i, dtau) in [60.0, 200.0, 150.0, 3.0].into_iter().enumerate() {
        let initial = InitialState {
            q_rad: q0.into(),
            ..InitialState::default()
        };
        let mut plant = Plant::new(&model, &config, &initial).unwrap();
        let mut tau = dynamics.gravity_torque(&q0);
        tau[i] += dtau;
        let n = 5;
        for _ in 0..n {
            plant
                .step(&ArmCommand { tau }, &TrackCommand::default())
                .unwrap();
        }
        let qdd = plant.truth().qd / (n as f64 * config.control_period_s);
        let expected = m_inv.column(i) * dtau;
        let err = (qdd - expected).amax() / expected.amax();
        println!(
            "motor {i}: q̈ = {:?}, model {:?}, rel. error {err:.2e}",
            qdd.as_slice(),
            expected.as_slice()
        );
        assert!(err < 0.02, "motor {i}: q̈ {qdd:?} vs model {expected:?}");
    }
}

/// Rapier enforces the joint limits: driven into each limit by its motor at full torque
/// while computed torque holds the other joints, every coordinate stops at its limit (θ2 by
/// joint_b, ψ by joint_d, θ3 by motor D's stops, θ4 by joint_g). Rapier's limits act at the
/// velocity level once a joint has crossed its limit, so a joint that hits a limit at speed
/// overruns it by at most one step of travel (|q̇| dt) before being pushed back; held against
/// the stop by the motor's full torque it sits within one step of that torque's acceleration
/// (|M⁻¹ τ_max| dt²) of the stop. Torques above the actuator limits are clamped and reported.
#[test]
fn joint_limits_hold_and_torques_saturate() {
    let model = model();
    let config = test_stand();
    let dt = config.control_period_s;
    let ctl = ComputedTorque::new(&model, 25.0);
    let slack = 0.01 * DEG;
    let (lo, hi) = model.q_bounds();
    let tau_max = Vector4::from(model.limits.tau_max);
    // (start pose, motor, direction, the limit that must stop it). Which limit stops the
    // motion first follows from the limits: e.g. raising θ3 from (θ2, θ3) = (0.3, −0.6)
    // reaches ψ = 165° at θ3 = 0.04, before θ3's own 15.5°.
    let cases: [(Vector4<f64>, usize, f64, &str); 8] = [
        (
            Vector4::new(0.0, 2.0, 0.0, -0.5),
            1,
            1.0,
            "θ2 upper (joint_b)",
        ),
        (
            Vector4::new(0.0, 0.2, -0.9, -0.5),
            1,
            -1.0,
            "θ2 lower (joint_b)",
        ),
        (
            Vector4::new(0.0, 0.3, -0.6, -0.5),
            2,
            1.0,
            "ψ upper (joint_d)",
        ),
        (
            Vector4::new(0.0, 1.8, -0.6, -0.5),
            2,
            -1.0,
            "ψ lower (joint_d)",
        ),
        (
            Vector4::new(0.0, 1.2, -0.6, -0.5),
            2,
            1.0,
            "θ3 upper (motor D's stop)",
        ),
        (
            Vector4::new(0.0, 0.45, -1.5, -0.5),
            2,
            -1.0,
            "θ3 lower (motor D's stop)",
        ),
        (
            Vector4::new(0.0, 1.0, -0.3, -1.0),
            3,
            1.0,
            "θ4 upper (joint_g)",
        ),
        (
            Vector4::new(0.0, 1.0, -0.3, -0.5),
            3,
            -1.0,
            "θ4 lower (joint_g)",
        ),
    ];
    for (q0, motor, sign, what) in cases {
        let initial = InitialState {
            q_rad: q0.into(),
            ..InitialState::default()
        };
        let mut plant = Plant::new(&model, &config, &initial).unwrap();
        let mut over = Vector4::<f64>::zeros(); // worst overrun past a θ limit (rad)
        let mut speed = Vector4::<f64>::zeros(); // fastest |q̇| seen
        let mut psi_over: f64 = 0.0;
        for _ in 0..800 {
            let mut tau = ctl.hold(plant.sense(), &q0).tau;
            tau[motor] = sign * 10.0 * tau_max[motor]; // far beyond the actuator
            let r = plant
                .step(&ArmCommand { tau }, &TrackCommand::default())
                .unwrap();
            assert!(
                r.tau_saturated[motor],
                "{what}: the command was not flagged as saturated"
            );
            assert_eq!(
                r.tau_applied[motor],
                sign * tau_max[motor],
                "{what}: applied torque"
            );
            let s = plant.sense();
            for i in 1..4 {
                over[i] = over[i].max(lo[i] - s.q[i]).max(s.q[i] - hi[i]);
                speed[i] = speed[i].max(s.qd[i].abs());
            }
            let psi = std::f64::consts::PI - (s.q[1] - s.q[2]);
            psi_over = psi_over
                .max(model.limits.psi_min - psi)
                .max(psi - model.limits.psi_max);
        }
        let q = plant.sense().q;
        let psi = std::f64::consts::PI - (q[1] - q[2]);
        // One step of the full torque's acceleration, per coordinate.
        let kick = (ctl
            .dynamics
            .mass_matrix(&q)
            .try_inverse()
            .unwrap()
            .column(motor)
            * tau_max[motor])
            .abs()
            * dt
            * dt;
        let rest_bound = |i: usize| kick[i] + slack;
        let psi_rest_bound = kick[1] + kick[2] + slack;
        // The limit that was to stop the motion is active at the end.
        let stop = |k: usize| if sign > 0.0 { hi[k] } else { lo[k] };
        let active = if what.starts_with("θ2") {
            (q[1] - stop(1)).abs()
        } else if what.starts_with("θ3") {
            (q[2] - stop(2)).abs()
        } else if what.starts_with("θ4") {
            (q[3] - stop(3)).abs()
        } else if sign > 0.0 {
            (psi - model.limits.psi_max).abs()
        } else {
            (psi - model.limits.psi_min).abs()
        };
        println!(
            "{what}: at the stop to {:.4}° (one step of full torque: {:?}°); worst overrun θ {:?}° \
             (one step at the fastest speed: {:?}°), ψ {:.4}°",
            active / DEG,
            (kick / DEG).map(|v| (v * 1e4).round() / 1e4).as_slice(),
            (over / DEG).map(|v| (v * 1e3).round() / 1e3).as_slice(),
            (speed * dt / DEG).map(|v| (v * 1e3).round() / 1e3).as_slice(),
            psi_over / DEG
        );
        let stop_bound = if what.starts_with('ψ') {
            psi_rest_bound
        } else {
            rest_bound(if what.starts_with("θ2") {
                1
            } else if what.starts_with("θ3") {
                2
            } else {
                3
            })
        };
        assert!(
            active < stop_bound,
            "{what}: ends {:.4}° from its stop",
            active / DEG
        );
        for i in 1..4 {
            let at_rest = (lo[i] - q[i]).max(q[i] - hi[i]);
            assert!(
                at_rest < rest_bound(i),
                "{what}: θ{} rests {:.4}° past a limit",
                i + 1,
                at_rest / DEG
            );
            let allowed = 1.5 * speed[i] * dt + slack;
            assert!(
                over[i] < allowed,
                "{what}: θ{} overran its limit by {:.3}°",
                i + 1,
                over[i] / DEG
            );
        }
        let psi_rest = (model.limits.psi_min - psi).max(psi - model.limits.psi_max);
        assert!(
            psi_rest < psi_rest_bound,
            "{what}: ψ rests {:.4}° past its limit",
            psi_rest / DEG
        );
        assert!(
            psi_over < slack + 1.5 * (speed[1] + speed[2]) * dt,
            "{what}: ψ overran by {:.3}°",
            psi_over / DEG
        );
    }
}

#[test]
fn initial_pose_outside_the_limits_is_refused() {
    let model = model();
    let initial = InitialState {
        q_rad: [0.0, 2.6, 0.0, -0.5],
        ..InitialState::default()
    };
    match Plant::new(&model, &PlantConfig::default(), &initial) {
        Err(SimError::InitialState { field, problem }) => {
            assert_eq!(field, "q_rad");
            assert!(problem.contains("θ2"), "{problem}");
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("an out-of-limits pose was accepted"),
    }
}

#[test]
fn non_finite_commands_are_refused() {
    let model = model();
    let mut plant = Plant::new(&model, &PlantConfig::default(), &InitialState::default()).unwrap();
    let bad = ArmCommand {
        tau: Vector4::new(0.0, f64::NAN, 0.0, 0.0),
    };
    assert!(matches!(
        plant.step(&bad, &TrackCommand::default()),
        Err(SimError::NonFiniteCommand { .. })
    ));
    let bad_tracks = TrackCommand {
        left_mps: f64::INFINITY,
        right_mps: 0.0,
    };
    assert!(matches!(
        plant.step(&ArmCommand::default(), &bad_tracks),
        Err(SimError::NonFiniteCommand { .. })
    ));
}
