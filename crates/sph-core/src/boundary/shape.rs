//! Collider shapes as a scene describes them, and their parry counterparts.

use crate::math::Vec3;
use crate::problems::Problems;
use parry3d::shape::{
    Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, SharedShape, TriMeshFlags,
};
use serde::{Deserialize, Serialize};

/// A collider's geometry in its own frame (metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A box with the given half extents.
    Cuboid {
        /// Half the box's size along x, y and z.
        half_extents: Vec3,
    },
    /// A sphere.
    Ball {
        /// Its radius.
        radius: f32,
    },
    /// A capsule along the y axis.
    Capsule {
        /// Half the length of its axis segment.
        half_height: f32,
        /// Its radius.
        radius: f32,
    },
    /// A cylinder along the y axis.
    Cylinder {
        /// Half its height.
        half_height: f32,
        /// Its radius.
        radius: f32,
    },
    /// The convex hull of a point cloud.
    ConvexHull {
        /// The points, at least four and not coplanar.
        points: Vec<Vec3>,
    },
    /// A drinking glass (the mesh of [`glass_mesh`]) standing on its frame's origin, axis
    /// along y.
    Glass {
        /// Outer radius in metres.
        radius: f32,
        /// Height in metres.
        height: f32,
        /// Thickness of the wall and the base in metres, less than the radius and the height.
        thickness: f32,
        /// Segments around the circle, 3 to 1024 (default 48).
        #[serde(default = "default_segments", deserialize_with = "segments")]
        segments: u32,
    },
    /// A closed triangle mesh with outward-facing (counter-clockwise) triangles.
    TriMesh {
        /// Vertex positions.
        vertices: Vec<Vec3>,
        /// Triangles as triples of vertex indices.
        indices: Vec<[u32; 3]>,
    },
}

impl Shape {
    pub(crate) fn validate(&self, field: &str, p: &mut Problems) {
        match self {
            Self::Cuboid { half_extents } => {
                for (axis, v) in ["x", "y", "z"].iter().zip(half_extents.to_array()) {
                    p.positive(&format!("{field}.half_extents.{axis}"), v);
                }
            }
            Self::Ball { radius } => p.positive(&format!("{field}.radius"), *radius),
            Self::Capsule {
                half_height,
                radius,
            }
            | Self::Cylinder {
                half_height,
                radius,
            } => {
                p.positive(&format!("{field}.half_height"), *half_height);
                p.positive(&format!("{field}.radius"), *radius);
            }
            Self::ConvexHull { points } => {
                for (i, v) in points.iter().enumerate() {
                    p.finite_vec(&format!("{field}.points[{i}]"), *v);
                }
                if points.len() < 4 {
                    p.push(format!("{field}.points"), "needs at least 4 points");
                }
            }
            Self::Glass {
                radius,
                height,
                thickness,
                segments,
            } => {
                p.positive(&format!("{field}.radius"), *radius);
                p.positive(&format!("{field}.height"), *height);
                p.positive(&format!("{field}.thickness"), *thickness);
                if *thickness >= radius.min(*height) {
                    p.push(
                        format!("{field}.thickness"),
                        format!("must be less than the radius {radius} and the height {height}"),
                    );
                }
                if !(3..=1024).contains(segments) {
                    p.push(
                        format!("{field}.segments"),
                        format!("must be in 3..=1024, got {segments}"),
                    );
                }
            }
            Self::TriMesh { vertices, indices } => {
                for (i, v) in vertices.iter().enumerate() {
                    p.finite_vec(&format!("{field}.vertices[{i}]"), *v);
                }
                if indices.is_empty() {
                    p.push(format!("{field}.indices"), "needs at least one triangle");
                }
                let n = vertices.len() as u32;
                if let Some(i) = indices.iter().position(|t| t.iter().any(|&v| v >= n)) {
                    p.push(
                        format!("{field}.indices[{i}]"),
                        format!("vertex index out of range: there are {n} vertices"),
                    );
                }
            }
        }
    }

