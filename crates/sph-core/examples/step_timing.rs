//! Times fixed steps of the seeded dam break, the Rust side of the Python overhead benchmark
//! (`crates/sph-py/benches/overhead.py` runs both): `step_timing PARTICLES STEPS REPEATS` prints
//! the dt used and the median seconds for STEPS steps.

use sph_core::{Simulation, presets};
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("arguments are whole numbers"))
        .collect();
    let [particles, steps, repeats] = args[..] else {
        eprintln!("usage: step_timing PARTICLES STEPS REPEATS");
        std::process::exit(2);
    };
    let mut times = Vec::with_capacity(repeats);
    let mut dt = 0.0;
    for _ in 0..repeats {
        let mut sim = Simulation::new(presets::dam_break(particles)).expect("the preset is valid");
        dt = 0.8
            * sim
                .time_step_limits()
                .iter()
                .map(|l| l.1)
                .fold(f32::INFINITY, f32::min);
        let start = Instant::now();
        for _ in 0..steps {
            sim.step(dt).expect("a step within the stable limit");
        }
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!("dt {dt:e} median {:.6}", times[times.len() / 2]);
}
