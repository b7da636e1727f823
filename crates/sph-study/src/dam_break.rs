//! Martin & Moyce's collapsing column (n² = 2) scored against their measurements.
//!
//! The front is measured robustly: the particles' x are sorted and walked from the back wall,
//! stopping at the first gap wider than two spacings, so that splash thrown ahead of the
//! surge does not count; the front is that last particle plus its radius. The residual height
//! is the same walk up the particles within 1.5 spacings of the back wall. No time shift is
//! applied to the simulation (the gate is removed instantly at t = 0).

use super::reference;
use super::{Measured, Metric, measure};
use sph_core::constants::{GRAVITY as G, MARTIN_MOYCE_WIDTH as A};
use sph_core::{Scene, Simulation, presets};

/// The free-fall speed `√(2gH)` of the column, m/s.
pub(super) const SPEED: f32 = 1.4976;
/// Scored up to this `T = t √(2g/a)`, as the issue asks.
const T_MAX: f64 = 3.0;

/// The column at `resolution` particles across `a`, in a tank `depth · a` deep across the flow
/// or, without one, a slab four spacings deep.
pub(super) fn scene(resolution: u32, depth: Option<f32>) -> Scene {
    let d = A / resolution as f32;
    presets::martin_moyce(d, depth.map_or(4.0 * d, |k| k * A))
}

/// `T = t √(2g/a)` to seconds.
fn seconds(t: f64) -> f64 {
    t / (2.0 * G / A as f64).sqrt()
}

pub(super) fn run(sim: &mut Simulation) -> Measured {
    let fronts = reference::front(T_MAX);
    // τ = T/√2 for n² = 2.
    let heights = reference::height(T_MAX / 2f64.sqrt());
    let mut times: Vec<f64> = fronts
        .iter()
        .map(|r| r.0)
        .chain(heights.iter().map(|r| r.0 * 2f64.sqrt()))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut out = Measured::new();
    let mut samples = Vec::with_capacity(times.len());
    for &t in &times {
        if let Err(e) = sim.advance_to(seconds(t)) {
            out.failure = Some(e.to_string());
            return out;
        }
        samples.push((t, measure::front(sim, A), measure::height(sim, A)));
    }
    let at = |t: f64| samples.iter().find(|s| s.0 == t).copied();
    let front_errors: Vec<f64> = fronts
        .iter()
        .map(|&(t, z)| (at(t).map_or(0.0, |s| s.1) - z) / z)
        .collect();
    out.set(Metric::FrontRms, rms(front_errors.iter().copied()));
    let mean = front_errors.iter().sum::<f64>() / front_errors.len().max(1) as f64;
    out.set(Metric::FrontBias, mean);
    let height_errors = heights
        .iter()
        .map(|&(tau, h)| (at(tau * 2f64.sqrt()).map_or(0.0, |s| s.2) - h) / h);
    out.set(Metric::HeightRms, rms(height_errors));
    let past = samples
        .iter()
        .filter(|s| s.0 > 0.0)
        .map(|&(t, z, _)| z - (1.0 + 2.0 * t))
        .fold(f64::NEG_INFINITY, f64::max);
    out.set(Metric::FrontPastRitter, past);
    out
}

fn rms(errors: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = errors.fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
    (sum / n.max(1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_characteristic_speed_is_the_columns_free_fall() {
        assert!((SPEED - (2.0 * G as f32 * 2.0 * A).sqrt()).abs() < 1e-4);
    }
}
