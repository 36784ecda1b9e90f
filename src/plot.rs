//! Figures for reports and papers, with `plotters` as the rasteriser.
//!
//! What it draws: XY figures of one or more panels stacked on a shared x axis, each panel with
//! a left y axis and optionally a right one (a twin axis, so that every axis carries one
//! quantity); lines, dashed lines, markers and crosses, vertical error bars; text notes at data
//! coordinates and vertical reference lines; filled maps z(x, y) in the perceptual viridis
//! colour map with a colour bar; a colour bar for series coloured by a third quantity
//! ([`viridis`]).
//!
//! Conventions, stated once:
//! - Axes: linear or logarithmic (non-positive values are dropped from a log axis). Ticks are
//!   computed here, not left to the backend: linear ticks are integer multiples of a 1-2-2.5-5
//!   step, so zero is printed `0` and no label carries float noise; log axes label decades as
//!   10ⁿ (every decade, or every k-th when there are many) with unlabelled minor ticks at 2…9,
//!   and fall back to 1-2-5 labels in plain numbers when fewer than three decades are visible.
//! - The legend sits in a band under the x-axis label, outside the data; series with an empty
//!   name are left out of it.
//! - PNG (default) is rendered at 3× and box-filtered down, so lines and text are anti-aliased;
//!   SVG (when the path ends in `.svg`) is vector output. Text uses the bundled DejaVu Sans
//!   (assets/DejaVuSans.ttf, Bitstream Vera licence), so no system fonts are needed. Files are
//!   written atomically (temporary sibling, then rename).
//!
//! What it leaves out: horizontal error bars, panels with different x axes, contour lines,
//! automatic placement of notes away from data (the caller chooses their position).

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn ensure_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// The viridis colour map (perceptually uniform, readable in grey and by colour-blind readers)
/// at `t` ∈ [0, 1] (clamped; NaN gives the low end).
pub fn viridis(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let c = colorous::VIRIDIS.eval_continuous(t);
    Rgb(c.r, c.g, c.b)
}

/// The qualitative palette used for series without an explicit colour (the Tableau 10 /
/// matplotlib default colours), by index.
pub fn palette(i: usize) -> Rgb {
    const P: [Rgb; 8] = [
        Rgb(31, 119, 180),
        Rgb(214, 39, 40),
        Rgb(44, 160, 44),
        Rgb(255, 127, 14),
        Rgb(148, 103, 189),
        Rgb(140, 86, 75),
        Rgb(227, 119, 194),
        Rgb(23, 190, 207),
    ];
    P[i % P.len()]
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points.
    Line,
    /// Filled round markers.
    Points,
    /// A dashed polyline (a second quantity or a reference law beside a solid line).
    Dashed,
    /// × markers (excluded or flagged points drawn over others).
    Crosses,
}

/// One named data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Line, dashes, points or crosses.
    pub style: Style,
    /// Symmetric vertical uncertainty (half-width, in y units) per point, drawn as error bars.
    pub y_err: Option<Vec<f64>>,
    /// Explicit colour; `None` takes the next colour of [`palette`].
    pub colour: Option<Rgb>,
}

impl Series {
    fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            style,
            y_err: None,
            colour: None,
        }
    }
    /// A line series.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Line)
    }
    /// A marker series.
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Points)
    }
    /// A dashed-line series.
    pub fn dashed(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Dashed)
    }
    /// A series of × markers.
    pub fn crosses(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Crosses)
    }
    /// Attach symmetric y uncertainties (one half-width per point; extra or missing entries
    /// are ignored).
    pub fn with_y_err(mut self, half_widths: Vec<f64>) -> Self {
        self.y_err = Some(half_widths);
        self
    }
    /// Draw in this colour.
    pub fn with_colour(mut self, c: Rgb) -> Self {
        self.colour = Some(c);
        self
    }
}

/// Axis and title settings of a one-panel XY chart (see [`xy`]).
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

/// One axis: label with its unit, scale, and optionally a fixed range (else fitted to the data
/// with a small margin).
#[derive(Debug, Clone, Default)]
pub struct Axis {
    /// Label with unit, e.g. `"storage modulus E′ (MPa)"`.
    pub label: String,
    /// Logarithmic scale.
    pub log: bool,
    /// Fixed range (data units); `None` fits the data.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            log: false,
            range: None,
        }
    }
    /// A logarithmic axis.
    pub fn log(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            log: true,
            range: None,
        }
    }
    /// Fix the range (data units).
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// A short text at data coordinates (left end of the text at x, vertically centred on y).
#[derive(Debug, Clone)]
pub struct Note {
    /// x (data units).
    pub x: f64,
    /// y (data units of the left axis, or of the right axis if `right_axis`).
    pub y: f64,
    /// The text.
    pub text: String,
    /// y refers to the right axis.
    pub right_axis: bool,
}

/// One panel: a left y axis with its series, optionally a right y axis with its own series.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Left y axis.
    pub y: Axis,
    /// Series on the left axis.
    pub series: Vec<Series>,
    /// Right y axis (a twin axis), if any.
    pub y2: Option<Axis>,
    /// Series on the right axis.
    pub series2: Vec<Series>,
    /// Text notes.
    pub notes: Vec<Note>,
    /// Vertical dotted reference lines at these x (data units).
    pub x_marks: Vec<f64>,
}

impl Panel {
    /// A panel with one y axis.
    pub fn new(y: Axis, series: Vec<Series>) -> Self {
        Self {
            y,
            series,
            ..Self::default()
        }
    }
    /// Add a right-hand axis with its series.
    pub fn with_right(mut self, y2: Axis, series2: Vec<Series>) -> Self {
        self.y2 = Some(y2);
        self.series2 = series2;
        self
    }
    /// Add text notes.
    pub fn with_notes(mut self, notes: Vec<Note>) -> Self {
        self.notes.extend(notes);
        self
    }
    /// Add a vertical reference line.
    pub fn with_x_mark(mut self, x: f64) -> Self {
        self.x_marks.push(x);
        self
    }
}

/// A colour bar for the viridis colour map: what the colour means, and the range it spans
/// (the caller colours series with [`viridis`]`((v − lo)/(hi − lo))`).
#[derive(Debug, Clone)]
pub struct ColourBar {
    /// Label with unit.
    pub label: String,
    /// Value at the low (dark) and high (yellow) end.
    pub range: (f64, f64),
}

