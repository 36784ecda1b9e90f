//! Energy-trace analyser (thesis sections 6.3, 7.2): the steady dissipated power as the
//! slope of cumulative dissipated energy after the start-up transient, per mechanism
//! (friction, viscous, …) when the trace carries them.
//!
//! Method. The record is cut into blocks (whole excitation periods when the frequency is
//! known, so the periodic ripple of E(t) cancels; otherwise equal lengths with a
//! least-squares slope each). The steady slope is the median of the last half of the
//! blocks; the transient ends at the start of the first block from which every block slope
//! stays within `tolerance` (relative) of it — or within three median absolute deviations
//! when the blocks are noisier than that. The power is then the slope over the steady part
//! (end-point difference over whole periods, else a least-squares line), and its 95 %
//! uncertainty is `t_{0.975,m−1}·s/√m` over the m steady block slopes. Every column uses
//! the steady window found on the total.
//!
//! Column convention for [`analyse_trace`]: mechanism columns are named
//! `dissipated_<mechanism>_j` (cumulative energy, J); the total is `dissipated_total_j` if
//! present, else the sum of the mechanisms. With no `dissipated_*` column every `*_j`
//! column is taken as a mechanism.
//!
//! Left out: energy traces that are not monotone on average (stored energies), for which a
//! "dissipated power" has no meaning; they are analysed all the same if passed in.

use super::spectrum::{self, t95};
use super::trace::Trace;
use crate::error::{Error, Result};
use serde::Serialize;

/// Options of the energy-trace analyser.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyOptions {
    /// Excitation frequency, Hz: blocks become whole periods (recommended).
    pub frequency_hz: Option<f64>,
    /// Number of blocks (default 20).
    pub blocks: usize,
    /// Relative tolerance on block slopes for steady state (default 0.05).
    pub tolerance: f64,
    /// Force the end of the transient (s) instead of detecting it.
    pub transient_end_s: Option<f64>,
}

impl Default for EnergyOptions {
    fn default() -> Self {
        Self {
            frequency_hz: None,
            blocks: 20,
            tolerance: 0.05,
            transient_end_s: None,
        }
    }
}

/// Power of one energy column.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyColumn {
    /// Column name.
    pub name: String,
    /// Steady dissipated power (slope), W.
    pub power_w: f64,
    /// 95 % uncertainty, W.
    #[serde(rename = "power_w_uncertainty")]
    pub power_uncertainty_w: f64,
}

/// Result of the energy-trace analyser.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyResult {
    /// Detected (or given) end of the transient, s from the first sample.
    pub transient_end_s: f64,
    /// Fit window start, s.
    pub fit_start_s: f64,
    /// Fit window end, s.
    pub fit_end_s: f64,
    /// Steady blocks used for the uncertainty.
    pub blocks_used: usize,
    /// The total.
    pub total: EnergyColumn,
    /// Per mechanism, in input order.
    pub columns: Vec<EnergyColumn>,
    /// Warnings.
    pub notes: Vec<String>,
}

fn ls_slope(e: &[f64], fs: f64) -> f64 {
    let n = e.len() as f64;
    let tm = (n - 1.0) / 2.0;
    let em = e.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in e.iter().enumerate() {
        let t = i as f64 - tm;
        sxy += t * (v - em);
        sxx += t * t;
    }
    sxy / sxx * fs
}

