//! Hertz–Mindlin contacts for the DEM (thesis sections 5.2 and 5.3 brought into the
//! chapter-6 engine; the thesis's own DEM keeps linear springs, its section 9.1 names the
//! simplification): [`HertzNormal`] × [`MindlinCoulomb`] = [`HertzMindlinLaw`], with the
//! grain's E and ν. Shapes and sign conventions are those of [`crate::contact::law`].
//!
//! # Normal part (eq 5-4..5-8)
//! F_el = 4/3 E* √R* δ^{3/2} (eq 5-4) with E* and R* of eq 5-5, 5-6 — for two identical
//! spheres E* = E/(2(1 − ν²)), R* = R/2; for a sphere on a rigid wall E* = E/(1 − ν²),
//! R* = R (the Perspex wall is three decades stiffer than the elastomer). Its tangent
//! stiffness is k(δ) = dF/dδ = 2E*a with a = √(R*δ) (eq 5-7). A parallel dashpot with a
//! damping ratio ζ on that tangent stiffness, c(δ) = 2ζ√(k(δ) m_eff) (eq 6-22, m_eff of
//! eq 6-23), as LIGGGHTS's `hertz` model sets it from a restitution coefficient; the total
//! normal force is clamped at zero like the linear law's ([`TensionMode`]).
//!
//! # Tangential part (eq 5-14..5-17)
//! The no-slip Mindlin stiffness k_t = 8G*a (eq 5-16: per sphere 8Ga/(2 − ν); two identical
//! spheres in series G* = G/(2(2 − ν)), a sphere on a rigid wall G* = G/(2 − ν)), an
//! incremental spring with Coulomb slip at μ F_el and a shear dashpot c_t = 2ζ_s√(k_t m_eff),
//! exactly the linear law's spring ([`crate::contact::linear::coulomb`]) at the
//! stiffness of the step. The micro-slip of eq 5-14's softening branch is left out (as
//! LIGGGHTS and Yade leave it out): the stiffness follows the contact area only.
//!
//! # Energy (the ledger's definitions)
//! - Normal: the leapfrog-consistent staggered energy generalised to a nonlinear spring,
//!   Eₙ = Eₙ₋₁ + ½F_el,ₙ₋₁(δₙ − δₙ₋₂): its change is the spring force's work at the mid-step
//!   velocity, so the ledger stays exact; for a linear spring it is ½kδₙ₋₁δₙ again. As a state
//!   function (ledger reset) the Hertz energy U = 8/15 E*√R* δ^{5/2} = ⅖F_el δ.
//! - Tangential: the stored force is kept (force history) while k_t changes with the
//!   contact area, so the spring's energy |F_s|²/(2k_t) changes at held force by
//!   |F_s|²/2 · (1/k_t,new − 1/k_t,old). That exchange is booked with the friction work
//!   (positive while the contact stiffens, negative while it softens; zero over a
//!   load–unload at held shear force): it is the energy Mindlin–Deresiewicz's partial slip
//!   moves, and booking it keeps the ledger closed. A contact books it and its slip work
//!   as one sum (exchange + slip), one addition to the ledger per contact.
//!
//! # One formula, one contact or sixteen
//! [`HertzNormal`]'s force and staggered energy and [`MindlinCoulomb`]'s stiffness,
//! exchange and spring are written once over [`Real`] ([`crate::contact::lanes`]): `f64`
//! for one contact (the wall pass, [`crate::contact::law::Contact`]) and [`Lanes`] for the
//! DEM pair loop's touching contacts, sixteen at a time with the bits of one at a time
//! (`tests/dem_contact_laws.rs`). The branches of the one-contact formulas (an unknown
//! energy history, a contact radius that gives no stiffness, a relaxed spring) are selects.
//!
//! Left out: the normal force's share of the tangential potential (∂/∂δ of ½k_t s²),
//! adhesion, plasticity, rolling resistance, a deformable wall.

