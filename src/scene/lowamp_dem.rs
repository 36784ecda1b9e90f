//! The low-amplitude sweep through the DEM container rig (thesis sections 6.3 and 4.4), the
//! `[dem]` section of a `lowamp` scene: the same operating points as the modal model — the low-amplitude rows of a reference
//! table (Table 6.1) and the amplitude pairs of Table 4.1 — run by
//! [`crate::rig::container::sweep`] from one settled bed, so that modal-model, DEM and
//! reference powers stand side by side on the same axes, and the DEM's own amplitude ratio
//! C_eq(high)/C_eq(low) can be set beside the thesis's measured ratios.
//!
//! The DEM power is the container rig's energy-trace slope (the thesis's PFC method) with its
//! block-slope uncertainty. The container scene supplies the box, spheres, contacts and
//! packing; this module only overrides the shaking duration and (by default) drops the virtual
//! instruments, whose traces the comparison does not read.

use super::SceneDoc;
use crate::error::{InputError, Result};
use crate::lowamp::modal::{ceq_from_power, gamma};
use crate::rig::container::{self, PointOptions, PointResult, ShakePoint};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `[dem]` of a lowamp scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemSpec {
    /// A container scene (`kind = "container"`), relative to the lowamp scene.
    pub scene: PathBuf,
    /// Run at the `[compare]` table's low-amplitude rows (default true).
    #[serde(default = "yes")]
    pub compare_rows: bool,
    /// Amplitude pairs to run (columns frequency_hz, x_low_m, x_high_m and optionally
    /// ceq_high_over_low, as Table 4.1).
    pub amplitude_pairs: Option<PathBuf>,
    /// Further operating points, `[[frequency_hz, amplitude_m], …]`.
    #[serde(default)]
    pub points: Vec<[f64; 2]>,
    /// Override the shaking duration, s.
    pub duration_s: Option<f64>,
    /// Override the start-up transient excluded from the power window, s.
    pub transient_s: Option<f64>,
    /// Keep the container scene's virtual instruments (`[rig]`); default false.
    #[serde(default)]
    pub instruments: bool,
    /// Also run the bed with a negligible drive (X = 1e-12 m) and subtract its dissipation
    /// (residual creep of the settled bed, not caused by the drive) from every point;
    /// default true. At X = 1e-7 m the drive's power is of the same order as this background.
    #[serde(default = "yes")]
    pub background_run: bool,
}

/// Amplitude of the background run, m (drive power ∝ X², negligible).
pub const BACKGROUND_AMPLITUDE_M: f64 = 1e-12;

fn yes() -> bool {
    true
}

/// One DEM operating point beside the modal model.
#[derive(Debug, Clone)]
pub struct DemRow {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Displacement amplitude, m.
    pub amplitude_m: f64,
    /// Γ = Xω²/g.
    pub gamma: f64,
    /// The container rig's result.
    pub dem: PointResult,
    /// Modal-model power, W.
    pub model_power_w: f64,
    /// Reference power at this point, if the reference table has one, W.
    pub reference_power_w: Option<f64>,
    /// Background dissipation subtracted (0 without a background run), W.
    pub background_power_w: f64,
    /// Its uncertainty, W.
    pub background_uncertainty_w: f64,
    /// The point came from the reference table's low-amplitude rows.
    pub from_reference: bool,
}

impl DemRow {
    /// DEM power less the background, W.
    pub fn dem_power_w(&self) -> f64 {
        self.dem.power_w - self.background_power_w
    }
    /// Uncertainty of [`DemRow::dem_power_w`] (energy-slope and background in quadrature), W.
    pub fn dem_power_uncertainty_w(&self) -> f64 {
        self.dem
            .power_w_uncertainty
            .hypot(self.background_uncertainty_w)
    }
    /// DEM C_eq (eq 4-15) from the background-corrected power, N·s/m.
    pub fn dem_ceq_n_s_per_m(&self) -> f64 {
        ceq_from_power(self.dem_power_w(), self.frequency_hz, self.amplitude_m)
    }
    /// Modal C_eq, N·s/m.
    pub fn model_ceq_n_s_per_m(&self) -> f64 {
        ceq_from_power(self.model_power_w, self.frequency_hz, self.amplitude_m)
    }
}

