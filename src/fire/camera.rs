//! A pinhole thermal camera and hot-spot (flame) detection.
//!
//! **Camera frame** (as the robot's URDF mounts it): +x is the optical axis, +y left, +z up.
//! **Pixels**: column `u` runs left → right, row `v` top → bottom; pixel (u, v) covers the
//! continuous image coordinates [u, u+1) × [v, v+1), its centre is (u + ½, v + ½), and the
//! principal point is the image centre (W/2, H/2). Pixels are square; the focal length in
//! pixels is f = (W/2) / tan(hfov/2), and the ray through image point (x, y) has the camera-frame
//! direction (f, W/2 − x, H/2 − y).
//!
//! One ray per pixel is cast against the test fire and the ground. A pixel that sees a burning
//! cell reads that cell's apparent temperature; anything else (stand, tray wall, ground, sky
//! beyond the range) reads ambient. Optional Gaussian noise (σ in K) and pixel dropout (a
//! dropped pixel reads NaN, "no reading") come from a ChaCha8 RNG seeded at construction, so a
//! run is reproducible.

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::{check_min, check_range, FireError, FireField, HitTarget, TestFire};

/// Intrinsics and sensor options of a thermal camera (`[camera]`-style table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Image width (pixels). Default 640.
    pub width: u32,
    /// Image height (pixels). Default 480.
    pub height: u32,
    /// Horizontal field of view (rad). Default 50° (a common 640×480 radiometric lens).
    pub hfov_rad: f64,
    /// Farthest distance a pixel can see (m); beyond it the pixel reads ambient. Default 30 m.
    pub max_range_m: f64,
    /// Standard deviation of additive Gaussian noise (K). Default 0.5 K.
    pub noise_std_k: f64,
    /// Probability that a pixel drops out (reads NaN). Default 0.
    pub dropout_prob: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        CameraConfig {
            width: 640,
            height: 480,
            hfov_rad: 50f64.to_radians(),
            max_range_m: 30.0,
            noise_std_k: 0.5,
            dropout_prob: 0.0,
        }
    }
}

impl CameraConfig {
    /// Checks every field; the error names the field as in the `[camera]` table (`width`).
    pub fn validate(&self) -> Result<(), FireError> {
        for (field, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > 8192 {
                return Err(FireError::InvalidParameter {
                    field: field.into(),
                    value: v as f64,
                    expected: "an image size in 1..=8192 pixels",
                });
            }
        }
        check_range(
            "hfov_rad",
            self.hfov_rad,
            1e-3,
            std::f64::consts::PI - 1e-3,
            "a field of view in (0, π) rad",
        )?;
        check_min(
            "max_range_m",
            self.max_range_m,
            0.0,
            true,
            "a finite range > 0 m",
        )?;
        check_min(
            "noise_std_k",
            self.noise_std_k,
            0.0,
            false,
            "a finite standard deviation >= 0 K",
        )?;
        check_range(
            "dropout_prob",
            self.dropout_prob,
            0.0,
            1.0,
            "a probability in [0, 1]",
        )?;
        Ok(())
    }

    /// Focal length (pixels).
    pub fn focal_px(&self) -> f64 {
        self.width as f64 / 2.0 / (self.hfov_rad / 2.0).tan()
    }

    /// A frame of this camera at `pose` (camera → world) with no pixels yet: its geometry
    /// (projection, pixel rays) is usable; `temp_k` and `range_m` are for the caller to fill.
    pub fn frame(&self, pose: &Isometry3<f64>, ambient_k: f64) -> ThermalImage {
        ThermalImage {
            width: self.width,
            height: self.height,
            pose: *pose,
            focal_px: self.focal_px(),
            max_range_m: self.max_range_m,
            ambient_k,
            temp_k: Vec::new(),
            range_m: Vec::new(),
        }
    }
}

/// A thermal camera: configuration plus its own seeded noise source.
#[derive(Debug, Clone)]
pub struct ThermalCamera {
    config: CameraConfig,
    rng: ChaCha8Rng,
}

