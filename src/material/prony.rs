//! The generalised Maxwell model as a Prony series (thesis section 3.2.2 and 3.4,
//! eq 3-13..3-15, 3-19..3-22).
//!
//! # Normalisation of the weights g_i
//! A [`PronySeries`] stores the **instantaneous (glassy) modulus** E_0 = E(t = 0) and
//! dimensionless weights g_i with relaxation times τ_i (seconds), exactly as eq 3-19..3-22:
//!
//! - E_i = g_i · E_0 (the modulus of the i-th Maxwell arm),
//! - E_∞ = E_0 (1 − Σ g_i) (equilibrium / long-term modulus, eq 3-22),
//! - E*(ω) = E_∞ + Σ E_i · jωτ_i / (1 + jωτ_i) (eq 3-14),
//! - E(t) = E_∞ + Σ E_i e^{−t/τ_i} (eq 3-15).
//!
//! Hence Σ g_i ≤ 1 is required. This is the convention of the thesis's own series: the
//! weights of Table 3.1 (20 °C) sum to 0.999325 and those of Appendix C (15 °C) to 0.999584,
//! i.e. E_∞/E_0 = 6.75e-4 and 4.16e-4 — consistent with a rubbery plateau of a few MPa under
//! a glassy modulus of a few GPa. The thesis prints no E_0; `material::import::read_relative_terms` reads the
//! (g_i, τ_i) pairs and [`PronySeries::new`] attaches an E_0 (e.g. the best one against a
//! master curve, found by `material::fit`).
//!
//! The thesis writes the equations for a shear modulus G; DMTA in tension–compression gives a
//! Young's modulus E. The algebra is identical; this type is agnostic and calls it E.

use crate::error::{Error, Result};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// One Prony pair: relative weight g_i (−) and relaxation time τ_i (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PronyTerm {
    /// Relative weight g_i = E_i / E_0 (dimensionless, ≥ 0).
    pub g: f64,
    /// Relaxation time τ_i in seconds (> 0).
    pub tau_s: f64,
}

/// A generalised Maxwell model: E_0 (Pa) and relative Prony pairs (g_i, τ_i).
/// See the module documentation for the normalisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PronySeries {
    /// Instantaneous modulus E_0 = E(t = 0) in Pa (eq 3-21).
    pub e0_pa: f64,
    /// The Prony pairs.
    pub terms: Vec<PronyTerm>,
}

/// Tolerance on Σ g_i − 1 accepted as rounding in printed tables.
pub(crate) const SUM_TOL: f64 = 1e-9;

impl PronySeries {
    /// A series from the instantaneous modulus E_0 and relative pairs (g_i, τ_i).
    /// Errors if E_0 is not positive and finite, any g_i < 0, any τ_i ≤ 0, or Σ g_i > 1.
    pub fn new(e0_pa: f64, terms: Vec<PronyTerm>) -> Result<Self> {
        if !(e0_pa.is_finite() && e0_pa > 0.0) {
            return Err(Error::Invalid(format!(
                "Prony series: E_0 must be positive and finite, got {e0_pa}"
            )));
        }
        let mut sum = 0.0;
        for (i, t) in terms.iter().enumerate() {
            if !(t.g.is_finite() && t.g >= 0.0) {
                return Err(Error::Invalid(format!(
                    "Prony term {}: weight g must be finite and ≥ 0, got {}",
                    i + 1,
                    t.g
                )));
            }
            if !(t.tau_s.is_finite() && t.tau_s > 0.0) {
                return Err(Error::Invalid(format!(
                    "Prony term {}: relaxation time must be finite and > 0 s, got {}",
                    i + 1,
                    t.tau_s
                )));
            }
            sum += t.g;
        }
        if sum > 1.0 + SUM_TOL {
            return Err(Error::Invalid(format!(
                "Prony series: the weights g_i must sum to ≤ 1 (eq 3-22), got {sum}"
            )));
        }
        Ok(Self { e0_pa, terms })
    }

