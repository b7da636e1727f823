//! The per-particle passes of a step, public so that benchmarks can time each one. Each is a
//! gather: particle `i` reads its neighbours and writes only its own slot, so the result is the
//! same whatever the thread count.

use super::Kernels;
pub use super::boundary_particles::BoundaryView;
use crate::boundary::Boundary;
use crate::forces::{
    ColourField, Interaction, SurfaceTension, SurfaceTensionModel, monaghan_pi,
    pressure_acceleration, pressure_force, viscosity_force,
};
use crate::kernel::Kernel;
use crate::math::{Pose, Vec3};
use crate::neighbour::NeighbourLists;
use crate::pressure::{PressureForce, PressureModel};
use rayon::prelude::*;

/// Density by SPH summation with the density kernel, self included, plus the boundary samples'
/// share (Akinci et al. 2012, eq. 6): `ρ_i = m (W(0) + Σ_j W_ij) + Σ_b Ψ_b W_ib`.
pub fn densities(
    lists: &NeighbourLists,
    x: &[Vec3],
    k: &Kernels,
    mass: f32,
    boundary: Option<BoundaryView>,
    out: &mut [f32],
) {
    let w = k.density;
    let w0 = w.value_r2(0.0);
    out.par_iter_mut().enumerate().for_each(|(i, rho)| {
        let xi = x[i];
        let sum: f32 = lists
            .of(i)
            .iter()
            .map(|&j| w.value_r2((xi - x[j as usize]).length_squared()))
            .sum();
        let mut walls = 0.0;
        if let Some(b) = &boundary {
            b.for_each_near(i, xi, |s, _, r2| walls += b.psi[s] * w.value_r2(r2));
        }
        *rho = mass * (w0 + sum) + walls;
    });
}

/// Pressure from density by the state equation (DFSPH, which has none, never calls this).
pub fn pressures(model: &PressureModel, rho0: f32, rho: &[f32], out: &mut [f32]) {
    out.par_iter_mut()
        .zip(rho.par_iter())
        .for_each(|(p, &r)| *p = model.pressure(r, rho0).unwrap_or(0.0));
}

/// What the acceleration pass reads.
pub struct ForceInputs<'a> {
    /// Neighbour lists of the sorted particles.
    pub lists: &'a NeighbourLists,
    /// Sorted positions, m.
    pub positions: &'a [Vec3],
    /// Sorted velocities, m/s.
    pub velocities: &'a [Vec3],
    /// Densities, kg/m³.
    pub densities: &'a [f32],
    /// Pressures, Pa.
    pub pressures: &'a [f32],
    /// The kernels for the support radius.
    pub kernels: Kernels,
    /// The pressure force's discretisation; `None` leaves pressure out (DFSPH applies it in
    /// its solves).
    pub pressure_force: Option<PressureForce>,
    /// Boundary samples, if the scene has boundary particles.
    pub boundary: Option<BoundaryView<'a>>,
    /// Particle mass, kg.
    pub mass: f32,
    /// Dynamic viscosity, Pa·s (0: off).
    pub mu: f32,
    /// Monaghan's `α c h` (m²/s), if artificial viscosity is on.
    pub artificial: Option<f32>,
    /// Surface tension, if on.
    pub surface_tension: Option<SurfaceTension>,
    /// Akinci's normals `h Σ m/ρ_j ∇W_poly6` ([`surface_normals`]); read only with that model.
    pub normals: &'a [Vec3],
    /// Rest density `ρ₀`, kg/m³.
    pub rest_density: f32,
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// Interaction field, if on.
    pub interaction: Option<Interaction>,
}

/// Akinci's surface normals `n_i = h Σ_j m/ρ_j ∇W_poly6(x_i − x_j)`, dimensionless: about
/// unit length at a free surface, zero in the bulk.
pub fn surface_normals(
    lists: &NeighbourLists,
    x: &[Vec3],
    rho: &[f32],
    k: &Kernels,
    mass: f32,
    out: &mut [Vec3],
) {
    let h = k.poly6.support();
    out.par_iter_mut().enumerate().for_each(|(i, n)| {
        let xi = x[i];
        let sum: Vec3 = lists
            .of(i)
            .iter()
            .map(|&j| {
                let r = xi - x[j as usize];
                k.poly6.gradient_r2(r, r.length_squared()) * (mass / rho[j as usize])
            })
            .sum();
        *n = sum * h;
    });
}

/// Which surface-tension term the acceleration pass compiles in.
const NO_TENSION: u8 = 0;
const COLOUR_FIELD: u8 = 1;
const COHESION: u8 = 2;

/// Which pressure term the acceleration pass compiles in.
const NO_PRESSURE: u8 = 0;
const MONAGHAN: u8 = 1;
const SPIKY: u8 = 2;

