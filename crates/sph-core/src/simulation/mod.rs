//! The simulation: particles, their scratch workspace, and the calls that change them.

mod adaptive;
mod checkpoint;
mod coincident;
mod diagnostics;
mod emission;
mod stages;
mod workspace;

pub use crate::kernel::Kernels;
pub use crate::solver::dfsph::SolveReport;
pub use checkpoint::{Checkpoint, MAX_TIME};
pub use diagnostics::Diagnostics;

use crate::boundary::{Boundary, BoundaryModel, BoundaryParticles, BoundarySamples};
use crate::error::{Result, SphError};
use crate::fluid::Resolution;
use crate::forces::Interaction;
use crate::kernel::DensityKernel;
use crate::math::{Pose, Vec3};
use crate::problems::Problems;
use crate::scene::Scene;
use crate::solver::passes;
use crate::timestep::{self, LimitInputs, TimeStepLimit};
use emission::EmitterState;
use workspace::Workspace;

/// A running fluid simulation.
///
/// Particles are stored one array per field. Their order changes every step (they are sorted by
/// grid cell for cache locality); [`Simulation::ids`] gives each particle's stable id.
pub struct Simulation {
    scene: Scene,
    resolution: Resolution,
    kernels: Kernels,
    positions: Vec<Vec3>,
    velocities: Vec<Vec3>,
    densities: Vec<f32>,
    pressures: Vec<f32>,
    /// DFSPH's density-solve pressure of the last step (Pa): the next one starts from it.
    warm_start: Vec<f32>,
    ids: Vec<u32>,
    next_id: u32,
    time: f64,
    boundary: Boundary,
    boundary_particles: Option<BoundaryParticles>,
    collider_forces: Vec<Vec3>,
    /// The largest acceleration of the last step, m/s² (0 before the first): a refused step
    /// computes new ones in the workspace, and must not change the limits reported.
    max_acceleration: f32,
    emitters: Vec<EmitterState>,
    diagnostics: Diagnostics,
    ws: Workspace,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("particles", &self.len())
            .field("time", &self.time)
            .field("resolution", &self.resolution)
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// Validates the scene (every problem reported at once) and fills its blocks.
    pub fn new(scene: Scene) -> Result<Self> {
        scene.validate()?;
        let resolution = scene.resolution();
        let boundary = Boundary::new(&scene.colliders)?;
        let (positions, velocities) = fill_blocks(&scene, &resolution, &boundary)?;
        check_emitters(&scene, &boundary)?;
        let boundary_particles = boundary_particles(&scene, &resolution)?;
        let samples = boundary_particles.as_ref().map_or(0, |b| b.len());
        if positions.len() + samples > scene.max_particles {
            return Err(SphError::InvalidScene(crate::error::FieldErrors(vec![
                crate::error::FieldError {
                    field: "max_particles".into(),
                    message: format!(
                        "the blocks fill {} particles and the colliders {samples} boundary \
                         particles, {} in all, more than max_particles = {}",
                        positions.len(),
                        positions.len() + samples,
                        scene.max_particles
                    ),
                },
            ])));
        }
        let n = positions.len();
        let h = resolution.support_radius;
        let emitters = scene
            .emitters
            .iter()
            .map(|e| EmitterState::new(*e, resolution.spacing))
            .collect();
        let mut sim = Self {
            kernels: Kernels::new(h, resolution.kernel),
            densities: vec![resolution.rest_density; n],
            pressures: vec![0.0; n],
            warm_start: vec![0.0; n],
            ids: (0..n as u32).collect(),
            next_id: n as u32,
            positions,
            velocities,
            time: 0.0,
            boundary,
            collider_forces: vec![Vec3::ZERO; scene.colliders.len()],
            max_acceleration: 0.0,
            boundary_particles,
            emitters,
            diagnostics: Diagnostics::default(),
            ws: Workspace::new(h),
            resolution,
            scene,
        };
        sim.diagnostics.particles = n;
        sim.refresh_densities();
        sim.update_motion_diagnostics();
        Ok(sim)
    }

    /// The scene this simulation was built from (its interaction and collider poses as they
    /// were at the start).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Spacing, support radius, mass and radius the scene resolved to.
    pub fn resolution(&self) -> Resolution {
        self.resolution
    }

    /// Simulated time in seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Positions in metres.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Velocities in m/s.
    pub fn velocities(&self) -> &[Vec3] {
        &self.velocities
    }

    /// Densities in kg/m³, as computed at the start of the last step (at the start positions
    /// before the first).
    pub fn densities(&self) -> &[f32] {
        &self.densities
    }

    /// Pressures in Pa, as computed at the start of the last step (by the state equation at the
    /// start positions before the first; 0 for DFSPH until its first solve).
    pub fn pressures(&self) -> &[f32] {
        &self.pressures
    }

