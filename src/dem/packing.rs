//! Bed preparation (thesis sections 6.3 and 4.2.1) as a stated protocol, and the settled-bed
//! checkpoint.
//!
//! 1. **Pour.** Random sequential placement of spheres at a reduced radius (default 0.66 R,
//!    "found by trial and error" in the thesis) without overlap, up to 2×10⁶ attempts, inside
//!    the box (up to its height, or higher for an open box if the reduced spheres do not fit).
//! 2. **Grow** back to full size (× 1/0.66) over `growth_steps` while falling under gravity,
//!    without friction (frictional growth jams spheres into corners).
//! 3. **Settle** until the mean unbalanced force is small against the mean contact force
//!    (thesis: 5.36e-9 N against 2.78e-2 N; here below `unbalanced_ratio`, 1e-4), with
//!    PFC-style local damping (0.7, PFC's default) and the packing step.
//! 4. **Compact by tapping** (section 4.2.1: the spheres "are randomly dropped into the box
//!    and shaken"; the thesis does not say how, so this protocol is ours): each tap is one
//!    period of the box displacement X(1 − cos ωt) along z (starts and ends at rest) with peak
//!    acceleration `tap_acceleration_g` · g at `tap_frequency_hz`, followed by a relaxation
//!    **without local damping** (only the contacts' own dashpots, as while shaking) until the
//!    kinetic energy is below `kinetic_tolerance` · N·m·g·d (or `relax_max_s` passes). After
//!    each tap the equivalent bed height H = 2 z̄ (z̄ the mean centre height; a uniformly
//!    filled layer 0…H has its centroid at H/2) is recorded. The bed is **compacted** when,
//!    after at least `min_taps` taps, H has changed by less than `height_tolerance` · d over
//!    the last `window_taps` taps (defaults: 2 g at 30 Hz, relaxation to 1e-6 · N·m·g·d or
//!    0.5 s, H within 0.02 d over 10 taps, 10 to 80 taps). A bed that does not meet it in
//!    `max_taps` is kept and flagged (`compaction.converged = false`), never silently.
//! 5. **Lid** (scenes with a lid): a lid plane is lowered at 0.05 m/s from above the bed to
//!    the box's real height (`lid_height_m`, 40 mm for the thesis box), then the bed relaxes
//!    without local damping to the same kinetic-energy criterion. A bed that cannot fit under
//!    the lid (a sphere overlapping the lid or a neighbour by more than 5 % of its radius)
//!    is refused.
//! 6. **Final rest**: the relaxation criterion again (kinetic energy below the tolerance),
//!    so the checkpoint is at rest under the shaking phase's own dynamics. A bed of at least
//!    [`PARALLEL_MIN_PARTICLES`] spheres is then **renumbered** along a Morton curve of its
//!    final centres (species by species: a species is an index range), its contact history
//!    with it ([`Bed::renumbered`]): the placement order of step 1 is random in space, so
//!    the two force domains of such a bed (halves of the index range) would be interleaved
//!    and about half its pairs would cross between them, to be computed sequentially (51 %
//!    of the 2 000-sphere bed's pairs; 2.6 % once renumbered). The numbering changes no
//!    position or force, only the order of the sums; its checkpoint name says so
//!    ([`PackingSpec::key_hash`]).
//! 7. **Tiles** (large beds, `tiles = { x, y, taps }`): steps 1–6 cost a few hundred
//!    thousand steps whatever the bed's size (2 000 spheres: about 2.5 minutes), too many for
//!    200 000 spheres. A bed of N spheres in a box Lx × Ly × Lz is instead made of x·y copies
//!    of the bed of N/(x·y) spheres in the tile Lx/x × Ly/y × Lz (itself found in the shipped
//!    beds or the cache, or packed by steps 1–6 and cached), each mirrored in x and in y at
//!    random (seeded: the joined bed is not periodic), side by side. The tiles cannot
//!    overlap (each lies inside its own tile box) and carry their contact history (mirrored);
//!    where two tiles meet, the spheres that leant on a side wall lose it, so the joined bed
//!    is tapped `taps` times by step 4's tap and relaxation and brought to rest (step 6).
//!    Compacted when the tile was and the last healing tap moved H by less than
//!    `height_tolerance` · d. The tile's, the joined and the healed packing fractions are
//!    kept ([`TiledFrom`]). What it leaves out: the healed bed keeps some of the tiles' wall
//!    ordering along the seams (a directly packed bed of the same size would be slightly
//!    denser; the README gives the measured figures).
//!
//! Reported with the bed ([`BedMetrics`]): H and the packing fraction φ = N·V/(Lx·Ly·H), the
//! mean particle–particle coordination number from the geometry (centres closer than the
//! sum of radii), the highest sphere top and the lid gap. Refused up front: spheres wider
//! than the box, and counts whose spheres would fill more than random close packing
//! (φ = 0.64, the thesis's value from section 4.2.1) of the box's volume.
//!
//! The prepared bed (positions, velocities, spins, contact shear history, metrics) is saved
//! as a JSON checkpoint named after a hash of everything that shapes it. **Where beds live**:
//! a scene's `packing.bed_dir` holds shipped beds and is only read; a bed packed by a run is
//! written to the cache directory ([`default_cache_dir`]: `packing.cache_dir` when the scene
//! gives one, else `$GRAINRIG_BED_CACHE`, else `$XDG_CACHE_HOME/grainrig/beds`, else
//! `~/.cache/grainrig/beds`), never into the repository. A checkpoint is used only when it
//! passes [`Bed::check`] against the spec (count, radius, mass, finite state, every centre in
//! the box, no deep overlap); otherwise the bed is re-packed and the run says why. Packing is
//! sequential and seeded (ChaCha8), hence identical for a seed whatever the thread count.

use super::engine::{Pair, Prescribed, Setup, Wall, World, WorldSpec};
use super::forces::PARALLEL_MIN_PARTICLES;
use super::motion::{AtRest, Motion};
use super::params::{ContactOptions, PairParams};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

type V3 = Vector3<f64>;

/// Random close packing of equal spheres (section 4.2.1: "a maximum density of about 0.64").
pub const RANDOM_CLOSE_PACKING: f64 = 0.64;
/// Gravity for the kinetic-energy scale N·m·g·d and the tap acceleration, m/s².
const G: f64 = 9.81;
/// A checkpoint (or a bed under its lid) is refused when a sphere overlaps a neighbour or a
/// wall by more than this fraction of its radius (a settled Table 7.1 bed: about 1e-3).
pub const MAX_OVERLAP_FRACTION: f64 = 0.05;

/// Everything that shapes a settled bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PackingSpec {
    /// Number of spheres.
    pub count: usize,
    /// Sphere radius, m.
    pub radius_m: f64,
    /// Sphere mass, kg.
    pub mass_kg: f64,
    /// Box interior (x, y, z), m; z is up (gravity along −z unless set otherwise).
    pub inner_size_m: [f64; 3],
    /// Particle–particle contact properties.
    pub pp: PairParams,
    /// Particle–wall contact properties.
    pub pw: PairParams,
    /// Contact options.
    pub options: ContactOptions,
    /// Gravity, m/s².
    pub gravity_m_s2: [f64; 3],
    /// Seed of the placement.
    pub seed: u64,
    /// Reduced radius fraction during placement (0.66).
    pub initial_radius_fraction: f64,
    /// Placement attempts (2×10⁶).
    pub max_attempts: u64,
    /// Packing time step, s.
    pub time_step_s: f64,
    /// Steps over which the radius grows back to full size.
    pub growth_steps: u64,
    /// Local damping coefficient during packing.
    pub local_damping: f64,
    /// Settled when mean unbalanced force / mean contact force is below this.
    pub unbalanced_ratio: f64,
    /// Give up (error) after this many packing steps.
    pub max_steps: u64,
    /// Compaction by tapping and the relaxation criterion (steps 4–6).
    pub compaction: Compaction,
    /// Lower a lid to this height after compaction (the box's height), m; `None`: open box.
    pub lid_height_m: Option<f64>,
    /// A second species (section 9.2's mixed beds): its share of `count`, radius and mass;
    /// `None` for one species. The last `round(fraction × count)` spheres are species 1 (the
    /// placement is random, so index blocks mix in space).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second: Option<SecondSpecies>,
    /// A large bed made of `x × y` copies of a packed tile (module doc, step 7); `None`:
    /// packed directly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tiles: Option<Tiling>,
}

