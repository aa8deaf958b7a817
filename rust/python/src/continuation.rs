//! Continuation of equilibria and periodic orbits in the speed or a model parameter, with
//! branch switching and special points: conversions only.

use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Deserialize;
use std::sync::{Arc, Mutex, MutexGuard};

use mrrotor_core::analysis::continuation::{
    self as cont, ContinuationOptions, Family, Initial, Interrupt, Kind, Parameter, Progress,
};
use mrrotor_core::fe::{assemble, Assembled};
use mrrotor_core::Error;

use crate::errors::{cache_warnings, to_py};
use crate::model::{from_py, rotor_spec};

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

pub fn c_parts(v: &[faer::c64]) -> (Vec<f64>, Vec<f64>) {
    (
        v.iter().map(|z| z.re).collect(),
        v.iter().map(|z| z.im).collect(),
    )
}

pub fn assembled(py: Python<'_>, model: &Bound<'_, PyAny>) -> PyResult<Assembled> {
    let spec = rotor_spec(py, model)?;
    let asm = assemble(&spec).map_err(|e| to_py(py, e));
    cache_warnings(py)?;
    asm
}

/// Continuation settings from Python (every field optional).
#[derive(Deserialize)]
#[serde(deny_unknown_fields, default)]
struct Settings {
    step: f64,
    min_step: f64,
    max_step: f64,
    max_parameter_step: Option<f64>,
    min_steps_per_cycle: f64,
    max_refine_iter: usize,
    max_points: usize,
    max_branches: usize,
    corrector_max_iter: usize,
    max_predictor_error: f64,
    tol: f64,
    refine_rtol: f64,
    switch: bool,
    revolutions: usize,
    steps_per_rev: usize,
    switch_amplitude: f64,
    settle_revolutions: usize,
    observe: Vec<(usize, usize)>,
    rho_inf: f64,
}

impl Default for Settings {
    fn default() -> Self {
        let d = ContinuationOptions::default();
        Settings {
            step: d.step,
            min_step: d.min_step,
            max_step: d.max_step,
            max_parameter_step: d.max_parameter_step,
            min_steps_per_cycle: d.min_steps_per_cycle,
            max_refine_iter: d.max_refine_iter,
            max_points: d.max_points,
            max_branches: d.max_branches,
            corrector_max_iter: d.corrector_max_iter,
            max_predictor_error: d.max_predictor_error,
            tol: d.tol,
            refine_rtol: d.refine_rtol,
            switch: d.switch,
            revolutions: d.revolutions,
            steps_per_rev: d.steps_per_rev,
            switch_amplitude: d.switch_amplitude,
            settle_revolutions: d.settle_revolutions,
            observe: d.observe,
            rho_inf: d.newmark.rho_inf,
        }
    }
}

impl Settings {
    fn options(self) -> ContinuationOptions {
        ContinuationOptions {
            step: self.step,
            min_step: self.min_step,
            max_step: self.max_step,
            max_parameter_step: self.max_parameter_step,
            min_steps_per_cycle: self.min_steps_per_cycle,
            max_refine_iter: self.max_refine_iter,
            max_points: self.max_points,
            max_branches: self.max_branches,
            corrector_max_iter: self.corrector_max_iter,
            max_predictor_error: self.max_predictor_error,
            tol: self.tol,
            refine_rtol: self.refine_rtol,
            switch: self.switch,
            revolutions: self.revolutions,
            steps_per_rev: self.steps_per_rev,
            switch_amplitude: self.switch_amplitude,
            settle_revolutions: self.settle_revolutions,
            observe: self.observe,
            newmark: mrrotor_core::integrate::NewmarkOptions {
                rho_inf: self.rho_inf,
                ..Default::default()
            },
        }
    }
}

