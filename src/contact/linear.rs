//! Linear spring–dashpot normal law and incremental shear spring with Coulomb slip (thesis
//! sections 6.2.1 and 6.2.3, eq 6-2, 6-7, 6-8, 6-21, 6-22, 6-23, 6-29, 6-30) — the thesis's
//! PFC contact, [`LinearLaw`] = [`LinearNormal`] × [`CoulombSpring`], the law the DEM
//! engine runs for every contact. Shapes and sign conventions are those of
//! [`crate::contact::law`].
//!
//! Dissipation definitions (one each, used everywhere):
//! - normal viscous work = work of (F_n − k_n δ): everything the normal force does beyond
//!   the elastic spring. When the damped force is clamped at zero while opening
//!   ([`TensionMode::Clamp`]), the dashpot force is whatever cancels the spring, so the
//!   clamped share counts as dissipated, which keeps it positive;
//! - friction work = slip increment Δs · ½(F_s,ₙ₋₁ + F_s,lim), the slip increment being the
//!   part of the trial spring displacement the Coulomb limit (eq 6-29, 6-30) removes,
//!   Δs = (F_s* − F_s,lim)/k_s, and F_s,ₙ₋₁ the stored force before the step: the elastic
//!   energy the slip releases. It is the counterpart of the staggered spring energy below
//!   and keeps the leapfrog ledger closed to O(Δt²); the limited force alone
//!   (|F_s,lim|·|Δs|, PFC's figure) misses the energy released where the limit falls
//!   (unloading, opening) and left a closure error of 1.6e-3 at μ = 1 and 2–3 % at
//!   μ = 100 that did not shrink with Δt. The two agree on steady sliding (F_s,ₙ₋₁ =
//!   F_s,lim) and differ by O(Δt) where sliding starts;
//! - when a contact opens the normal force and hence the Coulomb limit are zero, so the
//!   spring slides back to zero and the same rule books the energy it still held
//!   ([`CoulombSpring`]'s `separate`);
//! - shear viscous work = work of the shear dashpot −c_s v_s, and zero while sliding (the
//!   thesis drops the viscous shear force at the Coulomb limit, section 6.2.3.3).
//!
//! Stored energy (the ledger's definition, exact for the leapfrog of eq 6-12..6-16): the
//! staggered forms ½k_n δₙ₋₁δₙ and F_s,ₙ·F_s,ₙ₋₁/(2k_s), whose step-to-step change equals
//! the spring forces' work at the mid-step velocity; as state functions (ledger reset)
//! ½k_nδ² and |F_s|²/(2k_s).
//!
//! The damping coefficients come from damping ratios per pair type (eq 6-22,
//! c = 2ζ√(k·m_eff), m_eff of eq 6-23: the particle mass against a wall) or are given
//! directly ([`Damping`]). The Coulomb limit uses the elastic normal force k_n δ (as PFC's
//! linear model does). Left out: rolling resistance; the rotation of the stored shear
//! force into a new tangent plane (that is the DEM engine's geometry; this law works in
//! the plane it is given, [`TangentialLaw::transport`]).

use super::lanes::{Lanes, Real, Vec3, LANES};
use super::law::{
    Bodies, Composite, Contact, Dissipation, NormalLaw, NormalStep, TangentialLanes, TangentialLaw,
    TangentialStep,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// Whether a damped normal force may turn tensile while a contact opens (PFC's `dp_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TensionMode {
    /// Default: the total normal force k_n·δ + c_n·δ̇ is clamped at zero (no attraction).
    /// The spring energy still stored when the clamp acts is booked as normal viscous loss.
    #[default]
    Clamp,
    /// The dashpot may pull: the normal force can be tensile while the spheres overlap.
    Allow,
}

/// How a law's dashpot coefficient is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// A damping ratio ζ (eq 6-22): per contact c = 2ζ√(k·m_eff), m_eff of eq 6-23.
    Ratio(f64),
    /// A coefficient c (N·s/m), the same for every contact.
    Coefficient(f64),
}

