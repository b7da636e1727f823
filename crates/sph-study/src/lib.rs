//! # sph-study
//!
//! The speed–accuracy study of sphfluid: validation benchmarks run over a grid of settings, each
//! run reporting what it cost and how far it is from experiment or theory; the stability sweeps
//! ([`stability`]); the Pareto fronts ([`pareto`]); the measuring helpers the benchmarks and
//! the tests share ([`measure`]); and the report writers ([`report`], the plots and
//! [`run_study`], which `sphfluid study` and `sphfluid.study` call).
//!
//! A [`Case`] is one benchmark at one setting of every knob; [`run_case`] runs it and returns
//! an [`Outcome`]. Runs are independent and deterministic (the metrics of a case are the same on
//! any machine with any thread count; only the costs vary), so a study can be spread over
//! processes or machines and merged.

mod dam_break;
mod droplet;
mod hydrostatic;
pub mod measure;
pub mod pareto;
mod plot;
pub mod reference;
pub mod report;
mod run;
pub mod stability;

pub use report::Findings;
pub use run::{StudyError, run_case_measured, run_study, write};

use serde::{Deserialize, Serialize};
use sph_core::boundary::BoundaryModel;
use sph_core::error::SphError;
use sph_core::forces::SurfaceTensionModel;
use sph_core::kernel::SmoothingKernel;
use sph_core::pressure::{Dfsph, Muller2003, Pbf, PressureModel, Tait};
use sph_core::problems::Problems;
use sph_core::{Scene, Simulation};
use std::collections::BTreeMap;
use std::fmt;
use std::time::Instant;

/// A validation scene with a known answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Benchmark {
    /// Martin & Moyce's collapsing column (n² = 2), scored against the experiment for T ≤ 3.
    DamBreak,
    /// Water settling in a closed tank, scored against hydrostatic theory.
    Hydrostatic,
    /// A free drop without gravity oscillating in Rayleigh's n = 2 mode.
    Droplet,
    /// A cube of water without gravity pulled toward a sphere by surface tension.
    CubeToSphere,
}

impl Benchmark {
    /// Every benchmark, in study order.
    pub const ALL: [Self; 4] = [
        Self::DamBreak,
        Self::Hydrostatic,
        Self::Droplet,
        Self::CubeToSphere,
    ];

    /// The snake_case name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::DamBreak => "dam_break",
            Self::Hydrostatic => "hydrostatic",
            Self::Droplet => "droplet",
            Self::CubeToSphere => "cube_to_sphere",
        }
    }

    /// What [`Case::resolution`] counts for this benchmark.
    pub fn resolution_meaning(self) -> &'static str {
        match self {
            Self::DamBreak => "particles across the column's width a",
            Self::Hydrostatic => "particles across the water's height",
            Self::Droplet | Self::CubeToSphere => "particles across the drop's radius",
        }
    }

    /// Whether the scene has walls (the drops have none, and surface tension instead).
    pub fn has_walls(self) -> bool {
        matches!(self, Self::DamBreak | Self::Hydrostatic)
    }
}

/// The pressure solvers the study compares, each tuned to the benchmark's characteristic speed
/// `v` (free fall `√(2gH)` for the gravity scenes, the capillary `√(2σ/(ρ₀R))` for the drops).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// Müller's gas `p = k(ρ − ρ₀)` with `k = (5v)²`: density varies by about 4 %.
    MullerSoft,
    /// Müller's gas with `k = (20v)²`: about 0.25 %.
    MullerStiff,
    /// Tait's equation with `c = 10v`: about 1 %.
    Tait,
    /// DFSPH to 0.1 % mean density error and 1 % divergence error.
    DfsphLoose,
    /// DFSPH to SPlisHSPlasH's defaults, 0.01 % and 0.1 %.
    DfsphTight,
    /// Position Based Fluids at the paper's settings (4 iterations), XSPH for viscosity: the
    /// real-time solver. No drops: it takes no surface tension.
    Pbf,
}

impl Solver {
    /// Every solver, in study order.
    pub const ALL: [Self; 6] = [
        Self::MullerSoft,
        Self::MullerStiff,
        Self::Tait,
        Self::DfsphLoose,
        Self::DfsphTight,
        Self::Pbf,
    ];

