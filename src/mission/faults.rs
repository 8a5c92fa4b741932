//! The scenario's sensor faults (`[faults]`, see [`crate::scenario::faults`]) between the
//! plant and the controllers.
//!
//! The sensor fault corrupts only what the controllers see: the spray leaves the nozzle where
//! the arm really is, and the report's tracking errors are the true pose's (the plant's), not
//! those the controllers measured.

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
    /// Per read, how much of the pose error is kept: exp(−dt/τ) for a pose error correlated
    /// over τ (a first-order Gauss–Markov process), 0 for white noise.
    keep: f64,
    /// The pose error (X, Y, φ) carried from read to read; `None` before the first.
    pose_error: Option<[f64; 3]>,
}

impl FaultySensors {
    /// `pose_correlation_s` (τ, 0 for white noise) correlates the chassis pose's errors over
    /// reads `dt_s` apart; their standard deviations stay the noise's.
    pub fn new(faults: &Faults, seed: u64, pose_correlation_s: f64, dt_s: f64) -> Self {
        Self {
            noise: faults.sensor_noise,
            bias: faults.sensor_bias,
            // A stream of its own, apart from the camera's and the disturbances'.
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5e45_0125),
            keep: if pose_correlation_s > 0.0 {
                (-dt_s / pose_correlation_s).exp()
            } else {
                0.0
            },
            pose_error: None,
        }
    }

    /// This read's pose error: the last one kept by `keep`, plus fresh noise that holds the
    /// deviation at the noise's.
    fn pose_noise(&mut self) -> [f64; 3] {
        let n = self.noise;
        let sigma = [n.chassis_xy_m, n.chassis_xy_m, n.chassis_phi_rad];
        let fresh = sigma.map(|s| self.gauss(s));
        let e = match self.pose_error {
            None => fresh,
            Some(last) => {
                let scale = (1.0 - self.keep * self.keep).sqrt();
                std::array::from_fn(|i| self.keep * last[i] + scale * fresh[i])
            }
        };
        self.pose_error = Some(e);
        e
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
        let [ex, ey, ephi] = self.pose_noise();
        s.chassis.x += b.chassis_xy_m[0] + ex;
        s.chassis.y += b.chassis_xy_m[1] + ey;
        s.chassis.phi += b.chassis_phi_rad + ephi;
        s.chassis.v += self.gauss(n.chassis_v_mps);
        s.v_lateral += self.gauss(n.chassis_v_mps);
        s.chassis.w += self.gauss(n.chassis_w_radps);
        s
    }
}
