//! Streaming CSV trace reader: a hand-rolled byte parser that reads the file in fixed-size
//! blocks and keeps only the requested columns, so memory is proportional to the channels
//! kept (plus one block), not to the file.
//!
//! Numbers take a fast path (up to 19 significant digits, decimal exponent within ±22 of an
//! exactly representable mantissa: Clinger's exact case) and otherwise fall back to the
//! standard library's correctly rounded parser, so every accepted cell parses exactly as
//! `str::parse::<f64>` would.

use super::trace::{ReadOptions, Trace, TIME};
use crate::error::{Error, InputError, Result};
use std::io::Read;
use std::path::Path;

const BLOCK: usize = 1 << 20;

/// Powers of ten exactly representable in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parse one cell (already trimmed of surrounding spaces and quotes). `None` if it is not a
/// number at all; non-finite values are returned as parsed so the caller can name them.
#[inline]
pub(crate) fn parse_f64(b: &[u8]) -> Option<f64> {
    if let Some(v) = parse_fast(b) {
        return Some(v);
    }
    std::str::from_utf8(b).ok()?.parse::<f64>().ok()
}

#[inline(always)]
fn parse_fast(b: &[u8]) -> Option<f64> {
    let n = b.len();
    let mut i = 0usize;
    let neg = match b.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mant: u64 = 0;
    let mut nd = 0u32; // significant digits accumulated (leading zeros excluded)
    let mut any = false;
    let mut exp: i32 = 0;
    while i < n {
        let d = b[i].wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        any = true;
        if mant != 0 || d != 0 {
            nd += 1;
        }
        mant = mant.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    if i < n && b[i] == b'.' {
        i += 1;
        while i < n {
            let d = b[i].wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            any = true;
            if mant != 0 || d != 0 {
                nd += 1;
            }
            mant = mant.wrapping_mul(10).wrapping_add(d as u64);
            exp -= 1;
            i += 1;
        }
    }
    if !any || nd > 19 {
        return None;
    }
    if i < n && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        let eneg = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let mut e: i32 = 0;
        let start = i;
        while i < n {
            let d = b[i].wrapping_sub(b'0');
            if d > 9 {
                return None;
            }
            e = e.saturating_mul(10).saturating_add(d as i32);
            i += 1;
        }
        if i == start {
            return None;
        }
        exp += if eneg { -e } else { e };
    }
    if i != n || mant > (1u64 << 53) {
        return None;
    }
    let m = mant as f64;
    let v = if exp == 0 {
        m
    } else if (1..=22).contains(&exp) {
        m * POW10[exp as usize]
    } else if (-22..0).contains(&exp) {
        m / POW10[(-exp) as usize]
    } else {
        return None;
    };
    Some(if neg { -v } else { v })
}

fn trim(mut b: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = b {
        if first.is_ascii_whitespace() {
            b = rest;
        } else {
            break;
        }
    }
    while let [rest @ .., last] = b {
        if last.is_ascii_whitespace() {
            b = rest;
        } else {
            break;
        }
    }
    if b.len() >= 2 && b[0] == b'"' && b[b.len() - 1] == b'"' {
        b = &b[1..b.len() - 1];
    }
    b
}

/// Column plan built from the header: for each file column, where its values go.
struct Plan {
    /// For each file column: `Some(slot)` if kept.
    slot: Vec<Option<usize>>,
    /// Kept column names (after mapping), slot order.
    names: Vec<String>,
    /// Scale factor per slot.
    scale: Vec<f64>,
    /// Slot of the time column, if any.
    time_slot: Option<usize>,
    /// Raw (file) name per file column, for errors.
    file_names: Vec<String>,
}

fn detect_delimiter(header: &[u8]) -> u8 {
    for d in [b',', b';', b'\t'] {
        if header.contains(&d) {
            return d;
        }
    }
    b','
}

