//! Helpers shared by the integration tests (`mod common;` at the top of a test file).
//!
//! - [`scratch`]: a private scratch directory per call (`tempfile::TempDir`, removed when
//!   dropped), so tests running as threads of one `cargo test` process never share a
//!   directory or a file name. Keep the `TempDir` alive while its files are used.
//! - [`root`], [`fixture`]: paths inside the repository (tests read nothing outside it).
//! - [`grainrig`], [`grainrig_json`]: run the `grainrig` binary built for this test run
//!   (`CARGO_BIN_EXE_grainrig`) from the repository root.
//! - [`write`], [`rel`], [`input_err`]: small helpers several suites wrote for themselves.
//! - [`signal`]: closed-form trace generators for the analyser tests.
//! - [`scene`]: scene documents from text, runs through the scene layer, the typed result of
//!   each kind, JSON comparison without wall-clock keys.
//! - [`dem`]: two DEM worlds compared bit for bit.
#![allow(dead_code)]

pub mod dem;
pub mod scene;
pub mod signal;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root (the package's manifest directory).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A file under `fixtures/`, e.g. `fixture("material/dmta_blue_elastomer.csv")`.
pub fn fixture(rel_path: &str) -> PathBuf {
    root().join("fixtures").join(rel_path)
}

/// A fresh, private scratch directory (deleted when the returned value is dropped).
pub fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("grainrig-test-")
        .tempdir()
        .expect("create a scratch directory")
}

/// Write `text` to `dir/name` and return the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
    p
}

/// What a run of the binary returned.
#[derive(Debug)]
pub struct Output {
    /// Exit status 0.
    pub ok: bool,
    pub stdout: String,
    pub stderr: String,
}

/// Run `grainrig ARGS…` from the repository root (relative fixture paths work).
pub fn grainrig(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run the grainrig binary");
    Output {
        ok: o.status.success(),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

/// Run `grainrig ARGS…`, require exit 0 and parse stdout as JSON.
pub fn grainrig_json(args: &[&str]) -> serde_json::Value {
    let o = grainrig(args);
    assert!(o.ok, "grainrig {args:?} failed: {}", o.stderr);
    serde_json::from_str(&o.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", o.stdout))
}

/// Relative error |got − want| / |want|.
pub fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// The input error inside `e`; panics (naming it) on any other error.
pub fn input_err(e: grainrig::Error) -> grainrig::InputError {
    match e {
        grainrig::Error::Input(i) => i,
        other => panic!("expected an input error, got {other}"),
    }
}
