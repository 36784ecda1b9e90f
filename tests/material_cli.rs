//! `grainrig material …` end to end: JSON keys, model files, refusals and input errors.

use std::path::Path;
use std::process::Command;

const DATA: &str = "fixtures/material/dmta_blue_elastomer.csv";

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
fn query_from_data_answers_storage_modulus_and_loss_factor() {
    let (ok, out, err) = grainrig(&[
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
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let e = j["storage_modulus_pa"].as_f64().unwrap();
    let eta = j["loss_factor"].as_f64().unwrap();
    // Thesis nomogram reading (section 3.3.2): 7 MPa, 0.7.
    assert!(
        (e / 7e6 - 1.0).abs() < 0.25 && (eta / 0.7 - 1.0).abs() < 0.25,
        "{out}"
    );
    assert!(j["run_time_s"].as_f64().is_some());
    assert!(j["storage_modulus_uncertainty_pa"].as_f64().is_some());
    assert_eq!(j["extrapolated"], false);
}

#[test]
fn fit_out_then_query_model() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.json");
    let m = model.to_str().unwrap();
    let (ok, out, err) = grainrig(&[
        "material", "fit", "--data", DATA, "--terms", "12", "--out", m, "--json",
    ]);
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["terms"], 12);
    assert!(Path::new(m).exists());
    let (ok, out, err) = grainrig(&[
        "material",
        "query",
        "--model",
        m,
        "--temperature-c",
        "-20",
        "--frequency-hz",
        "5",
        "--json",
    ]);
    assert!(ok, "{err}");
    let q: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(q["storage_modulus_pa"].as_f64().unwrap() > 0.0);
}

#[test]
fn refusals_and_input_errors_exit_nonzero_with_a_message() {
    let (ok, _, err) = grainrig(&["material", "fit", "--data", DATA, "--terms", "400"]);
    assert!(!ok && err.contains("refused"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "temperature_c,frequency_hz,storage_modulus_pa,tan_delta\n20,1,3e6,0.2\n20,x,4e6,0.3\n",
    )
    .unwrap();
    let (ok, _, err) = grainrig(&["material", "master", "--data", bad.to_str().unwrap()]);
    assert!(
        !ok && err.contains("line 3") && err.contains("frequency_hz"),
        "{err}"
    );
}
