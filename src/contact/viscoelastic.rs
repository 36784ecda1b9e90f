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
use serde::{Deserialize, Serialize};

/// Which bodies the viscoelastic contact joins (sets κ, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairing {
    /// A viscoelastic sphere on a rigid plate: κ = 1/(1 − ν²), R* = R.
    SphereRigidPlate,
    /// Two identical viscoelastic spheres: κ = 1/(2(1 − ν²)), R* = R/2.
    IdenticalSpheres,
}

/// The hereditary state of a Prony contact besides its arms: ψ = δ^{3/2} of the material
/// indentation, the indentations, the force, the recoverable energy and Σh_i.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PronyScalars {
    /// ψ = δ_mat^{3/2}, m^{3/2}.
    pub psi: f64,
    /// Material indentation, m (the overlap while touching, the recovering dent after; a
    /// DEM contact that is open keeps ψ only and leaves this as it last was).
    pub delta_mat_m: f64,
    /// Geometric overlap at the last step, m.
    pub delta_geo_m: f64,
    /// Normal force, N.
    pub force_n: f64,
    /// Recoverable energy U, J (module docs).
    pub energy_j: f64,
    /// Σ h_i, Pa·m^{3/2}.
    pub sum_h: f64,
}

/// Per-step factors of the arms (E_i, τ_i) at step Δt: decay e^{−Δt/τ_i} and gain
/// E_i τ_i/Δt (1 − e^{−Δt/τ_i}); returns Σ gain.
fn arm_factors(e: &[f64], tau: &[f64], dt_s: f64, decay: &mut [f64], gain: &mut [f64]) -> f64 {
    let mut gain_sum = 0.0;
    for i in 0..e.len() {
        let x = dt_s / tau[i];
        let one_minus = -(-x).exp_m1(); // 1 − e^{−x}, accurate for small x
        decay[i] = (-x).exp();
        // τ/Δt (1 − e^{−Δt/τ}) → 1 as τ/Δt → ∞ and → τ/Δt as τ/Δt → 0.
        gain[i] = e[i] * if x > 0.0 { one_minus / x } else { 1.0 };
        gain_sum += gain[i];
    }
    gain_sum
}

/// What one step of a Prony contact reads: the series' moduli, the contact's geometry
/// factor A and the arms' factors at the step.
struct StepFactors<'a> {
    e_inf_pa: f64,
    e0_pa: f64,
    a_geom: f64,
    decay: &'a [f64],
    gain: &'a [f64],
    gain_sum: f64,
}

/// Recoverable (glassy-unloading) energy of state `st` (J); see module docs.
fn recoverable(e0: f64, e_inf: f64, a_geom: f64, st: &PronyScalars) -> f64 {
    // R = Σ(E_i ψ − h_i) = (E_0 − E_∞)ψ − Σh_i
    let r = (e0 - e_inf) * st.psi - st.sum_h;
    let psi0 = (r / e0).max(0.0);
    if st.psi <= psi0 {
        return 0.0;
    }
    let d = st.delta_mat_m;
    let d0 = (psi0 * psi0).cbrt();
    a_geom * (e0 * 0.4 * (d * d * d.sqrt() - d0 * d0 * d0.sqrt()) - r * (d - d0))
}

