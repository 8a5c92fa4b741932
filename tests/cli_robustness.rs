//! The command line outside the happy path: `--connect` with no viewer, a closed
//! stdout, SIGINT and SIGTERM in the middle of `run` and `sweep`.

mod common;

use std::io::Read as _;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use common::repo_path;

fn firetwin_cmd() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_firetwin"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

/// Waits for `child` at most `limit`; kills it and panics if it is still running.
fn wait_within(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn stderr_of(child: &mut Child) -> String {
    let mut text = String::new();
    if let Some(mut err) = child.stderr.take() {
        err.read_to_string(&mut text).unwrap();
    }
    text
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A loopback port nothing listens on (bound, then closed).
fn closed_port() -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    drop(listener);
    port
}

#[test]
fn connect_to_a_closed_port_fails_fast_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report.json");
    let rrd = dir.path().join("run.rrd");
    let url = format!("rerun+http://127.0.0.1:{}/proxy", closed_port());
    let started = Instant::now();
    let mut child = firetwin_cmd()
        .args(["run", "--quiet", "--connect", &url, "--report"])
        .arg(&report)
        .arg("--rrd")
        .arg(&rrd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_within(&mut child, Duration::from_secs(10), "run --connect");
    let elapsed = started.elapsed();
    let stderr = stderr_of(&mut child);
    let mut stdout = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    eprintln!("failed in {:.3} s: {stderr}", elapsed.as_secs_f64());
    assert_eq!(status.code(), Some(2), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].contains(&url), "{stderr}");
    assert!(lines[0].contains("start `rerun` first"), "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert!(
        files_in(dir.path()).is_empty(),
        "{:?}",
        files_in(dir.path())
    );
}

#[test]
fn a_listener_that_never_reads_costs_a_bounded_wait_and_a_warning() {
    // Accepts connections and never answers: the Rerun client would queue and then block
    // every log call without end.
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        let mut held = Vec::new();
        for stream in listener.incoming() {
            held.push(stream);
        }
    });
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let started = Instant::now();
    let mut child = firetwin_cmd()
        .args(["run", "--quiet", "--plant", "model", "--connect", &url])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_within(&mut child, Duration::from_secs(40), "run --connect");
    let stderr = stderr_of(&mut child);
    eprintln!(
        "ended in {:.1} s: {stderr}",
        started.elapsed().as_secs_f64()
    );
    // The run's verdict stands (the 20A case passes on the model plant).
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("warning") && stderr.contains(&url),
        "{stderr}"
    );
}

/// Runs firetwin with a stdout whose reader is already gone: every write fails with EPIPE.
fn with_closed_stdout(args: &[&str]) -> (ExitStatus, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let mut child = firetwin_cmd()
        .args(args)
        .stdout(Stdio::from(writer))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = stderr_of(&mut child);
    let status = wait_within(&mut child, Duration::from_secs(120), &args.join(" "));
    (status, stderr)
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("shard.json");
    let made = firetwin_cmd()
        .args([
            "sweep",
            "scenarios/class_20a.toml",
            "--plant",
            "model",
            "--quiet",
            "--set",
            "chassis.speed_mps=0.88:0.88:1",
            "--shard",
            "1/1",
            "--out",
        ])
        .arg(&shard)
        .output()
        .unwrap();
    assert!(made.status.success(), "{made:?}");
    let shard = shard.to_str().unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["dynamics", "--q", "0,0.5,0.2,0", "--json"],
        vec!["dynamics", "--q", "0,0.5,0.2,0"],
        vec!["inspect"],
        vec!["inspect", "--json"],
        vec!["run", "--plant", "model", "--quiet"],
        vec!["run", "--plant", "model", "--quiet", "--json"],
        vec![
            "sweep",
            "scenarios/class_20a.toml",
            "--plant",
            "model",
            "--quiet",
            "--set",
            "chassis.speed_mps=0.88:0.88:1",
        ],
        vec!["sweep-merge", shard],
    ];
    for args in &cases {
        let (status, stderr) = with_closed_stdout(args);
        assert!(
            !stderr.contains("panicked") && !stderr.contains("failed printing"),
            "{args:?}: {stderr}"
        );
        assert!(
            stderr.is_empty(),
            "{args:?}: nothing on stderr, got {stderr}"
        );
        assert_eq!(status.code(), Some(0), "{args:?}: {stderr}");
    }
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -{name}");
}

