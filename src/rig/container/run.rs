//! Running a container scene: the settled bed (packed once, or read from its checkpoint),
//! each operating point from that bed (in parallel when there are several; each point is
//! deterministic, so results do not depend on the thread count), the virtual instruments and
//! the analysers ([`crate::signal::energy`] on the ledger, [`crate::signal::power`] on the
//! traces), and the optional outputs.

use super::contact_law::Laws;
use super::drive::{empty_run, instrument, Drive};
use super::result::{BedCompaction, BedTiles, ContainerResult, HalvedPoint, PointResult};
use super::spec::{packing_spec, points, ContainerScene, DriveMode, Lid, ShakePoint};
use crate::contact::ContactLaw;
use crate::dem::engine::{Wall, World};
use crate::dem::ledger::Ledger;
use crate::dem::motion::{Motion, Sinusoid};
use crate::dem::output::{self, ContactStats};
use crate::dem::packing::{self, Bed};
use crate::error::{Error, Result};
use crate::io::OutputPlan;
use crate::report::Stopwatch;
use crate::signal::energy::mean_rate_w;
use crate::signal::power::MIN_SEGMENTS;
use crate::signal::trace::Trace;
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::path::PathBuf;

type V3 = Vector3<f64>;

/// A ledger CSV column: name and accessor.
type LedgerColumn = (&'static str, fn(&Ledger) -> f64);

/// What [`run_point`] needs besides the scene.
#[derive(Debug, Clone, Default)]
pub struct PointOptions {
    /// Override the time step (e.g. halved), s.
    pub time_step_s: Option<f64>,
    /// Where outputs go and how they are named (nothing is written without a directory).
    pub output: OutputPlan,
    /// Shake with this copy of the DEM engine's hot loops instead of the widest the CPU runs
    /// ([`crate::dem::isa`]; the same bits, to compare their speed: `grainrig bench --code`).
    /// `None`: the widest.
    pub code: Option<crate::dem::isa::Code>,
    /// Compute the touching pairs one at a time instead of
    /// [`LANES`](crate::contact::lanes::LANES) at a time ([`crate::dem::engine::World::set_lanes`];
    /// the same bits, to compare their speed: `grainrig bench --lanes on,off`).
    pub one_at_a_time: bool,
}

/// The settled bed and the box around it, ready for any operating point.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The settled bed.
    pub bed: Bed,
    /// True when this run packed it (no usable checkpoint).
    pub regenerated: bool,
    /// Its checkpoint file.
    pub bed_file: PathBuf,
    /// Why a checkpoint found was not used, if one was (the bed was re-packed).
    pub note: Option<String>,
    walls: Vec<Wall>,
    escape: Vec<Wall>,
    /// Open box, or where the lid was lowered.
    pub lid: String,
}

/// Find the scene's bed (a shipped checkpoint in `packing.bed_dir`, read only, or the bed
/// cache) or prepare it ([`packing`]), and build the box around it. The particles must fit
/// the box (refused up front, packing fraction named); a checkpoint that does not match
/// the scene is re-packed and the reason kept in [`Prepared::note`].
pub fn prepare(s: &ContainerScene) -> Result<Prepared> {
    let spec = packing_spec(s);
    let cache = s
        .packing
        .cache_dir
        .clone()
        .unwrap_or_else(packing::default_cache_dir);
    let l = packing::find_or_pack(&spec, Some(&s.packing.bed_dir), &cache)?;
    let bed = l.bed;
    let (lid_z, lid) = match s.box_.lid {
        Lid::Open => (None, "open-topped".to_string()),
        Lid::Lowered => {
            let h = s.box_.inner_size_m[2];
            (
                Some(h),
                format!(
                    "lid lowered to the box height z = {h:.4} m (gap to the highest sphere {:.2e} m)",
                    h - bed.metrics.top_m
                ),
            )
        }
    };
    let walls = packing::box_walls(s.box_.inner_size_m, lid_z);
    let escape = packing::escape_planes(
        &walls,
        match lid_z {
            None => Some(s.box_.inner_size_m[2] + s.box_.escape_height_m),
            Some(_) => None,
        },
    );
    Ok(Prepared {
        bed,
        regenerated: l.regenerated,
        bed_file: l.file,
        note: l.note,
        walls,
        escape,
        lid,
    })
}

