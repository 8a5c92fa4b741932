//! Spray cone deposition: conservation of agent, coverage against independent Monte Carlo ray
//! sampling, occlusion by the crib.

use firetwin::fire::{
    AgentEffect, AgentKind, CellPhase, FireClass, FireError, FireField, FireModel, HitTarget,
    Spray, SurfaceKind, TestFire,
};
use nalgebra::{Point3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn aim(origin: Point3<f64>, target: Point3<f64>, half_angle_deg: f64, flow: f64) -> Spray {
    Spray {
        origin,
        axis: Unit::new_normalize(target - origin),
        half_angle_rad: half_angle_deg.to_radians(),
        range_m: 6.0,
        flow_kg_s: flow,
    }
}

/// Directions uniform in solid angle inside the cone, drawn independently of the library's
/// pattern (uniform cos θ, uniform φ, own basis).
fn mc_directions(spray: &Spray, n: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = spray.axis.into_inner();
    let e1 = a.cross(&Vector3::new(0.3, -0.7, 0.5)).normalize();
    let e2 = a.cross(&e1);
    let cmin = spray.half_angle_rad.cos();
    (0..n)
        .map(|_| {
            let c = rng.random_range(cmin..=1.0);
            let s = (1.0 - c * c).sqrt();
            let phi = rng.random_range(0.0..std::f64::consts::TAU);
            a * c + (e1 * phi.cos() + e2 * phi.sin()) * s
        })
        .collect()
}

/// Slab test against an axis-aligned box: entry distance and entry face (0..6 = −x,+x,−y,+y,
/// −z,+z), for a ray starting outside.
fn ray_box(o: &Point3<f64>, d: &Vector3<f64>, lo: [f64; 3], hi: [f64; 3]) -> Option<(f64, usize)> {
    let (mut tmin, mut tmax, mut face) = (0.0f64, f64::INFINITY, usize::MAX);
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if o[k] < lo[k] || o[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (t1, t2) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
        let (near, far, f) = if t1 < t2 {
            (t1, t2, 2 * k)
        } else {
            (t2, t1, 2 * k + 1)
        };
        if near > tmin {
            tmin = near;
            face = f;
        }
        tmax = tmax.min(far);
    }
    (tmin <= tmax && face != usize::MAX).then_some((tmin, face))
}

/// A field where the agent stays where the jet strikes (no cloud): the jet's geometry alone.
fn field(fire: &TestFire, agent: AgentKind, rays: u32) -> FireField {
    let mut model = FireModel::for_class(fire.class());
    model.spray_rays = rays;
    let effect = AgentEffect {
        cloud_fraction: 0.0,
        ..AgentEffect::defaults(agent, fire.class())
    };
    FireField::new(fire, model, effect).unwrap()
}

/// Agent on cells + lost + decayed = discharged, to 1e-9 relative, over 4 s of a spray that
/// circles the crib and sweeps up and down (so agent lands on cells, the stand, the ground and
/// beyond range, and decays), for powder and for water (fast decay), on a crib and a tray.
#[test]
fn conservation_over_a_moving_spray_run() {
    for (class, rating, agent) in [
        (FireClass::A, 20, AgentKind::Powder),
        (FireClass::A, 13, AgentKind::Water),
        (FireClass::B, 55, AgentKind::Foam),
    ] {
        let fire = TestFire::new(class, rating).unwrap();
        let mut f = FireField::with_agent(&fire, agent).unwrap();
        let dt = 1e-3;
        let mut max_rel = 0.0f64;
        for k in 0..4000 {
            let t = k as f64 * dt;
            let ang = 1.2 * t;
            let origin = Point3::new(
                2.0 * ang.cos(),
                1.6 * ang.sin(),
                1.0 + 0.4 * (3.0 * t).sin(),
            );
            let target = Point3::new(0.5 * (2.0 * t).sin(), 0.0, 0.3 + 0.3 * (5.0 * t).cos());
            let mut spray = aim(origin, target, 12.0, 0.45);
            spray.range_m = 2.4;
            f.deposit(&fire, &spray, dt).unwrap();
            f.step(&fire, dt).unwrap();
            if k % 250 == 0 {
                let l = f.ledger();
                let rel = f.conservation_residual_kg().abs() / l.discharged_kg;
                max_rel = max_rel.max(rel);
            }
        }
        let l = f.ledger();
        // Independent sum over the cells' public state.
        let on_cells: f64 = (0..fire.cell_count()).map(|i| f.cell(i).agent_kg).sum();
        let total = on_cells
            + l.lost_ground_kg
            + l.lost_structure_kg
            + l.lost_range_kg
            + l.decayed_kg
            + f.airborne_kg();
        let rel = (total - l.discharged_kg).abs() / l.discharged_kg;
        assert!(rel < 1e-9, "{}: relative imbalance {rel:e}", fire.label());
        assert!(
            max_rel < 1e-9,
            "{}: {max_rel:e} during the run",
            fire.label()
        );
        assert!((l.discharged_kg - 0.45 * 4.0).abs() < 1e-9);
        // Every term of the ledger took part.
        for (name, v) in [
            ("on cells", on_cells),
            ("ground", l.lost_ground_kg),
            ("structure", l.lost_structure_kg),
            ("range", l.lost_range_kg),
            ("decayed", l.decayed_kg),
        ] {
            assert!(v > 1e-3 * l.discharged_kg, "{}: {name} = {v}", fire.label());
        }
    }
}

/// Fraction of the agent landing on a flat plate (the top of a 20A crib) from a cone straight
/// down that hangs over the plate's corner, against Monte Carlo sampling of the cone intersected
/// with the plate analytically — in total and cell by cell.
#[test]
fn cone_coverage_matches_monte_carlo_on_a_flat_plate() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let z_top = fire.crib().unwrap().top_z();
    let spray = aim(
        Point3::new(0.85, 0.12, 1.8),
        Point3::new(0.85, 0.12, 0.0),
        15.0,
        1.0,
    );
    let top_cells: Vec<usize> = (0..fire.cell_count())
        .filter(|&i| fire.cells()[i].surface == SurfaceKind::CribTop)
        .collect();
    // Monte Carlo: per top-cell counts of rays crossing z_top inside the cell's rectangle.
    let n_mc = 400_000;
    let mut mc_cell = vec![0usize; fire.cell_count()];
    let mut mc_on = 0usize;
    for d in mc_directions(&spray, n_mc, 11) {
        let t = (z_top - spray.origin.z) / d.z;
        let p = spray.origin + d * t;
        if p.x.abs() <= 1.0 && p.y.abs() <= 0.25 {
            mc_on += 1;
            // The cell whose rectangle contains p (0.1 m × 0.1 m cells on this face).
            let i = top_cells
                .iter()
                .copied()
                .find(|&i| {
                    let c = fire.cells()[i].centre;
                    (p.x - c.x).abs() <= 0.05 && (p.y - c.y).abs() <= 0.05
                })
                .unwrap();
            mc_cell[i] += 1;
        }
    }
    let mc_fraction = mc_on as f64 / n_mc as f64;
    assert!(
        mc_fraction > 0.3 && mc_fraction < 0.8,
        "geometry should cut the cone"
    );

    // One call with many rays, and many calls with the default 256 (rotating pattern).
    for (rays, calls) in [(8192u32, 1usize), (256, 64)] {
        let mut f = field(&fire, AgentKind::Powder, rays);
        let mut on = 0.0;
        for _ in 0..calls {
            on += f.deposit(&fire, &spray, 1e-3).unwrap().on_cells_kg;
        }
        let discharged = f.ledger().discharged_kg;
        let fraction = on / discharged;
        assert!(
            (fraction - mc_fraction).abs() < 0.01,
            "{rays} rays × {calls}: {fraction} vs Monte Carlo {mc_fraction}"
        );
        // Cell by cell (L1 distance between the two distributions over the plate's cells).
        let l1: f64 = top_cells
            .iter()
            .map(|&i| (f.cell(i).agent_kg / discharged - mc_cell[i] as f64 / n_mc as f64).abs())
            .sum();
        assert!(l1 < 0.04, "{rays} rays × {calls}: per-cell L1 {l1}");
        // Nothing on the other faces: rays that miss the top go down outside the crib.
        for i in 0..fire.cell_count() {
            if fire.cells()[i].surface != SurfaceKind::CribTop {
                assert_eq!(f.cell(i).agent_kg, 0.0);
            }
        }
    }
}

