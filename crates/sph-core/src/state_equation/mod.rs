//! State equations (pressure from density, and the speed of sound each implies) and the two
//! discretisations of the pressure force, one file per paper: Müller et al. 2003 (the ideal gas
//! and the spiky force), Becker & Teschner 2007 (Tait) and Monaghan 1992 (the symmetric force).

mod becker2007_tait;
mod monaghan1992;
mod muller2003;

pub use becker2007_tait::Tait;
pub(crate) use monaghan1992::Monaghan1992Force;
pub use muller2003::Muller2003;
pub(crate) use muller2003::Muller2003Force;

use serde::{Deserialize, Serialize};

/// How the pressure force is discretised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureForce {
    /// `a_i = −Σ m (p_i/ρ_i² + p_j/ρ_j²) ∇W_poly6` (Monaghan, *Smoothed particle
    /// hydrodynamics*, ARA&A 1992): the gradient of the kernel the density is summed with, in
    /// the form that follows from the density sum by a variational principle. It recovers `∇p`
    /// in the bulk, conserves momentum and does no work that compression did not store, so a
    /// stiff state equation stays stable and a tank at rest has the hydrostatic pressure.
    #[default]
    Monaghan1992,
    /// `f_i = −Σ m (p_i + p_j)/(2ρ_j) ∇W_spiky` (Müller et al. 2003, eq. 10). In the bulk the
    /// `p_i` half of the sum vanishes, so it exerts only `∇p/2` (the same form with the poly6
    /// gradient left a settled tank at 1.56× the hydrostatic bottom pressure). The spiky
    /// gradient is not that of the density kernel, so pressure can create energy (two blocks
    /// colliding at 1 m/s with Tait, c = 15 m/s, gain 28 % kinetic energy). Faithful to the paper
    /// and fine with its soft stiffness k ≈ 3.
    Muller2003,
}
