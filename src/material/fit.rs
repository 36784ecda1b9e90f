//! Prony-series fitting to a master curve (thesis section 3.4, eq 3-19..3-22).
//!
//! Relaxation times τ_i are log-spaced over the reduced-frequency range of the data
//! (τ from 1/ω_max to 1/ω_min by default); the unknown moduli E_∞ and E_i are found by
//! non-negative least squares ([`nnls`](crate::material::nnls)) with E' and E'' fitted
//! together. Rows are scaled so that each residual is, to first order, the error in log10 E'
//! divided by `storage_tolerance_log10`, and the error in tan δ divided by
//! `tan_delta_tolerance`; `reweight_iterations` fixed-point passes then re-linearise about the
//! current model (log E'_m ≈ log E'_c + (E'_m − E'_c)/E'_c, and
//! tan δ_m − tan δ_d = (E''_m − tan δ_d E'_m)/E'_m with E'_m frozen), which converges towards
//! the least-squares fit in log10 E' and tan δ themselves — the two measures reported.
//!
//! - [`fit_prony`]: any number of terms (refused if more terms than data points).
//! - [`fit_prony_auto`]: the fewest terms meeting both error targets.
//! - [`best_e0`]: the best instantaneous modulus for a series given only as (g_i, τ_i) —
//!   the thesis's Table 3.1 and Appendix C — against a master curve; the tan δ error of such
//!   a series does not depend on E_0, and the best E_0 in log10 E' is the geometric-mean
//!   ratio of data to model.

use crate::error::{Error, Result};
use crate::material::master::MasterCurve;
use crate::material::nnls::nnls;
use crate::material::prony::{PronySeries, PronyTerm};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::{LN_10, PI};

/// Complex-modulus data to fit: angular frequency, storage and loss modulus.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitData {
    /// Angular (reduced) frequencies, rad/s.
    pub omega: Vec<f64>,
    /// Storage modulus E' (Pa).
    pub storage: Vec<f64>,
    /// Loss modulus E'' (Pa).
    pub loss: Vec<f64>,
}

impl FitData {
    /// Validated data (equal lengths, ω > 0, E' > 0, E'' ≥ 0, all finite, ≥ 1 point).
    pub fn new(omega: Vec<f64>, storage: Vec<f64>, loss: Vec<f64>) -> Result<Self> {
        if omega.len() != storage.len() || omega.len() != loss.len() || omega.is_empty() {
            return Err(Error::Invalid(
                "fit data: ω, E' and E'' must be non-empty and of equal length".into(),
            ));
        }
        for k in 0..omega.len() {
            let ok = omega[k].is_finite()
                && omega[k] > 0.0
                && storage[k].is_finite()
                && storage[k] > 0.0
                && loss[k].is_finite()
                && loss[k] >= 0.0;
            if !ok {
                return Err(Error::Invalid(format!(
                    "fit data point {k}: need ω > 0, E' > 0, E'' ≥ 0 (got {}, {}, {})",
                    omega[k], storage[k], loss[k]
                )));
            }
        }
        Ok(Self {
            omega,
            storage,
            loss,
        })
    }

    /// The included points of a master curve (reduced frequency → ω, E'' = E' tan δ).
    pub fn from_master(curve: &MasterCurve) -> Result<Self> {
        let mut o = (Vec::new(), Vec::new(), Vec::new());
        for p in curve.included() {
            o.0.push(2.0 * PI * p.reduced_frequency_hz);
            o.1.push(p.storage_modulus_pa);
            o.2.push(p.storage_modulus_pa * p.tan_delta);
        }
        Self::new(o.0, o.1, o.2)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// True if there are no points.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// (ω_min, ω_max).
    pub fn omega_range(&self) -> (f64, f64) {
        self.omega
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, &w| {
                (r.0.min(w), r.1.max(w))
            })
    }
}

/// Options of [`fit_prony`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PronyFitOptions {
    /// Number of Prony terms N.
    pub terms: usize,
    /// (τ_min, τ_max) in seconds; default (1/ω_max, 1/ω_min) of the data.
    pub tau_range_s: Option<(f64, f64)>,
    /// Error scale of log10 E' (decades) used to weight the E' rows.
    pub storage_tolerance_log10: f64,
    /// Error scale of tan δ used to weight the E'' rows.
    pub tan_delta_tolerance: f64,
    /// Fixed-point re-linearisation passes after the first NNLS solve.
    pub reweight_iterations: usize,
}

impl Default for PronyFitOptions {
    fn default() -> Self {
        Self {
            terms: 20,
            tau_range_s: None,
            storage_tolerance_log10: 0.04,
            tan_delta_tolerance: 0.07,
            reweight_iterations: 4,
        }
    }
}

/// Fit errors of a series against data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitErrors {
    /// RMS of log10(E'_model / E'_data) (decades).
    pub rms_log10_storage: f64,
    /// Largest |log10(E'_model / E'_data)|.
    pub max_log10_storage: f64,
    /// RMS of tan δ_model − tan δ_data.
    pub rms_tan_delta: f64,
    /// Largest |tan δ_model − tan δ_data|.
    pub max_tan_delta: f64,
    /// Mean of log10(E'_model / E'_data): the bias (decades).
    pub mean_log10_storage: f64,
    /// Points compared.
    pub points: usize,
}

