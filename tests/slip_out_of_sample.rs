//! The slip model outside the grid it was fitted on (steady circles at 0.3–1.0 m/s and
//! R 0.6–4 m), within the robot's rated speed: a tighter circle (R 0.5 m at 0.5 m/s), a wider
//! one (R 8 m at 0.88 m/s) and a figure-eight, driven open loop on the Rapier plant with the
//! model's own track speeds. docs/track-theory.md reports the same figures
//! (`firetwin track-theory`).

use firetwin::mission::{physics, Mission};
use firetwin::sim::track_report::{check_slip, out_of_sample_paths, SlipCheck};

fn checks() -> Vec<SlipCheck> {
    let m = Mission::prepare(std::path::Path::new("scenarios/class_20a.toml")).unwrap();
    let slip = m
        .scenario
        .robot
        .slip
        .expect("the scenario names a slip model");
    let model = physics::actuated_model(&m);
    let config = physics::plant_config(&m);
    out_of_sample_paths()
        .iter()
        .map(|p| check_slip(&model, &config, &m.stage1.q_carry(), &slip, p).unwrap())
        .collect()
}

/// Bounds. The fit explains its own grid to 2.9 mm/s rms (12.4 mm/s at worst) in the
/// sideways speed; a steady circle outside the grid in (v, w) is held to 5 mm/s, and its yaw
/// rate (the model's inverse kinematics) to 2 % of the one asked. The figure-eight adds what
/// the steady-state model cannot know: the yaw rate reversing in 0.5 s (the belts follow at
/// their 4 m/s² drive limit, the sideslip lags by ≈ 0.1 s), so its rms is held to the
/// circles' 5 mm/s but its worst instant, at the reversal, to 30 mm/s, and its yaw-rate
/// error to 0.02 rad/s rms (3 % of the loops' 0.625 rad/s) and 0.15 rad/s at worst.
#[test]
fn the_slip_model_predicts_circles_and_a_figure_eight_outside_its_grid() {
    let c = checks();
    let (tight, wide, eight) = (&c[0], &c[1], &c[2]);
    eprintln!("{c:#?}");
    for (name, circle, w) in [("R 0.5 m", tight, 1.0), ("R 8 m", wide, 0.11)] {
        assert!(
            circle.lateral_max_mps < 0.005,
            "{name}: sideways speed error {} m/s",
            circle.lateral_max_mps
        );
        assert!(
            circle.yaw_max_radps < 0.02 * w,
            "{name}: yaw-rate error {} rad/s",
            circle.yaw_max_radps
        );
    }
    // The drift is there to predict: outwards, tens of mm/s on the tight circle.
    assert!(tight.lateral_mean_mps < -0.03, "{}", tight.lateral_mean_mps);
    assert!(eight.lateral_rms_mps < 0.005, "{}", eight.lateral_rms_mps);
    assert!(eight.lateral_max_mps < 0.03, "{}", eight.lateral_max_mps);
    assert!(eight.yaw_rms_radps < 0.02, "{}", eight.yaw_rms_radps);
    assert!(eight.yaw_max_radps < 0.15, "{}", eight.yaw_max_radps);
}
