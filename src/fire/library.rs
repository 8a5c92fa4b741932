//! The library of test fires: the ratings table and the geometry of a class A crib (with its
//! stand) and a class B tray, as plain dimensions and as parry shapes.
//!
//! # Facts used (public descriptions of EN 3-7 / ISO 7165 test fires)
//!
//! **Class A, rating nA.** A crib of pine sticks with a 39 mm × 39 mm section, 14 layers, on a
//! metal stand 250 mm high. Every second layer has n sticks, 500 mm long, laid across the crib
//! at a 100 mm pitch (so the crib is n × 100 mm long: 13A = 1.3 m, 55A = 5.5 m); the layers in
//! between have 5 sticks running the full length. The crib is 500 mm wide and 14 × 39 mm =
//! 546 mm high (quoted as "about 560 mm"; the twin uses the stacked 546 mm).
//!
//! **Class B, rating nB.** A circular steel tray holding n litres: 1/3 water, 2/3 heptane.
//! Inner diameter 0.2·√n m (13B ≈ 0.72 m, 55B ≈ 1.48 m, 233B ≈ 3.05 m, which the standard's
//! table rounds to about 3.0 m). With that diameter the liquid depth is the same for every size:
//! 1e-3·n / (π/4 · 0.04·n) = 0.1/π m ≈ 31.8 mm.
//!
//! # Assumptions (not given by the sources above; chosen as plausible and listed here)
//!
//! - Ratings: the EN 3-7 / ISO 7165 series (A: 5–55, B: 8–233), plus 20A because the paper's
//!   simulation uses it (same construction rule), plus larger sizes for ISO 11601 wheeled
//!   extinguishers following the same series (A: 70, 89, 113, 144; B: 377). The larger sizes
//!   are an extrapolation of the construction rule, tagged [`RatingSource::Iso11601Assumed`].
//! - Stand: two longitudinal rails of 40 mm × 40 mm section under the crib's long edges, on
//!   40 mm × 40 mm legs at both ends and at most 2 m apart; top of the rails at 250 mm.
//! - Tray: wall 150 mm high and 2.5 mm thick, floor 3 mm thick, standing on the ground.
//! - Crib bottom layer: longitudinal (5 sticks); layers alternate upwards.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose, Rot3, Vec3};
use parry3d::shape::SharedShape;
use serde::{Deserialize, Serialize};

use super::{FireClass, FireError};

/// Class A ratings in the table, ascending.
pub const CLASS_A_RATINGS: &[u32] = &[5, 8, 13, 20, 21, 27, 34, 43, 55, 70, 89, 113, 144];
/// Class B ratings in the table, ascending.
pub const CLASS_B_RATINGS: &[u32] = &[8, 13, 21, 34, 55, 70, 89, 113, 144, 183, 233, 377];

/// Section of a crib stick (m).
pub const STICK_SECTION_M: f64 = 0.039;
/// Number of stick layers in a crib.
pub const CRIB_LAYERS: u32 = 14;
/// Crib width across its long axis (m) = length of a transverse stick.
pub const CRIB_WIDTH_M: f64 = 0.5;
/// Crib length per unit of rating (m): the transverse sticks' pitch.
pub const CRIB_PITCH_M: f64 = 0.1;
/// Number of longitudinal sticks in a longitudinal layer.
pub const CRIB_LONGITUDINAL_STICKS: u32 = 5;
/// Height of the top of the stand (= bottom of the crib) above the ground (m).
pub const STAND_HEIGHT_M: f64 = 0.25;
/// Section of the stand's rails and legs (m) — assumption.
pub const STAND_SECTION_M: f64 = 0.04;
/// Maximum spacing of stand legs along the crib (m) — assumption.
pub const STAND_MAX_LEG_SPACING_M: f64 = 2.0;
/// Tray inner diameter per √litre (m).
pub const TRAY_DIAMETER_PER_SQRT_LITRE_M: f64 = 0.2;
/// Tray wall height above the ground (m) — assumption.
pub const TRAY_HEIGHT_M: f64 = 0.15;
/// Tray wall thickness (m) — assumption.
pub const TRAY_WALL_M: f64 = 0.0025;
/// Tray floor thickness (m) — assumption.
pub const TRAY_FLOOR_M: f64 = 0.003;

/// Where a rating of the table comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RatingSource {
    /// A rating of the EN 3-7 / ISO 7165 series for portable extinguishers.
    En3Iso7165,
    /// 20A: used by the paper's simulation; built with the same crib rule.
    Paper,
    /// A larger size for wheeled extinguishers (ISO 11601), extrapolated from the same
    /// construction rule: an assumption, check against the standard before relying on it.
    Iso11601Assumed,
}

