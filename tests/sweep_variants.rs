//! Variant URDFs: every swept dimension read back from the loaded variant is the requested
//! one, the beams are redrawn to their new length, masses carry their inertia, and nothing
//! but the edited values moves.

mod common;

use common::repo_path;
use firetwin::robot::RobotModel;
use firetwin::sweep::keys::{ArmDimension, UrdfKey};
use firetwin::sweep::urdf_variant::write_variant;

fn shipped_text() -> String {
    std::fs::read_to_string(repo_path("urdf/fire_manipulator.urdf")).unwrap()
}

fn load(text: &str) -> RobotModel {
    RobotModel::from_text(std::path::Path::new("variant.urdf"), text).expect("variant loads")
}

fn link<'a>(model: &'a RobotModel, name: &str) -> &'a urdf_rs::Link {
    model.urdf.links.iter().find(|l| l.name == name).unwrap()
}

#[test]
fn each_arm_dimension_reads_back_as_requested() {
    use ArmDimension::*;
    let text = shipped_text();
    let cases = [
        (A1, 0.15),
        (A2, 1.1),
        (A3, 1.45),
        (A4, 0.12),
        (A5, 0.1),
        (D1, 0.2),
        (Y5p, 0.05),
    ];
    let keys: Vec<UrdfKey> = cases.iter().map(|(d, _)| UrdfKey::Arm(*d)).collect();
    let read = |m: &RobotModel, d: ArmDimension| {
        let g = &m.geometry;
        match d {
            A1 => g.a1,
            A2 => g.a2,
            A3 => g.a3,
            A4 => g.a4,
            A5 => g.a5,
            D1 => g.d1,
            Y5p => g.y5p,
        }
    };
    let shipped = load(&text);
    // One at a time: only that dimension changes.
    for ((d, v), key) in cases.iter().zip(&keys) {
        let model = load(&write_variant(&text, &[(key, *v)]).unwrap());
        for (other, _) in cases {
            let expected = if other == *d {
                *v
            } else {
                read(&shipped, other)
            };
            assert_eq!(read(&model, other), expected, "{d:?} = {v}: {other:?}");
        }
    }
    // All at once, including two edits of the same origin (a1 and d1 are joint_b's x and z).
    let all: Vec<(&UrdfKey, f64)> = keys.iter().zip(cases.iter().map(|c| c.1)).collect();
    let model = load(&write_variant(&text, &all).unwrap());
    for (d, v) in cases {
        assert_eq!(read(&model, d), v, "{d:?}");
    }
}

#[test]
fn a_longer_link_3_is_redrawn_and_keeps_its_mass() {
    let text = shipped_text();
    let a3 = 1.45;
    let variant = write_variant(&text, &[(&UrdfKey::Arm(ArmDimension::A3), a3)]).unwrap();
    let model = load(&variant);
    let l3 = link(&model, "link_3");
    // The shipped link 3: a 22 kg box beam of 0.12 m × 0.12 m section along x.
    let (m, h) = (22.0, 0.12);
    for geometry in l3
        .visual
        .iter()
        .map(|v| (&v.geometry, &v.origin))
        .chain(l3.collision.iter().map(|c| (&c.geometry, &c.origin)))
    {
        let urdf_rs::Geometry::Box { size } = geometry.0 else {
            panic!("link_3 is drawn as a box");
        };
        assert_eq!(size.0, [a3, h, h]);
        assert_eq!(geometry.1.xyz.0, [a3 / 2.0, 0.0, 0.0]);
    }
    let inertial = &l3.inertial;
    assert_eq!(inertial.mass.value, m);
    assert_eq!(inertial.origin.xyz.0, [a3 / 2.0, 0.0, 0.0]);
    // The shipped moments are the box formula rounded to 4 decimals.
    let box_moment = m * (a3 * a3 + h * h) / 12.0;
    assert!((inertial.inertia.iyy - box_moment).abs() < 1e-4);
    assert!((inertial.inertia.izz - box_moment).abs() < 1e-4);
    assert_eq!(inertial.inertia.ixx, 0.0528);
    // Link 1 is a turret, not a beam from joint A to B: a1 moves the joint only.
    let variant = write_variant(&text, &[(&UrdfKey::Arm(ArmDimension::A1), 0.3)]).unwrap();
    let shipped = load(&text);
    let model = load(&variant);
    assert_eq!(
        format!("{:?}", link(&model, "link_1")),
        format!("{:?}", link(&shipped, "link_1"))
    );
}

#[test]
fn masses_scale_their_inertia_and_the_gauge_moves_both_tracks() {
    let text = shipped_text();
    let shipped = load(&text);
    let mass = UrdfKey::Mass("link_3".into());
    let a3 = UrdfKey::Arm(ArmDimension::A3);
    // Stretched first, then made heavier: the box formula with the new mass and length.
    let model = load(&write_variant(&text, &[(&mass, 44.0), (&a3, 2.0)]).unwrap());
    let l3 = link(&model, "link_3");
    assert_eq!(l3.inertial.mass.value, 44.0);
    assert!((l3.inertial.inertia.iyy - 44.0 * (4.0 + 0.0144) / 12.0).abs() < 2e-4);
    assert!((l3.inertial.inertia.ixx - 2.0 * 0.0528).abs() < 1e-12);
    assert!((model.arm_bodies[2].mass - shipped.arm_bodies[2].mass - 22.0).abs() < 1e-9);

    let chassis = UrdfKey::Mass("chassis".into());
    let model = load(&write_variant(&text, &[(&chassis, 400.0)]).unwrap());
    assert!((model.chassis.mass - shipped.chassis.mass - 100.0).abs() < 1e-9);

    let model = load(&write_variant(&text, &[(&UrdfKey::TrackGauge, 1.3)]).unwrap());
    assert!((model.chassis.track_gauge - 1.3).abs() < 1e-12);
    let y = |name: &str| {
        let j = model
            .urdf
            .joints
            .iter()
            .find(|j| j.child.link == name)
            .unwrap();
        j.origin.xyz.0[1]
    };
    assert_eq!((y("track_left"), y("track_right")), (0.65, -0.65));
}

#[test]
fn only_values_change_so_lines_stay_where_they_were() {
    let text = shipped_text();
    let a3 = UrdfKey::Arm(ArmDimension::A3);
    let mass = UrdfKey::Mass("link_5".into());
    let variant = write_variant(&text, &[(&a3, 1.5), (&mass, 5.0)]).unwrap();
    assert_eq!(variant.lines().count(), text.lines().count());
    let changed: Vec<usize> = text
        .lines()
        .zip(variant.lines())
        .enumerate()
        .filter(|(_, (a, b))| a != b)
        .map(|(i, _)| i)
        .collect();
    // joint_level's origin, link_3's two origins, two boxes, inertial origin and inertia;
    // link_5's mass and inertia.
    assert_eq!(changed.len(), 9, "changed lines {changed:?}");
    let (shipped, model) = (load(&text), load(&variant));
    for joint in ["joint_b", "joint_d", "joint_level", "joint_g"] {
        assert_eq!(
            shipped
                .joint_location(joint)
                .to_string()
                .replace("variant.urdf", ""),
            model
                .joint_location(joint)
                .to_string()
                .replace("variant.urdf", "")
        );
    }
}

#[test]
fn a_link_that_does_not_exist_is_refused() {
    let err =
        write_variant(&shipped_text(), &[(&UrdfKey::Mass("link_9".into()), 1.0)]).unwrap_err();
    assert!(err.contains("link_9"), "{err}");
}
