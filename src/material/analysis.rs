//! The whole DMTA → master curve → Prony chain with sensible defaults, as the CLI runs it
//! (thesis sections 3.3–3.4).
//!
//! [`analyse_master`]:
//! 1. artefacts within isotherms ([`artefacts::detect`] without a shift law);
//! 2. shifts fitted from the data on the remaining points ([`master::fit_shifts`]);
//! 3. artefacts across isotherms under those shifts, then the bad-channel rule;
//! 4. shifts refitted on the final set; C1, C2 fitted to them at T0 ([`master::fit_wlf`]);
//! 5. collapse quality (neighbour-overlap misfit and scatter about a smooth curve) for the
//!    fitted shifts, the fitted WLF and the given WLF side by side;
//! 6. the master curve at the reference temperature with the chosen shift law.
//!
//! [`fit_material`] adds the Prony fit at the reference temperature and returns a
//! [`MaterialModel`] ready for [`MaterialModel::query`].

use crate::error::Result;
use crate::material::artefacts::{self, ArtefactReport, ArtefactRule};
use crate::material::dmta::DmtaData;
use crate::material::fit::{self, AutoFit, FitData, PronyFit, PronyFitOptions};
use crate::material::master::{
    self, MasterCurve, OverlapMisfit, ShiftFit, ShiftFitOptions, WlfFit,
};
use crate::material::model::MaterialModel;
use crate::material::tts::{celsius_to_kelvin, kelvin_to_celsius, ShiftLaw, Wlf};
use serde::{Deserialize, Serialize};

/// Which horizontal shift law builds the master curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ShiftChoice {
    /// Per-isotherm shifts fitted from the data (interpolated in T).
    Fitted,
    /// WLF with C1, C2 fitted to those shifts.
    FittedWlf,
    /// WLF with the given constants (default: the thesis's C1 = 8.99, C2 = 97.30, −30 °C).
    GivenWlf,
}

/// Options of [`analyse_master`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MasterOptions {
    /// Reference temperature of the master curve (°C).
    pub reference_temperature_c: f64,
    /// Apply the vertical shift of eq 3-16.
    pub vertical_shift: bool,
    /// The given WLF law (compared, and used with [`ShiftChoice::GivenWlf`]).
    pub given_wlf: Wlf,
    /// T0 at which C1, C2 are fitted (°C); defaults to the given law's T0.
    pub wlf_fit_t0_c: f64,
    /// Law used to build the master curve.
    pub shift: ShiftChoice,
    /// Artefact rule.
    pub rule: ArtefactRule,
    /// Shift-fitting options (its `vertical_shift` is overridden by the field above).
    pub shift_fit: ShiftFitOptions,
    /// Half-width (decades) of the smoother used for the scatter measure.
    pub smooth_bandwidth_decades: f64,
}

impl Default for MasterOptions {
    fn default() -> Self {
        let w = Wlf::blue_elastomer();
        Self {
            reference_temperature_c: 20.0,
            vertical_shift: true,
            given_wlf: w,
            wlf_fit_t0_c: kelvin_to_celsius(w.t0_k),
            shift: ShiftChoice::Fitted,
            rule: ArtefactRule::default(),
            shift_fit: ShiftFitOptions::default(),
            smooth_bandwidth_decades: 0.5,
        }
    }
}

/// Collapse quality of one shift law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Collapse {
    /// Neighbour-overlap misfit.
    pub overlap: OverlapMisfit,
    /// RMS scatter of log10 E' about a smooth curve (decades).
    pub scatter_log10_storage: f64,
    /// RMS scatter of tan δ about a smooth curve.
    pub scatter_tan_delta: f64,
}

/// Outcome of [`analyse_master`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MasterAnalysis {
    /// Options used.
    pub options: MasterOptions,
    /// Artefacts found and excluded.
    pub artefacts: ArtefactReport,
    /// Shifts fitted from the data.
    pub shift_fit: ShiftFit,
    /// C1, C2 fitted to those shifts.
    pub wlf_fit: WlfFit,
    /// Collapse with the fitted per-isotherm shifts.
    pub collapse_fitted: Collapse,
    /// Collapse with the fitted WLF constants.
    pub collapse_fitted_wlf: Collapse,
    /// Collapse with the given WLF constants.
    pub collapse_given_wlf: Collapse,
    /// RMS of (fitted shifts − given WLF) after the best common offset (decades).
    pub given_wlf_rms_log10_shift: f64,
    /// True if every fitted shift decreases with temperature.
    pub shifts_monotone: bool,
    /// The shift law used for `curve`.
    pub law: ShiftLaw,
    /// The master curve at the reference temperature.
    pub curve: MasterCurve,
}

fn collapse(
    data: &DmtaData,
    excluded: &[bool],
    law: &ShiftLaw,
    opts: &MasterOptions,
) -> Result<Collapse> {
    let t_ref = celsius_to_kelvin(opts.reference_temperature_c);
    let overlap = master::overlap_misfit(data, excluded, law, t_ref, opts.vertical_shift)?;
    let c = MasterCurve::build(data, law, t_ref, opts.vertical_shift, excluded)?;
    let (s, t) = master::scatter_about_smooth(&c, opts.smooth_bandwidth_decades);
    Ok(Collapse {
        overlap,
        scatter_log10_storage: s,
        scatter_tan_delta: t,
    })
}

