//! Mixed beds (two species: size, mass and contact law per species; thesis section 9.2's
//! future work): the per-pair law table in the DEM against an analytic impact, a packed
//! mixed bed's checkpoint and metrics, and the ledger of a shaken mixed bed.

use grainrig::contact::mixed::{Mixed, Table};
use grainrig::contact::{LinearLaw, TensionMode};
use grainrig::dem::engine::{Setup, World};
use grainrig::dem::motion::{AtRest, Sinusoid};
use grainrig::dem::packing::{self, box_walls, escape_planes, PackingSpec, SecondSpecies};
use grainrig::dem::params::ShearRotation;
use grainrig::rig::container::species::unlike_pair;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Restitution of a linear spring–dashpot whose total force is clamped at zero (analytic,
/// Schwager & Pöschel 2007; the same formula as `tests/dem_engine.rs`).
fn restitution_clamped(zeta: f64) -> f64 {
    let s = (1.0 - zeta * zeta).sqrt();
    (-zeta / s * (std::f64::consts::PI - (2.0 * zeta * s / (1.0 - 2.0 * zeta * zeta)).atan())).exp()
}

/// The two kinds of the head-on tests: radius (m) and mass (kg).
const R0: f64 = 0.00755;
const M0: f64 = 0.00211;
const R1: f64 = 0.006;
const M1: f64 = 0.00106;

/// A species-0 sphere at the origin moving at `v` along x towards a species-1 sphere `gap`
/// away, no walls, no gravity, under `pp` (`pw` unused).
fn head_on<L: grainrig::contact::ContactLaw>(pp: L, pw: L, gap: f64, dt: f64, v: f64) -> World<L> {
    let mut w = World::build(Setup {
        positions: vec![V3::zeros(), V3::new(R0 + R1 + gap, 0.0, 0.0)],
        radii: vec![R0, R1],
        masses: vec![M0, M1],
        walls: vec![],
        escape: vec![],
        pp,
        pw,
        shear_rotation: ShearRotation::Rotate,
        gravity: V3::zeros(),
        time_step_s: Some(dt),
        phase: "shaking",
    })
    .unwrap();
    w.set_species(vec![0, 1]).unwrap();
    w.vel[0] = V3::new(v, 0.0, 0.0);
    w.reset_ledger();
    w
}

fn law(k: f64, zeta: f64) -> LinearLaw {
    LinearLaw::from_ratios(k, zeta, 0.0, 0.0, 0.0, TensionMode::Clamp)
}

/// A head-on collision of a species-0 sphere (R 7.55 mm, 2.11 g) with a species-1 sphere
/// (6 mm, 1.06 g), no gravity: the unlike pair's law acts (k₀₁, ζ₀₁ from the table, here
/// ζ = 0.15 between 0.1 and 0.2 at k 8 kN/m), with m_eff = m₀m₁/(m₀ + m₁) (eq 6-23): the
/// relative rebound speed is e(ζ₀₁) × the approach speed (not that of either like pair),
/// and momentum is conserved.
#[test]
fn an_unlike_pair_runs_its_own_law() {
    let (m0, m1) = (M0, M1);
    let pp = Mixed {
        laws: [law(6500.0, 0.2), law(8000.0, 0.15), law(13000.0, 0.1)],
        table: Table::Pairs,
    }
    .law();
    let pw = Mixed {
        laws: [law(1.0, 0.0); 3],
        table: Table::Walls,
    }
    .law();
    let v = 0.2;
    let mut w = head_on(pp, pw, 1e-5, 1e-7, v);
    w.run_prescribed(&AtRest, 60_000).unwrap();
    let e = (w.vel[1].x - w.vel[0].x) / v;
    let want = restitution_clamped(0.15);
    println!(
        "unlike pair: e = {e:.6} (analytic {want:.6}), residual {:.2e} J",
        w.ledger.residual_j()
    );
    assert!((e - want).abs() < 1e-4, "e = {e}, analytic {want}");
    // Like pairs would give e(0.2) = 0.5717 or e(0.1) = 0.7304: far from it.
    assert!(
        (e - restitution_clamped(0.2)).abs() > 0.05 && (e - restitution_clamped(0.1)).abs() > 0.05
    );
    // Momentum is conserved (no walls, no gravity).
    let p = m0 * w.vel[0].x + m1 * w.vel[1].x;
    assert!((p - m0 * v).abs() < 1e-12);
}

fn mixed_spec() -> PackingSpec {
    let mut s = PackingSpec::thesis(30, 4);
    s.inner_size_m = [0.05, 0.05, 0.05];
    s.growth_steps = 1000;
    s.second = Some(SecondSpecies {
        fraction: 0.5,
        radius_m: 0.006,
        mass_kg: 0.00106,
    });
    s
}

/// A packed mixed bed: 15 + 15 spheres of their own radii (the last half the second
/// species), every centre inside the box by its own radius, the packing fraction from both
/// volumes, and a checkpoint that passes its own check.
#[test]
fn a_mixed_bed_packs_and_checks() {
    let spec = mixed_spec();
    assert_eq!(spec.second_count(), 15);
    let radii = spec.radii();
    assert_eq!(radii.iter().filter(|&&r| r == 0.006).count(), 15);
    assert_eq!(spec.species()[14..16], [0, 1]);
    let bed = packing::pack(&spec).unwrap();
    bed.check(&spec).unwrap();
    for (p, r) in bed.positions.iter().zip(&radii) {
        assert!(
            p.z >= r * 0.95 && p.x >= r * 0.95 && p.x <= 0.05 - r * 0.95,
            "{p:?} r {r}"
        );
    }
    // Packing fraction over the bed height: N-weighted volumes by hand.
    let v = 15.0 * 4.0 / 3.0 * std::f64::consts::PI * (0.00755f64.powi(3) + 0.006f64.powi(3));
    let h = bed.metrics.bed_height_m;
    assert!((bed.metrics.packing_fraction - v / (0.05 * 0.05 * h)).abs() < 1e-12);
    // Without a fixed step the world takes the default step of its own species' contacts:
    // with second-kind springs 100× stiffer, a shorter step than the first kind alone gives.
    let walls = box_walls(spec.inner_size_m, None);
    let t = TensionMode::Clamp;
    let (a, mut b) = (spec.pp, spec.pp);
    b.normal_stiffness_n_per_m *= 100.0;
    b.shear_stiffness_n_per_m *= 100.0;
    let (pw0, mut pw1) = (spec.pw, spec.pw);
    pw1.normal_stiffness_n_per_m *= 100.0;
    pw1.shear_stiffness_n_per_m *= 100.0;
    let table = |pp: [LinearLaw; 3], pw: [LinearLaw; 3]| {
        (
            Mixed {
                laws: pp,
                table: Table::Pairs,
            }
            .law(),
            Mixed {
                laws: pw,
                table: Table::Walls,
            }
            .law(),
        )
    };
    let (pp, pw) = table(
        [a.law(t), unlike_pair(&a, &b).law(t), b.law(t)],
        [pw0.law(t), pw1.law(t), pw1.law(t)],
    );
    let w = bed.world_with(pp, pw, walls.clone(), vec![], None).unwrap();
    let l = w.limit.unwrap();
    let (pp1, pw1) = table([a.law(t); 3], [pw0.law(t); 3]);
    let w1 = bed.world_with(pp1, pw1, walls, vec![], None).unwrap();
    println!(
        "automatic step: mixed {:e} s, first kind alone {:e} s",
        w.dt, w1.dt
    );
    assert!(
        (w.dt - l.default_step_s()).abs() < 1e-18 && w.dt < 0.5 * w1.dt,
        "{} vs {l:?} and {}",
        w.dt,
        w1.dt
    );
    // Another species share is another bed.
    let mut other = spec.clone();
    other.second.as_mut().unwrap().fraction = 0.3;
    assert!(bed.check(&other).is_err());
}

/// A mixed bed shaken at 50 Hz, 1.6 g for 0.2 s under the per-pair table of the unlike-pair
/// rule keeps its ledger closed below 1e-3, shrinking with the step.
#[test]
fn a_shaken_mixed_bed_closes_its_ledger() {
    let spec = mixed_spec();
    let bed = packing::pack(&spec).unwrap();
    let a = spec.pp;
    let mut b = a;
    b.normal_stiffness_n_per_m *= 2.0;
    b.shear_stiffness_n_per_m *= 2.0;
    b.normal_damping_ratio = 0.1;
    b.friction_coefficient = 0.5;
    let t = TensionMode::Clamp;
    let pp = Mixed {
        laws: [a.law(t), unlike_pair(&a, &b).law(t), b.law(t)],
        table: Table::Pairs,
    }
    .law();
    let pw = Mixed {
        laws: [spec.pw.law(t); 3],
        table: Table::Walls,
    }
    .law();
    let mut closure = vec![];
    for dt in [1e-5, 5e-6] {
        let walls = box_walls(spec.inner_size_m, None);
        let esc = escape_planes(&walls, Some(0.1));
        let mut w = bed.world_with(pp, pw, walls, esc, Some(dt)).unwrap();
        assert_eq!(w.species, spec.species());
        let m = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, V3::z());
        use grainrig::dem::Motion;
        w.set_box(m.displacement(0.0), m.displacement(-dt));
        w.reset_ledger();
        w.run_prescribed(&m, (0.2 / dt).round() as u64).unwrap();
        println!(
            "mixed bed, dt = {dt:e} s: closure {:.3e}, dissipated {:.4e} J",
            w.ledger.relative_closure_error(),
            w.ledger.dissipated_j()
        );
        assert!(w.ledger.dissipated_j() > 0.0);
        closure.push(w.ledger.relative_closure_error());
    }
    assert!(
        closure.iter().all(|c| *c < 1e-3) && closure[1] < closure[0],
        "{closure:?}"
    );
}

