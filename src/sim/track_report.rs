//! `firetwin track-theory`: the tables of `docs/track-theory.md`, the track force model and
//! the Rapier plant against skid-steer theory ([`super::track_theory`]), and the slip model's
//! predictions on circles and a figure-eight outside the grid it was fitted on.

use std::fmt::Write as _;

use nalgebra::Vector4;
use serde::Serialize;

use super::config::PlantConfig;
use super::error::SimError;
use super::identify::Holder;
use super::plant::TrackCommand;
use super::track_theory::{
    belts_for_ratio, kinematic, plant_contact, plant_turn, solve_steady, Chassis, Contact,
    Friction, SteadyTurn,
};
use crate::control::SlipModel;
use crate::robot::RobotModel;

/// Janosi–Hanamoto shear moduli compared (m). Wong's tables give K of a few mm to a few cm
/// for firm ground; the force model is the K → 0 limit.
pub const SHEAR_MODULI_M: [f64; 3] = [0.005, 0.01, 0.025];

/// Track speed ratios ρ = inner / outer of the radius table.
pub const RATIOS: [f64; 7] = [-1.0, -0.5, 0.0, 0.25, 0.5, 0.75, 0.9];

/// Outer belt speed of the low-speed tables (m/s): slow enough that the centripetal force
/// is a few % of the friction (a_y ≤ 0.3 m/s² at ρ ≥ −0.5).
pub const LOW_SPEED_MPS: f64 = 0.4;

/// The ratio and the outer belt speeds of the lateral-acceleration table.
pub const SPEED_RATIO: f64 = 0.5;
pub const SPEEDS_MPS: [f64; 9] = [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];

/// One row of the thrust table: a steady turn at ratio ρ under each model.
#[derive(Debug, Clone, Serialize)]
pub struct ThrustRow {
    pub ratio: f64,
    /// Quasi-static Coulomb strips (outer belt 1 m/s; scale-free).
    pub theory: Option<SteadyTurn>,
    /// Pure Coulomb (no regularisation) on the plant's stations and rest loads, quasi-static.
    pub stations_coulomb: Option<SteadyTurn>,
    pub force_model: Option<SteadyTurn>,
    pub plant: SteadyTurn,
}

#[derive(Debug, Clone, Serialize)]
pub struct RadiusRow {
    pub ratio: f64,
    pub kinematic_radius_m: f64,
    pub kinematic_w_radps: f64,
    pub coulomb: Option<SteadyTurn>,
    pub janosi_hanamoto: Vec<Option<SteadyTurn>>,
    pub stations_coulomb: Option<SteadyTurn>,
    pub force_model: Option<SteadyTurn>,
    pub plant: SteadyTurn,
}

#[derive(Debug, Clone, Serialize)]
pub struct SpeedRow {
    pub outer_mps: f64,
    /// The uniform Coulomb strips with the robot's mass (centripetal force in, no load
    /// transfer).
    pub strips: Option<SteadyTurn>,
    pub force_model: Option<SteadyTurn>,
    /// The force model on the loads the Rapier plant's stations carry in this turn (the
    /// centrifugal moment's load transfer in).
    pub force_model_plant_loads: Option<SteadyTurn>,
    pub plant: SteadyTurn,
}

/// The slip model's open-loop prediction on one path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlipCheck {
    /// Sideways speed: predicted (from the measured v, w) minus measured (m/s).
    pub lateral_rms_mps: f64,
    pub lateral_max_mps: f64,
    /// Yaw rate: measured minus asked for (rad/s), and the largest relative to |w| asked.
    pub yaw_rms_radps: f64,
    pub yaw_max_radps: f64,
    /// Mean sideways speed measured and predicted over the evaluation window (m/s).
    pub lateral_mean_mps: f64,
    pub lateral_mean_predicted_mps: f64,
    /// Mean yaw rate asked and measured (rad/s).
    pub yaw_mean_asked_radps: f64,
    pub yaw_mean_radps: f64,
}

/// A path the chassis is asked to follow open loop: forward speed and yaw rate against time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Path {
    /// A left circle of `radius_m` at `speed_mps`.
    Circle { speed_mps: f64, radius_m: f64 },
    /// A left loop then a right loop of `radius_m` at `speed_mps`, the yaw rate reversed
    /// linearly over `reverse_s`.
    FigureEight {
        speed_mps: f64,
        radius_m: f64,
        reverse_s: f64,
    },
}

/// Time to wait before measuring a circle (s): the drives' ramp and the slip transient.
pub const CIRCLE_SETTLE_S: f64 = 3.0;
/// The circle's measuring window (s).
pub const CIRCLE_AVERAGE_S: f64 = 1.0;
/// The figure-eight's start-up, not measured (s): the ramp from rest.
pub const EIGHT_SETTLE_S: f64 = 1.5;

