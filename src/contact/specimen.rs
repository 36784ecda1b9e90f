//! Axial stiffness of a bonded elastomer cylinder or tube with the shape-factor correction
//! (thesis section 5.5.1, eq 5-19): k = (EA/L)(1 + 2S²), S = loaded area of one face ÷
//! force-free (bulging) area. Used for the rig-validation specimens of Table 5.3.
//!
//! The thesis does not say which free area it used for its tubes (hollow cylinders), so the
//! convention is explicit: [`FreeArea::InnerAndOuter`] (both lateral surfaces bulge — the
//! literal reading of the definition, and our default) or [`FreeArea::OuterOnly`].
//! Left out: the bonded/unbonded (slip) distinction, bulk compressibility corrections.

use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Which lateral surfaces count as force-free in the shape factor S.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FreeArea {
    /// Outer and inner lateral surfaces of a tube (default).
    #[default]
    InnerAndOuter,
    /// Outer lateral surface only.
    OuterOnly,
}

/// A cylindrical (solid: inner diameter 0) or tubular specimen compressed between its faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Length (height) between the loaded faces (m).
    pub length_m: f64,
    /// Inner diameter (m); 0 for a solid cylinder.
    pub inner_diameter_m: f64,
    /// Outer diameter (m).
    pub outer_diameter_m: f64,
}

impl Cylinder {
    /// A specimen; lengths must be finite, L and D_o positive, 0 ≤ D_i < D_o.
    pub fn new(length_m: f64, inner_diameter_m: f64, outer_diameter_m: f64) -> Result<Self> {
        let fin =
            length_m.is_finite() && inner_diameter_m.is_finite() && outer_diameter_m.is_finite();
        if !fin || length_m <= 0.0 || inner_diameter_m < 0.0 || outer_diameter_m <= inner_diameter_m
        {
            return Err(Error::Invalid(format!(
                "cylinder specimen needs L > 0 and 0 ≤ inner < outer diameter \
                 (got L = {length_m} m, inner {inner_diameter_m} m, outer {outer_diameter_m} m)"
            )));
        }
        Ok(Self {
            length_m,
            inner_diameter_m,
            outer_diameter_m,
        })
    }

    /// Loaded area of one face, A = π(D_o² − D_i²)/4.
    pub fn loaded_area(&self) -> f64 {
        PI * (self.outer_diameter_m.powi(2) - self.inner_diameter_m.powi(2)) / 4.0
    }

    /// Force-free lateral area under the chosen convention.
    pub fn free_area(&self, conv: FreeArea) -> f64 {
        match conv {
            FreeArea::InnerAndOuter => {
                PI * (self.outer_diameter_m + self.inner_diameter_m) * self.length_m
            }
            FreeArea::OuterOnly => PI * self.outer_diameter_m * self.length_m,
        }
    }

    /// Shape factor S = loaded area / free area.
    pub fn shape_factor(&self, conv: FreeArea) -> f64 {
        self.loaded_area() / self.free_area(conv)
    }

    /// Eq 5-19: k = (EA/L)(1 + 2S²) (N/m) for Young's modulus `e_pa`.
    pub fn stiffness(&self, e_pa: f64, conv: FreeArea) -> f64 {
        let s = self.shape_factor(conv);
        e_pa * self.loaded_area() / self.length_m * (1.0 + 2.0 * s * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_cylinder_shape_factor_is_d_over_4l() {
        // Analytic: for a solid cylinder S = (πD²/4)/(πDL) = D/(4L).
        let c = Cylinder::new(0.02, 0.0, 0.01).unwrap();
        assert!((c.shape_factor(FreeArea::InnerAndOuter) - 0.01 / 0.08).abs() < 1e-15);
        // Tube with both surfaces free: S = (D_o − D_i)/(4L).
        let t = Cylinder::new(0.009, 0.003, 0.021).unwrap();
        assert!((t.shape_factor(FreeArea::InnerAndOuter) - 0.5).abs() < 1e-14);
        assert!(Cylinder::new(0.01, 0.02, 0.01).is_err());
    }
}