/// A mixed scene's bad inputs name their key: a share outside (0, 1), a Hertz–Mindlin law
/// without the second species' material, and the Prony law (one species only).
#[test]
fn mixed_scene_inputs_are_checked() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("rigs/container-vertical-50hz-mixed.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let run = |key: &str, value: &str, extra: &str| {
        let mut doc =
            grainrig::scene::SceneDoc::from_text(&path, &format!("{text}\n{extra}")).unwrap();
        if !key.is_empty() {
            doc.set(key, value).unwrap();
        }
        grainrig::scene::run(&doc, &grainrig::scene::RunOptions::default())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = run("particles.second.fraction", "1.5", "");
    assert!(
        e.contains("particles.second.fraction") && e.contains("(0, 1)"),
        "{e}"
    );
    let material = "[contact_law.material]\nmodel = \"constant\"\nstorage_modulus_pa = 4e6\n\
                    loss_factor = 0.3\n";
    let e = run(
        "",
        "",
        &format!("[contact_law]\nkind = \"hertz_mindlin\"\n{material}"),
    );
    assert!(e.contains("contact_law.second_material"), "{e}");
    // Two polymers under the Prony law: each needs a series, and the unlike pairs' series
    // (the arms of both) must fit a DEM contact (32 arms).
    let prony = |t: f64| {
        format!(
            "model = \"prony\"\nprony = \"../fixtures/material/prony_table_3_1_20c.csv\"\n\
             e0_pa = 3.3025169664537544e9\nreference_temperature_c = 20.0\ntemperature_c = {t}\n"
        )
    };
    let e = run(
        "",
        "",
        &format!(
            "[contact_law]\nkind = \"prony_hertz\"\n[contact_law.material]\n{}\n\
             [contact_law.second_material]\nmodel = \"constant\"\nstorage_modulus_pa = 1.6e7\n\
             loss_factor = 0.2\n",
            prony(20.0)
        ),
    );
    assert!(
        e.contains("contact_law.second_material.model") && e.contains("Prony series"),
        "{e}"
    );
    let e = run(
        "",
        "",
        &format!(
            "[contact_law]\nkind = \"prony_hertz\"\n[contact_law.material]\n{}\n\
             [contact_law.second_material]\n{}",
            prony(20.0),
            prony(35.0)
        ),
    );
    assert!(
        e.contains("field 'contact_law.second_material'") && e.contains("20 + 20 = 40"),
        "{e}"
    );
    // A second material on a bed of one species is refused, not ignored.
    let one = root.join("rigs/container-vertical-50hz-prony-hertz.toml");
    let text = std::fs::read_to_string(&one).unwrap();
    let doc = grainrig::scene::SceneDoc::from_text(
        &one,
        &format!("{text}\n[contact_law.second_material]\n{}", prony(35.0)),
    )
    .unwrap();
    let e = grainrig::scene::run(&doc, &grainrig::scene::RunOptions::default())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("field 'contact_law.second_material'") && e.contains("one species"),
        "{e}"
    );
}

