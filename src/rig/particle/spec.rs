//! The particle-rig scene (`kind = "particle-rig"`): excitation, rig hardware, specimen,
//! sensors, the analyst's beliefs and the thesis's values, with their defaults and checks.

use crate::contact::FreeArea;
use crate::error::{InputError, Result};
use crate::rig::sensors::SensorSpec;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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
    /// The integrator's step rule.
    #[serde(default)]
    pub integration: IntegrationSpec,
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

/// The integrator's step: classical RK4 with `n` sub-steps per sample, the smallest `n` with
/// `ω_max Δt ≤ omega_dt` (ω_max the highest angular frequency of the linearised rig).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegrationSpec {
    /// Bound on ω_max Δt (default 0.2; RK4 is stable to 2.8, accurate to ~1e-5 per cycle
    /// of the stiffest mode at 0.2).
    #[serde(default = "d_omega_dt")]
    pub omega_dt: f64,
}

fn d_omega_dt() -> f64 {
    0.2
}

impl Default for IntegrationSpec {
    fn default() -> Self {
        Self {
            omega_dt: d_omega_dt(),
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
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Where the values come from (e.g. "Table 5.4 row 2").
    #[serde(default)]
    pub source: String,
    /// Total stiffness of all specimens (Table 5.4 average), N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub total_stiffness_n_per_m: Option<f64>,
    /// Minimum and maximum of Table 5.4's cycle-to-cycle range, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub total_stiffness_range_n_per_m: Option<[f64; 2]>,
    /// Per-particle stiffness quoted by the thesis (9.7 N/mm at 44 Hz), N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_per_particle_n_per_m: Option<f64>,
    /// Eq 5-9 average stiffness quoted by the thesis (6.5 N/mm at 44 Hz), N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub average_stiffness_eq_5_9_n_per_m: Option<f64>,
    /// Loss factor reported by the thesis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss_factor: Option<f64>,
    /// Stiffness the thesis predicted with eq 5-19 (Table 5.3), N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_stiffness_n_per_m: Option<f64>,
    /// Stiffness the thesis measured in the rig (Table 5.3), N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig_stiffness_n_per_m: Option<f64>,
    /// Loss factor the thesis measured in the rig (Table 5.3, before the 0.034 offset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig_loss_factor: Option<f64>,
}

impl ParticleRigScene {
    /// Check every number a user can get wrong; errors name the dotted key
    /// ([`InputError::key`]).
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, msg: String| -> crate::Error { InputError::key(field, msg).into() };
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
        let o = self.integration.omega_dt;
        if !(o.is_finite() && o > 0.0 && o <= 2.0) {
            return Err(bad(
                "integration.omega_dt",
                format!("must be in (0, 2] (RK4 is unstable beyond 2.8), got {o}"),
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
