//! Indexed triangle meshes with vertex normals: measures, and export to OBJ and PLY.

use crate::error::{Result, invalid, io_error};
use glam::Vec3;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Triangles over shared vertices, counter-clockwise seen from outside, positions in metres and
/// unit normals per vertex. Always valid: every constructor checks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// A mesh from its parts: one finite unit normal per finite position, every index in range,
    /// at most 2³² − 1 vertices.
    pub fn new(positions: Vec<Vec3>, normals: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Result<Self> {
        if normals.len() != positions.len() {
            return Err(invalid(format!(
                "mesh: {} normals for {} positions; give one per vertex",
                normals.len(),
                positions.len()
            )));
        }
        if u32::try_from(positions.len()).is_err() {
            return Err(invalid("mesh: at most 2^32 - 1 vertices"));
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(invalid(format!(
                "mesh: position {i} is not finite ({})",
                positions[i]
            )));
        }
        if let Some(i) = normals.iter().position(|n| !n.is_normalized()) {
            return Err(invalid(format!(
                "mesh: normal {i} is not a unit vector ({})",
                normals[i]
            )));
        }
        check_indices(&indices, positions.len())?;
        Ok(Self {
            positions,
            normals,
            indices,
        })
    }

    /// Assembles what the surface extraction made; it upholds the invariants itself.
    pub(crate) fn from_parts(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        indices: Vec<[u32; 3]>,
    ) -> Self {
        Self {
            positions,
            normals,
            indices,
        }
    }

    /// A mesh with one vertex per triangle corner and each triangle's own normal (flat shading),
    /// from positions and triangles as parry's `to_trimesh` gives them; degenerate triangles
    /// are dropped.
    pub fn flat(positions: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self> {
        check_indices(triangles, positions.len())?;
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(invalid(format!(
                "mesh: position {i} is not finite ({})",
                positions[i]
            )));
        }
        let mut mesh = Self::default();
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let Some(n) = (b - a).cross(c - a).try_normalize() else {
                continue;
            };
            let base = u32::try_from(mesh.positions.len())
                .map_err(|_| invalid("mesh: at most 2^32 - 1 vertices"))?;
            mesh.positions.extend([a, b, c]);
            mesh.normals.extend([n; 3]);
            mesh.indices.push([base, base + 1, base + 2]);
        }
        Ok(mesh)
    }

    /// Vertex positions in metres.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// One unit normal per vertex, pointing out of the enclosed volume.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Triangles as triples of vertex indices.
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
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

fn check_indices(indices: &[[u32; 3]], vertices: usize) -> Result<()> {
    match indices
        .iter()
        .position(|t| t.iter().any(|&i| i as usize >= vertices))
    {
        Some(i) => Err(invalid(format!(
            "mesh: triangle {i} {:?} refers past the {vertices} vertices",
            indices[i]
        ))),
        None => Ok(()),
    }
}
