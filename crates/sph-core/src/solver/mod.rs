//! The pressure solvers, one file each: a solver's `step` reads as its paper, made of the shared
//! `Stages` the simulation provides and its own. Adding a solver is a file here and an arm of
//! [`PressureModel`] (and of `step`, which the compiler then asks for).
//!
//! - `wcsph`: the state equations' loop (Müller et al. 2003; Becker & Teschner 2007).
//! - `dfsph`: Divergence-Free SPH (Bender & Koschier 2017), its settings, solves and step
//!   control.
//! - `pbf`: Position Based Fluids (Macklin & Müller 2013), its settings, constraint and
//!   velocity passes.
//!
//! [`passes`] are the per-particle loops the stages run, public so that benchmarks can time
//! each one.

pub(crate) mod dfsph;
pub mod passes;
pub(crate) mod pbf;
mod wcsph;

use crate::boundary::BoundaryView;
use crate::error::Result;
use crate::fluid::Resolution;
use crate::kernel::Kernels;
use crate::math::Vec3;
use crate::neighbour::NeighbourLists;
use crate::problems::Problems;
use crate::state_equation::{Muller2003, PressureForce, Tait};
use crate::timestep::TimeStepLimit;
use dfsph::Dfsph;
pub use pbf::{MAX_PBF_CFL, Pbf};
use serde::{Deserialize, Serialize};

/// One step of the scene's solver.
pub(crate) fn step(
    model: &PressureModel,
    force: PressureForce,
    sim: &mut impl Stages,
    clock: Clock,
) -> Result<()> {
    match model {
        PressureModel::Muller2003(_) | PressureModel::Tait(_) => wcsph::step(sim, force, clock),
        PressureModel::Dfsph(settings) => dfsph::step(sim, settings, clock),
        PressureModel::Pbf(settings) => pbf::step(sim, settings, clock),
    }
}

/// How a step's length is chosen.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Clock {
    /// The caller's step (s), checked against the stability limits.
    Fixed(f32),
    /// The longest stable step toward the target time (s), ending exactly on it when it is
    /// that close (never, for an infinite target).
    Until(f64),
}

/// The step a solver takes: its length (s), the time it ends at (s) and what set it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepPlan {
    pub dt: f32,
    pub end: f64,
    pub limit: TimeStepLimit,
    /// The step the limits and the solver's control allowed, s: `dt` unless the step was cut
    /// short to land on its target.
    pub allowed: f32,
}

/// What the last step left for the next one to read.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LastStep {
    /// Its length, s (0 before the first step).
    pub dt: f32,
    /// The step its limits and control allowed, s ([`crate::Diagnostics::allowed_dt`]).
    pub allowed: f32,
    /// What set it.
    pub limit: TimeStepLimit,
    /// DFSPH's density-solve iterations in it.
    pub pressure_iterations: u32,
    /// `time.max_dt`, s: the step to assume before the first.
    pub max_dt: f32,
}

/// The stages every solver's step is made of, as the simulation provides them. Each works on
/// the step's workspace (particles sorted by cell); nothing the caller sees changes before
/// [`Stages::commit`], so a step that fails leaves the simulation as it was.
pub(crate) trait Stages {
    /// What the last step left.
    fn last_step(&self) -> LastStep;
    /// Neighbours: sorts the particles by cell, lists each one's neighbours (summing their
    /// kernel values as it goes) and the boundary samples near it.
    fn find_neighbours(&mut self);
    /// `ρ_i = m Σ_j W_ij + Σ_b Ψ_b W_ib`, from the kernel sums the lists left.
    fn sum_densities(&mut self);
    /// `p_i` from `ρ_i` by the scene's state equation.
    fn apply_state_equation(&mut self);
    /// The accelerations of every term the scene turns on (gravity, viscosity, surface
    /// tension, interaction), and of pressure with `pressure`'s discretisation if given.
    fn accelerations(&mut self, pressure: Option<PressureForce>);
    /// The step's length by `clock` and the stability limits, and `control` (s), a solver's own
    /// limit on an adaptive step.
    fn time_step(&mut self, clock: Clock, control: Option<f32>) -> Result<StepPlan>;
    /// The longest stable step at the state now, s.
    fn stable_dt(&self) -> f32;
    /// Symplectic Euler: `v' = v + a Δt`, then `x' = x + v' Δt`.
    fn symplectic_euler(&mut self, dt: f32);
    /// `v* = v + a Δt`, the velocities a solver corrects before the positions move.
    fn predict_velocities(&mut self, dt: f32);
    /// `x' = x + v* Δt` with the corrected velocities.
    fn advance_positions(&mut self, dt: f32);
    /// The colliders move on by `dt`; particles are projected out of them and parted.
    fn enforce_boundary(&mut self, dt: f32);
    /// Checks the new state is finite and makes it the simulation's.
    fn commit(&mut self, plan: StepPlan) -> Result<()>;
    /// The workspace as a solver's own stages read and write it.
    fn parts(&mut self) -> Parts<'_>;
    /// PBF: the external accelerations (gravity, interaction) at the step's start, for the
    /// limits and the prediction; no neighbour term.
    fn external_accelerations(&mut self);
    /// PBF: moves the colliders on by `dt`; `v* = v + a Δt`, `x* = x + v* Δt` projected out of
    /// the colliders; sorts the particles by `x*` and lists their neighbours and boundary
    /// samples there.
    fn predict_and_find_neighbours(&mut self, dt: f32);
    /// The workspace as PBF's passes read and write it.
    fn pbf_view(&mut self) -> pbf::View<'_>;
}

