//! The collision response of Müller et al. (SCA 2003), section 4.4: project the particle back to
//! the surface and reflect its normal velocity relative to the wall.

use super::glass::Glass;
use super::{Collider, Shape, Side};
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
    /// A box container: its inside is its bounding box, and a particle at least its radius
    /// from every face touches nothing, which needs no projection to tell.
    box_container: bool,
    /// A glass obstacle: where a particle clears it, and its cavity's faces.
    glass: Option<Glass>,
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
                        box_container: matches!(c.shape, Shape::Cuboid { .. })
                            && c.side == Side::Container,
                        glass: Glass::of(&c.shape, c.side),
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

impl Boundary {
    /// [`Boundary::resolve`] of a position alone, for a solver that takes its velocities from
    /// the displacement (PBF's iterations): inside a box container the projection, face by face,
    /// moves each coordinate to within `radius` of its faces, so the coordinates are clamped
    /// without a shape query. Returns whether the particle moved or touched.
    #[inline]
    pub fn project(&self, poses: &[Pose], radius: f32, search: f32, x: &mut Vec3) -> bool {
        let mut touched = false;
        for (c, pose) in self.colliders.iter().zip(poses) {
            touched |= c.project(pose, radius, search, x);
        }
        touched
    }
}

/// Projections per collider and step: a particle in a corner touches several faces, and each
/// projection resolves only the nearest, so a few rounds settle it against all of them.
const ROUNDS: usize = 3;

