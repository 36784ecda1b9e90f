//! The drop test's typed result. Velocities are speeds (positive); an uncertainty is
//! `<quantity>_<unit>_uncertainty` — here the camera's spread over frame phases.

use super::spec::ThesisSpec;
use serde::Serialize;
use std::path::PathBuf;

/// One row of the time-step study (Table 5.1 style).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeStepRow {
    /// Time step, s.
    pub time_step_s: f64,
    /// Simulated rebound speed, m/s.
    pub rebound_velocity_m_s: f64,
    /// |rebound(Δt) − rebound(Δt/2)|, m/s.
    pub halving_difference_m_s: f64,
    /// Wall-clock time of both runs, s.
    pub run_time_s: f64,
}

/// Result of a drop-test scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DropResult {
    /// Title of the scene.
    pub title: String,
    /// Material temperature, °C.
    pub temperature_c: f64,
    /// The scene's impact speed, m/s.
    pub scene_impact_velocity_m_s: f64,
    /// Impact speed estimated by the camera (mean over frame phases), m/s.
    pub impact_velocity_m_s: f64,
    /// Half the spread of the camera's impact estimates over frame phases, m/s.
    pub impact_velocity_m_s_uncertainty: f64,
    /// Rebound speed estimated by the camera, m/s.
    pub rebound_velocity_m_s: f64,
    /// Half the spread of the camera's rebound estimates over frame phases, m/s.
    pub rebound_velocity_m_s_uncertainty: f64,
    /// Rebound speed of the simulation itself (when the contact force returns to zero), m/s.
    pub simulated_rebound_velocity_m_s: f64,
    /// |rebound(Δt) − rebound(Δt/2)| of the simulation, the time-step error, m/s.
    pub rebound_time_step_error_m_s: f64,
    /// Rebound over impact speed of the simulation.
    pub coefficient_of_restitution: f64,
    /// Largest overlap, m.
    pub peak_overlap_m: f64,
    /// Largest contact force, N.
    pub peak_force_n: f64,
    /// Contact duration, s.
    pub contact_duration_s: f64,
    /// Work dissipated by the contact, J.
    pub contact_dissipated_j: f64,
    /// |W_contact − ΔE_sphere| / ΔE_sphere.
    pub energy_ledger_closure: f64,
    /// E_0 of the Prony series at the scene's temperature, Pa.
    pub instantaneous_modulus_pa: f64,
    /// Where the material's values come from.
    pub material_source: String,
    /// Time step, s.
    pub time_step_s: f64,
    /// Steps of the run.
    pub steps: usize,
    /// The thesis's values for this row, if the scene gives them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thesis: Option<ThesisSpec>,
    /// The time-step study, if asked.
    pub time_step_study: Vec<TimeStepRow>,
    /// Files written (trajectory, figure).
    pub files_written: Vec<PathBuf>,
    /// Wall-clock time, s.
    pub run_time_s: f64,
}
