//! `[variation]`: what differs between two real test fires of the same scenario, and how much.
//!
//! A real rating is earned on repeated fires (two of three put out), and no two are alike:
//! the robot is put down at Home by hand, its sensors are noisy, the floor's grip, the crib's
//! burning and the air in the hall differ, the valve opens a little late. Each source here is
//! drawn from the run's seed, so the same scenario and seed give the same run byte for byte,
//! and another seed another run.
//!
//! A plain `firetwin run` varies only the sources the scenario lists in `vary` (none by
//! default, so the shipped regression stays exact); `run --trials N` and `rate` vary every
//! source. The magnitudes were fixed, with their sources, before any ladder was run on them;
//! a magnitude changed after that is a tuning and must say so here and in the README.
//!
//! Each magnitude's doc comment below says what it is and where its value comes from;
//! `docs/scenario-keys.md` lists them with their defaults and units.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// One source of variation between test fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// Every source below.
    All,
    /// Where the chassis is put down at Home.
    Placement,
    /// Noise of the chassis pose and twist and of the joint encoders.
    Sensors,
    /// The floor's friction.
    Friction,
    /// The fire's burning rate, spread and pre-burn.
    Fire,
    /// Air movement on the jet and the powder cloud.
    Wind,
    /// The valve's delay.
    Valve,
}

impl Source {
    /// The sources `All` stands for, in a fixed order.
    pub const EACH: [Source; 6] = [
        Source::Placement,
        Source::Sensors,
        Source::Friction,
        Source::Fire,
        Source::Wind,
        Source::Valve,
    ];
}

/// The `[variation]` table (see the module docs for each magnitude's source).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Variation {
    /// What a plain run varies (`["all"]`, or some of `placement`, `sensors`, `friction`,
    /// `fire`, `wind`, `valve`); none by default. `--trials` and `rate` vary all.
    pub vary: Vec<Source>,
    /// 1σ of where the chassis is put down at Home, along and across its reference, around
    /// `chassis.startup_error`. Source: chosen: half of the default 50 mm start-up error, so
    /// 95 % of placements fall within that much of it.
    pub placement_sd_m: f64,
    /// 1σ of its heading at Home, around the start-up error's. Chosen: half of the default 2°
    /// start-up error.
    pub placement_sd_deg: f64,
    /// 1σ of the sensed chassis position, each of X and Y. Source: u-blox ZED-F9P RTK receiver:
    /// 0.01 m + 1 ppm CEP horizontal (datasheet); CEP = 1.18σ.
    pub pose_sd_m: f64,
    /// 1σ of the sensed heading. Chosen: a GNSS/IMU-fused heading of this class (no
    /// datasheet figure verified).
    pub heading_sd_deg: f64,
    /// Correlation time of the pose errors (a first-order Gauss–Markov process). Source:
    /// chosen: a fused pose wanders, it does not jump at 1 kHz; the datasheet's σ is its
    /// stationary deviation.
    pub pose_correlation_s: f64,
    /// 1σ of the sensed forward and sideways speed (white). Chosen: a fifth of the
    /// ZED-F9P's 0.05 m/s velocity accuracy, for the speed fused with the track encoders.
    pub speed_sd_mps: f64,
    /// 1σ of the sensed yaw rate (white). Source: Bosch BMI088 gyroscope: 0.014 °/s/√Hz noise
    /// density (datasheet) at a 116 Hz filter bandwidth.
    pub yaw_rate_sd_radps: f64,
    /// 1σ of each joint encoder (white). Source: a 17-bit absolute encoder on the joint: 2π/2¹⁷
    /// quantisation, /√12.
    pub encoder_sd_rad: f64,
    /// 1σ of each joint rate (white). Source: the encoder differentiated at the 1 kHz control
    /// rate: √2·σ/1 ms.
    pub encoder_rate_sd_radps: f64,
    /// The floor's Coulomb friction under the tracks, uniform (Rapier plant). Source: rubber on
    /// dry concrete, 0.6–0.8 (engineering friction tables; `plant.ground_friction`'s 0.7 is its
    /// middle).
    pub ground_friction: [f64; 2],
    /// Factor on the agent consumed by the flames (a faster-burning crib or pool eats more of
    /// it), uniform. Chosen: EN 3-7 lets a crib's moisture lie in 10–15 %; ±15 % of the
    /// burning rate.
    pub burning_rate: [f64; 2],
    /// Factor on the delay before an out cell re-ignites from a burning neighbour or its own
    /// heat (`fire.model.reignite_delay_s`), uniform. Chosen.
    pub spread_delay: [f64; 2],
    /// After the pre-burn each cell's fuel intensity is drawn uniform in [1 − this, 1]. Source:
    /// chosen: a crib or pool is not evenly involved when the attack starts.
    pub preburn_unevenness: f64,
    /// Air speed in the hall, uniform, from a direction uniform in [0, 360)°; it bends the jet
    /// and carries the powder cloud. Chosen: the draught of an indoor test hall with
    /// its smoke extraction running.
    pub wind_mps: [f64; 2],
    /// Added to `extinguisher.valve_delay_s`, uniform. Chosen: the opening time of a
    /// solenoid-piloted valve, tens of milliseconds.
    pub valve_delay_s: [f64; 2],
}

