//! Stage I's plan, whichever the fire: the class A lap ([`Stage1Plan`]) or the class B sweeps
//! from a station beside the tray ([`TrayPlan`]). The mission, the metrics, the report and
//! the recording see it through this one interface.

use nalgebra::Vector4;

use super::chassis::ChassisReference;
use super::error::PlanError;
use super::joint_ref::ChassisMotion;
use super::path::ChassisPath;
use super::stage1::{ArmPhase, ArmSample, Landmark, Stage1Config, Stage1Plan};
use super::tray::{Cone, TrayPlan};
use crate::fire::{FireClass, TestFire};
use crate::robot::{IkError, RobotModel};

/// Stage I's plan for one fire.
// One per mission, never stored in bulk: the lap's size is not worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AttackPlan {
    /// Class A: one lap around the crib, a pass on each side (K1…K5, four edges).
    Lap(Stage1Plan),
    /// Class B: the chassis at rest beside the tray, the jet swept over the liquid (K1, K2:
    /// one edge).
    Tray(TrayPlan),
}

impl From<Stage1Plan> for AttackPlan {
    fn from(plan: Stage1Plan) -> Self {
        AttackPlan::Lap(plan)
    }
}

impl AttackPlan {
    /// The plan the fire's class calls for: a lap around a crib, sweeps over a tray (fitted
    /// to the extinguisher's `discharge_s` where the nozzle's height allows).
    pub fn for_fire(
        model: &RobotModel,
        fire: &TestFire,
        config: &Stage1Config,
        cone: &Cone,
        discharge_s: f64,
    ) -> Result<Self, PlanError> {
        match fire.class() {
            FireClass::A => {
                // The end faces' heights, for the plans that aim at them.
                let config = Stage1Config {
                    crib_faces_z_m: fire.crib().map(|c| [c.bottom_z(), c.top_z()]),
                    ..*config
                };
                Ok(AttackPlan::Lap(Stage1Plan::new(
                    model,
                    &fire.footprint(),
                    &config,
                )?))
            }
            FireClass::B => Ok(AttackPlan::Tray(TrayPlan::new(
                model,
                fire,
                config,
                cone,
                discharge_s,
            )?)),
        }
    }

    pub fn lap(&self) -> Option<&Stage1Plan> {
        match self {
            AttackPlan::Lap(p) => Some(p),
            AttackPlan::Tray(_) => None,
        }
    }

    pub fn tray(&self) -> Option<&TrayPlan> {
        match self {
            AttackPlan::Tray(p) => Some(p),
            AttackPlan::Lap(_) => None,
        }
    }

    pub fn config(&self) -> &Stage1Config {
        match self {
            AttackPlan::Lap(p) => &p.config,
            AttackPlan::Tray(p) => &p.config,
        }
    }

    /// The chassis' path around the fire (Stage II's stops lie on it).
    pub fn path(&self) -> &ChassisPath {
        match self {
            AttackPlan::Lap(p) => &p.chassis.path,
            AttackPlan::Tray(p) => &p.path,
        }
    }

    /// The landmarks K1…K(n+1) of the n edges.
    pub fn k(&self) -> &[Landmark] {
        match self {
            AttackPlan::Lap(p) => &p.k,
            AttackPlan::Tray(p) => &p.k,
        }
    }

    /// Number of edges (4 for a lap, 1 for a tray).
    pub fn edges(&self) -> usize {
        self.k().len() - 1
    }

    /// When the arm's plan is done with edge i (0-based): back in its carry pose after side
    /// i + 1's pass, or the sweeps' end.
    pub fn arm_done(&self, i: usize) -> f64 {
        match self {
            AttackPlan::Lap(p) => p.timing[i].t_return_end,
            AttackPlan::Tray(p) => p.sweeps.last().map_or(0.0, |s| s.t_end),
        }
    }

    /// Whether the chassis drives through the K points (a lap: their times are measured on
    /// its motion), or stands at them (a tray's station: they are the plan's).
    pub fn drives_through_k(&self) -> bool {
        matches!(self, AttackPlan::Lap(_))
    }

    /// Planned time of edge i (K(i) → K(i+1)), i = 1…n.
    pub fn edge_s(&self, i: usize) -> f64 {
        let k = self.k();
        k[i].t - k[i - 1].t
    }

    /// Planned Stage I time, K1 → K(n+1).
    pub fn stage1_s(&self) -> f64 {
        let k = self.k();
        k[k.len() - 1].t - k[0].t
    }

    /// The valve time from the first pass to the last K a lap was paced to (`[stage1] pace =
    /// "discharge"`), when pacing slowed it; None over a tray.
    pub fn paced_valve_s(&self) -> Option<f64> {
        self.lap().and_then(|p| p.paced_valve_s)
    }

    /// End of Stage I's segment (the last K point).
    pub fn t_last_k(&self) -> f64 {
        self.k()[self.k().len() - 1].t
    }

    pub fn duration(&self) -> f64 {
        match self {
            AttackPlan::Lap(p) => p.duration(),
            AttackPlan::Tray(p) => p.duration(),
        }
    }

    pub fn time_scale(&self) -> f64 {
        match self {
            AttackPlan::Lap(p) => p.time_scale,
            AttackPlan::Tray(p) => p.time_scale,
        }
    }

    /// The chassis' cruise speed (0 for a tray's station).
    pub fn speed_mps(&self) -> f64 {
        match self {
            AttackPlan::Lap(p) => p.speed_mps,
            AttackPlan::Tray(_) => 0.0,
        }
    }

    pub fn nozzle_speed_mps(&self) -> f64 {
        match self {
            AttackPlan::Lap(p) => p.nozzle_speed_mps,
            AttackPlan::Tray(p) => p.nozzle_speed_mps,
        }
    }

    pub fn slowed_by(&self) -> Option<&str> {
        match self {
            AttackPlan::Lap(p) => p.slowed_by.as_deref(),
            AttackPlan::Tray(p) => p.slowed_by.as_deref(),
        }
    }

    /// The arm's pose at Home.
    pub fn q_carry(&self) -> Vector4<f64> {
        match self {
            AttackPlan::Lap(p) => p.q_carry,
            AttackPlan::Tray(p) => p.q_carry,
        }
    }

    pub fn chassis_reference(&self, t: f64) -> ChassisReference {
        match self {
            AttackPlan::Lap(p) => p.chassis_reference(t),
            AttackPlan::Tray(p) => p.chassis_reference(t),
        }
    }

    pub fn phase(&self, t: f64) -> ArmPhase {
        match self {
            AttackPlan::Lap(p) => p.phase(t),
            AttackPlan::Tray(p) => p.phase(t),
        }
    }

    pub fn arm_reference(&self, model: &RobotModel, t: f64) -> Result<ArmSample, IkError> {
        match self {
            AttackPlan::Lap(p) => p.arm_reference(model, t),
            AttackPlan::Tray(p) => super::tray::never_fails(p.arm_reference(t)),
        }
    }

    /// The arm reference for the chassis as it actually moves (see
    /// [`Stage1Plan::arm_reference_compensated`]). A tray's sweeps are planned in joint space
    /// with the chassis at rest and are not compensated.
    pub fn arm_reference_compensated(
        &self,
        model: &RobotModel,
        t: f64,
        actual: &ChassisMotion,
    ) -> Result<ArmSample, IkError> {
        match self {
            AttackPlan::Lap(p) => p.arm_reference_compensated(model, t, actual),
            AttackPlan::Tray(p) => super::tray::never_fails(p.arm_reference(t)),
        }
    }
}
