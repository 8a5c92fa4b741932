//! One run of a prepared mission on a plant: the control periods of each segment, the
//! valve, the fire's updates, the camera's looks, Stage II's stops, and the outcome.

use nalgebra::{Point3, Vector3, Vector4};

use crate::control_loop::{
    ControlMetrics, Controllers, Lookahead, LoopConfig, Plant, RunLog, Sample, Sensed,
};
use crate::fire::{
    detect_flames, detect_flames_in_frames, look_interval_s, FireField, Flame, Spray, ThermalCamera,
};
use crate::plan::{ChassisMotion, ChassisReference};

use super::aim::nozzle_world;
use super::extinguisher::Extinguisher;
use super::faults;
use super::look::LookStations;
use super::observer::{Observer, StepView};
use super::outcome::{count_by_surface, Ending, Outcome, SurfaceTally};
use super::stage2::plan_stops;
use super::timeline::{AimedSpray, Drive, Hold, Segment, Stage};
use super::Mission;
use crate::scenario::ValveMode;

/// The camera noise stream of the Home frame (the run's own frames use stream 0).
const HOME_FRAME_STREAM: u64 = 1;

/// The mutable state of one run.
pub(super) struct Runner<'a, P: Plant> {
    m: &'a Mission,
    plant: &'a mut P,
    observer: &'a mut dyn Observer,
    controllers: Controllers,
    field: FireField,
    camera: ThermalCamera,
    /// The Home frame's camera: the same camera on a noise stream of its own
    /// ([`Observer::wants_frames`]).
    home_camera: ThermalCamera,
    dt: f64,
    fire_every: u64,
    steps: u64,
    t: f64,
    extinguisher: Extinguisher,
    samples: Vec<Sample>,
    ending: Option<Ending>,
    last_reference: ChassisReference,
    /// The configuration the controllers were set up with (logged with the samples).
    config: LoopConfig,
    sensors: faults::FaultySensors,
    /// Since when no cell has burned (mission time), if none burns now.
    out_since: Option<f64>,
}

impl<'a, P: Plant> Runner<'a, P> {
    pub(super) fn new(
        m: &'a Mission,
        plant: &'a mut P,
        config: &LoopConfig,
        observer: &'a mut dyn Observer,
    ) -> Self {
        let dt = m.scenario.time.control_period_s;
        let start = plant.sense();
        let controllers = Controllers::new(&m.model, config, &start)
            .expect("the run configuration was validated in prepare");
        let mut field = FireField::new(&m.fire, m.fire_model.clone(), m.agent_effect.clone())
            .expect("the calibrations were validated in prepare");
        if let Some(unevenness) = m.draw.preburn_unevenness {
            let fuel = crate::scenario::variation::preburn_fuel(
                m.fire.cell_count(),
                unevenness,
                m.draw.fuel_seed,
            );
            field.set_preburn_fuel(&fuel);
        }
        if m.draw.wind.is_some() {
            let [wx, wy] = m.draw.wind_vector();
            field.blow_cloud(&m.fire, nalgebra::Vector3::new(wx, wy, 0.0));
        }
        let pose_correlation_s = if m.draw.sensors {
            m.scenario.variation.pose_correlation_s
        } else {
            0.0
        };
        let camera = ThermalCamera::new(m.scenario.camera.clone(), m.scenario.seed)
            .expect("the camera was validated in prepare");
        let home_camera = camera.on_stream(HOME_FRAME_STREAM);
        Self {
            m,
            plant,
            observer,
            controllers,
            field,
            camera,
            home_camera,
            dt,
            fire_every: (m.scenario.time.fire_period_s / dt).round() as u64,
            steps: 0,
            t: 0.0,
            extinguisher: Extinguisher::new(
                m.scenario.extinguisher.charge_kg.get(),
                m.flow_kg_s,
                m.scenario.extinguisher.valve_delay_s.get(),
                m.scenario.extinguisher.valve,
            ),
            samples: Vec::new(),
            ending: None,
            last_reference: m.stage1.chassis_reference(0.0),
            config: *config,
            sensors: faults::FaultySensors::new(
                &m.scenario.faults,
                m.scenario.seed,
                pose_correlation_s,
                dt,
            ),
            out_since: None,
        }
    }

