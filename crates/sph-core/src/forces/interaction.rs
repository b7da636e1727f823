//! The user's interaction field: a point that attracts or repels fluid, as in the paper's demo.

use crate::math::Vec3;
use crate::problems::Problems;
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
    /// A scripted back-and-forth motion of the centre, as a user sweeping the mouse; none
    /// keeps it where it is put.
    #[serde(default)]
    pub sweep: Option<Sweep>,
}

/// The centre moves as `position + amplitude · sin(2π t / period)` at simulated time `t`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Largest displacement from `position`, in metres.
    pub amplitude: Vec3,
    /// Time for one back-and-forth, in seconds.
    pub period: f32,
}

impl Interaction {
    pub(crate) fn validate(&self, field: &str, p: &mut Problems) {
        p.finite_vec(&format!("{field}.position"), self.position);
        p.positive(&format!("{field}.radius"), self.radius);
        p.in_range(&format!("{field}.strength"), self.strength, -1e6, 1e6);
        if let Some(sweep) = &self.sweep {
            p.finite_vec(&format!("{field}.sweep.amplitude"), sweep.amplitude);
            p.positive(&format!("{field}.sweep.period"), sweep.period);
        }
    }

    /// The field as it is at simulated time `time` (s): its centre swept, if it sweeps.
    pub fn at(&self, time: f64) -> Self {
        let Some(sweep) = self.sweep else {
            return *self;
        };
        let phase = (std::f64::consts::TAU * time / f64::from(sweep.period)).sin() as f32;
        Self {
            position: self.position + sweep.amplitude * phase,
            ..*self
        }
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
