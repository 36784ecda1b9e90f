//! `grainrig material …` end to end: JSON keys, model files, refusals and input errors.
//! References: the Appendix A data themselves (a measured point, and the local value at
//! 10 °C / 200 Hz from fixtures/material/reference_values.py).
#![allow(clippy::excessive_precision)]

mod common;
use common::{grainrig, grainrig_json, scratch, write};

const DATA: &str = "fixtures/material/dmta_blue_elastomer.csv";

/// The nomogram example of section 3.3.2 through the CLI: against the data's local value at
/// 10 °C, 200 Hz (numpy: E' = 7.204 MPa, tan δ = 0.748) within the fit targets (0.04
/// decade, 0.07); the thesis read 7 MPa and 0.7 off its Figure 3.9.
#[test]
fn query_from_data_answers_storage_modulus_and_loss_factor() {
    let j = grainrig_json(&[
        "material",
        "query",
        "--data",
        DATA,
        "--temperature-c",
        "10",
        "--frequency-hz",
        "200",
        "--json",
    ]);
    let e = j["storage_modulus_pa"].as_f64().unwrap();
    let eta = j["loss_factor"].as_f64().unwrap();
    assert!((e / 7.20406837482802477e+06).log10().abs() < 0.04, "{j}");
    assert!((eta - 7.48151121572699029e-01).abs() < 0.07, "{j}");
    assert!(j["run_time_s"].as_f64().is_some());
    assert!(j["storage_modulus_pa_uncertainty"].as_f64().unwrap() > 0.0);
    assert_eq!(j["extrapolated"], false);
}

/// `fit --out` then `query --model`: the saved model answers exactly what a fit with the
/// same options answers (`query --data … --terms 12`), and at a measured Appendix A point
/// (−20.9 °C, 5.14352 Hz: E' = 9.511e6 Pa, tan δ = 0.913 in the data file) it is within
/// twice the fit targets of the measurement (one point, not an RMS; measured −0.021
/// decade and −0.107, the point sits near the tan δ peak).
#[test]
fn fit_out_then_query_model() {
    let dir = scratch();
    let model = dir.path().join("m.json");
    let m = model.to_str().unwrap();
    let j = grainrig_json(&[
        "material", "fit", "--data", DATA, "--terms", "12", "--out", m, "--json",
    ]);
    assert_eq!(j["terms"], 12);
    assert!(model.exists());
    let at = [
        "--temperature-c",
        "-20.9",
        "--frequency-hz",
        "5.14352",
        "--json",
    ];
    let q = grainrig_json(&[&["material", "query", "--model", m][..], &at[..]].concat());
    let qd = grainrig_json(
        &[
            &["material", "query", "--data", DATA, "--terms", "12"][..],
            &at[..],
        ]
        .concat(),
    );
    let (e, eta) = (
        q["storage_modulus_pa"].as_f64().unwrap(),
        q["loss_factor"].as_f64().unwrap(),
    );
    assert!(
        (e / qd["storage_modulus_pa"].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "{q} vs {qd}"
    );
    assert!((eta - qd["loss_factor"].as_f64().unwrap()).abs() < 1e-9);
    let row = std::fs::read_to_string(common::root().join(DATA))
        .unwrap()
        .lines()
        .find(|l| l.starts_with("-20.9,5.14352,"))
        .map(|l| l.to_string())
        .unwrap();
    let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
    assert!(
        (e / v[2]).log10().abs() < 0.08,
        "model {e} vs measured {}",
        v[2]
    );
    assert!(
        (eta - v[3]).abs() < 0.14,
        "model {eta} vs measured {}",
        v[3]
    );
}

#[test]
fn refusals_and_input_errors_exit_nonzero_with_a_message() {
    let o = grainrig(&["material", "fit", "--data", DATA, "--terms", "400"]);
    assert!(!o.ok && o.stderr.contains("refused"), "{}", o.stderr);
    let dir = scratch();
    let bad = write(
        dir.path(),
        "bad.csv",
        "temperature_c,frequency_hz,storage_modulus_pa,tan_delta\n20,1,3e6,0.2\n20,x,4e6,0.3\n",
    );
    let o = grainrig(&["material", "master", "--data", bad.to_str().unwrap()]);
    assert!(
        !o.ok && o.stderr.contains("line 3") && o.stderr.contains("frequency_hz"),
        "{}",
        o.stderr
    );
}
