//! Stage I for a class B tray (a pool fire): the chassis at rest at one station beside the
//! tray, and the arm sweeping the jet side to side across the burning liquid, from the near
//! rim outwards, as an operator attacks a pool fire: aim at the near edge, sweep, and advance
//! the sweeps over the surface, never plunging the jet into the liquid (which splashes fuel).
//!
//! # Why not the class A lap
//!
//! The class A pass reaches over the far face of a crib from a lap around it. A tray has no
//! faces: what burns is the whole liquid surface, 0.57 m (8B) to 3.9 m (377B) across, and this
//! arm cannot bring the nozzle within r_lo ≈ 1.3–1.5 m of its turret (the dead zone of its
//! two-link arm, see `firetwin inspect`). So the chassis stands off by what the dead zone asks
//! and the jet, pitched forward, throws the agent onto the surface in front of the nozzle.
//!
//! # Geometry (everything from the robot model, the tray and the cone)
//!
//! - **Nozzle height** z_n: [`NOZZLE_ABOVE_RIM_M`] above the rim (raised in 5 cm steps if the
//!   arm cannot sweep that low). Sweeps the arm cannot push further out are thrown further by
//!   raising the nozzle (up to [`RAISE_MAX_M`] more): the footprint moves out with the height.
//!   The pre-run check asserts that P never comes below [`MIN_RIM_CLEARANCE_M`] above the rim.
//! - **Jet pitch**: as flat as the nozzle's mount allows (the URDF's mount angle and θ4's
//!   limit: 45° below the horizontal for the shipped robot, the cone's steepest ray at 60°),
//!   but with the cone's upper edge at least [`MIN_UPPER_EDGE_DEG`] below the horizontal.
//! - **The cone's footprint** on the liquid (near and far edge ahead of the nozzle, half
//!   width) is cast with parry rays against the liquid's plane ([`cone_footprint`]).
//! - **Reach**: the arm's radial interval [r_lo, r_hi] at z_n and the pitch, scanned with the
//!   inverse kinematics and its limits ([`reach_interval`]), less [`REACH_MARGIN_M`] each end.
//! - **Standoff**: the turret stands D = R + near + r_lo + margin from the tray's centre, so
//!   that the first sweep's footprint starts at the near rim with the nozzle at the edge of
//!   its dead zone; if the chassis body would then come closer to the wall than the scenario's
//!   `min_clearance_m`, it stands further off.
//! - **Pass count**: sweep k's footprint covers a radial band [e_k, e_k + L]; the next starts
//!   (1 − [`BAND_OVERLAP`])·L further out, until a band reaches the far rim. The number of
//!   sweeps follows from the tray's diameter and the footprint's length L.
//! - **Sweep width**: the turret swings the jet's centre line over the tray's chord at every
//!   radius of the band, seen from the turret.
//!
//! # Timing and limits
//!
//! A sweep turns only θ1, rest to rest, with sin² ramps (peak nozzle acceleration
//! [`SWEEP_ACCEL_MPS2`]) and the nozzle at the scenario's nozzle speed (or θ1 at its rated
//! speed, whichever is lower); between two sweeps a joint-space quintic moves the arm to the
//! next band. The valve stays open from the first sweep to the last. The whole plan is checked
//! every [`CHECK_STEP_S`] against the joint limits, rated speeds and efforts, the nozzle speed
//! and the rim clearance; a plan that breaks a rate or effort limit is slowed as a whole (the
//! same time scaling as class A's, down to [`MIN_TIME_SCALE`](super::stage1::MIN_TIME_SCALE)).
//!
//! A large tray is attacked from the same single station: a lap around 233B (3.05 m, a path
//! about 17 m long) takes longer than a 15 s discharge, and a second station would leave the
//! first half unattended while the chassis drives, where heptane flashes back within a second
//! of a burning neighbour (the class B calibration of [`crate::fire::FireModel`]). The raised
//! nozzle of the outer sweeps throws the jet to the far rim instead.
//!
//! # Stage II
//!
//! As for class A: the chassis path is the circle of the standoff around the tray (Algorithm
//! I.1's A-segments on it); the thermal camera looks from the station, and each flame left is
//! attacked from a stop on that circle. The tray's wall hides the near rim from the station,
//! so Stage II then looks from further stations on the circle while the extinguisher lasts
//! (`crate::mission::look`).
//!
//! The constants below are design choices, not calibrations of the fire: they shape the
//! trajectory, and the fire model judges the result.

use nalgebra::{Point3, Unit, Vector3, Vector4};
use parry3d::math::{Pose, Rot3, Vec3};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::HalfSpace;
use serde::Serialize;

use super::chassis::ChassisReference;
use super::error::PlanError;
use super::footprint::Footprint;
use super::joint_ref::JointReference;
use super::path::ChassisPath;
use super::profile::SpeedProfile;
use super::stage1::{
    ArmPhase, ArmSample, Landmark, PlanCheck, Quintic, Stage1Config, CHECK_STEP_S,
};
use crate::fire::{HitTarget, TestFire};
use crate::robot::{IkError, RobotModel};