impl Path {
    /// (v, w) asked at `t`, and the path's duration.
    pub fn at(&self, t: f64) -> (f64, f64) {
        match *self {
            Path::Circle {
                speed_mps,
                radius_m,
            } => (speed_mps, speed_mps / radius_m),
            Path::FigureEight {
                speed_mps,
                radius_m,
                reverse_s,
            } => {
                let w0 = speed_mps / radius_m;
                let loop_s = std::f64::consts::TAU * radius_m / speed_mps;
                let t_rev = EIGHT_SETTLE_S + loop_s;
                let w = if t < t_rev - reverse_s / 2.0 {
                    w0
                } else if t < t_rev + reverse_s / 2.0 {
                    w0 * (1.0 - 2.0 * (t - t_rev + reverse_s / 2.0) / reverse_s)
                } else {
                    -w0
                };
                (speed_mps, w)
            }
        }
    }

    pub fn duration_s(&self) -> f64 {
        match *self {
            Path::Circle { .. } => CIRCLE_SETTLE_S + CIRCLE_AVERAGE_S,
            Path::FigureEight {
                speed_mps,
                radius_m,
                ..
            } => EIGHT_SETTLE_S + 2.0 * std::f64::consts::TAU * radius_m / speed_mps,
        }
    }

    fn settle_s(&self) -> f64 {
        match self {
            Path::Circle { .. } => CIRCLE_SETTLE_S,
            Path::FigureEight { .. } => EIGHT_SETTLE_S,
        }
    }

    pub fn label(&self) -> String {
        match *self {
            Path::Circle {
                speed_mps,
                radius_m,
            } => format!("circle R {radius_m} m at {speed_mps} m/s"),
            Path::FigureEight {
                speed_mps,
                radius_m,
                reverse_s,
            } => format!(
                "figure-eight, loops of R {radius_m} m at {speed_mps} m/s, yaw rate reversed in {reverse_s} s"
            ),
        }
    }
}

/// Drives `path` open loop with the slip model's track speeds for the asked (v, w), the arm
/// held at `q_hold`, and compares what the chassis does with what the model predicts, after
/// the path's start-up.
pub fn check_slip(
    model: &RobotModel,
    config: &PlantConfig,
    q_hold: &Vector4<f64>,
    slip: &SlipModel,
    path: &Path,
) -> Result<SlipCheck, SimError> {
    let config = PlantConfig {
        obstacles: Vec::new(),
        ..config.clone()
    };
    let mut holder = Holder::new(model, &config, q_hold)?;
    let dt = config.control_period_s;
    let steps = (path.duration_s() / dt).round() as usize;
    let first = (path.settle_s() / dt).round() as usize;
    let (mut lat2, mut latmax, mut yaw2, mut yawmax) = (0.0, 0.0f64, 0.0, 0.0f64);
    let (mut lat_m, mut lat_p, mut w_a, mut w_m) = (0.0, 0.0, 0.0, 0.0);
    let mut n = 0usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        // The asked twist ramps up from rest over the first half second.
        let ramp = (t / 0.5).min(1.0);
        let (v, w) = path.at(t);
        let (v, w) = (v * ramp, w * ramp);
        let cmd = slip.track_speeds(v, w);
        holder.step(&TrackCommand {
            left_mps: cmd.left,
            right_mps: cmd.right,
        })?;
        if k >= first {
            let s = holder.plant.sense();
            let (vm, wm) = (s.chassis.v, s.chassis.w);
            let predicted = slip.lateral_speed(vm, wm);
            let e_lat = predicted - s.chassis_v_lateral_mps;
            // Against the yaw rate the step's track speeds were made for.
            let e_yaw = wm - w;
            lat2 += e_lat * e_lat;
            yaw2 += e_yaw * e_yaw;
            latmax = latmax.max(e_lat.abs());
            yawmax = yawmax.max(e_yaw.abs());
            lat_m += s.chassis_v_lateral_mps;
            lat_p += predicted;
            w_a += w;
            w_m += wm;
            n += 1;
        }
    }
    let nf = n.max(1) as f64;
    Ok(SlipCheck {
        lateral_rms_mps: (lat2 / nf).sqrt(),
        lateral_max_mps: latmax,
        yaw_rms_radps: (yaw2 / nf).sqrt(),
        yaw_max_radps: yawmax,
        lateral_mean_mps: lat_m / nf,
        lateral_mean_predicted_mps: lat_p / nf,
        yaw_mean_asked_radps: w_a / nf,
        yaw_mean_radps: w_m / nf,
    })
}

/// The out-of-sample paths: within the robot's rated speed, outside the fitted grid
/// (0.3–1.0 m/s × R 0.6–4 m steady circles).
pub fn out_of_sample_paths() -> [Path; 3] {
    [
        Path::Circle {
            speed_mps: 0.5,
            radius_m: 0.5,
        },
        Path::Circle {
            speed_mps: 0.88,
            radius_m: 8.0,
        },
        Path::FigureEight {
            speed_mps: 0.75,
            radius_m: 1.2,
            reverse_s: 0.5,
        },
    ]
}

