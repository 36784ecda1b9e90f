//! The container rig's typed results: one [`PointResult`] per operating point inside a
//! [`ContainerResult`]. Field names carry their unit; an uncertainty is
//! `<quantity>_<unit>_uncertainty` (a 95 % half-width).

use super::spec::DriveMode;
use crate::dem::ledger::Ledger;
use serde::Serialize;
use std::path::PathBuf;

/// Result of one operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Displacement amplitude of the drive, m.
    pub amplitude_m: f64,
    /// Γ = Xω²/g.
    pub gamma: f64,
    /// The headline dissipated power, W: the steady-state power of [`PointResult::steady`]
    /// when the dissipation and the walls' input agree there (within 2 % or their 95 %
    /// uncertainty), else `power_w` with `headline_steady` false and the reason in
    /// `headline_basis`.
    pub headline_power_w: f64,
    /// Its 95 % uncertainty, W.
    pub headline_power_w_uncertainty: f64,
    /// The headline is a steady-state value.
    pub headline_steady: bool,
    /// What the headline is (window, transient share; or why the run is not steady and
    /// how long to run).
    pub headline_basis: String,
    /// DEM dissipated power, slope of the cumulative dissipated energy after the transient
    /// (energy-trace analyser; the thesis's method), W.
    pub power_w: f64,
    /// 95 % uncertainty of `power_w` from the block slopes, W.
    pub power_w_uncertainty: f64,
    /// Power delivered by the walls (slope of the ledger's wall work over the same steady
    /// window), W: equals `power_w` once the bed has stopped releasing stored energy
    /// (settling creep, compaction), and is what a rig can measure.
    pub input_power_w: f64,
    /// Friction part of `power_w`, W.
    pub friction_power_w: f64,
    /// Viscous part (normal + shear), W.
    pub viscous_power_w: f64,
    /// Normal viscous part, W.
    pub viscous_normal_power_w: f64,
    /// Shear viscous part, W.
    pub viscous_shear_power_w: f64,
    /// Friction fraction of the dissipation over the window (0 when nothing is dissipated).
    pub friction_fraction: f64,
    /// Ledger dissipation rate over exactly the analyser's window, W.
    pub ledger_window_power_w: f64,
    /// Wall work rate over the same window, W.
    pub wall_power_w: f64,
    /// Ledger closure residual over the shaking phase, J.
    pub ledger_residual_j: f64,
    /// |residual| / dissipated over the shaking phase.
    pub ledger_closure_rel_error: f64,
    /// Energy dissipated over the shaking phase, J.
    pub dissipated_j: f64,
    /// Power-flow analyser on the virtual traces (calibrated), W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig_power_w: Option<f64>,
    /// Its 95 % uncertainty, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig_power_w_uncertainty: Option<f64>,
    /// (rig − ledger wall work rate) / ledger wall work rate over the analysed window: both
    /// are the power delivered to the bed, one from the virtual traces (FFT power flow), one
    /// from the DEM's per-step wall force × box velocity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig_vs_ledger_rel_diff: Option<f64>,
    /// (rig − ledger dissipation rate) / ledger dissipation rate over the same window; differs
    /// from the above by the bed's release of stored energy (compaction), which no rig sees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig_vs_ledger_dissipation_rel_diff: Option<f64>,
    /// Release of stored mechanical energy by the bed in the window (dissipation − input), W.
    pub stored_energy_release_w: f64,
    /// Phase error removed by the calibration, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration_phase_rad: Option<f64>,
    /// Equivalent viscous damping from the rig, N·s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig_ceq_n_s_per_m: Option<f64>,
    /// Rig displacement amplitude, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rig_displacement_m: Option<f64>,
    /// Mean coordination number (if asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coordination_number: Option<f64>,
    /// Mean sliding fraction (if asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sliding_fraction: Option<f64>,
    /// DEM steps.
    pub steps: u64,
    /// DEM time step, s.
    pub time_step_s: f64,
    /// Critical step t_crit of eq 6-17 on the settled bed's contacts at the start of
    /// shaking (stiffness summed per body, tangential mode included), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_time_step_s: Option<f64>,
    /// `time_step_s` / `critical_time_step_s`: the safety factor actually used (the engine
    /// refuses more than 0.8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_step_fraction: Option<f64>,
    /// Particle-steps per second of the shaking phase.
    pub particle_steps_per_s: f64,
    /// Wall-clock time of the point, s.
    pub run_time_s: f64,
    /// Reference power, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_power_w: Option<f64>,
    /// Reference friction fraction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_friction_fraction: Option<f64>,
    /// Files this point wrote (traces, ledger, snapshots).
    pub files_written: Vec<PathBuf>,
    /// Steady state of the shaking phase ([`crate::signal::steady`]): the window where the
    /// dissipation rate and the walls' input agree, its powers, the transient's share, and a
    /// suggested duration when the run never settles (`None`: fewer than 5 whole cycles).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady: Option<crate::signal::steady::SteadyState>,
    /// Bed statistics over the steady part for the phase classification (with
    /// `output.contact_stats`; [`super::bed_stats`]).
    pub phase_statistics: Option<super::bed_stats::BedStatistics>,
    /// The contact properties the point ran with, when the scene takes them from a
    /// material model (`[contact_properties]`).
    pub contact_properties: Option<super::contact_props::KvPoint>,
    /// The Hertz–Mindlin or Prony–Hertz contacts this point ran with (`[contact_law]`;
    /// absent for the linear law).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_law: Option<super::contact_law::LawPoint>,
    /// The same point at half the time step (with `--halve-dt`): the time-step error
    /// estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub halved_dt: Option<HalvedPoint>,
    /// The final ledger.
    pub ledger: Ledger,
}

