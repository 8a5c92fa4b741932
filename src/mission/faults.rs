//! The scenario's sensor faults (`[faults]`, see [`crate::scenario::faults`]) between the
//! plant and the controllers.
//!
//! The sensor fault corrupts only what the controllers see: the spray leaves the nozzle where
//! the arm really is, and the report's tracking errors are those the controllers measured.

use crate::control_loop::Sensed;
use crate::scenario::faults::{Faults, SensorBias, SensorNoise};
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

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

    /// Draws whatever `std` is, so that switching one channel on does not shift the others.
    fn gauss(&mut self, std: f64) -> f64 {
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
        s.v_lateral += self.gauss(n.chassis_v_mps);
        s.chassis.w += self.gauss(n.chassis_w_radps);
        s
    }
}
