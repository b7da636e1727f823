//! A tank of water at rest settles to hydrostatic pressure, with both state equations.

use sph_core::boundary::BoundaryModel;
use sph_core::presets::{hydrostatic, stiffness_for_column};
use sph_core::pressure::Dfsph;
use sph_core::pressure::{Muller2003, PressureForce, PressureModel, Tait};
use sph_core::timestep::tightest;
use sph_core::{Scene, Simulation, Vec3};
use sph_study::measure;

const WIDTH: f32 = 0.2;
const HEIGHT: f32 = 0.2;
const SPACING: f32 = 0.01;
const G: f32 = sph_core::constants::GRAVITY as f32;

struct Settled {
    /// `−dp/dy` fitted in the interior over `ρ₀g`: 1 for a correct pressure gradient.
    gradient_ratio: f32,
    bottom_pressure: f32,
    expected: f32,
    kinetic_energy: f64,
    potential_scale: f64,
    mean_density_error: f32,
    /// The tank's downward force over its floor area, Pa (boundary particles only, else 0).
    floor_pressure: f32,
    /// The largest mean density error a solve ended a step with over the last 0.2 s.
    solver_error: f32,
    /// The most iterations a density solve took over the last 0.2 s.
    max_iterations: u32,
    /// Whether every particle stayed in the tank, its radius off every wall, all along.
    inside: bool,
}

/// Settles the tank for `seconds` and fits `p(y)` over the interior (one support radius away
/// from walls and surface), extrapolating to the floor. The expected bottom pressure is the
/// weight per area, `ρ₀ g H₀` with `H₀` the height the fluid's mass has at rest density.
fn settle(pressure: PressureModel, force: PressureForce, seconds: f64) -> Settled {
    let mut scene = hydrostatic(SPACING, WIDTH, HEIGHT, pressure, 0.1);
    scene.pressure_force = force;
    settle_scene(scene, seconds)
}

/// The pressure fit and the floor's force are averaged over every step of the last `AVERAGED`
/// seconds, weighted by step length: an incompressible solver's pressure alternates from step
/// to step (each corrects the last one's leftover compression), so every other step, or one
/// snapshot, is off by tens of percent while the average carries the weight.
const AVERAGED: f64 = 0.2;

fn settle_scene(scene: Scene, seconds: f64) -> Settled {
    let mut sim = Simulation::new(scene).unwrap();
    let mut inside = true;
    let settling = seconds - AVERAGED;
    for _ in 0..10 {
        sim.advance(settling / 10.0).unwrap();
        inside &= in_tank(&sim);
    }
    let (mut slope, mut bottom, mut floor, mut solver_error) = (0.0, 0.0, 0.0, 0.0f32);
    let mut max_iterations = 0;
    let end = sim.time() + AVERAGED;
    while sim.time() < end {
        let (_, next) = tightest(&sim.time_step_limits());
        let dt = next.min(sim.scene().time.max_dt) as f64;
        sim.advance(dt.min(end - sim.time())).unwrap();
        inside &= in_tank(&sim);
        let weight = sim.diagnostics().dt as f64 / AVERAGED;
        let (s, b) = fit_pressure(&sim);
        slope += s * weight;
        bottom += b * weight;
        let weight_on_floor = -sim.collider_forces().first().map_or(0.0, |f| f.y);
        floor += (weight_on_floor / (WIDTH * WIDTH)) as f64 * weight;
        solver_error = solver_error.max(sim.diagnostics().pressure_solve.error);
        max_iterations = max_iterations.max(sim.diagnostics().pressure_solve.iterations);
    }
    let r = sim.resolution();
    let h0 = sim.len() as f32 * r.mass / (r.rest_density * WIDTH * WIDTH);
    let d = sim.diagnostics();
    Settled {
        gradient_ratio: (-slope / (r.rest_density * G) as f64) as f32,
        bottom_pressure: bottom as f32,
        expected: r.rest_density * G * h0,
        kinetic_energy: d.kinetic_energy,
        potential_scale: (sim.len() as f32 * r.mass * G * h0 / 2.0) as f64,
        mean_density_error: d.mean_density_error,
        floor_pressure: floor as f32,
        solver_error,
        max_iterations,
        inside,
    }
}

/// No particle centre closer than the projection's standoff to a wall of the open tank (half
/// a radius with boundary particles, a radius without).
fn in_tank(sim: &Simulation) -> bool {
    let tank = Vec3::new(WIDTH, f32::INFINITY, WIDTH);
    measure::in_box(sim, Vec3::ZERO, tank, sim.wall_standoff())
}

/// The slope (Pa/m) and intercept at the floor (Pa) of `p(y)` fitted over the interior.
fn fit_pressure(sim: &Simulation) -> (f64, f64) {
    let h = sim.resolution().support_radius;
    let top = sim.positions().iter().map(|p| p.y).fold(0.0f32, f32::max);
    measure::pressure_fit(sim, |p| {
        p.x > h && p.x < WIDTH - h && p.z > h && p.z < WIDTH - h && p.y > h && p.y < top - h
    })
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
    let r = sim.wall_standoff();
    for _ in 0..20 {
        sim.advance(0.05).unwrap();
        let inside =
            |p: &Vec3| p.cmpge(Vec3::splat(r)).all() && p.x <= WIDTH - r && p.z <= WIDTH - r;
        assert!(sim.positions().iter().all(inside));
    }
}

#[test]
fn dfsph_tank_with_boundary_particles_settles_to_hydrostatic_pressure() {
    // A 20-layer column at rest can take more Jacobi iterations than the default cap of 100 in
    // some steps (the cap bounds cost, and a capped step reports the error it reached).
    let settings = Dfsph {
        max_iterations: 1000,
        ..Dfsph::default()
    };
    let mut scene = hydrostatic(SPACING, WIDTH, HEIGHT, PressureModel::Dfsph(settings), 0.1);
    scene.boundary = BoundaryModel::Particles;
    scene.time.max_dt = 0.005;
    let s = settle_scene(scene, 1.5);
    report("DFSPH + boundary particles", &s);
    let floor_error = (s.floor_pressure - s.expected) / s.expected;
    println!(
        "  floor: {:.1} Pa from the tank's force ({:+.2} %), solver error ≤ {:.4} % in ≤ {} \
         iterations",
        s.floor_pressure,
        100.0 * floor_error,
        100.0 * s.solver_error,
        s.max_iterations
    );
    // The floor carries the water's weight through the boundary particles alone: what the
    // projection would otherwise hold up is missing from it.
    assert!(
        floor_error.abs() < 0.01,
        "floor pressure off by {:.2} %",
        100.0 * floor_error
    );
    assert!(s.solver_error <= settings.density_tolerance);
    assert!(s.kinetic_energy < 2e-3 * s.potential_scale, "not settled");
    assert!(s.inside, "a particle got into a wall");
}
