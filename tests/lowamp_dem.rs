//! The lowamp scene's DEM route: the same operating points run through the container rig and
//! reported beside the modal model, with the amplitude-pair ratios of Table 4.1.

mod common;

use common::scene::{as_lowamp, doc_in, run};
use grainrig::scene::RunOptions;

const CONTAINER: &str = r#"
kind = "container"
time_step_s = 1e-5
[box]
inner_size_m = [0.060, 0.060, 0.040]
[particles]
count = 30
diameter_m = 0.0151
mass_kg = 0.00211
[particle_particle]
normal_stiffness_n_per_m = 6500.0
shear_stiffness_n_per_m = 4613.0
normal_damping_ratio = 0.200
shear_damping_ratio = 0.168
friction_coefficient = 1.0
[particle_wall]
normal_stiffness_n_per_m = 13000.0
shear_stiffness_n_per_m = 9226.0
normal_damping_ratio = 0.200
shear_damping_ratio = 0.168
friction_coefficient = 1.0
[packing]
seed = 4
growth_steps = 1000
cache_dir = "cache"
# rest to 1e-12 N·m·g·d, not the default 1e-6: the default's residual vibration (about
# 2e-7 W of background) would swamp the 1e-8 m drive this test runs
compaction = { kinetic_tolerance = 1e-12 }
[shaking]
direction = "horizontal"
frequency_hz = 100.0
displacement_amplitude_m = 1e-6
duration_s = 0.2
transient_s = 0.04
"#;

/// The lowamp scene of the rig (model part) with a `[dem]` section pointing at `dem`.
fn lowamp_text(compare: &str, dem: &str) -> String {
    let text = std::fs::read_to_string(common::root().join("rigs/lowamp-horizontal.toml")).unwrap();
    let modes = common::fixture("lowamp/modes_equivalent_solid_100hz.csv");
    let dmta = common::fixture("material/dmta_blue_elastomer.csv");
    let start = text.find("[compare]").unwrap();
    text[..start]
        .replace(
            "../fixtures/lowamp/modes_equivalent_solid_100hz.csv",
            &modes.display().to_string(),
        )
        .replace(
            "../fixtures/material/dmta_blue_elastomer.csv",
            &dmta.display().to_string(),
        )
        + compare
        + dem
}

/// Plumbing on a short run of a 30-sphere bed: the points come from the comparison table's
/// low-amplitude rows and the pairs file, in order, from one settled bed; the reference power
/// is carried to its point; the background run (X = 1e-12 m) is reported; every point's
/// ledger closes. (Physics: `dem_bed_is_amplitude_independent_at_low_amplitude`.)
#[test]
fn dem_route_runs_the_same_points() {
    let dir = common::scratch();
    common::write(dir.path(), "box.toml", CONTAINER);
    common::write(
        dir.path(),
        "ref.csv",
        "frequency_hz,displacement_amplitude_m,total_power_w,friction_fraction\n\
         150,1e-7,1e-6,0\n150,1e-5,1e-2,0.5\n",
    );
    common::write(
        dir.path(),
        "pairs.csv",
        "frequency_hz,x_low_m,x_high_m,ceq_high_over_low\n150,1e-8,1e-7,1.0\n",
    );
    let text = lowamp_text(
        "[compare]\ntable = \"ref.csv\"\n",
        "[dem]\nscene = \"box.toml\"\namplitude_pairs = \"pairs.csv\"\n\
         duration_s = 0.08\ntransient_s = 0.02\n",
    );
    let r = as_lowamp(run(
        &doc_in(dir.path(), "lowamp.toml", &text),
        &RunOptions::default(),
    ));
    let dem = r.dem.expect("the DEM route ran");
    // compare row (150 Hz, 1e-7; the 1e-5 row is frictional, not low amplitude) + the pair
    let pts: Vec<(f64, f64)> = dem
        .points
        .iter()
        .map(|p| (p.frequency_hz, p.amplitude_m))
        .collect();
    assert_eq!(pts, vec![(150.0, 1e-7), (150.0, 1e-8)]);
    assert_eq!(dem.particles, 30);
    assert_eq!(dem.duration_s, 0.08);
    assert!(dem.points[0].from_reference_table && !dem.points[1].from_reference_table);
    for p in &dem.points {
        assert!(p.dem_raw_power_w > 0.0 && p.model_power_w > 0.0, "{p:?}");
        assert!(p.dem_ledger_closure_rel_error < 1e-2, "{p:?}");
        assert!(p.dem_power_w_uncertainty > 0.0);
    }
    assert_eq!(dem.points[0].reference_power_w, Some(1e-6));
    assert_eq!(dem.points[1].reference_power_w, None);
    assert_eq!(dem.amplitude_ratios.len(), 1);
    assert_eq!(dem.amplitude_ratios[0].measured_ratio, Some(1.0));
    assert!(dem.background_power_w.unwrap() > 0.0);
    assert!(dem.run_time_s > 0.0);
}

