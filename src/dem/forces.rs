//! The force pass of [`World::step`](super::engine::World::step), split into domains so
//! that both cores can share it without changing a bit of the result.
//!
//! **Domains.** The particles are split into [`DOMAINS`] contiguous index ranges once the
//! bed reaches [`PARALLEL_MIN_PARTICLES`] particles (one domain below). The neighbour list
//! is ordered by class: the pairs inside domain 0, those inside domain 1, …, then the pairs
//! that cross a boundary. Each domain's own pairs and its particles' wall contacts only
//! touch that domain's particles, so the domains run at the same time, each adding into
//! its own particles' accumulators in neighbour-list order; the crossing pairs follow in
//! one sequential pass; the sums (spring energies, dissipation, contact counts, wall
//! force) are taken per domain in list order and joined in domain order, then the
//! crossing pairs'. Nothing depends on which thread ran which domain or when: there are
//! no float atomics and no order set by scheduling, so 1 and 2 threads give the same bits.
//! The split depends only on the particle count, never on the thread count. With one
//! domain the order of every addition is exactly that of a plain sequential loop over the
//! list in (i, j) order followed by the walls, particle by particle.
//!
//! For the crossing pairs to be few, the particles of a large bed should be numbered
//! along a space-filling curve ([`morton_order`]), so that an index range is a compact
//! region of the bed: packing numbers its beds so ([`crate::dem::packing`], steps 6 and 7),
//! and a world built from positions a caller gives keeps the caller's numbering.
//!
//! **Per contact.** The kinematics (eq 6-2..6-6), the transport of the stored shear state
//! into the new tangent plane and the contact law's normal and tangential parts are the
//! engine's ([`super::engine`] module docs); this file only orders the work. Where the
//! law has a lane formula ([`NormalLaw::LANES`]: the linear law, Hertz–Mindlin) and the
//! copy of the hot loops is a wide one, the pair loop gathers its touching contacts and
//! computes [`LANES`] at a time ([`crate::contact::lanes`]), adding their results in list
//! order: the same bits as one at a time.

use super::engine::{carry_shear, carry_shear_t, Pair, Wall, WallContact};
use super::params::ShearRotation;
use crate::contact::lanes::{Lanes, Real, Vec3, LANES};
use crate::contact::law::{
    Coeffs, ContactLaw, Dissipation, NormalLaw, NormalState, TangentialLaw, TangentialState,
};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Beds of at least this many particles are split into [`DOMAINS`] domains whose forces
/// may be computed on different threads; smaller beds are one domain (a 200-sphere step is
/// of the order of 10 µs, comparable with handing work to a second thread twice a step).
/// The crossover is below this size: on the idle 2-core machine (`grainrig bench SCENE
/// --threads 1,2`, the README's DEM speed section) 2 000 spheres run 1.37–1.84× faster on
/// two threads (the range is from process to process, not understood), 20 000 1.87–1.94× and
/// 200 000 1.85–1.93× (with the contacts in lanes, [`crate::contact::lanes`]: 2 000
/// 1.85×, 20 000 1.76–1.93×, 200 000 2.03×). That
/// needs a bed numbered along a space-filling curve: the 2 000-sphere bed in its random
/// placement order (before packing renumbered it, [`crate::dem::packing`] step 6) had 51 %
/// of its pairs crossing between the domains and ran no faster on two threads (2.52–3.63 s
/// against 2.76 s). On the machine shared with four other sessions (load 15–20) 2 000
/// spheres ran 5.44 s on 2 threads against 4.52 s on 1 — a second thread does not pay
/// where no core is free.
pub const PARALLEL_MIN_PARTICLES: usize = 2000;

/// Number of domains of a large bed (two: one per core of the target machine). Fixed, so
/// that the result does not depend on the thread count.
pub const DOMAINS: usize = 2;

/// A (particle, wall) contact that is open and holds no state ([`World::wall_touching`](super::engine::World::wall_touching)).
pub const WALL_APART: u8 = 0;
/// A (particle, wall) contact that touched at the last step (or may hold restored state).
pub const WALL_TOUCHING: u8 = 1;
/// A (particle, wall) contact that is open while its law's memory recovers
/// ([`NormalLaw::remembers`]).
pub const WALL_RECOVERING: u8 = 2;

