//! The one TOML reader every scene kind goes through: a scene file kept as an editable
//! document, with
//! - dotted-path access to any key (`shaking.frequency_hz`, `shaking.points[2].frequency_hz`
//!   or `shaking.points.2.frequency_hz`) to read it or set it (`--set`, sweeps);
//! - typed deserialisation that rejects unknown keys (every scene struct denies them) and
//!   reports file, line and the dotted key of whatever is wrong;
//! - section-aware line lookup from the parser's spans, so an error on `[particles] mass_kg`
//!   points at that line and never at `[box] mass_kg`;
//! - path resolution relative to the scene file;
//! - a fingerprint of the effective text, which names a study's base experiment.
//!
//! Errors found after deserialisation (a value out of range) come from the models as
//! [`InputError`]s that name a dotted key but no file ([`InputError::key`]);
//! [`SceneDoc::locate`] adds the scene file and the key's line.

use crate::error::{Error, InputError, Result};
use std::path::{Path, PathBuf};
use toml_edit::{DocumentMut, ImDocument, Item, Value};

/// One step of a dotted path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Split `a.b[2].c` or `a.b.2.c` into segments.
fn segments(path: &str) -> std::result::Result<Vec<Seg>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        if part.is_empty() {
            return Err(format!("empty segment in key path '{path}'"));
        }
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            match name.parse::<usize>() {
                Ok(i) if !out.is_empty() => out.push(Seg::Index(i)),
                _ => out.push(Seg::Key(name.to_string())),
            }
        }
        let mut r = rest;
        while let Some(stripped) = r.strip_prefix('[') {
            let Some(close) = stripped.find(']') else {
                return Err(format!("unclosed '[' in key path '{path}'"));
            };
            let idx = stripped[..close]
                .parse::<usize>()
                .map_err(|_| format!("bad index '{}' in key path '{path}'", &stripped[..close]))?;
            out.push(Seg::Index(idx));
            r = &stripped[close + 1..];
        }
        if !r.is_empty() {
            return Err(format!("unexpected '{r}' in key path '{path}'"));
        }
    }
    if out.is_empty() {
        return Err("empty key path".into());
    }
    Ok(out)
}

/// A scene override (`--set key=value`), kept so errors on it can name it.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key.
    pub key: String,
    /// The value as written (TOML syntax).
    pub value: String,
}

/// A scene file as an editable TOML document.
#[derive(Debug, Clone)]
pub struct SceneDoc {
    path: PathBuf,
    original: String,
    doc: DocumentMut,
    overrides: Vec<Override>,
}

/// Largest scene file accepted, bytes: a scene is a few kilobytes; a larger file is not one.
pub const MAX_SCENE_BYTES: u64 = 4 << 20;

/// Longest line of a scene file, bytes.
pub const MAX_SCENE_LINE_BYTES: usize = 64 << 10;

/// Longest excerpt of the user's text an error message quotes, characters.
pub const MAX_QUOTE_CHARS: usize = 120;

/// `s` cut to [`MAX_QUOTE_CHARS`] characters, with the length of what was left out.
pub fn excerpt(s: &str) -> String {
    let n = s.chars().count();
    if n <= MAX_QUOTE_CHARS {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX_QUOTE_CHARS).collect();
        format!("{head}… ({} more characters)", n - MAX_QUOTE_CHARS)
    }
}

fn line_at(text: &str, byte: usize) -> usize {
    text[..byte.min(text.len())].matches('\n').count() + 1
}

impl SceneDoc {
    /// Read and parse a scene file.
    pub fn read(path: &Path) -> Result<Self> {
        let size = std::fs::metadata(path)
            .map_err(|source| Error::Io {
                path: path.to_path_buf(),
                source,
            })?
            .len();
        if size > MAX_SCENE_BYTES {
            return Err(InputError::new(
                path,
                format!(
                    "{size} bytes is not a scene file (at most {MAX_SCENE_BYTES} bytes are read)"
                ),
            )
            .into());
        }
        let text = crate::io::read_to_string(path)?;
        Self::from_text(path, &text)
    }

