//! `firetwin sweep … --slurm DIR --shards N`: the sweep as a Slurm job array and its merge.
//!
//! Two tests:
//! - against stand-ins for `sbatch` and `squeue` (always runs): what is submitted, the
//!   generated scripts run by `sh` as Slurm would run them, a re-submission redoing only the
//!   missing and the stale shards, the merge refusing a missing or a wrong shard by name;
//! - against a real single-node Slurm (Debian's slurm-wlm and munge, started here as root on
//!   loopback ports with a temporary slurm.conf and munge key): a 4-task array and its merge
//!   equal to the unsharded sweep byte for byte, one task cancelled with scancel mid-run, the
//!   re-submission running only that shard and giving the same merge. It skips, saying why,
//!   only where the programs are not installed (or not as root); `FIRETWIN_SLURM_REQUIRED=1`
//!   (set by `.ci/run` when it installed them) turns the skip into a failure.

mod common;
use common::s;

use std::io::Write as _;
use std::os::unix::fs::PermissionsExt as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

const SCENARIO: &str = "scenarios/class_20a.toml";
/// 12 variants on the model-only plant (some refused, some failing, some passing): three
/// per shard, about 2 s a shard.
const SETS: [&str; 4] = [
    "--set",
    "chassis.speed_mps=0.8:0.95:4",
    "--set",
    "arm.a3=1.65:1.75:3",
];

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `firetwin ARGS` from the crate root, with extra environment.
fn firetwin_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_firetwin"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("firetwin runs")
}

fn ok(out: &Output, what: &str) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{what}: {}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
}

/// The sweep with `SETS` submitted to `dir` (extra args after).
fn submit(dir: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let mut args = vec!["sweep", SCENARIO, "--plant", "model"];
    args.extend_from_slice(&SETS);
    args.extend_from_slice(&["--slurm", s(dir), "--shards", "4"]);
    args.extend_from_slice(extra);
    firetwin_env(&args, env)
}

/// The unsharded sweep's CSV.
fn unsharded(file: &Path) -> Vec<u8> {
    let mut args = vec!["sweep", SCENARIO, "--quiet", "--plant", "model"];
    args.extend_from_slice(&SETS);
    args.extend_from_slice(&["--jobs", "1", "--out", s(file)]);
    ok(&firetwin_env(&args, &[]), "the unsharded sweep");
    std::fs::read(file).unwrap()
}

/// The job id after `prefix` in the submission's output ("array job 12: …").
fn job_id(stdout: &str, prefix: &str) -> Option<String> {
    stdout.lines().find_map(|l| {
        l.strip_prefix(prefix).map(|rest| {
            rest.chars()
                .take_while(char::is_ascii_digit)
                .collect::<String>()
        })
    })
}

fn mtime(file: &Path) -> SystemTime {
    std::fs::metadata(file).unwrap().modified().unwrap()
}

