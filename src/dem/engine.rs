//! The DEM world: particles (structure of arrays), the walls of a rigid box, persistent
//! contacts, the leapfrog step (eq 6-12..6-16) and the per-step energy ledger.
//!
//! The world is generic over its contact law `L` ([`crate::contact::ContactLaw`], default
//! the thesis's linear law): each contact's forces, stored energy and dissipation come
//! from `L`'s normal and tangential parts, monomorphised into the force loop. The engine
//! keeps the geometry: detection, overlap and contact velocity (eq 6-2..6-6), carrying the
//! stored shear state into the new tangent plane ([`ShearRotation`]), and the ledger.
//!
//! Sign conventions: for a particle pair (a, b) with a < b the unit normal n points from a
//! to b, the overlap is δ = R_a + R_b − |x_b − x_a| (eq 6-2), and u is the velocity of b's
//! contact point relative to a's (eq 6-3, 6-4). The force on b is f_n·n + F_s (+ dashpots),
//! on a its opposite. A wall has an inward unit normal m and plays the role of a.

use super::forces::{self, Acc, Fault, ForceSums, Kin};
pub use super::forces::{
    DOMAINS, PARALLEL_MIN_PARTICLES, PREFETCH_MIN_PARTICLES, WALL_APART, WALL_RECOVERING,
    WALL_TOUCHING,
};
use super::isa;
use super::ledger::Ledger;
use super::motion::Motion;
use super::params::{ContactOptions, PairParams, ShearRotation};
use crate::contact::lanes::{Real, Vec3};
use crate::contact::law::{
    Bodies, Coeffs, ContactLaw, NormalLaw, NormalState, NormalStep, TangentialLaw, TangentialState,
};
use crate::contact::{LinearLaw, TensionMode};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// A planar wall fixed to the box: the box interior is `normal · (x − X_box) > offset`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Inward unit normal.
    pub normal: V3,
    /// Plane offset along the normal in the box frame, m.
    pub offset: f64,
}

/// Supplies the box displacement at the next step, given the force the particles exert on
/// the box now. A prescribed motion ignores the force; a shaker-driven box integrates it.
pub trait BoxDriver {
    /// The box displacement at `t_next` (= tₙ + Δt), given the force of the particles on the
    /// box at tₙ (N).
    fn next_displacement(&mut self, t_next: f64, force_on_box: &V3) -> V3;
}

/// A [`BoxDriver`] following a prescribed [`Motion`].
pub struct Prescribed<'a>(pub &'a dyn Motion);

impl BoxDriver for Prescribed<'_> {
    fn next_displacement(&mut self, t_next: f64, _f: &V3) -> V3 {
        self.0.displacement(t_next)
    }
}

/// One candidate pair from the neighbour list and its contact history under law `L`.
///
/// Serialised (settled-bed checkpoints) with the states' own fields flattened in; for the
/// linear law: `i`, `j`, `n`, `touching`, `delta_prev`, `fs`, `sliding`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Pair<L: ContactLaw = LinearLaw> {
    /// First particle (i < j).
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Contact normal at the last step (for carrying the tangential state into the new
    /// tangent plane).
    pub n: V3,
    /// Whether the pair touched at the last step.
    pub touching: bool,
    /// The normal law's state.
    #[serde(flatten)]
    pub normal: NormalState<L>,
    /// The tangential law's state.
    #[serde(flatten)]
    pub tangential: TangentialState<L>,
    #[serde(skip)]
    pub(super) coeffs: Coeffs<L>,
}

impl<L: ContactLaw> Pair<L> {
    /// The pair's history only (coefficients zeroed; they are rebuilt on load).
    pub fn history(&self) -> Pair<L> {
        Pair {
            coeffs: Default::default(),
            ..*self
        }
    }

    /// Take `other`'s contact history (normal, touching flag, law states), keeping this
    /// pair's coefficients.
    fn take_history(&mut self, other: &Pair<L>) {
        self.n = other.n;
        self.touching = other.touching;
        self.normal = other.normal;
        self.tangential = other.tangential;
    }
}

/// The contact state of one (particle, wall) combination under law `L`. Whether it may
/// hold state from the last step is kept apart, in [`World::wall_touching`], so that the
/// force pass reads a contact's state only while it touches (a large bed's particles are
/// mostly far from every wall but the floor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact<L: ContactLaw = LinearLaw> {
    /// The normal law's state.
    pub normal: NormalState<L>,
    /// The tangential law's state.
    pub tangential: TangentialState<L>,
}

impl<L: ContactLaw> Default for WallContact<L> {
    fn default() -> Self {
        Self {
            normal: Default::default(),
            tangential: Default::default(),
        }
    }
}

/// Per-step counters (contacts and forces) from the last step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StepStats {
    /// Touching particle–particle contacts.
    pub pp_contacts: usize,
    /// Touching particle–wall contacts.
    pub pw_contacts: usize,
    /// Contacts sliding (at the Coulomb limit).
    pub sliding_contacts: usize,
    /// Sum of normal force magnitudes over touching contacts, N.
    pub normal_force_sum_n: f64,
    /// Sum over particles of |unbalanced force| = |F_contacts + m g|, N.
    pub unbalanced_force_sum_n: f64,
    /// Largest unbalanced force, N.
    pub unbalanced_force_max_n: f64,
}

impl StepStats {
    /// Mean contact normal force, N.
    pub fn mean_contact_force_n(&self) -> f64 {
        self.normal_force_sum_n / (self.pp_contacts + self.pw_contacts).max(1) as f64
    }
    /// Mean unbalanced force per particle over the mean contact force (section 6.3 criterion).
    pub fn unbalanced_ratio(&self, n: usize) -> f64 {
        (self.unbalanced_force_sum_n / n.max(1) as f64) / self.mean_contact_force_n()
    }
    /// Coordination number: contacts per particle, counting each pair contact twice and each
    /// wall contact once.
    pub fn coordination_number(&self, n: usize) -> f64 {
        (2 * self.pp_contacts + self.pw_contacts) as f64 / n.max(1) as f64
    }
    /// Fraction of touching contacts that slide.
    pub fn sliding_fraction(&self) -> f64 {
        self.sliding_contacts as f64 / (self.pp_contacts + self.pw_contacts).max(1) as f64
    }
}

/// Description of a world with the thesis's linear contacts (Table 7.1 style parameters).
#[derive(Debug, Clone)]
pub struct WorldSpec {
    /// Particle centres, m.
    pub positions: Vec<V3>,
    /// Radii, m.
    pub radii: Vec<f64>,
    /// Masses, kg.
    pub masses: Vec<f64>,
    /// Walls of the box.
    pub walls: Vec<Wall>,
    /// Escape planes: a particle whose centre has `normal·(x − X) < offset` has left the box.
    pub escape: Vec<Wall>,
    /// Particle–particle properties.
    pub pp: PairParams,
    /// Particle–wall properties.
    pub pw: PairParams,
    /// Contact-model options.
    pub options: ContactOptions,
    /// Gravity, m/s².
    pub gravity: V3,
    /// Time step, s; `None` = the default step ([`StepLimit::default_step_s`]).
    pub time_step_s: Option<f64>,
}

impl WorldSpec {
    /// The same world as a [`Setup`] with the linear laws its parameters describe.
    pub fn into_setup(self) -> Setup<LinearLaw> {
        let tension = self.options.normal_tension;
        Setup {
            pp: self.pp.law(tension),
            pw: self.pw.law(tension),
            shear_rotation: self.options.shear_rotation,
            positions: self.positions,
            radii: self.radii,
            masses: self.masses,
            walls: self.walls,
            escape: self.escape,
            gravity: self.gravity,
            time_step_s: self.time_step_s,
            phase: "shaking",
        }
    }
}

/// Description of a world under any contact law `L`.
#[derive(Debug, Clone)]
pub struct Setup<L> {
    /// Particle centres, m.
    pub positions: Vec<V3>,
    /// Radii, m.
    pub radii: Vec<f64>,
    /// Masses, kg.
    pub masses: Vec<f64>,
    /// Walls of the box.
    pub walls: Vec<Wall>,
    /// Escape planes (see [`WorldSpec::escape`]).
    pub escape: Vec<Wall>,
    /// Particle–particle law.
    pub pp: L,
    /// Particle–wall law.
    pub pw: L,
    /// How stored tangential vectors follow a turning contact normal.
    pub shear_rotation: ShearRotation,
    /// Gravity, m/s².
    pub gravity: V3,
    /// Time step, s; `None` = the default step ([`StepLimit::default_step_s`]).
    pub time_step_s: Option<f64>,
    /// What the world is for ("shaking", "packing"), named in its errors.
    pub phase: &'static str,
}

