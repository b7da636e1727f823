//! Equations of state: pressure from density, and the speed of sound each implies.

mod muller2003;
mod tait;

pub use muller2003::Muller2003;
pub use tait::Tait;

use crate::scene::validate::Problems;
use serde::{Deserialize, Serialize};

/// How pressure follows from density; chosen per scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum PressureModel {
    /// The paper's ideal-gas state equation `p = k(ρ − ρ₀)`: soft and fast.
    Muller2003(Muller2003),
    /// Tait's weakly compressible equation `p = B((ρ/ρ₀)^γ − 1)`: nearly incompressible water.
    Tait(Tait),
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
    /// Pressure in Pa at density `rho` for rest density `rho0` (kg/m³).
    #[inline]
    pub fn pressure(&self, rho: f32, rho0: f32) -> f32 {
        match self {
            Self::Muller2003(m) => m.pressure(rho, rho0),
            Self::Tait(t) => t.pressure(rho, rho0),
        }
    }

    /// The speed of sound in m/s, for the acoustic time-step limit.
    pub fn speed_of_sound(&self) -> f32 {
        match self {
            Self::Muller2003(m) => m.speed_of_sound(),
            Self::Tait(t) => t.speed_of_sound,
        }
    }

    pub(crate) fn validate(&self, p: &mut Problems) {
        match self {
            Self::Muller2003(m) => p.positive("pressure.stiffness", m.stiffness),
            Self::Tait(t) => {
                p.positive("pressure.speed_of_sound", t.speed_of_sound);
                p.in_range("pressure.gamma", t.gamma, 1.0, 15.0);
            }
        }
    }
}