/// An oblique cone on the crib's corner: fractions landing on the top, the −x end and the −y
/// side against Monte Carlo with an analytic slab test on the crib box.
#[test]
fn cone_coverage_matches_monte_carlo_on_the_crib_faces() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let c = *fire.crib().unwrap();
    let spray = aim(
        Point3::new(-1.7, -1.4, 1.3),
        Point3::new(-0.8, -0.1, 0.55),
        20.0,
        1.0,
    );
    let (lo, hi) = ([-1.0, -0.25, c.bottom_z()], [1.0, 0.25, c.top_z()]);
    let n_mc = 300_000;
    let mut mc = [0usize; 6];
    for d in mc_directions(&spray, n_mc, 5) {
        if let Some((t, face)) = ray_box(&spray.origin, &d, lo, hi) {
            if t <= spray.range_m {
                mc[face] += 1;
            }
        }
    }
    let frac = |n: usize| n as f64 / n_mc as f64;
    let mut f = field(&fire, AgentKind::Powder, 256);
    for _ in 0..64 {
        f.deposit(&fire, &spray, 1e-3).unwrap();
    }
    let discharged = f.ledger().discharged_kg;
    let on_surface = |s: SurfaceKind| -> f64 {
        (0..fire.cell_count())
            .filter(|&i| fire.cells()[i].surface == s)
            .map(|i| f.cell(i).agent_kg)
            .sum::<f64>()
            / discharged
    };
    for (surface, face) in [
        (SurfaceKind::CribMinusX, 0),
        (SurfaceKind::CribMinusY, 2),
        (SurfaceKind::CribTop, 5),
    ] {
        let (got, want) = (on_surface(surface), frac(mc[face]));
        assert!(want > 0.05, "{surface:?} should be in view ({want})");
        assert!(
            (got - want).abs() < 0.01,
            "{surface:?}: {got} vs Monte Carlo {want}"
        );
    }
    for surface in [SurfaceKind::CribPlusX, SurfaceKind::CribPlusY] {
        assert_eq!(on_surface(surface), 0.0, "{surface:?} is hidden");
    }
    assert_eq!(mc[1] + mc[3] + mc[4], 0);
}