/// One thermal frame, with what is needed to back-project pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalImage {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// Camera pose in the world (camera → world) when the frame was taken.
    pub pose: Isometry3<f64>,
    /// Focal length (pixels).
    pub focal_px: f64,
    /// Range limit of the camera (m).
    pub max_range_m: f64,
    /// Ambient temperature of the scene (K).
    pub ambient_k: f64,
    /// Temperature per pixel (K), row-major from the top-left; NaN where the pixel dropped out.
    pub temp_k: Vec<f32>,
    /// Distance along each pixel's ray to what it sees (m); +∞ where it sees nothing in range.
    pub range_m: Vec<f32>,
}

/// A rectangle of pixels, `[start, end)` in u and in v.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelWindow {
    pub u: (u32, u32),
    pub v: (u32, u32),
}

impl PixelWindow {
    pub fn contains(&self, u: u32, v: u32) -> bool {
        (self.u.0..self.u.1).contains(&u) && (self.v.0..self.v.1).contains(&v)
    }
}

impl ThermalImage {
    /// Temperature of pixel (u, v) (K; NaN if it dropped out).
    pub fn temp(&self, u: u32, v: u32) -> f32 {
        self.temp_k[(v * self.width + u) as usize]
    }

    /// Camera-frame direction of the ray through continuous image point (x, y).
    pub fn ray_camera(&self, x: f64, y: f64) -> Unit<Vector3<f64>> {
        Unit::new_normalize(Vector3::new(
            self.focal_px,
            self.width as f64 / 2.0 - x,
            self.height as f64 / 2.0 - y,
        ))
    }

    /// World origin and direction of the ray through continuous image point (x, y).
    pub fn ray_world(&self, x: f64, y: f64) -> (Point3<f64>, Unit<Vector3<f64>>) {
        let d = self.pose.rotation * self.ray_camera(x, y);
        (Point3::from(self.pose.translation.vector), d)
    }

    /// The pixels whose centre rays can meet `aabb`: the bounding rectangle of its corners'
    /// projections, one pixel wider each way (the box is convex, so its image lies inside
    /// its corners' hull); the whole image when a corner is not in front of the camera.
    /// `None` (an empty box) gives an empty window.
    pub fn window_of(&self, aabb: Option<[Point3<f64>; 2]>) -> PixelWindow {
        let whole = PixelWindow {
            u: (0, self.width),
            v: (0, self.height),
        };
        let Some([lo, hi]) = aabb else {
            return PixelWindow {
                u: (0, 0),
                v: (0, 0),
            };
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..8 {
            let pick = |bit: usize, a: f64, b: f64| if i & bit == 0 { a } else { b };
            let corner = Point3::new(
                pick(1, lo.x, hi.x),
                pick(2, lo.y, hi.y),
                pick(4, lo.z, hi.z),
            );
            let c = self.pose.inverse_transform_point(&corner);
            if c.x <= 1e-3 {
                return whole;
            }
            let (x, y) = self.image_point(&c);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        let span = |lo: f64, hi: f64, n: u32| {
            let a = (lo - 1.0).floor().clamp(0.0, n as f64) as u32;
            let b = (hi + 1.0).ceil().clamp(0.0, n as f64) as u32;
            (a, b.max(a))
        };
        PixelWindow {
            u: span(x0, x1, self.width),
            v: span(y0, y1, self.height),
        }
    }

    /// Continuous image coordinates of a world point, if it is in front of the camera and
    /// inside the image.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        let c = self.pose.inverse_transform_point(p);
        if c.x <= 0.0 {
            return None;
        }
        let (x, y) = self.image_point(&c);
        let inside = x >= 0.0 && y >= 0.0 && x < self.width as f64 && y < self.height as f64;
        inside.then_some((x, y))
    }

    /// Continuous image coordinates of a point in the camera frame (+x forward, c.x > 0).
    fn image_point(&self, c: &Point3<f64>) -> (f64, f64) {
        (
            self.width as f64 / 2.0 - self.focal_px * c.y / c.x,
            self.height as f64 / 2.0 - self.focal_px * c.z / c.x,
        )
    }
}

impl ThermalCamera {
    /// A camera with `config` and a noise/dropout RNG seeded with `seed`.
    pub fn new(config: CameraConfig, seed: u64) -> Result<ThermalCamera, FireError> {
        config.validate()?;
        Ok(ThermalCamera {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
        })
    }

