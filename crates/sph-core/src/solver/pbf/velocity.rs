//! The velocity passes of Position Based Fluids (Macklin & Müller 2013, sections 5 and 6):
//! velocities from the displacement, then vorticity confinement (eqs. 15–16, after Fedkiw et al.
//! 2001), which gives back the rotation the position projection damps, and XSPH viscosity
//! (eq. 17, after Schechter & Bridson 2012), which keeps neighbours moving together. SPH sums
//! weigh neighbours by their rest volume `m/ρ₀`.

use super::{Pbf, View};
use crate::kernel::{PairKernel, WithKernel};
use crate::math::{Vec3, Vec3x8};
use rayon::prelude::*;

/// `v_i = (x*_i − x_i)/Δt` (Algorithm 1, line 21).
pub(crate) fn from_displacement(view: &mut View, dt: f32) {
    let start = &view.scratch.start;
    view.velocities
        .par_iter_mut()
        .zip(view.positions.par_iter())
        .zip(start.par_iter())
        .for_each(|((v, x), x0)| *v = (*x - *x0) / dt);
}

/// Vorticity confinement, if `settings.vorticity` is above 0, then XSPH, if `settings.xsph` is.
pub(crate) fn post_process(view: &mut View, settings: &Pbf, dt: f32) {
    let kernel = view.kernel;
    kernel.dispatch(PostProcess { view, settings, dt });
}

struct PostProcess<'v, 'a> {
    view: &'v mut View<'a>,
    settings: &'v Pbf,
    dt: f32,
}

impl WithKernel for PostProcess<'_, '_> {
    type Output = ();

    fn run<K: PairKernel>(self, w: K) {
        let volume = self.view.resolution.mass / self.view.resolution.rest_density;
        if self.settings.vorticity > 0.0 {
            vorticity(self.view, w, volume);
            confine(self.view, w, volume, self.settings.vorticity * self.dt);
        }
        if self.settings.xsph > 0.0 {
            xsph(self.view, w, volume, self.settings.xsph);
        }
    }
}

/// `ω_i = ∇ × v = Σ_j V (v_i − v_j) × ∇W_ij` (eq. 15, in the difference form that vanishes for
/// a uniform flow).
fn vorticity<K: PairKernel>(view: &mut View, w: K, volume: f32) {
    let (lists, x, v) = (view.lists, &*view.positions, &*view.velocities);
    view.scratch
        .vorticity
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, omega)| {
            let (xi, vi) = (x[i], v[i]);
            let mut sum = Vec3::ZERO;
            for &j in lists.of(i) {
                let j = j as usize;
                let r = xi - x[j];
                sum += (vi - v[j]).cross(w.gradient_r2(r, r.length_squared()));
            }
            *omega = volume * sum;
        });
}

/// `v_i += Δt ε (N × ω_i)` with `N = η/|η|`, `η = ∇|ω| = Σ_j V (|ω_j| − |ω_i|) ∇W_ij` (eq. 16);
/// `strength` is `ε Δt`, m. A particle whose `|ω|` has no gradient is left alone.
fn confine<K: PairKernel>(view: &mut View, w: K, volume: f32, strength: f32) {
    let (lists, x, omega) = (view.lists, &*view.positions, &view.scratch.vorticity);
    view.velocities
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, v)| {
            let (xi, wi) = (x[i], omega[i].length());
            let mut eta = Vec3::ZERO;
            for &j in lists.of(i) {
                let j = j as usize;
                let r = xi - x[j];
                eta += (omega[j].length() - wi) * w.gradient_r2(r, r.length_squared());
            }
            let n = (volume * eta).normalize_or_zero();
            *v += strength * n.cross(omega[i]);
        });
}

/// `v_i ← v_i + c Σ_j V (v_j − v_i) W_ij` (eq. 17), from the velocities before the pass, eight
/// neighbours at a time (the padded lanes are the particle itself, whose difference is zero).
fn xsph<K: PairKernel>(view: &mut View, w: K, volume: f32, c: f32) {
    let (lists, x) = (view.lists, &*view.positions);
    let v = &*view.velocities;
    let smoothed = &mut view.scratch.corrected;
    smoothed.par_iter_mut().enumerate().for_each(|(i, out)| {
        let (own_x, own_v) = (Vec3x8::splat(x[i]), Vec3x8::splat(v[i]));
        let mut sum = Vec3x8::splat(Vec3::ZERO);
        for js in lists.blocks_of(i) {
            let r = own_x - Vec3x8::gather(x, js);
            sum += (Vec3x8::gather(v, js) - own_v) * w.value_lanes(r.length_squared());
        }
        *out = v[i] + c * volume * sum.reduce_add();
    });
    view.velocities.copy_from_slice(smoothed);
}