/// Per-particle force accumulators of one step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Acc {
    /// Total contact force, N.
    pub force: V3,
    /// Total contact torque, N·m.
    pub torque: V3,
    /// Normal dashpot forces (for the viscous ledger), N.
    pub f_dn: V3,
    /// Shear dashpot forces, N.
    pub f_ds: V3,
    /// Torque of the shear dashpot forces, N·m.
    pub t_ds: V3,
}

impl Default for Acc {
    fn default() -> Self {
        Acc {
            force: V3::zeros(),
            torque: V3::zeros(),
            f_dn: V3::zeros(),
            f_ds: V3::zeros(),
            t_ds: V3::zeros(),
        }
    }
}

/// Sums of one domain's force pass (added in neighbour-list order, then the walls').
#[derive(Debug, Clone, Copy)]
pub(crate) struct ForceSums {
    pub spring_n: f64,
    pub spring_s: f64,
    pub known: Dissipation,
    pub pp_contacts: usize,
    pub pw_contacts: usize,
    pub sliding: usize,
    pub normal_force_sum: f64,
    pub wall_total: V3,
    pub wall_dn: V3,
    pub wall_ds: V3,
}

impl Default for ForceSums {
    fn default() -> Self {
        ForceSums {
            spring_n: 0.0,
            spring_s: 0.0,
            known: Dissipation::default(),
            pp_contacts: 0,
            pw_contacts: 0,
            sliding: 0,
            normal_force_sum: 0.0,
            wall_total: V3::zeros(),
            wall_dn: V3::zeros(),
            wall_ds: V3::zeros(),
        }
    }
}

impl ForceSums {
    /// Add another domain's sums (callers join domains in a fixed order).
    pub fn join(&mut self, o: &ForceSums) {
        self.spring_n += o.spring_n;
        self.spring_s += o.spring_s;
        self.known += o.known;
        self.pp_contacts += o.pp_contacts;
        self.pw_contacts += o.pw_contacts;
        self.sliding += o.sliding;
        self.normal_force_sum += o.normal_force_sum;
        self.wall_total += o.wall_total;
        self.wall_dn += o.wall_dn;
        self.wall_ds += o.wall_ds;
    }
}

/// What stops a force pass.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Fault {
    /// A pair's distance is not a number.
    NanPair { a: usize, b: usize },
    /// A particle's centre passed through a wall that is also an escape plane.
    ThroughWall { i: usize, w: usize, rel: V3 },
}

/// Everything the force pass reads.
pub(crate) struct Kin<'a, L: ContactLaw> {
    pub pos: &'a [V3],
    pub vel: &'a [V3],
    pub omega: &'a [V3],
    pub radius: &'a [f64],
    pub pp: &'a L,
    pub pw: &'a L,
    pub rot_mode: ShearRotation,
    pub dt: f64,
    pub walls: &'a [Wall],
    pub wall_escape: &'a [bool],
    pub wall_coeffs: &'a [Coeffs<L>],
    pub box_x: V3,
    /// Wall velocity over the last step, m/s.
    pub vw: V3,
    /// Prefetch the second particle's data [`PREFETCH_PAIRS`] pairs ahead (large beds).
    pub prefetch: bool,
    /// Compute the touching pairs [`LANES`] at a time where the law can ([`NormalLaw::LANES`]).
    pub lanes: bool,
}

/// How many pairs ahead the pair loop of a large bed asks for the second particle's data
/// (`Kin::prefetch`).
pub const PREFETCH_PAIRS: usize = 8;

/// Beds of at least this many particles prefetch (`Kin::prefetch`): their world (about
/// 900 bytes per particle, 45 MB here) outgrows the machine's 32 MB last-level cache.
/// Measured alternating on one thread (a loaded machine, same bits): at 200 000 spheres the
/// pass with the pair index and the prefetch 1.06× the one before (median of 3); at 2 000
/// the prefetch cost about 3 % (2.107 s without it against 2.186 s with it, median of 7).
/// 20 000 is not measured.
pub const PREFETCH_MIN_PARTICLES: usize = 50_000;

