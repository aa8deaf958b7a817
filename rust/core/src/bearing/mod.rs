//! Bearing force laws. Every nonlinear bearing implements [`Bearing`]: the force of the film ON THE
//! JOURNAL in the fixed x-y frame, and its analytic 2 x 4 Jacobian with respect to
//! (x, y, vx, vy). Adding a bearing model means adding a type here; the integrator only sees the
//! trait.

pub mod linear;
pub mod mr;
pub mod short;

use crate::error::Result;
use crate::model::BearingSpec;

/// Journal centre relative to the bearing centre (m) and its velocity (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JournalState {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
}

/// Force (N) on the journal and its Jacobian: `jac[i][j] = dF_i / d s_j`, s = (x, y, vx, vy).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceJacobian {
    pub force: [f64; 2],
    pub jac: [[f64; 4]; 2],
}

/// A bearing force law.
pub trait Bearing: Send + Sync + std::fmt::Debug {
    /// Radial clearance, m (the scale of the Newton tolerance and of contact checks).
    fn clearance(&self) -> f64;
    /// Force on the journal, N. Errors on contact (e >= c) or non-finite input; never NaN.
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]>;
    /// Force and its analytic Jacobian.
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian>;
    /// Short human-readable name used in error messages, e.g. "short bearing at node 3".
    fn name(&self) -> String;
}

/// Build the force law of a nonlinear bearing; `None` for a linear bearing (assembled into the
/// global matrices instead).
pub fn build(spec: &BearingSpec) -> Result<Option<Box<dyn Bearing>>> {
    Ok(match spec {
        BearingSpec::Linear(_) => None,
        BearingSpec::Short(s) => Some(Box::new(short::ShortBearing::new(s)?)),
        BearingSpec::Mr(m) => Some(Box::new(mr::MrBearing::new(m)?)),
    })
}
