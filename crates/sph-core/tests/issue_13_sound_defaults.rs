//! Issue 13, sound defaults: each test is named after the item of the issue it pins. The
//! particle distribution is looked at directly: the fraction of particles with another closer
//! than a tenth of a spacing (clumping, pairing, stacking), particles at one point, and
//! particles on the wrong side of a collider.

use sph_core::boundary::{BoundaryModel, Collider, Shape, Side};
use sph_core::forces::Viscosity;
use sph_core::kernel::SmoothingKernel;
use sph_core::pressure::{Dfsph, Muller2003, PressureModel, Tait};
use sph_core::scene::{Block, Emitter, Fluid};
use sph_core::simulation::Checkpoint;
use sph_core::timestep::TimeStepLimit;
use sph_core::{Scene, Simulation, SphError, Vec3};

const SPACING: f32 = 0.01;

/// Every solver with every default it has: kernel, pressure force, boundary.
fn solvers() -> [(&'static str, PressureModel); 3] {
    [
        (
            "Müller",
            PressureModel::Muller2003(Muller2003 {
                stiffness: 100.0,
                allow_negative: false,
            }),
        ),
        (
            "Tait",
            PressureModel::Tait(Tait {
                speed_of_sound: 10.0,
                ..Tait::default()
            }),
        ),
        ("DFSPH", PressureModel::Dfsph(Dfsph::default())),
    ]
}

/// `scenes/hydrostatic.toml` at half its resolution: 10³ particles at rest in a closed tank.
fn resting_tank(pressure: PressureModel) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(SPACING),
            ..Fluid::default()
        },
        pressure,
        viscosity: Some(Viscosity::new(0.05)),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.1))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(0.1, 0.14, 0.1))],
        ..Scene::default()
    }
}

/// Particles closer than this (m) are at one point to the kernels (a millionth of a spacing).
fn coincident(sim: &Simulation) -> usize {
    sim.close_particles(1e-6 * sim.resolution().spacing)
}

fn close_fraction(sim: &Simulation) -> f64 {
    sim.close_particles(0.1 * sim.resolution().spacing) as f64 / sim.len().max(1) as f64
}

/// The message of a refused scene, which must name `field`.
fn refused(scene: Scene, field: &str) -> String {
    let message = match Simulation::new(scene) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a scene with a bad {field} was accepted"),
    };
    assert!(message.contains(field), "{message}");
    message
}

#[test]
fn item_1_the_default_kernel_keeps_a_resting_tank_a_lattice_with_every_solver() {
    let scene = Scene::default();
    assert_eq!(scene.resolution().kernel, SmoothingKernel::WendlandC2);
    for (name, pressure) in solvers() {
        let mut sim = Simulation::new(resting_tank(pressure)).unwrap();
        for _ in 0..10 {
            sim.advance(0.05).unwrap();
            assert_eq!(coincident(&sim), 0, "{name} at {} s", sim.time());
            assert_eq!(sim.particles_on_wrong_side(), 0, "{name}");
        }
        println!(
            "{name}: {:.2} % within 0.1 spacing after 0.5 s",
            100.0 * close_fraction(&sim)
        );
        assert!(close_fraction(&sim) <= 0.01, "{name}: the fluid clumps");
    }
}

/// The pairing instability the issue measured (7,721 of 8,000 particles within 0.1 spacing
/// after 1 s with poly6) is the reason the default is not poly6: a regression that made it
/// the default again would show here as a resting tank that clumps.
#[test]
fn item_1_poly6_still_clumps_a_resting_tank() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.fluid.kernel = Some(SmoothingKernel::Poly6);
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.5).unwrap();
    assert!(close_fraction(&sim) > 0.1, "{}", close_fraction(&sim));
}

#[test]
fn item_2_the_projection_never_stacks_particles_in_a_corner() {
    for (name, pressure) in solvers().into_iter().take(2) {
        let mut scene = resting_tank(pressure);
        scene.boundary = BoundaryModel::Collide;
        let mut sim = Simulation::new(scene).unwrap();
        for _ in 0..20 {
            sim.advance(0.05).unwrap();
            assert_eq!(coincident(&sim), 0, "{name}, collide, at {} s", sim.time());
        }
    }
}

