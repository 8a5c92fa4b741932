//! Rerun recordings of a mission: the robot from its URDF animated by per-joint transforms,
//! the test fire with its cells coloured by state, paths, the spray cone, the thermal image
//! and its detections, the A/K/C points, stage changes, and plots like the paper's
//! Figs. 11, 12, 14 and 15, on a `sim_time` timeline, with a default blueprint.
//!
//! The recorder observes the mission ([`Observer`]); it never steers it. Plots are buffered
//! and sent as columns (one chunk per series and flush) because a 1 kHz series logged row by
//! row costs more than the simulation; 3D state is logged at `rate_3d_hz`.
//!
//! A file recording is written to `FILE.partial` and renamed to FILE by [`Recorder::finish`],
//! so a run that fails leaves no half-written recording behind; a SIGINT or SIGTERM removes
//! `FILE.partial` (see `interrupt`).

mod blueprint;
pub mod chart;
mod labels;
mod plots;
pub mod rate_chart;
mod robot;
mod scene;
pub mod sweep_chart;
pub mod trials_chart;
mod viewer;

use std::net::{TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::fire::{Flame, ThermalImage};
use crate::interrupt::partial_path;
use crate::mission::stage2::SprayStop;
use crate::mission::timeline::Stage;
use crate::mission::{Mission, Observer, StepView};
use crate::scenario::RecordRates;
use plots::Plots;

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    File(PathBuf),
    /// A running viewer's gRPC address, e.g. `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
}

/// The address `rerun` listens on by default.
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{what}: {message}")]
    Rerun { what: String, message: String },
    #[error("cannot connect to {url}: no viewer answers (start `rerun` first)")]
    NoViewer { url: String },
    #[error("cannot write the recording {file}: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

pub(crate) fn rerun_err(what: &str, e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun {
        what: what.to_string(),
        message: e.to_string(),
    }
}

/// How long to wait for a viewer to accept a TCP connection before starting.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);

/// How long `finish` waits for a viewer to take what was logged.
pub const DELIVERY_TIMEOUT: Duration = Duration::from_secs(10);

/// Fails fast when nothing listens at the viewer's address. The Rerun client would retry
/// forever, and once its queue is full every log call, the final flush and the drop of the
/// stream block: a run with no viewer would never end.
fn probe_viewer(url: &str) -> Result<rerun::external::re_uri::ProxyUri, RecordError> {
    use rerun::external::re_uri::RedapUri;
    let uri: RedapUri = url
        .parse()
        .map_err(|e| rerun_err(&format!("cannot connect to {url}"), e))?;
    let RedapUri::Proxy(proxy) = uri else {
        return Err(rerun_err(
            &format!("cannot connect to {url}"),
            "not a viewer's proxy address (rerun+http://HOST:PORT/proxy)",
        ));
    };
    let authority = format!("{}:{}", proxy.origin.host, proxy.origin.port);
    let addrs = authority
        .to_socket_addrs()
        .map_err(|e| rerun_err(&format!("cannot connect to {url}"), e))?;
    for addr in addrs {
        if TcpStream::connect_timeout(&addr, CONNECT_TIMEOUT).is_ok() {
            return Ok(proxy);
        }
    }
    Err(RecordError::NoViewer {
        url: url.to_string(),
    })
}

/// Every thermal frame is shown at 1/this of the camera's resolution.
pub const THERMAL_DOWNSAMPLE: u32 = 2;
/// The recording's own frames are taken at 1/this of the camera's resolution (each pixel
/// shown as 2 × 2): their rays cost the most of a recording, a quarter of them a quarter.
pub const FEED_DOWNSAMPLE: u32 = 4;

/// The recording's own thermal camera, for frames between the mission's looks.
struct ThermalFeed {
    camera: crate::fire::ThermalCamera,
    mount: nalgebra::Isometry3<f64>,
    detection: crate::fire::HotSpotOptions,
    next_t: f64,
}

