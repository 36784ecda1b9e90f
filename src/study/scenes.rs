//! Studies over scene files: any numeric key of any scene kind, by dotted path.
//!
//! [`SceneExperiment`] turns a scene document into an [`Experiment`]: it applies the fixed
//! overrides once (they become part of the document, hence of its fingerprint), and for
//! each point sets the varied keys on a copy and runs it. What it needs from the scene
//! layer is the small [`SceneDocument`] interface — read and set a value by dotted path,
//! a fingerprint of the canonical text, and a run returning flat numeric results — so the
//! study logic (key checks, integer keys, number formatting) is tested here without the
//! DEM, and the scene layer plugs in with one `impl`.

use crate::error::{Error, Result};
use crate::study::experiment::Experiment;

/// What a study needs of a scene document.
pub trait SceneDocument: Clone + Send + Sync {
    /// The value at a dotted key (`shaking.frequency_hz`) as TOML, if the key exists.
    fn value(&self, key: &str) -> Option<toml::Value>;
    /// Set a dotted key to a TOML value given as text (`1.6`, `200`, `"open"`).
    fn set_value(&mut self, key: &str, toml_text: &str) -> Result<()>;
    /// Fingerprint of the document's canonical text.
    fn fingerprint(&self) -> String;
    /// Run the scene; flat numeric results with units in the names, in a fixed order.
    fn run(&self) -> Result<Vec<(String, f64)>>;
}

/// A scene document with its fixed overrides applied, as a study's experiment.
#[derive(Debug, Clone)]
pub struct SceneExperiment<D: SceneDocument> {
    base: D,
    /// Keys varied over words ([`crate::study::design::Axis::labels`]) and their words.
    labels: Vec<(String, Vec<String>)>,
}

impl<D: SceneDocument> SceneExperiment<D> {
    /// Apply the fixed overrides (`key`, TOML value text) to `doc`.
    pub fn new(mut doc: D, fixed: &[(String, String)]) -> Result<Self> {
        for (k, v) in fixed {
            if doc.value(k).is_none() {
                return Err(Error::Invalid(format!(
                    "--set {k}={v}: the scene has no key '{k}'"
                )));
            }
            doc.set_value(k, v)?;
        }
        Ok(Self {
            base: doc,
            labels: Vec::new(),
        })
    }

    /// Take the words of the design's labelled axes: a point's value i at such a key sets
    /// the word `labels[i]`.
    pub fn with_labels(mut self, axes: &[crate::study::design::Axis]) -> Self {
        self.labels = axes
            .iter()
            .filter(|a| !a.labels.is_empty())
            .map(|a| (a.key.clone(), a.labels.clone()))
            .collect();
        self
    }

    fn words(&self, key: &str) -> Option<&[String]> {
        self.labels
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, w)| w.as_slice())
    }

    /// The TOML text a point's value `v` at `key` sets.
    fn text(&self, key: &str, current: &toml::Value, v: f64) -> Result<String> {
        match self.words(key) {
            Some(words) => {
                let i = (v >= 0.0 && v.fract() == 0.0)
                    .then_some(v as usize)
                    .filter(|i| *i < words.len())
                    .ok_or_else(|| {
                        Error::Invalid(format!("{key} = {v}: not the index of one of its words"))
                    })?;
                if !matches!(current, toml::Value::String(_)) {
                    return Err(Error::Invalid(format!(
                        "{key} is not a word in the scene (it is {}), so it cannot take labels",
                        current.type_str()
                    )));
                }
                Ok(toml::Value::String(words[i].clone()).to_string())
            }
            None => toml_number(key, current, v),
        }
    }

    /// The document every point starts from.
    pub fn base(&self) -> &D {
        &self.base
    }
}

/// Whether a result field describes the run rather than its result — wall time, speed,
/// whether a cached bed was reused — so it differs between a fresh, a resumed and a
/// sharded run of the same point and is left out of a study's table (the study records
/// each point's wall time itself): last dotted segment `run_time_s`, `bed_regenerated`, or
/// ending in `steps_per_s` / `samples_per_s`.
pub fn describes_the_run(name: &str) -> bool {
    let last = name.rsplit('.').next().unwrap_or(name);
    last == "run_time_s"
        || last == "bed_regenerated"
        || last.ends_with("steps_per_s")
        || last.ends_with("samples_per_s")
}

