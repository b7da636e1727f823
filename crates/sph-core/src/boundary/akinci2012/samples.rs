//! Sampling the colliders' surfaces and weighting each sample by the fluid volume it stands for.

use crate::boundary::{Collider, Side};
use crate::kernel::DensityKernel;
use crate::math::{Pose, Vec3};
use crate::neighbour::NeighbourGrid;
use glam::Mat3;
use std::collections::HashMap;

/// Samples closer than this fraction of the spacing to a kept one are dropped: the edge samples
/// of neighbouring triangles coincide, and lattice points next to an edge crowd it.
const MIN_GAP: f32 = 0.5;

/// The surface samples of every collider, in the colliders' own frames.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundarySamples {
    local: Vec<Vec3>,
    collider: Vec<u32>,
    /// `Ψ_b = ρ₀ / Σ_k W(x_b − x_k)` over the samples of the same collider (self included), kg:
    /// the mass of fluid the sample replaces (Akinci 2012, eq. 4 and 5).
    psi: Vec<f32>,
}

impl BoundarySamples {
    /// Samples every collider for a fluid of spacing `d` (m) and weights the samples for rest
    /// density `rho0`.
    pub fn new(
        colliders: &[Collider],
        d: f32,
        rho0: f32,
        kernel: &DensityKernel,
        h: f32,
    ) -> Result<Self, (usize, String)> {
        let mut samples = Self::default();
        let depth = wall_offset(kernel, d);
        for (c, collider) in colliders.iter().enumerate() {
            let round = (std::f32::consts::TAU * collider.shape.roundness_radius()
                / (SAMPLE_FRACTION * d))
                .ceil()
                .clamp(16.0, 1024.0) as u32;
            let (vertices, triangles) = collider.shape.surface_mesh(round).map_err(|e| (c, e))?;
            // Behind a thin wall's face lies its other face: the samples of both faces meet at
            // its middle rather than cross to the far side, where they would add density to the
            // fluid there twice over and push it off (a glass 1 d thick flung water over its
            // rim at 4 m/s).
            let depth = depth.min(0.5 * collider.shape.thickness());
            let behind = match collider.side {
                Side::Container => depth,
                Side::Obstacle => -depth,
            };
            let (vertices, triangles) = offset_surface(&vertices, &triangles, behind);
            let mut points = sample_surface(&vertices, &triangles, SAMPLE_FRACTION * d);
            if collider.shape.bounded_query() {
                keep_behind_surface(collider, depth, &mut points).map_err(|e| (c, e))?;
            }
            let psi = volumes(&points, kernel, h).map(|v| rho0 * v);
            samples.psi.extend(psi);
            samples
                .collider
                .extend(std::iter::repeat_n(c as u32, points.len()));
            samples.local.extend(points);
        }
        Ok(samples)
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.local.len()
    }

    /// `Ψ_b` of every sample, kg.
    pub fn psi(&self) -> &[f32] {
        &self.psi
    }

    /// The collider of every sample.
    pub fn colliders(&self) -> &[u32] {
        &self.collider
    }

    /// World positions (m) and velocities (m/s) of the samples with their colliders at `poses`
    /// moving at `velocities` (linear m/s, angular rad/s about the frame's origin).
    pub fn place(
        &self,
        poses: &[Pose],
        velocities: &[(Vec3, Vec3)],
        x: &mut Vec<Vec3>,
        v: &mut Vec<Vec3>,
    ) {
        x.clear();
        v.clear();
        for (local, &c) in self.local.iter().zip(&self.collider) {
            let (pose, (linear, angular)) = (poses[c as usize], velocities[c as usize]);
            let world = pose.transform_point(*local);
            x.push(world);
            v.push(linear + angular.cross(world - pose.translation));
        }
    }
}

/// Points on the triangles about `d` (m) apart and no closer than `MIN_GAP·d`. Pairs of
/// triangles that form a parallelogram (the faces of a box, the wall quads of a glass or a
/// cylinder) get a regular grid along its sides, each side split into the whole number of steps
/// nearest to `d`; every other triangle its edges at steps of at most `d`, then its interior on
/// a square lattice of `d` aligned with its longest edge.
pub fn sample_surface(vertices: &[Vec3], triangles: &[[u32; 3]], d: f32) -> Vec<Vec3> {
    let mut kept = Thinned::new(MIN_GAP * d);
    let (quads, single) = parallelograms(vertices, triangles);
    for [corner, a, b] in quads {
        let (u, v) = (a - corner, b - corner);
        // Rounded, not raised: the wall offset is calibrated for samples `d` apart, and a face a
        // little off a whole number of spacings is better sampled a little coarser than d
        // (at most 1.5 d on a face shorter than 2 d) than up to twice as fine.
        let nu = (u.length() / d).round().max(1.0) as u32;
        let nv = (v.length() / d).round().max(1.0) as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                kept.offer(corner + u * (i as f32 / nu as f32) + v * (j as f32 / nv as f32));
            }
        }
    }
    for t in &single {
        let [a, b, c] = t.map(|i| vertices[i as usize]);
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let n = ((q - p).length() / d).ceil().max(1.0) as u32;
            for k in 0..=n {
                kept.offer(p.lerp(q, k as f32 / n as f32));
            }
        }
    }
    for t in &single {
        let [a, b, c] = t.map(|i| vertices[i as usize]);
        sample_interior(a, b, c, d, &mut kept);
    }
    kept.points
}

