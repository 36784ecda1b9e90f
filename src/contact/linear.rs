//! Linear spring–dashpot normal law and incremental shear spring with Coulomb slip (thesis
//! section 6.2.1 and 6.2.3, eq 6-2, 6-7, 6-8, 6-21, 6-29, 6-30), each reporting the work it
//! dissipated in the step, and their composition [`LinearContact`].
//!
//! Sign conventions: the overlap δ > 0 in contact and its rate δ̇ > 0 while closing; the
//! normal force is the repulsive magnitude (≥ 0 unless [`TensionMode::Allow`]). The shear
//! displacement increment Δd_s (eq 6-7) is that of the body the returned shear force acts
//! on, relative to its partner, so the spring force is ΔF_s = −k_s Δd_s (eq 6-8).
//!
//! Dissipation definitions (one each, used everywhere):
//! - normal viscous work = (F_n − k_n δ)·δ̇·Δt: everything the normal force does beyond the
//!   elastic spring (when the damped force is clamped at zero while opening, the clamped
//!   share counts as dissipated, which keeps it positive);
//! - friction work = μF_n × slip increment, the slip increment being the part of the trial
//!   spring displacement the Coulomb limit (eq 6-29/6-30) removes;
//! - shear viscous work = c_s |v_s|² Δt, and zero while sliding (the thesis drops the
//!   viscous shear force at the Coulomb limit).
//!
//! The Coulomb limit uses the elastic normal force k_n δ (as PFC's linear model does).
//! Left out: rolling resistance, rotation of the stored shear force into a new tangent
//! plane (that is the DEM engine's job; this law works in the plane it is given).

use nalgebra::Vector3;

/// Work dissipated by one contact in one step, split by mechanism (J).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Dissipation {
    /// Normal dashpot (and tension clamp) work.
    pub normal_viscous_j: f64,
    /// Shear dashpot work.
    pub shear_viscous_j: f64,
    /// Coulomb slip work.
    pub friction_j: f64,
}

impl Dissipation {
    /// Viscous work, normal + shear.
    pub fn viscous_j(&self) -> f64 {
        self.normal_viscous_j + self.shear_viscous_j
    }
    /// All dissipated work.
    pub fn total_j(&self) -> f64 {
        self.viscous_j() + self.friction_j
    }
}

impl std::ops::AddAssign for Dissipation {
    fn add_assign(&mut self, o: Self) {
        self.normal_viscous_j += o.normal_viscous_j;
        self.shear_viscous_j += o.shear_viscous_j;
        self.friction_j += o.friction_j;
    }
}

/// Whether a damped normal force may turn tensile while a contact opens (PFC's `dp_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TensionMode {
    /// The total normal force is clamped at zero (default).
    #[default]
    Clamp,
    /// The dashpot may pull (force k δ + c δ̇ used as it is).
    Allow,
}

/// Linear normal spring k_n with parallel dashpot c_n (eq 6-2, 6-21).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearNormal {
    /// Normal stiffness k_n (N/m).
    pub k_n_per_m: f64,
    /// Normal damping coefficient c_n (N·s/m).
    pub c_n_s_per_m: f64,
    /// Tension clamp.
    pub tension: TensionMode,
}

/// Result of a normal-law evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NormalStep {
    /// Total normal force (N), repulsive positive.
    pub force_n: f64,
    /// Elastic part (N).
    pub elastic_n: f64,
    /// Work dissipated during the step (J).
    pub dissipated_j: f64,
}

impl LinearNormal {
    /// Force at overlap δ and rate δ̇ held over a step of length `dt_s`; no contact (zero)
    /// for δ ≤ 0.
    pub fn step(&self, overlap_m: f64, overlap_rate_m_s: f64, dt_s: f64) -> NormalStep {
        if overlap_m <= 0.0 {
            return NormalStep::default();
        }
        let fe = self.k_n_per_m * overlap_m;
        let mut f = fe + self.c_n_s_per_m * overlap_rate_m_s;
        if self.tension == TensionMode::Clamp && f < 0.0 {
            f = 0.0;
        }
        NormalStep {
            force_n: f,
            elastic_n: fe,
            dissipated_j: (f - fe) * overlap_rate_m_s * dt_s,
        }
    }