/// How a large bed is made from tiles (module doc, step 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tiling {
    /// Tiles along x (the box's length is split into `x` equal tiles).
    pub x: u32,
    /// Tiles along y.
    pub y: u32,
    /// Taps of the joined bed (the compaction protocol's tap and relaxation) that heal the
    /// seams where the tiles' side walls were.
    #[serde(default = "d_heal_taps")]
    pub taps: u32,
}

fn d_heal_taps() -> u32 {
    3
}

/// The second species of a mixed bed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondSpecies {
    /// Share of the spheres, (0, 1).
    pub fraction: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
}

/// The compaction protocol (steps 4–6 of the module doc) and its criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Compaction {
    /// Peak box acceleration of a tap, in g (9.81 m/s²).
    pub tap_acceleration_g: f64,
    /// Frequency of the one-period tap, Hz.
    pub tap_frequency_hz: f64,
    /// Fewest taps.
    pub min_taps: u32,
    /// Most taps; a bed still drifting then is kept and flagged.
    pub max_taps: u32,
    /// Taps over which the height drift is judged.
    pub window_taps: u32,
    /// Compacted when H changed by less than this × d over `window_taps` taps.
    pub height_tolerance: f64,
    /// At rest when the kinetic energy is below this × N·m·g·d.
    pub kinetic_tolerance: f64,
    /// Longest relaxation after a tap (and after the lid), s.
    pub relax_max_s: f64,
}

impl Default for Compaction {
    fn default() -> Self {
        Self {
            tap_acceleration_g: 2.0,
            tap_frequency_hz: 30.0,
            min_taps: 10,
            max_taps: 80,
            window_taps: 10,
            height_tolerance: 0.02,
            kinetic_tolerance: 1e-6,
            relax_max_s: 0.5,
        }
    }
}

impl PackingSpec {
    /// Defaults of section 6.3 for `count` Table 7.1 spheres in the 180 × 120 × 40 mm box.
    pub fn thesis(count: usize, seed: u64) -> Self {
        Self {
            count,
            radius_m: 0.5 * 0.0151,
            mass_kg: 0.00211,
            inner_size_m: [0.180, 0.120, 0.040],
            pp: PairParams::table_7_1_particle_particle(),
            pw: PairParams::table_7_1_particle_wall(),
            options: ContactOptions::default(),
            gravity_m_s2: [0.0, 0.0, -9.81],
            seed,
            initial_radius_fraction: 0.66,
            max_attempts: 2_000_000,
            time_step_s: 5e-5,
            growth_steps: 2000,
            local_damping: 0.7,
            unbalanced_ratio: 1e-4,
            max_steps: 200_000,
            compaction: Compaction::default(),
            lid_height_m: None,
            second: None,
            tiles: None,
        }
    }

    /// Volume of one sphere of the first species, m³.
    pub fn sphere_volume_m3(&self) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * self.radius_m.powi(3)
    }

    /// Number of spheres of the second species.
    pub fn second_count(&self) -> usize {
        self.second.map_or(0, |s| {
            ((s.fraction * self.count as f64).round() as usize).min(self.count)
        })
    }

    /// Species of sphere `i` (0 or 1).
    pub fn species_of(&self, i: usize) -> u8 {
        u8::from(i >= self.count - self.second_count())
    }

    /// Every sphere's species.
    pub fn species(&self) -> Vec<u8> {
        (0..self.count).map(|i| self.species_of(i)).collect()
    }

    /// Every sphere's radius, m.
    pub fn radii(&self) -> Vec<f64> {
        self.per_sphere(self.radius_m, |s| s.radius_m)
    }

    /// Every sphere's mass, kg.
    pub fn masses(&self) -> Vec<f64> {
        self.per_sphere(self.mass_kg, |s| s.mass_kg)
    }

    /// A per-sphere value: `first` for the first species, `second` of the second species.
    fn per_sphere(&self, first: f64, second: impl Fn(&SecondSpecies) -> f64) -> Vec<f64> {
        let n1 = self.count - self.second_count();
        let v2 = self.second.as_ref().map_or(first, second);
        (0..self.count)
            .map(|i| if i < n1 { first } else { v2 })
            .collect()
    }

    /// The largest radius, m.
    pub fn max_radius_m(&self) -> f64 {
        self.second
            .map_or(self.radius_m, |s| s.radius_m.max(self.radius_m))
    }

    /// Mean diameter and mean mass (the kinetic-energy scale N·m·g·d), m and kg.
    fn mean_diameter_mass(&self) -> (f64, f64) {
        match self.second {
            None => (2.0 * self.radius_m, self.mass_kg),
            Some(_) => {
                let n = self.count.max(1) as f64;
                let r = self.radii().iter().sum::<f64>() / n;
                (2.0 * r, self.masses().iter().sum::<f64>() / n)
            }
        }
    }

    /// The spheres' volume over the box's (or up to the lid's) interior volume.
    pub fn box_packing_fraction(&self) -> f64 {
        let [lx, ly, lz] = self.inner_size_m;
        let h = self.lid_height_m.unwrap_or(lz);
        spheres_volume_m3(&self.radii()) / (lx * ly * h)
    }

    /// Refuse, before any work, spheres that cannot fit: a diameter wider than the box (or
    /// taller than the lid), or a count whose spheres would fill more of the box than random
    /// close packing (φ = 0.64, section 4.2.1).
    pub fn check_fits(&self) -> Result<()> {
        let [lx, ly, lz] = self.inner_size_m;
        if let Some(s) = self.second {
            let pos = |v: f64| v > 0.0 && v.is_finite();
            if !(pos(s.radius_m) && pos(s.mass_kg) && s.fraction > 0.0 && s.fraction < 1.0) {
                return Err(invalid(format!(
                    "packing: the second species needs a fraction in (0, 1) and a positive \
                     radius and mass, got {} of radius {} m and mass {} kg",
                    s.fraction, s.radius_m, s.mass_kg
                )));
            }
        }
        let d = 2.0 * self.max_radius_m();
        let pos = |v: f64| v > 0.0 && v.is_finite();
        if !(pos(d) && pos(self.mass_kg) && [lx, ly, lz].iter().all(|v| pos(*v))) {
            return Err(invalid(format!(
                "packing: sphere diameter {d} m, mass {} kg and box {lx} × {ly} × {lz} m must be \
                 positive and finite",
                self.mass_kg
            )));
        }
        let h = self.lid_height_m.unwrap_or(lz);
        if d >= lx || d >= ly || d >= h {
            return Err(invalid(format!(
                "packing: spheres of diameter {d} m do not fit the box {lx} × {ly} × {h} m"
            )));
        }
        let phi = self.box_packing_fraction();
        if phi > RANDOM_CLOSE_PACKING {
            return Err(invalid(format!(
                "packing: {} spheres of diameter {d} m cannot fit the {lx} × {ly} × {h} m box: \
                 they would fill a packing fraction of {phi:.3} of it, above random close \
                 packing {RANDOM_CLOSE_PACKING} (section 4.2.1); at most {} fit",
                self.count,
                (RANDOM_CLOSE_PACKING * lx * ly * h / self.sphere_volume_m3()).floor()
            )));
        }
        Ok(())
    }

    /// Whether the bed this spec makes is numbered along a Morton curve at the end of step 6
    /// (module doc): packed directly with at least [`PARALLEL_MIN_PARTICLES`] spheres, or
    /// tiled (step 7) from such a tile.
    pub fn morton_numbered(&self) -> bool {
        match self.tile_spec() {
            Ok(Some(tile)) => tile.morton_numbered(),
            Ok(None) => self.count >= PARALLEL_MIN_PARTICLES,
            Err(_) => false,
        }
    }

    /// A stable 64-bit FNV-1a hash of the spec (its JSON form), for checkpoint names; for a
    /// bed renumbered at the end of packing ([`Self::morton_numbered`]) the JSON is followed
    /// by `|numbering=morton`, so that a bed of the same spec cached before the renumbering
    /// (in placement order) is not taken for it.
    pub fn key_hash(&self) -> String {
        let mut s = serde_json::to_string(self).unwrap_or_default();
        if self.morton_numbered() {
            s.push_str("|numbering=morton");
        }
        let mut h: u64 = 0xcbf29ce484222325;
        for b in s.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
        format!("{h:016x}")
    }
}

