//! The burning field: extinction threshold, knockdown, re-ignition from neighbours and from hot
//! char, agent decay in the ledger, the active-cell set, determinism.

use firetwin::fire::{
    AgentEffect, AgentKind, CellPhase, FireClass, FireField, FireModel, Spray, TestFire,
};
use nalgebra::{Point3, Unit};

/// An agent whose mass stays put (no decay, no consumption), for exact threshold checks.
fn inert(ext: f64, hold: f64) -> AgentEffect {
    AgentEffect {
        extinguish_kg_m2: ext,
        hold_kg_m2: hold,
        consumption_per_s: 0.0,
        decay_per_s: 0.0,
        cooling_per_kg_m2_s: 0.0,
        cloud_fraction: 0.0,
        cloud_radius_m: 0.3,
    }
}

/// A cell of the −y side of the crib, away from the edges, and one two cells further along x.
fn side_cells(fire: &TestFire) -> (usize, usize, usize) {
    let a = fire.nearest_cell(&Point3::new(0.0, -0.25, 0.5));
    let b = fire.nearest_cell(&Point3::new(0.1, -0.25, 0.5));
    let c = fire.nearest_cell(&Point3::new(0.2, -0.25, 0.5));
    assert!(fire.neighbours(a).contains(&(b as u32)));
    assert!(!fire.neighbours(a).contains(&(c as u32)));
    (a, b, c)
}

#[test]
fn starts_fully_involved() {
    for (class, rating) in [(FireClass::A, 20), (FireClass::B, 233)] {
        let fire = TestFire::new(class, rating).unwrap();
        let f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
        let model = FireModel::for_class(class);
        assert_eq!(f.burning_count(), fire.cell_count());
        assert_eq!(f.out_count(), 0);
        assert!(!f.is_extinguished());
        assert!((f.involvement() - 1.0).abs() < 1e-12);
        for i in 0..fire.cell_count() {
            let c = f.cell(i);
            assert_eq!(c.phase, CellPhase::Burning);
            assert_eq!(c.intensity, 1.0);
            assert_eq!(c.temperature_k, model.flame_temp_k);
        }
        let cold = FireField::cold(
            &fire,
            model.clone(),
            AgentEffect::defaults(AgentKind::Foam, class),
        )
        .unwrap();
        assert_eq!(cold.burning_count(), 0);
        assert_eq!(cold.active_count(), 0);
        assert!(cold.is_extinguished());
        assert_eq!(cold.cell(0).temperature_k, model.ambient_k);
    }
}

/// Intensity falls linearly with agent density and the cell goes out at the threshold.
#[test]
fn knockdown_and_extinction_threshold() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let model = FireModel::for_class(FireClass::A);
    let mut f = FireField::new(&fire, model.clone(), inert(0.4, 0.2)).unwrap();
    let (a, b, _) = side_cells(&fire);
    let area_a = fire.cells()[a].area_m2;
    let area_b = fire.cells()[b].area_m2;
    f.apply_agent(a, 0.3 * area_a).unwrap(); // 3/4 of the threshold
    f.apply_agent(b, 0.4 * area_b * (1.0 + 1e-9)).unwrap(); // just over it
    f.step(&fire, 0.01).unwrap();
    let ca = f.cell(a);
    assert_eq!(ca.phase, CellPhase::Burning);
    assert!((ca.intensity - 0.25).abs() < 1e-9, "{ca:?}");
    let t_expected = model.ambient_k + 0.25 * (model.flame_temp_k - model.ambient_k);
    assert!((ca.temperature_k - t_expected).abs() < 1e-6);
    let cb = f.cell(b);
    assert_eq!(cb.phase, CellPhase::Out);
    assert_eq!(cb.intensity, 0.0);
    assert!(cb.temperature_k <= model.out_temp_k);
    assert_eq!(f.burning_count(), fire.cell_count() - 1);
    assert_eq!(f.extinctions(), 1);
}

