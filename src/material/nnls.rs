//! Non-negative least squares: minimise ‖A x − b‖₂ subject to x ≥ 0, by the active-set
//! method of Lawson and Hanson (*Solving Least Squares Problems*, 1974, ch. 23), the
//! algorithm behind SciPy's `nnls` and MATLAB's `lsqnonneg`.
//!
//! Columns are scaled to unit norm internally (this changes nothing in the solution but makes
//! the dual-feasibility tolerance scale-free); the unconstrained sub-problems on the passive
//! set are solved by Householder QR (SVD if QR is rank-deficient).

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The NNLS solution and diagnostics.
#[derive(Debug, Clone)]
pub struct NnlsSolution {
    /// x ≥ 0.
    pub x: DVector<f64>,
    /// ‖A x − b‖₂.
    pub residual_norm: f64,
    /// Outer iterations used.
    pub iterations: usize,
}

fn lstsq(a: &DMatrix<f64>, cols: &[usize], b: &DVector<f64>) -> DVector<f64> {
    let m = a.nrows();
    let mut sub = DMatrix::<f64>::zeros(m, cols.len());
    for (k, &j) in cols.iter().enumerate() {
        sub.set_column(k, &a.column(j));
    }
    let qr = sub.clone().qr();
    let r = qr.r();
    let diag_max = r.diagonal().amax();
    let ok = r
        .diagonal()
        .iter()
        .all(|d| d.abs() > 1e-13 * diag_max.max(f64::MIN_POSITIVE));
    if ok {
        let qtb = qr.q().transpose() * b;
        if let Some(x) = r.solve_upper_triangular(&qtb) {
            return x;
        }
    }
    let svd = sub.svd(true, true);
    svd.solve(b, 1e-13 * diag_max.max(f64::MIN_POSITIVE))
        .unwrap_or_else(|_| DVector::zeros(cols.len()))
}

/// Solve min ‖A x − b‖ subject to x ≥ 0 (Lawson–Hanson). Errors on non-finite input or on
/// mismatched sizes.
///
/// A tall problem (more rows than columns) is first reduced by one Householder QR,
/// A = QR: ‖Ax − b‖² = ‖Rx − Qᵀb‖² + ‖(I − QQᵀ)b‖², so the active-set iterations run on
/// the small square system (R, Qᵀb) with the conditioning of A itself (no normal equations).
pub fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<NnlsSolution> {
    let (m, n) = a.shape();
    if b.len() != m {
        return Err(Error::Invalid(format!(
            "nnls: A has {m} rows but b has {}",
            b.len()
        )));
    }
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(Error::Invalid("nnls: non-finite entry in A or b".into()));
    }
    if m > 2 * n && n > 0 {
        let qr = a.clone().qr();
        let r = qr.r();
        let mut qtb = b.clone();
        qr.q_tr_mul(&mut qtb);
        let head = DVector::from_iterator(n, qtb.iter().take(n).copied());
        let tail2: f64 = qtb.iter().skip(n).map(|v| v * v).sum();
        let mut sol = nnls_core(&r, &head)?;
        sol.residual_norm = (sol.residual_norm.powi(2) + tail2).sqrt();
        return Ok(sol);
    }
    nnls_core(a, b)
}