/// Run one operating point from a prepared bed.
pub fn run_point(
    s: &ContainerScene,
    prep: &Prepared,
    p: &ShakePoint,
    o: &PointOptions,
) -> Result<PointResult> {
    let sw = Stopwatch::start();
    let dir = s.shaking.direction.vector().map_err(Error::Invalid)?;
    let dt_req = o.time_step_s.or(s.time_step_s);
    let (bed, kv) = super::contact_props::shaking_bed(s, &prep.bed, p.frequency_hz)?;
    let laws = match &s.contact_law {
        Some(spec) => super::contact_law::laws_at(
            spec,
            &bed.spec.pp,
            &bed.spec.pw,
            s.contact_model.normal_tension,
            p.frequency_hz,
            super::species::second_friction(s),
        )?,
        None => None,
    };
    let (walls, escape) = (prep.walls.clone(), prep.escape.clone());
    match laws {
        None if s.particles.second.is_some() => {
            let (pp, pw) = super::species::mixed_linear_laws(s);
            let world = bed.world_with(pp, pw, walls, escape, dt_req)?;
            shake(s, prep, p, o, sw, dir, world, kv, None)
        }
        None => {
            let world = bed.world(walls, escape, dt_req)?;
            shake(s, prep, p, o, sw, dir, world, kv, None)
        }
        Some((Laws::HertzMindlin(pp, pw), lp)) => {
            let world = bed.world_with(pp, pw, walls, escape, dt_req)?;
            shake(s, prep, p, o, sw, dir, world, kv, Some(lp))
        }
        Some((Laws::PronyHertz(l), lp)) => {
            let world = bed.world_with(l.0, l.1, walls, escape, dt_req)?;
            shake(s, prep, p, o, sw, dir, world, kv, Some(lp))
        }
        Some((Laws::MixedHertz(l), lp)) => {
            let world = bed.world_with(l.0, l.1, walls, escape, dt_req)?;
            shake(s, prep, p, o, sw, dir, world, kv, Some(lp))
        }
        Some((Laws::MixedProny(l), lp)) => {
            let world = bed.world_with(l.0, l.1, walls, escape, dt_req)?;
            shake(s, prep, p, o, sw, dir, world, kv, Some(lp))
        }
    }
}

