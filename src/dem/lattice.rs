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

use super::forces::morton_order;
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
