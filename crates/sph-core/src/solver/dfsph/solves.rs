//! The two solves of Divergence-Free SPH (Bender & Koschier, SCA 2015; TVCG 2017), in pressure
//! units: the pressure acceleration is Monaghan's symmetric form
//! `a_i = −Σ_j m (β_i + β_j) ∇W_ij − Σ_b Ψ_b β_i ∇W_ib` with `β = p/ρ²`, and each Jacobi
//! iteration raises `β_i` by what would cancel particle `i`'s own error if its neighbours held
//! still. Every pass is a gather that writes only its own particle's slot.

use super::Dfsph;
use crate::boundary::{BoundaryView, WallSums};
use crate::fluid::Resolution;
use crate::kernel::{DensityKernel, Kernels, PairKernel};
use crate::math::{Vec3, Vec3x8};
use crate::neighbour::{NeighbourLists, PairValues};
use crate::solver::passes::deterministic_sum;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use wide::f32x8;

/// Iterations each solve runs at least, as SPlisHSPlasH: the density solve's first iteration
/// only measures the warm start.
pub(super) const MIN_DENSITY_ITERATIONS: u32 = 2;
const MIN_DIVERGENCE_ITERATIONS: u32 = 1;

/// The share of the last step's pressure the density solve starts from. Iterations only add
/// pressure, so a full warm start would leave a particle that decompresses over-pushed;
/// SPlisHSPlasH starts from half.
const WARM_START: f32 = 0.5;
/// The most a shorter step scales its warm start up by.
const WARM_GROWTH: f32 = 1.0;

/// A neighbourhood with fewer particles than this fraction of a full one (`4π/3 (h/d)³`) is at
/// a free surface: its divergence is left alone, or the surface would be held together.
const DEFICIENT_NEIGHBOURHOOD: f32 = 0.6;

/// The factor's denominator below this fraction of `(m/h⁴)²` means no neighbours to push
/// against (an isolated particle): the factor is then zero, not a division by zero.
const ISOLATED: f32 = 1e-9;

/// How a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// Iterations run.
    pub iterations: u32,
    /// The mean error reached, dimensionless (compression `ρ*/ρ₀ − 1` for the density solve,
    /// `Δt (Dρ/Dt)/ρ₀` for the divergence solve, counting compression only).
    pub error: f32,
}

/// What both solves read (sorted particles, SI units).
pub(crate) struct SolverInputs<'a> {
    pub lists: &'a NeighbourLists,
    pub positions: &'a [Vec3],
    pub densities: &'a [f32],
    pub kernel: DensityKernel,
    pub mass: f32,
    pub rest_density: f32,
    pub boundary: Option<BoundaryView<'a>>,
    /// Neighbours (fluid and boundary) below which a particle counts as at the surface.
    pub surface_neighbours: usize,
    /// The pressure acceleration's scale, [`Resolution::gradient_correction`].
    pub gradient_scale: f32,
}

impl<'a> SolverInputs<'a> {
    pub fn new(
        lists: &'a NeighbourLists,
        positions: &'a [Vec3],
        densities: &'a [f32],
        kernels: &Kernels,
        r: &Resolution,
        boundary: Option<BoundaryView<'a>>,
    ) -> Self {
        let full = 4.0 / 3.0 * std::f32::consts::PI * (r.support_radius / r.spacing).powi(3);
        Self {
            lists,
            positions,
            densities,
            kernel: kernels.density,
            mass: r.mass,
            rest_density: r.rest_density,
            boundary,
            surface_neighbours: (DEFICIENT_NEIGHBOURHOOD * full) as usize,
            gradient_scale: r.gradient_correction,
        }
    }
}

/// What a step's solves read many times: gradients and factors at this step's positions.
#[derive(Debug, Default)]
pub(crate) struct Geometry {
    /// `m ∇W_ij` for every neighbour pair, 1/m·kg/m³: the solves read them every iteration.
    pub gradients: PairValues<Vec3>,
    /// Each particle's walls and factor.
    pub particles: Vec<ParticleGeometry>,
}

