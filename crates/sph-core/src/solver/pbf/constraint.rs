//! The density constraint of Position Based Fluids (Macklin & Müller 2013, section 3):
//! `C_i = ρ_i/ρ₀ − 1` with `ρ_i = m Σ_j W_ij + Σ_b Ψ_b W_ib` (the walls' boundary particles of
//! Akinci et al. 2012 count toward the density but do not move), its multipliers `λ_i` (eq. 11),
//! the position corrections `Δp_i` with the tensile correction `s_corr` (eqs. 12–14), and the
//! collisions inside the iterations. Every pass is a gather that writes only its own particle's
//! slot, so the result does not depend on the thread count.

use super::Pbf;
use crate::boundary::{Boundary, BoundaryView};
use crate::fluid::Resolution;
use crate::kernel::{DensityKernel, PairKernel, Spiky, WithKernel};
use crate::math::{LANES, Pose, Vec3, Vec3x8};
use crate::neighbour::NeighbourLists;
use crate::solver::dfsph::SolveReport;
use crate::solver::passes::deterministic_sum;
use rayon::prelude::*;
use wide::f32x8;

/// Per-particle arrays of the solve, reused between steps.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    /// The predicted positions `x*` in storage order, m, before the particles are sorted by them.
    pub predicted: Vec<Vec3>,
    /// The positions at the step's start in this step's (sorted) order, m.
    pub start: Vec<Vec3>,
    /// This iteration's multipliers `λ_i`, m².
    pub lambda: Vec<f32>,
    /// The multipliers summed over the step's iterations, m²: the pressure they stand for is
    /// `−ρ₀ Σλ/Δt²`.
    pub lambda_sum: Vec<f32>,
    /// The positions after this iteration's correction and collisions, m (the velocity passes
    /// reuse it).
    pub corrected: Vec<Vec3>,
    /// What the `λ` pass found that the `Δp` pass reads at the same positions: each pair
    /// block's spiky gradients and tensile terms, in chunks of [`CHUNK`] particles, and each
    /// particle's `Σ_b Ψ_b ∇W_ib` (kg/m⁴).
    pairs: Vec<Vec<PairBlock>>,
    walls_gradient: Vec<Vec3>,
    /// Whether the last iteration's projection moved each particle, and the positions after
    /// parting the particles it brought together.
    pub touched: Vec<bool>,
    pub candidates: Vec<u32>,
    pub parted: Vec<Vec3>,
    /// Vorticity `ω_i = ∇ × v`, 1/s.
    pub vorticity: Vec<Vec3>,
}

impl Scratch {
    pub fn resize(&mut self, n: usize) {
        for v in [&mut self.lambda, &mut self.lambda_sum] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.corrected.resize(n, Vec3::ZERO);
        self.walls_gradient.resize(n, Vec3::ZERO);
        self.pairs.resize_with(n.div_ceil(CHUNK), Vec::new);
        self.vorticity.resize(n, Vec3::ZERO);
        self.touched.clear();
        self.touched.resize(n, false);
        self.parted.resize(n, Vec3::ZERO);
    }
}

/// Particles per parallel task of the pair passes, whose cached pairs lie in one vector.
const CHUNK: usize = 256;

/// Eight pairs' spiky gradients `∇W_ij` (1/m⁴) and tensile terms `s_corr` (m², eq. 13).
#[derive(Clone, Copy, Debug)]
struct PairBlock {
    gradient: Vec3x8,
    tensile: f32x8,
}

/// The colliders at the end of the step, as the iterations project onto them.
#[derive(Clone, Copy)]
pub(crate) struct Colliders<'a> {
    pub boundary: &'a Boundary,
    pub poses: &'a [Pose],
    /// How far a particle's centre stays off a wall, m.
    pub radius: f32,
    /// How far a contact is looked for, m (the support radius).
    pub search: f32,
}

/// The step's sorted state as PBF's passes see it (SI units). The lists were built at the
/// predicted positions and serve every iteration, as in the paper.
pub(crate) struct View<'a> {
    pub lists: &'a NeighbourLists,
    /// The particles' ids in this step's order.
    pub ids: &'a [u32],
    pub kernel: DensityKernel,
    pub resolution: &'a Resolution,
    pub walls: Option<BoundaryView<'a>>,
    pub colliders: Colliders<'a>,
    /// The predicted positions `x*`, corrected by each iteration.
    pub positions: &'a mut [Vec3],
    /// The velocities the step ends with.
    pub velocities: &'a mut [Vec3],
    /// `ρ_i` at the start of the last iteration (before its correction), kg/m³.
    pub densities: &'a mut [f32],
    /// `−ρ₀ Σλ/Δt²`, Pa.
    pub pressures: &'a mut [f32],
    pub scratch: &'a mut Scratch,
    /// How the iterations ended.
    pub report: &'a mut SolveReport,
}

