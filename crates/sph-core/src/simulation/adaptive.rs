//! Adaptive stepping: [`Simulation::step`] and the `advance` calls, and the choice of each
//! step's length from the stability limits. The step itself is the solver's (`crate::solver`).

use super::Simulation;
use crate::error::{Result, SphError};
use crate::problems::{show, show64};
use crate::solver::{self, Clock, StepPlan, passes};
use crate::timestep::{SHORTEST_CONTROL_SHARE, TimeStepLimit, tightest};

/// Steps shorter than this fraction of a limit are snapped onto the target time instead.
const SNAP: f64 = 1e-9;

/// How much longer than its limit a step toward a target may be, as a share of the limit,
/// rather than leave a sliver to a further step: 10⁻⁴, above an f32's rounding of a typed
/// `max_dt` such as 0.008333 for 1/120 s, far below what any stability limit resolves.
const STEP_SLACK: f64 = 1e-4;

impl Simulation {
    /// Advances by exactly `dt` seconds.
    ///
    /// A step more than `time.fixed_dt_tolerance` times beyond a stability limit is refused
    /// ([`SphError::UnstableTimeStep`], naming the limit and the largest stable step), and a step
    /// that produces non-finite values is undone ([`SphError::NonFinite`]); either way the
    /// simulation is left exactly as it was.
    pub fn step(&mut self, dt: f32) -> Result<&super::Diagnostics> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SphError::argument(
                "dt",
                format!("must be a finite number > 0 s, got {}", show(dt)),
            ));
        }
        self.solve_step(Clock::Fixed(dt))?;
        self.diagnostics.substeps = 1;
        Ok(&self.diagnostics)
    }

    /// Advances by `duration` seconds in substeps chosen from every stability limit that applies.
    pub fn advance(&mut self, duration: f64) -> Result<&super::Diagnostics> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SphError::argument(
                "duration",
                format!("must be a finite number ≥ 0 s, got {}", show64(duration)),
            ));
        }
        self.advance_to(self.time + duration)
    }

    /// Advances to simulated time `target` (s) in adaptive substeps. If a substep fails, the
    /// simulation stays at the end of the last good substep and the error is returned.
    pub fn advance_to(&mut self, target: f64) -> Result<&super::Diagnostics> {
        self.advance_to_while(target, || true)
    }

    /// [`Simulation::advance_to`], asking `keep_going` before every substep: when it answers
    /// false the simulation stops at the end of the last substep, short of `target` (an
    /// interactive caller's Ctrl-C). The substeps taken are the same as without it.
    pub fn advance_to_while(
        &mut self,
        target: f64,
        keep_going: impl FnMut() -> bool,
    ) -> Result<&super::Diagnostics> {
        if self.substeps_until(target, Clock::Until(target), keep_going)? {
            self.time = self.time.max(target);
            self.diagnostics.time = self.time;
        }
        Ok(&self.diagnostics)
    }

    /// Advances in whole adaptive substeps until simulated time reaches at least `target` (s),
    /// asking `keep_going` before each as [`Simulation::advance_to_while`] does. The last
    /// substep is not shortened to land on `target`, so a caller that only keeps pace with a
    /// clock (an interactive viewer's ticks of 1/60 s) takes no more substeps than the stability
    /// limits ask: ticks of 1/60 s with `max_dt` = 4 ms took five substeps each, landing on
    /// each tick, where four and a bit carry the same time.
    pub fn advance_past_while(
        &mut self,
        target: f64,
        keep_going: impl FnMut() -> bool,
    ) -> Result<&super::Diagnostics> {
        self.substeps_until(target, Clock::Until(f64::INFINITY), keep_going)?;
        Ok(&self.diagnostics)
    }

    /// Substeps timed by `clock` while `target` lies ahead and `keep_going` agrees; returns
    /// whether it reached `target` (false: `keep_going` stopped it).
    fn substeps_until(
        &mut self,
        target: f64,
        clock: Clock,
        mut keep_going: impl FnMut() -> bool,
    ) -> Result<bool> {
        if !(target.is_finite() && target >= self.time) {
            return Err(SphError::argument(
                "target",
                format!(
                    "must be finite and not before the current time {} s, got {}",
                    show64(self.time),
                    show64(target)
                ),
            ));
        }
        let max_substeps = self.scene.time.max_substeps;
        let mut substeps = 0u32;
        while target - self.time > SNAP * target.abs().max(1.0) {
            self.diagnostics.substeps = substeps;
            if !keep_going() {
                return Ok(false);
            }
            if substeps >= max_substeps {
                return Err(SphError::TooManySubsteps {
                    substeps,
                    time: self.time,
                    target,
                });
            }
            self.solve_step(clock)?;
            substeps += 1;
        }
        self.diagnostics.substeps = substeps;
        Ok(true)
    }

    /// One step of the scene's solver, run on a thread of rayon's pool: a step is some thirty
    /// parallel passes, and each one started from a thread outside the pool is queued for the
    /// pool and waited for by sleeping, while from inside it the pass is split among the
    /// workers directly (the 10.6k DFSPH dam break: 7–10 % less wall time on 2 threads). The
    /// results do not depend on where the step runs.
    fn solve_step(&mut self, clock: Clock) -> Result<()> {
        let (model, force) = (self.scene.pressure, self.scene.pressure_force);
        rayon::scope(|_| solver::step(&model, force, self, clock))
    }

    /// The step's length by `clock`: a fixed step checked against the limits, or the longest
    /// stable one toward the target, shortened by the solver's `control` (s) if it has one.
    pub(super) fn plan_step(&self, clock: Clock, control: Option<f32>) -> Result<StepPlan> {
        match clock {
            Clock::Fixed(dt) => {
                self.check_fixed_dt(dt)?;
                Ok(StepPlan {
                    dt,
                    end: self.time + dt as f64,
                    limit: TimeStepLimit::Fixed,
                    allowed: dt,
                })
            }
            Clock::Until(target) => {
                let (limit, dt, allowed) = self.adaptive_dt(target - self.time, control);
                let min_dt = self.scene.time.min_dt;
                if limit != TimeStepLimit::Remaining && dt < min_dt {
                    return Err(SphError::StepTooShort {
                        time: self.time,
                        dt,
                        limit,
                        min_dt,
                    });
                }
                let end = match limit {
                    TimeStepLimit::Remaining => target,
                    _ => self.time + dt as f64,
                };
                Ok(StepPlan {
                    dt,
                    end,
                    limit,
                    allowed,
                })
            }
        }
    }

    pub(super) fn current_limits(&self) -> [(TimeStepLimit, f32); 4] {
        let max_speed = passes::max_length(&self.ws.velocities);
        let max_acc = passes::max_length(&self.ws.accelerations);
        self.limits(max_speed, max_acc)
    }

    fn check_fixed_dt(&self, dt: f32) -> Result<()> {
        let tolerance = self.scene.time.fixed_dt_tolerance;
        let (limit, stable_dt) = tightest(&self.current_limits());
        if dt > tolerance * stable_dt {
            return Err(SphError::UnstableTimeStep {
                dt,
                limit,
                stable_dt,
                tolerance,
            });
        }
        Ok(())
    }

    /// The step toward a target `remaining` seconds away: what set it, its length and the
    /// length the limits and `control` allowed before the last stretch was split (s).
    fn adaptive_dt(&self, remaining: f64, control: Option<f32>) -> (TimeStepLimit, f32, f32) {
        let (mut limit, mut dt) = tightest(&self.current_limits());
        if self.scene.time.max_dt < dt {
            (limit, dt) = (TimeStepLimit::MaxDt, self.scene.time.max_dt);
        }
        // Floored at its shortest share of the physical limit, and at `time.min_dt`: a
        // solver's own preference must not make a valid scene fail.
        let floor = (dt * SHORTEST_CONTROL_SHARE).max(self.scene.time.min_dt);
        if let Some(convergence) = control.map(|c| c.max(floor))
            && convergence < dt
        {
            (limit, dt) = (TimeStepLimit::Convergence, convergence);
        }
        // Split the last stretch in two even steps rather than leave a sliver. A stretch a
        // rounding longer than whole steps is whole steps: 1/60 s frames of `max_dt` = 1/120 s
        // (an f32 a little short of it) took three steps each, not two.
        let steps = remaining / (dt as f64 * (1.0 + STEP_SLACK));
        if steps <= 1.0 {
            (TimeStepLimit::Remaining, remaining as f32, dt)
        } else if steps <= 2.0 {
            (limit, (remaining / 2.0) as f32, dt)
        } else {
            (limit, dt, dt)
        }
    }
}
