//! Linear analyses: the stability of the static equilibrium and the eigen solve of a pencil.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use mrrotor_core::analysis::equilibrium::EquilibriumOptions;
use mrrotor_core::analysis::periodic::linear_stability as core_linear_stability;
use mrrotor_core::Error;

use crate::continuation::{assembled, c_parts};
use crate::errors::to_py;
use crate::results::result_class;

result_class! {
    /// The eigenvalues (1/s, by decreasing real part: re, im) and eigenvectors (columns on
    /// (q, v): re, im) of a linear system, which of them lie within the solve's resolution,
    /// and (from `linear_stability`) the half-width of each value's neutral band on Re lambda
    /// (1/s; empty from `pencil_eigen`).
    Spectrum {
        eig_re: Py<PyArray1<f64>>,
        eig_im: Py<PyArray1<f64>>,
        vectors_re: Py<PyArray2<f64>>,
        vectors_im: Py<PyArray2<f64>>,
        resolved: Vec<bool>,
        tol: Py<PyArray1<f64>>,
    }
}

result_class! {
    /// The static equilibrium `q` (m, rad) at a speed and the `spectrum` of the system
    /// linearized there.
    EquilibriumStability {
        q: Py<PyArray1<f64>>,
        spectrum: Py<Spectrum>,
    }
}

/// The static equilibrium at `speed` (rad/s) and the eigenvalues (1/s, by decreasing real part)
/// and eigenvectors (columns on (q, v)) of the system linearized there, and which of them the
/// verdict uses and the half-width of each value's neutral band on Re lambda (1/s).
#[pyfunction]
pub fn linear_stability<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    speed: f64,
) -> PyResult<EquilibriumStability> {
    let asm = assembled(py, model)?;
    if !speed.is_finite() {
        return Err(to_py(
            py,
            Error::invalid_number("speed", speed, "must be finite (rad/s)"),
        ));
    }
    let ls = py
        .detach(|| core_linear_stability(&asm, speed, None, &EquilibriumOptions::default()))
        .map_err(|e| to_py(py, e))?;
    let (re, im) = c_parts(&ls.eigenvalues);
    let (m, r) = (ls.eigenvectors.nrows(), ls.eigenvectors.ncols());
    let vr = Array2::from_shape_fn((m, r), |(i, j)| ls.eigenvectors[(i, j)].re);
    let vi = Array2::from_shape_fn((m, r), |(i, j)| ls.eigenvectors[(i, j)].im);
    let resolved = ls.spectrum.modes.iter().map(|md| md.resolved).collect();
    let tol: Vec<f64> = ls.spectrum.modes.iter().map(|md| md.tol).collect();
    let spectrum = Spectrum {
        eig_re: re.into_pyarray(py).unbind(),
        eig_im: im.into_pyarray(py).unbind(),
        vectors_re: vr.into_pyarray(py).unbind(),
        vectors_im: vi.into_pyarray(py).unbind(),
        resolved,
        tol: tol.into_pyarray(py).unbind(),
    };
    Ok(EquilibriumStability {
        q: ls.equilibrium.q.into_pyarray(py).unbind(),
        spectrum: Py::new(py, spectrum)?,
    })
}

/// The eigenvalues (1/s) and eigenvectors (columns (q, v), unit 2-norm) of the pencil
/// `lambda^2 M + lambda D + K` (n x n each), by decreasing real part, and which of them lie within
/// the solve's resolution, the large ones from the first-order matrix where that is more
/// accurate: the one eigen path of `modal` and `linear_stability` (continuation's points use
/// the pencil alone: the small eigenvalues decide stability).
#[pyfunction]
pub fn pencil_eigen<'py>(
    py: Python<'py>,
    m: numpy::PyReadonlyArray2<'py, f64>,
    d: numpy::PyReadonlyArray2<'py, f64>,
    k: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Spectrum> {
    let to_mat = |a: &numpy::PyReadonlyArray2<'py, f64>| {
        let v = a.as_array();
        faer::Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
    };
    let (mm, dd, kk) = (to_mat(&m), to_mat(&d), to_mat(&k));
    let n = kk.nrows();
    let sp = py
        .detach(|| mrrotor_core::analysis::spectrum::linear_spectrum(&mm, &dd, &kk))
        .map_err(|e| to_py(py, e))?;
    let (re, im) = c_parts(&sp.values());
    let r = sp.modes.len();
    let vr = Array2::from_shape_fn((2 * n, r), |(i, j)| sp.modes[j].vector[i].re);
    let vi = Array2::from_shape_fn((2 * n, r), |(i, j)| sp.modes[j].vector[i].im);
    let resolved = sp.modes.iter().map(|md| md.resolved).collect();
    Ok(Spectrum {
        eig_re: re.into_pyarray(py).unbind(),
        eig_im: im.into_pyarray(py).unbind(),
        vectors_re: vr.into_pyarray(py).unbind(),
        vectors_im: vi.into_pyarray(py).unbind(),
        resolved,
        tol: Vec::<f64>::new().into_pyarray(py).unbind(),
    })
}
