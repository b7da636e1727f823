//! The neighbour grid against the naive O(N²) oracle.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use sph_core::Vec3;
use sph_core::neighbour::{NeighbourGrid, NeighbourLists, naive_neighbours};

/// Neighbour lists from the grid, mapped back to input indices and sorted, for comparison.
fn grid_neighbours(positions: &[Vec3], h: f32) -> Vec<Vec<u32>> {
    reused_grid_neighbours(
        &mut NeighbourGrid::new(h),
        &mut NeighbourLists::default(),
        positions,
    )
}

/// [`grid_neighbours`] with a grid and lists that may hold an earlier build.
fn reused_grid_neighbours(
    grid: &mut NeighbourGrid,
    lists: &mut NeighbourLists,
    positions: &[Vec3],
) -> Vec<Vec<u32>> {
    grid.rebuild(positions);
    let order = grid.order().to_vec();
    let sorted: Vec<Vec3> = order.iter().map(|&i| positions[i as usize]).collect();
    lists.build(grid, &sorted);
    let mut out = vec![Vec::new(); positions.len()];
    for (k, &i) in order.iter().enumerate() {
        let mut n: Vec<u32> = lists.of(k).iter().map(|&j| order[j as usize]).collect();
        n.sort_unstable();
        out[i as usize] = n;
    }
    out
}

fn random_cloud(n: usize, extent: Vec3, seed: u64) -> Vec<Vec3> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vec3::new(rng.random(), rng.random(), rng.random()) * extent)
        .collect()
}

#[test]
fn grid_matches_naive_on_random_clouds() {
    for (seed, n, extent, h) in [
        (1, 2000, Vec3::splat(1.0), 0.08),
        (2, 1500, Vec3::new(3.0, 0.2, 0.5), 0.05),
        (3, 500, Vec3::splat(0.05), 0.1),
        (4, 1000, Vec3::new(100.0, 1.0, 1.0), 0.3),
    ] {
        let cloud = random_cloud(n, extent, seed);
        assert_eq!(
            grid_neighbours(&cloud, h),
            naive_neighbours(&cloud, h),
            "seed {seed}"
        );
    }
}

#[test]
fn grid_matches_naive_for_sparse_spray_that_folds_cells() {
    // A far-flung cloud over 10⁴ cells per axis folds many cells into each bucket.
    let mut cloud = random_cloud(800, Vec3::splat(0.3), 5);
    cloud.extend(random_cloud(200, Vec3::splat(1000.0), 6));
    cloud.push(Vec3::new(-5e6, 3e6, 1e7));
    assert_eq!(
        grid_neighbours(&cloud, 0.05),
        naive_neighbours(&cloud, 0.05)
    );
}

/// The lists keep their storage between builds, with slack past each chunk's last list that
/// only the ranges exclude: a build after a denser one, a folded one or one with more particles
/// must read none of what the earlier build left.
#[test]
fn reused_lists_match_naive_after_denser_folded_and_larger_builds() {
    let h = 0.05;
    let mut grid = NeighbourGrid::new(h);
    let mut lists = NeighbourLists::default();
    let dense = random_cloud(3000, Vec3::splat(0.25), 7);
    let mut spray = random_cloud(600, Vec3::splat(0.3), 8);
    spray.extend(random_cloud(200, Vec3::splat(1000.0), 9));
    let sparse = random_cloud(700, Vec3::splat(1.0), 10);
    for (name, cloud) in [
        ("dense", &dense),
        ("folded spray", &spray),
        ("sparse, fewer particles", &sparse),
        ("dense again", &dense),
    ] {
        let found = reused_grid_neighbours(&mut grid, &mut lists, cloud);
        assert_eq!(found, naive_neighbours(cloud, h), "{name}");
        let pairs: usize = found.iter().map(Vec::len).sum();
        assert_eq!(lists.pair_count(), pairs, "{name}");
    }
}

#[test]
fn neighbour_at_support_boundary_is_strict() {
    let h = 0.1f32;
    // At exactly h the rounding of the offset decides; grid and oracle share the test, so they
    // must agree there too, whichever way it falls.
    for (factor, expected) in [(0.9999f32, Some(1usize)), (1.0, None), (1.0001, Some(0))] {
        for dir in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE.normalize()] {
            let pts = vec![
                Vec3::new(0.31, -0.2, 0.7),
                Vec3::new(0.31, -0.2, 0.7) + dir * h * factor,
            ];
            let grid = grid_neighbours(&pts, h);
            assert_eq!(grid, naive_neighbours(&pts, h), "factor {factor} dir {dir}");
            if let Some(n) = expected {
                assert_eq!(grid[0].len(), n, "factor {factor} dir {dir}");
            }
        }
    }
}

