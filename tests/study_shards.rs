//! Shards and merge: shards 1/3 + 2/3 + 3/3 merged equal the unsharded study bit for bit
//! (grid and sensitivity designs); merge refuses partials of different studies, overlapping
//! partials and missing shards, each with a clear error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn grainrig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn err(out: Output) -> String {
    assert!(!out.status.success(), "expected a failure");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const GRID: &[&str] = &[
    "sweep",
    "analytic:damper",
    "--vary",
    "acceleration_amplitude_g=0.5:6:10",
    "--vary",
    "frequency_hz=10,50,130",
    "--set",
    "friction_force_n=0.01",
    "--quiet",
];

fn run_in(base: &[&str], extra: &[&str], dir: &Path) -> Output {
    let mut a: Vec<&str> = base.to_vec();
    a.extend_from_slice(extra);
    a.extend_from_slice(&["--out-dir", s(dir)]);
    grainrig(&a)
}

/// Run shards 1..=n each in its own directory (as separate cluster nodes would); return the
/// partial files.
fn shards(base: &[&str], n: usize, root: &Path) -> Vec<PathBuf> {
    (1..=n)
        .map(|k| {
            let dir = root.join(format!("shard{k}"));
            let spec = format!("{k}/{n}");
            let out = ok(run_in(base, &["--shard", &spec, "--json"], &dir));
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let files: Vec<String> = v["files_written"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f.as_str().unwrap().to_string())
                .collect();
            let partial = files
                .iter()
                .find(|f| f.ends_with(&format!(".shard-{k}-of-{n}.json")))
                .unwrap_or_else(|| panic!("no partial among {files:?}"));
            PathBuf::from(partial)
        })
        .collect()
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for n in names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
        );
        assert!(
            x == y,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn merged_shards_equal_the_unsharded_grid_bit_for_bit() {
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    ok(run_in(GRID, &[], &whole));
    let parts = shards(GRID, 3, root.path());
    let merged = root.path().join("merged");
    let mut args = vec!["merge", "--out-dir", s(&merged)];
    // Any order of the partials.
    args.extend([s(&parts[2]), s(&parts[0]), s(&parts[1])]);
    let out = ok(grainrig(&args));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("files written:") && text.contains("damper-sweep.csv"),
        "{text}"
    );
    same_files(&whole, &merged, &["damper-sweep.csv", "damper-sweep.json"]);

    // Refusals.
    let e = err(grainrig(&["merge", s(&parts[0]), s(&parts[1])]));
    assert!(
        e.contains("points missing") && e.contains("shard 3/3"),
        "{e}"
    );
    let e = err(grainrig(&[
        "merge",
        s(&parts[0]),
        s(&parts[1]),
        s(&parts[2]),
        s(&parts[0]),
    ]));
    assert!(e.contains("overlap") && e.contains("point(s) 0, 3"), "{e}");
    let mut other: Vec<&str> = GRID.to_vec();
    other[7] = "friction_force_n=0.02";
    let odir = root.path().join("other");
    let op = shards(&other, 3, &odir);
    let e = err(grainrig(&["merge", s(&parts[0]), s(&parts[1]), s(&op[2])]));
    assert!(e.contains("different studies"), "{e}");
    // A directory holding another study's points is refused too.
    let e = err(run_in(&other, &[], &whole));
    assert!(e.contains("holds points of another study"), "{e}");
}

#[test]
fn merged_shards_equal_the_unsharded_sensitivity_study() {
    // A small Saltelli study of the Ishigami function: the merge reruns the analysis
    // (indices, intervals, regression) and must write the same bytes.
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("ish.toml");
    std::fs::write(
        &file,
        "scene = \"analytic:ishigami\"\n[sensitivity]\nsamples = 250\nseed = 5\n\
         bootstrap_resamples = 200\n\
         [[sensitivity.inputs]]\nkey = \"x1\"\nlow = -3.141592653589793\nhigh = 3.141592653589793\n\
         [[sensitivity.inputs]]\nkey = \"x2\"\nlow = -3.141592653589793\nhigh = 3.141592653589793\n\
         [[sensitivity.inputs]]\nkey = \"x3\"\nlow = -3.141592653589793\nhigh = 3.141592653589793\n",
    )
    .unwrap();
    let base = ["sweep", s(&file), "--quiet", "--no-plots"];
    let whole = root.path().join("whole");
    ok(run_in(&base, &[], &whole));
    let parts = shards(&base, 3, root.path());
    let merged = root.path().join("merged");
    let mut args = vec!["merge", "--no-plots", "--out-dir", s(&merged)];
    args.extend(parts.iter().map(|p| s(p)));
    ok(grainrig(&args));
    same_files(
        &whole,
        &merged,
        &["ish.csv", "ish.json", "ish-sensitivity.csv"],
    );
}
