//! DEM engine: contact laws against analytic solutions, the energy ledger, the stop-the-run
//! errors and determinism. Small beds and short runs only.

use grainrig::dem::engine::{Prescribed, Wall, World, WorldSpec};
use grainrig::dem::motion::{AtRest, Sinusoid};
use grainrig::dem::packing::{self, box_walls, escape_planes, PackingSpec};
use grainrig::dem::params::{ContactOptions, NormalTension, PairParams};
use grainrig::Error;
use nalgebra::Vector3;

const R: f64 = 0.00755;
const M: f64 = 0.00211;

fn pp(zeta: f64, mu: f64) -> PairParams {
    PairParams {
        normal_stiffness_n_per_m: 6500.0,
        shear_stiffness_n_per_m: 4613.0,
        normal_damping_ratio: zeta,
        shear_damping_ratio: zeta,
        friction_coefficient: mu,
    }
}

fn floor_only() -> Vec<Wall> {
    vec![Wall {
        normal: Vector3::z(),
        offset: 0.0,
    }]
}

fn world(
    pos: Vec<Vector3<f64>>,
    walls: Vec<Wall>,
    pair: PairParams,
    wall: PairParams,
    g: f64,
    tension: NormalTension,
    dt: f64,
) -> World {
    let n = pos.len();
    World::new(WorldSpec {
        positions: pos,
        radii: vec![R; n],
        masses: vec![M; n],
        escape: vec![],
        walls,
        pp: pair,
        pw: wall,
        options: ContactOptions {
            normal_tension: tension,
            ..Default::default()
        },
        gravity: Vector3::new(0.0, 0.0, -g),
        time_step_s: Some(dt),
    })
    .unwrap()
}

/// Linear spring–dashpot with the dashpot allowed to pull: the contact ends at δ = 0 after
/// half a damped period, so the restitution coefficient is exactly
/// e = exp(−πζ/√(1−ζ²)) (analytic; eq 6-21, 6-22 with m_eff = m for a wall).
#[test]
fn wall_impact_restitution_matches_analytic() {
    for zeta in [0.0, 0.2, 0.5] {
        let mut w = world(
            vec![Vector3::new(0.0, 0.0, R + 1e-4)],
            floor_only(),
            pp(0.0, 0.0),
            pp(zeta, 0.0),
            0.0,
            NormalTension::Allow,
            1e-7,
        );
        w.vel[0] = Vector3::new(0.0, 0.0, -0.2);
        w.reset_ledger();
        w.run_prescribed(&AtRest, 40_000).unwrap();
        let e = w.vel[0].z / 0.2;
        let expect = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (e - expect).abs() < 2e-3,
            "ζ={zeta}: e={e}, analytic {expect}"
        );
        // Ledger: the loss is ½mv0²(1 − e²), all normal viscous.
        let loss = 0.5 * M * 0.04 * (1.0 - e * e);
        assert!((w.ledger.viscous_normal_j - loss).abs() < 1e-3 * 0.5 * M * 0.04 + 1e-12);
        assert!(w.ledger.residual_j().abs() < 1e-4 * 0.5 * M * 0.04);
    }
}

/// Head-on collision of two spheres: the same formula with m_eff = m/2 (eq 6-23).
#[test]
fn pair_impact_restitution_uses_effective_mass() {
    let zeta = 0.2;
    let mut w = world(
        vec![
            Vector3::new(0.0, 0.0, 0.1),
            Vector3::new(2.0 * R + 1e-4, 0.0, 0.1),
        ],
        vec![],
        pp(zeta, 0.0),
        pp(0.0, 0.0),
        0.0,
        NormalTension::Allow,
        1e-7,
    );
    w.vel[0] = Vector3::new(0.1, 0.0, 0.0);
    w.vel[1] = Vector3::new(-0.1, 0.0, 0.0);
    w.run_prescribed(&AtRest, 40_000).unwrap();
    let e = (w.vel[1].x - w.vel[0].x) / 0.2;
    let expect = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    assert!((e - expect).abs() < 2e-3, "e={e}, analytic {expect}");
}

