//! firetwin: a physics-engine-backed digital twin of a mobile manipulator for
//! fire-extinguisher testing (ISO 7165 / ISO 11601).
//!
//! SI units inside (m, s, rad, kg, N·m); f64 for the model and controllers. How the modules
//! fit together, and what each may import: `docs/architecture.md`. The command line
//! (`src/cli/`) is the binary's; this crate is what it runs.
//!
//! A mission from a scenario string, on the model-only plant (the `robot.urdf` path is
//! resolved against the scenario's file name, here `scenarios/`):
//!
//! ```
//! use std::path::Path;
//! use firetwin::mission::physics::{MissionPlant, PlantKind};
//! use firetwin::mission::{Mission, Quiet};
//! use firetwin::report::Report;
//! use firetwin::robot::RobotModel;
//! use firetwin::scenario::Scenario;
//!
//! let text = r#"
//! name = "a 13A crib"
//! description = "the shipped 13A case, without its slip model"
//! seed = 13
//! [extinguisher]
//! agent = "powder"
//! charge_kg = 6.0
//! discharge_time_s = 15.0
//! [fire]
//! class = "A"
//! rating = 13
//! [robot]
//! urdf = "../urdf/fire_manipulator.urdf"
//! payload_kg = 1.5
//! [chassis]
//! speed_mps = 0.88
//! [arm]
//! nozzle_speed_mps = 1.4
//! "#;
//! let file = Path::new("scenarios/inline.toml");
//! let scenario = Scenario::parse(file, text).unwrap();
//! let model = RobotModel::load(scenario.urdf_path(file)).unwrap();
//! let mission = Mission::from_parts(scenario.validate(file).unwrap(), file, model).unwrap();
//! let mut plant = MissionPlant::build(&mission, PlantKind::Model).unwrap();
//! let outcome = plant.run(&mission, &mut Quiet);
//! let report = Report::new(&mission, &outcome, "model", 0.0);
//! assert!(report.summary().contains("13A"));
//! assert!(outcome.agent_used_kg > 0.0);
//! ```

// `!(x > 0.0)` is how input checks here reject NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Per-joint tables index several parallel arrays by joint number.
#![allow(clippy::needless_range_loop)]

pub mod angle;
pub mod calibrate;
pub mod check;
pub mod control;
pub mod control_loop;
pub mod fire;
pub mod interrupt;
pub mod mission;
pub mod modelsim;
pub mod optimize;
pub mod plan;
pub mod rate;
pub mod record;
pub mod report;
pub mod robot;
pub mod scenario;
pub mod sim;
pub mod sweep;
pub mod toml_text;
pub mod trials;