    /// Runs one segment from its start; returns false once the test has ended.
    fn segment(&mut self, segment: Segment) -> bool {
        let n = (segment.duration() / self.dt).round() as u64;
        let stage = segment.stage();
        // Numbers the segment for the controllers' look ahead: no two segments start at the
        // same step (an empty one runs none).
        let segment_number = self.steps;
        for k in 0..n {
            if self.t >= self.m.scenario.time.max_sim_s.get() {
                self.ending = Some(Ending::TimeLimit);
                return false;
            }
            let local = k as f64 * self.dt;
            let sensed = self.plant.sense();
            let read = if self.m.scenario.faults.sensors_exact() {
                sensed
            } else {
                self.sensors.read(&sensed)
            };
            // The nozzle compensates the chassis as the controllers see it.
            let actual = ChassisMotion {
                x: read.chassis.x,
                y: read.chassis.y,
                phi: read.chassis.phi,
                v: read.chassis.v,
                w: read.chassis.w,
                v_lat: read.v_lateral,
                ..ChassisMotion::default()
            };
            let Ok(reference) = segment.at(&self.m.model, local, Some(&actual)) else {
                self.ending = Some(Ending::Diverged);
                return false;
            };
            self.last_reference = reference.chassis;
            let (now, start) = (self.t, local);
            let chassis_ahead = move |tau: f64| segment.chassis_at(tau - now + start);
            let ahead = Lookahead {
                segment: segment_number,
                reference: &chassis_ahead,
            };
            let mut sample = match self.controllers.step(
                self.t,
                &read,
                &reference.chassis,
                &reference.arm,
                Some(ahead),
                self.plant,
            ) {
                Ok(s) => s,
                Err(_) => {
                    self.ending = Some(Ending::Diverged);
                    return false;
                }
            };
            sample.phase = reference.arm.phase;
            if !self.m.scenario.faults.sensors_exact() {
                self.controllers
                    .measure_truth(&mut sample, &sensed, &reference.chassis);
            }
            let requested = self.extinguisher.requested(reference.valve_open);
            let spray = self.valve(requested, &sensed);
            self.steps += 1;
            self.t = self.steps as f64 * self.dt;
            if self.steps.is_multiple_of(self.fire_every) {
                self.update_fire();
            }
            self.observer.step(&StepView {
                t: sample.t,
                plant: &*self.plant,
                stage,
                sample: &sample,
                sensed: &sensed,
                spray: spray.as_ref(),
                field: &self.field,
                fire: &self.m.fire,
                agent_remaining_kg: self.extinguisher.remaining_kg(),
            });
            self.samples.push(sample);
            if self.extinguisher.exhausted() {
                self.update_fire();
                self.ending = Some(Ending::AgentExhausted);
                self.observer
                    .stage(self.t, stage, "agent exhausted: the test ends");
                return false;
            }
        }
        true
    }

    /// The valve over this control period and, while it is open, the spray from where the
    /// nozzle is (sensed).
    fn valve(&mut self, requested: bool, sensed: &Sensed) -> Option<Spray> {
        let open = self.extinguisher.open(self.t, self.dt, requested)?;
        let c = &sensed.chassis;
        let motion = ChassisMotion {
            x: c.x,
            y: c.y,
            phi: c.phi,
            ..Default::default()
        };
        let (origin, axis) = nozzle_world(&self.m.model, &motion, &sensed.q);
        let sp = &self.m.scenario.spray;
        // A wind bends the jet: the agent leaves at the jet's speed along the nozzle's axis
        // and drifts with the air.
        let [wx, wy] = self.m.draw.wind_vector();
        let axis = axis.normalize() * sp.jet_speed_mps.get() + Vector3::new(wx, wy, 0.0);
        let spray = Spray {
            origin,
            axis: nalgebra::Unit::new_normalize(axis),
            half_angle_rad: sp.half_angle_deg.to_radians(),
            range_m: sp.range_m.get(),
            flow_kg_s: self.extinguisher.flow_kg_s(),
        };
        self.extinguisher.sprayed(spray, open);
        Some(spray)
    }

