//! Bed preparation (tapping, rest, lid) and bed checkpoints against the scene: the protocol
//! meets its stated criterion and the bed does not creep afterwards; the bed metrics
//! against a lattice worked by hand; hostile checkpoint files (a coordinate of 1e300, null,
//! truncated JSON, wrong count, another scene's bed, a sphere outside the box, overlapping
//! spheres, garbage) are refused with a reason and re-packed, never a panic; spheres that
//! cannot fit are refused up front with the packing fraction named; a bed that rises more
//! than a diameter above the rim is never cached; shipped beds are only read and new beds
//! go to the cache directory.

mod common;

use grainrig::dem::engine::Prescribed;
use grainrig::dem::motion::AtRest;
use grainrig::dem::packing::{
    self, box_walls, escape_planes, BedMetrics, PackingSpec, RANDOM_CLOSE_PACKING,
};
use nalgebra::Vector3;
use std::path::Path;

/// 24 Table 7.1 spheres in a 50 mm cube (a small bed: seconds to prepare).
fn small_spec(seed: u64) -> PackingSpec {
    let mut s = PackingSpec::thesis(24, seed);
    s.inner_size_m = [0.05, 0.05, 0.05];
    s.growth_steps = 1000;
    s
}

/// The protocol's criterion holds for the bed it returns (compaction converged: the height
/// changed by less than 0.02 d over the last 10 taps; at rest: kinetic energy below
/// 1e-6 · N·m·g·d), and the bed does not creep afterwards: 0.3 s more at rest without local
/// damping moves its height by less than 0.02 d and keeps its kinetic energy below the limit.
#[test]
fn prepared_bed_meets_its_criterion_and_does_not_creep() {
    let spec = small_spec(3);
    let bed = packing::pack(&spec).unwrap();
    let c = &bed.compaction;
    println!(
        "{} taps, H {:.5} -> {:.5} m, drift {:?} d, KE {:.2e} J (limit {:.2e}); phi {:.3}, Z {:.2}",
        c.taps,
        c.height_before_m,
        bed.metrics.bed_height_m,
        c.final_drift_d,
        c.final_kinetic_j,
        c.kinetic_limit_j,
        bed.metrics.packing_fraction,
        bed.metrics.coordination_number
    );
    assert!(c.converged && c.at_rest, "{c:?}");
    assert!(c.final_drift_d.unwrap() < spec.compaction.height_tolerance);
    assert!(c.final_kinetic_j < c.kinetic_limit_j);
    // the limit is the stated one, computed here from the spec
    let limit = 1e-6 * 24.0 * spec.mass_kg * 9.81 * 2.0 * spec.radius_m;
    assert!((c.kinetic_limit_j - limit).abs() < 1e-12 * limit);
    let d = 2.0 * spec.radius_m;
    let walls = box_walls(spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.1));
    let mut w = bed
        .world(walls.clone(), esc, Some(spec.time_step_s))
        .unwrap();
    let mut rest = Prescribed(&AtRest);
    for _ in 0..(0.3 / spec.time_step_s) as u64 {
        w.step(&mut rest).unwrap();
    }
    let after = BedMetrics::of(&w.pos, &spec.radii(), spec.inner_size_m, &walls);
    let creep = (after.bed_height_m - bed.metrics.bed_height_m).abs() / d;
    println!("creep over 0.3 s: {creep:.2e} d");
    assert!(creep < spec.compaction.height_tolerance, "{creep}");
    let ke = w.ledger.kinetic_translational_j + w.ledger.kinetic_rotational_j;
    assert!(ke < c.kinetic_limit_j, "{ke}");
}

