//! Particles at the same point: the kernels' gradients vanish between them, so no pressure can
//! ever separate them and a state equation's pressure there grows without bound. They are
//! refused where they would enter a simulation.

use crate::error::{Result, SphError};
use crate::math::Vec3;
use std::collections::HashMap;

/// The first pair of points closer than `min_distance` (m), as indices into `existing`
/// followed by `new`, with their distance; `existing` is assumed to hold no such pair.
fn first_close_pair(
    existing: &[Vec3],
    new: &[Vec3],
    min_distance: f32,
) -> Option<(usize, usize, f32)> {
    let cell = |p: Vec3| (p / min_distance).floor().as_i64vec3().to_array();
    let point = |i: usize| {
        if i < existing.len() {
            existing[i]
        } else {
            new[i - existing.len()]
        }
    };
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for i in 0..existing.len() + new.len() {
        let p = point(i);
        let [x, y, z] = cell(p);
        if i >= existing.len() {
            for key in neighbours(x, y, z) {
                for &j in cells.get(&key).into_iter().flatten() {
                    let d = p.distance(point(j as usize));
                    if d < min_distance {
                        return Some((j as usize, i, d));
                    }
                }
            }
        }
        cells.entry([x, y, z]).or_default().push(i as u32);
    }
    None
}

fn neighbours(x: i64, y: i64, z: i64) -> impl Iterator<Item = [i64; 3]> {
    (-1..=1).flat_map(move |dx| {
        (-1..=1).flat_map(move |dy| {
            (-1..=1).map(move |dz| {
                [
                    x.saturating_add(dx),
                    y.saturating_add(dy),
                    z.saturating_add(dz),
                ]
            })
        })
    })
}

/// Refuses `new` points (argument `name`) closer than `min_distance` (m) to each other or to
/// `existing`, naming the pair.
pub(crate) fn check_distinct(
    name: &'static str,
    existing: &[Vec3],
    new: &[Vec3],
    min_distance: f32,
) -> Result<()> {
    let Some((a, b, d)) = first_close_pair(existing, new, min_distance) else {
        return Ok(());
    };
    let describe = |i: usize| {
        if i < existing.len() {
            format!("particle {i}")
        } else {
            format!("entry {}", i - existing.len())
        }
    };
    Err(SphError::argument(
        name,
        format!(
            "{} is {d:e} m from {}: particles closer than {min_distance:e} m (a millionth of \
             the support radius) are one point to the kernels, which cannot push them apart; \
             place them at distinct points",
            describe(b),
            describe(a)
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_pairs_are_found_across_cell_boundaries() {
        let eps = 1e-3;
        let existing = [Vec3::ZERO, Vec3::splat(1.0)];
        assert!(first_close_pair(&existing, &[Vec3::new(0.5, 0.5, 0.5)], eps).is_none());
        // Just across a cell boundary from the first existing point.
        let across = Vec3::new(-0.4e-3, 0.0, 0.0);
        assert_eq!(
            first_close_pair(&existing, &[across], eps).map(|p| p.0),
            Some(0)
        );
        let twins = [Vec3::splat(2.0), Vec3::splat(2.0)];
        assert_eq!(
            first_close_pair(&existing, &twins, eps).map(|p| (p.0, p.1)),
            Some((2, 3))
        );
        assert!(check_distinct("positions", &[], &twins, eps).is_err());
    }
}
