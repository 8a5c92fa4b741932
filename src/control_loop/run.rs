//! The control loop of a Stage-I-like run: plan → controllers → plant, one control period at
//! a time, with a log of everything the metrics need. It drives any [`Plant`].

use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::error::LoopError;
use super::metrics::{ControlMetrics, SettleBand};
use super::plant::{Actuation, Plant, Sensed};
use crate::control::{
    ArmSmc, ArmSmcGains, ChassisSmc, ChassisSmcGains, ChassisState, SideslipFeedForward, SlipModel,
    TrackSpeeds, TwistLoop, TwistLoopGains,
};
use crate::plan::{ArmPhase, ArmSample, AttackPlan, ChassisMotion, ChassisReference, Stage1Plan};
use crate::robot::{ArmDynamics, RobotModel};

/// Settings of the control loop, on either plant. The mission fills it from the scenario: the
/// gains from `[arm.smc]` and `[chassis.smc]` (or `[chassis.physics_smc]`), the slip model,
/// the twist loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoopConfig {
    /// Control period; the command is held over it (default 1 ms, the plant's control rate).
    pub control_period_s: f64,
    pub arm_smc: ArmSmcGains,
    pub chassis_smc: ChassisSmcGains,
    pub settle_band: SettleBand,
    /// Payload at the nozzle, in both the plant and the controller's model (kg).
    pub payload_kg: f64,
    /// Gravitational acceleration, in both the plant and the controller's model (m/s²).
    pub gravity_mps2: f64,
    /// The chassis' slip model (track speeds for a twist, sideslip); `None`: a chassis that
    /// does not slip (Eq. 9), whose tracks sit at the URDF's gauge.
    pub slip: Option<SlipModel>,
    /// The inner loop from the SMC's accelerations to track speeds (see [`TwistLoop`]).
    pub twist_loop: TwistLoopGains,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            control_period_s: 0.001,
            arm_smc: ArmSmcGains::default(),
            chassis_smc: ChassisSmcGains::default(),
            settle_band: SettleBand::default(),
            payload_kg: 0.0,
            gravity_mps2: crate::robot::GRAVITY,
            slip: None,
            twist_loop: TwistLoopGains::default(),
        }
    }
}

impl LoopConfig {
    /// Field names are relative to the loop's settings (`control_period_s`, `chassis_smc.…`);
    /// the caller says where they sit in its input.
    pub fn validate(&self) -> Result<(), LoopError> {
        if !(self.control_period_s > 0.0 && self.control_period_s <= 0.1) {
            return Err(LoopError::Invalid {
                field: "control_period_s".into(),
                value: self.control_period_s,
                expected: "a period in (0, 0.1] s",
            });
        }
        if !(self.payload_kg >= 0.0 && self.payload_kg.is_finite()) {
            return Err(LoopError::Invalid {
                field: "payload_kg".into(),
                value: self.payload_kg,
                expected: "a finite mass ≥ 0 kg",
            });
        }
        if !(self.gravity_mps2 >= 0.0 && self.gravity_mps2.is_finite()) {
            return Err(LoopError::Invalid {
                field: "gravity_mps2".into(),
                value: self.gravity_mps2,
                expected: "a finite acceleration ≥ 0 m/s²",
            });
        }
        self.arm_smc
            .validate()
            .map_err(|e| e.in_section("arm_smc"))?;
        self.chassis_smc
            .validate()
            .map_err(|e| e.in_section("chassis_smc"))?;
        self.twist_loop
            .validate()
            .map_err(|e| e.in_section("twist_loop"))?;
        if let Some(slip) = &self.slip {
            slip.validate("slip")?;
        }
        Ok(())
    }
}

/// One control period of the log (SI units; positions in the world).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    pub t: f64,
    pub phase: ArmPhase,
    /// Reference and measured chassis [x, y, φ, v, w].
    pub chassis_ref: [f64; 5],
    pub chassis: [f64; 5],
    /// The chassis controller's errors e1, e2 (m), e3 (rad): against the chassis' course,
    /// its heading turned by the slip model's sideslip (the heading itself without slip).
    pub e: [f64; 3],
    /// The sideslip angle measured (atan of the sideways over the forward speed, rad; 0
    /// below [`crate::control::slip::SIDESLIP_MIN_SPEED_MPS`]) and the one the slip model
    /// predicts from the measured twist.
    pub sideslip: f64,
    pub sideslip_model: f64,
    pub s_chassis: [f64; 2],
    pub chassis_accel: [f64; 2],
    pub tracks: TrackSpeeds,
    pub q_ref: [f64; 4],
    pub q: [f64; 4],
    pub s_arm: [f64; 4],
    /// Torque computed by Eq. 7 and torque applied (after saturation).
    pub tau_cmd: [f64; 4],
    pub tau: [f64; 4],
    /// Where the nozzle should be and where it is.
    pub nozzle_ref: [f64; 3],
    pub nozzle: [f64; 3],
}

