//! The mission as a sequence of segments, each queried by its local time for the chassis and
//! arm references and the valve: Stage I's plan, aimed sprays with the chassis at rest, and
//! rest-to-rest drives along trajectory II.

use nalgebra::{Point3, Vector4};

use crate::plan::stage1::Quintic;
use crate::plan::{
    ArmPhase, ArmSample, AttackPlan, ChassisMotion, ChassisReference, ChassisTrajectory,
    JointReference, SpeedProfile,
};
use crate::robot::{IkError, RobotModel};

/// The parts of the mission of Fig. 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    StageI,
    /// The spray from the top at K5 (end of Stage I).
    TopSpray,
    StageII,
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Stage::StageI => "Stage I",
            Stage::TopSpray => "Stage I, top spray at K5",
            Stage::StageII => "Stage II",
        })
    }
}

/// The references at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    pub chassis: ChassisReference,
    pub arm: ArmSample,
    pub valve_open: bool,
}

/// The arm moves from `from` to an aimed pose, holds it with the valve open, and, if asked,
/// returns to `from`.
#[derive(Debug, Clone)]
pub struct AimedSpray {
    pub stage: Stage,
    /// The chassis reference where the spray is aimed from, at rest.
    pub chassis: ChassisReference,
    /// If the chassis is still coming to rest there: its trajectory and the trajectory's time
    /// at this segment's start. The arm blends while it arrives.
    pub arriving: Option<(ChassisTrajectory, f64)>,
    pub target: Point3<f64>,
    pub q_aim: Vector4<f64>,
    pub blend_s: f64,
    pub spray_s: f64,
    /// Whether the arm goes back to `from` after the spray (not after the last one).
    pub returns: bool,
    to_aim: Quintic,
    back: Quintic,
}

impl AimedSpray {
    pub fn new(
        stage: Stage,
        chassis: ChassisReference,
        target: Point3<f64>,
        q_from: Vector4<f64>,
        q_aim: Vector4<f64>,
        blend_s: f64,
        spray_s: f64,
    ) -> Self {
        let (from, aim) = (JointReference::hold(q_from), JointReference::hold(q_aim));
        Self {
            stage,
            chassis: ChassisReference {
                v: 0.0,
                w: 0.0,
                v_dot: 0.0,
                w_dot: 0.0,
                ..chassis
            },
            arriving: None,
            target,
            q_aim,
            blend_s,
            spray_s,
            returns: true,
            to_aim: Quintic::new(0.0, blend_s, &from, &aim),
            back: Quintic::new(blend_s + spray_s, 2.0 * blend_s + spray_s, &aim, &from),
        }
    }

    /// The same spray while the chassis still runs `trajectory` from its time `t0` to rest at
    /// [`Self::chassis`]; the segment lasts at least until the chassis stops.
    pub fn arriving(mut self, trajectory: ChassisTrajectory, t0: f64) -> Self {
        self.arriving = Some((trajectory, t0));
        self
    }

    /// The same spray without the return to the carry pose.
    pub fn without_return(mut self) -> Self {
        self.returns = false;
        self
    }

    fn duration(&self) -> f64 {
        let own = self.blend_s + self.spray_s + if self.returns { self.blend_s } else { 0.0 };
        match &self.arriving {
            Some((trajectory, t0)) => own.max(trajectory.duration() - t0),
            None => own,
        }
    }

    fn at(&self, t: f64) -> Reference {
        let spraying = t >= self.blend_s && t < self.blend_s + self.spray_s;
        let joint = if t < self.blend_s {
            self.to_aim.at(t)
        } else if spraying || !self.returns {
            JointReference::hold(self.q_aim)
        } else {
            self.back.at(t)
        };
        let chassis = match &self.arriving {
            Some((trajectory, t0)) if t0 + t < trajectory.duration() => {
                trajectory.reference(t0 + t)
            }
            _ => self.chassis,
        };
        Reference {
            chassis: ChassisReference { t, ..chassis },
            arm: ArmSample {
                phase: ArmPhase::Carry,
                joint,
                nozzle_target: None,
            },
            valve_open: spraying,
        }
    }
}

/// A rest-to-rest drive along the path with the arm held in one pose.
#[derive(Debug, Clone)]
pub struct Drive {
    pub trajectory: ChassisTrajectory,
    pub q_hold: Vector4<f64>,
}

