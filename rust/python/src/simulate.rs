//! Time integration: a run under a speed profile (`CoreRotor.simulate`) and batches of steady
//! points in parallel.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::sync::atomic::{AtomicBool, Ordering};

use mrrotor_core::analysis::steady::{steady_batch_until, SteadyResult};
use mrrotor_core::fe::{assemble, Assembled};
use mrrotor_core::integrate::newmark::InitialState;
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::run;
use mrrotor_core::options::{SimulateSpec, SteadySpec};
use mrrotor_core::Error;

use crate::errors::{cache_warnings, error, internal, obj, to_py};
use crate::model::{from_py, rotor_spec};
use crate::progress;
use crate::results::result_class;

/// Most threads a steady-point batch may ask for (a pool is built per call).
const MAX_THREADS: usize = 1024;
/// How often Ctrl-C is polled while a batch of steady points runs on its worker thread.
const POLL_INTERVAL: std::time::Duration = std::time::Duration::from_millis(20);

/// A state handed over from Python: (time s, shaft angle rad, q, v).
pub type PyState = (f64, f64, Vec<f64>, Vec<f64>);

fn table<'py>(
    py: Python<'py>,
    v: &[f64],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), v.to_vec())
        .map_err(|e| internal(py, format!("shape: {e}")))?;
    Ok(a.into_pyarray(py))
}

fn initial_state(init: Option<PyState>) -> InitialState {
    match init {
        None => InitialState::Rest,
        Some((time, phi, q, v)) => InitialState::Given { time, phi, q, v },
    }
}

// ---------------------------------------------------------------------------------------------
// a run

result_class! {
    /// What the stepping of a run did: accepted steps (of any size), of them the steps taken
    /// at a halved size, evaluations of all bearing laws in Newton iterations, the most in one
    /// accepted step, and factorizations of the iteration matrix.
    StepStats {
        steps: usize,
        substeps: usize,
        newton_evaluations: usize,
        max_evaluations: usize,
        factorizations: usize,
    }
}

result_class! {
    /// A time integration: the samples' time (s), speed (rad/s) and shaft angle (rad); the
    /// recorded DOFs (global indices) of the recorded nodes; q (samples x DOFs, m and rad),
    /// v (m/s, rad/s; None unless asked for) and the bearing forces (samples x 2 per nonlinear
    /// bearing, N; None unless asked for); the final state (time, angle, all q, all v); the
    /// integrator's counts (steps, substeps, newton_evaluations, max_evaluations,
    /// factorizations); the error of a failed run (the response so far is the rest) and
    /// whether it was interrupted (Ctrl-C or the callback's False).
    Run {
        time: Py<PyArray1<f64>>,
        speed: Py<PyArray1<f64>>,
        phi: Py<PyArray1<f64>>,
        dofs: Vec<usize>,
        nodes: Vec<usize>,
        q: Py<PyArray2<f64>>,
        v: Option<Py<PyArray2<f64>>>,
        bearing_forces: Option<Py<PyArray2<f64>>>,
        final_time: f64,
        final_phi: f64,
        final_q: Py<PyArray1<f64>>,
        final_v: Py<PyArray1<f64>>,
        stats: Py<StepStats>,
        error: Option<Py<PyAny>>,
        interrupted: bool,
    }
}

