//! The acceleration pass takes its pairs eight at a time where every term has a lane form: the
//! lane kernels round each lane as the scalar kernels do, and the lane pass gives the scalar
//! pass's accelerations up to the order of the additions.

use sph_core::boundary::BoundaryModel;
use sph_core::kernel::{DensityKernel, PairKernel, SmoothingKernel, Spiky, ViscosityKernel};
use sph_core::math::{LANES, Vec3x8};
use sph_core::neighbour::{NeighbourGrid, NeighbourLists};
use sph_core::pressure::PressureForce;
use sph_core::simulation::Kernels;
use sph_core::solver::passes::{self, ForceInputs};
use sph_core::{Simulation, Vec3, presets};
use wide::f32x8;

const H: f32 = 0.1;

/// Offsets from coincidence through the kernels' breakpoints to beyond `h`, eight per block.
fn offset_blocks() -> Vec<[Vec3; LANES]> {
    let direction = Vec3::new(0.36, -0.48, 0.8);
    let offsets: Vec<Vec3> = (0..=90)
        .map(|i| i as f32 / 80.0)
        .chain([0.0, 1e-7, 0.5 - 1e-7, 0.5, 1.0 - 1e-7, 1.0])
        .map(|q| direction * (q * H))
        .collect();
    offsets
        .chunks(LANES)
        .map(|c| std::array::from_fn(|k| c.get(k).copied().unwrap_or(Vec3::ZERO)))
        .collect()
}

fn lanes_of(block: &[Vec3; LANES]) -> (Vec3x8, f32x8, f32x8) {
    let r = Vec3x8::gather(block, std::array::from_fn(|k| k as u32));
    let r2 = r.length_squared();
    (r, r2, r2.sqrt())
}

fn lane(v: Vec3x8, k: usize) -> Vec3 {
    Vec3::new(v.x.to_array()[k], v.y.to_array()[k], v.z.to_array()[k])
}

/// Equal values: the same bits, but for the sign of a zero (a lane multiplies the offset by
/// zero where the scalar kernel returns `Vec3::ZERO`).
fn same_value(a: Vec3, b: Vec3) -> bool {
    a == b && !a.is_nan()
}

#[test]
fn lane_gradients_and_laplacians_equal_the_scalar_ones() {
    let (spiky, viscosity) = (Spiky::new(H), ViscosityKernel::new(H));
    for block in offset_blocks() {
        let (r, r2, d) = lanes_of(&block);
        let spiky_lanes = spiky.gradient_lanes(r, d);
        let laplacians = viscosity.laplacian_lanes(d).to_array();
        for (k, &offset) in block.iter().enumerate() {
            let dk = offset.length();
            assert!(same_value(
                lane(spiky_lanes, k),
                spiky.gradient_at(offset, dk)
            ));
            assert_eq!(
                laplacians[k].to_bits(),
                viscosity.laplacian_at(dk).to_bits()
            );
        }
        for choice in [
            SmoothingKernel::Poly6,
            SmoothingKernel::CubicSpline,
            SmoothingKernel::WendlandC2,
        ] {
            let w = DensityKernel::new(choice, H);
            let lanes = w.gradient_lanes(r, r2, d);
            for (k, &offset) in block.iter().enumerate() {
                let scalar = w.gradient_d(offset, offset.length_squared(), offset.length());
                assert!(
                    same_value(lane(lanes, k), scalar),
                    "{choice:?} at {offset}: {} vs {scalar}",
                    lane(lanes, k)
                );
            }
        }
    }
}

/// The lane pass against the scalar one on a jittered dam break in motion, with Müller's and
/// Monaghan's pressure forces. Artificial viscosity at α = 0 adds nothing but has no lane
/// form, so it sends the same pass down the scalar path. Each acceleration is a sum of about 40
/// pair terms, each up to ~10 times the net; f32 rounding of sums in another order moves the
/// result by at most ~40 × 6e-8 × 10 = 2.4e-5 of the largest acceleration: 1e-4 holds that.
#[test]
fn the_lane_pass_equals_the_scalar_pass_up_to_rounding() {
    for force in [PressureForce::Muller2003, PressureForce::Monaghan1992] {
        let mut scene = presets::dam_break(3000);
        scene.blocks[0].jitter = 0.05;
        scene.blocks[0].seed = 7;
        scene.pressure_force = force;
        if force == PressureForce::Muller2003 {
            scene.boundary = BoundaryModel::Collide;
        }
        let mut sim = Simulation::new(scene).expect("a valid preset");
        for _ in 0..20 {
            sim.step(1e-4).expect("a stable step");
        }
        let r = sim.resolution();
        let kernels = Kernels::new(r.support_radius, r.kernel);
        let mut grid = NeighbourGrid::new(r.support_radius);
        grid.rebuild(sim.positions());
        let order = grid.order();
        let x: Vec<Vec3> = order.iter().map(|&i| sim.positions()[i as usize]).collect();
        let v: Vec<Vec3> = order
            .iter()
            .map(|&i| sim.velocities()[i as usize])
            .collect();
        let mut lists = NeighbourLists::default();
        let mut rho = vec![0.0; x.len()];
        passes::neighbours_and_kernel_sums(&grid, &x, &kernels, &mut lists, &mut rho);
        passes::densities_from_kernel_sums(&kernels, r.mass, None, &mut rho);
        let mut p = vec![0.0; x.len()];
        passes::pressures(&sim.scene().pressure, r.rest_density, &rho, &mut p);
        let mut p_over_rho2 = vec![0.0; x.len()];
        passes::pressures_over_density2(&p, &rho, &mut p_over_rho2);
        let input = |artificial| ForceInputs {
            lists: &lists,
            positions: &x,
            velocities: &v,
            densities: &rho,
            pressures: &p,
            p_over_rho2: &p_over_rho2,
            kernels,
            pressure_force: Some(force),
            boundary: None,
            mass: r.mass,
            mu: 0.2,
            no_slip: false,
            artificial,
            surface_tension: None,
            normals: &[],
            surface_accelerations: &[],
            rest_density: r.rest_density,
            gravity: Vec3::ZERO,
            interaction: None,
        };
        let (mut lanes, mut scalar) = (vec![Vec3::ZERO; x.len()], vec![Vec3::ZERO; x.len()]);
        passes::accelerations(&input(None), &mut lanes);
        passes::accelerations(&input(Some(0.0)), &mut scalar);
        let largest = scalar.iter().map(|a| a.length()).fold(0.0, f32::max);
        let worst = lanes
            .iter()
            .zip(&scalar)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f32::max);
        assert!(
            largest > 1.0,
            "{force:?}: the fluid is in motion ({largest} m/s²)"
        );
        assert!(
            worst <= 1e-4 * largest,
            "{force:?}: lanes differ by {worst} m/s² of {largest}"
        );
        eprintln!("{force:?}: largest {largest} m/s², worst difference {worst}");
    }
}
