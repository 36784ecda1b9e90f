//! The shape of a contact law: a composition **normal × tangential** (eq 6-1,
//! F = F_n + F_s; thesis section 6.2.3), each part with its own per-contact state and each
//! reporting the work it dissipated in the step. The DEM engine ([`crate::dem`]) evaluates
//! every contact through these traits; [`Contact`] drives one contact on its own (tests,
//! benchmarks, single-contact rigs) through the same code.
//!
//! # Law, coefficients, state
//! - A **law** ([`NormalLaw`], [`TangentialLaw`]) holds the parameters of one pair type
//!   (particle–particle or particle–wall; one per species pair once beds are mixed). It is a
//!   small `Copy` value shared by all contacts of that type.
//! - Its **coefficients** are per-contact constants the law derives once from the two
//!   bodies ([`Bodies`]: radii and masses), e.g. the dashpot c = 2ζ√(k·m_eff) of eq 6-22
//!   with m_eff of eq 6-23, or a Hertz law's E* and R* (eq 5-5, 5-6).
//! - Its **state** is the contact's memory, carried from step to step: the previous overlap
//!   for the staggered spring energy, the stored shear force, the arm forces of a Prony
//!   series. States are `Copy` (fixed size), so a contact table is a flat array and the
//!   force loop never allocates.
//!
//! Parts are composed statically ([`Composite`]); the engine is generic over
//! [`ContactLaw`] and is monomorphised for each law, so the composition costs nothing in
//! the hot loop (no trait objects). The laws are pure functions of (law, coefficients,
//! state, kinematics), so a later parallel force loop can evaluate contacts independently
//! and reduce their outputs in a fixed order.
//!
//! # Sign conventions
//! A contact joins body a and body b (for a wall, a is the wall). The unit normal n points
//! from a to b, the overlap δ > 0 in contact (eq 6-2) and its rate δ̇ > 0 while closing.
//! The tangential velocity v_s is that of b's contact point relative to a's, in the tangent
//! plane (eq 6-3, 6-4, 6-6); the increment Δd_s = v_s Δt (eq 6-7). Forces returned act on b
//! (the normal force as a repulsive magnitude along n); a receives the opposite.
//!
//! # Dissipation report (one definition, used everywhere)
//! Each part reports what it dissipated, split into normal viscous, shear viscous and
//! friction work ([`Dissipation`]), through one of two channels:
//! - work that is known when the force is computed — Coulomb slip (the elastic energy a
//!   slip releases, eq 6-29, 6-30, see [`crate::contact::linear`]), or a hereditary law's
//!   internal dissipation — the part adds to the step's [`Dissipation`] tally at once;
//! - the work of a dashpot force (eq 6-21) depends on the velocity over the step. The part
//!   returns its dashpot force ([`NormalStep::damping_n`], [`TangentialStep::damping`]) and
//!   whoever integrates the motion books its work at the velocity it integrates with: the
//!   DEM at the leapfrog mid-step velocity v̄ₙ = (vₙ₋½ + vₙ₊½)/2, the only velocity for which
//!   ΔKE = Σ F·v̄ Δt holds exactly and one known only after the force pass; [`Contact`] at
//!   the rate it is given.
//!
//! Each part also returns the elastic energy it stores after the step (`stored_j`), in the
//! form its integrator's ledger needs (the linear laws: the leapfrog-consistent staggered
//! energy, see [`crate::contact::linear`]), so that Δ(stored) + dissipated = work done on
//! the contact.
//!
//! A part may also run its formula for [`LANES`] contacts side by side
//! ([`NormalLaw::LANES`], [`NormalLaw::step_lanes`], [`TangentialLaw::step_lanes`]): the
//! formula is then written once over [`crate::contact::lanes::Real`] and each lane gives the
//! bits of the one-contact step (the linear law and Hertz–Mindlin; the Prony–Hertz law and
//! the mixed-bed tables compute one contact at a time).
//!
//! Left out (not needed by any law yet): rolling and twisting resistance parts, adhesion.

use super::lanes::{Lanes, Vec3, LANES};
use nalgebra::Vector3;
use serde::{de::DeserializeOwned, Serialize};
use std::fmt::Debug;