    /// Deposits the agent sprayed since the last update (with the latest cone) and advances
    /// the fire by the time since then.
    fn update_fire(&mut self) {
        let elapsed = self.t - self.field.time_s();
        let (spray, open_s) = self.extinguisher.take_pending();
        if let Some(spray) = spray {
            self.field
                .deposit(&self.m.fire, &spray, open_s)
                .expect("spray from a validated cone");
        }
        if elapsed > 0.0 {
            self.field
                .step(&self.m.fire, elapsed)
                .expect("fire step with a positive time");
        }
        if self.field.burning_count() > 0 {
            self.out_since = None;
        } else if self.out_since.is_none() {
            self.out_since = Some(self.t);
        }
    }

    /// A thermal frame from where the chassis is now, and the hot spots it shows, for the
    /// observer: the run does not use it.
    fn home_frame(&mut self) {
        let m = self.m;
        let Some(pose) = m.camera_pose(&self.chassis_motion()) else {
            return;
        };
        let image = self
            .home_camera
            .capture(&m.fire, &self.field, &pose)
            .expect("camera on a validated fire");
        let flames = detect_flames(&image, &m.fire, &m.scenario.stage2.detection);
        self.observer.camera(self.t, &image, &flames);
    }

    /// Stage II's look: frames from where the chassis stopped, `detection.frames` of them
    /// [`look_interval_s`] apart while the robot holds still (the arm at `q_hold`), and the flames among their hot
    /// spots (what flickers; see [`detect_flames_in_frames`]). Also returns how many hot
    /// spots the first frame's temperature alone shows (flames and glowing char).
    fn look_for_flames(&mut self, q_hold: Vector4<f64>) -> (Vec<Flame>, usize) {
        let m = self.m;
        let opts = m.scenario.stage2.detection;
        let Some(pose) = m.camera_pose(&self.chassis_motion()) else {
            return (Vec::new(), 0);
        };
        let hold = Hold {
            chassis: self.last_reference,
            q_hold,
            duration_s: look_interval_s(&opts, &m.fire),
        };
        // The robot holds still between the frames: their rays are cast once.
        let trace = self.camera.trace(&m.fire, &pose);
        let mut frames = Vec::new();
        for k in 0..opts.frames.max(1) {
            if k > 0 {
                if !self.segment(Segment::Hold(&hold)) {
                    break;
                }
                self.update_fire();
            }
            let image = self
                .camera
                .shade(&trace, &m.fire, &self.field)
                .expect("camera on a validated fire");
            // Every frame of the look is shown; the flames with the last, once told apart.
            if k + 1 < opts.frames.max(1) {
                self.observer.camera(self.t, &image, &[]);
            }
            frames.push(image);
        }
        let hot_spots = detect_flames(&frames[0], &m.fire, &opts).len();
        let flames = detect_flames_in_frames(&frames, &m.fire, &opts);
        let last = frames.last().expect("at least one frame");
        self.observer.camera(self.t, last, &flames);
        (flames, hot_spots)
    }

