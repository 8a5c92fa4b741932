//! [`TestFire`]: the immutable geometry of one test fire — its parts as parry shapes in a BVH,
//! the burning cells over its exposed surfaces, their neighbours, and ray casting.

use nalgebra::{Point3, Unit, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Vec3;
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query::Ray;
use parry3d::shape::SharedShape;
use std::f64::consts::TAU;

use super::library::{rating_source, CribGeometry, Part, RatingSource, SurfaceKind, TrayGeometry};
use super::{check_range, FireClass, FireError, Footprint, PartKind};

/// Default edge length of a burning cell (m): the crib's 100 mm stick pitch.
pub const DEFAULT_CELL_SIZE_M: f64 = 0.1;

/// One burning cell: a patch of an exposed fuel surface (immutable geometry).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Area centroid (world, m).
    pub centre: Point3<f64>,
    /// Outward normal of the surface.
    pub normal: Unit<Vector3<f64>>,
    /// Area (m²).
    pub area_m2: f64,
    /// Surface the cell lies on.
    pub surface: SurfaceKind,
}

/// An exposed burning surface, for drawing and for planning the spray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BurningSurface {
    /// A rectangle (a crib face).
    Rectangle {
        /// Which face.
        surface: SurfaceKind,
        /// Centre (world, m).
        centre: Point3<f64>,
        /// Outward normal.
        normal: Unit<Vector3<f64>>,
        /// First in-plane axis.
        u_axis: Unit<Vector3<f64>>,
        /// Half extent along `u_axis` (m).
        half_u: f64,
        /// Second in-plane axis (`normal × u_axis` up to sign).
        v_axis: Unit<Vector3<f64>>,
        /// Half extent along `v_axis` (m).
        half_v: f64,
    },
    /// A horizontal disc (the tray's liquid surface).
    Disc {
        /// Centre (world, m).
        centre: Point3<f64>,
        /// Radius (m).
        radius: f64,
    },
}

/// What a ray hit first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HitTarget {
    /// A burning cell (index into [`TestFire::cells`]).
    Cell(usize),
    /// A part that is not a burning surface (stand, tray wall, crib underside): absorbs agent.
    Part(PartKind),
    /// The ground plane z = 0.
    Ground,
}

/// A ray hit, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance along the (unit) ray (m).
    pub distance_m: f64,
    /// Hit point (world, m). On a burning surface it lies exactly on the surface plane.
    pub point: Point3<f64>,
    /// What was hit.
    pub target: HitTarget,
}

/// A rectangular grid of cells over one crib face.
#[derive(Debug, Clone)]
struct FaceGrid {
    surface: SurfaceKind,
    offset: usize,
    origin: Point3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    normal: Unit<Vector3<f64>>,
    nu: usize,
    nv: usize,
    du: f64,
    dv: f64,
}

impl FaceGrid {
    fn cell_of(&self, p: &Point3<f64>) -> usize {
        let d = p - self.origin;
        let iu = ((d.dot(&self.u) / self.du).floor().max(0.0) as usize).min(self.nu - 1);
        let iv = ((d.dot(&self.v) / self.dv).floor().max(0.0) as usize).min(self.nv - 1);
        self.offset + iu * self.nv + iv
    }
}

/// Rings of wedge cells over the tray's liquid disc.
#[derive(Debug, Clone)]
struct PolarGrid {
    radius: f64,
    z: f64,
    dr: f64,
    /// First cell index of each ring, plus one past the end.
    ring_offsets: Vec<usize>,
}

impl PolarGrid {
    fn rings(&self) -> usize {
        self.ring_offsets.len() - 1
    }
    fn sectors(&self, ring: usize) -> usize {
        self.ring_offsets[ring + 1] - self.ring_offsets[ring]
    }
    fn cell_of(&self, p: &Point3<f64>) -> usize {
        let r = p.x.hypot(p.y);
        let k = ((r / self.dr).floor() as usize).min(self.rings() - 1);
        let n = self.sectors(k);
        let phi = p.y.atan2(p.x).rem_euclid(TAU);
        let s = ((phi / TAU * n as f64).floor() as usize).min(n - 1);
        self.ring_offsets[k] + s
    }
}

