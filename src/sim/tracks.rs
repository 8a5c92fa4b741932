//! The tracked chassis: how the tracks touch the ground, and the track drive (motor) model.
//!
//! # Track–ground contact
//! Each track meets the ground at `road_wheels_per_track` contact stations spread evenly
//! along the track's ground-contact length (under the road wheels of a real track). A
//! station is a *track shoe*: a small rigid body (mass `track_shoe_mass_kg`, a solid ball of
//! the road wheel's radius), welded to the track's belt carrier (see the drive model), its
//! lowest point on the chassis's ground plane. A [`PhysicsHooks`] gives every solver contact of a shoe the
//! belt's surface velocity (a conveyor: the bottom run moves backwards relative to the
//! chassis at the belt speed), so the contact solver drives the relative velocity between
//! belt and ground to zero within Rapier's Coulomb friction cone `μ N`. Traction, the lateral
//! scrubbing that resists a skid-steer turn, and slip all come out of the contact solver;
//! nothing sets the chassis pose or velocity.
//!
//! Why separate shoes, and why balls: Rapier solves the two friction directions of a contact
//! each with its own effective mass and then caps the impulse to the cone, so at the
//! solver's fixed point a sliding contact's friction points along `−K⁻¹·v` (multibody
//! contacts: `−diag(K)⁻¹·v`), not along `−v` as Coulomb's law of maximal dissipation has it.
//! The bias is as large as the contact's effective mass is anisotropic. Measured on a turn in
//! place, against the quasi-static Coulomb prediction of the test suite:
//! * spinning road wheels (revolute links): longitudinal effective mass = the wheel's spin
//!   inertia (a few kg), lateral = the vehicle's (≈ 100 kg); the turn crept at 0.07 rad/s
//!   instead of ≈ 0.6;
//! * contact balls fixed on the chassis body: the vehicle's effective mass differs along and
//!   across the track by up to 1.5×; the turn came out 7 % (articulated arm) to 27 % (rigid
//!   chassis) faster than Coulomb;
//! * a ball shoe, a body of its own joined to the chassis by joints: its contact's effective
//!   mass is `3.5/m` in every tangent direction (mass plus the ball's isotropic inertia about a
//!   point one radius below its centre), so the solver's friction is Coulomb's; the turn
//!   matches the prediction to < 0.5 %.
//!
//! The joints are solved iteratively too; they are warm-started (`warmstart_joints`) so they
//! carry the steady loads from step to step. Their small compliance spreads the chassis weight
//! over the shoes linearly, as an elastic track pressure distribution does.
//!
//! # Drive model
//! A track drive is a speed servo with two limits, as a real gear-motor drive:
//! * the belt speed follows the command at most at `track_max_accel_mps2`;
//! * the motor force at the belt is limited to `track_max_force_n`.
//!
//! The force limit lives in the physics: a track's shoes are welded to a belt carrier, which
//! hangs on a joint that is locked except along the chassis x axis, where a stiff
//! spring–damper motor holds it at its station with at most the motor's force (see
//! [`drive_joint`]). Rapier solves it with the contacts, implicitly. Within the limit the
//! carrier stays put (1 mm of give at full force) and the belt runs at the servo's speed; when
//! the ground or an obstacle asks for more, the carrier slides along the chassis, which is the
//! belt falling behind its drive, and the drive model reads the belt speed back from that
//! slide. One carrier per track lets the shoes share the motor's force as the belt does: a
//! lightly loaded shoe that slips leaves its share to the others. The carrier and the shoes
//! are the belt: their mass (`track_belt_mass_kg` + the shoes) sits on the ground side of the
//! drive, so a force-limited start accelerates at `2 F / (M − m_belts)`. Driving into a wall with motors weaker
//! than the grip stalls the belts; with stronger motors the tracks spin on the spot. The
//! belt's and the drive's own inertia are left out (the servo is stiff).
//!
use nalgebra::{Matrix3, Vector3};
use rapier3d::glamx::Vec3;
use rapier3d::math::Real;
use rapier3d::prelude::*;

use super::config::PlantConfig;
use crate::robot::inertia::RigidInertia;
use crate::robot::model::TRACK_LINKS;
use crate::robot::RobotModel;

/// Index of the left and the right track in `[left, right]` arrays.
pub const LEFT: usize = 0;
pub const RIGHT: usize = 1;

/// One contact station of a track, in the chassis frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackStation {
    /// 0 = rearmost.
    pub index: usize,
    /// Centre of the station's ball in the chassis frame (z = radius: it stands on the
    /// chassis's ground plane).
    pub centre: Vector3<f64>,
    pub radius: f64,
    /// Mass of the shoe.
    pub mass: f64,
}

