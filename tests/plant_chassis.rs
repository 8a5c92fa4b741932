//! The tracked chassis in the physics plant: straight driving, skid-steer turning against an
//! independent Coulomb-friction prediction, slip on a slippery floor, and the drive's force
//! limit.

mod plant_support;

use firetwin::sim::{
    ArmMode, InitialState, Obstacle, Plant, PlantConfig, StepReport, TrackCommand,
};
use nalgebra::{Vector3, Vector4};
use plant_support::{coulomb_skid_steer, model, run_holding, ComputedTorque};

const G: f64 = 9.81;

/// The drive tests below are written for a 2 m/s² ramp (0.44 s to 0.88 m/s, measurement
/// windows inside it); the drive model does not depend on the value.
fn ramp_2_mps2() -> PlantConfig {
    PlantConfig {
        track_max_accel_mps2: 2.0,
        ..PlantConfig::default()
    }
}

fn robot_mass() -> f64 {
    model()
        .urdf
        .links
        .iter()
        .map(|l| l.inertial.mass.value)
        .sum()
}

/// A plant with the arm held at the default pose by computed torque, and a closure that
/// steps it with a track command.
struct Rig {
    plant: Plant,
    ctl: ComputedTorque,
    q0: Vector4<f64>,
}

impl Rig {
    fn new(config: PlantConfig) -> Self {
        let model = model();
        let initial = InitialState::default();
        Self {
            plant: Plant::new(&model, &config, &initial).unwrap(),
            ctl: ComputedTorque::new(&model, 20.0),
            q0: Vector4::from(initial.q_rad),
        }
    }

    fn step(&mut self, left: f64, right: f64) -> StepReport {
        let cmd = self.ctl.hold(self.plant.sense(), &self.q0);
        self.plant
            .step(
                &cmd,
                &TrackCommand {
                    left_mps: left,
                    right_mps: right,
                },
            )
            .unwrap()
    }

    fn settle(&mut self, seconds: f64) {
        let n = (seconds / self.plant.config().control_period_s) as usize;
        run_holding(
            &mut self.plant,
            &self.ctl,
            &self.q0,
            &TrackCommand::default(),
            n,
        );
    }
}

/// Commanded 0.88 m/s (the paper's chassis speed) from rest on dry ground: the belts ramp at
/// the drive's 2 m/s² and the chassis follows them without slipping (2 m/s² < μ g), reaching
/// 0.88 m/s within 1 % by 0.6 s and holding it within 1 % for 5 s, straight.
#[test]
fn straight_line_reaches_and_holds_0_88_mps() {
    let mut rig = Rig::new(ramp_2_mps2());
    rig.settle(0.3);
    let t0 = rig.plant.time();
    let x0 = rig.plant.sense().chassis.x;
    let (mut worst_speed, mut worst_gap, mut worst_lateral, mut worst_w): (f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0);
    let (mut belt_at_0_2, mut reference_at_0_2) = (0.0, 0.0);
    while rig.plant.time() - t0 < 5.6 - 1e-9 {
        let r = rig.step(0.88, 0.88);
        let s = *rig.plant.sense();
        let t = rig.plant.time() - t0;
        if (t - 0.2).abs() < 1e-9 {
            belt_at_0_2 = s.track_speeds_mps[0];
            reference_at_0_2 = r.track_reference_mps[0];
        }
        if t >= 0.6 {
            worst_speed = worst_speed.max((s.chassis.v - 0.88).abs() / 0.88);
            worst_lateral = worst_lateral.max(s.chassis_v_lateral_mps.abs());
            worst_w = worst_w.max(s.chassis.w.abs());
        }
        worst_gap = worst_gap.max((s.track_speeds_mps[0] - s.chassis.v).abs());
    }
    let s = rig.plant.sense();
    // Trapezoidal speed profile: 0.22 s of the 0.44 s ramp are lost.
    let expected_x = 0.88 * (5.6 - 0.22);
    let travelled = s.chassis.x - x0;
    println!(
        "straight: at 0.2 s reference {reference_at_0_2:.4} m/s, belt {belt_at_0_2:.4} m/s; after 0.6 s speed within {:.3} %, \
         lateral ≤ {worst_lateral:.2e} m/s, |w| ≤ {worst_w:.2e} rad/s; belt − body ≤ \
         {worst_gap:.4} m/s; travelled {travelled:.4} m (trapezoid {expected_x:.4} m); heading \
         {:.4}°",
        worst_speed * 100.0,
        s.chassis.phi.to_degrees()
    );
    assert!(
        (reference_at_0_2 - 0.4).abs() < 1e-9,
        "ramp: {reference_at_0_2} m/s at 0.2 s"
    );
    // The belt lags the ramp only by the servo taking up the traction (its stiff gain).
    assert!(
        (belt_at_0_2 - 0.4).abs() < 0.01 * 0.4,
        "belt at 0.2 s: {belt_at_0_2} m/s"
    );
    assert!(
        worst_speed < 0.01,
        "speed off by {:.3} %",
        worst_speed * 100.0
    );
    assert!(
        worst_gap < 0.01,
        "the tracks slipped on dry ground: {worst_gap} m/s"
    );
    assert!(
        worst_lateral < 1e-3 && worst_w < 1e-3,
        "the chassis did not go straight"
    );
    assert!(s.chassis.phi.abs() < 0.1f64.to_radians(), "heading drifted");
    assert!(
        (travelled - expected_x).abs() < 0.02,
        "travelled {travelled} m"
    );
}

