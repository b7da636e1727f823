//! The cubic spline kernel of Monaghan (1992), in the form SPlisHSPlasH uses: support `h`.

use super::{COINCIDENT, Kernel};
use crate::math::Vec3;
use crate::math::Vec3x8;
use std::f32::consts::PI;
use wide::f32x8;

/// `W(q) = 8/(πh³) · {6(q³ − q²) + 1 for q ≤ ½; 2(1 − q)³ for ½ < q ≤ 1}` with `q = r/h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline {
    h: f32,
    /// `1/h`, and the derivative's `k/h`: a pair's evaluation divides only by its distance.
    inv_h: f32,
    coefficient: f32,
    derivative_coefficient: f32,
}

impl CubicSpline {
    /// The kernel for support radius `h` (metres, positive).
    pub fn new(h: f32) -> Self {
        let coefficient = 8.0 / (PI * h.powi(3));
        Self {
            h,
            inv_h: 1.0 / h,
            coefficient,
            derivative_coefficient: coefficient / h,
        }
    }

    /// `dW/dr` at `q = r/h`.
    fn derivative(&self, q: f32) -> f32 {
        let k = self.derivative_coefficient;
        if q <= 0.5 {
            k * (18.0 * q * q - 12.0 * q)
        } else if q < 1.0 {
            -6.0 * k * (1.0 - q) * (1.0 - q)
        } else {
            0.0
        }
    }
}

impl Kernel for CubicSpline {
    fn support(&self) -> f32 {
        self.h
    }

    fn value(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q <= 0.5 {
            self.coefficient * (6.0 * (q * q * q - q * q) + 1.0)
        } else if q < 1.0 {
            let u = 1.0 - q;
            self.coefficient * 2.0 * u * u * u
        } else {
            0.0
        }
    }

    fn gradient(&self, r: Vec3) -> Vec3 {
        self.gradient_at(r, r.length())
    }

    /// `W'' + 2W'/r`: `k(72q − 36)/h²` inside `q ≤ ½`, `12k(1 − q)(2q − 1)/(q h²)` beyond.
    fn laplacian(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        let k = self.coefficient / (self.h * self.h);
        if q <= 0.5 {
            k * (72.0 * q - 36.0)
        } else if q < 1.0 {
            12.0 * k * (1.0 - q) * (2.0 * q - 1.0) / q
        } else {
            0.0
        }
    }
}

impl CubicSpline {
    /// [`CubicSpline::gradient_at`] of eight offsets at once, each lane rounded as the scalar
    /// one.
    #[inline(always)]
    pub fn gradient_lanes(&self, r: Vec3x8, d: f32x8) -> Vec3x8 {
        let q = d * f32x8::splat(self.inv_h);
        let k = f32x8::splat(self.derivative_coefficient);
        let one = f32x8::ONE;
        let inner = k * (f32x8::splat(18.0) * q * q - f32x8::splat(12.0) * q);
        let outer = f32x8::splat(-6.0) * k * (one - q) * (one - q);
        let beyond = q.simd_lt(one).select(outer, f32x8::ZERO);
        let derivative = q.simd_le(f32x8::splat(0.5)).select(inner, beyond);
        let apart = d.simd_gt(f32x8::splat(COINCIDENT * self.h));
        r * apart.select(derivative / d, f32x8::ZERO)
    }

    /// [`Kernel::value`] of eight squared distances at once, each lane rounded as the scalar
    /// one.
    #[inline(always)]
    pub fn value_lanes(&self, r2: f32x8) -> f32x8 {
        let c = f32x8::splat(self.coefficient);
        let q = r2.sqrt() * f32x8::splat(self.inv_h);
        let one = f32x8::ONE;
        let inner = c * (f32x8::splat(6.0) * (q * q * q - q * q) + one);
        let u = one - q;
        let outer = c * f32x8::splat(2.0) * u * u * u;
        let beyond = q.simd_lt(one).select(outer, f32x8::ZERO);
        q.simd_le(f32x8::splat(0.5)).select(inner, beyond)
    }

    /// [`Kernel::gradient`] for an offset `r` whose length `d = |r|` (m) is known already.
    #[inline]
    pub fn gradient_at(&self, r: Vec3, d: f32) -> Vec3 {
        if d <= COINCIDENT * self.h {
            return Vec3::ZERO;
        }
        r * (self.derivative(d * self.inv_h) / d)
    }
}
