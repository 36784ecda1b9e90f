//! Power-flow analyser (thesis section 3.5.1, eq 3-23..3-25, after Yang and Wong): the
//! time-averaged power a force delivers into a medium, from the force and the motion
//! (acceleration, velocity or displacement) measured at the drive point.
//!
//! Method. Each excitation tone `i` (given, or detected as peaks of |F||V| in an FFT) gets
//! complex amplitudes `F_i`, `A_i` from a windowed DFT evaluated at the tone's exact
//! frequency ([`super::spectrum::tone_phasors`]); velocity is `V_i = A_i/(jω_i)`
//! (or `V_i`, or `jω_i X_i`), and
//!
//! ```text
//! P_i = ½ Re(conj(F_i)·V_i) = ½ |F_i||V_i| cos(α_i − β_i)      (eq 3-25)
//! P   = Σ_i P_i
//! ```
//!
//! Conventions: force positive *into* the medium, motion positive in the same direction, so
//! an absorbing medium gives P > 0. Cross-spectra are `conj(F)·V`.
//!
//! Leakage: the record is trimmed to a whole number of periods of the tones' common period
//! (the largest `f_b = f_min/q` of which every tone is a harmonic; if there is none, of the
//! lowest tone), and a periodic Hann window is applied (option: rectangular). A non-integer
//! number of cycles therefore costs nothing but the dropped tail.
//!
//! Uncertainty: the trimmed record is cut into K segments of whole common periods (or whole
//! cycles of the lowest tone when the record is short); P is estimated in each, and the
//! reported uncertainty is the 95 % half-width `t_{0.975,K−1} · s_K/√K` of their mean (s_K
//! the segment-to-segment standard deviation), plus, in quadrature, the calibration's phase
//! uncertainty times the reactive power. It covers noise and cycle-to-cycle variation;
//! it cannot see a bias common to all segments (a sensor calibration error).
//!
//! Calibration (sections 4.4.1, 7.3): an empty-container trace is analysed at its tones;
//! an ideal lossless container has force and velocity in quadrature (α − β = ±90°), so the
//! departure `δ(f)` is the phase error of the electronics (plus the container's own loss).
//! Each test tone's force phasor is rotated by `−δ(f)` (δ interpolated linearly between
//! calibration tones, held beyond them) before eq 3-25 is applied.
//!
//! Derived quantities per tone and overall: displacement amplitude `X = |V|/ω`,
//! `Γ = Xω²/g` (eq 2-2, g = 9.80665 m/s²), equivalent viscous damping
//! `C_eq = P/(2π²(Xf)²) = 2P/|V|²` (eq 3-35, 4-15); for several tones
//! `C_eq = 2P/Σ|V_i|²` (the dashpot that absorbs the same total power).
//!
//! Also available: a Welch cross-spectrum estimate ([`WelchEstimate`]), integrating
//! `Re G_FV` over ±3 bins around each tone and over all bins above `f_min/2`.
//!
//! Left out: transfer-function (H1/H2) estimation, non-stationary (swept) excitation,
//! and amplitude calibration of the transducers (their sensitivities are taken as correct).

use super::spectrum::{self, t95, Window};
use super::welch::{self as welch_mod, WelchOptions};
use crate::error::{Error, Result};
use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

/// Standard gravity, m/s², for Γ = Xω²/g (the one constant of [`crate::units`]).
pub const G: f64 = crate::units::STANDARD_GRAVITY_M_S2;

/// The fewest segments the uncertainty is taken over; each holds at least one whole cycle
/// of its tone, so a record needs this many whole cycles for a finite uncertainty.
pub const MIN_SEGMENTS: usize = 2;

/// What the motion channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Motion {
    /// Acceleration in m/s² (V = A/(jω)), the thesis's accelerometer.
    Acceleration,
    /// Velocity in m/s.
    Velocity,
    /// Displacement in m (V = jωX).
    Displacement,
}

impl Motion {
    /// Phasor of velocity from the phasor of the measured motion at ω.
    pub fn to_velocity(self, m: Complex64, omega: f64) -> Complex64 {
        match self {
            Motion::Acceleration => m / Complex64::new(0.0, omega),
            Motion::Velocity => m,
            Motion::Displacement => m * Complex64::new(0.0, omega),
        }
    }
    fn score_power(self) -> i32 {
        match self {
            Motion::Acceleration => 1,
            Motion::Velocity => 0,
            Motion::Displacement => -1,
        }
    }
}

