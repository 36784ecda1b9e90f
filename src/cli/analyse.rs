//! `grainrig analyse power|loop|energy TRACE …` — the bench analysers of `signal` on a CSV
//! or WAV trace (thesis sections 3.5, 5.5.1, 6.3, 7.2).

use anyhow::Context;
use grainrig::plot::{self, Chart, Series};
use grainrig::report::{Report, Stopwatch};
use grainrig::signal::energy::{self, EnergyOptions};
use grainrig::signal::hysteresis::{self, LoopOptions};
use grainrig::signal::power::{self, Calibration, PowerOptions};
use grainrig::signal::spectrum::Window;
use grainrig::signal::trace::{self, ReadOptions};
use grainrig::signal::Trace;
use std::path::{Path, PathBuf};

/// Arguments of `grainrig analyse`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Debug, clap::Subcommand)]
enum What {
    /// Dissipated power by FFT power flow (eq 3-25), C_eq (eq 3-35), X, Γ, per tone.
    Power(Box<PowerArgs>),
    /// Hysteresis loops: stiffness, loss factor, energy per cycle (eq 5-18, 3-31, 5-9).
    Loop(Box<LoopArgs>),
    /// Power as the slope of cumulative dissipated energy after the transient.
    Energy(Box<EnergyArgs>),
}

/// Options shared by every analyser: the trace and how to read it, and the output.
#[derive(Debug, clap::Args)]
struct Common {
    /// Trace file: CSV with a header row (time_s, force_n, accel_m_s2, disp_m, …) or WAV.
    trace: PathBuf,
    /// Print one JSON object (keys carry units) instead of the table.
    #[arg(long)]
    json: bool,
    /// Write a figure (PNG, or SVG if the name ends in .svg).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Rename columns of a foreign file: old=new,old2=new2 (e.g. "Time=time_s,Fz=force_n").
    #[arg(long)]
    map: Option<String>,
    /// Multiply columns (names after --map) by factors: name=factor,… (WAV integer
    /// channels: the value at full scale).
    #[arg(long)]
    scale: Option<String>,
    /// WAV channel names in file order, comma separated (default ch1,ch2,…).
    #[arg(long)]
    channels: Option<String>,
    /// Sample rate for a CSV file without a time column, Hz.
    #[arg(long)]
    sample_rate_hz: Option<f64>,
    /// Allowed relative deviation of a time step from the first step (times printed with
    /// few digits jitter; raise this rather than resampling).
    #[arg(long, default_value_t = 0.01)]
    time_tolerance: f64,
}

impl Common {
    fn read_options(&self, keep: Option<Vec<String>>) -> anyhow::Result<ReadOptions> {
        Ok(ReadOptions {
            map: match &self.map {
                Some(m) => ReadOptions::parse_map(m)?,
                None => Vec::new(),
            },
            scale: match &self.scale {
                Some(s) => ReadOptions::parse_scale(s)?,
                None => Vec::new(),
            },
            channel_names: self
                .channels
                .as_ref()
                .map(|c| c.split(',').map(|s| s.trim().to_string()).collect()),
            sample_rate_hz: self.sample_rate_hz,
            time_step_tolerance: self.time_tolerance,
            keep,
            ..Default::default()
        })
    }
}

#[derive(Debug, clap::Args)]
struct PowerArgs {
    #[command(flatten)]
    common: Common,
    /// Empty-container calibration trace (same columns); its phase error is removed.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Excitation frequencies, Hz, comma separated (default: detect the tones).
    #[arg(long, value_delimiter = ',')]
    frequency_hz: Vec<f64>,
    /// Window: hann or rect.
    #[arg(long, default_value = "hann")]
    window: Window,
    /// Also report the Welch cross-spectrum estimate.
    #[arg(long)]
    welch: bool,
    /// Segments for the uncertainty.
    #[arg(long, default_value_t = 8)]
    segments: usize,
    /// Skip this much time at the start (a transient), s.
    #[arg(long, default_value_t = 0.0)]
    skip_s: f64,
}