/// One particle's share of [`Geometry`], kept together: the passes that read one read all.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ParticleGeometry {
    /// `Σ_j m ∇W_ij + Σ_b Ψ_b ∇W_ib`, kg/m⁴: the gradient sum, walls included.
    pub gradient_sum: Vec3,
    /// `Σ_b Ψ_b v_b·∇W_ib`, kg/(m³ s): the moving walls' share of `Dρ/Dt`.
    pub wall_rate: f32,
    /// `1/(|Σ m∇W|² + Σ |m∇W|²)`, m⁸/kg².
    pub factor: f32,
}

/// Per-particle arrays of the solves, reused between steps.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    pub geometry: Geometry,
    /// The accumulated `β = p/ρ²` of the density solve.
    pub beta: Vec<f32>,
    /// The velocity-correction coefficients `κ` of the iteration in progress (after a solve,
    /// those of the check that ended it, never applied).
    pub kappa: Vec<f32>,
    /// This iteration's increment of `β`.
    pub increment: Vec<f32>,
    /// The divergence solve's `κ` summed over its iterations: it acted as the pressure
    /// `κ ρ²/Δt` over the step that follows.
    pub divergence_kappa: Vec<f32>,
    /// `Dρ/Dt`, kg/(m³ s).
    pub rate: Vec<f32>,
    /// How this step's two solves ended.
    pub density_report: SolveReport,
    pub divergence_report: SolveReport,
}

impl Scratch {
    pub fn resize(&mut self, n: usize) {
        let g = &mut self.geometry;
        for v in [
            &mut self.beta,
            &mut self.kappa,
            &mut self.increment,
            &mut self.divergence_kappa,
            &mut self.rate,
        ] {
            v.resize(n, 0.0);
        }
        g.particles.resize(n, ParticleGeometry::default());
    }
}

/// The gradients of this step's pairs, and from them and the walls' sums (taken with their
/// lists) the DFSPH factor of every particle (Bender & Koschier 2017, eq. 9, divided by `ρ_i`).
/// The pair gradients are taken eight at a time, each lane rounded as the scalar gradient; the
/// solves then read them one pair at a time (gathering their neighbours' fields into lanes cost
/// more than it saved).
pub(crate) fn factors(c: &SolverInputs, s: &mut Geometry) {
    let (x, w, m) = (c.positions, c.kernel, c.mass);
    let tiny = ISOLATED * (m / w.support().powi(4)).powi(2);
    c.lists.fill_pairs_then(
        &mut s.gradients,
        &mut s.particles,
        |i, js| {
            let r = Vec3x8::splat(x[i]) - Vec3x8::gather(x, js);
            let r2 = r.length_squared();
            w.gradient_lanes(r, r2, r2.sqrt()) * f32x8::splat(m)
        },
        |i, pairs, p| {
            let walls = c
                .boundary
                .as_ref()
                .map_or(WallSums::default(), |b| b.sums[i]);
            p.wall_rate = walls.rate;
            let sum = pairs.iter().copied().sum::<Vec3>() + walls.gradient;
            p.gradient_sum = sum;
            let squares: f32 = pairs.iter().map(|g| g.length_squared()).sum();
            let denominator = sum.length_squared() + squares;
            p.factor = if denominator > tiny {
                1.0 / denominator
            } else {
                0.0
            };
        },
    );
}

