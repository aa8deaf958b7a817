//! Single bearings: forces and Jacobians over arrays of journal states, film pressures, and the
//! force-table cache's counts.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::prelude::*;

use mrrotor_core::bearing::{self, JournalState};
use mrrotor_core::model::BearingSpec;
use mrrotor_core::Error;

use crate::errors::{cache_warnings, error, model_error, obj, to_py};
use crate::model::from_py;
use crate::results::result_class;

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
pub fn bearing_pressure<'py>(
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
pub fn bearing_eval<'py>(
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
    let (x, y, vx, vy, w) = states(py, [&x, &y, &vx, &vy, &speed])?;
    let n = x.len();
    let current = current.as_ref().map(|c| c.as_slice()).transpose()?;
    if current.is_some_and(|c| c.len() != n) {
        let lengths = format!("current: {}, x: {n}", current.map_or(0, |c| c.len()));
        return Err(model_error(
            py,
            "current",
            lengths,
            "current must have the length of x",
        ));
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

/// The slices of (x, y, vx, vy, speed), checked to have one length.
#[allow(clippy::type_complexity)]
fn states<'a>(
    py: Python<'_>,
    a: [&'a PyReadonlyArray1<'_, f64>; 5],
) -> PyResult<(&'a [f64], &'a [f64], &'a [f64], &'a [f64], &'a [f64])> {
    let [x, y, vx, vy, w] = [
        a[0].as_slice()?,
        a[1].as_slice()?,
        a[2].as_slice()?,
        a[3].as_slice()?,
        a[4].as_slice()?,
    ];
    let n = x.len();
    if [y.len(), vx.len(), vy.len(), w.len()]
        .iter()
        .any(|&l| l != n)
    {
        let lengths = format!(
            "x: {n}, y: {}, vx: {}, vy: {}, speed: {}",
            y.len(),
            vx.len(),
            vy.len(),
            w.len()
        );
        return Err(model_error(
            py,
            "x",
            lengths,
            "x, y, vx, vy and speed must have the same length",
        ));
    }
    Ok((x, y, vx, vy, w))
}

result_class! {
    /// The state of a contact ring along journal states (one entry per state): penetration
    /// (m, negative when apart), its rate (m/s), the normal force (N, >= 0), the friction
    /// force (N, along the tangent of positive rotation) and the slip velocity (m/s).
    ContactStates {
        penetration: Py<PyArray1<f64>>,
        penetration_rate: Py<PyArray1<f64>>,
        normal_force: Py<PyArray1<f64>>,
        friction_force: Py<PyArray1<f64>>,
        slip_velocity: Py<PyArray1<f64>>,
    }
}

/// The contact state (`ContactStates`) of a contact ring (a bearing dict of kind "contact")
/// over 1-D arrays of journal states of equal length, at shaft speeds `speed` (rad/s).
#[pyfunction]
pub fn contact_state<'py>(
    py: Python<'py>,
    bearing: &Bound<'py, PyAny>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    vx: PyReadonlyArray1<'py, f64>,
    vy: PyReadonlyArray1<'py, f64>,
    speed: PyReadonlyArray1<'py, f64>,
) -> PyResult<ContactStates> {
    let spec = bearing_spec(py, bearing)?;
    let BearingSpec::Contact(ring) = &spec else {
        let why = "must be \"contact\" (a contact ring)";
        return Err(model_error(py, "kind", spec.kind(), why));
    };
    let law = bearing::contact::ContactLaw::from_spec(ring).map_err(|e| to_py(py, e))?;
    let (x, y, vx, vy, w) = states(py, [&x, &y, &vx, &vy, &speed])?;
    let out = py.detach(|| -> Result<[Vec<f64>; 5], Error> {
        let mut out: [Vec<f64>; 5] = Default::default();
        for i in 0..x.len() {
            let s = JournalState {
                x: x[i],
                y: y[i],
                vx: vx[i],
                vy: vy[i],
            };
            let (_, c) = law.evaluate(&s, w[i])?;
            let values = [
                c.penetration,
                c.penetration_rate,
                c.normal_force,
                c.friction_force,
                c.slip_velocity,
            ];
            for (o, v) in out.iter_mut().zip(values) {
                o.push(v);
            }
        }
        Ok(out)
    });
    let [penetration, penetration_rate, normal_force, friction_force, slip_velocity] = out
        .map_err(|e| to_py(py, e))?
        .map(|v| v.into_pyarray(py).unbind());
    Ok(ContactStates {
        penetration,
        penetration_rate,
        normal_force,
        friction_force,
        slip_velocity,
    })
}

result_class! {
    /// Where this process's finite-bearing force tables came from (counts): built, loaded
    /// from the cache folder, found in memory, files rejected at a table's path, tables that
    /// could not be written.
    TableCacheStats {
        built: u64,
        loaded: u64,
        memory: u64,
        rejected: u64,
        unwritten: u64,
    }
}

/// The counts of this process's finite-bearing force tables (`TableCacheStats`).
#[pyfunction]
pub fn table_cache_stats() -> TableCacheStats {
    let s = mrrotor_core::bearing::finite::cache_stats();
    TableCacheStats {
        built: s.built,
        loaded: s.loaded,
        memory: s.memory,
        rejected: s.rejected,
        unwritten: s.unwritten,
    }
}
