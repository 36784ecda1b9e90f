//! Hostile use of `grainrig run` and the other commands (issue 14.1, 14.4, 14.5, 14.6 and the
//! "Must show" JSON walk): each example of the issue gives a clear error or a flagged result.
//!
//! - results checked before they are reported: a drop at 1000 m/s (overlap 49 mm on a
//!   15.1 mm sphere) and a stiff Hertz rig (η < 0) are flagged, and fail under `--strict`;
//! - resources: `--threads 100000` is capped to the machine and finishes;
//! - no lost data: an output path under a regular file fails before the run; a full
//!   standard output is an error; Ctrl-C stops cleanly and says what was written;
//! - the scene parser on thousands of generated documents: no panic, no hang;
//! - every command's JSON on the fixtures and bundled scenes: no null, no NaN or infinity
//!   where a number belongs (absent options are omitted).

mod common;

use common::{grainrig, root, scratch, write};
use proptest::prelude::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const DROP: &str = "rigs/drop-20c-2036.toml";

/// Null, NaN or infinity anywhere in a JSON document: the paths where they occur.
fn bad_numbers(v: &serde_json::Value) -> Vec<String> {
    fn walk(path: &str, v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Null => out.push(format!("{path} = null")),
            serde_json::Value::Number(n) if !n.as_f64().is_some_and(f64::is_finite) => {
                out.push(format!("{path} = {n}"))
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(&format!("{path}.{i}"), x, out)
                }
            }
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    walk(&format!("{path}.{k}"), x, out)
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

/// Run a command with `--json`, require exit 0 and a JSON object without bad numbers.
fn json_walk(args: &[&str]) -> serde_json::Value {
    let o = grainrig(args);
    assert!(o.ok, "grainrig {args:?} failed: {}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout)
        .unwrap_or_else(|e| panic!("grainrig {args:?}: not JSON ({e}): {}", o.stdout));
    let bad = bad_numbers(&v);
    assert!(bad.is_empty(), "grainrig {args:?}: {bad:?}");
    v
}

/// [`json_walk`], and the output valid against `schemas/<schema>.schema.json` (written by
/// `schemas/make_other_schemas.py`: closed objects, integer counts, keys present on every
/// run required).
fn json_walk_schema(args: &[&str], schema: &str) -> serde_json::Value {
    let v = json_walk(args);
    let file = root().join("schemas").join(format!("{schema}.schema.json"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let val = jsonschema::validator_for(&s).unwrap_or_else(|e| panic!("{schema}: {e}"));
    let errs: Vec<String> = val
        .iter_errors(&v)
        .map(|e| format!("{e} at {}", e.instance_path()))
        .collect();
    assert!(
        errs.is_empty(),
        "grainrig {args:?} against {schema}: {errs:#?}"
    );
    v
}

/// The drop at 1000 m/s used to report an overlap of 49 mm on a 15.1 mm sphere as a normal
/// result: now a warning names the overlap and the bound (δ ≤ 0.1 R, Hertz small strain),
/// and `--strict` fails after printing the report.
#[test]
fn drop_at_1000_m_s_is_flagged_and_strict_fails() {
    let v = json_walk(&["run", DROP, "--set", "impact.velocity_m_s=1000", "--json"]);
    let w = v["warnings"].as_array().expect("warnings in the JSON");
    assert!(
        w.iter()
            .any(|x| x.as_str().unwrap().contains("peak_overlap_m")),
        "{w:?}"
    );
    // 49 mm against a radius of 7.55 mm (the scene's 15.1 mm diameter).
    assert!(v["peak_overlap_m"].as_f64().unwrap() > 0.1 * 7.55e-3);
    let o = grainrig(&["run", DROP, "--set", "impact.velocity_m_s=1000", "--strict"]);
    assert!(!o.ok);
    assert!(
        o.stderr.contains("--strict") && o.stderr.contains("peak_overlap_m"),
        "{}",
        o.stderr
    );
    assert!(o.stdout.contains("warning: peak_overlap_m"), "{}", o.stdout);
    // The bundled 2 m/s drop is within bounds: no warning, strict passes.
    let v = json_walk(&["run", DROP, "--json", "--strict"]);
    assert!(v.get("warnings").is_none(), "{v}");
}

/// A non-finite or negative scene value is refused naming the key (it never reaches a
/// result).
#[test]
fn nan_and_negative_scene_values_refused_by_key() {
    for (set, key) in [
        ("impact.velocity_m_s=nan", "impact.velocity_m_s"),
        ("sphere.mass_kg=-0.07", "sphere.mass_kg"),
        ("sphere.diameter_m=inf", "sphere.diameter_m"),
    ] {
        let o = grainrig(&["run", DROP, "--set", set]);
        assert!(!o.ok, "{set} ran: {}", o.stdout);
        assert!(o.stderr.contains(key), "{set}: {}", o.stderr);
    }
}

/// `--threads 100000` used to never finish: capped to the machine's cores, with a note.
#[test]
fn threads_capped_to_the_machine() {
    let t = Instant::now();
    let o = grainrig(&["run", DROP, "--threads", "100000", "--json"]);
    assert!(o.ok, "{}", o.stderr);
    assert!(o.stderr.contains("capped"), "{}", o.stderr);
    assert!(t.elapsed() < Duration::from_secs(60));
}

/// An output path under a regular file used to fail only after the simulation, losing the
/// results: now it fails before any work, saying nothing was simulated.
#[test]
fn output_path_under_a_file_fails_before_the_run() {
    let dir = scratch();
    let file = write(dir.path(), "plain", "x");
    let out = file.join("sub");
    for flag in ["--out-dir", "--plot-dir"] {
        let o = grainrig(&[
            "run",
            "rigs/container-vertical-50hz.toml",
            flag,
            out.to_str().unwrap(),
        ]);
        assert!(!o.ok);
        assert!(
            o.stderr.contains("nothing was simulated"),
            "{flag}: {}",
            o.stderr
        );
        assert!(o.stderr.contains("plain"), "{flag}: {}", o.stderr);
    }
}

/// `grainrig run … > /dev/full` used to exit 0 with nothing written.
#[test]
fn full_stdout_is_an_error_for_run() {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full");
    let Ok(full) = full else {
        eprintln!("no /dev/full on this machine: skipped");
        return;
    };
    for json in [false, true] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_grainrig"));
        cmd.args(["run", DROP]).current_dir(root());
        if json {
            cmd.arg("--json");
        }
        let o = cmd
            .stdout(Stdio::from(full.try_clone().unwrap()))
            .output()
            .unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("writing the report to standard output"), "{e}");
    }
}

/// Ctrl-C during a long run: exit 130, no half-written temporary file left, and a message
/// saying which files are complete.
#[test]
fn ctrl_c_stops_cleanly_and_says_what_was_written() {
    let dir = scratch();
    let out = dir.path().join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .args([
            "run",
            "rigs/container-vertical-50hz.toml",
            "--set",
            "shaking.duration_s=60",
            "--out-dir",
            out.to_str().unwrap(),
        ])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let t = Instant::now();
    let o = child.wait_with_output().unwrap();
    assert!(
        t.elapsed() < Duration::from_secs(20),
        "did not stop promptly"
    );
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("interrupted"), "{e}");
    assert!(
        e.contains("no output file was written") || e.contains("complete files written"),
        "{e}"
    );
    let left: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.flatten().map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(
        left.iter().all(|n| !n.to_string_lossy().contains(".tmp-")),
        "{left:?}"
    );
}

// ---------------------------------------------------------------------------------------
// The scene parser under generated documents.

fn keys() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "kind",
        "title",
        "time_step_s",
        "box.inner_size_m",
        "box.lid",
        "particles.count",
        "particles.diameter_m",
        "particles.mass_kg",
        "shaking.frequency_hz",
        "shaking.duration_s",
        "shaking.direction",
        "sphere.diameter_m",
        "sphere.mass_kg",
        "impact.velocity_m_s",
        "integration.time_step_s",
        "material.model",
        "material.prony",
        "specimen.model",
        "specimen.count",
        "excitation.frequency_hz",
        "loops",
        "map.points",
        "a.b.c",
        "\"q\".x",
        "packing.seed",
        "output_dir",
        "dem.scene",
    ])
    .prop_map(str::to_string)
}