/// The ratings of `class` in the table, ascending.
pub fn valid_ratings(class: FireClass) -> &'static [u32] {
    match class {
        FireClass::A => CLASS_A_RATINGS,
        FireClass::B => CLASS_B_RATINGS,
    }
}

/// Source of a rating, or the error listing the valid ratings of the class.
pub fn rating_source(class: FireClass, rating: u32) -> Result<RatingSource, FireError> {
    if !valid_ratings(class).contains(&rating) {
        let valid = valid_ratings(class)
            .iter()
            .map(|r| format!("{r}{class}"))
            .collect::<Vec<_>>()
            .join(", ");
        return Err(FireError::UnknownRating {
            class,
            rating,
            valid,
        });
    }
    Ok(match (class, rating) {
        (FireClass::A, 20) => RatingSource::Paper,
        (FireClass::A, r) if r > 55 => RatingSource::Iso11601Assumed,
        (FireClass::B, r) if r > 233 => RatingSource::Iso11601Assumed,
        _ => RatingSource::En3Iso7165,
    })
}

/// One stick of a crib, as an axis-aligned box in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stick {
    /// Layer index, 0 at the bottom.
    pub layer: u32,
    /// Centre of the stick (world, m).
    pub centre: Point3<f64>,
    /// Half extents along world x, y, z (m).
    pub half_extents: Vector3<f64>,
}

/// Dimensions of a class A crib and its stand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CribGeometry {
    /// Rating n of nA.
    pub rating: u32,
    /// Length along world x (m): n × 0.1.
    pub length_m: f64,
    /// Width along world y (m): 0.5.
    pub width_m: f64,
    /// Stick section (m): 0.039.
    pub stick_m: f64,
    /// Number of layers: 14.
    pub layers: u32,
    /// Height of the stack of sticks (m): layers × stick.
    pub height_m: f64,
    /// Height of the crib's bottom (top of the stand) above the ground (m): 0.25.
    pub stand_height_m: f64,
}

impl CribGeometry {
    /// Crib of rating nA (no check against the table; see [`rating_source`]).
    pub fn new(rating: u32) -> Self {
        CribGeometry {
            rating,
            length_m: rating as f64 * CRIB_PITCH_M,
            width_m: CRIB_WIDTH_M,
            stick_m: STICK_SECTION_M,
            layers: CRIB_LAYERS,
            height_m: CRIB_LAYERS as f64 * STICK_SECTION_M,
            stand_height_m: STAND_HEIGHT_M,
        }
    }

    /// z of the crib's bottom face (m).
    pub fn bottom_z(&self) -> f64 {
        self.stand_height_m
    }

    /// z of the crib's top face (m).
    pub fn top_z(&self) -> f64 {
        self.stand_height_m + self.height_m
    }

    /// Half extents of the crib envelope (m).
    pub fn half_extents(&self) -> Vector3<f64> {
        Vector3::new(self.length_m / 2.0, self.width_m / 2.0, self.height_m / 2.0)
    }

    /// Centre of the crib envelope (world, m).
    pub fn centre(&self) -> Point3<f64> {
        Point3::new(0.0, 0.0, self.stand_height_m + self.height_m / 2.0)
    }

    /// The individual sticks (for drawing and for a detailed collider). Layer 0, at the bottom,
    /// is longitudinal (5 sticks of full length, evenly spread over the width, outer faces flush
    /// with the envelope); odd layers are transverse (n sticks of 0.5 m at a 100 mm pitch,
    /// centred in their 100 mm slot).
    pub fn sticks(&self) -> Vec<Stick> {
        let mut out = Vec::new();
        let s = self.stick_m;
        for layer in 0..self.layers {
            let zc = self.stand_height_m + (layer as f64 + 0.5) * s;
            if layer % 2 == 0 {
                let n = CRIB_LONGITUDINAL_STICKS;
                let span = self.width_m - s;
                for j in 0..n {
                    let y = -span / 2.0 + span * j as f64 / (n - 1) as f64;
                    out.push(Stick {
                        layer,
                        centre: Point3::new(0.0, y, zc),
                        half_extents: Vector3::new(self.length_m / 2.0, s / 2.0, s / 2.0),
                    });
                }
            } else {
                for k in 0..self.rating {
                    let x = -self.length_m / 2.0 + (k as f64 + 0.5) * CRIB_PITCH_M;
                    out.push(Stick {
                        layer,
                        centre: Point3::new(x, 0.0, zc),
                        half_extents: Vector3::new(s / 2.0, self.width_m / 2.0, s / 2.0),
                    });
                }
            }
        }
        out
    }

