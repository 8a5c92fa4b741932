//! The test fire: geometry per standard, the burning-cell field, spray deposition and a
//! thermal camera.
//!
//! # Split (model / data / systems)
//!
//! | type | role | changes during a run? |
//! |---|---|---|
//! | [`TestFire`] | geometry of one ISO 7165 / EN 3-7 test fire: crib + stand or tray, parry shapes, a BVH over them, the burning cells laid over the exposed surfaces and their neighbour lists | never |
//! | [`FireModel`], [`AgentEffect`] | named calibrations (`[fire.model]`, `[agent]` TOML tables) | never |
//! | [`FireField`] | per-cell state (phase, intensity, agent mass, temperature), the agent ledger and the clock | every step |
//! | [`Spray`], [`FireField::deposit`] | one nozzle cone and the system that sends its agent onto the cells | — |
//! | [`ThermalCamera`], [`detect_flames`] | a pinhole thermal camera and hot-spot detection | camera RNG only |
//!
//! A control step in the mission loop is `deposit` (the agent of this step onto the cells, or
//! lost) then `step` (burning, extinction, re-ignition, decay, cooling):
//!
//! ```
//! use firetwin::fire::{AgentKind, FireClass, FireField, Spray, TestFire};
//! use nalgebra::Point3;
//!
//! let fire = TestFire::new(FireClass::A, 20)?; // the paper's crib: 2.0 m × 0.5 m
//! let mut field = FireField::with_agent(&fire, AgentKind::Powder)?; // fully involved
//! // 0.4 kg/s of powder in a 15° cone from 1.25 m in front of the −y side.
//! let nozzle = Point3::new(0.0, -1.5, 0.9);
//! let spray = Spray::aimed_at(nozzle, Point3::new(0.0, -0.25, 0.52), 0.26, 4.0, 0.4);
//! for _ in 0..1000 {
//!     field.deposit(&fire, &spray, 1e-3)?;
//!     field.step(&fire, 1e-3)?;
//! }
//! assert!(field.burning_count() < fire.cell_count());
//! let ledger = field.ledger();
//! assert!((ledger.discharged_kg - 0.4).abs() < 1e-12);
//! assert!(field.conservation_residual_kg().abs() < 1e-9 * ledger.discharged_kg);
//! # Ok::<(), firetwin::fire::FireError>(())
//! ```
//!
//! # Conventions
//!
//! World frame x forward, y left, z up, ground at z = 0, the test fire centred on the world
//! origin; a class A crib's long axis is world x. SI units inside (m, s, kg, K). The model is
//! f64; parry is f32 and is only used for "which primitive does this ray hit first" — hit points
//! on burning surfaces are recomputed in f64 from the surface planes, and all agent bookkeeping is
//! f64, so that `discharged = on cells + lost + decayed` holds to round-off.
//!
//! # Cost
//!
//! [`FireField::step`] touches only *active* cells: burning, re-igniting, wet, or out but still hot
//! enough to re-ignite by themselves. A cell that is out, dry and below the self re-ignition
//! temperature is dropped from the active list; its temperature is evaluated lazily in closed form
//! when the camera asks, and it is woken again only by agent landing on it or by a neighbour
//! (re)igniting. [`FireField::deposit`] casts a fixed number of rays per call against a parry
//! [`Bvh`](parry3d::partitioning::Bvh) of the fire's parts and maps hits to cells in O(1), so its
//! cost does not grow with the number of cells. The camera casts one ray per pixel against the
//! same BVH.
//!
//! # What is not modelled (deliberately)
//!
//! - Flames as volumes: a cell's flame is a hot patch on the fuel surface; the camera sees the
//!   surface temperature of the cell (flame temperature while burning).
//! - The crib's porosity: the crib is a solid box envelope; agent reaching the envelope is booked
//!   on the envelope cell it hits. Agent that hits the envelope's underside is lost.
//! - Ballistics of the jet: agent travels on straight rays inside the cone up to `range_m`;
//!   what has not hit anything by then is lost ("out of range").
//! - Heat transfer between cells other than re-ignition from burning neighbours; the preburn tray
//!   under an EN 3-7 crib; wind; smoke obscuring the camera.

