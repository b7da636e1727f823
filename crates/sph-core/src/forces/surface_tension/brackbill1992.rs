//! The continuum surface force of Brackbill, Kothe & Zemach (*A continuum method for modeling
//! surface tension*, J. Comput. Phys. 100, 1992), `f = σκ ∇c / J`, for one fluid with a free
//! surface: the force of a surface of tension `σ` and curvature `κ`, spread over the band where
//! the colour `c` falls from 1 to 0.
//!
//! Each step, before the acceleration pass:
//! 1. **Colour gradients** `g_i = Σ_j (m/ρ₀) ∇W_poly6(x_i − x_j)` (1/m), pointing into the
//!    fluid, then averaged over each particle's neighbours and itself: the particles' jitter
//!    would otherwise make the normals `n̂ = −g/|g|` noise.
//! 2. **The band**: the particles where `h|g|` is at least half its value on the outer layer of
//!    a flat lattice at the scene's spacing. Deeper in, `g` is noise about zero.
//! 3. **Curvature** of each band particle, the trace of the shape operator fitted by least
//!    squares to its band neighbours: `κ_i = 2 Σ w (n̂_j − n̂_i)·t / Σ w |t|²`, with `t` the
//!    neighbour's offset in `i`'s tangent plane and `w = W_poly6`. On any sampling of a sphere
//!    of radius `ρ` this is `2/ρ`. It reads only the band, whose normals are defined, and only
//!    where the neighbours spread across the tangent plane (`Σ w|t|²` at least a tenth of
//!    `Σ w|r|²`): along the normal, a pair or a line of particles has no surface to fit.
//! 4. **Smoothing**: the band's curvatures averaged over the band neighbours three times (one or
//!    two passes left the finest drops of the study without a clean oscillation), then given to
//!    the particles off the band from their band neighbours, so that the whole of `g` across
//!    the surface carries the force.
//! 5. **The surface's curvature**: the band lies inside the fluid, its force a depth `δ` below
//!    the surface on average, where a sphere's curvature is `2/(R − δ)`; `κ/(1 + κδ/2)` is the
//!    curvature at the surface, `2/R`, which sets the pressure jump. The band resolves no radius
//!    under its depth, so the curvature is held within `±2/δ`.
//! 6. **Normalisation**: `J` is the sum down a column of the flat lattice of the averaged `|g|`
//!    times `ρ₀/ρ`, times the spacing, so that the pressure holding the force down a flat
//!    surface, `ρ₀ Σ a d`, is `σκ` whatever `h/d` (Brackbill's delta function integrates to
//!    one; a free surface's colour falls only to about ½ on the outer particles). The force per
//!    mass divides by the particle's density, which the kernel's missing half lowers on the
//!    outer layer (to 0.88 ρ₀ for Wendland C2 at `h = 2d`): without `ρ₀/ρ` in `J`, that
//!    pressure was 1.11 `σκ`.
//! 7. **Momentum**: the force is not pairwise, so its sum over each body of fluid (the
//!    particles joined by neighbour pairs), which a closed surface makes zero up to sampling
//!    noise, is taken back from that body's particles that carry it, in equal shares of
//!    acceleration (the particles have one mass). Separate drops do not share their noise.

use crate::fluid::lattice_cube;
use crate::forces::terms::{Constants, Neighbour, Own, Sums, SurfaceTerm};
use crate::kernel::{Kernel, Kernels, PairKernel};
use crate::math::Vec3;
use crate::neighbour::NeighbourLists;
use rayon::prelude::*;
use std::ops::{Add, Div, Mul};

/// Passes of the band's curvature average.
const SMOOTHING_PASSES: usize = 3;
/// The least share of the band neighbours' weighted spread `Σ w|r|²` that must lie in the
/// tangent plane for a curvature fit: a tenth is neighbours within about 18° of the normal.
const LEAST_TANGENTIAL_SPREAD: f32 = 0.1;

