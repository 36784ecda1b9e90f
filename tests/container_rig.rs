//! The shaken-container rig: one sphere on the floor of the shaken box against the analytic
//! base-excited SDOF (DEM, energy analyser, virtual instruments, calibration); a small bed
//! (short runs) for the power-flow analyser against the DEM's own ledger, ledger closure,
//! the lid and the shaker mode; results independent of the thread count (library sweep and
//! `grainrig run --threads`); scene errors that name file, line and dotted key.

mod common;

use common::scene::{as_container, doc, doc_in, run, run_err, strip_keys};
use grainrig::rig::container::{self, ContainerScene, PointOptions, PointResult, ShakePoint};
use grainrig::scene::{container as loader, RunOptions};
use std::f64::consts::PI;
use std::path::Path;

/// A 30-sphere bed in a 60 × 60 × 40 mm box (Table 7.1 contacts), 50 Hz at 1.6 g.
fn scene(extra_shaking: &str, lid: &str, rig: &str) -> String {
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
cache_dir = "cache"
[shaking]
direction = "vertical"
frequency_hz = 50.0
acceleration_amplitude_g = 1.6
duration_s = 0.2
transient_s = 0.04
{extra_shaking}
{rig}
"#
    )
}

const NOISY_RIG: &str = "[rig]\nforce_sensor = { noise_fraction = 0.005, adc_bits = 16 }\n\
                         accel_sensor = { noise_fraction = 0.005, adc_bits = 16 }\n";

fn load(dir: &Path, name: &str, text: &str) -> ContainerScene {
    loader::load(&doc_in(dir, name, text)).unwrap()
}

fn point(frequency_hz: f64, amplitude_m: f64) -> ShakePoint {
    ShakePoint {
        frequency_hz,
        acceleration_amplitude_g: None,
        displacement_amplitude_m: Some(amplitude_m),
        reference_power_w: None,
        reference_friction_fraction: None,
    }
}

/// Base-excited SDOF (sphere of mass m on the box floor, contact spring k, dashpot
/// c = 2ζ√(mk), box motion X sin ωt; analytic): relative motion z = Xω²/(ω_n² − ω² + 2iζω_nω),
/// mean dissipated power P = ½ c ω² |z|².
fn sdof_power_w(m: f64, k: f64, zeta: f64, f: f64, x: f64) -> f64 {
    let (w, wn) = (2.0 * PI * f, (k / m).sqrt());
    let c = 2.0 * zeta * (m * k).sqrt();
    let z2 = (x * w * w).powi(2) / ((wn * wn - w * w).powi(2) + (2.0 * zeta * wn * w).powi(2));
    0.5 * c * w * w * z2
}

/// The virtual acquisition's transfer function for the power at f (analytic): each sample
/// is the mean over its interval 1/fs on both channels (the boxcar multiplies each amplitude
/// by sinc(πf/fs), the power by its square), and the force channel's delay τ is a linear
/// interpolation between samples, H = (1 − α) + α e^{−iωΔ}, α = τ fs, Δ = 1/fs, whose phase
/// the calibration removes and whose magnitude |H| stays in the power. Returns (power
/// factor sinc²·|H|, arg H).
fn acquisition(f: f64, fs: f64, tau: f64) -> (f64, f64) {
    let x = PI * f / fs;
    let sinc2 = (x.sin() / x).powi(2);
    let (a, wd) = (tau * fs, 2.0 * PI * f / fs);
    let (re, im) = (1.0 - a + a * wd.cos(), a * wd.sin());
    (sinc2 * re.hypot(im), im.atan2(re))
}