/// A neighbour pair as the force pass first sees it: the two particles, and whether its
/// history ([`Pair`]) must be read while the pair is apart. `visit` is false only once the
/// pass has reset an open pair's state to its law's apart state (no memory:
/// [`NormalLaw::apart`], which leaves an apart state unchanged); while the pair stays open
/// the pass then skips its 100-odd bytes of history — most of a neighbour list, so most of
/// the list's memory traffic. Any change to the list or its history sets every `visit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Near {
    pub i: u32,
    pub j: u32,
    pub visit: bool,
}

/// Ask the CPU to start loading the cache line holding `p` (a hint: no effect on the
/// result, and no fault for any address).
#[inline(always)]
fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: PREFETCHT0 is part of SSE, which every x86-64 CPU has; it reads nothing
    // architecturally and never faults, whatever the address.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>(p as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// The relative kinematics of a touching pair (eq 6-2..6-6): separation `d` = x_b − x_a
/// (`dist2` = |d|²), radii, relative velocity `dv` = v_b − v_a and the spins — one contact
/// or [`LANES`] at once, by the same formula.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kinematics<T: Real>(
    d: Vec3<T>,
    dist2: T,
    rsum: T,
    (r_a, r_b): (T, T),
    dv: Vec3<T>,
    w_a: &Vec3<T>,
    w_b: &Vec3<T>,
) -> Kinematics<T> {
    let dist = dist2.sqrt();
    let n = d.unscale(dist);
    let delta = rsum - dist;
    let half = T::splat(0.5);
    // Lever arms to the contact point (the overlap shared equally).
    let ra = r_a - half * delta;
    let rb = r_b - half * delta;
    let wsum = w_a.scale(ra) + w_b.scale(rb);
    let u = dv - wsum.cross(&n);
    let un = u.dot(&n);
    Kinematics {
        n,
        delta,
        ra,
        rb,
        ut: u - n.scale(un),
        un,
    }
}

/// What [`kinematics`] returns: the unit normal n (a to b), the overlap δ, the lever arms,
/// the tangential relative velocity and the normal one (b relative to a along n).
struct Kinematics<T> {
    n: Vec3<T>,
    delta: T,
    ra: T,
    rb: T,
    ut: Vec3<T>,
    un: T,
}

/// The touching contacts the pair loop has found and not yet computed ([`LANES`] at most):
/// their inputs gathered by component, computed together by the law's lane formula
/// ([`NormalLaw::step_lanes`]), then added into the accumulators and sums lane by lane in
/// list order — every addition in the order of a loop computing one contact at a time, so
/// the result has the bits of that loop (`tests/dem_threads.rs`).
struct Batch<L: ContactLaw> {
    len: usize,
    q: [u32; LANES],
    ia: [u32; LANES],
    ib: [u32; LANES],
    d: Vec3<Lanes>,
    dist2: Lanes,
    rsum: Lanes,
    r_a: Lanes,
    r_b: Lanes,
    dv: Vec3<Lanes>,
    w_a: Vec3<Lanes>,
    w_b: Vec3<Lanes>,
    n_old: Vec3<Lanes>,
    fresh: [bool; LANES],
    cn: [<L::Normal as NormalLaw>::Coeffs; LANES],
    ct: [<L::Tangential as TangentialLaw>::Coeffs; LANES],
    normal: [NormalState<L>; LANES],
    tangential: [TangentialState<L>; LANES],
}

/// [`kinematics`] of the pair (`a`, `b`), one contact (where it is not gathered into lanes).
#[inline(always)]
fn one_kinematics<L: ContactLaw>(
    k: &Kin<'_, L>,
    (a, b): (usize, usize),
    d: V3,
    dist2: f64,
    rsum: f64,
) -> Kinematics<f64> {
    let (r, v, w) = (
        (k.radius[a], k.radius[b]),
        k.vel[b] - k.vel[a],
        (k.omega[a], k.omega[b]),
    );
    kinematics(d.into(), dist2, rsum, r, v.into(), &w.0.into(), &w.1.into())
}

