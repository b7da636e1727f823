//! Physical and numerical properties of the solver on small scenes.

use sph_core::boundary::{BoundaryModel, Collider, Shape, Side, glass_mesh};
use sph_core::constants::WATER_SURFACE_TENSION;
use sph_core::forces::{Interaction, SurfaceTension, Viscosity};
use sph_core::kernel::{DensityKernel, SmoothingKernel};
use sph_core::pressure::{PressureForce, PressureModel, Tait};
use sph_core::scene::{Block, Emitter, Fluid, KillBox, Region, lattice_mass};
use sph_core::{Scene, Simulation, SphError, Vec3};

/// A stiff, weightless scene with no walls, for conservation tests.
fn free_scene(pressure_force: PressureForce) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(0.01),
            ..Fluid::default()
        },
        pressure: PressureModel::Tait(Tait {
            speed_of_sound: 10.0,
            ..Tait::default()
        }),
        pressure_force,
        viscosity: Some(Viscosity::new(0.05)),
        gravity: Vec3::ZERO,
        ..Scene::default()
    }
}

fn jittered_block(min: Vec3, max: Vec3, jitter: f32, seed: u64) -> Block {
    Block {
        jitter,
        seed,
        ..Block::cuboid(min, max)
    }
}

fn momentum(sim: &Simulation) -> Vec3 {
    sim.velocities().iter().copied().sum::<Vec3>() * sim.resolution().mass
}

#[test]
fn symmetric_pressure_and_viscosity_conserve_momentum() {
    for gradient in [PressureForce::Monaghan1992, PressureForce::Muller2003] {
        let mut scene = free_scene(gradient);
        scene.blocks = vec![jittered_block(Vec3::ZERO, Vec3::splat(0.1), 0.3, 7)];
        let mut sim = Simulation::new(scene).unwrap();
        // Random velocities make viscosity act; the jitter makes pressure act.
        let v: Vec<Vec3> = sim
            .positions()
            .iter()
            .map(|p| Vec3::new((p.x * 91.0).sin(), (p.y * 57.0).cos(), (p.z * 33.0).sin()) * 0.3)
            .collect();
        sim.set_velocities(&v).unwrap();
        let before = momentum(&sim);
        for _ in 0..20 {
            sim.step(2e-4).unwrap();
        }
        let after = momentum(&sim);
        // f32 sums of ~1000 terms: relative rounding near 1e-5 of the momentum scale.
        let scale = sim.resolution().mass * 0.3 * sim.len() as f32;
        assert!(
            (after - before).length() < 1e-4 * scale,
            "{gradient:?}: momentum {before} -> {after} (scale {scale})"
        );
    }
}

#[test]
fn lattice_interior_has_rest_density() {
    // The textbook mass ρ₀d³ is off by how far the kernel's lattice sum at h = 2d is from
    // ∫W = 1 (measured: poly6 0.98 %, the cubic spline 0.003 %, Wendland C2 3.4 %).
    for (kernel, textbook) in [
        (SmoothingKernel::Poly6, 0.01),
        (SmoothingKernel::CubicSpline, 0.001),
        (SmoothingKernel::WendlandC2, 0.04),
    ] {
        let mut scene = free_scene(PressureForce::Monaghan1992);
        scene.fluid.kernel = Some(kernel);
        scene.blocks = vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.12))];
        let mut sim = Simulation::new(scene.clone()).unwrap();
        sim.step(1e-6).unwrap();
        let h = sim.resolution().support_radius;
        let interior =
            |p: &Vec3| p.cmpgt(Vec3::splat(h)).all() && p.cmplt(Vec3::splat(0.12 - h)).all();
        let rho0 = 1000.0;
        let worst = |sim: &Simulation| {
            sim.positions()
                .iter()
                .zip(sim.densities())
                .filter(|(p, _)| interior(p))
                .map(|(_, &r)| ((r - rho0) / rho0).abs())
                .fold(0.0f32, f32::max)
        };
        // The default mass is calibrated on the lattice: only f32 rounding remains.
        assert!(
            worst(&sim) < 1e-5,
            "{kernel:?}, calibrated mass: worst interior error {}",
            worst(&sim)
        );
        scene.fluid.mass = Some(rho0 * 0.01f32.powi(3));
        let mut sim = Simulation::new(scene).unwrap();
        sim.step(1e-6).unwrap();
        println!("{kernel:?}: mass ρ₀d³ gives {:.4} %", 100.0 * worst(&sim));
        assert!(
            worst(&sim) < textbook,
            "{kernel:?}, mass ρ₀d³: worst interior error {}",
            worst(&sim)
        );
    }
    let poly6 = DensityKernel::new(SmoothingKernel::Poly6, 0.02);
    let calibrated = lattice_mass(1000.0, 0.01, &poly6);
    assert!(
        (calibrated / (1000.0 * 1e-6) - 1.0).abs() < 0.01,
        "calibrated mass {calibrated}"
    );
}

