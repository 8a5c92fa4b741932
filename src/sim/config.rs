//! Configuration of the physics plant: a serde struct the scenario embeds as TOML (`[plant]`).
//!
//! Every number carries its unit in its name. Values the paper does not give are design
//! assumptions; each default says why it was chosen.

use serde::{Deserialize, Serialize};

pub use crate::control_loop::SensorNoise;

use super::error::SimError;

/// How the arm exists in the physics world.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum ArmMode {
    /// The arm is a chain of multibody links on the chassis, driven by joint torques.
    #[default]
    Articulated,
    /// The arm is frozen at its initial pose and welded to the chassis body: its mass and
    /// colliders ride on the chassis, it has no degrees of freedom and ignores arm commands.
    Welded,
    /// No arm at all (chassis and tracks only).
    Absent,
}

/// A static box in the world (the test-fire object, a wall, a stand).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre of the box in the world frame (z up, the ground is z = 0).
    pub center_m: [f64; 3],
    /// Rotation of the box about the vertical.
    #[serde(default)]
    pub yaw_rad: f64,
    /// Half sizes along the box's own x, y, z.
    pub half_extents_m: [f64; 3],
}

/// A rectangle of ground with a friction of its own under the tracks (a spill, wet paint, a
/// steel plate): the low-friction fault.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FrictionPatch {
    /// Centre on the ground (world x, y).
    pub center_m: [f64; 2],
    /// Rotation about the vertical.
    #[serde(default)]
    pub yaw_rad: f64,
    /// Half sizes along the patch's own x and y.
    pub half_extents_m: [f64; 2],
    /// Coulomb friction between the tracks and the patch.
    pub friction: f64,
}

impl FrictionPatch {
    /// Whether the ground point (x, y) lies on the patch.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let (s, c) = self.yaw_rad.sin_cos();
        let (dx, dy) = (x - self.center_m[0], y - self.center_m[1]);
        let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
        u.abs() <= self.half_extents_m[0] && v.abs() <= self.half_extents_m[1]
    }
}

impl Obstacle {
    /// The bounding box of an EN 3-7 / ISO 7165 class A wood crib of rating `rating` (nA):
    /// 500 mm wide, `rating` × 100 mm long, 560 mm high, on a 250 mm stand, the stand
    /// included (one box from the ground to the top of the crib). Its long side lies along
    /// the box's x axis, turned by `yaw_rad`; `center_xy_m` is its centre on the ground.
    /// A single box for plant tests that need an obstacle without a fire; a mission's Rapier
    /// plant takes the fire module's own parts instead (`mission::physics`: the crib, the
    /// stand rails, the tray walls).
    pub fn class_a_crib(rating: u32, center_xy_m: [f64; 2], yaw_rad: f64) -> Self {
        const WIDTH_M: f64 = 0.5;
        const CRIB_HEIGHT_M: f64 = 0.56;
        const STAND_HEIGHT_M: f64 = 0.25;
        let height = CRIB_HEIGHT_M + STAND_HEIGHT_M;
        Self {
            center_m: [center_xy_m[0], center_xy_m[1], height / 2.0],
            yaw_rad,
            half_extents_m: [rating as f64 * 0.1 / 2.0, WIDTH_M / 2.0, height / 2.0],
        }
    }
}

