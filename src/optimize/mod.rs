//! Design optimisation: argmin's particle swarm over `--vary KEY=LO:HI` (the sweep's keys:
//! URDF dimensions and masses, scenario values), each evaluation one mission per scenario,
//! the constraints of [`constraints`] ranked feasible-first.
//!
//! The swarm works in the unit cube (each key scaled to its bounds), so that metres,
//! kilograms and speeds move alike. Particle 0 starts at the user's design (clamped into the
//! bounds), the others at seeded random points; every round evaluates the whole swarm at once
//! on a rayon pool. Rounds are `budget / particles` (the first is the start), so a run makes
//! at most `budget` evaluations. A run is a pure function of its inputs and the seed: each
//! evaluation is deterministic and the swarm's random numbers come from one ChaCha8 stream
//! drawn on one thread, so the trace does not depend on `--jobs`.
//!
//! Ranking (Deb's feasible-first rules, as one cost for the swarm): a feasible point costs
//! its objective; an infeasible one [`INFEASIBLE`] plus its violation (how far outside the
//! constraints it is), a refused one (the planner or the loader turned it down)
//! [`INFEASIBLE`] + [`REFUSED`]. So any feasible point beats any infeasible one, and among
//! infeasible points the less violating wins.

pub mod constraints;
pub mod trace;

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use argmin::core::{CostFunction, Executor, PopulationState, SyncAlias};
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use indicatif::ProgressBar;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::mission::physics::PlantKind;
use crate::mission::{Mission, MissionError};
use crate::robot::model::ArmFrame;
use crate::robot::RobotModel;
use crate::scenario::Scenario;
use crate::sweep::keys::{ArmDimension, Target, UrdfKey};
use crate::sweep::{urdf_variant, Base, SweepError, VariantRun};
use constraints::{Constraints, MissionFigures};
use trace::{Evaluation, Status};

/// The cost of an infeasible point before its violation.
pub const INFEASIBLE: f64 = 1e9;
/// Added for a point that could not be run at all.
pub const REFUSED: f64 = 1e6;
/// The tipping margin a design must keep by default (m): a tenth of the shipped chassis'
/// half-width, a design assumption (docs/assumptions.md).
pub const MIN_TIP_MARGIN_M: f64 = 0.05;
/// Particles: 4 + 2 per key, at most this many.
const MAX_PARTICLES: usize = 20;

#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    #[error("--vary {arg}: {problem}")]
    Vary { arg: String, problem: String },
    #[error("{flag}: {problem}")]
    Flag { flag: &'static str, problem: String },
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error("the optimiser: {0}")]
    Solver(String),
}

/// What the optimisation minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Mass of the arm's links (turret to nozzle), kg, from the URDF
    #[value(name = "arm_mass")]
    ArmMass,
    /// Largest applied joint torque of any joint in any mission, N·m
    #[value(name = "peak_joint_torque")]
    PeakJointTorque,
    /// a1 + a2 + a3 + a4 + a5, m: the arm no longer than the fires need
    #[value(name = "link_length_sum")]
    LinkLengthSum,
    /// The longest mission time K1 → End, s
    #[value(name = "mission_time")]
    MissionTime,
}

impl Objective {
    pub fn name(self) -> &'static str {
        match self {
            Objective::ArmMass => "arm_mass",
            Objective::PeakJointTorque => "peak_joint_torque",
            Objective::LinkLengthSum => "link_length_sum",
            Objective::MissionTime => "mission_time",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Objective::ArmMass => "kg",
            Objective::PeakJointTorque => "N·m",
            Objective::LinkLengthSum => "m",
            Objective::MissionTime => "s",
        }
    }

    /// The value for a variant's URDF and its missions (None: not known without a run).
    fn value(self, model: Option<&RobotModel>, figures: Option<&[MissionFigures]>) -> Option<f64> {
        match self {
            Objective::ArmMass => model.map(|m| {
                ArmFrame::ALL
                    .iter()
                    .map(|&f| m.arm_bodies[f as usize].mass)
                    .sum()
            }),
            Objective::LinkLengthSum => model.map(|m| {
                let g = &m.geometry;
                g.a1 + g.a2 + g.a3 + g.a4 + g.a5
            }),
            Objective::PeakJointTorque => {
                figures.map(|f| f.iter().map(|x| x.peak_torque_nm).fold(0.0, f64::max))
            }
            Objective::MissionTime => {
                figures.map(|f| f.iter().map(|x| x.total_s).fold(0.0, f64::max))
            }
        }
    }
}

