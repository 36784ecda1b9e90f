//! Thread-scaling benchmark of a study: the whole point set, in memory (nothing stored, no
//! resume), on each thread count in turn, repeated (alternating the thread counts); wall-time median, min and max, the ratio
//! to the first thread count, and whether every run gave bit-identical results.

use crate::error::{Error, Result};
use crate::study::experiment::Experiment;
use crate::study::run::run_one;
use crate::study::spec::Study;
use rayon::prelude::*;
use std::time::Instant;

/// Timings of one thread count.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    /// Worker threads.
    pub threads: usize,
    /// Wall time of each repeat, s.
    pub wall_times_s: Vec<f64>,
    /// Median wall time, s.
    pub median_s: f64,
    /// Fastest repeat, s.
    pub min_s: f64,
    /// Slowest repeat, s.
    pub max_s: f64,
    /// Median over the first row's median.
    pub ratio_to_first: f64,
}

/// The benchmark table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchTable {
    /// Number of points in the sweep.
    pub points: usize,
    /// One row per thread count.
    pub rows: Vec<BenchRow>,
    /// Whether every repeat on every thread count gave bit-identical results.
    pub identical: bool,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Run every point of `study` on each of `threads`, `repeats` times (at least 1), and
/// compare.
pub fn compare_threads(
    study: &Study,
    exp: &dyn Experiment,
    threads: &[usize],
    repeats: usize,
) -> Result<BenchTable> {
    let keys = study.keys();
    exp.check_keys(&keys)?;
    let points = study.design.points()?;
    let mut reference: Option<Vec<Vec<(String, u64)>>> = None;
    let mut identical = true;
    let pools = threads
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t.max(1))
                .build()
                .map_err(|e| Error::Invalid(format!("cannot start {t} threads: {e}")))
        })
        .collect::<Result<Vec<_>>>()?;
    // Alternate the thread counts repeat by repeat (1, 2, 1, 2, …), so a change in the
    // machine's load during the benchmark falls on both alike.
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); threads.len()];
    for _ in 0..repeats.max(1) {
        for (ti, pool) in pools.iter().enumerate() {
            let t0 = Instant::now();
            let res: Vec<_> = pool.install(|| {
                points
                    .par_iter()
                    .enumerate()
                    .map(|(i, p)| run_one(exp, &keys, i, p))
                    .collect::<Result<Vec<_>>>()
            })?;
            times[ti].push(t0.elapsed().as_secs_f64());
            let bits: Vec<Vec<(String, u64)>> = res
                .iter()
                .map(|r| {
                    r.results
                        .iter()
                        .map(|(k, v)| (k.clone(), v.to_bits()))
                        .collect()
                })
                .collect();
            match &reference {
                None => reference = Some(bits),
                Some(r) => identical &= *r == bits,
            }
        }
    }
    let mut rows = Vec::new();
    for (&t, times) in threads.iter().zip(times) {
        let mut sorted = times.clone();
        let med = median(&mut sorted);
        rows.push(BenchRow {
            threads: t,
            min_s: sorted[0],
            max_s: sorted[sorted.len() - 1],
            median_s: med,
            wall_times_s: times,
            ratio_to_first: 0.0,
        });
    }
    let first = rows.first().map(|r| r.median_s).unwrap_or(0.0);
    for r in &mut rows {
        r.ratio_to_first = if first > 0.0 { r.median_s / first } else { 0.0 };
    }
    Ok(BenchTable {
        points: points.len(),
        rows,
        identical,
    })
}

impl BenchTable {
    /// The table as text.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "{} points; results identical on every run: {}\n",
            self.points,
            if self.identical { "yes" } else { "NO" }
        );
        s.push_str("threads  median_s   min_s      max_s      ratio\n");
        for r in &self.rows {
            s.push_str(&format!(
                "{:>7}  {:<9.4}  {:<9.4}  {:<9.4}  {:.3}\n",
                r.threads, r.median_s, r.min_s, r.max_s, r.ratio_to_first
            ));
        }
        s
    }
}