/// Analyse cumulative-energy columns sampled at `fs_hz`: `columns` are (name, data) pairs,
/// `total` the total energy (None: the sum of the columns).
pub fn analyse(
    fs_hz: f64,
    columns: &[(&str, &[f64])],
    total: Option<&[f64]>,
    opts: &EnergyOptions,
) -> Result<EnergyResult> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::Invalid(format!(
            "sample rate {fs_hz} Hz is not positive"
        )));
    }
    if columns.is_empty() && total.is_none() {
        return Err(Error::Invalid("no energy column to analyse".into()));
    }
    if let Some(f) = opts.frequency_hz {
        if !(f.is_finite() && f > 0.0 && f < fs_hz / 2.0) {
            return Err(Error::Invalid(format!(
                "frequency {f} Hz must be positive, finite and below fs/2 = {} Hz",
                fs_hz / 2.0
            )));
        }
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
        return Err(Error::Invalid(format!(
            "tolerance {} must be positive and finite",
            opts.tolerance
        )));
    }
    if let Some(te) = opts.transient_end_s {
        if !(te.is_finite() && te >= 0.0) {
            return Err(Error::Invalid(format!(
                "transient end {te} s must be finite and ≥ 0"
            )));
        }
    }
    let n = total
        .map(|t| t.len())
        .or_else(|| columns.first().map(|c| c.1.len()))
        .unwrap_or(0);
    for (name, c) in columns {
        if c.len() != n {
            return Err(Error::Invalid(format!(
                "column {name} has {} samples, expected {n}",
                c.len()
            )));
        }
        if let Some(i) = c.iter().position(|v| !v.is_finite()) {
            return Err(Error::Invalid(format!(
                "column {name} sample {i} is not finite"
            )));
        }
        if let Some(i) = c
            .iter()
            .position(|v| v.abs() > super::hysteresis::MAX_MAGNITUDE)
        {
            return Err(Error::Invalid(format!(
                "column {name} sample {i} is {:e}, beyond ±{:e}: its slope would overflow",
                c[i],
                super::hysteresis::MAX_MAGNITUDE
            )));
        }
    }
    let tot: Vec<f64> = match total {
        Some(t) => t.to_vec(),
        None => (0..n)
            .map(|i| columns.iter().map(|c| c.1[i]).sum())
            .collect(),
    };
    if let Some(i) = tot.iter().position(|v| !v.is_finite()) {
        return Err(Error::Invalid(format!(
            "total energy sample {i} is not finite"
        )));
    }
    let nb = opts.blocks.max(4);
    // Block boundaries (sample indices).
    let (bounds, whole): (Vec<usize>, bool) = match opts.frequency_hz {
        Some(f) if f > 0.0 && f.is_finite() => {
            let spc = fs_hz / f;
            let periods = ((n - 1) as f64 / spc).floor() as usize;
            if periods >= nb {
                let per = periods / nb;
                (
                    (0..=nb)
                        .map(|b| ((b * per) as f64 * spc).round() as usize)
                        .collect(),
                    true,
                )
            } else if periods >= 4 {
                (
                    (0..=periods)
                        .map(|b| (b as f64 * spc).round() as usize)
                        .collect(),
                    true,
                )
            } else {
                ((0..=nb).map(|b| b * (n - 1) / nb).collect(), false)
            }
        }
        _ => ((0..=nb).map(|b| b * (n - 1) / nb).collect(), false),
    };
    if n < 2 * nb || bounds.windows(2).any(|w| w[1] <= w[0] + 1) {
        return Err(Error::Invalid(format!(
            "too few samples ({n}) for {nb} blocks"
        )));
    }
    let block_slope = |e: &[f64], a: usize, b: usize| -> f64 {
        if whole {
            (e[b] - e[a]) * fs_hz / (b - a) as f64
        } else {
            ls_slope(&e[a..=b], fs_hz)
        }
    };
    let slopes: Vec<f64> = bounds
        .windows(2)
        .map(|w| block_slope(&tot, w[0], w[1]))
        .collect();
    let m = slopes.len();
    let mut notes = Vec::new();
    let first_steady = match opts.transient_end_s {
        Some(te) => {
            let idx = (te * fs_hz).round() as usize;
            bounds
                .iter()
                .position(|&b| b >= idx)
                .unwrap_or(m)
                .min(m - 2)
        }
        None => {
            let mut tail: Vec<f64> = slopes[m / 2..].to_vec();
            tail.sort_by(f64::total_cmp);
            let med = tail[tail.len() / 2];
            let mut dev: Vec<f64> = tail.iter().map(|s| (s - med).abs()).collect();
            dev.sort_by(f64::total_cmp);
            let mad = dev[dev.len() / 2];
            let tol = (opts.tolerance * med.abs()).max(3.0 * 1.4826 * mad);
            let mut j = m;
            while j > 0 && (slopes[j - 1] - med).abs() <= tol {
                j -= 1;
            }
            if j > m / 2 {
                notes.push(
                    "steady state is short: the transient seems to last past half the record"
                        .into(),
                );
            }
            j.min(m - 2)
        }
    };
    let a = bounds[first_steady];
    let b = bounds[m];
    let fit = |e: &[f64]| -> (f64, f64) {
        let p = if whole {
            (e[b] - e[a]) * fs_hz / (b - a) as f64
        } else {
            ls_slope(&e[a..=b], fs_hz)
        };
        let s: Vec<f64> = bounds[first_steady..]
            .windows(2)
            .map(|w| block_slope(e, w[0], w[1]))
            .collect();
        let (_, sd) = spectrum::mean_std(&s);
        (p, t95(s.len() - 1) * sd / (s.len() as f64).sqrt())
    };
    let (pt, ut) = fit(&tot);
    if pt < 0.0 {
        return Err(Error::Invalid(format!(
            "the cumulative dissipated energy decreases over the steady part (slope {pt:e} W): a dissipated energy cannot decrease — is the column a stored energy, or its sign reversed?"
        )));
    }
    let cols = columns
        .iter()
        .map(|(name, c)| {
            let (p, u) = fit(c);
            EnergyColumn {
                name: name.to_string(),
                power_w: p,
                power_uncertainty_w: u,
            }
        })
        .collect();
    Ok(EnergyResult {
        transient_end_s: a as f64 / fs_hz,
        fit_start_s: a as f64 / fs_hz,
        fit_end_s: b as f64 / fs_hz,
        blocks_used: m - first_steady,
        total: EnergyColumn {
            name: "total".into(),
            power_w: pt,
            power_uncertainty_w: ut,
        },
        columns: cols,
        notes,
    })
}

