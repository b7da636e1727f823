//! The pair terms of the acceleration pass, as types. A scene's pressure force, viscosity and
//! surface tension each pick one implementation of a trait here, and the pass is compiled once
//! per combination (monomorphised): a term the scene leaves off is not in its loop, and the
//! choice is checked by the compiler, not by a code.

use super::SurfaceTension;
pub(crate) use super::lanes::{LaneSums, Neighbours};
use crate::boundary::BoundaryView;
use crate::kernel::Kernels;
use crate::kernel::PairKernel;
use crate::math::Vec3;

/// Fluid particle `i`'s own values, read by every term (sorted order, SI units).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Own {
    pub i: usize,
    /// Position, m.
    pub x: Vec3,
    /// Velocity, m/s.
    pub v: Vec3,
    /// Pressure, Pa.
    pub p: f32,
    /// Density, kg/m³.
    pub rho: f32,
    /// `p/ρ²`, m⁵/(kg s²).
    pub p_over_rho2: f32,
}

/// One neighbour `j` of particle `i`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Neighbour {
    pub j: usize,
    /// `x_i − x_j`, m, its squared length (m²) and its length (m).
    pub r: Vec3,
    pub r2: f32,
    pub d: f32,
    /// `j`'s velocity (m/s), pressure (Pa), density (kg/m³) and `p/ρ²` (m⁵/(kg s²)).
    pub v: Vec3,
    pub p: f32,
    pub rho: f32,
    pub p_over_rho2: f32,
}

/// What a particle's terms add into. Each term adds into its own sum, always in the same order:
/// f32 addition is not associative, so the order is part of the result.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sums {
    /// Force density, N/m³ (divided by `ρ_i` at the end).
    pub force: Vec3,
    /// Acceleration, m/s².
    pub acceleration: Vec3,
}

/// What the terms read that is the same for every particle, with `K` the density kernel.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constants<'a, K> {
    pub kernels: Kernels,
    /// The density kernel, for pressure gradients.
    pub density: K,
    /// Particle mass, kg.
    pub mass: f32,
    /// `μ m`, Pa·s·kg.
    pub mu_mass: f32,
    /// Whether the walls' samples take part in the viscosity (no-slip walls).
    pub no_slip: bool,
    /// Rest density, kg/m³.
    pub rest_density: f32,
    /// The surface tension's settings (zero when off).
    pub tension: SurfaceTension,
    /// Akinci's `γ` (1/s² per kg/m³) and `γ m`.
    pub gamma: f32,
    pub gamma_m: f32,
    /// Akinci's normals ([`crate::forces::surface_tension::akinci2013::normals`]).
    pub normals: &'a [Vec3],
    /// The continuum surface force's accelerations, m/s².
    pub surface_accelerations: &'a [Vec3],
}

/// A pressure force: its pair term (one pair, and eight at once) and the walls' push.
pub(crate) trait PressureTerm {
    fn pair<K: PairKernel>(c: &Constants<'_, K>, own: &Own, n: &Neighbour, sums: &mut Sums);
    fn pair_lanes<K: PairKernel>(
        c: &Constants<'_, K>,
        own: &Own,
        n: &Neighbours,
        sums: &mut LaneSums,
    );
    fn walls<K: PairKernel>(c: &Constants<'_, K>, own: &Own, b: &BoundaryView, sums: &mut Sums);
}

/// A viscosity: its pair term, one pair and eight at once, and the walls' share.
pub(crate) trait ViscosityTerm {
    fn pair<K: PairKernel>(c: &Constants<'_, K>, own: &Own, n: &Neighbour, sums: &mut Sums);
    fn pair_lanes<K: PairKernel>(
        c: &Constants<'_, K>,
        own: &Own,
        n: &Neighbours,
        sums: &mut LaneSums,
    );
    fn walls<K: PairKernel>(c: &Constants<'_, K>, own: &Own, b: &BoundaryView, sums: &mut Sums);
}

/// A surface tension: a sum of its own over the neighbours, then its share of the sums, and an
/// acceleration (m/s²) of its own that the pass adds last.
pub(crate) trait SurfaceTerm {
    /// Whether the pass may take its pairs eight at a time: only where the term has no pairs.
    const LANES: bool;
    type Sum: Copy;
    fn start<K: PairKernel>(c: &Constants<'_, K>, own: &Own) -> Self::Sum;
    fn pair<K: PairKernel>(c: &Constants<'_, K>, own: &Own, n: &Neighbour, sum: &mut Self::Sum);
    fn finish<K: PairKernel>(c: &Constants<'_, K>, sum: Self::Sum, sums: &mut Sums) -> Vec3;
}

/// A term the scene leaves off: nothing, compiled to nothing.
pub(crate) struct Off;

impl PressureTerm for Off {
    #[inline(always)]
    fn pair<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &Neighbour, _: &mut Sums) {}
    #[inline(always)]
    fn pair_lanes<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &Neighbours, _: &mut LaneSums) {}
    #[inline(always)]
    fn walls<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &BoundaryView, _: &mut Sums) {}
}

impl ViscosityTerm for Off {
    #[inline(always)]
    fn pair<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &Neighbour, _: &mut Sums) {}
    #[inline(always)]
    fn pair_lanes<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &Neighbours, _: &mut LaneSums) {}
    #[inline(always)]
    fn walls<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &BoundaryView, _: &mut Sums) {}
}

impl SurfaceTerm for Off {
    const LANES: bool = true;
    type Sum = ();
    #[inline(always)]
    fn start<K: PairKernel>(_: &Constants<'_, K>, _: &Own) {}
    #[inline(always)]
    fn pair<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &Neighbour, _: &mut ()) {}
    #[inline(always)]
    fn finish<K: PairKernel>(_: &Constants<'_, K>, _: (), _: &mut Sums) -> Vec3 {
        Vec3::ZERO
    }
}