/// TOML text for `v` at a key whose current value is `current`. At a key written as an
/// integer (a particle count, a seed, or a float written `50`) a whole `v` is written as an
/// integer, a fractional one as a float (the scene layer then accepts it or names the key);
/// at a float key, the shortest text that reads back to the same `f64`.
pub fn toml_number(key: &str, current: &toml::Value, v: f64) -> Result<String> {
    if !v.is_finite() {
        return Err(Error::Invalid(format!("{key} = {v}: not a finite number")));
    }
    match current {
        toml::Value::Integer(_) if v.fract() == 0.0 && v.abs() <= 9.007_199_254_740_992e15 => {
            Ok(format!("{}", v as i64))
        }
        toml::Value::Integer(_) | toml::Value::Float(_) => Ok(format!("{v:?}")),
        other => Err(Error::Invalid(format!(
            "{key} is not numeric in the scene (it is {}), so it cannot be varied",
            other.type_str()
        ))),
    }
}

impl<D: SceneDocument> Experiment for SceneExperiment<D> {
    fn fingerprint(&self) -> String {
        self.base.fingerprint()
    }

    fn check_keys(&self, keys: &[String]) -> Result<()> {
        for k in keys {
            let v = self
                .base
                .value(k)
                .ok_or_else(|| Error::Invalid(format!("the scene has no key '{k}' to vary")))?;
            self.text(k, &v, 0.0)?;
        }
        Ok(())
    }

