//! `sphfluid realtime`: how large a scene each solver keeps in real time on this machine. For the
//! 0.4 m dam break and the pour into the glass, and for each solver at its recommended settings,
//! the particle count is raised until a run falls behind the wall clock (1 s simulated in more
//! than 1 s for the dam break, 3 s in more than 3 s for the pour); the largest count that kept
//! up is printed with the accuracy it reached. Each count runs three times and the median run
//! decides: on a shared machine one run's wall time varies by a third.

use sph_core::constants::GRAVITY;
use sph_core::forces::Viscosity;
use sph_core::kernel::SmoothingKernel;
use sph_core::pressure::{PressureModel, Tait};
use sph_core::scene::Fluid;
use sph_core::{Scene, Simulation, SphError};
use std::time::Instant;

/// What `sphfluid realtime` takes.
#[derive(Clone, Debug, clap::Args)]
pub struct Settings {
    /// Only the dam break's PBF row and the pour's PBF row (for a quick check).
    #[arg(long)]
    pub quick: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Solver {
    Pbf,
    Dfsph,
    Tait,
    SoftGas,
}

impl Solver {
    const ALL: [Self; 4] = [Self::Pbf, Self::Dfsph, Self::Tait, Self::SoftGas];

    fn name(self) -> &'static str {
        match self {
            Self::Pbf => "PBF (the scene file's settings)",
            Self::Dfsph => "DFSPH (0.01 % / 0.1 %)",
            Self::Tait => "Tait (c = 10 √(2gH))",
            Self::SoftGas => "Müller's soft gas (Kelager)",
        }
    }

    /// `scene` (a PBF scene file) with this solver at its recommended settings, spacing `d` m.
    fn apply(self, mut scene: Scene, d: f32, height: f32) -> Scene {
        scene.fluid.spacing = Some(d);
        match self {
            Self::Pbf => {}
            Self::Dfsph => {
                scene.pressure = PressureModel::Dfsph(Default::default());
                scene.fluid.kernel = Some(SmoothingKernel::CubicSpline);
                scene.viscosity = Some(Viscosity::new(0.01));
                scene.time.cfl = 0.4;
            }
            Self::Tait => {
                let k = sph_core::presets::stiffness_for_column(height, GRAVITY as f32);
                scene.pressure = PressureModel::Tait(Tait {
                    speed_of_sound: k.sqrt(),
                    ..Tait::default()
                });
                scene.viscosity = Some(Viscosity::new(0.01));
                scene.time.cfl = 0.4;
            }
            // Kelager's water (`presets::muller2003_water`) at spacing `d`: his support ratio,
            // stiffness, viscosity and surface tension, with the paper's kernels and walls.
            Self::SoftGas => {
                let water = sph_core::presets::muller2003_water();
                let (h, d0) = (water.fluid.support_radius, water.fluid.spacing);
                scene.fluid = Fluid {
                    spacing: Some(d),
                    support_ratio: h
                        .zip(d0)
                        .map_or(water.fluid.support_ratio, |(h, d0)| h / d0),
                    support_radius: None,
                    mass: None,
                    ..water.fluid
                };
                scene.pressure = water.pressure;
                scene.pressure_force = water.pressure_force;
                scene.viscosity = water.viscosity;
                scene.surface_tension = water.surface_tension;
                scene.boundary = water.boundary;
                scene.time.cfl = 0.4;
            }
        }
        scene
    }
}

/// One run: whether it kept up, and what it reached.
struct Trial {
    particles: usize,
    kept_up: bool,
    wall: f64,
    steps: u64,
    mean_error: f64,
    /// Dam break: the front (largest x, m) at 0.2 s; pour: particles outside the glass.
    measure: f64,
}

/// [`run_once`] three times; the run of the median wall time.
fn run(scene: Scene, seconds: f64, pour: bool) -> Result<Trial, SphError> {
    let mut trials = (0..3)
        .map(|_| run_once(scene.clone(), seconds, pour))
        .collect::<Result<Vec<_>, _>>()?;
    trials.sort_by(|a, b| a.wall.total_cmp(&b.wall));
    Ok(trials.swap_remove(1))
}

