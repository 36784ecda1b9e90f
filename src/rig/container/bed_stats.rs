//! The bed statistics a phase classification needs ([`crate::study::phase`], after thesis
//! section 6.3.1 and Figure 6.14 zones a–d), measured over the steady part of a container
//! run (after `shaking.transient_s`), one sample every energy block:
//! - `sliding_contact_fraction`: contacts at the Coulomb limit / touching contacts
//!   (the engine's per-step counters);
//! - `coordination_number`: contacts per particle (pair contacts counted twice, wall
//!   contacts once, as [`crate::dem::engine::StepStats::coordination_number`]);
//! - `time_out_of_contact_fraction`: particles touching no particle and no wall / all
//!   particles (the contact states' `touching` flags after the step);
//! - `bed_expansion_fraction`: (mean centre height above the moving floor − its settled
//!   value) / settled value, the settled value from the bed checkpoint.
//!
//! Collected when the scene asks for contact statistics (`output.contact_stats = true`);
//! the cost is one pass over the contact states per sample.

use crate::dem::engine::World;
use serde::Serialize;

/// Time averages of the four statistics (field names as [`crate::study::phase`] reads them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BedStatistics {
    /// Fraction of touching contacts that slide.
    pub sliding_contact_fraction: f64,
    /// Mean contacts per particle.
    pub coordination_number: f64,
    /// Fraction of particle-time with no contact.
    pub time_out_of_contact_fraction: f64,
    /// Relative rise of the bed's mean centre height over its settled value.
    pub bed_expansion_fraction: f64,
}

/// Accumulates samples of a running world.
#[derive(Debug, Clone)]
pub struct BedSampler {
    settled_height_m: f64,
    up: nalgebra::Vector3<f64>,
    samples: u64,
    sliding: f64,
    coordination: f64,
    out: f64,
    height: f64,
    touched: Vec<bool>,
}

impl BedSampler {
    /// A sampler for a bed whose settled centres (box frame, floor at 0) are `settled`,
    /// with `up` the unit vector against gravity.
    pub fn new(settled: &[nalgebra::Vector3<f64>], up: nalgebra::Vector3<f64>) -> Self {
        let n = settled.len().max(1) as f64;
        Self {
            settled_height_m: settled.iter().map(|p| p.dot(&up)).sum::<f64>() / n,
            up,
            samples: 0,
            sliding: 0.0,
            coordination: 0.0,
            out: 0.0,
            height: 0.0,
            touched: vec![false; settled.len()],
        }
    }

    /// Add the world's state after its last step.
    pub fn sample<L: crate::contact::ContactLaw>(&mut self, w: &World<L>) {
        let n = w.len();
        if n == 0 {
            return;
        }
        self.touched.iter_mut().for_each(|t| *t = false);
        self.touched.resize(n, false);
        if let Some(pairs) = w.pairs() {
            for p in pairs.iter().filter(|p| p.touching) {
                self.touched[p.i as usize] = true;
                self.touched[p.j as usize] = true;
            }
        }
        let nw = w.walls.len();
        for (k, &t) in w.wall_touching.iter().enumerate() {
            if let (crate::dem::engine::WALL_TOUCHING, Some(i)) = (t, k.checked_div(nw)) {
                self.touched[i] = true;
            }
        }
        let free = self.touched.iter().filter(|t| !**t).count();
        let floor = w.box_x.dot(&self.up);
        let h = w.pos.iter().map(|p| p.dot(&self.up) - floor).sum::<f64>() / n as f64;
        self.samples += 1;
        self.sliding += w.stats.sliding_fraction();
        self.coordination += w.stats.coordination_number(n);
        self.out += free as f64 / n as f64;
        self.height += h;
    }

    /// The time averages (None without samples).
    pub fn finish(&self) -> Option<BedStatistics> {
        if self.samples == 0 || self.settled_height_m <= 0.0 {
            return None;
        }
        let m = self.samples as f64;
        Some(BedStatistics {
            sliding_contact_fraction: self.sliding / m,
            coordination_number: self.coordination / m,
            time_out_of_contact_fraction: self.out / m,
            bed_expansion_fraction: (self.height / m - self.settled_height_m)
                / self.settled_height_m,
        })
    }
}
