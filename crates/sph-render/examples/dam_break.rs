//! Simulates the dam break for one second and writes `dam_break.gif` (splats coloured by
//! speed), `dam_break.png` (the last frame as a surface) and `dam_break.obj` into the current
//! directory. Run with `cargo run --release -p sph-render --example dam_break`.

use sph_core::{Simulation, Vec3, presets};
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, ColourMap, Colouring, Frame, GifWriter, Gpu, Renderer, Splats,
    ValueRange,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut sim = Simulation::new(presets::dam_break(8000))?;
    let gpu = Gpu::new()?;
    println!("drawing on {}", gpu.describe());
    let (width, height) = (480, 270);
    let mut renderer = Renderer::new(&gpu, width, height)?;
    let meshes = ColliderMeshes::new(&mut renderer, &sim.scene().colliders)?;
    let camera = Camera::frame_bounds(
        Vec3::ZERO,
        Vec3::new(1.6, 0.67, 0.6),
        Vec3::new(0.2, -0.5, -1.0),
        width as f32 / height as f32,
    )?;
    let radius = 0.5 * sim.resolution().spacing;
    let mut gif = GifWriter::create("dam_break.gif".as_ref(), width, height, 25.0)?;
    for frame_index in 1..=25 {
        sim.advance_to(f64::from(frame_index) / 25.0)?;
        let speed: Vec<f32> = sim.velocities().iter().map(|v| v.length()).collect();
        let mut frame = Frame::new(camera);
        frame.splats = Some(Splats {
            positions: sim.positions(),
            radius,
            colouring: Colouring::Mapped {
                values: &speed,
                range: ValueRange::Fixed(0.0, 3.0),
                map: ColourMap::Viridis,
            },
        });
        frame.objects = meshes.objects_of(&sim)?;
        gif.push(&renderer.render(&frame)?)?;
    }
    gif.finish()?;
    let surface = reconstruct(
        sim.positions(),
        &SurfaceSettings::new(sim.resolution().spacing),
    )?;
    surface.write_obj("dam_break.obj".as_ref())?;
    let mut frame = Frame::new(camera);
    frame.surface = Some(&surface);
    frame.objects = meshes.objects_of(&sim)?;
    renderer
        .render(&frame)?
        .save_png("dam_break.png".as_ref())?;
    println!("wrote dam_break.gif, dam_break.png and dam_break.obj");
    Ok(())
}
