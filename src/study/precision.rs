//! Work–precision: a result's error against a fine reference, and the run time it cost, over
//! one or more numerical settings (time step, sample rate, record length, number of Prony
//! terms, averaging duration).
//!
//! # Method
//! The base experiment is run once at the *reference* setting (`--reference KEY=VALUE`, the
//! finest the user trusts), then at every point of the design, one point at a time on one
//! thread so that each run time is the cost of that setting alone (parallel points would
//! share the cores and the memory bandwidth). For each named output `q` the table gives
//!
//! - the absolute error `|q(point) − q(reference)|` and the relative error
//!   `|q(point) − q(reference)| / |q(reference)|`;
//! - the output's own 95 % uncertainty where the experiment reports one
//!   (`<q>_uncertainty`): an error below it is not resolved (the chaotic DEM bed, sensor
//!   noise), and the table says so;
//! - the run time and its ratio to the reference's.
//!
//! A point the experiment refuses (a step above the stability limit, a record too short)
//! is a row saying why, not the end of the table; a refused reference is an error.
//!
//! The *recommended* setting is the cheapest point whose relative error is at most the
//! target (`--target-rel-error`, default 1 %) for every output; none when no point meets it.
//! A figure plots relative error against run time on log–log axes, one series per output.
//!
//! # Left out
//! Repeated timings (one run per point: the costs here span decades, and the table states
//! the machine's load is not controlled); Richardson extrapolation to Δt → 0 (the reference
//! is a run, not an extrapolate — choose it fine enough); averaging over seeds (give the
//! seed as a varied key to see the scatter).

use crate::error::{Error, Result};
use crate::plot::{self, Chart, Series};
use crate::report::fmt_num;
use crate::study::experiment::Experiment;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One output's error at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputError {
    /// Output name (units in the name).
    pub name: String,
    /// Its value at this point.
    pub value: f64,
    /// Its own 95 % uncertainty, where the experiment reports one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<f64>,
    /// |value − reference|.
    pub abs_error: f64,
    /// |value − reference| / |reference|.
    pub rel_error: f64,
    /// Whether the error is below the point's and the reference's own uncertainty combined
    /// (root sum of squares): not resolved.
    pub within_uncertainty: bool,
}

/// One setting of the design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrecisionRow {
    /// The varied keys' values, in key order.
    pub values: Vec<f64>,
    /// Each output's error.
    pub outputs: Vec<OutputError>,
    /// Wall time of the run, s.
    pub run_time_s: f64,
    /// Run time / the reference's run time.
    pub cost_ratio: f64,
    /// Why the point gave no result (the experiment refused it: a step above the stability
    /// limit, a record too short for an uncertainty); `outputs` is then empty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed: Option<String>,
}

/// The reference run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceRun {
    /// The reference setting (key, value).
    pub setting: Vec<(String, f64)>,
    /// Each output's value and uncertainty (if reported).
    pub outputs: Vec<(String, f64, Option<f64>)>,
    /// Wall time, s.
    pub run_time_s: f64,
}

/// A work–precision table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkPrecision {
    /// Title (the experiment and what varies).
    pub title: String,
    /// Varied keys.
    pub keys: Vec<String>,
    /// The reference run.
    pub reference: ReferenceRun,
    /// One row per design point, in design order.
    pub rows: Vec<PrecisionRow>,
    /// Target relative error for the recommendation.
    pub target_rel_error: f64,
    /// Index (into `rows`) of the cheapest point meeting the target for every output.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recommended: Option<usize>,
}

fn lookup(results: &[(String, f64)], name: &str) -> Option<f64> {
    results.iter().find(|(k, _)| k == name).map(|(_, v)| *v)
}

fn pick(results: &[(String, f64)], name: &str) -> Result<(f64, Option<f64>)> {
    let v = lookup(results, name).ok_or_else(|| {
        let mut known: Vec<&str> = results
            .iter()
            .map(|(k, _)| k.as_str())
            .filter(|k| !k.ends_with("_uncertainty"))
            .collect();
        known.truncate(40);
        Error::Invalid(format!(
            "--output {name}: the experiment reports no such result (it reports: {})",
            known.join(", ")
        ))
    })?;
    Ok((v, lookup(results, &format!("{name}_uncertainty"))))
}

fn timed(exp: &dyn Experiment, point: &[(String, f64)]) -> Result<(Vec<(String, f64)>, f64)> {
    let t0 = Instant::now();
    let r = exp.run_point(point)?;
    let t = t0.elapsed().as_secs_f64();
    if let Some((k, v)) = r.iter().find(|(_, v)| !v.is_finite()) {
        return Err(Error::Invalid(format!("result {k} = {v} is not finite")));
    }
    Ok((r, t))
}

