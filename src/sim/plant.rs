//! The public plant: commands in, physics step, sensor readings out.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::arm;
use super::config::{ArmMode, PlantConfig};
use super::convert::{pose_f64, vec_f64};
use super::error::SimError;
use super::sensors::{ChassisState, Noise, Sensors};
use super::tracks::{self, DriveParameters, Drives, StationContact, TrackStation};
use super::world::{self, Placement, World};
use crate::angle::wrap_angle;
use crate::robot::RobotModel;

/// Where the robot starts: at rest, tracks on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialState {
    /// Chassis reference point (URDF chassis origin, on the ground) in the world.
    pub chassis_x_m: f64,
    pub chassis_y_m: f64,
    /// Chassis heading.
    pub chassis_phi_rad: f64,
    /// Arm joint angles in paper coordinates [θ1, θ2, θ3, θ4].
    pub q_rad: [f64; 4],
}

impl Default for InitialState {
    /// At the world origin facing +x, the arm folded forward: θ2 = 60°, θ3 = −20°,
    /// θ4 = −30° (ψ = 100°, inside every limit).
    fn default() -> Self {
        Self {
            chassis_x_m: 0.0,
            chassis_y_m: 0.0,
            chassis_phi_rad: 0.0,
            q_rad: [
                0.0,
                60f64.to_radians(),
                (-20f64).to_radians(),
                (-30f64).to_radians(),
            ],
        }
    }
}

/// Motor torques for the arm in paper coordinates [τA, τB, τD, τG] (N·m): τB drives θ2,
/// τD drives θ3 (through the parallelogram), as [`crate::robot::ArmDynamics`] has them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmCommand {
    pub tau: Vector4<f64>,
}

/// Track speed commands (belt speed; positive drives forward).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackCommand {
    pub left_mps: f64,
    pub right_mps: f64,
}

/// What one [`Plant::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Time at the end of the step (s).
    pub time_s: f64,
    /// The torques the motors applied: the command clamped to the actuator limits
    /// (zero when the arm is not articulated).
    pub tau_applied: Vector4<f64>,
    /// Which torques were clamped.
    pub tau_saturated: [bool; 4],
    /// The track drives' speed references `[left, right]` at the end of the step (the
    /// command after the acceleration limit).
    pub track_reference_mps: [f64; 2],
    /// The track motors' force at the belt `[left, right]` in the last physics step (N).
    pub track_force_n: [f64; 2],
    /// Whether a track's force limit holds its belt back (the belt trails its reference by
    /// more than [`super::tracks::BEHIND_TOLERANCE_MPS`]).
    pub track_force_limited: [bool; 2],
}

/// One track contact station's state, for the recorder and for contact checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationState {
    /// [`super::tracks::LEFT`] or [`super::tracks::RIGHT`].
    pub side: usize,
    pub layout: TrackStation,
    /// The station's contact point on the belt in the world, at the start of the last
    /// physics step (where its force acted).
    pub centre: Vector3<f64>,
    /// The force of the ground on the station during the last physics step (N, world
    /// frame): the normal load along the ground normal plus friction.
    pub ground_force_n: Vector3<f64>,
    /// The belt's slip over the ground there (m/s, world frame, in the ground's tangent
    /// plane); the friction opposes it.
    pub slip_mps: Vector3<f64>,
}

/// The robot in the physics engine. Owns the Rapier world; the only thing that changes it
/// is [`Plant::step`].
pub struct Plant {
    model: RobotModel,
    config: PlantConfig,
    world: World,
    drives: Drives,
    drive: DriveParameters,
    /// The stations' contacts and the ground's forces on them in the last physics step.
    contacts: [Vec<StationContact>; 2],
    station_forces: [Vec<Vector3<f64>>; 2],
    /// Arm torques currently applied (paper coordinates).
    tau: Vector4<f64>,
    steps: u64,
    /// The arm pose when the arm is welded or absent.
    frozen_q: Vector4<f64>,
    noise: Option<Noise>,
    reading: Sensors,
    /// The error that stopped the plant when driven through a trait that cannot report it.
    fault: Option<SimError>,
    /// The reading's heading without the wrap to (−π, π]: it follows the chassis through
    /// whole turns, as trajectory II's reference heading does (+2π per lap).
    heading_unwrapped: f64,
}

fn initial_err(field: &'static str, problem: impl Into<String>) -> SimError {
    SimError::InitialState {
        field,
        problem: problem.into(),
    }
}

