//! The world around the robot: ground, test fire and its cells, paths, the spray cone, the
//! A/K/C points, the thermal image and its detections.

use nalgebra::{Isometry3, Point3, Vector3};
use rerun::RecordingStream;

use super::labels::Labels;
use super::robot::transform;
use crate::control_loop::BodyView;
use crate::fire::{CellPhase, FireField, Flame, ThermalImage};
use crate::mission::stage2::SprayStop;
use crate::mission::{Mission, StepView};

type Result = std::result::Result<(), rerun::RecordingStreamError>;

/// Cell colours and paths are logged at most this often (Hz): they change slowly and the
/// growing paths cost O(n) per frame.
const SLOW_HZ: f64 = 10.0;
/// The deposit (kg/m²) drawn as a ball the size of its cell.
pub const AGENT_FULL_KG_M2: f64 = 1.0;

/// Contact force arrows: metres of arrow per newton (1 kN → 1 m).
pub const CONTACT_M_PER_N: f64 = 1e-3;

pub struct SceneLogger {
    chassis_path: Vec<[f32; 3]>,
    nozzle_path: Vec<[f32; 3]>,
    nozzle_ref_path: Vec<[f32; 3]>,
    next_slow: f64,
    cone_visible: bool,
    pub labels: Labels,
}

