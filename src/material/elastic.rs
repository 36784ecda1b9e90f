//! Isotropic elastic constant conversions (thesis eq 5-12, 5-13): Young's modulus E, shear
//! modulus G, bulk modulus K and Poisson's ratio ν. For a viscoelastic solid with a
//! frequency-independent ν (the thesis assumes ν = 0.45, section 6.2.3.1) the same factors
//! convert complex moduli: G* = E*/(2(1+ν)).
//!
//! Leaves out: anisotropy and frequency-dependent Poisson's ratio.

use crate::error::{Error, Result};

fn check_nu(nu: f64) -> Result<()> {
    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
        return Err(Error::Invalid(format!(
            "Poisson's ratio must lie in (−1, 0.5), got {nu}"
        )));
    }
    Ok(())
}

/// Bulk modulus K = E / (3(1 − 2ν)) (eq 5-12).
pub fn bulk_from_young(e: f64, nu: f64) -> Result<f64> {
    check_nu(nu)?;
    Ok(e / (3.0 * (1.0 - 2.0 * nu)))
}

/// Shear modulus G = E / (2(1 + ν)) (eq 5-13).
pub fn shear_from_young(e: f64, nu: f64) -> Result<f64> {
    check_nu(nu)?;
    Ok(e / (2.0 * (1.0 + nu)))
}

/// Young's modulus from shear modulus, E = 2G(1 + ν) (eq 5-13 inverted).
pub fn young_from_shear(g: f64, nu: f64) -> Result<f64> {
    check_nu(nu)?;
    Ok(2.0 * g * (1.0 + nu))
}

/// Young's modulus from bulk modulus, E = 3K(1 − 2ν) (eq 5-12 inverted).
pub fn young_from_bulk(k: f64, nu: f64) -> Result<f64> {
    check_nu(nu)?;
    Ok(3.0 * k * (1.0 - 2.0 * nu))
}

/// Poisson's ratio from E and G: ν = E/(2G) − 1 (eq 5-13 solved for ν).
pub fn poisson_from_young_shear(e: f64, g: f64) -> Result<f64> {
    let nu = e / (2.0 * g) - 1.0;
    check_nu(nu)?;
    Ok(nu)
}

/// Young's modulus and Poisson's ratio from K and G:
/// E = 9KG/(3K + G), ν = (3K − 2G)/(2(3K + G)) (eq 5-12 and 5-13 combined).
pub fn young_poisson_from_bulk_shear(k: f64, g: f64) -> Result<(f64, f64)> {
    if !(k > 0.0 && g > 0.0 && k.is_finite() && g.is_finite()) {
        return Err(Error::Invalid(format!(
            "bulk and shear moduli must be positive and finite, got K = {k}, G = {g}"
        )));
    }
    Ok((
        9.0 * k * g / (3.0 * k + g),
        (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_known_values() {
        // Steel-like values, hand-computed: E = 210 GPa, ν = 0.3 → G = 80.769… GPa,
        // K = 175 GPa.
        let (e, nu) = (210e9, 0.3);
        let g = shear_from_young(e, nu).unwrap();
        let k = bulk_from_young(e, nu).unwrap();
        assert!((g - 210e9 / 2.6).abs() < 1.0);
        assert!((k - 175e9).abs() < 1.0);
        let (e2, nu2) = young_poisson_from_bulk_shear(k, g).unwrap();
        assert!((e2 - e).abs() < 1e-3 && (nu2 - nu).abs() < 1e-12);
        assert!((young_from_shear(g, nu).unwrap() - e).abs() < 1e-3);
        assert!((young_from_bulk(k, nu).unwrap() - e).abs() < 1e-3);
        assert!((poisson_from_young_shear(e, g).unwrap() - nu).abs() < 1e-12);
        assert!(bulk_from_young(e, 0.5).is_err());
    }
}