/// With the default clamp the normal force never pulls, the contact ends earlier and the
/// rebound is faster than the tensile case (a qualitative check that the option acts).
#[test]
fn clamp_option_changes_rebound() {
    let mut res = vec![];
    for t in [NormalTension::Clamp, NormalTension::Allow] {
        let mut w = world(
            vec![Vector3::new(0.0, 0.0, R + 1e-4)],
            floor_only(),
            pp(0.0, 0.0),
            pp(0.5, 0.0),
            0.0,
            t,
            1e-7,
        );
        w.vel[0] = Vector3::new(0.0, 0.0, -0.2);
        w.reset_ledger();
        w.run_prescribed(&AtRest, 40_000).unwrap();
        assert!(w.ledger.residual_j().abs() < 1e-3 * 0.5 * M * 0.04);
        res.push(w.vel[0].z);
    }
    assert!(res[0] > res[1] * 1.05, "{res:?}");
}

/// A sphere launched sliding (no spin) on a floor: Coulomb friction (eq 6-29, 6-30) brings it
/// to rolling at v = 5/7·v0 for a solid sphere (I = 2/5 mR²), dissipating 2/7 of ½mv0² in
/// friction (analytic rigid-body result).
#[test]
fn sliding_sphere_rolls_at_five_sevenths() {
    let g = 9.81;
    let mu = 0.3;
    let mut w = world(
        vec![Vector3::new(0.0, 0.0, R - M * g / 13000.0)],
        floor_only(),
        pp(0.0, 0.0),
        PairParams {
            normal_stiffness_n_per_m: 13000.0,
            shear_stiffness_n_per_m: 9226.0,
            normal_damping_ratio: 0.3,
            shear_damping_ratio: 0.3,
            friction_coefficient: mu,
        },
        g,
        NormalTension::Clamp,
        1e-5,
    );
    // settle the normal contact first
    w.run_prescribed(&AtRest, 5000).unwrap();
    let v0 = 0.5;
    w.vel[0].x = v0;
    w.reset_ledger();
    // sliding time v0·2/(7μg) ≈ 0.049 s; run 0.1 s
    w.run_prescribed(&AtRest, 10_000).unwrap();
    let v = w.vel[0].x;
    assert!((v / v0 - 5.0 / 7.0).abs() < 0.01, "v/v0 = {}", v / v0);
    let ke0 = 0.5 * M * v0 * v0;
    let fric = w.ledger.friction_j;
    assert!(
        (fric / ke0 - 2.0 / 7.0).abs() < 0.02,
        "friction/KE0 = {}",
        fric / ke0
    );
    assert!(w.ledger.residual_j().abs() < 2e-3 * ke0, "{:?}", w.ledger);
}

fn small_spec(seed: u64) -> PackingSpec {
    let mut s = PackingSpec::thesis(24, seed);
    s.inner_size_m = [0.05, 0.05, 0.05];
    s.growth_steps = 1000;
    s
}

fn shake_small(bed: &packing::Bed, dt: f64, secs: f64) -> grainrig::dem::Ledger {
    let walls = box_walls(bed.spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.1));
    let mut w = bed.world(walls, esc, Some(dt)).unwrap();
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
    use grainrig::dem::Motion;
    w.set_box(m.displacement(0.0), m.displacement(-dt));
    w.reset_ledger();
    w.run_prescribed(&m, (secs / dt).round() as u64).unwrap();
    w.ledger
}

/// The ledger closes to well within 0.5 % of the dissipated energy and its residual shrinks
/// when the time step is halved (consistency with the leapfrog).
#[test]
fn ledger_closes_and_residual_shrinks_with_dt() {
    let bed = packing::pack(&small_spec(3)).unwrap();
    let l1 = shake_small(&bed, 2e-5, 0.1);
    let l2 = shake_small(&bed, 1e-5, 0.1);
    assert!(l1.dissipated_j() > 0.0);
    assert!(l1.relative_closure_error() < 5e-3, "{:?}", l1);
    assert!(l2.relative_closure_error() < 5e-3, "{:?}", l2);
    assert!(
        l2.residual_j().abs() < 0.75 * l1.residual_j().abs(),
        "residual {} at dt, {} at dt/2",
        l1.residual_j(),
        l2.residual_j()
    );
}

