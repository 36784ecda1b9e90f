//! Hertz normal contact of two elastic spheres, or a sphere and a plate (thesis section 5.2,
//! eq 5-4..5-9).
//!
//! Conventions: the *approach* δ (m) is the total overlap of the two bodies (eq 5-3,
//! δ = α_i + α_j); δ ≤ 0 means no contact and no force. All stiffnesses are in N/m.
//!
//! Two stiffness conventions appear in the thesis and are kept apart here:
//! - the **contact** tangent stiffness dF/dδ = 2E*a, the stiffness of the contact as a whole
//!   ([`Hertz::tangent_stiffness`]);
//! - the thesis's **per-sphere** radial stiffness k_n = 4E*a (eq 5-8), which is dF/d(δ/2)
//!   for two identical spheres: each sphere takes half the approach, and two such springs in
//!   series (eq 6-19) give the contact stiffness 2E*a ([`Hertz::per_sphere_stiffness`]).
//!
//! Left out: adhesion (JKR/DMT), plasticity, the large-contact correction the FE of
//! section 5.2.2 shows (Hertz assumes a ≪ R).

use crate::error::{Error, Result};

/// Effective (contact) modulus E* from two bodies' Young's moduli and Poisson ratios,
/// eq 5-5: 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂. Pass `f64::INFINITY` for a rigid body.
pub fn effective_modulus(e1_pa: f64, nu1: f64, e2_pa: f64, nu2: f64) -> f64 {
    let c1 = if e1_pa.is_infinite() {
        0.0
    } else {
        (1.0 - nu1 * nu1) / e1_pa
    };
    let c2 = if e2_pa.is_infinite() {
        0.0
    } else {
        (1.0 - nu2 * nu2) / e2_pa
    };
    1.0 / (c1 + c2)
}

/// Effective radius R*, eq 5-6: 1/R* = 1/R₁ + 1/R₂. Pass `f64::INFINITY` for a plate
/// (then R* = R₁, as section 5.2.1 uses for the sphere–plate contact).
pub fn effective_radius(r1_m: f64, r2_m: f64) -> f64 {
    1.0 / (1.0 / r1_m + 1.0 / r2_m)
}

/// A Hertz contact with its effective modulus and radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    /// Effective modulus E* (Pa), eq 5-5.
    pub e_star_pa: f64,
    /// Effective radius R* (m), eq 5-6.
    pub r_star_m: f64,
}

impl Hertz {
    /// A Hertz contact from E* and R*; both must be positive and finite.
    pub fn new(e_star_pa: f64, r_star_m: f64) -> Result<Self> {
        if !(e_star_pa.is_finite() && e_star_pa > 0.0) {
            return Err(Error::Invalid(format!(
                "Hertz contact: effective modulus must be positive and finite, got {e_star_pa} Pa"
            )));
        }
        if !(r_star_m.is_finite() && r_star_m > 0.0) {
            return Err(Error::Invalid(format!(
                "Hertz contact: effective radius must be positive and finite, got {r_star_m} m"
            )));
        }
        Ok(Self {
            e_star_pa,
            r_star_m,
        })
    }

    /// Sphere (radius `r_m`, modulus `e_pa`, Poisson ratio `nu`) against a plate of modulus
    /// `plate_e_pa` (`f64::INFINITY` for rigid) and Poisson ratio `plate_nu`.
    pub fn sphere_plate(
        r_m: f64,
        e_pa: f64,
        nu: f64,
        plate_e_pa: f64,
        plate_nu: f64,
    ) -> Result<Self> {
        Self::new(
            effective_modulus(e_pa, nu, plate_e_pa, plate_nu),
            effective_radius(r_m, f64::INFINITY),
        )
    }

    /// Two identical spheres of radius `r_m`, modulus `e_pa`, Poisson ratio `nu`.
    pub fn identical_spheres(r_m: f64, e_pa: f64, nu: f64) -> Result<Self> {
        Self::new(
            effective_modulus(e_pa, nu, e_pa, nu),
            effective_radius(r_m, r_m),
        )
    }

    /// Normal force F = 4/3 E* √R* δ^{3/2} (eq 5-4); zero for δ ≤ 0.
    pub fn force(&self, delta_m: f64) -> f64 {
        if delta_m <= 0.0 {
            return 0.0;
        }
        4.0 / 3.0 * self.e_star_pa * self.r_star_m.sqrt() * delta_m * delta_m.sqrt()
    }

    /// Contact radius a = √(R* δ) (eq 5-7); zero for δ ≤ 0.
    pub fn contact_radius(&self, delta_m: f64) -> f64 {
        if delta_m <= 0.0 {
            0.0
        } else {
            (self.r_star_m * delta_m).sqrt()
        }
    }

