//! The property suite every kernel passes: normalisation, zero mean gradient, positivity,
//! compact support, and derivatives that match finite differences.

use sph_core::Vec3;
use sph_core::kernel::{CubicSpline, Kernel, Poly6, Spiky, ViscosityKernel, WendlandC2};
use std::f64::consts::PI;

const H: f32 = 0.1;

/// `∫ W dV = ∫₀ʰ W(r) 4πr² dr` by the midpoint rule (the viscosity kernel's `1/r` is
/// integrable against `r²`).
fn radial_integral(k: &dyn Kernel) -> f64 {
    let n = 20_000;
    let dr = k.support() as f64 / n as f64;
    (0..n)
        .map(|i| {
            let r = (i as f64 + 0.5) * dr;
            k.value(r as f32) as f64 * 4.0 * PI * r * r * dr
        })
        .sum()
}

/// `∫ ∇W dV` on a cubic quadrature grid offset from the kernel centre, so that no symmetry
/// of the grid makes it vanish by construction.
fn gradient_integral(k: &dyn Kernel) -> Vec3 {
    let n = 120i32;
    let step = 2.0 * k.support() as f64 / n as f64;
    let offset = Vec3::new(0.31, 0.17, 0.43) * step as f32;
    let mut sum = [0.0f64; 3];
    for i in 0..n {
        for j in 0..n {
            for l in 0..n {
                let x = Vec3::new(i as f32, j as f32, l as f32) * step as f32
                    - Vec3::splat(k.support())
                    + offset;
                let g = k.gradient(x);
                for a in 0..3 {
                    sum[a] += g[a] as f64 * step.powi(3);
                }
            }
        }
    }
    Vec3::new(sum[0] as f32, sum[1] as f32, sum[2] as f32)
}

fn kernels() -> Vec<(&'static str, Box<dyn Kernel>)> {
    vec![
        ("poly6", Box::new(Poly6::new(H))),
        ("spiky", Box::new(Spiky::new(H))),
        ("viscosity", Box::new(ViscosityKernel::new(H))),
        ("cubic spline", Box::new(CubicSpline::new(H))),
        ("wendland c2", Box::new(WendlandC2::new(H))),
    ]
}

#[test]
fn every_kernel_integrates_to_one() {
    for (name, k) in kernels() {
        let integral = radial_integral(k.as_ref());
        assert!(
            (integral - 1.0).abs() < 1e-3,
            "{name}: ∫W = {integral}, want 1 ± 1e-3"
        );
    }
}

#[test]
fn every_kernel_gradient_integrates_to_zero() {
    for (name, k) in kernels() {
        // Scale: ∫|∇W| dV is about 2/h. A quadrature of step h/60 leaves under 0.2 % of it for
        // the smooth kernels; the viscosity kernel's gradient diverges as 1/r² at the centre,
        // which the cell nearest the centre samples poorly, so it gets 2 %.
        let integral = gradient_integral(k.as_ref());
        let scale = 2.0 / H;
        let tolerance = if name == "viscosity" { 0.02 } else { 0.002 };
        assert!(
            integral.length() < tolerance * scale,
            "{name}: |∫∇W| = {}, scale {scale}",
            integral.length()
        );
    }
}

#[test]
fn every_kernel_is_non_negative_and_compact() {
    for (name, k) in kernels() {
        for i in 0..=1000 {
            let r = H * 1.2 * i as f32 / 1000.0;
            let w = k.value(r);
            assert!(w.is_finite() && w >= 0.0, "{name}: W({r}) = {w}");
            if r >= H {
                assert_eq!(w, 0.0, "{name}: W({r}) beyond support");
                assert_eq!(
                    k.gradient(Vec3::new(r, 0.0, 0.0)),
                    Vec3::ZERO,
                    "{name}: ∇W beyond support"
                );
                assert_eq!(k.laplacian(r), 0.0, "{name}: ∇²W beyond support");
            }
        }
    }
}

