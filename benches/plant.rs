//! Cost of one physics-plant step (1 kHz control period, one physics step) against bare
//! Rapier on the comparable model (`benches/comparable/`), at 4, 2 and 1 solver iterations (Rapier's
//! substeps), in one run:
//!     cargo bench --bench plant
//!
//! * `comparable (bare Rapier), N iterations`: `benches/comparable/rapier_model.rs`, a box
//!   chassis with box tracks on conveyor hooks and a 5-joint motorised arm as a multibody
//!   rooted on the chassis; no firetwin code.
//! * `plant, N iterations`: one `Plant::step` of the full robot on the ground (arm
//!   articulated) plus the gravity-and-PD arm command that keeps the arm at its pose
//!   (≈ 0.4 µs of `ArmDynamics::gravity_torque`); the tracks drive a slow circle so that the
//!   track force model (ground rays, normal loads, friction) and the belt solve all work.
//! * the plant with the arm welded, without the arm, and the arm on the test stand, at the
//!   default solver iterations.

use criterion::{criterion_group, criterion_main, Criterion};
use firetwin::robot::{ArmDynamics, RobotModel};
use firetwin::sim::{ArmCommand, ArmMode, InitialState, Plant, PlantConfig, TrackCommand};
use nalgebra::Vector4;
use std::time::Duration;

#[path = "comparable/rapier_model.rs"]
mod comparable;

fn model() -> RobotModel {
    RobotModel::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/urdf/fire_manipulator.urdf"
    ))
    .expect("shipped URDF")
}

fn plant_step(c: &mut Criterion) {
    let model = model();
    let dynamics = ArmDynamics::new(&model, 0.0);
    let initial = InitialState::default();
    let q0 = Vector4::from(initial.q_rad);
    let kp = Vector4::new(4e3, 8e3, 8e3, 100.0);
    let kd = Vector4::new(400.0, 800.0, 800.0, 1.0);
    let tracks = TrackCommand {
        left_mps: 0.5,
        right_mps: 0.6,
    };
    let default_iterations = PlantConfig::default().solver_iterations;
    let mut cases: Vec<(String, ArmMode, bool, u32)> = Vec::new();
    for it in [4, 2, 1] {
        cases.push((
            format!("plant, full robot on the ground, {it} iterations"),
            ArmMode::Articulated,
            false,
            it,
        ));
    }
    cases.push((
        format!("plant, arm welded to the chassis, {default_iterations} iterations"),
        ArmMode::Welded,
        false,
        default_iterations,
    ));
    cases.push((
        format!("plant, no arm, {default_iterations} iterations"),
        ArmMode::Absent,
        false,
        default_iterations,
    ));
    cases.push((
        format!("plant, arm on the test stand, {default_iterations} iterations"),
        ArmMode::Articulated,
        true,
        default_iterations,
    ));
    let mut group = c.benchmark_group("plant step");
    group.sample_size(30);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for it in [4usize, 2, 1] {
        let mut bare = comparable::Comparable::new(it);
        for _ in 0..500 {
            bare.step();
        }
        let (v, w) = bare.chassis_motion();
        assert!(
            v > 0.1 && w.abs() > 0.01,
            "the comparable model does not drive"
        );
        group.bench_function(format!("comparable (bare Rapier), {it} iterations"), |b| {
            b.iter(|| bare.step())
        });
    }
    for (name, arm, chassis_fixed, iterations) in cases {
        let config = PlantConfig {
            arm,
            chassis_fixed,
            stand_height_m: if chassis_fixed { 1.0 } else { 0.0 },
            solver_iterations: iterations,
            ..PlantConfig::default()
        };
        let mut plant = Plant::new(&model, &config, &initial).expect("plant");
        let dynamics = dynamics.clone();
        let step = move |plant: &mut Plant| {
            let s = plant.sense();
            let tau = dynamics.gravity_torque(&s.q) + kp.component_mul(&(q0 - s.q))
                - kd.component_mul(&s.qd);
            plant.step(&ArmCommand { tau }, &tracks).expect("step")
        };
        for _ in 0..500 {
            step(&mut plant);
        }
        group.bench_function(name, |b| b.iter(|| step(&mut plant)));
    }
    group.finish();
}

criterion_group!(benches, plant_step);
criterion_main!(benches);
