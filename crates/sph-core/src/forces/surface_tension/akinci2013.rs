//! The surface tension of Akinci, Akinci & Teschner (*Versatile surface tension and adhesion for
//! SPH fluids*, SIGGRAPH Asia 2013): pairwise cohesion with their spline
//! ([`crate::kernel::Cohesion`], eq. 2) plus a curvature term from the surface normals, both
//! scaled by `2ρ₀/(ρ_i + ρ_j)` (eq. 1 and 4–6).

use crate::forces::terms::{Constants, Neighbour, Own, Sums, SurfaceTerm};
use crate::kernel::PairKernel;
use crate::kernel::{Kernel, Kernels};
use crate::math::Vec3;
use crate::neighbour::NeighbourLists;
use rayon::prelude::*;

/// Akinci's surface normals `n_i = h Σ_j m/ρ_j ∇W_poly6(x_i − x_j)` (eq. 3), dimensionless:
/// about unit length at a free surface, zero in the bulk.
pub(crate) fn normals(
    lists: &NeighbourLists,
    x: &[Vec3],
    rho: &[f32],
    k: &Kernels,
    mass: f32,
    out: &mut [Vec3],
) {
    let h = k.poly6.support();
    out.par_iter_mut().enumerate().for_each(|(i, n)| {
        let xi = x[i];
        let sum: Vec3 = lists
            .of(i)
            .iter()
            .map(|&j| {
                let r = xi - x[j as usize];
                k.poly6.gradient_r2(r, r.length_squared()) * (mass / rho[j as usize])
            })
            .sum();
        *n = sum * h;
    });
}

/// Cohesion and curvature as one acceleration: Akinci's forces are in newtons, so divided by the
/// mass they are `−γ m_j C(r) r̂ − γ (n_i − n_j)`, times the correction.
pub(crate) struct Akinci2013;

impl SurfaceTerm for Akinci2013 {
    const LANES: bool = false;
    type Sum = Vec3;

    #[inline(always)]
    fn start<K: PairKernel>(_: &Constants<'_, K>, _: &Own) -> Vec3 {
        Vec3::ZERO
    }

    #[inline(always)]
    fn pair<K: PairKernel>(
        c: &Constants<'_, K>,
        own: &Own,
        n: &Neighbour,
        acceleration: &mut Vec3,
    ) {
        let correction = 2.0 * c.rest_density / (own.rho + n.rho);
        let cohesion = if n.d > 0.0 {
            n.r * (-c.gamma_m * c.kernels.cohesion.value(n.d) / n.d)
        } else {
            Vec3::ZERO
        };
        let curvature = (c.normals[own.i] - c.normals[n.j]) * -c.gamma;
        *acceleration += (cohesion + curvature) * correction;
    }

    #[inline(always)]
    fn finish<K: PairKernel>(_: &Constants<'_, K>, acceleration: Vec3, _: &mut Sums) -> Vec3 {
        acceleration
    }
}
