//! Traces: a uniformly sampled time column plus named channels whose names carry their unit
//! (`time_s`, `force_n`, `accel_m_s2`, `disp_m`, …). CSV (header row) reading and writing.
//!
//! Column-name convention: lower case, unit last, SI (`force_n`, `vel_m_s`, `accel_m_s2`,
//! `disp_m`, `energy_j`, `power_w`).

use crate::error::{Error, InputError, Result};
use std::io::Write;
use std::path::Path;

/// Name of the time column in every trace file.
pub const TIME: &str = "time_s";

/// One named channel of samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Column name with unit, e.g. `force_n`.
    pub name: String,
    /// Samples, one per time step.
    pub data: Vec<f64>,
}

/// A time series with several channels sharing one time column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Sample times in seconds, strictly increasing and uniform.
    pub time: Vec<f64>,
    /// The channels, in file order.
    pub channels: Vec<Channel>,
}

impl Trace {
    /// A trace on a given time column, with no channels yet.
    pub fn new(time: Vec<f64>) -> Self {
        Self {
            time,
            channels: Vec::new(),
        }
    }

    /// A trace of `n` samples at `sample_rate_hz` starting at t = 0.
    pub fn uniform(n: usize, sample_rate_hz: f64) -> Self {
        Self::new((0..n).map(|i| i as f64 / sample_rate_hz).collect())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Sample interval (from the first and last time, so rounding does not matter).
    pub fn dt(&self) -> f64 {
        let n = self.time.len();
        if n < 2 {
            return f64::NAN;
        }
        (self.time[n - 1] - self.time[0]) / (n - 1) as f64
    }

    /// Sample rate in Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        1.0 / self.dt()
    }

    /// Add (or replace) a channel. Errors if its length differs from the time column.
    pub fn set_channel(&mut self, name: impl Into<String>, data: Vec<f64>) -> Result<()> {
        let name = name.into();
        if data.len() != self.time.len() {
            return Err(Error::Invalid(format!(
                "channel '{name}' has {} samples but the time column has {}",
                data.len(),
                self.time.len()
            )));
        }
        if let Some(c) = self.channels.iter_mut().find(|c| c.name == name) {
            c.data = data;
        } else {
            self.channels.push(Channel { name, data });
        }
        Ok(())
    }

    /// A channel by name.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.data.as_slice())
    }

    /// A channel by name, or an input error naming the file and the missing column.
    pub fn require(&self, name: &str, file: &Path) -> Result<&[f64]> {
        self.channel(name).ok_or_else(|| {
            let have: Vec<&str> = self.channels.iter().map(|c| c.name.as_str()).collect();
            InputError::new(
                file,
                format!(
                    "missing column (the trace has: {TIME}, {})",
                    have.join(", ")
                ),
            )
            .field(name)
            .into()
        })
    }

    /// Write as CSV with a header row (`time_s` first), full precision, atomically.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic_with(path, |w| self.write_csv_to(w))
    }

    /// Write CSV to any writer.
    pub fn write_csv_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write!(w, "{TIME}")?;
        for c in &self.channels {
            write!(w, ",{}", c.name)?;
        }
        writeln!(w)?;
        let mut buf = ryu_like::Buffer::default();
        for i in 0..self.time.len() {
            w.write_all(buf.format(self.time[i]).as_bytes())?;
            for c in &self.channels {
                w.write_all(b",")?;
                w.write_all(buf.format(c.data[i]).as_bytes())?;
            }
            w.write_all(b"\n")?;
        }
        Ok(())
    }
}

/// Shortest round-trip formatting of f64 (Rust's `{}` Display is shortest-round-trip).
mod ryu_like {
    use std::fmt::Write;
    #[derive(Default)]
    pub struct Buffer(String);
    impl Buffer {
        pub fn format(&mut self, v: f64) -> &str {
            self.0.clear();
            let _ = write!(self.0, "{v:e}");
            &self.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_write_is_full_precision() {
        let mut t = Trace::uniform(3, 10.0);
        t.set_channel("force_n", vec![0.1, 1.0 / 3.0, -2.5e-9])
            .unwrap();
        let mut out = Vec::new();
        t.write_csv_to(&mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        let line2: Vec<f64> = s
            .lines()
            .nth(2)
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(line2[1], 1.0 / 3.0);
        assert!(t.set_channel("x_m", vec![1.0]).is_err());
    }
}
