//! Ready-made scenes and parameter sets: the paper's water, a dam break, a hydrostatic tank.

use super::{Block, Fluid, KillBox, Scene};
use crate::boundary::{BoundaryModel, Collider};
use crate::constants::{GRAVITY, MARTIN_MOYCE_WIDTH, WATER_SURFACE_TENSION};
use crate::forces::{SurfaceTension, Viscosity};
use crate::kernel::SmoothingKernel;
use crate::math::Vec3;
use crate::solver::{PressureModel, dfsph::Dfsph};
use crate::state_equation::{Muller2003, PressureForce, Tait};

/// The water of Müller et al. (2003) as Kelager (2006) reproduces it: ρ₀ = 998.29 kg/m³,
/// m = 0.02 kg, h = 0.0457 m, k = 3 J/kg, μ = 3.5 Pa·s, σ = 0.0728 N/m, l = 7.065. The spacing
/// is `(m/ρ₀)^(1/3)` ≈ 0.0272 m. Interactive values: very viscous and very compressible. The
/// paper's kernels too: poly6 density, spiky pressure (its eq. 10), which keeps poly6's pairs
/// apart.
pub fn muller2003_water() -> Scene {
    let (rho0, mass) = (998.29f32, 0.02f32);
    Scene {
        fluid: Fluid {
            rest_density: rho0,
            spacing: Some((mass / rho0).cbrt()),
            particles: None,
            support_ratio: 2.0,
            support_radius: Some(0.0457),
            mass: Some(mass),
            kernel: Some(SmoothingKernel::Poly6),
        },
        pressure: PressureModel::Muller2003(Muller2003 {
            stiffness: 3.0,
            allow_negative: false,
        }),
        pressure_force: PressureForce::Muller2003,
        viscosity: Some(Viscosity::new(3.5)),
        surface_tension: Some(SurfaceTension::muller2003(WATER_SURFACE_TENSION, 7.065)),
        boundary: BoundaryModel::Collide,
        ..Scene::default()
    }
}

/// Müller's gas stiffness that gives a speed of sound ten times the free-fall speed `√(2gH)`
/// of a column of height `H` (m): density then varies by about 1 %.
pub fn stiffness_for_column(height: f32, gravity: f32) -> f32 {
    let c = 10.0 * (2.0 * gravity * height).sqrt();
    c * c
}

/// The dam break of SPlisHSPlasH's benchmark: a 0.4 m cube of water in the corner of a
/// 1.6 × 0.67 × 0.6 m tank, with about `particles` particles, Müller's state equation stiff enough
/// for 1 % density variation, and light viscosity.
pub fn dam_break(particles: usize) -> Scene {
    let side = 0.4;
    let k = stiffness_for_column(side, GRAVITY as f32);
    Scene {
        fluid: Fluid {
            spacing: Some(side / (particles.max(1) as f32).cbrt()),
            ..Fluid::default()
        },
        pressure: PressureModel::Muller2003(Muller2003 {
            stiffness: k,
            allow_negative: false,
        }),
        viscosity: Some(Viscosity::new(0.2)),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(side))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(1.6, 0.67, 0.6))],
        ..Scene::default()
    }
}

/// SPlisHSPlasH's dam break as its users run it: a 0.4 m cube of water in the corner of a
/// 1.6 × 0.67 × 0.6 m tank at spacing `spacing` (m), the cube's side rounded to whole spacings
/// (0.0182 gives 22³ = 10,648 particles, as SPlisHSPlasH's), DFSPH at
/// its default tolerances with the cubic spline, boundary particles, water's viscosity, and
/// SPlisHSPlasH's largest step of 5 ms.
pub fn dfsph_dam_break(spacing: f32) -> Scene {
    let side = (0.4 / spacing).round().max(1.0) * spacing;
    let mut scene = Scene {
        fluid: Fluid {
            spacing: Some(spacing),
            kernel: Some(SmoothingKernel::CubicSpline),
            ..Fluid::default()
        },
        pressure: PressureModel::Dfsph(Dfsph::default()),
        viscosity: Some(Viscosity::new(0.01)),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(side))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(1.6, 0.67, 0.6))],
        boundary: BoundaryModel::Particles,
        ..Scene::default()
    };
    scene.time.max_dt = 0.005;
    scene
}

/// The column of Martin & Moyce (1952), n² = 2: width a = 0.05715 m, height 2a, spanning the
/// depth `depth` (m) of a tank 8a long and 3a high, at spacing `spacing` (m), with Tait's state
/// equation at ten times the free-fall speed. The front `z` runs along +x from the back wall at 0.
pub fn martin_moyce(spacing: f32, depth: f32) -> Scene {
    let a = MARTIN_MOYCE_WIDTH;
    let height = 2.0 * a;
    let c = 10.0 * (2.0 * GRAVITY as f32 * height).sqrt();
    let tank_max = Vec3::new(8.0 * a, 3.0 * a, depth);
    Scene {
        fluid: Fluid {
            spacing: Some(spacing),
            ..Fluid::default()
        },
        pressure: PressureModel::Tait(Tait {
            speed_of_sound: c,
            gamma: 7.0,
            allow_negative: false,
        }),
        viscosity: Some(Viscosity::new(0.01)),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::new(a, height, depth))],
        colliders: vec![Collider::tank(Vec3::ZERO, tank_max)],
        kill_box: Some(KillBox {
            min: Vec3::splat(-a),
            max: tank_max + a,
        }),
        ..Scene::default()
    }
}

/// Water at rest in a closed tank `width` × `height`-of-water × `width` (m), three quarters
/// full, with the given state equation and viscosity `mu` (Pa·s) to damp the start.
pub fn hydrostatic(
    spacing: f32,
    width: f32,
    height: f32,
    pressure: PressureModel,
    mu: f32,
) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(spacing),
            ..Fluid::default()
        },
        pressure,
        viscosity: Some(Viscosity::new(mu)),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::new(width, height, width))],
        colliders: vec![Collider::tank(
            Vec3::ZERO,
            Vec3::new(width, 1.5 * height, width),
        )],
        ..Scene::default()
    }
}