/// Shake one operating point's world (under any contact law) and analyse it.
#[allow(clippy::too_many_arguments)]
fn shake<L: ContactLaw>(
    s: &ContainerScene,
    prep: &Prepared,
    p: &ShakePoint,
    o: &PointOptions,
    sw: Stopwatch,
    dir: V3,
    mut world: World<L>,
    kv: Option<super::contact_props::KvPoint>,
    contact_law: Option<super::contact_law::LawPoint>,
) -> Result<PointResult> {
    world.set_code(o.code.unwrap_or_else(crate::dem::isa::widest));
    world.set_lanes(!o.one_at_a_time);
    let dt = world.dt;
    // eq 6-17 on the settled bed's contacts at the start of shaking (what the step is
    // measured against in a work–precision study)
    let critical_dt = world.step_limit().map(|l| l.critical_s);
    let amp = p.amplitude_m();
    let motion = Sinusoid {
        amplitude_m: amp,
        frequency_hz: p.frequency_hz,
        direction: dir,
    };
    let m_box = s.box_.mass();
    let m_bed = world.total_mass();
    let g = V3::from(s.gravity_m_s2);
    let rig = s.rig.clone();
    let (k, c) = match &rig {
        Some(r) => {
            let wn = 2.0 * PI * r.suspension_frequency_hz;
            (
                m_box * wn * wn,
                2.0 * r.suspension_damping_ratio * m_box * wn,
            )
        }
        None => (0.0, 0.0),
    };
    let w = motion.omega();
    let mut drive = Drive {
        mode: s.shaking.mode,
        dir,
        motion,
        m_box,
        k,
        c,
        static_bed: m_bed * dir.dot(&g),
        dt,
        shaker_f0: (m_box + m_bed) * amp * w * w,
        x: 0.0,
        v_half: 0.0,
        x_prev: 0.0,
        record: rig.is_some(),
        force: Vec::new(),
        accel: Vec::new(),
    };
    world.set_box(motion.displacement(0.0), motion.displacement(-dt));
    if s.shaking.mode == DriveMode::Shaker {
        // Start on the steady-state orbit of M·ẍ + k·x = F₀ cos ωt (x = −X_ss cos ωt, at rest
        // at t = 0) so the soft suspension's rigid-body mode is not set ringing.
        let x0 = -drive.shaker_f0 / ((m_box + m_bed) * w * w - k);
        drive.x = x0;
        drive.x_prev = x0;
        world.set_box(V3::zeros(), V3::zeros());
        world.translate(dir * x0);
    }
    world.reset_ledger();
    let nsteps = (s.shaking.duration_s / dt).round() as u64;
    let outputs = s.output.clone().unwrap_or_default();
    let out_dir = o.output.dir.clone();
    let mut files_written = Vec::new();
    let want = |b: bool| b && out_dir.is_some();
    let ledger_every = outputs.ledger_every_steps.filter(|_| out_dir.is_some());
    let snap_every = outputs
        .snapshots_every_s
        .filter(|_| out_dir.is_some())
        .map(|t| ((t / dt).round() as u64).max(1));
    let mut stats = outputs.contact_stats.then(ContactStats::default);
    let mut bed_stats = outputs.contact_stats.then(|| {
        super::bed_stats::BedSampler::new(
            &prep.bed.positions,
            -g.try_normalize(0.0).unwrap_or(-V3::z()),
        )
    });
    let first_steady_step = (s.shaking.transient_s / dt).ceil() as u64;
    let mut vtk_series =
        (outputs.vtk_series && snap_every.is_some()).then(crate::rig::vtk::Series::default);
    // Ledger samples for the energy-trace analyser: every `m` steps (rig blocks, or 100).
    let m_block = match &rig {
        Some(r) => ((1.0 / (r.sample_rate_hz * dt)).round() as usize).max(1),
        None => ((2e-4 / dt).round() as usize).max(1),
    };
    let mut e_tot = vec![0.0];
    let mut e_fric = vec![0.0];
    let mut e_vn = vec![0.0];
    let mut e_vs = vec![0.0];
    let mut e_wall = vec![0.0];
    let mut ledger_rows: Vec<Ledger> = Vec::new();
    let sw_shake = Stopwatch::start();
    let mut bar = crate::progress::Progress::new("shaking", nsteps, "steps");
    for step in 1..=nsteps {
        world.step(&mut drive)?;
        bar.set(step);
        if let Some(st) = stats.as_mut() {
            st.sample(&world);
        }
        if (step as usize).is_multiple_of(m_block) {
            if let (Some(b), true) = (bed_stats.as_mut(), step >= first_steady_step) {
                b.sample(&world);
            }
            let l = world.ledger;
            e_tot.push(l.dissipated_j());
            e_fric.push(l.friction_j);
            e_vn.push(l.viscous_normal_j);
            e_vs.push(l.viscous_shear_j);
            e_wall.push(l.wall_work_j);
        }
        if let Some(k) = ledger_every {
            if step % k == 0 {
                ledger_rows.push(world.ledger);
            }
        }
        if let Some(k) = snap_every {
            if step % k == 0 {
                let what = format!("snapshot-{step:07}");
                if let Some(p) = o.output.file(&what, "csv") {
                    output::write_snapshot_csv(&world, &p)?;
                    files_written.push(p);
                }
                if outputs.vtk {
                    if let Some(p) = o.output.file(&what, "vtk") {
                        output::write_snapshot_vtk(&world, &p)?;
                        files_written.push(p);
                    }
                }
                if let Some(series) = vtk_series.as_mut() {
                    let files = (
                        o.output.file(&format!("{what}-particles"), "vtu"),
                        o.output.file(&format!("{what}-box"), "vtu"),
                    );
                    if let (Some(pp), Some(pb)) = files {
                        series.write(&world, s.box_.inner_size_m, &pp, &pb)?;
                        files_written.extend([pp, pb]);
                    }
                }
            }
        }
    }
    if let (Some(series), Some(p)) = (&vtk_series, o.output.file("snapshots", "pvd")) {
        series.write_pvd(&p)?;
        files_written.push(p);
    }
    bar.finish();
    let shake_s = sw_shake.seconds();
    let ledger = world.ledger;

    // Thesis method: slope of cumulative dissipation after the transient.
    let fs_e = 1.0 / (m_block as f64 * dt);
    let eopts = crate::signal::energy::EnergyOptions {
        frequency_hz: Some(p.frequency_hz),
        transient_end_s: Some(s.shaking.transient_s),
        ..Default::default()
    };
    let er = crate::signal::energy::analyse(
        fs_e,
        &[
            ("friction", &e_fric),
            ("viscous_normal", &e_vn),
            ("viscous_shear", &e_vs),
            ("wall_work", &e_wall),
        ],
        Some(&e_tot),
        &eopts,
    )?;
    let col = |name: &str| {
        er.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.power_w)
            .unwrap_or(f64::NAN)
    };
    let (pf, pvn, pvs) = (col("friction"), col("viscous_normal"), col("viscous_shear"));
    let p_in = col("wall_work");

    // Virtual instruments and the power-flow analyser.
    let mut rig_power = None;
    let mut rig_unc = None;
    let mut rig_rel = None;
    let mut rig_rel_d = None;
    let mut cal_phase = None;
    let mut rig_ceq = None;
    let mut rig_x = None;
    let skip_blocks = (s.shaking.transient_s * fs_e).ceil() as usize;
    let mut win_power = mean_rate_w(fs_e, &e_tot, skip_blocks, e_tot.len());
    let mut wall_power = mean_rate_w(fs_e, &e_wall, skip_blocks, e_wall.len());
    if let Some(r) = &rig {
        let tr = instrument(r, &drive.force, &drive.accel, dt, r.noise_seed)?;
        let mut popts = crate::signal::power::PowerOptions {
            frequencies_hz: vec![p.frequency_hz],
            window: crate::signal::spectrum::Window::Rect,
            ..Default::default()
        };
        if r.calibration {
            let (cf, ca) = empty_run(s, p, r, dt, dir, m_box, k, c)?;
            let ct = instrument(r, &cf, &ca, dt, r.noise_seed.wrapping_add(1))?;
            let cal = crate::signal::power::Calibration::from_signals(
                ct.fs_hz, &ct.force, &ct.accel, &popts,
            )?;
            popts.calibration = Some(cal);
        }
        let i0 = skip_blocks.min(tr.force.len());
        let pr = crate::signal::power::analyse(tr.fs_hz, &tr.force[i0..], &tr.accel[i0..], &popts)?;
        // Ledger over exactly the analysed samples.
        win_power = mean_rate_w(fs_e, &e_tot, i0, i0 + pr.samples_used);
        wall_power = mean_rate_w(fs_e, &e_wall, i0, i0 + pr.samples_used);
        rig_power = Some(pr.power_w);
        rig_unc = Some(pr.power_uncertainty_w);
        rig_rel = Some((pr.power_w - wall_power) / wall_power);
        rig_rel_d = Some((pr.power_w - win_power) / win_power);
        cal_phase = pr.tones.first().map(|t| t.calibration_phase_rad);
        rig_ceq = Some(pr.ceq_n_s_per_m);
        rig_x = Some(pr.displacement_amplitude_m);
        if want(outputs.traces) {
            if let Some(p) = o.output.file("traces", "csv") {
                let mut t = Trace::uniform(tr.force.len(), tr.fs_hz);
                t.set_channel("force_n", tr.force.clone())?;
                t.set_channel("accel_m_s2", tr.accel.clone())?;
                t.write_csv(&p)?;
                files_written.push(p);
            }
        }
    }
    if let (false, Some(p)) = (ledger_rows.is_empty(), o.output.file("ledger", "csv")) {
        let mut t = Trace::new(ledger_rows.iter().map(|l| l.time_s).collect());
        let cols: [LedgerColumn; 12] = [
            ("dissipated_friction_j", |l| l.friction_j),
            ("dissipated_viscous_normal_j", |l| l.viscous_normal_j),
            ("dissipated_viscous_shear_j", |l| l.viscous_shear_j),
            ("dissipated_total_j", |l| l.dissipated_j()),
            ("wall_work_j", |l| l.wall_work_j),
            ("kinetic_translational_j", |l| l.kinetic_translational_j),
            ("kinetic_rotational_j", |l| l.kinetic_rotational_j),
            ("gravitational_j", |l| l.gravitational_j),
            ("spring_normal_j", |l| l.spring_normal_j),
            ("spring_shear_j", |l| l.spring_shear_j),
            ("residual_j", |l| l.residual_j()),
            ("local_damping_j", |l| l.local_damping_j),
        ];
        for (name, f) in cols {
            t.set_channel(name, ledger_rows.iter().map(f).collect())?;
        }
        t.write_csv(&p)?;
        files_written.push(p);
    }
    let total = er.total.power_w;
    // Steady state: where dissipation and the walls' input agree (the bed has stopped
    // releasing stored energy); too short or unsteady records say so.
    let steady = crate::signal::steady::detect(
        fs_e,
        &e_tot,
        &e_wall,
        &crate::signal::steady::SteadyOptions::at(p.frequency_hz),
    )
    .ok();
    let (headline_power_w, headline_power_w_uncertainty, headline_steady, headline_basis) =
        headline(total, er.total.power_uncertainty_w, steady.as_ref());
    Ok(PointResult {
        headline_power_w,
        headline_power_w_uncertainty,
        headline_steady,
        headline_basis,
        frequency_hz: p.frequency_hz,
        amplitude_m: amp,
        gamma: crate::units::gamma(p.frequency_hz, amp),
        power_w: total,
        power_w_uncertainty: er.total.power_uncertainty_w,
        input_power_w: p_in,
        friction_power_w: pf,
        viscous_power_w: pvn + pvs,
        viscous_normal_power_w: pvn,
        viscous_shear_power_w: pvs,
        // An elastic, frictionless bed dissipates nothing: its friction share is 0, not 0/0.
        friction_fraction: if total != 0.0 { pf / total } else { 0.0 },
        ledger_window_power_w: win_power,
        wall_power_w: wall_power,
        ledger_residual_j: ledger.residual_j(),
        ledger_closure_rel_error: ledger.relative_closure_error(),
        dissipated_j: ledger.dissipated_j(),
        rig_power_w: rig_power,
        rig_power_w_uncertainty: rig_unc,
        rig_vs_ledger_rel_diff: rig_rel,
        rig_vs_ledger_dissipation_rel_diff: rig_rel_d,
        stored_energy_release_w: win_power - wall_power,
        calibration_phase_rad: cal_phase,
        rig_ceq_n_s_per_m: rig_ceq,
        rig_displacement_m: rig_x,
        coordination_number: stats.map(|s| s.coordination_number()),
        sliding_fraction: stats.map(|s| s.sliding_fraction()),
        steps: nsteps,
        time_step_s: dt,
        critical_time_step_s: critical_dt,
        time_step_fraction: critical_dt.map(|c| dt / c),
        particle_steps_per_s: (nsteps as f64 * world.len() as f64) / shake_s.max(1e-12),
        run_time_s: sw.seconds(),
        reference_power_w: p.reference_power_w,
        reference_friction_fraction: p.reference_friction_fraction,
        halved_dt: None,
        contact_properties: kv,
        contact_law,
        phase_statistics: bed_stats.and_then(|b| b.finish()),
        steady,
        files_written,
        ledger,
    })
}

