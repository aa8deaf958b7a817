//! Bearing force laws. Every nonlinear bearing implements [`Bearing`]: the force of the film ON THE
//! JOURNAL in the fixed x-y frame, and its analytic 2 x 4 Jacobian with respect to
//! (x, y, vx, vy). Adding a bearing model means adding a type here; the integrator only sees the
//! trait.

pub mod batch;
pub mod contact;
pub mod field;
pub mod finite;
pub mod lanes;
pub mod linear;
pub mod magnetic;
pub mod mr;
mod mr_lanes;
pub mod pressure;
pub mod rheology;
pub mod roots;
pub mod sfd;
pub mod short;
pub mod tabulated;
mod validate;

#[cfg(test)]
mod contact_tests;
#[cfg(test)]
mod contract_tests;
#[cfg(test)]
pub(crate) mod test_support;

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

/// The operating point of a force law: shaft speed and coil current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operating {
    /// Shaft speed, rad/s.
    pub speed: f64,
    /// Coil current, A (ignored by laws without a coil).
    pub current: f64,
}

/// A bearing force law.
///
/// The integrator evaluates every law at the step's operating point
/// ([`Bearing::force_jacobian_at`]): the speed from the speed profile and the current from the
/// current schedule. Laws without a coil ignore the current (the default methods); MR laws
/// override them and report [`Bearing::is_current_driven`].
pub trait Bearing: Send + Sync + std::fmt::Debug {
    /// Radial clearance, m (the scale of the Newton tolerance and of contact checks).
    fn clearance(&self) -> f64;
    /// The radius of the journal's admissible region, m: the law has no value at or beyond it,
    /// and the integrator keeps its Newton iterates inside. The clearance (the default) for a
    /// film; infinite for a law defined everywhere (a contact ring: beyond its clearance is
    /// the penetration).
    fn wall(&self) -> f64 {
        self.clearance()
    }
    /// Force on the journal at the nominal current, N. Errors on contact (e >= c) or non-finite
    /// input; never NaN. The default: the force of [`Bearing::force_jacobian`].
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    /// Force and its analytic Jacobian at the nominal current.
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian>;
    /// Short human-readable name used in error messages, e.g. "short bearing at node 3".
    fn name(&self) -> String;
    /// For a law linear in the state (coefficients that depend on the speed only): its
    /// Jacobian at `speed`, so that linear analyses assemble it as K(speed), C(speed) without a
    /// state. None (the default) for a nonlinear law.
    fn linear_coefficients(&self, _speed: f64) -> Option<[[f64; 4]; 2]> {
        None
    }
    /// True for a law whose coil current is an input (MR films); false laws ignore it.
    fn is_current_driven(&self) -> bool {
        false
    }
    /// The current the nominal methods use, A (0 without a coil).
    fn nominal_current(&self) -> f64 {
        0.0
    }
    /// Force on the journal and its Jacobian at the operating point (speed rad/s, current A).
    fn force_jacobian_at(&self, s: &JournalState, op: Operating) -> Result<ForceJacobian> {
        self.force_jacobian(s, op.speed)
    }
    /// Force on the journal at the operating point, N.
    fn force_at(&self, s: &JournalState, op: Operating) -> Result<[f64; 2]> {
        Ok(self.force_jacobian_at(s, op)?.force)
    }
    /// The law as a short bearing, for the integrator to evaluate short bearings together
    /// ([`short::ShortBatch`]); None (the default) for every other law.
    fn as_short(&self) -> Option<&short::ShortBearing> {
        None
    }
    /// The law as a finite bearing on its force table, for the integrator to evaluate such
    /// bearings together ([`finite::batch::TableBatch`]); None (the default) for every other law.
    fn as_table_batchable(&self) -> Option<&finite::FiniteBearing> {
        None
    }
    /// The journal's radius from the bearing centre (m) below which this law is the law of
    /// its batch view ([`Bearing::as_short`], [`Bearing::as_table_batchable`]); a batch hands
    /// a journal at or beyond it back to this law. Infinite (the default): everywhere.
    fn batch_radius(&self) -> f64 {
        f64::INFINITY
    }
    /// True for a law with a contact (whose onset the integrator resolves by
    /// [`Bearing::onset_resolved`]); false (the default) for a film.
    fn has_contact(&self) -> bool {
        false
    }
    /// For a law with a contact: false when the step from `before` to `after` begins a
    /// contact and ends deeper than the law's onset tolerance (the integrator halves it).
    fn onset_resolved(&self, _before: &JournalState, _after: &JournalState) -> bool {
        true
    }
}

/// Build the force law of a nonlinear bearing; `None` for a linear bearing (assembled into the
/// global matrices instead).
pub fn build(spec: &BearingSpec) -> Result<Option<Box<dyn Bearing>>> {
    Ok(match spec {
        BearingSpec::Linear(_) => None,
        BearingSpec::Short(s) => Some(Box::new(short::ShortBearing::new(s)?)),
        BearingSpec::Mr(m) => {
            let b = mr::MrBearing::new(m)?;
            Some(Box::new(match &m.circuit {
                Some(c) => b.with_circuit(c)?,
                None => b,
            }))
        }
        BearingSpec::SqueezeFilmDamper(d) => Some(Box::new(sfd::SqueezeFilmDamper::new(d)?)),
        BearingSpec::Finite(f) => Some(Box::new(finite::FiniteBearing::new(f)?)),
        BearingSpec::Tabulated(t) => Some(Box::new(tabulated::TabulatedBearing::new(t)?)),
        BearingSpec::Contact(c) => Some(Box::new(contact::ContactLaw::from_spec(c)?)),
        BearingSpec::Magnetic(m) => return Err(magnetic::not_in_the_time_loop(m)),
    })
}