#[derive(Debug, Clone)]
enum Layout {
    Crib {
        geom: CribGeometry,
        faces: Vec<FaceGrid>,
    },
    Tray {
        geom: TrayGeometry,
        grid: PolarGrid,
    },
}

/// The geometry of one ISO 7165 / EN 3-7 test fire, centred on the world origin.
///
/// Immutable during a run; the burning state lives in [`FireField`](super::FireField).
#[derive(Clone)]
pub struct TestFire {
    class: FireClass,
    rating: u32,
    source: RatingSource,
    cell_size_m: f64,
    layout: Layout,
    parts: Vec<Part>,
    bvh: Bvh,
    cells: Vec<Cell>,
    nbr_offsets: Vec<u32>,
    nbr_index: Vec<u32>,
}

impl std::fmt::Debug for TestFire {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TestFire")
            .field("label", &self.label())
            .field("cells", &self.cells.len())
            .field("parts", &self.parts.len())
            .finish()
    }
}

impl TestFire {
    /// The test fire `rating` of `class` with the default cell size
    /// ([`DEFAULT_CELL_SIZE_M`]). An unknown rating errors and lists the valid ones.
    pub fn new(class: FireClass, rating: u32) -> Result<TestFire, FireError> {
        TestFire::with_cell_size(class, rating, DEFAULT_CELL_SIZE_M)
    }

    /// As [`TestFire::new`] with burning cells of about `cell_size_m` on a side
    /// (0.02 m ..= 0.5 m). Cells divide each face evenly, so actual sizes are at most this.
    pub fn with_cell_size(
        class: FireClass,
        rating: u32,
        cell_size_m: f64,
    ) -> Result<TestFire, FireError> {
        let source = rating_source(class, rating)?;
        check_range(
            "fire.cell_size_m",
            cell_size_m,
            0.02,
            0.5,
            "a cell size in [0.02, 0.5] m",
        )?;
        let (layout, parts, cells) = match class {
            FireClass::A => {
                let geom = CribGeometry::new(rating);
                let (faces, cells) = crib_cells(&geom, cell_size_m);
                (Layout::Crib { geom, faces }, geom.parts(), cells)
            }
            FireClass::B => {
                let geom = TrayGeometry::new(rating);
                let (grid, cells) = tray_cells(&geom, cell_size_m);
                (Layout::Tray { geom, grid }, geom.parts(), cells)
            }
        };
        let bvh = Bvh::from_iter(
            BvhBuildStrategy::Binned,
            parts
                .iter()
                .enumerate()
                .map(|(i, p)| (i, p.shape.compute_aabb(&p.pose))),
        );
        let (nbr_offsets, nbr_index) = match &layout {
            Layout::Crib { faces, .. } => crib_neighbours(faces, &cells),
            Layout::Tray { grid, .. } => tray_neighbours(grid),
        };
        Ok(TestFire {
            class,
            rating,
            source,
            cell_size_m,
            layout,
            parts,
            bvh,
            cells,
            nbr_offsets,
            nbr_index,
        })
    }

    /// Fire class.
    pub fn class(&self) -> FireClass {
        self.class
    }

    /// Rating n of nA / nB.
    pub fn rating(&self) -> u32 {
        self.rating
    }

    /// "13A", "55B", …
    pub fn label(&self) -> String {
        format!("{}{}", self.rating, self.class)
    }

    /// Where the rating comes from (standard, paper or assumed extension).
    pub fn rating_source(&self) -> RatingSource {
        self.source
    }

    /// Requested cell size (m).
    pub fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    /// Crib dimensions (class A), else `None`.
    pub fn crib(&self) -> Option<&CribGeometry> {
        match &self.layout {
            Layout::Crib { geom, .. } => Some(geom),
            Layout::Tray { .. } => None,
        }
    }

    /// Tray dimensions (class B), else `None`.
    pub fn tray(&self) -> Option<&TrayGeometry> {
        match &self.layout {
            Layout::Tray { geom, .. } => Some(geom),
            Layout::Crib { .. } => None,
        }
    }

