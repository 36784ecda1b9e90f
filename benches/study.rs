//! Study benchmark (issue 10's Must-show): a 20-point amplitude sweep of the 200-particle
//! container scene run in memory on 1 and 2 threads, side by side: median wall time of ≥ 3
//! repeats, min–max, the 2-thread / 1-thread ratio (target: ≤ 0.6) and whether every run
//! gave bit-identical results. Prints a table; asserts nothing about time.
//!
//! Default: rigs/studies/scenes/container-vertical.toml (Table 7.1, 200 spheres, 50 Hz) with
//! `shaking.acceleration_amplitude_g=0.5:6:20` and 0.2 s of shaking per point (0.05 s
//! transient), the bed read from rigs/beds/. Wall times on a shared machine depend on what
//! else runs: read the ratio with the machine's load (printed).
//! The analytic damper (no DEM, the study machinery's scaling alone):
//!   GRAINRIG_BENCH_TARGET=analytic:damper \
//!   GRAINRIG_BENCH_VARY=acceleration_amplitude_g=0.5:6:20 \
//!   GRAINRIG_BENCH_SET=quadrature_steps=4000000,friction_force_n=0.02 cargo bench --bench study
//! (`grainrig sweep TARGET --vary … --bench` prints the same table.)
//! Environment: GRAINRIG_BENCH_TARGET, GRAINRIG_BENCH_VARY (one axis),
//! GRAINRIG_BENCH_SET (comma-separated key=value; empty for none), GRAINRIG_BENCH_REPEATS.

use grainrig::study::design::{Axis, Combine};
use grainrig::study::spec::parse_set;
use grainrig::study::{bench, build_experiment, Experiment, SceneExperiment, Study, Target};

fn env(name: &str, default: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| default.to_string())
}

fn main() {
    let target = env(
        "GRAINRIG_BENCH_TARGET",
        "rigs/studies/scenes/container-vertical.toml",
    );
    let vary = env(
        "GRAINRIG_BENCH_VARY",
        "shaking.acceleration_amplitude_g=0.5:6:20",
    );
    let set = env(
        "GRAINRIG_BENCH_SET",
        "shaking.duration_s=0.2,shaking.transient_s=0.05",
    );
    let repeats: usize = env("GRAINRIG_BENCH_REPEATS", "3")
        .parse()
        .unwrap_or(3)
        .max(3);
    let fixed: Vec<(String, String)> = set
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| parse_set(s).expect("GRAINRIG_BENCH_SET"))
        .collect();
    let axis = Axis::parse(&vary, false).expect("GRAINRIG_BENCH_VARY");
    let study = Study::from_args(&target, vec![axis], Combine::Grid, fixed).expect("study");
    let exp: Box<dyn Experiment> = match &study.target {
        Target::Scene(p) => Box::new(
            SceneExperiment::new(
                grainrig::scene::study::SceneRun::read(p).expect("scene"),
                &study.fixed,
            )
            .expect("experiment"),
        ),
        t => build_experiment(t, &study.fixed).expect("experiment"),
    };
    println!(
        "study benchmark: {} --vary {vary} (set: {set})",
        study.target.display()
    );
    let t = bench::compare_threads(&study, exp.as_ref(), &[1, 2], repeats).expect("bench");
    print!("{}", t.to_text());
    if let Some(two) = t.rows.get(1) {
        println!(
            "2 threads / 1 thread = {:.3} (target ≤ 0.6); machine has {} CPUs; load average \
             at the end: {}",
            two.ratio_to_first,
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            std::fs::read_to_string("/proc/loadavg")
                .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
                .unwrap_or_else(|_| "unknown".into())
        );
    }
}
