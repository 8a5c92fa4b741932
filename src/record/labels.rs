//! Detections shown while their flames burn: the thermal camera's boxes, the looks' flames in
//! 3D and the recording's own hot spots in 3D, each labelled with its flame's temperature now.
//!
//! A detection is tied to the fire cells within [`REACH_CELLS`] cells of where its ray hits
//! the fire. It is shown while one of them burns, with the hottest of them as its temperature
//! (the fire model's, without the flicker the camera reads), logged again every
//! [`REFRESH_S`] of simulated time, and dropped when none of them burns any more; an entity
//! left with nothing to show is cleared (`Clear`). A detection with no burning cell in reach
//! (glowing char) is not shown.

use nalgebra::Point3;
use rerun::RecordingStream;

use crate::fire::{FireField, Flame, TestFire};

type Result = std::result::Result<(), rerun::RecordingStreamError>;

/// A shown detection is logged again at least this often (s of simulated time).
pub const REFRESH_S: f64 = 1.0;
/// How often the detections are checked against the fire (s): a flame that goes out is
/// dropped within this.
pub const CHECK_S: f64 = 0.1;
/// The cells tied to a detection: centres within this many cell sizes of its ray's hit.
pub const REACH_CELLS: f64 = 1.5;

/// The boxes in the thermal image.
pub const BOXES: &str = "camera/thermal/detections";

/// One detection.
#[derive(Clone)]
struct Item {
    /// `F1`, `H2`, … (the temperature is added when logged).
    name: String,
    world: Point3<f64>,
    /// The box in the image as shown (pixels).
    center: [f32; 2],
    size: [f32; 2],
    cells: Vec<usize>,
}

/// Where a group is drawn.
#[derive(Clone, Copy)]
enum Draw {
    /// Boxes in the thermal image.
    Boxes,
    /// Points in 3D (labelled or not) and the rays from the camera to them.
    Points {
        points: &'static str,
        rays: &'static str,
        labelled: bool,
    },
}

/// The detections of one frame on one set of entities.
struct Group {
    draw: Draw,
    items: Vec<Item>,
    /// The camera's position when the frame was taken (the rays' start).
    eye: Point3<f64>,
    /// A new frame's detections wait here for the next check (at the frame's time), which
    /// has the fire's state to label them with.
    pending: Option<f64>,
    shown: bool,
    logged_at: f64,
}

impl Group {
    fn new(draw: Draw) -> Self {
        Self {
            draw,
            items: Vec::new(),
            eye: Point3::origin(),
            pending: None,
            shown: false,
            logged_at: f64::NEG_INFINITY,
        }
    }

    fn entities(&self) -> Vec<&'static str> {
        match self.draw {
            Draw::Boxes => vec![BOXES],
            Draw::Points { points, rays, .. } => vec![points, rays],
        }
    }

    /// Logs what is alive at `t` (or clears the entities when nothing is).
    fn log(&mut self, rec: &RecordingStream, t: f64, field: &FireField) -> Result {
        let temps: Vec<Option<f64>> = self.items.iter().map(|i| temperature(i, field)).collect();
        let mut k = 0;
        self.items.retain(|_| {
            k += 1;
            temps[k - 1].is_some()
        });
        let temps: Vec<f64> = temps.into_iter().flatten().collect();
        self.logged_at = t;
        if self.items.is_empty() {
            if self.shown {
                for entity in self.entities() {
                    rec.log(entity, &rerun::Clear::flat())?;
                }
                self.shown = false;
            }
            return Ok(());
        }
        self.shown = true;
        let labels: Vec<String> = self
            .items
            .iter()
            .zip(&temps)
            .map(|(i, k)| format!("{} {k:.0} K", i.name))
            .collect();
        let green = rerun::Color::from_rgb(0, 255, 120);
        match self.draw {
            Draw::Boxes => rec.log(
                BOXES,
                &rerun::Boxes2D::from_centers_and_sizes(
                    self.items.iter().map(|i| i.center),
                    self.items.iter().map(|i| i.size),
                )
                .with_labels(labels)
                .with_radii([0.8])
                .with_colors([green]),
            ),
            Draw::Points {
                points,
                rays,
                labelled,
            } => {
                let labels = if labelled { labels } else { Vec::new() };
                rec.log(
                    points,
                    &rerun::Points3D::new(self.items.iter().map(|i| p3(&i.world)))
                        .with_labels(labels)
                        .with_radii([0.05])
                        .with_colors([green]),
                )?;
                let eye = p3(&self.eye);
                rec.log(
                    rays,
                    &rerun::LineStrips3D::new(self.items.iter().map(|i| [eye, p3(&i.world)]))
                        .with_radii([0.004])
                        .with_colors([rerun::Color::from_unmultiplied_rgba(0, 255, 120, 160)]),
                )
            }
        }
    }
}