use super::lanes::{Lanes, Real, Vec3, LANES};
use super::law::{
    Bodies, Composite, Dissipation, NormalLaw, NormalStep, TangentialLanes, TangentialLaw,
    TangentialStep,
};
use super::linear::{coulomb, coulomb_separate, CoulombStep, ShearSpring, TensionMode};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// Effective Mindlin shear modulus G* of two bodies (1/G* = (2 − ν₁)/G₁ + (2 − ν₂)/G₂, the
/// series form of eq 5-16 with G = E/(2(1 + ν)), eq 5-13); `f64::INFINITY` for a rigid body.
pub fn effective_shear_modulus(e1_pa: f64, nu1: f64, e2_pa: f64, nu2: f64) -> f64 {
    let part = |e: f64, nu: f64| {
        if e.is_infinite() {
            0.0
        } else {
            (2.0 - nu) * 2.0 * (1.0 + nu) / e
        }
    };
    1.0 / (part(e1_pa, nu1) + part(e2_pa, nu2))
}

fn nan() -> f64 {
    f64::NAN
}

/// Memory of a nonlinear elastic normal spring for the staggered energy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaggeredSpring {
    /// Overlap at the last step while touching (0 when apart, NaN when unknown: the first
    /// touching step then books the state function), m.
    #[serde(default = "nan")]
    pub delta_prev: f64,
    /// Overlap two steps back, m.
    #[serde(default)]
    pub delta_prev2: f64,
    /// Elastic force at the last step, N.
    #[serde(default)]
    pub elastic_prev: f64,
    /// Energy booked at the last step, J.
    #[serde(default)]
    pub energy_prev: f64,
}

impl Default for StaggeredSpring {
    fn default() -> Self {
        Self {
            delta_prev: f64::NAN,
            delta_prev2: 0.0,
            elastic_prev: 0.0,
            energy_prev: 0.0,
        }
    }
}

impl StaggeredSpring {
    /// A spring known to be apart (the next touching step starts from zero energy).
    const APART: Self = Self {
        delta_prev: 0.0,
        delta_prev2: 0.0,
        elastic_prev: 0.0,
        energy_prev: 0.0,
    };

    /// The energy booked at overlap δₙ: Eₙ₋₁ + ½F_el,ₙ₋₁(δₙ − δₙ₋₂), or `state_fn` when the
    /// history is unknown. Records δₙ, F_el,ₙ and Eₙ for the next step, less `dissipated_j`
    /// (the work a hereditary law booked as dissipated this step, which is not stored).
    /// The formula is `Staggered::book`'s.
    #[inline(always)]
    pub fn book(&mut self, delta: f64, elastic: f64, state_fn: f64, dissipated_j: f64) -> f64 {
        let mut t = self.load();
        let e = t.book(delta, elastic, state_fn, dissipated_j);
        *self = Self::from(t);
        e
    }

    #[inline(always)]
    fn load(&self) -> Staggered<f64> {
        Staggered {
            delta_prev: self.delta_prev,
            delta_prev2: self.delta_prev2,
            elastic_prev: self.elastic_prev,
            energy_prev: self.energy_prev,
        }
    }
}

impl From<Staggered<f64>> for StaggeredSpring {
    #[inline(always)]
    fn from(t: Staggered<f64>) -> Self {
        Self {
            delta_prev: t.delta_prev,
            delta_prev2: t.delta_prev2,
            elastic_prev: t.elastic_prev,
            energy_prev: t.energy_prev,
        }
    }
}

/// [`StaggeredSpring`]'s fields over [`Real`]: one contact's (`f64`) or [`LANES`]'.
#[derive(Debug, Clone, Copy)]
struct Staggered<T> {
    delta_prev: T,
    delta_prev2: T,
    elastic_prev: T,
    energy_prev: T,
}

