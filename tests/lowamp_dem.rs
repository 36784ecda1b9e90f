//! The lowamp scene's DEM route (item 5) on a small bed: the same operating points run
//! through the container rig and reported beside the modal model, with the amplitude-pair
//! ratios of Table 4.1. A short run on 30 spheres: this checks the plumbing (points taken
//! from the comparison table and the pairs file, one settled bed, results in order, the
//! background run subtracted, JSON keys). Physics is not asserted here: on a short run of a
//! small bed at X ≤ 1e-7 m the settled bed's residual creep (the background run) is of the
//! same order as the drive's power, so the DEM ratio carries an uncertainty of order itself.

use grainrig::lowamp::scene::LowampStudy;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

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
[shaking]
direction = "horizontal"
frequency_hz = 100.0
displacement_amplitude_m = 1e-6
duration_s = 0.2
transient_s = 0.04
"#;

#[test]
fn dem_route_runs_the_same_points() {
    let dir = tempfile::tempdir().unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    write(dir.path(), "box.toml", CONTAINER);
    write(
        dir.path(),
        "ref.csv",
        "frequency_hz,displacement_amplitude_m,total_power_w,friction_fraction\n\
         150,1e-7,1e-6,0\n150,1e-5,1e-2,0.5\n",
    );
    write(
        dir.path(),
        "pairs.csv",
        "frequency_hz,x_low_m,x_high_m,ceq_high_over_low\n150,1e-8,1e-7,1.0\n",
    );
    let text = std::fs::read_to_string(root.join("rigs/lowamp-horizontal.toml")).unwrap();
    let modes = root.join("fixtures/lowamp/modes_equivalent_solid_100hz.csv");
    let dmta = root.join("fixtures/material/dmta_blue_elastomer.csv");
    let start = text.find("[compare]").unwrap();
    let text = text[..start]
        .replace(
            "../fixtures/lowamp/modes_equivalent_solid_100hz.csv",
            &modes.display().to_string(),
        )
        .replace(
            "../fixtures/material/dmta_blue_elastomer.csv",
            &dmta.display().to_string(),
        )
        + "[compare]\ntable = \"ref.csv\"\n\
           [dem]\nscene = \"box.toml\"\namplitude_pairs = \"pairs.csv\"\n\
           duration_s = 0.08\ntransient_s = 0.02\n";
    let sp = write(dir.path(), "lowamp.toml", &text);
    let study = LowampStudy::from_file(&sp).unwrap();
    let rep = study.run(&Default::default()).unwrap();
    let j = rep.to_json();
    let dem = j["dem"].as_array().unwrap();
    // compare row (150 Hz, 1e-7; the 1e-5 row is frictional, not low amplitude) + the pair
    let pts: Vec<(f64, f64)> = dem
        .iter()
        .map(|r| {
            (
                r["frequency_hz"].as_f64().unwrap(),
                r["amplitude_m"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(pts, vec![(150.0, 1e-7), (150.0, 1e-8)]);
    for r in dem {
        assert!(r["dem_raw_power_w"].as_f64().unwrap() > 0.0);
        assert!(r["model_power_w"].as_f64().unwrap() > 0.0);
        assert!(r["dem_ledger_closure_rel_error"].as_f64().unwrap() < 1e-2);
    }
    assert_eq!(dem[0]["reference_power_w"].as_f64(), Some(1e-6));
    assert!(dem[1]["reference_power_w"].is_null());
    // At X = 1e-8..1e-7 m (Γ ≤ 0.01) nothing slides: the bed is linear and its C_eq is
    // amplitude-independent (Table 4.1) — within the energy-slope uncertainty.
    let ratios = j["dem_amplitude_ratios"].as_array().unwrap();
    assert_eq!(ratios.len(), 1);
    let q = ratios[0]["dem_ceq_ratio"].as_f64().unwrap();
    let qu = ratios[0]["dem_ceq_ratio_uncertainty"].as_f64().unwrap();
    assert!(q.is_finite() && qu.is_finite() && qu > 0.0, "{q} ± {qu}");
    // the background run was subtracted from every point
    let bg = j["dem_background_power_w"].as_f64().unwrap();
    assert!(bg > 0.0);
    for r in dem {
        let raw = r["dem_raw_power_w"].as_f64().unwrap();
        let cor = r["dem_power_w"].as_f64().unwrap();
        assert!((raw - bg - cor).abs() <= 1e-12 * raw.abs());
    }
    assert!(j["dem_run_time_s"].as_f64().unwrap() > 0.0);
}
