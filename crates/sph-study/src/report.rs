//! The study's tables: one CSV row per run, and the markdown report with the recommendations,
//! the stability tables and every run.

use crate::pareto::best_within;
use crate::stability::{CriticalCfl, Stepping, Trial, Verdict};
use crate::{Case, Extent, Metric, Outcome};
use sph_core::boundary::BoundaryModel;
use sph_core::kernel::SmoothingKernel;
use sph_core::pressure::MAX_PBF_CFL;
use sph_core::timestep::MAX_ACOUSTIC_CFL;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::PathBuf;

/// Everything one study found.
pub struct Findings {
    /// The grid that was run.
    pub extent: Extent,
    /// One outcome per case, in grid order.
    pub outcomes: Vec<Outcome>,
    /// The stability sweep with adaptive steps (empty if skipped).
    pub adaptive: Vec<Trial>,
    /// The stability sweep with fixed steps (empty if skipped).
    pub fixed: Vec<Trial>,
    /// The largest stable acoustic CFL factor per stiffness (empty if skipped).
    pub critical: Vec<CriticalCfl>,
    /// PBF's stability sweep (empty if skipped).
    pub pbf: Vec<Trial>,
}

const COLUMNS: [&str; 20] = [
    "label",
    "benchmark",
    "resolution",
    "solver",
    "cfl",
    "support_ratio",
    "boundary",
    "kernel",
    "surface_tension",
    "viscosity_pa_s",
    "no_slip",
    "depth_over_a",
    "particles",
    "spacing_m",
    "simulated_s",
    "steps",
    "wall_s",
    "wall_per_simulated_s",
    "particle_steps_per_s",
    "peak_memory_bytes",
];

fn kernel_name(k: Option<SmoothingKernel>) -> &'static str {
    match k {
        None => "default",
        Some(SmoothingKernel::Poly6) => "poly6",
        Some(SmoothingKernel::CubicSpline) => "cubic_spline",
        Some(SmoothingKernel::WendlandC2) => "wendland_c2",
    }
}

fn boundary_name(b: BoundaryModel) -> &'static str {
    match b {
        BoundaryModel::Collide => "collide",
        BoundaryModel::Particles => "particles",
    }
}

/// One row per run; a metric a benchmark does not give is empty, and so is a failure if none.
/// Fields are quoted where they need it (a failure's message may hold commas and quotes).
pub fn csv(outcomes: &[Outcome]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let metrics = Metric::ALL.iter().map(|m| m.name());
    w.write_record(COLUMNS.iter().copied().chain(metrics).chain(["failure"]))?;
    for o in outcomes {
        w.write_record(row(o))?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes).expect("every field is a Rust string"))
}

fn row(o: &Outcome) -> Vec<String> {
    let c = &o.case;
    let mut fields = vec![
        c.label(),
        c.benchmark.name().to_string(),
        c.resolution.to_string(),
        c.solver.name().to_string(),
        c.cfl.to_string(),
        c.support_ratio.to_string(),
        boundary_name(c.boundary).to_string(),
        kernel_name(c.kernel).to_string(),
        c.surface_tension_name().unwrap_or_default().to_string(),
        c.viscosity.map_or(String::new(), |mu| mu.to_string()),
        c.no_slip.to_string(),
        c.depth.map_or(String::new(), |k| k.to_string()),
        o.particles.to_string(),
        o.spacing.to_string(),
        o.simulated.to_string(),
        o.steps.to_string(),
        format!("{:.4}", o.wall_seconds),
        format!("{:.4}", o.wall_per_simulated()),
        format!("{:.0}", o.particle_steps_per_second()),
        o.peak_memory_bytes.map_or(String::new(), |b| b.to_string()),
    ];
    for m in Metric::ALL {
        let v = o
            .metrics
            .get(&m)
            .map_or(String::new(), |v| format!("{v:.6}"));
        fields.push(v);
    }
    fields.push(o.failure.clone().unwrap_or_default());
    fields
}

/// The progress line of one run.
pub fn line(o: &Outcome) -> String {
    let metrics: Vec<String> = o
        .metrics
        .iter()
        .map(|(m, v)| format!("{} {v:.4}", m.name()))
        .collect();
    format!(
        "{:<52} {:>6} particles {:>7.2} s wall ({:>7.2} s per simulated s)  {}{}",
        o.case.label(),
        o.particles,
        o.wall_seconds,
        o.wall_per_simulated(),
        metrics.join(", "),
        o.failure
            .as_deref()
            .map_or(String::new(), |f| format!("  [{f}]"))
    )
}