/// Mean rate of a cumulative energy over the samples `i0..=i1` (sample rate `fs_hz`): the
/// average power over exactly that window, (E\[i1\] − E\[i0\]) / ((i1 − i0)/f_s), W. Over whole
/// cycles of a periodic drive this is the mean power the power-flow analyser measures on the
/// same samples (the slope of [`analyse`] is the least-squares rate after the transient).
/// Indices beyond the record are clamped; an empty window gives the rate over one sample.
pub fn mean_rate_w(fs_hz: f64, cumulative_j: &[f64], i0: usize, i1: usize) -> f64 {
    let last = cumulative_j.len().saturating_sub(1);
    let i1 = i1.min(last);
    let i0 = i0.min(i1);
    (cumulative_j[i1] - cumulative_j[i0]) / ((i1 - i0).max(1) as f64 / fs_hz)
}

/// Analyse a trace by the column convention in the module doc.
pub fn analyse_trace(t: &Trace, opts: &EnergyOptions) -> Result<EnergyResult> {
    let is_mech =
        |n: &str| n.starts_with("dissipated_") && n.ends_with("_j") && n != "dissipated_total_j";
    let mut cols: Vec<(&str, &[f64])> = t
        .channels
        .iter()
        .filter(|c| is_mech(&c.name))
        .map(|c| (c.name.as_str(), c.data.as_slice()))
        .collect();
    let total = t.channel("dissipated_total_j");
    if cols.is_empty() && total.is_none() {
        cols = t
            .channels
            .iter()
            .filter(|c| c.name.ends_with("_j"))
            .map(|c| (c.name.as_str(), c.data.as_slice()))
            .collect();
    }
    if cols.is_empty() && total.is_none() {
        let have: Vec<&str> = t.channels.iter().map(|c| c.name.as_str()).collect();
        return Err(Error::Invalid(format!(
            "no energy column (dissipated_<mechanism>_j or *_j); the trace has: {}",
            have.join(", ")
        )));
    }
    analyse(
        t.checked_sample_rate(std::path::Path::new("<trace>"))?,
        &cols,
        total,
        opts,
    )
}