    /// The same camera with its noise and dropout drawn from stream `stream` of its seed:
    /// frames from it do not change the frames of this one.
    pub fn on_stream(&self, stream: u64) -> ThermalCamera {
        let mut rng = self.rng.clone();
        rng.set_stream(stream);
        rng.set_word_pos(0);
        ThermalCamera {
            config: self.config.clone(),
            rng,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    /// Renders one frame from `pose` (camera → world): one ray per pixel against the fire's
    /// parts (BVH) and the ground, then noise and dropout. The same as [`Self::trace`] then
    /// [`Self::shade`].
    pub fn capture(
        &mut self,
        fire: &TestFire,
        field: &FireField,
        pose: &Isometry3<f64>,
    ) -> Result<ThermalImage, FireError> {
        field.check_fire(fire)?;
        let trace = self.trace(fire, pose);
        self.shade(&trace, fire, field)
    }

    /// What each pixel's ray meets from `pose`: the geometry of a frame, without the
    /// temperatures. Frames taken from one pose (Stage II's look, while the robot holds) share
    /// it and cast their rays once.
    pub fn trace(&self, fire: &TestFire, pose: &Isometry3<f64>) -> RayTrace {
        let c = &self.config;
        let (w, h) = (c.width, c.height);
        let frame = c.frame(pose, 0.0);
        let origin = Point3::from(pose.translation.vector);
        let window = frame.window_of(fire.parts_aabb());
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for v in 0..h {
            for u in 0..w {
                let (_, dir) = frame.ray_world(u as f64 + 0.5, v as f64 + 0.5);
                // Outside the fire's window a ray can only meet the ground.
                let hit = if window.contains(u, v) {
                    fire.cast_ray(&origin, &dir, c.max_range_m)
                } else {
                    fire.cast_ground(&origin, &dir, c.max_range_m)
                };
                pixels.push(match hit {
                    Some(hit) => PixelHit {
                        cell: match hit.target {
                            HitTarget::Cell(i) => Some(i as u32),
                            _ => None,
                        },
                        range_m: hit.distance_m as f32,
                    },
                    None => PixelHit {
                        cell: None,
                        range_m: f32::INFINITY,
                    },
                });
            }
        }
        RayTrace {
            pose: *pose,
            pixels,
        }
    }

    /// A frame from a [`RayTrace`] of `fire` (made by this camera): each pixel's apparent
    /// temperature now, then noise and dropout.
    pub fn shade(
        &mut self,
        trace: &RayTrace,
        fire: &TestFire,
        field: &FireField,
    ) -> Result<ThermalImage, FireError> {
        field.check_fire(fire)?;
        let c = &self.config;
        let ambient = field.model().ambient_k;
        let puffing_hz = puffing_frequency_hz(fire);
        let mut img = c.frame(&trace.pose, ambient);
        img.temp_k.reserve_exact(trace.pixels.len());
        img.range_m.reserve_exact(trace.pixels.len());
        for p in &trace.pixels {
            let t = match p.cell {
                Some(i) => apparent_temperature_k(field, i as usize, puffing_hz),
                None => ambient,
            };
            img.temp_k.push(t as f32);
            img.range_m.push(p.range_m);
        }
        if c.noise_std_k > 0.0 || c.dropout_prob > 0.0 {
            let (sigma, p) = (c.noise_std_k, c.dropout_prob);
            for t in img.temp_k.iter_mut() {
                // Both draws at every pixel whatever the settings, so that switching dropout
                // on does not shift the noise, nor the noise the dropout.
                let dropped = self.rng.random::<f64>() < p;
                let z: f64 = StandardNormal.sample(&mut self.rng);
                *t = if dropped {
                    f32::NAN
                } else {
                    (*t as f64 + sigma * z) as f32
                };
            }
        }
        Ok(img)
    }
}

/// What one pixel's ray met: a burning surface's cell or not, and how far.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PixelHit {
    cell: Option<u32>,
    range_m: f32,
}

/// The pixels' hits of one camera pose ([`ThermalCamera::trace`]), row-major from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct RayTrace {
    pose: Isometry3<f64>,
    pixels: Vec<PixelHit>,
}

impl RayTrace {
    /// The camera pose (camera → world) the rays were cast from.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }
}

/// How strongly a flame's radiance flickers: the apparent temperature of a burning cell swings
/// by ± this fraction of its excess over ambient. A model calibration (flames are turbulent;
/// thermal cameras see their radiance fluctuate by tens of per cent), chosen so that a flame at
/// a quarter intensity still flickers by ≫ the camera's noise.
pub const FLICKER_FRACTION: f64 = 0.15;

/// The flames' puffing frequency (Hz): f ≈ 1.5 / √D for a fire of size D (m) (Cetegen & Ahmed
/// 1993, pool and crib fires), with D the fire's smaller horizontal extent.
pub fn puffing_frequency_hz(fire: &TestFire) -> f64 {
    let d = match fire.footprint() {
        super::Footprint::Rectangle { half_x, half_y } => 2.0 * half_x.min(half_y),
        super::Footprint::Circle { radius } => 2.0 * radius,
    };
    1.5 / d.max(0.1).sqrt()
}

/// The time between a look's frames: the scenario's `frame_interval_s`, or longer where the
/// fire's flames puff so slowly that the frames would span less than half a puffing period.
/// Over a small part of a period a flame's sinusoidal flicker is nearly a straight line, which
/// the flicker test takes out as a trend: only the cells near a crest would pass, and one
/// burning surface would fall apart into many small "flames" (a 233B tray, 3 m across, puffs
/// at 0.86 Hz: 0.3 s is a quarter period).
pub fn look_interval_s(opts: &HotSpotOptions, fire: &TestFire) -> f64 {
    let intervals = opts.frames.max(2) - 1;
    let half_period = 0.5 / puffing_frequency_hz(fire);
    opts.frame_interval_s.max(half_period / intervals as f64)
}

/// What the camera reads of cell `i`: its temperature, and for a burning cell the flame's
/// flicker on top (a sinusoid at the puffing frequency with a phase of the cell's own, so that
/// neighbouring cells do not flicker in step). Glowing char (an extinguished cell that is still
/// hot) does not flicker: it only cools.
pub fn apparent_temperature_k(field: &FireField, i: usize, puffing_hz: f64) -> f64 {
    let t = field.temperature_k(i);
    let cell = field.cell(i);
    if !cell.phase.is_burning() {
        return t;
    }
    // The golden ratio spreads the phases evenly and deterministically over the cells.
    let phase = std::f64::consts::TAU * (i as f64 * 0.618_033_988_749_895).fract();
    let swing = (std::f64::consts::TAU * puffing_hz * field.time_s() + phase).sin();
    t + FLICKER_FRACTION * (t - field.model().ambient_k) * swing
}

/// The flames in a sequence of frames taken from one pose: a pixel belongs to a flame when it
/// is hot in one frame at least (a reading above `opts.threshold_k`, as [`detect_flames`] asks
/// of a single frame) and its readings, less their straight-line trend over the frames, span at
/// least `opts.min_flicker_k`; the flame is located and reported at its hottest readings. (A
/// dim flame flickers across the threshold: its mean can lie below it while half its frames
/// show it hot.) A flame flickers; glowing char only
/// cools (by a trend, which the line takes out, however fast the agent cools it). One frame, or
/// `min_flicker_k = 0`, is the temperature test alone ([`detect_flames`]). A pixel needs three
/// readings for the test (a dropped-out reading does not count).
pub fn detect_flames_in_frames(
    frames: &[ThermalImage],
    fire: &TestFire,
    opts: &HotSpotOptions,
) -> Vec<Flame> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    if frames.len() == 1 || opts.min_flicker_k <= 0.0 {
        return detect_flames(first, fire, opts);
    }
    let mut fused = first.clone();
    let mut readings: Vec<(f64, f64)> = Vec::with_capacity(frames.len());
    for (k, t) in fused.temp_k.iter_mut().enumerate() {
        // The valid readings' sums and hottest first: most pixels never read above the
        // threshold and need no fit.
        let (mut n, mut sum_x, mut sum_y) = (0usize, 0.0f64, 0.0f64);
        let mut hottest = f32::NEG_INFINITY;
        for (j, f) in frames.iter().enumerate() {
            let y = f.temp_k[k];
            if !y.is_nan() {
                n += 1;
                sum_x += j as f64;
                sum_y += y as f64;
                hottest = hottest.max(y);
            }
        }
        if n < 3 {
            *t = f32::NAN;
            continue;
        }
        let (mx, my) = (sum_x / n as f64, sum_y / n as f64);
        if hottest as f64 <= opts.threshold_k {
            *t = fused.ambient_k as f32;
            continue;
        }
        readings.clear();
        readings.extend(
            frames
                .iter()
                .enumerate()
                .filter(|(_, f)| !f.temp_k[k].is_nan())
                .map(|(j, f)| (j as f64, f.temp_k[k] as f64)),
        );
        let sxx: f64 = readings.iter().map(|r| (r.0 - mx).powi(2)).sum();
        let sxy: f64 = readings.iter().map(|r| (r.0 - mx) * (r.1 - my)).sum();
        let slope = sxy / sxx;
        let (lo, hi) = readings
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                let res = r.1 - (my + slope * (r.0 - mx));
                (lo.min(res), hi.max(res))
            });
        *t = if hi - lo >= opts.min_flicker_k {
            hottest
        } else {
            fused.ambient_k as f32
        };
    }
    detect_flames(&fused, fire, opts)
}

