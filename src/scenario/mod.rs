//! Scenario files (TOML): what a test engineer sets for one run. Unknown keys are refused;
//! units are in the key names; every error names the file, line, column and key.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Deserializer, Serialize};

use crate::control::{ArmSmcGains, ChassisSmcGains};
use crate::fire::{
    AgentEffectPatch, AgentKind, CameraConfig, FireClass, FireModelPatch, HotSpotOptions,
};
use crate::plan::{ChassisPathConfig, PassConfig};

pub mod faults;
pub mod record;
pub mod reference;
pub mod schema;
pub mod units;
pub mod validate;
pub mod variation;

pub use faults::Faults;
pub use record::RecordRates;
pub use validate::{PowderInUse, ValidParts, ValidScenario};
pub use variation::{Draw, Source, Variation};

/// A number that is finite and > 0: made only by reading a scenario or by [`Positive::new`],
/// so a layer that takes one never checks it again.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct Positive(f64);

/// A number that is finite and ≥ 0, made as a [`Positive`] is.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct NonNegative(f64);

impl Positive {
    /// `v` if it is finite and > 0.
    pub fn new(v: f64) -> Option<Self> {
        (v.is_finite() && v > 0.0).then_some(Self(v))
    }

    pub const fn get(self) -> f64 {
        self.0
    }
}

impl NonNegative {
    /// `v` if it is finite and ≥ 0.
    pub fn new(v: f64) -> Option<Self> {
        (v.is_finite() && v >= 0.0).then_some(Self(v))
    }

    pub const fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        Self::new(v).ok_or_else(|| {
            serde::de::Error::custom(format!("must be a finite number > 0, found {v}"))
        })
    }
}

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        Self::new(v).ok_or_else(|| {
            serde::de::Error::custom(format!("must be a finite number ≥ 0, found {v}"))
        })
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Extinguisher {
    /// The extinguishing agent.
    pub agent: AgentKind,
    /// Mass of agent in the extinguisher (kg).
    pub charge_kg: Positive,
    /// Time the full charge takes to leave the nozzle with the valve open (s): the mission
    /// must be done within it.
    pub discharge_time_s: Positive,
    /// Delay between the command to open the valve and agent leaving the nozzle.
    #[serde(default = "zero")]
    pub valve_delay_s: NonNegative,
    #[serde(default)]
    pub valve: ValveMode,
    /// The powder file (relative to the scenario) for `agent = "powder"`; absent: the shipped
    /// ABC powder (`powders/abc.toml`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<PathBuf>")]
    pub powder: Option<toml::Spanned<PathBuf>>,
    /// The powder itself when a program sets it in place of the file (`firetwin calibrate`).
    #[serde(skip)]
    pub powder_given: Option<crate::fire::Powder>,
}

