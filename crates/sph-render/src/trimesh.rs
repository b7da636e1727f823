//! Indexed triangle meshes with vertex normals: measures, and export to OBJ and PLY.

use crate::error::{Result, io_error};
use glam::Vec3;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Triangles over shared vertices, counter-clockwise seen from outside, positions in metres and
/// unit normals per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// One unit normal per vertex, pointing out of the enclosed volume.
    pub normals: Vec<Vec3>,
    /// Triangles as triples of vertex indices.
    pub indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// A mesh with one vertex per triangle corner and each triangle's own normal (flat shading),
    /// from positions and triangles as parry's `to_trimesh` gives them.
    pub fn flat(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let mut mesh = Self::default();
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            let base = mesh.positions.len() as u32;
            mesh.positions.extend([a, b, c]);
            mesh.normals.extend([n; 3]);
            mesh.indices.push([base, base + 1, base + 2]);
        }
        mesh
    }

    /// Whether it has no triangles.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    fn corners(&self, t: &[u32; 3]) -> [Vec3; 3] {
        t.map(|i| self.positions[i as usize])
    }

    /// Total surface area in m².
    pub fn area(&self) -> f64 {
        self.indices
            .iter()
            .map(|t| {
                let [a, b, c] = self.corners(t).map(|p| p.as_dvec3());
                (b - a).cross(c - a).length() * 0.5
            })
            .sum()
    }

    /// Enclosed volume in m³ by the divergence theorem (positive for outward triangles; only
    /// meaningful for a closed mesh).
    pub fn volume(&self) -> f64 {
        self.indices
            .iter()
            .map(|t| {
                let [a, b, c] = self.corners(t).map(|p| p.as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// The number of directed edges without an opposite twin: zero for a closed, consistently
    /// oriented (watertight) mesh.
    pub fn open_edges(&self) -> usize {
        let mut count: HashMap<(u32, u32), i32> = HashMap::new();
        for &[a, b, c] in &self.indices {
            for (u, v) in [(a, b), (b, c), (c, a)] {
                let (key, step) = if u < v { ((u, v), 1) } else { ((v, u), -1) };
                *count.entry(key).or_default() += step;
            }
        }
        count.values().map(|c| c.unsigned_abs() as usize).sum()
    }

    /// Writes Wavefront OBJ text: `v`, `vn` and `f a//a b//b c//c` lines.
    pub fn write_obj(&self, path: &Path) -> Result<()> {
        write_file(path, |w| {
            writeln!(
                w,
                "# sphfluid surface: {} vertices, {} triangles",
                self.positions.len(),
                self.indices.len()
            )?;
            for p in &self.positions {
                writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
            }
            for n in &self.normals {
                writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
            }
            for t in &self.indices {
                let [a, b, c] = t.map(|i| i + 1);
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            }
            Ok(())
        })
    }

    /// Writes binary little-endian PLY: float x y z nx ny nz per vertex, uchar/uint faces.
    pub fn write_ply(&self, path: &Path) -> Result<()> {
        write_file(path, |w| {
            write!(
                w,
                "ply\nformat binary_little_endian 1.0\ncomment sphfluid surface\n\
                 element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
                 property float nx\nproperty float ny\nproperty float nz\n\
                 element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
                self.positions.len(),
                self.indices.len()
            )?;
            for (p, n) in self.positions.iter().zip(&self.normals) {
                for v in [p.x, p.y, p.z, n.x, n.y, n.z] {
                    w.write_all(&v.to_le_bytes())?;
                }
            }
            for t in &self.indices {
                w.write_all(&[3])?;
                for i in t {
                    w.write_all(&i.to_le_bytes())?;
                }
            }
            Ok(())
        })
    }
}

fn write_file(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    let file = File::create(path).map_err(|e| io_error(path, e))?;
    let mut w = BufWriter::new(file);
    body(&mut w)
        .and_then(|()| w.flush())
        .map_err(|e| io_error(path, e))
}
