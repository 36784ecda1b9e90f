//! Sensor models: sampling a simulated signal at a rig-like rate, additive Gaussian noise and
//! an ADC quantiser. Seeded (ChaCha) so a trace is reproducible.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// A sensor's imperfections, as a scene sets them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Gaussian noise standard deviation as a fraction of the channel's RMS value
    /// (0.01 = 1 %). Default 0.
    #[serde(default)]
    pub noise_fraction: f64,
    /// ADC resolution in bits (e.g. 16); `None` = no quantisation.
    #[serde(default)]
    pub adc_bits: Option<u32>,
    /// ADC full scale (±) in the channel's unit; `None` = 1.25 × the signal's peak.
    #[serde(default)]
    pub full_scale: Option<f64>,
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            noise_fraction: 0.0,
            adc_bits: None,
            full_scale: None,
        }
    }
}

impl SensorSpec {
    /// An ideal sensor (no noise, no quantisation).
    pub fn ideal() -> Self {
        Self::default()
    }

    /// Apply noise then quantisation in place.
    pub fn apply<R: Rng>(&self, data: &mut [f64], rng: &mut R) {
        if data.is_empty() {
            return;
        }
        if self.noise_fraction > 0.0 {
            let rms = (data.iter().map(|v| v * v).sum::<f64>() / data.len() as f64).sqrt();
            if let Ok(n) = Normal::new(0.0, self.noise_fraction * rms) {
                for v in data.iter_mut() {
                    *v += n.sample(rng);
                }
            }
        }
        if let Some(bits) = self.adc_bits {
            let peak = data.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let fs = self.full_scale.unwrap_or(1.25 * peak);
            if fs > 0.0 && bits > 0 && bits < 63 {
                let lsb = 2.0 * fs / (1u64 << bits) as f64;
                for v in data.iter_mut() {
                    *v = (v.clamp(-fs, fs) / lsb).round() * lsb;
                }
            }
        }
    }
}

/// Linear interpolation of (t, x) samples (t increasing) at the times `at`; values outside
/// the range are held at the end values.
pub fn sample_at(t: &[f64], x: &[f64], at: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(at.len());
    let mut k = 0usize;
    for &ta in at {
        while k + 2 < t.len() && t[k + 1] < ta {
            k += 1;
        }
        if t.is_empty() {
            out.push(f64::NAN);
            continue;
        }
        if t.len() == 1 || ta <= t[0] {
            out.push(x[0]);
        } else if ta >= t[t.len() - 1] {
            out.push(x[x.len() - 1]);
        } else {
            let (t0, t1) = (t[k], t[k + 1]);
            let w = (ta - t0) / (t1 - t0);
            out.push(x[k] + w * (x[k + 1] - x[k]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn quantiser_step_and_noise_level() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let clean: Vec<f64> = (0..20000).map(|i| (i as f64 * 0.01).sin()).collect();
        let mut d = clean.clone();
        SensorSpec {
            noise_fraction: 0.01,
            adc_bits: None,
            full_scale: None,
        }
        .apply(&mut d, &mut rng);
        let rms_noise = (d
            .iter()
            .zip(&clean)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / d.len() as f64)
            .sqrt();
        // RMS of a unit sine is 1/sqrt(2): 1 % of it.
        assert!(
            (rms_noise / (0.01 / 2f64.sqrt()) - 1.0).abs() < 0.03,
            "{rms_noise}"
        );
        let mut q = clean.clone();
        SensorSpec {
            noise_fraction: 0.0,
            adc_bits: Some(8),
            full_scale: Some(1.0),
        }
        .apply(&mut q, &mut rng);
        let lsb = 2.0 / 256.0;
        assert!(q
            .iter()
            .all(|v| ((v / lsb) - (v / lsb).round()).abs() < 1e-9));
        assert!(q
            .iter()
            .zip(&clean)
            .all(|(a, b)| (a - b).abs() <= lsb / 2.0 + 1e-12));
    }

    #[test]
    fn interpolation_is_exact_for_lines() {
        let t: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let x: Vec<f64> = t.iter().map(|v| 3.0 * v - 1.0).collect();
        let at = [0.05, 0.33, 0.999];
        let y = sample_at(&t, &x, &at);
        for (a, v) in at.iter().zip(y) {
            assert!((v - (3.0 * a - 1.0)).abs() < 1e-12);
        }
    }
}
