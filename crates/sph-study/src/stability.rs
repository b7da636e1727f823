//! Stability at the extremes: a small tank of water at rest run with every knob over decades.
//!
//! A trial passes when the run stays finite, every particle stays inside the tank and the
//! fluid gains no energy: kinetic plus gravitational energy plus the internal energy its
//! compression stores, plus with Akinci's model the cohesion's pair potential, never exceeds
//! the start's plus the surface energy `σA` the starting block could release (Müller's colour
//! field and Brackbill's continuum force have no potential to count it by). With a fixed step a
//! trial may instead be refused, naming the limit.

use super::droplet::THRESHOLD_TIMES_H;
use crate::measure;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::boundary::Collider;
use sph_core::constants::{GRAVITY as G, WATER_SURFACE_TENSION as WATER_TENSION, WATER_VISCOSITY};
use sph_core::error::SphError;
use sph_core::forces::{SurfaceTension, SurfaceTensionModel, Viscosity};
use sph_core::kernel::Cohesion;
use sph_core::pressure::{MAX_PBF_CFL, Muller2003, Pbf, PressureModel};
use sph_core::scene::{Block, Fluid};
use sph_core::timestep::MAX_ACOUSTIC_CFL;
use sph_core::timestep::{TimeStepLimit, tightest};
use sph_core::{Scene, Simulation, Vec3};

const SPACING: f32 = 0.02;
/// The water block's side, m; the tank is as wide and twice as high.
const SIDE: f32 = 0.12;
/// Energy above the bound, over `MgH/2`, that still counts as none. Symplectic Euler keeps a
/// nearby "shadow" energy, not `KE + PE` itself, so at `λ = 1` without viscosity the measured
/// energy wobbles up to 0.3 % above the start and back; a real instability grows past any
/// bound within a few steps (the critical-CFL bisection sees gains of orders of magnitude).
const ENERGY_SLACK: f64 = 1e-2;
/// The wobble also scales with the energy in motion: with Akinci's cohesion at 100 × water the
/// block's collapse puts half of `MgH/2` into motion, and at `λ = 1` the measured energy rose
/// 2.1 % of `MgH/2` above the bound at 0.06 s before falling 17 % below it by 0.1 s. So the
/// slack adds this share of the largest kinetic energy seen.
const KINETIC_SLACK: f64 = 0.1;
const CHECKS: usize = 10;

/// One setting of the swept knobs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Knobs {
    /// Müller's gas stiffness `k`, m²/s² (the speed of sound is `√k`).
    pub stiffness: f32,
    /// Viscosity as a multiple of water's 1 mPa·s (0: none).
    pub viscosity: f32,
    /// The CFL factor `λ`.
    pub cfl: f32,
    /// Surface tension as a multiple of water's 0.0728 N/m (0: none).
    pub tension: f32,
    /// The surface tension model.
    pub tension_model: SurfaceTensionModel,
    /// Position Based Fluids with this many iterations instead of Müller's gas (whose
    /// `stiffness` it then ignores); none: the gas.
    #[serde(default)]
    pub pbf_iterations: Option<u32>,
}

/// How a trial is stepped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stepping {
    /// `advance` with adaptive substeps, for `duration` seconds.
    Adaptive {
        /// Simulated seconds.
        duration: f64,
    },
    /// `step(dt)` until `duration` seconds or `max_steps` steps, whichever comes first.
    Fixed {
        /// The step, s.
        dt: f32,
        /// Simulated seconds.
        duration: f64,
        /// The most steps.
        max_steps: u32,
    },
}