/// One calibration point: the phase error at one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationPoint {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Phase error δ of force relative to velocity (radians; negative = force lags).
    pub phase_error_rad: f64,
    /// 95 % uncertainty of δ from segment-to-segment spread, radians.
    #[serde(rename = "phase_error_rad_uncertainty")]
    pub phase_error_uncertainty_rad: f64,
}

/// Phase-error calibration from an empty-container run (sections 4.4.1, 7.3).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Calibration {
    /// Calibration points sorted by frequency.
    pub points: Vec<CalibrationPoint>,
}

impl Calibration {
    /// Measure the phase error from a calibration (empty container / lossless) trace:
    /// δ = (α − β) − (±90°) at each tone found with `opts` (its own calibration is ignored).
    pub fn from_signals(
        fs_hz: f64,
        force: &[f64],
        motion: &[f64],
        opts: &PowerOptions,
    ) -> Result<Calibration> {
        let mut o = opts.clone();
        o.calibration = None;
        o.welch = false;
        let r = analyse(fs_hz, force, motion, &o)?;
        let mut points: Vec<CalibrationPoint> = r
            .tones
            .iter()
            .map(|t| {
                let phi = t.phase_force_minus_velocity_rad;
                let ideal = if phi >= 0.0 { PI / 2.0 } else { -PI / 2.0 };
                CalibrationPoint {
                    frequency_hz: t.frequency_hz,
                    phase_error_rad: phi - ideal,
                    phase_error_uncertainty_rad: t.phase_uncertainty_rad,
                }
            })
            .collect();
        points.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        Ok(Calibration { points })
    }

    /// Phase error and its uncertainty at `f_hz`: linear interpolation between points, held
    /// constant beyond them. The bool is false when `f_hz` lies outside the calibrated range
    /// by more than 2 %.
    pub fn phase_at(&self, f_hz: f64) -> (f64, f64, bool) {
        let p = &self.points;
        match p.len() {
            0 => (0.0, 0.0, false),
            _ => {
                let first = p[0];
                let last = p[p.len() - 1];
                if f_hz <= first.frequency_hz {
                    let inside = f_hz >= first.frequency_hz * 0.98;
                    return (
                        first.phase_error_rad,
                        first.phase_error_uncertainty_rad,
                        inside,
                    );
                }
                if f_hz >= last.frequency_hz {
                    let inside = f_hz <= last.frequency_hz * 1.02;
                    return (
                        last.phase_error_rad,
                        last.phase_error_uncertainty_rad,
                        inside,
                    );
                }
                for w in p.windows(2) {
                    if f_hz >= w[0].frequency_hz && f_hz <= w[1].frequency_hz {
                        let s =
                            (f_hz - w[0].frequency_hz) / (w[1].frequency_hz - w[0].frequency_hz);
                        return (
                            w[0].phase_error_rad
                                + s * (w[1].phase_error_rad - w[0].phase_error_rad),
                            w[0].phase_error_uncertainty_rad
                                .max(w[1].phase_error_uncertainty_rad),
                            true,
                        );
                    }
                }
                (0.0, 0.0, false)
            }
        }
    }
}