impl TrackStation {
    /// The shoe as a solid ball, in its own frame: isotropic inertia, which makes its
    /// contact's effective mass the same in every tangent direction (see the module docs).
    pub fn own_inertia(&self) -> RigidInertia {
        RigidInertia {
            mass: self.mass,
            com: Vector3::zeros(),
            inertia: Matrix3::identity() * (0.4 * self.mass * self.radius * self.radius),
        }
    }

    /// The shoe's mass properties in the chassis frame.
    pub fn inertia_in_chassis(&self) -> RigidInertia {
        RigidInertia {
            com: self.centre,
            ..self.own_inertia()
        }
    }
}

/// Station layout `[left, right]`: evenly spaced from one end of the track's contact length to
/// the other (the balls' outer edges at the ends), under each track's centre line.
pub fn layout(model: &RobotModel, config: &PlantConfig) -> [Vec<TrackStation>; 2] {
    let r = config.road_wheel_radius_m;
    let n = config.road_wheels_per_track as usize;
    let length = model.chassis.track_length;
    let zero = model.link_poses(&Default::default());
    TRACK_LINKS.map(|name| {
        let centre = zero[name].translation.vector;
        let span = (length - 2.0 * r).max(0.0);
        (0..n)
            .map(|i| TrackStation {
                index: i,
                centre: Vector3::new(
                    centre.x - span / 2.0 + span * i as f64 / (n - 1) as f64,
                    centre.y,
                    r,
                ),
                radius: r,
                mass: config.track_shoe_mass_kg,
            })
            .collect()
    })
}

/// Deflection of a drive joint at full force: the drive train's elasticity.
pub(crate) const DRIVE_DEFLECTION_AT_FULL_FORCE_M: f64 = 1e-3;

/// A track's belt carrier: a small body at the track link's origin that the track's shoes
/// are welded to; it rides on the drive joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeltCarrier {
    /// In the chassis frame.
    pub centre: Vector3<f64>,
    pub mass: f64,
}

impl BeltCarrier {
    pub fn own_inertia(&self) -> RigidInertia {
        RigidInertia {
            mass: self.mass,
            com: Vector3::zeros(),
            inertia: Matrix3::identity() * (0.4 * self.mass * 0.1 * 0.1),
        }
    }

    pub fn inertia_in_chassis(&self) -> RigidInertia {
        RigidInertia {
            com: self.centre,
            ..self.own_inertia()
        }
    }
}

/// The carriers `[left, right]` of a station layout (none for a side without stations).
pub fn belt_carriers(
    model: &RobotModel,
    config: &PlantConfig,
    layout: &[Vec<TrackStation>; 2],
) -> [Option<BeltCarrier>; 2] {
    let zero = model.link_poses(&Default::default());
    std::array::from_fn(|side| {
        (!layout[side].is_empty()).then(|| BeltCarrier {
            centre: zero[TRACK_LINKS[side]].translation.vector,
            mass: config.track_belt_mass_kg,
        })
    })
}

/// The joint that holds a track's belt carrier on the chassis: locked in every direction but
/// along the chassis x axis, where a force-based position motor (a stiff spring–damper around
/// the carrier's station) holds it with at most the track motor's force limit. Below the
/// limit the carrier and its shoes stay put; above it they slide along the chassis, as the
/// belt would creep over a sprocket that cannot hold it, and the drive model takes the belt
/// speed from that slide.
pub(crate) fn drive_joint(
    frame_on_chassis: rapier3d::math::Pose,
    spring: &DriveSpring,
) -> GenericJoint {
    GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
        .local_frame1(frame_on_chassis)
        .local_frame2(rapier3d::math::Pose::IDENTITY)
        .motor_model(JointAxis::LinX, MotorModel::ForceBased)
        .motor_position(
            JointAxis::LinX,
            0.0,
            spring.stiffness_n_per_m as Real,
            spring.damping_ns_per_m as Real,
        )
        .motor_max_force(JointAxis::LinX, spring.max_force_n as Real)
        .contacts_enabled(false)
        .build()
}

/// The spring–damper of a track's drive joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DriveSpring {
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
    pub max_force_n: f64,
}

impl DriveSpring {
    /// 1 mm of give at the motor's force limit `max_force_n`, critically damped for the
    /// track plus its share of the robot's mass.
    pub fn new(max_force_n: f64, track_mass_kg: f64, mass_share_kg: f64) -> Self {
        let stiffness = max_force_n / DRIVE_DEFLECTION_AT_FULL_FORCE_M;
        Self {
            stiffness_n_per_m: stiffness,
            damping_ns_per_m: 2.0 * (stiffness * (track_mass_kg + mass_share_kg)).sqrt(),
            max_force_n,
        }
    }
}