fn write_script(file: &Path, body: &str) {
    std::fs::write(file, body).unwrap();
    std::fs::set_permissions(file, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// Runs a generated batch script the way Slurm does: `sh`, in the submission folder.
fn run_script(script: &Path, task: Option<usize>) -> Output {
    let mut c = Command::new("sh");
    c.arg(script).current_dir(env!("CARGO_MANIFEST_DIR"));
    if let Some(i) = task {
        c.env("SLURM_ARRAY_TASK_ID", i.to_string());
    }
    c.output().unwrap()
}

#[test]
fn submission_scripts_and_resubmission_against_stand_in_sbatch() {
    let tmp = tempfile::tempdir().unwrap();
    let bin = tmp.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let log = tmp.path().join("sbatch.log");
    let queue = tmp.path().join("queue");
    std::fs::write(&queue, "").unwrap();
    // sbatch: records its arguments, prints the next job id; squeue: prints `queue`.
    write_script(
        &bin.join("sbatch"),
        "#!/bin/sh\necho \"$*\" >> \"$FAKE_SBATCH_LOG\"\necho $((100 + $(wc -l < \"$FAKE_SBATCH_LOG\")))\n",
    );
    write_script(&bin.join("squeue"), "#!/bin/sh\ncat \"$FAKE_SQUEUE\"\n");
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let env = [
        ("PATH", path.as_str()),
        ("FAKE_SBATCH_LOG", s(&log)),
        ("FAKE_SQUEUE", s(&queue)),
    ];
    let calls = || -> Vec<String> {
        std::fs::read_to_string(&log)
            .unwrap_or_default()
            .lines()
            .map(str::to_string)
            .collect()
    };
    let whole = unsharded(&tmp.path().join("whole.csv"));
    let dir = tmp.path().join("run");

    // Bad input first: refused, and no folder.
    for (extra, needle) in [
        (vec!["--shards", "0"], "--shards: must be at least 1"),
        (vec!["--shards", "13"], "13 shards for 12 variants"),
        (vec!["--shards", "4", "--jobs", "0"], "--jobs"),
        (vec!["--shards", "4", "--set", "arm.a9=1:2:2"], "arm.a9"),
        (vec![], "--shards"),
    ] {
        let mut args = vec!["sweep", SCENARIO, "--plant", "model"];
        args.extend_from_slice(&SETS);
        args.extend_from_slice(&["--slurm", s(&dir)]);
        args.extend_from_slice(&extra);
        let out = firetwin_env(&args, &env);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{extra:?}: {}",
            text(&out.stderr)
        );
        assert!(
            text(&out.stderr).contains(needle),
            "{extra:?}: {}",
            text(&out.stderr)
        );
        assert!(!dir.exists(), "{extra:?} left {}", dir.display());
    }
    assert!(calls().is_empty(), "bad input submitted: {:?}", calls());

    // First submission: every shard, and the merge after the array.
    let out = submit(&dir, &[], &env);
    ok(&out, "first submission");
    let stdout = text(&out.stdout);
    assert!(stdout.contains("4 to run, 0 done"), "{stdout}");
    assert_eq!(
        job_id(&stdout, "array job ").as_deref(),
        Some("101"),
        "{stdout}"
    );
    assert_eq!(
        job_id(&stdout, "merge job ").as_deref(),
        Some("102"),
        "{stdout}"
    );
    let c = calls();
    assert_eq!(c.len(), 2, "{c:?}");
    assert!(
        c[0].contains("--array=1-4") && c[0].contains("--cpus-per-task=1"),
        "{}",
        c[0]
    );
    assert!(c[0].ends_with("shard.sbatch"), "{}", c[0]);
    assert!(
        c[1].contains("--dependency=afterok:101") && c[1].contains("--kill-on-invalid-dep=yes"),
        "{}",
        c[1]
    );
    assert!(c[1].ends_with("merge.sbatch"), "{}", c[1]);

    // The scripts, run as Slurm runs them, give the unsharded sweep.
    let shard_script = dir.join("shard.sbatch");
    let merge_script = dir.join("merge.sbatch");
    let shard = |i: usize| dir.join("shards").join(format!("shard-{i}-of-4.json"));
    for i in 1..=4 {
        ok(&run_script(&shard_script, Some(i)), &format!("shard {i}"));
    }
    ok(&run_script(&merge_script, None), "merge");
    assert_eq!(std::fs::read(dir.join("sweep.csv")).unwrap(), whole);

    // Shard 2 lost (a cancelled task), shard 3 of another sweep: only those two again.
    std::fs::remove_file(shard(2)).unwrap();
    let mut other = vec!["sweep", SCENARIO, "--quiet", "--plant", "model"];
    other.extend_from_slice(&[
        "--set",
        "chassis.speed_mps=0.8:0.95:4",
        "--set",
        "arm.a3=1.6:1.75:3",
    ]);
    let third = shard(3);
    other.extend_from_slice(&["--shard", "3/4", "--out", s(&third)]);
    ok(&firetwin_env(&other, &[]), "another sweep's shard 3");
    let kept = mtime(&shard(1));
    let out = submit(&dir, &[], &env);
    ok(&out, "re-submission");
    let stdout = text(&out.stdout);
    assert!(stdout.contains("2 to run, 2 done"), "{stdout}");
    assert!(stdout.contains("shards 2-3"), "{stdout}");
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("shard-3-of-4.json: not shard 3/4 of this sweep: its --set is"),
        "{stderr}"
    );
    let c = calls();
    assert!(c[2].contains("--array=2-3"), "{}", c[2]);
    assert!(c[3].contains("--dependency=afterok:103"), "{}", c[3]);
    assert!(!dir.join("sweep.csv").exists(), "the old merge was left");

    // The merge refuses the missing shard, then the wrong one, by name; writes nothing.
    let out = run_script(&merge_script, None);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("shard-2-of-4.json: missing"),
        "{}",
        text(&out.stderr)
    );
    ok(&run_script(&shard_script, Some(2)), "shard 2 again");
    let out = run_script(&merge_script, None);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("shard-3-of-4.json: shard 3/4 is of a different sweep"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.join("sweep.csv").exists() && !dir.join("sweep.json").exists());
    ok(&run_script(&shard_script, Some(3)), "shard 3 again");
    ok(&run_script(&merge_script, None), "merge again");
    assert_eq!(std::fs::read(dir.join("sweep.csv")).unwrap(), whole);
    assert_eq!(mtime(&shard(1)), kept, "a finished shard was run again");

    // Everything done: the merge alone, with no dependency.
    let out = submit(&dir, &[], &env);
    ok(&out, "submission with every shard done");
    assert!(
        text(&out.stdout).contains("0 to run, 4 done"),
        "{}",
        text(&out.stdout)
    );
    let c = calls();
    assert_eq!(c.len(), 5, "{c:?}");
    assert!(
        c[4].ends_with("merge.sbatch") && !c[4].contains("--dependency"),
        "{}",
        c[4]
    );

    // The last submission still in the queue: refused.
    std::fs::write(&queue, "105 PENDING\n").unwrap();
    let out = submit(&dir, &[], &env);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("still has jobs in Slurm (105 PENDING"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(calls().len(), 5);
}

