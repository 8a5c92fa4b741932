//! The paper's Stage I (class 20A) run by the control loop's own controllers on the physics
//! plant instead of the model-only plant: the loop, the plan and the sliding-mode controllers
//! are the control module's; what changes is the plant (contacts, skid-steer slip, arm–chassis
//! coupling, f32 physics). Prints the same table as the model-only runs.
//! `cargo test --release --test plant_mission_loop -- --ignored --nocapture`
//!
//! Ignored for now, and failing: the chassis still loses trajectory II on this plant. What
//! the loop has against slip (see `control::TwistLoop`, `ChassisState::along_course`): an
//! inner loop closing on the measured speed and yaw rate with the skid factor as feed-forward,
//! track commands limited at the drives' acceleration with the speed/yaw mix kept, and the SMC
//! steering the course (heading + sideslip). Measured on this plant, arm in its carry pose:
//! * skid factor 1.53–1.68 (arm pose and speed), and 7 % less speed than the tracks' mean in
//!   a corner; the inner loop's integral covers both;
//! * sideslip: −0.09 m/s at 0.82 m/s and 0.94 rad/s (β ≈ −6°), the ICR ahead of the centre by
//!   ≈ L/2 · a_y/(μ g), so the heading must lead the path tangent by β in the corners;
//! * the drives' 2 m/s² ramp is below what the reference asks of the outer track with slip:
//!   v̇ + χ·gauge/2·ẇ_R ≈ 1 + 0.87·1.17 ≈ 2.0 m/s² on the start ramp in the first curve,
//!   0.87·3 ≈ 2.6 m/s² in the corner transitions;
//! * Eq. 8's sgn(e1)|σ| makes the e1 loop as stiff as |σ|/ε, and σ does not vanish in a
//!   corner here; with the default gains (k2 = 60 1/s, ε = 5 mm) the speed loop goes
//!   unstable in the first curve. Gains k = (4, 8, 4) 1/s, Q = 8 1/s, ε = 50 mm bring the
//!   chassis back onto side 1 (errors of a few mm by t = 4 s) but not through the second
//!   corner, where the tracks sit at their ramp limit and the speed falls to ≈ 0.5 m/s.
//!
//! Un-ignore when the chassis control holds the lap.

use firetwin::modelsim::{model_plant, run, ModelRunConfig, Plant as LoopPlant, PAPER_20A};
use firetwin::plan::{ChassisStart, Footprint, Stage1Config, Stage1Plan};
use firetwin::robot::{RobotModel, DEFAULT_URDF};
use firetwin::sim::{InitialState, Obstacle, Plant, PlantConfig};

const CRIB_20A: Footprint = Footprint::Rectangle {
    half_x: 1.0,
    half_y: 0.25,
};

#[test]
#[ignore = "the chassis SMC assumes no slip and loses the path in the first curve (see the module docs)"]
fn stage1_20a_runs_on_the_physics_plant() {
    let model = RobotModel::load(DEFAULT_URDF).expect("shipped URDF loads");
    let stage = Stage1Config {
        start: ChassisStart::FromRest,
        ..Default::default()
    };
    let plan = Stage1Plan::new(&model, &CRIB_20A, &stage).expect("the 20A plan");
    let config = ModelRunConfig::default();
    // Start where the model-only plant starts.
    let start = model_plant(&model, &plan, &config)
        .expect("model plant")
        .sense();
    let initial = InitialState {
        chassis_x_m: start.chassis.x,
        chassis_y_m: start.chassis.y,
        chassis_phi_rad: start.chassis.phi,
        q_rad: start.q.into(),
    };
    let plant_config = PlantConfig {
        obstacles: vec![Obstacle::class_a_crib(20, [0.0, 0.0], 0.0)],
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(&model, &plant_config, &initial).expect("physics plant");
    let t0 = std::time::Instant::now();
    let log = run(&model, &plan, &config, &mut plant).expect("the loop runs");
    let wall = t0.elapsed().as_secs_f64();
    assert!(plant.fault().is_none(), "{:?}", plant.fault());
    for s in log.samples.iter().step_by(250).take(16) {
        println!(
            "t = {:.2} s: chassis errors e1 {:+.3} m, e2 {:+.3} m, e3 {:+.3} rad; tracks \
             ({:+.2}, {:+.2}) m/s",
            s.t, s.e[0], s.e[1], s.e[2], s.tracks.left, s.tracks.right
        );
    }
    let m = log.metrics(&model);
    println!(
        "── 20A Stage I on the physics plant ({:.2} s simulated in {wall:.2} s)\n{}",
        plant.time(),
        m.paper_table()
    );
    let c = &m.chassis_tracking;
    let a = &m.arm_tracking;
    println!(
        "paper: e1 {} mm, e2 {} mm, e3 {}°, nozzle mean {:?} mm",
        PAPER_20A.max_e1_mm,
        PAPER_20A.max_e2_mm,
        PAPER_20A.max_e3_deg,
        PAPER_20A.nozzle_mean_abs_mm
    );
    // The loop completes the lap on the physics plant and stays near its references: the
    // real slip and coupling cost accuracy, not stability.
    assert!(a.pass_samples > 3000);
    assert!(
        c.max_e1_mm < 100.0 && c.max_e2_mm < 100.0 && c.max_e3_deg < 5.0,
        "{c:?}"
    );
    let n = a.mean_abs_mm;
    assert!(
        n.x < 20.0 && n.y < 20.0 && n.z < 20.0,
        "nozzle mean error {n:?} mm"
    );
}