/// Defines a calibration struct (every field required, `deny_unknown_fields`) and its patch
/// (every field optional, `deny_unknown_fields, default`; the shape of a TOML override table)
/// with `apply(&base) -> full`.
macro_rules! calibration {
    (
        $(#[$smeta:meta])*
        pub struct $name:ident, patch $patch:ident {
            $( $(#[$fmeta:meta])* pub $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[$smeta])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        #[doc = concat!("Partial override of [`", stringify!($name), "`]: every field is optional \
            and an absent field keeps the base value. This is the shape of the TOML table that a \
            scenario embeds (`#[serde(deny_unknown_fields, default)]`); resolve it with \
            [`", stringify!($patch), "::apply`].")]
        #[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
        #[serde(deny_unknown_fields, default)]
        pub struct $patch {
            $(
                $(#[$fmeta])*
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
        }

        impl $patch {
            /// The base calibration with every field that is set here replaced.
            pub fn apply(&self, base: &$name) -> $name {
                $name {
                    $( $field: self.$field.clone().unwrap_or_else(|| base.$field.clone()), )*
                }
            }

            /// Whether no field is set.
            pub fn is_empty(&self) -> bool {
                true $( && self.$field.is_none() )*
            }
        }
    };
}

mod agent;
mod camera;
mod field;
mod footprint;
mod library;
mod model;
mod powder;
mod scene;
mod spray;

pub use agent::{AgentEffect, AgentEffectPatch, AgentKind};
pub use camera::{
    detect_flames, detect_flames_in_frames, look_interval_s, CameraConfig, Connectivity, Flame,
    HotSpotOptions, PixelWindow, RayTrace, ThermalCamera, ThermalImage,
};
pub use field::{
    AgentFate, AgentLedger, CellPhase, CellView, FireField, FlameCluster, HoldOutcome,
    CLOUD_AIRBORNE_S,
};
pub use footprint::Footprint;
pub use library::{
    rating_source, valid_ratings, CribGeometry, Part, PartKind, RatingSource, Stick, SurfaceKind,
    TrayGeometry, CLASS_A_RATINGS, CLASS_B_RATINGS,
};
pub use model::{FireModel, FireModelPatch, CLASS_A_CALIBRATION, CLASS_B_CALIBRATION, HOLD_S};
pub use powder::{
    Calibration, FittedParameter, Powder, PowderCloud, PowderError, PowderOnClass, Standing,
    KNOCKDOWN_BOUNDS_KG_M2, SHIPPED_ABC, SHIPPED_ABC_PATH,
};
pub use scene::{BurningSurface, Cell, HitTarget, RayHit, TestFire, DEFAULT_CELL_SIZE_M};
pub use spray::{DepositReport, Spray};

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Fire class of a test fire (ISO 7165 / EN 3-7). Only the two classes with standard test fires
/// that a mobile manipulator attacks are modelled: A (wood crib) and B (heptane tray).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
pub enum FireClass {
    /// Solid fuel: a wood crib on a stand.
    A,
    /// Flammable liquid: a circular tray of heptane on water.
    B,
}

impl FireClass {
    /// Letter used in ratings ("13A", "55B").
    pub fn letter(self) -> char {
        match self {
            FireClass::A => 'A',
            FireClass::B => 'B',
        }
    }
}

impl fmt::Display for FireClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.letter())
    }
}

impl FromStr for FireClass {
    type Err = FireError;
    fn from_str(s: &str) -> Result<Self, FireError> {
        match s.trim() {
            "A" | "a" => Ok(FireClass::A),
            "B" | "b" => Ok(FireClass::B),
            other => Err(FireError::UnknownClass(other.to_string())),
        }
    }
}

/// Errors of the fire module. Each message names the value or field at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FireError {
    /// A rating that is not in the table for its class.
    #[error("unknown test fire {rating}{class}: valid class {class} ratings are {valid}")]
    UnknownRating {
        /// Class asked for.
        class: FireClass,
        /// Rating asked for.
        rating: u32,
        /// The valid ratings, e.g. "5A, 8A, 13A, …".
        valid: String,
    },
    /// A fire class other than "A" or "B".
    #[error("unknown fire class {0:?}: valid classes are \"A\" and \"B\"")]
    UnknownClass(String),
    /// An agent name that is not one of the four modelled agents.
    #[error("unknown extinguishing agent {0:?}: valid agents are \"powder\", \"foam\", \"water\", \"co2\"")]
    UnknownAgent(String),
    /// A numeric parameter out of its valid range.
    #[error("invalid {field} = {value}: {expected}")]
    InvalidParameter {
        /// Name of the field relative to the settings checked (`hold_kg_m2`), unless a
        /// reader said where they sit ([`FireError::in_section`]: `agent.hold_kg_m2`).
        field: String,
        /// The offending value.
        value: f64,
        /// What would have been valid.
        expected: &'static str,
    },
    /// A cell index beyond the number of cells of the fire.
    #[error("cell index {index} out of range: the fire has {count} cells")]
    CellIndex {
        /// Index asked for.
        index: usize,
        /// Number of cells.
        count: usize,
    },
    /// A field used with a different fire than the one it was built for.
    #[error("fire field built for {field_fire} used with test fire {fire}")]
    FireMismatch {
        /// Label of the fire the field was built for.
        field_fire: String,
        /// Label of the fire passed in.
        fire: String,
    },
}

impl FireError {
    /// The same error, its field named as `section.field`.
    pub fn in_section(self, section: &str) -> Self {
        match self {
            FireError::InvalidParameter {
                field,
                value,
                expected,
            } => FireError::InvalidParameter {
                field: format!("{section}.{field}"),
                value,
                expected,
            },
            other => other,
        }
    }
}

/// Checks that `value` is finite and `>= min` (or `> min` when `strict`).
pub(crate) fn check_min(
    field: &'static str,
    value: f64,
    min: f64,
    strict: bool,
    expected: &'static str,
) -> Result<(), FireError> {
    let ok = value.is_finite() && if strict { value > min } else { value >= min };
    if ok {
        Ok(())
    } else {
        Err(FireError::InvalidParameter {
            field: field.into(),
            value,
            expected,
        })
    }
}

/// Checks that `value` is finite and inside `[lo, hi]`.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), FireError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(FireError::InvalidParameter {
            field: field.into(),
            value,
            expected,
        })
    }
}
