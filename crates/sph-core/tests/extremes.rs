//! Hard cases for every solver and boundary model: a lattice jittered by half a spacing, a block
//! fired at a wall near the speed of sound, one particle and none. Each stays finite and inside
//! its tank.

use sph_core::boundary::{BoundaryModel, Collider};
use sph_core::constants::GRAVITY;
use sph_core::pressure::{Dfsph, Muller2003, PressureModel, Tait};
use sph_core::scene::{Block, Fluid};
use sph_core::{Scene, Simulation, Vec3};

const TANK: f32 = 0.3;
const SPACING: f32 = 0.02;
const C: f32 = 20.0;

fn solvers() -> Vec<(&'static str, PressureModel, BoundaryModel)> {
    let tait = PressureModel::Tait(Tait {
        speed_of_sound: C,
        ..Tait::default()
    });
    let muller = PressureModel::Muller2003(Muller2003 {
        stiffness: C * C,
        allow_negative: false,
    });
    let dfsph = PressureModel::Dfsph(Dfsph::default());
    vec![
        ("Müller, collide", muller, BoundaryModel::Collide),
        ("Tait, collide", tait, BoundaryModel::Collide),
        ("Tait, particles", tait, BoundaryModel::Particles),
        ("DFSPH, particles", dfsph, BoundaryModel::Particles),
    ]
}

fn tank_scene(pressure: PressureModel, boundary: BoundaryModel, blocks: Vec<Block>) -> Scene {
    let mut scene = Scene {
        fluid: Fluid {
            spacing: Some(SPACING),
            ..Fluid::default()
        },
        pressure,
        blocks,
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::splat(TANK))],
        boundary,
        ..Scene::default()
    };
    scene.viscosity = Some(sph_core::forces::Viscosity::new(0.01));
    scene
}

/// Every position and velocity finite and every particle inside the tank.
fn assert_sane(sim: &Simulation, case: &str) {
    for (x, v) in sim.positions().iter().zip(sim.velocities()) {
        assert!(x.is_finite() && v.is_finite(), "{case}: non-finite state");
        assert!(
            x.cmpge(Vec3::ZERO).all() && x.cmple(Vec3::splat(TANK)).all(),
            "{case}: a particle at {x} left the tank"
        );
    }
}

#[test]
fn a_lattice_jittered_by_half_a_spacing_settles() {
    for (name, pressure, boundary) in solvers() {
        let mut block = Block::cuboid(Vec3::ZERO, Vec3::new(TANK, 0.1, TANK));
        block.jitter = 0.5;
        block.seed = 7;
        let mut sim = Simulation::new(tank_scene(pressure, boundary, vec![block])).unwrap();
        let mut peak = 0.0f64;
        for _ in 0..25 {
            let d = *sim.advance(0.02).unwrap();
            assert_sane(&sim, name);
            peak = peak.max(d.kinetic_energy);
        }
        let d = sim.diagnostics();
        // The column's potential energy scale, m g H/2 over all particles.
        let scale = sim.len() as f64 * sim.resolution().mass as f64 * GRAVITY * 0.05;
        println!(
            "{name}: peak kinetic energy {:.2e} of mgH/2, after 0.5 s {:.2e}",
            peak / scale,
            d.kinetic_energy / scale
        );
        // The overlaps store pressure energy that the first steps release; after that the
        // motion must die down, not grow (measured: to 0.29 of the peak or less by 0.5 s).
        assert!(
            d.kinetic_energy < 0.5 * peak,
            "{name}: kinetic energy {:.2e} J after a peak of {peak:.2e} J",
            d.kinetic_energy
        );
    }
}

#[test]
fn a_block_fired_at_a_wall_near_the_speed_of_sound_stays_in_the_tank() {
    for (name, pressure, boundary) in solvers() {
        for fraction in [0.1f32, 0.3, 0.5] {
            let mut block = Block::cuboid(Vec3::new(0.1, 0.1, 0.1), Vec3::new(0.2, 0.2, 0.2));
            block.velocity = Vec3::new(fraction * C, 0.0, 0.0);
            let mut scene = tank_scene(pressure, boundary, vec![block]);
            scene.gravity = Vec3::ZERO;
            let mut sim = Simulation::new(scene).unwrap();
            let n = sim.len();
            for _ in 0..10 {
                sim.advance(0.01).unwrap();
                assert_sane(&sim, &format!("{name} at {fraction} c"));
            }
            assert_eq!(sim.len(), n);
        }
    }
}

#[test]
fn one_particle_and_none_step_like_any_other_scene() {
    for (name, pressure, boundary) in solvers() {
        let mut empty = Simulation::new(tank_scene(pressure, boundary, vec![])).unwrap();
        empty.advance(0.1).unwrap();
        assert!(empty.is_empty() && empty.time() > 0.099, "{name}");
        assert_eq!(empty.diagnostics().kinetic_energy, 0.0);
        let mut one = Simulation::new(tank_scene(pressure, boundary, vec![])).unwrap();
        one.add_particles(&[Vec3::new(0.15, 0.2, 0.15)], &[Vec3::ZERO])
            .unwrap();
        one.advance(1.0).unwrap();
        assert_sane(&one, name);
        // It fell and rests on the floor.
        assert!(
            one.positions()[0].y < 0.02,
            "{name}: at {}",
            one.positions()[0]
        );
    }
}

/// All particles at one point: refused, naming the argument, and nothing changes. The same
/// 216 particles packed into a cube a tenth of a spacing wide (density ~10³ ρ₀ by the kernel
/// sum) blow apart but stay finite and inside the tank, once `time.min_dt` lets the steps
/// follow them (with the default, `advance` may stop, naming the limit, at a valid state).
#[test]
fn particles_at_one_point_are_refused_and_a_crushed_cube_stays_in_the_tank() {
    for (case, pressure, boundary) in solvers() {
        let mut scene = tank_scene(pressure, boundary, vec![]);
        scene.time.min_dt = 1e-12;
        let mut sim = Simulation::new(scene).unwrap();
        let centre = Vec3::splat(0.5 * TANK);
        let refused = sim.add_particles(&[centre; 200], &[Vec3::ZERO; 200]);
        let message = refused.expect_err(case).to_string();
        assert!(
            message.contains("positions") && message.contains("distinct"),
            "{message}"
        );
        assert_eq!(sim.len(), 0, "{case}");
        let step = 0.1 * SPACING / 6.0;
        let crushed: Vec<Vec3> = (0..216)
            .map(|i| centre + step * Vec3::new((i % 6) as f32, (i / 6 % 6) as f32, (i / 36) as f32))
            .collect();
        sim.add_particles(&crushed, &vec![Vec3::ZERO; crushed.len()])
            .unwrap();
        for _ in 0..10 {
            sim.advance(0.02).unwrap_or_else(|e| panic!("{case}: {e}"));
            assert_sane(&sim, case);
        }
        println!(
            "{case}: crushed cube after 0.2 s: {} steps, max speed {:.2} m/s",
            sim.diagnostics().steps,
            sim.diagnostics().max_speed
        );
    }
}