/// The budgets of the recommendation table: every decade from the cheapest run's to the
/// dearest's, in wall seconds per simulated second.
fn budgets(costs: &[f64]) -> Vec<f64> {
    let finite = costs.iter().copied().filter(|c| c.is_finite() && *c > 0.0);
    let (lo, hi) = finite.fold((f64::INFINITY, 0.0f64), |(l, h), c| (l.min(c), h.max(c)));
    if !lo.is_finite() {
        return Vec::new();
    }
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (first..=last)
        .flat_map(|e| [10f64.powi(e), 3.0 * 10f64.powi(e)])
        .filter(|&b| b >= lo && b < 3.0 * hi)
        .collect()
}

/// `(cost, error)` of every run that measured `metric`.
pub fn points(outcomes: &[Outcome], metric: Metric) -> Vec<(usize, (f64, f64))> {
    outcomes
        .iter()
        .enumerate()
        .filter_map(|(i, o)| Some((i, (o.wall_per_simulated(), *o.metrics.get(&metric)?))))
        .collect()
}

/// The drops' interior pressure fitted across resolutions as `p/(2σ/R) = a + b R/d` for each
/// surface tension model and solver at the default knobs: `a` is the share of Laplace's pressure
/// that scales with the curvature (1 for `σ` the fluid's), and `2b σ/d` a pressure the model
/// adds whatever the curvature (a flat surface's binding, growing as the spacing shrinks).
fn laplace_fit(s: &mut String, outcomes: &[Outcome]) {
    let mut series: BTreeMap<(&str, &str), Vec<(f64, f64)>> = BTreeMap::new();
    for o in outcomes {
        let c = &o.case;
        let default = Case {
            surface_tension: c.surface_tension,
            ..Case::new(c.benchmark, c.resolution, c.solver)
        };
        if let (true, Some(&ratio)) = (*c == default, o.metrics.get(&Metric::LaplaceRatio)) {
            let key = (
                c.surface_tension_name().unwrap_or_default(),
                c.solver.name(),
            );
            series
                .entry(key)
                .or_default()
                .push((f64::from(c.resolution), ratio));
        }
    }
    series.retain(|_, points| points.len() >= 3);
    if series.is_empty() {
        return;
    }
    s.push_str(
        "## The drops' pressure: Laplace's share and a binding

",
    );
    s.push_str(
        "The settled drop's interior pressure over `2σ/R`, fitted across resolutions as \
         `a + b R/d`: `a` is the part that follows the curvature (1 when `σ` is the fluid's), \
         `2b σ/d` a pressure added whatever the curvature (it holds a flat surface too).\n\n",
    );
    s.push_str("| model | solver | R/d | p/(2σ/R) | a | binding (σ/d) | fit RMS |\n");
    s.push_str("|---|---|---|---|---:|---:|---:|\n");
    for ((model, solver), points) in &series {
        let (a, b, rms) = line_fit(points);
        let at = |f: fn(&(f64, f64)) -> String| points.iter().map(f).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            s,
            "| {model} | {solver} | {} | {} | {a:.2} | {:.2} | {rms:.2} |",
            at(|p| format!("{}", p.0)),
            at(|p| format!("{:.2}", p.1)),
            2.0 * b
        );
    }
    s.push('\n');
}

