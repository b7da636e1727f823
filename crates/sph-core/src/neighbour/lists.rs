//! Flat neighbour lists, built once per step from the grid and read by every pass of that step.

use super::NeighbourGrid;
use crate::math::Vec3;
use rayon::prelude::*;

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
        self.gather(grid, sorted, sorted, true);
    }

    /// Builds, for every point of `queries`, the list of the grid's particles (`sorted`, in the
    /// grid's order) strictly within `h` of it: the boundary samples near each fluid particle.
    pub fn build_between(&mut self, grid: &NeighbourGrid, sorted: &[Vec3], queries: &[Vec3]) {
        self.gather(grid, sorted, queries, false);
    }

    fn gather(&mut self, grid: &NeighbourGrid, sorted: &[Vec3], queries: &[Vec3], skip_self: bool) {
        self.ranges.resize(queries.len(), [0, 0]);
        self.chunks
            .resize_with(queries.len().div_ceil(CHUNK), Vec::new);
        self.ranges
            .par_chunks_mut(CHUNK)
            .zip(self.chunks.par_iter_mut())
            .enumerate()
            .for_each(|(c, (ranges, list))| {
                list.clear();
                for (local, range) in ranges.iter_mut().enumerate() {
                    let i = c * CHUNK + local;
                    let start = list.len() as u32;
                    grid.for_each_neighbour(sorted, queries[i], |j, _, _| {
                        if !(skip_self && j == i) {
                            list.push(j as u32);
                        }
                    });
                    *range = [start, list.len() as u32];
                }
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
        out.chunks.resize_with(self.chunks.len(), Vec::new);
        out.chunks
            .par_iter_mut()
            .zip(self.chunks.par_iter())
            .enumerate()
            .for_each(|(c, (values, list))| {
                values.clear();
                let first = c * CHUNK;
                let last = (first + CHUNK).min(self.ranges.len());
                for i in first..last {
                    let [start, end] = self.ranges[i];
                    values.extend(
                        list[start as usize..end as usize]
                            .iter()
                            .map(|&j| f(i, j as usize)),
                    );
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