/// One step of the exact exponential update to geometric overlap `overlap_m` (module
/// docs): arms `h`, scalars `st`. The one implementation behind [`PronyHertz`] (drop test)
/// and [`PronyNormal`] (DEM). While the sphere is off the surface (free recovery) the force
/// is zero and so is the recoverable energy U (nothing to return on unloading to zero
/// force); the dent's depth δ = ψ^{2/3} is then computed only when `dent` asks for it (a
/// cube root: the DEM's open contacts, which only need ψ, leave δ as it was).
///
/// Always inlined, so that the DEM's force pass compiles it into each of its instruction-set
/// copies (`dem::isa`); left to the compiler it stayed a call of the baseline copy, 27 % of
/// a profile of the Hertz–Mindlin and Prony–Hertz benches run together (README, contact laws
/// in the DEM).
#[inline(always)]
fn advance(
    f: &StepFactors<'_>,
    h: &mut [f64],
    st: &mut PronyScalars,
    overlap_m: f64,
    dent: bool,
) -> ViscoStep {
    let u0 = st.energy_j;
    let f0 = st.force_n;
    let psi_old = st.psi;
    let hist: f64 = f.decay.iter().zip(h.iter()).map(|(d, h)| d * h).sum();
    let psi_trial = if overlap_m > 0.0 {
        overlap_m * overlap_m.sqrt()
    } else {
        0.0
    };
    // Indentation at which the force would vanish (free recovery), from
    // E_∞ψ + hist + K(ψ − ψ_old) = 0.
    let k = f.e_inf_pa + f.gain_sum;
    let psi_free = ((f.gain_sum * psi_old - hist) / k).max(0.0);
    let touching = overlap_m > 0.0 && psi_trial >= psi_free;
    let psi_new = psi_trial.max(psi_free);
    let dpsi = psi_new - psi_old;
    let mut sum_h = 0.0;
    for ((h, d), g) in h.iter_mut().zip(f.decay).zip(f.gain) {
        *h = d * *h + g * dpsi;
        sum_h += *h;
    }
    st.sum_h = sum_h;
    st.psi = psi_new;
    if touching {
        st.delta_mat_m = overlap_m;
    } else if dent {
        st.delta_mat_m = (psi_new * psi_new).cbrt();
    }
    let force = (f.a_geom * (f.e_inf_pa * psi_new + sum_h)).max(0.0);
    let force = if touching { force } else { 0.0 };
    st.force_n = force;
    let work = 0.5 * (f0 + force) * (overlap_m - st.delta_geo_m);
    st.delta_geo_m = overlap_m;
    let u1 = if touching {
        recoverable(f.e0_pa, f.e_inf_pa, f.a_geom, st)
    } else {
        0.0
    };
    st.energy_j = u1;
    ViscoStep {
        force_n: force,
        touching,
        work_j: work,
        dissipated_j: work - (u1 - u0),
    }
}

/// Check a series' arms and moduli (shared by both contact forms).
fn check_series(e_inf_pa: f64, arms: &[(f64, f64)], nu: f64) -> Result<f64> {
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
    Ok(e0)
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
    st: PronyScalars,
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
        let e0 = check_series(e_inf_pa, arms, nu)?;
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
            st: PronyScalars::default(),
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
        self.st.force_n
    }

    /// Current material indentation δ (m): the overlap while touching, the recovering
    /// dent while separated.
    pub fn indentation_m(&self) -> f64 {
        self.st.delta_mat_m
    }

    /// Forget all history (a fresh, relaxed contact).
    pub fn reset(&mut self) {
        self.h.iter_mut().for_each(|v| *v = 0.0);
        self.st = PronyScalars::default();
    }

    fn set_dt(&mut self, dt_s: f64) {
        if dt_s == self.dt_s {
            return;
        }
        self.dt_s = dt_s;
        self.gain_sum = arm_factors(
            &self.arms_e_pa,
            &self.arms_tau_s,
            dt_s,
            &mut self.decay,
            &mut self.gain,
        );
    }

    /// Recoverable (glassy-unloading) energy at the current state (J); see module docs.
    pub fn recoverable_energy(&self) -> f64 {
        recoverable(self.e0_pa, self.e_inf_pa, self.a_geom, &self.st)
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
                force_n: self.st.force_n,
                touching: self.st.force_n > 0.0,
                work_j: 0.0,
                dissipated_j: 0.0,
            };
        }
        self.set_dt(dt_s);
        let f = StepFactors {
            e_inf_pa: self.e_inf_pa,
            e0_pa: self.e0_pa,
            a_geom: self.a_geom,
            decay: &self.decay,
            gain: &self.gain,
            gain_sum: self.gain_sum,
        };
        advance(&f, &mut self.h, &mut self.st, overlap_m, true)
    }
}

/// An open DEM contact whose dent is shallower than this (m) has recovered: its memory is
/// dropped and the pair costs no more than any open pair (a hundredth of an atomic
/// spacing: no force a re-contact could feel).
pub const DENT_FORGET_M: f64 = 1e-12;

/// [`DENT_FORGET_M`]^{3/2}, the ψ it stands for (m^{3/2}).
const DENT_FORGET_PSI: f64 = 1e-18;

/// Most Prony arms a DEM contact carries: its state is a fixed-size array, so the contact
/// table stays flat (the thesis's series have 20 terms; the materials fit defaults to 20).
pub const DEM_MAX_ARMS: usize = 32;

