//! Model-only runs of Stage I on a class 20A crib (chassis 0.88 m/s, nozzle 1.4 m/s): the
//! paper's figures, the boundary layer under disturbance, timing, determinism.
//! `cargo test --release --test control_model_only -- --nocapture` prints the tables.

use firetwin::control::{ArmSmcGains, ChassisSmcGains};
use firetwin::control_loop::{run, ControlMetrics, LoopConfig, Plant, RunLog, PAPER_20A};
use firetwin::modelsim::{
    model_plant, run_model_only, DisturbanceSignal, Disturbances, ModelPlant, ModelRunConfig,
};
use firetwin::plan::{ChassisStart, Footprint, Stage1Config, Stage1Plan};
use firetwin::robot::{ArmDynamics, RobotModel, DEFAULT_URDF};

const CRIB_20A: Footprint = Footprint::Rectangle {
    half_x: 1.0,
    half_y: 0.25,
};

fn model() -> RobotModel {
    RobotModel::load(DEFAULT_URDF).expect("shipped URDF loads")
}

fn stage(start: ChassisStart) -> Stage1Config {
    Stage1Config {
        start,
        ..Default::default()
    }
}

fn run_20a(model: &RobotModel, start: ChassisStart, cfg: &ModelRunConfig) -> RunLog {
    run_model_only(model, &CRIB_20A, &stage(start), cfg).unwrap_or_else(|e| panic!("{e}"))
}

fn print(title: &str, m: &ControlMetrics) {
    println!("── {title}\n{}", m.paper_table());
}

fn assert_nozzle_at_or_below_the_paper(m: &ControlMetrics) {
    let (ours, paper) = (&m.arm_tracking.mean_abs_mm, &PAPER_20A.nozzle_mean_abs_mm);
    assert!(
        ours.x <= paper.x && ours.y <= paper.y && ours.z <= paper.z,
        "{ours:?}"
    );
    assert!(m.arm_tracking.pass_samples > 3000);
}

/// The mission's case: from rest at Home, one lap, default bounded disturbances.
#[test]
fn stage1_20a_from_rest_is_at_or_below_the_papers_figures() {
    let model = model();
    let log = run_20a(&model, ChassisStart::FromRest, &ModelRunConfig::default());
    let m = log.metrics(&model);
    print("20A, from rest, default disturbances", &m);
    let c = &m.chassis_tracking;
    assert!(c.max_e1_mm <= PAPER_20A.max_e1_mm, "e1 {}", c.max_e1_mm);
    assert!(c.max_e2_mm <= PAPER_20A.max_e2_mm, "e2 {}", c.max_e2_mm);
    assert!(c.max_e3_deg <= PAPER_20A.max_e3_deg, "e3 {}", c.max_e3_deg);
    // It starts on its reference and never leaves the settle band.
    assert_eq!(c.settle_s, Some(0.0));
    assert_nozzle_at_or_below_the_paper(&m);
    // The disturbance does show: errors are not the round-off of a perfect model.
    assert!(c.max_e1_mm > 0.01 && m.arm_tracking.mean_abs_mm.x > 0.01);
    // Torques: inside the limits, never saturated; joints B and D carry the arm.
    assert!(m.torque.within_limits());
    for i in 0..4 {
        assert!(m.torque.peak_nm[i] < m.torque.limit_nm[i]);
    }
    assert!(m.torque.peak_nm[1] > 100.0 && m.torque.peak_nm[2] > 100.0);
}

