//! DEM engine: contact laws against analytic solutions, the energy ledger, the stop-the-run
//! errors and determinism. Small beds and short runs only.

use grainrig::dem::engine::{Prescribed, StepMode, Wall, World, WorldSpec};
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

/// Restitution coefficient of a linear spring–dashpot whose dashpot may pull: the contact
/// ends at δ = 0 after half a damped period, e = exp(−πζ/√(1−ζ²)) (analytic; eq 6-21,
/// 6-22).
fn restitution_tensile(zeta: f64) -> f64 {
    (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
}

/// Restitution coefficient of the same contact when the total force is clamped at zero:
/// the contact ends when k δ + c δ̇ = 0, before δ = 0, giving
/// e = exp(−ζ/√(1−ζ²)·(π − arctan(2ζ√(1−ζ²)/(1 − 2ζ²)))) for ζ < 1/√2 (analytic,
/// Schwager & Pöschel 2007; checked against a scipy ODE solve with event detection:
/// ζ = 0.2 → 0.57174002758, ζ = 0.5 → 0.29843605919).
fn restitution_clamped(zeta: f64) -> f64 {
    let s = (1.0 - zeta * zeta).sqrt();
    (-zeta / s * (std::f64::consts::PI - (2.0 * zeta * s / (1.0 - 2.0 * zeta * zeta)).atan())).exp()
}

/// A sphere dropped on a damped floor without gravity: rebound speed and the ledger's
/// normal viscous loss ½mv₀²(1 − e²) against the analytic restitution coefficient, with
/// the dashpot allowed to pull and with the default clamp (m_eff = m for a wall, eq 6-23).
#[test]
fn wall_impact_restitution_matches_analytic() {
    let v0 = 0.2;
    let ke0 = 0.5 * M * v0 * v0;
    for (tension, zetas) in [
        (NormalTension::Allow, [0.0, 0.2, 0.5]),
        (NormalTension::Clamp, [0.1, 0.2, 0.5]),
    ] {
        for zeta in zetas {
            let mut w = world(
                vec![Vector3::new(0.0, 0.0, R + 1e-4)],
                floor_only(),
                pp(0.0, 0.0),
                pp(zeta, 0.0),
                0.0,
                tension,
                1e-7,
            );
            w.vel[0] = Vector3::new(0.0, 0.0, -v0);
            w.reset_ledger();
            w.run_prescribed(&AtRest, 40_000).unwrap();
            let e = w.vel[0].z / v0;
            let expect = match tension {
                NormalTension::Allow => restitution_tensile(zeta),
                NormalTension::Clamp => restitution_clamped(zeta),
            };
            // Time discretisation (Δt = 1e-7 s, ωΔt = 2.5e-4): measured |Δe| ≤ 1.5e-5.
            assert!(
                (e - expect).abs() < 5e-5,
                "{tension:?} ζ={zeta}: e={e}, analytic {expect}"
            );
            let loss = ke0 * (1.0 - expect * expect);
            println!(
                "{tension:?} ζ = {zeta}: e = {e:.8} (analytic {expect:.8}), loss {:.6e} J \
                 (analytic {loss:.6e} J), residual {:.2e} J",
                w.ledger.viscous_normal_j,
                w.ledger.residual_j()
            );
            assert!(
                (w.ledger.viscous_normal_j - loss).abs() < 1e-4 * ke0,
                "{tension:?} ζ={zeta}: ledger {} J, analytic {loss} J",
                w.ledger.viscous_normal_j
            );
            assert!(w.ledger.residual_j().abs() < 1e-6 * ke0);
        }
    }
}

/// Head-on collision of two spheres: the same formula with m_eff = m/2 (eq 6-23), and the
/// ledger's loss ½m_eff v_rel²(1 − e²).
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
    w.reset_ledger();
    w.run_prescribed(&AtRest, 40_000).unwrap();
    let e = (w.vel[1].x - w.vel[0].x) / 0.2;
    let expect = restitution_tensile(zeta);
    assert!((e - expect).abs() < 5e-5, "e={e}, analytic {expect}");
    let ke_rel = 0.5 * (M / 2.0) * 0.2 * 0.2;
    let loss = ke_rel * (1.0 - expect * expect);
    println!(
        "pair ζ = {zeta}: e = {e:.8} (analytic {expect:.8}), loss {:.6e} J (analytic {loss:.6e} J)",
        w.ledger.viscous_normal_j
    );
    assert!(
        (w.ledger.viscous_normal_j - loss).abs() < 1e-4 * ke_rel,
        "ledger {} J, analytic {loss} J",
        w.ledger.viscous_normal_j
    );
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
    let ke0 = 0.5 * M * v0 * v0;
    let fric = w.ledger.friction_j;
    println!(
        "v/v0 = {:.6} (5/7 = {:.6}), friction/KE0 = {:.6} (2/7 = {:.6}), residual/KE0 = {:.2e}",
        v / v0,
        5.0 / 7.0,
        fric / ke0,
        2.0 / 7.0,
        w.ledger.residual_j() / ke0
    );
    // Contact compliance and Δt shift the rigid-body values slightly: measured 6e-5 on
    // v/v0, 1.2e-4 on the friction share; residual 1.3e-13 of KE0 (no contact opens, and
    // springs and slip telescope exactly).
    assert!((v / v0 - 5.0 / 7.0).abs() < 5e-4, "v/v0 = {}", v / v0);
    assert!(
        (fric / ke0 - 2.0 / 7.0).abs() < 5e-4,
        "friction/KE0 = {}",
        fric / ke0
    );
    assert!(w.ledger.residual_j().abs() < 1e-10 * ke0, "{:?}", w.ledger);
}