/// The laws of a rotor's nonlinear bearings, one per DOF pair: a contact ring at the node of a
/// film bearing joins it ([`contact::FilmWithRing`], in the film's place of the list). Returns
/// (index of the spec, law) in the order of the specs; the rotor's validation has allowed at
/// most one ring and one film per node, on the same support.
pub fn build_all(specs: &[BearingSpec]) -> Result<Vec<(usize, Box<dyn Bearing>)>> {
    let mut laws: Vec<(usize, Box<dyn Bearing>)> = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        if let Some(law) = build(spec).map_err(|e| e.within(&format!("bearings[{i}].")))? {
            laws.push((i, law));
        }
    }
    let node = |k: usize| (specs[k].node(), specs[k].support());
    let mut out: Vec<(usize, Box<dyn Bearing>)> = Vec::with_capacity(laws.len());
    let mut rings = Vec::new();
    for (i, law) in laws {
        match &specs[i] {
            BearingSpec::Contact(c) => rings.push((i, c, law)),
            _ => out.push((i, law)),
        }
    }
    for (i, spec, law) in rings {
        match out.iter().position(|(j, _)| node(*j) == node(i)) {
            Some(k) => {
                let (j, film) = out.remove(k);
                let joined = contact::FilmWithRing::new(film, spec)
                    .map_err(|e| e.within(&format!("bearings[{i}].")))?;
                out.insert(k, (j, Box::new(joined)));
            }
            None => {
                let k = out.partition_point(|(j, _)| *j < i);
                out.insert(k, (i, law));
            }
        }
    }
    Ok(out)
}

/// Check a journal state before a force evaluation: every component and the speed finite, and the
/// journal inside the clearance circle. Returns the eccentricity e = |(x, y)| (m).
#[inline]
pub(crate) fn check_state(
    name: impl FnOnce() -> String,
    s: &JournalState,
    speed: f64,
    clearance: f64,
) -> Result<f64> {
    if !state_is_finite(s, speed) {
        return Err(non_finite_state(name(), s, speed));
    }
    let e = (s.x * s.x + s.y * s.y).sqrt();
    if e >= clearance {
        return Err(Error::Contact {
            bearing: name(),
            eccentricity_ratio: e / clearance,
        });
    }
    Ok(e)
}

/// Whether every component of a journal state and the speed are finite.
#[inline(always)]
pub(crate) fn state_is_finite(s: &JournalState, speed: f64) -> bool {
    s.x.is_finite() && s.y.is_finite() && s.vx.is_finite() && s.vy.is_finite() && speed.is_finite()
}

/// The error of a journal state or speed that is not finite.
pub(crate) fn non_finite_state(bearing: String, s: &JournalState, speed: f64) -> Error {
    Error::InvalidState {
        bearing,
        reason: format!("non-finite journal state or speed (speed = {speed:e} rad/s)"),
        x: s.x,
        y: s.y,
        vx: s.vx,
        vy: s.vy,
    }
}

/// [`Bearing::force_jacobian`] of a law with a coil: its law at the operating point of `speed`
/// and the nominal current.
#[inline]
pub(crate) fn at_nominal_current(
    law: &impl Bearing,
    s: &JournalState,
    speed: f64,
) -> Result<ForceJacobian> {
    law.force_jacobian_at(
        s,
        Operating {
            speed,
            current: law.nominal_current(),
        },
    )
}

/// Guard against overflow very close to the wall: a force law never returns non-finite numbers.
#[inline]
pub(crate) fn check_finite(
    name: impl FnOnce() -> String,
    s: &JournalState,
    fj: ForceJacobian,
) -> Result<ForceJacobian> {
    // v * 0 is (+-)0 for a finite v and NaN otherwise: one branch for the 10 values
    let ([f0, f1], [j0, j1]) = (fj.force, fj.jac);
    let mut z = 0.0;
    for v in [
        f0, f1, j0[0], j0[1], j0[2], j0[3], j1[0], j1[1], j1[2], j1[3],
    ] {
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

/// Validation helper for the constructors: `v` finite and `holds` (its range condition), else
/// an error on `field` saying "{who}: must be finite{rule}".
pub(crate) fn require(field: &str, v: f64, who: &str, holds: bool, rule: &str) -> Result<()> {
    if v.is_finite() && holds {
        Ok(())
    } else {
        Err(Error::invalid_number(
            field,
            v,
            format!("{who}: must be finite{rule}"),
        ))
    }
}

/// Validation helper for the constructors: finite and > 0.
pub(crate) fn require_positive(field: &str, v: f64, who: &str) -> Result<()> {
    require(field, v, who, v > 0.0, " and > 0")
}

/// Validation helper for the constructors: finite and >= 0.
pub(crate) fn require_non_negative(field: &str, v: f64, who: &str) -> Result<()> {
    require(field, v, who, v >= 0.0, " and >= 0")
}

/// Validation helper for the constructors: a count (of points, of samples) in `range`.
pub(crate) fn require_count(
    field: &str,
    n: usize,
    range: std::ops::RangeInclusive<usize>,
) -> Result<usize> {
    if range.contains(&n) {
        Ok(n)
    } else {
        Err(Error::invalid(
            field,
            n,
            format!("must lie in {}..={}", range.start(), range.end()),
        ))
    }
}

/// The same error with `who` named at the start of a model error's reason.
pub(crate) fn naming(e: Error, who: &str) -> Error {
    e.map_model(|_, reason| *reason = format!("{who}: {reason}"))
}
