//! Drop test (section 5.4): elastic limit against the analytic Hertz impact, the
//! viscoelastic contact's loss against eq 3-19, the Table 5.2 rows beside the thesis, the
//! time-step study (Table 5.1), ledger closure, the camera against its quantisation bound,
//! and bad scene input.
#![allow(clippy::excessive_precision)]

mod common;

use common::scene::{as_drop, doc_in, run, run_err};
use grainrig::contact::{Pairing, PronyHertz};
use grainrig::material::import::read_relative_terms;
use grainrig::material::prony::PronySeries;
use grainrig::rig::camera::CameraSpec;
use grainrig::rig::drop::Drop;
use grainrig::scene::{drop_test, RunOptions};
use std::f64::consts::PI;

fn thesis_drop(csv: &str, e0: f64, v: f64) -> Drop {
    let terms = read_relative_terms(&common::fixture("material").join(csv)).unwrap();
    Drop {
        radius_m: 0.0151 / 2.0,
        mass_kg: 2.11e-3,
        poisson_ratio: 0.4,
        series: PronySeries::new(e0, terms).unwrap(),
        impact_velocity_m_s: v,
        gravity_m_s2: 9.81,
        observe_before_s: 0.01,
        observe_after_s: 0.01,
    }
}

/// Elastic sphere (no Prony arms): restitution 1 and the Hertz contact duration
/// t_c = 2.94327518432470425 δ*/v (scipy, fixtures/contact/hertz_impact_duration.py).
#[test]
fn elastic_limit_matches_hertz_impact() {
    let e = 5.0e6;
    let d = Drop {
        series: PronySeries::new(e, vec![]).unwrap(),
        gravity_m_s2: 1e-9,
        ..thesis_drop("prony_table_3_1_20c.csv", 1e9, 2.0)
    };
    let r = d.simulate(1e-7).unwrap();
    assert!((r.rebound_velocity_m_s / r.impact_velocity_m_s - 1.0).abs() < 1e-5);
    let e_star = e / (1.0 - 0.16);
    let dstar = (15.0 * d.mass_kg * 4.0 / (16.0 * e_star * d.radius_m.sqrt())).powf(0.4);
    let tc = 2.94327518432470425 * dstar / 2.0;
    assert!(
        (r.contact_duration_s - tc).abs() < 2e-7 + 1e-3 * tc,
        "{} vs {tc}",
        r.contact_duration_s
    );
    assert!((r.peak_overlap_m - dstar).abs() < 1e-4 * dstar);
    assert!(r.contact_dissipated_j.abs() < 1e-6 * 0.5 * d.mass_kg * 4.0);
}

/// Small oscillation about a preload: the viscoelastic Hertz contact dissipates
/// π X² (dF/dδ)·E''(ω)/E per cycle, with E''(ω) from eq 3-19 — including a term with
/// τ 1000× below the time step (it must act as the dashpot E_i τ_i it is).
#[test]
fn prony_hertz_cycle_loss_matches_eq_3_19() {
    let f_hz = 200.0;
    let w = 2.0 * PI * f_hz;
    let dt = 1.0 / (f_hz * 4000.0);
    let arms = [(3.0e6, 1.0 / w), (5.0e8, dt * 1e-3), (1.0e6, 10.0 / w)];
    let e_inf = 2.0e6;
    let nu = 0.4;
    let r = 7.5e-3;
    let mut c = PronyHertz::from_arms(e_inf, &arms, nu, r, Pairing::SphereRigidPlate).unwrap();
    let d0 = 2e-4;
    let x = 1e-4 * d0;
    // Ramp the preload in slowly, let it relax, then cycle.
    let n_cycle = 4000;
    for i in 0..200_000 {
        c.step(d0 * (i as f64 / 200_000.0), dt);
    }
    for _ in 0..400_000 {
        c.step(d0, dt);
    }
    let mut w_cycle = 0.0;
    for cyc in 0..40 {
        let mut wsum = 0.0;
        for i in 1..=n_cycle {
            let ph = 2.0 * PI * i as f64 / n_cycle as f64;
            wsum += c.step(d0 + x * ph.sin(), dt).work_j;
        }
        if cyc == 39 {
            w_cycle = wsum;
        }
    }
    let loss: f64 = arms
        .iter()
        .map(|&(e, tau)| e * w * tau / (1.0 + w * w * tau * tau))
        .sum();
    let a = 4.0 / 3.0 * r.sqrt() / (1.0 - nu * nu);
    let exact = PI * x * x * a * 1.5 * d0.sqrt() * loss;
    // Measured agreement: 6e-7 relative; the linearisation error is O(X/δ₀) = 1e-4.
    assert!(
        (w_cycle - exact).abs() < 1e-3 * exact,
        "{w_cycle} vs {exact}"
    );
}

