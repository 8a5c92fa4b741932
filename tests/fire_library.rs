//! Test-fire library: ratings table, crib and tray dimensions, shapes, calibration tables.

use firetwin::fire::{
    valid_ratings, AgentEffect, AgentEffectPatch, AgentKind, BurningSurface, FireClass, FireError,
    FireModel, FireModelPatch, Footprint, PartKind, RatingSource, SurfaceKind, TestFire,
};
use nalgebra::{Point3, Unit, Vector3};

/// Crib lengths against the "n × 100 mm" rule quoted in DESIGN.md (13A = 1.3 m, 55A = 5.5 m),
/// and the fixed width, height (14 × 39 mm) and stand height.
#[test]
fn crib_dimensions_match_the_table() {
    for (rating, length) in [
        (5, 0.5),
        (13, 1.3),
        (20, 2.0),
        (27, 2.7),
        (43, 4.3),
        (55, 5.5),
    ] {
        let fire = TestFire::new(FireClass::A, rating).unwrap();
        let crib = fire.crib().expect("class A has a crib");
        assert!((crib.length_m - length).abs() < 1e-12, "{rating}A");
        assert!((crib.width_m - 0.5).abs() < 1e-12);
        // "about 560 mm high": 14 layers of 39 mm.
        assert!((crib.height_m - 0.546).abs() < 1e-12);
        assert!((crib.height_m - 0.56).abs() < 0.02);
        assert!((crib.stand_height_m - 0.25).abs() < 1e-12);
        assert!((fire.top_z() - 0.796).abs() < 1e-12);
        assert_eq!(
            fire.footprint(),
            Footprint::Rectangle {
                half_x: length / 2.0,
                half_y: 0.25
            }
        );
        assert!(fire.tray().is_none());
    }
}

/// Tray diameters against DESIGN.md's quoted values (13B ≈ 0.72 m, 55B ≈ 1.48 m,
/// 233B ≈ 3.0 m), and the liquid volume split.
#[test]
fn tray_dimensions_match_the_table() {
    for (rating, diameter, tol) in [(13, 0.72, 0.01), (55, 1.48, 0.01), (233, 3.0, 0.06)] {
        let fire = TestFire::new(FireClass::B, rating).unwrap();
        let tray = fire.tray().expect("class B has a tray");
        assert!(
            (tray.diameter_m - diameter).abs() < tol,
            "{rating}B: {} m",
            tray.diameter_m
        );
        // n litres, 1/3 water, 2/3 heptane; the liquid volume fits the inner cylinder.
        assert!((tray.fuel_l + tray.water_l - rating as f64).abs() < 1e-9);
        assert!((tray.fuel_l / tray.water_l - 2.0).abs() < 1e-9);
        let vol = std::f64::consts::PI * tray.inner_radius_m().powi(2) * tray.liquid_depth_m();
        assert!((vol * 1e3 - rating as f64).abs() < 1e-9);
        assert!(tray.liquid_z() < fire.top_z());
        match fire.footprint() {
            Footprint::Circle { radius } => {
                assert!(radius > diameter / 2.0 - tol && radius < diameter / 2.0 + tol + 0.01)
            }
            f => panic!("tray footprint should be a circle, got {f:?}"),
        }
    }
}

#[test]
fn unknown_rating_errors_and_lists_the_valid_ones() {
    let err = TestFire::new(FireClass::A, 14).unwrap_err();
    assert!(matches!(err, FireError::UnknownRating { rating: 14, .. }));
    let msg = err.to_string();
    for r in ["5A", "8A", "13A", "20A", "21A", "27A", "34A", "43A", "55A"] {
        assert!(msg.contains(r), "message {msg:?} should list {r}");
    }
    let msg = TestFire::new(FireClass::B, 100).unwrap_err().to_string();
    for r in [
        "8B", "13B", "21B", "34B", "55B", "70B", "89B", "113B", "144B", "183B", "233B",
    ] {
        assert!(msg.contains(r), "message {msg:?} should list {r}");
    }
    assert!(msg.contains("100B"));
    // The class parser and the agent parser name the bad value and the valid ones too.
    let msg = "C".parse::<FireClass>().unwrap_err().to_string();
    assert!(msg.contains("\"C\"") && msg.contains("\"A\"") && msg.contains("\"B\""));
    let msg = "halon".parse::<AgentKind>().unwrap_err().to_string();
    assert!(msg.contains("halon") && msg.contains("powder") && msg.contains("co2"));
    assert_eq!("CO2".parse::<AgentKind>().unwrap(), AgentKind::Co2);
}