/// A finished run: the plan it followed, its log and its settings.
#[derive(Debug, Clone)]
pub struct RunLog {
    pub plan: AttackPlan,
    pub config: LoopConfig,
    pub samples: Vec<Sample>,
    /// What the run logged after the plan's segment (the mission's next segments, up to
    /// [`super::metrics::K_SEARCH_S`]): only a last K the chassis reaches late is looked for
    /// in them.
    pub after: Vec<Sample>,
}

impl RunLog {
    pub fn metrics(&self, model: &RobotModel) -> ControlMetrics {
        ControlMetrics::from_log(model, self)
    }
}

/// The chassis pose that has error `e` (in the reference frame) against `r`.
pub fn offset_start(r: &crate::plan::ChassisReference, e: [f64; 3]) -> ChassisState {
    let phi = r.phi - e[2];
    let (s, c) = phi.sin_cos();
    ChassisState {
        x: r.x - (c * e[0] - s * e[1]),
        y: r.y - (s * e[0] + c * e[1]),
        phi,
        v: 0.0,
        w: 0.0,
    }
}

/// How far ahead the body's anticipation of the sideslip looks (s): several of its time
/// constant c = −∂β/∂w (≈ 0.2 s in trajectory II's corners; the neglected tail is e^(−3)).
pub const ANTICIPATION_HORIZON_S: f64 = 0.6;
/// The anticipation's integration step (s). It smooths as well as integrates: finer steps
/// made the 20A physics run's max e3 worse (5 ms 1.09°, 2.5 ms 1.32°, 1 ms 1.50°, against
/// 1.007° at 10 ms, each computed on a 10 ms grid), so the shipped figures rest on this choice.
pub const ANTICIPATION_STEP_S: f64 = 0.01;

/// The chassis reference ahead of now, for the sideslip's anticipation: `reference(τ)` at
/// times τ ≥ now, and which stretch of the run it belongs to (a new `segment` number when the
/// reference function changes, e.g. at each mission segment).
#[derive(Clone, Copy)]
pub struct Lookahead<'a> {
    pub segment: u64,
    pub reference: &'a dyn Fn(f64) -> ChassisReference,
}

/// The anticipated sideslip ([`SideslipFeedForward::anticipating`]) computed every
/// [`ANTICIPATION_GRID_S`] from the start of a segment and interpolated linearly in between.
/// Each computation integrates 60 steps along the reference; doing it at every 1 ms control
/// period cost ≈ 20 % of a physics mission. Its nodes lie on the grid (the integration step
/// is a whole number of grid steps), so the references at the grid points ahead are kept, and
/// each new grid point asks for one new reference instead of 61.
#[derive(Debug, Clone, Default)]
struct Anticipation {
    segment: Option<u64>,
    /// The segment's first control time: the grid's origin.
    origin: f64,
    /// The grid index of `lo`; `lo` and `hi` bracket the last time asked for.
    index: u64,
    lo: SideslipFeedForward,
    hi: SideslipFeedForward,
    /// The references at grid indices `first`, `first + 1`, … (as far as asked for).
    first: u64,
    references: std::collections::VecDeque<ChassisReference>,
}

/// Grid steps per integration step of the anticipation.
const GRID_PER_STEP: u64 = 5;
/// The spacing of the times the anticipation is computed at. 2 ms gives the 20A physics run's
/// figures of an anticipation computed every control period (max e3 0.9963° against 0.9953°);
/// a 5 ms grid gave 1.0008°, 10 ms 1.0066° (the implicit Euler nodes then sit at one phase of
/// the integration step instead of sweeping through all of them).
pub const ANTICIPATION_GRID_S: f64 = ANTICIPATION_STEP_S / GRID_PER_STEP as f64;