/// The iterations of Algorithm 1's lines 8–19: `λ`, then `Δp` and the collisions, then the
/// positions, `settings.iterations` times; then the pressures the multipliers stand for.
pub(crate) fn solve(view: &mut View, settings: &Pbf, dt: f32) {
    view.scratch.resize(view.positions.len());
    let kernel = view.kernel;
    kernel.dispatch(Iterations { view, settings, dt });
    let rho0 = view.resolution.rest_density;
    let scale = -rho0 / (dt * dt);
    view.pressures
        .par_iter_mut()
        .zip(view.scratch.lambda_sum.par_iter())
        .for_each(|(p, &l)| *p = scale * l);
}

/// The constants every pass reads.
#[derive(Clone, Copy)]
struct Constants<K> {
    w: K,
    /// The constraint's gradients are the spiky kernel's, as the paper's: its gradient does not
    /// vanish at the centre, where the density kernel's would let two close particles' `λ`
    /// grow without bound while their push stays zero.
    spiky: Spiky,
    mass: f32,
    rho0: f32,
    /// The rest volume `m/ρ₀`, m³.
    volume: f32,
    /// `ε`, 1/m²: relaxation and compliance.
    epsilon: f32,
    /// `k` of `s_corr` in m² (in units of `1/Σ|∇C|²` of a full neighbourhood, softened with the
    /// compliance), 0 when off.
    tensile_k: f32,
    tensile_n: i32,
    /// `1/W(Δq)`, m³.
    inverse_w_dq: f32,
    unilateral: bool,
}

impl<K: PairKernel> Constants<K> {
    /// `ε` is the relaxation plus XPBD's compliance (Macklin, Müller & Chentanez 2016) over
    /// `Δt²`, as `(τ/Δt)²` of a full neighbourhood with `τ = h/c`: a compression a step did not
    /// make is corrected over `τ` rather than within one step, where PBF alone would turn it into
    /// a speed of `Δp/Δt`. The tensile correction, a multiplier of its own, softens alike (the
    /// resting tank stepped at 10⁻⁶ s gained 10⁴ MgH/2 in 20 steps).
    fn new(w: K, r: &Resolution, s: &Pbf, dt: f32) -> Self {
        let volume = r.mass / r.rest_density;
        let spiky = Spiky::new(r.support_radius);
        let full = volume * volume * lattice_gradient_squares(r.spacing, &spiky, r.support_radius);
        let dq = s.tensile_dq * r.support_radius;
        let softening = (r.support_radius / (s.speed_of_sound * dt)).powi(2);
        Self {
            w,
            spiky,
            mass: r.mass,
            rho0: r.rest_density,
            volume,
            epsilon: full * (s.relaxation + softening),
            tensile_k: s.tensile_k / (full * (1.0 + softening)),
            tensile_n: s.tensile_n as i32,
            inverse_w_dq: 1.0 / w.value_r2(dq * dq),
            unilateral: s.unilateral,
        }
    }
}

/// `Σ_j |∇W(x_j)|²` over the sites of a simple cubic lattice of spacing `d` within the support
/// `h` (m), 1/m⁸: `Σ_k |∇_k C_i|²` of a full neighbourhood at rest, divided by `(m/ρ₀)²`.
fn lattice_gradient_squares(d: f32, w: &Spiky, h: f32) -> f32 {
    let sum: f64 = crate::fluid::lattice_cube((h / d).ceil() as i32)
        .map(|[i, j, k]| {
            let x = Vec3::new(i as f32, j as f32, k as f32) * d;
            f64::from(w.gradient_r2(x, x.length_squared()).length_squared())
        })
        .sum();
    sum as f32
}

struct Iterations<'v, 'a> {
    view: &'v mut View<'a>,
    settings: &'v Pbf,
    dt: f32,
}

impl WithKernel for Iterations<'_, '_> {
    type Output = ();

    fn run<K: PairKernel>(self, w: K) {
        let view = self.view;
        let c = Constants::new(w, view.resolution, self.settings, self.dt);
        let mut report = SolveReport::default();
        let iterations = self.settings.iterations;
        for k in 1..=iterations {
            multipliers(view, &c);
            correct_and_collide(view, &c, k == iterations);
            report.iterations += 1;
        }
        let total = deterministic_sum(view.densities, |&r| f64::from((r / c.rho0 - 1.0).max(0.0)));
        report.error = (total / view.densities.len().max(1) as f64) as f32;
        part_projected(view);
        *view.report = report;
    }
}