/// A figure: title, shared x axis, panels stacked top to bottom, optional colour bar.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// Title (empty: none).
    pub title: String,
    /// The x axis shared by every panel (tick labels under the bottom panel only).
    pub x: Axis,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Colour bar at the right, if any.
    pub colour_bar: Option<ColourBar>,
    /// Size in pixels (PNG) / points (SVG); default 900 × 600 for one panel, 260 more per
    /// extra panel.
    pub size_px: Option<(u32, u32)>,
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

// ---------------------------------------------------------------------------------------------
// Ticks

/// One tick: position in axis space (log10 of the value on a log axis), and its label if
/// labelled; `major` ticks get a grid line and a tick mark, minor ones a faint grid line.
#[derive(Debug, Clone, PartialEq)]
struct Tick {
    pos: f64,
    label: Option<String>,
    major: bool,
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            c => c,
        })
        .collect()
}

/// `m × 10^n` (m a small integer) as a plain number: `20`, `0.05`, `5e6`.
fn plain(m: i64, n: i32) -> String {
    if m == 0 {
        return "0".into();
    }
    if !(-3..5).contains(&n) {
        return minus(format!("{m}e{n}"));
    }
    let v = m as f64 * 10f64.powi(n);
    minus(format!("{v:.*}", (-n).max(0) as usize))
}

fn linear_ticks(lo: f64, hi: f64) -> Vec<Tick> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![];
    }
    let raw = span / 6.0;
    let mut e = raw.log10().floor() as i32;
    let f = raw / 10f64.powi(e);
    // Step mantissa in tenths (10, 20, 25, 50), so 2.5 is exact.
    let m10: i64 = if f < 1.5 {
        10
    } else if f < 2.25 {
        20
    } else if f < 3.5 {
        25
    } else if f < 7.5 {
        50
    } else {
        e += 1;
        10
    };
    let step = m10 as f64 / 10.0 * 10f64.powi(e);
    let k0 = (lo / step - 1e-9).ceil() as i64;
    let k1 = (hi / step + 1e-9).floor() as i64;
    let extra = usize::from(m10 == 25);
    let big = (k0.abs().max(k1.abs())) as f64 * step;
    let sci = big >= 1e5 || (big > 0.0 && big < 1e-3);
    let exp = if big > 0.0 {
        big.log10().floor() as i32
    } else {
        0
    };
    (k0..=k1)
        .map(|k| {
            let v = k as f64 * step;
            let label = if k == 0 {
                "0".to_string()
            } else if sci {
                let d = (exp - e).max(0) as usize + extra;
                format!("{:.*}e{exp}", d, v / 10f64.powi(exp))
            } else {
                format!("{:.*}", (extra as i32 - e).max(0) as usize, v)
            };
            Tick {
                pos: v,
                label: Some(minus(label)),
                major: true,
            }
        })
        .collect()
}

/// A typographic minus sign (U+2212) for a leading hyphen.
fn minus(s: String) -> String {
    match s.strip_prefix('-') {
        Some(r) => format!("−{r}"),
        None => s,
    }
}

