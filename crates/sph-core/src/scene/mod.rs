//! Scenes: everything a simulation starts from, loadable from TOML and JSON.
//!
//! A scene turns on only the terms it needs: viscosity, surface tension and interaction are
//! `Option`s, and a term that is `None` costs nothing (its pass is not compiled into the step).

mod block;
mod emitter;
mod fluid;
pub mod presets;
pub mod validate;

pub use block::{Block, Region};
pub use emitter::Emitter;
pub use fluid::{DEFAULT_SPACING, Fluid, Resolution, lattice_gradient_factor, lattice_mass};

use crate::boundary::{BoundaryModel, Collider};
use crate::error::SphError;
use crate::forces::{Interaction, SurfaceTension, Viscosity};
use crate::kernel::SmoothingKernel;
use crate::math::Vec3;
use crate::pressure::{PressureForce, PressureModel};
use crate::timestep::TimeStepping;
use serde::{Deserialize, Serialize};
use std::path::Path;
use validate::Problems;

/// Particles outside this box are removed (and counted) after every step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KillBox {
    /// Lower corner, m.
    pub min: Vec3,
    /// Upper corner, m.
    pub max: Vec3,
}

impl KillBox {
    /// Whether `x` is inside (boundary included).
    #[inline]
    pub fn contains(&self, x: Vec3) -> bool {
        x.cmpge(self.min).all() && x.cmple(self.max).all()
    }
}

/// The most particles a scene may ask for unless it sets `max_particles`.
pub const DEFAULT_MAX_PARTICLES: usize = 10_000_000;

/// A complete scene description. All quantities in SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The fluid's material and resolution.
    #[serde(default)]
    pub fluid: Fluid,
    /// The state equation.
    #[serde(default)]
    pub pressure: PressureModel,
    /// How the pressure force is discretised.
    #[serde(default)]
    pub pressure_force: PressureForce,
    /// Viscosity, if on.
    #[serde(default)]
    pub viscosity: Option<Viscosity>,
    /// Surface tension, if on.
    #[serde(default)]
    pub surface_tension: Option<SurfaceTension>,
    /// The user's interaction field, if on (it can be turned on and moved later too).
    #[serde(default)]
    pub interaction: Option<Interaction>,
    /// Gravity in m/s².
    #[serde(default = "default_gravity")]
    pub gravity: Vec3,
    /// Time-step settings.
    #[serde(default)]
    pub time: TimeStepping,
    /// Regions filled with fluid at the start.
    #[serde(default)]
    pub blocks: Vec<Block>,
    /// Nozzles that pour fluid in.
    #[serde(default)]
    pub emitters: Vec<Emitter>,
    /// Rigid boundaries.
    #[serde(default)]
    pub colliders: Vec<Collider>,
    /// How the fluid feels the colliders.
    #[serde(default)]
    pub boundary: BoundaryModel,
    /// Particles that leave this box are removed.
    #[serde(default)]
    pub kill_box: Option<KillBox>,
    /// The most particles the simulation may hold (blocks, emitters and added particles).
    #[serde(default = "default_max_particles")]
    pub max_particles: usize,
}

fn default_gravity() -> Vec3 {
    Vec3::new(0.0, -9.81, 0.0)
}

fn default_max_particles() -> usize {
    DEFAULT_MAX_PARTICLES
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            fluid: Fluid::default(),
            pressure: PressureModel::default(),
            pressure_force: PressureForce::default(),
            viscosity: None,
            surface_tension: None,
            interaction: None,
            gravity: default_gravity(),
            time: TimeStepping::default(),
            blocks: Vec::new(),
            emitters: Vec::new(),
            colliders: Vec::new(),
            boundary: BoundaryModel::default(),
            kill_box: None,
            max_particles: DEFAULT_MAX_PARTICLES,
        }
    }
}