fn dam_scene() -> Scene {
    let mut scene = sph_core::presets::dam_break(3000);
    scene.surface_tension = Some(SurfaceTension::muller2003(WATER_SURFACE_TENSION, 7.065));
    scene.blocks[0].jitter = 0.1;
    scene
}

#[test]
fn ids_stay_attached_to_particles_through_reordering() {
    let mut scene = free_scene(PressureForce::Monaghan1992);
    scene.blocks = vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.05))];
    let mut sim = Simulation::new(scene).unwrap();
    let start: Vec<(u32, Vec3)> = sim
        .ids()
        .iter()
        .copied()
        .zip(sim.positions().iter().copied())
        .collect();
    sim.step(1e-7).unwrap();
    for (id, p0) in start {
        let k = sim.ids().iter().position(|&i| i == id).unwrap();
        assert!(
            (sim.positions()[k] - p0).length() < 1e-6,
            "particle {id} moved from {p0}"
        );
    }
    let mut ids = sim.ids().to_vec();
    ids.sort_unstable();
    assert_eq!(ids, (0..sim.len() as u32).collect::<Vec<_>>());
}

#[test]
fn oversized_fixed_step_is_refused_and_changes_nothing() {
    let mut sim = Simulation::new(dam_scene()).unwrap();
    let before = (sim.positions().to_vec(), sim.time());
    let limits = sim.time_step_limits();
    let stable = limits.iter().map(|l| l.1).fold(f32::INFINITY, f32::min);
    match sim.step(10.0 * stable) {
        Err(SphError::UnstableTimeStep {
            limit, stable_dt, ..
        }) => {
            assert_eq!(limit, sph_core::timestep::TimeStepLimit::Acoustic);
            assert!(stable_dt > 0.0 && stable_dt < 10.0 * stable);
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!((sim.positions().to_vec(), sim.time()), before);
    sim.step(0.5 * stable).unwrap();
    assert!(sim.time() > 0.0);
}

#[test]
fn adaptive_advance_lands_on_target_and_respects_limits() {
    let mut sim = Simulation::new(dam_scene()).unwrap();
    let d = *sim.advance(0.05).unwrap();
    assert!((sim.time() - 0.05).abs() < 1e-9, "time {}", sim.time());
    assert!(d.substeps > 5);
    let acoustic = sim.time_step_limits()[0].1;
    assert!(
        d.dt <= 2.0 * acoustic,
        "last dt {} vs acoustic limit {acoustic}",
        d.dt
    );
}

#[test]
fn emitter_pours_its_budget_and_kill_box_removes() {
    let scene = Scene {
        fluid: Fluid {
            spacing: Some(0.01),
            ..Fluid::default()
        },
        emitters: vec![Emitter {
            origin: Vec3::new(0.0, 0.5, 0.0),
            direction: Vec3::new(0.0, -1.0, 0.0),
            radius: 0.02,
            speed: 1.0,
            max_particles: 100,
            start: 0.0,
            stop: None,
        }],
        kill_box: Some(KillBox {
            min: Vec3::splat(-1.0),
            max: Vec3::new(1.0, 1.0, 1.0),
        }),
        ..Scene::default()
    };
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.2).unwrap();
    let d = *sim.diagnostics();
    assert_eq!(d.emitted, 100, "budget");
    assert_eq!(sim.len(), 100);
    assert!(sim.velocities().iter().all(|v| v.y < 0.0));
    // Free fall from 0.5 m: after 1 s every particle is below y = −1 and removed.
    sim.advance(1.0).unwrap();
    assert_eq!(sim.len(), 0);
    assert_eq!(sim.diagnostics().removed, 100);
}

#[test]
fn interaction_point_attracts_and_repels() {
    let mut scene = free_scene(PressureForce::Monaghan1992);
    scene.blocks = vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.05))];
    let centre = Vec3::splat(0.025);
    for strength in [50.0f32, -50.0] {
        scene.interaction = Some(Interaction {
            position: centre + Vec3::X * 0.06,
            radius: 0.1,
            strength,
            sweep: None,
        });
        let mut sim = Simulation::new(scene.clone()).unwrap();
        sim.advance(0.01).unwrap();
        let mean_vx = sim.velocities().iter().map(|v| v.x).sum::<f32>() / sim.len() as f32;
        assert!(
            mean_vx * strength > 0.0,
            "strength {strength}: mean vx {mean_vx}"
        );
        sim.move_interaction(Vec3::ONE).unwrap();
        assert_eq!(sim.interaction().unwrap().position, Vec3::ONE);
    }
}

