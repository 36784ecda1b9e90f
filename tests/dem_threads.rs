//! DEM on two threads: a bed large enough to be split into force domains gives the same
//! bits on 1 and 2 threads (positions, velocities, spins, contact history and the whole
//! energy ledger), and its ledger still closes; skipping the pairs that stay apart changes
//! no bit either.

mod common;

use common::dem::{assert_same_world, bits};
use grainrig::dem::engine::{World, WorldSpec, DOMAINS, PARALLEL_MIN_PARTICLES};
use grainrig::dem::lattice::lattice_positions;
use grainrig::dem::motion::{Motion, Sinusoid};
use grainrig::dem::packing::{box_walls, escape_planes};
use grainrig::dem::params::{ContactOptions, PairParams};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

const R: f64 = 0.00755;
const M: f64 = 0.00211;

/// A Table 7.1 bed of `n` spheres on a lattice in a floor of `lx` × `ly`, with seeded
/// random velocities and spins so that contacts form, slide and open within a few hundred
/// steps.
fn lattice_world(n: usize, lx: f64, ly: f64) -> World {
    lattice_world_with(n, lx, ly, ContactOptions::default())
}

/// [`lattice_world`] under contact options `options`.
fn lattice_world_with(n: usize, lx: f64, ly: f64, options: ContactOptions) -> World {
    let inner = [lx, ly, 0.04];
    let pos = lattice_positions(n, R, inner, 0.02, 7).unwrap();
    let walls = box_walls(inner, None);
    let escape = escape_planes(&walls, Some(1.0));
    let mut w = World::new(WorldSpec {
        radii: vec![R; pos.len()],
        masses: vec![M; pos.len()],
        positions: pos,
        walls,
        escape,
        pp: PairParams::table_7_1_particle_particle(),
        pw: PairParams::table_7_1_particle_wall(),
        options,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        time_step_s: Some(1e-5),
    })
    .unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for i in 0..w.len() {
        w.vel[i] = Vector3::from_fn(|_, _| rng.gen_range(-0.2..0.2));
        w.omega[i] = Vector3::from_fn(|_, _| rng.gen_range(-20.0..20.0));
    }
    w
}

fn shake(mut w: World, threads: usize, steps: u64) -> World {
    w.threads = threads;
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
    w.set_box(m.displacement(0.0), m.displacement(-w.dt));
    w.reset_ledger();
    w.run_prescribed(&m, steps).unwrap();
    w
}

/// 1 and 2 threads on a 2 400-sphere bed (split into [`DOMAINS`] force domains): identical
/// bits everywhere after 600 steps with contacts forming, sliding and opening. The
/// reference is the same code on one thread; what could differ is only the order of the
/// additions, which the domains fix.
#[test]
fn two_threads_give_the_same_bits_as_one() {
    let n = 2400;
    assert!(n >= PARALLEL_MIN_PARTICLES);
    let w0 = lattice_world(n, 0.72, 0.48);
    assert_eq!(w0.domain_count(), DOMAINS);
    let a = shake(w0.clone(), 1, 600);
    let b = shake(w0, 2, 600);
    assert!(a.stats.pp_contacts > n / 10, "{:?}", a.stats);
    assert!(a.stats.sliding_contacts > 0, "{:?}", a.stats);
    assert!(
        a.rebuilds > 1,
        "the neighbour list was rebuilt during the run"
    );
    assert_same_world(&a, &b);
    assert_eq!(a.ledger.friction_j.to_bits(), b.ledger.friction_j.to_bits());
    assert_eq!(
        a.ledger.wall_work_j.to_bits(),
        b.ledger.wall_work_j.to_bits()
    );
    // The split bed is still the same physics: its ledger closes as the small beds' do
    // (tests/dem_engine.rs: below 5e-4 of the dissipated energy).
    assert!(a.ledger.dissipated_j() > 0.0);
    assert!(
        a.ledger.relative_closure_error() < 5e-4,
        "closure {:e}",
        a.ledger.relative_closure_error()
    );
}