impl<T: Real> Staggered<T> {
    /// The one formula of [`StaggeredSpring::book`] (both sides computed, each lane taking
    /// its own: the bits of the branch).
    #[inline(always)]
    fn book(&mut self, delta: T, elastic: T, state_fn: T, dissipated_j: T) -> T {
        // Unknown history: δₙ₋₁ := δₙ, so the next step's δₙ₋₂ is δₙ (as the linear law).
        let unknown = self.delta_prev.is_nan();
        let known = self.energy_prev
            + T::splat(0.5) * self.elastic_prev * (delta - self.delta_prev2)
            - dissipated_j;
        let e = T::select(unknown, state_fn, known);
        self.delta_prev2 = T::select(unknown, delta, self.delta_prev);
        self.delta_prev = delta;
        self.elastic_prev = elastic;
        self.energy_prev = e;
        e
    }
}

impl Staggered<Lanes> {
    #[inline(always)]
    fn gather(s: &[StaggeredSpring; LANES]) -> Self {
        Staggered {
            delta_prev: Lanes::from_fn(|l| s[l].delta_prev),
            delta_prev2: Lanes::from_fn(|l| s[l].delta_prev2),
            elastic_prev: Lanes::from_fn(|l| s[l].elastic_prev),
            energy_prev: Lanes::from_fn(|l| s[l].energy_prev),
        }
    }

    #[inline(always)]
    fn scatter(&self, s: &mut [StaggeredSpring; LANES]) {
        for (l, s) in s.iter_mut().enumerate() {
            *s = StaggeredSpring {
                delta_prev: self.delta_prev.0[l],
                delta_prev2: self.delta_prev2.0[l],
                elastic_prev: self.elastic_prev.0[l],
                energy_prev: self.energy_prev.0[l],
            };
        }
    }
}

/// Elastic Hertz normal force with a damping-ratio dashpot on its tangent stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzNormal {
    /// Effective modulus E* of the pair type, Pa (eq 5-5).
    pub e_star_pa: f64,
    /// Damping ratio ζ_n on the tangent stiffness (eq 6-22).
    pub damping_ratio: f64,
    /// Tension clamp.
    pub tension: TensionMode,
}

/// Per-contact constants of a Hertz contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HertzCoeffs {
    /// 4/3 E*√R*, N/m^{3/2}: F_el = this × δ^{3/2}.
    pub k_hertz: f64,
    /// Effective radius R*, m.
    pub r_star_m: f64,
    /// Effective mass m_eff, kg (eq 6-23).
    pub m_eff_kg: f64,
}

impl HertzCoeffs {
    #[inline(always)]
    fn tangent(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            1.5 * self.k_hertz * delta.sqrt()
        } else {
            0.0
        }
    }
}

impl HertzNormal {
    /// The law's one formula, for one contact (`T = f64`) or [`LANES`] ([`Lanes`]): at
    /// overlap δ and rate δ̇ with the contact's 4/3 E*√R*, R* and m_eff, F_el = 4/3 E*√R*
    /// δ^{3/2} (eq 5-4), the dashpot 2ζ√(k(δ) m_eff) δ̇ on the tangent stiffness k(δ) =
    /// 3/2 · 4/3 E*√R* √δ (eq 5-7, 6-22), the total clamped at zero under
    /// [`TensionMode::Clamp`], the staggered energy (module docs) and the contact radius
    /// a = √(R*δ) for the Mindlin spring.
    #[inline(always)]
    fn force<T: Real>(
        &self,
        (k_hertz, r_star_m, m_eff_kg): (T, T, T),
        s: &mut Staggered<T>,
        overlap_m: T,
        rate_m_s: T,
    ) -> NormalStep<T> {
        let root = overlap_m.sqrt();
        let elastic = k_hertz * overlap_m * root;
        let k = T::splat(1.5) * k_hertz * root;
        let c_n = T::splat(2.0 * self.damping_ratio) * (k * m_eff_kg).sqrt();
        let mut f = elastic + c_n * rate_m_s;
        if self.tension == TensionMode::Clamp {
            f = T::select(f.lt(T::splat(0.0)), T::splat(0.0), f);
        }
        let state_fn = T::splat(0.4) * elastic * overlap_m;
        let stored_j = s.book(overlap_m, elastic, state_fn, T::splat(0.0));
        NormalStep {
            force_n: f,
            elastic_n: elastic,
            damping_n: f - elastic,
            stored_j,
            contact_radius_m: (r_star_m * overlap_m).sqrt(),
        }
    }
}