/// `ρ_i` and `λ_i = −C_i/(Σ_k |∇_k C_i|² + ε)` (eqs. 2, 8–11) at the current positions, with
/// `∇_i C_i = (1/ρ₀)(Σ_j m ∇W_ij + Σ_b Ψ_b ∇W_ib)` and `∇_j C_i = −(m/ρ₀) ∇W_ij`; adds `λ` to
/// the step's sum, and keeps the gradients and tensile terms for [`correct_and_collide`] (a
/// third of the step when it found them again).
fn multipliers<K: PairKernel>(view: &mut View, c: &Constants<K>) {
    let (lists, x, walls) = (view.lists, &*view.positions, view.walls);
    let s = &mut *view.scratch;
    view.densities
        .par_chunks_mut(CHUNK)
        .zip(s.lambda.par_chunks_mut(CHUNK))
        .zip(s.lambda_sum.par_chunks_mut(CHUNK))
        .zip(s.walls_gradient.par_chunks_mut(CHUNK))
        .zip(s.pairs.par_iter_mut())
        .enumerate()
        .for_each(|(chunk, ((((rho, lambda), sum), walls_gradient), pairs))| {
            pairs.clear();
            for k in 0..rho.len() {
                let i = chunk * CHUNK + k;
                let (kernel_sum, gradient, squares) = fluid_sums(lists, x, i, c, pairs);
                let (walls_density, walls_sum) =
                    walls.map_or((0.0, Vec3::ZERO), |b| walls_sums(&b, x[i], i, c));
                let density = c.mass * kernel_sum + walls_density;
                let gradient = c.mass * gradient + walls_sum;
                (rho[k], walls_gradient[k]) = (density, walls_sum);
                lambda[k] = multiplier(c, density, gradient, squares);
                sum[k] += lambda[k];
            }
        });
}

/// Over the fluid neighbours of sorted particle `i`: `Σ_j W_ij` (with `W(0)` of its own),
/// `Σ_j ∇W_ij` and `Σ_j |∇W_ij|²` (spiky); each block's gradients and tensile terms go to
/// `pairs`.
#[inline(always)]
fn fluid_sums<K: PairKernel>(
    lists: &NeighbourLists,
    x: &[Vec3],
    i: usize,
    c: &Constants<K>,
    pairs: &mut Vec<PairBlock>,
) -> (f32, Vec3, f32) {
    let own = Vec3x8::splat(x[i]);
    let (k, inverse_w_dq) = (f32x8::splat(-c.tensile_k), f32x8::splat(c.inverse_w_dq));
    let (mut values, mut gradients, mut squares) =
        (f32x8::ZERO, Vec3x8::splat(Vec3::ZERO), f32x8::ZERO);
    for js in lists.blocks_of(i) {
        let r = own - Vec3x8::gather(x, js);
        let r2 = r.length_squared();
        let w = c.w.value_lanes(r2);
        values += w;
        let gradient = c.spiky.gradient_lanes(r, r2.sqrt());
        gradients += gradient;
        squares += gradient.length_squared();
        let tensile = if c.tensile_k > 0.0 {
            k * power(w * inverse_w_dq, c.tensile_n)
        } else {
            f32x8::ZERO
        };
        pairs.push(PairBlock { gradient, tensile });
    }
    // The last block is padded with the particle itself: its lanes add W(0) each.
    let padding = lists.of(i).len().next_multiple_of(LANES) - lists.of(i).len();
    let w0 = c.w.value_r2(0.0);
    let kernel_sum = values.reduce_add() + (1.0 - padding as f32) * w0;
    (kernel_sum, gradients.reduce_add(), squares.reduce_add())
}

/// The walls' `Σ_b Ψ_b W_ib` (kg/m³) and `Σ_b Ψ_b ∇W_ib` (spiky, kg/m⁴) at `xi`, the position
/// of sorted particle `i`.
#[inline(always)]
fn walls_sums<K: PairKernel>(
    b: &BoundaryView,
    xi: Vec3,
    i: usize,
    c: &Constants<K>,
) -> (f32, Vec3) {
    let own = Vec3x8::splat(xi);
    let (mut density, mut gradient) = (f32x8::ZERO, Vec3x8::splat(Vec3::ZERO));
    for (samples, psi) in b.blocks_near(i) {
        let r = own - samples;
        let r2 = r.length_squared();
        density += psi * c.w.value_lanes(r2);
        gradient += c.spiky.gradient_lanes(r, r2.sqrt()) * psi;
    }
    (density.reduce_add(), gradient.reduce_add())
}

