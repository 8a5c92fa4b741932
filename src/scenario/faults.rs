//! `[faults]`: what goes wrong with the robot, not with the fire. Actuators that deliver less
//! than their rating, sensors with noise and bias between the plant and the controllers, and
//! a box left in the chassis' way (the Rapier plant only: the model-only plant has no
//! contacts, and refuses it).
//! (Disturbances are `[disturbances]`, a late valve is `extinguisher.valve_delay_s`, camera
//! dropout is `camera.dropout_prob`, ground friction is `[plant]`.) The mission applies them
//! ([`crate::mission::faults`]).

use serde::{Deserialize, Serialize};

pub use crate::control_loop::SensorNoise;

/// Constant offsets of the readings (paper coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SensorBias {
    /// θ1…θ4 (rad).
    pub q_rad: [f64; 4],
    /// Chassis X and Y (m).
    pub chassis_xy_m: [f64; 2],
    /// Chassis heading (rad).
    pub chassis_phi_rad: f64,
}

/// The `[faults]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// Share of the rated torque (URDF effort) the joint actuators deliver. The plan
    /// is still checked against the rating: the robot does not know.
    pub effort_scale: f64,
    pub sensor_noise: SensorNoise,
    pub sensor_bias: SensorBias,
    /// A static box in the world besides the test fire's parts: something left on the floor
    /// across the chassis' path (`center_m`, `half_extents_m`, `yaw_rad`, as `[plant]`'s
    /// obstacles).
    pub obstacle: Option<crate::sim::Obstacle>,
}

impl Default for Faults {
    fn default() -> Self {
        Self {
            effort_scale: 1.0,
            sensor_noise: SensorNoise::default(),
            sensor_bias: SensorBias::default(),
            obstacle: None,
        }
    }
}

impl Faults {
    /// The first field out of range, as `faults.<field>: <problem>`.
    pub fn check(&self) -> Result<(), String> {
        let effort = super::validate::range_of("faults.effort_scale");
        if !effort.contains(self.effort_scale) {
            return Err(format!(
                "faults.effort_scale: {} is not in {}",
                self.effort_scale,
                effort.interval()
            ));
        }
        if let Err((field, v)) = self.sensor_noise.check() {
            return Err(format!("faults.{field}: {v} is not a finite deviation ≥ 0"));
        }
        // The fault sits between the plant and the controllers, whose readings hold neither.
        let n = &self.sensor_noise;
        if n.nozzle_m != 0.0 || n.track_mps != 0.0 {
            let field = if n.nozzle_m != 0.0 {
                "nozzle_m"
            } else {
                "track_mps"
            };
            return Err(format!(
                "faults.sensor_noise.{field}: the controllers read no nozzle or track sensor; \
                 set this noise in [plant] sensor_noise"
            ));
        }
        let b = &self.sensor_bias;
        let biases = b
            .q_rad
            .iter()
            .chain(&b.chassis_xy_m)
            .chain(std::iter::once(&b.chassis_phi_rad));
        if let Some(v) = biases.into_iter().find(|v| !v.is_finite()) {
            return Err(format!("faults.sensor_bias: {v} is not a finite offset"));
        }
        if let Some(o) = &self.obstacle {
            let finite = o.center_m.iter().chain([&o.yaw_rad]).all(|v| v.is_finite());
            if !finite {
                return Err("faults.obstacle: a centre or yaw is not finite".into());
            }
            if !o.half_extents_m.iter().all(|h| h.is_finite() && *h > 0.0) {
                return Err("faults.obstacle.half_extents_m: each must be finite and > 0".into());
            }
        }
        Ok(())
    }

    /// Whether the sensors are exact.
    pub fn sensors_exact(&self) -> bool {
        self.sensor_noise == SensorNoise::default() && self.sensor_bias == SensorBias::default()
    }
}
