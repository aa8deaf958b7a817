//! Periodic orbits by shooting, with their Floquet multipliers and the orbit's trajectory.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use mrrotor_core::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use mrrotor_core::analysis::periodic::{
    periodic_orbit_interruptible, Crossing, Period, PeriodMap, PhaseCondition, ShootingError,
    ShootingOptions,
};
use mrrotor_core::error::{ConvergenceFailure, Solver};
use mrrotor_core::Error;

use crate::continuation::{assembled, c_parts};
use crate::errors::{convergence_to_py, internal, to_py};
use crate::model::mat_to_py;
use crate::results::result_class;

result_class! {
    /// A periodic orbit: the map state x0 at t0 = 0 and the period (s); the Floquet
    /// multipliers (re, im), the trivial one (re, im) of an autonomous orbit, the stability
    /// verdict (stable, unstable: multipliers outside the unit circle), which multipliers are
    /// resolved and their mode frequencies (rad/s), the critical multiplier as (kind, re, im,
    /// modulus, angle) with kind "fold", "period_doubling" or "neimark_sacker"; the shooting's
    /// scaled residual and iterations, the monodromy matrix, and the trajectory: time (s), shaft
    /// angle (rad) and states (steps + 1 rows).
    Orbit {
        x0: Py<PyArray1<f64>>,
        period: f64,
        multipliers_re: Py<PyArray1<f64>>,
        multipliers_im: Py<PyArray1<f64>>,
        trivial: Option<(f64, f64)>,
        stable: bool,
        unstable: usize,
        resolved: Vec<bool>,
        mode_frequency: Py<PyArray1<f64>>,
        unresolved_unstable: usize,
        critical: Option<(String, f64, f64, f64, f64)>,
        residual: f64,
        iterations: usize,
        monodromy: Py<PyArray2<f64>>,
        time: Py<PyArray1<f64>>,
        phi: Py<PyArray1<f64>>,
        states: Py<PyArray2<f64>>,
    }
}

/// A `ShootingError` with the last iterate, or the mapped error of invalid settings.
fn shooting_to_py(py: Python<'_>, e: ShootingError) -> PyErr {
    let message = e.to_string();
    match e {
        ShootingError::Invalid(e) => to_py(py, e),
        ShootingError::NoConvergence {
            reason,
            iterations,
            x,
            period,
            residual,
        } => {
            let f = ConvergenceFailure::new(Solver::Shooting, reason)
                .with_iterations(iterations)
                .with_residual(residual)
                .with_period(period)
                .with_state(x);
            convergence_to_py(py, message, &f)
        }
    }
}

