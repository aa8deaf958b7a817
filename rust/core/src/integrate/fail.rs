//! Why a step attempt failed (turned into the public [`super::error::StepError`] by the stepper).

use crate::bearing::JournalState;
use crate::error::Error;

/// Why a step attempt failed.
#[derive(Debug, Clone)]
pub(super) enum Fail {
    NotConverged {
        bearing: usize,
        increment: f64,
        residual: f64,
        state: JournalState,
        limited: bool,
    },
    Bearing {
        bearing: usize,
        error: Error,
        state: JournalState,
    },
    SpeedPasses {
        change: f64,
    },
    /// A contact began in the step and ended deeper than its onset tolerance (retried halved;
    /// raised only while halvings are left).
    ContactOnset {
        bearing: usize,
        state: JournalState,
    },
    NonFinite,
    Diverged {
        max: f64,
    },
    Singular {
        dt: f64,
        speed: f64,
    },
}

impl Fail {
    pub(super) fn retryable(&self) -> bool {
        !matches!(self, Fail::Diverged { .. } | Fail::Singular { .. })
    }
}
