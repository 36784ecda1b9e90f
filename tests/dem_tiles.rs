//! Large beds made of tiles (packing step 7, issue 11): the joined bed is the tiles
//! mirrored and shifted — checked against the transformation written out here and against
//! the geometry (every carried contact normal points along its pair's centres); the healed
//! bed is at rest, inside the box and checked; the scenes of 20 000 and 200 000 spheres ask
//! for exactly the tiles the smaller scenes pack (the 20 000-sphere bed is served by the
//! shipped main bed); counts that do not split are refused naming `packing.tiles`; the
//! bed metrics' cell search gives the all-pairs counts.

mod common;

use grainrig::dem::packing::{self, box_walls, BedMetrics, PackingSpec, Tiling};
use grainrig::scene::SceneDoc;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// 24 Table 7.1 spheres in a 50 mm cube (seconds to prepare), and a 2 × 2 bed of them.
fn tile_and_big() -> (PackingSpec, PackingSpec) {
    let mut t = PackingSpec::thesis(24, 5);
    t.inner_size_m = [0.05, 0.05, 0.05];
    t.growth_steps = 1000;
    let mut big = t.clone();
    big.count = 96;
    big.inner_size_m = [0.10, 0.10, 0.05];
    big.tiles = Some(Tiling {
        x: 2,
        y: 2,
        taps: 1,
    });
    (t, big)
}

#[test]
fn joined_bed_is_the_tiles_mirrored_and_its_contacts_follow_the_geometry() {
    let (tspec, big) = tile_and_big();
    assert_eq!(big.tile_spec().unwrap().as_ref(), Some(&tspec));
    let tile = packing::pack(&tspec).unwrap();
    let joined = packing::join_tiles(&big, &tile).unwrap();
    let from = joined.tiled_from.as_ref().unwrap();
    assert_eq!(joined.positions.len(), 96);
    assert_eq!(from.mirrored.len(), 4);
    // The transformation written out: tile (a, b) at (0.05 a, 0.05 b), x ↦ 0.05 − x when
    // mirrored in x, y likewise; velocities' x (y) components flip with it. Tile k holds
    // indices 24k..24k+24 (in its own order, found here by position).
    for b in 0..2 {
        for a in 0..2 {
            let k = b * 2 + a;
            let [mx, my] = from.mirrored[k];
            let mut seen = [false; 24];
            for i in 0..24 {
                let p = tile.positions[i];
                let x = if mx { 0.05 - p.x } else { p.x } + 0.05 * a as f64;
                let y = if my { 0.05 - p.y } else { p.y } + 0.05 * b as f64;
                let want = V3::new(x, y, p.z);
                let q = (k * 24..k * 24 + 24)
                    .find(|&q| (joined.positions[q] - want).norm() < 1e-15)
                    .unwrap_or_else(|| panic!("tile {k} sphere {i} not at {want:?}"));
                assert!(!seen[q - k * 24]);
                seen[q - k * 24] = true;
                let v = tile.velocities[i];
                let w = joined.velocities[q];
                assert_eq!(w.x, if mx { -v.x } else { v.x });
                assert_eq!(w.y, if my { -v.y } else { v.y });
                assert_eq!(w.z, v.z);
            }
        }
    }
    // Numbered along a Morton curve within a tile: consecutive spheres are closer than in
    // the tile's random placement order.
    let hop = |p: &[V3]| p.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>() / 23.0;
    assert!(
        hop(&joined.positions[..24]) < 0.8 * hop(&tile.positions),
        "{} vs {}",
        hop(&joined.positions[..24]),
        hop(&tile.positions)
    );
    // Not all four tiles the same way round (seed 5): the bed is not periodic.
    assert!(from.mirrored.iter().any(|m| *m != from.mirrored[0]));
    // Every carried contact, four per tile contact, each with i < j, and each normal still
    // points from i to j in the joined geometry (a wrong mirror of n, or a pair renumbered
    // the other way round without turning n, would point elsewhere).
    assert_eq!(joined.pairs.len(), 4 * tile.pairs.len());
    assert!(joined.pairs.iter().all(|p| p.i < p.j));
    for p in joined.pairs.iter().filter(|p| p.touching) {
        let d = joined.positions[p.j as usize] - joined.positions[p.i as usize];
        let cos = d.normalize().dot(&p.n);
        assert!(cos > 1.0 - 1e-6, "pair {} {}: cos {cos}", p.i, p.j);
    }
    // Shear forces mirrored, not lost: the same total magnitude, four times.
    let mag = |b: &packing::Bed| b.pairs.iter().map(|p| p.tangential.fs.norm()).sum::<f64>();
    assert!((mag(&joined) - 4.0 * mag(&tile)).abs() <= 1e-12 * mag(&joined).max(1e-30));
    // Inside the big box, no overlap deeper than the tile's own, same height as the tile.
    joined.check(&big).unwrap();
    assert!(
        joined.metrics.max_overlap_fraction <= tile.metrics.max_overlap_fraction * (1.0 + 1e-9)
    );
    assert!((joined.metrics.bed_height_m - tile.metrics.bed_height_m).abs() < 1e-12);
}

