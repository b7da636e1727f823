//! What lies under the cursor: the fluid's surface (the nearest particle along the ray) or a
//! collider (the nearest triangle of its mesh).

use crate::orbit::Ray;
use glam::Vec3;
use sph_core::Pose;
use sph_core::boundary::Side;
use sph_render::TriangleMesh;

/// The distance (m) along `ray` to the nearest particle whose centre lies within `radius` of it.
pub(crate) fn fluid(ray: &Ray, positions: &[Vec3], radius: f32) -> Option<f32> {
    positions
        .iter()
        .filter_map(|&p| {
            let t = (p - ray.origin).dot(ray.direction);
            let off = (ray.at(t) - p).length_squared();
            (t > 0.0 && off <= radius * radius).then_some(t)
        })
        .min_by(f32::total_cmp)
}

/// The nearest collider hit by `ray`, and the distance (m) to the hit: `meshes[i]` is collider
/// `i`'s mesh in its own frame, placed at `poses[i]`, on `sides[i]`. A container is hit only
/// on its far walls, the ones drawn (a room seen from outside would otherwise take every grab
/// meant for the glass in it).
pub(crate) fn collider(
    ray: &Ray,
    meshes: &[TriangleMesh],
    poses: &[Pose],
    sides: &[Side],
) -> Option<(usize, f32)> {
    meshes
        .iter()
        .zip(poses)
        .zip(sides)
        .enumerate()
        .filter_map(|(i, ((mesh, pose), side))| {
            let local = Ray {
                origin: pose.inverse_transform_point(ray.origin),
                direction: pose.inverse_transform_vector(ray.direction),
                forward: ray.forward,
            };
            let faces = match side {
                Side::Container => Faces::Back,
                Side::Obstacle => Faces::Both,
            };
            mesh_hit(&local, mesh, faces).map(|t| (i, t))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Which faces of a mesh a ray may hit.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Faces {
    Both,
    /// Only those facing away from the ray's origin (counter-clockwise seen from outside).
    Back,
}

fn mesh_hit(ray: &Ray, mesh: &TriangleMesh, faces: Faces) -> Option<f32> {
    let p = mesh.positions();
    mesh.indices()
        .iter()
        .filter_map(|t| {
            triangle_hit(
                ray,
                [p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]],
                faces,
            )
        })
        .min_by(f32::total_cmp)
}

/// Möller–Trumbore: the distance along the ray to the triangle, on the faces asked for.
fn triangle_hit(ray: &Ray, [a, b, c]: [Vec3; 3], faces: Faces) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = ray.direction.cross(e2);
    // det = −direction · (e1 × e2): negative where the ray meets the triangle's back.
    let det = e1.dot(p);
    if det.abs() < 1e-12 || (faces == Faces::Back && det > 0.0) {
        return None;
    }
    let s = ray.origin - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = ray.direction.dot(q) / det;
    let t = e2.dot(q) / det;
    ((0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray_down_z() -> Ray {
        Ray {
            origin: Vec3::new(0.0, 0.0, 1.0),
            direction: Vec3::NEG_Z,
            forward: Vec3::NEG_Z,
        }
    }

    #[test]
    fn the_nearest_particle_on_the_ray_is_picked() {
        let positions = [
            Vec3::new(0.0, 0.0, -0.5),
            Vec3::new(0.004, 0.0, 0.2),
            Vec3::new(0.5, 0.0, 0.5),
        ];
        let t = fluid(&ray_down_z(), &positions, 0.005).unwrap();
        assert!((t - 0.8).abs() < 1e-6);
        assert_eq!(fluid(&ray_down_z(), &positions[2..], 0.005), None);
    }

    /// The room around a glass, seen from outside: the ray meets the room's near wall first,
    /// but only its far wall is drawn, and the glass in front of that takes the grab.
    #[test]
    fn a_container_is_hit_on_its_far_walls_only() {
        use sph_core::boundary::Shape;
        let room = sph_render::collider_mesh(&Shape::Cuboid {
            half_extents: Vec3::splat(0.3),
        })
        .unwrap();
        let glass = sph_render::collider_mesh(&Shape::Cuboid {
            half_extents: Vec3::splat(0.05),
        })
        .unwrap();
        let ray = Ray {
            origin: Vec3::new(0.0, 0.0, 1.0),
            ..ray_down_z()
        };
        let at_rest = Pose::new(Vec3::ZERO, Vec3::ZERO);
        let poses = [at_rest, at_rest];
        let sides = [Side::Container, Side::Obstacle];
        let meshes = [room.clone(), glass];
        let (i, t) = collider(&ray, &meshes, &poses, &sides).unwrap();
        assert_eq!((i, (t - 0.95).abs() < 1e-5), (1, true), "the glass, at {t}");
        let (i, t) = collider(&ray, &[room], &poses[..1], &sides[..1]).unwrap();
        assert_eq!(
            (i, (t - 1.3).abs() < 1e-5),
            (0, true),
            "the far wall, at {t}"
        );
    }

    #[test]
    fn a_moved_box_is_hit_where_it_now_is() {
        let shape = sph_core::boundary::Shape::Cuboid {
            half_extents: Vec3::splat(0.1),
        };
        let mesh = sph_render::collider_mesh(&shape).unwrap();
        let poses = [Pose::new(
            Vec3::new(0.0, 0.0, 0.3),
            Vec3::new(0.0, 0.3, 0.0),
        )];
        let obstacle = [Side::Obstacle];
        let (i, t) = collider(
            &ray_down_z(),
            std::slice::from_ref(&mesh),
            &poses,
            &obstacle,
        )
        .unwrap();
        assert_eq!(i, 0);
        // The face at z = 0.4, turned 0.3 rad about y: the ray meets it a little nearer.
        let expected = 1.0 - 0.3 - 0.1 / 0.3f32.cos();
        assert!((t - expected).abs() < 1e-4, "{t} vs {expected}");
        let away = [Pose::new(Vec3::new(1.0, 0.0, 0.0), Vec3::ZERO)];
        assert_eq!(
            collider(&ray_down_z(), std::slice::from_ref(&mesh), &away, &obstacle),
            None
        );
    }
}