/// Everything about the plant that is not the robot model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Control period: commands are held, and sensors sampled, once per period. 1 kHz is a
    /// common servo rate and fine enough for the paper's sliding-mode controllers.
    pub control_period_s: f64,
    /// Physics steps per control period (the physics step is `control_period_s / substeps`).
    pub substeps: u32,
    /// Rapier's constraint-solver iterations per physics step (Rapier's default is 4). 1: the
    /// fewest, and enough since the tracks left Rapier's solver (the track force model does
    /// not depend on it); the convergence test in BENCHMARKS.md ("Solver iterations") chose
    /// it on the plant tests' figures.
    pub solver_iterations: u32,
    /// Gravitational acceleration. 9.81 is [`crate::robot::GRAVITY`], the default of
    /// [`crate::robot::ArmDynamics`]; a mission sets it from the scenario's `gravity_mps2`,
    /// the value its controllers use too.
    pub gravity_mps2: f64,
    /// Coulomb friction coefficient between the tracks and the ground. 0.7: rubber track
    /// pads on dry concrete or asphalt (0.6..0.8); wet or painted floors are nearer 0.3..0.5.
    pub ground_friction: f64,
    /// Friction coefficient of the obstacles (wood or steel against rubber or steel).
    pub obstacle_friction: f64,
    /// Acceleration limit of each track drive's speed reference, sized to trajectory II with
    /// skid-steer slip: the outer track must follow v̇ + χ·gauge/2·ẇ_R, which the path asks
    /// at ≈ 2.0 m/s² on the start ramp into the first curve and ≈ 0.87 · 3 ≈ 2.6 m/s² in the
    /// corner transitions (χ = 1.57), before any correction. 4 m/s² leaves ≈ 1.4 m/s² for the
    /// controller's corrections and stays below μ g (6.9 m/s² on dry ground), so a ramp at
    /// the limit does not break the tracks loose. With 2 m/s² the 20A lap is lost in a
    /// corner (tests/plant_mission_loop.rs).
    pub track_max_accel_mps2: f64,
    /// Force limit of each track drive at the belt (motor torque limit / sprocket radius).
    /// 2500 N per side: about 2.2 kW at the paper's 0.88 m/s; above the friction limit of one
    /// track on dry ground (≈ 0.7 × 2.4 kN), so a blocked track spins rather than stalls.
    pub track_max_force_n: f64,
    /// Ground-contact stations under each track, one under each road wheel (see
    /// [`super::tracks`]).
    pub road_wheels_per_track: u32,
    /// The road wheels' radius: the end stations sit this far inside the track's ends, and the
    /// ground ray of a station starts this far above it (the wheel's axle).
    pub road_wheel_radius_m: f64,
    /// Inertia of each belt on its own degree of freedom, its drive's speed (kg): the belt's
    /// mass with its road wheels' and sprocket's inertia reflected to the belt. 30 kg: a
    /// rubber track of this size. The belt's mass itself is the URDF track link's, in the
    /// chassis body (see [`super::tracks`]).
    pub track_belt_mass_kg: f64,
    /// Articulated arm, arm welded at its initial pose, or no arm.
    pub arm: ArmMode,
    /// Mount the chassis on a fixed test stand (no track contact, no driving: track commands
    /// are ignored and the track speeds read zero). For arm tests.
    pub chassis_fixed: bool,
    /// Height of the test stand: the chassis's ground plane is this far above the floor
    /// (only with `chassis_fixed`), so the arm can reach below its own wheel base.
    pub stand_height_m: f64,
    /// Point mass at the nozzle point P (hose and nozzle fittings), as in
    /// [`crate::robot::ArmDynamics::new`].
    pub payload_kg: f64,
    /// The extinguisher's mass on the rear deck beyond the one the URDF's chassis holds (kg,
    /// may be negative): a mission sets it from `extinguisher.charge_kg`
    /// ([`crate::mission::physics::extinguisher_mass_kg`]). At the extinguisher's visual in
    /// the chassis link (its mesh named `extinguisher`), else at the chassis' origin.
    pub extinguisher_mass_change_kg: f64,
    /// Static boxes in the world: the test-fire object and anything else.
    pub obstacles: Vec<Obstacle>,
    /// Ground patches with their own friction (the first that holds a contact wins).
    pub friction_patches: Vec<FrictionPatch>,
    /// Sensor noise, off by default.
    pub sensor_noise: SensorNoise,
    /// Seed of the sensor-noise generator (ChaCha8).
    pub seed: u64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            control_period_s: 0.001,
            substeps: 1,
            solver_iterations: 1,
            gravity_mps2: crate::robot::GRAVITY,
            ground_friction: 0.7,
            obstacle_friction: 0.5,
            track_max_accel_mps2: 4.0,
            track_max_force_n: 2500.0,
            road_wheels_per_track: 5,
            road_wheel_radius_m: 0.1,
            track_belt_mass_kg: 30.0,
            arm: ArmMode::Articulated,
            chassis_fixed: false,
            stand_height_m: 0.0,
            payload_kg: 0.0,
            extinguisher_mass_change_kg: 0.0,
            obstacles: Vec::new(),
            friction_patches: Vec::new(),
            sensor_noise: SensorNoise::default(),
            seed: 0,
        }
    }
}

