//! Particle stiffness rig (thesis section 5.5.1): physics the rig must reproduce, each
//! against an independent analytic result, plus the trace format and bad-input handling.

use grainrig::rig::particle::{measure, ParticleRigScene, SpecimenSpec};
use std::f64::consts::PI;
use std::path::Path;

fn scene(text: &str) -> ParticleRigScene {
    ParticleRigScene::from_toml_str(Path::new("test.toml"), text).unwrap()
}

const BASE: &str = r#"
kind = "particle-rig"
[excitation]
frequency_hz = 130.0
plate_amplitude_m = 7e-5
[specimen]
model = "kelvin-voigt"
stiffness_per_particle_n_per_m = 11466.666666666666
loss_factor = 0.53
"#;

/// With a sphere mass m_s the sphere centre moves, and one sphere between the plates has
/// the complex dynamic stiffness K = k*(k* − m_s ω²)/(2k* − m_s ω²), k* = k_c(1 + iη) the
/// contact stiffness (two-contact chain with a mass in the middle; analytic, derived by
/// hand). The rig must measure Re K and Im K / Re K, not the massless values.
#[test]
fn sphere_inertia_matches_the_two_contact_chain() {
    let ms = 2.1e-3; // 15.1 mm sphere at 1170 kg/m³
    let text = BASE.replace(
        "loss_factor = 0.53",
        "loss_factor = 0.53\nsphere_mass_kg = 2.1e-3",
    );
    let mut s = scene(&text);
    s.rig.gravity = false;
    let m = measure(&s, &s.sensors.ideal(), 1).unwrap();
    let w = 2.0 * PI * 130.0;
    let kc = 2.0 * 11466.666666666666;
    let (kr, ki) = (kc, 0.53 * kc);
    // K = k*(k* − a)/(2k* − a), a = m_s ω²  (complex arithmetic by hand)
    let a = ms * w * w;
    let (nr, ni) = (kr * (kr - a) - ki * ki, ki * (kr - a) + kr * ki);
    let (dr, di) = (2.0 * kr - a, 2.0 * ki);
    let den = dr * dr + di * di;
    let (re, im) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
    let k = m.result.stiffness_per_particle_n_per_m;
    let eta = m.result.loss_factor.mean;
    assert!((k / re - 1.0).abs() < 2e-3, "measured {k}, chain {re}");
    assert!((eta / (im / re) - 1.0).abs() < 2e-3, "{eta} vs {}", im / re);
    // and it is visibly different from the massless value (> 1 %)
    assert!((k / 11466.666666666666 - 1.0).abs() > 0.01);
}

/// Coulomb rig friction F_r on the plate adds 4 F_r X per cycle, so the raw loss factor
/// rises by 4 F_r / (π k X) (analytic); the analyst's offset is then subtracted.
#[test]
fn rig_friction_adds_the_coulomb_loss_and_offset_is_subtracted() {
    let mut s = scene(BASE);
    s.rig.rig_friction_n = 0.05;
    s.analysis.loss_factor_offset = 0.034;
    let m = measure(&s, &s.sensors.ideal(), 1).unwrap();
    let k = 3.0 * 11466.666666666666;
    let x = m.result.displacement_amplitude_m;
    let want = 0.53 + 4.0 * 0.05 / (PI * k * x);
    assert!(
        (m.result.loss_factor_raw - want).abs() < 2e-3,
        "{} vs {want}",
        m.result.loss_factor_raw
    );
    assert!((m.result.loss_factor.mean - (m.result.loss_factor_raw - 0.034)).abs() < 1e-12);
}

/// An analyst who believes the moving mass is 72 g when it is 70 g (the thesis's ±2 g)
/// measures k + Δm ω² in total (eq 5-18 with ẍ = −ω²x; analytic).
#[test]
fn wrong_moving_mass_shifts_stiffness_by_delta_m_omega_squared() {
    let mut s = scene(BASE);
    s.analysis.moving_mass_kg = Some(0.072);
    let m = measure(&s, &s.sensors.ideal(), 1).unwrap();
    let w = 2.0 * PI * 130.0;
    let want = 3.0 * 11466.666666666666 + 0.002 * w * w;
    let got = m.result.stiffness_n_per_m.mean;
    assert!((got / want - 1.0).abs() < 1e-3, "{got} vs {want}");
}