fn small_spec(seed: u64) -> PackingSpec {
    let mut s = PackingSpec::thesis(24, seed);
    s.inner_size_m = [0.05, 0.05, 0.05];
    s.growth_steps = 1000;
    s
}

fn shake_small(bed: &packing::Bed, dt: f64, secs: f64) -> grainrig::dem::Ledger {
    shake_small_windows(bed, Some(dt), &[secs]).1[0]
}

/// Shake a small bed at 50 Hz, 1.6 g with time step `dt` (`None`: the default) and return
/// the step used and the ledger at each of the times `at_s`.
fn shake_small_windows(
    bed: &packing::Bed,
    dt: Option<f64>,
    at_s: &[f64],
) -> (f64, Vec<grainrig::dem::Ledger>) {
    let walls = box_walls(bed.spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.1));
    let mut w = bed.world(walls, esc, dt).unwrap();
    let dt = w.dt;
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
    use grainrig::dem::Motion;
    w.set_box(m.displacement(0.0), m.displacement(-dt));
    w.reset_ledger();
    let mut out = vec![];
    for t in at_s {
        let n = (t / dt).round() as u64 - w.steps;
        w.run_prescribed(&m, n).unwrap();
        out.push(w.ledger);
    }
    (dt, out)
}

/// At μ = 1 the ledger closes to 5e-4 of the dissipated energy and its residual shrinks
/// at least twofold when the time step is halved (consistency with the leapfrog; measured
/// closure 1.5e-4 at 2e-5 s and 4.0e-5 at 1e-5 s, residual ratio 0.25).
#[test]
fn ledger_closes_and_residual_shrinks_with_dt() {
    let bed = packing::pack(&small_spec(3)).unwrap();
    let l1 = shake_small(&bed, 2e-5, 0.1);
    let l2 = shake_small(&bed, 1e-5, 0.1);
    println!(
        "closure {:.3e} at 2e-5 s, {:.3e} at 1e-5 s; residual {:.3e} J, {:.3e} J",
        l1.relative_closure_error(),
        l2.relative_closure_error(),
        l1.residual_j(),
        l2.residual_j()
    );
    assert!(l1.dissipated_j() > 0.0);
    assert!(l1.relative_closure_error() < 5e-4, "{:?}", l1);
    assert!(l2.relative_closure_error() < 5e-4, "{:?}", l2);
    assert!(
        l2.residual_j().abs() < 0.5 * l1.residual_j().abs(),
        "residual {} at dt, {} at dt/2",
        l1.residual_j(),
        l2.residual_j()
    );
}