/// A Table 4.1 pair through the DEM.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DemRatio {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Lower amplitude, m.
    pub x_low_m: f64,
    /// Higher amplitude, m.
    pub x_high_m: f64,
    /// DEM C_eq(high)/C_eq(low).
    pub dem_ratio: f64,
    /// Its uncertainty from the two power uncertainties (first order).
    pub dem_ratio_uncertainty: f64,
    /// The thesis's measured ratio, if given.
    pub measured_ratio: Option<f64>,
    /// Γ = Xω²/g at the higher amplitude: the thesis takes the bed as a solid below
    /// [`crate::lowamp::experiment::LOW_AMPLITUDE_GAMMA`] = 0.3 (section 4.4.2).
    pub gamma_high: f64,
    /// The DEM's friction share of the dissipation at the lower amplitude.
    pub friction_fraction_low: f64,
    /// … and at the higher.
    pub friction_fraction_high: f64,
}

/// The operating points and the amplitude pairs a `[dem]` section asks for.
pub struct DemPlan {
    /// The container scene, adjusted.
    pub scene: container::ContainerScene,
    /// Operating points, (f, X), unique, in order of first appearance.
    pub points: Vec<(f64, f64)>,
    /// Amplitude pairs (f, X_low, X_high, measured ratio).
    pub pairs: Vec<(f64, f64, f64, Option<f64>)>,
    /// How many leading points came from the reference table.
    pub from_reference: usize,
    /// Run a background point.
    pub background: bool,
}

/// Build the plan: load the container scene and gather the points.
pub fn plan(doc: &SceneDoc, spec: &DemSpec, compare_points: &[(f64, f64)]) -> Result<DemPlan> {
    let cdoc = SceneDoc::read(&doc.resolve(&spec.scene))?;
    let mut scene = super::container::load(&cdoc)?;
    if let Some(d) = spec.duration_s {
        scene.shaking.duration_s = d;
    }
    if let Some(t) = spec.transient_s {
        scene.shaking.transient_s = t;
    }
    if !(scene.shaking.duration_s > scene.shaking.transient_s && scene.shaking.transient_s >= 0.0) {
        return Err(doc.locate(
            InputError::key(
                "dem.duration_s",
                format!(
                    "DEM shaking duration {} s must exceed its transient {} s",
                    scene.shaking.duration_s, scene.shaking.transient_s
                ),
            )
            .into(),
        ));
    }
    if !spec.instruments {
        scene.rig = None;
    }
    let mut points: Vec<(f64, f64)> = Vec::new();
    let add = |p: (f64, f64), points: &mut Vec<(f64, f64)>| {
        if !points.iter().any(|q| q.0 == p.0 && q.1 == p.1) {
            points.push(p);
        }
    };
    if spec.compare_rows {
        for &p in compare_points {
            add(p, &mut points);
        }
    }
    let from_reference = points.len();
    let mut pairs = Vec::new();
    if let Some(t) = &spec.amplitude_pairs {
        let tp = doc.resolve(t);
        let text = crate::io::read_to_string(&tp)?;
        let rows =
            crate::table::parse_columns(&tp, &text, &["frequency_hz", "x_low_m", "x_high_m"])?;
        let has_ratio = crate::table::has_column(&text, "ceq_high_over_low");
        let ratios: Vec<Option<f64>> = if has_ratio {
            crate::table::parse_columns(&tp, &text, &["ceq_high_over_low"])?
                .iter()
                .map(|r| Some(r.values[0]))
                .collect()
        } else {
            vec![None; rows.len()]
        };
        for (r, m) in rows.iter().zip(ratios) {
            let (f, lo, hi) = (r.values[0], r.values[1], r.values[2]);
            for (v, name) in [(f, "frequency_hz"), (lo, "x_low_m"), (hi, "x_high_m")] {
                if v <= 0.0 {
                    return Err(InputError::new(&tp, "must be positive")
                        .at_line(r.line)
                        .field(name)
                        .into());
                }
            }
            add((f, lo), &mut points);
            add((f, hi), &mut points);
            pairs.push((f, lo, hi, m));
        }
    }
    for (i, p) in spec.points.iter().enumerate() {
        if !(p[0] > 0.0 && p[0].is_finite() && p[1] > 0.0 && p[1].is_finite()) {
            return Err(doc.locate(
                InputError::key(
                    format!("dem.points[{i}]"),
                    format!("point {} must have positive frequency and amplitude", i + 1),
                )
                .into(),
            ));
        }
        add((p[0], p[1]), &mut points);
    }
    Ok(DemPlan {
        scene,
        points,
        pairs,
        from_reference,
        background: spec.background_run,
    })
}

