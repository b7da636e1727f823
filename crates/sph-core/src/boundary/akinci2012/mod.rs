//! Boundary particles (Akinci et al., *Versatile rigid-fluid coupling for incompressible SPH*,
//! SIGGRAPH 2012): each collider's surface sampled at the fluid's spacing, each sample weighted
//! by the volume it stands for, so that a wall contributes the density the missing fluid would.
//!
//! The samples lie a little behind the surface: on the surface itself a single layer weighted
//! by Akinci's `Ψ` gives a particle touching the wall at its collision radius `d/2` the density
//! `0.70 ρ₀` (the cubic spline's plane integral at `d/2` over that at 0, `h = 2d`; measured
//! 695 kg/m³) where the missing fluid holds `0.15 ρ₀`, so a lattice of fluid placed against a
//! wall starts 55 % over-dense there and DFSPH, which restores rest density within one step,
//! flings it off at metres per second. [`wall_offset`] finds the depth at which a flat wall
//! gives a lattice touching it exactly its rest density, for the scene's kernel and support.
//!
//! Here are the whole method's parts: the sampling and `Ψ` ([`samples`]), the samples placed
//! with the colliders and listed near each fluid particle ([`particles`]), and the walls' share
//! of each sum the fluid takes: density (eq. 6) and the gradient sums DFSPH's solves read
//! (taken with the lists, [`sums`]), the pressure push (eq. 10), the friction of artificial
//! viscosity (eq. 11).

pub(crate) mod particles;
pub(crate) mod samples;
pub(crate) mod sums;

pub(crate) use particles::BoundaryParticles;
pub(crate) use samples::BoundarySamples;
pub use samples::{SAMPLE_FRACTION, sample_surface, wall_offset};
pub use sums::WallSums;

use crate::kernel::PairKernel;
use crate::math::{LANES, Vec3, Vec3x8};
use crate::neighbour::NeighbourLists;
use wide::f32x8;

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
    /// The walls' share of each sorted fluid particle's sums.
    pub sums: &'a [WallSums],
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

    /// The samples near sorted fluid particle `i` eight at a time: their positions (m) and `Ψ`
    /// (kg), the last block's spare lanes at its first sample with `Ψ = 0`.
    #[inline]
    pub fn blocks_near(&self, i: usize) -> impl Iterator<Item = (Vec3x8, f32x8)> + '_ {
        self.lists.of(i).chunks(LANES).map(|block| {
            let mut samples = [block[0]; LANES];
            samples[..block.len()].copy_from_slice(block);
            let mut psi = [0.0; LANES];
            for (psi, &b) in psi.iter_mut().zip(block) {
                *psi = self.psi[b as usize];
            }
            (Vec3x8::gather(self.positions, samples), f32x8::from(psi))
        })
    }
}

/// The walls' push on fluid particle `i`: `−Σ_b Ψ_b (p_i/ρ_i²) ∇W_ib` (Akinci et al. 2012,
/// eq. 10), the pressure of the missing fluid mirrored from the particle's own, with the
/// kernel gradient `grad(r⃗, r²)`.
#[inline]
pub(crate) fn pressure_push(
    b: &BoundaryView,
    i: usize,
    xi: Vec3,
    p_over_rho2: f32,
    grad: impl Fn(Vec3, f32) -> Vec3,
) -> Vec3 {
    let mut sum = Vec3::ZERO;
    b.for_each_near(i, xi, |s, r, r2| sum += grad(r, r2) * b.psi[s]);
    sum * -p_over_rho2
}

/// The walls' friction on fluid particle `i` (Akinci et al. 2012, eq. 11): a pair viscosity
/// `pi(x_i − x_b, |x_i − x_b|², v_b)` (Monaghan's `Π`, m⁵/(kg s²)) with each sample's `Ψ` for
/// its mass, subtracted from `acceleration` (m/s²) sample by sample.
#[inline]
pub(crate) fn friction(
    b: &BoundaryView,
    i: usize,
    xi: Vec3,
    w: &impl PairKernel,
    acceleration: &mut Vec3,
    pi: impl Fn(Vec3, f32, Vec3) -> f32,
) {
    b.for_each_near(i, xi, |s, r, r2| {
        let pi = pi(r, r2, b.velocities[s]);
        *acceleration -= w.gradient_r2(r, r2) * (b.psi[s] * pi);
    });
}