/// `Dρ_i/Dt = Σ_j m (v_i − v_j)·∇W_ij + Σ_b Ψ_b (v_i − v_b)·∇W_ib` (kg/(m³ s)), as
/// `v_i·(Σ_j m∇W_ij + Σ_b Ψ_b∇W_ib) − Σ_j m v_j·∇W_ij − Σ_b Ψ_b v_b·∇W_ib`: the sums of the
/// gradients are the step's, so a pair costs one dot product.
#[inline]
fn density_rate(c: &SolverInputs, s: &Geometry, v: &[Vec3], i: usize) -> f32 {
    let neighbours: f32 = c
        .lists
        .of(i)
        .iter()
        .zip(c.lists.pairs_of(&s.gradients, i))
        .map(|(&j, g)| v[j as usize].dot(*g))
        .sum();
    let p = &s.particles[i];
    v[i].dot(p.gradient_sum) - neighbours - p.wall_rate
}

/// `s (Σ_j m (κ_i + κ_j) ∇W_ij + Σ_b Ψ_b κ_i ∇W_ib)` with `s` the gradient correction: what
/// particle `i`'s velocity loses to the coefficients `κ`, as `s (κ_i Σ∇ + Σ_j κ_j m∇W_ij)`.
#[inline]
fn velocity_correction(c: &SolverInputs, s: &Geometry, kappa: &[f32], i: usize) -> Vec3 {
    let neighbours: Vec3 = c
        .lists
        .of(i)
        .iter()
        .zip(c.lists.pairs_of(&s.gradients, i))
        .map(|(&j, g)| *g * kappa[j as usize])
        .sum();
    (s.particles[i].gradient_sum * kappa[i] + neighbours) * c.gradient_scale
}

/// `v_i −= velocity_correction(i)` for every particle, and where given, `into_i += from_i` in
/// the same pass: the correction reads only `κ`, so `v` is updated in place.
fn correct_velocities(
    c: &SolverInputs,
    s: &Geometry,
    kappa: &[f32],
    v: &mut [Vec3],
    accumulate: Option<(&mut [f32], &[f32])>,
) {
    match accumulate {
        Some((into, from)) => v
            .par_iter_mut()
            .zip(into.par_iter_mut())
            .enumerate()
            .for_each(|(i, (vi, sum))| {
                *vi -= velocity_correction(c, s, kappa, i);
                *sum += from[i];
            }),
        None => v.par_iter_mut().enumerate().for_each(|(i, vi)| {
            *vi -= velocity_correction(c, s, kappa, i);
        }),
    }
}

fn mean_compression(values: &[f32]) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    (deterministic_sum(values, |&e| e.max(0.0) as f64) / values.len() as f64) as f32
}

/// Makes the velocity field divergence-free to `settings.divergence_tolerance`, measured over a
/// step of `dt` seconds (the velocity change itself does not depend on `dt`). Each iteration is
/// two passes: the rates with the `κ` that would cancel them, then the velocities; a converged
/// iteration leaves its `κ` unused.
pub(crate) fn divergence_solve(
    c: &SolverInputs,
    settings: &Dfsph,
    dt: f32,
    s: &mut Scratch,
    v: &mut [Vec3],
) -> SolveReport {
    let scale = dt / c.rest_density;
    let Scratch {
        geometry: g,
        kappa,
        divergence_kappa: total,
        rate,
        ..
    } = s;
    total.par_iter_mut().for_each(|k| *k = 0.0);
    let mut report = SolveReport::default();
    loop {
        rate.par_iter_mut()
            .zip(kappa.par_iter_mut())
            .enumerate()
            .for_each(|(i, (r, k))| {
                *r = clamped_rate(c, i, density_rate(c, g, v, i));
                *k = *r * g.particles[i].factor / c.gradient_scale;
            });
        report.error = scale * mean_compression(rate);
        let converged = report.error <= settings.divergence_tolerance
            && report.iterations >= MIN_DIVERGENCE_ITERATIONS;
        if converged || report.iterations >= settings.max_iterations {
            return report;
        }
        correct_velocities(c, g, kappa, v, Some((total, kappa)));
        report.iterations += 1;
    }
}