/// The size: a 20 000-sphere bed (the floor of `rigs/container-vertical-50hz-20k.toml`)
/// gives the same ledger bits and the same state on 1 and 2 threads over 300 steps with
/// contacts forming, sliding and opening and the neighbour list rebuilt.
#[test]
fn twenty_thousand_spheres_give_the_same_bits_on_two_threads() {
    let n = 20_000;
    let w0 = lattice_world(n, 1.8, 1.2);
    assert_eq!(w0.len(), n);
    assert_eq!(w0.domain_count(), DOMAINS);
    let a = shake(w0.clone(), 1, 300);
    let b = shake(w0, 2, 300);
    assert!(a.stats.pp_contacts > n / 10, "{:?}", a.stats);
    assert!(a.stats.sliding_contacts > 0, "{:?}", a.stats);
    assert!(a.rebuilds > 1, "{} rebuilds", a.rebuilds);
    let la = serde_json::to_string(&a.ledger).unwrap();
    let lb = serde_json::to_string(&b.ledger).unwrap();
    assert_eq!(la, lb);
    assert_eq!(bits(&a.pos), bits(&b.pos));
    assert_eq!(bits(&a.omega), bits(&b.omega));
    assert_eq!(a.pairs(), b.pairs());
    assert!(a.ledger.dissipated_j() > 0.0);
    assert!(a.ledger.relative_closure_error() < 5e-4);
}

/// The neighbour list's rebuild test reads the largest displacement since the last rebuild
/// as each domain's update measured it, instead of scanning every position at the next step
/// (which made the thread running one domain read the other's positions every step). The
/// reference is a twin world made to scan: `translate` by zero moves nothing (x + 0 = x)
/// but discards the measured value, so the twin decides from a full scan of its positions
/// at every step. Same bits and the same number of rebuilds, on one domain (200 spheres)
/// and on two (2 400 spheres, two threads against one).
#[test]
fn the_measured_displacement_rebuilds_as_a_scan_would() {
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
    for (n, lx, ly, steps, threads) in [(200, 0.18, 0.12, 3000, 1), (2400, 0.72, 0.48, 600, 2)] {
        let mut a = lattice_world(n, lx, ly);
        let mut b = a.clone();
        a.threads = threads;
        b.threads = 1;
        for w in [&mut a, &mut b] {
            w.set_box(m.displacement(0.0), m.displacement(-w.dt));
            w.reset_ledger();
        }
        for _ in 0..steps {
            a.run_prescribed(&m, 1).unwrap();
            b.translate(Vector3::zeros());
            b.run_prescribed(&m, 1).unwrap();
        }
        assert!(a.rebuilds > 2, "{n} spheres: {} rebuilds", a.rebuilds);
        assert_eq!(a.rebuilds, b.rebuilds, "{n} spheres");
        assert_same_world(&a, &b);
    }
}

/// Below the crossover a bed is one domain: the plain sequential order.
#[test]
fn small_beds_stay_one_domain() {
    let w = lattice_world(200, 0.18, 0.12);
    assert_eq!(w.domain_count(), 1);
}

/// The lattice fill places every sphere inside the box floor's walls, above the floor and
/// apart from every other (pairwise distances ≥ 2R, checked exhaustively), and numbers
/// them along a Morton curve: consecutive spheres are mostly neighbours (mean step between
/// consecutive centres under 2 diameters: 1.54 by an independent Python computation of the
/// same lattice and curve, against 20 for a random order).
#[test]
fn lattice_fill_is_inside_and_apart() {
    let (lx, ly) = (0.72, 0.48);
    let p = lattice_positions(2400, R, [lx, ly, 0.04], 0.02, 7).unwrap();
    assert_eq!(p.len(), 2400);
    for x in &p {
        assert!(
            x.x >= R && x.x <= lx - R && x.y >= R && x.y <= ly - R && x.z >= R,
            "{x}"
        );
    }
    let mut min_d = f64::INFINITY;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            min_d = min_d.min((p[i] - p[j]).norm());
        }
    }
    assert!(min_d >= 2.0 * R, "closest pair {min_d} m");
    let mean_step: f64 =
        p.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>() / (p.len() - 1) as f64;
    assert!(mean_step < 4.0 * R, "mean step {mean_step} m");
}

/// Step `w` `steps` times with the force pass reading every listed pair's history at every
/// step (the pair index renewed before each, as after any change to the list): the pass as
/// it was before it skipped pairs that stay apart.
fn shake_visiting_every_pair(mut w: World, steps: u64) -> World {
    w.threads = 1;
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
    w.set_box(m.displacement(0.0), m.displacement(-w.dt));
    w.reset_ledger();
    for _ in 0..steps {
        w.restore_pairs(&[]);
        w.run_prescribed(&m, 1).unwrap();
    }
    w
}