/// One sphere resting on the floor of the vertically shaken box is a base-excited SDOF:
/// the particle–wall spring k = 13 000 N/m and dashpot ζ = 0.2 (Table 7.1) on m = 2.11 g
/// (f_n = 395 Hz). At X = 1e-7 m the relative motion (≤ 2.5e-7 m at resonance) stays far
/// inside the static overlap mg/k = 1.6e-6 m, so the contact never opens, and the DEM must
/// dissipate the closed-form P(f) at every point of the sweep.
///
/// Measured (Δt = 1e-5 s): P(Δt) is off by −0.02 % (50 Hz) … +1.4 % (600 Hz), first order
/// in Δt (the explicit dashpot sees the half-step velocity, an extra stiffness c ω² Δt/2);
/// the Richardson value 2P(Δt/2) − P(Δt) agrees within 1.3e-4 (second order: 3.1e-5 one
/// halving further). The reported halving difference `power_dt_error_w` is therefore half
/// the error of P(Δt) (ratio 1.97–2.21).
///
/// The rig (ideal sensors, 5 kHz, 5 µs force delay, calibration): the empty-box calibration
/// removes φ = arg H + atan(2ζ_s r/(1 − r²)), r = f_s/f (suspension f_s = 2 Hz, ζ_s = 0.01):
/// within 2.3e-7 rad at every point, and at 50 Hz within 1e-5 rad of the ideal-delay form
/// ωτ + atan(2ζ_s r/(1 − r²)) (arg H differs from ωτ by 1e-6 rad there, by 8.6 % at
/// 600 Hz). The rig's power is the walls' power times the acquisition's power factor within
/// 1.0e-3 where the bed's dissipation is resolvable (≥ 250 Hz); at 50 and 100 Hz it is below
/// 1e-5 of the apparent power and not asserted.
#[test]
fn one_sphere_on_the_floor_is_the_base_excited_sdof() {
    let dir = common::scratch();
    let mut s = ContainerScene::table_7_1(1, "vertical", 100.0, 1e-7, dir.path());
    s.box_.inner_size_m = [0.05, 0.05, 0.04];
    s.packing.growth_steps = 1000;
    // Bed preparation ends (without local damping) once the kinetic energy is below
    // tolerance × m·g·d; the default 1e-6 leaves an oscillation of up to √(2·1e-6·m·g·d/k) =
    // 2.2e-7 m on the wall spring, whose 3e-10 J would swamp the 1e-11 W this test measures
    // (closure 0.19 at 100 Hz). At 1e-12 the sphere is at rest to 2e-10 m.
    s.packing.compaction.kinetic_tolerance = 1e-12;
    s.shaking.duration_s = 0.2;
    s.shaking.transient_s = 0.04;
    s.shaking.frequency_hz = None;
    s.shaking.points = [50.0, 100.0, 250.0, 400.0, 600.0]
        .iter()
        .map(|&f| point(f, 1e-7))
        .collect();
    let (m, k, zeta, x) = (0.00211, 13000.0, 0.2, 1e-7);
    let prep = container::prepare(&s).unwrap();
    // the sphere rests on the floor: its top at 2R − mg/k (static overlap, analytic)
    let top = 0.0151 - m * 9.81 / k;
    assert!(
        (prep.bed.bed_top_m - top).abs() < 1e-8,
        "{} vs {top}",
        prep.bed.bed_top_m
    );
    let r = container::run(&s, &PointOptions::default(), true).unwrap();
    assert_eq!(r.points.len(), 5);
    let rig = s.rig.clone().unwrap();
    let (fs, tau) = (rig.sample_rate_hz, rig.force_delay_s);
    for p in &r.points {
        let f = p.frequency_hz;
        let want = sdof_power_w(m, k, zeta, f, x);
        let h = p.halved_dt.as_ref().unwrap();
        let richardson = 2.0 * h.power_w - p.power_w;
        println!(
            "{f} Hz: P analytic {want:.6e} W; DEM {:+.2e}, Richardson {:+.2e}; halving \
             estimate {:.2e} of an actual {:.2e}",
            p.power_w / want - 1.0,
            richardson / want - 1.0,
            h.power_dt_error_w / want,
            (p.power_w - want).abs() / want
        );
        assert!(
            (p.power_w / want - 1.0).abs() < 0.02,
            "{f} Hz: {} vs {want}",
            p.power_w
        );
        assert!(
            (richardson / want - 1.0).abs() < 5e-4,
            "{f} Hz: {richardson} vs {want}"
        );
        assert!(
            (p.power_w - want).abs() <= 2.5 * h.power_dt_error_w,
            "{f} Hz"
        );
        // the walls deliver what the contact dissipates, and the ledger closes (measured
        // 1.3e-3 at 100 Hz, ≤ 6e-5 above; at 50 Hz only 5e-14 J is dissipated in the run and
        // the residual, 1e-14 J, is of that order, so the relative closure is not asserted)
        assert!((p.input_power_w / p.power_w - 1.0).abs() < 1e-3, "{f} Hz");
        if f >= 100.0 {
            assert!(
                p.ledger_closure_rel_error < 5e-3,
                "{f} Hz: {}",
                p.ledger_closure_rel_error
            );
        }
        // the calibration (reported with the sign of a lag: negative; compared in magnitude)
        let rs = rig.suspension_frequency_hz / f;
        let suspension = (2.0 * rig.suspension_damping_ratio * rs / (1.0 - rs * rs)).atan();
        let (factor, arg_h) = acquisition(f, fs, tau);
        let cal = p.calibration_phase_rad.unwrap();
        assert!(
            (cal.abs() - (arg_h + suspension)).abs() < 1e-6,
            "{f} Hz: {cal}"
        );
        if f == 50.0 {
            let ideal = 2.0 * PI * f * tau + suspension;
            assert!((cal.abs() - ideal).abs() < 1e-5, "{cal} vs {ideal}");
        }
        if f >= 250.0 {
            let got = p.rig_power_w.unwrap() / (p.wall_power_w * factor) - 1.0;
            assert!(
                got.abs() < 3e-3,
                "{f} Hz: rig / (walls × {factor}) − 1 = {got}"
            );
        }
    }
}

