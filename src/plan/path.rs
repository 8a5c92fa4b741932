//! Trajectory II's geometry: a closed, anticlockwise path around the fire's footprint at a
//! standoff, made of straight lines and circular arcs joined by curvature transitions.
//!
//! # Shape
//!
//! For a rectangle (a crib) the path is the footprint offset by the standoff d: four straights
//! parallel to the faces and four corner turns of 90° around the crib corners. A pure offset
//! curve (line + arc of radius d) has a curvature step at each line/arc junction, so the
//! reference yaw rate w_R = v κ would step by v/d (≈ 1 rad/s at 0.88 m/s and d = 0.86 m) and
//! ẇ_R would be a Dirac impulse: no tracked chassis can follow that, and e3 would jump at
//! every junction. Each corner is therefore line → transition → arc → transition → line,
//! where in a transition of length L the curvature goes from 0 to 1/R along a smoothstep
//! κ(σ) = κ_end·(3u² − 2u³), u = σ/L. The curvature and its slope dκ/ds are continuous
//! everywhere (dκ/ds is 0 at both ends of a transition), so w_R and ẇ_R are continuous and the
//! arm reference built on top of them is C² (see [`super::joint_ref`]).
//!
//! The arc keeps radius R = d around the crib corner, so on the arcs the distance to the
//! footprint is exactly the standoff. The transition shifts the arc inwards relative to its
//! tangents by Δ (the "shift" of a transition curve: L²/(24 R) for a clothoid, ≈ L²/(40 R)
//! for the smoothstep, since ∫₀¹(u³ − u⁴/2) du − 1/8 = 1/40); the straights are therefore laid
//! at d + Δ from the faces (6 mm for 20A). The distance from the footprint stays within
//! [d, d + Δ] everywhere; [`ChassisPath::standoff_excess`] reports Δ.
//!
//! The transition length follows from a yaw-acceleration limit: at cruise ẇ_R = v² dκ/ds,
//! which peaks at 1.5 v²/(R L) on a smoothstep, so L = 1.5 v²/(R ẇ_max). While the speed
//! ramps on a curve, ẇ_R gains v̇ κ on top (only after K5 with the default Stage I plan).
//!
//! For a circle (a tray) the path is the circle of radius r + d: its curvature is constant,
//! no transition is needed.
//!
//! # Junction points and sides
//!
//! The path starts (s = 0) at A1, the start of the straight along the −y face, heading +x; the
//! fire is on the chassis' left. A1…A8 are the points where the straights meet the curves:
//! side i (i = 1…4, the −y, +x, +y, −x faces) runs from A(2i−1) to A(2i), and the corner after
//! it from A(2i) to A(2i+1). For a circle there are no straights; the circle is cut into eight
//! 45° arcs centred on the axis directions and the diagonals, the sides being the four arcs
//! centred on −y, +x, +y, −x, so Algorithm I.1 can still group flames by A-segments.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

use super::error::PlanError;
use super::footprint::Footprint;

/// Nodes and weights of 8-point Gauss–Legendre quadrature on [−1, 1].
const GL_NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// A point of the path with its tangent heading (unwrapped: it grows by 2π per lap),
/// curvature κ (1/m, > 0 turning left) and dκ/ds (1/m²).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathPoint {
    pub s: f64,
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub curvature: f64,
    pub dcurvature_ds: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SegmentKind {
    Line,
    Arc,
    /// Smoothstep curvature change between the two ends.
    Transition,
}

/// One piece of the path, its curvature going from `k0` to `k1` over `length`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Segment {
    pub kind: SegmentKind,
    /// Arc length at the start of the segment.
    pub s0: f64,
    pub length: f64,
    pub x0: f64,
    pub y0: f64,
    pub heading0: f64,
    pub k0: f64,
    pub k1: f64,
}

impl Segment {
    fn heading_at(&self, sigma: f64) -> f64 {
        match self.kind {
            SegmentKind::Line | SegmentKind::Arc => self.heading0 + self.k0 * sigma,
            SegmentKind::Transition => {
                let u = sigma / self.length;
                self.heading0
                    + self.k0 * sigma
                    + (self.k1 - self.k0) * self.length * (u * u * u - 0.5 * u * u * u * u)
            }
        }
    }

    fn curvature_at(&self, sigma: f64) -> (f64, f64) {
        match self.kind {
            SegmentKind::Line | SegmentKind::Arc => (self.k0, 0.0),
            SegmentKind::Transition => {
                let u = sigma / self.length;
                let dk = self.k1 - self.k0;
                (
                    self.k0 + dk * u * u * (3.0 - 2.0 * u),
                    dk * 6.0 * u * (1.0 - u) / self.length,
                )
            }
        }
    }

