//! Which contact law a container scene's bed is shaken with (`[contact_law]`): the thesis's
//! linear springs of Table 7.1 (the default), or — beyond the thesis, whose section 9.1
//! names the linear Kelvin–Voigt contact as its simplification — Hertz–Mindlin contacts
//! with the grain's E and ν ([`crate::contact::hertz_mindlin`]), or the Prony-series
//! viscoelastic Hertz contact ([`crate::contact::viscoelastic::PronyNormal`]) so that the
//! bed's damping follows the polymer's frequency dependence.
//!
//! # From the material to the laws (one pair type at drive frequency f)
//! - `hertz_mindlin`: E = E'(f_m) and η(f_m) of the material at `reference_frequency_hz`
//!   when given, else at the drive frequency (f_m = f). E* and G* per pair type (another
//!   grain, or a rigid wall; eq 5-5, 5-16). Damping: ζ_n = η/2 — the contact-resonance rule
//!   (eq 6-25, 6-27) behind Table 7.1's ζ_n = 0.2 for η = 0.4 — on the Hertz tangent
//!   stiffness, and ζ_s = ζ_n √(k_t/k_n) = ζ_n √(2(1 − ν)/(2 − ν)) (eq 6-28 with eq 5-17).
//! - `prony_hertz`: the normal force is the hereditary integral of the material's Prony
//!   series at the scene's temperature (eq 3-1, 3-15, 5-4), which carries its own loss at
//!   every frequency; no normal dashpot. The tangential spring is Mindlin's with
//!   G = E'(f)/(2(1 + ν)) at the drive frequency and ζ_s from η(f) as above (the shear
//!   loss as Kelvin–Voigt at the drive frequency: the Prony law is a normal law).
//! - Mixed beds (`[particles.second]`): `hertz_mindlin` needs `[contact_law.second_material]`
//!   and gives unlike pairs E* and G* of both (eq 5-5, 5-16). `prony_hertz` without it is one
//!   polymer in two sizes (one series, R* and m* per pair); with it, two polymers: each
//!   species' own series against its like and the walls, the unlike pairs' contact series
//!   the two in series ([`crate::material::prony::in_series`], exact, the arms of both; a DEM
//!   contact holds at most [`crate::contact::viscoelastic::DEM_MAX_ARMS`]), G* of both.
//! - Friction coefficients: the scene's `particle_particle` and `particle_wall` values;
//!   the tension policy: `contact_model.normal_tension`.
//!
//! The bed is packed with the scene's linear contacts (the shipped beds) and shaken with
//! the chosen law: every touching contact starts in the law's settled state (a Prony
//! contact fully relaxed at its overlap), the linear shear history is dropped, and the bed
//! re-settles into the new law's overlaps inside the transient (the steady-state check
//! says whether it has).
//!
//! Scene (`kind = "container"`):
//! ```toml
//! [contact_law]
//! kind = "prony_hertz"              # "linear" (default), "hertz_mindlin", "prony_hertz"
//! poisson_ratio = 0.4               # section 5.2.1
//! [contact_law.material]            # any [material] spec with a Prony series for prony_hertz
//! model = "prony"
//! prony = "../fixtures/material/prony_table_3_1_20c.csv"
//! e0_pa = 3.3025169664537544e9
//! reference_temperature_c = 20.0
//! temperature_c = 20.0
//! ```
//!
//! Left out: per-contact temperature, the linear law's shear history carried into the
//! other laws, walls of finite stiffness.

use super::contact_props::ResolvedMaterial;
use crate::contact::{Grain, HertzMindlinLaw, PronyHertzLaw, PronyNormal, TensionMode};
use crate::dem::params::PairParams;
use crate::error::{Error, Result};
use crate::material::prony::PronySeries;
use serde::{Deserialize, Serialize};

/// The contact law family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// The thesis's linear spring–dashpot and Coulomb shear spring (Table 7.1 values).
    #[default]
    Linear,
    /// Hertz normal × Mindlin tangential with the grain's E', η and ν.
    HertzMindlin,
    /// Prony-series viscoelastic Hertz normal × Mindlin tangential.
    PronyHertz,
}

impl LawKind {
    /// The name as written in scenes.
    pub fn name(&self) -> &'static str {
        match self {
            LawKind::Linear => "linear",
            LawKind::HertzMindlin => "hertz_mindlin",
            LawKind::PronyHertz => "prony_hertz",
        }
    }
}

