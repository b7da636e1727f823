//! Fluid blocks: a box or a sphere filled with particles on a cubic lattice.

use crate::math::Vec3;
use crate::problems::{Problems, show_vec};
use serde::{Deserialize, Serialize};

/// The region a block fills.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    /// An axis-aligned box from `min` to `max` (metres).
    Box {
        /// The lower corner.
        min: Vec3,
        /// The upper corner.
        max: Vec3,
    },
    /// A ball (metres).
    Sphere {
        /// Its centre.
        center: Vec3,
        /// Its radius.
        radius: f32,
    },
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Box { min, max } => {
                write!(
                    f,
                    "the box from min {} to max {}",
                    show_vec(*min),
                    show_vec(*max)
                )
            }
            Self::Sphere { center, radius } => write!(
                f,
                "the sphere of center {} and radius {} m",
                show_vec(*center),
                crate::problems::show(*radius)
            ),
        }
    }
}

/// A region filled with fluid at rest density on a cubic lattice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// The region filled.
    pub region: Region,
    /// Initial velocity in m/s.
    #[serde(default)]
    pub velocity: Vec3,
    /// Random offset of each particle, as a fraction of the spacing in [0, 0.5].
    #[serde(default)]
    pub jitter: f32,
    /// Seed of the jitter: the same seed gives the same particles.
    #[serde(default)]
    pub seed: u64,
}

impl Block {
    /// A box block at rest.
    pub fn cuboid(min: Vec3, max: Vec3) -> Self {
        Self {
            region: Region::Box { min, max },
            velocity: Vec3::ZERO,
            jitter: 0.0,
            seed: 0,
        }
    }

    /// A ball block at rest.
    pub fn sphere(center: Vec3, radius: f32) -> Self {
        Self {
            region: Region::Sphere { center, radius },
            velocity: Vec3::ZERO,
            jitter: 0.0,
            seed: 0,
        }
    }

    pub(crate) fn validate(&self, field: &str, p: &mut Problems) {
        match self.region {
            Region::Box { min, max } => {
                p.finite_vec(&format!("{field}.min"), min);
                p.finite_vec(&format!("{field}.max"), max);
                if min.is_finite() && max.is_finite() && !min.cmplt(max).all() {
                    p.push(
                        format!("{field}.max"),
                        format!(
                            "must exceed min {} in every component, got {}",
                            show_vec(min),
                            show_vec(max)
                        ),
                    );
                }
            }
            Region::Sphere { center, radius } => {
                p.finite_vec(&format!("{field}.center"), center);
                p.positive(&format!("{field}.radius"), radius);
            }
        }
        p.finite_vec(&format!("{field}.velocity"), self.velocity);
        p.in_range(&format!("{field}.jitter"), self.jitter, 0.0, 0.5);
    }

    /// The region's volume in m³.
    pub fn volume(&self) -> f32 {
        match self.region {
            Region::Box { min, max } => (max - min).max(Vec3::ZERO).element_product(),
            Region::Sphere { radius, .. } => 4.0 / 3.0 * std::f32::consts::PI * radius.powi(3),
        }
    }

    /// About how many particles it holds at spacing `d` (an upper bound, for validation).
    pub fn estimated_particles(&self, d: f32) -> f64 {
        let (lo, hi) = self.bounds();
        ((hi - lo) / d + Vec3::ONE)
            .to_array()
            .iter()
            .map(|&n| n.max(1.0) as f64)
            .product()
    }

    /// The corners of the region's bounding box, m.
    pub(crate) fn bounds(&self) -> (Vec3, Vec3) {
        match self.region {
            Region::Box { min, max } => (min, max),
            Region::Sphere { center, radius } => (center - radius, center + radius),
        }
    }

    /// Appends the block's particle positions at spacing `d` to `out`: lattice sites at the
    /// centres of the cubes of side `d` that fit in the region's box from its lower corner (a box
    /// region), or centred on it and kept inside the ball (a sphere), each jittered if asked.
    /// No site lies closer than `d/2` to a box region's faces, so a block that fills a tank
    /// touches its walls without overlapping them.
    pub fn fill(&self, d: f32, out: &mut Vec<Vec3>) {
        let (lo, hi) = self.bounds();
        let (origin, counts) = match self.region {
            Region::Box { .. } => (lo, ((hi - lo) / d + 1e-3).floor().max(Vec3::ONE)),
            Region::Sphere { center, .. } => {
                let counts = ((hi - lo) / d).ceil();
                (center - counts * d * 0.5, counts)
            }
        };
        let [nx, ny, nz] = counts.to_array().map(|c| c as u32);
        let mut index = 0u64;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let site = origin + (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * d;
                    index += 1;
                    if self.contains(site) {
                        out.push(site + self.jitter_at(index) * d);
                    }
                }
            }
        }
    }

    fn contains(&self, x: Vec3) -> bool {
        match self.region {
            Region::Box { .. } => true,
            Region::Sphere { center, radius } => x.distance_squared(center) <= radius * radius,
        }
    }

    fn jitter_at(&self, index: u64) -> Vec3 {
        if self.jitter == 0.0 {
            return Vec3::ZERO;
        }
        let mut state = self.seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut unit = || crate::math::signed_unit(&mut state);
        Vec3::new(unit(), unit(), unit()) * self.jitter
    }
}