/// Same seed, 1 and 2 threads: bit-identical ledgers (packing + shaking).
#[test]
fn seeded_runs_identical_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let bed = packing::pack(&small_spec(5)).unwrap();
            shake_small(&bed, 1e-5, 0.03)
        })
    };
    let a = run(1);
    let b = run(2);
    let c = run(2);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_eq!(format!("{b:?}"), format!("{c:?}"));
    assert_eq!(a.friction_j.to_bits(), b.friction_j.to_bits());
}

/// Settled bed meets its criterion; the checkpoint is reused the second time.
#[test]
fn packing_settles_and_checkpoint_is_reused() {
    let spec = small_spec(9);
    let dir = tempfile::tempdir().unwrap();
    let (bed, fresh) = packing::load_or_pack(&spec, dir.path()).unwrap();
    assert!(fresh);
    assert!(bed.unbalanced_ratio < spec.unbalanced_ratio);
    assert_eq!(bed.positions.len(), 24);
    // every centre inside the box, no deep overlap
    for p in &bed.positions {
        assert!(p.x > 0.0 && p.x < 0.05 && p.y > 0.0 && p.y < 0.05 && p.z > 0.0);
    }
    let (bed2, fresh2) = packing::load_or_pack(&spec, dir.path()).unwrap();
    assert!(!fresh2);
    assert_eq!(bed, bed2);
    let mut other = spec.clone();
    other.seed = 10;
    let (_, fresh3) = packing::load_or_pack(&other, dir.path()).unwrap();
    assert!(fresh3, "a changed parameter must regenerate the bed");
}

#[test]
fn too_large_time_step_is_refused() {
    let r = World::new(WorldSpec {
        positions: vec![Vector3::new(0.0, 0.0, 0.01)],
        radii: vec![R],
        masses: vec![M],
        walls: floor_only(),
        escape: vec![],
        pp: pp(0.2, 1.0),
        pw: pp(0.2, 1.0),
        options: ContactOptions::default(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        time_step_s: Some(1e-3),
    });
    let e = r.expect_err("must refuse");
    let msg = e.to_string();
    assert!(msg.contains("stable limit"), "{msg}");
    assert!(matches!(e, Error::Simulation { time_s, .. } if time_s == 0.0));
}

#[test]
fn nan_force_stops_the_run_naming_the_particle() {
    // two spheres at the same centre: the contact normal is undefined
    let mut w = world(
        vec![Vector3::new(0.0, 0.0, 0.1), Vector3::new(0.0, 0.0, 0.1)],
        vec![],
        pp(0.2, 1.0),
        pp(0.2, 1.0),
        9.81,
        NormalTension::Clamp,
        1e-5,
    );
    let e = w.run_prescribed(&AtRest, 10).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("non-finite force"), "{msg}");
    assert!(
        matches!(
            e,
            Error::Simulation {
                particle: Some(_),
                ..
            }
        ),
        "{msg}"
    );
    assert!(msg.contains("t = 0.0"), "{msg}");
}

#[test]
fn particle_leaving_the_box_stops_the_run() {
    let walls = box_walls([0.05, 0.05, 0.04], None);
    let esc = escape_planes(&walls, Some(0.08));
    let mut w = World::new(WorldSpec {
        positions: vec![
            Vector3::new(0.025, 0.025, 0.01),
            Vector3::new(0.01, 0.01, 0.01),
        ],
        radii: vec![R; 2],
        masses: vec![M; 2],
        walls,
        escape: esc,
        pp: pp(0.2, 1.0),
        pw: pp(0.2, 1.0),
        options: ContactOptions::default(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        time_step_s: Some(1e-5),
    })
    .unwrap();
    w.vel[1] = Vector3::new(0.0, 0.0, 5.0); // rises 1.27 m ballistically: leaves at z = 0.08
    let mut d = Prescribed(&AtRest);
    let mut err = None;
    for _ in 0..10_000 {
        if let Err(e) = w.step(&mut d) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the run must stop");
    let msg = e.to_string();
    assert!(msg.contains("particle 1 left the box"), "{msg}");
    match e {
        Error::Simulation {
            time_s, particle, ..
        } => {
            assert_eq!(particle, Some(1));
            // ballistic: 0.01 + 5t − 4.905t² = 0.08 → t = 0.014039 s
            assert!((time_s - 0.01404).abs() < 2e-4, "{time_s}");
        }
        _ => panic!("wrong error kind"),
    }
}
