//! Results checked before they are reported — the one place every scene kind's typed result
//! passes through on its way to the report ([`super::run`]):
//!
//! - **finite**: every number of the result (walked through its `Serialize` form, so a new
//!   field is checked without being listed here) must be finite, or the run fails naming the
//!   quantity by its dotted JSON path ([`non_finite`]). JSON has no NaN, so an unchecked NaN
//!   would be printed as `null` with exit 0;
//! - **physical bounds**: a finite answer outside what the physics allows gives a
//!   [`Warning`] in the report (table and JSON `warnings`) and a non-zero exit under
//!   `grainrig run --strict`. The bounds and their reasons are the constants below.
//!
//! The bounds are deliberately loose: they catch answers that are impossible (energy created
//! by a dissipative contact, a sphere pushed through itself, a ledger that does not close),
//! not answers that merely differ from the thesis.

use super::SceneResult;
use crate::error::{Error, Result};
use serde::Serialize;

/// Largest overlap of a contact as a fraction of the sphere's radius. Hertz theory (thesis
/// section 5.2.1, eq 5-4) assumes a contact radius a = √(Rδ) small against R; δ/R = 0.1 is
/// a/R ≈ 0.32, already beyond small strain. The drop at 2 m/s reaches δ/R ≈ 0.05.
pub const MAX_OVERLAP_FRACTION_OF_RADIUS: f64 = 0.1;

/// Largest relative closure residual of a DEM energy ledger over the shaking phase
/// (|W_walls − ΔE − W_dissipated| / W_dissipated, section 6.3's energy balance). A stable
/// step closes within about 1 %; a step near the critical one leaves tens of per cent.
pub const MAX_LEDGER_CLOSURE_REL: f64 = 0.05;

/// Largest relative closure of the drop test's ledger (|W_contact − ΔE_sphere| / ΔE_sphere):
/// one contact, one body, closes to 1e-7 at the bundled steps.
pub const MAX_DROP_CLOSURE_REL: f64 = 1e-3;

/// Resolution of a loss factor from a hysteresis loop (eq 3-31): a loop of an elastic
/// specimen measures η = 0 within this; a loss factor below −this means the loop ran the
/// wrong way (energy created over whole cycles).
pub const LOSS_FACTOR_RESOLUTION: f64 = 0.01;

/// Relative resolution of energies per cycle (of the largest one reported): an energy per
/// cycle below −this × the largest is energy created over whole cycles.
pub const ENERGY_RESOLUTION_REL: f64 = 1e-6;

/// A finite result outside its physical bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// The quantity (dotted JSON path of the result).
    pub quantity: String,
    /// Its value.
    pub value: f64,
    /// The bound it broke, in words.
    pub bound: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {} is outside its physical bound ({})",
            self.quantity,
            crate::report::fmt_num(self.value),
            self.bound
        )
    }
}

fn warn(out: &mut Vec<Warning>, quantity: impl Into<String>, value: f64, bound: impl Into<String>) {
    out.push(Warning {
        quantity: quantity.into(),
        value,
        bound: bound.into(),
    });
}

/// The dotted paths of every non-finite number in `value`'s serialised form (an array
/// element is `name.<i>`). Absent options are not numbers and are skipped.
pub fn non_finite<T: Serialize>(value: &T) -> Vec<String> {
    let mut out = Vec::new();
    match serde_value::to_value(value) {
        Ok(v) => walk("", &v, &mut out),
        Err(e) => out.push(format!("<unserialisable result: {e}>")),
    }
    out
}

fn walk(path: &str, v: &serde_value::Value, out: &mut Vec<String>) {
    use serde_value::Value as V;
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match v {
        V::F64(x) if !x.is_finite() => out.push(path.to_string()),
        V::F32(x) if !x.is_finite() => out.push(path.to_string()),
        V::Option(Some(x)) | V::Newtype(x) => walk(path, x, out),
        V::Seq(items) => {
            for (i, x) in items.iter().enumerate() {
                walk(&join(&i.to_string()), x, out);
            }
        }
        V::Map(m) => {
            for (k, x) in m {
                let key = match k {
                    V::String(s) => s.clone(),
                    other => format!("{other:?}"),
                };
                walk(&join(&key), x, out);
            }
        }
        _ => {}
    }
}