/// `λ_i` of a particle of density `ρ_i` whose `Σ_j m ∇W_ij + Σ_b Ψ_b ∇W_ib` is `gradient` and
/// `Σ_j |∇W_ij|²` is `squares`.
#[inline(always)]
fn multiplier<K: PairKernel>(c: &Constants<K>, density: f32, gradient: Vec3, squares: f32) -> f32 {
    let mut constraint = density / c.rho0 - 1.0;
    if c.unilateral {
        constraint = constraint.max(0.0);
    }
    let denominator = gradient.length_squared() / (c.rho0 * c.rho0) + c.volume * c.volume * squares;
    if denominator + c.epsilon > 0.0 {
        -constraint / (denominator + c.epsilon)
    } else {
        0.0
    }
}

/// `Δp_i = (1/ρ₀)(Σ_j m (λ_i + λ_j + s_corr) ∇W_ij + Σ_b Ψ_b λ_i ∇W_ib)` (eqs. 12 and 14), from
/// the gradients and tensile terms [`multipliers`] kept, then `x*_i + Δp_i` moved out of the
/// colliders ([`collide`]) into `corrected`, which becomes the positions once every particle's
/// correction has read them.
fn correct_and_collide<K: PairKernel>(view: &mut View, c: &Constants<K>, last: bool) {
    let (lists, x, colliders, walls) = (view.lists, &*view.positions, view.colliders, view.walls);
    let s = &mut *view.scratch;
    let (lambda, walls_gradient) = (&s.lambda, &s.walls_gradient);
    s.corrected
        .par_chunks_mut(CHUNK)
        .zip(s.touched.par_chunks_mut(CHUNK))
        .zip(s.pairs.par_iter())
        .enumerate()
        .for_each(|(chunk, ((corrected, touched), pairs))| {
            let mut pairs = pairs.iter();
            for (k, (out, touched)) in corrected.iter_mut().zip(touched).enumerate() {
                let i = chunk * CHUNK + k;
                let li = lambda[i];
                let mut sum = Vec3x8::splat(Vec3::ZERO);
                for (js, pair) in lists.blocks_of(i).zip(&mut pairs) {
                    let weight = f32x8::splat(li) + f32x8::from(js.map(|j| lambda[j as usize]));
                    sum += pair.gradient * (weight + pair.tensile);
                }
                *out = x[i] + (c.volume * sum.reduce_add() + li / c.rho0 * walls_gradient[i]);
                let near = walls.is_none_or(|b| !b.lists.of(i).is_empty());
                collide(&colliders, last || near, near, out, touched);
            }
        });
    view.positions.copy_from_slice(&s.corrected);
}

/// The collision response of Algorithm 1 (lines 13 and 17): a particle the correction carried
/// into a collider is projected back out, if `test`. Before the last iteration only the
/// particles with a boundary sample within the support radius (`near`; every particle without
/// boundary particles) are tested: the others began the iterations a support radius off every
/// wall. The last iteration tests them all. Testing only in the last iteration saved a sixth of
/// the glass's step but let the 1/60 s dam break's corner fling a particle at 30 m/s.
#[inline]
fn collide(colliders: &Colliders, test: bool, near: bool, x: &mut Vec3, touched: &mut bool) {
    // A non-finite position is left for the commit to refuse: projected, it would come back
    // finite and wrong (a NaN landed on the tank's centre).
    if test && x.is_finite() {
        let moved =
            colliders
                .boundary
                .project(colliders.poses, colliders.radius, colliders.search, x);
        // A particle already resting on the contact point is not moved by the projection, but
        // what lands on it must part from it too.
        *touched = moved || near;
    }
}

/// `qⁿ` in every lane, by squaring.
#[inline(always)]
fn power(q: f32x8, n: i32) -> f32x8 {
    let (mut result, mut base, mut n) = (f32x8::ONE, q, n);
    while n > 0 {
        if n & 1 == 1 {
            result *= base;
        }
        base *= base;
        n >>= 1;
    }
    result
}

/// The particles the last projection brought together are parted as after any projection
/// ([`crate::boundary::part`]): at a corner every point of the contact region goes to the one
/// corner point, and two particles at one point have no gradient to part them (the 1/60 s dam
/// break put two on one point in its seventh frame). Every particle near a wall takes part, not
/// only those the projection moved; two at exactly one point part even when their lists do not
/// hold each other ([`crate::boundary::part_coincident`]).
fn part_projected(view: &mut View) {
    if view.colliders.boundary.is_empty() {
        return;
    }
    let s = &mut *view.scratch;
    let distance = crate::boundary::PARTING * view.resolution.spacing;
    s.candidates.clear();
    s.candidates
        .extend((0..s.touched.len() as u32).filter(|&i| s.touched[i as usize]));
    crate::boundary::part_coincident(view.ids, &s.candidates, distance, view.positions);
    crate::boundary::part(
        view.lists,
        view.ids,
        &s.touched,
        distance,
        view.positions,
        &mut s.parted,
    );
    view.positions.copy_from_slice(&s.parted);
}
