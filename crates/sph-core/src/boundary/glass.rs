//! A drinking glass's faces without its mesh: where a particle certainly clears the glass, and
//! the floor or inner-wall facet nearest a particle inside its cavity. Water in a glass touches
//! little else, and the mesh's BVH query had been a quarter of a PBF step of `pour_glass`.

use super::response::INTERIOR_SLACK;
use super::{Shape, Side};
use crate::math::Vec3;

/// A glass obstacle's shortcuts, in its local frame (m): the mesh of
/// [`super::glass_mesh`] seen as an outer cylinder around a convex polygonal cavity.
#[derive(Clone, Debug)]
pub(super) struct Glass {
    /// The radius of the inner polygon's inscribed circle.
    inner: f32,
    /// The height of the cavity's floor.
    floor: f32,
    /// The outer radius.
    outer: f32,
    /// The height of the rim.
    height: f32,
    /// The angle each facet spans (rad).
    sector: f32,
    /// The inner wall's facets, `s` between the mesh's vertices at angles `s` and `s + 1`:
    /// the unit normal away from the axis (x, z) and the facet's distance from the axis.
    facets: Box<[(f32, f32, f32)]>,
}

impl Glass {
    /// The shortcuts of a glass obstacle; `None` for other shapes and for a glass the fluid is
    /// inside of, whose faces the fluid meets from the other side.
    pub fn of(shape: &Shape, side: Side) -> Option<Self> {
        let Shape::Glass {
            radius,
            height,
            thickness,
            segments,
        } = *shape
        else {
            return None;
        };
        if side != Side::Obstacle {
            return None;
        }
        let segments = segments.max(3);
        let inner = radius - thickness;
        // The vertices exactly as the mesh places them, so the planes are the mesh's faces.
        let vertex = |s: u32| {
            let angle = std::f32::consts::TAU * (s % segments) as f32 / segments as f32;
            let (sin, cos) = angle.sin_cos();
            (inner * cos, inner * sin)
        };
        let facets = (0..segments)
            .map(|s| {
                let ((ax, az), (bx, bz)) = (vertex(s), vertex(s + 1));
                let (ex, ez) = (bx - ax, bz - az);
                let length = (ex * ex + ez * ez).sqrt();
                let (nx, nz) = (ez / length, -ex / length);
                (nx, nz, nx * ax + nz * az)
            })
            .collect();
        Some(Self {
            inner: inner * (std::f32::consts::PI / segments as f32).cos(),
            floor: thickness,
            outer: radius,
            height,
            sector: std::f32::consts::TAU / segments as f32,
            facets,
        })
    }

    /// Whether a particle of `radius` at `local` lies farther than its radius (and a slack)
    /// from every face: inside the cavity's inscribed cylinder above the floor, outside the
    /// outer cylinder, above the rim or below the base.
    #[inline]
    pub fn clears(&self, local: Vec3, radius: f32) -> bool {
        let reach = radius * (1.0 + INTERIOR_SLACK);
        // Not `hypot`: libm's guards against overflow cost more than the rest of the test, and
        // a glass's local coordinates are far from overflowing when squared.
        let r = (local.x * local.x + local.z * local.z).sqrt();
        (r < self.inner - reach && local.y > self.floor + reach)
            || r > self.outer + reach
            || local.y > self.height + reach
            || local.y < -reach
    }

    /// For `local` strictly inside the cavity (inside every inner facet, above the floor,
    /// below the rim), the nearest point of the glass and the unit normal out of the glass
    /// there. Every other face lies beyond the cavity's walls, so this is the point the mesh
    /// projection finds (either of two equally near faces where they tie). `None` elsewhere,
    /// where the mesh decides.
    #[inline]
    pub fn cavity_face(&self, local: Vec3) -> Option<(Vec3, Vec3)> {
        if !(local.y > self.floor && local.y < self.height) {
            return None;
        }
        let (nx, nz, wall) = self.nearest_facet(local);
        if wall <= 0.0 {
            return None;
        }
        let above_floor = local.y - self.floor;
        Some(if wall < above_floor {
            (
                local + Vec3::new(nx, 0.0, nz) * wall,
                Vec3::new(-nx, 0.0, -nz),
            )
        } else {
            (Vec3::new(local.x, self.floor, local.z), Vec3::Y)
        })
    }

    /// The inner facet nearest `local` (its outward normal) and the distance to its plane,
    /// positive on the axis's side. In a regular polygon the nearest facet is the one whose
    /// sector holds the point; its neighbours are checked too, against rounding at the sector's
    /// edges.
    #[inline]
    pub(super) fn nearest_facet(&self, local: Vec3) -> (f32, f32, f32) {
        let n = self.facets.len();
        let angle = local.z.atan2(local.x).rem_euclid(std::f32::consts::TAU);
        let s = ((angle / self.sector) as usize).min(n - 1);
        [s + n - 1, s, s + 1]
            .into_iter()
            .map(|k| {
                let (nx, nz, d) = self.facets[k % n];
                (nx, nz, d - (nx * local.x + nz * local.z))
            })
            .fold((0.0, 0.0, f32::INFINITY), |best, f| {
                if f.2 < best.2 { f } else { best }
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::splitmix64;

    /// The sector search finds the facet a search of all of them finds, at every count from 3
    /// to 1,024 segments, for points all round the axis (the angle wraps at ±π and 2π).
    #[test]
    fn nearest_facet_is_the_nearest_of_all() {
        let mut state = 19;
        let mut unit = || (splitmix64(&mut state) >> 40) as f32 / (1u64 << 24) as f32;
        for segments in [3, 4, 5, 12, 48, 1023, 1024] {
            let shape = Shape::Glass {
                radius: 0.04,
                height: 0.1,
                thickness: 0.004,
                segments,
            };
            let glass = Glass::of(&shape, Side::Obstacle).expect("a glass obstacle");
            for _ in 0..5_000 {
                let local = Vec3::new(unit() - 0.5, 0.5, unit() - 0.5) * 0.08;
                let (_, _, found) = glass.nearest_facet(local);
                let all = glass
                    .facets
                    .iter()
                    .map(|(nx, nz, d)| d - (nx * local.x + nz * local.z))
                    .fold(f32::INFINITY, f32::min);
                assert!(
                    (found - all).abs() <= 1e-8,
                    "{segments} segments at {local}: {found} against {all}"
                );
            }
        }
    }
}
