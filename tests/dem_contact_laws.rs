//! The DEM under the contact laws beyond the thesis's linear springs: Hertz–Mindlin and the
//! Prony-series viscoelastic Hertz contact ([`grainrig::contact::hertz_mindlin`],
//! [`grainrig::contact::viscoelastic::PronyNormal`]), against analytic impacts, against the
//! drop-test rig's own integration of the same series, and the energy ledger on a shaken
//! bed. Small beds and short runs only.

mod common;

use grainrig::contact::{Composite, Grain, PronyHertzLaw, PronyNormal, TensionMode};
use grainrig::dem::engine::{Setup, Wall, World};
use grainrig::dem::motion::{AtRest, Sinusoid};
use grainrig::dem::packing::{self, box_walls, escape_planes, PackingSpec};
use grainrig::dem::params::ShearRotation;
use grainrig::material::prony::PronySeries;
use grainrig::rig::drop::Drop;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

const R: f64 = 0.00755;
const M: f64 = 0.00211;

/// The Table 3.1 series at 20 °C with the E_0 the bundled drop scenes use.
fn table_3_1() -> PronySeries {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/material/prony_table_3_1_20c.csv");
    let terms = grainrig::material::import::read_relative_terms(&path).unwrap();
    PronySeries::new(3.3025169664537544e9, terms).unwrap()
}

fn grain(e: f64, zeta: f64) -> Grain {
    Grain {
        youngs_modulus_pa: e,
        poisson_ratio: 0.4,
        normal_damping_ratio: zeta,
        shear_damping_ratio: zeta,
    }
}

/// The Prony–Hertz law of the shaken-bed tests: the Table 3.1 series (ν = 0.4) in the normal
/// direction, `g`'s Mindlin shear with μ = 1; `wall` for the sphere–wall contact.
fn prony_law(series: &PronySeries, g: &Grain, wall: bool) -> PronyHertzLaw {
    PronyHertzLaw {
        normal: PronyNormal::new(series, 0.4, wall).unwrap(),
        tangential: g.mindlin(wall, 1.0),
    }
}

fn one_sphere_on_floor<L: grainrig::contact::ContactLaw>(law_wall: L, dt: f64, g: f64) -> World<L> {
    World::build(Setup {
        positions: vec![V3::new(0.0, 0.0, R + 1e-5)],
        radii: vec![R],
        masses: vec![M],
        walls: vec![Wall {
            normal: V3::z(),
            offset: 0.0,
        }],
        escape: vec![],
        pp: law_wall,
        pw: law_wall,
        shear_rotation: ShearRotation::Rotate,
        gravity: V3::new(0.0, 0.0, -g),
        time_step_s: Some(dt),
        phase: "shaking",
    })
    .unwrap()
}

/// An elastic Hertz sphere–wall impact without gravity: rebound speed equal to the impact
/// speed, peak overlap δ_max = (15 m v²/(16 E*√R))^{2/5} and contact duration
/// t_c = 2.9432 δ_max/v (analytic, Johnson, Contact Mechanics, eq 11.23–11.24), with the
/// energy ledger closed.
#[test]
fn elastic_hertz_impact_matches_analytic() {
    let g = grain(4.0e6, 0.0);
    let law = g.hertz_mindlin(true, 0.0, TensionMode::Clamp);
    let v0 = 0.3;
    let dt = 2e-7;
    let mut w = one_sphere_on_floor(law, dt, 0.0);
    w.vel[0] = V3::new(0.0, 0.0, -v0);
    w.reset_ledger();
    let (mut touching_steps, mut max_overlap) = (0u64, 0.0f64);
    for _ in 0..60_000 {
        w.step(&mut grainrig::dem::engine::Prescribed(&AtRest))
            .unwrap();
        let d = R - w.pos[0].z;
        if d > 0.0 {
            touching_steps += 1;
            max_overlap = max_overlap.max(d);
        }
    }
    let e_star = 4.0e6 / (1.0 - 0.16);
    let d_max = (15.0 * M * v0 * v0 / (16.0 * e_star * R.sqrt())).powf(0.4);
    let t_c = 2.9432 * d_max / v0;
    let t_sim = touching_steps as f64 * dt;
    println!(
        "Hertz impact: e = {:.6}, δ_max {max_overlap:.5e} m (analytic {d_max:.5e}), \
         t_c {t_sim:.5e} s (analytic {t_c:.5e}), closure residual {:.2e} J",
        w.vel[0].z / v0,
        w.ledger.residual_j()
    );
    assert!(
        (w.vel[0].z / v0 - 1.0).abs() < 1e-4,
        "e = {}",
        w.vel[0].z / v0
    );
    assert!((max_overlap / d_max - 1.0).abs() < 1e-3);
    assert!((t_sim / t_c - 1.0).abs() < 2e-3, "{t_sim} vs {t_c}");
    assert!(w.ledger.residual_j().abs() < 1e-6 * 0.5 * M * v0 * v0);
}

