//! The kernel a scene sums density with and takes the pressure gradient of, chosen per scene.

use super::{CubicSpline, Kernel, Poly6, WendlandC2};
use crate::math::{Vec3, Vec3x8};
use serde::{Deserialize, Serialize};
use wide::f32x8;

/// Which kernel carries density and pressure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothingKernel {
    /// The paper's poly6 (Müller et al. 2003, eq. 20); its gradient vanishes at the origin and
    /// peaks at `r = h/√5`.
    Poly6,
    /// Monaghan's cubic spline (1992), as SPlisHSPlasH uses it; the default of DFSPH.
    CubicSpline,
    /// Wendland C2 (1995): smoother, and immune to the pairing instability.
    #[default]
    WendlandC2,
}

/// A [`SmoothingKernel`] built for one support radius, evaluated without dynamic dispatch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DensityKernel {
    /// See [`Poly6`].
    Poly6(Poly6),
    /// See [`CubicSpline`].
    CubicSpline(CubicSpline),
    /// See [`WendlandC2`].
    WendlandC2(WendlandC2),
}

/// A density kernel evaluated from squared distances (value 1/m³, gradient 1/m⁴), so that a
/// pass can be compiled for one kernel rather than choosing it at every pair.
pub trait PairKernel: Copy + Send + Sync {
    /// `W` at squared distance `r2` (m²).
    fn value_r2(&self, r2: f32) -> f32;
    /// `∇W` for the offset `r` with squared length `r2`.
    fn gradient_r2(&self, r: Vec3, r2: f32) -> Vec3;
    /// `∇W` for the offset `r` with squared length `r2` and length `d = √r2`, both known.
    #[inline]
    fn gradient_d(&self, r: Vec3, r2: f32, _d: f32) -> Vec3 {
        self.gradient_r2(r, r2)
    }
    /// [`PairKernel::value_r2`] of eight squared distances at once, each lane rounded as the
    /// scalar value is.
    fn value_lanes(&self, r2: f32x8) -> f32x8;
    /// [`PairKernel::gradient_d`] of eight offsets at once (squared lengths `r2`, lengths `d`),
    /// each lane rounded as the scalar gradient is.
    fn gradient_lanes(&self, r: Vec3x8, r2: f32x8, d: f32x8) -> Vec3x8;
}

/// A computation that runs with the concrete kernel of a [`DensityKernel`]
/// ([`DensityKernel::dispatch`]).
pub trait WithKernel {
    /// What it gives.
    type Output;
    /// Runs it with kernel `w`.
    fn run<K: PairKernel>(self, w: K) -> Self::Output;
}

impl PairKernel for Poly6 {
    #[inline]
    fn value_r2(&self, r2: f32) -> f32 {
        Poly6::value_r2(self, r2)
    }
    #[inline]
    fn gradient_r2(&self, r: Vec3, r2: f32) -> Vec3 {
        Poly6::gradient_r2(self, r, r2)
    }
    #[inline]
    fn value_lanes(&self, r2: f32x8) -> f32x8 {
        Poly6::value_lanes(self, r2)
    }
    #[inline]
    fn gradient_lanes(&self, r: Vec3x8, r2: f32x8, _: f32x8) -> Vec3x8 {
        Poly6::gradient_lanes(self, r, r2)
    }
}

/// The kernels written in the distance `r`: a square root per pair, and the gradient from the
/// distance where the pass has it.
macro_rules! radial_pair_kernel {
    ($($kernel:ty),*) => {$(
        impl PairKernel for $kernel {
            #[inline]
            fn value_r2(&self, r2: f32) -> f32 {
                self.value(r2.sqrt())
            }
            #[inline]
            fn gradient_r2(&self, r: Vec3, _: f32) -> Vec3 {
                self.gradient(r)
            }
            #[inline]
            fn gradient_d(&self, r: Vec3, _: f32, d: f32) -> Vec3 {
                self.gradient_at(r, d)
            }
            #[inline]
            fn value_lanes(&self, r2: f32x8) -> f32x8 {
                <$kernel>::value_lanes(self, r2)
            }
            #[inline]
            fn gradient_lanes(&self, r: Vec3x8, _: f32x8, d: f32x8) -> Vec3x8 {
                <$kernel>::gradient_lanes(self, r, d)
            }
        }
    )*};
}

radial_pair_kernel!(CubicSpline, WendlandC2);

impl PairKernel for DensityKernel {
    #[inline]
    fn value_r2(&self, r2: f32) -> f32 {
        DensityKernel::value_r2(self, r2)
    }
    #[inline]
    fn gradient_r2(&self, r: Vec3, r2: f32) -> Vec3 {
        DensityKernel::gradient_r2(self, r, r2)
    }
    #[inline]
    fn value_lanes(&self, r2: f32x8) -> f32x8 {
        match self {
            Self::Poly6(k) => k.value_lanes(r2),
            Self::CubicSpline(k) => k.value_lanes(r2),
            Self::WendlandC2(k) => k.value_lanes(r2),
        }
    }
    #[inline]
    fn gradient_lanes(&self, r: Vec3x8, r2: f32x8, d: f32x8) -> Vec3x8 {
        match self {
            Self::Poly6(k) => PairKernel::gradient_lanes(k, r, r2, d),
            Self::CubicSpline(k) => PairKernel::gradient_lanes(k, r, r2, d),
            Self::WendlandC2(k) => PairKernel::gradient_lanes(k, r, r2, d),
        }
    }
}

impl DensityKernel {
    /// Runs `f` with the concrete kernel: one choice per pass instead of one per pair.
    pub fn dispatch<F: WithKernel>(&self, f: F) -> F::Output {
        match *self {
            Self::Poly6(k) => f.run(k),
            Self::CubicSpline(k) => f.run(k),
            Self::WendlandC2(k) => f.run(k),
        }
    }

    /// `choice` for support radius `h` (m).
    pub fn new(choice: SmoothingKernel, h: f32) -> Self {
        match choice {
            SmoothingKernel::Poly6 => Self::Poly6(Poly6::new(h)),
            SmoothingKernel::CubicSpline => Self::CubicSpline(CubicSpline::new(h)),
            SmoothingKernel::WendlandC2 => Self::WendlandC2(WendlandC2::new(h)),
        }
    }

    /// The support radius `h`, m.
    pub fn support(&self) -> f32 {
        match self {
            Self::Poly6(k) => k.support(),
            Self::CubicSpline(k) => k.support(),
            Self::WendlandC2(k) => k.support(),
        }
    }

    /// `W` (1/m³) at squared distance `r2` (m²).
    #[inline]
    pub fn value_r2(&self, r2: f32) -> f32 {
        match self {
            Self::Poly6(k) => k.value_r2(r2),
            Self::CubicSpline(k) => k.value(r2.sqrt()),
            Self::WendlandC2(k) => k.value(r2.sqrt()),
        }
    }

    /// `∇W` (1/m⁴) for the offset `r` with squared length `r2`.
    #[inline]
    pub fn gradient_r2(&self, r: Vec3, r2: f32) -> Vec3 {
        match self {
            Self::Poly6(k) => k.gradient_r2(r, r2),
            Self::CubicSpline(k) => k.gradient(r),
            Self::WendlandC2(k) => k.gradient(r),
        }
    }
}