impl NormalLaw for HertzNormal {
    type Coeffs = HertzCoeffs;
    type State = StaggeredSpring;

    fn coefficients(&self, bodies: &Bodies) -> HertzCoeffs {
        let r_star = bodies.effective_radius();
        HertzCoeffs {
            k_hertz: 4.0 / 3.0 * self.e_star_pa * r_star.sqrt(),
            r_star_m: r_star,
            m_eff_kg: bodies.effective_mass(),
        }
    }

    /// F = 4/3 E*√R* δ^{3/2} + 2ζ√(k(δ) m_eff) δ̇ (eq 5-4, 6-22), clamped at zero under
    /// [`TensionMode::Clamp`] (`HertzNormal::force`).
    #[inline(always)]
    fn step(
        &self,
        c: &HertzCoeffs,
        s: &mut StaggeredSpring,
        overlap_m: f64,
        overlap_rate_m_s: f64,
        _dt_s: f64,
        _dissipated: &mut Dissipation,
    ) -> NormalStep {
        let mut t = s.load();
        let step = self.force(
            (c.k_hertz, c.r_star_m, c.m_eff_kg),
            &mut t,
            overlap_m,
            overlap_rate_m_s,
        );
        *s = t.into();
        step
    }

    const LANES: bool = true;

    /// [`Self::step`] for [`LANES`] contacts: the same formula (`HertzNormal::force`).
    #[inline(always)]
    fn step_lanes(
        &self,
        c: &[HertzCoeffs; LANES],
        s: &mut [StaggeredSpring; LANES],
        overlap_m: Lanes,
        overlap_rate_m_s: Lanes,
        _dt_s: f64,
        _dissipated: &mut [Dissipation; LANES],
    ) -> NormalStep<Lanes> {
        let coeffs = (
            Lanes::from_fn(|l| c[l].k_hertz),
            Lanes::from_fn(|l| c[l].r_star_m),
            Lanes::from_fn(|l| c[l].m_eff_kg),
        );
        let mut t = Staggered::gather(s);
        let step = self.force(coeffs, &mut t, overlap_m, overlap_rate_m_s);
        t.scatter(s);
        step
    }

    /// The spring's last half step at δₙ ≤ 0 (zero if the history is unknown).
    fn separate(
        &self,
        _c: &HertzCoeffs,
        s: &mut StaggeredSpring,
        overlap_m: f64,
        _dt_s: f64,
        _dissipated: &mut Dissipation,
    ) -> f64 {
        let e = if s.delta_prev > 0.0 {
            s.energy_prev + 0.5 * s.elastic_prev * (overlap_m - s.delta_prev2)
        } else {
            0.0
        };
        *s = StaggeredSpring::APART;
        e
    }

    #[inline(always)]
    fn apart(&self, s: &mut StaggeredSpring) {
        if *s != StaggeredSpring::APART {
            *s = StaggeredSpring::APART;
        }
    }

    /// 8/15 E*√R* δ^{5/2} (J).
    fn stored_energy(&self, c: &HertzCoeffs, _s: &StaggeredSpring, overlap_m: f64) -> f64 {
        if overlap_m <= 0.0 {
            0.0
        } else {
            0.4 * c.k_hertz * overlap_m * overlap_m * overlap_m.sqrt()
        }
    }

    fn stiffness(&self, c: &HertzCoeffs, overlap_m: f64) -> f64 {
        c.tangent(overlap_m)
    }

    fn damping(&self, c: &HertzCoeffs, overlap_m: f64) -> f64 {
        2.0 * self.damping_ratio * (c.tangent(overlap_m) * c.m_eff_kg).sqrt()
    }

    fn contact_radius(&self, c: &HertzCoeffs, overlap_m: f64) -> f64 {
        (c.r_star_m * overlap_m.max(0.0)).sqrt()
    }
}

