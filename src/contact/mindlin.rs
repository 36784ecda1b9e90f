//! Mindlin–Deresiewicz tangential contact under constant normal force (thesis section 5.3,
//! eq 5-14..5-17), with the Masing (Mindlin–Deresiewicz) unloading/reloading rule so a
//! tangential cycle below gross slip dissipates energy by micro-slip.
//!
//! The formulas are the thesis's per-sphere forms (G, ν of the sphere material, a the
//! contact radius of eq 5-7): F_x = μF_z[1 − (1 − 16Gax/(3(2−ν)μF_z))^{3/2}] (eq 5-14),
//! k_s = 8Ga/(2−ν)·(1 − F_x/μF_z)^{1/3} (eq 5-15), k_s0 = 8Ga/(2−ν) (eq 5-16). With
//! k_n = 4E*a (eq 5-8) and G = E/(2(1+ν)) (eq 5-13) these give
//! k_s0/k_n = 2(1−ν)/(2−ν) (eq 5-17), independent of size and load.
//!
//! Left out: varying normal force during tangential loading (the full Mindlin–Deresiewicz
//! load-history catalogue), torsion and rolling resistance.

use crate::error::{Error, Result};

/// Initial (zero-shear-force) shear stiffness per sphere, eq 5-16: k_s0 = 8Ga/(2−ν).
pub fn initial_shear_stiffness(g_pa: f64, a_m: f64, nu: f64) -> f64 {
    8.0 * g_pa * a_m / (2.0 - nu)
}

/// Ratio k_s0/k_n of initial shear to normal stiffness, eq 5-17: 2(1−ν)/(2−ν).
pub fn shear_to_normal_stiffness_ratio(nu: f64) -> f64 {
    2.0 * (1.0 - nu) / (2.0 - nu)
}

/// Mindlin's monotonic loading curve with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mindlin {
    /// Shear modulus G of the sphere material (Pa).
    pub g_pa: f64,
    /// Poisson ratio ν.
    pub nu: f64,
    /// Contact radius a (m), eq 5-7.
    pub a_m: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Normal force F_z (N), held constant.
    pub f_z_n: f64,
}

impl Mindlin {
    /// A Mindlin contact; every parameter must be finite, G, a, μ, F_z positive and
    /// −1 < ν < 0.5.
    pub fn new(g_pa: f64, nu: f64, a_m: f64, mu: f64, f_z_n: f64) -> Result<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(g_pa) && ok(a_m) && ok(mu) && ok(f_z_n)) {
            return Err(Error::Invalid(format!(
                "Mindlin contact: G, a, μ and F_z must be positive and finite \
                 (got G = {g_pa} Pa, a = {a_m} m, μ = {mu}, F_z = {f_z_n} N)"
            )));
        }
        if !(nu > -1.0 && nu < 0.5) {
            return Err(Error::Invalid(format!(
                "Mindlin contact: Poisson ratio must lie in (−1, 0.5), got {nu}"
            )));
        }
        Ok(Self {
            g_pa,
            nu,
            a_m,
            mu,
            f_z_n,
        })
    }

    /// Coulomb limit μF_z (N).
    pub fn slip_force(&self) -> f64 {
        self.mu * self.f_z_n
    }

    /// Initial stiffness, eq 5-16.
    pub fn initial_stiffness(&self) -> f64 {
        initial_shear_stiffness(self.g_pa, self.a_m, self.nu)
    }

    /// Tangential displacement at which gross slip starts: 3(2−ν)μF_z/(16Ga).
    pub fn slip_displacement(&self) -> f64 {
        3.0 * (2.0 - self.nu) * self.slip_force() / (16.0 * self.g_pa * self.a_m)
    }

    /// Virgin loading force for tangential displacement x ≥ 0 (eq 5-14), odd in x, capped
    /// at μF_z beyond the slip displacement.
    pub fn force(&self, x_m: f64) -> f64 {
        let s = x_m.signum();
        let r = (x_m.abs() / self.slip_displacement()).min(1.0);
        s * self.slip_force() * (1.0 - (1.0 - r).powf(1.5))
    }

    /// Tangent stiffness at tangential force F_x (eq 5-15); zero at gross slip.
    pub fn stiffness_at_force(&self, f_x_n: f64) -> f64 {
        let r = (f_x_n.abs() / self.slip_force()).min(1.0);
        self.initial_stiffness() * (1.0 - r).cbrt()
    }

    /// Force on the Masing (Mindlin–Deresiewicz) branch that leaves the turning point
    /// (x*, F*) towards displacement x: F = F* − 2 f((x* − x)/2), f the virgin curve.
    pub fn branch_force(&self, turn_x_m: f64, turn_f_n: f64, x_m: f64) -> f64 {
        let f = turn_f_n - 2.0 * self.force((turn_x_m - x_m) / 2.0);
        f.clamp(-self.slip_force(), self.slip_force())
    }

    /// Energy dissipated per full cycle of tangential displacement ±x_amp (Masing loop
    /// area), in closed form: integrating the Masing branches of eq 5-14 analytically,
    /// with Q* = f(x_amp) and L = μF_z,
    /// ΔW = 9L²(2−ν)/(10Ga)·[1 − (1−Q*/L)^{5/3} − (5Q*/6L)(1 + (1−Q*/L)^{2/3})]
    /// (the bracket of Johnson, *Contact Mechanics* 1985, eq 7.60).
    pub fn cycle_dissipation(&self, x_amp_m: f64) -> f64 {
        let l = self.slip_force();
        let q = self.force(x_amp_m.abs());
        let u = 1.0 - q / l;
        9.0 * l * l * (2.0 - self.nu) / (10.0 * self.g_pa * self.a_m)
            * (1.0 - u.powf(5.0 / 3.0) - 5.0 * q / (6.0 * l) * (1.0 + u.powf(2.0 / 3.0)))
    }
}