/// Run the reference and every point of `points` (values in `keys` order) of `exp`, and
/// tabulate each of `outputs`' error and the run time. `progress(i, n)` is called before
/// each run (`i` = 0 is the reference).
#[allow(clippy::too_many_arguments)] // each is a distinct part of the question asked
pub fn work_precision(
    title: &str,
    exp: &dyn Experiment,
    keys: &[String],
    points: &[Vec<f64>],
    reference: &[(String, f64)],
    outputs: &[String],
    target_rel_error: f64,
    mut progress: impl FnMut(usize, usize),
) -> Result<WorkPrecision> {
    if outputs.is_empty() {
        return Err(Error::Invalid("name at least one --output".into()));
    }
    if !(target_rel_error.is_finite() && target_rel_error > 0.0) {
        return Err(Error::Invalid(format!(
            "--target-rel-error {target_rel_error}: must be positive and finite"
        )));
    }
    if points.is_empty() {
        return Err(Error::Invalid("the design has no point".into()));
    }
    let mut all_keys: Vec<String> = keys.to_vec();
    for (k, _) in reference {
        if !all_keys.contains(k) {
            all_keys.push(k.clone());
        }
    }
    exp.check_keys(&all_keys)?;
    let n = points.len() + 1;
    progress(0, n);
    let (rr, rt) = timed(exp, reference)?;
    let mut refs = Vec::with_capacity(outputs.len());
    for o in outputs {
        let (v, u) = pick(&rr, o)?;
        if v == 0.0 {
            return Err(Error::Invalid(format!(
                "--output {o}: the reference value is 0, so a relative error is undefined"
            )));
        }
        refs.push((o.clone(), v, u));
    }
    let mut rows = Vec::with_capacity(points.len());
    for (i, vals) in points.iter().enumerate() {
        progress(i + 1, n);
        if vals.len() != keys.len() {
            return Err(Error::Invalid(format!(
                "point {i}: {} values for {} keys",
                vals.len(),
                keys.len()
            )));
        }
        // the reference's other keys apply to every point (so a point differs from the
        // reference only in the varied keys)
        let mut pt: Vec<(String, f64)> = reference
            .iter()
            .filter(|(k, _)| !keys.contains(k))
            .cloned()
            .collect();
        pt.extend(keys.iter().cloned().zip(vals.iter().copied()));
        let t0 = Instant::now();
        let (r, t) = match timed(exp, &pt) {
            Ok(x) => x,
            Err(e) => {
                let t = t0.elapsed().as_secs_f64();
                rows.push(PrecisionRow {
                    values: vals.clone(),
                    outputs: Vec::new(),
                    run_time_s: t,
                    cost_ratio: if rt > 0.0 { t / rt } else { 0.0 },
                    failed: Some(e.to_string()),
                });
                continue;
            }
        };
        let mut outs = Vec::with_capacity(outputs.len());
        for (name, rv, ru) in &refs {
            let (v, u) = pick(&r, name)?;
            let abs = (v - rv).abs();
            let comb = match (u, *ru) {
                (Some(a), Some(b)) => Some((a * a + b * b).sqrt()),
                (Some(a), None) | (None, Some(a)) => Some(a),
                (None, None) => None,
            };
            outs.push(OutputError {
                name: name.clone(),
                value: v,
                uncertainty: u,
                abs_error: abs,
                rel_error: abs / rv.abs(),
                within_uncertainty: comb.is_some_and(|c| abs <= c),
            });
        }
        rows.push(PrecisionRow {
            values: vals.clone(),
            outputs: outs,
            run_time_s: t,
            cost_ratio: if rt > 0.0 { t / rt } else { 0.0 },
            failed: None,
        });
    }
    let recommended = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            r.failed.is_none() && r.outputs.iter().all(|o| o.rel_error <= target_rel_error)
        })
        .min_by(|a, b| a.1.run_time_s.total_cmp(&b.1.run_time_s))
        .map(|(i, _)| i);
    Ok(WorkPrecision {
        title: title.to_string(),
        keys: keys.to_vec(),
        reference: ReferenceRun {
            setting: reference.to_vec(),
            outputs: refs,
            run_time_s: rt,
        },
        rows,
        target_rel_error,
        recommended,
    })
}

