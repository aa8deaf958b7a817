//! `mrrotor._core`: the thin pyo3 binding of mrrotor-core.
//!
//! Conversions and error mapping only: Python objects (the `model_dump()` of the model classes,
//! plain dicts of options) are deserialized with pythonize into the core's serde types, with the
//! path of a bad field; the GIL is released around the computations; every core error becomes an
//! instance of a class of `mrrotor.errors` (imported at run time) with its fields.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use pyo3::IntoPyObjectExt;
use pythonize::Depythonizer;
use serde::de::DeserializeOwned;
use std::sync::atomic::{AtomicBool, Ordering};

use mrrotor_core::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use mrrotor_core::analysis::steady::{steady_batch_until, SteadyResult};
use mrrotor_core::bearing::field::{BhCurve, MagneticCircuitSpec};
use mrrotor_core::bearing::{self, JournalState};
use mrrotor_core::error::{FailureKind, SimulationFailure};
use mrrotor_core::fe::{assemble, Assembled};
use mrrotor_core::integrate::newmark::{InitialState, State};
use mrrotor_core::integrate::run;
use mrrotor_core::integrate::CurrentSchedule;
use mrrotor_core::model::{BearingSpec, Disk, Material, RigidCoupling, RotorSpec, Shaft, Warning};
use mrrotor_core::options::{ProfileSpec, SimulateSpec, SteadySpec};
use mrrotor_core::Error;

mod continuation;
mod progress;

/// Most threads a steady-point batch may ask for (a pool is built per call).
const MAX_THREADS: usize = 1024;
/// How often Ctrl-C is polled while a batch of steady points runs on its worker thread.
const POLL_INTERVAL: std::time::Duration = std::time::Duration::from_millis(20);

/// A state handed over from Python: (time s, shaft angle rad, q, v).
type PyState = (f64, f64, Vec<f64>, Vec<f64>);
/// Equilibrium displacements and the bearing coefficient table.
type PyEquilibrium<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

// ---------------------------------------------------------------------------------------------
// errors

/// An instance of `mrrotor.errors.<class>` with `message` and keyword fields, as a PyErr.
fn error(py: Python<'_>, class: &str, message: String, fields: Vec<(&str, Py<PyAny>)>) -> PyErr {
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

/// Issue the core's messages about force-table cache folders that cannot be written as
/// `mrrotor.errors.CacheWarning`, at the user's line (each message comes once per folder and
/// process). Called after anything that may build a finite bearing.
fn cache_warnings(py: Python<'_>) -> PyResult<()> {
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

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    match v.into_bound_py_any(py) {
        Ok(o) => o.unbind(),
        Err(_) => py.None(),
    }
}

/// Map a core error onto the matching `mrrotor.errors` class.
fn to_py(py: Python<'_>, e: Error) -> PyErr {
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
        Error::NoConvergence(f) => error(
            py,
            "ConvergenceError",
            msg,
            vec![("reason", obj(py, f.reason.clone()))],
        ),
        Error::Interrupted { time } => error(
            py,
            "SimulationError",
            msg,
            vec![("time", obj(py, time)), ("reason", obj(py, "interrupted"))],
        ),
    }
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

// ---------------------------------------------------------------------------------------------
// conversions

/// `repr()` of the object at a serde path inside `root`, if it can be reached.
fn repr_at(root: &Bound<'_, PyAny>, path: &serde_path_to_error::Path) -> Option<String> {
    use serde_path_to_error::Segment;
    let mut cur = root.clone();
    for seg in path.iter() {
        cur = match seg {
            Segment::Seq { index } => cur.get_item(*index).ok()?,
            Segment::Map { key } => cur.get_item(key.as_str()).ok()?,
            Segment::Enum { .. } | Segment::Unknown => return None,
        };
    }
    cur.repr().ok().map(|r| r.to_string())
}

/// Deserialize a Python object (dicts, lists, numbers, strings) into a core type. A type error
/// names the field's path and shows the value: `shafts[0].element_lengths[1] = 'a': ...`.
fn from_py<T: DeserializeOwned>(
    py: Python<'_>,
    value: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<T> {
    let mut de = Depythonizer::from_object(value);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { what.to_string() } else { path };
        let shown = repr_at(value, e.path())
            .filter(|_| e.path().iter().next().is_some())
            .unwrap_or_default();
        to_py(
            py,
            Error::invalid(field, shown, plain_reason(&e.inner().to_string())),
        )
    })
}

