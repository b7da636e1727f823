//! The `fluid` look (screen-space fluid rendering): the geometry of its surface measured on its
//! normals, its thickness measured on the water's colour, goldens, and its knobs' validation.

mod common;

use common::{TOLERANCE, assert_golden, block};
use glam::{Mat4, Vec3, Vec4};
use sph_core::boundary::{Collider, Shape, Side};
use sph_render::{
    Camera, ColliderMeshes, Colouring, FluidLook, FluidOutput, Frame, Gpu, Image, Renderer, SPRAY,
    Splats, WATER,
};

const W: u32 = 320;
const H: u32 = 240;
/// Particle spacing (m); the splats' radius is half of it, so neighbours touch.
const D: f32 = 0.01;
const R: f32 = 0.5 * D;

fn renderer() -> Renderer {
    let gpu = Gpu::new().expect("render tests need an adapter (CI installs lavapipe)");
    Renderer::new(&gpu, W, H).unwrap()
}

fn water_frame(camera: Camera, positions: &[Vec3], output: FluidOutput) -> Frame<'_> {
    let mut frame = Frame::new(camera);
    frame.splats = Some(Splats {
        positions,
        radius: R,
        colouring: Colouring::Uniform(WATER),
    });
    frame.fluid = Some(FluidLook {
        output,
        ..FluidLook::default()
    });
    frame
}

/// A camera looking at `target` from `eye`, with `up` for views straight down.
fn camera(eye: Vec3, target: Vec3, up: Vec3) -> Camera {
    Camera {
        up,
        ..Camera::look_at(eye, target)
    }
}

fn srgb_to_linear(v: u8) -> f32 {
    let s = f32::from(v) / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// The world normal a Normals image shows at pixel (x, y); None on the background.
fn normal_at(image: &Image, background: [u8; 3], x: u32, y: u32) -> Option<Vec3> {
    let i = 4 * (y * image.width + x) as usize;
    let p = &image.rgba[i..i + 3];
    if p == background {
        return None;
    }
    let c = Vec3::new(
        srgb_to_linear(p[0]),
        srgb_to_linear(p[1]),
        srgb_to_linear(p[2]),
    );
    Some((c * 2.0 - Vec3::ONE).normalize())
}

/// The world-space ray (origin, unit direction) through the centre of pixel (x, y).
fn pixel_ray(camera: &Camera, x: u32, y: u32) -> (Vec3, Vec3) {
    let proj = camera.projection(W as f32 / H as f32);
    let ndc_x = (x as f32 + 0.5) / W as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (y as f32 + 0.5) / H as f32 * 2.0;
    let view_dir = Vec3::new(ndc_x / proj.x_axis.x, ndc_y / proj.y_axis.y, -1.0);
    let to_world: Mat4 = camera.view().inverse();
    let dir = (to_world * Vec4::from((view_dir, 0.0))).truncate();
    (camera.eye, dir.normalize())
}

fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The `q`-quantile of `values` (sorted in place).
fn quantile(values: &mut [f32], q: f64) -> f32 {
    values.sort_by(f32::total_cmp);
    values[((values.len() - 1) as f64 * q).round() as usize]
}

/// A slab `n` × `n` spacings wide and 4 deep, its top spheres' tops at `top`, centred on
/// `centre` (x, z) and turned 30° about the vertical so that no row of the lattice lines up
/// with the view (a view along a row sees down its grooves, which a disordered fluid lacks).
fn slab(n: u32, top: f32, centre: (f32, f32)) -> Vec<Vec3> {
    let half = n as f32 * D / 2.0;
    let turn = glam::Quat::from_rotation_y(30f32.to_radians());
    block(
        Vec3::new(R - half, top - 3.0 * D - R, R - half),
        [n, 4, n],
        D,
    )
    .into_iter()
    .map(|p| turn * Vec3::new(p.x, 0.0, p.z) + Vec3::new(centre.0, p.y, centre.1))
    .collect()
}

/// Whether the world point `p` lies within the slab of [`slab`] (`n`, `centre`) inset by
/// `inset` metres from its sides.
fn within_slab(p: Vec3, n: u32, centre: (f32, f32), inset: f32) -> bool {
    let back = glam::Quat::from_rotation_y(-30f32.to_radians());
    let local = back * Vec3::new(p.x - centre.0, 0.0, p.z - centre.1);
    let half = n as f32 * D / 2.0 - inset;
    local.x.abs() < half && local.z.abs() < half
}

const BACKGROUND: [u8; 3] = [222, 228, 236];

/// The angles (degrees) between the normals a Normals image shows and `expected(pixel ray)`,
/// over the pixels where `expected` gives one and the image shows fluid.
fn normal_errors(
    image: &Image,
    cam: &Camera,
    expected: impl Fn(Vec3, Vec3) -> Option<Vec3>,
) -> Vec<f32> {
    let mut angles = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let (o, d) = pixel_ray(cam, x, y);
            if let (Some(want), Some(n)) = (expected(o, d), normal_at(image, BACKGROUND, x, y)) {
                angles.push(angle_deg(n, want));
            }
        }
    }
    angles
}