#[test]
fn healed_tiled_bed_is_at_rest_inside_the_box_and_checked() {
    let (_, big) = tile_and_big();
    let bed = packing::pack(&big).unwrap();
    let from = bed.tiled_from.as_ref().unwrap();
    println!(
        "tile phi {:.4}, joined {:.4}, healed {:.4}; H {:.5} -> {:.5}; heal steps {}",
        from.tile_metrics.packing_fraction,
        from.joined_metrics.packing_fraction,
        bed.metrics.packing_fraction,
        from.joined_metrics.bed_height_m,
        bed.metrics.bed_height_m,
        from.heal_steps
    );
    assert_eq!(bed.positions.len(), 96);
    assert!(bed.compaction.at_rest, "{:?}", bed.compaction);
    assert!(bed.compaction.final_kinetic_j < bed.compaction.kinetic_limit_j);
    assert_eq!(bed.compaction.taps, 1);
    assert!(from.heal_steps > 0);
    bed.check(&big).unwrap();
    // The heal settles spheres into the seams: the bed does not rise, and moves by less
    // than a diameter.
    let d = 2.0 * big.radius_m;
    let dh = bed.metrics.bed_height_m - from.joined_metrics.bed_height_m;
    assert!(dh < 1e-4 * d && dh > -d, "height change {dh} m");
}

/// A reflection mirrors polar vectors and flips an axial one (a spin) so that cross
/// products stay cross products: a sphere rolling without slip on the floor still rolls
/// without slip in a mirrored tile (its contact point at rest: v + ω × (−r ẑ) = 0).
#[test]
fn mirrored_spins_keep_rolling_without_slip() {
    let (tspec, big) = tile_and_big();
    let mut tile = packing::pack(&tspec).unwrap();
    let r = tspec.radius_m;
    // Give every sphere of the tile a rolling state: v = (0.3, −0.2, 0), ω with v = r (ωy, −ωx).
    for (v, w) in tile.velocities.iter_mut().zip(tile.omegas.iter_mut()) {
        *v = V3::new(0.3, -0.2, 0.0);
        *w = V3::new(0.2 / r, 0.3 / r, 0.7);
        assert!((*v + w.cross(&V3::new(0.0, 0.0, -r))).norm() < 1e-12);
    }
    let joined = packing::join_tiles(&big, &tile).unwrap();
    for (v, w) in joined.velocities.iter().zip(&joined.omegas) {
        let slip = *v + w.cross(&V3::new(0.0, 0.0, -r));
        assert!(slip.norm() < 1e-12, "slip {slip:?}");
    }
}

