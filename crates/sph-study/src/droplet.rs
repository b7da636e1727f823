//! Drops without gravity: the n = 2 oscillation against Rayleigh, and a cube relaxing to a
//! sphere.
//!
//! The oscillating drop starts as a lattice sphere left to settle for one Rayleigh period. Over
//! the second half of that period the pressure of the particles within `R/2` of its centre is
//! averaged over every substep (weighted by its length) and compared with Laplace's `2σ/R`.
//! Its velocities are then
//! replaced by the n = 2 potential flow `v = A(−x, −y, 2z)`, `A = εω_R/2` (a 10 % surface
//! displacement). Its deformation
//! `D = ⟨z² − (x² + y²)/2⟩` about the centre of mass is sampled forty times a period; the
//! frequency is π over the mean interval between its extrema (which a damped oscillation
//! keeps, whatever its decay and offset). Rayleigh's `ω_R² = 8σ/(ρ₀R³)` uses the radius of the simulated volume `N d³`.
//!
//! The cube's cubic deformation is `δ = (3/5 − Q)/(3/5 − Q₀)` with
//! `Q = Σ(x⁴ + y⁴ + z⁴)/Σ r⁴` about the centre: `Q = 3/5` for any shape without a preferred
//! axis of the cube (a sphere), so δ is 1 for the starting cube and 0 once round.

use super::{Measured, Metric, measure};
use sph_core::constants::WATER_SURFACE_TENSION;
use sph_core::forces::{SurfaceTension, Viscosity};
use sph_core::scene::{Block, Fluid};
use sph_core::{Scene, Simulation, Vec3};

/// The drop's radius, m.
const RADIUS: f32 = 0.01;
/// Water's surface tension, N/m.
const SIGMA: f32 = WATER_SURFACE_TENSION;
const RHO0: f32 = 1000.0;
/// The capillary speed `√(2σ/(ρ₀R))`, m/s.
pub(super) const SPEED: f32 = 0.120_664;
/// Müller's threshold on `|∇c|` times the support radius (Kelager's 7.065 at h = 0.0457 m).
pub(super) const THRESHOLD_TIMES_H: f32 = 0.3229;
/// Samples either side an extremum must top: an eighth of a Rayleigh period at 40 a period.
const EXTREMUM_WINDOW: usize = 5;
/// The most the intervals between extrema may vary (their standard deviation over their mean)
/// for the signal to count as an oscillation: a damped sine sampled 40 times a period varies by
/// under 1 %.
const MAX_INTERVAL_SPREAD: f64 = 0.2;
/// The surface displacement of the oscillation over the radius.
const AMPLITUDE: f32 = 0.1;

fn drop_scene(resolution: u32, block: Block) -> Scene {
    let d = RADIUS / resolution as f32;
    Scene {
        fluid: Fluid {
            rest_density: RHO0,
            spacing: Some(d),
            ..Fluid::default()
        },
        viscosity: Some(Viscosity::new(0.005)),
        surface_tension: Some(SurfaceTension::muller2003(
            SIGMA,
            THRESHOLD_TIMES_H / (2.0 * d),
        )),
        gravity: Vec3::ZERO,
        blocks: vec![block],
        ..Scene::default()
    }
}

pub(super) fn sphere(resolution: u32) -> Scene {
    drop_scene(resolution, Block::sphere(Vec3::ZERO, RADIUS))
}

pub(super) fn cube(resolution: u32) -> Scene {
    let half = 0.5 * RADIUS * (4.0 * std::f32::consts::PI / 3.0).cbrt();
    drop_scene(
        resolution,
        Block::cuboid(Vec3::splat(-half), Vec3::splat(half)),
    )
}

/// Rayleigh's n = 2 angular frequency for the simulated drop's volume, rad/s.
fn rayleigh(sim: &Simulation) -> f64 {
    (8.0 * f64::from(SIGMA) / (f64::from(RHO0) * radius(sim).powi(3))).sqrt()
}

/// The radius of the simulated volume `N d³`, m.
fn radius(sim: &Simulation) -> f64 {
    let d = f64::from(sim.resolution().spacing);
    let volume = sim.len() as f64 * d.powi(3);
    (3.0 * volume / (4.0 * std::f64::consts::PI)).cbrt()
}

/// Laplace's pressure jump `2σ/R` for the simulated drop's volume, Pa.
fn laplace(sim: &Simulation) -> f64 {
    2.0 * f64::from(SIGMA) / radius(sim)
}