/// Accelerations `a_i = f_i/ρ_i + g + a_interaction` (the Monaghan pressure term is an
/// acceleration already), with only the terms the scene turns on compiled in: a scene without
/// viscosity or surface tension runs a loop without them.
pub fn accelerations(input: &ForceInputs, out: &mut [Vec3]) {
    match input.pressure_force {
        None => accelerations_for::<NO_PRESSURE>(input, out),
        Some(PressureForce::Monaghan1992) => accelerations_for::<MONAGHAN>(input, out),
        Some(PressureForce::Muller2003) => accelerations_for::<SPIKY>(input, out),
    }
}

fn accelerations_for<const PRESSURE: u8>(input: &ForceInputs, out: &mut [Vec3]) {
    let tension = match input.surface_tension.map(|s| s.model) {
        None => NO_TENSION,
        Some(SurfaceTensionModel::Muller2003) => COLOUR_FIELD,
        Some(SurfaceTensionModel::Akinci2013) => COHESION,
    };
    match (input.mu > 0.0, tension) {
        (false, NO_TENSION) => accelerations_with::<PRESSURE, false, NO_TENSION>(input, out),
        (true, NO_TENSION) => accelerations_with::<PRESSURE, true, NO_TENSION>(input, out),
        (false, COLOUR_FIELD) => accelerations_with::<PRESSURE, false, COLOUR_FIELD>(input, out),
        (true, COLOUR_FIELD) => accelerations_with::<PRESSURE, true, COLOUR_FIELD>(input, out),
        (false, _) => accelerations_with::<PRESSURE, false, COHESION>(input, out),
        (true, _) => accelerations_with::<PRESSURE, true, COHESION>(input, out),
    }
}

fn accelerations_with<const PRESSURE: u8, const VISCOSITY: bool, const SURFACE: u8>(
    c: &ForceInputs,
    out: &mut [Vec3],
) {
    let k = &c.kernels;
    let mu_mass = c.mu * c.mass;
    let tension = c
        .surface_tension
        .unwrap_or(SurfaceTension::muller2003(0.0, 0.0));
    // Akinci's forces are in newtons; divided by the mass they are accelerations.
    let gamma = k.cohesion.gamma(tension.sigma, c.rest_density);
    let gamma_m = gamma * c.mass;
    let h2 = k.density.support() * k.density.support();
    out.par_iter_mut().enumerate().for_each(|(i, a)| {
        let (xi, vi, pi, rho_i) = (
            c.positions[i],
            c.velocities[i],
            c.pressures[i],
            c.densities[i],
        );
        let mut force = Vec3::ZERO;
        let mut pressure_acc = Vec3::ZERO;
        let p_over_rho2 = pi / (rho_i * rho_i);
        let mut colour = ColourField::default();
        let mut cohesion_acc = Vec3::ZERO;
        if SURFACE == COLOUR_FIELD {
            colour.add(c.mass / rho_i, Vec3::ZERO, k.poly6.laplacian_r2(0.0));
        }
        for &j in c.lists.of(i) {
            let j = j as usize;
            let r = xi - c.positions[j];
            let r2 = r.length_squared();
            let d = r2.sqrt();
            let rho_j = c.densities[j];
            if PRESSURE == SPIKY {
                let grad = k.spiky.gradient_at(r, d);
                force += pressure_force(c.mass, pi, c.pressures[j], rho_j, grad);
            } else if PRESSURE == MONAGHAN {
                let grad = k.density.gradient_r2(r, r2);
                pressure_acc +=
                    pressure_acceleration(c.mass, p_over_rho2, c.pressures[j], rho_j, grad);
            }
            if VISCOSITY {
                force += viscosity_force(
                    mu_mass,
                    vi,
                    c.velocities[j],
                    rho_j,
                    k.viscosity.laplacian_at(d),
                );
            }
            if let Some(alpha_c_h) = c.artificial {
                let pi = monaghan_pi(
                    alpha_c_h,
                    r,
                    r2,
                    vi - c.velocities[j],
                    0.5 * (rho_i + rho_j),
                    h2,
                );
                pressure_acc -= k.density.gradient_r2(r, r2) * (c.mass * pi);
            }
            if SURFACE == COLOUR_FIELD {
                colour.add(
                    c.mass / rho_j,
                    k.poly6.gradient_r2(r, r2),
                    k.poly6.laplacian_r2(r2),
                );
            } else if SURFACE == COHESION {
                let correction = 2.0 * c.rest_density / (rho_i + rho_j);
                let cohesion = if d > 0.0 {
                    r * (-gamma_m * k.cohesion.value(d) / d)
                } else {
                    Vec3::ZERO
                };
                let curvature = (c.normals[i] - c.normals[j]) * -gamma;
                cohesion_acc += (cohesion + curvature) * correction;
            }
        }
        if let Some(b) = &c.boundary {
            // The walls push with the gradient the fluid pushes with: the spiky one under
            // Müller's force (with the density kernel's, a tank at rest gained energy for ever:
            // 0.66 J in 1 s of 8,000 particles).
            if PRESSURE == SPIKY {
                pressure_acc += boundary_pressure_acceleration(i, xi, p_over_rho2, b, |r, r2| {
                    k.spiky.gradient_r2(r, r2)
                });
            } else if PRESSURE == MONAGHAN {
                pressure_acc += boundary_pressure_acceleration(i, xi, p_over_rho2, b, |r, r2| {
                    k.density.gradient_r2(r, r2)
                });
            }
            // The walls damp impacts too (Akinci et al. 2012, eq. 11, with the sample's Ψ for
            // its mass): else a particle that reaches a dry floor bounces off it.
            if let Some(alpha_c_h) = c.artificial {
                b.for_each_near(i, xi, |s, r, r2| {
                    let pi = monaghan_pi(alpha_c_h, r, r2, vi - b.velocities[s], rho_i, h2);
                    pressure_acc -= k.density.gradient_r2(r, r2) * (b.psi[s] * pi);
                });
            }
        }
        if SURFACE == COLOUR_FIELD {
            force += colour.force(&tension);
        }
        let external = c.interaction.map_or(Vec3::ZERO, |f| f.acceleration(xi));
        *a = force / rho_i + pressure_acc + cohesion_acc + c.gravity + external;
    });
}