fn make_plan(header: &[u8], delim: u8, opts: &ReadOptions, file: &Path) -> Result<Plan> {
    let text = String::from_utf8_lossy(header);
    let file_names: Vec<String> = text
        .split(delim as char)
        .map(|s| String::from_utf8_lossy(trim(s.as_bytes())).into_owned())
        .collect();
    if file_names.iter().all(|s| s.is_empty()) {
        return Err(InputError::new(file, "empty header row (no column names)")
            .at_line(1)
            .into());
    }
    for (old, _) in &opts.map {
        if !file_names.iter().any(|n| n == old) {
            return Err(InputError::new(
                file,
                format!(
                    "column mapping names '{old}', which is not in the header (the header has: {})",
                    file_names.join(", ")
                ),
            )
            .at_line(1)
            .field(old.clone())
            .into());
        }
    }
    let mapped: Vec<String> = file_names
        .iter()
        .map(|n| {
            opts.map
                .iter()
                .find(|(o, _)| o == n)
                .map(|(_, new)| new.clone())
                .unwrap_or_else(|| n.clone())
        })
        .collect();
    for (i, a) in mapped.iter().enumerate() {
        if a.is_empty() {
            return Err(
                InputError::new(file, format!("column {} has no name", i + 1))
                    .at_line(1)
                    .into(),
            );
        }
        if mapped[..i].contains(a) {
            return Err(InputError::new(file, "duplicate column name")
                .at_line(1)
                .field(a.clone())
                .into());
        }
    }
    let has_time = mapped.iter().any(|n| n == TIME);
    if !has_time && opts.sample_rate_hz.is_none() {
        return Err(InputError::new(
            file,
            format!(
                "missing time column (the header has: {}); map one with time_s=<name> or give a sample rate",
                mapped.join(", ")
            ),
        )
        .at_line(1)
        .field(TIME)
        .into());
    }
    if let Some(keep) = &opts.keep {
        for k in keep {
            if !mapped.contains(k) {
                return Err(InputError::new(
                    file,
                    format!("missing column (the header has: {})", mapped.join(", ")),
                )
                .at_line(1)
                .field(k.clone())
                .into());
            }
        }
    }
    let mut slot = Vec::with_capacity(mapped.len());
    let mut names = Vec::new();
    let mut time_slot = None;
    for n in &mapped {
        let kept = n == TIME || opts.keep.as_ref().is_none_or(|k| k.contains(n));
        if kept {
            if n == TIME {
                time_slot = Some(names.len());
            }
            slot.push(Some(names.len()));
            names.push(n.clone());
        } else {
            slot.push(None);
        }
    }
    for (name, _) in &opts.scale {
        if !names.contains(name) {
            return Err(
                InputError::new(file, "scale factor given for a column that is not read")
                    .field(name.clone())
                    .into(),
            );
        }
    }
    let scale = names
        .iter()
        .map(|n| {
            opts.scale
                .iter()
                .find(|(c, _)| c == n)
                .map(|(_, f)| *f)
                .unwrap_or(1.0)
        })
        .collect();
    Ok(Plan {
        slot,
        names,
        scale,
        time_slot,
        file_names,
    })
}

/// Incremental time-column checker: strictly increasing, each step within the tolerance of
/// the first step.
struct TimeCheck {
    prev: f64,
    step: f64,
    tol: f64,
    n: usize,
}

impl TimeCheck {
    fn push(&mut self, t: f64, file: &Path, line: usize) -> Result<()> {
        if self.n > 0 {
            let d = t - self.prev;
            if d <= 0.0 {
                return Err(InputError::new(
                    file,
                    format!("time is not increasing ({:e} s after {:e} s)", t, self.prev),
                )
                .at_line(line)
                .field(TIME)
                .into());
            }
            if self.n == 1 {
                self.step = d;
            } else if (d - self.step).abs() > self.tol * self.step {
                return Err(InputError::new(
                    file,
                    format!(
                        "uneven time step: {:e} s here, {:e} s at the start (tolerance {} %); \
                         traces must be uniformly sampled (times printed with few digits: \
                         raise the time-step tolerance)",
                        d,
                        self.step,
                        self.tol * 100.0
                    ),
                )
                .at_line(line)
                .field(TIME)
                .into());
            }
        }
        self.prev = t;
        self.n += 1;
        Ok(())
    }
}

