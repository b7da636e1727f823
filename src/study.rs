//! `sphfluid study`: the speed–accuracy study of `sph_study` over a grid of settings, written as
//! a CSV, a JSON file, a markdown report and one Pareto plot per accuracy metric.

use sph_study::{Benchmark, Extent, report};
use std::path::PathBuf;

/// What `sphfluid study` takes.
#[derive(Clone, Debug, clap::Args)]
pub struct Settings {
    /// The coarse grid that finishes in a few minutes on 2 cores (what CI runs).
    #[arg(long)]
    pub quick: bool,
    /// Folder for study.csv, study.json, study.md and the pareto_*.png plots.
    #[arg(long, default_value = "out/study")]
    pub out: PathBuf,
    /// Skip the stability sweeps (their tables are then missing from study.md).
    #[arg(long)]
    pub no_stability: bool,
    /// Run only this benchmark's cases (dam_break, hydrostatic, droplet or cube_to_sphere, as
    /// the study's files name them; repeat for several; all when absent).
    #[arg(long, value_parser = benchmark)]
    pub benchmark: Vec<Benchmark>,
}

/// The benchmark `name` names, or what the names are.
fn benchmark(name: &str) -> Result<Benchmark, String> {
    Benchmark::ALL
        .into_iter()
        .find(|b| b.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = Benchmark::ALL.iter().map(|b| b.name()).collect();
            format!(
                "no benchmark is called {name:?}; the benchmarks are {}",
                names.join(", ")
            )
        })
}

/// Runs the study and writes its files; returns the report's path.
pub fn run(settings: &Settings) -> Result<PathBuf, sph_study::StudyError> {
    let extent = if settings.quick {
        Extent::Quick
    } else {
        Extent::Full
    };
    sph_study::run_study(
        extent,
        &settings.benchmark,
        !settings.no_stability,
        &settings.out,
        &crate::ALLOCATOR,
        |i, n, outcome| println!("[{:>3}/{n}] {}", i + 1, report::line(outcome)),
    )
}
