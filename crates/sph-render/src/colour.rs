//! Particle colours: one colour for water, or a value mapped through a perceptual colour map.

use crate::error::{Result, invalid};
use rayon::prelude::*;

/// Perceptually uniform colour maps (matplotlib's, through `colorous`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColourMap {
    /// Dark blue to yellow; the default.
    #[default]
    Viridis,
    /// Black through red to pale yellow.
    Inferno,
    /// Blue to yellow, readable with colour-vision deficiency.
    Cividis,
    /// Google's Turbo rainbow: most contrast, least uniform.
    Turbo,
}

impl ColourMap {
    fn gradient(self) -> colorous::Gradient {
        match self {
            Self::Viridis => colorous::VIRIDIS,
            Self::Inferno => colorous::INFERNO,
            Self::Cividis => colorous::CIVIDIS,
            Self::Turbo => colorous::TURBO,
        }
    }

    /// The colour at `t` in [0, 1] (clamped), as sRGB bytes with opaque alpha.
    pub fn eval(self, t: f32) -> [u8; 4] {
        let c = self
            .gradient()
            .eval_continuous(f64::from(t.clamp(0.0, 1.0)));
        [c.r, c.g, c.b, 255]
    }
}

/// Which values map to the two ends of the colour map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ValueRange {
    /// The caller's fixed range, `lo < hi`: the same value has the same colour in every frame.
    Fixed(f32, f32),
    /// The data's own minimum and maximum in this frame.
    Data,
}

/// How splats are coloured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Colouring<'a> {
    /// Every particle the same sRGB colour.
    Uniform([u8; 3]),
    /// One value per particle (speed, density, pressure, ...) through a colour map; values
    /// outside the range take the end colours, non-finite ones the low end.
    Mapped {
        /// One value per particle.
        values: &'a [f32],
        /// The values at the ends of the map.
        range: ValueRange,
        /// The map.
        map: ColourMap,
    },
}

/// The colour of water in the default look, sRGB.
pub const WATER: [u8; 3] = [40, 110, 200];

/// The colour of spray in the fluid look (sRGB): paler than [`WATER`], as a drop of water
/// looks against the light.
pub const SPRAY: [u8; 3] = [175, 210, 240];

impl Colouring<'_> {
    /// One packed RGBA8 colour per particle (`count` of them).
    pub(crate) fn colours(&self, count: usize) -> Result<Vec<u32>> {
        match *self {
            Self::Uniform([r, g, b]) => Ok(vec![u32::from_le_bytes([r, g, b, 255]); count]),
            Self::Mapped { values, range, map } => {
                if values.len() != count {
                    return Err(invalid(format!(
                        "colouring: {} values for {count} particles; give one per particle",
                        values.len()
                    )));
                }
                let (lo, hi) = resolve(values, range)?;
                let scale = if hi > lo { 1.0 / (hi - lo) } else { 0.0 };
                Ok(values
                    .par_iter()
                    .map(|&v| {
                        let t = if v.is_finite() { (v - lo) * scale } else { 0.0 };
                        u32::from_le_bytes(map.eval(t))
                    })
                    .collect())
            }
        }
    }
}

fn resolve(values: &[f32], range: ValueRange) -> Result<(f32, f32)> {
    match range {
        ValueRange::Fixed(lo, hi) if lo.is_finite() && hi.is_finite() && lo < hi => Ok((lo, hi)),
        ValueRange::Fixed(lo, hi) => Err(invalid(format!(
            "colouring: a fixed range needs finite lo < hi, got {lo} .. {hi}"
        ))),
        ValueRange::Data => {
            let (lo, hi) = values
                .iter()
                .filter(|v| v.is_finite())
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            Ok(if lo <= hi { (lo, hi) } else { (0.0, 1.0) })
        }
    }
}
