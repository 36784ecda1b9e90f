//! `grainrig material master|fit|query|kv …` — DMTA data → master curve → Prony series →
//! nomogram queries and Kelvin–Voigt equivalents (thesis chapter 3, section 6.2.3.1).

use anyhow::{bail, Context};
use grainrig::material::analysis::{
    analyse_master, fit_material, MasterAnalysis, MasterOptions, ShiftChoice, TermChoice,
};
use grainrig::material::artefacts::{ArtefactRule, Reason};
use grainrig::material::dmta::{DmtaData, DmtaPoint};
use grainrig::material::fit::{best_e0, FitData, PronyFitOptions, SeriesCheck};
use grainrig::material::master::MasterCurve;
use grainrig::material::model::MaterialModel;
use grainrig::material::models::{band_error, KelvinVoigt, Viscoelastic};
use grainrig::material::prony::{read_relative_terms, PronySeries};
use grainrig::material::tts::{celsius_to_kelvin, kelvin_to_celsius, Wlf};
use grainrig::plot::{self, Chart, Series};
use grainrig::report::{num_value, Report, Stopwatch};
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Arguments of `grainrig material`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Debug, clap::Subcommand)]
enum Cmd {
    /// Build the master curve: artefacts, shifts fitted from the data, C1/C2, collapse quality.
    Master(Box<MasterArgs>),
    /// Fit a Prony series to the master curve; compare with the thesis's series.
    Fit(Box<FitArgs>),
    /// Storage modulus and loss factor at a temperature and frequency (the nomogram).
    Query(Box<QueryArgs>),
    /// Kelvin–Voigt equivalent at one frequency and its error over a band (Figure 6.2).
    Kv(Box<KvArgs>),
}

/// Options shared by every subcommand that builds a master curve.
#[derive(Debug, clap::Args, Clone)]
struct DataArgs {
    /// DMTA CSV (temperature_c, frequency_hz, storage_modulus_pa, tan_delta).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Reference temperature of the master curve / Prony series (°C).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    reference_c: f64,
    /// Shift law used for the master curve.
    #[arg(long, value_enum, default_value_t = ShiftChoice::Fitted)]
    shift: ShiftChoice,
    /// Given WLF C1 (compared, and used with --shift given-wlf).
    #[arg(long, default_value_t = 8.99, allow_negative_numbers = true)]
    c1: f64,
    /// Given WLF C2 (K).
    #[arg(long, default_value_t = 97.30)]
    c2: f64,
    /// WLF reference temperature T0 (°C), also used when fitting C1, C2.
    #[arg(long, default_value_t = -30.0, allow_negative_numbers = true)]
    t0_c: f64,
    /// Do not apply the vertical shift E·T_ref/T (eq 3-16).
    #[arg(long)]
    no_vertical_shift: bool,
    /// Weight of the log10 tan δ misfit when fitting shifts (0 = modulus only).
    #[arg(long, default_value_t = 1.0)]
    shift_tan_weight: f64,
    /// Allow non-monotone shift factors.
    #[arg(long)]
    non_monotone: bool,
    /// Keep every point (no artefact detection; --exclude-frequency-hz still applies).
    #[arg(long)]
    keep_all: bool,
    /// Artefact tolerance on log10 E' residuals (decades).
    #[arg(long, default_value_t = 0.05)]
    tol_log_storage: f64,
    /// Artefact tolerance on log10 tan δ residuals (decades).
    #[arg(long, default_value_t = 0.08)]
    tol_log_tan: f64,
    /// Fraction of isotherms flagging a frequency that condemns the whole channel.
    #[arg(long, default_value_t = 0.5)]
    channel_fraction: f64,
    /// Always exclude this measurement frequency (Hz); repeatable.
    #[arg(long)]
    exclude_frequency_hz: Vec<f64>,
    /// Never exclude this measurement frequency (Hz); repeatable.
    #[arg(long)]
    keep_frequency_hz: Vec<f64>,
}

impl DataArgs {
    fn options(&self) -> anyhow::Result<MasterOptions> {
        let rule = ArtefactRule {
            enabled: !self.keep_all,
            tol_log10_storage: self.tol_log_storage,
            tol_log10_tan_delta: self.tol_log_tan,
            channel_fraction: self.channel_fraction,
            exclude_frequencies_hz: self.exclude_frequency_hz.clone(),
            keep_frequencies_hz: self.keep_frequency_hz.clone(),
            ..ArtefactRule::default()
        };
        let mut o = MasterOptions {
            reference_temperature_c: self.reference_c,
            vertical_shift: !self.no_vertical_shift,
            given_wlf: Wlf::new(self.c1, self.c2, celsius_to_kelvin(self.t0_c))?,
            wlf_fit_t0_c: self.t0_c,
            shift: self.shift,
            rule,
            ..MasterOptions::default()
        };
        o.shift_fit.tan_delta_weight = self.shift_tan_weight;
        o.shift_fit.monotone = !self.non_monotone;
        Ok(o)
    }

    fn read(&self) -> anyhow::Result<DmtaData> {
        let Some(p) = &self.data else {
            bail!("--data DMTA.csv is required")
        };
        Ok(DmtaData::read_csv(p)?)
    }
}