impl ThermalFeed {
    fn new(mission: &Mission, rates: &RecordRates) -> Option<Self> {
        let mount = mission.model.camera_mount?;
        if rates.thermal_hz <= 0.0 {
            return None;
        }
        let full = &mission.scenario.camera;
        let config = crate::fire::CameraConfig {
            width: (full.width / FEED_DOWNSAMPLE).max(1),
            height: (full.height / FEED_DOWNSAMPLE).max(1),
            ..full.clone()
        };
        // Its own noise stream, apart from the mission camera's.
        let camera =
            crate::fire::ThermalCamera::new(config, mission.scenario.seed ^ 0x7e_c0_4d).ok()?;
        Some(Self {
            camera,
            mount,
            detection: mission.scenario.stage2.detection,
            next_t: 0.0,
        })
    }
}

/// Robot frames buffered before a flush (4 s at 25 Hz).
const ROBOT_FLUSH_FRAMES: usize = 100;

/// The timeline everything is logged on.
pub const TIMELINE: &str = "sim_time";

pub struct Recorder {
    rec: RecordingStream,
    target: Target,
    rates: RecordRates,
    next_3d: f64,
    plot_steps: u64,
    plots: Plots,
    robot: robot::RobotLogger,
    scene: scene::SceneLogger,
    /// First error met while logging (the run goes on; `finish` reports it).
    error: Option<RecordError>,
    /// What a viewer did not take (`--connect`).
    losses: Option<std::sync::Arc<viewer::Losses>>,
    /// What the default layout frames.
    framing: blueprint::Framing,
    thermal: Option<ThermalFeed>,
}

/// The 3D eye's target and distance: trajectory II and the fire, from the planned path.
fn framing(mission: &Mission) -> blueprint::Framing {
    let path = mission.stage1.path();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for i in 0..=64 {
        let p = path.at(path.perimeter * f64::from(i) / 64.0);
        lo = [lo[0].min(p.x), lo[1].min(p.y)];
        hi = [hi[0].max(p.x), hi[1].max(p.y)];
    }
    let half = (0.5 * (hi[0] - lo[0]))
        .hypot(0.5 * (hi[1] - lo[1]))
        .max(1.0);
    blueprint::Framing {
        target: [
            (0.5 * (lo[0] + hi[0])) as f32,
            (0.5 * (lo[1] + hi[1])) as f32,
            0.5,
        ],
        radius: (1.25 * half) as f32,
        ranges: Vec::new(),
        thermal_k: (mission.fire_model.ambient_k, scene::THERMAL_MAX_K),
        thermal_px: [
            (mission.scenario.camera.width / THERMAL_DOWNSAMPLE).max(1),
            (mission.scenario.camera.height / THERMAL_DOWNSAMPLE).max(1),
        ],
    }
}

impl Recorder {
    /// Opens the recording and logs what never changes: the robot's geometry, the fire, the
    /// planned paths and points, the blueprint.
    pub fn start(
        target: Target,
        mission: &Mission,
        rates: RecordRates,
    ) -> Result<Self, RecordError> {
        let builder = RecordingStreamBuilder::new("firetwin");
        let mut losses = None;
        let rec = match &target {
            Target::File(file) => crate::interrupt::locked(|cleanup| {
                let partial = partial_path(file);
                cleanup.remove_on_signal(&partial);
                builder.save(&partial).map_err(|e| {
                    let _ = std::fs::remove_file(&partial);
                    cleanup.forget(&partial);
                    rerun_err(&format!("cannot create {}", file.display()), e)
                })
            })?,
            Target::Connect(url) => {
                let proxy = probe_viewer(url)?;
                let rec = builder
                    .buffered()
                    .map_err(|e| rerun_err(&format!("cannot connect to {url}"), e))?;
                let (sink, lost) = viewer::BoundedGrpcSink::new(rerun::sink::GrpcSink::new(proxy));
                rec.set_sink(Box::new(sink));
                losses = Some(lost);
                rec
            }
        };
        let framing = framing(mission);
        // A failure here must not leave the file behind either.
        let fixed = (|| {
            // A viewer gets the layout first; a file gets it at the end, with the plots'
            // value ranges known.
            if matches!(target, Target::Connect(_)) {
                blueprint::send(&rec, &framing).map_err(|e| rerun_err("blueprint", e))?;
            }
            plots::log_styles(&rec).map_err(|e| rerun_err("plots", e))?;
            // The thermal image's border (ambient reads black in the colour map).
            let [w, h] = framing.thermal_px.map(|v| v as f32);
            rec.log_static(
                "camera/frame",
                &rerun::Boxes2D::from_mins_and_sizes([[0.0, 0.0]], [[w, h]])
                    .with_colors([rerun::Color::from_rgb(90, 90, 90)]),
            )
            .map_err(|e| rerun_err("thermal image", e))?;
            let robot =
                robot::RobotLogger::new(&rec, &mission.model).map_err(|e| rerun_err("robot", e))?;
            let scene =
                scene::SceneLogger::new(&rec, mission).map_err(|e| rerun_err("scene", e))?;
            Ok((robot, scene))
        })();
        let (robot, scene) = match fixed {
            Ok(parts) => parts,
            Err(e) => {
                drop(rec);
                if let Target::File(file) = &target {
                    crate::interrupt::remove(&partial_path(file));
                }
                return Err(e);
            }
        };
        Ok(Self {
            rec,
            target,
            rates,
            next_3d: 0.0,
            plot_steps: 0,
            plots: Plots::new(&mission.model),
            robot,
            scene,
            error: None,
            losses,
            framing,
            thermal: ThermalFeed::new(mission, &rates),
        })
    }

