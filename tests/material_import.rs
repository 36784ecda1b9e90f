//! Materials data as it comes (grainrig::material::import): the Appendix A data re-exported
//! in four instrument/tool layouts give the same data, master curve and Prony fit as the
//! original; a Prony series written by pyvisco is read with its E_0 and evaluates to
//! pyvisco's own numbers; unit conversions are the definitions'; bad files get one error
//! naming file, line and column. Also: the material figures of the CLI never collide.
//!
//! References: the original fixture (its values as written, e.g. 2.44643e9 Pa), analytic unit
//! definitions (1 MPa = 1e6 Pa, T(K) = T(°C) + 273.15, (T(°F) + 459.67)·5/9, f = ω/2π), and
//! pyvisco 2.1.3's own evaluation of its series (fixtures/material/pyvisco_reference.py,
//! output in pyvisco_reference.out).

#![allow(clippy::excessive_precision)]

use grainrig::material::analysis::{analyse_master, fit_material, MasterOptions, TermChoice};
use grainrig::material::dmta::DmtaData;
use grainrig::material::fit::PronyFitOptions;
use grainrig::material::import::{parse_dmta, parse_prony_table, read_dmta, read_prony_table};
use grainrig::material::prony::PronySeries;
use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;

const FIX: &str = "fixtures/material";

fn fix(name: &str) -> std::path::PathBuf {
    Path::new(FIX).join(name)
}

