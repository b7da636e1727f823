//! A perspective look-at camera.

use crate::error::{Result, invalid};
use glam::{Mat4, Vec3};

/// A perspective camera looking from `eye` at `target` (metres), `up` roughly upward,
/// `fov_y` the vertical field of view in radians, `near`/`far` the clip distances in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the camera is.
    pub eye: Vec3,
    /// The point it looks at.
    pub target: Vec3,
    /// The direction that is up on screen (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view, radians, in (0, π).
    pub fov_y: f32,
    /// Near clip distance, metres, > 0.
    pub near: f32,
    /// Far clip distance, metres, > `near`.
    pub far: f32,
}

impl Camera {
    /// Looks from `eye` at `target` with y up, a 40° field of view and clip planes that keep
    /// everything within twice the viewing distance.
    pub fn look_at(eye: Vec3, target: Vec3) -> Self {
        let distance = eye.distance(target);
        Self {
            eye,
            target,
            up: Vec3::Y,
            fov_y: 40f32.to_radians(),
            near: distance * 0.01,
            far: distance * 3.0,
        }
    }

    /// Frames the box `min..max` seen along `direction` (from the camera toward the box) in an
    /// image of the given aspect ratio (width / height): the box's bounding sphere just fits
    /// (a box of zero size is framed as if it were a millimetre across).
    pub fn frame_bounds(min: Vec3, max: Vec3, direction: Vec3, aspect: f32) -> Result<Self> {
        if !(min.is_finite() && max.is_finite() && min.cmple(max).all()) {
            return Err(invalid(format!(
                "frame_bounds: bounds must be finite with min <= max, got {min} .. {max}"
            )));
        }
        if !(aspect.is_finite() && aspect > 0.0) {
            return Err(invalid(format!(
                "frame_bounds: aspect must be finite and > 0, got {aspect}"
            )));
        }
        let direction = direction.try_normalize().ok_or_else(|| {
            invalid(format!(
                "frame_bounds: direction must be a finite non-zero vector, got {direction}"
            ))
        })?;
        let centre = (min + max) * 0.5;
        let radius = (max - min).length() * 0.5;
        let radius = if radius > 0.0 { radius } else { 1e-3 };
        let fov_y = 40f32.to_radians();
        let fov_x = 2.0 * ((fov_y * 0.5).tan() * aspect).atan();
        let distance = radius / (fov_y.min(fov_x) * 0.5).sin();
        let up = if direction.cross(Vec3::Y).length() < 1e-3 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        Ok(Self {
            eye: centre - direction * distance,
            target: centre,
            up,
            fov_y,
            near: (distance - radius) * 0.5,
            far: distance + radius * 2.0,
        })
    }

    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let finite = self.eye.is_finite() && self.target.is_finite() && self.up.is_finite();
        if !finite {
            return Err(invalid("camera: eye, target and up must be finite"));
        }
        let forward = self.target - self.eye;
        if forward.length() <= 0.0 {
            return Err(invalid("camera: eye and target must differ"));
        }
        if forward.cross(self.up).length() <= 1e-6 * forward.length() * self.up.length() {
            return Err(invalid(
                "camera: up must not be zero or parallel to the view direction",
            ));
        }
        if !(self.fov_y > 0.0 && self.fov_y < std::f32::consts::PI) {
            return Err(invalid(format!(
                "camera: fov_y must be in (0, π) radians, got {}",
                self.fov_y
            )));
        }
        if !(self.near > 0.0 && self.far > self.near && self.far.is_finite()) {
            return Err(invalid(format!(
                "camera: need 0 < near < far < ∞, got near {} far {}",
                self.near, self.far
            )));
        }
        Ok(())
    }

    /// World to view space (right-handed, looking down −z).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// View to clip space with depth in [0, 1], for an image of aspect width / height.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        // wgpu's clip space is DirectX's: y up, depth in [0, 1].
        glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, self.near, self.far)
    }
}
