//! Assembly of the Rapier world from the [`RobotModel`]: ground, obstacles, the chassis body,
//! the arm links and their joints, the parallelogram's loop-closing joint and the track shoes.
//!
//! Every URDF link is assigned to one Rapier body: the chassis body (the root link and
//! everything fixed to it) or one arm body (the child of an arm joint and everything fixed
//! to it, e.g. the nozzle on link_5). The mass properties of a body are the composition of
//! its links' URDF inertials; its colliders are its links' URDF collision shapes.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector4};
use rapier3d::glamx::Vec3;
use rapier3d::math::{Pose, Rotation};
use rapier3d::prelude::*;

use super::config::{ArmMode, PlantConfig};
use super::convert::{mass_properties, pose_f32, vec_f32};
use super::error::SimError;
use super::tracks::{self, DriveReading, TrackHooks, TrackStation};
use crate::robot::coords;
use crate::robot::inertia::RigidInertia;
use crate::robot::model::{pose_of, ARM_JOINTS, TRACK_LINKS};
use crate::robot::RobotModel;

/// Collision groups. The robot never collides with itself (the joint limits keep the arm
/// off the deck); the track boxes meet obstacles but not the ground, and the track shoes meet
/// the ground only (they stand for the belt's run under the road wheels).
pub(crate) mod groups {
    use rapier3d::prelude::{Group, InteractionGroups, InteractionTestMode};

    const GROUND: Group = Group::GROUP_1;
    const CHASSIS: Group = Group::GROUP_2;
    const TRACK: Group = Group::GROUP_3;
    const SHOE: Group = Group::GROUP_4;
    const ARM: Group = Group::GROUP_5;
    const OBSTACLE: Group = Group::GROUP_6;

    const fn groups(member: Group, filter: Group) -> InteractionGroups {
        InteractionGroups::new(member, filter, InteractionTestMode::And)
    }

    pub const fn ground() -> InteractionGroups {
        groups(GROUND, CHASSIS.union(SHOE).union(ARM))
    }
    pub const fn obstacle() -> InteractionGroups {
        groups(OBSTACLE, CHASSIS.union(TRACK).union(ARM))
    }
    pub const fn chassis() -> InteractionGroups {
        groups(CHASSIS, GROUND.union(OBSTACLE))
    }
    pub const fn track() -> InteractionGroups {
        groups(TRACK, OBSTACLE)
    }
    pub const fn shoe() -> InteractionGroups {
        groups(SHOE, GROUND)
    }
    pub const fn arm() -> InteractionGroups {
        groups(ARM, GROUND.union(OBSTACLE))
    }
}

/// Friction of the robot's own colliders. Contact pairs combine with `Min`, so the friction
/// of a contact is the environment's coefficient (ground or obstacle) from the config.
const ROBOT_FRICTION: f32 = 1.0e3;

/// Which Rapier body a URDF link rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owner {
    Chassis,
    /// Index into [`ARM_JOINTS`]: the body is the child link of that joint.
    Arm(usize),
}

/// One URDF link placed in the frame of its body's link.
struct Part<'a> {
    link: &'a urdf_rs::Link,
    /// The link frame in the body link's frame.
    pose: Isometry3<f64>,
}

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
}

/// One track contact station: its shoe body, the shoe's ball collider, and the drive joint
/// that holds the shoe on the chassis.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StationHandles {
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    pub layout: TrackStation,
}

/// One track's belt carrier: the body the track's shoes are welded to, on the drive joint.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BeltHandles {
    pub body: RigidBodyHandle,
    /// The carrier's station (the track link's origin) in the chassis frame.
    pub station: Vector3<f64>,
    pub spring: tracks::DriveSpring,
}