    fn keep(&mut self, result: Result<(), impl std::fmt::Display>, what: &str) {
        if let Err(e) = result {
            if self.error.is_none() {
                self.error = Some(rerun_err(what, e));
            }
        }
    }

    /// The arm and the chassis in sync at each K (the report's `timing_s.edges`): one line
    /// of the mission log at the time the chassis reached K, with when the arm was back in
    /// its carry pose and the difference. Known only once the run is over, so logged then.
    pub fn log_sync(&mut self, edges: &[crate::report::Edge]) {
        for (i, e) in edges.iter().enumerate() {
            // A K not reached has no time to log it at.
            let Some(chassis_at_k) = e.chassis_at_k else {
                continue;
            };
            // On a whole microsecond: the timeline's readers convert to microseconds.
            self.rec
                .set_duration_secs(TIMELINE, (chassis_at_k * 1e6).round() / 1e6);
            let result = self.rec.log(
                "log/mission",
                &rerun::TextLog::new(format!(
                    "sync: K{}: the chassis at {:.3} s, the arm back in carry at {:.3} s \
                     ({:+.1} ms; K planned at {:.3} s)",
                    i + 2,
                    chassis_at_k,
                    e.arm_done,
                    1e3 * (e.arm_done - chassis_at_k),
                    e.planned_k
                ))
                .with_level(rerun::TextLogLevel::INFO),
            );
            self.keep(result, "text log");
        }
    }

    /// Sends what is buffered, closes the stream and, for a file, moves it into place.
    ///
    /// For a viewer, the wait is bounded by [`DELIVERY_TIMEOUT`]: a viewer that went away
    /// or stopped reading gives `Ok(Some(warning))` (the run's result stands; the recording
    /// was not all delivered).
    pub fn finish(mut self) -> Result<Option<String>, RecordError> {
        let result = self.plots.flush(&self.rec);
        self.keep(result, "plots");
        let result = self.robot.flush(&self.rec);
        self.keep(result, "robot");
        let result = self.scene.finish(&self.rec);
        self.keep(result, "paths");
        if matches!(self.target, Target::File(_)) {
            self.framing.ranges = self.plots.ranges().to_vec();
            let result = blueprint::send(&self.rec, &self.framing);
            self.keep(result, "blueprint");
        }
        if let Some(e) = self.error.take() {
            self.abort();
            return Err(e);
        }
        match self.target.clone() {
            Target::File(file) => {
                self.rec
                    .flush_blocking()
                    .map_err(|e| rerun_err("flush", e))?;
                drop(self.rec);
                crate::interrupt::rename(&partial_path(&file), &file).map_err(|source| {
                    RecordError::Io {
                        file: file.clone(),
                        source,
                    }
                })?;
                Ok(None)
            }
            Target::Connect(url) => {
                // Flushing and dropping a gRPC stream can block without end on a viewer that
                // stopped reading: do both on a thread and wait a bounded time.
                let rec = self.rec;
                let (done_tx, done_rx) = std::sync::mpsc::channel();
                std::thread::spawn(move || {
                    let result = rec.flush_with_timeout(DELIVERY_TIMEOUT);
                    drop(rec);
                    let _ = done_tx.send(result);
                });
                let lost = self.losses.as_ref().and_then(|l| l.warning(&url));
                Ok(
                    match done_rx.recv_timeout(DELIVERY_TIMEOUT + Duration::from_secs(2)) {
                        _ if lost.is_some() => lost,
                        Ok(Ok(())) => None,
                        Ok(Err(e)) => Some(format!(
                            "the viewer at {url} did not take all of the recording: {e}"
                        )),
                        Err(_) => Some(format!(
                            "the viewer at {url} did not take the recording within {} s",
                            DELIVERY_TIMEOUT.as_secs()
                        )),
                    },
                )
            }
        }
    }