/// The flat lattice's colour field, against which the band and the force are measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FlatSurface {
    /// Half of `h|g|` on the outer layer: the band's threshold, dimensionless.
    pub threshold: f32,
    /// `J`: the averaged `|g|` times `ρ₀/ρ` summed down a column, times the spacing,
    /// dimensionless.
    pub column: f32,
    /// The depth below the surface (half a spacing above the outer layer) at which the force
    /// acts on average, m.
    pub depth: f32,
}

impl FlatSurface {
    /// For support radius `h` (that of `kernels`), spacing `d` (m) and particle volume
    /// `m/ρ₀` (m³): the poly6 gradients of a half-space of the simple cubic lattice, layer by
    /// layer from its surface, averaged as [`smooth`] averages them.
    pub fn new(kernels: &Kernels, d: f32, volume: f32) -> Self {
        let w = &kernels.poly6;
        let reach = (w.support() / d).ceil() as i32;
        let offsets: Vec<(i32, Vec3)> = lattice_cube(reach)
            .map(|[x, y, z]| (z, Vec3::new(x as f32, y as f32, z as f32) * d))
            .filter(|(_, o)| o.length() < w.support())
            .collect();
        let layers = 2 * reach + 1;
        // Layer k lies k spacings below the outer layer; `g` points down the column (−z).
        // The offsets from a particle of layer k to the lattice's particles (none above layer 0).
        let inside = |k: i32| offsets.iter().filter(move |(z, _)| k + z >= 0);
        let raw: Vec<f32> = (0..=layers)
            .map(|k| inside(k).map(|(_, o)| -w.gradient(-*o).z).sum::<f32>() * volume)
            .collect();
        let averaged: Vec<f32> = (0..=layers)
            .map(|k| {
                let (sum, weight) = inside(k)
                    .map(|(z, o)| (w.value(o.length()), raw[(k + z).min(layers) as usize]))
                    .fold((0.0, 0.0), |(s, n), (v, g)| (s + v * g, n + v));
                sum / weight
            })
            .collect();
        // The force per mass divides by the particle's density, which the missing half of the
        // kernel lowers on the outer layers: each layer's force is `|g|ρ₀/ρ` per unit of `J`.
        let forces: Vec<f32> = (0..=layers)
            .map(|k| {
                let density: f32 = inside(k)
                    .map(|(_, o)| kernels.density.value_r2(o.length_squared()))
                    .sum();
                averaged[k as usize].abs() / (density * volume)
            })
            .collect();
        let total: f32 = forces.iter().sum();
        let moment: f32 = (0..).zip(&forces).map(|(k, f)| (k as f32 + 0.5) * f).sum();
        Self {
            threshold: 0.5 * w.support() * averaged[0].abs(),
            column: d * total,
            depth: d * moment / total,
        }
    }
}

/// The model's per-particle arrays, grown once and reused.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    flat: Option<FlatSurface>,
    raw: Vec<Vec3>,
    gradients: Vec<Vec3>,
    band: Vec<f32>,
    spare: Vec<f32>,
    curvatures: Vec<f32>,
    bodies: Vec<u32>,
    totals: Vec<(glam::DVec3, u32)>,
    /// The force per mass, m/s².
    pub accelerations: Vec<Vec3>,
}

/// What the passes read: the step's sorted state and the fluid's constants.
#[derive(Clone, Copy, Debug)]
pub(crate) struct State<'a> {
    pub lists: &'a NeighbourLists,
    /// Positions, m; densities, kg/m³.
    pub x: &'a [Vec3],
    pub rho: &'a [f32],
    pub kernels: &'a Kernels,
    /// Spacing, m; particle volume `m/ρ₀`, m³.
    pub spacing: f32,
    pub volume: f32,
    /// Surface tension coefficient, N/m.
    pub sigma: f32,
}