/// A stateful Mindlin–Deresiewicz tangential spring under constant normal force: follows
/// the virgin curve, then Masing branches at every reversal; reports the work it
/// dissipated in each step.
///
/// Dissipated work per step = work done on the spring (trapezoidal F̄·Δx) minus the change
/// of stored energy, where the stored energy is the area under the current branch back to
/// zero force (Masing unloading); over a closed cycle it sums to the loop area.
#[derive(Debug, Clone, PartialEq)]
pub struct MindlinSpring {
    law: Mindlin,
    x_m: f64,
    f_n: f64,
    turn: Option<(f64, f64)>,
    last_dir: f64,
    envelope_m: f64,
}

impl MindlinSpring {
    /// A fresh spring at zero displacement.
    pub fn new(law: Mindlin) -> Self {
        Self {
            law,
            x_m: 0.0,
            f_n: 0.0,
            turn: None,
            last_dir: 0.0,
            envelope_m: 0.0,
        }
    }

    /// Current tangential force (N).
    pub fn force(&self) -> f64 {
        self.f_n
    }

    /// Move to displacement `x_m`; returns the new force and the work dissipated in the
    /// step (J). The work done on the spring is integrated exactly along the branch
    /// (Simpson, fine sub-steps), so the dissipated share is the loop area to quadrature
    /// accuracy.
    pub fn step_to(&mut self, x_m: f64) -> (f64, f64) {
        let dx = x_m - self.x_m;
        if dx == 0.0 {
            return (self.f_n, 0.0);
        }
        let dir = dx.signum();
        if self.last_dir != 0.0 && dir != self.last_dir {
            self.turn = Some((self.x_m, self.f_n));
        }
        self.last_dir = dir;
        // Past the largest excursion so far the spring is back on the virgin curve
        // (Masing's extended rule: a branch that meets the skeleton follows it).
        if x_m.abs() >= self.envelope_m && x_m * dir > 0.0 {
            self.turn = None;
            self.envelope_m = x_m.abs();
        }
        let branch = |x: f64| match self.turn {
            None => self.law.force(x),
            Some((tx, tf)) => self.law.branch_force(tx, tf, x),
        };
        // Work done on the spring along the branch (Simpson on 16 panels).
        let n = 16;
        let h = dx / n as f64;
        let mut w = branch(self.x_m) + branch(x_m);
        for i in 1..n {
            let c = if i % 2 == 1 { 4.0 } else { 2.0 };
            w += c * branch(self.x_m + i as f64 * h);
        }
        let work = w * h / 3.0;
        let u0 = self.stored_energy();
        let f_new = branch(x_m);
        self.x_m = x_m;
        self.f_n = f_new;
        let u1 = self.stored_energy();
        (f_new, work - (u1 - u0))
    }