/// A prepared bed: the checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bed {
    /// The spec it was made from.
    pub spec: PackingSpec,
    /// Centres, m (box frame, origin at a floor corner).
    pub positions: Vec<V3>,
    /// Half-step velocities, m/s.
    pub velocities: Vec<V3>,
    /// Half-step spins, rad/s.
    pub omegas: Vec<V3>,
    /// Pair contact history.
    pub pairs: Vec<Pair>,
    /// Wall contact shear forces per (particle, wall): the open box's five walls, then the
    /// lid when there is one.
    pub wall_fs: Vec<V3>,
    /// Mean unbalanced force / mean contact force at the end.
    pub unbalanced_ratio: f64,
    /// Mean unbalanced force per particle, N.
    pub mean_unbalanced_force_n: f64,
    /// Mean contact force, N.
    pub mean_contact_force_n: f64,
    /// Packing steps taken (all stages).
    pub steps: u64,
    /// Height of the highest sphere top, m.
    pub bed_top_m: f64,
    /// How the compaction went.
    pub compaction: CompactionLog,
    /// Height, packing fraction, coordination of the prepared bed.
    pub metrics: BedMetrics,
    /// How a tiled bed was made (step 7); absent for a bed packed directly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tiled_from: Option<TiledFrom>,
}

/// The record of the compaction (step 4) and the final rest (steps 5–6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompactionLog {
    /// Taps applied.
    pub taps: u32,
    /// The height criterion was met.
    pub converged: bool,
    /// Equivalent bed height H = 2 z̄ before the first tap, m.
    pub height_before_m: f64,
    /// H after each tap, m.
    pub heights_m: Vec<f64>,
    /// |H_k − H_(k−window)| / d at the last tap (`None`, absent: fewer taps than the window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_drift_d: Option<f64>,
    /// Kinetic energy at the end, J.
    pub final_kinetic_j: f64,
    /// The kinetic-energy criterion, J.
    pub kinetic_limit_j: f64,
    /// The final rest met the kinetic-energy criterion within `relax_max_s`.
    pub at_rest: bool,
}

/// Geometry of a bed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedMetrics {
    /// Mean centre height z̄, m.
    pub mean_centre_height_m: f64,
    /// Equivalent bed height H = 2 z̄, m.
    pub bed_height_m: f64,
    /// Packing fraction N·V / (Lx·Ly·H).
    pub packing_fraction: f64,
    /// Mean particle–particle contacts per sphere (2 × touching pairs / N).
    pub coordination_number: f64,
    /// Mean wall contacts per sphere.
    pub wall_contacts_per_sphere: f64,
    /// Highest sphere top, m.
    pub top_m: f64,
    /// Gap between the highest sphere top and the lid (negative: pressed), m; absent for an
    /// open box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lid_gap_m: Option<f64>,
    /// Deepest overlap (pair or wall) over the radius.
    pub max_overlap_fraction: f64,
}

impl BedMetrics {
    /// The metrics of spheres of `radius` at `pos` in the box `inner` (with its walls).
    pub fn of(pos: &[V3], radii: &[f64], inner: [f64; 3], walls: &[Wall]) -> Self {
        let n = pos.len().max(1) as f64;
        let zbar = pos.iter().map(|p| p.z).sum::<f64>() / n;
        let h = 2.0 * zbar;
        let vol = spheres_volume_m3(&radii[..pos.len().min(radii.len())]);
        let radius = |i: usize| radii.get(i).copied().unwrap_or(f64::NAN);
        let mut pp = 0usize;
        let mut worst: f64 = 0.0;
        for_each_close_pair(pos, radii, |i, j| {
            let d = (pos[j] - pos[i]).norm();
            let reach = radius(i) + radius(j);
            if d < reach {
                pp += 1;
                worst = worst.max((reach - d) / radius(i).min(radius(j)));
            }
        });
        let mut pw = 0usize;
        for (i, p) in pos.iter().enumerate() {
            for w in walls {
                let gap = w.normal.dot(p) - w.offset - radius(i);
                if gap < 0.0 {
                    pw += 1;
                    worst = worst.max(-gap / radius(i));
                }
            }
        }
        let top = pos
            .iter()
            .enumerate()
            .map(|(i, p)| p.z + radius(i))
            .fold(f64::NEG_INFINITY, f64::max);
        let lid = walls.get(5).map(|w| -w.offset);
        BedMetrics {
            mean_centre_height_m: zbar,
            bed_height_m: h,
            packing_fraction: vol / (inner[0] * inner[1] * h),
            coordination_number: 2.0 * pp as f64 / n,
            wall_contacts_per_sphere: pw as f64 / n,
            top_m: top,
            lid_gap_m: lid.map(|z| z - top),
            max_overlap_fraction: worst,
        }
    }
}