impl Default for Variation {
    fn default() -> Self {
        Self {
            vary: Vec::new(),
            placement_sd_m: 0.025,
            placement_sd_deg: 1.0,
            pose_sd_m: 0.0085,
            heading_sd_deg: 0.2,
            pose_correlation_s: 1.0,
            speed_sd_mps: 0.01,
            yaw_rate_sd_radps: 0.0026,
            encoder_sd_rad: 1.4e-5,
            encoder_rate_sd_radps: 0.02,
            ground_friction: [0.6, 0.8],
            burning_rate: [0.85, 1.15],
            spread_delay: [0.7, 1.3],
            preburn_unevenness: 0.2,
            wind_mps: [0.0, 1.0],
            valve_delay_s: [0.02, 0.10],
        }
    }
}

/// What one run drew: the values the mission uses in place of the scenario's (and nothing
/// for a source that is not varied).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Draw {
    /// The chassis at Home off its reference: along and across its heading (m), heading (°).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placement: Option<[f64; 3]>,
    /// Whether the controllers read noisy sensors (the deviations are the table's).
    pub sensors: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_friction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burning_rate: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spread_delay: Option<f64>,
    /// The largest share of fuel intensity a cell has lost at the attack.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preburn_unevenness: Option<f64>,
    /// Speed (m/s) and the direction it blows towards (°, from world +x, anticlockwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<[f64; 2]>,
    /// Added to the valve's delay (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valve_delay_s: Option<f64>,
    /// The seed of the per-cell fuel draw (the run's seed's own stream).
    #[serde(skip)]
    pub fuel_seed: u64,
}

impl Draw {
    /// Whether anything was varied.
    pub fn is_empty(&self) -> bool {
        *self
            == Draw {
                fuel_seed: self.fuel_seed,
                ..Draw::default()
            }
    }

    /// The wind as a world vector (m/s).
    pub fn wind_vector(&self) -> [f64; 2] {
        self.wind.map_or([0.0, 0.0], |[speed, deg]| {
            let (s, c) = deg.to_radians().sin_cos();
            [speed * c, speed * s]
        })
    }
}

/// Largest friction coefficient a range may reach (the tracks' rubber on the roughest floor
/// is below 1.2; 2 leaves room for a user's patch of grip tape).
pub const MAX_FRICTION: f64 = 2.0;

impl Variation {
    /// The first value out of range, as `variation.KEY: problem`.
    pub fn check(&self) -> Result<(), String> {
        let deviations = [
            ("placement_sd_m", self.placement_sd_m),
            ("placement_sd_deg", self.placement_sd_deg),
            ("pose_sd_m", self.pose_sd_m),
            ("heading_sd_deg", self.heading_sd_deg),
            ("pose_correlation_s", self.pose_correlation_s),
            ("speed_sd_mps", self.speed_sd_mps),
            ("yaw_rate_sd_radps", self.yaw_rate_sd_radps),
            ("encoder_sd_rad", self.encoder_sd_rad),
            ("encoder_rate_sd_radps", self.encoder_rate_sd_radps),
        ];
        for (key, v) in deviations {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "variation.{key}: {v} is not a finite deviation ≥ 0"
                ));
            }
        }
        // A placement beyond a metre or 30° is no longer "put down at Home".
        if self.placement_sd_m > 0.5 || self.placement_sd_deg > 15.0 {
            return Err(format!(
                "variation.{}: a placement deviation above 0.5 m or 15° is not a placement at Home",
                if self.placement_sd_m > 0.5 {
                    "placement_sd_m"
                } else {
                    "placement_sd_deg"
                }
            ));
        }
        let ranges: [(&str, [f64; 2], f64, f64, &str); 5] = [
            (
                "ground_friction",
                self.ground_friction,
                0.0,
                MAX_FRICTION,
                "a friction range within (0, 2]",
            ),
            (
                "burning_rate",
                self.burning_rate,
                0.0,
                10.0,
                "a factor range within (0, 10]",
            ),
            (
                "spread_delay",
                self.spread_delay,
                0.0,
                10.0,
                "a factor range within (0, 10]",
            ),
            (
                "wind_mps",
                self.wind_mps,
                -f64::MIN_POSITIVE,
                20.0,
                "a speed range within [0, 20] m/s",
            ),
            (
                "valve_delay_s",
                self.valve_delay_s,
                -f64::MIN_POSITIVE,
                5.0,
                "a delay range within [0, 5] s",
            ),
        ];
        for (key, [lo, hi], above, max, expected) in ranges {
            let ok = lo.is_finite() && hi.is_finite() && lo > above && lo <= hi && hi <= max;
            if !ok {
                return Err(format!(
                    "variation.{key}: [{lo}, {hi}] is not {expected} with the lower bound first"
                ));
            }
        }
        if !(0.0..=0.9).contains(&self.preburn_unevenness) {
            return Err(format!(
                "variation.preburn_unevenness: {} is outside the range [0, 0.9]",
                self.preburn_unevenness
            ));
        }
        Ok(())
    }

    /// Whether `source` is varied when the run varies `vary`.
    fn varies(vary: &[Source], source: Source) -> bool {
        vary.iter().any(|&s| s == source || s == Source::All)
    }

    /// Draws the sources in `vary` from `seed`. Every quantity is drawn whether it is varied
    /// or not, in a fixed order, so that varying one source does not change another's draw.
    pub fn draw(&self, vary: &[Source], seed: u64) -> Draw {
        // A stream of its own, apart from the camera's, the sensors' and the disturbances'.
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7a41_a710_0f1e_57ed);
        let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
        let placement = [
            self.placement_sd_m * normal(),
            self.placement_sd_m * normal(),
            self.placement_sd_deg * normal(),
        ];
        let mut uniform = |[lo, hi]: [f64; 2]| lo + (hi - lo) * rng.random::<f64>();
        let friction = uniform(self.ground_friction);
        let burning = uniform(self.burning_rate);
        let spread = uniform(self.spread_delay);
        let wind_speed = uniform(self.wind_mps);
        let wind_deg = uniform([0.0, 360.0]);
        let valve = uniform(self.valve_delay_s);
        let fuel_seed = rng.random::<u64>();
        let on = |s| Self::varies(vary, s);
        Draw {
            placement: on(Source::Placement).then_some(placement),
            sensors: on(Source::Sensors),
            ground_friction: on(Source::Friction).then_some(friction),
            burning_rate: on(Source::Fire).then_some(burning),
            spread_delay: on(Source::Fire).then_some(spread),
            preburn_unevenness: on(Source::Fire).then_some(self.preburn_unevenness),
            wind: on(Source::Wind).then_some([wind_speed, wind_deg]),
            valve_delay_s: on(Source::Valve).then_some(valve),
            fuel_seed,
        }
    }

    /// The sensor noise the controllers read with when the sensors are varied.
    pub fn sensor_noise(&self) -> crate::control_loop::SensorNoise {
        crate::control_loop::SensorNoise {
            q_rad: self.encoder_sd_rad,
            qd_radps: self.encoder_rate_sd_radps,
            chassis_xy_m: self.pose_sd_m,
            chassis_phi_rad: self.heading_sd_deg.to_radians(),
            chassis_v_mps: self.speed_sd_mps,
            chassis_w_radps: self.yaw_rate_sd_radps,
            nozzle_m: 0.0,
            track_mps: 0.0,
        }
    }
}

