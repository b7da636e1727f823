//! Step throughput on seeded dam breaks: grid sort, neighbour lists (plain, and with the
//! density's kernel sums taken in the same scan, as a step builds them), density pass, force pass
//! and full step, with and without surface tension. `SPH_BENCH_SIZES=10000,50000` picks the
//! sizes (default 10k, 50k and 200k particles).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_core::constants::WATER_SURFACE_TENSION;
use sph_core::forces::SurfaceTension;
use sph_core::neighbour::{NeighbourGrid, NeighbourLists};
use sph_core::simulation::Kernels;
use sph_core::solver::passes::{self, ForceInputs};
use sph_core::{Scene, Simulation, Vec3};

fn sizes() -> Vec<usize> {
    std::env::var("SPH_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![10_000, 50_000, 200_000])
}

/// A dam break with jitter (seeded) run for a few steps, so that the particles are in motion.
fn scene(particles: usize, surface_tension: bool) -> Scene {
    let mut scene = sph_core::presets::dam_break(particles);
    scene.blocks[0].jitter = 0.05;
    scene.blocks[0].seed = 2003;
    if surface_tension {
        scene.surface_tension = Some(SurfaceTension::muller2003(WATER_SURFACE_TENSION, 7.065));
    }
    scene
}

fn warmed(particles: usize, surface_tension: bool) -> Simulation {
    let mut sim = Simulation::new(scene(particles, surface_tension)).unwrap();
    for _ in 0..5 {
        let dt = sim
            .time_step_limits()
            .iter()
            .map(|l| l.1)
            .fold(f32::INFINITY, f32::min);
        sim.step(dt).unwrap();
    }
    sim
}

fn phases(c: &mut Criterion) {
    let mut group = c.benchmark_group("phases");
    group.sample_size(10);
    for n in sizes() {
        let sim = warmed(n, false);
        let r = sim.resolution();
        let x: Vec<Vec3> = sim.positions().to_vec();
        let v: Vec<Vec3> = sim.velocities().to_vec();
        let mut grid = NeighbourGrid::new(r.support_radius);
        let mut lists = NeighbourLists::default();
        group.throughput(Throughput::Elements(x.len() as u64));
        group.bench_function(BenchmarkId::new("grid_sort", n), |b| {
            b.iter(|| grid.rebuild(&x))
        });
        // Storage is already in cell order after a step, so the sorted arrays are the stored ones.
        grid.rebuild(&x);
        group.bench_function(BenchmarkId::new("neighbour_lists", n), |b| {
            b.iter(|| lists.build(&grid, &x))
        });
        let kernels = Kernels::new(r.support_radius, r.kernel);
        let mut sums = vec![0.0; x.len()];
        group.bench_function(BenchmarkId::new("neighbour_lists_kernel_sums", n), |b| {
            b.iter(|| {
                passes::neighbours_and_kernel_sums(&grid, &x, &kernels, &mut lists, &mut sums)
            })
        });
        // The later phases read these whether or not the benches above ran (a filter may skip them).
        passes::neighbours_and_kernel_sums(&grid, &x, &kernels, &mut lists, &mut sums);
        let mut rho = sums.clone();
        group.bench_function(BenchmarkId::new("density", n), |b| {
            b.iter(|| {
                rho.copy_from_slice(&sums);
                passes::densities_from_kernel_sums(&kernels, r.mass, None, &mut rho)
            })
        });
        let mut p = vec![0.0; x.len()];
        passes::pressures(&sim.scene().pressure, r.rest_density, &rho, &mut p);
        let mut p_over_rho2 = vec![0.0; x.len()];
        passes::pressures_over_density2(&p, &rho, &mut p_over_rho2);
        let mut acc = vec![Vec3::ZERO; x.len()];
        for (name, tension) in [
            ("forces", None),
            (
                "forces_surface_tension",
                Some(SurfaceTension::muller2003(WATER_SURFACE_TENSION, 7.065)),
            ),
        ] {
            let input = ForceInputs {
                lists: &lists,
                positions: &x,
                velocities: &v,
                densities: &rho,
                pressures: &p,
                p_over_rho2: &p_over_rho2,
                kernels,
                pressure_force: Some(sim.scene().pressure_force),
                boundary: None,
                mass: r.mass,
                mu: sim.scene().viscosity.map_or(0.0, |v| v.mu),
                no_slip: false,
                artificial: None,
                surface_tension: tension,
                normals: &[],
                surface_accelerations: &[],
                rest_density: sim.resolution().rest_density,
                gravity: sim.scene().gravity,
                interaction: None,
            };
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| passes::accelerations(&input, &mut acc))
            });
        }
    }
    group.finish();
}

fn full_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for n in sizes() {
        for (name, tension) in [("muller", false), ("muller_surface_tension", true)] {
            let mut sim = warmed(n, tension);
            let dt = 0.5
                * sim
                    .time_step_limits()
                    .iter()
                    .map(|l| l.1)
                    .fold(f32::INFINITY, f32::min);
            group.throughput(Throughput::Elements(sim.len() as u64));
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| sim.step(dt).unwrap().steps)
            });
        }
    }
    group.finish();
}

criterion_group!(benches, phases, full_step);
criterion_main!(benches);