    /// The snake_case name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::MullerSoft => "muller_soft",
            Self::MullerStiff => "muller_stiff",
            Self::Tait => "tait",
            Self::DfsphLoose => "dfsph_loose",
            Self::DfsphTight => "dfsph_tight",
            Self::Pbf => "pbf",
        }
    }

    /// The pressure model for characteristic speed `v` (m/s).
    pub fn pressure(self, v: f32) -> PressureModel {
        let muller = |c: f32| {
            PressureModel::Muller2003(Muller2003 {
                stiffness: c * c,
                allow_negative: false,
            })
        };
        match self {
            Self::MullerSoft => muller(5.0 * v),
            Self::MullerStiff => muller(20.0 * v),
            Self::Tait => PressureModel::Tait(Tait {
                speed_of_sound: 10.0 * v,
                gamma: 7.0,
                allow_negative: false,
            }),
            Self::DfsphLoose => PressureModel::Dfsph(Dfsph {
                density_tolerance: 1e-3,
                divergence_tolerance: 1e-2,
                ..Dfsph::default()
            }),
            Self::DfsphTight => PressureModel::Dfsph(Dfsph::default()),
            Self::Pbf => PressureModel::Pbf(Pbf::default()),
        }
    }

    /// Whether the solver can do without boundary particles (DFSPH and PBF cannot see walls
    /// without).
    pub fn can_collide(self) -> bool {
        !matches!(self, Self::DfsphLoose | Self::DfsphTight | Self::Pbf)
    }

    /// Whether the solver runs `benchmark`: PBF has no surface tension for the drops.
    pub fn runs(self, benchmark: Benchmark) -> bool {
        self != Self::Pbf || benchmark.has_walls()
    }
}

/// One run of the study: a benchmark at one setting of every knob.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// The validation scene.
    pub benchmark: Benchmark,
    /// Particles across the benchmark's length ([`Benchmark::resolution_meaning`]), 2 to 200.
    pub resolution: u32,
    /// The pressure solver.
    pub solver: Solver,
    /// The CFL factor `λ` (acoustic for the state equations, velocity for DFSPH), in (0, 1].
    pub cfl: f32,
    /// Support radius over spacing `h/d`, 1.2 to 4.
    pub support_ratio: f32,
    /// How the fluid feels the walls (ignored by the drops, which have none).
    pub boundary: BoundaryModel,
    /// The surface tension model of the drops (ignored by the others, which have none).
    pub surface_tension: SurfaceTensionModel,
    /// The kernel of density and pressure; the scene's default (Wendland C2) when absent.
    #[serde(default)]
    pub kernel: Option<SmoothingKernel>,
    /// The walled benchmarks' dynamic viscosity `μ` in Pa·s in place of their preset's (0.01 for
    /// the dam break, 0.1 for the tank); not for PBF or the drops.
    #[serde(default)]
    pub viscosity: Option<f32>,
    /// Whether the walls hold the fluid back with that viscosity (no-slip walls); boundary
    /// particles only, not for PBF or the drops.
    #[serde(default)]
    pub no_slip: bool,
    /// The dam break's tank depth across the flow over the column width `a` (a 3D tank, side
    /// walls included); a slab four spacings deep when absent.
    #[serde(default)]
    pub depth: Option<f32>,
}

impl Case {
    /// The benchmark at `resolution` with `solver` and every other knob at its default.
    pub fn new(benchmark: Benchmark, resolution: u32, solver: Solver) -> Self {
        Self {
            benchmark,
            resolution,
            solver,
            cfl: 0.4,
            support_ratio: 2.0,
            boundary: BoundaryModel::default(),
            surface_tension: SurfaceTensionModel::Akinci2013,
            kernel: None,
            viscosity: None,
            no_slip: false,
            depth: None,
        }
    }

