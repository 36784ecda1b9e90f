//! `grainrig sweep` and `grainrig merge` on the command line: study files, the files each
//! command lists, and one clear error for each kind of bad input.

use std::path::Path;
use std::process::{Command, Output};

fn grainrig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr_of(out: &Output) -> String {
    assert!(
        !out.status.success(),
        "expected failure: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let e = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn study_file_runs_and_lists_every_file_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("amp.toml");
    std::fs::write(
        &study,
        "title = \"damper amplitude\"\nscene = \"analytic:damper\"\n\
         outputs = [\"power_w\", \"equivalent_damping_n_s_per_m\"]\n\
         [set]\nfriction_force_n = 0.05\nquadrature_steps = 2000\n\
         [[vary]]\nkey = \"acceleration_amplitude_g\"\nfrom = 0.1\nto = 10.0\npoints = 9\nlog = true\n",
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let out = grainrig(&[
        "sweep",
        study.to_str().unwrap(),
        "--json",
        "--quiet",
        "--out-dir",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points_total"], 9);
    assert!(v["run_time_s"].as_f64().unwrap() > 0.0);
    let files: Vec<&str> = v["files_written"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    for f in &files {
        assert!(Path::new(f).exists(), "{f} listed but missing");
    }
    for want in [
        "amp.csv",
        "amp.json",
        "amp-run-times.csv",
        "amp-power_w.png",
        "amp-equivalent_damping_n_s_per_m.png",
    ] {
        assert!(
            files.iter().any(|f| f.ends_with(want)),
            "{want} not in {files:?}"
        );
    }
    // Only the named outputs are drawn; the table still has every field.
    assert!(!files
        .iter()
        .any(|f| f.ends_with("amp-friction_fraction.png")));
    let csv = std::fs::read_to_string(out_dir.join("amp.csv")).unwrap();
    assert!(csv.starts_with("point,acceleration_amplitude_g,power_w,power_w_uncertainty,"));
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
    // Log spacing: 0.1, 0.1778…, …, 10 (ends exact).
    let second: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(second[1], "0.1");
    assert!(csv.lines().last().unwrap().starts_with("8,10,"));
}

#[test]
fn bad_input_gets_one_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let first = dir.path().join("first");
    let d1 = first.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["sweep", "analytic:damper", "--vary", "frequency=1:2:3"],
            "no key 'frequency'",
        ),
        (
            vec!["sweep", "analytic:damper", "--vary", "frequency_hz=1:2"],
            "start:stop:n",
        ),
        (vec!["sweep", "analytic:damper"], "nothing to vary"),
        (
            vec!["sweep", "analytic:nope", "--vary", "x=1,2"],
            "unknown analytic experiment",
        ),
        (
            vec![
                "sweep",
                "analytic:damper",
                "--vary",
                "frequency_hz=1,2",
                "--shard",
                "4/3",
            ],
            "K/N",
        ),
        (
            vec![
                "sweep",
                "analytic:damper",
                "--vary",
                "frequency_hz=1,2",
                "--set",
                "delay_ms",
            ],
            "key=value",
        ),
        (
            vec![
                "sweep",
                "analytic:damper",
                "--vary",
                "frequency_hz=-1,2",
                "--out-dir",
                d1,
            ],
            "must be positive",
        ),
        (vec!["merge", "/nonexistent/x.json"], "/nonexistent/x.json"),
    ];
    for (args, needle) in cases {
        let e = stderr_of(&grainrig(&args));
        assert!(e.contains(needle), "{args:?}: {e}");
    }
    // A failed point leaves the finished ones on disk and says so.
    let e = stderr_of(&grainrig(&[
        "sweep",
        "analytic:damper",
        "--vary",
        "frequency_hz=-1,2",
        "--out-dir",
        d,
        "--quiet",
    ]));
    assert!(
        e.contains("1 of 2 points failed") && e.contains("point 0 (frequency_hz=-1)"),
        "{e}"
    );
    // A rerun retries the failed point only.
    let e = stderr_of(&grainrig(&[
        "sweep",
        "analytic:damper",
        "--vary",
        "frequency_hz=-1,2",
        "--out-dir",
        d,
        "--quiet",
    ]));
    assert!(
        e.contains("1 of 1 points run now failed") && e.contains("1 of 2 finished"),
        "{e}"
    );
    assert!(dir.path().join("points/p000001.json").exists());
    assert!(dir.path().join("points/p000000.failed.json").exists());
    // A study file with an unknown key: file, line and field.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "scene = \"analytic:damper\"\n[[vary]]\nkey = \"frequency_hz\"\nvalue = [1.0]\n",
    )
    .unwrap();
    let e = stderr_of(&grainrig(&["sweep", bad.to_str().unwrap()]));
    assert!(e.contains("bad.toml, line 4") && e.contains("value"), "{e}");
    let e = stderr_of(&grainrig(&[
        "sweep",
        bad.to_str().unwrap(),
        "--vary",
        "a=1,2",
    ]));
    assert!(
        e.contains("defines its own grid") || e.contains("bad.toml"),
        "{e}"
    );
}
