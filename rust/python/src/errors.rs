//! The error mapping: every core error becomes an instance of a class of `mrrotor.errors`
//! (imported at run time, the one definition) with the variant's fields as attributes.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::IntoPyObjectExt;

use mrrotor_core::error::{ConvergenceFailure, FailureKind, SimulationFailure, Solver};
use mrrotor_core::Error;

/// An instance of `mrrotor.errors.<class>` with `message` and keyword fields, as a PyErr.
pub fn error(
    py: Python<'_>,
    class: &str,
    message: String,
    fields: Vec<(&str, Py<PyAny>)>,
) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let cls = py.import("mrrotor.errors")?.getattr(class)?;
        let kw = PyDict::new(py);
        for (k, v) in fields {
            kw.set_item(k, v)?;
        }
        Ok(PyErr::from_value(cls.call((message.clone(),), Some(&kw))?))
    };
    build().unwrap_or_else(|e| e)
}

/// A `ModelError` for a bad argument of a binding function: `field` names it, `value` shows it.
pub fn model_error(
    py: Python<'_>,
    field: &str,
    value: impl std::fmt::Display,
    reason: &str,
) -> PyErr {
    to_py(py, Error::invalid(field, value, reason))
}

/// An `InternalError`: a broken invariant of the binding (a shape that cannot disagree, a
/// panicked worker), never the user's input.
pub fn internal(py: Python<'_>, reason: impl std::fmt::Display) -> PyErr {
    let reason = reason.to_string();
    error(
        py,
        "InternalError",
        format!("internal error: {reason}"),
        vec![("reason", obj(py, reason))],
    )
}

/// Issue the core's messages about force-table cache folders that cannot be written as
/// `mrrotor.errors.CacheWarning`, at the user's line (each message comes once per folder and
/// process). Called after anything that may build a finite bearing.
pub fn cache_warnings(py: Python<'_>) -> PyResult<()> {
    let messages = mrrotor_core::bearing::finite::take_cache_warnings();
    if messages.is_empty() {
        return Ok(());
    }
    let class = py.import("mrrotor.errors")?.getattr("CacheWarning")?;
    let level = py
        .import("mrrotor.model")?
        .getattr("_user_stacklevel")?
        .call0()?;
    let warn = py.import("warnings")?.getattr("warn")?;
    for m in messages {
        warn.call1((m, &class, &level))?;
    }
    Ok(())
}

/// Any value as a Python object (None if it cannot be converted).
pub fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    match v.into_bound_py_any(py) {
        Ok(o) => o.unbind(),
        Err(_) => py.None(),
    }
}

/// Map a core error onto the matching `mrrotor.errors` class.
pub fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::InvalidModel {
            field,
            value,
            reason,
        } => error(
            py,
            "ModelError",
            msg,
            vec![
                ("field", obj(py, field)),
                ("value", obj(py, value)),
                ("reason", obj(py, reason)),
            ],
        ),
        Error::InvalidState {
            bearing,
            reason,
            x,
            y,
            vx,
            vy,
        } => error(
            py,
            "StateError",
            msg,
            vec![
                ("bearing", obj(py, bearing)),
                ("reason", obj(py, reason)),
                ("x", obj(py, x)),
                ("y", obj(py, y)),
                ("vx", obj(py, vx)),
                ("vy", obj(py, vy)),
            ],
        ),
        Error::Contact {
            bearing,
            eccentricity_ratio,
        } => error(
            py,
            "ContactError",
            msg,
            vec![
                ("bearing", obj(py, bearing)),
                ("eccentricity_ratio", obj(py, eccentricity_ratio)),
                ("reason", obj(py, "the journal reached the bearing wall")),
            ],
        ),
        Error::Simulation { time, reason } => {
            failure_to_py(py, &SimulationFailure::other(time, reason))
        }
        Error::SimulationFailed(f) => failure_to_py(py, &f),
        Error::NoConvergence(f) => convergence_to_py(py, msg, &f),
        Error::Interrupted { time } => error(
            py,
            "SimulationError",
            msg,
            vec![("time", obj(py, time)), ("reason", obj(py, "interrupted"))],
        ),
    }
}

/// A `ConvergenceError` (a `ShootingError` for shooting) with the failure's fields.
pub fn convergence_to_py(py: Python<'_>, message: String, f: &ConvergenceFailure) -> PyErr {
    let class = match f.solver {
        Solver::Shooting => "ShootingError",
        _ => "ConvergenceError",
    };
    error(
        py,
        class,
        message,
        vec![
            ("solver", obj(py, f.solver.name())),
            ("reason", obj(py, f.reason.clone())),
            ("iterations", obj(py, f.iterations)),
            ("residual", obj(py, f.residual)),
            ("parameter", obj(py, f.parameter)),
            ("period", obj(py, f.period)),
            ("state", obj(py, f.state.clone())),
        ],
    )
}

fn failure_to_py(py: Python<'_>, f: &SimulationFailure) -> PyErr {
    let class = match f.kind {
        FailureKind::Contact => "SimulationContactError",
        FailureKind::Convergence => "NewtonConvergenceError",
        FailureKind::Divergence => "DivergenceError",
        FailureKind::InvalidState => "InvalidStateError",
        FailureKind::Other => "SimulationError",
    };
    let mut fields = vec![
        ("time", obj(py, f.time)),
        ("kind", obj(py, f.kind.name())),
        ("reason", obj(py, f.reason.clone())),
        ("bearing", obj(py, f.bearing.clone())),
        ("bearing_index", obj(py, f.bearing_index)),
        ("state", obj(py, f.state.map(|s| (s[0], s[1], s[2], s[3])))),
        ("eccentricity_ratio", obj(py, f.eccentricity_ratio)),
    ];
    if f.kind == FailureKind::Convergence {
        // the solver field of ConvergenceError, which NewtonConvergenceError also is
        fields.push(("solver", obj(py, "time_step")));
    }
    if let Some([x, y, vx, vy]) = f.state {
        // the fields of StateError / ContactError, which two of the classes also are
        fields.extend([
            ("x", obj(py, x)),
            ("y", obj(py, y)),
            ("vx", obj(py, vx)),
            ("vy", obj(py, vy)),
        ]);
    }
    error(py, class, f.to_string(), fields)
}