    /// Checks every knob, naming the ones out of range.
    pub fn validate(&self) -> Result<(), SphError> {
        let mut p = Problems::default();
        if !(2..=200).contains(&self.resolution) {
            p.push(
                "case.resolution",
                format!(
                    "must be a whole number from 2 to 200, got {}",
                    self.resolution
                ),
            );
        }
        p.in_range("case.cfl", self.cfl, 1e-3, 1.0);
        p.in_range("case.support_ratio", self.support_ratio, 1.2, 4.0);
        self.validate_walls(&mut p);
        p.into_result()
    }

    /// The wall knobs apply only where there are walls and a viscosity to hold them with.
    fn validate_walls(&self, p: &mut Problems) {
        let viscous = self.benchmark.has_walls() && self.solver != Solver::Pbf;
        if let Some(mu) = self.viscosity {
            p.in_range("case.viscosity", mu, 0.0, 1e3);
            if !viscous {
                p.push(
                    "case.viscosity",
                    "applies to the dam break and the tank with a solver other than PBF",
                );
            }
        }
        if self.no_slip && !(viscous && self.boundary == BoundaryModel::Particles) {
            p.push(
                "case.no_slip",
                "applies to the dam break and the tank with boundary particles and a solver \
                 other than PBF",
            );
        }
        if let Some(depth) = self.depth {
            p.in_range("case.depth", depth, 0.05, 4.0);
            if self.benchmark != Benchmark::DamBreak {
                p.push("case.depth", "applies to the dam break only");
            }
            // A tank shallower than two spacings has no room for the column's particles.
            let least = 2.0 / self.resolution.max(1) as f32;
            if depth.is_finite() && depth < least {
                p.push(
                    "case.depth",
                    format!(
                        "must be at least two spacings at resolution {}, {least}, got {depth}",
                        self.resolution
                    ),
                );
            }
        }
    }

    /// A short label naming every knob that applies, e.g. `dam_break/12/tait/cfl0.4/h2/collide`
    /// or `droplet/7/tait/cfl0.4/h2/akinci2013`, then the knobs away from their defaults: the
    /// kernel (`…/particles/cubic_spline`), the viscosity (`…/mu0.001`), no-slip walls
    /// (`…/noslip`) and the dam break's depth (`…/depth1`).
    pub fn label(&self) -> String {
        let boundary = match (self.surface_tension_name(), self.boundary) {
            (Some(model), _) => model,
            (None, BoundaryModel::Collide) => "collide",
            (None, BoundaryModel::Particles) => "particles",
        };
        let kernel = match self.kernel {
            None => "",
            Some(SmoothingKernel::Poly6) => "/poly6",
            Some(SmoothingKernel::CubicSpline) => "/cubic_spline",
            Some(SmoothingKernel::WendlandC2) => "/wendland_c2",
        };
        let viscosity = self
            .viscosity
            .map_or(String::new(), |mu| format!("/mu{mu}"));
        let no_slip = if self.no_slip { "/noslip" } else { "" };
        let depth = self.depth.map_or(String::new(), |k| format!("/depth{k}"));
        format!(
            "{}/{}/{}/cfl{}/h{}/{}{kernel}{viscosity}{no_slip}{depth}",
            self.benchmark.name(),
            self.resolution,
            self.solver.name(),
            self.cfl,
            self.support_ratio,
            boundary
        )
    }

    /// The drops' surface tension model as files name it; `None` for the walled benchmarks,
    /// which have none.
    pub fn surface_tension_name(&self) -> Option<&'static str> {
        if self.benchmark.has_walls() {
            return None;
        }
        Some(match self.surface_tension {
            SurfaceTensionModel::Muller2003 => "muller2003",
            SurfaceTensionModel::Akinci2013 => "akinci2013",
            SurfaceTensionModel::Brackbill1992 => "brackbill1992",
        })
    }

    /// The scene this case runs.
    pub fn scene(&self) -> Scene {
        let mut scene = match self.benchmark {
            Benchmark::DamBreak => dam_break::scene(self.resolution, self.depth),
            Benchmark::Hydrostatic => hydrostatic::scene(self.resolution),
            Benchmark::Droplet => droplet::sphere(self.resolution),
            Benchmark::CubeToSphere => droplet::cube(self.resolution),
        };
        let v = match self.benchmark {
            Benchmark::DamBreak => dam_break::SPEED,
            Benchmark::Hydrostatic => hydrostatic::SPEED,
            Benchmark::Droplet | Benchmark::CubeToSphere => droplet::SPEED,
        };
        scene.pressure = self.solver.pressure(v);
        if self.solver == Solver::Pbf {
            // XSPH and the tensile correction stand in for both (the scene refuses them).
            scene.viscosity = None;
            scene.surface_tension = None;
        }
        scene.fluid.support_ratio = self.support_ratio;
        scene.time.cfl = self.cfl;
        scene.boundary = self.boundary;
        scene.fluid.kernel = self.kernel;
        if let Some(tension) = &mut scene.surface_tension {
            tension.model = self.surface_tension;
        }
        if let Some(viscosity) = &mut scene.viscosity {
            viscosity.mu = self.viscosity.unwrap_or(viscosity.mu);
            viscosity.no_slip = self.no_slip;
        }
        scene
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.label())
    }
}