/// Errors of `series` on `data`.
pub fn evaluate(series: &PronySeries, data: &FitData) -> FitErrors {
    let (mut s2, mut smax, mut t2, mut tmax, mut sm) = (0.0, 0.0f64, 0.0, 0.0f64, 0.0);
    for k in 0..data.len() {
        let (s, l) = series.storage_loss(data.omega[k]);
        let ds = if s > 0.0 {
            (s / data.storage[k]).log10()
        } else {
            f64::INFINITY
        };
        let dt = if s > 0.0 { l / s } else { 0.0 } - data.loss[k] / data.storage[k];
        s2 += ds * ds;
        sm += ds;
        t2 += dt * dt;
        smax = smax.max(ds.abs());
        tmax = tmax.max(dt.abs());
    }
    let n = data.len() as f64;
    FitErrors {
        rms_log10_storage: (s2 / n).sqrt(),
        max_log10_storage: smax,
        rms_tan_delta: (t2 / n).sqrt(),
        max_tan_delta: tmax,
        mean_log10_storage: sm / n,
        points: data.len(),
    }
}

/// A fitted Prony series and its errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PronyFit {
    /// The series.
    pub series: PronySeries,
    /// Errors against the fitted data.
    pub errors: FitErrors,
    /// Terms asked for (the τ grid size).
    pub terms: usize,
    /// Terms with a non-zero weight.
    pub active_terms: usize,
    /// The τ grid (s).
    pub tau_grid_s: Vec<f64>,
}

/// Log-spaced τ grid of `n` values from `lo` to `hi` (geometric mean if n = 1).
pub fn tau_grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
    if n == 1 {
        return vec![(lo * hi).sqrt()];
    }
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}

/// Fit an N-term Prony series (plus E_∞) to `data` (see the module docs).
pub fn fit_prony(data: &FitData, opts: &PronyFitOptions) -> Result<PronyFit> {
    let n = opts.terms;
    if n == 0 {
        return Err(Error::Invalid("a Prony fit needs at least one term".into()));
    }
    if n > data.len() {
        return Err(Error::Invalid(format!(
            "refused: {n} Prony terms asked for but only {} data points to fit",
            data.len()
        )));
    }
    if !(opts.storage_tolerance_log10 > 0.0 && opts.tan_delta_tolerance > 0.0) {
        return Err(Error::Invalid("fit tolerances must be positive".into()));
    }
    let (wmin, wmax) = data.omega_range();
    let (tlo, thi) = opts.tau_range_s.unwrap_or((1.0 / wmax, 1.0 / wmin));
    if !(tlo.is_finite() && thi.is_finite() && tlo > 0.0 && thi >= tlo) {
        return Err(Error::Invalid(format!("bad τ range ({tlo}, {thi}) s")));
    }
    let taus = tau_grid(n, tlo, thi);
    let m = data.len();
    // Basis: column 0 = E_∞ (E' = 1, E'' = 0); column i = arm i.
    let mut bs = DMatrix::<f64>::zeros(m, n + 1);
    let mut bl = DMatrix::<f64>::zeros(m, n + 1);
    for k in 0..m {
        bs[(k, 0)] = 1.0;
        for (i, &tau) in taus.iter().enumerate() {
            let wt = data.omega[k] * tau;
            let d = 1.0 + wt * wt;
            bs[(k, i + 1)] = wt * wt / d;
            bl[(k, i + 1)] = wt / d;
        }
    }
    let ts = opts.storage_tolerance_log10 * LN_10;
    let tt = opts.tan_delta_tolerance;
    let mut a = DMatrix::<f64>::zeros(2 * m, n + 1);
    let mut b = DVector::<f64>::zeros(2 * m);
    // Pass 0: scale by the data.
    let mut cur: Vec<f64> = data.storage.clone();
    let mut x = DVector::<f64>::zeros(n + 1);
    for pass in 0..=opts.reweight_iterations {
        for k in 0..m {
            let ec = cur[k];
            let tan_d = data.loss[k] / data.storage[k];
            let ws = 1.0 / (ec * ts);
            let wl = 1.0 / (ec * tt);
            for j in 0..=n {
                a[(k, j)] = bs[(k, j)] * ws;
                a[(m + k, j)] = if pass == 0 {
                    bl[(k, j)] / (data.storage[k] * tt)
                } else {
                    (bl[(k, j)] - tan_d * bs[(k, j)]) * wl
                };
            }
            b[k] = if pass == 0 {
                data.storage[k] * ws
            } else {
                (1.0 + (data.storage[k] / ec).ln()) / ts
            };
            b[m + k] = if pass == 0 {
                data.loss[k] / (data.storage[k] * tt)
            } else {
                0.0
            };
        }
        let sol = nnls(&a, &b)?;
        let e_model = &bs * &sol.x;
        if e_model.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            if pass == 0 {
                return Err(Error::Invalid(
                    "Prony fit failed: the model storage modulus vanished at a data point".into(),
                ));
            }
            break;
        }
        x = sol.x;
        cur = e_model.iter().copied().collect();
    }
    let arms: Vec<(f64, f64)> = taus
        .iter()
        .enumerate()
        .map(|(i, &t)| (x[i + 1], t))
        .collect();
    let series = PronySeries::from_moduli(x[0], &arms)?;
    let active_terms = arms.iter().filter(|a| a.0 > 0.0).count();
    Ok(PronyFit {
        errors: evaluate(&series, data),
        series,
        terms: n,
        active_terms,
        tau_grid_s: taus,
    })
}