#[test]
fn counts_that_do_not_split_into_tiles_are_refused() {
    let (_, mut big) = tile_and_big();
    big.count = 97;
    let e = big.tile_spec().unwrap_err().to_string();
    assert!(e.contains("97 spheres do not split into 2 × 2"), "{e}");
    big.tiles = Some(Tiling {
        x: 0,
        y: 2,
        taps: 1,
    });
    assert!(big
        .tile_spec()
        .unwrap_err()
        .to_string()
        .contains("at least 1"));
    // In a scene: the key and its line are named.
    let dir = common::scratch();
    let text =
        std::fs::read_to_string(common::root().join("rigs/container-vertical-50hz-20k.toml"))
            .unwrap()
            .replace("count = 20000", "count = 20001");
    let path = common::write(dir.path(), "bad-tiles.toml", &text);
    let doc = SceneDoc::read(&path).unwrap();
    let e = common::input_err(grainrig::scene::container::load(&doc).unwrap_err());
    let msg = e.to_string();
    assert!(msg.contains("packing.tiles"), "{msg}");
    assert!(
        msg.contains("20001 spheres do not split into 10 × 10"),
        "{msg}"
    );
}

/// The large scenes ask for the tiles the smaller scenes pack: the 20 000-sphere bed's tile
/// is the main scene's bed (shipped, so the big bed needs no packing from scratch), the
/// 200 000-sphere bed's tile is the 2 000-sphere scene's bed.
#[test]
fn large_scenes_tile_the_smaller_scenes_beds() {
    let spec = |name: &str| {
        let doc = SceneDoc::read(&common::root().join("rigs").join(name)).unwrap();
        let s = grainrig::scene::container::load(&doc).unwrap();
        grainrig::rig::container::spec::packing_spec(&s)
    };
    let main = spec("container-vertical-50hz.toml");
    let t20k = spec("container-vertical-50hz-20k.toml")
        .tile_spec()
        .unwrap();
    assert_eq!(t20k.as_ref(), Some(&main));
    let s2000 = spec("container-vertical-50hz-2000.toml");
    assert_eq!(s2000.tiles, None);
    let t200k = spec("container-vertical-50hz-200k.toml")
        .tile_spec()
        .unwrap();
    assert_eq!(t200k.as_ref(), Some(&s2000));
    // The main scene's bed is shipped and passes its checks for the 20 000-sphere tile.
    let shipped = packing::bed_path(&common::root().join("rigs/beds"), &main);
    assert!(packing::read_checked(&shipped, &main).unwrap().is_some());
}

/// The metrics' cell search counts the same touching pairs and the same deepest overlap as
/// the all-pairs loop (and wall loop) written here, on the shipped main bed.
#[test]
fn bed_metrics_cell_search_equals_all_pairs() {
    let doc = SceneDoc::read(&common::root().join("rigs/container-vertical-50hz.toml")).unwrap();
    let s = grainrig::scene::container::load(&doc).unwrap();
    let spec = grainrig::rig::container::spec::packing_spec(&s);
    let bed = packing::read_checked(
        &packing::bed_path(&common::root().join("rigs/beds"), &spec),
        &spec,
    )
    .unwrap()
    .unwrap();
    let r = spec.radius_m;
    let (mut pp, mut worst) = (0usize, 0.0f64);
    let p = &bed.positions;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = (p[j] - p[i]).norm();
            if d < 2.0 * r {
                pp += 1;
                worst = worst.max((2.0 * r - d) / r);
            }
        }
    }
    let pair_worst = worst;
    // … and the walls' overlaps, as the metrics define the deepest overlap.
    let walls = box_walls(spec.inner_size_m, None);
    for x in p {
        for w in &walls {
            let gap = w.normal.dot(x) - w.offset - r;
            if gap < 0.0 {
                worst = worst.max(-gap / r);
            }
        }
    }
    let m = BedMetrics::of(p, &spec.radii(), spec.inner_size_m, &walls);
    assert!(pp > 200, "{pp} touching pairs");
    assert!(pair_worst > 0.0);
    assert_eq!(m.coordination_number, 2.0 * pp as f64 / p.len() as f64);
    assert_eq!(m.max_overlap_fraction, worst);
}