/// An accuracy measure; every one is an error, 0 when perfect, dimensionless.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Dam break: RMS relative error of the surge front `Z(T)` against the experiment, `T ≤ 3`.
    FrontRms,
    /// Dam break: RMS relative error of the residual height `H(τ)` over the same times.
    HeightRms,
    /// Dam break: the mean signed relative error of the front over the same times, positive
    /// where the simulated front runs ahead of the experiment's. A sign, not an error to trade.
    FrontBias,
    /// Dam break: the most the front passed Ritter's bound `1 + 2T` (in units of `a`; ≤ 0 when
    /// it never did). A check, not an error to trade.
    FrontPastRitter,
    /// Hydrostatic: `|p(0)/(ρ₀gH) − 1|` for the floor pressure extrapolated from the interior.
    BottomPressure,
    /// Hydrostatic: mean compression `ρ/ρ₀ − 1` after settling.
    MeanDensity,
    /// Hydrostatic: largest compression after settling.
    MaxDensity,
    /// Hydrostatic: kinetic energy left after settling over `MgH/2`.
    ResidualKinetic,
    /// Droplet: `|ω/ω_R − 1|` against Rayleigh's `ω_R² = 8σ/(ρ₀R³)`.
    Frequency,
    /// Droplet: `|p/(2σ/R) − 1|` for the settled drop's interior pressure against Laplace's.
    LaplacePressure,
    /// Droplet: `p/(2σ/R)` itself, 1 for Laplace's pressure. A ratio, not an error to trade.
    LaplaceRatio,
    /// Cube to sphere: the cubic part of the shape left after two Rayleigh periods, 1 for the
    /// starting cube and 0 for any shape without corners.
    CubeDeformation,
}

impl Metric {
    /// Every metric, in study order.
    pub const ALL: [Self; 12] = [
        Self::FrontRms,
        Self::HeightRms,
        Self::FrontBias,
        Self::FrontPastRitter,
        Self::BottomPressure,
        Self::MeanDensity,
        Self::MaxDensity,
        Self::ResidualKinetic,
        Self::Frequency,
        Self::LaplacePressure,
        Self::LaplaceRatio,
        Self::CubeDeformation,
    ];

