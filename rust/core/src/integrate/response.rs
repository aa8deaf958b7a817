//! What a run returns: the initial and final states, the recorded response, counters.

use crate::error::{Error, Result};

/// Initial condition.
#[derive(Debug, Clone, PartialEq)]
pub enum InitialState {
    /// q = 0, q' = 0 at t = 0, shaft angle 0.
    Rest,
    /// Given displacements (m, rad) and velocities (m/s, rad/s) at `time` (s) with the shaft at
    /// angle `phi` (rad). The speed profile's time is then the time since `time`, and the shaft
    /// angle continues from `phi` (see [`super::profile::RunClock`]).
    Given {
        time: f64,
        phi: f64,
        q: Vec<f64>,
        v: Vec<f64>,
    },
}

impl InitialState {
    /// Start time (s) and shaft angle (rad).
    pub fn start(&self) -> (f64, f64) {
        match self {
            InitialState::Rest => (0.0, 0.0),
            InitialState::Given { time, phi, .. } => (*time, *phi),
        }
    }

    /// [`InitialState::start`], an error unless both are finite.
    pub fn checked_start(&self) -> Result<(f64, f64)> {
        let (t0, phi0) = self.start();
        if !(t0.is_finite() && phi0.is_finite()) {
            return Err(Error::invalid(
                "initial state",
                format!("time {t0}, phi {phi0}"),
                "must be finite",
            ));
        }
        Ok((t0, phi0))
    }

    /// Continue from a final state.
    pub fn from_state(s: &State) -> Self {
        InitialState::Given {
            time: s.time,
            phi: s.phi,
            q: s.q.clone(),
            v: s.v.clone(),
        }
    }
}

/// Full state at one time: displacements, velocities, accelerations (length n_dof each) and the
/// shaft angle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct State {
    pub time: f64,
    /// shaft angle, rad
    pub phi: f64,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

/// The recorded response. Sample k of DOF `dofs[j]` is `q[k * dofs.len() + j]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Response {
    pub dofs: Vec<usize>,
    /// s
    pub time: Vec<f64>,
    /// rad/s
    pub speed: Vec<f64>,
    /// rad
    pub phi: Vec<f64>,
    /// m or rad, row-major (sample, recorded DOF)
    pub q: Vec<f64>,
    /// m/s or rad/s, same layout (empty unless recorded)
    pub v: Vec<f64>,
    /// N, (sample, 2 * bearing + {0: x, 1: y}) (empty unless recorded)
    pub bearing_forces: Vec<f64>,
    /// The last state reached (after a failure: the last accepted (sub)step).
    pub final_state: State,
}

impl Response {
    pub fn n_samples(&self) -> usize {
        self.time.len()
    }
    /// Time series of recorded DOF `dof` (a global DOF index), if it was recorded.
    pub fn series(&self, dof: usize) -> Option<Vec<f64>> {
        let j = self.dofs.iter().position(|&d| d == dof)?;
        let m = self.dofs.len();
        Some((0..self.n_samples()).map(|k| self.q[k * m + j]).collect())
    }
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// accepted steps (of any size)
    pub steps: usize,
    /// steps taken at a halved size
    pub substeps: usize,
    /// evaluations of all bearing laws (Newton iterations)
    pub newton_evaluations: usize,
    /// largest number of evaluations in one accepted step
    pub max_evaluations: usize,
    pub factorizations: usize,
    /// extra passes of the speed-difference fixed point
    pub speed_passes: usize,
}

/// The result of a run: always the response computed so far, and the error that stopped it.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub response: Response,
    pub stats: Stats,
    pub error: Option<Error>,
}

impl Outcome {
    /// The response if the run completed.
    pub fn into_result(self) -> crate::Result<Response> {
        match self.error {
            None => Ok(self.response),
            Some(e) => Err(e),
        }
    }
}