fn p3(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// The hottest burning cell of a detection (K), or None when none burns.
fn temperature(item: &Item, field: &FireField) -> Option<f64> {
    item.cells
        .iter()
        .filter(|&&c| field.cell(c).phase.is_burning())
        .map(|&c| field.temperature_k(c))
        .reduce(f64::max)
}

/// The thermal camera's boxes, the looks' flames and the recording's own hot spots.
pub struct Labels {
    centres: Vec<Point3<f64>>,
    reach_m: f64,
    boxes: Group,
    flames: Group,
    hot_spots: Group,
    next_check: f64,
}

impl Labels {
    pub fn new(fire: &TestFire) -> Self {
        Self {
            centres: fire.cells().iter().map(|c| c.centre).collect(),
            reach_m: REACH_CELLS * fire.cell_size_m(),
            boxes: Group::new(Draw::Boxes),
            flames: Group::new(Draw::Points {
                points: "world/points/F",
                rays: "world/rays/F",
                labelled: true,
            }),
            hot_spots: Group::new(Draw::Points {
                points: "world/points/hot_spots",
                rays: "world/rays/hot_spots",
                labelled: false,
            }),
            next_check: 0.0,
        }
    }

    /// A frame's detections (`what`: `F` for a look's flames, `H` for the recording's own hot
    /// spots), with the scale of the image as shown; logged at the next [`Labels::check`].
    pub fn frame(&mut self, t: f64, eye: Point3<f64>, flames: &[Flame], scale: f32, what: &str) {
        let items: Vec<Item> = flames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let side = (f.pixels as f32).sqrt().max(4.0) * scale;
                Item {
                    name: format!("{what}{}", i + 1),
                    world: f.world,
                    center: [
                        f.centroid_px.0 as f32 * scale,
                        f.centroid_px.1 as f32 * scale,
                    ],
                    size: [side, side],
                    cells: self
                        .centres
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| (*c - f.world).norm() <= self.reach_m)
                        .map(|(k, _)| k)
                        .collect(),
                }
            })
            .collect();
        let group = if what == "F" {
            &mut self.flames
        } else {
            &mut self.hot_spots
        };
        for g in [group, &mut self.boxes] {
            g.items = items.clone();
            g.eye = eye;
            g.pending = Some(t);
        }
    }

    /// Logs new frames' detections, drops those whose flame went out, and logs the rest
    /// again when [`REFRESH_S`] has passed; called at every step with the fire's state.
    pub fn check(&mut self, rec: &RecordingStream, t: f64, field: &FireField) -> Result {
        let pending = [&self.boxes, &self.flames, &self.hot_spots]
            .iter()
            .any(|g| g.pending.is_some());
        if !pending && t + 1e-9 < self.next_check {
            return Ok(());
        }
        for g in [&mut self.boxes, &mut self.flames, &mut self.hot_spots] {
            if let Some(at) = g.pending.take() {
                rec.set_duration_secs(super::TIMELINE, at);
                g.log(rec, at, field)?;
                continue;
            }
            if !g.shown {
                continue;
            }
            let gone = g.items.iter().any(|i| temperature(i, field).is_none());
            if gone || t + 1e-9 >= g.logged_at + REFRESH_S {
                rec.set_duration_secs(super::TIMELINE, t);
                g.log(rec, t, field)?;
            }
        }
        if t + 1e-9 >= self.next_check {
            self.next_check = t + CHECK_S;
        }
        Ok(())
    }
}