/// The mode of eq 6-17 that sets a time-step limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StepMode {
    /// Translation against the body's summed contact stiffness: √(m/Σ max(k_n, k_s)).
    Translational,
    /// The tangential mode of a sphere free to roll: its contact points move against the
    /// shear springs with translation and rotation coupled, ω² = Σ k_s (1/m + R²/I), which
    /// is 3.5 Σk_s/m for a solid sphere (I = ⅖mR²): t = 1/ω = √(m/(3.5 Σk_s)). It bounds
    /// the rotational estimate √(I/Σk_sR²) of eq 6-17 from below.
    Tangential,
}

/// A time-step limit, eq 6-17 as PFC applies it (section 6.2.2), and what sets it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepLimit {
    /// The critical step t_crit of eq 6-17, s: the minimum over bodies and modes.
    pub critical_s: f64,
    /// The mode that sets it.
    pub mode: StepMode,
    /// That mode's damping ratio ζ; above 0.75 it shortens t_crit by
    /// [`damping_step_factor`].
    pub damping_ratio: f64,
    /// The body that sets it; `None` for a body with one contact (before contacts form).
    pub particle: Option<usize>,
    /// That body's particle contacts counted in the sum.
    pub pair_contacts: usize,
    /// That body's wall contacts counted in the sum.
    pub wall_contacts: usize,
}

impl StepLimit {
    /// The largest step the world accepts, [`SAFETY_FACTOR`] × t_crit (the thesis's PFC
    /// never steps beyond it, section 6.2.2), s.
    pub fn max_step_s(&self) -> f64 {
        SAFETY_FACTOR * self.critical_s
    }
    /// The default step, [`DEFAULT_STEP_FACTOR`] × t_crit, s.
    pub fn default_step_s(&self) -> f64 {
        DEFAULT_STEP_FACTOR * self.critical_s
    }
    fn describe(&self) -> String {
        let mode = match self.mode {
            StepMode::Translational => "translational mode √(m/Σk)",
            StepMode::Tangential => "tangential (rolling) mode √(m/(3.5 Σk_s))",
        };
        let damped = match damping_step_factor(self.damping_ratio) {
            f if f < 1.0 => format!(
                ", shortened ×{f:.3} by its damping ratio ζ = {:.3} (2(√(1+ζ²) − ζ))",
                self.damping_ratio
            ),
            _ => String::new(),
        };
        match self.particle {
            Some(i) => format!(
                "{mode} of particle {i} with {} particle and {} wall contacts{damped}",
                self.pair_contacts, self.wall_contacts
            ),
            None => {
                format!("{mode} of the lightest particle with its stiffest single contact{damped}")
            }
        }
    }
}

/// Accumulates each body's contact stiffness for eq 6-17.
struct Stiffness {
    translational: f64,
    /// Σ c of the contacts' stiffer parts (N·s/m).
    translational_c: f64,
    tangential_omega2: f64,
    /// Σ c_s (1/m + R²/I) = 2ζω of the tangential mode (1/s).
    tangential_c: f64,
    pairs: usize,
    walls: usize,
}

/// The factor a damping ratio ζ takes off the stable step of the staggered (leapfrog)
/// integrator, whose dashpots see the half-step velocity vₙ₋½: Δt_stable = (2/ω)(√(1+ζ²) − ζ)
/// (the central-difference limit with damping, Belytschko, Liu & Moran, *Nonlinear Finite
/// Elements*, §6.2.1; checked against the roots of the recurrence in `tests/dem_engine.rs`).
/// Eq 6-17's √(m/k) = 1/ω is half the undamped limit 2/ω, so the critical step is
/// t_crit = (1/ω)·min(1, 2(√(1+ζ²) − ζ)): unchanged up to ζ = 0.75, 0.83/ω at ζ = 1,
/// 0.32/ω at ζ = 3.
pub fn damping_step_factor(zeta: f64) -> f64 {
    if zeta > 0.0 {
        (2.0 * ((1.0 + zeta * zeta).sqrt() - zeta)).min(1.0)
    } else {
        1.0
    }
}

impl Stiffness {
    const ZERO: Self = Stiffness {
        translational: 0.0,
        translational_c: 0.0,
        tangential_omega2: 0.0,
        tangential_c: 0.0,
        pairs: 0,
        walls: 0,
    };

    /// Add one contact of `law` with coefficients `c` at overlap `delta` to this body
    /// (mass `m`, radius `r`).
    fn add<L: ContactLaw>(
        &mut self,
        law: &L,
        c: &Coeffs<L>,
        (m, r): (f64, f64),
        delta: f64,
        wall: bool,
    ) {
        let (cn, ct) = c;
        let kn = law.normal().stiffness(cn, delta);
        let c_n = law.normal().damping(cn, delta);
        let normal = NormalStep {
            force_n: kn * delta,
            elastic_n: kn * delta,
            contact_radius_m: law.normal().contact_radius(cn, delta),
            ..Default::default()
        };
        let (ks, c_s) = if law.tangential().active() {
            (
                law.tangential().stiffness(ct, &normal),
                law.tangential().damping(ct, &normal),
            )
        } else {
            (0.0, 0.0)
        };
        self.translational += kn.max(ks);
        self.translational_c += if kn >= ks { c_n } else { c_s };
        // R²/I = 1/(0.4 m) for a solid sphere.
        let coupling = 1.0 / m + r * r / (0.4 * m * r * r);
        self.tangential_omega2 += ks * coupling;
        self.tangential_c += c_s * coupling;
        if wall {
            self.walls += 1;
        } else {
            self.pairs += 1;
        }
    }

    /// This body's limit (mass `m`), if it has any stiffness.
    fn limit(&self, m: f64, particle: Option<usize>) -> Option<StepLimit> {
        // ζ = c/(2√(mk)) of the translational mode; ζ = (2ζω)/(2ω) of the tangential one.
        let zeta_tr = self.translational_c / (2.0 * (m * self.translational).sqrt());
        let omega_tg = self.tangential_omega2.sqrt();
        let zeta_tg = self.tangential_c / (2.0 * omega_tg);
        let t_tr = (m / self.translational).sqrt() * damping_step_factor(zeta_tr);
        let t_tg = damping_step_factor(zeta_tg) / omega_tg;
        let (critical_s, mode, damping_ratio) = if t_tg < t_tr {
            (t_tg, StepMode::Tangential, zeta_tg)
        } else {
            (t_tr, StepMode::Translational, zeta_tr)
        };
        critical_s.is_finite().then_some(StepLimit {
            critical_s,
            mode,
            damping_ratio: if damping_ratio.is_finite() {
                damping_ratio
            } else {
                0.0
            },
            particle,
            pair_contacts: self.pairs,
            wall_contacts: self.walls,
        })
    }
}