/// Read a CSV trace from any reader; `file` names it in errors.
pub(crate) fn read_csv_from<R: Read>(mut r: R, file: &Path, opts: &ReadOptions) -> Result<Trace> {
    let io_err = |source| Error::Io {
        path: file.to_path_buf(),
        source,
    };
    let mut buf: Vec<u8> = Vec::with_capacity(BLOCK + 4096);
    let mut line_no = 0usize; // number of the line being parsed (1-based)
    let mut eof = false;
    // Fill until a full header line is present.
    let mut plan: Option<Plan> = None;
    let mut delim = opts.delimiter.unwrap_or(b',');
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut ncols = 0usize;
    let mut tc = TimeCheck {
        prev: 0.0,
        step: 0.0,
        tol: opts.time_step_tolerance,
        n: 0,
    };
    let mut row_vals: Vec<f64> = Vec::new();
    let mut start = 0usize; // parse position in buf
    loop {
        // Refill: move the unparsed tail to the front and read another block.
        if !eof {
            buf.drain(..start);
            start = 0;
            let old = buf.len();
            buf.resize(old + BLOCK, 0);
            let mut got = 0;
            while got < BLOCK {
                let k = r.read(&mut buf[old + got..]).map_err(io_err)?;
                if k == 0 {
                    eof = true;
                    break;
                }
                got += k;
            }
            buf.truncate(old + got);
        }
        // Parse every complete line in buf[start..] (the last line too at EOF).
        let data = &buf[..];
        let mut p = start;
        loop {
            let nl = match memchr::memchr(b'\n', &data[p..]) {
                Some(k) => p + k,
                None if eof && p < data.len() => data.len(),
                None => break,
            };
            line_no += 1;
            let mut line = &data[p..nl];
            if let [rest @ .., b'\r'] = line {
                line = rest;
            }
            p = (nl + 1).min(data.len());
            if line.iter().all(|c| c.is_ascii_whitespace()) {
                if nl == data.len() {
                    break;
                }
                continue;
            }
            match &plan {
                None => {
                    let mut l = line;
                    if line_no == 1 && l.starts_with(&[0xEF, 0xBB, 0xBF]) {
                        l = &l[3..];
                    }
                    if opts.delimiter.is_none() {
                        delim = detect_delimiter(l);
                    }
                    let pl = make_plan(l, delim, opts, file)?;
                    ncols = pl.slot.len();
                    cols = vec![Vec::new(); pl.names.len()];
                    row_vals = vec![0.0; pl.names.len()];
                    plan = Some(pl);
                }
                Some(pl) => {
                    parse_row(line, delim, pl, ncols, &mut row_vals, file, line_no)?;
                    if let Some(ts) = pl.time_slot {
                        tc.push(row_vals[ts], file, line_no)?;
                    }
                    for (c, v) in cols.iter_mut().zip(&row_vals) {
                        c.push(*v);
                    }
                }
            }
            if nl == data.len() {
                break;
            }
        }
        start = p;
        if eof {
            break;
        }
    }
    let Some(plan) = plan else {
        return Err(InputError::new(file, "empty file (no header row)").into());
    };
    let n = cols.first().map_or(0, |c| c.len());
    if n == 0 {
        return Err(InputError::new(file, "no data rows after the header")
            .at_line(line_no.max(1) + 1)
            .into());
    }
    for (c, &s) in cols.iter_mut().zip(&plan.scale) {
        if s != 1.0 {
            c.iter_mut().for_each(|v| *v *= s);
        }
    }
    let mut names = plan.names.into_iter();
    let mut trace = match plan.time_slot {
        Some(ts) => {
            let time = std::mem::take(&mut cols[ts]);
            Trace::new(time)
        }
        None => {
            let fs = opts.sample_rate_hz.unwrap_or(1.0);
            Trace::uniform(n, fs)
        }
    };
    for (i, data) in cols.into_iter().enumerate() {
        let name = names.next().unwrap_or_default();
        if Some(i) == plan.time_slot {
            continue;
        }
        trace.set_channel(name, data)?;
    }
    Ok(trace)
}

#[inline]
fn parse_row(
    line: &[u8],
    delim: u8,
    pl: &Plan,
    ncols: usize,
    out: &mut [f64],
    file: &Path,
    line_no: usize,
) -> Result<()> {
    let mut col = 0usize;
    let mut p = 0usize;
    let n = line.len();
    loop {
        let end = match memchr::memchr(delim, &line[p..]) {
            Some(k) => p + k,
            None => n,
        };
        if col >= ncols {
            return Err(InputError::new(
                file,
                format!("row has more than the header's {ncols} columns"),
            )
            .at_line(line_no)
            .into());
        }
        if let Some(s) = pl.slot[col] {
            let cell = &line[p..end];
            let v = match parse_fast(cell) {
                Some(v) => v,
                None => {
                    let t = trim(cell);
                    match parse_f64(t) {
                        Some(v) => v,
                        None => {
                            return Err(InputError::new(
                                file,
                                if t.is_empty() {
                                    "empty cell".to_string()
                                } else {
                                    format!("'{}' is not a number", String::from_utf8_lossy(t))
                                },
                            )
                            .at_line(line_no)
                            .field(pl.names[s].clone())
                            .into())
                        }
                    }
                }
            };
            if !v.is_finite() {
                return Err(InputError::new(
                    file,
                    format!(
                        "non-finite value '{}' (NaN/Inf cells are not accepted)",
                        String::from_utf8_lossy(trim(cell))
                    ),
                )
                .at_line(line_no)
                .field(pl.names[s].clone())
                .into());
            }
            out[s] = v;
        }
        col += 1;
        if end >= n {
            break;
        }
        p = end + 1;
    }
    if col < ncols {
        return Err(InputError::new(
            file,
            format!("row has {col} columns but the header has {ncols}"),
        )
        .at_line(line_no)
        .field(pl.file_names[col].clone())
        .into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_path_agrees_with_std() {
        // Oracle: the standard library's correctly rounded parser.
        for s in [
            "0",
            "1",
            "-1",
            "0.5",
            "1.25e-3",
            "-2.5E+4",
            "123456789012345678",
            "3.14159",
            "1e22",
            "1e-22",
            "0.000200",
            "+7.5",
            ".5",
            "5.",
            "1e23",
            "12345678901234567890",
            "9007199254740993",
            "1.2345678901234567e-3",
        ] {
            let want: f64 = s.parse().unwrap();
            assert_eq!(parse_f64(s.as_bytes()), Some(want), "{s}");
        }
        for s in ["", "-", "e5", "1e", "1.2.3", "abc", "1,2"] {
            assert_eq!(parse_f64(s.as_bytes()), s.parse::<f64>().ok(), "{s}");
        }
        assert!(parse_f64(b"NaN").unwrap().is_nan());
        assert!(parse_f64(b"inf").unwrap().is_infinite());
    }
}
