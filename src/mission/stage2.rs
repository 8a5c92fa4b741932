//! Stage II, Algorithm I (Figs. 7–9): the flames the thermal camera found after Stage I are
//! grouped by the A-segment of trajectory II they are nearest to (Algorithm I.1), each gets a
//! spray position C_i on the path from which the arm can aim at it, and the C_i are visited
//! in one anticlockwise pass (Algorithm I.2).

use nalgebra::Point3;

use super::aim::{aim_at, Aim};
use crate::plan::{ChassisMotion, ChassisPath};
use crate::robot::RobotModel;

/// Where along the path the search for C_i looks, before and after the point abeam the
/// flame (m). Earlier points come first: the pass is anticlockwise.
const C_SEARCH_STEP_M: f64 = 0.1;
const C_SEARCH_SPAN_M: f64 = 2.0;

/// One flame F_i and where it is attacked from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SprayStop {
    pub flame: Point3<f64>,
    /// The A-segment A(j)A(j+1) of Algorithm I.1 (j odd, 1-based).
    pub group: (usize, usize),
    /// Arc length of C_i, unwrapped so that the stops increase from the start of Stage II.
    pub s: f64,
    /// C_i: the chassis pose there (at rest).
    pub c: ChassisMotion,
    pub aim: Aim,
}

/// A flame that no position near its A-segment lets the arm aim at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    pub flame: Point3<f64>,
    pub group: (usize, usize),
}

/// Algorithm I.1: the A-segment nearest each flame (by its nearest A point), and C_i.
pub fn plan_stops(
    model: &RobotModel,
    path: &ChassisPath,
    flames: &[Point3<f64>],
    s_now: f64,
    aim_distance_m: f64,
    max_miss_m: f64,
) -> (Vec<SprayStop>, Vec<Unreachable>) {
    let mut stops = Vec::new();
    let mut missed = Vec::new();
    for flame in flames {
        let nearest = (1..=8)
            .min_by(|&i, &j| {
                let d = |k: usize| {
                    let a = path.a_point(k);
                    (a.x - flame.x).hypot(a.y - flame.y)
                };
                d(i).total_cmp(&d(j))
            })
            .expect("eight A points");
        let group = if nearest % 2 == 1 {
            (nearest, nearest + 1)
        } else {
            (nearest - 1, nearest)
        };
        let side = path.sides[(group.0 - 1) / 2];
        // Abeam the flame: the point of the side's straight nearest to it.
        let abeam = nearest_on(path, side.s_start, side.s_end, flame);
        // Of the positions near abeam (and where the chassis stands now) from which the arm
        // can aim at the flame, the first one the anticlockwise pass meets: a flame just
        // behind the chassis is not worth a lap when it can be reached from here.
        let ahead = |s: f64| (s - s_now).rem_euclid(path.perimeter);
        let found = std::iter::once(s_now)
            .chain(search_offsets().map(|offset| abeam + offset))
            .filter_map(|s| {
                let c = ChassisMotion::at_rest_on(path, s);
                aim_at(model, &c, flame, aim_distance_m, max_miss_m).map(|aim| (s, c, aim))
            })
            .min_by(|a, b| ahead(a.0).total_cmp(&ahead(b.0)));
        match found {
            Some((s, c, aim)) => {
                // Unwrapped so that the stop lies ahead of the chassis (one anticlockwise pass).
                stops.push(SprayStop {
                    flame: *flame,
                    group,
                    s: s_now + ahead(s),
                    c,
                    aim,
                });
            }
            None => missed.push(Unreachable {
                flame: *flame,
                group,
            }),
        }
    }
    // Algorithm I.2 visits them in the order the chassis meets them.
    stops.sort_by(|a, b| a.s.total_cmp(&b.s));
    (stops, missed)
}

/// 0, −0.1, +0.1, −0.2, … within the search span.
fn search_offsets() -> impl Iterator<Item = f64> {
    let n = (C_SEARCH_SPAN_M / C_SEARCH_STEP_M).round() as i32;
    std::iter::once(0.0)
        .chain((1..=n).flat_map(|k| [-(k as f64) * C_SEARCH_STEP_M, k as f64 * C_SEARCH_STEP_M]))
}

/// Arc length in [s0, s1] of the path point nearest `p` (sampled every 5 cm, then refined).
fn nearest_on(path: &ChassisPath, s0: f64, s1: f64, p: &Point3<f64>) -> f64 {
    let dist = |s: f64| {
        let q = path.at(s);
        (q.x - p.x).hypot(q.y - p.y)
    };
    let n = ((s1 - s0) / 0.05).ceil().max(1.0) as usize;
    let mut best = s0;
    for k in 0..=n {
        let s = s0 + (s1 - s0) * k as f64 / n as f64;
        if dist(s) < dist(best) {
            best = s;
        }
    }
    // Golden-section refinement inside the bracketing samples.
    let h = (s1 - s0) / n as f64;
    let (mut a, mut b) = ((best - h).max(s0), (best + h).min(s1));
    let g = 0.618_033_988_749_894_9;
    for _ in 0..40 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if dist(c) < dist(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}