fn config_err(field: &'static str, problem: impl Into<String>) -> SimError {
    SimError::Config {
        field,
        problem: problem.into(),
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(config_err(
            field,
            format!("must be a finite number > 0, found {v}"),
        ))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(config_err(
            field,
            format!("must be a finite number ≥ 0, found {v}"),
        ))
    }
}

impl PlantConfig {
    /// The physics step length (s).
    pub fn physics_dt_s(&self) -> f64 {
        self.control_period_s / self.substeps.max(1) as f64
    }

    /// Checks every field; the error names the first one at fault.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("control_period_s", self.control_period_s)?;
        if self.control_period_s > 0.05 {
            return Err(config_err(
                "control_period_s",
                format!(
                    "{} s is too coarse for the arm and track dynamics (at most 0.05 s)",
                    self.control_period_s
                ),
            ));
        }
        if !(1..=100).contains(&self.substeps) {
            return Err(config_err(
                "substeps",
                format!("must be in 1..=100, found {}", self.substeps),
            ));
        }
        if !(1..=100).contains(&self.solver_iterations) {
            return Err(config_err(
                "solver_iterations",
                format!("must be in 1..=100, found {}", self.solver_iterations),
            ));
        }
        non_negative("gravity_mps2", self.gravity_mps2)?;
        non_negative("ground_friction", self.ground_friction)?;
        non_negative("obstacle_friction", self.obstacle_friction)?;
        positive("track_max_accel_mps2", self.track_max_accel_mps2)?;
        positive("track_max_force_n", self.track_max_force_n)?;
        if !(2..=20).contains(&self.road_wheels_per_track) {
            return Err(config_err(
                "road_wheels_per_track",
                format!("must be in 2..=20, found {}", self.road_wheels_per_track),
            ));
        }
        positive("road_wheel_radius_m", self.road_wheel_radius_m)?;
        positive("track_belt_mass_kg", self.track_belt_mass_kg)?;
        non_negative("payload_kg", self.payload_kg)?;
        if !self.extinguisher_mass_change_kg.is_finite() {
            return Err(config_err(
                "extinguisher_mass_change_kg",
                "must be a finite mass (kg)",
            ));
        }
        non_negative("stand_height_m", self.stand_height_m)?;
        if self.stand_height_m > 0.0 && !self.chassis_fixed {
            return Err(config_err(
                "stand_height_m",
                "a stand height needs `chassis_fixed = true` (a free chassis stands on the floor)",
            ));
        }
        for (field, v) in self.sensor_noise.fields() {
            non_negative(field, v)?;
        }
        for p in &self.friction_patches {
            let finite = p.center_m.iter().chain([&p.yaw_rad]).all(|v| v.is_finite());
            if !(finite && p.half_extents_m.iter().all(|v| v.is_finite() && *v > 0.0)) {
                return Err(config_err(
                    "friction_patches",
                    "a centre or yaw is not finite, or a half extent is not > 0",
                ));
            }
            if !(p.friction >= 0.0 && p.friction.is_finite()) {
                return Err(config_err(
                    "friction_patches",
                    format!("friction must be finite and >= 0, found {}", p.friction),
                ));
            }
        }
        for o in &self.obstacles {
            if !(o.center_m.iter().all(|v| v.is_finite()) && o.yaw_rad.is_finite()) {
                return Err(config_err("obstacles", "a centre or yaw is not finite"));
            }
            if !o.half_extents_m.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(config_err(
                    "obstacles",
                    format!("half extents must be > 0, found {:?}", o.half_extents_m),
                ));
            }
        }
        Ok(())
    }
}
