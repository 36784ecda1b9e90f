//! A study: what to run (target + fixed overrides), what to vary (the design), and what to
//! show (outputs, phase thresholds); built from a study file or from command-line arguments.
//!
//! # Study files (TOML; unknown keys are errors)
//! ```toml
//! title = "C_eq vs amplitude at 50 Hz"
//! scene = "../container-vertical-50hz.toml"   # relative to this file, or "analytic:damper"
//! outputs = ["power_w", "equivalent_damping_n_s_per_m"]   # figures; the table has all
//! combine = "grid"                              # or "zip"
//!
//! [set]                                         # fixed overrides, any TOML value
//! shaking.frequency_hz = 50.0
//!
//! [[vary]]                                      # a range …
//! key = "shaking.acceleration_amplitude_g"
//! from = 0.5
//! to = 6.0
//! points = 20
//! log = false
//! [[vary]]                                      # … or a list
//! key = "particle_particle.normal_damping_ratio"
//! values = [0.025, 0.2]
//! [[vary]]                                      # … or words, for a key set to a word
//! key = "contact_law.kind"
//! labels = ["linear", "hertz_mindlin"]
//!
//! [sensitivity]                                 # instead of [[vary]]
//! samples = 600
//! sampling = "saltelli"                         # or "random"
//! seed = 1
//! bootstrap_resamples = 1000
//! confidence_level = 0.95
//! [[sensitivity.inputs]]
//! key = "particle_particle.normal_stiffness_n_per_m"
//! low = 6e2
//! high = 6e5
//! distribution = "log-uniform"                  # default: log-uniform when high/low ≥ 100
//!
//! [phase]                                       # optional phase thresholds
//! solid_max_sliding = 0.02
//! ```

use crate::error::{Error, InputError, Result};
use crate::study::design::{Axis, Combine, Design};
use crate::study::experiment::Target;
use crate::study::phase::PhaseThresholds;
use crate::study::sensitivity::{Distribution, Input, Sampling, SensitivityDesign};
use crate::study::thesis::ThesisCheck;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A fully resolved study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// Title for tables and figures.
    pub title: String,
    /// File stem of everything the study writes.
    pub stem: String,
    /// What runs at each point.
    pub target: Target,
    /// Fixed overrides (`key`, TOML value text), applied to every point.
    pub fixed: Vec<(String, String)>,
    /// What varies.
    pub design: Design,
    /// Result fields to draw and print (empty: all). The table always has every field.
    pub outputs: Vec<String>,
    /// Phase thresholds for points that report bed statistics.
    pub phase: PhaseThresholds,
    /// The thesis's findings to set beside ours ([`crate::study::thesis`]).
    #[serde(default)]
    pub thesis: Vec<ThesisCheck>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    title: Option<String>,
    scene: String,
    #[serde(default)]
    outputs: Vec<String>,
    combine: Option<Combine>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    vary: Vec<VaryEntry>,
    sensitivity: Option<SensitivityEntry>,
    phase: Option<PhaseThresholds>,
    #[serde(default)]
    thesis: Vec<ThesisCheck>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VaryEntry {
    key: String,
    from: Option<f64>,
    to: Option<f64>,
    points: Option<usize>,
    values: Option<Vec<f64>>,
    labels: Option<Vec<String>>,
    #[serde(default)]
    log: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensitivityEntry {
    #[serde(default = "default_samples")]
    samples: usize,
    #[serde(default = "default_sampling")]
    sampling: Sampling,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default = "default_resamples")]
    bootstrap_resamples: usize,
    #[serde(default = "default_level")]
    confidence_level: f64,
    inputs: Vec<InputEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InputEntry {
    key: String,
    low: f64,
    high: f64,
    distribution: Option<Distribution>,
}

fn default_samples() -> usize {
    600
}
fn default_sampling() -> Sampling {
    Sampling::Saltelli
}
fn default_seed() -> u64 {
    1
}
fn default_resamples() -> usize {
    1000
}
fn default_level() -> f64 {
    0.95
}