/// Settles the drop for `period` seconds; returns the time average of the pressure (Pa)
/// within half the radius of its centre over the second half.
fn settle(sim: &mut Simulation, period: f64) -> Result<f64, String> {
    sim.advance(0.5 * period).map_err(|e| e.to_string())?;
    let end = sim.time() + 0.5 * period;
    measure::advance_averaging(sim, end, interior_pressure).map_err(|e| e.to_string())
}

/// The mean pressure of the particles within half the radius of the centre of mass, Pa.
fn interior_pressure(sim: &Simulation) -> f64 {
    let c = centre(sim);
    let reach = 0.5 * radius(sim) as f32;
    let (sum, count) = sim
        .positions()
        .iter()
        .zip(sim.pressures())
        .filter(|(x, _)| x.distance(c) < reach)
        .fold((0.0, 0usize), |(s, n), (_, &p)| (s + f64::from(p), n + 1));
    sum / count.max(1) as f64
}

fn centre(sim: &Simulation) -> Vec3 {
    let sum: Vec3 = sim.positions().iter().copied().sum();
    sum / sim.len().max(1) as f32
}

pub(super) fn oscillate(sim: &mut Simulation) -> Measured {
    let mut out = Measured::new();
    let omega = rayleigh(sim);
    let period = std::f64::consts::TAU / omega;
    // The lattice's corners and steps settle under tension first; the mode then starts from
    // the settled drop, with the settling's jitter replaced by the mode's flow.
    match settle(sim, period) {
        Ok(pressure) => {
            let ratio = pressure / laplace(sim);
            out.set(Metric::LaplacePressure, (ratio - 1.0).abs());
            out.set(Metric::LaplaceRatio, ratio);
        }
        Err(e) => {
            out.failure = Some(e);
            return out;
        }
    }
    let a = 0.5 * AMPLITUDE * omega as f32;
    let c = centre(sim);
    let v: Vec<Vec3> = sim
        .positions()
        .iter()
        .map(|p| {
            let r = *p - c;
            a * Vec3::new(-r.x, -r.y, 2.0 * r.z)
        })
        .collect();
    if let Err(e) = sim.set_velocities(&v) {
        out.failure = Some(e.to_string());
        return out;
    }
    let samples = match sample(sim, 2.5 * period, 100, deformation) {
        Ok(s) => s,
        Err(e) => {
            out.failure = Some(e);
            return out;
        }
    };
    match frequency(&samples, EXTREMUM_WINDOW) {
        Ok(w) => out.set(Metric::Frequency, (w / omega - 1.0).abs()),
        Err(why) => out.failure = Some(why),
    }
    out
}

pub(super) fn relax(sim: &mut Simulation) -> Measured {
    let mut out = Measured::new();
    let period = std::f64::consts::TAU / rayleigh(sim);
    let q0 = cubicity(sim);
    match sample(sim, 2.0 * period, 40, cubicity) {
        Ok(samples) => {
            let last = &samples[samples.len() / 2..];
            let mean = last
                .iter()
                .map(|&(_, q)| ((0.6 - q) / (0.6 - q0)).abs())
                .sum::<f64>()
                / last.len() as f64;
            out.set(Metric::CubeDeformation, mean);
        }
        Err(e) => out.failure = Some(e),
    }
    out
}

/// `count` samples of `measure` at equal intervals up to `duration` seconds.
fn sample(
    sim: &mut Simulation,
    duration: f64,
    count: usize,
    measure: fn(&Simulation) -> f64,
) -> Result<Vec<(f64, f64)>, String> {
    let start = sim.time();
    (1..=count)
        .map(|i| {
            let t = start + duration * i as f64 / count as f64;
            sim.advance_to(t).map_err(|e| e.to_string())?;
            Ok((t, measure(sim)))
        })
        .collect()
}

/// `⟨z² − (x² + y²)/2⟩` about the centre of mass, m².
fn deformation(sim: &Simulation) -> f64 {
    let c = centre(sim);
    let sum: f64 = sim
        .positions()
        .iter()
        .map(|p| {
            let r = (*p - c).as_dvec3();
            r.z * r.z - 0.5 * (r.x * r.x + r.y * r.y)
        })
        .sum();
    sum / sim.len().max(1) as f64
}

/// `Q = Σ(x⁴ + y⁴ + z⁴)/Σ r⁴` about the centre of mass.
fn cubicity(sim: &Simulation) -> f64 {
    let c = centre(sim);
    let (axes, radial) = sim.positions().iter().fold((0.0, 0.0), |(a, r), p| {
        let d = (*p - c).as_dvec3();
        let d2 = d * d;
        (a + (d2 * d2).element_sum(), r + d2.element_sum().powi(2))
    });
    axes / radial.max(f64::MIN_POSITIVE)
}

