//! Conservative occlusion culling of splats on the CPU.
//!
//! Software rasterisers (lavapipe, llvmpipe) cannot reject a fragment before shading it when the
//! shader writes its own depth, and a block of fluid is tens of particles deep, so most of a
//! frame's work would be spent on splats that end up hidden. Walking the particles front to back,
//! each one that is drawn marks the pixels its sphere covers completely with a depth that bounds
//! the sphere's surface there (a conservative software depth buffer); a later particle whose
//! nearest point lies behind that bound on every pixel it touches cannot pass the depth test
//! anywhere, and is left out. The picture is the same; only work is saved. Particles outside the
//! view are left out too.

use glam::{Mat4, Vec2, Vec3};

/// Tile side in pixels. Measured on lavapipe, 100k splats at 1080p: tiles of 1, 2 and 4 pixels
/// draw in 95, 111 and 241 ms (the coarser, the fewer splats are proven hidden).
const TILE: f32 = 1.0;
/// Pixels of margin on every bound, for rasterisation rules and rounding.
const MARGIN: f32 = 1.0;

/// Per-tile upper bounds on the view depth (metres) of what is already drawn.
pub(crate) struct Occlusion {
    width: f32,
    height: f32,
    tiles_x: usize,
    tiles_y: usize,
    depth: Vec<f32>,
}

/// Where one sphere falls on screen.
struct Footprint {
    /// Bounding rectangle of its silhouette, pixels.
    min: Vec2,
    max: Vec2,
    /// Projected centre and the radius of the projected central disc, pixels.
    centre: Vec2,
    inner: f32,
    /// View depth of its centre, metres.
    depth: f32,
}

impl Occlusion {
    pub(crate) fn new(width: u32, height: u32) -> Self {
        let tiles_x = (width as f32 / TILE).ceil() as usize;
        let tiles_y = (height as f32 / TILE).ceil() as usize;
        Self {
            width: width as f32,
            height: height as f32,
            tiles_x,
            tiles_y,
            depth: vec![f32::INFINITY; tiles_x * tiles_y],
        }
    }

    /// The indices of `front_to_back` (particle indices sorted by increasing view depth) that
    /// may be visible: spheres of `radius` at `positions`, seen through `view` and `proj`.
    pub(crate) fn visible(
        &mut self,
        front_to_back: &[u32],
        positions: &[Vec3],
        radius: f32,
        view: Mat4,
        proj: Mat4,
        near: f32,
    ) -> Vec<u32> {
        self.depth.fill(f32::INFINITY);
        let mut kept = Vec::with_capacity(front_to_back.len());
        for &i in front_to_back {
            let c = view.transform_point3(positions[i as usize]);
            match self.footprint(c, radius, proj, near) {
                None => kept.push(i),
                Some(f) if self.off_screen(&f) || self.hidden(&f, radius) => {}
                Some(f) => {
                    self.cover(&f);
                    kept.push(i);
                }
            }
        }
        kept
    }

    /// None for a sphere too close to the eye to bound simply (it is drawn, never culled).
    fn footprint(&self, c: Vec3, r: f32, proj: Mat4, near: f32) -> Option<Footprint> {
        let depth = -c.z;
        if depth - r <= near.max(r * 1e-3) {
            return None;
        }
        let (sx0, sx1) = tangent_slopes(c.x, depth, r);
        let (sy0, sy1) = tangent_slopes(c.y, depth, r);
        let (px, py) = (proj.x_axis.x, proj.y_axis.y);
        let to_x = |slope: f32| (0.5 + 0.5 * px * slope) * self.width;
        let to_y = |slope: f32| (0.5 - 0.5 * py * slope) * self.height;
        let f = Footprint {
            min: Vec2::new(to_x(sx0), to_y(sy1)) - MARGIN,
            max: Vec2::new(to_x(sx1), to_y(sy0)) + MARGIN,
            centre: Vec2::new(to_x(c.x / depth), to_y(c.y / depth)),
            inner: 0.5 * px * self.width * r / depth - MARGIN,
            depth,
        };
        // Overflow at absurd distances: draw it rather than trust the bounds.
        let finite = f.min.is_finite() && f.max.is_finite() && f.centre.is_finite();
        (finite && f.inner.is_finite()).then_some(f)
    }

    fn off_screen(&self, f: &Footprint) -> bool {
        f.max.x < 0.0 || f.max.y < 0.0 || f.min.x > self.width || f.min.y > self.height
    }

    fn tile_range(&self, min: Vec2, max: Vec2) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let clamp = |v: f32, n: usize| ((v / TILE).floor().max(0.0) as usize).min(n);
        let x = clamp(min.x, self.tiles_x)..clamp(max.x, self.tiles_x - 1) + 1;
        let y = clamp(min.y, self.tiles_y)..clamp(max.y, self.tiles_y - 1) + 1;
        (x, y)
    }

    /// Whether every tile the sphere touches already holds something nearer than its nearest
    /// point.
    fn hidden(&self, f: &Footprint, r: f32) -> bool {
        let nearest = f.depth - r;
        let (xs, ys) = self.tile_range(f.min, f.max);
        ys.into_iter().all(|ty| {
            let row = &self.depth[ty * self.tiles_x..][xs.clone()];
            row.iter().all(|&d| d < nearest)
        })
    }

    /// Marks the tiles inside the projected central disc: the sphere's surface in front of that
    /// disc is no deeper than its centre. Row by row, the tiles wholly inside are a span
    /// `|x − cx| + 1 ≤ w` around the centre, `w` the disc's half-width at the row's edge
    /// farther from the centre.
    fn cover(&mut self, f: &Footprint) {
        if f.inner <= TILE {
            return;
        }
        let (_, ys) = self.tile_range(f.centre - f.inner, f.centre + f.inner);
        let r2 = f.inner * f.inner;
        for ty in ys {
            let (y0, y1) = (
                ty as f32 * TILE - f.centre.y,
                (ty + 1) as f32 * TILE - f.centre.y,
            );
            let dy = y0.abs().max(y1.abs());
            if dy * dy > r2 {
                continue;
            }
            let w = (r2 - dy * dy).sqrt();
            let first = ((f.centre.x - w) / TILE).ceil().max(0.0);
            let last = ((f.centre.x + w) / TILE - 1.0).floor();
            if last < first {
                continue;
            }
            let (first, last) = (first as usize, (last as usize).min(self.tiles_x - 1));
            if first > last {
                continue;
            }
            let row = &mut self.depth[ty * self.tiles_x..][first..=last];
            row.iter_mut().for_each(|d| *d = d.min(f.depth));
        }
    }
}

/// Slopes (lateral / depth) of the two lines through the eye tangent to a circle of radius `r`
/// at lateral offset `a` and depth `b > r` (as in splat.wgsl).
fn tangent_slopes(a: f32, b: f32, r: f32) -> (f32, f32) {
    let k = b * b - r * r;
    let s = r * (a * a + k).sqrt();
    ((a * b - s) / k, (a * b + s) / k)
}
