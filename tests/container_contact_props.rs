//! Variable contact properties in a container scene (thesis section 6.2.3.1, Figure 7.4
//! "variable"): `[contact_properties]` names a material model; each operating point is
//! shaken with the Kelvin–Voigt equivalent at its drive frequency (eq 6-22, 6-24..6-28).

use grainrig::scene::{RunOptions, SceneDoc, SceneResult};
use std::path::Path;

fn scene(extra: &str) -> SceneDoc {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("rigs/studies/scenes");
    let base = std::fs::read_to_string(dir.join("container-vertical.toml")).unwrap();
    let text = format!("{base}{extra}");
    let mut d = SceneDoc::from_text(&dir.join("test-scene.toml"), &text).unwrap();
    d.set("shaking.duration_s", "0.1").unwrap();
    d.set("shaking.transient_s", "0.02").unwrap();
    d
}

fn point(d: &SceneDoc) -> grainrig::rig::container::PointResult {
    match grainrig::scene::run(d, &RunOptions::default())
        .unwrap()
        .result
    {
        SceneResult::Container(r) => r.points[0].clone(),
        _ => panic!("not a container result"),
    }
}

/// A frequency-independent material (E' constant, η = 0.4) with the eq 6-25 dashpot must
/// give back Table 7.1's stiffnesses and ζ_n = η/2 = 0.2 (eq 6-27), ζ_s = 0.2·√(4613/6500)
/// (eq 6-28) — hand-evaluated — and the power of a fixed-property run given those ratios
/// (to the last bits of ζ, which the DEM may amplify: within 2 %).
#[test]
fn a_constant_material_at_contact_resonance_gives_back_table_7_1() {
    let mut f = scene("");
    for k in ["particle_particle", "particle_wall"] {
        f.set(&format!("{k}.shear_damping_ratio"), "0.16848647514768747")
            .unwrap();
    }
    let fixed = point(&f);
    assert!(fixed.contact_properties.is_none());
    let var = point(&scene(
        "\n[contact_properties]\nreference_frequency_hz = 44.0\ndamping = \"contact_resonance\"\n\
         [contact_properties.material]\nmodel = \"constant\"\nstorage_modulus_pa = 5e6\n\
         loss_factor = 0.4\n",
    ));
    let kv = var.contact_properties.expect("contact properties reported");
    assert_eq!(kv.modulus_ratio, 1.0);
    assert_eq!(kv.particle_particle.normal_stiffness_n_per_m, 6500.0);
    assert_eq!(kv.particle_wall.normal_stiffness_n_per_m, 13000.0);
    assert!((kv.particle_particle.normal_damping_ratio - 0.2).abs() < 1e-12);
    assert!((kv.particle_wall.shear_damping_ratio - 0.168_486_5).abs() < 1e-6);
    let rel = (var.power_w - fixed.power_w).abs() / fixed.power_w;
    assert!(
        rel < 0.02,
        "fixed {} W, variable {} W",
        fixed.power_w,
        var.power_w
    );
}

/// The eq 6-24 dashpot at 50 Hz: c = kη/ω, ζ = c/(2√(k m_eff)) = 0.4·√(6500/0.001055)/(2ω)
/// = 1.5802 (hand-evaluated), the same for wall contacts (twice k and m_eff).
#[test]
fn the_drive_frequency_dashpot_follows_eq_6_24() {
    let var = point(&scene(
        "\n[contact_properties]\nreference_frequency_hz = 44.0\n\
         [contact_properties.material]\nmodel = \"constant\"\nstorage_modulus_pa = 5e6\n\
         loss_factor = 0.4\n",
    ));
    let kv = var.contact_properties.unwrap();
    let expect = 0.4 * (6500.0_f64 / 0.001055).sqrt() / (2.0 * 2.0 * std::f64::consts::PI * 50.0);
    assert!((expect - 1.5802).abs() < 1e-4);
    assert!((kv.particle_particle.normal_damping_ratio - expect).abs() < 1e-9 * expect);
    assert!((kv.particle_wall.normal_damping_ratio - expect).abs() < 1e-9 * expect);
    assert!(var.power_w.is_finite() && var.power_w > 0.0);
}

/// A bad material names the dotted key and the scene file.
#[test]
fn a_bad_contact_material_names_its_key() {
    let d = scene(
        "\n[contact_properties]\nreference_frequency_hz = 44.0\n\
         [contact_properties.material]\nmodel = \"constant\"\nstorage_modulus_pa = -1.0\n\
         loss_factor = 0.4\n",
    );
    let e = grainrig::scene::run(&d, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("contact_properties.material.storage_modulus_pa")
            && e.contains("test-scene.toml"),
        "{e}"
    );
    let d = scene("\n[contact_properties]\nreference_frequency_hz = 0.0\n[contact_properties.material]\nmodel = \"constant\"\nstorage_modulus_pa = 1e6\nloss_factor = 0.4\n");
    let e = grainrig::scene::run(&d, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("contact_properties.reference_frequency_hz"),
        "{e}"
    );
}

/// `contact_stiffness_scale` (Figure 7.10's axis) is the same as writing every shaking
/// contact's normal and shear stiffness times the factor: on the one-bed scene (packed with
/// `[packing.contacts]`), scale 4 and the four stiffnesses written as 4 × Table 7.1 give the
/// same power to the bit; a scale of 0 or below is refused naming the key.
#[test]
fn contact_stiffness_scale_equals_scaled_stiffnesses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("rigs/studies/scenes");
    let doc = || {
        let mut d = SceneDoc::read(&dir.join("container-vertical-one-bed.toml")).unwrap();
        d.set("shaking.duration_s", "0.1").unwrap();
        d.set("shaking.transient_s", "0.02").unwrap();
        d
    };
    let mut scaled = doc();
    scaled.set("contact_stiffness_scale", "4").unwrap();
    let mut written = doc();
    for (k, v) in [
        ("particle_particle.normal_stiffness_n_per_m", "26000"),
        ("particle_particle.shear_stiffness_n_per_m", "18452"),
        ("particle_wall.normal_stiffness_n_per_m", "52000"),
        ("particle_wall.shear_stiffness_n_per_m", "36904"),
    ] {
        written.set(k, v).unwrap();
    }
    let (a, b, base) = (point(&scaled), point(&written), point(&doc()));
    assert_eq!(
        a.power_w.to_bits(),
        b.power_w.to_bits(),
        "{} vs {}",
        a.power_w,
        b.power_w
    );
    assert_ne!(a.power_w, base.power_w, "the scale must change the run");
    let mut bad = doc();
    bad.set("contact_stiffness_scale", "0").unwrap();
    let e = match grainrig::scene::run(&bad, &RunOptions::default()) {
        Ok(_) => panic!("a zero scale must be refused"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("contact_stiffness_scale"), "{e}");
}
