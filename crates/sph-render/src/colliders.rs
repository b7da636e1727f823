//! Colliders of a scene as triangle meshes, and how each is drawn by default.

use crate::camera::Camera;
use crate::error::{Result, invalid};
use crate::pipelines::mesh::MeshStyle;
use crate::renderer::{MeshId, Object, Renderer};
use crate::trimesh::TriangleMesh;
use glam::Vec3;
use parry3d::shape::Ball;
use sph_core::boundary::{Collider, Shape, Side};
use sph_core::{Pose, Scene, Simulation};

/// Subdivisions of round shapes: enough that a ball reads as round at 1080p.
const ROUND: u32 = 48;

/// The collider's surface in its own frame (flat-shaded, except balls which get exact normals).
pub fn collider_mesh(shape: &Shape) -> Result<TriangleMesh> {
    if let Shape::Ball { radius } = shape {
        return ball(*radius);
    }
    let (positions, triangles) = shape
        .surface_mesh(ROUND)
        .map_err(|e| invalid(format!("collider shape: {e}")))?;
    TriangleMesh::flat(&positions, &triangles)
}

fn ball(radius: f32) -> Result<TriangleMesh> {
    let (positions, indices) = Ball::new(radius).to_trimesh(ROUND, ROUND / 2);
    let normals = positions.iter().map(|p| p.normalize_or(Vec3::Y)).collect();
    TriangleMesh::new(positions, normals, indices)
}

/// How a collider is drawn unless the caller says otherwise: containers show their far walls,
/// triangle-mesh obstacles are glass (the scenes' glasses are meshes; change the object's style
/// for an opaque mesh), other obstacles are solid.
pub fn default_style(collider: &Collider) -> MeshStyle {
    match (collider.side, &collider.shape) {
        (Side::Container, _) => MeshStyle::Container,
        (Side::Obstacle, Shape::TriMesh { .. } | Shape::Glass { .. }) => MeshStyle::Glass,
        (Side::Obstacle, _) => MeshStyle::Opaque,
    }
}

/// Default colours (sRGB and opacity) per style.
pub fn default_colour(style: MeshStyle) -> [u8; 4] {
    match style {
        MeshStyle::Opaque => [170, 160, 150, 255],
        MeshStyle::Container => [200, 200, 205, 255],
        MeshStyle::Glass => [215, 235, 245, 50],
    }
}

/// A scene's colliders uploaded to a renderer once, placed at their current poses each frame.
pub struct ColliderMeshes {
    entries: Vec<(MeshId, MeshStyle, [u8; 4])>,
}

impl ColliderMeshes {
    /// Uploads every collider's mesh, each with its default style and colour.
    pub fn new(renderer: &mut Renderer, colliders: &[Collider]) -> Result<Self> {
        let meshes = colliders
            .iter()
            .map(|c| collider_mesh(&c.shape))
            .collect::<Result<Vec<_>>>()?;
        let mut entries = Vec::with_capacity(colliders.len());
        for (c, mesh) in colliders.iter().zip(&meshes) {
            let style = default_style(c);
            entries.push((renderer.add_mesh(mesh)?, style, default_colour(style)));
        }
        Ok(Self { entries })
    }

    /// The colliders as frame objects at `poses`, one per collider in scene order.
    pub fn objects(&self, poses: &[Pose]) -> Result<Vec<Object>> {
        if poses.len() != self.entries.len() {
            return Err(invalid(format!(
                "colliders: {} poses for {} colliders; give one per collider",
                poses.len(),
                self.entries.len()
            )));
        }
        Ok(self
            .entries
            .iter()
            .zip(poses)
            .map(|(&(mesh, style, colour), pose)| Object {
                mesh,
                pose: pose.to_mat4(),
                colour,
                style,
            })
            .collect())
    }

    /// The colliders of `simulation` where they are now (it must be the scene they came from).
    pub fn objects_of(&self, simulation: &Simulation) -> Result<Vec<Object>> {
        let poses = (0..simulation.collider_count())
            .map(|i| simulation.collider_pose(i))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| invalid(format!("colliders: {e}")))?;
        self.objects(&poses)
    }
}

/// The world-space box (metres) around every collider at its scene pose; None without
/// colliders. Cameras frame it by default.
pub fn collider_bounds(colliders: &[Collider]) -> Result<Option<(Vec3, Vec3)>> {
    let mut bounds: Option<(Vec3, Vec3)> = None;
    for c in colliders {
        let pose = c.pose().to_mat4();
        for p in collider_mesh(&c.shape)?.positions() {
            let w = pose.transform_point3(*p);
            bounds = Some(bounds.map_or((w, w), |(lo, hi)| (lo.min(w), hi.max(w))));
        }
    }
    Ok(bounds)
}

/// A camera framing `colliders` (or, without colliders, the particles at `positions`) from
/// above and in front, for an image of aspect width / height.
pub fn scene_camera(colliders: &[Collider], positions: &[Vec3], aspect: f32) -> Result<Camera> {
    let particles = positions.iter().fold(None, |b: Option<(Vec3, Vec3)>, &p| {
        Some(b.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))))
    });
    let (lo, hi) = collider_bounds(colliders)?
        .or(particles)
        .unwrap_or((Vec3::splat(-0.5), Vec3::splat(0.5)));
    Camera::frame_bounds(lo, hi, Vec3::new(0.35, -0.45, -1.0), aspect)
}

/// One camera for a whole run or view, so that the picture does not jump: it frames the obstacles,
/// the fluid and the nozzles when there are obstacles (a glass on a table), else the containers.
pub fn fixed_camera(scene: &Scene, positions: &[Vec3], aspect: f32) -> Result<Camera> {
    let obstacles: Vec<Collider> = scene
        .colliders
        .iter()
        .filter(|c| c.side == Side::Obstacle)
        .cloned()
        .collect();
    if obstacles.is_empty() {
        return scene_camera(&scene.colliders, positions, aspect);
    }
    let mut points: Vec<Vec3> = positions.to_vec();
    points.extend(scene.emitters.iter().map(|e| e.origin));
    if let Some((lo, hi)) = collider_bounds(&obstacles)? {
        points.extend([lo, hi]);
    }
    scene_camera(&[], &points, aspect)
}
