//! The sphfluid program: `run` a scene into pictures and data, `view` it live in a window, list
//! the built-in `scenes`, `check` a scene file.

mod export;
mod progress;
mod realtime;
mod run;
mod scenes;
mod study;
mod view;

use clap::{Parser, Subcommand};
use run::{RenderMode, Settings};
use sph_core::{Scene, Simulation};
use std::path::PathBuf;
use std::process::ExitCode;

/// Counts heap allocations, so that `study` can report each run's peak memory.
#[global_allocator]
static ALLOCATOR: peak_alloc::PeakAlloc = peak_alloc::PeakAlloc;

/// Particle-based fluid simulation (Müller, Charypar & Gross 2003): scenes in, pictures and
/// data out.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scene (a TOML/JSON file or a built-in name) and write PNG frames, an
    /// animated GIF, particle files, checkpoints and summary.json.
    Run(Settings),
    /// Run the speed-accuracy study: validation scenes over a grid of settings, written as
    /// study.csv, study.json, study.md and Pareto plots.
    Study(study::Settings),
    /// Print the real-time capacity table: for the 0.4 m dam break and the pour into the glass,
    /// the largest particle count each solver keeps in real time on this machine.
    Realtime(realtime::Settings),
    /// Open a window that simulates a scene (a file or a built-in name) and draws it live:
    /// drag to pull the water, shift-drag to push, ctrl-drag to move the glass, F1 for help.
    View(view::Settings),
    /// List the built-in scenes.
    Scenes,
    /// Load and validate a scene (a file or a built-in name) as a run would, printing every
    /// problem with its place.
    Check {
        /// The scene file, or the name of a built-in scene.
        scene: String,
    },
}

/// A scene from a file path, or a built-in name.
fn load(scene: Option<&str>) -> Result<(String, Scene), Box<dyn std::error::Error>> {
    let name = scene.unwrap_or(scenes::BUILTIN[0].name);
    if let Some(b) = scenes::builtin(name) {
        return Ok((b.name.to_owned(), Scene::from_toml_str(b.toml)?));
    }
    let path = PathBuf::from(name);
    if !path.exists() {
        let names: Vec<&str> = scenes::BUILTIN.iter().map(|b| b.name).collect();
        return Err(format!(
            "{name}: no such file, and not a built-in scene ({})",
            names.join(", ")
        )
        .into());
    }
    Ok((name.to_owned(), Scene::from_path(&path)?))
}

fn execute(command: Command) -> Result<(), Box<dyn std::error::Error>> {
    match command {
        Command::Run(mut settings) => {
            let (name, scene) = load(settings.scene.as_deref())?;
            settings.scene = Some(name);
            let summary = run::run(scene, &settings)?;
            if settings.render != RenderMode::None {
                println!("wrote {}", settings.out.join("run.gif").display());
            }
            println!("wrote {}", summary.display());
        }
        Command::Study(settings) => {
            let report = study::run(&settings)?;
            println!("wrote {}", report.display());
        }
        Command::Realtime(settings) => realtime::run_table(&settings),
        Command::View(settings) => view::run(&settings)?,
        Command::Scenes => {
            for b in &scenes::BUILTIN {
                println!("{:<12} {}", b.name, b.summary());
            }
        }
        Command::Check { scene } => {
            let (name, parsed) = load(Some(&scene))?;
            Simulation::new(parsed)?;
            println!("{name}: ok");
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    // With no subcommand, the program does its main job: `run` with every default.
    let command = match Cli::parse().command {
        Some(command) => command,
        None => match Cli::parse_from(["sphfluid", "run"]).command {
            Some(command) => command,
            None => return ExitCode::FAILURE,
        },
    };
    match execute(command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
