//! Prony fit to the 20 °C master curve of the Appendix A data, the thesis's own series
//! (Table 3.1, Appendix C) with their best E_0, the nomogram example of section 3.3.2 and
//! the Kelvin–Voigt equivalent (eq 6-18, 6-24).

// Reference values are pasted with the full 17 digits the reference script prints.
#![allow(clippy::excessive_precision)]

use grainrig::material::analysis::{fit_material, MasterOptions, TermChoice};
use grainrig::material::artefacts::{detect, ArtefactRule};
use grainrig::material::dmta::DmtaData;
use grainrig::material::fit::{best_e0, FitData, PronyFitOptions};
use grainrig::material::master::MasterCurve;
use grainrig::material::model::MaterialModel;
use grainrig::material::models::{band_error, KelvinVoigt, Viscoelastic};
use grainrig::material::prony::read_relative_terms;
use grainrig::material::tts::{celsius_to_kelvin, ShiftLaw, Wlf};
use std::f64::consts::PI;
use std::path::Path;

const FIX: &str = "fixtures/material";

fn data() -> DmtaData {
    DmtaData::read_csv(&Path::new(FIX).join("dmta_blue_elastomer.csv")).unwrap()
}

fn fitted(terms: usize) -> grainrig::material::analysis::MaterialFit {
    fit_material(
        &data(),
        &MasterOptions::default(),
        TermChoice::Fixed(terms),
        &PronyFitOptions::default(),
    )
    .unwrap()
}

#[test]
fn twenty_terms_meet_the_targets_and_beat_table_3_1() {
    let mf = fitted(20);
    let e = mf.fit.errors;
    assert!(e.rms_log10_storage <= 0.04, "{e:?}");
    assert!(e.rms_tan_delta <= 0.07, "{e:?}");
    // Table 3.1 on the same (artefact-free, 20 °C) master curve with its best E_0.
    let fd = FitData::from_master(&mf.analysis.curve).unwrap();
    let t31 = read_relative_terms(&Path::new(FIX).join("prony_table_3_1_20c.csv")).unwrap();
    let c = best_e0(&t31, &fd).unwrap();
    assert!(
        e.rms_log10_storage < c.errors.rms_log10_storage,
        "{:?}",
        c.errors
    );
    assert!(e.rms_tan_delta < c.errors.rms_tan_delta, "{:?}", c.errors);
    // Our series respects eq 3-22 and is positive.
    assert!(mf.fit.series.weight_sum() <= 1.0 && mf.fit.series.e_inf() > 0.0);
}

#[test]
fn auto_n_picks_the_fewest_terms_meeting_the_targets() {
    let mf = fit_material(
        &data(),
        &MasterOptions::default(),
        TermChoice::Auto {
            target_log10_storage: 0.04,
            target_tan_delta: 0.07,
            max_terms: 40,
        },
        &PronyFitOptions::default(),
    )
    .unwrap();
    let auto = mf.auto.unwrap();
    assert!(auto.met);
    let n = mf.fit.terms;
    assert!(n <= 20, "needed {n} terms");
    // Every smaller N misses at least one target.
    for t in &auto.tried[..auto.tried.len() - 1] {
        assert!(t.1 > 0.04 || t.2 > 0.07, "{t:?}");
    }
}

