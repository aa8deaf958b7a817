//! The model: conversions from Python data (the `model_dump()` of the model classes, dicts of
//! options) into the core's serde types with the path of a bad field, validation of components,
//! the topology, and the assembled rotor with its matrices.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;
use pythonize::Depythonizer;
use serde::de::DeserializeOwned;

use mrrotor_core::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use mrrotor_core::bearing::field::{BhCurve, MagneticCircuitSpec};
use mrrotor_core::fe::{assemble, Assembled};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::CurrentSchedule;
use mrrotor_core::model::{BearingSpec, Disk, Material, RigidCoupling, RotorSpec, Shaft, Warning};
use mrrotor_core::options::SteadySpec;
use mrrotor_core::Error;

use crate::errors::{cache_warnings, to_py};
use crate::results::result_class;
use crate::simulate::PyState;

/// Equilibrium displacements and the bearing coefficient table.
type PyEquilibrium<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

result_class! {
    /// The linear part of the assembled rotor, dense (n_dof x n_dof): mass M, damping C,
    /// gyroscopic G (per rad/s), stiffness K, and the gravity load W (n_dof).
    Matrices {
        M: Py<PyArray2<f64>>,
        C: Py<PyArray2<f64>>,
        G: Py<PyArray2<f64>>,
        K: Py<PyArray2<f64>>,
        W: Py<PyArray1<f64>>,
    }
}

/// Coordinate triplets (values, rows, columns) of a sparse matrix.
type Coo = (Py<PyArray1<f64>>, Py<PyArray1<i64>>, Py<PyArray1<i64>>);

result_class! {
    /// The linear part as coordinate triplets (values, rows, columns) of M, C, G, K, the
    /// gravity load W and the number of DOFs.
    MatricesCoo {
        M: Coo,
        C: Coo,
        G: Coo,
        K: Coo,
        W: Py<PyArray1<f64>>,
        n_dof: usize,
    }
}

pub fn mat_to_py<'py>(py: Python<'py>, m: &faer::Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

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
pub fn from_py<T: DeserializeOwned>(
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
pub fn rotor_spec(py: Python<'_>, model: &Bound<'_, PyAny>) -> PyResult<RotorSpec> {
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

// ---------------------------------------------------------------------------------------------
// validation and topology

/// Validate one component of a model (`kind`: "material", "shaft", "disk", "coupling",
/// "bearing", "rotor", "profile", "steady", "current", "circuit", "bh_curve") given as plain data; returns the plausibility
/// warnings as (field, message). For "rotor" these are all the rotor's warnings, its
/// components' included (a component built inside a rotor does not warn on its own).
#[pyfunction]
pub fn validate(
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
            let p: SpeedProfile = from_py(py, value, kind)?;
            p.validate().map_err(|e| to_py(py, e))?;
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
            return Err(to_py(
                py,
                Error::invalid("kind", format!("{kind:?}"), "not a model component"),
            ))
        }
    })
}

/// A model error of a component validated with the placeholder prefix `_`, without it.
fn unprefix(e: Error) -> Error {
    e.map_model(|field, _| {
        if let Some(rest) = field.strip_prefix("_.") {
            *field = rest.to_string();
        }
    })
}

/// Every plausibility warning of a model, as (field, message).
#[pyfunction]
pub fn model_warnings(py: Python<'_>, model: &Bound<'_, PyAny>) -> PyResult<Vec<(String, String)>> {
    Ok(warnings_to_py(rotor_spec(py, model)?.warnings()))
}

/// Numbering of a (validated) model: (first DOF of every node, node positions z in m, n_dof,
/// first DOF (x; y follows) of every support).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn topology(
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
pub struct CoreRotor {
    pub inner: Assembled,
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
    /// `initial` (None: rest; or (time, phi, q, v)). Returns a `Run`, with `error` the
    /// exception of a failed run (the response so far is in the rest) and `interrupted` True
    /// after Ctrl-C. An error before the first step is raised; so is an exception raised by
    /// `callback(t) -> bool` (called every 2000 steps; returning False stops the run).
    /// `currents`: a coil-current schedule (dict tagged by `kind`) or None per nonlinear bearing.
    #[pyo3(signature = (profile, options, initial=None, callback=None, currents=None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        profile: &Bound<'py, PyAny>,
        options: &Bound<'py, PyAny>,
        initial: Option<PyState>,
        callback: Option<Py<PyAny>>,
        currents: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<crate::simulate::Run> {
        crate::simulate::simulate(
            py,
            &self.inner,
            profile,
            options,
            initial,
            callback,
            currents,
        )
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
    fn matrices(&self, py: Python<'_>) -> Matrices {
        let a = &self.inner;
        let dense = |m: &mrrotor_core::linalg::SparseMatrix| mat_to_py(py, &m.to_dense()).unbind();
        Matrices {
            M: dense(&a.m),
            C: dense(&a.c),
            G: dense(&a.g),
            K: dense(&a.k),
            W: a.gravity.clone().into_pyarray(py).unbind(),
        }
    }

    /// The linear part as coordinate triplets: M, C, G, K each (values, rows, columns), the
    /// gravity load W and n_dof.
    fn matrices_coo(&self, py: Python<'_>) -> MatricesCoo {
        let a = &self.inner;
        let coo = |m: &mrrotor_core::linalg::SparseMatrix| {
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
            (
                v.into_pyarray(py).unbind(),
                r.into_pyarray(py).unbind(),
                c.into_pyarray(py).unbind(),
            )
        };
        MatricesCoo {
            M: coo(&a.m),
            C: coo(&a.c),
            G: coo(&a.g),
            K: coo(&a.k),
            W: a.gravity.clone().into_pyarray(py).unbind(),
            n_dof: a.n_dof,
        }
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