/// Add a pair contact's force on b `f` (its dashpot parts `f_dn`, `f_ds`) to b's
/// accumulator and the opposite to a's: b first, then a, as every path does.
#[inline(always)]
fn add_pair_force(acc: &mut [Acc], (ia, ib): (usize, usize), f: V3, f_dn: V3, f_ds: V3) {
    let ab = &mut acc[ib];
    ab.force += f;
    ab.f_dn += f_dn;
    ab.f_ds += f_ds;
    let aa = &mut acc[ia];
    aa.force -= f;
    aa.f_dn -= f_dn;
    aa.f_ds -= f_ds;
}

#[inline(always)]
fn put(v: &mut Vec3<Lanes>, l: usize, x: &V3) {
    (v.x.0[l], v.y.0[l], v.z.0[l]) = (x.x, x.y, x.z);
}

impl<L: ContactLaw> Batch<L> {
    fn new() -> Self {
        let z = Lanes::splat(0.0);
        let z3 = Vec3::new(z, z, z);
        Batch {
            len: 0,
            q: [0; LANES],
            ia: [0; LANES],
            ib: [0; LANES],
            d: z3,
            dist2: z,
            rsum: z,
            r_a: z,
            r_b: z,
            dv: z3,
            w_a: z3,
            w_b: z3,
            n_old: z3,
            fresh: [true; LANES],
            cn: [Default::default(); LANES],
            ct: [Default::default(); LANES],
            normal: [Default::default(); LANES],
            tangential: [Default::default(); LANES],
        }
    }

    /// Lane `len..` a copy of lane 0, so that every lane the formula computes holds a
    /// real contact (their results are not read).
    #[cold]
    fn pad(&mut self) {
        for l in self.len..LANES {
            for v in [
                &mut self.d,
                &mut self.dv,
                &mut self.w_a,
                &mut self.w_b,
                &mut self.n_old,
            ] {
                (v.x.0[l], v.y.0[l], v.z.0[l]) = (v.x.0[0], v.y.0[0], v.z.0[0]);
            }
            for v in [
                &mut self.dist2,
                &mut self.rsum,
                &mut self.r_a,
                &mut self.r_b,
            ] {
                v.0[l] = v.0[0];
            }
            self.fresh[l] = self.fresh[0];
            self.cn[l] = self.cn[0];
            self.ct[l] = self.ct[0];
            self.normal[l] = self.normal[0];
            self.tangential[l] = self.tangential[0];
        }
    }

