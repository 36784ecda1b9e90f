//! The low-amplitude equivalent-solid model (thesis chapter 4) on the thesis's horizontal box:
//! against an independent numpy implementation, the thesis's quoted numbers, Table 4.1 and the
//! PFC rows of Table 6.1.
#![allow(clippy::excessive_precision)] // reference values pasted with full precision

use grainrig::lowamp::scene::{LowampStudy, THESIS_EFFECTIVE_MODULUS_PA};
use grainrig::lowamp::{ModalModel, ModalOptions, ModulusAt, Viscoelastic};
use grainrig::rig::scene::{run_file, RunOptions};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The rig as shipped (material fitted to the DMTA data by grainrig::material).
fn study() -> LowampStudy {
    LowampStudy::from_file(&root().join("rigs/lowamp-horizontal.toml")).unwrap()
}

/// The rig with the thesis's Table 3.1 Prony series (E_0 from scripts/e0_from_dmta.py) in
/// place of the fitted material — the inputs of fixtures/lowamp/scripts/modal_reference.py.
fn prony_study() -> LowampStudy {
    let path = root().join("rigs/lowamp-horizontal.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find("[material]").unwrap();
    let end = text.find("[walton]").unwrap();
    let material = "[material]\nmodel = \"prony\"\n\
        prony = \"../fixtures/lowamp/prony_table_3_1_20c.csv\"\n\
        e0_pa = 3.21501099933404207e9\nreference_temperature_c = 20.0\ntemperature_c = 20.0\n\n";
    let text = format!("{}{}{}", &text[..start], material, &text[end..]);
    LowampStudy::from_text(&path, &text).unwrap()
}

fn model(
    s: &LowampStudy,
) -> ModalModel<grainrig::lowamp::EquivalentSolid<&(dyn Viscoelastic + Send + Sync)>> {
    ModalModel::new(
        s.solid(s.material.as_ref()),
        s.modes.clone(),
        s.modal_options,
    )
    .unwrap()
}

/// Reference: fixtures/lowamp/scripts/modal_reference.py (numpy, independent of the crate),
/// run on the same mode set, Prony series, E0 and box.
#[test]
fn full_model_matches_independent_numpy() {
    let s = prony_study();
    let m = model(&s);
    let e_eff = s
        .solid(s.material.as_ref())
        .medium_at(100.0)
        .youngs_modulus_pa;
    assert!(
        (e_eff / 8.63461868555739784e+04 - 1.0).abs() < 1e-9,
        "{e_eff}"
    );
    let refs = [
        (60.0, 2.32630395733667797e+02, 2.32572897049917941e+02),
        (120.0, 2.34824805578558056e+02, 2.33696898060392300e+02),
        (300.0, 2.95913400246608546e+02, 2.13590825881230273e+02),
        (450.0, 2.32833375111356219e+02, 1.64074990153138344e+02),
    ];
    for (f, ceq, ceq250) in refs {
        let got = m.ceq_n_s_per_m(f, 1e-6);
        assert!((got / ceq - 1.0).abs() < 1e-9, "{f} Hz: {got} vs {ceq}");
        let p250 = m.power_truncated_w(f, 1e-6, 250);
        let c250 = grainrig::lowamp::ceq_from_power(p250, f, 1e-6);
        assert!((c250 / ceq250 - 1.0).abs() < 1e-9, "{f} Hz (250 modes)");
    }
    let fn_ = m.natural_frequencies_hz(100.0);
    assert!((fn_[0] / 6.51338153482525968e+01 - 1.0).abs() < 1e-9);
    assert!((fn_[499] / 3.39857482460902702e+02 - 1.0).abs() < 1e-9);
}

/// Thesis section 4.2.1 / Figure 4.3: E_eff = 88.26 kPa, c ≈ 11 m/s, λ = 110 mm at 100 Hz.
/// With the material fitted to the DMTA data at 20 °C (E' = 4.73 MPa at 100 Hz), φ = 0.60,
/// n = 6 and the Janssen mean pressure the model gives 90.06 kPa (+2.0 %), 11.33 m/s,
/// 0.113 m — asserted at that achieved level. With E' = 4.59 MPa at 100 Hz (the value these
/// inputs need; 21.7 °C on the fitted master curve) 88.26 kPa follows exactly.
#[test]
fn thesis_wave_speed_and_modulus() {
    let s = study();
    let med = s.solid(s.material.as_ref()).medium_at(100.0);
    assert!((med.density_kg_m3 - 702.0).abs() < 1e-9);
    assert!((med.youngs_modulus_pa / THESIS_EFFECTIVE_MODULUS_PA - 1.0).abs() < 0.025);
    assert!((med.wave_speed_m_s / 11.0 - 1.0).abs() < 0.035);
    assert!((med.wavelength_m(100.0) / 0.110 - 1.0).abs() < 0.035);
    // The inverse: the grain modulus that reproduces 88.26 kPa with these inputs, and the
    // thesis's own wave speed √(88.26e3/702) = 11.2128 m/s (rounded "about 11" in the text).
    let e = s.inputs.grain_modulus_for(THESIS_EFFECTIVE_MODULUS_PA);
    let back = s.inputs.medium(e);
    assert!((back.youngs_modulus_pa / THESIS_EFFECTIVE_MODULUS_PA - 1.0).abs() < 1e-12);
    assert!((back.wave_speed_m_s - (88.26e3f64 / 702.0).sqrt()).abs() < 1e-9);
    assert!((back.wavelength_m(100.0) / 0.110 - 1.0).abs() < 0.02);
}

/// Table 4.1: C_eq(high X)/C_eq(low X) measured 0.88–1.03; the modal model is linear, so its
/// ratio is exactly 1 and the power scales exactly with X².
#[test]
fn amplitude_independence_table_4_1() {
    let s = study();
    let m = model(&s);
    let rows =
        std::fs::read_to_string(root().join("fixtures/lowamp/table_4_1_amplitude_ratio.csv"))
            .unwrap();
    let mut measured_range = (f64::INFINITY, f64::NEG_INFINITY);
    for line in rows.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.trim().parse().unwrap()).collect();
        let (f, lo, hi, measured) = (v[0], v[1], v[2], v[3]);
        measured_range = (
            measured_range.0.min(measured),
            measured_range.1.max(measured),
        );
        let ratio = m.ceq_n_s_per_m(f, hi) / m.ceq_n_s_per_m(f, lo);
        assert!((ratio - 1.0).abs() < 1e-12, "{f} Hz: {ratio}");
        let pr = m.power_w(f, hi) / m.power_w(f, lo);
        assert!((pr / (hi / lo).powi(2) - 1.0).abs() < 1e-12);
    }
    // the model's ratio of 1 lies inside the spread the thesis measured (0.88–1.03)
    assert!(
        measured_range.0 <= 1.0 && 1.0 <= measured_range.1,
        "{measured_range:?}"
    );
}