    /// Outline in the ground plane (crib with stand: rectangle; tray: outer circle).
    pub fn footprint(&self) -> Footprint {
        match &self.layout {
            Layout::Crib { geom, .. } => Footprint::Rectangle {
                half_x: geom.length_m / 2.0,
                half_y: geom.width_m / 2.0,
            },
            Layout::Tray { geom, .. } => Footprint::Circle {
                radius: geom.outer_radius_m(),
            },
        }
    }

    /// Highest point of the fire's geometry (m): crib top or tray rim.
    pub fn top_z(&self) -> f64 {
        match &self.layout {
            Layout::Crib { geom, .. } => geom.top_z(),
            Layout::Tray { geom, .. } => geom.height_m,
        }
    }

    /// All parts (crib envelope, stand rails and legs; or tray wall segments, floor, liquid).
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// The solid parts, for static colliders in the physics engine (everything but the liquid).
    pub fn colliders(&self) -> impl Iterator<Item = &Part> {
        self.parts.iter().filter(|p| p.kind.is_solid())
    }

    /// The solid parts as one compound shape in world coordinates.
    pub fn compound(&self) -> SharedShape {
        SharedShape::compound(
            self.colliders()
                .map(|p| (p.pose, p.shape.clone()))
                .collect(),
        )
    }

    /// The exposed burning surfaces: crib top and four sides, or the tray's liquid surface.
    pub fn surfaces(&self) -> Vec<BurningSurface> {
        match &self.layout {
            Layout::Crib { faces, .. } => faces
                .iter()
                .map(|f| {
                    let lu = f.du * f.nu as f64;
                    let lv = f.dv * f.nv as f64;
                    BurningSurface::Rectangle {
                        surface: f.surface,
                        centre: f.origin + f.u * (lu / 2.0) + f.v * (lv / 2.0),
                        normal: f.normal,
                        u_axis: Unit::new_normalize(f.u),
                        half_u: lu / 2.0,
                        v_axis: Unit::new_normalize(f.v),
                        half_v: lv / 2.0,
                    }
                })
                .collect(),
            Layout::Tray { grid, .. } => vec![BurningSurface::Disc {
                centre: Point3::new(0.0, 0.0, grid.z),
                radius: grid.radius,
            }],
        }
    }

