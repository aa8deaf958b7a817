//! A failed time integration: when, how, and which bearing in which state.

use super::Error;

/// How a time integration failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// A journal reached its bearing wall.
    Contact,
    /// The Newton iteration of a step (or the speed-change correction) did not converge after
    /// the allowed step halvings.
    Convergence,
    /// The response diverged or became non-finite.
    Divergence,
    /// A bearing rejected the journal state (e.g. non-finite values).
    InvalidState,
    /// Anything else (a singular effective matrix, a singular mass matrix).
    Other,
}

impl FailureKind {
    /// The name used across the boundary: "contact", "convergence", "divergence",
    /// "invalid_state", "other".
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::Contact => "contact",
            FailureKind::Convergence => "convergence",
            FailureKind::Divergence => "divergence",
            FailureKind::InvalidState => "invalid_state",
            FailureKind::Other => "other",
        }
    }
}

/// A failed time integration. `bearing_index` counts the nonlinear bearings in model order.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationFailure {
    /// s
    pub time: f64,
    pub kind: FailureKind,
    pub bearing_index: Option<usize>,
    pub bearing: Option<String>,
    /// Journal x, y (m) and vx, vy (m/s) of that bearing at the failure.
    pub state: Option<[f64; 4]>,
    pub eccentricity_ratio: Option<f64>,
    pub reason: String,
}

impl std::fmt::Display for SimulationFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "simulation failed at t = {:e} s: {}",
            self.time, self.reason
        )
    }
}

impl SimulationFailure {
    /// A failure without a bearing (kind [`FailureKind::Other`] unless given): a singular
    /// matrix, a failed tangent.
    pub fn other(time: f64, reason: impl Into<String>) -> Self {
        SimulationFailure {
            time,
            kind: FailureKind::Other,
            bearing_index: None,
            bearing: None,
            state: None,
            eccentricity_ratio: None,
            reason: reason.into(),
        }
    }

    /// The same failure located at bearing `index` (`name`) in the journal state `state` =
    /// [x, y, vx, vy] (m, m/s) of a bearing of radial clearance `clearance` (m).
    pub fn at_bearing(
        mut self,
        index: usize,
        name: impl Into<String>,
        state: [f64; 4],
        clearance: f64,
    ) -> Self {
        self.bearing_index = Some(index);
        self.bearing = Some(name.into());
        self.state = Some(state);
        self.eccentricity_ratio = Some(state[0].hypot(state[1]) / clearance);
        self
    }
}

impl From<SimulationFailure> for Error {
    fn from(f: SimulationFailure) -> Self {
        Error::SimulationFailed(Box::new(f))
    }
}