/// Fail if any number of `result` is not finite, naming every such quantity (at most ten).
pub fn require_finite<T: Serialize>(what: &str, result: &T) -> Result<()> {
    let bad = non_finite(result);
    if bad.is_empty() {
        return Ok(());
    }
    let shown: Vec<&str> = bad.iter().take(10).map(String::as_str).collect();
    let more = if bad.len() > shown.len() {
        format!(" and {} more", bad.len() - shown.len())
    } else {
        String::new()
    };
    Err(Error::Invalid(format!(
        "{what}: the result has no finite value for {}{more} (NaN or infinity: the run \
         diverged or a quantity is undefined; nothing is reported)",
        shown.join(", ")
    )))
}

/// Context a result does not carry but its bounds need.
#[derive(Debug, Clone, Copy, Default)]
pub struct Context {
    /// Radius of the drop test's sphere, m.
    pub sphere_radius_m: Option<f64>,
}

/// The physical bounds of a scene result (see the constants above).
pub fn bounds(result: &SceneResult, cx: &Context) -> Vec<Warning> {
    let mut w = Vec::new();
    match result {
        SceneResult::DropTest(r) => {
            if let Some(radius) = cx.sphere_radius_m {
                let frac = r.peak_overlap_m / radius;
                if frac > MAX_OVERLAP_FRACTION_OF_RADIUS {
                    warn(
                        &mut w,
                        "peak_overlap_m",
                        r.peak_overlap_m,
                        format!(
                            "overlap {:.3} of the radius {:.4} m, above {} (Hertz contact assumes \
                             small strain; the sphere would be crushed)",
                            frac, radius, MAX_OVERLAP_FRACTION_OF_RADIUS
                        ),
                    );
                }
            }
            if r.energy_ledger_closure > MAX_DROP_CLOSURE_REL {
                warn(
                    &mut w,
                    "energy_ledger_closure",
                    r.energy_ledger_closure,
                    format!("ledger closure within {MAX_DROP_CLOSURE_REL}"),
                );
            }
            if !(0.0..=1.0).contains(&r.coefficient_of_restitution) {
                warn(
                    &mut w,
                    "coefficient_of_restitution",
                    r.coefficient_of_restitution,
                    "0 ≤ e ≤ 1 for a dissipative contact",
                );
            }
            if r.contact_dissipated_j < 0.0 {
                warn(
                    &mut w,
                    "contact_dissipated_j",
                    r.contact_dissipated_j,
                    "a dissipative contact dissipates ≥ 0",
                );
            }
        }
        SceneResult::Container(r) => {
            let many = r.points.len() > 1;
            for (i, p) in r.points.iter().enumerate() {
                let name = |k: &str| {
                    if many {
                        format!("points.{i}.{k}")
                    } else {
                        k.to_string()
                    }
                };
                container_point(&mut w, &name, p);
            }
        }
        SceneResult::ParticleRig(r) => {
            if r.loss_factor < -LOSS_FACTOR_RESOLUTION {
                warn(
                    &mut w,
                    "loss_factor",
                    r.loss_factor,
                    format!(
                        "η ≥ 0 over whole cycles (within {LOSS_FACTOR_RESOLUTION}): a negative \
                         loss factor is energy created by the specimens"
                    ),
                );
            }
            if r.loss_factor_uncertainty > r.loss_factor.abs().max(LOSS_FACTOR_RESOLUTION) {
                warn(
                    &mut w,
                    "loss_factor_uncertainty",
                    r.loss_factor_uncertainty,
                    format!(
                        "the uncertainty exceeds the loss factor {} itself: the loop is not \
                         resolved (time step or sample rate too coarse for the stiffness)",
                        crate::report::fmt_num(r.loss_factor)
                    ),
                );
            }
            let e_ref = r.energy_per_cycle_j.abs();
            if r.energy_per_cycle_j < -ENERGY_RESOLUTION_REL * e_ref.max(f64::MIN_POSITIVE) {
                warn(
                    &mut w,
                    "energy_per_cycle_j",
                    r.energy_per_cycle_j,
                    "dissipated energy per cycle ≥ 0",
                );
            }
            if r.stiffness_per_particle_n_per_m <= 0.0 {
                warn(
                    &mut w,
                    "stiffness_per_particle_n_per_m",
                    r.stiffness_per_particle_n_per_m,
                    "a compressed specimen has positive stiffness",
                );
            }
        }
        SceneResult::SdofSlider(r) => {
            let e_max = r
                .loops
                .iter()
                .map(|l| l.energy_per_cycle_j.abs())
                .chain(r.map.iter().map(|m| m.energy_max_j.abs()))
                .fold(0.0, f64::max);
            let tol = ENERGY_RESOLUTION_REL * e_max;
            for (i, l) in r.loops.iter().enumerate() {
                if l.energy_per_cycle_j < -tol {
                    warn(
                        &mut w,
                        format!("loops.{i}.energy_per_cycle_j"),
                        l.energy_per_cycle_j,
                        "dissipated energy per cycle ≥ 0",
                    );
                }
                if l.loop_loss_factor < -LOSS_FACTOR_RESOLUTION {
                    warn(
                        &mut w,
                        format!("loops.{i}.loop_loss_factor"),
                        l.loop_loss_factor,
                        "η ≥ 0 over whole cycles",
                    );
                }
            }
            if let Some(m) = &r.map {
                if m.energy_min_j < -tol {
                    warn(
                        &mut w,
                        "map.energy_min_j",
                        m.energy_min_j,
                        "dissipated energy per cycle ≥ 0",
                    );
                }
            }
        }
        SceneResult::Lowamp(o) => {
            if let Some(d) = &o.dem {
                for (i, p) in d.points.iter().enumerate() {
                    if p.dem_ledger_closure_rel_error > MAX_LEDGER_CLOSURE_REL {
                        warn(
                            &mut w,
                            format!("dem.points.{i}.dem_ledger_closure_rel_error"),
                            p.dem_ledger_closure_rel_error,
                            format!("DEM ledger closure within {MAX_LEDGER_CLOSURE_REL}"),
                        );
                    }
                    if p.dem_raw_power_w < -2.0 * p.dem_power_w_uncertainty.abs() {
                        warn(
                            &mut w,
                            format!("dem.points.{i}.dem_raw_power_w"),
                            p.dem_raw_power_w,
                            "dissipated power ≥ 0 over whole cycles",
                        );
                    }
                }
            }
        }
    }
    w
}