    /// Stable particle ids: a particle keeps its id while storage is reordered.
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// What the last step did.
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// The current interaction field, if any.
    pub fn interaction(&self) -> Option<Interaction> {
        self.scene.interaction
    }

    /// Turns the interaction field on (with new settings) or off.
    pub fn set_interaction(&mut self, interaction: Option<Interaction>) -> Result<()> {
        if let Some(i) = &interaction {
            let mut p = Problems::default();
            i.validate("interaction", &mut p);
            p.into_result()?;
        }
        self.scene.interaction = interaction;
        Ok(())
    }

    /// Moves the interaction point (metres), as a user drags the mouse.
    pub fn move_interaction(&mut self, position: Vec3) -> Result<()> {
        let Some(i) = self.scene.interaction else {
            return Err(SphError::argument(
                "position",
                "there is no interaction field to move: set one with set_interaction first",
            ));
        };
        self.set_interaction(Some(Interaction { position, ..i }))
    }

    /// The force in newtons the fluid exerted on each collider during the last step, through
    /// its boundary particles (the pressure the walls felt, without the drag of no-slip walls;
    /// [`BoundaryModel::Particles`] only: with `collide` the fluid exerts no force and every
    /// entry is zero). A tank holding still water feels the water's weight.
    pub fn collider_forces(&self) -> &[Vec3] {
        &self.collider_forces
    }

    /// The least distance (m) between a particle's centre and a wall that every step keeps:
    /// the projection holds particles a radius off (half that behind boundary particles, which
    /// hold the fluid there themselves), less what parting two particles it brought together
    /// may take back.
    pub fn wall_standoff(&self) -> f32 {
        self.projection_radius() - 0.5 * crate::boundary::PARTING * self.resolution.spacing
    }

    /// The number of particles on the wrong side of a collider (outside a container, inside an
    /// obstacle) at its current pose: 0 after every step.
    pub fn particles_on_wrong_side(&self) -> usize {
        use rayon::prelude::*;
        let tolerance = side_tolerance(&self.resolution);
        self.positions
            .par_iter()
            .filter(|&&p| self.boundary.wrong_side(p, tolerance).is_some())
            .count()
    }

    /// The number of particles with another closer than `distance` (m): a measure of clumping
    /// (see [`crate::neighbour::close_particles`]).
    pub fn close_particles(&self, distance: f32) -> usize {
        crate::neighbour::close_particles(&self.positions, distance)
    }

    /// The number of boundary particles sampled on the colliders (0 with `collide`).
    pub fn boundary_particle_count(&self) -> usize {
        self.boundary_particles.as_ref().map_or(0, |b| b.len())
    }

    /// The number of colliders.
    pub fn collider_count(&self) -> usize {
        self.boundary.len()
    }

    /// The current pose of collider `index`.
    pub fn collider_pose(&self, index: usize) -> Result<Pose> {
        self.check_collider(index)?;
        Ok(self.boundary.pose(index))
    }

    /// The linear (m/s) and angular (rad/s) velocity of collider `index`.
    pub fn collider_velocity(&self, index: usize) -> Result<(Vec3, Vec3)> {
        self.check_collider(index)?;
        Ok(self.boundary.velocities(index))
    }

    /// Moves collider `index` to `translation` (m) and `rotation` (axis × angle, rad). The
    /// wall velocity the fluid feels is the one set by [`Simulation::set_collider_velocity`].
    pub fn set_collider_pose(
        &mut self,
        index: usize,
        translation: Vec3,
        rotation: Vec3,
    ) -> Result<()> {
        self.check_collider(index)?;
        check_vec("translation", translation)?;
        check_vec("rotation", rotation)?;
        self.boundary
            .set_pose(index, Pose::new(translation, rotation));
        Ok(())
    }

    /// Sets the linear (m/s) and angular (rad/s) velocity of collider `index`; it then moves
    /// by them every step, and the fluid feels its wall velocity.
    pub fn set_collider_velocity(
        &mut self,
        index: usize,
        linear: Vec3,
        angular: Vec3,
    ) -> Result<()> {
        self.check_collider(index)?;
        check_vec("linear", linear)?;
        check_vec("angular", angular)?;
        self.boundary.set_velocities(index, linear, angular);
        Ok(())
    }

