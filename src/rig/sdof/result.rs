//! The SDOF slider's typed result: each single run's loop (from the loop analyser, with its
//! ledger and the closed forms beside it) and the energy map with its analytic edge checks.

use super::map::EnergyMap;
use serde::Serialize;
use std::path::PathBuf;

/// One single run (a loop of Figures 8.4–8.6).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopOutcome {
    /// Label.
    pub label: String,
    /// Friction coefficient μ.
    pub friction_coefficient: f64,
    /// Loss factor given to the dashpot, η.
    pub loss_factor_given: f64,
    /// Loop area per cycle from the loop analyser, J.
    pub energy_per_cycle_j: f64,
    /// |Δ| of the energy per cycle at twice the sample rate (error estimate), J.
    pub energy_per_cycle_j_uncertainty: f64,
    /// Straight-line-fit stiffness of the loop, N/m.
    pub loop_stiffness_n_per_m: f64,
    /// Loss factor of the loop (eq 3-31).
    pub loop_loss_factor: f64,
    /// Ledger: friction work per cycle, J.
    pub ledger_friction_work_j: f64,
    /// Ledger: dashpot work per cycle, J.
    pub ledger_viscous_work_j: f64,
    /// Closed form when stuck: π η k X² (eq 3-29), J.
    pub viscous_formula_energy_j: f64,
    /// Closed form for η = 0: 4μN(X − μN/k), J.
    pub coulomb_formula_energy_j: f64,
}

/// The energy map's summary and its analytic edge checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// Grid points (μ × η).
    pub points: usize,
    /// Smallest energy per cycle, J.
    pub energy_min_j: f64,
    /// Largest energy per cycle, J.
    pub energy_max_j: f64,
    /// η = 0 column against 4μN(X − μN/k), max |Δ| (when the grid starts at η = 0), J.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coulomb_edge_max_deviation_j: Option<f64>,
    /// The largest μ row against π η k X² over its stuck cells, max |Δ|, J.
    pub viscous_edge_max_deviation_j: f64,
    /// Stuck cells in that row.
    pub viscous_edge_cells: usize,
    /// μ of that row.
    pub viscous_edge_friction_coefficient: f64,
    /// Error estimate: max |Δ| at twice the sample rate, J.
    pub energy_error_j: f64,
    /// Ledger (friction + viscous) against the loop area, max |Δ|, J.
    pub ledger_closure_j: f64,
    /// The map itself.
    pub map: EnergyMap,
}

/// Result of an SDOF-slider scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SdofResult {
    /// Title.
    pub title: String,
    /// Spring stiffness k, N/m.
    pub stiffness_n_per_m: f64,
    /// Normal force N, N.
    pub normal_force_n: f64,
    /// Displacement amplitude X, m.
    pub amplitude_m: f64,
    /// Drive frequency, Hz.
    pub frequency_hz: f64,
    /// The single runs.
    pub loops: Vec<LoopOutcome>,
    /// The energy map, if asked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapSummary>,
    /// Files written.
    pub files_written: Vec<PathBuf>,
    /// Wall-clock time, s.
    pub run_time_s: f64,
}
