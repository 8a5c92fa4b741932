//! What a slip model was identified on, and whether a mission still matches it.
//!
//! The ICR slip model ([`crate::control::SlipModel`]) is fitted on the Rapier plant for one
//! robot: its masses and inertias (which set the track loads and the friction's
//! regularisation), its track geometry (where the stations are), the arm's carry pose (where
//! the centre of mass is) and the plant's track and step settings. `firetwin identify-slip`
//! writes all of them into the slip file ([`IdentifiedOn`]), with the ground friction and
//! payload range the model was checked over ([`IdentifiedRange`]). Before a mission's Rapier
//! plant is built, [`warn_if_stale`] compares them with the mission's and warns once per
//! command and per finding (stderr), naming what changed; the mission runs on (a stale model
//! is a weaker feed-forward, not a wrong input: the feedback answers what it misses).
//!
//! # Tolerances
//! * URDF and plant values: equal to 1e-9 relative. They are read from the same decimal text
//!   the identification read, so any edit shows.
//! * The whole robot's centre of mass in the carry pose: [`COM_TOLERANCE_M`]. Steady circles
//!   see the arm only through it (and through the link values compared above); the carry
//!   pose's joint angles themselves are recorded but not compared, so that two plans whose
//!   carry poses put the mass in the same place share one model.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::config::{ArmMode, PlantConfig};
use crate::robot::inertia::RigidInertia;
use crate::robot::model::link_inertia;
use crate::robot::{coords, RobotModel};

/// How far the whole robot's centre of mass in the carry pose may move before the slip model
/// counts as stale (m). A sideways shift δ of the centre of mass moves the track ICRs by
/// about δ (the loads follow it), hence the model's belt speeds by w·δ: 2 mm at the grid's
/// largest yaw rate (≈ 1.6 rad/s) is ≈ 3 mm/s, the fit's own rms belt residual.
pub const COM_TOLERANCE_M: f64 = 0.002;

/// Relative tolerance of the recorded URDF and plant values.
const VALUE_RTOL: f64 = 1e-9;

/// One URDF link's inertial, in its link frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkDigest {
    pub mass_kg: f64,
    pub com_m: [f64; 3],
    /// About the centre of mass, link axes: ixx, iyy, izz, ixy, ixz, iyz.
    pub inertia_kgm2: [f64; 6],
}

/// The tracks as the URDF draws them (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackDigest {
    pub gauge_m: f64,
    pub length_m: f64,
    pub width_m: f64,
    pub height_m: f64,
}

/// The arm's carry pose and the whole robot (no payload) in it, chassis frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarryDigest {
    /// Paper coordinates θ1..θ4.
    pub q_rad: [f64; 4],
    pub mass_kg: f64,
    pub com_m: [f64; 3],
}

/// The plant settings the track forces depend on (`[plant]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantDigest {
    pub control_period_s: f64,
    pub substeps: u32,
    pub solver_iterations: u32,
    pub gravity_mps2: f64,
    pub track_max_accel_mps2: f64,
    pub track_max_force_n: f64,
    pub road_wheels_per_track: u32,
    pub road_wheel_radius_m: f64,
    pub track_belt_mass_kg: f64,
    pub arm: ArmMode,
}

/// The ground friction and payload the model was checked over, and how well it predicts at
/// the ends of that range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifiedRange {
    /// Track–ground friction coefficient, [low, high].
    pub ground_friction: [f64; 2],
    /// Point mass at the nozzle (kg), [low, high].
    pub payload_kg: [f64; 2],
    /// The model's errors on check circles at each end of the range.
    #[serde(default)]
    pub checks: Vec<RangeCheck>,
}

/// The model's prediction errors on steady circles driven at one end of the range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeCheck {
    pub ground_friction: f64,
    pub payload_kg: f64,
    pub circles: usize,
    /// Largest error of the predicted sideways speed (m/s).
    pub lateral_max_mps: f64,
    /// Largest error of the predicted belt speeds (m/s).
    pub belt_max_mps: f64,
}

/// The robot and plant a slip model was identified on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifiedOn {
    /// The URDF as the identification named it (for people; not compared).
    pub urdf: String,
    pub payload_kg: f64,
    pub ground_friction: f64,
    pub tracks: TrackDigest,
    pub carry: CarryDigest,
    pub plant: PlantDigest,
    pub range: IdentifiedRange,
    /// Every URDF link by name.
    pub links: BTreeMap<String, LinkDigest>,
}

fn link_digest(link: &urdf_rs::Link) -> LinkDigest {
    let i = link_inertia(link);
    let m = &i.inertia;
    LinkDigest {
        mass_kg: i.mass,
        com_m: [i.com.x, i.com.y, i.com.z],
        inertia_kgm2: [
            m[(0, 0)],
            m[(1, 1)],
            m[(2, 2)],
            m[(0, 1)],
            m[(0, 2)],
            m[(1, 2)],
        ],
    }
}

