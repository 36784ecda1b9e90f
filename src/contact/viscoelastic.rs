//! Viscoelastic Hertz contact driven by a Prony series (thesis section 5.4, hereditary
//! integral eq 3-1 with the relaxation modulus of eq 3-15), integrated by an exact
//! exponential (recursive-convolution) update per Prony term.
//!
//! # Model
//! Following Lee & Radok (1960), the elastic Hertz law F = 4/3 E* √R* δ^{3/2} (eq 5-4)
//! becomes a hereditary integral over ψ = δ^{3/2}:
//!
//! F(t) = A ∫₀ᵗ E(t − s) dψ/ds ds,  A = 4/3 √R* · κ,  E(t) = E_∞ + Σ E_i e^{−t/τ_i},
//!
//! where κ converts the material modulus into the contact modulus: κ = 1/(1 − ν²) for a
//! viscoelastic sphere on a rigid plate (eq 5-5 with E₂ → ∞), κ = 1/(2(1 − ν²)) for two
//! identical viscoelastic spheres. Poisson's ratio is taken constant in time.
//!
//! # Update (exact for ψ piecewise linear in time)
//! With h_i(t) = E_i ∫ e^{−(t−s)/τ_i} ψ'(s) ds, a step of length Δt with constant ψ' gives
//!
//! h_i ← e^{−Δt/τ_i} h_i + E_i · τ_i/Δt · (1 − e^{−Δt/τ_i}) · Δψ.
//!
//! Both factors lie in [0, 1] for every τ_i/Δt, so the update is unconditionally stable; for
//! τ_i ≪ Δt the arm becomes the dashpot E_i τ_i ψ' it physically is (the fastest term of
//! Table 3.1, 3.5e-11 s, is handled at Δt = 1e-6 s without sub-stepping). `expm1` keeps
//! the factors accurate for τ_i ≫ Δt.
//!
//! # Separation (free recovery)
//! The hereditary force can pull before the geometric overlap returns to zero (the Ting
//! problem). We do not let the contact pull: when the overlap the sphere imposes would give
//! a tensile force, the sphere has left the surface, and the material indentation recovers
//! freely at zero force — the step solves F(ψ) = 0 for the indentation. The contact is
//! touching again as soon as the geometric overlap exceeds the recovering indentation.
//! This keeps every force ≥ 0 and makes the dissipated energy of a complete impact exactly
//! the work the contact absorbed.
//!
//! # Energy
//! Work done on the contact per step is the trapezoid F̄·Δδ of the geometric overlap. The
//! *recoverable* energy U is defined as the work the contact would return on an
//! instantaneous (glassy) unloading to zero force, with R = Σ(E_i ψ − h_i):
//! U = A[E₀·⅖(δ^{5/2} − δ₀^{5/2}) − R(δ − δ₀)], δ₀ = (R/E₀)^{2/3}. Dissipated work per step
//! = work − ΔU. For an elastic series (no arms) U is the Hertz energy and nothing is
//! dissipated; over a complete impact ΔU = 0 and the sum is the absorbed work exactly.
//!
//! Left out: the exact Ting (1966) solution for a shrinking contact area, adhesion, and
//! temperature change during the impact.

use crate::contact::hertz::effective_radius;
use crate::error::{Error, Result};
use crate::material::prony::PronySeries;

/// Which bodies the viscoelastic contact joins (sets κ, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairing {
    /// A viscoelastic sphere on a rigid plate: κ = 1/(1 − ν²), R* = R.
    SphereRigidPlate,
    /// Two identical viscoelastic spheres: κ = 1/(2(1 − ν²)), R* = R/2.
    IdenticalSpheres,
}

/// A viscoelastic Hertz contact with its memory (one state per Prony arm).
#[derive(Debug, Clone, PartialEq)]
pub struct PronyHertz {
    e_inf_pa: f64,
    arms_e_pa: Vec<f64>,
    arms_tau_s: Vec<f64>,
    a_geom: f64,
    r_star_m: f64,
    // Cached per-Δt factors.
    dt_s: f64,
    decay: Vec<f64>,
    gain: Vec<f64>,
    gain_sum: f64,
    // State.
    h: Vec<f64>,
    psi: f64,
    delta_mat_m: f64,
    delta_geo_m: f64,
    force_n: f64,
    energy_j: f64,
    sum_h: f64,
    e0_pa: f64,
}

/// Result of one step of the viscoelastic contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ViscoStep {
    /// Normal force (N), ≥ 0.
    pub force_n: f64,
    /// Whether the sphere touches the surface at the end of the step.
    pub touching: bool,
    /// Work done on the contact during the step (J).
    pub work_j: f64,
    /// Work dissipated during the step (J), see the module docs.
    pub dissipated_j: f64,
}

