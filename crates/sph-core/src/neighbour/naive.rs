//! The O(N²) neighbour search, kept as the oracle the grid is tested against.

use super::within;
use crate::math::Vec3;

/// For every point, the indices of all other points strictly closer than `h`, in ascending order.
///
/// Quadratic in the number of points: meant for tests, not for simulation.
pub fn naive_neighbours(positions: &[Vec3], h: f32) -> Vec<Vec<u32>> {
    let h2 = h * h;
    positions
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            positions
                .iter()
                .enumerate()
                .filter(|&(j, &b)| j != i && within(a, b, h2).is_some())
                .map(|(j, _)| j as u32)
                .collect()
        })
        .collect()
}