#[derive(Debug, clap::Args)]
struct LoopArgs {
    #[command(flatten)]
    common: Common,
    /// Bias-spring stiffness k_bs in eq 5-18, N/m (thesis rig: 19770).
    #[arg(long, default_value_t = 0.0)]
    bias_stiffness_n_per_m: f64,
    /// Moving mass m_p in eq 5-18, kg (thesis rig: 0.070); needs accel_m_s2.
    #[arg(long, default_value_t = 0.0)]
    moving_mass_kg: f64,
    /// Particles loaded in parallel (thesis: 3).
    #[arg(long, default_value_t = 1)]
    particles: usize,
    /// Loss-factor offset subtracted from every η (thesis: 0.034).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    loss_offset: f64,
    /// Excitation frequency, Hz (default: detected from disp_m).
    #[arg(long)]
    frequency_hz: Option<f64>,
    /// Cycles to discard at the start.
    #[arg(long, default_value_t = 0)]
    skip_cycles: usize,
}

#[derive(Debug, clap::Args)]
struct EnergyArgs {
    #[command(flatten)]
    common: Common,
    /// Excitation frequency, Hz: blocks of whole periods (recommended).
    #[arg(long)]
    frequency_hz: Option<f64>,
    /// Number of blocks for transient detection and the uncertainty.
    #[arg(long, default_value_t = 20)]
    blocks: usize,
    /// Relative tolerance on block slopes for steady state.
    #[arg(long, default_value_t = 0.05)]
    tolerance: f64,
    /// Force the end of the transient, s (default: detect it).
    #[arg(long)]
    transient_end_s: Option<f64>,
}

/// Run `grainrig analyse`.
pub fn run(a: Args) -> anyhow::Result<()> {
    match a.what {
        What::Power(p) => run_power(*p),
        What::Loop(l) => run_loop(*l),
        What::Energy(e) => run_energy(*e),
    }
}

fn read_trace(c: &Common) -> anyhow::Result<Trace> {
    let o = c.read_options(None)?;
    trace::read(&c.trace, &o).with_context(|| format!("reading {}", c.trace.display()))
}

fn stride(n: usize, max: usize) -> usize {
    n.div_ceil(max.max(1)).max(1)
}