fn tighter(a: Option<StepLimit>, b: Option<StepLimit>) -> Option<StepLimit> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.critical_s < x.critical_s { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// The critical step of eq 6-17, t_crit = min(√(m/max(k_n, k_s)), √(m/(3.5 k_s))), for a
/// body of mass `min_mass` and radius `min_radius` with a single contact of the stiffer
/// type (before contacts form; particle–particle only when `with_pairs`): the
/// translational and the tangential (rolling) mode ([`StepMode`]), each shortened by
/// [`damping_step_factor`] of its damping ratio. A world also sums each body's actual
/// contacts ([`World::step_limit`]).
pub fn critical_time_step(
    min_mass: f64,
    min_radius: f64,
    pp: &PairParams,
    pw: &PairParams,
    with_pairs: bool,
) -> f64 {
    let (pp, pw) = (pp.law(TensionMode::Clamp), pw.law(TensionMode::Clamp));
    single_contact_limit((min_mass, min_radius, 0), &pp, &pw, with_pairs, true)
        .map_or(f64::INFINITY, |l| l.critical_s)
}

/// The limit of one body with one contact of each type, taken one at a time.
fn single_contact_limit<L: ContactLaw>(
    (m, r, species): (f64, f64, u8),
    pp: &L,
    pw: &L,
    with_pairs: bool,
    with_walls: bool,
) -> Option<StepLimit> {
    let mut best = None;
    if with_pairs {
        let mut s = Stiffness::ZERO;
        let c = pp.coefficients(&Bodies::spheres(r, m, r, m).with_species(species, species));
        s.add(pp, &c, (m, r), 0.0, false);
        best = tighter(best, s.limit(m, None));
    }
    if with_walls {
        let mut s = Stiffness::ZERO;
        let c = pw.coefficients(&Bodies::sphere_wall(r, m).with_species(0, species));
        s.add(pw, &c, (m, r), 0.0, true);
        best = tighter(best, s.limit(m, None));
    }
    best
}

/// Safety factor on the critical step (section 6.2.2): the thesis's PFC takes
/// 0.8 × t_crit, and the world refuses any larger step.
pub const SAFETY_FACTOR: f64 = 0.8;

/// How often (in steps, besides every neighbour-list rebuild) a running world re-evaluates
/// eq 6-17 on its current contacts: one pass over the neighbour list and the walls,
/// without the contact laws (with the rebuild checks, under 0.5 % of the 200-sphere
/// benchmark's instructions, callgrind).
pub const LIMIT_CHECK_STEPS: u64 = 100;

/// The default step as a fraction of t_crit. Measured on the 200-sphere Table 7.1 bed at
/// 50 Hz, 1.6 g (t_crit ≈ 1.2e-4 s, 8 seeds): the dissipated power at any step up to
/// 0.75 t_crit is within 1 % of its value at 5e-6 s (at 0.25 t_crit, 3.0e-5 s:
/// −0.25 % ± 0.58 %), while the ledger's closure error grows as Δt² (5e-4 at 0.25 t_crit,
/// 4.7e-3 at 0.75 t_crit); a quarter keeps both the power within 1 % and the closure
/// below 1e-3 (`tests/dem_engine.rs`).
pub const DEFAULT_STEP_FACTOR: f64 = 0.25;

/// The DEM world under contact law `L`. Velocities are stored at the half step (vₙ₋½
/// before a step).
#[derive(Debug, Clone)]
pub struct World<L: ContactLaw = LinearLaw> {
    /// Simulation time tₙ, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
    /// Number of steps taken.
    pub steps: u64,
    /// Positions xₙ, m. Read them freely; move particles only through the world's methods
    /// ([`World::step`], [`World::translate`]): the neighbour list's rebuild test uses the
    /// displacement the last update measured (checked against a scan in debug builds).
    pub pos: Vec<V3>,
    /// Velocities vₙ₋½, m/s.
    pub vel: Vec<V3>,
    /// Angular velocities ωₙ₋½, rad/s.
    pub omega: Vec<V3>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Species of each particle (all 0 unless [`World::set_species`]).
    pub species: Vec<u8>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    wall_coeffs: Vec<Coeffs<L>>,
    /// Force accumulators: zero between steps (the update clears what the force pass filled).
    acc: Vec<Acc>,
    /// Gravity, m/s².
    pub gravity: V3,
    /// Particle–particle contact law.
    pub pp: L,
    /// Particle–wall contact law.
    pub pw: L,
    /// How stored tangential vectors follow a turning contact normal.
    pub shear_rotation: ShearRotation,
    /// Box walls.
    pub walls: Vec<Wall>,
    escape: Vec<Wall>,
    wall_escape: Vec<bool>,
    /// Contact state per (particle, wall), index `i * walls.len() + w`.
    pub wall_contacts: Vec<WallContact<L>>,
    /// Per (particle, wall): [`WALL_TOUCHING`] when the contact touched at the last step or
    /// may hold state from it (every contact at build, so that a restored state of a
    /// contact found open at the first step is released), [`WALL_RECOVERING`] while it is
    /// open and its law's memory recovers, [`WALL_APART`] when it is open and holds nothing
    /// (its state is then not read until it touches).
    pub wall_touching: Vec<u8>,
    /// Box displacement Xₙ, m.
    pub box_x: V3,
    /// Box displacement Xₙ₋₁, m.
    pub box_x_prev: V3,
    /// Neighbour pairs with contact history (`None` when particles cannot meet: N < 2);
    /// read through [`World::pairs`], changed only through the engine's methods, which keep
    /// `near` in step with it.
    pairs: Option<Vec<Pair<L>>>,
    /// Per pair of `pairs`, in the same order: its particles and whether the force pass
    /// must visit its history while it is apart ([`forces::Near`]).
    near: Vec<forces::Near>,
    ref_pos: Vec<V3>,
    ref_radius: Vec<f64>,
    /// max |x − x_ref|² as the last update left the positions, measured by the update
    /// itself (`None`: the positions changed otherwise since, so [`World::needs_rebuild`]
    /// scans them).
    moved2: Option<f64>,
    /// max (r − r_ref) as the radii stand (`None`: to be scanned).
    grown: Option<f64>,
    /// Verlet skin, m.
    pub skin: f64,
    rotation: bool,
    /// PFC-style local damping coefficient (packing only; 0 while shaking).
    pub local_damping: f64,
    /// The energy ledger: state at tₙ₋½ with the works through the step before (a consistent
    /// pair, updated every step).
    pub ledger: Ledger,
    running: Ledger,
    ledger_pending: bool,
    /// Counters from the last step.
    pub stats: StepStats,
    /// Number of neighbour-list rebuilds.
    pub rebuilds: u64,
    /// Force of the particles on the box at the last step, N.
    pub force_on_box: V3,
    /// Context for error messages ("shaking", "packing").
    pub phase: &'static str,
    /// The time-step limit at the last check: at build, at every neighbour-list rebuild
    /// and every [`LIMIT_CHECK_STEPS`] steps, when a step above it stops the run
    /// ([`World::step_limit`]).
    pub limit: Option<StepLimit>,
    single: Option<StepLimit>,
    single_dirty: bool,
    /// Worker threads the force pass and the update may use (the result does not depend
    /// on it; beds below [`PARALLEL_MIN_PARTICLES`] run on one). Default: the current
    /// rayon pool's size (`--threads`), capped at the machine's available parallelism.
    pub threads: usize,
    /// First particle of each force domain, and the particle count ([`super::forces`]).
    domains: Vec<usize>,
    /// First pair of each class in `pairs`: the domains' own pairs, then the crossing ones,
    /// then the end.
    pair_starts: Vec<usize>,
    /// The copy of the hot loops the world runs ([`super::isa`]; the same bits in each).
    code: isa::Code,
    /// Whether the pair loop computes touching contacts [`LANES`](crate::contact::lanes::LANES)
    /// at a time where the law can ([`Self::set_lanes`]).
    lanes: bool,
}

/// The default thread count of a world: the current rayon pool's size (the global pool
/// follows `--threads`), capped at the machine's available parallelism (asking for more
/// threads than cores only adds switching; the result is the same on any count).
pub fn default_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    rayon::current_num_threads().clamp(1, cores)
}

/// The force domains of a bed of `n` particles: their first particles and `n`
/// ([`super::forces`]).
fn domain_starts(n: usize) -> Vec<usize> {
    let k = if n >= PARALLEL_MIN_PARTICLES {
        DOMAINS
    } else {
        1
    };
    (0..=k).map(|d| d * n / k).collect()
}

/// The class of pair (i, j), i < j: the domain holding both, or `domains.len() - 1` (one
/// past the last domain) for a pair that crosses a boundary.
#[inline]
fn pair_class(domains: &[usize], i: u32, j: u32) -> usize {
    let k = domains.len() - 1;
    let of = |p: u32| domains[1..k].partition_point(|&s| s <= p as usize);
    let (di, dj) = (of(i), of(j));
    if di == dj {
        di
    } else {
        k
    }
}

fn sim_err(time_s: f64, particle: Option<usize>, message: String) -> Error {
    Error::Simulation {
        time_s,
        particle,
        message,
    }
}