/// How a trial ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "verdict")]
pub enum Verdict {
    /// It ran to the end, finite, inside, without gaining energy.
    Stable {
        /// The largest energy above the start's seen, over `MgH/2` (negative: it lost energy).
        energy_gain: f64,
        /// The largest particle speed seen, m/s.
        max_speed: f32,
    },
    /// A fixed step was refused before it ran.
    Refused {
        /// The limit it broke.
        limit: TimeStepLimit,
        /// That limit's largest stable step, s.
        stable_dt: f32,
        /// Steps that ran before the refusal.
        after_steps: u64,
    },
    /// The scene was refused before it ran, with this error (PBF takes neither viscosity nor
    /// surface tension).
    Invalid {
        /// The error.
        reason: String,
    },
    /// It went non-finite, lost a particle or gained energy: what must never happen.
    Failed {
        /// What went wrong.
        reason: String,
    },
}

/// One trial and its verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// The knobs.
    pub knobs: Knobs,
    /// How it was stepped.
    pub stepping: Stepping,
    /// How it ended.
    pub verdict: Verdict,
}

/// The tank: a 6³ block of water at rest in a tank as wide and twice as high, with Müller's gas
/// (or PBF) and the knobs' viscosity, CFL and surface tension.
pub fn tank(knobs: &Knobs) -> Scene {
    let mut scene = Scene {
        fluid: Fluid {
            spacing: Some(SPACING),
            ..Fluid::default()
        },
        pressure: match knobs.pbf_iterations {
            Some(iterations) => PressureModel::Pbf(Pbf {
                iterations,
                ..Pbf::default()
            }),
            None => PressureModel::Muller2003(Muller2003 {
                stiffness: knobs.stiffness,
                allow_negative: false,
            }),
        },
        viscosity: (knobs.viscosity > 0.0)
            .then_some(Viscosity::new(knobs.viscosity * WATER_VISCOSITY)),
        surface_tension: (knobs.tension > 0.0).then_some(SurfaceTension {
            sigma: knobs.tension * WATER_TENSION,
            threshold: THRESHOLD_TIMES_H / (2.0 * SPACING),
            model: knobs.tension_model,
        }),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(SIDE))],
        colliders: vec![Collider::tank(Vec3::ZERO, tank_max())],
        ..Scene::default()
    };
    scene.time.cfl = knobs.cfl;
    scene
}

fn tank_max() -> Vec3 {
    Vec3::new(SIDE, 2.0 * SIDE, SIDE)
}

/// Whether every particle is inside the tank.
fn in_tank(sim: &Simulation) -> bool {
    measure::in_box(sim, Vec3::ZERO, tank_max(), 0.0)
}

/// Total kinetic plus gravitational energy above the floor, plus the energy compression stores
/// at the current positions (boundary particles leave the first layer a few tenths of a percent
/// off rest density, and at `k = 10⁶` that stores as much as the block's fall could release),
/// plus the cohesion's pair potential with Akinci's surface tension, J.
fn energy(sim: &mut Simulation) -> f64 {
    sim.refresh_densities();
    let r = sim.resolution();
    let m = f64::from(r.mass);
    let potential: f64 = sim.positions().iter().map(|p| m * G * f64::from(p.y)).sum();
    let pressure = &sim.scene().pressure;
    let internal: f64 = sim
        .densities()
        .iter()
        .map(|&rho| m * pressure.internal_energy(rho, r.rest_density).unwrap_or(0.0))
        .sum();
    potential + internal + sim.diagnostics().kinetic_energy + cohesion_energy(sim)
}

/// `Σ_pairs φ(r)` with `φ(r) = −γ m² ∫_r^h C(s) ds`, the potential of Akinci's cohesion force,
/// by direct summation (the tank is small), J; 0 without that model.
fn cohesion_energy(sim: &Simulation) -> f64 {
    let Some(tension) = sim.scene().surface_tension else {
        return 0.0;
    };
    if tension.model != SurfaceTensionModel::Akinci2013 {
        return 0.0;
    }
    let r = sim.resolution();
    let kernel = Cohesion::new(r.support_radius);
    let gamma = f64::from(kernel.gamma(tension.sigma, r.rest_density));
    let table = CohesionTable::new(&kernel, r.support_radius);
    let x = sim.positions();
    let pairs: f64 = (0..x.len())
        .map(|i| {
            x[i + 1..]
                .iter()
                .map(|xj| table.integral_from(x[i].distance(*xj)))
                .sum::<f64>()
        })
        .sum();
    -gamma * f64::from(r.mass).powi(2) * pairs
}

