//! Marching-cubes surfaces: closed, the right size and shape, exported faithfully.

use glam::Vec3;
use sph_render::TriangleMesh;
use sph_render::surface::{SurfaceSettings, reconstruct};

const D: f32 = 0.01;

fn lattice(n: [i32; 3], keep: impl Fn(Vec3) -> bool) -> Vec<Vec3> {
    let mut out = Vec::new();
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let p = Vec3::new(i as f32, j as f32, k as f32) * D;
                if keep(p) {
                    out.push(p);
                }
            }
        }
    }
    out
}

fn ball(radius: f32) -> Vec<Vec3> {
    let n = (2.0 * radius / D) as i32 + 1;
    let c = Vec3::splat(n as f32 * 0.5 * D);
    lattice([n; 3], |p| p.distance(c) <= radius)
}

fn assert_near(what: &str, actual: f64, expected: f64, rel: f64) {
    let err = (actual - expected).abs() / expected.abs();
    assert!(
        err <= rel,
        "{what}: got {actual:.6e}, expected {expected:.6e}, relative error {err:.4} > {rel}"
    );
}

fn assert_unit_normals(mesh: &TriangleMesh) {
    assert_eq!(mesh.normals().len(), mesh.positions().len());
    for (i, n) in mesh.normals().iter().enumerate() {
        assert!(
            n.is_finite() && (n.length() - 1.0).abs() < 1e-4,
            "normal {i} is {n}"
        );
    }
}

/// Curvature shifts the 0.5 level of a smoothed ball inward by σ²/R, σ² = 0.0909 R_k² the
/// poly6 kernel's variance per axis; the particles' own volume is N d³.
fn smoothed_ball_radius(particles: usize, kernel_radius: f32) -> f64 {
    let r = (3.0 * particles as f64 * f64::from(D).powi(3) / (4.0 * std::f64::consts::PI)).cbrt();
    let variance = 0.0909 * f64::from(kernel_radius).powi(2);
    r - variance / r
}

#[test]
fn a_ball_of_particles_gives_a_closed_sphere_of_its_volume_and_area() {
    let particles = ball(0.1);
    for cell in [0.5 * D, 0.25 * D] {
        let settings = SurfaceSettings {
            cell_size: cell,
            ..SurfaceSettings::new(D)
        };
        let mesh = reconstruct(&particles, &settings).unwrap();
        assert_eq!(mesh.open_edges(), 0, "cell {cell}: the mesh has holes");
        assert_unit_normals(&mesh);
        let r = smoothed_ball_radius(particles.len(), settings.kernel_radius);
        let pi = std::f64::consts::PI;
        // Lattice particles make a faceted ball, and linear interpolation cuts chords: 2 %.
        assert_near("volume", mesh.volume(), 4.0 / 3.0 * pi * r.powi(3), 0.02);
        assert_near("area", mesh.area(), 4.0 * pi * r * r, 0.02);
    }
}

#[test]
fn normals_of_a_ball_point_away_from_its_centre() {
    let particles = ball(0.08);
    let centre = particles.iter().copied().sum::<Vec3>() / particles.len() as f32;
    let mesh = reconstruct(&particles, &SurfaceSettings::new(D)).unwrap();
    for (p, n) in mesh.positions().iter().zip(mesh.normals()) {
        let radial = (*p - centre).normalize();
        assert!(n.dot(radial) > 0.9, "normal {n} at {p} is not radial");
    }
    assert!(mesh.volume() > 0.0, "triangles face inward");
}