/// The Rapier world and the handles the plant reads and drives.
pub(crate) struct World {
    pub gravity: Vec3,
    pub params: IntegrationParameters,
    pub pipeline: PhysicsPipeline,
    pub islands: IslandManager,
    pub broad_phase: DefaultBroadPhase,
    pub narrow_phase: NarrowPhase,
    pub bodies: RigidBodySet,
    pub colliders: ColliderSet,
    pub impulse_joints: ImpulseJointSet,
    pub multibody_joints: MultibodyJointSet,
    pub soft_bodies: SoftBodySet,
    pub ccd: CCDSolver,
    pub ground: ColliderHandle,
    pub chassis: RigidBodyHandle,
    /// The chassis body's origin in the URDF chassis frame: its centre of mass (see
    /// [`build`]).
    pub chassis_com: Vector3<f64>,
    pub arm: Option<ArmHandles>,
    /// Track contact stations, `[left, right]`, each from the rear to the front; empty on a
    /// test stand.
    pub stations: [Vec<StationHandles>; 2],
    /// The belt carriers `[left, right]`; `None` on a test stand.
    pub belts: [Option<BeltHandles>; 2],
    /// The track conveyor.
    pub hooks: TrackHooks,
    /// Every URDF link: the body carrying it and the link frame in that body's frame.
    pub link_frames: Vec<(String, RigidBodyHandle, Isometry3<f64>)>,
}

/// The initial placement: chassis frame (origin on the ground under the geometric centre,
/// x forward) at (x, y) with heading φ, and arm joint values in paper coordinates.
pub(crate) struct Placement {
    pub chassis: Isometry3<f64>,
    pub q: Vector4<f64>,
}

fn model_err(link: &str, problem: impl Into<String>) -> SimError {
    SimError::Model {
        link: link.to_string(),
        problem: problem.into(),
    }
}

/// Mass properties of one URDF link in its own frame.
fn link_inertia(link: &urdf_rs::Link) -> RigidInertia {
    let i = &link.inertial.inertia;
    RigidInertia {
        mass: link.inertial.mass.value,
        com: Vector3::zeros(),
        inertia: Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        ),
    }
    .transformed(&pose_of(&link.inertial.origin))
}

