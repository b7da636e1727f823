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
        self.ranges.resize(sorted.len(), [0, 0]);
        self.chunks
            .resize_with(sorted.len().div_ceil(CHUNK), Vec::new);
        self.ranges
            .par_chunks_mut(CHUNK)
            .zip(self.chunks.par_iter_mut())
            .enumerate()
            .for_each(|(c, (ranges, list))| {
                list.clear();
                for (local, range) in ranges.iter_mut().enumerate() {
                    let i = c * CHUNK + local;
                    let start = list.len() as u32;
                    grid.for_each_neighbour(sorted, sorted[i], |j, _, _| {
                        if j != i {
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
