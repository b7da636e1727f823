//! The stages of a step that every solver shares (`crate::solver::Stages`), as the simulation
//! runs them on its workspace, and what a step does once it is committed: the collider forces,
//! the kill box, emission and the diagnostics.

use super::Simulation;
use super::workspace::Workspace;
use crate::error::{Result, SphError};
use crate::forces::SurfaceTensionModel;
use crate::forces::surface_tension::{akinci2013, brackbill1992};
use crate::kernel::Kernels;
use crate::math::Vec3;
use crate::neighbour::permute;
use crate::solver::passes::{self, ForceInputs};
use crate::solver::pbf::{Colliders, View};
use crate::solver::{Clock, LastStep, Parts, Stages, StepPlan};
use crate::state_equation::PressureForce;
use crate::timestep::tightest;
use rayon::prelude::*;

/// The share of a particle's radius the projection keeps it off a wall when boundary particles
/// push it away first.
const PROJECTION_WITH_PARTICLES: f32 = 0.5;

impl Stages for Simulation {
    fn last_step(&self) -> LastStep {
        let d = &self.diagnostics;
        LastStep {
            dt: d.dt,
            allowed: d.allowed_dt,
            limit: d.limit,
            pressure_iterations: d.pressure_solve.iterations,
            max_dt: self.scene.time.max_dt,
        }
    }

    fn find_neighbours(&mut self) {
        let ws = &mut self.ws;
        sort_by_cell(ws, &self.positions, &self.kernels);
        permute(ws.grid.order(), &self.velocities, &mut ws.velocities);
        permute(ws.grid.order(), &self.ids, &mut ws.ids);
        if let Some(b) = &mut self.boundary_particles {
            b.update(&self.boundary, &ws.positions);
        }
        let n = ws.positions.len();
        ws.pressures.resize(n, 0.0);
        ws.accelerations.resize(n, Vec3::ZERO);
        ws.next_positions.resize(n, Vec3::ZERO);
        ws.next_velocities.resize(n, Vec3::ZERO);
    }

    fn sum_densities(&mut self) {
        let ws = &mut self.ws;
        let walls = self.boundary_particles.as_ref().map(|b| b.view());
        passes::densities_from_kernel_sums(
            &self.kernels,
            self.resolution.mass,
            walls,
            &mut ws.densities,
        );
    }

    fn apply_state_equation(&mut self) {
        let ws = &mut self.ws;
        let rho0 = self.resolution.rest_density;
        passes::pressures(&self.scene.pressure, rho0, &ws.densities, &mut ws.pressures);
    }

    fn accelerations(&mut self, pressure: Option<PressureForce>) {
        let ws = &mut self.ws;
        let r = &self.resolution;
        let tension = self.scene.surface_tension.map(|s| s.model);
        if tension == Some(SurfaceTensionModel::Akinci2013) {
            ws.normals.resize(ws.positions.len(), Vec3::ZERO);
            akinci2013::normals(
                &ws.lists,
                &ws.positions,
                &ws.densities,
                &self.kernels,
                r.mass,
                &mut ws.normals,
            );
        }
        if let Some(s) = self.scene.surface_tension
            && s.model == SurfaceTensionModel::Brackbill1992
        {
            ws.brackbill.compute(brackbill1992::State {
                lists: &ws.lists,
                x: &ws.positions,
                rho: &ws.densities,
                kernels: &self.kernels,
                spacing: r.spacing,
                volume: r.mass / r.rest_density,
                sigma: s.sigma,
            });
        }
        ws.p_over_rho2.resize(ws.positions.len(), 0.0);
        // Only a pressure term reads p/ρ²: DFSPH's pass, which has none, leaves it unread.
        if pressure.is_some() {
            passes::pressures_over_density2(&ws.pressures, &ws.densities, &mut ws.p_over_rho2);
        }
        let input = ForceInputs {
            lists: &ws.lists,
            positions: &ws.positions,
            velocities: &ws.velocities,
            densities: &ws.densities,
            pressures: &ws.pressures,
            p_over_rho2: &ws.p_over_rho2,
            kernels: self.kernels,
            pressure_force: pressure,
            boundary: self.boundary_particles.as_ref().map(|b| b.view()),
            mass: r.mass,
            mu: self.scene.viscosity.map_or(0.0, |v| v.mu),
            no_slip: self.scene.viscosity.is_some_and(|v| v.no_slip),
            artificial: self.scene.artificial_viscosity.and_then(|a| {
                let c = self.scene.pressure.speed_of_sound()?;
                Some(a.alpha * c * r.support_radius)
            }),
            surface_tension: self.scene.surface_tension,
            normals: &ws.normals,
            surface_accelerations: &ws.brackbill.accelerations,
            rest_density: r.rest_density,
            gravity: self.scene.gravity,
            interaction: self.scene.interaction.map(|i| i.at(self.time)),
        };
        passes::accelerations(&input, &mut ws.accelerations);
    }

