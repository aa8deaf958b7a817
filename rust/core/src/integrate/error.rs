//! The structured error of a failed time step, converted into
//! [`crate::Error::SimulationFailed`] (the same fields, the kinds of the binding) for the callers
//! of the core's `Result`.

use crate::bearing::JournalState;
use crate::error::Error;
/// The failure of a whole run lives in the foundation's error module; re-exported here for the
/// integrator's callers.
pub use crate::error::{FailureKind, SimulationFailure};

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
        write!(
            f,
            "simulation failed at t = {:e} s: {}",
            self.time, self.reason
        )
    }
}

impl std::error::Error for StepError {}

impl StepErrorKind {
    /// The kind of the run's failure: a failed speed correction is a failed convergence, a
    /// non-finite state a divergence, a singular matrix "other".
    pub fn failure_kind(self) -> FailureKind {
        match self {
            StepErrorKind::Contact => FailureKind::Contact,
            StepErrorKind::NonConvergence | StepErrorKind::SpeedCorrection => {
                FailureKind::Convergence
            }
            StepErrorKind::InvalidState => FailureKind::InvalidState,
            StepErrorKind::Divergence | StepErrorKind::NonFinite => FailureKind::Divergence,
            StepErrorKind::Singular => FailureKind::Other,
        }
    }
}

impl From<StepError> for SimulationFailure {
    fn from(e: StepError) -> Self {
        let f = SimulationFailure {
            kind: e.kind.failure_kind(),
            ..SimulationFailure::other(e.time, e.reason)
        };
        match e.bearing {
            Some(b) => {
                let s = b.state;
                SimulationFailure {
                    eccentricity_ratio: Some(b.eccentricity_ratio),
                    ..f.at_bearing(b.index, b.name, [s.x, s.y, s.vx, s.vy], f64::NAN)
                }
            }
            None => f,
        }
    }
}

impl From<StepError> for Error {
    fn from(e: StepError) -> Self {
        Error::SimulationFailed(Box::new(e.into()))
    }
}