/// The headline power: the steady-state value when the run reached steady state
/// ([`crate::signal::steady`]: dissipation and wall input agree within 2 % or their
/// uncertainty), else the after-transient slope, flagged, with a suggested duration.
fn headline(
    slope_w: f64,
    slope_u: f64,
    st: Option<&crate::signal::steady::SteadyState>,
) -> (f64, f64, bool, String) {
    match st {
        Some(st) if st.steady => (
            st.power_w,
            st.power_w_uncertainty,
            true,
            format!(
                "steady from t = {:.3} s ({} cycles): dissipation and wall input {:.4} W agree \
                 ({:+.1} %); transient excess {:.1} % of all dissipation",
                st.start_s,
                st.cycles,
                st.input_power_w,
                100.0 * st.relative_difference,
                100.0 * st.transient_share
            ),
        ),
        Some(st) => (
            slope_w,
            slope_u,
            false,
            format!(
                "NOT STEADY: dissipation ({:.4} W) and wall input ({:.4} W) still differ by \
                 {:.1} % over the last {} cycles; the value is the slope after the transient; \
                 run about {:.2} s",
                st.power_w,
                st.input_power_w,
                100.0 * st.relative_difference,
                st.cycles,
                st.suggested_duration_s.unwrap_or(0.0)
            ),
        ),
        None => (
            slope_w,
            slope_u,
            false,
            "NOT STEADY: too few whole cycles to judge (at least 5); the value is the slope \
             after the transient"
                .to_string(),
        ),
    }
}