/// A cone aimed over the rim into a tray: the wall shades the near part of the liquid. Fraction
/// on the liquid against Monte Carlo: a ray reaches the liquid if it is inside the inner radius
/// both where it crosses the rim height and where it reaches the liquid surface.
#[test]
fn cone_coverage_matches_monte_carlo_over_a_tray_wall() {
    let fire = TestFire::new(FireClass::B, 55).unwrap();
    let t = *fire.tray().unwrap();
    let spray = aim(
        Point3::new(-1.6, 0.2, 0.6),
        Point3::new(0.0, 0.0, 0.0),
        16.0,
        1.0,
    );
    let r = t.inner_radius_m();
    let n_mc = 300_000;
    let mut on = 0usize;
    for d in mc_directions(&spray, n_mc, 9) {
        let at = |z: f64| {
            let s = (z - spray.origin.z) / d.z;
            let p = spray.origin + d * s;
            p.x.hypot(p.y)
        };
        if d.z < 0.0 && at(t.height_m) < r && at(t.liquid_z()) < r {
            on += 1;
        }
    }
    let want = on as f64 / n_mc as f64;
    assert!(
        want > 0.2 && want < 0.9,
        "the wall should shade part of the cone: {want}"
    );
    let mut f = field(&fire, AgentKind::Foam, 256);
    let mut got = 0.0;
    for _ in 0..64 {
        got += f.deposit(&fire, &spray, 1e-3).unwrap().on_cells_kg;
    }
    let got = got / f.ledger().discharged_kg;
    assert!((got - want).abs() < 0.01, "{got} vs Monte Carlo {want}");
    assert!(f.ledger().lost_structure_kg > 0.05 * f.ledger().discharged_kg);
}

/// A spray held on the middle of the −y side puts out the cells it covers; the cell straight
/// behind it on the +y side, hidden by the crib, keeps burning and gets no agent.
#[test]
fn spray_held_on_one_spot_puts_it_out_and_not_the_hidden_side() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let mut f = field(
        &fire,
        AgentKind::Powder,
        FireModel::for_class(FireClass::A).spray_rays,
    );
    let spot = Point3::new(0.35, -0.25, 0.52);
    let behind = Point3::new(0.35, 0.25, 0.52);
    let spray = aim(Point3::new(0.35, -1.3, 0.52), spot, 8.0, 0.4);
    let dt = 1e-3;
    for _ in 0..2000 {
        f.deposit(&fire, &spray, dt).unwrap();
        f.step(&fire, dt).unwrap();
    }
    let i_spot = fire.nearest_cell(&spot);
    let i_behind = fire.nearest_cell(&behind);
    assert_eq!(fire.cells()[i_spot].surface, SurfaceKind::CribMinusY);
    assert_eq!(fire.cells()[i_behind].surface, SurfaceKind::CribPlusY);
    let s = f.cell(i_spot);
    assert_eq!(s.phase, CellPhase::Out, "spot: {s:?}");
    assert!(s.agent_kg_m2 > f.effect().extinguish_kg_m2);
    let b = f.cell(i_behind);
    assert_eq!(b.phase, CellPhase::Burning, "hidden cell: {b:?}");
    assert_eq!(b.agent_kg, 0.0);
    assert!(b.intensity > 0.99);
    // Only cells of the −y side received agent, and they all lie inside the cone's footprint.
    let footprint_r = 1.05 * 8f64.to_radians().tan();
    for (i, cell) in fire.cells().iter().enumerate() {
        if f.cell(i).agent_kg > 0.0 {
            assert_eq!(cell.surface, SurfaceKind::CribMinusY);
            let d = (cell.centre - spot).norm();
            assert!(
                d < footprint_r + 0.08,
                "cell {i} at {d} m from the spot got agent"
            );
        }
    }
    // The rest of the fire still burns.
    assert!(f.burning_count() > fire.cell_count() - 20);
    // And the spot stays out for a while after the spray stops (powder holds it).
    for _ in 0..300 {
        f.step(&fire, 0.01).unwrap();
    }
    assert_eq!(f.cell(i_spot).phase, CellPhase::Out);
    assert_eq!(f.cell(i_behind).phase, CellPhase::Burning);
}

