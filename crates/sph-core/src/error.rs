//! The one error type of the crate.

use crate::problems::Problems;
pub use crate::problems::{FieldError, FieldErrors};
use crate::timestep::TimeStepLimit;

/// Everything that can go wrong in `sph-core`. A call that returns an error changes no state.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SphError {
    /// The scene has fields outside their allowed ranges; all of them are listed.
    #[error("invalid scene: {0}")]
    InvalidScene(FieldErrors),
    /// A checkpoint holds a state no simulation of its scene could be in; its fields are named
    /// `checkpoint.FIELD`.
    #[error("invalid checkpoint: {0}")]
    InvalidCheckpoint(FieldErrors),
    /// A scene file or string could not be parsed.
    #[error("cannot parse scene ({format}): {message}")]
    Parse {
        /// `TOML` or `JSON`.
        format: &'static str,
        /// The parser's message, with the line and column where it has them.
        message: String,
    },
    /// A scene file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Io {
        /// The path that was tried.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A fixed time step far beyond a stability limit was refused before anything ran.
    #[error(
        "time step {dt:e} s breaks the {limit} limit: the largest stable step now is \
         {stable_dt:e} s, and fixed steps up to {tolerance}× that are accepted (use a smaller \
         step, or advance() to choose steps adaptively)"
    )]
    UnstableTimeStep {
        /// The step that was asked for, in seconds.
        dt: f32,
        /// The limit it breaks.
        limit: TimeStepLimit,
        /// That limit's largest stable step, in seconds.
        stable_dt: f32,
        /// How far past a limit a fixed step may go (`time.fixed_dt_tolerance`).
        tolerance: f32,
    },
    /// A step produced a non-finite position or velocity; the simulation kept its last good state.
    #[error(
        "step at t = {time} s made the {quantity} of particle {id} non-finite; the simulation was \
         left at its last good state (after step(), try a smaller step or advance(); after \
         advance(), the forces overflowed f32: look at the mass, stiffness and speeds)"
    )]
    NonFinite {
        /// The simulated time at the start of the failed step, in seconds.
        time: f64,
        /// `position` or `velocity`.
        quantity: &'static str,
        /// The stable id of the first particle found non-finite.
        id: u32,
    },
    /// `advance` needed a step shorter than `time.min_dt`; the simulation stays at the end of
    /// its last substep.
    #[error(
        "at t = {time} s the {limit} limit allows only {dt:e} s steps, below time.min_dt = \
         {min_dt:e} s: the flow has become faster or stiffer than this resolution can follow \
         (the simulation stays at t = {time} s; lower time.min_dt to go on anyway)"
    )]
    StepTooShort {
        /// Simulated time reached, s.
        time: f64,
        /// The step the limit allowed, s.
        dt: f32,
        /// The limit that set it.
        limit: TimeStepLimit,
        /// `time.min_dt`, s.
        min_dt: f32,
    },
    /// `advance` took `time.max_substeps` substeps without reaching its target; the simulation
    /// stays at the end of the last one, ready to go on.
    #[error(
        "advance stopped after {substeps} substeps (time.max_substeps) at t = {time} s, short of \
         its target {target} s: advance in shorter calls, or raise time.max_substeps"
    )]
    TooManySubsteps {
        /// Substeps taken.
        substeps: u32,
        /// Simulated time reached, s.
        time: f64,
        /// The time asked for, s.
        target: f64,
    },
    /// An argument of a method call was out of range.
    #[error("invalid argument `{name}`: {reason}")]
    InvalidArgument {
        /// The argument's name.
        name: &'static str,
        /// What is wrong and what would be allowed.
        reason: String,
    },
}

/// The crate's result type.
pub type Result<T, E = SphError> = std::result::Result<T, E>;

impl SphError {
    pub(crate) fn argument(name: &'static str, reason: impl Into<String>) -> Self {
        Self::InvalidArgument {
            name,
            reason: reason.into(),
        }
    }
}

impl Problems {
    /// `Ok` when no problem was recorded, else every problem as one
    /// [`SphError::InvalidScene`].
    pub fn into_result(self) -> Result<()> {
        self.into_field_errors().map_err(SphError::InvalidScene)
    }
}
