//! The particle stiffness rig of section 5.5.1 (Figure 5.18) as a virtual instrument.
//!
//! # What it models
//! An electrodynamic shaker imposes a displacement `x_sh(t)` on a stinger (an axial spring
//! `k_st` with a small viscous loss `c_st`); the stinger drives the **upper plate**, the moving
//! mass `m_p` (70 g: plate, stinger rod, accelerometer) through a piezoelectric force
//! transducer. Below the plate sit the specimens: by default **three spheres** of 15.1 mm,
//! each its own pair of contacts (sphere–upper plate and sphere–lower plate, two contacts in
//! series), or one cylindrical validation specimen (Table 5.3). A **helical bias spring**
//! (19.77 N/mm) pushes the plate down and sets the static pre-compression of the specimens
//! (0.64 or 1.39 mm in Table 5.4): the scene gives the pre-compression, the rig works out the
//! bias-spring preload that holds it (static equilibrium, with the plate's weight).
//!
//! Equation of motion of the plate (z = total approach of the plates, down positive,
//! x = z − z₀ the dynamic displacement the laser reads):
//!
//! ```text
//! m_p z̈ = F_b0 − k_bs x + m_p g + F_ft − Σ_i f_i(z, ż) − F_fr(ż),
//! F_ft   = k_st (x_sh − x) + c_st (ẋ_sh − ẋ)           (force transducer reading)
//! ```
//!
//! so the force of eq 5-18, `F = F_ft − k_bs x − m_p ẍ`, is exactly the dynamic specimen force
//! plus rig friction. The rig never computes stiffness or loss factor itself: it writes the
//! sensor trace (`time_s, force_n, disp_m, accel_m_s2`, the bench format) and hands it to the
//! hysteresis-loop analyser of [`crate::signal`].
//!
//! # Specimen laws
//! - **Kelvin–Voigt spheres** (the Table 5.4 scenes): each contact is `k_c δ + c_c δ̇`,
//!   clamped at zero (a contact cannot pull), with `c_c = η k_c / ω` so that the loss factor
//!   at the test frequency is η. *Mapping of "the stiffness the particles were given":* the
//!   scene's `stiffness_per_particle_n_per_m` is the stiffness of **one sphere between the
//!   plates**, its two contacts in series (eq 6-19: `k_p = k_c/2` for identical contacts).
//!   Table 5.4 lists the **three-sphere total** (29.0 N/mm at 44 Hz, "three particles in
//!   parallel"), so its scenes give each sphere a third of it (9.67 N/mm; the thesis rounds to
//!   9.7 N/mm), and the analyser divides the measured total by the number of particles.
//! - **Hertz spheres**: each contact follows eq 5-4 with a Kelvin–Voigt material,
//!   `F = K (δ^{3/2} + τ d/dt δ^{3/2})`, `K = 4/3 E* √R*` (eq 5-4..5-6, rigid plates), with
//!   `τ = η/ω` so the small-amplitude loss factor about the pre-compression is η. The
//!   stiffness "given" is then the per-sphere tangent stiffness at the pre-compression: the
//!   contact tangent stiffness `2E*a` at δ₀/2 ([`crate::contact::Hertz::tangent_stiffness`]),
//!   two contacts in series (eq 6-19); eq 5-9's 2/3 of it is the average stiffness.
//! - **Cylinder** (Table 5.3): a Kelvin–Voigt specimen of stiffness eq 5-19,
//!   `k = E A/L (1 + 2 S²)`, `S` = loaded area / free lateral area, computed by
//!   [`crate::contact::Cylinder`] (free-area convention selectable, default inner + outer).
//!
//! # Sensors
//! Force transducer, laser displacement probe and accelerometer are sampled at 5 kHz
//! (settable) through [`crate::rig::sensors::SensorSpec`] (Gaussian noise as a fraction of each
//! channel's RMS value, ADC quantisation), seeded ChaCha noise. The default is 0.5 % noise
//! and a 12-bit ADC on every channel; set `noise_fraction = 0` and omit `adc_bits` for an
//! ideal instrument. The laser reads the dynamic displacement (zeroed at the static
//! position); the accelerometer reads the plate acceleration from the equation of motion at
//! the sample instant; the force transducer reads only the dynamic force (piezoelectric).
//!
//! # Integration
//! Classical fourth-order Runge–Kutta on the plate (and, when the spheres have mass, on each
//! sphere centre), with an integer number of sub-steps per sample chosen so that
//! `ω_max Δt ≤ 0.2` for the stiffest mode (RK4 is stable to 2.8) (plate on stinger, sphere on its contacts, the
//! regularised friction). The shaker amplitude ramps up smoothly over `ramp_cycles`
//! (`sin²` envelope, zero slope at the start) and the trace is recorded after
//! `settle_cycles` more cycles, as an oscilloscope capture would be; it holds `cycles + 1`
//! cycles so that the analyser finds `cycles` whole loops from its first upward crossing.
//!
//! # Error estimate
//! Every run is repeated at half the time step (same noise realisation: isolates the
//! integration error) and at twice the sample rate (sampling and noise); both differences are
//! reported beside the analyser's cycle-to-cycle spread.
//!
//! # Left out
//! The recess of the lower plate (treated as flat), bias-spring and stinger mass and
//! resonances, transverse and rocking motion of the plate, the accelerometer cable, sensor
//! phase errors and frequency response, and any frequency dependence of the particle
//! (a Kelvin–Voigt particle matches its loss factor only at the test frequency). Rig friction
//! is an optional Coulomb force on the plate guide, regularised as `F_r tanh(v/v_r)` with
//! `v_r` 1 % of the peak plate velocity.

use crate::contact::damping::series;
use crate::contact::{Cylinder, FreeArea, Hertz};
use crate::error::{Error, InputError, Result};
use crate::plot::{Chart, Series};
use crate::report::{Report, Stopwatch};
use crate::rig::scene::RunOptions;
use crate::rig::sensors::SensorSpec;
use crate::signal::hysteresis::{analyse_trace, LoopOptions, LoopResult};
use crate::signal::Trace;
use rand::SeedableRng;
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Standard gravity, m/s².
const G: f64 = 9.80665;

/// A particle-rig scene (`kind = "particle-rig"`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleRigScene {
    /// Always `"particle-rig"`.
    pub kind: String,
    /// A title for the report.
    #[serde(default)]
    pub title: String,
    /// Default directory for the trace (overridden by `--out-dir`).
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    /// Shaker excitation.
    pub excitation: Excitation,
    /// The rig's mechanical parts.
    #[serde(default)]
    pub rig: RigSpec,
    /// The specimen(s) between the plates.
    pub specimen: SpecimenSpec,
    /// Sensors and data acquisition.
    #[serde(default)]
    pub sensors: SensorsSpec,
    /// How the analyst processes the trace (what they believe about the rig).
    #[serde(default)]
    pub analysis: AnalysisSpec,
    /// Thesis values to print beside the results (optional).
    #[serde(default)]
    pub reference: Option<Reference>,
}