/// Hertz spheres: the measured per-sphere stiffness is the tangent stiffness at the
/// pre-compression, 2 E* √(R δ_c) per contact (eq 5-4 differentiated; δ_c = δ0/2), halved for
/// the two contacts in series; eq 5-9 gives 2/3 of it.
#[test]
fn hertz_spheres_give_the_tangent_stiffness_at_the_preload() {
    let s = ParticleRigScene::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("rigs/particle-rig-hertz-0.64mm-44hz.toml"),
    )
    .unwrap();
    let m = measure(&s, &s.sensors.ideal(), 1).unwrap();
    let e_star = 4.96e6 / (1.0 - 0.45f64 * 0.45);
    let kc = 2.0 * e_star * (0.0151 / 2.0 * 0.32e-3f64).sqrt();
    let want = kc / 2.0;
    let k = m.result.stiffness_per_particle_n_per_m;
    assert!((k / want - 1.0).abs() < 5e-3, "{k} vs {want}");
    assert!((m.result.loss_factor.mean / 0.36 - 1.0).abs() < 0.01);
    assert!(
        (m.result.average_stiffness_per_particle_n_per_m / (2.0 / 3.0 * k) - 1.0).abs() < 1e-12
    );
}

/// Table 5.3 validation specimens: the rig recovers the eq 5-19 stiffness
/// k = E A / L (1 + 2 S²) computed here by hand from the specimen dimensions
/// (A = π/4 (D² − d²), S = A / (π (D + d) L)), and the η the specimen was given once the
/// friction the scene puts on the plate guide, 4 F_r / (π k X), is accounted for.
#[test]
fn validation_specimens_recover_eq_5_19_stiffness() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/rig/table_5_3_rig_validation.csv"),
    )
    .unwrap();
    for (line, slug) in text.lines().skip(1).zip(["dc3120", "sorbothane60"]) {
        let v: Vec<&str> = line.split(',').collect();
        let (l, di, d, e, eta): (f64, f64, f64, f64, f64) = (
            v[1].parse::<f64>().unwrap() * 1e-3,
            v[2].parse::<f64>().unwrap() * 1e-3,
            v[3].parse::<f64>().unwrap() * 1e-3,
            v[4].parse::<f64>().unwrap() * 1e6,
            v[6].parse().unwrap(),
        );
        let s = ParticleRigScene::from_file(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("rigs/particle-rig-validation-{slug}.toml")),
        )
        .unwrap();
        assert!(matches!(s.specimen, SpecimenSpec::Cylinder { .. }));
        let a = PI / 4.0 * (d * d - di * di);
        let sf = a / (PI * (d + di) * l);
        let k = e * a / l * (1.0 + 2.0 * sf * sf);
        let m = measure(&s, &s.sensors.ideal(), 1).unwrap();
        let got = m.result.stiffness_per_particle_n_per_m;
        assert!((got / k - 1.0).abs() < 0.01, "{slug}: {got} vs {k}");
        let x = m.result.displacement_amplitude_m;
        let fr = s.rig.rig_friction_n;
        let want_raw = eta + 4.0 * fr / (PI * k * x);
        assert!(
            (m.result.loss_factor_raw - want_raw).abs() < 0.01 * want_raw,
            "{slug}: {} vs {want_raw}",
            m.result.loss_factor_raw
        );
    }
}

