//! Water settling in a closed tank, scored against hydrostatics.
//!
//! Over the last `AVERAGED` of `SETTLE` seconds: the pressure of the interior (a support radius
//! from walls and surface) is fitted with a line in height and extrapolated to the floor after
//! every substep, averaged over them weighted by their length, and compared with the weight per
//! area `ρ₀gH`, `H` the height the fluid's mass has at rest density (averaging matters for
//! DFSPH, whose pressure alternates step to step); the density errors and the kinetic energy
//! are sampled twenty times.

use crate::{Measured, Metric, measure};
use sph_core::constants::GRAVITY as G;
use sph_core::pressure::PressureModel;
use sph_core::{Scene, Simulation, presets};

/// Tank width and water height, m.
const SIZE: f32 = 0.1;
/// The free-fall speed `√(2gH)` of the water's height, m/s.
pub(super) const SPEED: f32 = 1.4007;
const SETTLE: f64 = 1.0;
const AVERAGED: f64 = 0.1;
const SAMPLES: usize = 20;

pub(super) fn scene(resolution: u32) -> Scene {
    let d = SIZE / resolution as f32;
    presets::hydrostatic(d, SIZE, SIZE, PressureModel::default(), 0.1)
}

pub(super) fn run(sim: &mut Simulation) -> Measured {
    let mut out = Measured::new();
    if let Err(e) = sim.advance_to(SETTLE - AVERAGED) {
        out.failure = Some(e.to_string());
        return out;
    }
    let r = sim.resolution();
    let mass = f64::from(r.mass) * sim.len() as f64;
    let rho0 = f64::from(r.rest_density);
    let depth = mass / (rho0 * f64::from(SIZE * SIZE));
    let (mut bottom, mut mean, mut max, mut kinetic) = (0.0, 0.0, 0.0f64, 0.0);
    for i in 1..=SAMPLES {
        let t = SETTLE - AVERAGED + AVERAGED * i as f64 / SAMPLES as f64;
        match measure::advance_averaging(sim, t, |s| floor_pressure(s, depth)) {
            Ok(p) => bottom += p / SAMPLES as f64,
            Err(e) => {
                out.failure = Some(e.to_string());
                return out;
            }
        }
        let d = sim.diagnostics();
        mean += f64::from(d.mean_density_error) / SAMPLES as f64;
        max = max.max(f64::from(d.max_density_error));
        kinetic += d.kinetic_energy / SAMPLES as f64;
    }
    out.set(
        Metric::BottomPressure,
        (bottom / (rho0 * G * depth) - 1.0).abs(),
    );
    out.set(Metric::MeanDensity, mean);
    out.set(Metric::MaxDensity, max);
    out.set(Metric::ResidualKinetic, kinetic / (0.5 * mass * G * depth));
    out
}

/// The interior's pressure fitted as `p(y) = p₀ + s y` by least squares, at `y = 0` (Pa): one
/// support radius off the walls, the floor and the surface at `depth` (m).
fn floor_pressure(sim: &Simulation, depth: f64) -> f64 {
    let h = sim.resolution().support_radius;
    let top = depth as f32 - h;
    let inside = |v: f32| v > h && v < SIZE - h;
    measure::pressure_fit(sim, |x| inside(x.x) && inside(x.z) && x.y > h && x.y < top).1
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_characteristic_speed_is_free_fall_from_the_surface() {
        assert!((super::SPEED - (2.0 * super::G as f32 * super::SIZE).sqrt()).abs() < 1e-4);
    }
}