    /// Parse scene text; `path` names it in errors and anchors relative paths.
    pub fn from_text(path: &Path, text: &str) -> Result<Self> {
        if let Some((i, l)) = text
            .split('\n')
            .enumerate()
            .find(|(_, l)| l.len() > MAX_SCENE_LINE_BYTES)
        {
            return Err(InputError::new(
                path,
                format!(
                    "line of {} bytes is longer than the {MAX_SCENE_LINE_BYTES} a scene line may \
                     have: {}",
                    l.len(),
                    excerpt(l)
                ),
            )
            .at_line(i + 1)
            .into());
        }
        let doc = text.parse::<DocumentMut>().map_err(|e| {
            let mut ie = InputError::new(path, excerpt(e.message()));
            if let Some(s) = e.span() {
                ie = ie.at_line(line_at(text, s.start));
            }
            Error::Input(ie)
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            original: text.to_string(),
            doc,
            overrides: Vec::new(),
        })
    }

    /// The scene file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The directory relative paths in the scene are resolved against.
    pub fn base_dir(&self) -> PathBuf {
        match self.path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        }
    }

    /// A path written in the scene, resolved against the scene file's directory.
    pub fn resolve(&self, p: impl AsRef<Path>) -> PathBuf {
        let p = p.as_ref();
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base_dir().join(p)
        }
    }

    /// The file stem of the scene (`container-vertical-50hz` for
    /// `rigs/container-vertical-50hz.toml`), used to name its outputs.
    pub fn stem(&self) -> String {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into())
    }

    /// The scene's `kind`, or an error naming the key.
    pub fn kind(&self) -> Result<String> {
        match self.doc.get("kind").and_then(Item::as_str) {
            Some(s) => Ok(s.to_string()),
            None => Err(InputError::new(
                &self.path,
                "the scene needs a top-level `kind = \"…\"` naming the experiment",
            )
            .field("kind")
            .into()),
        }
    }

    /// The overrides applied so far, in order.
    pub fn overrides(&self) -> &[Override] {
        &self.overrides
    }

    /// The effective scene text (the file with every override applied).
    pub fn text(&self) -> String {
        if self.overrides.is_empty() {
            self.original.clone()
        } else {
            self.doc.to_string()
        }
    }

    /// A fingerprint (FNV-1a, hex) of the effective text: equal for equal experiments.
    pub fn fingerprint(&self) -> String {
        crate::io::fingerprint(self.text().as_bytes())
    }

    /// The value at a dotted key, as TOML text (`1.6`, `"vertical"`, `[0.18, 0.12, 0.04]`),
    /// or `None` when the scene does not set it.
    pub fn get(&self, key: &str) -> Option<String> {
        let segs = segments(key).ok()?;
        match get_value(self.doc.as_table(), &segs)? {
            ValueRef::Value(v) => {
                let mut v = v.clone();
                v.decor_mut().clear();
                Some(v.to_string())
            }
            ValueRef::Other => Some("(table)".into()),
        }
    }

    /// The number at a dotted key (integer or float), if the scene sets one.
    pub fn get_f64(&self, key: &str) -> Option<f64> {
        let segs = segments(key).ok()?;
        match get_value(self.doc.as_table(), &segs)? {
            ValueRef::Value(Value::Float(f)) => Some(*f.value()),
            ValueRef::Value(Value::Integer(i)) => Some(*i.value() as f64),
            _ => None,
        }
    }

    /// Set a dotted key to a value written in TOML syntax (`1.6`, `"horizontal"`,
    /// `[1, 0, 0]`; a bare word that is not a number or boolean is taken as a string).
    /// Tables on the path are created as needed; an integer given for a key that holds a
    /// float becomes a float, and an integral float for an integer key becomes an integer.
    /// Unknown keys are accepted here and refused, with the key named, when the scene is
    /// built.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let bad =
            |msg: String| -> Error { InputError::new("--set", msg).field(key.to_string()).into() };
        let segs = segments(key).map_err(bad)?;
        let mut v: Value = match value.trim().parse::<Value>() {
            Ok(v) => v,
            Err(_) => Value::from(value.trim()),
        };
        v.decor_mut().clear();
        // Keep the key's numeric type.
        if let Some(ValueRef::Value(old)) = get_value(self.doc.as_table(), &segs) {
            v = match (old, &v) {
                (Value::Float(_), Value::Integer(i)) => Value::from(*i.value() as f64),
                (Value::Integer(_), Value::Float(f))
                    if f.value().fract() == 0.0 && f.value().abs() < 9.0e15 =>
                {
                    Value::from(*f.value() as i64)
                }
                _ => v,
            };
        }
        set_value(self.doc.as_table_mut(), &segs, v).map_err(bad)?;
        self.overrides.push(Override {
            key: key.to_string(),
            value: value.to_string(),
        });
        Ok(())
    }

    /// Set a dotted key to a number (written as a float, or as an integer when the key
    /// holds an integer and the value is integral).
    pub fn set_f64(&mut self, key: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(
                InputError::new("--set", format!("{value} is not a finite number"))
                    .field(key.to_string())
                    .into(),
            );
        }
        // `{:?}` prints the shortest text that reads back to the same f64, with a ".0".
        self.set(key, &format!("{value:?}"))
    }

    /// The 1-based line of a dotted key in the scene file (section-aware: `particles.mass_kg`
    /// is looked up inside `[particles]`); a key the file lacks gives the line of the
    /// deepest table on its path that exists (where it belongs), or `None`.
    pub fn line_of(&self, key: &str) -> Option<usize> {
        let segs = segments(key).ok()?;
        let text = self.text();
        let im = ImDocument::parse(text.clone()).ok()?;
        let span = span_of(im.as_table(), &segs)?;
        Some(line_at(&text, span.start))
    }

    /// The override that set `key` (or a table above it), if any.
    pub fn override_of(&self, key: &str) -> Option<&Override> {
        self.overrides.iter().rev().find(|o| {
            key == o.key
                || key.starts_with(&format!("{}.", o.key))
                || key.starts_with(&format!("{}[", o.key))
        })
    }

    /// Put a model's error in the scene's terms: an [`InputError`] naming a key but no file
    /// gets the scene file and the key's line (or the `--set` that gave it); other errors
    /// pass unchanged.
    pub fn locate(&self, e: Error) -> Error {
        match e {
            Error::Input(mut ie) if ie.file.as_os_str().is_empty() => {
                if let Some(field) = ie.field.clone() {
                    if let Some(o) = self.override_of(&field) {
                        ie.file = PathBuf::from(format!(
                            "{} (--set {}={})",
                            self.path.display(),
                            o.key,
                            o.value
                        ));
                    } else {
                        ie.file = self.path.clone();
                        if ie.line.is_none() {
                            ie.line = self.line_of(&field);
                        }
                    }
                } else {
                    ie.file = self.path.clone();
                }
                Error::Input(ie)
            }
            other => other,
        }
    }

    /// Deserialise the scene into a typed spec. Errors name the file, the line and the
    /// dotted key (unknown keys, wrong types, missing keys).
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        let text = self.text();
        let de = toml::Deserializer::new(&text);
        match serde_path_to_error::deserialize::<_, T>(de) {
            Ok(v) => Ok(v),
            Err(e) => {
                let path = e.path().to_string();
                let inner = e.into_inner();
                let msg = inner.message().to_string();
                let quoted = excerpt(&msg);
                // Unknown keys: the path stops at the containing table; add the key.
                let mut field = if path == "." { String::new() } else { path };
                if let Some(k) = unknown_field_name(&msg)
                    .filter(|k| field != *k && !field.ends_with(&format!(".{k}")))
                {
                    field = if field.is_empty() {
                        k
                    } else {
                        format!("{field}.{k}")
                    };
                }
                let mut ie = InputError::new(PathBuf::new(), quoted);
                if !field.is_empty() {
                    ie = ie.field(field.clone());
                }
                if let Some(s) = inner.span() {
                    ie = ie.at_line(line_at(&text, s.start));
                }
                Err(self.locate(Error::Input(ie)))
            }
        }
    }
}