/// Polls until `ready` holds; panics if the child ends first or it takes a minute.
fn wait_for(child: &mut Child, what: &str, ready: impl Fn() -> bool) {
    let started = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("ended ({status}) before {what}: {}", stderr_of(child));
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Lets `child` run on for `after`, checks it is still running, sends SIG`sig` and expects
/// it to end within 10 s with `code` and a line saying it was interrupted.
fn interrupt_mid_run(child: &mut Child, after: Duration, sig: &str, code: i32, what: &str) {
    std::thread::sleep(after);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the {what} ended too soon"
    );
    signal(child, sig);
    let status = wait_within(
        child,
        Duration::from_secs(10),
        &format!("the stopped {what}"),
    );
    let stderr = stderr_of(child);
    assert_eq!(status.code(), Some(code), "{stderr}");
    assert!(
        stderr.contains(&format!("interrupted by SIG{sig}")),
        "{stderr}"
    );
}

fn stop_a_run(sig: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let report = dir.path().join("report.json");
    let partial = dir.path().join("run.rrd.partial");
    // The Rapier plant: about 1.6 s of simulation, long enough to be stopped in the middle.
    let mut child = firetwin_cmd()
        .args(["run", "--quiet", "--plant", "physics", "--rrd"])
        .arg(&rrd)
        .arg("--report")
        .arg(&report)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&mut child, "the recording", || partial.exists());
    interrupt_mid_run(&mut child, Duration::from_millis(300), sig, code, "run");
    assert!(
        files_in(dir.path()).is_empty(),
        "left behind: {:?}",
        files_in(dir.path())
    );
}

#[test]
fn sigterm_stops_a_run_and_removes_the_recording() {
    stop_a_run("TERM", 143);
}

#[test]
fn sigint_stops_a_run_and_removes_the_recording() {
    stop_a_run("INT", 130);
}

fn sweep_dirs(tmp: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(tmp)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("firetwin-sweep-")
        })
        .collect()
}

/// Starts `firetwin ARGS --out DIR/NAME.json --out DIR/NAME.csv` with its own TMPDIR, sends
/// it `sig` once its temporary directory exists, and checks it exits with `code` leaving
/// neither its temporary directory nor an output file.
fn stop_a_batch(args: &[&str], name: &str, sig: &str, code: i32) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let mut child = firetwin_cmd()
        .env("TMPDIR", tmp.path())
        .args(args)
        .arg("--out")
        .arg(out.path().join(format!("{name}.json")))
        .arg("--out")
        .arg(out.path().join(format!("{name}.csv")))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&mut child, "the run's temporary directory", || {
        !sweep_dirs(tmp.path()).is_empty()
    });
    interrupt_mid_run(&mut child, Duration::from_millis(500), sig, code, args[0]);
    assert!(
        sweep_dirs(tmp.path()).is_empty(),
        "left behind: {:?}",
        sweep_dirs(tmp.path())
    );
    assert!(
        files_in(out.path()).is_empty(),
        "left behind: {:?}",
        files_in(out.path())
    );
}

/// 40 model-only variants one at a time: several seconds.
fn stop_a_sweep(sig: &str, code: i32) {
    let scenario = repo_path("scenarios/class_20a.toml");
    let args = [
        "sweep",
        scenario.to_str().unwrap(),
        "--plant",
        "model",
        "--quiet",
        "--jobs",
        "1",
        "--set",
        "chassis.speed_mps=0.80:0.90:40",
    ];
    stop_a_batch(&args, "rows", sig, code);
}

#[test]
fn sigterm_stops_a_sweep_and_removes_its_files() {
    stop_a_sweep("TERM", 143);
}

#[test]
fn sigint_stops_a_sweep_and_removes_its_files() {
    stop_a_sweep("INT", 130);
}

/// Both ladders on the model-only plant one rung at a time: several seconds.
fn stop_a_rate(sig: &str, code: i32) {
    let scenario = repo_path("scenarios/class_20a.toml");
    let args = [
        "rate",
        scenario.to_str().unwrap(),
        "--class",
        "both",
        "--plant",
        "model",
        "--quiet",
        "--jobs",
        "1",
    ];
    stop_a_batch(&args, "ladder", sig, code);
}

#[test]
fn sigterm_stops_a_rating_ladder_and_removes_its_files() {
    stop_a_rate("TERM", 143);
}

#[test]
fn sigint_stops_a_rating_ladder_and_removes_its_files() {
    stop_a_rate("INT", 130);
}
