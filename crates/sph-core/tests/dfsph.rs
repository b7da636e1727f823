//! DFSPH: it keeps density at rest to its tolerance and survives degenerate inputs (its
//! determinism and resumption are tested with every solver's, in `every_solver.rs`).

mod common;

use common::finite;
use sph_core::boundary::{BoundaryModel, Collider};
use sph_core::constants::GRAVITY;
use sph_core::pressure::{Dfsph, PressureForce, PressureModel, Tait};
use sph_core::scene::{Block, Fluid};
use sph_core::timestep::tightest;
use sph_core::{Scene, Simulation, SphError, Vec3};

fn dfsph_scene(spacing: f32) -> Scene {
    sph_core::presets::dfsph_dam_break(spacing)
}

/// Free space (no colliders), DFSPH, gravity: the degenerate cases.
fn free_dfsph() -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(0.02),
            ..Fluid::default()
        },
        pressure: PressureModel::Dfsph(Dfsph::default()),
        ..Scene::default()
    }
}

#[test]
fn an_isolated_particle_falls_freely_instead_of_dividing_by_zero() {
    // Regression: DFSPH's factor 1/(|Σ m∇W|² + Σ|m∇W|²) has a zero denominator for a particle
    // with no neighbours, a known crash in other engines.
    let mut sim = Simulation::new(free_dfsph()).unwrap();
    sim.add_particles(&[Vec3::new(0.0, 1.0, 0.0)], &[Vec3::ZERO])
        .unwrap();
    sim.advance(0.5).unwrap();
    assert!(finite(&sim));
    let v = sim.velocities()[0];
    assert!(
        (v.y + GRAVITY as f32 * 0.5).abs() < 1e-3,
        "free fall gives {v}"
    );
    assert_eq!(sim.pressures()[0], 0.0);
}

#[test]
fn a_single_layer_on_a_floor_stays_finite_and_in_the_tank() {
    let d = 0.02;
    let scene = Scene {
        fluid: Fluid {
            spacing: Some(d),
            ..Fluid::default()
        },
        pressure: PressureModel::Dfsph(Dfsph::default()),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::new(0.4, d, 0.4))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(0.4, 0.2, 0.4))],
        boundary: BoundaryModel::Particles,
        ..Scene::default()
    };
    let mut sim = Simulation::new(scene).unwrap();
    assert_eq!(sim.len(), 400);
    for _ in 0..20 {
        sim.advance(0.05).unwrap();
        assert!(finite(&sim));
        assert!(sim.positions().iter().all(|p| p.y > 0.0 && p.y < 0.2));
    }
    assert!(sim.diagnostics().max_speed < 0.5, "{:?}", sim.diagnostics());
}

#[test]
fn every_step_of_a_dam_break_meets_the_density_tolerance() {
    let mut sim = Simulation::new(dfsph_scene(0.04)).unwrap();
    let tolerance = Dfsph::default().density_tolerance;
    let (mut steps, mut worst, mut iterations) = (0, 0.0f32, 0u64);
    while sim.time() < 1.0 {
        let d = one_step(&mut sim);
        assert!(
            d.pressure_solve.error <= tolerance,
            "t = {:.3} s: density error {} after {} iterations",
            d.time,
            d.pressure_solve.error,
            d.pressure_solve.iterations
        );
        worst = worst.max(d.pressure_solve.error);
        iterations += d.pressure_solve.iterations as u64;
        steps += 1;
    }
    println!(
        "{steps} steps, worst solver density error {:.4} %, {:.1} iterations per step",
        100.0 * worst,
        iterations as f64 / steps as f64
    );
}

/// One step of the length the limits give now, so that every step's report is seen.
fn one_step(sim: &mut Simulation) -> sph_core::Diagnostics {
    let dt = stable_step(sim);
    *sim.step(dt).unwrap()
}

/// The longest step the limits and `time.max_dt` allow now, s.
fn stable_step(sim: &Simulation) -> f32 {
    tightest(&sim.time_step_limits())
        .1
        .min(sim.scene().time.max_dt)
}

#[test]
fn steps_are_milliseconds_long_where_weakly_compressible_ones_are_tenths() {
    let mut dfsph = Simulation::new(dfsph_scene(0.04)).unwrap();
    dfsph.advance(0.3).unwrap();
    let d = dfsph.diagnostics();
    let mut tait = dfsph_scene(0.04);
    tait.pressure = PressureModel::Tait(Tait {
        speed_of_sound: 10.0 * (2.0 * GRAVITY as f32 * 0.4).sqrt(),
        ..Tait::default()
    });
    let mut tait = Simulation::new(tait).unwrap();
    tait.advance(0.3).unwrap();
    println!(
        "after 0.3 s: DFSPH {} steps (last {:.2e} s, {:?}), Tait {} steps (last {:.2e} s, {:?})",
        d.steps,
        d.dt,
        d.limit,
        tait.diagnostics().steps,
        tait.diagnostics().dt,
        tait.diagnostics().limit
    );
    assert!(d.dt > 1e-3, "DFSPH step {}", d.dt);
    assert!(
        tait.diagnostics().dt < 1e-3,
        "Tait step {}",
        tait.diagnostics().dt
    );
    assert!(tait.diagnostics().steps > 3 * d.steps);
}