/// State of a Mindlin spring: the stored shear force and the stiffness it was stored at.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MindlinState {
    /// The incremental spring (stored force, sliding flag).
    #[serde(flatten)]
    pub spring: ShearSpring,
    /// Its stiffness at the last step, N/m (0 when relaxed).
    #[serde(default)]
    pub k_prev: f64,
}

/// Mindlin no-slip tangential spring k_t = 8G*a with Coulomb slip and a damping-ratio
/// dashpot (eq 5-16, 6-21, 6-22, 6-29).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MindlinCoulomb {
    /// Effective shear modulus G* of the pair type, Pa ([`effective_shear_modulus`]).
    pub g_star_pa: f64,
    /// Shear damping ratio ζ_s on k_t (eq 6-22).
    pub damping_ratio: f64,
    /// Friction coefficient μ (≥ 0).
    pub mu: f64,
}

impl MindlinCoulomb {
    #[inline(always)]
    fn stiffness_at(&self, a_m: f64) -> f64 {
        8.0 * self.g_star_pa * a_m
    }

    /// The law's one formula, for one contact (`T = f64`) or [`LANES`] ([`Lanes`]): the
    /// stiffness k_t = 8G*a at this step's contact radius (eq 5-16; the last step's k_t
    /// where a gives none), the energy |F_s|²/2 · (1/k_t,prev − 1/k_t) the change moves at
    /// held force (module docs; zero for a relaxed spring, k_t,prev = 0), and the linear
    /// law's spring step at k_t with the dashpot 2ζ_s√(k_t m_eff) (eq 6-22; [`coulomb`]).
    /// Returns the spring step, k_t to keep, and the friction work to book: the exchange
    /// plus the slip work where it slid, added as one sum (so one contact adds to the
    /// ledger once, as a lane does).
    #[inline(always)]
    fn shear<T: Real>(
        &self,
        m_eff: T,
        k_prev: T,
        fs: Vec3<T>,
        v_s: Vec3<T>,
        normal: &NormalStep<T>,
        dt_s: f64,
    ) -> (CoulombStep<T>, T, T) {
        let zero = T::splat(0.0);
        let k_new = T::splat(8.0 * self.g_star_pa) * normal.contact_radius_m;
        // A NaN or zero k_new is not > 0: the last step's stiffness.
        let k = T::select(k_new.gt(zero), k_new, k_prev);
        // Where k_t,prev > 0, k_t > 0 too; where k_t = k_t,prev the bracket is 0.
        let one = T::splat(1.0);
        let moved = T::splat(0.5) * fs.norm_squared() * (one / k_prev - one / k);
        let exchange = T::select(k_prev.gt(zero), moved, zero);
        let c_t = T::splat(2.0 * self.damping_ratio) * (k * m_eff).sqrt();
        let step = coulomb(k, c_t, self.mu, fs, v_s, normal.elastic_n, dt_s);
        let friction_j = exchange + T::select(step.sliding, step.friction_j, zero);
        (step, k, friction_j)
    }
}

impl TangentialLaw for MindlinCoulomb {
    /// The effective mass, kg.
    type Coeffs = f64;
    type State = MindlinState;

    fn coefficients(&self, bodies: &Bodies) -> f64 {
        bodies.effective_mass()
    }

    fn active(&self) -> bool {
        self.mu > 0.0 && self.g_star_pa > 0.0
    }