/// `∫_r^h C(s) ds` tabulated on a fine grid and interpolated.
struct CohesionTable {
    h: f32,
    values: Vec<f64>,
}

impl CohesionTable {
    const STEPS: usize = 2000;

    fn new(kernel: &Cohesion, h: f32) -> Self {
        let ds = f64::from(h) / Self::STEPS as f64;
        let mut values = vec![0.0; Self::STEPS + 1];
        for k in (0..Self::STEPS).rev() {
            let mid = ((k as f64 + 0.5) * ds) as f32;
            values[k] = values[k + 1] + f64::from(kernel.value(mid)) * ds;
        }
        Self { h, values }
    }

    fn integral_from(&self, r: f32) -> f64 {
        if r >= self.h {
            return 0.0;
        }
        let at = f64::from(r / self.h) * Self::STEPS as f64;
        let k = (at as usize).min(Self::STEPS - 1);
        let t = at - k as f64;
        self.values[k] * (1.0 - t) + self.values[k + 1] * t
    }
}

/// Runs one trial.
pub fn run_trial(knobs: Knobs, stepping: Stepping) -> Result<Trial, SphError> {
    let scene = tank(&knobs);
    // Müller's force has no potential, nor has Akinci's curvature term (only the cohesion
    // has): bound by the surface energy the block could release. Against boundary particles
    // the curvature term of 100 × water's tension turned 2 % of MgH/2 of it into motion in the
    // first 0.02 s.
    let sigma = scene.surface_tension.map_or(0.0, |s| f64::from(s.sigma));
    let mut sim = match Simulation::new(scene) {
        Ok(sim) => sim,
        Err(e @ SphError::InvalidScene(_)) => {
            let reason = e.to_string();
            return Ok(Trial {
                knobs,
                stepping,
                verdict: Verdict::Invalid { reason },
            });
        }
        Err(e) => return Err(e),
    };
    let count = sim.len();
    let m = f64::from(sim.resolution().mass) * count as f64;
    let scale = 0.5 * m * G * f64::from(SIDE);
    let bound = energy(&mut sim) + sigma * 6.0 * f64::from(SIDE * SIDE);
    let (mut gain, mut max_speed, mut max_kinetic) = (f64::NEG_INFINITY, 0.0f32, 0.0f64);
    let verdict = 'run: {
        for check in 1..=CHECKS {
            let ran = match stepping {
                Stepping::Adaptive { duration } => sim
                    .advance_to(duration * check as f64 / CHECKS as f64)
                    .map(|_| ()),
                Stepping::Fixed {
                    dt,
                    duration,
                    max_steps,
                } => fixed_steps(&mut sim, dt, duration, max_steps, check),
            };
            match ran {
                Ok(()) => {}
                Err(SphError::UnstableTimeStep {
                    limit, stable_dt, ..
                }) => {
                    break 'run Verdict::Refused {
                        limit,
                        stable_dt,
                        after_steps: sim.diagnostics().steps,
                    };
                }
                Err(e) => {
                    break 'run Verdict::Failed {
                        reason: e.to_string(),
                    };
                }
            }
            if !in_tank(&sim) || sim.len() != count {
                break 'run Verdict::Failed {
                    reason: format!("a particle left the tank by t = {} s", sim.time()),
                };
            }
            gain = gain.max((energy(&mut sim) - bound) / scale);
            max_speed = max_speed.max(sim.diagnostics().max_speed);
            max_kinetic = max_kinetic.max(sim.diagnostics().kinetic_energy);
            if gain > ENERGY_SLACK + KINETIC_SLACK * max_kinetic / scale {
                break 'run Verdict::Failed {
                    reason: format!("gained {gain:.3e} MgH/2 of energy by t = {} s", sim.time()),
                };
            }
        }
        Verdict::Stable {
            energy_gain: gain,
            max_speed,
        }
    };
    Ok(Trial {
        knobs,
        stepping,
        verdict,
    })
}