/// Refuse, before the bed is packed, a shaking window too short for the rig's power-flow
/// uncertainty: it needs [`MIN_SEGMENTS`] (two) whole cycles of the drive after
/// `shaking.transient_s` (segments of whole periods), else the run would end, after
/// packing and shaking, without a finite uncertainty to report. (`grainrig bench` times
/// shorter windows on purpose and does not call this.)
fn check_window(s: &ContainerScene, pts: &[ShakePoint]) -> Result<()> {
    if s.rig.is_none() {
        return Ok(());
    }
    let window = s.shaking.duration_s - s.shaking.transient_s;
    let need = MIN_SEGMENTS as f64;
    for p in pts {
        let cycles = window * p.frequency_hz;
        if cycles < need - 1e-9 {
            return Err(crate::error::InputError::key(
                "shaking.duration_s",
                format!(
                    "{} s leaves {window:.4} s after shaking.transient_s = {} s, {cycles:.2} \
                     cycles of the {} Hz drive; the rig's power-flow uncertainty needs \
                     {MIN_SEGMENTS} whole cycles: make shaking.duration_s at least {:.4} s",
                    s.shaking.duration_s,
                    s.shaking.transient_s,
                    p.frequency_hz,
                    s.shaking.transient_s + need / p.frequency_hz
                ),
            )
            .into());
        }
    }
    Ok(())
}

