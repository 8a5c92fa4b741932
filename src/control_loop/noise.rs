//! Sensor noise: the standard deviations of the zero-mean Gaussian noise on each reading the
//! controllers get. The Rapier plant's sensors have it (`[plant] sensor_noise`), and a sensor
//! fault adds it between either plant and the controllers (`[faults] sensor_noise`). All zero
//! (the default) gives exact readings.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// Joint encoders, each of θ1..θ4 (rad).
    pub q_rad: f64,
    /// Joint rates, each of θ̇1..θ̇4 (rad/s).
    pub qd_radps: f64,
    /// Chassis position, each of X and Y (m).
    pub chassis_xy_m: f64,
    /// Chassis heading φ (rad).
    pub chassis_phi_rad: f64,
    /// Chassis forward and lateral speed (m/s).
    pub chassis_v_mps: f64,
    /// Chassis yaw rate (rad/s).
    pub chassis_w_radps: f64,
    /// Nozzle position, each axis (m; the orientation is read exactly). A plant sensor: the
    /// loop's readings hold no nozzle.
    pub nozzle_m: f64,
    /// Track (belt) speed encoders (m/s). A plant sensor, as `nozzle_m`.
    pub track_mps: f64,
}

impl SensorNoise {
    /// Each deviation by its field name in the config that holds it (both the plant's and the
    /// faults' call it `sensor_noise`).
    pub fn fields(&self) -> [(&'static str, f64); 8] {
        [
            ("sensor_noise.q_rad", self.q_rad),
            ("sensor_noise.qd_radps", self.qd_radps),
            ("sensor_noise.chassis_xy_m", self.chassis_xy_m),
            ("sensor_noise.chassis_phi_rad", self.chassis_phi_rad),
            ("sensor_noise.chassis_v_mps", self.chassis_v_mps),
            ("sensor_noise.chassis_w_radps", self.chassis_w_radps),
            ("sensor_noise.nozzle_m", self.nozzle_m),
            ("sensor_noise.track_mps", self.track_mps),
        ]
    }

    /// Whether any reading is noisy.
    pub fn is_active(&self) -> bool {
        self.fields().iter().any(|(_, v)| *v > 0.0)
    }

    /// The first deviation that is not finite and ≥ 0, with its name as in [`Self::fields`].
    pub fn check(&self) -> Result<(), (&'static str, f64)> {
        match self
            .fields()
            .into_iter()
            .find(|(_, v)| !(*v >= 0.0 && v.is_finite()))
        {
            Some(bad) => Err(bad),
            None => Ok(()),
        }
    }
}