    /// The burning cells, in a fixed order (crib: top, +x, −x, +y, −y faces; tray: rings from
    /// the centre outwards, sectors counter-clockwise from +x).
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }

    /// Total area of the burning surfaces (m²).
    pub fn burning_area_m2(&self) -> f64 {
        self.cells.iter().map(|c| c.area_m2).sum()
    }

    /// Cells sharing an edge or a corner with cell `i` (across crib edges too), ascending.
    pub fn neighbours(&self, i: usize) -> &[u32] {
        let a = self.nbr_offsets[i] as usize;
        let b = self.nbr_offsets[i + 1] as usize;
        &self.nbr_index[a..b]
    }

    /// The cell whose centre is nearest to `p` (linear scan; for set-up and tests, not loops).
    pub fn nearest_cell(&self, p: &Point3<f64>) -> usize {
        let mut best = 0;
        let mut best_d = f64::INFINITY;
        for (i, c) in self.cells.iter().enumerate() {
            let d = (c.centre - p).norm_squared();
            if d < best_d {
                best_d = d;
                best = i;
            }
        }
        best
    }

    /// First thing hit by the ray `origin + t·dir`, 0 ≤ t ≤ `max_m`: a burning cell, another
    /// part, or the ground plane z = 0. A ray starting inside a solid part hits it at t = 0;
    /// one starting at or below the ground hits the ground at t = 0.
    pub fn cast_ray(
        &self,
        origin: &Point3<f64>,
        dir: &Unit<Vector3<f64>>,
        max_m: f64,
    ) -> Option<RayHit> {
        let t_ground = ground_distance(origin, dir, max_m);
        let scene_max = t_ground.unwrap_or(max_m);
        if let Some((leaf, toi)) = self.cast_parts(origin, dir, scene_max) {
            let t = toi as f64;
            if t_ground.is_none_or(|tg| t <= tg) {
                return Some(self.classify(leaf, origin, dir, t));
            }
        }
        t_ground.map(|t| ground_hit(origin, dir, t))
    }

    /// [`Self::cast_ray`] for a ray known to miss every part (outside [`Self::parts_aabb`]):
    /// the ground or nothing.
    pub fn cast_ground(
        &self,
        origin: &Point3<f64>,
        dir: &Unit<Vector3<f64>>,
        max_m: f64,
    ) -> Option<RayHit> {
        ground_distance(origin, dir, max_m).map(|t| ground_hit(origin, dir, t))
    }

    /// The box around every part (the crib or tray and its stand), a little loose for the
    /// f32 geometry; `None` when there are no parts.
    pub fn parts_aabb(&self) -> Option<[Point3<f64>; 2]> {
        if self.parts.is_empty() {
            return None;
        }
        let b = self.bvh.root_aabb();
        let pad = 1e-3;
        let lo = Point3::new(b.mins.x as f64, b.mins.y as f64, b.mins.z as f64).map(|v| v - pad);
        let hi = Point3::new(b.maxs.x as f64, b.maxs.y as f64, b.maxs.z as f64).map(|v| v + pad);
        (lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z).then_some([lo, hi])
    }

    /// Ray cast against the parts only (f32 BVH): leaf index and time of impact.
    fn cast_parts(
        &self,
        origin: &Point3<f64>,
        dir: &Unit<Vector3<f64>>,
        max_m: f64,
    ) -> Option<(u32, f32)> {
        let ray = Ray::new(
            Vec3::new(origin.x as f32, origin.y as f32, origin.z as f32),
            Vec3::new(dir.x as f32, dir.y as f32, dir.z as f32),
        );
        // A hair beyond max so that f32 rounding does not lose a hit exactly at the limit.
        let max = (max_m * (1.0 + 1e-6) + 1e-6) as f32;
        let parts = &self.parts;
        self.bvh.cast_ray(&ray, max, |leaf, best| {
            let p = &parts[leaf as usize];
            p.shape.cast_ray(&p.pose, &ray, best, true)
        })
    }

    fn classify(
        &self,
        leaf: u32,
        origin: &Point3<f64>,
        dir: &Unit<Vector3<f64>>,
        t: f64,
    ) -> RayHit {
        let part = &self.parts[leaf as usize];
        let mut point = origin + dir.into_inner() * t;
        let target = if t <= 0.0 {
            HitTarget::Part(part.kind)
        } else {
            match (&self.layout, part.kind) {
                (Layout::Crib { geom, faces }, PartKind::Crib) => {
                    match crib_face_of(geom, &point) {
                        Some(f) => {
                            let face = &faces[f];
                            // Exact f64 intersection with the face plane.
                            let n = face.normal.into_inner();
                            let denom = dir.dot(&n);
                            if denom < 0.0 {
                                let tf = (face.origin - origin).dot(&n) / denom;
                                if tf.is_finite() && tf >= 0.0 {
                                    point = origin + dir.into_inner() * tf;
                                }
                            }
                            HitTarget::Cell(face.cell_of(&point))
                        }
                        None => HitTarget::Part(PartKind::Crib),
                    }
                }
                (Layout::Tray { grid, .. }, PartKind::Liquid) => {
                    if dir.z < 0.0 && origin.z > grid.z {
                        let tf = (grid.z - origin.z) / dir.z;
                        point = origin + dir.into_inner() * tf;
                    }
                    HitTarget::Cell(grid.cell_of(&point))
                }
                (_, kind) => HitTarget::Part(kind),
            }
        };
        let distance_m = (point - origin).norm();
        RayHit {
            distance_m,
            point,
            target,
        }
    }
}

/// Which crib face (index into the face grids) a point on the envelope lies on; `None` for the
/// underside. The face is the plane nearest to the point.
fn crib_face_of(geom: &CribGeometry, p: &Point3<f64>) -> Option<usize> {
    let a = geom.length_m / 2.0;
    let b = geom.width_m / 2.0;
    // Order matches crib_cells: top, +x, −x, +y, −y; then the underside.
    let d = [
        (p.z - geom.top_z()).abs(),
        (p.x - a).abs(),
        (p.x + a).abs(),
        (p.y - b).abs(),
        (p.y + b).abs(),
        (p.z - geom.bottom_z()).abs(),
    ];
    let mut best = 0;
    for k in 1..d.len() {
        if d[k] < d[best] {
            best = k;
        }
    }
    (best < 5).then_some(best)
}

