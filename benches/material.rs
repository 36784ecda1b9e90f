//! Material benchmarks (run: `cargo bench --bench material`).
//!
//! 1. A 20-term Prony fit (NNLS + 4 re-linearisation passes) on all 407 Appendix A points
//!    (master curve at 20 °C by the thesis's WLF, nothing excluded) — target < 10 ms; for
//!    scale, pyvisco's optimised 12-term fit takes 82 ms on this machine, its plain fit 8 ms.
//! 2. The same on the 360 artefact-free points.
//! 3. The whole chain: artefact detection, shift fitting from the data (twice), WLF fit,
//!    collapse measures, master curve, then the 20-term fit.
//!
//! Prints medians (and minima) over repeats.

use grainrig::material::analysis::{fit_material, MasterOptions, TermChoice};
use grainrig::material::artefacts::{detect, ArtefactRule};
use grainrig::material::dmta::DmtaData;
use grainrig::material::fit::{fit_prony, FitData, PronyFitOptions};
use grainrig::material::master::MasterCurve;
use grainrig::material::tts::{ShiftLaw, Wlf};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn time<F: FnMut()>(repeats: usize, mut f: F) -> (f64, f64) {
    f(); // warm-up
    let mut v: Vec<f64> = (0..repeats)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0])
}

fn main() {
    let d = DmtaData::read_csv(Path::new("fixtures/material/dmta_blue_elastomer.csv"))
        .expect("fixture");
    let law = ShiftLaw::Wlf(Wlf::blue_elastomer());
    let all = MasterCurve::build(&d, &law, 293.15, true, &vec![false; d.len()]).expect("curve");
    let fd_all = FitData::from_master(&all).expect("fit data");
    let opts = MasterOptions::default();
    let art = detect(&d, &ArtefactRule::default(), None, 293.15).expect("detect");
    let clean = MasterCurve::build(&d, &law, 293.15, true, &art.excluded).expect("curve");
    let fd_clean = FitData::from_master(&clean).expect("fit data");
    let po = PronyFitOptions::default();
    let repeats = 50;
    let mut rows = Vec::new();
    let (m, lo) = time(repeats, || {
        black_box(fit_prony(black_box(&fd_all), &po).expect("fit"));
    });
    rows.push((format!("20-term fit, {} points", fd_all.len()), m, lo));
    let (m, lo) = time(repeats, || {
        black_box(fit_prony(black_box(&fd_clean), &po).expect("fit"));
    });
    rows.push((
        format!(
            "20-term fit, {} points (within-isotherm artefacts out)",
            fd_clean.len()
        ),
        m,
        lo,
    ));
    let (m, lo) = time(repeats, || {
        black_box(fit_material(black_box(&d), &opts, TermChoice::Fixed(20), &po).expect("fit"));
    });
    rows.push((
        "artefacts + shift fitting + WLF + 20-term fit".into(),
        m,
        lo,
    ));
    println!("material benchmarks (median of {repeats} repeats)");
    println!(
        "{:<58} {:>11} {:>11} {:>13} {:>13}",
        "case", "median ms", "min ms", "vs 10 ms", "vs pyvisco 82"
    );
    for (name, m, lo) in rows {
        println!(
            "{:<58} {:>11.3} {:>11.3} {:>12.2}x {:>12.1}x",
            name,
            m * 1e3,
            lo * 1e3,
            m / 10e-3,
            82e-3 / m
        );
    }
    println!("(ratio 'vs 10 ms' < 1 meets the target; 'vs pyvisco 82' = how many times faster than pyvisco's optimised 12-term fit)");
}