/// Median, 95th and 99th percentiles and largest of `angles`.
fn spread(angles: &mut [f32]) -> [f32; 4] {
    [0.5, 0.95, 0.99, 1.0].map(|q| quantile(angles, q))
}

/// Where the ray from `o` along `d` meets the horizontal plane at `height`, seen from above.
fn on_plane(o: Vec3, d: Vec3, height: f32) -> Option<Vec3> {
    (d.y < 0.0).then(|| o + d * ((height - o.y) / d.y))
}

/// Over the interior of a flat slab (3 spacings in from its sides), seen at 45° and at 58°, the
/// normals are within 5° of vertical. Measured: median 0.5°, largest 2.0° and 3.3°; with
/// a range of 4 radii instead of 8 some pixels kept their spheres' normals (up to 120° off),
/// and with one iteration instead of two the largest was 21°.
#[test]
fn a_flat_slab_has_vertical_normals_over_its_interior() {
    let mut r = renderer();
    let positions = slab(30, 0.0, (0.0, 0.0));
    for eye in [Vec3::new(0.0023, 0.35, 0.35), Vec3::new(0.0023, 0.4, 0.25)] {
        let cam = camera(eye, Vec3::ZERO, Vec3::Y);
        let image = r
            .render(&water_frame(cam, &positions, FluidOutput::Normals))
            .unwrap();
        let mut angles = normal_errors(&image, &cam, |o, d| {
            let hit = on_plane(o, d, 0.0)?;
            within_slab(hit, 30, (0.0, 0.0), 3.0 * D).then_some(Vec3::Y)
        });
        let count = angles.len();
        let [median, p95, p99, max] = spread(&mut angles);
        eprintln!(
            "slab from {eye}: {count} px, median {median:.2}°, p95 {p95:.2}°, p99 {p99:.2}°, \
             max {max:.2}°"
        );
        assert!(count > 15_000, "the slab fills the view ({count} pixels)");
        assert!(
            max <= 5.0,
            "from {eye}: normals within 5° of vertical, max {max:.2}°"
        );
    }
}

/// Where the ray from `o` along `d` first meets the sphere of `radius` about `centre`.
fn on_sphere(o: Vec3, d: Vec3, centre: Vec3, radius: f32) -> Option<Vec3> {
    let oc = o - centre;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - radius * radius);
    (disc >= 0.0).then(|| o + d * (-b - disc.sqrt()))
}

/// A ball of particles about `centre`: shells one spacing apart out to `radius`, each with its
/// points spread a spacing apart over it (a Fibonacci spiral). A lattice cut to a sphere would
/// be terraced, one spacing a step, which is not the sphere these tests measure against.
fn ball(centre: Vec3, radius: f32) -> Vec<Vec3> {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut out = vec![centre];
    let mut shell = radius;
    while shell > 0.5 * D {
        let n = (4.0 * std::f32::consts::PI * shell * shell / (D * D))
            .round()
            .max(1.0) as u32;
        for i in 0..n {
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let ring = (1.0 - y * y).sqrt();
            let (sin, cos) = (golden * i as f32).sin_cos();
            out.push(centre + Vec3::new(ring * cos, y, ring * sin) * shell);
        }
        shell -= D;
    }
    out
}