/// Result of [`fit_prony_auto`]: the chosen fit and the error of every N tried.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AutoFit {
    /// The fit with the fewest terms meeting both targets (or the best-scoring if none did).
    pub fit: PronyFit,
    /// Whether the targets were met.
    pub met: bool,
    /// (N, RMS log10 E', RMS tan δ, fit run time in s) for each N tried — the
    /// error-against-run-time record of the number of Prony terms.
    pub tried: Vec<(usize, f64, f64, f64)>,
}

/// The fewest terms (from 1 up to `max_terms`) whose fit meets both RMS targets
/// (`target_log10_storage` decades, `target_tan_delta`). If none does, the N with the
/// smallest max(err/target) is returned with `met = false`.
pub fn fit_prony_auto(
    data: &FitData,
    base: &PronyFitOptions,
    target_log10_storage: f64,
    target_tan_delta: f64,
    max_terms: usize,
) -> Result<AutoFit> {
    let max_terms = max_terms.min(data.len());
    if max_terms == 0 {
        return Err(Error::Invalid("no terms allowed".into()));
    }
    let mut tried = Vec::new();
    let mut best: Option<(f64, PronyFit)> = None;
    let mut bar = crate::progress::Progress::new("fitting", max_terms as u64, "term counts");
    for n in 1..=max_terms {
        bar.set(n as u64 - 1);
        let clock = std::time::Instant::now();
        let fit = fit_prony(
            data,
            &PronyFitOptions {
                terms: n,
                ..base.clone()
            },
        )?;
        let e = fit.errors;
        tried.push((
            n,
            e.rms_log10_storage,
            e.rms_tan_delta,
            clock.elapsed().as_secs_f64(),
        ));
        let score =
            (e.rms_log10_storage / target_log10_storage).max(e.rms_tan_delta / target_tan_delta);
        if score <= 1.0 {
            return Ok(AutoFit {
                fit,
                met: true,
                tried,
            });
        }
        if best.as_ref().is_none_or(|b| score < b.0) {
            best = Some((score, fit));
        }
    }
    let fit = best
        .map(|b| b.1)
        .ok_or_else(|| Error::Invalid("no fit".into()))?;
    Ok(AutoFit {
        fit,
        met: false,
        tried,
    })
}

/// A series given only as relative pairs, with its best E_0 against `data`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeriesCheck {
    /// The series with the best E_0.
    pub series: PronySeries,
    /// Its errors.
    pub errors: FitErrors,
}

/// Best E_0 (minimum RMS log10 E') for relative pairs `terms` against `data`.
pub fn best_e0(terms: &[PronyTerm], data: &FitData) -> Result<SeriesCheck> {
    let unit = PronySeries::new(1.0, terms.to_vec())?;
    let e = evaluate(&unit, data);
    if !e.mean_log10_storage.is_finite() {
        return Err(Error::Invalid(
            "series has zero storage modulus at a data point (Σg = 1 and ω → 0?)".into(),
        ));
    }
    let series = unit.with_e0(10f64.powf(-e.mean_log10_storage))?;
    Ok(SeriesCheck {
        errors: evaluate(&series, data),
        series,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_more_terms_than_points() {
        let d = FitData::new(vec![1.0, 10.0], vec![1e6, 2e6], vec![1e5, 2e5]).unwrap();
        let e = fit_prony(
            &d,
            &PronyFitOptions {
                terms: 3,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("refused"), "{e}");
    }

    #[test]
    fn best_e0_recovers_scale() {
        let s = PronySeries::from_moduli(1e6, &[(1e7, 1e-3), (1e8, 1e-5)]).unwrap();
        let w: Vec<f64> = (0..30).map(|k| 10f64.powf(k as f64 * 0.25)).collect();
        let st: Vec<f64> = w.iter().map(|&x| s.storage_modulus(x)).collect();
        let lo: Vec<f64> = w.iter().map(|&x| s.loss_modulus(x)).collect();
        let d = FitData::new(w, st, lo).unwrap();
        let c = best_e0(&s.terms, &d).unwrap();
        assert!((c.series.e0() - s.e0()).abs() < 1e-9 * s.e0());
        assert!(c.errors.rms_log10_storage < 1e-12 && c.errors.rms_tan_delta < 1e-12);
    }
}
