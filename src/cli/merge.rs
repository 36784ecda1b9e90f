//! `grainrig merge PARTIAL… [--out-dir DIR] [--json] [--svg] [--no-plots]` — join the
//! partial results of `grainrig sweep --shard K/N` into the study's table, JSON and figures,
//! exactly as an unsharded run writes them.

use anyhow::Context;
use grainrig::study::{self as study, RunControl, StudyRun};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `grainrig merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Partial results (`<stem>.shard-K-of-N.json`), every shard of one study exactly once.
    #[arg(required = true)]
    pub partials: Vec<PathBuf>,
    /// Output directory (default: the folder of the first partial).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Figures as SVG instead of PNG.
    #[arg(long)]
    pub svg: bool,
    /// Write no figures.
    #[arg(long)]
    pub no_plots: bool,
}

/// Run `grainrig merge`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let clock = Instant::now();
    let m = study::merge(&a.partials)?;
    let out_dir = a.out_dir.clone().unwrap_or_else(|| {
        a.partials[0]
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from("."))
    });
    let ctl = RunControl {
        plots: !a.no_plots,
        svg: a.svg,
        ..RunControl::default()
    };
    let out = study::run::write_outputs(
        &m.study,
        &m.fingerprint,
        &m.experiment_fingerprint,
        &m.records,
        &out_dir,
        &ctl,
    )
    .with_context(|| format!("merge of study {}", m.study.stem))?;
    let n = m.records.len();
    let r = StudyRun {
        fingerprint: m.fingerprint.clone(),
        experiment_fingerprint: m.experiment_fingerprint.clone(),
        points_total: n,
        points_in_part: n,
        points_reused: n,
        points_run: 0,
        complete: true,
        run_time_s: clock.elapsed().as_secs_f64(),
        point_time_s: 0.0,
        files: out.files,
        records: m.records,
        phases: out.phases,
        sensitivity: out.sensitivity,
        thesis: out.thesis,
    };
    super::sweep::emit(&m.study, &r, None, a.json)?;
    Ok(())
}
