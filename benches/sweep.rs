//! A sweep of 8 model-only missions (class 20A: a3 × chassis speed, all of them run, none
//! refused) on 1 and on 2 rayon threads.
//!     cargo bench --bench sweep
//!
//! The speed-up of 2 jobs over 1 is the figure (≥ 1.7× on 2 cores); each variant is
//! independent, so only the cores the machine really has free limit it.

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use firetwin::mission::physics::PlantKind;
use firetwin::sweep::Sweep;
use indicatif::ProgressBar;

fn sweep_jobs(c: &mut Criterion) {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/class_20a.toml");
    let sets = [
        "arm.a3=1.5:1.7:4".to_string(),
        "chassis.speed_mps=0.8:0.88:2".to_string(),
    ];
    let sweep = Sweep::new(&scenario, &sets, PlantKind::Model).expect("the sweep is valid");
    let variants: Vec<usize> = (0..sweep.count()).collect();
    assert_eq!(variants.len(), 8);
    let mut group = c.benchmark_group("sweep of 8 missions");
    // About 1 s per sweep on one core: 10 samples need more than criterion's default 5 s.
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(15));
    for jobs in [1, 2] {
        group.bench_function(format!("{jobs} job(s)"), |b| {
            b.iter(|| {
                let rows = sweep
                    .run(&variants, jobs, &ProgressBar::hidden())
                    .expect("the sweep runs");
                assert!(
                    rows.iter().all(|r| r.results.is_some()),
                    "every variant ran"
                );
                rows
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sweep_jobs);
criterion_main!(benches);