    /// The drive to Stage II's next look station from arc length `s_now`, if one sees cells
    /// no look has and the run can afford it: the drive, the look's frames and one attack
    /// (blend and dwell) within the time left and, with a continuous valve (agent flows while
    /// the chassis drives), within the agent left.
    fn next_look(
        &self,
        stations: &mut LookStations,
        s_now: f64,
        q_arm: Vector4<f64>,
    ) -> Option<(f64, Drive)> {
        let m = self.m;
        let drive_to = |s: f64| self.drive(s_now, s, q_arm);
        let opts = &m.scenario.stage2.detection;
        let look_s = opts.frames.max(1).saturating_sub(1) as f64 * look_interval_s(opts, &m.fire);
        let attack_s = m.scenario.spray.blend_s.get() + m.scenario.stage2.dwell_s.get();
        let mut left_s = m.scenario.time.max_sim_s.get() - self.t;
        if m.scenario.extinguisher.valve == ValveMode::Continuous {
            left_s = left_s.min(self.extinguisher.remaining_kg() / self.extinguisher.flow_kg_s());
        }
        let affordable =
            |s: f64| Segment::Drive(&drive_to(s)).duration() + look_s + attack_s <= left_s;
        stations.next(s_now, affordable).map(|s| (s, drive_to(s)))
    }

    /// Stage II's drive along trajectory II from arc length `from` to `to` at the path's speed
    /// and acceleration, the arm held at `q_arm`.
    fn drive(&self, from: f64, to: f64, q_arm: Vector4<f64>) -> Drive {
        let path_cfg = &self.m.stage1.config().chassis;
        Drive::new(
            &self.m.stage1,
            from,
            to,
            path_cfg.speed_mps,
            path_cfg.max_accel_mps2,
            q_arm,
        )
    }

    fn chassis_motion(&self) -> ChassisMotion {
        let c = self.plant.sense().chassis;
        ChassisMotion {
            x: c.x,
            y: c.y,
            phi: c.phi,
            ..Default::default()
        }
    }

