//! The committed fixtures in fixtures/signal/ are written by these generators (closed-form
//! models in tests/signal_common). `GRAINRIG_REGEN_FIXTURES=1 cargo nextest run --test
//! signal_fixtures` rewrites them; otherwise the test proves the files on disk are exactly
//! what the generators produce, and that the analysers recover the exact answers from them.
mod signal_common;
use grainrig::signal::trace::{self, ReadOptions, WavFormat};
use grainrig::signal::{energy, hysteresis, power, Trace};
use signal_common::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const FS: f64 = 5000.0;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/signal")
}

fn keep(t: Trace, cols: &[&str]) -> Trace {
    let mut o = Trace::new(t.time.clone());
    for c in cols {
        o.set_channel(*c, t.channel(c).unwrap().to_vec()).unwrap();
    }
    o
}

/// (file name, trace) for every CSV fixture.
fn generate() -> Vec<(&'static str, Trace)> {
    let n = 2500; // 0.5 s at 5 kHz
    let msd = linear_trace(0.5, 12.0, 1.0e4, &[tone(1e-3, 44.0)], FS, n, 0.0);
    let kv = linear_trace(
        0.070,
        3.0 * 12.6,
        3.0 * 9700.0 + 19_770.0,
        &[tone(1e-4, 44.0)],
        FS,
        n,
        0.0,
    );
    let two = linear_trace(
        1.0,
        20.0,
        0.0,
        &[tone(1e-3, 44.0), tone(0.2e-3, 130.0)],
        FS,
        n,
        0.0,
    );
    let lag = 1f64.to_radians();
    let lagged = linear_trace(1.0, 20.0, 0.0, &[tone(1e-3, 44.0)], FS, n, lag);
    let empty = linear_trace(0.8, 0.0, 0.0, &[tone(1e-3, 44.0)], FS, n, lag);
    // Energy: E_m = P_m t + a_m sin²(ωt) + b_m τ(1 − e^{−t/τ}), 20 s at 500 Hz, 50 Hz ripple.
    let (ne, fse) = (10_000, 500.0);
    let mut en = Trace::uniform(ne, fse);
    for (name, p, a, b) in [
        ("dissipated_friction_j", 0.12, 0.01, 0.5),
        ("dissipated_viscous_j", 0.035, 0.004, 0.2),
    ] {
        let d = (0..ne)
            .map(|i| {
                let t = i as f64 / fse;
                p * t + a * (2.0 * PI * 50.0 * t).sin().powi(2) + b * 0.3 * (1.0 - (-t / 0.3).exp())
            })
            .collect();
        en.set_channel(name, d).unwrap();
    }
    vec![
        (
            "msd_44hz.csv",
            keep(msd, &["force_n", "accel_m_s2", "disp_m"]),
        ),
        (
            "kv_rig_44hz.csv",
            keep(kv, &["force_n", "disp_m", "accel_m_s2"]),
        ),
        (
            "mass_dashpot_44_130hz.csv",
            keep(two, &["force_n", "accel_m_s2"]),
        ),
        (
            "mass_dashpot_lag1deg.csv",
            keep(lagged, &["force_n", "accel_m_s2"]),
        ),
        (
            "empty_container_lag1deg.csv",
            keep(empty, &["force_n", "accel_m_s2"]),
        ),
        ("energy_transient.csv", en),
    ]
}

/// Foreign-format file: Picoscope-like header, time in ms, force in mN, semicolons.
fn foreign(t: &Trace) -> String {
    let mut s = String::from("\"Time (ms)\";\"Force (mN)\";\"Accel (m/s2)\"\n");
    let f = t.channel("force_n").unwrap();
    let a = t.channel("accel_m_s2").unwrap();
    for i in 0..t.len() {
        s.push_str(&format!(
            "{:e};{:e};{:e}\n",
            t.time[i] * 1e3,
            f[i] * 1e3,
            a[i]
        ));
    }
    s
}