impl Scene {
    /// Parses a scene from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, SphError> {
        toml::from_str(text).map_err(|e| SphError::Parse {
            format: "TOML",
            message: e.to_string(),
        })
    }

    /// Parses a scene from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, SphError> {
        serde_json::from_str(text).map_err(|e| SphError::Parse {
            format: "JSON",
            message: e.to_string(),
        })
    }

    /// Reads a scene file: `.json` as JSON, anything else as TOML.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, SphError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SphError::Io {
            path: path.display().to_string(),
            source,
        })?;
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            Self::from_json_str(&text)
        } else {
            Self::from_toml_str(&text)
        }
    }

    /// The scene as TOML text.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise: {e}"))
    }

    /// Spacing, support, mass, radius and kernel the fluid resolves to. Call after validation.
    pub fn resolution(&self) -> Resolution {
        let default_kernel = match self.pressure {
            PressureModel::Dfsph(_) => SmoothingKernel::CubicSpline,
            _ => SmoothingKernel::Poly6,
        };
        self.fluid.resolve(self.block_volume(), default_kernel)
    }

    /// The total volume of the blocks in m³.
    pub fn block_volume(&self) -> f32 {
        self.blocks.iter().map(Block::volume).sum()
    }

    /// Checks every field and returns all problems at once, with their allowed ranges.
    pub fn validate(&self) -> Result<(), SphError> {
        let mut p = Problems::default();
        self.fluid.validate(&mut p);
        self.pressure.validate(&mut p);
        if self.pressure.dfsph().is_some() && self.pressure_force == PressureForce::Muller2003 {
            p.push(
                "pressure_force",
                "`muller2003` (the paper's eq. 10) applies to the state equations only: DFSPH \
                 has its own symmetric pressure force; leave pressure_force out",
            );
        }
        if self.pressure.dfsph().is_some()
            && self.boundary == BoundaryModel::Collide
            && !self.colliders.is_empty()
        {
            p.push(
                "boundary",
                "DFSPH needs boundary = \"particles\" to feel its colliders: with the projection \
                 alone its pressure cannot see the walls, particles pressed into a corner meet at \
                 one point, and the solve diverges (a settling tank went non-finite at 0.06 s); \
                 set boundary = \"particles\", or use a state equation",
            );
        }
        if let Some(v) = &self.viscosity {
            v.validate(&mut p);
        }
        if let Some(s) = &self.surface_tension {
            s.validate(&mut p);
        }
        if let Some(i) = &self.interaction {
            i.validate("interaction", &mut p);
        }
        p.finite_vec("gravity", self.gravity);
        self.time.validate(&mut p);
        for (i, b) in self.blocks.iter().enumerate() {
            b.validate(&format!("blocks[{i}]"), &mut p);
        }
        let volume = self.block_volume();
        if self.fluid.particles.is_some() && (volume.is_nan() || volume <= 0.0) {
            p.push(
                "fluid.particles",
                "needs at least one block to spread the particles over",
            );
        }
        for (i, e) in self.emitters.iter().enumerate() {
            e.validate(&format!("emitters[{i}]"), self.fluid.spacing, &mut p);
        }
        for (i, c) in self.colliders.iter().enumerate() {
            c.validate(&format!("colliders[{i}]"), &mut p);
        }
        if let Some(k) = &self.kill_box {
            p.finite_vec("kill_box.min", k.min);
            p.finite_vec("kill_box.max", k.max);
            if !k.min.cmplt(k.max).all() {
                p.push(
                    "kill_box.max",
                    format!("must exceed min {} in every component", k.min),
                );
            }
        }
        p.in_range("max_particles", self.max_particles as f32, 0.0, 1e9);
        if p.is_empty() {
            self.validate_counts(&mut p);
        }
        p.into_result()
    }

    /// The particle count, checked only once sizes are known to be sane.
    fn validate_counts(&self, p: &mut Problems) {
        let r = self.resolution();
        let blocks: f64 = self
            .blocks
            .iter()
            .map(|b| b.estimated_particles(r.spacing))
            .sum();
        if blocks > self.max_particles as f64 {
            p.push(
                "blocks",
                format!(
                    "would hold about {blocks:.3e} particles at spacing {} m, more than \
                     max_particles = {}",
                    r.spacing, self.max_particles
                ),
            );
        }
        if !(r.mass.is_finite() && r.mass > 0.0) {
            p.push(
                "fluid.mass",
                format!("resolves to {} kg: check spacing and density", r.mass),
            );
        }
    }
}
