//! `grainrig material master|fit|query|kv …` — DMTA data → master curve → Prony series →
//! nomogram queries and Kelvin–Voigt equivalents (thesis chapter 3, section 6.2.3.1).

use anyhow::{bail, Context};
use grainrig::material::analysis::{
    analyse_master, fit_material, MasterAnalysis, MasterOptions, ShiftChoice, TermChoice,
};
use grainrig::material::artefacts::{ArtefactRule, Reason};
use grainrig::material::dmta::DmtaData;
use grainrig::material::figures::{self, stem_number, FigureFiles};
use grainrig::material::fit::{best_e0, FitData, PronyFitOptions, SeriesCheck};
use grainrig::material::import::{read_prony_table, ImportReport};
use grainrig::material::model::MaterialModel;
use grainrig::material::models::{band_error, KelvinVoigt, Viscoelastic};
use grainrig::material::prony::PronySeries;
use grainrig::material::tts::{celsius_to_kelvin, kelvin_to_celsius, ShiftLaw, Wlf};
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
    /// DMTA file: this crate's columns (temperature_c, frequency_hz, storage_modulus_pa,
    /// tan_delta) or an instrument's export (TA, Netzsch, Mettler, pyvisco: e.g.
    /// "Temperature (°C)", "Storage Modulus (MPa)", "Tan(delta)", units in the header or in a
    /// units row; comma, semicolon or tab; BOM). The report says what was detected.
    #[arg(long)]
    data: Option<PathBuf>,
    /// Reference temperature of the master curve / Prony series (°C) [default: 20].
    #[arg(long, allow_negative_numbers = true)]
    reference_c: Option<f64>,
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
    fn reference_c(&self) -> f64 {
        self.reference_c.unwrap_or(20.0)
    }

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
            reference_temperature_c: self.reference_c(),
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

    fn read(&self) -> anyhow::Result<(DmtaData, ImportReport)> {
        let Some(p) = &self.data else {
            bail!("--data DMTA.csv is required")
        };
        Ok(DmtaData::read_with_report(p)?)
    }
}

/// The file stem of a path (`fixtures/material/blue.csv` → `blue`).
fn file_stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "material".into())
}

