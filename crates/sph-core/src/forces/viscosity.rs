//! The viscosity force of Müller et al. (SCA 2003), eq. (14).

use crate::math::Vec3;
use crate::problems::Problems;
use serde::{Deserialize, Serialize};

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

/// The contribution of particle `j` to the viscous force density on `i` (N/m³), given
/// `mu_mass = μ·m` and `∇²W_visc(|x_i − x_j|)`.
#[inline]
pub(crate) fn viscosity_force(
    mu_mass: f32,
    v_i: Vec3,
    v_j: Vec3,
    rho_j: f32,
    lap_visc: f32,
) -> Vec3 {
    (v_j - v_i) * (mu_mass * lap_visc / rho_j)
}