/// Call `f(i, j)` (i < j) for every pair of centres that may be closer than the sum of
/// their radii: each centre is binned in cubic cells of the largest diameter, so only its
/// own and the 26 neighbouring cells are searched (O(N) instead of all N²/2 pairs; a
/// 200 000-sphere bed is checked in well under a second). Pairs that are not close may be
/// passed too; `f` decides. Centres that are not finite fall in one cell, so no pair of
/// them is missed.
fn for_each_close_pair(pos: &[V3], radii: &[f64], mut f: impl FnMut(usize, usize)) {
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * rmax;
    if !(cell > 0.0 && cell.is_finite()) {
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                f(i, j);
            }
        }
        return;
    }
    let key = |p: &V3| -> [i64; 3] {
        std::array::from_fn(|k| {
            let c = (p[k] / cell).floor();
            if c.is_finite() {
                c.clamp(-1e15, 1e15) as i64
            } else {
                i64::MIN
            }
        })
    };
    let mut grid: std::collections::HashMap<[i64; 3], Vec<u32>> = std::collections::HashMap::new();
    for (i, p) in pos.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i as u32);
    }
    for (i, p) in pos.iter().enumerate() {
        let c = key(p);
        if c.contains(&i64::MIN) {
            // Not finite: compare with every other non-finite centre (its own cell).
            for &j in &grid[&c] {
                if j as usize > i {
                    f(i, j as usize);
                }
            }
            continue;
        }
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let n = [c[0] + dx, c[1] + dy, c[2] + dz];
                    if let Some(v) = grid.get(&n) {
                        for &j in v {
                            if j as usize > i {
                                f(i, j as usize);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The five walls of an open box with interior \[0,Lx\]×\[0,Ly\]×\[0,∞), plus a lid at `lid_z`.
pub fn box_walls(inner: [f64; 3], lid_z: Option<f64>) -> Vec<Wall> {
    let mut w = vec![
        Wall {
            normal: V3::new(0.0, 0.0, 1.0),
            offset: 0.0,
        },
        Wall {
            normal: V3::new(1.0, 0.0, 0.0),
            offset: 0.0,
        },
        Wall {
            normal: V3::new(-1.0, 0.0, 0.0),
            offset: -inner[0],
        },
        Wall {
            normal: V3::new(0.0, 1.0, 0.0),
            offset: 0.0,
        },
        Wall {
            normal: V3::new(0.0, -1.0, 0.0),
            offset: -inner[1],
        },
    ];
    if let Some(z) = lid_z {
        w.push(Wall {
            normal: V3::new(0.0, 0.0, -1.0),
            offset: -z,
        });
    }
    w
}

/// Escape planes: the walls themselves (a centre beyond a wall has passed through it) and,
/// for an open box, a ceiling `escape_z` above the floor.
pub fn escape_planes(walls: &[Wall], escape_z: Option<f64>) -> Vec<Wall> {
    let mut e = walls.to_vec();
    if let Some(z) = escape_z {
        e.push(Wall {
            normal: V3::new(0.0, 0.0, -1.0),
            offset: -z,
        });
    }
    e
}

fn invalid(msg: impl Into<String>) -> Error {
    Error::Invalid(msg.into())
}

/// Total volume of spheres of radii `radii`, m³ (one species: N × 4/3 πr³, as before mixed
/// beds, to the bit).
fn spheres_volume_m3(radii: &[f64]) -> f64 {
    let v = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    match radii.first() {
        Some(&r) if radii.iter().all(|&x| x == r) => radii.len() as f64 * v(r),
        _ => radii.iter().map(|&r| v(r)).sum(),
    }
}

/// Random placement at the reduced radius (step 1): accept a random centre when it is clear
/// of every centre placed so far (at the reduced radii r₀ᵢ + r₀ⱼ; a mixed bed's spheres each
/// drawn inside the box by their own radius).
pub fn place(spec: &PackingSpec) -> Result<Vec<V3>> {
    let f = spec.initial_radius_fraction;
    let r0s: Vec<f64> = spec.radii().iter().map(|r| r * f).collect();
    let r0max = spec.max_radius_m() * f;
    let [lx, ly, lz] = spec.inner_size_m;
    if !(lx > 2.0 * r0max && ly > 2.0 * r0max && lz > 0.0) {
        return Err(invalid(format!(
            "box {lx} × {ly} × {lz} m is too small for spheres of radius {r0max} m"
        )));
    }
    // Fill up to the box height, or higher (open top) so the reduced spheres take ≤ 25 %
    // (one species: the expression of the first placement, to the bit).
    let vol_needed = match spec.second {
        None => spec.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r0max.powi(3) / 0.25,
        Some(_) => spheres_volume_m3(&r0s) / 0.25,
    };
    let h = lz.max(vol_needed / (lx * ly) + 2.0 * r0max);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(spec.seed);
    let mut out: Vec<V3> = Vec::with_capacity(spec.count);
    // Cells of side 2 max r₀ over the fill volume: a new centre can only be closer than
    // r₀ᵢ + r₀ⱼ to centres in its own and the 26 neighbouring cells, so each attempt checks
    // O(1) spheres (the same accept/reject decisions as checking all of them, in O(N) overall).
    let cell = 2.0 * r0max;
    let dims = [lx, ly, h].map(|l| ((l / cell).floor() as usize).clamp(1, 1 << 20));
    let index = |p: &V3| {
        let c = |x: f64, n: usize| ((x / cell) as usize).min(n - 1);
        (c(p.x, dims[0]), c(p.y, dims[1]), c(p.z, dims[2]))
    };
    let mut grid: std::collections::HashMap<(usize, usize, usize), Vec<u32>> =
        std::collections::HashMap::new();
    let mut attempts = 0u64;
    while out.len() < spec.count {
        if attempts >= spec.max_attempts {
            return Err(invalid(format!(
                "placed only {} of {} spheres in {} attempts (section 6.3 uses 2e6); \
                 enlarge the box or lower the count",
                out.len(),
                spec.count,
                attempts
            )));
        }
        attempts += 1;
        let r0 = r0s[out.len()];
        let p = V3::new(
            rng.gen_range(r0..lx - r0),
            rng.gen_range(r0..ly - r0),
            rng.gen_range(r0..(h - r0).max(r0 * 1.000001)),
        );
        let (ci, cj, ck) = index(&p);
        let clear = (ci.saturating_sub(1)..=(ci + 1).min(dims[0] - 1)).all(|i| {
            (cj.saturating_sub(1)..=(cj + 1).min(dims[1] - 1)).all(|j| {
                (ck.saturating_sub(1)..=(ck + 1).min(dims[2] - 1)).all(|k| {
                    grid.get(&(i, j, k)).is_none_or(|v| {
                        v.iter().all(|&q| {
                            // (r₀ + r₀)² is 4r₀² to the bit: one species decides as before.
                            let d = r0 + r0s[q as usize];
                            (out[q as usize] - p).norm_squared() >= d * d
                        })
                    })
                })
            })
        });
        if clear {
            grid.entry((ci, cj, ck)).or_default().push(out.len() as u32);
            out.push(p);
        }
    }
    Ok(out)
}

/// One tap: one period of X(1 − cos ω(t − t₀)) along z from `t0`, at rest before and after.
struct Tap {
    t0: f64,
    amplitude_m: f64,
    omega: f64,
}

impl Motion for Tap {
    fn displacement(&self, t: f64) -> V3 {
        let s = t - self.t0;
        if s <= 0.0 || s >= 2.0 * std::f64::consts::PI / self.omega {
            V3::zeros()
        } else {
            V3::new(0.0, 0.0, self.amplitude_m * (1.0 - (self.omega * s).cos()))
        }
    }
    fn frequencies_hz(&self) -> Vec<f64> {
        vec![self.omega / (2.0 * std::f64::consts::PI)]
    }
}

/// The world's kinetic energy (translational and rotational at the half step), J.
fn kinetic_j(w: &World) -> f64 {
    w.ledger.kinetic_translational_j + w.ledger.kinetic_rotational_j
}

/// Run at rest (no local damping) until the kinetic energy is below `limit` (checked every
/// 50 steps) or `max_s` has passed; true when it came to rest.
fn relax(w: &mut World, limit: f64, max_s: f64) -> Result<bool> {
    let rest = AtRest;
    let mut driver = Prescribed(&rest);
    let n = (max_s / w.dt).ceil() as u64;
    for k in 1..=n {
        w.step(&mut driver)?;
        if k.is_multiple_of(50) && kinetic_j(w) < limit {
            return Ok(true);
        }
    }
    Ok(kinetic_j(w) < limit)
}

/// One tap of the compaction protocol (step 4) and the relaxation after it; returns the
/// equivalent bed height H = 2 z̄ at rest.
fn tap(world: &mut World, c: &Compaction, ke_limit: f64) -> Result<f64> {
    let omega = 2.0 * std::f64::consts::PI * c.tap_frequency_hz;
    let tap = Tap {
        t0: world.time,
        amplitude_m: c.tap_acceleration_g * G / (omega * omega),
        omega,
    };
    let mut drive = Prescribed(&tap);
    let nt = (2.0 * std::f64::consts::PI / omega / world.dt).ceil() as u64 + 1;
    for _ in 0..nt {
        world.step(&mut drive)?;
    }
    world.set_box(V3::zeros(), V3::zeros());
    relax(world, ke_limit, c.relax_max_s)?;
    Ok(2.0 * mean_z(world))
}

fn mean_z(w: &World) -> f64 {
    w.pos.iter().map(|p| p.z).sum::<f64>() / w.pos.len().max(1) as f64
}

/// Prepare a bed by the protocol of the module doc (steps 1–6).
pub fn pack(spec: &PackingSpec) -> Result<Bed> {
    spec.check_fits()?;
    if let Some(tile) = spec.tile_spec()? {
        return heal(join_tiles(spec, &pack(&tile)?)?);
    }
    let positions = place(spec)?;
    let n = positions.len();
    let walls = box_walls(spec.inner_size_m, None);
    let escape = escape_planes(&walls, Some(spec.inner_size_m[2] * 10.0 + 1.0));
    let radii = spec.radii();
    let r0: Vec<f64> = radii
        .iter()
        .map(|r| r * spec.initial_radius_fraction)
        .collect();
    let mut world = World::build(Setup {
        phase: "packing",
        ..WorldSpec {
            positions,
            radii: r0,
            masses: spec.masses(),
            walls,
            escape,
            pp: spec.pp,
            pw: spec.pw,
            options: spec.options,
            gravity: V3::from(spec.gravity_m_s2),
            time_step_s: Some(spec.time_step_s),
        }
        .into_setup()
    })?;
    world.phase = "packing";
    world.skin = 0.1 * spec.max_radius_m();
    world.local_damping = spec.local_damping;
    let rest = AtRest;
    let mut driver = Prescribed(&rest);
    // Grow without friction: frictional growth jams spheres into corners with locked-in
    // shear springs (a μ = 1 sphere in a 90° corner is self-locking at any load).
    let (mu_pp, mu_pw) = (spec.pp.friction_coefficient, spec.pw.friction_coefficient);
    world.pp.tangential.mu = 0.0;
    world.pw.tangential.mu = 0.0;
    let growth = spec.growth_steps.max(1);
    // Progress over the step budget: growth, then settling until the bed is at rest.
    let mut bar = crate::progress::Progress::new("packing", spec.max_steps.max(growth), "steps");
    for s in 1..=growth {
        bar.set(s);
        let f = spec.initial_radius_fraction
            + (1.0 - spec.initial_radius_fraction) * (s as f64 / growth as f64);
        for (i, r) in radii.iter().enumerate() {
            world.set_radius(i, r * f);
        }
        world.step(&mut driver)?;
    }
    world.pp.tangential.mu = mu_pp;
    world.pw.tangential.mu = mu_pw;
    let mut steps = growth;
    loop {
        world.step(&mut driver)?;
        steps += 1;
        bar.set(steps);
        let ratio = world.stats.unbalanced_ratio(n);
        if steps.is_multiple_of(50) && ratio < spec.unbalanced_ratio {
            break;
        }
        if steps >= spec.max_steps {
            return Err(Error::Simulation {
                time_s: world.time,
                particle: None,
                message: format!(
                    "packing did not settle in {steps} steps: unbalanced/contact force ratio \
                     {ratio:.3e} > {:.3e}",
                    spec.unbalanced_ratio
                ),
            });
        }
    }
    // Step 4: compaction by tapping, relaxing without local damping.
    world.local_damping = 0.0;
    let c = &spec.compaction;
    let (d, m_mean) = spec.mean_diameter_mass();
    let ke_limit = c.kinetic_tolerance * n as f64 * m_mean * G * d;
    let steps0 = world.steps;
    let height_before_m = 2.0 * mean_z(&world);
    let mut heights_m: Vec<f64> = Vec::new();
    let mut converged = false;
    let mut final_drift_d = None;
    let win = c.window_taps.max(1) as usize;
    for _ in 0..c.max_taps {
        heights_m.push(tap(&mut world, c, ke_limit)?);
        let k = heights_m.len();
        if k > win {
            let drift = (heights_m[k - 1] - heights_m[k - 1 - win]).abs() / d;
            final_drift_d = Some(drift);
            if k as u32 >= c.min_taps && drift < c.height_tolerance {
                converged = true;
                break;
            }
        }
    }
    // Step 5: the lid, lowered at 0.05 m/s from above the bed to its height.
    let mut walls = box_walls(spec.inner_size_m, None);
    if let Some(h) = spec.lid_height_m {
        let top = (0..n)
            .map(|i| world.pos[i].z + world.radius[i])
            .fold(h, f64::max);
        let lid = box_walls(spec.inner_size_m, Some(top + 1e-4));
        let escape = escape_planes(&lid, None);
        let mut w2 = relid(&world, lid, escape)?;
        let speed = 0.05;
        let nl = ((top + 1e-4 - h) / (speed * w2.dt)).ceil().max(1.0) as u64;
        let z0 = top + 1e-4;
        for k in 1..=nl {
            let z = z0 + (h - z0) * (k as f64 / nl as f64);
            w2.walls[5].offset = -z;
            w2.step(&mut driver)?;
        }
        world = w2;
        walls = box_walls(spec.inner_size_m, Some(h));
    }
    // Step 6: at rest under the shaking phase's own dynamics.
    let at_rest = relax(&mut world, ke_limit, c.relax_max_s.max(1.0))?;
    steps += world.steps - steps0;
    let metrics = BedMetrics::of(&world.pos, &radii, spec.inner_size_m, &walls);
    if metrics.max_overlap_fraction > MAX_OVERLAP_FRACTION {
        return Err(invalid(format!(
            "packing: the bed does not fit the box{}: a sphere overlaps by {:.1} % of its \
             radius (limit {:.0} %); packing fraction {:.3}",
            spec.lid_height_m
                .map(|h| format!(" under the lid at {h} m"))
                .unwrap_or_default(),
            100.0 * metrics.max_overlap_fraction,
            100.0 * MAX_OVERLAP_FRACTION,
            metrics.packing_fraction
        )));
    }
    let log = CompactionLog {
        taps: heights_m.len() as u32,
        converged,
        height_before_m,
        heights_m,
        final_drift_d,
        final_kinetic_j: kinetic_j(&world),
        kinetic_limit_j: ke_limit,
        at_rest,
    };
    let mut bed = Bed::of_world(&world, spec.clone(), steps, log, metrics, None);
    if spec.morton_numbered() {
        let order = morton_by_species(spec, &bed.positions);
        bed = bed.renumbered(&order);
    }
    bed.check(spec).map_err(|m| {
        invalid(format!(
            "packing produced an unusable bed (not cached): {m}; its packing fraction is {:.3} \
             over a bed height of {:.4} m",
            bed.metrics.packing_fraction, bed.metrics.bed_height_m
        ))
    })?;
    Ok(bed)
}

/// The order that numbers `positions` (the spheres of a bed of `spec`) species by species
/// (a species is an index range: [`PackingSpec::species`]) and within a species along a
/// Morton curve of cells a largest diameter wide ([`super::forces::morton_order`]):
/// `order[k]` is the sphere that becomes number k.
fn morton_by_species(spec: &PackingSpec, positions: &[V3]) -> Vec<usize> {
    let species = spec.species();
    let morton = super::forces::morton_order(positions, 2.0 * spec.max_radius_m());
    let mut order: Vec<usize> = Vec::with_capacity(positions.len());
    for sp in 0..2u8 {
        order.extend(morton.iter().copied().filter(|&i| species[i] == sp));
    }
    order
}

/// The same bodies and contact history in a box with other walls (the lid added).
fn relid(w: &World, walls: Vec<Wall>, escape: Vec<Wall>) -> Result<World> {
    let n = w.pos.len();
    let mut w2 = World::build(Setup {
        positions: w.pos.clone(),
        radii: w.radius.clone(),
        masses: w.mass.clone(),
        walls,
        escape,
        pp: w.pp,
        pw: w.pw,
        shear_rotation: w.shear_rotation,
        gravity: w.gravity,
        time_step_s: Some(w.dt),
        phase: "packing",
    })?;
    w2.phase = "packing";
    w2.skin = w.skin;
    w2.vel.clone_from(&w.vel);
    if w2.has_rotation() {
        w2.omega.clone_from(&w.omega);
    }
    if let Some(p) = w.pairs() {
        let hist: Vec<Pair> = p.iter().filter(|p| p.touching).map(Pair::history).collect();
        w2.restore_pairs(&hist);
    }
    let (nw_old, nw) = (w.walls.len(), w2.walls.len());
    for i in 0..n {
        for k in 0..nw_old.min(nw) {
            w2.wall_contacts[i * nw + k] = w.wall_contacts[i * nw_old + k];
            w2.wall_touching[i * nw + k] = w.wall_touching[i * nw_old + k];
        }
    }
    w2.time = w.time;
    w2.steps = w.steps;
    w2.reset_ledger();
    Ok(w2)
}

/// How a tiled bed was made (module doc, step 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TiledFrom {
    /// The tile's spec hash (its checkpoint `bed-<count>-<hash>.json`).
    pub tile_key: String,
    /// Spheres per tile.
    pub tile_count: usize,
    /// The tile's own metrics (packed directly by steps 1–6).
    pub tile_metrics: BedMetrics,
    /// The tile's compaction met its height criterion.
    pub tile_converged: bool,
    /// The joined bed before healing (seams where the tiles' side walls were).
    pub joined_metrics: BedMetrics,
    /// Which tiles are mirrored in x and in y (row by row, x fastest).
    pub mirrored: Vec<[bool; 2]>,
    /// Steps of the healing taps and rest of the joined bed.
    pub heal_steps: u64,
}

impl PackingSpec {
    /// The spec of the tile a tiled bed is made of: count/(x·y) spheres (and of the second
    /// species) in a box of (Lx/x, Ly/y, Lz); `Ok(None)` for a bed packed directly. Refused
    /// (naming `packing.tiles`) when the counts do not divide.
    pub fn tile_spec(&self) -> Result<Option<PackingSpec>> {
        let Some(t) = self.tiles else {
            return Ok(None);
        };
        let k = t.x as usize * t.y as usize;
        if t.x == 0 || t.y == 0 {
            return Err(invalid("tiled bed: x and y must be at least 1"));
        }
        if !self.count.is_multiple_of(k) {
            return Err(invalid(format!(
                "tiled bed: {} spheres do not split into {} × {} equal tiles",
                self.count, t.x, t.y
            )));
        }
        let mut tile = self.clone();
        tile.tiles = None;
        tile.count = self.count / k;
        // L/x to 12 significant digits, so that a box written as 5.69 m in 10 tiles asks
        // for the tile written as 0.569 m (5.69/10 is 0.5690000000000001 in binary).
        let side = |l: f64, k: u32| -> f64 {
            let v = l / k as f64;
            format!("{v:.11e}").parse().unwrap_or(v)
        };
        tile.inner_size_m = [
            side(self.inner_size_m[0], t.x),
            side(self.inner_size_m[1], t.y),
            self.inner_size_m[2],
        ];
        if self.second.is_some() && tile.second_count() * k != self.second_count() {
            return Err(invalid(format!(
                "tiled bed: the second species' {} spheres do not split into {k} tiles of \
                 {} (round(fraction × {}))",
                self.second_count(),
                tile.second_count(),
                tile.count
            )));
        }
        Ok(Some(tile))
    }
}

/// Mirror a polar vector (position offsets, velocities, normals, forces) in x and/or y.
fn mirror(v: V3, m: [bool; 2]) -> V3 {
    let s = |b: bool| if b { -1.0 } else { 1.0 };
    V3::new(s(m[0]) * v.x, s(m[1]) * v.y, v.z)
}

/// Mirror an axial vector (a spin): a reflection x → −x keeps ωx and flips ωy, ωz.
fn mirror_axial(w: V3, m: [bool; 2]) -> V3 {
    let s = |b: bool| if b { -1.0 } else { 1.0 };
    V3::new(s(m[1]) * w.x, s(m[0]) * w.y, s(m[0]) * s(m[1]) * w.z)
}

/// Step 7, the join: `x × y` copies of `tile` side by side, each mirrored in x and y at
/// random (seeded by the spec's seed, so the bed is not periodic), numbered species by
/// species and tile by tile (row by row), so that a tile is a compact index range, and
/// within a tile along a Morton curve ([`super::forces::morton_order`]). Pair
/// contact histories are carried (indices shifted, normals and shear forces mirrored);
/// a wall contact's shear force is kept for the outer walls only — a tile's side wall that
/// becomes a seam is gone. Velocities and spins are the tile's (mirrored).
pub fn join_tiles(spec: &PackingSpec, tile: &Bed) -> Result<Bed> {
    let (Some(t), Some(tspec)) = (spec.tiles, spec.tile_spec()?) else {
        return Err(invalid("join_tiles: the spec has no tiles"));
    };
    tile.check(&tspec)
        .map_err(|m| invalid(format!("the tile bed is unusable: {m}")))?;
    let (nx, ny) = (t.x as usize, t.y as usize);
    let nt = tspec.count;
    let [tlx, tly, _] = tspec.inner_size_m;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(spec.seed ^ 0x7469_6c65);
    let mirrored: Vec<[bool; 2]> = (0..nx * ny).map(|_| [rng.gen(), rng.gen()]).collect();
    // New index of (tile k, sphere i): species 0 of every tile, then species 1; within a
    // tile and species, along a Morton curve of the tile's centres (a tile of fewer than
    // PARALLEL_MIN_PARTICLES spheres is numbered in random placement order, a larger one is
    // already along the curve; neighbours close in memory keep a large bed's force pass in
    // cache).
    let n0 = tspec.species().iter().filter(|&&s| s == 0).count();
    let order = morton_by_species(&tspec, &tile.positions);
    let mut rank = vec![0usize; nt];
    for (r, &i) in order.iter().enumerate() {
        rank[i] = r;
    }
    let index = |k: usize, i: usize| -> usize {
        let r = rank[i];
        if r < n0 {
            k * n0 + r
        } else {
            nx * ny * n0 + k * (nt - n0) + (r - n0)
        }
    };
    let n = spec.count;
    let nw = 5 + usize::from(spec.lid_height_m.is_some());
    let mut positions = vec![V3::zeros(); n];
    let mut velocities = vec![V3::zeros(); n];
    let mut omegas = vec![V3::zeros(); n];
    let mut wall_fs = vec![V3::zeros(); n * nw];
    let mut pairs = Vec::with_capacity(tile.pairs.len() * nx * ny);
    for b in 0..ny {
        for a in 0..nx {
            let k = b * nx + a;
            let m = mirrored[k];
            let origin = V3::new(a as f64 * tlx, b as f64 * tly, 0.0);
            for i in 0..nt {
                let p = tile.positions[i];
                let local = V3::new(
                    if m[0] { tlx - p.x } else { p.x },
                    if m[1] { tly - p.y } else { p.y },
                    p.z,
                );
                let q = index(k, i);
                positions[q] = origin + local;
                velocities[q] = mirror(tile.velocities[i], m);
                omegas[q] = mirror_axial(tile.omegas[i], m);
                // Walls: floor, x = 0, x = Lx, y = 0, y = Ly, (lid).
                for w in 0..nw {
                    let big = match w {
                        1 | 2 => {
                            let low = (w == 1) != m[0];
                            let outer = if low { a == 0 } else { a == nx - 1 };
                            outer.then_some(if low { 1 } else { 2 })
                        }
                        3 | 4 => {
                            let low = (w == 3) != m[1];
                            let outer = if low { b == 0 } else { b == ny - 1 };
                            outer.then_some(if low { 3 } else { 4 })
                        }
                        _ => Some(w),
                    };
                    if let Some(bw) = big {
                        wall_fs[q * nw + bw] = mirror(tile.wall_fs[i * nw + w], m);
                    }
                }
            }
            for p in &tile.pairs {
                let (i, j) = (index(k, p.i as usize), index(k, p.j as usize));
                let mut q = *p;
                q.n = mirror(p.n, m);
                q.tangential.fs = mirror(p.tangential.fs, m);
                // A pair is stored with i < j, its normal from i to j and its shear force
                // the force on j: renumbered the other way round, both change sign.
                if i < j {
                    (q.i, q.j) = (i as u32, j as u32);
                } else {
                    (q.i, q.j) = (j as u32, i as u32);
                    q.n = -q.n;
                    q.tangential.fs = -q.tangential.fs;
                }
                pairs.push(q);
            }
        }
    }
    pairs.sort_unstable_by_key(|p| (p.i, p.j));
    let walls = box_walls(spec.inner_size_m, spec.lid_height_m);
    let radii = spec.radii();
    let metrics = BedMetrics::of(&positions, &radii, spec.inner_size_m, &walls);
    Ok(Bed {
        spec: spec.clone(),
        positions,
        velocities,
        omegas,
        pairs,
        wall_fs,
        unbalanced_ratio: tile.unbalanced_ratio,
        mean_unbalanced_force_n: tile.mean_unbalanced_force_n,
        mean_contact_force_n: tile.mean_contact_force_n,
        steps: tile.steps,
        bed_top_m: metrics.top_m,
        compaction: tile.compaction.clone(),
        tiled_from: Some(TiledFrom {
            tile_key: tspec.key_hash(),
            tile_count: nt,
            tile_metrics: tile.metrics,
            tile_converged: tile.compaction.converged,
            joined_metrics: metrics,
            mirrored,
            heal_steps: 0,
        }),
        metrics,
    })
}

/// Step 7, the heal: the joined bed is tapped `tiles.taps` times by the compaction
/// protocol's tap (step 4, relaxing without local damping after each) and brought to rest
/// (step 6), so that spheres that leant on a tile's side wall settle into the seam.
pub fn heal(joined: Bed) -> Result<Bed> {
    let spec = joined.spec.clone();
    let taps = spec.tiles.map_or(0, |t| t.taps);
    let walls = box_walls(spec.inner_size_m, spec.lid_height_m);
    let escape = escape_planes(
        &walls,
        spec.lid_height_m
            .is_none()
            .then_some(spec.inner_size_m[2] * 10.0 + 1.0),
    );
    let mut world = joined.world(walls.clone(), escape, Some(spec.time_step_s))?;
    world.phase = "packing";
    world.skin = 0.1 * spec.max_radius_m();
    world.local_damping = 0.0;
    let n = spec.count;
    let c = &spec.compaction;
    let (d, m_mean) = spec.mean_diameter_mass();
    let ke_limit = c.kinetic_tolerance * n as f64 * m_mean * G * d;
    let mut log = joined.compaction.clone();
    let before = 2.0 * mean_z(&world);
    let mut heights = Vec::new();
    let mut bar = crate::progress::Progress::new("healing tiles", taps as u64 + 1, "taps");
    for k in 0..taps {
        bar.set(k as u64);
        heights.push(tap(&mut world, c, ke_limit)?);
    }
    bar.set(taps as u64);
    let at_rest = relax(&mut world, ke_limit, c.relax_max_s.max(1.0))?;
    let radii = spec.radii();
    let metrics = BedMetrics::of(&world.pos, &radii, spec.inner_size_m, &walls);
    // Converged: the tile's compaction converged and the last heal tap moved H by less
    // than the height tolerance (the tile's criterion allows that drift over a window of
    // taps; here it is asked of one).
    let last_drift = heights
        .len()
        .checked_sub(2)
        .map(|k| (heights[k + 1] - heights[k]).abs() / d)
        .or_else(|| heights.last().map(|h| (h - before).abs() / d));
    log.converged = log.converged && last_drift.is_none_or(|x| x < c.height_tolerance);
    log.height_before_m = before;
    log.taps = heights.len() as u32;
    log.heights_m = heights;
    log.final_drift_d = last_drift;
    log.final_kinetic_j = kinetic_j(&world);
    log.kinetic_limit_j = ke_limit;
    log.at_rest = at_rest;
    let mut from = joined.tiled_from.clone();
    if let Some(f) = from.as_mut() {
        f.heal_steps = world.steps;
    }
    let steps = joined.steps + world.steps;
    let bed = Bed::of_world(&world, spec, steps, log, metrics, from);
    bed.check(&bed.spec).map_err(|m| {
        invalid(format!(
            "the healed tiled bed is unusable (not cached): {m}; its packing fraction is {:.3}",
            bed.metrics.packing_fraction
        ))
    })?;
    Ok(bed)
}

/// Where the checkpoint for `spec` lives in `dir`.
pub fn bed_path(dir: &Path, spec: &PackingSpec) -> PathBuf {
    dir.join(format!("bed-{}-{}.json", spec.count, spec.key_hash()))
}

/// The default bed cache: `$GRAINRIG_BED_CACHE`, else `$XDG_CACHE_HOME/grainrig/beds`, else
/// `$HOME/.cache/grainrig/beds`, else `grainrig-beds` under the system temporary directory.
pub fn default_cache_dir() -> PathBuf {
    let env = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(d) = env("GRAINRIG_BED_CACHE") {
        return d;
    }
    if let Some(d) = env("XDG_CACHE_HOME") {
        return d.join("grainrig").join("beds");
    }
    if let Some(h) = env("HOME") {
        return h.join(".cache").join("grainrig").join("beds");
    }
    std::env::temp_dir().join("grainrig-beds")
}

/// A bed found or prepared for a spec.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The bed.
    pub bed: Bed,
    /// True when this call packed it.
    pub regenerated: bool,
    /// Its checkpoint file (read, or written).
    pub file: PathBuf,
    /// Why a checkpoint found was not used (re-packed), if one was.
    pub note: Option<String>,
}

/// Read and check the checkpoint at `path`: `Ok(None)` when there is none, `Err(reason)`
/// when it is unreadable or does not match `spec` (never a panic).
pub fn read_checked(path: &Path, spec: &PackingSpec) -> std::result::Result<Option<Bed>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read it ({e})")),
    };
    let bed: Bed =
        serde_json::from_str(&text).map_err(|e| format!("not a bed checkpoint ({e})"))?;
    bed.check(spec)?;
    Ok(Some(bed))
}

