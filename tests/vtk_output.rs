//! VTK XML time series of the shaken container (issue 12.7): `output.vtk_series = true`
//! writes per snapshot a particles `.vtu` and a box `.vtu`, indexed by a `.pvd` with the
//! snapshot times. Read back with vtkio's reader and compared with independent references:
//! the CSV snapshot written beside it by the other writer (positions, spins), the scene's
//! values (count, radius, box size), the snapshot times k·Δt_snap, and the prescribed box
//! motion of the drive, x = X(1 − cos ωt) with X = Γg/ω².
use std::path::Path;
use std::process::Command;
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, UnstructuredGridPiece};

fn f64s(b: &IOBuffer) -> Vec<f64> {
    match b {
        IOBuffer::F64(v) => v.clone(),
        IOBuffer::F32(v) => v.iter().map(|&x| x as f64).collect(),
        other => panic!("expected floats, got {other:?}"),
    }
}

fn piece(path: &Path) -> UnstructuredGridPiece {
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    match vtk.data {
        DataSet::UnstructuredGrid { mut pieces, .. } => match pieces.remove(0) {
            Piece::Inline(p) => *p,
            _ => panic!("expected an inline piece"),
        },
        _ => panic!("expected an unstructured grid"),
    }
}

fn array<'a>(p: &'a UnstructuredGridPiece, name: &str, cell: bool) -> &'a IOBuffer {
    let list = if cell { &p.data.cell } else { &p.data.point };
    list.iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(&d.data),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"))
}

#[test]
fn container_writes_a_pvd_time_series_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "run",
            "rigs/container-vertical-50hz.toml",
            "--json",
            "--out-dir",
        ])
        .arg(dir.path())
        .args([
            "--set",
            "output.vtk_series=true",
            "--set",
            "output.snapshots_every_s=0.005",
            "--set",
            "shaking.duration_s=0.06",
            "--set",
            "shaking.transient_s=0.02",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let written: Vec<String> = json["points"][0]["files_written"]
        .as_array()
        .or_else(|| json["files_written"].as_array())
        .expect("files_written")
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let pvd = dir.path().join("container-vertical-50hz-snapshots.pvd");
    assert!(
        written.iter().any(|w| Path::new(w) == pvd),
        "the .pvd is listed among the files written: {written:?}"
    );
    let text = std::fs::read_to_string(&pvd).unwrap();
    assert!(text.contains("type=\"Collection\""));
    // (time, part, file) of every <DataSet>.
    let sets: Vec<(f64, u32, String)> = text
        .lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|l| {
            let attr = |k: &str| {
                let s = l.split(&format!("{k}=\"")).nth(1).unwrap();
                s[..s.find('"').unwrap()].to_string()
            };
            (
                attr("timestep").parse().unwrap(),
                attr("part").parse().unwrap(),
                attr("file"),
            )
        })
        .collect();
    assert_eq!(sets.len(), 2 * 12, "12 snapshots in 0.06 s, two parts each");

    let (x_amp, w) = {
        let w = 2.0 * std::f64::consts::PI * 50.0;
        (1.6 * 9.80665 / (w * w), w)
    };
    for (k, pair) in sets.chunks(2).enumerate() {
        let t = 0.005 * (k + 1) as f64;
        assert!((pair[0].0 - t).abs() < 1e-9, "time of snapshot {k}");
        assert_eq!((pair[0].1, pair[1].1), (0, 1));
        let particles = piece(&dir.path().join(&pair[0].2));
        let boxp = piece(&dir.path().join(&pair[1].2));

        // Particles against the CSV snapshot written by the other writer.
        let csv_name = pair[0].2.replace("-particles.vtu", ".csv");
        let csv = std::fs::read_to_string(dir.path().join(csv_name)).unwrap();
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 200);
        let pts = f64s(&particles.points);
        assert_eq!(pts.len(), 600);
        assert_eq!(
            particles.cells.types.len(),
            200,
            "one vertex cell per sphere"
        );
        let omega = f64s(array(&particles, "angular_velocity", false));
        let vel = f64s(array(&particles, "velocity", false));
        let radius = f64s(array(&particles, "radius", false));
        let IOBuffer::I64(id) = array(&particles, "id", false) else {
            panic!("id is integer")
        };
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(id[i], r[0] as i64);
            assert_eq!(&pts[3 * i..3 * i + 3], &r[1..4], "position of {i}");
            assert_eq!(&vel[3 * i..3 * i + 3], &r[4..7], "velocity of {i}");
            assert_eq!(&omega[3 * i..3 * i + 3], &r[7..10], "spin of {i}");
            assert_eq!(radius[i], 0.0151 / 2.0, "the scene's diameter / 2");
        }

        // The box: the scene's inner size, displaced by the prescribed motion.
        let b = f64s(&boxp.points);
        assert_eq!(b.len(), 24);
        let d = f64s(array(&boxp, "displacement", true));
        let expect = x_amp * (1.0 - (w * t).cos());
        assert!(
            (d[2] - expect).abs() < 1e-6 * x_amp,
            "box z {} vs X(1 − cos ωt) = {expect} at t = {t}",
            d[2]
        );
        for (c, size) in [0.180, 0.120, 0.040].iter().enumerate() {
            let lo = (0..8).map(|j| b[3 * j + c]).fold(f64::INFINITY, f64::min);
            let hi = (0..8)
                .map(|j| b[3 * j + c])
                .fold(f64::NEG_INFINITY, f64::max);
            assert!((hi - lo - size).abs() < 1e-12, "box extent {c}");
            assert!((lo - d[c]).abs() < 1e-12, "box corner at the displacement");
        }
    }
}

#[test]
fn a_vtk_series_without_snapshots_is_refused_naming_the_key() {
    let out = Command::new(env!("CARGO_BIN_EXE_grainrig"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "run",
            "rigs/container-vertical-50hz.toml",
            "--set",
            "output.vtk_series=true",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("output.vtk_series"), "{err}");
    assert!(err.contains("snapshots_every_s"), "{err}");
}
