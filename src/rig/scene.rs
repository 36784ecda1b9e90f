//! Scene files (`rigs/*.toml`): every scene has a top-level `kind` naming the virtual
//! experiment; the builder for that kind validates the rest (unknown keys are errors) and
//! constructs only what the scene names.

use crate::error::{Error, InputError, Result};
use crate::report::Report;
use std::path::{Path, PathBuf};

/// Options of a run that are not physics (they never change the result).
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Where to write figures, if anywhere.
    pub plot_dir: Option<PathBuf>,
    /// SVG instead of PNG figures.
    pub svg: bool,
    /// Where to write traces and output files (overrides the scene's `output_dir`).
    pub out_dir: Option<PathBuf>,
    /// Also run at half the time step and report the difference as the error estimate.
    pub halve_dt: bool,
    /// Show a progress bar (only when stderr is a terminal).
    pub progress: bool,
}

impl RunOptions {
    /// Path of a figure named `stem` in the plot directory, with the chosen extension.
    pub fn plot_path(&self, stem: &str) -> Option<PathBuf> {
        self.plot_dir
            .as_ref()
            .map(|d| d.join(format!("{stem}.{}", if self.svg { "svg" } else { "png" })))
    }
}

/// Parse a scene file into a TOML table, with file/line context on syntax errors.
pub fn parse_toml(path: &Path, text: &str) -> Result<toml::Table> {
    text.parse::<toml::Table>().map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
        let mut ie = InputError::new(path, e.message().to_string());
        if let Some(l) = line {
            ie = ie.at_line(l);
        }
        Error::Input(ie)
    })
}

/// Deserialize a scene into a typed struct, with file/line/field context on errors.
pub fn from_toml<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    toml::from_str::<T>(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
        let mut ie = InputError::new(path, e.message().to_string());
        if let Some(l) = line {
            ie = ie.at_line(l);
        }
        Error::Input(ie)
    })
}

/// Read a scene file and run it, dispatching on its `kind`.
pub fn run_file(path: &Path, opts: &RunOptions) -> Result<Report> {
    let text = crate::io::read_to_string(path)?;
    let table = parse_toml(path, &text)?;
    let kind = match table.get("kind") {
        Some(toml::Value::String(s)) => s.clone(),
        _ => {
            return Err(InputError::new(
                path,
                "the scene needs a top-level `kind = \"…\"` naming the experiment",
            )
            .field("kind")
            .into())
        }
    };
    // Each virtual experiment adds its arm here.
    match kind.as_str() {
        "container" => crate::rig::container::run_scene(path, &text, opts),
        "lowamp" => crate::lowamp::scene::run(path, &text, opts),
        "drop-test" => crate::rig::drop::run_scene(path, &text, opts),
        "particle-rig" => crate::rig::particle::run_scene(path, &text, opts),
        "sdof-slider" => crate::rig::sdof::run_scene(path, &text, opts),
        other => Err(
            InputError::new(path, format!("unknown scene kind '{other}'"))
                .field("kind")
                .into(),
        ),
    }
}