/// A ball of water (6 cm, 1,144 particles) has the sphere's normals, within 10° at 99 % of the
/// pixels where the sphere faces the camera within 60° (away from its silhouette, where the
/// filter has no room). Measured: median 2.6°, p99 8.3°; the largest, 21°, are single pixels
/// where a particle of the inner shell shows through the outer one.
#[test]
fn a_ball_of_water_has_the_spheres_normals_away_from_its_silhouette() {
    let mut r = renderer();
    let centre = Vec3::new(0.0, 0.05, 0.0);
    let positions = ball(centre, 0.06);
    let cam = camera(Vec3::new(0.0023, 0.15, 0.35), centre, Vec3::Y);
    let image = r
        .render(&water_frame(cam, &positions, FluidOutput::Normals))
        .unwrap();
    let mut angles = normal_errors(&image, &cam, |o, d| {
        let hit = on_sphere(o, d, centre, 0.06 + R)?;
        let n = (hit - centre).normalize();
        (n.dot(-d) > 0.5).then_some(n)
    });
    let count = angles.len();
    let [median, p95, p99, max] = spread(&mut angles);
    eprintln!("ball: {count} px, median {median:.2}°, p95 {p95:.2}°, p99 {p99:.2}°, max {max:.2}°");
    assert!(
        count > 5_000,
        "the ball fills its part of the view ({count} pixels)"
    );
    assert!(
        median <= 5.0 && p99 <= 10.0,
        "within 10° of the sphere's normal: median {median:.2}°, p99 {p99:.2}°"
    );
}

/// Two slabs 10 cm apart in height, the upper one's edge in front of the lower one: within 4
/// pixels of the upper one's silhouette the lower one's normals stay vertical (median 2.0°;
/// p95 11.7°, where the filter, taking samples in pairs, has less room), for the filter leaves
/// the upper slab's depths out of the lower one's; with the range test off they bleed in
/// (median 41°).
#[test]
fn two_slabs_at_different_depths_keep_a_sharp_edge() {
    let mut r = renderer();
    let (upper, lower) = ((-0.06, 0.0), (0.1, 0.0));
    let positions: Vec<Vec3> = slab(16, 0.0, upper)
        .into_iter()
        .chain(slab(16, -0.1, lower))
        .collect();
    let cam = camera(
        Vec3::new(-0.25, 0.35, 0.0023),
        Vec3::new(0.03, -0.05, 0.0),
        Vec3::Y,
    );
    let on_upper =
        |(o, d): (Vec3, Vec3)| on_plane(o, d, 0.0).is_some_and(|p| within_slab(p, 16, upper, 0.0));
    let covered: Vec<bool> = (0..W * H)
        .map(|i| on_upper(pixel_ray(&cam, i % W, i / W)))
        .collect();
    // The lower slab's interior within 4 pixels of the upper one's silhouette.
    let beside_upper = |x: u32, y: u32| {
        let near = |a: u32, k: i32, n: u32| a.checked_add_signed(k).filter(|&v| v < n);
        (-4..=4).any(|j| {
            (-4..=4).any(|i| {
                matches!((near(x, i, W), near(y, j, H)), (Some(u), Some(v)) if covered[(v * W + u) as usize])
            })
        })
    };
    let mut medians = Vec::new();
    for range in [8.0, 100.0] {
        let mut frame = water_frame(cam, &positions, FluidOutput::Normals);
        frame.fluid.as_mut().unwrap().filter_range = range;
        let image = r.render(&frame).unwrap();
        let mut angles = Vec::new();
        for y in 0..H {
            for x in 0..W {
                let (o, d) = pixel_ray(&cam, x, y);
                let lower_seen = !covered[(y * W + x) as usize]
                    && on_plane(o, d, -0.1).is_some_and(|p| within_slab(p, 16, lower, 2.0 * D));
                if let (true, true, Some(n)) = (
                    lower_seen,
                    beside_upper(x, y),
                    normal_at(&image, BACKGROUND, x, y),
                ) {
                    angles.push(angle_deg(n, Vec3::Y));
                }
            }
        }
        let count = angles.len();
        let [median, p95, _, max] = spread(&mut angles);
        eprintln!(
            "lower slab beside the upper one (range {range} radii): {count} px, median \
             {median:.2}°, p95 {p95:.2}°, max {max:.2}°"
        );
        assert!(count > 300, "the edge is in view ({count} pixels)");
        medians.push((median, p95));
    }
    let [(sharp, sharp_p95), (bled, _)] = [medians[0], medians[1]];
    assert!(
        sharp <= 3.0 && sharp_p95 <= 15.0,
        "beside the edge the lower slab stays flat: median {sharp:.2}°, p95 {sharp_p95:.2}°"
    );
    assert!(
        bled > 3.0 * sharp,
        "without the range test it bleeds: {bled:.2}° against {sharp:.2}°"
    );
}