    /// Parts: the crib envelope, the stand's two rails and its legs.
    pub(crate) fn parts(&self) -> Vec<Part> {
        let he = self.half_extents();
        let c = self.centre();
        let mut parts = vec![Part::cuboid(PartKind::Crib, c, he)];
        let sec = STAND_SECTION_M;
        let rail_y = self.width_m / 2.0 - sec / 2.0;
        let rail_z = self.stand_height_m - sec / 2.0;
        for sy in [-1.0, 1.0] {
            parts.push(Part::cuboid(
                PartKind::StandRail,
                Point3::new(0.0, sy * rail_y, rail_z),
                Vector3::new(self.length_m / 2.0, sec / 2.0, sec / 2.0),
            ));
        }
        let leg_h = self.stand_height_m - sec;
        let span = self.length_m - sec;
        let gaps = (span / STAND_MAX_LEG_SPACING_M).ceil().max(1.0) as usize;
        for k in 0..=gaps {
            let x = -span / 2.0 + span * k as f64 / gaps as f64;
            for sy in [-1.0, 1.0] {
                parts.push(Part::cuboid(
                    PartKind::StandLeg,
                    Point3::new(x, sy * rail_y, leg_h / 2.0),
                    Vector3::new(sec / 2.0, sec / 2.0, leg_h / 2.0),
                ));
            }
        }
        parts
    }
}

/// Dimensions of a class B tray.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrayGeometry {
    /// Rating n of nB = litres of liquid.
    pub rating: u32,
    /// Total liquid volume (L).
    pub volume_l: f64,
    /// Heptane volume (L): 2/3 of the total.
    pub fuel_l: f64,
    /// Water volume (L): 1/3 of the total.
    pub water_l: f64,
    /// Inner diameter (m): 0.2·√n.
    pub diameter_m: f64,
    /// Height of the wall above the ground (m).
    pub height_m: f64,
    /// Wall thickness (m).
    pub wall_m: f64,
    /// Floor thickness (m).
    pub floor_m: f64,
}

impl TrayGeometry {
    /// Tray of rating nB (no check against the table; see [`rating_source`]).
    pub fn new(rating: u32) -> Self {
        let n = rating as f64;
        TrayGeometry {
            rating,
            volume_l: n,
            fuel_l: n * 2.0 / 3.0,
            water_l: n / 3.0,
            diameter_m: TRAY_DIAMETER_PER_SQRT_LITRE_M * n.sqrt(),
            height_m: TRAY_HEIGHT_M,
            wall_m: TRAY_WALL_M,
            floor_m: TRAY_FLOOR_M,
        }
    }

    /// Inner radius (m).
    pub fn inner_radius_m(&self) -> f64 {
        self.diameter_m / 2.0
    }

    /// Outer radius (m).
    pub fn outer_radius_m(&self) -> f64 {
        self.diameter_m / 2.0 + self.wall_m
    }

    /// Depth of the liquid (m): volume / inner area.
    pub fn liquid_depth_m(&self) -> f64 {
        let area = std::f64::consts::PI * self.inner_radius_m().powi(2);
        self.volume_l * 1e-3 / area
    }

    /// z of the liquid (burning) surface (m).
    pub fn liquid_z(&self) -> f64 {
        self.floor_m + self.liquid_depth_m()
    }

    /// Number of straight segments that make up the wall collider.
    pub fn wall_segments(&self) -> usize {
        let circumference = std::f64::consts::TAU * self.outer_radius_m();
        ((circumference / 0.1).ceil() as usize).max(24)
    }

