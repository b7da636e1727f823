//! Surface tension: the colour field of Müller et al. (SCA 2003), eqs. (15)–(19), the
//! cohesion and curvature forces of Akinci, Akinci & Teschner (*Versatile surface tension and
//! adhesion for SPH fluids*, SIGGRAPH Asia 2013), or the continuum surface force of Brackbill,
//! Kothe & Zemach (J. Comput. Phys. 1992), one file each with its term of the acceleration
//! pass; this file holds the settings a scene chooses them with.

pub(crate) mod akinci2013;
pub(crate) mod brackbill1992;
pub(crate) mod muller2003_colour_field;

use crate::problems::{ABSURD, Problems};
use serde::{Deserialize, Serialize};

/// Surface tension with coefficient `σ`, by one of three models.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceTension {
    /// Surface tension coefficient `σ` in N/m; water is 0.0728.
    pub sigma: f32,
    /// Müller's threshold `l` on `|∇c|` in 1/m below which a particle counts as interior; the
    /// paper uses 7.065. Unused by the other models.
    #[serde(default = "default_threshold")]
    pub threshold: f32,
    /// The model; Müller's colour field by default.
    #[serde(default)]
    pub model: SurfaceTensionModel,
}

fn default_threshold() -> f32 {
    7.065
}

/// How surface tension is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceTensionModel {
    /// `f = −σ ∇²c n/|n|` with the colour field `c = Σ m_j/ρ_j W_poly6` and `n = ∇c`, applied
    /// only where `|n| ≥ l` (Müller et al. 2003, eqs. 15–19). Cheap, but not pairwise: it does
    /// not conserve momentum and, where it dominates (a small drop without gravity), it feeds
    /// energy into surface particles.
    #[default]
    Muller2003,
    /// Pairwise cohesion `−γ m_i m_j C(r) r̂` plus curvature `−γ m_i (n_i − n_j)` with
    /// `n_i = h Σ m_j/ρ_j ∇W_poly6`, both scaled by `2ρ₀/(ρ_i + ρ_j)` (Akinci et al. 2013).
    /// Conserves momentum. `γ = 8σ/(πρ₀² ∫C(r)r⁴dr)`, the value for which the cohesion's
    /// surface energy of a cut through uniform fluid is `σ`.
    Akinci2013,
    /// The continuum surface force `σκ∇c/J` of Brackbill et al. (1992), with the curvature
    /// fitted to the surface band's normals and `J` the colour gradient's sum across a flat
    /// lattice (`forces/surface_tension/brackbill1992.rs`); its sum over each body of fluid is
    /// removed, so momentum is conserved drop by drop.
    Brackbill1992,
}

impl SurfaceTension {
    /// Müller's colour-field surface tension with threshold `l` (1/m).
    pub fn muller2003(sigma: f32, threshold: f32) -> Self {
        Self {
            sigma,
            threshold,
            model: SurfaceTensionModel::Muller2003,
        }
    }

    /// Akinci's cohesion and curvature surface tension.
    pub fn akinci2013(sigma: f32) -> Self {
        Self {
            sigma,
            threshold: default_threshold(),
            model: SurfaceTensionModel::Akinci2013,
        }
    }

    /// Brackbill's continuum surface force.
    pub fn brackbill1992(sigma: f32) -> Self {
        Self {
            sigma,
            threshold: default_threshold(),
            model: SurfaceTensionModel::Brackbill1992,
        }
    }
}

impl SurfaceTension {
    pub(crate) fn validate(&self, p: &mut Problems) {
        p.non_negative("surface_tension.sigma", self.sigma);
        p.in_range("surface_tension.threshold", self.threshold, 0.0, ABSURD);
    }
}