fn default_poisson() -> f64 {
    0.4
}

/// `[contact_law]` of a container scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactLawSpec {
    /// The law.
    #[serde(default)]
    pub kind: LawKind,
    /// The grain's Poisson ratio (default 0.4, section 5.2.1).
    #[serde(default = "default_poisson")]
    pub poisson_ratio: f64,
    /// Where a `hertz_mindlin` grain takes E' and η, Hz (default: each drive frequency).
    #[serde(default)]
    pub reference_frequency_hz: Option<f64>,
    /// The material, as a `[material]` section (read by the scene layer); not needed for
    /// `linear`.
    #[serde(default)]
    pub material: Option<toml::Table>,
    /// The material built from `material` (set by the scene layer before the rig runs).
    #[serde(skip)]
    pub resolved: Option<ResolvedMaterial>,
    /// A mixed bed's second species' material, as `material` (needed by `hertz_mindlin`;
    /// for `prony_hertz` a second polymer, left out for one polymer in two sizes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second_material: Option<toml::Table>,
    /// Its Poisson ratio (default `poisson_ratio`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second_poisson_ratio: Option<f64>,
    /// The material built from `second_material`.
    #[serde(skip)]
    pub second_resolved: Option<ResolvedMaterial>,
}

/// What one operating point's contacts were (reported beside its result).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LawPoint {
    /// `hertz_mindlin` or `prony_hertz`.
    pub kind: &'static str,
    /// Frequency the material's E' and η were taken at, Hz.
    pub material_frequency_hz: f64,
    /// E' there, Pa (the Hertz modulus; the Mindlin shear modulus's source).
    pub storage_modulus_pa: f64,
    /// η there.
    pub loss_factor: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Normal damping ratio ζ_n on the Hertz tangent stiffness (0 for the Prony law).
    pub normal_damping_ratio: f64,
    /// Shear damping ratio ζ_s.
    pub shear_damping_ratio: f64,
    /// Prony terms (Prony law only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prony_terms: Option<usize>,
    /// E_∞ of the series, Pa (Prony law only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relaxed_modulus_pa: Option<f64>,
    /// A mixed bed's second grain: E' there, Pa.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_storage_modulus_pa: Option<f64>,
    /// Its η.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_loss_factor: Option<f64>,
    /// Its Prony terms (a mixed Prony bed of two polymers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_prony_terms: Option<usize>,
    /// The unlike pairs' contact series' terms (the two series in series, eq 5-5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unlike_prony_terms: Option<usize>,
}

/// The laws of one operating point.
#[derive(Debug, Clone)]
pub enum Laws {
    /// Hertz–Mindlin (particle–particle, particle–wall).
    HertzMindlin(HertzMindlinLaw, HertzMindlinLaw),
    /// Prony–Hertz (particle–particle, particle–wall).
    PronyHertz(Box<(PronyHertzLaw, PronyHertzLaw)>),
    /// Hertz–Mindlin per species pair of a mixed bed (particle–particle, particle–wall).
    MixedHertz(Box<(MixedHertz, MixedHertz)>),
    /// Prony–Hertz per species pair of a mixed bed (one polymer in two sizes, or two).
    MixedProny(Box<(MixedProny, MixedProny)>),
}

/// A mixed bed's Prony–Hertz law table (one polymer: every part has the same series, the
/// pairs differ in R*, m* and friction; two polymers: each species' own series, the unlike
/// pairs' the two in series).
pub type MixedProny =
    crate::contact::mixed::MixedLaw<crate::contact::PronyNormal, crate::contact::MindlinCoulomb>;

/// A mixed bed's Hertz–Mindlin law table.
pub type MixedHertz =
    crate::contact::mixed::MixedLaw<crate::contact::HertzNormal, crate::contact::MindlinCoulomb>;

/// The grain of material `mat` at `f_m` Hz with Poisson ratio `nu` (module docs), and E', η.
fn grain_at(mat: &ResolvedMaterial, nu: f64, f_m: f64) -> Result<(Grain, f64, f64)> {
    let response = mat.0.response.as_ref();
    let e = response.storage_modulus_at_hz(f_m);
    let eta = response.loss_factor_at_hz(f_m);
    if !(e.is_finite() && e > 0.0 && eta.is_finite() && eta >= 0.0) {
        return Err(Error::Invalid(format!(
            "contact_law: the material gives E'({f_m} Hz) = {e} Pa, η = {eta}: need a positive \
             modulus and a non-negative loss factor"
        )));
    }
    let ratio = crate::contact::mindlin::shear_to_normal_stiffness_ratio(nu);
    let zeta_n = 0.5 * eta;
    let zeta_s = crate::contact::damping::shear_damping_ratio(zeta_n, ratio, 1.0);
    let grain = Grain {
        youngs_modulus_pa: e,
        poisson_ratio: nu,
        normal_damping_ratio: zeta_n,
        shear_damping_ratio: zeta_s,
    };
    Ok((grain, e, eta))
}