fn run_once(scene: Scene, seconds: f64, pour: bool) -> Result<Trial, SphError> {
    let mut sim = Simulation::new(scene)?;
    let start = Instant::now();
    let (mut error, mut front) = (0.0, f64::NAN);
    let frames = (seconds * 60.0).round() as u32;
    for k in 1..=frames {
        let before = sim.diagnostics().steps;
        let late = || start.elapsed().as_secs_f64() > seconds;
        sim.advance_to_while(f64::from(k) / 60.0, || !late())?;
        let taken = sim.diagnostics().steps - before;
        error += f64::from(sim.diagnostics().mean_density_error) * taken as f64;
        if k == 12 {
            front = sim
                .positions()
                .iter()
                .map(|p| p.x)
                .fold(0.0, f32::max)
                .into();
        }
        if late() {
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let steps = sim.diagnostics().steps;
    let outside = sim
        .positions()
        .iter()
        .filter(|p| p.x.hypot(p.z) > 0.04)
        .count();
    Ok(Trial {
        particles: sim.len(),
        kept_up: wall <= seconds && sim.time() >= seconds - 1e-9,
        wall,
        steps,
        mean_error: error / steps.max(1) as f64,
        measure: if pour { outside as f64 } else { front },
    })
}

/// The dam break of `n³` particles with `solver`.
fn dam_break(solver: Solver, n: u32) -> Result<Trial, SphError> {
    let base = Scene::from_toml_str(include_str!("../scenes/pbf_dam_break.toml"))?;
    run(solver.apply(base, 0.4 / n as f32, 0.4), 1.0, false)
}

/// The pour at spacing `d` (m), the nozzle's budget filling 0.8 of the glass.
fn pour(solver: Solver, d: f32) -> Result<Trial, SphError> {
    let mut base = Scene::from_toml_str(include_str!("../scenes/pour_glass.toml"))?;
    let cavity = std::f32::consts::PI * 0.036f32.powi(2) * 0.096;
    base.emitters[0].max_particles = (0.8 * cavity / d.powi(3)) as usize;
    run(solver.apply(base, d, 0.12), 3.0, true)
}

/// The largest setting in `ladder` (coarse to fine) that kept up, after the first that did not.
fn largest(ladder: &[f32], trial: impl Fn(f32) -> Result<Trial, SphError>) -> Option<Trial> {
    let mut best = None;
    for &step in ladder {
        match trial(step) {
            Ok(t) if t.kept_up => best = Some(t),
            Ok(_) => break,
            Err(e) => {
                eprintln!("  {e}");
                break;
            }
        }
    }
    best
}

fn row(scene: &str, solver: Solver, best: Option<Trial>, measure: &str) {
    match best {
        Some(t) => println!(
            "| {scene} | {} | {} | {:.2} | {} | {:.2} % | {measure} {:.3} |",
            solver.name(),
            t.particles,
            t.wall,
            t.steps,
            100.0 * t.mean_error,
            t.measure
        ),
        None => println!("| {scene} | {} | none kept up | | | | |", solver.name()),
    }
}

/// Prints the table.
pub fn run_table(settings: &Settings) {
    let solvers: &[Solver] = if settings.quick {
        &[Solver::Pbf]
    } else {
        &Solver::ALL
    };
    println!(
        "| scene | solver | largest N in real time | wall s | steps | mean density error | \
         measure |\n|---|---|---:|---:|---:|---:|---|"
    );
    let cubes: Vec<f32> = (6..=40).step_by(2).map(|n| n as f32).collect();
    for &solver in solvers {
        let best = largest(&cubes, |n| dam_break(solver, n as u32));
        row("dam break 0.4 m, 1 s", solver, best, "front at 0.2 s (m)");
    }
    let spacings = [
        0.012, 0.01, 0.008, 0.007, 0.006, 0.0055, 0.005, 0.0045, 0.004,
    ];
    for &solver in solvers {
        let best = largest(&spacings, |d| pour(solver, d));
        row(
            "pour into the glass, 3 s",
            solver,
            best,
            "outside the glass",
        );
    }
}