/// An out, dry cell next to a burning one re-ignites after `reignite_delay_s`, and the fire
/// creeps on one cell per delay; a cell holding at least `hold_kg_m2` does not re-ignite until
/// its agent has decayed below that (closed form: ln(ρ0/hold)/decay + delay).
#[test]
fn reignition_from_neighbours_and_hold() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let model = FireModel::for_class(FireClass::A);
    let delay = model.reignite_delay_s;
    let dt = 0.01;
    let (a, b, c) = side_cells(&fire);

    // Bare neighbours.
    let mut f = FireField::cold(&fire, model.clone(), inert(0.3, 0.2)).unwrap();
    f.ignite(&fire, a).unwrap();
    let mut t_b = None;
    let mut t_c = None;
    while f.time_s() < 3.0 * delay {
        f.step(&fire, dt).unwrap();
        if t_b.is_none() && f.cell(b).phase == CellPhase::Burning {
            t_b = Some(f.time_s());
        }
        if t_c.is_none() && f.cell(c).phase == CellPhase::Burning {
            t_c = Some(f.time_s());
        }
    }
    let (t_b, t_c) = (t_b.unwrap(), t_c.unwrap());
    assert!((t_b - delay).abs() <= dt + 1e-9, "neighbour lit at {t_b} s");
    assert!(
        (t_c - 2.0 * delay).abs() <= 2.0 * dt + 1e-9,
        "second ring lit at {t_c} s"
    );
    assert!(f.reignitions() >= 2);

    // Agent at the hold density that decays: re-ignites when it thins below `hold`.
    let (rho0, hold, decay) = (0.5, 0.2, 0.1);
    let effect = AgentEffect {
        decay_per_s: decay,
        ..inert(0.3, hold)
    };
    let mut f = FireField::cold(&fire, model.clone(), effect).unwrap();
    for i in 0..fire.cell_count() {
        if i != a {
            f.apply_agent(i, rho0 * fire.cells()[i].area_m2).unwrap();
        }
    }
    f.ignite(&fire, a).unwrap();
    let expected = (rho0 / hold).ln() / decay + delay;
    let mut t_b = None;
    while f.time_s() < expected + 2.0 {
        f.step(&fire, dt).unwrap();
        if f.time_s() < expected - 0.1 {
            assert_ne!(f.cell(b).phase, CellPhase::Burning, "at {} s", f.time_s());
        }
        if t_b.is_none() && f.cell(b).phase == CellPhase::Burning {
            t_b = Some(f.time_s());
        }
    }
    let t_b = t_b.expect("the neighbour re-ignites once the agent has decayed");
    assert!(
        (t_b - expected).abs() < 2.0 * dt + 1e-9,
        "{t_b} s vs {expected} s"
    );

    // The same without decay: held for good.
    let mut f = FireField::cold(&fire, model, inert(0.3, 0.2)).unwrap();
    f.apply_agent(b, 0.25 * fire.cells()[b].area_m2).unwrap();
    f.ignite(&fire, a).unwrap();
    for _ in 0..2000 {
        f.step(&fire, dt).unwrap();
    }
    assert_eq!(f.cell(b).phase, CellPhase::Out);
    assert_eq!(f.cell(a).phase, CellPhase::Burning);
}

/// Class A char knocked down by powder stays hot; when the powder thins below the hold density
/// it re-ignites by itself, even with no burning neighbour. Water cools it below the re-ignition
/// temperature first, so it stays out through the 3 min hold.
#[test]
fn hot_char_reignites_by_itself_unless_cooled() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let (a, _, _) = side_cells(&fire);
    let model = FireModel::for_class(FireClass::A);
    let area = fire.cells()[a].area_m2;

    let mut powder = AgentEffect::defaults(AgentKind::Powder, FireClass::A);
    powder.decay_per_s = 0.05; // thins out within the hold
    let mut f = FireField::cold(&fire, model.clone(), powder.clone()).unwrap();
    f.ignite(&fire, a).unwrap();
    f.apply_agent(a, 1.2 * powder.extinguish_kg_m2 * area)
        .unwrap();
    f.step(&fire, 0.01).unwrap();
    assert_eq!(f.cell(a).phase, CellPhase::Out);
    assert!(f.cell(a).temperature_k > model.reignite_temp_k);
    let out = f.hold(&fire, model.hold_s, 0.05).unwrap();
    let t = out.reignited_at_s.expect("powder-covered char re-ignites");
    assert!(t < model.hold_s);
    assert!(f.cell(a).agent_kg_m2 < powder.hold_kg_m2);

    let water = AgentEffect::defaults(AgentKind::Water, FireClass::A);
    let mut f = FireField::cold(&fire, model.clone(), water.clone()).unwrap();
    f.ignite(&fire, a).unwrap();
    f.apply_agent(a, 1.5 * water.extinguish_kg_m2 * area)
        .unwrap();
    f.step(&fire, 0.01).unwrap();
    assert_eq!(f.cell(a).phase, CellPhase::Out);
    let out = f.hold(&fire, model.hold_s, 0.05).unwrap();
    assert_eq!(out.reignited_at_s, None);
    assert!(f.cell(a).temperature_k < model.reignite_temp_k);
    assert!(f.is_extinguished());
}

