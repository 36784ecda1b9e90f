//! `grainrig run SCENE.toml [--json] [--plot-dir DIR] [--out-dir DIR] [--halve-dt] [--set KEY=VALUE …]`

use std::path::PathBuf;

/// Arguments of `grainrig run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (rigs/*.toml).
    pub scene: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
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
    /// Number of worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override a scene key before running: `--set shaking.frequency_hz=90` (dotted path,
    /// TOML value; repeat for several keys).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Run `grainrig run`.
pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(n) = a.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
            .ok();
    }
    let mut doc = grainrig::scene::SceneDoc::read(&a.scene)?;
    for kv in &a.set {
        let Some((k, v)) = kv.split_once('=') else {
            anyhow::bail!("--set {kv}: expected KEY=VALUE (e.g. shaking.frequency_hz=90)");
        };
        doc.set(k.trim(), v.trim())?;
    }
    let opts = grainrig::scene::RunOptions {
        plot_dir: a.plot_dir,
        svg: a.svg,
        out_dir: a.out_dir,
        halve_dt: a.halve_dt,
        progress: grainrig::progress::visible(),
    };
    let outcome = grainrig::scene::run(&doc, &opts)?;
    outcome.report.emit(a.json);
    Ok(())
}
