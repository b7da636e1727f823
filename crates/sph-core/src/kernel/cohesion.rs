//! The cohesion spline of Akinci, Akinci & Teschner (SIGGRAPH Asia 2013), eq. 2: attractive
//! beyond `h/2`, repulsive below, so that particles cohere at about the lattice spacing.

/// `C(r) = 32/(πh⁹) · {(h−r)³r³ for h/2 < r ≤ h; 2(h−r)³r³ − h⁶/64 for 0 < r ≤ h/2; 0 else}`,
/// in 1/m³.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cohesion {
    h: f32,
    scale: f32,
    /// `∫₀ʰ C(r) r⁴ dr`, m², integrated once here rather than on every step.
    fourth_moment: f64,
}

impl Cohesion {
    /// The spline for support radius `h` (m).
    pub fn new(h: f32) -> Self {
        let mut c = Self {
            h,
            scale: 32.0 / (std::f32::consts::PI * h.powi(9)),
            fourth_moment: 0.0,
        };
        c.fourth_moment = c.integrate_fourth_moment();
        c
    }

    /// `C(r)` for a distance `r` (m).
    #[inline]
    pub fn value(&self, r: f32) -> f32 {
        let h = self.h;
        if r <= 0.0 || r > h {
            return 0.0;
        }
        let cubes = (h - r).powi(3) * r.powi(3);
        let shape = if 2.0 * r > h {
            cubes
        } else {
            2.0 * cubes - h.powi(6) / 64.0
        };
        self.scale * shape
    }

    /// `∫₀ʰ C(r) r⁴ dr` in m².
    pub fn fourth_moment(&self) -> f64 {
        self.fourth_moment
    }

    /// [`Cohesion::fourth_moment`] by Simpson's rule on 2000 intervals (the spline is a
    /// polynomial on each half, so this is exact to rounding up to the kink at h/2).
    fn integrate_fourth_moment(&self) -> f64 {
        let n = 2000;
        let step = f64::from(self.h) / n as f64;
        let f = |i: usize| {
            let r = step * i as f64;
            f64::from(self.value(r as f32)) * r.powi(4)
        };
        let inner: f64 = (1..n)
            .map(|i| if i % 2 == 1 { 4.0 * f(i) } else { 2.0 * f(i) })
            .sum();
        (f(0) + inner + f(n)) * step / 3.0
    }

    /// Akinci's `γ` for a surface tension `σ` (N/m) in fluid of rest density `ρ₀` (kg/m³):
    /// the surface energy per area of a cut through uniform fluid, `(πρ₀²γ/8)∫C r⁴dr`, is σ.
    pub fn gamma(&self, sigma: f32, rho0: f32) -> f32 {
        let rho0 = f64::from(rho0);
        (8.0 * f64::from(sigma) / (std::f64::consts::PI * rho0 * rho0 * self.fourth_moment()))
            as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cohesion_repels_close_and_attracts_far() {
        let c = Cohesion::new(1.0);
        assert!(c.value(0.1) < 0.0);
        assert!(c.value(0.7) > 0.0);
        assert_eq!(c.value(1.0), 0.0);
        assert_eq!(c.value(1.5), 0.0);
        // Continuous at h/2: 2x − h⁶/64 = x where x = (h/2)⁶.
        assert!((c.value(0.5 - 1e-4) - c.value(0.5 + 1e-4)).abs() < 1e-3 * c.value(0.5));
    }

    #[test]
    fn the_fourth_moment_scales_as_h_squared() {
        let (a, b) = (Cohesion::new(0.01), Cohesion::new(0.02));
        assert!((b.fourth_moment() / a.fourth_moment() - 4.0).abs() < 1e-3);
        assert!(a.fourth_moment() > 0.0, "the net cohesion must attract");
    }
}
