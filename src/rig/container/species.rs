//! Mixed beds (thesis section 9.2's future work: particles of two sizes and two materials):
//! the per-species-pair linear laws a container scene with `[particles.second]` is shaken
//! with ([`crate::contact::mixed`]). The bed is packed with the scene's pair sections (one law
//! for all pairs, sizes and masses per sphere) and shaken with these laws.
//!
//! # The pair table (linear law, eq 6-2, 6-8, 6-19, 6-22)
//! - first × first: `[particle_particle]`; second × second: `[particles.second.particle_particle]`
//!   (default: the first's);
//! - first × second: PFC's per-ball springs in series (eq 6-19). A like pair of ball
//!   stiffness k is two balls in series, k_like = k/2, so k_ball = 2k_like and the unlike pair
//!   k₀₁ = k₀k₁/(k₀ + k₁) = 2k₀₀k₁₁/(k₀₀ + k₁₁), for the normal and the shear spring alike; the
//!   damping ratios and the friction coefficient are the two kinds' means (the thesis gives no
//!   rule);
//! - walls: each species its own `particle_wall` section (the second's default: the first's).
//!
//! The damping coefficients then follow from each contact's own bodies (c = 2ζ√(k m_eff),
//! m_eff of eq 6-23 with the two masses).

use super::spec::ContainerScene;
use crate::contact::mixed::{Mixed, MixedLaw, Table};
use crate::contact::{CoulombSpring, LinearLaw, LinearNormal};
use crate::dem::params::PairParams;

/// A linear mixed law (the engine's law for a mixed bed).
pub type MixedLinear = MixedLaw<LinearNormal, CoulombSpring>;

/// The unlike pair of two like-pair contacts (module docs).
pub fn unlike_pair(a: &PairParams, b: &PairParams) -> PairParams {
    let series = |x: f64, y: f64| {
        if x + y > 0.0 {
            2.0 * x * y / (x + y)
        } else {
            0.0
        }
    };
    PairParams {
        normal_stiffness_n_per_m: series(a.normal_stiffness_n_per_m, b.normal_stiffness_n_per_m),
        shear_stiffness_n_per_m: series(a.shear_stiffness_n_per_m, b.shear_stiffness_n_per_m),
        normal_damping_ratio: 0.5 * (a.normal_damping_ratio + b.normal_damping_ratio),
        shear_damping_ratio: 0.5 * (a.shear_damping_ratio + b.shear_damping_ratio),
        friction_coefficient: 0.5 * (a.friction_coefficient + b.friction_coefficient),
    }
}

/// A mixed scene's second species' friction coefficients (like pairs, walls; default the
/// first kind's), or `None` for one species.
pub fn second_friction(s: &ContainerScene) -> Option<(f64, f64)> {
    s.particles.second.as_ref().map(|m| {
        (
            m.particle_particle
                .unwrap_or(s.particle_particle)
                .friction_coefficient,
            m.particle_wall
                .unwrap_or(s.particle_wall)
                .friction_coefficient,
        )
    })
}

/// The particle–particle and particle–wall mixed laws of scene `s` (module docs).
pub fn mixed_linear_laws(s: &ContainerScene) -> (MixedLinear, MixedLinear) {
    let t = s.contact_model.normal_tension;
    let second = s.particles.second.as_ref();
    let pp0 = s.particle_particle;
    let pp1 = second.and_then(|m| m.particle_particle).unwrap_or(pp0);
    let pw0 = s.particle_wall;
    let pw1 = second.and_then(|m| m.particle_wall).unwrap_or(pw0);
    let law = |p: &PairParams| -> LinearLaw { p.law(t) };
    let pp = Mixed {
        laws: [law(&pp0), law(&unlike_pair(&pp0, &pp1)), law(&pp1)],
        table: Table::Pairs,
    };
    let pw = Mixed {
        laws: [law(&pw0), law(&pw1), law(&pw1)],
        table: Table::Walls,
    };
    (pp.law(), pw.law())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unlike_pair_is_balls_in_series() {
        // Table 7.1 grains (k_like 6500 N/m, ball 13000 N/m) against grains twice as stiff
        // (k_like 13000, ball 26000): balls in series 13000·26000/39000 = 8666.67 N/m (by hand).
        let a = PairParams::table_7_1_particle_particle();
        let mut b = a;
        b.normal_stiffness_n_per_m = 13000.0;
        b.friction_coefficient = 0.5;
        let u = unlike_pair(&a, &b);
        assert!((u.normal_stiffness_n_per_m - 13000.0 * 26000.0 / 39000.0).abs() < 1e-9);
        assert!((u.friction_coefficient - 0.75).abs() < 1e-15);
        // Like with like gives itself back.
        assert_eq!(unlike_pair(&a, &a), a);
    }
}
