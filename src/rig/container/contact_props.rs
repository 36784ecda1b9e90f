//! Variable contact properties (thesis section 6.2.3.1 and Figure 7.4 "variable"): the
//! particles' contact stiffness and dashpots taken from a viscoelastic material model as its
//! Kelvin–Voigt equivalent at each drive frequency, instead of the fixed values of Table 7.1.
//!
//! # The conversion (one contact type, at drive frequency f, ω = 2πf)
//! - Stiffness follows the storage modulus: k(f) = k_given · E'(f)/E'(f_ref), for the normal
//!   and the shear spring alike (the ratio k_s/k_n, i.e. Poisson's ratio 0.45, is held as the
//!   thesis holds it, section 6.2.3.1). `f_ref` is the frequency at which the scene's given
//!   stiffnesses hold (Table 7.1's came from the chapter-5 rig at 44 Hz, Table 5.4).
//! - The loss factor is the material's, η(f).
//! - The normal dashpot is either the Kelvin–Voigt equivalent at the drive frequency,
//!   c_n = k_n η/ω (eq 6-24; the loss factor of the spring–dashpot pair at ω is then η,
//!   eq 6-18), the default, or the one for a behaviour dominated by the contact resonance,
//!   c_n = η√(m_eff k_n) (eq 6-25, i.e. ζ_n = η/2, eq 6-27 — the rule behind Table 7.1's
//!   ζ_n = 0.2 for η = 0.4).
//! - The damping ratio the contact law takes is ζ_n = c_n/(2√(k_n m_eff)) (eq 6-22), with
//!   m_eff = m/2 for two equal spheres (eq 6-23) and the particle mass at a wall; the shear
//!   dashpot is c_s = c_n k_s/k_n (eq 6-26), hence ζ_s = ζ_n√(k_s/k_n) (eq 6-28).
//! - Friction coefficients are kept.
//!
//! The formulas themselves are [`crate::contact::damping`]'s; this file only composes them
//! per operating point. The settled bed is packed with the scene's given (fixed) properties
//! and shaken with the converted ones, so fixed and variable runs start from the same bed.
//! Likewise `[packing.contacts]` packs with stated properties and shakes with the scene's,
//! so a study varying μ, ζ or k shakes every point from one bed instead of packing one
//! bed per point.
//!
//! Scene (`kind = "container"`):
//! ```toml
//! [contact_properties]
//! reference_frequency_hz = 44.0       # where the given stiffnesses hold
//! damping = "drive_frequency"         # eq 6-24 (default) or "contact_resonance" (eq 6-25)
//! [contact_properties.material]       # any [material] spec (scene::material)
//! model = "prony"
//! prony = "../fixtures/material/prony_table_3_1_20c.csv"
//! e0_pa = 3.3025169664537544e9
//! reference_temperature_c = 20.0
//! temperature_c = 20.0
//! ```
//!
//! Left out: amplitude dependence of the contact stiffness (the contacts stay linear, as in
//! the thesis), a frequency other than the drive frequency for multi-tone drives.

use crate::contact::damping;
use crate::dem::params::PairParams;
use crate::error::{Error, Result};
use crate::material::props::Material;
use crate::material::Viscoelastic;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Which dashpot represents the loss factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KvDamping {
    /// c = kη/ω at the drive frequency (eq 6-24).
    #[default]
    DriveFrequency,
    /// c = η√(m_eff k), the contact resonance (eq 6-25; ζ = η/2, eq 6-27).
    ContactResonance,
}

/// The built material (filled in by the scene layer from `material`); compared by identity.
#[derive(Clone)]
pub struct ResolvedMaterial(pub Arc<Material>);

impl std::fmt::Debug for ResolvedMaterial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl PartialEq for ResolvedMaterial {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// `[contact_properties]` of a container scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactPropertiesSpec {
    /// Frequency at which the scene's given stiffnesses hold, Hz.
    pub reference_frequency_hz: f64,
    /// How the loss factor becomes a dashpot.
    #[serde(default)]
    pub damping: KvDamping,
    /// The material model, as a `[material]` section (read by the scene layer).
    pub material: toml::Table,
    /// The material built from `material` (set by the scene layer before the rig runs).
    #[serde(skip)]
    pub resolved: Option<ResolvedMaterial>,
}