    /// The snake_case name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::FrontRms => "front_rms",
            Self::HeightRms => "height_rms",
            Self::FrontBias => "front_bias",
            Self::FrontPastRitter => "front_past_ritter",
            Self::BottomPressure => "bottom_pressure",
            Self::MeanDensity => "mean_density",
            Self::MaxDensity => "max_density",
            Self::ResidualKinetic => "residual_kinetic",
            Self::Frequency => "frequency",
            Self::LaplacePressure => "laplace_pressure",
            Self::LaplaceRatio => "laplace_ratio",
            Self::CubeDeformation => "cube_deformation",
        }
    }

    /// What the metric measures, in words.
    pub fn description(self) -> &'static str {
        match self {
            Self::FrontRms => "dam break: RMS relative error of the surge front Z(T), T ≤ 3",
            Self::HeightRms => "dam break: RMS relative error of the residual height H(τ), T ≤ 3",
            Self::FrontBias => "dam break: mean signed relative error of the front (> 0: ahead)",
            Self::FrontPastRitter => {
                "dam break: most the front passed Ritter's 1 + 2T (≤ 0: never)"
            }
            Self::BottomPressure => "hydrostatic: relative error of the floor pressure vs ρ₀gH",
            Self::MeanDensity => "hydrostatic: mean density error after settling",
            Self::MaxDensity => "hydrostatic: largest density error after settling",
            Self::ResidualKinetic => "hydrostatic: kinetic energy left over MgH/2",
            Self::Frequency => "droplet: relative error of the n = 2 frequency vs Rayleigh",
            Self::LaplacePressure => "droplet: relative error of the interior pressure vs 2σ/R",
            Self::LaplaceRatio => "droplet: interior pressure over 2σ/R (1: Laplace's)",
            Self::CubeDeformation => "cube to sphere: cubic deformation left (1 = cube, 0 = round)",
        }
    }

    /// Whether the metric is an error to trade against cost (all but the front's sign, the
    /// Ritter check and the Laplace ratio).
    pub fn is_traded(self) -> bool {
        !matches!(
            self,
            Self::FrontBias | Self::FrontPastRitter | Self::LaplaceRatio
        )
    }

    /// The benchmark that measures it.
    pub fn benchmark(self) -> Benchmark {
        match self {
            Self::FrontRms | Self::HeightRms | Self::FrontBias | Self::FrontPastRitter => {
                Benchmark::DamBreak
            }
            Self::BottomPressure | Self::MeanDensity | Self::MaxDensity | Self::ResidualKinetic => {
                Benchmark::Hydrostatic
            }
            Self::Frequency | Self::LaplacePressure | Self::LaplaceRatio => Benchmark::Droplet,
            Self::CubeDeformation => Benchmark::CubeToSphere,
        }
    }
}

/// What one case cost and measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The case that ran.
    pub case: Case,
    /// Fluid particles at the start.
    pub particles: usize,
    /// The spacing the resolution gave, m.
    pub spacing: f32,
    /// Simulated time reached, s.
    pub simulated: f64,
    /// Time steps taken.
    pub steps: u64,
    /// Wall-clock seconds spent stepping and measuring (not building the scene).
    pub wall_seconds: f64,
    /// The most heap the run held above what was held before it, bytes, where the caller can
    /// tell (the `sphfluid` program and Python module count their allocations).
    pub peak_memory_bytes: Option<u64>,
    /// Each accuracy measure the benchmark gives.
    pub metrics: BTreeMap<Metric, f64>,
    /// Why the run stopped early or a measure is missing, if it did or is.
    pub failure: Option<String>,
}

impl Outcome {
    /// Wall-clock seconds per simulated second.
    pub fn wall_per_simulated(&self) -> f64 {
        self.wall_seconds / self.simulated.max(f64::MIN_POSITIVE)
    }

    /// Particle updates per wall-clock second.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_seconds.max(f64::MIN_POSITIVE)
    }

    /// Whether two outcomes agree in everything but what they cost: the same case, particles,
    /// steps, simulated time and metrics, bit for bit.
    pub fn same_result(&self, other: &Self) -> bool {
        self.case == other.case
            && self.particles == other.particles
            && self.steps == other.steps
            && self.simulated == other.simulated
            && self.metrics == other.metrics
            && self.failure == other.failure
    }
}

/// What a benchmark's protocol returns: its metrics and, if it fell short, why.
pub(crate) struct Measured {
    metrics: BTreeMap<Metric, f64>,
    failure: Option<String>,
}

impl Measured {
    fn new() -> Self {
        Self {
            metrics: BTreeMap::new(),
            failure: None,
        }
    }

    fn set(&mut self, metric: Metric, value: f64) {
        self.metrics.insert(metric, value);
    }
}