/// The Prony contact in the DEM and in the drop-test rig integrate the same series with
/// two different drivers (the engine's leapfrog over a wall contact; the rig's own
/// leapfrog of one sphere, [`Drop::simulate`]): at 2.036 m/s on the Table 3.1 series
/// (Table 5.2 row 2, no gravity in both) their rebound speeds agree, and the DEM's ledger
/// books the lost kinetic energy as normal viscous work.
#[test]
fn prony_contact_in_the_dem_rebounds_as_the_drop_rig() {
    let series = table_3_1();
    let v0 = 2.036;
    let dt = 1e-7;
    let rig = Drop {
        radius_m: R,
        mass_kg: M,
        poisson_ratio: 0.4,
        series: series.clone(),
        impact_velocity_m_s: v0,
        gravity_m_s2: 0.0,
        observe_before_s: 1e-5,
        observe_after_s: 1e-4,
    }
    .simulate(dt)
    .unwrap();
    let law: PronyHertzLaw = Composite {
        normal: PronyNormal::new(&series, 0.4, true).unwrap(),
        tangential: grain(4.0e6, 0.0).mindlin(true, 0.0),
    };
    let mut w = one_sphere_on_floor(law, dt, 0.0);
    // Start at first touch, as the rig's impact speed is defined.
    w.pos[0].z = R;
    w.vel[0] = V3::new(0.0, 0.0, -v0);
    w.reset_ledger();
    w.run_prescribed(&AtRest, 40_000).unwrap();
    let v1 = w.vel[0].z;
    let ke = |v: f64| 0.5 * M * v * v;
    let lost = ke(v0) - ke(v1);
    println!(
        "Prony drop at {v0} m/s: DEM rebound {v1:.6} m/s, rig {:.6} m/s; DEM normal viscous \
         {:.6e} J vs lost KE {lost:.6e} J; residual {:.2e} J",
        rig.rebound_velocity_m_s,
        w.ledger.viscous_normal_j,
        w.ledger.residual_j()
    );
    assert!(v1 > 0.0 && w.pos[0].z > R, "the sphere left the wall");
    assert!(
        (v1 / rig.rebound_velocity_m_s - 1.0).abs() < 2e-3,
        "DEM {v1} vs rig {}",
        rig.rebound_velocity_m_s
    );
    assert!((w.ledger.viscous_normal_j / lost - 1.0).abs() < 1e-3);
    assert!(w.ledger.residual_j().abs() < 1e-4 * lost);
}

fn small_bed() -> packing::Bed {
    let mut s = PackingSpec::thesis(24, 5);
    s.inner_size_m = [0.05, 0.05, 0.05];
    s.growth_steps = 1000;
    packing::pack(&s).unwrap()
}