#[test]
fn a_slab_has_a_flat_top_at_half_a_spacing_above_its_last_layer() {
    let particles = lattice([40, 6, 40], |_| true);
    let mesh = reconstruct(&particles, &SurfaceSettings::new(D)).unwrap();
    assert_eq!(mesh.open_edges(), 0);
    assert_unit_normals(&mesh);
    let top = 5.0 * D;
    let inner = |p: &Vec3| p.x > 0.05 && p.x < 0.34 && p.z > 0.05 && p.z < 0.34;
    let heights: Vec<f32> = mesh
        .positions()
        .iter()
        .zip(mesh.normals())
        .filter(|(p, _)| inner(p) && p.y > top - D)
        .map(|(p, n)| {
            assert!(n.y > 0.999, "top normal {n} at {p} is not vertical");
            p.y
        })
        .collect();
    assert!(heights.len() > 1000, "{} top vertices", heights.len());
    let (lo, hi) = heights
        .iter()
        .fold((f32::MAX, f32::MIN), |(lo, hi), &y| (lo.min(y), hi.max(y)));
    // Summing the kernel over discrete particles makes the field ripple along the surface with
    // the lattice's period; measured 1.8 % of a spacing peak to peak, bounded here at 3 %.
    assert!(hi - lo < 0.03 * D, "top is not flat: heights {lo} .. {hi}");
    // A lattice fills space to half a spacing beyond its last layer.
    assert!(
        (lo - (top + 0.5 * D)).abs() < 0.1 * D,
        "top at {lo}, expected {}",
        top + 0.5 * D
    );
}

#[test]
fn scattered_clusters_give_closed_meshes_across_block_borders() {
    // Uniform random particles at a third of the fluid's density: the fraction fluctuates
    // about 0.4, so every level makes clumps, tunnels and ambiguous faces across many blocks.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let particles: Vec<Vec3> = (0..3000)
        .map(|_| Vec3::new(next(), next(), next()) * 0.2)
        .collect();
    for iso in [0.2, 0.5, 0.8] {
        let settings = SurfaceSettings {
            iso_level: iso,
            ..SurfaceSettings::new(D)
        };
        let mesh = reconstruct(&particles, &settings).unwrap();
        assert!(!mesh.is_empty());
        assert_eq!(mesh.open_edges(), 0, "iso {iso}: the mesh has holes");
        assert_unit_normals(&mesh);
        assert!(mesh.volume() > 0.0);
    }
}

#[test]
fn the_same_particles_give_the_same_mesh_on_one_thread_and_on_two() {
    let particles = ball(0.06);
    let settings = SurfaceSettings::new(D);
    let on = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| reconstruct(&particles, &settings).unwrap())
    };
    assert_eq!(on(1), on(2));
}

#[test]
fn no_particles_give_an_empty_mesh() {
    let mesh = reconstruct(&[], &SurfaceSettings::new(D)).unwrap();
    assert!(mesh.is_empty() && mesh.positions().is_empty());
}