/// A sphere resting on a floor shaken at 200 Hz, below lift-off and slip: the contact is a
/// base-excited oscillator, so over whole cycles in steady state each dashpot dissipates
/// π c ω |x̂|² per cycle with x̂ = m ω² X/(k − m ω² + i c ω) the contact's relative
/// displacement amplitude (analytic). Normal (vertical shake): mass m, k_n, c_n. Tangential
/// (horizontal shake): the contact point of a sphere that may roll moves with the mass
/// m_t = 1/(1/m + r_p²/I) (I = ⅖mR², lever arm r_p = R − δ/2), k_s, c_s — the 3.5 k_s/m mode.
/// Damping coefficients from eq 6-22 with m_eff = m for a wall (eq 6-23).
#[test]
fn shaken_floor_dashpot_work_matches_base_excited_oscillator() {
    let g = 9.81;
    let (kn, ks, zeta_n, zeta_s) = (13000.0, 9226.0, 0.2, 0.168);
    let wall = PairParams {
        normal_stiffness_n_per_m: kn,
        shear_stiffness_n_per_m: ks,
        normal_damping_ratio: zeta_n,
        shear_damping_ratio: zeta_s,
        friction_coefficient: 1.0,
    };
    let f_hz = 200.0;
    let om = 2.0 * std::f64::consts::PI * f_hz;
    let dt = 1e-6;
    let per_cycle = (1.0 / (f_hz * dt)).round() as u64;
    let delta0 = M * g / kn;
    // Amplitude of the relative displacement of an oscillator (mass m, k, c) whose base
    // moves X cos ωt: |m ω² X / (k − m ω² + i c ω)|.
    let response = |m: f64, k: f64, c: f64, x: f64| {
        m * om * om * x / ((k - m * om * om).powi(2) + (c * om).powi(2)).sqrt()
    };
    for (dir, gamma) in [(Vector3::z(), 0.5), (Vector3::x(), 1.0)] {
        let mut w = world(
            vec![Vector3::new(0.0, 0.0, R - delta0)],
            floor_only(),
            pp(0.0, 0.0),
            wall,
            g,
            NormalTension::Clamp,
            dt,
        );
        let motion = Sinusoid::from_acceleration(gamma * g, f_hz, dir);
        use grainrig::dem::Motion;
        w.set_box(motion.displacement(0.0), motion.displacement(-dt));
        w.reset_ledger();
        // Transient: decays as e^{−ζω₀t} with ζω₀ ≥ 500 1/s; 10 cycles = 50 ms.
        w.run_prescribed(&motion, 10 * per_cycle).unwrap();
        let l0 = w.ledger;
        let cycles = 10;
        w.run_prescribed(&motion, cycles * per_cycle).unwrap();
        let l1 = w.ledger;
        assert_eq!(w.stats.pw_contacts, 1, "the sphere must stay on the floor");
        assert_eq!(l1.friction_j, 0.0, "no slip below the Coulomb limit");
        let x = motion.amplitude_m;
        let (measured, expect, other) = if dir.z > 0.0 {
            let cn = 2.0 * zeta_n * (kn * M).sqrt();
            let h = response(M, kn, cn, x);
            (
                l1.viscous_normal_j - l0.viscous_normal_j,
                std::f64::consts::PI * cn * om * h * h * cycles as f64,
                l1.viscous_shear_j,
            )
        } else {
            let cs = 2.0 * zeta_s * (ks * M).sqrt();
            let rp = R - 0.5 * delta0;
            let m_t = 1.0 / (1.0 / M + rp * rp / (0.4 * M * R * R));
            let h = response(m_t, ks, cs, x);
            (
                l1.viscous_shear_j - l0.viscous_shear_j,
                std::f64::consts::PI * cs * om * h * h * cycles as f64,
                l1.viscous_normal_j - l0.viscous_normal_j,
            )
        };
        println!(
            "{dir:?}: dashpot work over {cycles} cycles {measured:.6e} J, analytic {expect:.6e} J"
        );
        // The dashpot acts on the velocity half a step late (explicit leapfrog): an O(cΔt/m)
        // error, measured 3.2e-4 (normal) and 2.7e-4 (tangential) at Δt = 1e-6 s.
        assert!(
            (measured - expect).abs() < 1e-3 * expect,
            "shake {dir:?}: ledger {measured:e} J, analytic {expect:e} J"
        );
        // The other dashpot is idle (exactly for the vertical shake; second order in the
        // horizontal one).
        assert!(other.abs() < 1e-3 * expect, "{other:e} J");
        // Over whole cycles the walls supply what the dashpots take.
        let wall_work = l1.wall_work_j - l0.wall_work_j;
        let diss = l1.dissipated_j() - l0.dissipated_j();
        assert!(
            (wall_work - diss).abs() < 1e-3 * diss,
            "{wall_work:e} vs {diss:e}"
        );
    }
}

