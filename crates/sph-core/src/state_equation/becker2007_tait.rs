//! Tait's weakly compressible state equation, after Becker & Teschner (SCA 2007), eq. (6).

use serde::{Deserialize, Serialize};

/// `p = B((ρ/ρ₀)^γ − 1)` with `B = ρ₀c²/γ` (Becker & Teschner, *Weakly compressible SPH for free
/// surface flows*, SCA 2007), clamped at zero unless `allow_negative` is set.
///
/// Choose the speed of sound `c` about ten times the fastest flow speed: density then varies by
/// about 1 %.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tait {
    /// Speed of sound `c` in m/s.
    pub speed_of_sound: f32,
    /// Exponent `γ`, dimensionless; 7 for water.
    #[serde(default = "default_gamma")]
    pub gamma: f32,
    /// Keep negative pressures. Off by default, as in most weakly compressible codes: the
    /// density deficit at a free surface would otherwise pull it apart (tensile instability).
    #[serde(default)]
    pub allow_negative: bool,
}

fn default_gamma() -> f32 {
    7.0
}

impl Default for Tait {
    fn default() -> Self {
        Self {
            speed_of_sound: 20.0,
            gamma: default_gamma(),
            allow_negative: false,
        }
    }
}

impl Tait {
    /// Pressure in Pa at density `rho` (kg/m³) for rest density `rho0`.
    #[inline]
    pub fn pressure(&self, rho: f32, rho0: f32) -> f32 {
        let b = rho0 * self.speed_of_sound * self.speed_of_sound / self.gamma;
        let p = b * ((rho / rho0).powf(self.gamma) - 1.0);
        if self.allow_negative { p } else { p.max(0.0) }
    }

    /// The energy compression stores per kilogram, `∫_{ρ₀}^{ρ} p/ρ'² dρ'` in J/kg (none below
    /// `ρ₀` when the pressure is clamped there).
    pub fn internal_energy(&self, rho: f64, rho0: f64) -> f64 {
        if rho <= rho0 && !self.allow_negative {
            return 0.0;
        }
        let (c, g) = (f64::from(self.speed_of_sound), f64::from(self.gamma));
        let b = rho0 * c * c / g;
        let power = ((rho / rho0).powf(g - 1.0) - 1.0) / ((g - 1.0) * rho0);
        b * (power + 1.0 / rho - 1.0 / rho0)
    }
}
