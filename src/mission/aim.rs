//! Pointing the nozzle at a world point from a chassis at rest: the pose used for the top
//! spray at K5 and for each flame of Stage II.
//!
//! The nozzle sprays in the arm's vertical plane, at θ4 plus the mount's tilt (45°: from 45°
//! below the outward horizontal to 45° below the inward one), and the arm cannot bring P
//! within about 1.3 m of the turret axis at spraying heights. So a point close to the chassis can only be hit from farther along the path, and
//! some points cannot be hit exactly at all: the search prefers an exact aim at the preferred
//! distance, then other distances and pitches, then aim points moved outwards along the arm's
//! radial direction (the cone still covers the target while the shift is less than the cone's
//! radius there).

use nalgebra::{Point3, Vector3, Vector4};

use crate::plan::ChassisMotion;
use crate::robot::RobotModel;

/// An arm pose whose spray axis passes through (or near) a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aim {
    pub q: Vector4<f64>,
    /// Nozzle point P in the world.
    pub nozzle: Point3<f64>,
    /// Unit spray axis in the world.
    pub axis: Vector3<f64>,
    /// Distance from the target to the spray axis (m).
    pub miss_m: f64,
    /// Distance from P to the target along the axis (m).
    pub distance_m: f64,
}

/// Spray pitches tried, degrees below the outward horizontal (past 90°: back towards the
/// chassis), steepest first; those the nozzle's mount cannot do fail in IK.
const PITCHES_DEG: [f64; 12] = [
    85.0, 80.0, 75.0, 70.0, 60.0, 50.0, 40.0, 30.0, 95.0, 105.0, 115.0, 125.0,
];
/// Radial shifts of the aim point tried, metres.
const SHIFTS_M: [f64; 9] = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6];

/// The world pose of frame {0} for a chassis at (x, y, φ) on flat ground.
fn arm_base_world(model: &RobotModel, chassis: &ChassisMotion) -> (Vector3<f64>, f64) {
    let b = Vector3::from(model.chassis.arm_base);
    (chassis.to_world(&b, &Vector3::zeros()), chassis.phi)
}

/// The nozzle pose for `q` with the chassis at `chassis`, in the world.
pub fn nozzle_world(
    model: &RobotModel,
    chassis: &ChassisMotion,
    q: &Vector4<f64>,
) -> (Point3<f64>, Vector3<f64>) {
    let (origin, phi) = arm_base_world(model, chassis);
    let yaw = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), phi);
    let pose = model.nozzle_pose(q);
    let p = origin + yaw * pose.translation.vector;
    let axis = yaw * (pose.rotation * Vector3::x());
    (Point3::from(p), axis)
}

/// Finds a pose that sprays `target` from the chassis at rest at `chassis`, preferring the
/// nozzle `distance_m` away from it. None when no tried pose reaches it within `max_miss_m`.
pub fn aim_at(
    model: &RobotModel,
    chassis: &ChassisMotion,
    target: &Point3<f64>,
    distance_m: f64,
    max_miss_m: f64,
) -> Option<Aim> {
    let (origin, phi) = arm_base_world(model, chassis);
    let (s, c) = phi.sin_cos();
    let d = target.coords - origin;
    // Target in frame {0}.
    let local = Vector3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
    let radial = local.x.hypot(local.y);
    if radial < 1e-9 {
        return None;
    }
    let (ux, uy) = (local.x / radial, local.y / radial);
    let distances = [
        distance_m,
        distance_m + 0.2,
        distance_m - 0.2,
        distance_m + 0.4,
        distance_m + 0.6,
    ];
    for shift in SHIFTS_M {
        if shift > max_miss_m + 1e-12 {
            break;
        }
        for dist in distances.iter().copied().filter(|d| *d > 0.2) {
            for pitch_deg in PITCHES_DEG {
                let pitch = pitch_deg.to_radians();
                let r_p = radial + shift - dist * pitch.cos();
                if r_p <= 0.0 {
                    continue;
                }
                let p = Vector3::new(ux * r_p, uy * r_p, local.z + dist * pitch.sin());
                let Ok(q) = model.ik(&p, pitch - model.spray_tilt()) else {
                    continue;
                };
                let (nozzle, axis) = nozzle_world(model, chassis, &q);
                let to_target = target - nozzle;
                let along = to_target.dot(&axis);
                let miss = (to_target - along * axis).norm();
                if along > 0.0 && miss <= max_miss_m + 1e-9 {
                    return Some(Aim {
                        q,
                        nozzle,
                        axis,
                        miss_m: miss,
                        distance_m: along,
                    });
                }
            }
        }
    }
    None
}