/// Two independent routes to the power delivered to the bed: the FFT power flow of the
/// sampled, noisy (0.5 %), quantised (16 bit), delayed and calibrated transducer and
/// accelerometer traces, and the DEM's per-step Σ wall force · box velocity. They agree
/// within 2 % (measured −1.0 %; the acquisition's power factor is 0.9996 at 50 Hz) and within
/// the rig's reported uncertainty; the ledger closes within 0.5 % of the dissipated energy. A second run reuses
/// the settled bed's checkpoint and gives the same ledger bit for bit.
#[test]
fn rig_power_agrees_with_ledger_and_ledger_closes() {
    let dir = common::scratch();
    let s = load(dir.path(), "s.toml", &scene("", "open", NOISY_RIG));
    let r = container::run(&s, &PointOptions::default(), false).unwrap();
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
    // the rig's own 95 % uncertainty (noise) covers its difference from the ledger
    // (measured: −1.0 % against ±15 %)
    let (rig, u) = (pt.rig_power_w.unwrap(), pt.rig_power_w_uncertainty.unwrap());
    assert!(
        (rig - pt.wall_power_w).abs() <= u,
        "{rig} ± {u} vs {}",
        pt.wall_power_w
    );
    let r2 = container::run(&s, &PointOptions::default(), false).unwrap();
    assert!(!r2.bed_regenerated);
    assert_eq!(r2.points[0].ledger, pt.ledger);
}

/// No [rig] in the scene: no sensors, no traces, no analyser result (the builder constructs
/// only what the scene names). The JSON `grainrig run --json` prints carries the main keys
/// with units under `points` (one per operating point); the rig's keys are null.
#[test]
fn no_rig_no_traces_and_json_keys() {
    let dir = common::scratch();
    let d = doc_in(
        dir.path(),
        "s.toml",
        &scene("", "open", "").replace("duration_s = 0.2", "duration_s = 0.08"),
    );
    let o = run(&d, &RunOptions::default());
    let j = o.report.to_json();
    let p = &j["points"][0];
    for k in [
        "power_w",
        "power_w_uncertainty",
        "friction_power_w",
        "viscous_power_w",
        "ledger_closure_rel_error",
        "particle_steps_per_s",
        "run_time_s",
    ] {
        assert!(p[k].is_number(), "{k} missing: {j}");
    }
    assert_eq!(j["points"].as_array().unwrap().len(), 1);
    assert!(j["run_time_s"].is_number());
    assert!(p["rig_power_w"].is_null());
    assert_eq!(j["lid"], "open-topped");
    let r = as_container(o);
    assert!(r.points[0].rig_power_w.is_none() && r.points[0].files_written.is_empty());
}

/// The lid is lowered onto the settled bed and the report says so; the shaker-driven mode
/// runs and its analyser agrees with the ledger too. The box mass is the Perspex walls'
/// volume × 1190 kg/m³ (geometry by hand): open box ρ[(x+2t)(y+2t)(z+t) − xyz], and the
/// lid adds ρ(x+2t)(y+2t)t.
#[test]
fn lid_and_shaker_mode() {
    let dir = common::scratch();
    let s = load(
        dir.path(),
        "s.toml",
        &scene("mode = \"shaker\"", "lowered", NOISY_RIG),
    );
    let r = container::run(&s, &PointOptions::default(), false).unwrap();
    assert!(
        r.lid
            .starts_with("lid lowered to the box height z = 0.0400 m"),
        "{}",
        r.lid
    );
    // prepared under the lid: every sphere top below it (bed preparation step 5)
    assert!(
        r.bed.top_m <= 0.040 + 1e-4 && r.bed.lid_gap_m.is_some(),
        "{:?}",
        r.bed
    );
    let pt = &r.points[0];
    assert!(pt.ledger_closure_rel_error < 5e-3);
    assert!(pt.rig_vs_ledger_rel_diff.unwrap().abs() < 0.02, "{pt:?}");
    let (x, y, z, t, rho) = (0.060, 0.060, 0.040, 0.030, 1190.0);
    let open = rho * ((x + 2.0 * t) * (y + 2.0 * t) * (z + t) - x * y * z);
    let lid = rho * (x + 2.0 * t) * (y + 2.0 * t) * t;
    assert!(
        (r.box_mass_kg - (open + lid)).abs() < 1e-12,
        "{}",
        r.box_mass_kg
    );
    let open_box = container::BoxSpec {
        lid: container::Lid::Open,
        ..s.box_.clone()
    };
    assert!((open_box.mass() - open).abs() < 1e-12);
}

