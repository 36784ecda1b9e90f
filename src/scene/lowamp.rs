//! `kind = "lowamp"`: the chapter-4 equivalent solid ([`crate::lowamp::experiment`]) and,
//! with a `[dem]` section, the same operating points through the DEM container rig
//! ([`super::lowamp_dem`]) — the one kind that joins a model and a rig, which is why it is
//! composed here rather than in either.

use super::lowamp_dem::{self, DemRatio, DemSpec};
use super::material::MaterialSpec;
use super::{Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::Result;
use crate::lowamp::experiment::spec::{
    CavitySpec, CompareSpec, GrainSpec, ModesSpec, PackingSpec, PressureSpec, SweepSpec, WaltonSpec,
};
use crate::lowamp::experiment::{
    self, agreement_band, ComparisonRow, LowampResult, LowampSpec, LowampStudy, LOW_AMPLITUDE_GAMMA,
};
use crate::lowamp::modal::ModalModel;
use crate::material::Viscoelastic;
use crate::report::{Report, Stopwatch};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A whole `lowamp` scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowampScene {
    /// Always `"lowamp"`.
    pub kind: String,
    /// Title of the report.
    pub title: Option<String>,
    /// Where to write the C_eq table (relative to the scene; overridden by `--out-dir`).
    pub output_dir: Option<PathBuf>,
    /// The cavity.
    pub cavity: CavitySpec,
    /// The grains.
    pub grains: GrainSpec,
    /// The packing.
    #[serde(default)]
    pub packing: PackingSpec,
    /// The confining pressure.
    #[serde(default)]
    pub pressure: PressureSpec,
    /// The particle material.
    pub material: MaterialSpec,
    /// Walton options.
    #[serde(default)]
    pub walton: WaltonSpec,
    /// The mode set.
    pub modes: ModesSpec,
    /// The sweep.
    pub sweep: SweepSpec,
    /// Optional reference table.
    pub compare: Option<CompareSpec>,
    /// Optional: the same operating points through the DEM container rig.
    pub dem: Option<DemSpec>,
}

/// Read a `lowamp` scene and build its study (paths resolved against the scene file).
pub fn load(doc: &SceneDoc) -> Result<(LowampScene, LowampStudy)> {
    let sc: LowampScene = doc.deserialize()?;
    let material = sc.material.build(doc, "material")?;
    let mut modes = sc.modes.clone();
    modes.file = doc.resolve(&modes.file);
    let compare = sc.compare.clone().map(|mut c| {
        c.table = doc.resolve(&c.table);
        c
    });
    let spec = LowampSpec {
        title: sc.title.clone(),
        cavity: sc.cavity.clone(),
        grains: sc.grains.clone(),
        packing: sc.packing.clone(),
        pressure: sc.pressure.clone(),
        walton: sc.walton.clone(),
        modes,
        sweep: sc.sweep.clone(),
        compare,
    };
    let study = LowampStudy::build(spec, material).map_err(|e| doc.locate(e))?;
    Ok((sc, study))
}

/// One DEM operating point beside the modal model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemPointOut {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Γ = Xω²/g.
    pub gamma: f64,
    /// DEM power less the background, W.
    pub dem_power_w: f64,
    /// Its uncertainty (energy slope and background in quadrature), W.
    pub dem_power_w_uncertainty: f64,
    /// DEM power before the background subtraction, W.
    pub dem_raw_power_w: f64,
    /// Background subtracted, W.
    pub dem_background_power_w: f64,
    /// The point came from the reference table's low-amplitude rows.
    pub from_reference_table: bool,
    /// DEM friction fraction.
    pub dem_friction_fraction: f64,
    /// DEM C_eq (eq 4-15), N·s/m.
    pub dem_ceq_n_s_per_m: f64,
    /// DEM ledger closure.
    pub dem_ledger_closure_rel_error: f64,
    /// The rig's power-flow result, if the instruments were kept, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dem_rig_power_w: Option<f64>,
    /// DEM run time of the point, s.
    pub dem_run_time_s: f64,
    /// Modal-model power, W.
    pub model_power_w: f64,
    /// Modal C_eq, N·s/m.
    pub model_ceq_n_s_per_m: f64,
    /// Modal / DEM power.
    pub model_over_dem: f64,
    /// Reference power at the point, if any, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_power_w: Option<f64>,
}