/// A deserialization error in the user's terms: serde names Rust types ("invalid type: string
/// \"a\", expected f64", "expected usize") and pythonize Python's conversion errors
/// ("OverflowError: can't convert negative int to unsigned"); the field's path is added by the
/// caller.
fn plain_reason(msg: &str) -> String {
    const WHOLE: &str = "a whole number >= 0";
    let kind = |m: &str| -> String {
        match m {
            "usize" | "u64" | "u32" | "u16" | "u8" => WHOLE.to_string(),
            "i64" | "i32" => "a whole number".to_string(),
            "f64" | "f32" => "a number".to_string(),
            "a boolean" => "true or false".to_string(),
            "a sequence" => "a list".to_string(),
            other => other.to_string(),
        }
    };
    if msg.contains("can't convert negative int to unsigned") {
        return format!("expected {WHOLE}, not a negative number");
    }
    if msg.starts_with("OverflowError") || msg.contains(" as u128") || msg.contains(" as i128") {
        return format!("expected {WHOLE} within range (the value is too large)");
    }
    if let Some(rest) = msg.strip_prefix("TypeError: ") {
        if rest.contains("cannot be interpreted as an integer") {
            return format!("expected {WHOLE}");
        }
        if rest.starts_with("must be real number") {
            return "expected a number".to_string();
        }
        return rest.to_string();
    }
    // serde: "invalid type: X, expected Y" / "invalid value: X, expected Y"
    for head in ["invalid type: ", "invalid value: "] {
        if let Some(rest) = msg.strip_prefix(head) {
            if let Some((got, want)) = rest.rsplit_once(", expected ") {
                let got = got
                    .replace("integer ", "")
                    .replace("floating point ", "")
                    .replace('`', "");
                return format!("expected {}, not {got}", kind(want));
            }
        }
    }
    if let Some(want) = msg.strip_prefix("expected ") {
        return format!("expected {}", kind(want));
    }
    msg.to_string()
}

/// A model: a dict (`Rotor.model_dump()`) or a JSON string of the same fields.
fn rotor_spec(py: Python<'_>, model: &Bound<'_, PyAny>) -> PyResult<RotorSpec> {
    if let Ok(s) = model.cast::<PyString>() {
        return RotorSpec::from_json(&s.to_cow()?).map_err(|e| to_py(py, e));
    }
    let spec: RotorSpec = from_py(py, model, "model")?;
    spec.validate().map_err(|e| to_py(py, e))?;
    Ok(spec)
}

fn warnings_to_py(w: Vec<Warning>) -> Vec<(String, String)> {
    w.into_iter().map(|w| (w.field, w.message)).collect()
}

fn mat_to_py<'py>(py: Python<'py>, m: &faer::Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn table<'py>(
    py: Python<'py>,
    v: &[f64],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), v.to_vec())
        .map_err(|e| PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py))
}

fn put_state(py: Python<'_>, d: &Bound<'_, PyDict>, s: &State) -> PyResult<()> {
    d.set_item("final_time", s.time)?;
    d.set_item("final_phi", s.phi)?;
    d.set_item("final_q", s.q.clone().into_pyarray(py))?;
    d.set_item("final_v", s.v.clone().into_pyarray(py))?;
    Ok(())
}

fn initial_state(init: Option<PyState>) -> InitialState {
    match init {
        None => InitialState::Rest,
        Some((time, phi, q, v)) => InitialState::Given { time, phi, q, v },
    }
}

// ---------------------------------------------------------------------------------------------
// validation and topology