/// One `--vary KEY=LO:HI`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Vary {
    pub key: String,
    pub lo: f64,
    pub hi: f64,
    #[serde(skip)]
    pub target: Target,
    /// The scenario value is an integer (`seed`): the search takes whole numbers.
    #[serde(skip)]
    pub whole: bool,
}

impl Vary {
    pub fn parse(text: &str) -> Result<Self, OptimizeError> {
        let bad = |problem: String| OptimizeError::Vary {
            arg: text.to_string(),
            problem,
        };
        let (key, range) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=LO:HI".into()))?;
        let key = key.trim();
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let [lo, hi] = parts[..] else {
            return Err(bad(format!("expected LO:HI after '=', found '{range}'")));
        };
        let number = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("'{s}' is not a finite number")))
        };
        let (lo, hi) = (number(lo)?, number(hi)?);
        if !(lo < hi) {
            return Err(bad(format!("LO must be below HI ({lo} ≥ {hi})")));
        }
        let target = Target::of_key(key).map_err(bad)?;
        Ok(Self {
            key: key.to_string(),
            lo,
            hi,
            target,
            whole: false,
        })
    }

    fn arg(&self) -> String {
        format!("{}={}:{}", self.key, self.lo, self.hi)
    }

    /// The value at `u` in [0, 1].
    pub fn at(&self, u: f64) -> f64 {
        let v = self.lo + u.clamp(0.0, 1.0) * (self.hi - self.lo);
        if self.whole {
            return v.round().clamp(self.lo.ceil(), self.hi.floor());
        }
        // 12 significant digits, as the sweep's values (the URDF gets readable numbers).
        format!("{v:.11e}").parse().expect("a formatted f64 parses")
    }

    fn unit_of(&self, v: f64) -> f64 {
        ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
    }
}

/// The settings of a run.
#[derive(Debug, Clone)]
pub struct Settings {
    pub objective: Objective,
    pub seed: u64,
    pub budget: usize,
    pub jobs: usize,
    pub plant: PlantKind,
    /// The tipping margin every design must keep (m).
    pub min_tip_margin_m: f64,
}

/// A checked optimisation problem.
pub struct Optimize {
    pub vary: Vec<Vary>,
    pub settings: Settings,
    bases: Vec<Base>,
    targets: Vec<Target>,
    /// The user's design, one value per key (None: the key has no value to start from).
    pub start: Vec<Option<f64>>,
}

/// The user's value of a key.
fn current_value(base: &Base, target: &Target) -> Option<f64> {
    let model = &base.model;
    match target {
        Target::Urdf(UrdfKey::Arm(d)) => {
            let g = &model.geometry;
            Some(match d {
                ArmDimension::A1 => g.a1,
                ArmDimension::A2 => g.a2,
                ArmDimension::A3 => g.a3,
                ArmDimension::A4 => g.a4,
                ArmDimension::A5 => g.a5,
                ArmDimension::D1 => g.d1,
                ArmDimension::Y5p => g.y5p,
            })
        }
        Target::Urdf(UrdfKey::TrackGauge) => Some(model.chassis.track_gauge),
        Target::Urdf(UrdfKey::Mass(link)) => model
            .urdf
            .links
            .iter()
            .find(|l| &l.name == link)
            .map(|l| l.inertial.mass.value),
        Target::Scenario(path) => match base.scenario_value(path) {
            Some(toml::Value::Float(f)) => Some(*f),
            Some(toml::Value::Integer(i)) => Some(*i as f64),
            _ => None,
        },
    }
}

