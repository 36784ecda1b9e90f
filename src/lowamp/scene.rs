//! The `lowamp` scene kind: the equivalent-solid model of a particle-filled cavity under
//! horizontal base excitation, swept over frequency and amplitude (thesis sections 4.2–4.4,
//! Figure 4.8), e.g. `rigs/lowamp-horizontal.toml`.
//!
//! A scene names the cavity (`[cavity]`), the grains (`[grains]`), the packing (`[packing]`,
//! defaults φ = 0.64, n = 6), the confining pressure (`[pressure]`), the particle material
//! (`[material]`), the mode set (`[modes]`), the sweep (`[sweep]`) and, optionally, a table of
//! reference powers to compare with (`[compare]`, e.g. the PFC rows of Table 6.1). Relative
//! paths are relative to the scene file. `--halve-dt` has no meaning here (nothing is
//! time-stepped); the error estimate is the mode-truncation difference and the eq 4-10
//! iteration residual.

use super::medium::{EquivalentSolid, Grain, MediumInputs, Packing, WaltonPoisson};
use super::modal::{
    ceq_from_power, gamma, ModalModel, ModalOptions, Mode, ModeSet, ModulusAt, PowerForm,
};
use super::pressure::{CrossSection, DepthChoice, PressureModel, STANDARD_GRAVITY_M_S2};
use super::props::{ConstantMaterial, MaterialAtTemperature, TabulatedMaterial, Viscoelastic};
use crate::error::{Error, InputError, Result};
use crate::plot::{self, Chart, Series};
use crate::report::{num_value, Report, Stopwatch};
use crate::rig::scene::{from_toml, RunOptions};
use serde::Deserialize;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The thesis's effective modulus at 100 Hz (Figure 4.3 caption), Pa.
pub const THESIS_EFFECTIVE_MODULUS_PA: f64 = 88.26e3;
/// The thesis's wave speed at 100 Hz (section 4.2.1), m/s.
pub const THESIS_WAVE_SPEED_M_S: f64 = 11.0;
/// The thesis's wavelength at 100 Hz (section 4.2.1), m.
pub const THESIS_WAVELENGTH_M: f64 = 0.110;
/// The thesis's effective density (section 4.2.1), kg/m³.
pub const THESIS_EFFECTIVE_DENSITY_KG_M3: f64 = 702.0;
/// The low-amplitude limit the thesis keeps below (section 4.4.2).
pub const LOW_AMPLITUDE_GAMMA: f64 = 0.3;

/// `[cavity]`: plan section and fill depth.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CavitySpec {
    /// `"box"` or `"cylinder"`.
    pub shape: String,
    /// Box length b, m.
    pub length_m: Option<f64>,
    /// Box width w, m.
    pub width_m: Option<f64>,
    /// Cylinder radius r, m.
    pub radius_m: Option<f64>,
    /// Nominal fill depth H, m.
    pub fill_depth_m: f64,
}

/// `[grains]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainSpec {
    /// Sphere diameter, m (for the wavelength/diameter check).
    pub diameter_m: f64,
    /// Particle material density, kg/m³.
    pub density_kg_m3: f64,
    /// Particle material Poisson ratio.
    pub poisson_ratio: f64,
}

/// `[packing]` (defaults φ = 0.64, n = 6).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// Packing fraction φ.
    #[serde(default = "default_phi")]
    pub packing_fraction: f64,
    /// Coordination number n.
    #[serde(default = "default_n")]
    pub coordination_number: f64,
}

fn default_phi() -> f64 {
    Packing::default().packing_fraction
}
fn default_n() -> f64 {
    Packing::default().coordination_number
}

impl Default for PackingSpec {
    fn default() -> Self {
        Self {
            packing_fraction: default_phi(),
            coordination_number: default_n(),
        }
    }
}

/// `[pressure]`: the confining pressure of eq 4-1.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSpec {
    /// `"hydrostatic"` (eq 4-9, default) or `"janssen"` (eq 4-6).
    #[serde(default = "default_pmodel")]
    pub model: String,
    /// Janssen redirection factor K_r (default 0.7).
    #[serde(default = "default_kr")]
    pub redirection_factor: f64,
    /// `"mean"` over the fill depth (default) or `"bottom"`.
    #[serde(default)]
    pub depth: DepthChoice,
    /// Gravity, m/s² (default 9.81).
    #[serde(default = "default_g")]
    pub gravity_m_s2: f64,
    /// Give the pressure directly instead (Pa).
    pub confining_pressure_pa: Option<f64>,
    /// Deepest depth of the depth–pressure figure (default: 5 Janssen decay lengths), m.
    pub plot_depth_m: Option<f64>,
}

fn default_pmodel() -> String {
    "hydrostatic".into()
}
fn default_kr() -> f64 {
    0.7
}
fn default_g() -> f64 {
    STANDARD_GRAVITY_M_S2
}

impl Default for PressureSpec {
    fn default() -> Self {
        Self {
            model: default_pmodel(),
            redirection_factor: default_kr(),
            depth: DepthChoice::Mean,
            gravity_m_s2: default_g(),
            confining_pressure_pa: None,
            plot_depth_m: None,
        }
    }
}

/// `[material]`: the particle material's E'(f), η(f).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// `"constant"` (storage_modulus_pa, loss_factor), `"table"` (a CSV with
    /// frequency_hz, storage_modulus_pa, loss_factor), `"prony"` (a relative Prony table such
    /// as Table 3.1 with e0_pa and reference_temperature_c, WLF-shifted to temperature_c) or
    /// `"material_file"` (a model saved by `grainrig material`, at temperature_c).
    pub model: String,
    /// Constant storage modulus, Pa.
    pub storage_modulus_pa: Option<f64>,
    /// Constant loss factor.
    pub loss_factor: Option<f64>,
    /// Path of a material table CSV.
    pub table: Option<String>,
    /// Temperature, °C (for temperature-dependent models).
    pub temperature_c: Option<f64>,
    /// Relative Prony table (columns n, g, tau_s) for `model = "prony"`.
    pub prony: Option<String>,
    /// Instantaneous modulus E_0 of the Prony series, Pa.
    pub e0_pa: Option<f64>,
    /// Temperature at which the Prony series holds, °C.
    pub reference_temperature_c: Option<f64>,
    /// Saved material model for `model = "material_file"`.
    pub file: Option<String>,
    /// DMTA isotherms (temperature_c, frequency_hz, storage_modulus_pa, tan_delta) for
    /// `model = "dmta"`: master curve, artefact rejection and Prony fit by
    /// [`crate::material::analysis::fit_material`].
    pub dmta: Option<String>,
    /// Shift law of the `dmta` master curve: `"given_wlf"` (the thesis's C1 = 8.99,
    /// C2 = 97.30 K, T0 = −30 °C; default), `"fitted_wlf"` or `"fitted"` (per isotherm).
    pub shift: Option<String>,
    /// Prony terms of the `dmta` fit (default 20, as the thesis).
    pub terms: Option<usize>,
}

/// `[walton]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaltonSpec {
    /// Which Poisson ratio enters eq 4-1: `"effective"` (as printed, default) or `"grain"`.
    #[serde(default)]
    pub poisson: WaltonPoisson,
}

/// `[modes]`: the mode set and how it is scaled.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModesSpec {
    /// CSV with frequency_hz, effective_mass_kg (and optionally mode).
    pub file: String,
    /// Frequency whose properties the mode set holds (default 100 Hz).
    #[serde(default = "default_fref")]
    pub reference_frequency_hz: f64,
    /// Effective modulus the modes were computed with; omitted = the model's own E_eff at the
    /// reference frequency (eq 4-10 as a pure ratio).
    pub reference_modulus_pa: Option<f64>,
    /// Effective density the modes were computed with; if given and different from ρφ, the
    /// masses scale with ρ and the frequencies with 1/√ρ.
    pub reference_density_kg_m3: Option<f64>,
    /// Use only the first N modes (default: all).
    pub count: Option<usize>,
    /// Mode count of the truncation check (default: half the modes used).
    pub truncation_check: Option<usize>,
    /// `"natural_frequency"` (iterated eq 4-10, default) or `"excitation"`.
    #[serde(default)]
    pub modulus_at: ModulusAt,
    /// `"magnitude"` (½cω²|z|², default) or `"thesis_real_part"` (½cω²Re(z)²).
    #[serde(default)]
    pub power_form: PowerForm,
}

