//! The `lowamp` experiment's typed result: the equivalent solid at the reference frequency
//! beside the thesis's checks, what inputs would reproduce the thesis, the C_eq sweep with
//! its truncation and residual-mass error estimates, and the reference table beside it.

use serde::Serialize;
use std::path::PathBuf;

/// One (φ, pressure model and depth, ν in eq 4-1) scenario at the reference frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputScenario {
    /// Packing fraction φ.
    pub packing_fraction: f64,
    /// `"hydrostatic"` or `"janssen"`.
    pub pressure_model: String,
    /// `"mean"` or `"bottom"`.
    pub depth: String,
    /// Which ν enters eq 4-1.
    pub walton_poisson: String,
    /// Confining pressure, Pa.
    pub confining_pressure_pa: f64,
    /// E_eff (eq 4-3), Pa.
    pub effective_modulus_pa: f64,
    /// Wave speed (eq 4-5), m/s.
    pub wave_speed_m_s: f64,
    /// Grain E' that would give the thesis's 88.26 kPa here, Pa.
    pub grain_modulus_for_thesis_pa: f64,
}

/// One row of the C_eq table (one frequency and amplitude).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CeqRow {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Base displacement amplitude, m.
    pub amplitude_m: f64,
    /// Γ = Xω²/g.
    pub gamma: f64,
    /// Γ ≤ 0.3 (the thesis's low-amplitude limit).
    pub low_amplitude: bool,
    /// Dissipated power (eq 4-14), W.
    pub power_w: f64,
    /// C_eq (eq 4-15), N·s/m.
    pub ceq_n_s_per_m: f64,
    /// Power with the material frozen at the reference frequency, W.
    pub power_constant_material_w: f64,
    /// C_eq with the material frozen at the reference frequency, N·s/m.
    pub ceq_constant_material_n_s_per_m: f64,
    /// |P(truncated mode set) − P| / P.
    pub truncation_relative_error: f64,
    /// |P(with the uncaptured mass as one more mode) − P| / P.
    pub residual_mass_relative_error: f64,
}

/// One reference row beside the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonOut {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Reference power, W.
    pub reference_power_w: f64,
    /// Reference friction fraction, if the table has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_fraction: Option<f64>,
    /// Model power, W.
    pub model_power_w: f64,
    /// Model power with the constant material, W.
    pub model_constant_material_power_w: f64,
    /// Model / reference.
    pub model_over_reference: f64,
    /// Counts as low amplitude.
    pub low_amplitude: bool,
}

/// The reference table beside the model, with the agreement band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Label of the reference.
    pub label: String,
    /// The table file.
    pub table: PathBuf,
    /// Agreement factor.
    pub agreement_factor: f64,
    /// The rows.
    pub rows: Vec<ComparisonOut>,
    /// Runs of consecutive agreeing frequencies, [first, last] Hz.
    pub agreement_runs_hz: Vec<[f64; 2]>,
    /// Frequencies where some low-amplitude row disagrees, Hz.
    pub disagreeing_hz: Vec<f64>,
    /// The widest agreeing run, Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agreement_band_hz: Option<[f64; 2]>,
    /// The agreement in words.
    pub agreement: String,
}

/// Result of a `lowamp` experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LowampResult {
    /// Title.
    pub title: String,
    /// The particle material.
    pub material: String,
    /// Quality of the material fit, if the scene fitted one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material_fit: Option<String>,
    /// Frequency the medium is reported at (the mode set's), Hz.
    pub reference_frequency_hz: f64,
    /// Packing fraction φ.
    pub packing_fraction: f64,
    /// φ that the thesis's ρ_eff = 702 kg/m³ implies with this grain density.
    pub packing_fraction_for_thesis_density: f64,
    /// Coordination number n.
    pub coordination_number: f64,
    /// Confining pressure of eq 4-1, Pa.
    pub confining_pressure_pa: f64,
    /// How the pressure was obtained.
    pub confining_pressure_source: String,
    /// Which ν enters eq 4-1.
    pub walton_poisson: String,
    /// Grain E' at the reference frequency, Pa.
    pub grain_storage_modulus_pa: f64,
    /// Grain η at the reference frequency.
    pub grain_loss_factor: f64,
    /// ν_eff (eq 4-2).
    pub effective_poisson_ratio: f64,
    /// K (eq 4-1), Pa.
    pub bulk_modulus_pa: f64,
    /// E_eff at the reference frequency (eq 4-3), Pa (thesis: 88.26 kPa).
    pub effective_modulus_pa: f64,
    /// ρ_eff (eq 4-4), kg/m³ (thesis: 702).
    pub effective_density_kg_m3: f64,
    /// Wave speed at the reference frequency (eq 4-5), m/s (thesis: about 11).
    pub wave_speed_m_s: f64,
    /// Wavelength at the reference frequency, m (thesis: 0.110).
    pub wavelength_m: f64,
    /// Wavelength / sphere diameter.
    pub wavelength_over_diameter: f64,
    /// Grain E' that gives 88.26 kPa with these φ, n, p, Pa.
    pub grain_modulus_for_thesis_pa: f64,
    /// Pressure that gives 88.26 kPa with this E', Pa.
    pub pressure_for_thesis_pa: f64,
    /// Temperature at which the material has that E' at the reference frequency, °C.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature_for_thesis_c: Option<f64>,
    /// Input scenarios (φ 0.60/0.64 × pressure model × depth × ν in eq 4-1).
    pub input_scenarios: Vec<InputScenario>,
    /// The other of φ = 0.60 / 0.64.
    pub alternative_packing_fraction: f64,
    /// E_eff at the alternative φ, Pa.
    pub alternative_effective_modulus_pa: f64,
    /// Wave speed at the alternative φ, m/s.
    pub alternative_wave_speed_m_s: f64,
    /// Modes used.
    pub modes_used: usize,
    /// Effective mass captured by the modes / fill mass.
    pub captured_mass_fraction: f64,
    /// Fill mass, kg.
    pub fill_mass_kg: f64,
    /// Where eq 4-10 takes the modulus.
    pub modulus_at: String,
    /// Which form of eq 4-14.
    pub power_form: String,
    /// Largest eq 4-10 iteration residual.
    pub iteration_residual: f64,
    /// Modes of the truncation check.
    pub truncation_check_modes: usize,
    /// Largest C_eq truncation error (relative).
    pub ceq_truncation_relative_error: f64,
    /// Largest C_eq change with the uncaptured mass as one more mode (relative).
    pub ceq_residual_mass_relative_error: f64,
    /// The C_eq table.
    pub ceq_table: Vec<CeqRow>,
    /// The reference table beside the model, if the scene names one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comparison: Option<Comparison>,
    /// Files written (C_eq table, figures).
    pub files_written: Vec<PathBuf>,
    /// Wall-clock time, s.
    pub run_time_s: f64,
}