    /// The linear law's spring at k_t = 8G*a of this step, after the energy the stiffness
    /// change moves at held force (`MindlinCoulomb::shear`).
    #[inline(always)]
    fn step(
        &self,
        m_eff: &f64,
        s: &mut MindlinState,
        v_s: &V3,
        normal: &NormalStep,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> TangentialStep {
        let (c, k, friction_j) = self.shear(
            *m_eff,
            s.k_prev,
            s.spring.fs.into(),
            (*v_s).into(),
            normal,
            dt_s,
        );
        s.k_prev = k;
        dissipated.friction_j += friction_j;
        c.keep(&mut s.spring)
    }

    const LANES: bool = true;

    /// [`Self::step`] for [`LANES`] contacts: the same formula (`MindlinCoulomb::shear`).
    #[inline(always)]
    fn step_lanes(
        &self,
        m_eff: &[f64; LANES],
        s: &mut [MindlinState; LANES],
        fresh: [bool; LANES],
        carry: impl Fn(Vec3<Lanes>) -> Vec3<Lanes>,
        v_s: &Vec3<Lanes>,
        normal: &NormalStep<Lanes>,
        dt_s: f64,
        dissipated: &mut [Dissipation; LANES],
    ) -> TangentialLanes {
        // A fresh contact starts relaxed (its state's default: no force, no stiffness).
        let zero = Lanes::splat(0.0);
        let fs = Vec3::<Lanes>::from_fn(|l| s[l].spring.fs);
        let fs = Vec3::select(fresh, Vec3::zeros(), carry(fs));
        let k_prev = Lanes::select(fresh, zero, Lanes::from_fn(|l| s[l].k_prev));
        let m_eff = Lanes::from_fn(|l| m_eff[l]);
        let (c, k, friction_j) = self.shear(m_eff, k_prev, fs, *v_s, normal, dt_s);
        for (l, (s, d)) in s.iter_mut().zip(dissipated.iter_mut()).enumerate() {
            s.k_prev = k.0[l];
            d.friction_j += friction_j.0[l];
            c.keep_lane(l, &mut s.spring);
        }
        c.lanes()
    }

    fn separate(
        &self,
        _m_eff: &f64,
        s: &mut MindlinState,
        v_s: &V3,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) {
        coulomb_separate(s.k_prev, &mut s.spring, v_s, dt_s, dissipated);
        s.k_prev = 0.0;
    }

    #[inline(always)]
    fn transport(s: &mut MindlinState, carry: impl FnOnce(V3) -> V3) {
        s.spring.fs = carry(s.spring.fs);
    }

    /// |F_s|²/(2k_t) (J).
    fn stored_energy(&self, _m_eff: &f64, s: &MindlinState) -> f64 {
        if s.k_prev > 0.0 {
            s.spring.fs.norm_squared() / (2.0 * s.k_prev)
        } else {
            0.0
        }
    }

    fn stiffness(&self, _m_eff: &f64, normal: &NormalStep) -> f64 {
        self.stiffness_at(normal.contact_radius_m)
    }

    fn damping(&self, m_eff: &f64, normal: &NormalStep) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness_at(normal.contact_radius_m) * m_eff).sqrt()
    }
}

/// Hertz normal × Mindlin tangential: the usual DEM "Hertz–Mindlin" contact.
pub type HertzMindlinLaw = Composite<HertzNormal, MindlinCoulomb>;

/// The grain's elastic constants and damping, from which both pair types' laws follow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grain {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
    /// Normal damping ratio ζ_n.
    pub normal_damping_ratio: f64,
    /// Shear damping ratio ζ_s.
    pub shear_damping_ratio: f64,
}

impl Grain {
    /// Effective modulus against a partner: another grain (`wall = false`) or a rigid wall.
    pub fn e_star(&self, wall: bool) -> f64 {
        let other = if wall {
            f64::INFINITY
        } else {
            self.youngs_modulus_pa
        };
        super::hertz::effective_modulus(
            self.youngs_modulus_pa,
            self.poisson_ratio,
            other,
            self.poisson_ratio,
        )
    }

    /// Effective Mindlin shear modulus against another grain or a rigid wall.
    pub fn g_star(&self, wall: bool) -> f64 {
        let other = if wall {
            f64::INFINITY
        } else {
            self.youngs_modulus_pa
        };
        effective_shear_modulus(
            self.youngs_modulus_pa,
            self.poisson_ratio,
            other,
            self.poisson_ratio,
        )
    }

    /// The Hertz–Mindlin law of one pair type with friction `mu`.
    pub fn hertz_mindlin(&self, wall: bool, mu: f64, tension: TensionMode) -> HertzMindlinLaw {
        Composite {
            normal: HertzNormal {
                e_star_pa: self.e_star(wall),
                damping_ratio: self.normal_damping_ratio,
                tension,
            },
            tangential: self.mindlin(wall, mu),
        }
    }

