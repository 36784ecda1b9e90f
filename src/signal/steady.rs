//! Steady-state power from two cumulative energy traces of a periodically driven system: the
//! energy dissipated inside it and the work done on it (thesis sections 6.3, 7.2: the
//! dissipated power is the slope of cumulative dissipation "after the transient").
//!
//! Method. Over each whole drive period the mean dissipation rate p_k and the mean input
//! power q_k are the energy increments divided by the period (cycle boundaries fall between
//! samples; the cumulative traces are interpolated linearly there). The two differ by the
//! rate of change of the stored mechanical energy: while a bed settles or compacts it
//! releases energy and p_k > q_k; in steady state they agree on average. The steady window
//! starts at the first cycle k₀ from which the mean of p − q, both over every remaining cycle
//! and over the first `min_cycles` of them, is within `tolerance` of the mean input power or
//! within the 95 % uncertainty of that mean (Student t, with the cycle-to-cycle scatter taken
//! from successive differences so that a slow trend does not pass for noise). The steady
//! power is the mean of p_k over the window, with its 95 % uncertainty t·s/√m.
//!
//! Beside it: the transient's excess — the energy dissipated before the window beyond the
//! steady rate — as a share of all dissipation; and, when no window qualifies, a suggested
//! duration: the per-cycle difference over the last half is fitted with A·e^(−t/τ) and
//! extrapolated to where it falls below the tolerance, plus `min_cycles` cycles (twice the
//! record when it does not decay).
//!
//! Left out: non-periodic drives (the cycle is the averaging unit), and systems whose
//! stored energy drifts for reasons other than relaxation (a steadily heating bed).

use super::spectrum::{mean_std, t95};
use crate::error::{Error, Result};
use serde::Serialize;

/// Options of the steady-state detector.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyOptions {
    /// Drive frequency, Hz (one cycle is the averaging unit).
    pub frequency_hz: f64,
    /// Relative agreement asked of dissipation and input power (default 0.02).
    pub tolerance: f64,
    /// Fewest whole cycles a steady window may have (default 5).
    pub min_cycles: usize,
}

impl SteadyOptions {
    /// Defaults at a drive frequency: 2 % agreement, at least 5 cycles.
    pub fn at(frequency_hz: f64) -> Self {
        Self {
            frequency_hz,
            tolerance: 0.02,
            min_cycles: 5,
        }
    }
}

/// The steady state found (or not) in a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// True when a steady window was found.
    pub steady: bool,
    /// Start of the steady window (of the last `min_cycles` cycles when not steady), s.
    pub start_s: f64,
    /// Whole cycles in the window.
    pub cycles: usize,
    /// Mean dissipation rate over the window, W.
    pub power_w: f64,
    /// Its 95 % uncertainty, W.
    pub power_w_uncertainty: f64,
    /// Mean input power over the window, W.
    pub input_power_w: f64,
    /// Its 95 % uncertainty, W.
    pub input_power_w_uncertainty: f64,
    /// (dissipation − input) / input over the window.
    pub relative_difference: f64,
    /// Energy dissipated before the window beyond the steady rate, J.
    pub transient_excess_j: f64,
    /// That excess over all the energy dissipated in the record.
    pub transient_share: f64,
    /// When not steady: a record length that should reach steady state, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suggested_duration_s: Option<f64>,
}

/// Cumulative value at fractional sample position `x` (linear interpolation).
fn at(e: &[f64], x: f64) -> f64 {
    let i = (x.floor() as usize).min(e.len() - 1);
    let j = (i + 1).min(e.len() - 1);
    let w = x - i as f64;
    e[i] + w * (e[j] - e[i])
}

