//! Study designs: grids over keys (full factorial or zipped) and Monte Carlo samples, their
//! expansion into an ordered list of points, and the split of that list into shards.
//!
//! Point order is part of a study's identity: a grid expands row-major with the *first* axis
//! varying slowest (like nested loops in the order the axes are given); a sensitivity
//! design expands in the Saltelli block layout of [`crate::study::sensitivity`].

use crate::error::{Error, Result};
use crate::study::sensitivity::SensitivityDesign;
use crate::study::MAX_POINTS;
use serde::{Deserialize, Serialize};

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted scene key (`shaking.acceleration_amplitude_g`) or analytic key.
    pub key: String,
    /// The values, in order.
    pub values: Vec<f64>,
    /// Whether the values were spaced logarithmically (figures then use a log axis).
    pub log: bool,
    /// For a key whose scene value is a word (`contact_law.kind`): the words, value i
    /// standing for `labels[i]` (the table keeps the index, figures and the scene the word).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub labels: Vec<String>,
}

impl Axis {
    /// `n` values from `start` to `stop` inclusive, evenly spaced (or evenly in log10 when
    /// `log`; both ends must then be positive). The ends are exact.
    pub fn range(key: &str, start: f64, stop: f64, n: usize, log: bool) -> Result<Axis> {
        let bad = |m: String| Error::Invalid(format!("--vary {key}: {m}"));
        if !start.is_finite() || !stop.is_finite() {
            return Err(bad("start and stop must be finite numbers".into()));
        }
        if n == 0 {
            return Err(bad("the number of points must be at least 1".into()));
        }
        if n == 1 && start != stop {
            return Err(bad(format!(
                "1 point from {start} to {stop}: give n ≥ 2, or start = stop"
            )));
        }
        if n > MAX_POINTS {
            return Err(bad(format!("{n} points is more than {MAX_POINTS}")));
        }
        if log && (start <= 0.0 || stop <= 0.0) {
            return Err(bad(format!(
                "a log range needs positive ends (got {start} and {stop})"
            )));
        }
        let mut values = Vec::with_capacity(n);
        for i in 0..n {
            let v = if i == 0 {
                start
            } else if i == n - 1 {
                stop
            } else {
                let t = i as f64 / (n - 1) as f64;
                if log {
                    10f64.powf(start.log10() + t * (stop.log10() - start.log10()))
                } else {
                    start + t * (stop - start)
                }
            };
            values.push(v);
        }
        Ok(Axis {
            key: key.to_string(),
            values,
            log,
            labels: Vec::new(),
        })
    }

    /// An axis with the given values (at least one, all finite).
    pub fn list(key: &str, values: Vec<f64>, log: bool) -> Result<Axis> {
        if values.is_empty() {
            return Err(Error::Invalid(format!("--vary {key}: no values")));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(Error::Invalid(format!(
                "--vary {key}: {v} is not a finite number"
            )));
        }
        if log && values.iter().any(|&v| v <= 0.0) {
            return Err(Error::Invalid(format!(
                "--vary {key}: a log axis needs positive values"
            )));
        }
        Ok(Axis {
            key: key.to_string(),
            values,
            log,
            labels: Vec::new(),
        })
    }

    /// An axis over words (`labels`), as values 0, 1, …: each point sets the key to its word.
    pub fn labelled(key: &str, labels: Vec<String>) -> Result<Axis> {
        if labels.is_empty() {
            return Err(Error::Invalid(format!("--vary {key}: no labels")));
        }
        if let Some(l) = labels.iter().find(|l| l.trim().is_empty()) {
            return Err(Error::Invalid(format!("--vary {key}: empty label '{l}'")));
        }
        let mut axis = Axis::list(key, (0..labels.len()).map(|i| i as f64).collect(), false)?;
        axis.labels = labels;
        Ok(axis)
    }

    /// The word value `v` stands for on a labelled axis.
    pub fn label(&self, v: f64) -> Option<&str> {
        (v >= 0.0 && v.fract() == 0.0)
            .then(|| self.labels.get(v as usize).map(String::as_str))
            .flatten()
    }