impl WorkPrecision {
    /// The table as text: one row per point, the reference first.
    pub fn to_text(&self) -> String {
        let mut head: Vec<String> = self.keys.clone();
        for (o, _, _) in &self.reference.outputs {
            head.push(o.clone());
            head.push("rel. error".into());
        }
        head.push("run time s".into());
        head.push("× ref".into());
        let mut lines: Vec<Vec<String>> = vec![head];
        let mut refrow: Vec<String> = self
            .keys
            .iter()
            .map(|k| {
                self.reference
                    .setting
                    .iter()
                    .find(|(rk, _)| rk == k)
                    .map_or("-".into(), |(_, v)| fmt_num(*v))
            })
            .collect();
        for (_, v, u) in &self.reference.outputs {
            refrow.push(match u {
                Some(u) => format!("{} ± {}", fmt_num(*v), fmt_num(*u)),
                None => fmt_num(*v),
            });
            refrow.push("(reference)".into());
        }
        refrow.push(fmt_num(self.reference.run_time_s));
        refrow.push("1".into());
        lines.push(refrow);
        for (i, r) in self.rows.iter().enumerate() {
            let mut row: Vec<String> = r.values.iter().map(|v| fmt_num(*v)).collect();
            if let Some(why) = &r.failed {
                let mut why: String = why.chars().take(90).collect();
                if why.len() < r.failed.as_ref().map_or(0, |w| w.len()) {
                    why.push('…');
                }
                for _ in &self.reference.outputs {
                    row.push("-".into());
                    row.push("-".into());
                }
                row.push(fmt_num(r.run_time_s));
                row.push(format!("failed: {why}"));
                lines.push(row);
                continue;
            }
            for o in &r.outputs {
                row.push(match o.uncertainty {
                    Some(u) => format!("{} ± {}", fmt_num(o.value), fmt_num(u)),
                    None => fmt_num(o.value),
                });
                let mark = if o.within_uncertainty { " (n.r.)" } else { "" };
                row.push(format!("{:.2e}{mark}", o.rel_error));
            }
            row.push(fmt_num(r.run_time_s));
            let star = if self.recommended == Some(i) {
                " ←"
            } else {
                ""
            };
            row.push(format!("{:.3}{star}", r.cost_ratio));
            lines.push(row);
        }
        let cols = lines[0].len();
        let width: Vec<usize> = (0..cols)
            .map(|c| {
                lines
                    .iter()
                    .map(|l| l[c].chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = format!("{}\n", self.title);
        for l in &lines {
            let cells: Vec<String> = l
                .iter()
                .zip(&width)
                .map(|(s, w)| format!("{s:>w$}", w = *w))
                .collect();
            out.push_str(cells.join("  ").trim_end());
            out.push('\n');
        }
        out.push_str(
            "(n.r.: the error is within the point's and the reference's own 95 % uncertainty, \
             so it is not resolved)\n",
        );
        match self.recommended {
            Some(i) => {
                let r = &self.rows[i];
                let set: Vec<String> = self
                    .keys
                    .iter()
                    .zip(&r.values)
                    .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                    .collect();
                let worst = r
                    .outputs
                    .iter()
                    .map(|o| o.rel_error)
                    .fold(0.0_f64, f64::max);
                out.push_str(&format!(
                    "recommended (←): {} — cheapest point within {:.1e} relative error: \
                     worst {:.2e}, {} s ({:.3} × the reference)\n",
                    set.join(", "),
                    self.target_rel_error,
                    worst,
                    fmt_num(r.run_time_s),
                    r.cost_ratio
                ));
            }
            None => out.push_str(&format!(
                "no point is within {:.1e} relative error of the reference\n",
                self.target_rel_error
            )),
        }
        out
    }

    /// The log–log figure: relative error against run time, one series per output, with the
    /// error's own 95 % band (point and reference uncertainty combined; clipped below the
    /// point on the log axis) as error bars. Points with zero error cannot sit on a log axis;
    /// they are left out and counted in the title.
    pub fn figure(&self, path: &Path) -> Result<()> {
        let mut series = Vec::new();
        let mut zeros = 0usize;
        for (j, (name, _, _)) in self.reference.outputs.iter().enumerate() {
            let (rv, ru) = (self.reference.outputs[j].1, self.reference.outputs[j].2);
            let mut bars = Vec::new();
            let pts: Vec<(f64, f64)> = self
                .rows
                .iter()
                .filter_map(|r| {
                    let o = r.outputs.get(j)?;
                    if o.rel_error > 0.0 && r.run_time_s > 0.0 {
                        // the error's own 95 % band: point and reference uncertainty combined
                        let u = o.uncertainty.unwrap_or(0.0).hypot(ru.unwrap_or(0.0));
                        bars.push((u / rv.abs()).min(0.999 * o.rel_error));
                        Some((r.run_time_s, o.rel_error))
                    } else {
                        zeros += 1;
                        None
                    }
                })
                .collect();
            if !pts.is_empty() {
                let mut s = Series::line(name.clone(), pts);
                if bars.iter().any(|b| *b > 0.0) {
                    s = s.with_y_err(bars);
                }
                series.push(s);
            }
        }
        if series.is_empty() {
            return Err(Error::Invalid(format!(
                "{}: no point has a non-zero error to plot",
                path.display()
            )));
        }
        let target: Vec<(f64, f64)> = {
            let (lo, hi) = self
                .rows
                .iter()
                .map(|r| r.run_time_s)
                .filter(|t| *t > 0.0)
                .fold((f64::INFINITY, 0.0_f64), |(a, b), t| (a.min(t), b.max(t)));
            vec![(lo, self.target_rel_error), (hi, self.target_rel_error)]
        };
        series.push(Series::dashed(
            format!("target {:.0e}", self.target_rel_error),
            target,
        ));
        let mut title = format!("work–precision: {}", self.title);
        if zeros > 0 {
            title.push_str(&format!(" ({zeros} exact points not shown)"));
        }
        let chart = Chart {
            title,
            x_label: "run time, s".into(),
            y_label: "relative error vs reference".into(),
            log_x: true,
            log_y: true,
        };
        plot::xy(path, &chart, &series)
    }
}
