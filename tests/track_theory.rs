//! The track force model (src/sim/tracks.rs) and the Rapier plant against the classical
//! skid-steer results for the robot's own L, B, W and μ (`firetwin track-theory`, whose
//! tables are docs/track-theory.md). Each tolerance is argued from what the two sides
//! assume; docs/track-model.md says why they differ where they do.

use std::sync::OnceLock;

use firetwin::mission::{physics, Mission};
use firetwin::sim::track_report::{self, TheoryReport};
use firetwin::sim::track_theory::{belts_for_ratio, kinematic, solve_steady, Contact, Friction};

/// What `firetwin track-theory scenarios/class_20a.toml` computes (with the out-of-sample
/// slip checks, ≈ 1 s).
fn report() -> &'static TheoryReport {
    static REPORT: OnceLock<TheoryReport> = OnceLock::new();
    REPORT.get_or_init(|| {
        let m = Mission::prepare(std::path::Path::new("scenarios/class_20a.toml")).unwrap();
        track_report::run(
            "scenarios/class_20a.toml",
            &physics::actuated_model(&m),
            &physics::plant_config(&m),
            &m.stage1.q_carry(),
            m.scenario.robot.slip.as_ref(),
        )
        .unwrap()
    })
}

/// docs/track-theory.md is what the command writes today (the plant is deterministic): a
/// change to the track model, the plant or the robot that moves a figure fails here until
/// the page is regenerated.
#[test]
fn the_committed_page_is_what_the_command_writes() {
    let command = "firetwin track-theory scenarios/class_20a.toml --markdown docs/track-theory.md";
    let committed = std::fs::read_to_string("docs/track-theory.md").unwrap();
    assert!(
        report().to_markdown(command) == committed,
        "docs/track-theory.md is stale: rerun `{command}`"
    );
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Wong's M_r = μWL/4 is the pure-lateral moment of uniform strips (the quadrature is exact
/// to 1e-5); on the stations the same assumption gives μ·Σ N_i |x_i − x_c|, which for rest
/// loads summing to W with their resultant at the centre of mass x_c is μ W ℓ̄ (ℓ̄ the
/// stations' mean distance from the track's middle) up to the loads' spread along the track:
/// the centre of mass sits 2 mm off the middle, worth ≈ 0.5 %; 1.5 % allowed.
#[test]
fn the_moment_of_turning_resistance_is_wongs_for_strips_and_the_lever_arms_for_stations() {
    let r = report();
    let c = &r.chassis;
    assert!(
        rel(r.strips_pure_lateral_moment_nm, r.wong_moment_nm) < 1e-5,
        "{} vs {}",
        r.strips_pure_lateral_moment_nm,
        r.wong_moment_nm
    );
    let expected = c.mu * c.weight_n * c.station_mean_lever_m;
    assert!(
        rel(r.stations_pure_lateral_moment_nm, expected) < 0.015,
        "stations {} N·m vs μ W ℓ̄ {expected}",
        r.stations_pure_lateral_moment_nm
    );
}

/// Sprocket thrusts. Coulomb's friction circle: with friction opposite the local sliding
/// velocity no point gives more than μp, so the strips' thrust lies strictly below Wong's
/// μWL/(4B), which adds full lateral resistance to the thrust. The force model's thrust is
/// the pure Coulomb balance on its own stations (its regularisation only acts below
/// v_ε ≈ 30 mm/s, and a pivot or ρ ≤ 0.5 turn at 0.4 m/s slides its stations at 0.1–0.5
/// m/s): 0.5 %. The plant's motor forces are the force model's (the servo's lag and the
/// belts' inertia vanish in a steady turn; at 0.4 m/s the load transfer is < 1 %): 1 %.
#[test]
fn sprocket_thrusts_follow_coulombs_friction_circle_and_the_plant_follows_the_model() {
    let r = report();
    let wong = r.wong_moment_nm / r.chassis.tread_m;
    for row in &r.thrust {
        let strips = row.theory.expect("the strips' steady turn");
        let stations = row.stations_coulomb.expect("the stations' steady turn");
        let model = row.force_model.expect("the force model's steady turn");
        for side in 0..2 {
            assert!(
                strips.thrust_n[side].abs() < wong && strips.thrust_n[side].abs() > 0.5 * wong,
                "ρ {}: strips {:?} vs Wong ±{wong}",
                row.ratio,
                strips.thrust_n
            );
            assert!(
                rel(model.thrust_n[side], stations.thrust_n[side]) < 0.005,
                "ρ {}: force model {:?} vs Coulomb stations {:?}",
                row.ratio,
                model.thrust_n,
                stations.thrust_n
            );
            assert!(
                rel(row.plant.thrust_n[side], model.thrust_n[side]) < 0.01,
                "ρ {}: Rapier {:?} vs force model {:?}",
                row.ratio,
                row.plant.thrust_n,
                model.thrust_n
            );
        }
        // No rolling resistance: the thrusts cancel (R_tot = 0), within the centripetal
        // force's share along the track.
        assert!(
            (row.plant.thrust_n[0] + row.plant.thrust_n[1]).abs() < 0.01 * wong,
            "{:?}",
            row.plant.thrust_n
        );
    }
}

/// Turning radius against the speed ratio. A skid-steered turn is wider than the kinematic
/// one and slower (the tracks slide); the force model equals Coulomb on its stations while
/// the stations slide faster than v_ε (ρ ≤ 0.5 at 0.4 m/s): 0.5 %; the plant equals the
/// force model (the same law, 0.4 m/s: a_y < 0.3 m/s², load transfer < 1 %): 2 %.
#[test]
fn turning_radius_against_the_speed_ratio() {
    let r = report();
    let b = r.chassis.tread_m;
    for row in &r.radius {
        let model = row.force_model.expect("steady");
        let stations = row.stations_coulomb.expect("steady");
        let (_, w_kin) = kinematic(row.ratio, track_report::LOW_SPEED_MPS, b);
        assert!(
            model.w_radps < w_kin && row.plant.w_radps < w_kin,
            "ρ {}",
            row.ratio
        );
        if row.ratio > -1.0 {
            assert!(model.radius_m() > row.kinematic_radius_m, "ρ {}", row.ratio);
            assert!(
                rel(row.plant.radius_m(), model.radius_m()) < 0.02,
                "ρ {}: Rapier R {} vs force model {}",
                row.ratio,
                row.plant.radius_m(),
                model.radius_m()
            );
        }
        if row.ratio <= 0.5 {
            assert!(
                rel(model.w_radps, stations.w_radps) < 0.005,
                "ρ {}: force model w {} vs Coulomb stations {}",
                row.ratio,
                model.w_radps,
                stations.w_radps
            );
        }
        assert!(
            rel(row.plant.w_radps, model.w_radps) < 0.02,
            "ρ {}: Rapier w {} vs force model {}",
            row.ratio,
            row.plant.w_radps,
            model.w_radps
        );
    }
}

/// Janosi–Hanamoto tends to Coulomb as K → 0 (the limit the force model implements): at
/// K = 0.1 mm a track element saturates within 0.1 mm of slide, ≪ L, so the radius agrees
/// within 0.5 %; a larger K turns tighter (less shear near the entry point).
#[test]
fn janosi_hanamoto_tends_to_coulomb_as_k_goes_to_zero() {
    let c = report().chassis;
    let strips = Contact::strips(c.length_m, c.tread_m, c.weight_n, c.mu, 0.0);
    for ratio in [0.0, 0.5, 0.9] {
        let belts = belts_for_ratio(1.0, ratio);
        let coulomb = solve_steady(
            &strips,
            &Friction::Coulomb { eps_mps: 1e-7 },
            belts,
            c.tread_m,
        )
        .unwrap();
        let small = solve_steady(
            &strips,
            &Friction::JanosiHanamoto { k_m: 1e-4 },
            belts,
            c.tread_m,
        )
        .unwrap();
        let large = solve_steady(
            &strips,
            &Friction::JanosiHanamoto { k_m: 0.025 },
            belts,
            c.tread_m,
        )
        .unwrap();
        assert!(
            rel(small.radius_m(), coulomb.radius_m()) < 0.005,
            "ρ {ratio}: J–H {} vs Coulomb {}",
            small.radius_m(),
            coulomb.radius_m()
        );
        assert!(large.radius_m() < coulomb.radius_m(), "ρ {ratio}");
    }
}

/// At speed. Wong's shift s₀ = L a_y/(2μg) assumes full lateral resistance, so it is the
/// smallest shift that can give the centripetal force: the Coulomb strips, the force model
/// and the plant shift further. The plant's lateral acceleration is the force model's on the
/// plant's own station loads (load transfer) within 0.05 m/s² up to its peak, and no steady
/// turn exceeds μ g.
#[test]
fn the_turning_centre_moves_ahead_and_the_tracks_slide_out_below_mu_g() {
    let r = report();
    let row = r.slope_row().expect("a row in the linear range");
    let slope = |t: &firetwin::sim::track_theory::SteadyTurn| t.x_icr_m() / t.lateral_accel_mps2();
    let (strips, model) = (row.strips.unwrap(), row.force_model.unwrap());
    assert!(slope(&strips) > r.wong_shift_per_accel);
    assert!(slope(&model) > r.wong_shift_per_accel);
    assert!(slope(&row.plant) > r.wong_shift_per_accel);
    assert!(
        rel(slope(&row.plant), slope(&model)) < 0.05,
        "{} vs {}",
        slope(&row.plant),
        slope(&model)
    );
    let gap = r.load_transfer_gap().unwrap();
    assert!(gap < 0.05, "load transfer gap {gap} m/s²");
    let mu_g = r.chassis.mu * r.chassis.g;
    for s in &r.speed {
        assert!(s.plant.lateral_accel_mps2() < mu_g, "{}", s.outer_mps);
        if let Some(m) = s.force_model {
            assert!(m.lateral_accel_mps2() < mu_g, "{}", s.outer_mps);
        }
    }
}

/// In the quasi-static Coulomb limit the ground's forces depend only on where the three ICRs
/// are, so one steering efficiency η = w·B/(b_o − b_i) holds for every speed ratio: the
/// strips' η is one number to the solver's and quadrature's 1e-3; the force model's and
/// the plant's equal the Coulomb stations' within 1 % while the stations slide faster than
/// v_ε (ρ ≤ 0.5 at 0.4 m/s).
#[test]
fn one_steering_efficiency_holds_for_every_ratio_in_the_coulomb_limit() {
    let r = report();
    let b = r.chassis.tread_m;
    let eta = |t: &firetwin::sim::track_theory::SteadyTurn| {
        t.w_radps * b / (t.belt_mps[1] - t.belt_mps[0])
    };
    let first = &r.radius[0];
    let (strips0, stations0) = (
        eta(&first.coulomb.unwrap()),
        eta(&first.stations_coulomb.unwrap()),
    );
    for row in r.radius.iter().filter(|row| row.ratio <= 0.5) {
        let strips = eta(&row.coulomb.unwrap());
        assert!(
            (strips - strips0).abs() < 1e-3,
            "ρ {}: η {strips} vs {strips0}",
            row.ratio
        );
        for (name, t) in [
            ("force model", row.force_model.unwrap()),
            ("Rapier", row.plant),
        ] {
            assert!(
                rel(eta(&t), stations0) < 0.01,
                "ρ {}: {name} η {} vs Coulomb stations {stations0}",
                row.ratio,
                eta(&t)
            );
        }
    }
}