    /// A series from absolute moduli: equilibrium modulus E_∞ ≥ 0 and arms (E_i ≥ 0, τ_i).
    /// E_0 = E_∞ + Σ E_i (eq 3-21), g_i = E_i / E_0.
    pub fn from_moduli(e_inf_pa: f64, arms: &[(f64, f64)]) -> Result<Self> {
        if !(e_inf_pa.is_finite() && e_inf_pa >= 0.0) {
            return Err(Error::Invalid(format!(
                "Prony series: E_inf must be finite and ≥ 0, got {e_inf_pa}"
            )));
        }
        let e0 = e_inf_pa + arms.iter().map(|a| a.0).sum::<f64>();
        if !(e0.is_finite() && e0 > 0.0) {
            return Err(Error::Invalid(format!(
                "Prony series: E_0 = E_inf + ΣE_i must be positive, got {e0}"
            )));
        }
        let terms = arms
            .iter()
            .map(|&(e, tau_s)| PronyTerm { g: e / e0, tau_s })
            .collect();
        Self::new(e0, terms)
    }

    /// The same relative pairs with another instantaneous modulus.
    pub fn with_e0(&self, e0_pa: f64) -> Result<Self> {
        Self::new(e0_pa, self.terms.clone())
    }

    /// Number of Prony terms N.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True if the series has no Maxwell arms (a purely elastic solid E_∞ = E_0).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Instantaneous modulus E_0 (Pa), eq 3-21.
    pub fn e0(&self) -> f64 {
        self.e0_pa
    }

    /// Σ g_i.
    pub fn weight_sum(&self) -> f64 {
        self.terms.iter().map(|t| t.g).sum()
    }

    /// Equilibrium (long-term) modulus E_∞ = E_0 (1 − Σ g_i) in Pa (eq 3-22), never negative.
    pub fn e_inf(&self) -> f64 {
        (self.e0_pa * (1.0 - self.weight_sum())).max(0.0)
    }

    /// Absolute arm moduli and times (E_i = g_i E_0 in Pa, τ_i in s).
    pub fn arms(&self) -> Vec<(f64, f64)> {
        self.terms
            .iter()
            .map(|t| (t.g * self.e0_pa, t.tau_s))
            .collect()
    }

    /// Complex modulus E*(ω) = E_∞ + Σ E_i jωτ_i/(1 + jωτ_i) (eq 3-14), ω in rad/s.
    pub fn complex_modulus(&self, omega: f64) -> Complex<f64> {
        let (re, im) = self.storage_loss(omega);
        Complex::new(re, im)
    }

    /// Storage and loss modulus (E', E'') in Pa at ω rad/s (eq 3-19).
    pub fn storage_loss(&self, omega: f64) -> (f64, f64) {
        let mut re = self.e_inf();
        let mut im = 0.0;
        for t in &self.terms {
            let wt = omega * t.tau_s;
            let d = 1.0 + wt * wt;
            let e = t.g * self.e0_pa;
            re += e * wt * wt / d;
            im += e * wt / d;
        }
        (re, im)
    }

    /// Storage modulus E'(ω) in Pa (eq 3-19, real part).
    pub fn storage_modulus(&self, omega: f64) -> f64 {
        self.storage_loss(omega).0
    }

    /// Loss modulus E''(ω) in Pa (eq 3-19, imaginary part).
    pub fn loss_modulus(&self, omega: f64) -> f64 {
        self.storage_loss(omega).1
    }

    /// Loss factor η = tan δ = E''/E' (eq 3-6); 0 where E' = 0.
    pub fn loss_factor(&self, omega: f64) -> f64 {
        let (re, im) = self.storage_loss(omega);
        if re > 0.0 {
            im / re
        } else {
            0.0
        }
    }

    /// Relaxation modulus E(t) = E_∞ + Σ E_i e^{−t/τ_i} in Pa (eq 3-15), t ≥ 0 in seconds.
    pub fn relaxation_modulus(&self, t_s: f64) -> f64 {
        self.e_inf()
            + self
                .terms
                .iter()
                .map(|p| p.g * self.e0_pa * (-t_s / p.tau_s).exp())
                .sum::<f64>()
    }

    /// The series at another temperature by time–temperature superposition: relaxation
    /// times multiplied by a_T = 10^`log10_shift` (eq 3-17: a process at reduced frequency
    /// f_r = a_T f), moduli multiplied by `modulus_factor` (T/T_ref for eq 3-16, else 1).
    pub fn shifted(&self, log10_shift: f64, modulus_factor: f64) -> Result<Self> {
        let a = 10f64.powf(log10_shift);
        Self::new(
            self.e0_pa * modulus_factor,
            self.terms
                .iter()
                .map(|t| PronyTerm {
                    g: t.g,
                    tau_s: t.tau_s * a,
                })
                .collect(),
        )
    }
}