/// The Kelvin–Voigt equivalent of one contact type at one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KvContact {
    /// Normal stiffness, N/m.
    pub normal_stiffness_n_per_m: f64,
    /// Shear stiffness, N/m.
    pub shear_stiffness_n_per_m: f64,
    /// Normal dashpot, N·s/m.
    pub normal_damping_n_s_per_m: f64,
    /// Normal damping ratio ζ_n (eq 6-22).
    pub normal_damping_ratio: f64,
    /// Shear damping ratio ζ_s (eq 6-28).
    pub shear_damping_ratio: f64,
}

/// The contact properties one operating point ran with (reported beside its result).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KvPoint {
    /// Drive frequency, Hz.
    pub frequency_hz: f64,
    /// E'(f)/E'(f_ref).
    pub modulus_ratio: f64,
    /// Material loss factor η(f).
    pub loss_factor: f64,
    /// Particle–particle contacts.
    pub particle_particle: KvContact,
    /// Particle–wall contacts.
    pub particle_wall: KvContact,
}

/// The Kelvin–Voigt equivalent of a contact whose given stiffnesses (`k_n_given`,
/// `k_s_given`) are scaled by `modulus_ratio`, with loss factor `eta` at angular frequency
/// `omega_rad_s`, effective mass `m_eff_kg` (eq 6-18, 6-22, 6-24..6-28; module doc).
pub fn kv_contact(
    k_n_given: f64,
    k_s_given: f64,
    modulus_ratio: f64,
    eta: f64,
    omega_rad_s: f64,
    m_eff_kg: f64,
    mode: KvDamping,
) -> KvContact {
    let k_n = k_n_given * modulus_ratio;
    let k_s = k_s_given * modulus_ratio;
    let c_n = match mode {
        KvDamping::DriveFrequency => damping::coefficient_at_frequency(eta, k_n, omega_rad_s),
        KvDamping::ContactResonance => damping::coefficient_at_resonance(eta, k_n, m_eff_kg),
    };
    let zeta_n = damping::damping_ratio(c_n, k_n, m_eff_kg);
    KvContact {
        normal_stiffness_n_per_m: k_n,
        shear_stiffness_n_per_m: k_s,
        normal_damping_n_s_per_m: c_n,
        normal_damping_ratio: zeta_n,
        shear_damping_ratio: if k_n > 0.0 {
            damping::shear_damping_ratio(zeta_n, k_s, k_n)
        } else {
            0.0
        },
    }
}

fn apply(base: &PairParams, kv: &KvContact) -> PairParams {
    PairParams {
        normal_stiffness_n_per_m: kv.normal_stiffness_n_per_m,
        shear_stiffness_n_per_m: kv.shear_stiffness_n_per_m,
        normal_damping_ratio: kv.normal_damping_ratio,
        shear_damping_ratio: kv.shear_damping_ratio,
        friction_coefficient: base.friction_coefficient,
    }
}

/// The equivalent properties at `frequency_hz` of contacts given as `pp`, `pw` (at
/// `spec.reference_frequency_hz`) for spheres of mass `particle_mass_kg`, from `material`.
pub fn at_frequency(
    spec: &ContactPropertiesSpec,
    material: &dyn Viscoelastic,
    pp: &PairParams,
    pw: &PairParams,
    particle_mass_kg: f64,
    frequency_hz: f64,
) -> Result<(PairParams, PairParams, KvPoint)> {
    let e_ref = material.storage_modulus_at_hz(spec.reference_frequency_hz);
    let e = material.storage_modulus_at_hz(frequency_hz);
    let eta = material.loss_factor_at_hz(frequency_hz);
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if !(ok(e_ref) && ok(e) && eta.is_finite() && eta >= 0.0) {
        return Err(Error::Invalid(format!(
            "contact_properties: the material gives E'({}) = {e_ref} Pa, E'({frequency_hz} Hz) \
             = {e} Pa, η = {eta}: need positive moduli and a non-negative loss factor",
            spec.reference_frequency_hz
        )));
    }
    let ratio = e / e_ref;
    let w = 2.0 * PI * frequency_hz;
    let m_pp = damping::effective_mass(particle_mass_kg, particle_mass_kg);
    let m_pw = damping::effective_mass(particle_mass_kg, f64::INFINITY);
    let kpp = kv_contact(
        pp.normal_stiffness_n_per_m,
        pp.shear_stiffness_n_per_m,
        ratio,
        eta,
        w,
        m_pp,
        spec.damping,
    );
    let kpw = kv_contact(
        pw.normal_stiffness_n_per_m,
        pw.shear_stiffness_n_per_m,
        ratio,
        eta,
        w,
        m_pw,
        spec.damping,
    );
    Ok((
        apply(pp, &kpp),
        apply(pw, &kpw),
        KvPoint {
            frequency_hz,
            modulus_ratio: ratio,
            loss_factor: eta,
            particle_particle: kpp,
            particle_wall: kpw,
        },
    ))
}

