//! The fluid's material and resolution, and the particle mass and support radius they imply.

use crate::kernel::{DensityKernel, SmoothingKernel};
use crate::problems::{ABSURD, Problems, show};
use serde::{Deserialize, Serialize};

/// The spacing (m) of a fluid that gives neither `spacing` nor `particles`.
pub const DEFAULT_SPACING: f32 = 0.02;

/// The fluid, described by what a user knows: rest density and particle spacing (or a particle
/// count for the blocks). Mass and support radius follow unless given explicitly.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fluid {
    /// Rest density `ρ₀` in kg/m³.
    pub rest_density: f32,
    /// Lattice spacing `d` of the particles in metres. Give this or `particles`; with neither,
    /// [`DEFAULT_SPACING`].
    pub spacing: Option<f32>,
    /// Total particle count wanted in the scene's blocks; the spacing follows from their volume.
    pub particles: Option<usize>,
    /// Support radius as a multiple of the spacing, `h/d`; 2 gives about 32 neighbours.
    pub support_ratio: f32,
    /// Support radius `h` in metres, overriding `support_ratio`.
    pub support_radius: Option<f32>,
    /// Particle mass in kg. By default it is chosen so that the interior of a lattice at the
    /// spacing has exactly the rest density under the density kernel's sum; a set mass must be
    /// within [`MASS_TOLERANCE`] of that one.
    pub mass: Option<f32>,
    /// The kernel density and pressure are computed with; by default Wendland C2 for every
    /// solver. Viscosity and surface tension keep the paper's kernels.
    pub kernel: Option<SmoothingKernel>,
}

impl Default for Fluid {
    fn default() -> Self {
        Self {
            rest_density: 1000.0,
            spacing: None,
            particles: None,
            support_ratio: 2.0,
            support_radius: None,
            mass: None,
            kernel: None,
        }
    }
}

/// The particle parameters a [`Fluid`] resolves to (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// Rest density `ρ₀`, kg/m³.
    pub rest_density: f32,
    /// Lattice spacing `d`, m.
    pub spacing: f32,
    /// Support radius `h`, m.
    pub support_radius: f32,
    /// Particle mass `m`, kg.
    pub mass: f32,
    /// Collision radius of a particle, `d/2`, m.
    pub radius: f32,
    /// The kernel of density and pressure.
    pub kernel: SmoothingKernel,
    /// `1/C` for the kernel's gradient on the rest lattice ([`lattice_gradient_factor`]):
    /// DFSPH scales its pressure acceleration by it, so that the SPH gradient of a linear
    /// pressure is exact on the lattice, as the calibrated mass makes its density exact.
    pub gradient_correction: f32,
}

impl Fluid {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.positive("fluid.rest_density", self.rest_density);
        match (self.spacing, self.particles) {
            (Some(d), None) => p.positive("fluid.spacing", d),
            (None, Some(0)) => p.push("fluid.particles", "must be at least 1"),
            (None, Some(_)) => {}
            (Some(_), Some(_)) => p.push("fluid", "give either `spacing` or `particles`, not both"),
            (None, None) => {}
        }
        p.in_range("fluid.support_ratio", self.support_ratio, 1.0 + 1e-3, 10.0);
        if let Some(h) = self.support_radius {
            p.positive("fluid.support_radius", h);
            if let Some(d) = self
                .spacing
                .filter(|d| d.is_finite() && h.is_finite() && h <= *d)
            {
                p.push(
                    "fluid.support_radius",
                    format!(
                        "must be larger than the spacing {} m, got {} m",
                        show(d),
                        show(h)
                    ),
                );
            }
        }
        if let Some(m) = self.mass {
            p.in_range("fluid.mass", m, f32::MIN_POSITIVE, ABSURD);
        }
    }

    /// Resolves spacing, support, mass and radius, given the total volume of the blocks (m³)
    /// for a `particles` count and the kernel the solver defaults to. Call after validation.
    pub fn resolve(&self, block_volume: f32, default_kernel: SmoothingKernel) -> Resolution {
        let kernel = self.kernel.unwrap_or(default_kernel);
        let (spacing, h) = self.spacing_and_support(block_volume);
        let mass = self.mass.unwrap_or_else(|| {
            lattice_mass(self.rest_density, spacing, &DensityKernel::new(kernel, h))
        });
        Resolution {
            rest_density: self.rest_density,
            spacing,
            support_radius: h,
            mass,
            radius: 0.5 * spacing,
            kernel,
            gradient_correction: 1.0
                / lattice_gradient_factor(spacing, &DensityKernel::new(kernel, h)),
        }
    }
}

