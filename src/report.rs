//! Reports: a short human table and, on request, one JSON object whose numeric fields carry
//! their unit in the key (`power_w`, `loss_factor`, `run_time_s`, …); an uncertainty is
//! `<quantity>_<unit>_uncertainty` (`power_w_uncertainty`, a 95 % half-width); counts are
//! integers. Every command builds a [`Report`] and calls [`Report::emit`].
//!
//! Two ways to build one:
//! - from a typed result ([`Report::for_result`]): the JSON *is* the serialised result (what
//!   a library or Python caller gets), and [`Report::row`] / [`Report::row_pm`] /
//!   [`Report::row_text`] add table rows only — every scene kind reports this way;
//! - key by key ([`Report::num`], [`Report::text`], [`Report::json`]), each call adding a
//!   table row and a JSON field side by side — the analyse and material commands.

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

    /// A report whose JSON is the serialised `result` (plus `notes` and `files_written`
    /// when present); add the table with [`Report::row`] and friends.
    pub fn for_result<T: serde::Serialize>(title: impl Into<String>, result: &T) -> Self {
        let json = match serde_json::to_value(result) {
            Ok(Value::Object(m)) => m,
            Ok(other) => {
                let mut m = Map::new();
                m.insert("result".into(), other);
                m
            }
            Err(e) => {
                let mut m = Map::new();
                m.insert("error".into(), Value::String(e.to_string()));
                m
            }
        };
        Self {
            title: title.into(),
            json,
            ..Default::default()
        }
    }

    /// A table row only (the JSON comes from the result): `label  value unit`.
    pub fn row(&mut self, label: &str, value: f64, unit: &str) -> &mut Self {
        self.rows.push(Row {
            label: label.into(),
            value: format!("{} {unit}", fmt_num(value)).trim_end().to_string(),
            note: String::new(),
        });
        self
    }

    /// A table row with an uncertainty: `label  value ± pm unit`.
    pub fn row_pm(&mut self, label: &str, value: f64, pm: f64, unit: &str) -> &mut Self {
        self.rows.push(Row {
            label: label.into(),
            value: format!("{} ± {} {unit}", fmt_num(value), fmt_num(pm))
                .trim_end()
                .to_string(),
            note: String::new(),
        });
        self
    }

    /// A table row of text.
    pub fn row_text(&mut self, label: &str, value: impl Into<String>) -> &mut Self {
        self.rows.push(Row {
            label: label.into(),
            value: value.into(),
            note: String::new(),
        });
        self
    }

    /// Take the table rows and notes of `other` (keeping this report's title and JSON), e.g.
    /// a part's table inside a composed result's report.
    pub fn absorb_table(&mut self, other: Report) -> &mut Self {
        self.rows.extend(other.rows);
        self.notes.extend(other.notes);
        if let Some(f) = other.json.get("files_written") {
            self.json.insert("files_written".into(), f.clone());
        }
        self
    }

    /// Record the files a run wrote: listed under the table and in JSON `files_written`.
    pub fn files(&mut self, paths: &[std::path::PathBuf]) -> &mut Self {
        if paths.is_empty() {
            return self;
        }
        let list: Vec<Value> = paths
            .iter()
            .map(|p| Value::String(p.display().to_string()))
            .collect();
        self.json.insert("files_written".into(), Value::Array(list));
        self.notes.push(format!(
            "wrote: {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        self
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

    /// A numeric quantity with an uncertainty (±), stored as `key` and its twin
    /// `<key>_uncertainty` (same unit: `power_w`, `power_w_uncertainty`).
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

    /// A warning: a result outside its physical bounds (or another reason to doubt it).
    /// Printed under the table as `warning: …` and gathered in JSON `warnings` (after any
    /// warnings the result itself carries).
    pub fn warning(&mut self, text: impl Into<String>) -> &mut Self {
        let t: String = text.into();
        self.notes.push(format!("warning: {t}"));
        match self.json.get_mut("warnings") {
            Some(Value::Array(a)) => a.push(Value::String(t)),
            _ => {
                self.json
                    .insert("warnings".into(), Value::Array(vec![Value::String(t)]));
            }
        }
        self
    }

    /// Remove every `null` from the JSON objects (recursively). Call once the result's
    /// numbers are known finite: a `null` is then an absent option, which is omitted.
    pub fn drop_nulls(&mut self) -> &mut Self {
        let mut v = Value::Object(std::mem::take(&mut self.json));
        drop_nulls(&mut v);
        if let Value::Object(m) = v {
            self.json = m;
        }
        self
    }

    /// The text [`Self::emit`] prints: JSON (one object) if `as_json`, else the table.
    pub fn render(&self, as_json: bool) -> String {
        if as_json {
            let mut j =
                serde_json::to_string_pretty(&self.to_json()).unwrap_or_else(|_| "{}".into());
            j.push('\n');
            j
        } else {
            self.to_table()
        }
    }

    /// Print to stdout: JSON (one object) if `as_json`, else the table. A write error (a full
    /// disk behind `> file`, `> /dev/full`) is returned; a reader that closed the pipe
    /// (`grainrig … | head`) took what it wanted and is not an error.
    pub fn emit(&self, as_json: bool) -> std::io::Result<()> {
        write_stdout(&self.render(as_json))
    }
}

/// Write `text` to stdout and flush it; a closed pipe is not an error, any other failure is.
pub fn write_stdout(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}

/// Remove, recursively, every object key whose value is `null`.
pub fn drop_nulls(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|_, x| !x.is_null());
            for x in m.values_mut() {
                drop_nulls(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(drop_nulls),
        _ => {}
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

    /// Absent options (null once the numbers are known finite) are omitted, at any depth.
    #[test]
    fn nulls_dropped_recursively_and_warnings_gathered() {
        let mut r = Report::for_result(
            "t",
            &serde_json::json!({"a": null, "b": {"c": null, "d": 1}, "e": [{"f": null}],
                                "warnings": ["rig: contacts opened"]}),
        );
        r.warning("loss_factor = -30.80 is outside its physical bound");
        r.drop_nulls();
        let j = r.to_json();
        assert_eq!(j["b"], serde_json::json!({"d": 1}));
        assert_eq!(j["e"], serde_json::json!([{}]));
        assert!(j.get("a").is_none());
        assert_eq!(j["warnings"].as_array().unwrap().len(), 2);
        assert!(r.to_table().contains("warning: loss_factor"));
    }

    #[test]
    fn number_format() {
        assert_eq!(fmt_num(0.14), "0.1400");
        assert_eq!(fmt_num(1234.5), "1234");
        assert_eq!(fmt_num(1.5e-7), "1.5000e-7");
    }
}