impl Optimize {
    /// Parses and checks everything before anything runs: the keys, their bounds (each must
    /// give a URDF the loader accepts and a scenario the mission accepts; a design the
    /// planner refuses is an infeasible point, not an input error), and the scenarios (all
    /// on one URDF, since one URDF comes out).
    pub fn new(
        scenarios: &[PathBuf],
        vary: &[String],
        settings: Settings,
    ) -> Result<Self, OptimizeError> {
        let mut vary = vary
            .iter()
            .map(|s| Vary::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        if vary.is_empty() {
            return Err(OptimizeError::Flag {
                flag: "--vary",
                problem: "at least one KEY=LO:HI is needed".into(),
            });
        }
        for (i, v) in vary.iter().enumerate() {
            if vary[..i].iter().any(|w| w.key == v.key) {
                return Err(OptimizeError::Vary {
                    arg: v.arg(),
                    problem: format!("{} is given twice", v.key),
                });
            }
        }
        if settings.budget == 0 {
            return Err(OptimizeError::Flag {
                flag: "--budget",
                problem: "must be at least 1 evaluation".into(),
            });
        }
        if !(settings.min_tip_margin_m.is_finite()) {
            return Err(OptimizeError::Flag {
                flag: "--min-tip-margin",
                problem: "must be a finite length (m)".into(),
            });
        }
        let bases = scenarios
            .iter()
            .map(|s| Base::load(s, settings.plant))
            .collect::<Result<Vec<_>, _>>()?;
        for b in &bases[1..] {
            if b.urdf() != bases[0].urdf() {
                return Err(OptimizeError::Flag {
                    flag: "SCENARIO",
                    problem: format!(
                        "{} uses {} and {} uses {}: the scenarios must share one URDF (one \
                         URDF comes out)",
                        bases[0].scenario_name, bases[0].urdf_name, b.scenario_name, b.urdf_name
                    ),
                });
            }
        }
        let targets: Vec<Target> = vary.iter().map(|v| v.target.clone()).collect();
        for v in &mut vary {
            if let Target::Scenario(path) = &v.target {
                v.whole = matches!(bases[0].scenario_value(path), Some(toml::Value::Integer(_)));
                if v.whole && v.lo.ceil() > v.hi.floor() {
                    return Err(OptimizeError::Vary {
                        arg: v.arg(),
                        problem: format!(
                            "{} takes whole numbers; there is none in [LO, HI]",
                            v.key
                        ),
                    });
                }
            }
        }
        for v in &vary {
            for base in &bases {
                base.check_target(&v.key, &v.target, &[v.lo, v.hi])
                    .map_err(|problem| OptimizeError::Vary {
                        arg: v.arg(),
                        problem,
                    })?;
                for (name, bound) in [("LO", v.lo), ("HI", v.hi)] {
                    check_bound(base, v, bound).map_err(|problem| OptimizeError::Vary {
                        arg: v.arg(),
                        problem: format!(
                            "{name} = {bound} is outside {}'s valid range: {problem}",
                            v.key
                        ),
                    })?;
                }
            }
        }
        let start = vary
            .iter()
            .map(|v| current_value(&bases[0], &v.target))
            .collect();
        Ok(Self {
            vary,
            settings,
            bases,
            targets,
            start,
        })
    }

    pub fn particles(&self) -> usize {
        (4 + 2 * self.vary.len())
            .min(MAX_PARTICLES)
            .min(self.settings.budget)
    }

    pub fn rounds(&self) -> usize {
        self.settings.budget / self.particles()
    }

    pub fn evaluations(&self) -> usize {
        self.particles() * self.rounds()
    }

    pub fn scenario_names(&self) -> Vec<String> {
        self.bases.iter().map(|b| b.scenario_name.clone()).collect()
    }

    pub fn urdf_name(&self) -> &str {
        &self.bases[0].urdf_name
    }

    pub fn urdf_abs(&self) -> &Path {
        self.bases[0].urdf()
    }

    /// The URDF text for key values `values` (the user's with the URDF keys set).
    pub fn urdf_for(&self, values: &[f64]) -> Result<String, String> {
        let changes: Vec<(&UrdfKey, f64)> = self
            .targets
            .iter()
            .zip(values)
            .filter_map(|(t, &v)| match t {
                Target::Urdf(k) => Some((k, v)),
                Target::Scenario(_) => None,
            })
            .collect();
        urdf_variant::write_variant(&self.bases[0].urdf_text, &changes)
    }

    /// Runs the swarm; the trace comes back in evaluation order.
    pub fn run(&self, progress: &ProgressBar) -> Result<Vec<Evaluation>, OptimizeError> {
        let dir = crate::sweep::temp_dir("firetwin-optimize-")?;
        let pool = crate::sweep::thread_pool(self.settings.jobs)?;
        let result = pool.install(|| self.swarm(dir.path(), progress));
        crate::sweep::done_with(dir);
        result
    }

    fn swarm(&self, dir: &Path, progress: &ProgressBar) -> Result<Vec<Evaluation>, OptimizeError> {
        let d = self.vary.len();
        let n = self.particles();
        let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
        let mut positions: Vec<Vec<f64>> = Vec::with_capacity(n);
        positions.push(
            self.vary
                .iter()
                .zip(&self.start)
                .map(|(v, s)| s.map_or(0.5, |s| v.unit_of(s)))
                .collect(),
        );
        while positions.len() < n {
            positions.push((0..d).map(|_| rng.random_range(0.0..1.0)).collect());
        }
        let velocities: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..d).map(|_| rng.random_range(-0.5..0.5)).collect())
            .collect();
        let problem = Problem {
            optimize: self,
            dir,
            progress,
            trace: Mutex::new(Vec::new()),
        };
        let costs = problem.evaluate_all(&positions)?;
        let particles: Vec<Particle<Vec<f64>, f64>> = positions
            .into_iter()
            .zip(velocities)
            .zip(costs)
            .map(|((p, v), c)| Particle::new(p, c, v))
            .collect();
        let rounds = self.rounds();
        if rounds > 1 {
            let solver =
                ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), n).with_rng_generator(rng);
            let problem = &problem;
            Executor::new(problem, solver)
                .configure(|state: PopulationState<Particle<Vec<f64>, f64>, f64>| {
                    state.population(particles).max_iters(rounds as u64 - 1)
                })
                .run()
                .map_err(|e| match e.downcast::<SweepError>() {
                    Ok(sweep) => OptimizeError::Sweep(sweep),
                    Err(e) => OptimizeError::Solver(e.to_string()),
                })?;
        }
        Ok(problem
            .trace
            .into_inner()
            .unwrap_or_else(|e| e.into_inner()))
    }

    /// One evaluation: every scenario's mission with the key values `values`.
    fn evaluate(
        &self,
        index: usize,
        round: usize,
        values: Vec<f64>,
        root: &Path,
    ) -> Result<Evaluation, SweepError> {
        let model = self
            .urdf_for(&values)
            .ok()
            .and_then(|text| RobotModel::from_text(Path::new(self.urdf_name()), &text).ok());
        let mut figures = Vec::new();
        let mut refused: Option<String> = None;
        for (k, base) in self.bases.iter().enumerate() {
            let dir = root.join(format!("e{index}s{k}"));
            std::fs::create_dir(&dir).map_err(|source| SweepError::Io {
                file: dir.clone(),
                source,
            })?;
            let run = base.run_targets(&dir, &self.targets, &values);
            let _ = std::fs::remove_dir_all(&dir);
            match run? {
                VariantRun::Refused { reason, .. } => {
                    refused = Some(reason);
                    break;
                }
                VariantRun::Ran(ran) => {
                    figures.push(MissionFigures::of(&ran.mission, &ran.outcome, &ran.report))
                }
            }
        }
        let objective = self.settings.objective;
        let min_tip = self.settings.min_tip_margin_m;
        Ok(match refused {
            Some(reason) => Evaluation {
                index,
                round,
                values,
                objective: objective.value(model.as_ref(), None),
                status: Status::Refused,
                cost: INFEASIBLE + REFUSED,
                violation: None,
                constraints: None,
                reason,
            },
            None => {
                let c = Constraints::of(&figures);
                let violation = c.violation(min_tip);
                let value = objective.value(model.as_ref(), Some(&figures));
                let broken = c.broken(min_tip);
                let (status, cost, reason) = match (&broken, value) {
                    (None, Some(v)) if v.is_finite() => (Status::Feasible, v, String::new()),
                    (None, _) => (
                        Status::Infeasible,
                        INFEASIBLE + 1.0,
                        "the objective is not a finite number".into(),
                    ),
                    (Some(why), _) => {
                        let failed = figures.iter().find(|f| !f.pass).map(|f| f.reason.clone());
                        let why = match failed {
                            Some(r) => format!("{why}: {r}"),
                            None => why.clone(),
                        };
                        (
                            Status::Infeasible,
                            INFEASIBLE + violation.min(REFUSED / 2.0),
                            why,
                        )
                    }
                };
                Evaluation {
                    index,
                    round,
                    values,
                    objective: value,
                    status,
                    cost,
                    violation: Some(violation),
                    constraints: Some(c),
                    reason,
                }
            }
        })
    }
}

