//! The container scene's table (its JSON is the [`ContainerResult`] itself).

use super::result::ContainerResult;
use super::spec::DriveMode;
use crate::report::Report;

/// The container scene's report: the table built from `res`; the JSON is `res` itself.
pub fn report(res: &ContainerResult) -> Report {
    let mut r = Report::for_result(res.title.clone(), res);
    let dt = res
        .points
        .first()
        .map(|p| p.time_step_s)
        .unwrap_or(f64::NAN);
    r.row("time step", dt, "s");
    if let Some(l) = res.points.first().and_then(|p| p.contact_law) {
        let what = match l.kind {
            "prony_hertz" => format!(
                "Prony-series viscoelastic Hertz normal ({} terms, E_∞ = {:.4e} Pa) × Mindlin tangential",
                l.prony_terms.unwrap_or(0),
                l.relaxed_modulus_pa.unwrap_or(f64::NAN)
            ),
            _ => "Hertz normal × Mindlin tangential, dashpots ζ = η/2 (eq 6-27, 6-28)".to_string(),
        };
        r.row_text("contact law", what);
        r.row_text(
            "  grain",
            format!(
                "E' = {:.4e} Pa, η = {:.4}, ν = {} at {} Hz; ζ_n = {:.4}, ζ_s = {:.4}",
                l.storage_modulus_pa,
                l.loss_factor,
                l.poisson_ratio,
                crate::report::fmt_num(l.material_frequency_hz),
                l.normal_damping_ratio,
                l.shear_damping_ratio
            ),
        );
        if let (Some(e), Some(eta)) = (l.second_storage_modulus_pa, l.second_loss_factor) {
            let unlike = match (l.second_prony_terms, l.unlike_prony_terms) {
                (Some(n1), Some(n)) => format!(
                    "its own series ({n1} terms); unlike pairs: the two series in series \
                     ({n} terms, eq 5-5), G* of both (eq 5-16)"
                ),
                _ => "unlike pairs: E*, G* of both (eq 5-5, 5-16)".to_string(),
            };
            r.row_text(
                "  second grain (mixed bed)",
                format!("E' = {e:.4e} Pa, η = {eta:.4}; {unlike}"),
            );
        }
    }
    r.row_text("box", res.lid.clone());
    r.row("box mass", res.box_mass_kg, "kg");
    r.row_text(
        "settled bed",
        format!(
            "{} ({})",
            res.bed_file.display(),
            if res.bed_regenerated {
                "packed by this run"
            } else {
                "checkpoint reused"
            }
        ),
    );
    r.row(
        "  mean unbalanced / mean contact force",
        res.bed_unbalanced_ratio,
        "",
    )
    .note_last("at the end, after the rest without local damping (the settle met 1e-4)");
    r.row("  mean contact force", res.bed_mean_contact_force_n, "N")
        .note_last("thesis: 2.78e-2 N");
    if let Some(n) = &res.bed_note {
        r.line(format!("note: {n}"));
    }
    let c = &res.bed_compaction;
    r.row_text(
        "  compaction (taps, relaxed without local damping)",
        format!(
            "{} taps, {}; height {:.4} → {:.4} m; {}",
            c.taps,
            match (c.converged, c.final_drift_d) {
                (true, Some(d)) => format!("height steady (drift {d:.4} d over the last taps)"),
                (false, Some(d)) => format!("STILL DRIFTING ({d:.4} d over the last taps)"),
                (_, None) => "too few taps to judge the drift".to_string(),
            },
            c.height_before_m,
            res.bed.bed_height_m,
            if c.at_rest {
                format!("at rest (kinetic energy {:.1e} J)", c.final_kinetic_j)
            } else {
                format!("NOT at rest (kinetic energy {:.1e} J)", c.final_kinetic_j)
            }
        ),
    );
    if let Some(t) = &res.bed_tiles {
        r.row_text(
            "  tiled bed (packing step 7)",
            format!(
                "{} × {} mirrored tiles of {} spheres (tile: packing fraction {:.4}, \
                 coordination {:.3}); joined bed {:.4}; healed by {} taps ({} steps)",
                t.tiles[0],
                t.tiles[1],
                t.tile_count,
                t.tile_packing_fraction,
                t.tile_coordination_number,
                t.joined_packing_fraction,
                t.heal_taps,
                t.heal_steps
            ),
        );
    }
    r.row(
        "  bed height H = 2 × mean centre height",
        res.bed.bed_height_m,
        "m",
    );
    r.row(
        "  packing fraction N·V/(Lx·Ly·H)",
        res.bed.packing_fraction,
        "",
    )
    .note_last("random close packing 0.64 (thesis 4.2.1)");
    r.row(
        "  coordination number (particle contacts per sphere)",
        res.bed.coordination_number,
        "",
    )
    .note_last("thesis 4.2.1: about 6 in a random packing");
    r.row("  top of the highest sphere", res.bed_top_m, "m")
        .note_last("peers (LIGGGHTS, Yade), open box: about 0.042 m");
    r.row_text(
        "drive",
        match res.drive_mode {
            DriveMode::Prescribed => "prescribed box motion (as PFC)",
            DriveMode::Shaker => "shaker force on the suspended box",
        },
    );
    if res.points.len() == 1 {
        let p = &res.points[0];
        r.row("frequency", p.frequency_hz, "Hz");
        r.row("displacement amplitude", p.amplitude_m, "m");
        r.row("Γ = Xω²/g", p.gamma, "");
        r.row_pm(
            if p.headline_steady {
                "DISSIPATED POWER (steady state)"
            } else {
                "DISSIPATED POWER (not steady)"
            },
            p.headline_power_w,
            p.headline_power_w_uncertainty,
            "W",
        )
        .note_last(p.headline_basis.clone());
        r.row_pm(
            "dissipated power (DEM energy slope after the transient)",
            p.power_w,
            p.power_w_uncertainty,
            "W",
        );
        if let Some(rp) = p.reference_power_w {
            r.row("reference power", rp, "W");
            r.note_last(
                res.reference_source
                    .clone()
                    .unwrap_or_else(|| "reference".into()),
            );
        }
        r.row(
            "power delivered by the walls (DEM ledger slope)",
            p.input_power_w,
            "W",
        );
        r.row("  friction part of dissipation", p.friction_power_w, "W");
        r.row("  viscous part", p.viscous_power_w, "W");
        r.row("    normal", p.viscous_normal_power_w, "W");
        r.row("    shear", p.viscous_shear_power_w, "W");
        r.row("friction fraction", p.friction_fraction, "");
        if let Some(h) = &p.halved_dt {
            r.row("power at Δt/2", h.power_w, "W");
            r.row(
                "time-step error estimate |P(Δt) − P(Δt/2)|",
                h.power_dt_error_w,
                "W",
            );
            r.row("ledger closure at Δt/2", h.ledger_closure_rel_error, "");
        }
        r.row("dissipated over shaking", p.dissipated_j, "J");
        r.row("ledger closure residual", p.ledger_residual_j, "J");
        r.row(
            "ledger closure |residual|/dissipated",
            p.ledger_closure_rel_error,
            "",
        );
        r.row(
            "ledger dissipation rate in the analyser window",
            p.ledger_window_power_w,
            "W",
        );
        r.row(
            "ledger power delivered by the walls in that window",
            p.wall_power_w,
            "W",
        );
        if let Some(rp) = p.rig_power_w {
            r.row_pm(
                "rig power-flow analyser (calibrated)",
                rp,
                p.rig_power_w_uncertainty.unwrap_or(f64::NAN),
                "W",
            );
            if let Some(d) = p.rig_vs_ledger_rel_diff {
                r.row("rig vs ledger power delivered (relative)", d, "");
            }
            if let Some(d) = p.rig_vs_ledger_dissipation_rel_diff {
                r.row("rig vs ledger dissipation (relative)", d, "");
                r.row(
                    "  bed's release of stored energy (compaction)",
                    p.stored_energy_release_w,
                    "W",
                );
            }
            if let Some(c) = p.calibration_phase_rad {
                r.row("calibration phase removed", c, "rad");
            }
            if let Some(c) = p.rig_ceq_n_s_per_m {
                r.row("equivalent damping C_eq", c, "N·s/m");
            }
        }
        if let Some(c) = p.coordination_number {
            r.row("mean coordination number", c, "");
        }
        if let Some(c) = p.sliding_fraction {
            r.row("mean sliding fraction", c, "");
        }
        r.row("DEM steps (shaking)", p.steps as f64, "");
        r.row("particle-steps per second", p.particle_steps_per_s, "1/s");
    } else {
        r.line(format!(
            "{:>7} {:>9} {:>6} {:>10} {:>10} {:>10} {:>6} {:>8} {:>10} {:>7} {:>8} {:>8}",
            "f_Hz",
            "X_m",
            "Γ",
            "P_W",
            "P_in_W",
            "ref_P_W",
            "fric",
            "ref_fric",
            "rig_P_W",
            "rig/in",
            "closure",
            "dt_err"
        ));
        for p in &res.points {
            let h = p.halved_dt.as_ref();
            let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or("-".into());
            r.line(format!(
                "{:>7.1} {:>9.2e} {:>6.3} {:>10} {:>10.3e} {:>10} {:>6.3} {:>8} {:>10} {:>7} {:>8.1e} {:>8}",
                p.frequency_hz,
                p.amplitude_m,
                p.gamma,
                format!("{:.3e}{}", p.headline_power_w, if p.headline_steady { " " } else { "*" }),
                p.input_power_w,
                opt(p.reference_power_w, &|v| format!("{v:.3e}")),
                p.friction_fraction,
                opt(p.reference_friction_fraction, &|v| format!("{v:.2}")),
                opt(p.rig_power_w, &|v| format!("{v:.3e}")),
                opt(p.rig_vs_ledger_rel_diff, &|v| format!("{:.3}", 1.0 + v)),
                p.ledger_closure_rel_error,
                opt(h.map(|h| h.power_dt_error_w), &|v| format!("{v:.1e}")),
            ));
        }
        let worst = res
            .points
            .iter()
            .map(|p| p.ledger_closure_rel_error)
            .fold(0.0, f64::max);
        r.line(
            "P_W: steady-state dissipated power; * = not steady (slope after the transient, \
             dissipation and wall input still differ by more than 2 % and their uncertainty)",
        );
        r.row("worst ledger closure |residual|/dissipated", worst, "");
        let ps: f64 = res
            .points
            .iter()
            .map(|p| p.particle_steps_per_s)
            .sum::<f64>()
            / res.points.len() as f64;
        r.row("particle-steps per second (mean)", ps, "1/s");
    }
    r.row("run time", res.run_time_s, "s");
    let files: Vec<_> = res
        .points
        .iter()
        .flat_map(|p| p.files_written.iter().cloned())
        .collect();
    r.files(&files);
    r.line(
        "DEM power = slope of cumulative dissipated energy after the transient (thesis 6.3, 7.2); \
         P_in = slope of the walls' work on the bed (what a rig can measure; below P_diss \
         while the bed still releases stored energy); rig = power-flow analyser on the \
         virtual traces; error estimates: ledger closure always, time-step halving with \
         --halve-dt.",
    );
    r
}