#[test]
fn moving_wall_pushes_fluid() {
    // How close each boundary model lets a particle's centre come to a wall, in spacings: the
    // projection holds it half a spacing off, or a quarter behind boundary particles, less what
    // parting two particles it brought together may take back (a hundredth).
    for (boundary, standoff) in [
        (BoundaryModel::Collide, 0.49),
        (BoundaryModel::Particles, 0.24),
    ] {
        let mut scene = free_scene(PressureForce::Monaghan1992);
        scene.blocks = vec![Block::cuboid(Vec3::new(0.0, 0.0, 0.0), Vec3::splat(0.05))];
        scene.boundary = boundary;
        let mut paddle = Collider::new(
            Shape::Cuboid {
                half_extents: Vec3::new(0.01, 0.1, 0.1),
            },
            Vec3::new(-0.0101, 0.025, 0.025),
            Side::Obstacle,
        );
        paddle.velocity = Vec3::new(0.5, 0.0, 0.0);
        scene.colliders = vec![paddle];
        let mut sim = Simulation::new(scene).unwrap();
        sim.advance(0.04).unwrap();
        let paddle_face = sim.collider_pose(0).unwrap().translation.x + 0.01;
        assert!(
            (paddle_face - 0.02).abs() < 1e-3,
            "paddle face at {paddle_face}"
        );
        let d = sim.resolution().spacing;
        let min_x = sim
            .positions()
            .iter()
            .map(|p| p.x)
            .fold(f32::INFINITY, f32::min);
        assert!(
            min_x >= paddle_face + standoff * d,
            "{boundary:?}: particle at {min_x} behind the paddle face {paddle_face}"
        );
        assert!(sim.velocities().iter().map(|v| v.x).sum::<f32>() > 0.0);
    }
}

#[test]
fn glass_mesh_keeps_water_inside_its_walls() {
    let (vertices, indices) = glass_mesh(0.05, 0.1, 0.006, 24);
    let glass = Shape::Glass {
        radius: 0.05,
        height: 0.1,
        thickness: 0.006,
        segments: 24,
    };
    for shape in [Shape::TriMesh { vertices, indices }, glass] {
        water_stays_in_the_glass(shape);
    }
}

