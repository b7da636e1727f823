//! The Martin & Moyce dam break runs 5 s of simulated time with no particle leaving its tank.

use sph_core::presets::martin_moyce;
use sph_core::{Simulation, Vec3};

#[test]
fn dam_break_keeps_every_particle_in_the_tank_for_five_seconds() {
    let depth = 0.03;
    let mut sim = Simulation::new(martin_moyce(0.006, depth)).unwrap();
    let n = sim.len();
    let a = 0.05715f32;
    let tank = Vec3::new(8.0 * a, 3.0 * a, depth);
    let r = sim.resolution().radius;
    let mut front_max = 0.0f32;
    let mut peak_energy = 0.0f64;
    for frame in 0..100 {
        let d = *sim.advance(0.05).unwrap();
        assert_eq!(d.particles, n, "frame {frame}: particles lost");
        assert_eq!(d.removed, 0, "frame {frame}: the kill box caught particles");
        for p in sim.positions() {
            let inside = p.cmpge(Vec3::splat(r * 0.999)).all() && p.cmple(tank - r * 0.999).all();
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