/// A mixed bed of one polymer in two sizes under the Prony–Hertz contact: a head-on impact of
/// the two kinds (R 7.55 and 6 mm, 2.11 and 1.06 g; Table 3.1 series at 20 °C, ν 0.4, no
/// gravity) is the impact of one body of mass m* = m₀m₁/(m₀ + m₁) (eq 6-23) on the contact law
/// A ψ-hereditary with A = 4/3 √R* κ, R* = R₀R₁/(R₀ + R₁) (eq 5-6), κ = 1/(2(1 − ν²)): the
/// drop-test rig's sphere of mass m* and radius R*/4 on its rigid plate (κ = 1/(1 − ν²), so the
/// same A), integrated by the rig's own leapfrog ([`grainrig::rig::drop::Drop`]). The relative
/// rebound speeds agree; with either kind's own radius instead of R* they would not (the
/// restitution of a Prony contact depends on its contact time).
#[test]
fn an_unlike_prony_pair_takes_both_radii_and_masses() {
    use grainrig::contact::{Composite, Grain, PronyHertzLaw, PronyNormal};
    let series = table_3_1();
    let grain = Grain {
        youngs_modulus_pa: 4e6,
        poisson_ratio: 0.4,
        normal_damping_ratio: 0.0,
        shear_damping_ratio: 0.0,
    };
    let part = |wall: bool| -> PronyHertzLaw {
        Composite {
            normal: PronyNormal::new(&series, 0.4, wall).unwrap(),
            tangential: grain.mindlin(wall, 0.0),
        }
    };
    let pp = Mixed {
        laws: [part(false); 3],
        table: Table::Pairs,
    }
    .law();
    let pw = Mixed {
        laws: [part(true); 3],
        table: Table::Walls,
    }
    .law();
    let (v, dt) = (1.0, 1e-7);
    let mut w = head_on(pp, pw, 0.0, dt, v);
    w.run_prescribed(&AtRest, 30_000).unwrap();
    let e = (w.vel[1].x - w.vel[0].x) / v;
    let r_star = R0 * R1 / (R0 + R1);
    let m_star = M0 * M1 / (M0 + M1);
    assert_eq!(v, 1.0, "the drop rig runs at 1 m/s");
    let rig = |radius_m: f64| drop_rig_e(&series, radius_m, m_star, 0.4, dt);
    let (want, with_r0) = (rig(r_star / 4.0), rig(R0 / 4.0));
    println!(
        "unlike Prony pair: e = {e:.6}, drop rig with R*/4 and m* {want:.6} (with R₀/4: {with_r0:.6}); \
         momentum {:.3e}, residual {:.2e} J",
        M0 * w.vel[0].x + M1 * w.vel[1].x - M0 * v,
        w.ledger.residual_j()
    );
    assert!(w.pos[1].x - w.pos[0].x > R0 + R1, "the spheres parted");
    assert!((e / want - 1.0).abs() < 2e-3, "{e} vs {want}");
    assert!(
        (with_r0 / want - 1.0).abs() > 5e-3,
        "R* matters: {with_r0} vs {want}"
    );
    assert!((M0 * w.vel[0].x + M1 * w.vel[1].x - M0 * v).abs() < 1e-12);
    assert!(w.ledger.residual_j().abs() < 1e-4 * 0.5 * m_star * v * v);
}