impl Anticipation {
    fn at(&mut self, slip: &SlipModel, t: f64, ahead: &Lookahead) -> SideslipFeedForward {
        let grid = |origin: f64, i: u64| origin + i as f64 * ANTICIPATION_GRID_S;
        if self.segment != Some(ahead.segment) || t < grid(self.origin, self.index) {
            self.segment = Some(ahead.segment);
            self.origin = t;
            self.first = 0;
            self.references.clear();
            self.index = 0;
            self.lo = self.compute(slip, 0, ahead);
            self.hi = self.compute(slip, 1, ahead);
        }
        while t > grid(self.origin, self.index + 1) {
            self.index += 1;
            self.lo = self.hi;
            self.hi = self.compute(slip, self.index + 1, ahead);
        }
        let t0 = grid(self.origin, self.index);
        let u = ((t - t0) / ANTICIPATION_GRID_S).clamp(0.0, 1.0);
        SideslipFeedForward {
            angle: self.lo.angle + u * (self.hi.angle - self.lo.angle),
            rate: self.lo.rate + u * (self.hi.rate - self.lo.rate),
        }
    }

    /// The anticipation at grid index `i` (the indices asked for never decrease).
    fn compute(&mut self, slip: &SlipModel, i: u64, ahead: &Lookahead) -> SideslipFeedForward {
        while self.first < i && !self.references.is_empty() {
            self.references.pop_front();
            self.first += 1;
        }
        if self.references.is_empty() {
            self.first = i;
        }
        let n =
            SideslipFeedForward::anticipation_steps(ANTICIPATION_HORIZON_S, ANTICIPATION_STEP_S);
        let (origin, first) = (self.origin, self.first);
        let references = &mut self.references;
        SideslipFeedForward::anticipating_at_nodes(slip, ANTICIPATION_STEP_S, n, |k| {
            let j = i + k as u64 * GRID_PER_STEP;
            while first + (references.len() as u64) <= j {
                let next = first + references.len() as u64;
                references.push_back((ahead.reference)(
                    origin + next as f64 * ANTICIPATION_GRID_S,
                ));
            }
            references[(j - first) as usize]
        })
    }
}

/// Both sliding-mode controllers and the track-speed integrator: one control period from a
/// measurement and the references to a command applied to the plant. The mission's loop and
/// [`run`] share it.
#[derive(Debug, Clone)]
pub struct Controllers {
    arm_smc: ArmSmc,
    chassis_smc: ChassisSmc,
    dynamics: ArmDynamics,
    twist_loop: TwistLoop,
    slip: SlipModel,
    base: Vector3<f64>,
    dt: f64,
    model: RobotModel,
    anticipation: Anticipation,
    /// The sideslip the last step steered the course by (for [`Self::measure_truth`]).
    last_ff: SideslipFeedForward,
}

impl Controllers {
    pub fn new(model: &RobotModel, config: &LoopConfig, start: &Sensed) -> Result<Self, LoopError> {
        let slip = config
            .slip
            .unwrap_or_else(|| SlipModel::no_slip(model.chassis.track_gauge));
        Ok(Self {
            arm_smc: ArmSmc::new(config.arm_smc)?,
            chassis_smc: ChassisSmc::new(config.chassis_smc)?,
            dynamics: dynamics(model, config),
            twist_loop: TwistLoop::start(&start.chassis, config.twist_loop, &slip),
            slip,
            base: Vector3::from(model.chassis.arm_base),
            dt: config.control_period_s,
            model: model.clone(),
            anticipation: Anticipation::default(),
            last_ff: SideslipFeedForward::default(),
        })
    }