/// Steady skid-steer motion against the quasi-static Coulomb prediction
/// ([`coulomb_skid_steer`]): the twist that balances the friction of every track station,
/// computed from the stations' positions, the normal loads the physics puts on them and the
/// belt speeds alone. Ideal (slip-free) skid steering would turn at w = (v_r − v_l)/gauge; the
/// stations must also scrub sideways, and the moment that scrubbing resists with is balanced only
/// by longitudinal slip, which Coulomb's law predicts. Tolerance 2 %: the prediction is
/// quasi-static and leaves out inertial forces, the centripetal pull on the arm and the
/// chassis turning about a point off their centres of mass (m w² r ≈ 2 % of the friction
/// at 0.6 rad/s).
#[test]
fn skid_steer_matches_the_coulomb_prediction() {
    let gauge = model().chassis.track_gauge;
    let mut turn_in_place = None;
    for (mu, left, right) in [(0.7, -0.5, 0.5), (0.3, -0.5, 0.5), (0.7, 0.3, 0.7)] {
        let mut rig = Rig::new(PlantConfig {
            ground_friction: mu,
            ..ramp_2_mps2()
        });
        rig.settle(0.3);
        let dt = rig.plant.config().control_period_s;
        for _ in 0..(2.5 / dt) as usize {
            rig.step(left, right);
        }
        // Average over one second of steady motion.
        let n = (1.0 / dt) as usize;
        let (mut u, mut v, mut w) = (0.0, 0.0, 0.0);
        let mut loads = Vec::new();
        for _ in 0..n {
            rig.step(left, right);
            let s = rig.plant.sense();
            u += s.chassis.v / n as f64;
            v += s.chassis_v_lateral_mps / n as f64;
            w += s.chassis.w / n as f64;
            let stations = rig.plant.track_stations();
            loads.resize(stations.len(), 0.0);
            for (l, st) in loads.iter_mut().zip(&stations) {
                *l += st.ground_force_n.z / n as f64;
            }
        }
        let belts = rig.plant.sense().track_speeds_mps;
        let stations: Vec<_> = rig
            .plant
            .track_stations()
            .iter()
            .zip(&loads)
            .map(|(st, n)| (st.layout.centre.x, st.layout.centre.y, *n, belts[st.side]))
            .collect();
        let predicted = coulomb_skid_steer(&stations);
        let ideal = (belts[1] - belts[0]) / gauge;
        println!(
            "μ = {mu}, tracks ({left}, {right}) m/s: physics u {u:.4} m/s, v {v:.4} m/s, \
             w {w:.4} rad/s; Coulomb u {:.4}, v {:.4}, w {:.4}; slip-free w {ideal:.4}",
            predicted.x, predicted.y, predicted.z
        );
        assert!(
            (w - predicted.z).abs() < 0.02 * predicted.z.abs(),
            "yaw rate {w:.4} vs Coulomb {:.4}",
            predicted.z
        );
        assert!(
            (u - predicted.x).abs() < 0.02 * (left.abs() + right.abs()) / 2.0,
            "forward speed {u:.4} vs Coulomb {:.4}",
            predicted.x
        );
        // Slip is substantial: the prediction is far from the kinematic rate.
        assert!(
            w < 0.85 * ideal,
            "w {w} is hardly below the slip-free {ideal}"
        );
        if left == -right {
            match turn_in_place {
                None => turn_in_place = Some(w),
                // Rigid Coulomb friction: the steady turn does not depend on μ.
                Some(w_other) => assert!(
                    (w - w_other).abs() < 0.02 * w_other,
                    "turn in place at μ = {mu}: {w} vs {w_other}"
                ),
            }
        }
    }
}

