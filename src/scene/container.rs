//! `kind = "container"`: the shaken-container rig ([`crate::rig::container`]).

use super::material::MaterialSpec;
use super::{Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::{InputError, Result};
use crate::rig::container::contact_props::{ContactPropertiesSpec, ResolvedMaterial};
use crate::rig::container::{self, ContainerScene, PointOptions};
use std::sync::Arc;

/// Deserialise, check and resolve a container scene: `packing.bed_dir`, `packing.cache_dir`
/// and `output.dir` become paths relative to the scene file.
pub fn load(doc: &SceneDoc) -> Result<ContainerScene> {
    let mut s: ContainerScene = doc.deserialize()?;
    s.validate().map_err(|e| doc.locate(e))?;
    if let Some(cp) = s.contact_properties.as_mut() {
        cp.resolved = Some(contact_material(doc, cp)?);
    }
    if let Some(cl) = s.contact_law.as_mut() {
        let nu = cl.poisson_ratio;
        if !(nu > -1.0 && nu < 0.5) {
            return Err(doc.locate(
                InputError::key(
                    "contact_law.poisson_ratio",
                    format!("must lie in (−1, 0.5), got {nu}"),
                )
                .into(),
            ));
        }
        if let Some(f) = cl
            .reference_frequency_hz
            .filter(|f| !(f.is_finite() && *f > 0.0))
        {
            return Err(doc.locate(
                InputError::key(
                    "contact_law.reference_frequency_hz",
                    format!("must be a positive frequency, got {f}"),
                )
                .into(),
            ));
        }
        if let Some(nu) = cl
            .second_poisson_ratio
            .filter(|nu| !(*nu > -1.0 && *nu < 0.5))
        {
            return Err(doc.locate(
                InputError::key(
                    "contact_law.second_poisson_ratio",
                    format!("must lie in (−1, 0.5), got {nu}"),
                )
                .into(),
            ));
        }
        if let Some(m) = &cl.second_material {
            cl.second_resolved = Some(build_material(doc, "contact_law.second_material", m)?);
        }
        let kind = cl.kind;
        match (&cl.material, kind) {
            (Some(m), _) => {
                cl.resolved = Some(build_material(doc, "contact_law.material", m)?);
                if kind == crate::rig::container::contact_law::LawKind::PronyHertz {
                    // The Prony law needs a series (a constant or tabulated material has none).
                    if let Some(r) = &cl.resolved {
                        let s0 =
                            r.0.prony_series("contact_law.material")
                                .map_err(|e| doc.locate(e))?;
                        if let Some(r1) = &cl.second_resolved {
                            check_unlike_arms(doc, cl, &s0, r1)?;
                        }
                    }
                }
            }
            (None, crate::rig::container::contact_law::LawKind::Linear) => {}
            (None, k) => {
                return Err(doc.locate(
                    InputError::key(
                        "contact_law.material",
                        format!("a {} contact law needs [contact_law.material]", k.name()),
                    )
                    .into(),
                ))
            }
        }
    }
    s.packing.bed_dir = doc.resolve(&s.packing.bed_dir);
    if let Some(d) = s.packing.cache_dir.as_mut() {
        *d = doc.resolve(&*d);
    }
    if let Some(o) = s.output.as_mut() {
        if let Some(d) = o.dir.as_mut() {
            *d = doc.resolve(&*d);
        }
    }
    Ok(s)
}

/// Build `[contact_properties.material]` (a [`MaterialSpec`]) and check the reference
/// frequency.
fn contact_material(doc: &SceneDoc, cp: &ContactPropertiesSpec) -> Result<ResolvedMaterial> {
    let section = "contact_properties.material";
    let f = cp.reference_frequency_hz;
    if !(f.is_finite() && f > 0.0) {
        return Err(doc.locate(
            InputError::key(
                "contact_properties.reference_frequency_hz",
                format!("must be a positive frequency, got {f}"),
            )
            .into(),
        ));
    }
    build_material(doc, section, &cp.material)
}

/// Build a material section (a [`MaterialSpec`] table) at dotted key `section`.
fn build_material(doc: &SceneDoc, section: &str, table: &toml::Table) -> Result<ResolvedMaterial> {
    let spec: MaterialSpec =
        toml::Value::Table(table.clone())
            .try_into()
            .map_err(|e: toml::de::Error| {
                doc.locate(InputError::key(section, e.message().to_string()).into())
            })?;
    Ok(ResolvedMaterial(Arc::new(spec.build(doc, section)?)))
}

/// Load and run a container scene (with `--halve-dt`, every point again at Δt/2).
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let s = load(doc)?;
    let scene_dir = s.output.as_ref().and_then(|o| o.dir.clone());
    let po = PointOptions {
        time_step_s: None,
        output: opts.checked_plan(&doc.stem(), scene_dir.as_deref())?,
        code: None,
        one_at_a_time: false,
    };
    let res = container::run(&s, &po, opts.halve_dt).map_err(|e| doc.locate(name_step(e)))?;
    let report = container::report::report(&res);
    Ok(Outcome {
        result: SceneResult::Container(res),
        report,
        warnings: Vec::new(),
    })
}

