//! Measures the pairing instability and the walls' stacking in a scene (by default the resting
//! tank, `scenes/hydrostatic.toml`) under every density kernel, boundary model and pressure
//! force: `clumping [SCENE] [SECONDS]` prints a Markdown table of the particles that have a
//! neighbour closer than a tenth of the spacing, those at one point (closer than 10⁻⁶ m), the
//! kinetic energy left and the wall time. A combination the scene validation refuses is shown
//! with its reason.

use sph_core::boundary::BoundaryModel;
use sph_core::kernel::SmoothingKernel;
use sph_core::pressure::PressureForce;
use sph_core::{Scene, Simulation};
use std::time::Instant;

const KERNELS: [(SmoothingKernel, &str); 3] = [
    (SmoothingKernel::Poly6, "poly6"),
    (SmoothingKernel::CubicSpline, "cubic spline"),
    (SmoothingKernel::WendlandC2, "Wendland C2"),
];
const BOUNDARIES: [(BoundaryModel, &str); 2] = [
    (BoundaryModel::Collide, "collide"),
    (BoundaryModel::Particles, "particles"),
];
const FORCES: [(PressureForce, &str); 2] = [
    (PressureForce::Monaghan1992, "monaghan1992"),
    (PressureForce::Muller2003, "muller2003"),
];
/// Fractions of the run at which the close particles are counted.
const CHECKPOINTS: [f64; 3] = [0.25, 0.5, 1.0];

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "scenes/hydrostatic.toml".into());
    let seconds: f64 = match args.next().map(|s| s.parse()) {
        None => 1.0,
        Some(Ok(s)) if s > 0.0 && f64::is_finite(s) => s,
        Some(_) => fail("SECONDS must be a positive number"),
    };
    let scene =
        Scene::from_path(std::path::Path::new(&path)).unwrap_or_else(|e| fail(&e.to_string()));
    println!("{path}, {seconds} s; particles with a neighbour closer than 0.1 d at each time\n");
    let times: Vec<String> = CHECKPOINTS
        .iter()
        .map(|f| format!("{:.2} s", f * seconds))
        .collect();
    println!(
        "| kernel | boundary | pressure force | {} | at one point | kinetic energy | wall |",
        times.join(" | ")
    );
    println!(
        "|---|---|---|{}---:|---:|---:|",
        "---:|".repeat(times.len())
    );
    for (force, force_name) in FORCES {
        for (boundary, boundary_name) in BOUNDARIES {
            for (kernel, kernel_name) in KERNELS {
                let mut variant = scene.clone();
                variant.fluid.kernel = Some(kernel);
                variant.boundary = boundary;
                variant.pressure_force = force;
                let row = measure(variant, seconds);
                println!("| {kernel_name} | {boundary_name} | {force_name} | {row} |");
            }
        }
    }
}

/// One row's cells: the close counts at each checkpoint, then the rest.
fn measure(scene: Scene, seconds: f64) -> String {
    let mut sim = match Simulation::new(scene) {
        Ok(sim) => sim,
        Err(e) => return format!("refused ({}) |", refused_fields(&e.to_string())),
    };
    let d = sim.resolution().spacing;
    let start = Instant::now();
    let mut cells = Vec::new();
    for fraction in CHECKPOINTS {
        if let Err(e) = sim.advance_to(fraction * seconds) {
            cells.push(format!("failed: {e}"));
            return cells.join(" | ");
        }
        cells.push(sim.close_particles(0.1 * d).to_string());
    }
    cells.push(sim.close_particles(1e-6).to_string());
    cells.push(format!("{:.2e} J", sim.diagnostics().kinetic_energy));
    cells.push(format!("{:.0} s", start.elapsed().as_secs_f64()));
    cells.join(" | ")
}

/// The fields a validation error names (its lines read `  - FIELD: why`).
fn refused_fields(message: &str) -> String {
    let fields: Vec<&str> = message
        .lines()
        .filter_map(|l| l.trim().strip_prefix("- ")?.split(':').next())
        .collect();
    fields.join(", ")
}

fn fail(message: &str) -> ! {
    eprintln!("clumping: {message}\nusage: clumping [SCENE] [SECONDS]");
    std::process::exit(2);
}
