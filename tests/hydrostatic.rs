//! A tank of water at rest settles to hydrostatic pressure, with both state equations.

use sph_core::presets::{hydrostatic, stiffness_for_column};
use sph_core::pressure::{Muller2003, PressureForce, PressureModel, Tait};
use sph_core::{Simulation, Vec3};

const WIDTH: f32 = 0.2;
const HEIGHT: f32 = 0.2;
const SPACING: f32 = 0.01;
const G: f32 = 9.81;

struct Settled {
    /// `−dp/dy` fitted in the interior over `ρ₀g`: 1 for a correct pressure gradient.
    gradient_ratio: f32,
    bottom_pressure: f32,
    expected: f32,
    kinetic_energy: f64,
    potential_scale: f64,
    mean_density_error: f32,
}

/// Settles the tank for `seconds` and fits `p(y)` over the interior (one support radius away
/// from walls and surface), extrapolating to the floor. The expected bottom pressure is the
/// weight per area, `ρ₀ g H₀` with `H₀` the height the fluid's mass has at rest density.
fn settle(pressure: PressureModel, force: PressureForce, seconds: f64) -> Settled {
    let mut scene = hydrostatic(SPACING, WIDTH, HEIGHT, pressure, 0.1);
    scene.pressure_force = force;
    let mut sim = Simulation::new(scene).unwrap();
    sim.advance(seconds).unwrap();
    let r = sim.resolution();
    let h = r.support_radius;
    let top = sim.positions().iter().map(|p| p.y).fold(0.0f32, f32::max);
    let samples: Vec<(f64, f64)> = sim
        .positions()
        .iter()
        .zip(sim.pressures())
        .filter(|(p, _)| {
            p.x > h && p.x < WIDTH - h && p.z > h && p.z < WIDTH - h && p.y > h && p.y < top - h
        })
        .map(|(p, &pr)| (p.y as f64, pr as f64))
        .collect();
    let n = samples.len() as f64;
    let (my, mp) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), (y, p)| (a + y / n, b + p / n));
    let slope = samples
        .iter()
        .map(|(y, p)| (y - my) * (p - mp))
        .sum::<f64>()
        / samples.iter().map(|(y, _)| (y - my).powi(2)).sum::<f64>();
    let bottom = mp - slope * my;
    let h0 = sim.len() as f32 * r.mass / (r.rest_density * WIDTH * WIDTH);
    let d = sim.diagnostics();
    Settled {
        gradient_ratio: (-slope / (r.rest_density * G) as f64) as f32,
        bottom_pressure: bottom as f32,
        expected: r.rest_density * G * h0,
        kinetic_energy: d.kinetic_energy,
        potential_scale: (sim.len() as f32 * r.mass * G * h0 / 2.0) as f64,
        mean_density_error: d.mean_density_error,
    }
}

fn report(name: &str, s: &Settled) -> f32 {
    let error = (s.bottom_pressure - s.expected) / s.expected;
    println!(
        "{name}: −dp/dy = {:.3} ρ₀g, bottom pressure {:.1} Pa vs ρ₀gH {:.1} Pa ({:+.2} %), \
         kinetic energy {:.2e} J ({:.2e} of mgH/2), mean density error {:.3} %",
        s.gradient_ratio,
        s.bottom_pressure,
        s.expected,
        100.0 * error,
        s.kinetic_energy,
        s.kinetic_energy / s.potential_scale,
        100.0 * s.mean_density_error
    );
    error
}

fn check(name: &str, s: Settled) {
    let error = report(name, &s);
    // The bulk gradient is the physics: measured 0.96 ρ₀g (Tait) and 0.89 ρ₀g (Müller's linear
    // law, whose column still breathes at 1.5 s); the poly6 gradient sum on a lattice at h = 2d
    // alone is 5 % off unity. 12 % catches a wrong force (eq. 10 of the paper exerts half).
    // The intercept is weaker: with the projection boundary and clamped negative pressure the
    // top ~1.7 h carries no pressure (its density deficit), so the bottom pressure falls about
    // 20 % short at H = 20 d. Boundary particles (the solvers issue) are what closes that gap.
    assert!(
        (s.gradient_ratio - 1.0).abs() < 0.12,
        "{name}: gradient ratio {}",
        s.gradient_ratio
    );
    assert!(
        error.abs() < 0.25,
        "{name}: bottom pressure off by {:.2} %",
        100.0 * error
    );
    assert!(
        s.kinetic_energy < 2e-3 * s.potential_scale,
        "{name}: not settled"
    );
}

#[test]
fn tait_tank_settles_to_hydrostatic_pressure() {
    let c = 10.0 * (2.0 * G * HEIGHT).sqrt();
    let model = PressureModel::Tait(Tait {
        speed_of_sound: c,
        ..Tait::default()
    });
    check("Tait", settle(model, PressureForce::Monaghan1992, 1.5));
}

#[test]
fn muller_tank_settles_to_hydrostatic_pressure() {
    let k = stiffness_for_column(HEIGHT, G);
    let model = PressureModel::Muller2003(Muller2003 {
        stiffness: k,
        allow_negative: false,
    });
    check(
        "Müller 2003 state equation",
        settle(model, PressureForce::Monaghan1992, 1.5),
    );
}

#[test]
fn hydrostatic_fluid_never_leaves_the_tank() {
    let c = 10.0 * (2.0 * G * HEIGHT).sqrt();
    let scene = hydrostatic(
        0.02,
        WIDTH,
        HEIGHT,
        PressureModel::Tait(Tait {
            speed_of_sound: c,
            ..Tait::default()
        }),
        0.1,
    );
    let mut sim = Simulation::new(scene).unwrap();
    let r = sim.resolution().radius;
    for _ in 0..20 {
        sim.advance(0.05).unwrap();
        let inside = |p: &Vec3| {
            p.cmpge(Vec3::splat(r * 0.999)).all()
                && p.x <= WIDTH - r * 0.999
                && p.z <= WIDTH - r * 0.999
        };
        assert!(sim.positions().iter().all(inside));
    }
}
