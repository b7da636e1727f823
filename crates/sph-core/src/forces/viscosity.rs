//! The viscosity force of Müller et al. (SCA 2003), eq. (14).

use super::terms::{Constants, LaneSums, Neighbour, Neighbours, Own, Sums, ViscosityTerm};
use crate::kernel::PairKernel;
use crate::math::Vec3x8;
use crate::problems::Problems;
use serde::{Deserialize, Serialize};
use wide::f32x8;

/// Viscosity `f = μ Σ m_j (v_j − v_i)/ρ_j ∇²W_visc` (Müller et al. 2003, eq. 14).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Viscosity {
    /// Dynamic viscosity `μ` in Pa·s. Water is 0.001; the paper's demo uses 3.5.
    pub mu: f32,
}

impl Viscosity {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.non_negative("viscosity.mu", self.mu);
    }
}

/// The viscosity term of the acceleration pass: particle `j`'s share of the viscous force
/// density on `i` (N/m³), `μ m (v_j − v_i)/ρ_j ∇²W_visc(|x_i − x_j|)`.
pub(crate) struct Muller2003Viscosity;

impl ViscosityTerm for Muller2003Viscosity {
    #[inline(always)]
    fn pair<K: PairKernel>(c: &Constants<'_, K>, own: &Own, n: &Neighbour, sums: &mut Sums) {
        let lap_visc = c.kernels.viscosity.laplacian_at(n.d);
        sums.force += (n.v - own.v) * (c.mu_mass * lap_visc / n.rho);
    }

    #[inline(always)]
    fn pair_lanes<K: PairKernel>(
        c: &Constants<'_, K>,
        own: &Own,
        n: &Neighbours,
        sums: &mut LaneSums,
    ) {
        let lap_visc = c.kernels.viscosity.laplacian_lanes(n.d);
        let v_i = Vec3x8::splat(own.v);
        sums.force += (n.v - v_i) * (f32x8::splat(c.mu_mass) * lap_visc / n.rho);
    }
}