    /// Compute the gathered contacts and add them in, in list order; empties the batch.
    #[inline(always)]
    fn flush(&mut self, k: &Kin<'_, L>, pairs: &mut [Pair<L>], acc: &mut [Acc], s: &mut ForceSums) {
        if self.len == 0 {
            return;
        }
        if self.len < LANES {
            self.pad();
        }
        let (nlaw, tlaw) = (k.pp.normal(), k.pp.tangential());
        let shear = tlaw.active();
        let (dt, rot_mode) = (k.dt, k.rot_mode);
        let kin = kinematics(
            self.d,
            self.dist2,
            self.rsum,
            (self.r_a, self.r_b),
            self.dv,
            &self.w_a,
            &self.w_b,
        );
        let n = kin.n;
        let mut known = [Dissipation::default(); LANES];
        let ns = nlaw.step_lanes(
            &self.cn,
            &mut self.normal,
            kin.delta,
            -kin.un,
            dt,
            &mut known,
        );
        let mut fb = n.scale(ns.force_n);
        let fdn = n.scale(ns.damping_n);
        let zero = Vec3::<Lanes>::zeros();
        let (mut fds, mut tq, mut tqd) = (zero, zero, zero);
        let (mut sliding, mut stored_s) = ([false; LANES], Lanes::splat(0.0));
        if shear {
            let (n_old, w_a, w_b) = (self.n_old, self.w_a, self.w_b);
            let ts = tlaw.step_lanes(
                &self.ct,
                &mut self.tangential,
                self.fresh,
                #[inline(always)]
                |fs| carry_shear_t(fs, &n_old, &n, &w_a, &w_b, dt, rot_mode),
                &kin.ut,
                &ns,
                dt,
                &mut known,
            );
            sliding = ts.sliding;
            stored_s = ts.stored_j;
            fds = ts.damping;
            fb = fb + ts.force;
            tq = n.cross(&ts.force);
            tqd = n.cross(&fds);
        }
        let (ta, tda) = (tq.scale(kin.ra), tqd.scale(kin.ra));
        let (tb, tdb) = (tq.scale(kin.rb), tqd.scale(kin.rb));
        for l in 0..self.len {
            let (ia, ib) = (self.ia[l] as usize, self.ib[l] as usize);
            s.spring_n += ns.stored_j.0[l];
            s.pp_contacts += 1;
            s.normal_force_sum += ns.force_n.0[l].abs();
            s.known += known[l];
            if shear {
                if sliding[l] {
                    s.sliding += 1;
                }
                s.spring_s += stored_s.0[l];
                let aa = &mut acc[ia];
                aa.torque -= ta.lane(l);
                aa.t_ds -= tda.lane(l);
                let ab = &mut acc[ib];
                ab.torque -= tb.lane(l);
                ab.t_ds -= tdb.lane(l);
            }
            let p = &mut pairs[self.q[l] as usize];
            p.n = n.lane(l);
            p.touching = true;
            p.normal = self.normal[l];
            p.tangential = self.tangential[l];
            add_pair_force(acc, (ia, ib), fb.lane(l), fdn.lane(l), fds.lane(l));
        }
        self.len = 0;
    }
}