/// Height of the nozzle point P above the tray's rim during the sweeps (m). Design choice:
/// the jet's lower edge clears the near rim, and the jet still strikes the liquid at a
/// glancing angle.
pub const NOZZLE_ABOVE_RIM_M: f64 = 0.35;
/// The lowest P may come above the rim anywhere in the plan (m): it stays above the tray.
pub const MIN_RIM_CLEARANCE_M: f64 = 0.15;
/// The cone's upper edge at least this far below the horizontal (°), so that all of the jet
/// comes down on the liquid. The jet itself is pitched as flat as the nozzle's mount allows
/// (45° below the horizontal for the shipped robot: θ4 ≤ 0 with the nozzle 45° below link 5),
/// but no flatter than this: glancing, never plunging.
pub const MIN_UPPER_EDGE_DEG: f64 = 5.0;
/// Share of a sweep's footprint length that the next sweep's overlaps. Design choice: half,
/// since a top-hat cone leaves its far part thinner on the surface than its near part.
pub const BAND_OVERLAP: f64 = 0.5;
/// What the sweeps leave of the extinguisher's discharge time for Stage II (s): the paper's
/// Stage II time. The nozzle is raised (a longer footprint, fewer sweeps) until the sweeps
/// fit in the rest.
pub const STAGE2_RESERVE_S: f64 = 3.0;
/// Kept in hand at each end of the arm's radial reach (m).
pub const REACH_MARGIN_M: f64 = 0.10;
/// Peak tangential acceleration of the nozzle in a sweep's ramps (m/s²). Design choice.
pub const SWEEP_ACCEL_MPS2: f64 = 4.0;
/// Shortest move from one sweep's end to the next one's start (s). Design choice.
pub const TURN_MIN_S: f64 = 0.3;
/// Most sweeps a plan may have (a guard: 377B needs about ten).
const MAX_SWEEPS: usize = 40;
/// Step of the reach scan (m).
const REACH_STEP_M: f64 = 0.005;
/// Raising the nozzle, where the arm cannot sweep at the design height or to throw an outer
/// sweep further than the arm reaches: step and most above the design height (m).
const RAISE_STEP_M: f64 = 0.05;
pub const RAISE_MAX_M: f64 = 1.5;
/// Samples of a move between two sweeps for its nozzle speed.
const TURN_SAMPLES: usize = 64;
/// Sampling step of the coverage check (s).
const COVERAGE_STEP_S: f64 = 0.02;
/// Rays of the coverage check per ring of the cone (axis, and rings at 1/3, 2/3, 1 of the
/// half-angle).
const COVERAGE_RAYS: [usize; 4] = [1, 8, 12, 16];

/// The spray cone as the planner sees it (the scenario's `[spray]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cone {
    pub half_angle_rad: f64,
    pub range_m: f64,
}

/// Where a cone from a nozzle `height` above a horizontal surface strikes it, along the jet's
/// horizontal direction (m from the point below the nozzle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConeFootprint {
    pub near_m: f64,
    pub far_m: f64,
    /// Half width across the jet at its axis' strike point.
    pub half_width_m: f64,
}

impl ConeFootprint {
    pub fn length_m(&self) -> f64 {
        self.far_m - self.near_m
    }
}

/// The footprint of a cone pitched `pitch` below the horizontal from `height` above a plane,
/// by parry ray casts of its boundary (32 rays) and axis against the plane; rays that do not
/// come down within `range_m` count at their horizontal reach at `range_m`.
pub fn cone_footprint(height: f64, pitch: f64, cone: &Cone) -> ConeFootprint {
    let plane = HalfSpace::new(Vec3::Z);
    let pose = Pose::from_parts(Vec3::new(0.0, 0.0, -height as f32), Rot3::IDENTITY);
    let axis = Vector3::new(pitch.cos(), 0.0, -pitch.sin());
    let up = Vector3::new(pitch.sin(), 0.0, pitch.cos());
    let side = Vector3::y();
    let (sb, cb) = cone.half_angle_rad.sin_cos();
    let cast = |d: Vector3<f64>| -> Vector3<f64> {
        let ray = Ray::new(Vec3::ZERO, Vec3::new(d.x as f32, d.y as f32, d.z as f32));
        let t = plane
            .cast_ray(&pose, &ray, cone.range_m as f32, true)
            .map_or(cone.range_m, f64::from);
        t * d
    };
    let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..32 {
        let a = std::f64::consts::TAU * k as f64 / 32.0;
        let d = axis * cb + (up * a.cos() + side * a.sin()) * sb;
        let p = cast(d);
        near = near.min(p.x);
        far = far.max(p.x);
    }
    let centre = cast(axis);
    // Across the jet at the axis' strike point: the cone's section there, in the plane.
    let dist = centre.norm();
    ConeFootprint {
        near_m: near.max(0.0),
        far_m: far,
        half_width_m: dist * cone.half_angle_rad.tan(),
    }
}