/// The import lines of a report and its `import` JSON block (under `key`).
fn import_lines(r: &mut Report, key: &str, rep: &ImportReport) {
    for l in rep.lines() {
        r.line(l);
    }
    r.json(key, serde_json::to_value(rep).unwrap_or_default());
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
    /// Figure files `<plot-dir>/<stem>-<figure>.<png|svg>`, if figures were asked for.
    fn files(&self, stem: String) -> Option<FigureFiles> {
        self.plot_dir.as_ref().map(|d| FigureFiles {
            dir: d.clone(),
            stem,
            svg: self.svg,
        })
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
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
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
    /// A Prony table to compare: the thesis's layout (n, g, tau_s; no E_0) or pyvisco's
    /// (i, tau_i, alpha_i, E_0, E_i with a units row), optionally `@T` for its own temperature
    /// in °C (default: the reference temperature), e.g. prony_table_3_1_20c.csv@20.
    /// Repeatable. Each is checked with its best E_0, and with its own E_0 if it has one.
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
    /// A model saved by `material fit --out` (.toml/.json), or a Prony table with its E_0
    /// (pyvisco's CSV: i, tau_i, alpha_i, E_0, E_i) valid at --reference-c, shifted by the
    /// WLF law of --c1/--c2/--t0-c (otherwise a model is fitted from --data).
    #[arg(long)]
    model: Option<PathBuf>,
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    terms: FitTermArgs,
}

/// Where a model came from.
struct ModelOrigin {
    /// In words, for the report.
    how: String,
    /// Stem for figure names.
    stem: String,
    /// What was detected when a file was imported.
    import: Option<ImportReport>,
}

impl ModelSource {
    fn model(&self) -> anyhow::Result<(MaterialModel, ModelOrigin)> {
        if let Some(m) = &self.model {
            if self.data.data.is_some() {
                bail!("give either --model or --data, not both");
            }
            let ext = m
                .extension()
                .map(|e| e.to_string_lossy().to_lowercase())
                .unwrap_or_default();
            if ext == "toml" || ext == "json" {
                return Ok((
                    MaterialModel::load(m)?,
                    ModelOrigin {
                        how: format!("model file {}", m.display()),
                        stem: file_stem(m),
                        import: None,
                    },
                ));
            }
            let Some(t_ref) = self.data.reference_c else {
                bail!(
                    "{}: a Prony table carries no reference temperature; give --reference-c (°C) for it",
                    m.display()
                );
            };
            let d = &self.data;
            let wlf = Wlf::new(d.c1, d.c2, celsius_to_kelvin(d.t0_c))?;
            let model = MaterialModel::from_prony_table(
                m,
                t_ref,
                ShiftLaw::Wlf(wlf),
                !d.no_vertical_shift,
            )?;
            let table = read_prony_table(m)?;
            let how = format!(
                "Prony table {} ({} terms, E_0 {:.4e} Pa) at {t_ref} °C; shift law WLF C1 = {}, C2 = {} K, T0 = {} °C (from --c1/--c2/--t0-c: the table carries none); vertical shift {}",
                m.display(),
                model.prony.len(),
                model.prony.e0(),
                d.c1,
                d.c2,
                d.t0_c,
                if d.no_vertical_shift { "off" } else { "on (eq 3-16)" }
            );
            return Ok((
                model,
                ModelOrigin {
                    how,
                    stem: file_stem(m),
                    import: Some(table.report),
                },
            ));
        }
        if self.data.data.is_none() {
            bail!("give --model MODEL.toml or --data DMTA.csv");
        }
        let (d, rep) = self.data.read()?;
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
            self.data.reference_c(),
            f.fit.errors.rms_log10_storage,
            f.fit.errors.rms_tan_delta
        );
        Ok((
            f.model,
            ModelOrigin {
                how,
                stem: file_stem(&d.source),
                import: Some(rep),
            },
        ))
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
    #[arg(long, value_delimiter = ',')]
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

fn master(a: MasterArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let (data, import) = a.data.read()?;
    let an = analyse_master(&data, &a.data.options()?)?;
    let mut r = Report::new(format!(
        "Master curve of {} at {} °C ({} isotherms, {} points)",
        data.source.display(),
        a.data.reference_c(),
        data.isotherms.len(),
        data.len()
    ));
    import_lines(&mut r, "import", &import);
    master_report(&mut r, &an);
    let stem = format!(
        "{}-master-{}c",
        file_stem(&data.source),
        stem_number(a.data.reference_c())
    );
    let plots = match a.plot.files(stem) {
        Some(files) => figures::master_figures(&files, &data, &an, &[])?,
        None => vec![],
    };
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json)
        .context("writing the report to standard output")?;
    Ok(())
}

fn plot_lines(r: &mut Report, plots: &[PathBuf]) {
    for p in plots {
        r.line(format!("plot: {}", p.display()));
    }
    r.json(
        "files_written",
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
    let (data, import) = a.data.read()?;
    let opts = a.data.options()?;
    let fit_sw = Stopwatch::start();
    let mf = fit_material(&data, &opts, a.terms.choice(), &a.terms.options()?)?;
    let fit_s = fit_sw.seconds();
    let t_ref = a.data.reference_c();
    let mut r = Report::new(format!(
        "Prony fit to the master curve of {} at {t_ref} °C",
        data.source.display(),
    ));
    import_lines(&mut r, "import", &import);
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
    // Other series side by side (the thesis's tables, pyvisco's output).
    let mut comparisons = Vec::new();
    let mut fits_to_plot = vec![("ours".to_string(), mf.fit.series.clone())];
    for c in &a.compare {
        let (path, t_c) = parse_compare(c, t_ref)?;
        let table = read_prony_table(&path)?;
        let key = format!("compare_{}", comparisons.len());
        import_lines(&mut r, &format!("{key}_import"), &table.report);
        // Master curve at the series' own temperature.
        let o = MasterOptions {
            reference_temperature_c: t_c,
            ..opts.clone()
        };
        let same_t = (t_c - t_ref).abs() < 1e-9;
        let an = if same_t {
            mf.analysis.clone()
        } else {
            analyse_master(&data, &o)?
        };
        let fd = FitData::from_master(&an.curve)?;
        let check: SeriesCheck = best_e0(&table.terms, &fd)?;
        let ce = check.errors;
        let ours_there = if same_t {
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
            &format!("{key}_best_e0_pa"),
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
        // A file with its own E_0 (pyvisco) is also checked as it stands.
        let own = match table.e0_pa {
            Some(e0) => {
                let s = PronySeries::new(e0, table.terms.clone())?;
                let oe = grainrig::material::fit::evaluate(&s, &fd);
                r.num(
                    &format!("{key}_own_e0_pa"),
                    &format!("{name} @ {t_c} °C: its own E_0"),
                    e0,
                    "Pa",
                )
                .note_last(format!(
                    "RMS log10 E' {:.4}, RMS tan δ {:.4}, mean log10 E' offset {:+.4} decades",
                    oe.rms_log10_storage, oe.rms_tan_delta, oe.mean_log10_storage
                ));
                Some((s, oe))
            }
            None => None,
        };
        if !reproduces {
            r.line(format!(
                "{name} does NOT reproduce the data at {t_c} °C within the targets (RMS log10 E' {:.4} vs {}, RMS tan δ {:.4} vs {}), whatever E_0",
                ce.rms_log10_storage,
                a.terms.target_log_storage,
                ce.rms_tan_delta,
                a.terms.target_tan_delta
            ));
        }
        let mut cj = json!({
            "file": path.display().to_string(),
            "temperature_c": t_c,
            "best_e0_pa": check.series.e0(),
            "e_inf_pa": check.series.e_inf(),
            "errors": errors_json(&ce),
            "ours_errors_same_curve": errors_json(&ours_there),
            "reproduces_data_within_targets": reproduces,
        });
        if let Some((s, oe)) = &own {
            cj["own_e0_pa"] = json!(s.e0());
            cj["own_e0_errors"] = errors_json(oe);
        }
        comparisons.push(cj);
        if same_t {
            match own {
                Some((s, _)) => fits_to_plot.push((format!("{name}, its own E_0"), s)),
                None => fits_to_plot.push((format!("{name}, best E_0"), check.series.clone())),
            }
        }
    }
    if !comparisons.is_empty() {
        r.json("comparisons", json!(comparisons));
    }
    let stem = format!("{}-fit-{}c", file_stem(&data.source), stem_number(t_ref));
    let plots = match a.plot.files(stem) {
        Some(files) => figures::master_figures(&files, &data, &mf.analysis, &fits_to_plot)?,
        None => vec![],
    };
    if let Some(out) = &a.out {
        mf.model
            .save(out)
            .with_context(|| format!("saving the model to {}", out.display()))?;
        r.text("model_file", "model saved to", out.display().to_string());
    }
    plot_lines(&mut r, &plots);
    // Every file written, the saved model first (the table names it above).
    let written: Vec<String> = a
        .out
        .iter()
        .chain(&plots)
        .map(|p| p.display().to_string())
        .collect();
    r.json("files_written", json!(written));
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json)
        .context("writing the report to standard output")?;
    Ok(())
}

fn query(a: QueryArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let (model, origin) = a.source.model()?;
    let t_k = celsius_to_kelvin(a.temperature_c);
    let q = model.query(t_k, a.frequency_hz)?;
    let mut r = Report::new(format!(
        "Material at {} °C, {} Hz",
        a.temperature_c, a.frequency_hz
    ));
    if let Some(imp) = &origin.import {
        import_lines(&mut r, "import", imp);
    }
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
                "storage_modulus_pa_uncertainty",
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
    r.line(format!("model: {}", origin.how));
    r.json("model", json!(origin.how));
    let mut plots = Vec::new();
    let stem = format!(
        "{}-query-{}c-{}hz",
        origin.stem,
        stem_number(a.temperature_c),
        stem_number(a.frequency_hz)
    );
    if let Some(files) = a.plot.files(stem) {
        let p = files.path("nomogram");
        figures::nomogram(&p, &model, Some((a.temperature_c, a.frequency_hz)))?;
        plots.push(p);
    }
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json)
        .context("writing the report to standard output")?;
    Ok(())
}

fn kv(a: KvArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let (model, origin) = a.source.model()?;
    let t_k = celsius_to_kelvin(a.temperature_c);
    let at = model.at_temperature(t_k)?;
    let w0 = 2.0 * PI * a.frequency_hz;
    let kvm = KelvinVoigt::equivalent_at(&at, w0)?;
    let (lo, hi) = match &a.band_hz {
        Some(b) if b.len() == 2 => (b[0], b[1]),
        Some(b) => bail!("--band-hz needs two values LO,HI, got {}", b.len()),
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
    if let Some(imp) = &origin.import {
        import_lines(&mut r, "import", imp);
    }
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
    r.line(format!("model: {}", origin.how));
    r.json("model", json!(origin.how));
    let mut plots = Vec::new();
    let stem = format!(
        "{}-kv-{}c-{}hz",
        origin.stem,
        stem_number(a.temperature_c),
        stem_number(a.frequency_hz)
    );
    if let Some(files) = a.plot.files(stem) {
        let p = files.path("band");
        figures::kv_band(
            &p,
            &kvm,
            &be,
            a.frequency_hz,
            &format!("Prony, {} °C", stem_number(a.temperature_c)),
        )?;
        plots.push(p);
    }
    plot_lines(&mut r, &plots);
    r.num("run_time_s", "run time", sw.seconds(), "s");
    r.emit(a.json)
        .context("writing the report to standard output")?;
    Ok(())
}
