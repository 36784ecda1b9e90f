//! Master curve of the Appendix A data (thesis section 3.3): artefacts, shifts fitted from
//! the data, fitted vs given WLF constants, collapse quality; bad DMTA input.

use grainrig::material::analysis::{analyse_master, MasterOptions};
use grainrig::material::artefacts::Reason;
use grainrig::material::dmta::DmtaData;
use std::path::Path;

fn data() -> DmtaData {
    DmtaData::read_csv(Path::new("fixtures/material/dmta_blue_elastomer.csv")).unwrap()
}

#[test]
fn appendix_a_layout() {
    // Appendix A: 37 temperatures × 11 frequencies.
    let d = data();
    assert_eq!(d.len(), 407);
    assert_eq!(d.isotherms.len(), 37);
    assert!(d.isotherms.iter().all(|i| i.indices.len() == 11));
}

#[test]
fn artefacts_named_by_the_thesis_data_are_found() {
    let a = analyse_master(&data(), &MasterOptions::default()).unwrap();
    let art = &a.artefacts;
    // The 26.46 Hz tan δ jump appears in most isotherms (SPEC §2): the channel is condemned.
    assert_eq!(art.bad_channels_hz.len(), 1);
    assert!((art.bad_channels_hz[0] - 26.4558).abs() < 1e-9);
    let c = art
        .channel_counts
        .iter()
        .find(|c| (c.0 - 26.4558).abs() < 1e-9)
        .unwrap();
    assert!(c.1 * 2 >= c.2, "flagged in {} of {}", c.1, c.2);
    // The 39.8–60 Hz points at low temperature (≤ −20 °C) are flagged too, and none of them
    // at 1–17.6 Hz in the glassy/transition range.
    let low_hf = art
        .artefacts
        .iter()
        .filter(|x| x.temperature_c < -20.0 && x.frequency_hz > 39.0)
        .count();
    assert!(
        low_hf >= 6,
        "only {low_hf} low-temperature 39.8–60 Hz points flagged"
    );
    assert!(art
        .artefacts
        .iter()
        .all(|x| x.frequency_hz > 26.0 || x.reason == Reason::UserExcluded));
    // Reported with their file line.
    assert!(art.artefacts.iter().all(|x| x.line >= 2));
}

#[test]
fn fitted_shifts_collapse_the_isotherms() {
    let a = analyse_master(&data(), &MasterOptions::default()).unwrap();
    assert!(a.shifts_monotone);
    let s = &a.shift_fit.table.log10_shifts;
    assert!(s.windows(2).all(|w| w[1] <= w[0]));
    // Must-show: neighbour-overlap misfit ≤ 0.02 decade in log10 E'.
    let f = a.collapse_fitted.overlap;
    assert!(f.rms_log10_storage <= 0.02, "{f:?}");
    assert_eq!(f.pairs_without_overlap, 0);
    // The fitted shifts minimise the overlap misfit, so they beat the given WLF constants.
    let g = a.collapse_given_wlf.overlap;
    assert!(g.rms_log10_storage.is_finite() && f.rms_log10_storage < g.rms_log10_storage);
    // Fitted C1, C2 at T0 = −30 °C are of the thesis's magnitude (8.99, 97.30) and describe the
    // fitted shifts better than the given constants do.
    let w = a.wlf_fit.wlf;
    assert!(
        w.c1 > 5.0 && w.c1 < 20.0 && w.c2_k > 50.0 && w.c2_k < 200.0,
        "{w:?}"
    );
    assert!(a.wlf_fit.rms_log10_shift < a.given_wlf_rms_log10_shift);
    // The span of the shifts over −70…70 °C is about 11 decades by the thesis's WLF
    // (eq 3-17: 6.25 − (−4.56) = 10.8); the fitted span is within a decade of it.
    let span = s[0] - s[s.len() - 1];
    assert!((span - 10.8).abs() < 1.0, "span {span}");
}

#[test]
fn keeping_every_point_collapses_worse() {
    use grainrig::material::artefacts::ArtefactRule;
    let d = data();
    let clean = analyse_master(&d, &MasterOptions::default()).unwrap();
    let raw = analyse_master(
        &d,
        &MasterOptions {
            rule: ArtefactRule::keep_all(),
            ..MasterOptions::default()
        },
    )
    .unwrap();
    assert_eq!(raw.artefacts.excluded_count(), 0);
    assert!(raw.collapse_fitted.scatter_tan_delta > clean.collapse_fitted.scatter_tan_delta);
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_dmta_files_get_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let h = "temperature_c,frequency_hz,storage_modulus_pa,tan_delta\n";
    let one_t = write(
        dir.path(),
        "one.csv",
        &format!("{h}20,1,3e6,0.2\n20,10,4e6,0.3\n20,20,4.5e6,0.35\n"),
    );
    let e = DmtaData::read_csv(&one_t).unwrap_err().to_string();
    assert!(
        e.contains("one.csv") && e.contains("only one temperature"),
        "{e}"
    );

    let neg = write(
        dir.path(),
        "neg.csv",
        &format!("{h}20,1,3e6,0.2\n20,10,-4e6,0.3\n30,1,2e6,0.1\n30,10,3e6,0.2\n"),
    );
    let e = DmtaData::read_csv(&neg).unwrap_err().to_string();
    assert!(
        e.contains("neg.csv") && e.contains("line 3") && e.contains("storage_modulus_pa"),
        "{e}"
    );

    let dup = write(
        dir.path(),
        "dup.csv",
        &format!("{h}20,1,3e6,0.2\n20,10,4e6,0.3\n30,1,2e6,0.1\n20,10,4e6,0.3\n30,10,3e6,0.2\n"),
    );
    let e = DmtaData::read_csv(&dup).unwrap_err().to_string();
    assert!(e.contains("duplicate") && e.contains("line 5"), "{e}");

    let missing = write(
        dir.path(),
        "missing.csv",
        "temperature_c,frequency_hz,storage_modulus_pa\n20,1,3e6\n",
    );
    let e = DmtaData::read_csv(&missing).unwrap_err().to_string();
    assert!(
        e.contains("missing column 'tan_delta'") && e.contains("line 1"),
        "{e}"
    );

    let nan = write(
        dir.path(),
        "nan.csv",
        &format!("{h}20,1,3e6,0.2\n20,10,4e6,NaN\n"),
    );
    let e = DmtaData::read_csv(&nan).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("tan_delta"), "{e}");
}