    /// Parse a command-line axis: `key=start:stop:n`, `key=start:stop:n:log`, or a list
    /// `key=v1,v2,…`. `log` (from `--log`) makes ranges logarithmic.
    pub fn parse(spec: &str, log: bool) -> Result<Axis> {
        let (key, rest) = spec.split_once('=').ok_or_else(|| {
            Error::Invalid(format!(
                "--vary {spec}: expected key=start:stop:n or key=v1,v2,…"
            ))
        })?;
        let key = key.trim();
        if key.is_empty() {
            return Err(Error::Invalid(format!("--vary {spec}: the key is empty")));
        }
        let num = |t: &str| -> Result<f64> {
            t.trim().parse::<f64>().map_err(|_| {
                Error::Invalid(format!("--vary {spec}: '{}' is not a number", t.trim()))
            })
        };
        if rest.contains(':') {
            let parts: Vec<&str> = rest.split(':').collect();
            let (parts, log) = match parts.last() {
                Some(&"log") => (&parts[..parts.len() - 1], true),
                _ => (&parts[..], log),
            };
            if parts.len() != 3 {
                return Err(Error::Invalid(format!(
                    "--vary {spec}: a range is start:stop:n (optionally :log)"
                )));
            }
            let n: usize = parts[2].trim().parse().map_err(|_| {
                Error::Invalid(format!(
                    "--vary {spec}: the number of points '{}' is not a whole number",
                    parts[2].trim()
                ))
            })?;
            Axis::range(key, num(parts[0])?, num(parts[1])?, n, log)
        } else {
            let values = rest.split(',').map(num).collect::<Result<Vec<f64>>>()?;
            Axis::list(key, values, log)
        }
    }
}

/// How several axes combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every combination (full factorial), first axis slowest.
    Grid,
    /// The i-th point takes the i-th value of every axis (axes of equal length).
    Zip,
}

/// What a study varies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// A grid over axes.
    Grid {
        /// The axes, in order.
        axes: Vec<Axis>,
        /// Full factorial or zipped.
        combine: Combine,
    },
    /// A Monte Carlo sample for a sensitivity analysis.
    Sensitivity(SensitivityDesign),
}

impl Design {
    /// The varied keys, in column order.
    pub fn keys(&self) -> Vec<String> {
        match self {
            Design::Grid { axes, .. } => axes.iter().map(|a| a.key.clone()).collect(),
            Design::Sensitivity(s) => s.inputs.iter().map(|i| i.key.clone()).collect(),
        }
    }

    /// Check the design is well formed (keys unique, zipped axes of equal length, size
    /// bounded).
    pub fn validate(&self) -> Result<()> {
        let keys = self.keys();
        if keys.is_empty() {
            return Err(Error::Invalid("the study varies no key".into()));
        }
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].contains(k) {
                return Err(Error::Invalid(format!("the key '{k}' is varied twice")));
            }
        }
        match self {
            Design::Grid { axes, combine } => {
                if *combine == Combine::Zip {
                    let n = axes[0].values.len();
                    if let Some(a) = axes.iter().find(|a| a.values.len() != n) {
                        return Err(Error::Invalid(format!(
                            "--zip needs axes of equal length: '{}' has {n} values, '{}' has {}",
                            axes[0].key,
                            a.key,
                            a.values.len()
                        )));
                    }
                } else {
                    let mut n: usize = 1;
                    for a in axes {
                        n = n.saturating_mul(a.values.len());
                    }
                    if n > MAX_POINTS {
                        return Err(Error::Invalid(format!(
                            "the grid has {n} points, more than {MAX_POINTS}"
                        )));
                    }
                }
                Ok(())
            }
            Design::Sensitivity(s) => s.validate(),
        }
    }

    /// Expand to the ordered list of points (values in [`Design::keys`] order).
    pub fn points(&self) -> Result<Vec<Vec<f64>>> {
        self.validate()?;
        match self {
            Design::Grid { axes, combine } => Ok(match combine {
                Combine::Zip => (0..axes[0].values.len())
                    .map(|i| axes.iter().map(|a| a.values[i]).collect())
                    .collect(),
                Combine::Grid => {
                    let mut pts: Vec<Vec<f64>> = vec![Vec::new()];
                    for a in axes {
                        let mut next = Vec::with_capacity(pts.len() * a.values.len());
                        for p in &pts {
                            for &v in &a.values {
                                let mut q = p.clone();
                                q.push(v);
                                next.push(q);
                            }
                        }
                        pts = next;
                    }
                    pts
                }
            }),
            Design::Sensitivity(s) => Ok(s.points()),
        }
    }
}

