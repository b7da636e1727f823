//! Flat neighbour lists, built once per step from the grid and read by every pass of that step.

use super::grid::{Coordinates, LANES, Row};
use super::{NeighbourGrid, Rows};
use crate::math::Vec3;
use rayon::prelude::*;
use wide::f32x8;

/// Particles per chunk: each chunk fills its own list, so building is a parallel gather.
const CHUNK: usize = 256;

/// The neighbours (strictly within `h`, self excluded) of every sorted particle, in CSR form split
/// into fixed chunks of particles. The chunk boundaries do not depend on the thread count, so
/// neither does the order of any list.
#[derive(Clone, Debug, Default)]
pub struct NeighbourLists {
    ranges: Vec<[u32; 2]>,
    chunks: Vec<Vec<u32>>,
}

impl NeighbourLists {
    /// Builds the lists for `sorted` (the grid's particles in its order), reusing all storage.
    pub fn build(&mut self, grid: &NeighbourGrid, sorted: &[Vec3]) {
        self.gather(grid, sorted, true);
    }

    /// Builds, for every point of `queries`, the list of the grid's particles (sorted indices, in
    /// the grid's order) strictly within `h` of it: the boundary samples near each fluid particle.
    pub fn build_between(&mut self, grid: &NeighbourGrid, queries: &[Vec3]) {
        self.gather(grid, queries, false);
    }

    fn gather(&mut self, grid: &NeighbourGrid, queries: &[Vec3], skip_self: bool) {
        self.ranges.resize(queries.len(), [0, 0]);
        self.chunks
            .resize_with(queries.len().div_ceil(CHUNK), Vec::new);
        let scan = match (grid.is_folded(), skip_self) {
            (false, false) => scan_chunk::<false, false>,
            (false, true) => scan_chunk::<false, true>,
            (true, false) => scan_chunk::<true, false>,
            (true, true) => scan_chunk::<true, true>,
        };
        self.ranges
            .par_chunks_mut(CHUNK)
            .zip(self.chunks.par_iter_mut())
            .enumerate()
            .for_each(|(c, (ranges, list))| {
                scan(grid, &queries[c * CHUNK..], c * CHUNK, ranges, list)
            });
    }

    /// The sorted indices of the neighbours of sorted particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        let [start, end] = self.ranges[i];
        &self.chunks[i / CHUNK][start as usize..end as usize]
    }

    /// Fills `out` with `f(i, j)` for every pair (sorted particle `i`, its `k`-th neighbour
    /// `j`), laid out as the lists are, in parallel; reuses `out`'s storage.
    pub fn fill_pairs<T: Copy + Default + Send>(
        &self,
        out: &mut PairValues<T>,
        f: impl Fn(usize, usize) -> T + Sync,
    ) {
        let mut none = vec![(); self.len()];
        self.fill_pairs_then(out, &mut none, f, |_, _, _| {});
    }

    /// [`NeighbourLists::fill_pairs`], and in the same pass, once particle `i`'s values are
    /// filled, `then(i, its values, &mut per_particle[i])`: a per-particle result of the pair
    /// values is made while they are still in cache.
    ///
    /// # Panics
    /// If `per_particle` does not hold one slot per particle of the lists.
    pub fn fill_pairs_then<T: Copy + Default + Send, U: Send>(
        &self,
        out: &mut PairValues<T>,
        per_particle: &mut [U],
        f: impl Fn(usize, usize) -> T + Sync,
        then: impl Fn(usize, &[T], &mut U) + Sync,
    ) {
        assert_eq!(per_particle.len(), self.len(), "one slot per particle");
        out.chunks.resize_with(self.chunks.len(), Vec::new);
        out.chunks
            .par_iter_mut()
            .zip(self.chunks.par_iter())
            .zip(per_particle.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((values, list), slots))| {
                values.clear();
                for (k, slot) in slots.iter_mut().enumerate() {
                    let i = c * CHUNK + k;
                    let [start, end] = self.ranges[i];
                    let first = values.len();
                    values.extend(
                        list[start as usize..end as usize]
                            .iter()
                            .map(|&j| f(i, j as usize)),
                    );
                    then(i, &values[first..], slot);
                }
            });
    }

    /// The values of `values` (filled by [`NeighbourLists::fill_pairs`]) for the pairs of sorted
    /// particle `i`, in the order of [`NeighbourLists::of`].
    #[inline]
    pub fn pairs_of<'a, T>(&self, values: &'a PairValues<T>, i: usize) -> &'a [T] {
        let [start, end] = self.ranges[i];
        &values.chunks[i / CHUNK][start as usize..end as usize]
    }

    /// The number of particles the lists cover.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Whether the lists cover no particle.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// The total number of (ordered) neighbour pairs.
    pub fn pair_count(&self) -> usize {
        self.ranges.iter().map(|[s, e]| (e - s) as usize).sum()
    }
}