/// The least-squares line `y = a + b x` through `points`, and its RMS residual.
fn line_fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.0 / n, y + p.1 / n));
    let (sxx, sxy) = points.iter().fold((0.0, 0.0), |(xx, xy), p| {
        (xx + (p.0 - sx).powi(2), xy + (p.0 - sx) * (p.1 - sy))
    });
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let a = sy - b * sx;
    let rms = (points
        .iter()
        .map(|p| (p.1 - a - b * p.0).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    (a, b, rms)
}

fn recommendations(s: &mut String, outcomes: &[Outcome]) {
    s.push_str("## For a given budget, the most accurate setting\n\n");
    s.push_str(
        "Cost is wall-clock seconds per simulated second on this machine; a budget row names \
         the run with the smallest error among those that cost at most the budget.\n\n",
    );
    for metric in Metric::ALL.into_iter().filter(|m| m.is_traded()) {
        let found = points(outcomes, metric);
        if found.is_empty() {
            continue;
        }
        let pts: Vec<(f64, f64)> = found.iter().map(|p| p.1).collect();
        let _ = writeln!(s, "### `{}`: {}\n", metric.name(), metric.description());
        s.push_str("| budget (s per simulated s) | most accurate setting | error | cost |\n");
        s.push_str("|---:|---|---:|---:|\n");
        for budget in budgets(&pts.iter().map(|p| p.0).collect::<Vec<_>>()) {
            let Some(best) = best_within(&pts, budget) else {
                let _ = writeln!(s, "| ≤ {} | (none this cheap) | | |", budget_text(budget));
                continue;
            };
            let (index, (cost, error)) = found[best];
            let _ = writeln!(
                s,
                "| ≤ {} | `{}` | {error:.4} | {cost:.2} |",
                budget_text(budget),
                outcomes[index].case.label()
            );
        }
        s.push('\n');
    }
}

/// A budget as written: 0.3, 1, 30 (not 0.30000000000000004).
fn budget_text(b: f64) -> String {
    format!("{}", (b * 1e6).round() / 1e6)
}

/// A verdict as a table cell (the limits' formulas hold `|a|`).
fn verdict(t: &Trial) -> String {
    verdict_text(t).replace('|', "\\|")
}

fn verdict_text(t: &Trial) -> String {
    match &t.verdict {
        Verdict::Stable { .. } => "stable".into(),
        Verdict::Refused {
            limit, after_steps, ..
        } if *after_steps == 0 => format!("refused ({limit})"),
        Verdict::Refused {
            limit, after_steps, ..
        } => format!("refused after {after_steps} steps ({limit})"),
        Verdict::Invalid { reason } => format!("refused before it ran ({reason})"),
        Verdict::Failed { reason } => format!("**FAILED**: {reason}"),
    }
}

fn stability(s: &mut String, f: &Findings) {
    if f.adaptive.is_empty() {
        return;
    }
    s.push_str("## Stability at the extremes\n\n");
    s.push_str(
        "A 6³ block of water at rest in a tank (Müller's gas): finite, every particle inside and \
         no energy gained: kinetic + gravitational energy + the internal energy compression \
         stores (+ the cohesion's pair potential with Akinci's model) never above the start's \
         plus the surface energy σA the block could release, to 1 % of MgH/2 plus 10 % of the \
         largest kinetic energy (symplectic Euler's energy wobbles at λ = 1).\n\n",
    );
    adaptive_table(s, &f.adaptive);
    fixed_table(s, &f.fixed);
    critical_table(s, &f.critical);
    pbf_table(s, &f.pbf);
    s.push('\n');
}

/// PBF's sweep: how many combinations ran stably, how many were refused and why, and any
/// other.
fn pbf_table(s: &mut String, trials: &[Trial]) {
    if trials.is_empty() {
        return;
    }
    let count = |f: fn(&Verdict) -> bool| trials.iter().filter(|t| f(&t.verdict)).count();
    let stable = count(|v| matches!(v, Verdict::Stable { .. }));
    let invalid = count(|v| matches!(v, Verdict::Invalid { .. }));
    let refused = count(|v| matches!(v, Verdict::Refused { .. }));
    let _ = writeln!(
        s,
        "\n\nPBF (Macklin & Müller 2013), every combination of 2, 4 and 20 iterations, viscosity \
         0, 1, 10³ × water, CFL 0.1, 0.4, 1 and {MAX_PBF_CFL} and surface tension 0, 1, 100 × \
         water (adaptive, 0.2 s), then fixed steps of 10⁻⁶ to 10⁻¹ s: **{stable} of {} \
         stable**, {invalid} refused before they ran (PBF takes neither viscosity nor surface \
         tension), {refused} fixed steps refused naming the limit.\n",
        trials.len()
    );
    for t in trials
        .iter()
        .filter(|t| !matches!(t.verdict, Verdict::Stable { .. } | Verdict::Invalid { .. }))
    {
        let _ = writeln!(s, "- {:?}, {:?}: {}", t.knobs, t.stepping, verdict(t));
    }
}

/// The adaptive sweep: how many settings were stable, the worst energy, and every other one.
fn adaptive_table(s: &mut String, trials: &[Trial]) {
    let stable = trials
        .iter()
        .filter(|t| matches!(t.verdict, Verdict::Stable { .. }))
        .count();
    let worst = trials
        .iter()
        .filter_map(|t| match t.verdict {
            Verdict::Stable { energy_gain, .. } => Some(energy_gain),
            _ => None,
        })
        .fold(f64::NEG_INFINITY, f64::max);
    let _ = writeln!(
        s,
        "Adaptive steps, 0.2 s, every combination of stiffness 1, 10², 10⁴, 10⁶ m²/s², \
         viscosity 0, 1, 10³ × water, CFL 0.1, 0.4, {MAX_ACOUSTIC_CFL} and surface tension 0, \
         1, 100 × water (Müller's, Akinci's and Brackbill's): **{stable} of {} stable**; the \
         largest energy above the bound was {worst:.2e} MgH/2.\n",
        trials.len()
    );
    for t in trials
        .iter()
        .filter(|t| !matches!(t.verdict, Verdict::Stable { .. }))
    {
        let _ = writeln!(s, "- {:?}: {}", t.knobs, verdict(t));
    }
}

/// The fixed steps: a verdict per stiffness and step.
fn fixed_table(s: &mut String, trials: &[Trial]) {
    s.push_str(
        "\nFixed steps (0.05 s or 200 steps, water's viscosity): each either runs stably or is \
         refused up front naming the limit.\n\n| k (m²/s²) \\ dt (s) |",
    );
    let dts: Vec<f32> = trials
        .iter()
        .filter_map(|t| match t.stepping {
            Stepping::Fixed { dt, .. } => Some(dt),
            Stepping::Adaptive { .. } => None,
        })
        .fold(Vec::new(), |mut v, dt| {
            if !v.contains(&dt) {
                v.push(dt);
            }
            v
        });
    for dt in &dts {
        let _ = write!(s, " {dt:e} |");
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(dts.len()));
    let mut last = f32::NAN;
    for t in trials {
        if t.knobs.stiffness != last {
            last = t.knobs.stiffness;
            let _ = write!(s, "\n| {:e} |", last);
        }
        let _ = write!(s, " {} |", verdict(t));
    }
}

/// The critical CFL factor per stiffness.
fn critical_table(s: &mut String, critical: &[CriticalCfl]) {
    s.push_str(
        "\n\nCritical CFL: the largest fixed step found stable (bisection to 2 %, refusals off) \
         as `λ = dt·c/h`, against the CFL condition's 1 and the largest step accepted by \
         default (`cfl × fixed_dt_tolerance` = 0.4 × 2).\n\n\
         | k (m²/s²) | c (m/s) | measured λ | predicted λ | accepted λ |\n|---:|---:|---:|---:|---:|\n",
    );
    for c in critical {
        let _ = writeln!(
            s,
            "| {:e} | {:.0} | {:.2} | {:.2} | {:.2} |",
            c.stiffness,
            c.stiffness.sqrt(),
            c.measured,
            c.predicted,
            c.accepted
        );
    }
}

fn every_run(s: &mut String, outcomes: &[Outcome]) {
    s.push_str("## Every run\n\n| setting | particles | steps | wall s | s per simulated s | M particle-steps/s | peak MiB | errors |\n|---|---:|---:|---:|---:|---:|---:|---|\n");
    for o in outcomes {
        let mut errors: Vec<String> = o
            .metrics
            .iter()
            .map(|(m, v)| format!("{} {v:.4}", m.name()))
            .collect();
        if let Some(f) = &o.failure {
            errors.push(format!("({f})"));
        }
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {:.2} | {:.2} | {:.2} | {} | {} |",
            o.case.label(),
            o.particles,
            o.steps,
            o.wall_seconds,
            o.wall_per_simulated(),
            o.particle_steps_per_second() / 1e6,
            o.peak_memory_bytes
                .map_or("".into(), |b| format!("{:.1}", b as f64 / 1048576.0)),
            errors.join(", ")
        );
    }
}

