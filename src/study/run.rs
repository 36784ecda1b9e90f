//! Running a study: finished points are skipped, the rest run in parallel (rayon), each
//! written atomically the moment it finishes; a complete study writes its table, JSON,
//! figures and (for a sensitivity design) the analysis; a shard writes its partial result.
//!
//! Results do not depend on the number of threads: every point is computed on its own,
//! from its values only, and the outputs are assembled in point order from the stored
//! points — the same code path for a fresh run, a resumed run and a merge.

use crate::error::{Error, Result};
use crate::study::design::{Design, Shard};
use crate::study::experiment::Experiment;
use crate::study::phase::{classify, BedStatistics, Phase};
use crate::study::sensitivity::{analyse, SensitivityResult};
use crate::study::spec::Study;
use crate::study::store::{self, PointRecord, PointStore};
use crate::study::thesis::ThesisRow;
use crate::study::{figures, table};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run (none of it changes a result).
#[derive(Debug, Clone, Default)]
pub struct RunControl {
    /// Worker threads (default: rayon's, i.e. all cores).
    pub threads: Option<usize>,
    /// Run only this part of the study and write a partial result.
    pub shard: Option<Shard>,
    /// Run at most this many new points, then stop (the rest on a later run).
    pub max_points: Option<usize>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Draw figures.
    pub plots: bool,
    /// Figures as SVG instead of PNG.
    pub svg: bool,
}

/// What a study run did.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// Study fingerprint.
    pub fingerprint: String,
    /// Experiment fingerprint.
    pub experiment_fingerprint: String,
    /// Points in the whole study.
    pub points_total: usize,
    /// Points in this run's part (the shard, or the whole study).
    pub points_in_part: usize,
    /// Points found finished and skipped.
    pub points_reused: usize,
    /// Points run now.
    pub points_run: usize,
    /// Whether every point of the part is finished.
    pub complete: bool,
    /// Wall time of this run, s.
    pub run_time_s: f64,
    /// Sum of the run times of the points run now, s.
    pub point_time_s: f64,
    /// Files written (point directory, tables, figures, partial).
    pub files: Vec<PathBuf>,
    /// The finished points of the part, by index (all of them when complete).
    pub records: Vec<PointRecord>,
    /// Phase of each record, where its results carry bed statistics.
    pub phases: Vec<Option<Phase>>,
    /// Sensitivity analysis of each shown output (sensitivity designs, complete only).
    pub sensitivity: Vec<SensitivityResult>,
    /// The thesis's findings beside ours (complete, unsharded runs only).
    pub thesis: Vec<ThesisRow>,
}

fn pool(threads: Option<usize>) -> Result<Option<rayon::ThreadPool>> {
    match threads {
        None => Ok(None),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map(Some)
            .map_err(|e| Error::Invalid(format!("cannot start {n} threads: {e}"))),
    }
}

/// Run one point: values → named results, checked finite, with its wall time.
pub fn run_one(
    exp: &dyn Experiment,
    keys: &[String],
    index: usize,
    values: &[f64],
) -> Result<PointRecord> {
    let t0 = Instant::now();
    let pairs: Vec<(String, f64)> = keys.iter().cloned().zip(values.iter().copied()).collect();
    let results = exp.run_point(&pairs)?;
    if let Some((k, v)) = results.iter().find(|(_, v)| !v.is_finite()) {
        return Err(Error::Invalid(format!("result {k} = {v} is not finite")));
    }
    Ok(PointRecord {
        index,
        values: values.to_vec(),
        results,
        run_time_s: t0.elapsed().as_secs_f64(),
    })
}