/// At μ = 100 contacts almost never slide, so the shear springs still hold their energy
/// when contacts open: the ledger books it as the slip of the spring sliding back at zero
/// normal force. The closure error (|residual| / dissipated) stays below 1e-3 and shrinks
/// at least twofold per halving of the step. Measured 3.3e-5, 8.7e-6, 8.2e-7 at 1e-5,
/// 5e-6, 2.5e-6 s; before the booking 2.6e-2, 1.8e-2, 1.6e-2 on this bed.
#[test]
fn ledger_closes_at_mu_100() {
    let mut bed = packing::pack(&small_spec(3)).unwrap();
    bed.spec.pp.friction_coefficient = 100.0;
    bed.spec.pw.friction_coefficient = 100.0;
    let mut closure = vec![];
    for dt in [1e-5, 5e-6, 2.5e-6] {
        let l = shake_small(&bed, dt, 0.2);
        println!(
            "μ = 100, dt = {dt:e} s: closure {:.3e} (residual {:.3e} J of {:.3e} J dissipated; \
             friction {:.3e} J)",
            l.relative_closure_error(),
            l.residual_j(),
            l.dissipated_j(),
            l.friction_j
        );
        closure.push(l.relative_closure_error());
    }
    assert!(closure.iter().all(|c| *c < 1e-3), "{closure:?}");
    assert!(
        closure[1] < 0.5 * closure[0] && closure[2] < 0.5 * closure[1],
        "{closure:?}"
    );
}

/// Settled bed meets its criterion; the checkpoint is reused the second time.
#[test]
fn packing_settles_and_checkpoint_is_reused() {
    let spec = small_spec(9);
    let dir = tempfile::tempdir().unwrap();
    let (bed, fresh) = packing::load_or_pack(&spec, dir.path()).unwrap();
    assert!(fresh);
    // the bed ends at rest by the protocol's own criterion (kinetic energy below 1e-6·N·m·g·d
    // after the taps, relaxed without local damping); the force-ratio criterion of section
    // 6.3 applies to the settle before the taps (the undamped rest leaves it near 1e-3)
    let c = &bed.compaction;
    assert!(c.at_rest && c.final_kinetic_j < c.kinetic_limit_j, "{c:?}");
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

fn one_sphere(pos: Vector3<f64>, walls: Vec<Wall>, dt: f64) -> grainrig::Result<World> {
    World::new(WorldSpec {
        positions: vec![pos],
        radii: vec![R],
        masses: vec![M],
        walls,
        escape: vec![],
        pp: PairParams::table_7_1_particle_particle(),
        pw: PairParams::table_7_1_particle_wall(),
        options: ContactOptions::default(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        time_step_s: Some(dt),
    })
}

/// The time-step limit of eq 6-17 as PFC applies it, against hand values for one sphere
/// (Table 7.1 wall, k_n = 13000, k_s = 9226 N/m, m = 2.11 g): alone, the stiffest single
/// contact's tangential mode √(m/(3.5 k_s)) = 2.556e-4 s sets t_crit (below √(m/k_n) =
/// 4.03e-4 s); in a corner its three wall contacts sum, √(m/(3.5·3k_s)) = 1.476e-4 s. The
/// world refuses steps above 0.8 t_crit (section 6.2.2), naming the mode, the particle and
/// the phase.
#[test]
fn time_step_limit_sums_a_bodys_contacts() {
    let ks = 9226.0;
    let t1 = (M / (3.5 * ks)).sqrt();
    assert!((t1 - 2.556e-4).abs() < 1e-7);
    let free = Vector3::new(0.05, 0.05, 0.05);
    let w = one_sphere(free, floor_only(), 1e-5).unwrap();
    let l = w.limit.unwrap();
    assert!((l.critical_s - t1).abs() < 1e-12 * t1, "{l:?}");
    assert_eq!(l.mode, StepMode::Tangential);
    assert!(one_sphere(free, floor_only(), 0.79 * t1).is_ok());
    let e = one_sphere(free, floor_only(), 0.81 * t1).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("stable limit") && msg.contains("tangential (rolling) mode"));
    assert!(msg.contains("during shaking"), "{msg}");
    assert!(matches!(e, Error::Simulation { time_s, .. } if time_s == 0.0));
    // In the corner of a box: floor and two side walls touch.
    let walls = box_walls([0.05, 0.05, 0.05], None);
    let corner = Vector3::new(R - 1e-6, R - 1e-6, R - 1e-6);
    let t3 = (M / (3.5 * 3.0 * ks)).sqrt();
    let w = one_sphere(corner, walls.clone(), 1e-5).unwrap();
    let l = w.limit.unwrap();
    assert!((l.critical_s - t3).abs() < 1e-12 * t3, "{l:?}");
    assert_eq!(
        (l.particle, l.wall_contacts, l.pair_contacts),
        (Some(0), 3, 0)
    );
    let msg = one_sphere(corner, walls, 0.81 * t3)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("particle 0 with 0 particle and 3 wall contacts"),
        "{msg}"
    );
}