/// The paper's case of Fig. 15: the reference leaves K1 at 0.88 m/s while the chassis is at
/// rest there.
#[test]
fn stage1_20a_from_the_papers_start() {
    let model = model();
    let cfg = ModelRunConfig::default();
    let log = run_20a(&model, ChassisStart::Cruise, &cfg);
    let m = log.metrics(&model);
    print(
        "20A, the paper's start (reference at cruise, chassis at rest)",
        &m,
    );
    let c = &m.chassis_tracking;
    // The lag: s1 = ė1 + k1 e1 starts at V and decays at Q1, so e1(t) ≈
    // V/(Q1 − k1)·(e^{−k1 t} − e^{−Q1 t}), whose peak is the figure below. P1 and the
    // disturbance only shave it.
    let g = &cfg.control.chassis_smc;
    let (v, q, k) = (0.88, g.q1, g.k1);
    let r = k / q;
    let peak = v / (q - k) * (r.powf(k / (q - k)) - r.powf(q / (q - k)));
    assert!(
        c.max_e1_mm <= 1.02e3 * peak && c.max_e1_mm >= 0.85e3 * peak,
        "e1 {} mm vs the reaching-law estimate {} mm",
        c.max_e1_mm,
        1e3 * peak
    );
    // Settling is set by the lateral dynamics on the surface (poles ≈ −5.4 ± 4.8j, K1 lies
    // on a curve): within a second; e1 alone settles in about 0.4 s.
    let settle = c.settle_s.expect("the errors settle");
    assert!(settle > 0.2 && settle < 1.0, "settle {settle}");
    let e1_settle = log
        .samples
        .iter()
        .rev()
        .find(|s| s.e[0].abs() > cfg.control.settle_band.e1_m)
        .map(|s| s.t)
        .unwrap();
    assert!(e1_settle < 0.45, "e1 settles at {e1_settle}");
    // Away from the start transient (K2 → K5) the lap is tracked within the paper's maxima.
    let t_k2 = log.plan.k()[1].t;
    let lap = log
        .samples
        .iter()
        .filter(|s| s.t >= t_k2 && s.t <= log.plan.k()[4].t)
        .fold([0.0f64; 3], |m, s| {
            std::array::from_fn(|i| m[i].max(s.e[i].abs()))
        });
    println!(
        "K2 → K5: max e1 {:.3} mm, e2 {:.4} mm, e3 {:.4}°",
        1e3 * lap[0],
        1e3 * lap[1],
        lap[2].to_degrees()
    );
    assert!(1e3 * lap[0] <= PAPER_20A.max_e1_mm);
    assert!(1e3 * lap[1] <= PAPER_20A.max_e2_mm);
    assert!(lap[2].to_degrees() <= PAPER_20A.max_e3_deg);
    assert_nozzle_at_or_below_the_paper(&m);
    assert!(m.torque.within_limits());
}

#[test]
fn edge_and_stage1_times_match_the_path_design() {
    let model = model();
    for start in [ChassisStart::FromRest, ChassisStart::Cruise] {
        let log = run_20a(&model, start, &ModelRunConfig::default());
        let t = log.metrics(&model).timing_s;
        // Every K is crossed and measured: none is the plan's time in its place.
        let edge: Vec<f64> = t.edge_s.iter().map(|e| e.expect("measured")).collect();
        let stage1 = t.stage1_s.expect("K1 and K5 reached");
        let mean_edge = t.mean_edge_s.expect("K1 and K5 reached");
        // The chassis crosses each K within a few ms of its reference.
        for (e, planned) in edge.iter().zip(&t.planned_edge_s) {
            assert!((e - planned).abs() < 0.005, "{start:?} {t:?}");
        }
        assert!(
            (stage1 - t.planned_stage1_s).abs() < 0.005,
            "{start:?} {t:?}"
        );
        // One lap at 0.88 m/s of the path whose standoff was inferred from the paper's lap.
        assert!((stage1 - PAPER_20A.stage1_s).abs() < 0.015, "{t:?}");
        assert!((mean_edge - PAPER_20A.edge_s).abs() < 0.004, "{t:?}");
        // The long sides take longer than the short ones.
        assert!(edge[0] > edge[1] + 1.0 && edge[2] > edge[3] + 1.0);
    }
}

/// Disturbances at their bound |f_i| = f_mi = P_i, and the run started off its surfaces:
/// every s_i reaches its boundary layer and stays in it.
#[test]
fn s_reaches_the_boundary_layer_and_stays_under_bounded_disturbance() {
    let model = model();
    let gains = ChassisSmcGains::default();
    for seed in [1, 2, 3] {
        let cfg = ModelRunConfig {
            disturbances: Disturbances {
                chassis_max: [gains.p1, gains.p2],
                ..Default::default()
            },
            seed,
            initial_q_error_rad: [0.02, -0.02, 0.02, 0.01],
            ..Default::default()
        };
        let m = run_20a(&model, ChassisStart::Cruise, &cfg).metrics(&model);
        let sl = &m.sliding;
        for i in 0..2 {
            let reach = sl.chassis_reach_s[i].expect("chassis s reaches the layer");
            assert!(
                reach > 0.0 && reach < 0.5,
                "seed {seed} s{}: reach {reach}",
                i + 1
            );
            assert!(
                sl.chassis_max_abs_s_after_reach[i] <= sl.chassis_boundary[i],
                "seed {seed} s{}: {} > Φ = {}",
                i + 1,
                sl.chassis_max_abs_s_after_reach[i],
                sl.chassis_boundary[i]
            );
        }
        for i in 0..4 {
            let reach = sl.arm_reach_s[i].expect("arm s reaches the layer");
            // |s(0)| = λ |e(0)| = 0.25–0.5 rad/s falls at K = 2–4 rad/s².
            assert!(
                reach > 0.0 && reach < 0.3,
                "seed {seed} joint {}: reach {reach}",
                i + 1
            );
            assert!(
                sl.arm_max_abs_s_after_reach[i] <= sl.arm_boundary[i],
                "seed {seed} joint {}: {} > Φ = {}",
                i + 1,
                sl.arm_max_abs_s_after_reach[i],
                sl.arm_boundary[i]
            );
        }
    }
}