/// Run steps 1–6 of the module documentation.
pub fn analyse_master(data: &DmtaData, opts: &MasterOptions) -> Result<MasterAnalysis> {
    let t_ref = celsius_to_kelvin(opts.reference_temperature_c);
    let sf_opts = ShiftFitOptions {
        vertical_shift: opts.vertical_shift,
        fallback_wlf: opts.shift_fit.fallback_wlf.or(Some(opts.given_wlf)),
        ..opts.shift_fit
    };
    let first = artefacts::detect(data, &opts.rule, None, t_ref)?;
    let shifts0 = master::fit_shifts(data, &first.excluded, &sf_opts)?;
    let art = artefacts::detect(
        data,
        &opts.rule,
        Some(&ShiftLaw::Table(shifts0.table.clone())),
        t_ref,
    )?;
    let shift_fit = master::fit_shifts(data, &art.excluded, &sf_opts)?;
    let wlf_fit = master::fit_wlf(&shift_fit.table, celsius_to_kelvin(opts.wlf_fit_t0_c))?;
    let fitted = ShiftLaw::Table(shift_fit.table.clone());
    let fitted_wlf = ShiftLaw::Wlf(wlf_fit.wlf);
    let given = ShiftLaw::Wlf(opts.given_wlf);
    let collapse_fitted = collapse(data, &art.excluded, &fitted, opts)?;
    let collapse_fitted_wlf = collapse(data, &art.excluded, &fitted_wlf, opts)?;
    let collapse_given_wlf = collapse(data, &art.excluded, &given, opts)?;
    // Given WLF against the fitted shifts, best offset.
    let mut diffs = Vec::new();
    for (t, s) in shift_fit
        .table
        .temperatures_k
        .iter()
        .zip(&shift_fit.table.log10_shifts)
    {
        diffs.push(s - opts.given_wlf.log10_shift_t0(*t)?);
    }
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    let given_wlf_rms_log10_shift =
        (diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / diffs.len() as f64).sqrt();
    let shifts_monotone = shift_fit.pair_shifts.iter().all(|&d| d <= 0.0);
    let law = match opts.shift {
        ShiftChoice::Fitted => fitted,
        ShiftChoice::FittedWlf => fitted_wlf,
        ShiftChoice::GivenWlf => given,
    };
    let curve = MasterCurve::build(data, &law, t_ref, opts.vertical_shift, &art.excluded)?;
    Ok(MasterAnalysis {
        options: opts.clone(),
        artefacts: art,
        shift_fit,
        wlf_fit,
        collapse_fitted,
        collapse_fitted_wlf,
        collapse_given_wlf,
        given_wlf_rms_log10_shift,
        shifts_monotone,
        law,
        curve,
    })
}

/// How many Prony terms to fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum TermChoice {
    /// Exactly N terms.
    Fixed(usize),
    /// The fewest terms (≤ max) meeting both RMS targets.
    Auto {
        /// Target RMS log10 E' (decades).
        target_log10_storage: f64,
        /// Target RMS tan δ.
        target_tan_delta: f64,
        /// Most terms tried.
        max_terms: usize,
    },
}

/// A fitted material: analysis, Prony fit and the ready model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaterialFit {
    /// The master-curve analysis.
    pub analysis: MasterAnalysis,
    /// The Prony fit.
    pub fit: PronyFit,
    /// For automatic N: every N tried.
    pub auto: Option<AutoFit>,
    /// The model (Prony at the reference temperature + shift law).
    pub model: MaterialModel,
}

/// Analyse `data` and fit a Prony series at the reference temperature.
pub fn fit_material(
    data: &DmtaData,
    opts: &MasterOptions,
    terms: TermChoice,
    fit_opts: &PronyFitOptions,
) -> Result<MaterialFit> {
    let analysis = analyse_master(data, opts)?;
    let fd = FitData::from_master(&analysis.curve)?;
    let (fit, auto) = match terms {
        TermChoice::Fixed(n) => (
            fit::fit_prony(
                &fd,
                &PronyFitOptions {
                    terms: n,
                    ..fit_opts.clone()
                },
            )?,
            None,
        ),
        TermChoice::Auto {
            target_log10_storage,
            target_tan_delta,
            max_terms,
        } => {
            let a = fit::fit_prony_auto(
                &fd,
                fit_opts,
                target_log10_storage,
                target_tan_delta,
                max_terms,
            )?;
            (a.fit.clone(), Some(a))
        }
    };
    let model = MaterialModel {
        description: format!(
            "fitted to {} ({} points, {} excluded), {} Prony terms at {} °C, shift {:?}",
            data.source.display(),
            data.len(),
            analysis.artefacts.excluded_count(),
            fit.terms,
            opts.reference_temperature_c,
            opts.shift
        ),
        reference_temperature_c: opts.reference_temperature_c,
        vertical_shift: opts.vertical_shift,
        shift: analysis.law.clone(),
        prony: fit.series.clone(),
        valid_reduced_frequency_hz: analysis.curve.reduced_frequency_range_hz(),
        valid_temperature_c: {
            let (a, b) = data.temperature_range_k();
            Some((kelvin_to_celsius(a), kelvin_to_celsius(b)))
        },
        fit_rms_log10_storage: Some(fit.errors.rms_log10_storage),
        fit_rms_tan_delta: Some(fit.errors.rms_tan_delta),
    };
    Ok(MaterialFit {
        analysis,
        fit,
        auto,
        model,
    })
}