    fn time_step(&mut self, clock: Clock, control: Option<f32>) -> Result<StepPlan> {
        self.plan_step(clock, control)
    }

    fn stable_dt(&self) -> f32 {
        tightest(&self.current_limits())
            .1
            .min(self.scene.time.max_dt)
    }

    fn symplectic_euler(&mut self, dt: f32) {
        let ws = &mut self.ws;
        passes::integrate(
            dt,
            &ws.positions,
            &ws.velocities,
            &ws.accelerations,
            &mut ws.next_positions,
            &mut ws.next_velocities,
        );
    }

    fn predict_velocities(&mut self, dt: f32) {
        let ws = &mut self.ws;
        passes::predict_velocities(
            dt,
            &ws.velocities,
            &ws.accelerations,
            &mut ws.next_velocities,
        );
    }

    fn advance_positions(&mut self, dt: f32) {
        let ws = &mut self.ws;
        passes::advance_positions(
            dt,
            &ws.positions,
            &ws.next_velocities,
            &mut ws.next_positions,
        );
    }

    fn enforce_boundary(&mut self, dt: f32) {
        self.boundary.advanced_poses(dt, &mut self.ws.next_poses);
        if self.boundary.is_empty() {
            return;
        }
        let r = &self.resolution;
        let radius = self.projection_radius();
        let ws = &mut self.ws;
        let n = ws.positions.len();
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

    fn commit(&mut self, plan: StepPlan) -> Result<()> {
        self.check_finite()?;
        self.commit_state(plan);
        Ok(())
    }

    fn parts(&mut self) -> Parts<'_> {
        let ws = &mut self.ws;
        Parts {
            order: ws.grid.order(),
            lists: &ws.lists,
            positions: &ws.positions,
            densities: &ws.densities,
            kernels: &self.kernels,
            resolution: &self.resolution,
            walls: self.boundary_particles.as_ref().map(|b| b.view()),
            velocities: &mut ws.velocities,
            predicted: &mut ws.next_velocities,
            pressures: &mut ws.pressures,
            stored_warm_start: &self.warm_start,
            warm_start: &mut ws.warm_start,
            dfsph: &mut ws.dfsph,
        }
    }

    fn external_accelerations(&mut self) {
        let ws = &mut self.ws;
        let (g, interaction) = (
            self.scene.gravity,
            self.scene.interaction.map(|i| i.at(self.time)),
        );
        ws.velocities.clone_from(&self.velocities);
        ws.accelerations.resize(self.positions.len(), Vec3::ZERO);
        ws.accelerations
            .par_iter_mut()
            .zip(self.positions.par_iter())
            .for_each(|(a, &x)| *a = g + interaction.map_or(Vec3::ZERO, |f| f.acceleration(x)));
    }

