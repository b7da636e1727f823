//! Rendering on whatever adapter the machine has (lavapipe in CI): golden images, and the
//! properties of splats, colliders and errors that hold on any adapter.

mod common;

use common::{TOLERANCE, assert_golden, block};
use glam::Vec3;
use sph_core::boundary::{Collider, Shape, Side, glass_mesh};
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, ColourMap, Colouring, Frame, GifWriter, Gpu, Image, Renderer, Splats,
    TriangleMesh, ValueRange, WATER,
};

const W: u32 = 320;
const H: u32 = 200;
const D: f32 = 0.01;

fn renderer() -> Renderer {
    let gpu = Gpu::new().expect("render tests need an adapter (CI installs lavapipe)");
    eprintln!("drawing on {}", gpu.describe());
    Renderer::new(&gpu, W, H).unwrap()
}

fn tank_scene() -> Vec<Collider> {
    vec![
        Collider::tank(Vec3::ZERO, Vec3::new(0.4, 0.3, 0.2)),
        Collider::new(
            Shape::Ball { radius: 0.05 },
            Vec3::new(0.3, 0.05, 0.1),
            Side::Obstacle,
        ),
    ]
}

fn tank_camera() -> Camera {
    let aspect = W as f32 / H as f32;
    Camera::frame_bounds(
        Vec3::ZERO,
        Vec3::new(0.4, 0.3, 0.2),
        Vec3::new(-0.5, -0.6, -1.0),
        aspect,
    )
    .unwrap()
}

fn water_block() -> Vec<Vec3> {
    block(Vec3::splat(0.5 * D), [16, 12, 12], D)
}

#[test]
fn splats_in_a_tank_with_a_ball_match_the_golden() {
    let mut r = renderer();
    let colliders = tank_scene();
    let meshes = ColliderMeshes::new(&mut r, &colliders).unwrap();
    let positions = water_block();
    let mut frame = Frame::new(tank_camera());
    frame.splats = Some(Splats {
        positions: &positions,
        radius: 0.5 * D,
        colouring: Colouring::Uniform(WATER),
    });
    let poses: Vec<_> = colliders.iter().map(Collider::pose).collect();
    frame.objects = meshes.objects(&poses).unwrap();
    let image = r.render(&frame).unwrap();
    assert_golden("splats_in_tank", &image, &TOLERANCE);
}

#[test]
fn splats_coloured_by_a_value_match_the_golden() {
    let mut r = renderer();
    let positions = water_block();
    let heights: Vec<f32> = positions.iter().map(|p| p.y).collect();
    let mut frame = Frame::new(tank_camera());
    frame.splats = Some(Splats {
        positions: &positions,
        radius: 0.5 * D,
        colouring: Colouring::Mapped {
            values: &heights,
            range: ValueRange::Fixed(0.0, 0.12),
            map: ColourMap::Viridis,
        },
    });
    assert_golden("splats_viridis", &r.render(&frame).unwrap(), &TOLERANCE);
}

#[test]
fn a_surface_in_a_glass_matches_the_golden() {
    let mut r = renderer();
    let (vertices, indices) = glass_mesh(0.05, 0.12, 0.004, 48);
    let glass = Collider::new(
        Shape::TriMesh { vertices, indices },
        Vec3::ZERO,
        Side::Obstacle,
    );
    let meshes = ColliderMeshes::new(&mut r, std::slice::from_ref(&glass)).unwrap();
    let spacing = 0.004;
    let water: Vec<Vec3> = block(Vec3::new(-0.04, 0.006, -0.04), [21, 15, 21], spacing)
        .into_iter()
        .filter(|p| p.x * p.x + p.z * p.z < 0.04 * 0.04)
        .collect();
    let surface = reconstruct(&water, &SurfaceSettings::new(spacing)).unwrap();
    let aspect = W as f32 / H as f32;
    let camera = Camera::frame_bounds(
        Vec3::new(-0.05, 0.0, -0.05),
        Vec3::new(0.05, 0.12, 0.05),
        Vec3::new(0.0, -0.5, -1.0),
        aspect,
    )
    .unwrap();
    let mut frame = Frame::new(camera);
    frame.surface = Some(&surface);
    frame.objects = meshes.objects(&[glass.pose()]).unwrap();
    assert_golden("surface_in_glass", &r.render(&frame).unwrap(), &TOLERANCE);
}