#[test]
fn every_listed_rating_builds_and_sources_are_tagged() {
    for class in [FireClass::A, FireClass::B] {
        for &r in valid_ratings(class) {
            let fire = TestFire::new(class, r).unwrap();
            assert_eq!(fire.label(), format!("{r}{class}"));
            assert!(fire.cell_count() > 0);
        }
    }
    let src = |c, r| TestFire::new(c, r).unwrap().rating_source();
    assert_eq!(src(FireClass::A, 20), RatingSource::Paper);
    assert_eq!(src(FireClass::A, 55), RatingSource::En3Iso7165);
    assert_eq!(src(FireClass::A, 89), RatingSource::Iso11601Assumed);
    assert_eq!(src(FireClass::B, 233), RatingSource::En3Iso7165);
    assert_eq!(src(FireClass::B, 377), RatingSource::Iso11601Assumed);
}

/// Cells tile the exposed surfaces exactly: crib top + four sides, or the liquid disc.
#[test]
fn cells_tile_the_exposed_surfaces() {
    for rating in [13, 20, 55] {
        let fire = TestFire::new(FireClass::A, rating).unwrap();
        let c = fire.crib().unwrap();
        let expected =
            c.length_m * c.width_m + 2.0 * c.length_m * c.height_m + 2.0 * c.width_m * c.height_m;
        assert!((fire.burning_area_m2() - expected).abs() < 1e-9 * expected);
        let surfaces = fire.surfaces();
        assert_eq!(surfaces.len(), 5);
        for cell in fire.cells() {
            // Every cell centre lies on the envelope, with an outward normal.
            let he = c.half_extents();
            let p = cell.centre - c.centre();
            let n = cell.normal.into_inner();
            let along = p.dot(&n);
            let half = he.dot(&n.abs());
            assert!((along - half).abs() < 1e-9, "cell off its face: {cell:?}");
            assert!(cell.surface != SurfaceKind::Liquid);
            assert!(cell.area_m2 <= fire.cell_size_m().powi(2) + 1e-12);
        }
    }
    for rating in [13, 233] {
        let fire = TestFire::new(FireClass::B, rating).unwrap();
        let t = fire.tray().unwrap();
        let expected = std::f64::consts::PI * t.inner_radius_m().powi(2);
        assert!((fire.burning_area_m2() - expected).abs() < 1e-9 * expected);
        match fire.surfaces()[..] {
            [BurningSurface::Disc { centre, radius }] => {
                assert!((radius - t.inner_radius_m()).abs() < 1e-12);
                assert!((centre.z - t.liquid_z()).abs() < 1e-12);
            }
            ref s => panic!("expected one disc, got {s:?}"),
        }
        for cell in fire.cells() {
            assert!(cell.centre.coords.xy().norm() < t.inner_radius_m());
            assert_eq!(cell.surface, SurfaceKind::Liquid);
        }
    }
}

/// Neighbour lists are symmetric, exclude the cell itself, and connect across crib edges.
#[test]
fn neighbours_are_symmetric_and_cross_edges() {
    for fire in [
        TestFire::new(FireClass::A, 13).unwrap(),
        TestFire::new(FireClass::B, 55).unwrap(),
    ] {
        for i in 0..fire.cell_count() {
            let n = fire.neighbours(i);
            assert!(
                !n.is_empty() && n.len() <= 12,
                "cell {i}: {} neighbours",
                n.len()
            );
            for &j in n {
                assert_ne!(j as usize, i);
                assert!(fire.neighbours(j as usize).contains(&(i as u32)));
                let d = (fire.cells()[i].centre - fire.cells()[j as usize].centre).norm();
                assert!(
                    d < 2.0 * fire.cell_size_m(),
                    "neighbours {i},{j} {d} m apart"
                );
            }
        }
    }
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let top = fire.nearest_cell(&Point3::new(0.0, -0.24, 0.796));
    let side = fire.nearest_cell(&Point3::new(0.0, -0.25, 0.79));
    assert_eq!(fire.cells()[top].surface, SurfaceKind::CribTop);
    assert_eq!(fire.cells()[side].surface, SurfaceKind::CribMinusY);
    assert!(fire.neighbours(top).contains(&(side as u32)));
}

