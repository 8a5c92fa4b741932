//! The shipped scenarios, URDF, slip model and meshes, built into the binary, so that an
//! installed `firetwin` runs from any folder. A default is taken from the current folder when
//! it is there (a checkout: the files a user edits); otherwise the built-in copy is unpacked,
//! once per build, into the user's cache folder (the scenarios name the URDF and the meshes by
//! relative path, so they must sit side by side on disk), and stderr says so.

use std::path::{Path, PathBuf};

use include_dir::{include_dir, Dir};

use super::CliError;

static SCENARIOS: Dir = include_dir!("$CARGO_MANIFEST_DIR/scenarios");
static URDF: Dir = include_dir!("$CARGO_MANIFEST_DIR/urdf");
static ASSETS: Dir = include_dir!("$CARGO_MANIFEST_DIR/assets");

/// The built-in folders, by their name in the repository.
fn built_in() -> [(&'static str, &'static Dir<'static>); 3] {
    [
        ("scenarios", &SCENARIOS),
        ("urdf", &URDF),
        ("assets", &ASSETS),
    ]
}

/// `relative` (e.g. `scenarios/class_20a.toml`) from the current folder if it is there, else
/// from the built-in copy.
pub fn shipped(relative: &str) -> Result<PathBuf, CliError> {
    let local = PathBuf::from(relative);
    if local.exists() {
        return Ok(local);
    }
    let root = unpacked(&cache_base())?;
    eprintln!(
        "firetwin: {relative} is not in the current folder; using the built-in copy in {}",
        root.display()
    );
    Ok(root.join(relative))
}

/// Where the built-in copies go: `$XDG_CACHE_HOME`, else `~/.cache`, else the temp folder.
fn cache_base() -> PathBuf {
    let from_env = |key: &str| {
        std::env::var_os(key)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    from_env("XDG_CACHE_HOME")
        .or_else(|| from_env("HOME").map(|h| h.join(".cache")))
        .unwrap_or_else(std::env::temp_dir)
}

/// FNV-1a over every built-in file's path and bytes: a new build with other defaults unpacks
/// into a folder of its own.
fn content_hash() -> u64 {
    fn walk(dir: &Dir, hash: &mut u64) {
        let mut eat = |bytes: &[u8]| {
            for b in bytes {
                *hash = (*hash ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
            }
        };
        for file in dir.files() {
            eat(file.path().to_string_lossy().as_bytes());
            eat(file.contents());
        }
        for sub in dir.dirs() {
            walk(sub, hash);
        }
    }
    let mut hash = 0xcbf2_9ce4_8422_2325;
    for (_, dir) in built_in() {
        walk(dir, &mut hash);
    }
    hash
}

/// The folder holding the built-in copies under `base`, unpacked if it is not there yet: into
/// a temporary folder first, then renamed, so that a half-written copy is never used.
fn unpacked(base: &Path) -> Result<PathBuf, CliError> {
    let root = base.join(format!(
        "firetwin-{}-{:016x}",
        env!("CARGO_PKG_VERSION"),
        content_hash()
    ));
    if root.is_dir() {
        return Ok(root);
    }
    let write_err = |file: &Path| {
        let file = file.to_path_buf();
        move |source| CliError::Write { file, source }
    };
    std::fs::create_dir_all(base).map_err(write_err(base))?;
    let staging = tempfile::Builder::new()
        .prefix(".firetwin-unpacking-")
        .tempdir_in(base)
        .map_err(write_err(base))?;
    for (name, dir) in built_in() {
        let to = staging.path().join(name);
        std::fs::create_dir_all(&to).map_err(write_err(&to))?;
        dir.extract(&to).map_err(write_err(&to))?;
    }
    let staged = staging.keep();
    if let Err(source) = std::fs::rename(&staged, &root) {
        let _ = std::fs::remove_dir_all(&staged);
        // Another firetwin unpacked the same copy meanwhile.
        if !root.is_dir() {
            return Err(CliError::Write { file: root, source });
        }
    }
    Ok(root)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_copy_holds_the_default_scenario_and_what_it_names() {
        let base = tempfile::tempdir().unwrap();
        let root = unpacked(base.path()).unwrap();
        for file in [
            "scenarios/class_20a.toml",
            "scenarios/class_20a.expect.toml",
            "urdf/fire_manipulator.urdf",
            "urdf/fire_manipulator.slip.toml",
            "assets/turret.obj",
        ] {
            let bytes = std::fs::read(root.join(file)).unwrap();
            let shipped = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
            assert_eq!(bytes, shipped, "{file}");
        }
        // A second call finds it and leaves nothing else behind.
        assert_eq!(unpacked(base.path()).unwrap(), root);
        assert_eq!(std::fs::read_dir(base.path()).unwrap().count(), 1);
    }
}
