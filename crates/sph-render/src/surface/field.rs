//! The sparse grid: which blocks particles reach, and the fluid fraction at a block's points.

use super::SurfaceSettings;
use crate::error::{Result, invalid};
use glam::{IVec3, Vec3};
use rayon::prelude::*;

/// Cells along each side of a block.
pub(crate) const BLOCK: i32 = 16;
/// Points stored per side of a block: its `BLOCK + 1` points and one more on each side, so
/// that central differences (normals) need nothing from the neighbours.
pub(crate) const SIDE: i32 = BLOCK + 3;
/// Largest point index along an axis (keys pack 21 bits per axis).
const MAX_POINTS: i32 = 1 << 20;

/// The global point lattice: point `i` is at `origin + i * cell`. Arithmetic is relative to
/// `origin`, so that rounding does not grow with the distance of the fluid from the world origin.
pub(crate) struct Grid {
    pub(crate) origin: Vec3,
    pub(crate) cell: f32,
    radius: f32,
    inv_r2: f32,
    pub(crate) iso: f32,
    /// `V / R³ · 315 / (64 π)`: the poly6 weight per particle, in the scale-free form
    /// `W = 315 / (64 π R³) · (1 − r²/R²)³` that neither underflows for micrometre kernels
    /// nor overflows for kilometre ones.
    weight: f32,
}

impl Grid {
    pub(crate) fn around(positions: &[Vec3], s: &SurfaceSettings) -> Result<Self> {
        let (lo, hi) = positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let magnitude = lo.abs().max(hi.abs()).max_element();
        if magnitude * 1e-6 > s.cell_size {
            return Err(invalid(format!(
                "surface: positions {magnitude} m from the origin cannot resolve cells of {} m in \
                 32-bit floats: move the fluid nearer the origin or raise cell_size",
                s.cell_size
            )));
        }
        // Three cells beyond the support keep every block index non-negative despite rounding.
        let margin = s.kernel_radius + 3.0 * s.cell_size;
        let extent = (hi - lo + 2.0 * margin) / s.cell_size;
        if extent.max_element() >= (MAX_POINTS - 2 * SIDE) as f32 {
            return Err(invalid(format!(
                "surface: the particles span {} m, more than 2^20 cells of {} m: raise cell_size",
                (hi - lo).max_element(),
                s.cell_size
            )));
        }
        let r = s.kernel_radius;
        let volume_ratio = (s.particle_spacing / r).powi(3);
        Ok(Self {
            origin: lo - margin,
            cell: s.cell_size,
            radius: r,
            inv_r2: 1.0 / (r * r),
            iso: s.iso_level,
            weight: volume_ratio * 315.0 / (64.0 * std::f32::consts::PI),
        })
    }

    /// Point `index` relative to the origin.
    pub(crate) fn local_point(&self, index: IVec3) -> Vec3 {
        index.as_vec3() * self.cell
    }

    /// The inclusive range of point indices within the kernel radius of `local` (relative to
    /// the origin).
    fn support(&self, local: Vec3) -> (IVec3, IVec3) {
        let lo = ((local - self.radius) / self.cell).ceil().as_ivec3();
        let hi = ((local + self.radius) / self.cell).floor().as_ivec3();
        (lo, hi)
    }
}

/// Pack block coordinates (each below 2²¹) into one sortable key.
pub(crate) fn block_key(b: IVec3) -> u64 {
    ((b.x as u64) << 42) | ((b.y as u64) << 21) | b.z as u64
}

pub(crate) fn block_of_key(key: u64) -> IVec3 {
    let mask = (1 << 21) - 1;
    IVec3::new(
        (key >> 42) as i32,
        ((key >> 21) & mask) as i32,
        (key & mask) as i32,
    )
}

/// The blocks some particle reaches, each with the particles (ascending) that reach its points.
pub(crate) struct Blocks {
    /// Sorted block keys.
    pub(crate) keys: Vec<u64>,
    /// `particles[starts[b]..starts[b + 1]]` reach block `b`.
    pub(crate) starts: Vec<usize>,
    pub(crate) particles: Vec<u32>,
}

impl Blocks {
    pub(crate) fn bin(grid: &Grid, positions: &[Vec3]) -> Self {
        let mut pairs: Vec<(u64, u32)> = positions
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, &p)| {
                let (lo, hi) = grid.support(p - grid.origin);
                // Blocks whose stored points (one beyond each side) meet the support.
                let first = (lo - BLOCK - 2).div_euclid(IVec3::splat(BLOCK)) + 1;
                let last = (hi + 1).div_euclid(IVec3::splat(BLOCK));
                blocks_between(first, last).map(move |b| (block_key(b), i as u32))
            })
            .collect();
        pairs.par_sort_unstable();
        let mut keys = Vec::new();
        let mut starts = Vec::new();
        for (n, &(key, _)) in pairs.iter().enumerate() {
            if keys.last() != Some(&key) {
                keys.push(key);
                starts.push(n);
            }
        }
        starts.push(pairs.len());
        Self {
            keys,
            starts,
            particles: pairs.into_iter().map(|(_, i)| i).collect(),
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.keys.len()
    }

    pub(crate) fn particles_of(&self, b: usize) -> &[u32] {
        &self.particles[self.starts[b]..self.starts[b + 1]]
    }
}

fn blocks_between(first: IVec3, last: IVec3) -> impl Iterator<Item = IVec3> {
    (first.x..=last.x).flat_map(move |x| {
        (first.y..=last.y).flat_map(move |y| (first.z..=last.z).map(move |z| IVec3::new(x, y, z)))
    })
}

/// The fluid fraction at the `SIDE³` stored points of block `block` (x fastest), summed over
/// `particles` in ascending order so that every block gets the same bits at a shared point.
pub(crate) fn block_field(
    grid: &Grid,
    block: IVec3,
    particles: &[u32],
    positions: &[Vec3],
) -> Vec<f32> {
    let first = block * BLOCK - 1;
    let last = first + (SIDE - 1);
    let mut field = vec![0f32; (SIDE * SIDE * SIDE) as usize];
    for &i in particles {
        let p = positions[i as usize] - grid.origin;
        let (lo, hi) = grid.support(p);
        let (lo, hi) = (lo.max(first), hi.min(last));
        for z in lo.z..=hi.z {
            let dz = z as f32 * grid.cell - p.z;
            for y in lo.y..=hi.y {
                let dy = y as f32 * grid.cell - p.y;
                let dyz = (dy * dy + dz * dz) * grid.inv_r2;
                if dyz >= 1.0 {
                    continue;
                }
                let row = ((z - first.z) * SIDE + (y - first.y)) * SIDE - first.x;
                for x in lo.x..=hi.x {
                    let dx = x as f32 * grid.cell - p.x;
                    let q = 1.0 - (dx * dx * grid.inv_r2 + dyz);
                    if q > 0.0 {
                        field[(row + x) as usize] += grid.weight * q * q * q;
                    }
                }
            }
        }
    }
    field
}
