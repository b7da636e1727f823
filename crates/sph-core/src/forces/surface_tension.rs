//! Surface tension from the colour field, after Müller et al. (SCA 2003), eqs. (15)–(19).

use crate::math::Vec3;
use crate::scene::validate::{ABSURD, Problems};
use serde::{Deserialize, Serialize};

/// Surface tension `f = −σ ∇²c n/|n|` with the colour field `c = Σ m_j/ρ_j W_poly6` and its
/// gradient `n = ∇c`, applied only where `|n| ≥ l` (Müller et al. 2003, eqs. 15–19).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceTension {
    /// Surface tension coefficient `σ` in N/m; water is 0.0728.
    pub sigma: f32,
    /// Threshold `l` on `|∇c|` in 1/m below which a particle counts as interior; the paper uses 7.065.
    pub threshold: f32,
}

impl SurfaceTension {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.non_negative("surface_tension.sigma", self.sigma);
        p.in_range("surface_tension.threshold", self.threshold, 0.0, ABSURD);
    }
}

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
