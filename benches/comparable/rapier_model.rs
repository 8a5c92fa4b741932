//! The comparable model (the yardstick of the plant's speed goal), in bare Rapier: a box chassis with two box tracks on
//! the ground (conveyor hooks on the tracks), and a 5-joint motorised arm as a multibody
//! rooted on the chassis. Sleeping is disabled. Its dimensions and masses are firetwin's
//! URDF (chassis 300 kg, tracks 45 kg each, links 45 / 28 / 22 / 4 / 3 kg, joint origins as
//! in `urdf/fire_manipulator.urdf`); `comparable.xml` beside this file is the same model in
//! MJCF for MuJoCo. No firetwin code is used: this is what Rapier costs on its own.

use rapier3d::glamx::Vec3;
use rapier3d::math::Real;
use rapier3d::prelude::*;

/// Track belt speeds `[left, right]` (m/s): a slow circle, so contacts and hooks all work.
pub const BELT_MPS: [Real; 2] = [0.5, 0.6];

struct Conveyor {
    tracks: [ColliderHandle; 2],
    /// Belt bottom-run velocity relative to the chassis, world frame.
    surface_velocity: [Vec3; 2],
}

impl PhysicsHooks for Conveyor {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let (side, first) = if context.collider1 == self.tracks[0] {
            (0, true)
        } else if context.collider1 == self.tracks[1] {
            (1, true)
        } else if context.collider2 == self.tracks[0] {
            (0, false)
        } else if context.collider2 == self.tracks[1] {
            (1, false)
        } else {
            return;
        };
        let Some(rigid) = context.rigid_mut() else {
            return;
        };
        let n = *rigid.normal;
        let u = self.surface_velocity[side];
        let u = u - n * n.dot(u);
        let tv = if first { u } else { -u };
        for c in rigid.solver_contacts.iter_mut() {
            c.tangent_velocity = tv;
        }
    }
}

pub struct Comparable {
    gravity: Vec3,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    chassis: RigidBodyHandle,
    hooks: Conveyor,
}

impl Comparable {
    /// The model at rest on the ground, arm folded forward (θ2 = 60°, θ3 = −20°, θ4 = −30° as
    /// the plant's default initial state), `solver_iterations` Rapier substeps per 1 ms step.
    pub fn new(solver_iterations: usize) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let ground_groups = InteractionGroups::new(
            Group::GROUP_1,
            Group::GROUP_2.union(Group::GROUP_3),
            InteractionTestMode::And,
        );
        let robot_groups =
            InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);
        let arm_groups =
            InteractionGroups::new(Group::GROUP_3, Group::GROUP_1, InteractionTestMode::And);
        let env = bodies.insert(RigidBodyBuilder::fixed());
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(500.0, 500.0, 0.5)
                .translation(Vec3::new(0.0, 0.0, -0.5))
                .friction(0.7)
                .collision_groups(ground_groups),
            env,
            &mut bodies,
        );
        // Chassis: the body box and the two tracks, one rigid body (the multibody root).
        let chassis = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.80, 0.40, 0.175)
                .translation(Vec3::new(0.0, 0.0, 0.325))
                .mass(300.0)
                .collision_groups(robot_groups),
            chassis,
            &mut bodies,
        );
        let mut tracks = [ColliderHandle::invalid(); 2];
        for (side, y) in [0.525f32, -0.525].into_iter().enumerate() {
            tracks[side] = colliders.insert_with_parent(
                ColliderBuilder::cuboid(0.80, 0.125, 0.20)
                    .translation(Vec3::new(0.0, y, 0.20))
                    .mass(45.0)
                    .friction(0.7)
                    .collision_groups(robot_groups)
                    .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS),
                chassis,
                &mut bodies,
            );
        }
        // Arm: (parent anchor, axis, target (URDF joint value), link collider half extents,
        // collider centre in the link frame, mass).
        let q = [
            0.0f32,
            60f32.to_radians(),
            (-80f32).to_radians(),
            20f32.to_radians(),
            -30f32.to_radians(),
        ];
        let links: [(Vec3, Vec3, Vec3, Vec3, Real); 5] = [
            (
                Vec3::new(0.0, 0.0, 0.50),
                Vec3::Z,
                Vec3::new(0.22, 0.22, 0.10),
                Vec3::new(0.0, 0.0, 0.10),
                45.0,
            ),
            (
                Vec3::new(0.10, 0.0, 0.185),
                -Vec3::Y,
                Vec3::new(0.50, 0.07, 0.08),
                Vec3::new(0.50, 0.0, 0.0),
                28.0,
            ),
            (
                Vec3::new(1.0, 0.0, 0.0),
                -Vec3::Y,
                Vec3::new(0.85, 0.06, 0.06),
                Vec3::new(0.85, 0.0, 0.0),
                22.0,
            ),
            (
                Vec3::new(1.7, 0.0, 0.0),
                -Vec3::Y,
                Vec3::new(0.07, 0.06, 0.05),
                Vec3::new(0.05, 0.0, 0.0),
                4.0,
            ),
            (
                Vec3::new(0.10, 0.0, 0.0),
                -Vec3::Y,
                Vec3::new(0.05, 0.04, 0.09),
                Vec3::new(0.04, 0.0, 0.05),
                3.0,
            ),
        ];
        let mut parent = chassis;
        for (i, (anchor, axis, half, centre, mass)) in links.into_iter().enumerate() {
            let body = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(half.x, half.y, half.z)
                    .translation(centre)
                    .mass(mass)
                    .collision_groups(arm_groups),
                body,
                &mut bodies,
            );
            // Stiff PD motors holding the pose (force-based, as a motorised servo).
            let joint = RevoluteJointBuilder::new(axis)
                .local_anchor1(anchor)
                .local_anchor2(Vec3::ZERO)
                .motor_model(MotorModel::ForceBased)
                .motor_position(q[i], 2.0e4, 2.0e3)
                .contacts_enabled(false);
            multibody_joints
                .insert(parent, body, joint, true)
                .expect("multibody joint");
            parent = body;
        }
        // Put the arm at its pose.
        let link = *multibody_joints.rigid_body_link(parent).expect("link");
        let mb = multibody_joints
            .get_multibody_mut(link.multibody)
            .expect("mb");
        mb.forward_kinematics(&bodies, true);
        let mut disp = vec![0.0; mb.ndofs()];
        disp[6..11].copy_from_slice(&q);
        mb.apply_displacements(&disp);
        mb.set_self_contacts_enabled(false);
        mb.forward_kinematics(&bodies, false);
        mb.update_rigid_bodies(&mut bodies, true);
        let params = IntegrationParameters {
            dt: 1.0e-3,
            num_solver_iterations: solver_iterations,
            ..IntegrationParameters::default()
        };
        Self {
            gravity: Vec3::new(0.0, 0.0, -9.81),
            params,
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
            hooks: Conveyor {
                tracks,
                surface_velocity: [Vec3::ZERO; 2],
            },
        }
    }

    /// One 1 ms step with the belts at [`BELT_MPS`].
    pub fn step(&mut self) {
        let forward = self.bodies[self.chassis].position().rotation * Vec3::X;
        for (u, belt) in self.hooks.surface_velocity.iter_mut().zip(BELT_MPS) {
            *u = forward * -belt;
        }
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

    /// The chassis' planar speed and yaw rate (a sanity check that it drives).
    pub fn chassis_motion(&self) -> (Real, Real) {
        let b = &self.bodies[self.chassis];
        (b.linvel().truncate().length(), b.angvel().z)
    }
}
