//! Optional outputs a scene may ask for: particle snapshots (CSV, and legacy VTK polydata
//! for ParaView) and contact statistics (coordination number, sliding fraction).

use super::engine::World;
use crate::contact::ContactLaw;
use crate::error::Result;
use std::path::Path;

/// Write a CSV snapshot: id, position, velocity, spin, radius (box frame not applied).
pub fn write_snapshot_csv<L: ContactLaw>(world: &World<L>, path: &Path) -> Result<()> {
    crate::io::write_atomic_with(path, |w| {
        writeln!(
            w,
            "id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,radius_m"
        )?;
        for i in 0..world.len() {
            let (p, v, o) = (world.pos[i], world.vel[i], world.omega[i]);
            writeln!(
                w,
                "{i},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                p.x, p.y, p.z, v.x, v.y, v.z, o.x, o.y, o.z, world.radius[i]
            )?;
        }
        Ok(())
    })
}

/// Write a legacy-VTK polydata snapshot (points with radius and velocity), for ParaView's
/// "Glyph" filter.
pub fn write_snapshot_vtk<L: ContactLaw>(world: &World<L>, path: &Path) -> Result<()> {
    crate::io::write_atomic_with(path, |w| {
        let n = world.len();
        writeln!(w, "# vtk DataFile Version 3.0")?;
        writeln!(w, "grainrig DEM snapshot t = {:e} s", world.time)?;
        writeln!(w, "ASCII\nDATASET POLYDATA\nPOINTS {n} double")?;
        for p in &world.pos {
            writeln!(w, "{:e} {:e} {:e}", p.x, p.y, p.z)?;
        }
        writeln!(w, "VERTICES {n} {}", 2 * n)?;
        for i in 0..n {
            writeln!(w, "1 {i}")?;
        }
        writeln!(
            w,
            "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default"
        )?;
        for r in &world.radius {
            writeln!(w, "{r:e}")?;
        }
        writeln!(w, "VECTORS velocity double")?;
        for v in &world.vel {
            writeln!(w, "{:e} {:e} {:e}", v.x, v.y, v.z)?;
        }
        Ok(())
    })
}

/// Running contact statistics, sampled every step of the shaking phase.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ContactStats {
    /// Samples taken.
    pub samples: u64,
    /// Sum of coordination numbers.
    pub coordination_sum: f64,
    /// Sum of sliding fractions.
    pub sliding_sum: f64,
    /// Sum of pair contact counts.
    pub pp_sum: f64,
    /// Sum of wall contact counts.
    pub pw_sum: f64,
}

impl ContactStats {
    /// Add the last step of `world`.
    pub fn sample<L: ContactLaw>(&mut self, world: &World<L>) {
        let s = world.stats;
        self.samples += 1;
        self.coordination_sum += s.coordination_number(world.len());
        self.sliding_sum += s.sliding_fraction();
        self.pp_sum += s.pp_contacts as f64;
        self.pw_sum += s.pw_contacts as f64;
    }
    /// Mean coordination number.
    pub fn coordination_number(&self) -> f64 {
        self.coordination_sum / self.samples.max(1) as f64
    }
    /// Mean sliding fraction.
    pub fn sliding_fraction(&self) -> f64 {
        self.sliding_sum / self.samples.max(1) as f64
    }
}