/// `total` with `part` (expressed in the same frame) taken out.
fn subtract(total: &RigidInertia, part: &RigidInertia) -> RigidInertia {
    let mass = total.mass - part.mass;
    let com = (total.com * total.mass - part.com * part.mass) / mass;
    RigidInertia {
        mass,
        com,
        inertia: total.inertia_about(&com) - part.inertia_about(&com),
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
fn link_shapes(link: &urdf_rs::Link) -> Result<Vec<(SharedShape, Isometry3<f64>)>, SimError> {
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

/// Rotation taking +x (the axis of Rapier's revolute joints) to `axis`.
fn x_to(axis: &Vector3<f64>) -> Rotation {
    Rotation::from_rotation_arc(Vec3::X, vec_f32(&axis.normalize()))
}

fn joint_axis(joint: &urdf_rs::Joint) -> Vector3<f64> {
    Vector3::from(joint.axis.xyz.0).normalize()
}

/// Builds the world. The chassis body is the multibody root and its frame sits at its
/// centre of mass: Rapier integrates a free multibody root about its body origin, so a root
/// whose centre of mass is off its origin would turn about the wrong point.
pub(crate) fn build(
    model: &RobotModel,
    config: &PlantConfig,
    placement: &Placement,
) -> Result<World, SimError> {
    let owners = owners(model)?;
    let urdf_values = coords::to_urdf(&placement.q);
    let values: BTreeMap<&str, f64> = ARM_JOINTS
        .iter()
        .zip(urdf_values.iter())
        .map(|(n, v)| (*n, *v))
        .collect();
    // Link poses in the chassis frame at the initial joint values.
    let rest = model.link_poses(&values);
    let arm_link = |i: usize| -> &str {
        &model
            .joint(ARM_JOINTS[i])
            .expect("validated arm joint")
            .child
            .link
    };

    // Assign links to bodies.
    let mut chassis_parts: Vec<Part> = Vec::new();
    let mut arm_parts: [Vec<Part>; 5] = Default::default();
    for link in &model.urdf.links {
        let (owner, pose) = owners[&link.name];
        match (owner, config.arm) {
            (Owner::Chassis, _) => chassis_parts.push(Part { link, pose }),
            (Owner::Arm(i), ArmMode::Articulated) => arm_parts[i].push(Part { link, pose }),
            (Owner::Arm(i), ArmMode::Welded) => chassis_parts.push(Part {
                link,
                pose: rest[arm_link(i)] * pose,
            }),
            (Owner::Arm(_), ArmMode::Absent) => {}
        }
    }
    let compose = |parts: &[Part]| {
        parts.iter().fold(RigidInertia::ZERO, |acc, p| {
            acc.combined(&link_inertia(p.link).transformed(&p.pose))
        })
    };
    let mut chassis_inertia = compose(&chassis_parts);
    let mut arm_inertia: [RigidInertia; 5] = std::array::from_fn(|i| compose(&arm_parts[i]));
    // The payload at the nozzle point P (ArmDynamics puts it there too).
    if config.payload_kg > 0.0 && config.arm != ArmMode::Absent {
        let p = model.nozzle_mount.translation.vector;
        let payload = RigidInertia::point_mass(config.payload_kg, p);
        match config.arm {
            ArmMode::Articulated => arm_inertia[4] = arm_inertia[4].combined(&payload),
            ArmMode::Welded => {
                let at = rest[arm_link(4)];
                chassis_inertia = chassis_inertia.combined(&payload.transformed(&at));
            }
            ArmMode::Absent => {}
        }
    }

    let layout = if config.chassis_fixed {
        [Vec::new(), Vec::new()]
    } else {
        tracks::layout(model, config)
    };
    let robot_mass: f64 = model
        .urdf
        .links
        .iter()
        .map(|l| l.inertial.mass.value)
        .sum::<f64>()
        + config.payload_kg;
    // The shoes' mass comes out of the chassis (the track links), so the robot's total mass
    // and inertia stay the URDF's.
    for station in layout.iter().flatten() {
        chassis_inertia = subtract(&chassis_inertia, &station.inertia_in_chassis());
    }
    let carriers = tracks::belt_carriers(model, config, &layout);
    for carrier in carriers.iter().flatten() {
        chassis_inertia = subtract(&chassis_inertia, &carrier.inertia_in_chassis());
    }
    if !(chassis_inertia.mass > 0.0) || chassis_inertia.inertia.symmetric_eigenvalues().min() <= 0.0
    {
        return Err(SimError::Config {
            field: "track_shoe_mass_kg",
            problem: format!(
                "the track shoes ({} × {} kg) leave the chassis body without a positive mass \
                 or inertia",
                layout.iter().flatten().count(),
                config.track_shoe_mass_kg
            ),
        });
    }
    let com = chassis_inertia.com;
    let chassis_inertia = RigidInertia {
        com: Vector3::zeros(),
        ..chassis_inertia
    };
    // Chassis body frame in the chassis (URDF) frame, and the inverse.
    let body_in_chassis =
        Isometry3::from_parts(Translation3::from(com), UnitQuaternion::identity());
    let chassis_to_body = body_in_chassis.inverse();

    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let mut multibody_joints = MultibodyJointSet::new();

    // Ground and obstacles: one fixed body.
    let env = bodies.insert(RigidBodyBuilder::fixed());
    const GROUND_HALF_SIZE_M: f32 = 500.0;
    let ground = colliders.insert_with_parent(
        ColliderBuilder::cuboid(GROUND_HALF_SIZE_M, GROUND_HALF_SIZE_M, 0.5)
            .translation(Vec3::new(0.0, 0.0, -0.5))
            .friction(config.ground_friction as f32)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .collision_groups(groups::ground()),
        env,
        &mut bodies,
    );
    for o in &config.obstacles {
        let pose = Isometry3::from_parts(
            Translation3::from(Vector3::from(o.center_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), o.yaw_rad),
        );
        let [hx, hy, hz] = o.half_extents_m.map(|v| v as f32);
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(hx, hy, hz)
                .position(pose_f32(&pose))
                .friction(config.obstacle_friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .collision_groups(groups::obstacle()),
            env,
            &mut bodies,
        );
    }

    // The chassis.
    let chassis_world = placement.chassis;
    let chassis_builder = if config.chassis_fixed {
        RigidBodyBuilder::fixed()
    } else {
        RigidBodyBuilder::dynamic()
    };
    let chassis = bodies.insert(
        chassis_builder
            .pose(pose_f32(&(chassis_world * body_in_chassis)))
            .additional_mass_properties(mass_properties(&chassis_inertia))
            .can_sleep(false),
    );
    let mut link_frames = Vec::new();
    let robot_collider = |shape: SharedShape, pose: &Isometry3<f64>, groups| {
        ColliderBuilder::new(shape)
            .position(pose_f32(pose))
            .density(0.0)
            .friction(ROBOT_FRICTION)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .collision_groups(groups)
    };
    for part in &chassis_parts {
        let pose = chassis_to_body * part.pose;
        let group = if TRACK_LINKS.contains(&part.link.name.as_str()) {
            groups::track()
        } else if matches!(owners[&part.link.name].0, Owner::Arm(_)) {
            groups::arm()
        } else {
            groups::chassis()
        };
        for (shape, at) in link_shapes(part.link)? {
            colliders.insert_with_parent(
                robot_collider(shape, &(pose * at), group),
                chassis,
                &mut bodies,
            );
        }
        link_frames.push((part.link.name.clone(), chassis, pose));
    }

    // The arm: link_1 .. link_5 as multibody links on the chassis.
    let arm = if config.arm == ArmMode::Articulated {
        let mut handles = Vec::with_capacity(5);
        let mut joints = Vec::with_capacity(5);
        let mut axes = [Vector3::zeros(); 5];
        for i in 0..5 {
            let joint = model.joint(ARM_JOINTS[i]).expect("validated arm joint");
            let link = arm_link(i);
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(pose_f32(&(chassis_world * rest[link])))
                    .additional_mass_properties(mass_properties(&arm_inertia[i]))
                    .can_sleep(false),
            );
            for part in &arm_parts[i] {
                for (shape, at) in link_shapes(part.link)? {
                    colliders.insert_with_parent(
                        robot_collider(shape, &(part.pose * at), groups::arm()),
                        body,
                        &mut bodies,
                    );
                }
                link_frames.push((part.link.name.clone(), body, part.pose));
            }
            let axis = joint_axis(joint);
            axes[i] = axis;
            let (parent, origin) = if i == 0 {
                (chassis, chassis_to_body * pose_of(&joint.origin))
            } else {
                (handles[i - 1], pose_of(&joint.origin))
            };
            let frame1 = pose_f32(&origin) * Pose::from_rotation(x_to(&axis));
            let frame2 = Pose::from_rotation(x_to(&axis));
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(frame1)
                .local_frame2(frame2)
                .contacts_enabled(false);
            // joint_level's range is θ3's (motor D's crank stops); it is enforced between
            // the turret and link 3 below, where the stops are, not on the passive joint
            // whose motion the rods dictate.
            if ARM_JOINTS[i] != "joint_level" {
                builder = builder.limits(
                    JointAxis::AngX,
                    [joint.limit.lower as f32, joint.limit.upper as f32],
                );
            }
            let data = builder.build();
            let handle = multibody_joints
                .insert(parent, body, data, true)
                .ok_or_else(|| model_err(link, "Rapier refused the multibody joint"))?;
            handles.push(body);
            joints.push(handle);
        }
        let bodies_arr: [RigidBodyHandle; 5] = handles.try_into().expect("five arm bodies");
        let joints_arr: [MultibodyJointHandle; 5] = joints.try_into().expect("five arm joints");
        // The parallelogram's rods: link_4 keeps the turret's pitch. An impulse joint that
        // locks only the rotation about the pitch axis closes the loop link_1 -> link_4; the
        // serial chain already fixes the other two rotations, so no row is redundant.
        let pitch_in_l1 =
            pose_of(&model.joint(ARM_JOINTS[1]).expect("joint_b").origin).rotation * axes[1];
        let zero = model.link_poses(&BTreeMap::new());
        let l4_in_l1 = zero[arm_link(0)].inverse() * zero[arm_link(3)];
        let frame1 = Pose::from_rotation(x_to(&pitch_in_l1));
        let frame2 = pose_f32(&l4_in_l1).inverse() * frame1;
        let frame2 = Pose::from_rotation(frame2.rotation);
        let loop_data = GenericJointBuilder::new(JointAxesMask::ANG_X)
            .local_frame1(frame1)
            .local_frame2(frame2)
            .contacts_enabled(false)
            .build();
        let loop_joint = impulse_joints.insert(bodies_arr[0], bodies_arr[3], loop_data, true);
        // θ3's range: a limit on link 3's pitch relative to the turret (every other axis
        // free; the chain fixes them).
        let l3_in_l1 = zero[arm_link(0)].inverse() * zero[arm_link(2)];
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
        impulse_joints.insert(bodies_arr[0], bodies_arr[2], stop_data, true);
        Some(ArmHandles {
            bodies: bodies_arr,
            joints: joints_arr,
            axes,
            pitch_axis: pitch_in_l1,
            loop_joint,
        })
    } else {
        None
    };

    // Tracks: a belt carrier on its drive joint, and the shoes welded to it, their balls
    // driven by the conveyor hooks.
    let mut stations: [Vec<StationHandles>; 2] = [Vec::new(), Vec::new()];
    let mut belts: [Option<BeltHandles>; 2] = [None, None];
    for (side, side_layout) in layout.iter().enumerate() {
        let Some(carrier) = carriers[side] else {
            continue;
        };
        let c = carrier.centre;
        let carrier_in_chassis = Isometry3::translation(c.x, c.y, c.z);
        let carrier_body = bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose_f32(&(chassis_world * carrier_in_chassis)))
                .additional_mass_properties(mass_properties(&carrier.own_inertia()))
                .can_sleep(false),
        );
        let track_mass = carrier.mass + side_layout.iter().map(|s| s.mass).sum::<f64>();
        let spring =
            tracks::DriveSpring::new(config.track_max_force_n, track_mass, robot_mass / 2.0);
        impulse_joints.insert(
            chassis,
            carrier_body,
            tracks::drive_joint(pose_f32(&(chassis_to_body * carrier_in_chassis)), &spring),
            true,
        );
        belts[side] = Some(BeltHandles {
            body: carrier_body,
            station: c,
            spring,
        });
        for station in side_layout {
            let s = station.centre;
            let in_chassis = Isometry3::translation(s.x, s.y, s.z);
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(pose_f32(&(chassis_world * in_chassis)))
                    .additional_mass_properties(mass_properties(&station.own_inertia()))
                    .can_sleep(false),
            );
            let collider = colliders.insert_with_parent(
                ColliderBuilder::ball(station.radius as f32)
                    .density(0.0)
                    .friction(ROBOT_FRICTION)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .restitution(0.0)
                    .collision_groups(groups::shoe())
                    .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS),
                body,
                &mut bodies,
            );
            let weld = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                .local_frame1(pose_f32(&Isometry3::translation(
                    s.x - c.x,
                    s.y - c.y,
                    s.z - c.z,
                )))
                .local_frame2(Pose::IDENTITY)
                .contacts_enabled(false)
                .build();
            impulse_joints.insert(carrier_body, body, weld, true);
            stations[side].push(StationHandles {
                body,
                collider,
                layout: *station,
            });
        }
    }
    let hook_stations: Vec<(ColliderHandle, usize)> = stations
        .iter()
        .enumerate()
        .flat_map(|(side, list)| list.iter().map(move |s| (s.collider, side)))
        .collect();

    let mut world = World {
        gravity: Vec3::new(0.0, 0.0, -config.gravity_mps2 as f32),
        params: integration_parameters(config),
        pipeline: PhysicsPipeline::new(),
        islands: IslandManager::new(),
        broad_phase: DefaultBroadPhase::default(),
        narrow_phase: NarrowPhase::new(),
        bodies,
        colliders,
        impulse_joints,
        multibody_joints,
        soft_bodies: SoftBodySet::new(),
        ccd: CCDSolver::new(),
        ground,
        chassis,
        chassis_com: com,
        arm,
        stations,
        belts,
        hooks: TrackHooks {
            stations: hook_stations,
            surface_velocity: [Vec3::ZERO; 2],
            patches: config.friction_patches.clone(),
        },
        link_frames,
    };
    world.finish_multibody(&urdf_values);
    Ok(world)
}