impl Plant {
    /// Builds the world from the model and puts the robot in `initial`.
    pub fn new(
        model: &RobotModel,
        config: &PlantConfig,
        initial: &InitialState,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let q = Vector4::from(initial.q_rad);
        if !q.iter().all(|v| v.is_finite()) {
            return Err(initial_err("q_rad", "not finite"));
        }
        if config.arm != ArmMode::Absent {
            model
                .limits
                .check(&q)
                .map_err(|e| initial_err("q_rad", e.to_string()))?;
        }
        for (field, v) in [
            ("chassis_x_m", initial.chassis_x_m),
            ("chassis_y_m", initial.chassis_y_m),
            ("chassis_phi_rad", initial.chassis_phi_rad),
        ] {
            if !v.is_finite() {
                return Err(initial_err(field, "not finite"));
            }
        }
        let stand = if config.chassis_fixed {
            config.stand_height_m
        } else {
            0.0
        };
        let chassis = Isometry3::from_parts(
            Translation3::new(initial.chassis_x_m, initial.chassis_y_m, stand),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), initial.chassis_phi_rad),
        );
        let world = world::build(model, config, &Placement { chassis, q })?;
        let noise = config
            .sensor_noise
            .is_active()
            .then(|| Noise::new(config.sensor_noise, config.seed));
        let mut plant = Self {
            model: model.clone(),
            config: config.clone(),
            world,
            drives: Drives::default(),
            drive: DriveParameters::new(config),
            contacts: Default::default(),
            station_forces: Default::default(),
            tau: Vector4::zeros(),
            steps: 0,
            frozen_q: q,
            noise,
            reading: Sensors {
                time_s: 0.0,
                q,
                qd: Vector4::zeros(),
                chassis: ChassisState::default(),
                chassis_v_lateral_mps: 0.0,
                nozzle: Isometry3::identity(),
                track_speeds_mps: [0.0; 2],
            },
            fault: None,
            heading_unwrapped: initial.chassis_phi_rad,
        };
        plant.take_reading();
        Ok(plant)
    }

    /// Advances one control period: applies `arm` (clamped to the actuator limits) and
    /// `tracks` (through the drive model), runs the physics substeps, and takes a sensor
    /// reading.
    pub fn step(
        &mut self,
        arm: &ArmCommand,
        tracks: &TrackCommand,
    ) -> Result<StepReport, SimError> {
        let time_s = self.time();
        if !arm.tau.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFiniteCommand {
                field: "ArmCommand::tau",
                time_s,
            });
        }
        if !(tracks.left_mps.is_finite() && tracks.right_mps.is_finite()) {
            return Err(SimError::NonFiniteCommand {
                field: "TrackCommand",
                time_s,
            });
        }
        let (tau, cut) = if self.world.arm.is_some() {
            arm::saturate(&arm.tau, &self.model.limits)
        } else {
            (Vector4::zeros(), [false; 4])
        };
        self.tau = tau;
        let dt = self.config.physics_dt_s();
        let command = [tracks.left_mps, tracks.right_mps];
        let on_tracks = self.world.stations.iter().any(|s| !s.is_empty());
        for _ in 0..self.config.substeps {
            self.world.reset_chassis_forces();
            if let Some(handles) = self.world.arm.clone() {
                arm::apply_torques(&mut self.world, &handles, &self.tau);
                super::stops::engage_near(&mut self.world, &handles);
            }
            // The track stations (none on the test stand): contacts from the state now, the
            // belts solved against them, their forces on the chassis for this step.
            if on_tracks {
                self.contacts = self.world.track_contacts();
                self.station_forces = self.drives.advance(
                    command,
                    &self.world.contact_law,
                    &self.drive,
                    &self.contacts,
                    dt,
                );
                self.world
                    .add_track_forces(&self.contacts, &self.station_forces);
            }
            self.world.step();
            if self.world.diverged() {
                return Err(SimError::Diverged {
                    time_s: self.time(),
                });
            }
        }
        self.steps += 1;
        self.take_reading();
        Ok(StepReport {
            time_s: self.time(),
            tau_applied: tau,
            tau_saturated: cut,
            track_reference_mps: self.drives.reference_mps,
            track_force_n: self.drives.force_n,
            track_force_limited: self.drives.force_limited,
        })
    }

    fn take_reading(&mut self) {
        let truth = self.truth();
        self.reading = match &mut self.noise {
            Some(noise) => noise.corrupt(&truth),
            None => truth,
        };
        self.heading_unwrapped += wrap_angle(self.reading.chassis.phi - self.heading_unwrapped);
    }

    /// The reading's heading, unwrapped: it changes continuously through whole turns.
    pub fn heading_unwrapped(&self) -> f64 {
        self.heading_unwrapped
    }

    /// The arm torques applied in the last step (paper coordinates, after saturation).
    pub fn tau_applied(&self) -> Vector4<f64> {
        self.tau
    }

    /// The error that stopped the plant while the control loop drove it through
    /// [`crate::control_loop::Plant`] (see [`super::control_loop`]).
    pub fn fault(&self) -> Option<&SimError> {
        self.fault.as_ref()
    }

    pub(crate) fn set_fault(&mut self, error: SimError) {
        self.fault = Some(error);
    }

    /// The sensor reading taken at the end of the last step (noisy if the config says so).
    pub fn sense(&self) -> &Sensors {
        &self.reading
    }

    /// The exact state now, in the form of a sensor reading.
    pub fn truth(&self) -> Sensors {
        let (q, qd) = match &self.world.arm {
            Some(handles) => {
                let (q, qd, _) = arm::paper_state(&self.world, handles);
                (q, qd)
            }
            None => (self.frozen_q, Vector4::zeros()),
        };
        let (chassis, chassis_v_lateral_mps) = self.chassis_state();
        Sensors {
            time_s: self.time(),
            q,
            qd,
            chassis,
            chassis_v_lateral_mps,
            nozzle: self.nozzle_pose(&q),
            track_speeds_mps: self.track_speeds(),
        }
    }

    /// The chassis state and its reference point's sideways speed (to its left, m/s).
    fn chassis_state(&self) -> (ChassisState, f64) {
        let pose = self.chassis_pose();
        let heading = pose.rotation * Vector3::x();
        let phi = wrap_angle(heading.y.atan2(heading.x));
        let rb = &self.world.bodies[self.world.chassis];
        // The body origin is its centre of mass; move the velocity to the reference point.
        let omega = vec_f64(rb.angvel());
        let com = vec_f64(rb.center_of_mass());
        let v = vec_f64(rb.linvel()) + omega.cross(&(pose.translation.vector - com));
        let forward = Vector3::new(phi.cos(), phi.sin(), 0.0);
        let left = Vector3::new(-phi.sin(), phi.cos(), 0.0);
        let state = ChassisState {
            x: pose.translation.x,
            y: pose.translation.y,
            phi,
            v: v.dot(&forward),
            w: omega.z,
        };
        (state, v.dot(&left))
    }

    fn nozzle_pose(&self, q: &Vector4<f64>) -> Isometry3<f64> {
        match &self.world.arm {
            Some(handles) => {
                let l5 = pose_f64(self.world.bodies[handles.bodies[4]].position());
                l5 * self.model.nozzle_mount
            }
            None => self.arm_base_pose() * self.model.nozzle_pose(q),
        }
    }

    /// Frame {0} (the arm base on the deck) in the world.
    pub fn arm_base_pose(&self) -> Isometry3<f64> {
        let base = Vector3::from(self.model.chassis.arm_base);
        self.chassis_pose() * Translation3::from(base)
    }

    fn track_speeds(&self) -> [f64; 2] {
        self.drives.belt_mps
    }

    /// Simulated time (s): steps × control period.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.config.control_period_s
    }

    /// Control steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The URDF chassis frame in the world (full 3D: the chassis pitches and rolls on its
    /// tracks).
    pub fn chassis_pose(&self) -> Isometry3<f64> {
        self.world.chassis_pose()
    }

    /// The world pose of every simulated URDF link, by name (the arm's links are missing
    /// when the arm is absent).
    pub fn link_poses(&self) -> BTreeMap<String, Isometry3<f64>> {
        self.world
            .link_frames
            .iter()
            .map(|(name, body, in_body)| {
                (
                    name.clone(),
                    pose_f64(self.world.bodies[*body].position()) * in_body,
                )
            })
            .collect()
    }

    /// The world pose of one URDF link.
    pub fn link_pose(&self, link: &str) -> Option<Isometry3<f64>> {
        self.world
            .link_frames
            .iter()
            .find(|(name, ..)| name == link)
            .map(|(_, body, in_body)| pose_f64(self.world.bodies[*body].position()) * in_body)
    }

    /// Link 4's pitch relative to the turret, from the two links' poses (rad): how well the
    /// parallelogram holds link 4 level. `None` without an articulated arm.
    pub fn link4_level_error_rad(&self) -> Option<f64> {
        self.world
            .arm
            .as_ref()
            .map(|h| arm::level_error_from_poses(&self.world, h))
    }

    /// The torque the parallelogram's rods carried between the turret and link 4, about the
    /// pitch axis, during the last physics step (N·m). `None` without an articulated arm.
    pub fn parallelogram_torque_nm(&self) -> Option<f64> {
        let dt = self.world.params.dt as f64;
        self.world.arm.as_ref().map(|h| {
            let joint = self
                .world
                .impulse_joints
                .get(h.loop_joint)
                .expect("the parallelogram joint");
            joint.impulses[3] as f64 / dt
        })
    }

    /// The track contact stations `[left..., right...]`, rear to front on each side, with
    /// the ground's forces on them in the last physics step (zero before the first).
    pub fn track_stations(&self) -> Vec<StationState> {
        let mut out = Vec::new();
        for (side, stations) in self.world.stations.iter().enumerate() {
            for (i, station) in stations.iter().enumerate() {
                let (centre, force, slip) = match self.contacts[side].get(i) {
                    Some(c) => (
                        c.point,
                        self.station_forces[side][i],
                        c.slip(self.drives.belt_mps[side]),
                    ),
                    None => (
                        (self.chassis_pose() * nalgebra::Point3::from(station.centre)).coords,
                        Vector3::zeros(),
                        Vector3::zeros(),
                    ),
                };
                out.push(StationState {
                    side,
                    layout: *station,
                    centre,
                    ground_force_n: force,
                    slip_mps: slip,
                });
            }
        }
        out
    }

    /// The stations' contact law (stiffness, damping, friction regularisation).
    pub fn contact_law(&self) -> tracks::ContactLaw {
        self.world.contact_law
    }
}
