//! Boundary particles (Akinci et al. 2012): sampled evenly on every collider, they give fluid at
//! a wall its rest density, move with kinematic colliders and report the force on each.

use sph_core::boundary::{BoundaryModel, Collider, Shape, Side, sample_surface};
use sph_core::kernel::SmoothingKernel;
use sph_core::pressure::{Dfsph, PressureModel, Tait};
use sph_core::scene::{Block, Fluid};
use sph_core::{Scene, Simulation, Vec3};

/// The largest distance from any point of `probes` to its nearest sample, and the smallest
/// distance between two samples.
fn coverage(samples: &[Vec3], probes: &[Vec3]) -> (f32, f32) {
    let gap = probes
        .iter()
        .map(|p| {
            samples
                .iter()
                .map(|s| (*s - *p).length())
                .fold(f32::MAX, f32::min)
        })
        .fold(0.0, f32::max);
    let mut closest = f32::MAX;
    for (i, a) in samples.iter().enumerate() {
        for b in &samples[i + 1..] {
            closest = closest.min((*a - *b).length());
        }
    }
    (gap, closest)
}

#[test]
fn a_box_is_sampled_evenly_on_its_faces() {
    let d = 0.02;
    let shape = Shape::Cuboid {
        half_extents: Vec3::new(0.1, 0.05, 0.07),
    };
    let (v, t) = shape.surface_mesh(16).unwrap();
    let samples = sample_surface(&v, &t, d);
    for s in &samples {
        let on_face = (s.abs() - Vec3::new(0.1, 0.05, 0.07)).abs().min_element() < 1e-5;
        assert!(on_face, "sample {s} is off the surface");
    }
    // Probes on a fine grid over the +z face and the +x face.
    let mut probes = Vec::new();
    for i in 0..=40 {
        for j in 0..=40 {
            let (u, w) = (i as f32 / 40.0, j as f32 / 40.0);
            probes.push(Vec3::new(-0.1 + 0.2 * u, -0.05 + 0.1 * w, 0.07));
            probes.push(Vec3::new(0.1, -0.05 + 0.1 * u, -0.07 + 0.14 * w));
        }
    }
    let (gap, closest) = coverage(&samples, &probes);
    // Each side is split into the whole number of steps nearest to d (here 10, 5 and 7, all
    // exactly d): no point is further than d/√2 from a sample.
    assert!(
        gap <= d / 2f32.sqrt() + 1e-5,
        "a point is {gap} m from the nearest sample"
    );
    assert!(closest >= 0.5 * d - 1e-6, "two samples {closest} m apart");
}

#[test]
fn a_ball_and_a_glass_are_covered_without_clumps() {
    let d = 0.01;
    for shape in [
        Shape::Ball { radius: 0.1 },
        Shape::Glass {
            radius: 0.04,
            height: 0.1,
            thickness: 0.004,
            segments: 48,
        },
    ] {
        let (v, t) = shape.surface_mesh(64).unwrap();
        let samples = sample_surface(&v, &t, d);
        let probes: Vec<Vec3> = t
            .iter()
            .map(|tri| tri.iter().map(|&i| v[i as usize]).sum::<Vec3>() / 3.0)
            .collect();
        let (gap, closest) = coverage(&samples, &probes);
        assert!(
            gap <= d,
            "{shape:?}: a triangle centre is {gap} m from a sample"
        );
        assert!(
            closest >= 0.5 * d - 1e-6,
            "{shape:?}: two samples {closest} m apart"
        );
    }
}

/// A block filling the bottom of a tank, in contact with its floor and walls, with boundary
/// particles.
fn tank_scene(kernel: SmoothingKernel, pressure: PressureModel) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(0.02),
            kernel: Some(kernel),
            ..Fluid::default()
        },
        pressure,
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.3))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(0.3, 0.4, 0.3))],
        boundary: BoundaryModel::Particles,
        ..Scene::default()
    }
}

#[test]
fn fluid_against_a_wall_starts_at_rest_density_with_every_kernel() {
    for kernel in [
        SmoothingKernel::Poly6,
        SmoothingKernel::CubicSpline,
        SmoothingKernel::WendlandC2,
    ] {
        let tait = PressureModel::Tait(Tait::default());
        let mut sim = Simulation::new(tank_scene(kernel, tait)).unwrap();
        sim.step(1e-7).unwrap();
        let rho0 = sim.resolution().rest_density;
        let d = 0.02;
        // Particles in the first layer on the floor, away from the side walls' edges, and those
        // in the first layer at a side wall, away from floor and surface.
        let floor: Vec<f32> = sim
            .positions()
            .iter()
            .zip(sim.densities())
            .filter(|(p, _)| {
                p.y < d
                    && p.x > 2.0 * d
                    && p.x < 0.3 - 2.0 * d
                    && p.z > 2.0 * d
                    && p.z < 0.3 - 2.0 * d
            })
            .map(|(_, r)| r / rho0 - 1.0)
            .collect();
        let wall: Vec<f32> = sim
            .positions()
            .iter()
            .zip(sim.densities())
            .filter(|(p, _)| {
                p.x < d
                    && p.y > 2.0 * d
                    && p.y < 0.2 - 3.0 * d
                    && p.z > 2.0 * d
                    && p.z < 0.3 - 2.0 * d
            })
            .map(|(_, r)| r / rho0 - 1.0)
            .collect();
        for (place, errors) in [("floor", &floor), ("wall", &wall)] {
            let worst = errors.iter().fold(0.0f32, |m, e| m.max(e.abs()));
            println!(
                "{kernel:?} {place}: {} particles, worst density error {:.3} %",
                errors.len(),
                100.0 * worst
            );
            assert!(!errors.is_empty());
            // The offset is exact for an infinite flat wall; the two-triangle faces and the
            // lattice of a finite face leave a few tenths of a percent.
            assert!(
                worst < 0.005,
                "{kernel:?} {place}: density off by {:.3} %",
                100.0 * worst
            );
        }
    }
}

