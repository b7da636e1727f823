//! The particles as the fluid look draws them, grouped in cells two spacings wide: spray, the
//! particles that have left the water (found by counting their neighbours), drawn as droplets
//! instead of smoothed into (or flat against) the surface; and the water's thickness, drawn from
//! one blob per cell of the volume of its particles (a few times fewer spheres to draw than
//! particles, which a software rasteriser pays for each).

use glam::{IVec3, Vec3};
use rayon::prelude::*;

/// The particles split for the fluid look.
pub(crate) struct Split {
    /// Whether each particle is spray.
    pub(crate) spray: Vec<bool>,
    /// The water's thickness blobs, one per cell that holds water: centre (m) and the radius
    /// (m) of a sphere of its particles' volume.
    pub(crate) blobs: Vec<[f32; 4]>,
}

/// Splits particles of `radius` (m) into spray (fewer than `fewest` others within four radii)
/// and the water's blobs. The same positions give the same split whatever the thread count.
pub(crate) fn split(positions: &[Vec3], radius: f32, fewest: u32) -> Split {
    let reach = 4.0 * radius;
    let grid = Grid::over(positions, reach);
    let cells = sorted_cells(positions, &grid);
    let spray = if fewest == 0 {
        vec![false; positions.len()]
    } else {
        isolated(positions, &cells, &grid, reach, fewest)
    };
    let blobs = blobs(positions, &cells, &spray, radius);
    Split { spray, blobs }
}

/// Cells of side at least `reach`, on a lattice fixed in space (so that water moving through
/// it keeps its blobs from frame to frame), counted from the cell of the particles' lowest
/// corner, and never so small that their coordinates pass 2²⁰ (a tiny radius over a wide scene
/// would otherwise put every particle in one saturated cell, and the count would take every
/// pair).
struct Grid {
    origin: Vec3,
    side: f32,
}

impl Grid {
    fn over(positions: &[Vec3], reach: f32) -> Self {
        let (lo, hi) = positions
            .par_iter()
            .fold_with(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), &p| (lo.min(p), hi.max(p)),
            )
            .reduce(
                || (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |a, b| (a.0.min(b.0), a.1.max(b.1)),
            );
        let extent = (hi - lo).max_element().max(0.0);
        let side = reach.max(extent / (1 << 20) as f32);
        let origin = if lo.is_finite() {
            (lo / side).floor() * side
        } else {
            Vec3::ZERO
        };
        Self { origin, side }
    }

    fn cell_of(&self, p: Vec3) -> IVec3 {
        ((p - self.origin) / self.side).floor().as_ivec3()
    }
}

/// Each particle's cell and its index, sorted by cell then index.
fn sorted_cells(positions: &[Vec3], grid: &Grid) -> Vec<(IVec3, u32)> {
    let mut cells: Vec<(IVec3, u32)> = positions
        .par_iter()
        .enumerate()
        .map(|(i, &p)| (grid.cell_of(p), i as u32))
        .collect();
    cells.par_sort_unstable_by_key(|&(c, i)| (c.to_array(), i));
    cells
}

/// One blob per cell of the particles that are not spray: at their centroid, of their volume.
fn blobs(positions: &[Vec3], cells: &[(IVec3, u32)], spray: &[bool], radius: f32) -> Vec<[f32; 4]> {
    let mut out = Vec::new();
    for run in cells.chunk_by(|a, b| a.0 == b.0) {
        let water = run.iter().filter(|&&(_, i)| !spray[i as usize]);
        let (sum, count) = water.fold((Vec3::ZERO, 0u32), |(s, n), &(_, i)| {
            (s + positions[i as usize], n + 1)
        });
        if count > 0 {
            let centre = sum / count as f32;
            let size = radius * (count as f32).cbrt();
            out.push([centre.x, centre.y, centre.z, size]);
        }
    }
    out
}

/// Whether each particle has fewer than `fewest` others within `reach` metres, each count
/// stopping as soon as it reaches `fewest` (so the bulk costs a few distance tests).
fn isolated(
    positions: &[Vec3],
    cells: &[(IVec3, u32)],
    grid: &Grid,
    reach: f32,
    fewest: u32,
) -> Vec<bool> {
    let cell = |p: Vec3| grid.cell_of(p);
    let reach_squared = reach * reach;
    positions
        .par_iter()
        .enumerate()
        .map(|(i, &p)| {
            let home = cell(p);
            let mut count = 0;
            for offset in NEIGHBOUR_CELLS {
                let c = (home + offset).to_array();
                let start = cells.partition_point(|&(k, _)| k.to_array() < c);
                for &(k, j) in &cells[start..] {
                    if k.to_array() != c {
                        break;
                    }
                    let near = j as usize != i
                        && positions[j as usize].distance_squared(p) < reach_squared;
                    count += u32::from(near);
                    if count >= fewest {
                        return false;
                    }
                }
            }
            true
        })
        .collect()
}

