//! A whole study: every case of a grid, the stability sweeps, and the files they are written
//! to (a CSV, a JSON file, the markdown report and one Pareto plot per metric).

use crate::report::Findings;
use crate::stability;
use crate::{Benchmark, Case, Extent, Outcome, grid, measure, plot, report, run_case};
use peak_alloc::PeakAlloc;
use sph_core::SphError;
use std::path::{Path, PathBuf};

/// What can stop a study.
pub type StudyError = Box<dyn std::error::Error>;

/// Runs `case`, with its `peak_memory_bytes` the most heap `allocator` held above what it held
/// before (the caller's global allocator).
pub fn run_case_measured(case: &Case, allocator: &PeakAlloc) -> Result<Outcome, SphError> {
    let (outcome, peak) = measure::peak_memory(allocator, || run_case(case));
    outcome.map(|mut o| {
        o.peak_memory_bytes = Some(peak);
        o
    })
}

/// Runs the grid of `extent` (only the cases of `benchmarks`, or all when it is empty, and the
/// stability sweeps if `stability`), calling `progress` with each finished run's index, the
/// count and the run, and writes the files into `out`; returns the report's path.
pub fn run_study(
    extent: Extent,
    benchmarks: &[Benchmark],
    stability: bool,
    out: &Path,
    allocator: &PeakAlloc,
    mut progress: impl FnMut(usize, usize, &Outcome),
) -> Result<PathBuf, StudyError> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut cases = grid(extent);
    if !benchmarks.is_empty() {
        cases.retain(|c| benchmarks.contains(&c.benchmark));
    }
    let mut outcomes = Vec::with_capacity(cases.len());
    for (i, case) in cases.iter().enumerate() {
        let outcome = run_case_measured(case, allocator)?;
        progress(i, cases.len(), &outcome);
        outcomes.push(outcome);
    }
    let mut findings = Findings {
        extent,
        outcomes,
        adaptive: Vec::new(),
        fixed: Vec::new(),
        critical: Vec::new(),
        pbf: Vec::new(),
    };
    if stability {
        println!("stability sweeps ...");
        findings.adaptive = stability::run_trials(&stability::adaptive_grid())?;
        findings.fixed = stability::run_trials(&stability::fixed_grid())?;
        findings.critical = stability::critical_cfls(&stability::CRITICAL_STIFFNESSES)?;
        findings.pbf = stability::run_trials(&stability::pbf_grid())?;
    }
    write(out, &findings)
}

/// Writes the study's files into `out`; returns the report's path.
pub fn write(out: &Path, findings: &Findings) -> Result<PathBuf, StudyError> {
    let csv = out.join("study.csv");
    std::fs::write(&csv, report::csv(&findings.outcomes)?)?;
    let json = out.join("study.json");
    std::fs::write(&json, serde_json::to_string_pretty(&findings.outcomes)?)?;
    let plots = plot::pareto_plots(out, &findings.outcomes)?;
    let md = out.join("study.md");
    std::fs::write(&md, report::markdown(findings, &plots))?;
    println!(
        "wrote {}, {} and {} plots",
        csv.display(),
        json.display(),
        plots.len()
    );
    Ok(md)
}
