//! Identification of the chassis' slip model ([`crate::control::SlipModel`]) from steady
//! circles driven on this plant: the procedure behind `firetwin identify-slip`.
//!
//! Each circle starts from rest with the arm held in the given pose (gravity compensation
//! plus a stiff PD on the joints), drives constant belt speeds for [`SETTLE_S`] and then
//! averages the measured forward speed, sideways speed, yaw rate and belt speeds over
//! [`AVERAGE_S`]. The ICRs of each circle follow from the kinematics in
//! [`crate::control::slip`] (x_v = −v_y / w, y = (v − v_belt) / w); each ICR coordinate is then
//! fitted by least squares on the model's basis. The grid spans the chassis speeds and turn
//! radii the missions use, turning both ways.

use nalgebra::{DMatrix, DVector, Vector4};
use serde::Serialize;

use super::config::PlantConfig;
use super::error::SimError;
use super::plant::{ArmCommand, InitialState, Plant, TrackCommand};
use super::slip_record::{IdentifiedOn, IdentifiedRange, RangeCheck};
use crate::control::slip::{basis, SlipModel, BASIS_LEN};
use crate::robot::{ArmDynamics, RobotModel};

/// Chassis speeds of the grid (m/s): from a creep to beyond the paper's 0.88 m/s.
pub const SPEEDS_MPS: [f64; 4] = [0.3, 0.6, 0.88, 1.0];
/// Turn radii of the grid (m), each driven to the left and to the right: from inside the
/// corners of trajectory II (0.86 m for 20A) to gentle curves.
pub const RADII_M: [f64; 5] = [0.6, 0.86, 1.2, 2.0, 4.0];
/// Time to reach the steady circle (s): the drives' ramp and the chassis' slip transient.
pub const SETTLE_S: f64 = 3.0;
/// Averaging window on the steady circle (s).
pub const AVERAGE_S: f64 = 1.0;
/// The skid factor the belt commands of the grid are made with: only where the circles lie,
/// not a result (the ICRs come from what the chassis actually does).
const GRID_SKID_FACTOR: f64 = 1.6;

/// One steady circle: what was commanded and what the chassis did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Circle {
    pub command_speed_mps: f64,
    pub command_radius_m: f64,
    pub v_mps: f64,
    pub v_lateral_mps: f64,
    pub w_radps: f64,
    pub belt_left_mps: f64,
    pub belt_right_mps: f64,
    pub x_icr_m: f64,
    pub y_left_m: f64,
    pub y_right_m: f64,
}

/// The fitted model with its data and residuals.
#[derive(Debug, Clone, Serialize)]
pub struct Identification {
    pub model: SlipModel,
    pub circles: Vec<Circle>,
    /// RMS and largest residual of the predicted sideways speed over the circles (m/s).
    pub lateral_rms_mps: f64,
    pub lateral_max_mps: f64,
    /// RMS and largest residual of the predicted belt speeds (m/s).
    pub belt_rms_mps: f64,
    pub belt_max_mps: f64,
}

/// What the plant did on a steady circle at constant belt commands, averaged over
/// [`AVERAGE_S`] after [`SETTLE_S`].
#[derive(Debug, Clone, PartialEq)]
pub struct Steady {
    /// Forward speed, sideways speed (+ left) of the chassis reference point and yaw rate.
    pub v_mps: f64,
    pub v_lateral_mps: f64,
    pub w_radps: f64,
    /// Belt speeds `[left, right]` (m/s).
    pub belt_mps: [f64; 2],
    /// Motor forces at the belts `[left, right]` (N): the sprocket thrusts.
    pub force_n: [f64; 2],
    /// Normal load on each station at the end, `[left, right]` in layout order (N).
    pub loads_n: [Vec<f64>; 2],
}

/// The plant at rest at the origin with the arm at `q_hold`, and the arm's holding torque
/// (gravity compensation plus a stiff PD on the joints) for the plant's state.
pub struct Holder {
    pub plant: Plant,
    q_hold: Vector4<f64>,
    dynamics: ArmDynamics,
}

impl Holder {
    pub fn new(
        model: &RobotModel,
        config: &PlantConfig,
        q_hold: &Vector4<f64>,
    ) -> Result<Self, SimError> {
        let initial = InitialState {
            q_rad: [q_hold[0], q_hold[1], q_hold[2], q_hold[3]],
            ..InitialState::default()
        };
        let mut dynamics = ArmDynamics::new(model, config.payload_kg);
        dynamics.gravity = config.gravity_mps2;
        Ok(Self {
            plant: Plant::new(model, config, &initial)?,
            q_hold: *q_hold,
            dynamics,
        })
    }

    /// One control period with the tracks at `tracks`, the arm held.
    pub fn step(&mut self, tracks: &TrackCommand) -> Result<super::StepReport, SimError> {
        let kp = Vector4::new(4e3, 8e3, 8e3, 200.0);
        let kd = Vector4::new(400.0, 800.0, 800.0, 5.0);
        let s = self.plant.sense();
        let tau = self.dynamics.gravity_torque(&s.q) + kp.component_mul(&(self.q_hold - s.q))
            - kd.component_mul(&s.qd);
        self.plant.step(&ArmCommand { tau }, tracks)
    }
}