impl Fluid {
    /// The spacing `d` and support radius `h` (m) alone, cheap to find: [`Fluid::resolve`] sums
    /// the kernel over the `(h/d)³` lattice sites of the support, which only a sane `h/d` bounds.
    pub fn spacing_and_support(&self, block_volume: f32) -> (f32, f32) {
        let spacing = match (self.spacing, self.particles) {
            (Some(d), _) => d,
            (None, Some(n)) => (block_volume / n.max(1) as f32).cbrt(),
            (None, None) => DEFAULT_SPACING,
        };
        (
            spacing,
            self.support_radius.unwrap_or(self.support_ratio * spacing),
        )
    }
}

/// The mass that gives a simple cubic lattice of spacing `d` (m) the density `rho0` in its
/// interior under the sum of `kernel`: `m = ρ₀ / Σ_j W(|x_j|)`.
pub fn lattice_mass(rho0: f32, d: f32, kernel: &DensityKernel) -> f32 {
    let sum: f64 = lattice_sites(d, kernel)
        .map(|[i, j, k]| kernel.value_r2((d * d) * (i * i + j * j + k * k) as f32) as f64)
        .sum();
    (rho0 as f64 / sum) as f32
}

/// How much the symmetric SPH gradient `Σ_j V (f_i + f_j) ∇W_ij` overestimates the gradient of a
/// linear field `f` on a simple cubic lattice of spacing `d` (m) with volumes `V = 1/Σ_j W`:
/// `C = V Σ_j y_j (∇W(−x_j))_y`: 1.02 for the cubic spline at `h = 2d`, 1.05 for poly6, 0.95
/// for Wendland C2.
pub fn lattice_gradient_factor(d: f32, kernel: &DensityKernel) -> f32 {
    let (mut weights, mut moments) = (0.0f64, 0.0f64);
    for [i, j, k] in lattice_sites(d, kernel) {
        let x = crate::math::Vec3::new(i as f32, j as f32, k as f32) * d;
        weights += kernel.value_r2(x.length_squared()) as f64;
        moments += (x.y * kernel.gradient_r2(-x, x.length_squared()).y) as f64;
    }
    (moments / weights) as f32
}

/// The integer coordinates of the sites of a cubic lattice of spacing `d` (m) around the origin
/// that the kernel's support can reach, origin included, in a fixed order.
fn lattice_sites(d: f32, kernel: &DensityKernel) -> impl Iterator<Item = [i32; 3]> {
    lattice_cube((kernel.support() / d).ceil() as i32)
}

/// The integer coordinates `[i, j, k]` of a cube of lattice sites `n` either side of the
/// origin, `k` fastest: the same order, so the same sums, everywhere.
pub(crate) fn lattice_cube(n: i32) -> impl Iterator<Item = [i32; 3]> {
    (-n..=n).flat_map(move |i| (-n..=n).flat_map(move |j| (-n..=n).map(move |k| [i, j, k])))
}

/// How far (as a fraction) a set `fluid.mass` may put the lattice's density from
/// `rest_density`: 10 % covers `ρ₀d³` for every kernel's lattice sum at `h/d` from 1.8 to 10.
pub const MASS_TOLERANCE: f32 = 0.1;
