//! Fast fill of a large bed: spheres on a square lattice from the floor up, numbered along
//! a space-filling curve.
//!
//! The random sequential placement of section 6.3 ([`super::packing`]) tests each new
//! sphere against all placed ones and then grows and settles them from 0.66 R; its cost
//! grows faster than the count (20 000 spheres: minutes). A lattice fill places `count`
//! spheres at once: layer by layer on a square grid of pitch 2R(1 + gap) inside the box,
//! each centre nudged by a seeded random offset of at most `gap`·R in x and y so that the
//! columns topple into a disordered bed when gravity acts. The spheres start apart, so the
//! bed settles under gravity and the contact laws alone.
//!
//! The particles are numbered along a Morton curve ([`super::forces::morton_order`]) so that
//! neighbours are close in memory and each force domain of a large bed is a compact region.

use super::engine::{Pair, Prescribed, Setup, World, WorldSpec};
use super::forces::morton_order;
use super::motion::AtRest;
use super::packing::{box_walls, escape_planes, Bed, PackingSpec};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

type V3 = Vector3<f64>;

/// Centres of `count` spheres of radius `radius_m` on a square lattice of pitch
/// 2R(1 + `gap`) filling the box floor `inner_size_m[0]` × `inner_size_m[1]` layer by layer
/// upwards (as high as needed: an open box), each nudged in x and y by a seeded offset of at
/// most `gap`·R/2, numbered along a Morton curve. `None` if not even one sphere fits across
/// the floor.
pub fn lattice_positions(
    count: usize,
    radius_m: f64,
    inner_size_m: [f64; 3],
    gap: f64,
    seed: u64,
) -> Option<Vec<V3>> {
    let pitch = 2.0 * radius_m * (1.0 + gap);
    let nudge = 0.5 * gap * radius_m;
    // Whole spheres, nudged, stay off the side walls.
    let per =
        |l: f64| (((l - 2.0 * (radius_m + nudge)) / pitch).floor() as i64 + 1).max(0) as usize;
    let (nx, ny) = (per(inner_size_m[0]), per(inner_size_m[1]));
    if nx == 0 || ny == 0 {
        return None;
    }
    // Centre the grid on the floor.
    let x0 = 0.5 * (inner_size_m[0] - (nx - 1) as f64 * pitch);
    let y0 = 0.5 * (inner_size_m[1] - (ny - 1) as f64 * pitch);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    'fill: for layer in 0.. {
        for iy in 0..ny {
            for ix in 0..nx {
                if out.len() == count {
                    break 'fill;
                }
                let (dx, dy) = if nudge > 0.0 {
                    (rng.gen_range(-nudge..nudge), rng.gen_range(-nudge..nudge))
                } else {
                    (0.0, 0.0)
                };
                out.push(V3::new(
                    x0 + ix as f64 * pitch + dx,
                    y0 + iy as f64 * pitch + dy,
                    radius_m * (1.0 + gap) + layer as f64 * pitch,
                ));
            }
        }
    }
    let order = morton_order(&out, 2.0 * radius_m);
    Some(order.into_iter().map(|k| out[k]).collect())
}

/// Fill and settle a bed of `spec.count` spheres: [`lattice_positions`] (gap 2 % of the
/// diameter, `spec.seed`), then the settling of section 6.3 as [`super::packing::pack`] does
/// it (PFC local damping `spec.local_damping`, step `spec.time_step_s`, until the mean
/// unbalanced force is below `spec.unbalanced_ratio` of the mean contact force, checked every
/// 50 steps), without the growth phase: the spheres start at full size and apart. The
/// result is a [`Bed`] for `spec`, which [`super::packing::load_or_pack`] reuses once saved
/// at [`super::packing::bed_path`]. Uses the world's threads for large beds.
///
/// Not yet fit for use: a 2 000-sphere lattice bed had not met the default criterion
/// (1e-4) after more than a minute of CPU time, longer than the random packing of
/// section 6.3 takes for that count (66 s wall on a loaded machine); the settling from a
/// lattice needs its own criterion or a shaking phase to break the columns.
pub fn lattice_bed(spec: &PackingSpec) -> Result<Bed> {
    let inner = spec.inner_size_m;
    let positions = lattice_positions(spec.count, spec.radius_m, inner, 0.02, spec.seed)
        .ok_or_else(|| {
            Error::Invalid(format!(
                "no sphere of radius {} m fits across the box floor {} × {} m",
                spec.radius_m, inner[0], inner[1]
            ))
        })?;
    let n = positions.len();
    let top = positions.iter().map(|p| p.z).fold(0.0, f64::max) + spec.radius_m;
    let walls = box_walls(inner, None);
    let escape = escape_planes(&walls, Some(top.max(inner[2]) * 10.0 + 1.0));
    let mut world = World::build(Setup {
        phase: "packing",
        ..WorldSpec {
            positions,
            radii: vec![spec.radius_m; n],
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
    world.skin = 0.1 * spec.radius_m;
    world.local_damping = spec.local_damping;
    let rest = AtRest;
    let mut driver = Prescribed(&rest);
    let mut steps = 0u64;
    loop {
        world.step(&mut driver)?;
        steps += 1;
        let ratio = world.stats.unbalanced_ratio(n);
        if steps.is_multiple_of(50) && ratio < spec.unbalanced_ratio {
            break;
        }
        if steps >= spec.max_steps {
            return Err(Error::Simulation {
                time_s: world.time,
                particle: None,
                message: format!(
                    "lattice bed did not settle in {steps} steps: unbalanced/contact force ratio \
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
