//! Study figures, drawn through [`crate::plot`]:
//! - one varied key (or zipped keys): each result against the (first) key, with the
//!   `<field>_uncertainty` band when the result has one;
//! - two keys: a map of each result over the two keys when the second axis has more than
//!   six values, otherwise one line per value of the second key;
//! - three or more keys: lines against the first key, one per combination of the others
//!   (at most eight);
//! - a sensitivity sample: scatter plots of each output against each input;
//! - points that report bed statistics: a phase map over the first two keys.

use crate::error::Result;
use crate::plot::{self, Chart, Series};
use crate::study::design::{Combine, Design};
use crate::study::phase::Phase;
use crate::study::spec::Study;
use crate::study::store::PointRecord;
use std::path::{Path, PathBuf};

/// A line of a multi-key figure: the other keys' values (bits), its label, its points.
/// Points of one line: the other keys' values (bits), its label, (x, y) and y half-widths.
type Group = (Vec<u64>, String, Vec<(f64, f64)>, Vec<f64>);

fn safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_.-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn value(r: &PointRecord, field: &str) -> Option<f64> {
    r.results.iter().find(|(k, _)| k == field).map(|(_, v)| *v)
}

/// The fields a figure is drawn for: the study's `outputs`, or every result field that is
/// not an `_uncertainty` twin.
pub fn shown_fields(study: &Study, all: &[String]) -> Vec<String> {
    if study.outputs.is_empty() {
        all.iter()
            .filter(|f| !f.ends_with("_uncertainty"))
            .cloned()
            .collect()
    } else {
        study.outputs.clone()
    }
}

/// Whether values are evenly spaced (in log10 for a log axis), as a map's cells need.
fn evenly_spaced(v: &[f64], log: bool) -> bool {
    let t: Vec<f64> = v.iter().map(|&x| if log { x.log10() } else { x }).collect();
    let step = t[1] - t[0];
    step != 0.0
        && t.windows(2)
            .all(|w| ((w[1] - w[0]) - step).abs() <= 1e-9 * step.abs().max(1e-300))
}

fn ext(svg: bool) -> &'static str {
    if svg {
        "svg"
    } else {
        "png"
    }
}

/// The phase map as cells over a full two-key grid, in the viridis colour map
/// ([`plot::heat_map_labelled`]): 0 solid (a), 1 transition (b), 2 convection (c), 3 gas
/// (d); log axes drawn in log10. None when the grid is not a full two-key grid.
fn phase_cells(
    dir: &Path,
    study: &Study,
    axes: &[crate::study::design::Axis],
    combine: Combine,
    records: &[PointRecord],
    phases: &[Option<Phase>],
    svg: bool,
) -> Result<Option<PathBuf>> {
    if axes.len() != 2 || combine != Combine::Grid {
        return Ok(None);
    }
    let (a, b) = (&axes[0], &axes[1]);
    // Cells span midway between grid values: drawn only where each axis is evenly spaced
    // (linearly, or in log10 for a log axis), else a cell's size would misstate its range
    // (the labelled-points phase map is drawn either way).
    if a.values.len() < 2
        || b.values.len() < 2
        || records.len() != a.values.len() * b.values.len()
        || !evenly_spaced(&a.values, a.log)
        || !evenly_spaced(&b.values, b.log)
    {
        return Ok(None);
    }
    let tr = |v: f64, log: bool| if log { v.log10() } else { v };
    let mut xs: Vec<f64> = a.values.iter().map(|&v| tr(v, a.log)).collect();
    let mut ys: Vec<f64> = b.values.iter().map(|&v| tr(v, b.log)).collect();
    let mut z = vec![vec![f64::NAN; ys.len()]; xs.len()];
    for (r, p) in records.iter().zip(phases) {
        let (i, j) = (r.index / b.values.len(), r.index % b.values.len());
        if let Some(p) = p {
            z[i][j] = Phase::ALL.iter().position(|q| q == p).unwrap_or(0) as f64;
        }
    }
    // The map needs increasing axes: reverse a decreasing one.
    if xs.first() > xs.last() {
        xs.reverse();
        z.reverse();
    }
    if ys.first() > ys.last() {
        ys.reverse();
        z.iter_mut().for_each(|row| row.reverse());
    }
    let lab = |k: &str, log: bool| {
        if log {
            format!("log10 {k}")
        } else {
            k.to_string()
        }
    };
    let path = dir.join(format!("{}-phase-map-cells.{}", study.stem, ext(svg)));
    let chart = Chart {
        title: format!("{}: phase per point (zones a–d, Figure 6.14)", study.stem),
        x_label: lab(&a.key, a.log),
        y_label: lab(&b.key, b.log),
        log_x: false,
        log_y: false,
    };
    plot::heat_map_in_range(
        &path,
        &chart,
        "phase: 0 solid (a), 1 transition (b), 2 convection (c), 3 gas (d)",
        &xs,
        &ys,
        &z,
        (0.0, (Phase::ALL.len() - 1) as f64),
    )?;
    Ok(Some(path))
}