/// Splits the triangles into parallelograms (a corner and its two neighbouring corners), found
/// as two triangles sharing their longest edge whose far corners mirror each other across it,
/// and the triangles left over.
fn parallelograms(vertices: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<[Vec3; 3]>, Vec<[u32; 3]>) {
    let longest = |t: &[u32; 3]| {
        let v = t.map(|i| vertices[i as usize]);
        let k = (0..3)
            .max_by(|&i, &j| {
                let len = |k: usize| (v[(k + 1) % 3] - v[k]).length_squared();
                len(i).total_cmp(&len(j))
            })
            .unwrap_or(0);
        let (a, b) = (t[k], t[(k + 1) % 3]);
        ((a.min(b), a.max(b)), t[(k + 2) % 3])
    };
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (n, t) in triangles.iter().enumerate() {
        by_edge.entry(longest(t).0).or_default().push(n);
    }
    let mut used = vec![false; triangles.len()];
    let mut quads = Vec::new();
    for (n, t) in triangles.iter().enumerate() {
        let (edge, far) = longest(t);
        let Some(&m) = by_edge[&edge].iter().find(|&&m| m != n && !used[m]) else {
            continue;
        };
        if used[n] {
            continue;
        }
        let other = longest(&triangles[m]).1;
        let [a, b, c, e] = [edge.0, edge.1, far, other].map(|i| vertices[i as usize]);
        let size = (b - a).length();
        if (a + b - c - e).length() <= 1e-4 * size {
            used[n] = true;
            used[m] = true;
            quads.push([c, a, b]);
        }
    }
    let single = triangles
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(t, _)| *t)
        .collect();
    (quads, single)
}

fn sample_interior(a: Vec3, b: Vec3, c: Vec3, d: f32, kept: &mut Thinned) {
    let mut corners = [a, b, c];
    let longest = (0..3)
        .max_by(|&i, &j| {
            let len = |k: usize| (corners[(k + 1) % 3] - corners[k]).length_squared();
            len(i).total_cmp(&len(j))
        })
        .unwrap_or(0);
    corners.rotate_left(longest);
    let [p0, p1, p2] = corners;
    let base = p1 - p0;
    let length = base.length();
    let normal = base.cross(p2 - p0);
    if length <= 0.0 || normal.length_squared() <= (1e-12 * length * length).powi(2) {
        return;
    }
    let u = base / length;
    let w = normal.normalize().cross(u);
    let (apex_u, height) = ((p2 - p0).dot(u), (p2 - p0).dot(w));
    let rows = (height / d).floor() as i64;
    for j in 1..=rows {
        let y = j as f32 * d;
        let t = y / height;
        let (lo, hi) = (t * apex_u, length + t * (apex_u - length));
        for i in (lo / d).ceil() as i64..=(hi / d).floor() as i64 {
            kept.offer(p0 + u * (i as f32 * d) + w * y);
        }
    }
}

/// Drops the samples of a mesh collider that are not at least 0.9 `depth` (m) behind its
/// surface, on the side away from the fluid: where a mesh is thinner than twice the depth, the
/// offset of one face reaches past the middle toward the other face, or through it.
fn keep_behind_surface(
    collider: &Collider,
    depth: f32,
    points: &mut Vec<Vec3>,
) -> Result<(), String> {
    let shape = collider.shape.to_parry()?;
    points.retain(|&p| {
        let projection = shape.project_local_point(p, false);
        let distance = (p - projection.point).length();
        let material = match collider.side {
            Side::Container => !projection.is_inside,
            Side::Obstacle => projection.is_inside,
        };
        material && distance >= 0.9 * depth
    });
    Ok(())
}

/// Boundary particles are sampled this fraction of the fluid's spacing apart. At the fluid's
/// own spacing the density a wall adds depends on how its samples line up with the fluid's
/// lattice: by 2.6 % of the wall's share for Wendland C2 at `h = 2d` (about 0.5 % of `ρ₀` next
/// to the wall, which at `k = 10⁶` stored as much energy as a resting tank's fall and threw the
/// block 4 cm up); at half the spacing by 0.09 %.
pub const SAMPLE_FRACTION: f32 = 0.5;

