//! `grainrig precision SCENE|analytic:NAME --vary KEY=… --reference KEY=VALUE --output NAME
//! [--output NAME…] [--set KEY=VALUE]… [--target-rel-error E] [--json] [--plot-dir DIR]
//! [--svg]` (`--quiet`, global: no progress bar) — error against run time (work–precision, [`grainrig::study::precision`]).

use grainrig::study::precision::work_precision;
use grainrig::study::spec;
use std::path::PathBuf;

/// Arguments of `grainrig precision`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A scene file (rigs/*.toml) or a built-in analytic experiment (analytic:power-trace).
    pub target: String,
    /// A numerical setting to vary: KEY=START:STOP:N[:log] or KEY=V1,V2,… (repeat for a grid).
    #[arg(
        long = "vary",
        value_name = "KEY=START:STOP:N|KEY=V1,V2,…",
        required = true
    )]
    pub vary: Vec<String>,
    /// Space every START:STOP:N range logarithmically.
    #[arg(long)]
    pub log: bool,
    /// Pair the axes point by point instead of taking every combination.
    #[arg(long)]
    pub zip: bool,
    /// The reference setting, KEY=VALUE (repeat, or comma-separated): the finest run, which
    /// every point is compared with. Its keys other than the varied ones apply to every point.
    #[arg(
        long = "reference",
        value_name = "KEY=VALUE",
        value_delimiter = ',',
        required = true
    )]
    pub reference: Vec<String>,
    /// Result(s) whose error is tabulated, with units in the name as `run --json` or the
    /// sweep table shows them (`power_w`, `rebound_velocity_m_s`, …; comma-separated).
    #[arg(
        long = "output",
        value_name = "NAME",
        value_delimiter = ',',
        required = true
    )]
    pub output: Vec<String>,
    /// A fixed override for every run (and the reference): KEY=VALUE (TOML value).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Relative error the recommended setting must meet for every output.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub target_rel_error: f64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the log–log work–precision figure into this directory.
    #[arg(long)]
    pub plot_dir: Option<PathBuf>,
    /// Figure as SVG instead of PNG.
    #[arg(long)]
    pub svg: bool,
}

fn parse_reference(items: &[String]) -> anyhow::Result<Vec<(String, f64)>> {
    items
        .iter()
        .map(|s| {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| anyhow::anyhow!("--reference {s}: expected KEY=VALUE"))?;
            let x: f64 = v
                .trim()
                .parse()
                .map_err(|_| anyhow::anyhow!("--reference {s}: '{}' is not a number", v.trim()))?;
            if !x.is_finite() {
                anyhow::bail!("--reference {s}: not a finite number");
            }
            Ok((k.trim().to_string(), x))
        })
        .collect()
}

/// Run `grainrig precision`.
pub fn run(a: Args) -> anyhow::Result<()> {
    use std::io::Write;
    let fixed = a
        .set
        .iter()
        .map(|s| spec::parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    let study = super::sweep::from_args(&a.target, &a.vary, a.log, a.zip, fixed)?;
    let exp = super::sweep::experiment(&study)?;
    let reference = parse_reference(&a.reference)?;
    let keys = study.keys();
    let points = study.design.points()?;
    let title = format!("{} over {}", study.target.display(), keys.join(", "));
    // the shared progress bar (drawn after 2 s on a terminal, unless the global --quiet);
    // it holds the terminal, so the runs inside draw none of their own
    let mut bar = grainrig::progress::Progress::new("precision", points.len() as u64 + 1, "runs");
    let wp = work_precision(
        &title,
        exp.as_ref(),
        &keys,
        &points,
        &reference,
        &a.output,
        a.target_rel_error,
        |i, _| bar.set(i as u64),
    )?;
    bar.finish();
    let mut files = Vec::new();
    if let Some(dir) = &a.plot_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot create the directory: {e}", dir.display()))?;
        let ext = if a.svg { "svg" } else { "png" };
        let path = dir.join(format!("{}-work-precision.{ext}", study.target.stem()));
        wp.figure(&path)?;
        files.push(path);
    }
    let text = if a.json {
        let mut v = serde_json::to_value(&wp)?;
        v["files_written"] = serde_json::json!(files);
        let mut t = serde_json::to_string_pretty(&v)?;
        t.push('\n');
        t
    } else {
        let mut t = wp.to_text();
        for f in &files {
            t.push_str(&format!("wrote {}\n", f.display()));
        }
        t
    };
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(|e| anyhow::anyhow!("cannot write the result to standard output: {e}"))?;
    Ok(())
}