/// A bound is valid when its URDF loads and its scenario parses and passes the mission's
/// value checks; the planner's refusals (reach, rates, torques) are left to the search.
fn check_bound(base: &Base, vary: &Vary, value: f64) -> Result<(), String> {
    let scenario_file = Path::new(&base.scenario_name);
    match &vary.target {
        Target::Urdf(key) => {
            let text = urdf_variant::write_variant(&base.urdf_text, &[(key, value)])?;
            RobotModel::from_text(Path::new(&base.urdf_name), &text)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }
        Target::Scenario(path) => {
            let text = base.render_scenario(&[(path, value)], base.urdf())?;
            let scenario = Scenario::from_text(scenario_file, &text).map_err(|e| e.to_string())?;
            // The scenario's checks of a value name its key; other refusals (the top spray
            // out of reach, a gain below the disturbance bound it implies) are the design's,
            // for the search to rank.
            let names_key = |message: &str| message.contains(&vary.key);
            let valid = match scenario.validate(scenario_file) {
                Ok(valid) => valid,
                Err(e) if !names_key(&e.to_string()) => return Ok(()),
                Err(e) => return Err(e.to_string()),
            };
            match Mission::from_parts(valid, scenario_file, base.model.clone()) {
                Ok(_) | Err(MissionError::Plan { .. }) => Ok(()),
                Err(MissionError::Invalid { message, .. }) if !names_key(&message) => Ok(()),
                Err(e) => Err(e.to_string()),
            }
        }
    }
}