#[test]
fn paper_normalisations_are_exact() {
    let h = H as f64;
    let close = |a: f32, b: f64| ((a as f64 - b) / b).abs() < 1e-5;
    assert!(close(
        Poly6::new(H).value(0.0),
        315.0 / (64.0 * PI * h.powi(9)) * h.powi(6)
    ));
    assert!(close(
        Spiky::new(H).value(0.0),
        15.0 / (PI * h.powi(6)) * h.powi(3)
    ));
    assert!(close(
        ViscosityKernel::new(H).laplacian(0.0),
        45.0 / (PI * h.powi(6)) * h
    ));
}

fn sample_points() -> Vec<Vec3> {
    (1..40)
        .map(|i| {
            let t = i as f32 / 40.0;
            let dir = Vec3::new((7.0 * t).sin(), (3.0 * t).cos(), 0.5 - t).normalize();
            dir * (0.05 + 0.9 * t) * H
        })
        .collect()
}

#[test]
fn gradients_match_finite_differences() {
    let eps = 1e-4 * H;
    for (name, k) in kernels() {
        for x in sample_points() {
            let fd = Vec3::new(
                k.value((x + Vec3::X * eps).length()) - k.value((x - Vec3::X * eps).length()),
                k.value((x + Vec3::Y * eps).length()) - k.value((x - Vec3::Y * eps).length()),
                k.value((x + Vec3::Z * eps).length()) - k.value((x - Vec3::Z * eps).length()),
            ) / (2.0 * eps);
            let g = k.gradient(x);
            let scale = g.length().max(1.0 / H.powi(4));
            assert!(
                (g - fd).length() < 2e-2 * scale,
                "{name} at {x}: ∇W {g}, FD {fd}"
            );
        }
    }
}

/// Asserts `∇²W` against a central second difference with step `step·r` at the sample points
/// `keep` accepts (by `|x|`), within 3 % of the larger of `|∇²W|` and `1/h⁵`.
fn assert_laplacian_matches_differences(
    name: &str,
    k: &dyn Kernel,
    keep: impl Fn(f32) -> bool,
    step: f32,
) {
    for x in sample_points().into_iter().filter(|x| keep(x.length())) {
        let eps = step * x.length();
        let w = |p: Vec3| k.value(p.length()) as f64;
        let centre = w(x);
        let fd: f64 = [Vec3::X, Vec3::Y, Vec3::Z]
            .iter()
            .map(|&e| (w(x + e * eps) - 2.0 * centre + w(x - e * eps)) / (eps as f64).powi(2))
            .sum();
        let lap = k.laplacian(x.length()) as f64;
        let scale = lap.abs().max(1.0 / (H as f64).powi(5));
        assert!(
            (lap - fd).abs() < 3e-2 * scale,
            "{name} at |x| = {}: ∇²W {lap}, FD {fd}",
            x.length()
        );
    }
}

#[test]
fn laplacians_match_finite_differences_where_used() {
    // The solver uses the Laplacians of poly6 (colour field) and of the viscosity kernel.
    let used: Vec<(&str, Box<dyn Kernel>)> = vec![
        ("poly6", Box::new(Poly6::new(H))),
        ("viscosity", Box::new(ViscosityKernel::new(H))),
    ];
    for (name, k) in used {
        // Inside h/4 the viscosity kernel is dominated by its h/2r term, which is harmonic: its
        // Laplacian is a small difference of large values that f32 cannot resolve. A step of
        // 2 % of r: wide enough that f32 rounding of W stays near 0.1 % of the second
        // difference, narrow enough for the viscosity kernel's 1/r term.
        let keep = |r: f32| r > 0.25 * H && r < 0.95 * H;
        assert_laplacian_matches_differences(name, k.as_ref(), keep, 0.02);
    }
}

#[test]
fn spiky_gradient_is_finite_and_bounded_at_coincidence() {
    // Regression: the spiky gradient's direction r⃗/r is undefined at r = 0.
    let k = Spiky::new(H);
    let bound = 3.0 * 15.0 / (std::f32::consts::PI * H.powi(4));
    assert_eq!(k.gradient(Vec3::ZERO), Vec3::ZERO);
    for r in [1e-12, 1e-9, 1e-7, 1e-5, 1e-3] {
        let g = k.gradient(Vec3::new(r, 0.0, 0.0) * H);
        assert!(
            g.is_finite() && g.length() <= bound * 1.0001,
            "r = {r} h: {g}"
        );
    }
}

