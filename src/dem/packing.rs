//! Packing and settling (thesis section 6.3) and the settled-bed checkpoint.
//!
//! 1. Random sequential placement of spheres at a reduced radius (default 0.66 R, "found by
//!    trial and error" in the thesis) without overlap, up to 2×10⁶ attempts, inside the box
//!    (up to its height, or higher for an open box if the reduced spheres do not fit).
//! 2. Growth back to full size (× 1/0.66) over `growth_steps` while falling under gravity.
//! 3. Settling until the mean unbalanced force is small against the mean contact force
//!    (thesis: 5.36e-9 N against 2.78e-2 N). To get there in a few thousand steps the packing
//!    uses PFC-style local damping (default 0.7, PFC's default) and a larger step than the
//!    shaking phase; neither is used while shaking.
//!
//! The settled bed (positions, velocities, spins, contact shear history) is saved as a JSON
//! checkpoint named after a hash of everything that shapes it, so a later run with the same
//! parameters reuses it and a changed parameter regenerates it. Packing is sequential and
//! seeded (ChaCha8), hence identical for a seed whatever the thread count.

use super::engine::{Pair, Prescribed, Setup, Wall, World, WorldSpec};
use super::motion::AtRest;
use super::params::{ContactOptions, PairParams};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

type V3 = Vector3<f64>;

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
        }
    }

    /// A stable 64-bit FNV-1a hash of the spec (its JSON form), for checkpoint names.
    pub fn key_hash(&self) -> String {
        let s = serde_json::to_string(self).unwrap_or_default();
        let mut h: u64 = 0xcbf29ce484222325;
        for b in s.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
        format!("{h:016x}")
    }
}

/// A settled bed: the checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Wall contact shear forces per (particle, wall of the open box).
    pub wall_fs: Vec<V3>,
    /// Mean unbalanced force / mean contact force at the end.
    pub unbalanced_ratio: f64,
    /// Mean unbalanced force per particle, N.
    pub mean_unbalanced_force_n: f64,
    /// Mean contact force, N.
    pub mean_contact_force_n: f64,
    /// Packing steps taken.
    pub steps: u64,
    /// Height of the highest sphere top, m.
    pub bed_top_m: f64,
}

/// The five walls of an open box with interior [0,Lx]×[0,Ly]×[0,∞), plus a lid at `lid_z`.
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

/// Random placement at the reduced radius (step 1).
pub fn place(spec: &PackingSpec) -> Result<Vec<V3>> {
    let r0 = spec.radius_m * spec.initial_radius_fraction;
    let [lx, ly, lz] = spec.inner_size_m;
    if !(lx > 2.0 * r0 && ly > 2.0 * r0 && lz > 0.0) {
        return Err(invalid(format!(
            "box {lx} × {ly} × {lz} m is too small for spheres of radius {r0} m"
        )));
    }
    // Fill up to the box height, or higher (open top) so the reduced spheres take ≤ 25 %.
    let vol_needed = spec.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r0.powi(3) / 0.25;
    let h = lz.max(vol_needed / (lx * ly) + 2.0 * r0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(spec.seed);
    let mut out: Vec<V3> = Vec::with_capacity(spec.count);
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
        let p = V3::new(
            rng.gen_range(r0..lx - r0),
            rng.gen_range(r0..ly - r0),
            rng.gen_range(r0..(h - r0).max(r0 * 1.000001)),
        );
        let min_d2 = 4.0 * r0 * r0;
        if out.iter().all(|q| (q - p).norm_squared() >= min_d2) {
            out.push(p);
        }
    }
    Ok(out)
}

/// Place, grow and settle (steps 1–3).
pub fn pack(spec: &PackingSpec) -> Result<Bed> {
    let positions = place(spec)?;
    let n = positions.len();
    let walls = box_walls(spec.inner_size_m, None);
    let escape = escape_planes(&walls, Some(spec.inner_size_m[2] * 10.0 + 1.0));
    let r0 = spec.radius_m * spec.initial_radius_fraction;
    let mut world = World::build(Setup {
        phase: "packing",
        ..WorldSpec {
            positions,
            radii: vec![r0; n],
            masses: vec![spec.mass_kg; n],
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
    world.skin = 0.1 * spec.radius_m;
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
        for i in 0..n {
            world.set_radius(i, spec.radius_m * f);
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
    let st = world.stats;
    let bed_top_m = (0..n)
        .map(|i| world.pos[i].z + world.radius[i])
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(Bed {
        spec: spec.clone(),
        positions: world.pos.clone(),
        velocities: world.vel.clone(),
        omegas: world.omega.clone(),
        pairs: world
            .pairs
            .as_ref()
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
        bed_top_m,
    })
}

/// Where the checkpoint for `spec` lives in `dir`.
pub fn bed_path(dir: &Path, spec: &PackingSpec) -> PathBuf {
    dir.join(format!("bed-{}-{}.json", spec.count, spec.key_hash()))
}

/// Load the checkpoint for `spec` from `dir` if it exists and matches, else pack and save it.
/// Returns the bed and whether it was (re)generated.
pub fn load_or_pack(spec: &PackingSpec, dir: &Path) -> Result<(Bed, bool)> {
    let path = bed_path(dir, spec);
    if let Ok(text) = std::fs::read_to_string(&path) {
        if let Ok(bed) = serde_json::from_str::<Bed>(&text) {
            if bed.spec == *spec && bed.positions.len() == spec.count {
                return Ok((bed, false));
            }
        }
    }
    let bed = pack(spec)?;
    save(&bed, &path)?;
    Ok((bed, true))
}

/// Save a bed (atomically).
pub fn save(bed: &Bed, path: &Path) -> Result<()> {
    let s = serde_json::to_string(bed).map_err(|e| invalid(format!("serialising bed: {e}")))?;
    crate::io::write_atomic(path, s.as_bytes())
}

impl Bed {
    /// A world holding this bed in a box with `walls` (the open box's five walls first, then
    /// an optional lid), restoring velocities, spins and contact history.
    pub fn world(
        &self,
        walls: Vec<Wall>,
        escape: Vec<Wall>,
        time_step_s: Option<f64>,
    ) -> Result<World> {
        let n = self.positions.len();
        let mut w = World::new(WorldSpec {
            positions: self.positions.clone(),
            radii: vec![self.spec.radius_m; n],
            masses: vec![self.spec.mass_kg; n],
            walls,
            escape,
            pp: self.spec.pp,
            pw: self.spec.pw,
            options: self.spec.options,
            gravity: V3::from(self.spec.gravity_m_s2),
            time_step_s,
        })?;
        if w.has_rotation() {
            w.omega.clone_from(&self.omegas);
        }
        w.vel.clone_from(&self.velocities);
        w.restore_pairs(&self.pairs);
        let nw_old = 5;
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