/// Table 6.1 (PFC3D, friction fraction ≈ 0): the modal model agrees within a factor 2 at
/// 120, 150, 300, 350 and 400 Hz; it does not at 200 Hz (×2.8) or 500 Hz (×72, where the
/// PFC power collapses).
#[test]
fn pfc_low_amplitude_rows_within_factor_two() {
    let s = study();
    let m = model(&s);
    let text = std::fs::read_to_string(root().join("fixtures/lowamp/table_6_1_pfc_horizontal.csv"))
        .unwrap();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.trim().parse().unwrap()).collect();
        let (f, x, p, friction) = (v[0], v[1], v[2], v[3]);
        if friction > 0.05 {
            continue;
        }
        let q = m.power_w(f, x) / p;
        let inside = (0.5..=2.0).contains(&q);
        let expect_inside = ![200.0, 500.0].contains(&f);
        assert_eq!(inside, expect_inside, "{f} Hz X = {x}: model/PFC = {q}");
    }
}

/// Frequency dependence matters (Figure 4.8's second curve): freezing the material at 100 Hz
/// changes C_eq, and the excitation-frequency reading of eq 4-10 is a different model.
#[test]
fn constant_material_and_modulus_reading_differ() {
    let s = study();
    let m = model(&s);
    let frozen = grainrig::lowamp::ConstantMaterial::frozen_at(&s.material.as_ref(), 100.0);
    let mc = ModalModel::new(s.solid(frozen), s.modes.clone(), s.modal_options).unwrap();
    // at 100 Hz the frozen material is the same material; elsewhere it differs
    assert!(
        (mc.solid().medium_at(100.0).youngs_modulus_pa
            / m.solid().medium_at(100.0).youngs_modulus_pa
            - 1.0)
            .abs()
            < 1e-12
    );
    let d = (mc.ceq_n_s_per_m(450.0, 1e-6) / m.ceq_n_s_per_m(450.0, 1e-6) - 1.0).abs();
    assert!(d > 0.05, "{d}");
    let mut o = s.modal_options;
    o.modulus_at = ModulusAt::Excitation;
    let me = ModalModel::new(s.solid(s.material.as_ref()), s.modes.clone(), o).unwrap();
    // both readings coincide for a mode excited at the reference frequency only; at 300 Hz
    // they differ
    let r = me.ceq_n_s_per_m(300.0, 1e-6) / m.ceq_n_s_per_m(300.0, 1e-6);
    assert!((r - 1.0).abs() > 1e-3);
    let _ = ModalOptions::default();
}

/// The scene through the CLI dispatch: the JSON carries the promised keys.
#[test]
fn scene_json_keys() {
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    let rep = run_file(&root().join("rigs/lowamp-horizontal.toml"), &opts).unwrap();
    let j = rep.to_json();
    for k in [
        "wave_speed_m_s",
        "effective_modulus_pa",
        "wavelength_m",
        "confining_pressure_pa",
        "packing_fraction",
        "ceq_truncation_relative_error",
        "iteration_residual",
        "run_time_s",
    ] {
        assert!(j[k].is_number(), "{k}");
    }
    let table = j["ceq_table"].as_array().unwrap();
    assert_eq!(table.len(), 91 * 3);
    assert!(table[0]["ceq_n_s_per_m"].is_number());
    assert!(j["iteration_residual"].as_f64().unwrap() < 1e-10);
    let csv = std::fs::read_to_string(dir.path().join("lowamp_ceq.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 91 * 3);
}