/// Find a valid checkpoint for `spec` in `shipped` (read only) or `cache`, else pack the
/// bed and save it in `cache`. A checkpoint that is corrupt or does not match the spec is
/// re-packed, with the reason in [`Loaded::note`]; a packed bed that fails [`Bed::check`] is
/// an error and is never saved.
pub fn find_or_pack(spec: &PackingSpec, shipped: Option<&Path>, cache: &Path) -> Result<Loaded> {
    spec.check_fits()?;
    let mut notes = Vec::new();
    let dirs = shipped
        .map(|d| ("shipped bed", d))
        .into_iter()
        .chain(std::iter::once(("cached bed", cache)));
    for (kind, dir) in dirs {
        let path = bed_path(dir, spec);
        match read_checked(&path, spec) {
            Ok(Some(bed)) => {
                return Ok(Loaded {
                    bed,
                    regenerated: false,
                    file: path,
                    note: (!notes.is_empty()).then(|| notes.join("; ")),
                })
            }
            Ok(None) => {}
            Err(why) => notes.push(format!("{kind} {} not used: {why}", path.display())),
        }
    }
    let bed = match spec.tile_spec()? {
        // The tile comes from the shipped beds or the cache too (and is cached when packed).
        Some(tile) => heal(join_tiles(spec, &find_or_pack(&tile, shipped, cache)?.bed)?)?,
        None => pack(spec)?,
    };
    let file = bed_path(cache, spec);
    save(&bed, &file)?;
    Ok(Loaded {
        bed,
        regenerated: true,
        file,
        note: (!notes.is_empty()).then(|| format!("{}; re-packed", notes.join("; "))),
    })
}