fn container_point(
    w: &mut Vec<Warning>,
    name: &dyn Fn(&str) -> String,
    p: &crate::rig::container::PointResult,
) {
    if p.ledger_closure_rel_error > MAX_LEDGER_CLOSURE_REL {
        warn(
            w,
            name("ledger_closure_rel_error"),
            p.ledger_closure_rel_error,
            format!(
                "ledger closure within {MAX_LEDGER_CLOSURE_REL} (the time step {:.3e} s is too \
                 close to the stable limit or the run diverged; try a smaller time_step_s)",
                p.time_step_s
            ),
        );
    }
    if p.power_w < -2.0 * p.power_w_uncertainty.abs() {
        warn(
            w,
            name("power_w"),
            p.power_w,
            "dissipated power ≥ 0 over whole cycles",
        );
    }
    if p.dissipated_j < 0.0 {
        warn(
            w,
            name("dissipated_j"),
            p.dissipated_j,
            "dissipated energy ≥ 0",
        );
    }
    if let Some(h) = &p.halved_dt {
        if h.ledger_closure_rel_error > MAX_LEDGER_CLOSURE_REL {
            warn(
                w,
                name("halved_dt.ledger_closure_rel_error"),
                h.ledger_closure_rel_error,
                format!("ledger closure within {MAX_LEDGER_CLOSURE_REL}"),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Inner {
        a_w: f64,
        b: Option<f64>,
        c: Option<f64>,
    }
    #[derive(Serialize)]
    struct Outer {
        x_m: f64,
        inner: Inner,
        list: Vec<f64>,
    }

    /// NaN and infinities anywhere are named by their path; absent options are not numbers.
    #[test]
    fn names_every_non_finite_number() {
        let o = Outer {
            x_m: f64::NAN,
            inner: Inner {
                a_w: 1.0,
                b: None,
                c: Some(f64::INFINITY),
            },
            list: vec![0.0, f64::NEG_INFINITY],
        };
        assert_eq!(non_finite(&o), vec!["inner.c", "list.1", "x_m"]);
        let e = require_finite("scene s.toml", &o).unwrap_err().to_string();
        assert!(e.contains("x_m") && e.contains("inner.c"), "{e}");
        let ok = Inner {
            a_w: 2.0,
            b: None,
            c: Some(3.0),
        };
        assert!(non_finite(&ok).is_empty());
    }
}