/// When the nozzle's valve is open.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ValveMode {
    /// Opened at the start of the first pass and kept open until the end or until the charge
    /// runs out, as an extinguisher is discharged in a fire test.
    #[default]
    Continuous,
    /// Open only while the nozzle is on the fire: the passes, the top spray and each
    /// Stage II flame.
    OnTarget,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FireSpec {
    pub class: FireClass,
    /// The rating's number n of the test fire nA or nB (a class A crib n × 100 mm long, a
    /// class B tray of n litres); it must be a rating of the fire library.
    #[schemars(with = "u32")]
    pub rating: toml::Spanned<u32>,
    /// Burning and re-ignition calibration overrides (`[fire.model]`).
    #[serde(default)]
    pub model: FireModelPatch,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Relative to the scenario file.
    #[schemars(with = "PathBuf")]
    pub urdf: toml::Spanned<PathBuf>,
    /// Point mass at the nozzle (hose end, full nozzle), kg.
    #[serde(default = "zero")]
    pub payload_kg: NonNegative,
    /// The tracked chassis' slip model, a file written by `firetwin identify-slip` (relative
    /// to the scenario file). Without it the controllers on the Rapier plant assume tracks
    /// that do not slip, and only their feedback answers the slip.
    #[serde(default)]
    #[schemars(with = "Option<PathBuf>")]
    pub slip_model: Option<toml::Spanned<PathBuf>>,
    /// The model read from `slip_model` by [`Scenario::load_slip_model`].
    #[serde(skip)]
    pub slip: Option<crate::control::SlipModel>,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ChassisSpec {
    /// The chassis' cruise along trajectory II (m/s; the paper's 0.88 m/s).
    pub speed_mps: Positive,
    /// The chassis' rated ground speed (m/s), which the measured peak is held to in the
    /// report; without it, `speed_mps`. A plan may cruise below it to leave room for what the
    /// tracking adds on the Rapier plant (a chassis outside its corner runs faster).
    #[serde(default)]
    pub speed_limit_mps: Option<Positive>,
    /// Trajectory II: standoff, ramps, clearance (`speed_mps` here is taken from above).
    #[serde(default)]
    pub path: ChassisPathConfig,
    #[serde(default)]
    pub smc: ChassisSmcGains,
    /// The chassis SMC's gains on the Rapier plant (`--plant physics`), where the tracks slip
    /// and the drives lag; see [`ChassisSmcGains::physics`] for the design.
    #[serde(with = "PhysicsSmcGains", default = "ChassisSmcGains::physics")]
    pub physics_smc: ChassisSmcGains,
    /// The inner loop between the SMC and the tracks on the Rapier plant (see
    /// [`crate::control::TwistLoop`]); its `track_accel_mps2` is `[plant]
    /// track_max_accel_mps2`, not set here.
    #[serde(default)]
    pub twist_loop: crate::control::TwistLoopGains,
    /// Where the chassis is put down at Home off its reference: the error it starts from,
    /// which `settle_s` is measured on. `[variation]`'s placement is drawn around it.
    /// Without the table: [`StartupError::default`] before a lap, none at a tray's station
    /// (Home is the station there, and the chassis does not drive to correct it).
    #[serde(default)]
    pub startup_error: Option<StartupError>,
}

/// `[chassis.startup_error]`: the chassis' pose at Home against its reference there, along
/// and across the reference's heading (m, positive ahead and to the left) and in heading (°,
/// positive anticlockwise). A chosen input, as the paper's Fig. 15 starts its chassis off its
/// reference without saying by how much: 50 mm, 50 mm and 2° are what a robot driven onto its
/// mark by hand and not measured again is put down within.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StartupError {
    /// Along the reference's heading, positive ahead (within ±0.5 m).
    pub along_m: f64,
    /// Across it, positive to the left (within ±0.5 m).
    pub across_m: f64,
    /// In heading, positive anticlockwise (within ±15°).
    pub heading_deg: f64,
}

impl Default for StartupError {
    fn default() -> Self {
        Self {
            along_m: 0.05,
            across_m: 0.05,
            heading_deg: 2.0,
        }
    }
}

impl StartupError {
    /// Largest |along| and |across| (m) and |heading| (°): beyond them the chassis is no
    /// longer put down at Home.
    pub const MAX_M: f64 = 0.5;
    pub const MAX_DEG: f64 = 15.0;

    /// None (the chassis starts on its reference).
    pub const NONE: Self = Self {
        along_m: 0.0,
        across_m: 0.0,
        heading_deg: 0.0,
    };

    /// The first value out of range, as `chassis.startup_error.<field>: <problem>`.
    pub fn check(&self) -> Result<(), String> {
        for (field, v, max, unit) in [
            ("along_m", self.along_m, Self::MAX_M, "m"),
            ("across_m", self.across_m, Self::MAX_M, "m"),
            ("heading_deg", self.heading_deg, Self::MAX_DEG, "°"),
        ] {
            if !(v.is_finite() && v.abs() <= max) {
                return Err(format!(
                    "chassis.startup_error.{field}: {v} is not within ±{max} {unit} \
                     (beyond it the chassis is not put down at Home)"
                ));
            }
        }
        Ok(())
    }

    /// [along (m), across (m), heading (°)].
    pub fn as_array(&self) -> [f64; 3] {
        [self.along_m, self.across_m, self.heading_deg]
    }
}

/// `[chassis.physics_smc]` reads as `[chassis.smc]` does, but a key left out takes its value
/// from [`ChassisSmcGains::physics`], not from the model-only defaults.
#[derive(Serialize, Deserialize)]
#[serde(
    remote = "ChassisSmcGains",
    deny_unknown_fields,
    default = "ChassisSmcGains::physics"
)]
struct PhysicsSmcGains {
    k1: f64,
    k2: f64,
    k3: f64,
    q1: f64,
    q2: f64,
    p1: f64,
    p2: f64,
    boundary_layer: [f64; 2],
    offset_l_m: f64,
    sign_width_e1_m: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// The nozzle's speed along a pass of trajectory I (m/s; the paper's 1.4 m/s).
    pub nozzle_speed_mps: Positive,
    /// The nozzle's rated speed in the passes (m/s), which the measured peak is held to in
    /// the report; without it, `nozzle_speed_mps`.
    #[serde(default)]
    pub nozzle_speed_limit_mps: Option<Positive>,
    /// Trajectory I: pass height, inset, pitch, blends (`speed_mps` is taken from above).
    #[serde(default)]
    pub pass: PassConfig,
    #[serde(default)]
    pub smc: ArmSmcGains,
}