/// `grainrig run` with an output directory writes the trace in the bench format.
#[test]
fn trace_is_written_in_the_bench_format() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("rig.toml");
    std::fs::write(&scene, BASE).unwrap();
    let opts = grainrig::rig::scene::RunOptions {
        out_dir: Some(dir.path().join("out")),
        plot_dir: Some(dir.path().join("plots")),
        ..Default::default()
    };
    let rep = grainrig::rig::scene::run_file(&scene, &opts).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("out/rig.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time_s,force_n,disp_m,accel_m_s2"));
    let n = lines.count();
    // 10 cycles (+ 1 for the phase of the first upward crossing) at 130 Hz, 5 kHz
    assert_eq!(n, (11.0f64 / 130.0 * 5000.0).floor() as usize + 1);
    let j = rep.to_json();
    assert_eq!(j["cycles"].as_f64(), Some(10.0));
    assert!(dir.path().join("plots/rig-loop.png").exists());
    assert!(dir.path().join("plots/rig-force-terms.png").exists());
    // the bench reader accepts the file, and the loop analyser on it gives the report's
    // numbers (the trace is written at full precision)
    let t = grainrig::signal::trace::read_csv(
        &dir.path().join("out/rig.csv"),
        &grainrig::signal::trace::ReadOptions::default(),
    )
    .unwrap();
    let s = ParticleRigScene::from_toml_str(Path::new("rig.toml"), BASE).unwrap();
    let sim = grainrig::rig::particle::simulate(&s, &s.sensors, 1).unwrap();
    let o = grainrig::rig::particle::loop_options(&s, &sim.given);
    let r = grainrig::signal::hysteresis::analyse_trace(&t, Path::new("rig.csv"), &o).unwrap();
    let j = rep.to_json();
    assert_eq!(
        j["stiffness_per_particle_n_per_m"].as_f64(),
        Some(r.stiffness_per_particle_n_per_m)
    );
    assert_eq!(j["loss_factor"].as_f64(), Some(r.loss_factor.mean));
}

#[test]
fn bad_scenes_name_the_file_and_field() {
    let cases: [(&str, &str); 5] = [
        (
            "stiffness_per_particle_n_per_m = 11466.666666666666",
            "stiffness_per_particle_n_per_m = -1.0",
        ),
        (
            "frequency_hz = 130.0",
            "frequency_hz = 130.0\nbogus_key = 1",
        ),
        (
            "plate_amplitude_m = 7e-5",
            "plate_amplitude_m = 7e-5\nshaker_amplitude_m = 1e-4",
        ),
        ("model = \"kelvin-voigt\"", "model = \"jelly\""),
        ("frequency_hz = 130.0", "frequency_hz = 3000.0"),
    ];
    for (from, to) in cases {
        let text = BASE.replace(from, to);
        let e = ParticleRigScene::from_toml_str(Path::new("bad.toml"), &text)
            .err()
            .unwrap_or_else(|| panic!("accepted: {to}"));
        let msg = e.to_string();
        assert!(msg.starts_with("bad.toml"), "{msg}");
    }
    let e = ParticleRigScene::from_toml_str(
        Path::new("bad.toml"),
        &BASE.replace("11466.666666666666", "-1.0"),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("stiffness_per_particle_n_per_m"), "{e}");
    let e = ParticleRigScene::from_toml_str(
        Path::new("bad.toml"),
        &BASE.replace(
            "frequency_hz = 130.0",
            "frequency_hz = 130.0\nbogus_key = 1",
        ),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("line") && e.contains("bogus_key"), "{e}");
}

/// An amplitude beyond the pre-compression opens the contacts (force clipped at zero): the
/// report says so, and the stiffness is no longer the one given (the loop is not linear).
#[test]
fn opening_contacts_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("big.toml");
    std::fs::write(
        &scene,
        BASE.replace("plate_amplitude_m = 7e-5", "plate_amplitude_m = 7e-4"),
    )
    .unwrap();
    let rep = grainrig::rig::scene::run_file(&scene, &Default::default()).unwrap();
    let j = rep.to_json();
    let notes = j["notes"].as_array().unwrap();
    assert!(notes
        .iter()
        .any(|n| n.as_str().unwrap().contains("opens the contacts")));
    assert!(j["stiffness_error_fraction"].as_f64().unwrap().abs() > 0.01);
}