/// The whole robot (no payload) with the arm at `q` (paper coordinates), chassis frame.
pub fn robot_inertia(model: &RobotModel, q: &Vector4<f64>) -> RigidInertia {
    let u = coords::to_urdf(q);
    let values: BTreeMap<&str, f64> = crate::robot::model::ARM_JOINTS
        .iter()
        .zip(u.iter())
        .map(|(n, v)| (*n, *v))
        .collect();
    let poses = model.link_poses(&values);
    model.urdf.links.iter().fold(RigidInertia::ZERO, |acc, l| {
        acc.combined(&link_inertia(l).transformed(&poses[&l.name]))
    })
}

impl IdentifiedOn {
    /// What a model identified on `model` and `config` with the arm at `q_carry` depends on;
    /// `range` as checked.
    pub fn new(
        model: &RobotModel,
        config: &PlantConfig,
        q_carry: &Vector4<f64>,
        range: IdentifiedRange,
    ) -> Self {
        let c = &model.chassis;
        let whole = robot_inertia(model, q_carry);
        Self {
            urdf: model.source.display().to_string(),
            payload_kg: config.payload_kg,
            ground_friction: config.ground_friction,
            tracks: TrackDigest {
                gauge_m: c.track_gauge,
                length_m: c.track_length,
                width_m: c.track_width,
                height_m: c.track_height,
            },
            carry: CarryDigest {
                q_rad: [q_carry[0], q_carry[1], q_carry[2], q_carry[3]],
                mass_kg: whole.mass,
                com_m: [whole.com.x, whole.com.y, whole.com.z],
            },
            plant: PlantDigest {
                control_period_s: config.control_period_s,
                substeps: config.substeps,
                solver_iterations: config.solver_iterations,
                gravity_mps2: config.gravity_mps2,
                track_max_accel_mps2: config.track_max_accel_mps2,
                track_max_force_n: config.track_max_force_n,
                road_wheels_per_track: config.road_wheels_per_track,
                road_wheel_radius_m: config.road_wheel_radius_m,
                track_belt_mass_kg: config.track_belt_mass_kg,
                arm: config.arm,
            },
            range,
            links: model
                .urdf
                .links
                .iter()
                .map(|l| (l.name.clone(), link_digest(l)))
                .collect(),
        }
    }

