//! Trajectory I: the nozzle's pass over the fire during one side, a path fixed in the world
//! run at constant nozzle speed (paper: 1.4 m/s).
//!
//! # Geometry, and why the pass reaches over the crib
//!
//! The pass of side i follows that side's face of the footprint, offset horizontally by
//! `inset_m` towards the inside of the footprint, at `height_m` above the ground, with the
//! spray pitched `pitch_deg` below the outward horizontal; it starts `margin_m` before the face
//! and ends `margin_m` after it (for a tray: the rim arc of that side, at radius r − inset).
//!
//! This 4-DOF arm has no wrist yaw: the spray axis lies in the arm's vertical plane, and with
//! a2 = 1.0 m, a3 = 1.7 m and θ2 ≤ 135° the nozzle cannot come closer than about 1.3 m to the
//! turret axis (`firetwin inspect` shows the workspace). At the standoff the paper's timing
//! implies (0.86 m, see [`super::ChassisPathConfig`]) the nozzle therefore cannot be between
//! the chassis and the near face. The nozzle is mounted 45° below link 5 (the URDF's
//! `joint_nozzle`), so it can spray back towards the chassis: the default pass runs 0.35 m
//! beyond the far face of a 0.5 m crib, 0.29 m above its top, and sprays 125° (35° back from
//! vertical) onto the far face and the top. Side 1 sprays the +y face, side 3 the −y face; the
//! end faces get the passes' ends (`margin_m`) and the powder's cloud. These numbers are
//! design assumptions (`docs/assumptions.md`); the reachability check of
//! [`super::Stage1Plan`] refuses values the arm cannot do.

use std::f64::consts::FRAC_PI_4;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::error::PlanError;
use super::footprint::Footprint;
use super::joint_ref::NozzleTarget;

/// Settings of trajectory I (scenario `[arm]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PassConfig {
    /// Nozzle speed along the pass, in the world (paper: 1.4 m/s).
    pub speed_mps: f64,
    /// Height of the nozzle point P above the ground during the pass.
    pub height_m: f64,
    /// Horizontal offset of the pass from the face, towards the inside of the footprint
    /// (negative: outside the face).
    pub inset_m: f64,
    /// Spray pitch during the pass, degrees below the outward horizontal (past 90°: back
    /// towards the chassis); θ4 = spray tilt − pitch (see `RobotModel::spray_tilt`).
    pub pitch_deg: f64,
    /// How far the pass extends beyond each end of the face.
    pub margin_m: f64,
    /// How far ahead of the chassis, along the path, the pass is centred: the pass is timed
    /// so that its middle comes when the chassis is `lead_m` short of the middle of the
    /// side. 0 centres it abeam.
    pub lead_m: f64,
    /// Duration of the joint-space blend from the carry pose to the pass start. 0.8 s is the
    /// longest that still fits on the short edges of a 5A crib and short enough that a 55A
    /// pass keeps the turret under its 1.8 rad/s (both checked in tests/plan_nozzle.rs).
    pub approach_s: f64,
    /// Duration of the blend from the pass end back to the carry pose (0.8 s, as above).
    pub return_s: f64,
}

impl Default for PassConfig {
    fn default() -> Self {
        Self {
            speed_mps: 1.4,
            height_m: 1.1,
            inset_m: 0.85,
            pitch_deg: 125.0,
            margin_m: 0.2,
            lead_m: 0.0,
            approach_s: 0.8,
            return_s: 0.8,
        }
    }
}

impl PassConfig {
    pub fn validate(&self) -> Result<(), PlanError> {
        for (field, value) in [
            ("arm.speed_mps", self.speed_mps),
            ("arm.height_m", self.height_m),
            ("arm.approach_s", self.approach_s),
            ("arm.return_s", self.return_s),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(PlanError::Invalid {
                    field,
                    value,
                    expected: "a finite value > 0",
                });
            }
        }
        for (field, value) in [
            ("arm.inset_m", self.inset_m),
            ("arm.margin_m", self.margin_m),
            ("arm.lead_m", self.lead_m),
        ] {
            if !value.is_finite() {
                return Err(PlanError::Invalid {
                    field,
                    value,
                    expected: "a finite length",
                });
            }
        }
        if !(self.pitch_deg >= 0.0 && self.pitch_deg <= 180.0) {
            return Err(PlanError::Invalid {
                field: "arm.pitch_deg",
                value: self.pitch_deg,
                expected: "a spray pitch in [0°, 180°] below the outward horizontal",
            });
        }
        Ok(())
    }

    pub fn pitch(&self) -> f64 {
        self.pitch_deg.to_radians()
    }
}

