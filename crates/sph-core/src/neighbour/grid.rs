//! A counting-sorted uniform grid over a bounding box, folded into a power-of-two bucket table.

use super::within;
use crate::math::Vec3;
use rayon::prelude::*;

/// Cells per axis are capped here so that a cell key packs into 21 bits per axis; particles past
/// the cap share the outermost cells, which stays correct (clamping never separates neighbours).
const MAX_CELLS_PER_AXIS: i64 = 1 << 21;

/// A uniform grid of cubic cells of size `h` over the particles' bounding box.
///
/// Cells map to buckets by their coordinates modulo a power-of-two table per axis, so the grid has
/// no fixed domain and never more buckets than eight times the particle count: a compact fluid
/// gets one bucket per cell (a dense grid, neighbouring cells adjacent in memory); a sparse spray
/// over a large box folds several cells into one bucket, and each particle's own cell key tells
/// them apart. Particles are counting-sorted by bucket; [`NeighbourGrid::order`] gives the
/// permutation, which is stable, so the same input always gives the same order.
#[derive(Clone, Debug, Default)]
pub struct NeighbourGrid {
    h: f32,
    layout: Layout,
    bucket_start: Vec<u32>,
    keys: Vec<u64>,
    order: Vec<u32>,
    coordinates: Coordinates,
    input_buckets: Vec<u32>,
}

/// Candidates the lists test at once: a row's coordinates are read this many at a time, so
/// that the distance test compiles to vector instructions.
pub(crate) use crate::math::LANES;

/// The sorted particles' coordinates, one array per axis (m), so that a row of candidates is
/// tested [`LANES`] at a time; each axis is padded with `LANES` points at infinity.
#[derive(Clone, Debug, Default)]
pub(crate) struct Coordinates {
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
}

impl NeighbourGrid {
    /// An empty grid for support radius `h` (metres, positive and finite).
    pub fn new(h: f32) -> Self {
        Self {
            h,
            layout: Layout {
                inv_h: 1.0 / h,
                ..Layout::default()
            },
            ..Self::default()
        }
    }

    /// The cell size `h` in metres.
    pub fn cell_size(&self) -> f32 {
        self.h
    }

    /// Sorts `positions` into cells. Reuses its arrays: no allocation once they have grown.
    pub fn rebuild(&mut self, positions: &[Vec3]) {
        let (min, max) = bounding_box(positions);
        let layout = &mut self.layout;
        layout.origin = min;
        let extent = (max - min) * layout.inv_h;
        layout.cells = [extent.x, extent.y, extent.z]
            .map(|e| (e.floor() as i64 + 1).clamp(1, MAX_CELLS_PER_AXIS));
        layout.shift = table_shifts(layout.cells, positions.len());
        let buckets = 1usize << layout.shift.iter().sum::<u32>();

        self.input_buckets.resize(positions.len(), 0);
        let layout = self.layout;
        self.input_buckets
            .par_iter_mut()
            .zip(positions.par_iter())
            .for_each(|(bucket, &p)| *bucket = layout.bucket_of(layout.cell_of(p)));
        self.counting_sort(buckets);
        self.gather_sorted(positions);
    }

    /// The coordinates of the particles in sorted order, and their cell keys where the grid is
    /// folded (a dense grid's buckets are its cells: no key is ever read).
    fn gather_sorted(&mut self, positions: &[Vec3]) {
        let n = positions.len();
        let c = &mut self.coordinates;
        // One resize to the padded length: growing to `n` first and then past it would double
        // the capacity.
        for axis in [&mut c.x, &mut c.y, &mut c.z] {
            axis.clear();
            axis.resize(n + LANES, f32::INFINITY);
        }
        c.x[..n]
            .par_iter_mut()
            .zip(c.y[..n].par_iter_mut())
            .zip(c.z[..n].par_iter_mut())
            .zip(self.order.par_iter())
            .for_each(|(((x, y), z), &i)| {
                let p = positions[i as usize];
                (*x, *y, *z) = (p.x, p.y, p.z);
            });
        self.keys.clear();
        if self.is_folded() {
            let layout = self.layout;
            self.keys.resize(n + LANES, NO_CELL);
            self.keys[..n]
                .par_iter_mut()
                .zip(self.order.par_iter())
                .for_each(|(key, &i)| *key = pack(layout.cell_of(positions[i as usize])));
        }
    }

