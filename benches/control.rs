//! Cost of the controllers and of the model-only loop.
//!     cargo bench --bench control

use criterion::{criterion_group, criterion_main, Criterion};
use firetwin::control::{ArmSmc, ArmSmcGains, ChassisSmc, ChassisSmcGains, SpeedIntegrator};
use firetwin::control_loop::{Actuation, Plant};
use firetwin::modelsim::{model_plant, run_model_only, ModelRunConfig};
use firetwin::plan::{Footprint, Stage1Config, Stage1Plan};
use firetwin::robot::{ArmDynamics, RobotModel};
use std::hint::black_box;

const CRIB_20A: Footprint = Footprint::Rectangle {
    half_x: 1.0,
    half_y: 0.25,
};

fn model() -> RobotModel {
    RobotModel::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/urdf/fire_manipulator.urdf"
    ))
    .expect("shipped URDF")
}

fn controllers(c: &mut Criterion) {
    let model = model();
    let plan = Stage1Plan::new(&model, &CRIB_20A, &Stage1Config::default()).unwrap();
    // Mid-pass on side 1: the arm reference comes from the IK, the chassis is cruising.
    let t = 0.5 * (plan.timing[0].t_pass_start + plan.timing[0].t_pass_end);
    let dynamics = ArmDynamics::new(&model, 0.0);
    let arm = ArmSmc::new(ArmSmcGains::default()).unwrap();
    let reference = plan.arm_reference(&model, t).unwrap().joint;
    let q = reference.q + nalgebra::Vector4::new(1e-3, -2e-3, 1e-3, 5e-3);
    let qd = reference.qd * 0.98;
    c.bench_function("arm SMC update (Eq. 7, with M, C, G)", |b| {
        b.iter(|| {
            arm.update(
                &dynamics,
                black_box(&q),
                black_box(&qd),
                black_box(&reference),
            )
        })
    });
    let chassis = ChassisSmc::new(ChassisSmcGains::default()).unwrap();
    let cref = plan.chassis_reference(t);
    let mut state = firetwin::control::ChassisState {
        x: cref.x - 0.01,
        y: cref.y + 0.005,
        phi: cref.phi - 0.01,
        v: cref.v * 0.99,
        w: cref.w,
    };
    state.w += 0.01;
    c.bench_function("chassis SMC update (Eq. 8-10)", |b| {
        b.iter(|| chassis.update(black_box(&state), black_box(&cref)))
    });
    c.bench_function("arm reference (trajectory I: IK + exact q̇, q̈)", |b| {
        b.iter(|| plan.arm_reference(&model, black_box(t)))
    });
    c.bench_function("chassis reference (trajectory II)", |b| {
        b.iter(|| plan.chassis_reference(black_box(t)))
    });
    // The anticipated sideslip at a corner entry (K2's transition), with the shipped slip
    // model: 60 chassis references and 240 slip-model evaluations.
    let slip = firetwin::sim::identify::SlipFile::parse(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/urdf/fire_manipulator.slip.toml"
        ))
        .expect("shipped slip model"),
    )
    .expect("valid slip model");
    let entry = plan.k[1].t + 0.1;
    let ahead = |tau: f64| plan.chassis_reference(tau);
    c.bench_function("anticipated sideslip (0.6 s ahead in 10 ms steps)", |b| {
        b.iter(|| {
            firetwin::control::SideslipFeedForward::anticipating(
                &slip,
                black_box(entry),
                firetwin::control_loop::ANTICIPATION_HORIZON_S,
                firetwin::control_loop::ANTICIPATION_STEP_S,
                &ahead,
            )
        })
    });
}

fn model_only(c: &mut Criterion) {
    let model = model();
    let plan = Stage1Plan::new(&model, &CRIB_20A, &Stage1Config::default()).unwrap();
    let cfg = ModelRunConfig::default();
    let dynamics = ArmDynamics::new(&model, 0.0);
    let arm = ArmSmc::new(cfg.control.arm_smc).unwrap();
    let chassis = ChassisSmc::new(cfg.control.chassis_smc).unwrap();
    let t = 0.5 * (plan.timing[0].t_pass_start + plan.timing[0].t_pass_end);
    let gauge = model.chassis.track_gauge;
    c.bench_function(
        "model-only control period (refs + both SMCs + RK4 step)",
        |b| {
            b.iter_batched(
                || model_plant(&model, &plan, &cfg).unwrap(),
                |mut plant| {
                    let sensed = plant.sense();
                    let cref = plan.chassis_reference(t);
                    let aref = plan.arm_reference(&model, t).unwrap();
                    let ch = chassis.update(&sensed.chassis, &cref);
                    let tau = arm
                        .update(&dynamics, &sensed.q, &sensed.qd, &aref.joint)
                        .tau;
                    let tracks =
                        SpeedIntegrator::start(&sensed.chassis).step(ch.accel, 1e-3, gauge);
                    plant.step(
                        &Actuation {
                            tau,
                            chassis_accel: ch.accel,
                            tracks,
                        },
                        1e-3,
                    );
                    plant
                },
                criterion::BatchSize::SmallInput,
            )
        },
    );
    let mut group = c.benchmark_group("model-only run");
    group.sample_size(10);
    group.bench_function("Stage I 20A, 15.3 s simulated at 1 kHz", |b| {
        b.iter(|| run_model_only(&model, &CRIB_20A, &Stage1Config::default(), &cfg).unwrap())
    });
    group.finish();
}

criterion_group!(benches, controllers, model_only);
criterion_main!(benches);