fn log_ticks(lo: f64, hi: f64) -> Vec<Tick> {
    if !(hi > lo && lo.is_finite() && hi.is_finite()) {
        return vec![];
    }
    let n0 = (lo - 1e-9).ceil() as i32;
    let n1 = (hi + 1e-9).floor() as i32;
    let decades = n1 - n0 + 1;
    let inside = |p: f64| p >= lo - 1e-9 && p <= hi + 1e-9;
    let mut out = Vec::new();
    if decades >= 3 {
        let stride = ((decades as f64) / 8.0).ceil().max(1.0) as i32;
        for n in n0..=n1 {
            out.push(Tick {
                pos: n as f64,
                label: (n.rem_euclid(stride) == 0).then(|| format!("10{}", superscript(n))),
                major: true,
            });
        }
        if decades <= 8 {
            for n in (n0 - 1)..=n1 {
                for m in 2..=9 {
                    let p = n as f64 + (m as f64).log10();
                    if inside(p) {
                        out.push(Tick {
                            pos: p,
                            label: None,
                            major: false,
                        });
                    }
                }
            }
        }
    } else {
        let lo_n = lo.floor() as i32;
        let hi_n = hi.ceil() as i32;
        let pick = |ms: &[i64]| -> Vec<(i64, i32)> {
            let mut v = Vec::new();
            for n in lo_n..=hi_n {
                for &m in ms {
                    if inside(n as f64 + (m as f64).log10()) {
                        v.push((m, n));
                    }
                }
            }
            v
        };
        let mut labelled = pick(&[1, 2, 5]);
        if labelled.len() < 3 {
            labelled = pick(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
        }
        for n in lo_n..=hi_n {
            for m in 1..=9i64 {
                let p = n as f64 + (m as f64).log10();
                if !inside(p) {
                    continue;
                }
                let lab = labelled.contains(&(m, n));
                out.push(Tick {
                    pos: p,
                    label: lab.then(|| plain(m, n)),
                    major: lab || m == 1,
                });
            }
        }
    }
    out
}

fn ticks(lo: f64, hi: f64, log: bool) -> Vec<Tick> {
    if log {
        log_ticks(lo, hi)
    } else {
        linear_ticks(lo, hi)
    }
}

// ---------------------------------------------------------------------------------------------
// Data space

fn tf(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

/// The fitted range of an axis in axis space, from values in axis space.
fn fit_range(axis: &Axis, vals: &[f64]) -> Option<(f64, f64)> {
    if let Some((a, b)) = axis.range {
        let (a, b) = (tf(a, axis.log)?, tf(b, axis.log)?);
        return (b > a).then_some((a, b));
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in vals {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let span = hi - lo;
    let pad = if axis.log {
        (span * 0.05).max(0.05)
    } else if span > 0.0 {
        span * 0.05
    } else {
        lo.abs().max(1e-12) * 0.05
    };
    Some((lo - pad, hi + pad))
}

fn series_values(s: &Series, xlog: bool, ylog: bool, xs: &mut Vec<f64>, ys: &mut Vec<f64>) {
    for (i, &(x, y)) in s.points.iter().enumerate() {
        let (Some(tx), Some(ty)) = (tf(x, xlog), tf(y, ylog)) else {
            continue;
        };
        xs.push(tx);
        ys.push(ty);
        if let Some(e) = s.y_err.as_ref().and_then(|e| e.get(i)).copied() {
            if e.is_finite() && e > 0.0 {
                ys.extend(tf(y + e, ylog));
                ys.extend(tf(y - e, ylog));
            }
        }
    }
}

/// A plot rectangle (logical pixels, y down) and the axis-space ranges it shows.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    xr: (f64, f64),
    yr: (f64, f64),
}

impl Frame {
    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.x0 + (x - self.xr.0) / (self.xr.1 - self.xr.0) * (self.x1 - self.x0),
            self.y1 - (y - self.yr.0) / (self.yr.1 - self.yr.0) * (self.y1 - self.y0),
        )
    }
    fn contains(&self, x: f64, y: f64) -> bool {
        let ex = 1e-9 * (self.xr.1 - self.xr.0);
        let ey = 1e-9 * (self.yr.1 - self.yr.0);
        x >= self.xr.0 - ex && x <= self.xr.1 + ex && y >= self.yr.0 - ey && y <= self.yr.1 + ey
    }
    /// Liang–Barsky clip of the segment a→b (axis space) to the frame's ranges.
    fn clip(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - self.xr.0),
            (dx, self.xr.1 - a.0),
            (-dy, a.1 - self.yr.0),
            (dy, self.yr.1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        (t0 <= t1).then_some((
            (a.0 + t0 * dx, a.1 + t0 * dy),
            (a.0 + t1 * dx, a.1 + t1 * dy),
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Painting

const FONT_TITLE: f64 = 20.0;
const FONT_LABEL: f64 = 16.0;
const FONT_TICK: f64 = 14.0;
const FONT_NOTE: f64 = 12.0;
const GRID_MAJOR: Rgb = Rgb(221, 221, 221);
const GRID_MINOR: Rgb = Rgb(241, 241, 241);
const INK: Rgb = Rgb(0, 0, 0);

type Res<T> = std::result::Result<T, String>;

/// Drawing in logical pixels on an area rendered `k` times larger.
struct Painter<'a, DB: DrawingBackend> {
    area: &'a DrawingArea<DB, Shift>,
    k: f64,
}

impl<DB: DrawingBackend> Painter<'_, DB> {
    fn p(&self, (x, y): (f64, f64)) -> (i32, i32) {
        ((x * self.k).round() as i32, (y * self.k).round() as i32)
    }
    fn w(&self, w: f64) -> u32 {
        (w * self.k).round().max(1.0) as u32
    }
    fn path(&self, pts: &[(f64, f64)], c: Rgb, width: f64) -> Res<()> {
        if pts.len() < 2 {
            return Ok(());
        }
        let v: Vec<(i32, i32)> = pts.iter().map(|&q| self.p(q)).collect();
        self.area
            .draw(&PathElement::new(v, c.rgb().stroke_width(self.w(width))))
            .map_err(|e| e.to_string())
    }
    fn dashed(&self, pts: &[(f64, f64)], c: Rgb, width: f64, on: f64, off: f64) -> Res<()> {
        // Walk the polyline, emitting the "on" stretches of an on/off pattern.
        let mut phase = 0.0; // distance into the current on+off period
        let period = on + off;
        let mut cur: Vec<(f64, f64)> = Vec::new();
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            if len == 0.0 {
                continue;
            }
            let mut s = 0.0;
            while s < len {
                let in_on = phase < on;
                let left = if in_on { on - phase } else { period - phase };
                let step = left.min(len - s);
                let at = |d: f64| (a.0 + (b.0 - a.0) * d / len, a.1 + (b.1 - a.1) * d / len);
                if in_on {
                    if cur.is_empty() {
                        cur.push(at(s));
                    }
                    cur.push(at(s + step));
                }
                s += step;
                phase += step;
                if in_on && phase >= on - 1e-12 {
                    self.path(&cur, c, width)?;
                    cur.clear();
                }
                if phase >= period - 1e-12 {
                    phase = 0.0;
                }
            }
        }
        self.path(&cur, c, width)
    }
    fn rect(&self, a: (f64, f64), b: (f64, f64), c: Rgb) -> Res<()> {
        self.area
            .draw(&Rectangle::new([self.p(a), self.p(b)], c.rgb().filled()))
            .map_err(|e| e.to_string())
    }
    fn rect_outline(&self, a: (f64, f64), b: (f64, f64), c: Rgb, width: f64) -> Res<()> {
        self.path(&[a, (b.0, a.1), b, (a.0, b.1), a], c, width)
    }
    fn disc(&self, at: (f64, f64), r: f64, c: Rgb) -> Res<()> {
        self.area
            .draw(&Circle::new(
                self.p(at),
                (r * self.k).round() as i32,
                c.rgb().filled(),
            ))
            .map_err(|e| e.to_string())
    }
    fn cross(&self, (x, y): (f64, f64), r: f64, c: Rgb) -> Res<()> {
        self.path(&[(x - r, y - r), (x + r, y + r)], c, 1.6)?;
        self.path(&[(x - r, y + r), (x + r, y - r)], c, 1.6)
    }
    fn style(&self, size: f64, c: Rgb) -> TextStyle<'static> {
        let mut st = TextStyle::from(("sans-serif", size * self.k).into_font());
        st.color = c.rgb().to_backend_color();
        st
    }
    fn text(&self, s: &str, at: (f64, f64), size: f64, h: HPos, v: VPos, c: Rgb) -> Res<()> {
        if s.is_empty() {
            return Ok(());
        }
        let st = self.style(size, c).pos(Pos::new(h, v));
        self.area
            .draw(&Text::new(s.to_string(), self.p(at), st))
            .map_err(|e| e.to_string())
    }
    /// Text rotated 90° anticlockwise (reading upwards), centred on `at`.
    fn text_up(&self, s: &str, at: (f64, f64), size: f64) -> Res<()> {
        if s.is_empty() {
            return Ok(());
        }
        let (w, h) = self.size(s, size);
        // Rotated by 270°, the text's own left/top anchor lands at the bottom-left of the
        // rotated box; place it so the box is centred on `at`.
        let st = self
            .style(size, INK)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Left, VPos::Top));
        let origin = (at.0 - h / 2.0, at.1 + w / 2.0);
        self.area
            .draw(&Text::new(s.to_string(), self.p(origin), st))
            .map_err(|e| e.to_string())
    }
    /// Logical width and height of a text.
    fn size(&self, s: &str, size: f64) -> (f64, f64) {
        if s.is_empty() {
            return (0.0, 0.0);
        }
        let st = self.style(size, INK);
        match self.area.estimate_text_size(s, &st) {
            Ok((w, h)) => (w as f64 / self.k, h as f64 / self.k),
            Err(_) => (s.chars().count() as f64 * size * 0.6, size),
        }
    }
}

