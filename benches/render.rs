//! Rendering cost: a 1920×1080 splat frame of a dam-break block (the fluid fills about half the
//! frame), with and without leaving out hidden splats and with and without the cached
//! background; the same as water (`FluidLook`), and at 1280×720 for the viewer; and marching
//! cubes at two cell sizes.
//! `SPH_BENCH_SPLATS` (default 10000,100000) and `SPH_BENCH_SURFACE` (default 50000,500000)
//! pick the particle counts. The splat group prints which adapter drew.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_core::{Simulation, Vec3, presets};
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, Colouring, FluidLook, Frame, Gpu, Renderer, Splats, WATER,
};

fn sizes(variable: &str, default: &[usize]) -> Vec<usize> {
    std::env::var(variable)
        .ok()
        .map(|s| s.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| default.to_vec())
}

/// The seeded, jittered dam-break block of `n` particles and its scene.
fn dam_break(n: usize) -> Simulation {
    let mut scene = presets::dam_break(n);
    scene.blocks[0].jitter = 0.05;
    scene.blocks[0].seed = 2003;
    Simulation::new(scene).unwrap()
}

fn bounds(positions: &[Vec3]) -> (Vec3, Vec3) {
    positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

/// Renders `n`-particle dam-break frames at `width × height` in each look of `variants`
/// (name, culling, cached background, as water).
fn frames(
    c: &mut Criterion,
    group_name: &str,
    (width, height): (u32, u32),
    counts: &[usize],
    variants: &[(&str, bool, bool, bool)],
) {
    let gpu = Gpu::new().expect("the render benchmark needs an adapter");
    eprintln!("{group_name} drawn on {}", gpu.describe());
    let mut renderer = Renderer::new(&gpu, width, height).unwrap();
    let mut group = c.benchmark_group(group_name);
    group.sample_size(10);
    for &n in counts {
        let sim = dam_break(n);
        let meshes = ColliderMeshes::new(&mut renderer, &sim.scene().colliders).unwrap();
        let (lo, hi) = bounds(sim.positions());
        // Framing the block's bounding sphere at 1.3× its size leaves the fluid about half the
        // frame.
        let centre = (lo + hi) * 0.5;
        let (lo, hi) = (centre + (lo - centre) * 1.3, centre + (hi - centre) * 1.3);
        let aspect = width as f32 / height as f32;
        let camera = Camera::frame_bounds(lo, hi, Vec3::new(-0.4, -0.5, -1.0), aspect).unwrap();
        let mut frame = Frame::new(camera);
        frame.splats = Some(Splats {
            positions: sim.positions(),
            radius: 0.5 * sim.resolution().spacing,
            colouring: Colouring::Uniform(WATER),
        });
        frame.objects = meshes.objects_of(&sim).unwrap();
        group.throughput(Throughput::Elements(n as u64));
        for &(name, cull, cache, water) in variants {
            renderer.cull_hidden = cull;
            renderer.cache_background = cache;
            frame.fluid = water.then(FluidLook::default);
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| renderer.render(&frame).unwrap())
            });
        }
    }
    group.finish();
}

fn splats(c: &mut Criterion) {
    let counts = sizes("SPH_BENCH_SPLATS", &[10_000, 100_000]);
    let variants = [
        ("culled", true, true, false),
        ("culled_uncached", true, false, false),
        ("all", false, true, false),
        ("fluid", true, true, true),
        ("fluid_uncached", true, false, true),
    ];
    frames(c, "splat_1080p", (1920, 1080), &counts, &variants);
    let counts = sizes("SPH_BENCH_VIEWER", &[10_000]);
    let variants = [("culled", true, true, false), ("fluid", true, true, true)];
    frames(c, "splat_720p", (1280, 720), &counts, &variants);
}

fn marching_cubes(c: &mut Criterion) {
    let mut group = c.benchmark_group("marching_cubes");
    group.sample_size(10);
    for n in sizes("SPH_BENCH_SURFACE", &[50_000, 500_000]) {
        let sim = dam_break(n);
        let spacing = sim.resolution().spacing;
        group.throughput(Throughput::Elements(n as u64));
        for cells_per_spacing in [2u32, 1] {
            let settings = SurfaceSettings {
                cell_size: spacing / cells_per_spacing as f32,
                ..SurfaceSettings::new(spacing)
            };
            let id = BenchmarkId::new(format!("cell_spacing_over_{cells_per_spacing}"), n);
            group.bench_function(id, |b| {
                b.iter(|| reconstruct(sim.positions(), &settings).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, splats, marching_cubes);
criterion_main!(benches);