/// Skipping the listed pairs that stay apart changes no bit: a 2 400-sphere bed (two
/// domains and their crossing pairs) shaken 600 steps, contacts forming, sliding and
/// opening, ends with the same state, contact history and ledger as the same bed with
/// every pair visited at every step — while most of the list is skipped.
#[test]
fn skipping_pairs_long_apart_changes_no_bit() {
    let w0 = lattice_world(2400, 0.72, 0.48);
    let a = shake(w0.clone(), 1, 600);
    let b = shake_visiting_every_pair(w0, 600);
    let listed = a.pairs().map_or(0, |p| p.len());
    println!(
        "{} of {listed} listed pairs read at the next step ({} touching)",
        a.pairs_to_visit(),
        a.stats.pp_contacts
    );
    assert!(
        a.pairs_to_visit() < listed / 2,
        "{} of {listed} pairs visited",
        a.pairs_to_visit()
    );
    assert!(
        a.stats.sliding_contacts > 0 && a.rebuilds > 1,
        "{:?}",
        a.stats
    );
    assert_same_world(&a, &b);
}

/// The force pass and the update compiled for x86-64-v4 (AVX-512) and for x86-64-v3 (AVX2,
/// FMA) — the widest the CPU runs is the default — give the bits of the copy compiled for
/// baseline x86-64 ([`grainrig::dem::isa`]): a 2 400-sphere bed, two force domains on two
/// threads, 600 steps. A copy this CPU cannot run is not tried (the test says which ran).
#[test]
fn wide_and_portable_code_give_the_same_bits() {
    use grainrig::dem::isa::{widest, Code};
    let w0 = lattice_world(2400, 0.72, 0.48);
    assert_eq!(w0.code(), widest(), "a world takes the widest copy");
    let mut portable = w0.clone();
    assert!(!portable.set_wide_code(false));
    assert_eq!(portable.code(), Code::Portable);
    let b = shake(portable, 2, 600);
    assert!(
        b.stats.sliding_contacts > 0 && b.rebuilds > 1,
        "{:?}",
        b.stats
    );
    let mut ran = vec![];
    for code in [Code::V3, Code::V4] {
        let mut w = w0.clone();
        if w.set_code(code) != code {
            continue;
        }
        ran.push(code.name());
        let a = shake(w, 2, 600);
        assert_same_world(&a, &b);
    }
    println!(
        "compared with the portable copy: {ran:?} (widest here: {:?})",
        widest()
    );
}

/// The pair loop's touching contacts computed sixteen at a time by the linear law's lane
/// formula (the default) against one at a time (`set_lanes(false)`, the loop every other
/// law runs): the same bits everywhere — positions, velocities, spins, contact table, wall
/// contacts and ledger — under each shear rotation policy and tension policy, on one
/// domain (200 spheres) and on two domains and two threads (2 400 spheres). The reference
/// is the one-contact path, whose arithmetic is nalgebra's; the lanes could differ in any
/// operation's order or rounding, or in a branch taken as a select.
#[test]
fn contacts_in_lanes_give_the_same_bits_as_one_at_a_time() {
    use grainrig::dem::params::{NormalTension, ShearRotation};
    let cases = [
        (
            200,
            0.12,
            0.12,
            ShearRotation::Rotate,
            NormalTension::Clamp,
            1,
            3000,
        ),
        (
            200,
            0.12,
            0.12,
            ShearRotation::ProjectRescale,
            NormalTension::Allow,
            1,
            2000,
        ),
        (
            200,
            0.12,
            0.12,
            ShearRotation::Project,
            NormalTension::Clamp,
            1,
            2000,
        ),
        (
            2400,
            0.72,
            0.48,
            ShearRotation::Rotate,
            NormalTension::Clamp,
            2,
            600,
        ),
    ];
    for (n, lx, ly, shear_rotation, normal_tension, threads, steps) in cases {
        let options = ContactOptions {
            normal_tension,
            shear_rotation,
        };
        let w0 = lattice_world_with(n, lx, ly, options);
        // Lanes run in the wide copies only (the portable copy computes one at a time).
        println!("{n} spheres, {shear_rotation:?}: code {}", w0.code().name());
        let mut one = w0.clone();
        one.set_lanes(false);
        let b = shake(one, threads, steps);
        let a = shake(w0, threads, steps);
        assert!(
            a.stats.pp_contacts > 0 && a.stats.sliding_contacts > 0 && a.rebuilds > 1,
            "{n} spheres, {shear_rotation:?}: {:?}",
            a.stats
        );
        assert_same_world(&a, &b);
    }
}