/// Draw every figure of a finished study into `dir`; returns the files written.
pub fn draw(
    dir: &Path,
    study: &Study,
    records: &[PointRecord],
    fields: &[String],
    phases: &[Option<Phase>],
    svg: bool,
) -> Result<Vec<PathBuf>> {
    let shown = shown_fields(study, fields);
    let mut files = Vec::new();
    match &study.design {
        Design::Grid { axes, combine } => {
            let lines_only = *combine == Combine::Zip || axes.len() == 1;
            for f in &shown {
                let path = dir.join(format!("{}-{}.{}", study.stem, safe(f), ext(svg)));
                let unc = format!("{f}_uncertainty");
                let chart = Chart {
                    title: format!("{}: {f}", study.title),
                    x_label: axes[0].key.clone(),
                    y_label: f.clone(),
                    log_x: axes[0].log,
                    log_y: false,
                };
                if lines_only {
                    let pts: Vec<(f64, f64)> = records
                        .iter()
                        .filter_map(|r| Some((r.values[0], value(r, f)?)))
                        .collect();
                    // One unnamed line (no legend; the y label names it) unless a band
                    // needs telling apart.
                    let mut series = vec![Series::line("", pts)];
                    let band: Vec<(f64, f64, f64)> = records
                        .iter()
                        .filter_map(|r| Some((r.values[0], value(r, f)?, value(r, &unc)?)))
                        .collect();
                    if band.iter().any(|b| b.2 > 0.0) {
                        series[0].name = f.clone();
                        series.push(Series::line(
                            format!("{f} ± uncertainty"),
                            band.iter().map(|b| (b.0, b.1 + b.2)).collect(),
                        ));
                        series.push(Series::line(
                            "",
                            band.iter().map(|b| (b.0, b.1 - b.2)).collect(),
                        ));
                    }
                    plot::xy(&path, &chart, &series)?;
                    files.push(path);
                } else if axes.len() == 2
                    && axes[1].values.len() > 6
                    && axes[0].values.len() > 1
                    && evenly_spaced(&axes[0].values, axes[0].log)
                    && evenly_spaced(&axes[1].values, axes[1].log)
                {
                    // Map: z[i][j] at axes[0].values[i], axes[1].values[j] (row-major grid).
                    let (a, b) = (&axes[0], &axes[1]);
                    let tr = |v: f64, log: bool| if log { v.log10() } else { v };
                    let xs: Vec<f64> = a.values.iter().map(|&v| tr(v, a.log)).collect();
                    let ys: Vec<f64> = b.values.iter().map(|&v| tr(v, b.log)).collect();
                    let mut z = vec![vec![f64::NAN; ys.len()]; xs.len()];
                    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                    for r in records {
                        let (i, j) = (r.index / b.values.len(), r.index % b.values.len());
                        if let Some(v) = value(r, f) {
                            z[i][j] = v;
                            lo = lo.min(v);
                            hi = hi.max(v);
                        }
                    }
                    let lab = |k: &str, log: bool| {
                        if log {
                            format!("log10 {k}")
                        } else {
                            k.to_string()
                        }
                    };
                    let chart = Chart {
                        title: format!(
                            "{}: {f} ({} … {})",
                            study.stem,
                            crate::report::fmt_num(lo),
                            crate::report::fmt_num(hi)
                        ),
                        x_label: lab(&a.key, a.log),
                        y_label: lab(&b.key, b.log),
                        log_x: false,
                        log_y: false,
                    };
                    plot::heat_map(&path, &chart, &xs, &ys, &z)?;
                    files.push(path);
                } else {
                    // Lines against the first key, one per combination of the other keys.
                    let mut groups: Vec<Group> = Vec::new();
                    for r in records {
                        let rest: Vec<u64> = r.values[1..].iter().map(|v| v.to_bits()).collect();
                        let Some(v) = value(r, f) else { continue };
                        let e = value(r, &unc).unwrap_or(0.0);
                        match groups.iter_mut().find(|g| g.0 == rest) {
                            Some(g) => {
                                g.2.push((r.values[0], v));
                                g.3.push(e);
                            }
                            None => {
                                let label = axes[1..]
                                    .iter()
                                    .zip(&r.values[1..])
                                    .map(|(a, v)| match a.label(*v) {
                                        Some(w) => format!("{} = {w}", a.key),
                                        None => {
                                            format!("{} = {}", a.key, crate::report::fmt_num(*v))
                                        }
                                    })
                                    .collect::<Vec<_>>()
                                    .join(", ");
                                groups.push((rest, label, vec![(r.values[0], v)], vec![e]));
                            }
                        }
                    }
                    if groups.len() > 8 {
                        continue;
                    }
                    // Error bars (the result's 95 % half-width) where the result has one.
                    let series: Vec<Series> = groups
                        .into_iter()
                        .map(|(_, label, pts, errs)| {
                            let line = Series::line(label, pts);
                            if errs.iter().any(|e| *e > 0.0) {
                                line.with_y_err(errs)
                            } else {
                                line
                            }
                        })
                        .collect();
                    plot::xy(&path, &chart, &series)?;
                    files.push(path);
                }
            }
            if axes.len() >= 2 && phases.iter().any(|p| p.is_some()) {
                let path = dir.join(format!("{}-phase-map.{}", study.stem, ext(svg)));
                let series: Vec<Series> = Phase::ALL
                    .iter()
                    .map(|ph| {
                        Series::points(
                            format!("{} ({})", ph.name(), ph.zone()),
                            records
                                .iter()
                                .zip(phases)
                                .filter(|(_, p)| **p == Some(*ph))
                                .map(|(r, _)| (r.values[0], r.values[1]))
                                .collect(),
                        )
                    })
                    .collect();
                let chart = Chart {
                    title: format!("{}: phase map (zones a–d, Figure 6.14)", study.stem),
                    x_label: axes[0].key.clone(),
                    y_label: axes[1].key.clone(),
                    log_x: axes[0].log,
                    log_y: axes[1].log,
                };
                plot::xy(&path, &chart, &series)?;
                files.push(path);
                if let Some(p) = phase_cells(dir, study, axes, *combine, records, phases, svg)? {
                    files.push(p);
                }
            }
        }
        Design::Sensitivity(s) => {
            for f in &shown {
                for (i, inp) in s.inputs.iter().enumerate() {
                    let path = dir.join(format!(
                        "{}-scatter-{}-vs-{}.{}",
                        study.stem,
                        safe(f),
                        safe(&inp.key),
                        ext(svg)
                    ));
                    let pts: Vec<(f64, f64)> = records
                        .iter()
                        .filter_map(|r| Some((r.values[i], value(r, f)?)))
                        .collect();
                    let chart = Chart {
                        title: format!(
                            "{}: {f} against {} ({} runs)",
                            study.title,
                            inp.key,
                            pts.len()
                        ),
                        x_label: inp.key.clone(),
                        y_label: f.clone(),
                        log_x: inp.distribution
                            == crate::study::sensitivity::Distribution::LogUniform,
                        log_y: false,
                    };
                    plot::xy(&path, &chart, &[Series::points("", pts)])?;
                    files.push(path);
                }
            }
        }
    }
    Ok(files)
}