/// Validate one component of a model (`kind`: "material", "shaft", "disk", "coupling",
/// "bearing", "rotor", "profile", "steady", "current", "circuit", "bh_curve") given as plain data; returns the plausibility
/// warnings as (field, message). For "rotor" these are all the rotor's warnings, its
/// components' included (a component built inside a rotor does not warn on its own).
#[pyfunction]
fn validate(
    py: Python<'_>,
    kind: &str,
    value: &Bound<'_, PyAny>,
) -> PyResult<Vec<(String, String)>> {
    let check = |r: mrrotor_core::Result<()>| r.map_err(|e| to_py(py, e));
    Ok(match kind {
        "material" => {
            check(from_py::<Material>(py, value, kind)?.validate(""))?;
            vec![]
        }
        "shaft" => {
            let s: Shaft = from_py(py, value, kind)?;
            check(s.validate(""))?;
            warnings_to_py(s.warnings(""))
        }
        "disk" => {
            check(from_py::<Disk>(py, value, kind)?.validate(""))?;
            vec![]
        }
        "coupling" => {
            check(from_py::<RigidCoupling>(py, value, kind)?.validate(""))?;
            vec![]
        }
        // element indices are checked against the shaft
        "layer" => {
            check(
                from_py::<mrrotor_core::model::Layer>(py, value, kind)?.validate("", usize::MAX),
            )?;
            vec![]
        }
        "point_mass" => {
            check(from_py::<mrrotor_core::model::PointMass>(py, value, kind)?.validate(""))?;
            vec![]
        }
        "support" => {
            check(from_py::<mrrotor_core::model::Support>(py, value, kind)?.validate(""))?;
            vec![]
        }
        "bearing" => {
            let b: BearingSpec = from_py(py, value, kind)?;
            check(b.validate(""))?;
            warnings_to_py(b.warnings(""))
        }
        "rotor" => warnings_to_py(rotor_spec(py, value)?.warnings()),
        "profile" => {
            let p: ProfileSpec = from_py(py, value, kind)?;
            p.to_profile().map_err(|e| to_py(py, e))?;
            vec![]
        }
        "steady" => {
            let s: SteadySpec = from_py(py, value, kind)?;
            s.to_settings().map_err(|e| to_py(py, e))?;
            vec![]
        }
        "current" => {
            check(from_py::<CurrentSchedule>(py, value, kind)?.validate())?;
            vec![]
        }
        // the field names of a circuit or curve on its own, without a prefix
        "circuit" => {
            let c: MagneticCircuitSpec = from_py(py, value, kind)?;
            check(c.validate("_").map_err(unprefix))?;
            c.warnings("_")
                .into_iter()
                .map(|m| (String::new(), m.replacen("_.", "", 1)))
                .collect()
        }
        "bh_curve" => {
            check(
                from_py::<BhCurve>(py, value, kind)?
                    .validate("_")
                    .map_err(unprefix),
            )?;
            vec![]
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "kind = {kind:?}: not a model component"
            )))
        }
    })
}

/// A model error of a component validated with the placeholder prefix `_`, without it.
fn unprefix(e: Error) -> Error {
    match e {
        Error::InvalidModel {
            field,
            value,
            reason,
        } => Error::InvalidModel {
            field: field
                .strip_prefix("_.")
                .map(str::to_string)
                .unwrap_or(field),
            value,
            reason,
        },
        e => e,
    }
}

/// Every plausibility warning of a model, as (field, message).
#[pyfunction]
fn model_warnings(py: Python<'_>, model: &Bound<'_, PyAny>) -> PyResult<Vec<(String, String)>> {
    Ok(warnings_to_py(rotor_spec(py, model)?.warnings()))
}

/// Numbering of a (validated) model: (first DOF of every node, node positions z in m, n_dof,
/// first DOF (x; y follows) of every support).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn topology(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
) -> PyResult<(Vec<usize>, Vec<f64>, usize, Vec<usize>)> {
    let t = rotor_spec(py, model)?.topology();
    Ok((t.node_dof, t.positions, t.n_dof, t.support_dof))
}

// ---------------------------------------------------------------------------------------------
// the assembled rotor

/// The assembled rotor model, built from a model dict (or its JSON).
#[pyclass(frozen, module = "mrrotor._core")]
struct CoreRotor {
    inner: Assembled,
}

#[pymethods]
impl CoreRotor {
    #[new]
    fn new(py: Python<'_>, model: &Bound<'_, PyAny>) -> PyResult<Self> {
        let spec = rotor_spec(py, model)?;
        let inner = assemble(&spec).map_err(|e| to_py(py, e));
        cache_warnings(py)?;
        Ok(Self { inner: inner? })
    }

    /// Number of independent DOFs (coupling flange nodes share theirs).
    #[getter]
    fn n_dof(&self) -> usize {
        self.inner.n_dof
    }

