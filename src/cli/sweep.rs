//! `grainrig sweep SCENE|STUDY.toml|analytic:NAME [--vary key=start:stop:n | key=v1,v2,…]…
//! [--log] [--zip] [--set key=value]… [--threads N] [--out-dir DIR] [--shard K/N]
//! [--max-points N] [--json] [--quiet] [--svg] [--no-plots] [--bench [--bench-repeats R]]`

use anyhow::Context;
use grainrig::report::fmt_num;
use grainrig::study::design::{Axis, Combine, Design, Shard};
use grainrig::study::sensitivity::SensitivityResult;
use grainrig::study::spec::{self, Study};
use grainrig::study::{self as study, RunControl, StudyRun};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `grainrig sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A scene file (rigs/*.toml), a study file (rigs/studies/*.toml, which names its
    /// scene, grid or sample, overrides and outputs), or a built-in analytic test
    /// experiment (analytic:damper, analytic:ishigami, analytic:toy-bed).
    pub target: String,
    /// A varied key: KEY=START:STOP:N (N values, ends included; append :log for log
    /// spacing) or KEY=V1,V2,… (a list). Repeat for a grid (first key varies slowest).
    #[arg(long = "vary", value_name = "KEY=START:STOP:N|KEY=V1,V2,…")]
    pub vary: Vec<String>,
    /// Space every START:STOP:N range logarithmically.
    #[arg(long)]
    pub log: bool,
    /// Pair the axes point by point (equal lengths) instead of taking every combination.
    #[arg(long)]
    pub zip: bool,
    /// A fixed override for every point: KEY=VALUE (VALUE as in the scene file, TOML).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory (default out/<stem>); finished points are kept in DIR/points and
    /// a rerun skips them.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Run only the K-th of N disjoint parts and write a partial result for
    /// `grainrig merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Run at most this many new points, then stop (a later run continues).
    #[arg(long)]
    pub max_points: Option<usize>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Figures as SVG instead of PNG.
    #[arg(long)]
    pub svg: bool,
    /// Write no figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Benchmark: run the whole sweep in memory on 1 and 2 threads and print a timing table
    /// (nothing is stored).
    #[arg(long)]
    pub bench: bool,
    /// Repeats per thread count with --bench.
    #[arg(long, default_value_t = 3)]
    pub bench_repeats: usize,
}

/// Build the study the arguments describe.
fn resolve(a: &Args) -> anyhow::Result<Study> {
    let fixed = a
        .set
        .iter()
        .map(|s| spec::parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    let path = Path::new(&a.target);
    if !a.target.starts_with("analytic:") && spec::is_study_file(path)? {
        if !a.vary.is_empty() || a.log || a.zip {
            anyhow::bail!(
                "{}: a study file defines its own grid; --vary, --log and --zip apply to a \
                 scene (use --set for fixed overrides)",
                path.display()
            );
        }
        let mut s = Study::from_file(path)?;
        s.add_fixed(fixed)?;
        return Ok(s);
    }
    if a.vary.is_empty() {
        anyhow::bail!(
            "{}: nothing to vary: give --vary KEY=START:STOP:N (or a study file)",
            a.target
        );
    }
    from_args(&a.target, &a.vary, a.log, a.zip, fixed)
}

/// A study over a scene or analytic target from `--vary` axes (`--log`, `--zip`) and parsed
/// `--set` overrides: what `sweep` and `precision` build from their command lines.
pub(crate) fn from_args(
    target: &str,
    vary: &[String],
    log: bool,
    zip: bool,
    fixed: Vec<(String, String)>,
) -> anyhow::Result<Study> {
    let axes = vary
        .iter()
        .map(|v| Axis::parse(v, log))
        .collect::<Result<Vec<_>, _>>()?;
    let combine = if zip { Combine::Zip } else { Combine::Grid };
    Ok(Study::from_args(target, axes, combine, fixed)?)
}

/// The experiment a study names: a scene through the scene layer, or an analytic one.
pub(crate) fn experiment(s: &Study) -> anyhow::Result<Box<dyn grainrig::study::Experiment>> {
    Ok(match &s.target {
        grainrig::study::Target::Scene(path) => {
            let run = grainrig::scene::study::SceneRun::read(path)?;
            let axes = match &s.design {
                grainrig::study::Design::Grid { axes, .. } => axes.as_slice(),
                _ => &[],
            };
            Box::new(grainrig::study::SceneExperiment::new(run, &s.fixed)?.with_labels(axes))
        }
        other => study::build_experiment(other, &s.fixed)?,
    })
}

/// Run `grainrig sweep`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let study = resolve(&a)?;
    let exp = experiment(&study)?;
    if a.bench {
        let t = study::bench::compare_threads(&study, exp.as_ref(), &[1, 2], a.bench_repeats)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&t)?);
        } else {
            print!("{}", t.to_text());
        }
        return Ok(());
    }
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let out_dir = a
        .out_dir
        .clone()
        .unwrap_or_else(|| spec::default_out_dir(&study));
    let ctl = RunControl {
        threads: a.threads.map(|n| {
            let (n, note) = super::run::cap_threads(n);
            if let Some(note) = note {
                eprintln!("grainrig: {note}");
            }
            n
        }),
        shard,
        max_points: a.max_points,
        progress: grainrig::progress::visible(),
        plots: !a.no_plots,
        svg: a.svg,
    };
    let r = study::run_study(&study, exp.as_ref(), &out_dir, &ctl)
        .with_context(|| format!("study {}", study.stem))?;
    emit(&study, &r, shard, a.json)?;
    Ok(())
}