impl Drive {
    /// From arc length `s_from` to `s_to` (> s_from) at up to `speed`, with sin² ramps of
    /// peak `max_accel`; a short hop never reaches `speed`. The arm holds `q_hold`.
    pub fn new(
        stage1: &AttackPlan,
        s_from: f64,
        s_to: f64,
        speed: f64,
        max_accel: f64,
        q_hold: Vector4<f64>,
    ) -> Self {
        let distance = (s_to - s_from).max(0.0);
        // A sin² ramp to speed v covers v²/a, so two of them cover 2v²/a.
        let v = speed.min((0.5 * max_accel * distance).sqrt()).max(1e-6);
        let ramps = 2.0 * v * v / max_accel;
        let mut profile = SpeedProfile::new(v, max_accel, (distance - ramps).max(0.0), true);
        if distance <= 0.0 {
            profile.cruise_m = 0.0;
            profile.ramp_up_s = 0.0;
            profile.ramp_down_s = 0.0;
        }
        Self {
            trajectory: ChassisTrajectory {
                path: stage1.path().clone(),
                profile,
                s_start: s_from,
            },
            q_hold,
        }
    }

    fn at(&self, t: f64) -> Reference {
        Reference {
            chassis: self.trajectory.reference(t),
            arm: ArmSample {
                phase: ArmPhase::Carry,
                joint: JointReference::hold(self.q_hold),
                nozzle_target: None,
            },
            valve_open: false,
        }
    }
}

/// The chassis at rest and the arm holding a pose, for a while (the camera's frames of a
/// look are taken over it).
#[derive(Debug, Clone)]
pub struct Hold {
    pub chassis: ChassisReference,
    pub q_hold: Vector4<f64>,
    pub duration_s: f64,
}

impl Hold {
    fn at(&self, t: f64) -> Reference {
        Reference {
            chassis: ChassisReference {
                t,
                v: 0.0,
                w: 0.0,
                v_dot: 0.0,
                w_dot: 0.0,
                ..self.chassis
            },
            arm: ArmSample {
                phase: ArmPhase::Carry,
                joint: JointReference::hold(self.q_hold),
                nozzle_target: None,
            },
            valve_open: false,
        }
    }
}

/// One part of the run, borrowed from where it was planned.
#[derive(Debug, Clone, Copy)]
pub enum Segment<'a> {
    StageI(&'a AttackPlan),
    Spray(&'a AimedSpray),
    Drive(&'a Drive),
    Hold(&'a Hold),
}

impl Segment<'_> {
    pub fn stage(&self) -> Stage {
        match self {
            Segment::StageI(_) => Stage::StageI,
            Segment::Spray(s) => s.stage,
            Segment::Drive(_) | Segment::Hold(_) => Stage::StageII,
        }
    }

    pub fn duration(&self) -> f64 {
        match self {
            // Stage I's segment ends at its last K (K5 after a lap: the top spray covers the
            // stop after it; K2 after a tray's sweeps).
            Segment::StageI(plan) => plan.t_last_k(),
            Segment::Spray(s) => s.duration(),
            Segment::Drive(d) => d.trajectory.duration(),
            Segment::Hold(h) => h.duration_s,
        }
    }

    /// The chassis reference alone at local time `t` (cheap: no inverse kinematics), for the
    /// controllers' look ahead.
    pub fn chassis_at(&self, t: f64) -> ChassisReference {
        match self {
            Segment::StageI(plan) => plan.chassis_reference(t),
            Segment::Spray(s) => s.at(t).chassis,
            Segment::Drive(d) => d.trajectory.reference(t),
            Segment::Hold(h) => h.at(t).chassis,
        }
    }

    /// References at local time `t` (0 at the segment's start). With `actual`, the sensed
    /// chassis (its accelerations are taken from the reference), Stage I's arm reference
    /// compensates the chassis' error (see [`AttackPlan::arm_reference_compensated`]).
    pub fn at(
        &self,
        model: &RobotModel,
        t: f64,
        actual: Option<&ChassisMotion>,
    ) -> Result<Reference, IkError> {
        Ok(match self {
            Segment::StageI(plan) => {
                let chassis = plan.chassis_reference(t);
                let arm = match actual {
                    Some(a) => {
                        let motion = ChassisMotion {
                            v_dot: chassis.v_dot,
                            w_dot: chassis.w_dot,
                            ..*a
                        };
                        plan.arm_reference_compensated(model, t, &motion)?
                    }
                    None => plan.arm_reference(model, t)?,
                };
                Reference {
                    chassis,
                    valve_open: matches!(arm.phase, ArmPhase::Pass(_)),
                    arm,
                }
            }
            Segment::Spray(s) => s.at(t),
            Segment::Drive(d) => d.at(t),
            Segment::Hold(h) => h.at(t),
        })
    }
}