fn original() -> DmtaData {
    DmtaData::read_csv(&fix("dmta_blue_elastomer.csv")).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Same points as the original: temperatures and frequencies exactly as parsed, E' within
/// `tol_e` and tan δ within `tol_t` (relative).
fn assert_same_points(d: &DmtaData, tol_e: f64, tol_t: f64) {
    let o = original();
    assert_eq!(d.len(), o.len());
    assert_eq!(d.isotherms.len(), 37);
    for (p, q) in d.points.iter().zip(&o.points) {
        assert!(
            (p.temperature_k - q.temperature_k).abs() < 1e-12,
            "{p:?} {q:?}"
        );
        assert!(rel(p.frequency_hz, q.frequency_hz) < 1e-15, "{p:?} {q:?}");
        assert!(
            rel(p.storage_modulus_pa, q.storage_modulus_pa) <= tol_e,
            "{p:?} {q:?}"
        );
        assert!(rel(p.tan_delta, q.tan_delta) <= tol_t, "{p:?} {q:?}");
    }
}

/// Same master curve (within `tol_curve`) and 20-term Prony fit (within `tol`, relative)
/// as the original. The fit is an iteratively reweighted NNLS: a 1e-15 change of the inputs
/// moves its outputs by about 1e-12.
fn assert_same_chain(d: &DmtaData, tol_curve: f64, tol: f64) {
    let o = original();
    let opts = MasterOptions::default();
    let (a, b) = (
        analyse_master(d, &opts).unwrap(),
        analyse_master(&o, &opts).unwrap(),
    );
    assert_eq!(a.artefacts.excluded, b.artefacts.excluded);
    for (p, q) in a.curve.points.iter().zip(&b.curve.points) {
        assert!(rel(p.reduced_frequency_hz, q.reduced_frequency_hz) <= tol_curve);
        assert!(rel(p.storage_modulus_pa, q.storage_modulus_pa) <= tol_curve);
    }
    let fit = |d: &DmtaData| {
        fit_material(d, &opts, TermChoice::Fixed(20), &PronyFitOptions::default()).unwrap()
    };
    let (fa, fb) = (fit(d), fit(&o));
    assert!(
        rel(fa.fit.series.e0(), fb.fit.series.e0()) <= tol,
        "{} {}",
        fa.fit.series.e0(),
        fb.fit.series.e0()
    );
    // E_∞ = E_0 (1 − Σg_i) with 1 − Σg_i ≈ 3e-4: its relative error is ~3e3 times the
    // weights' (cancellation), hence the wider bound.
    let (ia, ib) = (fa.fit.series.e_inf(), fb.fit.series.e_inf());
    assert!(rel(ia, ib) <= tol * 1e4, "{ia} {ib}");
    let (ea, eb) = (fa.fit.errors, fb.fit.errors);
    assert!(
        rel(ea.rms_log10_storage, eb.rms_log10_storage) <= tol,
        "{ea:?} {eb:?}"
    );
    assert!(
        rel(ea.rms_tan_delta, eb.rms_tan_delta) <= tol,
        "{ea:?} {eb:?}"
    );
}

#[test]
fn ta_trios_export_with_units_row_gives_the_same_master_curve_and_fit() {
    let (d, r) = read_dmta(&fix("dmta_blue_elastomer_trios.txt")).unwrap();
    // The file says 2446.43 MPa where the original says 2.44643e+09 Pa.
    assert!(rel(d.points[0].storage_modulus_pa, 2.44643e9) < 1e-15);
    assert_same_points(&d, 1e-15, 0.0);
    assert_same_chain(&d, 1e-12, 1e-9);
    assert_eq!(r.encoding, "UTF-8 with BOM");
    assert_eq!(r.delimiter, "tab");
    assert_eq!((r.header_line, r.units_line), (10, Some(11)));
    // Six metadata lines, then "[step]" and the step name before the first header.
    assert_eq!(r.lines_skipped_before_header, 8);
    // 36 more steps, each with "[step]", a name, a header and a units row.
    assert_eq!(r.lines_skipped_after_header, 36 * 4);
    assert_eq!(r.rows, 407);
    let col = |h: &str| r.columns.iter().find(|c| c.header == h).unwrap();
    assert_eq!(col("Storage modulus").conversion, "MPa → Pa: × 1e6");
    assert_eq!(col("Storage modulus").unit_source, "units row");
    assert_eq!(col("Loss modulus").conversion, "MPa → Pa: × 1e6");
    assert_eq!(col("Temperature").conversion, "°C → K: + 273.15");
    assert_eq!(col("Tan(delta)").quantity, "tan δ");
    assert_eq!(r.ignored_columns, ["Step time", "Oscillation strain"]);
    // tan δ is used; E''/E' is cross-checked (6 significant digits: ≤ 5e-6 apart).
    assert!(r.notes.iter().any(|n| n.contains("cross-check")), "{r:?}");
}

#[test]
fn ta_universal_analysis_latin1_with_units_in_headers() {
    let (d, r) = read_dmta(&fix("dmta_blue_elastomer_ta_ua.csv")).unwrap();
    assert_same_points(&d, 1e-15, 0.0);
    assert!(r.encoding.starts_with("Latin-1"), "{}", r.encoding);
    assert_eq!(r.delimiter, "comma");
    assert_eq!(r.units_line, None);
    let c = r
        .columns
        .iter()
        .find(|c| c.header == "Temperature (°C)")
        .unwrap();
    assert_eq!((c.unit.as_str(), c.unit_source.as_str()), ("°C", "header"));
    assert_eq!(r.ignored_columns, ["Time (min)"]);
}

#[test]
fn netzsch_semicolons_decimal_comma_and_loss_modulus_only() {
    let (d, r) = read_dmta(&fix("dmta_blue_elastomer_netzsch.csv")).unwrap();
    // tan δ = E''/E' from two 6-significant-digit columns: within 5e-6 of the original's
    // (half a unit in the 6th digit of E'').
    assert_same_points(&d, 1e-15, 5.0e-6);
    assert!(r.decimal_comma && r.delimiter == "semicolon", "{r:?}");
    assert_eq!((r.header_line, r.lines_skipped_before_header), (5, 4));
    assert!(r.notes.iter().any(|n| n.contains("E″/E′")), "{r:?}");
    // A 5e-6 perturbation of tan δ moves the chain by far less than its own error
    // (RMS tan δ 0.045): fit results agree to 1e-3.
    assert_same_chain(&d, 1e-3, 1e-3);
}

#[test]
fn pyvisco_raw_layout() {
    let (d, r) = read_dmta(&fix("dmta_blue_elastomer_pyvisco_raw.csv")).unwrap();
    assert_same_points(&d, 1e-15, 5.0e-6);
    assert_eq!(r.units_line, Some(2));
    assert_eq!(r.ignored_columns, ["Set"]);
}

#[test]
fn pyvisco_prony_csv_is_read_with_its_e0_and_matches_pyvisco() {
    let t = read_prony_table(&fix("prony_pyvisco_blue_20c.csv")).unwrap();
    // pyvisco_reference.out: E_0 (Pa), 12 terms, Σα.
    assert_eq!(t.terms.len(), 12);
    let e0 = t.e0_pa.unwrap();
    assert!(rel(e0, 5.32782997539975452e+09) < 1e-15, "{e0}");
    let sum: f64 = t.terms.iter().map(|p| p.g).sum();
    assert!((sum - 9.99642080005792355e-01).abs() < 1e-15);
    assert_eq!(t.report.units_line, Some(2));
    assert_eq!(t.report.ignored_columns, ["i"]);
    // pyvisco's own E', E'' (prony.E_freq_norm · E_0) at 1, 1e2, 1e4, 1e6, 1e8 Hz.
    let s = PronySeries::new(e0, t.terms).unwrap();
    for (f, e1, e2) in [
        (1.0, 2.48350013608852308e+06, 3.64152262633246195e+05),
        (1e2, 4.38053542394593731e+06, 2.18934979680052074e+06),
        (1e4, 2.76346578410257660e+07, 3.26788043788359463e+07),
        (1e6, 3.21801039421203256e+08, 2.69800963304711699e+08),
        (1e8, 1.91721324786170888e+09, 8.72988902232108593e+08),
    ] {
        let (a, b) = s.storage_loss(2.0 * PI * f);
        assert!(rel(a, e1) < 1e-12 && rel(b, e2) < 1e-12, "{f}: {a} {b}");
    }
}

#[test]
fn prony_tables_in_other_units_and_forms() {
    let p = Path::new("t.csv");
    // τ in ms, weights from E_i / E_0 (no weight column), GPa.
    let t = parse_prony_table("tau_i,E_0,E_i\nms,GPa,GPa\n1,2,0.5\n10,2,1\n", p).unwrap();
    assert_eq!(t.e0_pa, Some(2e9));
    assert!((t.terms[0].tau_s - 1e-3).abs() < 1e-18 && (t.terms[1].tau_s - 1e-2).abs() < 1e-17);
    assert!((t.terms[0].g - 0.25).abs() < 1e-15 && (t.terms[1].g - 0.5).abs() < 1e-15);
    // The thesis layout has no E_0.
    let t = parse_prony_table("n,g,tau_s\n1,0.5,1\n", p).unwrap();
    assert_eq!(t.e0_pa, None);
}

#[test]
fn units_convert_by_their_definitions() {
    let p = Path::new("u.csv");
    // Kelvin, GPa, kHz, loss modulus in kPa.
    let (d, r) = parse_dmta(
        "Temperature (K),Frequency (kHz),Storage Modulus (GPa),Loss Modulus (kPa)\n\
         273.15,0.001,0.003,600\n273.15,0.01,0.004,1000\n283.15,0.001,0.002,300\n283.15,0.01,0.003,600\n",
        p,
    )
    .unwrap();
    let q = &d.points[0];
    assert!((q.temperature_k - 273.15).abs() < 1e-12);
    assert!((q.frequency_hz - 1.0).abs() < 1e-15);
    assert!((q.storage_modulus_pa - 3e6).abs() < 1e-6);
    assert!((q.tan_delta - 0.2).abs() < 1e-15);
    assert!(r.columns[1].conversion.contains("kHz → Hz"), "{r:?}");
    // Fahrenheit; angular frequency in rad/s → f = ω/2π; Netzsch "/unit"; Mettler "[unit]".
    let (d, _) = parse_dmta(
        "Temp./°F\tAngular frequency [rad/s]\tE' [MPa]\ttan delta\n\
         32\t6.283185307179586\t3\t0.2\n32\t62.83185307179586\t4\t0.3\n\
         50\t6.283185307179586\t2\t0.1\n50\t62.83185307179586\t3\t0.2\n",
        p,
    )
    .unwrap();
    assert!((d.points[0].temperature_k - 273.15).abs() < 1e-12);
    assert!((d.points[2].temperature_k - 283.15).abs() < 1e-12);
    assert!((d.points[0].frequency_hz - 1.0).abs() < 1e-15);
    assert!((d.points[1].frequency_hz - 10.0).abs() < 1e-14);
    assert!((d.points[0].storage_modulus_pa - 3e6).abs() < 1e-9);
    // Mettler-style "[unit]" headers with shear moduli: read as the modulus, and said so.
    let (d, r) = parse_dmta(
        "Temperature [°C];Frequency [Hz];G' [MPa];G'' [MPa]\n\
         0;1;3;0,6\n0;10;4;1,2\n10;1;2;0,2\n10;10;3;0,6\n",
        p,
    )
    .unwrap();
    assert!((d.points[1].tan_delta - 0.3).abs() < 1e-15);
    assert!(
        r.decimal_comma && r.notes.iter().any(|n| n.contains("shear")),
        "{r:?}"
    );
    // UTF-16LE with a byte-order mark (a Windows export).
    let text = "temperature_c,frequency_hz,storage_modulus_pa,tan_delta\n\
                0,1,3e6,0.2\n0,10,4e6,0.3\n10,1,2.8e6,0.15\n10,10,3.2e6,0.2\n";
    let mut bytes = vec![0xFF, 0xFE];
    for u in text.encode_utf16() {
        bytes.extend(u.to_le_bytes());
    }
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("w.csv");
    std::fs::write(&f, bytes).unwrap();
    let (d, r) = read_dmta(&f).unwrap();
    assert_eq!((d.len(), r.encoding.as_str()), (4, "UTF-16LE with BOM"));
}

fn err(text: &str) -> String {
    parse_dmta(text, Path::new("bad.csv"))
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_files_get_one_error_naming_file_line_and_column() {
    let rows = "20,1,3,0.2\n20,10,4,0.3\n30,1,2,0.1\n30,10,3,0.2\n";
    // A unit that contradicts its column.
    let e = err(&format!(
        "Temperature (MPa),Frequency (Hz),Storage Modulus (MPa),Tan Delta\n{rows}"
    ));
    assert!(
        e.contains("bad.csv")
            && e.contains("line 1")
            && e.contains("'Temperature (MPa)'")
            && e.contains("modulus"),
        "{e}"
    );
    // A unit nobody knows.
    let e = err(&format!(
        "Temperature (°C),Frequency (Hz),Storage Modulus (psu),Tan Delta\n{rows}"
    ));
    assert!(
        e.contains("unknown unit 'psu'") && e.contains("column 3"),
        "{e}"
    );
    // A modulus without a unit anywhere.
    let e = err(&format!(
        "Temperature (°C),Frequency (Hz),Storage Modulus,Tan Delta\n{rows}"
    ));
    assert!(
        e.contains("has no unit") && e.contains("'Storage Modulus'"),
        "{e}"
    );
    // A units row that contradicts its column names the units row's line.
    let e = err(&format!(
        "Temperature,Frequency,Storage modulus,Tan(delta)\nHz,Hz,MPa,\n{rows}"
    ));
    assert!(e.contains("line 2") && e.contains("'Temperature'"), "{e}");
    // A bad number among good ones: its line and column.
    let e = err(
        "Temperature\tFrequency\tStorage modulus\tTan(delta)\n°C\tHz\tMPa\t\n\
                 20\t1\t3\t0.2\n20\t10\tfour\t0.3\n",
    );
    assert!(
        e.contains("line 4") && e.contains("column 3") && e.contains("'four'"),
        "{e}"
    );
    // Prony: an E_0 that changes down the file; weights summing above 1.
    let p = Path::new("p.csv");
    let e = parse_prony_table("i,tau_i,alpha_i,E_0\n-,s,-,MPa\n1,1,0.1,5\n2,2,0.1,6\n", p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 4") && e.contains("'E_0'"), "{e}");
    let e = parse_prony_table("n,g,tau_s\n1,0.7,1\n2,0.6,2\n", p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sum to") && e.contains("'g'"), "{e}");
}

fn grainrig(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn cli_query_and_compare_take_pyvisco_series() {
    let pv = fix("prony_pyvisco_blue_20c.csv");
    let pv = pv.to_str().unwrap();
    // At the series' own temperature no shift applies: pyvisco's E', E'' at 100 Hz.
    let (ok, out, err) = grainrig(&[
        "material",
        "query",
        "--model",
        pv,
        "--reference-c",
        "20",
        "--temperature-c",
        "20",
        "--frequency-hz",
        "100",
        "--json",
    ]);
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let e = j["storage_modulus_pa"].as_f64().unwrap();
    let l = j["loss_modulus_pa"].as_f64().unwrap();
    assert!(rel(e, 4.38053542394593731e+06) < 1e-12, "{e}");
    assert!(rel(l, 2.18934979680052074e+06) < 1e-12, "{l}");
    assert_eq!(j["import"]["columns"][2]["conversion"], "MPa → Pa: × 1e6");
    // Without a reference temperature the table cannot be placed: refused.
    let (ok, _, err) = grainrig(&[
        "material",
        "query",
        "--model",
        pv,
        "--temperature-c",
        "20",
        "--frequency-hz",
        "100",
    ]);
    assert!(!ok && err.contains("--reference-c"), "{err}");
    // --compare with its own E_0, on the master curve pyvisco_reference.py builds (given
    // WLF, every point but the 26.4558 Hz channel): pyvisco_reference.out's RMS errors.
    let (ok, out, err) = grainrig(&[
        "material",
        "fit",
        "--data",
        "fixtures/material/dmta_blue_elastomer.csv",
        "--shift",
        "given-wlf",
        "--keep-all",
        "--exclude-frequency-hz",
        "26.4558",
        "--terms",
        "12",
        "--compare",
        &format!("{pv}@20"),
        "--json",
    ]);
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = &j["comparisons"][0];
    assert!(rel(c["own_e0_pa"].as_f64().unwrap(), 5.32782997539975452e+09) < 1e-15);
    let oe = &c["own_e0_errors"];
    let rs = oe["rms_log10_storage_decades"].as_f64().unwrap();
    let rt = oe["rms_tan_delta"].as_f64().unwrap();
    assert!(rel(rs, 4.97257871638829077e-02) < 1e-9, "{rs}");
    assert!(rel(rt, 8.44373541747732992e-02) < 1e-9, "{rt}");
}

#[test]
fn material_figures_of_different_commands_never_collide() {
    let dir = tempfile::tempdir().unwrap();
    let pd = dir.path().join("plots");
    let pd = pd.to_str().unwrap();
    let model = dir.path().join("m.toml");
    let model = model.to_str().unwrap();
    let data = "fixtures/material/dmta_blue_elastomer.csv";
    let mut all = Vec::new();
    for args in [
        vec![
            "material",
            "master",
            "--data",
            data,
            "--plot-dir",
            pd,
            "--json",
        ],
        vec![
            "material",
            "fit",
            "--data",
            data,
            "--terms",
            "12",
            "--out",
            model,
            "--plot-dir",
            pd,
            "--json",
        ],
        vec![
            "material",
            "query",
            "--model",
            model,
            "--temperature-c",
            "10",
            "--frequency-hz",
            "200",
            "--plot-dir",
            pd,
            "--json",
        ],
        vec![
            "material",
            "kv",
            "--model",
            model,
            "--temperature-c",
            "20",
            "--frequency-hz",
            "100",
            "--band-hz",
            "10,1000",
            "--plot-dir",
            pd,
            "--json",
        ],
    ] {
        let (ok, out, err) = grainrig(&args);
        assert!(ok, "{args:?}: {err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        // The figures (fit lists its saved model first, which is not a figure).
        for p in j["files_written"].as_array().unwrap() {
            let p = p.as_str().unwrap();
            if !p.ends_with(".toml") {
                all.push(p.to_string());
            }
        }
    }
    // 4 (master) + 4 (fit) + 1 (query) + 1 (kv) distinct files, all on disk, all PNG.
    let mut uniq = all.clone();
    uniq.sort();
    uniq.dedup();
    assert_eq!((all.len(), uniq.len()), (10, 10), "{all:?}");
    for p in &all {
        let b = std::fs::read(p).unwrap();
        assert!(b.starts_with(b"\x89PNG\r\n\x1a\n"), "{p}");
        // IHDR width and height: 900 px wide, 600 or 860 high.
        let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
        let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
        assert!(w == 900 && (h == 600 || h == 860), "{p}: {w}×{h}");
    }
}