fn branch_to_py<'py>(py: Python<'py>, b: &cont::Branch) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (kind, multiple) = match b.kind {
        cont::BranchKind::Equilibrium => ("equilibrium", 0),
        cont::BranchKind::Forced { revolutions } => ("forced", revolutions),
        cont::BranchKind::Autonomous { multiple } => ("limit_cycle", multiple),
    };
    d.set_item("kind", kind)?;
    d.set_item("multiple", multiple)?;
    d.set_item("parent", b.parent)?;
    d.set_item("end", b.end.clone())?;
    d.set_item("end_reason", b.end_reason.name())?;
    d.set_item("note", b.note.clone())?;
    d.set_item("lost_unresolved", b.lost_unresolved)?;
    let np = b.points.len();
    let col =
        |f: &dyn Fn(&cont::BranchPoint) -> f64| -> Vec<f64> { b.points.iter().map(f).collect() };
    d.set_item("parameter", col(&|p| p.parameter).into_pyarray(py))?;
    d.set_item("period", col(&|p| p.period).into_pyarray(py))?;
    d.set_item("step", col(&|p| p.step).into_pyarray(py))?;
    d.set_item("tangent_p", col(&|p| p.tangent_p).into_pyarray(py))?;
    d.set_item(
        "stable",
        b.points.iter().map(|p| p.stable).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "unstable",
        b.points.iter().map(|p| p.unstable).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "unresolved_unstable",
        b.points
            .iter()
            .map(|p| p.unresolved_unstable)
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "iterations",
        b.points.iter().map(|p| p.iterations).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "trivial",
        col(&|p| p.trivial.map_or(f64::NAN, |z| z.re)).into_pyarray(py),
    )?;
    let ns = b.points.first().map_or(0, |p| p.spectrum.len());
    let nd = b.points.first().map_or(0, |p| p.state.len());
    let nn = b.points.first().map_or(0, |p| p.measures.len());
    let get = |p: &cont::BranchPoint, i: usize| {
        p.spectrum
            .get(i)
            .copied()
            .unwrap_or(faer::c64::new(f64::NAN, f64::NAN))
    };
    d.set_item(
        "spectrum_re",
        Array2::from_shape_fn((np, ns), |(k, i)| get(&b.points[k], i).re).into_pyarray(py),
    )?;
    d.set_item(
        "spectrum_im",
        Array2::from_shape_fn((np, ns), |(k, i)| get(&b.points[k], i).im).into_pyarray(py),
    )?;
    d.set_item(
        "resolved",
        Array2::from_shape_fn((np, ns), |(k, i)| {
            b.points[k].resolved.get(i).copied().unwrap_or(false)
        })
        .into_pyarray(py),
    )?;
    d.set_item(
        "mode_frequency",
        Array2::from_shape_fn((np, ns), |(k, i)| {
            b.points[k].frequencies.get(i).copied().unwrap_or(f64::NAN)
        })
        .into_pyarray(py),
    )?;
    d.set_item(
        "state",
        Array2::from_shape_fn((np, nd), |(k, i)| {
            b.points[k].state.get(i).copied().unwrap_or(f64::NAN)
        })
        .into_pyarray(py),
    )?;
    d.set_item(
        "measures",
        Array3::from_shape_fn((np, nn, 5), |(k, i, j)| b.points[k].measures[i][j]).into_pyarray(py),
    )?;
    Ok(d)
}

fn special_to_py<'py>(py: Python<'py>, s: &cont::SpecialPoint) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", s.kind.name())?;
    d.set_item("branch", s.branch)?;
    d.set_item("point", s.point)?;
    d.set_item("parameter", s.parameter)?;
    d.set_item("period", s.period)?;
    d.set_item("state", s.state.clone().into_pyarray(py))?;
    let (re, im) = c_parts(&s.spectrum);
    d.set_item("spectrum_re", re.into_pyarray(py))?;
    d.set_item("spectrum_im", im.into_pyarray(py))?;
    d.set_item("critical", (s.critical.re, s.critical.im))?;
    d.set_item("frequency", s.frequency)?;
    d.set_item("angle", s.angle)?;
    d.set_item("refined", s.refined)?;
    d.set_item("child", s.child)?;
    d.set_item("criticality", s.criticality.map(|c| c.name()))?;
    d.set_item("branch_criticality", s.branch_criticality.map(|c| c.name()))?;
    d.set_item("normal_form", s.normal_form)?;
    d.set_item("normal_form_note", s.normal_form_note.clone())?;
    d.set_item("branch_coefficient", s.branch_coefficient)?;
    d.set_item("unstable_side", s.unstable_side)?;
    d.set_item(
        "mode",
        s.mode.as_ref().map(|m| (m.whirl, m.shape, m.frequency)),
    )?;
    Ok(d)
}

