//! `sphfluid study`: the speed–accuracy study over a grid of settings, written as a CSV, a
//! JSON file, a markdown report and one Pareto plot per accuracy metric.

mod plot;
mod report;

use sph_core::study::stability::{self, CriticalCfl, Trial};
use sph_core::study::{self, Case, Extent, Outcome};
use std::path::{Path, PathBuf};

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
}

/// Everything one study found.
pub struct Findings {
    pub extent: Extent,
    pub outcomes: Vec<Outcome>,
    pub adaptive: Vec<Trial>,
    pub fixed: Vec<Trial>,
    pub critical: Vec<CriticalCfl>,
}

/// Runs the study and writes its files; returns the report's path.
pub fn run(settings: &Settings) -> Result<PathBuf, Box<dyn std::error::Error>> {
    let extent = if settings.quick {
        Extent::Quick
    } else {
        Extent::Full
    };
    std::fs::create_dir_all(&settings.out)
        .map_err(|e| format!("cannot create {}: {e}", settings.out.display()))?;
    let cases = study::grid(extent);
    let mut outcomes = Vec::with_capacity(cases.len());
    for (i, case) in cases.iter().enumerate() {
        let outcome = measured(case)?;
        println!("[{:>3}/{}] {}", i + 1, cases.len(), report::line(&outcome));
        outcomes.push(outcome);
    }
    let mut findings = Findings {
        extent,
        outcomes,
        adaptive: Vec::new(),
        fixed: Vec::new(),
        critical: Vec::new(),
    };
    if !settings.no_stability {
        println!("stability sweeps ...");
        sweep(&mut findings)?;
    }
    write(&settings.out, &findings)
}

/// Runs a case, counting the heap it holds above what was held before.
fn measured(case: &Case) -> Result<Outcome, Box<dyn std::error::Error>> {
    crate::ALLOCATOR.reset_peak_usage();
    let before = crate::ALLOCATOR.current_usage();
    let mut outcome = study::run_case(case)?;
    outcome.peak_memory_bytes = Some(crate::ALLOCATOR.peak_usage().saturating_sub(before) as u64);
    Ok(outcome)
}

fn sweep(findings: &mut Findings) -> Result<(), Box<dyn std::error::Error>> {
    findings.adaptive = stability::run_trials(&stability::adaptive_grid())?;
    findings.fixed = stability::run_trials(&stability::fixed_grid())?;
    findings.critical = stability::critical_cfls(&stability::CRITICAL_STIFFNESSES)?;
    Ok(())
}

fn write(out: &Path, findings: &Findings) -> Result<PathBuf, Box<dyn std::error::Error>> {
    let csv = out.join("study.csv");
    std::fs::write(&csv, report::csv(&findings.outcomes))?;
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