impl ChassisSpec {
    /// What the measured ground speed is held to: `speed_limit_mps`, else the planned speed.
    pub fn speed_limit(&self) -> f64 {
        self.speed_limit_mps.unwrap_or(self.speed_mps).get()
    }
}

impl ArmSpec {
    /// What the measured nozzle speed in the passes is held to: `nozzle_speed_limit_mps`,
    /// else the planned speed.
    pub fn nozzle_speed_limit(&self) -> f64 {
        self.nozzle_speed_limit_mps
            .unwrap_or(self.nozzle_speed_mps)
            .get()
    }
}

/// The nozzle's cone and how the mission aims it outside the Stage I passes.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SprayConfig {
    /// Half-angle of the spray cone (°).
    pub half_angle_deg: f64,
    /// How far the cone reaches from the nozzle (m): agent beyond it lands nowhere.
    pub range_m: Positive,
    /// Distance from the nozzle to an aimed-at point (top spray, Stage II flames).
    pub aim_distance_m: Positive,
    /// Top spray at K5 ("point A"): how long the valve stays open on the crib top.
    pub top_spray_s: NonNegative,
    /// Joint-space blends into and out of an aimed pose.
    pub blend_s: Positive,
    /// Speed of the agent leaving the nozzle (m/s): a wind bends the jet by the ratio of the
    /// two. Chosen: 15 m/s, a powder jet that carries the 4–6 m an extinguisher of this
    /// size throws.
    pub jet_speed_mps: Positive,
}

impl Default for SprayConfig {
    fn default() -> Self {
        Self {
            half_angle_deg: 15.0,
            range_m: Positive(5.0),
            aim_distance_m: Positive(0.8),
            top_spray_s: NonNegative(1.0),
            blend_s: Positive(0.8),
            jet_speed_mps: Positive(15.0),
        }
    }
}

/// Stage II: detection and Algorithm I.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Stage2Config {
    /// Valve-open time on each flame F_i.
    pub dwell_s: NonNegative,
    /// At most this many flames are attacked (the rest count as remaining).
    pub max_flames: usize,
    #[serde(rename = "detect")]
    pub detection: HotSpotOptions,
}

impl Default for Stage2Config {
    fn default() -> Self {
        Self {
            dwell_s: NonNegative(0.6),
            max_flames: 8,
            // 350 K (HotSpotOptions' default): flames knocked down by agent read cooler than
            // a full flame, so a threshold near 1000 K would miss them; glowing char above it
            // is a hot spot too, and the flicker test keeps it from being sprayed as a flame.
            detection: HotSpotOptions::default(),
        }
    }
}

/// Clocks of the simulation.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TimeConfig {
    /// Period of the control loop (s): sensing, planning, the controllers and the physics
    /// step.
    pub control_period_s: f64,
    /// The fire field is updated (and the spray deposited) this often; a multiple of the
    /// control period.
    pub fire_period_s: f64,
    /// Hard stop of the mission's simulated time; at most [`validate::MAX_SIM_S`].
    pub max_sim_s: Positive,
    /// Re-ignition hold after the end (s); without it the fire model's (EN 3: 180 s for
    /// class A).
    pub hold_s: Option<f64>,
}

impl Default for TimeConfig {
    fn default() -> Self {
        Self {
            control_period_s: 0.001,
            fire_period_s: 0.01,
            max_sim_s: Positive(120.0),
            hold_s: None,
        }
    }
}

fn zero() -> NonNegative {
    NonNegative(0.0)
}

