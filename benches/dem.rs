//! DEM benchmark: particle-steps per second on the 200-sphere vertical scene (Table 7.1
//! bed, 50 Hz, 1.6 g, Δt = 1e-5 s, shaking phase only), single core. Prints a table with
//! medians over repeats and the ratio to the target (1e7 particle-steps/s) and to the
//! reference open-source code (8e6 on this machine, from the issue).

use grainrig::dem::motion::{Motion, Sinusoid};
use grainrig::dem::packing::{self, box_walls, escape_planes, PackingSpec};
use nalgebra::Vector3;
use std::time::Instant;

fn main() {
    let spec = PackingSpec::thesis(200, 1);
    let dir = std::path::Path::new("rigs/beds");
    let t0 = Instant::now();
    // Shipped beds are only read; a bed packed here goes to the user bed cache.
    let l = packing::find_or_pack(&spec, Some(dir), &packing::default_cache_dir()).expect("bed");
    let (bed, fresh) = (l.bed, l.regenerated);
    println!(
        "bed: {} ({}, {:.2} s)",
        l.file.display(),
        if fresh { "packed now" } else { "checkpoint" },
        t0.elapsed().as_secs_f64()
    );
    let dt = 1e-5;
    let shake_s: f64 = std::env::var("DEM_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.6);
    let steps = (shake_s / dt).round() as u64;
    let repeats = 5;
    let mut rates = Vec::new();
    for _ in 0..repeats {
        let walls = box_walls(spec.inner_size_m, None);
        let esc = escape_planes(&walls, Some(0.08));
        let mut w = bed.world(walls, esc, Some(dt)).expect("world");
        let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
        w.set_box(m.displacement(0.0), m.displacement(-dt));
        w.reset_ledger();
        let t = Instant::now();
        let c0 = cpu_seconds();
        w.run_prescribed(&m, steps).expect("run");
        let s = t.elapsed().as_secs_f64();
        let c = cpu_seconds() - c0;
        rates.push((
            steps as f64 * 200.0 / s,
            s,
            w.rebuilds,
            steps as f64 * 200.0 / c,
        ));
    }
    let mut cpu: Vec<f64> = rates.iter().map(|r| r.3).collect();
    cpu.sort_by(f64::total_cmp);
    rates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (med, secs, rebuilds, _) = rates[repeats / 2];
    let cmed = cpu[repeats / 2];
    println!("| scene | steps | median wall s | particle-steps/s (wall) | per CPU-second | vs target 1e7 (wall / CPU) | vs reference 8e6 (wall / CPU) | rebuilds |");
    println!("|---|---|---|---|---|---|---|---|");
    println!(
        "| vertical 200, 50 Hz 1.6 g, dt 1e-5 | {steps} | {secs:.3} | {med:.3e} | {cmed:.3e} | {:.2} / {:.2} | {:.2} / {:.2} | {rebuilds} |",
        med / 1e7,
        cmed / 1e7,
        med / 8e6,
        cmed / 8e6
    );
    println!("(per CPU-second uses this process's user+system time from /proc/self/stat, so it stays meaningful on a shared, loaded machine)");
    println!(
        "min {:.3e}, max {:.3e} over {repeats} repeats",
        rates[0].0,
        rates[repeats - 1].0
    );
}

/// User + system CPU seconds of this process (Linux /proc/self/stat, clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    // fields after the command: state(0) ... utime(11) stime(12)
    let ut: f64 = f.get(11).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    let st: f64 = f.get(12).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    (ut + st) / 100.0
}
