//! The one small numeric CSV table reader for fixtures, reference tables and model inputs
//! (mode sets, material tables, the thesis's tables): a header row naming the columns,
//! numbers below, `#` comment lines and blank lines skipped; errors name file, line and
//! column. (Bench traces have their own streaming reader, `signal::csvread`.)

use crate::error::{InputError, Result};
use std::path::Path;

/// One parsed row: its 1-based line number in the file and the requested columns' values.
pub struct Row {
    /// 1-based line number in the file.
    pub line: usize,
    /// The requested columns' values, in the order asked.
    pub values: Vec<f64>,
}

/// True when the header row of CSV text names column `name`.
pub fn has_column(text: &str, name: &str) -> bool {
    text.lines()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|h| h.split(',').any(|c| c.trim() == name))
        .unwrap_or(false)
}

/// Read the named columns (all required) of a numeric CSV file.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Row>> {
    let text = crate::io::read_to_string(path)?;
    parse_columns(path, &text, names)
}

/// Parse the named columns of CSV text (see [`read_columns`]).
pub fn parse_columns(path: &Path, text: &str, names: &[&str]) -> Result<Vec<Row>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hl, header)) = lines.next() else {
        return Err(InputError::new(path, "empty file: expected a header row").into());
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut idx = Vec::with_capacity(names.len());
    for name in names {
        let i = cols.iter().position(|c| c == name).ok_or_else(|| {
            InputError::new(path, format!("missing column '{name}' in the header"))
                .at_line(hl + 1)
                .field(*name)
        })?;
        idx.push(i);
    }
    let mut rows = Vec::new();
    for (ln, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let mut values = Vec::with_capacity(names.len());
        for (k, &i) in idx.iter().enumerate() {
            let cell = cells.get(i).copied().unwrap_or("");
            let v = cell
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    InputError::new(path, format!("'{cell}' is not a finite number"))
                        .at_line(ln + 1)
                        .field(names[k])
                })?;
            values.push(v);
        }
        rows.push(Row {
            line: ln + 1,
            values,
        });
    }
    if rows.is_empty() {
        return Err(InputError::new(path, "no data rows below the header").into());
    }
    Ok(rows)
}
