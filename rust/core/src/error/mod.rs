//! One error type for the whole core; the Python binding maps every variant onto a class of
//! `mrrotor.errors` with the variant's fields as attributes.
//!
//! Layered: [`Error`] says what kind of thing failed (the model, a bearing's state, a time
//! integration, an iterative solver); the structured variants carry a struct of their own
//! ([`SimulationFailure`] with its [`FailureKind`], [`ConvergenceFailure`] with its [`Solver`])
//! with the state and iteration data. This module is the foundation layer: it names no other
//! module of the core.

use thiserror::Error;

mod convergence;
mod simulation;

pub use convergence::{ConvergenceFailure, Solver};
pub use simulation::{FailureKind, SimulationFailure};

/// Everything that can go wrong in the core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A model parameter or an option is out of its domain: `field` is its path in the model
    /// (`shafts[0].element_lengths[2]`), `value` shows it, `reason` says what is wrong.
    #[error("{}", invalid_message(field, value, reason))]
    InvalidModel {
        field: String,
        value: String,
        reason: String,
    },

    /// A bearing was asked for a force at an inadmissible journal state.
    #[error("invalid journal state for {bearing}: {reason} (x={x:e} m, y={y:e} m, vx={vx:e} m/s, vy={vy:e} m/s)")]
    InvalidState {
        bearing: String,
        reason: String,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
    },

    /// The journal reached the bearing wall (e >= c).
    #[error("journal contact in {bearing}: eccentricity ratio {eccentricity_ratio:.6} >= 1")]
    Contact {
        bearing: String,
        eccentricity_ratio: f64,
    },

    /// A failure of a time-integration by-product without a bearing to name (time and a
    /// description), e.g. a failed tangent; the binding maps it as a [`SimulationFailure`] of
    /// kind [`FailureKind::Other`].
    #[error("simulation failed at t = {time:e} s: {reason}")]
    Simulation { time: f64, reason: String },

    /// A time integration failed: when, how, and which bearing in which state (the integrator's
    /// error).
    #[error("{0}")]
    SimulationFailed(Box<SimulationFailure>),

    /// An iterative solver (equilibrium, shooting, a continuation's corrector, ...) did not
    /// converge: which one, why, and its last iterate where known.
    #[error("{0}")]
    NoConvergence(Box<ConvergenceFailure>),

    /// The run was interrupted by the user (e.g. Ctrl-C); the partial result is kept.
    #[error("interrupted at t = {time:e} s")]
    Interrupted { time: f64 },
}

fn invalid_message(field: &str, value: &str, reason: &str) -> String {
    if value.is_empty() {
        format!("{field}: {reason}")
    } else {
        format!("{field} = {value}: {reason}")
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// A value as Python shows it (`nan`, `inf`, `1e-05`, `0.1`, `206700000000.0`), so that a message
/// quotes what the user wrote.
pub fn show(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        // Rust and Python switch to exponents at the same magnitudes; Python signs the
        // exponent and gives it two digits at least (1e-05, 1e+16)
        let s = format!("{v:?}");
        match s.split_once('e') {
            Some((m, e)) => {
                let (sign, digits) = e.strip_prefix('-').map_or(("+", e), |d| ("-", d));
                format!("{m}e{sign}{digits:0>2}")
            }
            None => s,
        }
    }
}

impl Error {
    /// Shorthand for [`Error::InvalidModel`] with any displayable value.
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Error::InvalidModel {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// [`Error::InvalidModel`] for a number, shown as Python shows it.
    pub fn invalid_number(field: impl Into<String>, value: f64, reason: impl Into<String>) -> Self {
        Error::InvalidModel {
            field: field.into(),
            value: show(value),
            reason: reason.into(),
        }
    }

    /// The same error with `prefix` put in front of a model error's field (`bearings[2].`).
    pub fn within(self, prefix: &str) -> Self {
        self.map_model(|field, _| *field = format!("{prefix}{field}"))
    }

    /// The same error with a model error's field and reason rewritten by `f` (other errors as
    /// they are).
    pub fn map_model(mut self, f: impl FnOnce(&mut String, &mut String)) -> Self {
        if let Error::InvalidModel { field, reason, .. } = &mut self {
            f(field, reason);
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_error_message_quotes_the_value_as_python_does() {
        let e = Error::invalid_number(
            "shafts[0].element_lengths[0]",
            f64::NAN,
            "must be finite and > 0",
        );
        assert_eq!(
            e.to_string(),
            "shafts[0].element_lengths[0] = nan: must be finite and > 0"
        );
        assert_eq!(show(1e-5), "1e-05");
        assert_eq!(show(-1e16), "-1e+16");
        assert_eq!(show(1.5e-300), "1.5e-300");
        assert_eq!(show(206.7e9), "206700000000.0");
        assert_eq!(show(0.1), "0.1");
        assert_eq!(show(f64::NEG_INFINITY), "-inf");
        let e = Error::invalid("couplings", "", "2 shafts need 1 coupling").within("x.");
        assert_eq!(e.to_string(), "x.couplings: 2 shafts need 1 coupling");
    }

    #[test]
    fn failure_at_a_bearing_has_its_fields_and_the_message_of_a_simulation_error() {
        let (x, y) = (1.2345678901234567e-4, -1.5e-4);
        let f = SimulationFailure {
            kind: FailureKind::Contact,
            ..SimulationFailure::other(0.5, "journal contact")
        }
        .at_bearing(1, "short bearing at node 12", [x, y, 0.25, -3.0], 2e-4);
        assert_eq!(f.kind.name(), "contact");
        assert_eq!(f.bearing_index, Some(1));
        assert_eq!(f.bearing.as_deref(), Some("short bearing at node 12"));
        assert_eq!(f.state, Some([x, y, 0.25, -3.0]));
        // hypot(1.2345678901234567e-4, 1.5e-4) / 2e-4, computed by hand to 16 digits
        assert!((f.eccentricity_ratio.unwrap() - 0.971_359_598_105_135_7).abs() < 1e-13);
        let e = Error::from(f);
        assert_eq!(
            e.to_string(),
            "simulation failed at t = 5e-1 s: journal contact"
        );
        let plain = Error::Simulation {
            time: 0.5,
            reason: "journal contact".into(),
        };
        assert_eq!(e.to_string(), plain.to_string());
    }

    #[test]
    fn failure_kind_names() {
        let names: Vec<_> = [
            FailureKind::Contact,
            FailureKind::Convergence,
            FailureKind::Divergence,
            FailureKind::InvalidState,
            FailureKind::Other,
        ]
        .map(|k| k.name())
        .into();
        assert_eq!(
            names,
            [
                "contact",
                "convergence",
                "divergence",
                "invalid_state",
                "other"
            ]
        );
    }
}
