//! The boundary particles of a simulation at the colliders' current poses, sorted into their
//! own grid, with the lists of the samples near each fluid particle.

use super::workspace::permute;
use crate::boundary::{Boundary, BoundarySamples};
use crate::kernel::DensityKernel;
use crate::math::{Pose, Vec3};
use crate::neighbour::{NeighbourGrid, NeighbourLists};

/// Placed boundary samples. The grid is rebuilt only when a collider has moved.
#[derive(Debug)]
pub(crate) struct BoundaryParticles {
    samples: BoundarySamples,
    grid: NeighbourGrid,
    placed_at: Option<Vec<Pose>>,
    world_x: Vec<Vec3>,
    world_v: Vec<Vec3>,
    /// Sorted positions (m), velocities (m/s) and `Ψ` (kg) of the samples.
    pub positions: Vec<Vec3>,
    pub velocities: Vec<Vec3>,
    pub psi: Vec<f32>,
    /// The collider of each sorted sample.
    pub colliders: Vec<u32>,
    /// The samples within `h` of each sorted fluid particle.
    pub lists: NeighbourLists,
}

impl BoundaryParticles {
    pub fn new(samples: BoundarySamples, h: f32) -> Self {
        Self {
            samples,
            grid: NeighbourGrid::new(h),
            placed_at: None,
            world_x: Vec::new(),
            world_v: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
            psi: Vec::new(),
            colliders: Vec::new(),
            lists: NeighbourLists::default(),
        }
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Places the samples with the colliders where `boundary` has them now, and lists those
    /// near each of the sorted fluid particles `fluid`.
    pub fn update(&mut self, boundary: &Boundary, fluid: &[Vec3]) {
        let poses: Vec<Pose> = (0..boundary.len()).map(|i| boundary.pose(i)).collect();
        let moving =
            (0..boundary.len()).any(|i| boundary.velocities(i) != (Vec3::ZERO, Vec3::ZERO));
        if moving || self.placed_at.as_ref() != Some(&poses) {
            let velocities: Vec<_> = (0..boundary.len())
                .map(|i| boundary.velocities(i))
                .collect();
            self.samples
                .place(&poses, &velocities, &mut self.world_x, &mut self.world_v);
            self.grid.rebuild(&self.world_x);
            permute(self.grid.order(), &self.world_x, &mut self.positions);
            permute(self.grid.order(), &self.world_v, &mut self.velocities);
            permute(self.grid.order(), self.samples.psi(), &mut self.psi);
            permute(
                self.grid.order(),
                self.samples.colliders(),
                &mut self.colliders,
            );
            self.placed_at = Some(poses);
        }
        self.lists.build_between(&self.grid, &self.positions, fluid);
    }

    /// The force (N) the fluid's pressure exerts on each of `count` colliders through the samples:
    /// the reaction to the walls' push `m Ψ_b s (p_i/ρ_i²) ∇W_ib` on every fluid particle `i`
    /// (sorted positions `x` in `grid`, pressures `p` in Pa, densities `rho`), with `s` the
    /// pressure gradient's scale. Summed per sample, then per collider in sample order, so the
    /// result does not depend on the thread count.
    #[allow(clippy::too_many_arguments)]
    pub fn forces(
        &self,
        count: usize,
        grid: &NeighbourGrid,
        x: &[Vec3],
        p: &[f32],
        rho: &[f32],
        kernel: &DensityKernel,
        mass_scale: f32,
    ) -> Vec<Vec3> {
        use rayon::prelude::*;
        let per_sample: Vec<Vec3> = self
            .positions
            .par_iter()
            .zip(self.psi.par_iter())
            .map(|(&xb, &psi)| {
                let mut sum = Vec3::ZERO;
                grid.for_each_neighbour(x, xb, |i, r, r2| {
                    // r = x_b − x_i; the gradient at the fluid particle is ∇W(x_i − x_b).
                    sum += kernel.gradient_r2(-r, r2) * (p[i] / (rho[i] * rho[i]));
                });
                sum * (psi * mass_scale)
            })
            .collect();
        let mut totals = vec![Vec3::ZERO; count];
        for (f, &c) in per_sample.iter().zip(&self.colliders) {
            totals[c as usize] += *f;
        }
        totals
    }

    /// What the passes read.
    pub fn view(&self) -> BoundaryView<'_> {
        BoundaryView {
            lists: &self.lists,
            positions: &self.positions,
            velocities: &self.velocities,
            psi: &self.psi,
        }
    }
}

/// The placed boundary samples as the passes read them.
#[derive(Clone, Copy)]
pub struct BoundaryView<'a> {
    /// The samples near each sorted fluid particle.
    pub lists: &'a NeighbourLists,
    /// Sample positions, m.
    pub positions: &'a [Vec3],
    /// Sample velocities, m/s.
    pub velocities: &'a [Vec3],
    /// Sample weights `Ψ`, kg.
    pub psi: &'a [f32],
}

impl BoundaryView<'_> {
    /// Calls `f(b, x_i − x_b, |x_i − x_b|²)` for every sample near sorted fluid particle `i`.
    #[inline]
    pub fn for_each_near(&self, i: usize, xi: Vec3, mut f: impl FnMut(usize, Vec3, f32)) {
        for &b in self.lists.of(i) {
            let b = b as usize;
            let r = xi - self.positions[b];
            f(b, r, r.length_squared());
        }
    }
}