/// Only compression is corrected (a signed Jacobi iteration amplifies alternating errors), and
/// not at all at a free surface, which may expand (as SPlisHSPlasH), nor where the density is
/// below rest, which may compress back: a surface particle next to a wall has a full
/// neighbourhood with the wall's samples, and correcting its fall would fling it up the wall.
fn clamped_rate(c: &SolverInputs, i: usize, rate: f32) -> f32 {
    let walls = c.boundary.as_ref().map_or(0, |b| b.lists.of(i).len());
    let surface = c.lists.of(i).len() + walls < c.surface_neighbours;
    if surface || c.densities[i] < c.rest_density {
        0.0
    } else {
        rate.max(0.0)
    }
}

/// How long a step is, against its stable length and the last step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepLength {
    /// This step, s.
    pub dt: f32,
    /// `dt` over the longest stable step, at most 1.
    pub share: f32,
    /// The last step, s (0 before the first).
    pub last_dt: f32,
}

/// Corrects the predicted velocities `v` so that the positions `x + v dt` have rest density to
/// `settings.density_tolerance` (a step `share` of its stable length removes only that share of
/// the compression it starts with: removing all of it in a sliver of a step would take a
/// velocity of `error · d / dt`), starting from the density-solve pressures `warm` (Pa) of the
/// last step, which took `last_dt` seconds (0 for none), and replacing them with this step's;
/// writes the pressure that acted over the step (Pa: this solve's and the divergence solve's
/// impulse over `dt`) into `pressures`. Iterations only add
/// pressure, where the particle would still be compressed.
pub(crate) fn density_solve(
    c: &SolverInputs,
    settings: &Dfsph,
    step: StepLength,
    s: &mut Scratch,
    v: &mut [Vec3],
    warm: &mut [f32],
    pressures: &mut [f32],
) -> SolveReport {
    let StepLength { dt, share, last_dt } = step;
    let rho0 = c.rest_density;
    // The pressure that corrected the last step's compression scales as 1/Δt² (SPlisHSPlasH
    // carries p Δt²/ρ² over); only particles that would be compressed without it start from it.
    let warm_share = WARM_START * (last_dt / dt).powi(2).min(WARM_GROWTH);
    let Scratch {
        geometry: g,
        beta,
        kappa,
        increment,
        rate,
        ..
    } = s;
    beta.par_iter_mut()
        .zip(kappa.par_iter_mut())
        .enumerate()
        .for_each(|(i, (beta, k))| {
            let rho = c.densities[i];
            let compressed = rho + dt * density_rate(c, g, v, i) > rho0;
            *beta = if compressed {
                warm_share * warm[i].max(0.0) / (rho * rho)
            } else {
                0.0
            };
            *k = dt * *beta;
        });
    correct_velocities(c, g, kappa, v, None);
    let gain = rho0 / (dt * dt * c.gradient_scale);
    let mut report = SolveReport::default();
    loop {
        rate.par_iter_mut()
            .zip(kappa.par_iter_mut().zip(increment.par_iter_mut()))
            .enumerate()
            .for_each(|(i, (e, (k, inc)))| {
                let rho = c.densities[i];
                let kept = (1.0 - share) * (rho / rho0 - 1.0).max(0.0);
                *e = (rho + dt * density_rate(c, g, v, i)) / rho0 - 1.0 - kept;
                *inc = gain * e.max(0.0) * g.particles[i].factor;
                *k = dt * *inc;
            });
        report.error = mean_compression(rate);
        let converged = report.error <= settings.density_tolerance
            && report.iterations >= MIN_DENSITY_ITERATIONS;
        if converged || report.iterations >= settings.max_iterations {
            break;
        }
        correct_velocities(c, g, kappa, v, Some((beta, increment)));
        report.iterations += 1;
    }
    pressures
        .par_iter_mut()
        .zip(warm.par_iter_mut())
        .enumerate()
        .for_each(|(i, (p, w))| {
            let rho2 = c.densities[i] * c.densities[i];
            *w = s.beta[i] * rho2;
            *p = (s.beta[i] + s.divergence_kappa[i] / dt) * rho2;
        });
    report
}
