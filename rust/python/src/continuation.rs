//! Continuation of equilibria and periodic orbits in the speed or a model parameter, with
//! branch switching and special points: conversions only.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use serde::Deserialize;
use std::sync::{Arc, Mutex, MutexGuard};

use mrrotor_core::analysis::continuation::{
    self as cont, ContinuationOptions, Family, Initial, Interrupt, Kind, Parameter, Progress,
};
use mrrotor_core::fe::{assemble, Assembled};
use mrrotor_core::Error;

use crate::errors::{cache_warnings, to_py};
use crate::model::{from_py, rotor_spec};
use crate::results::result_class;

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

result_class! {
    /// One continued branch: `kind` ("equilibrium", "forced" or "limit_cycle"), `multiple`
    /// (revolutions of a forced orbit's map, the period multiple of a limit cycle; 0 for
    /// equilibria), the `parent` branch it was switched from, why it ended (`end` in words,
    /// `end_reason`: "range_end", "max_points", "lost", "interrupted", "rejoined"), a `note` on
    /// where it started, `lost_unresolved` (> 0: lost where modes the step does not resolve sit
    /// near the unit circle); per point: parameter, period (s), step (arclength), tangent_p
    /// (the tangent's parameter component), stability, iterations, the trivial multiplier (re),
    /// the spectrum (re, im, resolved, mode frequency rad/s) and the state (points x components),
    /// and per observed node the measures (points x nodes x 5: x max, x min, y max, y min,
    /// amplitude; m).
    ContinuationBranch {
        kind: String,
        multiple: usize,
        parent: Option<usize>,
        end: String,
        end_reason: String,
        note: String,
        lost_unresolved: usize,
        parameter: Py<PyArray1<f64>>,
        period: Py<PyArray1<f64>>,
        step: Py<PyArray1<f64>>,
        tangent_p: Py<PyArray1<f64>>,
        stable: Vec<bool>,
        unstable: Vec<usize>,
        unresolved_unstable: Vec<usize>,
        iterations: Vec<usize>,
        trivial: Py<PyArray1<f64>>,
        spectrum_re: Py<PyArray2<f64>>,
        spectrum_im: Py<PyArray2<f64>>,
        resolved: Py<PyArray2<bool>>,
        mode_frequency: Py<PyArray2<f64>>,
        state: Py<PyArray2<f64>>,
        measures: Py<PyArray3<f64>>,
    }
}

result_class! {
    /// A located special point (see `mrrotor.analysis.continuation.SpecialPoint` for the meaning of each field);
    /// `critical` as (re, im), `mode` as (whirl, shape, frequency rad/s).
    ContinuationSpecial {
        kind: String,
        branch: usize,
        point: usize,
        parameter: f64,
        period: f64,
        state: Py<PyArray1<f64>>,
        spectrum_re: Py<PyArray1<f64>>,
        spectrum_im: Py<PyArray1<f64>>,
        critical: (f64, f64),
        frequency: f64,
        angle: f64,
        refined: bool,
        child: Option<usize>,
        criticality: Option<String>,
        branch_criticality: Option<String>,
        normal_form: f64,
        normal_form_note: String,
        branch_coefficient: f64,
        unstable_side: f64,
        mode: Option<(String, String, f64)>,
    }
}

result_class! {
    /// A stability change between parameters `lo` and `hi` of a branch that could not be
    /// located; `reason` says why.
    ContinuationUnresolved {
        kind: String,
        branch: usize,
        point: usize,
        lo: f64,
        hi: f64,
        reason: String,
    }
}

result_class! {
    /// What a continuation returns: its branches, special points, the stability changes it
    /// could not locate, and whether it was interrupted.
    ContinuationRun {
        branches: Vec<Py<ContinuationBranch>>,
        special_points: Vec<Py<ContinuationSpecial>>,
        unresolved: Vec<Py<ContinuationUnresolved>>,
        interrupted: bool,
    }
}

