//! Time-step limits from the literature, and the settings that choose among them.

use crate::problems::Problems;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which stability limit set (or would break) a time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum TimeStepLimit {
    /// Acoustic CFL `λ h/(c + v_max)`.
    Acoustic,
    /// Velocity-only CFL `λ d/v_max` of an incompressible solver (`d` the particle diameter).
    VelocityCfl,
    /// Viscous diffusion `0.125 h²/ν`.
    Viscous,
    /// Body force `0.25 √(h/|a|max)`.
    BodyForce,
    /// Capillary waves `0.25 √(ρ₀h³/(2πσ))`.
    Capillary,
    /// DFSPH's convergence: a sixteenth of the stable step first; half the last step after a
    /// solve ran out of iterations; the allowed step held after a solve that needed more than
    /// half of them or a step cut short; else at most 1.5 times the last step.
    Convergence,
    /// The user's largest step, `time.max_dt`.
    MaxDt,
    /// The time left to the target of `advance`.
    Remaining,
    /// A fixed step asked for by the caller.
    Fixed,
}

impl fmt::Display for TimeStepLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Acoustic => "acoustic CFL (λ·h/(c + v_max))",
            Self::VelocityCfl => "velocity CFL (λ·d/v_max)",
            Self::Viscous => "viscous (0.125·h²/ν)",
            Self::BodyForce => "body-force (0.25·√(h/|a|))",
            Self::Capillary => "capillary (0.25·√(ρ₀h³/(2πσ)))",
            Self::Convergence => {
                "solver convergence (1/16 of the stable step first, ½ the last after max_iterations, \
                 held after a cut step or over half the iterations, else ≤ 1.5×)"
            }
            Self::MaxDt => "time.max_dt",
            Self::Remaining => "remaining time",
            Self::Fixed => "fixed step",
        })
    }
}

/// The largest acoustic CFL factor a state equation may step with. With the default kernel
/// and boundary particles the largest stable λ measured on the resting tank of
/// `study::stability` is 0.82–1.07 over k = 10²–10⁶ m²/s²; λ = 1 gained up to 3 % of MgH/2.
pub const MAX_ACOUSTIC_CFL: f32 = 0.8;

/// The shortest step a solver's own control may ask for, as a share of the stable step: a
/// solve that cannot converge at all (particles on top of each other) must not stall the
/// simulation.
pub(crate) const SHORTEST_CONTROL_SHARE: f32 = 1.0 / 16.0;

/// How time steps are chosen and checked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeStepping {
    /// The CFL factor `λ` of the acoustic limit, in (0, [`MAX_ACOUSTIC_CFL`]], or of the
    /// velocity limit: for DFSPH in (0, 1], for PBF in (0, [`crate::solver::MAX_PBF_CFL`]];
    /// 0.4 by default.
    pub cfl: f32,
    /// The largest step `advance` takes, in seconds.
    pub max_dt: f32,
    /// A fixed step may exceed a limit by at most this factor (≥ 1) before it is refused.
    pub fixed_dt_tolerance: f32,
    /// The shortest step `advance` may take, s: a flow that needs shorter steps (a pressure,
    /// speed or force beyond what the resolution can follow) stops it with an error rather
    /// than let it crawl. 10⁻⁷ s by default.
    pub min_dt: f32,
    /// The most substeps one call of `advance` may take (10⁵ by default), so that every call
    /// returns in bounded time; a longer stretch takes several calls.
    pub max_substeps: u32,
}

impl Default for TimeStepping {
    fn default() -> Self {
        Self {
            cfl: 0.4,
            max_dt: 0.01,
            fixed_dt_tolerance: 2.0,
            min_dt: 1e-7,
            max_substeps: 100_000,
        }
    }
}

impl TimeStepping {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.in_range("time.cfl", self.cfl, 1e-4, crate::solver::MAX_PBF_CFL);
        p.in_range("time.max_dt", self.max_dt, 1e-9, 10.0);
        p.in_range(
            "time.fixed_dt_tolerance",
            self.fixed_dt_tolerance,
            1.0,
            100.0,
        );
        p.in_range("time.min_dt", self.min_dt, 1e-12, self.max_dt.max(1e-12));
        if !(1..=1_000_000_000).contains(&self.max_substeps) {
            p.push(
                "time.max_substeps",
                format!(
                    "must be a whole number from 1 to 10⁹, got {}",
                    self.max_substeps
                ),
            );
        }
    }
}

/// What the limits depend on at one moment of a simulation (SI units).
#[derive(Clone, Copy, Debug)]
pub struct LimitInputs {
    /// Support radius `h`, m.
    pub h: f32,
    /// Particle spacing (diameter) `d`, m.
    pub spacing: f32,
    /// Speed of sound `c`, m/s; `None` for an incompressible solver (velocity CFL instead).
    pub speed_of_sound: Option<f32>,
    /// Largest particle speed, m/s.
    pub max_speed: f32,
    /// Largest particle acceleration, m/s².
    pub max_acceleration: f32,
    /// Kinematic viscosity `ν = μ/ρ₀`, m²/s, when viscosity is on.
    pub kinematic_viscosity: Option<f32>,
    /// `σ/ρ₀` in m³/s², when surface tension is on.
    pub sigma_over_rho: Option<f32>,
}

/// Every physical limit, each with its largest stable step in seconds; a limit that does not
/// apply (no viscosity, no surface tension, no acceleration) is infinite.
pub fn limits(s: &TimeStepping, x: &LimitInputs) -> [(TimeStepLimit, f32); 4] {
    let two_pi = 2.0 * std::f32::consts::PI;
    let viscous = match x.kinematic_viscosity {
        Some(nu) if nu > 0.0 => 0.125 * x.h * x.h / nu,
        _ => f32::INFINITY,
    };
    let body = if x.max_acceleration > 0.0 {
        0.25 * (x.h / x.max_acceleration).sqrt()
    } else {
        f32::INFINITY
    };
    let capillary = match x.sigma_over_rho {
        Some(s) if s > 0.0 => 0.25 * (x.h.powi(3) / (two_pi * s)).sqrt(),
        _ => f32::INFINITY,
    };
    let cfl = match x.speed_of_sound {
        Some(c) => (TimeStepLimit::Acoustic, s.cfl * x.h / (c + x.max_speed)),
        None if x.max_speed > 0.0 => (TimeStepLimit::VelocityCfl, s.cfl * x.spacing / x.max_speed),
        None => (TimeStepLimit::VelocityCfl, f32::INFINITY),
    };
    [
        cfl,
        (TimeStepLimit::Viscous, viscous),
        (TimeStepLimit::BodyForce, body),
        (TimeStepLimit::Capillary, capillary),
    ]
}

/// The smallest of `limits`, with the limit it comes from.
pub fn tightest(limits: &[(TimeStepLimit, f32)]) -> (TimeStepLimit, f32) {
    limits
        .iter()
        .copied()
        .fold((TimeStepLimit::MaxDt, f32::INFINITY), |best, l| {
            if l.1 < best.1 { l } else { best }
        })
}
