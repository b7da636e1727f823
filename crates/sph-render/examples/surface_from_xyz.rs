//! Reconstructs the surface of particles stored as raw little-endian `f32` x y z triples (the
//! `.xyz` format splashsurf and others read) and writes it as PLY, printing the time taken.
//!
//! `cargo run --release -p sph-render --example surface_from_xyz -- IN.xyz SPACING OUT.ply [CELL_FRACTION]`
//! where SPACING is the particle spacing in metres and CELL_FRACTION the cell size as a
//! fraction of it (default 0.5).

use sph_render::surface::{SurfaceSettings, reconstruct};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, input, spacing, output, rest @ ..] = args.as_slice() else {
        return Err("usage: surface_from_xyz IN.xyz SPACING OUT.ply [CELL_FRACTION]".into());
    };
    let spacing: f32 = spacing.parse()?;
    let fraction: f32 = rest.first().map_or(Ok(0.5), |f| f.parse())?;
    let bytes = std::fs::read(input)?;
    if bytes.len() % 12 != 0 {
        return Err(format!(
            "{input}: {} bytes is not a whole number of xyz triples",
            bytes.len()
        )
        .into());
    }
    let positions: Vec<glam::Vec3> = bytes
        .chunks_exact(12)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
            glam::Vec3::new(f(0), f(4), f(8))
        })
        .collect();
    let settings = SurfaceSettings {
        cell_size: fraction * spacing,
        ..SurfaceSettings::new(spacing)
    };
    let start = Instant::now();
    let mesh = reconstruct(&positions, &settings)?;
    let seconds = start.elapsed().as_secs_f64();
    mesh.write_ply(output.as_ref())?;
    println!(
        "{} particles -> {} triangles in {seconds:.3} s ({:.2} M particles/s); wrote {output}",
        positions.len(),
        mesh.indices().len(),
        positions.len() as f64 / seconds / 1e6
    );
    Ok(())
}