/// A ball of water dropped into a glass: it splashes, and may throw drops over the rim, but no
/// particle ever ends a step inside the glass's wall or floor (a leak goes through them).
fn water_stays_in_the_glass(glass: Shape) {
    let scene = Scene {
        fluid: Fluid {
            spacing: Some(0.006),
            ..Fluid::default()
        },
        pressure: PressureModel::Tait(Tait {
            speed_of_sound: 8.0,
            ..Tait::default()
        }),
        viscosity: Some(Viscosity::new(0.05)),
        blocks: vec![Block::sphere(Vec3::new(0.0, 0.05, 0.0), 0.03)],
        colliders: vec![
            Collider::new(glass, Vec3::ZERO, Side::Obstacle),
            Collider::tank(Vec3::new(-0.2, -0.01, -0.2), Vec3::new(0.2, 0.3, 0.2)),
        ],
        ..Scene::default()
    };
    let mut sim = Simulation::new(scene).unwrap();
    let (outer, height, wall) = (0.05, 0.1, 0.006);
    for _ in 0..30 {
        sim.advance(0.01).unwrap();
        for p in sim.positions() {
            let radial = (p.x * p.x + p.z * p.z).sqrt();
            let in_wall = radial > outer - wall && radial < outer && p.y > 0.0 && p.y < height;
            let in_floor = radial < outer && p.y > 0.0 && p.y < wall;
            assert!(
                !(in_wall || in_floor),
                "particle at {p} inside the glass at t = {}",
                sim.time()
            );
        }
    }
}

#[test]
fn sphere_block_fills_its_ball() {
    let scene = Scene {
        blocks: vec![Block {
            region: Region::Sphere {
                center: Vec3::ONE,
                radius: 0.1,
            },
            ..Block::sphere(Vec3::ONE, 0.1)
        }],
        ..Scene::default()
    };
    let sim = Simulation::new(scene).unwrap();
    let expected = 4.0 / 3.0 * std::f32::consts::PI * 0.1f32.powi(3) / 0.02f32.powi(3);
    assert!(
        (sim.len() as f32 / expected - 1.0).abs() < 0.15,
        "{} particles, expected ≈ {expected}",
        sim.len()
    );
    assert!(sim.positions().iter().all(|p| p.distance(Vec3::ONE) <= 0.1));
}

#[test]
fn papers_water_preset_runs_in_a_tank() {
    // The paper's parameters: eq. 10 with the spiky kernel, k = 3, μ = 3.5, surface tension.
    let mut scene = sph_core::presets::muller2003_water();
    scene.blocks = vec![Block::cuboid(Vec3::ZERO, Vec3::new(0.3, 0.3, 0.3))];
    scene.colliders = vec![Collider::tank(Vec3::ZERO, Vec3::new(0.6, 0.6, 0.3))];
    let mut sim = Simulation::new(scene).unwrap();
    let n = sim.len();
    let e0 = sim.positions().iter().map(|p| p.y as f64).sum::<f64>();
    sim.advance(1.0).unwrap();
    let d = *sim.diagnostics();
    assert_eq!(d.particles, n);
    assert!(
        sim.positions()
            .iter()
            .all(|p| p.is_finite() && p.y >= 0.0 && p.x <= 0.6)
    );
    // Potential energy must have fallen (the block spreads), and the motion stays bounded.
    assert!(sim.positions().iter().map(|p| p.y as f64).sum::<f64>() < e0);
    assert!(d.max_speed < 5.0, "max speed {}", d.max_speed);
}

#[test]
fn advance_stops_between_substeps_when_asked_and_resumes_on_the_same_path() {
    let scene = sph_core::presets::dam_break(500);
    let mut whole = Simulation::new(scene.clone()).unwrap();
    whole.advance_to(0.01).unwrap();
    let mut parted = Simulation::new(scene).unwrap();
    let mut asked = 0;
    parted
        .advance_to_while(0.01, || {
            asked += 1;
            asked <= 3
        })
        .unwrap();
    assert_eq!(parted.diagnostics().substeps, 3);
    assert!(parted.time() < 0.01);
    parted.advance_to(0.01).unwrap();
    assert_eq!(parted.positions(), whole.positions());
}