/// Largest |root| of the staggered integrator's recurrence for a damped linear oscillator
/// (ω = 1, step h, damping ratio ζ, dashpot on the half-step velocity):
/// x₊ = (2 − h² − 2ζh)x − (1 − 2ζh)x₋, solved here with the quadratic formula: an
/// independent statement of the integrator, not the engine's formula.
fn recurrence_growth(h: f64, zeta: f64) -> f64 {
    let (a, b) = (2.0 - h * h - 2.0 * zeta * h, 1.0 - 2.0 * zeta * h);
    // λ² − aλ + b = 0
    let disc = a * a - 4.0 * b;
    if disc >= 0.0 {
        let s = disc.sqrt();
        ((a + s) / 2.0).abs().max(((a - s) / 2.0).abs())
    } else {
        b.abs().sqrt()
    }
}

/// The damped time-step limit: the integrator's stable step for ζ (where the largest root
/// of [`recurrence_growth`] reaches 1, found by bisection) is (2/ω)·(√(1+ζ²) − ζ), the
/// factor `damping_step_factor` takes off eq 6-17's 1/ω beyond ζ = 0.75. At ζ = 3 (a
/// frictionless sphere on the floor, k_n = 6500 N/m, m = 2.11 g) the world takes
/// t_crit = 0.3246/ω and refuses 0.81 t_crit naming ζ; at its largest accepted step a
/// sphere thrown at the floor comes to rest with the ledger closed, while the step eq
/// 6-17 alone allowed (0.8/ω, 2.5× the damped limit) grows without bound.
#[test]
fn time_step_limit_accounts_for_damping() {
    use grainrig::dem::engine::damping_step_factor;
    for zeta in [0.0, 0.2, 0.5, 0.75, 1.0, 2.0, 3.0] {
        let (mut lo, mut hi) = (0.0, 3.0);
        for _ in 0..80 {
            let h = 0.5 * (lo + hi);
            if recurrence_growth(h, zeta) <= 1.0 + 1e-12 {
                lo = h;
            } else {
                hi = h;
            }
        }
        let expect = lo.min(1.0);
        let f = damping_step_factor(zeta);
        assert!(
            (f - expect).abs() < 1e-6,
            "ζ = {zeta}: factor {f}, recurrence {expect}"
        );
    }
    let zeta = 3.0;
    let omega = (6500.0 / M).sqrt();
    let t_crit = damping_step_factor(zeta) / omega;
    assert!((t_crit * omega - 0.3246).abs() < 1e-4);
    let rest = Vector3::new(0.0, 0.0, R - M * 9.81 / 6500.0);
    let build = |dt: f64| {
        World::new(WorldSpec {
            positions: vec![rest],
            radii: vec![R],
            masses: vec![M],
            walls: floor_only(),
            escape: vec![],
            pp: pp(zeta, 0.0),
            pw: pp(zeta, 0.0),
            options: ContactOptions::default(),
            gravity: Vector3::new(0.0, 0.0, -9.81),
            time_step_s: Some(dt),
        })
    };
    let l = build(1e-6).unwrap().limit.unwrap();
    assert!((l.critical_s - t_crit).abs() < 1e-9 * t_crit, "{l:?}");
    assert!((l.damping_ratio - zeta).abs() < 1e-9, "{l:?}");
    let msg = build(0.81 * t_crit).unwrap_err().to_string();
    assert!(
        msg.contains("ζ = 3.000") && msg.contains("stable limit"),
        "{msg}"
    );
    // Largest accepted step: thrown at the floor, the sphere settles; energy is booked.
    let mut w = build(0.8 * t_crit * (1.0 - 1e-9)).unwrap();
    w.vel[0] = Vector3::new(0.0, 0.0, -0.05);
    w.reset_ledger();
    w.run_prescribed(&AtRest, 2_000).unwrap();
    let ke0 = 0.5 * M * 0.05 * 0.05;
    assert!(w.vel[0].norm() < 1e-6, "not at rest: {:?}", w.vel[0]);
    // At 80 % of a ζ = 3 dashpot's stable step the ledger's staggered dashpot work is
    // coarse: measured closure 2.9 % of the energy thrown in (at the default 0.25 t_crit it
    // is the stability matrix's ζ = 3 row); bounded, not exact.
    assert!(w.ledger.residual_j().abs() < 0.05 * ke0, "{:?}", w.ledger);
    // The undamped eq 6-17 step at ζ = 3: forced past the guard after the first step
    // (the guard re-checks every 100 steps), the contact's motion grows until the guard
    // or the contact's opening stops it.
    let mut w = build(0.8 * t_crit).unwrap();
    w.vel[0] = Vector3::new(0.0, 0.0, -0.05);
    w.run_prescribed(&AtRest, 1).unwrap();
    w.dt = 0.8 / omega;
    let mut peak: f64 = 0.0;
    for _ in 0..60 {
        if w.run_prescribed(&AtRest, 1).is_err() {
            break;
        }
        peak = peak.max(w.vel[0].norm());
    }
    // A damped contact can only lose speed; measured peak 0.45 m/s, 9× the throw.
    assert!(
        peak > 5.0 * 0.05,
        "the unstable step should blow up: peak |v| = {peak} m/s"
    );
}