/// Detect the steady state of cumulative `dissipated_j` and `input_j`, sampled at `fs_hz`
/// from t = 0.
pub fn detect(
    fs_hz: f64,
    dissipated_j: &[f64],
    input_j: &[f64],
    opts: &SteadyOptions,
) -> Result<SteadyState> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::Invalid(format!(
            "steady state: sample rate {fs_hz} Hz is not positive"
        )));
    }
    if !(opts.frequency_hz.is_finite() && opts.frequency_hz > 0.0) {
        return Err(Error::Invalid(format!(
            "steady state: drive frequency {} Hz is not positive",
            opts.frequency_hz
        )));
    }
    if dissipated_j.len() != input_j.len() {
        return Err(Error::Invalid(
            "steady state: the two energy traces differ in length".into(),
        ));
    }
    let spc = fs_hz / opts.frequency_hz; // samples per cycle
    let n = dissipated_j.len();
    let cycles = if n >= 2 {
        ((n - 1) as f64 / spc).floor() as usize
    } else {
        0
    };
    let min_c = opts.min_cycles.max(2);
    if cycles < min_c {
        return Err(Error::Invalid(format!(
            "steady state: the record holds {cycles} whole cycles, fewer than the {min_c} a steady window needs"
        )));
    }
    let period = 1.0 / opts.frequency_hz;
    let p: Vec<f64> = (0..cycles)
        .map(|k| {
            (at(dissipated_j, (k + 1) as f64 * spc) - at(dissipated_j, k as f64 * spc)) / period
        })
        .collect();
    let q: Vec<f64> = (0..cycles)
        .map(|k| (at(input_j, (k + 1) as f64 * spc) - at(input_j, k as f64 * spc)) / period)
        .collect();
    let diff: Vec<f64> = p.iter().zip(&q).map(|(a, b)| a - b).collect();
    // Cycle-to-cycle scatter of the difference from successive differences (von Neumann),
    // which a slow trend does not inflate.
    let noise = |v: &[f64]| -> f64 {
        if v.len() < 2 {
            return 0.0;
        }
        let ss: f64 = v.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
        (ss / (2.0 * (v.len() - 1) as f64)).sqrt()
    };
    let within = |v: &[f64], sigma: f64, qm: f64| -> bool {
        let m = v.len();
        let md = v.iter().sum::<f64>() / m as f64;
        md.abs() <= (opts.tolerance * qm.abs()).max(t95(m - 1) * sigma / (m as f64).sqrt())
    };
    let start = (0..=cycles - min_c).find(|&k0| {
        let w = &diff[k0..];
        let sigma = noise(w);
        let (qm, _) = mean_std(&q[k0..]);
        within(w, sigma, qm) && within(&w[..min_c], sigma, qm)
    });
    let steady = start.is_some();
    let k0 = start.unwrap_or(cycles - min_c);
    let m = cycles - k0;
    let (pm, ps) = mean_std(&p[k0..]);
    let (qm, qs) = mean_std(&q[k0..]);
    let t = t95(m - 1) / (m as f64).sqrt();
    let start_s = k0 as f64 * period;
    let e_start = at(dissipated_j, k0 as f64 * spc) - dissipated_j[0];
    let e_total = at(dissipated_j, cycles as f64 * spc) - dissipated_j[0];
    let excess = e_start - pm * start_s;
    let suggested_duration_s = (!steady).then(|| {
        // Fit ln(diff) = ln A − t/τ over the last half, where the difference is positive.
        let h = cycles / 2;
        let pts: Vec<(f64, f64)> = (h..cycles)
            .filter(|&k| diff[k] > 0.0)
            .map(|k| ((k as f64 + 0.5) * period, diff[k].ln()))
            .collect();
        let record = cycles as f64 * period;
        let target = opts.tolerance * qm.abs();
        if pts.len() >= 3 && target > 0.0 {
            let nn = pts.len() as f64;
            let xm = pts.iter().map(|p| p.0).sum::<f64>() / nn;
            let ym = pts.iter().map(|p| p.1).sum::<f64>() / nn;
            let sxy: f64 = pts.iter().map(|p| (p.0 - xm) * (p.1 - ym)).sum();
            let sxx: f64 = pts.iter().map(|p| (p.0 - xm).powi(2)).sum();
            let slope = sxy / sxx;
            if slope < 0.0 && slope.is_finite() {
                // ym + slope (t − xm) = ln target
                let t_hit = xm + (target.ln() - ym) / slope;
                let d = t_hit.max(record) + opts.min_cycles as f64 * period;
                if d.is_finite() {
                    return d;
                }
            }
        }
        2.0 * record
    });
    Ok(SteadyState {
        steady,
        start_s,
        cycles: m,
        power_w: pm,
        power_w_uncertainty: t * ps,
        input_power_w: qm,
        input_power_w_uncertainty: t * qs,
        relative_difference: (pm - qm) / qm,
        transient_excess_j: excess,
        transient_share: if e_total != 0.0 {
            excess / e_total
        } else {
            0.0
        },
        suggested_duration_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cumulative energies of a system driven at f: input power P0 with a ripple that
    /// integrates to zero over a cycle, dissipation P0 + A·e^(−t/τ) (the stored energy
    /// relaxes), both in closed form.
    fn traces(f: f64, fs: f64, dur: f64, p0: f64, a: f64, tau: f64) -> (Vec<f64>, Vec<f64>) {
        let w = 2.0 * std::f64::consts::PI * f;
        let n = (dur * fs).round() as usize + 1;
        let t = |i: usize| i as f64 / fs;
        let input = (0..n)
            .map(|i| p0 * t(i) + 0.3 * p0 / w * (1.0 - (w * t(i)).cos()))
            .collect();
        let diss = (0..n)
            .map(|i| p0 * t(i) + a * tau * (1.0 - (-t(i) / tau).exp()))
            .collect();
        (diss, input)
    }

    #[test]
    fn finds_the_window_the_closed_form_predicts() {
        // f = 50 Hz, 4 s, P0 = 0.11 W, excess 0.012 W decaying with τ = 0.5 s.
        let (f, fs, dur, p0, a, tau) = (50.0, 5000.0, 4.0, 0.11, 0.012, 0.5);
        let (d, q) = traces(f, fs, dur, p0, a, tau);
        let s = detect(fs, &d, &q, &SteadyOptions::at(f)).unwrap();
        assert!(s.steady);
        // Analytic criterion (noise-free, so only the 2 % tolerance binds, and the first five
        // cycles of a window are its worst): the mean excess over [t0, t0 + 5T] is
        // Aτ e^(−t0/τ)(1 − e^(−5T/τ))/(5T) ≤ 0.02·P0, i.e. t0 as below; the window starts at
        // the first cycle boundary at or after it.
        let t5 = 5.0 / f;
        let t0 = tau * (a * tau * (1.0 - (-t5 / tau).exp()) / (t5 * 0.02 * p0)).ln();
        let want_start = (t0 * f).ceil() / f;
        assert!(
            (s.start_s - want_start).abs() < 1e-9,
            "{} vs {want_start}",
            s.start_s
        );
        let mean_excess = |t0: f64| a * tau * ((-t0 / tau).exp() - (-dur / tau).exp()) / (dur - t0);
        // Steady power: P0 + mean excess over the window, exactly.
        let want = p0 + mean_excess(s.start_s);
        assert!(
            (s.power_w - want).abs() < 1e-9 * p0,
            "{} vs {want}",
            s.power_w
        );
        assert!((s.input_power_w - p0).abs() < 1e-9 * p0);
        // Transient excess: ∫₀^t0 A e^(−t/τ) dt − (mean excess in the window)·t0.
        let ex = a * tau * (1.0 - (-s.start_s / tau).exp()) - mean_excess(s.start_s) * s.start_s;
        assert!(
            (s.transient_excess_j - ex).abs() < 1e-9 * ex,
            "{} vs {ex}",
            s.transient_excess_j
        );
        assert!(s.suggested_duration_s.is_none());
    }

    #[test]
    fn refuses_a_run_that_is_not_steady_and_suggests_a_duration() {
        // τ = 2 s over a 1 s record: the excess stays above 2 % throughout.
        let (f, fs, dur, p0, a, tau) = (50.0, 5000.0, 1.0, 0.11, 0.02, 2.0);
        let (d, q) = traces(f, fs, dur, p0, a, tau);
        let s = detect(fs, &d, &q, &SteadyOptions::at(f)).unwrap();
        assert!(!s.steady);
        // Analytic: the per-cycle excess A e^(−t/τ) falls to 0.02·P0 at τ ln(A/(0.02 P0)),
        // then 5 cycles more.
        let want = tau * (a / (0.02 * p0)).ln() + 5.0 / f;
        let got = s.suggested_duration_s.unwrap();
        assert!((got - want).abs() < 0.01 * want, "{got} vs {want}");
    }

    #[test]
    fn noisy_input_power_is_judged_by_its_uncertainty() {
        // Input power with a large cycle-to-cycle scatter (±20 %) and an excess of 3 %:
        // within the uncertainty of the mean, so the run counts as steady from the start.
        let (f, fs) = (50.0, 1000.0);
        let n = 20 * 20 + 1;
        let mut q = vec![0.0; n];
        let mut d = vec![0.0; n];
        for i in 1..n {
            let k = (i - 1) / 20;
            let noise = if k % 2 == 0 { 0.2 } else { -0.2 };
            q[i] = q[i - 1] + 0.1 * (1.0 + noise) / fs;
            d[i] = d[i - 1] + 0.1 * 1.03 / fs;
        }
        let s = detect(fs, &d, &q, &SteadyOptions::at(f)).unwrap();
        assert!(s.steady);
        assert_eq!(s.start_s, 0.0);
        assert!(detect(fs, &d[..50], &q[..50], &SteadyOptions::at(f)).is_err());
    }
}
