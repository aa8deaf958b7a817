//! One error type for the whole core; the Python binding maps it onto exceptions.

use thiserror::Error;

/// Everything that can go wrong in the core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A model parameter is out of its domain: `field` names it, `value` shows it.
    #[error("invalid model: {field} = {value}: {reason}")]
    InvalidModel { field: String, value: String, reason: String },

    /// A bearing was asked for a force at an inadmissible journal state.
    #[error("invalid journal state for {bearing}: {reason} (x={x:e} m, y={y:e} m, vx={vx:e} m/s, vy={vy:e} m/s)")]
    InvalidState { bearing: String, reason: String, x: f64, y: f64, vx: f64, vy: f64 },

    /// The journal reached the bearing wall (e >= c).
    #[error("journal contact in {bearing}: eccentricity ratio {eccentricity_ratio:.6} >= 1")]
    Contact { bearing: String, eccentricity_ratio: f64 },

    /// A time integration failed; the partial response is kept by the caller.
    #[error("simulation failed at t = {time:e} s: {reason}")]
    Simulation { time: f64, reason: String },

    /// An iterative solver (equilibrium, Newton) did not converge.
    #[error("no convergence: {0}")]
    NoConvergence(String),

    /// The run was interrupted by the user (e.g. Ctrl-C); the partial result is kept.
    #[error("interrupted at t = {time:e} s")]
    Interrupted { time: f64 },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidModel`].
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidModel { field: field.into(), value: value.to_string(), reason: reason.into() }
    }
}
