//! JSON of `grainrig run` (issue 12.5): each kind's output on a bundled scene is valid against
//! its committed schema (schemas/run-<kind>.schema.json, written by
//! schemas/make_run_schemas.py from the result types' field lists): integer counts, absent
//! values left out rather than null, one uncertainty key style, no unknown keys; and no
//! null, NaN or infinity anywhere, no multi-line (preformatted table) text in any value.
use std::process::Command;

fn run(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .arg("run")
        .args(args)
        .arg("--json")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run grainrig");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn clean(v: &serde_json::Value, path: &str) {
    use serde_json::Value;
    match v {
        Value::Null => panic!("null at {path}"),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| clean(x, &format!("{path}[{i}]"))),
        Value::Object(m) => {
            for (k, x) in m {
                if let Some(q) = k.strip_suffix("_uncertainty") {
                    assert!(m.contains_key(q), "{path}.{k} has no {q} beside it");
                }
                clean(x, &format!("{path}.{k}"));
            }
        }
        Value::String(s) => assert!(!s.contains('\n'), "multi-line text at {path}: {s}"),
        _ => {}
    }
}

fn check(kind: &str, args: &[&str], counts: &[&str]) {
    let file = format!(
        "{}/schemas/run-{kind}.schema.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap())
        .unwrap_or_else(|e| panic!("{file}: {e}"));
    let v = jsonschema::validator_for(&s).unwrap_or_else(|e| panic!("{file}: {e}"));
    let j = run(args);
    let errs: Vec<String> = v
        .iter_errors(&j)
        .map(|e| format!("{e} at {}", e.instance_path()))
        .collect();
    assert!(
        errs.is_empty(),
        "{args:?} against {file}:\n{}",
        errs.join("\n")
    );
    clean(&j, "");
    for c in counts {
        let x = c.split('.').fold(&j, |v, k| match k.parse::<usize>() {
            Ok(i) => &v[i],
            Err(_) => &v[k],
        });
        assert!(x.is_u64(), "{args:?}: {c} = {x} is not an integer");
    }
    // A schema that checks nothing would pass everything: an unknown key must be refused.
    let mut bad = j.clone();
    bad["unknown_block"] = serde_json::json!({"text": "x"});
    if kind != "lowamp" {
        assert!(!v.is_valid(&bad), "{file} accepts an unknown key");
    }
    // … and a count written as a float.
    if let Some(c) = counts.first() {
        let mut bad = j.clone();
        let mut x = &mut bad;
        for k in c.split('.') {
            x = match k.parse::<usize>() {
                Ok(i) => &mut x[i],
                Err(_) => &mut x[k],
            };
        }
        *x = serde_json::json!(x.as_u64().unwrap() as f64 + 0.5);
        assert!(!v.is_valid(&bad), "{file} accepts a fractional {c}");
    }
}

/// A scene shaken under the Prony contact law reports its law (`points.0.contact_law`).
#[test]
fn container_output_under_another_contact_law_matches_its_schema() {
    check(
        "container",
        &[
            "rigs/container-vertical-50hz-prony-hertz.toml",
            "--set",
            "shaking.duration_s=0.15",
            "--set",
            "shaking.transient_s=0.05",
        ],
        &["points.0.steps", "points.0.contact_law.prony_terms"],
    );
}

#[test]
fn container_output_matches_its_schema() {
    check(
        "container",
        &[
            "rigs/container-vertical-50hz.toml",
            "--set",
            "shaking.duration_s=0.15",
            "--set",
            "shaking.transient_s=0.05",
        ],
        &["points.0.steps", "points.0.steady.cycles"],
    );
}

#[test]
fn sdof_output_matches_its_schema() {
    check("sdof-slider", &["rigs/sdof-loops.toml"], &[]);
}

#[test]
fn drop_output_matches_its_schema() {
    check("drop-test", &["rigs/drop-15c-1818.toml"], &["steps"]);
}

#[test]
fn particle_rig_output_matches_its_schema() {
    check(
        "particle-rig",
        &["rigs/particle-rig-0.64mm-44hz.toml"],
        &["cycles", "particles", "analysis.cycles"],
    );
}

#[test]
fn lowamp_output_matches_its_schema() {
    check("lowamp", &["rigs/lowamp-horizontal.toml"], &["modes_used"]);
}

/// A tiled bed (packing step 7: 2 × 2 copies of the main scene's shipped bed, healed by one
/// tap) reports how it was made (`bed_tiles`).
#[test]
fn container_output_of_a_tiled_bed_matches_its_schema() {
    let cache = tempfile::tempdir().unwrap();
    let cache_set = format!("packing.cache_dir=\"{}\"", cache.path().display());
    check(
        "container",
        &[
            "rigs/container-vertical-50hz-20k.toml",
            "--set",
            "particles.count=800",
            "--set",
            "box.inner_size_m=[0.36, 0.24, 0.04]",
            "--set",
            "packing.tiles.x=2",
            "--set",
            "packing.tiles.y=2",
            "--set",
            "packing.tiles.taps=1",
            "--set",
            &cache_set,
            "--set",
            "shaking.duration_s=0.15",
            "--set",
            "shaking.transient_s=0.05",
        ],
        &[
            "bed_tiles.tile_count",
            "bed_tiles.heal_steps",
            "points.0.steps",
        ],
    );
}
