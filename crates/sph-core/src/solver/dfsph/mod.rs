//! Divergence-Free SPH (Bender & Koschier, *Divergence-free smoothed particle hydrodynamics*,
//! SCA 2015; *Divergence-free SPH for incompressible and viscous fluids*, TVCG 2017): its
//! settings, its step (Algorithm 1) and step control here, its two solves in `solves.rs`.

mod solves;

pub(crate) use solves::Scratch;
pub use solves::SolveReport;

use super::{Clock, LastStep, Parts, Stages};
use crate::error::Result;
use crate::timestep::{SHORTEST_CONTROL_SHARE, TimeStepLimit};
use serde::{Deserialize, Serialize};
use solves::{SolverInputs, StepLength};

/// An incompressible pressure solver: per step, a divergence-free solve on the velocities and a
/// constant-density solve on the predicted positions, each iterated until its mean error is
/// within tolerance. Time steps follow the velocity-only CFL limit (no speed of sound).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dfsph {
    /// Largest mean compression `ρ*/ρ₀ − 1` the density solve leaves, dimensionless:
    /// 1e-4 (0.01 %) by default, as SPlisHSPlasH.
    pub density_tolerance: f32,
    /// Largest mean divergence error `Δt (Dρ/Dt)/ρ₀` the divergence solve leaves,
    /// dimensionless: 1e-3 (0.1 %) by default, as SPlisHSPlasH.
    pub divergence_tolerance: f32,
    /// The most iterations of each solve per step; a solve that reaches it reports its error.
    #[serde(deserialize_with = "max_iterations")]
    pub max_iterations: u32,
    /// Whether to run the divergence-free solve (it keeps the density solve's work small).
    pub divergence: bool,
}

fn max_iterations<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    crate::problems::whole_number(d, "pressure.max_iterations")
}

impl Default for Dfsph {
    fn default() -> Self {
        Self {
            density_tolerance: 1e-4,
            divergence_tolerance: 1e-3,
            max_iterations: 100,
            divergence: true,
        }
    }
}

/// One step, as Algorithm 1 of Bender & Koschier (2017): neighbours → densities and factors →
/// divergence solve → non-pressure accelerations → time step → predicted velocities → density
/// solve → positions; then the colliders and the commit.
pub(crate) fn step(sim: &mut impl Stages, settings: &Dfsph, clock: Clock) -> Result<()> {
    let last = sim.last_step();
    sim.find_neighbours();
    sim.sum_densities();
    compute_factors(&mut sim.parts());
    make_divergence_free(&mut sim.parts(), settings, &last);
    sim.accelerations(None);
    let stable = sim.stable_dt();
    let plan = sim.time_step(clock, step_control(settings, &last, stable))?;
    let share = (plan.dt / stable).min(1.0);
    sim.predict_velocities(plan.dt);
    let length = StepLength {
        dt: plan.dt,
        share,
        last_dt: last.dt,
    };
    correct_density_error(&mut sim.parts(), settings, length);
    sim.advance_positions(plan.dt);
    sim.enforce_boundary(plan.dt);
    sim.commit(plan)
}

/// The solves' inputs from the step's sorted state.
fn inputs<'a>(p: &Parts<'a>) -> SolverInputs<'a> {
    SolverInputs::new(
        p.lists,
        p.positions,
        p.densities,
        p.kernels,
        p.resolution,
        p.walls,
    )
}

/// The warm start brought into this step's order, and the factors `α_i` with the gradients
/// the solves reuse.
fn compute_factors(p: &mut Parts) {
    crate::neighbour::permute(p.order, p.stored_warm_start, p.warm_start);
    p.dfsph.resize(p.positions.len());
    let c = inputs(p);
    solves::factors(&c, &mut p.dfsph.geometry);
}

/// The divergence solve on the velocities, measured over the last step's length (the first
/// step assumes `time.max_dt`).
fn make_divergence_free(p: &mut Parts, settings: &Dfsph, last: &LastStep) {
    p.dfsph.divergence_report = if settings.divergence {
        let dt = if last.dt > 0.0 { last.dt } else { last.max_dt };
        let c = inputs(p);
        solves::divergence_solve(&c, settings, dt, p.dfsph, p.velocities)
    } else {
        SolveReport::default()
    };
}

/// The density solve on the predicted velocities.
fn correct_density_error(p: &mut Parts, settings: &Dfsph, length: StepLength) {
    let c = inputs(p);
    p.dfsph.density_report = solves::density_solve(
        &c,
        settings,
        length,
        p.dfsph,
        p.predicted,
        p.warm_start,
        p.pressures,
    );
}

/// DFSPH's step control. The compression a step makes grows as `g Δt²`, and the solve
/// removes it only where its iterations reach:
/// - the first step is the shortest a control may ask for, a sixteenth of the stable one
///   (`stable`, s), so it makes 1/256 of a full step's compression and a column at rest
///   builds its pressure over a few short steps instead of in one solve that runs out of
///   iterations (Martin & Moyce's column at a/d = 24 in a 3D tank: the first full step left
///   the bottom corner 42–60 % compressed and threw particles at 3 m/s, twice the free-fall
///   speed, and the surge front ran 157 % ahead at a/d = 36);
/// - a solve that ran out of iterations left compression behind: the next step is halved;
/// - a step cut short to land on a target (or fixed by the caller) tested no longer one, and
///   a solve that needed more than half its iterations (and more than the least it always
///   runs) would run out after a longer step: the step holds at what was allowed (a cut step
///   once let the next one jump to the full stable step, which crushed the column in 5 ms
///   samples as it had from rest);
/// - otherwise it may grow, by at most half.
fn step_control(settings: &Dfsph, last: &LastStep, stable: f32) -> Option<f32> {
    let cut = matches!(last.limit, TimeStepLimit::Remaining | TimeStepLimit::Fixed);
    let heavy = last.pressure_iterations > solves::MIN_DENSITY_ITERATIONS
        && 2 * last.pressure_iterations > settings.max_iterations;
    let allowed = last.allowed.max(last.dt);
    if last.dt <= 0.0 {
        Some(stable * SHORTEST_CONTROL_SHARE)
    } else if last.pressure_iterations >= settings.max_iterations {
        Some(0.5 * last.dt)
    } else if cut || heavy {
        Some(allowed)
    } else {
        Some(1.5 * allowed)
    }
}