/// The Prony-series viscoelastic Hertz contact as the normal part of a DEM contact law
/// ([`crate::contact::law::NormalLaw`]): the same update as [`PronyHertz`] (one
/// implementation, `advance`), with the series in fixed-size arrays and the per-step
/// factors cached for the world's step ([`crate::contact::law::NormalLaw::prepare`]).
///
/// In the engine: the whole hereditary force is reported as `elastic_n` (it is what the
/// Coulomb limit takes) and no dashpot force is returned; the law books its own
/// dissipation (work − ΔU per step, module docs) as normal viscous work. The ledger's
/// stored energy is the staggered form of [`crate::contact::hertz_mindlin::StaggeredSpring`] less that dissipation, so its
/// change is exactly the work the leapfrog does on the contact; it differs from U by a
/// half-step boundary term. A contact that opens keeps its memory: the dent it leaves
/// recovers at zero force, step by step while the pair stays in the neighbour list
/// ([`crate::contact::law::NormalLaw::recover`], the drop test's free recovery), and a sphere that comes back
/// before the dent has recovered feels no force until it is pressed deeper than the dent,
/// then the stiffer, still-relaxing material. The memory is dropped once the dent is
/// shallower than [`DENT_FORGET_M`], or when the pair leaves the neighbour list (its
/// spheres more than the Verlet skin apart). A bed built on a checkpoint packed under another law
/// starts with every contact fully relaxed at its overlap ([`crate::contact::law::NormalLaw::settled`]).
///
/// Its stiffness for the time-step limit is the step's own incremental one,
/// 1.5 A (E_∞ + Σ gain_i) √δ (the glassy E_0 before a step is fixed): arms much faster
/// than the step act as dashpots E_i τ_i, arms much slower as springs E_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PronyNormal {
    e_inf_pa: f64,
    e0_pa: f64,
    arms: usize,
    e_pa: [f64; DEM_MAX_ARMS],
    tau_s: [f64; DEM_MAX_ARMS],
    kappa: f64,
    dt_s: f64,
    decay: [f64; DEM_MAX_ARMS],
    gain: [f64; DEM_MAX_ARMS],
    gain_sum: f64,
}

/// Per-contact constants of a DEM Prony contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PronyCoeffs {
    /// A = 4/3 √R* κ (module docs), m^{1/2}.
    pub a_geom: f64,
    /// Effective radius R*, m.
    pub r_star_m: f64,
}

/// Memory of a DEM Prony contact.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PronyState {
    /// The arms' states h_i (the first `arms` are used), Pa·m^{3/2}.
    pub h: [f64; DEM_MAX_ARMS],
    /// Indentation, force and energy.
    pub scalars: PronyScalars,
    /// The ledger's staggered energy.
    pub booked: crate::contact::hertz_mindlin::StaggeredSpring,
}

impl PronyNormal {
    /// The normal law of one pair type from `series` (at the scene's temperature), the
    /// Poisson ratio, and the partner: another sphere of the same material (`wall = false`,
    /// κ = 1/(2(1 − ν²))) or a rigid wall (κ = 1/(1 − ν²)); R* comes from the bodies.
    pub fn new(series: &PronySeries, nu: f64, wall: bool) -> Result<Self> {
        check_series(series.e_inf(), &series.arms(), nu)?;
        let kappa = if wall {
            1.0 / (1.0 - nu * nu)
        } else {
            1.0 / (2.0 * (1.0 - nu * nu))
        };
        Self::with_factor(series, kappa)
    }

    /// The normal law between spheres of two materials from their contact series `e_star`
    /// = E*(t), the series of 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂
    /// ([`crate::material::prony::in_series`], eq 5-5): κ = 1.
    pub fn of_contact_series(e_star: &PronySeries) -> Result<Self> {
        check_series(e_star.e_inf(), &e_star.arms(), 0.0)?;
        Self::with_factor(e_star, 1.0)
    }

    fn with_factor(series: &PronySeries, kappa: f64) -> Result<Self> {
        let arms = series.arms();
        if arms.len() > DEM_MAX_ARMS {
            return Err(Error::Invalid(format!(
                "viscoelastic DEM contact: the series has {} Prony terms, at most {DEM_MAX_ARMS} \
                 are supported (refit with fewer terms, e.g. `terms = 20`)",
                arms.len()
            )));
        }
        let mut e_pa = [0.0; DEM_MAX_ARMS];
        let mut tau_s = [1.0; DEM_MAX_ARMS];
        for (i, &(e, tau)) in arms.iter().enumerate() {
            e_pa[i] = e;
            tau_s[i] = tau;
        }
        Ok(Self {
            e_inf_pa: series.e_inf(),
            e0_pa: series.e0(),
            arms: arms.len(),
            e_pa,
            tau_s,
            kappa,
            dt_s: f64::NAN,
            decay: [0.0; DEM_MAX_ARMS],
            gain: [0.0; DEM_MAX_ARMS],
            gain_sum: 0.0,
        })
    }