/// Carry a stored shear vector `fs` from the tangent plane of `n_old` into that of `n_new`
/// (the contact normal turned during the step; `w_a`, `w_b` are the spins of the two
/// spheres), by the scene's [`ShearRotation`] policy. The contact laws work in the plane
/// they are given; this geometry is the engine's. One contact ([`carry_shear`]) or
/// [`LANES`](crate::contact::lanes::LANES) at once, by the same formula.
#[inline(always)]
pub(super) fn carry_shear_t<T: Real>(
    fs: Vec3<T>,
    n_old: &Vec3<T>,
    n: &Vec3<T>,
    w_a: &Vec3<T>,
    w_b: &Vec3<T>,
    dt: f64,
    mode: ShearRotation,
) -> Vec3<T> {
    let zero = T::splat(0.0);
    let mag2 = fs.norm_squared();
    let held = mag2.gt(zero);
    if !T::any(held) {
        return fs;
    }
    // Back to the magnitude it had (where the result is not zero). A function, not a
    // closure: the closure was not inlined (2.4 % of the 200-sphere bench in its own frame).
    #[inline(always)]
    fn rescale<T: Real>(f: Vec3<T>, mag2: T) -> Vec3<T> {
        let m2 = f.norm_squared();
        Vec3::select(m2.gt(T::splat(0.0)), f.scale((mag2 / m2).sqrt()), f)
    }
    let out = match mode {
        ShearRotation::Rotate => {
            let tilt = n_old.cross(n);
            let mut f = fs - fs.cross(&tilt);
            let spin = T::splat(0.5) * (*w_a + *w_b).dot(n) * T::splat(dt);
            f = f - f.cross(&n.scale(spin));
            f = f - n.scale(f.dot(n));
            rescale(f, mag2)
        }
        ShearRotation::ProjectRescale => rescale(fs - n.scale(fs.dot(n)), mag2),
        ShearRotation::Project => fs - n.scale(fs.dot(n)),
    };
    Vec3::select(held, out, fs)
}

/// [`carry_shear_t`] for one contact.
#[inline(always)]
pub(super) fn carry_shear(
    fs: V3,
    n_old: &V3,
    n: &V3,
    w_a: &V3,
    w_b: &V3,
    dt: f64,
    mode: ShearRotation,
) -> V3 {
    let v = |x: &V3| Vec3::<f64>::from(*x);
    carry_shear_t(fs.into(), &v(n_old), &v(n), &v(w_a), &v(w_b), dt, mode).into()
}

/// Everything the leapfrog update of one domain reads.
struct MoveCtx<'a> {
    mass: &'a [f64],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    ref_pos: &'a [V3],
    g: V3,
    dt: f64,
    alpha: f64,
    rotation: bool,
    escape: &'a [Wall],
    box_next: V3,
}

/// The state one domain's update moves: positions, velocities, spins and the force
/// accumulators it reads and clears.
type Moving<'a> = (&'a mut [V3], &'a mut [V3], &'a mut [V3], &'a mut [Acc]);

/// Sums of one domain's update, in particle order.
struct MoveSums {
    ke_t: f64,
    ke_r: f64,
    pe: f64,
    w_dn: f64,
    w_ds: f64,
    w_local: f64,
    ub_sum: f64,
    ub_max: f64,
    /// max |xₙ₊₁ − x_ref|² (the neighbour list's test, [`World::needs_rebuild`]).
    moved2: f64,
    /// The first particle found outside an escape plane.
    escaped: Option<usize>,
}

impl MoveSums {
    /// Add the next domain's sums.
    fn join(&mut self, o: &MoveSums) {
        self.ke_t += o.ke_t;
        self.ke_r += o.ke_r;
        self.pe += o.pe;
        self.w_dn += o.w_dn;
        self.w_ds += o.w_ds;
        self.w_local += o.w_local;
        self.ub_sum += o.ub_sum;
        self.ub_max = self.ub_max.max(o.ub_max);
        self.moved2 = self.moved2.max(o.moved2);
        self.escaped = self.escaped.or(o.escaped);
    }
}

impl MoveCtx<'_> {
    /// The leapfrog update (eq 6-14, 6-15, 6-16) of particles `off..off + pos.len()` with
    /// their work terms at the mid-step velocity, clearing each particle's accumulator
    /// `acc` once read (for the next force pass: one pass over them, not two); `Err(i)`
    /// names a particle whose force is not finite (its accumulator and the rest left as
    /// they are).
    #[inline(always)]
    fn integrate(&self, off: usize, d: Moving<'_>) -> std::result::Result<MoveSums, usize> {
        match (self.alpha > 0.0, self.rotation) {
            (true, true) => self.integrate_as::<true, true>(off, d),
            (true, false) => self.integrate_as::<true, false>(off, d),
            (false, true) => self.integrate_as::<false, true>(off, d),
            (false, false) => self.integrate_as::<false, false>(off, d),
        }
    }

    /// [`Self::integrate`] with its two run-time switches made constants — `LOCAL`: local
    /// damping on (α > 0, packing); `ROT`: spins integrated — so that the shaking loop
    /// carries none of the local-damping terms (they are zero there: the same bits). Measured
    /// 1.03–1.04× on the 200-sphere scene, one thread (README, DEM speed).
    #[inline(always)]
    fn integrate_as<const LOCAL: bool, const ROT: bool>(
        &self,
        off: usize,
        (pos, vel, omega, acc): Moving<'_>,
    ) -> std::result::Result<MoveSums, usize> {
        let (g, dt, alpha) = (self.g, self.dt, self.alpha);
        let mut s = MoveSums {
            ke_t: 0.0,
            ke_r: 0.0,
            pe: 0.0,
            w_dn: 0.0,
            w_ds: 0.0,
            w_local: 0.0,
            ub_sum: 0.0,
            ub_max: 0.0,
            moved2: 0.0,
            escaped: None,
        };
        let range = off..off + pos.len();
        let bodies = self.mass[range.clone()]
            .iter()
            .zip(&self.inv_mass[range.clone()])
            .zip(&self.inv_inertia[range.clone()])
            .zip(&self.ref_pos[range])
            .zip(acc.iter_mut());
        let state = pos.iter_mut().zip(vel.iter_mut()).zip(omega.iter_mut());
        for (li, (((x, v), w), ((((m, inv_m), inv_i), x_ref), a_slot))) in
            state.zip(bodies).enumerate()
        {
            let i = off + li;
            let a = *a_slot;
            let f = a.force;
            // One test for six components: their sum is finite only if each is (barring
            // overflow of finite forces near 1e308 N, which this reports too).
            if !(f.sum() + a.torque.sum()).is_finite() {
                return Err(i);
            }
            *a_slot = Acc::default();
            let (m, inv_m, inv_i) = (*m, *inv_m, *inv_i);
            let unbalanced = f + g * m;
            let ub = unbalanced.norm();
            s.ub_sum += ub;
            // A compare and select rather than f64::max, which compiled to three instructions
            // per particle each waiting on the last particle's result (its NaN handling; the
            // same result here: ub ≥ 0, and a NaN is passed over either way).
            s.ub_max = if ub > s.ub_max { ub } else { s.ub_max };
            let v_old = *v;
            s.ke_t += 0.5 * m * v_old.norm_squared();
            s.pe -= m * g.dot(&(*x - v_old * (0.5 * dt)));
            let mut ftot = unbalanced;
            let mut fl = V3::zeros();
            if LOCAL {
                // PFC local damping: −α|F_k| sign(v_k) per component (packing only).
                fl = V3::from_fn(|k, _| -alpha * ftot[k].abs() * v_old[k].signum());
                ftot += fl;
            }
            let v_new = v_old + ftot * (inv_m * dt);
            let vbar = 0.5 * (v_old + v_new);
            if LOCAL {
                s.w_local -= fl.dot(&vbar) * dt;
            }
            s.w_dn += a.f_dn.dot(&vbar);
            s.w_ds += a.f_ds.dot(&vbar);
            let x_new = *x + v_new * dt;
            let moved2 = (x_new - x_ref).norm_squared();
            s.moved2 = if moved2 > s.moved2 { moved2 } else { s.moved2 };
            *v = v_new;
            *x = x_new;
            if ROT {
                let w_old = *w;
                s.ke_r += 0.5 / inv_i * w_old.norm_squared();
                let mut tq = a.torque;
                let mut tl = V3::zeros();
                if LOCAL {
                    tl = V3::from_fn(|k, _| -alpha * tq[k].abs() * w_old[k].signum());
                    tq += tl;
                }
                let w_new = w_old + tq * (inv_i * dt);
                let wbar = 0.5 * (w_old + w_new);
                if LOCAL {
                    s.w_local -= tl.dot(&wbar) * dt;
                }
                s.w_ds += a.t_ds.dot(&wbar);
                *w = w_new;
            }
            let rel = x_new - self.box_next;
            let out = self
                .escape
                .iter()
                .fold(false, |o, e| o | (e.normal.dot(&rel) < e.offset));
            if out && s.escaped.is_none() {
                s.escaped = Some(i);
            }
        }
        Ok(s)
    }
}

impl World<LinearLaw> {
    /// Build a world with the linear laws `spec` describes; refuses a time step above
    /// [`StepLimit::max_step_s`] ([`World::build`]).
    pub fn new(spec: WorldSpec) -> Result<Self> {
        World::build(spec.into_setup())
    }
}

