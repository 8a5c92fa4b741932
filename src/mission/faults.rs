//! Faults injected from the scenario (`[faults]`): what goes wrong with the robot, not with
//! the fire. Actuators that deliver less than their rating, and sensors with noise and bias
//! between the plant and the controllers. (Disturbances are `[disturbances]`, a late valve is
//! `extinguisher.valve_delay_s`, camera dropout is `camera.dropout_prob`, ground friction is
//! `[plant]`.)
//!
//! The sensor fault corrupts only what the controllers see: the spray leaves the nozzle where
//! the arm really is, and the report's tracking errors are those the controllers measured.

use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::modelsim::Sensed;

/// Constant offsets of the readings (paper coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorBias {
    /// θ1…θ4 (rad).
    pub q_rad: [f64; 4],
    /// Chassis X and Y (m).
    pub chassis_xy_m: [f64; 2],
    /// Chassis heading (rad).
    pub chassis_phi_rad: f64,
}

/// Standard deviations of white noise on the readings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// Each of θ1…θ4 (rad).
    pub q_rad: f64,
    /// Each of θ̇1…θ̇4 (rad/s).
    pub qd_radps: f64,
    /// Chassis X and Y (m).
    pub chassis_xy_m: f64,
    /// Chassis heading (rad).
    pub chassis_phi_rad: f64,
    /// Chassis speed (m/s).
    pub chassis_v_mps: f64,
    /// Chassis yaw rate (rad/s).
    pub chassis_w_radps: f64,
}

/// The `[faults]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// Share of the rated torque (URDF effort) the joint actuators deliver, in (0, 1]. The plan
    /// is still checked against the rating: the robot does not know.
    pub effort_scale: f64,
    pub sensor_noise: SensorNoise,
    pub sensor_bias: SensorBias,
}

impl Default for Faults {
    fn default() -> Self {
        Self {
            effort_scale: 1.0,
            sensor_noise: SensorNoise::default(),
            sensor_bias: SensorBias::default(),
        }
    }
}

impl Faults {
    /// The first field out of range, as `faults.<field>: <problem>`.
    pub fn check(&self) -> Result<(), String> {
        if !(self.effort_scale > 0.0 && self.effort_scale <= 1.0) {
            return Err(format!(
                "faults.effort_scale: {} is not in (0, 1]",
                self.effort_scale
            ));
        }
        let n = &self.sensor_noise;
        for (field, v) in [
            ("q_rad", n.q_rad),
            ("qd_radps", n.qd_radps),
            ("chassis_xy_m", n.chassis_xy_m),
            ("chassis_phi_rad", n.chassis_phi_rad),
            ("chassis_v_mps", n.chassis_v_mps),
            ("chassis_w_radps", n.chassis_w_radps),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!(
                    "faults.sensor_noise.{field}: {v} is not a finite deviation ≥ 0"
                ));
            }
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
        Ok(())
    }

    /// Whether the sensors are exact.
    pub fn sensors_exact(&self) -> bool {
        self.sensor_noise == SensorNoise::default() && self.sensor_bias == SensorBias::default()
    }
}

/// The corrupting sensor between plant and controllers, seeded.
pub struct FaultySensors {
    noise: SensorNoise,
    bias: SensorBias,
    rng: ChaCha8Rng,
}

impl FaultySensors {
    pub fn new(faults: &Faults, seed: u64) -> Self {
        Self {
            noise: faults.sensor_noise,
            bias: faults.sensor_bias,
            // A stream of its own, apart from the camera's and the disturbances'.
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5e45_0125),
        }
    }

    fn gauss(&mut self, std: f64) -> f64 {
        if std == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        std * z
    }

    /// What the controllers read when the plant is at `truth`.
    pub fn read(&mut self, truth: &Sensed) -> Sensed {
        let (n, b) = (self.noise, self.bias);
        let mut s = *truth;
        s.q = truth.q + Vector4::from(b.q_rad) + Vector4::from_fn(|_, _| self.gauss(n.q_rad));
        s.qd = truth.qd + Vector4::from_fn(|_, _| self.gauss(n.qd_radps));
        s.chassis.x += b.chassis_xy_m[0] + self.gauss(n.chassis_xy_m);
        s.chassis.y += b.chassis_xy_m[1] + self.gauss(n.chassis_xy_m);
        s.chassis.phi += b.chassis_phi_rad + self.gauss(n.chassis_phi_rad);
        s.chassis.v += self.gauss(n.chassis_v_mps);
        s.chassis.w += self.gauss(n.chassis_w_radps);
        s
    }
}
