//! Smoothing kernels: small structs that precompute their normalisation for one support radius.

mod choice;
mod cohesion;
mod cubic_spline;
mod poly6;
mod set;
mod spiky;
mod viscosity;
mod wendland;

pub use choice::{DensityKernel, PairKernel, SmoothingKernel, WithKernel};
pub use cohesion::Cohesion;
pub use cubic_spline::CubicSpline;
pub use poly6::Poly6;
pub use set::Kernels;
pub use spiky::Spiky;
pub use viscosity::ViscosityKernel;
pub use wendland::WendlandC2;

use crate::math::Vec3;

/// A radially symmetric smoothing kernel with compact support `h` (metres).
///
/// Values are in 1/m³, gradients in 1/m⁴ and Laplacians in 1/m⁵, so that `Σ m_j W` is a density.
pub trait Kernel {
    /// The support radius `h` in metres; the kernel vanishes for `r ≥ h`.
    fn support(&self) -> f32;
    /// `W(r)` for a distance `r ≥ 0`.
    fn value(&self, r: f32) -> f32;
    /// `∇W(r⃗)` with respect to the first point, for the offset `r⃗ = x_i − x_j`.
    fn gradient(&self, r: Vec3) -> Vec3;
    /// `∇²W(r)` for a distance `r ≥ 0`.
    fn laplacian(&self, r: f32) -> f32;
}

/// Distances below this fraction of `h` count as coincident: a gradient direction is undefined there.
pub(crate) const COINCIDENT: f32 = 1e-6;
