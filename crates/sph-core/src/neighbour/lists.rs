//! Flat neighbour lists, built once per step from the grid and read by every pass of that step.

use super::grid::{Coordinates, LANES, Row};
use super::{NeighbourGrid, Rows};
use crate::kernel::PairKernel;
use crate::math::{Vec3, Vec3x8};
use rayon::iter::Either;
use rayon::prelude::*;
use wide::{f32x8, u32x8};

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
        self.gather(grid, sorted, true, &NoSum, &mut []);
    }

    /// [`NeighbourLists::build`], and in the same scan `sums[i] = Σ_j W(|x_i − x_j|²)` over
    /// sorted particle `i`'s neighbours (self excluded): the kernel sum of the density, taken
    /// while each candidate's distance is at hand, eight at a time. The order of the additions
    /// depends only on the lists, not on the thread count.
    ///
    /// # Panics
    /// If `sums` does not hold one slot per particle of `sorted`.
    pub fn build_with_kernel_sums(
        &mut self,
        grid: &NeighbourGrid,
        sorted: &[Vec3],
        w: impl PairKernel,
        sums: &mut [f32],
    ) {
        assert_eq!(sums.len(), sorted.len(), "one sum per particle");
        self.gather(grid, sorted, true, &KernelSum(w), sums);
    }

    /// Builds, for every point of `queries`, the list of the grid's particles (sorted indices, in
    /// the grid's order) strictly within `h` of it: the boundary samples near each fluid particle.
    pub fn build_between(&mut self, grid: &NeighbourGrid, queries: &[Vec3]) {
        self.gather(grid, queries, false, &NoSum, &mut []);
    }

    /// [`NeighbourLists::build_between`], and in the same scan `sums[q]`, what `sum` adds up over
    /// query `q`'s neighbours: the walls' share of a fluid particle's sums, read from the
    /// samples in the grid's order, contiguous, rather than gathered through the lists. The
    /// order of the additions depends only on the grid, not on the thread count.
    ///
    /// # Panics
    /// If `sums` does not hold one slot per query.
    pub(crate) fn build_between_with_sums<S: LaneSum>(
        &mut self,
        grid: &NeighbourGrid,
        queries: &[Vec3],
        sum: &S,
        sums: &mut [S::Total],
    ) {
        assert_eq!(sums.len(), queries.len(), "one sum per query");
        self.gather(grid, queries, false, sum, sums);
    }

    fn gather<S: LaneSum>(
        &mut self,
        grid: &NeighbourGrid,
        queries: &[Vec3],
        skip_self: bool,
        sum: &S,
        sums: &mut [S::Total],
    ) {
        self.ranges.resize(queries.len(), [0, 0]);
        let chunks = queries.len().div_ceil(CHUNK);
        self.chunks.resize_with(chunks, Vec::new);
        let scan = match (grid.is_folded(), skip_self) {
            (false, false) => scan_chunk::<false, false, S>,
            (false, true) => scan_chunk::<false, true, S>,
            (true, false) => scan_chunk::<true, false, S>,
            (true, true) => scan_chunk::<true, true, S>,
        };
        let sum_chunks = if S::ON {
            Either::Left(sums.par_chunks_mut(CHUNK))
        } else {
            Either::Right(
                (0..chunks)
                    .into_par_iter()
                    .map(|_| <&mut [S::Total]>::default()),
            )
        };
        self.ranges
            .par_chunks_mut(CHUNK)
            .zip(self.chunks.par_iter_mut())
            .zip(sum_chunks)
            .enumerate()
            .for_each(|(c, ((ranges, list), sums))| {
                let chunk = Chunk {
                    queries: &queries[c * CHUNK..],
                    first: c * CHUNK,
                    ranges,
                    list,
                    sums,
                };
                scan(grid, chunk, sum)
            });
    }

    /// The sorted indices of the neighbours of sorted particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        let [start, end] = self.ranges[i];
        &self.chunks[i / CHUNK][start as usize..end as usize]
    }

    /// Sorted particle `i`'s neighbours [`LANES`] at a time, the last block padded with `i`
    /// itself: a pair pass whose terms vanish at zero offset reads every block whole. Full
    /// blocks are read as they stand; a copy of a slice of any length compiles to a call to
    /// `memcpy`, which cost more than the pair terms when every block took it.
    #[inline(always)]
    pub fn blocks_of(&self, i: usize) -> impl Iterator<Item = [u32; LANES]> + '_ {
        self.of(i).chunks(LANES).map(move |block| {
            block.try_into().unwrap_or_else(|_| {
                let mut js = [i as u32; LANES];
                js[..block.len()].copy_from_slice(block);
                js
            })
        })
    }

    /// Fills `out` with the vectors `f(i, js)` gives for each block `js` of
    /// [`NeighbourLists::blocks_of`] (lane `k` for neighbour `js[k]`), laid out pair by pair as
    /// the lists are, in parallel, reusing `out`'s storage; and once particle `i`'s pairs are
    /// filled, calls `then(i, its values, &mut per_particle[i])`, while they are in cache.
    ///
    /// # Panics
    /// If `per_particle` does not hold one slot per particle of the lists.
    pub fn fill_pairs_then<U: Send>(
        &self,
        out: &mut PairValues<Vec3>,
        per_particle: &mut [U],
        f: impl Fn(usize, [u32; LANES]) -> Vec3x8 + Sync,
        then: impl Fn(usize, &[Vec3], &mut U) + Sync,
    ) {
        assert_eq!(per_particle.len(), self.len(), "one slot per particle");
        out.chunks.resize_with(self.chunks.len(), Vec::new);
        out.chunks
            .par_iter_mut()
            .zip(per_particle.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (values, slots))| {
                values.clear();
                for (k, slot) in slots.iter_mut().enumerate() {
                    let i = c * CHUNK + k;
                    let first = values.len();
                    for (js, block) in self.blocks_of(i).zip(self.of(i).chunks(LANES)) {
                        let v = f(i, js);
                        let (x, y, z) = (v.x.to_array(), v.y.to_array(), v.z.to_array());
                        values.extend((0..block.len()).map(|l| Vec3::new(x[l], y[l], z[l])));
                    }
                    then(i, &values[first..], slot);
                }
            });
    }

    /// The values of `values` (filled by [`NeighbourLists::fill_pairs_then`]) for the pairs of
    /// sorted particle `i`, in the order of [`NeighbourLists::of`].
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