/// Shake a small bed under `pp`, `pw` at 50 Hz, 1.6 g for `secs` on `threads` threads and
/// return the world; `wide` chooses the engine's instruction-set copy (x86-64-v3 where the
/// CPU has it, else the portable one; [`grainrig::dem::isa`]).
fn shake<L: grainrig::contact::ContactLaw>(
    bed: &packing::Bed,
    pp: L,
    pw: L,
    dt: f64,
    secs: f64,
    threads: usize,
    wide: bool,
) -> World<L> {
    let walls = box_walls(bed.spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.1));
    let mut w = bed.world_with(pp, pw, walls, esc, Some(dt)).unwrap();
    w.threads = threads;
    w.set_wide_code(wide);
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, V3::z());
    use grainrig::dem::Motion;
    w.set_box(m.displacement(0.0), m.displacement(-dt));
    w.reset_ledger();
    w.run_prescribed(&m, (secs / dt).round() as u64).unwrap();
    w
}

/// On a shaken bed (24 spheres, 0.2 s at 50 Hz and 1.6 g, μ = 1) both laws keep the
/// ledger closed below 1e-3 of the dissipated energy, and the closure shrinks when the
/// step is halved (the staggered energies are consistent with the leapfrog).
#[test]
fn ledger_closes_under_hertz_mindlin_and_prony_hertz() {
    let bed = small_bed();
    let g = grain(4.0e6, 0.18);
    let series = table_3_1();
    let prony = |wall: bool| prony_law(&series, &g, wall);
    for name in ["hertz_mindlin", "prony_hertz"] {
        let mut closure = vec![];
        for dt in [1e-5, 5e-6] {
            let l = match name {
                "hertz_mindlin" => {
                    shake(
                        &bed,
                        g.hertz_mindlin(false, 1.0, TensionMode::Clamp),
                        g.hertz_mindlin(true, 1.0, TensionMode::Clamp),
                        dt,
                        0.2,
                        1,
                        true,
                    )
                    .ledger
                }
                _ => shake(&bed, prony(false), prony(true), dt, 0.2, 1, true).ledger,
            };
            println!(
                "{name}, dt = {dt:e} s: closure {:.3e} (dissipated {:.4e} J, friction {:.4e} J)",
                l.relative_closure_error(),
                l.dissipated_j(),
                l.friction_j
            );
            assert!(l.dissipated_j() > 0.0 && l.viscous_normal_j > 0.0);
            closure.push(l.relative_closure_error());
        }
        assert!(closure.iter().all(|c| *c < 1e-3), "{name}: {closure:?}");
        assert!(closure[1] < closure[0], "{name}: {closure:?}");
    }
}

fn scene_with(law: &str, material: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let base = std::fs::read_to_string(root.join("rigs/container-vertical-50hz.toml")).unwrap();
    let base = base.replace("bed_dir = \"beds\"", "bed_dir = \"rigs/beds\"");
    format!("{base}\n[contact_law]\nkind = \"{law}\"\n{material}")
}

/// A law that needs a material, or a Prony series, names the key and the line.
#[test]
fn contact_law_inputs_are_checked() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("scene.toml");
    let run = |text: &str| {
        let doc = grainrig::scene::SceneDoc::from_text(&path, text).unwrap();
        grainrig::scene::run(&doc, &grainrig::scene::RunOptions::default())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = run(&scene_with("hertz_mindlin", ""));
    assert!(
        e.contains("contact_law.material") && e.contains("needs"),
        "{e}"
    );
    let e = run(&scene_with(
        "prony_hertz",
        "[contact_law.material]\nmodel = \"constant\"\nstorage_modulus_pa = 4e6\nloss_factor = 0.3\n",
    ));
    assert!(
        e.contains("contact_law.material.model") && e.contains("Prony"),
        "{e}"
    );
    let e = run(&scene_with("hertz_mindlin", "poisson_ratio = 0.7\n"));
    assert!(
        e.contains("contact_law.poisson_ratio") && e.contains("line"),
        "{e}"
    );
    let e = run(&scene_with("hertzian", ""));
    assert!(e.contains("contact_law") && e.contains("kind"), "{e}");
}

