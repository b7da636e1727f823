//! Measuring a simulation: where the dam break's front and column stand, the hydrostatic
//! pressure fitted over a tank's interior, a quantity's time average, whether the particles
//! stay in a box, and the peak memory of a run. The study's benchmarks and the tests share
//! them.

use peak_alloc::PeakAlloc;
use sph_core::{Simulation, SphError, Vec3};

/// The surge front of a dam break, `z/a`: the farthest particle in x reached from the back
/// wall without a gap of two spacings, plus half a spacing, over the column width `a` (m).
pub fn front(sim: &Simulation, a: f32) -> f64 {
    let d = sim.resolution().spacing;
    let x = sim.positions().iter().map(|p| p.x).collect();
    f64::from(connected_extent(x, 2.0 * d) + 0.5 * d) / f64::from(a)
}

/// The residual height at the back wall of a dam break, `η/(2a)`: the column within 1.5
/// spacings of the wall walked up the same way, over twice the column width `a` (m).
pub fn height(sim: &Simulation, a: f32) -> f64 {
    let d = sim.resolution().spacing;
    let y = sim
        .positions()
        .iter()
        .filter(|p| p.x < 1.5 * d)
        .map(|p| p.y)
        .collect();
    f64::from(connected_extent(y, 2.0 * d) + 0.5 * d) / f64::from(2.0 * a)
}

/// The largest value reached from the smallest without a step wider than `gap`; 0 for none.
pub fn connected_extent(mut values: Vec<f32>, gap: f32) -> f32 {
    values.sort_by(f32::total_cmp);
    let Some((&first, rest)) = values.split_first() else {
        return 0.0;
    };
    let mut last = first;
    for &v in rest {
        if v - last > gap {
            break;
        }
        last = v;
    }
    last
}

/// Whether every particle centre lies in the box `min`–`max` (m) at least `margin` (m) inside
/// each face; a face at infinity (an open top) is never crossed.
pub fn in_box(sim: &Simulation, min: Vec3, max: Vec3, margin: f32) -> bool {
    let (low, high) = (min + Vec3::splat(margin), max - Vec3::splat(margin));
    sim.positions()
        .iter()
        .all(|p| p.cmpge(low).all() && p.cmple(high).all())
}

/// The pressure `p(y) = p₀ + s y` fitted by least squares over the particles `inside` selects
/// (by position), as `(s, p₀)` in Pa/m and Pa; with fewer than two particles or no spread in
/// height, the slope is 0 and `p₀` their mean.
pub fn pressure_fit(sim: &Simulation, inside: impl Fn(Vec3) -> bool) -> (f64, f64) {
    let (mut n, mut sy, mut sp, mut syy, mut syp) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, &p) in sim.positions().iter().zip(sim.pressures()) {
        if inside(*x) {
            let (y, p) = (f64::from(x.y), f64::from(p));
            n += 1.0;
            sy += y;
            sp += p;
            syy += y * y;
            syp += y * p;
        }
    }
    let denominator = n * syy - sy * sy;
    if n < 2.0 || denominator <= 0.0 {
        return (0.0, sp / f64::max(n, 1.0));
    }
    let slope = (n * syp - sy * sp) / denominator;
    (slope, (sp - slope * sy) / n)
}

/// Advances `sim` to `target` (s) in its adaptive substeps and returns the mean of `measure`
/// over the way, each substep's value (read after it) weighted by its length; with no time
/// left, `measure` now. Pressures are what acted over the substep, and DFSPH's swings after
/// every change of step, which the substeps before a target are (they are shortened to land
/// on it): read only at targets, DFSPH's resting drops read 2–11 % above their time average.
/// The target and `time.max_substeps` bind as in [`Simulation::advance_to`], with its errors.
pub fn advance_averaging(
    sim: &mut Simulation,
    target: f64,
    measure: impl Fn(&Simulation) -> f64,
) -> Result<f64, SphError> {
    // Refuses a target advance_to refuses, without taking a substep.
    sim.advance_to_while(target, || false)?;
    let (start, most) = (sim.time(), sim.scene().time.max_substeps);
    let (mut integral, mut substeps) = (0.0, 0u32);
    while sim.time() < target {
        if substeps >= most {
            return Err(SphError::TooManySubsteps {
                substeps,
                time: sim.time(),
                target,
            });
        }
        let before = sim.time();
        let mut first = true;
        sim.advance_to_while(target, || std::mem::replace(&mut first, false))?;
        integral += measure(sim) * (sim.time() - before);
        substeps += 1;
    }
    let span = sim.time() - start;
    Ok(if span > 0.0 {
        integral / span
    } else {
        measure(sim)
    })
}

/// Runs `f` and returns its result with the most heap (bytes) `allocator` held during it above
/// what it held before.
pub fn peak_memory<T>(allocator: &PeakAlloc, f: impl FnOnce() -> T) -> (T, u64) {
    allocator.reset_peak_usage();
    let before = allocator.current_usage();
    let result = f();
    (result, allocator.peak_usage().saturating_sub(before) as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_stops_at_the_first_wide_gap() {
        assert_eq!(connected_extent(vec![0.3, 0.0, 0.1, 0.2, 0.9], 0.15), 0.3);
        assert_eq!(connected_extent(vec![0.5], 0.1), 0.5);
        assert_eq!(connected_extent(Vec::new(), 0.1), 0.0);
    }

    /// A single particle falling at most 1 ms a substep, `time.max_substeps` ten.
    fn falling(max_substeps: u32) -> Simulation {
        let mut scene = sph_core::Scene::default();
        scene.fluid.spacing = Some(0.01);
        scene.blocks = vec![sph_core::scene::Block::cuboid(
            Vec3::ZERO,
            Vec3::splat(0.01),
        )];
        scene.time.max_dt = 1e-3;
        scene.time.max_substeps = max_substeps;
        Simulation::new(scene).unwrap()
    }

    /// Regression (adversarial review of issue 19): the average took one substep per call of
    /// `advance_to_while`, whose count starts again each call, so `time.max_substeps` never
    /// bound it (100 substeps where `advance_to` stopped at 10), and a NaN or past target was
    /// measured instead of refused.
    #[test]
    fn the_average_keeps_advance_to_s_bounds() {
        let expected = falling(10).advance_to(0.1).map(|_| ()).unwrap_err();
        let mut sim = falling(10);
        let got = advance_averaging(&mut sim, 0.1, |s| s.time()).unwrap_err();
        assert_eq!(got.to_string(), expected.to_string());
        assert!(
            matches!(got, SphError::TooManySubsteps { substeps: 10, .. }),
            "{got}"
        );
        for target in [f64::NAN, sim.time() - 1e-3] {
            let before = sim.time();
            assert!(advance_averaging(&mut sim, target, |s| s.time()).is_err());
            assert_eq!(sim.time(), before);
        }
        let mut sim = falling(1000);
        let mean = advance_averaging(&mut sim, 0.1, |s| s.time()).unwrap();
        // Read after each 1 ms substep, the clock's mean lies half a substep past the middle.
        assert!((mean - 0.0505).abs() < 1e-9, "{mean}");
    }
}