impl Damping {
    /// The coefficient for spring stiffness `k` and effective mass `m_eff` (N·s/m).
    pub fn coefficient(&self, k_n_per_m: f64, m_eff_kg: f64) -> f64 {
        match *self {
            Damping::Ratio(zeta) => {
                super::damping::coefficient_from_ratio(zeta, k_n_per_m, m_eff_kg)
            }
            Damping::Coefficient(c) => c,
        }
    }
    /// True when the dashpot acts (positive ratio or coefficient).
    pub fn is_active(&self) -> bool {
        match *self {
            Damping::Ratio(v) | Damping::Coefficient(v) => v > 0.0,
        }
    }
}

/// A contact's dashpot coefficient c (N·s/m), eq 6-21.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dashpot {
    /// Damping coefficient c, N·s/m.
    pub c_s_per_m: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// State of a linear normal spring: the overlap at the previous step, for the staggered
/// energy ½k_n δₙ₋₁δₙ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PreviousOverlap {
    /// Overlap at the last step while touching, m (0 when apart, NaN when unknown: the
    /// first touching step then books ½k_nδ²).
    #[serde(default = "nan")]
    pub delta_prev: f64,
}

impl Default for PreviousOverlap {
    fn default() -> Self {
        Self {
            delta_prev: f64::NAN,
        }
    }
}

/// Linear normal spring k_n with parallel dashpot c_n (eq 6-2, 6-21).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearNormal {
    /// Normal stiffness k_n (N/m).
    pub k_n_per_m: f64,
    /// Normal dashpot.
    pub damping: Damping,
    /// Tension clamp.
    pub tension: TensionMode,
}

impl LinearNormal {
    /// The law's one formula, for one contact (`T = f64`) or [`LANES`] ([`Lanes`]): at
    /// overlap δ and rate δ̇ with dashpot `c_n` and the last step's overlap `delta_prev`
    /// (NaN: unknown), F_n = k_n δ + c_n δ̇ (eq 6-2, 6-21), clamped at zero under
    /// [`TensionMode::Clamp`], its dashpot part F_n − k_n δ, and the staggered energy
    /// ½k_n δₙ₋₁δₙ (½k_nδ² when δₙ₋₁ is unknown). Returns the step and the overlap to keep.
    #[inline(always)]
    pub fn force<T: Real>(
        &self,
        c_n: T,
        delta_prev: T,
        overlap_m: T,
        rate_m_s: T,
    ) -> (NormalStep<T>, T) {
        let elastic = T::splat(self.k_n_per_m) * overlap_m;
        let mut f = elastic + c_n * rate_m_s;
        if self.tension == TensionMode::Clamp {
            f = T::select(f.lt(T::splat(0.0)), T::splat(0.0), f);
        }
        let prev = T::select(delta_prev.is_nan(), overlap_m, delta_prev);
        let step = NormalStep {
            force_n: f,
            elastic_n: elastic,
            damping_n: f - elastic,
            stored_j: T::splat(0.5 * self.k_n_per_m) * overlap_m * prev,
            contact_radius_m: T::splat(0.0),
        };
        (step, overlap_m)
    }
}

impl NormalLaw for LinearNormal {
    type Coeffs = Dashpot;
    type State = PreviousOverlap;

    #[inline]
    fn coefficients(&self, bodies: &Bodies) -> Dashpot {
        Dashpot {
            c_s_per_m: self
                .damping
                .coefficient(self.k_n_per_m, bodies.effective_mass()),
        }
    }

    /// F_n = k_n δ + c_n δ̇ (eq 6-2, 6-21), clamped at zero under [`TensionMode::Clamp`]
    /// ([`LinearNormal::force`]).
    #[inline(always)]
    fn step(
        &self,
        c: &Dashpot,
        s: &mut PreviousOverlap,
        overlap_m: f64,
        overlap_rate_m_s: f64,
        _dt_s: f64,
        _dissipated: &mut Dissipation,
    ) -> NormalStep {
        let (step, prev) = self.force(c.c_s_per_m, s.delta_prev, overlap_m, overlap_rate_m_s);
        s.delta_prev = prev;
        step
    }

    const LANES: bool = true;