/// The unknown key named in a serde "unknown field `x`, expected …" message.
fn unknown_field_name(msg: &str) -> Option<String> {
    let rest = msg.strip_prefix("unknown field `")?;
    Some(rest[..rest.find('`')?].to_string())
}

/// A value found by a dotted path: inside a table item or an inline value.
enum ValueRef<'a> {
    Value(&'a Value),
    Other,
}

fn get_value<'a>(root: &'a toml_edit::Table, segs: &[Seg]) -> Option<ValueRef<'a>> {
    let (first, rest) = segs.split_first()?;
    let Seg::Key(k) = first else { return None };
    let item = root.get(k)?;
    get_in_item(item, rest)
}

fn get_in_item<'a>(item: &'a Item, segs: &[Seg]) -> Option<ValueRef<'a>> {
    let Some((s, rest)) = segs.split_first() else {
        return Some(match item {
            Item::Value(v) => ValueRef::Value(v),
            _ => ValueRef::Other,
        });
    };
    match (s, item) {
        (Seg::Key(k), Item::Table(t)) => get_in_item(t.get(k)?, rest),
        (Seg::Index(i), Item::ArrayOfTables(a)) => {
            let t = a.get(*i)?;
            match rest.split_first() {
                None => Some(ValueRef::Other),
                Some((Seg::Key(k), r2)) => get_in_item(t.get(k)?, r2),
                _ => None,
            }
        }
        (_, Item::Value(v)) => get_in_value(v, segs).map(ValueRef::Value),
        _ => None,
    }
}

