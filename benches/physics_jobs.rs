//! Physics missions on 1 and on 2 threads: the speed-up a `--jobs 2` sweep on the Rapier
//! plant can get on this machine (the goal: ≥ 1.7× on 2 cores), measured through the
//! library until `firetwin sweep --plant physics` lands:
//!     cargo bench --bench physics_jobs
//!
//! Four class 20A missions on the Rapier plant (the shipped scenario, no recording), run on a
//! rayon pool of 1 thread and of 2 threads, alternating, three rounds. Prints the wall time of
//! each and the speed-up of the medians. Each mission builds its own plant; nothing is shared
//! but the prepared mission.

use std::path::Path;
use std::time::Instant;

use firetwin::mission::{Mission, Quiet};
use rayon::prelude::*;

fn missions(mission: &Mission, n: usize, jobs: usize) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .expect("a rayon pool");
    let started = Instant::now();
    let agent: Vec<f64> = pool.install(|| {
        (0..n)
            .into_par_iter()
            .map(|_| {
                let mut plant = firetwin::mission::physics::plant(mission).expect("plant");
                let outcome = mission.run(&mut plant, &mission.physics_run_config, &mut Quiet);
                std::hint::black_box(&outcome);
                plant.time()
            })
            .collect()
    });
    assert!(agent.iter().all(|t| *t > 10.0), "every mission ran");
    started.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing: skip then.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/class_20a.toml");
    let mission = Mission::prepare(&scenario).expect("the shipped scenario");
    let n = 4;
    let (mut one, mut two) = (Vec::new(), Vec::new());
    for round in 1..=3 {
        one.push(missions(&mission, n, 1));
        two.push(missions(&mission, n, 2));
        println!(
            "round {round}: {n} physics missions, 1 job {:.3} s, 2 jobs {:.3} s",
            one[round - 1],
            two[round - 1]
        );
    }
    let (a, b) = (median(one), median(two));
    println!(
        "median: 1 job {a:.3} s, 2 jobs {b:.3} s, speed-up {:.2}x",
        a / b
    );
}