    /// The parry shape; fails with a message for a degenerate hull or mesh.
    pub(crate) fn to_parry(&self) -> Result<SharedShape, String> {
        Ok(match self {
            Self::Cuboid { half_extents: e } => SharedShape::cuboid(e.x, e.y, e.z),
            Self::Ball { radius } => SharedShape::ball(*radius),
            Self::Capsule {
                half_height,
                radius,
            } => SharedShape::capsule_y(*half_height, *radius),
            Self::Cylinder {
                half_height,
                radius,
            } => SharedShape::cylinder(*half_height, *radius),
            Self::ConvexHull { points } => SharedShape::convex_hull(points)
                .filter(|hull| hull.mass_properties(1.0).mass() > 0.0)
                .ok_or(
                    "the points are degenerate (coplanar or coincident): the hull has no volume",
                )?,
            Self::Glass {
                radius,
                height,
                thickness,
                segments,
            } => {
                let (vertices, indices) = glass_mesh(*radius, *height, *thickness, *segments);
                SharedShape::trimesh_with_flags(vertices, indices, TriMeshFlags::ORIENTED)
                    .map_err(|e| format!("not a valid glass: {e}"))?
            }
            Self::TriMesh { vertices, indices } => SharedShape::trimesh_with_flags(
                vertices.clone(),
                indices.clone(),
                TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES,
            )
            .map_err(|e| format!("not a valid triangle mesh: {e}"))?,
        })
    }

    /// The surface as a triangle mesh in the shape's own frame, round shapes split into
    /// `round` segments (at least 3); fails for a degenerate convex hull.
    pub fn surface_mesh(&self, round: u32) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), String> {
        let round = round.max(3);
        Ok(match self {
            Self::Cuboid { half_extents } => Cuboid::new(*half_extents).to_trimesh(),
            Self::Ball { radius } => Ball::new(*radius).to_trimesh(round, round.div_ceil(2)),
            Self::Capsule {
                half_height,
                radius,
            } => Capsule::new_y(*half_height, *radius).to_trimesh(round, round.div_ceil(2)),
            Self::Cylinder {
                half_height,
                radius,
            } => Cylinder::new(*half_height, *radius).to_trimesh(round),
            Self::ConvexHull { points } => ConvexPolyhedron::from_convex_hull(points)
                .ok_or("the points are degenerate (coplanar or coincident)")?
                .to_trimesh(),
            Self::Glass {
                radius,
                height,
                thickness,
                segments,
            } => glass_mesh(*radius, *height, *thickness, *segments),
            Self::TriMesh { vertices, indices } => (vertices.clone(), indices.clone()),
        })
    }

    /// The surface area in m² (a mesh's or hull's from its triangles), for the count of the
    /// boundary particles it will take before they are sampled.
    pub(crate) fn area(&self) -> f32 {
        use std::f32::consts::PI;
        match self {
            Self::Cuboid { half_extents: e } => 8.0 * (e.x * e.y + e.y * e.z + e.z * e.x),
            Self::Ball { radius } => 4.0 * PI * radius * radius,
            Self::Capsule {
                half_height,
                radius,
            } => 4.0 * PI * radius * radius + 4.0 * PI * radius * half_height,
            Self::Cylinder {
                half_height,
                radius,
            } => 2.0 * PI * radius * radius + 4.0 * PI * radius * half_height,
            Self::Glass {
                radius,
                height,
                thickness,
                ..
            } => {
                let inner = radius - thickness;
                2.0 * PI * (radius * height + inner * (height - thickness))
                    + PI * (radius * radius + inner * inner)
                    + PI * (radius * radius - inner * inner)
            }
            Self::ConvexHull { .. } | Self::TriMesh { .. } => self
                .surface_mesh(3)
                .map(|(v, t)| {
                    t.iter()
                        .map(|&[a, b, c]| {
                            let [a, b, c] = [a, b, c].map(|i| v[i as usize]);
                            0.5 * (b - a).cross(c - a).length()
                        })
                        .sum()
                })
                .unwrap_or(0.0),
        }
    }

    /// The largest distance (m) of a point of the shape from its frame's origin.
    pub(crate) fn reach(&self) -> f32 {
        match self {
            Self::Cuboid { half_extents } => half_extents.length(),
            Self::Ball { radius } => *radius,
            Self::Capsule {
                half_height,
                radius,
            }
            | Self::Cylinder {
                half_height,
                radius,
            } => half_height + radius,
            Self::Glass { radius, height, .. } => radius.hypot(*height),
            Self::ConvexHull { points: v } | Self::TriMesh { vertices: v, .. } => {
                v.iter().map(|p| p.length()).fold(0.0, f32::max)
            }
        }
    }

    /// The smallest extent through the shape's material (m): a glass's wall, a box's smallest
    /// side, a ball's diameter; infinite for a mesh or hull, whose thickness is not known.
    pub(crate) fn thickness(&self) -> f32 {
        match self {
            Self::Cuboid { half_extents } => 2.0 * half_extents.min_element(),
            Self::Ball { radius } | Self::Capsule { radius, .. } => 2.0 * radius,
            Self::Cylinder {
                half_height,
                radius,
            } => 2.0 * half_height.min(*radius),
            Self::Glass { thickness, .. } => *thickness,
            Self::ConvexHull { .. } | Self::TriMesh { .. } => f32::INFINITY,
        }
    }

    /// The largest radius of a round shape (m), 0 for the others: how finely to split it.
    pub(crate) fn roundness_radius(&self) -> f32 {
        match self {
            Self::Ball { radius }
            | Self::Capsule { radius, .. }
            | Self::Cylinder { radius, .. } => *radius,
            _ => 0.0,
        }
    }

    /// Whether projections should be bounded by a search distance (meshes: the unbounded query
    /// costs ten times more and a particle never moves more than `h` per step).
    pub(crate) fn bounded_query(&self) -> bool {
        matches!(self, Self::TriMesh { .. } | Self::Glass { .. })
    }
}