/// Run (or resume) `study` on `exp`, writing into `out_dir`.
pub fn run_study(
    study: &Study,
    exp: &dyn Experiment,
    out_dir: &Path,
    ctl: &RunControl,
) -> Result<StudyRun> {
    let clock = Instant::now();
    let keys = study.keys();
    exp.check_keys(&keys)?;
    let points = study.design.points()?;
    let efp = exp.fingerprint();
    let fp = study.fingerprint(&efp);
    let store = PointStore::open(out_dir, study, &fp, &efp)?;
    let mut done = store.load(&points)?;
    let in_part = |i: usize| ctl.shard.map(|s| s.contains(i)).unwrap_or(true);
    let part: Vec<usize> = (0..points.len()).filter(|&i| in_part(i)).collect();
    let reused = part.iter().filter(|i| done.contains_key(i)).count();
    let mut todo: Vec<usize> = part
        .iter()
        .copied()
        .filter(|i| !done.contains_key(i))
        .collect();
    if let Some(m) = ctl.max_points {
        todo.truncate(m);
    }

    // The sweep's own bar: the points' DEM bars stay hidden while it is up.
    let _busy = crate::progress::busy();
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(todo.len() as u64),
        if ctl.progress && std::io::stderr().is_terminal() {
            indicatif::ProgressDrawTarget::stderr()
        } else {
            indicatif::ProgressDrawTarget::hidden()
        },
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} points  {elapsed_precise} elapsed, ETA {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(study.stem.clone());

    let work = || -> Vec<(usize, Result<PointRecord>)> {
        todo.par_iter()
            .map(|&i| {
                let r = run_one(exp, &keys, i, &points[i]).and_then(|rec| {
                    store.save(&rec)?;
                    Ok(rec)
                });
                if let Err(e) = &r {
                    let _ = store.save_failure(i, &points[i], &e.to_string());
                }
                bar.inc(1);
                (i, r)
            })
            .collect()
    };
    let outcome = match pool(ctl.threads)? {
        Some(p) => p.install(work),
        None => work(),
    };
    bar.finish_and_clear();

    let mut failures = Vec::new();
    let mut point_time_s = 0.0;
    let ran = outcome.len();
    for (i, r) in outcome {
        match r {
            Ok(rec) => {
                point_time_s += rec.run_time_s;
                done.insert(i, rec);
            }
            Err(e) => failures.push((i, e)),
        }
    }
    if !failures.is_empty() {
        let (i, e) = &failures[0];
        let at: Vec<String> = keys
            .iter()
            .zip(&points[*i])
            .map(|(k, v)| format!("{k}={}", table::fmt_exact(*v)))
            .collect();
        let finished = part.iter().filter(|i| done.contains_key(i)).count();
        let of = if reused == 0 {
            format!("{} of {ran} points failed", failures.len())
        } else {
            format!("{} of {ran} points run now failed", failures.len())
        };
        return Err(Error::Invalid(format!(
            "{of} ({finished} of {} finished, saved in {}; a rerun retries the rest); first: \
             point {i} ({}): {e}",
            part.len(),
            store.dir().display(),
            at.join(", ")
        )));
    }

    let records: Vec<PointRecord> = part.iter().filter_map(|i| done.get(i).cloned()).collect();
    let complete = records.len() == part.len();
    let mut run = StudyRun {
        fingerprint: fp.clone(),
        experiment_fingerprint: efp.clone(),
        points_total: points.len(),
        points_in_part: part.len(),
        points_reused: reused,
        points_run: ran,
        complete,
        run_time_s: 0.0,
        point_time_s,
        files: vec![store.dir().to_path_buf()],
        phases: Vec::new(),
        records,
        sensitivity: Vec::new(),
        thesis: Vec::new(),
    };
    if complete {
        match ctl.shard {
            Some(shard) => {
                let path = store::partial_path(out_dir, &study.stem, shard);
                let p = store::partial(study, &fp, &efp, shard, points.len(), run.records.clone());
                store::write_partial(&path, &p)?;
                run.files.push(path);
                run.phases = phases_of(study, &run.records)?;
            }
            None => {
                let out = write_outputs(study, &fp, &efp, &run.records, out_dir, ctl)?;
                run.files.extend(out.files);
                run.phases = out.phases;
                run.sensitivity = out.sensitivity;
                run.thesis = out.thesis;
            }
        }
    }
    run.run_time_s = clock.elapsed().as_secs_f64();
    Ok(run)
}