    /// Maximum contact pressure p_m = 3F/(2πa²) (eq 5-2); zero for δ ≤ 0.
    pub fn max_pressure(&self, delta_m: f64) -> f64 {
        let a = self.contact_radius(delta_m);
        if a == 0.0 {
            0.0
        } else {
            3.0 * self.force(delta_m) / (2.0 * std::f64::consts::PI * a * a)
        }
    }

    /// Approach δ at which the contact carries force `f_n` (inverse of eq 5-4).
    pub fn approach_for_force(&self, f_n: f64) -> f64 {
        if f_n <= 0.0 {
            return 0.0;
        }
        (3.0 * f_n / (4.0 * self.e_star_pa * self.r_star_m.sqrt())).powf(2.0 / 3.0)
    }

    /// Tangent stiffness of the whole contact dF/dδ = 2E*a (N/m).
    pub fn tangent_stiffness(&self, delta_m: f64) -> f64 {
        2.0 * self.e_star_pa * self.contact_radius(delta_m)
    }

    /// The thesis's per-sphere radial stiffness k_n = 4E*a (eq 5-8): dF/d(δ/2) for two
    /// identical spheres sharing the approach equally. Twice [`Self::tangent_stiffness`].
    pub fn per_sphere_stiffness(&self, delta_m: f64) -> f64 {
        4.0 * self.e_star_pa * self.contact_radius(delta_m)
    }

    /// Elastic energy stored at approach δ: ∫F dδ = 8/15 E* √R* δ^{5/2}.
    pub fn stored_energy(&self, delta_m: f64) -> f64 {
        if delta_m <= 0.0 {
            return 0.0;
        }
        8.0 / 15.0 * self.e_star_pa * self.r_star_m.sqrt() * delta_m * delta_m * delta_m.sqrt()
    }

    /// Average of the per-sphere stiffness (eq 5-8) over 0..δ₀, eq 5-9:
    /// (1/δ₀)∫₀^δ₀ 4E*√(R*δ) dδ = ⅔ k_n0.
    pub fn average_per_sphere_stiffness(&self, delta0_m: f64) -> f64 {
        average_stiffness(self.per_sphere_stiffness(delta0_m))
    }
}

/// Eq 5-9: the average Hertz stiffness up to δ₀ is two thirds of the stiffness at δ₀
/// (whichever convention k_n0 is in). The thesis applies this to a measured stiffness:
/// 9.7 N/mm per sphere at 44 Hz → 6.5 N/mm.
pub fn average_stiffness(k_at_delta0: f64) -> f64 {
    2.0 / 3.0 * k_at_delta0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_5_9_average_equals_secant_of_force() {
        // Analytic: ∫₀^δ₀ dF/dδ dδ = F(δ₀), so ⅔ of the tangent stiffness is F(δ₀)/δ₀.
        let h = Hertz::new(3.0e6, 7.5e-3).unwrap();
        let d0 = 0.4e-3;
        let secant = h.force(d0) / d0;
        assert!((average_stiffness(h.tangent_stiffness(d0)) - secant).abs() < 1e-9 * secant);
        // Numerical average of eq 5-8 by the midpoint rule (independent of the closed form).
        let n = 200_000;
        let s: f64 = (0..n)
            .map(|i| h.per_sphere_stiffness((i as f64 + 0.5) * d0 / n as f64))
            .sum::<f64>()
            / n as f64;
        assert!((s - h.average_per_sphere_stiffness(d0)).abs() < 1e-6 * s);
    }

    #[test]
    fn tangent_stiffness_is_derivative_and_force_inverts() {
        let h = Hertz::new(5.0e6, 3.0e-3).unwrap();
        let d = 0.2e-3;
        let eps = 1e-9;
        let num = (h.force(d + eps) - h.force(d - eps)) / (2.0 * eps);
        assert!((num - h.tangent_stiffness(d)).abs() < 1e-6 * num);
        assert!((h.approach_for_force(h.force(d)) - d).abs() < 1e-15);
        assert_eq!(h.force(-1e-3), 0.0);
        assert!(Hertz::new(-1.0, 1.0).is_err());
        assert!(Hertz::new(1.0, f64::NAN).is_err());
    }

    #[test]
    fn rigid_plate_and_identical_spheres() {
        // Sphere on rigid plate: E* = E/(1−ν²), R* = R (section 5.2.1).
        let h = Hertz::sphere_plate(7.5e-3, 3.0e6, 0.4, f64::INFINITY, 0.3).unwrap();
        assert!((h.e_star_pa - 3.0e6 / 0.84).abs() < 1e-6);
        assert!((h.r_star_m - 7.5e-3).abs() < 1e-18);
        let s = Hertz::identical_spheres(7.5e-3, 3.0e6, 0.4).unwrap();
        assert!((s.e_star_pa - 3.0e6 / 1.68).abs() < 1e-6);
        assert!((s.r_star_m - 3.75e-3).abs() < 1e-18);
    }
}