/// What the physics says about one track drive after a step (see `World::drive_state`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct DriveReading {
    /// The belt carrier's velocity along the chassis x axis relative to the chassis (m/s).
    pub slide_mps: f64,
    /// The carrier's displacement from its station along the chassis x axis (m).
    pub deflection_m: f64,
    /// The drive joint's force, pushing the chassis forward (N).
    pub force_n: f64,
    /// Whether the drive joint was at the force limit.
    pub limited: bool,
}

/// Time constant with which the conveyor walks a carrier that an overload pushed beyond twice
/// its spring's full-force deflection back (s).
const RECENTRE_TIME_S: f64 = 0.02;

/// Fastest the conveyor walks a carrier back (m/s).
const MAX_RECENTRE_MPS: f64 = 0.05;

/// How much faster than its belt a force-limited sprocket runs (m/s): enough for the
/// drive joint's damping to keep it pressing at its limit step after step.
const LIMIT_CREEP_MPS: f64 = 0.01;

/// The state of the two track drives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drives {
    /// `[left, right]` belt speed (m/s): what the belt actually does over the ground-facing
    /// run, the encoder reading.
    pub belt_mps: [f64; 2],
    /// The command after the acceleration limit (m/s): where the belt would be if the force
    /// limit had never bitten.
    pub reference_mps: [f64; 2],
    /// Conveyor speed handed to the contacts (m/s): the belt speed the servo drives.
    pub conveyor_mps: [f64; 2],
    /// Motor force at the belt in the last physics step (N), positive driving forward.
    pub force_n: [f64; 2],
    /// Whether the force limit holds the belt back: it runs more than
    /// [`BEHIND_TOLERANCE_MPS`] behind its reference.
    pub force_limited: [bool; 2],
}

/// How far a belt may trail its reference before the drive counts as force-limited (m/s).
/// Within the limit the stiff drive keeps the belt within a few mm/s of it.
pub const BEHIND_TOLERANCE_MPS: f64 = 0.01;

impl Drives {
    /// Advances both drives by `dt_s` after a physics step, from what the physics did to each
    /// drive (`reading`).
    ///
    /// The belt's run over the ground moved at `conveyor − slide` relative to the chassis
    /// (backwards for a positive speed): that is the belt speed. Within the force limit the
    /// servo drives the conveyor (the sprocket) towards the reference, at most at
    /// `max_accel_mps2`; at the limit the physics has decided how far the belt fell behind,
    /// and the sprocket runs with the belt it drives. A carrier that an overload pushed
    /// beyond twice the spring's full-force deflection is walked back by the conveyor (the
    /// shoes belong under the road wheels; the slip belongs to the belt).
    pub(crate) fn advance(
        &mut self,
        command_mps: [f64; 2],
        reading: &[DriveReading; 2],
        max_accel_mps2: f64,
        full_deflection_m: f64,
        dt_s: f64,
    ) {
        let max_step = max_accel_mps2 * dt_s;
        for side in 0..2 {
            let r = &reading[side];
            let reference = &mut self.reference_mps[side];
            *reference += (command_mps[side] - *reference).clamp(-max_step, max_step);
            let conveyor = self.conveyor_mps[side];
            let belt = conveyor - r.slide_mps;
            let servo = conveyor + (*reference - conveyor).clamp(-max_step, max_step);
            // The way the servo pushes: towards the reference.
            let push = (*reference - belt).signum();
            let next = if r.limited && r.force_n.signum() == push {
                // At the limit, pushing towards the reference: the sprocket runs with the
                // belt, a hair ahead so that the drive keeps pressing at its limit, and never
                // beyond the servo.
                let pressing = belt + LIMIT_CREEP_MPS * push;
                if push > 0.0 {
                    pressing.min(servo)
                } else {
                    pressing.max(servo)
                }
            } else {
                servo
            };
            // Beyond twice the full-force deflection: between one and two the joint presses at
            // its limit whatever the carrier's small motions.
            let slack = 2.0 * full_deflection_m;
            let excess = r.deflection_m - r.deflection_m.clamp(-slack, slack);
            let recentre = (excess / RECENTRE_TIME_S).clamp(-MAX_RECENTRE_MPS, MAX_RECENTRE_MPS);
            let next = next - recentre;
            self.belt_mps[side] = belt;
            self.conveyor_mps[side] = next;
            self.force_n[side] = r.force_n;
            self.force_limited[side] = (*reference - belt).abs() > BEHIND_TOLERANCE_MPS;
        }
    }
}

/// The conveyor: gives every solver contact of a track station the belt's surface velocity.
pub(crate) struct TrackHooks {
    /// Every station collider and its side.
    pub stations: Vec<(ColliderHandle, usize)>,
    /// Velocity of each belt's bottom run relative to the chassis, in the world frame.
    pub surface_velocity: [Vec3; 2],
    /// Ground patches whose friction replaces the ground's where a station touches them.
    pub patches: Vec<super::config::FrictionPatch>,
}