/// What a build sums over each query's neighbours as it lists them, eight candidates at a time,
/// from the candidates' offsets and grid indices while they are at hand.
pub(crate) trait LaneSum: Sync {
    /// Whether there is a sum to take at all.
    const ON: bool;
    /// Whether a block's terms cost more than a branch that skips the blocks with no neighbour
    /// in them (mispredicted as often as not).
    const COSTLY: bool = false;
    /// The running sums of one query, lane by lane.
    type Lanes: Default;
    /// What one query's sums come to.
    type Total: Send;
    /// Adds the candidates `base..base + LANES` of the grid's order, at offsets `r = x − x_k`
    /// and squared distances `r2`, where `mask` has their bit set (the others may be anything,
    /// even infinite, and must add nothing).
    fn add(&self, sums: &mut Self::Lanes, r: Vec3x8, r2: f32x8, base: usize, mask: u32);
    /// The lanes added together.
    fn total(&self, sums: Self::Lanes) -> Self::Total;
}

/// No sum: the plain lists.
struct NoSum;

impl LaneSum for NoSum {
    const ON: bool = false;
    type Lanes = ();
    type Total = ();
    #[inline(always)]
    fn add(&self, _: &mut (), _: Vec3x8, _: f32x8, _: usize, _: u32) {}
    #[inline(always)]
    fn total(&self, _: ()) {}
}

/// The density kernel's sum `Σ_j W(r²_ij)`.
struct KernelSum<K>(K);

impl<K: PairKernel> LaneSum for KernelSum<K> {
    const ON: bool = true;
    type Lanes = f32x8;
    type Total = f32;
    #[inline(always)]
    fn add(&self, sums: &mut f32x8, _: Vec3x8, r2: f32x8, _: usize, mask: u32) {
        *sums += only_lanes(self.0.value_lanes(r2), mask);
    }
    #[inline(always)]
    fn total(&self, sums: f32x8) -> f32 {
        sums.reduce_add()
    }
}

/// One chunk's share of a build: its queries (the sorted particles `first..` where the lists
/// are of the grid's own particles), their ranges, their list and, if summing, their sums.
struct Chunk<'a, T> {
    queries: &'a [Vec3],
    first: usize,
    ranges: &'a mut [[u32; 2]],
    list: &'a mut Vec<u32>,
    sums: &'a mut [T],
}