/// Everything `firetwin track-theory` writes.
#[derive(Debug, Clone, Serialize)]
pub struct TheoryReport {
    pub scenario: String,
    pub chassis: Chassis,
    /// μ W L / 4 (N·m): Wong's moment of turning resistance, uniform pressure.
    pub wong_moment_nm: f64,
    /// The stations' moment when every one slides purely sideways at full friction about the
    /// centre of mass (N·m), by the plant's friction law.
    pub stations_pure_lateral_moment_nm: f64,
    /// The same for the uniform strips (N·m): the quadrature of μ W L / 4.
    pub strips_pure_lateral_moment_nm: f64,
    pub thrust: Vec<ThrustRow>,
    pub radius: Vec<RadiusRow>,
    pub speed: Vec<SpeedRow>,
    /// The slope of Wong's turning-centre shift s₀ = L a_y / (2 μ g) (m per m/s²).
    pub wong_shift_per_accel: f64,
    /// The slip model's own slope of x_ICR against |a_y| at a_y → 0 (left turn).
    pub slip_model_shift_per_accel: Option<f64>,
    /// Rollover limit g (B/2) / h (m/s²).
    pub rollover_accel_mps2: f64,
    pub slip_checks: Vec<(Path, SlipCheck)>,
}

/// The theory's uniform strips for the robot's L, B, W, μ (quasi-static: no mass).
pub fn strips(c: &Chassis) -> Contact {
    Contact::strips(c.length_m, c.tread_m, c.weight_n, c.mu, 0.0)
}

