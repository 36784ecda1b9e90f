//! Signal benchmarks (`cargo bench --bench signal`): CSV ingest of a 3-column trace of
//! 10 M rows and power-flow analysis of a 2-channel trace of 10 M samples, one core.
//! Prints medians over repeats, rates, and ratios to the targets (ingest ≥ 10 M rows/s,
//! analysis ≥ 50 M samples/s). The big files go to a temporary directory, never the repo.
//! Set GRAINRIG_BENCH_ROWS to change the size.

use grainrig::signal::power::{self, PowerOptions};
use grainrig::signal::trace::{self, ReadOptions};
use std::f64::consts::PI;
use std::io::Write;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// On-CPU time of this thread in seconds (the machine is shared, so wall time overstates
/// the single-core cost; rates below use CPU time).
fn cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// Median wall and on-CPU seconds over `reps` runs, and the last result.
fn time<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, f64, T) {
    let mut ws = Vec::new();
    let mut cs = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let c0 = cpu_s();
        let t0 = Instant::now();
        let r = f();
        ws.push(t0.elapsed().as_secs_f64());
        cs.push(cpu_s() - c0);
        last = Some(r);
    }
    (median(ws), median(cs), last.expect("reps > 0"))
}

fn vm_hwm_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmHWM"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn signals(n: usize, fs: f64) -> (Vec<f64>, Vec<f64>) {
    // Rigid 1 kg mass with a 20 N·s/m dashpot, x = 1 mm sin(2π·44t), plus a little noise.
    let w = 2.0 * PI * 44.0;
    let mut f = Vec::with_capacity(n);
    let mut a = Vec::with_capacity(n);
    let mut s: u64 = 0x9E3779B97F4A7C15;
    let mut noise = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for i in 0..n {
        let t = i as f64 / fs;
        let (sn, cs) = (w * t).sin_cos();
        a.push(-1e-3 * w * w * sn + 0.1 * noise());
        f.push(-1e-3 * w * w * sn + 20.0 * 1e-3 * w * cs + 0.1 * noise());
    }
    (f, a)
}

fn main() {
    let n: usize = std::env::var("GRAINRIG_BENCH_ROWS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    let fs = 5000.0;
    let dir = tempfile::tempdir().expect("temp dir");
    println!("signal benchmark: {n} rows/samples, one core");
    println!(
        "{:<52} {:>10} {:>14} {:>8}",
        "case", "median s", "rate /s", "target×"
    );

    // ---- CSV ingest: write two files (DAQ-style 7 significant digits; our own
    // full-precision format), streaming so the generator holds no trace in memory.
    let daq = dir.path().join("daq.csv");
    let full = dir.path().join("full.csv");
    {
        let w = 2.0 * PI * 44.0;
        let mut d = std::io::BufWriter::new(std::fs::File::create(&daq).expect("create"));
        let mut g = std::io::BufWriter::new(std::fs::File::create(&full).expect("create"));
        writeln!(d, "time_s,force_n,accel_m_s2").expect("write");
        writeln!(g, "time_s,force_n,accel_m_s2").expect("write");
        for i in 0..n {
            let t = i as f64 / fs;
            let a = -1e-3 * w * w * (w * t).sin();
            let f = a + 20e-3 * w * (w * t).cos();
            writeln!(d, "{t:.7},{f:.6e},{a:.6e}").expect("write");
            writeln!(g, "{t:e},{f:e},{a:e}").expect("write");
        }
    }
    let size = |p: &std::path::Path| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    let hwm0 = vm_hwm_kb().unwrap_or(0);
    let mut ingest_rate = 0.0;
    for (label, p, keep) in [
        ("ingest 3-col CSV, DAQ format (7 digits)", &daq, None),
        ("ingest 3-col CSV, full precision (17 digits)", &full, None),
        (
            "ingest 3-col CSV, DAQ format, keep force_n only",
            &daq,
            Some(vec!["force_n".to_string()]),
        ),
    ] {
        let o = ReadOptions {
            keep,
            ..Default::default()
        };
        let (wall, t, tr) = time(3, || trace::read_csv(p, &o).expect("read"));
        assert_eq!(tr.len(), n);
        let rate = n as f64 / t;
        if ingest_rate == 0.0 {
            ingest_rate = rate;
        }
        println!(
            "{:<52} {:>9.3} {:>9.3} {:>12.3e} {:>8.2}   ({:.0} MB/s, {} channels kept)",
            label,
            wall,
            t,
            rate,
            rate / 10e6,
            size(p) as f64 / t / 1e6,
            tr.channels.len() + 1
        );
    }
    let hwm1 = vm_hwm_kb().unwrap_or(0);
    println!(
        "  peak RSS grew {:.0} MB during ingest (3 columns × {n} × 8 B = {:.0} MB kept)",
        (hwm1.saturating_sub(hwm0)) as f64 / 1024.0,
        3.0 * n as f64 * 8.0 / 1e6
    );
    // Reference: the `csv` crate reading the same DAQ file into f64 columns.
    let (wall, t, rows) = time(1, || {
        let mut r = csv::Reader::from_path(&daq).expect("open");
        let mut cols = [Vec::new(), Vec::new(), Vec::new()];
        let mut rec = csv::ByteRecord::new();
        while r.read_byte_record(&mut rec).expect("read") {
            for (c, f) in cols.iter_mut().zip(rec.iter()) {
                c.push(
                    std::str::from_utf8(f)
                        .ok()
                        .and_then(|s| s.parse::<f64>().ok())
                        .unwrap_or(f64::NAN),
                );
            }
        }
        cols[0].len()
    });
    assert_eq!(rows, n);
    println!(
        "{:<52} {:>9.3} {:>9.3} {:>12.3e} {:>8.2}   (ours is {:.1}× faster)",
        "reference: csv crate ByteRecord + str::parse",
        wall,
        t,
        n as f64 / t,
        n as f64 / t / 10e6,
        ingest_rate / (n as f64 / t)
    );
    drop(dir);

    // ---- Power-flow analysis of 2 channels × n samples.
    let (f, a) = signals(n, fs);
    for (label, o) in [
        (
            "power flow, frequency given (Hann, 8 segments)",
            PowerOptions {
                frequencies_hz: vec![44.0],
                ..Default::default()
            },
        ),
        (
            "power flow, tones detected + refined",
            PowerOptions::default(),
        ),
        (
            "power flow + Welch cross-spectrum",
            PowerOptions {
                frequencies_hz: vec![44.0],
                welch: true,
                welch_segment: Some(1 << 14),
                ..Default::default()
            },
        ),
    ] {
        let (wall, t, r) = time(5, || power::analyse(fs, &f, &a, &o).expect("analyse"));
        let rate = n as f64 / t;
        println!(
            "{:<52} {:>9.3} {:>9.3} {:>12.3e} {:>8.2}   (P = {:.6} ± {:.1e} W, exact {:.6})",
            label,
            wall,
            t,
            rate,
            rate / 50e6,
            r.power_w,
            r.power_uncertainty_w,
            0.5 * 20.0 * (2.0 * PI * 44.0 * 1e-3f64).powi(2)
        );
    }
    println!(
        "rates use on-CPU time of the benchmark thread (medians): ingest in rows/s (target 1e7),"
    );
    println!("analysis in samples/s of the 2-channel trace (target 5e7)");
}
