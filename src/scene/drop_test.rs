//! `kind = "drop-test"`: the drop test of section 5.4 ([`crate::rig::drop`]). The sphere's
//! material is the shared `[material]` spec; the drop needs a Prony series at the scene's
//! temperature (`model = "prony"`, `"material_file"` or `"dmta"`).

use super::material::MaterialSpec;
use super::{Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::{InputError, Result};
use crate::rig::camera::CameraSpec;
use crate::rig::drop::run::DropLabels;
use crate::rig::drop::{self, Drop, ImpactSpec, IntegrationSpec, SphereSpec, ThesisSpec};
use serde::Deserialize;
use std::path::PathBuf;

/// A drop-test scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropScene {
    /// Always `"drop-test"`.
    pub kind: String,
    /// Title of the report.
    #[serde(default)]
    pub title: Option<String>,
    /// The sphere.
    pub sphere: SphereSpec,
    /// Its material.
    pub material: MaterialSpec,
    /// The impact.
    pub impact: ImpactSpec,
    /// The integration.
    #[serde(default)]
    pub integration: IntegrationSpec,
    /// The camera.
    #[serde(default)]
    pub camera: CameraSpec,
    /// The thesis's values for this row.
    #[serde(default)]
    pub thesis: Option<ThesisSpec>,
    /// Output directory (relative to the scene; overridden by `--out-dir`).
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
}

/// Read a drop-test scene into the model it describes.
pub fn load(doc: &SceneDoc) -> Result<(DropScene, Drop)> {
    let sc: DropScene = doc.deserialize()?;
    let check = || -> Result<()> {
        sc.sphere.validate()?;
        sc.impact.validate()?;
        sc.integration.validate()?;
        sc.camera
            .validate()
            .map_err(|(f, m)| InputError::key(format!("camera.{f}"), m))?;
        Ok(())
    };
    check().map_err(|e| doc.locate(e))?;
    let material = sc.material.build(doc, "material")?;
    let series = material
        .prony_series("material")
        .map_err(|e| doc.locate(e))?;
    let drop = Drop {
        radius_m: sc.sphere.diameter_m / 2.0,
        mass_kg: sc.sphere.mass_kg,
        poisson_ratio: sc.sphere.poisson_ratio,
        series,
        impact_velocity_m_s: sc.impact.velocity_m_s,
        gravity_m_s2: sc.impact.gravity_m_s2,
        observe_before_s: sc.impact.observe_before_s,
        observe_after_s: sc.impact.observe_after_s,
    };
    Ok((sc, drop))
}

/// Load and run a drop-test scene (time-step halving is always done: a run takes
/// milliseconds, so `--halve-dt` changes nothing).
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let (sc, d) = load(doc)?;
    let temperature_c = sc.material.temperature_c.unwrap_or(f64::NAN);
    let labels = DropLabels {
        title: sc.title.clone().unwrap_or_else(|| {
            format!(
                "drop test: {:.0} mm/s at {temperature_c} °C",
                d.impact_velocity_m_s * 1e3
            )
        }),
        temperature_c,
        material_source: sc
            .material
            .source
            .clone()
            .unwrap_or_else(|| "from the scene".into()),
        thesis: sc.thesis.clone(),
    };
    let scene_dir = sc.output_dir.as_ref().map(|p| doc.resolve(p));
    let plan = opts.checked_plan(&doc.stem(), scene_dir.as_deref())?;
    let res = drop::run(&d, &sc.camera, &sc.integration, labels, &plan)?;
    let report = drop::report::report(&res);
    Ok(Outcome {
        result: SceneResult::DropTest(res),
        report,
        warnings: Vec::new(),
    })
}