fn default_fref() -> f64 {
    100.0
}

/// `[sweep]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// First frequency, Hz.
    pub start_hz: f64,
    /// Last frequency, Hz.
    pub stop_hz: f64,
    /// Frequency step, Hz (linear spacing); or give `points`.
    pub step_hz: Option<f64>,
    /// Number of frequencies (linear spacing, or log with `log_spacing = true`).
    pub points: Option<usize>,
    /// Log-spaced frequencies (needs `points`).
    #[serde(default)]
    pub log_spacing: bool,
    /// Base displacement amplitudes X, m.
    pub amplitudes_m: Vec<f64>,
    /// Also run with the material frozen at the reference frequency (Figure 4.8's second
    /// curve); default true.
    #[serde(default = "default_true")]
    pub constant_material_curve: bool,
}

fn default_true() -> bool {
    true
}

/// `[compare]`: reference powers to put beside the model.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareSpec {
    /// CSV with frequency_hz, displacement_amplitude_m, total_power_w and optionally
    /// friction_fraction.
    pub table: String,
    /// Label of the reference (default "reference").
    #[serde(default = "default_label")]
    pub label: String,
    /// Rows with a friction fraction above this are not "low amplitude" (default 0.05).
    #[serde(default = "default_friction")]
    pub max_friction_fraction: f64,
    /// Agreement factor (default 2).
    #[serde(default = "default_factor")]
    pub agreement_factor: f64,
}

fn default_label() -> String {
    "reference".into()
}
fn default_friction() -> f64 {
    0.05
}
fn default_factor() -> f64 {
    2.0
}

/// A whole `lowamp` scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowampScene {
    /// Always `"lowamp"`.
    pub kind: String,
    /// Title of the report.
    pub title: Option<String>,
    /// Where to write the C_eq table (overridden by `--out-dir`).
    pub output_dir: Option<String>,
    /// The cavity.
    pub cavity: CavitySpec,
    /// The grains.
    pub grains: GrainSpec,
    /// The packing.
    #[serde(default)]
    pub packing: PackingSpec,
    /// The confining pressure.
    #[serde(default)]
    pub pressure: PressureSpec,
    /// The particle material.
    pub material: MaterialSpec,
    /// Walton options.
    #[serde(default)]
    pub walton: WaltonSpec,
    /// The mode set.
    pub modes: ModesSpec,
    /// The sweep.
    pub sweep: SweepSpec,
    /// Optional reference table.
    pub compare: Option<CompareSpec>,
    /// Optional: the same operating points through the DEM container rig.
    pub dem: Option<super::versus_dem::DemSpec>,
}

