//! The thesis's findings beside ours: a study file's `[[thesis]]` entries, each a number (or
//! a stated claim) the thesis gives for its figure and the same quantity measured from the
//! study's points.
//!
//! ```toml
//! [[thesis]]
//! figure = "Figure 7.6"
//! claim = "equivalent damping largest near 1.6 g"
//! metric = "argmax"                 # see below
//! field = "rig_ceq_n_s_per_m"
//! key = "shaking.acceleration_amplitude_g"
//! thesis_value = 1.6                # optional: the thesis's number, if it gives one
//! ```
//! Metrics (`at` and `reference_at` pick one point by the values of varied keys):
//! - `value`: `field` at `at`;
//! - `argmax` / `argmin`: the value of `key` where `field` is largest / smallest;
//! - `ratio`: `field` at `at` over `field` at `reference_at`;
//! - `max_over_min`: largest over smallest `field` over all points (1 = insensitive);
//! - `over_linear_damper`: `field` (a power) at `at` over a linear viscous damper's power
//!   there, the damper matched to `field` at `reference_at` — at a constant acceleration
//!   amplitude a linear damper's power falls as 1/f² (P = ½c(Γg)²/ω²), so this is
//!   P(at)/P(ref) · (f_at/f_ref)² with f the value of `key` (Figure 7.7).

use crate::error::{Error, Result};
use crate::study::PointRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// `field` at one point.
    Value,
    /// The key where `field` is largest.
    Argmax,
    /// The key where `field` is smallest.
    Argmin,
    /// `field` at `at` / `field` at `reference_at`.
    Ratio,
    /// max / min of `field` over all points.
    MaxOverMin,
    /// `field` at `at` over a linear damper matched at `reference_at` (module doc).
    OverLinearDamper,
}

impl Metric {
    /// The name a study file writes (`argmax`, `max_over_min`, …).
    pub fn name(self) -> &'static str {
        match self {
            Metric::Value => "value",
            Metric::Argmax => "argmax",
            Metric::Argmin => "argmin",
            Metric::Ratio => "ratio",
            Metric::MaxOverMin => "max_over_min",
            Metric::OverLinearDamper => "over_linear_damper",
        }
    }
}

/// One `[[thesis]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisCheck {
    /// Which figure or table of the thesis.
    pub figure: String,
    /// The finding in words.
    pub claim: String,
    /// What is measured.
    pub metric: Metric,
    /// The result field.
    pub field: String,
    /// The varied key (argmax, argmin, over_linear_damper).
    #[serde(default)]
    pub key: Option<String>,
    /// The point (values of varied keys).
    #[serde(default)]
    pub at: BTreeMap<String, f64>,
    /// The reference point (ratio, over_linear_damper).
    #[serde(default)]
    pub reference_at: BTreeMap<String, f64>,
    /// The thesis's number, where it gives one.
    #[serde(default)]
    pub thesis_value: Option<f64>,
}

/// A check evaluated on a study's points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThesisRow {
    /// The entry.
    #[serde(flatten)]
    pub check: ThesisCheck,
    /// Our value.
    pub ours: f64,
}

fn pick<'a>(
    keys: &[String],
    records: &'a [PointRecord],
    at: &BTreeMap<String, f64>,
    what: &str,
) -> Result<&'a PointRecord> {
    let mut idx = Vec::new();
    for (k, v) in at {
        let i = keys.iter().position(|x| x == k).ok_or_else(|| {
            Error::Invalid(format!("[[thesis]] {what}: '{k}' is not a varied key"))
        })?;
        idx.push((i, *v));
    }
    records
        .iter()
        .find(|r| {
            idx.iter()
                .all(|(i, v)| (r.values[*i] - v).abs() <= 1e-9 * v.abs().max(1e-300))
        })
        .ok_or_else(|| Error::Invalid(format!("[[thesis]] {what}: no point at {at:?}")))
}

fn field(r: &PointRecord, f: &str) -> Result<f64> {
    r.results
        .iter()
        .find(|(k, _)| k == f)
        .map(|(_, v)| *v)
        .ok_or_else(|| Error::Invalid(format!("[[thesis]]: point {} has no '{f}'", r.index)))
}

fn key_index(keys: &[String], c: &ThesisCheck) -> Result<usize> {
    let k = c
        .key
        .as_deref()
        .or(keys.first().map(|s| s.as_str()))
        .unwrap_or("");
    keys.iter()
        .position(|x| x == k)
        .ok_or_else(|| Error::Invalid(format!("[[thesis]] {}: '{k}' is not a varied key", c.claim)))
}

