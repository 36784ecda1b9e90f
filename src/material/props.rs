//! Viscoelastic materials seen one frequency at a time, for models that need E'(f) and η(f)
//! rather than a fitted series (the chapter-4 equivalent solid, contact properties at a drive
//! frequency): constant properties (the thesis's "without frequency dependence" curve of
//! Figure 4.8), a table interpolated in log-frequency (e.g. a master curve read at one
//! temperature), any closure, and a [`crate::material::model::MaterialModel`]
//! along one isotherm. Each implements the one [`Viscoelastic`] trait; the `*_at_hz` methods
//! return the stored or interpolated values directly (no round trip through E'').

use crate::error::{Error, InputError, Result};
use crate::material::model::MaterialModel;
use crate::material::models::Viscoelastic;
use crate::material::prony::PronySeries;
use std::f64::consts::PI;
use std::path::Path;

/// A material as a model needs it: its response at the scene's temperature and what it
/// is (built from a scene's `[material]` by the scene layer).
pub struct Material {
    /// E*(ω) at the scene's temperature.
    pub response: Box<dyn Viscoelastic + Send + Sync>,
    /// One line saying what it is.
    pub description: String,
    /// Quality of the fit when the scene fitted one (`model = "dmta"`).
    pub fit_note: Option<String>,
    /// The temperature-dependent model behind it and the temperature (°C), if any.
    pub temperature_model: Option<(MaterialModel, f64)>,
}

impl std::fmt::Debug for Material {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Material")
            .field("description", &self.description)
            .field("fit_note", &self.fit_note)
            .finish_non_exhaustive()
    }
}

impl Material {
    /// The Prony series valid at the scene's temperature (a time-domain contact model needs
    /// it): the model's series shifted by eq 3-16..3-18. Errors for materials without one
    /// (constant, table), naming `section.model`.
    pub fn prony_series(&self, section: &str) -> Result<PronySeries> {
        match &self.temperature_model {
            Some((m, t_c)) => m.prony_at(crate::material::tts::celsius_to_kelvin(*t_c)),
            None => Err(crate::error::InputError::key(
                format!("{section}.model"),
                "this experiment needs a Prony series: use model = \"prony\", \"material_file\" or \"dmta\"",
            )
            .into()),
        }
    }
}

/// Frequency-independent properties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantMaterial {
    /// Storage modulus, Pa.
    pub storage_modulus_pa: f64,
    /// Loss factor.
    pub loss_factor: f64,
}

impl ConstantMaterial {
    /// Freeze another material's properties at one frequency.
    pub fn frozen_at(m: &dyn Viscoelastic, frequency_hz: f64) -> Self {
        Self {
            storage_modulus_pa: m.storage_modulus_at_hz(frequency_hz),
            loss_factor: m.loss_factor_at_hz(frequency_hz),
        }
    }
}

impl Viscoelastic for ConstantMaterial {
    fn storage_loss(&self, _omega: f64) -> (f64, f64) {
        (
            self.storage_modulus_pa,
            self.loss_factor * self.storage_modulus_pa,
        )
    }
    fn loss_factor(&self, _omega: f64) -> f64 {
        self.loss_factor
    }
    fn storage_modulus_at_hz(&self, _: f64) -> f64 {
        self.storage_modulus_pa
    }
    fn loss_factor_at_hz(&self, _: f64) -> f64 {
        self.loss_factor
    }
}

/// A closure `f ↦ (E'(f), η(f))` as a material.
pub struct FnMaterial<F>(pub F);

impl<F: Fn(f64) -> (f64, f64)> Viscoelastic for FnMaterial<F> {
    fn storage_loss(&self, omega: f64) -> (f64, f64) {
        let (e, eta) = (self.0)(omega / (2.0 * PI));
        (e, eta * e)
    }
    fn loss_factor(&self, omega: f64) -> f64 {
        (self.0)(omega / (2.0 * PI)).1
    }
    fn storage_modulus_at_hz(&self, f: f64) -> f64 {
        (self.0)(f).0
    }
    fn loss_factor_at_hz(&self, f: f64) -> f64 {
        (self.0)(f).1
    }
}

/// Tabulated properties, interpolated linearly in (log f, log E') and (log f, η); beyond the
/// table the end segments are extended (and [`TabulatedMaterial::covers`] says so).
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedMaterial {
    log_f: Vec<f64>,
    log_e: Vec<f64>,
    eta: Vec<f64>,
}

impl TabulatedMaterial {
    /// From rows (frequency_hz, storage_modulus_pa, loss_factor); at least two rows,
    /// strictly increasing positive frequencies, positive moduli, finite non-negative loss.
    pub fn new(rows: &[(f64, f64, f64)]) -> Result<Self> {
        if rows.len() < 2 {
            return Err(Error::Invalid(
                "a material table needs at least two frequencies".into(),
            ));
        }
        for (i, w) in rows.windows(2).enumerate() {
            if w[1].0 <= w[0].0 || w[1].0.is_nan() {
                return Err(Error::Invalid(format!(
                    "material table frequencies must increase strictly (row {})",
                    i + 2
                )));
            }
        }
        for (i, r) in rows.iter().enumerate() {
            let ok = r.0 > 0.0
                && r.0.is_finite()
                && r.1 > 0.0
                && r.1.is_finite()
                && r.2 >= 0.0
                && r.2.is_finite();
            if !ok {
                return Err(Error::Invalid(format!(
                    "material table row {}: need f > 0, E' > 0, η ≥ 0 (finite)",
                    i + 1
                )));
            }
        }
        Ok(Self {
            log_f: rows.iter().map(|r| r.0.ln()).collect(),
            log_e: rows.iter().map(|r| r.1.ln()).collect(),
            eta: rows.iter().map(|r| r.2).collect(),
        })
    }