/// Run the plan through the container rig (in parallel, one settled bed) and put the modal
/// model's power and the reference power beside each point.
pub fn run(
    plan: &DemPlan,
    model_power_w: &dyn Fn(f64, f64) -> f64,
    reference_power_w: &dyn Fn(f64, f64) -> Option<f64>,
    output: crate::io::OutputPlan,
) -> Result<(Vec<DemRow>, Vec<DemRatio>)> {
    let mut all = plan.points.clone();
    if plan.background {
        let f = all.first().map(|p| p.0).unwrap_or(100.0);
        all.push((f, BACKGROUND_AMPLITUDE_M));
    }
    let list: Vec<ShakePoint> = all
        .iter()
        .map(|&(f, x)| ShakePoint {
            frequency_hz: f,
            acceleration_amplitude_g: None,
            displacement_amplitude_m: Some(x),
            reference_power_w: reference_power_w(f, x),
            reference_friction_fraction: None,
        })
        .collect();
    let opts = PointOptions {
        time_step_s: None,
        output,
        code: None,
        one_at_a_time: false,
    };
    let mut results = container::sweep(&plan.scene, &list, &opts)?;
    let (bg, bgu) = if plan.background {
        match results.pop() {
            Some(b) => (b.power_w, b.power_w_uncertainty),
            None => (0.0, 0.0),
        }
    } else {
        (0.0, 0.0)
    };
    let rows: Vec<DemRow> = plan
        .points
        .iter()
        .zip(results)
        .enumerate()
        .map(|(i, (&(f, x), dem))| DemRow {
            frequency_hz: f,
            amplitude_m: x,
            gamma: gamma(f, x),
            model_power_w: model_power_w(f, x),
            reference_power_w: reference_power_w(f, x),
            dem,
            background_power_w: bg,
            background_uncertainty_w: bgu,
            from_reference: i < plan.from_reference,
        })
        .collect();
    let find = |f: f64, x: f64| {
        rows.iter()
            .find(|r| r.frequency_hz == f && r.amplitude_m == x)
    };
    let mut ratios = Vec::new();
    for &(f, lo, hi, measured) in &plan.pairs {
        if let (Some(a), Some(b)) = (find(f, lo), find(f, hi)) {
            let q = b.dem_ceq_n_s_per_m() / a.dem_ceq_n_s_per_m();
            let ra = a.dem_power_uncertainty_w() / a.dem_power_w();
            let rb = b.dem_power_uncertainty_w() / b.dem_power_w();
            ratios.push(DemRatio {
                frequency_hz: f,
                x_low_m: lo,
                x_high_m: hi,
                dem_ratio: q,
                dem_ratio_uncertainty: q.abs() * (ra * ra + rb * rb).sqrt(),
                measured_ratio: measured,
                gamma_high: b.gamma,
                friction_fraction_low: a.dem.friction_fraction,
                friction_fraction_high: b.dem.friction_fraction,
            });
        }
    }
    Ok((rows, ratios))
}
