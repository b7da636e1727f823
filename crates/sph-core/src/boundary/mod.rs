//! Boundaries: parry shapes the fluid stays inside of (containers) or outside of (obstacles).

mod collider;
mod model;
mod parting;
mod response;
mod samples;
mod shape;

pub use collider::{Collider, Side};
pub use model::BoundaryModel;
pub(crate) use parting::{PARTING, part};
pub(crate) use response::Boundary;
pub(crate) use samples::BoundarySamples;
pub use samples::{SAMPLE_FRACTION, sample_surface, wall_offset};
pub use shape::{Shape, glass_mesh};