fn standard_gravity() -> f64 {
    crate::robot::GRAVITY
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A name for the scenario's readers (runs and reports name the scenario by its file).
    #[serde(default)]
    pub name: String,
    /// What the scenario is for, for its readers (not used by the run).
    #[serde(default)]
    pub description: String,
    /// Seeds every random stream of the run: sensor noise, camera dropout, disturbances and
    /// the draw of `[variation]`.
    pub seed: u64,
    /// Gravitational acceleration (m/s²), the one value both plants (the Rapier world and
    /// the model-only plant's Eq. 3) and the controllers' model (Eq. 7's G, the plan's
    /// torque check) use. Default 9.81, the value Pinocchio and MuJoCo use.
    #[serde(default = "standard_gravity")]
    pub gravity_mps2: f64,
    pub extinguisher: Extinguisher,
    pub fire: FireSpec,
    pub robot: RobotSpec,
    pub chassis: ChassisSpec,
    pub arm: ArmSpec,
    /// Stage I's timeline: `plan = "paper"` (the default) or `"fast"`, and the fast plan's
    /// settings (see [`crate::plan::LayoutConfig`]).
    #[serde(default)]
    pub stage1: crate::plan::LayoutConfig,
    /// Agent-effect calibration overrides for this agent on this fire class.
    #[serde(default)]
    pub agent: AgentEffectPatch,
    #[serde(default)]
    pub spray: SprayConfig,
    #[serde(default)]
    pub camera: CameraConfig,
    #[serde(default)]
    pub stage2: Stage2Config,
    #[serde(default)]
    pub time: TimeConfig,
    /// Bounded disturbances of the model-only plant (Eq. 9's f, a joint torque τ_d); seeded
    /// from `seed`.
    #[serde(default)]
    pub disturbances: crate::modelsim::Disturbances,
    /// Actuator and sensor faults (either plant).
    #[serde(default)]
    pub faults: Faults,
    /// The Rapier plant: ground friction, track drives, substeps, sensor noise (`--plant
    /// physics`). Its control period is `time.control_period_s`, its seed `seed`.
    #[serde(default)]
    pub plant: crate::sim::PlantConfig,
    /// Logging rates of `--rrd` / `--connect` recordings.
    #[serde(default)]
    pub record: RecordRates,
    /// What differs between two test fires of this scenario, drawn from `seed`
    /// ([`variation`]): a plain run varies what `vary` lists, trials and `rate` vary all.
    #[serde(default)]
    pub variation: Variation,
}

/// Where a problem sits in a scenario file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Position {
    pub line: usize,
    pub column: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read the scenario: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}{at}: {key}{message}")]
    Invalid {
        file: PathBuf,
        at: At,
        /// `extinguisher.charge_kg: ` or empty when no key is known.
        key: KeyPrefix,
        message: String,
    },
}

/// `:line:column` or nothing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct At(pub Option<Position>);

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Some(p) => write!(f, ":{}:{}", p.line, p.column),
            None => Ok(()),
        }
    }
}

/// `key: ` or nothing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPrefix(pub Option<String>);

impl fmt::Display for KeyPrefix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Some(k) => write!(f, "{k}: "),
            None => Ok(()),
        }
    }
}