fn integration_parameters(config: &PlantConfig) -> IntegrationParameters {
    IntegrationParameters {
        dt: config.physics_dt_s() as f32,
        num_solver_iterations: config.solver_iterations as usize,
        // Recycling skips contact updates while bodies move little. Pairs with hooks (the
        // track shoes) are never recycled anyway; keep the others (the arm against the
        // ground or an obstacle) exact too.
        contact_recycling: false,
        // Nothing here moves fast enough to tunnel.
        max_ccd_substeps: 0,
        // One Coulomb cone per contact point (multibody contacts always use it).
        friction_model: FrictionModel::Coulomb,
        // The track shoes hang on joints carrying the whole traction: start each step from
        // the last step's joint impulses.
        warmstart_joints: true,
        ..IntegrationParameters::default()
    }
}

impl World {
    /// Sets the initial joint values and removes Rapier's default joint damping (the URDF
    /// joints are ideal; ArmDynamics has no damping either).
    fn finish_multibody(&mut self, urdf_values: &coords::UrdfVector) {
        let Some(arm) = &self.arm else {
            return; // no arm: the chassis is a lone rigid body
        };
        let ids = arm.bodies.map(|b| self.link_id(b));
        let root = *self
            .multibody_joints
            .rigid_body_link(self.chassis)
            .expect("the chassis is the arm's multibody root");
        let mb = self
            .multibody_joints
            .get_multibody_mut(root.multibody)
            .expect("the chassis multibody");
        // Settles the root type (free or fixed) first, so the DoF layout is final.
        mb.forward_kinematics(&self.bodies, true);
        let mut disp = vec![0.0f32; mb.ndofs()];
        for (i, id) in ids.iter().enumerate() {
            let link = mb.link(*id).expect("arm link");
            disp[link.assembly_id()] = urdf_values[i] as f32;
        }
        mb.apply_displacements(&disp);
        mb.damping_mut().fill(0.0);
        mb.set_self_contacts_enabled(false);
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
    }

