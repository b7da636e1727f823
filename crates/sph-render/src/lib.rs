//! Headless rendering of sphfluid simulations, after Müller, Charypar & Gross (2003), who show
//! their fluid as particles, as point splats and as a marching-cubes surface.
//!
//! - [`Gpu`] opens the best adapter: a real GPU, else Mesa's software Vulkan (lavapipe) or GL
//!   (llvmpipe); `WGPU_BACKEND` may choose. Without any adapter it fails with an install hint.
//! - [`Renderer`] draws [`Frame`]s to RGBA [`Image`]s: sphere-impostor splats with true depth,
//!   coloured uniformly or through a perceptual [`ColourMap`]; collider meshes (tank, ball, glass);
//!   a reconstructed surface; or the particles as water ([`FluidLook`]: screen-space fluid
//!   rendering with refraction and absorption). Pipelines, targets and buffers are made once and reused.
//! - [`surface::reconstruct`] turns particles into a watertight triangle mesh by marching cubes
//!   over a sparse, rayon-parallel scalar field; [`TriangleMesh`] exports OBJ and PLY.
//! - [`Image::save_png`] and [`GifWriter`] write files.
//!
//! ```no_run
//! use sph_render::{Camera, Colouring, Frame, Gpu, Renderer, Splats, WATER};
//! # fn main() -> sph_render::Result<()> {
//! let positions = vec![glam::Vec3::ZERO, glam::Vec3::X * 0.02];
//! let mut renderer = Renderer::new(&Gpu::new()?, 640, 360)?;
//! let camera = Camera::look_at(glam::Vec3::new(0.0, 0.05, 0.2), glam::Vec3::ZERO);
//! let mut frame = Frame::new(camera);
//! frame.splats = Some(Splats { positions: &positions, radius: 0.01, colouring: Colouring::Uniform(WATER) });
//! renderer.render(&frame)?.save_png("frame.png".as_ref())?;
//! # Ok(())
//! # }
//! ```

pub mod camera;
pub mod colliders;
pub mod colour;
pub mod error;
pub mod fluid;
pub mod gpu;
pub mod image;
mod occlusion;
mod pipelines;
pub mod readback;
pub mod renderer;
mod spray;
pub mod surface;
pub mod trimesh;

pub use camera::Camera;
pub use colliders::{ColliderMeshes, collider_bounds, collider_mesh, fixed_camera, scene_camera};
pub use colour::{ColourMap, Colouring, SPRAY, ValueRange, WATER};
pub use error::{RenderError, Result};
pub use fluid::{FluidLook, FluidOutput};
pub use gpu::Gpu;
pub use image::{GifWriter, Image};
pub use pipelines::mesh::MeshStyle;
pub use readback::Readback;
pub use renderer::{Frame, MeshId, Object, Renderer, Splats};
pub use trimesh::TriangleMesh;