/// A one-arm series E(t) = E_∞ + E_1 e^{−t/τ} (E_0 = 10 MPa, E_∞ = 2 MPa, τ = 1 ms, about
/// the contact's own duration, so that it leaves a deep dent).
fn one_arm() -> PronySeries {
    use grainrig::material::prony::PronyTerm;
    PronySeries::new(
        1.0e7,
        vec![PronyTerm {
            g: 0.8,
            tau_s: 1e-3,
        }],
    )
    .unwrap()
}

/// A Prony wall contact that opens keeps its memory: the dent the sphere leaves recovers at
/// zero force as free recovery of the one-arm solid prescribes — E_∞ψ + h = 0 with
/// ḣ = −h/τ + E_1ψ̇, so ψ = δ^{3/2} decays as exp(−t E_∞/(τ E_0)) (analytic) — and a sphere
/// sent back before the dent has recovered feels no force until it is pressed deeper than
/// the dent (a fresh contact would push at any overlap). The ledger closes over both
/// impacts and the recovery between them.
#[test]
fn prony_contact_remembers_its_dent_after_opening() {
    use grainrig::dem::engine::{Prescribed, WALL_RECOVERING};
    let series = one_arm();
    let (e_inf, e0, tau) = (2.0e6, 1.0e7, 1e-3);
    let dt = 1e-6;
    let law: PronyHertzLaw = Composite {
        normal: PronyNormal::new(&series, 0.4, true).unwrap(),
        tangential: grain(1.0e7, 0.0).mindlin(true, 0.0),
    };
    let mut w = one_sphere_on_floor(law, dt, 0.0);
    w.pos[0].z = R;
    w.vel[0] = V3::new(0.0, 0.0, -0.5);
    w.reset_ledger();
    let ke0 = 0.5 * M * 0.25;
    // First impact, to the step the contact opens.
    let mut steps = 0;
    while !(w.pos[0].z > R && w.vel[0].z > 0.0) {
        w.step(&mut Prescribed(&AtRest)).unwrap();
        steps += 1;
        assert!(steps < 100_000, "no rebound");
    }
    w.step(&mut Prescribed(&AtRest)).unwrap();
    assert_eq!(
        w.wall_touching[0], WALL_RECOVERING,
        "the open contact remembers"
    );
    // The recovering dent's depth δ = ψ^{2/3} (the open contact keeps ψ).
    let dent = |w: &World<PronyHertzLaw>| w.wall_contacts[0].normal.scalars.psi.powf(2.0 / 3.0);
    let psi = |d: f64| d * d.sqrt();
    let (t1, d1) = (w.time, dent(&w));
    assert!(d1 > 1e-6, "a dent of {d1:e} m is left");
    // Free recovery over 2 ms (0.4 of its time constant τE_0/E_∞ = 5 ms).
    w.run_prescribed(&AtRest, 2000).unwrap();
    let (t2, d2) = (w.time, dent(&w));
    let measured = psi(d2) / psi(d1);
    let analytic = (-(t2 - t1) * e_inf / (tau * e0)).exp();
    println!(
        "dent {d1:.4e} m → {d2:.4e} m over {:.4} ms: ψ ratio {measured:.6}, analytic {analytic:.6}",
        (t2 - t1) * 1e3
    );
    assert!((measured / analytic - 1.0).abs() < 2e-3);
    assert_eq!(w.force_on_box, V3::zeros(), "no force while apart");
    // Send the sphere back at its rebound speed: no force until the overlap passes the dent.
    let v1 = w.vel[0].z;
    w.vel[0].z = -v1;
    let mut felt_at = None;
    for _ in 0..20_000 {
        let overlap = R - w.pos[0].z;
        let recovering_dent = dent(&w);
        w.step(&mut Prescribed(&AtRest)).unwrap();
        if w.force_on_box.z.abs() > 0.0 {
            felt_at = Some((overlap, recovering_dent));
            break;
        }
        assert!(
            overlap <= recovering_dent + 1e-12,
            "no force at overlap {overlap:e} m, deeper than the dent {recovering_dent:e} m"
        );
    }
    let (overlap, d) = felt_at.expect("the sphere came back to the wall");
    println!("second impact: first force at overlap {overlap:.4e} m, dent then {d:.4e} m");
    assert!(
        overlap > 0.0 && overlap >= 0.9 * d,
        "force at {overlap:e} m, dent {d:e} m"
    );
    // Through the second impact and away: the ledger books what the two impacts absorbed.
    w.run_prescribed(&AtRest, 20_000).unwrap();
    assert!(w.vel[0].z > 0.0 && w.pos[0].z > R);
    let lost = ke0 - 0.5 * M * w.vel[0].norm_squared();
    println!(
        "two impacts: lost {lost:.6e} J, normal viscous {:.6e} J, residual {:.2e} J",
        w.ledger.viscous_normal_j,
        w.ledger.residual_j()
    );
    assert!(lost > 0.0);
    assert!((w.ledger.viscous_normal_j / lost - 1.0).abs() < 1e-3);
    assert!(w.ledger.residual_j().abs() < 1e-4 * lost);
}

