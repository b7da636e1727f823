//! Neighbour search: a uniform grid of cells of size `h`, its flat neighbour lists, and the naive oracle.

mod close;
mod grid;
mod lists;
mod naive;

pub use close::close_particles;
pub use grid::NeighbourGrid;
pub(crate) use grid::Rows;
pub(crate) use lists::{LaneSum, only_lanes};
pub use lists::{NeighbourLists, PairValues};
pub use naive::naive_neighbours;

use crate::math::Vec3;

/// Whether `b` lies strictly within distance `√h2` of `a`; returns `a − b` and its squared length.
///
/// The grid and the naive oracle share this one test, so they agree bit for bit at `r = h`.
#[inline]
pub(crate) fn within(a: Vec3, b: Vec3, h2: f32) -> Option<(Vec3, f32)> {
    let r = a - b;
    let r2 = r.length_squared();
    (r2 < h2).then_some((r, r2))
}

/// `out[k] = input[order[k]]`, in parallel, reusing `out`: a field brought into the grid's cell
/// order ([`NeighbourGrid::order`]).
pub(crate) fn permute<T: Copy + Send + Sync + Default>(
    order: &[u32],
    input: &[T],
    out: &mut Vec<T>,
) {
    use rayon::prelude::*;
    out.resize(order.len(), T::default());
    out.par_iter_mut()
        .zip(order.par_iter())
        .for_each(|(o, &i)| *o = input[i as usize]);
}