impl PronyHertz {
    /// A contact from the series' equilibrium modulus E_∞ and arms (E_i, τ_i) (Pa, s),
    /// the Poisson ratio, the sphere radius and the pairing.
    pub fn from_arms(
        e_inf_pa: f64,
        arms: &[(f64, f64)],
        nu: f64,
        radius_m: f64,
        pairing: Pairing,
    ) -> Result<Self> {
        if !(e_inf_pa.is_finite() && e_inf_pa >= 0.0) {
            return Err(Error::Invalid(format!(
                "viscoelastic contact: E_inf must be finite and ≥ 0, got {e_inf_pa} Pa"
            )));
        }
        for (i, &(e, tau)) in arms.iter().enumerate() {
            if !(e.is_finite() && e >= 0.0 && tau.is_finite() && tau > 0.0) {
                return Err(Error::Invalid(format!(
                    "viscoelastic contact: Prony arm {} needs E_i ≥ 0 and τ_i > 0, got E_i = {e} Pa, τ_i = {tau} s",
                    i + 1
                )));
            }
        }
        let e0 = e_inf_pa + arms.iter().map(|a| a.0).sum::<f64>();
        if !(e0 > 0.0 && e0.is_finite()) {
            return Err(Error::Invalid(
                "viscoelastic contact: the instantaneous modulus E_0 must be positive".into(),
            ));
        }
        if !(nu > -1.0 && nu < 0.5) {
            return Err(Error::Invalid(format!(
                "viscoelastic contact: Poisson ratio must lie in (−1, 0.5), got {nu}"
            )));
        }
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(Error::Invalid(format!(
                "viscoelastic contact: radius must be positive, got {radius_m} m"
            )));
        }
        let (kappa, r_star) = match pairing {
            Pairing::SphereRigidPlate => (1.0 / (1.0 - nu * nu), radius_m),
            Pairing::IdenticalSpheres => (
                1.0 / (2.0 * (1.0 - nu * nu)),
                effective_radius(radius_m, radius_m),
            ),
        };
        let n = arms.len();
        Ok(Self {
            e_inf_pa,
            arms_e_pa: arms.iter().map(|a| a.0).collect(),
            arms_tau_s: arms.iter().map(|a| a.1).collect(),
            a_geom: 4.0 / 3.0 * r_star.sqrt() * kappa,
            r_star_m: r_star,
            dt_s: f64::NAN,
            decay: vec![0.0; n],
            gain: vec![0.0; n],
            gain_sum: 0.0,
            h: vec![0.0; n],
            psi: 0.0,
            delta_mat_m: 0.0,
            delta_geo_m: 0.0,
            force_n: 0.0,
            energy_j: 0.0,
            sum_h: 0.0,
            e0_pa: e0,
        })
    }

    /// A contact from a [`PronySeries`] (E_0 and relative weights, eq 3-19..3-22).
    pub fn from_series(
        series: &PronySeries,
        nu: f64,
        radius_m: f64,
        pairing: Pairing,
    ) -> Result<Self> {
        Self::from_arms(series.e_inf(), &series.arms(), nu, radius_m, pairing)
    }

    /// Instantaneous material modulus E_0 = E_∞ + ΣE_i (Pa).
    pub fn e0_pa(&self) -> f64 {
        self.e0_pa
    }

    /// Effective radius R* (m).
    pub fn r_star_m(&self) -> f64 {
        self.r_star_m
    }

    /// Current normal force (N).
    pub fn force_n(&self) -> f64 {
        self.force_n
    }

    /// Current material indentation δ (m): the overlap while touching, the recovering
    /// dent while separated.
    pub fn indentation_m(&self) -> f64 {
        self.delta_mat_m
    }

    /// Forget all history (a fresh, relaxed contact).
    pub fn reset(&mut self) {
        self.h.iter_mut().for_each(|v| *v = 0.0);
        self.psi = 0.0;
        self.delta_mat_m = 0.0;
        self.delta_geo_m = 0.0;
        self.force_n = 0.0;
        self.energy_j = 0.0;
        self.sum_h = 0.0;
    }

    fn set_dt(&mut self, dt_s: f64) {
        if dt_s == self.dt_s {
            return;
        }
        self.dt_s = dt_s;
        self.gain_sum = 0.0;
        for i in 0..self.h.len() {
            let x = dt_s / self.arms_tau_s[i];
            let one_minus = -(-x).exp_m1(); // 1 − e^{−x}, accurate for small x
            self.decay[i] = (-x).exp();
            // τ/Δt (1 − e^{−Δt/τ}) → 1 as τ/Δt → ∞ and → τ/Δt as τ/Δt → 0.
            self.gain[i] = self.arms_e_pa[i] * if x > 0.0 { one_minus / x } else { 1.0 };
            self.gain_sum += self.gain[i];
        }
    }

    /// Recoverable (glassy-unloading) energy at the current state (J); see module docs.
    pub fn recoverable_energy(&self) -> f64 {
        let e0 = self.e0_pa;
        // R = Σ(E_i ψ − h_i) = (E_0 − E_∞)ψ − Σh_i
        let r = (e0 - self.e_inf_pa) * self.psi - self.sum_h;
        let psi0 = (r / e0).max(0.0);
        if self.psi <= psi0 {
            return 0.0;
        }
        let d = self.delta_mat_m;
        let d0 = (psi0 * psi0).cbrt();
        self.a_geom * (e0 * 0.4 * (d * d * d.sqrt() - d0 * d0 * d0.sqrt()) - r * (d - d0))
    }

    /// Advance by `dt_s` to the geometric overlap `overlap_m` (> 0 when the sphere's
    /// undeformed surface penetrates the partner). Unconditionally stable for any τ_i/Δt.
    ///
    /// # Panics
    /// Never; a non-positive or non-finite `dt_s` leaves the state unchanged and returns
    /// the current force.
    pub fn step(&mut self, overlap_m: f64, dt_s: f64) -> ViscoStep {
        if !(dt_s.is_finite() && dt_s > 0.0 && overlap_m.is_finite()) {
            return ViscoStep {
                force_n: self.force_n,
                touching: self.force_n > 0.0,
                work_j: 0.0,
                dissipated_j: 0.0,
            };
        }
        self.set_dt(dt_s);
        let u0 = self.energy_j;
        let f0 = self.force_n;
        let psi_old = self.psi;
        let hist: f64 = self.decay.iter().zip(&self.h).map(|(d, h)| d * h).sum();
        let psi_trial = if overlap_m > 0.0 {
            overlap_m * overlap_m.sqrt()
        } else {
            0.0
        };
        // Indentation at which the force would vanish (free recovery), from
        // E_∞ψ + hist + K(ψ − ψ_old) = 0.
        let k = self.e_inf_pa + self.gain_sum;
        let psi_free = ((self.gain_sum * psi_old - hist) / k).max(0.0);
        let touching = overlap_m > 0.0 && psi_trial >= psi_free;
        let psi_new = psi_trial.max(psi_free);
        let dpsi = psi_new - psi_old;
        let mut sum_h = 0.0;
        for i in 0..self.h.len() {
            self.h[i] = self.decay[i] * self.h[i] + self.gain[i] * dpsi;
            sum_h += self.h[i];
        }
        self.sum_h = sum_h;
        self.psi = psi_new;
        self.delta_mat_m = if touching {
            overlap_m
        } else {
            (psi_new * psi_new).cbrt()
        };
        let f = (self.a_geom * (self.e_inf_pa * psi_new + sum_h)).max(0.0);
        let f = if touching { f } else { 0.0 };
        self.force_n = f;
        let work = 0.5 * (f0 + f) * (overlap_m - self.delta_geo_m);
        self.delta_geo_m = overlap_m;
        let u1 = self.recoverable_energy();
        self.energy_j = u1;
        ViscoStep {
            force_n: f,
            touching,
            work_j: work,
            dissipated_j: work - (u1 - u0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::hertz::Hertz;

    #[test]
    fn elastic_series_is_hertz_and_conservative() {
        // No arms: the contact is the elastic Hertz law of eq 5-4 exactly.
        let mut c =
            PronyHertz::from_arms(5.0e6, &[], 0.4, 7.55e-3, Pairing::SphereRigidPlate).unwrap();
        let h = Hertz::sphere_plate(7.55e-3, 5.0e6, 0.4, f64::INFINITY, 0.0).unwrap();
        let mut diss = 0.0;
        for i in 0..=2000 {
            let d = 4e-4 * (std::f64::consts::PI * i as f64 / 2000.0).sin();
            let s = c.step(d, 1e-6);
            assert!((s.force_n - h.force(d)).abs() <= 1e-12 * h.force(4e-4));
            diss += s.dissipated_j;
        }
        assert!(diss.abs() < 1e-6 * h.stored_energy(4e-4));
    }

    #[test]
    fn constant_indentation_relaxes_like_eq_3_15() {
        // Analytic: a step indentation ψ₀ held gives F(t) = A ψ₀ E(t) (eq 3-15), whatever
        // Δt/τ — including τ far below Δt. The ramp takes one step, so the response is
        // exact for the linear ramp; after it the decay is exact.
        let arms = [(3.0e8, 1e-10), (2.0e7, 1e-4), (1.0e6, 1e-2)];
        let e_inf = 2.0e6;
        let mut c =
            PronyHertz::from_arms(e_inf, &arms, 0.4, 7.5e-3, Pairing::SphereRigidPlate).unwrap();
        let dt = 1e-6;
        let d: f64 = 2e-4;
        let psi = d * d.sqrt();
        let a = 4.0 / 3.0 * 7.5e-3f64.sqrt() / (1.0 - 0.16);
        c.step(d, dt);
        let mut t = 0.0;
        for _ in 0..5000 {
            let s = c.step(d, dt);
            t += dt;
            // Exact response to a linear ramp over [−dt, 0] then hold, at time t after it.
            let exact: f64 = a
                * psi
                * (e_inf
                    + arms
                        .iter()
                        .map(|&(e, tau)| {
                            e * tau / dt * (1.0 - (-dt / tau).exp()) * (-t / tau).exp()
                        })
                        .sum::<f64>());
            assert!((s.force_n - exact).abs() <= 1e-10 * exact, "t={t}");
        }
    }
}
