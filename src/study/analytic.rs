//! Built-in analytic test experiments (`analytic:NAME`): closed-form models that exercise the
//! study machinery (grids, resume, shards, sensitivity, phase maps) in milliseconds, with
//! known answers. They are test instruments, not physics of the granular bed.
//!
//! - `ishigami` — the Ishigami & Homma (1990) function
//!   `y = sin x1 + a sin² x2 + b x3⁴ sin x1` (defaults a = 7, b = 0.1), the standard test of
//!   Sobol-index estimators; its analytic indices are [`ishigami_indices`].
//! - `damper` — a viscous dashpot `c` in parallel with a Coulomb friction element of slip force
//!   `F` (always sliding), driven at acceleration amplitude Γ g and frequency f, so
//!   `X = Γ g / ω²` (eq 2-2). Energy per cycle `π c ω X² + 4 F X`; power = that × f; the
//!   equivalent viscous damping `C_eq = P / (2π² (X f)²)` (eq 3-35) equals `c` when `F = 0`.
//!   With `quadrature_steps = M > 0` the energy per cycle is instead the midpoint-rule sum of
//!   `(c v² + F |v|) Δt` over one period with M steps — real, deterministic work for
//!   benchmarks — and `power_w_uncertainty` is the change from M/2 steps. `delay_ms` sleeps
//!   that long per point (a slow point for interruption tests).
//! - `power-trace` — the power-flow analyser ([`crate::signal::power`], eq 3-25) on a
//!   synthetic drive-point record: a mass `M` plus a dashpot `c` shaken at `x = X sin ωt`
//!   (`X = Γ g/ω²`), force `F = M a + c v`, acceleration `a`, each with Gaussian noise of
//!   `noise_fraction` × the channel's RMS (seeded ChaCha20), `record_cycles` cycles at
//!   `sample_rate_hz`. The exact dissipated power is `½ c ω² X²` (the mass is reactive);
//!   outputs the analysed `power_w` with its uncertainty, `exact_power_w` and
//!   `power_rel_error`. A measurement instrument for the analyser's error against record
//!   length and noise (`grainrig precision`), not a bed. The defaults are the main job's:
//!   the 2.57 kg box at 50 Hz, 1.6 g, with the C_eq (88 N·s/m) that dissipates its 0.11 W,
//!   so the force is mostly inertial (α − β ≈ 84°) as on the real rig.
//! - `toy-bed` — *constructed* bed statistics (sliding-contact fraction, coordination number,
//!   time out of contact, bed expansion) as smooth functions of Γ and the damping ratio ζ,
//!   shaped so that a sweep crosses all four phases of [`crate::study::phase`] and lower ζ
//!   reaches the gas phase earlier (as thesis section 6.3.1 describes). It exists to test the
//!   phase-map plumbing until the container rig reports the measured statistics.

use crate::error::{Error, Result};
use crate::study::experiment::Experiment;
use std::f64::consts::PI;

use crate::units::STANDARD_GRAVITY_M_S2;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Ishigami,
    Damper,
    PowerTrace,
    ToyBed,
}