/// Phase of each record that carries all four bed statistics.
pub fn phases_of(study: &Study, records: &[PointRecord]) -> Result<Vec<Option<Phase>>> {
    records
        .iter()
        .map(|r| match BedStatistics::from_fields(&r.results) {
            Some(s) => classify(&s, &study.phase)
                .map(Some)
                .map_err(|e| Error::Invalid(format!("point {}: {e}", r.index))),
            None => Ok(None),
        })
        .collect()
}

/// What [`write_outputs`] produced.
#[derive(Debug, Clone)]
pub struct Outputs {
    /// Files written, tables first.
    pub files: Vec<PathBuf>,
    /// Phase per record.
    pub phases: Vec<Option<Phase>>,
    /// Sensitivity analysis per shown output.
    pub sensitivity: Vec<SensitivityResult>,
    /// The thesis's findings beside ours.
    pub thesis: Vec<ThesisRow>,
}

/// Write the outputs of a complete study (all points, index order): the results CSV and
/// JSON, run times, the sensitivity table, and figures. The same function serves a fresh
/// run, a resumed run and a merge, so all three write the same bytes.
pub fn write_outputs(
    study: &Study,
    fingerprint: &str,
    experiment_fingerprint: &str,
    records: &[PointRecord],
    out_dir: &Path,
    ctl: &RunControl,
) -> Result<Outputs> {
    let phases = phases_of(study, records)?;
    let fields = table::fields(records);
    let sensitivity = match &study.design {
        Design::Sensitivity(s) => {
            let shown = figures::shown_fields(study, &fields);
            let pts: Vec<Vec<f64>> = records.iter().map(|r| r.values.clone()).collect();
            let mut out = Vec::new();
            for f in &shown {
                let y: Vec<f64> = records
                    .iter()
                    .map(|r| {
                        r.results
                            .iter()
                            .find(|(k, _)| k == f)
                            .map(|(_, v)| *v)
                            .ok_or_else(|| {
                                Error::Invalid(format!(
                                    "sensitivity: point {} has no result '{f}' (results: {})",
                                    r.index,
                                    fields.join(", ")
                                ))
                            })
                    })
                    .collect::<Result<_>>()?;
                out.push(analyse(s, &pts, &y, f)?);
            }
            out
        }
        Design::Grid { .. } => Vec::new(),
    };
    let stem = &study.stem;
    let mut files = Vec::new();
    let csv = out_dir.join(format!("{stem}.csv"));
    table::write_csv(&csv, study, records, &phases)?;
    files.push(csv);
    let json = out_dir.join(format!("{stem}.json"));
    table::write_json(
        &json,
        &table::to_json(
            study,
            fingerprint,
            experiment_fingerprint,
            records,
            &phases,
            &sensitivity,
        ),
    )?;
    files.push(json);
    let times = out_dir.join(format!("{stem}-run-times.csv"));
    table::write_run_times(&times, records)?;
    files.push(times);
    if !sensitivity.is_empty() {
        let p = out_dir.join(format!("{stem}-sensitivity.csv"));
        table::write_sensitivity_csv(&p, &sensitivity)?;
        files.push(p);
    }
    let thesis = crate::study::thesis::evaluate_all(&study.thesis, &study.keys(), records)?;
    if !thesis.is_empty() {
        let p = out_dir.join(format!("{stem}-thesis.csv"));
        crate::io::write_atomic(&p, crate::study::thesis::to_csv(&thesis).as_bytes())?;
        files.push(p);
    }
    if ctl.plots {
        let shown = figures::shown_fields(study, &fields);
        if let Some(f) = shown.iter().find(|f| !fields.contains(f)) {
            return Err(Error::Invalid(format!(
                "output '{f}' is not a result of this study (results: {})",
                fields.join(", ")
            )));
        }
        files.extend(figures::draw(
            out_dir, study, records, &fields, &phases, ctl.svg,
        )?);
    }
    Ok(Outputs {
        files,
        phases,
        sensitivity,
        thesis,
    })
}