/// The widest interval [r_lo, r_hi] of horizontal distances from the turret axis at which the
/// arm puts P at height `z0` (frame {0}) with link 5 pitched `ik_pitch` (`RobotModel::ik`'s
/// φ), every joint limit kept; None if there is none.
pub fn reach_interval(model: &RobotModel, z0: f64, ik_pitch: f64) -> Option<(f64, f64)> {
    let g = &model.geometry;
    let r_max = g.a1 + g.a2 + g.a3 + g.a4 + g.a5 + g.y5p.abs() + 0.5;
    let n = (r_max / REACH_STEP_M).ceil() as usize;
    let mut best: Option<(f64, f64)> = None;
    let mut run: Option<f64> = None;
    for i in 0..=n {
        let r = i as f64 * REACH_STEP_M;
        let ok = model.ik(&Vector3::new(r, 0.0, z0), ik_pitch).is_ok();
        match (ok, run) {
            (true, None) => run = Some(r),
            (false, Some(lo)) => {
                let hi = r - REACH_STEP_M;
                if best.is_none_or(|(a, b)| hi - lo > b - a) {
                    best = Some((lo, hi));
                }
                run = None;
            }
            _ => {}
        }
    }
    if let Some(lo) = run {
        if best.is_none_or(|(a, b)| r_max - lo > b - a) {
            best = Some((lo, r_max));
        }
    }
    best
}

/// One side-to-side sweep of the jet across the liquid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sweep {
    /// Jet axis pitch below the horizontal (°).
    pub pitch_deg: f64,
    /// P's height above the ground (m).
    pub height_m: f64,
    /// Horizontal distance of P from the turret axis (m).
    pub radius_m: f64,
    /// The footprint's radial band on the surface, from the turret axis (m).
    pub band_m: [f64; 2],
    /// θ1 at the start and the end (rad, frame {0}).
    pub theta1: [f64; 2],
    pub t_start: f64,
    pub t_end: f64,
    /// The arm's pose at the start (θ1 = `theta1[0]`).
    #[serde(skip)]
    q: Vector4<f64>,
    /// θ1's travel from the start (rad) in time.
    #[serde(skip)]
    profile: SpeedProfile,
}

impl Sweep {
    fn direction(&self) -> f64 {
        (self.theta1[1] - self.theta1[0]).signum()
    }

    fn at(&self, t: f64) -> JointReference {
        let p = self.profile.at(t - self.t_start);
        let d = self.direction();
        let mut q = self.q;
        q[0] = self.theta1[0] + d * p.s;
        JointReference {
            q,
            qd: Vector4::new(d * p.v, 0.0, 0.0, 0.0),
            qdd: Vector4::new(d * p.a, 0.0, 0.0, 0.0),
        }
    }

    fn q_end(&self) -> Vector4<f64> {
        let mut q = self.q;
        q[0] = self.theta1[1];
        q
    }
}

/// A sweep's geometry before it is timed.
#[derive(Debug, Clone, Copy)]
struct SweepShape {
    pitch: f64,
    height: f64,
    radius: f64,
    band: [f64; 2],
    half_angle: f64,
    q: Vector4<f64>,
}

/// The geometry of one attack: the nozzle height, the standoff, the station and the sweeps.
struct Layout {
    z_n: f64,
    reach: [f64; 2],
    footprint: ConeFootprint,
    path: ChassisPath,
    station: ChassisReference,
    d: f64,
    shapes: Vec<SweepShape>,
    far_rim_reached: bool,
}

/// Stage I on a tray: the chassis at rest at one station, the sweeps. Immutable.
#[derive(Debug, Clone)]
pub struct TrayPlan {
    pub config: Stage1Config,
    /// The fraction of the scenario's nozzle speed and accelerations the plan runs at.
    pub time_scale: f64,
    /// The nozzle's speed along the sweeps (m/s, at most).
    pub nozzle_speed_mps: f64,
    pub slowed_by: Option<String>,
    /// The circle at the standoff around the tray (Stage II's stops lie on it).
    pub path: ChassisPath,
    /// The chassis at rest at the station.
    pub station: ChassisReference,
    /// Distance of the chassis' path from the tray's wall (m), chosen from the reach.
    pub standoff_m: f64,
    /// Turret axis to tray centre (m).
    pub turret_to_centre_m: f64,
    /// P's height above the ground in the first sweep (m); outer sweeps may raise it.
    pub nozzle_height_m: f64,
    /// The arm's radial reach at that height and the design pitch, frame {0} (m).
    pub reach_m: [f64; 2],
    /// The footprint at the design pitch.
    pub footprint: ConeFootprint,
    pub sweeps: Vec<Sweep>,
    /// Whether the last band reaches the far rim.
    pub far_rim_reached: bool,
    /// Share of the tray's burning cells that some ray of the cone strikes during the sweeps
    /// (parry ray casts on the fire, the wall's shadow included).
    pub coverage: f64,
    /// K1 (the sweeps start) and K2 (they end), both at the station.
    pub k: [Landmark; 2],
    /// The arm's pose at Home: the first sweep's start.
    pub q_carry: Vector4<f64>,
    pub check: PlanCheck,
    turns: Vec<Quintic>,
}

