//! Emitters: a nozzle that pours fluid in layers, as the paper pours water into a glass.

use super::validate::{ABSURD, Problems};
use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// A circular nozzle that pours fluid at `speed` along `direction`: one layer of the disc's
/// lattice sites each time the fluid has advanced one spacing. Its particle rate is therefore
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
        p.in_range(&format!("{field}.start"), self.start, 0.0, ABSURD);
        if let Some(stop) = self.stop {
            p.in_range(&format!("{field}.stop"), stop, self.start.max(0.0), ABSURD);
        }
    }

    /// The lattice sites of one layer, as offsets in the nozzle plane (m).
    pub(crate) fn layer(&self, d: f32) -> Vec<Vec3> {
        let axis = self.direction.normalize();
        let (u, v) = axis.any_orthonormal_pair();
        let n = (self.radius / d).floor() as i32;
        let mut sites = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let offset = (u * i as f32 + v * j as f32) * d;
                if offset.length() <= self.radius {
                    sites.push(offset);
                }
            }
        }
        sites
    }
}