    /// The sorted particles' coordinates.
    pub(crate) fn coordinates(&self) -> &Coordinates {
        &self.coordinates
    }

    /// The sorted order: entry `k` is the input index of the `k`-th particle in cell order.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Calls `f(k, x − x_k, |x − x_k|²)` for every sorted particle `k` strictly within `h` of `x`.
    ///
    /// `sorted` must be the positions given to [`NeighbourGrid::rebuild`], permuted by
    /// [`NeighbourGrid::order`]. The point `x` itself may be anywhere.
    #[inline]
    pub fn for_each_neighbour(
        &self,
        sorted: &[Vec3],
        x: Vec3,
        mut f: impl FnMut(usize, Vec3, f32),
    ) {
        let h2 = self.h * self.h;
        let mut rows = Rows::default();
        self.rows_around(self.cell_of(x), &mut rows);
        for row in rows.iter() {
            let run = row.start as usize..row.end as usize;
            for (k, &xk) in sorted.iter().enumerate().take(run.end).skip(run.start) {
                if (self.keys.is_empty() || row.holds(self.keys[k]))
                    && let Some((r, r2)) = within(x, xk, h2)
                {
                    f(k, r, r2);
                }
            }
        }
    }

    /// The cell `x` falls in, clamped into the grid (inlined: the lists ask it for every query).
    #[inline(always)]
    pub(crate) fn cell_of(&self, x: Vec3) -> [i64; 3] {
        self.layout.cell_of(x)
    }

    /// The sorted cell key of sorted particle `k` in a folded grid: particles with equal keys
    /// share a cell. The keys are padded with [`LANES`] keys of no cell.
    #[inline]
    pub(crate) fn key(&self, k: usize) -> u64 {
        self.keys[k]
    }

    /// Whether cells share buckets (the cloud spans more cells than the table holds): then each
    /// candidate's cell is checked as well as its distance.
    pub fn is_folded(&self) -> bool {
        let l = &self.layout;
        (0..3).any(|a| l.cells[a] > 1 << l.shift[a])
    }

    /// Replaces `rows` with the runs of sorted particles in the 3 × 3 × 3 cells around `cell`
    /// (clamped to the grid), row by row along x, in the order the lists keep: every particle
    /// within `h` of a point in `cell` lies in one of them.
    pub(crate) fn rows_around(&self, [cx, cy, cz]: [i64; 3], rows: &mut Rows) {
        rows.len = 0;
        if self.order.is_empty() {
            return;
        }
        let layout = &self.layout;
        let x0 = (cx - 1).max(0);
        let x1 = (cx + 1).min(layout.cells[0] - 1);
        for z in (cz - 1).max(0)..=(cz + 1).min(layout.cells[2] - 1) {
            for y in (cy - 1).max(0)..=(cy + 1).min(layout.cells[1] - 1) {
                let first = pack([x0, y, z]);
                let span = (x1 - x0) as u64;
                let mut push = |b0: usize, b1: usize| {
                    let (start, end) = (self.bucket_start[b0], self.bucket_start[b1 + 1]);
                    if end > start {
                        rows.rows[rows.len] = Row {
                            start,
                            end,
                            first,
                            span,
                        };
                        rows.len += 1;
                    }
                };
                let b0 = layout.bucket_of([x0, y, z]) as usize;
                let b1 = layout.bucket_of([x1, y, z]) as usize;
                if b1 >= b0 && b1 - b0 == (x1 - x0) as usize {
                    push(b0, b1);
                } else {
                    for x in x0..=x1 {
                        let b = layout.bucket_of([x, y, z]) as usize;
                        push(b, b);
                    }
                }
            }
        }
    }