/// An elastic Hertz impact between two species of different materials and sizes (species 0:
/// R 7.55 mm, 2.11 g, E 4 MPa; species 1: R 6 mm, 1.06 g, E 20 MPa; ν 0.4): the unlike pair
/// takes E* of both materials (eq 5-5) and R* of both radii (eq 5-6): peak overlap
/// δ_max = (15 m* v²/(16 E*√R*))^{2/5} with m* of eq 6-23, and the spheres part at the
/// approach speed (analytic, Johnson, Contact Mechanics, eq 11.23).
#[test]
fn an_unlike_hertz_pair_takes_both_materials() {
    use grainrig::contact::Grain;
    let (r0, m0, r1, m1) = (R0, M0, R1, M1);
    let g = |e: f64| Grain {
        youngs_modulus_pa: e,
        poisson_ratio: 0.4,
        normal_damping_ratio: 0.0,
        shear_damping_ratio: 0.0,
    };
    let (g0, g1) = (g(4e6), g(2e7));
    let t = TensionMode::Clamp;
    let pp = Mixed {
        laws: [
            g0.hertz_mindlin(false, 0.0, t),
            g0.hertz_mindlin_with(&g1, 0.0, t),
            g1.hertz_mindlin(false, 0.0, t),
        ],
        table: Table::Pairs,
    }
    .law();
    let pw = Mixed {
        laws: [g0.hertz_mindlin(true, 0.0, t); 3],
        table: Table::Walls,
    }
    .law();
    let v = 0.3;
    let mut w = head_on(pp, pw, 1e-6, 2e-7, v);
    let mut max_overlap: f64 = 0.0;
    for _ in 0..20_000 {
        w.step(&mut grainrig::dem::engine::Prescribed(&AtRest))
            .unwrap();
        max_overlap = max_overlap.max(r0 + r1 - (w.pos[1] - w.pos[0]).norm());
    }
    // 1/E* = (1 − ν²)/E₀ + (1 − ν²)/E₁ (eq 5-5), by hand.
    let e_star = 1.0 / ((1.0 - 0.16) / 4e6 + (1.0 - 0.16) / 2e7);
    let r_star = r0 * r1 / (r0 + r1);
    let m_star = m0 * m1 / (m0 + m1);
    let d_max = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let e = (w.vel[1].x - w.vel[0].x) / v;
    println!("unlike Hertz pair: δ_max {max_overlap:.5e} m (analytic {d_max:.5e}), e = {e:.6}");
    assert!((max_overlap / d_max - 1.0).abs() < 1e-3);
    assert!((e - 1.0).abs() < 1e-4);
}