/// Drives the belts at constant commands `[left, right]` from rest with the arm held at
/// `q_hold` and measures the steady circle.
pub fn steady(
    model: &RobotModel,
    config: &PlantConfig,
    q_hold: &Vector4<f64>,
    belts_mps: [f64; 2],
) -> Result<Steady, SimError> {
    let mut holder = Holder::new(model, config, q_hold)?;
    let tracks = TrackCommand {
        left_mps: belts_mps[0],
        right_mps: belts_mps[1],
    };
    let dt = config.control_period_s;
    let settle = (SETTLE_S / dt).round() as usize;
    let average = (AVERAGE_S / dt).round() as usize;
    let mut sum = [0.0; 7];
    for k in 0..settle + average {
        let report = holder.step(&tracks)?;
        if k >= settle {
            let s = holder.plant.sense();
            let c = &s.chassis;
            for (acc, v) in sum.iter_mut().zip([
                c.v,
                s.chassis_v_lateral_mps,
                c.w,
                s.track_speeds_mps[0],
                s.track_speeds_mps[1],
                report.track_force_n[0],
                report.track_force_n[1],
            ]) {
                *acc += v;
            }
        }
    }
    let [v, vy, w, bl, br, fl, fr] = sum.map(|x| x / average as f64);
    let mut loads_n: [Vec<f64>; 2] = Default::default();
    for st in holder.plant.track_stations() {
        loads_n[st.side].push(st.ground_force_n.z);
    }
    Ok(Steady {
        v_mps: v,
        v_lateral_mps: vy,
        w_radps: w,
        belt_mps: [bl, br],
        force_n: [fl, fr],
        loads_n,
    })
}

/// Drives one steady circle and measures it: constant belt speeds for a circle of `radius`
/// (+ left) at `speed` made with the grid's skid factor, the arm held at `q_hold`.
pub fn circle(
    model: &RobotModel,
    config: &PlantConfig,
    q_hold: &Vector4<f64>,
    speed: f64,
    radius: f64,
) -> Result<Circle, SimError> {
    let gauge = model.chassis.track_gauge;
    let w = speed / radius;
    let belts = [
        speed - 0.5 * w * GRID_SKID_FACTOR * gauge,
        speed + 0.5 * w * GRID_SKID_FACTOR * gauge,
    ];
    let m = steady(model, config, q_hold, belts)?;
    let (v, vy, w) = (m.v_mps, m.v_lateral_mps, m.w_radps);
    let [bl, br] = m.belt_mps;
    Ok(Circle {
        command_speed_mps: speed,
        command_radius_m: radius,
        v_mps: v,
        v_lateral_mps: vy,
        w_radps: w,
        belt_left_mps: bl,
        belt_right_mps: br,
        x_icr_m: -vy / w,
        y_left_m: (v - bl) / w,
        y_right_m: (v - br) / w,
    })
}

/// Least squares of `target` on the basis at each circle's (v, w).
fn fit(circles: &[Circle], target: impl Fn(&Circle) -> f64) -> [f64; BASIS_LEN] {
    let a = DMatrix::from_fn(circles.len(), BASIS_LEN, |i, j| {
        basis(circles[i].v_mps, circles[i].w_radps)[j]
    });
    let b = DVector::from_iterator(circles.len(), circles.iter().map(target));
    let solution = a
        .svd(true, true)
        .solve(&b, 1e-12)
        .expect("the SVD was computed with U and V");
    std::array::from_fn(|j| solution[j])
}

