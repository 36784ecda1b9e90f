//! The shaken-container rig on a small bed (short runs): the power-flow analyser on the
//! virtual traces against the DEM's own ledger, ledger closure, the lid option, the shaker
//! mode, and scene errors that name file, line and field.

use grainrig::rig::container;
use grainrig::rig::scene::{run_file, RunOptions};
use std::path::Path;

fn scene(extra_shaking: &str, lid: &str, rig: bool) -> String {
    format!(
        r#"
kind = "container"
time_step_s = 1e-5
[box]
inner_size_m = [0.060, 0.060, 0.040]
lid = "{lid}"
[particles]
count = 30
diameter_m = 0.0151
mass_kg = 0.00211
[particle_particle]
normal_stiffness_n_per_m = 6500.0
shear_stiffness_n_per_m = 4613.0
normal_damping_ratio = 0.200
shear_damping_ratio = 0.168
friction_coefficient = 1.0
[particle_wall]
normal_stiffness_n_per_m = 13000.0
shear_stiffness_n_per_m = 9226.0
normal_damping_ratio = 0.200
shear_damping_ratio = 0.168
friction_coefficient = 1.0
[packing]
seed = 4
growth_steps = 1000
[shaking]
direction = "vertical"
frequency_hz = 50.0
acceleration_amplitude_g = 1.6
duration_s = 0.2
transient_s = 0.04
{extra_shaking}
{}
"#,
        if rig {
            "[rig]\nforce_sensor = { noise_fraction = 0.005, adc_bits = 16 }\naccel_sensor = { noise_fraction = 0.005, adc_bits = 16 }\n"
        } else {
            ""
        }
    )
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Two independent routes to the power delivered to the bed: the FFT power flow of the
/// sampled, noisy, delayed and calibrated transducer/accelerometer traces, and the DEM's
/// per-step Σ wall force · box velocity. They must agree within 2 %; the ledger closes
/// within 0.5 % of the dissipated energy.
#[test]
fn rig_power_agrees_with_ledger_and_ledger_closes() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "s.toml", &scene("", "open", true));
    let text = std::fs::read_to_string(&p).unwrap();
    let s = container::load(&p, &text).unwrap();
    let r = container::run(&s, &Default::default()).unwrap();
    assert!(r.bed_regenerated);
    let pt = &r.points[0];
    assert!(pt.ledger_closure_rel_error < 5e-3, "{pt:?}");
    let d = pt.rig_vs_ledger_rel_diff.unwrap();
    assert!(
        d.abs() < 0.02,
        "rig {:?} vs ledger wall power {}",
        pt.rig_power_w,
        pt.wall_power_w
    );
    assert!(pt.power_w > 0.0 && pt.friction_power_w >= 0.0 && pt.viscous_power_w > 0.0);
    assert!(
        (pt.friction_power_w + pt.viscous_power_w - pt.power_w).abs() < 1e-9 + 1e-6 * pt.power_w
    );
    // The calibration removed the 5 µs force-channel delay, ω·τ = 2π·50·5e-6 rad, plus the
    // empty box's suspension loss, 2ζ·f_n/f = 2·0.01·2/50 rad (analytic, small-angle).
    let cal = pt.calibration_phase_rad.unwrap();
    let expect = 2.0 * std::f64::consts::PI * 50.0 * 5e-6 + 2.0 * 0.01 * 2.0 / 50.0;
    assert!((cal.abs() - expect).abs() < 1e-3, "{cal} vs {expect}");
    // Second run reuses the checkpoint and gives the same numbers (determinism).
    let r2 = container::run(&s, &Default::default()).unwrap();
    assert!(!r2.bed_regenerated);
    assert_eq!(r2.points[0].ledger, pt.ledger);
}

/// No [rig] in the scene: no sensors, no traces, no analyser result (the builder constructs
/// only what the scene names). JSON carries the main keys with units.
#[test]
fn no_rig_no_traces_and_json_keys() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "s.toml", &scene("", "open", false));
    let rep = run_file(&p, &RunOptions::default()).unwrap();
    let j = rep.to_json();
    for k in [
        "power_w",
        "friction_power_w",
        "viscous_power_w",
        "ledger_closure_rel_error",
        "particle_steps_per_s",
        "run_time_s",
    ] {
        assert!(j[k].is_number(), "{k} missing: {j}");
    }
    assert!(j.get("rig_power_w").is_none());
    assert_eq!(j["lid"], "open-topped");
}

/// The lid is lowered onto the settled bed and the report says so; the shaker-driven mode
/// runs and its analyser agrees with the ledger too.
#[test]
fn lid_and_shaker_mode() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "s.toml",
        &scene("mode = \"shaker\"", "lowered", true),
    );
    let text = std::fs::read_to_string(&p).unwrap();
    let s = container::load(&p, &text).unwrap();
    let r = container::run(&s, &Default::default()).unwrap();
    assert!(r.lid.starts_with("lid lowered onto the bed"), "{}", r.lid);
    let pt = &r.points[0];
    assert!(pt.ledger_closure_rel_error < 5e-3);
    assert!(pt.rig_vs_ledger_rel_diff.unwrap().abs() < 0.02, "{pt:?}");
    // the box with a lid is heavier (30 mm Perspex lid)
    assert!(
        r.box_mass_kg
            > container::BoxSpec {
                lid: container::Lid::Open,
                ..s.box_.clone()
            }
            .mass()
    );
}

#[test]
fn bad_scene_names_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let bad = scene("", "open", false).replace("mass_kg = 0.00211", "mass_kg = -1.0");
    let p = write(dir.path(), "bad.toml", &bad);
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("particles.mass_kg") && e.contains("line"),
        "{e}"
    );
    let unknown = scene("", "open", false).replace("count = 30", "count = 30\ncolour = 3");
    let p = write(dir.path(), "unknown.toml", &unknown);
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown.toml") && e.contains("colour"), "{e}");
    let big_dt = scene("", "open", false).replace("time_step_s = 1e-5", "time_step_s = 1e-3");
    let p = write(dir.path(), "dt.toml", &big_dt);
    let e = run_file(&p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("stable limit"), "{e}");
}

/// The library entry for other modules: a scene struct in, results out, over a frequency
/// list from one settled bed (a tiny bed at very low amplitude).
#[test]
fn library_sweep_from_a_scene_struct() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = container::ContainerScene::table_7_1(20, "horizontal", 200.0, 1e-7, dir.path());
    s.box_.inner_size_m = [0.05, 0.05, 0.04];
    s.packing.growth_steps = 1000;
    s.shaking.duration_s = 0.06;
    s.shaking.transient_s = 0.02;
    let pts: Vec<container::ShakePoint> = [200.0, 300.0]
        .iter()
        .map(|&f| container::ShakePoint {
            frequency_hz: f,
            acceleration_amplitude_g: None,
            displacement_amplitude_m: Some(1e-7),
            reference_power_w: None,
            reference_friction_fraction: None,
        })
        .collect();
    let r = container::sweep(&s, &pts, &Default::default()).unwrap();
    assert_eq!(r.len(), 2);
    assert_eq!(r[0].frequency_hz, 200.0);
    for p in &r {
        assert!(p.power_w > 0.0);
        assert!(p.input_power_w > 0.0);
        assert!(p.rig_vs_ledger_rel_diff.is_some());
        assert!(p.ledger_closure_rel_error < 5e-3, "{:?}", p.ledger);
    }
}