/// Options of the power-flow analyser. `Default`: detect the tones, Hann window, whole-cycle
/// trimming, 8 segments for the uncertainty, acceleration input, no Welch, no calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerOptions {
    /// Excitation frequencies (Hz). Empty: detect the tones (peaks of |F||V| above
    /// `detect_threshold` × the largest) and refine each by phase tracking.
    pub frequencies_hz: Vec<f64>,
    /// Also refine given frequencies by phase tracking (default false: trust them).
    pub refine_given: bool,
    /// Detection threshold relative to the strongest peak of |F||V| (default 1e-3).
    pub detect_threshold: f64,
    /// At most this many detected tones, strongest first (default 16).
    pub max_tones: usize,
    /// Ignore spectral content below this frequency when detecting (default 1 Hz).
    pub min_frequency_hz: f64,
    /// Window (default Hann).
    pub window: Window,
    /// Trim to whole common periods (default true).
    pub trim_whole_cycles: bool,
    /// Skip this much time at the start of the record (a start-up transient), s.
    pub skip_start_s: f64,
    /// Number of segments for the uncertainty (default 8; at least [`MIN_SEGMENTS`] are
    /// needed).
    pub segments: usize,
    /// What the motion channel measures (default acceleration).
    pub motion: Motion,
    /// Also compute the Welch cross-spectrum estimate.
    pub welch: bool,
    /// Welch segment length in samples (default: `welch_options.nperseg`, else the largest
    /// power of two ≤ N/4).
    pub welch_segment: Option<usize>,
    /// Welch options (scipy's terms: window, overlap, nfft, detrend; see
    /// [`super::welch`]). Default: Hann, 50 % overlap, nfft = segment, constant detrend.
    pub welch_options: WelchOptions,
    /// Phase-error calibration to remove (default none).
    pub calibration: Option<Calibration>,
    /// Refuse given frequencies that are not tones of the trace (default false; the CLI
    /// sets it: a mistyped frequency reads leakage and gives a power near zero).
    pub verify_given_tones: bool,
}

impl Default for PowerOptions {
    fn default() -> Self {
        Self {
            frequencies_hz: Vec::new(),
            refine_given: false,
            detect_threshold: 1e-3,
            max_tones: 16,
            min_frequency_hz: 1.0,
            window: Window::Hann,
            trim_whole_cycles: true,
            skip_start_s: 0.0,
            segments: 8,
            motion: Motion::Acceleration,
            welch: false,
            welch_segment: None,
            welch_options: WelchOptions::default(),
            calibration: None,
            verify_given_tones: false,
        }
    }
}

/// Result for one excitation tone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToneResult {
    /// Tone frequency, Hz.
    pub frequency_hz: f64,
    /// Force amplitude |F|, N (peak).
    pub force_amplitude_n: f64,
    /// Velocity amplitude |V|, m/s (peak).
    pub velocity_amplitude_m_s: f64,
    /// Displacement amplitude X = |V|/ω, m (peak).
    pub displacement_amplitude_m: f64,
    /// Acceleration amplitude |V|ω, m/s² (peak).
    pub acceleration_amplitude_m_s2: f64,
    /// Γ = Xω²/g (eq 2-2).
    pub gamma: f64,
    /// Phase of force minus phase of velocity, α − β (after calibration), rad.
    pub phase_force_minus_velocity_rad: f64,
    /// 95 % uncertainty of α − β from the segment spread, rad.
    #[serde(rename = "phase_force_minus_velocity_rad_uncertainty")]
    pub phase_uncertainty_rad: f64,
    /// Calibration phase error removed at this frequency, rad (0 without calibration).
    pub calibration_phase_rad: f64,
    /// Dissipated (active) power ½Re(conj F·V), W (eq 3-25).
    pub power_w: f64,
    /// 95 % uncertainty of `power_w`, W.
    #[serde(rename = "power_w_uncertainty")]
    pub power_uncertainty_w: f64,
    /// Reactive power ½Im(F·conj V), W (var): positive for a mass-like (inertial) load.
    pub reactive_power_w: f64,
    /// Equivalent viscous damping 2P/|V|² (eq 3-35), N·s/m.
    pub ceq_n_s_per_m: f64,
    /// 95 % uncertainty of `ceq_n_s_per_m`.
    #[serde(rename = "ceq_n_s_per_m_uncertainty")]
    pub ceq_uncertainty_n_s_per_m: f64,
}

/// Welch cross-spectrum estimate of the power (a cross-check of the tone estimate).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WelchEstimate {
    /// Segment length, samples.
    pub segment_samples: usize,
    /// Number of segments averaged.
    pub segments: usize,
    /// Overlap of the segments, samples.
    pub overlap_samples: usize,
    /// FFT length, samples.
    pub fft_samples: usize,
    /// Window (scipy name).
    pub window: String,
    /// Power in ±3 bins around each tone, summed over tones, W.
    pub power_w: f64,
    /// Power per tone (same order as [`PowerResult::tones`]), W.
    pub tone_power_w: Vec<f64>,
    /// Power integrated over all bins above min(tones)/2, W (includes any broadband part).
    pub power_all_bins_w: f64,
}

