//! The poly6 kernel of Müller, Charypar & Gross (SCA 2003), eq. (20), used for density and colour.

use super::Kernel;
use crate::math::Vec3;
use crate::math::Vec3x8;
use std::f32::consts::PI;
use wide::f32x8;

/// `W_poly6(r) = 315/(64πh⁹) (h² − r²)³` for `r < h` (Müller et al. 2003, eq. 20).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poly6 {
    h: f32,
    h2: f32,
    coefficient: f32,
}

impl Poly6 {
    /// The kernel for support radius `h` (metres, positive).
    pub fn new(h: f32) -> Self {
        Self {
            h,
            h2: h * h,
            coefficient: 315.0 / (64.0 * PI * h.powi(9)),
        }
    }

    /// `W` from the squared distance, as the density sum uses it (no square root).
    #[inline]
    pub fn value_r2(&self, r2: f32) -> f32 {
        if r2 >= self.h2 {
            return 0.0;
        }
        let u = self.h2 - r2;
        self.coefficient * u * u * u
    }

    /// `∇W` from the offset and its squared length: `−6c (h² − r²)² r⃗`.
    #[inline]
    pub fn gradient_r2(&self, r: Vec3, r2: f32) -> Vec3 {
        if r2 >= self.h2 {
            return Vec3::ZERO;
        }
        let u = self.h2 - r2;
        r * (-6.0 * self.coefficient * u * u)
    }

    /// `∇²W` from the squared distance: `−6c (h² − r²)(3h² − 7r²)`.
    #[inline]
    pub fn laplacian_r2(&self, r2: f32) -> f32 {
        if r2 >= self.h2 {
            return 0.0;
        }
        -6.0 * self.coefficient * (self.h2 - r2) * (3.0 * self.h2 - 7.0 * r2)
    }

    /// [`Poly6::gradient_r2`] of eight offsets at once, each lane rounded as the scalar one.
    #[inline(always)]
    pub fn gradient_lanes(&self, r: Vec3x8, r2: f32x8) -> Vec3x8 {
        let u = f32x8::splat(self.h2) - r2;
        let g = f32x8::splat(-6.0 * self.coefficient) * u * u;
        r * r2.simd_lt(f32x8::splat(self.h2)).select(g, f32x8::ZERO)
    }

    /// [`Poly6::value_r2`] of eight squared distances at once, each lane rounded as the scalar
    /// one.
    #[inline(always)]
    pub fn value_lanes(&self, r2: f32x8) -> f32x8 {
        let (h2, c) = (f32x8::splat(self.h2), f32x8::splat(self.coefficient));
        let u = h2 - r2;
        r2.simd_lt(h2).select(c * u * u * u, f32x8::ZERO)
    }
}

impl Kernel for Poly6 {
    fn support(&self) -> f32 {
        self.h
    }
    fn value(&self, r: f32) -> f32 {
        self.value_r2(r * r)
    }
    fn gradient(&self, r: Vec3) -> Vec3 {
        self.gradient_r2(r, r.length_squared())
    }
    fn laplacian(&self, r: f32) -> f32 {
        self.laplacian_r2(r * r)
    }
}