/// A droplet five spacings above a slab, seen from above at 45°, is spray: it is drawn as a
/// sphere, pixel for pixel as the splats draw it alone (round, not smoothed flat or into the
/// surface), and the slab behind it stays flat up to its silhouette (not pulled toward it).
#[test]
fn an_isolated_droplet_is_drawn_round_and_apart() {
    let mut r = renderer();
    let drop = Vec3::new(0.0, 5.0 * D, 0.0);
    let mut positions = slab(30, 0.0, (0.0, 0.0));
    positions.push(drop);
    let cam = camera(Vec3::new(0.0023, 0.2, 0.2), Vec3::ZERO, Vec3::Y);
    let water = r
        .render(&water_frame(cam, &positions, FluidOutput::Water))
        .unwrap();
    let mut alone = Frame::new(cam);
    alone.splats = Some(Splats {
        positions: std::slice::from_ref(&drop),
        radius: R,
        colouring: Colouring::Uniform(SPRAY),
    });
    let sphere = r.render(&alone).unwrap();
    let background = &sphere.rgba[..4];
    let disc: Vec<usize> = (0..(W * H) as usize)
        .filter(|&i| &sphere.rgba[4 * i..4 * i + 4] != background)
        .collect();
    let differing = disc
        .iter()
        .filter(|&&i| sphere.rgba[4 * i..4 * i + 4] != water.rgba[4 * i..4 * i + 4])
        .count();
    assert!(disc.len() > 100, "the droplet covers {} pixels", disc.len());
    assert_eq!(
        differing,
        0,
        "{differing} of its {} pixels differ from a splat's",
        disc.len()
    );
    let normals = r
        .render(&water_frame(cam, &positions, FluidOutput::Normals))
        .unwrap();
    let mut flat = normal_errors(&normals, &cam, |o, d| {
        let beside = on_sphere(o, d, drop, 2.5 * R).is_some() && on_sphere(o, d, drop, R).is_none();
        beside.then_some(Vec3::Y)
    });
    let count = flat.len();
    let [_, p95, _, max] = spread(&mut flat);
    eprintln!(
        "droplet: {} px as a splat; slab around it: {count} px, p95 {p95:.2}°, max {max:.2}°",
        disc.len()
    );
    assert!(count > 100, "the slab shows around it ({count} pixels)");
    assert!(max <= 5.0, "the slab around it stays flat: max {max:.2}°");
}

/// Three columns of water 2, 8 and 4 cm deep along the view, seen head-on: the thickness the
/// look measures is each column's depth (within 10 %, over its face, the gaps between the
/// front spheres included as none), and against white the water's red is Beer–Lambert's
/// `exp(−18/m · thickness)` of that thickness, pixel by pixel (within 0.03 in linear
/// units: Fresnel adds 2 % of the sky), so deeper is darker.
#[test]
fn thickness_grows_with_the_depth_of_water_along_the_view() {
    let mut r = renderer();
    // The deepest in the middle, where the view runs straight down it; the others not so far
    // off axis that the view leaves them through their sides.
    let columns: Vec<(f32, u32)> = vec![(-0.1, 2), (0.0, 8), (0.1, 4)];
    let positions: Vec<Vec3> = columns
        .iter()
        .flat_map(|&(x, n)| {
            let corner = Vec3::new(x - 3.5 * D, -3.5 * D, -(n as f32 - 0.5) * D);
            block(corner, [8, 8, n], D)
        })
        .collect();
    let cam = camera(Vec3::new(0.0, 0.0, 0.35), Vec3::ZERO, Vec3::Y);
    // The pixels over the middle 3 × 3 spacings of the column at x0.
    let face = |x0: f32| {
        (0..W * H).filter(move |&i| {
            let (o, d) = pixel_ray(&cam, i % W, i / W);
            let at = o + d * (-o.z / d.z);
            (at.x - x0).abs() < 1.5 * D && at.y.abs() < 1.5 * D
        })
    };
    let linear = |image: &Image, i: u32| srgb_to_linear(image.rgba[4 * i as usize]);
    let mut frame = water_frame(cam, &positions, FluidOutput::Thickness);
    frame.background = [0, 0, 0];
    let thickness = r.render(&frame).unwrap();
    frame.fluid.as_mut().unwrap().output = FluidOutput::Water;
    frame.background = [255, 255, 255];
    let water = r.render(&frame).unwrap();
    let mut reds = Vec::new();
    for &(x0, n) in &columns {
        let depth = n as f32 * D;
        let pixels: Vec<u32> = face(x0).collect();
        let count = pixels.len() as f32;
        let mean = |f: &dyn Fn(u32) -> f32| pixels.iter().map(|&i| f(i)).sum::<f32>() / count;
        let measured = mean(&|i| linear(&thickness, i) / 10.0);
        let red = mean(&|i| linear(&water, i));
        let expected = mean(&|i| 0.98 * (-18.0 * linear(&thickness, i) / 10.0).exp() + 0.02);
        eprintln!(
            "column {n} deep: thickness {measured:.4} m over {count} px, red {red:.3} \
             (Beer–Lambert {expected:.3})"
        );
        reds.push((measured, depth, red, expected));
    }
    for &(measured, depth, red, expected) in &reds {
        assert!(
            (measured - depth).abs() <= 0.1 * depth,
            "thickness {measured} for {depth} m"
        );
        assert!(
            (red - expected).abs() <= 0.03,
            "red {red:.3} against {expected:.3}"
        );
    }
    reds.sort_by(|a, b| a.1.total_cmp(&b.1));
    let reds: Vec<f32> = reds.iter().map(|r| r.2).collect();
    assert!(
        reds.windows(2).all(|w| w[1] < w[0]),
        "deeper is darker: {reds:?}"
    );
}

