//! The user's interaction field: a point that attracts or repels fluid, as in the paper's demo.

use crate::math::Vec3;
use crate::scene::validate::Problems;
use serde::{Deserialize, Serialize};

/// An acceleration field around a movable point, falling linearly from `strength` at the point
/// to zero at `radius`: `a = strength (1 − r/R) (c − x)/r`. Positive strength pulls fluid
/// toward the point, negative pushes it away.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interaction {
    /// Centre of the field in metres.
    pub position: Vec3,
    /// Radius of influence in metres.
    pub radius: f32,
    /// Acceleration at the centre in m/s²; positive attracts, negative repels.
    pub strength: f32,
}

impl Interaction {
    pub(crate) fn validate(&self, field: &str, p: &mut Problems) {
        p.finite_vec(&format!("{field}.position"), self.position);
        p.positive(&format!("{field}.radius"), self.radius);
        p.in_range(&format!("{field}.strength"), self.strength, -1e6, 1e6);
    }

    /// The acceleration (m/s²) this field gives a particle at `x`.
    #[inline]
    pub fn acceleration(&self, x: Vec3) -> Vec3 {
        let to_centre = self.position - x;
        let r = to_centre.length();
        if r >= self.radius || r <= 1e-6 * self.radius {
            return Vec3::ZERO;
        }
        to_centre * (self.strength * (1.0 - r / self.radius) / r)
    }

    /// The largest acceleration it can give, in m/s², for the body-force time-step limit.
    pub fn max_acceleration(&self) -> f32 {
        self.strength.abs()
    }
}