impl Scratch {
    /// Steps 1–7 of the module's recipe: `self.accelerations` is the force per mass.
    pub fn compute(&mut self, s: State) {
        let n = s.x.len();
        let flat = *self
            .flat
            .get_or_insert_with(|| FlatSurface::new(s.kernels, s.spacing, s.volume));
        for v in [&mut self.raw, &mut self.gradients, &mut self.accelerations] {
            v.resize(n, Vec3::ZERO);
        }
        for v in [&mut self.band, &mut self.spare, &mut self.curvatures] {
            v.resize(n, 0.0);
        }
        self.bodies.resize(n, 0);
        self.totals.resize(n, (glam::DVec3::ZERO, 0));
        colour_gradients(&s, &mut self.raw);
        smooth(&s, &self.raw, &mut self.gradients);
        band_curvatures(&s, &self.gradients, flat, &mut self.band);
        for _ in 0..SMOOTHING_PASSES {
            smooth_band(&s, &self.band, &mut self.spare);
            std::mem::swap(&mut self.band, &mut self.spare);
        }
        surface_curvatures(&s, &self.band, flat.depth, &mut self.curvatures);
        forces(
            &s,
            flat,
            &self.gradients,
            &self.curvatures,
            &mut self.accelerations,
        );
        bodies(s.lists, &mut self.bodies);
        balance(&mut self.accelerations, &self.bodies, &mut self.totals);
    }
}

/// `g_i = Σ_j V ∇W_poly6(x_i − x_j)`, 1/m.
fn colour_gradients(s: &State, out: &mut [Vec3]) {
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let sum: Vec3 = s
            .lists
            .of(i)
            .iter()
            .map(|&j| s.kernels.poly6.gradient(s.x[i] - s.x[j as usize]))
            .sum();
        *g = sum * s.volume;
    });
}

/// The poly6-weighted mean of `g` over each particle's neighbours and itself.
fn smooth(s: &State, g: &[Vec3], out: &mut [Vec3]) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        *o = poly6_mean(s, i, g, |_| true).unwrap_or(g[i]);
    });
}

/// The poly6-weighted mean of `values` over particle `i` and its neighbours, those of them
/// that `keep` keeps; `None` where it keeps none.
fn poly6_mean<T>(s: &State, i: usize, values: &[T], keep: impl Fn(usize) -> bool) -> Option<T>
where
    T: Copy + Default + Add<Output = T> + Mul<f32, Output = T> + Div<f32, Output = T>,
{
    let w = &s.kernels.poly6;
    let (sum, weight) = std::iter::once(i)
        .chain(s.lists.of(i).iter().map(|&j| j as usize))
        .filter(|&j| keep(j))
        .fold((T::default(), 0.0), |(sum, weight), j| {
            let v = w.value((s.x[j] - s.x[i]).length());
            (sum + values[j] * v, weight + v)
        });
    (weight > 0.0).then(|| sum / weight)
}

/// The least-squares curvature (1/m) of each band particle; NaN off the band, and where its
/// band neighbours spread too little across its tangent plane.
fn band_curvatures(s: &State, g: &[Vec3], flat: FlatSurface, out: &mut [f32]) {
    let w = &s.kernels.poly6;
    let in_band = |i: usize| w.support() * g[i].length() >= flat.threshold;
    out.par_iter_mut().enumerate().for_each(|(i, kappa)| {
        *kappa = f32::NAN;
        if !in_band(i) {
            return;
        }
        let n_i = -g[i].normalize();
        let (mut num, mut den, mut spread) = (0.0f32, 0.0f32, 0.0f32);
        for j in s
            .lists
            .of(i)
            .iter()
            .map(|&j| j as usize)
            .filter(|&j| in_band(j))
        {
            let r = s.x[j] - s.x[i];
            let t = r - n_i * r.dot(n_i);
            let v = w.value(r.length());
            num += v * (-g[j].normalize() - n_i).dot(t);
            den += v * t.length_squared();
            spread += v * r.length_squared();
        }
        if den > 0.0 && den >= LEAST_TANGENTIAL_SPREAD * spread {
            *kappa = 2.0 * num / den;
        }
    });
}