/// The K-th of N disjoint parts of a study (1-based K, as written `K/N`).
///
/// Shard K holds the points whose index i satisfies `i mod N = K − 1` (round robin), so a
/// sweep whose cost grows along an axis spreads evenly over the shards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number K.
    pub index: usize,
    /// Number of shards N.
    pub count: usize,
}

impl Shard {
    /// Parse `K/N` with 1 ≤ K ≤ N.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            Error::Invalid(format!(
                "--shard {text}: expected K/N with 1 ≤ K ≤ N (e.g. 2/6)"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether point `i` (0-based) belongs to this shard.
    pub fn contains(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_have_exact_ends_and_even_steps() {
        let a = Axis::parse("k=0.5:6:12", false).unwrap();
        assert_eq!(a.values.len(), 12);
        assert_eq!(a.values[0], 0.5);
        assert_eq!(a.values[11], 6.0);
        assert!((a.values[1] - 1.0).abs() < 1e-15);
        let l = Axis::parse("k=0.01:10:4:log", false).unwrap();
        assert!(l.log);
        for (got, want) in l.values.iter().zip([0.01, 0.1, 1.0, 10.0]) {
            assert!((got / want - 1.0).abs() < 1e-14, "{got} vs {want}");
        }
        let s = Axis::parse("k=1,2,5", false).unwrap();
        assert_eq!(s.values, vec![1.0, 2.0, 5.0]);
    }

    #[test]
    fn bad_axes_are_clear_errors() {
        for (spec, needle) in [
            ("k", "expected key="),
            ("k=1:2", "start:stop:n"),
            ("k=1:2:x", "not a whole number"),
            ("k=1:2:0", "at least 1"),
            ("k=a,2", "'a' is not a number"),
            ("k=0:1:3:log", "positive ends"),
            ("=1,2", "key is empty"),
        ] {
            let e = Axis::parse(spec, false).unwrap_err().to_string();
            assert!(e.contains(needle), "{spec}: {e}");
        }
    }

    #[test]
    fn grid_is_row_major_first_axis_slowest_and_zip_pairs() {
        let a = Axis::list("a", vec![1.0, 2.0], false).unwrap();
        let b = Axis::list("b", vec![10.0, 20.0, 30.0], false).unwrap();
        let g = Design::Grid {
            axes: vec![a.clone(), b.clone()],
            combine: Combine::Grid,
        };
        let p = g.points().unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], vec![1.0, 10.0]);
        assert_eq!(p[2], vec![1.0, 30.0]);
        assert_eq!(p[3], vec![2.0, 10.0]);
        let z = Design::Grid {
            axes: vec![a, b],
            combine: Combine::Zip,
        };
        assert!(z.points().unwrap_err().to_string().contains("equal length"));
    }

    #[test]
    fn shards_are_disjoint_and_cover() {
        for n in 1..7 {
            for i in 0..50 {
                let owners = (1..=n)
                    .filter(|&k| Shard { index: k, count: n }.contains(i))
                    .count();
                assert_eq!(owners, 1);
            }
        }
        assert!(Shard::parse("0/3").is_err());
        assert!(Shard::parse("4/3").is_err());
        assert_eq!(Shard::parse("2/6").unwrap(), Shard { index: 2, count: 6 });
    }
}
