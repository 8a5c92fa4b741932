//! The class B plan (`plan::tray`): the standoff from the arm's reach, the sweeps from the
//! near rim outwards, their count from the tray's diameter and the cone's footprint, the
//! nozzle above the rim, and every limit kept.

mod common;

use common::shipped_model;
use firetwin::fire::{valid_ratings, FireClass, TestFire};
use firetwin::plan::tray::{
    cone_footprint, reach_interval, BAND_OVERLAP, MIN_RIM_CLEARANCE_M, MIN_UPPER_EDGE_DEG,
    REACH_MARGIN_M,
};
use firetwin::plan::{ArmPhase, AttackPlan, Cone, Stage1Config, TrayPlan};

const CONE: Cone = Cone {
    half_angle_rad: 15.0 * std::f64::consts::PI / 180.0,
    range_m: 5.0,
};

fn plan(rating: u32) -> (TestFire, TrayPlan) {
    let model = shipped_model();
    let fire = TestFire::new(FireClass::B, rating).unwrap();
    let cfg = Stage1Config {
        payload_kg: 1.5,
        ..Stage1Config::default()
    };
    let plan = TrayPlan::new(&model, &fire, &cfg, &CONE, 15.0)
        .unwrap_or_else(|e| panic!("{rating}B: {e}"));
    (fire, plan)
}

/// Validation against the analytic footprint of a cone on a plane: its near and far edges in
/// the jet's vertical plane lie at h / tan(p ± β) ahead of the nozzle.
#[test]
fn the_footprint_cast_with_parry_matches_the_analytic_one() {
    let b = CONE.half_angle_rad;
    // Cases whose far ray lands within the 5 m range (beyond it a ray counts at its range).
    for (h, p_deg) in [(0.5, 30.0), (0.3, 45.0), (1.0, 35.0), (1.2, 45.0)] {
        let p = f64::to_radians(p_deg);
        let fp = cone_footprint(h, p, &CONE);
        let near = h / (p + b).tan();
        let far = h / (p - b).tan();
        assert!(
            (fp.near_m - near).abs() < 2e-3 * far,
            "{h} {p_deg}: {fp:?} vs {near}"
        );
        assert!(
            (fp.far_m - far).abs() < 2e-3 * far,
            "{h} {p_deg}: {fp:?} vs {far}"
        );
    }
}

#[test]
fn every_library_tray_is_planned_as_sweeps_and_a_crib_as_a_lap() {
    let model = shipped_model();
    for &rating in valid_ratings(FireClass::B) {
        let fire = TestFire::new(FireClass::B, rating).unwrap();
        let p = AttackPlan::for_fire(&model, &fire, &Stage1Config::default(), &CONE, 15.0).unwrap();
        assert!(p.tray().is_some(), "{rating}B");
        assert_eq!(p.edges(), 1);
    }
    let crib = TestFire::new(FireClass::A, 20).unwrap();
    let p = AttackPlan::for_fire(&model, &crib, &Stage1Config::default(), &CONE, 15.0).unwrap();
    assert!(p.lap().is_some());
    assert_eq!(p.edges(), 4);
}

#[test]
fn the_standoff_puts_the_first_sweep_at_the_dead_zones_edge() {
    let model = shipped_model();
    let base_z = model.chassis.arm_base[2];
    for rating in [8, 34, 233] {
        let (fire, p) = plan(rating);
        let tray = fire.tray().unwrap();
        let first = &p.sweeps[0];
        let pitch = first.pitch_deg.to_radians();
        let (lo, _) = reach_interval(
            &model,
            p.nozzle_height_m - base_z,
            pitch - model.spray_tilt(),
        )
        .unwrap();
        // The nozzle at the inner edge of its reach (the dead zone), or further out only
        // where the chassis body needs the room.
        assert!(
            first.radius_m >= lo + REACH_MARGIN_M - 1e-9,
            "{rating}B: {first:?}, r_lo {lo}"
        );
        assert!(
            first.radius_m <= lo + REACH_MARGIN_M + 0.05,
            "{rating}B: {first:?}"
        );
        // Its footprint starts at the near rim.
        let near_rim = p.turret_to_centre_m - tray.inner_radius_m();
        assert!(
            (first.band_m[0] - near_rim).abs() < 0.01,
            "{rating}B: {first:?}"
        );
        assert!(p.standoff_m > 0.0);
    }
}