    /// The Hertz–Mindlin law between this grain and a grain of another material `other`:
    /// E* and G* of the two materials (eq 5-5, 5-16 in series), the mean damping ratios.
    pub fn hertz_mindlin_with(
        &self,
        other: &Grain,
        mu: f64,
        tension: TensionMode,
    ) -> HertzMindlinLaw {
        let (e1, n1, e2, n2) = (
            self.youngs_modulus_pa,
            self.poisson_ratio,
            other.youngs_modulus_pa,
            other.poisson_ratio,
        );
        Composite {
            normal: HertzNormal {
                e_star_pa: super::hertz::effective_modulus(e1, n1, e2, n2),
                damping_ratio: 0.5 * (self.normal_damping_ratio + other.normal_damping_ratio),
                tension,
            },
            tangential: self.mindlin_with(other, mu),
        }
    }

    /// The Mindlin tangential part between this grain and a grain of another material:
    /// G* of the two (eq 5-16 in series), the mean shear damping ratio.
    pub fn mindlin_with(&self, other: &Grain, mu: f64) -> MindlinCoulomb {
        MindlinCoulomb {
            g_star_pa: effective_shear_modulus(
                self.youngs_modulus_pa,
                self.poisson_ratio,
                other.youngs_modulus_pa,
                other.poisson_ratio,
            ),
            damping_ratio: 0.5 * (self.shear_damping_ratio + other.shear_damping_ratio),
            mu,
        }
    }