/// The report: recommendations, plots, stability tables and every run.
pub fn markdown(f: &Findings, plots: &[(Metric, PathBuf)]) -> String {
    let mut s = format!(
        "# sphfluid study ({})\n\n{} runs on {} threads. Knobs: resolution (three levels per \
         benchmark, four for the oscillating drop in the full study), solver (Müller's gas soft and stiff, Tait, \
         DFSPH loose and tight, PBF), CFL factor, support radius `h/d`, boundary model, density \
         kernel (Wendland C2 unless the setting names another), surface tension model (the \
         drops); each benchmark's settings, metrics and \
         protocols are documented in `sph_study`. All accumulation is f32 with f64 \
         energies and moments; there is no other precision choice to sweep.\n\n",
        match f.extent {
            Extent::Quick => "quick",
            Extent::Full => "full",
        },
        f.outcomes.len(),
        rayon::current_num_threads()
    );
    recommendations(&mut s, &f.outcomes);
    laplace_fit(&mut s, &f.outcomes);
    s.push_str("## Pareto plots\n\n");
    for (metric, path) in plots {
        let name = path.file_name().map_or("".into(), |n| n.to_string_lossy());
        let _ = writeln!(s, "![{}]({name})\n", metric.description());
    }
    stability(&mut s, f);
    every_run(&mut s, &f.outcomes);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_fit_recovers_a_line() {
        let points = [(5.0, 2.0), (7.0, 2.6), (10.0, 3.5), (14.0, 4.7)];
        let (a, b, rms) = line_fit(&points);
        assert!(
            (a - 0.5).abs() < 1e-9 && (b - 0.3).abs() < 1e-9 && rms < 1e-9,
            "{a} {b}"
        );
    }

    #[test]
    fn budgets_cover_every_decade_of_cost() {
        assert_eq!(
            budgets(&[0.5, 3.0, 42.0]),
            vec![1.0, 3.0, 10.0, 30.0, 100.0]
        );
        assert_eq!(budgets(&[f64::NAN]), Vec::<f64>::new());
        assert_eq!(budget_text(budgets(&[0.25, 0.5])[0]), "0.3");
    }
}
