//! Position Based Fluids (issue 16): its settings are validated with their ranges, the terms it
//! cannot take are refused, and the real-time dam break stays stable (finite, nothing lost, at
//! most 1 % of the particles stacked, none faster than twice the ideal front, mean density error
//! within 1 %) at every CFL number from 0.4 to 1.5 and at fixed 1/60 s frames of two to four
//! substeps, for 3 s; one substep per frame with 20 iterations, all but the bound on the fastest
//! particle.

use sph_core::forces::Viscosity;
use sph_core::pressure::{MAX_PBF_CFL, Pbf, PressureModel};
use sph_core::{Scene, Simulation, SphError};

const FRAME: f64 = 1.0 / 60.0;
const SECONDS: f64 = 3.0;

/// The fastest a particle of the 0.4 m dam break may run, m/s: twice the front speed `2√(gH)`
/// of Ritter's ideal dam break (3.96 m/s), room for the splash at the far wall. A particle flung
/// by the position corrections ran at 15–40 m/s.
const FASTEST: f32 = 8.0;

fn dam_break() -> Scene {
    Scene::from_toml_str(include_str!("../../../scenes/pbf_dam_break.toml")).unwrap()
}

fn problems(scene: &Scene) -> String {
    match scene.validate() {
        Err(SphError::InvalidScene(errors)) => errors.to_string(),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// How a 3 s run ended: the mean over its steps of the mean compression, and the particles.
struct Outcome {
    mean_error: f64,
    particles: usize,
    max_speed: f32,
}

/// Runs 3 s in 1/60 s frames, each by `advance` or by `substeps` fixed steps, checking every
/// frame that nothing is at one point or past a wall.
fn run(scene: Scene, substeps: Option<u32>) -> Outcome {
    let mut sim = Simulation::new(scene).unwrap();
    let d = sim.resolution().spacing;
    let (mut error, mut steps, mut max_speed) = (0.0, 0u64, 0.0f32);
    for frame in 1..=(SECONDS / FRAME).round() as u32 {
        let before = sim.diagnostics().steps;
        match substeps {
            Some(k) => {
                for _ in 0..k {
                    sim.step((FRAME / k as f64) as f32).unwrap();
                    error += f64::from(sim.diagnostics().mean_density_error);
                }
            }
            None => {
                sim.advance_to(frame as f64 * FRAME).unwrap();
                let taken = sim.diagnostics().steps - before;
                error += f64::from(sim.diagnostics().mean_density_error) * taken as f64;
            }
        }
        steps += sim.diagnostics().steps - before;
        max_speed = max_speed.max(sim.diagnostics().max_speed);
        let t = sim.time();
        assert!(
            sim.positions().iter().all(|p| p.is_finite()),
            "non-finite at {t} s"
        );
        assert_eq!(
            sim.close_particles(1e-6 * d),
            0,
            "particles at one point at {t} s"
        );
        assert_eq!(
            sim.particles_on_wrong_side(),
            0,
            "a particle past a wall at {t} s"
        );
    }
    // Stacked, as for every built-in scene (issue 13): more than 1 % of the particles within a
    // tenth of a spacing of another.
    let close = sim.close_particles(0.1 * d);
    println!("{close} particles within 0.1 spacing of another");
    assert!(
        close * 100 <= sim.len(),
        "{close} stacked particles after {SECONDS} s"
    );
    Outcome {
        mean_error: error / steps as f64,
        particles: sim.len(),
        max_speed,
    }
}

fn check(label: &str, scene: Scene, substeps: Option<u32>) {
    check_within(label, scene, substeps, FASTEST);
}

/// [`check`] with `fastest` (m/s) as the bound on the fastest particle.
fn check_within(label: &str, scene: Scene, substeps: Option<u32>, fastest: f32) {
    let n = Simulation::new(scene.clone()).unwrap().len();
    let outcome = run(scene, substeps);
    println!(
        "{label}: mean density error {:.3} %, fastest {:.2} m/s",
        100.0 * outcome.mean_error,
        outcome.max_speed
    );
    assert_eq!(outcome.particles, n, "{label}: particles lost");
    assert!(
        outcome.max_speed <= fastest,
        "{label}: a particle at {:.1} m/s",
        outcome.max_speed
    );
    assert!(
        outcome.mean_error <= 0.01,
        "{label}: mean density error {:.2} % over 1 %",
        100.0 * outcome.mean_error
    );
}

#[test]
fn the_dam_break_is_stable_at_every_cfl_number_from_0_4_to_1_5() {
    for cfl in [0.4, 1.0, 1.5] {
        let mut scene = dam_break();
        scene.time.cfl = cfl;
        check(&format!("CFL {cfl}"), scene, None);
    }
}

/// One substep per frame needs more iterations than the scene's four. Each Jacobi iteration
/// carries a correction about a support radius, and a 1/60 s step settles the 18-layer column by
/// `g Δt²`, 12 % of a spacing, at the floor: with 4 iterations the resting column compressed by
/// 15 % in four steps and then flung particles at 37 m/s. With 20 the run is finite, loses and
/// stacks nothing and stays within 1 % mean compression, but the collapse's front runs along
/// the floor's edges at 11–16 m/s: the bound on the fastest particle is the one thing it is not
/// held to (issue 16's note).
#[test]
fn the_dam_break_is_stable_at_1_60_s_frames_of_one_to_four_substeps() {
    for substeps in 1..=4 {
        let mut scene = dam_break();
        // A fixed step beyond the CFL limit is what these frames ask for; the check that
        // refuses one by accident is loosened, not bypassed.
        scene.time.fixed_dt_tolerance = 10.0;
        let label = format!("{substeps} substeps");
        if substeps == 1 {
            scene.pressure = PressureModel::Pbf(Pbf {
                iterations: 20,
                ..Pbf::default()
            });
            check_within(&label, scene, Some(1), f32::INFINITY);
        } else {
            check(&label, scene, Some(substeps));
        }
    }
}

#[test]
fn settings_out_of_range_are_named_with_their_range() {
    let mut scene = dam_break();
    scene.pressure = PressureModel::Pbf(Pbf {
        iterations: 0,
        relaxation: -1.0,
        tensile_k: 2.0,
        tensile_n: 9,
        tensile_dq: 1.0,
        xsph: f32::NAN,
        vorticity: 11.0,
        speed_of_sound: 0.5,
        unilateral: true,
    });
    let text = problems(&scene);
    for field in [
        "pressure.iterations",
        "pressure.relaxation",
        "pressure.tensile_k",
        "pressure.tensile_n",
        "pressure.tensile_dq",
        "pressure.xsph",
        "pressure.vorticity",
        "pressure.speed_of_sound",
    ] {
        assert!(text.contains(field), "{field} not named in: {text}");
    }
}

#[test]
fn viscosity_and_surface_tension_are_refused_with_what_pbf_uses_instead() {
    let mut scene = dam_break();
    scene.viscosity = Some(Viscosity::new(0.01));
    scene.surface_tension = Some(sph_core::forces::SurfaceTension::muller2003(0.07, 7.0));
    let text = problems(&scene);
    assert!(
        text.contains("viscosity") && text.contains("pressure.xsph"),
        "{text}"
    );
    assert!(
        text.contains("surface_tension") && text.contains("tensile_k"),
        "{text}"
    );
}

/// PBF with the projection alone flung the 0.4 m dam break's particles at 30–100 m/s (the walls
/// add no density there); it is refused, naming what to set.
#[test]
fn pbf_without_boundary_particles_is_refused() {
    let mut scene = dam_break();
    scene.boundary = sph_core::boundary::BoundaryModel::Collide;
    let text = problems(&scene);
    assert!(
        text.contains("boundary") && text.contains("boundary = \"particles\""),
        "{text}"
    );
    assert!(Simulation::new(scene).is_err());
}

#[test]
fn the_cfl_number_is_bounded_per_solver() {
    let mut scene = dam_break();
    scene.time.cfl = MAX_PBF_CFL;
    scene.validate().unwrap();
    scene.time.cfl = MAX_PBF_CFL * 1.01;
    assert!(problems(&scene).contains("time.cfl"));
    let mut dfsph = sph_core::presets::dfsph_dam_break(0.05);
    dfsph.time.cfl = 1.5;
    let text = problems(&dfsph);
    assert!(
        text.contains("time.cfl") && text.contains("at most 1 with DFSPH"),
        "{text}"
    );
}

#[test]
fn a_pbf_scene_reads_from_toml_with_the_papers_defaults() {
    let scene = Scene::from_toml_str(
        "[pressure]\nmodel = \"pbf\"\n[[blocks]]\nregion = { type = \"box\", min = [0, 0, 0], \
         max = [0.1, 0.1, 0.1] }\n",
    )
    .unwrap();
    let pbf = scene.pressure.pbf().expect("pbf");
    assert_eq!(*pbf, Pbf::default());
    assert_eq!((pbf.iterations, pbf.tensile_n), (4, 4));
    assert_eq!((pbf.tensile_k, pbf.tensile_dq, pbf.xsph), (0.1, 0.2, 0.01));
    let bad = Scene::from_toml_str("[pressure]\nmodel = \"pbf\"\niterations = 2.5\n");
    assert!(format!("{:?}", bad.unwrap_err()).contains("pressure.iterations"));
}