/// The ray pattern: inside the cone, uniform in solid angle, centred on the axis.
#[test]
fn ray_pattern_fills_the_cone_uniformly() {
    let spray = aim(Point3::origin(), Point3::new(1.0, 2.0, -0.5), 25.0, 1.0);
    let cmin = spray.half_angle_rad.cos();
    for k in [0u64, 1, 17] {
        let dirs = spray.directions(1000, k);
        assert_eq!(dirs.len(), 1000);
        let mut mean = Vector3::zeros();
        let mut inner = 0;
        // Half the cap's solid angle lies within cos θ ≥ (1 + cos α)/2.
        let half = (1.0 + cmin) / 2.0;
        for d in &dirs {
            let c = d.dot(&spray.axis);
            assert!(c >= cmin - 1e-12);
            if c >= half {
                inner += 1;
            }
            mean += d.into_inner();
        }
        assert!((inner as f64 / 1000.0 - 0.5).abs() < 0.01);
        let mean = mean / 1000.0;
        let perp = mean - spray.axis.into_inner() * mean.dot(&spray.axis);
        assert!(perp.norm() < 0.01, "pattern off-centre by {}", perp.norm());
    }
    assert_ne!(spray.directions(8, 0), spray.directions(8, 1));
}

#[test]
fn invalid_spray_names_the_field() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let mut f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
    let mut spray = aim(
        Point3::new(0.0, -2.0, 1.0),
        Point3::new(0.0, 0.0, 0.5),
        10.0,
        0.4,
    );
    spray.half_angle_rad = 2.0;
    let err = f.deposit(&fire, &spray, 1e-3).unwrap_err();
    assert!(matches!(
        err,
        FireError::InvalidParameter { ref field, .. } if field == "spray.half_angle_rad"
    ));
    spray.half_angle_rad = 0.1;
    spray.flow_kg_s = f64::NAN;
    assert!(f
        .deposit(&fire, &spray, 1e-3)
        .unwrap_err()
        .to_string()
        .contains("spray.flow_kg_s"));
    spray.flow_kg_s = 0.4;
    assert!(f.deposit(&fire, &spray, -1.0).is_err());
    // A field used with another fire is refused.
    let other = TestFire::new(FireClass::A, 21).unwrap();
    assert!(matches!(
        f.deposit(&other, &spray, 1e-3).unwrap_err(),
        FireError::FireMismatch { .. }
    ));
    // Nozzle inside the crib: everything is absorbed by the crib, nothing on cells.
    spray.origin = Point3::new(0.0, 0.0, 0.5);
    let r = f.deposit(&fire, &spray, 1e-3).unwrap();
    assert_eq!(r.on_cells_kg, 0.0);
    assert!((r.lost_structure_kg - r.discharged_kg).abs() < 1e-15);
    let hit = fire
        .cast_ray(&spray.origin, &spray.axis, 1.0)
        .map(|h| h.target);
    assert_eq!(hit, Some(HitTarget::Part(firetwin::fire::PartKind::Crib)));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// For any nozzle pose around (or inside, or under) any of three fires, one deposit's
    /// buckets add up to what was discharged and the ledger stays balanced.
    #[test]
    fn every_deposit_is_fully_accounted_for(
        which in 0usize..3,
        ox in -4.0f64..4.0, oy in -4.0f64..4.0, oz in -0.5f64..3.0,
        tx in -1.0f64..1.0, ty in -1.0f64..1.0, tz in 0.0f64..1.0,
        half in 0.02f64..1.2, range in 0.5f64..8.0, flow in 0.0f64..2.0,
    ) {
        let fire = match which {
            0 => TestFire::new(FireClass::A, 13).unwrap(),
            1 => TestFire::new(FireClass::A, 55).unwrap(),
            _ => TestFire::new(FireClass::B, 144).unwrap(),
        };
        let origin = Point3::new(ox, oy, oz);
        let target = Point3::new(tx, ty, tz);
        proptest::prop_assume!((target - origin).norm() > 1e-3);
        let mut spray = aim(origin, target, half.to_degrees(), flow);
        spray.range_m = range;
        let mut f = FireField::with_agent(&fire, AgentKind::Foam).unwrap();
        for _ in 0..3 {
            let r = f.deposit(&fire, &spray, 2e-3).unwrap();
            let sum = r.on_cells_kg + r.lost_ground_kg + r.lost_structure_kg + r.lost_range_kg;
            proptest::prop_assert!((sum - r.discharged_kg).abs() <= 1e-12 * r.discharged_kg.max(1e-300));
            f.step(&fire, 2e-3).unwrap();
        }
        let d = f.ledger().discharged_kg;
        proptest::prop_assert!(f.conservation_residual_kg().abs() <= 1e-12 * d.max(1e-300));
    }
}