    /// What differs between this record and `now` (another record of the robot a mission
    /// runs), each as (field, "field identified → now"). The range and the payload and
    /// friction the record was made at are not compared here (see
    /// [`IdentifiedOn::outside_range`]).
    pub fn changes(&self, now: &IdentifiedOn) -> Vec<(String, String)> {
        let mut out = Vec::new();
        let same = |a: f64, b: f64| (a - b).abs() <= VALUE_RTOL * a.abs().max(b.abs());
        let num = |out: &mut Vec<(String, String)>, field: String, a: f64, b: f64| {
            if !same(a, b) {
                let text = format!("{field} {a} → {b}");
                out.push((field, text));
            }
        };
        for (name, a) in &self.links {
            let Some(b) = now.links.get(name) else {
                out.push((format!("link {name}"), format!("link {name} removed")));
                continue;
            };
            num(
                &mut out,
                format!("link {name} mass_kg"),
                a.mass_kg,
                b.mass_kg,
            );
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                num(
                    &mut out,
                    format!("link {name} inertial origin {axis} (m)"),
                    a.com_m[k],
                    b.com_m[k],
                );
            }
            for (k, term) in ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"]
                .iter()
                .enumerate()
            {
                num(
                    &mut out,
                    format!("link {name} inertia {term} (kg·m²)"),
                    a.inertia_kgm2[k],
                    b.inertia_kgm2[k],
                );
            }
        }
        for name in now.links.keys().filter(|n| !self.links.contains_key(*n)) {
            out.push((format!("link {name}"), format!("link {name} added")));
        }
        let (a, b) = (&self.tracks, &now.tracks);
        for (field, x, y) in [
            ("track gauge_m", a.gauge_m, b.gauge_m),
            ("track length_m", a.length_m, b.length_m),
            ("track width_m", a.width_m, b.width_m),
            ("track height_m", a.height_m, b.height_m),
        ] {
            num(&mut out, field.to_string(), x, y);
        }
        let shift = Vector3::from(self.carry.com_m) - Vector3::from(now.carry.com_m);
        if shift.norm() > COM_TOLERANCE_M {
            let f = |v: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2]);
            out.push((
                "centre of mass in the carry pose".to_string(),
                format!(
                "centre of mass in the carry pose {} → {} m (moved {:.1} mm; carry pose {} → {} rad)",
                f(self.carry.com_m),
                f(now.carry.com_m),
                1e3 * shift.norm(),
                fmt_q(&self.carry.q_rad),
                fmt_q(&now.carry.q_rad),
            ),
            ));
        }
        let (a, b) = (&self.plant, &now.plant);
        for (field, x, y) in [
            (
                "plant.control_period_s",
                a.control_period_s,
                b.control_period_s,
            ),
            ("plant.substeps", a.substeps as f64, b.substeps as f64),
            (
                "plant.solver_iterations",
                a.solver_iterations as f64,
                b.solver_iterations as f64,
            ),
            ("plant.gravity_mps2", a.gravity_mps2, b.gravity_mps2),
            (
                "plant.track_max_accel_mps2",
                a.track_max_accel_mps2,
                b.track_max_accel_mps2,
            ),
            (
                "plant.track_max_force_n",
                a.track_max_force_n,
                b.track_max_force_n,
            ),
            (
                "plant.road_wheels_per_track",
                a.road_wheels_per_track as f64,
                b.road_wheels_per_track as f64,
            ),
            (
                "plant.road_wheel_radius_m",
                a.road_wheel_radius_m,
                b.road_wheel_radius_m,
            ),
            (
                "plant.track_belt_mass_kg",
                a.track_belt_mass_kg,
                b.track_belt_mass_kg,
            ),
        ] {
            num(&mut out, field.to_string(), x, y);
        }
        if a.arm != b.arm {
            out.push((
                "plant.arm".to_string(),
                format!("plant.arm {:?} → {:?}", a.arm, b.arm),
            ));
        }
        out
    }

    /// The mission inputs outside the range the model was checked over: the ground's
    /// friction, each friction patch's, and the payload.
    pub fn outside_range(&self, config: &PlantConfig) -> Vec<(String, String)> {
        let r = &self.range;
        let inside = |v: f64, [lo, hi]: [f64; 2]| v >= lo - 1e-9 && v <= hi + 1e-9;
        let mut out = Vec::new();
        if !inside(config.ground_friction, r.ground_friction) {
            out.push((
                "plant.ground_friction".to_string(),
                format!(
                    "plant.ground_friction {} is outside the identified {}–{}",
                    config.ground_friction, r.ground_friction[0], r.ground_friction[1]
                ),
            ));
        }
        for (i, p) in config.friction_patches.iter().enumerate() {
            if !inside(p.friction, r.ground_friction) {
                out.push((
                    "plant.friction_patches".to_string(),
                    format!(
                        "plant.friction_patches[{i}].friction {} is outside the identified {}–{}",
                        p.friction, r.ground_friction[0], r.ground_friction[1]
                    ),
                ));
            }
        }
        if !inside(config.payload_kg, r.payload_kg) {
            out.push((
                "robot.payload_kg".to_string(),
                format!(
                    "robot.payload_kg {} is outside the identified {}–{} kg",
                    config.payload_kg, r.payload_kg[0], r.payload_kg[1]
                ),
            ));
        }
        out
    }
}

fn fmt_q(q: &[f64; 4]) -> String {
    format!("[{:.3}, {:.3}, {:.3}, {:.3}]", q[0], q[1], q[2], q[3])
}

/// Compares the slip file at `slip_path` with the robot `model` and plant `config` a mission
/// runs with the arm carried at `q_carry`: one `(key, message)` per finding, the key naming
/// the file and the fields (not their values), the message ready to print. Empty when they
/// match and the mission's friction and payload lie inside the identified range.
pub fn findings(
    slip_path: &Path,
    model: &RobotModel,
    config: &PlantConfig,
    q_carry: &Vector4<f64>,
) -> Vec<(String, String)> {
    let file = slip_path.display();
    let record = std::fs::read_to_string(slip_path)
        .map_err(|e| e.to_string())
        .and_then(|t| toml::from_str::<super::identify::SlipFile>(&t).map_err(|e| e.to_string()));
    let record = match record {
        Ok(f) => f.identified_on,
        Err(e) => {
            return vec![(
                format!("{file} unreadable"),
                format!("slip model {file} cannot be read: {e}"),
            )]
        }
    };
    let Some(record) = record else {
        return vec![(
            format!("{file} unrecorded"),
            format!(
                "slip model {file} records no robot it was identified on (it predates that \
                 record), so its coefficients may belong to another robot; rerun `firetwin \
                 identify-slip SCENARIO --out {file}`"
            ),
        )];
    };
    let now = IdentifiedOn::new(model, config, q_carry, record.range.clone());
    let mut out = Vec::new();
    let changes = record.changes(&now);
    if !changes.is_empty() {
        let fields: Vec<&str> = changes.iter().map(|(f, _)| f.as_str()).collect();
        let texts: Vec<&str> = changes.iter().map(|(_, t)| t.as_str()).collect();
        out.push((
            format!("{file} robot: {}", fields.join(", ")),
            format!(
                "slip model {file} was identified on another robot than {} has: {}. The \
                 controllers use its coefficients anyway; rerun `firetwin identify-slip \
                 SCENARIO --out FILE` for this robot (its 56 steady circles take a few seconds)",
                model.source.display(),
                texts.join("; ")
            ),
        ));
    }
    let outside = record.outside_range(config);
    if !outside.is_empty() {
        let fields: Vec<&str> = outside.iter().map(|(f, _)| f.as_str()).collect();
        let texts: Vec<&str> = outside.iter().map(|(_, t)| t.as_str()).collect();
        out.push((
            format!("{file} range: {}", fields.join(", ")),
            format!(
                "slip model {file}: {}; its coefficients are extrapolated there",
                texts.join("; ")
            ),
        ));
    }
    out
}