#[test]
fn cubic_spline_and_wendland_laplacians_match_finite_differences() {
    let kernels: Vec<(&str, Box<dyn Kernel>)> = vec![
        ("cubic spline", Box::new(CubicSpline::new(H))),
        ("wendland c2", Box::new(WendlandC2::new(H))),
    ];
    for (name, k) in kernels {
        // The cubic spline's second derivative jumps at q = 1/2: stay a step away from it.
        let keep = |r: f32| {
            let q = r / H;
            q > 0.1 && q < 0.95 && (q - 0.5).abs() > 0.05
        };
        assert_laplacian_matches_differences(name, k.as_ref(), keep, 0.01);
    }
}

#[test]
fn the_cubic_spline_is_continuous_with_its_slope_where_its_pieces_meet() {
    let k = CubicSpline::new(H);
    let (below, above) = (0.5 * H * (1.0 - 1e-5), 0.5 * H * (1.0 + 1e-5));
    let peak = k.value(0.0);
    assert!((k.value(below) - k.value(above)).abs() < 1e-4 * peak);
    let slope = |r: f32| k.gradient(Vec3::X * r).x;
    assert!((slope(below) - slope(above)).abs() < 1e-3 * slope(below).abs());
}

#[test]
fn the_lattice_gradient_factor_approaches_one_as_the_support_grows() {
    use sph_core::kernel::{DensityKernel, SmoothingKernel};
    use sph_core::scene::lattice_gradient_factor;
    let d = 0.01;
    for kernel in [
        SmoothingKernel::Poly6,
        SmoothingKernel::CubicSpline,
        SmoothingKernel::WendlandC2,
    ] {
        let at = |ratio: f32| lattice_gradient_factor(d, &DensityKernel::new(kernel, ratio * d));
        // The sum is a quadrature of −∫ y ∂W/∂y dV = 1 (by parts, W normalised); it converges
        // as more lattice points fall inside the support (measured: within 6 % at h = 2d, within
        // 1 % at h = 3d for all three).
        assert!(
            (at(2.0) - 1.0).abs() < 0.06,
            "{kernel:?} at h = 2d: {}",
            at(2.0)
        );
        assert!(
            (at(3.0) - 1.0).abs() < 0.01,
            "{kernel:?} at h = 3d: {}",
            at(3.0)
        );
    }
}

/// The eight-lane kernel values the neighbour lists sum density with round each lane exactly as
/// the scalar value does, at and around each kernel's breakpoints, at `h` and beyond it.
#[test]
fn lane_values_equal_the_scalar_values_bit_for_bit() {
    use sph_core::kernel::{DensityKernel, PairKernel, SmoothingKernel};
    use wide::f32x8;
    let fractions = (0..=96).map(|i| i as f32 / 80.0);
    let r2: Vec<f32> = fractions
        .chain([0.5 - 1e-7, 0.5, 0.5 + 1e-7, 1.0 - 1e-7, 1.0, f32::INFINITY])
        .map(|q| (q * H) * (q * H))
        .collect();
    for choice in [
        SmoothingKernel::Poly6,
        SmoothingKernel::CubicSpline,
        SmoothingKernel::WendlandC2,
    ] {
        let w = DensityKernel::new(choice, H);
        for block in r2.chunks(8) {
            let mut lanes = [f32::INFINITY; 8];
            lanes[..block.len()].copy_from_slice(block);
            let got = w.value_lanes(f32x8::from_array(lanes)).to_array();
            for (l, &r2) in lanes.iter().enumerate() {
                assert_eq!(
                    got[l].to_bits(),
                    w.value_r2(r2).to_bits(),
                    "{choice:?} at r² = {r2}: {} vs {}",
                    got[l],
                    w.value_r2(r2)
                );
            }
        }
    }
}
