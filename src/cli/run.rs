//! `grainrig run SCENE.toml [--json] [--strict] [--plot-dir DIR] [--out-dir DIR] [--halve-dt]
//! [--threads N] [--set KEY=VALUE …]`
//!
//! Before the run: the output directories are checked writable, the thread count is capped
//! to the machine. After it: the result is checked ([`grainrig::scene::checks`]) — a
//! non-finite number fails, a result outside its physical bounds is a warning (an error
//! under `--strict`, after the report is printed). A failing standard output is an error.
//! Ctrl-C stops the run, removes half-written temporary files and says which files are
//! complete.

use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

/// Arguments of `grainrig run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (rigs/*.toml).
    pub scene: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Treat warnings (a result outside its physical bounds) as errors: the report is
    /// printed, then the command exits non-zero.
    #[arg(long)]
    pub strict: bool,
    /// Write the scene's figures (PNG; SVG with --svg) into this directory.
    #[arg(long)]
    pub plot_dir: Option<PathBuf>,
    /// Write figures as SVG instead of PNG.
    #[arg(long)]
    pub svg: bool,
    /// Write the scene's traces and other output files into this directory
    /// (default: the scene's own `output_dir`, if it names one; otherwise nothing is written).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Also run at half the time step and report the difference as the error estimate.
    #[arg(long)]
    pub halve_dt: bool,
    /// Number of worker threads (default: all cores; more than the machine has are capped
    /// to it): operating points in parallel, and the DEM force loop of beds of 2 000
    /// particles or more. Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override a scene key before running: `--set shaking.frequency_hz=90` (dotted path,
    /// TOML value; repeat for several keys).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// The thread count to use for a request of `n`: at least 1, at most the machine's cores
/// (a pool of 100 000 threads would exhaust the machine before it computed anything).
/// Returns the count and, when it was capped, a note saying so.
pub fn cap_threads(n: usize) -> (usize, Option<String>) {
    let cores = std::thread::available_parallelism()
        .map(|c| c.get())
        .unwrap_or(1);
    if n == 0 {
        (1, Some("--threads 0: using 1 thread".into()))
    } else if n > cores {
        (
            cores,
            Some(format!(
                "--threads {n}: capped to the {cores} cores of this machine"
            )),
        )
    } else {
        (n, None)
    }
}

/// Start the global thread pool for `--threads` (capped to the machine; a note on stderr
/// when capped).
pub fn start_pool(threads: Option<usize>) {
    if let Some(n) = threads {
        let (n, note) = cap_threads(n);
        if let Some(note) = note {
            eprintln!("grainrig: {note}");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
}

/// What Ctrl-C needs to know to stop cleanly: the directories the run writes into, and
/// when it started (files changed since then are this run's).
#[derive(Debug, Default)]
struct Watch {
    dirs: Vec<PathBuf>,
    started: Option<SystemTime>,
}

/// On Ctrl-C (SIGINT/SIGTERM): remove this process's half-written temporary files
/// (`.NAME.tmp-PID`, see [`grainrig::io::write_atomic`]), list the complete files this run
/// wrote, and exit with status 130. Every output is written to a temporary name and renamed,
/// so a listed file is whole and an unlisted one was not written.
fn install_interrupt(watch: Arc<Mutex<Watch>>) {
    let _ = ctrlc::set_handler(move || {
        let w = watch.lock().map(|w| (w.dirs.clone(), w.started));
        let (dirs, started) = w.unwrap_or_default();
        let (complete, removed) = sweep_outputs(&dirs, started);
        let mut msg = String::from("grainrig: interrupted; the run stopped before its report");
        if complete.is_empty() {
            msg.push_str("; no output file was written");
        } else {
            msg.push_str(&format!(
                "; complete files written: {}",
                complete
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if !removed.is_empty() {
            msg.push_str(&format!(
                "; removed {} half-written temporary file(s)",
                removed.len()
            ));
        }
        eprintln!("{msg}");
        std::process::exit(130);
    });
}

/// Remove this process's temporary files in `dirs`; return the files changed since
/// `started` (complete outputs) and the temporary files removed.
fn sweep_outputs(dirs: &[PathBuf], started: Option<SystemTime>) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let tag = format!(".tmp-{}", std::process::id());
    let (mut complete, mut removed) = (Vec::new(), Vec::new());
    for d in dirs {
        let Ok(entries) = std::fs::read_dir(d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if name.ends_with(&tag) {
                if std::fs::remove_file(&p).is_ok() {
                    removed.push(p);
                }
                continue;
            }
            if name.starts_with(".grainrig-probe-") {
                let _ = std::fs::remove_file(&p);
                continue;
            }
            let fresh = match (started, e.metadata().and_then(|m| m.modified())) {
                (Some(s), Ok(m)) => m >= s,
                _ => false,
            };
            if fresh && p.is_file() {
                complete.push(p);
            }
        }
    }
    complete.sort();
    (complete, removed)
}

/// The directories a scene run may write into: `--out-dir`/`--plot-dir` and the scene's own
/// `output_dir`/`output.dir` (relative to the scene file).
fn output_dirs(a: &Args, doc: &grainrig::scene::SceneDoc) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = a.out_dir.iter().chain(a.plot_dir.iter()).cloned().collect();
    if a.out_dir.is_none() {
        for key in ["output_dir", "output.dir"] {
            if let Some(d) = doc.get(key) {
                dirs.push(doc.resolve(Path::new(d.trim_matches('"'))));
            }
        }
    }
    dirs
}

/// Run `grainrig run`.
pub fn run(a: Args) -> anyhow::Result<()> {
    start_pool(a.threads);
    let mut doc = grainrig::scene::SceneDoc::read(&a.scene)?;
    for kv in &a.set {
        let Some((k, v)) = kv.split_once('=') else {
            anyhow::bail!("--set {kv}: expected KEY=VALUE (e.g. shaking.frequency_hz=90)");
        };
        doc.set(k.trim(), v.trim())?;
    }
    let watch = Arc::new(Mutex::new(Watch {
        dirs: output_dirs(&a, &doc),
        started: Some(SystemTime::now()),
    }));
    install_interrupt(watch);
    let opts = grainrig::scene::RunOptions {
        plot_dir: a.plot_dir,
        svg: a.svg,
        out_dir: a.out_dir,
        halve_dt: a.halve_dt,
        progress: grainrig::progress::visible(),
    };
    let outcome = grainrig::scene::run(&doc, &opts)?;
    outcome
        .report
        .emit(a.json)
        .context("writing the report to standard output")?;
    if a.strict && !outcome.warnings.is_empty() {
        anyhow::bail!(
            "--strict: {} result(s) outside their physical bounds: {}",
            outcome.warnings.len(),
            outcome
                .warnings
                .iter()
                .map(|w| w.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    Ok(())
}