impl TrackHooks {
    pub fn side_of(&self, collider: ColliderHandle) -> Option<usize> {
        self.stations
            .iter()
            .find(|(c, _)| *c == collider)
            .map(|(_, side)| *side)
    }
}

impl PhysicsHooks for TrackHooks {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let (side, station_first) = match (
            self.side_of(context.collider1),
            self.side_of(context.collider2),
        ) {
            (Some(side), _) => (side, true),
            (None, Some(side)) => (side, false),
            (None, None) => return,
        };
        let Some(rigid) = context.rigid_mut() else {
            return;
        };
        let n = *rigid.normal;
        let u = self.surface_velocity[side];
        let u = u - n * n.dot(u);
        // Rapier's tangent velocity is the desired velocity of body 2 relative to body 1 at
        // the contact: the ground relative to the belt surface is −u when the station is
        // body 2, and the belt relative to the ground is u when it is body 1.
        let tangent_velocity = if station_first { u } else { -u };
        for contact in rigid.solver_contacts.iter_mut() {
            contact.tangent_velocity = tangent_velocity;
        }
        // A contact at ground level on a patch takes the patch's friction (anchors are in
        // the world frame inside this hook; obstacles are never at z ≈ 0 under a shoe).
        if let Some(contact) = rigid.solver_contacts.first() {
            let p = if station_first {
                contact.anchor2
            } else {
                contact.anchor1
            };
            if p.z.abs() < 0.05 {
                if let Some(patch) = self
                    .patches
                    .iter()
                    .find(|q| q.contains(p.x as f64, p.y as f64))
                {
                    *rigid.friction = patch.friction as Real;
                }
            }
        }
    }
}

/// The two tangent directions Rapier's contact solver uses for a manifold with this normal
/// (its `compute_tangent_contact_directions` on `−normal`: Pixar's branchless basis).
pub(crate) fn tangent_basis(normal: Vec3) -> [Vec3; 2] {
    let d = -normal;
    let sign: Real = if d.z.is_sign_negative() { -1.0 } else { 1.0 };
    let a = -1.0 / (sign + d.z);
    let b = d.x * d.y * a;
    let t1 = Vec3::new(b, sign + d.y * d.y * a, -d.y);
    [t1, d.cross(t1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn belt_follows_the_command_at_the_acceleration_limit() {
        let mut d = Drives::default();
        let idle = [DriveReading::default(); 2];
        d.advance([1.0, -1.0], &idle, 2.0, 1e-3, 0.1);
        assert!((d.conveyor_mps[0] - 0.2).abs() < 1e-12 && (d.conveyor_mps[1] + 0.2).abs() < 1e-12);
        for _ in 0..10 {
            d.advance([1.0, -1.0], &idle, 2.0, 1e-3, 0.1);
        }
        assert_eq!(d.belt_mps, [1.0, -1.0]);
        assert_eq!(d.force_limited, [false; 2]);
    }

    #[test]
    fn at_the_force_limit_the_belt_keeps_what_the_physics_left() {
        let mut d = Drives {
            belt_mps: [0.5; 2],
            reference_mps: [0.5; 2],
            conveyor_mps: [0.5; 2],
            ..Default::default()
        };
        // Left: the carrier slid forward at 0.3 m/s under the full force (the belt slipped on
        // its drive), 2.5 mm out; right: within the limit.
        let reading = [
            DriveReading {
                slide_mps: 0.3,
                deflection_m: 2.5e-3,
                force_n: 1000.0,
                limited: true,
            },
            DriveReading {
                slide_mps: 0.0,
                deflection_m: 0.4e-3,
                force_n: 400.0,
                limited: false,
            },
        ];
        d.advance([0.5; 2], &reading, 2.0, 1e-3, 0.01);
        assert_eq!(d.force_limited, [true, false]); // the left belt trails by 0.3 m/s
        assert!((d.belt_mps[0] - 0.2).abs() < 1e-12);
        // The conveyor drops to the belt (plus the creep) and walks the carrier's 0.5 mm
        // excess back.
        let expected = 0.2 + LIMIT_CREEP_MPS - 0.5e-3 / RECENTRE_TIME_S;
        assert!((d.conveyor_mps[0] - expected).abs() < 1e-12);
        assert_eq!(d.conveyor_mps[1], 0.5);
    }

    #[test]
    fn tangent_basis_is_orthonormal() {
        for n in [Vec3::Z, Vec3::new(0.3, -0.2, 0.9).normalize(), -Vec3::Z] {
            let [t1, t2] = tangent_basis(n);
            assert!(t1.dot(n).abs() < 1e-6 && t2.dot(n).abs() < 1e-6 && t1.dot(t2).abs() < 1e-6);
            assert!((t1.length() - 1.0).abs() < 1e-6 && (t2.length() - 1.0).abs() < 1e-6);
        }
    }
}
