//! Magnetic bearings: the force law and its linearisation, for the linear closed-loop analyses
//! and for tests of the law.

use pyo3::prelude::*;

use mrrotor_core::bearing::magnetic::MagneticBearing;
use mrrotor_core::model::BearingSpec;

use crate::errors::{model_error, to_py};
use crate::model::from_py;

fn magnetic(py: Python<'_>, b: &Bound<'_, PyAny>) -> PyResult<MagneticBearing> {
    match from_py::<BearingSpec>(py, b, "bearing")? {
        BearingSpec::Magnetic(m) => MagneticBearing::new(&m).map_err(|e| to_py(py, e)),
        other => Err(model_error(
            py,
            "kind",
            other.kind(),
            "a magnetic bearing is needed",
        )),
    }
}

/// The force (N) of a magnetic bearing (a bearing dict of kind "magnetic") on the journal at
/// (x, y) (m) with the control currents (ix, iy) (A), its derivatives on (x, y) (N/m) and on
/// (ix, iy) (N/A), each 2 x 2 as nested lists.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn magnetic_force(
    py: Python<'_>,
    bearing: &Bound<'_, PyAny>,
    x: f64,
    y: f64,
    ix: f64,
    iy: f64,
) -> PyResult<(Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>)> {
    let law = magnetic(py, bearing)?;
    let f = law.force(x, y, ix, iy).map_err(|e| to_py(py, e))?;
    let rows = |m: [[f64; 2]; 2]| m.iter().map(|r| r.to_vec()).collect();
    Ok((f.force.to_vec(), rows(f.d_position), rows(f.d_current)))
}

/// (ks, ki) of a magnetic bearing about its centre: ks = 4 k i0^2 / g0^3 (N/m; the force law's
/// stiffness, which enters K as -ks) and ki = 4 k i0 / g0^2 (N/A).
#[pyfunction]
pub fn magnetic_linearization(py: Python<'_>, bearing: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
    Ok(magnetic(py, bearing)?.linearization())
}
