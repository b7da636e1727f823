//! The pressure of Müller, Charypar & Gross (SCA 2003): the ideal-gas state equation (eq. 12)
//! and the spiky pressure force (eq. 10).

use crate::boundary::{BoundaryView, akinci2012};
use crate::forces::terms::{Constants, LaneSums, Neighbour, Neighbours, Own, PressureTerm, Sums};
use crate::kernel::PairKernel;
use serde::{Deserialize, Serialize};
use wide::f32x8;

/// `p = k(ρ − ρ₀)` (Müller et al. 2003, eq. 12, Desbrun's offset form), clamped at zero
/// unless `allow_negative` is set.
///
/// The speed of sound is `c = √k`; the fluid compresses by about `gH/k` under a column of height
/// `H`, so the paper's `k = 3` is very soft (interactive, not accurate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Muller2003 {
    /// Gas stiffness `k` in m²/s² (J/kg); the paper uses 3.
    pub stiffness: f32,
    /// Keep negative pressures (the paper's literal form). Off by default: the density deficit
    /// at a free surface then gives tension that, with a stiff `k`, makes the surface collapse
    /// and rebound explosively (the tensile instability).
    #[serde(default)]
    pub allow_negative: bool,
}

impl Default for Muller2003 {
    fn default() -> Self {
        Self {
            stiffness: 3.0,
            allow_negative: false,
        }
    }
}

impl Muller2003 {
    /// Pressure in Pa at density `rho` (kg/m³) for rest density `rho0`.
    #[inline]
    pub fn pressure(&self, rho: f32, rho0: f32) -> f32 {
        let p = self.stiffness * (rho - rho0);
        if self.allow_negative { p } else { p.max(0.0) }
    }

    /// The energy compression stores per kilogram, `∫_{ρ₀}^{ρ} p/ρ'² dρ' = k (ln(ρ/ρ₀) + ρ₀/ρ − 1)`
    /// in J/kg (none below `ρ₀` when the pressure is clamped there).
    pub fn internal_energy(&self, rho: f64, rho0: f64) -> f64 {
        if rho <= rho0 && !self.allow_negative {
            return 0.0;
        }
        f64::from(self.stiffness) * ((rho / rho0).ln() + rho0 / rho - 1.0)
    }

    /// `c = √k` in m/s.
    pub fn speed_of_sound(&self) -> f32 {
        self.stiffness.sqrt()
    }
}

/// The paper's pressure force (eq. 10), `f_i = −Σ_j m (p_i + p_j)/(2ρ_j) ∇W_spiky`, a force
/// density (N/m³). The arithmetic mean of the pressures makes the pair forces equal and
/// opposite (divided by `ρ_i` to accelerate), so total momentum is conserved.
pub(crate) struct Muller2003Force;

impl PressureTerm for Muller2003Force {
    #[inline(always)]
    fn pair<K: PairKernel>(c: &Constants<'_, K>, own: &Own, n: &Neighbour, sums: &mut Sums) {
        let grad_spiky = c.kernels.spiky.gradient_at(n.r, n.d);
        sums.force += grad_spiky * (-c.mass * (own.p + n.p) / (2.0 * n.rho));
    }

    #[inline(always)]
    fn pair_lanes<K: PairKernel>(
        c: &Constants<'_, K>,
        own: &Own,
        n: &Neighbours,
        sums: &mut LaneSums,
    ) {
        let grad_spiky = c.kernels.spiky.gradient_lanes(n.r, n.d);
        let p_i = f32x8::splat(own.p);
        sums.force +=
            grad_spiky * (f32x8::splat(-c.mass) * (p_i + n.p) / (f32x8::splat(2.0) * n.rho));
    }

    /// The walls push with the gradient the fluid pushes with: the spiky one (with the density
    /// kernel's, a tank at rest gained energy for ever: 0.66 J in 1 s of 8,000 particles).
    #[inline(always)]
    fn walls<K: PairKernel>(c: &Constants<'_, K>, own: &Own, b: &BoundaryView, sums: &mut Sums) {
        let spiky = &c.kernels.spiky;
        sums.acceleration +=
            akinci2012::pressure_push(b, own.i, own.x, own.p_over_rho2, |r, r2| {
                spiky.gradient_r2(r, r2)
            });
    }
}