#[test]
fn item_2_a_block_through_a_wall_is_refused_and_one_touching_it_is_parted() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks = vec![Block::cuboid(Vec3::splat(-0.01), Vec3::splat(0.05))];
    let message = refused(scene.clone(), "blocks[0].region");
    assert!(
        message.contains("outside container colliders[0]"),
        "{message}"
    );
    scene.blocks = vec![Block::cuboid(Vec3::splat(1.0), Vec3::splat(1.1))];
    refused(scene.clone(), "blocks[0].region");
    // Overlapping by half a spacing puts the first layer's centres on the walls: accepted (not
    // past them), and the projection must not stack them on the next layer.
    for boundary in [BoundaryModel::Collide, BoundaryModel::Particles] {
        scene.blocks = vec![Block::cuboid(Vec3::splat(-0.005), Vec3::splat(0.05))];
        scene.boundary = boundary;
        let mut sim = Simulation::new(scene.clone()).unwrap();
        for _ in 0..10 {
            sim.advance(0.02).unwrap();
            assert_eq!(coincident(&sim), 0, "{boundary:?} at {} s", sim.time());
        }
        println!(
            "{boundary:?}: max speed {:.2} m/s",
            sim.diagnostics().max_speed
        );
    }
}

#[test]
fn item_3_boundary_particles_are_the_default_for_every_solver() {
    assert_eq!(Scene::default().boundary, BoundaryModel::Particles);
    for (name, pressure) in solvers() {
        let sim = Simulation::new(resting_tank(pressure)).unwrap();
        assert!(sim.boundary_particle_count() > 0, "{name}");
    }
}

#[test]
fn item_5_an_emitter_budget_is_bounded() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks.clear();
    scene.emitters = vec![Emitter {
        origin: Vec3::new(0.05, 0.12, 0.05),
        direction: Vec3::NEG_Y,
        radius: 0.01,
        speed: 0.5,
        max_particles: usize::MAX - 9,
        start: 0.0,
        stop: None,
    }];
    refused(scene.clone(), "emitters[0].max_particles");
    // Within the count but beyond any memory: 10⁹ particles at about 1 KiB each.
    scene.emitters[0].max_particles = 1_000_000_000;
    scene.max_particles = 1_000_000_000;
    if sph_core::memory::physical_memory().is_some_and(|m| m < 1e12) {
        let message = refused(scene, "max_particles");
        assert!(message.contains("GB"), "{message}");
    }
}

#[test]
fn item_7_supports_counts_and_steps_that_imply_unbounded_work_are_refused() {
    let tait = solvers()[1].1;
    let mut wide = resting_tank(tait);
    wide.fluid.support_radius = Some(1e12);
    refused(wide, "fluid.support_radius");

    // A 1 m tank at 0.2 mm: about 1.5e8 boundary particles, counted before any is made.
    let mut fine = resting_tank(tait);
    fine.fluid.spacing = Some(2e-4);
    fine.blocks = vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.002))];
    fine.colliders = vec![Collider::tank(Vec3::ZERO, Vec3::ONE)];
    let message = refused(fine, "max_particles");
    assert!(message.contains("boundary particles"), "{message}");

    let mut loud = resting_tank(PressureModel::Tait(Tait {
        speed_of_sound: 1e12,
        ..Tait::default()
    }));
    loud.time.max_dt = 0.005;
    let message = refused(loud, "time.min_dt");
    assert!(message.contains("speed of sound"), "{message}");
    let mut heavy = resting_tank(tait);
    heavy.gravity = Vec3::new(0.0, -1e12, 0.0);
    assert!(refused(heavy, "time.min_dt").contains("gravity"));
    let mut thick = resting_tank(tait);
    thick.viscosity = Some(Viscosity::new(1e12));
    assert!(refused(thick, "time.min_dt").contains("viscosity.mu"));
    let mut fast = resting_tank(tait);
    fast.blocks[0].velocity = Vec3::new(1e12, 0.0, 0.0);
    assert!(refused(fast, "time.min_dt").contains("block velocity"));
    let mut tiny = resting_tank(tait);
    tiny.colliders = vec![Collider::tank(Vec3::ZERO, Vec3::splat(1e-9))];
    refused(tiny, "blocks[0].region");
}

