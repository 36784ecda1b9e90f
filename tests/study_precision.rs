//! Work–precision tables (`grainrig precision`, `study::precision`): errors against a fine
//! reference, checked where the error's order is known analytically, and the command's
//! table, JSON, figure and errors.

use grainrig::study::analytic::Analytic;
use grainrig::study::precision::work_precision;
use std::process::{Command, Output};

fn grainrig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn midpoint_quadrature_error_falls_as_one_over_m_squared() {
    // analytic:damper with a Coulomb element: the midpoint rule integrates F|v| over a period
    // with an O(1/M²) error (|cos| has kinks at the zero crossings), so doubling M divides
    // the error by about 4. The same M mod 4 throughout (M ≡ 2 puts each kink on a node) so
    // the error constant does not jump between points.
    let exp = Analytic::new(
        "damper",
        &[
            ("friction_force_n".into(), "0.3".into()),
            ("damping_n_s_per_m".into(), "0".into()),
        ],
    )
    .unwrap();
    let keys = vec!["quadrature_steps".to_string()];
    let ms = [50.0, 102.0, 202.0, 402.0];
    let points: Vec<Vec<f64>> = ms.iter().map(|m| vec![*m]).collect();
    let wp = work_precision(
        "midpoint",
        &exp,
        &keys,
        &points,
        &[("quadrature_steps".into(), 0.0)], // 0 = the closed form 4 F X per cycle
        &["power_w".to_string()],
        1e-4,
        |_, _| {},
    )
    .unwrap();
    let errs: Vec<f64> = wp.rows.iter().map(|r| r.outputs[0].rel_error).collect();
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.3..4.5).contains(&ratio),
            "errors {errs:?}: ratio {ratio}"
        );
    }
    // the error is measured against the closed form, so it is the real error. Bound: on the
    // smooth cells the midpoint rule errs by at most h³/24·max|f''| each (h = 2π/M, f = |cos|,
    // |f''| ≤ 1): 2π h²/24 in all; on the two cells holding a kink (f' jumps by 2) by at most
    // h²·2/8 each. Relative to the exact 4: (π³/12 + π²/2)/M² = 7.52/M² (measured: 3.3/M²).
    for (m, e) in ms.iter().zip(&errs) {
        let pi = std::f64::consts::PI;
        let bound = (pi.powi(3) / 12.0 + pi * pi / 2.0) / (m * m);
        assert!(*e > 0.0 && *e < bound, "M = {m}: {e} vs bound {bound}");
    }
    // recommendation: the cheapest point within 1e-4 (here: the first M meeting it)
    let rec = wp.recommended.expect("a point meets 1e-4");
    assert!(errs[rec] <= 1e-4);
    assert!(errs[..rec].iter().all(|e| *e > 1e-4) || rec == 0);
}