    /// Elastic energy ½k_nδ² (J).
    pub fn stored_energy(&self, overlap_m: f64) -> f64 {
        if overlap_m <= 0.0 {
            0.0
        } else {
            0.5 * self.k_n_per_m * overlap_m * overlap_m
        }
    }
}

/// Result of a shear-law step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearStep {
    /// Total shear force (spring + dashpot) on the body whose displacement was given (N).
    pub force: Vector3<f64>,
    /// Whether the contact slid (Coulomb limit reached) in this step.
    pub sliding: bool,
    /// Coulomb slip work (J).
    pub friction_j: f64,
    /// Shear dashpot work (J).
    pub viscous_j: f64,
}

/// Incremental shear spring k_s with parallel dashpot c_s and Coulomb slider μ
/// (eq 6-7, 6-8, 6-21, 6-29, 6-30). Holds the elastic shear force as its state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombSpring {
    /// Shear stiffness k_s (N/m).
    pub k_s_per_m: f64,
    /// Shear damping coefficient c_s (N·s/m).
    pub c_s_s_per_m: f64,
    /// Friction coefficient μ (≥ 0).
    pub mu: f64,
    /// Stored elastic shear force (N).
    pub spring_force: Vector3<f64>,
}

impl CoulombSpring {
    /// A relaxed spring.
    pub fn new(k_s_per_m: f64, c_s_s_per_m: f64, mu: f64) -> Self {
        Self {
            k_s_per_m,
            c_s_s_per_m,
            mu,
            spring_force: Vector3::zeros(),
        }
    }

    /// Advance by the shear displacement increment `dd_m` (eq 6-7, v_s Δt) at shear
    /// velocity `v_s` under normal force `normal_force_n` (the Coulomb limit μF_n).
    pub fn step(
        &mut self,
        dd_m: Vector3<f64>,
        v_s: Vector3<f64>,
        normal_force_n: f64,
        dt_s: f64,
    ) -> ShearStep {
        let limit = self.mu * normal_force_n.max(0.0);
        let trial = self.spring_force - self.k_s_per_m * dd_m;
        let tn = trial.norm();
        let (sliding, friction_j) = if tn > limit {
            // Eq 6-30: the magnitude is replaced by the limit; the removed spring
            // displacement (tn − limit)/k_s is the slip increment.
            let slip = if self.k_s_per_m > 0.0 {
                (tn - limit) / self.k_s_per_m
            } else {
                dd_m.norm()
            };
            self.spring_force = if tn > 0.0 {
                trial * (limit / tn)
            } else {
                Vector3::zeros()
            };
            (true, limit * slip)
        } else {
            self.spring_force = trial;
            (false, 0.0)
        };
        let (fv, viscous_j) = if sliding {
            (Vector3::zeros(), 0.0)
        } else {
            (
                -self.c_s_s_per_m * v_s,
                self.c_s_s_per_m * v_s.norm_squared() * dt_s,
            )
        };
        ShearStep {
            force: self.spring_force + fv,
            sliding,
            friction_j,
            viscous_j,
        }
    }

    /// Elastic energy |F_s|²/(2k_s) (J).
    pub fn stored_energy(&self) -> f64 {
        if self.k_s_per_m > 0.0 {
            self.spring_force.norm_squared() / (2.0 * self.k_s_per_m)
        } else {
            0.0
        }
    }

    /// Forget the stored shear force (contact broken).
    pub fn reset(&mut self) {
        self.spring_force = Vector3::zeros();
    }
}