/// Pixel connectivity of a hot spot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Connectivity {
    /// Edge neighbours only.
    Four,
    /// Edge and corner neighbours.
    Eight,
}

/// Hot-spot detection options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct HotSpotOptions {
    /// A pixel is hot when it reads above this (K). Default 350 K: far above ambient plus
    /// noise, below a burning cell (≥ 1000 K at full intensity) — but an extinguished class A
    /// cell reads hot too until its char cools below it (the flicker test tells them apart).
    pub threshold_k: f64,
    /// Components with fewer pixels are ignored. Default 1.
    pub min_pixels: usize,
    /// Frames per look (Stage II), taken `frame_interval_s` apart from the same pose, or
    /// further apart for a fire whose flames puff more slowly ([`look_interval_s`]: the frames
    /// span half a puffing period at least). Default 4 over 0.3 s: half a period of a crib up
    /// to about 1.1 m across.
    pub frames: usize,
    /// Time between a look's frames (s), at least `time.control_period_s`. Default 0.1 s.
    pub frame_interval_s: f64,
    /// A flame's readings, less their trend over the frames, must span at least this much
    /// (K); 0 detects by temperature alone. Default 5 K: a flame just hot enough to pass the
    /// 350 K threshold swings by ±8.6 K (`FLICKER_FRACTION` of its 57 K above ambient), while
    /// the camera's default noise (σ 0.5 K) spans ≈ 1 K over 4 frames and char's cooling is a
    /// trend.
    pub min_flicker_k: f64,
    /// Default [`Connectivity::Eight`].
    pub connectivity: Connectivity,
}