/// Water in a glass on a table (a box container), seen from above the rim as the default scene
/// is: the glass's front wall in front of the water, its back wall and the table behind it.
fn glass_scene(r: &mut Renderer) -> (Vec<Vec3>, ColliderMeshes, Vec<Collider>, Camera) {
    let colliders = vec![
        Collider::new(
            Shape::Glass {
                radius: 0.04,
                height: 0.1,
                thickness: 0.004,
                segments: 48,
            },
            Vec3::ZERO,
            Side::Obstacle,
        ),
        Collider::tank(Vec3::new(-0.12, 0.0, -0.12), Vec3::new(0.12, 0.24, 0.12)),
    ];
    let meshes = ColliderMeshes::new(r, &colliders).unwrap();
    let spacing = 0.005;
    let water: Vec<Vec3> = block(Vec3::new(-0.035, 0.0065, -0.035), [15, 12, 15], spacing)
        .into_iter()
        .filter(|p| p.x * p.x + p.z * p.z < 0.033 * 0.033)
        .collect();
    let camera = Camera::look_at(Vec3::new(0.1, 0.17, 0.22), Vec3::new(0.0, 0.045, 0.0));
    (water, meshes, colliders, camera)
}

fn glass_frame<'a>(
    water: &'a [Vec3],
    meshes: &ColliderMeshes,
    colliders: &[Collider],
    camera: Camera,
) -> Frame<'a> {
    let mut frame = Frame::new(camera);
    frame.splats = Some(Splats {
        positions: water,
        radius: 0.0025,
        colouring: Colouring::Uniform(WATER),
    });
    frame.fluid = Some(FluidLook::default());
    let poses: Vec<_> = colliders.iter().map(Collider::pose).collect();
    frame.objects = meshes.objects(&poses).unwrap();
    frame
}

#[test]
fn water_matches_the_goldens() {
    let mut r = renderer();
    let slab_camera = camera(Vec3::new(0.0023, 0.35, 0.35), Vec3::ZERO, Vec3::Y);
    let slab = slab(30, 0.0, (0.0, 0.0));
    let image = r
        .render(&water_frame(slab_camera, &slab, FluidOutput::Water))
        .unwrap();
    assert_golden("fluid_slab", &image, &TOLERANCE);
    let centre = Vec3::new(0.0, 0.05, 0.0);
    let drop = ball(centre, 0.06);
    let ball_camera = camera(Vec3::new(0.0023, 0.15, 0.35), centre, Vec3::Y);
    let image = r
        .render(&water_frame(ball_camera, &drop, FluidOutput::Water))
        .unwrap();
    assert_golden("fluid_ball", &image, &TOLERANCE);
    let (water, meshes, colliders, camera) = glass_scene(&mut r);
    let image = r
        .render(&glass_frame(&water, &meshes, &colliders, camera))
        .unwrap();
    assert_golden("fluid_in_glass", &image, &TOLERANCE);
}