/// The Prony–Hertz law of one pair type from a material's `series` — `(wall, μ)` → the law
/// against a wall or another sphere of the polymer, with friction μ.
fn prony_laws(
    series: PronySeries,
    nu: f64,
    grain: &Grain,
) -> impl Fn(bool, f64) -> Result<PronyHertzLaw> {
    let grain = *grain;
    move |wall: bool, mu: f64| -> Result<PronyHertzLaw> {
        Ok(crate::contact::Composite {
            normal: PronyNormal::new(&series, nu, wall)?,
            tangential: grain.mindlin(wall, mu),
        })
    }
}

/// The point's report of the (first) material's series: no normal dashpot, its terms and E_∞.
fn report_series(point: &mut LawPoint, series: &PronySeries) {
    point.normal_damping_ratio = 0.0;
    point.prony_terms = Some(series.len());
    point.relaxed_modulus_pa = Some(series.e_inf());
}

/// The laws a point at `frequency_hz` is shaken with, or `None` for the linear law. A mixed
/// bed gives `second_mu`: its second species' friction coefficients (like pairs, walls).
pub fn laws_at(
    spec: &ContactLawSpec,
    pp: &PairParams,
    pw: &PairParams,
    tension: TensionMode,
    frequency_hz: f64,
    second_mu: Option<(f64, f64)>,
) -> Result<Option<(Laws, LawPoint)>> {
    if spec.kind == LawKind::Linear {
        return Ok(None);
    }
    let mat = spec.resolved.as_ref().ok_or_else(|| {
        Error::Invalid(format!(
            "contact_law: a {} law needs [contact_law.material]",
            spec.kind.name()
        ))
    })?;
    let nu = spec.poisson_ratio;
    let f_m = match spec.kind {
        LawKind::HertzMindlin => spec.reference_frequency_hz.unwrap_or(frequency_hz),
        _ => frequency_hz,
    };
    let (grain, e, eta) = grain_at(mat, nu, f_m)?;
    let (zeta_n, zeta_s) = (grain.normal_damping_ratio, grain.shear_damping_ratio);
    let mut point = LawPoint {
        kind: spec.kind.name(),
        material_frequency_hz: f_m,
        storage_modulus_pa: e,
        loss_factor: eta,
        poisson_ratio: nu,
        normal_damping_ratio: zeta_n,
        shear_damping_ratio: zeta_s,
        prony_terms: None,
        relaxed_modulus_pa: None,
        second_storage_modulus_pa: None,
        second_loss_factor: None,
        second_prony_terms: None,
        unlike_prony_terms: None,
    };
    let (mu_pp, mu_pw) = (pp.friction_coefficient, pw.friction_coefficient);
    if let (Some((mu_pp1, mu_pw1)), LawKind::PronyHertz) = (second_mu, spec.kind) {
        // R* and m* from each contact's two bodies (eq 5-6, 6-23), the mean friction for
        // unlike pairs. One polymer in two sizes: the same series for every pair. Two
        // polymers: each species' own series against its like and the walls, the unlike
        // pairs' contact series of the two in series (eq 5-5 by the correspondence
        // principle, `material::prony::in_series`).
        let s0 = mat.0.prony_series("contact_law.material")?;
        report_series(&mut point, &s0);
        let part = prony_laws(s0.clone(), nu, &grain);
        let (unlike, like1, wall1) = match spec.second_resolved.as_ref() {
            None => (
                part(false, 0.5 * (mu_pp + mu_pp1))?,
                part(false, mu_pp1)?,
                part(true, mu_pw1)?,
            ),
            Some(mat1) => {
                let nu1 = spec.second_poisson_ratio.unwrap_or(nu);
                let (g1, e1, eta1) = grain_at(mat1, nu1, f_m)?;
                let s1 = mat1.0.prony_series("contact_law.second_material")?;
                point.second_storage_modulus_pa = Some(e1);
                point.second_loss_factor = Some(eta1);
                point.second_prony_terms = Some(s1.len());
                let e_star = crate::material::prony::in_series(&[
                    (&s0, 1.0 - nu * nu),
                    (&s1, 1.0 - nu1 * nu1),
                ])?;
                point.unlike_prony_terms = Some(e_star.len());
                let normal = PronyNormal::of_contact_series(&e_star).map_err(|e| {
                    Error::Invalid(format!(
                        "contact_law: the unlike pairs' contact series of [contact_law.material] \
                         ({} terms) and [contact_law.second_material] ({} terms): {e}",
                        s0.len(),
                        s1.len()
                    ))
                })?;
                let unlike = crate::contact::Composite {
                    normal,
                    tangential: grain.mindlin_with(&g1, 0.5 * (mu_pp + mu_pp1)),
                };
                let part1 = prony_laws(s1, nu1, &g1);
                (unlike, part1(false, mu_pp1)?, part1(true, mu_pw1)?)
            }
        };
        let pp = crate::contact::mixed::Mixed {
            laws: [part(false, mu_pp)?, unlike, like1],
            table: crate::contact::mixed::Table::Pairs,
        };
        let pw = crate::contact::mixed::Mixed {
            laws: [part(true, mu_pw)?, wall1, wall1],
            table: crate::contact::mixed::Table::Walls,
        };
        return Ok(Some((
            Laws::MixedProny(Box::new((pp.law(), pw.law()))),
            point,
        )));
    }
    if let Some((mu_pp1, mu_pw1)) = second_mu {
        if spec.kind != LawKind::HertzMindlin {
            return Err(Error::Invalid(format!(
                "contact_law: a mixed bed runs the linear, hertz_mindlin or prony_hertz law, not {}",
                spec.kind.name()
            )));
        }
        let mat1 = spec.second_resolved.as_ref().ok_or_else(|| {
            Error::Invalid(
                "contact_law: a mixed bed's hertz_mindlin law needs [contact_law.second_material]"
                    .into(),
            )
        })?;
        let nu1 = spec.second_poisson_ratio.unwrap_or(nu);
        let (g1, e1, eta1) = grain_at(mat1, nu1, f_m)?;
        point.second_storage_modulus_pa = Some(e1);
        point.second_loss_factor = Some(eta1);
        let pp = crate::contact::mixed::Mixed {
            laws: [
                grain.hertz_mindlin(false, mu_pp, tension),
                grain.hertz_mindlin_with(&g1, 0.5 * (mu_pp + mu_pp1), tension),
                g1.hertz_mindlin(false, mu_pp1, tension),
            ],
            table: crate::contact::mixed::Table::Pairs,
        };
        let pw = crate::contact::mixed::Mixed {
            laws: [
                grain.hertz_mindlin(true, mu_pw, tension),
                g1.hertz_mindlin(true, mu_pw1, tension),
                g1.hertz_mindlin(true, mu_pw1, tension),
            ],
            table: crate::contact::mixed::Table::Walls,
        };
        return Ok(Some((
            Laws::MixedHertz(Box::new((pp.law(), pw.law()))),
            point,
        )));
    }
    let laws = match spec.kind {
        LawKind::HertzMindlin => Laws::HertzMindlin(
            grain.hertz_mindlin(false, mu_pp, tension),
            grain.hertz_mindlin(true, mu_pw, tension),
        ),
        _ => {
            let series = mat.0.prony_series("contact_law.material")?;
            report_series(&mut point, &series);
            let law = prony_laws(series, nu, &grain);
            Laws::PronyHertz(Box::new((law(false, mu_pp)?, law(true, mu_pw)?)))
        }
    };
    Ok(Some((laws, point)))
}

#[cfg(test)]
mod tests {
    #[test]
    fn shear_damping_ratio_follows_eq_6_28_with_eq_5_17() {
        // ζ_s = ζ_n √(k_s/k_n), k_s/k_n = 2(1 − ν)/(2 − ν) = 0.75 at ν = 0.4 (by hand):
        // ζ_s = 0.2 · √0.75 = 0.17320508075688773.
        let r = crate::contact::mindlin::shear_to_normal_stiffness_ratio(0.4);
        let z = crate::contact::damping::shear_damping_ratio(0.2, r, 1.0);
        assert!((z - 0.17320508075688773).abs() < 1e-15, "{z}");
    }
}