/// The swarm's view of the problem: costs in bulk on the current rayon pool.
struct Problem<'a> {
    optimize: &'a Optimize,
    dir: &'a Path,
    progress: &'a ProgressBar,
    trace: Mutex<Vec<Evaluation>>,
}

impl Problem<'_> {
    /// Evaluates `points` (unit cube) in parallel and appends them to the trace in order.
    fn evaluate_all(&self, points: &[Vec<f64>]) -> Result<Vec<f64>, SweepError> {
        let first = self.trace.lock().unwrap_or_else(|e| e.into_inner()).len();
        let round = first / self.optimize.particles().max(1);
        let evaluations = points
            .par_iter()
            .enumerate()
            .map(|(i, u)| {
                let values = self
                    .optimize
                    .vary
                    .iter()
                    .zip(u)
                    .map(|(v, &x)| v.at(x))
                    .collect();
                let e = self.optimize.evaluate(first + i, round, values, self.dir);
                self.progress.inc(1);
                e
            })
            .collect::<Result<Vec<_>, _>>()?;
        let costs = evaluations.iter().map(|e| e.cost).collect();
        self.trace
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .extend(evaluations);
        Ok(costs)
    }
}

impl CostFunction for &Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, param: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.evaluate_all(std::slice::from_ref(param))?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, argmin::core::Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: argmin::core::SendAlias,
        Self: SyncAlias,
    {
        let points: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        Ok(self.evaluate_all(&points)?)
    }
}

/// The best evaluation: feasible first, then the lowest cost, then the earliest.
pub fn best(trace: &[Evaluation]) -> Option<&Evaluation> {
    trace.iter().min_by(|a, b| {
        a.cost
            .partial_cmp(&b.cost)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.index.cmp(&b.index))
    })
}
