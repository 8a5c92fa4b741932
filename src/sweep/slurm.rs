//! `firetwin sweep … --slurm DIR --shards N`: a sweep as a Slurm job array, one array task
//! per shard, and a merge job chained to it with `--dependency=afterok`.
//!
//! The folder holds everything:
//!
//! ```text
//! DIR/definition.json          the sweep's definition (what every shard must carry)
//! DIR/shard.sbatch             the array task: shard $SLURM_ARRAY_TASK_ID of N
//! DIR/merge.sbatch             sweep-merge --definition DIR/definition.json … the N shards
//! DIR/shards/shard-I-of-N.json one per shard, written by its task when it has run
//! DIR/logs/shard-I.log, merge.log
//! DIR/submitted                the job ids of the last submission
//! DIR/sweep.csv, sweep.json    the merged result, written by the merge job
//! ```
//!
//! Submitting again (the same command) redoes only the shards whose file is missing or is
//! not this sweep's shard (another definition, another shard, rows not its variants): a
//! cancelled or failed task leaves no file, since a shard's file is written at its end, in
//! one rename.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::shard::{self, Shard};
use super::table::{Definition, SweepFile};
use super::SweepError;

/// The shard's file in the sweep's folder.
pub fn shard_file(dir: &Path, shard: Shard) -> PathBuf {
    dir.join("shards")
        .join(format!("shard-{}-of-{}.json", shard.index, shard.count))
}

/// Whether a shard's file already holds this sweep's shard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardState {
    Done,
    Missing,
    /// The file is there but is not this sweep's shard: why.
    Stale(String),
}

/// Reads `file` and checks it against the sweep's definition and the shard.
pub fn shard_state(file: &Path, definition: &Definition, shard: Shard) -> ShardState {
    let text = match std::fs::read_to_string(file) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return ShardState::Missing,
        Err(e) => return ShardState::Stale(format!("unreadable: {e}")),
    };
    match serde_json::from_str::<SweepFile>(&text) {
        Err(e) => ShardState::Stale(format!("not a sweep's JSON file: {e}")),
        Ok(piece) => match shard::check_piece(&piece, definition, shard) {
            Ok(()) => ShardState::Done,
            Err(why) => ShardState::Stale(why),
        },
    }
}

/// Slurm's `--array` list for ascending indices: `1-3,5,7-8`.
pub fn array_spec(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        parts.push(if end == start {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(",")
}

/// One word for `sh`: single-quoted unless it is plainly safe.
pub fn shell_quote(word: &str) -> String {
    let safe = !word.is_empty()
        && word
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_./=:,+@%".contains(&b));
    if safe {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// What the array task and the merge job run. `sweep_args` are the sweep's own arguments
/// (scenario, `--set …`, `--plant …`, `--jobs …`) exactly as the unsharded sweep takes them.
pub struct Scripts {
    pub shard: String,
    pub merge: String,
}

pub fn scripts(exe: &Path, sweep_args: &[String], dir: &Path, count: usize) -> Scripts {
    let q = |s: &str| shell_quote(s);
    let exe = q(&exe.display().to_string());
    let args: Vec<String> = sweep_args.iter().map(|a| q(a)).collect();
    let shards = dir.join("shards");
    let shards_q = q(&shards.display().to_string());
    let shard = format!(
        "#!/bin/sh\n\
         # A Slurm array task of a firetwin sweep: task I runs shard I/{count}.\n\
         # Written by `firetwin sweep … --slurm`; submit the sweep with that command, which\n\
         # passes --array with the shards still to do.\n\
         set -eu\n\
         i=\"${{SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array}}\"\n\
         echo \"firetwin: shard $i/{count} starting on $(hostname)\"\n\
         exec {exe} sweep {args} --shard \"$i/{count}\" --out {shards_q}/shard-\"$i\"-of-{count}.json\n",
        args = args.join(" "),
    );
    let files: Vec<String> = (1..=count)
        .map(|index| {
            q(&shard_file(dir, Shard { index, count })
                .display()
                .to_string())
        })
        .collect();
    let merge = format!(
        "#!/bin/sh\n\
         # The merge job of a firetwin sweep on Slurm: the {count} shards into one result.\n\
         # Written by `firetwin sweep … --slurm`.\n\
         set -eu\n\
         exec {exe} sweep-merge --definition {def} --out {csv} --out {json} \\\n  {files}\n",
        def = q(&dir.join("definition.json").display().to_string()),
        csv = q(&dir.join("sweep.csv").display().to_string()),
        json = q(&dir.join("sweep.json").display().to_string()),
        files = files.join(" \\\n  "),
    );
    Scripts { shard, merge }
}

/// Runs `sbatch --parsable ARGS…` and returns the job id it prints.
pub fn sbatch(args: &[String]) -> Result<u64, SweepError> {
    let shown = || format!("sbatch {}", args.join(" "));
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .map_err(|e| {
            SweepError::Usage(format!(
                "--slurm: cannot run sbatch ({e}); is this a Slurm submit host?"
            ))
        })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(SweepError::Usage(format!(
            "--slurm: {} failed: {}",
            shown(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    // `--parsable` prints `ID` or `ID;CLUSTER`.
    stdout
        .trim()
        .split(';')
        .next()
        .and_then(|id| id.parse().ok())
        .ok_or_else(|| {
            SweepError::Usage(format!(
                "--slurm: {} printed no job id: {:?}",
                shown(),
                stdout.trim()
            ))
        })
}

/// The jobs of the last submission that Slurm still has queued or running (`squeue`).
pub fn still_queued(dir: &Path) -> Result<Vec<String>, SweepError> {
    let file = dir.join("submitted");
    let ids: Vec<String> = match std::fs::read_to_string(&file) {
        Ok(text) => text
            .split_whitespace()
            .filter(|w| w.bytes().all(|b| b.is_ascii_digit()))
            .map(str::to_string)
            .collect(),
        Err(_) => return Ok(Vec::new()),
    };
    if ids.is_empty() {
        return Ok(Vec::new());
    }
    let mut queued = Vec::new();
    // One id at a time: squeue refuses the whole list when one of them has left its memory.
    for id in ids {
        let out = Command::new("squeue")
            .args(["--noheader", "--format=%i %T", "--jobs", &id])
            .output()
            .map_err(|e| {
                SweepError::Usage(format!(
                    "--slurm: cannot run squeue ({e}) to see whether job {id} still runs"
                ))
            })?;
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() && !stderr.contains("Invalid job id") {
            return Err(SweepError::Usage(format!(
                "--slurm: squeue --jobs {id} failed: {}",
                stderr.trim()
            )));
        }
        if out.status.success() {
            queued.extend(
                String::from_utf8_lossy(&out.stdout)
                    .lines()
                    .filter(|l| !l.trim().is_empty())
                    .map(|l| l.trim().to_string()),
            );
        }
    }
    Ok(queued)
}
