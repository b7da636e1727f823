//! The boundary particles of a simulation at the colliders' current poses, sorted into their
//! own grid, with the lists of the samples near each fluid particle.

use super::sums::{SampleLanes, WallDensity, WallGradients, WallSums};
use super::{BoundarySamples, BoundaryView};
use crate::boundary::Boundary;
use crate::kernel::{DensityKernel, PairKernel, WithKernel};
use crate::math::{Pose, Vec3};
use crate::neighbour::{NeighbourGrid, NeighbourLists, permute};

/// The colliders' poses and their linear and angular velocities (m/s, rad/s), as the samples
/// were last placed with them.
type Placement = (Vec<Pose>, Vec<(Vec3, Vec3)>);

/// Placed boundary samples. The grid is rebuilt only when a collider has moved.
#[derive(Debug)]
pub(crate) struct BoundaryParticles {
    samples: BoundarySamples,
    grid: NeighbourGrid,
    placed_at: Option<Placement>,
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
    /// The walls' share of each sorted fluid particle's sums, taken with its list.
    pub sums: Vec<WallSums>,
    lanes: SampleLanes,
    kernel: DensityKernel,
    /// Whether the sums include the gradient sums (DFSPH reads them; the others do not).
    gradients: bool,
    /// The collider every sample belongs to, if they all belong to one.
    only_collider: Option<u32>,
}

impl BoundaryParticles {
    /// The samples, to be listed within the support of `kernel`; `gradients`: whether the
    /// solver reads the walls' gradient sums, [`WallSums::gradient`] and [`WallSums::rate`].
    pub fn new(samples: BoundarySamples, kernel: DensityKernel, gradients: bool) -> Self {
        Self {
            samples,
            grid: NeighbourGrid::new(kernel.support()),
            placed_at: None,
            world_x: Vec::new(),
            world_v: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
            psi: Vec::new(),
            colliders: Vec::new(),
            lists: NeighbourLists::default(),
            sums: Vec::new(),
            lanes: SampleLanes::default(),
            kernel,
            gradients,
            only_collider: None,
        }
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Places the samples with the colliders where `boundary` has them now, and lists those
    /// near each of the sorted fluid particles `fluid` with the walls' share of its sums.
    pub fn update(&mut self, boundary: &Boundary, fluid: &[Vec3]) {
        let poses: Vec<Pose> = (0..boundary.len()).map(|i| boundary.pose(i)).collect();
        let velocities: Vec<_> = (0..boundary.len())
            .map(|i| boundary.velocities(i))
            .collect();
        // The velocities count too: a collider stopped where it stands keeps its pose, and its
        // samples must stop with it.
        let placed = (poses, velocities);
        if self.placed_at.as_ref() != Some(&placed) {
            let (poses, velocities) = &placed;
            self.samples
                .place(poses, velocities, &mut self.world_x, &mut self.world_v);
            self.grid.rebuild(&self.world_x);
            permute(self.grid.order(), &self.world_x, &mut self.positions);
            permute(self.grid.order(), &self.world_v, &mut self.velocities);
            permute(self.grid.order(), self.samples.psi(), &mut self.psi);
            permute(
                self.grid.order(),
                self.samples.colliders(),
                &mut self.colliders,
            );
            self.lanes.fill(&self.psi, &self.velocities);
            self.placed_at = Some(placed);
            self.only_collider = match self.colliders.split_first() {
                Some((&c, rest)) if rest.iter().all(|&o| o == c) => Some(c),
                _ => None,
            };
        }
        self.sums.resize(fluid.len(), WallSums::default());
        self.kernel.dispatch(ListWithSums {
            grid: &self.grid,
            lanes: &self.lanes,
            gradients: self.gradients,
            fluid,
            lists: &mut self.lists,
            sums: &mut self.sums,
        });
    }

    /// The force (N) the fluid's pressure exerts on each of `count` colliders through the samples:
    /// the reaction to the walls' push `Ψ_b w_i ∇W_ib` on every sorted fluid particle `i` at
    /// `x` (the positions the lists were built for), with weights `w_i = m s p_i/ρ_i²` (`s` the
    /// pressure gradient's scale). Summed over fixed chunks of particles, then chunk by chunk,
    /// so the result does not depend on the thread count.
    pub fn forces(
        &self,
        count: usize,
        x: &[Vec3],
        weights: &[f32],
        kernel: &DensityKernel,
    ) -> Vec<Vec3> {
        use rayon::prelude::*;
        const CHUNK: usize = 1024;
        let view = self.view();
        let partial: Vec<Vec<Vec3>> = (0..x.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut totals = vec![Vec3::ZERO; count];
                for i in c * CHUNK..((c + 1) * CHUNK).min(x.len()) {
                    view.for_each_near(i, x[i], |b, r, r2| {
                        totals[self.colliders[b] as usize] +=
                            kernel.gradient_r2(r, r2) * (self.psi[b] * weights[i]);
                    });
                }
                totals
            })
            .collect();
        partial
            .iter()
            .fold(vec![Vec3::ZERO; count], |mut sum, part| {
                sum.iter_mut().zip(part).for_each(|(s, p)| *s += *p);
                sum
            })
    }

    /// [`BoundaryParticles::forces`] from each sorted fluid particle's sum `Σ_b Ψ_b ∇W_ib`
    /// (kg/m⁴) over its samples, where the lists took it ([`WallSums::gradient`]): the reaction
    /// `Σ_i w_i Σ_b Ψ_b ∇W_ib` without a second walk over the samples. `None` where the sums
    /// hold no gradients, or the samples belong to several colliders, whose shares the sums do
    /// not keep apart.
    pub fn forces_from_gradient_sums(&self, count: usize, weights: &[f32]) -> Option<Vec<Vec3>> {
        use rayon::prelude::*;
        const CHUNK: usize = 1024;
        debug_assert_eq!(
            weights.len(),
            self.sums.len(),
            "one weight per fluid particle"
        );
        if !self.gradients {
            return None;
        }
        let c = self.only_collider? as usize;
        let partial: Vec<Vec3> = weights
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(k, chunk)| {
                let first = k * CHUNK;
                let mut total = Vec3::ZERO;
                for (i, &w) in (first..).zip(chunk) {
                    total += self.sums[i].gradient * w;
                }
                total
            })
            .collect();
        let mut forces = vec![Vec3::ZERO; count];
        forces[c] = partial.iter().fold(Vec3::ZERO, |sum, &p| sum + p);
        Some(forces)
    }

    /// What the passes read.
    pub fn view(&self) -> BoundaryView<'_> {
        BoundaryView {
            lists: &self.lists,
            positions: &self.positions,
            velocities: &self.velocities,
            psi: &self.psi,
            sums: &self.sums,
        }
    }
}

/// The lists and sums of [`BoundaryParticles::update`], compiled for each kernel.
struct ListWithSums<'a> {
    grid: &'a NeighbourGrid,
    lanes: &'a SampleLanes,
    gradients: bool,
    fluid: &'a [Vec3],
    lists: &'a mut NeighbourLists,
    sums: &'a mut [WallSums],
}

impl WithKernel for ListWithSums<'_> {
    type Output = ();

    fn run<K: PairKernel>(self, kernel: K) {
        let lanes = self.lanes;
        if self.gradients {
            let sum = WallGradients { kernel, lanes };
            self.lists
                .build_between_with_sums(self.grid, self.fluid, &sum, self.sums);
        } else {
            let sum = WallDensity { kernel, lanes };
            self.lists
                .build_between_with_sums(self.grid, self.fluid, &sum, self.sums);
        }
    }
}