    /// [`Self::step`] for [`LANES`] contacts: the same formula ([`LinearNormal::force`]).
    #[inline(always)]
    fn step_lanes(
        &self,
        c: &[Dashpot; LANES],
        s: &mut [PreviousOverlap; LANES],
        overlap_m: Lanes,
        overlap_rate_m_s: Lanes,
        _dt_s: f64,
        _dissipated: &mut [Dissipation; LANES],
    ) -> NormalStep<Lanes> {
        let c_n = Lanes::from_fn(|l| c[l].c_s_per_m);
        let prev = Lanes::from_fn(|l| s[l].delta_prev);
        let (step, prev) = self.force(c_n, prev, overlap_m, overlap_rate_m_s);
        for (l, s) in s.iter_mut().enumerate() {
            s.delta_prev = prev.0[l];
        }
        step
    }

    /// The spring's last half step: ½k_n δₙ₋₁δₙ with δₙ ≤ 0 (zero if δₙ₋₁ is unknown).
    #[inline]
    fn separate(
        &self,
        _c: &Dashpot,
        s: &mut PreviousOverlap,
        overlap_m: f64,
        _dt_s: f64,
        _dissipated: &mut Dissipation,
    ) -> f64 {
        let prev = s.delta_prev;
        s.delta_prev = 0.0;
        if prev > 0.0 {
            0.5 * self.k_n_per_m * prev * overlap_m
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn apart(&self, s: &mut PreviousOverlap) {
        // `!=` so that NaN (unknown) is reset too.
        if s.delta_prev != 0.0 {
            s.delta_prev = 0.0;
        }
    }

    /// ½k_nδ² (J).
    fn stored_energy(&self, _c: &Dashpot, _s: &PreviousOverlap, overlap_m: f64) -> f64 {
        if overlap_m <= 0.0 {
            0.0
        } else {
            0.5 * self.k_n_per_m * overlap_m * overlap_m
        }
    }

    fn stiffness(&self, _c: &Dashpot, _overlap_m: f64) -> f64 {
        self.k_n_per_m
    }

    fn damping(&self, c: &Dashpot, _overlap_m: f64) -> f64 {
        c.c_s_per_m
    }
}

/// State of an incremental shear spring: the stored elastic shear force and whether it
/// slid at the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ShearSpring {
    /// Stored elastic shear force on b, N (zero when relaxed).
    pub fs: V3,
    /// Whether the contact was at the Coulomb limit at the last step.
    pub sliding: bool,
}

/// Incremental shear spring k_s with parallel dashpot c_s and Coulomb slider μ
/// (eq 6-7, 6-8, 6-21, 6-29, 6-30).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombSpring {
    /// Shear stiffness k_s (N/m).
    pub k_s_per_m: f64,
    /// Shear dashpot.
    pub damping: Damping,
    /// Friction coefficient μ (≥ 0).
    pub mu: f64,
}

impl TangentialLaw for CoulombSpring {
    type Coeffs = Dashpot;
    type State = ShearSpring;

    #[inline]
    fn coefficients(&self, bodies: &Bodies) -> Dashpot {
        Dashpot {
            c_s_per_m: self
                .damping
                .coefficient(self.k_s_per_m, bodies.effective_mass()),
        }
    }

    /// μ > 0 and a shear spring or dashpot.
    #[inline]
    fn active(&self) -> bool {
        self.mu > 0.0 && (self.k_s_per_m > 0.0 || self.damping.is_active())
    }