/// Result of the power-flow analyser. All amplitudes are peak values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PowerResult {
    /// Total dissipated power Σ P_i, W.
    pub power_w: f64,
    /// 95 % uncertainty of `power_w` (segment spread ⊕ calibration), W.
    #[serde(rename = "power_w_uncertainty")]
    pub power_uncertainty_w: f64,
    /// Equivalent viscous damping 2P/Σ|V_i|² (eq 3-35 for one tone), N·s/m.
    pub ceq_n_s_per_m: f64,
    /// 95 % uncertainty of `ceq_n_s_per_m`.
    #[serde(rename = "ceq_n_s_per_m_uncertainty")]
    pub ceq_uncertainty_n_s_per_m: f64,
    /// Frequency of the dominant tone (largest |F||V|), Hz.
    pub frequency_hz: f64,
    /// Displacement amplitude of the dominant tone, m.
    pub displacement_amplitude_m: f64,
    /// Γ of the dominant tone.
    pub gamma: f64,
    /// Per-tone breakdown, in increasing frequency.
    pub tones: Vec<ToneResult>,
    /// Common (trimming) frequency f_b, Hz.
    pub base_frequency_hz: f64,
    /// Whole common periods analysed.
    pub base_periods: usize,
    /// Samples analysed (after skipping and trimming).
    pub samples_used: usize,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Segments used for the uncertainty.
    pub segments: usize,
    /// Total power per segment, W.
    pub segment_power_w: Vec<f64>,
    /// Welch estimate, when requested.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub welch: Option<WelchEstimate>,
    /// Warnings (short record, calibration range, …).
    pub notes: Vec<String>,
}

fn check_finite(name: &str, x: &[f64]) -> Result<()> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(Error::Invalid(format!(
            "{name} sample {i} is not finite ({})",
            x[i]
        )));
    }
    Ok(())
}

/// Detect excitation tones: peaks of |F||M|/ω^p over the first ≤ 2^20 samples, refined by
/// phase tracking over the whole record. Returns frequencies in increasing order.
pub fn detect_tones(fs_hz: f64, force: &[f64], motion: &[f64], opts: &PowerOptions) -> Vec<f64> {
    let n = force.len().min(motion.len()).min(spectrum::DETECT_MAX);
    if n < 16 {
        return Vec::new();
    }
    let (fr, sf) = spectrum::spectrum(&force[..n], fs_hz, Window::Hann);
    let (_, sm) = spectrum::spectrum(&motion[..n], fs_hz, Window::Hann);
    let p = opts.motion.score_power();
    let score: Vec<f64> = fr
        .iter()
        .zip(sf.iter().zip(&sm))
        .map(|(&f, (a, b))| {
            if f <= 0.0 {
                0.0
            } else {
                a.norm() * b.norm() / (2.0 * PI * f).powi(p)
            }
        })
        .collect();
    let mut peaks = spectrum::find_peaks(&fr, &score, opts.detect_threshold, opts.min_frequency_hz);
    peaks.truncate(opts.max_tones.max(1));
    let mut out: Vec<f64> = peaks
        .into_iter()
        .map(|f| spectrum::refine_frequency(motion, fs_hz, f, n))
        .collect();
    out.sort_by(f64::total_cmp);
    out
}

