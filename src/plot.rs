//! Figures with `plotters`: one general XY chart (lines and/or points, linear or log axes) and
//! a filled contour/heat map, written as PNG (default) or SVG (when the path ends in `.svg`).
//! Text uses the bundled DejaVu Sans font (assets/DejaVuSans.ttf, Bitstream Vera licence),
//! so plots need no system fonts. Files are written atomically.

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn ensure_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points.
    Line,
    /// Markers only.
    Points,
}

/// One named data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Line or points.
    pub style: Style,
}

impl Series {
    /// A line series.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: Style::Line,
        }
    }
    /// A marker series.
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: Style::Points,
        }
    }
}

/// Axis and title settings of an XY chart.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// X-axis label (with unit).
    pub x_label: String,
    /// Y-axis label (with unit).
    pub y_label: String,
    /// Logarithmic x axis (non-positive x values are dropped).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y values are dropped).
    pub log_y: bool,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

fn bounds(series: &[Series], chart: &Chart) -> Option<((f64, f64), (f64, f64))> {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in &s.points {
            if !x.is_finite()
                || !y.is_finite()
                || (chart.log_x && x <= 0.0)
                || (chart.log_y && y <= 0.0)
            {
                continue;
            }
            xr = (xr.0.min(x), xr.1.max(x));
            yr = (yr.0.min(y), yr.1.max(y));
        }
    }
    if !xr.0.is_finite() || !yr.0.is_finite() {
        return None;
    }
    let widen = |r: (f64, f64), log: bool| {
        if log {
            let (a, b) = (r.0.log10(), r.1.log10());
            let pad = ((b - a) * 0.05).max(0.05);
            (10f64.powf(a - pad), 10f64.powf(b + pad))
        } else {
            let span = r.1 - r.0;
            let pad = if span > 0.0 {
                span * 0.05
            } else {
                r.0.abs().max(1e-12) * 0.05
            };
            (r.0 - pad, r.1 + pad)
        }
    };
    Some((widen(xr, chart.log_x), widen(yr, chart.log_y)))
}

macro_rules! draw_xy {
    ($root:expr, $chart:expr, $series:expr, $xspec:expr, $yspec:expr, $path:expr) => {{
        let root = $root;
        root.fill(&WHITE).map_err(|e| plot_err($path, e))?;
        let mut cc = ChartBuilder::on(&root)
            .caption(&$chart.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d($xspec, $yspec)
            .map_err(|e| plot_err($path, e))?;
        cc.configure_mesh()
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .x_desc($chart.x_label.as_str())
            .y_desc($chart.y_label.as_str())
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| plot_err($path, e))?;
        for (i, s) in $series.iter().enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && (!$chart.log_x || x > 0.0)
                        && (!$chart.log_y || y > 0.0)
                })
                .collect();
            match s.style {
                Style::Line => {
                    cc.draw_series(LineSeries::new(pts, c.stroke_width(2)))
                        .map_err(|e| plot_err($path, e))?
                        .label(s.name.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                }
                Style::Points => {
                    cc.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                        .map_err(|e| plot_err($path, e))?
                        .label(s.name.clone())
                        .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
                }
            }
        }
        if $series.iter().any(|s| !s.name.is_empty()) {
            cc.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(|e| plot_err($path, e))?;
        }
        root.present().map_err(|e| plot_err($path, e))?;
    }};
}

/// Tick label: short, readable on linear and log axes (`2e-6`, `0.25`, `1.5e4`).
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    let s = if !(1e-2..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        format!("{v:.3}")
    };
    // Trim trailing zeros of the mantissa ("2.0e-6" → "2e-6", "0.250" → "0.25").
    let (mant, exp) = match s.split_once('e') {
        Some((m, e)) => (m.to_string(), format!("e{e}")),
        None => (s.clone(), String::new()),
    };
    let mant = if mant.contains('.') {
        mant.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        mant
    };
    format!("{mant}{exp}")
}

fn render_xy<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
    series: &[Series],
    path: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let Some(((x0, x1), (y0, y1))) = bounds(series, chart) else {
        return Err(Error::Invalid(format!(
            "{}: nothing to plot (no finite points)",
            path.display()
        )));
    };
    match (chart.log_x, chart.log_y) {
        (false, false) => draw_xy!(root, chart, series, x0..x1, y0..y1, path),
        (true, false) => draw_xy!(root, chart, series, (x0..x1).log_scale(), y0..y1, path),
        (false, true) => draw_xy!(root, chart, series, x0..x1, (y0..y1).log_scale(), path),
        (true, true) => draw_xy!(
            root,
            chart,
            series,
            (x0..x1).log_scale(),
            (y0..y1).log_scale(),
            path
        ),
    }
    Ok(())
}

fn is_svg(path: &Path) -> bool {
    path.extension()
        .map(|e| e.eq_ignore_ascii_case("svg"))
        .unwrap_or(false)
}