/// The sorted state of a step as a solver's own stages see it (SI units).
pub(crate) struct Parts<'a> {
    /// The cell order: sorted particle `k` is stored particle `order[k]`.
    pub order: &'a [u32],
    pub lists: &'a NeighbourLists,
    pub positions: &'a [Vec3],
    pub densities: &'a [f32],
    pub kernels: &'a Kernels,
    pub resolution: &'a Resolution,
    pub walls: Option<BoundaryView<'a>>,
    /// Velocities at the step's start.
    pub velocities: &'a mut [Vec3],
    /// Predicted velocities ([`Stages::predict_velocities`]).
    pub predicted: &'a mut [Vec3],
    /// Pressures of this step.
    pub pressures: &'a mut [f32],
    /// DFSPH: the last step's density-solve pressures in storage order, and in this step's
    /// order (this step's after its solve); its solver arrays.
    pub stored_warm_start: &'a [f32],
    pub warm_start: &'a mut Vec<f32>,
    pub dfsph: &'a mut dfsph::Scratch,
}

/// How pressure is found; chosen per scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum PressureModel {
    /// The paper's ideal-gas state equation `p = k(ρ − ρ₀)`: soft and fast.
    Muller2003(Muller2003),
    /// Tait's weakly compressible equation `p = B((ρ/ρ₀)^γ − 1)`: nearly incompressible water.
    Tait(Tait),
    /// Divergence-free SPH: pressure solved so that density stays at `ρ₀` and velocity
    /// divergence-free, to user tolerances.
    Dfsph(Dfsph),
    /// Position Based Fluids: positions projected onto constant density in a few iterations
    /// per step, stable at steps that carry a particle past its diameter (real time).
    Pbf(Pbf),
}

impl Default for PressureModel {
    fn default() -> Self {
        Self::Muller2003(Muller2003::default())
    }
}

impl PressureModel {
    /// Pressure in Pa at density `rho` for rest density `rho0` (kg/m³) by the state equation;
    /// `None` for DFSPH and PBF, which solve for pressure instead.
    #[inline]
    pub fn pressure(&self, rho: f32, rho0: f32) -> Option<f32> {
        match self {
            Self::Muller2003(m) => Some(m.pressure(rho, rho0)),
            Self::Tait(t) => Some(t.pressure(rho, rho0)),
            Self::Dfsph(_) | Self::Pbf(_) => None,
        }
    }

    /// The energy compression to `rho` stores per kilogram by the state equation, J/kg: what a
    /// conservative pressure force trades with kinetic energy. `None` for DFSPH and PBF, whose
    /// remaining compression is solver error, not stored energy.
    pub fn internal_energy(&self, rho: f32, rho0: f32) -> Option<f64> {
        let (rho, rho0) = (f64::from(rho), f64::from(rho0));
        match self {
            Self::Muller2003(m) => Some(m.internal_energy(rho, rho0)),
            Self::Tait(t) => Some(t.internal_energy(rho, rho0)),
            Self::Dfsph(_) | Self::Pbf(_) => None,
        }
    }

    /// The speed of sound in m/s, for the acoustic time-step limit; `None` for DFSPH and PBF,
    /// whose steps follow the velocity-only CFL limit.
    pub fn speed_of_sound(&self) -> Option<f32> {
        match self {
            Self::Muller2003(m) => Some(m.speed_of_sound()),
            Self::Tait(t) => Some(t.speed_of_sound),
            Self::Dfsph(_) | Self::Pbf(_) => None,
        }
    }

    /// Whether pressure comes from a state equation (Müller's gas, Tait) rather than a solve.
    pub fn has_state_equation(&self) -> bool {
        matches!(self, Self::Muller2003(_) | Self::Tait(_))
    }

    /// The PBF settings, if this is PBF.
    pub fn pbf(&self) -> Option<&Pbf> {
        match self {
            Self::Pbf(s) => Some(s),
            _ => None,
        }
    }

    /// The DFSPH settings, if this is DFSPH.
    pub fn dfsph(&self) -> Option<&Dfsph> {
        match self {
            Self::Dfsph(d) => Some(d),
            _ => None,
        }
    }

    pub(crate) fn validate(&self, p: &mut Problems) {
        match self {
            Self::Muller2003(m) => p.positive("pressure.stiffness", m.stiffness),
            Self::Tait(t) => {
                p.positive("pressure.speed_of_sound", t.speed_of_sound);
                p.in_range("pressure.gamma", t.gamma, 1.0, 15.0);
            }
            Self::Dfsph(d) => {
                p.in_range("pressure.density_tolerance", d.density_tolerance, 1e-7, 0.1);
                p.in_range(
                    "pressure.divergence_tolerance",
                    d.divergence_tolerance,
                    1e-7,
                    0.1,
                );
                p.in_range("pressure.max_iterations", d.max_iterations as f32, 1.0, 1e4);
            }
            Self::Pbf(s) => s.validate(p),
        }
    }
}