impl<L: ContactLaw> World<L> {
    /// Build a world under any contact law. Refuses a time step above
    /// [`StepLimit::max_step_s`] of [`World::step_limit`] for the bodies as placed (an
    /// error naming the mode, the particle and the phase); without a step, takes
    /// [`StepLimit::default_step_s`].
    pub fn build(spec: Setup<L>) -> Result<Self> {
        let n = spec.positions.len();
        if spec.radii.len() != n || spec.masses.len() != n {
            return Err(Error::Invalid(
                "positions, radii and masses must have the same length".into(),
            ));
        }
        if let Some((i, _)) = spec
            .radii
            .iter()
            .zip(&spec.masses)
            .enumerate()
            .find(|(_, (r, m))| !(**r > 0.0 && r.is_finite() && **m > 0.0 && m.is_finite()))
        {
            return Err(sim_err(
                0.0,
                Some(i),
                "radius and mass must be positive and finite".into(),
            ));
        }
        if let Some(dt) = spec.time_step_s {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(Error::Invalid(format!(
                    "time step {dt} s must be positive and finite"
                )));
            }
        }
        let rotation = spec.pw.tangential().active() || (n >= 2 && spec.pp.tangential().active());
        let inv_inertia = spec
            .masses
            .iter()
            .zip(&spec.radii)
            .map(|(m, r)| 1.0 / (0.4 * m * r * r))
            .collect();
        let nw = spec.walls.len();
        let max_r = spec.radii.iter().cloned().fold(0.0, f64::max);
        let pw = spec.pw;
        let mut w = World {
            time: 0.0,
            dt: spec.time_step_s.unwrap_or(f64::NAN),
            steps: 0,
            vel: vec![V3::zeros(); n],
            omega: vec![V3::zeros(); n],
            inv_mass: spec.masses.iter().map(|m| 1.0 / m).collect(),
            inv_inertia,
            wall_coeffs: spec
                .radii
                .iter()
                .zip(&spec.masses)
                .map(|(r, m)| pw.coefficients(&Bodies::sphere_wall(*r, *m)))
                .collect(),
            acc: vec![Acc::default(); n],
            gravity: spec.gravity,
            pp: spec.pp,
            pw: spec.pw,
            shear_rotation: spec.shear_rotation,
            walls: spec.walls.clone(),
            wall_escape: spec.walls.iter().map(|w| spec.escape.contains(w)).collect(),
            escape: spec
                .escape
                .iter()
                .filter(|e| !spec.walls.contains(e))
                .cloned()
                .collect(),
            wall_contacts: vec![WallContact::default(); n * nw],
            wall_touching: vec![WALL_TOUCHING; n * nw],
            box_x: V3::zeros(),
            box_x_prev: V3::zeros(),
            pairs: if n >= 2 { Some(Vec::new()) } else { None },
            ref_pos: spec.positions.clone(),
            ref_radius: spec.radii.clone(),
            moved2: None,
            grown: None,
            skin: 0.1 * max_r,
            rotation,
            local_damping: 0.0,
            ledger: Ledger::default(),
            running: Ledger::default(),
            ledger_pending: true,
            stats: StepStats::default(),
            rebuilds: 0,
            force_on_box: V3::zeros(),
            phase: spec.phase,
            limit: None,
            single: None,
            single_dirty: true,
            threads: default_threads(),
            code: isa::widest(),
            lanes: true,
            domains: domain_starts(n),
            pair_starts: Vec::new(),
            near: Vec::new(),
            species: vec![0; n],
            pos: spec.positions,
            radius: spec.radii,
            mass: spec.masses,
        };
        w.rebuild_neighbours();
        // Eq 6-17 on the bodies as built (their contacts now, or one contact each). A law
        // caching per-step factors is prepared for the step first (without a step, the
        // limit is taken unprepared — for a Prony law its glassy stiffness, the stiffest).
        match spec.time_step_s {
            Some(dt) => {
                w.pp.prepare(dt);
                w.pw.prepare(dt);
                w.recheck_time_step()?
            }
            None => {
                w.recheck_time_step()?; // a NaN step is never refused
                w.dt = w.limit.map_or(1e-5, |l| l.default_step_s());
                w.pp.prepare(w.dt);
                w.pw.prepare(w.dt);
            }
        }
        Ok(w)
    }

    /// The time-step limit of eq 6-17 as PFC applies it (section 6.2.2), for the bodies as
    /// they are now: per body, its contacts' stiffnesses summed (translational and the
    /// coupled tangential mode, [`StepMode`]; their dashpots summed likewise shorten it by
    /// [`damping_step_factor`]), and at least its stiffest single contact of each type the
    /// world can form; the minimum over bodies. `None` when no contact can
    /// form.
    pub fn step_limit(&self) -> Option<StepLimit> {
        tighter(self.contacts_limit(), self.single_contact_limit())
    }

    /// The stiffest single contact each body can form, one at a time.
    fn single_contact_limit(&self) -> Option<StepLimit> {
        let (n, walls) = (self.len(), !self.walls.is_empty());
        (0..n).fold(None, |best, i| {
            let (m, r) = (self.mass[i], self.radius[i]);
            tighter(
                best,
                single_contact_limit((m, r, self.species[i]), &self.pp, &self.pw, n >= 2, walls),
            )
        })
    }

    /// Each body's touching contacts summed (stored contact coefficients, geometric
    /// overlaps now).
    fn contacts_limit(&self) -> Option<StepLimit> {
        let n = self.len();
        let mut acc: Vec<Stiffness> = (0..n).map(|_| Stiffness::ZERO).collect();
        if let Some(pairs) = &self.pairs {
            for p in pairs {
                let (a, b) = (p.i as usize, p.j as usize);
                let d2 = (self.pos[b] - self.pos[a]).norm_squared();
                let rsum = self.radius[a] + self.radius[b];
                if d2 < rsum * rsum {
                    let delta = rsum - d2.sqrt();
                    let (ra, rb) = (self.radius[a], self.radius[b]);
                    acc[a].add(&self.pp, &p.coeffs, (self.mass[a], ra), delta, false);
                    acc[b].add(&self.pp, &p.coeffs, (self.mass[b], rb), delta, false);
                }
            }
        }
        let mut best = None;
        for (i, s) in acc.iter_mut().enumerate() {
            let (r, m) = (self.radius[i], self.mass[i]);
            let rel = self.pos[i] - self.box_x;
            for wall in &self.walls {
                let dw = wall.normal.dot(&rel) - wall.offset;
                if dw < r {
                    s.add(&self.pw, &self.wall_coeffs[i], (m, r), r - dw, true);
                }
            }
            best = tighter(best, s.limit(m, Some(i)));
        }
        best
    }

    /// Re-evaluate [`Self::limit`] (the single-contact part cached until a radius changes)
    /// and refuse the step if it is above it.
    fn recheck_time_step(&mut self) -> Result<()> {
        if self.single_dirty {
            self.single = self.single_contact_limit();
            self.single_dirty = false;
        }
        self.limit = tighter(self.contacts_limit(), self.single);
        self.check_time_step()
    }

    /// Refuse the world's step if it is above [`StepLimit::max_step_s`] of the last limit.
    fn check_time_step(&self) -> Result<()> {
        let Some(l) = self.limit else {
            return Ok(());
        };
        if self.dt > l.max_step_s() {
            return Err(sim_err(
                self.time,
                l.particle,
                format!(
                    "time step {:.3e} s is above the stable limit {:.3e} s during {} \
                     ({SAFETY_FACTOR} × the critical step {:.3e} s of eq 6-17, set by the {}); \
                     use at most {:.3e} s (the default step is {:.3e} s)",
                    self.dt,
                    l.max_step_s(),
                    self.phase,
                    l.critical_s,
                    l.describe(),
                    l.max_step_s(),
                    l.default_step_s()
                ),
            ));
        }
        Ok(())
    }

    /// Bytes this world holds on the heap (its arrays' capacities: particles, contact
    /// table, wall contacts), for the memory-per-particle figure of `grainrig bench`.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let v3 = size_of::<V3>();
        let per_particle = [&self.pos, &self.vel, &self.omega, &self.ref_pos]
            .iter()
            .map(|v| v.capacity() * v3)
            .sum::<usize>()
            + [
                &self.radius,
                &self.mass,
                &self.inv_mass,
                &self.inv_inertia,
                &self.ref_radius,
            ]
            .iter()
            .map(|v| v.capacity() * size_of::<f64>())
            .sum::<usize>();
        per_particle
            + self.acc.capacity() * size_of::<Acc>()
            + self.wall_coeffs.capacity() * size_of::<Coeffs<L>>()
            + self.wall_contacts.capacity() * size_of::<WallContact<L>>()
            + self.wall_touching.capacity()
            + self
                .pairs
                .as_ref()
                .map_or(0, |p| p.capacity() * size_of::<Pair<L>>())
            + self.near.capacity() * size_of::<forces::Near>()
    }

    /// Number of force domains ([`super::forces`]): 1 below [`PARALLEL_MIN_PARTICLES`]
    /// particles, else [`DOMAINS`].
    pub fn domain_count(&self) -> usize {
        self.domains.len() - 1
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Whether rotation is integrated (false when no pair type can apply a torque).
    pub fn has_rotation(&self) -> bool {
        self.rotation
    }

    /// Total particle mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Place the box at `x_now` (time tₙ) having been at `x_prev` one step earlier.
    pub fn set_box(&mut self, x_now: V3, x_prev: V3) {
        self.box_x = x_now;
        self.box_x_prev = x_prev;
    }

    /// Move every particle (and the box) by `dx`: the same bed, shifted.
    pub fn translate(&mut self, dx: V3) {
        for p in self.pos.iter_mut().chain(self.ref_pos.iter_mut()) {
            *p += dx;
        }
        self.moved2 = None;
        self.box_x += dx;
        self.box_x_prev += dx;
    }

    /// Set a particle's radius (packing growth); the neighbour list accounts for it, and
    /// its wall contacts' coefficients follow (pair coefficients are derived when a pair
    /// enters the neighbour list).
    pub fn set_radius(&mut self, i: usize, r: f64) {
        self.radius[i] = r;
        self.grown = None;
        let m = self.mass[i];
        self.inv_inertia[i] = 1.0 / (0.4 * m * r * r);
        self.wall_coeffs[i] = self
            .pw
            .coefficients(&Bodies::sphere_wall(r, m).with_species(0, self.species[i]));
        self.single_dirty = true;
    }

    /// The neighbour pairs and their contact history (`None` when particles cannot meet:
    /// N < 2), ordered by force domain, then (i, j).
    pub fn pairs(&self) -> Option<&[Pair<L>]> {
        self.pairs.as_deref()
    }

    /// How many listed pairs the next force pass reads the contact history of: those
    /// touching at the last step, recovering or just opened, and every pair after a change
    /// to the list; the others are apart in their law's apart state and skipped.
    pub fn pairs_to_visit(&self) -> usize {
        self.near.iter().filter(|p| p.visit).count()
    }

    /// Choose the copy of the force pass and the update the steps run: `true` (the default)
    /// the widest this CPU runs ([`isa::widest`]: x86-64-v4 or v3), `false` the portable
    /// baseline ([`super::isa`]). Every copy gives the same bits; this exists to compare them.
    /// Returns whether a wide copy is now in use (never where the CPU has none).
    pub fn set_wide_code(&mut self, on: bool) -> bool {
        self.set_code(if on {
            isa::widest()
        } else {
            isa::Code::Portable
        }) != isa::Code::Portable
    }

    /// Run the copy `code`, or the widest this CPU runs if that is narrower; returns the
    /// copy now in use.
    pub fn set_code(&mut self, code: isa::Code) -> isa::Code {
        self.code = code.min(isa::widest());
        self.code
    }

    /// The copy of the hot loops the steps run.
    pub fn code(&self) -> isa::Code {
        self.code
    }

    /// Compute the touching pairs [`LANES`](crate::contact::lanes::LANES) at a time (the
    /// default, where the law has a lane formula — [`NormalLaw::LANES`] — and the copy of
    /// the hot loops is a wide one: [`super::isa`]) or one at a time.
    /// Both give the same bits; this exists to compare them (`tests/dem_threads.rs`, and
    /// `grainrig bench --lanes on,off`).
    pub fn set_lanes(&mut self, on: bool) {
        self.lanes = on;
    }

    /// Index `pairs` afresh for the force pass, every pair to be visited at the next step
    /// (after any change to the list or its history).
    fn index_pairs(&mut self) {
        self.near.clear();
        if let Some(pairs) = &self.pairs {
            self.near.reserve_exact(pairs.len());
            self.near.extend(pairs.iter().map(|p| forces::Near {
                i: p.i,
                j: p.j,
                visit: true,
            }));
        }
    }

    /// Rebuild the neighbour list with a cell grid, keeping the contact history.
    pub fn rebuild_neighbours(&mut self) {
        let Some(old) = self.pairs.take() else {
            return;
        };
        self.rebuilds += 1;
        let n = self.pos.len();
        let max_r = self.radius.iter().cloned().fold(0.0, f64::max);
        let cut_extra = self.skin;
        let cell = 2.0 * max_r + cut_extra;
        let mut lo = V3::repeat(f64::INFINITY);
        let mut hi = V3::repeat(f64::NEG_INFINITY);
        for p in &self.pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let dims: [usize; 3] = std::array::from_fn(|k| {
            let span = hi[k] - lo[k];
            if span.is_finite() {
                ((span / cell).floor() as usize + 1).min(1 << 10)
            } else {
                1
            }
        });
        let cell_of = |p: &V3| -> [usize; 3] {
            std::array::from_fn(|k| {
                let c = ((p[k] - lo[k]) / cell).floor();
                if c.is_finite() && c > 0.0 {
                    (c as usize).min(dims[k] - 1)
                } else {
                    0
                }
            })
        };
        let ncells = dims[0] * dims[1] * dims[2];
        let idx = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        // Counting sort of particles into cells (deterministic order).
        let mut start = vec![0usize; ncells + 1];
        let cells: Vec<usize> = self.pos.iter().map(|p| idx(cell_of(p))).collect();
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..ncells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; n];
        for (i, &c) in cells.iter().enumerate() {
            members[fill[c]] = i as u32;
            fill[c] += 1;
        }
        let mut pairs: Vec<Pair<L>> = Vec::with_capacity(old.len().max(4 * n));
        for i in 0..n {
            let ci = cell_of(&self.pos[i]);
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let c = [ci[0] as i64 + dx, ci[1] as i64 + dy, ci[2] as i64 + dz];
                        if (0..3).any(|k| c[k] < 0 || c[k] >= dims[k] as i64) {
                            continue;
                        }
                        let cc = idx([c[0] as usize, c[1] as usize, c[2] as usize]);
                        for &j in &members[start[cc]..start[cc + 1]] {
                            let j = j as usize;
                            if j <= i {
                                continue;
                            }
                            let d2 = (self.pos[j] - self.pos[i]).norm_squared();
                            let reach = self.radius[i] + self.radius[j] + cut_extra;
                            if d2 < reach * reach {
                                let bodies = Bodies::spheres(
                                    self.radius[i],
                                    self.mass[i],
                                    self.radius[j],
                                    self.mass[j],
                                )
                                .with_species(self.species[i], self.species[j]);
                                pairs.push(Pair {
                                    i: i as u32,
                                    j: j as u32,
                                    n: V3::zeros(),
                                    touching: false,
                                    normal: Default::default(),
                                    tangential: Default::default(),
                                    coeffs: self.pp.coefficients(&bodies),
                                });
                            }
                        }
                    }
                }
            }
        }
        let dom = &self.domains;
        let key = |p: &Pair<L>| (pair_class(dom, p.i, p.j), p.i, p.j);
        pairs.sort_unstable_by_key(key);
        // Carry the history over (both lists sorted by class, then (i, j)).
        let mut k = 0;
        for p in pairs.iter_mut() {
            let kp = key(p);
            while k < old.len() && key(&old[k]) < kp {
                k += 1;
            }
            if k < old.len() && key(&old[k]) == kp {
                p.take_history(&old[k]);
            }
        }
        let classes = dom.len();
        self.pair_starts.clear();
        self.pair_starts
            .extend((0..=classes).map(|c| pairs.partition_point(|p| key(p).0 < c)));
        self.pairs = Some(pairs);
        self.index_pairs();
        self.ref_pos.clone_from(&self.pos);
        self.ref_radius.clone_from(&self.radius);
        self.moved2 = None;
        self.grown = None;
    }

    /// Give the particles species (`species[i]` for particle i; [`crate::contact::mixed`]):
    /// every contact's coefficients are rederived for its bodies' species, the contact
    /// history kept, and the time step checked again against eq 6-17.
    pub fn set_species(&mut self, species: Vec<u8>) -> Result<()> {
        if species.len() != self.len() {
            return Err(Error::Invalid(format!(
                "{} species for {} particles",
                species.len(),
                self.len()
            )));
        }
        self.species = species;
        for i in 0..self.len() {
            let (r, m) = (self.radius[i], self.mass[i]);
            self.wall_coeffs[i] = self
                .pw
                .coefficients(&Bodies::sphere_wall(r, m).with_species(0, self.species[i]));
        }
        if let Some(pairs) = self.pairs.as_mut() {
            for p in pairs.iter_mut() {
                let (a, b) = (p.i as usize, p.j as usize);
                let bodies =
                    Bodies::spheres(self.radius[a], self.mass[a], self.radius[b], self.mass[b])
                        .with_species(self.species[a], self.species[b]);
                p.coeffs = self.pp.coefficients(&bodies);
            }
        }
        self.index_pairs();
        self.single_dirty = true;
        self.recheck_time_step()
    }

    /// Give every contact touching now its law's settled state at its overlap
    /// ([`NormalLaw::settled`]: a hereditary law fully relaxed there), with its normal and
    /// touching flag set and a relaxed tangential state: a world under one law built on a
    /// bed packed under another (the geometry is kept, the other law's memory is not).
    pub fn settle_contacts(&mut self) {
        let (pp, pw) = (self.pp, self.pw);
        if let Some(pairs) = self.pairs.as_mut() {
            for p in pairs.iter_mut() {
                let (a, b) = (p.i as usize, p.j as usize);
                let d = self.pos[b] - self.pos[a];
                let dist = d.norm();
                let delta = self.radius[a] + self.radius[b] - dist;
                p.tangential = Default::default();
                if delta > 0.0 && dist > 0.0 {
                    p.normal = pp.normal().settled(&p.coeffs.0, delta);
                    p.n = d / dist;
                    p.touching = true;
                } else {
                    p.normal = Default::default();
                    p.touching = false;
                }
            }
        }
        self.index_pairs();
        let nw = self.walls.len();
        for i in 0..self.pos.len() {
            let rel = self.pos[i] - self.box_x;
            for (w, wall) in self.walls.iter().enumerate() {
                let delta = self.radius[i] - (wall.normal.dot(&rel) - wall.offset);
                let c = &mut self.wall_contacts[i * nw + w];
                c.tangential = Default::default();
                c.normal = if delta > 0.0 {
                    pw.normal().settled(&self.wall_coeffs[i].0, delta)
                } else {
                    Default::default()
                };
            }
        }
    }

    /// Restore contact history (e.g. from a checkpoint) for pairs that are in the list.
    pub fn restore_pairs(&mut self, saved: &[Pair<L>]) {
        if let Some(pairs) = self.pairs.as_mut() {
            let dom = &self.domains;
            let key = |p: &Pair<L>| (pair_class(dom, p.i, p.j), p.i, p.j);
            let mut sorted: Vec<Pair<L>> = saved.to_vec();
            sorted.sort_unstable_by_key(key);
            let mut k = 0;
            for p in pairs.iter_mut() {
                let kp = key(p);
                while k < sorted.len() && key(&sorted[k]) < kp {
                    k += 1;
                }
                if k < sorted.len() && key(&sorted[k]) == kp {
                    p.take_history(&sorted[k]);
                }
            }
        }
        self.index_pairs();
    }

    /// Whether a particle may have moved (or grown) half the skin since the last rebuild.
    /// The largest displacement is the one each domain's update measured as it moved its
    /// particles ([`MoveSums::moved2`], joined by max: the same value as a scan), so no
    /// thread reads the other domain's positions here: the scan this replaced made both
    /// cores share every position line at every step, and two threads on the 2 000-sphere
    /// bed ran 0.65 s where one ran 0.50 (README, DEM speed). A scan remains where the
    /// positions changed otherwise (a new world, `translate`, a rebuild).
    fn needs_rebuild(&mut self) -> bool {
        if self.pairs.is_none() {
            return false;
        }
        let scan_moved = |w: &Self| {
            let d = w.pos.iter().zip(&w.ref_pos);
            d.fold(0.0, |m: f64, (x, r)| m.max((x - r).norm_squared()))
        };
        debug_assert!(
            self.moved2
                .is_none_or(|m| m.to_bits() == scan_moved(self).to_bits()),
            "positions changed outside the world's methods"
        );
        let max_d2 = self.moved2.unwrap_or_else(|| scan_moved(self));
        let max_grow = *self.grown.get_or_insert_with(|| {
            let d = self.radius.iter().zip(&self.ref_radius);
            d.fold(0.0, |m: f64, (r, r0)| m.max(r - r0))
        });
        2.0 * (max_d2.sqrt() + max_grow) > self.skin
    }

    /// Advance one step: forces at tₙ, box to Xₙ₊₁ from the driver, leapfrog update
    /// (eq 6-14..6-16), ledger. Errors name the particle and the time.
    ///
    /// The force pass and the update run per domain ([`super::forces`]): on two threads
    /// for beds of at least [`PARALLEL_MIN_PARTICLES`] particles when [`Self::threads`] > 1,
    /// with the same bits as on one.
    pub fn step(&mut self, driver: &mut dyn BoxDriver) -> Result<()> {
        let rebuild = self.needs_rebuild();
        if rebuild {
            self.rebuild_neighbours();
        }
        if rebuild || self.steps.is_multiple_of(LIMIT_CHECK_STEPS) {
            // Contacts change during a run: the step must still satisfy eq 6-17.
            self.recheck_time_step()?;
        }
        let dt = self.dt;
        let t = self.time;
        let n = self.pos.len();
        let nw = self.walls.len();
        let split = self.domains.len() == 3;
        let par = split && self.threads > 1;
        let code = self.code;

        // ---- forces at tₙ: each domain's pairs and walls, then the crossing pairs ----
        let kin = Kin {
            pos: &self.pos,
            vel: &self.vel,
            omega: &self.omega,
            radius: &self.radius,
            pp: &self.pp,
            pw: &self.pw,
            rot_mode: self.shear_rotation,
            dt,
            walls: &self.walls,
            wall_escape: &self.wall_escape,
            wall_coeffs: &self.wall_coeffs,
            box_x: self.box_x,
            vw: (self.box_x - self.box_x_prev) / dt,
            prefetch: n >= PREFETCH_MIN_PARTICLES,
            // Lanes only in the wide copies: in the portable one they ran slower (200
            // spheres: 0.746 s in lanes against 0.607 one at a time; the same bits).
            lanes: self.lanes && code != isa::Code::Portable,
        };
        let mut no_pairs: [Pair<L>; 0] = [];
        let pairs: &mut [Pair<L>] = match self.pairs.as_mut() {
            Some(p) => p.as_mut_slice(),
            None => &mut no_pairs,
        };
        let near = &mut self.near[..];
        let ps = &self.pair_starts;
        let at = |c: usize| ps.get(c).copied().unwrap_or(0);
        let forces = if split {
            let s1 = self.domains[1];
            let (own, cross) = pairs.split_at_mut(at(2));
            let (p0, p1) = own.split_at_mut(at(1));
            let (own_n, cross_n) = near.split_at_mut(at(2));
            let (n0, n1) = own_n.split_at_mut(at(1));
            let (a0, a1) = self.acc.split_at_mut(s1);
            let (w0, w1) = self.wall_contacts.split_at_mut(s1 * nw);
            let (t0, t1) = self.wall_touching.split_at_mut(s1 * nw);
            let kin = &kin;
            let mut job0 = move || {
                isa::run(
                    code,
                    #[inline(always)]
                    || forces::domain_forces(kin, (p0, n0), (w0, t0), a0, 0),
                )
            };
            let mut job1 = move || {
                isa::run(
                    code,
                    #[inline(always)]
                    || forces::domain_forces(kin, (p1, n1), (w1, t1), a1, s1),
                )
            };
            let (r0, r1) = if par {
                rayon::join(job0, job1)
            } else {
                (job0(), job1())
            };
            r0.and_then(|mut s| {
                s.join(&r1?);
                let mut sc = ForceSums::default();
                let acc = &mut self.acc;
                isa::run(
                    code,
                    #[inline(always)]
                    || forces::pair_forces(kin, (cross, cross_n), acc, 0, &mut sc),
                )?;
                s.join(&sc);
                Ok(s)
            })
        } else {
            let walls = (&mut self.wall_contacts[..], &mut self.wall_touching[..]);
            let acc = &mut self.acc;
            isa::run(
                code,
                #[inline(always)]
                || forces::domain_forces(&kin, (pairs, near), walls, acc, 0),
            )
        };
        if forces.is_err() {
            // A pass stopped part way leaves partial sums: the next starts from zero.
            self.acc.fill(Acc::default());
        }
        let fs = match forces {
            Ok(s) => s,
            Err(Fault::NanPair { a, b }) => {
                return Err(sim_err(
                    t,
                    Some(a),
                    format!("non-finite position (pair with particle {b})"),
                ))
            }
            Err(Fault::ThroughWall { i, w, rel }) => {
                return Err(sim_err(
                    t,
                    Some(i),
                    format!(
                        "particle {i} left the box during {} (its centre passed through wall {w}; centre at ({:.4}, {:.4}, {:.4}) m in the box frame)",
                        self.phase, rel.x, rel.y, rel.z
                    ),
                ))
            }
        };
        self.force_on_box = -fs.wall_total;

        // ---- box to X_{n+1} ----
        let box_next = driver.next_displacement(t + dt, &self.force_on_box);
        if !(box_next.iter().all(|v| v.is_finite())) {
            return Err(sim_err(t, None, "non-finite box displacement".into()));
        }
        let vw_bar = (box_next - self.box_x_prev) / (2.0 * dt);

        // ---- leapfrog update (eq 6-14, 6-15, 6-16) and ledger ----
        self.moved2 = None;
        let mv = MoveCtx {
            mass: &self.mass,
            inv_mass: &self.inv_mass,
            inv_inertia: &self.inv_inertia,
            ref_pos: &self.ref_pos,
            g: self.gravity,
            dt,
            alpha: self.local_damping,
            rotation: self.rotation,
            escape: &self.escape,
            box_next,
        };
        let moved = if split {
            let s1 = self.domains[1];
            let (x0, x1) = self.pos.split_at_mut(s1);
            let (v0, v1) = self.vel.split_at_mut(s1);
            let (o0, o1) = self.omega.split_at_mut(s1);
            let (a0, a1) = self.acc.split_at_mut(s1);
            let mv = &mv;
            let mut job0 = move || {
                isa::run(
                    code,
                    #[inline(always)]
                    || mv.integrate(0, (x0, v0, o0, a0)),
                )
            };
            let mut job1 = move || {
                isa::run(
                    code,
                    #[inline(always)]
                    || mv.integrate(s1, (x1, v1, o1, a1)),
                )
            };
            let (r0, r1) = if par {
                rayon::join(job0, job1)
            } else {
                (job0(), job1())
            };
            r0.and_then(|mut m| {
                m.join(&r1?);
                Ok(m)
            })
        } else {
            let (x, v, o) = (&mut self.pos, &mut self.vel, &mut self.omega);
            let acc = &mut self.acc;
            isa::run(
                code,
                #[inline(always)]
                || mv.integrate(0, (x, v, o, acc)),
            )
        };
        let m = match moved {
            Ok(m) => {
                self.moved2 = Some(m.moved2);
                m
            }
            Err(i) => {
                let f = self.acc[i].force;
                // The update stopped short of clearing every accumulator.
                self.acc.fill(Acc::default());
                return Err(sim_err(
                    t,
                    Some(i),
                    format!(
                        "non-finite force on particle {i} ({}, {}, {}) N",
                        f.x, f.y, f.z
                    ),
                ));
            }
        };
        debug_assert!(n == self.pos.len());
        // State at tₙ₋½ (KE at vₙ₋½, PE at the mid position, staggered springs) with the works
        // through step n − 1: the consistent pair reported as `ledger`.
        let l = &mut self.running;
        l.kinetic_translational_j = m.ke_t;
        l.kinetic_rotational_j = m.ke_r;
        l.gravitational_j = m.pe;
        l.spring_normal_j = fs.spring_n;
        l.spring_shear_j = fs.spring_s;
        l.time_s = t - 0.5 * dt;
        if self.ledger_pending {
            l.reset();
            self.ledger_pending = false;
        }
        self.ledger = *l;
        // Per mechanism: what the laws reported — work known at the force pass, plus their
        // dashpot forces' work at the mid-step velocities (relative to the moving walls).
        let known = fs.known;
        l.friction_j += known.friction_j;
        l.viscous_normal_j += (fs.wall_dn.dot(&vw_bar) - m.w_dn) * dt;
        l.viscous_normal_j += known.normal_viscous_j;
        l.viscous_shear_j += (fs.wall_ds.dot(&vw_bar) - m.w_ds) * dt;
        l.viscous_shear_j += known.shear_viscous_j;
        l.local_damping_j += m.w_local;
        l.wall_work_j += fs.wall_total.dot(&vw_bar) * dt;
        self.box_x_prev = self.box_x;
        self.box_x = box_next;
        self.time = t + dt;
        self.steps += 1;
        self.stats = StepStats {
            pp_contacts: fs.pp_contacts,
            pw_contacts: fs.pw_contacts,
            sliding_contacts: fs.sliding,
            normal_force_sum_n: fs.normal_force_sum,
            unbalanced_force_sum_n: m.ub_sum,
            unbalanced_force_max_n: m.ub_max,
        };

        // ---- escape check (found during the update) ----
        if let Some(i) = m.escaped {
            let rel = self.pos[i] - self.box_x;
            return Err(sim_err(
                self.time,
                Some(i),
                format!(
                    "particle {i} left the box during {} (centre at ({:.4}, {:.4}, {:.4}) m in the box frame)",
                    self.phase, rel.x, rel.y, rel.z
                ),
            ));
        }
        Ok(())
    }

    /// Run `n` steps under a prescribed motion.
    pub fn run_prescribed(&mut self, motion: &dyn Motion, n: u64) -> Result<()> {
        let mut d = Prescribed(motion);
        for _ in 0..n {
            self.step(&mut d)?;
        }
        Ok(())
    }

    /// Recompute the ledger's state energies from the current velocities, positions and
    /// stored contact forces (e.g. after loading a checkpoint) and reset the cumulative works.
    pub fn reset_ledger(&mut self) {
        let g = self.gravity;
        let dt = self.dt;
        let mut ke_t = 0.0;
        let mut ke_r = 0.0;
        let mut pe = 0.0;
        for i in 0..self.pos.len() {
            ke_t += 0.5 * self.mass[i] * self.vel[i].norm_squared();
            ke_r += 0.5 / self.inv_inertia[i] * self.omega[i].norm_squared();
            pe -= self.mass[i] * g.dot(&(self.pos[i] - 0.5 * self.vel[i] * dt));
        }
        let (mut sn, mut ss) = (0.0, 0.0);
        if let Some(pairs) = &self.pairs {
            let (nlaw, tlaw) = (self.pp.normal(), self.pp.tangential());
            for p in pairs {
                let (a, b) = (p.i as usize, p.j as usize);
                let delta = self.radius[a] + self.radius[b] - (self.pos[b] - self.pos[a]).norm();
                if delta > 0.0 {
                    let (cn, ct) = &p.coeffs;
                    sn += nlaw.stored_energy(cn, &p.normal, delta);
                    ss += tlaw.stored_energy(ct, &p.tangential);
                }
            }
        }
        let (nlaw, tlaw) = (self.pw.normal(), self.pw.tangential());
        let nw = self.walls.len();
        for i in 0..self.pos.len() {
            let (cn, ct) = &self.wall_coeffs[i];
            for (w, wall) in self.walls.iter().enumerate() {
                let delta =
                    self.radius[i] - (wall.normal.dot(&(self.pos[i] - self.box_x)) - wall.offset);
                if delta > 0.0 {
                    let c = &self.wall_contacts[i * nw + w];
                    sn += nlaw.stored_energy(cn, &c.normal, delta);
                    ss += tlaw.stored_energy(ct, &c.tangential);
                }
            }
        }
        let l = &mut self.running;
        l.kinetic_translational_j = ke_t;
        l.kinetic_rotational_j = if self.rotation { ke_r } else { 0.0 };
        l.gravitational_j = pe;
        l.spring_normal_j = sn;
        l.spring_shear_j = ss;
        l.reset();
        self.ledger = *l;
        // The next step re-takes the reference from its exact (staggered) state at tₙ₋½.
        self.ledger_pending = true;
    }
}