/// Runs the grid with the arm held at `q_hold` (paper coordinates) carrying `payload_kg` at the
/// nozzle, and fits the model. `config`'s obstacles are ignored (the circles need open ground).
pub fn identify_slip(
    model: &RobotModel,
    config: &PlantConfig,
    q_hold: &Vector4<f64>,
) -> Result<Identification, SimError> {
    let config = PlantConfig {
        obstacles: Vec::new(),
        ..config.clone()
    };
    let mut circles = Vec::new();
    for &speed in &SPEEDS_MPS {
        for &radius in &RADII_M {
            for sign in [1.0, -1.0] {
                circles.push(circle(model, &config, q_hold, speed, sign * radius)?);
            }
        }
    }
    let slip = SlipModel {
        x_icr_m: fit(&circles, |c| c.x_icr_m),
        y_left_m: fit(&circles, |c| c.y_left_m),
        y_right_m: fit(&circles, |c| c.y_right_m),
    };
    let rms = |e: &[f64]| (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    let max = |e: &[f64]| e.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let lateral: Vec<f64> = circles
        .iter()
        .map(|c| slip.lateral_speed(c.v_mps, c.w_radps) - c.v_lateral_mps)
        .collect();
    let belts: Vec<f64> = circles
        .iter()
        .flat_map(|c| {
            let t = slip.track_speeds(c.v_mps, c.w_radps);
            [t.left - c.belt_left_mps, t.right - c.belt_right_mps]
        })
        .collect();
    Ok(Identification {
        model: slip,
        lateral_rms_mps: rms(&lateral),
        lateral_max_mps: max(&lateral),
        belt_rms_mps: rms(&belts),
        belt_max_mps: max(&belts),
        circles,
    })
}

/// The check circles at each end of the range: (speed m/s, radius m), each driven both ways.
/// The tightest, fastest circle of the grid (the largest lateral acceleration, where the
/// friction limit shows) and a gentle one.
pub const RANGE_CHECK_CIRCLES: [(f64, f64); 2] = [(1.0, 0.6), (0.6, 2.0)];

/// The default friction range: the dry-ground band of [`PlantConfig::ground_friction`]'s
/// documentation (rubber pads on concrete or asphalt, 0.6..0.8) around the scenario's value.
pub const FRICTION_HALF_RANGE: f64 = 0.1;

/// Drives [`RANGE_CHECK_CIRCLES`] at each end of `range` (the friction at the two ends with
/// the scenario's payload, then the payload at its two ends with the scenario's friction)
/// and measures how well `slip` predicts them.
pub fn check_range(
    model: &RobotModel,
    config: &PlantConfig,
    q_hold: &Vector4<f64>,
    slip: &SlipModel,
    ground_friction: [f64; 2],
    payload_kg: [f64; 2],
) -> Result<IdentifiedRange, SimError> {
    let mut ends = Vec::new();
    for mu in ground_friction {
        ends.push((mu, config.payload_kg));
    }
    for p in payload_kg {
        ends.push((config.ground_friction, p));
    }
    let mut checks = Vec::new();
    for (mu, payload) in ends {
        let config = PlantConfig {
            obstacles: Vec::new(),
            ground_friction: mu,
            payload_kg: payload,
            ..config.clone()
        };
        let (mut lateral, mut belt) = (0.0f64, 0.0f64);
        let mut n = 0;
        for &(speed, radius) in &RANGE_CHECK_CIRCLES {
            for sign in [1.0, -1.0] {
                let c = circle(model, &config, q_hold, speed, sign * radius)?;
                lateral =
                    lateral.max((slip.lateral_speed(c.v_mps, c.w_radps) - c.v_lateral_mps).abs());
                let t = slip.track_speeds(c.v_mps, c.w_radps);
                belt = belt
                    .max((t.left - c.belt_left_mps).abs())
                    .max((t.right - c.belt_right_mps).abs());
                n += 1;
            }
        }
        checks.push(RangeCheck {
            ground_friction: mu,
            payload_kg: payload,
            circles: n,
            lateral_max_mps: lateral,
            belt_max_mps: belt,
        });
    }
    Ok(IdentifiedRange {
        ground_friction,
        payload_kg,
        checks,
    })
}

/// The file `firetwin identify-slip` writes: the model, how it was made, its residuals and the
/// circles it was fitted on. Scenarios name it as `robot.slip_model`.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlipFile {
    /// How the file was made (the command line), for whoever reruns it.
    pub made_by: String,
    /// The basis each coefficient list multiplies, in order.
    pub basis: Vec<String>,
    pub model: SlipModel,
    pub fit: FitSummary,
    /// The robot, plant and range the model was identified on (none in files made before
    /// firetwin recorded them: those warn when used).
    #[serde(default)]
    pub identified_on: Option<IdentifiedOn>,
    #[serde(default)]
    pub circles: Vec<Circle>,
}

/// The residuals of the fit (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSummary {
    pub lateral_rms_mps: f64,
    pub lateral_max_mps: f64,
    pub belt_rms_mps: f64,
    pub belt_max_mps: f64,
}

impl SlipFile {
    pub fn new(made_by: &str, id: &Identification, identified_on: IdentifiedOn) -> Self {
        Self {
            made_by: made_by.to_string(),
            basis: crate::control::slip::BASIS_NAMES
                .iter()
                .map(|s| s.to_string())
                .collect(),
            model: id.model,
            fit: FitSummary {
                lateral_rms_mps: id.lateral_rms_mps,
                lateral_max_mps: id.lateral_max_mps,
                belt_rms_mps: id.belt_rms_mps,
                belt_max_mps: id.belt_max_mps,
            },
            identified_on: Some(identified_on),
            circles: id.circles.clone(),
        }
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the slip file serializes")
    }

    /// Reads a slip file and checks its model; the error says what is wrong.
    pub fn parse(text: &str) -> Result<crate::control::SlipModel, String> {
        let file: SlipFile = toml::from_str(text).map_err(|e| e.to_string())?;
        if file.basis != crate::control::slip::BASIS_NAMES {
            return Err(format!(
                "basis {:?} is not this version's {:?}: rerun `firetwin identify-slip`",
                file.basis,
                crate::control::slip::BASIS_NAMES
            ));
        }
        file.model.validate("model").map_err(|e| e.to_string())?;
        Ok(file.model)
    }
}