/// Parry shapes: the crib envelope's AABB is the crib; the stand is under it and reaches the
/// ground; the tray wall encloses the liquid. Ray casts classify what they hit.
#[test]
fn shapes_and_ray_casts() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let crib = fire
        .parts()
        .iter()
        .find(|p| p.kind == PartKind::Crib)
        .unwrap();
    let aabb = crib.shape.compute_aabb(&crib.pose);
    assert!((aabb.mins.x + 1.0).abs() < 1e-6 && (aabb.maxs.x - 1.0).abs() < 1e-6);
    assert!((aabb.mins.z - 0.25).abs() < 1e-6 && (aabb.maxs.z - 0.796).abs() < 1e-6);
    let stand: Vec<_> = fire
        .parts()
        .iter()
        .filter(|p| matches!(p.kind, PartKind::StandLeg | PartKind::StandRail))
        .collect();
    assert!(stand.len() >= 6);
    for p in &stand {
        let a = p.shape.compute_aabb(&p.pose);
        assert!(a.maxs.z <= 0.25 + 1e-6 && a.mins.z >= -1e-6);
        assert!(a.mins.x >= -1.0 - 1e-6 && a.maxs.x <= 1.0 + 1e-6);
    }
    assert_eq!(fire.colliders().count(), fire.parts().len());
    let _compound = fire.compound();

    let down = Unit::new_normalize(Vector3::new(0.0, 0.0, -1.0));
    let hit = fire
        .cast_ray(&Point3::new(0.33, 0.1, 3.0), &down, 10.0)
        .unwrap();
    assert!((hit.point.z - 0.796).abs() < 1e-9 && (hit.distance_m - 2.204).abs() < 1e-6);
    match hit.target {
        firetwin::fire::HitTarget::Cell(i) => {
            assert_eq!(fire.cells()[i].surface, SurfaceKind::CribTop);
            assert!((fire.cells()[i].centre.x - 0.33).abs() <= 0.05);
        }
        t => panic!("expected a top cell, got {t:?}"),
    }
    let hit = fire
        .cast_ray(&Point3::new(1.5, 0.0, 3.0), &down, 10.0)
        .unwrap();
    assert_eq!(hit.target, firetwin::fire::HitTarget::Ground);
    assert!(fire
        .cast_ray(&Point3::new(1.5, 0.0, 3.0), &down, 2.0)
        .is_none());
    // Up from under the crib, between the rails: the underside absorbs.
    let up = Unit::new_normalize(Vector3::new(0.0, 0.0, 1.0));
    let hit = fire
        .cast_ray(&Point3::new(0.0, 0.0, 0.1), &up, 10.0)
        .unwrap();
    assert_eq!(hit.target, firetwin::fire::HitTarget::Part(PartKind::Crib));

    let fire = TestFire::new(FireClass::B, 55).unwrap();
    let t = *fire.tray().unwrap();
    assert!(fire.colliders().all(|p| p.kind != PartKind::Liquid));
    // Straight down into the tray: the liquid surface.
    let hit = fire
        .cast_ray(&Point3::new(0.2, 0.1, 2.0), &down, 10.0)
        .unwrap();
    assert!(matches!(hit.target, firetwin::fire::HitTarget::Cell(_)));
    assert!((hit.point.z - t.liquid_z()).abs() < 1e-12);
    // Horizontally at mid-wall height from outside: the wall.
    let side = Unit::new_normalize(Vector3::new(-1.0, 0.0, 0.0));
    let hit = fire
        .cast_ray(&Point3::new(3.0, 0.0, 0.1), &side, 10.0)
        .unwrap();
    assert_eq!(
        hit.target,
        firetwin::fire::HitTarget::Part(PartKind::TrayWall)
    );
    assert!((hit.point.x - t.outer_radius_m()).abs() < 2e-3);
}

#[test]
fn footprint_signed_distance() {
    let r = Footprint::Rectangle {
        half_x: 1.0,
        half_y: 0.25,
    };
    assert!((r.signed_distance([2.0, 0.0]) - 1.0).abs() < 1e-12);
    assert!((r.signed_distance([0.0, 0.0]) + 0.25).abs() < 1e-12);
    assert!((r.signed_distance([4.0, 4.25]) - 5.0).abs() < 1e-12);
    assert!(r.contains([1.0, 0.25]) && !r.contains([1.0, 0.26]));
    let c = Footprint::Circle { radius: 1.5 };
    assert!((c.signed_distance([3.0, 4.0]) - 3.5).abs() < 1e-12);
}

#[test]
fn sticks_fill_the_crib_as_described() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let crib = fire.crib().unwrap();
    let sticks = crib.sticks();
    // 7 longitudinal layers of 5 sticks, 7 transverse layers of 13 sticks.
    assert_eq!(sticks.len(), 7 * 5 + 7 * 13);
    let top = sticks
        .iter()
        .map(|s| s.centre.z + s.half_extents.z)
        .fold(f64::MIN, f64::max);
    assert!((top - crib.top_z()).abs() < 1e-12);
    for s in &sticks {
        assert!((s.centre.x.abs() + s.half_extents.x) <= crib.length_m / 2.0 + 1e-12);
        assert!((s.centre.y.abs() + s.half_extents.y) <= crib.width_m / 2.0 + 1e-12);
        // 39 mm section.
        let dims = [s.half_extents.x, s.half_extents.y, s.half_extents.z];
        assert_eq!(
            dims.iter().filter(|d| (**d - 0.0195).abs() < 1e-12).count(),
            2
        );
    }
}

