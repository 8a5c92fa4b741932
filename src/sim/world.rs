//! Assembly of the Rapier world from the [`RobotModel`]: ground, obstacles, the chassis body,
//! the arm links and their joints, the parallelogram's loop-closing joint; and the track
//! stations, whose ground forces [`super::tracks`] computes outside Rapier's contact solver.
//!
//! Every URDF link is assigned to one Rapier body: the chassis body (the root link and
//! everything fixed to it) or one arm body (the child of an arm joint and everything fixed
//! to it, e.g. the nozzle on link_5). The mass properties of a body are the composition of
//! its links' URDF inertials; its colliders are its links' URDF collision shapes.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector4};
use rapier3d::glamx::Vec3;
use rapier3d::math::{Pose, Rotation};
use rapier3d::prelude::*;

use super::config::{ArmMode, PlantConfig};
use super::convert::{mass_properties, pose_f32, vec_f32};
use super::error::SimError;
use super::tracks::{self, ContactLaw, TrackGround, TrackStation};
use crate::robot::coords;
use crate::robot::inertia::RigidInertia;
use crate::robot::model::{link_inertia, pose_of, ARM_JOINTS, TRACK_LINKS};
use crate::robot::RobotModel;

/// Collision groups. The robot never collides with itself (the joint limits keep the arm
/// off the deck); the track boxes meet obstacles but not the ground (the track stations'
/// force model carries the robot on the ground, see [`super::tracks`]).
pub(crate) mod groups {
    use rapier3d::prelude::{Group, InteractionGroups, InteractionTestMode};

    const GROUND: Group = Group::GROUP_1;
    const CHASSIS: Group = Group::GROUP_2;
    const TRACK: Group = Group::GROUP_3;
    const ARM: Group = Group::GROUP_5;
    const OBSTACLE: Group = Group::GROUP_6;

    const fn groups(member: Group, filter: Group) -> InteractionGroups {
        InteractionGroups::new(member, filter, InteractionTestMode::And)
    }

    pub const fn ground() -> InteractionGroups {
        groups(GROUND, CHASSIS.union(ARM))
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
    pub chassis: RigidBodyHandle,
    /// The chassis body's origin in the URDF chassis frame: its centre of mass (see
    /// [`build`]).
    pub chassis_com: Vector3<f64>,
    pub arm: Option<ArmHandles>,
    /// Track contact stations, `[left, right]`, each from the rear to the front; empty on a
    /// test stand.
    pub stations: [Vec<TrackStation>; 2],
    /// The stations' contact law.
    pub contact_law: ContactLaw,
    /// What the stations stand on.
    pub track_ground: TrackGround,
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
    // The whole robot at its initial pose (chassis frame): the stations' contact law is sized
    // for its mass and weight, the friction's regularisation for the chassis body's inertia.
    let robot = (0..5).fold(chassis_inertia, |acc, i| match config.arm {
        ArmMode::Articulated => acc.combined(&arm_inertia[i].transformed(&rest[arm_link(i)])),
        _ => acc,
    });
    let stations_count = layout.iter().flatten().count();
    let all_stations: Vec<TrackStation> = layout.iter().flatten().copied().collect();
    let rate = tracks::friction_rate(
        &chassis_inertia,
        &robot,
        &all_stations,
        if config.gravity_mps2 > 0.0 {
            config.gravity_mps2
        } else {
            crate::robot::GRAVITY
        },
    );
    let contact_law = ContactLaw::new(config, robot.mass, stations_count, rate);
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
        chassis,
        chassis_com: com,
        arm,
        stations: layout,
        contact_law,
        track_ground: TrackGround {
            colliders: vec![(ground, config.ground_friction)],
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
        // Recycling skips contact updates while bodies move little; keep the contacts (the
        // arm or the track boxes against the ground or an obstacle) exact.
        contact_recycling: false,
        // Nothing here moves fast enough to tunnel.
        max_ccd_substeps: 0,
        // One Coulomb cone per contact point (multibody contacts always use it).
        friction_model: FrictionModel::Coulomb,
        // The parallelogram's rods carry the arm's load: start each step from the last
        // step's joint impulses.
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
            &(),
            &(),
        );
    }

    /// Whether Rapier found a non-finite state during the last step.
    pub fn diverged(&self) -> bool {
        !self.pipeline.quarantine().is_empty()
    }

    /// What each track station touches now (from the chassis's pose and velocity).
    pub fn track_contacts(&self) -> [Vec<tracks::StationContact>; 2] {
        let rb = &self.bodies[self.chassis];
        let linvel = super::convert::vec_f64(rb.linvel());
        let angvel = super::convert::vec_f64(rb.angvel());
        let com = super::convert::vec_f64(rb.center_of_mass());
        let velocity_at = |p: &Vector3<f64>| linvel + angvel.cross(&(p - com));
        tracks::contacts(
            &self.contact_law,
            &self.track_ground,
            &self.colliders,
            &self.stations,
            &tracks::ChassisKinematics {
                pose: self.chassis_pose(),
                velocity_at: &velocity_at,
            },
        )
    }

    /// Adds the ground's forces on the stations to the chassis body's external forces (for
    /// the next step; the caller resets them every step).
    pub fn add_track_forces(
        &mut self,
        contacts: &[Vec<tracks::StationContact>; 2],
        forces: &[Vec<Vector3<f64>>; 2],
    ) {
        let rb = &mut self.bodies[self.chassis];
        for (c, f) in contacts.iter().flatten().zip(forces.iter().flatten()) {
            rb.add_force_at_point(vec_f32(f), vec_f32(&c.point), false);
        }
    }

    /// Clears the chassis body's external forces and torques.
    pub fn reset_chassis_forces(&mut self) {
        let rb = &mut self.bodies[self.chassis];
        rb.reset_forces(false);
        rb.reset_torques(false);
    }

    /// The URDF chassis frame in the world.
    pub fn chassis_pose(&self) -> Isometry3<f64> {
        let body = super::convert::pose_f64(self.bodies[self.chassis].position());
        body * Translation3::from(-self.chassis_com)
    }
}