/// Load the checkpoint for `spec` from `dir` if it exists and passes [`Bed::check`], else
/// pack and save it there (a scratch directory as both shipped beds and cache). Returns the
/// bed and whether it was (re)generated.
pub fn load_or_pack(spec: &PackingSpec, dir: &Path) -> Result<(Bed, bool)> {
    let l = find_or_pack(spec, None, dir)?;
    Ok((l.bed, l.regenerated))
}

/// Save a bed (atomically).
pub fn save(bed: &Bed, path: &Path) -> Result<()> {
    let s = serde_json::to_string(bed).map_err(|e| invalid(format!("serialising bed: {e}")))?;
    crate::io::write_atomic(path, s.as_bytes())
}

impl Bed {
    /// The checkpoint of a packing world at rest: its state, touching contacts' history,
    /// wall shear forces and force balance, with the record of how it was made.
    fn of_world(
        world: &World,
        spec: PackingSpec,
        steps: u64,
        compaction: CompactionLog,
        metrics: BedMetrics,
        tiled_from: Option<TiledFrom>,
    ) -> Bed {
        let n = world.pos.len();
        let st = world.stats;
        Bed {
            spec,
            positions: world.pos.clone(),
            velocities: world.vel.clone(),
            omegas: world.omega.clone(),
            pairs: world
                .pairs()
                .map(|p| p.iter().filter(|p| p.touching).map(Pair::history).collect())
                .unwrap_or_default(),
            wall_fs: world
                .wall_contacts
                .iter()
                .map(|c| c.tangential.fs)
                .collect(),
            unbalanced_ratio: st.unbalanced_ratio(n),
            mean_unbalanced_force_n: st.unbalanced_force_sum_n / n.max(1) as f64,
            mean_contact_force_n: st.mean_contact_force_n(),
            steps,
            bed_top_m: metrics.top_m,
            compaction,
            metrics,
            tiled_from,
        }
    }