    fn link_id(&self, body: RigidBodyHandle) -> usize {
        self.multibody_joints
            .rigid_body_link(body)
            .expect("a multibody link")
            .id
    }

    /// One physics step.
    pub fn step(&mut self) {
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &self.hooks,
            &(),
        );
    }

    /// Whether Rapier found a non-finite state during the last step.
    pub fn diverged(&self) -> bool {
        !self.pipeline.quarantine().is_empty()
    }

    /// The force the ground exerted on each track station during the last physics step
    /// (N, world frame: normal and friction), `[left, right]` in station order.
    pub fn station_forces(&self) -> [Vec<Vector3<f64>>; 2] {
        let dt = self.params.dt;
        self.stations.clone().map(|side| {
            side.iter()
                .map(|station| {
                    let Some(pair) = self
                        .narrow_phase
                        .contact_pair(station.collider, self.ground)
                    else {
                        return Vector3::zeros();
                    };
                    // Impulses act on the pair's first collider along −normal and the
                    // solver's tangents; the second gets the opposite.
                    let sign = if pair.collider1 == station.collider {
                        1.0
                    } else {
                        -1.0
                    };
                    let mut impulse = Vec3::ZERO;
                    for manifold in pair.solver_manifolds() {
                        let n = manifold.data.normal;
                        let [t1, t2] = tracks::tangent_basis(n);
                        for point in &manifold.points {
                            let d = &point.data;
                            impulse += -n * d.impulse
                                + t1 * d.tangent_impulse[0]
                                + t2 * d.tangent_impulse[1];
                        }
                    }
                    super::convert::vec_f64(impulse * sign) / dt as f64
                })
                .collect()
        })
    }

    /// For each track, from the last physics step: the velocity of its belt carrier along the
    /// chassis x axis relative to the chassis (m/s), the carrier's deflection from its station
    /// (m), the force of its drive joint (N, positive pushing the chassis forward) and whether
    /// the joint was at the force limit.
    ///
    /// The force is the drive joint's spring–damper law at the carrier's deflection and rate,
    /// clamped to the force limit; the joint is at its limit when the law asks for more.
    /// (Rapier keeps only the last solver substep's motor impulse, which under-reads the
    /// step's force by a few per cent.)
    pub fn drive_state(&self) -> [DriveReading; 2] {
        let chassis = &self.bodies[self.chassis];
        let pose = self.chassis_pose();
        let forward = pose.rotation * Vector3::x();
        self.belts.map(|belt| {
            let Some(belt) = belt else {
                return DriveReading::default();
            };
            let carrier = &self.bodies[belt.body];
            let at = carrier.translation();
            let slide = super::convert::vec_f64(carrier.linvel() - chassis.velocity_at_point(at))
                .dot(&forward);
            let station = pose * nalgebra::Point3::from(belt.station);
            let deflection = (super::convert::vec_f64(at) - station.coords).dot(&forward);
            let asked =
                belt.spring.stiffness_n_per_m * deflection + belt.spring.damping_ns_per_m * slide;
            let limit = belt.spring.max_force_n;
            DriveReading {
                slide_mps: slide,
                deflection_m: deflection,
                force_n: asked.clamp(-limit, limit),
                limited: asked.abs() >= limit,
            }
        })
    }

    /// The URDF chassis frame in the world.
    pub fn chassis_pose(&self) -> Isometry3<f64> {
        let body = super::convert::pose_f64(self.bodies[self.chassis].position());
        body * Translation3::from(-self.chassis_com)
    }
}