/// On a slippery floor (μ = 0.1) the belts, ramping at 2 m/s², run ahead of the chassis,
/// which can accelerate at most at μ g: the slip shows as a measured gap between track speed
/// and body speed, of the size Coulomb friction predicts; on dry ground there is none.
#[test]
fn low_friction_slip_shows_as_a_gap_between_track_and_body_speed() {
    let mut gaps = Vec::new();
    for mu in [0.1, 0.7] {
        let mut rig = Rig::new(PlantConfig {
            ground_friction: mu,
            ..ramp_2_mps2()
        });
        rig.settle(0.3);
        let dt = rig.plant.config().control_period_s;
        let mut worst_gap: f64 = 0.0;
        let mut v_at = [0.0; 2];
        let (t_a, t_b) = (0.1, 0.4); // inside the ramp, while the belt is still faster
        for k in 1..=(2.0 / dt) as usize {
            rig.step(0.88, 0.88);
            let s = rig.plant.sense();
            worst_gap = worst_gap.max(s.track_speeds_mps[0] - s.chassis.v);
            let t = k as f64 * dt;
            if (t - t_a).abs() < 1e-9 {
                v_at[0] = s.chassis.v;
            }
            if (t - t_b).abs() < 1e-9 {
                v_at[1] = s.chassis.v;
            }
        }
        let accel = (v_at[1] - v_at[0]) / (t_b - t_a);
        let v_end = rig.plant.sense().chassis.v;
        println!(
            "μ = {mu}: body acceleration while the belts ramp {accel:.4} m/s² (μ g = {:.4}), \
             largest belt − body gap {worst_gap:.4} m/s, speed after 2 s {v_end:.4} m/s",
            mu * G
        );
        if mu < 0.5 {
            // All stations slide forward: friction μ N over the whole weight, a = μ g.
            assert!(
                (accel - mu * G).abs() < 0.03 * mu * G,
                "slipping acceleration {accel}"
            );
            // The belt reaches 0.88 m/s at 0.44 s; the body is then at μ g · 0.44 s.
            let predicted_gap = 0.88 - mu * G * 0.44;
            assert!(
                (worst_gap - predicted_gap).abs() < 0.05 * predicted_gap,
                "gap {worst_gap} vs {predicted_gap}"
            );
        } else {
            assert!((accel - 2.0).abs() < 0.04, "gripping acceleration {accel}");
        }
        assert!(
            (v_end - 0.88).abs() < 0.01 * 0.88,
            "speed after 2 s: {v_end}"
        );
        gaps.push(worst_gap);
    }
    assert!(gaps[1] < 0.01, "dry ground slipped by {} m/s", gaps[1]);
}

/// The drive's force limit: with 300 N per track the motors cannot follow the 2 m/s² ramp;
/// they saturate and the robot accelerates at 2 F / (M + 2 m_b), whatever the ramp asks. Each
/// motor's force spins up its belt (inertia m_b on the belt's own degree of freedom, the
/// belt's mass being in M) and passes the rest to the ground: F − m_b a per track, the
/// gripping belt accelerating with the chassis; the robot takes M a = 2 (F − m_b a).
#[test]
fn track_force_limit_caps_the_acceleration() {
    let config = PlantConfig {
        track_max_force_n: 300.0,
        ..ramp_2_mps2()
    };
    let belts = 2.0 * config.track_belt_mass_kg;
    let predicted = 2.0 * config.track_max_force_n / (robot_mass() + belts);
    let mut rig = Rig::new(config);
    rig.settle(0.3);
    let dt = rig.plant.config().control_period_s;
    let mut v = Vec::new();
    let mut limited = 0;
    let mut mean_force = 0.0;
    let n = (0.6 / dt) as usize;
    for k in 0..n {
        let r = rig.step(0.88, 0.88);
        if r.track_force_limited == [true, true] {
            limited += 1;
        }
        if k >= (0.1 / dt) as usize {
            mean_force += (r.track_force_n[0] + r.track_force_n[1]) / 2.0 / (n as f64 - 0.1 / dt);
        }
        v.push(rig.plant.sense().chassis.v);
    }
    let accel = (v[(0.5 / dt) as usize] - v[(0.1 / dt) as usize]) / 0.4;
    println!(
        "force-limited start: acceleration {accel:.4} m/s² (predicted {predicted:.4}), \
         mean motor force {mean_force:.1} N, belts held back in {limited} of {n} steps"
    );
    assert!(
        (accel - predicted).abs() < 0.03 * predicted,
        "acceleration {accel} vs {predicted}"
    );
    assert!(
        (mean_force - 300.0).abs() < 0.03 * 300.0,
        "motor force {mean_force}"
    );
    // After the first 0.03 s (the belt trails its 2 m/s² reference by 1 cm/s) the
    // limit holds both belts back.
    assert!(
        limited > n * 9 / 10,
        "the force limit held the belts back in only {limited} steps"
    );
}