    /// Trial force F_s* = F_s − k_s v_s Δt (eq 6-7, 6-8); above μ k_n δ (eq 6-29, 6-30) its
    /// magnitude is replaced by the limit and the slip work booked; below, the dashpot
    /// −c_s v_s acts (eq 6-21).
    #[inline(always)]
    fn step(
        &self,
        c: &Dashpot,
        s: &mut ShearSpring,
        v_s: &V3,
        normal: &NormalStep,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> TangentialStep {
        coulomb_step(
            self.k_s_per_m,
            c.c_s_per_m,
            self.mu,
            s,
            v_s,
            normal,
            dt_s,
            dissipated,
        )
    }

    const LANES: bool = true;

    /// [`Self::step`] for [`LANES`] contacts: the same formula ([`coulomb`]).
    #[inline(always)]
    fn step_lanes(
        &self,
        c: &[Dashpot; LANES],
        s: &mut [ShearSpring; LANES],
        fresh: [bool; LANES],
        carry: impl Fn(Vec3<Lanes>) -> Vec3<Lanes>,
        v_s: &Vec3<Lanes>,
        normal: &NormalStep<Lanes>,
        dt_s: f64,
        dissipated: &mut [Dissipation; LANES],
    ) -> TangentialLanes {
        let fs = Vec3::<Lanes>::from_fn(|l| s[l].fs);
        let fs = Vec3::select(fresh, Vec3::zeros(), carry(fs));
        let c_s = Lanes::from_fn(|l| c[l].c_s_per_m);
        let k = coulomb(
            Lanes::splat(self.k_s_per_m),
            c_s,
            self.mu,
            fs,
            *v_s,
            normal.elastic_n,
            dt_s,
        );
        for (l, (s, d)) in s.iter_mut().zip(dissipated.iter_mut()).enumerate() {
            if k.sliding[l] {
                d.friction_j += k.friction_j.0[l];
            }
            k.keep_lane(l, s);
        }
        k.lanes()
    }

    /// The spring slides back to zero at the zero Coulomb limit of an open contact
    /// ([`coulomb_separate`]).
    #[inline]
    fn separate(
        &self,
        _c: &Dashpot,
        s: &mut ShearSpring,
        v_s: &V3,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) {
        coulomb_separate(self.k_s_per_m, s, v_s, dt_s, dissipated);
    }

    #[inline(always)]
    fn transport(s: &mut ShearSpring, carry: impl FnOnce(V3) -> V3) {
        s.fs = carry(s.fs);
    }

    /// |F_s|²/(2k_s) (J).
    fn stored_energy(&self, _c: &Dashpot, s: &ShearSpring) -> f64 {
        if self.k_s_per_m > 0.0 {
            s.fs.norm_squared() / (2.0 * self.k_s_per_m)
        } else {
            0.0
        }
    }

    fn stiffness(&self, _c: &Dashpot, _normal: &NormalStep) -> f64 {
        self.k_s_per_m
    }

    fn damping(&self, c: &Dashpot, _normal: &NormalStep) -> f64 {
        c.c_s_per_m
    }
}

/// One step of an incremental shear spring of stiffness `ks` (N/m) with dashpot `c_s`
/// (N·s/m) and Coulomb slider `mu` — [`CoulombSpring`]'s step ([`coulomb`], whose formula
/// the Mindlin spring shares at the stiffness of its step: [`crate::contact::hertz_mindlin`]).
/// Trial force F_s* = F_s − k_s v_s Δt (eq 6-7, 6-8); above μ F_el (eq 6-29, 6-30) its
/// magnitude is replaced by the limit and the slip work booked; below, the dashpot −c_s v_s
/// acts (eq 6-21). Stored energy: the staggered F_s,ₙ·F_s,ₙ₋₁/(2k_s) (module docs).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn coulomb_step(
    ks: f64,
    c_s: f64,
    mu: f64,
    s: &mut ShearSpring,
    v_s: &V3,
    normal: &NormalStep,
    dt_s: f64,
    dissipated: &mut Dissipation,
) -> TangentialStep {
    let c = coulomb(
        ks,
        c_s,
        mu,
        s.fs.into(),
        (*v_s).into(),
        normal.elastic_n,
        dt_s,
    );
    if c.sliding {
        dissipated.friction_j += c.friction_j;
    }
    c.keep(s)
}

/// What [`coulomb`] returns.
#[derive(Debug, Clone, Copy)]
pub struct CoulombStep<T: Real> {
    /// The stored elastic shear force after the step, N.
    pub fs: Vec3<T>,
    /// The dashpot force (zero where sliding), N.
    pub damping: Vec3<T>,
    /// Where the trial force exceeded the Coulomb limit.
    pub sliding: T::Mask,
    /// The slip work (eq 6-29, 6-30; module docs) where sliding, J (meaningless elsewhere).
    pub friction_j: T,
    /// The staggered stored energy F_s,ₙ·F_s,ₙ₋₁/(2k_s), J.
    pub stored_j: T,
}

