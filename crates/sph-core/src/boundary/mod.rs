//! Boundaries: parry shapes the fluid stays inside of (containers) or outside of (obstacles).

pub(crate) mod akinci2012;
mod collider;
mod glass;
mod model;
mod parting;
mod response;
mod shape;

pub(crate) use akinci2012::{BoundaryParticles, BoundarySamples};
pub use akinci2012::{BoundaryView, SAMPLE_FRACTION, WallSums, sample_surface, wall_offset};
pub use collider::{Collider, Side};
pub use model::BoundaryModel;
pub(crate) use parting::{PARTING, part, part_coincident};
pub(crate) use response::Boundary;
pub use shape::{Shape, glass_mesh};