/// `[packing.contacts]`: the contact properties a bed is packed with when they differ from
/// those it is shaken with (both pair types, as `[particle_particle]` and `[particle_wall]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingContacts {
    /// Particle–particle contacts while packing.
    pub particle_particle: PairParams,
    /// Particle–wall contacts while packing.
    pub particle_wall: PairParams,
}

/// A bed, borrowed or changed, and the Kelvin–Voigt properties it carries.
pub type ShakingBed<'a> = (
    std::borrow::Cow<'a, crate::dem::packing::Bed>,
    Option<KvPoint>,
);

/// The bed a point of scene `s` is shaken from (the rig's one hook): the settled bed itself;
/// a copy carrying the scene's own contacts when it was packed with `[packing.contacts]`;
/// with `[contact_properties]`, a copy carrying their Kelvin–Voigt equivalent at
/// `frequency_hz`; and with `contact_stiffness_scale`, those contacts' stiffnesses scaled.
pub fn shaking_bed<'a>(
    s: &super::spec::ContainerScene,
    bed: &'a crate::dem::packing::Bed,
    frequency_hz: f64,
) -> Result<ShakingBed<'a>> {
    let (mut bed, kv) = shaking_contacts(s, bed, frequency_hz)?;
    if let Some(k) = s.contact_stiffness_scale.filter(|k| *k != 1.0) {
        let b = bed.to_mut();
        for p in [&mut b.spec.pp, &mut b.spec.pw] {
            p.normal_stiffness_n_per_m *= k;
            p.shear_stiffness_n_per_m *= k;
        }
    }
    Ok((bed, kv))
}

