//! Boundaries: parry shapes the fluid stays inside of (containers) or outside of (obstacles).

mod collider;
mod response;
mod shape;

pub use collider::{Collider, Side};
pub(crate) use response::Boundary;
pub use shape::{Shape, glass_mesh};