    fn predict_and_find_neighbours(&mut self, dt: f32) {
        self.boundary.advanced_poses(dt, &mut self.ws.next_poses);
        let (radius, h) = (self.projection_radius(), self.resolution.support_radius);
        let ws = &mut self.ws;
        let mut predicted = std::mem::take(&mut ws.pbf.predicted);
        predicted.clear();
        // Projected before the neighbours are found: a step may carry a particle a support
        // radius past a wall, and the projection must not bring it onto a particle its lists
        // do not hold (the 1/60 s dam break put two on one corner point in its seventh frame).
        let (boundary, poses) = (&self.boundary, &ws.next_poses);
        predicted.par_extend(
            self.positions
                .par_iter()
                .zip(self.velocities.par_iter())
                .zip(ws.accelerations.par_iter())
                .map(|((&x, &v), &a)| {
                    let (mut x, mut v) = (x, v + a * dt);
                    x += v * dt;
                    if x.is_finite() {
                        boundary.resolve(poses, radius, h, &mut x, &mut v);
                    }
                    x
                }),
        );
        sort_by_cell(ws, &predicted, &self.kernels);
        ws.pbf.predicted = predicted;
        let order = ws.grid.order();
        permute(order, &self.positions, &mut ws.pbf.start);
        permute(order, &self.ids, &mut ws.ids);
        if let Some(b) = &mut self.boundary_particles {
            b.update(&self.boundary, &ws.positions);
        }
        let n = ws.positions.len();
        ws.pressures.resize(n, 0.0);
        ws.next_positions.clone_from(&ws.positions);
        ws.next_velocities.resize(n, Vec3::ZERO);
    }

    fn pbf_view(&mut self) -> View<'_> {
        let radius = self.projection_radius();
        let ws = &mut self.ws;
        View {
            lists: &ws.lists,
            ids: &ws.ids,
            kernel: self.kernels.density,
            resolution: &self.resolution,
            walls: self.boundary_particles.as_ref().map(|b| b.view()),
            colliders: Colliders {
                boundary: &self.boundary,
                poses: &ws.next_poses,
                radius,
                search: self.resolution.support_radius,
            },
            positions: &mut ws.next_positions,
            velocities: &mut ws.next_velocities,
            densities: &mut ws.densities,
            pressures: &mut ws.pressures,
            scratch: &mut ws.pbf,
            report: &mut ws.dfsph.density_report,
        }
    }
}

/// Sorts the grid by `positions` (storage order), lists neighbours of the sorted positions and
/// leaves their kernel sums in the densities, which [`passes::densities_from_kernel_sums`] completes.
fn sort_by_cell(ws: &mut Workspace, positions: &[Vec3], kernels: &Kernels) {
    ws.grid.rebuild(positions);
    permute(ws.grid.order(), positions, &mut ws.positions);
    ws.densities.resize(ws.positions.len(), 0.0);
    passes::neighbours_and_kernel_sums(
        &ws.grid,
        &ws.positions,
        kernels,
        &mut ws.lists,
        &mut ws.densities,
    );
}

impl Simulation {
    /// Recomputes [`Simulation::densities`] and [`Simulation::pressures`] at the current
    /// positions (they are otherwise those of the start of the last step; DFSPH's pressures
    /// stay the last solve's). Changes nothing else: the next step is the same with or
    /// without it.
    pub fn refresh_densities(&mut self) {
        let ws = &mut self.ws;
        sort_by_cell(ws, &self.positions, &self.kernels);
        if let Some(b) = &mut self.boundary_particles {
            b.update(&self.boundary, &ws.positions);
        }
        let walls = self.boundary_particles.as_ref().map(|b| b.view());
        passes::densities_from_kernel_sums(
            &self.kernels,
            self.resolution.mass,
            walls,
            &mut ws.densities,
        );
        for (&i, &rho) in ws.grid.order().iter().zip(&ws.densities) {
            self.densities[i as usize] = rho;
        }
        if self.scene.pressure.has_state_equation() {
            let rho0 = self.resolution.rest_density;
            passes::pressures(
                &self.scene.pressure,
                rho0,
                &self.densities,
                &mut self.pressures,
            );
        }
    }

