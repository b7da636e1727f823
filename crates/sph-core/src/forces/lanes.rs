//! Eight neighbour pairs at once: the acceleration pass's pair terms on `wide::f32x8` lanes,
//! for the terms that have a lane form (the pressure forces and Müller's viscosity). A
//! particle's list is read eight entries at a time; a list whose length is not a multiple of
//! eight is padded with the particle itself, where every term gives exactly zero: the pressure
//! gradients vanish at zero offset, and the viscosity's velocity difference is `v_i − v_i`.
//! (Only values that overflow, such as a pressure near `f32::MAX`, make it 0·∞ = NaN there,
//! where the pair-by-pair loop gives ±∞: the step refuses either.)

use crate::math::Vec3x8;
use wide::f32x8;

/// Eight neighbours `j` of one particle `i`: the lane form of
/// [`crate::forces::terms::Neighbour`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Neighbours {
    /// `x_i − x_j` (m), its squared length (m²) and its length (m).
    pub r: Vec3x8,
    pub r2: f32x8,
    pub d: f32x8,
    /// Velocity (m/s), pressure (Pa), density (kg/m³) and `p/ρ²` (m⁵/(kg s²)).
    pub v: Vec3x8,
    pub p: f32x8,
    pub rho: f32x8,
    pub p_over_rho2: f32x8,
}

/// The lane form of [`crate::forces::terms::Sums`]: each lane adds its own pairs, and the
/// lanes are added once per particle.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct LaneSums {
    /// Force density, N/m³.
    pub force: Vec3x8,
    /// Acceleration, m/s².
    pub acceleration: Vec3x8,
}