/// An operating point rerun at half the time step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HalvedPoint {
    /// The halved step, s.
    pub time_step_s: f64,
    /// Dissipated power at the halved step, W.
    pub power_w: f64,
    /// |P(Δt) − P(Δt/2)|, the time-step error estimate, W.
    pub power_dt_error_w: f64,
    /// Ledger closure at the halved step.
    pub ledger_closure_rel_error: f64,
}

/// The compaction record of the prepared bed (protocol in [`crate::dem::packing`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BedCompaction {
    /// Taps applied.
    pub taps: u32,
    /// The bed height stopped drifting (criterion met).
    pub converged: bool,
    /// Equivalent bed height before the taps, m.
    pub height_before_m: f64,
    /// Height drift over the last window of taps, in diameters (absent: too few taps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_drift_d: Option<f64>,
    /// The final rest met the kinetic-energy criterion.
    pub at_rest: bool,
    /// Kinetic energy at the end of preparation, J.
    pub final_kinetic_j: f64,
}

/// A tiled bed's making: the tile, the joined bed before healing, the healing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BedTiles {
    /// Tiles along x and y.
    pub tiles: [u32; 2],
    /// Spheres per tile.
    pub tile_count: usize,
    /// The tile's packing fraction (packed directly).
    pub tile_packing_fraction: f64,
    /// The tile's coordination number.
    pub tile_coordination_number: f64,
    /// The joined bed's packing fraction before healing.
    pub joined_packing_fraction: f64,
    /// Healing taps.
    pub heal_taps: u32,
    /// Healing steps (taps and rest).
    pub heal_steps: u64,
}

/// Result of a container scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContainerResult {
    /// Title of the scene.
    pub title: String,
    /// Time step used, s.
    pub time_step_s: f64,
    /// Prescribed box motion or shaker force.
    pub drive_mode: DriveMode,
    /// Box mass, kg.
    pub box_mass_kg: f64,
    /// "open-topped" or "lid lowered to the box height z = … m (gap …)".
    pub lid: String,
    /// The bed was (re)generated by this run (not read from its checkpoint).
    pub bed_regenerated: bool,
    /// The checkpoint file.
    pub bed_file: PathBuf,
    /// Settled bed: mean unbalanced / mean contact force.
    pub bed_unbalanced_ratio: f64,
    /// Settled bed: mean contact force, N.
    pub bed_mean_contact_force_n: f64,
    /// Settled bed: top of the highest sphere, m.
    pub bed_top_m: f64,
    /// Why a checkpoint found was not used (re-packed), if one was (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bed_note: Option<String>,
    /// The prepared bed's height, packing fraction and coordination
    /// ([`crate::dem::packing::BedMetrics`]).
    pub bed: crate::dem::packing::BedMetrics,
    /// How its compaction went.
    pub bed_compaction: BedCompaction,
    /// How a tiled bed was made ([`crate::dem::packing`] step 7); absent for a bed packed
    /// directly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bed_tiles: Option<BedTiles>,
    /// Where the reference values come from, if the scene gives any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_source: Option<String>,
    /// The operating points.
    pub points: Vec<PointResult>,
    /// Wall-clock time of the whole scene (packing, points, halved runs), s.
    pub run_time_s: f64,
}