#[test]
fn a_moving_ball_pushes_the_water_and_feels_its_drag() {
    let mut scene = tank_scene(
        SmoothingKernel::CubicSpline,
        PressureModel::Dfsph(Dfsph::default()),
    );
    scene.time.max_dt = 0.005;
    // Fluid may not start inside an obstacle: the ball starts above the water, is put into it
    // (a kinematic collider may be moved anywhere), the water makes room, then it sweeps +x.
    scene.colliders.push(Collider::new(
        Shape::Ball { radius: 0.05 },
        Vec3::new(0.08, 0.32, 0.15),
        Side::Obstacle,
    ));
    let mut sim = Simulation::new(scene).unwrap();
    sim.set_collider_pose(1, Vec3::new(0.08, 0.1, 0.15), Vec3::ZERO)
        .unwrap();
    sim.advance(0.1).unwrap();
    let speed = Vec3::new(0.5, 0.0, 0.0);
    sim.set_collider_velocity(1, speed, Vec3::ZERO).unwrap();
    let mut drag = 0.0;
    for _ in 0..20 {
        sim.advance(0.01).unwrap();
        drag += sim.collider_forces()[1].x / 20.0;
        let centre = sim.collider_pose(1).unwrap().translation;
        let inside = sim
            .positions()
            .iter()
            .filter(|p| (**p - centre).length() < 0.05)
            .count();
        assert_eq!(inside, 0, "particles inside the moving ball");
    }
    let centre = sim.collider_pose(1).unwrap().translation;
    assert!((centre.x - 0.18).abs() < 1e-3, "the ball moved to {centre}");
    println!("mean drag on the ball {drag:.3} N");
    assert!(
        drag < -0.1,
        "the water should push back on the ball, got {drag} N"
    );
    assert!(
        sim.positions()
            .iter()
            .chain(sim.velocities())
            .all(|v| v.is_finite())
    );
}

#[test]
fn without_boundary_particles_colliders_feel_no_force() {
    let mut scene = tank_scene(SmoothingKernel::Poly6, PressureModel::Tait(Tait::default()));
    scene.boundary = BoundaryModel::Collide;
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(0.01).unwrap();
    assert_eq!(sim.collider_forces(), &[Vec3::ZERO]);
}

/// No-slip walls (`viscosity.no_slip`): a layer of water 2 cm deep and 10 cm long sliding at
/// 0.1 m/s between the side walls of a tank, free of its end walls, with `μ = 0.1 Pa·s`. Stokes'
/// first problem puts the momentum a wall takes in `t` at `2ρv√(νt/π)` per area: 11 % of the
/// layer's in 20 ms over the floor and both side walls. The boundary layer (`√(νt)` = 1.4 mm) is
/// thinner than a spacing (5 mm), so SPH takes less, but some: the layer keeps between 89 % and
/// 99 % of its speed. Free-slip walls take none (the viscosity between particles cannot change a
/// uniform flow).
#[test]
fn no_slip_walls_hold_back_a_sliding_layer() {
    let speed_after = |no_slip: bool| {
        let scene = Scene {
            fluid: Fluid {
                spacing: Some(0.005),
                ..Fluid::default()
            },
            pressure: PressureModel::Tait(Tait {
                speed_of_sound: 5.0,
                gamma: 7.0,
                allow_negative: false,
            }),
            viscosity: Some(sph_core::forces::Viscosity { mu: 0.1, no_slip }),
            blocks: vec![Block::cuboid(
                Vec3::new(0.05, 0.0, 0.0),
                Vec3::new(0.15, 0.02, 0.1),
            )],
            colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(0.2, 0.05, 0.1))],
            boundary: BoundaryModel::Particles,
            ..Scene::default()
        };
        let mut sim = Simulation::new(scene).unwrap();
        let v0 = Vec3::new(0.1, 0.0, 0.0);
        sim.set_velocities(&vec![v0; sim.len()]).unwrap();
        sim.advance(0.02).unwrap();
        sim.velocities().iter().map(|v| v.x).sum::<f32>() / sim.len() as f32 / v0.x
    };
    let (free, held) = (speed_after(false), speed_after(true));
    println!("mean speed kept after 20 ms: free-slip {free:.4}, no-slip {held:.4}");
    assert!(free > 0.995, "free-slip walls slowed the layer to {free}");
    assert!(
        (0.89..0.99).contains(&held),
        "no-slip walls kept {held} of the speed (Stokes: 0.89)"
    );
}

/// No-slip walls need boundary particles and a viscosity to hold with: with the projection, or
/// with μ = 0, the scene says so.
#[test]
fn no_slip_walls_are_refused_where_they_would_hold_nothing() {
    for (mu, boundary) in [
        (0.001, BoundaryModel::Collide),
        (0.0, BoundaryModel::Particles),
    ] {
        let scene = Scene {
            viscosity: Some(sph_core::forces::Viscosity { mu, no_slip: true }),
            blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.1))],
            colliders: vec![Collider::tank(Vec3::ZERO, Vec3::splat(0.2))],
            boundary,
            ..Scene::default()
        };
        let error = Simulation::new(scene).unwrap_err().to_string();
        assert!(
            error.contains("viscosity.no_slip"),
            "{mu} {boundary:?}: {error}"
        );
    }
}
