//! Golden-image comparison and the small scenes the image tests draw.

use glam::Vec3;
use sph_render::Image;
use std::path::PathBuf;

/// Set to regenerate goldens (the only way they are written).
pub const UPDATE: &str = "SPH_UPDATE_GOLDEN";

/// Allowed difference from a golden, in 8-bit steps over the colour channels of the pixels that
/// are not background in either image: their mean, and their 99th percentile. Measured on
/// lavapipe: a surface colour 4 steps brighter moves the mean by 0.61; a change of the splat
/// shader's rounding near the rim (a different but equally right discriminant) by 0.39, with
/// the percentile at 5. So a mean of 0.3 catches a changed colour, light or shader, and the
/// percentile of 12 leaves room for another rasteriser's edge coverage but not a moved edge.
pub struct Tolerance {
    pub mean: f64,
    pub p99: u8,
}

pub const TOLERANCE: Tolerance = Tolerance { mean: 0.3, p99: 12 };

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Compares `image` with `tests/golden/{name}.png`; on failure writes `{name}-actual.png` and
/// `{name}-diff.png` beside it. A missing golden fails unless `SPH_UPDATE_GOLDEN` is set.
pub fn assert_golden(name: &str, image: &Image, tolerance: &Tolerance) {
    let golden = golden_dir().join(format!("{name}.png"));
    if std::env::var_os(UPDATE).is_some() {
        image.save_png(&golden).unwrap();
        eprintln!("wrote golden {}", golden.display());
        return;
    }
    assert!(
        golden.exists(),
        "golden {} is missing: run with {UPDATE}=1 to create it, look at it, and commit it",
        golden.display()
    );
    let expected = Image::load_png(&golden).unwrap();
    assert_eq!(
        (image.width, image.height),
        (expected.width, expected.height),
        "{name}: size differs from the golden"
    );
    // The corner is background in every golden scene.
    let background = &expected.rgba[..4];
    let mut diffs: Vec<u8> = image
        .rgba
        .chunks(4)
        .zip(expected.rgba.chunks(4))
        .filter(|(a, b)| a != &background || b != &background)
        .flat_map(|(a, b)| (0..3).map(|c| a[c].abs_diff(b[c])))
        .collect();
    assert!(!diffs.is_empty(), "{name}: nothing but background");
    let mean = diffs.iter().map(|&d| f64::from(d)).sum::<f64>() / diffs.len() as f64;
    let diff_image = difference_image(image, &expected);
    diffs.sort_unstable();
    let p99 = diffs[diffs.len() * 99 / 100];
    if mean > tolerance.mean || p99 > tolerance.p99 {
        let actual = golden_dir().join(format!("{name}-actual.png"));
        let diff = golden_dir().join(format!("{name}-diff.png"));
        image.save_png(&actual).unwrap();
        diff_image.save_png(&diff).unwrap();
        panic!(
            "{name}: mean difference {mean:.3} (allowed {}), 99th percentile {p99} (allowed {}); \
             see {} and {}",
            tolerance.mean,
            tolerance.p99,
            actual.display(),
            diff.display()
        );
    }
}

/// Per-pixel largest channel difference, amplified 8×, on black.
fn difference_image(a: &Image, b: &Image) -> Image {
    let rgba = a
        .rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .flat_map(|(p, q)| {
            let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            let v = d.saturating_mul(8);
            [v, v, v, 255]
        })
        .collect();
    Image::new(a.width, a.height, rgba).unwrap()
}

/// A lattice block of `n` particles per side at `spacing`, its corner at `origin`.
pub fn block(origin: Vec3, n: [u32; 3], spacing: f32) -> Vec<Vec3> {
    let mut out = Vec::new();
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                out.push(origin + Vec3::new(i as f32, j as f32, k as f32) * spacing);
            }
        }
    }
    out
}
