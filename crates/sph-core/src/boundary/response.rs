//! The collision response of Müller et al. (SCA 2003), section 4.4: project the particle back to
//! the surface and reflect its normal velocity relative to the wall.

use super::{Collider, Side};
use crate::error::{FieldErrors, SphError};
use crate::math::{Pose, Vec3};
use parry3d::shape::SharedShape;

/// One collider ready for queries.
#[derive(Clone)]
struct Active {
    shape: SharedShape,
    pose: Pose,
    velocity: Vec3,
    angular_velocity: Vec3,
    side: Side,
    restitution: f32,
    friction: f32,
    bounded: bool,
    local_min: Vec3,
    local_max: Vec3,
}

/// All colliders of a simulation, with their current poses.
#[derive(Clone, Default)]
pub(crate) struct Boundary {
    colliders: Vec<Active>,
}

impl std::fmt::Debug for Boundary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Boundary({} colliders)", self.colliders.len())
    }
}

impl Boundary {
    /// Builds the parry shapes; a degenerate hull or mesh is a field error.
    pub fn new(colliders: &[Collider]) -> Result<Self, SphError> {
        let mut errors = Vec::new();
        let mut active = Vec::with_capacity(colliders.len());
        for (i, c) in colliders.iter().enumerate() {
            match c.shape.to_parry() {
                Ok(shape) => {
                    let aabb = shape.compute_local_aabb();
                    active.push(Active {
                        bounded: c.shape.bounded_query(),
                        local_min: aabb.mins,
                        local_max: aabb.maxs,
                        shape,
                        pose: c.pose(),
                        velocity: c.velocity,
                        angular_velocity: c.angular_velocity,
                        side: c.side,
                        restitution: c.restitution,
                        friction: c.friction,
                    })
                }
                Err(message) => errors.push(crate::error::FieldError {
                    field: format!("colliders[{i}].shape"),
                    message,
                }),
            }
        }
        if errors.is_empty() {
            Ok(Self { colliders: active })
        } else {
            Err(SphError::InvalidScene(FieldErrors(errors)))
        }
    }

    pub fn is_empty(&self) -> bool {
        self.colliders.is_empty()
    }

    pub fn len(&self) -> usize {
        self.colliders.len()
    }

    pub fn side(&self, i: usize) -> Side {
        self.colliders[i].side
    }

    pub fn pose(&self, i: usize) -> Pose {
        self.colliders[i].pose
    }

    pub fn velocities(&self, i: usize) -> (Vec3, Vec3) {
        let c = &self.colliders[i];
        (c.velocity, c.angular_velocity)
    }

    pub fn set_pose(&mut self, i: usize, pose: Pose) {
        self.colliders[i].pose = pose;
    }

    pub fn set_velocities(&mut self, i: usize, linear: Vec3, angular: Vec3) {
        self.colliders[i].velocity = linear;
        self.colliders[i].angular_velocity = angular;
    }

    /// The poses after moving every collider by its velocity for `dt` seconds, into `out`.
    pub fn advanced_poses(&self, dt: f32, out: &mut Vec<Pose>) {
        out.clear();
        out.extend(self.colliders.iter().map(|c| {
            let spin = glam::Quat::from_scaled_axis(c.angular_velocity * dt);
            Pose::from_parts(
                c.pose.translation + c.velocity * dt,
                (spin * c.pose.rotation).normalize(),
            )
        }));
    }

    pub fn commit_poses(&mut self, poses: &[Pose]) {
        for (c, p) in self.colliders.iter_mut().zip(poses) {
            c.pose = *p;
        }
    }