#[test]
fn settings_out_of_range_are_named() {
    let mut scene = dfsph_scene(0.04);
    scene.pressure = PressureModel::Dfsph(Dfsph {
        density_tolerance: 0.0,
        divergence_tolerance: f32::NAN,
        max_iterations: 0,
        divergence: true,
    });
    scene.pressure_force = PressureForce::Muller2003;
    let message = match Simulation::new(scene) {
        Err(e @ SphError::InvalidScene(_)) => e.to_string(),
        other => panic!("expected a scene error, got {other:?}"),
    };
    for field in [
        "pressure.density_tolerance",
        "pressure.divergence_tolerance",
        "pressure.max_iterations",
        "pressure_force",
    ] {
        assert!(message.contains(field), "{field} missing from: {message}");
    }
}

#[test]
fn a_dfsph_scene_reads_from_toml() {
    let scene = Scene::from_toml_str(
        r#"
        boundary = "particles"
        [fluid]
        spacing = 0.05
        kernel = "wendland_c2"
        [pressure]
        model = "dfsph"
        density_tolerance = 0.001
        [[blocks]]
        region = { type = "box", min = [0.0, 0.0, 0.0], max = [0.2, 0.2, 0.2] }
        [[colliders]]
        side = "container"
        translation = [0.25, 0.25, 0.25]
        shape = { type = "cuboid", half_extents = [0.25, 0.25, 0.25] }
        "#,
    )
    .unwrap();
    let sim = Simulation::new(scene).unwrap();
    assert_eq!(
        sim.resolution().kernel,
        sph_core::kernel::SmoothingKernel::WendlandC2
    );
    assert!(matches!(
        sim.scene().pressure,
        PressureModel::Dfsph(Dfsph {
            density_tolerance: 0.001,
            max_iterations: 100,
            ..
        })
    ));
}

/// Regression: DFSPH's first step from rest was the full stable step, in which the solve ran
/// out of iterations building the pressure of a tall column, and a step cut short to land on
/// a sample time let the next one jump back to the full step; the halving that followed a
/// failed solve came too late. Martin & Moyce's column 48 layers tall (a/d = 24) in a tank as
/// deep as it is wide then had its bottom corner 42–60 % compressed within 16 ms and threw
/// particles at 3 m/s, twice the speed of a free fall from the column's top. Sampled every
/// 5 ms over the surge's first 60 ms, no particle may be compressed by more than 5 % (it
/// reaches about 1 % where the surge turns at the back wall's foot) or move faster than
/// Ritter's front on a dry bed, `2√(g·2a)` = 2.1 m/s, the fastest the collapse can drive it.
#[test]
fn a_tall_column_starts_without_crushing_its_bottom_corner() {
    let a = sph_core::constants::MARTIN_MOYCE_WIDTH;
    let mut scene = sph_core::presets::martin_moyce(a / 24.0, a);
    scene.pressure = PressureModel::Dfsph(Dfsph::default());
    let mut sim = Simulation::new(scene).unwrap();
    let rho0 = sim.resolution().rest_density;
    let ritter = 2.0 * (GRAVITY as f32 * 2.0 * a).sqrt();
    for k in 1..=12 {
        sim.advance_to(0.005 * k as f64).unwrap();
        let densest = sim.densities().iter().copied().fold(0.0f32, f32::max);
        let fastest = sim.diagnostics().max_speed;
        assert!(
            densest < 1.05 * rho0 && fastest < ritter,
            "t = {} ms: densest {densest} kg/m³, fastest {fastest} m/s after {} steps",
            5 * k,
            sim.diagnostics().steps
        );
    }
}

/// Regression (review of the start-from-rest control): its first step, a sixteenth of the
/// stable one, fell under a `time.min_dt` the scene was accepted with, and the first
/// `advance` failed; and with `max_iterations = 3` every solve (which runs at least two
/// iterations) counted as heavy, so the step never grew from that sixteenth.
#[test]
fn the_start_from_rest_respects_min_dt_and_a_small_iteration_cap() {
    let mut scene = dfsph_scene(0.04);
    scene.time.min_dt = 1e-3;
    scene.time.max_dt = 2e-3;
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.02).unwrap();
    assert!(sim.diagnostics().dt >= 1e-3, "{:?}", sim.diagnostics());

    let mut scene = dfsph_scene(0.04);
    if let PressureModel::Dfsph(d) = &mut scene.pressure {
        d.max_iterations = 3;
    }
    let mut sim = Simulation::new(scene).unwrap();
    let stable = stable_step(&sim);
    sim.advance(0.1).unwrap();
    let d = sim.diagnostics();
    assert!(
        d.allowed_dt > 2.0 * stable / 16.0,
        "{d:?}: no longer than twice the first step, {} s",
        stable / 16.0
    );
}
