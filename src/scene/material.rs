//! The material spec every scene kind shares (`[material]`, or whichever section a kind
//! names): one reader that builds any [`crate::material::models::Viscoelastic`] model for whichever kind asks.
//!
//! `model =`
//! - `"constant"`: `storage_modulus_pa`, `loss_factor` (Figure 4.8's "without frequency
//!   dependence" curve);
//! - `"table"`: `table = "file.csv"` with columns `frequency_hz, storage_modulus_pa,
//!   loss_factor`, interpolated in log-frequency;
//! - `"prony"`: a relative Prony table (`prony = "terms.csv"`, columns `g, tau_s` as Table 3.1
//!   and Appendix C) with its instantaneous modulus `e0_pa`, valid at
//!   `reference_temperature_c`, shifted to `temperature_c` by the thesis's WLF law (C1 = 8.99,
//!   C2 = 97.30 K, T0 = −30 °C, eq 3-17) and the vertical shift of eq 3-16;
//! - `"material_file"`: a model saved by `grainrig material fit --out` (`file = …`), at
//!   `temperature_c`;
//! - `"dmta"`: DMTA isotherms (`dmta = "isotherms.csv"`) turned into a master curve
//!   (`shift = "given_wlf" | "fitted_wlf" | "fitted"`) and a Prony fit (`terms`, default 20,
//!   as the thesis) by [`crate::material::analysis::fit_material`], at `temperature_c`.
//!
//! `source` is free text saying where the numbers come from (printed in reports). Paths are
//! relative to the scene file.

use super::doc::SceneDoc;
use crate::error::{Error, InputError, Result};
use crate::material::model::MaterialModel;
use crate::material::props::{
    ConstantMaterial, Material, MaterialAtTemperature, TabulatedMaterial,
};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `[material]` as written in a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// `"constant"`, `"table"`, `"prony"`, `"material_file"` or `"dmta"`.
    pub model: String,
    /// Constant storage modulus, Pa.
    #[serde(default)]
    pub storage_modulus_pa: Option<f64>,
    /// Constant loss factor.
    #[serde(default)]
    pub loss_factor: Option<f64>,
    /// Material table CSV (`model = "table"`).
    #[serde(default)]
    pub table: Option<PathBuf>,
    /// Temperature the material is used at, °C.
    #[serde(default)]
    pub temperature_c: Option<f64>,
    /// Relative Prony table (`model = "prony"`).
    #[serde(default)]
    pub prony: Option<PathBuf>,
    /// Instantaneous modulus E_0 of the Prony series, Pa.
    #[serde(default)]
    pub e0_pa: Option<f64>,
    /// Temperature at which the Prony series holds (or the master curve's reference), °C.
    #[serde(default)]
    pub reference_temperature_c: Option<f64>,
    /// Saved material model (`model = "material_file"`).
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// DMTA isotherms (`model = "dmta"`).
    #[serde(default)]
    pub dmta: Option<PathBuf>,
    /// Shift law of the `dmta` master curve (default `"given_wlf"`).
    #[serde(default)]
    pub shift: Option<String>,
    /// Prony terms of the `dmta` fit (default 20).
    #[serde(default)]
    pub terms: Option<usize>,
    /// Where the values come from (free text, printed in reports).
    #[serde(default)]
    pub source: Option<String>,
}