/// The world-frame curve of one pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PassPath {
    /// From `start` along the unit vector `dir` (horizontal).
    Line {
        start: Vector3<f64>,
        dir: Vector3<f64>,
        length: f64,
    },
    /// Anticlockwise around the world z axis at `radius`, from polar angle `angle0`.
    Arc {
        radius: f64,
        angle0: f64,
        height: f64,
        length: f64,
    },
}

impl PassPath {
    pub fn length(&self) -> f64 {
        match *self {
            PassPath::Line { length, .. } | PassPath::Arc { length, .. } => length,
        }
    }

    /// Point, unit tangent and curvature vector (d²p/dσ²) at arc length σ.
    fn at(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match *self {
            PassPath::Line { start, dir, .. } => (start + sigma * dir, dir, Vector3::zeros()),
            PassPath::Arc {
                radius,
                angle0,
                height,
                ..
            } => {
                let a = angle0 + sigma / radius;
                let (s, c) = a.sin_cos();
                (
                    Vector3::new(radius * c, radius * s, height),
                    Vector3::new(-s, c, 0.0),
                    Vector3::new(-c, -s, 0.0) / radius,
                )
            }
        }
    }

    /// The curve of side `side` (1…4) of a footprint.
    pub fn for_side(
        footprint: &Footprint,
        side: usize,
        cfg: &PassConfig,
    ) -> Result<Self, PlanError> {
        let (h, inset, margin) = (cfg.height_m, cfg.inset_m, cfg.margin_m);
        match *footprint {
            Footprint::Rectangle { half_x, half_y } => {
                // Face i in the direction of travel (anticlockwise), and its inward normal.
                let (start, dir, face) = match side {
                    1 => ([-half_x, -half_y], [1.0, 0.0], 2.0 * half_x),
                    2 => ([half_x, -half_y], [0.0, 1.0], 2.0 * half_y),
                    3 => ([half_x, half_y], [-1.0, 0.0], 2.0 * half_x),
                    4 => ([-half_x, half_y], [0.0, -1.0], 2.0 * half_y),
                    _ => panic!("sides are numbered 1 to 4"),
                };
                let length = face + 2.0 * margin;
                if !(length > 0.0) {
                    return Err(PlanError::PassGeometry {
                        side,
                        problem: format!(
                            "the pass would be {length:.3} m long (face {face:.3} m, margin \
                             {margin:.3} m at each end)"
                        ),
                    });
                }
                let dir = Vector3::new(dir[0], dir[1], 0.0);
                let inward = Vector3::new(-dir.y, dir.x, 0.0);
                let start = Vector3::new(start[0], start[1], h) - margin * dir + inset * inward;
                Ok(PassPath::Line { start, dir, length })
            }
            Footprint::Circle { radius } => {
                let rho = radius - inset;
                if !(rho > 0.05) {
                    return Err(PlanError::PassGeometry {
                        side,
                        problem: format!(
                            "an inset of {inset:.3} m leaves a pass radius of {rho:.3} m inside \
                             a tray of radius {radius:.3} m (at least 0.05 m needed)"
                        ),
                    });
                }
                let centre_angle = (side as f64 - 2.0) * 2.0 * FRAC_PI_4;
                let half = 0.5 * FRAC_PI_4 + margin / rho;
                if !(half > 0.0) {
                    return Err(PlanError::PassGeometry {
                        side,
                        problem: format!("margin {margin:.3} m leaves nothing of the side's arc"),
                    });
                }
                Ok(PassPath::Arc {
                    radius: rho,
                    angle0: centre_angle - half,
                    height: h,
                    length: 2.0 * half * rho,
                })
            }
        }
    }
}

/// One timed pass: the nozzle runs `path` at `speed` from `t_start`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NozzlePass {
    pub side: usize,
    pub path: PassPath,
    pub speed: f64,
    pub pitch: f64,
    pub t_start: f64,
}

impl NozzlePass {
    pub fn duration(&self) -> f64 {
        self.path.length() / self.speed
    }

    pub fn t_end(&self) -> f64 {
        self.t_start + self.duration()
    }

    /// The nozzle target at time t, for t inside [t_start, t_end] (clamped to the ends).
    pub fn target(&self, t: f64) -> NozzleTarget {
        let sigma = (self.speed * (t - self.t_start)).clamp(0.0, self.path.length());
        let (p, tangent, curvature) = self.path.at(sigma);
        NozzleTarget {
            p,
            v: self.speed * tangent,
            a: self.speed * self.speed * curvature,
            pitch: self.pitch,
            pitch_rate: 0.0,
            pitch_acc: 0.0,
        }
    }
}