/// Table 5.2 at 15 °C: Appendix C series with E_0 = 4.97059483601702595e9 Pa, the best E_0
/// of that series against Appendix A shifted with the thesis's WLF
/// (fixtures/contact/drop_e0.py, numpy; independent of the crate's shift fit).
///
/// What the data support: the experiment's restitution e = v_r/v_i scatters from row to row
/// (0.360, 0.328, 0.370, 0.367, 0.353; sample σ 0.0169, 4.8 % of the mean 0.3556), so
/// (a) the mean simulated restitution must lie within two standard errors of the
///     experiment's mean, 2σ/√5 = 0.0150 (4.2 %). Measured: 0.35395 vs 0.35560 (−0.47 %);
///     with E_0 ×0.5 +4.8 % and with E_0 ×2 −5.2 %, both fail;
/// (b) every row within 2.5 σ of the experiment's own row scatter (11.9 %). Measured: −1.2,
///     +8.0, −4.5, −3.6, −0.1 %; the 2036 mm/s row is itself 1.6 σ below the experiment's
///     mean; E_0 ×0.5 fails here too (13.7 %);
/// (c) closer to the experiment than the thesis's FE (Table 5.2, 15 °C) in at least 4 of
///     the 5 rows, and the contact's ledger closes within 1e-3.
#[test]
fn table_5_2_rows_at_15c_near_experiment() {
    // Table 5.2: impact speed, experiment (HS camera) rebound, FE rebound at 15 °C; m/s.
    let rows = [
        (1.818, 0.655, 0.707),
        (2.036, 0.668, 0.790),
        (2.160, 0.800, 0.837),
        (2.251, 0.825, 0.871),
        (2.424, 0.855, 0.936),
    ];
    let e0 = 4.97059483601702595e9; // fixtures/contact/drop_e0.out
    let n = rows.len() as f64;
    let e_exp: Vec<f64> = rows.iter().map(|&(v, r, _)| r / v).collect();
    let mean_exp = e_exp.iter().sum::<f64>() / n;
    let sd_exp = (e_exp.iter().map(|e| (e - mean_exp).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let mut e_sim = Vec::new();
    let mut closer = 0;
    for &(v, exp, fe) in &rows {
        let r = thesis_drop("prony_appendix_c_15c.csv", e0, v)
            .simulate(1e-6)
            .unwrap();
        let ours = r.rebound_velocity_m_s;
        println!(
            "15 °C, {v} m/s: rebound {ours:.4} m/s ({:+.2} % vs experiment {exp}, thesis FE {fe}); \
             peak deformation {:.3} mm",
            100.0 * (ours / exp - 1.0),
            r.peak_overlap_m * 1e3
        );
        assert!(
            (ours / exp - 1.0).abs() < 2.5 * sd_exp / mean_exp,
            "v = {v}: {ours} vs {exp}"
        );
        if (ours - exp).abs() < (fe - exp).abs() {
            closer += 1;
        }
        assert!(r.ledger_closure() < 1e-3);
        e_sim.push(ours / r.impact_velocity_m_s);
    }
    let mean_sim = e_sim.iter().sum::<f64>() / n;
    println!(
        "mean restitution {mean_sim:.5} vs experiment {mean_exp:.5} ± {:.5}",
        2.0 * sd_exp / n.sqrt()
    );
    assert!(
        (mean_sim - mean_exp).abs() < 2.0 * sd_exp / n.sqrt(),
        "mean restitution {mean_sim} vs experiment {mean_exp} ± {}",
        2.0 * sd_exp / n.sqrt()
    );
    assert!(closer >= 4, "closer than FE in {closer} rows");
}

/// Time-step study like Table 5.1 (2424 mm/s, 20 °C): the halving difference shrinks
/// monotonically, by at least 2× per halving, and is below 1e-4 m/s at Δt = 1e-6 s.
#[test]
fn time_step_study_converges() {
    let d = thesis_drop("prony_table_3_1_20c.csv", 3.3025169664537544e9, 2.424);
    let mut prev = f64::INFINITY;
    let mut dt = 1.6e-5;
    let mut last_v = d.simulate(dt).unwrap().rebound_velocity_m_s;
    while dt > 2.5e-7 {
        let v = d.simulate(dt / 2.0).unwrap().rebound_velocity_m_s;
        let diff = (v - last_v).abs();
        assert!(diff < prev / 2.0, "dt = {dt}: {diff} vs {prev}");
        if (dt - 1e-6).abs() < 1e-12 {
            assert!(diff < 1e-4);
        }
        prev = diff;
        last_v = v;
        dt /= 2.0;
    }
}

/// The camera (pixel p = 0.15 mm, Δt = 1 ms, 5 fitted frames per side, no edge noise):
/// every frame is rounded to a whole pixel, an error |ε| ≤ p/2, and the flight between the
/// fitted frames is exactly ballistic, so the estimate's error is bounded analytically. The
/// least-squares slope of 5 frames at s = −2..2 Δt errs by at most (p/2)·Σ|s|/Σs² =
/// 0.3 p/Δt; the crossing velocity v = b − g s_c adds |g δs_c| ≤ g(p/2 + |δb| s_c)/v with the
/// crossing within s_c ≤ 5Δt of the fit centre. Each phase's estimate, and therefore their
/// mean and half their spread, lies within that bound of the simulation's own speed.
#[test]
fn camera_estimates_track_simulation() {
    let d = thesis_drop("prony_table_3_1_20c.csv", 3.3025169664537544e9, 2.0);
    let r = d.simulate(1e-6).unwrap();
    let cam = CameraSpec::default();
    let (est, spread) = d.film(&r, &cam).unwrap();
    let (p, dt, g) = (cam.pixel_size_m, 1.0 / cam.frame_rate_hz, d.gravity_m_s2);
    assert_eq!(cam.fit_frames, 5);
    let bound = |v: f64| {
        let db = 0.3 * p / dt;
        db + g * (0.5 * p + db * 5.0 * dt) / v
    };
    for (what, got, want, half) in [
        (
            "impact",
            est.impact_velocity_m_s,
            r.impact_velocity_m_s,
            spread.impact_velocity_m_s,
        ),
        (
            "rebound",
            est.rebound_velocity_m_s,
            r.rebound_velocity_m_s,
            spread.rebound_velocity_m_s,
        ),
    ] {
        let b = bound(want);
        println!(
            "{what}: camera {got:.5} m/s, simulation {want:.5}, spread ±{half:.2e}, bound {b:.2e}"
        );
        assert!(
            (got - want).abs() <= b,
            "{what}: {got} vs {want} (bound {b})"
        );
        assert!(
            half <= b,
            "{what}: spread {half} above the quantisation bound {b}"
        );
        // the frame phase moves the pixel rounding, so the estimates do differ
        assert!(half > 0.0, "{what}");
    }
}

/// A drop-test scene at 20 °C with the shared `[material]` spec (Table 3.1 series).
fn scene_text(diameter: &str, extra: &str) -> String {
    let csv = common::fixture("material/prony_table_3_1_20c.csv");
    format!(
        "kind = \"drop-test\"\n[sphere]\ndiameter_m = {diameter}\nmass_kg = 2.11e-3\n\n\
         [material]\nmodel = \"prony\"\nprony = \"{}\"\ne0_pa = 3.56e9\n\
         reference_temperature_c = 20.0\ntemperature_c = 20.0\n\n\
         [impact]\nvelocity_m_s = 2.0\n{extra}",
        csv.display()
    )
}

/// The JSON a run prints (`grainrig run --json`): the typed result's keys with units, the
/// camera's spread as `<quantity>_<unit>_uncertainty`, no null where a number belongs (the
/// scene gives no `[thesis]` values, so that object is omitted).
#[test]
fn scene_runs_and_reports_units() {
    let dir = common::scratch();
    let o = run(
        &doc_in(dir.path(), "ok.toml", &scene_text("0.0151", "")),
        &RunOptions::default(),
    );
    let j = o.report.to_json();
    for k in [
        "impact_velocity_m_s",
        "impact_velocity_m_s_uncertainty",
        "rebound_velocity_m_s",
        "rebound_velocity_m_s_uncertainty",
        "simulated_rebound_velocity_m_s",
        "rebound_time_step_error_m_s",
        "instantaneous_modulus_pa",
        "temperature_c",
        "run_time_s",
        "energy_ledger_closure",
    ] {
        assert!(j[k].is_number(), "{k}: {j}");
    }
    // No null anywhere: the absent `[thesis]` is omitted (issue 14), not printed as null.
    assert!(common::scene::null_paths(&j).is_empty(), "{j}");
    assert!(j.get("thesis").is_none(), "{j}");
    let r = as_drop(o);
    assert_eq!(r.instantaneous_modulus_pa, 3.56e9);
    assert_eq!(r.temperature_c, 20.0);
}

/// Bad scenes: one clear error naming the file, the line and the dotted key.
#[test]
fn bad_scenes_name_file_line_and_field() {
    let dir = common::scratch();
    let e = run_err(&doc_in(dir.path(), "neg.toml", &scene_text("-0.0151", "")));
    assert!(e.file.ends_with("neg.toml"), "{e}");
    assert_eq!(e.field.as_deref(), Some("sphere.diameter_m"), "{e}");
    assert_eq!(e.line, Some(3), "{e}");
    let e = run_err(&doc_in(
        dir.path(),
        "unk.toml",
        &scene_text("0.0151", "speed = 3\n"),
    ));
    assert!(e.file.ends_with("unk.toml"), "{e}");
    assert_eq!(e.field.as_deref(), Some("impact.speed"), "{e}");
    // a time step above the stable limit is refused with the limit named (the error does not
    // name the key `integration.time_step_s` or its line: reported to the integrator)
    let d = doc_in(
        dir.path(),
        "dt.toml",
        &scene_text("0.0151", "[integration]\ntime_step_s = 1e-3\n"),
    );
    let e = grainrig::scene::run(&d, &RunOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("stable limit"), "{e}");
    // a bad value in the shared material section: the material's key and its line
    let text = scene_text("0.0151", "").replace("e0_pa = 3.56e9", "e0_pa = -3.56e9");
    let e = run_err(&doc_in(dir.path(), "e0.toml", &text));
    assert_eq!(e.field.as_deref(), Some("material.e0_pa"), "{e}");
    let line = text.lines().position(|l| l.starts_with("e0_pa")).unwrap() + 1;
    assert_eq!(e.line, Some(line), "{e}");
    // a missing Prony table is an error naming the file
    let text = scene_text("0.0151", "").replace("prony_table_3_1_20c.csv", "missing.csv");
    let d = doc_in(dir.path(), "missing.toml", &text);
    let e = drop_test::load(&d).err().unwrap().to_string();
    assert!(e.contains("missing.csv"), "{e}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
    /// For any impact speed and modulus scale the viscoelastic impact dissipates (rebound
    /// below impact), and the contact's dissipated work closes the sphere's energy loss.
    #[test]
    fn impact_ledger_closes(v in 0.3f64..4.0, scale in 0.3f64..3.0) {
        let d = thesis_drop("prony_table_3_1_20c.csv", 3.3025169664537544e9 * scale, v);
        let r = d.simulate(1e-6).unwrap();
        proptest::prop_assert!(r.rebound_velocity_m_s < r.impact_velocity_m_s);
        proptest::prop_assert!(r.rebound_velocity_m_s > 0.0);
        proptest::prop_assert!(r.ledger_closure() < 1e-3, "closure {}", r.ledger_closure());
    }
}