/// A step that was stable when the world was built but is not once the sphere has fallen
/// into a corner (gravity along the box diagonal): the run stops at a re-check of eq 6-17,
/// naming the particle and the time (contacts change during a run; PFC re-evaluates eq
/// 6-17 every step, the world at every neighbour-list rebuild and every 100 steps).
#[test]
fn time_step_limit_is_rechecked_as_contacts_form() {
    let walls = box_walls([0.05, 0.05, 0.05], None);
    let dt = 1.3e-4; // below 0.8·2.556e-4 s (one contact), above 0.8·1.476e-4 s (three)
    let g = 9.81 / 3f64.sqrt();
    let mut w = World::new(WorldSpec {
        positions: vec![Vector3::new(0.02, 0.02, 0.02)],
        radii: vec![R],
        masses: vec![M],
        walls,
        escape: vec![],
        pp: PairParams::table_7_1_particle_particle(),
        pw: PairParams::table_7_1_particle_wall(),
        options: ContactOptions::default(),
        gravity: Vector3::new(-g, -g, -g),
        time_step_s: Some(dt),
    })
    .unwrap();
    let e = w.run_prescribed(&AtRest, 3000).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("stable limit") && msg.contains("3 wall contacts"),
        "{msg}"
    );
    match e {
        Error::Simulation {
            time_s, particle, ..
        } => {
            assert_eq!(particle, Some(0));
            // It reaches the corner after √(2·0.0216 m/9.81 m/s²) = 0.066 s.
            assert!(time_s > 0.066, "{time_s}");
        }
        _ => panic!("wrong error kind"),
    }
}

/// Packing names its phase when its step is refused (the packing starts without contacts,
/// so its limit is the single-contact one, 0.8 · 2.556e-4 s).
#[test]
fn packing_step_refusal_names_the_phase() {
    let mut spec = small_spec(3);
    spec.time_step_s = 3e-4;
    let msg = packing::pack(&spec).unwrap_err().to_string();
    assert!(msg.contains("during packing"), "{msg}");
}

