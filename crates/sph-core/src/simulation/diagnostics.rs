//! What a step reports: time, step size, density error, energy and particle counts.

use crate::solver::dfsph::SolveReport;
use crate::timestep::TimeStepLimit;
use serde::{Deserialize, Serialize};

/// The state of a simulation after its last step (SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Simulated time, s.
    pub time: f64,
    /// The last step size, s.
    pub dt: f32,
    /// The longest step the stability limits and the solver's own control allowed at the last
    /// step, s: `dt`, unless that step was cut short to land on the target of `advance`; after
    /// `step(dt)`, the caller's `dt`.
    #[serde(default)]
    pub allowed_dt: f32,
    /// What chose (adaptive) or checked (fixed) the last step size.
    pub limit: TimeStepLimit,
    /// Steps taken since the start.
    pub steps: u64,
    /// Substeps taken by the last `advance` (1 after `step`).
    pub substeps: u32,
    /// Particles now.
    pub particles: usize,
    /// Mean compression `max(ρ/ρ₀ − 1, 0)` over particles at the last step, dimensionless.
    pub mean_density_error: f32,
    /// Largest compression `ρ/ρ₀ − 1` at the last step, dimensionless (0 if none is compressed).
    pub max_density_error: f32,
    /// Total kinetic energy `½ Σ m |v|²`, J.
    pub kinetic_energy: f64,
    /// Largest particle speed, m/s.
    pub max_speed: f32,
    /// Mean number of neighbours within the support radius at the last step.
    pub mean_neighbours: f32,
    /// Particles emitted since the start.
    pub emitted: usize,
    /// Particles removed by the kill box since the start.
    pub removed: usize,
    /// DFSPH's constant-density solve in the last step (zero for the state equations).
    #[serde(default)]
    pub pressure_solve: SolveReport,
    /// DFSPH's divergence-free solve in the last step (zero for the state equations).
    #[serde(default)]
    pub divergence_solve: SolveReport,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            time: 0.0,
            dt: 0.0,
            allowed_dt: 0.0,
            limit: TimeStepLimit::Fixed,
            steps: 0,
            substeps: 0,
            particles: 0,
            mean_density_error: 0.0,
            max_density_error: 0.0,
            kinetic_energy: 0.0,
            max_speed: 0.0,
            mean_neighbours: 0.0,
            emitted: 0,
            removed: 0,
            pressure_solve: SolveReport::default(),
            divergence_solve: SolveReport::default(),
        }
    }
}
