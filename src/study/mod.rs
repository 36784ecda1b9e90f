//! Design studies: many virtual experiments as one resumable, shardable job.
//!
//! # What it does
//! A [`Study`] is a base experiment (a scene, or a built-in analytic test experiment, plus
//! fixed overrides) and a *design*: either a grid over one or more keys (the thesis's
//! one-at-a-time studies of chapter 7 and the amplitude study of section 6.3.1), or a Monte
//! Carlo sample over given ranges for a sensitivity analysis (chapter 8, Table 8.1). The
//! design expands to a list of points; [`run::run_study`] runs them in parallel (rayon), each
//! point deterministic, so the results do not depend on the number of threads.
//!
//! - **Resumable**: each finished point is written atomically to `OUT/points/` as it
//!   finishes; a rerun of the same study skips finished points and writes the same final
//!   table, byte for byte, as an uninterrupted run ([`store`]).
//! - **Sharded**: `--shard K/N` runs the K-th of N disjoint parts (round robin over the point
//!   index, so costs that grow along a sweep spread evenly) and writes a partial result;
//!   [`store::merge`] joins partials and refuses partials of different studies (by
//!   fingerprint) and overlapping or missing points.
//! - **Outputs** ([`table`], [`figures`]): one CSV row per point (every varied key and every
//!   result field, units in the names), one JSON file, figures of each result against the
//!   varied key (a map for two keys), scatter plots for a sensitivity study.
//! - **Sensitivity** ([`sensitivity`]): Saltelli sampling, standardised regression
//!   coefficients with R², first-order (Saltelli 2010) and total (Jansen 1999) Sobol indices
//!   with bootstrap confidence intervals, checked against SALib.
//! - **The thesis beside ours** ([`thesis`]): a study file's `[[thesis]]` entries (the
//!   thesis's number or claim for a figure, and the same quantity from our points), written
//!   as `<stem>-thesis.csv` and printed with the table.
//! - **Phases** ([`phase`]): solid / transition / convection / gas from bed statistics, after
//!   thesis section 6.3.1 (Figure 6.14 zones a–d), and a phase map.
//!
//! The experiment behind a study is anything implementing [`Experiment`]; [`analytic`] holds
//! closed-form test experiments (the Ishigami function, a viscous + Coulomb damper, a
//! constructed bed-statistics model) that the tests, the benchmark and the Slurm CI script use.
//!
//! # Left out
//! Second-order Sobol indices; quasi-random (Sobol-sequence) sampling — the sampler is
//! pseudo-random (ChaCha20), which keeps the bootstrap intervals valid; adaptive designs.

pub mod analytic;
pub mod bench;
pub mod design;
pub mod experiment;
pub mod figures;
pub mod phase;
pub mod precision;
pub mod run;
pub mod scenes;
pub mod sensitivity;
pub mod spec;
pub mod store;
pub mod table;
pub mod thesis;

pub use design::{Axis, Combine, Design, Shard};
pub use experiment::{Experiment, Target};
pub use phase::{classify, BedStatistics, Phase, PhaseThresholds};
pub use run::{run_study, RunControl, StudyRun};
pub use scenes::{SceneDocument, SceneExperiment};
pub use sensitivity::{Distribution, Input, Sampling, SensitivityDesign};
pub use spec::Study;
pub use store::{merge, PointRecord};

use crate::error::{Error, Result};

/// The most points one study may expand to (a bound on memory and on mistakes such as
/// `--vary a=0:1:1000 --vary b=0:1:1000`).
pub const MAX_POINTS: usize = 1_000_000;

/// Build an analytic experiment a study names, with its fixed overrides (`key`, TOML value
/// text). Scene targets are built by the caller through [`SceneExperiment`].
pub fn build_experiment(
    target: &Target,
    fixed: &[(String, String)],
) -> Result<Box<dyn Experiment>> {
    match target {
        Target::Analytic(name) => Ok(Box::new(analytic::Analytic::new(name, fixed)?)),
        Target::Scene(path) => Err(Error::Invalid(format!(
            "{}: a scene target is built above this module (the study layer sits below the \
             scene layer): wrap the scene document in study::SceneExperiment, as \
             `grainrig sweep` does",
            path.display()
        ))),
    }
}