/// The particle–particle contacts of `pairs` (with their index `near`, the same length),
/// adding into `acc` (which holds particles `off..off + acc.len()`) in list order.
#[inline(always)]
pub(crate) fn pair_forces<L: ContactLaw>(
    k: &Kin<'_, L>,
    (pairs, near): (&mut [Pair<L>], &mut [Near]),
    acc: &mut [Acc],
    off: usize,
    s: &mut ForceSums,
) -> Result<(), Fault> {
    let (nlaw, tlaw) = (k.pp.normal(), k.pp.tangential());
    let shear = tlaw.active();
    let (dt, rot_mode) = (k.dt, k.rot_mode);
    // Equal lengths and one range check per pair let the compiler drop the per-access
    // bounds checks.
    let np = k.pos.len();
    let (pos, vel, omega, radius) = (k.pos, &k.vel[..np], &k.omega[..np], &k.radius[..np]);
    let na = acc.len();
    let ahead = PREFETCH_PAIRS;
    assert_eq!(pairs.len(), near.len());
    let lanes = k.lanes
        && <L::Normal as NormalLaw>::LANES
        && (!shear || <L::Tangential as TangentialLaw>::LANES);
    let mut batch = Batch::<L>::new();
    for q in 0..near.len() {
        if k.prefetch {
            if let Some(next) = near.get(q + ahead) {
                let jn = next.j as usize;
                prefetch(pos.as_ptr().wrapping_add(jn));
                prefetch(vel.as_ptr().wrapping_add(jn));
                prefetch(omega.as_ptr().wrapping_add(jn));
                prefetch(radius.as_ptr().wrapping_add(jn));
                let aj = acc.as_ptr().wrapping_add(jn.wrapping_sub(off));
                prefetch(aj);
                prefetch((aj as *const u8).wrapping_add(std::mem::size_of::<Acc>() - 1));
                if next.visit {
                    let h = pairs.as_ptr().wrapping_add(q + ahead);
                    prefetch(h);
                    prefetch((h as *const u8).wrapping_add(std::mem::size_of::<Pair<L>>() - 1));
                }
            }
        }
        let (a, b) = (near[q].i as usize, near[q].j as usize);
        assert!(a < np && b < np && a >= off && b >= off && a - off < na && b - off < na);
        let d = pos[b] - pos[a];
        let dist2 = d.norm_squared();
        let rsum = radius[a] + radius[b];
        if dist2 >= rsum * rsum || dist2.is_nan() {
            if !near[q].visit && !dist2.is_nan() {
                // Apart since a step that left it in its apart state: nothing to do.
                continue;
            }
            if lanes && (pairs[q].touching || nlaw.remembers(&pairs[q].normal)) {
                // Work that adds to the sums: the contacts gathered so far first, so that
                // every sum keeps list order.
                batch.flush(k, pairs, acc, s);
            }
            let p = &mut pairs[q];
            if p.touching {
                // The contact opened this step.
                p.touching = false;
                let (cn, ct) = &p.coeffs;
                let dist = dist2.sqrt();
                if shear {
                    // Its tangential state slides back at zero normal force: the
                    // kinematics of this step, as for a touching contact.
                    let (wa, wb) = (&omega[a], &omega[b]);
                    let kin = one_kinematics(k, (a, b), d, dist2, rsum);
                    let (n, ut): (V3, V3) = (kin.n.into(), kin.ut.into());
                    let n_old = p.n;
                    L::Tangential::transport(
                        &mut p.tangential,
                        #[inline(always)]
                        |fs| carry_shear(fs, &n_old, &n, wa, wb, dt, rot_mode),
                    );
                    tlaw.separate(ct, &mut p.tangential, &ut, dt, &mut s.known);
                } else {
                    p.tangential = Default::default();
                }
                s.spring_n += nlaw.separate(cn, &mut p.normal, rsum - dist, dt, &mut s.known);
            } else if nlaw.remembers(&p.normal) {
                // A hereditary contact's dent recovering while the pair stays listed.
                let overlap = rsum - dist2.sqrt();
                nlaw.recover(&p.coeffs.0, &mut p.normal, overlap, dt, &mut s.known);
            } else {
                nlaw.apart(&mut p.normal);
                near[q].visit = false;
            }
            if dist2.is_nan() {
                return Err(Fault::NanPair { a, b });
            }
            continue;
        }
        near[q].visit = true;
        if lanes {
            let (l, p) = (batch.len, &pairs[q]);
            let g = &mut batch;
            put(&mut g.d, l, &d);
            g.dist2.0[l] = dist2;
            g.rsum.0[l] = rsum;
            g.r_a.0[l] = radius[a];
            g.r_b.0[l] = radius[b];
            put(&mut g.dv, l, &(vel[b] - vel[a]));
            put(&mut g.w_a, l, &omega[a]);
            put(&mut g.w_b, l, &omega[b]);
            put(&mut g.n_old, l, &p.n);
            g.fresh[l] = !p.touching;
            (g.cn[l], g.ct[l]) = p.coeffs;
            g.normal[l] = p.normal;
            g.tangential[l] = p.tangential;
            g.q[l] = q as u32;
            (g.ia[l], g.ib[l]) = ((a - off) as u32, (b - off) as u32);
            g.len = l + 1;
            if g.len == LANES {
                batch.flush(k, pairs, acc, s);
            }
            continue;
        }
        let p = &mut pairs[q];
        let kin = one_kinematics(k, (a, b), d, dist2, rsum);
        let (n, delta, ra, rb, un): (V3, _, _, _, _) =
            (kin.n.into(), kin.delta, kin.ra, kin.rb, kin.un);
        let (cn, ct) = &p.coeffs;
        let ns = nlaw.step(cn, &mut p.normal, delta, -un, dt, &mut s.known);
        s.spring_n += ns.stored_j;
        s.pp_contacts += 1;
        s.normal_force_sum += ns.force_n.abs();
        let mut fb = n * ns.force_n;
        let fdn = n * ns.damping_n;
        let mut fds = V3::zeros();
        let (ia, ib) = (a - off, b - off);
        if shear {
            let ut: V3 = kin.ut.into();
            // Carry the stored shear state into the new tangent plane.
            if p.touching {
                let (n_old, wa, wb) = (p.n, &omega[a], &omega[b]);
                L::Tangential::transport(
                    &mut p.tangential,
                    #[inline(always)]
                    |fs| carry_shear(fs, &n_old, &n, wa, wb, dt, rot_mode),
                );
            } else {
                p.tangential = Default::default();
            }
            let ts = tlaw.step(ct, &mut p.tangential, &ut, &ns, dt, &mut s.known);
            if ts.sliding {
                s.sliding += 1;
            }
            s.spring_s += ts.stored_j;
            fds = ts.damping;
            let ft = ts.force;
            fb += ft;
            let tq = n.cross(&ft);
            let tqd = n.cross(&fds);
            let aa = &mut acc[ia];
            aa.torque -= tq * ra;
            aa.t_ds -= tqd * ra;
            let ab = &mut acc[ib];
            ab.torque -= tq * rb;
            ab.t_ds -= tqd * rb;
        }
        p.n = n;
        p.touching = true;
        add_pair_force(acc, (ia, ib), fb, fdn, fds);
    }
    batch.flush(k, pairs, acc, s);
    Ok(())
}