impl TrayPlan {
    /// Designs, times and checks the sweeps for the tray of `fire`.
    pub fn new(
        model: &RobotModel,
        fire: &TestFire,
        config: &Stage1Config,
        cone: &Cone,
        discharge_s: f64,
    ) -> Result<Self, PlanError> {
        config.pass.validate()?;
        let tray = fire.tray().ok_or_else(|| PlanError::TrayGeometry {
            problem: format!("the {} fire is not a tray", fire.label()),
        })?;
        if !(cone.half_angle_rad > 0.0
            && cone.half_angle_rad < std::f64::consts::FRAC_PI_2
            && cone.range_m > 0.0
            && cone.range_m.is_finite())
        {
            return Err(PlanError::Invalid {
                field: "spray.half_angle_deg",
                value: cone.half_angle_rad.to_degrees(),
                expected: "a cone half-angle in (0°, 90°) with a finite range > 0",
            });
        }
        let r_in = tray.inner_radius_m();
        let r_out = tray.outer_radius_m();
        let rim = tray.height_m;
        let base = Vector3::from(model.chassis.arm_base);
        let tilt = model.spray_tilt();
        let beta = cone.half_angle_rad;
        // The flattest jet the nozzle's mount allows (θ4 at its upper limit), the cone's
        // upper edge still coming down.
        let p_design = (tilt - model.limits.q_upper[3]).max(beta + MIN_UPPER_EDGE_DEG.to_radians());
        if p_design >= std::f64::consts::FRAC_PI_2 {
            return Err(PlanError::TrayGeometry {
                problem: format!(
                    "the nozzle cannot point its jet forward and down: its flattest pitch is {:.0}° \
                     below the horizontal",
                    p_design.to_degrees()
                ),
            });
        }

        // The nozzle height: the design height, or higher where the arm cannot sweep there.
        let raises = (RAISE_MAX_M / RAISE_STEP_M).round() as usize;
        let heights: Vec<f64> = (0..=raises)
            .map(|k| rim + NOZZLE_ABOVE_RIM_M + k as f64 * RAISE_STEP_M)
            .collect();
        // One layout per lowest nozzle height tried: the design height first.
        let layout = |first: usize| -> Result<Layout, PlanError> {
            let (z_n, (lo, hi)) = heights[first..]
                .iter()
                .find_map(|&z| {
                    reach_interval(model, z - base.z, p_design - tilt)
                        .filter(|(lo, hi)| hi - lo > 2.0 * REACH_MARGIN_M)
                        .map(|reach| (z, reach))
                })
                .ok_or_else(|| PlanError::TrayGeometry {
                    problem: format!(
                        "the arm cannot hold the nozzle {:.2}–{:.2} m above the ground with the jet \
                         {:.0}° below the horizontal",
                        heights[0],
                        heights[heights.len() - 1],
                        p_design.to_degrees()
                    ),
                })?;
            let footprint = cone_footprint(z_n - tray.liquid_z(), p_design, cone);

            // The standoff: the first footprint at the near rim, the nozzle at the dead zone's edge.
            let d_turret = r_in + footprint.near_m + lo + REACH_MARGIN_M;
            let centre_of = |d: f64| base.y + (d * d - base.x * base.x).max(0.0).sqrt();
            let circle = Footprint::Circle { radius: r_out };
            let mut standoff = centre_of(d_turret) - r_out;
            let mut path = None;
            for _ in 0..40 {
                let cfg = super::ChassisPathConfig {
                    standoff_m: standoff,
                    ..config.chassis
                };
                match cfg.build_path(&circle, &model.chassis) {
                    Ok(p) => {
                        path = Some(p);
                        break;
                    }
                    Err(PlanError::Clearance {
                        clearance_m,
                        min_clearance_m,
                        ..
                    }) => standoff += (min_clearance_m - clearance_m).max(0.0) + 0.005,
                    Err(e) => return Err(e),
                }
            }
            let path = path.ok_or(PlanError::TrayGeometry {
                problem: "no standoff keeps the chassis clear of the tray".into(),
            })?;

            // The station: abeam the tray on side 1 (the −y side), the tray on the chassis' left.
            let s_station = path.sides[0].s_mid();
            let pt = path.at(s_station);
            let station = ChassisReference {
                t: 0.0,
                s: s_station,
                x: pt.x,
                y: pt.y,
                phi: pt.heading,
                ..ChassisReference::default()
            };
            let (sp, cp) = pt.heading.sin_cos();
            let local = Vector3::new(-(cp * pt.x + sp * pt.y), sp * pt.x - cp * pt.y, 0.0) - base;
            let theta_c = local.y.atan2(local.x);
            let d = local.x.hypot(local.y);

            let heights: Vec<f64> = heights.iter().copied().filter(|&z| z >= z_n).collect();
            let shapes = design_sweeps(
                model,
                &SweepInputs {
                    d,
                    r_in,
                    base_z: base.z,
                    liquid_z: tray.liquid_z(),
                    heights,
                    pitch: p_design,
                    tilt,
                    theta_c,
                    cone: *cone,
                },
            )?;
            let far_rim_reached = shapes.last().is_some_and(|s| s.band[1] >= d + r_in - 1e-9);

            Ok(Layout {
                z_n,
                reach: [lo, hi],
                footprint,
                path,
                station,
                d,
                shapes,
                far_rim_reached,
            })
        };
        // The lowest nozzle whose sweeps, at the scenario's speeds, leave the discharge time
        // for Stage II's look and a spray ([`STAGE2_RESERVE_S`]); else the quickest layout.
        let budget = discharge_s - STAGE2_RESERVE_S;
        let mut best: Option<(f64, Layout)> = None;
        for first in 0..heights.len() {
            let candidate = match layout(first) {
                Ok(l) => l,
                Err(e) if best.is_none() && first + 1 == heights.len() => return Err(e),
                Err(e) if best.is_none() && !matches!(e, PlanError::TrayGeometry { .. }) => {
                    return Err(e)
                }
                Err(_) => continue,
            };
            let (sweeps, _) = time_sweeps(model, config, &candidate.shapes, 1.0, None);
            let duration = sweeps.last().map_or(0.0, |s| s.t_end);
            let fits = duration <= budget;
            if best.as_ref().is_none_or(|(t, _)| duration < *t) {
                best = Some((duration, candidate));
            }
            if fits {
                break;
            }
        }
        let Some((_, chosen)) = best else {
            return Err(PlanError::TrayGeometry {
                problem: "no nozzle height lets the arm sweep the tray".into(),
            });
        };
        let Layout {
            z_n,
            reach: [lo, hi],
            footprint,
            path,
            station,
            d,
            shapes,
            far_rim_reached,
        } = chosen;
        let s_station = station.s;

        let areas: Vec<f64> = shapes
            .iter()
            .map(|sh| band_area(sh.band, d, r_in))
            .collect();
        let at = |scale: f64| -> Result<TrayPlan, PlanError> {
            let (fastest, turns) = time_sweeps(model, config, &shapes, scale, None);
            let dwell = equal_dose_dwell(&fastest, &turns, &areas, budget);
            let (sweeps, turns) = time_sweeps(model, config, &shapes, scale, Some(&dwell));
            let t_end = sweeps.last().map_or(0.0, |s| s.t_end);
            let landmark = |name: &str, t: f64| Landmark {
                name: name.into(),
                s: s_station,
                t,
                x: station.x,
                y: station.y,
                phi: station.phi,
            };
            let mut plan = TrayPlan {
                config: *config,
                time_scale: scale,
                nozzle_speed_mps: config.pass.speed_mps * scale,
                slowed_by: None,
                path: path.clone(),
                station,
                standoff_m: path.standoff,
                turret_to_centre_m: d,
                nozzle_height_m: z_n,
                reach_m: [lo, hi],
                footprint,
                q_carry: sweeps[0].q,
                sweeps,
                far_rim_reached,
                coverage: 0.0,
                k: [landmark("K1", 0.0), landmark("K2", t_end)],
                check: PlanCheck::default(),
                turns,
            };
            plan.check = plan.verify(model, rim)?;
            Ok(plan)
        };
        let (mut plan, slowed_by) = super::stage1::time_scaled(at)?;
        plan.slowed_by = slowed_by;
        plan.coverage = plan.coverage_of(model, fire, cone);
        Ok(plan)
    }