/// Line (1-based) of `key` inside `[section]` of a TOML text, if it can be found.
fn line_of(text: &str, section: &str, key: &str) -> Option<usize> {
    let mut in_sec = section.is_empty();
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.starts_with('[') {
            in_sec = t.trim_matches(|c| c == '[' || c == ']').trim() == section;
            continue;
        }
        if in_sec {
            if let Some((k, _)) = t.split_once('=') {
                if k.trim() == key {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}

/// A fully built study: the equivalent solid, its mode model and the sweep, ready to run.
pub struct LowampStudy {
    /// Source scene path.
    pub path: PathBuf,
    /// The parsed scene.
    pub scene: LowampScene,
    /// The cavity section.
    pub section: CrossSection,
    /// The pressure model.
    pub pressure_model: PressureModel,
    /// Medium inputs (pressure resolved).
    pub inputs: MediumInputs,
    /// The particle material.
    pub material: Box<dyn Viscoelastic + Send + Sync>,
    /// Human description of the material.
    pub material_desc: String,
    /// Quality of the material fit, when the scene fitted one (`model = "dmta"`).
    pub material_fit: Option<String>,
    /// The temperature-dependent model behind the material and its temperature (°C), if any.
    pub temperature_model: Option<(crate::material::model::MaterialModel, f64)>,
    /// The mode set (after count and density scaling).
    pub modes: ModeSet,
    /// Modal options.
    pub modal_options: ModalOptions,
    /// Sweep frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Amplitudes, m.
    pub amplitudes_m: Vec<f64>,
}

/// One row of a reference table and the model beside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparisonRow {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Reference power, W.
    pub reference_power_w: f64,
    /// Reference friction fraction (NaN if the table has none).
    pub friction_fraction: f64,
    /// Model power, W.
    pub model_power_w: f64,
    /// Model power with the constant material, W.
    pub model_constant_power_w: f64,
    /// True when the row counts as low amplitude (friction fraction small).
    pub low_amplitude: bool,
}

impl ComparisonRow {
    /// Model / reference.
    pub fn ratio(&self) -> f64 {
        self.model_power_w / self.reference_power_w
    }
}

/// The frequency band over which model and reference agree within a factor.
#[derive(Debug, Clone, PartialEq)]
pub struct AgreementBand {
    /// Frequencies (of low-amplitude rows) where every row agrees, ascending.
    pub agreeing_hz: Vec<f64>,
    /// Frequencies where some row disagrees.
    pub disagreeing_hz: Vec<f64>,
    /// Every run of consecutive agreeing frequencies, (first, last), ascending.
    pub runs_hz: Vec<(f64, f64)>,
    /// The widest (in Hz) run of consecutive agreeing frequencies, if any.
    pub band_hz: Option<(f64, f64)>,
}

/// Find the agreement band of low-amplitude comparison rows within `factor`.
pub fn agreement_band(rows: &[ComparisonRow], factor: f64) -> AgreementBand {
    let mut freqs: Vec<f64> = rows
        .iter()
        .filter(|r| r.low_amplitude)
        .map(|r| r.frequency_hz)
        .collect();
    freqs.sort_by(f64::total_cmp);
    freqs.dedup();
    let agrees = |f: f64| {
        rows.iter()
            .filter(|r| r.low_amplitude && r.frequency_hz == f)
            .all(|r| {
                let q = r.ratio();
                q >= 1.0 / factor && q <= factor
            })
    };
    let mut agreeing = Vec::new();
    let mut disagreeing = Vec::new();
    let mut runs: Vec<(f64, f64)> = Vec::new();
    let mut open = false;
    for &f in &freqs {
        if agrees(f) {
            agreeing.push(f);
            match (open, runs.last_mut()) {
                (true, Some(r)) => r.1 = f,
                _ => runs.push((f, f)),
            }
            open = true;
        } else {
            disagreeing.push(f);
            open = false;
        }
    }
    let band_hz = runs
        .iter()
        .copied()
        .fold(None, |best: Option<(f64, f64)>, r| match best {
            Some(b) if b.1 - b.0 >= r.1 - r.0 => Some(b),
            _ => Some(r),
        });
    AgreementBand {
        agreeing_hz: agreeing,
        disagreeing_hz: disagreeing,
        runs_hz: runs,
        band_hz,
    }
}

fn resolve(base: &Path, p: &str) -> PathBuf {
    let pb = PathBuf::from(p);
    if pb.is_absolute() {
        pb
    } else {
        base.parent().unwrap_or(Path::new(".")).join(pb)
    }
}

impl LowampStudy {
    /// Read and build a scene file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::io::read_to_string(path)?;
        Self::from_text(path, &text)
    }

    /// Build from scene text (`path` locates errors and relative files).
    pub fn from_text(path: &Path, text: &str) -> Result<Self> {
        let scene: LowampScene = from_toml(path, text)?;
        let err = |sec: &str, key: &str, msg: String| -> Error {
            let mut e = InputError::new(path, msg).field(if sec.is_empty() {
                key.to_string()
            } else {
                format!("{sec}.{key}")
            });
            if let Some(l) = line_of(text, sec, key) {
                e = e.at_line(l);
            }
            e.into()
        };
        let pos = |sec: &str, key: &str, v: f64| -> Result<f64> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(err(sec, key, format!("must be a positive number, got {v}")))
            }
        };
        if scene.kind != "lowamp" {
            return Err(err(
                "",
                "kind",
                format!("expected \"lowamp\", got \"{}\"", scene.kind),
            ));
        }
        // cavity
        let c = &scene.cavity;
        let need = |key: &str, v: Option<f64>| -> Result<f64> {
            match v {
                Some(v) => pos("cavity", key, v),
                None => Err(err(
                    "cavity",
                    key,
                    format!("a {} cavity needs `{key}`", c.shape),
                )),
            }
        };
        let section = match c.shape.as_str() {
            "box" => CrossSection::Box {
                length_m: need("length_m", c.length_m)?,
                width_m: need("width_m", c.width_m)?,
            },
            "cylinder" => CrossSection::Cylinder {
                radius_m: need("radius_m", c.radius_m)?,
            },
            other => {
                return Err(err(
                    "cavity",
                    "shape",
                    format!("unknown shape '{other}' (use \"box\" or \"cylinder\")"),
                ))
            }
        };
        let fill = pos("cavity", "fill_depth_m", c.fill_depth_m)?;
        // grains and packing
        let g = &scene.grains;
        pos("grains", "diameter_m", g.diameter_m)?;
        let grain = Grain {
            density_kg_m3: pos("grains", "density_kg_m3", g.density_kg_m3)?,
            poisson_ratio: g.poisson_ratio,
        };
        if !(g.poisson_ratio > -1.0 && g.poisson_ratio < 0.5) {
            return Err(err(
                "grains",
                "poisson_ratio",
                format!("need -1 < ν < 0.5, got {}", g.poisson_ratio),
            ));
        }
        let pk = &scene.packing;
        if !(pk.packing_fraction > 0.0 && pk.packing_fraction < 1.0) {
            return Err(err(
                "packing",
                "packing_fraction",
                format!("need 0 < φ < 1, got {}", pk.packing_fraction),
            ));
        }
        let packing = Packing {
            packing_fraction: pk.packing_fraction,
            coordination_number: pos("packing", "coordination_number", pk.coordination_number)?,
        };
        // pressure
        let ps = &scene.pressure;
        let pressure_model = match ps.model.as_str() {
            "hydrostatic" => PressureModel::Hydrostatic,
            "janssen" => PressureModel::Janssen {
                redirection_factor: pos("pressure", "redirection_factor", ps.redirection_factor)?,
            },
            other => {
                return Err(err(
                    "pressure",
                    "model",
                    format!(
                        "unknown pressure model '{other}' (use \"hydrostatic\" or \"janssen\")"
                    ),
                ))
            }
        };
        let gravity = pos("pressure", "gravity_m_s2", ps.gravity_m_s2)?;
        let rho_eff = grain.density_kg_m3 * packing.packing_fraction;
        let pressure_pa = match ps.confining_pressure_pa {
            Some(p) => pos("pressure", "confining_pressure_pa", p)?,
            None => match ps.depth {
                DepthChoice::Mean => {
                    pressure_model.mean_pressure_pa(rho_eff, gravity, &section, fill)
                }
                DepthChoice::Bottom => pressure_model.pressure_pa(rho_eff, gravity, &section, fill),
            },
        };
        if let Some(d) = ps.plot_depth_m {
            pos("pressure", "plot_depth_m", d)?;
        }
        let inputs = MediumInputs {
            grain,
            packing,
            pressure_pa,
            walton_poisson: scene.walton.poisson,
        };
        inputs.validate()?;
        // material
        let m = &scene.material;
        let mut temperature_model = None;
        let mut fit_note: Option<String> = None;
        let (material, material_desc): (Box<dyn Viscoelastic + Send + Sync>, String) =
            match m.model.as_str() {
                "constant" => {
                    let e = match m.storage_modulus_pa {
                        Some(v) => pos("material", "storage_modulus_pa", v)?,
                        None => {
                            return Err(err(
                                "material",
                                "storage_modulus_pa",
                                "a constant material needs `storage_modulus_pa`".into(),
                            ))
                        }
                    };
                    let eta = match m.loss_factor {
                        Some(v) if v.is_finite() && v >= 0.0 => v,
                        Some(v) => {
                            return Err(err(
                                "material",
                                "loss_factor",
                                format!("must be ≥ 0, got {v}"),
                            ))
                        }
                        None => {
                            return Err(err(
                                "material",
                                "loss_factor",
                                "a constant material needs `loss_factor`".into(),
                            ))
                        }
                    };
                    (
                        Box::new(ConstantMaterial {
                            storage_modulus_pa: e,
                            loss_factor: eta,
                        }),
                        format!("constant E' = {e} Pa, η = {eta}"),
                    )
                }
                "table" => {
                    let Some(t) = &m.table else {
                        return Err(err(
                            "material",
                            "table",
                            "a table material needs `table = \"file.csv\"`".into(),
                        ));
                    };
                    let tp = resolve(path, t);
                    let tab = TabulatedMaterial::from_csv(&tp)?;
                    (Box::new(tab), format!("table {}", tp.display()))
                }
                "prony" | "material_file" | "dmta" => {
                    let t_c = m.temperature_c.ok_or_else(|| {
                        err(
                            "material",
                            "temperature_c",
                            format!("a {} material needs `temperature_c`", m.model),
                        )
                    })?;
                    let model = if m.model == "dmta" {
                        use crate::material::analysis::{
                            fit_material, MasterOptions, ShiftChoice, TermChoice,
                        };
                        let Some(d) = &m.dmta else {
                            return Err(err(
                                "material",
                                "dmta",
                                "a dmta material needs `dmta = \"isotherms.csv\"`".into(),
                            ));
                        };
                        let shift = match m.shift.as_deref().unwrap_or("given_wlf") {
                            "given_wlf" => ShiftChoice::GivenWlf,
                            "fitted_wlf" => ShiftChoice::FittedWlf,
                            "fitted" => ShiftChoice::Fitted,
                            o => {
                                return Err(err(
                                    "material",
                                    "shift",
                                    format!("unknown shift '{o}' (use \"given_wlf\", \"fitted_wlf\" or \"fitted\")"),
                                ))
                            }
                        };
                        let terms = m.terms.unwrap_or(20);
                        if terms == 0 {
                            return Err(err("material", "terms", "must be at least 1".into()));
                        }
                        let data = crate::material::dmta::DmtaData::read_csv(&resolve(path, d))?;
                        let opts = MasterOptions {
                            reference_temperature_c: m.reference_temperature_c.unwrap_or(t_c),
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
                        fit.model
                    } else if m.model == "prony" {
                        let Some(pr) = &m.prony else {
                            return Err(err(
                                "material",
                                "prony",
                                "a prony material needs `prony = \"table.csv\"`".into(),
                            ));
                        };
                        let e0 = match m.e0_pa {
                            Some(v) => pos("material", "e0_pa", v)?,
                            None => {
                                return Err(err(
                                    "material",
                                    "e0_pa",
                                    "a prony material needs `e0_pa`".into(),
                                ))
                            }
                        };
                        let tref = m.reference_temperature_c.ok_or_else(|| {
                            err(
                                "material",
                                "reference_temperature_c",
                                "a prony material needs `reference_temperature_c`".into(),
                            )
                        })?;
                        crate::material::model::MaterialModel::from_thesis_series(
                            &resolve(path, pr),
                            e0,
                            tref,
                        )?
                    } else {
                        let Some(f) = &m.file else {
                            return Err(err(
                                "material",
                                "file",
                                "a material_file material needs `file = \"model.toml\"`".into(),
                            ));
                        };
                        crate::material::model::MaterialModel::load(&resolve(path, f))?
                    };
                    let desc = match (&m.prony, &m.file) {
                        (Some(pr), _) if m.model == "prony" => format!(
                            "Prony {pr} (E_0 = {:.4e} Pa at {} °C), WLF-shifted to {t_c} °C",
                            model.prony.e0(),
                            model.reference_temperature_c
                        ),
                        (_, Some(f)) if m.model == "material_file" => {
                            format!("material model {f} at {t_c} °C")
                        }
                        _ if m.model == "dmta" => format!(
                            "DMTA {} master curve + Prony fit (ref {} °C), at {t_c} °C",
                            m.dmta.as_deref().unwrap_or(""),
                            model.reference_temperature_c
                        ),
                        _ => format!("material model at {t_c} °C"),
                    };
                    temperature_model = Some((model.clone(), t_c));
                    let at = MaterialAtTemperature::new(model, t_c)
                        .map_err(|e| err("material", "temperature_c", e.to_string()))?;
                    (Box::new(at), desc)
                }
                other => {
                    return Err(err(
                        "material",
                        "model",
                        format!("unknown material model '{other}' (use \"constant\", \"table\", \"prony\", \"material_file\" or \"dmta\")"),
                    ))
                }
            };
        // modes
        let ms = &scene.modes;
        let mut modes = ModeSet::from_csv(&resolve(path, &ms.file))?;
        if let Some(n) = ms.count {
            if n == 0 {
                return Err(err("modes", "count", "must be at least 1".into()));
            }
            modes = modes.truncated(n);
        }
        if let Some(r) = ms.reference_density_kg_m3 {
            let r = pos("modes", "reference_density_kg_m3", r)?;
            modes = modes.with_density_ratio(rho_eff / r);
        }
        if let Some(n) = ms.truncation_check {
            if n == 0 {
                return Err(err(
                    "modes",
                    "truncation_check",
                    "must be at least 1".into(),
                ));
            }
        }
        if let Some(e) = ms.reference_modulus_pa {
            pos("modes", "reference_modulus_pa", e)?;
        }
        let modal_options = ModalOptions {
            modulus_at: ms.modulus_at,
            power_form: ms.power_form,
            reference_frequency_hz: pos(
                "modes",
                "reference_frequency_hz",
                ms.reference_frequency_hz,
            )?,
            reference_modulus_pa: ms.reference_modulus_pa,
            ..Default::default()
        };
        // sweep
        let s = &scene.sweep;
        let f0 = pos("sweep", "start_hz", s.start_hz)?;
        let f1 = pos("sweep", "stop_hz", s.stop_hz)?;
        if f1 < f0 {
            return Err(err(
                "sweep",
                "stop_hz",
                format!("must be ≥ start_hz ({f0})"),
            ));
        }
        let frequencies_hz: Vec<f64> = match (s.step_hz, s.points) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "sweep",
                    "points",
                    "give either step_hz or points, not both".into(),
                ))
            }
            (Some(step), None) => {
                let step = pos("sweep", "step_hz", step)?;
                let n = ((f1 - f0) / step + 1e-9).floor() as usize + 1;
                if n > 1_000_000 {
                    return Err(err("sweep", "step_hz", "more than 10⁶ frequencies".into()));
                }
                (0..n).map(|i| f0 + step * i as f64).collect()
            }
            (None, Some(n)) => {
                if n == 0 || n > 1_000_000 {
                    return Err(err("sweep", "points", "need 1 ≤ points ≤ 10⁶".into()));
                }
                if n == 1 {
                    vec![f0]
                } else if s.log_spacing {
                    let (a, b) = (f0.ln(), f1.ln());
                    (0..n)
                        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
                        .collect()
                } else {
                    (0..n)
                        .map(|i| f0 + (f1 - f0) * i as f64 / (n - 1) as f64)
                        .collect()
                }
            }
            (None, None) => {
                return Err(err("sweep", "step_hz", "give step_hz or points".into()));
            }
        };
        if s.amplitudes_m.is_empty() {
            return Err(err(
                "sweep",
                "amplitudes_m",
                "give at least one amplitude".into(),
            ));
        }
        for &x in &s.amplitudes_m {
            pos("sweep", "amplitudes_m", x)?;
        }
        if let Some(cmp) = &scene.compare {
            if !(cmp.agreement_factor.is_finite() && cmp.agreement_factor >= 1.0) {
                return Err(err("compare", "agreement_factor", "must be ≥ 1".into()));
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            amplitudes_m: s.amplitudes_m.clone(),
            scene,
            section,
            pressure_model,
            inputs,
            material,
            material_desc,
            temperature_model,
            material_fit: fit_note,
            modes,
            modal_options,
            frequencies_hz,
        })
    }

    /// The equivalent solid of this scene with material `m`.
    pub fn solid<M: Viscoelastic>(&self, m: M) -> EquivalentSolid<M> {
        EquivalentSolid {
            inputs: self.inputs,
            material: m,
        }
    }

    /// Read the scene's comparison table and evaluate the models beside it.
    pub fn compare(
        &self,
        model: &ModalModel<EquivalentSolid<&(dyn Viscoelastic + Send + Sync)>>,
        constant: &ModalModel<EquivalentSolid<ConstantMaterial>>,
    ) -> Result<Option<(CompareSpec, Vec<ComparisonRow>)>> {
        let Some(cmp) = &self.scene.compare else {
            return Ok(None);
        };
        let tp = resolve(&self.path, &cmp.table);
        let text = crate::io::read_to_string(&tp)?;
        let rows = super::table::parse_columns(
            &tp,
            &text,
            &["frequency_hz", "displacement_amplitude_m", "total_power_w"],
        )?;
        let has_friction = text
            .lines()
            .find(|l| !l.trim().is_empty())
            .map(|h| h.split(',').any(|c| c.trim() == "friction_fraction"))
            .unwrap_or(false);
        let friction: Vec<f64> = if has_friction {
            super::table::parse_columns(&tp, &text, &["friction_fraction"])?
                .iter()
                .map(|r| r.values[0])
                .collect()
        } else {
            vec![f64::NAN; rows.len()]
        };
        let mut out = Vec::with_capacity(rows.len());
        for (r, fr) in rows.iter().zip(friction) {
            let (f, x, p) = (r.values[0], r.values[1], r.values[2]);
            for (v, name) in [
                (f, "frequency_hz"),
                (x, "displacement_amplitude_m"),
                (p, "total_power_w"),
            ] {
                if v <= 0.0 {
                    return Err(InputError::new(&tp, "must be positive")
                        .at_line(r.line)
                        .field(name)
                        .into());
                }
            }
            out.push(ComparisonRow {
                frequency_hz: f,
                amplitude_m: x,
                reference_power_w: p,
                friction_fraction: fr,
                model_power_w: model.power_w(f, x),
                model_constant_power_w: constant.power_w(f, x),
                low_amplitude: if fr.is_nan() {
                    gamma(f, x) <= LOW_AMPLITUDE_GAMMA
                } else {
                    fr <= cmp.max_friction_fraction
                },
            });
        }
        Ok(Some((cmp.clone(), out)))
    }

    /// Run the study: build the models, sweep, compare, write outputs, and report.
    pub fn run(&self, opts: &RunOptions) -> Result<Report> {
        let clock = Stopwatch::start();
        let fref = self.modal_options.reference_frequency_hz;
        let mat: &(dyn Viscoelastic + Send + Sync) = self.material.as_ref();
        let solid = self.solid(mat);
        let medium = solid.medium_at(fref);
        let e_grain = mat.storage_modulus_pa(fref);
        let eta_ref = mat.loss_factor(fref);
        if !(e_grain.is_finite() && e_grain > 0.0) {
            return Err(Error::Invalid(format!(
                "the material's storage modulus at {fref} Hz is {e_grain} Pa"
            )));
        }
        let model = ModalModel::new(solid, self.modes.clone(), self.modal_options)?;
        let frozen = ConstantMaterial::frozen_at(&mat, fref);
        let constant = ModalModel::new(self.solid(frozen), self.modes.clone(), self.modal_options)?;
        let n_check = self
            .scene
            .modes
            .truncation_check
            .unwrap_or(self.modes.len() / 2)
            .clamp(1, self.modes.len());

        // Residual-mass check: the fill mass the mode set does not capture, put in as one more
        // mode at the highest natural frequency of the set (a rough bound on what the missing
        // higher modes could add).
        let total_mass =
            medium.density_kg_m3 * self.section.area_m2() * self.scene.cavity.fill_depth_m;
        let missing = total_mass - self.modes.total_effective_mass_kg();
        let residual = if missing > 0.0 {
            let mut ms = self.modes.clone();
            let top = ms.modes.iter().map(|m| m.frequency_hz).fold(0.0, f64::max);
            ms.modes.push(Mode {
                number: ms.len() + 1,
                frequency_hz: top,
                effective_mass_kg: missing,
            });
            Some(ModalModel::new(self.solid(mat), ms, self.modal_options)?)
        } else {
            None
        };
        // Sweep. C_eq is amplitude-independent in this model; power is evaluated per amplitude.
        struct Row {
            f: f64,
            ceq: f64,
            ceq_c: f64,
            trunc: f64,
            resid: f64,
        }
        let rows: Vec<Row> = self
            .frequencies_hz
            .iter()
            .map(|&f| {
                let x = self.amplitudes_m[0];
                let p = model.power_w(f, x);
                let pt = model.power_truncated_w(f, x, n_check);
                let pr = residual.as_ref().map(|m| m.power_w(f, x)).unwrap_or(p);
                let rel = |a: f64| if p > 0.0 { (a - p).abs() / p } else { 0.0 };
                Row {
                    f,
                    ceq: ceq_from_power(p, f, x),
                    ceq_c: ceq_from_power(constant.power_w(f, x), f, x),
                    trunc: rel(pt),
                    resid: rel(pr),
                }
            })
            .collect();
        let mut table = Vec::with_capacity(rows.len() * self.amplitudes_m.len());
        let mut csv = String::from(
            "frequency_hz,amplitude_m,gamma,low_amplitude,power_w,ceq_n_s_per_m,\
             power_constant_material_w,ceq_constant_material_n_s_per_m,truncation_relative_error,\
             residual_mass_relative_error\n",
        );
        for r in &rows {
            for &x in &self.amplitudes_m {
                let p = model.power_w(r.f, x);
                let pc = constant.power_w(r.f, x);
                let gm = gamma(r.f, x);
                let low = gm <= LOW_AMPLITUDE_GAMMA;
                csv.push_str(&format!(
                    "{:.17e},{:.17e},{:.17e},{},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e}\n",
                    r.f,
                    x,
                    gm,
                    u8::from(low),
                    p,
                    ceq_from_power(p, r.f, x),
                    pc,
                    ceq_from_power(pc, r.f, x),
                    r.trunc,
                    r.resid
                ));
                table.push(json!({
                    "frequency_hz": r.f,
                    "amplitude_m": x,
                    "gamma": num_value(gm),
                    "low_amplitude": low,
                    "power_w": num_value(p),
                    "ceq_n_s_per_m": num_value(ceq_from_power(p, r.f, x)),
                    "power_constant_material_w": num_value(pc),
                    "ceq_constant_material_n_s_per_m": num_value(ceq_from_power(pc, r.f, x)),
                    "truncation_relative_error": num_value(r.trunc),
                    "residual_mass_relative_error": num_value(r.resid),
                }));
            }
        }
        let trunc_max = rows.iter().map(|r| r.trunc).fold(0.0, f64::max);
        let resid_max = rows.iter().map(|r| r.resid).fold(0.0, f64::max);
        let comparison = self.compare(&model, &constant)?;

        // Report.
        let sc = &self.scene;
        let mut rep = Report::new(
            sc.title
                .clone()
                .unwrap_or_else(|| "low-amplitude equivalent solid (chapter 4)".into()),
        );
        let phi = self.inputs.packing.packing_fraction;
        rep.text("material", "particle material", self.material_desc.clone());
        if let Some(n) = &self.material_fit {
            rep.text("material_fit", "material fit", n.clone());
        }
        rep.num("packing_fraction", "packing fraction φ", phi, "")
            .note_last(format!(
                "default 0.64; thesis ρ_eff = 702 kg/m³ ⇒ φ = {:.4}",
                THESIS_EFFECTIVE_DENSITY_KG_M3 / self.inputs.grain.density_kg_m3
            ));
        rep.num(
            "coordination_number",
            "coordination number n",
            self.inputs.packing.coordination_number,
            "",
        );
        let pdesc = match sc.pressure.confining_pressure_pa {
            Some(_) => "given".to_string(),
            None => format!(
                "{}, {} of {} m fill",
                self.pressure_model.name(),
                match sc.pressure.depth {
                    DepthChoice::Mean => "mean",
                    DepthChoice::Bottom => "bottom",
                },
                sc.cavity.fill_depth_m
            ),
        };
        rep.num(
            "confining_pressure_pa",
            "confining pressure p",
            self.inputs.pressure_pa,
            "Pa",
        )
        .note_last(pdesc);
        rep.text(
            "walton_poisson",
            "ν in eq 4-1",
            self.inputs.walton_poisson.name(),
        );
        rep.num(
            "grain_storage_modulus_pa",
            &format!("grain E' at {fref} Hz"),
            e_grain,
            "Pa",
        );
        rep.num(
            "grain_loss_factor",
            &format!("grain η at {fref} Hz"),
            eta_ref,
            "",
        );
        rep.num(
            "effective_poisson_ratio",
            "ν_eff (eq 4-2)",
            medium.poisson_ratio,
            "",
        );
        rep.num(
            "bulk_modulus_pa",
            "K (eq 4-1)",
            medium.bulk_modulus_pa,
            "Pa",
        );
        rep.num(
            "effective_modulus_pa",
            &format!("E_eff at {fref} Hz (eq 4-3)"),
            medium.youngs_modulus_pa,
            "Pa",
        )
        .note_last("thesis 88.26 kPa");
        rep.num(
            "effective_density_kg_m3",
            "ρ_eff (eq 4-4)",
            medium.density_kg_m3,
            "kg/m³",
        )
        .note_last("thesis 702");
        rep.num(
            "wave_speed_m_s",
            &format!("wave speed at {fref} Hz (eq 4-5)"),
            medium.wave_speed_m_s,
            "m/s",
        )
        .note_last("thesis ≈ 11");
        let lambda = medium.wavelength_m(fref);
        rep.num(
            "wavelength_m",
            &format!("wavelength at {fref} Hz"),
            lambda,
            "m",
        )
        .note_last("thesis 0.110");
        rep.num(
            "wavelength_over_diameter",
            "wavelength / sphere diameter",
            lambda / sc.grains.diameter_m,
            "",
        );
        // What reproduces the thesis.
        let e_for = self.inputs.grain_modulus_for(THESIS_EFFECTIVE_MODULUS_PA);
        rep.num(
            "grain_modulus_for_thesis_pa",
            "grain E' giving 88.26 kPa (these φ, n, p)",
            e_for,
            "Pa",
        );
        let p_for = self
            .inputs
            .pressure_for(THESIS_EFFECTIVE_MODULUS_PA, e_grain);
        rep.num(
            "pressure_for_thesis_pa",
            "pressure giving 88.26 kPa (this E')",
            p_for,
            "Pa",
        );
        if let Some((mm, tc)) = &self.temperature_model {
            if let Some(t) = temperature_for_modulus(mm, *tc, fref, e_for) {
                rep.num(
                    "temperature_for_thesis_c",
                    "temperature giving that E' at the reference frequency",
                    t,
                    "°C",
                );
            }
        }
        // Input scenarios: which (φ, pressure, ν in eq 4-1) reproduce the thesis's 88.26 kPa with
        // this material's E' at the reference frequency.
        let mut scen = Vec::new();
        rep.line(format!(
            "input scenarios at {fref} Hz (E' = {:.4e} Pa):  φ  pressure  ν(4-1)  p (Pa)  E_eff (Pa)  c (m/s)  E_eff/88.26 kPa",
            e_grain
        ));
        for phi_s in [0.60, 0.64] {
            for (pm, depth) in [
                (PressureModel::Hydrostatic, DepthChoice::Mean),
                (
                    PressureModel::Janssen {
                        redirection_factor: sc.pressure.redirection_factor,
                    },
                    DepthChoice::Mean,
                ),
                (PressureModel::Hydrostatic, DepthChoice::Bottom),
                (
                    PressureModel::Janssen {
                        redirection_factor: sc.pressure.redirection_factor,
                    },
                    DepthChoice::Bottom,
                ),
            ] {
                for wp in [WaltonPoisson::Effective, WaltonPoisson::Grain] {
                    let mut inp = self.inputs;
                    inp.packing.packing_fraction = phi_s;
                    inp.walton_poisson = wp;
                    let rho_s = inp.grain.density_kg_m3 * phi_s;
                    let (g, h) = (sc.pressure.gravity_m_s2, sc.cavity.fill_depth_m);
                    inp.pressure_pa = match depth {
                        DepthChoice::Mean => pm.mean_pressure_pa(rho_s, g, &self.section, h),
                        DepthChoice::Bottom => pm.pressure_pa(rho_s, g, &self.section, h),
                    };
                    let md = inp.medium(e_grain);
                    let dname = match depth {
                        DepthChoice::Mean => "mean",
                        DepthChoice::Bottom => "bottom",
                    };
                    rep.line(format!(
                        "  {phi_s:.2}  {} {dname}  {}  {:.1}  {:.0}  {:.2}  {:.3}",
                        pm.name(),
                        wp.name(),
                        inp.pressure_pa,
                        md.youngs_modulus_pa,
                        md.wave_speed_m_s,
                        md.youngs_modulus_pa / THESIS_EFFECTIVE_MODULUS_PA
                    ));
                    scen.push(json!({
                        "packing_fraction": phi_s,
                        "pressure_model": pm.name(),
                        "depth": dname,
                        "walton_poisson": wp.name(),
                        "confining_pressure_pa": inp.pressure_pa,
                        "effective_modulus_pa": md.youngs_modulus_pa,
                        "wave_speed_m_s": md.wave_speed_m_s,
                        "grain_modulus_for_thesis_pa": inp.grain_modulus_for(THESIS_EFFECTIVE_MODULUS_PA),
                    }));
                }
            }
        }
        rep.json("input_scenarios", Value::Array(scen));
        let mut alt = self.inputs;
        alt.packing.packing_fraction = if (phi - 0.64).abs() < 1e-12 {
            0.60
        } else {
            0.64
        };
        if sc.pressure.confining_pressure_pa.is_none() {
            let rho_alt = alt.grain.density_kg_m3 * alt.packing.packing_fraction;
            alt.pressure_pa = match sc.pressure.depth {
                DepthChoice::Mean => self.pressure_model.mean_pressure_pa(
                    rho_alt,
                    sc.pressure.gravity_m_s2,
                    &self.section,
                    sc.cavity.fill_depth_m,
                ),
                DepthChoice::Bottom => self.pressure_model.pressure_pa(
                    rho_alt,
                    sc.pressure.gravity_m_s2,
                    &self.section,
                    sc.cavity.fill_depth_m,
                ),
            };
        }
        let alt_m = alt.medium(e_grain);
        rep.num(
            "alternative_packing_fraction",
            "alternative φ",
            alt.packing.packing_fraction,
            "",
        );
        rep.num(
            "alternative_effective_modulus_pa",
            "  E_eff at alternative φ",
            alt_m.youngs_modulus_pa,
            "Pa",
        );
        rep.num(
            "alternative_wave_speed_m_s",
            "  wave speed at alternative φ",
            alt_m.wave_speed_m_s,
            "m/s",
        );
        // Modal model.
        rep.num("modes_used", "modes", self.modes.len() as f64, "");
        rep.num(
            "captured_mass_fraction",
            "effective mass captured by the modes",
            self.modes.total_effective_mass_kg() / total_mass,
            "",
        )
        .note_last(format!("of {:.4} kg fill", total_mass));
        rep.text(
            "modulus_at",
            "eq 4-10 modulus taken at",
            match self.modal_options.modulus_at {
                ModulusAt::NaturalFrequency => "natural frequency (iterated)",
                ModulusAt::Excitation => "excitation frequency",
            },
        );
        rep.text(
            "power_form",
            "eq 4-14 power",
            match self.modal_options.power_form {
                PowerForm::Magnitude => "½cω²|z|²",
                PowerForm::ThesisRealPart => "½cω²Re(z)² (as printed)",
            },
        );
        rep.num(
            "iteration_residual",
            "eq 4-10 iteration residual (max)",
            model.iteration_residual(),
            "",
        );
        rep.num(
            "ceq_truncation_relative_error",
            &format!(
                "C_eq truncation error {} vs {} modes (max)",
                n_check,
                self.modes.len()
            ),
            trunc_max,
            "",
        );
        rep.num(
            "ceq_residual_mass_relative_error",
            "C_eq change if the uncaptured mass were one more mode (max)",
            resid_max,
            "",
        );
        // Short human table.
        let step = (rows.len() / 10).max(1);
        rep.line("  f (Hz)   C_eq (N·s/m)   C_eq const. material   truncation   residual mass");
        for r in rows.iter().step_by(step) {
            rep.line(format!(
                "  {:7.1}   {:12.4}   {:20.4}   {:10.2e}   {:13.2e}",
                r.f, r.ceq, r.ceq_c, r.trunc, r.resid
            ));
        }
        rep.line(
            "C_eq is amplitude-independent in this model (P ∝ X² exactly; Table 4.1 ratio = 1).",
        );
        rep.json("ceq_table", Value::Array(table));
        if let Some((cmp, crow)) = &comparison {
            let band = agreement_band(crow, cmp.agreement_factor);
            let mut arr = Vec::new();
            rep.line(format!(
                "beside {} ({}):  f (Hz)  X (m)  P_ref (W)  P_model (W)  ratio  low-amplitude",
                cmp.label, cmp.table
            ));
            for r in crow {
                rep.line(format!(
                    "  {:6.1}  {:8.1e}  {:10.3e}  {:10.3e}  {:6.3}  {}",
                    r.frequency_hz,
                    r.amplitude_m,
                    r.reference_power_w,
                    r.model_power_w,
                    r.ratio(),
                    if r.low_amplitude { "yes" } else { "no" }
                ));
                arr.push(json!({
                    "frequency_hz": r.frequency_hz,
                    "amplitude_m": r.amplitude_m,
                    "reference_power_w": r.reference_power_w,
                    "friction_fraction": num_value(r.friction_fraction),
                    "model_power_w": num_value(r.model_power_w),
                    "model_constant_material_power_w": num_value(r.model_constant_power_w),
                    "model_over_reference": num_value(r.ratio()),
                    "low_amplitude": r.low_amplitude,
                }));
            }
            rep.json("comparison", Value::Array(arr));
            let runs: Vec<String> = band
                .runs_hz
                .iter()
                .map(|&(a, b)| {
                    if a == b {
                        format!("{a} Hz")
                    } else {
                        format!("{a}–{b} Hz")
                    }
                })
                .collect();
            let desc = if runs.is_empty() {
                format!(
                    "model nowhere within ×{} of {} on the low-amplitude rows",
                    cmp.agreement_factor, cmp.label
                )
            } else {
                format!(
                    "model within ×{} of {} on the low-amplitude rows at {}; not at {:?} Hz",
                    cmp.agreement_factor,
                    cmp.label,
                    runs.join(", "),
                    band.disagreeing_hz
                )
            };
            rep.line(desc.clone());
            rep.json("agreement", Value::String(desc));
            rep.json(
                "agreement_runs_hz",
                json!(band.runs_hz.iter().map(|r| [r.0, r.1]).collect::<Vec<_>>()),
            );
            if let Some((a, b)) = band.band_hz {
                rep.num("agreement_band_low_hz", "agreement band from", a, "Hz");
                rep.num("agreement_band_high_hz", "agreement band to", b, "Hz");
            }
        }
        // Outputs.
        let out_dir = opts
            .out_dir
            .clone()
            .or_else(|| sc.output_dir.as_ref().map(|d| resolve(&self.path, d)));
        // The DEM route (item 5): same points through the container rig.
        let mut dem_points: Vec<(f64, f64, f64)> = Vec::new();
        if let Some(spec) = &sc.dem {
            let low_rows: Vec<(f64, f64)> = comparison
                .as_ref()
                .map(|(_, rows)| {
                    rows.iter()
                        .filter(|r| r.low_amplitude)
                        .map(|r| (r.frequency_hz, r.amplitude_m))
                        .collect()
                })
                .unwrap_or_default();
            let plan = super::versus_dem::plan(&self.path, spec, &low_rows)?;
            let dem_clock = Stopwatch::start();
            let refs: Vec<(f64, f64, f64)> = comparison
                .as_ref()
                .map(|(_, rows)| {
                    rows.iter()
                        .map(|r| (r.frequency_hz, r.amplitude_m, r.reference_power_w))
                        .collect()
                })
                .unwrap_or_default();
            let (drows, ratios) = super::versus_dem::run(
                &plan,
                &|f, x| model.power_w(f, x),
                &|f, x| refs.iter().find(|r| r.0 == f && r.1 == x).map(|r| r.2),
                None,
            )?;
            let dem_s = dem_clock.seconds();
            let b = &plan.scene.box_.inner_size_m;
            rep.line(format!(
                "DEM container rig ({}): {} spheres in a {:.0} × {:.0} × {:.0} mm box, {} s shaking ({} s transient), {} points in {:.1} s",
                spec.scene,
                plan.scene.particles.count,
                b[0] * 1e3,
                b[1] * 1e3,
                b[2] * 1e3,
                plan.scene.shaking.duration_s,
                plan.scene.shaking.transient_s,
                drows.len(),
                dem_s
            ));
            if let Some(r) = drows.first() {
                if plan.background {
                    rep.num_pm(
                        "dem_background_power_w",
                        "DEM background (X = 1e-12 m), subtracted",
                        r.background_power_w,
                        r.background_uncertainty_w,
                        "W",
                    );
                }
            }
            rep.line("  f (Hz)  X (m)  Γ  P_DEM (W)  ± (W)  friction  P_modal (W)  modal/DEM  P_ref (W)  ledger closure");
            let mut arr = Vec::new();
            let mut crows = Vec::new();
            for r in &drows {
                let q = r.model_power_w / r.dem_power_w();
                rep.line(format!(
                    "  {:6.1}  {:8.1e}  {:6.3}  {:10.3e}  {:8.1e}  {:5.3}  {:10.3e}  {:7.3}  {}  {:8.1e}",
                    r.frequency_hz,
                    r.amplitude_m,
                    r.gamma,
                    r.dem_power_w(),
                    r.dem_power_uncertainty_w(),
                    r.dem.friction_fraction,
                    r.model_power_w,
                    q,
                    r.reference_power_w
                        .map(|p| format!("{p:9.2e}"))
                        .unwrap_or_else(|| "        -".into()),
                    r.dem.ledger_closure_rel_error
                ));
                arr.push(json!({
                    "frequency_hz": r.frequency_hz,
                    "amplitude_m": r.amplitude_m,
                    "gamma": num_value(r.gamma),
                    "dem_power_w": num_value(r.dem_power_w()),
                    "dem_power_uncertainty_w": num_value(r.dem_power_uncertainty_w()),
                    "dem_raw_power_w": num_value(r.dem.power_w),
                    "dem_background_power_w": num_value(r.background_power_w),
                    "from_reference_table": r.from_reference,
                    "dem_friction_fraction": num_value(r.dem.friction_fraction),
                    "dem_ceq_n_s_per_m": num_value(r.dem_ceq_n_s_per_m()),
                    "dem_ledger_closure_rel_error": num_value(r.dem.ledger_closure_rel_error),
                    "dem_rig_power_w": r.dem.rig_power_w.map(num_value),
                    "dem_run_time_s": num_value(r.dem.run_time_s),
                    "model_power_w": num_value(r.model_power_w),
                    "model_ceq_n_s_per_m": num_value(r.model_ceq_n_s_per_m()),
                    "model_over_dem": num_value(q),
                    "reference_power_w": r.reference_power_w.map(num_value),
                }));
                if r.dem_power_w() > 0.0 {
                    dem_points.push((r.frequency_hz, r.dem_ceq_n_s_per_m(), r.amplitude_m));
                }
                crows.push(ComparisonRow {
                    frequency_hz: r.frequency_hz,
                    amplitude_m: r.amplitude_m,
                    reference_power_w: r.dem_power_w(),
                    friction_fraction: r.dem.friction_fraction,
                    model_power_w: r.model_power_w,
                    model_constant_power_w: f64::NAN,
                    // the reference table's low-amplitude rows (or Γ ≤ 0.3 for other points),
                    // where the DEM resolves the power (P > 2σ)
                    low_amplitude: (r.from_reference
                        || (sc.compare.is_none() && r.gamma <= LOW_AMPLITUDE_GAMMA))
                        && r.dem_power_w() > 2.0 * r.dem_power_uncertainty_w(),
                });
            }
            rep.json("dem", Value::Array(arr));
            rep.num("dem_run_time_s", "DEM sweep run time", dem_s, "s");
            let factor = sc
                .compare
                .as_ref()
                .map(|c| c.agreement_factor)
                .unwrap_or(2.0);
            let band = agreement_band(&crows, factor);
            let runs: Vec<String> = band
                .runs_hz
                .iter()
                .map(|&(a, b)| {
                    if a == b {
                        format!("{a} Hz")
                    } else {
                        format!("{a}–{b} Hz")
                    }
                })
                .collect();
            let unresolved: Vec<String> = drows
                .iter()
                .filter(|r| r.dem_power_w() <= 2.0 * r.dem_power_uncertainty_w())
                .map(|r| format!("{} Hz/{:.0e} m", r.frequency_hz, r.amplitude_m))
                .collect();
            if !unresolved.is_empty() {
                rep.line(format!(
                    "DEM power not resolved (P ≤ 2σ of the energy slope and background) at {}",
                    unresolved.join(", ")
                ));
            }
            let desc = if runs.is_empty() {
                format!("modal model nowhere within ×{factor} of the DEM on the resolved low-amplitude points")
            } else {
                format!(
                    "modal model within ×{factor} of the DEM (background-corrected) on the reference's resolved low-amplitude points at {}; not at {:?} Hz",
                    runs.join(", "),
                    band.disagreeing_hz
                )
            };
            rep.line(desc.clone());
            rep.json("dem_agreement", Value::String(desc));
            rep.json(
                "dem_agreement_runs_hz",
                json!(band.runs_hz.iter().map(|r| [r.0, r.1]).collect::<Vec<_>>()),
            );
            if !ratios.is_empty() {
                rep.line("DEM amplitude independence (Table 4.1): f (Hz)  X_low → X_high  C_eq ratio DEM ± , thesis measured, modal");
                let mut ra = Vec::new();
                for q in &ratios {
                    rep.line(format!(
                        "  {:6.1}  {:.0e} → {:.0e}  {:6.3} ± {:5.3}  {}  1.000",
                        q.frequency_hz,
                        q.x_low_m,
                        q.x_high_m,
                        q.dem_ratio,
                        q.dem_ratio_uncertainty,
                        q.measured_ratio
                            .map(|m| format!("{m:5.2}"))
                            .unwrap_or_else(|| "    -".into())
                    ));
                    ra.push(json!({
                        "frequency_hz": q.frequency_hz,
                        "x_low_m": q.x_low_m,
                        "x_high_m": q.x_high_m,
                        "dem_ceq_ratio": num_value(q.dem_ratio),
                        "dem_ceq_ratio_uncertainty": num_value(q.dem_ratio_uncertainty),
                        "measured_ceq_ratio": q.measured_ratio.map(num_value),
                        "model_ceq_ratio": 1.0,
                    }));
                }
                rep.json("dem_amplitude_ratios", Value::Array(ra));
            }
        }
        if let Some(d) = &out_dir {
            let p = d.join("lowamp_ceq.csv");
            crate::io::write_atomic(&p, csv.as_bytes())?;
            rep.text("ceq_csv", "C_eq table written to", p.display().to_string());
        }
        if opts.plot_dir.is_some() {
            self.plots(
                opts,
                &model,
                &constant,
                &rows
                    .iter()
                    .map(|r| (r.f, r.ceq, r.ceq_c))
                    .collect::<Vec<_>>(),
                comparison.as_ref().map(|c| &c.1),
                &dem_points,
            )?;
        }
        rep.num("run_time_s", "run time", clock.seconds(), "s");
        Ok(rep)
    }

    fn plots(
        &self,
        opts: &RunOptions,
        model: &ModalModel<EquivalentSolid<&(dyn Viscoelastic + Send + Sync)>>,
        _constant: &ModalModel<EquivalentSolid<ConstantMaterial>>,
        ceq: &[(f64, f64, f64)],
        comparison: Option<&Vec<ComparisonRow>>,
        dem_points: &[(f64, f64, f64)],
    ) -> Result<()> {
        let fref = self.modal_options.reference_frequency_hz;
        // Figure 4.8: C_eq vs frequency.
        if let Some(p) = opts.plot_path("lowamp_ceq") {
            let mut series = vec![
                Series::line(
                    "modal model, frequency-dependent material",
                    ceq.iter().map(|r| (r.0, r.1)).collect(),
                ),
                Series::line(
                    format!("modal model, material frozen at {fref} Hz"),
                    ceq.iter().map(|r| (r.0, r.2)).collect(),
                ),
            ];
            if let Some(rows) = comparison {
                let label = self
                    .scene
                    .compare
                    .as_ref()
                    .map(|c| c.label.clone())
                    .unwrap_or_default();
                series.push(Series::points(
                    format!("{label} (low amplitude)"),
                    rows.iter()
                        .filter(|r| r.low_amplitude)
                        .map(|r| {
                            (
                                r.frequency_hz,
                                ceq_from_power(r.reference_power_w, r.frequency_hz, r.amplitude_m),
                            )
                        })
                        .collect(),
                ));
            }
            if !dem_points.is_empty() {
                series.push(Series::points(
                    "grainrig DEM container rig",
                    dem_points.iter().map(|r| (r.0, r.1)).collect(),
                ));
            }
            plot::xy(
                &p,
                &Chart {
                    title: "Equivalent damping (Figure 4.8)".into(),
                    x_label: "frequency (Hz)".into(),
                    y_label: "C_eq (N·s/m)".into(),
                    log_x: false,
                    log_y: true,
                },
                &series,
            )?;
        }
        // Figure 4.1: pressure vs depth.
        if let Some(p) = opts.plot_path("lowamp_pressure_depth") {
            let s = self.section.shape_factor_per_m();
            let rho = self.inputs.grain.density_kg_m3 * self.inputs.packing.packing_fraction;
            let g = self.scene.pressure.gravity_m_s2;
            let dmax = self
                .scene
                .pressure
                .plot_depth_m
                .unwrap_or((5.0 / (0.7 * s)).max(2.0 * self.scene.cavity.fill_depth_m));
            let depths: Vec<f64> = (0..=200).map(|i| dmax * i as f64 / 200.0).collect();
            let mut series = vec![Series::line(
                "hydrostatic (eq 4-9)",
                depths
                    .iter()
                    .map(|&h| {
                        (
                            h * 1e3,
                            PressureModel::Hydrostatic.pressure_pa(rho, g, &self.section, h),
                        )
                    })
                    .collect(),
            )];
            let mut krs = vec![0.3, 0.5, 0.7, 0.9];
            if let PressureModel::Janssen { redirection_factor } = self.pressure_model {
                if !krs.iter().any(|k| (k - redirection_factor).abs() < 1e-9) {
                    krs.push(redirection_factor);
                }
            }
            for kr in krs {
                let m = PressureModel::Janssen {
                    redirection_factor: kr,
                };
                series.push(Series::line(
                    format!("Janssen K_r = {kr} (eq 4-6)"),
                    depths
                        .iter()
                        .map(|&h| (h * 1e3, m.pressure_pa(rho, g, &self.section, h)))
                        .collect(),
                ));
            }
            plot::xy(
                &p,
                &Chart {
                    title: format!("Confining pressure vs depth (Figure 4.1), S = {s:.2} 1/m"),
                    x_label: "depth (mm)".into(),
                    y_label: "pressure (Pa)".into(),
                    log_x: false,
                    log_y: false,
                },
                &series,
            )?;
        }
        // Figure 4.2: natural-frequency ratio vs frequency.
        if let Some(p) = opts.plot_path("lowamp_frequency_ratio") {
            let e_ref = model.reference_modulus_pa();
            let pts: Vec<(f64, f64)> = ceq
                .iter()
                .map(|r| (r.0, (model.solid().storage_modulus_pa(r.0) / e_ref).sqrt()))
                .collect();
            plot::xy(
                &p,
                &Chart {
                    title: format!(
                        "f_n / f_n({fref} Hz) = √(E_eff(f)/E_eff({fref} Hz)) (Figure 4.2)"
                    ),
                    x_label: "frequency (Hz)".into(),
                    y_label: "natural-frequency ratio".into(),
                    log_x: false,
                    log_y: false,
                },
                &[Series::line("eq 4-10", pts)],
            )?;
        }
        Ok(())
    }
}

