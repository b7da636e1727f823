//! The settings of Divergence-Free SPH (Bender & Koschier, *Divergence-free smoothed particle
//! hydrodynamics*, SCA 2015; *Divergence-free SPH for incompressible and viscous fluids*,
//! TVCG 2017). The solver itself is [`crate::simulation::dfsph`].

use serde::{Deserialize, Serialize};

/// An incompressible pressure solver: per step, a divergence-free solve on the velocities and a
/// constant-density solve on the predicted positions, each iterated until its mean error is
/// within tolerance. Time steps follow the velocity-only CFL limit (no speed of sound).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dfsph {
    /// Largest mean compression `ρ*/ρ₀ − 1` the density solve leaves, dimensionless:
    /// 1e-4 (0.01 %) by default, as SPlisHSPlasH.
    pub density_tolerance: f32,
    /// Largest mean divergence error `Δt (Dρ/Dt)/ρ₀` the divergence solve leaves,
    /// dimensionless: 1e-3 (0.1 %) by default, as SPlisHSPlasH.
    pub divergence_tolerance: f32,
    /// The most iterations of each solve per step; a solve that reaches it reports its error.
    #[serde(deserialize_with = "max_iterations")]
    pub max_iterations: u32,
    /// Whether to run the divergence-free solve (it keeps the density solve's work small).
    pub divergence: bool,
}

fn max_iterations<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    crate::problems::whole_number(d, "pressure.max_iterations")
}

impl Default for Dfsph {
    fn default() -> Self {
        Self {
            density_tolerance: 1e-4,
            divergence_tolerance: 1e-3,
            max_iterations: 100,
            divergence: true,
        }
    }
}
