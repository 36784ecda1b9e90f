//! The scene layer: what turns a scene file (`rigs/*.toml`) into a run. It sits above the
//! rigs and models and below the CLI; nothing below it imports it.
//!
//! - [`doc`]: the one TOML reader ([`SceneDoc`]) — dotted-path get/set (`--set`, sweeps),
//!   typed deserialisation that rejects unknown keys, errors with file, line and dotted key
//!   (section-aware), paths relative to the scene file, a fingerprint of the experiment;
//! - [`options`]: [`RunOptions`] (figures, output directory, `--halve-dt`, progress) and the
//!   output naming rules;
//! - [`material`]: the material spec every kind shares, building any
//!   [`Viscoelastic`](crate::material::Viscoelastic) model (constant, table, Prony, DMTA fit,
//!   saved model file);
//! - one adapter per kind (`container`, `drop_test`, `particle_rig`, `sdof_slider`, `lowamp`):
//!   deserialise the kind's spec, resolve its paths and materials, call the rig or model,
//!   and return its typed result with the report built from it;
//! - [`study`]: scenes as the study engine's experiments (sweep any key of any kind);
//! - [`checks`]: every result checked before it is reported — all numbers finite (or the
//!   run fails naming the quantity), physical bounds as warnings (`--strict` fails on them).
//!
//! Data flow: scene → model → rig → traces → analyser → typed result → report.

pub mod checks;
pub mod container;
pub mod doc;
pub mod drop_test;
pub mod lowamp;
pub mod lowamp_dem;
pub mod material;
pub mod options;
pub mod particle_rig;
pub mod sdof_slider;
pub mod stability;
pub mod study;

pub use doc::{Override, SceneDoc};
pub use options::RunOptions;

use crate::error::{InputError, Result};
use crate::report::Report;
use serde::Serialize;
use std::path::Path;

/// The typed result of any scene kind.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SceneResult {
    /// `kind = "container"`.
    Container(crate::rig::container::ContainerResult),
    /// `kind = "drop-test"`.
    DropTest(crate::rig::drop::DropResult),
    /// `kind = "particle-rig"`.
    ParticleRig(Box<crate::rig::particle::ParticleRigResult>),
    /// `kind = "sdof-slider"`.
    SdofSlider(crate::rig::sdof::SdofResult),
    /// `kind = "lowamp"`.
    Lowamp(Box<lowamp::LowampOutcome>),
}

impl SceneResult {
    /// The result as one JSON object (the same object `grainrig run --json` prints).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }

    /// Every numeric field as (dotted name, value), units in the names: the columns a study
    /// tabulates. Arrays holding a single object (one operating point) are flattened without
    /// an index; longer arrays get `name.<i>.` prefixes. Booleans count as 0/1.
    pub fn scalars(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        flatten("", &self.to_json(), &mut out);
        out
    }
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    use serde_json::Value;
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.push((prefix.to_string(), x));
            }
        }
        Value::Bool(b) => out.push((prefix.to_string(), if *b { 1.0 } else { 0.0 })),
        Value::Object(m) => {
            for (k, x) in m {
                flatten(&join(k), x, out);
            }
        }
        Value::Array(a) if a.len() == 1 && a[0].is_object() => flatten(prefix, &a[0], out),
        Value::Array(a) if a.iter().all(|x| x.is_object()) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&join(&i.to_string()), x, out);
            }
        }
        _ => {}
    }
}

/// What a run produced: the typed result and its report (table and JSON).
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The typed result.
    pub result: SceneResult,
    /// The report built from it (with the warnings, absent options omitted from its JSON).
    pub report: Report,
    /// Results outside their physical bounds ([`checks::bounds`]); `grainrig run --strict`
    /// fails when there is any.
    pub warnings: Vec<checks::Warning>,
}

/// Run a scene document, dispatching on its `kind`; every output directory is checked
/// writable before the run starts, and the result is checked before it is reported
/// ([`checks`]): a non-finite number fails the run naming the quantity, a result outside its
/// physical bounds is reported with a warning.
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let kind = doc.kind()?;
    opts.check_writable()?;
    let mut outcome = match kind.as_str() {
        "container" => container::run(doc, opts),
        "drop-test" => drop_test::run(doc, opts),
        "particle-rig" => particle_rig::run(doc, opts),
        "sdof-slider" => sdof_slider::run(doc, opts),
        "lowamp" => lowamp::run(doc, opts),
        other => Err(InputError::new(
            doc.path(),
            format!(
                "unknown scene kind '{}' (use \"container\", \"particle-rig\", \"drop-test\", \"sdof-slider\" or \"lowamp\")",
                doc::excerpt(other)
            ),
        )
        .field("kind")
        .at_line(doc.line_of("kind").unwrap_or(1))
        .into()),
    }?;
    checks::require_finite(&format!("{}", doc.path().display()), &outcome.result)?;
    let cx = checks::Context {
        sphere_radius_m: (kind == "drop-test")
            .then(|| doc.get_f64("sphere.diameter_m").map(|d| d / 2.0))
            .flatten(),
    };
    outcome.warnings = checks::bounds(&outcome.result, &cx);
    for w in &outcome.warnings {
        outcome.report.warning(w.to_string());
    }
    outcome.report.drop_nulls();
    Ok(outcome)
}

/// Read a scene file and run it.
pub fn run_file(path: &Path, opts: &RunOptions) -> Result<Outcome> {
    run(&SceneDoc::read(path)?, opts)
}