/// The cell and its 26 neighbours, the cell itself first (where most neighbours are).
const NEIGHBOUR_CELLS: [IVec3; 27] = {
    let mut cells = [IVec3::ZERO; 27];
    let mut k = 1;
    let mut i = 0;
    while i < 27 {
        let offset = IVec3::new(i % 3 - 1, (i / 3) % 3 - 1, i / 9 - 1);
        if !(offset.x == 0 && offset.y == 0 && offset.z == 0) {
            cells[k] = offset;
            k += 1;
        }
        i += 1;
    }
    cells
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Against counting every pair: a block of water with a few drops around it.
    #[test]
    fn isolated_particles_are_those_a_count_of_every_pair_finds() {
        let mut positions = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..4 {
                    positions.push(Vec3::new(i as f32, j as f32, k as f32) * 0.01);
                }
            }
        }
        positions.extend([
            Vec3::new(0.05, 0.2, 0.05),
            Vec3::new(0.3, 0.0, 0.0),
            Vec3::new(0.305, 0.0, 0.0),
            Vec3::new(-0.02, -0.021, 0.0),
        ]);
        for (reach, fewest) in [(0.02, 4), (0.015, 1), (0.02, 40)] {
            let found = split(&positions, reach / 4.0, fewest).spray;
            for (i, p) in positions.iter().enumerate() {
                let others = positions
                    .iter()
                    .enumerate()
                    .filter(|&(j, q)| j != i && q.distance_squared(*p) < reach * reach)
                    .count();
                assert_eq!(found[i], others < fewest as usize, "particle {i} at {p}");
            }
        }
        assert_eq!(
            split(&positions, 0.005, 0).spray,
            vec![false; positions.len()]
        );
    }

    /// A radius far below the scene's size (10⁻¹² m over a metre) keeps its cells' coordinates
    /// within 2²⁰, where they had saturated at i32's end and put every particle in one cell
    /// (40,000 particles took 2.7 s to count, every pair against every other).
    #[test]
    fn cells_stay_small_whatever_the_radius() {
        let positions: Vec<Vec3> = (0..1000)
            .map(|k| Vec3::new((k % 10) as f32, (k / 10 % 10) as f32, (k / 100) as f32) * 0.1)
            .collect();
        let grid = Grid::over(&positions, 4e-12);
        let cells: Vec<IVec3> = positions.iter().map(|&p| grid.cell_of(p)).collect();
        assert!(
            cells
                .iter()
                .all(|c| c.min_element() >= 0 && c.max_element() <= 1 << 20)
        );
        let distinct: std::collections::BTreeSet<[i32; 3]> =
            cells.iter().map(|c| c.to_array()).collect();
        assert_eq!(distinct.len(), 1000, "each particle in a cell of its own");
        assert!(split(&positions, 1e-12, 1).spray.iter().all(|&s| s));
    }

    /// The blobs hold the water's volume and centre of mass, and none of the spray's.
    #[test]
    fn blobs_keep_the_waters_volume_and_centre() {
        let radius = 0.005;
        let mut positions: Vec<Vec3> = (0..500)
            .map(|k| Vec3::new((k % 10) as f32, (k / 10 % 10) as f32, (k / 100) as f32) * 0.01)
            .collect();
        positions.push(Vec3::new(0.5, 0.5, 0.5));
        let s = split(&positions, radius, 4);
        assert_eq!(
            s.spray.iter().filter(|&&x| x).count(),
            1,
            "the lone one is spray"
        );
        let volume: f32 = s.blobs.iter().map(|b| b[3].powi(3)).sum();
        assert!(
            (volume / radius.powi(3) - 500.0).abs() < 0.01,
            "volume of {volume}"
        );
        let centre = s
            .blobs
            .iter()
            .map(|b| Vec3::new(b[0], b[1], b[2]) * b[3].powi(3))
            .sum::<Vec3>()
            / volume;
        assert!(
            (centre - Vec3::new(0.045, 0.045, 0.02)).length() < 1e-5,
            "centre {centre}"
        );
    }
}
