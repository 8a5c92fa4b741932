//! An installed `firetwin` runs from any folder: without the shipped files in the current
//! folder it uses the copies built into the binary, unpacked into the user's cache, and says
//! so on stderr.

use std::process::Command;

fn in_empty_folder(args: &[&str]) -> (std::process::Output, tempfile::TempDir) {
    let cwd = tempfile::tempdir().unwrap();
    let cache = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_firetwin"))
        .args(args)
        .current_dir(cwd.path())
        .env("XDG_CACHE_HOME", cache.path())
        .output()
        .unwrap();
    (out, cache)
}

#[test]
fn the_default_scenario_runs_from_an_empty_folder() {
    let (out, cache) = in_empty_folder(&["run", "--plant", "model", "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("using the built-in copy"), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("PASS"));
    // One unpacked copy, holding what the scenario names.
    let copies: Vec<_> = std::fs::read_dir(cache.path()).unwrap().collect();
    assert_eq!(copies.len(), 1);
    let root = copies[0].as_ref().unwrap().path();
    assert!(root.join("urdf/fire_manipulator.slip.toml").is_file());
}

#[test]
fn inspect_finds_the_built_in_urdf() {
    let (out, _cache) = in_empty_folder(&["inspect"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("a2"));
}