/// dt = 3e-4 s is refused for the Table 7.1 bed of the shipped checkpoint (200 spheres,
/// k_n 6500/13000, k_s 4613/9226 N/m, m = 2.11 g): its limit, computed here independently
/// from the bed's geometry as the tangential mode of the most-connected sphere,
/// min √(m/(3.5 Σk_s)), is about 1.2e-4 s (PFC's single-contact estimate 3.02e-4 s
/// admitted 3e-4 s).
#[test]
fn table_7_1_bed_refuses_3e_minus_4() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rigs/beds");
    // the open-box Table 7.1 one (the shaker-lid scene ships its own 200-sphere bed, the
    // mixed and small-stiff scenes theirs)
    let bed: packing::Bed = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("bed-200-"))
        })
        .map(|p| {
            serde_json::from_str::<packing::Bed>(&std::fs::read_to_string(&p).unwrap()).unwrap()
        })
        .find(|b| {
            b.spec.lid_height_m.is_none()
                && b.spec.second.is_none()
                && b.spec.radius_m == 0.5 * 0.0151
                && b.spec.pp == PairParams::table_7_1_particle_particle()
        })
        .expect("the shipped 200-sphere open-box bed");
    assert_eq!(bed.spec.pp, PairParams::table_7_1_particle_particle());
    assert_eq!(bed.spec.pw, PairParams::table_7_1_particle_wall());
    let walls = box_walls(bed.spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.08));
    // Independent: per sphere Σk_s over its touching neighbours and walls.
    let (r, m) = (bed.spec.radius_m, bed.spec.mass_kg);
    let p = &bed.positions;
    let mut expect = f64::INFINITY;
    for i in 0..p.len() {
        let mut ks = 0.0;
        for j in 0..p.len() {
            if j != i && (p[j] - p[i]).norm() < 2.0 * r {
                ks += 4613.0;
            }
        }
        for w in &walls {
            if w.normal.dot(&p[i]) - w.offset < r {
                ks += 9226.0;
            }
        }
        if ks > 0.0 {
            expect = expect.min((m / (3.5 * ks)).sqrt());
        }
    }
    let world = bed.world(walls.clone(), esc.clone(), Some(1e-5)).unwrap();
    let l = world.limit.unwrap();
    println!("Table 7.1 bed: {l:?}; independent {expect:e} s");
    assert!(
        (l.critical_s - expect).abs() < 1e-9 * expect,
        "{l:?} vs {expect}"
    );
    assert!(l.critical_s < 1.3e-4 && l.critical_s > 1.0e-4);
    let e = bed.world(walls, esc, Some(3e-4)).unwrap_err();
    assert!(e.to_string().contains("stable limit"), "{e}");
}

/// Energy dissipated by an oblique impact (0.1 m/s normal, 0.05 m/s tangential; Table 7.1
/// contacts, μ = 1, no gravity) of a sphere on the floor or of two spheres head-on, with
/// the contact starting at `phase` ∈ [0, 1) of a step; the time step and the world's
/// default step.
fn oblique_impact_loss(pair: bool, dt: Option<f64>, phase: f64) -> (f64, f64) {
    let (vn, vt) = (0.1, 0.05);
    // Place the contact `phase` steps after t = 0, with the step the world will take.
    let probe = impact_world(pair, vec![], dt, Vector3::zeros());
    let gap = |dt: f64| (1.0 + phase) * vn * dt;
    let dt = probe.dt;
    let (pos, v) = if pair {
        (
            vec![
                Vector3::new(0.0, 0.0, 0.1),
                Vector3::new(2.0 * R + 2.0 * gap(dt), 0.0, 0.1),
            ],
            vec![Vector3::new(vn, vt, 0.0), Vector3::new(-vn, -vt, 0.0)],
        )
    } else {
        (
            vec![Vector3::new(0.0, 0.0, R + gap(dt))],
            vec![Vector3::new(vt, 0.0, -vn)],
        )
    };
    let mut w = impact_world(pair, pos, Some(dt), Vector3::zeros());
    w.vel = v;
    w.reset_ledger();
    w.run_prescribed(&AtRest, (4e-3 / dt).ceil() as u64)
        .unwrap();
    (dt, w.ledger.dissipated_j())
}