/// Result of a composed contact step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStep {
    /// Normal force magnitude (N).
    pub normal_force_n: f64,
    /// Shear force vector (N).
    pub shear_force: Vector3<f64>,
    /// Whether the contact slid.
    pub sliding: bool,
    /// Work dissipated this step, by mechanism.
    pub dissipation: Dissipation,
}

/// Linear spring–dashpot normal × Coulomb shear spring: the thesis's PFC contact (section
/// 6.2.3). The shear spring forgets its force when the contact opens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearContact {
    /// Normal law.
    pub normal: LinearNormal,
    /// Shear law with its state.
    pub shear: CoulombSpring,
}

impl LinearContact {
    /// A contact from its five parameters, tension clamped (the default).
    pub fn new(k_n: f64, c_n: f64, k_s: f64, c_s: f64, mu: f64) -> Self {
        Self {
            normal: LinearNormal {
                k_n_per_m: k_n,
                c_n_s_per_m: c_n,
                tension: TensionMode::Clamp,
            },
            shear: CoulombSpring::new(k_s, c_s, mu),
        }
    }

    /// One step: overlap δ and rate δ̇ at the step's end, shear displacement increment and
    /// shear velocity over the step.
    pub fn step(
        &mut self,
        overlap_m: f64,
        overlap_rate_m_s: f64,
        dd_s_m: Vector3<f64>,
        v_s: Vector3<f64>,
        dt_s: f64,
    ) -> ContactStep {
        if overlap_m <= 0.0 {
            self.shear.reset();
            return ContactStep {
                normal_force_n: 0.0,
                shear_force: Vector3::zeros(),
                sliding: false,
                dissipation: Dissipation::default(),
            };
        }
        let n = self.normal.step(overlap_m, overlap_rate_m_s, dt_s);
        let s = self.shear.step(dd_s_m, v_s, n.elastic_n, dt_s);
        ContactStep {
            normal_force_n: n.force_n,
            shear_force: s.force,
            sliding: s.sliding,
            dissipation: Dissipation {
                normal_viscous_j: n.dissipated_j,
                shear_viscous_j: s.viscous_j,
                friction_j: s.friction_j,
            },
        }
    }

    /// Elastic energy stored in both springs at overlap δ (J).
    pub fn stored_energy(&self, overlap_m: f64) -> f64 {
        self.normal.stored_energy(overlap_m) + self.shear.stored_energy()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coulomb_slip_work_is_limit_times_slip() {
        // Analytic: once at the limit, every further displacement slips: W = μN|Δd|.
        let mut s = CoulombSpring::new(1.0e4, 0.0, 0.5);
        let n = 2.0;
        let dd = Vector3::new(1e-5, 0.0, 0.0);
        let mut w = 0.0;
        for _ in 0..1000 {
            w += s.step(dd, Vector3::zeros(), n, 1e-4).friction_j;
        }
        // Elastic up to μN/k = 1e-4 m, then 1e-2 − 1e-4 m of slip.
        let expect = 0.5 * n * (1000.0 * 1e-5 - 0.5 * n / 1.0e4);
        assert!((w - expect).abs() < 1e-12, "{w} vs {expect}");
        assert!((s.spring_force.x + 1.0).abs() < 1e-12);
    }

    #[test]
    fn clamp_makes_opening_dissipation_positive() {
        let n = LinearNormal {
            k_n_per_m: 1e3,
            c_n_s_per_m: 10.0,
            tension: TensionMode::Clamp,
        };
        let s = n.step(1e-4, -1.0, 1e-5);
        assert_eq!(s.force_n, 0.0);
        assert!(s.dissipated_j > 0.0);
        let a = LinearNormal {
            tension: TensionMode::Allow,
            ..n
        };
        let s = a.step(1e-4, -1.0, 1e-5);
        assert!((s.force_n - (0.1 - 10.0)).abs() < 1e-12);
        assert!((s.dissipated_j - 10.0 * 1e-5).abs() < 1e-15);
    }
}