    /// Computes both controllers at `sensed` against the references, steps the plant by one
    /// control period, and returns the period's log entry (its `phase` is the caller's to
    /// set; it defaults to the carry pose).
    ///
    /// `ahead`, the chassis reference at later times (`t` is the time it is asked at), lets
    /// the sideslip be anticipated ([`SideslipFeedForward::anticipating`], on the grid of
    /// [`Anticipation`]); without it the sideslip is fed forward at the reference's own yaw
    /// rate.
    pub fn step<P: Plant>(
        &mut self,
        t: f64,
        sensed: &Sensed,
        cref: &ChassisReference,
        aref: &ArmSample,
        ahead: Option<Lookahead>,
        plant: &mut P,
    ) -> Result<Sample, LoopError> {
        let c = sensed.chassis;
        if !(c.x.is_finite() && c.phi.is_finite() && sensed.q.iter().all(|v| v.is_finite())) {
            return Err(LoopError::Diverged { t });
        }
        // The SMC steers the course: the heading turned by the sideslip the slip model
        // predicts along the reference (not at the measured twist: a harder turn drifts more,
        // so the course would answer a yaw-rate command first the wrong way); the twist loop
        // turns the body so that the course follows, the sideslip's rate fed forward. What
        // the model gets wrong shows in e2 and the SMC corrects it.
        let ff = match ahead {
            Some(ahead) => self.anticipation.at(&self.slip, t, &ahead),
            None => SideslipFeedForward::along(&self.slip, cref),
        };
        self.last_ff = ff;
        let course = ff.course_of(&c);
        let chassis_out = self.chassis_smc.update(&course, cref);
        let arm_out = self
            .arm_smc
            .update(&self.dynamics, &sensed.q, &sensed.qd, &aref.joint);
        let tracks = self
            .twist_loop
            .step(chassis_out.accel, self.dt, &self.slip, &course, &ff);
        let command = Actuation {
            tau: arm_out.tau,
            chassis_accel: chassis_out.accel,
            tracks,
        };
        let model = &self.model;
        let nozzle_ref = aref.nozzle_target.unwrap_or_else(|| {
            ChassisMotion::from(cref).to_world(&self.base, &model.fk(&aref.joint.q))
        });
        let nozzle = self.nozzle_at(sensed);
        let arr4 = |v: &Vector4<f64>| [v[0], v[1], v[2], v[3]];
        let arr3 = |v: &Vector3<f64>| [v[0], v[1], v[2]];
        // The command always runs, so that every logged torque is one the plant applied.
        plant.step(&command, self.dt);
        let applied = plant.applied_tau();
        Ok(Sample {
            t,
            phase: ArmPhase::Carry,
            chassis_ref: [cref.x, cref.y, cref.phi, cref.v, cref.w],
            chassis: [c.x, c.y, c.phi, c.v, c.w],
            e: chassis_out.e,
            sideslip: sideslip_of(sensed),
            sideslip_model: course.phi - c.phi,
            s_chassis: chassis_out.s,
            chassis_accel: chassis_out.accel,
            tracks,
            q_ref: arr4(&aref.joint.q),
            q: arr4(&sensed.q),
            s_arm: arr4(&arm_out.s),
            tau_cmd: arr4(&arm_out.tau),
            tau: arr4(&applied),
            nozzle_ref: arr3(&nozzle_ref),
            nozzle,
        })
    }
}

impl Controllers {
    /// The last step's figures taken at the plant's `truth` instead of what the controllers
    /// read: the chassis errors (against the same reference and the same course the step
    /// steered), the chassis, the joints, the sideslip and the nozzle. Tracking is judged on
    /// the true pose, never on the sensed one.
    pub fn measure_truth(&self, sample: &mut Sample, truth: &Sensed, cref: &ChassisReference) {
        let c = truth.chassis;
        let course = self.last_ff.course_of(&c);
        let (e, _) = self.chassis_smc.errors(&course, cref);
        sample.e = e;
        sample.chassis = [c.x, c.y, c.phi, c.v, c.w];
        sample.sideslip = sideslip_of(truth);
        sample.q = [truth.q[0], truth.q[1], truth.q[2], truth.q[3]];
        sample.nozzle = self.nozzle_at(truth);
    }

    /// The nozzle in the world for the chassis and joints of a reading.
    fn nozzle_at(&self, s: &Sensed) -> [f64; 3] {
        let c = s.chassis;
        let chassis = ChassisMotion {
            x: c.x,
            y: c.y,
            phi: c.phi,
            ..Default::default()
        };
        let p = chassis.to_world(&self.base, &self.model.fk(&s.q));
        [p[0], p[1], p[2]]
    }
}

/// The chassis' sideslip angle in a reading (its sideways over its forward speed).
fn sideslip_of(s: &Sensed) -> f64 {
    use crate::control::slip::SIDESLIP_MIN_SPEED_MPS;
    (s.v_lateral / s.chassis.v.max(SIDESLIP_MIN_SPEED_MPS)).atan()
}

/// Runs `plan` on any plant, from its current state to the end of the plan.
pub fn run<P: Plant>(
    model: &RobotModel,
    plan: &Stage1Plan,
    config: &LoopConfig,
    plant: &mut P,
) -> Result<RunLog, LoopError> {
    config.validate()?;
    let mut controllers = Controllers::new(model, config, &plant.sense())?;
    let dt = config.control_period_s;
    let steps = (plan.duration() / dt).round() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let sensed = plant.sense();
        let cref = plan.chassis_reference(t);
        // The nozzle compensates the sensed chassis (accelerations from the reference).
        let actual = ChassisMotion {
            x: sensed.chassis.x,
            y: sensed.chassis.y,
            phi: sensed.chassis.phi,
            v: sensed.chassis.v,
            w: sensed.chassis.w,
            v_dot: cref.v_dot,
            w_dot: cref.w_dot,
            v_lat: sensed.v_lateral,
        };
        let aref = plan
            .arm_reference_compensated(model, t, &actual)
            .map_err(|source| LoopError::Reference { t, source })?;
        let reference = |tau: f64| plan.chassis_reference(tau);
        let ahead = Lookahead {
            segment: 0,
            reference: &reference,
        };
        let mut sample = controllers.step(t, &sensed, &cref, &aref, Some(ahead), plant)?;
        sample.phase = aref.phase;
        samples.push(sample);
    }
    Ok(RunLog {
        plan: AttackPlan::Lap(plan.clone()),
        config: *config,
        samples,
        after: Vec::new(),
    })
}