fn impact_world(pair: bool, pos: Vec<Vector3<f64>>, dt: Option<f64>, g: Vector3<f64>) -> World {
    let pos = if pos.is_empty() {
        if pair {
            vec![Vector3::new(0.0, 0.0, 0.1), Vector3::new(0.1, 0.0, 0.1)]
        } else {
            vec![Vector3::new(0.0, 0.0, 0.1)]
        }
    } else {
        pos
    };
    let n = pos.len();
    World::new(WorldSpec {
        positions: pos,
        radii: vec![R; n],
        masses: vec![M; n],
        walls: if pair { vec![] } else { floor_only() },
        escape: vec![],
        pp: PairParams::table_7_1_particle_particle(),
        pw: PairParams::table_7_1_particle_wall(),
        options: ContactOptions::default(),
        gravity: g,
        time_step_s: dt,
    })
    .unwrap()
}

/// The default step (DEFAULT_STEP_FACTOR × t_crit) keeps the energy an impact dissipates
/// within 1 % of the fine-step value (1e-7 s), averaged over where in a step the contact
/// starts (in a bed contacts start at random phases; one phase alone deviates by up to
/// ±3 %). Measured: −0.02 % (wall, default 6.4e-5 s) and −0.36 % (pair, 9.0e-5 s).
/// The bed-level check is `default_step_power_on_the_table_7_1_bed` (ignored: a minute
/// in release).
#[test]
fn default_step_keeps_impact_dissipation_within_1_percent() {
    let phases: Vec<f64> = (0..16).map(|k| k as f64 / 16.0).collect();
    for pair in [false, true] {
        let mean = |dt: Option<f64>| {
            let v: Vec<(f64, f64)> = phases
                .iter()
                .map(|&p| oblique_impact_loss(pair, dt, p))
                .collect();
            (v[0].0, v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64)
        };
        let (dt, d) = mean(None);
        let (_, fine) = mean(Some(1e-7));
        println!(
            "pair {pair}: default step {dt:.3e} s dissipates {:+.4} % of the 1e-7 s value",
            100.0 * (d / fine - 1.0)
        );
        assert!((d / fine - 1.0).abs() < 0.01);
    }
}

/// The default step on the bed it was chosen for: 200 Table 7.1 spheres, 50 Hz, 1.6 g,
/// dissipated power over 0.1–0.6 s at the default step against 5e-6 s, 8 seeds; the paired
/// ratio's mean within 1 % (or twice its standard error, the bed being chaotic). Measured:
/// −0.25 % ± 0.58 % (default 3.0–3.4e-5 s; per seed ±1.6 %); through the container rig
/// (`grainrig run`, power_w, dt = 3e-5 s) +0.03 % ± 0.55 %.
/// Run: `cargo test --release --test dem_engine -- --ignored default_step_power`.
#[test]
#[ignore]
fn default_step_power_on_the_table_7_1_bed() {
    let dir = tempfile::tempdir().unwrap();
    let mut ratios = vec![];
    for seed in 1..=8 {
        let spec = PackingSpec::thesis(200, seed);
        let (bed, _) = packing::load_or_pack(&spec, dir.path()).unwrap();
        let power = |dt: Option<f64>| {
            let walls = box_walls(spec.inner_size_m, None);
            let esc = escape_planes(&walls, Some(0.08));
            let mut w = bed.world(walls, esc, dt).unwrap();
            let dt = w.dt;
            let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
            use grainrig::dem::Motion;
            w.set_box(m.displacement(0.0), m.displacement(-dt));
            w.reset_ledger();
            w.run_prescribed(&m, (0.1 / dt).round() as u64).unwrap();
            let e0 = w.ledger.dissipated_j();
            w.run_prescribed(&m, (0.5 / dt).round() as u64).unwrap();
            (dt, (w.ledger.dissipated_j() - e0) / 0.5)
        };
        let (dt, p) = power(None);
        let (_, fine) = power(Some(5e-6));
        println!("seed {seed}: default {dt:.3e} s: {p:.5} W; 5e-6 s: {fine:.5} W");
        ratios.push(p / fine);
    }
    let n = ratios.len() as f64;
    let mean = ratios.iter().sum::<f64>() / n;
    let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let se = sd / n.sqrt();
    println!("default/fine: mean {mean:.4}, sd {sd:.4}, se {se:.4}");
    assert!((mean - 1.0).abs() < 0.01_f64.max(2.0 * se), "{ratios:?}");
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
