//! The peers' dam break in sphfluid, measured as `../shared/peers/` measures SPlisHSPlasH and
//! salva, so that one sitting gives comparable lines: `peer_dam_break [N] [REPEATS] [THREADS]`
//! (N: 10k, 50k, 200k or a particle count; 3 repeats and 2 threads by default).
//!
//! The scene is theirs: a 0.4 m cube of n³ particles at (i + ½)d in the corner of a closed
//! 1.6 × 0.67 × 0.6 m tank, support 2d, the cubic spline, ρ₀ = 1000 kg/m³, DFSPH at 0.05 %
//! density and 0.1 % divergence error with at least two density iterations, one layer of
//! boundary particles, the CFL step 0.4 d/v_max capped at 5 ms, 1 s simulated. Viscosity is
//! SPlisHSPlasH's "Standard viscosity" of the harness, ν = 0.01 m²/s, as μ = ρ₀ν = 10 Pa·s.
//! The timed region is the steps alone. Each run prints steps, wall seconds, milliseconds per
//! step, particle-steps per second, the mean over steps of the mean compression
//! `max(ρ/ρ₀ − 1, 0)`, the mean iterations per step of the density and the divergence solve
//! (SPlisHSPlasH's log gives the first as `mean_solver_iters`), and the front (largest x) at
//! the first step ending at or after 0.1, 0.2, 0.3 and 0.4 s; then the median run by wall time.

use sph_core::forces::Viscosity;
use sph_core::presets::dfsph_dam_break;
use sph_core::pressure::PressureModel;
use sph_core::{Scene, Simulation};
use std::time::Instant;

const BLOCK: f32 = 0.4;
const SECONDS: f64 = 1.0;
const FRONT_TIMES: [f64; 4] = [0.1, 0.2, 0.3, 0.4];
/// SPlisHSPlasH's kinematic viscosity in the harness, m²/s.
const NU: f32 = 0.01;

struct Run {
    particles: usize,
    boundary: usize,
    steps: u64,
    wall: f64,
    mean_error: f64,
    /// Mean iterations per step of the density and the divergence solve.
    iterations: [f64; 2],
    fronts: Vec<f32>,
}

fn scene(per_side: usize) -> Scene {
    let mut scene = dfsph_dam_break(BLOCK / per_side as f32);
    if let PressureModel::Dfsph(d) = &mut scene.pressure {
        d.density_tolerance = 5e-4;
        d.divergence_tolerance = 1e-3;
        d.max_iterations = 100;
    }
    scene.viscosity = Some(Viscosity::new(scene.fluid.rest_density * NU));
    scene
}

/// One substep of the adaptive stepping toward `target` (the same substeps `advance_to` takes).
fn substep(sim: &mut Simulation, target: f64) {
    let mut asked = 0;
    sim.advance_to_while(target, || {
        asked += 1;
        asked == 1
    })
    .expect("the dam break runs");
}

fn run(per_side: usize) -> Run {
    let mut sim = Simulation::new(scene(per_side)).expect("the scene is valid");
    let (mut wall, mut error_sum, mut fronts) = (0.0, 0.0, Vec::new());
    let mut iterations = [0.0; 2];
    while sim.time() < SECONDS {
        let start = Instant::now();
        substep(&mut sim, SECONDS);
        wall += start.elapsed().as_secs_f64();
        let d = sim.diagnostics();
        error_sum += f64::from(d.mean_density_error);
        iterations[0] += f64::from(d.pressure_solve.iterations);
        iterations[1] += f64::from(d.divergence_solve.iterations);
        while fronts.len() < FRONT_TIMES.len() && sim.time() >= FRONT_TIMES[fronts.len()] - 1e-9 {
            fronts.push(sim.positions().iter().map(|p| p.x).fold(0.0, f32::max));
        }
    }
    let steps = sim.diagnostics().steps;
    Run {
        particles: sim.len(),
        boundary: sim.boundary_particle_count(),
        steps,
        wall,
        mean_error: error_sum / steps as f64,
        iterations: iterations.map(|n| n / steps as f64),
        fronts,
    }
}

fn per_side(arg: &str) -> usize {
    let n: f64 = match arg {
        "10k" => 10_000.0,
        "50k" => 50_000.0,
        "200k" => 200_000.0,
        n => n.parse().expect("N is 10k, 50k, 200k or a particle count"),
    };
    n.cbrt().round().max(1.0) as usize
}

fn print(label: &str, r: &Run) {
    let fronts: Vec<String> = r.fronts.iter().map(|f| format!("{f:.3}")).collect();
    println!(
        "{label}sphfluid dfsph N={} nb={} steps={} wall={:.2}s ms/step={:.2} pstep/s={:.3e} err_avg={:.2e} iterations={:.2}/{:.2} fronts=[{}]",
        r.particles,
        r.boundary,
        r.steps,
        r.wall,
        1e3 * r.wall / r.steps as f64,
        (r.particles as f64 * r.steps as f64) / r.wall,
        r.mean_error,
        r.iterations[0],
        r.iterations[1],
        fronts.join(", ")
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let side = per_side(args.first().map_or("10k", String::as_str));
    let repeats: usize = args.get(1).map_or(3, |a| a.parse().expect("REPEATS"));
    let threads: usize = args.get(2).map_or(2, |a| a.parse().expect("THREADS"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let mut runs: Vec<Run> = (0..repeats.max(1))
        .map(|_| {
            let r = pool.install(|| run(side));
            print(&format!("threads={threads} "), &r);
            r
        })
        .collect();
    runs.sort_by(|a, b| a.wall.total_cmp(&b.wall));
    print(
        &format!("median of {} (threads={threads}): ", runs.len()),
        &runs[runs.len() / 2],
    );
}
