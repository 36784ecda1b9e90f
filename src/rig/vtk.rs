//! VTK XML output of a rig's DEM bed for ParaView and meshio: per snapshot a `.vtu` of the
//! particles (one vertex cell per sphere; point data `id`, `velocity`, `angular_velocity`,
//! `radius`) and a `.vtu` of the box (its inner volume as one hexahedron, at the box's
//! displacement at that instant), indexed by one `.pvd` collection holding the time of
//! every snapshot (part 0: particles, part 1: box).
//!
//! The `.vtu` files are written by the `vtkio` crate (base64-encoded binary arrays, little
//! endian, 64-bit headers), atomically. The `.pvd` index is the small XML collection ParaView
//! documents (`<VTKFile type="Collection">` with one `<DataSet timestep part file>` per file);
//! `vtkio` has no writer for it. Unstructured grids rather than poly data, because meshio
//! reads `.vtu` but not `.vtp`; ParaView's Point Gaussian or Glyph (scale by `radius`)
//! draws the spheres.

use crate::dem::engine::World;
use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

/// One snapshot of a time series: its time and the two files (paths as written).
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Simulation time, s.
    pub time_s: f64,
    /// The particles' `.vtu`.
    pub particles: PathBuf,
    /// The box's `.vtu`.
    pub box_file: PathBuf,
}

/// A time series being written: snapshots so far, and the `.pvd` that indexes them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The snapshots, in time order.
    pub snapshots: Vec<Snapshot>,
}

fn vtk_err(path: &Path, e: vtkio::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!("VTK: {e:?}")),
    }
}

fn write_vtu(path: &Path, title: &str, piece: UnstructuredGridPiece) -> Result<()> {
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: title.to_string(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(piece),
    };
    let mut buf = Vec::new();
    vtk.write_xml(&mut buf).map_err(|e| vtk_err(path, e))?;
    crate::io::write_atomic_with(path, |w| w.write_all(&buf))
}

fn vectors(name: &str, v: &[Vector3<f64>]) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Vectors,
        data: IOBuffer::F64(v.iter().flat_map(|x| [x.x, x.y, x.z]).collect()),
    })
}

/// The particles of `world` as an unstructured grid of vertex cells.
pub fn particles_piece<L: crate::contact::ContactLaw>(world: &World<L>) -> UnstructuredGridPiece {
    let n = world.len();
    let points: Vec<f64> = world.pos.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    UnstructuredGridPiece {
        points: IOBuffer::F64(points),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..n as u64).collect(),
                offsets: (1..=n as u64).collect(),
            },
            types: vec![CellType::Vertex; n],
        },
        data: Attributes {
            point: vec![
                Attribute::DataArray(DataArray {
                    name: "id".into(),
                    elem: ElementType::Scalars {
                        num_comp: 1,
                        lookup_table: None,
                    },
                    data: IOBuffer::I64((0..n as i64).collect()),
                }),
                vectors("velocity", &world.vel),
                vectors("angular_velocity", &world.omega),
                Attribute::DataArray(DataArray {
                    name: "radius".into(),
                    elem: ElementType::Scalars {
                        num_comp: 1,
                        lookup_table: None,
                    },
                    data: IOBuffer::F64(world.radius.clone()),
                }),
            ],
            cell: Vec::new(),
        },
    }
}

/// The box's inner volume `[0, Lx]×[0, Ly]×[0, Lz]` displaced by `box_x` (the walls' frame,
/// see [`crate::dem::packing::box_walls`]) as one hexahedron, VTK's corner order.
pub fn box_piece(inner_m: [f64; 3], box_x: Vector3<f64>) -> UnstructuredGridPiece {
    let [lx, ly, lz] = inner_m;
    let corners = [
        [0.0, 0.0, 0.0],
        [lx, 0.0, 0.0],
        [lx, ly, 0.0],
        [0.0, ly, 0.0],
        [0.0, 0.0, lz],
        [lx, 0.0, lz],
        [lx, ly, lz],
        [0.0, ly, lz],
    ];
    let points = corners
        .iter()
        .flat_map(|c| [c[0] + box_x.x, c[1] + box_x.y, c[2] + box_x.z])
        .collect();
    UnstructuredGridPiece {
        points: IOBuffer::F64(points),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..8).collect(),
                offsets: vec![8],
            },
            types: vec![CellType::Hexahedron],
        },
        data: Attributes {
            point: Vec::new(),
            cell: vec![Attribute::DataArray(DataArray {
                name: "displacement".into(),
                elem: ElementType::Vectors,
                data: IOBuffer::F64(vec![box_x.x, box_x.y, box_x.z]),
            })],
        },
    }
}

impl Series {
    /// Write the snapshot of `world` (particles to `particles`, the box of inner size
    /// `inner_m` at the world's box displacement to `box_file`) and remember it.
    pub fn write<L: crate::contact::ContactLaw>(
        &mut self,
        world: &World<L>,
        inner_m: [f64; 3],
        particles: &Path,
        box_file: &Path,
    ) -> Result<()> {
        let t = world.time;
        write_vtu(
            particles,
            &format!("grainrig particles t = {t:e} s"),
            particles_piece(world),
        )?;
        write_vtu(
            box_file,
            &format!("grainrig box t = {t:e} s"),
            box_piece(inner_m, world.box_x),
        )?;
        self.snapshots.push(Snapshot {
            time_s: t,
            particles: particles.to_path_buf(),
            box_file: box_file.to_path_buf(),
        });
        Ok(())
    }

    /// Write the `.pvd` collection at `path`: every snapshot's two files (named relative to
    /// the `.pvd`'s directory when they lie in it) with their time.
    pub fn write_pvd(&self, path: &Path) -> Result<()> {
        let dir = path.parent().unwrap_or(Path::new(""));
        let rel = |p: &Path| -> String {
            let r = p.strip_prefix(dir).unwrap_or(p);
            xml_escape(&r.to_string_lossy())
        };
        crate::io::write_atomic_with(path, |w| {
            writeln!(w, "<?xml version=\"1.0\"?>")?;
            writeln!(
                w,
                "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">"
            )?;
            writeln!(w, "  <Collection>")?;
            for s in &self.snapshots {
                for (part, f) in [(0, &s.particles), (1, &s.box_file)] {
                    writeln!(
                        w,
                        "    <DataSet timestep=\"{:e}\" group=\"\" part=\"{part}\" file=\"{}\"/>",
                        s.time_s,
                        rel(f)
                    )?;
                }
            }
            writeln!(w, "  </Collection>")?;
            writeln!(w, "</VTKFile>")
        })
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_corners_are_the_inner_size_shifted_by_the_displacement() {
        // Independent reference: the corners written out by hand.
        let p = box_piece([0.18, 0.12, 0.04], Vector3::new(0.0, 0.0, 1e-3));
        let IOBuffer::F64(v) = p.points else {
            panic!("points are f64")
        };
        assert_eq!(v.len(), 24);
        assert_eq!(&v[18..21], &[0.18, 0.12, 0.041]);
        assert_eq!(&v[0..3], &[0.0, 0.0, 1e-3]);
    }

    #[test]
    fn xml_names_are_escaped() {
        assert_eq!(xml_escape("a&\"b<"), "a&amp;&quot;b&lt;");
    }
}