    /// Parts: the wall as a ring of boxes (convex, so usable as rapier colliders), the floor,
    /// and the liquid (not solid: for ray casts only).
    pub(crate) fn parts(&self) -> Vec<Part> {
        let r_in = self.inner_radius_m();
        let t = self.wall_m;
        let n = self.wall_segments();
        let half_angle = std::f64::consts::PI / n as f64;
        // Inner faces at apothem r_in (outside the liquid disc), lengthened 2 % so that the
        // segments overlap at the corners and no ray slips between them.
        let half_len = (r_in + t) * half_angle.tan() * 1.02;
        let mut parts = Vec::with_capacity(n + 2);
        for k in 0..n {
            let phi = std::f64::consts::TAU * k as f64 / n as f64;
            let rc = r_in + t / 2.0;
            let pose = Isometry3::from_parts(
                Translation3::new(rc * phi.cos(), rc * phi.sin(), self.height_m / 2.0),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi),
            );
            // Local x radial (thickness), local y tangential (length).
            parts.push(Part::new(
                PartKind::TrayWall,
                pose,
                SharedShape::cuboid(
                    (t / 2.0) as f32,
                    half_len as f32,
                    (self.height_m / 2.0) as f32,
                ),
            ));
        }
        parts.push(Part::vertical_cylinder(
            PartKind::TrayFloor,
            Point3::new(0.0, 0.0, self.floor_m / 2.0),
            self.outer_radius_m(),
            self.floor_m / 2.0,
        ));
        let depth = self.liquid_depth_m();
        parts.push(Part::vertical_cylinder(
            PartKind::Liquid,
            Point3::new(0.0, 0.0, self.floor_m + depth / 2.0),
            r_in,
            depth / 2.0,
        ));
        parts
    }
}

/// What a part of the test fire is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum PartKind {
    /// The crib envelope (its top and four sides carry burning cells; its underside absorbs).
    Crib,
    /// A longitudinal rail of the crib stand.
    StandRail,
    /// A leg of the crib stand.
    StandLeg,
    /// A segment of the tray wall.
    TrayWall,
    /// The tray floor.
    TrayFloor,
    /// The liquid in the tray (its surface carries the burning cells; not a collider).
    Liquid,
}

impl PartKind {
    /// Whether the part is a rigid solid (a collider for the physics engine). The liquid is not.
    pub fn is_solid(self) -> bool {
        self != PartKind::Liquid
    }
}

/// One part of a test fire: a parry shape at a pose (f32, the physics engine's precision).
#[derive(Clone)]
pub struct Part {
    /// What the part is.
    pub kind: PartKind,
    /// Pose of the shape in the world (parry/glam, f32).
    pub pose: Pose,
    /// The shape.
    pub shape: SharedShape,
}

impl std::fmt::Debug for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Part")
            .field("kind", &self.kind)
            .field("pose", &self.pose)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

impl Part {
    fn new(kind: PartKind, pose: Isometry3<f64>, shape: SharedShape) -> Part {
        Part {
            kind,
            pose: to_pose(&pose),
            shape,
        }
    }

    fn cuboid(kind: PartKind, centre: Point3<f64>, half: Vector3<f64>) -> Part {
        Part::new(
            kind,
            Isometry3::translation(centre.x, centre.y, centre.z),
            SharedShape::cuboid(half.x as f32, half.y as f32, half.z as f32),
        )
    }

    /// A cylinder with its axis along world z (parry's cylinders are along local y).
    fn vertical_cylinder(
        kind: PartKind,
        centre: Point3<f64>,
        radius: f64,
        half_height: f64,
    ) -> Part {
        Part {
            kind,
            pose: Pose::from_parts(
                Vec3::new(centre.x as f32, centre.y as f32, centre.z as f32),
                Rot3::from_rotation_x(std::f32::consts::FRAC_PI_2),
            ),
            shape: SharedShape::cylinder(half_height as f32, radius as f32),
        }
    }

    /// Pose as an f64 nalgebra isometry (for code that works in the model's precision).
    pub fn isometry(&self) -> Isometry3<f64> {
        let t = self.pose.translation;
        let q = self.pose.rotation;
        Isometry3::from_parts(
            Translation3::new(t.x as f64, t.y as f64, t.z as f64),
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q.w as f64, q.x as f64, q.y as f64, q.z as f64,
            )),
        )
    }
}

/// Converts an f64 nalgebra isometry to a parry (glam, f32) pose.
pub(crate) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vec3::new(t.x as f32, t.y as f32, t.z as f32),
        Rot3::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// The kind of an exposed burning surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum SurfaceKind {
    /// Crib top face (+z).
    CribTop,
    /// Crib end face at +x.
    CribPlusX,
    /// Crib end face at −x.
    CribMinusX,
    /// Crib long side at +y.
    CribPlusY,
    /// Crib long side at −y.
    CribMinusY,
    /// Liquid surface of a tray.
    Liquid,
}

impl SurfaceKind {
    /// Short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            SurfaceKind::CribTop => "top",
            SurfaceKind::CribPlusX => "+x end",
            SurfaceKind::CribMinusX => "-x end",
            SurfaceKind::CribPlusY => "+y side",
            SurfaceKind::CribMinusY => "-y side",
            SurfaceKind::Liquid => "liquid",
        }
    }
}