/// The wall contacts of particles `off..off + acc.len()` (their states `contacts`, one per
/// wall per particle), adding into `acc` after the pairs.
#[inline(always)]
pub(crate) fn wall_forces<L: ContactLaw>(
    k: &Kin<'_, L>,
    contacts: &mut [WallContact<L>],
    touching: &mut [u8],
    acc: &mut [Acc],
    off: usize,
    s: &mut ForceSums,
) -> Result<(), Fault> {
    let (nlaw, tlaw) = (k.pw.normal(), k.pw.tangential());
    let shear = tlaw.active();
    let dt = k.dt;
    let nw = k.walls.len();
    let vw = k.vw;
    let m = acc.len();
    let range = off..off + m;
    let parts = k.pos[range.clone()]
        .iter()
        .zip(&k.vel[range.clone()])
        .zip(&k.omega[range.clone()])
        .zip(&k.radius[range.clone()])
        .zip(&k.wall_coeffs[range]);
    let escape = &k.wall_escape[..nw];
    for (li, ((((xi, vi), wi), r), coeffs)) in parts.enumerate() {
        let ai = &mut acc[li];
        let i = off + li;
        let rel = xi - k.box_x;
        let (cn, ct) = coeffs;
        let (vi, wi, r) = (*vi, *wi, *r);
        let mine = &mut contacts[li * nw..(li + 1) * nw];
        let mine_t = &mut touching[li * nw..(li + 1) * nw];
        // Most particles of a bed are clear of every wall and hold no wall state: one
        // branch-free pass over the planes finds them (the same dw as below; a NaN is not
        // clear, so the per-wall pass reports it).
        let clear = k.walls.iter().fold(true, |c, wall| {
            c & (wall.normal.dot(&rel) - wall.offset >= r)
        });
        if clear && mine_t.iter().all(|&t| t == WALL_APART) {
            continue;
        }
        for (w, (wall, t)) in k.walls.iter().zip(mine_t.iter_mut()).enumerate() {
            let dw = wall.normal.dot(&rel) - wall.offset;
            if dw < 0.0 && escape[w] {
                return Err(Fault::ThroughWall { i, w, rel });
            }
            if dw >= r || dw.is_nan() {
                if *t == WALL_RECOVERING {
                    // A hereditary contact's dent recovering (see the pair loop).
                    let c = &mut mine[w];
                    nlaw.recover(cn, &mut c.normal, r - dw, dt, &mut s.known);
                    if !nlaw.remembers(&c.normal) {
                        *t = WALL_APART;
                    }
                } else if *t == WALL_TOUCHING {
                    // The contact opened this step (see the pair loop); its state is
                    // released once, then not read again while it stays open (unless its
                    // law remembers: then it recovers, above, until it has forgotten).
                    let c = &mut mine[w];
                    let delta = r - dw;
                    if shear {
                        let m = wall.normal;
                        let rp = r - 0.5 * delta;
                        let u = vi - vw + m.cross(&wi) * rp;
                        let ut = u - m * u.dot(&m);
                        L::Tangential::transport(&mut c.tangential, |fs| fs - m * fs.dot(&m));
                        tlaw.separate(ct, &mut c.tangential, &ut, dt, &mut s.known);
                    } else {
                        c.tangential = Default::default();
                    }
                    s.spring_n += nlaw.separate(cn, &mut c.normal, delta, dt, &mut s.known);
                    *t = if nlaw.remembers(&c.normal) {
                        WALL_RECOVERING
                    } else {
                        WALL_APART
                    };
                }
                continue;
            }
            let c = &mut mine[w];
            let m = wall.normal;
            let delta = r - dw;
            let rp = r - 0.5 * delta;
            let u = vi - vw + m.cross(&wi) * rp;
            let un = u.dot(&m);
            let ns = nlaw.step(cn, &mut c.normal, delta, -un, dt, &mut s.known);
            s.spring_n += ns.stored_j;
            *t = WALL_TOUCHING;
            s.pw_contacts += 1;
            s.normal_force_sum += ns.force_n.abs();
            let mut f = m * ns.force_n;
            let fdn = m * ns.damping_n;
            let mut fds = V3::zeros();
            if shear {
                let ut = u - m * un;
                // A wall's normal does not turn: only remove any normal drift.
                L::Tangential::transport(&mut c.tangential, |fs| fs - m * fs.dot(&m));
                let ts = tlaw.step(ct, &mut c.tangential, &ut, &ns, dt, &mut s.known);
                if ts.sliding {
                    s.sliding += 1;
                }
                s.spring_s += ts.stored_j;
                fds = ts.damping;
                let ft = ts.force;
                f += ft;
                // torque = r × F with r = −rp·m
                ai.torque -= m.cross(&ft) * rp;
                ai.t_ds -= m.cross(&fds) * rp;
            }
            ai.force += f;
            ai.f_dn += fdn;
            ai.f_ds += fds;
            s.wall_total += f;
            s.wall_dn += fdn;
            s.wall_ds += fds;
        }
    }
    Ok(())
}

