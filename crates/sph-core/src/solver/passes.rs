//! The per-particle passes of a step, public so that benchmarks can time each one. Each is a
//! gather: particle `i` reads its neighbours and writes only its own slot, so the result is the
//! same whatever the thread count.

use super::PressureModel;
pub use crate::boundary::BoundaryView;
use crate::boundary::{Boundary, akinci2012};
use crate::forces::surface_tension::akinci2013::Akinci2013;
use crate::forces::surface_tension::brackbill1992::Brackbill1992;
use crate::forces::surface_tension::muller2003_colour_field::Muller2003ColourField;
use crate::forces::terms::{
    Constants, LaneSums, Neighbour, Neighbours, Off, Own, PressureTerm, Sums, SurfaceTerm,
    ViscosityTerm,
};
use crate::forces::{
    Interaction, Muller2003Viscosity, SurfaceTension, SurfaceTensionModel, artificial_viscosity,
    monaghan_pi,
};
use crate::kernel::{Kernels, PairKernel, WithKernel};
use crate::math::{LANES, Pose, Vec3, Vec3x8};
use crate::neighbour::{NeighbourGrid, NeighbourLists};
use crate::state_equation::{Monaghan1992Force, Muller2003Force, PressureForce};
use rayon::prelude::*;
use wide::f32x8;

/// Density by SPH summation with the density kernel, self included, plus the boundary samples'
/// share (Akinci et al. 2012, eq. 6): `ρ_i = m (W(0) + Σ_j W_ij) + Σ_b Ψ_b W_ib`. `rho` holds
/// the fluid's kernel sums `Σ_j W_ij` on entry ([`NeighbourLists::build_with_kernel_sums`])
/// and the densities on return; the walls' sums were taken with their lists
/// ([`BoundaryView::sums`]).
pub fn densities_from_kernel_sums(
    k: &Kernels,
    mass: f32,
    boundary: Option<BoundaryView>,
    rho: &mut [f32],
) {
    let w0 = k.density.value_r2(0.0);
    rho.par_iter_mut().enumerate().for_each(|(i, rho)| {
        let walls = boundary.as_ref().map_or(0.0, |b| b.sums[i].density);
        *rho = mass * (w0 + *rho) + walls;
    });
}

/// Builds `lists` for the sorted positions `x` and, in the same scan, leaves each particle's
/// kernel sum `Σ_j W_ij` in `sums`, for [`densities_from_kernel_sums`].
pub fn neighbours_and_kernel_sums(
    grid: &NeighbourGrid,
    x: &[Vec3],
    k: &Kernels,
    lists: &mut NeighbourLists,
    sums: &mut [f32],
) {
    k.density.dispatch(ListsWithSums {
        grid,
        x,
        lists,
        sums,
    });
}

/// [`neighbours_and_kernel_sums`], compiled for each kernel.
struct ListsWithSums<'a> {
    grid: &'a NeighbourGrid,
    x: &'a [Vec3],
    lists: &'a mut NeighbourLists,
    sums: &'a mut [f32],
}

impl WithKernel for ListsWithSums<'_> {
    type Output = ();

    fn run<K: PairKernel>(self, w: K) {
        self.lists
            .build_with_kernel_sums(self.grid, self.x, w, self.sums);
    }
}

/// Pressure from density by the state equation (DFSPH, which has none, never calls this).
pub fn pressures(model: &PressureModel, rho0: f32, rho: &[f32], out: &mut [f32]) {
    out.par_iter_mut()
        .zip(rho.par_iter())
        .for_each(|(p, &r)| *p = model.pressure(r, rho0).unwrap_or(0.0));
}