/// The walls' push on fluid particle `i`: `−Σ_b Ψ_b (p_i/ρ_i²) ∇W_ib` (Akinci et al. 2012,
/// eq. 10), the pressure of the missing fluid mirrored from the particle's own, with the
/// kernel gradient `grad(r⃗, r²)`.
#[inline]
fn boundary_pressure_acceleration(
    i: usize,
    xi: Vec3,
    p_over_rho2: f32,
    b: &BoundaryView,
    grad: impl Fn(Vec3, f32) -> Vec3,
) -> Vec3 {
    let mut sum = Vec3::ZERO;
    b.for_each_near(i, xi, |s, r, r2| sum += grad(r, r2) * b.psi[s]);
    sum * -p_over_rho2
}

/// Semi-implicit (symplectic) Euler: `v' = v + a dt`, then `x' = x + v' dt`.
pub(crate) fn integrate(
    dt: f32,
    x: &[Vec3],
    v: &[Vec3],
    a: &[Vec3],
    x_out: &mut [Vec3],
    v_out: &mut [Vec3],
) {
    x_out
        .par_iter_mut()
        .zip(v_out.par_iter_mut())
        .enumerate()
        .for_each(|(i, (xo, vo))| {
            *vo = v[i] + a[i] * dt;
            *xo = x[i] + *vo * dt;
        });
}

/// `v' = v + a dt`: the velocities DFSPH's density solve corrects.
pub(crate) fn predict_velocities(dt: f32, v: &[Vec3], a: &[Vec3], out: &mut [Vec3]) {
    out.par_iter_mut()
        .enumerate()
        .for_each(|(i, vo)| *vo = v[i] + a[i] * dt);
}

/// `x' = x + v' dt` with the corrected velocities.
pub(crate) fn advance_positions(dt: f32, x: &[Vec3], v: &[Vec3], out: &mut [Vec3]) {
    out.par_iter_mut()
        .enumerate()
        .for_each(|(i, xo)| *xo = x[i] + v[i] * dt);
}

/// Pushes every particle out of the colliders at their poses after the step, noting in
/// `touched` which it moved.
pub(crate) fn collide(
    boundary: &Boundary,
    poses: &[Pose],
    radius: f32,
    h: f32,
    x: &mut [Vec3],
    v: &mut [Vec3],
    touched: &mut [bool],
) {
    x.par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(touched.par_iter_mut())
        .for_each(|((x, v), t)| *t = boundary.resolve(poses, radius, h, x, v));
}

/// The largest length of any vector (0 for none).
pub(crate) fn max_length(values: &[Vec3]) -> f32 {
    values
        .par_iter()
        .map(|v| v.length_squared())
        .reduce(|| 0.0, f32::max)
        .sqrt()
}

/// A sum whose rounding does not depend on the thread count: sequential, in storage order, in
/// f64. It is O(N) once per step, far below the neighbour passes, and allocates nothing.
pub(crate) fn deterministic_sum<T>(values: &[T], f: impl Fn(&T) -> f64) -> f64 {
    // Folded from +0.0: `Sum` starts from −0.0, which an empty sum would report.
    values.iter().map(f).fold(0.0, |a, b| a + b)
}