/// An unlike Prony pair of two polymers (species 0: a standard linear solid E_∞ 1 MPa,
/// E_1 9 MPa, τ 0.2 ms; species 1: an elastic 5 MPa grade; ν 0.4 both; radii and masses as
/// above) takes the two materials in series, 1/E* = (1 − ν²)/E₀ + (1 − ν²)/E₁ (eq 5-5 by the
/// correspondence principle). A standard linear solid in series with a spring is one, by
/// hand: E*_0 = 1/(a/E_0 + a/E_2), E*_∞ = 1/(a/E_∞ + a/E_2),
/// τ* = τ (E_0/a + E_2/a)/(E_∞/a + E_2/a), a = 1 − ν². The pair must rebound as the drop rig's
/// sphere of mass m* and radius R* on its plate with that series and ν = 0 (the same contact
/// factor 4/3 √R* E*(t)): an independent integrator of the hereditary integral.
#[test]
fn an_unlike_prony_pair_of_two_polymers_takes_both_in_series() {
    use grainrig::contact::{Composite, Grain, PronyHertzLaw, PronyNormal};
    use grainrig::material::prony::{in_series, PronySeries};
    let a = 1.0 - 0.16;
    let (e_inf, e_1, tau, e_2) = (1e6, 9e6, 2e-4, 5e6);
    let sls = PronySeries::from_moduli(e_inf, &[(e_1, tau)]).unwrap();
    let spring = PronySeries::new(e_2, vec![]).unwrap();
    let grain = Grain {
        youngs_modulus_pa: 4e6,
        poisson_ratio: 0.4,
        normal_damping_ratio: 0.0,
        shear_damping_ratio: 0.0,
    };
    let like = |s: &PronySeries, wall: bool| -> PronyHertzLaw {
        Composite {
            normal: PronyNormal::new(s, 0.4, wall).unwrap(),
            tangential: grain.mindlin(wall, 0.0),
        }
    };
    let unlike = Composite {
        normal: PronyNormal::of_contact_series(&in_series(&[(&sls, a), (&spring, a)]).unwrap())
            .unwrap(),
        tangential: grain.mindlin_with(&grain, 0.0),
    };
    let pp = Mixed {
        laws: [like(&sls, false), unlike, like(&spring, false)],
        table: Table::Pairs,
    }
    .law();
    let pw = Mixed {
        laws: [like(&sls, true), like(&spring, true), like(&spring, true)],
        table: Table::Walls,
    }
    .law();
    let (v, dt) = (1.0, 1e-7);
    let mut w = head_on(pp, pw, 0.0, dt, v);
    w.run_prescribed(&AtRest, 30_000).unwrap();
    let e = (w.vel[1].x - w.vel[0].x) / v;
    // By hand (docs above).
    let e0_star = 1.0 / (a / (e_inf + e_1) + a / e_2);
    let einf_star = 1.0 / (a / e_inf + a / e_2);
    let tau_star = tau * ((e_inf + e_1) / a + e_2 / a) / (e_inf / a + e_2 / a);
    let by_hand = PronySeries::from_moduli(einf_star, &[(e0_star - einf_star, tau_star)]).unwrap();
    let r_star = R0 * R1 / (R0 + R1);
    let m_star = M0 * M1 / (M0 + M1);
    assert_eq!(v, 1.0, "the drop rig runs at 1 m/s");
    let rig = |series: &PronySeries| drop_rig_e(series, r_star, m_star, 0.0, dt);
    let want = rig(&by_hand);
    // The softer of the two alone (the SLS against itself, E/(2a)) would rebound otherwise.
    let sls_alone =
        rig(&PronySeries::from_moduli(e_inf / (2.0 * a), &[(e_1 / (2.0 * a), tau)]).unwrap());
    println!(
        "unlike Prony pair of two polymers: e = {e:.6}, drop rig with the series by hand {want:.6} \
         (the SLS pair alone {sls_alone:.6}); residual {:.2e} J",
        w.ledger.residual_j()
    );
    assert!(w.pos[1].x - w.pos[0].x > R0 + R1, "the spheres parted");
    assert!((e / want - 1.0).abs() < 2e-3, "{e} vs {want}");
    assert!(
        (sls_alone / want - 1.0).abs() > 1e-2,
        "{sls_alone} vs {want}"
    );
    assert!(e < 0.99, "the pair lost energy: e = {e}");
    assert!(w.ledger.residual_j().abs() < 1e-4 * 0.5 * m_star * v * v);
}