fn toml_error(path: &Path, text: &str, e: toml::de::Error) -> Error {
    let msg = e.message().to_string();
    let mut ie = InputError::new(path, msg.clone());
    if let Some(s) = e.span() {
        let mut line = text[..s.start.min(text.len())].lines().count().max(1);
        // An unknown key is reported at its table; point at the key itself.
        if let Some(name) = msg
            .strip_prefix("unknown field `")
            .and_then(|r| r.split('`').next())
        {
            ie = ie.field(name);
            if let Some(off) = text.lines().skip(line - 1).position(|l| {
                l.trim_start()
                    .strip_prefix(name)
                    .is_some_and(|r| r.trim_start().starts_with('='))
            }) {
                line += off;
            }
        }
        ie = ie.at_line(line);
    }
    Error::Input(ie)
}

/// Flatten a TOML table into dotted keys with TOML value text (`shaking.frequency_hz`,
/// `50.0`), in the table's order.
fn flatten(prefix: &str, t: &toml::Table, out: &mut Vec<(String, String)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) => flatten(&key, sub, out),
            other => out.push((key, other.to_string())),
        }
    }
}

/// The line (1-based) a semantic error belongs to, for errors that serde cannot place:
/// `vary[i]` is the i-th `[[vary]]` header, `sensitivity` its section header, anything
/// else the first line that starts with the key.
fn line_of(text: &str, field: &str) -> Option<usize> {
    let starts = |prefix: &str| -> Vec<usize> {
        text.lines()
            .enumerate()
            .filter(|(_, l)| l.trim_start().starts_with(prefix))
            .map(|(i, _)| i + 1)
            .collect()
    };
    if let Some(n) = field
        .strip_prefix("vary[")
        .and_then(|r| r.strip_suffix(']'))
        .and_then(|n| n.parse::<usize>().ok())
    {
        return starts("[[vary]]").get(n.checked_sub(1)?).copied();
    }
    if field == "sensitivity" {
        return starts("[sensitivity]").first().copied();
    }
    starts(field).first().copied()
}