#[test]
fn item_7_advance_stops_with_an_error_naming_its_limit_and_keeps_a_valid_state() {
    let tait = solvers()[1].1;
    let mut scene = resting_tank(tait);
    scene.time.max_substeps = 50;
    let mut sim = Simulation::new(scene).unwrap();
    match sim.advance(1.0) {
        Err(SphError::TooManySubsteps { substeps, time, .. }) => {
            assert_eq!(substeps, 50);
            assert_eq!(time, sim.time());
        }
        other => panic!("expected TooManySubsteps, got {other:?}"),
    }
    assert_eq!(sim.diagnostics().steps, 50);
    sim.advance(0.01).unwrap();

    // Particles thrown together faster than any step can follow: the step collapses.
    let mut scene = resting_tank(tait);
    scene.time.min_dt = 1e-5;
    let mut sim = Simulation::new(scene).unwrap();
    let crushed: Vec<Vec3> = sim
        .positions()
        .iter()
        .map(|p| Vec3::splat(0.05) + (*p - Vec3::splat(0.05)) * 0.05)
        .collect();
    sim.set_positions(&crushed).unwrap();
    match sim.advance(0.1) {
        Err(SphError::StepTooShort {
            dt, min_dt, limit, ..
        }) => {
            assert!(dt < min_dt);
            assert_ne!(limit, TimeStepLimit::Remaining);
        }
        other => panic!("expected StepTooShort, got {other:?}"),
    }
    assert!(sim.positions().iter().all(|p| p.is_finite()));
}

/// A checkpoint as JSON, edited by `edit`, read back.
fn edited(checkpoint: &Checkpoint, edit: impl FnOnce(&mut serde_json::Value)) -> Checkpoint {
    let mut value = serde_json::to_value(checkpoint).unwrap();
    edit(&mut value);
    serde_json::from_value(value).unwrap()
}

fn refused_checkpoint(c: Checkpoint, field: &str) {
    match Simulation::from_checkpoint(c) {
        Err(e) => assert!(e.to_string().contains(field), "{e}"),
        Ok(_) => panic!("a checkpoint with a bad {field} was resumed"),
    }
}

#[test]
fn item_8_checkpoints_are_validated_like_scenes() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks = vec![Block::cuboid(Vec3::ZERO, Vec3::new(0.1, 0.05, 0.1))];
    scene.emitters = vec![Emitter {
        origin: Vec3::new(0.05, 0.12, 0.05),
        direction: Vec3::NEG_Y,
        radius: 0.01,
        speed: 0.5,
        max_particles: 200,
        start: 0.0,
        stop: None,
    }];
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.05).unwrap();
    let c = sim.checkpoint();
    assert!(Simulation::from_checkpoint(c.clone()).is_ok());
    refused_checkpoint(
        edited(&c, |v| v["scene"]["gravity"][1] = (-20.0).into()),
        "checkpoint.scene",
    );
    refused_checkpoint(
        edited(&c, |v| v["ids"][1] = v["ids"][0].clone()),
        "checkpoint.ids",
    );
    refused_checkpoint(
        edited(&c, |v| v["next_id"] = u32::MAX.into()),
        "checkpoint.next_id",
    );
    refused_checkpoint(
        edited(&c, |v| v["positions"][1] = v["positions"][0].clone()),
        "checkpoint.positions",
    );
    refused_checkpoint(
        edited(&c, |v| {
            v["positions"][0] = serde_json::json!([5.0, 5.0, 5.0])
        }),
        "checkpoint.positions",
    );
    refused_checkpoint(edited(&c, |v| v["time"] = (-1e6).into()), "checkpoint.time");
    refused_checkpoint(
        edited(&c, |v| v["emitters"][0]["travel"] = 1e39.into()),
        "checkpoint.emitters[0]",
    );
}

