//! Determinism and sensor noise: the same inputs and seed give bit-identical trajectories;
//! the noise has the configured statistics and comes only from the seed.

mod plant_support;

use firetwin::sim::{InitialState, Plant, PlantConfig, SensorNoise, Sensors, TrackCommand};
use nalgebra::Vector4;
use plant_support::{model, ComputedTorque};

fn noisy(seed: u64) -> PlantConfig {
    PlantConfig {
        seed,
        sensor_noise: SensorNoise {
            q_rad: 2e-4,
            qd_radps: 1e-3,
            chassis_xy_m: 2e-3,
            chassis_phi_rad: 1e-3,
            chassis_v_mps: 5e-3,
            chassis_w_radps: 2e-3,
            nozzle_m: 1e-3,
            track_mps: 5e-3,
        },
        ..PlantConfig::default()
    }
}

/// Every number of a reading, as bits.
fn bits(s: &Sensors) -> Vec<u64> {
    let c = &s.chassis;
    let n = s.nozzle.to_homogeneous();
    [s.time_s, c.x, c.y, c.phi, c.v, s.chassis_v_lateral_mps, c.w]
        .into_iter()
        .chain(s.q.iter().copied())
        .chain(s.qd.iter().copied())
        .chain(n.iter().copied())
        .chain(s.track_speeds_mps)
        .map(f64::to_bits)
        .collect()
}

/// 1.5 s of closed-loop driving and arm motion, the controllers fed the noisy readings:
/// the noise steers the trajectory, so the runs agree only if the noise does too.
fn run(config: &PlantConfig) -> (Vec<Vec<u64>>, Vec<Vec<u64>>, Vec<u64>) {
    let model = model();
    let initial = InitialState::default();
    let mut plant = Plant::new(&model, config, &initial).unwrap();
    let ctl = ComputedTorque::new(&model, 20.0);
    let q0 = Vector4::from(initial.q_rad);
    let (mut readings, mut truths) = (Vec::new(), Vec::new());
    for k in 0..1500 {
        let t = k as f64 * config.control_period_s;
        let q_d = q0 + Vector4::new(0.4 * t.sin(), 0.1 * t.sin(), -0.1 * t.sin(), 0.2 * t.sin());
        let qd_d = Vector4::new(0.4 * t.cos(), 0.1 * t.cos(), -0.1 * t.cos(), 0.2 * t.cos());
        let cmd = ctl.command(plant.sense(), &q_d, &qd_d, &Vector4::zeros());
        let s = plant.sense().chassis;
        let tracks = TrackCommand {
            left_mps: 0.3 - 0.5 * s.w,
            right_mps: 0.6 - 0.5 * s.w,
        };
        plant.step(&cmd, &tracks).unwrap();
        readings.push(bits(plant.sense()));
        truths.push(bits(&plant.truth()));
    }
    let poses = plant
        .link_poses()
        .values()
        .flat_map(|p| p.to_homogeneous().iter().copied().collect::<Vec<_>>())
        .map(f64::to_bits)
        .collect();
    (readings, truths, poses)
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    let a = run(&noisy(42));
    let b = run(&noisy(42));
    let first_difference = a.1.iter().zip(&b.1).position(|(x, y)| x != y);
    assert_eq!(
        first_difference, None,
        "the true states differ from step {first_difference:?}"
    );
    assert!(a.0 == b.0, "the readings differ");
    assert!(a.2 == b.2, "the final link poses differ");
    // Another seed: other readings from the first step, and so another trajectory.
    let c = run(&noisy(43));
    assert_ne!(a.0[0], c.0[0], "the seed does not reach the noise");
    assert_ne!(
        a.1.last(),
        c.1.last(),
        "the noise does not reach the controllers"
    );
}

#[test]
fn noise_has_the_configured_spread_and_is_off_by_default() {
    let model = model();
    let config = noisy(7);
    let sigma = config.sensor_noise;
    let mut plant = Plant::new(&model, &config, &InitialState::default()).unwrap();
    let ctl = ComputedTorque::new(&model, 20.0);
    let q0 = Vector4::from(InitialState::default().q_rad);
    let n = 2000;
    let mut errors: Vec<[f64; 4]> = Vec::new();
    for _ in 0..n {
        // Hold the arm on the true state, so the noise does not move the robot.
        let cmd = ctl.hold(&plant.truth(), &q0);
        plant.step(&cmd, &TrackCommand::default()).unwrap();
        let (r, t) = (plant.sense(), plant.truth());
        errors.push([
            r.q[1] - t.q[1],
            r.chassis.x - t.chassis.x,
            r.chassis.w - t.chassis.w,
            r.nozzle.translation.z - t.nozzle.translation.z,
        ]);
    }
    for (i, (name, expected)) in [
        ("θ2", sigma.q_rad),
        ("X", sigma.chassis_xy_m),
        ("w", sigma.chassis_w_radps),
        ("nozzle z", sigma.nozzle_m),
    ]
    .into_iter()
    .enumerate()
    {
        let mean = errors.iter().map(|e| e[i]).sum::<f64>() / n as f64;
        let sd = (errors.iter().map(|e| (e[i] - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        println!("{name}: noise mean {mean:.2e}, sd {sd:.3e} (configured {expected:.1e})");
        assert!(
            (sd - expected).abs() < 0.08 * expected,
            "{name}: sd {sd} vs {expected}"
        );
        assert!(
            mean.abs() < 4.0 * expected / (n as f64).sqrt(),
            "{name}: mean {mean}"
        );
    }

    let mut exact = Plant::new(&model, &PlantConfig::default(), &InitialState::default()).unwrap();
    for _ in 0..10 {
        let cmd = ctl.hold(exact.sense(), &q0);
        exact.step(&cmd, &TrackCommand::default()).unwrap();
        assert_eq!(bits(exact.sense()), bits(&exact.truth()));
    }
}