// ---------------------------------------------------------------------------------------
// A real single-node Slurm.

/// Say in the test output (not captured) whether the Slurm test ran.
fn announce(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
}

fn find_program(name: &str) -> Option<PathBuf> {
    let path = std::env::var("PATH").unwrap_or_default();
    let found = path
        .split(':')
        .chain(["/usr/sbin", "/sbin", "/usr/bin", "/bin"])
        .map(|d| Path::new(d).join(name))
        .find(|p| p.is_file());
    found
}

/// A private Slurm: munged, slurmctld and slurmd started here, stopped by their PIDs when
/// dropped (also when a test assertion fails), after cancelling whatever is still queued.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

impl Cluster {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// A Slurm client command against this cluster.
    fn cmd(&self, program: &str, args: &[&str]) -> Output {
        Command::new(program)
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap_or_else(|e| panic!("{program}: {e}"))
    }

    fn spawn(&mut self, name: &'static str, program: &Path, args: &[&str]) {
        let log = std::fs::File::create(self.path(&format!("{name}.log"))).unwrap();
        let child = Command::new(program)
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("{}: {e}", program.display()));
        self.daemons.push((name, child));
    }

    fn logs(&self) -> String {
        self.daemons
            .iter()
            .map(|(name, _)| {
                let t =
                    std::fs::read_to_string(self.path(&format!("{name}.log"))).unwrap_or_default();
                let tail: Vec<&str> = t.lines().rev().take(15).collect();
                format!(
                    "--- {name}.log (last lines)\n{}\n",
                    tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                )
            })
            .collect()
    }

    /// Waits for `done`, failing with the daemons' logs after `limit`.
    fn wait_for(&self, what: &str, limit: Duration, mut done: impl FnMut() -> bool) {
        let start = Instant::now();
        while !done() {
            assert!(
                start.elapsed() < limit,
                "slurm: {what}: not within {limit:?}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Jobs and tasks still queued or running: `ID STATE` lines.
    fn queue(&self) -> Vec<String> {
        let out = self.cmd("squeue", &["--noheader", "--format=%i %T"]);
        text(&out.stdout)
            .lines()
            .map(|l| l.trim().to_string())
            .filter(|l| !l.is_empty())
            .collect()
    }

    fn wait_until_empty(&self, limit: Duration) {
        self.wait_for("the queue to empty", limit, || self.queue().is_empty());
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.daemons.is_empty() {
            let _ = self.cmd("scancel", &["--user=root"]);
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(15) && !self.queue().is_empty() {
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        // slurmd, then slurmctld, then munged: SIGTERM by PID, SIGKILL if one lingers.
        for (name, mut child) in self.daemons.drain(..).rev() {
            let pid = child.id().to_string();
            let _ = Command::new("kill").args(["-TERM", &pid]).status();
            let start = Instant::now();
            loop {
                match child.try_wait() {
                    Ok(Some(_)) => break,
                    Ok(None) if start.elapsed() < Duration::from_secs(10) => {
                        std::thread::sleep(Duration::from_millis(100))
                    }
                    _ => {
                        eprintln!("slurm: {name} (pid {pid}) did not stop on SIGTERM: killed");
                        let _ = child.kill();
                        let _ = child.wait();
                        break;
                    }
                }
            }
        }
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Why the real-Slurm test cannot run here, if it cannot.
fn missing_slurm() -> Option<String> {
    for program in [
        "munged",
        "mungekey",
        "slurmctld",
        "slurmd",
        "sbatch",
        "squeue",
        "sinfo",
        "scancel",
    ] {
        if find_program(program).is_none() {
            return Some(format!(
                "{program} is not installed (apt-get install slurm-wlm munge)"
            ));
        }
    }
    let uid = Command::new("id")
        .arg("-u")
        .output()
        .ok()
        .map(|o| text(&o.stdout));
    if uid.as_deref().map(str::trim) != Some("0") {
        return Some("not run as root (slurmd and munged are started by the test)".into());
    }
    None
}

fn start_cluster() -> Cluster {
    let dir = tempfile::Builder::new()
        .prefix("firetwin-slurm-")
        .tempdir()
        .unwrap();
    // munged wants every folder above its socket searchable by all, and none writable by
    // others.
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o711)).unwrap();
    let root = dir.path().to_path_buf();
    for sub in ["munge", "state", "spool"] {
        std::fs::create_dir(root.join(sub)).unwrap();
        std::fs::set_permissions(root.join(sub), std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let socket = root.join("munge/munge.socket");
    let key = root.join("munge/munge.key");
    let conf = root.join("slurm.conf");
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (ctld_port, slurmd_port) = (free_port(), free_port());
    let r = |p: &str| root.join(p).display().to_string();
    std::fs::write(
        &conf,
        format!(
            "ClusterName=firetwintest
SlurmctldHost=localhost
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket}
StateSaveLocation={state}
SlurmdSpoolDir={spool}
SlurmctldPidFile={ctld_pid}
SlurmdPidFile={slurmd_pid}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SwitchType=switch/none
ReturnToService=2
KillWait=5
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
",
            socket = socket.display(),
            state = r("state"),
            spool = r("spool"),
            ctld_pid = r("slurmctld.pid"),
            slurmd_pid = r("slurmd.pid"),
        ),
    )
    .unwrap();
    let mut cluster = Cluster {
        dir,
        conf: conf.clone(),
        daemons: Vec::new(),
    };
    let key_out = Command::new(find_program("mungekey").unwrap())
        .args(["--create", &format!("--keyfile={}", key.display())])
        .output()
        .unwrap();
    assert!(
        key_out.status.success(),
        "mungekey: {}",
        text(&key_out.stderr)
    );

    let munged = find_program("munged").unwrap();
    let seed = r("munge/seed");
    let pid = r("munge/munged.pid");
    let (socket_s, key_s) = (socket.display().to_string(), key.display().to_string());
    cluster.spawn(
        "munged",
        &munged,
        &[
            "--foreground",
            "--socket",
            &socket_s,
            "--key-file",
            &key_s,
            "--seed-file",
            &seed,
            "--pid-file",
            &pid,
        ],
    );
    cluster.wait_for("munged's socket", Duration::from_secs(20), || {
        socket.exists()
    });

    let conf_s = conf.display().to_string();
    let ctld = find_program("slurmctld").unwrap();
    cluster.spawn("slurmctld", &ctld, &["-D", "-i", "-f", &conf_s]);
    let slurmd = find_program("slurmd").unwrap();
    cluster.spawn("slurmd", &slurmd, &["-D", "-N", "localhost", "-f", &conf_s]);
    cluster.wait_for("the node to be idle", Duration::from_secs(30), || {
        let out = cluster.cmd("sinfo", &["--noheader", "--format=%t"]);
        text(&out.stdout).trim() == "idle"
    });
    cluster
}

#[test]
fn a_slurm_array_sweep_merges_to_the_unsharded_one_and_redoes_a_cancelled_shard() {
    if let Some(why) = missing_slurm() {
        if std::env::var("FIRETWIN_SLURM_REQUIRED").as_deref() == Ok("1") {
            panic!("slurm test: FIRETWIN_SLURM_REQUIRED=1 but {why}");
        }
        announce(&format!("slurm test: SKIPPED because {why}"));
        return;
    }
    let started = Instant::now();
    let cluster = start_cluster();
    let up = started.elapsed();
    let conf = cluster.conf.display().to_string();
    let env = [("SLURM_CONF", conf.as_str())];
    let whole = unsharded(&cluster.path("whole.csv"));

    // A 4-task array and its merge.
    let first = cluster.path("first");
    let out = submit(&first, &[], &env);
    ok(&out, "submission");
    let stdout = text(&out.stdout);
    assert!(stdout.contains("4 to run, 0 done"), "{stdout}");
    let t0 = Instant::now();
    cluster.wait_until_empty(Duration::from_secs(90));
    let array_s = t0.elapsed();
    let merged = std::fs::read(first.join("sweep.csv")).unwrap_or_else(|e| {
        panic!(
            "no merged CSV ({e}); merge log: {}\n{}",
            std::fs::read_to_string(first.join("logs/merge.log")).unwrap_or_default(),
            cluster.logs()
        )
    });
    assert!(
        merged == whole,
        "the Slurm merge differs from the unsharded sweep"
    );

    // Again, with one task cancelled while it runs.
    let second = cluster.path("second");
    let out = submit(&second, &[], &env);
    ok(&out, "second submission");
    let array = job_id(&text(&out.stdout), "array job ").expect("an array job id");
    let log = |i: &str| second.join("logs").join(format!("shard-{i}.log"));
    let mut victim = String::new();
    cluster.wait_for("a running task", Duration::from_secs(60), || {
        for line in cluster.queue() {
            if let Some((id, "RUNNING")) = line.split_once(' ') {
                if let Some(task) = id.strip_prefix(&format!("{array}_")) {
                    let started = std::fs::read_to_string(log(task)).unwrap_or_default();
                    if started.contains("starting") {
                        victim = task.to_string();
                        return true;
                    }
                }
            }
        }
        false
    });
    std::thread::sleep(Duration::from_millis(300));
    let cancel = cluster.cmd("scancel", &[&format!("{array}_{victim}")]);
    assert!(cancel.status.success(), "scancel: {}", text(&cancel.stderr));
    cluster.wait_until_empty(Duration::from_secs(90));
    let cancelled = second
        .join("shards")
        .join(format!("shard-{victim}-of-4.json"));
    assert!(
        !cancelled.exists(),
        "task {victim} finished before scancel reached it: {}",
        std::fs::read_to_string(log(&victim)).unwrap_or_default()
    );
    assert!(
        !second.join("sweep.csv").exists(),
        "the merge ran after a cancelled task"
    );
    let others: Vec<(PathBuf, SystemTime)> = (1..=4)
        .map(|i| second.join("shards").join(format!("shard-{i}-of-4.json")))
        .filter(|f| *f != cancelled)
        .map(|f| {
            let t = mtime(&f);
            (f, t)
        })
        .collect();
    assert_eq!(others.len(), 3);

    let out = submit(&second, &[], &env);
    ok(&out, "re-submission");
    let stdout = text(&out.stdout);
    assert!(stdout.contains("1 to run, 3 done"), "{stdout}");
    assert!(stdout.contains(&format!("shards {victim} ")), "{stdout}");
    cluster.wait_until_empty(Duration::from_secs(90));
    for (f, t) in &others {
        assert_eq!(mtime(f), *t, "{} was run again", f.display());
    }
    let merged = std::fs::read(second.join("sweep.csv")).unwrap();
    assert!(
        merged == whole,
        "the re-submitted merge differs from the unsharded sweep"
    );
    drop(cluster);
    announce(&format!(
        "slurm test: ran (daemons up in {:.1} s, first 4-task array and merge {:.1} s, {:.1} s in all; task {victim} cancelled and redone)",
        up.as_secs_f64(),
        array_s.as_secs_f64(),
        started.elapsed().as_secs_f64()
    ));
}
