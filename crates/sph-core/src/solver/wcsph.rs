//! Weakly compressible SPH, the loop of Müller, Charypar & Gross (SCA 2003, section 3) with a
//! state equation for pressure: theirs (the ideal gas) or Tait's (Becker & Teschner, SCA 2007).

use super::{Clock, Stages};
use crate::error::Result;
use crate::state_equation::PressureForce;

/// One step: neighbours → densities → state equation → accelerations → time step →
/// symplectic Euler → colliders → commit.
pub(crate) fn step(sim: &mut impl Stages, force: PressureForce, clock: Clock) -> Result<()> {
    sim.find_neighbours();
    sim.sum_densities();
    sim.apply_state_equation();
    sim.accelerations(Some(force));
    let plan = sim.time_step(clock, None)?;
    sim.symplectic_euler(plan.dt);
    sim.enforce_boundary(plan.dt);
    sim.commit(plan)
}
