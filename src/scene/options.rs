//! Options of a run that are not physics (they never change the result) and the rules
//! for where a run writes: `--out-dir` wins over the scene's own output directory (which is
//! relative to the scene file); figures go to `--plot-dir`; every file is named
//! `<scene stem>-<what>.<ext>` ([`crate::io::OutputPlan`]).

use crate::error::{Error, Result};
use crate::io::OutputPlan;
use std::path::{Path, PathBuf};

/// Options of a run that are not physics.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Where to write figures, if anywhere.
    pub plot_dir: Option<PathBuf>,
    /// SVG instead of PNG figures.
    pub svg: bool,
    /// Where to write traces and output files (overrides the scene's own directory).
    pub out_dir: Option<PathBuf>,
    /// Also run at half the time step and report the difference as the error estimate.
    pub halve_dt: bool,
    /// Show a progress bar (only when stderr is a terminal).
    pub progress: bool,
}

impl RunOptions {
    /// The output plan of a scene named `stem`, whose own output directory (already
    /// resolved against the scene file) is `scene_dir`.
    pub fn plan(&self, stem: &str, scene_dir: Option<&Path>) -> OutputPlan {
        OutputPlan {
            dir: self
                .out_dir
                .clone()
                .or_else(|| scene_dir.map(Path::to_path_buf)),
            plot_dir: self.plot_dir.clone(),
            stem: stem.to_string(),
            svg: self.svg,
        }
    }

    /// [`Self::plan`], with its directories checked writable first ([`check_dir_writable`]):
    /// a run that could not write its results fails before it simulates anything.
    pub fn checked_plan(&self, stem: &str, scene_dir: Option<&Path>) -> Result<OutputPlan> {
        let plan = self.plan(stem, scene_dir);
        for d in plan.dir.iter().chain(plan.plot_dir.iter()) {
            check_dir_writable(d)?;
        }
        Ok(plan)
    }

    /// Check `--out-dir` and `--plot-dir` writable ([`check_dir_writable`]) before any work.
    pub fn check_writable(&self) -> Result<()> {
        for d in self.out_dir.iter().chain(self.plot_dir.iter()) {
            check_dir_writable(d)?;
        }
        Ok(())
    }
}

/// Create `dir` if needed and write (then remove) a probe file in it, so an output path
/// under a regular file, on a read-only disk or without permission fails before a run
/// rather than after it, when its results would be lost.
pub fn check_dir_writable(dir: &Path) -> Result<()> {
    let fail = |what: &str, e: std::io::Error| Error::Io {
        path: dir.to_path_buf(),
        source: std::io::Error::new(
            e.kind(),
            format!("output directory {what} ({e}); checked before the run, nothing was simulated"),
        ),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(fail(
            "is not a directory",
            std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "a file of that name exists",
            ),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| fail("cannot be created", e))?;
    let probe: PathBuf = dir.join(format!(".grainrig-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| fail("is not writable", e))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