/// The DEM route of a `lowamp` scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemComparison {
    /// The container scene used.
    pub scene: PathBuf,
    /// Spheres.
    pub particles: usize,
    /// Box interior, m.
    pub box_inner_size_m: [f64; 3],
    /// Shaking per point, s.
    pub duration_s: f64,
    /// Transient excluded, s.
    pub transient_s: f64,
    /// Background dissipation subtracted (X = 1e-12 m), W, when the scene runs one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub background_power_w: Option<f64>,
    /// Its uncertainty, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub background_power_w_uncertainty: Option<f64>,
    /// The points.
    pub points: Vec<DemPointOut>,
    /// Points where the DEM does not resolve the power (P ≤ 2σ).
    pub unresolved: Vec<String>,
    /// Agreement of the modal model with the DEM in words.
    pub agreement: String,
    /// Runs of agreeing frequencies, [first, last] Hz.
    pub agreement_runs_hz: Vec<[f64; 2]>,
    /// DEM amplitude ratios (Table 4.1 pairs).
    pub amplitude_ratios: Vec<DemRatio>,
    /// Wall-clock time of the DEM sweep, s.
    pub run_time_s: f64,
}

/// The result of a `lowamp` scene: the model, and the DEM route when asked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LowampOutcome {
    /// The equivalent-solid model.
    #[serde(flatten)]
    pub model: LowampResult,
    /// The same points through the DEM container rig.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dem: Option<DemComparison>,
}

/// Load and run a `lowamp` scene (`--halve-dt` has no meaning here: nothing is time-stepped).
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let clock = Stopwatch::start();
    let (sc, study) = load(doc)?;
    let scene_dir = sc.output_dir.as_ref().map(|p| doc.resolve(p));
    let plan = opts.checked_plan(&doc.stem(), scene_dir.as_deref())?;
    let mut model = experiment::evaluate(&study, &plan)?;
    let dem = match &sc.dem {
        Some(spec) => Some(dem_route(doc, &study, &model, spec, &sc)?),
        None => None,
    };
    let dem_points: Vec<(f64, f64)> = dem
        .as_ref()
        .map(|d| {
            d.points
                .iter()
                .filter(|p| p.dem_power_w > 0.0)
                .map(|p| (p.frequency_hz, p.dem_ceq_n_s_per_m))
                .collect()
        })
        .unwrap_or_default();
    let figs = experiment::figures::draw(
        &study,
        &model,
        Some(("grainrig DEM container rig", &dem_points)),
        &plan,
    )?;
    model.files_written.extend(figs);
    model.run_time_s = clock.seconds();
    let res = LowampOutcome { model, dem };
    let mut report = experiment::report::report(&res.model);
    if let Some(d) = &res.dem {
        dem_report(&mut report, d);
    }
    report.row("run time", res.model.run_time_s, "s");
    report.files(&res.model.files_written);
    // The JSON is the whole outcome (model and DEM route).
    let mut full = Report::for_result(res.model.title.clone(), &res);
    full.absorb_table(report);
    Ok(Outcome {
        result: SceneResult::Lowamp(Box::new(res)),
        report: full,
        warnings: Vec::new(),
    })
}

