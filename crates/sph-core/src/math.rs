//! The vector and pose types, shared with parry so that no conversion is ever needed.

/// A 3D vector of `f32` (12 bytes, `repr(C)`): an `(N, 3)` float32 array has the same memory.
pub use glam::Vec3;
/// A rigid transform (rotation then translation), as parry uses it.
pub use parry3d::math::Pose;

mod lanes;
pub use lanes::{LANES, Vec3x8};

/// `parry3d::math::Vector` must be the same type as our `Vec3`; this fails to compile otherwise.
const _: fn(parry3d::math::Vector) -> Vec3 = |v| v;

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny reproducible hash, so that a seed gives the
/// same numbers on every platform and library version.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A number in [−1, 1) from the next value of a [`splitmix64`] stream.
pub(crate) fn signed_unit(state: &mut u64) -> f32 {
    (splitmix64(state) >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
}