fn default_segments() -> u32 {
    48
}

fn segments<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    crate::problems::whole_number(d, "shape.segments")
}

/// A drinking glass as a closed, outward-oriented triangle mesh, standing on `y = 0` with its
/// axis along y: outer radius `radius`, height `height`, walls and base `thickness` thick
/// (metres), the circle split into `segments` (at least 3).
pub fn glass_mesh(
    radius: f32,
    height: f32,
    thickness: f32,
    segments: u32,
) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let segments = segments.max(3);
    let inner = radius - thickness;
    // The profile from the outer base centre round the lip to the inner floor centre.
    let profile = [
        (0.0, 0.0),
        (radius, 0.0),
        (radius, height),
        (inner, height),
        (inner, thickness),
        (0.0, thickness),
    ];
    let mut vertices = Vec::new();
    for s in 0..segments {
        let angle = std::f32::consts::TAU * s as f32 / segments as f32;
        let (sin, cos) = angle.sin_cos();
        for &(r, y) in &profile[1..5] {
            vertices.push(Vec3::new(r * cos, y, r * sin));
        }
    }
    let bottom = vertices.len() as u32;
    vertices.push(Vec3::new(profile[0].0, profile[0].1, 0.0));
    let floor = bottom + 1;
    vertices.push(Vec3::new(profile[5].0, profile[5].1, 0.0));
    let ring = |s: u32, k: u32| (s % segments) * 4 + k;
    let mut indices = Vec::new();
    for s in 0..segments {
        let t = s + 1;
        indices.push([bottom, ring(s, 0), ring(t, 0)]);
        for k in 0..3 {
            indices.push([ring(s, k), ring(s, k + 1), ring(t, k + 1)]);
            indices.push([ring(s, k), ring(t, k + 1), ring(t, k)]);
        }
        indices.push([floor, ring(t, 3), ring(s, 3)]);
    }
    (vertices, indices)
}