impl CoulombStep<f64> {
    /// Keep the spring's new state in `s`; the step as a tangential law returns it.
    #[inline(always)]
    pub fn keep(&self, s: &mut ShearSpring) -> TangentialStep {
        s.fs = self.fs.into();
        s.sliding = self.sliding;
        TangentialStep {
            force: (self.fs + self.damping).into(),
            damping: self.damping.into(),
            sliding: self.sliding,
            stored_j: self.stored_j,
        }
    }
}

impl CoulombStep<Lanes> {
    /// Keep lane `l`'s new spring state in `s`.
    #[inline(always)]
    pub fn keep_lane(&self, l: usize, s: &mut ShearSpring) {
        s.fs = self.fs.lane(l);
        s.sliding = self.sliding[l];
    }

    /// The step as a tangential law returns it, lane by lane.
    #[inline(always)]
    pub fn lanes(&self) -> TangentialLanes {
        TangentialLanes {
            force: self.fs + self.damping,
            damping: self.damping,
            sliding: self.sliding,
            stored_j: self.stored_j,
        }
    }
}

/// The one formula of [`coulomb_step`], for one contact (`T = f64`) or [`LANES`]
/// ([`Lanes`]): stiffness `ks` (the same in every lane for the linear law, the contact's
/// own for the Mindlin spring, [`crate::contact::hertz_mindlin`]), stored force `fs_prev`
/// (already in the step's tangent plane), tangential velocity `v_s`, the normal part's
/// elastic force `elastic_n`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn coulomb<T: Real>(
    ks: T,
    c_s: T,
    mu: f64,
    fs_prev: Vec3<T>,
    v_s: Vec3<T>,
    elastic_n: T,
    dt_s: f64,
) -> CoulombStep<T> {
    let zero = T::splat(0.0);
    let trial = fs_prev - v_s.scale(ks * T::splat(dt_s));
    let limit = T::splat(mu) * elastic_n;
    let mag = trial.norm();
    let sliding = mag.gt(limit);
    let stiff = ks.gt(zero);
    let two_ks = T::splat(2.0) * ks;
    let (mut fs, mut friction_j, mut damping) = (trial, zero, v_s.scale(-c_s));
    if T::any(sliding) {
        // F_s* scaled to the limit (unchanged where |F_s*| = 0: a zero limit of a zero force).
        let lim_fs = Vec3::select(mag.gt(zero), trial.scale(limit / mag), trial);
        // Slip Δs = (F_s* − F_s)/k_s times the mean of the stored force before and after
        // it: the elastic energy the slip releases; without a spring, the slider's work.
        friction_j = (trial - lim_fs).dot(&(fs_prev + lim_fs)) / two_ks;
        if !T::all(stiff) {
            let slider = limit * v_s.norm() * T::splat(dt_s);
            friction_j = T::select(stiff, friction_j, slider);
        }
        fs = Vec3::select(sliding, lim_fs, trial);
        damping = Vec3::select(sliding, Vec3::zeros(), damping);
    }
    let stored_j = T::select(stiff, fs.dot(&fs_prev) / two_ks, zero);
    CoulombStep {
        fs,
        damping,
        sliding,
        friction_j,
        stored_j,
    }
}

/// An incremental shear spring of stiffness `ks` whose contact opened: it slides back to
/// zero at the zero Coulomb limit. The energy it releases is the staggered energy it would
/// store this step, F_s*·F_s,ₙ₋₁/(2k_s) with the trial F_s* = F_s,ₙ₋₁ − k_s v_s Δt, booked
/// as friction: the slip work of the slide-back (what a resolved contact does as μF_n → 0
/// before it opens), which keeps the ledger closed where PFC simply forgets the force.
#[inline]
pub fn coulomb_separate(
    ks: f64,
    s: &mut ShearSpring,
    v_s: &V3,
    dt_s: f64,
    dissipated: &mut Dissipation,
) {
    if ks > 0.0 {
        let prev = s.fs;
        let trial = prev - v_s * (ks * dt_s);
        dissipated.friction_j += trial.dot(&prev) / (2.0 * ks);
    }
    *s = ShearSpring::default();
}