/// Runs one case. A scene the case makes invalid is an error; a run that goes non-finite or a
/// measure that cannot be taken is reported in [`Outcome::failure`] with what was measured.
pub fn run_case(case: &Case) -> Result<Outcome, SphError> {
    case.validate()?;
    let mut sim = Simulation::new(case.scene())?;
    let particles = sim.len();
    let start = Instant::now();
    let measured = match case.benchmark {
        Benchmark::DamBreak => dam_break::run(&mut sim),
        Benchmark::Hydrostatic => hydrostatic::run(&mut sim),
        Benchmark::Droplet => droplet::oscillate(&mut sim),
        Benchmark::CubeToSphere => droplet::relax(&mut sim),
    };
    let wall_seconds = start.elapsed().as_secs_f64();
    Ok(Outcome {
        case: *case,
        particles,
        spacing: sim.resolution().spacing,
        simulated: sim.time(),
        steps: sim.diagnostics().steps,
        wall_seconds,
        peak_memory_bytes: None,
        metrics: measured.metrics,
        failure: measured.failure,
    })
}

/// How much of the study to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extent {
    /// Coarse resolutions and the knobs varied around two solvers: a few minutes on 2 cores.
    Quick,
    /// Three finer resolutions and every knob varied around every solver.
    Full,
}

/// The cases of a study: for each benchmark every solver at three resolutions (four for the
/// oscillating drop, whose Laplace pressure is followed to R/d = 14 in the full study), the
/// drops with every surface tension model, the other knobs at their defaults; then, at the
/// second resolution, each knob moved away from its default one at a time (CFL 0.2 and 0.8,
/// `h/d` 1.8 and 2.4, the poly6 and cubic spline kernels, and the projection instead of
/// boundary particles for the state equations).
pub fn grid(extent: Extent) -> Vec<Case> {
    let mut cases = Vec::new();
    for benchmark in Benchmark::ALL {
        let levels = resolutions(benchmark, extent);
        let models: &[SurfaceTensionModel] = if benchmark.has_walls() {
            &[SurfaceTensionModel::Akinci2013]
        } else {
            &SURFACE_TENSION_MODELS
        };
        for &resolution in levels {
            for solver in Solver::ALL.into_iter().filter(|s| s.runs(benchmark)) {
                for &surface_tension in models {
                    cases.push(Case {
                        surface_tension,
                        ..Case::new(benchmark, resolution, solver)
                    });
                }
            }
        }
        let varied: &[Solver] = match extent {
            Extent::Quick => &[Solver::Tait, Solver::DfsphLoose],
            Extent::Full => &Solver::ALL,
        };
        for &solver in varied.iter().filter(|s| s.runs(benchmark)) {
            let base = Case::new(benchmark, levels[1], solver);
            cases.extend(variations(base));
        }
        if benchmark == Benchmark::DamBreak {
            cases.extend(wall_factors(levels, extent));
        }
    }
    cases
}

/// Water's dynamic viscosity, Pa·s.
const WATER_VISCOSITY: f32 = 0.001;

/// The dam break's wall factors: at the second resolution, water's viscosity, no-slip walls and
/// a 3D tank as deep as the column is wide, each alone with every solver but PBF; then all three
/// together (the physical tank) at every resolution with Tait and tight DFSPH (Tait alone in the
/// quick study).
fn wall_factors(levels: &[u32], extent: Extent) -> Vec<Case> {
    let mut out = Vec::new();
    let viscous = Solver::ALL.into_iter().filter(|&s| s != Solver::Pbf);
    for solver in viscous {
        let base = Case::new(Benchmark::DamBreak, levels[1], solver);
        out.push(Case {
            viscosity: Some(WATER_VISCOSITY),
            ..base
        });
        out.push(Case {
            no_slip: true,
            ..base
        });
        out.push(Case {
            depth: Some(1.0),
            ..base
        });
    }
    let physical: &[Solver] = match extent {
        Extent::Quick => &[Solver::Tait],
        Extent::Full => &[Solver::Tait, Solver::DfsphTight],
    };
    for &resolution in levels {
        for &solver in physical {
            out.push(Case {
                viscosity: Some(WATER_VISCOSITY),
                no_slip: true,
                depth: Some(1.0),
                ..Case::new(Benchmark::DamBreak, resolution, solver)
            });
        }
    }
    out
}