fn dem_route(
    doc: &SceneDoc,
    study: &LowampStudy,
    model_res: &LowampResult,
    spec: &DemSpec,
    sc: &LowampScene,
) -> Result<DemComparison> {
    let mat: &(dyn Viscoelastic + Send + Sync) = study.material.response.as_ref();
    let model = ModalModel::new(study.solid(mat), study.modes.clone(), study.modal_options)?;
    let rows = model_res
        .comparison
        .as_ref()
        .map(|c| c.rows.clone())
        .unwrap_or_default();
    let low_rows: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.low_amplitude)
        .map(|r| (r.frequency_hz, r.amplitude_m))
        .collect();
    let plan = lowamp_dem::plan(doc, spec, &low_rows)?;
    let clock = Stopwatch::start();
    let (drows, ratios) = lowamp_dem::run(
        &plan,
        &|f, x| model.power_w(f, x),
        &|f, x| {
            rows.iter()
                .find(|r| r.frequency_hz == f && r.amplitude_m == x)
                .map(|r| r.reference_power_w)
        },
        crate::io::OutputPlan::default(),
    )?;
    let run_time_s = clock.seconds();
    let mut crows = Vec::new();
    let points: Vec<DemPointOut> = drows
        .iter()
        .map(|r| {
            crows.push(ComparisonRow {
                frequency_hz: r.frequency_hz,
                amplitude_m: r.amplitude_m,
                reference_power_w: r.dem_power_w(),
                friction_fraction: r.dem.friction_fraction,
                model_power_w: r.model_power_w,
                model_constant_power_w: f64::NAN,
                // the reference table's low-amplitude rows (or Γ ≤ 0.3 for other points),
                // where the DEM resolves the power (P > 2σ)
                low_amplitude: (r.from_reference
                    || (sc.compare.is_none() && r.gamma <= LOW_AMPLITUDE_GAMMA))
                    && r.dem_power_w() > 2.0 * r.dem_power_uncertainty_w(),
            });
            DemPointOut {
                frequency_hz: r.frequency_hz,
                amplitude_m: r.amplitude_m,
                gamma: r.gamma,
                dem_power_w: r.dem_power_w(),
                dem_power_w_uncertainty: r.dem_power_uncertainty_w(),
                dem_raw_power_w: r.dem.power_w,
                dem_background_power_w: r.background_power_w,
                from_reference_table: r.from_reference,
                dem_friction_fraction: r.dem.friction_fraction,
                dem_ceq_n_s_per_m: r.dem_ceq_n_s_per_m(),
                dem_ledger_closure_rel_error: r.dem.ledger_closure_rel_error,
                dem_rig_power_w: r.dem.rig_power_w,
                dem_run_time_s: r.dem.run_time_s,
                model_power_w: r.model_power_w,
                model_ceq_n_s_per_m: r.model_ceq_n_s_per_m(),
                model_over_dem: r.model_power_w / r.dem_power_w(),
                reference_power_w: r.reference_power_w,
            }
        })
        .collect();
    let factor = sc
        .compare
        .as_ref()
        .map(|c| c.agreement_factor)
        .unwrap_or(2.0);
    let band = agreement_band(&crows, factor);
    let runs: Vec<String> = band
        .runs_hz
        .iter()
        .map(|&(a, b)| {
            if a == b {
                format!("{a} Hz")
            } else {
                format!("{a}–{b} Hz")
            }
        })
        .collect();
    let unresolved: Vec<String> = drows
        .iter()
        .filter(|r| r.dem_power_w() <= 2.0 * r.dem_power_uncertainty_w())
        .map(|r| format!("{} Hz/{:.0e} m", r.frequency_hz, r.amplitude_m))
        .collect();
    let agreement = if !crows.iter().any(|r| r.low_amplitude) {
        "modal model vs DEM: no resolved low-amplitude reference point to compare".to_string()
    } else if runs.is_empty() {
        format!(
            "modal model nowhere within ×{factor} of the DEM on the resolved low-amplitude points"
        )
    } else {
        format!(
            "modal model within ×{factor} of the DEM (background-corrected) on the reference's resolved low-amplitude points at {}; not at {:?} Hz",
            runs.join(", "),
            band.disagreeing_hz
        )
    };
    let first = drows.first();
    Ok(DemComparison {
        scene: spec.scene.clone(),
        particles: plan.scene.particles.count,
        box_inner_size_m: plan.scene.box_.inner_size_m,
        duration_s: plan.scene.shaking.duration_s,
        transient_s: plan.scene.shaking.transient_s,
        background_power_w: first
            .filter(|_| plan.background)
            .map(|r| r.background_power_w),
        background_power_w_uncertainty: first
            .filter(|_| plan.background)
            .map(|r| r.background_uncertainty_w),
        points,
        unresolved,
        agreement,
        agreement_runs_hz: band.runs_hz.iter().map(|r| [r.0, r.1]).collect(),
        amplitude_ratios: ratios,
        run_time_s,
    })
}

