//! How crowded a particle distribution is: the particles that have another closer than a given
//! distance. A fluid that pairs or clumps (the pairing instability, a wall that stacks particles)
//! shows up here long before it shows up in the density.

use super::NeighbourGrid;
use crate::math::Vec3;
use rayon::prelude::*;

/// The number of points that have another point strictly closer than `distance` (m, positive
/// and finite) to them. Points at one spot count too (all of them).
pub fn close_particles(positions: &[Vec3], distance: f32) -> usize {
    if positions.len() < 2 || !(distance.is_finite() && distance > 0.0) {
        return 0;
    }
    let mut grid = NeighbourGrid::new(distance);
    grid.rebuild(positions);
    let sorted: Vec<Vec3> = grid
        .order()
        .iter()
        .map(|&i| positions[i as usize])
        .collect();
    (0..sorted.len())
        .into_par_iter()
        .filter(|&k| {
            let mut crowded = false;
            grid.for_each_neighbour(&sorted, sorted[k], |j, _, _| crowded |= j != k);
            crowded
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_each_particle_of_a_close_pair() {
        let d = 0.01;
        let mut x: Vec<Vec3> = (0..10).map(|i| Vec3::new(i as f32 * d, 0.0, 0.0)).collect();
        assert_eq!(close_particles(&x, 0.1 * d), 0);
        x.push(Vec3::new(3.0 * d + 0.05 * d, 0.0, 0.0));
        x.push(x[7]);
        assert_eq!(close_particles(&x, 0.1 * d), 4);
        assert_eq!(close_particles(&x, 1.01 * d), x.len());
    }
}