/// `p/ρ²` of every particle (m⁵/(kg s²)), which Monaghan's pressure term reads once per pair.
pub fn pressures_over_density2(p: &[f32], rho: &[f32], out: &mut [f32]) {
    out.par_iter_mut()
        .zip(p.par_iter().zip(rho.par_iter()))
        .for_each(|(o, (&p, &rho))| *o = p / (rho * rho));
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
    /// `p/ρ²` of every particle, m⁵/(kg s²) ([`pressures_over_density2`]); read only by the
    /// pressure term, so with `pressure_force: None` any values of the right length do.
    pub p_over_rho2: &'a [f32],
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
    /// Whether the walls' samples take part in the viscosity (no-slip walls).
    pub no_slip: bool,
    /// Monaghan's `α c h` (m²/s), if artificial viscosity is on.
    pub artificial: Option<f32>,
    /// Surface tension, if on.
    pub surface_tension: Option<SurfaceTension>,
    /// Akinci's normals `h Σ m/ρ_j ∇W_poly6`; read only with that model.
    pub normals: &'a [Vec3],
    /// The continuum surface force's accelerations (m/s²); read only with that model.
    pub surface_accelerations: &'a [Vec3],
    /// Rest density `ρ₀`, kg/m³.
    pub rest_density: f32,
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// Interaction field, if on.
    pub interaction: Option<Interaction>,
}

/// Accelerations `a_i = f_i/ρ_i + g + a_interaction` (the Monaghan pressure term is an
/// acceleration already), with only the terms the scene turns on compiled in: a scene without
/// viscosity or surface tension runs a loop without them.
pub fn accelerations(input: &ForceInputs, out: &mut [Vec3]) {
    match input.pressure_force {
        None => with_pressure::<Off>(input, out),
        Some(PressureForce::Monaghan1992) => with_pressure::<Monaghan1992Force>(input, out),
        Some(PressureForce::Muller2003) => with_pressure::<Muller2003Force>(input, out),
    }
}

fn with_pressure<P: PressureTerm>(input: &ForceInputs, out: &mut [Vec3]) {
    if input.mu > 0.0 {
        with_viscosity::<P, Muller2003Viscosity>(input, out)
    } else {
        with_viscosity::<P, Off>(input, out)
    }
}

fn with_viscosity<P: PressureTerm, V: ViscosityTerm>(input: &ForceInputs, out: &mut [Vec3]) {
    match input.surface_tension.map(|s| s.model) {
        None => with_kernel::<P, V, Off>(input, out),
        Some(SurfaceTensionModel::Muller2003) => {
            with_kernel::<P, V, Muller2003ColourField>(input, out)
        }
        Some(SurfaceTensionModel::Akinci2013) => with_kernel::<P, V, Akinci2013>(input, out),
        Some(SurfaceTensionModel::Brackbill1992) => with_kernel::<P, V, Brackbill1992>(input, out),
    }
}

fn with_kernel<P: PressureTerm, V: ViscosityTerm, S: SurfaceTerm>(
    input: &ForceInputs,
    out: &mut [Vec3],
) {
    input.kernels.density.dispatch(AccelerationPass::<P, V, S> {
        input,
        out,
        terms: std::marker::PhantomData,
    });
}

/// The acceleration pass for one choice of terms, compiled for each kernel.
struct AccelerationPass<'a, 'b, P, V, S> {
    input: &'a ForceInputs<'a>,
    out: &'b mut [Vec3],
    terms: std::marker::PhantomData<(P, V, S)>,
}

impl<P: PressureTerm, V: ViscosityTerm, S: SurfaceTerm> WithKernel
    for AccelerationPass<'_, '_, P, V, S>
{
    type Output = ();

    fn run<K: PairKernel>(self, w: K) {
        accelerations_with::<P, V, S, K>(self.input, w, self.out);
    }
}

