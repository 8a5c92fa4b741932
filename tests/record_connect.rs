//! `--connect` streams the recording to a running Rerun gRPC server (here `rerun
//! --serve-grpc` on loopback, saving what it receives), which then holds the run's entities.

mod common;

use std::net::{TcpListener, TcpStream};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::firetwin;

#[test]
fn connect_streams_the_recording_to_a_running_server() {
    let dir = tempfile::tempdir().unwrap();
    let saved = dir.path().join("received.rrd");
    // A free loopback port.
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let mut server = Command::new("rerun")
        .args([
            "--serve-grpc",
            "--bind",
            "127.0.0.1",
            "--port",
            &port.to_string(),
            "--save",
        ])
        .arg(&saved)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("rerun from rerun-sdk (pip install -r tests/requirements.txt)");
    let started = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "rerun server did not start"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = firetwin(&["run", "--quiet", "--connect", &url]);
    assert!(
        matches!(out.status.code(), Some(0) | Some(1)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Let the server write what it got, then stop it as Ctrl-C would.
    std::thread::sleep(Duration::from_secs(1));
    let _ = Command::new("kill")
        .args(["-INT", &server.id().to_string()])
        .status();
    let deadline = Instant::now() + Duration::from_secs(20);
    while server.try_wait().unwrap().is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = server.kill();
    let _ = server.wait();
    let check = Command::new("python3")
        .arg("-c")
        .arg(
            "import sys, warnings\n\
             warnings.simplefilter('ignore')\n\
             from rerun.experimental import RrdReader\n\
             ents = {c.entity_path for c in RrdReader(sys.argv[1]).stream()}\n\
             need = ['/world/robot/chassis', '/world/fire/cells', '/plots/chassis_error', '/camera/thermal']\n\
             missing = [e for e in need if e not in ents]\n\
             assert not missing, missing\n\
             print(len(ents))",
        )
        .arg(&saved)
        .output()
        .expect("python3 runs");
    assert!(
        check.status.success(),
        "{}{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
}