#[test]
fn sweeps_advance_from_the_near_rim_to_the_far_one_and_never_plunge() {
    let mut counts = Vec::new();
    for &rating in valid_ratings(FireClass::B) {
        let (fire, p) = plan(rating);
        let tray = fire.tray().unwrap();
        let far_rim = p.turret_to_centre_m + tray.inner_radius_m();
        for w in p.sweeps.windows(2) {
            // Outwards: every band reaches further; below 377B each also starts further out
            // (377B's last, at the arm's reach, starts back inside the one before).
            assert!(w[1].band_m[1] > w[0].band_m[1], "{rating}B: {w:?}");
            assert!(
                rating > 233 || w[1].band_m[0] > w[0].band_m[0],
                "{rating}B: {w:?}"
            );
            // The bands overlap: no strip between two sweeps is left out.
            assert!(w[1].band_m[0] < w[0].band_m[1], "{rating}B: {w:?}");
        }
        // The jet as flat as the nozzle's mount allows (45° for this robot): glancing, its
        // steepest ray at 60°, never plunging; the cone's upper edge comes down.
        let model = shipped_model();
        let flattest = (model.spray_tilt() - model.limits.q_upper[3]).to_degrees();
        for s in &p.sweeps {
            assert!((s.pitch_deg - flattest).abs() < 1e-9, "{rating}B: {s:?}");
            assert!(s.pitch_deg < 90.0 - 15.0, "{rating}B: {s:?}");
            assert!(
                s.pitch_deg - 15.0 >= MIN_UPPER_EDGE_DEG - 1e-9,
                "{rating}B: {s:?}"
            );
        }
        if rating <= 233 {
            assert!(p.far_rim_reached, "{rating}B: {}", p.summary());
            assert!(p.sweeps.last().unwrap().band_m[1] >= far_rim - 1e-9);
            assert!(p.coverage > 0.9, "{rating}B: {}", p.summary());
        }
        println!("{rating}B: {}", p.summary());
        let same_height = p.sweeps.iter().all(|s| s.height_m == p.sweeps[0].height_m);
        counts.push((
            tray.diameter_m,
            p.sweeps.len(),
            p.footprint.length_m(),
            same_height,
        ));
    }
    // The pass count follows from the diameter and the footprint: where every sweep is at the
    // first one's height, n = 1 + ⌈(D − L) / ((1 − overlap) L)⌉ for a footprint L long.
    let mut checked = 0;
    for (d, n, l, same_height) in &counts {
        if *same_height {
            let want = 1 + ((d - l).max(0.0) / ((1.0 - BAND_OVERLAP) * l) - 1e-9).ceil() as usize;
            assert_eq!(*n, want, "{counts:?}");
            checked += 1;
        }
    }
    assert!(checked >= 3, "{counts:?}");
    assert!(
        counts[0].1 <= 2 && counts.last().unwrap().1 >= 3,
        "{counts:?}"
    );
}

#[test]
fn the_nozzle_stays_above_the_rim_within_its_speed_and_the_joints_within_their_limits() {
    let model = shipped_model();
    for rating in [8, 34, 113, 233, 377] {
        let (fire, p) = plan(rating);
        let rim = fire.tray().unwrap().height_m;
        let base = nalgebra::Vector3::from(model.chassis.arm_base);
        let n = (p.duration() / 0.002).ceil() as usize;
        for i in 0..=n {
            let t = p.duration() * i as f64 / n as f64;
            let a = p.arm_reference(t);
            if i < n {
                assert_eq!(a.phase, ArmPhase::Pass(1), "{rating}B t={t}");
            }
            let j = a.joint;
            model.limits.check(&j.q).unwrap();
            for k in 0..4 {
                assert!(
                    j.qd[k].abs() <= model.limits.qd_max[k] + 1e-9,
                    "{rating}B t={t}"
                );
            }
            let speed = (model.geometry.jacobian(&j.q) * j.qd).norm();
            assert!(
                speed <= p.nozzle_speed_mps + 1e-6,
                "{rating}B t={t}: {speed}"
            );
            let z = (base + model.fk(&j.q)).z;
            assert!(z >= rim + MIN_RIM_CLEARANCE_M, "{rating}B t={t}: z {z}");
        }
        for k in 0..4 {
            assert!(
                p.check.peak_tau_ff[k] <= model.limits.tau_max[k],
                "{rating}B"
            );
        }
        // The chassis stands still at the station the whole time.
        let c0 = p.chassis_reference(0.0);
        let c1 = p.chassis_reference(p.duration());
        assert_eq!(
            (c0.x, c0.y, c0.phi, c1.v, c1.w),
            (c1.x, c1.y, c1.phi, 0.0, 0.0)
        );
    }
}
