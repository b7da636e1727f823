//! The private scratch of a simulation: grid, neighbour lists and per-step arrays, reused.

use crate::forces::surface_tension::brackbill1992;
use crate::math::{Pose, Vec3};
use crate::neighbour::{NeighbourGrid, NeighbourLists};
use crate::solver::dfsph::Scratch;
use crate::solver::pbf;

/// Everything a step computes before it commits. Grown on the first step and reused after, so
/// steps do not allocate; never serialised.
#[derive(Debug, Default)]
pub(crate) struct Workspace {
    pub grid: NeighbourGrid,
    pub lists: NeighbourLists,
    /// Positions, velocities and ids permuted into cell order.
    pub positions: Vec<Vec3>,
    pub velocities: Vec<Vec3>,
    pub ids: Vec<u32>,
    pub densities: Vec<f32>,
    pub pressures: Vec<f32>,
    /// `p/ρ²`, for the pressure term of the acceleration pass.
    pub p_over_rho2: Vec<f32>,
    pub accelerations: Vec<Vec3>,
    /// Akinci's surface normals, when that surface tension is on.
    pub normals: Vec<Vec3>,
    /// The continuum surface force's arrays, when that surface tension is on.
    pub brackbill: brackbill1992::Scratch,
    /// The integrated state, swapped in when the step succeeds.
    pub next_positions: Vec<Vec3>,
    pub next_velocities: Vec<Vec3>,
    pub next_poses: Vec<Pose>,
    /// Whether the projection moved each particle this step, and the positions after parting
    /// the particles it brought together.
    pub touched: Vec<bool>,
    pub parted: Vec<Vec3>,
    /// DFSPH: the last step's density-solve pressures (Pa) in this step's order (this step's
    /// after its solve), and its solver arrays and reports.
    pub warm_start: Vec<f32>,
    pub dfsph: Scratch,
    /// PBF's solver arrays.
    pub pbf: pbf::Scratch,
    /// `m s p/ρ²` of this step's particles, for the force on the colliders.
    pub force_weights: Vec<f32>,
}

impl Workspace {
    pub fn new(h: f32) -> Self {
        Self {
            grid: NeighbourGrid::new(h),
            ..Self::default()
        }
    }
}