fn sensitivity_json(s: &[SensitivityResult]) -> Value {
    serde_json::to_value(s).unwrap_or(Value::Null)
}

/// Print a study run: one JSON object, or the summary, the results table and the files.
pub fn emit(
    study: &Study,
    r: &StudyRun,
    shard: Option<Shard>,
    as_json: bool,
) -> anyhow::Result<()> {
    let files: Vec<String> = r.files.iter().map(|f| f.display().to_string()).collect();
    let text = if as_json {
        let mut v = json!({
            "title": study.title,
            "stem": study.stem,
            "target": study.target.display(),
            "fingerprint": r.fingerprint,
            "experiment_fingerprint": r.experiment_fingerprint,
            "points_total": r.points_total,
            "points_in_part": r.points_in_part,
            "points_run": r.points_run,
            "points_reused": r.points_reused,
            "complete": r.complete,
            "run_time_s": r.run_time_s,
            "point_time_s": r.point_time_s,
            "files_written": files,
        });
        if let Some(s) = shard {
            v["shard"] = json!({"index": s.index, "count": s.count});
        }
        if !r.sensitivity.is_empty() {
            v["sensitivity"] = sensitivity_json(&r.sensitivity);
        }
        if !r.thesis.is_empty() {
            v["thesis"] = serde_json::to_value(&r.thesis).unwrap_or(Value::Null);
        }
        let phases: Vec<Value> = r
            .phases
            .iter()
            .zip(&r.records)
            .filter_map(|(p, rec)| p.map(|p| json!({"point": rec.index, "phase": p.name()})))
            .collect();
        if !phases.is_empty() {
            v["phases"] = Value::Array(phases);
        }
        let mut t = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
        t.push('\n');
        t
    } else {
        summary_text(study, r, shard)
    };
    grainrig::report::write_stdout(&text)
        .map_err(|e| anyhow::anyhow!("writing the report to standard output: {e}"))
}

fn summary_text(study: &Study, r: &StudyRun, shard: Option<Shard>) -> String {
    let mut s = format!("study {} ({})\n", study.title, study.target.display());
    let part = match shard {
        Some(sh) => format!(
            "shard {}/{}: {} of {} points",
            sh.index, sh.count, r.points_in_part, r.points_total
        ),
        None => format!("{} points", r.points_total),
    };
    s.push_str(&format!(
        "  {part}; run now {}, reused {}{}\n",
        r.points_run,
        r.points_reused,
        if r.complete {
            String::new()
        } else {
            format!(
                "; INCOMPLETE: {} of {} finished, rerun to continue",
                r.records.len(),
                r.points_in_part
            )
        }
    ));
    s.push_str(&format!(
        "  run time {} s (sum over points run now: {} s)\n",
        fmt_num(r.run_time_s),
        fmt_num(r.point_time_s)
    ));
    s.push_str(&format!("  fingerprint {}\n", &r.fingerprint[..16]));
    if r.complete && shard.is_none() {
        s.push_str(&results_table(study, r));
        for sr in &r.sensitivity {
            s.push_str(&sensitivity_table(sr));
        }
        if !r.thesis.is_empty() {
            s.push_str(&thesis_table(&r.thesis));
        }
    }
    s.push_str("files written:\n");
    for f in &r.files {
        s.push_str(&format!("  {}\n", f.display()));
    }
    s
}

