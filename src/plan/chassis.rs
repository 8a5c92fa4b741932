//! Trajectory II in time: the closed path of [`super::path`] run with the speed profile of
//! [`super::profile`], giving the references X_R, Y_R, φ_R, v_R, w_R and their derivatives
//! v̇_R, ẇ_R that the chassis controller (Eq. 8–11) needs.

use serde::{Deserialize, Serialize};

use super::error::PlanError;
use super::footprint::Footprint;
use super::path::ChassisPath;
use super::profile::SpeedProfile;
use crate::robot::ChassisGeometry;

/// Settings of trajectory II (scenario `[chassis]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ChassisPathConfig {
    /// Distance of the path from the fire's footprint. Design assumption: the paper does not
    /// give it; 0.86 m is what its timing implies for class 20A (one lap of a 2.0 × 0.5 m crib
    /// at 0.88 m/s in 11.824 s is 10.41 m, the perimeter 2·(2.0 + 0.5) + 2π·0.86), and it
    /// leaves 0.21 m between the tracks of the 1.3 m wide chassis and the crib.
    pub standoff_m: f64,
    /// Cruise speed of the chassis (paper: 0.88 m/s).
    pub speed_mps: f64,
    /// Peak tangential acceleration of the start and stop ramps (design assumption, 0.1 g).
    pub max_accel_mps2: f64,
    /// Peak reference yaw acceleration, which sets the length of the corner transitions
    /// (L = 1.5 v²/(R ẇ_max)). Design assumption: 3 rad/s² is ±1.6 m/s² of differential track
    /// acceleration on the 1.05 m gauge; at 0.88 m/s and R = 0.86 m it gives 0.45 m
    /// transitions, which fit on the 0.5 m ends of every class A crib (two per end).
    pub max_yaw_accel_rps2: f64,
    /// Smallest allowed gap between the chassis body (tracks included) and the footprint.
    pub min_clearance_m: f64,
}

impl Default for ChassisPathConfig {
    fn default() -> Self {
        Self {
            standoff_m: 0.86,
            speed_mps: 0.88,
            max_accel_mps2: 1.0,
            max_yaw_accel_rps2: 3.0,
            min_clearance_m: 0.1,
        }
    }
}

impl ChassisPathConfig {
    pub fn validate(&self) -> Result<(), PlanError> {
        for (field, value) in [
            ("chassis.standoff_m", self.standoff_m),
            ("chassis.speed_mps", self.speed_mps),
            ("chassis.max_accel_mps2", self.max_accel_mps2),
            ("chassis.max_yaw_accel_rps2", self.max_yaw_accel_rps2),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(PlanError::Invalid {
                    field,
                    value,
                    expected: "a finite value > 0",
                });
            }
        }
        if !(self.min_clearance_m >= 0.0 && self.min_clearance_m.is_finite()) {
            return Err(PlanError::Invalid {
                field: "chassis.min_clearance_m",
                value: self.min_clearance_m,
                expected: "a finite distance ≥ 0 m",
            });
        }
        Ok(())
    }

    /// Transition length for a corner of radius `radius`: ẇ_R peaks at 1.5 v²/(R L).
    pub fn transition_length(&self, radius: f64) -> f64 {
        1.5 * self.speed_mps * self.speed_mps / (radius * self.max_yaw_accel_rps2)
    }

    /// The closed path around `footprint`, checked for clearance against the chassis body.
    pub fn build_path(
        &self,
        footprint: &Footprint,
        chassis: &ChassisGeometry,
    ) -> Result<ChassisPath, PlanError> {
        self.validate()?;
        let transition = match footprint {
            Footprint::Rectangle { .. } => self.transition_length(self.standoff_m),
            Footprint::Circle { .. } => 0.0,
        };
        let path = ChassisPath::new(footprint, self.standoff_m, transition)?;
        let (s_m, clearance_m) = path.min_clearance(
            chassis.track_length,
            chassis.track_gauge + chassis.track_width,
        );
        if clearance_m < self.min_clearance_m {
            return Err(PlanError::Clearance {
                s_m,
                clearance_m,
                min_clearance_m: self.min_clearance_m,
            });
        }
        Ok(path)
    }
}

impl ChassisPath {
    /// Smallest gap between the footprint and a `length` × `width` rectangle centred on the
    /// path and aligned with it, over one lap sampled every centimetre: (s, gap).
    pub fn min_clearance(&self, length: f64, width: f64) -> (f64, f64) {
        let n = (self.perimeter / 0.01).ceil() as usize;
        let (hl, hw) = (0.5 * length, 0.5 * width);
        let mut best = (0.0, f64::INFINITY);
        for i in 0..n {
            let s = self.perimeter * i as f64 / n as f64;
            let p = self.at(s);
            let (sin, cos) = p.heading.sin_cos();
            let corner = |a: f64, b: f64| [p.x + a * cos - b * sin, p.y + a * sin + b * cos];
            let body = [
                corner(-hl, -hw),
                corner(hl, -hw),
                corner(hl, hw),
                corner(-hl, hw),
            ];
            let gap = self.footprint.distance_to_polygon(&body);
            if gap < best.1 {
                best = (s, gap);
            }
        }
        best
    }
}

/// Chassis reference at one time (world frame; the chassis frame origin is on the ground
/// under its geometric centre, taken as the C.G. of Fig. 13).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ChassisReference {
    pub t: f64,
    /// Arc length along the path.
    pub s: f64,
    pub x: f64,
    pub y: f64,
    pub phi: f64,
    pub v: f64,
    pub w: f64,
    pub v_dot: f64,
    pub w_dot: f64,
}

/// Trajectory II: a path, where on it the run starts, and the speed profile.
#[derive(Debug, Clone, Serialize)]
pub struct ChassisTrajectory {
    pub path: ChassisPath,
    pub profile: SpeedProfile,
    /// Arc length at t = 0.
    pub s_start: f64,
}

impl ChassisTrajectory {
    pub fn reference(&self, t: f64) -> ChassisReference {
        let p = self.profile.at(t);
        let pt = self.path.at(self.s_start + p.s);
        ChassisReference {
            t,
            s: pt.s,
            x: pt.x,
            y: pt.y,
            phi: pt.heading,
            v: p.v,
            w: p.v * pt.curvature,
            v_dot: p.a,
            w_dot: p.a * pt.curvature + p.v * p.v * pt.dcurvature_ds,
        }
    }

    /// Time at which the reference passes arc length `s`, for an s inside the cruise part.
    pub fn cruise_time_at(&self, s: f64) -> f64 {
        self.profile.ramp_up_s
            + (s - self.s_start - self.profile.ramp_up_m()) / self.profile.cruise_speed
    }

    pub fn duration(&self) -> f64 {
        self.profile.duration()
    }
}