/// Runs many trials at once, each on one thread (a 216-particle tank is too small to share):
/// the verdicts are the same as one by one.
pub fn run_trials(plan: &[(Knobs, Stepping)]) -> Result<Vec<Trial>, SphError> {
    plan.par_iter()
        .map(|&(knobs, stepping)| single_threaded(|| run_trial(knobs, stepping)))
        .collect()
}

/// The stiffnesses (m²/s²) the study and the tests measure the critical CFL at.
pub const CRITICAL_STIFFNESSES: [f32; 3] = [1e2, 1e4, 1e6];

/// [`critical_cfl`] for several stiffnesses at once, each on one thread.
pub fn critical_cfls(stiffnesses: &[f32]) -> Result<Vec<CriticalCfl>, SphError> {
    stiffnesses
        .par_iter()
        .map(|&k| single_threaded(|| critical_cfl(k)))
        .collect()
}

fn single_threaded<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// The `check`-th tenth of a fixed-step run.
fn fixed_steps(
    sim: &mut Simulation,
    dt: f32,
    duration: f64,
    max_steps: u32,
    check: usize,
) -> Result<(), SphError> {
    let total = ((duration / f64::from(dt)).ceil() as u64).min(u64::from(max_steps));
    let until = total * check as u64 / CHECKS as u64;
    while sim.diagnostics().steps < until {
        sim.step(dt)?;
    }
    Ok(())
}

/// The decades swept with adaptive steps for 0.2 s, every combination: stiffness 1 to 10⁶
/// m²/s², viscosity 0 to 10³ × water, CFL 0.1 to 1 and surface tension 0 to 100 × water with
/// each model.
pub fn adaptive_grid() -> Vec<(Knobs, Stepping)> {
    let tensions = [
        (0.0, SurfaceTensionModel::Muller2003),
        (1.0, SurfaceTensionModel::Muller2003),
        (100.0, SurfaceTensionModel::Muller2003),
        (1.0, SurfaceTensionModel::Akinci2013),
        (100.0, SurfaceTensionModel::Akinci2013),
        (1.0, SurfaceTensionModel::Brackbill1992),
        (100.0, SurfaceTensionModel::Brackbill1992),
    ];
    let mut grid = Vec::new();
    for stiffness in [1.0, 1e2, 1e4, 1e6] {
        for viscosity in [0.0, 1.0, 1e3] {
            for cfl in [0.1, 0.4, MAX_ACOUSTIC_CFL] {
                for (tension, tension_model) in tensions {
                    let knobs = Knobs {
                        stiffness,
                        viscosity,
                        cfl,
                        tension,
                        tension_model,
                        pbf_iterations: None,
                    };
                    grid.push((knobs, Stepping::Adaptive { duration: 0.2 }));
                }
            }
        }
    }
    grid
}

/// PBF at the extremes, every combination: 2, 4 and 20 iterations, viscosity 0 to 10³ × water,
/// CFL 0.1 to [`MAX_PBF_CFL`] and surface tension 0 to 100 × water, with adaptive steps for 0.2 s;
/// then fixed steps of 10⁻⁶ to 10⁻¹ s at the default 4 iterations. Viscosity and surface
/// tension are refused before the run: PBF's XSPH and tensile correction stand in for them.
pub fn pbf_grid() -> Vec<(Knobs, Stepping)> {
    let mut grid = Vec::new();
    let knobs = |pbf_iterations, viscosity, cfl, tension| Knobs {
        stiffness: 0.0,
        viscosity,
        cfl,
        tension,
        tension_model: SurfaceTensionModel::Muller2003,
        pbf_iterations: Some(pbf_iterations),
    };
    for iterations in [2, 4, 20] {
        for viscosity in [0.0, 1.0, 1e3] {
            for cfl in [0.1, 0.4, 1.0, MAX_PBF_CFL] {
                for tension in [0.0, 1.0, 100.0] {
                    let k = knobs(iterations, viscosity, cfl, tension);
                    grid.push((k, Stepping::Adaptive { duration: 0.2 }));
                }
            }
        }
    }
    for dt in [1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1] {
        let stepping = Stepping::Fixed {
            dt,
            duration: 0.05,
            max_steps: 200,
        };
        grid.push((knobs(4, 0.0, 0.4, 0.0), stepping));
    }
    grid
}