/// The negative control of the test above: a disturbance well beyond what P and the layer
/// can hold (|f| up to 10 (P + Q Φ)) pushes s out of the layer.
#[test]
fn a_disturbance_beyond_the_bound_pushes_s_out_of_the_layer() {
    let model = model();
    let cfg = ModelRunConfig::default();
    let g = cfg.control.chassis_smc;
    let plan = Stage1Plan::new(&model, &CRIB_20A, &stage(ChassisStart::FromRest)).unwrap();
    let declared = model_plant(&model, &plan, &cfg).unwrap().sense();
    let strong = Disturbances {
        chassis_max: [
            10.0 * (g.p1 + g.q1 * g.boundary_layer[0]),
            10.0 * (g.p2 + g.q2 * g.boundary_layer[1]),
        ],
        arm_max_nm: [0.0; 4],
        ..cfg.disturbances
    };
    let mut plant = ModelPlant::new(
        ArmDynamics::new(&model, 0.0),
        declared.chassis,
        declared.q,
        declared.qd,
        DisturbanceSignal::new(&strong, cfg.seed, plan.duration() + 1.0),
        Some(model.limits.tau_max),
        1,
    );
    let m = run(&model, &plan, &cfg.control, &mut plant)
        .unwrap()
        .metrics(&model);
    let sl = &m.sliding;
    for i in 0..2 {
        assert!(
            sl.chassis_max_abs_s_after_reach[i] > 2.0 * sl.chassis_boundary[i],
            "s{} stayed at {} with Φ = {}",
            i + 1,
            sl.chassis_max_abs_s_after_reach[i],
            sl.chassis_boundary[i]
        );
    }
}

/// Sign function (Φ = 0, and the paper's sgn(e1)) against the boundary layer, same run.
#[test]
fn the_boundary_layer_removes_the_chattering_of_the_sign_function() {
    let model = model();
    let layer = ModelRunConfig::default();
    let sign = ModelRunConfig {
        control: LoopConfig {
            arm_smc: ArmSmcGains {
                boundary_layer: [0.0; 4],
                ..Default::default()
            },
            chassis_smc: ChassisSmcGains {
                boundary_layer: [0.0; 2],
                sign_width_e1_m: 0.0,
                ..Default::default()
            },
            ..Default::default()
        },
        ..Default::default()
    };
    let ml = run_20a(&model, ChassisStart::Cruise, &layer).metrics(&model);
    let ms = run_20a(&model, ChassisStart::Cruise, &sign).metrics(&model);
    print("20A, paper's start, sign function", &ms);
    for i in 0..3 {
        let (a, b) = (ms.chatter.arm_tau[i], ml.chatter.arm_tau[i]);
        println!(
            "τ{}: sign alternation {:.3} N·m, TV {:.0} N·m/s | layer {:.5} N·m, TV {:.0} N·m/s",
            i + 1,
            a.alternation_rms,
            a.total_variation_per_s,
            b.alternation_rms,
            b.total_variation_per_s
        );
        assert!(
            a.alternation_rms > 10.0,
            "the sign function chatters on joint {}",
            i + 1
        );
        assert!(
            a.alternation_rms > 1000.0 * b.alternation_rms,
            "joint {}",
            i + 1
        );
        assert!(a.total_variation_per_s > 100.0 * b.total_variation_per_s);
    }
    for i in 0..2 {
        let (a, b) = (ms.chatter.chassis_accel[i], ml.chatter.chassis_accel[i]);
        println!(
            "accel {}: sign alternation {:.4}, layer {:.5}",
            i + 1,
            a.alternation_rms,
            b.alternation_rms
        );
        assert!(
            a.alternation_rms > 10.0 * b.alternation_rms,
            "chassis accel {}",
            i + 1
        );
    }
    // The price of the layer: the finite gain K/Φ inside it leaves a little more error, a
    // tenth of a millimetre against the paper's 2.6 / 1.8 / 1.2 mm.
    let (l, s) = (&ml.arm_tracking.mean_abs_mm, &ms.arm_tracking.mean_abs_mm);
    println!("nozzle mean |error| (mm): layer {l:?}, sign {s:?}");
    assert!(l.x - s.x < 0.2 && l.y - s.y < 0.2 && l.z - s.z < 0.2);
}