impl MaterialSpec {
    /// Build the material; `section` is the dotted key of the spec in the scene
    /// (`material`), used to name fields in errors.
    pub fn build(&self, doc: &SceneDoc, section: &str) -> Result<Material> {
        let err = |key: &str, msg: String| -> Error {
            doc.locate(InputError::key(format!("{section}.{key}"), msg).into())
        };
        let pos = |key: &str, v: f64| -> Result<f64> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(err(key, format!("must be a positive number, got {v}")))
            }
        };
        let need_path = |key: &str, p: &Option<PathBuf>| -> Result<PathBuf> {
            p.as_ref().map(|p| doc.resolve(p)).ok_or_else(|| {
                err(
                    key,
                    format!("a {} material needs `{key} = \"file\"`", self.model),
                )
            })
        };
        let temperature = |key: &str, v: Option<f64>| -> Result<f64> {
            let t =
                v.ok_or_else(|| err(key, format!("a {} material needs `{key}`", self.model)))?;
            if t.is_finite() && t > -273.15 {
                Ok(t)
            } else {
                Err(err(
                    key,
                    format!("must be a temperature above absolute zero, got {t} °C"),
                ))
            }
        };
        match self.model.as_str() {
            "constant" => {
                let e = pos(
                    "storage_modulus_pa",
                    self.storage_modulus_pa.ok_or_else(|| {
                        err(
                            "storage_modulus_pa",
                            "a constant material needs `storage_modulus_pa`".into(),
                        )
                    })?,
                )?;
                let eta = match self.loss_factor {
                    Some(v) if v.is_finite() && v >= 0.0 => v,
                    Some(v) => return Err(err("loss_factor", format!("must be ≥ 0, got {v}"))),
                    None => {
                        return Err(err(
                            "loss_factor",
                            "a constant material needs `loss_factor`".into(),
                        ))
                    }
                };
                Ok(Material {
                    response: Box::new(ConstantMaterial {
                        storage_modulus_pa: e,
                        loss_factor: eta,
                    }),
                    description: format!("constant E' = {e} Pa, η = {eta}"),
                    fit_note: None,
                    temperature_model: None,
                })
            }
            "table" => {
                let tp = need_path("table", &self.table)?;
                let tab = TabulatedMaterial::from_csv(&tp)?;
                Ok(Material {
                    response: Box::new(tab),
                    description: format!("table {}", tp.display()),
                    fit_note: None,
                    temperature_model: None,
                })
            }
            "prony" | "material_file" | "dmta" => {
                let t_c = temperature("temperature_c", self.temperature_c)?;
                let mut fit_note = None;
                let (model, description) = match self.model.as_str() {
                    "prony" => {
                        let pr = need_path("prony", &self.prony)?;
                        let e0 = pos(
                            "e0_pa",
                            self.e0_pa.ok_or_else(|| {
                                err("e0_pa", "a prony material needs `e0_pa`".into())
                            })?,
                        )?;
                        let tref =
                            temperature("reference_temperature_c", self.reference_temperature_c)?;
                        let m = MaterialModel::from_thesis_series(&pr, e0, tref)?;
                        let d = format!(
                            "Prony {} (E_0 = {:.4e} Pa at {} °C), WLF-shifted to {t_c} °C",
                            self.prony.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
                            m.prony.e0(),
                            m.reference_temperature_c
                        );
                        (m, d)
                    }
                    "material_file" => {
                        let f = need_path("file", &self.file)?;
                        let m = MaterialModel::load(&f)?;
                        let d = format!(
                            "material model {} at {t_c} °C",
                            self.file.as_ref().map(|p| p.display().to_string()).unwrap_or_default()
                        );
                        (m, d)
                    }
                    _ => {
                        use crate::material::analysis::{
                            fit_material, MasterOptions, ShiftChoice, TermChoice,
                        };
                        let d = need_path("dmta", &self.dmta)?;
                        let shift = match self.shift.as_deref().unwrap_or("given_wlf") {
                            "given_wlf" => ShiftChoice::GivenWlf,
                            "fitted_wlf" => ShiftChoice::FittedWlf,
                            "fitted" => ShiftChoice::Fitted,
                            o => {
                                return Err(err(
                                    "shift",
                                    format!("unknown shift '{o}' (use \"given_wlf\", \"fitted_wlf\" or \"fitted\")"),
                                ))
                            }
                        };
                        let terms = self.terms.unwrap_or(20);
                        if terms == 0 {
                            return Err(err("terms", "must be at least 1".into()));
                        }
                        let data = crate::material::dmta::DmtaData::read_csv(&d)?;
                        let opts = MasterOptions {
                            reference_temperature_c: match self.reference_temperature_c {
                                Some(_) => temperature(
                                    "reference_temperature_c",
                                    self.reference_temperature_c,
                                )?,
                                None => t_c,
                            },
                            shift,
                            ..MasterOptions::default()
                        };
                        let fit = fit_material(
                            &data,
                            &opts,
                            TermChoice::Fixed(terms),
                            &crate::material::fit::PronyFitOptions::default(),
                        )?;
                        fit_note = Some(format!(
                            "{} Prony terms fitted to {} points ({} excluded as artefacts): RMS log10 E' {:.4}, RMS tan δ {:.4}",
                            fit.fit.terms,
                            fit.fit.errors.points,
                            fit.analysis.artefacts.excluded_count(),
                            fit.fit.errors.rms_log10_storage,
                            fit.fit.errors.rms_tan_delta
                        ));
                        let desc = format!(
                            "DMTA {} master curve + Prony fit (ref {} °C), at {t_c} °C",
                            self.dmta.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
                            fit.model.reference_temperature_c
                        );
                        (fit.model, desc)
                    }
                };
                let at = MaterialAtTemperature::new(model.clone(), t_c)
                    .map_err(|e| err("temperature_c", e.to_string()))?;
                Ok(Material {
                    response: Box::new(at),
                    description,
                    fit_note,
                    temperature_model: Some((model, t_c)),
                })
            }
            other => Err(err(
                "model",
                format!("unknown material model '{other}' (use \"constant\", \"table\", \"prony\", \"material_file\" or \"dmta\")"),
            )),
        }
    }
}