/// The poly6-weighted mean of the band's curvatures over a band particle and its band
/// neighbours (NaN stays NaN off the band); with none, the particle's own.
fn smooth_band(s: &State, band: &[f32], out: &mut [f32]) {
    out.par_iter_mut().enumerate().for_each(|(i, kappa)| {
        *kappa = if band[i].is_finite() {
            band_mean(s, band, i).unwrap_or(band[i])
        } else {
            band[i]
        };
    });
}

/// Every particle's surface curvature: the band's (its own, or its band neighbours' mean off
/// the band; 0 with none), moved from the band's depth `δ` to the surface, within `±2/δ`.
fn surface_curvatures(s: &State, band: &[f32], depth: f32, out: &mut [f32]) {
    out.par_iter_mut().enumerate().for_each(|(i, kappa)| {
        let local = band_mean(s, band, i).unwrap_or(0.0);
        let limit = 2.0 / depth;
        // Beyond a hollow of radius δ the shift has its pole: the band's depth is the least
        // radius it resolves, either way.
        let shift = 1.0 + 0.5 * local * depth;
        *kappa = if shift > 0.5 {
            (local / shift).clamp(-limit, limit)
        } else {
            -limit
        };
    });
}

/// The poly6-weighted mean of `band` over particle `i` (if in the band) and its band
/// neighbours; `None` where none is in the band.
fn band_mean(s: &State, band: &[f32], i: usize) -> Option<f32> {
    poly6_mean(s, i, band, |j| band[j].is_finite())
}

/// `σκ_i g_i/(J ρ_i)`, m/s².
fn forces(s: &State, flat: FlatSurface, g: &[Vec3], kappa: &[f32], out: &mut [Vec3]) {
    let scale = s.sigma / flat.column;
    out.par_iter_mut()
        .enumerate()
        .for_each(|(i, a)| *a = g[i] * (scale * kappa[i] / s.rho[i]));
}

/// Takes from each nonzero acceleration the mean of the nonzero ones of its body (`body[i]`
/// names the body of particle `i`), summed in storage order in f64, so that each body's total
/// is zero whatever the thread count.
fn balance(a: &mut [Vec3], body: &[u32], totals: &mut [(glam::DVec3, u32)]) {
    totals.fill((glam::DVec3::ZERO, 0));
    for (a, &b) in a.iter().zip(body) {
        if *a != Vec3::ZERO {
            let t = &mut totals[b as usize];
            *t = (t.0 + a.as_dvec3(), t.1 + 1);
        }
    }
    a.par_iter_mut().zip(body).for_each(|(a, &b)| {
        let (total, count) = totals[b as usize];
        if *a != Vec3::ZERO {
            *a -= (total / f64::from(count)).as_vec3();
        }
    });
}

/// Labels each particle with its body, the set joined to it by neighbour pairs: the smallest
/// index in it (union by the smaller root, sequential, so the same for any thread count).
fn bodies(lists: &NeighbourLists, root: &mut [u32]) {
    fn find(root: &mut [u32], mut i: u32) -> u32 {
        while root[i as usize] != i {
            let up = root[root[i as usize] as usize];
            root[i as usize] = up;
            i = up;
        }
        i
    }
    for (i, r) in root.iter_mut().enumerate() {
        *r = i as u32;
    }
    for i in 0..root.len() {
        for &j in lists.of(i) {
            let (a, b) = (find(root, i as u32), find(root, j));
            root[a.max(b) as usize] = a.min(b);
        }
    }
    for i in 0..root.len() {
        root[i] = find(root, i as u32);
    }
}

/// The acceleration pass's share: the force per mass computed before it.
pub(crate) struct Brackbill1992;

