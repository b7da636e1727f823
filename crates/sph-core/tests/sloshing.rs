//! Ten seconds of violent sloshing: a closed tank shaken sideways at its first sloshing
//! frequency loses no particle, with the state equations and the projection boundary and with
//! DFSPH and boundary particles.

use sph_core::boundary::{BoundaryModel, Collider};
use sph_core::constants::GRAVITY;
use sph_core::pressure::{Dfsph, PressureModel, Tait};
use sph_core::scene::{Block, Fluid};
use sph_core::{Scene, Simulation, Vec3};

const LENGTH: f32 = 0.6;
const HEIGHT: f32 = 0.4;
const DEPTH: f32 = 0.1;
const WATER: f32 = 0.15;
/// Shaking amplitude, m: the tank's speed peaks at 0.29 m/s.
const AMPLITUDE: f32 = 0.05;
const FRAME: f64 = 0.01;

/// The first sloshing mode of the tank, `ω² = g k tanh(kH)` with `k = π/L`, rad/s.
fn resonance() -> f32 {
    let k = std::f32::consts::PI / LENGTH;
    (GRAVITY as f32 * k * (k * WATER).tanh()).sqrt()
}

fn scene(pressure: PressureModel, boundary: BoundaryModel) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(0.02),
            ..Fluid::default()
        },
        pressure,
        viscosity: Some(sph_core::forces::Viscosity::new(0.01)),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::new(LENGTH, WATER, DEPTH))],
        colliders: vec![Collider::tank(Vec3::ZERO, Vec3::new(LENGTH, HEIGHT, DEPTH))],
        boundary,
        ..Scene::default()
    }
}

/// Shakes the tank for `seconds`, steering its velocity (and correcting its pose) every frame;
/// returns the most particles ever found outside it and the highest the water climbed (m).
fn shake(mut sim: Simulation, seconds: f64) -> (usize, f32) {
    let w = resonance();
    let count = sim.len();
    // The tank's frame sits at its centre.
    let centre = sim.collider_pose(0).unwrap().translation;
    let half = 0.5 * Vec3::new(LENGTH, HEIGHT, DEPTH);
    let (mut outside, mut climb) = (0, 0.0f32);
    let frames = (seconds / FRAME).round() as usize;
    for frame in 0..frames {
        let t = (frame as f64 * FRAME) as f32;
        let x = AMPLITUDE * (w * t).sin();
        let v = AMPLITUDE * w * (w * t).cos();
        sim.set_collider_pose(0, centre + Vec3::new(x, 0.0, 0.0), Vec3::ZERO)
            .unwrap();
        sim.set_collider_velocity(0, Vec3::new(v, 0.0, 0.0), Vec3::ZERO)
            .unwrap();
        sim.advance(FRAME)
            .unwrap_or_else(|e| panic!("t = {t} s: {e}"));
        let now = sim.collider_pose(0).unwrap().translation;
        let (lo, hi) = (now - half - 1e-4, now + half + 1e-4);
        let out = sim
            .positions()
            .iter()
            .filter(|p| !(p.cmpge(lo).all() && p.cmple(hi).all() && p.is_finite()))
            .count();
        outside = outside.max(out + count - sim.len());
        climb = climb.max(sim.positions().iter().map(|p| p.y).fold(0.0, f32::max));
    }
    (outside, climb)
}

#[test]
fn ten_seconds_of_resonant_sloshing_lose_no_particle() {
    let tait = PressureModel::Tait(Tait {
        speed_of_sound: 10.0 * (2.0 * GRAVITY as f32 * WATER).sqrt(),
        ..Tait::default()
    });
    let dfsph = PressureModel::Dfsph(Dfsph::default());
    for (name, pressure, boundary) in [
        ("Tait, collide", tait, BoundaryModel::Collide),
        ("DFSPH, particles", dfsph, BoundaryModel::Particles),
    ] {
        let sim = Simulation::new(scene(pressure, boundary)).unwrap();
        let n = sim.len();
        let (outside, climb) = shake(sim, 10.0);
        println!(
            "{name}: {n} particles shaken at ω = {:.2} rad/s for 10 s; water climbed to {climb:.3} m \
             (still water {WATER} m); particles lost {outside}",
            resonance()
        );
        assert_eq!(outside, 0, "{name}");
        assert!(
            climb > 1.5 * WATER,
            "{name}: the sloshing was not violent ({climb} m)"
        );
    }
}
