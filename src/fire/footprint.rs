//! The outline of a test fire on the ground: what trajectory II drives around, the tray's
//! Stage I keeps its distance from, and the camera frames.

use serde::{Deserialize, Serialize};

/// Outline of the test fire in the ground (x-y) plane, centred on the world origin (metres).
/// Includes the stand or the tray wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Footprint {
    /// Axis-aligned rectangle |x| ≤ half_x, |y| ≤ half_y (class A crib: long axis along x).
    Rectangle {
        /// Half length along x (m).
        half_x: f64,
        /// Half width along y (m).
        half_y: f64,
    },
    /// Disc (class B tray, outer wall).
    Circle {
        /// Outer radius (m).
        radius: f64,
    },
}

impl Footprint {
    /// Signed distance from a ground point to the footprint: > 0 outside, ≤ 0 inside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match *self {
            Footprint::Rectangle { half_x, half_y } => {
                let dx = p[0].abs() - half_x;
                let dy = p[1].abs() - half_y;
                let outside = dx.max(0.0).hypot(dy.max(0.0));
                outside + dx.max(dy).min(0.0)
            }
            Footprint::Circle { radius } => p[0].hypot(p[1]) - radius,
        }
    }

    /// The corners of a rectangle, anticlockwise from (−half_x, −half_y); none for a circle.
    pub fn corners(&self) -> Option<[[f64; 2]; 4]> {
        match *self {
            Footprint::Rectangle { half_x, half_y } => Some([
                [-half_x, -half_y],
                [half_x, -half_y],
                [half_x, half_y],
                [-half_x, half_y],
            ]),
            Footprint::Circle { .. } => None,
        }
    }

    /// Smallest distance between the footprint and a convex polygon (0 if they overlap).
    /// For two convex polygons the minimum is reached at a vertex of one of them.
    pub fn distance_to_polygon(&self, polygon: &[[f64; 2]]) -> f64 {
        let from_vertices = polygon
            .iter()
            .map(|&p| self.signed_distance(p))
            .fold(f64::INFINITY, f64::min);
        let to_polygon = match (*self, self.corners()) {
            (Footprint::Circle { radius }, _) => polygon_distance(polygon, [0.0, 0.0]) - radius,
            (_, corners) => corners
                .into_iter()
                .flatten()
                .map(|c| polygon_distance(polygon, c))
                .fold(f64::INFINITY, f64::min),
        };
        from_vertices.min(to_polygon).max(0.0)
    }

    /// Whether the ground point is inside or on the outline.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.signed_distance(p) <= 0.0
    }
}

/// Distance from a point to a convex polygon (anticlockwise); 0 inside.
fn polygon_distance(polygon: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = polygon.len();
    let mut inside = true;
    let mut best = f64::INFINITY;
    for i in 0..n {
        let a = polygon[i];
        let b = polygon[(i + 1) % n];
        let e = [b[0] - a[0], b[1] - a[1]];
        let w = [p[0] - a[0], p[1] - a[1]];
        if e[0] * w[1] - e[1] * w[0] < 0.0 {
            inside = false;
        }
        let t = ((w[0] * e[0] + w[1] * e[1]) / (e[0] * e[0] + e[1] * e[1])).clamp(0.0, 1.0);
        best = best.min((w[0] - t * e[0]).hypot(w[1] - t * e[1]));
    }
    if inside {
        0.0
    } else {
        best
    }
}