/// The share of a particle's radius by which [`Active::clear_inside`] and the glass's clearance
/// err on the side of
/// projecting: 1e-3 of a millimetre radius is 1e-6 m, ten times a metre-sized box's rounding.
pub(super) const INTERIOR_SLACK: f32 = 1e-3;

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

    /// [`Boundary::project`] for this collider. The clamp is taken in world coordinates, so
    /// only for an unrotated box: every particle it puts on a face gets that face's one
    /// coordinate, bit for bit, and two it puts in one corner lie at exactly one point, which
    /// [`crate::boundary::part_coincident`] parts. Clamped in the box's frame and carried back,
    /// or to bounds rounded otherwise than the shape's projection, two corner points differed
    /// by 10⁻⁸ m, and the 1/60 s dam break kept them together.
    #[inline]
    fn project(&self, pose: &Pose, radius: f32, search: f32, x: &mut Vec3) -> bool {
        if self.box_container && pose.rotation == glam::Quat::IDENTITY {
            let (min, max) = (
                pose.translation + self.local_min,
                pose.translation + self.local_max,
            );
            // Rounded as the shape's projection rounds its target, so that a particle the
            // prediction's projection put on a face shares the face's coordinate with those
            // the clamp puts there.
            let low = pose.translation + (self.local_min + radius);
            let high = pose.translation + (self.local_max - radius);
            if x.cmpge(min).all() && x.cmple(max).all() && low.cmple(high).all() {
                let clamped = x.clamp(low, high);
                let touched = clamped != *x || !self.clear_inside(*x - pose.translation, radius);
                *x = clamped;
                return touched;
            }
        }
        let mut unused = Vec3::ZERO;
        self.resolve(pose, radius, search, x, &mut unused)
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
        if self.box_container && self.clear_inside(local, radius) {
            return false;
        }
        if let Some(glass) = &self.glass {
            if glass.clears(local, radius) {
                return false;
            }
            if let Some(face) = glass.cavity_face(local) {
                return self.respond(pose, radius, local, face, x, v);
            }
        }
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
        self.respond(pose, radius, local, (projection.point, outward), x, v)
    }

    /// The response to the surface point `surface` nearest `local`, whose normal out of the
    /// shape is `outward` (both local): a particle closer than its radius, or on the wrong
    /// side, is put at its radius from the surface and its velocity into the wall reflected.
    #[inline]
    fn respond(
        &self,
        pose: &Pose,
        radius: f32,
        local: Vec3,
        (surface, outward): (Vec3, Vec3),
        x: &mut Vec3,
        v: &mut Vec3,
    ) -> bool {
        let signed = (local - surface).dot(outward);
        let (target, into_fluid) = match self.side {
            Side::Container if signed > -radius => (surface - outward * radius, -outward),
            Side::Obstacle if signed < radius => (surface + outward * radius, outward),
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

    /// Whether `local` lies inside the box farther than `radius` from every face, with a slack
    /// far above the projection's rounding, so that only particles the projection would leave
    /// alone are skipped.
    #[inline]
    fn clear_inside(&self, local: Vec3, radius: f32) -> bool {
        let clear = Vec3::splat(radius * (1.0 + INTERIOR_SLACK));
        local.cmpgt(self.local_min + clear).all() && local.cmplt(self.local_max - clear).all()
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

#[cfg(test)]
mod tests {
    use super::*;

    use crate::math::splitmix64;

    /// The box shortcut skips only particles the projection leaves alone: points all over a
    /// rotated tank and just past its walls, at radii from a tenth of a millimetre to 5 cm,
    /// end where the full projection puts them, with the same velocity and contact.
    #[test]
    fn the_box_shortcut_changes_no_projection() {
        let mut tank = Collider::tank(Vec3::new(-0.3, 0.0, -0.2), Vec3::new(0.5, 0.4, 0.6));
        tank.rotation = Vec3::new(0.0, 0.3, 0.0);
        let boundary = Boundary::new(&[tank]).expect("a valid tank");
        let shortcut = &boundary.colliders[0];
        assert!(shortcut.box_container);
        let full = Active {
            box_container: false,
            ..shortcut.clone()
        };
        let pose = shortcut.pose;
        let mut state = 15;
        let mut unit = || (splitmix64(&mut state) >> 40) as f32 / (1u64 << 24) as f32;
        let mut skipped = 0;
        for _ in 0..20_000 {
            let local = Vec3::new(unit(), unit(), unit()) * 1.1 - Vec3::splat(0.05);
            let corner = Vec3::new(-0.4, -0.2, -0.4);
            let x0 = pose.transform_point(corner + local * Vec3::new(0.8, 0.4, 0.8));
            let v0 = Vec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5);
            let radius = 1e-4 + 0.05 * unit();
            let (mut xa, mut va, mut xb, mut vb) = (x0, v0, x0, v0);
            let a = shortcut.resolve(&pose, radius, 0.01, &mut xa, &mut va);
            let b = full.resolve(&pose, radius, 0.01, &mut xb, &mut vb);
            assert_eq!((a, xa, va), (b, xb, vb), "at {x0} with radius {radius}");
            skipped += usize::from(shortcut.clear_inside(pose.inverse_transform_point(x0), radius));
        }
        assert!(
            skipped > 5_000,
            "the shortcut is taken ({skipped} of 20,000)"
        );
    }

    /// The position-only projection puts every point where the full projection does: points all
    /// over a translated tank and just past its walls, at radii from a tenth of a millimetre to
    /// 5 cm, land on the same point up to the rounding of the full projection's round trips
    /// through the pose (10⁻⁶ m in a metre-sized tank); and two points past one corner land on
    /// exactly one point, by the clamp or by the shape (the 1/60 s dam break kept two 10⁻⁸ m
    /// apart when they were rounded differently, where parting does not see them).
    #[test]
    fn the_box_clamp_projects_as_the_shape_does() {
        let tank = Collider::tank(Vec3::new(-0.3, 0.0, -0.2), Vec3::new(0.5, 0.4, 0.6));
        let boundary = Boundary::new(&[tank]).expect("a valid tank");
        let pose = boundary.colliders[0].pose;
        let poses = [pose];
        let mut state = 17;
        let mut unit = || (splitmix64(&mut state) >> 40) as f32 / (1u64 << 24) as f32;
        let mut clamped = 0;
        for _ in 0..20_000 {
            let local = Vec3::new(unit(), unit(), unit()) * 1.1 - Vec3::splat(0.05);
            let x0 = Vec3::new(-0.3, 0.0, -0.2) + local * Vec3::new(0.8, 0.4, 0.8);
            let radius = 1e-4 + 0.05 * unit();
            let (mut xa, mut xb, mut unused) = (x0, x0, Vec3::ZERO);
            let a = boundary.project(&poses, radius, 0.01, &mut xa);
            boundary.resolve(&poses, radius, 0.01, &mut xb, &mut unused);
            assert!(
                (xa - xb).length() <= 1e-6,
                "{xa} against {xb} at {x0}, radius {radius}"
            );
            clamped += usize::from(a && xa != x0);
        }
        assert!(clamped > 2_000, "the clamp is taken ({clamped} of 20,000)");
        let radius = 0.0111;
        let (mut a, mut b) = (
            Vec3::new(-0.29, 0.003, 0.595),
            Vec3::new(-0.2931, 0.0071, 0.5977),
        );
        let (mut c, mut unused) = (a, Vec3::ZERO);
        boundary.project(&poses, radius, 0.01, &mut a);
        boundary.project(&poses, radius, 0.01, &mut b);
        boundary.resolve(&poses, radius, 0.01, &mut c, &mut unused);
        assert_eq!(
            (a, a),
            (b, c),
            "two points past one corner, clamped and projected"
        );
    }

    /// The glass's shortcuts change no projection: points in and around a tilted glass of 4 and
    /// 12 segments, at radii from a tenth of a millimetre to 1 cm. Not 3, whose 60° corners three
    /// rounds do not settle (there the paths part by 10⁻³ of the radius), nor hundreds, whose
    /// nearly tied facets the mesh may answer with the edge they share (the same point, a
    /// normal between theirs): `nearest_facet_is_the_nearest_of_all` covers those. Those it skips are
    /// left alone by the mesh projection, bit for bit; the others touch as the mesh's do; those
    /// that start in the cavity end where the mesh projection puts them, with its velocity, to
    /// 10⁻⁴ of the radius and of the speed and the tilt of the mesh's normal (a wrong face or
    /// normal would be off by the whole radius or the speed's normal part). The mesh's own
    /// answer is no closer than that: its normal is the offset to its surface normalised, which
    /// rounding tilts, and in a corner the three rounds alternate between two faces, each
    /// reflection carrying the last one's error.
    #[test]
    fn the_glass_shortcuts_change_no_projection() {
        for segments in [4, 12] {
            glass_shortcuts_match_the_mesh(segments);
        }
    }

    fn glass_shortcuts_match_the_mesh(segments: u32) {
        let thickness = 0.004;
        let mut glass = Collider::new(
            Shape::Glass {
                radius: 0.04,
                height: 0.1,
                thickness,
                segments,
            },
            Vec3::new(0.1, 0.0, -0.05),
            Side::Obstacle,
        );
        glass.rotation = Vec3::new(0.2, 0.5, 0.0);
        let boundary = Boundary::new(&[glass]).expect("a valid glass");
        let shortcut = &boundary.colliders[0];
        let full = Active {
            glass: None,
            ..shortcut.clone()
        };
        let pose = shortcut.pose;
        let g = shortcut.glass.clone().expect("the shortcut applies");
        let mut state = 16;
        let mut unit = || (splitmix64(&mut state) >> 40) as f32 / (1u64 << 24) as f32;
        let (mut skipped, mut faced) = (0, 0);
        for i in 0..40_000 {
            // Every other point inside the cavity's bounding cylinder, where the water is.
            let local = if i % 2 == 0 {
                Vec3::new(unit() - 0.5, unit() * 1.3 - 0.1, unit() - 0.5) * 0.12
            } else {
                Vec3::new(unit() - 0.5, unit() * 1.1 + 0.02, unit() - 0.5) * 0.08
            };
            let x0 = pose.transform_point(local);
            let v0 = Vec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5);
            let radius = 1e-4 + 0.01 * unit();
            let (mut xa, mut va, mut xb, mut vb) = (x0, v0, x0, v0);
            let a = shortcut.resolve(&pose, radius, 0.01, &mut xa, &mut va);
            let b = full.resolve(&pose, radius, 0.01, &mut xb, &mut vb);
            let local = pose.inverse_transform_point(x0);
            if g.clears(local, radius) {
                skipped += 1;
                assert_eq!(
                    (a, xa, va),
                    (b, xb, vb),
                    "skipped at {local}, radius {radius}"
                );
                continue;
            }
            assert_eq!(
                a, b,
                "contact at {local}, radius {radius}, {segments} segments"
            );
            // A particle that starts in the glass's wall or on its rim meets the mesh first on
            // both paths; where that puts it in a corner of the cavity, the two paths' later
            // rounds meet the corner's two facets with normals of different rounding, and the
            // mesh's own at a vertical edge flips with its inside test: micrometres apart.
            if g.cavity_face(local).is_none() {
                continue;
            }
            faced += 1;
            // The mesh's offset, as long as the start's distance from the nearest cavity plane,
            // is rounded by up to 10⁻⁷ m, which tilts its normal by as much over that length.
            let offset = g
                .nearest_facet(local)
                .2
                .abs()
                .min((local.y - thickness).abs());
            let tilt = 1e-4 + 1e-7 / offset;
            assert!(
                (xa - xb).length() <= 1e-6 + tilt * radius
                    && (va - vb).length() <= 1e-6 + tilt * v0.length(),
                "at {local}, radius {radius}, {segments} segments: {xa} {va} against the mesh's \
                 {xb} {vb}"
            );
        }
        assert!(
            skipped > 10_000 && faced > 3_000,
            "both shortcuts are taken with {segments} segments \
             ({skipped} skipped, {faced} on the cavity's faces)"
        );
    }
}
