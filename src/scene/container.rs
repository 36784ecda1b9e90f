//! `kind = "container"`: the shaken-container rig ([`crate::rig::container`]).

use super::{Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::Result;
use crate::rig::container::{self, ContainerScene, PointOptions};

/// Deserialise, check and resolve a container scene: `packing.bed_dir`, `packing.cache_dir`
/// and `output.dir` become paths relative to the scene file.
pub fn load(doc: &SceneDoc) -> Result<ContainerScene> {
    let mut s: ContainerScene = doc.deserialize()?;
    s.validate().map_err(|e| doc.locate(e))?;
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

/// Load and run a container scene (with `--halve-dt`, every point again at Δt/2).
pub fn run(doc: &SceneDoc, opts: &RunOptions) -> Result<Outcome> {
    let s = load(doc)?;
    let scene_dir = s.output.as_ref().and_then(|o| o.dir.clone());
    let po = PointOptions {
        time_step_s: None,
        output: opts.plan(&doc.stem(), scene_dir.as_deref()),
    };
    let res = container::run(&s, &po, opts.halve_dt).map_err(|e| doc.locate(e))?;
    let report = container::report::report(&res);
    Ok(Outcome {
        result: SceneResult::Container(res),
        report,
    })
}