    /// The first collider, at its current pose, that `x` (m) lies on the wrong side of by more
    /// than `tolerance` (m): outside a container, or inside an obstacle.
    pub fn wrong_side(&self, x: Vec3, tolerance: f32) -> Option<usize> {
        self.colliders.iter().position(|c| {
            let local = c.pose.inverse_transform_point(x);
            let projection = c.shape.project_local_point(local, false);
            // Parry projects a ball's centre to NaN: a point with no projection is deep inside.
            let inside = projection.is_inside || !projection.point.is_finite();
            let offset = (local - projection.point).length();
            let beyond = offset > tolerance || offset.is_nan();
            beyond
                && match c.side {
                    Side::Container => !inside,
                    Side::Obstacle => inside,
                }
        })
    }

    /// Moves a particle of `radius` (m) at `x` with velocity `v` out of every collider it
    /// penetrates, at collider poses `poses`; returns whether it touched any. `search` (m)
    /// bounds mesh queries: a particle moves less than the support radius per step, so no
    /// contact lies further away.
    #[inline]
    pub fn resolve(
        &self,
        poses: &[Pose],
        radius: f32,
        search: f32,
        x: &mut Vec3,
        v: &mut Vec3,
    ) -> bool {
        let mut touched = false;
        for (c, pose) in self.colliders.iter().zip(poses) {
            touched |= c.resolve(pose, radius, search, x, v);
        }
        touched
    }
}

/// Projections per collider and step: a particle in a corner touches several faces, and each
/// projection resolves only the nearest, so a few rounds settle it against all of them.
const ROUNDS: usize = 3;

impl Active {
    #[inline]
    fn resolve(&self, pose: &Pose, radius: f32, search: f32, x: &mut Vec3, v: &mut Vec3) -> bool {
        let mut touched = false;
        for _ in 0..ROUNDS {
            if !self.resolve_once(pose, radius, search, x, v) {
                break;
            }
            touched = true;
        }
        touched
    }

    /// One projection; returns whether the particle was in contact.
    #[inline]
    fn resolve_once(
        &self,
        pose: &Pose,
        radius: f32,
        search: f32,
        x: &mut Vec3,
        v: &mut Vec3,
    ) -> bool {
        let local = pose.inverse_transform_point(*x);
        let margin = Vec3::splat(radius + search);
        let near_box = local.cmpge(self.local_min - margin).all()
            && local.cmple(self.local_max + margin).all();
        if !near_box && self.side == Side::Obstacle {
            return false;
        }
        let projection = if self.bounded {
            match self
                .shape
                .project_local_point_with_max_dist(local, false, radius + search)
            {
                Some(p) => p,
                None => return false,
            }
        } else {
            self.shape.project_local_point(local, false)
        };
        let Some(outward) = self.outward_normal(local, projection.point, projection.is_inside)
        else {
            return false;
        };
        let signed = (local - projection.point).dot(outward);
        let (target, into_fluid) = match self.side {
            Side::Container if signed > -radius => (projection.point - outward * radius, -outward),
            Side::Obstacle if signed < radius => (projection.point + outward * radius, outward),
            _ => return false,
        };
        *x = pose.transform_point(target);
        let n = pose.rotation * into_fluid;
        let wall = self.velocity + self.angular_velocity.cross(*x - pose.translation);
        let relative = *v - wall;
        let approach = relative.dot(n);
        if approach < 0.0 {
            let normal = n * approach;
            let tangential = relative - normal;
            *v = wall + tangential * (1.0 - self.friction) - normal * self.restitution;
        }
        true
    }

    /// The surface normal pointing out of the shape at the projection of `local`.
    fn outward_normal(&self, local: Vec3, surface: Vec3, inside: bool) -> Option<Vec3> {
        let offset = local - surface;
        let d = offset.length();
        if d > 1e-7 * (1.0 + surface.abs().max_element()) {
            let n = offset / d;
            return Some(if inside { -n } else { n });
        }
        let (p, feature) = self.shape.project_local_point_and_get_feature(local);
        self.shape
            .feature_normal_at_point(p.subshape, feature, p.point)
            .map(|n| n.normalize_or_zero())
            .filter(|n| *n != Vec3::ZERO)
    }
}