fn run_power(a: PowerArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let t = read_trace(&a.common)?;
    let mut o = PowerOptions {
        frequencies_hz: a.frequency_hz.clone(),
        window: a.window,
        welch: a.welch,
        segments: a.segments,
        skip_start_s: a.skip_s,
        ..Default::default()
    };
    if let Some(cp) = &a.calibration {
        let ct = trace::read(cp, &a.common.read_options(None)?)
            .with_context(|| format!("reading calibration {}", cp.display()))?;
        let f = ct.require("force_n", cp)?;
        let (name, kind) = power::motion_column(&ct).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: field 'accel_m_s2': missing motion column (accel_m_s2, vel_m_s or disp_m)",
                cp.display()
            )
        })?;
        let co = PowerOptions {
            motion: kind,
            ..o.clone()
        };
        let cal = Calibration::from_signals(ct.sample_rate_hz(), f, ct.require(name, cp)?, &co)
            .with_context(|| format!("calibration {}", cp.display()))?;
        o.calibration = Some(cal);
    }
    let r = power::analyse_trace(&t, &a.common.trace, &o)
        .with_context(|| format!("analysing {}", a.common.trace.display()))?;
    let mut rep = Report::new(format!("power flow: {}", a.common.trace.display()));
    rep.num_pm(
        "power_w",
        "dissipated power P",
        r.power_w,
        r.power_uncertainty_w,
        "W",
    )
    .num_pm(
        "ceq_n_s_per_m",
        "equivalent damping C_eq",
        r.ceq_n_s_per_m,
        r.ceq_uncertainty_n_s_per_m,
        "N s/m",
    )
    .num("frequency_hz", "dominant frequency", r.frequency_hz, "Hz")
    .num(
        "displacement_amplitude_m",
        "displacement amplitude X",
        r.displacement_amplitude_m,
        "m",
    )
    .num("gamma", "Γ = Xω²/g", r.gamma, "")
    .num(
        "base_frequency_hz",
        "trimmed to whole periods of",
        r.base_frequency_hz,
        "Hz",
    )
    .num(
        "samples_used",
        "samples analysed",
        r.samples_used as f64,
        "",
    )
    .num(
        "segments",
        "segments for the uncertainty",
        r.segments as f64,
        "",
    );
    for tn in &r.tones {
        rep.line(format!(
            "tone {:.4} Hz: P = {} ± {} W, |F| = {} N, |V| = {} m/s, α−β = {:.3}°, C_eq = {} N s/m",
            tn.frequency_hz,
            grainrig::report::fmt_num(tn.power_w),
            grainrig::report::fmt_num(tn.power_uncertainty_w),
            grainrig::report::fmt_num(tn.force_amplitude_n),
            grainrig::report::fmt_num(tn.velocity_amplitude_m_s),
            tn.phase_force_minus_velocity_rad.to_degrees(),
            grainrig::report::fmt_num(tn.ceq_n_s_per_m),
        ));
    }
    rep.json("tones", serde_json::to_value(&r.tones)?);
    if let Some(c) = &o.calibration {
        rep.json("calibration", serde_json::to_value(c)?);
    }
    if let Some(w) = &r.welch {
        rep.num("welch_power_w", "Welch cross-spectrum P", w.power_w, "W")
            .num(
                "welch_power_all_bins_w",
                "Welch P, all bins",
                w.power_all_bins_w,
                "W",
            );
        rep.json("welch", serde_json::to_value(w)?);
    }
    for n in &r.notes {
        rep.line(format!("note: {n}"));
    }
    if let Some(p) = &a.common.plot {
        let (name, kind) =
            power::motion_column(&t).unwrap_or(("accel_m_s2", power::Motion::Acceleration));
        let force = t.require("force_n", &a.common.trace)?;
        let motion = t.require(name, &a.common.trace)?;
        let (fr, fa, va, ph) = power::spectra(t.sample_rate_hz(), force, motion, kind);
        let fmax = r.tones.iter().map(|t| t.frequency_hz).fold(0.0, f64::max) * 3.0;
        let keep: Vec<usize> = (1..fr.len())
            .filter(|&i| fr[i] <= fmax.max(fr[1]))
            .collect();
        let s = stride(keep.len(), 4000);
        let pick = |v: &[f64]| -> Vec<(f64, f64)> {
            keep.iter().step_by(s).map(|&i| (fr[i], v[i])).collect()
        };
        plot::xy(
            p,
            &Chart {
                title: "amplitude spectra (Hann)".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "|F| (N), |V| (m/s)".into(),
                log_y: true,
                ..Default::default()
            },
            &[
                Series::line("force |F|", pick(&fa)),
                Series::line("velocity |V|", pick(&va)),
            ],
        )?;
        let pp = sibling(p, "phase");
        let fmaxa = fa.iter().cloned().fold(0.0, f64::max);
        let phase_pts: Vec<(f64, f64)> = keep
            .iter()
            .filter(|&&i| fa[i] > 1e-3 * fmaxa)
            .map(|&i| (fr[i], ph[i].to_degrees()))
            .collect();
        let tone_pts: Vec<(f64, f64)> = r
            .tones
            .iter()
            .map(|t| {
                (
                    t.frequency_hz,
                    t.phase_force_minus_velocity_rad.to_degrees(),
                )
            })
            .collect();
        plot::xy(
            &pp,
            &Chart {
                title: "phase of force minus velocity".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "α − β (degrees)".into(),
                ..Default::default()
            },
            &[
                Series::points("bins with |F| > 1e-3 max", phase_pts),
                Series::points("tones", tone_pts),
            ],
        )?;
        rep.text("plot", "amplitude spectra", p.display().to_string())
            .text("plot_phase", "phase spectrum", pp.display().to_string());
    }
    rep.num("run_time_s", "run time", sw.seconds(), "s");
    rep.emit(a.common.json);
    Ok(())
}