/// Two interpenetrating spheres of one depth: where each one's surface is nearer, its colour
/// shows, whichever was drawn first. Splats with flat depth would let draw order decide.
#[test]
fn splats_intersect_by_their_true_depth() {
    let mut r = renderer();
    let radius = 0.05;
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO);
    let red = Vec3::new(-0.3 * radius, 0.0, 0.0);
    let blue = Vec3::new(0.3 * radius, 0.0, 0.0);
    let colours = [0.0, 1.0];
    for positions in [[red, blue], [blue, red]] {
        let values: Vec<f32> = if positions[0] == red {
            colours.to_vec()
        } else {
            vec![1.0, 0.0]
        };
        let mut frame = Frame::new(camera);
        frame.splats = Some(Splats {
            positions: &positions,
            radius,
            colouring: Colouring::Mapped {
                values: &values,
                range: ValueRange::Fixed(0.0, 1.0),
                map: ColourMap::Viridis,
            },
        });
        let image = r.render(&frame).unwrap();
        // Pixels at world x = ∓0.5 r: the sphere centred on that side is nearer there.
        let pixels_per_metre = H as f32 / (2.0 * (camera.fov_y * 0.5).tan());
        let left = (W as f32 / 2.0 - 0.5 * radius * pixels_per_metre) as u32;
        let right = (W as f32 / 2.0 + 0.5 * radius * pixels_per_metre) as u32;
        let (l, rt) = (
            image.pixel(left, H / 2).unwrap(),
            image.pixel(right, H / 2).unwrap(),
        );
        // Viridis runs from purple (value 0, red here) to yellow (value 1, blue here).
        assert!(l[2] > l[1], "left pixel {l:?} should be the purple sphere");
        assert!(
            rt[1] > rt[2],
            "right pixel {rt:?} should be the yellow sphere"
        );
    }
}

/// The culling must be invisible: a dense block seen whole, from so close that the near plane
/// cuts it, partly off screen, and so far that splats are a pixel or two.
#[test]
fn leaving_out_hidden_splats_changes_no_pixel() {
    let mut r = renderer();
    assert_eq!(
        r.cull_hidden,
        r.gpu().is_software(),
        "culling is on by default only on CPUs"
    );
    let positions = block(Vec3::splat(0.005), [30, 20, 20], D);
    let speed: Vec<f32> = positions.iter().map(|p| p.length()).collect();
    let centre = Vec3::new(0.15, 0.1, 0.1);
    let cameras = [
        ("whole", tank_camera()),
        (
            "near plane cuts it",
            Camera {
                near: 0.08,
                ..Camera::look_at(centre + Vec3::new(0.05, 0.04, 0.2), centre)
            },
        ),
        (
            "partly off screen",
            Camera::look_at(Vec3::new(0.35, 0.25, 0.45), Vec3::new(0.3, 0.15, 0.0)),
        ),
        (
            "splats of a pixel",
            Camera::look_at(centre + Vec3::new(1.5, 1.0, 4.0), centre),
        ),
    ];
    for (name, camera) in cameras {
        let mut frame = Frame::new(camera);
        frame.splats = Some(Splats {
            positions: &positions,
            radius: 0.5 * D,
            colouring: Colouring::Mapped {
                values: &speed,
                range: ValueRange::Data,
                map: ColourMap::Turbo,
            },
        });
        r.cull_hidden = true;
        let culled = r.render(&frame).unwrap();
        r.cull_hidden = false;
        let all = r.render(&frame).unwrap();
        let differing = culled
            .rgba
            .iter()
            .zip(&all.rgba)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differing, 0, "{name}: culling changed {differing} bytes");
        let drawn = all.rgba.chunks(4).filter(|p| *p != &all.rgba[..4]).count();
        assert!(drawn > 20, "{name}: only {drawn} pixels show fluid");
    }
}

