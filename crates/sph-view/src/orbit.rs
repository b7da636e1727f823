//! The viewer's camera: it orbits a target (right-drag), pans (middle-drag) and zooms (wheel),
//! and turns a pixel into a ray into the scene.

use glam::{Vec2, Vec3};
use sph_render::Camera;

/// A ray from the eye through a pixel: origin (m) and unit direction; `forward` is the camera's
/// view direction (the normal of the plane a drag moves in).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
    pub forward: Vec3,
}

impl Ray {
    /// The point at distance `t` (m) along the ray.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.direction * t
    }

    /// Where the ray meets the plane through `point` facing the camera; None behind the eye.
    pub fn meet_view_plane(&self, point: Vec3) -> Option<Vec3> {
        let along = self.direction.dot(self.forward);
        let t = (point - self.origin).dot(self.forward) / along;
        (along > 1e-6 && t > 0.0).then(|| self.at(t))
    }
}

/// Yaw and pitch (rad) about a target, at a distance (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Orbit {
    pub target: Vec3,
    pub distance: f32,
    pub yaw: f32,
    pub pitch: f32,
    fov_y: f32,
    near_fraction: f32,
}

/// Radians of orbit per pixel dragged.
const TURN: f32 = 0.006;
/// The zoom factor per wheel notch.
const ZOOM: f32 = 1.1;
/// The pitch stays this far (rad) from straight up or down, where `up` would be undefined.
const POLE: f32 = 0.05;

impl Orbit {
    /// The orbit that sees what `camera` sees.
    pub fn from_camera(camera: &Camera) -> Self {
        let offset = camera.eye - camera.target;
        let distance = offset.length().max(1e-3);
        let pitch = (offset.y / distance).clamp(-1.0, 1.0).asin();
        Self {
            target: camera.target,
            distance,
            yaw: offset.x.atan2(offset.z),
            pitch,
            fov_y: camera.fov_y,
            near_fraction: (camera.near / distance).clamp(1e-3, 0.5),
        }
    }

    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(sy * cp, sp, cy * cp) * self.distance
    }

    pub fn camera(&self) -> Camera {
        let near = self.distance * self.near_fraction;
        Camera {
            eye: self.eye(),
            target: self.target,
            up: Vec3::Y,
            fov_y: self.fov_y,
            near,
            far: self.distance * 4.0 + near,
        }
    }

    /// Turns by a drag of `delta` pixels.
    pub fn turn(&mut self, delta: Vec2) {
        self.yaw -= delta.x * TURN;
        let limit = std::f32::consts::FRAC_PI_2 - POLE;
        self.pitch = (self.pitch + delta.y * TURN).clamp(-limit, limit);
    }

    /// Moves the target with a drag of `delta` pixels in a window `height` pixels tall, so that
    /// the point under the cursor stays under it.
    pub fn pan(&mut self, delta: Vec2, height: f32) {
        let camera = self.camera();
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let metres_per_pixel = 2.0 * self.distance * (self.fov_y * 0.5).tan() / height;
        self.target += (-right * delta.x + up * delta.y) * metres_per_pixel;
    }

    /// Zooms by `notches` of the wheel (positive comes closer).
    pub fn zoom(&mut self, notches: f32) {
        self.distance = (self.distance * ZOOM.powf(-notches)).clamp(1e-3, 1e4);
    }

    /// The ray through pixel `pixel` of a `size` window.
    pub fn ray(&self, pixel: Vec2, size: Vec2) -> Ray {
        let camera = self.camera();
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let half = (self.fov_y * 0.5).tan();
        let ndc = Vec2::new(2.0 * pixel.x / size.x - 1.0, 1.0 - 2.0 * pixel.y / size.y);
        let direction =
            (forward + right * ndc.x * half * size.x / size.y + up * ndc.y * half).normalize();
        Ray {
            origin: camera.eye,
            direction,
            forward,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at(Vec3::new(0.3, 0.4, 1.2), Vec3::new(0.0, 0.1, 0.0))
    }

    #[test]
    fn the_orbit_sees_what_the_camera_saw() {
        let c = camera();
        let o = Orbit::from_camera(&c).camera();
        assert!(o.eye.distance(c.eye) < 1e-5, "{} vs {}", o.eye, c.eye);
        assert_eq!(o.target, c.target);
    }

    #[test]
    fn the_centre_pixel_looks_at_the_target_and_a_corner_projects_back() {
        let o = Orbit::from_camera(&camera());
        let size = Vec2::new(1280.0, 720.0);
        let centre = o.ray(size * 0.5, size);
        assert!(centre.direction.dot(centre.forward) > 1.0 - 1e-6);
        let pixel = Vec2::new(100.0, 620.0);
        let ray = o.ray(pixel, size);
        let point = ray.at(1.0);
        let c = o.camera();
        let clip = c.projection(size.x / size.y) * c.view() * point.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let back = Vec2::new((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
        assert!(back.distance(pixel) < 0.05, "{back} vs {pixel}");
    }

    #[test]
    fn turning_keeps_the_distance_and_stops_short_of_the_pole() {
        let mut o = Orbit::from_camera(&camera());
        let d = o.eye().distance(o.target);
        o.turn(Vec2::new(120.0, 1e5));
        assert!((o.eye().distance(o.target) - d).abs() < 1e-4);
        assert!(o.camera().validate().is_ok());
    }
}
