//! # sph-render
//!
//! Headless rendering of sphfluid simulations. This crate is a placeholder until the renderer
//! lands: it only names the particle data it will draw.

/// The particle data a frame is drawn from: positions in metres, one per particle.
pub fn particle_count(positions: &[sph_core::Vec3]) -> usize {
    positions.len()
}
