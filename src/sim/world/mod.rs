//! Assembly of the Rapier world from the [`RobotModel`], one builder per part: the links on
//! their bodies ([`parts`]), the ground and obstacles ([`ground`]), the chassis body
//! ([`chassis`]), the arm's multibody links and joints and the parallelogram's constraints
//! ([`arm`]), and the track stations, whose ground forces [`super::tracks`] computes outside
//! Rapier's contact solver ([`stations`]).
//!
//! Every URDF link is assigned to one Rapier body: the chassis body (the root link and
//! everything fixed to it) or one arm body (the child of an arm joint and everything fixed
//! to it, e.g. the nozzle on link_5). The mass properties of a body are the composition of
//! its links' URDF inertials; its colliders are its links' URDF collision shapes.
//!
//! The builders run in a fixed order (ground, obstacles, chassis, arm links, parallelogram):
//! Rapier's handles, and with them its results, follow the order of creation.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, Vector3, Vector4};
use rapier3d::glamx::Vec3;
use rapier3d::prelude::*;

use super::config::{ArmMode, PlantConfig};
use super::convert::vec_f32;
use super::error::SimError;
use super::tracks::{self, ContactLaw, TrackGround, TrackStation};
use crate::robot::coords;
use crate::robot::model::ARM_JOINTS;
use crate::robot::RobotModel;

mod arm;
mod chassis;
mod ground;
mod parts;
mod stations;

pub(crate) use arm::ArmHandles;
use chassis::ChassisFrame;
use parts::BodyParts;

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
    /// [`ChassisFrame`]).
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
    pub link_frames: LinkFrames,
}

/// The initial placement: chassis frame (origin on the ground under the geometric centre,
/// x forward) at (x, y) with heading φ, and arm joint values in paper coordinates.
pub(crate) struct Placement {
    pub chassis: Isometry3<f64>,
    pub q: Vector4<f64>,
}

/// Every URDF link: the body carrying it and the link frame in that body's frame.
type LinkFrames = Vec<(String, RigidBodyHandle, Isometry3<f64>)>;

/// The Rapier sets the builders fill, and the link frames they place on the way.
struct Sets {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    link_frames: LinkFrames,
}

/// What the robot's builders share: the model, its links on their bodies, the initial link
/// poses, and where the chassis stands.
struct RobotLayout<'a> {
    model: &'a RobotModel,
    parts: BodyParts<'a>,
    /// Link poses in the chassis frame at the initial joint values.
    rest: BTreeMap<String, Isometry3<f64>>,
    /// The chassis body's frame, at its centre of mass.
    frame: ChassisFrame,
    /// The chassis (URDF) frame in the world.
    chassis_world: Isometry3<f64>,
}

/// Builds the world. The chassis body is the multibody root and its frame sits at its
/// centre of mass (see [`ChassisFrame`]).
pub(crate) fn build(
    model: &RobotModel,
    config: &PlantConfig,
    placement: &Placement,
) -> Result<World, SimError> {
    let urdf_values = coords::to_urdf(&placement.q);
    let values: BTreeMap<&str, f64> = ARM_JOINTS
        .iter()
        .zip(urdf_values.iter())
        .map(|(n, v)| (*n, *v))
        .collect();
    let rest = model.link_poses(&values);
    let parts = BodyParts::assign(model, config, &rest)?;
    let frame = ChassisFrame::at_com_of(&parts.chassis_inertia);
    let robot = RobotLayout {
        model,
        parts,
        rest,
        frame,
        chassis_world: placement.chassis,
    };
    let (stations, contact_law) = stations::layout(config, &robot)?;

    let mut sets = Sets {
        bodies: RigidBodySet::new(),
        colliders: ColliderSet::new(),
        impulse_joints: ImpulseJointSet::new(),
        multibody_joints: MultibodyJointSet::new(),
        link_frames: Vec::new(),
    };
    let ground = ground::add(&mut sets, config);
    let chassis = chassis::add(&mut sets, config, &robot)?;
    let arm = if config.arm == ArmMode::Articulated {
        Some(arm::add(&mut sets, &robot, chassis)?)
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
        bodies: sets.bodies,
        colliders: sets.colliders,
        impulse_joints: sets.impulse_joints,
        multibody_joints: sets.multibody_joints,
        soft_bodies: SoftBodySet::new(),
        ccd: CCDSolver::new(),
        chassis,
        chassis_com: robot.frame.com,
        arm,
        stations,
        contact_law,
        track_ground: TrackGround {
            colliders: vec![(ground, config.ground_friction)],
            patches: config.friction_patches.clone(),
        },
        link_frames: sets.link_frames,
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