type V3 = Vector3<f64>;

/// Work dissipated by one contact (or a set of contacts) in one step, split by mechanism (J).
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

/// The two bodies of a contact: what a law's coefficients may depend on. A wall is body a
/// with infinite radius and mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bodies {
    /// Radius of body a, m (`f64::INFINITY` for a wall).
    pub radius_a_m: f64,
    /// Radius of body b, m.
    pub radius_b_m: f64,
    /// Mass of body a, kg (`f64::INFINITY` for a wall).
    pub mass_a_kg: f64,
    /// Mass of body b, kg.
    pub mass_b_kg: f64,
    /// Species of body a (0 for a wall or a single-species bed; [`crate::contact::mixed`]).
    pub species_a: u8,
    /// Species of body b.
    pub species_b: u8,
}

impl Bodies {
    /// Two spheres.
    pub fn spheres(radius_a_m: f64, mass_a_kg: f64, radius_b_m: f64, mass_b_kg: f64) -> Self {
        Self {
            radius_a_m,
            radius_b_m,
            mass_a_kg,
            mass_b_kg,
            species_a: 0,
            species_b: 0,
        }
    }
    /// The same bodies with species `a` and `b`.
    pub fn with_species(mut self, a: u8, b: u8) -> Self {
        self.species_a = a;
        self.species_b = b;
        self
    }
    /// A sphere against a rigid planar wall.
    pub fn sphere_wall(radius_m: f64, mass_kg: f64) -> Self {
        Self::spheres(f64::INFINITY, f64::INFINITY, radius_m, mass_kg)
    }
    /// Effective mass, eq 6-23: m_a m_b/(m_a + m_b); the sphere's mass against a wall.
    pub fn effective_mass(&self) -> f64 {
        super::damping::effective_mass(self.mass_a_kg, self.mass_b_kg)
    }
    /// Effective radius R*, eq 5-6; the sphere's radius against a wall.
    pub fn effective_radius(&self) -> f64 {
        super::hertz::effective_radius(self.radius_a_m, self.radius_b_m)
    }
}

/// What a normal law returns for one step of a touching contact (`T` = [`Lanes`]: for
/// [`LANES`] contacts, [`NormalLaw::step_lanes`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NormalStep<T = f64> {
    /// Total normal force on b along n, N (repulsive positive).
    pub force_n: T,
    /// Its elastic part, N: the force the Coulomb limit (eq 6-29) is taken from.
    pub elastic_n: T,
    /// Its dashpot part, N (`force_n − elastic_n`); its work is the normal viscous
    /// dissipation, booked at the integrator's velocity (module docs).
    pub damping_n: T,
    /// Elastic energy the ledger books as stored in the normal part after the step, J.
    pub stored_j: T,
    /// Contact radius a, m, for a tangential part whose stiffness follows it (Mindlin,
    /// eq 5-16); 0 for laws without a contact area (the linear spring).
    pub contact_radius_m: T,
}

impl NormalStep<Lanes> {
    /// Lane `l`'s step.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> NormalStep {
        NormalStep {
            force_n: self.force_n.0[l],
            elastic_n: self.elastic_n.0[l],
            damping_n: self.damping_n.0[l],
            stored_j: self.stored_j.0[l],
            contact_radius_m: self.contact_radius_m.0[l],
        }
    }
}

/// What a tangential law returns for one step of a touching contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TangentialStep {
    /// Total tangential force on b (spring + dashpot), N.
    pub force: V3,
    /// Its dashpot part, N; its work is the shear viscous dissipation, booked at the
    /// integrator's velocity (module docs).
    pub damping: V3,
    /// Whether the contact is at the Coulomb limit (sliding) this step.
    pub sliding: bool,
    /// Elastic energy the ledger books as stored in the tangential part after the step, J.
    pub stored_j: f64,
}

/// What a tangential law returns for [`LANES`] touching contacts
/// ([`TangentialLaw::step_lanes`]): [`TangentialStep`] lane by lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialLanes {
    /// Total tangential force on b (spring + dashpot), N.
    pub force: Vec3<Lanes>,
    /// Its dashpot part, N.
    pub damping: Vec3<Lanes>,
    /// Whether each contact is at the Coulomb limit this step.
    pub sliding: [bool; LANES],
    /// Elastic energy booked as stored after the step, J.
    pub stored_j: Lanes,
}

