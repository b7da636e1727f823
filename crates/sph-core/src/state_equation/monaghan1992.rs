//! Monaghan's symmetric pressure force (*Smoothed particle hydrodynamics*, ARA&A 1992):
//! `a_i = −Σ_j m (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij`, with the walls' push of Akinci et al. 2012.

use crate::boundary::{BoundaryView, akinci2012};
use crate::forces::terms::{Constants, LaneSums, Neighbour, Neighbours, Own, PressureTerm, Sums};
use crate::kernel::PairKernel;
use wide::f32x8;

/// The pressure term with the density kernel's gradient: an acceleration.
pub(crate) struct Monaghan1992Force;

impl PressureTerm for Monaghan1992Force {
    #[inline(always)]
    fn pair<K: PairKernel>(c: &Constants<'_, K>, own: &Own, n: &Neighbour, sums: &mut Sums) {
        let grad = c.density.gradient_d(n.r, n.r2, n.d);
        sums.acceleration += grad * (-c.mass * (own.p_over_rho2 + n.p_over_rho2));
    }

    #[inline(always)]
    fn pair_lanes<K: PairKernel>(
        c: &Constants<'_, K>,
        own: &Own,
        n: &Neighbours,
        sums: &mut LaneSums,
    ) {
        let grad = c.density.gradient_lanes(n.r, n.r2, n.d);
        let own_term = f32x8::splat(own.p_over_rho2);
        sums.acceleration += grad * (f32x8::splat(-c.mass) * (own_term + n.p_over_rho2));
    }

    #[inline(always)]
    fn walls<K: PairKernel>(c: &Constants<'_, K>, own: &Own, b: &BoundaryView, sums: &mut Sums) {
        let w = &c.density;
        sums.acceleration +=
            akinci2012::pressure_push(b, own.i, own.x, own.p_over_rho2, |r, r2| {
                w.gradient_r2(r, r2)
            });
    }
}