/// The periodic orbit at `speed` (rad/s): forced of `revolutions` revolutions, or autonomous
/// (`revolutions` None) from `period_guess` (s). `initial`: the map state (q, v) at t0 = 0, shaft
/// angle 0 (None: the static equilibrium, forced orbits only). Returns x0, period,
/// multipliers (re, im), trivial, stable, unstable, critical, residual, iterations, monodromy,
/// time and states along the orbit (steps + 1 rows), as an [`Orbit`].
#[pyfunction]
#[pyo3(signature = (model, speed, revolutions, steps, initial=None, period_guess=None, tol=1e-9, max_iter=40, rho_inf=1.0))]
#[allow(clippy::too_many_arguments)]
pub fn periodic_orbit<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    speed: f64,
    revolutions: Option<usize>,
    steps: usize,
    initial: Option<Vec<f64>>,
    period_guess: Option<f64>,
    tol: f64,
    max_iter: usize,
    rho_inf: f64,
) -> PyResult<Orbit> {
    let asm = assembled(py, model)?;
    if !speed.is_finite() {
        return Err(to_py(
            py,
            Error::invalid_number("speed", speed, "must be finite (rad/s)"),
        ));
    }
    let period = match revolutions {
        Some(k) => Period::Forced { revolutions: k },
        None => match period_guess {
            Some(t) => Period::Autonomous {
                guess: t,
                phase: PhaseCondition::Orthogonal,
            },
            None => {
                return Err(to_py(
                    py,
                    Error::invalid(
                        "period_guess",
                        "None",
                        "an autonomous orbit needs a period guess (s)",
                    ),
                ))
            }
        },
    };
    let mut opts = ShootingOptions {
        steps_per_period: steps,
        tol,
        max_iter,
        ..Default::default()
    };
    // the map of the generalized-alpha method (rho_inf < 1), as continuation may use
    opts.newmark.rho_inf = rho_inf;
    let n = asm.n_dof;
    let guess = match initial {
        Some(g) => g,
        None => {
            let mut q = py
                .detach(|| {
                    static_equilibrium(&asm, speed, 0.0, None, &EquilibriumOptions::default())
                })
                .map(|e| e.q)
                .unwrap_or_else(|_| vec![0.0; n]);
            // (q, v), and the accelerations of the generalized-alpha map's state
            q.resize(if rho_inf < 1.0 { 3 * n } else { 2 * n }, 0.0);
            q
        }
    };
    // Ctrl-C is polled between the steps of the shooting and of the orbit's trajectory
    let mut poll = crate::progress::Poll::new(None);
    let orbit = py.detach(|| {
        periodic_orbit_interruptible(&asm, speed, &period, &guess, &opts, || poll.signals())
    });
    if poll.stopped() {
        poll.finish_or_raise()?;
        unreachable!("a stopped poll raises");
    }
    let orbit = orbit.map_err(|e| shooting_to_py(py, e))?;
    let mut nm = opts.newmark.clone();
    nm.newton_rel_tol = nm
        .newton_rel_tol
        .min(tol * std::f64::consts::PI / (10.0 * steps as f64));
    let tr = py.detach(|| {
        let mut map = PeriodMap::new(&asm, orbit.speed, orbit.steps, nm)?
            .with_start(orbit.t0, orbit.phi0)
            .with_interrupt(|| poll.signals());
        map.trajectory(&orbit.x0, orbit.period)
    });
    poll.finish_or_raise()?;
    let tr = tr.map_err(|e| to_py(py, e))?;
    let (re, im) = c_parts(&orbit.floquet.multipliers);
    let rows = tr.time.len();
    let states = Array2::from_shape_vec((rows, tr.dim), tr.states.clone())
        .map_err(|e| internal(py, format!("shape: {e}")))?;
    let critical = orbit.floquet.critical.map(|c| {
        let (kind, angle) = match c.crossing {
            Crossing::Fold => ("fold", 0.0),
            Crossing::PeriodDoubling => ("period_doubling", std::f64::consts::PI),
            Crossing::NeimarkSacker { angle } => ("neimark_sacker", angle),
        };
        (kind.to_string(), c.value.re, c.value.im, c.modulus, angle)
    });
    Ok(Orbit {
        x0: orbit.x0.clone().into_pyarray(py).unbind(),
        period: orbit.period,
        multipliers_re: re.into_pyarray(py).unbind(),
        multipliers_im: im.into_pyarray(py).unbind(),
        trivial: orbit.floquet.trivial.map(|z| (z.re, z.im)),
        stable: orbit.floquet.stable,
        unstable: orbit.floquet.unstable,
        resolved: orbit.floquet.resolved.clone(),
        mode_frequency: orbit.floquet.frequencies.clone().into_pyarray(py).unbind(),
        unresolved_unstable: orbit.floquet.unresolved_unstable,
        critical,
        residual: orbit.residual,
        iterations: orbit.iterations,
        monodromy: mat_to_py(py, &orbit.monodromy).unbind(),
        time: tr.time.clone().into_pyarray(py).unbind(),
        phi: tr.phi.clone().into_pyarray(py).unbind(),
        states: states.into_pyarray(py).unbind(),
    })
}
