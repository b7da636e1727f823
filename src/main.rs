//! The sphfluid program: for now, simulates the embedded default scene and prints diagnostics.

use sph_core::{Scene, Simulation};

/// The default scene: the Martin & Moyce dam break.
const DEFAULT_SCENE: &str = include_str!("../scenes/dam_break.toml");

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), sph_core::SphError> {
    let scene = match std::env::args().nth(1) {
        Some(path) => Scene::from_path(path)?,
        None => Scene::from_toml_str(DEFAULT_SCENE)?,
    };
    let mut sim = Simulation::new(scene)?;
    println!(
        "{} particles, h = {:.4} m",
        sim.len(),
        sim.resolution().support_radius
    );
    println!(
        "{:>7} {:>6} {:>10} {:>10} {:>9} {:>9}",
        "t [s]", "steps", "dt [s]", "Ekin [J]", "vmax", "ρ err max"
    );
    let start = std::time::Instant::now();
    for _ in 0..20 {
        let d = sim.advance(0.05)?;
        println!(
            "{:7.3} {:6} {:10.3e} {:10.4} {:9.3} {:8.2}%",
            d.time,
            d.steps,
            d.dt,
            d.kinetic_energy,
            d.max_speed,
            100.0 * d.max_density_error
        );
    }
    println!("done in {:.2} s wall", start.elapsed().as_secs_f64());
    Ok(())
}