/// The normal part of a contact law.
pub trait NormalLaw: Copy + Debug + Send + Sync {
    /// Per-contact constants derived once from the two bodies.
    type Coeffs: Copy + Debug + Default + PartialEq + Send + Sync;
    /// Per-contact memory (its `Default` is a contact never seen before).
    type State: Copy + Debug + Default + PartialEq + Send + Sync + Serialize + DeserializeOwned;

    /// The contact's coefficients from its bodies.
    fn coefficients(&self, bodies: &Bodies) -> Self::Coeffs;

    /// Advance a touching contact (δ > 0) by one step of length `dt_s` at overlap δ and
    /// overlap rate δ̇. Work known now goes into `dissipated`; the dashpot force is returned.
    fn step(
        &self,
        c: &Self::Coeffs,
        s: &mut Self::State,
        overlap_m: f64,
        overlap_rate_m_s: f64,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> NormalStep;

    /// Whether [`Self::step_lanes`] is written over [`Lanes`] (the law's one formula run
    /// for [`LANES`] contacts side by side); the DEM pair loop then computes its touching
    /// contacts that way. Default: no, and the pair loop computes them one at a time.
    const LANES: bool = false;

    /// [`Self::step`] for [`LANES`] touching contacts at once, each lane exactly as
    /// [`Self::step`] would step that contact (the same bits), work known now into its own
    /// lane of `dissipated`. Default: one lane at a time through [`Self::step`].
    #[inline(always)]
    fn step_lanes(
        &self,
        c: &[Self::Coeffs; LANES],
        s: &mut [Self::State; LANES],
        overlap_m: Lanes,
        overlap_rate_m_s: Lanes,
        dt_s: f64,
        dissipated: &mut [Dissipation; LANES],
    ) -> NormalStep<Lanes> {
        let mut out = [NormalStep::default(); LANES];
        for (l, o) in out.iter_mut().enumerate() {
            *o = self.step(
                &c[l],
                &mut s[l],
                overlap_m.0[l],
                overlap_rate_m_s.0[l],
                dt_s,
                &mut dissipated[l],
            );
        }
        NormalStep {
            force_n: Lanes::from_fn(|l| out[l].force_n),
            elastic_n: Lanes::from_fn(|l| out[l].elastic_n),
            damping_n: Lanes::from_fn(|l| out[l].damping_n),
            stored_j: Lanes::from_fn(|l| out[l].stored_j),
            contact_radius_m: Lanes::from_fn(|l| out[l].contact_radius_m),
        }
    }

    /// The contact opened this step at overlap δ ≤ 0: returns the energy the ledger books as
    /// stored in the normal part at this step (work a hereditary law knows it dissipated in
    /// the step goes into `dissipated`) and leaves the state as [`Self::apart`] does, or, for
    /// a law that [remembers](Self::remembers) its history, recovering ([`Self::recover`]).
    fn separate(
        &self,
        c: &Self::Coeffs,
        s: &mut Self::State,
        overlap_m: f64,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> f64;

    /// The pair is listed (a neighbour) but not touching this step, and its state holds no
    /// memory ([`Self::remembers`] is false): set it to that of a contact known to be apart.
    /// Called for every listed open pair at every step — most of a bed's list: write only
    /// when the state differs, so that a pair long apart leaves its cache line clean.
    fn apart(&self, s: &mut Self::State);

    /// Whether an open contact's state still holds memory that must go on evolving while it
    /// is apart — a hereditary law's dent recovering at zero force. The engine then calls
    /// [`Self::recover`] at every step the contact stays open (and listed), instead of
    /// [`Self::apart`]. Default: no memory survives opening.
    #[inline(always)]
    fn remembers(&self, _s: &Self::State) -> bool {
        false
    }

    /// One step of an open contact that [remembers](Self::remembers), at geometric overlap
    /// δ ≤ 0: the memory evolves at zero force (work the law dissipates goes into
    /// `dissipated`; the ledger books no stored energy for an open contact), and is dropped
    /// as [`Self::apart`] does once nothing of it is left. Default: [`Self::apart`].
    #[inline(always)]
    fn recover(
        &self,
        _c: &Self::Coeffs,
        s: &mut Self::State,
        _overlap_m: f64,
        _dt_s: f64,
        _dissipated: &mut Dissipation,
    ) {
        self.apart(s);
    }

    /// Elastic energy stored at overlap δ with state `s`, as a state function (J): what the
    /// ledger takes when it is reset from positions and stored forces.
    fn stored_energy(&self, c: &Self::Coeffs, s: &Self::State, overlap_m: f64) -> f64;

    /// Tangent normal stiffness dF/dδ at overlap δ (N/m), for the time-step limit (eq 6-17).
    fn stiffness(&self, c: &Self::Coeffs, overlap_m: f64) -> f64;

    /// Dashpot coefficient dF/dδ̇ at overlap δ (N·s/m), for the damped time-step limit.
    fn damping(&self, c: &Self::Coeffs, overlap_m: f64) -> f64;

    /// Contact radius at overlap δ (m), as [`NormalStep::contact_radius_m`] reports it.
    fn contact_radius(&self, _c: &Self::Coeffs, _overlap_m: f64) -> f64 {
        0.0
    }

    /// The state of a contact found at overlap δ in a bed at rest (a world built on a bed
    /// packed under another law): the law's own equilibrium memory, e.g. a hereditary law
    /// fully relaxed at δ. Default: a contact never seen before.
    fn settled(&self, _c: &Self::Coeffs, _overlap_m: f64) -> Self::State {
        Self::State::default()
    }

    /// Fix the time step the law will be stepped with (a law may cache per-step factors;
    /// stepping with another step stays correct, only slower). Default: nothing to cache.
    fn prepare(&mut self, _dt_s: f64) {}
}

/// The tangential part of a contact law.
pub trait TangentialLaw: Copy + Debug + Send + Sync {
    /// Per-contact constants derived once from the two bodies.
    type Coeffs: Copy + Debug + Default + PartialEq + Send + Sync;
    /// Per-contact memory (its `Default` is a relaxed contact).
    type State: Copy + Debug + Default + PartialEq + Send + Sync + Serialize + DeserializeOwned;

    /// The contact's coefficients from its bodies.
    fn coefficients(&self, bodies: &Bodies) -> Self::Coeffs;

    /// Whether this law can transmit a tangential force (and hence a torque) at all; when it
    /// cannot, the engine skips the tangential part.
    fn active(&self) -> bool;

    /// Advance a touching contact by one step at tangential velocity `v_s`, after the
    /// normal part returned `normal`. Work known now (slip) goes into `dissipated`.
    fn step(
        &self,
        c: &Self::Coeffs,
        s: &mut Self::State,
        v_s: &V3,
        normal: &NormalStep,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> TangentialStep;

    /// Whether [`Self::step_lanes`] is written over [`Lanes`] ([`NormalLaw::LANES`]).
    const LANES: bool = false;

    /// For [`LANES`] touching contacts at once: each state carried into the new tangent
    /// plane with `carry` (as [`Self::transport`] does) or, where `fresh` (the contact did
    /// not touch at the last step), reset to its `Default`; then [`Self::step`] — each lane
    /// exactly as the one-contact path would step it (the same bits). Default: one lane at
    /// a time through [`Self::transport`] and [`Self::step`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn step_lanes(
        &self,
        c: &[Self::Coeffs; LANES],
        s: &mut [Self::State; LANES],
        fresh: [bool; LANES],
        carry: impl Fn(Vec3<Lanes>) -> Vec3<Lanes>,
        v_s: &Vec3<Lanes>,
        normal: &NormalStep<Lanes>,
        dt_s: f64,
        dissipated: &mut [Dissipation; LANES],
    ) -> TangentialLanes {
        let mut out = [TangentialStep::default(); LANES];
        for (l, o) in out.iter_mut().enumerate() {
            if fresh[l] {
                s[l] = Default::default();
            } else {
                // The carry is lane by lane: this contact's vector in its own lane.
                Self::transport(&mut s[l], |fs| {
                    let mut v = Vec3::<Lanes>::zeros();
                    (v.x.0[l], v.y.0[l], v.z.0[l]) = (fs.x, fs.y, fs.z);
                    carry(v).lane(l)
                });
            }
            *o = self.step(
                &c[l],
                &mut s[l],
                &v_s.lane(l),
                &normal.lane(l),
                dt_s,
                &mut dissipated[l],
            );
        }
        TangentialLanes {
            force: Vec3::<Lanes>::from_fn(|l| out[l].force),
            damping: Vec3::<Lanes>::from_fn(|l| out[l].damping),
            sliding: std::array::from_fn(|l| out[l].sliding),
            stored_j: Lanes::from_fn(|l| out[l].stored_j),
        }
    }

    /// The contact opened this step (its state already carried into the tangent plane of
    /// the step, `v_s` the tangential velocity as in [`Self::step`]): the normal force is
    /// zero, so the Coulomb limit is zero and the stored state slides back to relaxed. The
    /// energy that releases is booked into `dissipated`; the state is left relaxed.
    fn separate(
        &self,
        c: &Self::Coeffs,
        s: &mut Self::State,
        v_s: &V3,
        dt_s: f64,
        dissipated: &mut Dissipation,
    );

    /// Carry every stored tangential vector into the new tangent plane with `carry` (the
    /// geometry of the turning normal is the engine's, see [`crate::dem::engine`]).
    fn transport(s: &mut Self::State, carry: impl FnOnce(V3) -> V3);

    /// Elastic energy stored in state `s`, as a state function (J).
    fn stored_energy(&self, c: &Self::Coeffs, s: &Self::State) -> f64;

    /// Tangent shear stiffness (N/m) under the normal step `normal`, for the time-step limit.
    fn stiffness(&self, c: &Self::Coeffs, normal: &NormalStep) -> f64;

    /// Shear dashpot coefficient (N·s/m) under the normal step `normal`, for the damped
    /// time-step limit.
    fn damping(&self, c: &Self::Coeffs, normal: &NormalStep) -> f64;
}

/// A complete contact law: a normal and a tangential part.
pub trait ContactLaw: Copy + Debug + Send + Sync {
    /// The normal part.
    type Normal: NormalLaw;
    /// The tangential part.
    type Tangential: TangentialLaw;
    /// The normal part.
    fn normal(&self) -> &Self::Normal;
    /// The tangential part.
    fn tangential(&self) -> &Self::Tangential;
    /// Fix the time step both parts will be stepped with ([`NormalLaw::prepare`]).
    fn prepare(&mut self, dt_s: f64);
    /// Both parts' coefficients for a contact between `bodies`.
    fn coefficients(&self, bodies: &Bodies) -> Coeffs<Self> {
        (
            self.normal().coefficients(bodies),
            self.tangential().coefficients(bodies),
        )
    }
}

/// A contact's coefficients under law `L` (normal, tangential).
pub type Coeffs<L> = (
    <<L as ContactLaw>::Normal as NormalLaw>::Coeffs,
    <<L as ContactLaw>::Tangential as TangentialLaw>::Coeffs,
);
/// The normal part's state under law `L`.
pub type NormalState<L> = <<L as ContactLaw>::Normal as NormalLaw>::State;
/// The tangential part's state under law `L`.
pub type TangentialState<L> = <<L as ContactLaw>::Tangential as TangentialLaw>::State;

/// The static composition normal × tangential.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Composite<N, T> {
    /// Normal part.
    pub normal: N,
    /// Tangential part.
    pub tangential: T,
}

impl<N: NormalLaw, T: TangentialLaw> ContactLaw for Composite<N, T> {
    type Normal = N;
    type Tangential = T;
    #[inline(always)]
    fn normal(&self) -> &N {
        &self.normal
    }
    #[inline(always)]
    fn tangential(&self) -> &T {
        &self.tangential
    }
    fn prepare(&mut self, dt_s: f64) {
        self.normal.prepare(dt_s);
    }
}

/// Result of one step of a standalone [`Contact`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStep {
    /// Normal force magnitude (N).
    pub normal_force_n: f64,
    /// Tangential force vector (N).
    pub shear_force: V3,
    /// Whether the contact slid.
    pub sliding: bool,
    /// Work dissipated this step, by mechanism; the dashpots' work at the rates given.
    pub dissipation: Dissipation,
    /// Elastic energy stored after the step (normal + tangential, as the parts book it), J.
    pub stored_j: f64,
}