    /// Adds particles at `positions` (m) with `velocities` (m/s); returns their ids. Positions
    /// closer than a millionth of the support radius to each other or to a particle already
    /// there are refused (the kernels could never push them apart).
    pub fn add_particles(
        &mut self,
        positions: &[Vec3],
        velocities: &[Vec3],
    ) -> Result<std::ops::Range<u32>> {
        if positions.len() != velocities.len() {
            return Err(SphError::argument(
                "velocities",
                format!(
                    "needs one per position: {} positions, {} velocities",
                    positions.len(),
                    velocities.len()
                ),
            ));
        }
        check_all("positions", positions)?;
        check_all("velocities", velocities)?;
        let total = self.len() + self.boundary_particle_count() + positions.len();
        if total > self.scene.max_particles {
            return Err(too_many(total, self.scene.max_particles));
        }
        if u64::from(self.next_id) + positions.len() as u64 + self.id_budget() > u64::from(u32::MAX)
        {
            return Err(SphError::argument(
                "positions",
                format!(
                    "{} more particles would run out of 32-bit ids: {} have been handed out \
                     and the emitters may still need {}",
                    positions.len(),
                    self.next_id,
                    self.id_budget()
                ),
            ));
        }
        coincident::check_distinct(
            "positions",
            &self.positions,
            positions,
            self.coincident_distance(),
        )?;
        self.check_sides("positions", positions)?;
        Ok(self.append(positions, velocities))
    }

    /// The ids the emitters may still hand out.
    fn id_budget(&self) -> u64 {
        self.emitters.iter().map(|e| e.remaining() as u64).sum()
    }

    /// Refuses `positions` (argument `name`) on the wrong side of a collider at its current pose.
    fn check_sides(&self, name: &'static str, positions: &[Vec3]) -> Result<()> {
        match wrong_sides(&self.boundary, positions, side_tolerance(&self.resolution)) {
            None => Ok(()),
            Some(message) => Err(SphError::argument(name, message)),
        }
    }

    /// Replaces every velocity (m/s); the slice must hold one per particle, in storage order.
    pub fn set_velocities(&mut self, velocities: &[Vec3]) -> Result<()> {
        self.check_len("velocities", velocities.len())?;
        check_all("velocities", velocities)?;
        self.velocities.copy_from_slice(velocities);
        self.update_motion_diagnostics();
        Ok(())
    }

    /// Replaces every position (m); the slice must hold one per particle, in storage order, no
    /// two closer than a millionth of the support radius.
    pub fn set_positions(&mut self, positions: &[Vec3]) -> Result<()> {
        self.check_len("positions", positions.len())?;
        check_all("positions", positions)?;
        coincident::check_distinct("positions", &[], positions, self.coincident_distance())?;
        self.check_sides("positions", positions)?;
        self.positions.copy_from_slice(positions);
        Ok(())
    }

    /// Particles closer than this (m) cannot be told apart by the kernels.
    fn coincident_distance(&self) -> f32 {
        crate::kernel::COINCIDENT * self.resolution.support_radius
    }

    /// The stability limits now, each with its largest stable step in seconds, using the
    /// accelerations of the last step (gravity and interaction before the first).
    pub fn time_step_limits(&self) -> [(TimeStepLimit, f32); 4] {
        let max_acc = self.max_acceleration.max(
            self.scene.gravity.length()
                + self.scene.interaction.map_or(0.0, |i| i.max_acceleration()),
        );
        self.limits(passes::max_length(&self.velocities), max_acc)
    }

    fn limits(&self, max_speed: f32, max_acceleration: f32) -> [(TimeStepLimit, f32); 4] {
        let rho0 = self.resolution.rest_density;
        timestep::limits(
            &self.scene.time,
            &LimitInputs {
                h: self.resolution.support_radius,
                spacing: self.resolution.spacing,
                speed_of_sound: self.scene.pressure.speed_of_sound(),
                max_speed,
                max_acceleration,
                kinematic_viscosity: self.scene.viscosity.map(|v| v.mu / rho0),
                sigma_over_rho: self.scene.surface_tension.map(|s| s.sigma / rho0),
            },
        )
    }

    fn append(&mut self, positions: &[Vec3], velocities: &[Vec3]) -> std::ops::Range<u32> {
        let first = self.next_id;
        self.positions.extend_from_slice(positions);
        self.velocities.extend_from_slice(velocities);
        self.densities
            .resize(self.positions.len(), self.resolution.rest_density);
        self.pressures.resize(self.positions.len(), 0.0);
        self.warm_start.resize(self.positions.len(), 0.0);
        self.ids.extend(first..first + positions.len() as u32);
        self.next_id += positions.len() as u32;
        self.diagnostics.particles = self.len();
        first..self.next_id
    }

    fn check_collider(&self, index: usize) -> Result<()> {
        if index >= self.boundary.len() {
            return Err(SphError::argument(
                "index",
                format!(
                    "collider {index} does not exist: there are {}",
                    self.boundary.len()
                ),
            ));
        }
        Ok(())
    }

    fn check_len(&self, name: &'static str, len: usize) -> Result<()> {
        if len != self.len() {
            return Err(SphError::argument(
                name,
                format!(
                    "needs one value per particle: {} particles, {len} values",
                    self.len()
                ),
            ));
        }
        Ok(())
    }
}