/// Driving into the test-fire object. When the motors are weaker than the grip (800 N per
/// track against μ N ≈ 1300 N) the chassis stops at the crib and the belts stall; when they
/// are stronger (2500 N) the tracks spin on the spot at the commanded speed. In both cases the
/// chassis stops at the crib's face.
#[test]
fn pushing_against_the_crib_stalls_or_spins_the_tracks() {
    // A 20A crib across the path, its near face 2.75 m ahead of the chassis centre.
    let crib = Obstacle::class_a_crib(20, [3.0, 0.0], std::f64::consts::FRAC_PI_2);
    let face = crib.center_m[0] - crib.half_extents_m[1];
    let half_length = model().chassis.track_length / 2.0;
    for (force, stalls) in [(800.0, true), (2500.0, false)] {
        let config = PlantConfig {
            arm: ArmMode::Absent,
            track_max_force_n: force,
            obstacles: vec![crib],
            ..ramp_2_mps2()
        };
        let mut plant = Plant::new(&model(), &config, &InitialState::default()).unwrap();
        let cmd = TrackCommand {
            left_mps: 0.5,
            right_mps: 0.5,
        };
        let mut last = None;
        let mut mean_force = [0.0; 2];
        let n = 6000;
        for k in 0..n {
            let r = plant.step(&Default::default(), &cmd).unwrap();
            if k >= n - 500 {
                for (mean, f) in mean_force.iter_mut().zip(r.track_force_n) {
                    *mean += f / 500.0;
                }
            }
            last = Some(r);
        }
        let r = last.unwrap();
        let s = plant.sense();
        let front = s.chassis.x + half_length;
        println!(
            "motors {force} N: chassis front at {front:.4} m (crib face {face:.4} m), speed \
             {:.4} m/s, belts {:?} m/s, motor force over the last 0.5 s {:?} N, limited {:?}",
            s.chassis.v, s.track_speeds_mps, mean_force, r.track_force_limited
        );
        assert!(
            (front - face).abs() < 0.01,
            "the chassis stopped at {front}, the crib is at {face}"
        );
        assert!(
            s.chassis.v.abs() < 0.005,
            "the chassis still moves: {} m/s",
            s.chassis.v
        );
        if stalls {
            assert_eq!(r.track_force_limited, [true, true]);
            assert!(
                s.track_speeds_mps.iter().all(|v| v.abs() < 0.02),
                "belts did not stall"
            );
            // The motors push the crib with their limit.
            assert!(
                mean_force.iter().all(|f| (f - force).abs() < 0.03 * force),
                "motor force {mean_force:?}"
            );
        } else {
            assert_eq!(r.track_force_limited, [false, false]);
            // The tracks spin at the command, the ground's friction (μ N ≈ 1300 N per track)
            // being below the motors' limit.
            assert!(
                s.track_speeds_mps
                    .iter()
                    .all(|v| (v - 0.5).abs() < 0.01 * 0.5),
                "belts slowed"
            );
            assert!(
                mean_force.iter().all(|f| *f < force),
                "motor force {mean_force:?}"
            );
        }
    }
}

