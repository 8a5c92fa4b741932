//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use firetwin::robot::{ArmLimits, RobotModel};
use nalgebra::Vector4;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(relative)
}

pub fn shipped_model() -> RobotModel {
    RobotModel::load(repo_path("urdf/fire_manipulator.urdf")).expect("shipped URDF loads")
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A uniformly random q inside the joint limits and ψ's range, shrunk by `margin` rad.
pub fn random_q(rng: &mut impl Rng, limits: &ArmLimits, margin: f64) -> Vector4<f64> {
    loop {
        let q = Vector4::from_fn(|i, _| {
            rng.random_range(limits.q_lower[i] + margin..limits.q_upper[i] - margin)
        });
        let psi = ArmLimits::psi(&q);
        if psi >= limits.psi_min + margin && psi <= limits.psi_max - margin {
            return q;
        }
    }
}

pub fn random_qd(rng: &mut impl Rng, limits: &ArmLimits) -> Vector4<f64> {
    Vector4::from_fn(|i, _| rng.random_range(-limits.qd_max[i]..limits.qd_max[i]))
}

/// Runs the built `firetwin` binary from the crate root.
pub fn firetwin(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_firetwin"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("firetwin runs")
}

/// Runs one of the Python reference checks; panics with its output if it fails.
pub fn python_check(script: &str, args: &[&std::ffi::OsStr]) {
    let out = std::process::Command::new("python3")
        .arg(repo_path(script))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{script}: {}{}\n(pip install -r tests/requirements.txt)",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Asserts that a `firetwin` run exited 0, showing its stderr if not.
pub fn ok(out: &std::process::Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A JSON file, parsed.
pub fn json(file: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A shipped scenario's text with its robot files (`"../urdf/…"`) named absolutely, so that a
/// copy written elsewhere finds them.
pub fn with_absolute_robot_paths(text: &str) -> String {
    let urdf = repo_path("urdf/fire_manipulator.urdf");
    let slip = repo_path("urdf/fire_manipulator.slip.toml");
    text.replace(
        "\"../urdf/fire_manipulator.urdf\"",
        &format!("{:?}", s(&urdf)),
    )
    .replace(
        "\"../urdf/fire_manipulator.slip.toml\"",
        &format!("{:?}", s(&slip)),
    )
}
