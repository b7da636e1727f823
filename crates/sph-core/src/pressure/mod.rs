//! Pressure solvers: equations of state (pressure from density, and the speed of sound each
//! implies) and the incompressible DFSPH.

mod dfsph;
mod muller2003;
mod tait;

pub use dfsph::Dfsph;
pub use muller2003::Muller2003;
pub use tait::Tait;

use crate::problems::Problems;
use serde::{Deserialize, Serialize};

/// How pressure is found; chosen per scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum PressureModel {
    /// The paper's ideal-gas state equation `p = k(ρ − ρ₀)`: soft and fast.
    Muller2003(Muller2003),
    /// Tait's weakly compressible equation `p = B((ρ/ρ₀)^γ − 1)`: nearly incompressible water.
    Tait(Tait),
    /// Divergence-free SPH: pressure solved so that density stays at `ρ₀` and velocity
    /// divergence-free, to user tolerances.
    Dfsph(Dfsph),
}

/// How the pressure force is discretised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureForce {
    /// `a_i = −Σ m (p_i/ρ_i² + p_j/ρ_j²) ∇W_poly6` (Monaghan, *Smoothed particle
    /// hydrodynamics*, ARA&A 1992): the gradient of the kernel the density is summed with, in
    /// the form that follows from the density sum by a variational principle. It recovers `∇p`
    /// in the bulk, conserves momentum and does no work that compression did not store, so a
    /// stiff state equation stays stable and a tank at rest has the hydrostatic pressure.
    #[default]
    Monaghan1992,
    /// `f_i = −Σ m (p_i + p_j)/(2ρ_j) ∇W_spiky` (Müller et al. 2003, eq. 10). In the bulk the
    /// `p_i` half of the sum vanishes, so it exerts only `∇p/2` (the same form with the poly6
    /// gradient left a settled tank at 1.56× the hydrostatic bottom pressure). The spiky
    /// gradient is not that of the density kernel, so pressure can create energy (two blocks
    /// colliding at 1 m/s with Tait, c = 15 m/s, gain 28 % kinetic energy). Faithful to the paper
    /// and fine with its soft stiffness k ≈ 3.
    Muller2003,
}

impl Default for PressureModel {
    fn default() -> Self {
        Self::Muller2003(Muller2003::default())
    }
}

impl PressureModel {
    /// Pressure in Pa at density `rho` for rest density `rho0` (kg/m³) by the state equation;
    /// `None` for DFSPH, which solves for pressure instead.
    #[inline]
    pub fn pressure(&self, rho: f32, rho0: f32) -> Option<f32> {
        match self {
            Self::Muller2003(m) => Some(m.pressure(rho, rho0)),
            Self::Tait(t) => Some(t.pressure(rho, rho0)),
            Self::Dfsph(_) => None,
        }
    }

    /// The energy compression to `rho` stores per kilogram by the state equation, J/kg: what a
    /// conservative pressure force trades with kinetic energy. `None` for DFSPH.
    pub fn internal_energy(&self, rho: f32, rho0: f32) -> Option<f64> {
        let (rho, rho0) = (f64::from(rho), f64::from(rho0));
        match self {
            Self::Muller2003(m) => Some(m.internal_energy(rho, rho0)),
            Self::Tait(t) => Some(t.internal_energy(rho, rho0)),
            Self::Dfsph(_) => None,
        }
    }

    /// The speed of sound in m/s, for the acoustic time-step limit; `None` for DFSPH, whose
    /// steps follow the velocity-only CFL limit.
    pub fn speed_of_sound(&self) -> Option<f32> {
        match self {
            Self::Muller2003(m) => Some(m.speed_of_sound()),
            Self::Tait(t) => Some(t.speed_of_sound),
            Self::Dfsph(_) => None,
        }
    }

    /// The DFSPH settings, if this is DFSPH.
    pub fn dfsph(&self) -> Option<&Dfsph> {
        match self {
            Self::Dfsph(d) => Some(d),
            _ => None,
        }
    }

    pub(crate) fn validate(&self, p: &mut Problems) {
        match self {
            Self::Muller2003(m) => p.positive("pressure.stiffness", m.stiffness),
            Self::Tait(t) => {
                p.positive("pressure.speed_of_sound", t.speed_of_sound);
                p.in_range("pressure.gamma", t.gamma, 1.0, 15.0);
            }
            Self::Dfsph(d) => {
                p.in_range("pressure.density_tolerance", d.density_tolerance, 1e-7, 0.1);
                p.in_range(
                    "pressure.divergence_tolerance",
                    d.divergence_tolerance,
                    1e-7,
                    0.1,
                );
                p.in_range("pressure.max_iterations", d.max_iterations as f32, 1.0, 1e4);
            }
        }
    }
}