/// One contact on its own: a law, the contact's coefficients and its state, driven by a
/// prescribed overlap and tangential velocity. It runs the same part functions the DEM
/// engine runs; the dashpots' work is booked at the rates the caller gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact<L: ContactLaw> {
    /// The law.
    pub law: L,
    /// The contact's coefficients (normal, tangential).
    pub coeffs: Coeffs<L>,
    /// Normal state.
    pub normal: NormalState<L>,
    /// Tangential state.
    pub tangential: TangentialState<L>,
    touching: bool,
}

impl<L: ContactLaw> Contact<L> {
    /// A fresh contact between `bodies`.
    pub fn new(law: L, bodies: &Bodies) -> Self {
        Self::with_coefficients(law, law.coefficients(bodies))
    }

    /// A fresh contact with coefficients given directly.
    pub fn with_coefficients(law: L, coeffs: Coeffs<L>) -> Self {
        Self {
            law,
            coeffs,
            normal: Default::default(),
            tangential: Default::default(),
            touching: false,
        }
    }

    /// One step: overlap δ and its rate δ̇ at the step, tangential velocity `v_s` of b
    /// relative to a (the increment is v_s Δt, eq 6-7). The rates are also the velocities
    /// at which the dashpots' work is booked; pass the step's mid-point rates for a
    /// second-order work estimate.
    pub fn step(
        &mut self,
        overlap_m: f64,
        overlap_rate_m_s: f64,
        v_s: V3,
        dt_s: f64,
    ) -> ContactStep {
        let mut d = Dissipation::default();
        let (cn, ct) = &self.coeffs;
        if overlap_m <= 0.0 {
            let mut stored_j = 0.0;
            let nlaw = self.law.normal();
            if self.touching {
                self.touching = false;
                stored_j = nlaw.separate(cn, &mut self.normal, overlap_m, dt_s, &mut d);
                if self.law.tangential().active() {
                    self.law
                        .tangential()
                        .separate(ct, &mut self.tangential, &v_s, dt_s, &mut d);
                }
            } else if nlaw.remembers(&self.normal) {
                nlaw.recover(cn, &mut self.normal, overlap_m, dt_s, &mut d);
            } else {
                nlaw.apart(&mut self.normal);
            }
            return ContactStep {
                normal_force_n: 0.0,
                shear_force: V3::zeros(),
                sliding: false,
                dissipation: d,
                stored_j,
            };
        }
        self.touching = true;
        let n = self.law.normal().step(
            cn,
            &mut self.normal,
            overlap_m,
            overlap_rate_m_s,
            dt_s,
            &mut d,
        );
        d.normal_viscous_j += n.damping_n * overlap_rate_m_s * dt_s;
        let mut stored_j = n.stored_j;
        let (shear_force, sliding) = if self.law.tangential().active() {
            let t = self
                .law
                .tangential()
                .step(ct, &mut self.tangential, &v_s, &n, dt_s, &mut d);
            d.shear_viscous_j -= t.damping.dot(&v_s) * dt_s;
            stored_j += t.stored_j;
            (t.force, t.sliding)
        } else {
            (V3::zeros(), false)
        };
        ContactStep {
            normal_force_n: n.force_n,
            shear_force,
            sliding,
            dissipation: d,
            stored_j,
        }
    }

    /// Elastic energy stored at overlap δ as a state function (J).
    pub fn stored_energy(&self, overlap_m: f64) -> f64 {
        let (cn, ct) = &self.coeffs;
        if overlap_m <= 0.0 {
            return 0.0;
        }
        self.law.normal().stored_energy(cn, &self.normal, overlap_m)
            + self.law.tangential().stored_energy(ct, &self.tangential)
    }
}