impl Study {
    /// Read a study file.
    pub fn from_file(path: &Path) -> Result<Study> {
        let text = crate::io::read_to_string(path)?;
        let f: StudyFile = toml::from_str(&text).map_err(|e| toml_error(path, &text, e))?;
        let base = path.parent().filter(|p| !p.as_os_str().is_empty());
        let target = Target::parse(&f.scene, base);
        let mut fixed = Vec::new();
        flatten("", &f.set, &mut fixed);
        let err = |field: String, msg: String| -> Error {
            let mut ie = InputError::new(path, msg).field(field.clone());
            if let Some(l) = line_of(&text, &field) {
                ie = ie.at_line(l);
            }
            Error::Input(ie)
        };
        let design = match (f.vary.is_empty(), f.sensitivity) {
            (false, Some(_)) => {
                return Err(err(
                    "sensitivity".into(),
                    "a study has either [[vary]] axes or a [sensitivity] sample, not both".into(),
                ))
            }
            (true, None) => {
                return Err(err(
                    "vary".into(),
                    "the study varies nothing: add [[vary]] axes or a [sensitivity] section".into(),
                ))
            }
            (false, None) => {
                let mut axes = Vec::new();
                for (i, v) in f.vary.iter().enumerate() {
                    let field = format!("vary[{}]", i + 1);
                    let axis = match (&v.values, v.from, v.to, v.points) {
                        _ if v.labels.is_some() && v.values.is_none() && v.from.is_none() => {
                            Axis::labelled(&v.key, v.labels.clone().unwrap_or_default())
                        }
                        (Some(vals), None, None, None) if v.labels.is_none() => {
                            Axis::list(&v.key, vals.clone(), v.log)
                        }
                        (None, Some(a), Some(b), Some(n)) if v.labels.is_none() => {
                            Axis::range(&v.key, a, b, n, v.log)
                        }
                        _ => {
                            return Err(err(
                                field,
                                format!(
                                    "axis '{}': give one of `values = [...]`, all of \
                                     `from`, `to`, `points`, or `labels = [\"word\", ...]`",
                                    v.key
                                ),
                            ))
                        }
                    };
                    axes.push(axis.map_err(|e| err(field, e.to_string()))?);
                }
                Design::Grid {
                    axes,
                    combine: f.combine.unwrap_or(Combine::Grid),
                }
            }
            (true, Some(s)) => {
                if f.combine.is_some() {
                    return Err(err(
                        "combine".into(),
                        "`combine` applies to [[vary]] axes, not to a sensitivity sample".into(),
                    ));
                }
                Design::Sensitivity(SensitivityDesign {
                    inputs: s
                        .inputs
                        .into_iter()
                        .map(|i| Input {
                            distribution: i
                                .distribution
                                .unwrap_or_else(|| Distribution::default_for(i.low, i.high)),
                            key: i.key,
                            low: i.low,
                            high: i.high,
                        })
                        .collect(),
                    samples: s.samples,
                    sampling: s.sampling,
                    seed: s.seed,
                    bootstrap_resamples: s.bootstrap_resamples,
                    confidence_level: s.confidence_level,
                })
            }
        };
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "study".into());
        let study = Study {
            title: f.title.unwrap_or_else(|| stem.clone()),
            stem,
            target,
            fixed,
            design,
            outputs: f.outputs,
            phase: f.phase.unwrap_or_default(),
            thesis: f.thesis,
        };
        study.validate().map_err(|e| match e {
            Error::Invalid(m) => Error::Input(InputError::new(path, m)),
            other => other,
        })?;
        Ok(study)
    }

    /// A study from command-line pieces: target text, axes, how they combine, overrides.
    pub fn from_args(
        target: &str,
        axes: Vec<Axis>,
        combine: Combine,
        fixed: Vec<(String, String)>,
    ) -> Result<Study> {
        let target = Target::parse(target, None);
        let stem = format!("{}-sweep", target.stem());
        let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
        let study = Study {
            title: format!("{} over {}", target.display(), keys.join(", ")),
            stem,
            target,
            fixed,
            design: Design::Grid { axes, combine },
            outputs: Vec::new(),
            phase: PhaseThresholds::default(),
            thesis: Vec::new(),
        };
        study.validate()?;
        Ok(study)
    }

    /// Add fixed overrides (from `--set`); a key set twice keeps the last value.
    pub fn add_fixed(&mut self, extra: Vec<(String, String)>) -> Result<()> {
        for (k, v) in extra {
            if let Some(slot) = self.fixed.iter_mut().find(|(key, _)| *key == k) {
                slot.1 = v;
            } else {
                self.fixed.push((k, v));
            }
        }
        self.validate()
    }

    /// Check the design and that no key is both varied and fixed.
    pub fn validate(&self) -> Result<()> {
        self.design.validate()?;
        self.phase.validate()?;
        let keys = self.design.keys();
        if let Some((k, _)) = self.fixed.iter().find(|(k, _)| keys.contains(k)) {
            return Err(Error::Invalid(format!(
                "'{k}' is both varied and fixed (--set / [set]); drop one"
            )));
        }
        Ok(())
    }

    /// The varied keys, in column order.
    pub fn keys(&self) -> Vec<String> {
        self.design.keys()
    }

    /// The study's fingerprint ([`crate::io::fingerprint`]) of the experiment's fingerprint
    /// (scene text + fixed overrides) and the design (which fixes every point). Titles, outputs and phase
    /// thresholds only change how results are shown and are left out.
    pub fn fingerprint(&self, experiment_fingerprint: &str) -> String {
        let canon = serde_json::json!({
            "format": "grainrig-study/1",
            "experiment": experiment_fingerprint,
            "design": self.design,
        });
        crate::io::fingerprint(canon.to_string().as_bytes())
    }
}