    /// The same bed with its spheres renumbered: sphere `order[k]` becomes sphere k (`order`
    /// a permutation of 0..N that keeps every species' index range, as the spec assigns
    /// species by index). Each pair history moves with its spheres; where the new numbers
    /// swap a pair's ends (i < j holds in the list) its normal and its stored shear force
    /// (the force on the second sphere) change sign. Metrics and logs are unchanged: nothing
    /// moves.
    pub fn renumbered(mut self, order: &[usize]) -> Bed {
        let n = self.positions.len();
        debug_assert_eq!(order.len(), n);
        let mut rank = vec![0usize; n];
        for (k, &i) in order.iter().enumerate() {
            rank[i] = k;
        }
        let take = |v: &[V3]| -> Vec<V3> { order.iter().map(|&i| v[i]).collect() };
        self.positions = take(&self.positions);
        self.velocities = take(&self.velocities);
        self.omegas = take(&self.omegas);
        let nw = self.wall_fs.len() / n.max(1);
        self.wall_fs = order
            .iter()
            .flat_map(|&i| self.wall_fs[i * nw..(i + 1) * nw].iter().copied())
            .collect();
        for p in &mut self.pairs {
            let (a, b) = (rank[p.i as usize] as u32, rank[p.j as usize] as u32);
            if a < b {
                (p.i, p.j) = (a, b);
            } else {
                (p.i, p.j) = (b, a);
                p.n = -p.n;
                p.tangential.fs = -p.tangential.fs;
            }
        }
        self.pairs.sort_unstable_by_key(|p| (p.i, p.j));
        self
    }