#[test]
fn fixtures_are_the_generators_output() {
    let regen = std::env::var_os("GRAINRIG_REGEN_FIXTURES").is_some();
    let g = generate();
    for (name, t) in &g {
        let p = dir().join(name);
        if regen {
            t.write_csv(&p).unwrap();
        }
        let r = trace::read_csv(&p, &ReadOptions::default()).unwrap();
        assert_eq!(&r, t, "{name} differs from its generator");
    }
    let msd = &g[0].1;
    let fp = dir().join("msd_44hz_foreign.csv");
    if regen {
        std::fs::write(&fp, foreign(msd)).unwrap();
        g[1].1
            .write_wav(
                &dir().join("kv_rig_44hz.wav"),
                WavFormat::Int24,
                Some(&[20.0, 2e-4, 20.0]),
            )
            .unwrap();
    }
    assert_eq!(std::fs::read_to_string(&fp).unwrap(), foreign(msd));
}

#[test]
fn analysers_recover_exact_answers_from_fixtures() {
    let rd = |n: &str| trace::read_csv(&dir().join(n), &ReadOptions::default()).unwrap();
    let w = 2.0 * PI * 44.0;
    // msd: P = ½cω²X².
    let r =
        power::analyse_trace(&rd("msd_44hz.csv"), Path::new("msd"), &Default::default()).unwrap();
    assert!(rel(r.power_w, 0.5 * 12.0 * (w * 1e-3).powi(2)) < 1e-3);
    // KV in the rig: k = 29 100 N/m, η = cω/k.
    let o = hysteresis::LoopOptions {
        bias_stiffness_n_per_m: 19_770.0,
        moving_mass_kg: 0.070,
        particles: 3,
        ..Default::default()
    };
    let r = hysteresis::analyse_trace(&rd("kv_rig_44hz.csv"), Path::new("kv"), &o).unwrap();
    assert!(rel(r.stiffness_n_per_m.mean, 29_100.0) < 1e-3);
    assert!(rel(r.loss_factor.mean, 3.0 * 12.6 * w / 29_100.0) < 1e-3);
    // The same trace through WAV (24-bit, scale factors 20 N, 0.2 mm, 20 m/s²): quantised
    // to 2^-23 of full scale, still within 0.1 %.
    let wo = ReadOptions {
        channel_names: Some(vec!["force_n".into(), "disp_m".into(), "accel_m_s2".into()]),
        scale: ReadOptions::parse_scale("force_n=20,disp_m=2e-4,accel_m_s2=20").unwrap(),
        ..Default::default()
    };
    let tw = trace::read(&dir().join("kv_rig_44hz.wav"), &wo).unwrap();
    let r = hysteresis::analyse_trace(&tw, Path::new("kv.wav"), &o).unwrap();
    assert!(rel(r.stiffness_n_per_m.mean, 29_100.0) < 1e-3);
    // Two tones.
    let r = power::analyse_trace(
        &rd("mass_dashpot_44_130hz.csv"),
        Path::new("two"),
        &Default::default(),
    )
    .unwrap();
    let p44 = 0.5 * 20.0 * (w * 1e-3).powi(2);
    let p130 = 0.5 * 20.0 * (2.0 * PI * 130.0 * 0.2e-3f64).powi(2);
    assert!(rel(r.tones[0].power_w, p44) < 1e-3 && rel(r.tones[1].power_w, p130) < 1e-3);
    // Energy.
    let r = energy::analyse_trace(
        &rd("energy_transient.csv"),
        &energy::EnergyOptions {
            frequency_hz: Some(50.0),
            tolerance: 0.001,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(rel(r.total.power_w, 0.155) < 1e-3);
    // Foreign header with mapping and unit scaling (ms → s, mN → N).
    let fo = ReadOptions {
        map: ReadOptions::parse_map("Time (ms)=time_s,Force (mN)=force_n,Accel (m/s2)=accel_m_s2")
            .unwrap(),
        scale: ReadOptions::parse_scale("time_s=1e-3,force_n=1e-3").unwrap(),
        ..Default::default()
    };
    let t = trace::read_csv(&dir().join("msd_44hz_foreign.csv"), &fo).unwrap();
    let r = power::analyse_trace(&t, Path::new("foreign"), &Default::default()).unwrap();
    assert!(rel(r.power_w, 0.5 * 12.0 * (w * 1e-3).powi(2)) < 1e-3);
}