/// Lists the neighbours of every query of the chunk. Consecutive queries mostly share a cell,
/// whose rows are found once; each row is a contiguous run whose distances are tested
/// [`LANES`] at a time. `FOLDED`: rows may hold other cells' particles.
fn scan_chunk<const FOLDED: bool, const SKIP_SELF: bool, S: LaneSum>(
    grid: &NeighbourGrid,
    chunk: Chunk<S::Total>,
    sum: &S,
) {
    let h2 = grid.cell_size() * grid.cell_size();
    let c = grid.coordinates();
    let mut rows = Rows::default();
    let mut cell = None;
    let mut len = 0;
    for (local, range) in chunk.ranges.iter_mut().enumerate() {
        let (i, x) = (chunk.first + local, chunk.queries[local]);
        let here = grid.cell_of(x);
        if cell != Some(here) {
            grid.rows_around(here, &mut rows);
            cell = Some(here);
        }
        let start = len;
        let mut total = S::Lanes::default();
        for row in rows.iter() {
            let (start, end) = (row.start as usize, row.end as usize);
            for base in (start..end).step_by(LANES) {
                let (r, r2) = offsets(x, c, base);
                let mut mask = r2.simd_lt(f32x8::splat(h2)).to_bitmask();
                if end - base < LANES {
                    mask &= (1 << (end - base)) - 1;
                }
                if SKIP_SELF && (base..base + LANES).contains(&i) {
                    mask &= !(1 << (i - base));
                }
                if FOLDED {
                    mask = in_row(grid, row, base, mask);
                }
                if S::ON && (!S::COSTLY || mask != 0) {
                    sum.add(&mut total, r, r2, base, mask);
                }
                len = append_lanes(chunk.list, len, base, mask);
            }
        }
        *range = [start as u32, len as u32];
        if S::ON {
            chunk.sums[local] = sum.total(total);
        }
    }
}

/// `values` with the lanes whose bit is clear in `mask` set to zero (whatever they held, NaN
/// included).
#[inline(always)]
pub(crate) fn only_lanes(values: f32x8, mask: u32) -> f32x8 {
    let bits = u32x8::splat(1) << u32x8::from_array(LANE_OFFSETS);
    let keep = (u32x8::splat(mask) & bits).simd_eq(bits);
    f32x8::from_bits(values.to_bits() & keep)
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
/// length: the set bits' lanes, packed by a table, in one vector store, with no branch on the
/// mask (in a fluid that has lost its initial lattice, which candidates are neighbours is as
/// good as random, and a loop over the set bits was mispredicted at nearly every vector: the
/// lists took 2.5 times as long on the same particles disordered). The list keeps `LANES`
/// slots of slack past its length; only the ranges say where the lists end.
#[inline(always)]
fn append_lanes(list: &mut Vec<u32>, len: usize, base: usize, mask: u32) -> usize {
    if list.len() < len + LANES {
        list.resize(len + LANES, 0);
    }
    let packed = u32x8::splat(base as u32) + u32x8::from_array(SET_LANES[mask as u8 as usize]);
    list[len..len + LANES].copy_from_slice(&packed.to_array());
    len + mask.count_ones() as usize
}

/// `SET_LANES[m]` lists the set bits of the eight-bit mask `m` in order, then zeros.
static SET_LANES: [[u32; LANES]; 1 << LANES] = set_lanes();

const fn set_lanes() -> [[u32; LANES]; 1 << LANES] {
    let mut table = [[0; LANES]; 1 << LANES];
    let mut mask = 0;
    while mask < 1 << LANES {
        let (mut lane, mut k) = (0, 0);
        while lane < LANES {
            if mask & (1 << lane) != 0 {
                table[mask][k] = lane as u32;
                k += 1;
            }
            lane += 1;
        }
        mask += 1;
    }
    table
}

/// The lane numbers `0..LANES`.
const LANE_OFFSETS: [u32; LANES] = [0, 1, 2, 3, 4, 5, 6, 7];

/// The offsets `x − x_k` and `|x − x_k|²` (summed x, y, z in turn: the same rounding as
/// [`super::within`]) of the sorted particles `k = base..base + LANES`. The coordinates are
/// padded past the last particle with points at infinity, never within.
#[inline(always)]
fn offsets(x: Vec3, c: &Coordinates, base: usize) -> (Vec3x8, f32x8) {
    let lanes = |axis: &[f32]| -> f32x8 {
        let block: [f32; LANES] = axis[base..base + LANES]
            .try_into()
            .expect("padded by LANES");
        f32x8::from_array(block)
    };
    let r = Vec3x8 {
        x: f32x8::splat(x.x) - lanes(&c.x),
        y: f32x8::splat(x.y) - lanes(&c.y),
        z: f32x8::splat(x.z) - lanes(&c.z),
    };
    (r, r.length_squared())
}
