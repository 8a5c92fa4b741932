//! Which Rapier body carries each URDF link, the bodies' inertias composed from their links',
//! and the links' collision shapes as Rapier colliders.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use super::super::config::{ArmMode, PlantConfig};
use super::super::convert::pose_f32;
use super::super::error::SimError;
use crate::robot::inertia::RigidInertia;
use crate::robot::model::{link_inertia, pose_of, ARM_JOINTS};
use crate::robot::RobotModel;

/// Friction of the robot's own colliders. Contact pairs combine with `Min`, so the friction
/// of a contact is the environment's coefficient (ground or obstacle) from the config.
const ROBOT_FRICTION: f32 = 1.0e3;

/// Which Rapier body a URDF link rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Owner {
    Chassis,
    /// Index into [`ARM_JOINTS`]: the body is the child link of that joint.
    Arm(usize),
}

/// One URDF link placed in the frame of its body's link.
pub(super) struct Part<'a> {
    pub link: &'a urdf_rs::Link,
    /// The link frame in the body link's frame.
    pub pose: Isometry3<f64>,
    /// The body the URDF gives it; a welded arm's links ride on the chassis but keep their
    /// arm collision group.
    pub owner: Owner,
}

/// The URDF links grouped by the Rapier body that carries them, and each body's inertia.
pub(super) struct BodyParts<'a> {
    /// The chassis body's links, in the chassis (URDF) frame.
    pub chassis: Vec<Part<'a>>,
    /// Each arm body's links, in the frame of the child link of its joint; empty unless the
    /// arm is articulated.
    pub arm: [Vec<Part<'a>>; 5],
    /// The chassis body's inertia in the chassis frame (its centre of mass off the origin).
    pub chassis_inertia: RigidInertia,
    /// Each arm body's inertia in its link's frame.
    pub arm_inertia: [RigidInertia; 5],
}

pub(super) fn model_err(link: &str, problem: impl Into<String>) -> SimError {
    SimError::Model {
        link: link.to_string(),
        problem: problem.into(),
    }
}

/// Where the extinguisher sits on the chassis: the origin of the chassis body's visual whose
/// mesh is named `extinguisher`, else the chassis' origin (chassis frame, m).
fn extinguisher_mount(chassis: &[Part]) -> nalgebra::Vector3<f64> {
    chassis
        .iter()
        .find_map(|part| {
            part.link.visual.iter().find_map(|v| match &v.geometry {
                urdf_rs::Geometry::Mesh { filename, .. } if filename.contains("extinguisher") => {
                    let o = v.origin.xyz;
                    Some((part.pose * nalgebra::Point3::new(o[0], o[1], o[2])).coords)
                }
                _ => None,
            })
        })
        .unwrap_or_else(nalgebra::Vector3::zeros)
}

/// The child link of arm joint `i` (link_1 .. link_5).
pub(super) fn arm_link(model: &RobotModel, i: usize) -> &str {
    &model
        .joint(ARM_JOINTS[i])
        .expect("validated arm joint")
        .child
        .link
}

impl<'a> BodyParts<'a> {
    /// Every link on its body by the arm mode (articulated: its own arm body; welded: the
    /// chassis, at its pose for the initial joint values `rest`; absent: nowhere), and the
    /// payload at the nozzle point P (ArmDynamics puts it there too).
    pub fn assign(
        model: &'a RobotModel,
        config: &PlantConfig,
        rest: &BTreeMap<String, Isometry3<f64>>,
    ) -> Result<Self, SimError> {
        let owners = owners(model)?;
        let mut chassis: Vec<Part> = Vec::new();
        let mut arm: [Vec<Part>; 5] = Default::default();
        for link in &model.urdf.links {
            let (owner, pose) = owners[&link.name];
            let part = |pose| Part { link, pose, owner };
            match (owner, config.arm) {
                (Owner::Chassis, _) => chassis.push(part(pose)),
                (Owner::Arm(i), ArmMode::Articulated) => arm[i].push(part(pose)),
                (Owner::Arm(i), ArmMode::Welded) => {
                    chassis.push(part(rest[arm_link(model, i)] * pose))
                }
                (Owner::Arm(_), ArmMode::Absent) => {}
            }
        }
        let compose = |parts: &[Part]| {
            parts.iter().fold(RigidInertia::ZERO, |acc, p| {
                acc.combined(&link_inertia(p.link).transformed(&p.pose))
            })
        };
        let mut chassis_inertia = compose(&chassis);
        if config.extinguisher_mass_change_kg != 0.0 {
            let at = extinguisher_mount(&chassis);
            chassis_inertia = chassis_inertia.combined(&RigidInertia::point_mass(
                config.extinguisher_mass_change_kg,
                at,
            ));
        }
        let mut arm_inertia: [RigidInertia; 5] = std::array::from_fn(|i| compose(&arm[i]));
        if config.payload_kg > 0.0 && config.arm != ArmMode::Absent {
            let p = model.nozzle_mount.translation.vector;
            let payload = RigidInertia::point_mass(config.payload_kg, p);
            match config.arm {
                ArmMode::Articulated => arm_inertia[4] = arm_inertia[4].combined(&payload),
                ArmMode::Welded => {
                    let at = rest[arm_link(model, 4)];
                    chassis_inertia = chassis_inertia.combined(&payload.transformed(&at));
                }
                ArmMode::Absent => {}
            }
        }
        Ok(Self {
            chassis,
            arm,
            chassis_inertia,
            arm_inertia,
        })
    }