    /// A stable counting sort by bucket into [`NeighbourGrid::order`]. Each bucket's start is
    /// advanced as it fills, to its end (the next bucket's start), then shifted back: no cursor
    /// array.
    fn counting_sort(&mut self, buckets: usize) {
        let starts = &mut self.bucket_start;
        starts.clear();
        starts.resize(buckets + 1, 0);
        for &b in &self.input_buckets {
            starts[b as usize + 1] += 1;
        }
        for b in 0..buckets {
            starts[b + 1] += starts[b];
        }
        self.order.resize(self.input_buckets.len(), 0);
        for (i, &b) in self.input_buckets.iter().enumerate() {
            let slot = &mut starts[b as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
        starts.copy_within(0..buckets, 1);
        starts[0] = 0;
    }
}

/// The rows around a cell: at most one per cell of the 3 × 3 × 3 block.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Rows {
    rows: [Row; 27],
    len: usize,
}

impl Rows {
    /// The rows, in the lists' order.
    #[inline]
    pub fn iter(&self) -> impl Iterator<Item = &Row> {
        self.rows[..self.len].iter()
    }
}

/// A run of sorted particles that holds a row of cells along x; where the grid is folded it may
/// hold other cells' particles too, which [`Row::holds`] tells apart.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Row {
    /// The run `start..end` of sorted particles.
    pub start: u32,
    pub end: u32,
    first: u64,
    span: u64,
}

impl Row {
    /// Whether a particle with cell key `key` lies in the row's cells.
    #[inline]
    pub fn holds(&self, key: u64) -> bool {
        key.wrapping_sub(self.first) <= self.span
    }
}

/// Where cells are and which bucket each folds into.
#[derive(Clone, Copy, Debug, Default)]
struct Layout {
    inv_h: f32,
    origin: Vec3,
    cells: [i64; 3],
    shift: [u32; 3],
}

impl Layout {
    /// The cell of `p`, clamped into the grid.
    #[inline(always)]
    fn cell_of(&self, p: Vec3) -> [i64; 3] {
        let c = (p - self.origin) * self.inv_h;
        // Truncation is the floor wherever the clamp keeps the value (v ≥ 0), and cheaper.
        let axis = |v: f32, n: i64| (v as i64).clamp(0, n - 1);
        [
            axis(c.x, self.cells[0]),
            axis(c.y, self.cells[1]),
            axis(c.z, self.cells[2]),
        ]
    }

    /// The bucket of a cell: its coordinates modulo the table's size per axis.
    #[inline]
    fn bucket_of(&self, [x, y, z]: [i64; 3]) -> u32 {
        let [sx, sy, sz] = self.shift;
        let fold = |v: i64, s: u32| (v as u64 & ((1u64 << s) - 1)) as u32;
        fold(x, sx) | fold(y, sy) << sx | fold(z, sz) << (sx + sy)
    }
}

/// The key that pads [`NeighbourGrid::key`] past the last particle: no row holds it, as the
/// packed keys use 63 bits.
const NO_CELL: u64 = u64::MAX;

/// Packs clamped cell coordinates into one key, x in the lowest bits, so that the keys of a row
/// of cells along x are consecutive integers.
#[inline]
fn pack([x, y, z]: [i64; 3]) -> u64 {
    x as u64 | (y as u64) << 21 | (z as u64) << 42
}

/// Bits of the bucket table per axis: enough for every cell where the table stays within four
/// times the particle count rounded up to a power of two (at most eight times), halving the
/// largest axis until it does. A folded row holds
/// other cells' particles too, so folding costs candidates: the 10.6k-particle dam break spread
/// over its 1.6 m tank (44 × 18 × 17 cells) folded at twice the count, and its lists took
/// 2.5 times as long as unfolded; the table costs 4 bytes a bucket.
fn table_shifts(cells: [i64; 3], particles: usize) -> [u32; 3] {
    let budget = (4 * particles).max(64).next_power_of_two().trailing_zeros();
    let mut shift = cells.map(|n| (n as u64).next_power_of_two().trailing_zeros());
    while shift.iter().sum::<u32>() > budget {
        let largest = (0..3).max_by_key(|&a| (shift[a], a)).unwrap_or(0);
        shift[largest] -= 1;
    }
    shift
}

fn bounding_box(positions: &[Vec3]) -> (Vec3, Vec3) {
    if positions.is_empty() {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    positions
        .par_iter()
        .fold(
            || (Vec3::INFINITY, Vec3::NEG_INFINITY),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        )
        .reduce(
            || (Vec3::INFINITY, Vec3::NEG_INFINITY),
            |(a, b), (c, d)| (a.min(c), b.max(d)),
        )
}