    /// Energy recoverable by Masing unloading from the current state to zero force (J).
    pub fn stored_energy(&self) -> f64 {
        let f = self.f_n;
        if f == 0.0 {
            return 0.0;
        }
        // Unloading branch from (x, f): F(x − s) = f − 2 f_v(s/2) sign(f); integrate over s
        // until F = 0, i.e. f_v(s/2) = |f|/2.
        let half = f.abs() / 2.0;
        let l = self.law.slip_force();
        let r = 1.0 - (1.0 - half / l).powf(2.0 / 3.0);
        let s_end = 2.0 * r * self.law.slip_displacement();
        let n = 64;
        let h = s_end / n as f64;
        let g = |s: f64| f.abs() - 2.0 * self.law.force(s / 2.0);
        let mut acc = g(0.0) + g(s_end);
        for i in 1..n {
            let c = if i % 2 == 1 { 4.0 } else { 2.0 };
            acc += c * g(i as f64 * h);
        }
        acc * h / 3.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_5_17_ratio_from_eq_5_8_and_5_16() {
        // Analytic: with G = E/(2(1+ν)) (eq 5-13) and E* = E/(2(1−ν²)) for identical
        // spheres (eq 5-5), 8Ga/(2−ν) ÷ 4E*a must equal 2(1−ν)/(2−ν) for every ν, E, a.
        for &nu in &[0.0, 0.2, 0.3, 0.4, 0.45, 0.499] {
            let e = 3.7e6;
            let a = 1.3e-3;
            let g = e / (2.0 * (1.0 + nu));
            let e_star = e / (2.0 * (1.0 - nu * nu));
            let kn = 4.0 * e_star * a;
            let ks0 = initial_shear_stiffness(g, a, nu);
            assert!((ks0 / kn - shear_to_normal_stiffness_ratio(nu)).abs() < 1e-14);
        }
    }

    #[test]
    fn eq_5_15_is_derivative_of_eq_5_14() {
        let m = Mindlin::new(1.2e6, 0.4, 1.0e-3, 0.8, 2.0).unwrap();
        for &r in &[0.0, 0.2, 0.5, 0.9] {
            let x = r * m.slip_displacement();
            let eps = 1e-6 * m.slip_displacement();
            let num = (m.force(x + eps) - m.force(x - eps)) / (2.0 * eps);
            let k = m.stiffness_at_force(m.force(x));
            assert!((num - k).abs() < 1e-4 * m.initial_stiffness(), "x = {x}");
        }
        assert_eq!(m.force(2.0 * m.slip_displacement()), m.slip_force());
    }

    #[test]
    fn masing_loop_area_matches_closed_form() {
        // Numerical loop area of the stepped spring against the analytic Masing integral.
        let m = Mindlin::new(1.2e6, 0.4, 1.0e-3, 0.8, 2.0).unwrap();
        for &r in &[0.1, 0.5, 0.95] {
            let amp = r * m.slip_displacement();
            let mut s = MindlinSpring::new(m);
            let n = 400;
            let mut w_cycle = 0.0;
            for cycle in 0..3 {
                let mut w = 0.0;
                for i in 1..=n {
                    let ph = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                    w += s.step_to(amp * ph.sin()).1;
                }
                if cycle == 2 {
                    w_cycle = w;
                }
            }
            let exact = m.cycle_dissipation(amp);
            assert!(
                (w_cycle - exact).abs() < 1e-6 * exact,
                "r={r}: {w_cycle} vs {exact}"
            );
        }
    }

    #[test]
    fn reloading_past_the_old_extreme_rejoins_the_virgin_curve() {
        // Masing's extended rule: after a partial unload, loading beyond the earlier
        // excursion follows eq 5-14 again.
        let m = Mindlin::new(1.2e6, 0.4, 1.0e-3, 0.8, 2.0).unwrap();
        let xs = m.slip_displacement();
        let mut s = MindlinSpring::new(m);
        for i in 1..=100 {
            s.step_to(0.3 * xs * i as f64 / 100.0);
        }
        for i in (0..100).rev() {
            s.step_to(0.3 * xs * i as f64 / 100.0);
        }
        assert!(s.force() < m.force(0.3 * xs));
        for i in 1..=200 {
            s.step_to(0.6 * xs * i as f64 / 200.0);
        }
        assert!((s.force() - m.force(0.6 * xs)).abs() < 1e-12 * m.slip_force());
    }
}
