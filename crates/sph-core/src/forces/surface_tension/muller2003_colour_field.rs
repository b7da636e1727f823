//! The colour field of Müller, Charypar & Gross (SCA 2003), eqs. (15)–(19): `c = Σ m/ρ_j W_poly6`,
//! its gradient `n` the surface normal and its Laplacian the curvature, the force
//! `f = −σ ∇²c n/|n|` where `|n|` reaches the threshold `l`.

use super::SurfaceTension;
use crate::forces::terms::{Constants, Neighbour, Own, Sums, SurfaceTerm};
use crate::kernel::PairKernel;
use crate::math::Vec3;

/// The colour field's gradient and Laplacian at one particle, summed over its neighbours.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ColourField {
    /// `n = Σ m_j/ρ_j ∇W_poly6` in 1/m.
    pub normal: Vec3,
    /// `∇²c = Σ m_j/ρ_j ∇²W_poly6` in 1/m², self term included.
    pub laplacian: f32,
}

impl ColourField {
    /// Adds neighbour `j`'s term, given its volume `m/ρ_j` and the poly6 gradient and Laplacian.
    #[inline]
    pub fn add(&mut self, volume_j: f32, grad_poly6: Vec3, lap_poly6: f32) {
        self.normal += grad_poly6 * volume_j;
        self.laplacian += lap_poly6 * volume_j;
    }

    /// The surface tension force density (N/m³) for these sums.
    #[inline]
    pub fn force(&self, st: &SurfaceTension) -> Vec3 {
        let n = self.normal.length();
        if n < st.threshold || n == 0.0 {
            return Vec3::ZERO;
        }
        self.normal * (-st.sigma * self.laplacian / n)
    }
}

/// The colour field's term of the acceleration pass: a force density, self term included.
pub(crate) struct Muller2003ColourField;

impl SurfaceTerm for Muller2003ColourField {
    const LANES: bool = false;
    type Sum = ColourField;

    #[inline(always)]
    fn start<K: PairKernel>(c: &Constants<'_, K>, own: &Own) -> ColourField {
        let mut colour = ColourField::default();
        colour.add(
            c.mass / own.rho,
            Vec3::ZERO,
            c.kernels.poly6.laplacian_r2(0.0),
        );
        colour
    }

    #[inline(always)]
    fn pair<K: PairKernel>(c: &Constants<'_, K>, _: &Own, n: &Neighbour, colour: &mut ColourField) {
        let poly6 = &c.kernels.poly6;
        colour.add(
            c.mass / n.rho,
            poly6.gradient_r2(n.r, n.r2),
            poly6.laplacian_r2(n.r2),
        );
    }

    #[inline(always)]
    fn finish<K: PairKernel>(c: &Constants<'_, K>, colour: ColourField, sums: &mut Sums) -> Vec3 {
        sums.force += colour.force(&c.tension);
        Vec3::ZERO
    }
}