/// `dir/name.png` → `dir/name_<tag>.png`.
fn sibling(p: &Path, tag: &str) -> PathBuf {
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = p
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "png".into());
    p.with_file_name(format!("{stem}_{tag}.{ext}"))
}

fn run_loop(a: LoopArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let t = read_trace(&a.common)?;
    let o = LoopOptions {
        bias_stiffness_n_per_m: a.bias_stiffness_n_per_m,
        moving_mass_kg: a.moving_mass_kg,
        particles: a.particles,
        loss_offset: a.loss_offset,
        frequency_hz: a.frequency_hz,
        skip_cycles: a.skip_cycles,
    };
    let r = hysteresis::analyse_trace(&t, &a.common.trace, &o)
        .with_context(|| format!("analysing {}", a.common.trace.display()))?;
    let mut rep = Report::new(format!("hysteresis loops: {}", a.common.trace.display()));
    let k = r.stiffness_n_per_m;
    let e = r.loss_factor;
    rep.num_pm(
        "stiffness_n_per_m",
        "dynamic stiffness k (mean)",
        k.mean,
        k.uncertainty,
        "N/m",
    )
    .num("stiffness_min_n_per_m", "k min over cycles", k.min, "N/m")
    .num("stiffness_max_n_per_m", "k max over cycles", k.max, "N/m")
    .num_pm(
        "loss_factor",
        "loss factor η (mean)",
        e.mean,
        e.uncertainty,
        "",
    )
    .num("loss_factor_min", "η min over cycles", e.min, "")
    .num("loss_factor_max", "η max over cycles", e.max, "")
    .num("loss_factor_raw", "η before offset", r.loss_factor_raw, "")
    .num("loss_offset", "offset subtracted", r.loss_offset, "")
    .num_pm(
        "energy_per_cycle_j",
        "energy per cycle W",
        r.energy_per_cycle_j.mean,
        r.energy_per_cycle_j.uncertainty,
        "J",
    )
    .num("power_w", "dissipated power W·f", r.power_w, "W")
    .num("frequency_hz", "frequency", r.frequency_hz, "Hz")
    .num("cycles", "cycles analysed", r.cycles as f64, "")
    .num(
        "displacement_amplitude_m",
        "displacement amplitude X",
        r.displacement_amplitude_m,
        "m",
    )
    .num(
        "force_amplitude_n",
        "force amplitude (eq 5-18)",
        r.force_amplitude_n,
        "N",
    )
    .num("particles", "particles in parallel", r.particles as f64, "")
    .num(
        "stiffness_per_particle_n_per_m",
        "stiffness per particle k/n",
        r.stiffness_per_particle_n_per_m,
        "N/m",
    )
    .num(
        "average_stiffness_per_particle_n_per_m",
        "eq 5-9 average ⅔k/n",
        r.average_stiffness_per_particle_n_per_m,
        "N/m",
    );
    rep.json("per_cycle", serde_json::to_value(&r.per_cycle)?);
    if let Some(p) = &a.common.plot {
        let force = t.require("force_n", &a.common.trace)?;
        let disp = t.require("disp_m", &a.common.trace)?;
        let accel = t.channel("accel_m_s2");
        let f = hysteresis::corrected_force(force, disp, accel, &o)?;
        // Up to five cycles from the first analysed one.
        let fs = t.sample_rate_hz();
        let c0 = &r.per_cycle[0];
        let i0 = (c0.start_s * fs).floor() as usize;
        let i1 = (i0 + (5.0 * fs / r.frequency_hz).ceil() as usize).min(t.len());
        let s = stride(i1 - i0, 5000);
        let pts: Vec<(f64, f64)> = (i0..i1).step_by(s).map(|i| (disp[i] * 1e3, f[i])).collect();
        let (xmin, xmax) = pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            });
        let b = r.per_cycle.iter().map(|c| c.intercept_n).sum::<f64>() / r.per_cycle.len() as f64;
        let line = vec![
            (xmin, k.mean * xmin * 1e-3 + b),
            (xmax, k.mean * xmax * 1e-3 + b),
        ];
        plot::xy(
            p,
            &Chart {
                title: format!(
                    "hysteresis loop at {:.2} Hz: k = {:.4e} N/m, η = {:.3}",
                    r.frequency_hz, k.mean, e.mean
                ),
                x_label: "displacement (mm)".into(),
                y_label: "force on specimen, eq 5-18 (N)".into(),
                ..Default::default()
            },
            &[
                Series::line("loop", pts),
                Series::line("straight-line fit", line),
            ],
        )?;
        rep.text("plot", "loop plot", p.display().to_string());
    }
    rep.num("run_time_s", "run time", sw.seconds(), "s");
    rep.emit(a.common.json);
    Ok(())
}

