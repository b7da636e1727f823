//! A million particles: the simulation builds and steps, and the heap it holds per particle is
//! reported and bounded.

use peak_alloc::PeakAlloc;
use sph_core::boundary::{BoundaryModel, Collider};
use sph_core::pressure::{Dfsph, PressureModel, Tait};
use sph_core::scene::{Block, Fluid};
use sph_core::{Scene, Simulation, Vec3};
use sph_study::measure::peak_memory;

#[global_allocator]
static ALLOCATOR: PeakAlloc = PeakAlloc;

/// 100³ particles at 1 cm in a 2 × 1.5 × 1 m tank.
fn million(pressure: PressureModel, boundary: BoundaryModel) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(0.01),
            ..Fluid::default()
        },
        pressure,
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(1.0))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(2.0, 1.5, 1.0))],
        boundary,
        ..Scene::default()
    }
}

/// Builds the scene and takes two steps; returns the particles and the peak heap per particle
/// (bytes) above what was held before.
fn peak_per_particle(scene: Scene) -> (usize, f64) {
    let (n, peak) = peak_memory(&ALLOCATOR, || {
        let mut sim = Simulation::new(scene).unwrap();
        for _ in 0..2 {
            let (_, dt) = sph_core::timestep::tightest(&sim.time_step_limits());
            sim.step(dt.min(1e-3)).unwrap();
        }
        assert!(sim.positions().iter().all(|p| p.is_finite()));
        sim.len()
    });
    (n, peak as f64 / n as f64)
}

/// The arrays a state-equation step holds per particle: about 20 fields of 4–12 bytes, the
/// grid's cell order and the neighbour lists (~30–60 neighbours × 4 bytes): about 0.5 kB. DFSPH
/// adds per-pair gradients (12 bytes per neighbour and its scratch).
#[test]
fn a_million_particles_step_within_their_memory_budget() {
    let tait = PressureModel::Tait(Tait {
        speed_of_sound: 44.0,
        ..Tait::default()
    });
    let dfsph = PressureModel::Dfsph(Dfsph::default());
    for (name, scene, budget) in [
        (
            "Tait, collide",
            million(tait, BoundaryModel::Collide),
            1024.0,
        ),
        (
            "DFSPH, particles",
            million(dfsph, BoundaryModel::Particles),
            2048.0,
        ),
    ] {
        let (n, bytes) = peak_per_particle(scene);
        println!("{name}: {n} particles, peak heap {bytes:.0} bytes per particle");
        assert_eq!(n, 1_000_000);
        assert!(bytes < budget, "{name}: {bytes:.0} bytes per particle");
    }
}