/// The cached background must be invisible too: splats in and behind a glass and behind a ball
/// in a tank, then the ball moved, then a scissor, then a surface in the glass, each drawn three
/// times (whole, filling the cache, over it) by a renderer that caches and compared with one
/// that never does.
#[test]
fn drawing_over_the_cached_background_changes_no_pixel() {
    let mut cached = renderer();
    let mut whole = renderer();
    whole.cache_background = false;
    let (vertices, indices) = glass_mesh(0.05, 0.12, 0.004, 24);
    let mut colliders = tank_scene();
    colliders.push(Collider::new(
        Shape::TriMesh { vertices, indices },
        Vec3::new(0.15, 0.0, 0.1),
        Side::Obstacle,
    ));
    let meshes = [&mut cached, &mut whole].map(|r| ColliderMeshes::new(r, &colliders).unwrap());
    let water: Vec<Vec3> = block(Vec3::new(0.11, 0.005, 0.06), [8, 10, 8], D)
        .into_iter()
        .chain(block(Vec3::new(0.32, 0.02, 0.16), [4, 4, 4], D))
        .collect();
    let surface = reconstruct(&water, &SurfaceSettings::new(D)).unwrap();
    let mut poses: Vec<_> = colliders.iter().map(Collider::pose).collect();
    let mut cases = Vec::new();
    for (name, ball_x, scissor, with_surface) in [
        ("splats", 0.3, None, false),
        ("ball moved", 0.25, None, false),
        ("scissor", 0.25, Some([60, 10, 200, 150]), false),
        ("surface", 0.25, None, true),
    ] {
        poses[1].translation.x = ball_x;
        cases.push((name, poses.clone(), scissor, with_surface));
    }
    for (name, poses, scissor, with_surface) in cases {
        let mut images = Vec::new();
        for (r, meshes) in [&mut cached, &mut whole].into_iter().zip(&meshes) {
            let mut frame = Frame::new(tank_camera());
            if with_surface {
                frame.surface = Some(&surface);
            } else {
                frame.splats = Some(Splats {
                    positions: &water,
                    radius: 0.5 * D,
                    colouring: Colouring::Uniform(WATER),
                });
            }
            frame.objects = meshes.objects(&poses).unwrap();
            r.scissor = scissor;
            let drawn: Vec<(Image, bool)> = (0..3)
                .map(|_| (r.render(&frame).unwrap(), r.drew_over_cache()))
                .collect();
            images.push(drawn);
        }
        let [over, reference] = [&images[0], &images[1]];
        let plans: Vec<bool> = over.iter().map(|(_, c)| *c).collect();
        assert_eq!(plans, [false, true, true], "{name}: when the cache is used");
        assert!(reference.iter().all(|(_, c)| !c), "{name}: cache off");
        for (k, ((a, _), (b, _))) in over.iter().zip(reference).enumerate() {
            let differing = a.rgba.iter().zip(&b.rgba).filter(|(x, y)| x != y).count();
            assert_eq!(
                differing, 0,
                "{name}, frame {k}: the cache changed {differing} bytes"
            );
        }
    }
}

/// Rows of a 97-pixel image (388 bytes) are padded to 512 in the readback buffer: a sphere at
/// the centre must come back centred and round, not sheared.
#[test]
fn odd_widths_read_back_unsheared() {
    let gpu = Gpu::new().unwrap();
    let (w, h) = (97, 61);
    let mut r = Renderer::new(&gpu, w, h).unwrap();
    let mut frame = Frame::new(Camera::look_at(Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO));
    let centre = [Vec3::ZERO];
    frame.splats = Some(Splats {
        positions: &centre,
        radius: 0.1,
        colouring: Colouring::Uniform(WATER),
    });
    let image = r.render(&frame).unwrap();
    let background = image.pixel(0, 0).unwrap();
    let covered = |x: u32, y: u32| image.pixel(x, y).unwrap() != background;
    for y in 0..h {
        let row: Vec<u32> = (0..w).filter(|&x| covered(x, y)).collect();
        if let (Some(first), Some(last)) = (row.first(), row.last()) {
            assert!(
                (first + last).abs_diff(w - 1) <= 1,
                "row {y}: {first}..{last} is off centre"
            );
        }
    }
    let rows: Vec<u32> = (0..h).filter(|&y| covered(w / 2, y)).collect();
    let (top, bottom) = (rows[0], rows[rows.len() - 1]);
    assert!(
        (top + bottom).abs_diff(h - 1) <= 1,
        "column spans {top}..{bottom}"
    );
}