/// Sinusoidal shaker excitation.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// Test frequency, Hz.
    pub frequency_hz: f64,
    /// Target plate displacement amplitude, m (the shaker amplitude is computed from the
    /// rig's linear transfer function). Give this or `shaker_amplitude_m`.
    #[serde(default)]
    pub plate_amplitude_m: Option<f64>,
    /// Shaker displacement amplitude, m, used as it is.
    #[serde(default)]
    pub shaker_amplitude_m: Option<f64>,
    /// Cycles over which the amplitude ramps up (default 3).
    #[serde(default = "d_ramp")]
    pub ramp_cycles: f64,
    /// Further cycles before recording starts (default 3).
    #[serde(default = "d_settle")]
    pub settle_cycles: f64,
    /// Cycles to analyse (default 10); the trace holds one cycle more, so that whole
    /// loops can start at the first upward crossing.
    #[serde(default = "d_cycles")]
    pub cycles: f64,
}
fn d_ramp() -> f64 {
    3.0
}
fn d_settle() -> f64 {
    3.0
}
fn d_cycles() -> f64 {
    10.0
}

/// The rig hardware (defaults: section 5.5.1).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// Moving mass (plate, stinger rod, accelerometer), kg. Default 0.070.
    #[serde(default = "d_mass")]
    pub moving_mass_kg: f64,
    /// Bias spring stiffness, N/m. Default 19 770.
    #[serde(default = "d_kbs")]
    pub bias_spring_n_per_m: f64,
    /// Static pre-compression of the specimens (total approach of the plates), m.
    /// Default 0.64e-3.
    #[serde(default = "d_pre")]
    pub precompression_m: f64,
    /// Axial stiffness of the stinger, N/m. Default 1.26e7 (2 mm steel rod, 50 mm long).
    #[serde(default = "d_kst")]
    pub stinger_stiffness_n_per_m: f64,
    /// Damping ratio of the plate-on-stinger mode. Default 0.05.
    #[serde(default = "d_zst")]
    pub stinger_damping_ratio: f64,
    /// Coulomb friction force on the plate guide, N. Default 0.
    #[serde(default)]
    pub rig_friction_n: f64,
    /// Include gravity on the plate (and spheres) in the static equilibrium. Default true.
    #[serde(default = "d_true")]
    pub gravity: bool,
}
fn d_mass() -> f64 {
    0.070
}
fn d_kbs() -> f64 {
    19_770.0
}
fn d_pre() -> f64 {
    0.64e-3
}
fn d_kst() -> f64 {
    1.26e7
}
fn d_zst() -> f64 {
    0.05
}
fn d_true() -> bool {
    true
}
impl Default for RigSpec {
    fn default() -> Self {
        Self {
            moving_mass_kg: d_mass(),
            bias_spring_n_per_m: d_kbs(),
            precompression_m: d_pre(),
            stinger_stiffness_n_per_m: d_kst(),
            stinger_damping_ratio: d_zst(),
            rig_friction_n: 0.0,
            gravity: true,
        }
    }
}

/// The specimen(s) between the plates, chosen by `model`.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SpecimenSpec {
    /// Kelvin–Voigt spheres, each a pair of identical contacts in series.
    KelvinVoigt {
        /// Number of spheres (default 3).
        #[serde(default = "d_count")]
        count: usize,
        /// Stiffness of one sphere between the plates (both contacts in series), N/m.
        stiffness_per_particle_n_per_m: f64,
        /// Loss factor at the test frequency.
        loss_factor: f64,
        /// Optional per-sphere stiffness multipliers (length = count).
        #[serde(default)]
        stiffness_scale: Option<Vec<f64>>,
        /// Sphere mass, kg; absent = massless spheres (quasi-static contacts).
        #[serde(default)]
        sphere_mass_kg: Option<f64>,
    },
    /// Viscoelastic Hertz spheres (eq 5-4 with a Kelvin–Voigt material).
    Hertz {
        /// Number of spheres (default 3).
        #[serde(default = "d_count")]
        count: usize,
        /// Sphere diameter, m (default 0.0151).
        #[serde(default = "d_diam")]
        diameter_m: f64,
        /// Young's modulus at the test frequency, Pa.
        youngs_modulus_pa: f64,
        /// Poisson's ratio (default 0.45).
        #[serde(default = "d_nu")]
        poisson_ratio: f64,
        /// Loss factor at the test frequency.
        loss_factor: f64,
        /// Sphere mass, kg; absent = massless.
        #[serde(default)]
        sphere_mass_kg: Option<f64>,
    },
    /// A hollow cylindrical validation specimen (Table 5.3), stiffness by eq 5-19.
    Cylinder {
        /// Length, m.
        length_m: f64,
        /// Inner diameter, m (0 for a solid cylinder).
        inner_diameter_m: f64,
        /// Outer diameter, m.
        outer_diameter_m: f64,
        /// Young's modulus, Pa.
        youngs_modulus_pa: f64,
        /// Loss factor at the test frequency.
        loss_factor: f64,
        /// Which lateral surfaces count as free in eq 5-19's shape factor
        /// (`"inner-and-outer"`, the default, or `"outer-only"`).
        #[serde(default)]
        free_area: FreeArea,
    },
}
fn d_count() -> usize {
    3
}
fn d_diam() -> f64 {
    0.0151
}
fn d_nu() -> f64 {
    0.45
}

/// Sensors and acquisition.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// Sample rate, Hz (default 5000, the Picoscope rate of section 5.5.1).
    #[serde(default = "d_fs")]
    pub sample_rate_hz: f64,
    /// Force transducer.
    #[serde(default = "default_sensor")]
    pub force: SensorSpec,
    /// Laser displacement probe.
    #[serde(default = "default_sensor")]
    pub disp: SensorSpec,
    /// Accelerometer.
    #[serde(default = "default_sensor")]
    pub accel: SensorSpec,
    /// Noise seed.
    #[serde(default = "d_seed")]
    pub seed: u64,
}
fn d_fs() -> f64 {
    5000.0
}
fn d_seed() -> u64 {
    1
}
/// The rig's default sensor: 0.5 % RMS noise and a 12-bit ADC at 1.25 × the peak.
pub fn default_sensor() -> SensorSpec {
    SensorSpec {
        noise_fraction: 0.005,
        adc_bits: Some(12),
        full_scale: None,
    }
}
impl Default for SensorsSpec {
    fn default() -> Self {
        Self {
            sample_rate_hz: d_fs(),
            force: default_sensor(),
            disp: default_sensor(),
            accel: default_sensor(),
            seed: d_seed(),
        }
    }
}

impl SensorsSpec {
    /// Ideal sensors (no noise, no quantisation) at the same rate and seed.
    pub fn ideal(&self) -> Self {
        Self {
            force: SensorSpec::ideal(),
            disp: SensorSpec::ideal(),
            accel: SensorSpec::ideal(),
            ..self.clone()
        }
    }
}

/// What the analyst believes about the rig when applying eq 5-18.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Moving mass used in eq 5-18, kg (default: the rig's true mass).
    #[serde(default)]
    pub moving_mass_kg: Option<f64>,
    /// Bias spring stiffness used in eq 5-18, N/m (default: the rig's true value).
    #[serde(default)]
    pub bias_spring_n_per_m: Option<f64>,
    /// Rig-friction offset subtracted from every loss factor (the thesis uses 0.034).
    #[serde(default)]
    pub loss_factor_offset: f64,
}