#[derive(Debug, clap::Args)]
struct PlotArgs {
    /// Write figures into this directory.
    #[arg(long)]
    plot_dir: Option<PathBuf>,
    /// Figures as SVG instead of PNG.
    #[arg(long)]
    svg: bool,
}

impl PlotArgs {
    fn path(&self, name: &str) -> Option<PathBuf> {
        self.plot_dir
            .as_ref()
            .map(|d| d.join(format!("{name}.{}", if self.svg { "svg" } else { "png" })))
    }
}

#[derive(Debug, clap::Args)]
struct MasterArgs {
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    plot: PlotArgs,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct FitTermArgs {
    /// Number of Prony terms.
    #[arg(long, default_value_t = 20)]
    terms: usize,
    /// Choose the fewest terms meeting --target-log-storage and --target-tan-delta.
    #[arg(long)]
    auto: bool,
    /// RMS target in log10 E' (decades) for --auto.
    #[arg(long, default_value_t = 0.04)]
    target_log_storage: f64,
    /// RMS target in tan δ for --auto.
    #[arg(long, default_value_t = 0.07)]
    target_tan_delta: f64,
    /// Most terms tried by --auto.
    #[arg(long, default_value_t = 40)]
    max_terms: usize,
    /// Shortest and longest relaxation time (s), e.g. --tau-range-s 1e-11,1; default: the
    /// data's reduced-frequency range.
    #[arg(long, value_delimiter = ',', num_args = 2)]
    tau_range_s: Option<Vec<f64>>,
}

impl FitTermArgs {
    fn choice(&self) -> TermChoice {
        if self.auto {
            TermChoice::Auto {
                target_log10_storage: self.target_log_storage,
                target_tan_delta: self.target_tan_delta,
                max_terms: self.max_terms,
            }
        } else {
            TermChoice::Fixed(self.terms)
        }
    }
    fn options(&self) -> anyhow::Result<PronyFitOptions> {
        let mut o = PronyFitOptions::default();
        if let Some(r) = &self.tau_range_s {
            if r.len() != 2 {
                bail!("--tau-range-s needs two values: MIN,MAX");
            }
            o.tau_range_s = Some((r[0], r[1]));
        }
        Ok(o)
    }
}

#[derive(Debug, clap::Args)]
struct FitArgs {
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    terms: FitTermArgs,
    /// A Prony table (g, tau_s; no E_0) to compare, optionally `@T` for its own temperature
    /// in °C (default: the reference temperature), e.g. data/prony_table_3_1_20c.csv@20.
    /// Repeatable.
    #[arg(long)]
    compare: Vec<String>,
    /// Save the fitted model (TOML if the name ends in .toml, JSON otherwise).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    plot: PlotArgs,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ModelSource {
    /// A model saved by `material fit --out` (otherwise one is fitted from --data).
    #[arg(long)]
    model: Option<PathBuf>,
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    terms: FitTermArgs,
}

impl ModelSource {
    fn model(&self) -> anyhow::Result<(MaterialModel, String)> {
        if let Some(m) = &self.model {
            if self.data.data.is_some() {
                bail!("give either --model or --data, not both");
            }
            return Ok((
                MaterialModel::load(m)?,
                format!("model file {}", m.display()),
            ));
        }
        if self.data.data.is_none() {
            bail!("give --model MODEL.toml or --data DMTA.csv");
        }
        let d = self.data.read()?;
        let f = fit_material(
            &d,
            &self.data.options()?,
            self.terms.choice(),
            &self.terms.options()?,
        )?;
        let how = format!(
            "fitted now from {}: {} terms at {} °C, RMS log10 E' {:.4}, RMS tan δ {:.4}",
            d.source.display(),
            f.fit.terms,
            self.data.reference_c,
            f.fit.errors.rms_log10_storage,
            f.fit.errors.rms_tan_delta
        );
        Ok((f.model, how))
    }
}

#[derive(Debug, clap::Args)]
struct QueryArgs {
    #[command(flatten)]
    source: ModelSource,
    /// Temperature (°C).
    #[arg(long, allow_negative_numbers = true)]
    temperature_c: f64,
    /// Frequency (Hz).
    #[arg(long)]
    frequency_hz: f64,
    #[command(flatten)]
    plot: PlotArgs,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct KvArgs {
    #[command(flatten)]
    source: ModelSource,
    /// Temperature (°C).
    #[arg(long, allow_negative_numbers = true)]
    temperature_c: f64,
    /// Matching frequency (Hz).
    #[arg(long)]
    frequency_hz: f64,
    /// Band over which to measure the error, LO,HI in Hz (default: a decade either side).
    #[arg(long, value_delimiter = ',', num_args = 2)]
    band_hz: Option<Vec<f64>>,
    /// Number of log-spaced frequencies in the band.
    #[arg(long, default_value_t = 61)]
    points: usize,
    #[command(flatten)]
    plot: PlotArgs,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Run `grainrig material`.
pub fn run(a: Args) -> anyhow::Result<()> {
    match a.cmd {
        Cmd::Master(m) => master(*m),
        Cmd::Fit(f) => fit(*f),
        Cmd::Query(q) => query(*q),
        Cmd::Kv(k) => kv(*k),
    }
}

fn count(r: &mut Report, key: &str, label: &str, n: usize) {
    r.text(key, label, n.to_string());
    r.json(key, json!(n));
}

fn flag(r: &mut Report, key: &str, label: &str, v: bool) {
    r.text(key, label, if v { "yes" } else { "no" });
    r.json(key, json!(v));
}

fn artefact_lines(r: &mut Report, a: &MasterAnalysis) {
    let art = &a.artefacts;
    count(
        r,
        "excluded_points",
        "excluded points",
        art.excluded_count(),
    );
    r.text(
        "bad_channels_hz",
        "faulty channels",
        if art.bad_channels_hz.is_empty() {
            "none".to_string()
        } else {
            art.bad_channels_hz
                .iter()
                .map(|f| format!("{f} Hz"))
                .collect::<Vec<_>>()
                .join(", ")
        },
    );
    r.json("bad_channels_hz", json!(art.bad_channels_hz));
    for (reason, key, label) in [
        (
            Reason::WithinIsotherm,
            "excluded_within_isotherm",
            "  by within-isotherm test",
        ),
        (
            Reason::AcrossIsotherms,
            "excluded_across_isotherms",
            "  by across-isotherm test",
        ),
        (
            Reason::BadChannel,
            "excluded_bad_channel_only",
            "  only for a faulty channel",
        ),
        (
            Reason::UserExcluded,
            "excluded_by_user",
            "  by --exclude-frequency-hz",
        ),
    ] {
        let n = art.artefacts.iter().filter(|x| x.reason == reason).count();
        count(r, key, label, n);
    }
    let in_bad = |f: f64| {
        art.bad_channels_hz
            .iter()
            .any(|&c| (c - f).abs() <= 1e-3 * c)
    };
    let others: Vec<_> = art
        .artefacts
        .iter()
        .filter(|x| !in_bad(x.frequency_hz))
        .collect();
    for x in others.iter().take(15) {
        r.line(format!(
            "excluded line {}: {:.1} °C, {} Hz ({:?}; residual log10 E' {}, log10 tan δ {})",
            x.line,
            x.temperature_c,
            x.frequency_hz,
            x.reason,
            x.residual_log10_storage
                .map(|v| format!("{v:+.3}"))
                .unwrap_or("-".into()),
            x.residual_log10_tan_delta
                .map(|v| format!("{v:+.3}"))
                .unwrap_or("-".into()),
        ));
    }
    if others.len() > 15 {
        r.line(format!(
            "… and {} more points outside the faulty channels (see --json)",
            others.len() - 15
        ));
    }
    r.line(format!(
        "rule: within-isotherm and across-isotherm residuals > {} decades (log10 E') or > {} decades (log10 tan δ); a frequency flagged in ≥ {:.0} % of isotherms is excluded everywhere; override with --keep-all, --keep-frequency-hz, --exclude-frequency-hz, --tol-log-storage, --tol-log-tan, --channel-fraction",
        art.rule.tol_log10_storage,
        art.rule.tol_log10_tan_delta,
        art.rule.channel_fraction * 100.0
    ));
    r.json(
        "artefacts",
        serde_json::to_value(&art.artefacts).unwrap_or_default(),
    );
    r.json(
        "channel_counts",
        json!(art
            .channel_counts
            .iter()
            .map(|c| json!({"frequency_hz": c.0, "isotherms_flagged": c.1, "isotherms": c.2}))
            .collect::<Vec<_>>()),
    );
}

fn master_report(r: &mut Report, a: &MasterAnalysis) {
    artefact_lines(r, a);
    let g = a.options.given_wlf;
    let f = a.wlf_fit.wlf;
    r.num("fitted_c1", "fitted C1", f.c1, "")
        .note_last(format!("given {}", g.c1));
    r.num("fitted_c2_k", "fitted C2", f.c2_k, "K")
        .note_last(format!(
            "given {} K, both at T0 = {} °C",
            g.c2_k,
            kelvin_to_celsius(g.t0_k)
        ));
    r.num(
        "fitted_wlf_rms_log10_shift",
        "shifts − fitted WLF (RMS)",
        a.wlf_fit.rms_log10_shift,
        "decades",
    );
    r.num(
        "given_wlf_rms_log10_shift",
        "shifts − given WLF (RMS)",
        a.given_wlf_rms_log10_shift,
        "decades",
    );
    flag(
        r,
        "shifts_monotone",
        "fitted shifts monotone",
        a.shifts_monotone,
    );
    if !a.shift_fit.fallback_pairs.is_empty() {
        let names: Vec<String> = a
            .shift_fit
            .fallback_pairs
            .iter()
            .map(|&i| {
                format!(
                    "{:.1}/{:.1} °C",
                    kelvin_to_celsius(a.shift_fit.table.temperatures_k[i]),
                    kelvin_to_celsius(a.shift_fit.table.temperatures_k[i + 1])
                )
            })
            .collect();
        r.line(format!(
            "isotherm pairs without enough overlap, shifted by the given WLF instead: {}",
            names.join(", ")
        ));
    }
    r.json("shift_fallback_pairs", json!(a.shift_fit.fallback_pairs));
    for (key, label, c) in [
        ("fitted_shifts", "fitted shifts", &a.collapse_fitted),
        ("fitted_wlf", "fitted WLF", &a.collapse_fitted_wlf),
        ("given_wlf", "given WLF", &a.collapse_given_wlf),
    ] {
        r.num(
            &format!("overlap_misfit_{key}_log10_storage"),
            &format!("overlap misfit, {label}"),
            c.overlap.rms_log10_storage,
            "decades E'",
        )
        .note_last(format!(
            "log10 tan δ {:.4}; scatter about smooth curve {:.4} decades E', {:.4} tan δ",
            c.overlap.rms_log10_tan_delta, c.scatter_log10_storage, c.scatter_tan_delta
        ));
        r.json(
            &format!("collapse_{key}"),
            serde_json::to_value(c).unwrap_or_default(),
        );
    }
    r.json(
        "shift_factors",
        json!(a
            .shift_fit
            .table
            .temperatures_k
            .iter()
            .zip(&a.shift_fit.table.log10_shifts)
            .map(|(t, s)| {
                let rel = a
                    .shift_fit
                    .table
                    .value(a.curve.reference_temperature_k);
                json!({
                    "temperature_c": kelvin_to_celsius(*t),
                    "log10_shift_fitted": s - rel,
                    "log10_shift_given_wlf": a.options.given_wlf.log10_shift_t0(*t).ok().map(|v| v - a.options.given_wlf.log10_shift_t0(a.curve.reference_temperature_k).unwrap_or(0.0)),
                    "log10_shift_fitted_wlf": a.wlf_fit.wlf.log10_shift_t0(*t).ok().map(|v| v - a.wlf_fit.wlf.log10_shift_t0(a.curve.reference_temperature_k).unwrap_or(0.0)),
                })
            })
            .collect::<Vec<_>>()),
    );
    if let Some((lo, hi)) = a.curve.reduced_frequency_range_hz() {
        r.text(
            "reduced_frequency_range_hz",
            "reduced frequency range",
            format!("{lo:.3e} – {hi:.3e} Hz"),
        );
        r.json("reduced_frequency_min_hz", num_value(lo));
        r.json("reduced_frequency_max_hz", num_value(hi));
    }
}

/// A raw-isotherm figure of one quantity (`value`) against frequency, in four temperature
/// bands, with the points the artefact rule excluded drawn on top.
#[allow(clippy::too_many_arguments)]
fn raw_isotherm_plot(
    path: &std::path::Path,
    data: &DmtaData,
    a: &MasterAnalysis,
    symbol: &str,
    title: &str,
    y_label: &str,
    log_y: bool,
    value: fn(&DmtaPoint) -> f64,
) -> anyhow::Result<()> {
    let bands = [
        (f64::NEG_INFINITY, -30.0, "T < -30 °C"),
        (-30.0, 0.0, "-30 ≤ T < 0 °C"),
        (0.0, 30.0, "0 ≤ T < 30 °C"),
        (30.0, f64::INFINITY, "T ≥ 30 °C"),
    ];
    let mut ser = Vec::new();
    for (lo, hi, name) in bands {
        let pts: Vec<(f64, f64)> = data
            .points
            .iter()
            .filter(|q| {
                let c = kelvin_to_celsius(q.temperature_k);
                c >= lo && c < hi
            })
            .map(|q| (q.frequency_hz, value(q)))
            .collect();
        ser.push(Series::points(format!("{symbol}, {name}"), pts));
    }
    let ex: Vec<(f64, f64)> = data
        .points
        .iter()
        .zip(&a.artefacts.excluded)
        .filter(|(_, &e)| e)
        .map(|(q, _)| (q.frequency_hz, value(q)))
        .collect();
    ser.push(Series::points("excluded", ex));
    plot::xy(
        path,
        &Chart {
            title: title.into(),
            x_label: "frequency (Hz)".into(),
            y_label: y_label.into(),
            log_x: true,
            log_y,
        },
        &ser,
    )?;
    Ok(())
}

fn master_plots(p: &PlotArgs, data: &DmtaData, a: &MasterAnalysis) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    // One raw-isotherm figure per measured quantity: points by temperature band, with the
    // excluded artefacts on top.
    type Quantity = (
        &'static str,
        &'static str,
        &'static str,
        &'static str,
        bool,
        fn(&DmtaPoint) -> f64,
    );
    let quantities: [Quantity; 2] = [
        (
            "raw_isotherms",
            "E'",
            "Raw DMTA isotherms (storage modulus)",
            "E' (Pa)",
            true,
            |q| q.storage_modulus_pa,
        ),
        (
            "raw_isotherms_tan_delta",
            "tan δ",
            "Raw DMTA isotherms (loss factor)",
            "tan δ",
            false,
            |q| q.tan_delta,
        ),
    ];
    for (stem, symbol, title, y_label, log_y, value) in quantities {
        if let Some(path) = p.path(stem) {
            raw_isotherm_plot(&path, data, a, symbol, title, y_label, log_y, value)?;
            out.push(path);
        }
    }
    if let Some(path) = p.path("shift_factors") {
        let t_ref = a.curve.reference_temperature_k;
        let fitted: Vec<(f64, f64)> = a
            .curve
            .shifts
            .iter()
            .map(|(t, _)| {
                (
                    kelvin_to_celsius(*t),
                    a.shift_fit.table.value(*t) - a.shift_fit.table.value(t_ref),
                )
            })
            .collect();
        let (tmin, tmax) = data.temperature_range_k();
        let line = |w: &Wlf| -> Vec<(f64, f64)> {
            (0..=100)
                .filter_map(|k| {
                    let t = tmin + (tmax - tmin) * k as f64 / 100.0;
                    let s = w.log10_shift_t0(t).ok()? - w.log10_shift_t0(t_ref).ok()?;
                    Some((kelvin_to_celsius(t), s))
                })
                .collect()
        };
        plot::xy(
            &path,
            &Chart {
                title: format!(
                    "Shift factors, reference {:.1} °C",
                    kelvin_to_celsius(t_ref)
                ),
                x_label: "temperature (°C)".into(),
                y_label: "log10 a_T".into(),
                log_x: false,
                log_y: false,
            },
            &[
                Series::points("fitted from data", fitted),
                Series::line(
                    format!(
                        "given WLF C1={} C2={}",
                        a.options.given_wlf.c1, a.options.given_wlf.c2_k
                    ),
                    line(&a.options.given_wlf),
                ),
                Series::line(
                    format!(
                        "fitted WLF C1={:.2} C2={:.1}",
                        a.wlf_fit.wlf.c1, a.wlf_fit.wlf.c2_k
                    ),
                    line(&a.wlf_fit.wlf),
                ),
            ],
        )?;
        out.push(path);
    }
    Ok(out)
}

fn master_curve_plot(
    path: &Path,
    curve: &MasterCurve,
    fits: &[(String, PronySeries)],
) -> anyhow::Result<()> {
    let inc: Vec<_> = curve.included().collect();
    let ex: Vec<_> = curve.points.iter().filter(|p| p.excluded).collect();
    let mut ser = vec![
        Series::points(
            "E' data (MPa)",
            inc.iter()
                .map(|p| (p.reduced_frequency_hz, p.storage_modulus_pa / 1e6))
                .collect(),
        ),
        Series::points(
            "tan δ data",
            inc.iter()
                .map(|p| (p.reduced_frequency_hz, p.tan_delta))
                .collect(),
        ),
        Series::points(
            "excluded (E' MPa, tan δ)",
            ex.iter()
                .flat_map(|p| {
                    [
                        (p.reduced_frequency_hz, p.storage_modulus_pa / 1e6),
                        (p.reduced_frequency_hz, p.tan_delta),
                    ]
                })
                .collect(),
        ),
    ];
    if let Some((lo, hi)) = curve.reduced_frequency_range_hz() {
        let grid: Vec<f64> = (0..=300)
            .map(|k| 10f64.powf(lo.log10() + (hi / lo).log10() * k as f64 / 300.0))
            .collect();
        for (name, s) in fits {
            ser.push(Series::line(
                format!("{name} E' (MPa)"),
                grid.iter()
                    .map(|&f| (f, s.storage_modulus(2.0 * PI * f) / 1e6))
                    .collect(),
            ));
            ser.push(Series::line(
                format!("{name} tan δ"),
                grid.iter()
                    .map(|&f| (f, s.loss_factor(2.0 * PI * f)))
                    .collect(),
            ));
        }
    }
    plot::xy(
        path,
        &Chart {
            title: format!(
                "Master curve at {:.1} °C",
                kelvin_to_celsius(curve.reference_temperature_k)
            ),
            x_label: "reduced frequency (Hz)".into(),
            y_label: "E' (MPa), tan δ".into(),
            log_x: true,
            log_y: true,
        },
        &ser,
    )?;
    Ok(())
}

fn master(a: MasterArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let data = a.data.read()?;
    let an = analyse_master(&data, &a.data.options()?)?;
    let mut r = Report::new(format!(
        "Master curve of {} at {} °C ({} isotherms, {} points)",
        data.source.display(),
        a.data.reference_c,
        data.isotherms.len(),
        data.len()
    ));
    master_report(&mut r, &an);
    let mut plots = master_plots(&a.plot, &data, &an)?;
    if let Some(p) = a.plot.path("master_curve") {
        master_curve_plot(&p, &an.curve, &[])?;
        plots.push(p);
    }
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json);
    Ok(())
}

fn plot_lines(r: &mut Report, plots: &[PathBuf]) {
    for p in plots {
        r.line(format!("plot: {}", p.display()));
    }
    r.json(
        "plots",
        json!(plots
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()),
    );
}

fn parse_compare(s: &str, default_c: f64) -> anyhow::Result<(PathBuf, f64)> {
    match s.rsplit_once('@') {
        Some((p, t)) if t.parse::<f64>().is_ok() => Ok((PathBuf::from(p), t.parse::<f64>()?)),
        _ => Ok((PathBuf::from(s), default_c)),
    }
}

fn errors_json(e: &grainrig::material::fit::FitErrors) -> serde_json::Value {
    json!({
        "rms_log10_storage_decades": num_value(e.rms_log10_storage),
        "max_log10_storage_decades": num_value(e.max_log10_storage),
        "rms_tan_delta": num_value(e.rms_tan_delta),
        "max_tan_delta": num_value(e.max_tan_delta),
        "points": e.points,
    })
}

fn fit(a: FitArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let data = a.data.read()?;
    let opts = a.data.options()?;
    let fit_sw = Stopwatch::start();
    let mf = fit_material(&data, &opts, a.terms.choice(), &a.terms.options()?)?;
    let fit_s = fit_sw.seconds();
    let mut r = Report::new(format!(
        "Prony fit to the master curve of {} at {} °C",
        data.source.display(),
        a.data.reference_c
    ));
    let e = mf.fit.errors;
    count(&mut r, "terms", "Prony terms", mf.fit.terms);
    r.note_last(format!("{} with non-zero weight", mf.fit.active_terms));
    r.num("e0_pa", "E_0 (instantaneous)", mf.fit.series.e0(), "Pa");
    r.num(
        "e_inf_pa",
        "E_inf (equilibrium)",
        mf.fit.series.e_inf(),
        "Pa",
    );
    r.num(
        "rms_log10_storage_decades",
        "RMS error log10 E'",
        e.rms_log10_storage,
        "decades",
    )
    .note_last(format!("max {:.4}", e.max_log10_storage));
    r.num("rms_tan_delta", "RMS error tan δ", e.rms_tan_delta, "")
        .note_last(format!("max {:.4}", e.max_tan_delta));
    count(&mut r, "fitted_points", "points fitted", e.points);
    r.note_last(format!(
        "{} excluded as artefacts",
        mf.analysis.artefacts.excluded_count()
    ));
    if let Some(auto) = &mf.auto {
        flag(&mut r, "auto_targets_met", "auto N: targets met", auto.met);
        r.json(
            "auto_tried",
            json!(auto
                .tried
                .iter()
                .map(|t| json!({"terms": t.0, "rms_log10_storage_decades": t.1, "rms_tan_delta": t.2, "fit_time_s": t.3}))
                .collect::<Vec<_>>()),
        );
    }
    r.json(
        "prony",
        serde_json::to_value(&mf.fit.series).unwrap_or_default(),
    );
    r.json("fit_errors", errors_json(&e));
    r.num("fit_time_s", "fit time (analysis + Prony)", fit_s, "s");
    // Thesis series side by side.
    let mut comparisons = Vec::new();
    let mut fits_to_plot = vec![("ours".to_string(), mf.fit.series.clone())];
    for c in &a.compare {
        let (path, t_c) = parse_compare(c, a.data.reference_c)?;
        let terms = read_relative_terms(&path)?;
        // Master curve at the series' own temperature.
        let o = MasterOptions {
            reference_temperature_c: t_c,
            ..opts.clone()
        };
        let an = if (t_c - a.data.reference_c).abs() < 1e-9 {
            mf.analysis.clone()
        } else {
            analyse_master(&data, &o)?
        };
        let fd = FitData::from_master(&an.curve)?;
        let check: SeriesCheck = best_e0(&terms, &fd)?;
        let ce = check.errors;
        let ours_there = if (t_c - a.data.reference_c).abs() < 1e-9 {
            e
        } else {
            grainrig::material::fit::evaluate(&mf.model.prony_at(celsius_to_kelvin(t_c))?, &fd)
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let reproduces = ce.rms_log10_storage <= a.terms.target_log_storage
            && ce.rms_tan_delta <= a.terms.target_tan_delta;
        r.num(
            &format!("compare_{}_e0_pa", comparisons.len()),
            &format!("{name} @ {t_c} °C: best E_0"),
            check.series.e0(),
            "Pa",
        )
        .note_last(format!(
            "RMS log10 E' {:.4} (ours {:.4}), RMS tan δ {:.4} (ours {:.4}), max tan δ error {:.3}",
            ce.rms_log10_storage,
            ours_there.rms_log10_storage,
            ce.rms_tan_delta,
            ours_there.rms_tan_delta,
            ce.max_tan_delta
        ));
        if !reproduces {
            r.line(format!(
                "{name} does NOT reproduce the data at {t_c} °C within the targets (RMS log10 E' {:.4} vs {}, RMS tan δ {:.4} vs {}), whatever E_0",
                ce.rms_log10_storage,
                a.terms.target_log_storage,
                ce.rms_tan_delta,
                a.terms.target_tan_delta
            ));
        }
        comparisons.push(json!({
            "file": path.display().to_string(),
            "temperature_c": t_c,
            "best_e0_pa": check.series.e0(),
            "e_inf_pa": check.series.e_inf(),
            "errors": errors_json(&ce),
            "ours_errors_same_curve": errors_json(&ours_there),
            "reproduces_data_within_targets": reproduces,
        }));
        if (t_c - a.data.reference_c).abs() < 1e-9 {
            fits_to_plot.push((name.clone(), check.series.clone()));
        }
    }
    if !comparisons.is_empty() {
        r.json("comparisons", json!(comparisons));
    }
    let mut plots = Vec::new();
    if let Some(p) = a.plot.path("master_curve_fit") {
        master_curve_plot(&p, &mf.analysis.curve, &fits_to_plot)?;
        plots.push(p);
    }
    plots.extend(master_plots(&a.plot, &data, &mf.analysis)?);
    if let Some(out) = &a.out {
        mf.model
            .save(out)
            .with_context(|| format!("saving the model to {}", out.display()))?;
        r.text("model_file", "model saved to", out.display().to_string());
    }
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json);
    Ok(())
}

fn query(a: QueryArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let (model, how) = a.source.model()?;
    let t_k = celsius_to_kelvin(a.temperature_c);
    let q = model.query(t_k, a.frequency_hz)?;
    let mut r = Report::new(format!(
        "Material at {} °C, {} Hz",
        a.temperature_c, a.frequency_hz
    ));
    r.num(
        "storage_modulus_pa",
        "storage modulus E'",
        q.storage_modulus_pa,
        "Pa",
    );
    r.num("loss_factor", "loss factor η", q.loss_factor, "");
    r.num(
        "loss_modulus_pa",
        "loss modulus E''",
        q.loss_modulus_pa,
        "Pa",
    );
    r.num(
        "reduced_frequency_hz",
        "reduced frequency",
        q.reduced_frequency_hz,
        "Hz",
    )
    .note_last(format!("at {} °C", model.reference_temperature_c));
    r.num("log10_shift", "log10 a_T", q.log10_shift, "");
    flag(
        &mut r,
        "extrapolated",
        "outside fitted range",
        q.extrapolated,
    );
    if q.extrapolated {
        r.line("WARNING: the reduced frequency lies outside the data the model was fitted to");
    }
    if (a.temperature_c - 10.0).abs() < 1e-9 && (a.frequency_hz - 200.0).abs() < 1e-9 {
        let de = q.storage_modulus_pa / 7e6 - 1.0;
        let dl = q.loss_factor / 0.7 - 1.0;
        r.line(format!(
            "thesis nomogram (section 3.3.2) reads E ≈ 7 MPa, η ≈ 0.7 here: ours differ by {:+.0} % and {:+.0} %",
            de * 100.0,
            dl * 100.0
        ));
        r.json(
            "thesis_reading",
            json!({"storage_modulus_pa": 7e6, "loss_factor": 0.7,
                   "relative_difference_storage": de, "relative_difference_loss_factor": dl}),
        );
    }
    // Error estimate: the model's RMS fit error against the master curve it came from.
    match (model.fit_rms_log10_storage, model.fit_rms_tan_delta) {
        (Some(es), Some(et)) => {
            r.num(
                "storage_modulus_uncertainty_pa",
                "± (RMS fit error)",
                q.storage_modulus_pa * (10f64.powf(es) - 1.0),
                "Pa",
            );
            r.num("loss_factor_uncertainty", "± η (RMS fit error)", et, "");
        }
        _ => {
            r.line("no fit error recorded in the model: no uncertainty estimate");
        }
    }
    r.line(format!("model: {how}"));
    r.json("model", json!(how));
    let mut plots = Vec::new();
    if let Some(p) = a.plot.path("nomogram") {
        nomogram_plot(&p, &model, a.temperature_c, a.frequency_hz)?;
        plots.push(p);
    }
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json);
    Ok(())
}