/// The stations' loads at rest balance the robot's weight and its moments (statics: the
/// loads sum to M g and their moment about the centre of mass vanishes), and, equal linear
/// springs under a rigid chassis, they are an affine function of the stations' positions.
/// While the robot turns, every loaded station's friction is antiparallel to the belt's slip
/// there (Coulomb's maximal dissipation, to 1e-6 rad) and μ N where the slip exceeds the
/// regularisation speed.
#[test]
fn station_loads_balance_the_weight_and_friction_opposes_the_slip() {
    let model = model();
    let mass = robot_mass();
    let config = PlantConfig {
        arm: ArmMode::Welded,
        ..ramp_2_mps2()
    };
    let mut plant = Plant::new(&model, &config, &InitialState::default()).unwrap();
    let law = plant.contact_law();
    println!("contact law {law:?}");
    let mut checked = 0;
    for k in 0..3000 {
        let cmd = if k < 1000 {
            TrackCommand::default()
        } else {
            TrackCommand {
                left_mps: -0.4,
                right_mps: 0.6,
            }
        };
        plant.step(&Default::default(), &cmd).unwrap();
        let stations = plant.track_stations();
        if k == 999 {
            // The robot's centre of mass from the URDF links' poses and inertials.
            let poses = plant.link_poses();
            let com = model
                .urdf
                .links
                .iter()
                .map(|l| {
                    let at = poses[&l.name]
                        * nalgebra::Point3::from(Vector3::from(l.inertial.origin.xyz.0));
                    at.coords * l.inertial.mass.value
                })
                .sum::<Vector3<f64>>()
                / mass;
            let force: Vector3<f64> = stations.iter().map(|s| s.ground_force_n).sum();
            let moment: Vector3<f64> = stations
                .iter()
                .map(|s| (s.centre - com).cross(&s.ground_force_n))
                .sum();
            let weight = mass * G;
            let arm = model.chassis.track_length / 2.0;
            println!(
                "at rest: ground force {force:?} N (weight {weight:.1} N), moment about the \
                 centre of mass {moment:?} N·m"
            );
            assert!(
                (force.z - weight).abs() < 0.005 * weight,
                "load {}",
                force.z
            );
            assert!(
                force.xy().norm() < 0.005 * weight,
                "friction at rest {force:?}"
            );
            assert!(
                moment.norm() < 0.005 * weight * arm,
                "the loads do not balance the moments: {moment:?}"
            );
            // Affine in (x, y): least squares through every station, residual ≪ the loads.
            let rows: Vec<[f64; 3]> = stations
                .iter()
                .map(|s| [1.0, s.layout.centre.x, s.layout.centre.y])
                .collect();
            let a = nalgebra::DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j]);
            let b = nalgebra::DVector::from_iterator(
                stations.len(),
                stations.iter().map(|s| s.ground_force_n.z),
            );
            let fit = a.clone().svd(true, true).solve(&b, 1e-12).unwrap();
            let residual = (a * fit - &b).amax();
            println!(
                "loads {:?} N, affine fit residual {residual:.3} N",
                b.as_slice()
            );
            assert!(residual < 1e-3 * weight / stations.len() as f64);
        }
        if k >= 1500 {
            for s in &stations {
                let normal = s.ground_force_n.z;
                let friction = s.ground_force_n - Vector3::z() * normal;
                if normal <= 0.0 || s.slip_mps.norm() < 1e-6 {
                    continue;
                }
                let angle = (-s.slip_mps).angle(&friction);
                assert!(
                    angle < 1e-6,
                    "friction {friction:?} vs slip {:?}",
                    s.slip_mps
                );
                if s.slip_mps.norm() > law.slip_epsilon_mps {
                    let mu = config.ground_friction;
                    assert!((friction.norm() - mu * normal).abs() < 1e-9 * normal);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "only {checked} sliding stations checked");
}

/// A low-friction patch (μ = 0.1) on dry ground (μ = 0.7) under the chassis: while it stands on
/// the patch it slips as on a floor of μ = 0.1 (a = μ g); beside the patch it grips.
#[test]
fn a_friction_patch_under_the_tracks_slips_like_a_slippery_floor() {
    for (offset, expect) in [(0.0, 0.1 * G), (10.0, 2.0)] {
        let mut rig = Rig::new(PlantConfig {
            ground_friction: 0.7,
            friction_patches: vec![firetwin::sim::FrictionPatch {
                center_m: [offset, 0.0],
                yaw_rad: 0.3,
                half_extents_m: [2.5, 2.5],
                friction: 0.1,
            }],
            ..ramp_2_mps2()
        });
        rig.settle(0.3);
        let dt = rig.plant.config().control_period_s;
        let (t_a, t_b) = (0.1, 0.4);
        let mut v_at = [0.0; 2];
        for k in 1..=(0.5 / dt) as usize {
            rig.step(0.88, 0.88);
            let t = k as f64 * dt;
            for (i, ta) in [t_a, t_b].into_iter().enumerate() {
                if (t - ta).abs() < 1e-9 {
                    v_at[i] = rig.plant.sense().chassis.v;
                }
            }
        }
        let accel = (v_at[1] - v_at[0]) / (t_b - t_a);
        println!("patch at x = {offset}: acceleration {accel:.4} m/s²");
        assert!(
            (accel - expect).abs() < 0.04 * expect,
            "{accel} vs {expect}"
        );
    }
}