/// The unlike pairs' contact series of two 20-term polymers (the thesis's Table 3.1 series at
/// 20 °C, and the same spectrum 1.7 decades faster and 5 % stiffer, as a second grade): the
/// composed 40-term series reproduces the inverse of the summed complex compliances,
/// 1/Σ (1 − ν²)/E*_k(ω) (eq 5-5 by the correspondence principle), evaluated directly, to 1e-9
/// over eighteen decades of ω — the relaxation times of Table 3.1 span 1e-9 to 1e2 s.
#[test]
fn two_thesis_series_in_series_reproduce_the_summed_compliance() {
    use grainrig::material::prony::in_series;
    use nalgebra::Complex;
    let s0 = table_3_1();
    let s1 = s0.shifted(-1.7, 1.05).unwrap();
    let a = 1.0 - 0.16;
    let star = in_series(&[(&s0, a), (&s1, a)]).unwrap();
    assert_eq!(star.len(), 40);
    let mut worst: f64 = 0.0;
    for k in 0..=72 {
        let omega = 10f64.powf(-6.0 + 0.25 * k as f64);
        let c = Complex::new(a, 0.0) / s0.complex_modulus(omega)
            + Complex::new(a, 0.0) / s1.complex_modulus(omega);
        let want = Complex::new(1.0, 0.0) / c;
        worst = worst.max((star.complex_modulus(omega) - want).norm() / want.norm());
    }
    println!("40-term contact series: worst relative error {worst:.2e}");
    assert!(worst < 1e-9, "{worst}");
}

