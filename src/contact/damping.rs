//! Contact stiffness in series and viscous damping parameters (thesis section 6.2.3,
//! eq 6-18..6-28): springs of two bodies in series, effective mass, damping ratio ↔ damping
//! coefficient ↔ loss factor.
//!
//! The thesis uses two ways to turn a loss factor η into a dashpot: at a chosen frequency
//! ω (eq 6-24, c = kη/ω, the Kelvin–Voigt equivalent of eq 6-18) or at the contact
//! resonance (eq 6-25, c = η√(m_eff k), equivalently ζ = η/2, eq 6-27). Both are here; the
//! caller says which.

/// Two springs in series, eq 6-19/6-20: k = k_a k_b/(k_a + k_b). An infinite stiffness
/// (rigid body) returns the other one.
pub fn series(k_a: f64, k_b: f64) -> f64 {
    if k_a.is_infinite() {
        return k_b;
    }
    if k_b.is_infinite() {
        return k_a;
    }
    if k_a + k_b == 0.0 {
        return 0.0;
    }
    k_a * k_b / (k_a + k_b)
}

/// Effective mass of a particle pair, eq 6-23: m₁m₂/(m₁ + m₂). For a particle–wall
/// contact pass `f64::INFINITY` for the wall: the particle mass is returned.
pub fn effective_mass(m1_kg: f64, m2_kg: f64) -> f64 {
    series(m1_kg, m2_kg)
}

/// Damping ratio from a coefficient, eq 6-22: ζ = c/(2√(k m_eff)).
pub fn damping_ratio(c_n_s_per_m: f64, k_n_per_m: f64, m_eff_kg: f64) -> f64 {
    c_n_s_per_m / (2.0 * (k_n_per_m * m_eff_kg).sqrt())
}

/// Damping coefficient from a damping ratio (inverse of eq 6-22): c = 2ζ√(k m_eff).
pub fn coefficient_from_ratio(zeta: f64, k_n_per_m: f64, m_eff_kg: f64) -> f64 {
    2.0 * zeta * (k_n_per_m * m_eff_kg).sqrt()
}

/// Kelvin–Voigt loss factor at angular frequency ω, eq 6-18: η = cω/k.
pub fn loss_factor_kelvin_voigt(c_n_s_per_m: f64, k_n_per_m: f64, omega_rad_s: f64) -> f64 {
    c_n_s_per_m * omega_rad_s / k_n_per_m
}

/// Dashpot equivalent to loss factor η at angular frequency ω, eq 6-24: c = kη/ω.
pub fn coefficient_at_frequency(eta: f64, k_n_per_m: f64, omega_rad_s: f64) -> f64 {
    k_n_per_m * eta / omega_rad_s
}

/// Dashpot equivalent to loss factor η at the contact resonance √(k/m_eff), eq 6-25:
/// c = η√(m_eff k).
pub fn coefficient_at_resonance(eta: f64, k_n_per_m: f64, m_eff_kg: f64) -> f64 {
    eta * (m_eff_kg * k_n_per_m).sqrt()
}

/// Shear dashpot from the normal one, eq 6-26: c_s = c_n k_s/k_n (dissipation proportional
/// to loss factor × stiffness in both directions).
pub fn shear_coefficient(c_n: f64, k_s: f64, k_n: f64) -> f64 {
    c_n * k_s / k_n
}

/// Normal damping ratio from the loss factor at the contact resonance, eq 6-27: ζ_n = η/2.
pub fn damping_ratio_from_loss_factor(eta: f64) -> f64 {
    eta / 2.0
}

/// Shear damping ratio from the normal one, eq 6-28: ζ_s = ζ_n √(k_s/k_n).
pub fn shear_damping_ratio(zeta_n: f64, k_s: f64, k_n: f64) -> f64 {
    zeta_n * (k_s / k_n).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_mass() {
        assert_eq!(series(2.0, 2.0), 1.0);
        assert_eq!(series(f64::INFINITY, 3.0), 3.0);
        assert_eq!(effective_mass(2.11e-3, f64::INFINITY), 2.11e-3);
        assert!((effective_mass(2.0, 2.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn eq_6_25_and_6_27_agree_through_6_22() {
        // Analytic: c = η√(mk) in eq 6-22 gives ζ = η/2 (eq 6-27) for any k, m, η.
        let (k, m, eta) = (9.7e3, 2.11e-3, 0.36);
        let c = coefficient_at_resonance(eta, k, m);
        assert!((damping_ratio(c, k, m) - damping_ratio_from_loss_factor(eta)).abs() < 1e-15);
        assert!((coefficient_from_ratio(damping_ratio(c, k, m), k, m) - c).abs() < 1e-15);
        // Eq 6-26 in eq 6-22 gives eq 6-28.
        let ks = 0.7 * k;
        let cs = shear_coefficient(c, ks, k);
        let zs = damping_ratio(cs, ks, m);
        assert!((zs - shear_damping_ratio(damping_ratio(c, k, m), ks, k)).abs() < 1e-15);
        // Eq 6-24 inverts eq 6-18.
        let w = 2.0 * std::f64::consts::PI * 44.0;
        let c2 = coefficient_at_frequency(eta, k, w);
        assert!((loss_factor_kelvin_voigt(c2, k, w) - eta).abs() < 1e-15);
    }
}
