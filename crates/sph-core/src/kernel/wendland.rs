//! The Wendland C2 kernel in three dimensions (Wendland 1995; Dehnen & Aly 2012): support `h`.

use super::{COINCIDENT, Kernel};
use crate::math::Vec3;
use crate::math::Vec3x8;
use std::f32::consts::PI;
use wide::f32x8;

/// `W(q) = 21/(2πh³) (1 − q)⁴ (1 + 4q)` for `q = r/h ≤ 1`: positive definite, so it does not
/// pair particles up at large neighbour counts as the cubic spline can.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC2 {
    h: f32,
    /// `1/h`, and the gradient's `−20k/h²`: a pair's evaluation multiplies, never divides.
    inv_h: f32,
    coefficient: f32,
    gradient_coefficient: f32,
}

impl WendlandC2 {
    /// The kernel for support radius `h` (metres, positive).
    pub fn new(h: f32) -> Self {
        let coefficient = 21.0 / (2.0 * PI * h.powi(3));
        Self {
            h,
            inv_h: 1.0 / h,
            coefficient,
            gradient_coefficient: -20.0 * coefficient / (h * h),
        }
    }
}

impl Kernel for WendlandC2 {
    fn support(&self) -> f32 {
        self.h
    }

    fn value(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q >= 1.0 {
            return 0.0;
        }
        let u = 1.0 - q;
        self.coefficient * u * u * u * u * (1.0 + 4.0 * q)
    }

    /// `−20k (1 − q)³ r⃗ / h²`: smooth through the origin.
    fn gradient(&self, r: Vec3) -> Vec3 {
        self.gradient_at(r, r.length())
    }

    /// `W'' + 2W'/r = −60k (1 − q)² (1 − 2q) / h²`.
    fn laplacian(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q >= 1.0 {
            return 0.0;
        }
        let u = 1.0 - q;
        -60.0 * self.coefficient * u * u * (1.0 - 2.0 * q) / (self.h * self.h)
    }
}

impl WendlandC2 {
    /// [`WendlandC2::gradient_at`] of eight offsets at once, each lane rounded as the scalar
    /// one.
    #[inline(always)]
    pub fn gradient_lanes(&self, r: Vec3x8, d: f32x8) -> Vec3x8 {
        let q = d * f32x8::splat(self.inv_h);
        let u = f32x8::ONE - q;
        let g = f32x8::splat(self.gradient_coefficient) * u * u * u;
        let inside = q.simd_lt(f32x8::ONE) & q.simd_gt(f32x8::splat(COINCIDENT));
        r * inside.select(g, f32x8::ZERO)
    }

    /// [`Kernel::value`] of eight squared distances at once, each lane rounded as the scalar
    /// one.
    #[inline(always)]
    pub fn value_lanes(&self, r2: f32x8) -> f32x8 {
        let c = f32x8::splat(self.coefficient);
        let q = r2.sqrt() * f32x8::splat(self.inv_h);
        let u = f32x8::ONE - q;
        let w = c * u * u * u * u * (f32x8::ONE + f32x8::splat(4.0) * q);
        q.simd_lt(f32x8::ONE).select(w, f32x8::ZERO)
    }

    /// [`Kernel::gradient`] for an offset `r` whose length `d = |r|` (m) is known already.
    #[inline]
    pub fn gradient_at(&self, r: Vec3, d: f32) -> Vec3 {
        let q = d * self.inv_h;
        if q >= 1.0 || q <= COINCIDENT {
            return Vec3::ZERO;
        }
        let u = 1.0 - q;
        r * (self.gradient_coefficient * u * u * u)
    }
}
