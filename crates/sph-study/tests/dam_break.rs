//! The Martin & Moyce dam break runs 5 s of simulated time with no particle leaving its tank.

use sph_core::boundary::BoundaryModel;
use sph_core::constants::{GRAVITY, MARTIN_MOYCE_WIDTH};
use sph_core::presets::martin_moyce;
use sph_core::pressure::{Dfsph, PressureModel};
use sph_core::{Simulation, Vec3};

#[test]
fn dam_break_keeps_every_particle_in_the_tank_for_five_seconds() {
    let depth = 0.03;
    let mut sim = Simulation::new(martin_moyce(0.006, depth)).unwrap();
    let n = sim.len();
    let a = MARTIN_MOYCE_WIDTH;
    let tank = Vec3::new(8.0 * a, 3.0 * a, depth);
    let r = sim.wall_standoff();
    let mut front_max = 0.0f32;
    let mut peak_energy = 0.0f64;
    for frame in 0..100 {
        let d = *sim.advance(0.05).unwrap();
        assert_eq!(d.particles, n, "frame {frame}: particles lost");
        assert_eq!(d.removed, 0, "frame {frame}: the kill box caught particles");
        for p in sim.positions() {
            let inside = p.cmpge(Vec3::splat(r)).all() && p.cmple(tank - r).all();
            assert!(
                inside,
                "t = {:.2} s: particle at {p} outside the tank",
                d.time
            );
        }
        front_max = front_max.max(sim.positions().iter().map(|p| p.x).fold(0.0, f32::max));
        peak_energy = peak_energy.max(d.kinetic_energy);
    }
    let d = sim.diagnostics();
    println!(
        "{n} particles, {} steps, front reached {:.3} m, kinetic energy {:.2e} J (peak {:.2e} J)",
        d.steps, front_max, d.kinetic_energy, peak_energy
    );
    assert!(
        front_max > 0.9 * tank.x,
        "the surge should reach the far wall, got {front_max}"
    );
    assert!(
        d.kinetic_energy < 0.1 * peak_energy,
        "the slosh should calm down"
    );
}

/// The Martin & Moyce column with DFSPH and boundary particles.
fn dfsph_column(spacing: f32, depth: f32) -> sph_core::Scene {
    let mut scene = martin_moyce(spacing, depth);
    scene.pressure = PressureModel::Dfsph(Dfsph::default());
    scene.boundary = BoundaryModel::Particles;
    scene
}

#[test]
fn dfsph_dam_break_keeps_every_particle_in_the_tank_for_five_seconds() {
    let depth = 0.03;
    let mut sim = Simulation::new(dfsph_column(0.006, depth)).unwrap();
    let n = sim.len();
    let a = MARTIN_MOYCE_WIDTH;
    let tank = Vec3::new(8.0 * a, 3.0 * a, depth);
    let tolerance = Dfsph::default().density_tolerance;
    let mut worst = 0.0f32;
    for frame in 0..100 {
        let d = *sim.advance(0.05).unwrap();
        assert_eq!(d.particles, n, "frame {frame}: particles lost");
        assert!(
            sim.positions()
                .iter()
                .all(|p| p.cmpge(Vec3::ZERO).all() && p.cmple(tank).all()),
            "t = {:.2} s: a particle left the tank",
            d.time
        );
        assert!(
            d.pressure_solve.error <= tolerance,
            "t = {:.2} s: {:?}",
            d.time,
            d.pressure_solve
        );
        worst = worst.max(d.pressure_solve.error);
    }
    println!(
        "{n} particles, {} steps, worst density error at a frame {:.4} %",
        sim.diagnostics().steps,
        100.0 * worst
    );
}

/// The surge front `Z = x/a` at dimensionless times `T = t √(2g/a)`: the 99th percentile of the
/// particles' x, so that a lone splash does not count.
fn fronts(scene: sph_core::Scene, times: &[f64]) -> Vec<f32> {
    let a = f64::from(MARTIN_MOYCE_WIDTH);
    let mut sim = Simulation::new(scene).unwrap();
    times
        .iter()
        .map(|t| {
            sim.advance_to(t / (2.0 * GRAVITY / a).sqrt()).unwrap();
            let mut x: Vec<f32> = sim.positions().iter().map(|p| p.x).collect();
            x.sort_by(f32::total_cmp);
            x[(0.99 * (x.len() - 1) as f32) as usize] / a as f32
        })
        .collect()
}

#[test]
fn dfsph_and_tait_agree_on_the_surge_front() {
    let times = [0.5, 1.0, 1.5, 2.0, 2.5];
    // Both with boundary particles, so that the solvers are compared, and Tait at twenty times
    // the free-fall speed (0.25 % density variation) instead of the preset's ten.
    let mut tait = martin_moyce(0.005, 0.03);
    tait.boundary = BoundaryModel::Particles;
    if let PressureModel::Tait(t) = &mut tait.pressure {
        t.speed_of_sound *= 2.0;
    }
    let tait = fronts(tait, &times);
    let dfsph = fronts(dfsph_column(0.005, 0.03), &times);
    for ((t, zt), zd) in times.iter().zip(&tait).zip(&dfsph) {
        let difference = (zd - zt) / zt;
        println!(
            "T = {t}: Z Tait {zt:.3}, DFSPH {zd:.3} ({:+.1} %)",
            100.0 * difference
        );
        assert!(
            difference.abs() < 0.05,
            "T = {t}: fronts differ by {:.1} %",
            100.0 * difference
        );
    }
}
