//! One time step, as the paper's algorithm: grid → densities → pressures → accelerations →
//! integrate → boundaries; then commit, remove, emit.

use super::Simulation;
use super::dfsph::{self, SolveReport, SolverInputs, StepLength};
use super::passes::{self, ForceInputs};
use super::workspace::permute;
use crate::error::{Result, SphError};
use crate::forces::{SurfaceTension, SurfaceTensionModel};
use crate::math::Vec3;
use crate::problems::{show, show64};
use crate::timestep::{TimeStepLimit, tightest};

/// The share of a particle's radius the projection keeps it off a wall when boundary particles
/// push it away first.
const PROJECTION_WITH_PARTICLES: f32 = 0.5;

/// Steps shorter than this fraction of a limit are snapped onto the target time instead.
const SNAP: f64 = 1e-9;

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
        self.prepare();
        self.check_fixed_dt(dt)?;
        self.finish(dt, self.time + dt as f64, TimeStepLimit::Fixed)?;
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
        mut keep_going: impl FnMut() -> bool,
    ) -> Result<&super::Diagnostics> {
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
        let time = &self.scene.time;
        let (min_dt, max_substeps) = (time.min_dt, time.max_substeps);
        let mut substeps = 0u32;
        while target - self.time > SNAP * target.abs().max(1.0) {
            self.diagnostics.substeps = substeps;
            if !keep_going() {
                return Ok(&self.diagnostics);
            }
            if substeps >= max_substeps {
                return Err(SphError::TooManySubsteps {
                    substeps,
                    time: self.time,
                    target,
                });
            }
            self.prepare();
            let (limit, dt) = self.adaptive_dt(target - self.time);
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
            self.finish(dt, end, limit)?;
            substeps += 1;
        }
        self.time = self.time.max(target);
        self.diagnostics.time = self.time;
        self.diagnostics.substeps = substeps;
        Ok(&self.diagnostics)
    }

    /// Recomputes [`Simulation::densities`] and [`Simulation::pressures`] at the current
    /// positions (they are otherwise those of the start of the last step; DFSPH's pressures
    /// stay the last solve's). Changes nothing else: the next step is the same with or
    /// without it.
    pub fn refresh_densities(&mut self) {
        let ws = &mut self.ws;
        ws.grid.rebuild(&self.positions);
        permute(ws.grid.order(), &self.positions, &mut ws.positions);
        ws.lists.build(&ws.grid, &ws.positions);
        if let Some(b) = &mut self.boundary_particles {
            b.update(&self.boundary, &ws.positions);
        }
        let n = ws.positions.len();
        ws.densities.resize(n, 0.0);
        let walls = self.boundary_particles.as_ref().map(|b| b.view());
        passes::densities(
            &ws.lists,
            &ws.positions,
            &self.kernels,
            self.resolution.mass,
            walls,
            &mut ws.densities,
        );
        for (&i, &rho) in ws.grid.order().iter().zip(&ws.densities) {
            self.densities[i as usize] = rho;
        }
        if self.scene.pressure.dfsph().is_none() {
            let rho0 = self.resolution.rest_density;
            passes::pressures(
                &self.scene.pressure,
                rho0,
                &self.densities,
                &mut self.pressures,
            );
        }
    }

    /// Sorts the particles by cell into the workspace and computes densities and the
    /// accelerations other than DFSPH's pressure there (after DFSPH's divergence solve). Changes
    /// nothing the caller can see.
    fn prepare(&mut self) {
        let ws = &mut self.ws;
        ws.grid.rebuild(&self.positions);
        permute(ws.grid.order(), &self.positions, &mut ws.positions);
        permute(ws.grid.order(), &self.velocities, &mut ws.velocities);
        permute(ws.grid.order(), &self.ids, &mut ws.ids);
        ws.lists.build(&ws.grid, &ws.positions);
        if let Some(b) = &mut self.boundary_particles {
            b.update(&self.boundary, &ws.positions);
        }
        let n = ws.positions.len();
        ws.densities.resize(n, 0.0);
        ws.pressures.resize(n, 0.0);
        ws.accelerations.resize(n, crate::math::Vec3::ZERO);
        let r = &self.resolution;
        let walls = self.boundary_particles.as_ref().map(|b| b.view());
        passes::densities(
            &ws.lists,
            &ws.positions,
            &self.kernels,
            r.mass,
            walls,
            &mut ws.densities,
        );
        let pressure_force = match self.scene.pressure.dfsph() {
            Some(settings) => {
                permute(ws.grid.order(), &self.warm_start, &mut ws.warm_start);
                let inputs = SolverInputs::new(
                    &ws.lists,
                    &ws.positions,
                    &ws.densities,
                    &self.kernels,
                    r,
                    walls,
                );
                ws.dfsph.resize(n);
                dfsph::prepare(&inputs, &mut ws.dfsph.geometry);
                ws.divergence = if settings.divergence {
                    let dt = match self.diagnostics.dt {
                        dt if dt > 0.0 => dt,
                        _ => self.scene.time.max_dt,
                    };
                    dfsph::divergence_solve(
                        &inputs,
                        settings,
                        dt,
                        &mut ws.dfsph,
                        &mut ws.velocities,
                    )
                } else {
                    SolveReport::default()
                };
                None
            }
            None => {
                passes::pressures(
                    &self.scene.pressure,
                    r.rest_density,
                    &ws.densities,
                    &mut ws.pressures,
                );
                Some(self.scene.pressure_force)
            }
        };
        if let Some(SurfaceTension {
            model: SurfaceTensionModel::Akinci2013,
            ..
        }) = self.scene.surface_tension
        {
            ws.normals.resize(ws.positions.len(), Vec3::ZERO);
            passes::surface_normals(
                &ws.lists,
                &ws.positions,
                &ws.densities,
                &self.kernels,
                r.mass,
                &mut ws.normals,
            );
        }
        let input = ForceInputs {
            lists: &ws.lists,
            positions: &ws.positions,
            velocities: &ws.velocities,
            densities: &ws.densities,
            pressures: &ws.pressures,
            kernels: self.kernels,
            pressure_force,
            boundary: walls,
            mass: r.mass,
            mu: self.scene.viscosity.map_or(0.0, |v| v.mu),
            artificial: self.scene.artificial_viscosity.and_then(|a| {
                let c = self.scene.pressure.speed_of_sound()?;
                Some(a.alpha * c * r.support_radius)
            }),
            surface_tension: self.scene.surface_tension,
            normals: &ws.normals,
            rest_density: r.rest_density,
            gravity: self.scene.gravity,
            interaction: self.scene.interaction.map(|i| i.at(self.time)),
        };
        passes::accelerations(&input, &mut ws.accelerations);
    }

    fn current_limits(&self) -> [(TimeStepLimit, f32); 4] {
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

    fn adaptive_dt(&self, remaining: f64) -> (TimeStepLimit, f32) {
        let (mut limit, mut dt) = tightest(&self.current_limits());
        if self.scene.time.max_dt < dt {
            (limit, dt) = (TimeStepLimit::MaxDt, self.scene.time.max_dt);
        }
        // Floored at a sixteenth of the physical limit: a solve that cannot converge at all
        // (particles on top of each other) must not stall the simulation.
        if let Some(convergence) = self.convergence_dt().map(|c| c.max(dt / 16.0))
            && convergence < dt
        {
            (limit, dt) = (TimeStepLimit::Convergence, convergence);
        }
        // Split the last stretch in two even steps rather than leave a sliver.
        if remaining <= dt as f64 {
            (TimeStepLimit::Remaining, remaining as f32)
        } else if remaining < 2.0 * dt as f64 {
            (limit, (remaining / 2.0) as f32)
        } else {
            (limit, dt)
        }
    }

    /// DFSPH's step control: a density solve that ran out of iterations left compression behind,
    /// and the next, shorter step has less to correct (the compression a step makes grows as
    /// `g Δt²`); after a solve that converged the step may grow again, by at most half. A tall
    /// column started with the largest step otherwise crushes its bottom layer into the floor
    /// (measured at 200k particles: 11 m/s at 0.04 s, against 1.1 m/s with this control).
    fn convergence_dt(&self) -> Option<f32> {
        let settings = self.scene.pressure.dfsph()?;
        let d = &self.diagnostics;
        if d.dt <= 0.0 {
            return None;
        }
        if d.pressure_solve.iterations >= settings.max_iterations {
            Some(0.5 * d.dt)
        } else if matches!(d.limit, TimeStepLimit::Remaining | TimeStepLimit::Fixed) {
            None
        } else {
            Some(1.5 * d.dt)
        }
    }

    /// Integrates (with DFSPH's density solve between the velocity and the position update),
    /// resolves collisions and commits — unless something became non-finite.
    fn finish(&mut self, dt: f32, end: f64, limit: TimeStepLimit) -> Result<()> {
        // DFSPH's longest stable step, for the share of leftover compression this one removes.
        let natural = self.scene.pressure.dfsph().map(|_| {
            tightest(&self.current_limits())
                .1
                .min(self.scene.time.max_dt)
        });
        let ws = &mut self.ws;
        let n = ws.positions.len();
        ws.next_positions.resize(n, crate::math::Vec3::ZERO);
        ws.next_velocities.resize(n, crate::math::Vec3::ZERO);
        if let (Some(settings), Some(natural)) = (self.scene.pressure.dfsph(), natural) {
            passes::predict_velocities(
                dt,
                &ws.velocities,
                &ws.accelerations,
                &mut ws.next_velocities,
            );
            let walls = self.boundary_particles.as_ref().map(|b| b.view());
            let inputs = SolverInputs::new(
                &ws.lists,
                &ws.positions,
                &ws.densities,
                &self.kernels,
                &self.resolution,
                walls,
            );
            ws.density = dfsph::density_solve(
                &inputs,
                settings,
                StepLength {
                    dt,
                    share: (dt / natural).min(1.0),
                    last_dt: self.diagnostics.dt,
                },
                &mut ws.dfsph,
                &mut ws.next_velocities,
                &mut ws.warm_start,
                &mut ws.pressures,
            );
            passes::advance_positions(
                dt,
                &ws.positions,
                &ws.next_velocities,
                &mut ws.next_positions,
            );
        } else {
            passes::integrate(
                dt,
                &ws.positions,
                &ws.velocities,
                &ws.accelerations,
                &mut ws.next_positions,
                &mut ws.next_velocities,
            );
        }
        self.boundary.advanced_poses(dt, &mut ws.next_poses);
        if !self.boundary.is_empty() {
            let r = &self.resolution;
            let radius = self.projection_radius();
            let ws = &mut self.ws;
            ws.touched.resize(n, false);
            passes::collide(
                &self.boundary,
                &ws.next_poses,
                radius,
                r.support_radius,
                &mut ws.next_positions,
                &mut ws.next_velocities,
                &mut ws.touched,
            );
            ws.parted.resize(n, Vec3::ZERO);
            crate::boundary::part(
                &ws.lists,
                &ws.ids,
                &ws.touched,
                crate::boundary::PARTING * r.spacing,
                &ws.next_positions,
                &mut ws.parted,
            );
            std::mem::swap(&mut ws.next_positions, &mut ws.parted);
        }
        self.check_finite()?;
        self.commit(dt, end, limit);
        Ok(())
    }

    /// How far (m) the projection keeps a particle's centre off a wall. Boundary particles hold
    /// the fluid off the wall at about its radius; the projection only catches what gets past
    /// them, so it must not clip the fluid's rest position.
    pub(super) fn projection_radius(&self) -> f32 {
        match self.boundary_particles {
            Some(_) => PROJECTION_WITH_PARTICLES * self.resolution.radius,
            None => self.resolution.radius,
        }
    }

    fn check_finite(&self) -> Result<()> {
        let ws = &self.ws;
        let bad = |values: &[crate::math::Vec3]| {
            use rayon::prelude::*;
            values.par_iter().position_first(|v| !v.is_finite())
        };
        for (quantity, values) in [
            ("position", &ws.next_positions),
            ("velocity", &ws.next_velocities),
        ] {
            if let Some(k) = bad(values) {
                return Err(SphError::NonFinite {
                    time: self.time,
                    quantity,
                    id: ws.ids[k],
                });
            }
        }
        Ok(())
    }

    fn commit(&mut self, dt: f32, end: f64, limit: TimeStepLimit) {
        self.update_collider_forces();
        let ws = &mut self.ws;
        std::mem::swap(&mut self.positions, &mut ws.next_positions);
        std::mem::swap(&mut self.velocities, &mut ws.next_velocities);
        std::mem::swap(&mut self.ids, &mut ws.ids);
        std::mem::swap(&mut self.densities, &mut ws.densities);
        std::mem::swap(&mut self.pressures, &mut ws.pressures);
        if self.scene.pressure.dfsph().is_some() {
            std::mem::swap(&mut self.warm_start, &mut ws.warm_start);
        }
        self.boundary.commit_poses(&ws.next_poses);
        self.time = end;
        self.max_acceleration = passes::max_length(&ws.accelerations);
        let n = ws.positions.len();
        let d = &mut self.diagnostics;
        d.mean_neighbours = if n > 0 {
            ws.lists.pair_count() as f32 / n as f32
        } else {
            0.0
        };
        d.time = self.time;
        d.dt = dt;
        d.limit = limit;
        d.steps += 1;
        d.pressure_solve = ws.density;
        d.divergence_solve = ws.divergence;
        self.update_density_diagnostics();
        self.remove_outside_kill_box();
        self.emit(dt);
        self.update_motion_diagnostics();
    }

    /// The walls' reaction to the pressure of this step, while the step's sorted state is at hand.
    fn update_collider_forces(&mut self) {
        let Some(b) = &self.boundary_particles else {
            return;
        };
        let scale = match self.scene.pressure.dfsph() {
            Some(_) => self.resolution.gradient_correction,
            None => 1.0,
        };
        let m = self.resolution.mass * scale;
        let ws = &mut self.ws;
        ws.force_weights.clear();
        ws.force_weights.extend(
            ws.pressures
                .iter()
                .zip(&ws.densities)
                .map(|(p, rho)| m * p / (rho * rho)),
        );
        self.collider_forces = b.forces(
            self.boundary.len(),
            &ws.positions,
            &ws.force_weights,
            &self.kernels.density,
        );
    }

    fn remove_outside_kill_box(&mut self) {
        let Some(kill) = self.scene.kill_box else {
            return;
        };
        let before = self.positions.len();
        let mut keep = 0;
        for i in 0..before {
            if kill.contains(self.positions[i]) {
                self.positions[keep] = self.positions[i];
                self.velocities[keep] = self.velocities[i];
                self.densities[keep] = self.densities[i];
                self.pressures[keep] = self.pressures[i];
                self.warm_start[keep] = self.warm_start[i];
                self.ids[keep] = self.ids[i];
                keep += 1;
            }
        }
        self.positions.truncate(keep);
        self.velocities.truncate(keep);
        self.densities.truncate(keep);
        self.pressures.truncate(keep);
        self.warm_start.truncate(keep);
        self.ids.truncate(keep);
        self.diagnostics.removed += before - keep;
    }

    fn emit(&mut self, dt: f32) {
        if self.emitters.is_empty() {
            return;
        }
        let mut x = std::mem::take(&mut self.ws.next_positions);
        let mut v = std::mem::take(&mut self.ws.next_velocities);
        x.clear();
        v.clear();
        let samples = self.boundary_particles.as_ref().map_or(0, |b| b.len());
        for e in &mut self.emitters {
            let room = self
                .scene
                .max_particles
                .saturating_sub(self.positions.len() + samples + x.len());
            e.emit(self.time, dt, room, &self.positions, &mut x, &mut v);
        }
        // Through the same contact as the rest: a step never ends with a particle inside a
        // collider, however the nozzle stands.
        let radius = self.projection_radius();
        let h = self.resolution.support_radius;
        for (x, v) in x.iter_mut().zip(v.iter_mut()) {
            self.boundary.resolve(&self.ws.next_poses, radius, h, x, v);
        }
        self.append(&x, &v);
        self.diagnostics.emitted += x.len();
        self.ws.next_positions = x;
        self.ws.next_velocities = v;
    }

    fn update_density_diagnostics(&mut self) {
        let rho0 = self.resolution.rest_density;
        let n = self.densities.len();
        let total =
            passes::deterministic_sum(&self.densities, |&r| (r / rho0 - 1.0).max(0.0) as f64);
        self.diagnostics.mean_density_error = if n > 0 {
            (total / n as f64) as f32
        } else {
            0.0
        };
        self.diagnostics.max_density_error = self
            .densities
            .iter()
            .fold(0.0f32, |m, &r| m.max(r / rho0 - 1.0));
    }

    pub(super) fn update_motion_diagnostics(&mut self) {
        let m = self.resolution.mass as f64;
        self.diagnostics.kinetic_energy =
            0.5 * m * passes::deterministic_sum(&self.velocities, |v| v.length_squared() as f64);
        self.diagnostics.max_speed = passes::max_length(&self.velocities);
        self.diagnostics.particles = self.positions.len();
    }
}