/// Fills every block at the scene's spacing; a block with particles on the wrong side of a
/// collider (outside a container, inside an obstacle) is refused, naming both.
fn fill_blocks(
    scene: &Scene,
    r: &Resolution,
    boundary: &Boundary,
) -> Result<(Vec<Vec3>, Vec<Vec3>)> {
    let mut positions = Vec::new();
    let mut velocities = Vec::new();
    let mut problems = Problems::default();
    for (i, block) in scene.blocks.iter().enumerate() {
        let first = positions.len();
        block.fill(r.spacing, &mut positions);
        velocities.resize(positions.len(), block.velocity);
        if let Some(message) = wrong_sides(boundary, &positions[first..], side_tolerance(r)) {
            problems.push(
                format!("blocks[{i}].region"),
                format!("{}: {message}", block.region),
            );
        }
    }
    problems.into_result()?;
    Ok((positions, velocities))
}

/// Every emitter's nozzle, its centre and rim, must lie on the fluid's side of every collider.
fn check_emitters(scene: &Scene, boundary: &Boundary) -> Result<()> {
    let mut problems = Problems::default();
    let tolerance = side_tolerance(&scene.resolution());
    for (i, e) in scene.emitters.iter().enumerate() {
        let (u, v) = e.direction.normalize().any_orthonormal_pair();
        let rim = (0..16).map(|k| {
            let (sin, cos) = (std::f32::consts::TAU * k as f32 / 16.0).sin_cos();
            e.origin + (u * cos + v * sin) * e.radius
        });
        let nozzle: Vec<Vec3> = std::iter::once(e.origin).chain(rim).collect();
        if let Some(message) = wrong_sides(boundary, &nozzle, tolerance) {
            problems.push(format!("emitters[{i}].origin"), message);
        }
    }
    problems.into_result()
}

/// How far (m) a point may lie past a collider's surface before it counts as on the wrong side:
/// f32 noise only.
fn side_tolerance(r: &Resolution) -> f32 {
    1e-4 * r.spacing
}

/// Says how many of `points` lie on the wrong side of a collider, and where the first is.
fn wrong_sides(boundary: &Boundary, points: &[Vec3], tolerance: f32) -> Option<String> {
    use rayon::prelude::*;
    let wrong: Vec<(usize, usize)> = points
        .par_iter()
        .enumerate()
        .filter_map(|(k, &p)| boundary.wrong_side(p, tolerance).map(|c| (k, c)))
        .collect();
    let &(k, c) = wrong.first()?;
    let side = match boundary.side(c) {
        crate::boundary::Side::Container => "outside container",
        crate::boundary::Side::Obstacle => "inside obstacle",
    };
    let pose = boundary.pose(c);
    let show = crate::problems::show_vec;
    Some(format!(
        "{} of its {} particles lie on the wrong side of a collider, the first ({}) {side} \
         colliders[{c}] (at translation {}, rotation {}): fluid must start inside every \
         container and outside every obstacle",
        wrong.len(),
        points.len(),
        show(points[k]),
        show(pose.translation),
        show(pose.rotation.to_scaled_axis()),
    ))
}

/// The colliders' boundary particles when the scene asks for them.
fn boundary_particles(scene: &Scene, r: &Resolution) -> Result<Option<BoundaryParticles>> {
    if scene.boundary != BoundaryModel::Particles {
        return Ok(None);
    }
    let h = r.support_radius;
    let kernel = DensityKernel::new(r.kernel, h);
    let samples = BoundarySamples::new(&scene.colliders, r.spacing, r.rest_density, &kernel, h)
        .map_err(|(i, message)| {
            SphError::InvalidScene(crate::error::FieldErrors(vec![crate::error::FieldError {
                field: format!("colliders[{i}].shape"),
                message,
            }]))
        })?;
    // PBF reads no sums, but the walls' reaction comes cheaper from them than from a second
    // walk over the samples (a sixth of the 0.4 m dam break's step).
    let gradients = scene.pressure.dfsph().is_some() || scene.pressure.pbf().is_some();
    Ok(Some(BoundaryParticles::new(samples, kernel, gradients)))
}

fn too_many(n: usize, max: usize) -> SphError {
    SphError::argument(
        "particles",
        format!("{n} particles, boundary particles included, would exceed max_particles = {max}"),
    )
}

fn check_vec(name: &'static str, v: Vec3) -> Result<()> {
    check_all(name, std::slice::from_ref(&v))
}

fn check_all(name: &'static str, values: &[Vec3]) -> Result<()> {
    let limit = crate::problems::ABSURD;
    match values
        .iter()
        .position(|v| !(v.is_finite() && v.abs().max_element() <= limit))
    {
        None => Ok(()),
        Some(i) => Err(SphError::argument(
            name,
            format!(
                "entry {i} is {}: values must be finite and within ±{limit:e}",
                crate::problems::show_vec(values[i])
            ),
        )),
    }
}