/// Run a container scene: settle (or load) the bed, run every operating point (in
/// parallel when there are several; results do not depend on the thread count) and, with
/// `halve_dt`, every point again at half the time step as the time-step error estimate.
pub fn run(s: &ContainerScene, o: &PointOptions, halve_dt: bool) -> Result<ContainerResult> {
    use rayon::prelude::*;
    let sw = Stopwatch::start();
    let pts = points(s);
    check_window(s, &pts)?;
    let prep = prepare(s)?;
    let many = pts.len() > 1;
    let results: Vec<Result<PointResult>> = pts
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let mut po = o.clone();
            if many {
                po.output = o.output.tagged(&format!("point{:02}", i + 1));
            }
            let mut r = run_point(s, &prep, p, &po)?;
            if halve_dt {
                let h = run_point(
                    s,
                    &prep,
                    p,
                    &PointOptions {
                        time_step_s: Some(0.5 * r.time_step_s),
                        output: OutputPlan::default(),
                        code: po.code,
                        one_at_a_time: po.one_at_a_time,
                    },
                )?;
                r.halved_dt = Some(HalvedPoint {
                    time_step_s: h.time_step_s,
                    power_w: h.power_w,
                    power_dt_error_w: (r.power_w - h.power_w).abs(),
                    ledger_closure_rel_error: h.ledger_closure_rel_error,
                });
            }
            Ok(r)
        })
        .collect();
    let points = results.into_iter().collect::<Result<Vec<_>>>()?;
    let dt = points
        .first()
        .map(|p| p.time_step_s)
        .or(o.time_step_s)
        .or(s.time_step_s)
        .unwrap_or(f64::NAN);
    Ok(ContainerResult {
        title: s
            .title
            .clone()
            .unwrap_or_else(|| "shaken container (DEM)".into()),
        time_step_s: dt,
        drive_mode: s.shaking.mode,
        box_mass_kg: s.box_.mass(),
        lid: prep.lid.clone(),
        bed_regenerated: prep.regenerated,
        bed_file: prep.bed_file.clone(),
        bed_unbalanced_ratio: prep.bed.unbalanced_ratio,
        bed_mean_contact_force_n: prep.bed.mean_contact_force_n,
        bed_top_m: prep.bed.bed_top_m,
        bed_note: prep.note.clone(),
        bed: prep.bed.metrics,
        bed_compaction: BedCompaction {
            taps: prep.bed.compaction.taps,
            converged: prep.bed.compaction.converged,
            height_before_m: prep.bed.compaction.height_before_m,
            final_drift_d: prep.bed.compaction.final_drift_d,
            at_rest: prep.bed.compaction.at_rest,
            final_kinetic_j: prep.bed.compaction.final_kinetic_j,
        },
        bed_tiles: prep
            .bed
            .tiled_from
            .as_ref()
            .zip(prep.bed.spec.tiles)
            .map(|(f, t)| BedTiles {
                tiles: [t.x, t.y],
                tile_count: f.tile_count,
                tile_packing_fraction: f.tile_metrics.packing_fraction,
                tile_coordination_number: f.tile_metrics.coordination_number,
                joined_packing_fraction: f.joined_metrics.packing_fraction,
                heal_taps: t.taps,
                heal_steps: f.heal_steps,
            }),
        reference_source: s.reference.as_ref().map(|r| r.source.clone()),
        points,
        run_time_s: sw.seconds(),
    })
}

/// Run one operating point of a scene at a given frequency and amplitude (for sweeps from
/// other modules, e.g. low-amplitude studies). The scene's own operating points are ignored.
pub fn run_at(s: &ContainerScene, point: &ShakePoint, o: &PointOptions) -> Result<PointResult> {
    let prep = prepare(s)?;
    run_point(s, &prep, point, o)
}

/// Run a list of operating points from one settled bed, in parallel, results in order.
pub fn sweep(
    s: &ContainerScene,
    list: &[ShakePoint],
    o: &PointOptions,
) -> Result<Vec<PointResult>> {
    use rayon::prelude::*;
    let prep = prepare(s)?;
    list.par_iter().map(|p| run_point(s, &prep, p, o)).collect()
}
