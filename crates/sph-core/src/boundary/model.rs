//! How the fluid feels its colliders, chosen per scene.

use serde::{Deserialize, Serialize};

/// The boundary model of a scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryModel {
    /// The paper's response only (Müller et al. 2003, section 4.4): particles that end a step
    /// inside a collider are projected back to its surface. Cheapest; the wall contributes no
    /// density, so fluid next to it is under-dense.
    Collide,
    /// Boundary particles (Akinci et al. 2012) sampled on every collider at the fluid's spacing
    /// add the density and pressure of the missing fluid; the projection stays as the final
    /// guarantee that no particle ends a step inside a wall.
    #[default]
    Particles,
}