/// Metrics of a simple cubic stack worked by hand: a × b × n spheres of diameter d at
/// spacing 0.999 d (touching) fill the box a·d × b·d; z̄ = n·d/2 (to 1e-3), so H = n·d and
/// φ = π/6 · (1/0.999)… to first order; touching pairs (a−1)bn + a(b−1)n + ab(n−1), so the
/// coordination number is twice that over abn.
#[test]
fn metrics_of_a_cubic_stack() {
    let (a, b, n) = (4usize, 3usize, 2usize);
    let d = 0.0151;
    let s = 0.999 * d;
    let r = 0.5 * d;
    let mut pos = vec![];
    for i in 0..a {
        for j in 0..b {
            for k in 0..n {
                pos.push(Vector3::new(
                    r + i as f64 * s,
                    r + j as f64 * s,
                    r + k as f64 * s,
                ));
            }
        }
    }
    let inner = [a as f64 * d, b as f64 * d, 0.05];
    let m = BedMetrics::of(&pos, &vec![r; pos.len()], inner, &box_walls(inner, None));
    let zbar = r + 0.5 * (n - 1) as f64 * s;
    assert!((m.mean_centre_height_m - zbar).abs() < 1e-15);
    assert!((m.bed_height_m - 2.0 * zbar).abs() < 1e-15);
    let phi = (a * b * n) as f64 * std::f64::consts::PI / 6.0 * d.powi(3)
        / (inner[0] * inner[1] * 2.0 * zbar);
    assert!((m.packing_fraction - phi).abs() < 1e-12);
    assert!((phi - std::f64::consts::PI / 6.0).abs() < 2e-3 * phi);
    let bonds = (a - 1) * b * n + a * (b - 1) * n + a * b * (n - 1);
    assert!((m.coordination_number - 2.0 * bonds as f64 / (a * b * n) as f64).abs() < 1e-12);
    assert!((m.top_m - (r + (n - 1) as f64 * s + r)).abs() < 1e-15);
    // overlap 0.001 d = 0.002 r between neighbours; spheres touch the floor and walls exactly
    assert!((m.max_overlap_fraction - 0.002).abs() < 1e-9, "{m:?}");
}

/// Write `text` as the checkpoint of `spec` in `dir`.
fn plant(dir: &Path, spec: &PackingSpec, text: &str) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(packing::bed_path(dir, spec), text).unwrap();
}

/// Hostile checkpoint files are refused with a reason naming what is wrong (never a
/// panic); each is a copy of a valid bed with one thing broken.
#[test]
fn hostile_checkpoints_are_refused_with_a_reason() {
    let spec = small_spec(5);
    let dir = common::scratch();
    let (bed, fresh) = packing::load_or_pack(&spec, dir.path()).unwrap();
    assert!(fresh);
    let path = packing::bed_path(dir.path(), &spec);
    let good = std::fs::read_to_string(&path).unwrap();
    assert!(packing::read_checked(&path, &spec).unwrap().is_some());
    let json: serde_json::Value = serde_json::from_str(&good).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = json.clone();
        f(&mut v);
        serde_json::to_string(&v).unwrap()
    };
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "a coordinate of 1e300",
            with(&|v| v["positions"][3][2] = 1e300.into()),
            "not inside",
        ),
        (
            "a null coordinate",
            with(&|v| v["positions"][0][0] = serde_json::Value::Null),
            "not a bed checkpoint",
        ),
        (
            "truncated",
            good[..good.len() / 2].to_string(),
            "not a bed checkpoint",
        ),
        (
            "one sphere missing",
            with(&|v| {
                v["positions"].as_array_mut().unwrap().pop();
            }),
            "23 positions for 24 spheres",
        ),
        (
            "another scene's radius",
            with(&|v| v["spec"]["radius_m"] = 0.005.into()),
            "radius 0.005 m",
        ),
        (
            "another count",
            with(&|v| v["spec"]["count"] = 23.into()),
            "23 spheres, the scene has 24",
        ),
        (
            "a sphere outside the box",
            with(&|v| v["positions"][1][0] = (-0.1).into()),
            "sphere 1 at (-0.1000",
        ),
        (
            "two spheres in one place",
            with(&|v| v["positions"][2] = v["positions"][1].clone()),
            "overlap",
        ),
        (
            "a velocity of 1e400 (infinite)",
            {
                // the first velocity component written as 1e400 (beyond f64)
                let k = good.find("\"velocities\":[[").unwrap() + "\"velocities\":[[".len();
                let end = k + good[k..].find(',').unwrap();
                format!("{}1e400{}", &good[..k], &good[end..])
            },
            "not a bed checkpoint",
        ),
        (
            "garbage",
            "\u{0}\u{1}garbage{{{".to_string(),
            "not a bed checkpoint",
        ),
        (
            "contact history naming sphere 99",
            with(&|v| v["pairs"][0]["j"] = 99.into()),
            "names spheres",
        ),
    ];
    assert!(!bed.pairs.is_empty());
    for (what, text, reason) in cases {
        plant(dir.path(), &spec, &text);
        let e = packing::read_checked(&path, &spec).unwrap_err();
        println!("{what}: {e}");
        assert!(e.contains(reason), "{what}: {e}");
    }
    // A bed whose recorded packing step today's limit refuses for its own contacts (as a
    // bed packed before the damped limit can be): 5e-4 s is above 0.8 × the 2.556e-4 s of
    // one Table 7.1 wall contact's rolling mode.
    let mut lax = spec.clone();
    lax.time_step_s = 5e-4;
    plant(
        dir.path(),
        &lax,
        &with(&|v| v["spec"]["time_step_s"] = 5e-4.into()),
    );
    let e = packing::read_checked(&packing::bed_path(dir.path(), &lax), &lax).unwrap_err();
    assert!(
        e.contains("packed at 5.000e-4 s, above the stable limit")
            && e.contains("s of its own contacts (eq 6-17 with damping)"),
        "{e}"
    );
}

