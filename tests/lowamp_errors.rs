//! Bad input to the lowamp scene and its data files: clear errors naming the file, the line
//! and the field; nothing panics.

use grainrig::lowamp::scene::LowampStudy;
use grainrig::lowamp::ModeSet;
use grainrig::Error;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene_text() -> String {
    std::fs::read_to_string(root().join("rigs/lowamp-horizontal.toml")).unwrap()
}

/// Build a scene from text placed in the rigs/ directory (so relative paths resolve).
fn build(text: &str) -> grainrig::Result<LowampStudy> {
    LowampStudy::from_text(&root().join("rigs/lowamp-test.toml"), text)
}

fn input_err(r: grainrig::Result<LowampStudy>) -> grainrig::InputError {
    match r {
        Err(Error::Input(e)) => e,
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("expected an error"),
    }
}

#[test]
fn scene_field_errors_name_line_and_field() {
    let t = scene_text();
    // a negative fill depth
    let bad = t.replace("fill_depth_m = 0.035", "fill_depth_m = -0.035");
    let e = input_err(build(&bad));
    assert_eq!(e.field.as_deref(), Some("cavity.fill_depth_m"));
    let line = bad
        .lines()
        .position(|l| l.starts_with("fill_depth_m"))
        .unwrap()
        + 1;
    assert_eq!(e.line, Some(line));
    // an unknown shape
    let e = input_err(build(&t.replace("shape = \"box\"", "shape = \"sphere\"")));
    assert_eq!(e.field.as_deref(), Some("cavity.shape"));
    assert!(e.message.contains("sphere"));
    // packing fraction out of range
    let e = input_err(build(
        &t.replace("packing_fraction = 0.60", "packing_fraction = 1.2"),
    ));
    assert_eq!(e.field.as_deref(), Some("packing.packing_fraction"));
    // Poisson ratio out of range
    let e = input_err(build(
        &t.replace("poisson_ratio = 0.45", "poisson_ratio = 0.5"),
    ));
    assert_eq!(e.field.as_deref(), Some("grains.poisson_ratio"));
    // empty amplitude list
    let e = input_err(build(
        &t.replace("amplitudes_m = [1e-7, 1e-6, 1e-5]", "amplitudes_m = []"),
    ));
    assert_eq!(e.field.as_deref(), Some("sweep.amplitudes_m"));
    // a missing temperature for a temperature-dependent material
    let e = input_err(build(&t.replace("\ntemperature_c = 20.0\n", "\n")));
    assert_eq!(e.field.as_deref(), Some("material.temperature_c"));
    // unknown key: serde reports it with its line
    let e = input_err(build(
        &t.replace("[cavity]\n", "[cavity]\ncolour = \"red\"\n"),
    ));
    assert!(e.message.contains("colour"), "{}", e.message);
    assert!(e.line.is_some());
    // wrong kind
    let e = input_err(build(&t.replace("kind = \"lowamp\"", "kind = \"lowampx\"")));
    assert_eq!(e.field.as_deref(), Some("kind"));
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn mode_file_errors_name_row_and_column() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "m.csv",
        "mode,frequency_hz,effective_mass_kg\n1,67,0.3\n2,abc,0.1\n",
    );
    let Err(Error::Input(e)) = ModeSet::from_csv(&p) else {
        panic!("expected an input error")
    };
    assert_eq!(
        (e.line, e.field.as_deref()),
        (Some(3), Some("frequency_hz"))
    );
    assert_eq!(e.file, p);
    let p = write(
        d.path(),
        "n.csv",
        "frequency_hz,effective_mass_kg\n67,0.3\n70,-0.1\n",
    );
    let Err(Error::Input(e)) = ModeSet::from_csv(&p) else {
        panic!("expected an input error")
    };
    assert_eq!(
        (e.line, e.field.as_deref()),
        (Some(3), Some("effective_mass_kg"))
    );
    let p = write(d.path(), "o.csv", "frequency_hz,mass\n67,0.3\n");
    let Err(Error::Input(e)) = ModeSet::from_csv(&p) else {
        panic!("expected an input error")
    };
    assert_eq!(
        (e.line, e.field.as_deref()),
        (Some(1), Some("effective_mass_kg"))
    );
    let p = write(
        d.path(),
        "q.csv",
        "frequency_hz,effective_mass_kg\n67,NaN\n",
    );
    assert!(matches!(ModeSet::from_csv(&p), Err(Error::Input(_))));
    let p = write(d.path(), "e.csv", "");
    assert!(matches!(ModeSet::from_csv(&p), Err(Error::Input(_))));
    // a missing file is an I/O error naming the path
    let Err(Error::Io { path, .. }) = ModeSet::from_csv(&d.path().join("nope.csv")) else {
        panic!("expected an I/O error")
    };
    assert!(path.ends_with("nope.csv"));
}

#[test]
fn material_table_and_comparison_errors() {
    let d = tempfile::tempdir().unwrap();
    let modes = root().join("fixtures/lowamp/modes_equivalent_solid_100hz.csv");
    let t = write(
        d.path(),
        "mat.csv",
        "frequency_hz,storage_modulus_pa,loss_factor\n10,4e6,0.3\n100,x,0.4\n",
    );
    let scene = format!(
        "kind = \"lowamp\"\n[cavity]\nshape = \"cylinder\"\nradius_m = 0.05\nfill_depth_m = 0.04\n\
         [grains]\ndiameter_m = 0.01\ndensity_kg_m3 = 1000\npoisson_ratio = 0.4\n\
         [material]\nmodel = \"table\"\ntable = \"{}\"\n[modes]\nfile = \"{}\"\n\
         [sweep]\nstart_hz = 50\nstop_hz = 60\npoints = 3\namplitudes_m = [1e-6]\n",
        t.display(),
        modes.display()
    );
    let sp = write(d.path(), "s.toml", &scene);
    let Err(Error::Input(e)) = LowampStudy::from_file(&sp) else {
        panic!("expected an input error")
    };
    assert_eq!(e.file, t);
    assert_eq!(
        (e.line, e.field.as_deref()),
        (Some(3), Some("storage_modulus_pa"))
    );
    // a good table runs; a comparison table with a bad row is reported with its row
    write(
        d.path(),
        "mat.csv",
        "frequency_hz,storage_modulus_pa,loss_factor\n10,4e6,0.3\n1000,6e6,0.6\n",
    );
    let cmp = write(
        d.path(),
        "cmp.csv",
        "frequency_hz,displacement_amplitude_m,total_power_w\n55,1e-6,1e-5\n55,1e-6,-1\n",
    );
    let scene2 = format!("{scene}[compare]\ntable = \"{}\"\n", cmp.display());
    let sp = write(d.path(), "s2.toml", &scene2);
    let study = LowampStudy::from_file(&sp).unwrap();
    let r = study.run(&Default::default());
    let Err(Error::Input(e)) = r else {
        panic!("expected an input error")
    };
    assert_eq!(
        (e.line, e.field.as_deref()),
        (Some(3), Some("total_power_w"))
    );
    // and without the bad row the cylinder scene runs (Janssen not needed: hydrostatic default)
    write(
        d.path(),
        "cmp.csv",
        "frequency_hz,displacement_amplitude_m,total_power_w\n55,1e-6,1e-5\n",
    );
    let rep = study.run(&Default::default()).unwrap();
    assert!(rep.to_json()["wave_speed_m_s"].as_f64().unwrap() > 0.0);
}
