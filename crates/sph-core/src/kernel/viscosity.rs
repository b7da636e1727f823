//! The viscosity kernel of Müller et al. (SCA 2003), eq. (22), whose Laplacian is positive everywhere.

use super::{COINCIDENT, Kernel};
use crate::math::Vec3;
use std::f32::consts::PI;
use wide::f32x8;

/// `W_visc(r) = 15/(2πh³) (−r³/2h³ + r²/h² + h/2r − 1)` for `r < h` (Müller et al. 2003, eq. 22),
/// with `∇²W_visc(r) = 45/(πh⁶) (h − r)`.
///
/// The positive Laplacian makes viscosity only ever damp relative velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscosityKernel {
    h: f32,
    value_coefficient: f32,
    laplacian_coefficient: f32,
}

impl ViscosityKernel {
    /// The kernel for support radius `h` (metres, positive).
    pub fn new(h: f32) -> Self {
        Self {
            h,
            value_coefficient: 15.0 / (2.0 * PI * h.powi(3)),
            laplacian_coefficient: 45.0 / (PI * h.powi(6)),
        }
    }

    /// `∇²W = 45/(πh⁶) (h − r)` from the distance.
    #[inline]
    pub fn laplacian_at(&self, r: f32) -> f32 {
        if r >= self.h {
            return 0.0;
        }
        self.laplacian_coefficient * (self.h - r)
    }

    /// [`ViscosityKernel::laplacian_at`] of eight distances at once, each lane rounded as the
    /// scalar one.
    #[inline(always)]
    pub fn laplacian_lanes(&self, d: f32x8) -> f32x8 {
        let h = f32x8::splat(self.h);
        let lap = f32x8::splat(self.laplacian_coefficient) * (h - d);
        d.simd_lt(h).select(lap, f32x8::ZERO)
    }
}

impl Kernel for ViscosityKernel {
    fn support(&self) -> f32 {
        self.h
    }
    /// Infinite at `r = 0` in theory; evaluated at `10⁻⁶ h` there so that it stays finite.
    fn value(&self, r: f32) -> f32 {
        if r >= self.h {
            return 0.0;
        }
        let h = self.h;
        let r = r.max(COINCIDENT * h);
        let q = r / h;
        self.value_coefficient * (-0.5 * q * q * q + q * q + 0.5 / q - 1.0)
    }
    fn gradient(&self, r: Vec3) -> Vec3 {
        let d = r.length();
        if d >= self.h || d <= COINCIDENT * self.h {
            return Vec3::ZERO;
        }
        let h = self.h;
        let derivative = self.value_coefficient
            * (-1.5 * d * d / h.powi(3) + 2.0 * d / (h * h) - 0.5 * h / (d * d));
        r * (derivative / d)
    }
    fn laplacian(&self, r: f32) -> f32 {
        self.laplacian_at(r)
    }
}
