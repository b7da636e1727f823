//! Emitters: a nozzle that pours fluid in layers, as the paper pours water into a glass.

use crate::math::Vec3;
use crate::problems::{ABSURD, Problems};
use serde::{Deserialize, Serialize};

/// A circular nozzle that pours fluid at `speed` along `direction`: one layer of sites spread
/// over the disc each time the fluid has advanced one spacing. Its particle rate is therefore
/// `speed/d` layers per second times the sites in the disc (about `π r²/d²`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Emitter {
    /// Centre of the nozzle opening, m.
    pub origin: Vec3,
    /// Direction of the jet (any non-zero length).
    pub direction: Vec3,
    /// Radius of the opening, m; at least half a spacing.
    pub radius: f32,
    /// Exit speed, m/s.
    pub speed: f32,
    /// The most particles it emits in all (its budget).
    pub max_particles: usize,
    /// Simulated time at which it opens, s.
    #[serde(default)]
    pub start: f32,
    /// Simulated time at which it closes, s; never if absent.
    #[serde(default)]
    pub stop: Option<f32>,
}

impl Emitter {
    pub(crate) fn validate(&self, field: &str, spacing: Option<f32>, p: &mut Problems) {
        p.finite_vec(&format!("{field}.origin"), self.origin);
        p.finite_vec(&format!("{field}.direction"), self.direction);
        if self.direction.is_finite() && self.direction.length_squared() < 1e-12 {
            p.push(format!("{field}.direction"), "must not be the zero vector");
        }
        p.positive(&format!("{field}.radius"), self.radius);
        if let Some(d) = spacing.filter(|d| self.radius.is_finite() && self.radius < 0.5 * d) {
            p.push(
                format!("{field}.radius"),
                format!(
                    "must be at least half the spacing ({} m), got {}",
                    0.5 * d,
                    self.radius
                ),
            );
        }
        p.in_range(&format!("{field}.speed"), self.speed, 1e-6, 1e4);
        if self.max_particles > super::MAX_COUNT {
            p.push(
                format!("{field}.max_particles"),
                format!(
                    "must be a whole number up to {}, got {}",
                    super::MAX_COUNT,
                    self.max_particles
                ),
            );
        }
        p.in_range(&format!("{field}.start"), self.start, 0.0, ABSURD);
        if let Some(stop) = self.stop {
            p.in_range(&format!("{field}.stop"), stop, self.start.max(0.0), ABSURD);
        }
    }

    /// The sites of layer `k` (counted from 0), as offsets in the nozzle plane (m): about
    /// `π r²/d²` points on Vogel's sunflower spiral (1979), spread evenly over the disc at the
    /// density of a lattice of spacing `d`, each layer turned by the golden angle from the last,
    /// so that the jet is round and no column of particles runs down it.
    pub(crate) fn layer(&self, d: f32, k: u64) -> impl Iterator<Item = Vec3> {
        let (u, v) = self.direction.normalize().any_orthonormal_pair();
        let count = (std::f32::consts::PI * self.radius * self.radius / (d * d))
            .round()
            .max(1.0) as u32;
        let radius = self.radius;
        let turn = golden_turn(k);
        (0..count).map(move |i| {
            let r = if count == 1 {
                0.0
            } else {
                radius * ((i as f32 + 0.5) / count as f32).sqrt()
            };
            let (sin, cos) = (turn + i as f64 * GOLDEN_ANGLE).sin_cos();
            (u * cos as f32 + v * sin as f32) * r
        })
    }
}

/// The golden angle `π(3 − √5)` in radians: successive sunflower points, and layers, turn by it.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// The turn of layer `k` (rad), reduced to one revolution exactly in f64.
fn golden_turn(k: u64) -> f64 {
    ((k % (1 << 40)) as f64 * GOLDEN_ANGLE).rem_euclid(std::f64::consts::TAU)
}