/// The contact modulus of viscoelastic bodies in series, as one Prony series.
///
/// Hertz's contact of two materials takes 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂ (eq 5-5). By
/// the correspondence principle the same sum holds for the operational moduli
/// Q(s) = s·Ē(s) = E_∞ + Σ E_i sτ_i/(1 + sτ_i) (eq 3-14 at s = jω): the bodies' complex
/// compliances add, 1/Q*(s) = Σ_k a_k/Q_k(s), with `parts` = [(series_k, a_k)] (a_k = 1 − ν_k²
/// for Hertz, any a_k > 0). `Q*` is again a generalised Maxwell model, exactly, with as many
/// arms as the parts have together (fewer where relaxation times coincide):
///
/// 1. Each part's retardation rates r (zeros of Q_k on the negative real axis, s = −r) lie
///    one between each pair of its relaxation rates 1/τ_i and one below the slowest; Q_k
///    is monotone there, so each is found by bisection. Its compliance is then
///    1/Q_k = J_g + Σ J_j r_j/(r_j − u) in u = −s, J_g = 1/E_0, J_j = 1/(r_j (−dQ_k/du)(r_j)).
/// 2. The summed compliance C(u) = Σ a_k/Q_k(u) rises monotonically between its poles r;
///    its zeros β (one between each pair of poles and one above the fastest) are the
///    relaxation rates of Q* = 1/C, again by bisection, and the arm moduli are the residues
///    E_m = 1/(β_m C'(β_m)) > 0.
/// 3. E*_∞ = 1/Σ a_k/E_∞,k and E*_0 = 1/Σ a_k/E_0,k; the arms must sum to E*_0 − E*_∞
///    (checked to 1e-6, a numerical failure otherwise).
///
/// Needs E_∞ > 0 for every part (a fluid part's compliance grows without bound).
pub fn in_series(parts: &[(&PronySeries, f64)]) -> Result<PronySeries> {
    if parts.is_empty() {
        return Err(Error::Invalid("Prony series in series: no parts".into()));
    }
    // (a·J_j, r_j) of every part, and Σ a/E_0, Σ a/E_∞.
    let mut poles: Vec<(f64, f64)> = Vec::new();
    let (mut j_glassy, mut j_relaxed) = (0.0, 0.0);
    for (k, &(series, a)) in parts.iter().enumerate() {
        if !(a.is_finite() && a > 0.0) {
            return Err(Error::Invalid(format!(
                "Prony series in series: part {} has factor {a}, need a finite a > 0",
                k + 1
            )));
        }
        let e_inf = series.e_inf();
        if e_inf <= 0.0 {
            return Err(Error::Invalid(format!(
                "Prony series in series: part {} has E_∞ = 0 (Σ g_i = 1): its compliance grows \
                 without bound and the sum is no Prony series",
                k + 1
            )));
        }
        j_glassy += a / series.e0();
        j_relaxed += a / e_inf;
        // Relaxation rates b = 1/τ with their moduli, merged where equal.
        let arms = merged(series.arms().iter().map(|&(e, tau)| (e, 1.0 / tau)));
        let q = |u: f64| e_inf - arms.iter().map(|&(e, b)| e * u / (b - u)).sum::<f64>();
        let dq = |u: f64| {
            arms.iter()
                .map(|&(e, b)| e * b / ((b - u) * (b - u)))
                .sum::<f64>()
        };
        let mut lo = arms.first().map_or(0.0, |a| a.1 * 1e-30);
        for &(_, hi) in &arms {
            let r = root_increasing(|u| -q(u), lo, hi);
            poles.push((a / (r * dq(r)), r));
            lo = hi;
        }
    }
    poles.sort_by(|x, y| x.1.total_cmp(&y.1));
    let poles = merged(poles.into_iter());
    let c = |u: f64| j_glassy + poles.iter().map(|&(j, r)| j * r / (r - u)).sum::<f64>();
    let dc = |u: f64| {
        poles
            .iter()
            .map(|&(j, r)| j * r / ((r - u) * (r - u)))
            .sum::<f64>()
    };
    let mut arms = Vec::with_capacity(poles.len());
    for i in 0..poles.len() {
        let lo = poles[i].1;
        let hi = match poles.get(i + 1) {
            Some(p) => p.1,
            None => {
                let mut hi = 2.0 * lo;
                while c(hi) <= 0.0 && hi.is_finite() {
                    hi *= 2.0;
                }
                hi
            }
        };
        let beta = root_increasing(c, lo, hi);
        arms.push((1.0 / (beta * dc(beta)), 1.0 / beta));
    }
    let (e0, e_inf) = (1.0 / j_glassy, 1.0 / j_relaxed);
    let sum: f64 = arms.iter().map(|a| a.0).sum();
    let misfit = ((e_inf + sum) - e0).abs();
    if misfit.is_nan() || misfit > 1e-6 * e0 {
        return Err(Error::Invalid(format!(
            "Prony series in series: the arms sum to {:.6e} Pa against E_0 − E_∞ = {:.6e} Pa \
             (numerical failure of the root search)",
            sum,
            e0 - e_inf
        )));
    }
    PronySeries::from_moduli(e_inf, &arms)
}

