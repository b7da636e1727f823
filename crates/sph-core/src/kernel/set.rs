//! The kernels one scene uses, built once for its support radius.

use super::{Cohesion, DensityKernel, Poly6, SmoothingKernel, Spiky, ViscosityKernel};

/// The kernels of a scene, built once for the support radius: the paper's three and the one
/// the scene chose for density and pressure.
#[derive(Clone, Copy, Debug)]
pub struct Kernels {
    /// Density and pressure gradient (Monaghan's form and DFSPH).
    pub density: DensityKernel,
    /// Colour field.
    pub poly6: Poly6,
    /// Pressure gradient (Müller 2003).
    pub spiky: Spiky,
    /// Viscosity Laplacian.
    pub viscosity: ViscosityKernel,
    /// Akinci's cohesion spline.
    pub cohesion: Cohesion,
}

impl Kernels {
    /// The kernels for support radius `h` (m), density and pressure with `density`.
    pub fn new(h: f32, density: SmoothingKernel) -> Self {
        Self {
            density: DensityKernel::new(density, h),
            poly6: Poly6::new(h),
            spiky: Spiky::new(h),
            viscosity: ViscosityKernel::new(h),
            cohesion: Cohesion::new(h),
        }
    }
}
