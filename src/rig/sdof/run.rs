//! The SDOF slider as a virtual experiment: each single run (and its 2× sample-rate rerun)
//! through the loop analyser, the (μ, η) map with its rerun and analytic edges, the map CSV
//! and the figures.

use super::figures;
use super::map::{energy, energy_map_with};
use super::result::{LoopOutcome, MapSummary, SdofResult};
use super::spec::SdofScene;
use crate::error::Result;
use crate::io::OutputPlan;
use crate::report::Stopwatch;

/// Run the experiment; `progress` shows a bar on a terminal for the map.
pub fn run(scene: &SdofScene, output: &OutputPlan, progress: bool) -> Result<SdofResult> {
    let sw = Stopwatch::start();
    let mut written = Vec::new();
    let p0 = scene.params(0.0, 0.0, 1);
    let mut loops = Vec::new();
    let mut loop_traces = Vec::new();
    for (i, lc) in scene.loops.iter().enumerate() {
        let p = scene.params(lc.friction_coefficient, lc.loss_factor, 1);
        let (e, run) = energy(&p)?;
        let (e2, _) = energy(&scene.params(lc.friction_coefficient, lc.loss_factor, 2))?;
        let label = if lc.label.is_empty() {
            format!("loop {}", i + 1)
        } else {
            lc.label.clone()
        };
        loops.push(LoopOutcome {
            label,
            friction_coefficient: lc.friction_coefficient,
            loss_factor_given: lc.loss_factor,
            energy_per_cycle_j: e.energy_per_cycle_j,
            energy_per_cycle_j_uncertainty: (e2.energy_per_cycle_j - e.energy_per_cycle_j).abs(),
            loop_stiffness_n_per_m: e.stiffness_n_per_m,
            loop_loss_factor: e.loss_factor.unwrap_or(f64::NAN),
            ledger_friction_work_j: e.friction_work_j,
            ledger_viscous_work_j: e.viscous_work_j,
            viscous_formula_energy_j: p.viscous_energy_j(),
            coulomb_formula_energy_j: p.coulomb_energy_j(),
        });
        loop_traces.push((p, run));
    }
    if let (Some((p, run)), Some(first)) = (loop_traces.first(), loops.first()) {
        if let Some(pp) = output.figure("history") {
            figures::history(&pp, &first.label, p, run)?;
            written.push(pp);
        }
    }
    if !loops.is_empty() {
        if let Some(pp) = output.figure("loops") {
            figures::loops(&pp, &loops, &loop_traces)?;
            written.push(pp);
        }
    }
    let mut map_summary = None;
    if let Some(m) = &scene.map {
        // a progress bar on a terminal only (both maps: the run and its 2× sample-rate check)
        let cells = (m.friction_steps * m.loss_factor_steps) as u64;
        let bar = if progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            indicatif::ProgressBar::new(2 * cells)
        } else {
            indicatif::ProgressBar::hidden()
        };
        let tick = || bar.inc(1);
        let map = energy_map_with(scene, m, 1, &tick)?;
        let fine = energy_map_with(scene, m, 2, &tick)?;
        bar.finish_and_clear();
        let mut emax = 0.0f64;
        let mut emin = f64::INFINITY;
        let mut err_abs = 0.0f64;
        let mut ledger = 0.0f64;
        for (row, frow) in map.cells.iter().zip(&fine.cells) {
            for (c, f) in row.iter().zip(frow) {
                emax = emax.max(c.energy_per_cycle_j);
                emin = emin.min(c.energy_per_cycle_j);
                err_abs = err_abs.max((c.energy_per_cycle_j - f.energy_per_cycle_j).abs());
                ledger =
                    ledger.max((c.energy_per_cycle_j - c.friction_work_j - c.viscous_work_j).abs());
            }
        }
        // Analytic edges: η = 0 column against the Coulomb parallelogram; largest μ row
        // against eq 3-29 where the slider stays stuck.
        let coulomb = (map.etas[0] == 0.0).then(|| {
            map.mus
                .iter()
                .enumerate()
                .map(|(i, &mu)| {
                    let pc = scene.params(mu, 0.0, 1);
                    (map.cells[i][0].energy_per_cycle_j - pc.coulomb_energy_j()).abs()
                })
                .fold(0.0f64, f64::max)
        });
        let top = map.mus.len() - 1;
        let mut visc = 0.0f64;
        let mut visc_n = 0;
        for (j, &eta) in map.etas.iter().enumerate() {
            let pv = scene.params(map.mus[top], eta, 1);
            // stuck throughout iff the peak KV force stays below μN
            let fpk = pv.stiffness_n_per_m * pv.amplitude_m * (1.0 + eta * eta).sqrt();
            if fpk < pv.slip_force_n() {
                visc =
                    visc.max((map.cells[top][j].energy_per_cycle_j - pv.viscous_energy_j()).abs());
                visc_n += 1;
            }
        }
        if let Some(pth) = output.file("energy-map", "csv") {
            crate::io::write_atomic_with(&pth, |w| {
                writeln!(
                    w,
                    "friction_coefficient,loss_factor,energy_per_cycle_j,energy_per_cycle_fine_j,friction_work_j,viscous_work_j"
                )?;
                for (i, mu) in map.mus.iter().enumerate() {
                    for (j, eta) in map.etas.iter().enumerate() {
                        let c = &map.cells[i][j];
                        writeln!(
                            w,
                            "{mu:.17e},{eta:.17e},{:.17e},{:.17e},{:.17e},{:.17e}",
                            c.energy_per_cycle_j,
                            fine.cells[i][j].energy_per_cycle_j,
                            c.friction_work_j,
                            c.viscous_work_j
                        )?;
                    }
                }
                Ok(())
            })?;
            written.push(pth);
        }
        if let Some(pp) = output.figure("energy-map") {
            figures::energy_map(&pp, &map, emin, emax)?;
            written.push(pp);
        }
        map_summary = Some(MapSummary {
            points: map.mus.len() * map.etas.len(),
            energy_min_j: emin,
            energy_max_j: emax,
            coulomb_edge_max_deviation_j: coulomb,
            viscous_edge_max_deviation_j: visc,
            viscous_edge_cells: visc_n,
            viscous_edge_friction_coefficient: map.mus[top],
            energy_error_j: err_abs,
            ledger_closure_j: ledger,
            map,
        });
    }
    Ok(SdofResult {
        title: if scene.title.is_empty() {
            "SDOF slider (section 8.2)".to_string()
        } else {
            format!("SDOF slider (section 8.2): {}", scene.title)
        },
        stiffness_n_per_m: p0.stiffness_n_per_m,
        normal_force_n: p0.normal_force_n,
        amplitude_m: p0.amplitude_m,
        frequency_hz: p0.frequency_hz,
        loops,
        map: map_summary,
        files_written: written,
        run_time_s: sw.seconds(),
    })
}