pub fn simulate<'py>(
    py: Python<'py>,
    a: &Assembled,
    profile: &Bound<'py, PyAny>,
    options: &Bound<'py, PyAny>,
    initial: Option<PyState>,
    callback: Option<Py<PyAny>>,
    currents: Option<&Bound<'py, PyAny>>,
) -> PyResult<Run> {
    let prof: SpeedProfile = from_py(py, profile, "speed")?;
    prof.validate().map_err(|e| to_py(py, e.within("speed.")))?;
    let spec: SimulateSpec = from_py(py, options, "options")?;
    let t = a.spec.topology();
    let mut plan = spec
        .plan(&t, a.bearings.len(), &prof)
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
    let ns = r.n_samples();
    let m = r.dofs.len();
    let nb = 2 * a.bearings.len();
    let stats = StepStats {
        steps: outcome.stats.steps,
        substeps: outcome.stats.substeps,
        newton_evaluations: outcome.stats.newton_evaluations,
        max_evaluations: outcome.stats.max_evaluations,
        factorizations: outcome.stats.factorizations,
    };
    let s = &r.final_state;
    Ok(Run {
        time: r.time.clone().into_pyarray(py).unbind(),
        speed: r.speed.clone().into_pyarray(py).unbind(),
        phi: r.phi.clone().into_pyarray(py).unbind(),
        dofs: r.dofs.clone(),
        nodes: plan.nodes.clone(),
        q: table(py, &r.q, ns, m)?.unbind(),
        v: if spec.velocities {
            Some(table(py, &r.v, ns, m)?.unbind())
        } else {
            None
        },
        bearing_forces: if spec.bearing_forces {
            Some(table(py, &r.bearing_forces, ns, nb)?.unbind())
        } else {
            None
        },
        final_time: s.time,
        final_phi: s.phi,
        final_q: s.q.clone().into_pyarray(py).unbind(),
        final_v: s.v.clone().into_pyarray(py).unbind(),
        stats: Py::new(py, stats)?,
        error: error.map(|e| e.into_value(py).into_any()),
        interrupted,
    })
}

// ---------------------------------------------------------------------------------------------
// steady points

result_class! {
    /// The steady response of one point of a sweep: Poincare section and trace (samples x
    /// nodes x (x, y), m), the peaks, the sampling intervals (s), the work done, the final
    /// state, and the error of a failed point (an `mrrotor.errors` instance, None for a
    /// converged point: the sweep goes on and keeps its message).
    SteadyPoint {
        section: Py<PyArray3<f64>>,
        trace: Py<PyArray3<f64>>,
        peaks: Py<PyArray1<f64>>,
        dt: f64,
        trace_dt: f64,
        steps: usize,
        newton_evaluations: usize,
        final_time: f64,
        final_phi: f64,
        final_q: Py<PyArray1<f64>>,
        final_v: Py<PyArray1<f64>>,
        error: Option<Py<PyAny>>,
    }
}

fn steady_to_py(py: Python<'_>, r: &SteadyResult, n_nodes: usize) -> PyResult<SteadyPoint> {
    let sec = Array3::from_shape_vec((r.n_section, n_nodes, 2), r.section.clone())
        .map_err(|e| internal(py, format!("shape: {e}")))?;
    let tr = Array3::from_shape_vec((r.n_trace, n_nodes, 2), r.trace.clone())
        .map_err(|e| internal(py, format!("shape: {e}")))?;
    let s = &r.final_state;
    Ok(SteadyPoint {
        section: sec.into_pyarray(py).unbind(),
        trace: tr.into_pyarray(py).unbind(),
        peaks: r.peaks.clone().into_pyarray(py).unbind(),
        dt: r.dt,
        trace_dt: r.trace_dt,
        steps: r.stats.steps,
        newton_evaluations: r.stats.newton_evaluations,
        final_time: s.time,
        final_phi: s.phi,
        final_q: s.q.clone().into_pyarray(py).unbind(),
        final_v: s.v.clone().into_pyarray(py).unbind(),
        error: r
            .error
            .clone()
            .map(|e| to_py(py, e).into_value(py).into_any()),
    })
}

/// Steady responses of many points in parallel (GIL released): `models` (model dicts or JSON),
/// `speeds` rad/s, `initials` None or (time, phi, q, v) per point, `settings` the shared
/// steady-state settings (a dict, see `SteadyOptions`). `threads` limits the rayon pool (0: all
/// cores).
#[pyfunction]
#[pyo3(signature = (models, speeds, initials, settings, threads=0))]
pub fn steady_points<'py>(
    py: Python<'py>,
    models: &Bound<'py, PyList>,
    speeds: Vec<f64>,
    initials: Vec<Option<PyState>>,
    settings: &Bound<'py, PyAny>,
    threads: usize,
) -> PyResult<Vec<SteadyPoint>> {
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
    let results = results.map_err(|e| internal(py, e))?;
    let nn = settings.nodes.len();
    results.iter().map(|r| steady_to_py(py, r, nn)).collect()
}