/// Findings already printed by this process: a command warns once per finding.
static WARNED: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// Prints `message` on stderr as a warning unless this process printed one with the same
/// `key` before. Returns whether it printed.
pub fn warn_once(key: &str, message: &str) -> bool {
    once("warning", key, message)
}

/// [`warn_once`] for what is not a problem but costs time (a sweep re-identifying).
pub fn note_once(key: &str, message: &str) -> bool {
    once("note", key, message)
}

fn once(kind: &str, key: &str, message: &str) -> bool {
    let mut warned = WARNED.lock().unwrap_or_else(|e| e.into_inner());
    if warned.iter().any(|k| k == key) {
        return false;
    }
    warned.push(key.to_string());
    eprintln!("{kind}: {message}");
    true
}

/// [`findings`], each printed once per process: the variants of a sweep, the scenarios of a
/// check and the trials of a run share one warning per finding.
pub fn warn_if_stale(
    slip_path: &Path,
    model: &RobotModel,
    config: &PlantConfig,
    q_carry: &Vector4<f64>,
) {
    for (key, message) in findings(slip_path, model, config, q_carry) {
        warn_once(&key, &message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record() -> IdentifiedOn {
        let model = RobotModel::load("urdf/fire_manipulator.urdf").expect("shipped URDF");
        let range = IdentifiedRange {
            ground_friction: [0.6, 0.8],
            payload_kg: [0.0, 3.0],
            checks: Vec::new(),
        };
        let q = Vector4::new(1.57, 1.79, -0.30, -1.40);
        IdentifiedOn::new(&model, &PlantConfig::default(), &q, range)
    }

    #[test]
    fn the_centre_of_mass_moves_within_its_tolerance_without_a_change() {
        let a = record();
        assert!(a.changes(&a).is_empty());
        let mut b = a.clone();
        b.carry.com_m[1] += 0.5 * COM_TOLERANCE_M;
        b.carry.q_rad[0] += 0.1;
        assert!(a.changes(&b).is_empty(), "{:?}", a.changes(&b));
        b.carry.com_m[1] += COM_TOLERANCE_M;
        let changes = a.changes(&b);
        assert_eq!(changes.len(), 1);
        assert_eq!(changes[0].0, "centre of mass in the carry pose");
    }

    #[test]
    fn each_changed_value_is_named_with_both_values() {
        let a = record();
        let mut b = a.clone();
        b.links.get_mut("link_2").unwrap().inertia_kgm2[1] *= 1.01;
        b.plant.road_wheels_per_track = 6;
        b.links.remove("thermal_camera");
        let texts: Vec<String> = a.changes(&b).into_iter().map(|(_, t)| t).collect();
        assert_eq!(texts.len(), 3, "{texts:?}");
        assert!(texts
            .iter()
            .any(|t| t.starts_with("link link_2 inertia iyy")));
        assert!(texts.contains(&"plant.road_wheels_per_track 5 → 6".to_string()));
        assert!(texts.contains(&"link thermal_camera removed".to_string()));
    }

    #[test]
    fn the_range_ends_are_inside() {
        let a = record();
        let mut c = PlantConfig::default();
        for (mu, payload, outside) in [(0.6, 0.0, 0), (0.8, 3.0, 0), (0.59, 1.5, 1), (0.7, 3.1, 1)]
        {
            c.ground_friction = mu;
            c.payload_kg = payload;
            assert_eq!(
                a.outside_range(&c).len(),
                outside,
                "μ {mu}, payload {payload}"
            );
        }
        c.ground_friction = 0.7;
        c.payload_kg = 1.0;
        c.friction_patches.push(crate::sim::FrictionPatch {
            center_m: [0.0, 0.0],
            yaw_rad: 0.0,
            half_extents_m: [1.0, 1.0],
            friction: 0.3,
        });
        let out = a.outside_range(&c);
        assert_eq!(out.len(), 1);
        assert!(
            out[0].1.contains("friction_patches[0].friction 0.3"),
            "{}",
            out[0].1
        );
    }
}