/// Thesis values printed beside the results.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Where the values come from (e.g. "Table 5.4 row 2").
    #[serde(default)]
    pub source: String,
    /// Total stiffness of all specimens (Table 5.4 average), N/m.
    #[serde(default)]
    pub total_stiffness_n_per_m: Option<f64>,
    /// Minimum and maximum of Table 5.4's cycle-to-cycle range, N/m.
    #[serde(default)]
    pub total_stiffness_range_n_per_m: Option<[f64; 2]>,
    /// Per-particle stiffness quoted by the thesis (9.7 N/mm at 44 Hz), N/m.
    #[serde(default)]
    pub stiffness_per_particle_n_per_m: Option<f64>,
    /// Eq 5-9 average stiffness quoted by the thesis (6.5 N/mm at 44 Hz), N/m.
    #[serde(default)]
    pub average_stiffness_eq_5_9_n_per_m: Option<f64>,
    /// Loss factor reported by the thesis.
    #[serde(default)]
    pub loss_factor: Option<f64>,
    /// Stiffness the thesis predicted with eq 5-19 (Table 5.3), N/m.
    #[serde(default)]
    pub predicted_stiffness_n_per_m: Option<f64>,
    /// Stiffness the thesis measured in the rig (Table 5.3), N/m.
    #[serde(default)]
    pub rig_stiffness_n_per_m: Option<f64>,
    /// Loss factor the thesis measured in the rig (Table 5.3, before the 0.034 offset).
    #[serde(default)]
    pub rig_loss_factor: Option<f64>,
}

impl ParticleRigScene {
    /// Parse a scene from TOML text (`path` is used in error messages) and validate it.
    pub fn from_toml_str(path: &Path, text: &str) -> Result<Self> {
        let s: Self = crate::rig::scene::from_toml(path, text)?;
        s.validate(path)?;
        Ok(s)
    }

