//! What lies under the cursor: the fluid's surface (the nearest particle along the ray) or a
//! collider (the nearest triangle of its mesh).

use crate::orbit::Ray;
use glam::Vec3;
use sph_core::Pose;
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
/// `i`'s mesh in its own frame, placed at `poses[i]`.
pub(crate) fn collider(ray: &Ray, meshes: &[TriangleMesh], poses: &[Pose]) -> Option<(usize, f32)> {
    meshes
        .iter()
        .zip(poses)
        .enumerate()
        .filter_map(|(i, (mesh, pose))| {
            let local = Ray {
                origin: pose.inverse_transform_point(ray.origin),
                direction: pose.inverse_transform_vector(ray.direction),
                forward: ray.forward,
            };
            mesh_hit(&local, mesh).map(|t| (i, t))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn mesh_hit(ray: &Ray, mesh: &TriangleMesh) -> Option<f32> {
    let p = mesh.positions();
    mesh.indices()
        .iter()
        .filter_map(|t| triangle_hit(ray, [p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]]))
        .min_by(f32::total_cmp)
}

/// Möller–Trumbore: the distance along the ray to the triangle, either face.
fn triangle_hit(ray: &Ray, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = ray.direction.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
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
        let (i, t) = collider(&ray_down_z(), std::slice::from_ref(&mesh), &poses).unwrap();
        assert_eq!(i, 0);
        // The face at z = 0.4, turned 0.3 rad about y: the ray meets it a little nearer.
        let expected = 1.0 - 0.3 - 0.1 / 0.3f32.cos();
        assert!((t - expected).abs() < 1e-4, "{t} vs {expected}");
        let away = [Pose::new(Vec3::new(1.0, 0.0, 0.0), Vec3::ZERO)];
        assert_eq!(
            collider(&ray_down_z(), std::slice::from_ref(&mesh), &away),
            None
        );
    }
}
