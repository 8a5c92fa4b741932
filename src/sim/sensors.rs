//! Sensor readings, taken from the physics state once per control period, with optional
//! seeded Gaussian noise.

use nalgebra::{Isometry3, Translation3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::config::SensorNoise;
use crate::angle::wrap_angle;

/// The chassis in the world's ground plane, as the paper's chassis controller sees it: the
/// controllers' own type. Its reference point is the URDF chassis frame's origin (on the
/// ground under the geometric centre, below the chassis body's centre of mass); this
/// reading's heading is wrapped to (−π, π].
pub use crate::control::ChassisState;

/// What the controllers get each control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Simulated time of the reading (s).
    pub time_s: f64,
    /// Joint angles in paper coordinates [θ1, θ2, θ3, θ4] (rad).
    pub q: Vector4<f64>,
    /// Joint rates (rad/s).
    pub qd: Vector4<f64>,
    pub chassis: ChassisState,
    /// Sideways speed of the chassis reference point (to the chassis' left): non-zero only
    /// when the tracks skid (m/s).
    pub chassis_v_lateral_mps: f64,
    /// Nozzle frame in the world (+x is the spray axis).
    pub nozzle: Isometry3<f64>,
    /// Belt speeds `[left, right]` from the track drive encoders (m/s).
    pub track_speeds_mps: [f64; 2],
}

/// Seeded zero-mean Gaussian noise.
#[derive(Debug, Clone)]
pub(crate) struct Noise {
    sigma: SensorNoise,
    rng: ChaCha8Rng,
}

impl Noise {
    pub fn new(sigma: SensorNoise, seed: u64) -> Self {
        Self {
            sigma,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    fn standard_normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// Draws whatever `sigma` is, so that switching one reading's noise on does not shift
    /// the others'.
    fn sample(&mut self, sigma: f64) -> f64 {
        sigma * self.standard_normal()
    }

    /// `truth` with noise added. Draws a fixed number of samples per call whatever the
    /// settings, so one noise source does not shift the others' sequences.
    pub fn corrupt(&mut self, truth: &Sensors) -> Sensors {
        let s = self.sigma;
        let mut out = *truth;
        for i in 0..4 {
            out.q[i] += self.sample(s.q_rad);
            out.qd[i] += self.sample(s.qd_radps);
        }
        out.chassis.x += self.sample(s.chassis_xy_m);
        out.chassis.y += self.sample(s.chassis_xy_m);
        out.chassis.phi = wrap_angle(out.chassis.phi + self.sample(s.chassis_phi_rad));
        out.chassis.v += self.sample(s.chassis_v_mps);
        out.chassis_v_lateral_mps += self.sample(s.chassis_v_mps);
        out.chassis.w += self.sample(s.chassis_w_radps);
        let dp = nalgebra::Vector3::new(
            self.sample(s.nozzle_m),
            self.sample(s.nozzle_m),
            self.sample(s.nozzle_m),
        );
        out.nozzle = Translation3::from(dp) * out.nozzle;
        for v in &mut out.track_speeds_mps {
            *v += self.sample(s.track_mps);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_samples_have_unit_variance() {
        let mut n = Noise::new(SensorNoise::default(), 7);
        let xs: Vec<f64> = (0..20000).map(|_| n.standard_normal()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.04, "variance {var}");
    }
}