    /// Drops the recording; a file target leaves nothing behind.
    pub fn abort(self) {
        let target = self.target.clone();
        drop(self.rec);
        if let Target::File(file) = &target {
            crate::interrupt::remove(&partial_path(file));
        }
    }
}

impl Recorder {
    /// A frame of the recording's own camera when one is due, with its hot spots.
    fn thermal_frame(&mut self, step: &StepView) {
        let Some(feed) = self.thermal.as_mut() else {
            return;
        };
        if step.t + 1e-9 < feed.next_t {
            return;
        }
        feed.next_t = step.t + 1.0 / self.rates.thermal_hz;
        let c = &step.sensed.chassis;
        let chassis = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(c.x, c.y, 0.0),
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), c.phi),
        );
        let pose = chassis * feed.mount;
        let Ok(image) = feed.camera.capture(step.fire, step.field, &pose) else {
            return;
        };
        let hot = crate::fire::detect_flames(&image, step.fire, &feed.detection);
        self.rec.set_duration_secs(TIMELINE, step.t);
        let magnify = FEED_DOWNSAMPLE / THERMAL_DOWNSAMPLE;
        let result = self
            .scene
            .camera(&self.rec, step.t, &image, &hot, (1, magnify), "H");
        self.keep(result, "thermal image");
    }
}

impl Observer for Recorder {
    fn stage(&mut self, t: f64, stage: Stage, message: &str) {
        self.rec.set_duration_secs(TIMELINE, t);
        let result = self.rec.log(
            "log/mission",
            &rerun::TextLog::new(format!("{stage}: {message}"))
                .with_level(rerun::TextLogLevel::INFO),
        );
        self.keep(result, "text log");
    }

    fn step(&mut self, step: &StepView) {
        self.plot_steps += 1;
        if self
            .plot_steps
            .is_multiple_of(u64::from(self.rates.plot_every.max(1)))
        {
            self.plots.push(step);
            if self.plots.len() >= plots::FLUSH_ROWS {
                let result = self.plots.flush(&self.rec);
                self.keep(result, "plots");
            }
        }
        if step.t + 1e-9 >= self.next_3d {
            self.next_3d = step.t + 1.0 / self.rates.rate_3d_hz;
            self.rec.set_duration_secs(TIMELINE, step.t);
            let bodies = step.plant.bodies();
            self.robot.push(step, bodies.as_ref());
            if self.robot.len() >= ROBOT_FLUSH_FRAMES {
                let result = self.robot.flush(&self.rec);
                self.keep(result, "robot");
            }
            let result = self.scene.log(&self.rec, step, bodies.as_ref());
            self.keep(result, "scene");
        }
        self.thermal_frame(step);
        let result = self.scene.labels.check(&self.rec, step.t, step.field);
        self.keep(result, "detections");
    }

    fn stops(&mut self, t: f64, stops: &[SprayStop]) {
        self.rec.set_duration_secs(TIMELINE, t);
        let result = self.scene.stops(&self.rec, stops);
        self.keep(result, "spray positions");
    }

    fn wants_frames(&self) -> bool {
        true
    }
    fn camera(&mut self, t: f64, image: &ThermalImage, flames: &[Flame]) {
        self.rec.set_duration_secs(TIMELINE, t);
        let result = self
            .scene
            .camera(&self.rec, t, image, flames, (THERMAL_DOWNSAMPLE, 1), "F");
        self.keep(result, "thermal image");
    }
}