/// The arm's model with the run's payload and gravity (the plant's and the controller's).
pub fn dynamics(model: &RobotModel, config: &LoopConfig) -> ArmDynamics {
    let mut dynamics = ArmDynamics::new(model, config.payload_kg);
    dynamics.gravity = config.gravity_mps2;
    dynamics
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped chassis' slip model.
    fn slip() -> SlipModel {
        #[derive(Deserialize)]
        struct File {
            model: SlipModel,
        }
        let text = include_str!("../../urdf/fire_manipulator.slip.toml");
        toml::from_str::<File>(text)
            .expect("the shipped slip model")
            .model
    }

    /// A corner entry at 0.88 m/s: the yaw rate eases from 0 to ±0.88 rad/s over 0.3 s.
    fn corner(sign: f64) -> impl Fn(f64) -> ChassisReference {
        move |t: f64| {
            let u = ((t - 0.5) / 0.3).clamp(0.0, 1.0);
            let du = if (0.0..1.0).contains(&u) {
                1.0 / 0.3
            } else {
                0.0
            };
            ChassisReference {
                t,
                v: 0.88,
                w: sign * 0.88 * u * u * (3.0 - 2.0 * u),
                w_dot: sign * 0.88 * 6.0 * u * (1.0 - u) * du,
                ..ChassisReference::default()
            }
        }
    }

    /// The grid's interpolation stays within 0.002° of computing the anticipation at every
    /// control period, through a corner entry where β swings by several degrees.
    #[test]
    fn anticipation_on_its_grid_follows_the_exact_one() {
        let slip = slip();
        let reference = corner(1.0);
        let ahead = Lookahead {
            segment: 7,
            reference: &reference,
        };
        let mut grid = Anticipation::default();
        let (mut worst_angle, mut worst_rate, mut swing) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..1500 {
            let t = k as f64 * 0.001;
            let exact = SideslipFeedForward::anticipating(
                &slip,
                t,
                ANTICIPATION_HORIZON_S,
                ANTICIPATION_STEP_S,
                &reference,
            );
            let got = grid.at(&slip, t, &ahead);
            worst_angle = worst_angle.max((got.angle - exact.angle).abs());
            worst_rate = worst_rate.max((got.rate - exact.rate).abs());
            swing = swing.max(exact.angle.abs());
        }
        assert!(
            swing.to_degrees() > 3.0,
            "β swings by {}°",
            swing.to_degrees()
        );
        assert!(
            worst_angle.to_degrees() < 0.002,
            "angle off by {}°",
            worst_angle.to_degrees()
        );
        assert!(worst_rate < 1e-3, "rate off by {worst_rate} rad/s");
    }

    /// A new segment (another reference function) starts its own grid: its first value is the
    /// exact anticipation along the new reference, not one interpolated along the old one.
    #[test]
    fn a_new_segment_starts_a_new_grid() {
        let slip = slip();
        let (left, right) = (corner(1.0), corner(-1.0));
        let mut grid = Anticipation::default();
        for k in 0..=600 {
            let ahead = Lookahead {
                segment: 1,
                reference: &left,
            };
            grid.at(&slip, k as f64 * 0.001, &ahead);
        }
        let t = 0.6005;
        let ahead = Lookahead {
            segment: 2,
            reference: &right,
        };
        let exact = SideslipFeedForward::anticipating(
            &slip,
            t,
            ANTICIPATION_HORIZON_S,
            ANTICIPATION_STEP_S,
            &right,
        );
        let got = grid.at(&slip, t, &ahead);
        // The grid's node times are the same up to rounding.
        assert!(
            (got.angle - exact.angle).abs() < 1e-12,
            "{got:?} vs {exact:?}"
        );
        assert!(
            (got.rate - exact.rate).abs() < 1e-12,
            "{got:?} vs {exact:?}"
        );
    }
}