/// The angular frequency of the signal from the mean interval between its extrema (π for a
/// damped sine, whatever its offset and decay). An extremum is the largest or smallest sample
/// within `window` samples either side, placed between samples by a parabola through its
/// neighbours. A clean oscillation has at least three extrema at even intervals; anything else
/// (noise, a drop flying apart) is an error saying why.
fn frequency(samples: &[(f64, f64)], window: usize) -> Result<f64, String> {
    let extrema: Vec<f64> = (window..samples.len().saturating_sub(window))
        .filter(|&i| {
            let around = &samples[i - window..=i + window];
            let y = samples[i].1;
            around.iter().all(|s| s.1 <= y) || around.iter().all(|s| s.1 >= y)
        })
        .map(|i| {
            let (a, b, c) = (samples[i - 1].1, samples[i].1, samples[i + 1].1);
            let step = samples[i + 1].0 - samples[i].0;
            let curvature = a - 2.0 * b + c;
            let shift = if curvature == 0.0 {
                0.0
            } else {
                0.5 * (a - c) / curvature
            };
            samples[i].0 + shift * step
        })
        .collect();
    if extrema.len() < 3 {
        return Err(format!(
            "no n = 2 oscillation: {} extrema of the deformation in 2.5 Rayleigh periods",
            extrema.len()
        ));
    }
    let intervals: Vec<f64> = extrema.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = intervals.iter().sum::<f64>() / intervals.len() as f64;
    let spread =
        (intervals.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / intervals.len() as f64).sqrt()
            / mean;
    if spread > MAX_INTERVAL_SPREAD {
        return Err(format!(
            "no clean n = 2 oscillation: the intervals between the deformation's extrema vary \
             by {:.0} % (noise, not a mode)",
            100.0 * spread
        ));
    }
    Ok(std::f64::consts::PI / mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_crossings_give_the_frequency_of_a_sine() {
        let w = 7.0;
        let samples: Vec<_> = (0..400)
            .map(|i| {
                let t = i as f64 * 0.005;
                (t, (w * t).sin() * (-0.3 * t).exp() + 0.2)
            })
            .collect();
        let found = frequency(&samples, 5).unwrap();
        assert!((found / w - 1.0).abs() < 1e-3, "{found}");
        assert!(frequency(&samples[..20], 5).is_err());
        let noise: Vec<_> = (0..400)
            .map(|i| (i as f64 * 0.005, ((i * 7919) % 113) as f64))
            .collect();
        assert!(frequency(&noise, 5).is_err(), "{:?}", frequency(&noise, 5));
    }

    /// Regression: the settled drop's pressure was the mean of twenty snapshots, each read
    /// after the substeps that `advance_to` shortens to land on its target, where DFSPH's
    /// pressure swings (at R/d = 10, 0.77 and then 1.08 × Laplace's against 0.96 × on
    /// average), so that it read 2–11 % high and moved with the sampling: here (R/d = 5) 1.21 ×
    /// in one window and 1.06–1.08 × in two to seven. The substeps' time average does not
    /// depend on where the window is cut: 1.08 × in all of them, within 0.4 %.
    #[test]
    fn the_drops_pressure_does_not_depend_on_the_sampling() {
        let average = |cuts: usize| {
            let mut scene = sphere(5);
            scene.pressure = crate::Solver::DfsphTight.pressure(SPEED);
            scene.surface_tension = Some(SurfaceTension::brackbill1992(SIGMA));
            let mut sim = Simulation::new(scene).unwrap();
            let period = std::f64::consts::TAU / rayleigh(&sim);
            sim.advance(0.5 * period).unwrap();
            let start = sim.time();
            let sum: f64 = (1..=cuts)
                .map(|k| {
                    let end = start + 0.5 * period * k as f64 / cuts as f64;
                    measure::advance_averaging(&mut sim, end, interior_pressure).unwrap()
                })
                .sum();
            sum / cuts as f64 / laplace(&sim)
        };
        let one = average(1);
        for cuts in [2, 3, 5, 7] {
            let cut = average(cuts);
            println!("p/(2σ/R): {one:.4} in one window, {cut:.4} in {cuts}");
            assert!(
                (one / cut - 1.0).abs() < 0.02,
                "{one} against {cut} in {cuts}"
            );
        }
    }

    #[test]
    fn the_capillary_speed_matches_its_definition() {
        assert!((SPEED - (2.0 * SIGMA / (RHO0 * RADIUS)).sqrt()).abs() < 1e-5);
    }
}
