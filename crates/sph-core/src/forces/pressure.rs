//! The two discretisations of the pressure force: Müller et al. (2003) and Monaghan (1992).

use crate::math::Vec3;

/// The contribution of particle `j` to the pressure force density on `i` (N/m³):
/// `−m (p_i + p_j)/(2ρ_j) ∇W_spiky(x_i − x_j)`.
///
/// The arithmetic mean of the pressures makes the pair forces equal and opposite (divided by
/// `ρ_i` to accelerate), so total momentum is conserved.
#[inline]
pub(crate) fn pressure_force(mass: f32, p_i: f32, p_j: f32, rho_j: f32, grad_spiky: Vec3) -> Vec3 {
    grad_spiky * (-mass * (p_i + p_j) / (2.0 * rho_j))
}

/// The contribution of particle `j` to the pressure acceleration of `i` (m/s²):
/// `−m (p_i/ρ_i² + p_j/ρ_j²) ∇W(x_i − x_j)` (Monaghan 1992).
#[inline]
pub(crate) fn pressure_acceleration(
    mass: f32,
    p_over_rho2_i: f32,
    p_j: f32,
    rho_j: f32,
    grad: Vec3,
) -> Vec3 {
    grad * (-mass * (p_over_rho2_i + p_j / (rho_j * rho_j)))
}