/// The calibration tables round-trip through TOML, patches override single fields and reject
/// unknown ones, and invalid values name their field.
#[test]
fn calibration_tables_in_toml() {
    let patch: FireModelPatch = toml::from_str("reignite_delay_s = 2.5\nhold_s = 60.0").unwrap();
    let m = patch.apply(&FireModel::for_class(FireClass::A));
    assert_eq!(m.reignite_delay_s, 2.5);
    assert_eq!(m.hold_s, 60.0);
    assert_eq!(
        m.flame_temp_k,
        FireModel::for_class(FireClass::A).flame_temp_k
    );
    let err = toml::from_str::<FireModelPatch>("reignite_dealy_s = 2.5").unwrap_err();
    assert!(err.to_string().contains("reignite_dealy_s"));

    let patch: AgentEffectPatch = toml::from_str("extinguish_kg_m2 = 0.4").unwrap();
    let e = AgentEffect::resolve(AgentKind::Water, FireClass::A, &patch).unwrap();
    assert_eq!(e.extinguish_kg_m2, 0.4);
    assert_eq!(
        e.hold_kg_m2,
        AgentEffect::defaults(AgentKind::Water, FireClass::A).hold_kg_m2
    );
    let bad: AgentEffectPatch = toml::from_str("hold_kg_m2 = -1.0").unwrap();
    let msg = AgentEffect::resolve(AgentKind::Foam, FireClass::B, &bad)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("invalid hold_kg_m2") && msg.contains("-1"),
        "{msg}"
    );

    for class in [FireClass::A, FireClass::B] {
        let m = FireModel::for_class(class);
        m.validate().unwrap();
        let s = toml::to_string(&m).unwrap();
        assert_eq!(toml::from_str::<FireModel>(&s).unwrap(), m);
        for agent in AgentKind::ALL {
            AgentEffect::defaults(agent, class).validate().unwrap();
        }
    }
    assert!(FireModelPatch::default().is_empty());
    let msg = TestFire::with_cell_size(FireClass::A, 13, 0.0)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("cell_size_m"), "{msg}");
}

/// How a scenario embeds the calibrations: `[fire] class, rating` with a `[fire.model]`
/// override table, and an `[agent]` override table for the extinguisher's agent.
#[test]
fn scenario_style_embedding() {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct FireTable {
        class: FireClass,
        rating: u32,
        #[serde(default)]
        model: FireModelPatch,
    }
    #[derive(serde::Deserialize)]
    struct Scenario {
        fire: FireTable,
        #[serde(default)]
        agent: AgentEffectPatch,
    }
    let s: Scenario = toml::from_str(
        r#"
        [fire]
        class = "B"
        rating = 55
        [fire.model]
        reignite_delay_s = 3.0
        [agent]
        hold_kg_m2 = 0.2
        "#,
    )
    .unwrap();
    let fire = TestFire::new(s.fire.class, s.fire.rating).unwrap();
    assert_eq!(fire.label(), "55B");
    let model = FireModel::resolve(fire.class(), &s.fire.model).unwrap();
    assert_eq!(model.reignite_delay_s, 3.0);
    assert_eq!(
        model.out_temp_k,
        FireModel::for_class(FireClass::B).out_temp_k
    );
    let effect = AgentEffect::resolve(AgentKind::Powder, fire.class(), &s.agent).unwrap();
    assert_eq!(effect.hold_kg_m2, 0.2);
    assert_eq!(
        effect.extinguish_kg_m2,
        AgentEffect::defaults(AgentKind::Powder, FireClass::B).extinguish_kg_m2
    );
    // Without the override tables the defaults apply.
    let s: Scenario = toml::from_str("[fire]\nclass = \"A\"\nrating = 20").unwrap();
    assert!(s.fire.model.is_empty() && s.agent.is_empty());
    assert!(toml::from_str::<Scenario>("[fire]\nclass = \"C\"\nrating = 20").is_err());
}

#[test]
fn fire_types_can_cross_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<TestFire>();
    send_sync::<firetwin::fire::FireField>();
    send_sync::<firetwin::fire::ThermalCamera>();
}