fn divisions(length: f64, size: f64) -> usize {
    ((length / size - 1e-9).ceil() as usize).max(1)
}

fn crib_cells(geom: &CribGeometry, size: f64) -> (Vec<FaceGrid>, Vec<Cell>) {
    let a = geom.length_m / 2.0;
    let b = geom.width_m / 2.0;
    let z0 = geom.bottom_z();
    let z1 = geom.top_z();
    let h = geom.height_m;
    let x = Vector3::x();
    let y = Vector3::y();
    let z = Vector3::z();
    // (surface, origin, u, length u, v, length v, normal)
    let specs = [
        (
            SurfaceKind::CribTop,
            Point3::new(-a, -b, z1),
            x,
            2.0 * a,
            y,
            2.0 * b,
            z,
        ),
        (
            SurfaceKind::CribPlusX,
            Point3::new(a, -b, z0),
            y,
            2.0 * b,
            z,
            h,
            x,
        ),
        (
            SurfaceKind::CribMinusX,
            Point3::new(-a, -b, z0),
            y,
            2.0 * b,
            z,
            h,
            -x,
        ),
        (
            SurfaceKind::CribPlusY,
            Point3::new(-a, b, z0),
            x,
            2.0 * a,
            z,
            h,
            y,
        ),
        (
            SurfaceKind::CribMinusY,
            Point3::new(-a, -b, z0),
            x,
            2.0 * a,
            z,
            h,
            -y,
        ),
    ];
    let mut faces = Vec::new();
    let mut cells = Vec::new();
    for (surface, origin, u, lu, v, lv, n) in specs {
        let nu = divisions(lu, size);
        let nv = divisions(lv, size);
        let du = lu / nu as f64;
        let dv = lv / nv as f64;
        let normal = Unit::new_normalize(n);
        faces.push(FaceGrid {
            surface,
            offset: cells.len(),
            origin,
            u,
            v,
            normal,
            nu,
            nv,
            du,
            dv,
        });
        for iu in 0..nu {
            for iv in 0..nv {
                cells.push(Cell {
                    centre: origin + u * ((iu as f64 + 0.5) * du) + v * ((iv as f64 + 0.5) * dv),
                    normal,
                    area_m2: du * dv,
                    surface,
                });
            }
        }
    }
    (faces, cells)
}

fn tray_cells(geom: &TrayGeometry, size: f64) -> (PolarGrid, Vec<Cell>) {
    let radius = geom.inner_radius_m();
    let z = geom.liquid_z();
    let rings = ((radius / size).round() as usize).max(1);
    let dr = radius / rings as f64;
    let mut ring_offsets = vec![0];
    let mut cells = Vec::new();
    let normal = Unit::new_normalize(Vector3::z());
    for k in 0..rings {
        // About square cells: tangential size ≈ dr.
        let n = ((TAU * (k as f64 + 0.5)).round() as usize).max(3);
        let r1 = k as f64 * dr;
        let r2 = (k + 1) as f64 * dr;
        let span = TAU / n as f64;
        let area = span / 2.0 * (r2 * r2 - r1 * r1);
        // Centroid of an annular sector.
        let rc = 2.0 / 3.0 * (r2.powi(3) - r1.powi(3)) / (r2 * r2 - r1 * r1) * (span / 2.0).sin()
            / (span / 2.0);
        for s in 0..n {
            let phi = (s as f64 + 0.5) * span;
            cells.push(Cell {
                centre: Point3::new(rc * phi.cos(), rc * phi.sin(), z),
                normal,
                area_m2: area,
                surface: SurfaceKind::Liquid,
            });
        }
        ring_offsets.push(cells.len());
    }
    (
        PolarGrid {
            radius,
            z,
            dr,
            ring_offsets,
        },
        cells,
    )
}

