//! The viscosity force of Müller et al. (SCA 2003), eq. (14), and, where a scene asks for
//! no-slip walls, the same force from the walls' boundary samples (Akinci et al. 2012 treat a
//! sample as a neighbour of mass `Ψ` at rest density, moving with its collider).

use super::terms::{Constants, LaneSums, Neighbour, Neighbours, Own, Sums, ViscosityTerm};
use crate::boundary::BoundaryView;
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
    /// Whether the walls hold the fluid back with the same viscosity (no-slip walls): each
    /// boundary sample adds `μ Ψ_b (v_b − v_i)/ρ₀ ∇²W_visc`. Only with boundary particles
    /// (`boundary = "particles"`) and `μ > 0`; free-slip walls by default. The force the walls
    /// report (`collider_forces`) is their pressure's only, without this drag.
    #[serde(default)]
    pub no_slip: bool,
}

impl Viscosity {
    /// Viscosity `mu` (Pa·s) with free-slip walls.
    pub fn new(mu: f32) -> Self {
        Self { mu, no_slip: false }
    }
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

    #[inline(always)]
    fn walls<K: PairKernel>(c: &Constants<'_, K>, own: &Own, b: &BoundaryView, sums: &mut Sums) {
        if !c.no_slip {
            return;
        }
        let mu_over_rho0 = c.mu_mass / (c.mass * c.rest_density);
        b.for_each_near(own.i, own.x, |s, _, r2| {
            let lap_visc = c.kernels.viscosity.laplacian_at(r2.sqrt());
            sums.force += (b.velocities[s] - own.v) * (mu_over_rho0 * b.psi[s] * lap_visc);
        });
    }
}