/// One value per neighbour pair of a [`NeighbourLists`], such as the kernel gradients a solver
/// reads many times in one step.
#[derive(Clone, Debug, Default)]
pub struct PairValues<T> {
    chunks: Vec<Vec<T>>,
}

/// Lists the neighbours of `queries[k]` (the sorted particle `first + k` where the lists are
/// of the grid's own particles) for every slot `k` of `ranges`, into `list`. Consecutive
/// queries mostly share a cell, whose rows are found once; each row is a contiguous run whose
/// distances are tested [`LANES`] at a time. `FOLDED`: rows may hold other cells' particles.
fn scan_chunk<const FOLDED: bool, const SKIP_SELF: bool>(
    grid: &NeighbourGrid,
    queries: &[Vec3],
    first: usize,
    ranges: &mut [[u32; 2]],
    list: &mut Vec<u32>,
) {
    let h2 = grid.cell_size() * grid.cell_size();
    let c = grid.coordinates();
    let mut rows = Rows::default();
    let mut cell = None;
    let mut len = 0;
    for (local, range) in ranges.iter_mut().enumerate() {
        let (i, x) = (first + local, queries[local]);
        let here = grid.cell_of(x);
        if cell != Some(here) {
            grid.rows_around(here, &mut rows);
            cell = Some(here);
        }
        let start = len;
        for row in rows.iter() {
            let (start, end) = (row.start as usize, row.end as usize);
            for base in (start..end).step_by(LANES) {
                let mut mask = within_mask(x, h2, c, base);
                if end - base < LANES {
                    mask &= (1 << (end - base)) - 1;
                }
                if SKIP_SELF && (base..base + LANES).contains(&i) {
                    mask &= !(1 << (i - base));
                }
                if FOLDED {
                    mask = in_row(grid, row, base, mask);
                }
                len = append_lanes(list, len, base, mask);
            }
        }
        *range = [start as u32, len as u32];
    }
}

/// `mask` without the particles that lie in other cells folded into the row's buckets. Every
/// lane's key is tested, with no branch (the keys are padded past the last particle with keys
/// no row holds).
#[inline(always)]
fn in_row(grid: &NeighbourGrid, row: &Row, base: usize, mask: u32) -> u32 {
    let mut held = 0;
    for l in 0..LANES {
        held |= u32::from(row.holds(grid.key(base + l))) << l;
    }
    mask & held
}

/// Writes `base + l` for every set bit `l` of `mask` at `list[len..]` and returns the new
/// length. Every lane is written and the length advanced by its bit, with no branch on the
/// mask: in a fluid that has lost its initial lattice, which candidates are neighbours is as
/// good as random, and a loop over the set bits was mispredicted at nearly every vector (the
/// lists took 2.5 times as long on the same particles disordered). The list keeps `LANES`
/// slots of slack past its length; only the ranges say where the lists end.
#[inline(always)]
fn append_lanes(list: &mut Vec<u32>, len: usize, base: usize, mask: u32) -> usize {
    if list.len() < len + LANES {
        list.resize(len + LANES, 0);
    }
    let slots = &mut list[len..len + LANES];
    let mut k = 0;
    for l in 0..LANES {
        slots[k & (LANES - 1)] = (base + l) as u32;
        k += (mask >> l) as usize & 1;
    }
    len + k
}

/// Bit `l` set where sorted particle `base + l` lies strictly within `√h2` of `x`: the same
/// test, with the same rounding, as [`super::within`] (`|x − x_k|²`, summed x, y, z in turn).
/// The coordinates are padded past the last particle with points at infinity, never within.
#[inline(always)]
fn within_mask(x: Vec3, h2: f32, c: &Coordinates, base: usize) -> u32 {
    let lanes = |axis: &[f32]| -> f32x8 {
        let block: [f32; LANES] = axis[base..base + LANES]
            .try_into()
            .expect("padded by LANES");
        f32x8::from_array(block)
    };
    let dx = f32x8::splat(x.x) - lanes(&c.x);
    let dy = f32x8::splat(x.y) - lanes(&c.y);
    let dz = f32x8::splat(x.z) - lanes(&c.z);
    let r2 = dx * dx + dy * dy + dz * dz;
    r2.simd_lt(f32x8::splat(h2)).to_bitmask()
}