    /// Number of Prony arms.
    pub fn arms(&self) -> usize {
        self.arms
    }

    /// E_∞ + Σ gain_i at the prepared step (E_0 before one is fixed), Pa.
    pub fn step_modulus_pa(&self) -> f64 {
        if self.dt_s.is_nan() {
            self.e0_pa
        } else {
            self.e_inf_pa + self.gain_sum
        }
    }

    /// A step of an open contact (δ ≤ 0: free recovery), its dissipation booked.
    #[inline]
    fn run_open(
        &self,
        c: &PronyCoeffs,
        s: &mut PronyState,
        overlap_m: f64,
        dt_s: f64,
        dissipated: &mut crate::contact::law::Dissipation,
    ) -> ViscoStep {
        let v = self.run(c, s, overlap_m, dt_s, false);
        dissipated.normal_viscous_j += v.dissipated_j;
        v
    }

    /// After the contact opened: the ledger's staggered energy starts again from a contact
    /// known to be apart, the memory is kept while the dent recovers and dropped after.
    #[inline(always)]
    fn release(&self, s: &mut PronyState) {
        use crate::contact::law::NormalLaw;
        if self.remembers(s) {
            s.booked = Default::default();
            s.booked.delta_prev = 0.0;
        } else {
            self.apart(s);
        }
    }

    /// The per-step factors at `dt_s` (cached by [`NormalLaw::prepare`]).
    fn set_factors(&mut self, dt_s: f64) {
        let n = self.arms;
        self.gain_sum = arm_factors(
            &self.e_pa[..n],
            &self.tau_s[..n],
            dt_s,
            &mut self.decay[..n],
            &mut self.gain[..n],
        );
        self.dt_s = dt_s;
    }

    /// One step ([`advance`]; `dent`: keep the recovering dent's depth δ up to date).
    #[inline(always)]
    fn run(
        &self,
        c: &PronyCoeffs,
        s: &mut PronyState,
        overlap_m: f64,
        dt_s: f64,
        dent: bool,
    ) -> ViscoStep {
        if dt_s != self.dt_s {
            // Another step than the prepared one: the same factors, computed now.
            let mut other = *self;
            other.set_factors(dt_s);
            return other.run_prepared(c, s, overlap_m, dent);
        }
        self.run_prepared(c, s, overlap_m, dent)
    }

    #[inline(always)]
    fn run_prepared(
        &self,
        c: &PronyCoeffs,
        s: &mut PronyState,
        overlap_m: f64,
        dent: bool,
    ) -> ViscoStep {
        let n = self.arms;
        let f = StepFactors {
            e_inf_pa: self.e_inf_pa,
            e0_pa: self.e0_pa,
            a_geom: c.a_geom,
            decay: &self.decay[..n],
            gain: &self.gain[..n],
            gain_sum: self.gain_sum,
        };
        advance(&f, &mut s.h[..n], &mut s.scalars, overlap_m, dent)
    }
}

impl crate::contact::law::NormalLaw for PronyNormal {
    type Coeffs = PronyCoeffs;
    type State = PronyState;

    fn coefficients(&self, bodies: &crate::contact::law::Bodies) -> PronyCoeffs {
        let r_star = bodies.effective_radius();
        PronyCoeffs {
            a_geom: 4.0 / 3.0 * r_star.sqrt() * self.kappa,
            r_star_m: r_star,
        }
    }

    #[inline(always)]
    fn step(
        &self,
        c: &PronyCoeffs,
        s: &mut PronyState,
        overlap_m: f64,
        _overlap_rate_m_s: f64,
        dt_s: f64,
        dissipated: &mut crate::contact::law::Dissipation,
    ) -> crate::contact::law::NormalStep {
        // A touching step keeps δ (the Mindlin part's contact radius reads it).
        let v = self.run(c, s, overlap_m, dt_s, true);
        dissipated.normal_viscous_j += v.dissipated_j;
        let stored_j = s
            .booked
            .book(overlap_m, v.force_n, s.scalars.energy_j, v.dissipated_j);
        crate::contact::law::NormalStep {
            force_n: v.force_n,
            elastic_n: v.force_n,
            damping_n: 0.0,
            stored_j,
            contact_radius_m: (c.r_star_m * s.scalars.delta_mat_m).sqrt(),
        }
    }