    pub fn duration(&self) -> f64 {
        self.k[1].t
    }

    /// The chassis at rest at the station.
    pub fn chassis_reference(&self, t: f64) -> ChassisReference {
        ChassisReference { t, ..self.station }
    }

    /// Which part of the plan is active: the sweeps (with the moves between them) are side
    /// 1's pass; before and after, the arm holds.
    pub fn phase(&self, t: f64) -> ArmPhase {
        if t >= 0.0 && t <= self.duration() {
            ArmPhase::Pass(1)
        } else {
            ArmPhase::Carry
        }
    }

    /// The arm reference at time t (joint space: the chassis is at rest).
    pub fn arm_reference(&self, t: f64) -> ArmSample {
        let joint = if t <= 0.0 {
            JointReference::hold(self.q_carry)
        } else if t >= self.duration() {
            JointReference::hold(self.q_end())
        } else {
            let k = self
                .sweeps
                .iter()
                .position(|s| t < s.t_end)
                .unwrap_or(self.sweeps.len() - 1);
            let sweep = &self.sweeps[k];
            if t >= sweep.t_start {
                sweep.at(t)
            } else {
                // Before sweep k (k ≥ 1): the move from sweep k − 1's end.
                self.turns[k - 1].at(t)
            }
        };
        ArmSample {
            phase: self.phase(t),
            joint,
            nozzle_target: None,
        }
    }

    /// The arm's pose when the sweeps end.
    pub fn q_end(&self) -> Vector4<f64> {
        self.sweeps.last().map_or(self.q_carry, Sweep::q_end)
    }

