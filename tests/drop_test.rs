//! Drop test (section 5.4): elastic limit against the analytic Hertz impact, the
//! viscoelastic contact's loss against eq 3-19, the Table 5.2 rows beside the thesis, the
//! time-step study (Table 5.1), ledger closure, the camera, and bad scene input.
#![allow(clippy::excessive_precision)]

use grainrig::contact::{Pairing, PronyHertz};
use grainrig::material::prony::{read_relative_terms, PronySeries, PronyTerm};
use grainrig::rig::camera::CameraSpec;
use grainrig::rig::drop::Drop;
use grainrig::rig::scene::{run_file, RunOptions};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn thesis_drop(csv: &str, e0: f64, v: f64) -> Drop {
    let terms = read_relative_terms(&root().join("fixtures/material").join(csv)).unwrap();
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

/// Table 5.2 at 15 °C (Appendix C series, E_0 = 4.6775e9 Pa, the materials module's best
/// E_0 against the 15 °C master curve): the simulated rebound lies within 9 % of the
/// thesis's high-speed-camera experiment in every row (measured: −0.8 %, +8.5 %, −4.1 %,
/// −3.2 %, +0.3 %), closer than the thesis's FE (+8 %, +18 %, +5 %, +6 %, +9 %) in 4 or
/// more of the 5 rows (measured: all 5).
#[test]
fn table_5_2_rows_at_15c_near_experiment() {
    let rows = [
        (1.818, 0.655, 0.707),
        (2.036, 0.668, 0.790),
        (2.160, 0.800, 0.837),
        (2.251, 0.825, 0.871),
        (2.424, 0.855, 0.936),
    ];
    let mut closer = 0;
    for &(v, exp, fe) in &rows {
        let r = thesis_drop("prony_appendix_c_15c.csv", 4.677495475488133e9, v)
            .simulate(1e-6)
            .unwrap();
        let ours = r.rebound_velocity_m_s;
        println!(
            "15 °C, {v} m/s: rebound {ours:.4} m/s (experiment {exp}, thesis FE {fe}); \
             peak deformation {:.3} mm",
            r.peak_overlap_m * 1e3
        );
        assert!((ours / exp - 1.0).abs() < 0.09, "v = {v}: {ours} vs {exp}");
        if (ours - exp).abs() < (fe - exp).abs() {
            closer += 1;
        }
        assert!(r.ledger_closure() < 1e-3);
    }
    assert!(closer >= 4);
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

/// The camera's estimates (pixel 0.15 mm, 1000 fps) agree with the simulation's own
/// velocities within 2 % (impact) and 5 % (rebound).
#[test]
fn camera_estimates_track_simulation() {
    let d = thesis_drop("prony_table_3_1_20c.csv", 3.3025169664537544e9, 2.0);
    let r = d.simulate(1e-6).unwrap();
    let (est, spread) = d.film(&r, &CameraSpec::default()).unwrap();
    assert!((est.impact_velocity_m_s / r.impact_velocity_m_s - 1.0).abs() < 0.02);
    assert!((est.rebound_velocity_m_s / r.rebound_velocity_m_s - 1.0).abs() < 0.05);
    assert!(spread.rebound_velocity_m_s > 0.0);
}

fn write_scene(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn scene_text(diameter: &str, extra: &str) -> String {
    let csv = root().join("fixtures/material/prony_table_3_1_20c.csv");
    format!(
        "kind = \"drop-test\"\n[sphere]\ndiameter_m = {diameter}\nmass_kg = 2.11e-3\n\n[material]\ntemperature_c = 20.0\nprony_csv = \"{}\"\ninstantaneous_modulus_pa = 3.56e9\n\n[impact]\nvelocity_m_s = 2.0\n{extra}",
        csv.display()
    )
}

#[test]
fn scene_runs_and_reports_units() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_scene(dir.path(), "ok.toml", &scene_text("0.0151", ""));
    let rep = run_file(&p, &RunOptions::default()).unwrap().to_json();
    for k in [
        "impact_velocity_m_s",
        "rebound_velocity_m_s",
        "rebound_time_step_error_m_s",
        "run_time_s",
        "energy_ledger_closure",
    ] {
        assert!(rep[k].is_number(), "{k}");
    }
}

#[test]
fn bad_scenes_name_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_scene(dir.path(), "neg.toml", &scene_text("-0.0151", ""));
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("neg.toml") && e.contains("line 3") && e.contains("diameter_m"),
        "{e}"
    );
    let p = write_scene(dir.path(), "unk.toml", &scene_text("0.0151", "speed = 3\n"));
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("unk.toml") && e.contains("speed"), "{e}");
    let p = write_scene(
        dir.path(),
        "dt.toml",
        &scene_text("0.0151", "[integration]\ntime_step_s = 1e-3\n"),
    );
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("stable limit"), "{e}");
    let text = scene_text("0.0151", "").replace("prony_table_3_1_20c.csv", "missing.csv");
    let p = write_scene(dir.path(), "missing.toml", &text);
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.csv"), "{e}");
    let _ = PronyTerm { g: 0.0, tau_s: 1.0 };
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