/// Evaluate one check.
pub fn evaluate(c: &ThesisCheck, keys: &[String], records: &[PointRecord]) -> Result<f64> {
    if records.is_empty() {
        return Err(Error::Invalid("[[thesis]]: no points".into()));
    }
    let vals: Vec<(f64, &PointRecord)> = records
        .iter()
        .map(|r| Ok((field(r, &c.field)?, r)))
        .collect::<Result<_>>()?;
    Ok(match c.metric {
        Metric::Value => field(pick(keys, records, &c.at, &c.claim)?, &c.field)?,
        Metric::Argmax | Metric::Argmin => {
            let i = key_index(keys, c)?;
            let best = vals
                .iter()
                .max_by(|a, b| {
                    if c.metric == Metric::Argmax {
                        a.0.total_cmp(&b.0)
                    } else {
                        b.0.total_cmp(&a.0)
                    }
                })
                .map(|(_, r)| r.values[i])
                .unwrap_or(f64::NAN);
            best
        }
        Metric::Ratio => {
            field(pick(keys, records, &c.at, &c.claim)?, &c.field)?
                / field(pick(keys, records, &c.reference_at, &c.claim)?, &c.field)?
        }
        Metric::MaxOverMin => {
            let max = vals.iter().map(|v| v.0).fold(f64::NEG_INFINITY, f64::max);
            let min = vals.iter().map(|v| v.0).fold(f64::INFINITY, f64::min);
            max / min
        }
        Metric::OverLinearDamper => {
            let i = key_index(keys, c)?;
            let a = pick(keys, records, &c.at, &c.claim)?;
            let r = pick(keys, records, &c.reference_at, &c.claim)?;
            let fa = a.values[i];
            let fr = r.values[i];
            field(a, &c.field)? / field(r, &c.field)? * (fa / fr).powi(2)
        }
    })
}

/// Evaluate every check; a value that is not finite is an error naming the check.
pub fn evaluate_all(
    checks: &[ThesisCheck],
    keys: &[String],
    records: &[PointRecord],
) -> Result<Vec<ThesisRow>> {
    checks
        .iter()
        .map(|c| {
            let ours = evaluate(c, keys, records)?;
            if !ours.is_finite() {
                return Err(Error::Invalid(format!(
                    "[[thesis]] {} ({}): our value is {ours}",
                    c.claim, c.figure
                )));
            }
            Ok(ThesisRow {
                check: c.clone(),
                ours,
            })
        })
        .collect()
}

/// The table as CSV text (figure, claim, metric, field, thesis_value, ours).
pub fn to_csv(rows: &[ThesisRow]) -> String {
    let q = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let mut s = String::from("figure,claim,metric,field,thesis_value,ours\n");
    for r in rows {
        let m = r.check.metric.name();
        s.push_str(&format!(
            "{},{},{m},{},{},{:e}\n",
            q(&r.check.figure),
            q(&r.check.claim),
            r.check.field,
            r.check
                .thesis_value
                .map(|v| format!("{v:e}"))
                .unwrap_or_default(),
            r.ours
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(i: usize, f: f64, p: f64) -> PointRecord {
        PointRecord {
            index: i,
            values: vec![f],
            results: vec![("power_w".into(), p)],
            run_time_s: 0.0,
        }
    }

    fn check(metric: Metric) -> ThesisCheck {
        ThesisCheck {
            figure: "F".into(),
            claim: "c".into(),
            metric,
            field: "power_w".into(),
            key: None,
            at: BTreeMap::from([("f".to_string(), 90.0)]),
            reference_at: BTreeMap::from([("f".to_string(), 30.0)]),
            thesis_value: None,
        }
    }

    #[test]
    fn metrics_on_constructed_points() {
        let keys = vec!["f".to_string()];
        // A linear damper at constant acceleration: P ∝ 1/f² (values by hand: 9, 1, 0.36).
        let lin = [rec(0, 30.0, 9.0), rec(1, 90.0, 1.0), rec(2, 150.0, 0.36)];
        let v = |m| evaluate(&check(m), &keys, &lin).unwrap();
        assert!((v(Metric::OverLinearDamper) - 1.0).abs() < 1e-12);
        assert_eq!(v(Metric::Value), 1.0);
        assert_eq!(v(Metric::Ratio), 1.0 / 9.0);
        assert_eq!(v(Metric::Argmax), 30.0);
        assert_eq!(v(Metric::Argmin), 150.0);
        assert_eq!(v(Metric::MaxOverMin), 9.0 / 0.36);
        let mut c = check(Metric::Value);
        c.at = BTreeMap::from([("f".to_string(), 40.0)]);
        assert!(evaluate(&c, &keys, &lin).is_err());
        c.at = BTreeMap::from([("g".to_string(), 30.0)]);
        assert!(evaluate(&c, &keys, &lin).is_err());
    }
}
