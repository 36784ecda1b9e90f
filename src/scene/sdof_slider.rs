//! `kind = "sdof-slider"`: the sliding SDOF model of section 8.2 ([`crate::rig::sdof`]).

use super::{Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::Result;
use crate::rig::sdof::{self, SdofScene};

/// Deserialise and check an SDOF-slider scene; `output_dir` becomes relative to the scene.
pub fn load(doc: &SceneDoc) -> Result<SdofScene> {
    let mut s: SdofScene = doc.deserialize()?;
    s.validate().map_err(|e| doc.locate(e))?;
    if let Some(d) = s.output_dir.as_mut() {
        *d = doc.resolve(&*d);
    }
    Ok(s)
}

/// Load and run an SDOF-slider scene.
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let s = load(doc)?;
    let plan = opts.checked_plan(&doc.stem(), s.output_dir.as_deref())?;
    let res = sdof::run::run(&s, &plan, opts.progress)?;
    let report = sdof::report::report(&res);
    Ok(Outcome {
        result: SceneResult::SdofSlider(res),
        report,
        warnings: Vec::new(),
    })
}
