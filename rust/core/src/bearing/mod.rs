//! Bearing force laws. Every nonlinear bearing implements [`Bearing`]: the force of the film ON THE
//! JOURNAL in the fixed x-y frame, and its analytic 2 x 4 Jacobian with respect to
//! (x, y, vx, vy). Adding a bearing model means adding a type here; the integrator only sees the
//! trait.

pub mod field;
pub mod finite;
pub mod linear;
pub mod mr;
pub mod pressure;
pub mod rheology;
pub mod roots;
pub mod sfd;
pub mod short;
pub mod tabulated;

use crate::error::{Error, Result};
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
    /// For a law linear in the state (coefficients that depend on the speed only): its
    /// Jacobian at `speed`, so that linear analyses assemble it as K(speed), C(speed) without a
    /// state. None (the default) for a nonlinear law.
    fn linear_coefficients(&self, _speed: f64) -> Option<[[f64; 4]; 2]> {
        None
    }
}

/// Build the force law of a nonlinear bearing; `None` for a linear bearing (assembled into the
/// global matrices instead).
pub fn build(spec: &BearingSpec) -> Result<Option<Box<dyn Bearing>>> {
    Ok(match spec {
        BearingSpec::Linear(_) => None,
        BearingSpec::Short(s) => Some(Box::new(short::ShortBearing::new(s)?)),
        BearingSpec::Mr(m) => Some(Box::new(mr::MrBearing::new(m)?)),
        BearingSpec::Tabulated(t) => Some(Box::new(tabulated::TabulatedBearing::new(t)?)),
    })
}

/// Check a journal state before a force evaluation: every component and the speed finite, and the
/// journal inside the clearance circle. Returns the eccentricity e = |(x, y)| (m).
#[inline]
pub(crate) fn check_state(name: impl FnOnce() -> String, s: &JournalState, speed: f64, clearance: f64) -> Result<f64> {
    if !(s.x.is_finite() && s.y.is_finite() && s.vx.is_finite() && s.vy.is_finite() && speed.is_finite()) {
        return Err(Error::InvalidState {
            bearing: name(),
            reason: format!("non-finite journal state or speed (speed = {speed:e} rad/s)"),
            x: s.x,
            y: s.y,
            vx: s.vx,
            vy: s.vy,
        });
    }
    let e = (s.x * s.x + s.y * s.y).sqrt();
    if e >= clearance {
        return Err(Error::Contact { bearing: name(), eccentricity_ratio: e / clearance });
    }
    Ok(e)
}

/// Guard against overflow very close to the wall: a force law never returns non-finite numbers.
#[inline]
pub(crate) fn check_finite(name: impl FnOnce() -> String, s: &JournalState, fj: ForceJacobian) -> Result<ForceJacobian> {
    // v * 0 is (+-)0 for a finite v and NaN otherwise: one branch for the 10 values
    let ([f0, f1], [j0, j1]) = (fj.force, fj.jac);
    let mut z = 0.0;
    for v in [f0, f1, j0[0], j0[1], j0[2], j0[3], j1[0], j1[1], j1[2], j1[3]] {
        z += v * 0.0;
    }
    let ok = z == 0.0;
    if ok {
        Ok(fj)
    } else {
        Err(Error::InvalidState {
            bearing: name(),
            reason: "the force is not representable at this state (floating-point overflow: extreme position, velocity, speed or current)".into(),
            x: s.x,
            y: s.y,
            vx: s.vx,
            vy: s.vy,
        })
    }
}

/// Validation helper for the constructors: finite and > 0.
pub(crate) fn require_positive(field: &str, v: f64, who: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, format!("{who}: must be finite and > 0")))
    }
}