fn branch_to_py(py: Python<'_>, b: &cont::Branch) -> ContinuationBranch {
    let (kind, multiple) = match b.kind {
        cont::BranchKind::Equilibrium => ("equilibrium", 0),
        cont::BranchKind::Forced { revolutions } => ("forced", revolutions),
        cont::BranchKind::Autonomous { multiple } => ("limit_cycle", multiple),
    };
    let np = b.points.len();
    let col = |f: &dyn Fn(&cont::BranchPoint) -> f64| -> Py<PyArray1<f64>> {
        b.points
            .iter()
            .map(f)
            .collect::<Vec<_>>()
            .into_pyarray(py)
            .unbind()
    };
    let ns = b.points.first().map_or(0, |p| p.spectrum.len());
    let nd = b.points.first().map_or(0, |p| p.state.len());
    let nn = b.points.first().map_or(0, |p| p.measures.len());
    let get = |p: &cont::BranchPoint, i: usize| {
        p.spectrum
            .get(i)
            .copied()
            .unwrap_or(faer::c64::new(f64::NAN, f64::NAN))
    };
    let by_mode = |f: &dyn Fn(&cont::BranchPoint, usize) -> f64| {
        Array2::from_shape_fn((np, ns), |(k, i)| f(&b.points[k], i))
            .into_pyarray(py)
            .unbind()
    };
    ContinuationBranch {
        kind: kind.into(),
        multiple,
        parent: b.parent,
        end: b.end.clone(),
        end_reason: b.end_reason.name().into(),
        note: b.note.clone(),
        lost_unresolved: b.lost_unresolved,
        parameter: col(&|p| p.parameter),
        period: col(&|p| p.period),
        step: col(&|p| p.step),
        tangent_p: col(&|p| p.tangent_p),
        stable: b.points.iter().map(|p| p.stable).collect(),
        unstable: b.points.iter().map(|p| p.unstable).collect(),
        unresolved_unstable: b.points.iter().map(|p| p.unresolved_unstable).collect(),
        iterations: b.points.iter().map(|p| p.iterations).collect(),
        trivial: col(&|p| p.trivial.map_or(f64::NAN, |z| z.re)),
        spectrum_re: by_mode(&|p, i| get(p, i).re),
        spectrum_im: by_mode(&|p, i| get(p, i).im),
        resolved: Array2::from_shape_fn((np, ns), |(k, i)| {
            b.points[k].resolved.get(i).copied().unwrap_or(false)
        })
        .into_pyarray(py)
        .unbind(),
        mode_frequency: by_mode(&|p, i| p.frequencies.get(i).copied().unwrap_or(f64::NAN)),
        state: Array2::from_shape_fn((np, nd), |(k, i)| {
            b.points[k].state.get(i).copied().unwrap_or(f64::NAN)
        })
        .into_pyarray(py)
        .unbind(),
        measures: Array3::from_shape_fn((np, nn, 5), |(k, i, j)| b.points[k].measures[i][j])
            .into_pyarray(py)
            .unbind(),
    }
}

fn special_to_py(py: Python<'_>, s: &cont::SpecialPoint) -> ContinuationSpecial {
    let (re, im) = c_parts(&s.spectrum);
    ContinuationSpecial {
        kind: s.kind.name().into(),
        branch: s.branch,
        point: s.point,
        parameter: s.parameter,
        period: s.period,
        state: s.state.clone().into_pyarray(py).unbind(),
        spectrum_re: re.into_pyarray(py).unbind(),
        spectrum_im: im.into_pyarray(py).unbind(),
        critical: (s.critical.re, s.critical.im),
        frequency: s.frequency,
        angle: s.angle,
        refined: s.refined,
        child: s.child,
        criticality: s.criticality.map(|c| c.name().into()),
        branch_criticality: s.branch_criticality.map(|c| c.name().into()),
        normal_form: s.normal_form,
        normal_form_note: s.normal_form_note.clone(),
        branch_coefficient: s.branch_coefficient,
        unstable_side: s.unstable_side,
        mode: s
            .mode
            .as_ref()
            .map(|m| (m.whirl.into(), m.shape.into(), m.frequency)),
    }
}

/// Continue from `start` to `stop` in `parameter` ("speed", or a model path with `build(p)`
/// returning the model dict at p and `speed` the running speed, rad/s). `kind`: "auto",
/// "equilibrium" or "periodic"; `initial` a state (q for equilibria, the map state (q, v) for
/// orbits) with `initial_period` (s) for an autonomous orbit; `options` a dict of settings;
/// `callback(branch, points, parameter, stable) -> bool` after every point (False stops).
/// Returns a `ContinuationRun`.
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
) -> PyResult<ContinuationRun> {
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
    let branches = out
        .iter()
        .flat_map(|o| &o.branches)
        .map(|b| Py::new(py, branch_to_py(py, b)))
        .collect::<PyResult<_>>()?;
    let special_points = out
        .iter()
        .flat_map(|o| &o.special_points)
        .map(|s| Py::new(py, special_to_py(py, s)))
        .collect::<PyResult<_>>()?;
    let unresolved = out
        .iter()
        .flat_map(|o| &o.unresolved)
        .map(|u| {
            let u = ContinuationUnresolved {
                kind: u.kind.name().into(),
                branch: u.branch,
                point: u.point,
                lo: u.lo,
                hi: u.hi,
                reason: u.reason.clone(),
            };
            Py::new(py, u)
        })
        .collect::<PyResult<_>>()?;
    Ok(ContinuationRun {
        branches,
        special_points,
        unresolved,
        interrupted,
    })
}