impl Kind {
    fn from_name(name: &str) -> Result<Kind> {
        match name {
            "ishigami" => Ok(Kind::Ishigami),
            "damper" => Ok(Kind::Damper),
            "power-trace" => Ok(Kind::PowerTrace),
            "toy-bed" => Ok(Kind::ToyBed),
            other => Err(Error::Invalid(format!(
                "unknown analytic experiment 'analytic:{other}' (known: analytic:ishigami, \
                 analytic:damper, analytic:power-trace, analytic:toy-bed)"
            ))),
        }
    }
    /// Keys and their defaults.
    fn keys(self) -> &'static [(&'static str, f64)] {
        match self {
            Kind::Ishigami => &[
                ("x1", 0.0),
                ("x2", 0.0),
                ("x3", 0.0),
                ("a", 7.0),
                ("b", 0.1),
            ],
            Kind::Damper => &[
                ("acceleration_amplitude_g", 1.6),
                ("frequency_hz", 50.0),
                ("damping_n_s_per_m", 1.0),
                ("friction_force_n", 0.0),
                ("quadrature_steps", 0.0),
                ("delay_ms", 0.0),
            ],
            Kind::PowerTrace => &[
                ("frequency_hz", 50.0),
                ("acceleration_amplitude_g", 1.6),
                ("moving_mass_kg", 2.57),
                ("damping_n_s_per_m", 88.0),
                ("sample_rate_hz", 10_000.0),
                ("record_cycles", 120.0),
                ("noise_fraction", 0.0),
                ("seed", 1.0),
            ],
            Kind::ToyBed => &[("acceleration_amplitude_g", 1.0), ("damping_ratio", 0.2)],
        }
    }
    fn name(self) -> &'static str {
        match self {
            Kind::Ishigami => "ishigami",
            Kind::Damper => "damper",
            Kind::PowerTrace => "power-trace",
            Kind::ToyBed => "toy-bed",
        }
    }
}

/// One analytic experiment with its fixed overrides applied.
#[derive(Debug, Clone)]
pub struct Analytic {
    kind: Kind,
    /// Current values of every key (defaults, then fixed overrides).
    values: Vec<(&'static str, f64)>,
    fingerprint: String,
}

impl Analytic {
    /// The analytic experiment `name` with fixed overrides (`key`, value text).
    pub fn new(name: &str, fixed: &[(String, String)]) -> Result<Self> {
        let kind = Kind::from_name(name)?;
        let mut values: Vec<(&'static str, f64)> = kind.keys().to_vec();
        for (k, text) in fixed {
            let v: f64 = text.trim().parse().map_err(|_| {
                Error::Invalid(format!(
                    "--set {k}={text}: analytic:{} takes numbers only",
                    kind.name()
                ))
            })?;
            if !v.is_finite() {
                return Err(Error::Invalid(format!(
                    "--set {k}={text}: not a finite number"
                )));
            }
            let slot = values
                .iter_mut()
                .find(|(name, _)| *name == k.as_str())
                .ok_or_else(|| unknown_key(kind, k))?;
            slot.1 = v;
        }
        // Canonical text: kind, then every key in fixed order with its exact value.
        let mut canon = format!("analytic:{}\n", kind.name());
        for (k, v) in &values {
            canon.push_str(&format!("{k}={}\n", crate::study::table::fmt_exact(*v)));
        }
        Ok(Self {
            kind,
            values,
            fingerprint: crate::io::fingerprint(canon.as_bytes()),
        })
    }

    fn resolve(&self, point: &[(String, f64)]) -> Result<Vec<f64>> {
        let mut v: Vec<f64> = self.values.iter().map(|(_, x)| *x).collect();
        for (k, x) in point {
            let i = self
                .values
                .iter()
                .position(|(name, _)| *name == k.as_str())
                .ok_or_else(|| unknown_key(self.kind, k))?;
            if !x.is_finite() {
                return Err(Error::Invalid(format!("{k} = {x}: not a finite number")));
            }
            v[i] = *x;
        }
        Ok(v)
    }
}

fn unknown_key(kind: Kind, key: &str) -> Error {
    let known: Vec<&str> = kind.keys().iter().map(|(k, _)| *k).collect();
    Error::Invalid(format!(
        "analytic:{} has no key '{key}' (keys: {})",
        kind.name(),
        known.join(", ")
    ))
}

impl Experiment for Analytic {
    fn fingerprint(&self) -> String {
        self.fingerprint.clone()
    }

    fn check_keys(&self, keys: &[String]) -> Result<()> {
        for k in keys {
            if !self.values.iter().any(|(name, _)| *name == k.as_str()) {
                return Err(unknown_key(self.kind, k));
            }
        }
        Ok(())
    }