fn shaking_contacts<'a>(
    s: &super::spec::ContainerScene,
    bed: &'a crate::dem::packing::Bed,
    frequency_hz: f64,
) -> Result<ShakingBed<'a>> {
    let mut bed = std::borrow::Cow::Borrowed(bed);
    if s.packing.contacts.is_some() {
        let b = bed.to_mut();
        b.spec.pp = s.particle_particle;
        b.spec.pw = s.particle_wall;
    }
    let Some(spec) = s.contact_properties.as_ref() else {
        return Ok((bed, None));
    };
    let mat = spec.resolved.as_ref().ok_or_else(|| {
        Error::Invalid(
            "contact_properties: the material was not built (the scene layer builds it from \
             contact_properties.material)"
                .into(),
        )
    })?;
    let (pp, pw, kv) = at_frequency(
        spec,
        mat.0.response.as_ref(),
        &bed.spec.pp,
        &bed.spec.pw,
        bed.spec.mass_kg,
        frequency_hz,
    )?;
    let b = bed.to_mut();
    b.spec.pp = pp;
    b.spec.pw = pw;
    Ok((bed, Some(kv)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// E'(f) = 1e7 (1 + f/100) Pa, η(f) = 0.3 + 0.001 f: simple enough to evaluate by hand.
    struct Linear;
    impl Viscoelastic for Linear {
        fn storage_loss(&self, omega: f64) -> (f64, f64) {
            let f = omega / (2.0 * PI);
            let e = 1e7 * (1.0 + f / 100.0);
            (e, e * (0.3 + 0.001 * f))
        }
    }

    fn spec(mode: KvDamping) -> ContactPropertiesSpec {
        ContactPropertiesSpec {
            reference_frequency_hz: 44.0,
            damping: mode,
            material: toml::Table::new(),
            resolved: None,
        }
    }

    /// Reference values evaluated independently (fixtures/study/scripts/kv_equivalent.py,
    /// output fixtures/study/kv_equivalent.out) from eq 6-22..6-28 for Table 7.1 contacts
    /// (k_n = 6500, k_s = 4613 N/m particle–particle, 13000 / 9226 N/m at a wall, m = 2.11 g)
    /// at 50 Hz with E'(50)/E'(44) = 1.5/1.44 and η(50) = 0.35.
    #[test]
    fn eq_6_24_and_6_25_against_hand_evaluated_values() {
        let pp = PairParams::table_7_1_particle_particle();
        let pw = PairParams::table_7_1_particle_wall();
        let (a, b, kv) = at_frequency(
            &spec(KvDamping::DriveFrequency),
            &Linear,
            &pp,
            &pw,
            0.00211,
            50.0,
        )
        .unwrap();
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        assert!(close(kv.modulus_ratio, 1.0416666666666667), "{kv:?}");
        assert!(close(kv.loss_factor, 0.35), "{kv:?}");
        assert!(
            close(a.normal_stiffness_n_per_m, 6770.833333333334),
            "{a:?}"
        );
        assert!(close(a.shear_stiffness_n_per_m, 4805.208333333334), "{a:?}");
        assert!(
            close(
                kv.particle_particle.normal_damping_n_s_per_m,
                7.543281156959623
            ),
            "{kv:?}"
        );
        assert!(close(a.normal_damping_ratio, 1.411181934021498), "{a:?}");
        assert!(close(a.shear_damping_ratio, 1.1888253492768932), "{a:?}");
        // At a wall: twice the stiffness and twice the effective mass, the same ζ.
        assert!(
            close(b.normal_stiffness_n_per_m, 13541.666666666668),
            "{b:?}"
        );
        assert!(close(b.normal_damping_ratio, 1.411181934021498), "{b:?}");
        assert_eq!(a.friction_coefficient, 1.0);
        // Eq 6-18 closes the loop: the dashpot's loss factor at ω is the material's.
        let k = a.normal_stiffness_n_per_m;
        let c = kv.particle_particle.normal_damping_n_s_per_m;
        assert!(close(
            damping::loss_factor_kelvin_voigt(c, k, 2.0 * PI * 50.0),
            0.35
        ));
        // Eq 6-25 / 6-27: ζ_n = η/2 whatever the stiffness; ζ_s by eq 6-28.
        let (a, _, _) = at_frequency(
            &spec(KvDamping::ContactResonance),
            &Linear,
            &pp,
            &pw,
            0.00211,
            50.0,
        )
        .unwrap();
        assert!(close(a.normal_damping_ratio, 0.175), "{a:?}");
        assert!(close(a.shear_damping_ratio, 0.14742566575422653), "{a:?}");
    }

    #[test]
    fn table_7_1_damping_ratios_follow_eq_6_27_and_6_28_for_eta_0_4() {
        // Table 7.1: ζ_n = 0.200, ζ_s = 0.168 — eq 6-27 with η = 0.4 and eq 6-28.
        let c = kv_contact(
            6500.0,
            4613.0,
            1.0,
            0.4,
            1.0,
            0.001055,
            KvDamping::ContactResonance,
        );
        assert!((c.normal_damping_ratio - 0.2).abs() < 1e-12);
        assert!((c.shear_damping_ratio - 0.168).abs() < 5e-4, "{c:?}");
    }

    #[test]
    fn a_material_without_positive_modulus_is_an_error() {
        struct Zero;
        impl Viscoelastic for Zero {
            fn storage_loss(&self, _: f64) -> (f64, f64) {
                (0.0, 0.0)
            }
        }
        let pp = PairParams::table_7_1_particle_particle();
        let e = at_frequency(
            &spec(KvDamping::DriveFrequency),
            &Zero,
            &pp,
            &pp,
            0.002,
            50.0,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("contact_properties"), "{e}");
    }
}