/// Fixed steps of 10⁻⁶ to 10⁻¹ s for each stiffness decade (water's viscosity, no tension),
/// each run for 0.05 s or 200 steps, whichever comes first.
pub fn fixed_grid() -> Vec<(Knobs, Stepping)> {
    let mut grid = Vec::new();
    for stiffness in [1.0, 1e2, 1e4, 1e6] {
        for dt in [1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1] {
            let knobs = Knobs {
                stiffness,
                viscosity: 1.0,
                cfl: 0.4,
                tension: 0.0,
                tension_model: SurfaceTensionModel::Muller2003,
                pbf_iterations: None,
            };
            let stepping = Stepping::Fixed {
                dt,
                duration: 0.05,
                max_steps: 200,
            };
            grid.push((knobs, stepping));
        }
    }
    grid
}

/// The largest stable fixed step against the acoustic prediction, at one stiffness.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriticalCfl {
    /// Müller's stiffness, m²/s².
    pub stiffness: f32,
    /// The largest `λ = dt·c/h` found stable (bisection to 2 %), `c = √k` the speed of sound.
    pub measured: f32,
    /// The CFL condition's `λ = 1`.
    pub predicted: f32,
    /// The largest `λ` a fixed step is accepted at by default: `cfl × fixed_dt_tolerance`.
    pub accepted: f32,
}

/// Bisects the fixed step `dt = λ h/c` between stable and unstable over 0.1 s of the tank with
/// water's viscosity, refusals switched off as far as they go (tolerance 100).
pub fn critical_cfl(stiffness: f32) -> Result<CriticalCfl, SphError> {
    let knobs = Knobs {
        stiffness,
        viscosity: 1.0,
        cfl: MAX_ACOUSTIC_CFL,
        tension: 0.0,
        tension_model: SurfaceTensionModel::Muller2003,
        pbf_iterations: None,
    };
    let probe = Simulation::new(tank(&knobs))?;
    let h = probe.resolution().support_radius;
    let c = stiffness.sqrt();
    let defaults = sph_core::timestep::TimeStepping::default();
    let stable = |lambda: f32| -> Result<bool, SphError> {
        let mut scene = tank(&knobs);
        scene.time.fixed_dt_tolerance = 100.0;
        let mut sim = Simulation::new(scene)?;
        let dt = lambda * h / c;
        let limit = tightest(&sim.time_step_limits()).1;
        if dt > 100.0 * limit {
            return Ok(false);
        }
        let steps = (0.1 / f64::from(dt)).ceil() as u64;
        let m = f64::from(sim.resolution().mass) * sim.len() as f64;
        let bound = energy(&mut sim) + ENERGY_SLACK * 0.5 * m * G * f64::from(SIDE);
        for _ in 0..steps {
            match sim.step(dt) {
                Ok(_) => {}
                Err(SphError::NonFinite { .. } | SphError::UnstableTimeStep { .. }) => {
                    return Ok(false);
                }
                Err(e) => return Err(e),
            }
            if !in_tank(&sim) || energy(&mut sim) > bound {
                return Ok(false);
            }
        }
        Ok(true)
    };
    let (mut lo, mut hi) = (0.05f32, 20.0f32);
    if !stable(lo)? {
        hi = lo;
    }
    while hi / lo > 1.02 {
        let mid = (lo * hi).sqrt();
        if stable(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(CriticalCfl {
        stiffness,
        measured: lo,
        predicted: 1.0,
        accepted: defaults.cfl * defaults.fixed_dt_tolerance,
    })
}