impl Default for HotSpotOptions {
    fn default() -> Self {
        HotSpotOptions {
            threshold_k: 350.0,
            min_pixels: 1,
            frames: 4,
            frame_interval_s: 0.1,
            min_flicker_k: 5.0,
            connectivity: Connectivity::Eight,
        }
    }
}

/// A detected hot spot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flame {
    /// Where the centroid's ray hits the fire (world, m).
    pub world: Point3<f64>,
    /// Number of hot pixels.
    pub pixels: usize,
    /// Hottest reading (K).
    pub peak_temp_k: f64,
    /// Centroid in continuous image coordinates (x, y).
    pub centroid_px: (f64, f64),
}

/// Hot spots of a frame: pixels above the threshold (a dropped pixel by its neighbours'
/// vote), grouped into connected
/// components, each located by casting the ray through its centroid against the fire. If that
/// ray does not land within the component's range of depths (±0.25 m), e.g. when a component
/// wraps around a crib edge, the mean of the component's own pixel hit points is used instead.
/// Components are returned in raster order of their first pixel.
pub fn detect_flames(image: &ThermalImage, fire: &TestFire, opts: &HotSpotOptions) -> Vec<Flame> {
    let (w, h) = (image.width as usize, image.height as usize);
    let threshold = opts.threshold_k;
    let offsets: &[(i64, i64)] = match opts.connectivity {
        Connectivity::Four => &[(1, 0), (-1, 0), (0, 1), (0, -1)],
        Connectivity::Eight => &[
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ],
    };
    let neighbours = |k: usize| {
        let (u, v) = ((k % w) as i64, (k / w) as i64);
        offsets.iter().filter_map(move |&(du, dv)| {
            let (uu, vv) = (u + du, v + dv);
            (uu >= 0 && vv >= 0 && uu < w as i64 && vv < h as i64)
                .then(|| vv as usize * w + uu as usize)
        })
    };
    // A dropped pixel (NaN) is replaced by its neighbours' vote, as a thermal camera's
    // bad-pixel replacement does: hot when most of its valid neighbours are, so that dropouts
    // do not cut a flame into pieces.
    let above = |k: usize| image.temp_k[k] as f64 > threshold;
    let hot_mask: Vec<bool> = (0..w * h)
        .map(|k| {
            if !image.temp_k[k].is_nan() {
                return above(k);
            }
            let valid = neighbours(k).filter(|&kk| !image.temp_k[kk].is_nan());
            let (n, hot) = valid.fold((0, 0), |(n, hot), kk| (n + 1, hot + above(kk) as usize));
            2 * hot > n
        })
        .collect();
    let hot = |k: usize| hot_mask[k];
    let mut label = vec![false; w * h];
    let mut stack = Vec::new();
    let mut flames = Vec::new();
    for start in 0..w * h {
        if label[start] || !hot(start) {
            continue;
        }
        label[start] = true;
        stack.push(start);
        let (mut n, mut sx, mut sy, mut peak) = (0usize, 0.0, 0.0, f64::NEG_INFINITY);
        let (mut rmin, mut rmax) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut sum_p = Vector3::zeros();
        let mut n_p = 0usize;
        while let Some(k) = stack.pop() {
            let (u, v) = (k % w, k / w);
            n += 1;
            sx += u as f64 + 0.5;
            sy += v as f64 + 0.5;
            peak = peak.max(image.temp_k[k] as f64);
            let r = image.range_m[k] as f64;
            if r.is_finite() {
                rmin = rmin.min(r);
                rmax = rmax.max(r);
                let (o, d) = image.ray_world(u as f64 + 0.5, v as f64 + 0.5);
                sum_p += (o + d.into_inner() * r).coords;
                n_p += 1;
            }
            for kk in neighbours(k) {
                if !label[kk] && hot(kk) {
                    label[kk] = true;
                    stack.push(kk);
                }
            }
        }
        if n < opts.min_pixels {
            continue;
        }
        let (cx, cy) = (sx / n as f64, sy / n as f64);
        let (o, d) = image.ray_world(cx, cy);
        let by_ray = fire
            .cast_ray(&o, &d, image.max_range_m)
            .filter(|hit| hit.distance_m >= rmin - 0.25 && hit.distance_m <= rmax + 0.25)
            .map(|hit| hit.point);
        let world = match by_ray {
            Some(p) => p,
            None if n_p > 0 => Point3::from(sum_p / n_p as f64),
            None => continue,
        };
        flames.push(Flame {
            world,
            pixels: n,
            peak_temp_k: peak,
            centroid_px: (cx, cy),
        });
    }
    flames
}