fn run_energy(a: EnergyArgs) -> anyhow::Result<()> {
    let sw = Stopwatch::start();
    let t = read_trace(&a.common)?;
    let o = EnergyOptions {
        frequency_hz: a.frequency_hz,
        blocks: a.blocks,
        tolerance: a.tolerance,
        transient_end_s: a.transient_end_s,
    };
    let r = energy::analyse_trace(&t, &o)
        .with_context(|| format!("analysing {}", a.common.trace.display()))?;
    let mut rep = Report::new(format!("energy trace: {}", a.common.trace.display()));
    rep.num_pm(
        "power_w",
        "dissipated power (total)",
        r.total.power_w,
        r.total.power_uncertainty_w,
        "W",
    );
    for c in &r.columns {
        let stem = c.name.strip_suffix("_j").unwrap_or(&c.name);
        let stem = stem.strip_prefix("dissipated_").unwrap_or(stem);
        rep.num_pm(
            &format!("power_{stem}_w"),
            &format!("power, {stem}"),
            c.power_w,
            c.power_uncertainty_w,
            "W",
        );
    }
    rep.num(
        "transient_end_s",
        "transient ends at",
        r.transient_end_s,
        "s",
    )
    .num("fit_end_s", "fit ends at", r.fit_end_s, "s")
    .num("blocks_used", "steady blocks", r.blocks_used as f64, "");
    rep.json("columns", serde_json::to_value(&r.columns)?);
    for n in &r.notes {
        rep.line(format!("note: {n}"));
    }
    if let Some(p) = &a.common.plot {
        let s = stride(t.len(), 4000);
        let mut series: Vec<Series> = r
            .columns
            .iter()
            .filter_map(|c| {
                t.channel(&c.name).map(|d| {
                    Series::line(
                        c.name.clone(),
                        (0..t.len()).step_by(s).map(|i| (t.time[i], d[i])).collect(),
                    )
                })
            })
            .collect();
        let total: Vec<(f64, f64)> = (0..t.len())
            .step_by(s)
            .map(|i| {
                let v = match t.channel("dissipated_total_j") {
                    Some(d) => d[i],
                    None => r
                        .columns
                        .iter()
                        .filter_map(|c| t.channel(&c.name))
                        .map(|d| d[i])
                        .sum(),
                };
                (t.time[i], v)
            })
            .collect();
        let i_fit = total
            .iter()
            .position(|p| p.0 - t.time[0] >= r.fit_start_s)
            .unwrap_or(0);
        let (t0, e0) = total[i_fit];
        let t1 = t.time[t.len() - 1];
        series.push(Series::line("total", total));
        series.push(Series::line(
            "fitted slope (steady part)",
            vec![(t0, e0), (t1, e0 + r.total.power_w * (t1 - t0))],
        ));
        plot::xy(
            p,
            &Chart {
                title: format!(
                    "cumulative dissipated energy: P = {:.4e} W",
                    r.total.power_w
                ),
                x_label: "time (s)".into(),
                y_label: "energy (J)".into(),
                ..Default::default()
            },
            &series,
        )?;
        rep.text("plot", "energy plot", p.display().to_string());
    }
    rep.num("run_time_s", "run time", sw.seconds(), "s");
    rep.emit(a.common.json);
    Ok(())
}
