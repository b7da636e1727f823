//! SPlisHSPlasH's dam break with DFSPH and boundary particles, timed: a table of wall seconds
//! per simulated second and particle-steps per second at 10.6k, 50k and 200k particles.
//!
//! `cargo bench --bench dfsph_dam_break` simulates 1 s at 10.6k (the median of three runs) and
//! 0.25 s at the larger sizes; `-- --full` simulates 1 s at every size.

use sph_core::Simulation;
use sph_core::presets::dfsph_dam_break;
use std::time::Instant;

struct Run {
    particles: usize,
    boundary: usize,
    steps: u64,
    wall: f64,
    particle_steps: f64,
    iterations: f64,
    divergence_iterations: f64,
    front: f32,
}

/// Simulates `seconds` of the dam break at `spacing` (m) in frames of 20 ms.
fn run(spacing: f32, seconds: f64) -> Run {
    let mut sim = Simulation::new(dfsph_dam_break(spacing)).expect("the preset is valid");
    let (mut particle_steps, mut iterations, mut divergence) = (0.0, 0.0, 0.0);
    let start = Instant::now();
    let frames = (seconds / 0.02).round() as usize;
    for frame in 1..=frames {
        let before = sim.diagnostics().steps;
        let d = *sim
            .advance_to(frame as f64 * 0.02)
            .expect("the dam break runs");
        let steps = (d.steps - before) as f64;
        particle_steps += steps * sim.len() as f64;
        // The last substep's counts stand for the frame's.
        iterations += steps * d.pressure_solve.iterations as f64;
        divergence += steps * d.divergence_solve.iterations as f64;
    }
    let wall = start.elapsed().as_secs_f64();
    let d = sim.diagnostics();
    Run {
        particles: sim.len(),
        boundary: sim.boundary_particle_count(),
        steps: d.steps,
        wall,
        particle_steps,
        iterations: iterations / d.steps as f64,
        divergence_iterations: divergence / d.steps as f64,
        front: sim.positions().iter().map(|p| p.x).fold(0.0, f32::max),
    }
}

fn main() {
    let full = std::env::args().any(|a| a == "--full");
    println!(
        "| fluid | boundary | simulated | wall | wall / simulated s | steps | density / divergence iterations | particle-steps/s | front |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (spacing, repeats) in [(0.0182f32, 3), (0.4 / 37.0, 1), (0.4 / 58.0, 1)] {
        let seconds = if full || repeats > 1 { 1.0 } else { 0.25 };
        let mut runs: Vec<Run> = (0..repeats).map(|_| run(spacing, seconds)).collect();
        runs.sort_by(|a, b| a.wall.total_cmp(&b.wall));
        let r = &runs[runs.len() / 2];
        println!(
            "| {} | {} | {seconds} s | {:.2} s | {:.2} s | {} | {:.1} / {:.1} | {:.3e} | {:.2} m |",
            r.particles,
            r.boundary,
            r.wall,
            r.wall / seconds,
            r.steps,
            r.iterations,
            r.divergence_iterations,
            r.particle_steps / r.wall,
            r.front
        );
    }
}