    /// Position at arc length σ from the segment's start.
    fn position_at(&self, sigma: f64) -> (f64, f64) {
        match self.kind {
            SegmentKind::Line => (
                self.x0 + sigma * self.heading0.cos(),
                self.y0 + sigma * self.heading0.sin(),
            ),
            SegmentKind::Arc => {
                let k = self.k0;
                let h = self.heading0 + k * sigma;
                (
                    self.x0 + (h.sin() - self.heading0.sin()) / k,
                    self.y0 - (h.cos() - self.heading0.cos()) / k,
                )
            }
            SegmentKind::Transition => {
                // x(σ) = x0 + ∫ cos θ, y(σ) = y0 + ∫ sin θ; θ is a quartic in σ that turns by
                // well under a radian, so 8-point Gauss–Legendre is exact to round-off.
                let half = 0.5 * sigma;
                let (mut x, mut y) = (0.0, 0.0);
                for (node, weight) in GL_NODES.iter().zip(GL_WEIGHTS) {
                    for sign in [-1.0, 1.0] {
                        let h = self.heading_at(half * (1.0 + sign * node));
                        x += weight * h.cos();
                        y += weight * h.sin();
                    }
                }
                (self.x0 + half * x, self.y0 + half * y)
            }
        }
    }

    fn point_at(&self, sigma: f64) -> PathPoint {
        let (x, y) = self.position_at(sigma);
        let (curvature, dcurvature_ds) = self.curvature_at(sigma);
        PathPoint {
            s: self.s0 + sigma,
            x,
            y,
            heading: self.heading_at(sigma),
            curvature,
            dcurvature_ds,
        }
    }
}

/// Arc-length span of one side: from A(2i−1) to A(2i).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SideSpan {
    pub s_start: f64,
    pub s_end: f64,
}

impl SideSpan {
    pub fn s_mid(&self) -> f64 {
        0.5 * (self.s_start + self.s_end)
    }
}

/// The closed path of trajectory II. Immutable once built.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ChassisPath {
    pub footprint: Footprint,
    /// Distance kept from the footprint on the arcs (and the minimum everywhere).
    pub standoff: f64,
    /// Length of each curvature transition (0 for a circle).
    pub transition: f64,
    /// Distance of the straights from the faces: standoff + Δ.
    pub line_offset: f64,
    pub segments: Vec<Segment>,
    pub perimeter: f64,
    /// Arc length of A1…A8 (index 0 is A1).
    pub a_s: [f64; 8],
    pub sides: [SideSpan; 4],
}

impl ChassisPath {
    /// The path around `footprint` at `standoff` (m) with curvature transitions of length
    /// `transition` (m; 0 gives the pure offset curve with its curvature steps).
    pub fn new(footprint: &Footprint, standoff: f64, transition: f64) -> Result<Self, PlanError> {
        super::footprint::check(footprint)?;
        if !(standoff > 0.0 && standoff.is_finite()) {
            return Err(PlanError::Invalid {
                field: "standoff_m",
                value: standoff,
                expected: "a finite distance > 0 m",
            });
        }
        match *footprint {
            Footprint::Rectangle { half_x, half_y } => {
                Self::rounded_rectangle(footprint, half_x, half_y, standoff, transition)
            }
            Footprint::Circle { radius } => Ok(Self::circle(footprint, radius, standoff)),
        }
    }

    fn rounded_rectangle(
        footprint: &Footprint,
        hx: f64,
        hy: f64,
        r: f64,
        lt: f64,
    ) -> Result<Self, PlanError> {
        // A transition from 0 to 1/r turns by lt/(2r); it must leave room for the arc.
        if !(lt >= 0.0 && lt.is_finite() && lt / r <= FRAC_PI_2) {
            return Err(PlanError::Invalid {
                field: "transition length",
                value: lt,
                expected: "0 ≤ L ≤ π/2 · standoff (each corner turns by 90°)",
            });
        }
        let k = 1.0 / r;
        let entry = Segment {
            kind: SegmentKind::Transition,
            s0: 0.0,
            length: lt,
            x0: 0.0,
            y0: 0.0,
            heading0: 0.0,
            k0: 0.0,
            k1: k,
        };
        // End of the entry transition in the frame of the incoming straight, and the centre of
        // the arc that continues it; its lateral offset is the line's distance from the corner.
        let (xt, yt, ht) = if lt > 0.0 {
            let p = entry.point_at(lt);
            (p.x, p.y, p.heading)
        } else {
            (0.0, 0.0, 0.0)
        };
        let centre_x = xt - r * ht.sin();
        let line_offset = yt + r * ht.cos();
        let arc_angle = FRAC_PI_2 - 2.0 * ht;
        let faces = [2.0 * hx, 2.0 * hy, 2.0 * hx, 2.0 * hy];
        for (i, face) in faces.iter().enumerate() {
            if face - 2.0 * centre_x < 0.0 {
                return Err(PlanError::TransitionTooLong {
                    side: i + 1,
                    transition_m: lt,
                    side_m: *face,
                });
            }
        }
        let mut segments = Vec::with_capacity(16);
        let mut a_s = [0.0; 8];
        let (mut x, mut y, mut heading, mut s) = (-hx + centre_x, -hy - line_offset, 0.0, 0.0);
        let mut push = |kind, length: f64, k0, k1, segments: &mut Vec<Segment>| {
            if length <= 0.0 {
                return;
            }
            let seg = Segment {
                kind,
                s0: s,
                length,
                x0: x,
                y0: y,
                heading0: heading,
                k0,
                k1,
            };
            let end = seg.point_at(length);
            (x, y, heading, s) = (end.x, end.y, end.heading, end.s);
            segments.push(seg);
        };
        for side in 0..4 {
            let straight = faces[side] - 2.0 * centre_x;
            a_s[2 * side] = segments.last().map_or(0.0, |g: &Segment| g.s0 + g.length);
            push(SegmentKind::Line, straight, 0.0, 0.0, &mut segments);
            a_s[2 * side + 1] = segments.last().map_or(0.0, |g| g.s0 + g.length);
            push(SegmentKind::Transition, lt, 0.0, k, &mut segments);
            push(SegmentKind::Arc, r * arc_angle, k, k, &mut segments);
            push(SegmentKind::Transition, lt, k, 0.0, &mut segments);
        }
        let perimeter = segments.last().map_or(0.0, |g| g.s0 + g.length);
        let sides = std::array::from_fn(|i| SideSpan {
            s_start: a_s[2 * i],
            s_end: a_s[2 * i + 1],
        });
        Ok(Self {
            footprint: *footprint,
            standoff: r,
            transition: lt,
            line_offset,
            segments,
            perimeter,
            a_s,
            sides,
        })
    }