    fn run_point(&self, point: &[(String, f64)]) -> Result<Vec<(String, f64)>> {
        let v = self.resolve(point)?;
        match self.kind {
            Kind::Ishigami => Ok(vec![("y".into(), ishigami(v[0], v[1], v[2], v[3], v[4]))]),
            Kind::Damper => damper(&DamperInput {
                acceleration_amplitude_g: v[0],
                frequency_hz: v[1],
                damping_n_s_per_m: v[2],
                friction_force_n: v[3],
                quadrature_steps: v[4],
                delay_ms: v[5],
            }),
            Kind::PowerTrace => power_trace(&PowerTraceInput {
                frequency_hz: v[0],
                acceleration_amplitude_g: v[1],
                moving_mass_kg: v[2],
                damping_n_s_per_m: v[3],
                sample_rate_hz: v[4],
                record_cycles: v[5],
                noise_fraction: v[6],
                seed: v[7],
            }),
            Kind::ToyBed => toy_bed(v[0], v[1]),
        }
    }
}

/// The Ishigami function `sin x1 + a sin² x2 + b x3⁴ sin x1` (Ishigami & Homma 1990).
pub fn ishigami(x1: f64, x2: f64, x3: f64, a: f64, b: f64) -> f64 {
    x1.sin() + a * x2.sin().powi(2) + b * x3.powi(4) * x1.sin()
}

/// Analytic first-order and total Sobol indices of the Ishigami function with inputs
/// uniform on [−π, π] (Saltelli et al. 2008, *Global Sensitivity Analysis: The Primer*,
/// section 4.9; Sobol' & Levitan 1999):
/// `V1 = ½(1 + bπ⁴/5)²`, `V2 = a²/8`, `V3 = 0`, `V13 = b²π⁸(1/18 − 1/50)`,
/// `V = a²/8 + bπ⁴/5 + b²π⁸/18 + ½`.
pub fn ishigami_indices(a: f64, b: f64) -> ([f64; 3], [f64; 3]) {
    let pi4 = PI.powi(4);
    let pi8 = PI.powi(8);
    let v = a * a / 8.0 + b * pi4 / 5.0 + b * b * pi8 / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + b * pi4 / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * pi8 * (1.0 / 18.0 - 1.0 / 50.0);
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

struct DamperInput {
    acceleration_amplitude_g: f64,
    frequency_hz: f64,
    damping_n_s_per_m: f64,
    friction_force_n: f64,
    quadrature_steps: f64,
    delay_ms: f64,
}

fn damper(d: &DamperInput) -> Result<Vec<(String, f64)>> {
    if d.frequency_hz <= 0.0 {
        return Err(Error::Invalid(format!(
            "analytic:damper: frequency_hz = {} must be positive",
            d.frequency_hz
        )));
    }
    if d.acceleration_amplitude_g < 0.0 || d.damping_n_s_per_m < 0.0 || d.friction_force_n < 0.0 {
        return Err(Error::Invalid(
            "analytic:damper: acceleration_amplitude_g, damping_n_s_per_m and friction_force_n \
             must not be negative"
                .into(),
        ));
    }
    if d.quadrature_steps < 0.0 || d.quadrature_steps.fract() != 0.0 || d.quadrature_steps > 1e10 {
        return Err(Error::Invalid(format!(
            "analytic:damper: quadrature_steps = {} must be a whole number in 0..1e10",
            d.quadrature_steps
        )));
    }
    if !(0.0..=60_000.0).contains(&d.delay_ms) {
        return Err(Error::Invalid(format!(
            "analytic:damper: delay_ms = {} must be in 0..60000",
            d.delay_ms
        )));
    }
    if d.delay_ms > 0.0 {
        std::thread::sleep(std::time::Duration::from_secs_f64(d.delay_ms / 1000.0));
    }
    let f = d.frequency_hz;
    let w = 2.0 * PI * f;
    let x = d.acceleration_amplitude_g * STANDARD_GRAVITY_M_S2 / (w * w);
    let (c, fc) = (d.damping_n_s_per_m, d.friction_force_n);
    let (viscous_j, friction_j, uncertainty_j) = if d.quadrature_steps == 0.0 {
        (PI * c * w * x * x, 4.0 * fc * x, 0.0)
    } else {
        let m = d.quadrature_steps as u64;
        let (v1, f1) = cycle_energy_midpoint(c, fc, x, w, m);
        let (v0, f0) = cycle_energy_midpoint(c, fc, x, w, (m / 2).max(1));
        (v1, f1, ((v1 + f1) - (v0 + f0)).abs())
    };
    let power = (viscous_j + friction_j) * f;
    let friction_fraction = if power > 0.0 {
        friction_j * f / power
    } else {
        0.0
    };
    let xf = x * f;
    let ceq = if xf > 0.0 {
        power / (2.0 * PI * PI * xf * xf)
    } else {
        c
    };
    Ok(vec![
        ("power_w".into(), power),
        ("power_w_uncertainty".into(), uncertainty_j * f),
        ("viscous_power_w".into(), viscous_j * f),
        ("friction_power_w".into(), friction_j * f),
        ("friction_fraction".into(), friction_fraction),
        ("displacement_amplitude_m".into(), x),
        ("equivalent_damping_n_s_per_m".into(), ceq),
    ])
}

/// Midpoint-rule energy per cycle of the dashpot (`∫ c v² dt`) and the Coulomb element
/// (`∫ F |v| dt`) under `x = X sin ωt`, with `m` steps; summed in a fixed order.
fn cycle_energy_midpoint(c: f64, fc: f64, x: f64, w: f64, m: u64) -> (f64, f64) {
    let period = 2.0 * PI / w;
    let dt = period / m as f64;
    let (mut ev, mut ef) = (0.0, 0.0);
    for i in 0..m {
        let t = (i as f64 + 0.5) * dt;
        let v = x * w * (w * t).cos();
        ev += c * v * v * dt;
        ef += fc * v.abs() * dt;
    }
    (ev, ef)
}

struct PowerTraceInput {
    frequency_hz: f64,
    acceleration_amplitude_g: f64,
    moving_mass_kg: f64,
    damping_n_s_per_m: f64,
    sample_rate_hz: f64,
    record_cycles: f64,
    noise_fraction: f64,
    seed: f64,
}

fn power_trace(d: &PowerTraceInput) -> Result<Vec<(String, f64)>> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let bad = |m: String| Error::Invalid(format!("analytic:power-trace: {m}"));
    for (name, v) in [
        ("frequency_hz", d.frequency_hz),
        ("acceleration_amplitude_g", d.acceleration_amplitude_g),
        ("sample_rate_hz", d.sample_rate_hz),
        ("record_cycles", d.record_cycles),
        ("damping_n_s_per_m", d.damping_n_s_per_m),
    ] {
        if v <= 0.0 {
            return Err(bad(format!("{name} = {v} must be positive")));
        }
    }
    if d.moving_mass_kg < 0.0 || !(0.0..=10.0).contains(&d.noise_fraction) {
        return Err(bad(format!(
            "moving_mass_kg = {} must not be negative and noise_fraction = {} must be in 0..10",
            d.moving_mass_kg, d.noise_fraction
        )));
    }
    if d.sample_rate_hz < 4.0 * d.frequency_hz {
        return Err(bad(format!(
            "sample_rate_hz = {} is below 4 × frequency_hz = {}",
            d.sample_rate_hz, d.frequency_hz
        )));
    }
    if d.seed < 0.0 || d.seed.fract() != 0.0 || d.seed > 1e15 {
        return Err(bad(format!("seed = {} must be a whole number ≥ 0", d.seed)));
    }
    let n = (d.record_cycles * d.sample_rate_hz / d.frequency_hz).round();
    if !(32.0..=5e7).contains(&n) {
        return Err(bad(format!(
            "the record has {n} samples: record_cycles × sample_rate_hz / frequency_hz must \
             give 32 to 5e7"
        )));
    }
    let n = n as usize;
    let w = 2.0 * PI * d.frequency_hz;
    let x = d.acceleration_amplitude_g * STANDARD_GRAVITY_M_S2 / (w * w);
    let (m, c) = (d.moving_mass_kg, d.damping_n_s_per_m);
    let mut force = Vec::with_capacity(n);
    let mut accel = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 / d.sample_rate_hz;
        let (s, co) = (w * t).sin_cos();
        let a = -w * w * x * s;
        accel.push(a);
        force.push(m * a + c * w * x * co);
    }
    if d.noise_fraction > 0.0 {
        let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(d.seed as u64);
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        for ch in [&mut force, &mut accel] {
            let sd = d.noise_fraction * rms(ch);
            let normal = Normal::new(0.0, sd).map_err(|e| bad(e.to_string()))?;
            for v in ch.iter_mut() {
                *v += normal.sample(&mut rng);
            }
        }
    }
    let r = crate::signal::power::analyse(
        d.sample_rate_hz,
        &force,
        &accel,
        &crate::signal::power::PowerOptions::default(),
    )?;
    let exact = 0.5 * c * w * w * x * x;
    Ok(vec![
        ("power_w".into(), r.power_w),
        ("power_w_uncertainty".into(), r.power_uncertainty_w),
        ("exact_power_w".into(), exact),
        ("power_rel_error".into(), (r.power_w - exact).abs() / exact),
        ("samples".into(), n as f64),
    ])
}

/// Constructed bed statistics (not physics; see the module doc): Γ = `gamma`, ζ = `zeta`.
fn toy_bed(gamma: f64, zeta: f64) -> Result<Vec<(String, f64)>> {
    if gamma.is_nan() || gamma <= 0.0 || !(0.0..=1.0).contains(&zeta) {
        return Err(Error::Invalid(format!(
            "analytic:toy-bed: acceleration_amplitude_g = {gamma} must be positive and \
             damping_ratio = {zeta} in [0, 1]"
        )));
    }
    // Sliding sets in around Γ ≈ 0.04 (stiffer onset for higher ζ), saturates at 0.6.
    let onset = 0.04 * (1.0 + 2.0 * zeta);
    let sliding = 0.6 / (1.0 + (onset / gamma).powi(3));
    // Flight time: a logistic step in log Γ centred where the gas phase starts, later for
    // stickier (higher-ζ) particles.
    let g_gas = 3.0 * (1.0 + 4.0 * zeta);
    let out = 1.0 / (1.0 + (g_gas / gamma).powi(4));
    let coordination = 6.0 * (1.0 - out) * (1.0 - 0.3 * sliding);
    let expansion = 0.9 * out + 0.1 * sliding;
    Ok(vec![
        ("sliding_contact_fraction".into(), sliding),
        ("coordination_number".into(), coordination),
        ("time_out_of_contact_fraction".into(), out),
        ("bed_expansion_fraction".into(), expansion),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(k: &str, v: f64) -> (String, f64) {
        (k.to_string(), v)
    }

    #[test]
    fn damper_ceq_equals_c_without_friction() {
        // Analytic: a pure dashpot dissipates ½ c ω² X², so C_eq (eq 3-35) = c exactly.
        let e = Analytic::new("damper", &[("damping_n_s_per_m".into(), "2.5".into())]).unwrap();
        let r = e.run_point(&[pt("frequency_hz", 30.0)]).unwrap();
        let get = |n: &str| r.iter().find(|(k, _)| k == n).unwrap().1;
        let w = 2.0 * PI * 30.0;
        let x = 1.6 * 9.80665 / (w * w);
        approx::assert_relative_eq!(get("displacement_amplitude_m"), x, max_relative = 1e-15);
        approx::assert_relative_eq!(
            get("power_w"),
            0.5 * 2.5 * w * w * x * x,
            max_relative = 1e-14
        );
        approx::assert_relative_eq!(
            get("equivalent_damping_n_s_per_m"),
            2.5,
            max_relative = 1e-14
        );
        assert_eq!(get("friction_fraction"), 0.0);
    }

    #[test]
    fn damper_quadrature_converges_to_closed_form() {
        // The midpoint rule over a whole period integrates cos² exactly (M ≥ 3) and |cos|
        // with O(1/M²) error: compare with the closed form 4 F X per cycle.
        let fixed = vec![("friction_force_n".to_string(), "0.3".to_string())];
        let exact = Analytic::new("damper", &fixed).unwrap();
        let mut f2 = fixed.clone();
        f2.push(("quadrature_steps".into(), "4000".into()));
        let quad = Analytic::new("damper", &f2).unwrap();
        let a = exact.run_point(&[]).unwrap();
        let b = quad.run_point(&[]).unwrap();
        approx::assert_relative_eq!(a[0].1, b[0].1, max_relative = 1e-6);
        assert!(
            b[1].1 > 0.0 && b[1].1 < 1e-5 * b[0].1,
            "uncertainty {}",
            b[1].1
        );
        assert_ne!(exact.fingerprint(), quad.fingerprint());
    }

    #[test]
    fn power_trace_clean_record_gives_the_exact_power() {
        // Analytic: ½ c ω² X² with X = Γ g/ω² (the mass term is reactive); on a clean,
        // whole-cycle record the analyser's error is rounding-level.
        let e = Analytic::new("power-trace", &[]).unwrap();
        let r = e.run_point(&[]).unwrap();
        let get = |n: &str| r.iter().find(|(k, _)| k == n).unwrap().1;
        let w = 2.0 * PI * 50.0;
        let x = 1.6 * 9.80665 / (w * w);
        let exact = 0.5 * 88.0 * w * w * x * x;
        approx::assert_relative_eq!(get("exact_power_w"), exact, max_relative = 1e-15);
        approx::assert_relative_eq!(get("power_w"), exact, max_relative = 1e-9);
        // noise of 5 % RMS on both channels: the error grows but stays inside the
        // analyser's own 95 % band (seeded, so this is one fixed realisation)
        let noisy = e
            .run_point(&[pt("noise_fraction", 0.05), pt("record_cycles", 20.0)])
            .unwrap();
        let get = |n: &str| noisy.iter().find(|(k, _)| k == n).unwrap().1;
        let err = (get("power_w") - exact).abs();
        assert!(err > 1e-6 * exact, "noise must show: {err}");
        assert!(
            err < get("power_w_uncertainty"),
            "{err} vs ±{}",
            get("power_w_uncertainty")
        );
        assert!(e.run_point(&[pt("sample_rate_hz", 100.0)]).is_err());
    }

    #[test]
    fn ishigami_indices_known_values() {
        // Values for a = 7, b = 0.1 as commonly quoted to four decimals (Saltelli et al.
        // 2008, The Primer; SALib's Ishigami example): S1 = 0.3139, 0.4424, 0;
        // ST = 0.5576, 0.4424, 0.2437. fixtures/study/scripts/salib_reference.py checks the
        // closed form against numerical integration of the conditional variances.
        let (s1, st) = ishigami_indices(7.0, 0.1);
        for (got, want) in s1.iter().zip([0.3139, 0.4424, 0.0]) {
            assert!((got - want).abs() < 5e-5, "{got} vs {want}");
        }
        for (got, want) in st.iter().zip([0.5576, 0.4424, 0.2437]) {
            assert!((got - want).abs() < 5e-5, "{got} vs {want}");
        }
    }

    #[test]
    fn bad_keys_and_values_are_clear_errors() {
        let e = Analytic::new("damper", &[]).unwrap();
        let msg = e.check_keys(&["frequency".into()]).unwrap_err().to_string();
        assert!(
            msg.contains("no key 'frequency'") && msg.contains("frequency_hz"),
            "{msg}"
        );
        assert!(e.run_point(&[pt("frequency_hz", -1.0)]).is_err());
        assert!(Analytic::new("nope", &[]).is_err());
        assert!(Analytic::new("damper", &[("frequency_hz".into(), "fast".into())]).is_err());
    }
}