/// Physics of the route, against an analytic answer. One sphere resting on the floor of a
/// horizontally shaken box rolls on its tangential contact spring: with the contact-point
/// slip u = x − Rθ − x_b, translation m ẍ = F and rotation I θ̈ = −RF (solid sphere,
/// I = ⅖mR²) give the base-excited SDOF m_e ü + c u̇ + k u = −m_e ẍ_b with
/// m_e = (1/m + R²/I)⁻¹ = 2m/7, k = k_s = 9226 N/m and the engine's shear dashpot
/// c = 2ζ_s√(k_s m) (eq 6-22 with the sphere's mass), so P = ½cω²|u|²,
/// |u| = m_e X ω² / |k − m_e ω² + iωc| (analytic). The bed is linear (k|u| ≤ 0.014 N
/// < μmg = 0.021 N: it never slips), so its C_eq is amplitude independent: the route's
/// Table 4.1 ratio must be 1 within its uncertainty, and the background run (X = 1e-12 m)
/// must find nothing.
///
/// Measured (Δt = 1e-5 s, 0.2 s): P −0.68 % (300 Hz), −0.47 % (600 Hz) from the closed form
/// (first order in Δt, as for the vertical SDOF in tests/container_rig.rs); ratios
/// 1.0000 ± 0.008.
///
/// (On the thesis's 260-sphere bed, rigs/container-horizontal-table-6-1.toml, 0.6 s runs with
/// 0.3 s transient, the DEM gives C_eq(1e-6)/C_eq(1e-7) = 0.73 ± 0.08 at 300 Hz, friction
/// fraction 0.41 at 1e-7 m over a background of 1.2 µW; the thesis's own PFC gives 1.27 for
/// that pair (Table 6.1) and its Figure 6.14 puts 1e-6 m at 300 Hz (Γ = 0.36) beyond the
/// DEM's solid zone (≲ 0.03 g). No thesis value bounds that ratio, so it is reported, not
/// asserted.)
#[test]
fn dem_route_on_a_rolling_sphere_is_the_analytic_sdof() {
    let dir = common::scratch();
    let one = CONTAINER
        .replace("count = 30", "count = 1")
        .replace("[0.060, 0.060, 0.040]", "[0.050, 0.050, 0.040]");
    common::write(dir.path(), "box.toml", &one);
    common::write(
        dir.path(),
        "pairs.csv",
        "frequency_hz,x_low_m,x_high_m,ceq_high_over_low\n300,1e-7,1e-6,1.03\n600,1e-7,1e-6,\
         1.0\n",
    );
    let text = lowamp_text(
        "",
        "[dem]\nscene = \"box.toml\"\namplitude_pairs = \"pairs.csv\"\n",
    );
    let r = as_lowamp(run(
        &doc_in(dir.path(), "lowamp.toml", &text),
        &RunOptions::default(),
    ));
    let dem = r.dem.expect("the DEM route ran");
    assert_eq!(dem.points.len(), 4);
    let (m, k, zeta) = (0.00211f64, 9226.0, 0.168);
    let me = 2.0 * m / 7.0;
    let c = 2.0 * zeta * (k * m).sqrt();
    for p in &dem.points {
        let w = 2.0 * std::f64::consts::PI * p.frequency_hz;
        let u2 =
            (me * p.amplitude_m * w * w).powi(2) / ((k - me * w * w).powi(2) + (w * c).powi(2));
        let want = 0.5 * c * w * w * u2;
        println!(
            "{} Hz, X = {:e}: DEM {:.5e} W vs analytic {want:.5e} ({:+.2e}), friction {}",
            p.frequency_hz,
            p.amplitude_m,
            p.dem_power_w,
            p.dem_power_w / want - 1.0,
            p.dem_friction_fraction
        );
        assert!((p.dem_power_w / want - 1.0).abs() < 0.015, "{p:?}");
        assert!(p.dem_friction_fraction < 1e-9, "it slipped: {p:?}");
        // C_eq (eq 4-15) of the analytic power
        let ceq = want / (2.0 * (std::f64::consts::PI * p.amplitude_m * p.frequency_hz).powi(2));
        assert!((p.dem_ceq_n_s_per_m / ceq - 1.0).abs() < 0.015);
    }
    // X = 1e-12 m: ∝ X², 1e-10 of the 1e-7 m point's power (measured 2.1e-19 W)
    let bg = dem.background_power_w.unwrap();
    assert!(
        bg.abs() < 1e-6 * dem.points[0].dem_power_w,
        "background {bg}"
    );
    assert_eq!(dem.amplitude_ratios.len(), 2);
    for q in &dem.amplitude_ratios {
        assert!(
            q.dem_ratio_uncertainty > 0.0 && q.dem_ratio_uncertainty < 0.05,
            "{q:?}"
        );
        assert!(
            (q.dem_ratio - 1.0).abs() <= 2.0 * q.dem_ratio_uncertainty,
            "{q:?}"
        );
        assert!((q.dem_ratio - 1.0).abs() < 1e-6, "a linear bed: {q:?}");
        // Γ = Xω²/g at the higher amplitude (standard gravity 9.80665 m/s²)
        let w = 2.0 * std::f64::consts::PI * q.frequency_hz;
        assert!(
            (q.gamma_high / (q.x_high_m * w * w / 9.80665) - 1.0).abs() < 1e-12,
            "{q:?}"
        );
        assert!(q.friction_fraction_low < 1e-9 && q.friction_fraction_high < 1e-9);
    }
    assert_eq!(dem.amplitude_ratios[0].measured_ratio, Some(1.03));
}