/// How far behind a flat wall (m) a layer of samples `SAMPLE_FRACTION·d` apart, weighted by
/// Akinci's `Ψ`, adds exactly the density that the missing half of a lattice of spacing `d` (m)
/// would to a particle at `d/2` from the wall: `S_b(s + d/2)/S_b(0) = Σ_{l≥1} S(l d) / Σ_l S(l d)`,
/// where `S(y)` (`S_b(y)`) is the kernel summed over a square lattice of spacing `d` (the
/// samples' spacing) in a plane `y` away. Found by bisection; `S_b` falls with distance, so the
/// root is unique.
pub fn wall_offset(kernel: &DensityKernel, d: f32) -> f32 {
    let h = kernel.support();
    let plane = |y: f32, spacing: f32| -> f64 {
        let n = (h / spacing).ceil() as i32;
        let mut sum = 0.0f64;
        for i in -n..=n {
            for k in -n..=n {
                let r2 = spacing * spacing * (i * i + k * k) as f32 + y * y;
                sum += kernel.value_r2(r2) as f64;
            }
        }
        sum
    };
    let n = (h / d).ceil() as i32;
    let layers: Vec<f64> = (0..=n).map(|l| plane(l as f32 * d, d)).collect();
    let total = layers[0] + 2.0 * layers[1..].iter().sum::<f64>();
    let missing = layers[1..].iter().sum::<f64>() / total;
    let db = SAMPLE_FRACTION * d;
    let own = plane(0.0, db);
    let (mut lo, mut hi) = (0.0f32, (h - 0.5 * d).max(0.0));
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if plane(mid + 0.5 * d, db) / own > missing {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The mesh with every face moved `distance` (m) along its outward normal (inward when
/// negative): vertices at equal positions are merged, then each moves by the least-squares
/// displacement `u` with `u·n_f = distance` for all its faces `f`, so the planes of a box move
/// exactly and a flat region moves along its normal.
pub(crate) fn offset_surface(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
    distance: f32,
) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut index = HashMap::new();
    let mut merged = Vec::new();
    let remap: Vec<u32> = vertices
        .iter()
        .map(|v| {
            *index
                .entry(v.to_array().map(f32::to_bits))
                .or_insert_with(|| {
                    merged.push(*v);
                    merged.len() as u32 - 1
                })
        })
        .collect();
    let triangles: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| t.map(|i| remap[i as usize]))
        .collect();
    let mut normal_sums = vec![Vec3::ZERO; merged.len()];
    let mut moments = vec![Mat3::ZERO; merged.len()];
    for t in &triangles {
        let [a, b, c] = t.map(|i| merged[i as usize]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        for &i in t {
            normal_sums[i as usize] += n;
            moments[i as usize] += Mat3::from_cols(n * n.x, n * n.y, n * n.z);
        }
    }
    let moved = merged
        .iter()
        .zip(normal_sums.iter().zip(&moments))
        .map(|(&v, (&sum, &m))| {
            let regular = m + Mat3::from_diagonal(Vec3::splat(
                1e-3 * m.x_axis.x.max(m.y_axis.y).max(m.z_axis.z).max(1e-6),
            ));
            let u = regular.inverse() * (sum * distance);
            if u.is_finite() { v + u } else { v }
        })
        .collect();
    (moved, triangles)
}

/// Points kept at least `gap` apart, first come first kept (so the result is deterministic).
struct Thinned {
    gap: f32,
    points: Vec<Vec3>,
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl Thinned {
    fn new(gap: f32) -> Self {
        Self {
            gap,
            points: Vec::new(),
            cells: HashMap::new(),
        }
    }

    fn offer(&mut self, p: Vec3) {
        let cell = (p / self.gap).floor().as_i64vec3().to_array();
        let gap2 = self.gap * self.gap;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let key = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    let crowded = self.cells.get(&key).is_some_and(|list| {
                        list.iter()
                            .any(|&k| (self.points[k as usize] - p).length_squared() < gap2)
                    });
                    if crowded {
                        return;
                    }
                }
            }
        }
        self.cells
            .entry(cell)
            .or_default()
            .push(self.points.len() as u32);
        self.points.push(p);
    }
}

/// `1 / Σ_k W(x_b − x_k)` for every point (m³), self included.
fn volumes(points: &[Vec3], kernel: &DensityKernel, h: f32) -> impl Iterator<Item = f32> {
    let mut grid = NeighbourGrid::new(h);
    grid.rebuild(points);
    let sorted: Vec<Vec3> = grid.order().iter().map(|&i| points[i as usize]).collect();
    let mut sums = vec![0.0f32; points.len()];
    for (k, &i) in grid.order().iter().enumerate() {
        let mut sum = 0.0;
        grid.for_each_neighbour(&sorted, sorted[k], |_, _, r2| sum += kernel.value_r2(r2));
        sums[i as usize] = sum;
    }
    sums.into_iter().map(|s| 1.0 / s)
}
