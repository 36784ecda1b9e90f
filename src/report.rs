//! Reports: a short human table and, on request, one JSON object whose numeric fields carry
//! their unit in the key (`power_w`, `loss_factor`, `run_time_s`, …). Every command builds a
//! [`Report`] and calls [`Report::emit`].

use serde_json::{Map, Value};
use std::time::Instant;

/// One printed row: label, value (already formatted), and an optional comment.
#[derive(Debug, Clone)]
struct Row {
    label: String,
    value: String,
    note: String,
}

/// A result report: human rows plus a JSON object built side by side.
#[derive(Debug, Clone, Default)]
pub struct Report {
    title: String,
    rows: Vec<Row>,
    notes: Vec<String>,
    json: Map<String, Value>,
}

impl Report {
    /// A new, empty report with a title line.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Default::default()
        }
    }

    /// A numeric quantity: printed as `label  value unit`, stored in JSON under `key`
    /// (the key must carry the unit, e.g. `power_w`).
    pub fn num(&mut self, key: &str, label: &str, value: f64, unit: &str) -> &mut Self {
        self.rows.push(Row {
            label: label.into(),
            value: format!("{} {unit}", fmt_num(value)),
            note: String::new(),
        });
        self.json.insert(key.into(), num_value(value));
        self
    }

    /// A numeric quantity with an uncertainty (±), stored as `key` and `key`'s
    /// `_uncertainty` twin (unit suffix kept: `power_w` → `power_uncertainty_w` is *not*
    /// attempted; the twin is `<key>_uncertainty`, same unit as `key`).
    pub fn num_pm(&mut self, key: &str, label: &str, value: f64, pm: f64, unit: &str) -> &mut Self {
        self.rows.push(Row {
            label: label.into(),
            value: format!("{} ± {} {unit}", fmt_num(value), fmt_num(pm)),
            note: String::new(),
        });
        self.json.insert(key.into(), num_value(value));
        self.json
            .insert(format!("{key}_uncertainty"), num_value(pm));
        self
    }

    /// Attach a comment to the last row (e.g. "thesis: 0.14 W").
    pub fn note_last(&mut self, note: impl Into<String>) -> &mut Self {
        if let Some(r) = self.rows.last_mut() {
            r.note = note.into();
        }
        self
    }

    /// A text field (printed and stored as a JSON string).
    pub fn text(&mut self, key: &str, label: &str, value: impl Into<String>) -> &mut Self {
        let v: String = value.into();
        self.rows.push(Row {
            label: label.into(),
            value: v.clone(),
            note: String::new(),
        });
        self.json.insert(key.into(), Value::String(v));
        self
    }

    /// A JSON-only field (arrays, nested objects, tables).
    pub fn json(&mut self, key: &str, value: Value) -> &mut Self {
        self.json.insert(key.into(), value);
        self
    }

    /// A free-text line printed under the table (and gathered in JSON `notes`).
    pub fn line(&mut self, text: impl Into<String>) -> &mut Self {
        self.notes.push(text.into());
        self
    }

    /// The JSON object built so far.
    pub fn to_json(&self) -> Value {
        let mut m = self.json.clone();
        if !self.notes.is_empty() {
            m.insert(
                "notes".into(),
                Value::Array(self.notes.iter().cloned().map(Value::String).collect()),
            );
        }
        Value::Object(m)
    }

    /// The human table as text.
    pub fn to_table(&self) -> String {
        let w = self
            .rows
            .iter()
            .map(|r| r.label.chars().count())
            .max()
            .unwrap_or(0);
        let vw = self
            .rows
            .iter()
            .map(|r| r.value.chars().count())
            .max()
            .unwrap_or(0);
        let mut s = format!("{}\n", self.title);
        for r in &self.rows {
            let pad = w - r.label.chars().count();
            let vpad = vw - r.value.chars().count();
            if r.note.is_empty() {
                s.push_str(&format!("  {}{}  {}\n", r.label, " ".repeat(pad), r.value));
            } else {
                s.push_str(&format!(
                    "  {}{}  {}{}  ({})\n",
                    r.label,
                    " ".repeat(pad),
                    r.value,
                    " ".repeat(vpad),
                    r.note
                ));
            }
        }
        for n in &self.notes {
            s.push_str(&format!("  {n}\n"));
        }
        s
    }

    /// Print to stdout: JSON (one object) if `as_json`, else the table.
    pub fn emit(&self, as_json: bool) {
        use std::io::Write;
        let text = if as_json {
            let mut j =
                serde_json::to_string_pretty(&self.to_json()).unwrap_or_else(|_| "{}".into());
            j.push('\n');
            j
        } else {
            self.to_table()
        };
        // A closed pipe (`grainrig … | head`) is not an error worth a panic: stop quietly.
        let mut out = std::io::stdout().lock();
        let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
    }
}

/// A JSON number, or `null` for non-finite values (JSON has no NaN).
pub fn num_value(v: f64) -> Value {
    serde_json::Number::from_f64(v)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

/// Format a number with 4 significant figures, switching to exponent form when very large or
/// small.
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{v:.4e}")
    } else {
        let digits = if a == 0.0 {
            3
        } else {
            (3 - a.log10().floor() as i32).max(0) as usize
        };
        format!("{v:.digits$}")
    }
}

/// Wall-clock stopwatch for the `run_time_s` every result carries.
#[derive(Debug, Clone, Copy)]
pub struct Stopwatch(Instant);

impl Stopwatch {
    /// Start now.
    pub fn start() -> Self {
        Self(Instant::now())
    }
    /// Seconds since start.
    pub fn seconds(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_keys_and_nan_as_null() {
        let mut r = Report::new("t");
        r.num("power_w", "power", 0.5, "W")
            .num_pm("loss_factor", "η", 0.3, 0.01, "")
            .num("bad_w", "bad", f64::NAN, "W");
        let j = r.to_json();
        assert_eq!(j["power_w"], 0.5);
        assert_eq!(j["loss_factor_uncertainty"], 0.01);
        assert!(j["bad_w"].is_null());
        assert!(r.to_table().contains("0.5000 W"));
    }

    #[test]
    fn number_format() {
        assert_eq!(fmt_num(0.14), "0.1400");
        assert_eq!(fmt_num(1234.5), "1234");
        assert_eq!(fmt_num(1.5e-7), "1.5000e-7");
    }
}