impl Scenario {
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| ScenarioError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_text(path, decode(path, &bytes)?)
    }

    /// Parses scenario text and checks that the URDF it names is a file; `file` names the
    /// scenario in errors and anchors relative paths.
    pub fn from_text(file: &Path, text: &str) -> Result<Self, ScenarioError> {
        let scenario = Self::parse(file, text)?;
        let urdf = scenario.urdf_path(file);
        if !urdf.is_file() {
            let problem = if urdf.is_dir() {
                "is a directory, not a URDF file"
            } else {
                "no URDF file at"
            };
            return Err(Self::error_at(
                file,
                text,
                scenario.robot.urdf.span(),
                format!("{problem} {}", urdf.display()),
            ));
        }
        Ok(scenario)
    }

    /// Parses scenario text without touching the file system (the fuzz target's entry).
    pub fn parse(file: &Path, text: &str) -> Result<Self, ScenarioError> {
        let scenario: Scenario = toml::from_str(text).map_err(|e| {
            let span = e.span();
            invalid(file, text, span, e.message().to_string())
        })?;
        let rating = &scenario.fire.rating;
        if let Err(e) = crate::fire::rating_source(scenario.fire.class, *rating.get_ref()) {
            return Err(Self::error_at(file, text, rating.span(), e.to_string()));
        }
        // One source for each setting: the mission sets these on the Rapier plant itself,
        // so a value in `[plant]` would be silently overwritten.
        for (key, source) in MISSION_SETS_IN_PLANT {
            let dotted = format!("plant.{key}");
            let message = format!("the mission sets this from {source}; remove it from [plant]");
            if let Some(e) = Self::error_at_key(file, text, &dotted, message) {
                return Err(e);
            }
        }
        scenario.check_same_settings(file, text)?;
        Ok(scenario)
    }

    /// Two keys that say the same thing ([`SAME_SETTING`]) must not disagree: the second,
    /// when the text sets it, must hold the value the first has (set or by default).
    fn check_same_settings(&self, file: &Path, text: &str) -> Result<(), ScenarioError> {
        // Every value, defaults included, as the text would write it.
        let Ok(values) = toml::Value::try_from(self) else {
            return Ok(());
        };
        let value = |key: &str| {
            key.split('.')
                .try_fold(&values, |v, part| v.get(part))
                .cloned()
        };
        for (used, alias) in SAME_SETTING {
            if key_span(text, alias).is_none() {
                continue;
            }
            let (u, a) = (value(used), value(alias));
            if u == a {
                continue;
            }
            let show = |v: Option<toml::Value>| v.map_or("nothing".into(), |v| v.to_string());
            let at = match key_span(text, used) {
                Some(span) => {
                    let (p, _) = locate(text, span.start);
                    format!("set at line {}, column {}", p.line, p.column)
                }
                None => "by default".into(),
            };
            let message = format!(
                "{} disagrees with `{used}` = {} ({at}); both say the same thing: set only \
                 `{used}`",
                show(a),
                show(u)
            );
            if let Some(e) = Self::error_at_key(file, text, alias, message) {
                return Err(e);
            }
        }
        Ok(())
    }

    /// The URDF path as given, resolved against the scenario file's folder.
    pub fn urdf_path(&self, scenario_file: &Path) -> PathBuf {
        resolve(scenario_file, self.robot.urdf.get_ref())
    }

    /// Reads the slip model that `robot.slip_model` names (if it names one) into
    /// `robot.slip`; `file` and `text` are the scenario's, for the error's line.
    pub fn load_slip_model(&mut self, file: &Path, text: &str) -> Result<(), ScenarioError> {
        let Some(given) = &self.robot.slip_model else {
            return Ok(());
        };
        let path = resolve(file, given.get_ref());
        let model = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))
            .and_then(|t| {
                crate::sim::identify::SlipFile::parse(&t)
                    .map_err(|e| format!("{}: {e}", path.display()))
            })
            .map_err(|e| Self::error_at(file, text, given.span(), e))?;
        self.robot.slip = Some(model);
        Ok(())
    }

    /// The slip model's path, if given, resolved against the scenario file's folder.
    pub fn slip_model_path(&self, scenario_file: &Path) -> Option<PathBuf> {
        self.robot
            .slip_model
            .as_ref()
            .map(|p| resolve(scenario_file, p.get_ref()))
    }

    /// An error about a value whose span is known (post-parse checks).
    pub fn error_at(
        file: &Path,
        text: &str,
        span: Range<usize>,
        message: impl Into<String>,
    ) -> ScenarioError {
        invalid(file, text, Some(span), message.into())
    }
}

/// `[plant]` keys that the mission sets itself, and where each comes from.
pub const MISSION_SETS_IN_PLANT: [(&str, &str); 6] = [
    ("control_period_s", "`time.control_period_s`"),
    ("seed", "the scenario's `seed`"),
    ("gravity_mps2", "the scenario's `gravity_mps2`"),
    ("payload_kg", "`robot.payload_kg`"),
    ("extinguisher_mass_change_kg", "`extinguisher.charge_kg`"),
    ("obstacles", "the test fire's solid parts (`[fire]`)"),
];

/// Pairs of keys that say the same thing: the first is the one the mission uses, the second
/// (a field of a table that other programs share, which the mission overwrites with the
/// first) is accepted only when it agrees.
pub const SAME_SETTING: [(&str, &str); 3] = [
    ("chassis.speed_mps", "chassis.path.speed_mps"),
    ("arm.nozzle_speed_mps", "arm.pass.speed_mps"),
    (
        "plant.track_max_accel_mps2",
        "chassis.twist_loop.track_accel_mps2",
    ),
];

pub use crate::toml_text::key_span;

impl Scenario {
    /// An error about the dotted `key`, at the line and column where `text` sets it; `None`
    /// when the text does not set it (a default value).
    pub fn error_at_key(
        file: &Path,
        text: &str,
        key: &str,
        message: impl Into<String>,
    ) -> Option<ScenarioError> {
        let span = key_span(text, key)?;
        let (position, _) = locate(text, span.start);
        Some(ScenarioError::Invalid {
            file: file.to_path_buf(),
            at: At(Some(position)),
            key: KeyPrefix(Some(key.to_string())),
            message: message.into(),
        })
    }
}