fn get_in_value<'a>(v: &'a Value, segs: &[Seg]) -> Option<&'a Value> {
    let mut cur = v;
    for s in segs {
        cur = match (s, cur) {
            (Seg::Key(k), Value::InlineTable(t)) => t.get(k)?,
            (Seg::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn set_value(
    root: &mut toml_edit::Table,
    segs: &[Seg],
    v: Value,
) -> std::result::Result<(), String> {
    let (first, rest) = segs.split_first().ok_or("empty key path")?;
    let Seg::Key(k) = first else {
        return Err("a key path starts with a name".into());
    };
    if rest.is_empty() {
        match root.get_mut(k) {
            Some(Item::Value(old)) => {
                let decor = old.decor().clone();
                *old = v;
                *old.decor_mut() = decor;
            }
            Some(Item::None) | None => {
                root.insert(k, Item::Value(v));
            }
            Some(_) => return Err(format!("'{k}' is a table, not a value")),
        }
        return Ok(());
    }
    if root.get(k).is_none() {
        let mut t = toml_edit::Table::new();
        t.set_implicit(true);
        root.insert(k, Item::Table(t));
    }
    set_in_item(root.get_mut(k).ok_or("missing table")?, rest, v)
}

fn set_in_item(item: &mut Item, segs: &[Seg], v: Value) -> std::result::Result<(), String> {
    match item {
        Item::Table(t) => set_value(t, segs, v),
        Item::ArrayOfTables(a) => {
            let (Seg::Index(i), rest) = segs.split_first().ok_or("empty key path")? else {
                return Err("an array of tables needs an index".into());
            };
            let n = a.len();
            let t = a.get_mut(*i).ok_or(format!(
                "index {i} is out of range (the array has {n} tables)"
            ))?;
            set_value(t, rest, v)
        }
        Item::Value(val) => set_in_value(val, segs, v),
        Item::None => Err("missing value".into()),
    }
}

fn set_in_value(cur: &mut Value, segs: &[Seg], v: Value) -> std::result::Result<(), String> {
    let Some((s, rest)) = segs.split_first() else {
        let decor = cur.decor().clone();
        *cur = v;
        *cur.decor_mut() = decor;
        return Ok(());
    };
    match (s, cur) {
        (Seg::Key(k), Value::InlineTable(t)) => {
            if rest.is_empty() && t.get(k).is_none() {
                t.insert(k, v);
                return Ok(());
            }
            set_in_value(t.get_mut(k).ok_or(format!("no key '{k}'"))?, rest, v)
        }
        (Seg::Index(i), Value::Array(a)) => {
            let n = a.len();
            let e = a.get_mut(*i).ok_or(format!(
                "index {i} is out of range (the array has {n} values)"
            ))?;
            set_in_value(e, rest, v)
        }
        _ => Err("the key path does not match the scene's structure".into()),
    }
}

fn span_of(root: &toml_edit::Table, segs: &[Seg]) -> Option<std::ops::Range<usize>> {
    let (first, rest) = segs.split_first()?;
    let Seg::Key(k) = first else { return None };
    let (key, item) = root.get_key_value(k)?;
    if rest.is_empty() {
        return key.span().or_else(|| item.span());
    }
    span_in_item(item, rest).or_else(|| key.span())
}

fn span_in_item(item: &Item, segs: &[Seg]) -> Option<std::ops::Range<usize>> {
    match item {
        Item::Table(t) => span_of(t, segs),
        Item::ArrayOfTables(a) => {
            let (Seg::Index(i), rest) = segs.split_first()? else {
                return None;
            };
            let t = a.get(*i)?;
            if rest.is_empty() {
                t.span()
            } else {
                span_of(t, rest).or_else(|| t.span())
            }
        }
        Item::Value(v) => span_in_value(v, segs).or_else(|| v.span()),
        Item::None => None,
    }
}

fn span_in_value(v: &Value, segs: &[Seg]) -> Option<std::ops::Range<usize>> {
    let Some((s, rest)) = segs.split_first() else {
        return v.span();
    };
    match (s, v) {
        (Seg::Key(k), Value::InlineTable(t)) => {
            let (key, _) = t.get_key_value(k)?;
            let val = t.get(k)?;
            if rest.is_empty() {
                key.span().or_else(|| val.span())
            } else {
                span_in_value(val, rest)
            }
        }
        (Seg::Index(i), Value::Array(a)) => span_in_value(a.get(*i)?, rest),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    const TEXT: &str = "kind = \"container\"\n\
        [box]\n\
        mass_kg = 2.5\n\
        inner_size_m = [0.18, 0.12, 0.04]\n\
        \n\
        [particles]\n\
        count = 200\n\
        mass_kg = 0.00211\n\
        sensor = { noise_fraction = 0.005, adc_bits = 16 }\n\
        \n\
        [[shaking.points]]\n\
        frequency_hz = 50.0\n\
        [[shaking.points]]\n\
        frequency_hz = 90.0\n";

    fn doc() -> SceneDoc {
        SceneDoc::from_text(Path::new("rigs/x.toml"), TEXT).unwrap()
    }

    #[test]
    fn lines_are_section_aware() {
        let d = doc();
        // Both tables have a `mass_kg`; each key resolves to its own section's line.
        assert_eq!(d.line_of("box.mass_kg"), Some(3));
        assert_eq!(d.line_of("particles.mass_kg"), Some(8));
        assert_eq!(d.line_of("particles.sensor.adc_bits"), Some(9));
        assert_eq!(d.line_of("shaking.points[1].frequency_hz"), Some(14));
        assert_eq!(d.line_of("shaking.points.0.frequency_hz"), Some(12));
        // A key the file lacks points at its section (where it would go); no section, no line.
        assert_eq!(d.line_of("particles.missing"), Some(6));
        assert_eq!(d.line_of("rig.sample_rate_hz"), None);
    }

    #[test]
    fn get_and_set_keep_types_and_comments() {
        let mut d = doc();
        assert_eq!(d.get_f64("particles.count"), Some(200.0));
        assert_eq!(
            d.get("box.inner_size_m").as_deref(),
            Some("[0.18, 0.12, 0.04]")
        );
        d.set_f64("particles.count", 260.0).unwrap();
        d.set("box.mass_kg", "3").unwrap();
        d.set("shaking.points[1].frequency_hz", "130").unwrap();
        d.set("particles.sensor.adc_bits", "12").unwrap();
        d.set("shaking.direction", "horizontal").unwrap();
        let t = d.text();
        assert!(t.contains("count = 260\n"), "{t}");
        assert!(t.contains("mass_kg = 3.0\n"), "{t}");
        assert!(t.contains("frequency_hz = 130.0\n"), "{t}");
        assert!(t.contains("adc_bits = 12 }"), "{t}");
        assert_eq!(
            d.get("shaking.direction").as_deref(),
            Some("\"horizontal\"")
        );
        assert_ne!(d.fingerprint(), doc().fingerprint());
        assert!(d.set("shaking.points[5].frequency_hz", "1").is_err());
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Particles {
        count: usize,
        mass_kg: f64,
        #[serde(default)]
        sensor: Option<toml::Table>,
    }
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Scene {
        kind: String,
        #[serde(rename = "box")]
        box_: toml::Table,
        particles: Particles,
        shaking: toml::Table,
    }

    #[test]
    fn errors_name_file_line_and_dotted_key() {
        let bad = TEXT.replace("count = 200", "count = 200\ncolor = 3");
        let d = SceneDoc::from_text(Path::new("rigs/x.toml"), &bad).unwrap();
        let Error::Input(e) = d.deserialize::<Scene>().unwrap_err() else {
            panic!()
        };
        assert_eq!(e.file, PathBuf::from("rigs/x.toml"));
        assert_eq!(e.field.as_deref(), Some("particles.color"));
        assert_eq!(e.line, Some(8));
        let bad = TEXT.replace("count = 200", "count = \"many\"");
        let d = SceneDoc::from_text(Path::new("rigs/x.toml"), &bad).unwrap();
        let Error::Input(e) = d.deserialize::<Scene>().unwrap_err() else {
            panic!()
        };
        assert_eq!(e.field.as_deref(), Some("particles.count"));
        assert_eq!(e.line, Some(7));
        // A model's error naming a key gets the file and the section-aware line.
        let located = doc().locate(InputError::key("particles.mass_kg", "must be positive").into());
        assert_eq!(
            located.to_string(),
            "rigs/x.toml, line 8, field 'particles.mass_kg': must be positive"
        );
        // … or the override that set it.
        let mut d = doc();
        d.set("particles.mass_kg", "-1").unwrap();
        let located = d.locate(InputError::key("particles.mass_kg", "must be positive").into());
        assert!(
            located.to_string().contains("--set particles.mass_kg=-1"),
            "{located}"
        );
    }
}
