//! Fluid surfaces from particles: marching cubes over a sparse scalar field.
//!
//! The field is the SPH estimate of the fluid fraction, `φ(x) = Σ_j V W(|x − x_j|, R)`, with
//! each particle's rest volume `V = spacing³` and the poly6 kernel of radius `R`: about 1 inside
//! the fluid, 0 away from it. The surface is the level set `φ = iso_level`. The field is
//! evaluated only in the blocks of the grid that some particle reaches, block by block in
//! parallel, and each block is polygonised on its own; blocks agree bit for bit on the points
//! they share, so the welded mesh is watertight wherever the fluid is closed.
//!
//! The knobs and what they cost, for `N` particles:
//! - `cell_size` (default half the spacing): work and memory grow as `(spacing / cell_size)³`
//!   per particle and triangles as `(spacing / cell_size)²`; finer cells resolve smaller drops
//!   and smoother curvature, coarser ones are faster and blur detail below two cells.
//! - `kernel_radius` (default twice the spacing, the simulation's `h`): work grows as
//!   `(kernel_radius / cell_size)³` per particle; larger radii smooth the surface and round off
//!   corners, smaller ones show single particles as bumps.
//! - `iso_level` (default 0.5): costs nothing; lower levels inflate the surface and merge
//!   nearby drops, higher ones shrink it and break thin sheets.

mod cases;
mod extract;
mod field;

use crate::error::{Result, invalid};
use crate::trimesh::TriangleMesh;
use glam::Vec3;

/// How a surface is reconstructed; see the module documentation for what each knob costs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceSettings {
    /// The particles' rest spacing in metres (their volume is its cube).
    pub particle_spacing: f32,
    /// Support radius of the smoothing kernel in metres.
    pub kernel_radius: f32,
    /// Edge of a marching-cubes cell in metres.
    pub cell_size: f32,
    /// The level of the fluid fraction that is the surface, in (0, 1).
    pub iso_level: f32,
}

impl SurfaceSettings {
    /// Defaults for particles at `particle_spacing`: kernel radius 2×, cells ½× the spacing,
    /// iso-level 0.5.
    pub fn new(particle_spacing: f32) -> Self {
        Self {
            particle_spacing,
            kernel_radius: 2.0 * particle_spacing,
            cell_size: 0.5 * particle_spacing,
            iso_level: 0.5,
        }
    }

    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("particle_spacing", self.particle_spacing),
            ("kernel_radius", self.kernel_radius),
            ("cell_size", self.cell_size),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(format!(
                    "surface: {name} must be finite and > 0 metres, got {v}"
                )));
            }
        }
        if !(self.iso_level > 0.0 && self.iso_level < 1.0) {
            return Err(invalid(format!(
                "surface: iso_level must be in (0, 1), got {}",
                self.iso_level
            )));
        }
        if self.kernel_radius > 64.0 * self.cell_size {
            return Err(invalid(format!(
                "surface: kernel_radius {} is more than 64 cells of {}: raise cell_size",
                self.kernel_radius, self.cell_size
            )));
        }
        Ok(())
    }
}

/// The surface of the fluid the particles at `positions` (metres) make; empty for no particles.
/// Fails on invalid settings, non-finite positions, or a grid too large to index (more than
/// 2²⁰ cells along an axis).
pub fn reconstruct(positions: &[Vec3], settings: &SurfaceSettings) -> Result<TriangleMesh> {
    settings.validate()?;
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(invalid(format!(
            "surface: position {i} is not finite ({})",
            positions[i]
        )));
    }
    if positions.is_empty() {
        return Ok(TriangleMesh::default());
    }
    let grid = field::Grid::around(positions, settings)?;
    let blocks = field::Blocks::bin(&grid, positions);
    Ok(extract::polygonise(&grid, &blocks, positions))
}