/// A viewer's ticks: `advance_past_while` ends at or after each target, in the steps a run
/// toward a far target takes (none shortened to land on a tick), so in no more steps than
/// `advance_to` takes landing on every tick.
#[test]
fn advance_past_takes_whole_steps_and_ends_at_or_after_each_target() {
    let scene = sph_core::presets::dam_break(500);
    let mut past = Simulation::new(scene.clone()).unwrap();
    let mut landing = Simulation::new(scene.clone()).unwrap();
    let (mut steps_past, mut steps_landing) = (0, 0);
    for k in 1..=6 {
        let target = k as f64 / 60.0;
        let before = past.time();
        past.advance_past_while(target, || true).unwrap();
        steps_past += past.diagnostics().substeps;
        let last_dt = (past.time() - before) / f64::from(past.diagnostics().substeps.max(1));
        assert!(past.time() >= target, "tick {k} ends at {}", past.time());
        assert!(
            past.time() - target < 2.0 * last_dt,
            "tick {k} overshoots by {} s",
            past.time() - target
        );
        landing.advance_to(target).unwrap();
        steps_landing += landing.diagnostics().substeps;
    }
    let mut far = Simulation::new(scene).unwrap();
    let mut asked = 0;
    far.advance_to_while(10.0, || {
        asked += 1;
        asked <= steps_past
    })
    .unwrap();
    assert_eq!(far.time(), past.time());
    assert_eq!(far.positions(), past.positions());
    assert!(
        steps_past < steps_landing,
        "{steps_past} steps past the ticks, {steps_landing} landing on them"
    );
}

#[test]
fn an_inconsistent_checkpoint_is_refused() {
    let sim = Simulation::new(sph_core::presets::dam_break(100)).unwrap();
    let mut value = serde_json::to_value(sim.checkpoint()).unwrap();
    value["ids"].as_array_mut().unwrap().pop();
    let checkpoint: sph_core::simulation::Checkpoint = serde_json::from_value(value).unwrap();
    let err = Simulation::from_checkpoint(checkpoint)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("checkpoint"), "{err}");
}

#[test]
fn a_swept_interaction_field_moves_its_centre_and_the_fluid_with_it() {
    let field = Interaction {
        position: Vec3::new(0.1, 0.05, 0.1),
        radius: 0.05,
        strength: -80.0,
        sweep: Some(sph_core::forces::Sweep {
            amplitude: Vec3::new(0.05, 0.0, 0.0),
            period: 2.0,
        }),
    };
    assert_eq!(field.at(0.0).position, field.position);
    let quarter = field.at(0.5).position;
    assert!(
        (quarter - Vec3::new(0.15, 0.05, 0.1)).length() < 1e-6,
        "{quarter}"
    );
    let three_quarters = field.at(1.5).position;
    assert!((three_quarters - Vec3::new(0.05, 0.05, 0.1)).length() < 1e-6);

    let scene = Scene::from_toml_str(include_str!("../../../scenes/interact.toml")).unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.5).unwrap();
    // A quarter period in, the repelling centre is at x = 0.19 m and has cleared water from
    // around it; the mirror point x = 0.05 m, which it never visited, still holds water.
    let near = |c: Vec3| {
        sim.positions()
            .iter()
            .filter(|p| p.distance(c) < 0.04)
            .count()
    };
    let (at_centre, at_mirror) = (
        near(Vec3::new(0.19, 0.05, 0.08)),
        near(Vec3::new(0.05, 0.05, 0.08)),
    );
    assert!(
        at_centre < at_mirror / 2,
        "{at_centre} particles at the centre, {at_mirror} at its mirror"
    );
    assert_eq!(
        sim.interaction().unwrap().position,
        Vec3::new(0.12, 0.05, 0.08)
    );
}