/// Two worlds end in the same state bit for bit ([`common::dem::assert_same_world`]), with
/// some particle pairs touching.
fn same<L>(a: &World<L>, b: &World<L>)
where
    L: grainrig::contact::ContactLaw + PartialEq + std::fmt::Debug,
{
    assert!(a.stats.pp_contacts > 0, "{:?}", a.stats);
    common::dem::assert_same_world(a, b);
}

/// Under a law whose open contacts remember (the Prony–Hertz dent recovering), skipping the
/// listed pairs that stay apart changes no bit either: 24 Table 3.1 spheres shaken 0.05 s
/// end with the same state, contact history and ledger as with every pair's history read
/// at every step (the pair index renewed before each step, as after any change to it).
#[test]
fn skipping_apart_pairs_changes_no_bit_under_a_remembering_law() {
    use grainrig::dem::Motion;
    let bed = small_bed();
    let (g, series, dt) = (grain(4.0e6, 0.18), table_3_1(), 1e-5);
    let prony = |wall: bool| prony_law(&series, &g, wall);
    let a = shake(&bed, prony(false), prony(true), dt, 0.05, 1, true);
    let walls = box_walls(bed.spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.1));
    let mut b = bed
        .world_with(prony(false), prony(true), walls, esc, Some(dt))
        .unwrap();
    let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, V3::z());
    b.set_box(m.displacement(0.0), m.displacement(-dt));
    b.reset_ledger();
    for _ in 0..a.steps {
        b.restore_pairs(&[]);
        b.run_prescribed(&m, 1).unwrap();
    }
    let listed = a.pairs().map_or(0, |p| p.len());
    assert!(
        a.pairs_to_visit() < listed,
        "{} of {listed}",
        a.pairs_to_visit()
    );
    same(&a, &b);
}

/// The engine's x86-64-v3 copy and its portable copy ([`grainrig::dem::isa`]) give the same
/// bits under the non-linear laws too (square roots, powers, the Prony arms' exponential
/// decay): 24 Table 3.1 spheres shaken 0.05 s under Hertz–Mindlin and under Prony–Hertz.
#[test]
fn wide_and_portable_code_give_the_same_bits_under_the_nonlinear_laws() {
    let bed = small_bed();
    let (g, series, dt) = (grain(4.0e6, 0.18), table_3_1(), 1e-5);
    let prony = |wall: bool| prony_law(&series, &g, wall);
    let hm = |wall: bool| g.hertz_mindlin(wall, 1.0, TensionMode::Clamp);
    println!(
        "x86-64-v3 copy available: {}",
        grainrig::dem::isa::available()
    );
    let run = |wide| shake(&bed, hm(false), hm(true), dt, 0.05, 1, wide);
    same(&run(true), &run(false));
    let run = |wide| shake(&bed, prony(false), prony(true), dt, 0.05, 1, wide);
    same(&run(true), &run(false));
}

