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
    /// Run only this benchmark's cases (repeat for several; all when absent).
    #[arg(long, value_enum)]
    pub benchmark: Vec<BenchmarkName>,
}

/// A benchmark as `--benchmark` names it: as the study's files do (`dam_break`, `cube_to_sphere`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum BenchmarkName {
    DamBreak,
    Hydrostatic,
    Droplet,
    CubeToSphere,
}

impl From<BenchmarkName> for Benchmark {
    fn from(b: BenchmarkName) -> Self {
        match b {
            BenchmarkName::DamBreak => Self::DamBreak,
            BenchmarkName::Hydrostatic => Self::Hydrostatic,
            BenchmarkName::Droplet => Self::Droplet,
            BenchmarkName::CubeToSphere => Self::CubeToSphere,
        }
    }
}

/// Runs the study and writes its files; returns the report's path.
pub fn run(settings: &Settings) -> Result<PathBuf, sph_study::StudyError> {
    let extent = if settings.quick {
        Extent::Quick
    } else {
        Extent::Full
    };
    let benchmarks: Vec<Benchmark> = settings.benchmark.iter().map(|&b| b.into()).collect();
    sph_study::run_study(
        extent,
        &benchmarks,
        !settings.no_stability,
        &settings.out,
        &crate::ALLOCATOR,
        |i, n, outcome| println!("[{:>3}/{n}] {}", i + 1, report::line(outcome)),
    )
}
