//! The chassis body: the multibody root, its frame at its centre of mass, with the colliders
//! of every link fixed to it (the tracks' boxes among them).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use super::super::config::PlantConfig;
use super::super::convert::{mass_properties, pose_f32};
use super::super::error::SimError;
use super::parts::{link_shapes, robot_collider, Owner};
use super::{groups, RobotLayout, Sets};
use crate::robot::inertia::RigidInertia;
use crate::robot::model::TRACK_LINKS;

/// Where the chassis body's frame sits. Rapier integrates a free multibody root about its
/// body origin, so a root whose centre of mass is off its origin would turn about the wrong
/// point: the body frame is the chassis (URDF) frame moved to the centre of mass.
pub(super) struct ChassisFrame {
    /// The body origin in the chassis frame: the centre of mass.
    pub com: Vector3<f64>,
    /// The body frame in the chassis frame.
    pub body_in_chassis: Isometry3<f64>,
    /// The chassis frame in the body frame.
    pub chassis_to_body: Isometry3<f64>,
}

impl ChassisFrame {
    pub fn at_com_of(inertia: &RigidInertia) -> Self {
        let com = inertia.com;
        let body_in_chassis =
            Isometry3::from_parts(Translation3::from(com), UnitQuaternion::identity());
        Self {
            com,
            body_in_chassis,
            chassis_to_body: body_in_chassis.inverse(),
        }
    }
}

/// Adds the chassis body (fixed on a test stand) with its links' colliders.
pub(super) fn add(
    sets: &mut Sets,
    config: &PlantConfig,
    robot: &RobotLayout,
) -> Result<RigidBodyHandle, SimError> {
    let (parts, frame) = (&robot.parts, &robot.frame);
    // About the body origin, which is the centre of mass.
    let inertia = RigidInertia {
        com: Vector3::zeros(),
        ..parts.chassis_inertia
    };
    let builder = if config.chassis_fixed {
        RigidBodyBuilder::fixed()
    } else {
        RigidBodyBuilder::dynamic()
    };
    let chassis = sets.bodies.insert(
        builder
            .pose(pose_f32(&(robot.chassis_world * frame.body_in_chassis)))
            .additional_mass_properties(mass_properties(&inertia))
            .can_sleep(false),
    );
    for part in &parts.chassis {
        let pose = frame.chassis_to_body * part.pose;
        // The tracks' boxes meet only obstacles; a welded arm keeps the arm's group.
        let group = if TRACK_LINKS.contains(&part.link.name.as_str()) {
            groups::track()
        } else if matches!(part.owner, Owner::Arm(_)) {
            groups::arm()
        } else {
            groups::chassis()
        };
        for (shape, at) in link_shapes(part.link)? {
            sets.colliders.insert_with_parent(
                robot_collider(shape, &(pose * at), group),
                chassis,
                &mut sets.bodies,
            );
        }
        sets.link_frames
            .push((part.link.name.clone(), chassis, pose));
    }
    Ok(chassis)
}
