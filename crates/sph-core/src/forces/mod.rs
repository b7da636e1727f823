//! Internal and external forces: the paper's viscosity and surface tension, Monaghan's
//! artificial viscosity, and the user's interaction field; `terms` is how the acceleration
//! pass composes them.

pub(crate) mod artificial_viscosity;
mod interaction;
pub(crate) mod lanes;
pub(crate) mod surface_tension;
pub(crate) mod terms;
mod viscosity;

pub use artificial_viscosity::ArtificialViscosity;
pub(crate) use artificial_viscosity::monaghan_pi;
pub use interaction::{Interaction, Sweep};
pub use surface_tension::{SurfaceTension, SurfaceTensionModel};
pub(crate) use viscosity::Muller2003Viscosity;
pub use viscosity::Viscosity;