#[test]
fn bad_settings_and_positions_are_refused_with_the_field_named() {
    let p = [Vec3::ZERO];
    let cases = [
        (
            SurfaceSettings {
                cell_size: 0.0,
                ..SurfaceSettings::new(D)
            },
            "cell_size",
        ),
        (
            SurfaceSettings {
                kernel_radius: f32::NAN,
                ..SurfaceSettings::new(D)
            },
            "kernel_radius",
        ),
        (
            SurfaceSettings {
                iso_level: 1.0,
                ..SurfaceSettings::new(D)
            },
            "iso_level",
        ),
        (
            SurfaceSettings {
                particle_spacing: -1.0,
                ..SurfaceSettings::new(D)
            },
            "particle_spacing",
        ),
    ];
    for (settings, field) in cases {
        let err = reconstruct(&p, &settings).unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
    let err = reconstruct(
        &[Vec3::new(0.0, f32::INFINITY, 0.0)],
        &SurfaceSettings::new(D),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("position 0"), "{err}");
    let wide = [Vec3::new(-3e3, 0.0, 0.0), Vec3::new(3e3, 0.0, 0.0)];
    let err = reconstruct(&wide, &SurfaceSettings::new(D))
        .unwrap_err()
        .to_string();
    assert!(err.contains("more than 2^20 cells"), "{err}");
    let far = [Vec3::new(1e5, 0.0, 0.0)];
    let err = reconstruct(&far, &SurfaceSettings::new(D))
        .unwrap_err()
        .to_string();
    assert!(err.contains("nearer the origin"), "{err}");
    let wide_kernel = SurfaceSettings {
        kernel_radius: 65.0 * 0.5 * D,
        ..SurfaceSettings::new(D)
    };
    let err = reconstruct(&p, &wide_kernel).unwrap_err().to_string();
    assert!(err.contains("more than 64 cells"), "{err}");
}

/// The volume enclosed by `mesh` after undoing `x ↦ x·scale + shift`, in f64.
fn volume_undone(mesh: &TriangleMesh, scale: f32, shift: Vec3) -> f64 {
    let undo = |i: u32| ((mesh.positions()[i as usize] - shift) / scale).as_dvec3();
    mesh.indices()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(undo);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// The field is scale-free: a ball of particles a million times smaller or a thousand times
/// larger, or hundreds of metres from the origin, gives the same mesh scaled or moved.
#[test]
fn the_surface_does_not_depend_on_the_length_scale_or_the_origin() {
    let particles = ball(0.05);
    let reference = reconstruct(&particles, &SurfaceSettings::new(D)).unwrap();
    let cases = [
        (1e-6f32, Vec3::ZERO),
        (1e3, Vec3::ZERO),
        (1.0, Vec3::new(300.0, -200.0, 50.0)),
    ];
    for (scale, shift) in cases {
        let moved: Vec<Vec3> = particles.iter().map(|p| *p * scale + shift).collect();
        let mesh = reconstruct(&moved, &SurfaceSettings::new(D * scale)).unwrap();
        let case = format!("scale {scale}, shift {shift}");
        assert_eq!(mesh.open_edges(), 0, "{case}: holes");
        assert_unit_normals(&mesh);
        // Rounding may flip a corner that sits within an ulp of the level: a few triangles.
        let (n, n0) = (
            mesh.indices().len() as f64,
            reference.indices().len() as f64,
        );
        assert_near(&format!("{case}: triangles"), n, n0, 0.01);
        // Vertex rounding at 360 m is 360 m × 6e-8 = 2e-5 m, 0.4 % of a cell.
        let volume = volume_undone(&mesh, scale, shift);
        assert_near(&format!("{case}: volume"), volume, reference.volume(), 2e-3);
    }
}

#[test]
fn obj_and_ply_files_hold_the_mesh() {
    let mesh = reconstruct(&ball(0.04), &SurfaceSettings::new(D)).unwrap();
    let dir = std::env::temp_dir().join(format!("sph-render-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("ball.obj");
    mesh.write_obj(&obj).unwrap();
    let text = std::fs::read_to_string(&obj).unwrap();
    let count = |prefix: &str| text.lines().filter(|l| l.starts_with(prefix)).count();
    assert_eq!(count("v "), mesh.positions().len());
    assert_eq!(count("vn "), mesh.normals().len());
    assert_eq!(count("f "), mesh.indices().len());
    let first_face = text.lines().find(|l| l.starts_with("f ")).unwrap();
    let [a, b, c] = mesh.indices()[0].map(|i| i + 1);
    assert_eq!(first_face, format!("f {a}//{a} {b}//{b} {c}//{c}"));

    let ply = dir.join("ball.ply");
    mesh.write_ply(&ply).unwrap();
    let bytes = std::fs::read(&ply).unwrap();
    let end = b"end_header\n";
    let body = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = std::str::from_utf8(&bytes[..body]).unwrap();
    assert!(header.contains(&format!("element vertex {}", mesh.positions().len())));
    assert!(header.contains(&format!("element face {}", mesh.indices().len())));
    assert_eq!(
        bytes.len() - body,
        mesh.positions().len() * 24 + mesh.indices().len() * 13
    );
    let x0 = f32::from_le_bytes(bytes[body..body + 4].try_into().unwrap());
    assert_eq!(x0, mesh.positions()[0].x);
    std::fs::remove_dir_all(dir).unwrap();
}