/// A corrupt shipped checkpoint (the example: one coordinate of 1e300) is re-packed
/// into the cache with a note naming the file, through the container scene; the shipped file
/// is left as it was; a second run reuses the cached bed; a valid shipped bed is read from
/// where it ships and nothing is written there.
#[test]
fn shipped_beds_are_read_only_and_bad_ones_are_repacked_with_a_note() {
    use grainrig::rig::container::{self, ContainerScene};
    let dir = common::scratch();
    let shipped = dir.path().join("shipped");
    let cache = dir.path().join("cache");
    let mut s = ContainerScene::table_7_1(24, "vertical", 50.0, 1e-4, &shipped);
    s.box_.inner_size_m = [0.05, 0.05, 0.05];
    s.packing.growth_steps = 1000;
    s.packing.seed = 5;
    s.packing.cache_dir = Some(cache.clone());
    let p = container::prepare(&s).unwrap();
    assert!(p.regenerated && p.note.is_none());
    assert!(p.bed_file.starts_with(&cache), "{}", p.bed_file.display());
    assert!(
        !shipped.exists(),
        "nothing is written among the shipped beds"
    );
    // ship it, empty the cache: read from the shipped directory
    std::fs::create_dir_all(&shipped).unwrap();
    let name = p.bed_file.file_name().unwrap().to_owned();
    std::fs::rename(&p.bed_file, shipped.join(&name)).unwrap();
    let q = container::prepare(&s).unwrap();
    assert!(!q.regenerated && q.bed_file.starts_with(&shipped));
    assert_eq!(q.bed, p.bed);
    // corrupt the shipped bed
    let good = std::fs::read_to_string(shipped.join(&name)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["positions"][0][0] = 1e300.into();
    let bad = serde_json::to_string(&v).unwrap();
    std::fs::write(shipped.join(&name), &bad).unwrap();
    let r = container::prepare(&s).unwrap();
    let note = r.note.clone().unwrap();
    println!("{note}");
    assert!(r.regenerated && r.bed_file.starts_with(&cache));
    assert!(
        note.contains("shipped") && note.contains("re-packed"),
        "{note}"
    );
    assert_eq!(std::fs::read_to_string(shipped.join(&name)).unwrap(), bad);
    // the same seed packs the same bed
    assert_eq!(r.bed, p.bed);
    // the shipped file is still bad; the cache now holds a good one, which is used (the
    // shipped one is tried first, so the note stays)
    let again = container::prepare(&s).unwrap();
    assert!(!again.regenerated && again.bed_file.starts_with(&cache));
    assert!(again.note.unwrap().contains("shipped bed"));
}

/// Spheres that cannot fit are refused before any work, with the packing fraction named:
/// 5000 Table 7.1 spheres (1.80e-6 m³ each) in the 180 × 120 × 40 mm box would fill
/// 5000 · 1.8027e-6 / 8.64e-4 = 10.4 of it (hand value), against random close packing 0.64;
/// a sphere wider than the box is refused too.
#[test]
fn particles_that_cannot_fit_are_refused_up_front() {
    let spec = PackingSpec::thesis(5000, 1);
    let phi = 5000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.00755f64.powi(3) / (0.18 * 0.12 * 0.04);
    assert!((spec.box_packing_fraction() - phi).abs() < 1e-12 * phi);
    assert!((phi - 10.43).abs() < 0.01, "{phi}");
    let t = std::time::Instant::now();
    let e = packing::pack(&spec).unwrap_err().to_string();
    assert!(t.elapsed().as_secs_f64() < 1.0);
    println!("{e}");
    assert!(
        e.contains("cannot fit") && e.contains("packing fraction of 10.43"),
        "{e}"
    );
    assert!(e.contains(&RANDOM_CLOSE_PACKING.to_string()), "{e}");
    // the most that fit at random close packing: floor(0.64 · 8.64e-4 / 1.8027e-6) = 306
    assert!(e.contains("at most 306 fit"), "{e}");
    let dir = common::scratch();
    assert!(packing::load_or_pack(&spec, dir.path()).is_err());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    let mut wide = PackingSpec::thesis(1, 1);
    wide.inner_size_m = [0.015, 0.05, 0.05];
    let e = packing::pack(&wide).unwrap_err().to_string();
    assert!(e.contains("do not fit the box"), "{e}");
}

/// A bed that fits by volume (φ = 0.62 < 0.64) but stacks into a column rising more than a
/// diameter above the rim of its open box (12 spheres in a 16 × 16 mm shaft 10 d tall) is
/// refused and never cached.
#[test]
fn a_bed_above_the_rim_is_never_cached() {
    let mut spec = PackingSpec::thesis(12, 1);
    spec.inner_size_m = [0.016, 0.016, 0.151];
    spec.growth_steps = 1000;
    assert!(spec.box_packing_fraction() < RANDOM_CLOSE_PACKING);
    let dir = common::scratch();
    let e = packing::load_or_pack(&spec, dir.path())
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(e.contains("not cached") && e.contains("not inside"), "{e}");
    assert!(!packing::bed_path(dir.path(), &spec).exists());
}

/// A scene whose spheres cannot fit is refused when it is loaded, naming the file, the key
/// and the packing fraction (the issue's 5000 spheres, reported before as "left the box
/// during shaking" after 25 s).
#[test]
fn a_scene_with_too_many_spheres_is_refused_at_load() {
    let text = std::fs::read_to_string(common::root().join("rigs/container-vertical-50hz.toml"))
        .unwrap()
        .replace("count = 200", "count = 5000");
    let dir = common::scratch();
    let d = common::scene::doc_in(dir.path(), "full.toml", &text);
    let t = std::time::Instant::now();
    let e = common::input_err(grainrig::scene::container::load(&d).unwrap_err());
    assert!(t.elapsed().as_secs_f64() < 1.0);
    println!("{e}");
    assert_eq!(e.field.as_deref(), Some("particles.count"), "{e}");
    assert!(e.file.ends_with("full.toml"), "{e}");
    assert!(e.to_string().contains("packing fraction of 10.43"), "{e}");
}

/// A renumbered bed (`Bed::renumbered`, used at the end of packing for beds of 2 000 spheres
/// and more) is the same bed: reversing the numbering of a packed 24-sphere bed, which swaps
/// the ends of every pair (their normals and stored shear forces change sign), and shaking
/// both at 1.6 g, 50 Hz for 600 steps moves every sphere to the same place within 1e-12 m
/// and books the same energies within 1e-9 of the wall work — only the order of the sums
/// differs (reference: the unrenumbered run). Measured: the same bits for the first 100-odd
/// steps, then rounding differences that grow by e every 60-odd steps (the bed is chaotic:
/// 1e-15 m at 600 steps, 5e-7 m at 2 000), hence the 600. A wrong sign of one stored shear
/// force would show at the first step.
#[test]
fn a_renumbered_bed_is_the_same_bed() {
    use grainrig::dem::motion::Sinusoid;
    let spec = small_spec(5);
    let bed = packing::pack(&spec).unwrap();
    let n = bed.positions.len();
    assert!(bed.pairs.iter().any(|p| p.tangential.fs.norm() > 0.0));
    let order: Vec<usize> = (0..n).rev().collect();
    let re = bed.clone().renumbered(&order);
    assert!(re.pairs.iter().all(|p| p.i < p.j));
    assert_eq!(re.pairs.len(), bed.pairs.len());
    let walls = box_walls(spec.inner_size_m, None);
    let esc = escape_planes(&walls, Some(0.1));
    let dt = Some(spec.time_step_s);
    let mut a = bed.world(walls.clone(), esc.clone(), dt).unwrap();
    let mut b = re.world(walls, esc, dt).unwrap();
    let shake = Sinusoid::from_acceleration(1.6 * 9.81, 50.0, Vector3::z());
    let (mut da, mut db) = (Prescribed(&shake), Prescribed(&shake));
    for _ in 0..600 {
        a.step(&mut da).unwrap();
        b.step(&mut db).unwrap();
    }
    let worst = (0..n)
        .map(|k| (b.pos[k] - a.pos[order[k]]).norm())
        .fold(0.0, f64::max);
    let (la, lb) = (a.ledger, b.ledger);
    println!(
        "worst position difference {worst:.2e} m; wall work {:.6e} vs {:.6e} J, friction {:.6e} vs {:.6e} J",
        la.wall_work_j, lb.wall_work_j, la.friction_j, lb.friction_j
    );
    assert!(la.wall_work_j.abs() > 1e-6, "the shaking did work");
    assert!(a.stats.pp_contacts > 0);
    assert!(worst < 1e-12, "{worst}");
    let tol = 1e-9 * la.wall_work_j.abs();
    for (x, y) in [
        (la.wall_work_j, lb.wall_work_j),
        (la.friction_j, lb.friction_j),
        (la.viscous_normal_j, lb.viscous_normal_j),
        (la.viscous_shear_j, lb.viscous_shear_j),
        (la.spring_shear_j, lb.spring_shear_j),
    ] {
        assert!((x - y).abs() < tol, "{x} vs {y}");
    }
}

/// Beds of 2 000 spheres and more are renumbered at the end of packing, and their checkpoint
/// name says so: it is the FNV-1a hash (computed here independently) of the spec's JSON
/// followed by `|numbering=morton`, so a bed cached in placement order under the plain
/// hash is not taken for a renumbered one; smaller beds (the shipped ones) keep the plain
/// hash. A tiled bed follows its tile: 100 tiles of 200 are not renumbered, of 2 000 are.
#[test]
fn the_numbering_is_part_of_a_large_beds_name() {
    fn fnv(text: &str) -> String {
        let mut h: u64 = 0xcbf29ce484222325;
        for b in text.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
        format!("{h:016x}")
    }
    fn spec(count: usize, size: [f64; 2], tiles: bool) -> PackingSpec {
        let mut s = PackingSpec::thesis(count, 1);
        s.inner_size_m = [size[0], size[1], 0.04];
        s.tiles = tiles.then_some(packing::Tiling {
            x: 10,
            y: 10,
            taps: 3,
        });
        s
    }
    let cases = [
        (spec(200, [0.18, 0.12], false), false),
        (spec(2000, [0.569, 0.379], false), true),
        (spec(20_000, [1.8, 1.2], true), false),
        (spec(200_000, [5.69, 3.79], true), true),
    ];
    for (s, renumbered) in cases {
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(s.morton_numbered(), renumbered, "{} spheres", s.count);
        let want = if renumbered {
            fnv(&format!("{json}|numbering=morton"))
        } else {
            fnv(&json)
        };
        assert_eq!(s.key_hash(), want, "{} spheres", s.count);
    }
}
