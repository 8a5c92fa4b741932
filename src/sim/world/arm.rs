//! The arm: link_1 .. link_5 as multibody links on the chassis, their revolute joints, and
//! the parallelogram's two impulse joints (the rods' pitch lock and θ3's stops).

use std::collections::BTreeMap;

use nalgebra::Vector3;
use rapier3d::glamx::Vec3;
use rapier3d::math::{Pose, Rotation};
use rapier3d::prelude::*;

use super::super::convert::{mass_properties, pose_f32, vec_f32};
use super::super::error::SimError;
use super::parts::{arm_link, link_shapes, model_err, robot_collider};
use super::{groups, RobotLayout, Sets};
use crate::robot::model::{pose_of, ARM_JOINTS};
use crate::robot::RobotModel;

/// The arm's Rapier objects, in [`ARM_JOINTS`] order (joint_a first).
#[derive(Debug, Clone)]
pub(crate) struct ArmHandles {
    /// The child body of each arm joint: link_1 .. link_5.
    pub bodies: [RigidBodyHandle; 5],
    pub joints: [MultibodyJointHandle; 5],
    /// Each joint's axis in its child link's frame.
    pub axes: [Vector3<f64>; 5],
    /// The pitch axis (joint_b's) in link_1's frame.
    pub pitch_axis: Vector3<f64>,
    /// The parallelogram: link_4's pitch locked to the turret's (link_1).
    pub loop_joint: ImpulseJointHandle,
    /// Each multibody joint's range (URDF coordinates, rad; none on the passive joint_level).
    pub limits: [Option<[f64; 2]>; 5],
    /// θ3's stops (link_3's pitch relative to the turret) and their range (paper θ3, rad).
    pub stop_joint: ImpulseJointHandle,
    pub stop_range: [f64; 2],
}

/// Rotation taking +x (the axis of Rapier's revolute joints) to `axis`.
fn x_to(axis: &Vector3<f64>) -> Rotation {
    Rotation::from_rotation_arc(Vec3::X, vec_f32(&axis.normalize()))
}

fn joint_axis(joint: &urdf_rs::Joint) -> Vector3<f64> {
    Vector3::from(joint.axis.xyz.0).normalize()
}

/// Adds the articulated arm on the `chassis` body, at the initial link poses.
pub(super) fn add(
    sets: &mut Sets,
    robot: &RobotLayout,
    chassis: RigidBodyHandle,
) -> Result<ArmHandles, SimError> {
    let chain = add_links(sets, robot, chassis)?;
    let (pitch_axis, loop_joint, stop_joint) =
        add_parallelogram(sets, robot.model, &chain.bodies, &chain.axes);
    let range = &robot.model.limits;
    Ok(ArmHandles {
        bodies: chain.bodies,
        joints: chain.joints,
        axes: chain.axes,
        pitch_axis,
        loop_joint,
        limits: chain.limits,
        stop_joint,
        stop_range: [range.q_lower[2], range.q_upper[2]],
    })
}

/// The arm's serial chain as Rapier holds it, in [`ARM_JOINTS`] order.
struct SerialChain {
    bodies: [RigidBodyHandle; 5],
    joints: [MultibodyJointHandle; 5],
    /// Each joint's axis in its child link's frame.
    axes: [Vector3<f64>; 5],
    /// Each joint's limits as Rapier holds them (f32), if it has any.
    limits: [Option<[f64; 2]>; 5],
}

