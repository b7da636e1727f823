//! The spiky kernel of Müller et al. (SCA 2003), eq. (21), whose gradient gives the pressure force.

use super::{COINCIDENT, Kernel};
use crate::math::Vec3;
use crate::math::Vec3x8;
use std::f32::consts::PI;
use wide::f32x8;

/// `W_spiky(r) = 15/(πh⁶) (h − r)³` for `r < h` (Müller et al. 2003, eq. 21).
///
/// Its gradient does not vanish at the centre, so close particles repel instead of clumping; the
/// gradient magnitude is bounded by `3·15/(πh⁴)`, so pressure forces stay finite at any distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spiky {
    h: f32,
    h2: f32,
    coefficient: f32,
}

impl Spiky {
    /// The kernel for support radius `h` (metres, positive).
    pub fn new(h: f32) -> Self {
        Self {
            h,
            h2: h * h,
            coefficient: 15.0 / (PI * h.powi(6)),
        }
    }

    /// `∇W` from the offset `r` and its length `d`, for a pass that already has both.
    #[inline]
    pub fn gradient_at(&self, r: Vec3, d: f32) -> Vec3 {
        if d >= self.h || d <= COINCIDENT * self.h {
            return Vec3::ZERO;
        }
        let u = self.h - d;
        r * (-3.0 * self.coefficient * u * u / d)
    }

    /// [`Spiky::gradient_at`] of eight offsets at once, each lane rounded as the scalar one.
    #[inline(always)]
    pub fn gradient_lanes(&self, r: Vec3x8, d: f32x8) -> Vec3x8 {
        let u = f32x8::splat(self.h) - d;
        let g = f32x8::splat(-3.0 * self.coefficient) * u * u / d;
        let inside = d.simd_lt(f32x8::splat(self.h)) & d.simd_gt(f32x8::splat(COINCIDENT * self.h));
        r * inside.select(g, f32x8::ZERO)
    }

    /// `∇W = −3c (h − r)² r⃗/r`, from the offset and its squared length.
    ///
    /// Coincident points (`r < 10⁻⁶ h`) have no direction: the gradient is zero there.
    #[inline]
    pub fn gradient_r2(&self, r: Vec3, r2: f32) -> Vec3 {
        if r2 >= self.h2 {
            return Vec3::ZERO;
        }
        self.gradient_at(r, r2.sqrt())
    }
}

impl Kernel for Spiky {
    fn support(&self) -> f32 {
        self.h
    }
    fn value(&self, r: f32) -> f32 {
        if r >= self.h {
            return 0.0;
        }
        let u = self.h - r;
        self.coefficient * u * u * u
    }
    fn gradient(&self, r: Vec3) -> Vec3 {
        self.gradient_r2(r, r.length_squared())
    }
    /// `6c (h − r) − 6c (h − r)²/r`; it diverges at the centre, so the solver never uses it.
    fn laplacian(&self, r: f32) -> f32 {
        if r >= self.h {
            return 0.0;
        }
        let u = self.h - r;
        6.0 * self.coefficient * u - 6.0 * self.coefficient * u * u / r.max(COINCIDENT * self.h)
    }
}