    /// First global DOF of every node (x, y, rx, ry follow).
    #[getter]
    fn node_dof(&self) -> Vec<usize> {
        self.inner.node_dof.clone()
    }

    /// Axial position of every node, m.
    #[getter]
    fn node_positions(&self) -> Vec<f64> {
        self.inner.node_positions()
    }

    /// Names of the nonlinear bearings, in model order.
    #[getter]
    fn bearing_names(&self) -> Vec<String> {
        self.inner.bearings.iter().map(|b| b.law.name()).collect()
    }

    /// Static equilibrium at `speed` (rad/s): (q, coefficients (n_bearings, 8) in the order
    /// kxx kxy kyx kyy cxx cxy cyx cyy).
    fn static_equilibrium<'py>(&self, py: Python<'py>, speed: f64) -> PyResult<PyEquilibrium<'py>> {
        if !speed.is_finite() {
            return Err(to_py(
                py,
                Error::invalid_number("speed", speed, "must be finite (rad/s)"),
            ));
        }
        let a = &self.inner;
        let eq = py
            .detach(|| static_equilibrium(a, speed, 0.0, None, &EquilibriumOptions::default()))
            .map_err(|e| to_py(py, e))?;
        let coeffs = Array2::from_shape_fn((eq.bearings.len(), 8), |(i, j)| {
            let b = &eq.bearings[i];
            if j < 4 {
                b.k[j / 2][j % 2]
            } else {
                b.c[(j - 4) / 2][j % 2]
            }
        });
        Ok((eq.q.into_pyarray(py), coeffs.into_pyarray(py)))
    }

    /// Integrate under the speed `profile` (a dict tagged by `kind`) with `options` (duration,
    /// dt, nodes, decimation, velocities, bearing_forces, tolerance, max_halvings) from
    /// `initial` (None: rest; or (time, phi, q, v)). Returns a dict of arrays, with `error` the
    /// exception of a failed run (the response so far is in the dict) and `interrupted` True
    /// after Ctrl-C. An error before the first step is raised; so is an exception raised by
    /// `callback(t) -> bool` (called every 2000 steps; returning False stops the run).
    /// `currents`: a coil-current schedule (dict tagged by `kind`) or None per nonlinear bearing.
    #[pyo3(signature = (profile, options, initial=None, callback=None, currents=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        profile: &Bound<'py, PyAny>,
        options: &Bound<'py, PyAny>,
        initial: Option<PyState>,
        callback: Option<Py<PyAny>>,
        currents: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let a = &self.inner;
        let prof_spec: ProfileSpec = from_py(py, profile, "speed")?;
        let prof = prof_spec
            .to_profile()
            .map_err(|e| to_py(py, e.within("speed.")))?;
        let spec: SimulateSpec = from_py(py, options, "options")?;
        let t = a.spec.topology();
        let mut plan = spec
            .plan(&t, a.bearings.len(), &prof_spec)
            .map_err(|e| to_py(py, e))?;
        if let Some(c) = currents {
            plan.options.currents = from_py(py, c, "currents")?;
            plan.options.validate().map_err(|e| to_py(py, e))?;
        }
        let init = initial_state(initial);
        let t0 = init.start().0;
        if !t0.is_finite() {
            return Err(to_py(
                py,
                Error::invalid_number("initial", t0, "the start time must be finite"),
            ));
        }
        // the last step is shortened so that the run ends at the requested time
        let t_end = t0 + spec.duration;
        let mut poll = progress::Poll::new(callback);
        let outcome = py.detach(|| {
            run::simulate(
                a,
                &prof,
                t_end,
                spec.dt,
                &init,
                plan.options.clone(),
                &mut |time: f64| poll.go(|| (time,)),
            )
        });
        let interrupted = poll.finish()?;
        let r = &outcome.response;
        let error = match outcome.error {
            None => None,
            Some(Error::Interrupted { .. }) => None,
            Some(e) if r.n_samples() == 0 => return Err(to_py(py, e)),
            Some(e @ Error::InvalidModel { .. }) => return Err(to_py(py, e)),
            Some(e) => Some(to_py(py, e)),
        };
        let d = PyDict::new(py);
        let ns = r.n_samples();
        let m = r.dofs.len();
        d.set_item("time", r.time.clone().into_pyarray(py))?;
        d.set_item("speed", r.speed.clone().into_pyarray(py))?;
        d.set_item("phi", r.phi.clone().into_pyarray(py))?;
        d.set_item("dofs", r.dofs.clone())?;
        d.set_item("nodes", plan.nodes.clone())?;
        d.set_item("q", table(py, &r.q, ns, m)?)?;
        d.set_item(
            "v",
            if spec.velocities {
                Some(table(py, &r.v, ns, m)?)
            } else {
                None
            },
        )?;
        let nb = 2 * a.bearings.len();
        d.set_item(
            "bearing_forces",
            if spec.bearing_forces {
                Some(table(py, &r.bearing_forces, ns, nb)?)
            } else {
                None
            },
        )?;
        put_state(py, &d, &r.final_state)?;
        let st = PyDict::new(py);
        st.set_item("steps", outcome.stats.steps)?;
        st.set_item("substeps", outcome.stats.substeps)?;
        st.set_item("newton_evaluations", outcome.stats.newton_evaluations)?;
        st.set_item("max_evaluations", outcome.stats.max_evaluations)?;
        st.set_item("factorizations", outcome.stats.factorizations)?;
        d.set_item("stats", st)?;
        d.set_item("error", error.map(|e| e.into_value(py)))?;
        d.set_item("interrupted", interrupted)?;
        Ok(d)
    }

    /// Load of the coupling misalignment on all DOFs (N, N m) at shaft angle `phi` (rad),
    /// speed (rad/s) and angular acceleration (rad/s^2).
    fn coupling_load<'py>(
        &self,
        py: Python<'py>,
        phi: f64,
        speed: f64,
        accel: f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let mut f = vec![0.0; self.inner.n_dof];
        mrrotor_core::misalignment::coupling_loads(&self.inner, phi, speed, accel, &mut f);
        f.into_pyarray(py)
    }

    /// The linear part: M, C, G, K (dense, n_dof x n_dof) and the gravity load W.
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let a = &self.inner;
        d.set_item("M", mat_to_py(py, &a.m.to_dense()))?;
        d.set_item("C", mat_to_py(py, &a.c.to_dense()))?;
        d.set_item("G", mat_to_py(py, &a.g.to_dense()))?;
        d.set_item("K", mat_to_py(py, &a.k.to_dense()))?;
        d.set_item("W", a.gravity.clone().into_pyarray(py))?;
        Ok(d)
    }

    /// The linear part as coordinate triplets: M, C, G, K each (values, rows, columns), the
    /// gravity load W and n_dof.
    fn matrices_coo<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let a = &self.inner;
        for (name, m) in [("M", &a.m), ("C", &a.c), ("G", &a.g), ("K", &a.k)] {
            let (mut v, mut r, mut c) = (
                Vec::with_capacity(m.nnz()),
                Vec::with_capacity(m.nnz()),
                Vec::with_capacity(m.nnz()),
            );
            for (i, j, x) in m.iter() {
                v.push(x);
                r.push(i as i64);
                c.push(j as i64);
            }
            d.set_item(
                name,
                (v.into_pyarray(py), r.into_pyarray(py), c.into_pyarray(py)),
            )?;
        }
        d.set_item("W", a.gravity.clone().into_pyarray(py))?;
        d.set_item("n_dof", a.n_dof)?;
        Ok(d)
    }

    /// K and C at `speed` (rad/s) with the speed-dependent (tabulated) bearings added (on
    /// their supports as [a -a; -a a]); film bearings are not included.
    #[allow(clippy::type_complexity)]
    fn matrices_at<'py>(
        &self,
        py: Python<'py>,
        speed: f64,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        if !speed.is_finite() {
            return Err(to_py(
                py,
                Error::invalid_number("speed", speed, "must be finite (rad/s)"),
            ));
        }
        let (k, c) = self.inner.matrices_at(speed);
        Ok((mat_to_py(py, &k.to_dense()), mat_to_py(py, &c.to_dense())))
    }

    /// DOFs (x, y) of the journal and, on a support, of the support ((-1, -1) on ground) of
    /// every nonlinear bearing, in model order: (n_bearings, 4).
    fn bearing_dofs(&self) -> Vec<(usize, usize, i64, i64)> {
        self.inner
            .bearings
            .iter()
            .map(|b| {
                let (sx, sy) = b.support.map_or((-1, -1), |(x, y)| (x as i64, y as i64));
                (b.dof_x, b.dof_y, sx, sy)
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------------------------
// steady points

fn steady_to_py<'py>(
    py: Python<'py>,
    r: &SteadyResult,
    n_nodes: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let sec = Array3::from_shape_vec((r.n_section, n_nodes, 2), r.section.clone())
        .map_err(|e| PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    let tr = Array3::from_shape_vec((r.n_trace, n_nodes, 2), r.trace.clone())
        .map_err(|e| PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    d.set_item("section", sec.into_pyarray(py))?;
    d.set_item("trace", tr.into_pyarray(py))?;
    d.set_item("peaks", r.peaks.clone().into_pyarray(py))?;
    d.set_item("dt", r.dt)?;
    d.set_item("trace_dt", r.trace_dt)?;
    d.set_item("steps", r.stats.steps)?;
    d.set_item("newton_evaluations", r.stats.newton_evaluations)?;
    put_state(py, &d, &r.final_state)?;
    // (kind, message) of a failed point: the sweep goes on and keeps the message
    let err = r.error.as_ref().map(|e| {
        let kind = match e {
            Error::Simulation { .. } => FailureKind::Other.name(),
            Error::SimulationFailed(f) => f.kind.name(),
            Error::InvalidModel { .. } => "model",
            Error::InvalidState { .. } => "invalid_state",
            Error::Contact { .. } => "contact",
            Error::NoConvergence(_) => "convergence",
            Error::Interrupted { .. } => "interrupted",
        };
        (kind, e.to_string())
    });
    d.set_item("error", err)?;
    Ok(d)
}

/// Steady responses of many points in parallel (GIL released): `models` (model dicts or JSON),
/// `speeds` rad/s, `initials` None or (time, phi, q, v) per point, `settings` the shared
/// steady-state settings (a dict, see `SteadyOptions`). `threads` limits the rayon pool (0: all
/// cores).
#[pyfunction]
#[pyo3(signature = (models, speeds, initials, settings, threads=0))]
fn steady_points<'py>(
    py: Python<'py>,
    models: &Bound<'py, PyList>,
    speeds: Vec<f64>,
    initials: Vec<Option<PyState>>,
    settings: &Bound<'py, PyAny>,
    threads: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    if models.len() != speeds.len() || models.len() != initials.len() {
        return Err(to_py(
            py,
            Error::invalid(
                "models",
                format!("{} models", models.len()),
                format!(
                    "{} speeds and {} initials: the lengths must agree",
                    speeds.len(),
                    initials.len()
                ),
            ),
        ));
    }
    if threads > MAX_THREADS {
        return Err(to_py(
            py,
            Error::invalid(
                "threads",
                threads,
                format!("must be <= {MAX_THREADS} (0: all cores)"),
            ),
        ));
    }
    let spec: SteadySpec = from_py(py, settings, "settings")?;
    let settings = spec.to_settings().map_err(|e| to_py(py, e))?;
    let mut asms = Vec::with_capacity(models.len());
    for (i, m) in models.iter().enumerate() {
        let spec = rotor_spec(py, &m).map_err(|e| {
            let msg = e.value(py).to_string();
            error(
                py,
                "ModelError",
                format!("models[{i}]: {msg}"),
                vec![
                    ("field", obj(py, format!("models[{i}]"))),
                    ("reason", obj(py, msg)),
                ],
            )
        })?;
        let a = assemble(&spec).map_err(|e| to_py(py, e));
        cache_warnings(py)?;
        let a = a?;
        settings
            .validate(&a)
            .map_err(|e| to_py(py, e.within("settings.")))?;
        asms.push(a);
    }
    let points: Vec<(&Assembled, f64, InitialState)> = asms
        .iter()
        .zip(speeds.iter())
        .zip(initials)
        .map(|((a, &w), init)| (a, w, initial_state(init)))
        .collect();
    // The batch runs on a worker thread while this one polls Ctrl-C (every POLL_INTERVAL): on
    // Ctrl-C the running points stop at their next step and KeyboardInterrupt is raised (the
    // sweep keeps the points of earlier batches).
    let cancel = AtomicBool::new(false);
    let mut poll = progress::Poll::new(None);
    let results = py.detach(|| {
        std::thread::scope(|scope| {
            let waiter = std::thread::current();
            let (points, settings, cancel) = (&points, &settings, &cancel);
            let worker = scope.spawn(move || {
                let run = || -> Result<Vec<SteadyResult>, String> {
                    if threads == 0 {
                        Ok(steady_batch_until(points, settings, cancel))
                    } else {
                        let pool = rayon::ThreadPoolBuilder::new()
                            .num_threads(threads)
                            .build()
                            .map_err(|e| format!("thread pool: {e}"))?;
                        Ok(pool.install(|| steady_batch_until(points, settings, cancel)))
                    }
                };
                let out = run();
                waiter.unpark();
                out
            });
            while !worker.is_finished() {
                std::thread::park_timeout(POLL_INTERVAL);
                if !worker.is_finished() && !poll.signals() {
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            worker
                .join()
                .unwrap_or_else(|_| Err("a steady point panicked".into()))
        })
    });
    poll.finish_or_raise()?;
    let results = results.map_err(PyRuntimeError::new_err)?;
    let nn = settings.nodes.len();
    results.iter().map(|r| steady_to_py(py, r, nn)).collect()
}

// ---------------------------------------------------------------------------------------------
// single bearings

fn bearing_spec(py: Python<'_>, b: &Bound<'_, PyAny>) -> PyResult<BearingSpec> {
    let spec: BearingSpec = from_py(py, b, "bearing")?;
    spec.validate("").map_err(|e| to_py(py, e))?;
    Ok(spec)
}

/// Film pressure (Pa) of a bearing (a bearing dict) at angles `theta` (rad) and axial position
/// `z` (m), at the coil current `current` (A; None: the bearing's own).
#[pyfunction]
#[pyo3(signature = (bearing, x, y, vx, vy, speed, theta, z, current=None))]
#[allow(clippy::too_many_arguments)]
fn bearing_pressure<'py>(
    py: Python<'py>,
    bearing: &Bound<'py, PyAny>,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    speed: f64,
    theta: PyReadonlyArray1<'py, f64>,
    z: f64,
    current: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    use mrrotor_core::bearing::pressure::{pressures, pressures_at};
    let spec = bearing_spec(py, bearing)?;
    let s = JournalState { x, y, vx, vy };
    let th = theta.as_slice()?;
    let out = py.detach(|| match current {
        Some(current) => pressures_at(&spec, &s, bearing::Operating { speed, current }, th, z),
        None => pressures(&spec, &s, speed, th, z),
    });
    cache_warnings(py)?;
    Ok(out.map_err(|e| to_py(py, e))?.into_pyarray(py))
}

/// Evaluate a bearing (a bearing dict) over 1-D arrays of equal length (the caller broadcasts).
/// Returns forces (n, 2) and, if `jacobian`, the Jacobians (n, 2, 4).
/// `current` (A, same length) evaluates a current-driven law at those coil currents (other laws
/// ignore it); None: the bearing's own current.
#[pyfunction]
#[pyo3(signature = (bearing, x, y, vx, vy, speed, jacobian, current=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn bearing_eval<'py>(
    py: Python<'py>,
    bearing: &Bound<'py, PyAny>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    vx: PyReadonlyArray1<'py, f64>,
    vy: PyReadonlyArray1<'py, f64>,
    speed: PyReadonlyArray1<'py, f64>,
    jacobian: bool,
    current: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Option<Bound<'py, PyArray3<f64>>>)> {
    let spec = bearing_spec(py, bearing)?;
    let built = bearing::build(&spec).map_err(|e| to_py(py, e));
    cache_warnings(py)?;
    let law: Box<dyn bearing::Bearing> = match (built?, spec.clone()) {
        (Some(b), _) => b,
        (None, BearingSpec::Linear(l)) => Box::new(l),
        (None, other) => {
            return Err(to_py(
                py,
                Error::invalid("kind", other.kind(), "this bearing kind has no force law"),
            ));
        }
    };
    let (x, y, vx, vy, w) = (
        x.as_slice()?,
        y.as_slice()?,
        vx.as_slice()?,
        vy.as_slice()?,
        speed.as_slice()?,
    );
    let n = x.len();
    if [y.len(), vx.len(), vy.len(), w.len()]
        .iter()
        .any(|&l| l != n)
    {
        return Err(PyValueError::new_err(
            "x, y, vx, vy and speed must have the same length",
        ));
    }
    let current = current.as_ref().map(|c| c.as_slice()).transpose()?;
    if current.is_some_and(|c| c.len() != n) {
        return Err(PyValueError::new_err("current must have the length of x"));
    }
    let nominal = law.nominal_current();
    let result = py.detach(
        || -> Result<(Array2<f64>, Option<Array3<f64>>), (usize, Error)> {
            let mut f = Array2::<f64>::zeros((n, 2));
            let mut jac = if jacobian {
                Some(Array3::<f64>::zeros((n, 2, 4)))
            } else {
                None
            };
            for i in 0..n {
                let s = JournalState {
                    x: x[i],
                    y: y[i],
                    vx: vx[i],
                    vy: vy[i],
                };
                let op = bearing::Operating {
                    speed: w[i],
                    current: current.map_or(nominal, |c| c[i]),
                };
                if let Some(j) = jac.as_mut() {
                    let fj = law.force_jacobian_at(&s, op).map_err(|e| (i, e))?;
                    for r in 0..2 {
                        f[(i, r)] = fj.force[r];
                        for c in 0..4 {
                            j[(i, r, c)] = fj.jac[r][c];
                        }
                    }
                } else {
                    let fi = law.force_at(&s, op).map_err(|e| (i, e))?;
                    f[(i, 0)] = fi[0];
                    f[(i, 1)] = fi[1];
                }
            }
            Ok((f, jac))
        },
    );
    match result {
        Ok((f, j)) => Ok((f.into_pyarray(py), j.map(|j| j.into_pyarray(py)))),
        Err((i, e)) => {
            let msg = format!("at flat index {i}: {e}");
            let state = |py| {
                vec![
                    ("x", obj(py, x[i])),
                    ("y", obj(py, y[i])),
                    ("vx", obj(py, vx[i])),
                    ("vy", obj(py, vy[i])),
                ]
            };
            Err(match e {
                Error::Contact {
                    bearing,
                    eccentricity_ratio,
                } => {
                    let mut f = state(py);
                    f.extend([
                        ("bearing", obj(py, bearing)),
                        ("eccentricity_ratio", obj(py, eccentricity_ratio)),
                        ("reason", obj(py, "the journal reached the bearing wall")),
                        ("index", obj(py, i)),
                    ]);
                    error(py, "ContactError", msg, f)
                }
                Error::InvalidState {
                    bearing, reason, ..
                } => {
                    let mut f = state(py);
                    f.extend([
                        ("bearing", obj(py, bearing)),
                        ("reason", obj(py, reason)),
                        ("index", obj(py, i)),
                    ]);
                    error(py, "StateError", msg, f)
                }
                e => to_py(py, e),
            })
        }
    }
}

/// Where this process's finite-bearing force tables came from: a dict of counts (built,
/// loaded from the cache folder, found in memory, rejected files at a table's path, tables
/// that could not be written).
#[pyfunction]
fn table_cache_stats(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let s = mrrotor_core::bearing::finite::cache_stats();
    let d = PyDict::new(py);
    d.set_item("built", s.built)?;
    d.set_item("loaded", s.loaded)?;
    d.set_item("memory", s.memory)?;
    d.set_item("rejected", s.rejected)?;
    d.set_item("unwritten", s.unwritten)?;
    Ok(d)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: its first use runs Python code, and a Ctrl-C pending then (at the
    // start of a long call) would become a panic inside the conversion instead of an interrupt.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_class::<CoreRotor>()?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(model_warnings, m)?)?;
    m.add_function(wrap_pyfunction!(topology, m)?)?;
    m.add_function(wrap_pyfunction!(bearing_eval, m)?)?;
    m.add_function(wrap_pyfunction!(steady_points, m)?)?;
    m.add_function(wrap_pyfunction!(bearing_pressure, m)?)?;
    m.add_function(wrap_pyfunction!(table_cache_stats, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::periodic_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::linear_stability, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::pencil_eigen, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::continuation, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "SUGGESTED_RHO_INF",
        mrrotor_core::analysis::continuation::engine::SUGGESTED_RHO_INF,
    )?;
    Ok(())
}