/// Runs everything: about 20 steady circles and the three out-of-sample paths on the Rapier
/// plant (≈ 100 s simulated).
pub fn run(
    scenario: &str,
    model: &RobotModel,
    config: &PlantConfig,
    q_carry: &Vector4<f64>,
    slip: Option<&SlipModel>,
) -> Result<TheoryReport, SimError> {
    let config = PlantConfig {
        obstacles: Vec::new(),
        ..config.clone()
    };
    let (chassis, contact, law) = plant_contact(model, &config, q_carry)?;
    let stations = Contact {
        mass_kg: 0.0,
        ..contact.clone()
    };
    let theory = strips(&chassis);
    let coulomb = Friction::Coulomb { eps_mps: 1e-7 };
    let model_law = Friction::Model(law);
    let b = chassis.tread_m;
    let wong = chassis.mu * chassis.weight_n * chassis.length_m / 4.0;
    let plant = |belts| plant_turn(model, &config, q_carry, &chassis.com_m, belts).map(|t| t.0);

    let mut thrust = Vec::new();
    for ratio in [-1.0, 0.0, 0.5] {
        thrust.push(ThrustRow {
            ratio,
            theory: solve_steady(&theory, &coulomb, belts_for_ratio(1.0, ratio), b),
            stations_coulomb: solve_steady(&stations, &coulomb, belts_for_ratio(1.0, ratio), b),
            force_model: solve_steady(
                &contact,
                &model_law,
                belts_for_ratio(LOW_SPEED_MPS, ratio),
                b,
            ),
            plant: plant(belts_for_ratio(LOW_SPEED_MPS, ratio))?,
        });
    }
    let mut radius = Vec::new();
    for ratio in RATIOS {
        let (r_kin, w_kin) = kinematic(ratio, LOW_SPEED_MPS, b);
        let belts = belts_for_ratio(LOW_SPEED_MPS, ratio);
        let plant_row = match thrust.iter().find(|t| t.ratio == ratio) {
            Some(t) => t.plant,
            None => plant(belts)?,
        };
        radius.push(RadiusRow {
            ratio,
            kinematic_radius_m: r_kin,
            kinematic_w_radps: w_kin,
            coulomb: solve_steady(&theory, &coulomb, belts, b),
            janosi_hanamoto: SHEAR_MODULI_M
                .iter()
                .map(|&k| solve_steady(&theory, &Friction::JanosiHanamoto { k_m: k }, belts, b))
                .collect(),
            stations_coulomb: solve_steady(&stations, &coulomb, belts, b),
            force_model: solve_steady(&contact, &model_law, belts, b),
            plant: plant_row,
        });
    }
    let heavy_strips = Contact {
        mass_kg: chassis.mass_kg,
        ..theory.clone()
    };
    let mut speed = Vec::new();
    for outer in SPEEDS_MPS {
        let belts = belts_for_ratio(outer, SPEED_RATIO);
        let (turn, measured) = plant_turn(model, &config, q_carry, &chassis.com_m, belts)?;
        let mut loaded = contact.clone();
        for (side, points) in loaded.points.iter_mut().enumerate() {
            for (p, &n) in points.iter_mut().zip(&measured.loads_n[side]) {
                p.2 = n;
            }
        }
        speed.push(SpeedRow {
            outer_mps: outer,
            strips: solve_steady(&heavy_strips, &coulomb, belts, b),
            force_model: solve_steady(&contact, &model_law, belts, b),
            force_model_plant_loads: solve_steady(&loaded, &model_law, belts, b),
            plant: turn,
        });
    }
    let slip_checks = match slip {
        Some(s) => out_of_sample_paths()
            .iter()
            .map(|p| check_slip(model, &config, q_carry, s, p).map(|c| (*p, c)))
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    Ok(TheoryReport {
        scenario: scenario.to_string(),
        wong_moment_nm: wong,
        stations_pure_lateral_moment_nm: contact.pure_lateral_moment(&model_law, 0.0),
        strips_pure_lateral_moment_nm: theory.pure_lateral_moment(&coulomb, 0.0),
        thrust,
        radius,
        speed,
        wong_shift_per_accel: chassis.length_m / (2.0 * chassis.mu * chassis.g),
        slip_model_shift_per_accel: slip.map(|s| s.x_icr_m[1] + s.x_icr_m[2]),
        rollover_accel_mps2: chassis.g * chassis.tread_m / 2.0 / chassis.com_m[2],
        slip_checks,
        chassis,
    })
}

/// Relative difference a/b − 1 (%).
fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

/// x_ICR per unit lateral acceleration of the row at `outer` (m per m/s²).
fn slope(t: &SteadyTurn) -> f64 {
    t.x_icr_m() / t.lateral_accel_mps2()
}

impl TheoryReport {
    /// The outer belt speed of the at-speed row the ICR slopes are read at: the fastest row
    /// whose lateral acceleration stays below a quarter of μ g (the linear range).
    pub fn slope_row(&self) -> Option<&SpeedRow> {
        let limit = 0.25 * self.chassis.mu * self.chassis.g;
        self.speed
            .iter()
            .rev()
            .find(|r| r.plant.lateral_accel_mps2() < limit)
    }

    /// Largest |R_a/R_b − 1| over the radius table's rows with ρ in `ratios` (%).
    pub fn radius_gap(
        &self,
        ratios: impl Fn(f64) -> bool,
        a: impl Fn(&RadiusRow) -> Option<SteadyTurn>,
        b: impl Fn(&RadiusRow) -> Option<SteadyTurn>,
    ) -> Option<f64> {
        let mut worst: Option<f64> = None;
        for r in self
            .radius
            .iter()
            .filter(|r| ratios(r.ratio) && r.ratio > -1.0)
        {
            let (x, y) = (a(r)?, b(r)?);
            let d = pct(x.radius_m(), y.radius_m()).abs();
            worst = Some(worst.map_or(d, |w: f64| w.max(d)));
        }
        worst
    }

    /// Largest |a_y| difference between the plant and the force model on the plant's own
    /// loads, over the at-speed rows up to the plant's peak lateral acceleration (m/s²).
    pub fn load_transfer_gap(&self) -> Option<f64> {
        let peak = self
            .speed
            .iter()
            .map(|r| r.plant.lateral_accel_mps2())
            .fold(0.0, f64::max);
        let mut worst: Option<f64> = None;
        for r in &self.speed {
            let d = (r.force_model_plant_loads?.lateral_accel_mps2()
                - r.plant.lateral_accel_mps2())
            .abs();
            worst = Some(worst.map_or(d, |w: f64| w.max(d)));
            if r.plant.lateral_accel_mps2() >= peak {
                break;
            }
        }
        worst
    }

    fn findings(&self, w: &mut String) {
        let c = &self.chassis;
        let wong_f = self.wong_moment_nm / c.tread_m;
        let _ = writeln!(w, "\n## What the comparison says\n");
        if let Some(row) = self.thrust.first() {
            if let (Some(strips), Some(stations), Some(model)) =
                (row.theory, row.stations_coulomb, row.force_model)
            {
                let ratio = strips.thrust_n[1] / wong_f;
                let _ = writeln!(
                    w,
                    "- **Wong's closed form against the Coulomb strips (pivot turn):** the \
                     strips' thrust differs from Wong's μWL/(4B) by {:+.1} %: an effective coefficient \
                     of lateral resistance μ_t = {:.3} for μ = {}. Wong's closed form adds the \
                     full lateral resistance μ·p to the longitudinal thrust at every point, more \
                     than Coulomb's μ·p for the resultant; with friction opposite the local \
                     sliding velocity part of μ·p acts along the track, so the lateral part is \
                     smaller. The strips are right for isotropic Coulomb friction; Wong's book \
                     takes μ_t from measurements, below μ, for the same reason.",
                    pct(strips.thrust_n[1], wong_f),
                    c.mu * ratio,
                    c.mu
                );
                let _ = writeln!(
                    w,
                    "- **Strips against stations:** the same Coulomb balance on the plant's {} \
                     stations per track and rest loads gives {:+.1} % thrust (their mean lever \
                     arm is {:+.1} % of L/4) and the pivot turn's yaw rate {:+.1} %. The force \
                     model puts the pressure under the road wheels, as a track on firm ground \
                     carries it; uniform pressure is the theory's idealisation. Not an error of \
                     either: the two assumptions differ.",
                    c.stations_per_track,
                    pct(stations.thrust_n[1], strips.thrust_n[1]),
                    pct(c.station_mean_lever_m, c.length_m / 4.0),
                    self.radius
                        .first()
                        .and_then(|r| Some(pct(r.stations_coulomb?.w_radps, r.coulomb?.w_radps)))
                        .unwrap_or(f64::NAN)
                );
                let eta = |f: &dyn Fn(&RadiusRow) -> Option<SteadyTurn>| {
                    let etas: Vec<f64> = self
                        .radius
                        .iter()
                        .filter(|r| r.ratio <= 0.5)
                        .filter_map(|r| {
                            let t = f(r)?;
                            Some(t.w_radps * c.tread_m / (t.belt_mps[1] - t.belt_mps[0]))
                        })
                        .collect();
                    let lo = etas.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = etas.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    if etas.is_empty() {
                        "—".to_string()
                    } else if hi - lo < 5e-4 {
                        format!("{lo:.3}")
                    } else {
                        format!("{lo:.3}–{hi:.3}")
                    }
                };
                let _ = writeln!(
                    w,
                    "- **Constant track ICRs in the Coulomb limit:** at low speed the yaw rate \
                     is w = η (b_o − b_i)/B with one steering efficiency η for every ratio \
                     ρ ≤ 0.5: {} (Coulomb strips), {} (Coulomb stations), {} (force model), {} \
                     (Rapier). Under Coulomb friction the ground's forces depend only on \
                     where the three ICRs are (they set the sliding direction at every point; \
                     the sliding speed does not count), so the three balances of a \
                     quasi-static turn fix the ICRs whatever the belt speeds: Martínez et \
                     al.'s constant-ICR model is exact in this limit. What the identified slip model adds on its basis (the yaw rate and \
                     the lateral acceleration) comes from v_ε in gentle turns and from the \
                     centrifugal force at speed.",
                    eta(&|r| r.coulomb),
                    eta(&|r| r.stations_coulomb),
                    eta(&|r| r.force_model),
                    eta(&|r| Some(r.plant))
                );
                let _ = writeln!(
                    w,
                    "- **Force model against Coulomb on its stations:** thrust {:+.2} %; turning \
                     radius within {} % for ρ ≤ 0.5, but {} % at ρ ≥ 0.75. In those gentle turns \
                     the stations slide slower than v_ε = {:.1} mm/s and the regularised law is \
                     viscous: less force for the slip, a wider circle. The Janosi–Hanamoto \
                     strips move the radius the other way (up to {} % smaller than Coulomb's \
                     at K = {} mm), so there the force model is wrong for real ground, by its \
                     numerical regularisation (`SLIP_STABILITY_RATIO` in src/sim/tracks.rs), \
                     not by its friction law; at the mission's 0.88 m/s the slips are about \
                     twice as fast and the viscous range begins at twice the radius.",
                    pct(model.thrust_n[1], stations.thrust_n[1]),
                    opt(
                        self.radius_gap(|r| r <= 0.5, |r| r.force_model, |r| r.stations_coulomb),
                        1
                    ),
                    opt(
                        self.radius_gap(|r| r >= 0.75, |r| r.force_model, |r| r.stations_coulomb),
                        1
                    ),
                    1e3 * c.slip_epsilon_mps,
                    opt(
                        self.radius.last().and_then(|r| Some(-pct(
                            r.janosi_hanamoto.last()?.as_ref()?.radius_m(),
                            r.coulomb?.radius_m()
                        ))),
                        1
                    ),
                    1e3 * SHEAR_MODULI_M[SHEAR_MODULI_M.len() - 1]
                );
                let _ = writeln!(
                    w,
                    "- **Rapier plant against the force model:** thrust {:+.2} %, turning radius \
                     within {} % over every ρ at {LOW_SPEED_MPS} m/s: the plant's steady turn \
                     is the force model's (the arm held, the spring stations' loads, the \
                     drives' servo add nothing measurable at low speed).",
                    pct(row.plant.thrust_n[1], model.thrust_n[1]),
                    opt(
                        self.radius_gap(|_| true, |r| Some(r.plant), |r| r.force_model),
                        1
                    ),
                );
            }
        }
        if let Some(row) = self.slope_row() {
            if let (Some(strips), Some(model)) = (row.strips, row.force_model) {
                let _ = writeln!(
                    w,
                    "- **The turning centre's shift** (outer belt {} m/s, a_y {:.2} m/s²): x_ICR \
                     per m/s² is {:.4} (Wong), {:.4} (Coulomb strips), {:.4} (force model), \
                     {:.4} (Rapier) and {} (the identified slip model). The strips' \
                     combined slip leaves less lateral friction than Wong's full μ·p, so the \
                     centre moves further for the same centripetal force; the stations' \
                     discrete lever arms add to it. The Rapier plant's lateral acceleration at \
                     the same belt speeds exceeds the force model's as the speed rises: the \
                     centrifugal moment moves load onto the outer track's stations, and the \
                     force model keeps the rest loads. On the loads the plant's stations carry \
                     in each turn the force model gives the plant's lateral acceleration within \
                     {} m/s² up to the plant's peak.",
                    row.outer_mps,
                    row.plant.lateral_accel_mps2(),
                    self.wong_shift_per_accel,
                    slope(&strips),
                    slope(&model),
                    slope(&row.plant),
                    opt(self.slip_model_shift_per_accel, 4),
                    opt(self.load_transfer_gap(), 3)
                );
            }
        }
        let peak = |f: &dyn Fn(&SpeedRow) -> Option<f64>| {
            self.speed
                .iter()
                .filter_map(|r| f(r).map(|a| (a, r.outer_mps)))
                .fold(None, |m: Option<(f64, f64)>, x| match m {
                    Some(m) if m.0 >= x.0 => Some(m),
                    _ => Some(x),
                })
        };
        let mu_g = c.mu * c.g;
        let strips = peak(&|r| r.strips.map(|t| t.lateral_accel_mps2()));
        let model = peak(&|r| r.force_model.map(|t| t.lateral_accel_mps2()));
        let plant = peak(&|r| Some(r.plant.lateral_accel_mps2()));
        let f = |p: Option<(f64, f64)>| {
            p.map_or("—".to_string(), |(a, v)| {
                format!(
                    "{a:.2} m/s² ({:.0} % of μ g, outer belt {v} m/s)",
                    100.0 * a / mu_g
                )
            })
        };
        let _ = writeln!(
            w,
            "- **The sliding limit:** theory a_y ≤ μ g = {mu_g:.2} m/s² (all friction lateral). \
             Highest steady lateral acceleration: Coulomb strips {}, force model {}, Rapier \
             plant {}. Past its peak the plant drifts with the turning centre beyond the \
             tracks' ends (x_ICR > L/2) and falls away from the force model even on its own \
             loads, where this steady-state comparison stops; all of it far above the rated \
             1 m/s.",
            f(strips),
            f(model),
            f(plant)
        );
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.digits$}"))
}

impl TheoryReport {
    /// The Markdown page (`docs/track-theory.md`).
    pub fn to_markdown(&self, command: &str) -> String {
        let c = &self.chassis;
        let mut o = String::new();
        let w = &mut o;
        let _ = writeln!(
            w,
            "# The track model against skid-steer theory\n\n\
             Made by `{command}` from the robot of `{}`; do not edit by hand (the prose \
             around these tables is docs/track-model.md). Theory: Wong, *Theory of Ground \
             Vehicles*, the chapter on the steering of tracked vehicles; Janosi–Hanamoto for \
             the shear-displacement law.\n",
            self.scenario
        );
        let _ = writeln!(
            w,
            "## The robot's figures\n\n\
             | L, track contact length (URDF) | B, tread (gauge) | station span | W, weight (payload in) | μ | centre of mass (x, y, z) | v_ε |\n\
             |---|---|---|---|---|---|---|\n\
             | {:.3} m | {:.3} m | {:.3} m ({} stations per track) | {:.0} N ({:.1} kg) | {} | ({:.3}, {:.3}, {:.3}) m | {:.1} mm/s |\n",
            c.length_m,
            c.tread_m,
            c.station_span_m,
            c.stations_per_track,
            c.weight_n,
            c.mass_kg,
            c.mu,
            c.com_m[0],
            c.com_m[1],
            c.com_m[2],
            1e3 * c.slip_epsilon_mps
        );
        let _ = writeln!(
            w,
            "## Moment of turning resistance and sprocket thrusts\n\n\
             Wong, uniform pressure, low speed: M_r = μ W L / 4 = **{:.0} N·m**; the sprocket \
             thrusts of a steady turn F_o = R_tot/2 + μ W L/(4B), F_i = R_tot/2 − μ W L/(4B) \
             with R_tot = 0 (the force model has no rolling resistance): ±**{:.0} N**. \
             Assumes the lateral resistance μ·p is fully developed along both tracks whatever \
             the longitudinal slip, turning about the centre of mass.\n\n\
             The same assumption on the force model's own stations and rest loads (every \
             station sliding sideways at full friction, by `ContactLaw::friction`): \
             **{:.0} N·m** ({:+.1} % of μWL/4; the strips' quadrature gives {:.0} N·m). \
             The stations span {:.2} m of the {:.2} m track; their mean distance from the \
             track's middle is {:.3} m against the strip's L/4 = {:.3} m.\n",
            self.wong_moment_nm,
            self.wong_moment_nm / c.tread_m,
            self.stations_pure_lateral_moment_nm,
            100.0 * (self.stations_pure_lateral_moment_nm / self.wong_moment_nm - 1.0),
            self.strips_pure_lateral_moment_nm,
            c.station_span_m,
            c.length_m,
            c.station_mean_lever_m,
            c.length_m / 4.0
        );
        let _ = writeln!(
            w,
            "Steady turns at belt-speed ratio ρ = inner/outer, left turn (outer = right \
             track). *Coulomb strips*: uniform pressure, friction opposite the local sliding \
             velocity (μ·p, combined longitudinal and lateral slip), quasi-static. *Force \
             model*: the same balance on the plant's stations, rest loads and regularised law, \
             centripetal force included, outer belt {LOW_SPEED_MPS} m/s. *Rapier plant*: the \
             whole plant at the same belt commands, motor forces at the belts. M_r,eff = \
             (F_o − F_i)·B/2.\n\n\
             | ρ | F_o Wong | F_o Coulomb strips | F_o Coulomb stations | F_o force model | F_o Rapier | F_i Wong | F_i Coulomb strips | F_i Coulomb stations | F_i force model | F_i Rapier | M_r,eff Coulomb strips | M_r,eff Rapier |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        let wong_f = self.wong_moment_nm / c.tread_m;
        for r in &self.thrust {
            let eff = |t: &SteadyTurn| (t.thrust_n[1] - t.thrust_n[0]) * c.tread_m / 2.0;
            let _ = writeln!(
                w,
                "| {} | {:.0} | {} | {} | {} | {:.0} | {:.0} | {} | {} | {} | {:.0} | {} | {:.0} |",
                r.ratio,
                wong_f,
                opt(r.theory.map(|t| t.thrust_n[1]), 0),
                opt(r.stations_coulomb.map(|t| t.thrust_n[1]), 0),
                opt(r.force_model.map(|t| t.thrust_n[1]), 0),
                r.plant.thrust_n[1],
                -wong_f,
                opt(r.theory.map(|t| t.thrust_n[0]), 0),
                opt(r.stations_coulomb.map(|t| t.thrust_n[0]), 0),
                opt(r.force_model.map(|t| t.thrust_n[0]), 0),
                r.plant.thrust_n[0],
                opt(r.theory.as_ref().map(eff), 0),
                eff(&r.plant)
            );
        }
        let _ = writeln!(
            w,
            "\n## Turning radius and yaw rate against the track speed ratio\n\n\
             Outer belt {LOW_SPEED_MPS} m/s, left turns. R is the radius of the chassis \
             reference point's path (midway between the tracks) divided by B; w·B/b_o is the yaw rate over the kinematic \
             (1 − ρ)·b_o/B's scale. *Kinematic*: no slip. *Coulomb* and *J–H K*: the uniform \
             strips, quasi-static; J–H accumulates the shear displacement from where a track \
             element touches down (the front for a belt running backwards under the \
             chassis), stress μp(1 − e^(−j/K)) opposite the sliding velocity; K → 0 is the \
             Coulomb limit the force model implements.\n"
        );
        let mut head = String::from("| ρ | R/B kinematic | R/B Coulomb |");
        for k in SHEAR_MODULI_M {
            let _ = write!(head, " R/B J–H K {} mm |", 1e3 * k);
        }
        head.push_str(
            " R/B Coulomb stations | R/B force model | R/B Rapier | w·B/b_o kinematic | w·B/b_o Coulomb |",
        );
        for k in SHEAR_MODULI_M {
            let _ = write!(head, " w·B/b_o J–H K {} mm |", 1e3 * k);
        }
        head.push_str(" w·B/b_o Coulomb stations | w·B/b_o force model | w·B/b_o Rapier |");
        let cols = head.matches('|').count() - 1;
        let _ = writeln!(w, "{head}\n{}|", "|---".repeat(cols));
        let scale = |t: &SteadyTurn| t.belt_mps[1].max(1e-9);
        for r in &self.radius {
            let rb = |t: Option<&SteadyTurn>| opt(t.map(|t| t.radius_m() / c.tread_m), 3);
            let wb = |t: Option<&SteadyTurn>| opt(t.map(|t| t.w_radps * c.tread_m / scale(t)), 3);
            let mut line = format!(
                "| {} | {:.3} | {} |",
                r.ratio,
                r.kinematic_radius_m / c.tread_m,
                rb(r.coulomb.as_ref())
            );
            for j in &r.janosi_hanamoto {
                let _ = write!(line, " {} |", rb(j.as_ref()));
            }
            let _ = write!(
                line,
                " {} | {} | {} | {:.3} | {} |",
                rb(r.stations_coulomb.as_ref()),
                rb(r.force_model.as_ref()),
                rb(Some(&r.plant)),
                r.kinematic_w_radps * c.tread_m / LOW_SPEED_MPS,
                wb(r.coulomb.as_ref())
            );
            for j in &r.janosi_hanamoto {
                let _ = write!(line, " {} |", wb(j.as_ref()));
            }
            let _ = write!(
                line,
                " {} | {} | {} |",
                wb(r.stations_coulomb.as_ref()),
                wb(r.force_model.as_ref()),
                wb(Some(&r.plant))
            );
            let _ = writeln!(w, "{line}");
        }
        let _ = writeln!(
            w,
            "\n## At speed: the turning centre's shift and the sliding limit\n\n\
             Wong: the centripetal force comes from the part of the tracks ahead of the \
             turning centre sliding the other way from the part behind it, so the centre \
             moves ahead of the centre of mass by s₀ = L·a_y/(2 μ g) (uniform pressure, \
             lateral resistance fully developed): **{:.4} m per m/s²**; the slip model's \
             identified slope (x_ICR on |a_y| and a_y at a_y → 0) is **{}**. The tracks slide \
             out when s₀ reaches L/2: a_y = μ g = **{:.2} m/s²**; rolling over would need \
             g·(B/2)/h = {:.2} m/s² (h the centre of mass's height), so the robot slides \
             first. Belt ratio ρ = {SPEED_RATIO}, rising speed; x_ICR from the centre of \
             mass.\n\n\
             | outer belt (m/s) | a_y Coulomb strips | a_y force model | a_y force model, Rapier's loads | a_y Rapier | x_ICR Wong at the Rapier a_y | x_ICR Coulomb strips | x_ICR force model | x_ICR Rapier | R Coulomb strips (m) | R force model (m) | R Rapier (m) |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|",
            self.wong_shift_per_accel,
            opt(self.slip_model_shift_per_accel, 4),
            c.mu * c.g,
            self.rollover_accel_mps2
        );
        for r in &self.speed {
            let p = &r.plant;
            let _ = writeln!(
                w,
                "| {} | {} | {} | {} | {:.2} | {:.3} | {} | {} | {:.3} | {} | {} | {:.2} |",
                r.outer_mps,
                opt(r.strips.map(|t| t.lateral_accel_mps2()), 2),
                opt(r.force_model.map(|t| t.lateral_accel_mps2()), 2),
                opt(r.force_model_plant_loads.map(|t| t.lateral_accel_mps2()), 2),
                p.lateral_accel_mps2(),
                self.wong_shift_per_accel * p.lateral_accel_mps2(),
                opt(r.strips.map(|t| t.x_icr_m()), 3),
                opt(r.force_model.map(|t| t.x_icr_m()), 3),
                p.x_icr_m(),
                opt(r.strips.map(|t| t.radius_m()), 2),
                opt(r.force_model.map(|t| t.radius_m()), 2),
                p.radius_m()
            );
        }
        self.findings(w);
        if !self.slip_checks.is_empty() {
            let _ = writeln!(
                w,
                "\n## The slip model outside its grid\n\n\
                 The slip model was fitted on steady circles at 0.3–1.0 m/s and R 0.6–4 m. \
                 Here the Rapier plant is driven open loop with the model's own track speeds \
                 for the asked (v, w), arm held in the carry pose; the sideways-speed error is \
                 the model's prediction from the measured (v, w) minus the measured sideways \
                 speed, the yaw-rate error the measured yaw rate minus the one asked. Circles: \
                 the last {CIRCLE_AVERAGE_S} s after {CIRCLE_SETTLE_S} s; the figure-eight: \
                 everything after its first {EIGHT_SETTLE_S} s, the reversal included.\n\n\
                 | path | v_y error rms (mm/s) | v_y error max (mm/s) | v_y measured / predicted (mm/s) | w error rms (rad/s) | w error max (rad/s) | w asked / measured (rad/s) |\n\
                 |---|---|---|---|---|---|---|"
            );
            for (p, s) in &self.slip_checks {
                let _ = writeln!(
                    w,
                    "| {} | {:.1} | {:.1} | {:.1} / {:.1} | {:.4} | {:.4} | {:.4} / {:.4} |",
                    p.label(),
                    1e3 * s.lateral_rms_mps,
                    1e3 * s.lateral_max_mps,
                    1e3 * s.lateral_mean_mps,
                    1e3 * s.lateral_mean_predicted_mps,
                    s.yaw_rms_radps,
                    s.yaw_max_radps,
                    s.yaw_mean_asked_radps,
                    s.yaw_mean_radps
                );
            }
        }
        o
    }
}