fn results_table(study: &Study, r: &StudyRun) -> String {
    if matches!(study.design, Design::Sensitivity(_)) {
        return String::new();
    }
    let keys = study.keys();
    let axes: &[grainrig::study::Axis] = match &study.design {
        Design::Grid { axes, .. } => axes,
        _ => &[],
    };
    let fields = grainrig::study::table::fields(&r.records);
    let mut shown = grainrig::study::figures::shown_fields(study, &fields);
    shown.truncate(6);
    let with_phase = r.phases.iter().any(|p| p.is_some());
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(keys.iter().cloned());
    head.extend(shown.iter().cloned());
    if with_phase {
        head.push("phase".into());
    }
    let mut rows: Vec<Vec<String>> = Vec::new();
    let n = r.records.len();
    for (k, (rec, ph)) in r.records.iter().zip(&r.phases).enumerate() {
        if n > 40 && k == 20 {
            rows.push(vec!["…".into()]);
        }
        if n > 40 && (20..n - 10).contains(&k) {
            continue;
        }
        let mut row = vec![rec.index.to_string()];
        // A labelled axis shows its word (the CSV keeps the index).
        row.extend(rec.values.iter().enumerate().map(|(i, v)| {
            axes.get(i)
                .and_then(|a| a.label(*v))
                .map_or_else(|| fmt_num(*v), str::to_string)
        }));
        for f in &shown {
            row.push(
                rec.results
                    .iter()
                    .find(|(k, _)| k == f)
                    .map(|(_, v)| fmt_num(*v))
                    .unwrap_or_default(),
            );
        }
        if with_phase {
            row.push(ph.map(|p| p.name().to_string()).unwrap_or_default());
        }
        rows.push(row);
    }
    let mut w: Vec<usize> = head.iter().map(|h| h.chars().count()).collect();
    for row in &rows {
        for (i, c) in row.iter().enumerate() {
            if i < w.len() {
                w[i] = w[i].max(c.chars().count());
            }
        }
    }
    let line = |cells: &[String]| -> String {
        let mut l = String::from(" ");
        for (i, c) in cells.iter().enumerate() {
            let pad = w
                .get(i)
                .copied()
                .unwrap_or(0)
                .saturating_sub(c.chars().count());
            l.push_str(&format!(" {}{c}", " ".repeat(pad)));
        }
        l.push('\n');
        l
    };
    let mut s = line(&head);
    for row in &rows {
        s.push_str(&line(row));
    }
    s
}

fn sensitivity_table(r: &SensitivityResult) -> String {
    let pct = (r.confidence_level * 100.0).round();
    let mut s = format!(
        "  sensitivity of {} ({} runs, {} base rows; ± = {pct} % interval)\n",
        r.output, r.evaluations, r.base_samples
    );
    s.push_str(&format!(
        "    {:<44} {:>17} {:>17} {:>17}\n",
        "input", "first-order S_i", "total S_Ti", "SRC"
    ));
    for (i, c) in r.regression.iter().enumerate() {
        let (s1, st) = match &r.sobol {
            Some(v) => (
                format!(
                    "{} ± {}",
                    fmt2(v[i].first_order),
                    fmt2(v[i].first_order_uncertainty)
                ),
                format!(
                    "{} ± {}",
                    fmt2(v[i].total_order),
                    fmt2(v[i].total_order_uncertainty)
                ),
            ),
            None => ("-".into(), "-".into()),
        };
        let name = if c.log10_input {
            format!("log10 {}", c.input)
        } else {
            c.input.clone()
        };
        s.push_str(&format!(
            "    {name:<44} {s1:>17} {st:>17} {:>17}\n",
            format!("{} ± {}", fmt2(c.src), fmt2(c.src_uncertainty))
        ));
    }
    s.push_str(&format!(
        "    R² of the linear regression {} ± {}\n",
        fmt2(r.r_squared),
        fmt2(r.r_squared_uncertainty)
    ));
    s
}

fn thesis_table(rows: &[grainrig::study::thesis::ThesisRow]) -> String {
    let mut s = String::from("  the thesis beside ours:\n");
    s.push_str(&format!(
        "    {:<12} {:<70} {:>12} {:>12}\n",
        "figure", "claim (metric of field)", "thesis", "ours"
    ));
    for r in rows {
        let m = r.check.metric.name();
        s.push_str(&format!(
            "    {:<12} {:<70} {:>12} {:>12}\n",
            r.check.figure,
            format!("{} ({m} of {})", r.check.claim, r.check.field),
            r.check
                .thesis_value
                .map(fmt_num)
                .unwrap_or_else(|| "(text)".into()),
            fmt_num(r.ours)
        ));
    }
    s
}

fn fmt2(v: f64) -> String {
    format!("{v:.3}")
}