/// A time step refused by the DEM's guard (eq 6-17) names the phase it was refused in; in a
/// scene that is a key: the packing phase runs at `packing.time_step_s` (a step of its own,
/// hidden behind the scene's `time_step_s`), the shaking phases at `time_step_s`. Name it, so
/// the user changes the step that was refused.
fn name_step(e: crate::error::Error) -> crate::error::Error {
    use crate::error::{Error, InputError};
    match e {
        Error::Simulation {
            time_s, message, ..
        } if message.contains("above the stable limit") => {
            let key = if message.contains("during packing") {
                "packing.time_step_s"
            } else {
                "time_step_s"
            };
            InputError::key(
                key,
                format!("refused at t = {time_s:.3e} s: {message} (set {key} lower)"),
            )
            .into()
        }
        other => other,
    }
}

/// Two polymers' Prony beds: the unlike pairs' contact series (`material::prony::in_series`
/// of the two with 1 − ν², eq 5-5) must exist — every part needs E_∞ > 0 — and fit a DEM
/// contact, at most [`crate::contact::viscoelastic::DEM_MAX_ARMS`] arms (the arms of both
/// where their relaxation times differ).
fn check_unlike_arms(
    doc: &SceneDoc,
    cl: &crate::rig::container::contact_law::ContactLawSpec,
    s0: &crate::material::prony::PronySeries,
    r1: &crate::rig::container::contact_props::ResolvedMaterial,
) -> Result<()> {
    let key = "contact_law.second_material";
    let s1 = r1.0.prony_series(key).map_err(|e| doc.locate(e))?;
    let (nu0, nu1) = (
        cl.poisson_ratio,
        cl.second_poisson_ratio.unwrap_or(cl.poisson_ratio),
    );
    let located = |msg: String| doc.locate(InputError::key(key, msg).into());
    let star = crate::material::prony::in_series(&[(s0, 1.0 - nu0 * nu0), (&s1, 1.0 - nu1 * nu1)])
        .map_err(|e| {
            located(format!(
                "the unlike pairs' contact series of [contact_law.material] and this one: {e}"
            ))
        })?;
    let max = crate::contact::viscoelastic::DEM_MAX_ARMS;
    if star.len() > max {
        return Err(located(format!(
            "the unlike pairs' contact series takes the arms of both polymers, {} + {} = {}, \
             and a DEM contact holds at most {max}: give the two series at most {max} terms \
             together (e.g. model = \"dmta\" with terms = {})",
            s0.len(),
            s1.len(),
            star.len(),
            max.saturating_sub(s0.len()).max(1)
        )));
    }
    Ok(())
}