    /// How far (m) the projection keeps a particle's centre off a wall. Boundary particles hold
    /// the fluid off the wall at about its radius; the projection only catches what gets past
    /// them, so it must not clip the fluid's rest position.
    ///
    /// PBF projects inside its iterations, after which nothing else moves a particle: a wall
    /// met closer than its radius would leave the boundary particles' density to push it back
    /// out within the step, a kick of up to `r/2` per iteration (the 5 mm pour's first drops
    /// rose off the glass's floor at 3 m/s).
    pub(super) fn projection_radius(&self) -> f32 {
        match self.boundary_particles {
            Some(_) if self.scene.pressure.pbf().is_none() => {
                PROJECTION_WITH_PARTICLES * self.resolution.radius
            }
            _ => self.resolution.radius,
        }
    }

    fn check_finite(&self) -> Result<()> {
        let ws = &self.ws;
        // By chunks: a search that may stop at any element splits too finely to pay off.
        let bad = |values: &[Vec3]| {
            const CHUNK: usize = 4096;
            let chunk = values
                .par_chunks(CHUNK)
                .position_first(|c| c.iter().any(|v| !v.is_finite()))?;
            let first = values[chunk * CHUNK..]
                .iter()
                .position(|v| !v.is_finite())?;
            Some(chunk * CHUNK + first)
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

    fn commit_state(&mut self, plan: StepPlan) {
        let StepPlan {
            dt,
            end,
            limit,
            allowed,
        } = plan;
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
        d.allowed_dt = allowed;
        d.limit = limit;
        d.steps += 1;
        d.pressure_solve = ws.dfsph.density_report;
        d.divergence_solve = ws.dfsph.divergence_report;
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
        let count = self.boundary.len();
        let summed = b.forces_from_gradient_sums(count, &ws.force_weights);
        self.collider_forces = summed.unwrap_or_else(|| {
            b.forces(
                count,
                &ws.positions,
                &ws.force_weights,
                &self.kernels.density,
            )
        });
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

#[cfg(test)]
mod tests {
    use crate::Simulation;
    use crate::boundary::Collider;
    use crate::kernel::DensityKernel;
    use crate::math::Vec3;
    use crate::presets::dfsph_dam_break;
    use crate::pressure::PressureModel;

    /// DFSPH sums the walls' reaction from the gradient sums its lists keep; it must equal
    /// the walk over every sample pair that the other solvers take, to rounding (the same
    /// products, added in another order).
    #[test]
    fn collider_forces_from_the_gradient_sums_match_the_walk_over_the_samples() {
        let mut sim = Simulation::new(dfsph_dam_break(0.4 / 8.0)).expect("the preset is valid");
        sim.advance_to(0.1).expect("the dam break runs");
        let b = sim.boundary_particles.as_ref().expect("boundary particles");
        let ws = &sim.ws;
        let count = sim.boundary.len();
        let summed = b
            .forces_from_gradient_sums(count, &ws.force_weights)
            .expect("one collider, and DFSPH's gradient sums");
        let walked = b.forces(
            count,
            &ws.positions,
            &ws.force_weights,
            &sim.kernels.density,
        );
        assert_eq!(sim.collider_forces(), &summed[..]);
        let scale = walked[0].length();
        assert!(scale > 0.0, "the tank holds the water up");
        for (s, w) in summed.iter().zip(&walked) {
            assert!((*s - *w).length() <= 1e-4 * scale, "{s} against {w}");
        }
    }

    /// Each particle's walk over its listed samples, one at a time, with the scalar kernel:
    /// the sums as they were taken before the scan took them.
    fn walked(sim: &Simulation, i: usize, w: &DensityKernel) -> (f32, Vec3, f32, f32) {
        let b = sim.boundary_particles.as_ref().expect("boundary particles");
        let (mut density, mut gradient, mut rate, mut scale) = (0.0, Vec3::ZERO, 0.0, 0.0);
        b.view().for_each_near(i, sim.ws.positions[i], |k, r, r2| {
            density += b.psi[k] * w.value_r2(r2);
            let g = w.gradient_r2(r, r2) * b.psi[k];
            gradient += g;
            rate += b.velocities[k].dot(g);
            scale += g.length();
        });
        (density, gradient, rate, scale)
    }

    /// A dam break whose tank slides at 0.3 m/s and turns at 0.5 rad/s, so that the walls
    /// have velocities, at `t` seconds.
    fn sliding_tank(pressure: Option<PressureModel>, t: f64) -> Simulation {
        let mut scene = dfsph_dam_break(0.4 / 8.0);
        if let Some(p) = pressure {
            scene.pressure = p;
        }
        let tank: &mut Collider = &mut scene.colliders[0];
        tank.velocity = Vec3::new(0.3, 0.0, 0.0);
        tank.angular_velocity = Vec3::new(0.0, 0.5, 0.0);
        let mut sim = Simulation::new(scene).expect("the scene is valid");
        sim.advance_to(t).expect("the dam break runs");
        sim
    }

    /// The scan's lane sums add the same products as the walk, in another order: they agree
    /// to a few roundings of the sum of the terms' magnitudes (`1e-5` of it, where one f32
    /// rounding is `6e-8`), and the walk is not trivially zero.
    #[test]
    fn the_sums_taken_with_the_lists_equal_a_walk_over_them() {
        let sim = sliding_tank(None, 0.05);
        let b = sim.boundary_particles.as_ref().expect("boundary particles");
        let w = sim.kernels.density;
        let (mut touched, mut moving) = (0, 0);
        for (i, sums) in b.sums.iter().enumerate() {
            let (density, gradient, rate, scale) = walked(&sim, i, &w);
            let rho_scale = 1e-5 * density.max(1.0);
            assert!(
                (sums.density - density).abs() <= rho_scale,
                "{sums:?}, {density}"
            );
            let tolerance = 1e-5 * scale.max(f32::MIN_POSITIVE);
            assert!(
                (sums.gradient - gradient).length() <= tolerance,
                "{sums:?}, {gradient}"
            );
            assert!((sums.rate - rate).abs() <= tolerance, "{sums:?}, {rate}");
            touched += usize::from(density > 0.0);
            moving += usize::from(rate != 0.0);
        }
        assert!(touched > 50, "{touched} particles near the walls");
        assert!(moving > 50, "{moving} particles near moving walls");
    }

    /// A solver that reads no gradient sums gets the walls' density alone.
    #[test]
    fn the_state_equation_solvers_take_the_density_alone() {
        let tait = crate::presets::dam_break(500).pressure;
        let sim = sliding_tank(Some(tait), 0.01);
        let b = sim.boundary_particles.as_ref().expect("boundary particles");
        let w = sim.kernels.density;
        assert!(b.sums.iter().any(|s| s.density > 0.0));
        for (i, sums) in b.sums.iter().enumerate() {
            let (density, ..) = walked(&sim, i, &w);
            assert!((sums.density - density).abs() <= 1e-5 * density.max(1.0));
            assert_eq!((sums.gradient, sums.rate), (Vec3::ZERO, 0.0));
        }
    }

    /// Regression: the samples were re-placed only when a collider moved or its pose changed,
    /// so a tank stopped where it stood (its velocity set to zero, its pose unchanged) kept
    /// its samples' old velocity, and DFSPH's walls kept feeding it into `Dρ/Dt`.
    #[test]
    fn a_collider_stopped_in_place_stops_its_samples() {
        let mut sim = sliding_tank(None, 0.0);
        sim.refresh_densities();
        let moving = |sim: &Simulation| {
            let b = sim.boundary_particles.as_ref().expect("boundary particles");
            b.velocities.iter().any(|v| *v != Vec3::ZERO)
        };
        assert!(moving(&sim), "the tank slides");
        sim.set_collider_velocity(0, Vec3::ZERO, Vec3::ZERO)
            .expect("a valid velocity");
        sim.refresh_densities();
        assert!(!moving(&sim), "the stopped tank's samples stand still");
        let b = sim.boundary_particles.as_ref().expect("boundary particles");
        assert!(b.sums.iter().all(|s| s.rate == 0.0));
    }
}