/// The international plot on one log axis: E' (MPa) and η against reduced frequency, and
/// for a set of temperatures the line "measurement frequency (Hz) ↔ reduced frequency"
/// (eq 3-18), with the query point marked.
fn nomogram_plot(path: &Path, m: &MaterialModel, t_c: f64, f_hz: f64) -> anyhow::Result<()> {
    let t_ref = m.reference_temperature_k();
    let (lo, hi) = m.valid_reduced_frequency_hz.unwrap_or((1e-2, 1e10));
    let grid: Vec<f64> = (0..=300)
        .map(|k| 10f64.powf(lo.log10() + (hi / lo).log10() * k as f64 / 300.0))
        .collect();
    let mut ser = vec![
        Series::line(
            "E' (MPa)",
            grid.iter()
                .map(|&f| (f, m.prony.storage_modulus(2.0 * PI * f) / 1e6))
                .collect(),
        ),
        Series::line(
            "η",
            grid.iter()
                .map(|&f| (f, m.prony.loss_factor(2.0 * PI * f)))
                .collect(),
        ),
    ];
    let mut iso = Vec::new();
    for tc in (-60..=70).step_by(10) {
        let Ok(s) = m.shift.log10_shift(celsius_to_kelvin(tc as f64), t_ref) else {
            continue;
        };
        // Frequencies 1 Hz – 10 kHz at this temperature.
        for k in 0..=40 {
            let f = 10f64.powf(k as f64 / 10.0);
            let fr = f * 10f64.powf(s);
            if fr >= lo && fr <= hi {
                iso.push((fr, f));
            }
        }
    }
    ser.push(Series::points(
        "isotherms: frequency (Hz), every 10 °C",
        iso,
    ));
    if let Ok(q) = m.query(celsius_to_kelvin(t_c), f_hz) {
        ser.push(Series::points(
            format!("query {t_c} °C, {f_hz} Hz"),
            vec![
                (q.reduced_frequency_hz, f_hz),
                (q.reduced_frequency_hz, q.storage_modulus_pa / 1e6),
                (q.reduced_frequency_hz, q.loss_factor),
            ],
        ));
    }
    plot::xy(
        path,
        &Chart {
            title: format!("Nomogram (reference {} °C)", m.reference_temperature_c),
            x_label: "reduced frequency (Hz)".into(),
            y_label: "E' (MPa), η, frequency (Hz)".into(),
            log_x: true,
            log_y: true,
        },
        &ser,
    )?;
    Ok(())
}