fn p3(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

fn cell_color(field: &FireField, i: usize) -> rerun::Color {
    let cell = field.cell(i);
    match cell.phase {
        CellPhase::Burning => {
            let k = (0.4 + 0.6 * cell.intensity).clamp(0.0, 1.0);
            rerun::Color::from_rgb((255.0 * k) as u8, (90.0 * k) as u8, 0)
        }
        CellPhase::Reigniting { .. } => rerun::Color::from_rgb(255, 200, 40),
        CellPhase::Out if cell.agent_kg_m2 > 0.0 => rerun::Color::from_rgb(230, 230, 240),
        CellPhase::Out => rerun::Color::from_rgb(70, 60, 55),
    }
}

/// The top of the thermal image's colour map (K): a wood-crib flame.
pub const THERMAL_MAX_K: f64 = 1100.0;

/// A frame's temperatures at `1/factor` of its resolution (the mean of each `factor`²
/// block's readings, NaN-free; 0 where every reading dropped out), rounded to whole kelvin:
/// what the viewer shows. Returns the pixels and the size.
pub fn thermal_pixels(image: &ThermalImage, factor: u32) -> (Vec<u16>, [u32; 2]) {
    let f = factor.max(1);
    let (w, h) = (image.width / f, image.height / f);
    let (w, h) = (w.max(1), h.max(1));
    let mut out = Vec::with_capacity((w * h) as usize);
    for v in 0..h {
        for u in 0..w {
            let (mut sum, mut n) = (0.0f64, 0u32);
            for dv in 0..f {
                for du in 0..f {
                    let (x, y) = (u * f + du, v * f + dv);
                    if x < image.width && y < image.height {
                        let t = image.temp_k[(y * image.width + x) as usize];
                        if t.is_finite() {
                            sum += f64::from(t);
                            n += 1;
                        }
                    }
                }
            }
            out.push(if n == 0 {
                0
            } else {
                (sum / f64::from(n)).round().clamp(0.0, 65535.0) as u16
            });
        }
    }
    (out, [w, h])
}

/// Each pixel `k` × `k` times.
fn magnified(pixels: &[u16], [w, h]: [u32; 2], k: u32) -> (Vec<u16>, [u32; 2]) {
    if k <= 1 {
        return (pixels.to_vec(), [w, h]);
    }
    let mut out = Vec::with_capacity(pixels.len() * (k * k) as usize);
    for row in pixels.chunks(w as usize) {
        let wide: Vec<u16> = row
            .iter()
            .flat_map(|&p| std::iter::repeat_n(p, k as usize))
            .collect();
        for _ in 0..k {
            out.extend_from_slice(&wide);
        }
    }
    (out, [w * k, h * k])
}

impl SceneLogger {
    pub fn new(
        rec: &RecordingStream,
        mission: &Mission,
    ) -> std::result::Result<Self, rerun::RecordingStreamError> {
        rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        rec.log_static(
            "world/ground",
            &rerun::Boxes3D::from_centers_and_sizes([[0.0, 0.0, -0.005]], [[10.0, 8.0, 0.01]])
                .with_colors([rerun::Color::from_rgb(150, 155, 150)])
                .with_fill_mode(rerun::FillMode::Solid),
        )?;
        for (k, part) in mission.fire.parts().iter().enumerate() {
            let Some(cuboid) = part.shape.as_cuboid() else {
                continue;
            };
            let h = cuboid.half_extents;
            let path = format!("world/fire/parts/{k}");
            rec.log_static(path.as_str(), &transform(&part.isometry()))?;
            let color = if part.kind.is_solid() {
                rerun::Color::from_rgb(120, 85, 50)
            } else {
                rerun::Color::from_rgb(90, 90, 95)
            };
            rec.log_static(
                path.as_str(),
                &rerun::Boxes3D::from_half_sizes([[h.x, h.y, h.z]]).with_colors([color]),
            )?;
        }
        let cells = mission.fire.cells();
        rec.log_static(
            "world/fire/cells",
            &rerun::Points3D::new(cells.iter().map(|c| p3(&c.centre)))
                .with_radii([0.5 * mission.fire.cell_size_m() as f32]),
        )?;
        // Trajectory II as planned, its junction points A1…A8 and landmarks K1…K5.
        let plan = &mission.stage1;
        let path = plan.path();
        let n = 400;
        let strip: Vec<[f32; 3]> = (0..=n)
            .map(|i| {
                let p = path.at(path.perimeter * i as f64 / n as f64);
                [p.x as f32, p.y as f32, 0.01]
            })
            .collect();
        rec.log_static(
            "world/paths/chassis_reference",
            &rerun::LineStrips3D::new([strip])
                .with_colors([rerun::Color::from_rgb(40, 120, 255)])
                .with_radii([0.01]),
        )?;
        let a: Vec<[f32; 3]> = (1..=8)
            .map(|i| {
                let p = path.a_point(i);
                [p.x as f32, p.y as f32, 0.02]
            })
            .collect();
        rec.log_static(
            "world/points/A",
            &rerun::Points3D::new(a)
                .with_labels((1..=8).map(|i| format!("A{i}")))
                .with_colors([rerun::Color::from_rgb(40, 120, 255)])
                .with_radii([0.04]),
        )?;
        rec.log_static(
            "world/points/K",
            &rerun::Points3D::new(plan.k().iter().map(|k| [k.x as f32, k.y as f32, 0.03]))
                .with_labels(plan.k().iter().map(|k| k.name.clone()))
                .with_colors([rerun::Color::from_rgb(255, 255, 255)])
                .with_radii([0.05]),
        )?;
        Ok(Self {
            chassis_path: Vec::new(),
            nozzle_path: Vec::new(),
            nozzle_ref_path: Vec::new(),
            next_slow: 0.0,
            cone_visible: false,
            labels: Labels::new(&mission.fire),
        })
    }

    pub fn log(
        &mut self,
        rec: &RecordingStream,
        step: &StepView,
        bodies: Option<&BodyView>,
    ) -> Result {
        let s = step.sample;
        if let Some(bodies) = bodies {
            self.contacts(rec, bodies)?;
        }
        if let Some(spray) = step.spray {
            let axis = spray.axis.into_inner();
            // Two unit vectors across the axis.
            let a = axis
                .cross(&Vector3::z())
                .try_normalize(1e-9)
                .unwrap_or(Vector3::x());
            let b = axis.cross(&a);
            // At its true length: the spray's range.
            let r = spray.range_m * spray.half_angle_rad.tan();
            let tip = spray.origin;
            let base = tip + axis * spray.range_m;
            let ring: Vec<[f32; 3]> = (0..=24)
                .map(|i| {
                    let t = i as f64 / 24.0 * std::f64::consts::TAU;
                    p3(&(base + r * (t.cos() * a + t.sin() * b)))
                })
                .collect();
            let mut strips = vec![ring.clone()];
            for k in (0..24).step_by(4) {
                strips.push(vec![p3(&tip), ring[k]]);
            }
            rec.log(
                "world/spray/cone",
                &rerun::LineStrips3D::new(strips)
                    .with_colors([rerun::Color::from_unmultiplied_rgba(240, 240, 255, 200)])
                    .with_radii([0.006]),
            )?;
            self.cone_visible = true;
        } else if self.cone_visible {
            rec.log("world/spray/cone", &rerun::Clear::flat())?;
            self.cone_visible = false;
        }
        rec.log(
            "world/points/nozzle",
            &rerun::Points3D::new([[s.nozzle[0] as f32, s.nozzle[1] as f32, s.nozzle[2] as f32]])
                .with_radii([0.025])
                .with_colors([rerun::Color::from_rgb(40, 90, 220)]),
        )?;
        if step.t + 1e-9 < self.next_slow {
            return Ok(());
        }
        self.next_slow = step.t + 1.0 / SLOW_HZ;
        let colors: Vec<rerun::Color> = (0..step.field.cell_count())
            .map(|i| cell_color(step.field, i))
            .collect();
        rec.log(
            "world/fire/cells",
            &rerun::Points3D::update_fields().with_colors(colors),
        )?;
        self.log_agent(rec, step)?;
        self.chassis_path
            .push([s.chassis[0] as f32, s.chassis[1] as f32, 0.015]);
        self.nozzle_path
            .push([s.nozzle[0] as f32, s.nozzle[1] as f32, s.nozzle[2] as f32]);
        self.nozzle_ref_path.push([
            s.nozzle_ref[0] as f32,
            s.nozzle_ref[1] as f32,
            s.nozzle_ref[2] as f32,
        ]);
        self.log_paths(rec)
    }

    /// The agent on each wetted cell: a pale blue ball over the cell whose area grows with the
    /// deposit (kg/m²), at most the cell's size at [`AGENT_FULL_KG_M2`].
    fn log_agent(&self, rec: &RecordingStream, step: &StepView) -> Result {
        let cells = step.fire.cells();
        let half = 0.5 * step.fire.cell_size_m();
        let (mut at, mut radii) = (Vec::new(), Vec::new());
        for (i, cell) in cells.iter().enumerate() {
            let kg = step.field.cell(i).agent_kg_m2;
            if kg > 0.0 {
                at.push(p3(&cell.centre));
                radii.push((half * (kg / AGENT_FULL_KG_M2).sqrt().min(1.0)) as f32);
            }
        }
        if at.is_empty() {
            return Ok(());
        }
        rec.log(
            "world/fire/agent",
            &rerun::Points3D::new(at)
                .with_radii(radii)
                .with_colors([rerun::Color::from_unmultiplied_rgba(170, 210, 255, 230)]),
        )
    }

    /// The track contacts: where each station touches the ground, and the ground's force
    /// there as an arrow (their own entities, so the viewer can hide either).
    fn contacts(&self, rec: &RecordingStream, bodies: &BodyView) -> Result {
        let points: Vec<[f32; 3]> = bodies.contacts.iter().map(|c| p3(&c.point)).collect();
        rec.log(
            "world/contacts/points",
            &rerun::Points3D::new(points.iter().copied())
                .with_radii([0.012])
                .with_colors([rerun::Color::from_rgb(255, 230, 0)]),
        )?;
        rec.log(
            "world/contacts/forces",
            &rerun::Arrows3D::from_vectors(bodies.contacts.iter().map(|c| {
                let v = c.force_n * CONTACT_M_PER_N;
                [v.x as f32, v.y as f32, v.z as f32]
            }))
            .with_origins(points)
            .with_radii([0.006])
            .with_colors([rerun::Color::from_rgb(255, 230, 0)]),
        )
    }

    fn log_paths(&self, rec: &RecordingStream) -> Result {
        for (entity, path, color) in [
            (
                "world/paths/chassis_actual",
                &self.chassis_path,
                rerun::Color::from_rgb(255, 140, 0),
            ),
            (
                "world/paths/nozzle_actual",
                &self.nozzle_path,
                rerun::Color::from_rgb(40, 90, 220),
            ),
            (
                "world/paths/nozzle_reference",
                &self.nozzle_ref_path,
                rerun::Color::from_rgb(120, 220, 255),
            ),
        ] {
            if path.len() >= 2 {
                rec.log(
                    entity,
                    &rerun::LineStrips3D::new([path.clone()])
                        .with_colors([color])
                        .with_radii([0.008]),
                )?;
            }
        }
        Ok(())
    }

    /// The last state of the growing paths.
    pub fn finish(&self, rec: &RecordingStream) -> Result {
        self.log_paths(rec)
    }

    pub fn stops(&self, rec: &RecordingStream, stops: &[SprayStop]) -> Result {
        if stops.is_empty() {
            return Ok(());
        }
        rec.log(
            "world/points/C",
            &rerun::Points3D::new(stops.iter().map(|s| [s.c.x as f32, s.c.y as f32, 0.04]))
                .with_labels((1..=stops.len()).map(|i| format!("C{i}")))
                .with_colors([rerun::Color::from_rgb(0, 220, 120)])
                .with_radii([0.05]),
        )
    }

    /// One thermal frame at `t`: the temperatures colour-mapped (inferno over [ambient,
    /// 1100 K]) at `1/shrink` of the image's resolution, each pixel drawn `magnify` ×
    /// `magnify` (`(shrink, magnify)`), and the camera in 3D; its flames (or hot spots) go to
    /// [`Labels`], which shows them while they burn.
    pub fn camera(
        &mut self,
        rec: &RecordingStream,
        t: f64,
        image: &ThermalImage,
        flames: &[Flame],
        (shrink, magnify): (u32, u32),
        what: &str,
    ) -> Result {
        let (pixels, [w, h]) = thermal_pixels(image, shrink);
        let (pixels, [w, h]) = magnified(&pixels, [w, h], magnify);
        let bytes: Vec<u8> = pixels.iter().flat_map(|p| p.to_le_bytes()).collect();
        rec.log(
            "camera/thermal",
            &rerun::DepthImage::from_data_type_and_bytes(
                bytes,
                [w, h],
                rerun::ChannelDatatype::U16,
            )
            .with_meter(1.0)
            .with_colormap(rerun::components::Colormap::Inferno)
            .with_depth_range([image.ambient_k, THERMAL_MAX_K]),
        )?;
        let scale = magnify.max(1) as f32 / shrink.max(1) as f32;
        let eye = Point3::from(image.pose.translation.vector);
        self.labels.frame(t, eye, flames, scale, what);
        let pose: &Isometry3<f64> = &image.pose;
        rec.log("world/thermal_camera", &transform(pose))?;
        rec.log(
            "world/thermal_camera",
            &rerun::Pinhole::from_focal_length_and_resolution(
                [image.focal_px as f32, image.focal_px as f32],
                [image.width as f32, image.height as f32],
            )
            .with_camera_xyz(rerun::components::ViewCoordinates::FLU)
            .with_image_plane_distance(0.5),
        )?;
        Ok(())
    }
}