/// Continue from `start` to `stop` in `parameter` ("speed", or a model path with `build(p)`
/// returning the model dict at p and `speed` the running speed, rad/s). `kind`: "auto",
/// "equilibrium" or "periodic"; `initial` a state (q for equilibria, the map state (q, v) for
/// orbits) with `initial_period` (s) for an autonomous orbit; `options` a dict of settings;
/// `callback(branch, points, parameter, stable) -> bool` after every point (False stops).
/// Returns a dict: branches, special_points, interrupted.
#[pyfunction]
#[pyo3(signature = (model, parameter, start, stop, options, build=None, speed=0.0, kind="auto", initial=None, initial_period=None, callback=None))]
#[allow(clippy::too_many_arguments)]
pub fn continuation<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    parameter: &str,
    start: f64,
    stop: f64,
    options: &Bound<'py, PyAny>,
    build: Option<Py<PyAny>>,
    speed: f64,
    kind: &str,
    initial: Option<Vec<f64>>,
    initial_period: Option<f64>,
    callback: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let asm = assembled(py, model)?;
    let settings: Settings = from_py(py, options, "options")?;
    let opts = settings.options();
    let kind = match kind {
        "auto" => Kind::Auto,
        "equilibrium" => Kind::Equilibrium,
        "periodic" => Kind::Periodic,
        other => {
            return Err(to_py(
                py,
                Error::invalid(
                    "kind",
                    format!("{other:?}"),
                    "must be 'auto', 'equilibrium' or 'periodic'",
                ),
            ))
        }
    };
    // an exception of the model builder that stops the continuation, to be re-raised
    let raised: Arc<Mutex<Option<PyErr>>> = Arc::default();
    let param = if parameter == "speed" {
        Parameter::Speed
    } else {
        let Some(build) = build else {
            return Err(to_py(
                py,
                Error::invalid(
                    "parameter",
                    parameter,
                    "a model parameter needs its model builder",
                ),
            ));
        };
        let name = parameter.to_string();
        let raised = raised.clone();
        let model_error = py.import("mrrotor.errors")?.getattr("ModelError")?.unbind();
        let build_fn = move |p: f64| -> mrrotor_core::Result<Assembled> {
            let invalid =
                |reason: String| Error::invalid(name.clone(), mrrotor_core::error::show(p), reason);
            Python::attach(|py| {
                if lock(&raised).is_some() {
                    return Err(invalid("the model builder raised an exception (re-raised when the continuation stops)".into()));
                }
                // A ModelError (a parameter value the model refuses) ends the branch; any
                // other exception (Ctrl-C, MemoryError, a bug in the builder) stops the whole
                // continuation and is re-raised.
                let refused = |e: PyErr| {
                    let reason = e.value(py).to_string();
                    if !e.is_instance(py, model_error.bind(py)) {
                        lock(&raised).get_or_insert(e);
                    }
                    invalid(reason)
                };
                let m = build.call1(py, (p,)).map_err(&refused)?;
                let spec = rotor_spec(py, m.bind(py)).map_err(refused)?;
                assemble(&spec)
            })
        };
        Parameter::Model {
            name: parameter.to_string(),
            build: Box::new(build_fn),
        }
    };
    // Ctrl-C inside a point: every period map polls it between its steps (a point of a large
    // model takes seconds); the progress poll between points checks it too
    let signals = Mutex::new(crate::progress::Poll::new(None));
    let hook = || lock(&signals).signals();
    let interrupt = Interrupt::new(&hook);
    let family = Family {
        base: &asm,
        parameter: param,
        speed,
        load: None,
        interrupt: Some(&interrupt),
    };
    let init = initial.map(|state| Initial {
        state,
        period: initial_period,
    });
    let mut poll = crate::progress::Poll::new(callback);
    let result = py.detach(|| {
        cont::continuation(
            &family,
            kind,
            start,
            stop,
            init.as_ref(),
            &opts,
            &mut |p: &Progress| {
                lock(&raised).is_none()
                    && !interrupt.fired()
                    && poll.go(|| (p.branch, p.points, p.parameter, p.stable))
            },
        )
    });
    drop(family);
    cache_warnings(py)?;
    // the builder's exception first: a KeyboardInterrupt there is Ctrl-C, as in the poll
    if let Some(e) = lock(&raised).take() {
        poll.stop(py, e);
    }
    let by_signal = lock(&signals).stopped();
    let interrupted = poll.finish()? || by_signal;
    let out = match result {
        Ok(out) => Some(out),
        // interrupted before the first branch (e.g. while building the model at the start)
        Err(_) if interrupted => None,
        Err(e) => return Err(to_py(py, e)),
    };
    let d = PyDict::new(py);
    let branches = PyList::empty(py);
    for b in out.iter().flat_map(|o| &o.branches) {
        branches.append(branch_to_py(py, b)?)?;
    }
    let special = PyList::empty(py);
    for s in out.iter().flat_map(|o| &o.special_points) {
        special.append(special_to_py(py, s)?)?;
    }
    let unresolved = PyList::empty(py);
    for u in out.iter().flat_map(|o| &o.unresolved) {
        let e = PyDict::new(py);
        e.set_item("kind", u.kind.name())?;
        e.set_item("branch", u.branch)?;
        e.set_item("point", u.point)?;
        e.set_item("lo", u.lo)?;
        e.set_item("hi", u.hi)?;
        e.set_item("reason", u.reason.clone())?;
        unresolved.append(e)?;
    }
    d.set_item("branches", branches)?;
    d.set_item("special_points", special)?;
    d.set_item("unresolved", unresolved)?;
    d.set_item("interrupted", interrupted)?;
    Ok(d)
}
