//! The structured error of a failed time step, converted into [`crate::Error::Simulation`] for
//! the callers that only need the message.

use crate::bearing::JournalState;
use crate::error::Error;

/// What stopped the integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepErrorKind {
    /// A journal reached the bearing wall (a bearing reported contact, or the Newton iterates
    /// were held at the eccentricity limit).
    Contact,
    /// The Newton iteration of the step did not converge after every allowed halving.
    NonConvergence,
    /// A bearing rejected the journal state (non-finite values, overflowing film force).
    InvalidState,
    /// |q| exceeded the divergence limit.
    Divergence,
    /// The state became NaN or infinite.
    NonFinite,
    /// The effective matrix K_hat is singular at this step size and speed.
    Singular,
    /// The fixed point for the speed difference of a stale factorization did not converge.
    SpeedCorrection,
}

/// The bearing involved in a failure and its journal state.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingFailure {
    /// Index among the model's nonlinear bearings.
    pub index: usize,
    pub name: String,
    /// Journal position (m) and velocity (m/s) at the last iterate.
    pub state: JournalState,
    pub eccentricity_ratio: f64,
}

/// A failed step: when, why and where.
#[derive(Debug, Clone, PartialEq)]
pub struct StepError {
    /// Time (s) of the failed (sub)step's end.
    pub time: f64,
    pub kind: StepErrorKind,
    pub bearing: Option<BearingFailure>,
    /// The full message.
    pub reason: String,
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "simulation failed at t = {:e} s: {}", self.time, self.reason)
    }
}

impl std::error::Error for StepError {}

impl From<StepError> for Error {
    fn from(e: StepError) -> Self {
        Error::Simulation { time: e.time, reason: e.reason }
    }
}
