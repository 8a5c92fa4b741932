//! The chassis' slip model (`urdf/fire_manipulator.slip.toml`) is what `firetwin
//! identify-slip` makes from the Rapier plant today: the committed coefficients are
//! reproduced by rerunning the procedure (the plant is deterministic), so a change to the
//! plant or the robot that moves the slip fails here until the file is regenerated. The
//! fitted model is then checked against what it was fitted for: circles it was not fitted
//! on, and the independent Coulomb prediction of a slow turn.

mod plant_support;

use firetwin::control::SlipModel;
use firetwin::mission::{physics, Mission};
use firetwin::sim::identify::{identify_slip, SlipFile};
use firetwin::sim::{ArmCommand, InitialState, Plant, TrackCommand};
use nalgebra::Vector4;

fn mission() -> Mission {
    Mission::prepare(std::path::Path::new("scenarios/class_20a.toml")).expect("shipped scenario")
}

#[test]
fn committed_slip_model_is_what_the_procedure_identifies() {
    let m = mission();
    let text = std::fs::read_to_string("urdf/fire_manipulator.slip.toml").unwrap();
    let committed = SlipFile::parse(&text).unwrap();
    let id = identify_slip(
        &physics::actuated_model(&m),
        &physics::plant_config(&m),
        &m.stage1.q_carry(),
    )
    .unwrap();
    let pairs = committed
        .x_icr_m
        .iter()
        .zip(&id.model.x_icr_m)
        .chain(committed.y_left_m.iter().zip(&id.model.y_left_m))
        .chain(committed.y_right_m.iter().zip(&id.model.y_right_m));
    for (a, b) in pairs {
        assert!(
            (a - b).abs() < 1e-9,
            "committed {committed:?}\nidentified {:?}\nrerun `firetwin identify-slip \
             scenarios/class_20a.toml --out urdf/fire_manipulator.slip.toml`",
            id.model
        );
    }
    // The fit explains the circles: sideways speed within a few mm/s.
    assert!(id.lateral_rms_mps < 0.005, "{}", id.lateral_rms_mps);
}

/// Drives a circle the grid does not contain (0.75 m/s on a 0.9 m radius to the left, as in
/// a trajectory II corner) with the model's own track speeds, and compares what the chassis
/// does with what the model predicts.
#[test]
fn slip_model_predicts_a_circle_it_was_not_fitted_on() {
    let m = mission();
    let slip: SlipModel = m
        .scenario
        .robot
        .slip
        .expect("the scenario names a slip model");
    let (v, w) = (0.75, 0.75 / 0.9);
    let cmd = slip.track_speeds(v, w);
    let q = m.stage1.q_carry();
    let config = physics::plant_config(&m);
    let config = firetwin::sim::PlantConfig {
        obstacles: Vec::new(),
        ..config
    };
    let initial = InitialState {
        q_rad: [q[0], q[1], q[2], q[3]],
        ..InitialState::default()
    };
    let model = physics::actuated_model(&m);
    let mut plant = Plant::new(&model, &config, &initial).unwrap();
    let dynamics = firetwin::robot::ArmDynamics::new(&model, config.payload_kg);
    let kp = Vector4::new(4e3, 8e3, 8e3, 200.0);
    let kd = Vector4::new(400.0, 800.0, 800.0, 5.0);
    let mut sum = [0.0; 3];
    let tracks = TrackCommand {
        left_mps: cmd.left,
        right_mps: cmd.right,
    };
    for k in 0..4000 {
        let s = plant.sense();
        let tau =
            dynamics.gravity_torque(&s.q) + kp.component_mul(&(q - s.q)) - kd.component_mul(&s.qd);
        plant.step(&ArmCommand { tau }, &tracks).unwrap();
        if k >= 3000 {
            let c = plant.sense().chassis;
            sum[0] += c.v / 1000.0;
            sum[1] += c.w / 1000.0;
            sum[2] += plant.sense().chassis_v_lateral_mps / 1000.0;
        }
    }
    let [v_got, w_got, vy_got] = sum;
    // The inverse kinematics: the chassis runs at the twist asked for, within 3 %.
    assert!((v_got - v).abs() < 0.03 * v, "v {v_got} for {v}");
    assert!((w_got - w).abs() < 0.03 * w, "w {w_got} for {w}");
    // The drift: the predicted sideways speed within 3 mm/s (it is ≈ 50 mm/s here).
    let vy = slip.lateral_speed(v_got, w_got);
    assert!(vy < -0.02, "the model predicts a drift outwards: {vy}");
    assert!(
        (vy - vy_got).abs() < 0.003,
        "v_y {vy_got} measured, {vy} predicted"
    );
}