fn variations(base: Case) -> Vec<Case> {
    let mut out = Vec::new();
    for cfl in [0.2, 0.8] {
        out.push(Case { cfl, ..base });
    }
    for support_ratio in [1.8, 2.4] {
        out.push(Case {
            support_ratio,
            ..base
        });
    }
    for kernel in [SmoothingKernel::Poly6, SmoothingKernel::CubicSpline] {
        out.push(Case {
            kernel: Some(kernel),
            ..base
        });
    }
    // DFSPH needs boundary particles (the scene refuses it otherwise).
    if base.benchmark.has_walls() && base.solver.can_collide() {
        out.push(Case {
            boundary: BoundaryModel::Collide,
            ..base
        });
    }
    out
}

/// The surface tension models, each run on the drops.
pub const SURFACE_TENSION_MODELS: [SurfaceTensionModel; 3] = [
    SurfaceTensionModel::Muller2003,
    SurfaceTensionModel::Akinci2013,
    SurfaceTensionModel::Brackbill1992,
];

fn resolutions(benchmark: Benchmark, extent: Extent) -> &'static [u32] {
    match (benchmark, extent) {
        (Benchmark::DamBreak, Extent::Quick) => &[5, 7, 10],
        (Benchmark::DamBreak, Extent::Full) => &[8, 12, 18],
        (Benchmark::Hydrostatic, Extent::Quick) => &[6, 8, 11],
        (Benchmark::Hydrostatic, Extent::Full) => &[8, 12, 16],
        (Benchmark::Droplet, Extent::Full) => &[5, 7, 10, 14],
        (_, Extent::Quick) => &[4, 5, 7],
        (_, Extent::Full) => &[5, 7, 10],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wall knobs reach the scene and the label where they apply, and are refused, by name,
    /// where they would change nothing.
    #[test]
    fn the_wall_knobs_apply_only_where_there_are_walls() {
        let base = Case::new(Benchmark::DamBreak, 12, Solver::Tait);
        let physical = Case {
            viscosity: Some(0.001),
            no_slip: true,
            depth: Some(1.0),
            ..base
        };
        physical.validate().unwrap();
        assert!(
            physical
                .label()
                .ends_with("/particles/mu0.001/noslip/depth1")
        );
        let scene = physical.scene();
        let viscosity = scene.viscosity.unwrap();
        assert!(viscosity.no_slip && viscosity.mu == 0.001);
        let sph_core::boundary::Shape::Cuboid { half_extents } = scene.colliders[0].shape else {
            panic!("the dam break's tank is a box");
        };
        let width = sph_core::constants::MARTIN_MOYCE_WIDTH;
        assert!(
            (2.0 * half_extents.z - width).abs() < 1e-6,
            "{half_extents}"
        );

        let refused = |case: Case, field: &str| {
            let error = case.validate().unwrap_err().to_string();
            assert!(error.contains(field), "{case}: {error}");
        };
        let drop = Case::new(Benchmark::Droplet, 7, Solver::Tait);
        let pbf = Case::new(Benchmark::DamBreak, 12, Solver::Pbf);
        let collide = Case {
            boundary: BoundaryModel::Collide,
            ..base
        };
        let tank = Case::new(Benchmark::Hydrostatic, 8, Solver::Tait);
        for (case, field) in [
            (
                Case {
                    no_slip: true,
                    ..drop
                },
                "case.no_slip",
            ),
            (
                Case {
                    viscosity: Some(0.001),
                    ..drop
                },
                "case.viscosity",
            ),
            (
                Case {
                    no_slip: true,
                    ..pbf
                },
                "case.no_slip",
            ),
            (
                Case {
                    no_slip: true,
                    ..collide
                },
                "case.no_slip",
            ),
            (
                Case {
                    depth: Some(1.0),
                    ..tank
                },
                "case.depth",
            ),
            (
                Case {
                    depth: Some(0.0),
                    ..base
                },
                "case.depth",
            ),
            // Under two spacings at a/d = 12 (one spacing is 0.083 a).
            (
                Case {
                    depth: Some(0.1),
                    ..base
                },
                "case.depth",
            ),
            (
                Case {
                    viscosity: Some(f32::NAN),
                    ..base
                },
                "viscosity",
            ),
        ] {
            refused(case, field);
        }
    }
}