/// A lattice of `n` spheres (R, M above) in a floor of `lx` × `ly` under Hertz–Mindlin with
/// μ = 1 (E = 4 MPa, ν = 0.4, ζ = 0.18), with seeded random velocities and spins so that
/// contacts form, slide and open within a few hundred steps.
fn hertz_mindlin_lattice(
    n: usize,
    (lx, ly): (f64, f64),
    shear_rotation: ShearRotation,
    tension: TensionMode,
) -> World<grainrig::contact::HertzMindlinLaw> {
    use rand::{Rng, SeedableRng};
    let g = grain(4.0e6, 0.18);
    let inner = [lx, ly, 0.04];
    let positions = grainrig::dem::lattice::lattice_positions(n, R, inner, 0.02, 7).unwrap();
    let walls = box_walls(inner, None);
    let escape = escape_planes(&walls, Some(1.0));
    let mut w = World::build(Setup {
        radii: vec![R; positions.len()],
        masses: vec![M; positions.len()],
        positions,
        walls,
        escape,
        pp: g.hertz_mindlin(false, 1.0, tension),
        pw: g.hertz_mindlin(true, 1.0, tension),
        shear_rotation,
        gravity: V3::new(0.0, 0.0, -9.81),
        time_step_s: Some(1e-5),
        phase: "shaking",
    })
    .unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for i in 0..w.len() {
        w.vel[i] = V3::from_fn(|_, _| rng.gen_range(-0.2..0.2));
        w.omega[i] = V3::from_fn(|_, _| rng.gen_range(-20.0..20.0));
    }
    w
}

/// Hertz–Mindlin's lane formulas (the pair loop computes its touching contacts sixteen at a
/// time where the law has them: [`grainrig::contact::lanes`]) give the bits of one contact
/// at a time — positions, velocities, spins, contact table, wall contacts and ledger —
/// under each shear rotation policy and both tension policies, on one domain (300 spheres)
/// and on two domains and two threads (2 400 spheres). The reference is the one-contact
/// path; the lanes could differ in an operation's order or rounding, in a branch taken as
/// a select (the unknown energy history, the stiffness kept where the contact radius gives
/// none, the exchange of a relaxed spring), or in the order of the ledger's additions.
#[test]
fn hertz_mindlin_in_lanes_gives_the_same_bits_as_one_at_a_time() {
    use grainrig::dem::Motion;
    let cases = [
        (
            300,
            (0.12, 0.18),
            ShearRotation::Rotate,
            TensionMode::Clamp,
            1,
            2000,
        ),
        (
            300,
            (0.12, 0.18),
            ShearRotation::ProjectRescale,
            TensionMode::Allow,
            1,
            1500,
        ),
        (
            300,
            (0.12, 0.18),
            ShearRotation::Project,
            TensionMode::Clamp,
            1,
            1500,
        ),
        (
            2400,
            (0.72, 0.48),
            ShearRotation::Rotate,
            TensionMode::Clamp,
            2,
            500,
        ),
    ];
    for (n, floor, rotation, tension, threads, steps) in cases {
        let run = |lanes: bool| {
            let mut w = hertz_mindlin_lattice(n, floor, rotation, tension);
            w.set_lanes(lanes);
            w.threads = threads;
            let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, V3::z());
            w.set_box(m.displacement(0.0), m.displacement(-w.dt));
            w.reset_ledger();
            w.run_prescribed(&m, steps).unwrap();
            w
        };
        let (a, b) = (run(true), run(false));
        // Lanes run in the wide copies only (the portable copy computes one at a time).
        println!(
            "{n} spheres, {rotation:?}, {tension:?}: code {}, {:?}",
            a.code().name(),
            a.stats
        );
        assert!(
            a.stats.pp_contacts > 16 && a.stats.sliding_contacts > 0,
            "{n} spheres, {rotation:?}: {:?}",
            a.stats
        );
        same(&a, &b);
    }
}
