//! Monaghan's artificial viscosity (*Smoothed particle hydrodynamics*, ARA&A 1992, eq. 4.1):
//! a pair viscosity that acts only while two particles approach. It turns the kinetic energy of
//! impacts into heat, as water does, where a weakly compressible fluid otherwise bounces: a
//! jet that reaches a pool in separate layers (it thins as it falls) splashes each particle off
//! the surface nearly elastically, and the physical viscosity of water is far too weak at these
//! resolutions to stop it.

use super::terms::{Neighbour, Own, Sums};
use crate::kernel::PairKernel;
use crate::math::Vec3;
use crate::problems::Problems;
use serde::{Deserialize, Serialize};

/// `a_i = −Σ_j m Π_ij ∇W_ij` with `Π_ij = −α c h (v_ij·x_ij) / (ρ̄_ij (|x_ij|² + 0.01 h²))` for
/// approaching pairs (`v_ij·x_ij < 0`) and 0 otherwise; `c` is the state equation's speed of
/// sound, `h` the support radius and `ρ̄_ij` the mean density. Symmetric in the pair, so it
/// conserves momentum, and it only removes energy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialViscosity {
    /// Monaghan's `α`, dimensionless, in [0, 1]: 0.01–0.1 is usual (with `h` the support radius,
    /// half of what it is with the smoothing length).
    pub alpha: f32,
}

impl ArtificialViscosity {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.in_range("artificial_viscosity.alpha", self.alpha, 0.0, 1.0);
    }
}

/// `Π_ij` (m⁵/(kg s²)) for the pair's offset `r`, relative velocity `v = v_i − v_j`, mean
/// density `rho` and `alpha_c_h = α c h` (m²/s); 0 while the pair separates.
#[inline]
pub(crate) fn monaghan_pi(alpha_c_h: f32, r: Vec3, r2: f32, v: Vec3, rho: f32, h2: f32) -> f32 {
    let approach = v.dot(r);
    if approach >= 0.0 {
        return 0.0;
    }
    -alpha_c_h * approach / (rho * (r2 + 0.01 * h2))
}

/// Particle `j`'s share of `i`'s artificial viscosity, `−m Π_ij ∇W_ij` (m/s²), with the mean
/// density of the pair; `alpha_c_h = α c h` (m²/s), `h2` the squared support radius.
#[inline(always)]
pub(crate) fn pair(
    alpha_c_h: f32,
    h2: f32,
    w: &impl PairKernel,
    mass: f32,
    own: &Own,
    n: &Neighbour,
    sums: &mut Sums,
) {
    let pi = monaghan_pi(
        alpha_c_h,
        n.r,
        n.r2,
        own.v - n.v,
        0.5 * (own.rho + n.rho),
        h2,
    );
    sums.acceleration -= w.gradient_d(n.r, n.r2, n.d) * (mass * pi);
}