/// Crib cells are axis-aligned rectangles: two cells are neighbours when their rectangles touch
/// (edge or corner, on a face or across a crib edge). Candidates come from a BVH over the cells'
/// AABBs grown by a small tolerance.
fn crib_neighbours(faces: &[FaceGrid], cells: &[Cell]) -> (Vec<u32>, Vec<u32>) {
    let tol = 1e-4;
    let mut boxes = Vec::with_capacity(cells.len());
    for f in faces {
        for iu in 0..f.nu {
            for iv in 0..f.nv {
                let p0 = f.origin + f.u * (iu as f64 * f.du) + f.v * (iv as f64 * f.dv);
                let p1 = p0 + f.u * f.du + f.v * f.dv;
                let lo = p0.inf(&p1);
                let hi = p0.sup(&p1);
                boxes.push((lo, hi));
            }
        }
    }
    let aabbs: Vec<Aabb> = boxes
        .iter()
        .map(|(lo, hi)| {
            Aabb::new(
                Vec3::new(
                    (lo.x - tol) as f32,
                    (lo.y - tol) as f32,
                    (lo.z - tol) as f32,
                ),
                Vec3::new(
                    (hi.x + tol) as f32,
                    (hi.y + tol) as f32,
                    (hi.z + tol) as f32,
                ),
            )
        })
        .collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
    let mut offsets = vec![0u32];
    let mut index = Vec::new();
    for (i, aabb) in aabbs.iter().enumerate() {
        let (lo, hi) = boxes[i];
        let mut found: Vec<u32> = bvh
            .intersect_aabb(aabb)
            .filter(|&j| {
                let j = j as usize;
                if j == i {
                    return false;
                }
                // Exact touch test in f64.
                let (lo2, hi2) = boxes[j];
                (0..3).all(|k| lo[k] <= hi2[k] + tol && lo2[k] <= hi[k] + tol)
            })
            .collect();
        found.sort_unstable();
        index.extend_from_slice(&found);
        offsets.push(index.len() as u32);
    }
    (offsets, index)
}

/// Tray cells: neighbours in the same ring (±1 sector) and cells of the adjacent rings whose
/// angular spans overlap or touch.
fn tray_neighbours(grid: &PolarGrid) -> (Vec<u32>, Vec<u32>) {
    let rings = grid.rings();
    let mut offsets = vec![0u32];
    let mut index = Vec::new();
    let eps = 1e-9;
    for k in 0..rings {
        let n = grid.sectors(k);
        for s in 0..n {
            let a0 = s as f64 / n as f64;
            let a1 = (s + 1) as f64 / n as f64;
            let mut found = Vec::new();
            for kk in k.saturating_sub(1)..=(k + 1).min(rings - 1) {
                let m = grid.sectors(kk);
                for ss in 0..m {
                    if kk == k && ss == s {
                        continue;
                    }
                    let b0 = ss as f64 / m as f64;
                    let b1 = (ss + 1) as f64 / m as f64;
                    let touches = if kk == k {
                        ss == (s + 1) % n || ss == (s + n - 1) % n
                    } else {
                        // Circular interval overlap, fractions of a turn.
                        [-1.0, 0.0, 1.0]
                            .iter()
                            .any(|sh| b0 + sh <= a1 + eps && a0 <= b1 + sh + eps)
                    };
                    if touches {
                        found.push((grid.ring_offsets[kk] + ss) as u32);
                    }
                }
            }
            found.sort_unstable();
            found.dedup();
            index.extend_from_slice(&found);
            offsets.push(index.len() as u32);
        }
    }
    (offsets, index)
}

/// Where a ray meets the ground plane z = 0 within `max_m` (0 from below or on it).
fn ground_distance(origin: &Point3<f64>, dir: &Unit<Vector3<f64>>, max_m: f64) -> Option<f64> {
    if origin.z <= 0.0 {
        Some(0.0)
    } else if dir.z < 0.0 {
        Some(origin.z / -dir.z)
    } else {
        None
    }
    .filter(|t| *t <= max_m)
}

fn ground_hit(origin: &Point3<f64>, dir: &Unit<Vector3<f64>>, t: f64) -> RayHit {
    RayHit {
        distance_m: t,
        point: origin + dir.into_inner() * t,
        target: HitTarget::Ground,
    }
}