fn kv(a: KvArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let (model, how) = a.source.model()?;
    let t_k = celsius_to_kelvin(a.temperature_c);
    let at = model.at_temperature(t_k)?;
    let w0 = 2.0 * PI * a.frequency_hz;
    let kvm = KelvinVoigt::equivalent_at(&at, w0)?;
    let (lo, hi) = match &a.band_hz {
        Some(b) if b.len() == 2 => (b[0], b[1]),
        Some(_) => bail!("--band-hz needs LO,HI"),
        None => (a.frequency_hz / 10.0, a.frequency_hz * 10.0),
    };
    if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
        bail!("--band-hz: need 0 < LO < HI, got {lo},{hi}");
    }
    if a.points < 2 {
        bail!("--points must be ≥ 2");
    }
    let omegas: Vec<f64> = (0..a.points)
        .map(|k| {
            2.0 * PI * 10f64.powf(lo.log10() + (hi / lo).log10() * k as f64 / (a.points - 1) as f64)
        })
        .collect();
    let be = band_error(&at, &kvm, &omegas)?;
    let mut r = Report::new(format!(
        "Kelvin–Voigt equivalent at {} °C, {} Hz (eq 6-18, 6-24)",
        a.temperature_c, a.frequency_hz
    ));
    r.num(
        "storage_modulus_pa",
        "spring modulus k = E'",
        kvm.stiffness,
        "Pa",
    );
    r.num("damping_pa_s", "dashpot c = E''/ω", kvm.damping, "Pa·s");
    r.num("loss_factor", "η at match", at.loss_factor(w0), "");
    r.text(
        "band_hz",
        "band",
        format!("{lo} – {hi} Hz ({} points)", a.points),
    );
    r.num(
        "band_rms_log10_storage_decades",
        "RMS error log10 E' over band",
        be.rms_log10_storage,
        "decades",
    )
    .note_last(format!("max {:.4}", be.max_log10_storage));
    r.num(
        "band_rms_loss_factor",
        "RMS error η over band",
        be.rms_loss_factor,
        "",
    )
    .note_last(format!("max {:.4}", be.max_loss_factor));
    r.num(
        "band_rms_rel_loss_modulus",
        "RMS rel. error E'' over band",
        be.rms_rel_loss_modulus,
        "",
    );
    // Per-frequency table at the band ends and the match point.
    r.json(
        "band",
        json!(be
            .omegas
            .iter()
            .enumerate()
            .map(|(i, w)| json!({
                "frequency_hz": w / (2.0 * PI),
                "material_storage_modulus_pa": be.material_storage[i],
                "material_loss_factor": be.material_loss_factor[i],
                "kv_storage_modulus_pa": kvm.stiffness,
                "kv_loss_factor": be.kv_loss_factor[i],
            }))
            .collect::<Vec<_>>()),
    );
    r.line(format!(
        "at {lo} Hz: material η {:.3} vs KV {:.3}; at {hi} Hz: material η {:.3} vs KV {:.3}",
        be.material_loss_factor[0],
        be.kv_loss_factor[0],
        be.material_loss_factor[be.omegas.len() - 1],
        be.kv_loss_factor[be.omegas.len() - 1]
    ));
    r.line(format!("model: {how}"));
    r.json("model", json!(how));
    let mut plots = Vec::new();
    if let Some(p) = a.plot.path("kv_vs_prony") {
        let f: Vec<f64> = be.omegas.iter().map(|w| w / (2.0 * PI)).collect();
        let n = f.len();
        plot::xy(
            &p,
            &Chart {
                title: format!(
                    "Kelvin–Voigt (matched at {} Hz) vs Prony, {} °C",
                    a.frequency_hz, a.temperature_c
                ),
                x_label: "frequency (Hz)".into(),
                y_label: "E' (MPa), η".into(),
                log_x: true,
                log_y: true,
            },
            &[
                Series::line(
                    "Prony E' (MPa)",
                    (0..n)
                        .map(|i| (f[i], be.material_storage[i] / 1e6))
                        .collect(),
                ),
                Series::line(
                    "KV E' (MPa)",
                    (0..n).map(|i| (f[i], kvm.stiffness / 1e6)).collect(),
                ),
                Series::line(
                    "Prony η",
                    (0..n).map(|i| (f[i], be.material_loss_factor[i])).collect(),
                ),
                Series::line(
                    "KV η = cω/k",
                    (0..n).map(|i| (f[i], be.kv_loss_factor[i])).collect(),
                ),
            ],
        )?;
        plots.push(p);
    }
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json);
    Ok(())
}