/// Scene errors name the file, the line and the dotted key, section-aware: `[box]` and
/// `[particles]` both have a `mass_kg`, and the error points at the particles' line.
#[test]
fn bad_scene_names_file_line_and_field() {
    let dir = common::scratch();
    let with_box_mass =
        scene("", "open", "").replace("lid = \"open\"", "lid = \"open\"\nmass_kg = 2.5");
    let bad = with_box_mass.replace("mass_kg = 0.00211", "mass_kg = -1.0");
    let d = doc_in(dir.path(), "bad.toml", &bad);
    let e = common::input_err(loader::load(&d).unwrap_err());
    assert!(e.file.ends_with("bad.toml"), "{e}");
    assert_eq!(e.field.as_deref(), Some("particles.mass_kg"), "{e}");
    let line = bad.lines().position(|l| l == "mass_kg = -1.0").unwrap() + 1;
    assert_eq!(e.line, Some(line), "{e}");
    let unknown = scene("", "open", "").replace("count = 30", "count = 30\ncolour = 3");
    let e =
        common::input_err(loader::load(&doc_in(dir.path(), "unknown.toml", &unknown)).unwrap_err());
    assert!(e.file.ends_with("unknown.toml"), "{e}");
    assert_eq!(e.field.as_deref(), Some("particles.colour"), "{e}");
    let line = unknown.lines().position(|l| l == "colour = 3").unwrap() + 1;
    assert_eq!(e.line, Some(line), "{e}");
    // a --set override that breaks the scene is named as the override
    let mut d = doc(&dir.path().join("set.toml"), &scene("", "open", ""));
    d.set("shaking.duration_s", "-0.2").unwrap();
    let e = run_err(&d);
    assert_eq!(e.field.as_deref(), Some("shaking.duration_s"), "{e}");
    assert!(
        e.to_string().contains("--set shaking.duration_s=-0.2"),
        "{e}"
    );
    // a time step above the stable limit is refused with the limit named
    let big_dt = scene("", "open", "").replace("time_step_s = 1e-5", "time_step_s = 1e-3");
    let e = grainrig::scene::run(
        &doc_in(dir.path(), "dt.toml", &big_dt),
        &RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("stable limit"), "{e}");
}

/// A shaking window too short for the rig's power-flow uncertainty (two whole drive cycles
/// after the transient, `signal::power`) is refused before the bed is packed, naming the
/// file, the line and the field and the shortest duration that works: 0.07 s with 0.04 s of
/// transient leaves 1.5 cycles at 50 Hz, so at least 0.04 + 2/50 = 0.08 s. Exactly two cycles
/// (0.08 s) is accepted and reports a finite uncertainty. A scene without a rig has no
/// power-flow uncertainty and is not refused.
#[test]
fn a_window_too_short_for_the_uncertainty_is_refused_before_packing() {
    let dir = common::scratch();
    let short = scene("", "open", "[rig]").replace("duration_s = 0.2", "duration_s = 0.07");
    let e = run_err(&doc_in(dir.path(), "short.toml", &short));
    assert!(e.file.ends_with("short.toml"), "{e}");
    assert_eq!(e.field.as_deref(), Some("shaking.duration_s"), "{e}");
    let line = short
        .lines()
        .position(|l| l == "duration_s = 0.07")
        .unwrap()
        + 1;
    assert_eq!(e.line, Some(line), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("1.50 cycles") && msg.contains("at least 0.0800 s"),
        "{msg}"
    );
    assert!(
        !dir.path().join("cache").exists(),
        "the bed was packed before the refusal"
    );
    let exact = scene("", "open", "[rig]").replace("duration_s = 0.2", "duration_s = 0.08");
    let r = as_container(run(
        &doc_in(dir.path(), "exact.toml", &exact),
        &RunOptions::default(),
    ));
    assert!(r.points[0]
        .rig_power_w_uncertainty
        .is_some_and(f64::is_finite));
    let no_rig = scene("", "open", "").replace("duration_s = 0.2", "duration_s = 0.07");
    let r = grainrig::scene::run(
        &doc_in(dir.path(), "no-rig.toml", &no_rig),
        &RunOptions::default(),
    );
    assert!(r.is_ok(), "{:?}", r.err());
}

