//! What the tests that hold for every solver share: the table of solvers × boundary models they
//! run over, the scenes they run, and a whole-state snapshot to compare bit for bit.

#![allow(dead_code)]

use sph_core::boundary::BoundaryModel;
use sph_core::constants::{GRAVITY, WATER_SURFACE_TENSION};
use sph_core::forces::{SurfaceTension, Viscosity};
use sph_core::pressure::{Dfsph, Muller2003, Pbf, PressureForce, PressureModel, Tait};
use sph_core::scene::Fluid;
use sph_core::simulation::Diagnostics;
use sph_core::{Scene, Simulation, Vec3};

/// One solver with one boundary model.
#[derive(Clone, Copy, Debug)]
pub struct Configuration {
    pub name: &'static str,
    pub pressure: PressureModel,
    pub force: PressureForce,
    pub boundary: BoundaryModel,
}

impl Configuration {
    /// `scene` with this solver and boundary model; PBF, which smooths with XSPH and coheres by
    /// its tensile correction, without viscosity and surface tension (it refuses both).
    pub fn apply(&self, mut scene: Scene) -> Scene {
        scene.pressure = self.pressure;
        scene.pressure_force = self.force;
        scene.boundary = self.boundary;
        if self.pressure.pbf().is_some() {
            scene.viscosity = None;
            scene.surface_tension = None;
        }
        scene
    }
}

/// Every solver with every boundary model it accepts, tuned for a 0.5 m column (free-fall
/// speed about 3 m/s): the paper's gas with its own force and walls, the gas and Tait with
/// Monaghan's force and each boundary model, DFSPH with boundary particles (without them it
/// cannot see the walls), and PBF with each boundary model.
pub fn every_configuration() -> Vec<Configuration> {
    let c = 10.0 * (2.0 * GRAVITY as f32 * 0.5).sqrt();
    let gas = PressureModel::Muller2003(Muller2003 {
        stiffness: c * c,
        allow_negative: false,
    });
    let tait = PressureModel::Tait(Tait {
        speed_of_sound: c,
        ..Tait::default()
    });
    let dfsph = PressureModel::Dfsph(Dfsph::default());
    let pbf = PressureModel::Pbf(Pbf::default());
    use BoundaryModel::{Collide, Particles};
    use PressureForce::{Monaghan1992, Muller2003 as Spiky};
    [
        ("muller2003 gas, spiky force, collide", gas, Spiky, Collide),
        (
            "muller2003 gas, monaghan force, particles",
            gas,
            Monaghan1992,
            Particles,
        ),
        ("tait, monaghan force, collide", tait, Monaghan1992, Collide),
        (
            "tait, monaghan force, particles",
            tait,
            Monaghan1992,
            Particles,
        ),
        ("dfsph, particles", dfsph, Monaghan1992, Particles),
        ("pbf, particles", pbf, Monaghan1992, Particles),
    ]
    .into_iter()
    .map(|(name, pressure, force, boundary)| Configuration {
        name,
        pressure,
        force,
        boundary,
    })
    .collect()
}

/// A weightless, wall-less scene at 1 cm spacing with viscosity and colour-field surface
/// tension, and no particles: for degenerate inputs.
pub fn free_space(config: &Configuration) -> Scene {
    config.apply(Scene {
        fluid: Fluid {
            spacing: Some(0.01),
            ..Fluid::default()
        },
        viscosity: Some(Viscosity::new(0.05)),
        surface_tension: Some(SurfaceTension::muller2003(0.07, 1.0)),
        gravity: Vec3::ZERO,
        ..Scene::default()
    })
}

/// The dam break of about `particles` particles, jittered, with surface tension.
pub fn dam_break(config: &Configuration, particles: usize) -> Scene {
    let mut scene = sph_core::presets::dam_break(particles);
    scene.surface_tension = Some(SurfaceTension::muller2003(WATER_SURFACE_TENSION, 7.065));
    scene.blocks[0].jitter = 0.1;
    config.apply(scene)
}

/// Everything a simulation's future depends on and a caller can read, for bitwise comparison.
#[derive(Debug, PartialEq)]
pub struct State {
    pub time: f64,
    pub positions: Vec<Vec3>,
    pub velocities: Vec<Vec3>,
    pub densities: Vec<f32>,
    pub pressures: Vec<f32>,
    pub ids: Vec<u32>,
    pub collider_forces: Vec<Vec3>,
    pub diagnostics: Diagnostics,
}

impl State {
    pub fn of(sim: &Simulation) -> Self {
        Self {
            time: sim.time(),
            positions: sim.positions().to_vec(),
            velocities: sim.velocities().to_vec(),
            densities: sim.densities().to_vec(),
            pressures: sim.pressures().to_vec(),
            ids: sim.ids().to_vec(),
            collider_forces: sim.collider_forces().to_vec(),
            diagnostics: *sim.diagnostics(),
        }
    }
}

/// Runs `f` on a pool of `threads` threads.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// Whether every position, velocity, density and pressure is finite.
pub fn finite(sim: &Simulation) -> bool {
    sim.positions()
        .iter()
        .chain(sim.velocities())
        .all(|v| v.is_finite())
        && sim
            .densities()
            .iter()
            .chain(sim.pressures())
            .all(|v| v.is_finite())
}