    /// Read, parse and validate a scene file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::io::read_to_string(path)?;
        Self::from_toml_str(path, &text)
    }

    /// Check every number a user can get wrong; errors name the file and the field.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let bad = |field: &str, msg: String| -> Error {
            let line = None::<usize>;
            let mut e = InputError::new(path, msg).field(field);
            if let Some(l) = line {
                e = e.at_line(l);
            }
            e.into()
        };
        let pos = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(
                    field,
                    format!("must be a positive finite number, got {v}"),
                ))
            }
        };
        let nonneg = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be a finite number ≥ 0, got {v}")))
            }
        };
        if self.kind != "particle-rig" {
            return Err(bad(
                "kind",
                format!("expected \"particle-rig\", got \"{}\"", self.kind),
            ));
        }
        let e = &self.excitation;
        pos("excitation.frequency_hz", e.frequency_hz)?;
        match (e.plate_amplitude_m, e.shaker_amplitude_m) {
            (Some(a), None) => pos("excitation.plate_amplitude_m", a)?,
            (None, Some(a)) => pos("excitation.shaker_amplitude_m", a)?,
            _ => {
                return Err(bad(
                    "excitation.plate_amplitude_m",
                    "give exactly one of plate_amplitude_m and shaker_amplitude_m".into(),
                ))
            }
        }
        nonneg("excitation.ramp_cycles", e.ramp_cycles)?;
        nonneg("excitation.settle_cycles", e.settle_cycles)?;
        if !(e.cycles.is_finite() && e.cycles >= 2.0 && e.cycles <= 1e5) {
            return Err(bad(
                "excitation.cycles",
                format!(
                    "must be between 2 and 1e5 recorded cycles, got {}",
                    e.cycles
                ),
            ));
        }
        let r = &self.rig;
        pos("rig.moving_mass_kg", r.moving_mass_kg)?;
        nonneg("rig.bias_spring_n_per_m", r.bias_spring_n_per_m)?;
        pos("rig.precompression_m", r.precompression_m)?;
        pos("rig.stinger_stiffness_n_per_m", r.stinger_stiffness_n_per_m)?;
        nonneg("rig.stinger_damping_ratio", r.stinger_damping_ratio)?;
        nonneg("rig.rig_friction_n", r.rig_friction_n)?;
        let s = &self.sensors;
        pos("sensors.sample_rate_hz", s.sample_rate_hz)?;
        if s.sample_rate_hz < 4.0 * e.frequency_hz {
            return Err(bad(
                "sensors.sample_rate_hz",
                format!(
                    "{} Hz gives fewer than 4 samples per cycle at {} Hz",
                    s.sample_rate_hz, e.frequency_hz
                ),
            ));
        }
        let samples = (e.cycles + 1.0) / e.frequency_hz * s.sample_rate_hz;
        if samples > 2e7 {
            return Err(bad(
                "excitation.cycles",
                format!("the trace would hold {samples:.3e} samples (limit 2e7)"),
            ));
        }
        for (name, sp) in [("force", &s.force), ("disp", &s.disp), ("accel", &s.accel)] {
            nonneg(&format!("sensors.{name}.noise_fraction"), sp.noise_fraction)?;
            if let Some(b) = sp.adc_bits {
                if !(2..=32).contains(&b) {
                    return Err(bad(
                        &format!("sensors.{name}.adc_bits"),
                        format!("must be between 2 and 32, got {b}"),
                    ));
                }
            }
            if let Some(fs) = sp.full_scale {
                pos(&format!("sensors.{name}.full_scale"), fs)?;
            }
        }
        if let Some(m) = self.analysis.moving_mass_kg {
            nonneg("analysis.moving_mass_kg", m)?;
        }
        if let Some(k) = self.analysis.bias_spring_n_per_m {
            nonneg("analysis.bias_spring_n_per_m", k)?;
        }
        if !self.analysis.loss_factor_offset.is_finite() {
            return Err(bad("analysis.loss_factor_offset", "must be finite".into()));
        }
        match &self.specimen {
            SpecimenSpec::KelvinVoigt {
                count,
                stiffness_per_particle_n_per_m,
                loss_factor,
                stiffness_scale,
                sphere_mass_kg,
            } => {
                if *count == 0 || *count > 1000 {
                    return Err(bad(
                        "specimen.count",
                        format!("must be 1..1000, got {count}"),
                    ));
                }
                pos(
                    "specimen.stiffness_per_particle_n_per_m",
                    *stiffness_per_particle_n_per_m,
                )?;
                nonneg("specimen.loss_factor", *loss_factor)?;
                if let Some(sc) = stiffness_scale {
                    if sc.len() != *count {
                        return Err(bad(
                            "specimen.stiffness_scale",
                            format!("has {} entries but count is {count}", sc.len()),
                        ));
                    }
                    for v in sc {
                        pos("specimen.stiffness_scale", *v)?;
                    }
                }
                if let Some(m) = sphere_mass_kg {
                    pos("specimen.sphere_mass_kg", *m)?;
                }
            }
            SpecimenSpec::Hertz {
                count,
                diameter_m,
                youngs_modulus_pa,
                poisson_ratio,
                loss_factor,
                sphere_mass_kg,
            } => {
                if *count == 0 || *count > 1000 {
                    return Err(bad(
                        "specimen.count",
                        format!("must be 1..1000, got {count}"),
                    ));
                }
                pos("specimen.diameter_m", *diameter_m)?;
                pos("specimen.youngs_modulus_pa", *youngs_modulus_pa)?;
                if !(poisson_ratio.is_finite() && *poisson_ratio > -1.0 && *poisson_ratio < 0.5) {
                    return Err(bad(
                        "specimen.poisson_ratio",
                        format!("must lie in (−1, 0.5), got {poisson_ratio}"),
                    ));
                }
                nonneg("specimen.loss_factor", *loss_factor)?;
                if let Some(m) = sphere_mass_kg {
                    pos("specimen.sphere_mass_kg", *m)?;
                }
                if r.precompression_m >= *diameter_m * 0.25 {
                    return Err(bad(
                        "rig.precompression_m",
                        format!(
                            "{} m is beyond Hertz's small-strain range for a {} m sphere",
                            r.precompression_m, diameter_m
                        ),
                    ));
                }
            }
            SpecimenSpec::Cylinder {
                length_m,
                inner_diameter_m,
                outer_diameter_m,
                youngs_modulus_pa,
                loss_factor,
                ..
            } => {
                pos("specimen.length_m", *length_m)?;
                nonneg("specimen.inner_diameter_m", *inner_diameter_m)?;
                pos("specimen.outer_diameter_m", *outer_diameter_m)?;
                if inner_diameter_m >= outer_diameter_m {
                    return Err(bad(
                        "specimen.inner_diameter_m",
                        "must be smaller than outer_diameter_m".into(),
                    ));
                }
                pos("specimen.youngs_modulus_pa", *youngs_modulus_pa)?;
                nonneg("specimen.loss_factor", *loss_factor)?;
                if r.precompression_m >= *length_m * 0.5 {
                    return Err(bad(
                        "rig.precompression_m",
                        "must be well below the specimen length".into(),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A contact (or specimen) law: force from approach and approach rate, never tensile.
#[derive(Debug, Clone, Copy)]
enum Law {
    /// `k δ + c δ̇`, clamped at zero.
    Linear { k: f64, c: f64 },
    /// `K (δ^{3/2} + τ · 3/2 δ^{1/2} δ̇)`, clamped at zero, zero for δ ≤ 0.
    Hertz { kh: f64, tau: f64 },
}

impl Law {
    fn force(&self, d: f64, dd: f64) -> f64 {
        match *self {
            Law::Linear { k, c } => (k * d + c * dd).max(0.0),
            Law::Hertz { kh, tau } => {
                if d <= 0.0 {
                    0.0
                } else {
                    let r = d.sqrt();
                    (kh * (d * r + tau * 1.5 * r * dd)).max(0.0)
                }
            }
        }
    }
    fn elastic(&self, d: f64) -> f64 {
        self.force(d, 0.0)
    }
    /// Tangent stiffness at approach d.
    fn tangent(&self, d: f64) -> f64 {
        match *self {
            Law::Linear { k, .. } => k,
            Law::Hertz { kh, .. } => 1.5 * kh * d.max(0.0).sqrt(),
        }
    }
    /// Small-amplitude damping coefficient at approach d.
    fn damping(&self, d: f64) -> f64 {
        match *self {
            Law::Linear { c, .. } => c,
            Law::Hertz { kh, tau } => 1.5 * kh * tau * d.max(0.0).sqrt(),
        }
    }
}

/// One element between the plates.
#[derive(Debug, Clone, Copy)]
enum Element {
    /// A sphere with identical upper and lower contacts; `mass` None = massless.
    Sphere { law: Law, mass: Option<f64> },
    /// A specimen acting directly between the plates.
    Direct { law: Law },
}

/// The assembled rig, ready to integrate.
#[derive(Debug, Clone)]
struct Model {
    m: f64,
    kbs: f64,
    kst: f64,
    cst: f64,
    z0: f64,
    /// Static sphere-centre displacements (massive spheres only; else 0).
    y0: Vec<f64>,
    fb0: f64,
    weight: f64,
    friction: f64,
    v_reg: f64,
    elements: Vec<Element>,
    omega: f64,
    shaker_amp: f64,
    t_ramp: f64,
    g: f64,
}

/// The stiffness and loss factor each specimen was given, as the rig built it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Given {
    /// Mean stiffness of one specimen between the plates (contacts in series), N/m.
    pub stiffness_per_particle_n_per_m: f64,
    /// Sum over all specimens, N/m.
    pub total_stiffness_n_per_m: f64,
    /// Loss factor at the test frequency.
    pub loss_factor: f64,
    /// Number of specimens.
    pub count: usize,
    /// True for spheres (eq 5-9 average applies), false for a cylinder.
    pub spheres: bool,
    /// Eq 5-19 shape factor (cylinder only).
    pub shape_factor: Option<f64>,
}

/// The simulated, sensed trace of one run and what went into it.
#[derive(Debug, Clone)]
pub struct RigTrace {
    /// The bench-format trace: `time_s, force_n, disp_m, accel_m_s2`.
    pub trace: Trace,
    /// The true (noise-free) corrected specimen force of eq 5-18 at the samples, N
    /// (cross-check only; the analyser never sees it).
    pub true_specimen_force_n: Vec<f64>,
    /// Shaker displacement amplitude used, m.
    pub shaker_amplitude_m: f64,
    /// Bias-spring preload holding the pre-compression, N.
    pub bias_preload_n: f64,
    /// Integration time step, s.
    pub dt_s: f64,
    /// What the specimens were given.
    pub given: Given,
}

fn build(scene: &ParticleRigScene) -> Result<(Model, Given)> {
    let r = &scene.rig;
    let omega = 2.0 * PI * scene.excitation.frequency_hz;
    let g = if r.gravity { G } else { 0.0 };
    let z0 = r.precompression_m;
    let (elements, given): (Vec<Element>, Given) = match &scene.specimen {
        SpecimenSpec::KelvinVoigt {
            count,
            stiffness_per_particle_n_per_m: kp,
            loss_factor: eta,
            stiffness_scale,
            sphere_mass_kg,
        } => {
            let scales = stiffness_scale.clone().unwrap_or_else(|| vec![1.0; *count]);
            let els: Vec<Element> = scales
                .iter()
                .map(|s| {
                    // two identical contacts in series: k_p = k_c / 2 (eq 6-19)
                    let kc = 2.0 * kp * s;
                    Element::Sphere {
                        law: Law::Linear {
                            k: kc,
                            c: eta * kc / omega,
                        },
                        mass: *sphere_mass_kg,
                    }
                })
                .collect();
            let total: f64 = scales.iter().map(|s| kp * s).sum();
            (
                els,
                Given {
                    stiffness_per_particle_n_per_m: total / *count as f64,
                    total_stiffness_n_per_m: total,
                    loss_factor: *eta,
                    count: *count,
                    spheres: true,
                    shape_factor: None,
                },
            )
        }
        SpecimenSpec::Hertz {
            count,
            diameter_m,
            youngs_modulus_pa,
            poisson_ratio,
            loss_factor: eta,
            sphere_mass_kg,
        } => {
            // eq 5-5 with rigid plates, eq 5-6 with a flat plate (R2 → ∞)
            let h = Hertz::sphere_plate(
                diameter_m / 2.0,
                *youngs_modulus_pa,
                *poisson_ratio,
                f64::INFINITY,
                0.0,
            )?;
            let kh = 4.0 / 3.0 * h.e_star_pa * h.r_star_m.sqrt(); // eq 5-4
            let law = Law::Hertz {
                kh,
                tau: eta / omega,
            };
            // each contact at half the approach (massless, symmetric): the contact tangent
            // stiffness 2E*a, two contacts in series (eq 6-19) → half of it.
            let kp = series(h.tangent_stiffness(z0 / 2.0), h.tangent_stiffness(z0 / 2.0));
            (
                vec![
                    Element::Sphere {
                        law,
                        mass: *sphere_mass_kg
                    };
                    *count
                ],
                Given {
                    stiffness_per_particle_n_per_m: kp,
                    total_stiffness_n_per_m: kp * *count as f64,
                    loss_factor: *eta,
                    count: *count,
                    spheres: true,
                    shape_factor: None,
                },
            )
        }
        SpecimenSpec::Cylinder {
            length_m,
            inner_diameter_m,
            outer_diameter_m,
            youngs_modulus_pa,
            loss_factor: eta,
            free_area,
        } => {
            // eq 5-19 through the contact module
            let cyl = Cylinder::new(*length_m, *inner_diameter_m, *outer_diameter_m)?;
            let k = cyl.stiffness(*youngs_modulus_pa, *free_area);
            let s = cyl.shape_factor(*free_area);
            (
                vec![Element::Direct {
                    law: Law::Linear {
                        k,
                        c: eta * k / omega,
                    },
                }],
                Given {
                    stiffness_per_particle_n_per_m: k,
                    total_stiffness_n_per_m: k,
                    loss_factor: *eta,
                    count: 1,
                    spheres: false,
                    shape_factor: Some(s),
                },
            )
        }
    };
    // Static equilibrium at the pre-compression: sphere centres (massive spheres carry
    // their weight on the lower contact), then the bias preload.
    let mut y0 = Vec::with_capacity(elements.len());
    let mut static_force = 0.0;
    for el in &elements {
        match *el {
            Element::Sphere { law, mass } => {
                let ms = mass.unwrap_or(0.0);
                // f(z0 − y) + ms g = f(y), y in [0, z0 + …]; bisection on the monotone residual
                let res = |y: f64| law.elastic(z0 - y) + ms * g - law.elastic(y);
                let (mut lo, mut hi) = (0.0, z0);
                while res(hi) > 0.0 && hi < 1.0 {
                    hi *= 2.0;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if res(mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let y = 0.5 * (lo + hi);
                y0.push(if mass.is_some() { y } else { z0 / 2.0 });
                static_force += law.elastic(z0 - y);
            }
            Element::Direct { law } => {
                y0.push(0.0);
                static_force += law.elastic(z0);
            }
        }
    }
    let weight = r.moving_mass_kg * g;
    let fb0 = static_force - weight;
    if fb0 < 0.0 {
        return Err(Error::Invalid(format!(
            "the plate's weight ({weight:.4} N) alone compresses the specimens beyond the \
             requested pre-compression ({z0} m, {static_force:.4} N): the bias spring cannot pull"
        )));
    }
    let m = r.moving_mass_kg;
    let kst = r.stinger_stiffness_n_per_m;
    let cst = 2.0 * r.stinger_damping_ratio * (kst * m).sqrt();
    // Linearised specimen stiffness and damping for the transfer function.
    let (mut kt, mut ct) = (0.0, 0.0);
    for el in &elements {
        match *el {
            Element::Sphere { law, .. } => {
                kt += law.tangent(z0 / 2.0) / 2.0;
                ct += law.damping(z0 / 2.0) / 2.0;
            }
            Element::Direct { law } => {
                kt += law.tangent(z0);
                ct += law.damping(z0);
            }
        }
    }
    let ex = &scene.excitation;
    // plate/shaker = (k_st + iωc_st) / (k_st + iωc_st + k_t + k_bs − mω² + iωc_t)
    let (nr, ni) = (kst, omega * cst);
    let (dr, di) = (
        kst + kt + r.bias_spring_n_per_m - m * omega * omega,
        omega * (cst + ct),
    );
    let ratio = ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt();
    let shaker_amp = match (ex.plate_amplitude_m, ex.shaker_amplitude_m) {
        (Some(x), _) => x / ratio,
        (None, Some(a)) => a,
        (None, None) => unreachable!("validated"),
    };
    let plate_amp = shaker_amp * ratio;
    Ok((
        Model {
            m,
            kbs: r.bias_spring_n_per_m,
            kst,
            cst,
            z0,
            y0,
            fb0,
            weight,
            friction: r.rig_friction_n,
            v_reg: 0.01 * omega * plate_amp,
            elements,
            omega,
            shaker_amp,
            t_ramp: ex.ramp_cycles / ex.frequency_hz,
            g,
        },
        given,
    ))
}

impl Model {
    /// Shaker displacement and velocity at time t.
    fn shaker(&self, t: f64) -> (f64, f64) {
        let w = self.omega;
        let (s, c) = (w * t).sin_cos();
        if t < self.t_ramp {
            let a = PI / (2.0 * self.t_ramp);
            let r = (a * t).sin().powi(2);
            let dr = a * (2.0 * a * t).sin();
            (
                self.shaker_amp * r * s,
                self.shaker_amp * (dr * s + r * w * c),
            )
        } else {
            (self.shaker_amp * s, self.shaker_amp * w * c)
        }
    }

    /// Highest angular frequency of the linearised system (for the time step).
    fn omega_max(&self) -> f64 {
        let mut k = self.kst + self.kbs;
        let mut w2: f64 = 0.0;
        for el in &self.elements {
            match *el {
                Element::Sphere { law, mass } => {
                    let kc = law.tangent(self.z0 / 2.0).max(law.tangent(self.z0));
                    k += kc / 2.0;
                    if let Some(ms) = mass {
                        w2 = w2.max(2.0 * kc / ms);
                        let cc = law.damping(self.z0);
                        w2 = w2.max((2.0 * cc / ms).powi(2));
                    }
                }
                Element::Direct { law } => k += law.tangent(self.z0),
            }
        }
        w2 = w2.max(k / self.m);
        if self.friction > 0.0 && self.v_reg > 0.0 {
            w2 = w2.max((self.friction / self.v_reg / self.m).powi(2));
        }
        w2.sqrt().max(self.omega)
    }

    /// State layout: [z, ż, y_1, ẏ_1, …] (sphere DOFs only for massive spheres, in order).
    fn initial_state(&self) -> Vec<f64> {
        let mut s = vec![self.z0, 0.0];
        for (el, y) in self.elements.iter().zip(&self.y0) {
            if let Element::Sphere { mass: Some(_), .. } = el {
                s.push(*y);
                s.push(0.0);
            }
        }
        s
    }

    /// Specimen force on the plate and the derivative of the state.
    /// Returns (Σ f on plate, transducer force).
    fn deriv(&self, t: f64, s: &[f64], ds: &mut [f64]) -> (f64, f64) {
        let (z, v) = (s[0], s[1]);
        let x = z - self.z0;
        let (xs, vs) = self.shaker(t);
        let fft = self.kst * (xs - x) + self.cst * (vs - v);
        let mut fsum = 0.0;
        let mut k = 2;
        for el in &self.elements {
            match *el {
                Element::Sphere { law, mass: None } => {
                    fsum += law.force(z / 2.0, v / 2.0);
                }
                Element::Sphere {
                    law,
                    mass: Some(ms),
                } => {
                    let (y, vy) = (s[k], s[k + 1]);
                    let fu = law.force(z - y, v - vy);
                    let fl = law.force(y, vy);
                    fsum += fu;
                    ds[k] = vy;
                    ds[k + 1] = (fu - fl) / ms + self.g;
                    k += 2;
                }
                Element::Direct { law } => fsum += law.force(z, v),
            }
        }
        let ffr = if self.friction > 0.0 {
            self.friction * (v / self.v_reg).tanh()
        } else {
            0.0
        };
        ds[0] = v;
        ds[1] = (self.fb0 - self.kbs * x + self.weight + fft - fsum - ffr) / self.m;
        (fsum, fft)
    }
}

/// Simulate the rig and sense it: the bench-format trace of the recorded cycles.
///
/// `substep_factor` multiplies the automatically chosen number of integration sub-steps
/// per sample (1 = normal, 2 = the time-step halving run).
pub fn simulate(
    scene: &ParticleRigScene,
    sensors: &SensorsSpec,
    substep_factor: usize,
) -> Result<RigTrace> {
    let (model, given) = build(scene)?;
    let ex = &scene.excitation;
    let fs = sensors.sample_rate_hz;
    let wmax = model.omega_max();
    let base = ((wmax / fs) / 0.2).ceil().max(1.0) as usize;
    let sub = base * substep_factor.max(1);
    let dt = 1.0 / (fs * sub as f64);
    let t_start = (ex.ramp_cycles + ex.settle_cycles) / ex.frequency_hz;
    let n_skip = (t_start * fs).ceil() as usize;
    // one cycle more than asked: the analyser starts at the first upward crossing, so it
    // then finds `cycles` whole loops whatever the phase at the start of the record
    let n_rec = ((ex.cycles + 1.0) / ex.frequency_hz * fs).floor() as usize + 1;
    let total_steps = (n_skip + n_rec) as f64 * sub as f64;
    if total_steps > 5e8 {
        return Err(Error::Invalid(format!(
            "the run needs {total_steps:.3e} integration steps (limit 5e8): the stiffest \
             mode ({wmax:.4e} rad/s) is far above the sample rate"
        )));
    }
    let n = model.initial_state().len();
    let mut s = model.initial_state();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut time = Vec::with_capacity(n_rec);
    let mut force = Vec::with_capacity(n_rec);
    let mut disp = Vec::with_capacity(n_rec);
    let mut accel = Vec::with_capacity(n_rec);
    let mut truef = Vec::with_capacity(n_rec);
    let static_sum: f64 = model.fb0 + model.weight;
    for i in 0..(n_skip + n_rec) {
        let t0 = i as f64 / fs;
        if i >= n_skip {
            let (fsum, fft) = model.deriv(t0, &s, &mut k1);
            if !(s.iter().all(|v| v.is_finite()) && fsum.is_finite()) {
                return Err(Error::Simulation {
                    time_s: t0,
                    particle: None,
                    message: "non-finite plate state".into(),
                });
            }
            time.push((i - n_skip) as f64 / fs);
            force.push(fft);
            disp.push(s[0] - model.z0);
            accel.push(k1[1]);
            let ffr = if model.friction > 0.0 {
                model.friction * (s[1] / model.v_reg).tanh()
            } else {
                0.0
            };
            truef.push(fsum - static_sum + ffr);
        }
        if i + 1 == n_skip + n_rec {
            break;
        }
        for j in 0..sub {
            let t = t0 + j as f64 * dt;
            model.deriv(t, &s, &mut k1);
            for q in 0..n {
                tmp[q] = s[q] + 0.5 * dt * k1[q];
            }
            model.deriv(t + 0.5 * dt, &tmp, &mut k2);
            for q in 0..n {
                tmp[q] = s[q] + 0.5 * dt * k2[q];
            }
            model.deriv(t + 0.5 * dt, &tmp, &mut k3);
            for q in 0..n {
                tmp[q] = s[q] + dt * k3[q];
            }
            model.deriv(t + dt, &tmp, &mut k4);
            for q in 0..n {
                s[q] += dt / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
            }
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(sensors.seed);
    sensors.force.apply(&mut force, &mut rng);
    sensors.disp.apply(&mut disp, &mut rng);
    sensors.accel.apply(&mut accel, &mut rng);
    let mut trace = Trace::new(time);
    trace.set_channel("force_n", force)?;
    trace.set_channel("disp_m", disp)?;
    trace.set_channel("accel_m_s2", accel)?;
    Ok(RigTrace {
        trace,
        true_specimen_force_n: truef,
        shaker_amplitude_m: model.shaker_amp,
        bias_preload_n: model.fb0,
        dt_s: dt,
        given,
    })
}

/// One analysed measurement: the trace and what the loop analyser made of it.
#[derive(Debug, Clone)]
pub struct Measurement {
    /// The simulated, sensed trace.
    pub rig: RigTrace,
    /// The loop analyser's result on that trace.
    pub result: LoopResult,
}

/// A full run: the measurement plus the two error-estimate reruns.
#[derive(Debug, Clone)]
pub struct RigRun {
    /// The measurement at the scene's settings.
    pub main: Measurement,
    /// The same at half the integration time step (same noise realisation).
    pub halved_dt: Measurement,
    /// The same at twice the sample rate.
    pub doubled_rate: Measurement,
    /// Wall-clock time of all three runs, s.
    pub run_time_s: f64,
}

impl RigRun {
    /// Relative change of the per-particle stiffness under time-step halving.
    pub fn stiffness_dt_error(&self) -> f64 {
        rel(
            self.halved_dt.result.stiffness_per_particle_n_per_m,
            self.main.result.stiffness_per_particle_n_per_m,
        )
    }
    /// Relative change of the per-particle stiffness under sample-rate doubling.
    pub fn stiffness_rate_error(&self) -> f64 {
        rel(
            self.doubled_rate.result.stiffness_per_particle_n_per_m,
            self.main.result.stiffness_per_particle_n_per_m,
        )
    }
    /// Absolute change of the loss factor under time-step halving.
    pub fn loss_dt_error(&self) -> f64 {
        (self.halved_dt.result.loss_factor.mean - self.main.result.loss_factor.mean).abs()
    }
    /// Absolute change of the loss factor under sample-rate doubling.
    pub fn loss_rate_error(&self) -> f64 {
        (self.doubled_rate.result.loss_factor.mean - self.main.result.loss_factor.mean).abs()
    }
    /// Combined uncertainty of the per-particle stiffness, N/m: the analyser's 95 %
    /// cycle-to-cycle uncertainty, time-step and sample-rate differences in quadrature.
    pub fn stiffness_uncertainty(&self) -> f64 {
        let r = &self.main.result;
        let k = r.stiffness_per_particle_n_per_m;
        let cyc = r.stiffness_n_per_m.uncertainty / r.particles.max(1) as f64;
        (cyc.powi(2)
            + (k * self.stiffness_dt_error()).powi(2)
            + (k * self.stiffness_rate_error()).powi(2))
        .sqrt()
    }
    /// Combined uncertainty of the loss factor (as for the stiffness).
    pub fn loss_uncertainty(&self) -> f64 {
        let r = &self.main.result;
        (r.loss_factor.uncertainty.powi(2)
            + self.loss_dt_error().powi(2)
            + self.loss_rate_error().powi(2))
        .sqrt()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        (a - b).abs()
    } else {
        ((a - b) / b).abs()
    }
}

/// The loop-analyser settings an analyst would use on this rig (eq 5-18 constants, the
/// number of particles, the loss offset, the known drive frequency).
pub fn loop_options(scene: &ParticleRigScene, given: &Given) -> LoopOptions {
    LoopOptions {
        bias_stiffness_n_per_m: scene
            .analysis
            .bias_spring_n_per_m
            .unwrap_or(scene.rig.bias_spring_n_per_m),
        moving_mass_kg: scene
            .analysis
            .moving_mass_kg
            .unwrap_or(scene.rig.moving_mass_kg),
        particles: given.count,
        loss_offset: scene.analysis.loss_factor_offset,
        frequency_hz: Some(scene.excitation.frequency_hz),
        skip_cycles: 0,
    }
}

/// Simulate with the given sensors and hand the trace to the loop analyser.
pub fn measure(
    scene: &ParticleRigScene,
    sensors: &SensorsSpec,
    substep_factor: usize,
) -> Result<Measurement> {
    let rig = simulate(scene, sensors, substep_factor)?;
    let opts = loop_options(scene, &rig.given);
    let result = analyse_trace(&rig.trace, Path::new("<particle-rig trace>"), &opts)?;
    Ok(Measurement { rig, result })
}

/// Run the scene with its sensors, plus the time-step-halving and sample-rate-doubling
/// reruns that give the error estimate.
pub fn run(scene: &ParticleRigScene, sensors: &SensorsSpec) -> Result<RigRun> {
    let sw = Stopwatch::start();
    let main = measure(scene, sensors, 1)?;
    let halved_dt = measure(scene, sensors, 2)?;
    let doubled = SensorsSpec {
        sample_rate_hz: 2.0 * sensors.sample_rate_hz,
        ..sensors.clone()
    };
    let doubled_rate = measure(scene, &doubled, 1)?;
    Ok(RigRun {
        main,
        halved_dt,
        doubled_rate,
        run_time_s: sw.seconds(),
    })
}

/// `grainrig run` for a particle-rig scene: simulate, analyse, write the trace and figures
/// if asked, and build the report.
pub fn run_scene(path: &Path, text: &str, opts: &RunOptions) -> Result<Report> {
    let scene = ParticleRigScene::from_toml_str(path, text)?;
    let rr = run(&scene, &scene.sensors)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "particle-rig".into());
    let out_dir = opts.out_dir.clone().or_else(|| scene.output_dir.clone());
    let mut written = Vec::new();
    if let Some(dir) = &out_dir {
        let p = dir.join(format!("{stem}.csv"));
        rr.main.rig.trace.write_csv(&p)?;
        written.push(p);
    }
    if let Some(p) = opts.plot_path(&format!("{stem}-loop")) {
        plot_loop(&p, &scene, &rr.main)?;
        written.push(p);
    }
    if let Some(p) = opts.plot_path(&format!("{stem}-force-terms")) {
        plot_force_terms(&p, &scene, &rr.main)?;
        written.push(p);
    }
    Ok(report(&scene, &rr, &written))
}

fn report(scene: &ParticleRigScene, rr: &RigRun, written: &[PathBuf]) -> Report {
    let r = &rr.main.result;
    let g = &rr.main.rig.given;
    let title = if scene.title.is_empty() {
        "particle stiffness rig (section 5.5.1)".to_string()
    } else {
        format!("particle stiffness rig (section 5.5.1): {}", scene.title)
    };
    let mut rep = Report::new(title);
    let kpp = r.stiffness_per_particle_n_per_m;
    rep.num_pm(
        "stiffness_per_particle_n_per_m",
        "stiffness per particle (measured)",
        kpp,
        rr.stiffness_uncertainty(),
        "N/m",
    );
    rep.num(
        "configured_stiffness_per_particle_n_per_m",
        "stiffness per particle (given)",
        g.stiffness_per_particle_n_per_m,
        "N/m",
    );
    let kerr = (kpp - g.stiffness_per_particle_n_per_m) / g.stiffness_per_particle_n_per_m;
    rep.num(
        "stiffness_error_fraction",
        "  measured − given, relative",
        kerr,
        "",
    );
    if let Some(v) = scene
        .reference
        .as_ref()
        .and_then(|x| x.stiffness_per_particle_n_per_m)
    {
        rep.num(
            "thesis_stiffness_per_particle_n_per_m",
            "  thesis per-particle stiffness",
            v,
            "N/m",
        );
    }
    rep.num(
        "total_stiffness_n_per_m",
        &format!("total stiffness ({} in parallel)", g.count),
        r.stiffness_n_per_m.mean,
        "N/m",
    )
    .note_last(format!(
        "cycles min {} / max {}",
        crate::report::fmt_num(r.stiffness_n_per_m.min),
        crate::report::fmt_num(r.stiffness_n_per_m.max)
    ));
    if let Some(refr) = &scene.reference {
        if let Some(v) = refr.total_stiffness_n_per_m {
            rep.num(
                "thesis_total_stiffness_n_per_m",
                "  thesis total stiffness",
                v,
                "N/m",
            );
            if let Some([lo, hi]) = refr.total_stiffness_range_n_per_m {
                rep.note_last(format!(
                    "thesis min {} / max {}",
                    crate::report::fmt_num(lo),
                    crate::report::fmt_num(hi)
                ));
            }
        }
        if let Some(v) = refr.predicted_stiffness_n_per_m {
            rep.num(
                "thesis_predicted_stiffness_n_per_m",
                "  thesis eq 5-19 prediction",
                v,
                "N/m",
            );
        }
        if let Some(v) = refr.rig_stiffness_n_per_m {
            rep.num(
                "thesis_rig_stiffness_n_per_m",
                "  thesis rig measurement",
                v,
                "N/m",
            );
        }
    }
    if let Some(s) = g.shape_factor {
        rep.num("shape_factor", "eq 5-19 shape factor S", s, "");
        if let Some(v) = scene
            .reference
            .as_ref()
            .and_then(|x| x.predicted_stiffness_n_per_m)
        {
            rep.line(format!(
                "eq 5-19 from the specimen's dimensions and modulus gives {} N/m, {} × the \
                 thesis's predicted {} N/m",
                crate::report::fmt_num(g.stiffness_per_particle_n_per_m),
                crate::report::fmt_num(g.stiffness_per_particle_n_per_m / v),
                crate::report::fmt_num(v)
            ));
        }
    }
    if g.spheres {
        rep.num(
            "average_stiffness_eq_5_9_n_per_m",
            "eq 5-9 average stiffness (2/3)",
            r.average_stiffness_per_particle_n_per_m,
            "N/m",
        );
        if let Some(v) = scene
            .reference
            .as_ref()
            .and_then(|x| x.average_stiffness_eq_5_9_n_per_m)
        {
            rep.num(
                "thesis_average_stiffness_eq_5_9_n_per_m",
                "  thesis eq 5-9 average",
                v,
                "N/m",
            );
        }
    }
    rep.num_pm(
        "loss_factor",
        "loss factor (measured)",
        r.loss_factor.mean,
        rr.loss_uncertainty(),
        "",
    )
    .note_last(format!(
        "cycles min {} / max {}",
        crate::report::fmt_num(r.loss_factor.min),
        crate::report::fmt_num(r.loss_factor.max)
    ));
    rep.num(
        "configured_loss_factor",
        "loss factor (given)",
        g.loss_factor,
        "",
    );
    if r.loss_offset != 0.0 {
        rep.num(
            "loss_factor_raw",
            "  before the rig-friction offset",
            r.loss_factor_raw,
            "",
        );
        rep.num(
            "loss_factor_offset",
            "  offset subtracted",
            r.loss_offset,
            "",
        );
    }
    if let Some(refr) = &scene.reference {
        if let Some(v) = refr.loss_factor {
            rep.num("thesis_loss_factor", "  thesis loss factor", v, "");
        }
        if let Some(v) = refr.rig_loss_factor {
            rep.num("thesis_rig_loss_factor", "  thesis rig loss factor", v, "");
        }
    }
    rep.num(
        "energy_per_cycle_j",
        "energy per cycle",
        r.energy_per_cycle_j.mean,
        "J",
    );
    rep.num(
        "displacement_amplitude_m",
        "plate displacement amplitude",
        r.displacement_amplitude_m,
        "m",
    );
    rep.num("frequency_hz", "frequency", r.frequency_hz, "Hz");
    rep.num("cycles", "cycles analysed", r.cycles as f64, "");
    rep.num(
        "bias_preload_n",
        "bias-spring preload",
        rr.main.rig.bias_preload_n,
        "N",
    );
    rep.num(
        "shaker_amplitude_m",
        "shaker amplitude",
        rr.main.rig.shaker_amplitude_m,
        "m",
    );
    rep.num(
        "stiffness_dt_halving_error_fraction",
        "error est.: stiffness, Δt halved",
        rr.stiffness_dt_error(),
        "",
    );
    rep.num(
        "stiffness_rate_doubling_error_fraction",
        "error est.: stiffness, 2× sample rate",
        rr.stiffness_rate_error(),
        "",
    );
    rep.num(
        "loss_factor_dt_halving_error",
        "error est.: loss factor, Δt halved",
        rr.loss_dt_error(),
        "",
    );
    rep.num(
        "loss_factor_rate_doubling_error",
        "error est.: loss factor, 2× sample rate",
        rr.loss_rate_error(),
        "",
    );
    rep.num(
        "time_step_s",
        "integration time step",
        rr.main.rig.dt_s,
        "s",
    );
    // Kelvin–Voigt force k z + c ż turns tensile (and is clamped: contacts open) once the
    // amplitude exceeds z0 / √(1 + η²); the loop is then no longer linear.
    let x = r.displacement_amplitude_m;
    if x * (1.0 + g.loss_factor * g.loss_factor).sqrt() >= scene.rig.precompression_m {
        rep.line(format!(
            "warning: amplitude {} m with η = {} opens the contacts at pre-compression {} m; \
             the specimen force is clipped at zero and the loop is not linear",
            crate::report::fmt_num(x),
            g.loss_factor,
            scene.rig.precompression_m
        ));
    }
    rep.num("run_time_s", "run time (3 runs)", rr.run_time_s, "s");
    if g.spheres {
        rep.line(format!(
            "mapping: per-particle = one sphere between the plates (two contacts in series, \
             each contact {} N/m for Kelvin–Voigt spheres); total = {} spheres in parallel",
            crate::report::fmt_num(2.0 * g.stiffness_per_particle_n_per_m),
            g.count
        ));
    }
    for p in written {
        rep.line(format!("wrote {}", p.display()));
    }
    rep.json(
        "written",
        serde_json::Value::Array(
            written
                .iter()
                .map(|p| serde_json::Value::String(p.display().to_string()))
                .collect(),
        ),
    );
    rep
}

fn corrected(scene: &ParticleRigScene, m: &Measurement) -> Result<Vec<f64>> {
    let o = loop_options(scene, &m.rig.given);
    let f = m.rig.trace.require("force_n", Path::new("<trace>"))?;
    let x = m.rig.trace.require("disp_m", Path::new("<trace>"))?;
    let a = m.rig.trace.require("accel_m_s2", Path::new("<trace>"))?;
    Ok(f.iter()
        .zip(x)
        .zip(a)
        .map(|((f, x), a)| f - o.bias_stiffness_n_per_m * x - o.moving_mass_kg * a)
        .collect())
}

fn plot_loop(path: &Path, scene: &ParticleRigScene, m: &Measurement) -> Result<()> {
    let fc = corrected(scene, m)?;
    let x = m.rig.trace.require("disp_m", Path::new("<trace>"))?;
    let k = m.result.stiffness_n_per_m.mean;
    let b = m
        .result
        .per_cycle
        .first()
        .map(|c| c.intercept_n)
        .unwrap_or(0.0);
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    let pts: Vec<(f64, f64)> = x.iter().zip(&fc).map(|(x, f)| (x * 1e3, *f)).collect();
    crate::plot::xy(
        path,
        &Chart {
            title: format!(
                "Hysteresis loop at {} Hz (cf. Figure 5.23)",
                scene.excitation.frequency_hz
            ),
            x_label: "plate displacement (mm)".into(),
            y_label: "specimen force, eq 5-18 (N)".into(),
            ..Default::default()
        },
        &[
            Series::line("F = F_ft − k_bs x − m_p ẍ", pts),
            Series::line(
                format!(
                    "straight-line fit, {} N/mm",
                    crate::report::fmt_num(k / 1e3)
                ),
                vec![(lo * 1e3, k * lo + b), (hi * 1e3, k * hi + b)],
            ),
        ],
    )
}

fn plot_force_terms(path: &Path, scene: &ParticleRigScene, m: &Measurement) -> Result<()> {
    let o = loop_options(scene, &m.rig.given);
    let t = &m.rig.trace.time;
    let f = m.rig.trace.require("force_n", Path::new("<trace>"))?;
    let x = m.rig.trace.require("disp_m", Path::new("<trace>"))?;
    let a = m.rig.trace.require("accel_m_s2", Path::new("<trace>"))?;
    let n = t
        .iter()
        .position(|&v| v > 3.0 / scene.excitation.frequency_hz)
        .unwrap_or(t.len());
    let s = |v: &[f64], c: f64| -> Vec<(f64, f64)> {
        t[..n]
            .iter()
            .zip(v)
            .map(|(t, v)| (t * 1e3, c * v))
            .collect()
    };
    let fc = corrected(scene, m)?;
    crate::plot::xy(
        path,
        &Chart {
            title: "Force terms of eq 5-18 (cf. Figure 5.22)".into(),
            x_label: "time (ms)".into(),
            y_label: "force (N)".into(),
            ..Default::default()
        },
        &[
            Series::line("F_ft (transducer)", s(f, 1.0)),
            Series::line("k_bs x (bias spring)", s(x, o.bias_stiffness_n_per_m)),
            Series::line("m_p ẍ (inertia)", s(a, o.moving_mass_kg)),
            Series::line("F (specimen)", s(&fc, 1.0)),
        ],
    )
}
