//! Scenes: everything a simulation starts from, loadable from TOML and JSON.
//!
//! A scene turns on only the terms it needs: viscosity, surface tension and interaction are
//! `Option`s, and a term that is `None` costs nothing (its pass is not compiled into the step).

mod block;
mod emitter;
pub mod presets;
/// The problem collector and message formatting, kept here under its old name.
pub use crate::problems as validate;

pub use crate::fluid::{
    DEFAULT_SPACING, Fluid, MASS_TOLERANCE, Resolution, lattice_gradient_factor, lattice_mass,
};
pub use block::{Block, Region};
pub use emitter::Emitter;

use crate::boundary::{BoundaryModel, Collider};
use crate::error::SphError;
use crate::forces::{ArtificialViscosity, Interaction, SurfaceTension, Viscosity};
use crate::kernel::SmoothingKernel;
use crate::math::Vec3;
use crate::problems::{Problems, show, show_count};
use crate::solver::MAX_PBF_CFL;
use crate::solver::PressureModel;
use crate::state_equation::PressureForce;
use crate::timestep::TimeStepping;
use crate::timestep::{self, LimitInputs, MAX_ACOUSTIC_CFL, TimeStepLimit};
use serde::{Deserialize, Serialize};
use std::path::Path;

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

/// The most particles a scene or an emitter may ask for at all: ids are 32-bit.
pub const MAX_COUNT: usize = 1_000_000_000;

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
    /// Monaghan's artificial viscosity between approaching particles, if on (state equations).
    #[serde(default)]
    pub artificial_viscosity: Option<ArtificialViscosity>,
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
    /// The most particles the simulation may hold: its fluid (blocks, emitters and added
    /// particles) and its colliders' boundary particles together.
    #[serde(default = "default_max_particles")]
    pub max_particles: usize,
}