/// One domain's force pass: its own pairs, then its particles' walls, adding into
/// accumulators the last update cleared (the world keeps them zero between steps). Inlined
/// into each instruction-set copy of the step ([`super::isa`]).
#[inline(always)]
pub(crate) fn domain_forces<L: ContactLaw>(
    k: &Kin<'_, L>,
    pairs: (&mut [Pair<L>], &mut [Near]),
    walls: (&mut [WallContact<L>], &mut [u8]),
    acc: &mut [Acc],
    off: usize,
) -> Result<ForceSums, Fault> {
    let mut s = ForceSums::default();
    pair_forces(k, pairs, acc, off, &mut s)?;
    wall_forces(k, walls.0, walls.1, acc, off, &mut s)?;
    Ok(s)
}

/// The permutation that numbers `positions` along a Morton (Z-order) curve on a grid of
/// cubic cells of side `cell` (use about a particle diameter): `order[k]` is the index of
/// the particle that becomes number k. Equal keys keep their order, so the result is
/// deterministic. Numbering a large bed this way keeps neighbours close in memory and
/// makes each force domain a compact region.
pub fn morton_order(positions: &[V3], cell: f64) -> Vec<usize> {
    let mut lo = V3::repeat(f64::INFINITY);
    for p in positions {
        lo = lo.inf(p);
    }
    let spread = |v: u64| -> u64 {
        // Spread the low 21 bits of v to every third bit.
        let mut x = v & 0x1f_ffff;
        x = (x | (x << 32)) & 0x1f00000000ffff;
        x = (x | (x << 16)) & 0x1f0000ff0000ff;
        x = (x | (x << 8)) & 0x100f00f00f00f00f;
        x = (x | (x << 4)) & 0x10c30c30c30c30c3;
        x = (x | (x << 2)) & 0x1249249249249249;
        x
    };
    let key = |p: &V3| -> u64 {
        let c = |k: usize| {
            let v = ((p[k] - lo[k]) / cell).floor();
            if v.is_finite() && v > 0.0 {
                (v as u64).min(0x1f_ffff)
            } else {
                0
            }
        };
        spread(c(0)) | (spread(c(1)) << 1) | (spread(c(2)) << 2)
    };
    let keys: Vec<u64> = positions.iter().map(key).collect();
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by_key(|&i| keys[i]);
    order
}