    fn circle(footprint: &Footprint, radius: f64, standoff: f64) -> Self {
        let rc = radius + standoff;
        let k = 1.0 / rc;
        let eighth = FRAC_PI_4 * rc;
        let start_angle = -FRAC_PI_2 - 0.5 * FRAC_PI_4;
        let segments: Vec<Segment> = (0..8)
            .map(|i| {
                let angle = start_angle + i as f64 * FRAC_PI_4;
                Segment {
                    kind: SegmentKind::Arc,
                    s0: i as f64 * eighth,
                    length: eighth,
                    x0: rc * angle.cos(),
                    y0: rc * angle.sin(),
                    heading0: angle + FRAC_PI_2,
                    k0: k,
                    k1: k,
                }
            })
            .collect();
        let a_s = std::array::from_fn(|i| i as f64 * eighth);
        let sides = std::array::from_fn(|i| SideSpan {
            s_start: a_s[2 * i],
            s_end: a_s[2 * i + 1],
        });
        Self {
            footprint: *footprint,
            standoff,
            transition: 0.0,
            line_offset: standoff,
            segments,
            perimeter: TAU * rc,
            a_s,
            sides,
        }
    }

    /// The point at arc length `s`; any real s, the path repeats every lap and the heading
    /// keeps growing by 2π per lap.
    pub fn at(&self, s: f64) -> PathPoint {
        let laps = (s / self.perimeter).floor();
        let mut local = s - laps * self.perimeter;
        if local >= self.perimeter {
            local -= self.perimeter;
        }
        let i = self
            .segments
            .partition_point(|g| g.s0 <= local)
            .saturating_sub(1);
        let seg = &self.segments[i];
        let mut p = seg.point_at((local - seg.s0).min(seg.length));
        p.s = s;
        p.heading += laps * TAU;
        p
    }

    /// A(i), i = 1…8.
    pub fn a_point(&self, i: usize) -> PathPoint {
        assert!((1..=8).contains(&i), "A points are numbered 1 to 8");
        self.at(self.a_s[i - 1])
    }

    /// How much farther than the standoff the straights lie (Δ, m).
    pub fn standoff_excess(&self) -> f64 {
        self.line_offset - self.standoff
    }

    /// Index (1…4) of the side an arc length falls on, or None on a corner.
    pub fn side_at(&self, s: f64) -> Option<usize> {
        let local = s.rem_euclid(self.perimeter);
        self.sides
            .iter()
            .position(|span| local >= span.s_start && local <= span.s_end)
            .map(|i| i + 1)
    }

    /// Largest |κ| on the path.
    pub fn max_curvature(&self) -> f64 {
        self.segments
            .iter()
            .map(|g| g.k0.abs().max(g.k1.abs()))
            .fold(0.0, f64::max)
    }

    /// Largest |dκ/ds| on the path (reached mid-transition: 1.5 κ/L).
    pub fn max_curvature_rate(&self) -> f64 {
        self.segments
            .iter()
            .filter(|g| g.kind == SegmentKind::Transition)
            .map(|g| 1.5 * (g.k1 - g.k0).abs() / g.length)
            .fold(0.0, f64::max)
    }

    /// The heading of side i's straight on a rectangle (the direction of travel along face
    /// i), at the first lap.
    pub fn side_heading(side: usize) -> f64 {
        (side as f64 - 1.0) * FRAC_PI_2
    }
}