fn nnls_core(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<NnlsSolution> {
    let (m, n) = a.shape();
    // Unit-norm columns.
    let norms: Vec<f64> = (0..n).map(|j| a.column(j).norm()).collect();
    let mut s = a.clone();
    for (j, &nj) in norms.iter().enumerate() {
        if nj > 0.0 {
            s.column_mut(j).scale_mut(1.0 / nj);
        }
    }
    let tol = 10.0 * f64::EPSILON * (m.max(n) as f64) * b.norm().max(f64::MIN_POSITIVE);
    let mut x = DVector::<f64>::zeros(n);
    let mut passive = vec![false; n];
    let max_iter = 3 * n + 30;
    let mut iterations = 0;
    loop {
        let resid = b - &s * &x;
        let w = s.transpose() * &resid;
        let cand = (0..n)
            .filter(|&j| !passive[j] && norms[j] > 0.0)
            .max_by(|&i, &j| w[i].total_cmp(&w[j]));
        let Some(j) = cand else { break };
        if w[j] <= tol {
            break;
        }
        iterations += 1;
        if iterations > max_iter {
            break;
        }
        passive[j] = true;
        loop {
            let cols: Vec<usize> = (0..n).filter(|&k| passive[k]).collect();
            let z = lstsq(&s, &cols, b);
            if z.iter().all(|&v| v > 0.0) {
                x.fill(0.0);
                for (k, &c) in cols.iter().enumerate() {
                    x[c] = z[k];
                }
                break;
            }
            // Step towards z until a passive variable hits zero.
            let mut alpha = f64::INFINITY;
            for (k, &c) in cols.iter().enumerate() {
                if z[k] <= 0.0 {
                    let d = x[c] - z[k];
                    if d > 0.0 {
                        alpha = alpha.min(x[c] / d);
                    } else {
                        alpha = 0.0_f64.min(alpha);
                    }
                }
            }
            if !alpha.is_finite() {
                alpha = 0.0;
            }
            for (k, &c) in cols.iter().enumerate() {
                x[c] += alpha * (z[k] - x[c]);
            }
            let mut moved = false;
            for &c in &cols {
                if x[c] <= 1e-15 * x.amax().max(f64::MIN_POSITIVE) {
                    x[c] = 0.0;
                    passive[c] = false;
                    moved = true;
                }
            }
            if !moved || !passive.iter().any(|&p| p) {
                break;
            }
        }
    }
    let residual_norm = (b - &s * &x).norm();
    for (j, &nj) in norms.iter().enumerate() {
        if nj > 0.0 {
            x[j] /= nj;
        }
    }
    Ok(NnlsSolution {
        x,
        residual_norm,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_case() {
        // min ‖A x − b‖, x ≥ 0 with A = I, b = (1, −2, 3): x = (1, 0, 3), residual 2.
        let a = DMatrix::<f64>::identity(3, 3);
        let b = DVector::from_vec(vec![1.0, -2.0, 3.0]);
        let s = nnls(&a, &b).unwrap();
        assert!((s.x[0] - 1.0).abs() < 1e-14 && s.x[1] == 0.0 && (s.x[2] - 3.0).abs() < 1e-14);
        assert!((s.residual_norm - 2.0).abs() < 1e-14);
    }

    #[test]
    fn matches_scipy_nnls() {
        // Reference from scipy.optimize.nnls (SciPy 1.17.1):
        //   A = [[1,2],[3,4],[5,6]] (row-major), b = [1, 0, -1]
        //   nnls(A, b) → x = [0, 0], rnorm = 1.4142135623730951
        //   A2 = [[1,0],[1,1],[0,1]], b2 = [2, 1, -1] → x = [1.5, 0], rnorm = 1.224744871391589
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let s = nnls(&a, &DVector::from_vec(vec![1.0, 0.0, -1.0])).unwrap();
        assert!(s.x.amax() == 0.0);
        assert!((s.residual_norm - std::f64::consts::SQRT_2).abs() < 1e-12);
        let a2 = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 1.0, 1.0, 0.0, 1.0]);
        let s = nnls(&a2, &DVector::from_vec(vec![2.0, 1.0, -1.0])).unwrap();
        assert!((s.x[0] - 1.5).abs() < 1e-12 && s.x[1] == 0.0);
        assert!((s.residual_norm - 1.224744871391589).abs() < 1e-12);
    }

    #[test]
    fn tall_reduction_matches_direct_solve() {
        // A tall random problem solved through the QR reduction and directly on A.
        let m = 60;
        let a = DMatrix::from_fn(m, 5, |i, j| ((i * 7 + j * 13) % 11) as f64 - 4.0 + j as f64);
        let b = DVector::from_fn(m, |i, _| ((i * 5) % 9) as f64 - 3.0);
        let s1 = nnls(&a, &b).unwrap();
        let s2 = nnls_core(&a, &b).unwrap();
        assert!(
            (s1.x.clone() - s2.x.clone()).amax() < 1e-10,
            "{} {}",
            s1.x,
            s2.x
        );
        assert!((s1.residual_norm - s2.residual_norm).abs() < 1e-9);
        assert!((s1.residual_norm - (&a * &s1.x - &b).norm()).abs() < 1e-9);
    }
}