#[test]
fn bad_sizes_meshes_and_lights_are_refused() {
    let gpu = Gpu::new().unwrap();
    for (w, h) in [(0, 10), (10, 0), (1 << 20, 10)] {
        let err = Renderer::new(&gpu, w, h).err().unwrap().to_string();
        assert!(err.contains("each side must be in 1..="), "{w}x{h}: {err}");
    }
    let mut a = Renderer::new(&gpu, W, H).unwrap();
    let mut b = Renderer::new(&gpu, W, H).unwrap();
    let colliders = tank_scene();
    let meshes = ColliderMeshes::new(&mut a, &colliders).unwrap();
    let err = meshes
        .objects(&[colliders[0].pose()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("1 poses for 2 colliders"), "{err}");
    let poses: Vec<_> = colliders.iter().map(Collider::pose).collect();
    let mut frame = Frame::new(tank_camera());
    frame.objects = meshes.objects(&poses).unwrap();
    a.render(&frame).unwrap();
    let err = b.render(&frame).unwrap_err().to_string();
    assert!(err.contains("another renderer"), "{err}");
    b.light = Vec3::ZERO;
    let err = b
        .render(&Frame::new(tank_camera()))
        .unwrap_err()
        .to_string();
    assert!(err.contains("light"), "{err}");

    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = vec![Vec3::Z; 3];
    let bad = [
        TriangleMesh::new(p.clone(), n[..2].to_vec(), vec![[0, 1, 2]]),
        TriangleMesh::new(p.clone(), n.clone(), vec![[0, 1, 3]]),
        TriangleMesh::new(
            vec![Vec3::NAN, Vec3::X, Vec3::Y],
            n.clone(),
            vec![[0, 1, 2]],
        ),
        TriangleMesh::new(p.clone(), vec![Vec3::Z * 2.0; 3], vec![[0, 1, 2]]),
        TriangleMesh::flat(&p, &[[0, 1, 7]]),
    ];
    let expected = [
        "2 normals for 3 positions",
        "triangle 0",
        "position 0",
        "normal 0",
        "triangle 0",
    ];
    for (result, words) in bad.into_iter().zip(expected) {
        let err = result.unwrap_err().to_string();
        assert!(err.contains(words), "{err}");
    }
    assert!(TriangleMesh::new(p, n, vec![[0, 1, 2]]).is_ok());
}

#[test]
fn the_container_shows_its_far_walls_and_hides_none_of_the_fluid() {
    let mut r = renderer();
    let colliders = tank_scene();
    let meshes = ColliderMeshes::new(&mut r, &colliders[..1]).unwrap();
    let positions = water_block();
    let mut frame = Frame::new(tank_camera());
    frame.splats = Some(Splats {
        positions: &positions,
        radius: 0.5 * D,
        colouring: Colouring::Uniform([255, 0, 0]),
    });
    let bare = r.render(&frame).unwrap();
    frame.objects = meshes.objects(&[colliders[0].pose()]).unwrap();
    let in_tank = r.render(&frame).unwrap();
    let red = |img: &Image| {
        img.rgba
            .chunks(4)
            .filter(|p| p[0] > 100 && p[1] < 60)
            .count()
    };
    assert!(red(&bare) > 1000, "the fluid is not visible");
    assert_eq!(red(&bare), red(&in_tank), "the tank hides fluid");
    assert_ne!(bare.rgba, in_tank.rgba, "the tank is not drawn");
}

/// `draw_to` takes a plain image of the renderer's size and format and refuses every other
/// (wgpu would panic on them), drawing nothing.
#[test]
fn draw_to_refuses_targets_it_cannot_draw_into() {
    let mut r = renderer();
    let device = r.gpu().device().clone();
    let format = r.format();
    let texture = |width, layers, mips, samples, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width,
                height: H,
                depth_or_array_layers: layers,
            },
            mip_level_count: mips,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
    let frame = Frame::new(tank_camera());
    for (name, target) in [
        ("another size", texture(W + 1, 1, 1, 1, attachment)),
        ("two layers", texture(W, 2, 1, 1, attachment)),
        ("two mip levels", texture(W, 1, 2, 1, attachment)),
        ("four samples", texture(W, 1, 1, 4, attachment)),
        (
            "no attachment",
            texture(W, 1, 1, 1, wgpu::TextureUsages::COPY_DST),
        ),
    ] {
        let err = r.draw_to(&frame, &target).unwrap_err().to_string();
        assert!(err.contains("render attachment"), "{name}: {err}");
    }
    let good = texture(W, 1, 1, 1, attachment | wgpu::TextureUsages::COPY_DST);
    r.draw_to(&frame, &good).unwrap();
}