    /// The whole robot at its initial pose, in the chassis frame.
    pub fn robot_inertia(
        &self,
        model: &RobotModel,
        config: &PlantConfig,
        rest: &BTreeMap<String, Isometry3<f64>>,
    ) -> RigidInertia {
        (0..5).fold(self.chassis_inertia, |acc, i| match config.arm {
            ArmMode::Articulated => {
                acc.combined(&self.arm_inertia[i].transformed(&rest[arm_link(model, i)]))
            }
            _ => acc,
        })
    }
}

/// The link that owns each URDF link, and the link's pose in the owner's frame. Walks up
/// through fixed joints to the root or to the child of an arm joint.
fn owners(model: &RobotModel) -> Result<BTreeMap<String, (Owner, Isometry3<f64>)>, SimError> {
    let parent_joint: BTreeMap<&str, &urdf_rs::Joint> = model
        .urdf
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let mut out = BTreeMap::new();
    for link in &model.urdf.links {
        let mut pose = Isometry3::identity();
        let mut at = link.name.as_str();
        let owner = loop {
            let Some(joint) = parent_joint.get(at) else {
                break Owner::Chassis;
            };
            if let Some(i) = ARM_JOINTS.iter().position(|n| *n == joint.name) {
                break Owner::Arm(i);
            }
            if joint.joint_type != urdf_rs::JointType::Fixed {
                return Err(model_err(
                    &link.name,
                    format!(
                        "hangs from the movable joint '{}', which is not an arm joint; the \
                         plant simulates only the arm joints",
                        joint.name
                    ),
                ));
            }
            pose = pose_of(&joint.origin) * pose;
            at = &joint.parent.link;
        };
        out.insert(link.name.clone(), (owner, pose));
    }
    Ok(out)
}

/// Rapier shapes of a link's URDF collision elements, each with its pose in the link frame.
pub(super) fn link_shapes(
    link: &urdf_rs::Link,
) -> Result<Vec<(SharedShape, Isometry3<f64>)>, SimError> {
    let mut shapes = Vec::new();
    for c in &link.collision {
        let origin = pose_of(&c.origin);
        // Rapier's cylinders and capsules lie along y, URDF's along z.
        let z_up = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        );
        let shape = match &c.geometry {
            urdf_rs::Geometry::Box { size } => (
                SharedShape::cuboid(
                    size.0[0] as f32 / 2.0,
                    size.0[1] as f32 / 2.0,
                    size.0[2] as f32 / 2.0,
                ),
                origin,
            ),
            urdf_rs::Geometry::Cylinder { radius, length } => (
                SharedShape::cylinder(*length as f32 / 2.0, *radius as f32),
                origin * z_up,
            ),
            urdf_rs::Geometry::Capsule { radius, length } => (
                SharedShape::capsule_y(*length as f32 / 2.0, *radius as f32),
                origin * z_up,
            ),
            urdf_rs::Geometry::Sphere { radius } => (SharedShape::ball(*radius as f32), origin),
            urdf_rs::Geometry::Mesh { filename, .. } => {
                return Err(model_err(
                    &link.name,
                    format!(
                        "mesh collisions ('{filename}') are not supported by the plant; use \
                         boxes, cylinders, capsules or spheres"
                    ),
                ))
            }
        };
        shapes.push(shape);
    }
    Ok(shapes)
}

/// A collider of the robot: massless (the body's mass properties are the URDF inertials),
/// with the robot's friction and no bounce.
pub(super) fn robot_collider(
    shape: SharedShape,
    pose: &Isometry3<f64>,
    groups: InteractionGroups,
) -> ColliderBuilder {
    ColliderBuilder::new(shape)
        .position(pose_f32(pose))
        .density(0.0)
        .friction(ROBOT_FRICTION)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(0.0)
        .collision_groups(groups)
}
