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

/// Which kernel's gradient drives the pressure force.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureGradient {
    /// The gradient of poly6, the kernel the density is summed with. Density and force then
    /// come from one kernel, so pressure does no work it did not store as compression: a stiff
    /// state equation stays stable. (Two 1 m/s blocks colliding, Tait with c = 15 m/s: the
    /// kinetic energy falls as it should; with `spiky` it rises by 28 %.)
    #[default]
    Poly6,
    /// The spiky gradient, as in Müller et al. (2003) eq. (21): it keeps repelling at very short
    /// range, but it is not the gradient of the density kernel, so pressure can create energy.
    /// Safe with the paper's soft gas stiffness (k ≈ 3), unstable with stiff state equations.
    Spiky,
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