    /// The last step at δ ≤ 0 (its work booked): the sphere leaves the dent, which goes on
    /// recovering at zero force (`recover`, below) while the pair stays listed.
    fn separate(
        &self,
        c: &PronyCoeffs,
        s: &mut PronyState,
        overlap_m: f64,
        dt_s: f64,
        dissipated: &mut crate::contact::law::Dissipation,
    ) -> f64 {
        let v = self.run_open(c, s, overlap_m, dt_s, dissipated);
        let e = if s.booked.delta_prev.is_nan() {
            0.0
        } else {
            s.booked
                .book(overlap_m, 0.0, s.scalars.energy_j, v.dissipated_j)
        };
        self.release(s);
        e
    }

    #[inline(always)]
    fn apart(&self, s: &mut PronyState) {
        if s.scalars != PronyScalars::default() || s.booked.delta_prev != 0.0 {
            *s = PronyState::default();
            s.booked.delta_prev = 0.0;
        }
    }

    /// A dent deeper than [`DENT_FORGET_M`] (ψ above its 3/2 power) is still recovering.
    #[inline(always)]
    fn remembers(&self, s: &PronyState) -> bool {
        s.scalars.psi > DENT_FORGET_PSI
    }

    /// Free recovery at zero force (module docs): the arms relax, the dent ψ follows
    /// E_∞ψ + Σh_i = 0 (for one arm ψ ∝ exp(−t E_∞/(τ E_0))). No work is done on the open
    /// contact and its recoverable energy stays zero, so it books nothing. The geometric
    /// overlap is held at 0, so a sphere that comes back starts its work trapezoid at the
    /// undeformed surface, as a fresh contact does. The state's δ is not updated (only ψ is
    /// kept: δ = ψ^{2/3}); the next touching step sets it.
    #[inline]
    fn recover(
        &self,
        c: &PronyCoeffs,
        s: &mut PronyState,
        overlap_m: f64,
        dt_s: f64,
        dissipated: &mut crate::contact::law::Dissipation,
    ) {
        self.run_open(c, s, overlap_m.min(0.0), dt_s, dissipated);
        s.scalars.delta_geo_m = 0.0;
        self.release(s);
    }

    fn stored_energy(&self, c: &PronyCoeffs, s: &PronyState, overlap_m: f64) -> f64 {
        if overlap_m <= 0.0 {
            return 0.0;
        }
        recoverable(self.e0_pa, self.e_inf_pa, c.a_geom, &s.scalars)
    }

    fn stiffness(&self, c: &PronyCoeffs, overlap_m: f64) -> f64 {
        if overlap_m > 0.0 {
            1.5 * c.a_geom * self.step_modulus_pa() * overlap_m.sqrt()
        } else {
            0.0
        }
    }

    fn damping(&self, _c: &PronyCoeffs, _overlap_m: f64) -> f64 {
        0.0
    }

    fn contact_radius(&self, c: &PronyCoeffs, overlap_m: f64) -> f64 {
        (c.r_star_m * overlap_m.max(0.0)).sqrt()
    }

    /// Fully relaxed at δ: every arm's memory zero, the force A E_∞ δ^{3/2} (a bed at rest).
    fn settled(&self, c: &PronyCoeffs, overlap_m: f64) -> PronyState {
        let mut s = PronyState::default();
        if overlap_m > 0.0 {
            let psi = overlap_m * overlap_m.sqrt();
            s.scalars = PronyScalars {
                psi,
                delta_mat_m: overlap_m,
                delta_geo_m: overlap_m,
                force_n: c.a_geom * self.e_inf_pa * psi,
                energy_j: 0.0,
                sum_h: 0.0,
            };
            s.scalars.energy_j = recoverable(self.e0_pa, self.e_inf_pa, c.a_geom, &s.scalars);
        }
        s
    }

    fn prepare(&mut self, dt_s: f64) {
        if dt_s.is_finite() && dt_s > 0.0 && dt_s != self.dt_s {
            self.set_factors(dt_s);
        }
    }
}

/// The Prony-series viscoelastic Hertz normal part × the Mindlin tangential spring.
pub type PronyHertzLaw =
    crate::contact::law::Composite<PronyNormal, crate::contact::hertz_mindlin::MindlinCoulomb>;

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
