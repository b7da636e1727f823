//! Position Based Fluids (Macklin & Müller, *Position Based Fluids*, ACM TOG 32(4), 2013): its
//! settings and its step, Algorithm 1 of the paper; the density constraint's passes in
//! `constraint.rs`, the velocity post-processing (vorticity confinement, XSPH) in `velocity.rs`.

mod constraint;
mod velocity;

pub(crate) use constraint::{Colliders, Scratch, View};

use super::{Clock, Stages};
use crate::error::Result;
use crate::problems::Problems;
use serde::{Deserialize, Serialize};

/// The largest CFL factor `λ` of PBF's displacement limit `Δt ≤ λ d/v_max`. Positions are
/// projected onto the density constraint after the neighbours are found at the predicted
/// positions, so a step may carry a particle past its diameter; at 2 d per step a particle
/// can cross a wall one spacing thick between two projections.
pub const MAX_PBF_CFL: f32 = 2.0;

/// An incompressible solver for large steps: each step predicts the positions from the
/// external forces, then moves them onto the constant-density constraint `ρ_i/ρ₀ − 1 = 0` in a
/// fixed number of Jacobi iterations, and takes the velocities from the displacement.
/// Settings are dimensionless so that they mean the same at every spacing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Pbf {
    /// Jacobi iterations of the density constraint per step, 2 to 100; the paper uses 2–4 (4
    /// here). One leaves each step's compression for the next, and the resting tank of the
    /// study's extremes grid gained 5 % of `MgH/2` at every CFL number.
    #[serde(deserialize_with = "iterations")]
    pub iterations: u32,
    /// The constraint-force mixing `ε` of eq. 11, as a share of a full neighbourhood's
    /// `Σ_k |∇_k C_i|²`: it softens the constraint of a particle with few neighbours and damps
    /// the Jacobi iterations' overshoot. The paper leaves `ε` to the user; 0.3 here, in [0, 10]:
    /// at 0.01 the pour into the glass (5 mm, 1/120 s steps) threw a tenth of its water out of
    /// the glass by 3 s, and at 0.1 the dam break stepped in 1/60 s frames flung particles at
    /// 40 m/s; at 1 the pour's mean compression doubled.
    pub relaxation: f32,
    /// The tensile-instability correction `s_corr = −k (W(r)/W(Δq))ⁿ` of eq. 13, with `k` in
    /// units of `1/Σ_k |∇_k C_i|²` of a full neighbourhood (the paper's own units are its
    /// scene's; this keeps `k` free of the spacing): 0.1 by default as the paper's, in
    /// [0, 0.2]; 0 turns the correction off. On the 0.4 m dam break the fastest particle ran at
    /// 5 m/s with 0.1, 10 m/s with 0.2, and was flung at 51 and 96 m/s with 0.3 and 0.5.
    pub tensile_k: f32,
    /// The exponent `n` of `s_corr`, a whole number: 4 as the paper's, in [1, 6].
    #[serde(deserialize_with = "tensile_n")]
    pub tensile_n: u32,
    /// `Δq` of `s_corr` as a share of the support radius: 0.2 (the paper: 0.1–0.3), in
    /// [0.05, 0.4]: at 0.9 `W(0)/W(Δq)` is 2,000 with Wendland C2 and the correction's
    /// `n`-th power of it threw the tank's water apart in one step.
    pub tensile_dq: f32,
    /// XSPH's `c` of eq. 17, dimensionless: 0.01 as the paper's, in [0, 1].
    pub xsph: f32,
    /// Vorticity confinement's `ε` of eq. 16, in m/s: the confining acceleration is
    /// `ε (N × ω)` with `ω = ∇ × v` (1/s). The paper gives no value; 0 (off) by default, in
    /// [0, 1]: at 10 m/s a 2 cm tank sprayed apart at 14 m/s.
    pub vorticity: f32,
    /// The speed of sound `c` (m/s) of XPBD's compliance (Macklin, Müller & Chentanez 2016):
    /// over steps much shorter than `h/c` the constraint softens to a fluid of that speed of
    /// sound instead of turning a standing compression into a speed of `Δp/Δt`. 50 m/s by
    /// default, in [1, 10⁴]: ten times the fastest flow of the 0.4 m dam break.
    pub speed_of_sound: f32,
    /// Whether only compression is corrected (`C_i ≥ 0`): a particle at the free surface has
    /// too few neighbours for its density, and pulling it back to `ρ₀` would clump the surface.
    /// On by default.
    pub unilateral: bool,
}

fn iterations<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    crate::problems::whole_number(d, "pressure.iterations")
}

fn tensile_n<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    crate::problems::whole_number(d, "pressure.tensile_n")
}

impl Default for Pbf {
    fn default() -> Self {
        Self {
            iterations: 4,
            relaxation: 0.3,
            tensile_k: 0.1,
            tensile_n: 4,
            tensile_dq: 0.2,
            xsph: 0.01,
            vorticity: 0.0,
            speed_of_sound: 50.0,
            unilateral: true,
        }
    }
}

impl Pbf {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.in_range("pressure.iterations", self.iterations as f32, 2.0, 100.0);
        p.in_range("pressure.relaxation", self.relaxation, 0.0, 10.0);
        p.in_range("pressure.tensile_k", self.tensile_k, 0.0, 0.2);
        p.in_range("pressure.tensile_n", self.tensile_n as f32, 1.0, 6.0);
        p.in_range("pressure.tensile_dq", self.tensile_dq, 0.05, 0.4);
        p.in_range("pressure.xsph", self.xsph, 0.0, 1.0);
        p.in_range("pressure.vorticity", self.vorticity, 0.0, 1.0);
        p.in_range("pressure.speed_of_sound", self.speed_of_sound, 1.0, 1e4);
    }
}

/// One step, as Algorithm 1 of Macklin & Müller (2013): external forces and predicted positions
/// (lines 1–4) → neighbours at the predicted positions (5–7) → `iterations` of λ, Δp with
/// collisions, and the position update (8–19) → velocities from the displacement, vorticity
/// confinement and XSPH (20–23) → the commit, which makes the positions the predicted ones (23).
pub(crate) fn step(sim: &mut impl Stages, settings: &Pbf, clock: Clock) -> Result<()> {
    sim.external_accelerations();
    let plan = sim.time_step(clock, None)?;
    sim.predict_and_find_neighbours(plan.dt);
    let mut view = sim.pbf_view();
    constraint::solve(&mut view, settings, plan.dt);
    velocity::from_displacement(&mut view, plan.dt);
    velocity::post_process(&mut view, settings, plan.dt);
    sim.commit(plan)
}