    /// The nozzle's world position and spray axis for joint angles `q` at the station.
    fn nozzle_world(&self, model: &RobotModel, q: &Vector4<f64>) -> (Point3<f64>, Vector3<f64>) {
        let base = Vector3::from(model.chassis.arm_base);
        let s = &self.station;
        let (sin, cos) = s.phi.sin_cos();
        let yaw = |v: Vector3<f64>| Vector3::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y, v.z);
        let pose = model.nozzle_pose(q);
        let p = Vector3::new(s.x, s.y, 0.0) + yaw(base + pose.translation.vector);
        (Point3::from(p), yaw(pose.rotation * Vector3::x()))
    }

    /// Samples the plan every [`CHECK_STEP_S`] and at every seam: joint limits, rated speeds,
    /// the effort of perfect tracking, the nozzle's speed, and P above the rim.
    fn verify(&self, model: &RobotModel, rim_z: f64) -> Result<PlanCheck, PlanError> {
        let dynamics = self.config.dynamics(model);
        let n = (self.duration() / CHECK_STEP_S).ceil() as usize;
        let mut times: Vec<f64> = (0..=n)
            .map(|i| (i as f64 * CHECK_STEP_S).min(self.duration()))
            .collect();
        for s in &self.sweeps {
            times.extend([s.t_start, s.t_end]);
        }
        let mut check = PlanCheck {
            samples: times.len(),
            ..PlanCheck::default()
        };
        let v_max = self.nozzle_speed_mps;
        for &t in &times {
            let j = self.arm_reference(t).joint;
            let (p, _) = self.nozzle_world(model, &j.q);
            let at = || format!("{} at t = {t:.3} s", ArmPhase::Pass(1));
            model.limits.check(&j.q).map_err(|source| {
                PlanError::from(crate::robot::Unreachable {
                    name: at(),
                    x: p.x,
                    y: p.y,
                    z: p.z,
                    source,
                })
            })?;
            if p.z < rim_z + MIN_RIM_CLEARANCE_M {
                return Err(PlanError::TrayGeometry {
                    problem: format!(
                        "{}: the nozzle comes down to {:.3} m, less than {MIN_RIM_CLEARANCE_M} m \
                         above the rim",
                        at(),
                        p.z
                    ),
                });
            }
            check.joint_rates(model, &j, at, || p.coords)?;
            let speed = (model.geometry.jacobian(&j.q) * j.qd).norm();
            if speed > v_max * (1.0 + 1e-6) + 1e-9 {
                return Err(PlanError::NozzleSpeed {
                    at: at(),
                    value: speed,
                    limit: v_max,
                });
            }
            check.joint_torques(model, &dynamics, &j, at)?;
        }
        Ok(check)
    }

    /// The share of the tray's cells that some ray of the cone strikes first during the
    /// sweeps, sampled every [`COVERAGE_STEP_S`] (parry ray casts on the fire's parts).
    fn coverage_of(&self, model: &RobotModel, fire: &TestFire, cone: &Cone) -> f64 {
        let cells = fire.cell_count();
        if cells == 0 {
            return 0.0;
        }
        let mut hit = vec![false; cells];
        let n = (self.duration() / COVERAGE_STEP_S).ceil() as usize;
        for i in 0..=n {
            let t = (i as f64 * COVERAGE_STEP_S).min(self.duration());
            let q = self.arm_reference(t).joint.q;
            let (origin, axis) = self.nozzle_world(model, &q);
            let axis = Unit::new_normalize(axis);
            let across = Unit::new_normalize(axis.cross(&Vector3::z()));
            let up = Unit::new_normalize(across.cross(&axis));
            for (ring, &count) in COVERAGE_RAYS.iter().enumerate() {
                let theta = cone.half_angle_rad * ring as f64 / (COVERAGE_RAYS.len() - 1) as f64;
                for k in 0..count {
                    let a = std::f64::consts::TAU * k as f64 / count as f64;
                    let dir = Unit::new_normalize(
                        axis.into_inner() * theta.cos()
                            + (up.into_inner() * a.cos() + across.into_inner() * a.sin())
                                * theta.sin(),
                    );
                    if let Some(h) = fire.cast_ray(&origin, &dir, cone.range_m) {
                        if let HitTarget::Cell(c) = h.target {
                            hit[c] = true;
                        }
                    }
                }
            }
        }
        hit.iter().filter(|h| **h).count() as f64 / cells as f64
    }
}

struct SweepInputs {
    /// Turret axis to tray centre (m).
    d: f64,
    r_in: f64,
    /// Heights of frame {0} and of the liquid above the ground (m).
    base_z: f64,
    liquid_z: f64,
    /// The nozzle heights a sweep may use, lowest (preferred) first (m).
    heights: Vec<f64>,
    /// Jet pitch below the horizontal (rad).
    pitch: f64,
    tilt: f64,
    /// Direction of the tray's centre in frame {0}.
    theta_c: f64,
    cone: Cone,
}

/// The tray's half-angle seen from the turret at distance ρ from it (0 off the tray).
fn chord_half_angle(rho: f64, d: f64, r: f64) -> f64 {
    if rho <= 0.0 || rho < d - r || rho > d + r {
        return 0.0;
    }
    ((rho * rho + d * d - r * r) / (2.0 * rho * d))
        .clamp(-1.0, 1.0)
        .acos()
}

