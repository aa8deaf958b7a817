//! `mrrotor._core`: the thin pyo3 binding of mrrotor-core.
//!
//! Conversions and error mapping only: extract the arguments, release the GIL, call the core, map
//! the core's error onto a Python exception. Models arrive as JSON produced by the validated
//! Python model classes.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use mrrotor_core::bearing::{self, JournalState};
use mrrotor_core::fe::{assemble, Assembled};
use mrrotor_core::model::{BearingSpec, RotorSpec};
use mrrotor_core::Error;

create_exception!(_core, ModelError, PyValueError, "An invalid model parameter.");
create_exception!(_core, StateError, PyValueError, "An inadmissible journal state.");
create_exception!(_core, ContactError, StateError, "The journal reached the bearing wall (e >= c).");
create_exception!(_core, SimulationError, PyRuntimeError, "A time integration failed.");
create_exception!(_core, ConvergenceError, PyRuntimeError, "An iterative solver did not converge.");

/// Map a core error onto the matching Python exception.
fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::InvalidModel { .. } => ModelError::new_err(msg),
        Error::InvalidState { .. } => StateError::new_err(msg),
        Error::Contact { .. } => ContactError::new_err(msg),
        Error::Simulation { .. } | Error::Interrupted { .. } => SimulationError::new_err(msg),
        Error::NoConvergence(_) => ConvergenceError::new_err(msg),
    }
}

fn mat_to_py<'py>(py: Python<'py>, m: &faer::Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// The assembled rotor model (built from the JSON of a validated `mrrotor.Rotor`).
#[pyclass(frozen, module = "mrrotor._core")]
struct CoreRotor {
    inner: Assembled,
}

#[pymethods]
impl CoreRotor {
    #[new]
    fn new(model_json: &str) -> PyResult<Self> {
        let spec = RotorSpec::from_json(model_json).map_err(to_py)?;
        Ok(Self { inner: assemble(&spec).map_err(to_py)? })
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

    /// The linear part: M, C, G, K (dense, n_dof x n_dof) and the gravity load W.
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let a = &self.inner;
        d.set_item("M", mat_to_py(py, &a.m))?;
        d.set_item("C", mat_to_py(py, &a.c))?;
        d.set_item("G", mat_to_py(py, &a.g))?;
        d.set_item("K", mat_to_py(py, &a.k))?;
        d.set_item("W", a.gravity.clone().into_pyarray(py))?;
        Ok(d)
    }
}

/// Evaluate a bearing over 1-D arrays of equal length (the caller broadcasts).
/// Returns forces (n, 2) and, if `jacobian`, the Jacobians (n, 2, 4).
#[pyfunction]
#[pyo3(signature = (spec_json, x, y, vx, vy, speed, jacobian))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn bearing_eval<'py>(
    py: Python<'py>,
    spec_json: &str,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    vx: PyReadonlyArray1<'py, f64>,
    vy: PyReadonlyArray1<'py, f64>,
    speed: PyReadonlyArray1<'py, f64>,
    jacobian: bool,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Option<Bound<'py, PyArray3<f64>>>)> {
    let spec: BearingSpec =
        serde_json::from_str(spec_json).map_err(|e| ModelError::new_err(format!("bearing: {e}")))?;
    let law: Box<dyn bearing::Bearing> = match bearing::build(&spec).map_err(to_py)? {
        Some(b) => b,
        None => match spec {
            BearingSpec::Linear(l) => Box::new(l),
            _ => unreachable!("build returns a law for every nonlinear bearing"),
        },
    };
    let (x, y, vx, vy, w) = (x.as_slice()?, y.as_slice()?, vx.as_slice()?, vy.as_slice()?, speed.as_slice()?);
    let n = x.len();
    if [y.len(), vx.len(), vy.len(), w.len()].iter().any(|&l| l != n) {
        return Err(PyValueError::new_err("x, y, vx, vy and speed must have the same length"));
    }
    let result = py.detach(|| -> Result<(Array2<f64>, Option<Array3<f64>>), (usize, Error)> {
        let mut f = Array2::<f64>::zeros((n, 2));
        let mut jac = if jacobian { Some(Array3::<f64>::zeros((n, 2, 4))) } else { None };
        for i in 0..n {
            let s = JournalState { x: x[i], y: y[i], vx: vx[i], vy: vy[i] };
            if let Some(j) = jac.as_mut() {
                let fj = law.force_jacobian(&s, w[i]).map_err(|e| (i, e))?;
                for r in 0..2 {
                    f[(i, r)] = fj.force[r];
                    for c in 0..4 {
                        j[(i, r, c)] = fj.jac[r][c];
                    }
                }
            } else {
                let fi = law.force(&s, w[i]).map_err(|e| (i, e))?;
                f[(i, 0)] = fi[0];
                f[(i, 1)] = fi[1];
            }
        }
        Ok((f, jac))
    });
    match result {
        Ok((f, j)) => Ok((f.into_pyarray(py), j.map(|j| j.into_pyarray(py)))),
        Err((i, e)) => {
            let err = to_py(e);
            let msg = format!("at flat index {i}: {}", err.value(py));
            Err(match err.is_instance_of::<ContactError>(py) {
                true => ContactError::new_err(msg),
                false if err.is_instance_of::<StateError>(py) => StateError::new_err(msg),
                false => ModelError::new_err(msg),
            })
        }
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<CoreRotor>()?;
    m.add_function(wrap_pyfunction!(bearing_eval, m)?)?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("StateError", py.get_type::<StateError>())?;
    m.add("ContactError", py.get_type::<ContactError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("ConvergenceError", py.get_type::<ConvergenceError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