#[test]
fn best_e0_of_thesis_series_matches_numpy() {
    // Reference: fixtures/material/reference_values.py (given WLF, vertical shift, the
    // 26.4558 Hz channel excluded, every other point kept).
    let d = data();
    let mut rule = ArtefactRule::keep_all();
    rule.exclude_frequencies_hz.push(26.4558);
    let art = detect(&d, &rule, None, 293.15).unwrap();
    let law = ShiftLaw::Wlf(Wlf::blue_elastomer());
    for (file, t_c, e0, rms_e, rms_t) in [
        (
            "prony_table_3_1_20c.csv",
            20.0,
            3.58922197872693253e+09,
            7.34407907306095648e-02,
            1.06215647386112513e-01,
        ),
        (
            "prony_appendix_c_15c.csv",
            15.0,
            5.01805148604940224e+09,
            5.31991462312833494e-02,
            9.21582275823478458e-02,
        ),
    ] {
        let mc = MasterCurve::build(&d, &law, celsius_to_kelvin(t_c), true, &art.excluded).unwrap();
        let fd = FitData::from_master(&mc).unwrap();
        let terms = read_relative_terms(&Path::new(FIX).join(file)).unwrap();
        let c = best_e0(&terms, &fd).unwrap();
        assert!(
            (c.series.e0() - e0).abs() < 1e-9 * e0,
            "{file}: {}",
            c.series.e0()
        );
        assert!((c.errors.rms_log10_storage - rms_e).abs() < 1e-9);
        assert!((c.errors.rms_tan_delta - rms_t).abs() < 1e-9);
    }
}

#[test]
fn nomogram_example_of_section_3_3_2() {
    // Thesis: 200 Hz at 10 °C reads η ≈ 0.7 and E ≈ 7 MPa (read off Figure 3.9).
    let mf = fitted(20);
    let q = mf.model.query(celsius_to_kelvin(10.0), 200.0).unwrap();
    assert!((q.storage_modulus_pa / 7e6 - 1.0).abs() <= 0.25, "{q:?}");
    assert!((q.loss_factor / 0.7 - 1.0).abs() <= 0.25, "{q:?}");
    assert!(!q.extrapolated);
}

#[test]
fn model_file_round_trip_and_shifted_series() {
    let mf = fitted(12);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("blue.toml");
    mf.model.save(&p).unwrap();
    let back = MaterialModel::load(&p).unwrap();
    for (t_c, f) in [(-40.0, 3.0), (10.0, 200.0), (60.0, 50.0)] {
        let a = mf.model.query(celsius_to_kelvin(t_c), f).unwrap();
        let b = back.query(celsius_to_kelvin(t_c), f).unwrap();
        assert!((a.storage_modulus_pa - b.storage_modulus_pa).abs() < 1e-9 * a.storage_modulus_pa);
        assert!((a.loss_factor - b.loss_factor).abs() < 1e-12);
        // The series at T (eq 3-16..3-18) evaluated at the physical frequency agrees.
        let s = back.prony_at(celsius_to_kelvin(t_c)).unwrap();
        let (st, lo) = s.storage_loss(2.0 * PI * f);
        assert!((st - a.storage_modulus_pa).abs() < 1e-9 * st);
        assert!((lo / st - a.loss_factor).abs() < 1e-9);
    }
}

#[test]
fn kelvin_voigt_equivalent_exact_at_one_frequency_only() {
    let mf = fitted(20);
    let at = mf.model.at_temperature(celsius_to_kelvin(20.0)).unwrap();
    let w0 = 2.0 * PI * 100.0;
    let kv = KelvinVoigt::equivalent_at(&at, w0).unwrap();
    let (s0, l0) = at.storage_loss(w0);
    assert!((kv.stiffness - s0).abs() < 1e-9 * s0);
    // eq 6-24: c = k η / ω.
    assert!((kv.damping - s0 * (l0 / s0) / w0).abs() < 1e-9 * kv.damping);
    let band: Vec<f64> = (0..=20)
        .map(|k| 2.0 * PI * 10f64.powf(1.0 + 2.0 * k as f64 / 20.0))
        .collect();
    let be = band_error(&at, &kv, &band).unwrap();
    // eq 6-18 at the band ends: η_KV = η(ω0) ω/ω0.
    let eta0 = l0 / s0;
    assert!((be.kv_loss_factor[0] - eta0 * 0.1).abs() < 1e-9);
    assert!((be.kv_loss_factor[20] - eta0 * 10.0).abs() < 1e-9);
    // Exact at the match frequency (index 10 = 100 Hz), wrong a decade away (Figure 6.2).
    assert!((be.material_loss_factor[10] - be.kv_loss_factor[10]).abs() < 1e-9);
    assert!(
        be.max_loss_factor > 0.1 && be.max_log10_storage > 0.05,
        "{be:?}"
    );
}