/// The temperature (°C, within ±40 °C of `around_c`) at which `model` has storage modulus
/// `target_pa` at `frequency_hz`, by bisection on ln E'; `None` if not bracketed.
pub fn temperature_for_modulus(
    model: &crate::material::model::MaterialModel,
    around_c: f64,
    frequency_hz: f64,
    target_pa: f64,
) -> Option<f64> {
    use crate::material::tts::celsius_to_kelvin;
    let g = |t_c: f64| -> Option<f64> {
        let e = model
            .query(celsius_to_kelvin(t_c), frequency_hz)
            .ok()?
            .storage_modulus_pa;
        (e > 0.0).then(|| (e / target_pa).ln())
    };
    let (mut a, mut b) = (around_c - 40.0, around_c + 40.0);
    let (mut ga, gb) = (g(a)?, g(b)?);
    if ga * gb > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let gm = g(m)?;
        if gm == 0.0 || (b - a) < 1e-10 {
            return Some(m);
        }
        if (gm > 0.0) == (ga > 0.0) {
            a = m;
            ga = gm;
        } else {
            b = m;
        }
    }
    Some(0.5 * (a + b))
}

/// Run a `lowamp` scene from its file and text (the `run_file` dispatch arm).
pub fn run(path: &Path, text: &str, opts: &RunOptions) -> Result<Report> {
    LowampStudy::from_text(path, text)?.run(opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(f: f64, model: f64, reference: f64) -> ComparisonRow {
        ComparisonRow {
            frequency_hz: f,
            amplitude_m: 1e-6,
            reference_power_w: reference,
            friction_fraction: 0.0,
            model_power_w: model,
            model_constant_power_w: model,
            low_amplitude: true,
        }
    }

    #[test]
    fn agreement_band_picks_longest_run() {
        let rows = vec![
            row(100.0, 5.0, 1.0), // ×5: disagrees
            row(150.0, 1.5, 1.0),
            row(200.0, 0.6, 1.0),
            row(200.0, 0.7, 1.0),
            row(300.0, 1.9, 1.0),
            row(400.0, 0.3, 1.0), // disagrees
            row(500.0, 1.0, 1.0),
        ];
        let b = agreement_band(&rows, 2.0);
        assert_eq!(b.band_hz, Some((150.0, 300.0)));
        assert_eq!(b.runs_hz, vec![(150.0, 300.0), (500.0, 500.0)]);
        assert_eq!(b.disagreeing_hz, vec![100.0, 400.0]);
        assert_eq!(b.agreeing_hz, vec![150.0, 200.0, 300.0, 500.0]);
    }

    #[test]
    fn line_lookup() {
        let t = "kind = \"lowamp\"\n[cavity]\nshape = \"box\"\n[sweep]\nstart_hz = 5\n";
        assert_eq!(line_of(t, "sweep", "start_hz"), Some(5));
        assert_eq!(line_of(t, "cavity", "start_hz"), None);
        assert_eq!(line_of(t, "", "kind"), Some(1));
    }
}