fn default_gravity() -> Vec3 {
    Vec3::new(0.0, -(crate::constants::GRAVITY as f32), 0.0)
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
            artificial_viscosity: None,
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
            message: bounded_message(&e.to_string()),
        })
    }

    /// Parses a scene from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, SphError> {
        serde_json::from_str(text).map_err(|e| SphError::Parse {
            format: "JSON",
            message: bounded_message(&e.to_string()),
        })
    }

    /// Reads a scene file of at most [`MAX_FILE_BYTES`]: `.json` as JSON, anything else as TOML.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, SphError> {
        let path = path.as_ref();
        let text = read_bounded(path).map_err(|source| SphError::Io {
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
        self.fluid
            .resolve(self.block_volume(), SmoothingKernel::default())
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
        self.validate_pairing(&mut p);
        self.validate_terms(&mut p);
        self.validate_stepping(&mut p);
        self.validate_contents(&mut p);
        if p.is_empty() {
            self.validate_counts(&mut p);
        }
        p.into_result()
    }

    /// The combinations of solver, pressure force and boundary model that cannot work.
    fn validate_pairing(&self, p: &mut Problems) {
        if !self.pressure.has_state_equation() && self.pressure_force == PressureForce::Muller2003 {
            p.push(
                "pressure_force",
                "`muller2003` (the paper's eq. 10) applies to the state equations only: DFSPH \
                 has its own symmetric pressure force and PBF moves positions; leave \
                 pressure_force out",
            );
        }
        if self.pressure_force == PressureForce::Muller2003
            && self.pressure.has_state_equation()
            && self.boundary == BoundaryModel::Particles
            && !self.colliders.is_empty()
        {
            p.push(
                "pressure_force",
                "`muller2003` (the paper's eq. 10) goes with the paper's walls: with boundary \
                 particles its spiky gradient, which is not the density kernel's, never lets a \
                 tank at rest settle (8,000 particles kept 0.15 J, 2 m/s, after 1 s); set \
                 boundary = \"collide\", or leave pressure_force out",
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
        if self.pressure.pbf().is_some()
            && self.boundary == BoundaryModel::Collide
            && !self.colliders.is_empty()
        {
            p.push(
                "boundary",
                "PBF needs boundary = \"particles\" to feel its colliders: with the projection \
                 alone the walls add no density, a particle pressed against a wall is corrected \
                 only along it, and the 0.4 m dam break flung particles at 30–100 m/s; set \
                 boundary = \"particles\", or use a state equation",
            );
        }
    }

    /// The optional terms' settings, and gravity.
    fn validate_terms(&self, p: &mut Problems) {
        if let Some(v) = &self.viscosity {
            v.validate(p);
            if v.no_slip && v.mu == 0.0 {
                p.push(
                    "viscosity.no_slip",
                    "holds the fluid with the viscosity mu, which is 0; set mu or leave no_slip out",
                );
            }
            if v.no_slip && self.boundary == BoundaryModel::Collide {
                p.push(
                    "viscosity.no_slip",
                    "holds the fluid with the walls' boundary particles, which the projection \
                     has none of; set boundary = \"particles\" or leave no_slip out",
                );
            }
        }
        if let Some(a) = &self.artificial_viscosity {
            a.validate(p);
            if self.pressure.speed_of_sound().is_none() {
                p.push(
                    "artificial_viscosity",
                    "scales with a state equation's speed of sound, which DFSPH and PBF have \
                     none of; leave it out (they hold density without bouncing)",
                );
            }
        }
        if let Some(s) = &self.surface_tension {
            s.validate(p);
        }
        if self.pressure.pbf().is_some() {
            self.validate_pbf_terms(p);
        }
        if let Some(i) = &self.interaction {
            i.validate("interaction", p);
        }
        p.finite_vec("gravity", self.gravity);
    }

    /// PBF takes only external forces before its prediction; the terms that need neighbours at
    /// the step's start are refused rather than computed on lists it does not build.
    fn validate_pbf_terms(&self, p: &mut Problems) {
        if self.viscosity.is_some() {
            p.push(
                "viscosity",
                "PBF smooths velocities with XSPH (pressure.xsph, 0.01 by default) instead of a \
                 viscous force; leave viscosity out, or use DFSPH or a state equation",
            );
        }
        if self.surface_tension.is_some() {
            p.push(
                "surface_tension",
                "PBF's cohesion is its tensile correction (pressure.tensile_k); leave \
                 surface_tension out, or use DFSPH or a state equation",
            );
        }
    }

    /// The time-stepping settings, and the CFL factor each solver allows.
    fn validate_stepping(&self, p: &mut Problems) {
        self.time.validate(p);
        if self.pressure.speed_of_sound().is_some() && self.time.cfl > MAX_ACOUSTIC_CFL {
            p.push(
                "time.cfl",
                format!(
                    "must be at most {MAX_ACOUSTIC_CFL} with a state equation, got {}: above it \
                     the acoustic step passes the largest stable one measured (0.82 at k = 10⁶)",
                    show(self.time.cfl)
                ),
            );
        }
        if self.pressure.dfsph().is_some() && self.time.cfl > 1.0 {
            p.push(
                "time.cfl",
                format!(
                    "must be at most 1 with DFSPH, got {}: its density solve corrects one step's \
                     compression, and a particle carried past its diameter makes more than the \
                     solve's iterations remove; PBF allows up to {MAX_PBF_CFL}",
                    show(self.time.cfl)
                ),
            );
        }
    }

    /// Blocks, emitters, colliders, the kill box and the particle cap.
    fn validate_contents(&self, p: &mut Problems) {
        for (i, b) in self.blocks.iter().enumerate() {
            b.validate(&format!("blocks[{i}]"), p);
        }
        let volume = self.block_volume();
        if self.fluid.particles.is_some() && (volume.is_nan() || volume <= 0.0) {
            p.push(
                "fluid.particles",
                "needs at least one block to spread the particles over",
            );
        }
        for (i, e) in self.emitters.iter().enumerate() {
            e.validate(&format!("emitters[{i}]"), self.fluid.spacing, p);
        }
        for (i, c) in self.colliders.iter().enumerate() {
            c.validate(&format!("colliders[{i}]"), p);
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
        p.in_range(
            "max_particles",
            self.max_particles as f32,
            0.0,
            MAX_COUNT as f32,
        );
    }

    /// The particle counts, the support, the reach and the steps, checked only once sizes are
    /// known to be sane: each bounds the work or memory a simulation of the scene can take.
    fn validate_counts(&self, p: &mut Problems) {
        let (spacing, support) = self.fluid.spacing_and_support(self.block_volume());
        let ratio = support / spacing;
        if !(ratio > 1.0 && ratio <= MAX_SUPPORT_RATIO) {
            p.push(
                "fluid.support_radius",
                format!(
                    "is {} spacings of {} m: the support must span more than one spacing and at \
                     most {MAX_SUPPORT_RATIO} (about 4,000 neighbours)",
                    show(ratio),
                    show(spacing)
                ),
            );
            return;
        }
        // Folded from +0.0: `Sum` of nothing is −0.0, which a message would print.
        let blocks = self
            .blocks
            .iter()
            .map(|b| b.estimated_particles(spacing))
            .fold(0.0, |a, b| a + b);
        let samples = self.estimated_boundary_particles(spacing);
        if blocks > self.max_particles as f64 {
            p.push(
                "blocks",
                format!(
                    "would hold about {} particles at spacing {} m, more than max_particles = {}",
                    show_count(blocks),
                    show(spacing),
                    self.max_particles
                ),
            );
            return;
        }
        if blocks + samples > self.max_particles as f64 {
            p.push(
                "max_particles",
                format!(
                    "is {}, but at spacing {} m the blocks would hold about {} particles and the \
                     colliders' boundary particles about {}: coarsen the spacing or raise \
                     max_particles",
                    self.max_particles,
                    show(spacing),
                    show_count(blocks),
                    show_count(samples)
                ),
            );
            return;
        }
        let budget = self
            .emitters
            .iter()
            .map(|e| e.max_particles as f64)
            .fold(0.0, |a, b| a + b);
        let most = (blocks + budget).min(self.max_particles as f64);
        crate::memory::check(most, samples, p);
        self.validate_reach(spacing, p);
        let r = self.resolution();
        if !(r.mass.is_finite() && r.mass > 0.0) {
            p.push(
                "fluid.mass",
                format!("resolves to {} kg: check spacing and density", show(r.mass)),
            );
        }
        self.validate_mass(&r, p);
        self.validate_kernels(&r, p);
        self.validate_rest_steps(&r, p);
    }

    /// A `mass` the user set must start the blocks within [`MASS_TOLERANCE`] of the rest
    /// density: the state equations' limits assume the fluid near it (Tait's sound speed grows
    /// as `(ρ/ρ₀)³`), and 1000 kg particles at a 2 cm spacing overflowed f32 pressure on the
    /// first substep.
    fn validate_mass(&self, r: &Resolution, p: &mut Problems) {
        let Some(mass) = self.fluid.mass else { return };
        let kernel = crate::kernel::DensityKernel::new(r.kernel, r.support_radius);
        let calibrated = lattice_mass(r.rest_density, r.spacing, &kernel);
        let ratio = mass / calibrated;
        if !(ratio.is_finite() && (ratio - 1.0).abs() <= MASS_TOLERANCE) {
            p.push(
                "fluid.mass",
                format!(
                    "{} kg starts the fluid at {} times rest_density on its {} m lattice; \
                     allowed: within {} % of {} kg (leave mass out to use that)",
                    show(mass),
                    show(ratio),
                    show(r.spacing),
                    show(100.0 * MASS_TOLERANCE),
                    show(calibrated)
                ),
            );
        }
    }

    /// Surface tension reads the poly6 kernel (Akinci's also the cohesion kernel), whose f32
    /// normalisations grow as `h⁻⁹`: under a support of about 70 µm they overflow, and every
    /// colour gradient was NaN, found only at the first step as "forces overflowed f32".
    fn validate_kernels(&self, r: &Resolution, p: &mut Problems) {
        let Some(tension) = &self.surface_tension else {
            return;
        };
        let h = r.support_radius;
        let k = crate::kernel::Kernels::new(h, r.kernel);
        let half = crate::math::Vec3::new(0.5 * h, 0.0, 0.0);
        let mut values = vec![
            k.poly6.value_r2(0.0),
            k.poly6.gradient_r2(half, 0.25 * h * h).x,
            k.poly6.laplacian_r2(0.0),
        ];
        if tension.model == crate::forces::SurfaceTensionModel::Akinci2013 {
            values.push(k.cohesion.value(0.5 * h));
        }
        if values.iter().all(|v| v.is_finite()) {
            return;
        }
        // The poly6 gradient's coefficient, 6 W(0) h⁶ ∝ h⁻⁹ and the largest, at f32's limit.
        let unit = f64::from(crate::kernel::Poly6::new(1.0).value_r2(0.0));
        let least = (6.0 * unit / f64::from(f32::MAX)).powf(1.0 / 9.0);
        p.push(
            "surface_tension",
            format!(
                "needs a support radius of at least {} m, got {} m (spacing {} m): the poly6 \
                 kernel's h⁻⁹ normalisation overflows f32 below it; coarsen the spacing or \
                 leave surface_tension out",
                show(1.01 * least as f32),
                show(h),
                show(r.spacing)
            ),
        );
    }

    /// About how many boundary particles the colliders will take for a fluid of spacing `d`
    /// (m): one per square of the samples' spacing (none with the projection alone).
    fn estimated_boundary_particles(&self, d: f32) -> f64 {
        if self.boundary != BoundaryModel::Particles {
            return 0.0;
        }
        let db = f64::from(crate::boundary::SAMPLE_FRACTION * d);
        self.colliders
            .iter()
            .map(|c| f64::from(c.shape.area()) / (db * db))
            .fold(0.0, |a, b| a + b)
    }

    /// Positions are f32: at `x` metres from the origin they are `x·2⁻²³` apart. The scene must
    /// keep them [`RESOLVED`] of the spacing `d` (m) apart or finer wherever it puts fluid or
    /// a collider's frame.
    fn validate_reach(&self, d: f32, p: &mut Problems) {
        let farthest = RESOLVED * d / f32::EPSILON;
        let mut check = |field: String, reach: f32| {
            if reach > farthest {
                p.push(
                    field,
                    format!(
                        "reaches {} m from the origin, where f32 positions are {} m apart, {} of \
                         the spacing {} m: at this spacing the scene must stay within {} m of \
                         the origin (move it closer)",
                        show(reach),
                        show(reach * f32::EPSILON),
                        show(reach * f32::EPSILON / d),
                        show(d),
                        show(farthest)
                    ),
                );
            }
        };
        for (i, b) in self.blocks.iter().enumerate() {
            let (lo, hi) = b.bounds();
            check(format!("blocks[{i}]"), lo.abs().max(hi.abs()).max_element());
        }
        for (i, e) in self.emitters.iter().enumerate() {
            check(
                format!("emitters[{i}].origin"),
                e.origin.abs().max_element() + e.radius,
            );
        }
        for (i, c) in self.colliders.iter().enumerate() {
            check(
                format!("colliders[{i}].translation"),
                c.translation.abs().max_element() + c.shape.reach(),
            );
        }
    }

    /// The steps the scene allows at rest, with its blocks' and emitters' speeds and its body
    /// forces, must be at least `time.min_dt`: else every `advance` would crawl and stop.
    fn validate_rest_steps(&self, r: &Resolution, p: &mut Problems) {
        let speeds = self
            .blocks
            .iter()
            .map(|b| b.velocity.length())
            .chain(self.emitters.iter().map(|e| e.speed));
        let max_speed = speeds.fold(0.0, f32::max);
        let rho0 = r.rest_density;
        let interaction = self.interaction.map_or(0.0, |i| i.max_acceleration());
        let inputs = LimitInputs {
            h: r.support_radius,
            spacing: r.spacing,
            speed_of_sound: self.pressure.speed_of_sound(),
            max_speed,
            max_acceleration: self.gravity.length() + interaction,
            kinematic_viscosity: self.viscosity.map(|v| v.mu / rho0),
            sigma_over_rho: self.surface_tension.map(|s| s.sigma / rho0),
        };
        let min_dt = self.time.min_dt;
        for (limit, dt) in timestep::limits(&self.time, &inputs) {
            if dt >= min_dt {
                continue;
            }
            let cause = match limit {
                TimeStepLimit::Acoustic if self.pressure.speed_of_sound() > Some(max_speed) => {
                    "the pressure's speed of sound (pressure.speed_of_sound or stiffness)"
                }
                TimeStepLimit::Acoustic | TimeStepLimit::VelocityCfl => {
                    "the fastest block velocity or emitter speed"
                }
                TimeStepLimit::Viscous => "viscosity.mu",
                TimeStepLimit::Capillary => "surface_tension.sigma",
                _ if interaction > self.gravity.length() => "interaction.strength",
                _ => "gravity",
            };
            p.push(
                "time.min_dt",
                format!(
                    "is {} s, but with {cause} the {limit} limit allows steps of {} s at spacing \
                     {} m: the scene could not be stepped; lower that value, coarsen the \
                     spacing, or lower time.min_dt",
                    show(min_dt),
                    show(dt),
                    show(r.spacing)
                ),
            );
        }
    }

    /// A hash of the whole scene (SHA-256 of its JSON, as `sha256:` and hex digits): the same
    /// scene gives the same hash on every machine, and any edit changes it.
    pub fn hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let json = serde_json::to_string(self).unwrap_or_default();
        let digest = Sha256::digest(json.as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        format!("sha256:{hex}")
    }
}

/// The largest scene or checkpoint file read, bytes (256 MiB: a checkpoint of a million
/// particles in JSON takes about 90 MB).
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// A text file of at most [`MAX_FILE_BYTES`], read without reading further: `/dev/zero` or a
/// runaway file is an error, not all of memory.
pub fn read_bounded(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    let mut text = String::new();
    file.take(MAX_FILE_BYTES + 1).read_to_string(&mut text)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "larger than the {} MiB a scene or checkpoint may be",
                MAX_FILE_BYTES >> 20
            ),
        ));
    }
    Ok(text)
}

/// A parser's message cut to at most 20 lines of at most 200 characters each: a parser quotes
/// the line it failed on, and a 100 MB line of garbage made a 200 MB message.
pub fn bounded_message(message: &str) -> String {
    const LINES: usize = 20;
    const WIDTH: usize = 200;
    let mut out: Vec<String> = message
        .lines()
        .take(LINES)
        .map(|line| match line.char_indices().nth(WIDTH) {
            Some((cut, _)) => format!("{}…", &line[..cut]),
            None => line.to_owned(),
        })
        .collect();
    if message.lines().nth(LINES).is_some() {
        out.push("…".to_owned());
    }
    out.join("\n")
}

/// The widest support a scene may ask for, in spacings.
pub const MAX_SUPPORT_RATIO: f32 = 10.0;

/// The finest fraction of the spacing that f32 positions must resolve everywhere in a scene
/// (positions `x·2⁻²³` apart at `x` m from the origin): a block at 1e5 m with a 0.01 m spacing,
/// where they are 0.78 spacings apart, ended with 54 particles at one point; at this bound the
/// neighbours' offsets carry 0.1 % rounding.
pub const RESOLVED: f32 = 1e-3;