#[test]
fn item_9_a_scene_beyond_what_f32_resolves_is_refused() {
    let far = Vec3::new(1e5, 0.0, 0.0);
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks[0] = Block::cuboid(far, far + Vec3::splat(0.1));
    scene.colliders[0].translation += far;
    let message = refused(scene, "blocks[0]");
    assert!(message.contains("f32"), "{message}");
    // Ten metres out the same tank behaves as at the origin.
    let near = Vec3::new(10.0, 0.0, 0.0);
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks[0] = Block::cuboid(near, near + Vec3::splat(0.1));
    scene.colliders[0].translation += near;
    let mut there = Simulation::new(scene).unwrap();
    let mut here = Simulation::new(resting_tank(solvers()[1].1)).unwrap();
    there.advance(0.3).unwrap();
    here.advance(0.3).unwrap();
    // The settling flow is chaotic: the fastest particle differs by 12 % between two runs
    // whose positions differ by f32 rounding alone; at 1e5 m it was six times faster.
    let (a, b) = (there.diagnostics().max_speed, here.diagnostics().max_speed);
    assert!((a - b).abs() < 0.25 * b, "{a} m/s there, {b} m/s here");
    let (ea, eb) = (
        there.diagnostics().kinetic_energy,
        here.diagnostics().kinetic_energy,
    );
    assert!((ea - eb).abs() < 0.25 * eb, "{ea} J there, {eb} J here");
    assert_eq!(coincident(&there), 0);
}

#[test]
fn item_10_no_emitted_particle_ends_a_step_inside_a_collider() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks.clear();
    let nozzle = Emitter {
        origin: Vec3::new(0.2, 0.12, 0.05),
        direction: Vec3::NEG_Y,
        radius: 0.01,
        speed: 0.5,
        max_particles: 500,
        start: 0.0,
        stop: None,
    };
    scene.emitters = vec![nozzle];
    refused(scene.clone(), "emitters[0].origin");
    scene.emitters[0].origin = Vec3::new(0.05, 0.12, 0.05);
    let ball = Collider::new(
        Shape::Ball { radius: 0.015 },
        Vec3::new(0.02, 0.03, 0.02),
        Side::Obstacle,
    );
    scene.colliders.push(ball.clone());
    let mut inside = scene.clone();
    inside.colliders[1].translation = inside.emitters[0].origin;
    refused(inside, "emitters[0].origin");
    // A kinematic ball moved over the nozzle while it pours.
    let mut sim = Simulation::new(scene).unwrap();
    for k in 0..40 {
        if k == 10 {
            sim.set_collider_pose(1, Vec3::new(0.05, 0.115, 0.05), Vec3::ZERO)
                .unwrap();
        }
        sim.advance(0.005).unwrap();
        assert_eq!(sim.particles_on_wrong_side(), 0, "after {} s", sim.time());
    }
    assert!(sim.diagnostics().emitted > 0);
}

#[test]
fn item_11_a_scene_file_is_read_and_quoted_within_bounds() {
    let error = Scene::from_path("/dev/zero").unwrap_err().to_string();
    assert!(error.contains("MiB"), "{error}");
    let garbage = format!("[fluid]\nspacing = {}\n", "x".repeat(1 << 20));
    let message = Scene::from_toml_str(&garbage).unwrap_err().to_string();
    assert!(message.len() < 5000, "a {} byte message", message.len());
}

#[test]
fn item_12_a_refused_step_leaves_the_step_limits_as_they_were() {
    let mut sim = Simulation::new(resting_tank(solvers()[1].1)).unwrap();
    sim.advance(0.02).unwrap();
    let before = sim.time_step_limits();
    assert!(matches!(
        sim.step(1.0),
        Err(SphError::UnstableTimeStep { .. })
    ));
    assert_eq!(sim.time_step_limits(), before);
}

