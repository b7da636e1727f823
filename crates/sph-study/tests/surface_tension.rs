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

/// Brackbill's force is not pairwise, but its sum over the fluid is taken out every step: the
/// free blob's momentum stays at zero to the rounding of the pairwise terms, under 1e-6 of
/// M·v_max (the floor of issue 19).
#[test]
fn brackbill_conserves_momentum() {
    let mut sim = Simulation::new(free_blob(SurfaceTensionModel::Brackbill1992)).unwrap();
    sim.advance(0.05).unwrap();
    let scale = sim.resolution().mass * sim.len() as f32 * sim.diagnostics().max_speed;
    let drift = momentum(&sim).length() / scale;
    println!("momentum over M·v_max: Brackbill {drift:.2e}");
    assert!(sim.diagnostics().max_speed > 1e-3, "the blob must move");
    assert!(drift < 1e-6, "Brackbill drift {drift}");
}

/// The continuum surface force holds a resting drop at Laplace's pressure and rings at
/// Rayleigh's frequency. At R/d = 10 with DFSPH the study measured 0.96 × 2σ/R and a frequency
/// 2.6 % off; the bounds are issue 19's floor (both within 10 %), which either older model
/// fails by far (Müller's colour field 4.3 ×, Akinci's cohesion 23 ×).
#[test]
fn brackbill_gives_laplace_and_rayleigh() {
    let case = Case {
        surface_tension: SurfaceTensionModel::Brackbill1992,
        ..Case::new(Benchmark::Droplet, 10, Solver::DfsphTight)
    };
    let outcome = run_case(&case).unwrap();
    assert!(outcome.failure.is_none(), "{:?}", outcome.failure);
    let ratio = outcome.metrics[&Metric::LaplaceRatio];
    let frequency = outcome.metrics[&Metric::Frequency];
    println!("{case}: p/(2σ/R) {ratio:.3}, frequency off by {frequency:.3}");
    assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
    assert!(frequency < 0.1, "{frequency}");
}

/// Regression (adversarial review of issue 19): a pair of particles along their normal has no
/// surface to fit a curvature to, and at `h/d` = 1.5 the fit divided rounding by rounding, so
/// the pair flew apart at 458 m/s. Now the fit needs tangential spread and the curvature is
/// held within the band's resolution: the pair may draw together, but slowly (under the
/// capillary speed √(σ/(ρ₀d)) ≈ 0.27 m/s, and here under 1 % of it).
#[test]
fn brackbill_leaves_a_pair_along_its_normal_at_rest() {
    let mut scene = free_blob(SurfaceTensionModel::Brackbill1992);
    scene.blocks.clear();
    scene.fluid.support_ratio = 1.5;
    scene.pressure = sph_core::pressure::PressureModel::Dfsph(Default::default());
    let mut sim = Simulation::new(scene).unwrap();
    let u = Vec3::new(0.5696, -0.1131, -0.042).normalize() * 0.58e-3;
    sim.add_particles(&[-u, u], &[Vec3::ZERO; 2]).unwrap();
    sim.advance(1e-3).unwrap();
    let speed = sim.diagnostics().max_speed;
    println!("pair at h/d = 1.5: {speed:.2e} m/s");
    assert!(speed < 2.7e-3, "{speed}");
}

/// Regression (adversarial review of issue 19): the force's sum was taken out of the whole
/// fluid, so two drops 2 cm apart traded their sampling noise and pushed each other at 3–4
/// mm/s. Now each body of fluid balances its own: each drop's momentum stays at zero to
/// rounding, under 1e-6 of its M·v_max.
#[test]
fn brackbill_balances_each_drop_on_its_own() {
    let mut scene = free_blob(SurfaceTensionModel::Brackbill1992);
    scene.blocks = vec![
        Block::cuboid(Vec3::ZERO, Vec3::new(0.008, 0.004, 0.008)),
        Block::cuboid(Vec3::new(0.026, 0.0, 0.0), Vec3::new(0.032, 0.006, 0.006)),
    ];
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.05).unwrap();
    let (mut a, mut b) = (Vec3::ZERO, Vec3::ZERO);
    for (x, v) in sim.positions().iter().zip(sim.velocities()) {
        if x.x < 0.017 { a += *v } else { b += *v }
    }
    let scale = sim.len() as f32 * sim.diagnostics().max_speed;
    println!(
        "drops' momentum over N·v_max: {:.2e}, {:.2e}",
        a.length() / scale,
        b.length() / scale
    );
    assert!(sim.diagnostics().max_speed > 1e-3, "the drops must move");
    assert!(
        a.length() < 1e-6 * scale && b.length() < 1e-6 * scale,
        "{a} {b}"
    );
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