fn draw_series<DB: DrawingBackend>(
    pt: &Painter<DB>,
    fr: &Frame,
    s: &Series,
    c: Rgb,
    xlog: bool,
    ylog: bool,
) -> Res<()> {
    let pts: Vec<Option<(f64, f64)>> = s
        .points
        .iter()
        .map(|&(x, y)| Some((tf(x, xlog)?, tf(y, ylog)?)))
        .collect();
    match s.style {
        Style::Line | Style::Dashed => {
            let mut runs: Vec<Vec<(f64, f64)>> = vec![vec![]];
            for w in pts.windows(2) {
                let (Some(a), Some(b)) = (w[0], w[1]) else {
                    runs.push(vec![]);
                    continue;
                };
                match fr.clip(a, b) {
                    Some((ca, cb)) => {
                        let cur = runs.last_mut().expect("runs is never empty");
                        if cur.last() != Some(&fr.px(ca.0, ca.1)) {
                            if !cur.is_empty() {
                                runs.push(vec![]);
                            }
                            let cur = runs.last_mut().expect("runs is never empty");
                            cur.push(fr.px(ca.0, ca.1));
                        }
                        let cur = runs.last_mut().expect("runs is never empty");
                        cur.push(fr.px(cb.0, cb.1));
                        if cb != b {
                            runs.push(vec![]);
                        }
                    }
                    None => runs.push(vec![]),
                }
            }
            for r in runs.iter().filter(|r| r.len() >= 2) {
                if s.style == Style::Line {
                    pt.path(r, c, 2.0)?;
                } else {
                    pt.dashed(r, c, 2.0, 8.0, 5.0)?;
                }
            }
        }
        Style::Points | Style::Crosses => {
            for &(x, y) in pts.iter().flatten() {
                if !fr.contains(x, y) {
                    continue;
                }
                let q = fr.px(x, y);
                if s.style == Style::Points {
                    pt.disc(q, 3.2, c)?;
                } else {
                    pt.cross(q, 3.8, c)?;
                }
            }
        }
    }
    if let Some(errs) = &s.y_err {
        for (i, &(x, y)) in s.points.iter().enumerate() {
            let Some(e) = errs.get(i).copied().filter(|e| e.is_finite() && *e > 0.0) else {
                continue;
            };
            let Some(tx) = tf(x, xlog) else { continue };
            let lo = tf(y - e, ylog).unwrap_or(fr.yr.0).max(fr.yr.0);
            let Some(hi) = tf(y + e, ylog).map(|v| v.min(fr.yr.1)) else {
                continue;
            };
            if !(tx >= fr.xr.0 && tx <= fr.xr.1) || hi < lo {
                continue;
            }
            let (px, py0) = fr.px(tx, lo);
            let (_, py1) = fr.px(tx, hi);
            pt.path(&[(px, py0), (px, py1)], c, 1.4)?;
            pt.path(&[(px - 4.0, py0), (px + 4.0, py0)], c, 1.4)?;
            pt.path(&[(px - 4.0, py1), (px + 4.0, py1)], c, 1.4)?;
        }
    }
    Ok(())
}

fn legend_sample<DB: DrawingBackend>(
    pt: &Painter<DB>,
    (x, y): (f64, f64),
    s: &Series,
    c: Rgb,
) -> Res<()> {
    match s.style {
        Style::Line => pt.path(&[(x, y), (x + 26.0, y)], c, 2.0)?,
        Style::Dashed => pt.dashed(&[(x, y), (x + 26.0, y)], c, 2.0, 8.0, 5.0)?,
        Style::Points => pt.disc((x + 13.0, y), 3.2, c)?,
        Style::Crosses => pt.cross((x + 13.0, y), 3.8, c)?,
    }
    if s.y_err.is_some() {
        pt.path(&[(x + 13.0, y - 7.0), (x + 13.0, y + 7.0)], c, 1.4)?;
    }
    Ok(())
}

/// A filled map z(x, y) drawn into the (only) panel.
struct MapLayer<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    z: &'a [Vec<f64>],
    zr: (f64, f64),
}

/// Cell edges: midpoints between neighbours, half a spacing beyond the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - (v[1] - v[0]) / 2.0);
    for w in v.windows(2) {
        e.push((w[0] + w[1]) / 2.0);
    }
    e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
    e
}

const LEGEND_ROW: f64 = 21.0;

struct LegendItem<'a> {
    s: &'a Series,
    c: Rgb,
    w: f64,
}