fn values() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "\"container\"",
            "\"drop-test\"",
            "\"particle-rig\"",
            "\"sdof-slider\"",
            "\"lowamp\"",
            "nan",
            "inf",
            "-inf",
            "-1",
            "0",
            "1e308",
            "-0.07",
            "1e-300",
            "18446744073709551616",
            "[]",
            "[1, 2]",
            "[0.06, 0.06]",
            "{}",
            "{ a = 1 }",
            "true",
            "\"\"",
            "\"../../../../etc/passwd\"",
            "[[1]]",
            "\"vertical\"",
            "2024-01-01",
        ])
        .prop_map(str::to_string),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        "[a-z0-9 ._\\[\\]=\"-]{0,40}",
    ]
}

fn document() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::collection::vec((keys(), values()), 0..14).prop_map(|kv| {
            kv.into_iter().map(|(k, v)| format!("{k} = {v}\n")).collect::<String>()
        }),
        1 => prop::collection::vec(any::<u8>(), 0..300)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        1 => prop::collection::vec(
            prop::sample::select(vec!["[box]\n", "[[loops]]\n", "kind = \"container\"\n",
                "kind = \"drop-test\"\n", "x = 1\n", "[", "]", "=", "\"", "\n", "#c\n",
                "a.b = 1\n", "[a.b]\n", "'''\n"]), 0..30)
            .prop_map(|p| p.concat()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]
    /// Parse, read back, override and load (deserialise and validate every kind): no panic,
    /// and each document takes milliseconds (no hang). Nothing is run.
    #[test]
    fn scene_parser_never_panics(text in document(), set_key in keys(), set_val in values()) {
        let t = Instant::now();
        let path = std::path::Path::new("/nonexistent/generated.toml");
        if let Ok(mut doc) = grainrig::scene::SceneDoc::from_text(path, &text) {
            let _ = doc.kind();
            let _ = doc.get(&set_key);
            let _ = doc.line_of(&set_key);
            let _ = doc.set(&set_key, &set_val);
            let _ = doc.fingerprint();
            let _ = grainrig::scene::container::load(&doc);
            let _ = grainrig::scene::drop_test::load(&doc);
            let _ = grainrig::scene::particle_rig::load(&doc);
            let _ = grainrig::scene::sdof_slider::load(&doc);
            let _ = grainrig::scene::lowamp::load(&doc);
        }
        prop_assert!(t.elapsed() < Duration::from_secs(2), "slow document: {text:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Every command's JSON on the fixtures and bundled scenes: no null, NaN or infinity.

/// The analysers on the fixtures (the README's examples).
#[test]
fn json_walk_analyse() {
    let s = "fixtures/signal/";
    let f = |n: &str| format!("{s}{n}");
    let cal = f("empty_container_lag1deg.csv");
    let lag = f("mass_dashpot_lag1deg.csv");
    let two = f("mass_dashpot_44_130hz.csv");
    let kv = f("kv_rig_44hz.csv");
    let runs: Vec<Vec<String>> = vec![
        vec!["power".into(), lag.clone(), "--calibration".into(), cal],
        vec!["power".into(), two.clone(), "--welch".into()],
        vec![
            "power".into(),
            two,
            "--frequency-hz".into(),
            "44,130".into(),
        ],
        vec!["power".into(), f("daq_export_60hz.csv.gz")],
        vec![
            "power".into(),
            f("daq_volts_60hz.csv"),
            "--sensitivity".into(),
            "force=2.25mV/N,accel=10.2mV/g".into(),
        ],
        vec!["power".into(), f("decimal_comma_44hz.csv")],
        vec![
            "loop".into(),
            kv.clone(),
            "--bias-stiffness-n-per-m".into(),
            "19770".into(),
            "--moving-mass-kg".into(),
            "0.070".into(),
            "--particles".into(),
            "3".into(),
            "--loss-offset".into(),
            "0.034".into(),
        ],
        vec![
            "loop".into(),
            kv,
            "--displacement-from".into(),
            "accel".into(),
        ],
        vec!["loop".into(), f("matlab_export_kv_44hz.csv")],
        vec![
            "loop".into(),
            f("kv_rig_44hz.wav"),
            "--channels".into(),
            "force_n,disp_m,accel_m_s2".into(),
            "--scale".into(),
            "force_n=20,disp_m=2e-4,accel_m_s2=20".into(),
        ],
        vec![
            "energy".into(),
            f("energy_transient.csv"),
            "--frequency-hz".into(),
            "50".into(),
        ],
        vec![
            "spectrum".into(),
            f("welch_input.csv"),
            "--nperseg".into(),
            "512".into(),
        ],
    ];
    for r in runs {
        let mut args: Vec<&str> = vec!["analyse"];
        args.extend(r.iter().map(String::as_str));
        args.push("--json");
        json_walk(&args);
    }
}

/// The material commands on the fixtures.
#[test]
fn json_walk_material() {
    let dir = scratch();
    let model = dir.path().join("blue.toml");
    let m = model.to_str().unwrap();
    let d = "fixtures/material/dmta_blue_elastomer.csv";
    json_walk_schema(
        &["material", "master", "--data", d, "--json"],
        "material-master",
    );
    json_walk_schema(
        &[
            "material",
            "master",
            "--data",
            d,
            "--reference-c",
            "15",
            "--shift",
            "given-wlf",
            "--json",
        ],
        "material-master",
    );
    json_walk_schema(
        &[
            "material",
            "master",
            "--data",
            "fixtures/material/dmta_blue_elastomer_trios.txt",
            "--json",
        ],
        "material-master",
    );
    json_walk_schema(
        &[
            "material",
            "fit",
            "--data",
            d,
            "--terms",
            "20",
            "--compare",
            "fixtures/material/prony_table_3_1_20c.csv@20",
            "--out",
            m,
            "--json",
        ],
        "material-fit",
    );
    json_walk_schema(
        &[
            "material",
            "query",
            "--model",
            m,
            "--temperature-c",
            "10",
            "--frequency-hz",
            "200",
            "--json",
        ],
        "material-query",
    );
    json_walk_schema(
        &[
            "material",
            "kv",
            "--model",
            m,
            "--temperature-c",
            "20",
            "--frequency-hz",
            "100",
            "--band-hz",
            "10,1000",
            "--json",
        ],
        "material-kv",
    );
}

/// Every bundled scene that runs in seconds, as it is.
#[test]
fn json_walk_run_bundled_scenes() {
    let mut n = 0;
    for e in std::fs::read_dir(root().join("rigs")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.ends_with(".toml") || name.starts_with("container-") || name.ends_with("-dem.toml")
        {
            continue;
        }
        let p = format!("rigs/{name}");
        let v = json_walk(&["run", &p, "--json"]);
        assert!(v.as_object().is_some_and(|m| !m.is_empty()), "{p}");
        n += 1;
    }
    assert!(n >= 20, "only {n} scenes walked");
}

/// The container scenes, shortened to about six cycles of their drive (a Table 6.1 scene to
/// two of its points): their JSON has the keys of a full run.
#[test]
fn json_walk_run_container_scenes() {
    for e in std::fs::read_dir(root().join("rigs")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.starts_with("container-") {
            continue;
        }
        let p = format!("rigs/{name}");
        let doc = grainrig::scene::SceneDoc::read(&root().join(&p)).unwrap();
        // The large beds (2 000 to 200 000 spheres) take minutes to prepare: their JSON is
        // checked on an 800-sphere tiled bed (tests/run_schema.rs) and their packing in
        // tests/dem_tiles.rs.
        if doc.get_f64("particles.count").is_some_and(|n| n > 1000.0) {
            continue;
        }
        let f = doc.get_f64("shaking.frequency_hz").unwrap_or(80.0);
        let d = (6.0 / f).max(0.1);
        let mut args = vec![
            "run".to_string(),
            p.clone(),
            "--json".into(),
            "--set".into(),
            format!("shaking.duration_s={d}"),
            "--set".into(),
            format!("shaking.transient_s={}", d / 5.0),
        ];
        if doc.get("shaking.points").is_some() {
            args.extend([
                "--set".into(),
                "shaking.points=[{ frequency_hz = 80.0, displacement_amplitude_m = 1e-5, \
                 reference_power_w = 1.8e-3, reference_friction_fraction = 0.44 }, \
                 { frequency_hz = 300.0, displacement_amplitude_m = 1e-7 }]"
                    .into(),
            ]);
        }
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        json_walk(&a);
    }
}

/// Studies: the analytic Sobol study, and the stability matrix's JSON.
#[test]
fn json_walk_sweep_and_stability() {
    let dir = scratch();
    let d = |s: &str| dir.path().join(s).to_str().unwrap().to_string();
    json_walk_schema(
        &[
            "sweep",
            "rigs/studies/ishigami-sobol.toml",
            "--out-dir",
            &d("sobol"),
            "--json",
        ],
        "sweep",
    );
    let mut parts = Vec::new();
    for k in 1..=2 {
        let v = json_walk_schema(
            &[
                "sweep",
                "rigs/studies/ishigami-sobol.toml",
                "--shard",
                &format!("{k}/2"),
                "--out-dir",
                &d(&format!("s{k}")),
                "--json",
            ],
            "sweep",
        );
        parts.extend(
            v["files_written"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(|f| f.as_str())
                .filter(|f| f.contains(".shard-") && f.ends_with(".json"))
                .map(String::from),
        );
    }
    assert_eq!(parts.len(), 2, "{parts:?}");
    let merged = d("merged");
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out-dir", &merged, "--json"]);
    json_walk_schema(&args, "merge");
    json_walk_schema(
        &[
            "precision",
            "analytic:power-trace",
            "--vary",
            "record_cycles=5,10,20",
            "--reference",
            "record_cycles=200",
            "--output",
            "power_w",
            "--plot-dir",
            &d("prec"),
            "--json",
        ],
        "precision",
    );
    let v = json_walk_schema(&["stability", "--only", "drop", "--json"], "stability");
    assert_eq!(v["failed"], 0, "{v}");
}

/// A long scene value is quoted as a short excerpt, a 1 MB line is refused as a line and a
/// 10 MB file as too large for a scene, none echoed whole.
#[test]
fn long_scene_values_quoted_short() {
    let dir = scratch();
    let big = "x".repeat(1 << 20);
    let p = write(
        dir.path(),
        "kind.toml",
        &format!("kind = \"{}\"\n", "k".repeat(50_000)),
    );
    let o = grainrig(&["run", p.to_str().unwrap()]);
    assert!(!o.ok);
    assert!(
        o.stderr.contains("unknown scene kind") && o.stderr.len() < 1000,
        "{} bytes",
        o.stderr.len()
    );
    let p = write(
        dir.path(),
        "line.toml",
        &format!("kind = \"drop-test\"\ntitle = \"{big}\"\n"),
    );
    let o = grainrig(&["run", p.to_str().unwrap()]);
    assert!(!o.ok);
    assert!(
        o.stderr.contains("line 2") && o.stderr.len() < 1000,
        "{}",
        &o.stderr[..o.stderr.len().min(300)]
    );
    let p = write(dir.path(), "huge.toml", &"x".repeat(10 << 20));
    let o = grainrig(&["run", p.to_str().unwrap()]);
    assert!(!o.ok);
    assert!(
        o.stderr.contains("is not a scene file") && o.stderr.len() < 1000,
        "{}",
        o.stderr
    );
}
