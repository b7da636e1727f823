//! # sph-core
//!
//! The physics of sphfluid: smoothed particle hydrodynamics after Müller, Charypar & Gross,
//! *Particle-Based Fluid Simulation for Interactive Applications* (SCA 2003), on all cores.
//!
//! Describe a [`Scene`], build a [`Simulation`] from it, and [`Simulation::step`] it with a fixed
//! time step or [`Simulation::advance`] it with adaptive substeps:
//!
//! ```
//! use sph_core::{Scene, Simulation};
//! let scene = sph_core::presets::dam_break(2_000);
//! let mut sim = Simulation::new(scene)?;
//! sim.advance(0.01)?;
//! assert!(sim.time() > 0.0099);
//! println!("{:?}", sim.diagnostics());
//! # Ok::<(), sph_core::SphError>(())
//! ```
//!
//! Units are SI throughout: metres, seconds, kilograms, pascals.

pub mod boundary;
pub mod constants;
pub mod error;
mod fluid;
pub mod forces;
pub mod kernel;
pub mod math;
pub mod memory;
pub mod neighbour;
pub mod problems;
pub mod scene;
pub mod simulation;
pub mod solver;
mod state_equation;
pub mod timestep;

/// How pressure is found, as a scene chooses it: the state equations (`state_equation/`), the
/// pressure force's discretisation and the solvers (`solver/`), gathered under one name. Nothing
/// inside the crate imports this module, so it adds no edge between the layers.
pub mod pressure {
    pub use crate::solver::PressureModel;
    pub use crate::solver::dfsph::Dfsph;
    pub use crate::solver::{MAX_PBF_CFL, Pbf};
    pub use crate::state_equation::{Muller2003, PressureForce, Tait};
}

pub use error::{FieldError, Result, SphError};
pub use fluid::Resolution;
pub use math::{Pose, Vec3};
pub use scene::{Scene, presets};
pub use simulation::{Diagnostics, Simulation};