    /// Check the checkpoint against the spec a run asks for: the same spec, the counts of
    /// every per-sphere list, finite numbers throughout, every centre inside the box (below
    /// the lid when there is one; an open box's bed may rise above the rim by at most one
    /// diameter) and no overlap deeper than [`MAX_OVERLAP_FRACTION`] of the radius. The
    /// reason is returned when it fails.
    pub fn check(&self, spec: &PackingSpec) -> std::result::Result<(), String> {
        let n = spec.count;
        if self.spec != *spec {
            let what = if self.spec.count != spec.count {
                format!("{} spheres, the scene has {}", self.spec.count, spec.count)
            } else if self.spec.radius_m != spec.radius_m {
                format!(
                    "radius {} m, the scene's is {} m",
                    self.spec.radius_m, spec.radius_m
                )
            } else if self.spec.inner_size_m != spec.inner_size_m {
                format!(
                    "box {:?} m, the scene's is {:?} m",
                    self.spec.inner_size_m, spec.inner_size_m
                )
            } else {
                "packing parameters differ from the scene's".to_string()
            };
            return Err(format!("made for another scene: {what}"));
        }
        let lens = [
            ("positions", self.positions.len(), n),
            ("velocities", self.velocities.len(), n),
            ("omegas", self.omegas.len(), n),
        ];
        for (what, got, want) in lens {
            if got != want {
                return Err(format!("{got} {what} for {want} spheres"));
            }
        }
        let nw = 5 + usize::from(spec.lid_height_m.is_some());
        if self.wall_fs.len() != n * nw {
            return Err(format!(
                "{} wall contact states, expected {} ({n} spheres × {nw} walls)",
                self.wall_fs.len(),
                n * nw
            ));
        }
        let finite = |v: &V3| v.iter().all(|x| x.is_finite());
        for (what, list) in [
            ("position", &self.positions),
            ("velocity", &self.velocities),
            ("spin", &self.omegas),
            ("wall shear force", &self.wall_fs),
        ] {
            if let Some(i) = list.iter().position(|v| !finite(v)) {
                return Err(format!(
                    "{what} {i} is not finite: {:?}",
                    list[i].as_slice()
                ));
            }
        }
        for p in &self.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            if i >= n || j >= n || i == j {
                return Err(format!("contact history names spheres {i}, {j} of {n}"));
            }
            if !(finite(&p.n) && finite(&p.tangential.fs)) {
                return Err(format!("contact history of spheres {i}, {j} is not finite"));
            }
        }
        let [lx, ly, lz] = spec.inner_size_m;
        let radii = spec.radii();
        for (i, p) in self.positions.iter().enumerate() {
            let r = radii.get(i).copied().unwrap_or(spec.radius_m);
            let tol = MAX_OVERLAP_FRACTION * r;
            let ceiling = match spec.lid_height_m {
                Some(h) => h - r + tol,
                None => lz + r,
            };
            let inside = p.x >= r - tol
                && p.x <= lx - r + tol
                && p.y >= r - tol
                && p.y <= ly - r + tol
                && p.z >= r - tol
                && p.z <= ceiling;
            if !inside {
                return Err(format!(
                    "sphere {i} at ({:.4}, {:.4}, {:.4}) m is not inside the {lx} × {ly} × {lz} m \
                     box{}",
                    p.x,
                    p.y,
                    p.z,
                    if spec.lid_height_m.is_some() {
                        " under its lid"
                    } else {
                        " (open top: at most one diameter above the rim)"
                    }
                ));
            }
        }
        let walls = box_walls(spec.inner_size_m, spec.lid_height_m);
        let m = BedMetrics::of(&self.positions, &radii, spec.inner_size_m, &walls);
        if m.max_overlap_fraction > MAX_OVERLAP_FRACTION {
            return Err(format!(
                "spheres overlap by {:.1} % of their radius (limit {:.0} %)",
                100.0 * m.max_overlap_fraction,
                100.0 * MAX_OVERLAP_FRACTION
            ));
        }
        // Its packing step must pass today's time-step limit on its own contacts: a bed
        // packed under a laxer limit (before the damped limit of eq 6-17) is re-packed.
        if let Some(limit) = self
            .world(walls, Vec::new(), None)
            .ok()
            .and_then(|w| w.limit)
        {
            if spec.time_step_s > limit.max_step_s() {
                return Err(format!(
                    "it was packed at {:.3e} s, above the stable limit {:.3e} s of its own \
                     contacts (eq 6-17 with damping)",
                    spec.time_step_s,
                    limit.max_step_s()
                ));
            }
        }
        Ok(())
    }

    /// A world holding this bed under contact laws `pp`, `pw` (any [`crate::contact::ContactLaw`]), in a box
    /// with `walls`: positions, velocities and spins restored, every touching contact given
    /// its law's settled state ([`World::settle_contacts`]; the linear law's shear history
    /// is not carried into another law).
    pub fn world_with<L: crate::contact::ContactLaw>(
        &self,
        pp: L,
        pw: L,
        walls: Vec<Wall>,
        escape: Vec<Wall>,
        time_step_s: Option<f64>,
    ) -> Result<World<L>> {
        let mut w = self.shell(pp, pw, walls, escape, time_step_s)?;
        w.settle_contacts();
        w.reset_ledger();
        Ok(w)
    }

    /// The bed's bodies, velocities and spins in a world under `pp`, `pw` (contacts fresh).
    fn shell<L: crate::contact::ContactLaw>(
        &self,
        pp: L,
        pw: L,
        walls: Vec<Wall>,
        escape: Vec<Wall>,
        time_step_s: Option<f64>,
    ) -> Result<World<L>> {
        let mut w = World::build(Setup {
            positions: self.positions.clone(),
            radii: self.spec.radii(),
            masses: self.spec.masses(),
            walls,
            escape,
            pp,
            pw,
            shear_rotation: self.spec.options.shear_rotation,
            gravity: V3::from(self.spec.gravity_m_s2),
            time_step_s,
            phase: "shaking",
        })?;
        if self.spec.second.is_some() {
            // The automatic step is taken again once the species' own contacts are known.
            let automatic = time_step_s.is_none();
            if automatic {
                w.dt = 0.0;
            }
            w.set_species(self.spec.species())?;
            if automatic {
                w.dt = w.limit.map_or(1e-5, |l| l.default_step_s());
                w.pp.prepare(w.dt);
                w.pw.prepare(w.dt);
            }
        }
        if w.has_rotation() {
            w.omega.clone_from(&self.omegas);
        }
        w.vel.clone_from(&self.velocities);
        Ok(w)
    }

    /// A world holding this bed in a box with `walls` (the open box's five walls first, then
    /// an optional lid), restoring velocities, spins and contact history.
    pub fn world(
        &self,
        walls: Vec<Wall>,
        escape: Vec<Wall>,
        time_step_s: Option<f64>,
    ) -> Result<World> {
        let n = self.positions.len();
        let tension = self.spec.options.normal_tension;
        let (pp, pw) = (self.spec.pp.law(tension), self.spec.pw.law(tension));
        let mut w = self.shell(pp, pw, walls, escape, time_step_s)?;
        w.restore_pairs(&self.pairs);
        let nw_old = self.wall_fs.len().checked_div(n).unwrap_or(0);
        let nw = w.walls.len();
        for i in 0..n {
            for k in 0..nw_old.min(nw) {
                if let Some(f) = self.wall_fs.get(i * nw_old + k) {
                    w.wall_contacts[i * nw + k].tangential.fs = *f;
                }
            }
        }
        w.reset_ledger();
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cell-grid placement takes exactly the decisions of the definition it replaces —
    /// accept a random centre when it is at least 2r₀ from every centre placed so far, checked
    /// against all of them — on the thesis's 200 spheres and on 3000 in a box whose fill
    /// needs many rejections; the result is bit-identical.
    #[test]
    fn grid_placement_equals_the_all_pairs_definition() {
        fn all_pairs(spec: &PackingSpec) -> Vec<V3> {
            let r0 = spec.radius_m * spec.initial_radius_fraction;
            let [lx, ly, lz] = spec.inner_size_m;
            let vol = spec.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r0.powi(3) / 0.25;
            let h = lz.max(vol / (lx * ly) + 2.0 * r0);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(spec.seed);
            let mut out: Vec<V3> = Vec::new();
            while out.len() < spec.count {
                let p = V3::new(
                    rng.gen_range(r0..lx - r0),
                    rng.gen_range(r0..ly - r0),
                    rng.gen_range(r0..(h - r0).max(r0 * 1.000001)),
                );
                if out.iter().all(|q| (q - p).norm_squared() >= 4.0 * r0 * r0) {
                    out.push(p);
                }
            }
            out
        }
        let mut big = PackingSpec::thesis(3000, 7);
        big.inner_size_m = [0.3, 0.2, 0.04];
        for spec in [PackingSpec::thesis(200, 1), big] {
            let got = place(&spec).unwrap();
            let want = all_pairs(&spec);
            assert_eq!(got.len(), spec.count);
            assert!(got == want, "{} spheres: placements differ", spec.count);
        }
    }
}