/// Each cell's fuel intensity at the attack: uniform in [1 − unevenness, 1], from `seed`.
pub fn preburn_fuel(cells: usize, unevenness: f64, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..cells)
        .map(|_| 1.0 - unevenness * rng.random::<f64>())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_source_drawn_alone_draws_what_it_draws_with_the_others() {
        let v = Variation::default();
        let all = v.draw(&[Source::All], 11);
        let wind = v.draw(&[Source::Wind], 11);
        assert_eq!(all.wind, wind.wind);
        assert!(wind.placement.is_none() && !wind.sensors);
        assert!(v.draw(&[], 11).is_empty());
        assert_ne!(v.draw(&[Source::All], 12).wind, all.wind);
    }

    #[test]
    fn draws_stay_in_their_ranges() {
        let v = Variation::default();
        for seed in 0..200 {
            let d = v.draw(&[Source::All], seed);
            let f = d.ground_friction.unwrap();
            assert!((0.6..=0.8).contains(&f), "{f}");
            let [speed, deg] = d.wind.unwrap();
            assert!((0.0..=1.0).contains(&speed) && (0.0..360.0).contains(&deg));
            let valve = d.valve_delay_s.unwrap();
            assert!((0.02..=0.10).contains(&valve));
        }
        let fuel = preburn_fuel(1000, 0.2, 3);
        assert!(fuel.iter().all(|f| (0.8..=1.0).contains(f)));
        let mean = fuel.iter().sum::<f64>() / 1000.0;
        assert!((mean - 0.9).abs() < 0.01, "{mean}");
    }

    #[test]
    fn bad_values_name_their_key() {
        let bad = |f: fn(&mut Variation)| {
            let mut v = Variation::default();
            f(&mut v);
            v.check().unwrap_err()
        };
        assert!(bad(|v| v.pose_sd_m = -1.0).starts_with("variation.pose_sd_m"));
        assert!(bad(|v| v.encoder_sd_rad = f64::NAN).starts_with("variation.encoder_sd_rad"));
        assert!(bad(|v| v.ground_friction = [0.0, 0.8]).starts_with("variation.ground_friction"));
        assert!(bad(|v| v.ground_friction = [0.5, 2.5]).starts_with("variation.ground_friction"));
        assert!(bad(|v| v.burning_rate = [1.2, 0.8]).starts_with("variation.burning_rate"));
        assert!(bad(|v| v.wind_mps = [-1.0, 1.0]).starts_with("variation.wind_mps"));
        assert!(Variation::default().check().is_ok());
    }
}