impl SurfaceTerm for Brackbill1992 {
    const LANES: bool = true;
    type Sum = Vec3;

    #[inline(always)]
    fn start<K: PairKernel>(c: &Constants<'_, K>, own: &Own) -> Vec3 {
        c.surface_accelerations[own.i]
    }

    #[inline(always)]
    fn pair<K: PairKernel>(_: &Constants<'_, K>, _: &Own, _: &Neighbour, _: &mut Vec3) {}

    #[inline(always)]
    fn finish<K: PairKernel>(_: &Constants<'_, K>, acceleration: Vec3, _: &mut Sums) -> Vec3 {
        acceleration
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::SmoothingKernel;
    use crate::neighbour::NeighbourGrid;
    use crate::scene::lattice_mass;
    use crate::solver::passes::{densities_from_kernel_sums, neighbours_and_kernel_sums};

    /// Regression: `J` once summed `|g|` alone while the force per mass divides by each
    /// particle's density, which is short on the outer layers, so that the pressure under a
    /// surface was 1.11 `σκ` at `h = 2d`. A slab of the lattice carries a set curvature; down
    /// a column far from the slab's sides and floor, the pressure that holds its force,
    /// `ρ₀ Σ a d` (the layers' balance, `∇p = ρa`), must be `σκ` up to f32 rounding.
    #[test]
    fn the_pressure_under_a_flat_surface_is_sigma_kappa() {
        let (d, sigma, kappa, rho0) = (0.01f32, 0.0728f32, 50.0f32, 1000.0f32);
        for ratio in [1.5f32, 2.0, 3.0] {
            let h = ratio * d;
            let kernels = Kernels::new(h, SmoothingKernel::WendlandC2);
            let mass = lattice_mass(rho0, d, &kernels.density);
            // The force reaches two supports down (the gradients' average doubles the reach);
            // the floor's own force stays two supports up from it.
            let reach = 2 * (h / d).ceil() as i32;
            let (side, depth) = (reach + 1, 2 * reach + 2);
            let mut x = Vec::new();
            for i in -side..=side {
                for j in -side..=side {
                    for k in -depth..=0 {
                        x.push(Vec3::new(i as f32, j as f32, k as f32) * d);
                    }
                }
            }
            let mut grid = NeighbourGrid::new(h);
            grid.rebuild(&x);
            let x: Vec<Vec3> = grid.order().iter().map(|&i| x[i as usize]).collect();
            let (mut lists, mut rho) = (NeighbourLists::default(), vec![0.0; x.len()]);
            neighbours_and_kernel_sums(&grid, &x, &kernels, &mut lists, &mut rho);
            densities_from_kernel_sums(&kernels, mass, None, &mut rho);
            let s = State {
                lists: &lists,
                x: &x,
                rho: &rho,
                kernels: &kernels,
                spacing: d,
                volume: mass / rho0,
                sigma,
            };
            let flat = FlatSurface::new(&kernels, d, s.volume);
            let (mut raw, mut g, mut a) = (
                vec![Vec3::ZERO; x.len()],
                vec![Vec3::ZERO; x.len()],
                vec![Vec3::ZERO; x.len()],
            );
            colour_gradients(&s, &mut raw);
            smooth(&s, &raw, &mut g);
            forces(&s, flat, &g, &vec![kappa; x.len()], &mut a);
            let column: f32 = (0..x.len())
                .filter(|&i| x[i].x.abs() < 0.5 * d && x[i].y.abs() < 0.5 * d)
                .filter(|&i| x[i].z > -(reach as f32 + 0.5) * d)
                .map(|i| a[i].z)
                .sum();
            let jump = -rho0 * column * d;
            assert!(
                (jump / (sigma * kappa) - 1.0).abs() < 1e-3,
                "h/d {ratio}: a pressure jump of {jump} Pa against σκ = {} Pa",
                sigma * kappa
            );
        }
    }
}