#[test]
fn grid_handles_empty_single_and_coincident_points() {
    assert!(grid_neighbours(&[], 0.1).is_empty());
    assert_eq!(grid_neighbours(&[Vec3::ONE], 0.1), vec![Vec::<u32>::new()]);
    let same = vec![Vec3::splat(0.5); 5];
    assert_eq!(grid_neighbours(&same, 0.1), naive_neighbours(&same, 0.1));
    assert_eq!(grid_neighbours(&same, 0.1)[0].len(), 4);
}

/// The lists of one cloud's points near each point of another (as the boundary samples near
/// each fluid particle) against the direct test of every pair, for a dense grid, for one that
/// folds cells, and for queries outside the grid's box. Pins the vector scan's edge handling:
/// rows whose length is not a multiple of its block, and the padding past the last particle.
#[test]
fn lists_between_two_clouds_match_every_pair() {
    let h = 0.05;
    for (seed, targets) in [
        (7, random_cloud(1203, Vec3::splat(0.4), 7)),
        (8, {
            let mut c = random_cloud(900, Vec3::splat(0.3), 8);
            c.extend(random_cloud(100, Vec3::splat(500.0), 9));
            c
        }),
    ] {
        let mut queries = random_cloud(700, Vec3::splat(0.5), seed + 100);
        queries.extend([Vec3::splat(-1.0), Vec3::new(0.2, -0.03, 0.2)]);
        let mut grid = NeighbourGrid::new(h);
        grid.rebuild(&targets);
        let order = grid.order().to_vec();
        let mut lists = NeighbourLists::default();
        lists.build_between(&grid, &queries);
        for (q, &x) in queries.iter().enumerate() {
            let mut found: Vec<u32> = lists.of(q).iter().map(|&k| order[k as usize]).collect();
            found.sort_unstable();
            let expected: Vec<u32> = (0..targets.len() as u32)
                .filter(|&j| (x - targets[j as usize]).length_squared() < h * h)
                .collect();
            assert_eq!(found, expected, "seed {seed}, query {q}");
        }
    }
}

/// The kernel sums taken while the lists are built (the density's `Σ_j W_ij`, eight candidates
/// at a time) equal the sums over the naive neighbours to f32 rounding (positive terms, at most
/// a few hundred: 1e-5 relative), on packed, sparse and folded clouds, and the lists built with
/// them are the plain lists.
#[test]
fn kernel_sums_taken_with_the_lists_match_the_naive_sums() {
    use sph_core::kernel::{DensityKernel, SmoothingKernel};
    use sph_core::simulation::Kernels;
    use sph_core::solver::passes;
    let mut spray = random_cloud(800, Vec3::splat(0.3), 13);
    spray.extend(random_cloud(200, Vec3::splat(1000.0), 14));
    for (name, cloud, h, folds) in [
        (
            "packed",
            random_cloud(3000, Vec3::splat(0.2), 11),
            0.03,
            false,
        ),
        (
            "sparse",
            random_cloud(800, Vec3::new(2.0, 0.3, 0.1), 12),
            0.1,
            false,
        ),
        ("folded spray", spray, 0.05, true),
    ] {
        let n = cloud.len();
        let naive = naive_neighbours(&cloud, h);
        for choice in [
            SmoothingKernel::Poly6,
            SmoothingKernel::CubicSpline,
            SmoothingKernel::WendlandC2,
        ] {
            let kernels = Kernels::new(h, choice);
            let w = DensityKernel::new(choice, h);
            let mut grid = NeighbourGrid::new(h);
            grid.rebuild(&cloud);
            assert_eq!(grid.is_folded(), folds, "{name}");
            let order = grid.order().to_vec();
            let sorted: Vec<Vec3> = order.iter().map(|&i| cloud[i as usize]).collect();
            let (mut with_sums, mut plain) = (NeighbourLists::default(), NeighbourLists::default());
            let mut sums = vec![f32::NAN; n];
            passes::neighbours_and_kernel_sums(&grid, &sorted, &kernels, &mut with_sums, &mut sums);
            plain.build(&grid, &sorted);
            for (k, &i) in order.iter().enumerate() {
                assert_eq!(with_sums.of(k), plain.of(k), "{name} {choice:?}");
                let x = cloud[i as usize];
                let expected: f64 = naive[i as usize]
                    .iter()
                    .map(|&j| w.value_r2((x - cloud[j as usize]).length_squared()) as f64)
                    .sum();
                let scale = expected.max(w.value_r2(0.0) as f64);
                assert!(
                    (sums[k] as f64 - expected).abs() <= 1e-5 * scale,
                    "{name} {choice:?} particle {i}: {} vs {expected}",
                    sums[k]
                );
            }
        }
    }
}