    /// The Mindlin tangential part of one pair type with friction `mu`.
    pub fn mindlin(&self, wall: bool, mu: f64) -> MindlinCoulomb {
        MindlinCoulomb {
            g_star_pa: self.g_star(wall),
            damping_ratio: self.shear_damping_ratio,
            mu,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::hertz::Hertz;
    use crate::contact::law::Contact;

    fn grain() -> Grain {
        Grain {
            youngs_modulus_pa: 4.0e6,
            poisson_ratio: 0.4,
            normal_damping_ratio: 0.0,
            shear_damping_ratio: 0.0,
        }
    }

    #[test]
    fn normal_part_is_the_hertz_law_of_eq_5_4() {
        // Against the specimen-level Hertz contact (eq 5-4..5-8), sphere on a rigid plate.
        let r = 7.55e-3;
        let law = grain().hertz_mindlin(true, 1.0, TensionMode::Clamp);
        let h = Hertz::sphere_plate(r, 4.0e6, 0.4, f64::INFINITY, 0.0).unwrap();
        let c = law.normal.coefficients(&Bodies::sphere_wall(r, 2.11e-3));
        let mut s = StaggeredSpring::default();
        let mut d = Dissipation::default();
        for delta in [1e-6, 1e-5, 5e-5, 2e-4] {
            let st = law.normal.step(&c, &mut s, delta, 0.0, 1e-5, &mut d);
            assert!((st.force_n - h.force(delta)).abs() <= 1e-12 * h.force(delta));
            let k = law.normal.stiffness(&c, delta);
            assert!((k - h.tangent_stiffness(delta)).abs() <= 1e-12 * k);
            let u = law.normal.stored_energy(&c, &s, delta);
            assert!((u - h.stored_energy(delta)).abs() <= 1e-12 * u);
        }
    }

    #[test]
    fn mindlin_stiffness_ratio_is_eq_5_17() {
        // k_t/k_n = 8G*a/(2E*a) = 2(1 − ν)/(2 − ν) for identical materials (eq 5-17), both
        // for two grains and for a grain on a rigid wall.
        let g = grain();
        for wall in [false, true] {
            let ratio = 8.0 * g.g_star(wall) / (2.0 * g.e_star(wall));
            let want = crate::contact::mindlin::shear_to_normal_stiffness_ratio(0.4);
            assert!(
                (ratio - want).abs() < 1e-12,
                "wall {wall}: {ratio} vs {want}"
            );
        }
        // 2(1 − 0.4)/(2 − 0.4) = 0.75 (by hand).
        assert!(
            (crate::contact::mindlin::shear_to_normal_stiffness_ratio(0.4) - 0.75).abs() < 1e-15
        );
    }

    #[test]
    fn staggered_energy_telescopes_to_the_spring_work() {
        // Eₙ − Eₙ₋₁ = F(δₙ₋₁)(δₙ − δₙ₋₂)/2 for any overlap history (the spring force's work
        // at the leapfrog mid-step velocity), and over a closed loop starting and ending at
        // the same overlap the booked energy returns to the Hertz energy (less the half
        // step of the staggered form) within O(Δδ²).
        let law = grain().hertz_mindlin(false, 1.0, TensionMode::Allow);
        let c = law
            .normal
            .coefficients(&Bodies::spheres(7.55e-3, 2.11e-3, 7.55e-3, 2.11e-3));
        let mut s = StaggeredSpring::default();
        let mut d = Dissipation::default();
        let n = 400;
        let deltas: Vec<f64> = (0..=n)
            .map(|i| 5e-5 + 4e-5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).sin())
            .collect();
        let mut e = vec![];
        for &x in &deltas {
            e.push(law.normal.step(&c, &mut s, x, 0.0, 1.0, &mut d).stored_j);
        }
        let f = |x: f64| c.k_hertz * x * x.sqrt();
        for k in 2..deltas.len() {
            let work = f(deltas[k - 1]) * (deltas[k] - deltas[k - 2]) / 2.0;
            assert!((e[k] - e[k - 1] - work).abs() < 1e-18, "k = {k}");
        }
        // The staggered form is the state function less half a step's spring work,
        // U(δₙ) − ½F(δₙ)(δₙ − δₙ₋₁), to O(Δδ²) (for a linear spring exactly ½kδₙ₋₁δₙ).
        let u = law.normal.stored_energy(&c, &s, deltas[n]);
        let half = 0.5 * f(deltas[n]) * (deltas[n] - deltas[n - 1]);
        assert!(
            (e[n] - (u - half)).abs() < 1e-3 * u,
            "{} vs {u} − {half}",
            e[n]
        );
    }

    #[test]
    fn stiffness_exchange_closes_the_tangential_ledger() {
        // A contact loaded in shear at a fixed normal overlap, then the normal overlap
        // changes while the shear displacement is held (v_s = 0): the stored force is kept,
        // k_t changes, and stored energy + booked exchange = the work done (zero here).
        let law = grain().hertz_mindlin(false, 10.0, TensionMode::Clamp);
        let bodies = Bodies::spheres(7.55e-3, 2.11e-3, 7.55e-3, 2.11e-3);
        let mut c = Contact::new(law, &bodies);
        let dt = 1e-5;
        let v = V3::new(1e-3, 0.0, 0.0);
        let mut work = 0.0;
        let mut diss = 0.0;
        for _ in 0..50 {
            let st = c.step(5e-5, 0.0, v, dt);
            work += -st.shear_force.dot(&v) * dt; // spring force on b against b's motion
            diss += st.dissipation.total_j();
        }
        let e1 = law.tangential.stored_energy(&c.coeffs.1, &c.tangential);
        for i in 0..50 {
            let d = 5e-5 + 1e-6 * i as f64;
            let st = c.step(d, 0.0, V3::zeros(), dt);
            diss += st.dissipation.total_j();
        }
        let e2 = law.tangential.stored_energy(&c.coeffs.1, &c.tangential);
        // Shear work at the stated rates: the loading phase's staggered energy differs from
        // the trapezoid work by one half-step (F·vΔt/2); the held phase does no work.
        let half_step = 0.5 * c.tangential.spring.fs.norm() * v.norm() * dt;
        assert!((e1 - work).abs() <= half_step + 1e-15, "{e1} vs {work}");
        assert!(e2 < e1, "stiffer contact, same force: less stored");
        // Held force, changing k_t: the booked exchange is exactly the stored energy lost.
        assert!(
            ((e2 + diss) - e1).abs() < 1e-12 * e1,
            "{e2} + {diss} vs {e1}"
        );
    }
}