#[test]
fn power_analyser_error_against_record_length_on_the_command_line() {
    // The clean synthetic record's exact power is ½ c ω² X² (analytic:power-trace); the
    // reference (1000 cycles) agrees with it to 1e-12, so the table's errors are the
    // analyser's own.
    let dir = tempfile::tempdir().unwrap();
    let out = grainrig(&[
        "precision",
        "analytic:power-trace",
        "--vary",
        "record_cycles=5,20,80",
        "--reference",
        "record_cycles=1000",
        "--output",
        "power_w",
        "--json",
        "--quiet",
        "--plot-dir",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let w = 2.0 * std::f64::consts::PI * 50.0;
    let x = 1.6 * 9.80665 / (w * w);
    let exact = 0.5 * 88.0 * w * w * x * x;
    let reference = v["reference"]["outputs"][0][1].as_f64().unwrap();
    assert!(
        ((reference - exact) / exact).abs() < 1e-12,
        "{reference} vs {exact}"
    );
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        let val = r["outputs"][0]["value"].as_f64().unwrap();
        let rel = r["outputs"][0]["rel_error"].as_f64().unwrap();
        assert!(((val - reference).abs() / reference - rel).abs() < 1e-15);
        assert!(r["run_time_s"].as_f64().unwrap() >= 0.0);
    }
    // longer records are no worse: 80 cycles within 1e-9, 5 cycles visibly off (leakage of
    // the detected tone's frequency estimate on a short record)
    let rel = |i: usize| rows[i]["outputs"][0]["rel_error"].as_f64().unwrap();
    assert!(rel(2) < 1e-9 && rel(0) > rel(2), "{} {}", rel(0), rel(2));
    let files = v["files_written"].as_array().unwrap();
    assert_eq!(files.len(), 1);
    let png = std::path::Path::new(files[0].as_str().unwrap());
    assert!(png.exists() && std::fs::metadata(png).unwrap().len() > 1000);
    assert!(!String::from_utf8_lossy(&out.stdout).contains("null"));
}

#[test]
fn unknown_output_and_bad_reference_are_one_clear_error() {
    let out = grainrig(&[
        "precision",
        "analytic:power-trace",
        "--vary",
        "record_cycles=5,20",
        "--reference",
        "record_cycles=1000",
        "--output",
        "power",
    ]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("--output power") && e.contains("power_w"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    let out = grainrig(&[
        "precision",
        "analytic:power-trace",
        "--vary",
        "record_cycles=5,20",
        "--reference",
        "record_cycle=1000",
        "--output",
        "power_w",
    ]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("record_cycle") && e.contains("record_cycles"),
        "{e}"
    );
}

#[test]
fn particle_rig_step_error_is_fourth_order() {
    // The rig integrates with classical RK4 (4th order): halving ω_max Δt (integration.omega_dt)
    // divides the stiffness error by at least about 16 once in the asymptotic range. Ideal sensors so
    // the step error is not hidden under noise; reference at omega_dt = 0.025.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("rig.toml");
    std::fs::write(
        &scene,
        r#"kind = "particle-rig"
title = "RK4 order"
[excitation]
frequency_hz = 44.0
plate_amplitude_m = 1.0e-4
ramp_cycles = 1.0
settle_cycles = 1.0
cycles = 4.0
[rig]
moving_mass_kg = 0.070
bias_spring_n_per_m = 19770.0
precompression_m = 6.4e-4
stinger_stiffness_n_per_m = 1.26e7
stinger_damping_ratio = 0.05
[specimen]
model = "kelvin-voigt"
count = 3
stiffness_per_particle_n_per_m = 9666.666666666666
loss_factor = 0.36
[integration]
omega_dt = 0.2
[sensors]
sample_rate_hz = 5000.0
force = { noise_fraction = 0.0 }
disp = { noise_fraction = 0.0 }
accel = { noise_fraction = 0.0 }
"#,
    )
    .unwrap();
    let out = grainrig(&[
        "precision",
        scene.to_str().unwrap(),
        "--vary",
        "integration.omega_dt=1.6,0.8,0.4",
        "--reference",
        "integration.omega_dt=0.025",
        "--output",
        "stiffness_per_particle_n_per_m",
        "--json",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let errs: Vec<f64> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["outputs"][0]["abs_error"].as_f64().unwrap())
        .collect();
    let (r1, r2) = (errs[0] / errs[1], errs[1] / errs[2]);
    assert!(errs[2] > 0.0, "{errs:?}");
    // at least fourth order: ≥ 16 per halving asymptotically (12 allows for the whole-step
    // rounding of the sub-step count); measured 47 and 36 — the steady-state error of this
    // smooth forced response falls faster than the local-error bound
    assert!(r1 > 12.0 && r2 > 12.0, "errors {errs:?}: ratios {r1} {r2}");
}

#[test]
fn a_refused_point_is_a_row_saying_why() {
    // 100 Hz sampling of a 50 Hz tone is refused by the experiment (below 4 × f): that row
    // says so and the table goes on; the recommendation ignores it.
    let exp = Analytic::new("power-trace", &[]).unwrap();
    let wp = work_precision(
        "sample rate",
        &exp,
        &["sample_rate_hz".to_string()],
        &[vec![100.0], vec![10_000.0]],
        &[("sample_rate_hz".into(), 20_000.0)],
        &["power_w".to_string()],
        1e-2,
        |_, _| {},
    )
    .unwrap();
    let why = wp.rows[0].failed.as_deref().expect("refused");
    assert!(why.contains("below 4"), "{why}");
    assert!(wp.rows[0].outputs.is_empty());
    assert!(wp.rows[1].failed.is_none());
    assert_eq!(wp.recommended, Some(1));
    assert!(wp.to_text().contains("failed: "), "{}", wp.to_text());
}