/// (weight, rate) pairs with positive weight, sorted by rate, those whose rates agree to
/// 1e-12 merged (weights summed).
fn merged(pairs: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = pairs.filter(|p| p.0 > 0.0).collect();
    v.sort_by(|x, y| x.1.total_cmp(&y.1));
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for (w, r) in v {
        match out.last_mut() {
            Some(last) if (r - last.1).abs() <= 1e-12 * r => last.0 += w,
            _ => out.push((w, r)),
        }
    }
    out
}

/// The root of `f`, increasing on (lo, hi) with f < 0 near lo and f > 0 near hi (either end
/// may be a pole), by bisection at the geometric mean until the bracket cannot shrink.
fn root_increasing(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..400 {
        let mid = (lo * hi).sqrt();
        if !(mid > lo && mid < hi) {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_arm() -> PronySeries {
        // E_inf = 1 MPa, one arm E_1 = 9 MPa, τ = 1 ms: E_0 = 10 MPa, g = 0.9.
        PronySeries::from_moduli(1e6, &[(9e6, 1e-3)]).unwrap()
    }

    #[test]
    fn single_arm_matches_standard_linear_solid() {
        // Analytic standard linear solid: at ωτ = 1, E' = E_inf + E_1/2, E'' = E_1/2 (eq 3-19).
        let p = one_arm();
        assert!((p.e0() - 1e7).abs() < 1e-6);
        assert!((p.e_inf() - 1e6).abs() < 1e-6);
        let (s, l) = p.storage_loss(1e3);
        assert!((s - 5.5e6).abs() < 1e-6 && (l - 4.5e6).abs() < 1e-6);
        assert!((p.loss_factor(1e3) - 4.5 / 5.5).abs() < 1e-12);
        // Limits: ω → 0 gives E_inf, ω → ∞ gives E_0 (eq 3-21, 3-22).
        assert!((p.storage_modulus(1e-9) - 1e6).abs() < 1.0);
        assert!((p.storage_modulus(1e12) - 1e7).abs() < 1.0);
        // Relaxation (eq 3-15): E(0) = E_0, E(τ) = E_inf + E_1/e.
        assert!((p.relaxation_modulus(0.0) - 1e7).abs() < 1e-6);
        let want = 1e6 + 9e6 * (-1f64).exp();
        assert!((p.relaxation_modulus(1e-3) - want).abs() < 1e-6);
    }

    #[test]
    fn shifting_scales_time() {
        let p = one_arm();
        let q = p.shifted(2.0, 1.1).unwrap();
        // E*_T(ω) = 1.1 · E*_ref(ω·100).
        let a = p.complex_modulus(50.0 * 100.0) * 1.1;
        let b = q.complex_modulus(50.0);
        assert!((a - b).norm() < 1e-6 * a.norm());
    }

    /// Σ a_k / E*_k(ω), inverted: the reference the composed series must reproduce.
    fn summed(parts: &[(&PronySeries, f64)], omega: f64) -> Complex<f64> {
        let c: Complex<f64> = parts
            .iter()
            .map(|&(s, a)| Complex::new(a, 0.0) / s.complex_modulus(omega))
            .sum();
        Complex::new(1.0, 0.0) / c
    }

    /// `s` against [`summed`] to 1e-9, ω from 1e-4 to 1e12 rad/s (a quarter decade apart).
    fn assert_reproduces(s: &PronySeries, parts: &[(&PronySeries, f64)]) {
        for k in 0..=64 {
            let omega = 10f64.powf(-4.0 + 0.25 * k as f64);
            let want = summed(parts, omega);
            let got = s.complex_modulus(omega);
            assert!(
                (got - want).norm() < 1e-9 * want.norm(),
                "ω {omega}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn a_standard_linear_solid_in_series_with_a_spring_is_one() {
        // Analytic: SLS (E_∞ 1 MPa, E_1 9 MPa, τ 1 ms) in series with a spring E_2 = 5 MPa:
        // E*_0 = 1/(1/10 + 1/5) MPa, E*_∞ = 1/(1/1 + 1/5) MPa, τ* = τ (E_0 + E_2)/(E_∞ + E_2).
        let spring = PronySeries::new(5e6, vec![]).unwrap();
        let s = in_series(&[(&one_arm(), 1.0), (&spring, 1.0)]).unwrap();
        assert_eq!(s.len(), 1);
        assert!((s.e0() - 1e7 / 3.0).abs() < 1e-9 * s.e0());
        assert!((s.e_inf() - 1e6 / 1.2).abs() < 1e-9 * s.e0());
        let tau = 1e-3 * (10e6 + 5e6) / (1e6 + 5e6);
        assert!(
            (s.terms[0].tau_s - tau).abs() < 1e-12 * tau,
            "{}",
            s.terms[0].tau_s
        );
    }

    #[test]
    fn one_material_twice_gives_its_own_series_scaled() {
        // Analytic: a/E + b/E = (a + b)/E — the same τ_i, every modulus over a + b.
        let p = one_arm();
        let s = in_series(&[(&p, 0.84), (&p, 0.84)]).unwrap();
        assert_eq!(s.len(), 1);
        assert!((s.e0() - 1e7 / 1.68).abs() < 1e-9 * s.e0());
        assert!((s.terms[0].tau_s - 1e-3).abs() < 1e-12);
        assert!((s.terms[0].g - 0.9).abs() < 1e-9);
    }

    #[test]
    fn two_polymers_in_series_reproduce_the_summed_compliance() {
        // Two unlike series spanning eight decades of τ (a 20-term-like spread); the composed
        // series against 1/Σ a_k/E*_k(ω) evaluated directly, ω over sixteen decades.
        let a = PronySeries::from_moduli(
            2e6,
            &[
                (3e8, 1e-7),
                (1e9, 1e-5),
                (5e8, 1e-3),
                (1e8, 1e-1),
                (2e7, 10.0),
            ],
        )
        .unwrap();
        let b = PronySeries::from_moduli(8e6, &[(4e8, 3e-6), (2e8, 2e-4), (3e7, 5e-2)]).unwrap();
        let parts = [(&a, 1.0 - 0.16), (&b, 1.0 - 0.09)];
        let s = in_series(&parts).unwrap();
        assert_eq!(s.len(), 8);
        assert_reproduces(&s, &parts);
    }

    #[test]
    fn nearly_coincident_relaxation_times_still_compose() {
        // The same spectrum 2.3e-10 apart in τ (no merge at 1e-12): the poles of the summed
        // compliance come in close pairs; the composition still reproduces the direct sum.
        let a =
            PronySeries::from_moduli(2e6, &[(3e8, 1e-7), (1e9, 1e-5), (5e8, 1e-3), (1e8, 1e-1)])
                .unwrap();
        let b = a.shifted(1e-10, 1.0).unwrap();
        let parts = [(&a, 0.84), (&b, 0.84)];
        let s = in_series(&parts).unwrap();
        assert_reproduces(&s, &parts);
    }

    #[test]
    fn rejects_bad_series() {
        let t = |g, tau_s| PronyTerm { g, tau_s };
        assert!(PronySeries::new(0.0, vec![t(0.5, 1.0)]).is_err());
        assert!(PronySeries::new(1.0, vec![t(-0.1, 1.0)]).is_err());
        assert!(PronySeries::new(1.0, vec![t(0.1, 0.0)]).is_err());
        assert!(PronySeries::new(1.0, vec![t(0.6, 1.0), t(0.6, 2.0)]).is_err());
    }
}