/// The thesis's PFC contact (section 6.2.3): linear spring–dashpot normal × Coulomb shear
/// spring.
pub type LinearLaw = Composite<LinearNormal, CoulombSpring>;

/// A standalone linear contact.
pub type LinearContact = Contact<LinearLaw>;

impl LinearLaw {
    /// The law from stiffnesses, damping ratios (eq 6-22) and friction, tension clamped or
    /// not.
    pub fn from_ratios(
        k_n: f64,
        zeta_n: f64,
        k_s: f64,
        zeta_s: f64,
        mu: f64,
        tension: TensionMode,
    ) -> Self {
        Composite {
            normal: LinearNormal {
                k_n_per_m: k_n,
                damping: Damping::Ratio(zeta_n),
                tension,
            },
            tangential: CoulombSpring {
                k_s_per_m: k_s,
                damping: Damping::Ratio(zeta_s),
                mu,
            },
        }
    }
}

impl LinearContact {
    /// A contact from its five parameters (k_n, c_n, k_s, c_s, μ), tension clamped.
    pub fn from_parameters(k_n: f64, c_n: f64, k_s: f64, c_s: f64, mu: f64) -> Self {
        let law = Composite {
            normal: LinearNormal {
                k_n_per_m: k_n,
                damping: Damping::Coefficient(c_n),
                tension: TensionMode::Clamp,
            },
            tangential: CoulombSpring {
                k_s_per_m: k_s,
                damping: Damping::Coefficient(c_s),
                mu,
            },
        };
        // Coefficients given directly do not depend on the bodies.
        Contact::new(law, &Bodies::sphere_wall(1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loaded(k: f64, mu: f64) -> (CoulombSpring, ShearSpring, NormalStep) {
        let law = CoulombSpring {
            k_s_per_m: k,
            damping: Damping::Coefficient(0.0),
            mu,
        };
        let normal = NormalStep {
            force_n: 2.0,
            elastic_n: 2.0,
            ..Default::default()
        };
        (law, ShearSpring::default(), normal)
    }

    #[test]
    fn coulomb_slip_work_is_limit_times_slip() {
        // Analytic: the spring is elastic up to μN/k = 1e-4 m (10 steps of 1e-5 m), then every
        // further step slips 1e-5 m at the limit μN = 1 N: W = μN(|d| − μN/k). In steady
        // sliding the stored force before and after each slip is the limit, so the energy
        // the slip releases is exactly limit × slip.
        let (law, mut s, normal) = loaded(1.0e4, 0.5);
        let c = Dashpot::default();
        let v = Vector3::new(0.1, 0.0, 0.0); // 1e-5 m per step of 1e-4 s
        let mut d = Dissipation::default();
        for _ in 0..1000 {
            law.step(&c, &mut s, &v, &normal, 1e-4, &mut d);
        }
        let expect = 0.5 * 2.0 * (1000.0 * 1e-5 - 0.5 * 2.0 / 1.0e4);
        assert!(
            (d.friction_j - expect).abs() < 1e-12,
            "{} vs {expect}",
            d.friction_j
        );
        // The spring sits at the limit, opposing the motion of b (eq 6-8: ΔF = −k_s v_s Δt).
        assert!((s.fs.x + 1.0).abs() < 1e-12 && s.sliding);
        // No dashpot while sliding (section 6.2.3.3).
        let mut law_c = law;
        law_c.damping = Damping::Coefficient(3.0);
        let t = law_c.step(
            &Dashpot { c_s_per_m: 3.0 },
            &mut s,
            &v,
            &normal,
            1e-4,
            &mut d,
        );
        assert_eq!(t.damping, V3::zeros());
    }

    #[test]
    fn clamp_books_the_cancelled_spring_as_dashpot_force() {
        // δ = 1e-4 m, k = 1e3 N/m: spring 0.1 N; opening at 1 m/s against c = 10 N·s/m gives
        // a trial −9.9 N. Clamped: the force is 0 and the dashpot part cancels the spring
        // (−0.1 N), whose work while opening (δ̇ < 0) is positive. Allowed: −9.9 N, dashpot
        // −10 N.
        let law = LinearNormal {
            k_n_per_m: 1e3,
            damping: Damping::Coefficient(10.0),
            tension: TensionMode::Clamp,
        };
        let c = law.coefficients(&Bodies::sphere_wall(1.0, 1.0));
        assert_eq!(c.c_s_per_m, 10.0);
        let mut s = PreviousOverlap::default();
        let mut d = Dissipation::default();
        let r = law.step(&c, &mut s, 1e-4, -1.0, 1e-5, &mut d);
        assert_eq!(r.force_n, 0.0);
        assert!((r.damping_n + 0.1).abs() < 1e-15);
        // Its work over the step, damping_n·δ̇·Δt with δ̇ = −1 m/s, is positive (dissipated).
        let rate = -1.0;
        assert!(r.damping_n * rate * 1e-5 > 0.0);
        let a = LinearNormal {
            tension: TensionMode::Allow,
            ..law
        };
        let r = a.step(&c, &mut s, 1e-4, -1.0, 1e-5, &mut d);
        assert!((r.force_n - (0.1 - 10.0)).abs() < 1e-12);
        assert!((r.damping_n + 10.0).abs() < 1e-12);
        // Nothing is booked as known work by a linear normal law.
        assert_eq!(d, Dissipation::default());
    }

    #[test]
    fn staggered_energy_telescopes_to_the_spring_work() {
        // Analytic: the energy booked after step n is Eₙ = ½kδₙδₙ₋₁, so
        // Eₙ − Eₙ₋₁ = kδₙ₋₁(δₙ − δₙ₋₂)/2: the spring force at step n − 1 times the centred
        // displacement — its work at the leapfrog mid-step velocity — for any overlaps.
        let law = LinearNormal {
            k_n_per_m: 6500.0,
            damping: Damping::Coefficient(0.0),
            tension: TensionMode::Allow,
        };
        let c = Dashpot::default();
        let mut s = PreviousOverlap { delta_prev: 0.0 };
        let mut d = Dissipation::default();
        let deltas: Vec<f64> = (0..50)
            .map(|i| 1e-4 * (0.1 * i as f64).sin().abs() + 1e-6)
            .collect();
        let mut e = vec![];
        for &x in &deltas {
            e.push(law.step(&c, &mut s, x, 0.0, 1.0, &mut d).stored_j);
        }
        for n in 2..deltas.len() {
            let work = 6500.0 * deltas[n - 1] * (deltas[n] - deltas[n - 2]) / 2.0;
            assert!((e[n] - e[n - 1] - work).abs() < 1e-18, "n = {n}");
        }
    }

    #[test]
    fn coefficients_follow_eq_6_22_and_6_23() {
        // c = 2ζ√(k m_eff): m_eff = m/2 for two equal spheres, m against a wall.
        let law = LinearLaw::from_ratios(6500.0, 0.2, 4613.0, 0.168, 1.0, TensionMode::Clamp);
        let m = 2.11e-3;
        let pair = crate::contact::law::ContactLaw::coefficients(
            &law,
            &Bodies::spheres(7.55e-3, m, 7.55e-3, m),
        );
        let wall =
            crate::contact::law::ContactLaw::coefficients(&law, &Bodies::sphere_wall(7.55e-3, m));
        let hand = |z: f64, k: f64, me: f64| 2.0 * z * (k * me).sqrt();
        assert!((pair.0.c_s_per_m - hand(0.2, 6500.0, m / 2.0)).abs() < 1e-15);
        assert!((pair.1.c_s_per_m - hand(0.168, 4613.0, m / 2.0)).abs() < 1e-15);
        assert!((wall.0.c_s_per_m - hand(0.2, 6500.0, m)).abs() < 1e-15);
        // 2·0.2·√(6500 N/m · 2.11e-3 kg) = 1.4813507349712964 N·s/m (computed in Python).
        assert!((wall.0.c_s_per_m - 1.4813507349712964).abs() < 1e-15);
    }
}