/// A nozzle height (m), the arm's radial reach there (m, none if it cannot reach), and the
/// cone's footprint on the liquid from there.
type HeightChoice = (f64, Option<(f64, f64)>, ConeFootprint);

/// The sweeps' bands from the near rim outwards, each with the lowest nozzle (from the design
/// height up) that puts its footprint's near edge where the band must start with P inside the
/// arm's reach.
fn design_sweeps(model: &RobotModel, s: &SweepInputs) -> Result<Vec<SweepShape>, PlanError> {
    let far_rim = s.d + s.r_in;
    let mut e = s.d - s.r_in;
    let mut out: Vec<SweepShape> = Vec::new();
    // Reach and footprint at each height, computed once.
    let at_height: Vec<HeightChoice> = s
        .heights
        .iter()
        .map(|&z| {
            let reach = reach_interval(model, z - s.base_z, s.pitch - s.tilt)
                .map(|(lo, hi)| (lo + REACH_MARGIN_M, hi - REACH_MARGIN_M))
                .filter(|(lo, hi)| hi >= lo);
            (z, reach, cone_footprint(z - s.liquid_z, s.pitch, &s.cone))
        })
        .collect();
    while out.len() < MAX_SWEEPS {
        let mut choice = None;
        let mut farthest: Option<(f64, f64, ConeFootprint)> = None;
        for &(z, reach, fp) in &at_height {
            let Some((lo, hi)) = reach else {
                continue;
            };
            let r = e - fp.near_m;
            if r <= hi {
                choice = Some((z, r.max(lo), fp));
                break;
            }
            if farthest.is_none_or(|(_, r0, f0)| hi + fp.far_m > r0 + f0.far_m) {
                farthest = Some((z, hi, fp));
            }
        }
        let last_resort = choice.is_none();
        let Some((z, radius, fp)) = choice.or(farthest) else {
            return Err(PlanError::TrayGeometry {
                problem: format!(
                    "the arm cannot sweep the jet {:.0}° below the horizontal at any height from \
                     {:.2} to {:.2} m",
                    s.pitch.to_degrees(),
                    s.heights[0],
                    s.heights[s.heights.len() - 1]
                ),
            });
        };
        let band = [radius + fp.near_m, radius + fp.far_m];
        let progressed = out.last().is_none_or(|prev| band[1] > prev.band[1] + 1e-6);
        if !progressed {
            break;
        }
        let half_angle = (0..=50)
            .map(|k| chord_half_angle(band[0] + (band[1] - band[0]) * k as f64 / 50.0, s.d, s.r_in))
            .fold(0.0, f64::max);
        let z0 = z - s.base_z;
        let q = model
            .ik(&Vector3::new(radius, 0.0, z0), s.pitch - s.tilt)
            .map_err(|source| crate::robot::Unreachable {
                name: format!("tray sweep {} (frame {{0}})", out.len() + 1),
                x: radius,
                y: 0.0,
                z: z0,
                source,
            })?;
        out.push(SweepShape {
            pitch: s.pitch,
            height: z,
            radius,
            band,
            half_angle,
            q,
        });
        if band[1] >= far_rim || last_resort {
            break;
        }
        e = band[0] + fp.length_m() * (1.0 - BAND_OVERLAP);
    }
    // Every sweep swings across the tray around its centre's direction.
    for shape in &mut out {
        shape.q[0] = s.theta_c;
    }
    Ok(out)
}

/// The tray's area inside a radial band [ρ0, ρ1] around the turret, `d` from the tray's
/// centre (m²): ∫ 2ρ·α(ρ) dρ with α the chord's half-angle.
fn band_area(band: [f64; 2], d: f64, r: f64) -> f64 {
    const STEPS: usize = 64;
    let h = (band[1] - band[0]).max(0.0) / STEPS as f64;
    (0..STEPS)
        .map(|k| {
            let rho = band[0] + (k as f64 + 0.5) * h;
            2.0 * rho * chord_half_angle(rho, d, r) * h
        })
        .sum()
}

/// How long each sweep lasts so that every band takes the same dose per square metre, as far
/// as the time before Stage II allows: a sweep runs no faster than its fastest timing, and
/// the far bands, whose footprints are larger and move faster, are swept more slowly. An
/// operator dwells on the far part of a pool the same way. Returns each sweep's duration (s);
/// the fastest timings when even those leave no time to spare.
fn equal_dose_dwell(fastest: &[Sweep], turns: &[Quintic], areas: &[f64], budget: f64) -> Vec<f64> {
    let min: Vec<f64> = fastest.iter().map(|s| s.t_end - s.t_start).collect();
    let turning: f64 = turns.iter().map(|q| q.duration).sum();
    let available = budget - turning;
    let at = |c: f64| -> Vec<f64> { min.iter().zip(areas).map(|(&m, &a)| m.max(c * a)).collect() };
    if available <= min.iter().sum::<f64>() {
        return min;
    }
    // Σ max(min_k, c·A_k) rises with c: bisect c until the sweeps fill the time.
    let c_max = available / areas.iter().cloned().fold(f64::MIN_POSITIVE, f64::max);
    let (c, _) = bisect(0.0, c_max, |c| at(c).iter().sum::<f64>() > available);
    at(c)
}