/// A point's result without its wall-clock fields, as JSON (finite floats serialise
/// exactly, so equal JSON is bit-identical numbers).
fn without_times(p: &PointResult) -> serde_json::Value {
    let mut v = serde_json::to_value(p).unwrap();
    strip_keys(&mut v, &["run_time_s", "particle_steps_per_s"]);
    v
}

fn on_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

/// The container rig runs several operating points in parallel (`sweep`, and `run` on a
/// scene with several points); each point is deterministic, so one and two worker threads
/// give bit-identical results (every field but the wall-clock ones).
#[test]
fn sweep_and_run_are_bit_identical_on_one_and_two_threads() {
    let dir = common::scratch();
    let pts = "[[shaking.points]]\nfrequency_hz = 50.0\nacceleration_amplitude_g = 1.6\n\
               [[shaking.points]]\nfrequency_hz = 90.0\nacceleration_amplitude_g = 1.2\n";
    let text = scene("", "open", "[rig]\n")
        .replace("frequency_hz = 50.0\nacceleration_amplitude_g = 1.6\n", "")
        .replace("duration_s = 0.2", "duration_s = 0.06")
        .replace("transient_s = 0.04", "transient_s = 0.02")
        + pts;
    let s = load(dir.path(), "s.toml", &text);
    container::prepare(&s).unwrap(); // pack once: every run below reads the checkpoint
    let list = vec![point(60.0, 1e-4), point(120.0, 2e-5), point(200.0, 5e-6)];
    let o = PointOptions::default();
    let one = on_threads(1, || container::sweep(&s, &list, &o).unwrap());
    let two = on_threads(2, || container::sweep(&s, &list, &o).unwrap());
    assert_eq!(one.len(), 3);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(
            without_times(a),
            without_times(b),
            "sweep at {} Hz",
            a.frequency_hz
        );
    }
    assert_eq!(one[1].frequency_hz, 120.0);
    let one = on_threads(1, || container::run(&s, &o, false).unwrap());
    let two = on_threads(2, || container::run(&s, &o, false).unwrap());
    assert_eq!(one.points.len(), 2);
    for (a, b) in one.points.iter().zip(&two.points) {
        assert_eq!(
            without_times(a),
            without_times(b),
            "run at {} Hz",
            a.frequency_hz
        );
    }
}

/// `grainrig run --threads 1` and `--threads 2` on a two-point scene print the same JSON
/// apart from the run times.
#[test]
fn cli_threads_do_not_change_the_json() {
    let dir = common::scratch();
    let pts = "[[shaking.points]]\nfrequency_hz = 50.0\nacceleration_amplitude_g = 1.6\n\
               [[shaking.points]]\nfrequency_hz = 90.0\nacceleration_amplitude_g = 1.2\n";
    let text = scene("", "open", "")
        .replace("frequency_hz = 50.0\nacceleration_amplitude_g = 1.6\n", "")
        .replace("duration_s = 0.2", "duration_s = 0.05")
        .replace("transient_s = 0.04", "transient_s = 0.01")
        + pts;
    let p = common::write(dir.path(), "two.toml", &text);
    // pack the bed once so both runs read the same checkpoint
    container::prepare(&loader::load(&doc(&p, &text)).unwrap()).unwrap();
    let path = p.to_str().unwrap();
    let mut a = common::grainrig_json(&["run", path, "--json", "--threads", "1"]);
    let mut b = common::grainrig_json(&["run", path, "--json", "--threads", "2"]);
    assert_eq!(a["points"].as_array().unwrap().len(), 2, "{a}");
    assert_eq!(a["bed_regenerated"], false);
    for v in [&mut a, &mut b] {
        strip_keys(v, &["run_time_s", "particle_steps_per_s"]);
    }
    assert_eq!(a, b);
}
