//! SIGINT and SIGTERM: what a run leaves behind when it is stopped.
//!
//! [`install`] starts a thread that waits for either signal. When one comes it takes the
//! cleanup lock, removes every path registered with [`Cleanup::remove_on_signal`] (a
//! recording being written, a sweep's temporary directory), says so on stderr and ends the
//! process with 128 + the signal's number (130 for SIGINT, 143 for SIGTERM), still holding
//! the lock.
//!
//! Whatever must not be cut in half runs inside [`locked`]: creating a file and registering
//! it, writing a report and renaming it into place, renaming a finished recording. A signal
//! that arrives meanwhile waits for the section to end, so a file is either complete under
//! its final name or gone, and nothing is created after the cleanup has run (once the lock
//! is taken by the handler, no section starts again).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, Once};

use signal_hook::consts::{SIGINT, SIGTERM};

static PATHS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static PENDING: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();

/// The registered paths, while the lock is held.
pub struct Cleanup<'a>(&'a mut Vec<PathBuf>);

impl Cleanup<'_> {
    /// Removes `path` (a file or a directory tree) if a signal ends the process.
    pub fn remove_on_signal(&mut self, path: &Path) {
        self.0.push(path.to_path_buf());
    }

    /// No longer removes `path` on a signal (it was moved into place, or removed).
    pub fn forget(&mut self, path: &Path) {
        self.0.retain(|p| p != path);
    }
}

fn lock() -> MutexGuard<'static, Vec<PathBuf>> {
    PATHS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `f` with the cleanup lock held: a signal arriving meanwhile is handled after `f`.
pub fn locked<T>(f: impl FnOnce(&mut Cleanup) -> T) -> T {
    let mut paths = lock();
    f(&mut Cleanup(&mut paths))
}

/// Where a file is written before it is renamed into place: `FILE.partial` (the whole name
/// kept, so that `run.json` and `run.csv` written together do not share one).
pub fn partial_path(file: &Path) -> PathBuf {
    let mut name = file.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// Writes `text` next to `file` and renames it into place, with the cleanup lock held: a
/// failure leaves no half-written file, and a SIGINT or SIGTERM meanwhile waits, so the file
/// is then complete under its final name, never half-written under either name.
pub fn write_atomically(file: &Path, text: &str) -> std::io::Result<()> {
    write_all_atomically(&[(file, text)]).map_err(|(_, e)| e)
}

/// [`write_atomically`] for several files as one step: every file is written next to its
/// target first, then all are renamed, with the cleanup lock held throughout. A failure to
/// write any of them leaves none (the error names the file); a signal meanwhile waits, so
/// either all the files are in place or none of the new ones.
pub fn write_all_atomically<'a>(
    files: &[(&'a Path, &str)],
) -> Result<(), (&'a Path, std::io::Error)> {
    let tmps: Vec<PathBuf> = files.iter().map(|(f, _)| partial_path(f)).collect();
    locked(|_| {
        let remove_all = || {
            for tmp in &tmps {
                let _ = std::fs::remove_file(tmp);
            }
        };
        for ((file, text), tmp) in files.iter().zip(&tmps) {
            if let Err(e) = std::fs::write(tmp, text) {
                remove_all();
                return Err((*file, e));
            }
        }
        for ((file, _), tmp) in files.iter().zip(&tmps) {
            if let Err(e) = std::fs::rename(tmp, file) {
                remove_all();
                return Err((*file, e));
            }
        }
        Ok(())
    })
}

/// Renames `from` to `to` and forgets `from`, as one step as far as a signal is concerned.
pub fn rename(from: &Path, to: &Path) -> std::io::Result<()> {
    locked(|cleanup| {
        let result = std::fs::rename(from, to);
        if result.is_err() {
            let _ = std::fs::remove_file(from);
        }
        cleanup.forget(from);
        result
    })
}

/// Removes a file and forgets it.
pub fn remove(path: &Path) {
    locked(|cleanup| {
        let _ = std::fs::remove_file(path);
        cleanup.forget(path);
    });
}

fn remove_path(path: &Path) {
    // Worker threads may still be writing into a directory being removed (a file created
    // between the listing and the rmdir makes it fail): try a few times. Once the directory
    // is gone nothing can be created inside it again.
    for _ in 0..50 {
        let result = if path.is_dir() {
            std::fs::remove_dir_all(path)
        } else {
            std::fs::remove_file(path)
        };
        match result {
            Ok(()) => return,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return,
            Err(_) => std::thread::sleep(std::time::Duration::from_millis(10)),
        }
    }
}

/// Starts the signal thread (once; later calls do nothing). Fails only if the handlers
/// cannot be registered.
pub fn install() -> std::io::Result<()> {
    let mut result = Ok(());
    INSTALL.call_once(|| {
        result = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map(|mut signals| {
            std::thread::Builder::new()
                .name("firetwin-signals".into())
                .spawn(move || {
                    if let Some(signal) = signals.forever().next() {
                        handle(signal);
                    }
                })
                .expect("the signal thread starts");
        });
    });
    result
}

fn handle(signal: i32) -> ! {
    PENDING.store(true, Ordering::SeqCst);
    let paths = lock();
    for path in paths.iter().rev() {
        remove_path(path);
    }
    let name = if signal == SIGINT {
        "SIGINT"
    } else {
        "SIGTERM"
    };
    let removed = if paths.is_empty() {
        String::new()
    } else {
        format!(
            "; removed {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    eprintln!("\nfiretwin: interrupted by {name}{removed}");
    std::process::exit(128 + signal);
}

/// Whether a signal has come (the process is about to end).
pub fn pending() -> bool {
    PENDING.load(Ordering::SeqCst)
}

/// Called before the process ends by itself: if a signal has come, waits for the signal
/// thread to end the process, so that its exit code (130 or 143) wins over an error that
/// the cleanup caused (a worker finding its directory gone).
pub fn settle() {
    if pending() {
        loop {
            std::thread::park();
        }
    }
}