/// Refuse given tone frequencies that are not tones of the trace: each must lie within 2 %
/// (or two FFT bins) of a tone the detector finds, else its phasor reads leakage and the
/// power is near zero with no other sign.
fn check_given_tones(
    fs_hz: f64,
    force: &[f64],
    motion: &[f64],
    tones: &[f64],
    opts: &PowerOptions,
) -> Result<()> {
    let found = detect_tones(fs_hz, force, motion, opts);
    if found.is_empty() {
        return Ok(());
    }
    let n = force.len().min(spectrum::DETECT_MAX);
    for &f in tones {
        let tol = (0.02 * f).max(2.0 * fs_hz / n as f64);
        if !found.iter().any(|&d| (d - f).abs() <= tol) {
            return Err(Error::Invalid(format!(
                "the given frequency {f} Hz is not a tone of the trace (its tones: {} Hz); omit --frequency-hz to use the detected tones",
                found
                    .iter()
                    .map(|d| format!("{d:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    Ok(())
}

/// Common frequency f_b = f_min/q (q = 1..64) of which every tone is a harmonic to within
/// 1 % of a cycle over `t_s` seconds; `None` if there is none.
fn base_frequency(tones: &[f64], t_s: f64) -> Option<f64> {
    let fmin = tones.iter().cloned().fold(f64::INFINITY, f64::min);
    for q in 1..=64u32 {
        let fb = fmin / q as f64;
        if fb * t_s < 1.0 {
            return None;
        }
        let periods = (fb * t_s).floor();
        let ok = tones.iter().all(|&f| {
            let m = (f / fb).round();
            m >= 1.0 && (f - m * fb).abs() * periods / fb < 0.01
        });
        if ok {
            return Some(fb);
        }
    }
    None
}

/// Power-flow analysis of a force trace and a motion trace sampled at `fs_hz` (see the
/// module doc for the method and conventions). `force` in N, `motion` in the unit implied
/// by [`PowerOptions::motion`] (default m/s²).
///
/// Errors: unequal lengths, fewer than 16 samples, a non-finite sample or sample rate, no
/// tone found.
pub fn analyse(
    fs_hz: f64,
    force: &[f64],
    motion: &[f64],
    opts: &PowerOptions,
) -> Result<PowerResult> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::Invalid(format!(
            "sample rate {fs_hz} Hz is not positive"
        )));
    }
    if force.len() != motion.len() {
        return Err(Error::Invalid(format!(
            "force has {} samples but motion has {}",
            force.len(),
            motion.len()
        )));
    }
    check_finite("force", force)?;
    check_finite("motion", motion)?;
    for (name, x) in [("force", force), ("motion", motion)] {
        if let Some(i) = x
            .iter()
            .position(|v| v.abs() > super::hysteresis::MAX_MAGNITUDE)
        {
            return Err(Error::Invalid(format!(
                "{name} sample {i} is {:e}, beyond ±{:e}: the power (a product of force and motion summed over the record) would overflow",
                x[i],
                super::hysteresis::MAX_MAGNITUDE
            )));
        }
    }
    if !(opts.skip_start_s.is_finite() && opts.skip_start_s >= 0.0) {
        return Err(Error::Invalid(format!(
            "skip time {} s must be finite and ≥ 0",
            opts.skip_start_s
        )));
    }
    if opts.segments < MIN_SEGMENTS {
        return Err(Error::Invalid(format!(
            "{} segment(s) for the uncertainty: at least {MIN_SEGMENTS} are needed",
            opts.segments
        )));
    }
    let skip = ((opts.skip_start_s.max(0.0)) * fs_hz).round() as usize;
    if force.len() < skip + 16 {
        return Err(Error::Invalid(format!(
            "too few samples to analyse ({} after skipping {skip})",
            force.len().saturating_sub(skip)
        )));
    }
    let (force, motion) = (&force[skip..], &motion[skip..]);
    let n = force.len();
    let mut notes = Vec::new();
    let tones: Vec<f64> = if opts.frequencies_hz.is_empty() {
        detect_tones(fs_hz, force, motion, opts)
    } else {
        let mut t: Vec<f64> = opts
            .frequencies_hz
            .iter()
            .map(|&f| {
                if opts.refine_given {
                    spectrum::refine_frequency(motion, fs_hz, f, n.min(spectrum::DETECT_MAX))
                } else {
                    f
                }
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t
    };
    if tones.is_empty() {
        return Err(Error::Invalid(
            "no excitation tone found (is the trace all zeros or pure noise?)".into(),
        ));
    }
    if let Some(&bad) = tones
        .iter()
        .find(|&&f| !(f.is_finite() && f > 0.0 && f < fs_hz / 2.0))
    {
        return Err(Error::Invalid(format!(
            "tone frequency {bad} Hz is outside (0, fs/2 = {} Hz)",
            fs_hz / 2.0
        )));
    }
    let fmin = tones[0];
    let t_rec = n as f64 / fs_hz;
    let fb = base_frequency(&tones, t_rec);
    let (fb, common) = match fb {
        Some(f) => (f, true),
        None => {
            notes.push(format!(
                "tones have no common period within the record; trimmed to whole cycles of {fmin:.6} Hz, leakage left to the window"
            ));
            (fmin, false)
        }
    };
    let periods = (t_rec * fb).floor() as usize;
    let n_used = if opts.trim_whole_cycles && periods >= 1 {
        ((periods as f64 * fs_hz / fb).round() as usize).min(n)
    } else {
        if periods < 1 {
            notes.push("record shorter than one period: not trimmed".into());
        }
        n
    };
    let (fu, mu) = (&force[..n_used], &motion[..n_used]);

    // Per-tone phasors, full record, with calibration.
    let mut cal_phase = vec![0.0; tones.len()];
    let mut cal_unc = vec![0.0; tones.len()];
    if let Some(c) = &opts.calibration {
        for (i, &f) in tones.iter().enumerate() {
            let (d, u, inside) = c.phase_at(f);
            cal_phase[i] = d;
            cal_unc[i] = u;
            if !inside {
                notes.push(format!(
                    "calibration does not cover {f:.4} Hz; its nearest phase error was used"
                ));
            }
        }
    }
    let phasors = |x: &[f64], y: &[f64], i: usize| -> (Complex64, Complex64) {
        let f = tones[i];
        let [pf, pm] = spectrum::tone_phasors2(x, y, fs_hz, f, opts.window);
        let v = opts.motion.to_velocity(pm, 2.0 * PI * f);
        (pf * Complex64::from_polar(1.0, -cal_phase[i]), v)
    };
    let full: Vec<(Complex64, Complex64)> = (0..tones.len()).map(|i| phasors(fu, mu, i)).collect();

    // Segments of whole periods for the spread.
    let (seg_f, seg_periods) = if common && periods >= 4 {
        (fb, periods)
    } else {
        (fmin, (n_used as f64 * fmin / fs_hz).floor() as usize)
    };
    let k = opts.segments.max(MIN_SEGMENTS).min(seg_periods);
    let mut seg_p: Vec<Vec<f64>> = vec![Vec::new(); tones.len()];
    let mut seg_phi: Vec<Vec<f64>> = vec![Vec::new(); tones.len()];
    let mut seg_total = Vec::new();
    if k >= MIN_SEGMENTS {
        let per = seg_periods / k;
        for s in 0..k {
            let a = ((s * per) as f64 * fs_hz / seg_f).round() as usize;
            let b = (((s + 1) * per) as f64 * fs_hz / seg_f).round() as usize;
            let b = b.min(n_used);
            let mut tot = 0.0;
            for i in 0..tones.len() {
                let (pf, v) = phasors(&fu[a..b], &mu[a..b], i);
                let p = 0.5 * (pf.conj() * v).re;
                tot += p;
                seg_p[i].push(p);
                seg_phi[i].push((pf * v.conj()).arg());
            }
            seg_total.push(tot);
        }
    } else {
        notes.push(
            "fewer than two whole cycles: no segment-to-segment uncertainty (reported as NaN)"
                .into(),
        );
    }
    let unc = |v: &[f64]| -> f64 {
        if v.len() < 2 {
            return f64::NAN;
        }
        let (_, s) = spectrum::mean_std(v);
        t95(v.len() - 1) * s / (v.len() as f64).sqrt()
    };

    let mut tone_res = Vec::with_capacity(tones.len());
    let mut sum_v2 = 0.0;
    let mut cal_var = 0.0;
    for (i, &f) in tones.iter().enumerate() {
        let (pf, v) = full[i];
        // F·conj(V) = |F||V| e^{j(α−β)}: real part = 2P, imaginary part = 2Q.
        let c = pf * v.conj();
        let omega = 2.0 * PI * f;
        let p = 0.5 * c.re;
        let q = 0.5 * c.im;
        let v2 = v.norm_sqr();
        sum_v2 += v2;
        let phi = c.arg();
        // Phase spread about the full-record phase (wrapped).
        let dphi: Vec<f64> = seg_phi[i].iter().map(|x| spectrum::wrap(x - phi)).collect();
        let u_phi = unc(&dphi);
        let u_cal = q.abs() * cal_unc[i];
        cal_var += u_cal * u_cal;
        let u_p = (unc(&seg_p[i]).powi(2) + u_cal * u_cal).sqrt();
        let x = v.norm() / omega;
        tone_res.push(ToneResult {
            frequency_hz: f,
            force_amplitude_n: pf.norm(),
            velocity_amplitude_m_s: v.norm(),
            displacement_amplitude_m: x,
            acceleration_amplitude_m_s2: v.norm() * omega,
            gamma: v.norm() * omega / G,
            phase_force_minus_velocity_rad: phi,
            phase_uncertainty_rad: u_phi,
            calibration_phase_rad: cal_phase[i],
            power_w: p,
            power_uncertainty_w: u_p,
            reactive_power_w: q,
            ceq_n_s_per_m: 2.0 * p / v2,
            ceq_uncertainty_n_s_per_m: 2.0 * u_p / v2,
        });
    }
    let power: f64 = tone_res.iter().map(|t| t.power_w).sum();
    let u_power = (unc(&seg_total).powi(2) + cal_var).sqrt();
    let dom = tone_res
        .iter()
        .max_by(|a, b| {
            (a.force_amplitude_n * a.velocity_amplitude_m_s)
                .total_cmp(&(b.force_amplitude_n * b.velocity_amplitude_m_s))
        })
        .cloned();
    let Some(dom) = dom else {
        return Err(Error::Invalid("no tone analysed".into()));
    };
    if opts.verify_given_tones && !opts.frequencies_hz.is_empty() {
        check_given_tones(fs_hz, force, motion, &tones, opts)?;
    }

    let welch = if opts.welch {
        Some(welch_estimate(fs_hz, fu, mu, &tones, &cal_phase, opts))
    } else {
        None
    };
    Ok(PowerResult {
        power_w: power,
        power_uncertainty_w: u_power,
        ceq_n_s_per_m: 2.0 * power / sum_v2,
        ceq_uncertainty_n_s_per_m: 2.0 * u_power / sum_v2,
        frequency_hz: dom.frequency_hz,
        displacement_amplitude_m: dom.displacement_amplitude_m,
        gamma: dom.gamma,
        tones: tone_res,
        base_frequency_hz: fb,
        base_periods: (n_used as f64 * fb / fs_hz).round() as usize,
        samples_used: n_used,
        sample_rate_hz: fs_hz,
        segments: seg_total.len(),
        segment_power_w: seg_total,
        welch,
        notes,
    })
}

fn welch_estimate(
    fs_hz: f64,
    force: &[f64],
    motion: &[f64],
    tones: &[f64],
    cal_phase: &[f64],
    opts: &PowerOptions,
) -> WelchEstimate {
    let n = force.len();
    let seg = opts
        .welch_segment
        .or(opts.welch_options.nperseg)
        .unwrap_or_else(|| {
            let mut s = 8usize;
            while s * 2 <= n / 4 {
                s *= 2;
            }
            s
        });
    let wo = WelchOptions {
        nperseg: Some(seg.min(n)),
        scaling: welch_mod::Scaling::Density,
        ..opts.welch_options
    };
    let cs = if n >= 2 {
        welch_mod::csd(force, motion, fs_hz, &wo).ok()
    } else {
        None
    };
    let Some(cs) = cs else {
        return WelchEstimate {
            segment_samples: seg,
            segments: 0,
            overlap_samples: 0,
            fft_samples: 0,
            window: wo.window.to_string(),
            power_w: f64::NAN,
            tone_power_w: vec![f64::NAN; tones.len()],
            power_all_bins_w: f64::NAN,
        };
    };
    let (fr, g, count) = (&cs.frequencies_hz, &cs.values, cs.segments);
    let df = fs_hz / cs.nfft as f64;
    // Band around each tone: the window's main-lobe half-width plus one bin, in nperseg
    // bins, times the zero-padding factor (Hann: ±3 bins without padding).
    let lobe = match wo.window {
        Window::Rect => 1.0,
        Window::Hann | Window::Hamming | Window::Tukey(_) => 2.0,
        Window::Blackman => 3.0,
        Window::Flattop => 5.0,
        Window::Kaiser(b) => (1.0 + (b / PI).powi(2)).sqrt().ceil(),
    };
    let half = ((lobe + 1.0) * cs.nfft as f64 / cs.nperseg as f64).ceil() as isize;
    // G_FM → G_FV: conj(F)·V = conj(F)·M converted with the tone's ω (band sums) or the
    // bin's ω (all bins).
    // Calibration: F → F·e^{−jδ} turns conj(F)·V into conj(F)·V·e^{jδ}.
    let tone_power: Vec<f64> = tones
        .iter()
        .zip(cal_phase)
        .map(|(&f, &d)| {
            let kc = (f / df).round() as isize;
            let omega = 2.0 * PI * f;
            let rot = Complex64::from_polar(1.0, d);
            (kc - half..=kc + half)
                .filter(|&k| k >= 1 && (k as usize) < g.len())
                .map(|k| (opts.motion.to_velocity(g[k as usize], omega) * rot).re * df)
                .sum()
        })
        .collect();
    let fmin = tones.iter().cloned().fold(f64::INFINITY, f64::min);
    let all: f64 = fr
        .iter()
        .zip(g)
        .filter(|(f, _)| **f >= 0.5 * fmin && **f > 0.0)
        .map(|(f, c)| {
            let d = opts
                .calibration
                .as_ref()
                .map_or(0.0, |cal| cal.phase_at(*f).0);
            (opts.motion.to_velocity(*c, 2.0 * PI * f) * Complex64::from_polar(1.0, d)).re * df
        })
        .sum();
    // G is one-sided: ∫ Re G df = mean(F·V) = P.
    WelchEstimate {
        segment_samples: cs.nperseg,
        segments: count,
        overlap_samples: cs.noverlap,
        fft_samples: cs.nfft,
        window: wo.window.to_string(),
        power_w: tone_power.iter().sum(),
        tone_power_w: tone_power,
        power_all_bins_w: all,
    }
}

/// Amplitude and phase spectra of force and velocity for plots: (frequencies Hz, |F| N,
/// |V| m/s, α − β rad). Uses the first ≤ 2^20 samples with a Hann window.
pub fn spectra(
    fs_hz: f64,
    force: &[f64],
    motion: &[f64],
    kind: Motion,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = force.len().min(motion.len()).min(spectrum::DETECT_MAX);
    let (fr, sf) = spectrum::spectrum(&force[..n], fs_hz, Window::Hann);
    let (_, sm) = spectrum::spectrum(&motion[..n], fs_hz, Window::Hann);
    let mut fa = Vec::with_capacity(fr.len());
    let mut va = Vec::with_capacity(fr.len());
    let mut ph = Vec::with_capacity(fr.len());
    for (i, &f) in fr.iter().enumerate() {
        let v = if f > 0.0 {
            kind.to_velocity(sm[i], 2.0 * PI * f)
        } else {
            Complex64::new(0.0, 0.0)
        };
        fa.push(sf[i].norm());
        va.push(v.norm());
        ph.push((sf[i].conj() * v).arg());
    }
    (fr, fa, va, ph)
}

/// The motion column a trace offers, in order of preference: `accel_m_s2`, `vel_m_s`,
/// `disp_m`. Returns the column name and its kind.
pub fn motion_column(t: &super::Trace) -> Option<(&'static str, Motion)> {
    [
        ("accel_m_s2", Motion::Acceleration),
        ("vel_m_s", Motion::Velocity),
        ("disp_m", Motion::Displacement),
    ]
    .into_iter()
    .find(|(n, _)| t.channel(n).is_some())
}

/// Analyse a trace with the standard columns `force_n` and `accel_m_s2` (else `vel_m_s`,
/// else `disp_m`; this overrides `opts.motion`). `file` names the trace in errors.
pub fn analyse_trace(
    t: &super::Trace,
    file: &std::path::Path,
    opts: &PowerOptions,
) -> Result<PowerResult> {
    let force = t.require("force_n", file)?;
    let Some((name, kind)) = motion_column(t) else {
        let have: Vec<&str> = t.channels.iter().map(|c| c.name.as_str()).collect();
        return Err(crate::error::InputError::new(
            file,
            format!(
                "missing motion column: need accel_m_s2, vel_m_s or disp_m (the trace has: {})",
                have.join(", ")
            ),
        )
        .field("accel_m_s2")
        .into());
    };
    let motion = t.require(name, file)?;
    let mut o = opts.clone();
    o.motion = kind;
    analyse(t.checked_sample_rate(file)?, force, motion, &o)
}