/// As for splats: leaving out the splats hidden behind nearer ones changes no pixel of water
/// (the depth needs only the nearest; the thickness takes every particle either way), nor does
/// drawing over the cached background, nor a scissor.
#[test]
fn culling_and_the_cached_background_change_no_pixel_of_water() {
    let mut r = renderer();
    let (water, meshes, colliders, camera) = glass_scene(&mut r);
    let frame = glass_frame(&water, &meshes, &colliders, camera);
    for scissor in [None, Some([40, 20, 200, 180])] {
        r.scissor = scissor;
        r.cache_background = false;
        r.cull_hidden = false;
        let reference = r.render(&frame).unwrap();
        r.cull_hidden = true;
        let culled = r.render(&frame).unwrap();
        r.cache_background = true;
        let cached: Vec<(Image, bool)> = (0..3)
            .map(|_| (r.render(&frame).unwrap(), r.drew_over_cache()))
            .collect();
        // Seen twice already (with the cache off), the frame fills the cache at once.
        let plans: Vec<bool> = cached.iter().map(|(_, c)| *c).collect();
        assert_eq!(plans, [true, true, true], "when the cache is used");
        for (name, image) in [("culled", &culled)]
            .into_iter()
            .chain(cached.iter().map(|(i, _)| ("cached", i)))
        {
            let differing = image
                .rgba
                .iter()
                .zip(&reference.rgba)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing, 0,
                "{name}, scissor {scissor:?}: {differing} bytes differ"
            );
        }
        let water_pixels = reference
            .rgba
            .chunks(4)
            .filter(|p| p[2] > p[0] + 20)
            .count();
        assert!(
            water_pixels > 2_000,
            "water shows ({water_pixels} bluish pixels)"
        );
    }
}

/// Every knob out of its range, or not finite, is refused with its name and range, and the
/// renderer draws the next good frame as before.
#[test]
fn bad_looks_are_refused_and_the_renderer_still_draws() {
    let mut r = renderer();
    let positions = slab(10, 0.0, (0.0, 0.0));
    let cam = camera(Vec3::new(0.0023, 0.2, 0.2), Vec3::ZERO, Vec3::Y);
    let good = r
        .render(&water_frame(cam, &positions, FluidOutput::Water))
        .unwrap();
    type Spoil = fn(&mut FluidLook);
    let bad: [(&str, Spoil); 10] = [
        ("filter_radius", |l| l.filter_radius = -1.0),
        ("filter_radius", |l| l.filter_radius = f32::NAN),
        ("filter_range", |l| l.filter_range = 0.1),
        ("iterations", |l| l.iterations = 9),
        ("thickness_scale", |l| l.thickness_scale = 0.0),
        ("thickness_scale", |l| l.thickness_scale = f32::INFINITY),
        ("absorption.g", |l| l.absorption[1] = -0.5),
        ("absorption.b", |l| l.absorption[2] = 1e5),
        ("refraction", |l| l.refraction = 11.0),
        ("spray_neighbours", |l| l.spray_neighbours = 65),
    ];
    for (name, spoil) in bad {
        let mut frame = water_frame(cam, &positions, FluidOutput::Water);
        spoil(frame.fluid.as_mut().unwrap());
        let message = r.render(&frame).unwrap_err().to_string();
        assert!(
            message.contains(name) && message.contains(".."),
            "{name}: {message}"
        );
    }
    let again = r
        .render(&water_frame(cam, &positions, FluidOutput::Water))
        .unwrap();
    assert_eq!(good.rgba, again.rgba, "the renderer draws as before");
}

/// The water covers exactly the pixels its spheres do, at 40° and at a 172° field of view,
/// reaching the image's sides (the passes work within the water's bounds on screen, which must
/// not cut it).
#[test]
fn the_water_covers_what_its_spheres_cover_even_at_a_wide_angle() {
    let mut r = renderer();
    let positions = slab(40, 0.0, (0.0, 0.0));
    for fov_y in [0.7f32, 3.0] {
        let cam = Camera {
            fov_y,
            ..camera(Vec3::new(0.0023, 0.04, 0.04), Vec3::ZERO, Vec3::Y)
        };
        let water = r
            .render(&water_frame(cam, &positions, FluidOutput::Normals))
            .unwrap();
        let mut spheres = Frame::new(cam);
        spheres.splats = Some(Splats {
            positions: &positions,
            radius: R,
            colouring: Colouring::Uniform(WATER),
        });
        let spheres = r.render(&spheres).unwrap();
        let covered = |image: &Image| -> Vec<bool> {
            image.rgba.chunks(4).map(|p| p[..3] != BACKGROUND).collect()
        };
        let (a, b) = (covered(&water), covered(&spheres));
        let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        let shown = b.iter().filter(|&&x| x).count();
        assert!(
            shown > 10_000,
            "fov {fov_y}: the slab fills the view ({shown} pixels)"
        );
        assert_eq!(
            differing, 0,
            "fov {fov_y}: {differing} pixels differ in coverage"
        );
    }
}
