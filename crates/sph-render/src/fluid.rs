//! How particles look when drawn as water: the knobs of screen-space fluid rendering (van der
//! Laan, Green & Sainz 2009; Truong & Yuksel 2018), each with its unit, range and cost.

use crate::error::{Result, invalid};

/// What a fluid frame shows: the water, or one of the buffers it is made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FluidOutput {
    /// Shaded water: refraction, absorption, Fresnel reflection and a highlight.
    #[default]
    Water,
    /// The surface normal in world space, as the colour `n · 0.5 + 0.5` (linear).
    Normals,
    /// The thickness along the view, as linear grey: 1 is 10 cm or more.
    Thickness,
}

/// Splats drawn as water instead of spheres (see [`crate::Frame::fluid`]).
///
/// Each pixel's nearest sphere gives an eye depth, smoothed by a Gaussian whose σ is
/// `filter_radius` particle radii at that depth over the samples within `filter_range` particle
/// radii of the centre's depth (so that a surface in front or behind does not bleed into it),
/// `iterations` times in x and then y; normals come from the smoothed depth. The thickness is
/// every sphere's chord along the view, summed at half resolution and scaled by
/// `thickness_scale`. What lies behind is seen shifted by `refraction` times the thickness along
/// the normal and dimmed by `exp(−absorption · thickness)`. Spray (see `spray_neighbours`) is
/// left out of all that and drawn as droplets, in every output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidLook {
    /// The filter's σ in particle radii, 0 (no smoothing: the spheres' caps show) to 8. The
    /// cost does not grow with it (a wider filter samples sparsely); the default 1.5 flattens
    /// a lattice of touching spheres into a plane (normals within 2–3° of its own, tested).
    pub filter_radius: f32,
    /// Samples farther than this many particle radii in depth from the pixel's are left out
    /// (0.5 to 100): larger blurs across depth jumps, smaller leaves the spheres' bumps. Default
    /// 8: seen obliquely, the gaps between touching spheres reach several radii deeper than
    /// their caps (at 4 a slab seen at 45° kept spots of sphere-cap normals).
    pub filter_range: f32,
    /// Passes of the filter, 0 to 8, each one in x and one in y over the whole image (about a
    /// tenth of a 1080p frame on lavapipe per pass). Default 2.
    pub iterations: u32,
    /// Thickness per metre of summed chords, 0.1 to 10. Spheres of half the spacing fill π/6 of
    /// the space, so the default 6/π ≈ 1.9 makes the thickness the water's depth.
    pub thickness_scale: f32,
    /// Beer–Lambert absorption per metre of water, linear RGB, each 0 to 10⁴. Real water's
    /// (0.45, 0.07, 0.02)/m is invisible at a glass's scale; the default (18, 6, 2.5)/m tints
    /// 5 cm a clear blue-green and a glassful deeper.
    pub absorption: [f32; 3],
    /// How far what lies behind is shifted, per metre of thickness, along the normal's
    /// view-plane part (0 to 10). Default 0.4.
    pub refraction: f32,
    /// Spray: a particle with fewer than this many others within 4 particle radii (two
    /// spacings) is drawn as a droplet, a shaded sphere, rather than smoothed into the surface
    /// (0 to 64; 0 draws none as spray). Default 4: water at rest has about 30 such neighbours
    /// (4π/3 · 2³ spacings³), a flat surface about half as many. Each count stops at this many.
    pub spray_neighbours: u32,
    /// What is drawn: the water or a buffer.
    pub output: FluidOutput,
}

impl Default for FluidLook {
    fn default() -> Self {
        Self {
            filter_radius: 1.5,
            filter_range: 8.0,
            iterations: 2,
            thickness_scale: 6.0 / std::f32::consts::PI,
            absorption: [18.0, 6.0, 2.5],
            refraction: 0.4,
            spray_neighbours: 4,
            output: FluidOutput::Water,
        }
    }
}

impl FluidLook {
    /// Fails, naming the knob, its value and its range, on a value out of range or not finite.
    pub fn validate(&self) -> Result<()> {
        let knobs = [
            (
                "filter_radius",
                self.filter_radius,
                0.0,
                8.0,
                " particle radii",
            ),
            (
                "filter_range",
                self.filter_range,
                0.5,
                100.0,
                " particle radii",
            ),
            ("thickness_scale", self.thickness_scale, 0.1, 10.0, ""),
            ("refraction", self.refraction, 0.0, 10.0, ""),
        ];
        let absorption = ["absorption.r", "absorption.g", "absorption.b"]
            .into_iter()
            .zip(self.absorption)
            .map(|(name, v)| (name, v, 0.0, 1e4, " per metre"));
        for (name, value, low, high, unit) in knobs.into_iter().chain(absorption) {
            if !(low..=high).contains(&value) {
                return Err(invalid(format!(
                    "fluid: {name} must be in {low}..={high}{unit}, got {value}"
                )));
            }
        }
        for (name, value, high) in [
            ("iterations", self.iterations, 8),
            ("spray_neighbours", self.spray_neighbours, 64),
        ] {
            if value > high {
                return Err(invalid(format!(
                    "fluid: {name} must be in 0..={high}, got {value}"
                )));
            }
        }
        Ok(())
    }
}
