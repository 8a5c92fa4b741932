//! Where Stage II's thermal camera looks from. After a lap the chassis has stopped beside the
//! crib and one look shows every face it attacked from there (Algorithm I as in the paper).
//! Over a tray the camera, on its mast 1.6 m up and pitched 30° down, sees the liquid from the
//! station at 20–45°: the tray's wall, 0.115 m above the liquid, hides a band along the near
//! rim about 0.1–0.15 m wide, just where the sweeps began, and a large tray's ends fall out of
//! the frame. An operator walks round to see behind the rim; so does the robot: further look
//! stations on the chassis' path around the tray, chosen from the geometry alone (which cells
//! the camera's rays reach from each), never from what burns. One at a time, each where it
//! adds the most unseen cells, and only while the extinguisher lasts for the drive there, the
//! look and one attack (the runner's budget: with a continuous valve the agent runs while the
//! chassis drives).

use nalgebra::{Isometry3, Point3, Unit};

use crate::fire::{CameraConfig, HitTarget, TestFire};
use crate::plan::{AttackPlan, ChassisMotion};

/// Candidate look stations on the path around a tray, evenly spaced (24: every 15° of a
/// circle). Design choice: fine enough to find a view along the near rim, few enough to cast
/// every cell from each.
pub const LOOK_CANDIDATES: usize = 24;

/// Which cells of `fire` the camera at `pose` (camera → world) sees: the cell's centre lies
/// inside the frame and the camera's ray towards it meets that cell first (not the tray's wall,
/// another cell, the ground).
pub fn cells_in_view(fire: &TestFire, camera: &CameraConfig, pose: &Isometry3<f64>) -> Vec<bool> {
    // A frame without pixels: only its projection is used.
    let frame = camera.frame(pose, 0.0);
    let origin = Point3::from(pose.translation.vector);
    fire.cells()
        .iter()
        .enumerate()
        .map(|(i, cell)| {
            if frame.project(&cell.centre).is_none() {
                return false;
            }
            let dir = Unit::new_normalize(cell.centre - origin);
            fire.cast_ray(&origin, &dir, camera.max_range_m)
                .is_some_and(|hit| hit.target == HitTarget::Cell(i))
        })
        .collect()
}

/// Where Stage II may look from after its first look: evenly spaced stations on the path
/// around a tray, each with the cells it sees, and the cells seen so far. Empty after a lap.
pub struct LookStations {
    /// Arc length of each candidate and the cells the camera sees from it.
    candidates: Vec<(f64, Vec<bool>)>,
    seen: Vec<bool>,
    perimeter: f64,
}

impl LookStations {
    /// The candidates after the first look from `s_first` (which counts as seen).
    pub fn new(
        plan: &AttackPlan,
        fire: &TestFire,
        camera: &CameraConfig,
        camera_pose: impl Fn(&ChassisMotion) -> Option<Isometry3<f64>>,
        s_first: f64,
    ) -> Self {
        let path = plan.path();
        let view_from = |s: f64| {
            camera_pose(&ChassisMotion::at_rest_on(path, s))
                .map(|pose| cells_in_view(fire, camera, &pose))
        };
        // After a lap nothing is cast: one look, as in the paper.
        let first = match plan {
            AttackPlan::Tray(_) => view_from(s_first),
            AttackPlan::Lap(_) => None,
        };
        let (candidates, seen) = match first {
            Some(seen) => {
                let step = path.perimeter / LOOK_CANDIDATES as f64;
                let candidates = (1..LOOK_CANDIDATES)
                    .filter_map(|k| {
                        let s = s_first + k as f64 * step;
                        view_from(s).map(|view| (s, view))
                    })
                    .collect();
                (candidates, seen)
            }
            None => (Vec::new(), Vec::new()),
        };
        Self {
            candidates,
            seen,
            perimeter: path.perimeter,
        }
    }

    /// The cells not seen from any look so far.
    pub fn unseen(&self) -> usize {
        self.seen.iter().filter(|s| !**s).count()
    }

    /// The next look station for a chassis at arc length `s_now`: of the candidates for which
    /// `affordable` holds (given the arc length ahead of the chassis, unwrapped), the one that
    /// sees the most cells not seen yet, the nearest ahead among equals; none when no such
    /// candidate sees any. Its cells count as seen from then on.
    pub fn next(&mut self, s_now: f64, affordable: impl Fn(f64) -> bool) -> Option<f64> {
        let ahead = |s: f64| s_now + (s - s_now).rem_euclid(self.perimeter);
        let seen = &self.seen;
        let gain = |view: &[bool]| view.iter().zip(seen).filter(|(v, s)| **v && !**s).count();
        let (s, view) = self
            .candidates
            .iter()
            .map(|(s, view)| (ahead(*s), view))
            .filter(|(s, view)| gain(view) > 0 && affordable(*s))
            .min_by(|a, b| gain(b.1).cmp(&gain(a.1)).then(a.0.total_cmp(&b.0)))?;
        for (a, b) in self.seen.iter_mut().zip(view) {
            *a |= *b;
        }
        Some(s)
    }
}