fn tmp_sibling(path: &Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".into());
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_else(|| "png".into());
    path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()))
}

fn finish(tmp: &Path, path: &Path, r: Result<()>) -> Result<()> {
    match r {
        Ok(()) => std::fs::rename(tmp, path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        }),
        Err(e) => {
            let _ = std::fs::remove_file(tmp);
            Err(e)
        }
    }
}

/// Draw an XY chart to `path` (PNG, or SVG if the extension is `.svg`), 900 × 600 pixels.
pub fn xy(path: &Path, chart: &Chart, series: &[Series]) -> Result<()> {
    ensure_font();
    if let Some(parent) = path.parent() {
        if !parent.as_os_str().is_empty() {
            std::fs::create_dir_all(parent).map_err(|source| Error::Io {
                path: path.to_path_buf(),
                source,
            })?;
        }
    }
    let tmp = tmp_sibling(path);
    let r = if is_svg(path) {
        render_xy(
            SVGBackend::new(&tmp, (900, 600)).into_drawing_area(),
            chart,
            series,
            path,
        )
    } else {
        render_xy(
            BitMapBackend::new(&tmp, (900, 600)).into_drawing_area(),
            chart,
            series,
            path,
        )
    };
    finish(&tmp, path, r)
}

/// A map of z(x, y) on a regular grid drawn as coloured cells (a filled contour plot):
/// `z[i][j]` belongs to `xs[i]`, `ys[j]`. Colour runs blue (low) → red (high); the title
/// should state the range.
pub fn heat_map(path: &Path, chart: &Chart, xs: &[f64], ys: &[f64], z: &[Vec<f64>]) -> Result<()> {
    ensure_font();
    if xs.len() < 2 || ys.len() < 2 || z.len() != xs.len() || z.iter().any(|r| r.len() != ys.len())
    {
        return Err(Error::Invalid(format!(
            "{}: heat map needs a full grid of at least 2 × 2 values",
            path.display()
        )));
    }
    let (zmin, zmax) = z
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
            (a.0.min(v), a.1.max(v))
        });
    let tmp = tmp_sibling(path);
    let dx = (xs[1] - xs[0]) / 2.0;
    let dy = (ys[1] - ys[0]) / 2.0;
    macro_rules! draw {
        ($root:expr) => {{
            let root = $root;
            (|| -> Result<()> {
                root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
                let mut cc = ChartBuilder::on(&root)
                    .caption(&chart.title, ("sans-serif", 20))
                    .margin(12)
                    .x_label_area_size(45)
                    .y_label_area_size(65)
                    .build_cartesian_2d(
                        (xs[0] - dx)..(xs[xs.len() - 1] + dx),
                        (ys[0] - dy)..(ys[ys.len() - 1] + dy),
                    )
                    .map_err(|e| plot_err(path, e))?;
                cc.configure_mesh()
                    .x_desc(chart.x_label.as_str())
                    .y_desc(chart.y_label.as_str())
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(|e| plot_err(path, e))?;
                let span = if zmax > zmin { zmax - zmin } else { 1.0 };
                let mut cells = Vec::new();
                for (i, &x) in xs.iter().enumerate() {
                    for (j, &y) in ys.iter().enumerate() {
                        let t = ((z[i][j] - zmin) / span).clamp(0.0, 1.0);
                        let c = HSLColor(0.66 * (1.0 - t), 0.85, 0.5);
                        cells.push(Rectangle::new(
                            [(x - dx, y - dy), (x + dx, y + dy)],
                            c.filled(),
                        ));
                    }
                }
                cc.draw_series(cells).map_err(|e| plot_err(path, e))?;
                root.present().map_err(|e| plot_err(path, e))?;
                Ok(())
            })()
        }};
    }
    let r = if is_svg(path) {
        draw!(SVGBackend::new(&tmp, (900, 700)).into_drawing_area())
    } else {
        draw!(BitMapBackend::new(&tmp, (900, 700)).into_drawing_area())
    };
    finish(&tmp, path, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(2e-6), "2e-6");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(15000.0), "1.5e4");
        assert_eq!(tick(100.0), "100");
    }

    #[test]
    fn writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("grainrig-plot-{}", std::process::id()));
        let pts: Vec<(f64, f64)> = (1..50).map(|i| (i as f64, (i as f64).sqrt())).collect();
        let chart = Chart {
            title: "test".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: true,
            log_y: false,
        };
        for name in ["a.png", "a.svg"] {
            let p = dir.join(name);
            xy(
                &p,
                &chart,
                &[
                    Series::line("sqrt", pts.clone()),
                    Series::points("pts", pts.clone()),
                ],
            )
            .unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        }
        let z = vec![vec![0.0, 1.0], vec![2.0, 3.0]];
        heat_map(&dir.join("h.png"), &chart, &[0.0, 1.0], &[0.0, 1.0], &z).unwrap();
        assert!(xy(&dir.join("e.png"), &chart, &[]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
