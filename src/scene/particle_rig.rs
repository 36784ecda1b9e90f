//! `kind = "particle-rig"`: the particle stiffness rig of section 5.5.1
//! ([`crate::rig::particle`]).

use super::{Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::Result;
use crate::rig::particle::{self, ParticleRigScene};

/// Deserialise and check a particle-rig scene; `output_dir` becomes relative to the scene.
pub fn load(doc: &SceneDoc) -> Result<ParticleRigScene> {
    let mut s: ParticleRigScene = doc.deserialize()?;
    s.validate().map_err(|e| doc.locate(e))?;
    if let Some(d) = s.output_dir.as_mut() {
        *d = doc.resolve(&*d);
    }
    Ok(s)
}

/// Load and run a particle-rig scene (every run includes the time-step-halving and
/// sample-rate-doubling reruns).
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let s = load(doc)?;
    let plan = opts.checked_plan(&doc.stem(), s.output_dir.as_deref())?;
    let res = particle::run::run_experiment(&s, &plan)?;
    let report = particle::report::report(&res);
    Ok(Outcome {
        result: SceneResult::ParticleRig(Box::new(res)),
        report,
        warnings: Vec::new(),
    })
}