/// The pass for one choice of terms and kernel: each neighbour pair offered to every term in
/// turn, then the walls.
fn accelerations_with<P: PressureTerm, V: ViscosityTerm, S: SurfaceTerm, K: PairKernel>(
    input: &ForceInputs,
    w: K,
    out: &mut [Vec3],
) {
    let c = constants(input, w);
    let k = &input.kernels;
    let h2 = k.density.support() * k.density.support();
    out.par_iter_mut().enumerate().for_each(|(i, a)| {
        let (x, v, p, rho) = (
            input.positions[i],
            input.velocities[i],
            input.pressures[i],
            input.densities[i],
        );
        let own = Own {
            i,
            x,
            v,
            p,
            rho,
            p_over_rho2: input.p_over_rho2[i],
        };
        let mut surface = S::start(&c, &own);
        let mut sums = if S::LANES && input.artificial.is_none() {
            lane_sums::<P, V, K>(input, &c, &own)
        } else {
            Sums::default()
        };
        let scalar_pairs = if S::LANES && input.artificial.is_none() {
            &[][..]
        } else {
            input.lists.of(i)
        };
        for &j in scalar_pairs {
            let j = j as usize;
            let r = x - input.positions[j];
            let r2 = r.length_squared();
            let n = Neighbour {
                j,
                r,
                r2,
                d: r2.sqrt(),
                v: input.velocities[j],
                p: input.pressures[j],
                rho: input.densities[j],
                p_over_rho2: input.p_over_rho2[j],
            };
            P::pair(&c, &own, &n, &mut sums);
            V::pair(&c, &own, &n, &mut sums);
            if let Some(alpha_c_h) = input.artificial {
                artificial_viscosity::pair(alpha_c_h, h2, &w, c.mass, &own, &n, &mut sums);
            }
            S::pair(&c, &own, &n, &mut surface);
        }
        if let Some(b) = &input.boundary {
            P::walls(&c, &own, b, &mut sums);
            V::walls(&c, &own, b, &mut sums);
            // The walls damp impacts too: else a particle that reaches a dry floor bounces off.
            if let Some(alpha_c_h) = input.artificial {
                let pi = |r, r2, vb| monaghan_pi(alpha_c_h, r, r2, v - vb, rho, h2);
                akinci2012::friction(b, i, x, &w, &mut sums.acceleration, pi);
            }
        }
        let cohesion = S::finish(&c, surface, &mut sums);
        let external = input.interaction.map_or(Vec3::ZERO, |f| f.acceleration(x));
        *a = sums.force / rho + sums.acceleration + cohesion + input.gravity + external;
    });
}

/// The pair terms of particle `own.i` eight neighbours at a time, for a pass whose terms all
/// have a lane form: the list's last block is padded with the particle itself, where every term
/// gives zero. Each lane adds its own pairs in list order, and the lanes are added at the end.
#[inline(always)]
fn lane_sums<P: PressureTerm, V: ViscosityTerm, K: PairKernel>(
    input: &ForceInputs,
    c: &Constants<'_, K>,
    own: &Own,
) -> Sums {
    let mut lanes = LaneSums::default();
    let x_i = Vec3x8::splat(own.x);
    for js in input.lists.blocks_of(own.i) {
        let n = gather(input, x_i, js);
        P::pair_lanes(c, own, &n, &mut lanes);
        V::pair_lanes(c, own, &n, &mut lanes);
    }
    Sums {
        force: lanes.force.reduce_add(),
        acceleration: lanes.acceleration.reduce_add(),
    }
}

/// Neighbours `js` of the particle at `x_i` (in every lane), read into lanes.
#[inline(always)]
fn gather(input: &ForceInputs, x_i: Vec3x8, js: [u32; LANES]) -> Neighbours {
    let r = x_i - Vec3x8::gather(input.positions, js);
    let r2 = r.length_squared();
    Neighbours {
        r,
        r2,
        d: r2.sqrt(),
        v: Vec3x8::gather(input.velocities, js),
        p: gather_lanes(input.pressures, js),
        rho: gather_lanes(input.densities, js),
        p_over_rho2: gather_lanes(input.p_over_rho2, js),
    }
}

/// `field[js[k]]` in lane `k`.
#[inline(always)]
fn gather_lanes(field: &[f32], js: [u32; LANES]) -> f32x8 {
    let mut lanes = [0.0; LANES];
    for k in 0..LANES {
        lanes[k] = field[js[k] as usize];
    }
    f32x8::from_array(lanes)
}

fn constants<'a, K: PairKernel>(input: &ForceInputs<'a>, density: K) -> Constants<'a, K> {
    let tension = input
        .surface_tension
        .unwrap_or(SurfaceTension::muller2003(0.0, 0.0));
    // Akinci's forces are in newtons; divided by the mass they are accelerations.
    let gamma = input
        .kernels
        .cohesion
        .gamma(tension.sigma, input.rest_density);
    Constants {
        kernels: input.kernels,
        density,
        mass: input.mass,
        mu_mass: input.mu * input.mass,
        no_slip: input.no_slip,
        rest_density: input.rest_density,
        tension,
        gamma,
        gamma_m: gamma * input.mass,
        normals: input.normals,
        surface_accelerations: input.surface_accelerations,
    }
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
