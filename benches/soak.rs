//! Long sweeps hold steady: resident memory per variant and the temp files left behind.
//!
//!     benches/soak.sh                       # both soaks of BENCHMARKS.md
//!     cargo bench --bench soak -- --plant model --variants 2000 [--jobs J] [--every K]
//!
//! Builds one [`Sweep`] over class 20A (`arm.a3` × `chassis.speed_mps`, N variants) and runs
//! it a chunk of `--jobs` variants at a time through [`Sweep::run`] (each chunk makes its own
//! temp folder and rayon pool, as a sweep does). For each chunk it reads from
//! /proc/self/status the peak resident memory while the chunk ran (VmHWM, reset before it
//! through /proc/self/clear_refs) and the resident memory after it (VmRSS). The peak is the
//! figure held to the bound: after a variant the allocator may or may not have handed its
//! buffers back to the system (VmRSS after a model-only variant is either ≈ 8 MB or ≈ 49 MB,
//! whichever way the heap was trimmed), while the peak is what the variant needed.
//!
//! Variants differ in what they need (one that fails early needs less), so the bound compares
//! windows: the largest peak of variants 1–10 with the largest of the last ten. Prints
//! `variant peak_kib rss_kib` every `--every` variants, then the two windows and the growth
//! between them, the process' own high-water mark, the rows' verdicts, and what the temp
//! folder holds that it did not hold before. Exits 1 when the peak grew by more than 10 % or
//! something is left in the temp folder.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use firetwin::mission::physics::PlantKind;
use firetwin::sweep::table::RowVerdict;
use firetwin::sweep::Sweep;
use indicatif::ProgressBar;

/// A `VmRSS:` or `VmHWM:` line of /proc/self/status (KiB).
fn status_kib(field: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or_else(|| panic!("a {field} line"))
}

/// Resets VmHWM, the peak resident memory, to the current resident memory (Linux ≥ 4.0).
fn reset_peak() {
    std::fs::write("/proc/self/clear_refs", "5").expect("/proc/self/clear_refs");
}

fn temp_entries() -> BTreeSet<PathBuf> {
    std::fs::read_dir(std::env::temp_dir())
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default()
}

fn main() {
    let mut plant = PlantKind::Model;
    let mut variants = 2000usize;
    let mut jobs = 1usize;
    let mut every = 0usize;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().unwrap_or_else(|| panic!("{arg} needs a value"));
        match arg.as_str() {
            "--plant" => {
                plant = match value().as_str() {
                    "model" => PlantKind::Model,
                    "physics" => PlantKind::Physics,
                    other => panic!("--plant model|physics, not {other}"),
                }
            }
            "--variants" => variants = value().parse().expect("--variants N"),
            "--jobs" => jobs = value().parse().expect("--jobs N"),
            "--every" => every = value().parse().expect("--every K"),
            // `cargo bench` passes `--bench`.
            "--bench" => {}
            other => panic!("unknown argument {other}"),
        }
    }
    assert!(
        variants >= 10 && variants.is_multiple_of(2) && jobs >= 1,
        "an even count ≥ 10"
    );
    let every = if every == 0 {
        (variants / 50).max(1)
    } else {
        every
    };
    // Two axes whose product is the variant count: a3 over as many values as fit.
    let speeds = (1..=variants)
        .rev()
        .find(|n| variants.is_multiple_of(*n) && *n <= 50 && variants / n >= 2)
        .unwrap();
    let sets = [
        format!("arm.a3=1.6:1.8:{}", variants / speeds),
        format!("chassis.speed_mps=0.80:0.90:{speeds}"),
    ];
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/class_20a.toml");
    let before = temp_entries();
    let started = Instant::now();
    let sweep = Sweep::new(&scenario, &sets, plant).expect("the sweep is valid");
    assert_eq!(sweep.count(), variants);
    println!(
        "# soak: {variants} variants ({}, {}) on the {} plant, {jobs} job(s), temp {}",
        sets[0],
        sets[1],
        plant.label(),
        std::env::temp_dir().display()
    );
    println!("variant peak_kib rss_kib");
    let hidden = ProgressBar::hidden();
    let (mut peak, mut rss) = (Vec::with_capacity(variants), Vec::with_capacity(variants));
    let (mut pass, mut fail, mut invalid) = (0, 0, 0);
    let indices: Vec<usize> = (0..variants).collect();
    for chunk in indices.chunks(jobs) {
        reset_peak();
        let rows = sweep.run(chunk, jobs, &hidden).expect("the sweep runs");
        for row in &rows {
            match row.verdict {
                RowVerdict::Pass => pass += 1,
                RowVerdict::Fail => fail += 1,
                RowVerdict::Invalid => invalid += 1,
            }
        }
        let (high, now) = (status_kib("VmHWM:"), status_kib("VmRSS:"));
        for &i in chunk {
            peak.push(high);
            rss.push(now);
            if (i + 1) % every == 0 || i == 9 || i + 1 == variants {
                println!("{} {high} {now}", i + 1);
            }
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let at10 = *peak[..10].iter().max().unwrap();
    let last = *peak[variants - 10..].iter().max().unwrap();
    let growth = (last as f64 - at10 as f64) / at10 as f64 * 100.0;
    let left: Vec<PathBuf> = temp_entries().difference(&before).cloned().collect();
    println!(
        "# rows: {pass} pass, {fail} fail, {invalid} invalid; wall {wall_s:.0} s ({:.3} s per variant)",
        wall_s / variants as f64
    );
    println!(
        "# peak RSS: variants 1–10 {at10} KiB, last 10 {last} KiB, growth {growth:+.1} %, largest {} KiB",
        peak.iter().max().unwrap()
    );
    println!(
        "# RSS after: 10th variant {} KiB, last {} KiB, largest {} KiB",
        rss[9],
        rss[variants - 1],
        rss.iter().max().unwrap()
    );
    println!("# temp files left: {}", left.len());
    for p in &left {
        println!("#   {}", p.display());
    }
    if growth > 10.0 || !left.is_empty() {
        println!("# NOT STEADY");
        std::process::exit(1);
    }
    println!("# steady");
}
