//! Eight 3-vectors at once on `wide::f32x8` lanes, for the pair passes that take eight
//! neighbours at a time.

use super::Vec3;
use std::ops::{Add, AddAssign, Mul, Sub};
use wide::f32x8;

/// Lanes of a block: the neighbour search tests eight candidates at a time, and the pair
/// passes take eight neighbours at a time.
pub const LANES: usize = 8;

/// Eight 3-vectors, one per lane, as three lanes of coordinates.
#[derive(Clone, Copy, Debug, Default)]
pub struct Vec3x8 {
    /// The x coordinates, one per lane.
    pub x: f32x8,
    /// The y coordinates.
    pub y: f32x8,
    /// The z coordinates.
    pub z: f32x8,
}

impl Vec3x8 {
    /// The vector `v` in every lane.
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        Self {
            x: f32x8::splat(v.x),
            y: f32x8::splat(v.y),
            z: f32x8::splat(v.z),
        }
    }

    /// `values[indices[k]]` in lane `k`.
    ///
    /// # Panics
    /// If an index is out of bounds.
    #[inline(always)]
    pub fn gather(values: &[Vec3], indices: [u32; LANES]) -> Self {
        let (mut x, mut y, mut z) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for k in 0..LANES {
            let v = values[indices[k] as usize];
            (x[k], y[k], z[k]) = (v.x, v.y, v.z);
        }
        Self {
            x: f32x8::from_array(x),
            y: f32x8::from_array(y),
            z: f32x8::from_array(z),
        }
    }

    /// Squared lengths, summed x, y, z in turn as `Vec3::length_squared` sums them.
    #[inline(always)]
    pub fn length_squared(self) -> f32x8 {
        self.x * self.x + self.y * self.y + self.z * self.z
    }

    /// The sum over the lanes, in a fixed order.
    #[inline(always)]
    pub fn reduce_add(self) -> Vec3 {
        Vec3::new(
            self.x.reduce_add(),
            self.y.reduce_add(),
            self.z.reduce_add(),
        )
    }
}

impl Add for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl AddAssign for Vec3x8 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl Sub for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Mul<f32x8> for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f32x8) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}