/// One polymer named twice is one polymer: the unlike pairs' contact series of the Table 3.1
/// series with itself, (1 − ν²)/E + (1 − ν²)/E, is E/(2(1 − ν²)) — the like pair's contact
/// (κ = 1/(2(1 − ν²)), the law checked against the drop rig above). A head-on impact of the two
/// kinds rebounds the same to rounding (the composed series' τ_i and E_i differ from the
/// originals in the last bits).
#[test]
fn one_polymer_named_twice_composes_to_its_own_contact() {
    use grainrig::contact::{Composite, Grain, PronyHertzLaw, PronyNormal};
    use grainrig::material::prony::in_series;
    let series = table_3_1();
    let a = 1.0 - 0.16;
    let star = in_series(&[(&series, a), (&series, a)]).unwrap();
    assert_eq!(star.len(), series.len());
    let grain = Grain {
        youngs_modulus_pa: 4e6,
        poisson_ratio: 0.4,
        normal_damping_ratio: 0.0,
        shear_damping_ratio: 0.0,
    };
    let e_of = |unlike: PronyNormal| {
        let law = |normal: PronyNormal| -> PronyHertzLaw {
            Composite {
                normal,
                tangential: grain.mindlin(false, 0.0),
            }
        };
        let wall = law(PronyNormal::new(&series, 0.4, true).unwrap());
        let like = law(PronyNormal::new(&series, 0.4, false).unwrap());
        let pp = Mixed {
            laws: [like, law(unlike), like],
            table: Table::Pairs,
        }
        .law();
        let pw = Mixed {
            laws: [wall; 3],
            table: Table::Walls,
        }
        .law();
        let mut w = head_on(pp, pw, 0.0, 1e-7, 1.0);
        w.run_prescribed(&AtRest, 30_000).unwrap();
        w.vel[1].x - w.vel[0].x
    };
    let composed = e_of(PronyNormal::of_contact_series(&star).unwrap());
    let own = e_of(PronyNormal::new(&series, 0.4, false).unwrap());
    println!("one polymer twice: e = {composed:.12} against its own like-pair contact {own:.12}");
    assert!((composed / own - 1.0).abs() < 1e-9, "{composed} vs {own}");
}

/// The thesis's Table 3.1 series at 20 °C (E_0 from the master curve, fixtures).
fn table_3_1() -> grainrig::material::prony::PronySeries {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/material/prony_table_3_1_20c.csv");
    let terms = grainrig::material::import::read_relative_terms(&path).unwrap();
    grainrig::material::prony::PronySeries::new(3.3025169664537544e9, terms).unwrap()
}

/// The drop-test rig's coefficient of restitution: a sphere of `radius_m`, `mass_kg` and
/// Poisson ratio `nu` under `series` on its rigid plate at 1 m/s, no gravity, step `dt`
/// (the rig's own leapfrog, [`grainrig::rig::drop::Drop`]).
fn drop_rig_e(
    series: &grainrig::material::prony::PronySeries,
    radius_m: f64,
    mass_kg: f64,
    nu: f64,
    dt: f64,
) -> f64 {
    grainrig::rig::drop::Drop {
        radius_m,
        mass_kg,
        poisson_ratio: nu,
        series: series.clone(),
        impact_velocity_m_s: 1.0,
        gravity_m_s2: 0.0,
        observe_before_s: 1e-5,
        observe_after_s: 1e-4,
    }
    .simulate(dt)
    .unwrap()
    .rebound_velocity_m_s
}