/// Agent on an out cell decays exponentially at `decay_per_s` (closed form), the decayed mass
/// goes to the ledger, and below the dry density the residue is booked too.
#[test]
fn decay_is_booked_in_the_ledger() {
    let fire = TestFire::new(FireClass::B, 13).unwrap();
    let model = FireModel::for_class(FireClass::B);
    let effect = AgentEffect {
        decay_per_s: 0.3,
        ..inert(0.3, 0.2)
    };
    let mut f = FireField::cold(&fire, model.clone(), effect).unwrap();
    let m0 = 0.02;
    f.apply_agent(3, m0).unwrap();
    for _ in 0..500 {
        f.step(&fire, 0.01).unwrap();
    }
    let m = f.cell(3).agent_kg;
    let expected = m0 * (-0.3f64 * 5.0).exp();
    assert!((m - expected).abs() < 1e-12 * m0, "{m} vs {expected}");
    let l = f.ledger();
    assert!((l.decayed_kg - (m0 - expected)).abs() < 1e-12);
    assert!((l.discharged_kg - m0).abs() < 1e-15);
    // Long enough to dry: everything decayed, cell inactive again.
    f.hold(&fire, 100.0, 0.05).unwrap();
    assert_eq!(f.cell(3).agent_kg, 0.0);
    assert!((f.ledger().decayed_kg - m0).abs() < 1e-15);
    assert_eq!(f.active_count(), 0);
}

/// Out, dry cells below the re-ignition temperature drop out of the update; their temperature
/// follows the closed-form cooling law.
#[test]
fn out_dry_cool_cells_are_not_updated() {
    let fire = TestFire::new(FireClass::B, 55).unwrap();
    let model = FireModel::for_class(FireClass::B);
    let mut f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
    assert_eq!(f.active_count(), fire.cell_count());
    for i in 0..fire.cell_count() {
        f.extinguish(&fire, i).unwrap();
    }
    f.step(&fire, 0.01).unwrap();
    assert!(f.is_extinguished());
    assert_eq!(f.active_count(), 0, "out, dry, cool cells need no update");
    f.hold(&fire, 7.0, 0.01).unwrap();
    let expected = model.ambient_k
        + (model.out_temp_k - model.ambient_k) * (-7.01f64 / model.cooling_time_s).exp();
    let t = f.cell(10).temperature_k;
    assert!((t - expected).abs() < 1e-9, "{t} vs {expected}");
    // A single flame wakes only itself and its neighbours.
    f.ignite(&fire, 10).unwrap();
    assert_eq!(f.active_count(), 1 + fire.neighbours(10).len());
}

/// Two runs with the same inputs give bit-identical states.
#[test]
fn runs_are_deterministic() {
    let fire = TestFire::new(FireClass::A, 21).unwrap();
    let run = || {
        let mut f = FireField::with_agent(&fire, AgentKind::Foam).unwrap();
        for k in 0..1500 {
            let t = k as f64 * 1e-3;
            let origin = Point3::new(-1.0 + 1.4 * t, -1.5, 1.2);
            let spray = Spray {
                origin,
                axis: Unit::new_normalize(Point3::new(origin.x, 0.0, 0.5) - origin),
                half_angle_rad: 0.2,
                range_m: 5.0,
                flow_kg_s: 0.5,
            };
            f.deposit(&fire, &spray, 1e-3).unwrap();
            f.step(&fire, 1e-3).unwrap();
        }
        (0..fire.cell_count())
            .map(|i| {
                let c = f.cell(i);
                (
                    c.agent_kg.to_bits(),
                    c.temperature_k.to_bits(),
                    c.intensity.to_bits(),
                )
            })
            .collect::<Vec<_>>()
    };
    let first = run();
    assert_eq!(first, run());
    assert!(first.iter().any(|c| c.0 != 0));
}

#[test]
fn invalid_calibration_names_the_field() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let mut model = FireModel::for_class(FireClass::A);
    model.reignite_intensity = 1.5;
    let msg = FireField::new(
        &fire,
        model,
        AgentEffect::defaults(AgentKind::Powder, FireClass::A),
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("invalid reignite_intensity") && msg.contains("1.5"),
        "{msg}"
    );
    let mut effect = AgentEffect::defaults(AgentKind::Powder, FireClass::A);
    effect.extinguish_kg_m2 = 0.0;
    let msg = FireField::new(&fire, FireModel::for_class(FireClass::A), effect)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("invalid extinguish_kg_m2"), "{msg}");
    let mut f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
    assert!(f.step(&fire, f64::INFINITY).is_err());
    assert!(f.try_cell(fire.cell_count()).is_err());
    assert!(f.ignite(&fire, fire.cell_count()).is_err());
}