#[test]
fn item_12_advance_ends_on_its_target_time_exactly() {
    let mut sim = Simulation::new(resting_tank(solvers()[1].1)).unwrap();
    sim.advance(0.5).unwrap();
    assert_eq!(sim.time(), 0.5);
    sim.advance_to(0.75).unwrap();
    assert_eq!(sim.time(), 0.75);
}

#[test]
fn item_12_numbers_in_messages_have_few_digits() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.time.cfl = 1e38;
    scene.blocks[0].velocity = Vec3::splat(3.4e38);
    let message = refused(scene, "time.cfl");
    let longest = message
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest <= 12, "a {longest}-digit number in: {message}");
}

/// Issue 13's probe: a nozzle as wide as a ball obstacle, centred on the ball, was accepted
/// (parry projects a ball's centre to NaN, which read as "not inside") and poured onto it.
#[test]
fn item_10_a_nozzle_at_an_obstacles_centre_is_refused() {
    let mut scene = resting_tank(solvers()[1].1);
    scene.blocks.clear();
    let centre = Vec3::new(0.05, 0.05, 0.05);
    scene.colliders.push(Collider::new(
        Shape::Ball { radius: 0.02 },
        centre,
        Side::Obstacle,
    ));
    scene.emitters = vec![Emitter {
        origin: centre,
        direction: Vec3::NEG_Y,
        radius: 0.02,
        speed: 0.5,
        max_particles: 500,
        start: 0.0,
        stop: None,
    }];
    refused(scene, "emitters[0].origin");
}

/// Issue 13's probe: `mass = 1000` kg at a 2 cm spacing passed validation and overflowed the
/// pressure to a non-finite position on the first substep.
#[test]
fn item_7_a_mass_far_from_the_rest_density_is_refused() {
    for mass in [1000.0, 1e-12, 0.5 * 1e-3] {
        let mut scene = resting_tank(solvers()[1].1);
        scene.fluid.mass = Some(mass);
        let message = refused(scene, "fluid.mass");
        assert!(message.contains("within 10 %"), "{message}");
    }
}

/// The tolerance on a set mass admits `ρ₀d³`, the mass a user takes from the spacing, for every
/// kernel and every support from 1.8 to 10 spacings (Wendland C2 at 1.7 undersamples its
/// lattice: `ρ₀d³` is 10.2 % over the calibrated mass there, 26 % at 1.5).
#[test]
fn item_7_the_mass_of_a_spacing_cube_of_water_is_accepted() {
    let kernels = [
        SmoothingKernel::Poly6,
        SmoothingKernel::CubicSpline,
        SmoothingKernel::WendlandC2,
    ];
    for kernel in kernels {
        for ratio in [1.8, 2.0, 2.5, 3.0, 5.0, 10.0] {
            let mut scene = resting_tank(solvers()[1].1);
            scene.fluid.kernel = Some(kernel);
            scene.fluid.support_ratio = ratio;
            scene.fluid.mass = Some(1000.0 * SPACING.powi(3));
            if let Err(e) = scene.validate() {
                panic!("{kernel:?} at h/d = {ratio}: {e}");
            }
        }
    }
}

/// Issue 13's probe: a checkpoint with one position removed was reported as having too many
/// velocities, under "invalid scene".
#[test]
fn item_8_a_checkpoint_whose_particle_arrays_disagree_names_them_all() {
    let mut sim = Simulation::new(resting_tank(solvers()[1].1)).unwrap();
    sim.advance(0.01).unwrap();
    let c = edited(&sim.checkpoint(), |v| {
        v["positions"].as_array_mut().unwrap().pop();
    });
    match Simulation::from_checkpoint(c) {
        Err(e @ SphError::InvalidCheckpoint(_)) => {
            let message = e.to_string();
            assert!(message.contains("checkpoint.positions"), "{message}");
            assert!(
                message.contains("999 positions, 1000 velocities, 1000 ids"),
                "{message}"
            );
        }
        other => panic!("expected InvalidCheckpoint, got {other:?}"),
    }
}