    /// Read a CSV with columns `frequency_hz, storage_modulus_pa, loss_factor` (header
    /// row; other columns ignored). Errors name the file, line and column.
    pub fn from_csv(path: &Path) -> Result<Self> {
        let rows = crate::table::read_columns(
            path,
            &["frequency_hz", "storage_modulus_pa", "loss_factor"],
        )?;
        let v: Vec<_> = rows
            .iter()
            .map(|r| (r.values[0], r.values[1], r.values[2]))
            .collect();
        Self::new(&v).map_err(|e| InputError::new(path, e.to_string()).into())
    }

    /// True when f lies inside the tabulated range (no extrapolation).
    pub fn covers(&self, frequency_hz: f64) -> bool {
        let lf = frequency_hz.ln();
        lf >= self.log_f[0] && lf <= self.log_f[self.log_f.len() - 1]
    }

    /// The frequency range of the table, Hz.
    pub fn range_hz(&self) -> (f64, f64) {
        (self.log_f[0].exp(), self.log_f[self.log_f.len() - 1].exp())
    }

    fn interp(&self, ys: &[f64], frequency_hz: f64) -> f64 {
        let x = frequency_hz.ln();
        let n = self.log_f.len();
        // segment index: first i with log_f[i+1] >= x, clamped to the end segments
        let i = match self.log_f.partition_point(|&v| v < x) {
            0 | 1 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        };
        let t = (x - self.log_f[i]) / (self.log_f[i + 1] - self.log_f[i]);
        ys[i] + t * (ys[i + 1] - ys[i])
    }
}

impl Viscoelastic for TabulatedMaterial {
    fn storage_loss(&self, omega: f64) -> (f64, f64) {
        let f = omega / (2.0 * PI);
        let e = self.storage_modulus_at_hz(f);
        (e, self.loss_factor_at_hz(f) * e)
    }
    fn loss_factor(&self, omega: f64) -> f64 {
        self.loss_factor_at_hz(omega / (2.0 * PI))
    }
    fn storage_modulus_at_hz(&self, f: f64) -> f64 {
        self.interp(&self.log_e, f).exp()
    }
    fn loss_factor_at_hz(&self, f: f64) -> f64 {
        self.interp(&self.eta, f).max(0.0)
    }
}

/// A [`crate::material::model::MaterialModel`] (Prony series + WLF shift) at one temperature:
/// E'(f) and η(f) of the nomogram (section 3.3.2) along one isotherm.
#[derive(Debug, Clone)]
pub struct MaterialAtTemperature {
    model: crate::material::model::MaterialModel,
    t_k: f64,
}

impl MaterialAtTemperature {
    /// The model at `temperature_c` (°C, converted at once); errors if the shift law is not
    /// defined there.
    pub fn new(model: crate::material::model::MaterialModel, temperature_c: f64) -> Result<Self> {
        let t_k = crate::material::tts::celsius_to_kelvin(temperature_c);
        model.at_temperature(t_k)?;
        Ok(Self { model, t_k })
    }

    /// The underlying model.
    pub fn model(&self) -> &crate::material::model::MaterialModel {
        &self.model
    }

    /// Temperature, K.
    pub fn temperature_k(&self) -> f64 {
        self.t_k
    }

    /// True if the model flags frequency f as outside its fitted range.
    pub fn extrapolated(&self, f: f64) -> bool {
        self.model
            .query(self.t_k, f)
            .map(|p| p.extrapolated)
            .unwrap_or(true)
    }
}

impl Viscoelastic for MaterialAtTemperature {
    fn storage_loss(&self, omega: f64) -> (f64, f64) {
        self.model
            .query(self.t_k, omega / (2.0 * PI))
            .map(|p| (p.storage_modulus_pa, p.loss_modulus_pa))
            .unwrap_or((f64::NAN, f64::NAN))
    }
    fn loss_factor(&self, omega: f64) -> f64 {
        self.loss_factor_at_hz(omega / (2.0 * PI))
    }
    fn storage_modulus_at_hz(&self, f: f64) -> f64 {
        self.model
            .query(self.t_k, f)
            .map(|p| p.storage_modulus_pa)
            .unwrap_or(f64::NAN)
    }
    fn loss_factor_at_hz(&self, f: f64) -> f64 {
        self.model
            .query(self.t_k, f)
            .map(|p| p.loss_factor)
            .unwrap_or(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_log_log() {
        // A power law E = 1e6 (f/10)^0.2 is reproduced exactly by log-log interpolation.
        let rows: Vec<_> = [10.0, 100.0, 1000.0]
            .iter()
            .map(|&f: &f64| (f, 1e6 * (f / 10.0).powf(0.2), 0.1 + 0.01 * f.ln()))
            .collect();
        let t = TabulatedMaterial::new(&rows).unwrap();
        for f in [5.0, 10.0, 31.6, 100.0, 420.0, 2000.0] {
            let e = 1e6 * (f / 10.0f64).powf(0.2);
            assert!((t.storage_modulus_at_hz(f) / e - 1.0).abs() < 1e-12, "{f}");
            assert!((t.loss_factor_at_hz(f) - (0.1 + 0.01 * f.ln())).abs() < 1e-12);
        }
        assert!(t.covers(100.0) && !t.covers(2000.0));
        assert!(TabulatedMaterial::new(&rows[..1]).is_err());
        assert!(TabulatedMaterial::new(&[(10.0, 1.0, 0.1), (10.0, 2.0, 0.1)]).is_err());
    }
}