/// Clusters of burning cells: a fully involved fire is one cluster (faces connect across the
/// crib's edges); separate lit patches are separate clusters with the right members.
#[test]
fn burning_clusters_group_connected_cells() {
    for (class, rating) in [(FireClass::A, 20), (FireClass::B, 89)] {
        let fire = TestFire::new(class, rating).unwrap();
        let f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
        let clusters = f.burning_clusters(&fire).unwrap();
        assert_eq!(clusters.len(), 1, "{}", fire.label());
        assert_eq!(clusters[0].cells.len(), fire.cell_count());
        assert!((clusters[0].area_m2 - fire.burning_area_m2()).abs() < 1e-9);
    }
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let mut f = FireField::cold(
        &fire,
        FireModel::for_class(FireClass::A),
        AgentEffect::defaults(AgentKind::Powder, FireClass::A),
    )
    .unwrap();
    let (a, b, c) = side_cells(&fire);
    let far = fire.nearest_cell(&Point3::new(-0.8, 0.25, 0.3));
    for i in [a, b, far] {
        f.ignite(&fire, i).unwrap();
    }
    let clusters = f.burning_clusters(&fire).unwrap();
    assert_eq!(clusters.len(), 2);
    let mut members: Vec<Vec<usize>> = clusters.iter().map(|k| k.cells.clone()).collect();
    members.sort();
    let mut expected = vec![vec![a.min(b), a.max(b)], vec![far]];
    expected.sort();
    assert_eq!(members, expected);
    let pair = clusters.iter().find(|k| k.cells.len() == 2).unwrap();
    let mid = Point3::from((fire.cells()[a].centre.coords + fire.cells()[b].centre.coords) / 2.0);
    assert!((pair.centroid - mid).norm() < 1e-9);
    // Lighting c (next to b) joins it to the pair.
    f.ignite(&fire, c).unwrap();
    let clusters = f.burning_clusters(&fire).unwrap();
    assert_eq!(clusters.len(), 2);
    assert!(clusters.iter().any(|k| k.cells.len() == 3));
}

/// The agent's fate: a spray raises a cloud that is airborne for `CLOUD_AIRBORNE_S` and then
/// settles; powder landing on a burning cell is booked as reaching the flames, on an out cell
/// as lying on the fuel; every part sums to the discharge, and coverage counts the cells
/// whose flame the agent knocked down.
#[test]
fn the_fate_of_the_agent_sums_to_the_discharge_and_coverage_counts_knockdowns() {
    let fire = TestFire::new(FireClass::B, 34).unwrap();
    let mut f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
    let nozzle = Point3::new(0.0, -1.6, 0.6);
    let spray = Spray::aimed_at(nozzle, Point3::new(0.0, 0.0, 0.0), 0.26, 5.0, 0.4);
    let dt = 1e-3;
    for _ in 0..100 {
        f.deposit(&fire, &spray, dt).unwrap();
        f.step(&fire, dt).unwrap();
    }
    // 0.1 s of spraying: every cloud raised is still in the air.
    let fate = f.fate();
    assert!(fate.airborne_kg > 0.0, "{fate:?}");
    assert!(fate.residual_kg().abs() < 1e-12, "{fate:?}");
    assert!(f.conservation_residual_kg().abs() < 1e-12);
    for _ in 0..2000 {
        f.deposit(&fire, &spray, dt).unwrap();
        f.step(&fire, dt).unwrap();
    }
    for _ in 0..400 {
        f.step(&fire, dt).unwrap();
    }
    let fate = f.fate();
    assert_eq!(
        fate.airborne_kg, 0.0,
        "every cloud has settled 0.3 s after the spray"
    );
    assert!((fate.discharged_kg - 0.4 * 2.1).abs() < 1e-9);
    assert!(fate.residual_kg().abs() < 1e-9, "{fate:?}");
    assert!(
        fate.reached_flames_kg > 0.0 && fate.on_fuel_kg > 0.0,
        "{fate:?}"
    );
    let coverage = f.coverage();
    assert!(coverage > 0.0 && coverage < 1.0, "{coverage}");
    let out_share = f.out_count() as f64 / fire.cell_count() as f64;
    assert!(
        coverage + 1e-9 >= out_share * 0.5,
        "cells out were knocked down: {coverage} vs {out_share}"
    );
}
