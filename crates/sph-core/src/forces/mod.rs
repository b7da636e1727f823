//! Internal and external forces: the paper's pressure, viscosity and surface tension, and the
//! user's interaction field.

mod artificial_viscosity;
mod interaction;
mod pressure;
mod surface_tension;
mod viscosity;

pub use artificial_viscosity::ArtificialViscosity;
pub(crate) use artificial_viscosity::monaghan_pi;
pub use interaction::{Interaction, Sweep};
pub(crate) use pressure::{pressure_acceleration, pressure_force};
pub(crate) use surface_tension::ColourField;
pub use surface_tension::{SurfaceTension, SurfaceTensionModel};
pub use viscosity::Viscosity;
pub(crate) use viscosity::viscosity_force;