    fn run_point(&self, point: &[(String, f64)]) -> Result<Vec<(String, f64)>> {
        let mut doc = self.base.clone();
        for (k, v) in point {
            let current = doc
                .value(k)
                .ok_or_else(|| Error::Invalid(format!("the scene has no key '{k}' to vary")))?;
            let text = self.text(k, &current, *v)?;
            doc.set_value(k, &text)?;
        }
        Ok(doc
            .run()?
            .into_iter()
            .filter(|(name, _)| !describes_the_run(name))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stand-in document: a TOML table with dotted access whose "run" is a closed-form
    /// damper power `½ c ω² X²` with `X = Γ g / ω²` (so a wrong key or value shows).
    #[derive(Debug, Clone)]
    struct TomlDoc(toml::Table);

    impl SceneDocument for TomlDoc {
        fn value(&self, key: &str) -> Option<toml::Value> {
            let mut t = &self.0;
            let parts: Vec<&str> = key.split('.').collect();
            for p in &parts[..parts.len() - 1] {
                t = t.get(*p)?.as_table()?;
            }
            t.get(*parts.last()?).cloned()
        }
        fn set_value(&mut self, key: &str, text: &str) -> Result<()> {
            let v: toml::Value = format!("v = {text}")
                .parse::<toml::Table>()
                .map_err(|e| Error::Invalid(e.to_string()))?
                .remove("v")
                .ok_or_else(|| Error::Invalid("no value".into()))?;
            let parts: Vec<&str> = key.split('.').collect();
            let mut t = &mut self.0;
            for p in &parts[..parts.len() - 1] {
                t = t
                    .get_mut(*p)
                    .and_then(|x| x.as_table_mut())
                    .ok_or_else(|| Error::Invalid(format!("no table {p}")))?;
            }
            t.insert(parts[parts.len() - 1].to_string(), v);
            Ok(())
        }
        fn fingerprint(&self) -> String {
            crate::io::fingerprint(self.0.to_string().as_bytes())
        }
        fn run(&self) -> Result<Vec<(String, f64)>> {
            let g = self.value("shaking.acceleration_amplitude_g").unwrap();
            let f = self.value("shaking.frequency_hz").unwrap();
            let c = self.value("damper.damping_n_s_per_m").unwrap();
            let n = self.value("particles.count").unwrap();
            let w = 2.0 * std::f64::consts::PI * f.as_float().unwrap();
            let x = g.as_float().unwrap() * 9.80665 / (w * w);
            let p = 0.5 * c.as_float().unwrap() * w * w * x * x;
            Ok(vec![
                ("power_w".into(), p),
                ("run_time_s".into(), 0.25),
                ("points.particle_steps_per_s".into(), 1e7),
                (
                    "particles".into(),
                    n.as_integer().ok_or_else(|| {
                        Error::Invalid("particles.count: expected an integer".into())
                    })? as f64,
                ),
            ])
        }
    }

    fn doc() -> TomlDoc {
        TomlDoc(
            "kind = \"container\"\n[particles]\ncount = 200\n[shaking]\nfrequency_hz = 50.0\n\
             acceleration_amplitude_g = 1.6\ndirection = \"vertical\"\n[damper]\n\
             damping_n_s_per_m = 2.0\n"
                .parse()
                .unwrap(),
        )
    }

    #[test]
    fn labelled_axes_set_words() {
        // An axis over words: value i sets the i-th word as a TOML string; an index out of
        // range, a fractional index and a numeric key are clear errors; without labels the
        // word key still cannot vary.
        let axis = crate::study::design::Axis::labelled(
            "shaking.direction",
            vec!["vertical".into(), "horizontal".into()],
        )
        .unwrap();
        assert_eq!(axis.values, vec![0.0, 1.0]);
        assert_eq!(axis.label(1.0), Some("horizontal"));
        assert_eq!(axis.label(2.0), None);
        let plain = SceneExperiment::new(doc(), &[]).unwrap();
        assert!(plain.check_keys(&["shaking.direction".into()]).is_err());
        let e = SceneExperiment::new(doc(), &[])
            .unwrap()
            .with_labels(std::slice::from_ref(&axis));
        e.check_keys(&["shaking.direction".into()]).unwrap();
        let cur = e.base().value("shaking.direction").unwrap();
        assert_eq!(
            e.text("shaking.direction", &cur, 1.0).unwrap(),
            "\"horizontal\""
        );
        for bad in [2.0, 0.5, -1.0] {
            assert!(e.text("shaking.direction", &cur, bad).is_err(), "{bad}");
        }
        let num = SceneExperiment::new(doc(), &[]).unwrap().with_labels(&[
            crate::study::design::Axis::labelled("particles.count", vec!["a".into()]).unwrap(),
        ]);
        let cur = num.base().value("particles.count").unwrap();
        assert!(num.text("particles.count", &cur, 0.0).is_err());
        assert!(crate::study::design::Axis::labelled("k", vec![]).is_err());
    }

    #[test]
    fn points_set_float_and_integer_keys_on_a_copy() {
        let e =
            SceneExperiment::new(doc(), &[("shaking.frequency_hz".into(), "30.0".into())]).unwrap();
        e.check_keys(&[
            "shaking.acceleration_amplitude_g".into(),
            "particles.count".into(),
        ])
        .unwrap();
        let r = e
            .run_point(&[
                ("shaking.acceleration_amplitude_g".into(), 0.1 + 0.2),
                ("particles.count".into(), 260.0),
            ])
            .unwrap();
        // Analytic: ½ c ω² X² with X = Γ g / ω², at the overridden 30 Hz.
        let w = 2.0 * std::f64::consts::PI * 30.0;
        let x = (0.1 + 0.2) * 9.80665 / (w * w);
        assert_eq!(r[0].1, 0.5 * 2.0 * w * w * x * x);
        assert_eq!(r[1].1, 260.0);
        // Wall time and speed are not results: left out of the table.
        assert_eq!(r.len(), 2, "{r:?}");
        // The base document is untouched by a point.
        assert_eq!(
            e.base().value("particles.count").unwrap().as_integer(),
            Some(200)
        );
        assert_ne!(
            e.fingerprint(),
            SceneExperiment::new(doc(), &[]).unwrap().fingerprint()
        );
    }

    #[test]
    fn keys_that_cannot_vary_are_clear_errors() {
        let e = SceneExperiment::new(doc(), &[]).unwrap();
        let m = e
            .check_keys(&["shaking.direction".into()])
            .unwrap_err()
            .to_string();
        assert!(m.contains("not numeric"), "{m}");
        let m = e
            .check_keys(&["shaking.frequency".into()])
            .unwrap_err()
            .to_string();
        assert!(m.contains("no key 'shaking.frequency'"), "{m}");
        // A fractional value at an integer key reaches the scene as a float, which the
        // scene's own validation refuses by name.
        let m = e
            .run_point(&[("particles.count".into(), 200.5)])
            .unwrap_err()
            .to_string();
        assert!(m.contains("particles.count: expected an integer"), "{m}");
        assert_eq!(
            toml_number("k", &toml::Value::Integer(5), 7.0).unwrap(),
            "7"
        );
        assert_eq!(
            toml_number("k", &toml::Value::Integer(5), 7.5).unwrap(),
            "7.5"
        );
        assert!(SceneExperiment::new(doc(), &[("nope.x".into(), "1".into())]).is_err());
    }

    #[test]
    fn float_text_reads_back_exactly() {
        let cur = toml::Value::Float(1.0);
        for v in [0.1 + 0.2, 1e-5, 6e5, 1e21, 2.0] {
            let t = toml_number("k", &cur, v).unwrap();
            let back: toml::Table = format!("v = {t}").parse().unwrap();
            assert_eq!(back["v"].as_float().unwrap().to_bits(), v.to_bits(), "{t}");
        }
    }
}
