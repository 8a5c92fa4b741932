//! Seeded, bounded disturbances for the model-only plant: f = [f1, f2] in Eq. 9 and a joint
//! torque τ_d added to Eq. 5.
//!
//! Each channel is a piecewise-linear signal through random knots drawn uniformly in
//! [−max, max] every `knot_s`: continuous (so RK4 integrates it properly), bounded by its
//! maximum everywhere, with energy up to about 1/(2 knot_s) Hz. ChaCha8 seeded from `seed`
//! makes it the same on every machine.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::control_loop::LoopError;

/// Disturbance bounds (scenario `[disturbances]`; the seed is the run's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Disturbances {
    /// f_m1 (m/s²) and f_m2 (rad/s²) of Eq. 9. Design assumption: 0.2 m/s² is ≈ 140 N on the
    /// 700 kg robot (rolling-resistance and slope changes of 1–2 %); 0.3 rad/s² is ≈ 75 N·m of
    /// unmodelled yaw moment on its ≈ 250 kg·m².
    pub chassis_max: [f64; 2],
    /// Bound of the joint torque disturbance per joint (N·m). Design assumption: about 1 % of
    /// the gravity torques (≈ 300 N·m on joints B and D, ≈ 1.3 N·m on G) for friction the
    /// model leaves out.
    pub arm_max_nm: [f64; 4],
    /// Spacing of the random knots (s).
    pub knot_s: f64,
    /// Every knot at +max or −max (random sign) instead of anywhere between: the disturbance
    /// at its bounds, the worst case the sliding-mode gains P_i ≥ f_mi are sized for.
    pub at_bounds: bool,
}

impl Default for Disturbances {
    fn default() -> Self {
        Self {
            chassis_max: [0.2, 0.3],
            arm_max_nm: [3.0, 3.0, 3.0, 0.015],
            knot_s: 0.05,
            at_bounds: false,
        }
    }
}

impl Disturbances {
    /// No disturbance at all.
    pub fn none() -> Self {
        Self {
            chassis_max: [0.0; 2],
            arm_max_nm: [0.0; 4],
            ..Self::default()
        }
    }

    pub fn validate(&self) -> Result<(), LoopError> {
        let chassis = self.chassis_max.map(|v| ("chassis_max", v));
        let arm = self.arm_max_nm.map(|v| ("arm_max_nm", v));
        for (field, value) in chassis.into_iter().chain(arm) {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(LoopError::Invalid {
                    field: field.into(),
                    value,
                    expected: "a finite bound ≥ 0",
                });
            }
        }
        if !(self.knot_s > 0.0 && self.knot_s.is_finite()) {
            return Err(LoopError::Invalid {
                field: "knot_s".into(),
                value: self.knot_s,
                expected: "a finite interval > 0 s",
            });
        }
        Ok(())
    }
}

/// Channels: f1, f2, τ_d1…τ_d4.
pub const CHANNELS: usize = 6;

/// The signals of one run, drawn once.
#[derive(Debug, Clone)]
pub struct DisturbanceSignal {
    knot_s: f64,
    knots: Vec<[f64; CHANNELS]>,
}

impl DisturbanceSignal {
    pub fn new(cfg: &Disturbances, seed: u64, duration: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let max: [f64; CHANNELS] = [
            cfg.chassis_max[0],
            cfg.chassis_max[1],
            cfg.arm_max_nm[0],
            cfg.arm_max_nm[1],
            cfg.arm_max_nm[2],
            cfg.arm_max_nm[3],
        ];
        let n = (duration.max(0.0) / cfg.knot_s).ceil() as usize + 2;
        let knots = (0..n)
            .map(|_| {
                max.map(|m| {
                    if cfg.at_bounds {
                        if rng.random::<bool>() {
                            m
                        } else {
                            -m
                        }
                    } else {
                        m * rng.random_range(-1.0..=1.0)
                    }
                })
            })
            .collect();
        Self {
            knot_s: cfg.knot_s,
            knots,
        }
    }

    /// All channels at time t (held at the last knot past the end).
    pub fn at(&self, t: f64) -> [f64; CHANNELS] {
        let x = (t / self.knot_s).max(0.0);
        let i = (x.floor() as usize).min(self.knots.len() - 2);
        let frac = (x - i as f64).min(1.0);
        let (a, b) = (self.knots[i], self.knots[i + 1]);
        std::array::from_fn(|c| a[c] + frac * (b[c] - a[c]))
    }

    /// Eq. 9's f at time t.
    pub fn chassis(&self, t: f64) -> [f64; 2] {
        let d = self.at(t);
        [d[0], d[1]]
    }

    /// τ_d at time t.
    pub fn arm(&self, t: f64) -> [f64; 4] {
        let d = self.at(t);
        [d[2], d[3], d[4], d[5]]
    }
}
