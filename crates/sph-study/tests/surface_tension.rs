//! Akinci et al. (2013) surface tension: pairwise, so momentum is conserved; it pulls a cube
//! of water round; a tight cluster stays finite.

use sph_core::constants::WATER_SURFACE_TENSION;
use sph_core::forces::{SurfaceTension, SurfaceTensionModel};
use sph_core::scene::{Block, Fluid};
use sph_core::{Scene, Simulation, Vec3};
use sph_study::{Benchmark, Case, Metric, Solver, run_case};

fn free_blob(model: SurfaceTensionModel) -> Scene {
    let mut block = Block::cuboid(Vec3::ZERO, Vec3::splat(0.01));
    block.jitter = 0.2;
    Scene {
        fluid: Fluid {
            spacing: Some(0.001),
            ..Fluid::default()
        },
        surface_tension: Some(SurfaceTension {
            model,
            ..SurfaceTension::akinci2013(WATER_SURFACE_TENSION)
        }),
        gravity: Vec3::ZERO,
        blocks: vec![block],
        ..Scene::default()
    }
}

fn momentum(sim: &Simulation) -> Vec3 {
    sim.velocities().iter().copied().sum::<Vec3>() * sim.resolution().mass
}

/// Every term of Akinci's force is antisymmetric in the pair, so a free blob's momentum stays
/// at its start (zero) to rounding; Müller's colour-field force is not pairwise, and drifts.
#[test]
fn akinci_conserves_momentum_where_the_colour_field_does_not() {
    let mut drift = Vec::new();
    for model in [
        SurfaceTensionModel::Akinci2013,
        SurfaceTensionModel::Muller2003,
    ] {
        let mut sim = Simulation::new(free_blob(model)).unwrap();
        sim.advance(0.05).unwrap();
        let scale = sim.resolution().mass * sim.len() as f32 * sim.diagnostics().max_speed;
        drift.push(momentum(&sim).length() / scale);
    }
    println!(
        "momentum over M·v_max: Akinci {:.2e}, Müller {:.2e}",
        drift[0], drift[1]
    );
    // f32 sums over ~1000 particles round at ~1e-6 of the largest term.
    assert!(drift[0] < 1e-4, "Akinci drift {}", drift[0]);
    assert!(drift[1] > 10.0 * drift[0], "Müller drift {}", drift[1]);
}

/// A cube of water without gravity is pulled toward a sphere: after two Rayleigh periods less
/// than half of its cubic deformation is left.
#[test]
fn akinci_pulls_a_cube_round() {
    let case = Case::new(Benchmark::CubeToSphere, 5, Solver::Tait);
    let outcome = run_case(&case).unwrap();
    let left = outcome.metrics[&Metric::CubeDeformation];
    println!("{case}: cubic deformation left {left:.3}");
    assert!(outcome.failure.is_none(), "{:?}", outcome.failure);
    assert!(left < 0.5, "{left}");
}

#[test]
fn a_tight_cluster_with_akinci_stays_finite() {
    let mut scene = free_blob(SurfaceTensionModel::Akinci2013);
    scene.blocks.clear();
    let mut sim = Simulation::new(scene).unwrap();
    let cluster: Vec<Vec3> = (0..16)
        .map(|i| Vec3::splat(0.3 + i as f32 * 1e-6))
        .collect();
    sim.add_particles(&cluster, &[Vec3::ZERO; 16]).unwrap();
    sim.advance(0.01).unwrap();
    assert!(
        sim.positions()
            .iter()
            .chain(sim.velocities())
            .all(|v| v.is_finite())
    );
}
