//! The walls' share of each fluid particle's sums, taken while the samples near it are listed:
//! the samples lie contiguous in their grid's order, so their `Ψ` and velocities are read eight
//! at a time beside the offsets the scan has already computed, where a pass over the lists
//! afterwards would gather them one sample at a time.

use crate::kernel::PairKernel;
use crate::math::{LANES, Vec3, Vec3x8};
use crate::neighbour::{LaneSum, only_lanes};
use wide::f32x8;

/// The walls' share of one fluid particle's sums.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallSums {
    /// `Σ_b Ψ_b W(x_i − x_b)`, kg/m³: the walls' density (Akinci et al. 2012, eq. 6).
    pub density: f32,
    /// `Σ_b Ψ_b ∇W(x_i − x_b)`, kg/m⁴: the walls' share of DFSPH's gradient sums (zero where
    /// the solver reads none).
    pub gradient: Vec3,
    /// `Σ_b Ψ_b v_b·∇W(x_i − x_b)`, kg/(m³ s): the moving walls' share of `Dρ/Dt` (zero where
    /// the solver reads none).
    pub rate: f32,
}

/// The samples' `Ψ` (kg) and velocities (m/s) in their grid's order, one array per
/// component, each padded with [`LANES`] zeros so that any block of the order reads whole.
#[derive(Clone, Debug, Default)]
pub(crate) struct SampleLanes {
    psi: Vec<f32>,
    vx: Vec<f32>,
    vy: Vec<f32>,
    vz: Vec<f32>,
}

impl SampleLanes {
    /// Refills the lanes from the sorted samples' `psi` and `velocities`.
    pub fn fill(&mut self, psi: &[f32], velocities: &[Vec3]) {
        let padded = |out: &mut Vec<f32>, values: &mut dyn Iterator<Item = f32>| {
            out.clear();
            out.extend(values);
            out.resize(out.len() + LANES, 0.0);
        };
        padded(&mut self.psi, &mut psi.iter().copied());
        padded(&mut self.vx, &mut velocities.iter().map(|v| v.x));
        padded(&mut self.vy, &mut velocities.iter().map(|v| v.y));
        padded(&mut self.vz, &mut velocities.iter().map(|v| v.z));
    }

    #[inline(always)]
    fn block(values: &[f32], base: usize) -> f32x8 {
        let block: [f32; LANES] = values[base..base + LANES]
            .try_into()
            .expect("padded by LANES");
        f32x8::from_array(block)
    }
}

/// The walls' density alone, for the solvers that read no gradient sums.
pub(crate) struct WallDensity<'a, K> {
    pub kernel: K,
    pub lanes: &'a SampleLanes,
}

impl<K: PairKernel> LaneSum for WallDensity<'_, K> {
    const ON: bool = true;
    const COSTLY: bool = true;
    type Lanes = f32x8;
    type Total = WallSums;

    #[inline(always)]
    fn add(&self, sums: &mut f32x8, _: Vec3x8, r2: f32x8, base: usize, mask: u32) {
        let psi = SampleLanes::block(&self.lanes.psi, base);
        *sums += only_lanes(self.kernel.value_lanes(r2) * psi, mask);
    }

    #[inline(always)]
    fn total(&self, sums: f32x8) -> WallSums {
        WallSums {
            density: sums.reduce_add(),
            ..WallSums::default()
        }
    }
}

/// The walls' density, gradient sum and rate, for DFSPH.
pub(crate) struct WallGradients<'a, K> {
    pub kernel: K,
    pub lanes: &'a SampleLanes,
}

/// [`WallGradients`]' running sums: density, gradient, rate.
#[derive(Default)]
pub(crate) struct GradientLanes(f32x8, Vec3x8, f32x8);

impl<K: PairKernel> LaneSum for WallGradients<'_, K> {
    const ON: bool = true;
    const COSTLY: bool = true;
    type Lanes = GradientLanes;
    type Total = WallSums;

    #[inline(always)]
    fn add(&self, sums: &mut GradientLanes, r: Vec3x8, r2: f32x8, base: usize, mask: u32) {
        let l = self.lanes;
        let psi = SampleLanes::block(&l.psi, base);
        let density = self.kernel.value_lanes(r2) * psi;
        let g = self.kernel.gradient_lanes(r, r2, r2.sqrt()) * psi;
        let v = [&l.vx, &l.vy, &l.vz].map(|axis| SampleLanes::block(axis, base));
        let rate = v[0] * g.x + v[1] * g.y + v[2] * g.z;
        sums.0 += only_lanes(density, mask);
        sums.1 += Vec3x8 {
            x: only_lanes(g.x, mask),
            y: only_lanes(g.y, mask),
            z: only_lanes(g.z, mask),
        };
        sums.2 += only_lanes(rate, mask);
    }

    #[inline(always)]
    fn total(&self, sums: GradientLanes) -> WallSums {
        WallSums {
            density: sums.0.reduce_add(),
            gradient: sums.1.reduce_add(),
            rate: sums.2.reduce_add(),
        }
    }
}
