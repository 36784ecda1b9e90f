//! One slider run through the hysteresis-loop analyser ([`energy`]: the loop area, never the
//! integrator's own count) and the (μ, η) map of Figure 8.7, computed in parallel with the
//! cells collected in grid order (bit-identical on any thread count).

use super::spec::{MapSpec, SdofScene};
use super::{simulate, SliderParams, SliderRun};
use crate::error::Result;
use crate::signal::hysteresis::{analyse_trace, LoopOptions};
use serde::Serialize;
use std::path::Path;

/// Energy per cycle of one run, from the loop analyser (and the ledger beside it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleEnergy {
    /// Loop area per cycle from the loop analyser (mean over the steady cycles), J.
    pub energy_per_cycle_j: f64,
    /// Loop stiffness (straight-line fit), N/m.
    pub stiffness_n_per_m: f64,
    /// Loop loss factor (eq 3-31); absent when the loop has no stiffness (a slider without
    /// friction carries no force: 0/0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loss_factor: Option<f64>,
    /// Ledger: friction work per cycle, J.
    pub friction_work_j: f64,
    /// Ledger: dashpot work per cycle, J.
    pub viscous_work_j: f64,
}

/// Run one slider and hand its steady-cycle trace to the loop analyser.
pub fn energy(p: &SliderParams) -> Result<(CycleEnergy, SliderRun)> {
    let run = simulate(p)?;
    let opts = LoopOptions {
        frequency_hz: Some(p.frequency_hz),
        ..LoopOptions::default()
    };
    let r = analyse_trace(&run.trace, Path::new("<sdof-slider trace>"), &opts)?;
    Ok((
        CycleEnergy {
            energy_per_cycle_j: r.energy_per_cycle_j.mean,
            stiffness_n_per_m: r.stiffness_n_per_m.mean,
            loss_factor: Some(r.loss_factor.mean).filter(|x| x.is_finite()),
            friction_work_j: run.friction_work_per_cycle_j,
            viscous_work_j: run.viscous_work_per_cycle_j,
        },
        run,
    ))
}

/// The energy map of Figure 8.7: `z[i][j]` at `mus[i]`, `etas[j]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyMap {
    /// μ values.
    pub mus: Vec<f64>,
    /// η values.
    pub etas: Vec<f64>,
    /// Energy per cycle at each grid point.
    pub cells: Vec<Vec<CycleEnergy>>,
}

fn grid(r: [f64; 2], n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| r[0] + (r[1] - r[0]) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Compute the map in parallel (rayon). Every cell is independent and the results are
/// collected in grid order, so the map is bit-identical on any number of threads.
pub fn energy_map(scene: &SdofScene, map: &MapSpec, rate_factor: usize) -> Result<EnergyMap> {
    energy_map_with(scene, map, rate_factor, &|| {})
}

/// [`energy_map`] calling `tick` once per finished cell (from worker threads, e.g. to advance
/// a progress bar); the result does not depend on it.
pub fn energy_map_with(
    scene: &SdofScene,
    map: &MapSpec,
    rate_factor: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<EnergyMap> {
    use rayon::prelude::*;
    let mus = grid(map.friction_coefficient, map.friction_steps);
    let etas = grid(map.loss_factor, map.loss_factor_steps);
    let ne = etas.len();
    let flat: Vec<CycleEnergy> = (0..mus.len() * ne)
        .into_par_iter()
        .map(|idx| {
            let r = energy(&scene.params(mus[idx / ne], etas[idx % ne], rate_factor)).map(|e| e.0);
            tick();
            r
        })
        .collect::<Result<Vec<_>>>()?;
    let cells = flat.chunks(ne).map(|c| c.to_vec()).collect();
    Ok(EnergyMap { mus, etas, cells })
}
