//! The particle rig's typed result: what the loop analyser recovered from the virtual
//! trace, what the specimens were given, the error estimates and the thesis's values.

use super::spec::Reference;
use crate::signal::hysteresis::LoopResult;
use serde::Serialize;
use std::path::PathBuf;

/// Result of a particle-rig scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParticleRigResult {
    /// Title of the scene.
    pub title: String,
    /// Test frequency, Hz.
    pub frequency_hz: f64,
    /// Measured stiffness of one specimen (total ÷ count), N/m.
    pub stiffness_per_particle_n_per_m: f64,
    /// Its uncertainty: the analyser's 95 % cycle-to-cycle half-width, the time-step and the
    /// sample-rate differences in quadrature, N/m.
    pub stiffness_per_particle_n_per_m_uncertainty: f64,
    /// The stiffness each specimen was given (contacts in series), N/m.
    pub configured_stiffness_per_particle_n_per_m: f64,
    /// (measured − given) / given.
    pub stiffness_error_fraction: f64,
    /// Measured total stiffness of all specimens in parallel (mean over cycles), N/m.
    pub total_stiffness_n_per_m: f64,
    /// Smallest cycle's total stiffness, N/m.
    pub total_stiffness_min_n_per_m: f64,
    /// Largest cycle's total stiffness, N/m.
    pub total_stiffness_max_n_per_m: f64,
    /// Eq 5-9 average stiffness per sphere (⅔ of the tangent), N/m; spheres only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub average_stiffness_eq_5_9_n_per_m: Option<f64>,
    /// Eq 5-19 shape factor (cylinder only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape_factor: Option<f64>,
    /// Measured loss factor (mean over cycles, after the offset).
    pub loss_factor: f64,
    /// Its uncertainty (as for the stiffness).
    pub loss_factor_uncertainty: f64,
    /// Smallest cycle's loss factor.
    pub loss_factor_min: f64,
    /// Largest cycle's loss factor.
    pub loss_factor_max: f64,
    /// Loss factor before the rig-friction offset.
    pub loss_factor_raw: f64,
    /// Offset subtracted.
    pub loss_factor_offset: f64,
    /// The loss factor the specimens were given.
    pub configured_loss_factor: f64,
    /// Energy dissipated per cycle (mean), J.
    pub energy_per_cycle_j: f64,
    /// Plate displacement amplitude, m.
    pub displacement_amplitude_m: f64,
    /// Whole cycles analysed.
    pub cycles: usize,
    /// Number of specimens in parallel.
    pub particles: usize,
    /// True for spheres, false for a cylinder.
    pub spheres: bool,
    /// Bias-spring preload holding the pre-compression, N.
    pub bias_preload_n: f64,
    /// Shaker displacement amplitude, m.
    pub shaker_amplitude_m: f64,
    /// Relative change of the stiffness with the time step halved.
    pub stiffness_dt_halving_error_fraction: f64,
    /// Relative change of the stiffness with the sample rate doubled.
    pub stiffness_rate_doubling_error_fraction: f64,
    /// Change of the loss factor with the time step halved.
    pub loss_factor_dt_halving_error: f64,
    /// Change of the loss factor with the sample rate doubled.
    pub loss_factor_rate_doubling_error: f64,
    /// Integration time step, s.
    pub time_step_s: f64,
    /// Warnings about the run (e.g. contacts opening).
    pub warnings: Vec<String>,
    /// The thesis's values, if the scene gives them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// The loop analyser's full result on the main trace (per-cycle detail).
    pub analysis: LoopResult,
    /// Files written (trace, figures).
    pub files_written: Vec<PathBuf>,
    /// Wall-clock time of the three runs, s.
    pub run_time_s: f64,
}