    pub(super) fn run(mut self) -> Outcome {
        let m = self.m;
        let flames_initial = self
            .field
            .burning_clusters(&m.fire)
            .expect("the field is the mission's own fire's")
            .len();
        self.observer
            .stage(0.0, Stage::StageI, "Home: Stage I starts");
        // A first thermal frame from Home: what the camera sees of the fully involved fire.
        if self.observer.wants_frames() {
            self.home_frame();
        }
        let mut alive = self.segment(Segment::StageI(&m.stage1));
        let stage1_samples = self.samples.len();
        let t_k1 = m.stage1.k()[0].t;
        let t_k5 = m.stage1.t_last_k();
        if let (true, Some(top)) = (alive, &m.top_spray) {
            self.observer
                .stage(self.t, Stage::TopSpray, "K5: spraying the top (point A)");
            alive = self.segment(Segment::Spray(top));
        }
        self.update_fire();
        let after_stage1 = count_by_surface(&m.fire, &self.field);
        let mut stops = Vec::new();
        let mut unreachable = 0;
        let mut detected = 0;
        let mut hot_spots_stage2 = 0;
        if alive {
            let sp = &m.scenario.spray;
            let max_miss = sp.aim_distance_m.get() * sp.half_angle_deg.to_radians().tan();
            let mut s_now = self.last_reference.s;
            // Between stops the arm holds its last aimed pose: the drives are short, and a
            // return to the carry pose and back would cost two blends per flame.
            let mut q_arm = m.stage1_end_pose();
            // The first look from where Stage I stopped; over a tray, then from the further
            // look stations that see what the looks so far could not (none after a lap).
            let mut stations = m.look_stations(s_now);
            for look in 0.. {
                if look > 0 {
                    let Some((s_look, drive)) = self.next_look(&mut stations, s_now, q_arm) else {
                        break;
                    };
                    alive = self.segment(Segment::Drive(&drive));
                    if !alive {
                        break;
                    }
                    s_now = s_look;
                }
                let (flames, hot_spots) = self.look_for_flames(q_arm);
                detected += flames.len();
                hot_spots_stage2 += hot_spots;
                alive = self.ending.is_none();
                let points: Vec<Point3<f64>> = flames
                    .iter()
                    .take(m.scenario.stage2.max_flames)
                    .map(|f| f.world)
                    .collect();
                let (planned, missed) = plan_stops(
                    &m.model,
                    m.stage1.path(),
                    &points,
                    s_now,
                    sp.aim_distance_m.get(),
                    max_miss,
                );
                unreachable += missed.len();
                self.observer.stops(self.t, &planned);
                self.observer.stage(
                    self.t,
                    Stage::StageII,
                    &format!(
                        "Stage II: the camera finds {} flame(s); {} spray position(s) C_i",
                        flames.len(),
                        planned.len()
                    ),
                );
                for stop in &planned {
                    if !alive {
                        break;
                    }
                    let drive = self.drive(s_now, stop.s, q_arm);
                    alive = self.segment(Segment::Drive(&drive));
                    if !alive {
                        break;
                    }
                    let chassis = ChassisReference {
                        s: stop.s,
                        x: stop.c.x,
                        y: stop.c.y,
                        phi: stop.c.phi,
                        ..ChassisReference::default()
                    };
                    let spray = AimedSpray::new(
                        Stage::StageII,
                        chassis,
                        stop.flame,
                        q_arm,
                        stop.aim.q,
                        sp.blend_s.get(),
                        m.scenario.stage2.dwell_s.get(),
                    )
                    .without_return();
                    q_arm = stop.aim.q;
                    alive = self.segment(Segment::Spray(&spray));
                    s_now = stop.s;
                }
                stops.extend(planned);
                if !alive {
                    break;
                }
            }
            if alive {
                self.observer.stage(self.t, Stage::StageII, "End");
            }
        }
        self.update_fire();
        let t_end = self.t;
        let ending = self.ending.unwrap_or(Ending::Completed);
        let burning_cells_end = self.field.burning_count();
        let surfaces = count_by_surface(&m.fire, &self.field)
            .into_iter()
            .zip(after_stage1)
            .map(|((surface, cells, end), (_, _, stage1))| SurfaceTally {
                surface,
                cells,
                burning_after_stage1: stage1,
                burning_end: end,
            })
            .collect();
        let flames_remaining = self
            .field
            .burning_clusters(&m.fire)
            .expect("the field is the mission's own fire's")
            .len();
        let fate = self.field.fate();
        let coverage = self.field.coverage();
        // The hold: EN 3's 3 minutes for class A unless the scenario shortens it.
        let model_hold = self.field.model().hold_s;
        let hold_s = m.scenario.time.hold_s.unwrap_or(model_hold);
        let reignited_at_s = if burning_cells_end == 0 {
            self.field
                .hold(&m.fire, hold_s, 0.1)
                .expect("validated hold")
                .reignited_at_s
        } else {
            None
        };
        let log = RunLog {
            plan: m.stage1.clone(),
            config: self.config,
            samples: self.samples[..stage1_samples].to_vec(),
            after: self.samples[stage1_samples..]
                .iter()
                .take_while(|x| x.t <= t_k5 + crate::control_loop::metrics::K_SEARCH_S)
                .copied()
                .collect(),
        };
        Outcome {
            ending,
            ended_at_s: t_end,
            stage1_metrics: ControlMetrics::from_log(&m.model, &log),
            t_k1,
            t_k5,
            t_end,
            stage1_samples,
            agent_used_kg: self.extinguisher.used_kg(),
            valve_open_s: self.extinguisher.open_s(),
            cells: m.fire.cell_count(),
            flames_initial,
            flames_detected_stage2: detected,
            hot_spots_stage2,
            flames_remaining,
            burning_cells_end,
            surfaces,
            stops,
            unreachable_flames: unreachable,
            hold_s,
            hold_shortened: hold_s < model_hold,
            reignited_at_s,
            fire_out_at_s: self.out_since.filter(|_| reignited_at_s.is_none()),
            steps: self.steps,
            sim_s: t_end,
            ledger: self.field.ledger(),
            fate,
            coverage,
            samples: self.samples,
        }
    }
}