fn render<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    k: f64,
    (w, h): (f64, f64),
    fig: &Figure,
    map: Option<&MapLayer>,
) -> Res<()> {
    let pt = Painter { area, k };
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let margin = 14.0;
    // Colours: explicit, else the palette in order over every series of the figure.
    let mut next = 0usize;
    let mut colour_of = |s: &Series| -> Rgb {
        s.colour.unwrap_or_else(|| {
            let c = palette(next);
            next += 1;
            c
        })
    };
    let colours: Vec<(Vec<Rgb>, Vec<Rgb>)> = fig
        .panels
        .iter()
        .map(|p| {
            (
                p.series.iter().map(&mut colour_of).collect(),
                p.series2.iter().map(&mut colour_of).collect(),
            )
        })
        .collect();
    // Ranges.
    let mut xs_all = Vec::new();
    let mut panel_y: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for p in &fig.panels {
        let (mut ya, mut yb) = (Vec::new(), Vec::new());
        for s in &p.series {
            series_values(s, fig.x.log, p.y.log, &mut xs_all, &mut ya);
        }
        let y2log = p.y2.as_ref().map(|a| a.log).unwrap_or(false);
        for s in &p.series2 {
            series_values(s, fig.x.log, y2log, &mut xs_all, &mut yb);
        }
        panel_y.push((ya, yb));
    }
    let xr = if let Some(m) = map {
        let e = edges(m.xs);
        (e[0], e[e.len() - 1])
    } else {
        fit_range(&fig.x, &xs_all).ok_or("nothing to plot (no finite points)")?
    };
    let mut yranges = Vec::new();
    for (i, p) in fig.panels.iter().enumerate() {
        let yr = if let Some(m) = map.filter(|_| i == 0) {
            let e = edges(m.ys);
            Some((e[0], e[e.len() - 1]))
        } else {
            fit_range(&p.y, &panel_y[i].0)
        };
        let y2r = p.y2.as_ref().and_then(|a| fit_range(a, &panel_y[i].1));
        // A panel whose left axis is empty borrows the right axis's range and vice versa.
        let yr = yr.or(y2r).ok_or("nothing to plot (no finite points)")?;
        yranges.push((yr, y2r));
    }
    let xt = ticks(xr.0, xr.1, fig.x.log);
    let yticks: Vec<(Vec<Tick>, Option<Vec<Tick>>)> = fig
        .panels
        .iter()
        .zip(&yranges)
        .map(|(p, (yr, y2r))| {
            (
                ticks(yr.0, yr.1, p.y.log),
                p.y2.as_ref().zip(*y2r).map(|(a, r)| ticks(r.0, r.1, a.log)),
            )
        })
        .collect();
    let label_w = |t: &[Tick]| {
        t.iter()
            .filter_map(|t| t.label.as_deref())
            .map(|l| pt.size(l, FONT_TICK).0)
            .fold(0.0, f64::max)
    };
    let left = yticks.iter().map(|(t, _)| label_w(t)).fold(0.0, f64::max) + 8.0 + FONT_LABEL + 10.0;
    let right_ticks = yticks
        .iter()
        .filter_map(|(_, t)| t.as_ref().map(|t| label_w(t)))
        .fold(None, |a: Option<f64>, b| Some(a.unwrap_or(0.0).max(b)));
    let right = match right_ticks {
        Some(tw) => tw + 8.0 + FONT_LABEL + 10.0,
        None => 18.0,
    };
    // Colour bar ticks and width.
    let cbar = fig.colour_bar.as_ref().or(None);
    let cbar_ticks = cbar.map(|c| linear_ticks(c.range.0, c.range.1));
    let cbar_w = cbar_ticks
        .as_ref()
        .map(|t| 18.0 + 6.0 + label_w(t) + 8.0 + FONT_LABEL + 10.0 + 14.0)
        .unwrap_or(0.0);
    // Legend: flow layout under the x-axis label.
    let mut items = Vec::new();
    for (p, (c1, c2)) in fig.panels.iter().zip(&colours) {
        for (s, &c) in p.series.iter().zip(c1).chain(p.series2.iter().zip(c2)) {
            if s.name.is_empty() {
                continue;
            }
            items.push(LegendItem {
                s,
                c,
                w: 26.0 + 7.0 + pt.size(&s.name, FONT_TICK).0 + 20.0,
            });
        }
    }
    let avail = w - 2.0 * margin;
    let mut rows: Vec<Vec<&LegendItem>> = Vec::new();
    let mut roww = f64::INFINITY;
    for it in &items {
        if roww + it.w > avail {
            rows.push(vec![]);
            roww = 0.0;
        }
        rows.last_mut().expect("a row was pushed").push(it);
        roww += it.w;
    }
    let legend_h = if rows.is_empty() {
        0.0
    } else {
        rows.len() as f64 * LEGEND_ROW + 10.0
    };
    // A title wider than the figure is set smaller (down to the tick size), then broken
    // into two lines at the space nearest its middle: never cut off at the edges.
    let avail = w - 2.0 * margin;
    let fit = |lines: &[String]| {
        let widest = |size| lines.iter().map(|l| pt.size(l, size).0).fold(0.0, f64::max);
        let mut size = FONT_TITLE;
        while size > FONT_TICK && widest(size) > avail {
            size -= 1.0;
        }
        (size, widest(size) <= avail)
    };
    let mut title_lines = vec![fig.title.clone()];
    let (mut title_size, fits) = fit(&title_lines);
    if !fits {
        let t = &fig.title;
        let mid = (0..=t.len() / 2)
            .rev()
            .find(|&i| t.is_char_boundary(i))
            .unwrap_or(0);
        let cut = t[..mid]
            .rfind(' ')
            .into_iter()
            .chain(t[mid..].find(' ').map(|i| i + mid))
            .min_by_key(|&i| i.abs_diff(mid));
        if let Some(i) = cut {
            title_lines = vec![
                t[..i].trim_end().to_string(),
                t[i..].trim_start().to_string(),
            ];
            title_size = fit(&title_lines).0;
        }
    }
    let title_h = if fig.title.is_empty() {
        0.0
    } else {
        title_lines.len() as f64 * (title_size + 4.0) + 12.0
    };
    let x_axis_h = 8.0 + FONT_TICK + 8.0 + FONT_LABEL + 6.0;
    let x0 = margin + left;
    let x1 = w - margin - right - cbar_w;
    let top = margin + title_h;
    let bottom = h - margin - legend_h - x_axis_h;
    let n = fig.panels.len().max(1) as f64;
    let gap = 14.0;
    let ph = (bottom - top - gap * (n - 1.0)) / n;
    if ph < 40.0 || x1 - x0 < 80.0 {
        return Err("figure too small for its labels and legend".into());
    }
    if !fig.title.is_empty() {
        for (i, line) in title_lines.iter().enumerate() {
            pt.text(
                line,
                (w / 2.0, margin + i as f64 * (title_size + 4.0)),
                title_size,
                HPos::Center,
                VPos::Top,
                INK,
            )?;
        }
    }
    for (i, p) in fig.panels.iter().enumerate() {
        let y0 = top + i as f64 * (ph + gap);
        let y1 = y0 + ph;
        let (yr, y2r) = yranges[i];
        let fr = Frame {
            x0,
            x1,
            y0,
            y1,
            xr,
            yr,
        };
        let fr2 = y2r.map(|r| Frame { yr: r, ..fr });
        let (yt, y2t) = &yticks[i];
        // Grid: minor first, then major.
        for major in [false, true] {
            let c = if major { GRID_MAJOR } else { GRID_MINOR };
            for t in xt.iter().filter(|t| t.major == major) {
                let (px, _) = fr.px(t.pos, yr.0);
                pt.path(&[(px, y0), (px, y1)], c, 1.0)?;
            }
            for t in yt.iter().filter(|t| t.major == major) {
                let (_, py) = fr.px(xr.0, t.pos);
                pt.path(&[(x0, py), (x1, py)], c, 1.0)?;
            }
        }
        if let (Some(m), 0) = (map, i) {
            let (ex, ey) = (edges(m.xs), edges(m.ys));
            let span = m.zr.1 - m.zr.0;
            for (a, row) in m.z.iter().enumerate() {
                for (b, &v) in row.iter().enumerate() {
                    let c = if v.is_finite() {
                        viridis(if span > 0.0 { (v - m.zr.0) / span } else { 0.5 })
                    } else {
                        Rgb(200, 200, 200)
                    };
                    let pa = fr.px(ex[a], ey[b + 1]);
                    let pb = fr.px(ex[a + 1], ey[b]);
                    pt.rect(pa, pb, c)?;
                }
            }
        }
        for &xm in &p.x_marks {
            if let Some(tx) = tf(xm, fig.x.log).filter(|v| *v >= xr.0 && *v <= xr.1) {
                let (px, _) = fr.px(tx, yr.0);
                pt.dashed(&[(px, y0), (px, y1)], Rgb(110, 110, 110), 1.0, 3.0, 3.0)?;
            }
        }
        let (c1, c2) = &colours[i];
        for (s, &c) in p.series.iter().zip(c1) {
            draw_series(&pt, &fr, s, c, fig.x.log, p.y.log)?;
        }
        if let (Some(a), Some(f2)) = (&p.y2, &fr2) {
            for (s, &c) in p.series2.iter().zip(c2) {
                draw_series(&pt, f2, s, c, fig.x.log, a.log)?;
            }
        }
        for nt in &p.notes {
            let (f, ylog) = match (nt.right_axis, &fr2, &p.y2) {
                (true, Some(f2), Some(a)) => (f2, a.log),
                _ => (&fr, p.y.log),
            };
            if let (Some(tx), Some(ty)) = (tf(nt.x, fig.x.log), tf(nt.y, ylog)) {
                if f.contains(tx, ty) {
                    pt.text(
                        &nt.text,
                        f.px(tx, ty),
                        FONT_NOTE,
                        HPos::Left,
                        VPos::Center,
                        Rgb(60, 60, 60),
                    )?;
                }
            }
        }
        // Frame, tick marks (inwards), labels.
        pt.rect_outline((x0, y0), (x1, y1), INK, 1.2)?;
        for t in &xt {
            let (px, _) = fr.px(t.pos, yr.0);
            let len = if t.major { 6.0 } else { 3.0 };
            pt.path(&[(px, y1), (px, y1 - len)], INK, 1.0)?;
            pt.path(&[(px, y0), (px, y0 + len)], INK, 1.0)?;
            if i + 1 == fig.panels.len() {
                if let Some(l) = &t.label {
                    pt.text(l, (px, y1 + 7.0), FONT_TICK, HPos::Center, VPos::Top, INK)?;
                }
            }
        }
        for t in yt {
            let (_, py) = fr.px(xr.0, t.pos);
            let len = if t.major { 6.0 } else { 3.0 };
            pt.path(&[(x0, py), (x0 + len, py)], INK, 1.0)?;
            if y2t.is_none() {
                pt.path(&[(x1, py), (x1 - len, py)], INK, 1.0)?;
            }
            if let Some(l) = &t.label {
                pt.text(l, (x0 - 7.0, py), FONT_TICK, HPos::Right, VPos::Center, INK)?;
            }
        }
        pt.text_up(
            &p.y.label,
            (margin + FONT_LABEL / 2.0, (y0 + y1) / 2.0),
            FONT_LABEL,
        )?;
        if let (Some(a), Some(t2), Some(f2)) = (&p.y2, y2t, &fr2) {
            for t in t2 {
                let (_, py) = f2.px(xr.0, t.pos);
                let len = if t.major { 6.0 } else { 3.0 };
                pt.path(&[(x1, py), (x1 - len, py)], INK, 1.0)?;
                if let Some(l) = &t.label {
                    pt.text(l, (x1 + 7.0, py), FONT_TICK, HPos::Left, VPos::Center, INK)?;
                }
            }
            pt.text_up(
                &a.label,
                (x1 + right - FONT_LABEL / 2.0 - 4.0, (y0 + y1) / 2.0),
                FONT_LABEL,
            )?;
        }
    }
    pt.text(
        &fig.x.label,
        ((x0 + x1) / 2.0, bottom + 8.0 + FONT_TICK + 8.0),
        FONT_LABEL,
        HPos::Center,
        VPos::Top,
        INK,
    )?;
    // Colour bar.
    if let (Some(cb), Some(ct)) = (cbar, &cbar_ticks) {
        let bx0 = x1 + right + 14.0;
        let bx1 = bx0 + 18.0;
        let (by0, by1) = (top, bottom);
        let steps = 128;
        for s in 0..steps {
            let ya = by1 - (by1 - by0) * s as f64 / steps as f64;
            let yb = by1 - (by1 - by0) * (s + 1) as f64 / steps as f64;
            pt.rect(
                (bx0, yb),
                (bx1, ya),
                viridis((s as f64 + 0.5) / steps as f64),
            )?;
        }
        pt.rect_outline((bx0, by0), (bx1, by1), INK, 1.0)?;
        let (lo, hi) = cb.range;
        let mut lw: f64 = 0.0;
        for t in ct {
            let py = by1 - (t.pos - lo) / (hi - lo) * (by1 - by0);
            pt.path(&[(bx1, py), (bx1 + 5.0, py)], INK, 1.0)?;
            if let Some(l) = &t.label {
                pt.text(l, (bx1 + 7.0, py), FONT_TICK, HPos::Left, VPos::Center, INK)?;
                lw = lw.max(pt.size(l, FONT_TICK).0);
            }
        }
        pt.text_up(
            &cb.label,
            (bx1 + 7.0 + lw + 8.0 + FONT_LABEL / 2.0, (by0 + by1) / 2.0),
            FONT_LABEL,
        )?;
    }
    // Legend rows, left-aligned under the x-axis label.
    let mut ly = h - margin - legend_h + 10.0 + LEGEND_ROW / 2.0;
    for row in &rows {
        let mut lx = margin;
        for it in row {
            legend_sample(&pt, (lx, ly), it.s, it.c)?;
            pt.text(
                &it.s.name,
                (lx + 33.0, ly),
                FONT_TICK,
                HPos::Left,
                VPos::Center,
                INK,
            )?;
            lx += it.w;
        }
        ly += LEGEND_ROW;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Files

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

/// Supersampling factor of PNG output.
const SUPERSAMPLE: u32 = 3;

fn write(path: &Path, size: (u32, u32), fig: &Figure, map: Option<&MapLayer>) -> Result<()> {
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
    let logical = (size.0 as f64, size.1 as f64);
    let r: Res<()> = if is_svg(path) {
        (|| {
            let area = SVGBackend::new(&tmp, size).into_drawing_area();
            render(&area, 1.0, logical, fig, map)?;
            area.present().map_err(|e| e.to_string())
        })()
    } else {
        rasterize(size, fig, map).and_then(|small| {
            let mut be = BitMapBackend::new(&tmp, size);
            be.blit_bitmap((0, 0), size, &small)
                .map_err(|e| e.to_string())?;
            be.present().map_err(|e| e.to_string())
        })
    };
    match r {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(plot_err(path, e))
        }
    }
}

/// Render at [`SUPERSAMPLE`]× and box-filter down: an RGB buffer of `size`.
fn rasterize(size: (u32, u32), fig: &Figure, map: Option<&MapLayer>) -> Res<Vec<u8>> {
    let s = SUPERSAMPLE;
    let (bw, bh) = (size.0 * s, size.1 * s);
    let mut big = vec![255u8; (bw * bh * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut big, (bw, bh)).into_drawing_area();
        render(&area, s as f64, (size.0 as f64, size.1 as f64), fig, map)?;
        area.present().map_err(|e| e.to_string())?;
    }
    Ok(downsample(&big, size, s))
}

/// Box-filter an RGB buffer `s` times larger than `(w, h)` down to `(w, h)`.
fn downsample(big: &[u8], (w, h): (u32, u32), s: u32) -> Vec<u8> {
    let (w, h, s) = (w as usize, h as usize, s as usize);
    let bw = w * s;
    let mut out = vec![0u8; w * h * 3];
    let n = (s * s) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 3];
            for dy in 0..s {
                let row = (y * s + dy) * bw;
                for dx in 0..s {
                    let i = (row + x * s + dx) * 3;
                    acc[0] += big[i] as u32;
                    acc[1] += big[i + 1] as u32;
                    acc[2] += big[i + 2] as u32;
                }
            }
            let o = (y * w + x) * 3;
            for c in 0..3 {
                out[o + c] = ((acc[c] + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Draw a figure to `path` (PNG, or SVG if the extension is `.svg`).
pub fn figure(path: &Path, fig: &Figure) -> Result<()> {
    if fig.panels.is_empty() {
        return Err(Error::Invalid(format!(
            "{}: a figure needs at least one panel",
            path.display()
        )));
    }
    let n = fig.panels.len() as u32;
    let size = fig.size_px.unwrap_or((900, 600 + 260 * (n - 1)));
    write(path, size, fig, None)
}

/// Draw a one-panel XY chart to `path` (PNG, or SVG if the extension is `.svg`), 900 × 600.
pub fn xy(path: &Path, chart: &Chart, series: &[Series]) -> Result<()> {
    figure(
        path,
        &Figure {
            title: chart.title.clone(),
            x: Axis {
                label: chart.x_label.clone(),
                log: chart.log_x,
                range: None,
            },
            panels: vec![Panel::new(
                Axis {
                    label: chart.y_label.clone(),
                    log: chart.log_y,
                    range: None,
                },
                series.to_vec(),
            )],
            ..Figure::default()
        },
    )
}

/// A one-panel chart with a second quantity on a right-hand axis: `left` against
/// `chart.y_label`, `right` against `right_axis`.
pub fn xy_twin(
    path: &Path,
    chart: &Chart,
    left: &[Series],
    right_axis: &Axis,
    right: &[Series],
) -> Result<()> {
    figure(
        path,
        &Figure {
            title: chart.title.clone(),
            x: Axis {
                label: chart.x_label.clone(),
                log: chart.log_x,
                range: None,
            },
            panels: vec![Panel::new(
                Axis {
                    label: chart.y_label.clone(),
                    log: chart.log_y,
                    range: None,
                },
                left.to_vec(),
            )
            .with_right(right_axis.clone(), right.to_vec())],
            ..Figure::default()
        },
    )
}

/// A map of z(x, y) on a grid drawn as filled cells in the viridis colour map, with an
/// unlabelled colour bar: `z[i][j]` belongs to `xs[i]`, `ys[j]`. Prefer
/// [`heat_map_labelled`], which names the mapped quantity and its unit on the colour bar.
pub fn heat_map(path: &Path, chart: &Chart, xs: &[f64], ys: &[f64], z: &[Vec<f64>]) -> Result<()> {
    heat_map_labelled(path, chart, "", xs, ys, z)
}

/// A map of z(x, y) on a grid (`z[i][j]` belongs to `xs[i]`, `ys[j]`; cell edges midway
/// between grid values) in the viridis colour map, with a colour bar labelled `z_label`
/// (quantity and unit). Non-finite cells are grey. Linear axes (the chart's log flags are
/// ignored).
pub fn heat_map_labelled(
    path: &Path,
    chart: &Chart,
    z_label: &str,
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
) -> Result<()> {
    let (zmin, zmax) = z
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
            (a.0.min(v), a.1.max(v))
        });
    let zr = if zmin.is_finite() {
        if zmax > zmin {
            (zmin, zmax)
        } else {
            (zmin - 0.5, zmin + 0.5)
        }
    } else {
        (0.0, 1.0)
    };
    heat_map_in_range(path, chart, z_label, xs, ys, z, zr)
}

/// [`heat_map_labelled`] with the colour range `zr` given (a categorical map whose colours
/// must mean the same in every figure, e.g. phases 0–3), not taken from the data.
pub fn heat_map_in_range(
    path: &Path,
    chart: &Chart,
    z_label: &str,
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    zr: (f64, f64),
) -> Result<()> {
    let monotone = |v: &[f64]| v.windows(2).all(|w| w[1] > w[0]) && v.iter().all(|x| x.is_finite());
    if xs.len() < 2
        || ys.len() < 2
        || z.len() != xs.len()
        || z.iter().any(|r| r.len() != ys.len())
        || !monotone(xs)
        || !monotone(ys)
    {
        return Err(Error::Invalid(format!(
            "{}: heat map needs a full grid of at least 2 × 2 values on increasing x and y",
            path.display()
        )));
    }
    if !(zr.0.is_finite() && zr.1.is_finite() && zr.1 > zr.0) {
        return Err(Error::Invalid(format!(
            "{}: colour range {zr:?} must be finite and increasing",
            path.display()
        )));
    }
    let fig = Figure {
        title: chart.title.clone(),
        x: Axis::linear(chart.x_label.clone()),
        panels: vec![Panel::new(Axis::linear(chart.y_label.clone()), vec![])],
        colour_bar: Some(ColourBar {
            label: z_label.to_string(),
            range: zr,
        }),
        size_px: None,
    };
    let layer = MapLayer { xs, ys, z, zr };
    write(path, (900, 700), &fig, Some(&layer))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(t: &[Tick]) -> Vec<String> {
        t.iter().filter_map(|t| t.label.clone()).collect()
    }

    #[test]
    fn linear_ticks_are_clean_multiples() {
        // A range straddling zero gives exactly "0", never a float-noise label like 1.4e-17.
        let t = linear_ticks(-0.7, 1.1);
        assert_eq!(
            labels(&t),
            ["−0.50", "−0.25", "0", "0.25", "0.50", "0.75", "1.00"]
        );
        assert_eq!(
            labels(&linear_ticks(-1e-17, 4.2)),
            ["0", "0.5", "1.0", "1.5", "2.0", "2.5", "3.0", "3.5", "4.0"]
        );
        // 0.1 + 0.2 style accumulation cannot leak: ticks are k·step.
        let t = linear_ticks(0.0, 0.3);
        assert!(labels(&t).iter().all(|l| l.len() <= 5), "{:?}", labels(&t));
        assert_eq!(
            labels(&linear_ticks(-2.2, 9.7)),
            ["−2", "0", "2", "4", "6", "8"]
        );
        // A 2.5 step in tens has no decimals; in tenths, two.
        assert_eq!(
            labels(&linear_ticks(-69.9, 70.0)),
            ["−50", "−25", "0", "25", "50"]
        );
        // Large and small values share one exponent.
        assert_eq!(
            labels(&linear_ticks(0.0, 3.1e6)),
            ["0", "0.5e6", "1.0e6", "1.5e6", "2.0e6", "2.5e6", "3.0e6"]
        );
        assert_eq!(
            labels(&linear_ticks(1e-6, 7e-6)),
            ["1e-6", "2e-6", "3e-6", "4e-6", "5e-6", "6e-6", "7e-6"]
        );
        // A 2.5 step carries one more decimal.
        assert_eq!(
            labels(&linear_ticks(0.0, 1.6)),
            ["0", "0.25", "0.50", "0.75", "1.00", "1.25", "1.50"]
        );
    }

    #[test]
    fn log_ticks_label_decades() {
        // 1e-2 … 1e11 (thirteen decades): labels every second decade, as powers of ten.
        let t = log_ticks(-1.8, 11.0);
        let l = labels(&t);
        assert_eq!(l[0], "10⁰");
        assert!(l.contains(&"10²".to_string()) && l.contains(&"10¹⁰".to_string()));
        assert!(!l.contains(&"10¹".to_string()));
        // Three decades: every decade labelled, minor ticks at 2…9.
        let t = log_ticks(-3.0, -0.5);
        assert_eq!(labels(&t), ["10⁻³", "10⁻²", "10⁻¹"]);
        assert!(t
            .iter()
            .any(|t| !t.major && (t.pos - 2f64.log10() + 3.0).abs() < 1e-12));
        // 1–70 Hz: too few decades; 1-2-5 plain labels.
        assert_eq!(
            labels(&log_ticks(0.0, 70f64.log10())),
            ["1", "2", "5", "10", "20", "50"]
        );
        assert_eq!(
            labels(&log_ticks(-1.5, -1.1)),
            ["0.04", "0.05", "0.06", "0.07"]
        );
    }

    #[test]
    fn clip_keeps_the_inside_part() {
        let fr = Frame {
            x0: 0.0,
            x1: 1.0,
            y0: 0.0,
            y1: 1.0,
            xr: (0.0, 1.0),
            yr: (0.0, 1.0),
        };
        let (a, b) = fr.clip((-1.0, 0.5), (2.0, 0.5)).unwrap();
        assert_eq!((a, b), ((0.0, 0.5), (1.0, 0.5)));
        assert!(fr.clip((2.0, 2.0), (3.0, 3.0)).is_none());
    }

    #[test]
    fn writes_png_and_svg_and_refuses_empty() {
        let dir = tempfile::tempdir().unwrap();
        let pts: Vec<(f64, f64)> = (1..50).map(|i| (i as f64, (i as f64).sqrt())).collect();
        let chart = Chart {
            title: "test".into(),
            x_label: "x (m)".into(),
            y_label: "y (N)".into(),
            log_x: true,
            log_y: false,
        };
        for name in ["a.png", "a.svg"] {
            let p = dir.path().join(name);
            xy(
                &p,
                &chart,
                &[
                    Series::line("sqrt", pts.clone()),
                    Series::points("pts", pts.clone()).with_y_err(vec![0.3; 49]),
                ],
            )
            .unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        }
        let z = vec![vec![0.0, 1.0], vec![2.0, 3.0]];
        heat_map_labelled(
            &dir.path().join("h.png"),
            &chart,
            "z (J)",
            &[0.0, 1.0],
            &[0.0, 1.0],
            &z,
        )
        .unwrap();
        assert!(xy(&dir.path().join("e.png"), &chart, &[]).is_err());
        assert!(!dir.path().join("e.png").exists());
        // Nothing but the written files is left behind (no temporary siblings).
        let n = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(n, 3);
    }

    #[test]
    fn png_is_anti_aliased() {
        // A black diagonal line rendered with supersampling has intermediate grey levels
        // between the ink (0) and the white background (255); without it, only 0 and 255.
        ensure_font();
        let fig = Figure {
            x: Axis::linear("x (m)"),
            panels: vec![Panel::new(
                Axis::linear("y (m)"),
                vec![Series::line("", vec![(0.0, 0.0), (1.0, 0.7)]).with_colour(Rgb(0, 0, 0))],
            )],
            ..Figure::default()
        };
        let buf = rasterize((300, 200), &fig, None).unwrap();
        let greys = buf
            .chunks(3)
            .filter(|p| p[0] == p[1] && p[1] == p[2] && p[0] > 30 && p[0] < 200)
            .count();
        assert!(greys > 100, "only {greys} anti-aliased pixels");
    }

    #[test]
    fn downsample_averages_blocks() {
        // A 2×2 block of (0, 255, 255, 255) → 191 (rounded mean), per channel.
        let big = [0u8, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255];
        assert_eq!(downsample(&big, (1, 1), 2), vec![191, 191, 191]);
    }
}