/// Why `sign_width_e1_m` exists: with the paper's bare sgn(e1) inside s1, s1 jumps by 2|σ|
/// each time e1 changes sign and leaves its boundary layer.
#[test]
fn the_papers_sgn_e1_throws_s1_out_of_its_layer() {
    let model = model();
    let paper = ModelRunConfig {
        control: LoopConfig {
            chassis_smc: ChassisSmcGains {
                sign_width_e1_m: 0.0,
                ..Default::default()
            },
            ..Default::default()
        },
        initial_error: [0.0, 0.01, 0.0],
        ..Default::default()
    };
    // Both start 1 cm to the side of the reference (the Cruise start, passes flush with the
    // faces): σ is then large enough, when e1 first changes sign after s1 has reached its
    // layer, for the bare sign's jump of 2|σ| to show.
    let mut config = stage(ChassisStart::Cruise);
    config.pass.margin_m = 0.0;
    let run = |cfg: &ModelRunConfig| {
        run_model_only(&model, &CRIB_20A, &config, cfg)
            .unwrap_or_else(|e| panic!("{e}"))
            .metrics(&model)
    };
    let bare = run(&paper);
    let smooth = run(&ModelRunConfig {
        initial_error: [-0.01, 0.02, 0.0],
        ..Default::default()
    });
    let phi = bare.sliding.chassis_boundary[0];
    println!(
        "max |s1| after reaching: bare sgn(e1) {:.4}, sat(e1/ε) {:.4}, Φ1 = {phi}",
        bare.sliding.chassis_max_abs_s_after_reach[0],
        smooth.sliding.chassis_max_abs_s_after_reach[0]
    );
    assert!(bare.sliding.chassis_max_abs_s_after_reach[0] > 1.2 * phi);
    assert!(smooth.sliding.chassis_max_abs_s_after_reach[0] <= phi);
}

#[test]
fn runs_are_deterministic_and_the_seed_matters() {
    let model = model();
    let cfg = ModelRunConfig::default();
    let a = run_20a(&model, ChassisStart::FromRest, &cfg);
    let b = run_20a(&model, ChassisStart::FromRest, &cfg);
    assert_eq!(a.samples, b.samples);
    let other = ModelRunConfig {
        seed: cfg.seed + 1,
        ..cfg
    };
    let c = run_20a(&model, ChassisStart::FromRest, &other);
    assert_ne!(a.samples, c.samples);
    // Without any disturbance the model is exact: what remains is the 1 kHz hold.
    let none = ModelRunConfig {
        disturbances: Disturbances::none(),
        ..cfg
    };
    let m = run_20a(&model, ChassisStart::FromRest, &none).metrics(&model);
    assert!(m.chassis_tracking.max_e1_mm < 0.01 && m.arm_tracking.max_abs_mm.y < 0.05);
}

#[test]
fn metrics_serialize_with_the_report_keys() {
    let model = model();
    let m = run_20a(&model, ChassisStart::FromRest, &ModelRunConfig::default()).metrics(&model);
    let json = serde_json::to_value(m).unwrap();
    for path in [
        "/chassis_tracking/max_e1_mm",
        "/chassis_tracking/max_e2_mm",
        "/chassis_tracking/max_e3_deg",
        "/chassis_tracking/settle_s",
        "/arm_tracking/mean_abs_mm/x",
        "/arm_tracking/max_abs_mm/z",
        "/timing_s/stage1_s",
        "/timing_s/edge_s/3",
        "/torque/peak_nm/1",
        "/paper/stage1_s",
    ] {
        assert!(json.pointer(path).is_some(), "{path} missing in {json}");
    }
    // The loop's settings read back with their defaults.
    let cfg: LoopConfig = toml::from_str("control_period_s = 0.001\n").unwrap();
    assert_eq!(cfg, LoopConfig::default());
    assert!(toml::from_str::<LoopConfig>("control_rate = 1000\n").is_err());
}