/// The bracket [lo, hi] around where `above(x)` turns true, false at `lo` and true at `hi`
/// (a predicate that does so once in the interval), after 60 halvings.
fn bisect(mut lo: f64, mut hi: f64, above: impl Fn(f64) -> bool) -> (f64, f64) {
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if above(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo, hi)
}

/// Times the sweeps at `scale` of the scenario's nozzle speed (accelerations × scale²), with
/// the moves between them; `dwell`, if given, slows each sweep to last that long (never
/// faster than its fastest timing).
fn time_sweeps(
    model: &RobotModel,
    config: &Stage1Config,
    shapes: &[SweepShape],
    scale: f64,
    dwell: Option<&[f64]>,
) -> (Vec<Sweep>, Vec<Quintic>) {
    let v_n = config.pass.speed_mps * scale;
    let accel = SWEEP_ACCEL_MPS2 * scale * scale;
    let qd_max = model.limits.qd_max;
    let mut t = 0.0;
    let mut sweeps: Vec<Sweep> = Vec::with_capacity(shapes.len());
    let mut turns = Vec::new();
    for (k, shape) in shapes.iter().enumerate() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let theta1 = [
            shape.q[0] - sign * shape.half_angle,
            shape.q[0] + sign * shape.half_angle,
        ];
        let mut q = shape.q;
        q[0] = theta1[0];
        if let Some(prev) = sweeps.last() {
            let from = prev.q_end();
            // A rest-to-rest quintic is q0 + Δq σ(τ), σ' peaking at 15/8 of its mean; P's
            // speed is |J(q) Δq| σ', its largest |J Δq| sampled along the move (1 % kept).
            let dq = q - from;
            let by_joint = (0..4)
                .map(|i| 1.875 * dq[i].abs() / (qd_max[i] * scale))
                .fold(0.0, f64::max);
            let path_rate = (0..=TURN_SAMPLES)
                .map(|k| {
                    let sigma = k as f64 / TURN_SAMPLES as f64;
                    (model.geometry.jacobian(&(from + sigma * dq)) * dq).norm()
                })
                .fold(0.0, f64::max);
            let by_nozzle = 1.01 * 1.875 * path_rate / v_n;
            let duration = (TURN_MIN_S / scale).max(by_joint).max(by_nozzle);
            turns.push(Quintic::new(
                t,
                t + duration,
                &JointReference::hold(from),
                &JointReference::hold(q),
            ));
            t += duration;
        }
        let travel = (theta1[1] - theta1[0]).abs();
        let r = model.geometry.nozzle_rz(&q).0.max(1e-3);
        let omega_max = (v_n / r).min(qd_max[0]);
        let alpha = accel / r;
        // Two sin² ramps to ω cover 2ω²/α; a short sweep never reaches ω_max.
        let fastest = omega_max.min((0.5 * alpha * travel).sqrt()).max(1e-9);
        let profile_at = |omega: f64| {
            SpeedProfile::new(
                omega,
                alpha,
                (travel - 2.0 * omega * omega / alpha).max(0.0),
                true,
            )
        };
        let mut omega = fastest;
        if let Some(target) = dwell.and_then(|d| d.get(k)).copied() {
            if travel > 0.0 && profile_at(fastest).duration() < target {
                // The duration falls as ω rises up to the fastest: bisect for the target.
                let (_, hi) = bisect(1e-6 * fastest, fastest, |w| {
                    profile_at(w).duration() <= target
                });
                omega = hi;
            }
        }
        let profile = profile_at(omega);
        let duration = if travel > 0.0 {
            profile.duration()
        } else {
            0.0
        };
        sweeps.push(Sweep {
            pitch_deg: shape.pitch.to_degrees(),
            height_m: shape.height,
            radius_m: shape.radius,
            band_m: shape.band,
            theta1,
            t_start: t,
            t_end: t + duration,
            q,
            profile,
        });
        t += duration;
    }
    (sweeps, turns)
}

impl TrayPlan {
    /// A one-line account of the design for reports and logs.
    pub fn summary(&self) -> String {
        format!(
            "{} sweep(s) from one station {:.2} m off the wall (turret {:.2} m from the centre), \
             nozzle {:.2}…{:.2} m high, jet {:.0}° below the horizontal; the cone reaches \
             {:.0} % of the surface{}",
            self.sweeps.len(),
            self.standoff_m,
            self.turret_to_centre_m,
            self.nozzle_height_m,
            self.sweeps.last().map_or(0.0, |s| s.height_m),
            self.sweeps.first().map_or(0.0, |s| s.pitch_deg),
            100.0 * self.coverage,
            if self.far_rim_reached {
                ""
            } else {
                " (the far rim is beyond the arm's reach and the jet's throw)"
            }
        )
    }
}

/// `IkError` is kept in the signature of the shared interface ([`super::AttackPlan`]); the
/// tray plan's references are joint-space and never fail.
pub(crate) fn never_fails(sample: ArmSample) -> Result<ArmSample, IkError> {
    Ok(sample)
}