fn dem_report(rep: &mut Report, d: &DemComparison) {
    let b = &d.box_inner_size_m;
    rep.line(format!(
        "DEM container rig ({}): {} spheres in a {:.0} × {:.0} × {:.0} mm box, {} s shaking ({} s transient), {} points in {:.1} s",
        d.scene.display(),
        d.particles,
        b[0] * 1e3,
        b[1] * 1e3,
        b[2] * 1e3,
        d.duration_s,
        d.transient_s,
        d.points.len(),
        d.run_time_s
    ));
    if let (Some(bg), Some(u)) = (d.background_power_w, d.background_power_w_uncertainty) {
        rep.row_pm("DEM background (X = 1e-12 m), subtracted", bg, u, "W");
    }
    rep.line("  f (Hz)  X (m)  Γ  P_DEM (W)  ± (W)  friction  P_modal (W)  modal/DEM  P_ref (W)  ledger closure");
    for r in &d.points {
        rep.line(format!(
            "  {:6.1}  {:8.1e}  {:6.3}  {:10.3e}  {:8.1e}  {:5.3}  {:10.3e}  {:7.3}  {}  {:8.1e}",
            r.frequency_hz,
            r.amplitude_m,
            r.gamma,
            r.dem_power_w,
            r.dem_power_w_uncertainty,
            r.dem_friction_fraction,
            r.model_power_w,
            r.model_over_dem,
            r.reference_power_w
                .map(|p| format!("{p:9.2e}"))
                .unwrap_or_else(|| "        -".into()),
            r.dem_ledger_closure_rel_error
        ));
    }
    rep.row("DEM sweep run time", d.run_time_s, "s");
    if !d.unresolved.is_empty() {
        rep.line(format!(
            "DEM power not resolved (P ≤ 2σ of the energy slope and background) at {}",
            d.unresolved.join(", ")
        ));
    }
    rep.line(d.agreement.clone());
    if !d.amplitude_ratios.is_empty() {
        rep.line("DEM amplitude independence (Table 4.1): f (Hz)  X_low → X_high  Γ_high  C_eq ratio DEM ±  friction low → high  thesis measured  modal");
        for q in &d.amplitude_ratios {
            rep.line(format!(
                "  {:6.1}  {:.1e} → {:.1e}  {:5.3}{}  {:6.3} ± {:5.3}  {:6.4} → {:6.4}  {}  1.000",
                q.frequency_hz,
                q.x_low_m,
                q.x_high_m,
                q.gamma_high,
                if q.gamma_high > LOW_AMPLITUDE_GAMMA {
                    "*"
                } else {
                    " "
                },
                q.dem_ratio,
                q.dem_ratio_uncertainty,
                q.friction_fraction_low,
                q.friction_fraction_high,
                q.measured_ratio
                    .map(|m| format!("{m:5.2}"))
                    .unwrap_or_else(|| "    -".into())
            ));
        }
        if d.amplitude_ratios
            .iter()
            .any(|q| q.gamma_high > LOW_AMPLITUDE_GAMMA)
        {
            rep.line(format!(
                "  * the higher amplitude is above Γ = {} (section 4.4.2's solid-zone limit): contacts open and slide there, and C_eq need not stay constant",
                LOW_AMPLITUDE_GAMMA
            ));
        }
    }
}
