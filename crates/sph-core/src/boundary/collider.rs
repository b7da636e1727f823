//! A collider as a scene describes it: shape, pose, side, surface response and motion.

use super::Shape;
use crate::math::{Pose, Vec3};
use crate::problems::Problems;
use serde::{Deserialize, Serialize};

/// Which side of a collider's surface the fluid belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The fluid stays inside the shape (a tank).
    Container,
    /// The fluid stays outside the shape (a ball, the walls of a glass).
    Obstacle,
}

/// A rigid collider. Kinematic when it has a velocity: the caller may also move it between steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Collider {
    /// Its geometry in its own frame.
    pub shape: Shape,
    /// Position of its frame in metres.
    #[serde(default)]
    pub translation: Vec3,
    /// Orientation of its frame as a rotation vector (axis × angle, radians).
    #[serde(default)]
    pub rotation: Vec3,
    /// Whether the fluid stays inside or outside.
    pub side: Side,
    /// Fraction of the normal approach speed returned on contact, in [0, 1].
    #[serde(default)]
    pub restitution: f32,
    /// Fraction of the tangential speed removed on contact, in [0, 1].
    #[serde(default)]
    pub friction: f32,
    /// Linear velocity of its frame in m/s.
    #[serde(default)]
    pub velocity: Vec3,
    /// Angular velocity about its frame's origin, in rad/s.
    #[serde(default)]
    pub angular_velocity: Vec3,
}

impl Collider {
    /// A collider at rest with no restitution or friction.
    pub fn new(shape: Shape, translation: Vec3, side: Side) -> Self {
        Self {
            shape,
            translation,
            rotation: Vec3::ZERO,
            side,
            restitution: 0.0,
            friction: 0.0,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
        }
    }

    /// An axis-aligned box tank from `min` to `max` (metres).
    pub fn tank(min: Vec3, max: Vec3) -> Self {
        Self::new(
            Shape::Cuboid {
                half_extents: (max - min) * 0.5,
            },
            (min + max) * 0.5,
            Side::Container,
        )
    }

    /// Its pose as parry uses it.
    pub fn pose(&self) -> Pose {
        Pose::new(self.translation, self.rotation)
    }

    pub(crate) fn validate(&self, field: &str, p: &mut Problems) {
        self.shape.validate(&format!("{field}.shape"), p);
        p.finite_vec(&format!("{field}.translation"), self.translation);
        p.finite_vec(&format!("{field}.rotation"), self.rotation);
        p.in_range(&format!("{field}.restitution"), self.restitution, 0.0, 1.0);
        p.in_range(&format!("{field}.friction"), self.friction, 0.0, 1.0);
        p.finite_vec(&format!("{field}.velocity"), self.velocity);
        p.finite_vec(&format!("{field}.angular_velocity"), self.angular_velocity);
    }
}