/// Parse `--set key=value` (value as TOML text).
pub fn parse_set(text: &str) -> Result<(String, String)> {
    let (k, v) = text
        .split_once('=')
        .ok_or_else(|| Error::Invalid(format!("--set {text}: expected key=value")))?;
    let (k, v) = (k.trim(), v.trim());
    if k.is_empty() || v.is_empty() {
        return Err(Error::Invalid(format!("--set {text}: expected key=value")));
    }
    Ok((k.to_string(), v.to_string()))
}

/// Whether a TOML file is a study file (has a top-level `scene`) rather than a scene (has
/// `kind`).
pub fn is_study_file(path: &Path) -> Result<bool> {
    if path.extension().map(|e| e != "toml").unwrap_or(true) {
        return Ok(false);
    }
    let text = crate::io::read_to_string(path)?;
    let t: toml::Table = text.parse().map_err(|e| toml_error(path, &text, e))?;
    Ok(t.contains_key("scene") && !t.contains_key("kind"))
}

/// Default output directory of a study: `out/<stem>`.
pub fn default_out_dir(study: &Study) -> PathBuf {
    PathBuf::from("out").join(&study.stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn reads_a_grid_study_with_nested_set() {
        let d = tempfile::tempdir().unwrap();
        let p = write(
            d.path(),
            "s.toml",
            "scene = \"analytic:damper\"\n[set]\nfriction_force_n = 0.1\n\
             [[vary]]\nkey = \"frequency_hz\"\nfrom = 10.0\nto = 130.0\npoints = 4\n",
        );
        let s = Study::from_file(&p).unwrap();
        assert_eq!(s.stem, "s");
        assert_eq!(s.fixed, vec![("friction_force_n".into(), "0.1".into())]);
        assert_eq!(s.keys(), vec!["frequency_hz".to_string()]);
        assert_eq!(s.design.points().unwrap().len(), 4);
    }

    #[test]
    fn study_file_errors_name_file_line_and_field() {
        let d = tempfile::tempdir().unwrap();
        let p = write(
            d.path(),
            "bad.toml",
            "scene = \"analytic:damper\"\n[[vary]]\nkey = \"frequency_hz\"\nfrom = 1.0\n",
        );
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(
            e.contains("bad.toml") && e.contains("vary[1]") && e.contains("from"),
            "{e}"
        );
        let p = write(
            d.path(),
            "unk.toml",
            "scene = \"x\"\nsamples = 3\n[[vary]]\nkey=\"a\"\nvalues=[1.0]\n",
        );
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(
            e.contains("unk.toml, line 2") && e.contains("samples"),
            "{e}"
        );
    }

    #[test]
    fn fingerprint_follows_design_and_experiment_not_title() {
        let a = Axis::list("frequency_hz", vec![10.0, 20.0], false).unwrap();
        let s1 =
            Study::from_args("analytic:damper", vec![a.clone()], Combine::Grid, vec![]).unwrap();
        let mut s2 = s1.clone();
        s2.title = "other".into();
        assert_eq!(s1.fingerprint("e"), s2.fingerprint("e"));
        assert_ne!(s1.fingerprint("e"), s1.fingerprint("f"));
        let b = Axis::list("frequency_hz", vec![10.0, 20.000000000000004], false).unwrap();
        let s3 = Study::from_args("analytic:damper", vec![b], Combine::Grid, vec![]).unwrap();
        assert_ne!(s1.fingerprint("e"), s3.fingerprint("e"));
        let both = Study::from_args(
            "analytic:damper",
            vec![a],
            Combine::Grid,
            vec![("frequency_hz".into(), "3".into())],
        );
        assert!(both
            .unwrap_err()
            .to_string()
            .contains("both varied and fixed"));
    }
}