#[test]
fn bad_frames_are_refused_and_the_renderer_still_draws() {
    let mut r = renderer();
    let positions = water_block();
    let good = Frame {
        splats: Some(Splats {
            positions: &positions,
            radius: 0.5 * D,
            colouring: Colouring::Uniform(WATER),
        }),
        ..Frame::new(tank_camera())
    };
    let reference = r.render(&good).unwrap();
    let short = [1.0f32; 3];
    let bad_position = [Vec3::new(0.0, f32::NAN, 0.0)];
    let mut cases: Vec<(Frame<'_>, &str)> = Vec::new();
    let mut f = good.clone();
    f.splats.as_mut().unwrap().radius = 0.0;
    cases.push((f, "radius"));
    let mut f = good.clone();
    f.splats.as_mut().unwrap().colouring = Colouring::Mapped {
        values: &short,
        range: ValueRange::Data,
        map: ColourMap::Viridis,
    };
    cases.push((f, "3 values for 2304 particles"));
    let mut f = good.clone();
    f.splats.as_mut().unwrap().positions = &bad_position;
    cases.push((f, "position 0 is not finite"));
    let mut f = good.clone();
    f.camera.fov_y = 4.0;
    cases.push((f, "fov_y"));
    let mut f = good.clone();
    f.camera.target = f.camera.eye;
    cases.push((f, "eye and target"));
    for (frame, expected) in &cases {
        let err = r.render(frame).unwrap_err().to_string();
        assert!(err.contains(expected), "{err}");
    }
    assert_eq!(r.render(&good).unwrap().rgba, reference.rgba);
}

#[test]
fn no_adapter_is_an_error_that_says_what_to_install() {
    let err = Gpu::with_backends(wgpu::Backends::empty())
        .err()
        .expect("no backend, no adapter");
    let message = err.to_string();
    assert!(message.contains("mesa-vulkan-drivers"), "{message}");
}

#[test]
fn images_record_the_adapter_and_save_as_png_and_gif() {
    let mut r = renderer();
    let dir = std::env::temp_dir().join(format!("sph-render-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let positions = water_block();
    let gif_path = dir.join("run.gif");
    let mut gif = GifWriter::create(&gif_path, W, H, 10.0).unwrap();
    for step in 0..3 {
        let moved: Vec<Vec3> = positions
            .iter()
            .map(|p| *p + Vec3::X * 0.02 * step as f32)
            .collect();
        let mut frame = Frame::new(tank_camera());
        frame.splats = Some(Splats {
            positions: &moved,
            radius: 0.5 * D,
            colouring: Colouring::Uniform(WATER),
        });
        let image = r.render(&frame).unwrap();
        gif.push(&image).unwrap();
        if step == 0 {
            let adapter = &image
                .metadata
                .iter()
                .find(|(k, _)| k == "Adapter")
                .unwrap()
                .1;
            assert_eq!(adapter, &r.gpu().describe());
            let png = dir.join("frame.png");
            image.save_png(&png).unwrap();
            assert_eq!(Image::load_png(&png).unwrap().rgba, image.rgba);
        }
    }
    gif.finish().unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    let mut frames = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((u32::from(frame.width), u32::from(frame.height)), (W, H));
        frames += 1;
    }
    assert_eq!(frames, 3);
    let small = Image::new(8, 8, vec![0; 256]).unwrap();
    assert!(
        gif_from(&dir)
            .push(&small)
            .unwrap_err()
            .to_string()
            .contains("8x8")
    );
    let mut torn = small.clone();
    torn.rgba.pop();
    let err = torn
        .save_png(&dir.join("torn.png"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("it holds 255"), "{err}");
    for fps in [0.0, -1.0, f32::NAN, 500.0] {
        let err = GifWriter::create(&dir.join("x.gif"), W, H, fps)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("fps"), "{err}");
    }
    assert!(small.pixel(8, 0).is_none() && small.pixel(7, 7).is_some());
    std::fs::remove_dir_all(dir).unwrap();
}

fn gif_from(dir: &std::path::Path) -> GifWriter {
    GifWriter::create(&dir.join("other.gif"), W, H, 10.0).unwrap()
}