impl Scenario {
    /// A check's message (found after parsing) placed where the scenario text sets what it
    /// is about: at the first key the message names (`plant.substeps`, `camera.width`,
    /// `arm.smc.lambda[0]`, or a bare top-level key leading the message as `key: …`) that the
    /// text sets; else, for a key left at its default, at the nearest table of it that the
    /// text has (`[chassis.smc]`, `[chassis]`). `None` when the message names nothing the
    /// text holds.
    pub fn locate_message(file: &Path, text: &str, message: &str) -> Option<ScenarioError> {
        let named = named_keys(message);
        let (key, span) = named
            .iter()
            .find_map(|k| key_span(text, k).map(|s| (k.clone(), s)))
            .or_else(|| {
                named.iter().find_map(|k| {
                    let mut table = k.as_str();
                    while let Some((parent, _)) = table.rsplit_once('.') {
                        table = parent;
                        if let Some(span) = key_span(text, table) {
                            return Some((table.to_string(), span));
                        }
                    }
                    None
                })
            })?;
        let (position, _) = locate(text, span.start);
        // `key: problem` keeps the key in front; a message that names its keys otherwise is
        // kept whole.
        let (key, message) = match message.strip_prefix(&format!("{key}: ")) {
            Some(rest) => (Some(key), rest.to_string()),
            None => (None, message.to_string()),
        };
        Some(ScenarioError::Invalid {
            file: file.to_path_buf(),
            at: At(Some(position)),
            key: KeyPrefix(key),
            message,
        })
    }
}

/// The scenario keys a message names, in order: dotted words (an index `[i]` dropped), and
/// the word before a leading `: `.
fn named_keys(message: &str) -> Vec<String> {
    let is_key =
        |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '[' || c == ']';
    let mut keys: Vec<String> = Vec::new();
    if let Some((lead, _)) = message.split_once(": ") {
        if !lead.is_empty() && lead.chars().all(is_key) {
            keys.push(lead.split('[').next().unwrap_or(lead).to_string());
        }
    }
    for word in message.split(|c: char| !is_key(c)) {
        let word = word.split('[').next().unwrap_or(word).trim_matches('.');
        if word.contains('.') && word.starts_with(|c: char| c.is_ascii_alphabetic()) {
            keys.push(word.to_string());
        }
    }
    keys
}

/// A path from a scenario, relative to the scenario file's folder unless absolute.
pub(crate) fn resolve(scenario_file: &Path, given: &Path) -> PathBuf {
    if given.is_absolute() {
        given.to_path_buf()
    } else {
        scenario_file
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(given)
    }
}

/// The file's bytes as UTF-8 text; a bad byte is reported at its line and column.
pub fn decode<'a>(file: &Path, bytes: &'a [u8]) -> Result<&'a str, ScenarioError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        // The prefix is valid UTF-8 by construction.
        let text = std::str::from_utf8(good).unwrap_or_default();
        let (position, _) = locate(text, text.len());
        ScenarioError::Invalid {
            file: file.to_path_buf(),
            at: At(Some(position)),
            key: KeyPrefix(None),
            message: format!("not UTF-8 text (byte 0x{:02x})", bytes[e.valid_up_to()]),
        }
    })
}

fn invalid(file: &Path, text: &str, span: Option<Range<usize>>, message: String) -> ScenarioError {
    let (at, key) = match span {
        Some(span) => {
            let (position, key) = locate(text, span.start);
            (At(Some(position)), KeyPrefix(key))
        }
        None => (At(None), KeyPrefix(None)),
    };
    ScenarioError::Invalid {
        file: file.to_path_buf(),
        at,
        key,
        message,
    }
}

/// Line and column of a byte offset, and the dotted key on that line (table header + key).
fn locate(text: &str, offset: usize) -> (Position, Option<String>) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let (line, column) = crate::toml_text::line_column(text, offset);
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line_text = text[line_start..].lines().next().unwrap_or("");
    let key = line_text
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    let table = before[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = match (table, key) {
        (Some(t), Some(k)) => Some(format!("{t}.{k}")),
        (None, Some(k)) => Some(k),
        (_, None) => None,
    };
    (Position { line, column }, key)
}