/// The powder cloud: of a jet held on one spot, half stays on the cells the jet strikes and half
/// spreads over the cells within 3σ of them, round the crib's edge onto the top as well; no cell
/// farther away gets any, and not a gram is created or lost.
#[test]
fn the_powder_cloud_spreads_round_the_edge_within_three_sigma() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    // No loss on the cells, so that one step lets the cloud settle without changing a gram.
    let effect = AgentEffect {
        consumption_per_s: 0.0,
        decay_per_s: 0.0,
        ..AgentEffect::defaults(AgentKind::Powder, FireClass::A)
    };
    assert!(effect.cloud_fraction > 0.0);
    let sigma = effect.cloud_radius_m;
    let mut model = FireModel::for_class(FireClass::A);
    model.spray_rays = 256;
    let mut jet_only = field(&fire, AgentKind::Powder, 256);
    let mut f = FireField::new(&fire, model, effect.clone()).unwrap();
    // A narrow jet onto the top row of the −y face, 0.1 m below the top edge.
    let spot = Point3::new(0.35, -0.25, 0.71);
    let spray = aim(Point3::new(0.35, -1.3, 0.71), spot, 2.0, 0.4);
    for _ in 0..100 {
        jet_only.deposit(&fire, &spray, 1e-3).unwrap();
        f.deposit(&fire, &spray, 1e-3).unwrap();
    }
    // The cloud is airborne for CLOUD_AIRBORNE_S, then settles.
    assert!(f.airborne_kg() > 0.0);
    f.step(&fire, firetwin::fire::CLOUD_AIRBORNE_S + 0.01)
        .unwrap();
    assert_eq!(f.airborne_kg(), 0.0);
    let struck: Vec<usize> = (0..fire.cell_count())
        .filter(|&i| jet_only.cell(i).agent_kg > 0.0)
        .collect();
    let jet_total: f64 = struck.iter().map(|&i| jet_only.cell(i).agent_kg).sum();
    let total: f64 = (0..fire.cell_count()).map(|i| f.cell(i).agent_kg).sum();
    assert!(
        (total - jet_total).abs() < 1e-12 * jet_total.max(1.0),
        "{total} vs {jet_total}"
    );
    let mut on_top = 0.0;
    for (i, cell) in fire.cells().iter().enumerate() {
        let kg = f.cell(i).agent_kg;
        let nearest = struck
            .iter()
            .map(|&j| (fire.cells()[j].centre - cell.centre).norm())
            .fold(f64::INFINITY, f64::min);
        // (Cells at 3σ to round-off may go either way.)
        if nearest > 3.0 * sigma + 1e-6 {
            assert_eq!(kg, 0.0, "cell {i} {nearest:.2} m away got {kg} kg");
        } else if nearest < 3.0 * sigma - 1e-6 {
            assert!(kg > 0.0, "cell {i} {nearest:.2} m away got nothing");
        }
        if cell.surface == SurfaceKind::CribTop {
            on_top += kg;
        }
    }
    // What the struck cells keep: their own jet share less what leaves, plus the cloud back.
    let kept: f64 = struck.iter().map(|&i| f.cell(i).agent_kg).sum();
    assert!(kept > (1.0 - effect.cloud_fraction) * jet_total);
    assert!(kept < jet_total);
    assert!(on_top > 0.05 * jet_total, "top got {on_top} of {jet_total}");
}
