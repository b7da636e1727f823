//! The vector and pose types, shared with parry so that no conversion is ever needed.

/// A 3D vector of `f32` (12 bytes, `repr(C)`): an `(N, 3)` float32 array has the same memory.
pub use glam::Vec3;
/// A rigid transform (rotation then translation), as parry uses it.
pub use parry3d::math::Pose;

/// `parry3d::math::Vector` must be the same type as our `Vec3`; this fails to compile otherwise.
const _: fn(parry3d::math::Vector) -> Vec3 = |v| v;