/// The serial chain: each arm body with its colliders, then its revolute joint to its parent
/// (the chassis for joint_a), limited to the URDF's range.
fn add_links(
    sets: &mut Sets,
    robot: &RobotLayout,
    chassis: RigidBodyHandle,
) -> Result<SerialChain, SimError> {
    let model = robot.model;
    let mut handles = Vec::with_capacity(5);
    let mut joints = Vec::with_capacity(5);
    let mut axes = [Vector3::zeros(); 5];
    let mut limits = [None; 5];
    for i in 0..5 {
        let joint = model.joint(ARM_JOINTS[i]).expect("validated arm joint");
        let link = arm_link(model, i);
        let body = sets.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose_f32(&(robot.chassis_world * robot.rest[link])))
                .additional_mass_properties(mass_properties(&robot.parts.arm_inertia[i]))
                .can_sleep(false),
        );
        for part in &robot.parts.arm[i] {
            for (shape, at) in link_shapes(part.link)? {
                sets.colliders.insert_with_parent(
                    robot_collider(shape, &(part.pose * at), groups::arm()),
                    body,
                    &mut sets.bodies,
                );
            }
            sets.link_frames
                .push((part.link.name.clone(), body, part.pose));
        }
        let axis = joint_axis(joint);
        axes[i] = axis;
        let (parent, origin) = if i == 0 {
            (
                chassis,
                robot.frame.chassis_to_body * pose_of(&joint.origin),
            )
        } else {
            (handles[i - 1], pose_of(&joint.origin))
        };
        let frame1 = pose_f32(&origin) * Pose::from_rotation(x_to(&axis));
        let frame2 = Pose::from_rotation(x_to(&axis));
        let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(frame1)
            .local_frame2(frame2)
            .contacts_enabled(false);
        // joint_level's range is θ3's (motor D's crank stops); it is enforced between the
        // turret and link 3 (see `add_parallelogram`), where the stops are, not on the
        // passive joint whose motion the rods dictate.
        if ARM_JOINTS[i] != "joint_level" {
            let range = [joint.limit.lower as f32, joint.limit.upper as f32];
            builder = builder.limits(JointAxis::AngX, range);
            limits[i] = Some(range.map(f64::from));
        }
        let data = builder.build();
        let handle = sets
            .multibody_joints
            .insert(parent, body, data, true)
            .ok_or_else(|| model_err(link, "Rapier refused the multibody joint"))?;
        handles.push(body);
        joints.push(handle);
    }
    Ok(SerialChain {
        bodies: handles.try_into().expect("five arm bodies"),
        joints: joints.try_into().expect("five arm joints"),
        axes,
        limits,
    })
}

/// The parallelogram's rods, which a serial chain cannot hold: link_4 keeps the turret's
/// pitch, and θ3 (link_3's pitch relative to the turret) stays within motor D's stops.
/// Returns the pitch axis in link_1's frame, the loop-closing joint and the stops' joint.
fn add_parallelogram(
    sets: &mut Sets,
    model: &RobotModel,
    bodies: &[RigidBodyHandle; 5],
    axes: &[Vector3<f64>; 5],
) -> (Vector3<f64>, ImpulseJointHandle, ImpulseJointHandle) {
    // An impulse joint that locks only the rotation about the pitch axis closes the loop
    // link_1 -> link_4; the serial chain already fixes the other two rotations, so no row is
    // redundant.
    let pitch_in_l1 =
        pose_of(&model.joint(ARM_JOINTS[1]).expect("joint_b").origin).rotation * axes[1];
    let zero = model.link_poses(&BTreeMap::new());
    let l4_in_l1 = zero[arm_link(model, 0)].inverse() * zero[arm_link(model, 3)];
    let frame1 = Pose::from_rotation(x_to(&pitch_in_l1));
    let frame2 = pose_f32(&l4_in_l1).inverse() * frame1;
    let frame2 = Pose::from_rotation(frame2.rotation);
    let loop_data = GenericJointBuilder::new(JointAxesMask::ANG_X)
        .local_frame1(frame1)
        .local_frame2(frame2)
        .contacts_enabled(false)
        .build();
    let loop_joint = sets
        .impulse_joints
        .insert(bodies[0], bodies[3], loop_data, true);
    // θ3's range: a limit on link 3's pitch relative to the turret (every other axis free;
    // the chain fixes them).
    let l3_in_l1 = zero[arm_link(model, 0)].inverse() * zero[arm_link(model, 2)];
    let frame2 = pose_f32(&l3_in_l1).inverse() * frame1;
    let stop_data = GenericJointBuilder::new(JointAxesMask::empty())
        .local_frame1(frame1)
        .local_frame2(Pose::from_rotation(frame2.rotation))
        .limits(
            JointAxis::AngX,
            [
                model.limits.q_lower[2] as f32,
                model.limits.q_upper[2] as f32,
            ],
        )
        .contacts_enabled(false)
        .build();
    let stop_joint = sets
        .impulse_joints
        .insert(bodies[0], bodies[2], stop_data, true);
    (pitch_in_l1, loop_joint, stop_joint)
}
