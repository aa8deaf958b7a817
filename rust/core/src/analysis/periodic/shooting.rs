//! Periodic orbits by shooting: Newton's method on `P(x) - x = 0` for the period map P of the
//! integrator (so that a converged orbit is an exact periodic solution of the same discrete map
//! a time integration uses), with the monodromy matrix as its Jacobian.
//!
//! * Forced responses (unbalance, coupling misalignment): T = k 2 pi / speed (k revolutions),
//!   N steps of T / N, the state at time t0 with the shaft at angle phi0.
//! * Autonomous responses (oil whirl without forcing): T is an unknown; a phase condition fixes
//!   the point of the orbit ([`PhaseCondition`]), and the Newton system is bordered with dP/dT.
//!
//! Newton steps are damped by backtracking on the residual (a failed trajectory, e.g. a journal
//! reaching the wall, also shortens the step). While the residual falls fast the monodromy of an
//! earlier iterate is reused (chord steps, a trajectory each instead of a trajectory with its
//! tangent); the converged orbit always gets the monodromy at its own state, from which the
//! Floquet multipliers follow. Convergence: Newton's next step, in displacements over the smallest
//! clearance (see [`PeriodMap::scale`]) and the period over itself, below `tol`.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::floquet::Floquet;
use super::map::{MapParameter, MapTangent, PeriodMap, Trajectory};
use crate::analysis::continuation::engine::STAGNATION;
use crate::analysis::spectrum::{MapContext, MIN_STEPS_PER_CYCLE};
use crate::error::{ConvergenceFailure, Error, Result, Solver};
use crate::fe::Assembled;
use crate::integrate::run::has_misalignment;
use crate::integrate::NewmarkOptions;

/// How the point of an autonomous orbit is fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhaseCondition {
    /// A Poincare plane: the state component `index` (0..n displacements, n..2n velocities)
    /// equals `value` at t0 (e.g. a journal velocity component = 0: the orbit starts at an
    /// extreme of that coordinate).
    Plane { index: usize, value: f64 },
    /// Orthogonality to the flow: `<x - x_k, f(x_k)> = 0` with f = (v, a) the time derivative of
    /// the state at the previous iterate x_k (scaled by [`PeriodMap::scale`]).
    Orthogonal,
}

/// The period of the orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Period {
    /// A forced orbit of `revolutions` shaft revolutions: T = revolutions 2 pi / |speed|.
    Forced { revolutions: usize },
    /// An autonomous orbit: T unknown, from `guess` (s).
    Autonomous { guess: f64, phase: PhaseCondition },
}

/// Shooting settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ShootingOptions {
    /// Integration steps per period (default 256).
    pub steps_per_period: usize,
    /// Tolerance on Newton's estimate of the error (its next step) in the displacements over
    /// their scale and the period over itself (default 1e-9, i.e. 1e-9 of the clearance). A velocity is `a1 (q_{n+1} - q_n) - ...` with a1 = 2 N / T,
    /// so the period map is only as smooth as (N / pi) x the integrator's Newton tolerance in
    /// these units: [`periodic_orbit`] tightens `newmark.newton_rel_tol` to `tol pi / (10 N)`
    /// when it is looser.
    pub tol: f64,
    /// Newton updates, chord steps included (default 40, at most 1000).
    pub max_iter: usize,
    /// A chord step (old monodromy) is kept while it reduces the residual at least by this
    /// factor (default 0.25); 0 makes every step a full Newton step.
    pub chord_contraction: f64,
    /// Halvings of a Newton step in the line search (default 12, at most 60).
    pub max_backtracks: usize,
    /// Start of the period: time (s) and shaft angle (rad) (default (0, 0)).
    pub start: (f64, f64),
    /// Derivatives of the map at the converged orbit to return (for continuation).
    pub derivatives: Vec<MapParameter>,
    /// A mode with fewer integration steps per cycle of its own is not resolved by the step and
    /// stays out of the stability verdict (default 6; see [`crate::analysis::spectrum`]).
    pub min_steps_per_cycle: f64,
    pub newmark: NewmarkOptions,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        ShootingOptions {
            steps_per_period: 256,
            tol: 1e-9,
            max_iter: 40,
            chord_contraction: 0.25,
            max_backtracks: 12,
            start: (0.0, 0.0),
            derivatives: vec![],
            min_steps_per_cycle: MIN_STEPS_PER_CYCLE,
            newmark: NewmarkOptions::default(),
        }
    }
}

impl ShootingOptions {
    pub fn validate(&self) -> Result<()> {
        self.newmark.validate()?;
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(Error::invalid("tol", self.tol, "must be finite and > 0"));
        }
        if !(1..=1000).contains(&self.max_iter) {
            return Err(Error::invalid(
                "max_iter",
                self.max_iter,
                "must be in 1..=1000",
            ));
        }
        if !(0.0..1.0).contains(&self.chord_contraction) {
            return Err(Error::invalid(
                "chord_contraction",
                self.chord_contraction,
                "must be in [0, 1)",
            ));
        }
        if self.max_backtracks > 60 {
            return Err(Error::invalid(
                "max_backtracks",
                self.max_backtracks,
                "must be <= 60",
            ));
        }
        if !(self.min_steps_per_cycle.is_finite()
            && (2.0..=1e6).contains(&self.min_steps_per_cycle))
        {
            return Err(Error::invalid(
                "min_steps_per_cycle",
                self.min_steps_per_cycle,
                "must be in [2, 1e6]",
            ));
        }
        if !(self.start.0.is_finite() && self.start.1.is_finite()) {
            return Err(Error::invalid(
                "start",
                format!("{:?}", self.start),
                "must be finite",
            ));
        }
        Ok(())
    }
}

/// A converged periodic orbit.
#[derive(Debug, Clone)]
pub struct PeriodicOrbit {
    /// rad/s
    pub speed: f64,
    /// s
    pub period: f64,
    pub steps: usize,
    /// Time (s) and shaft angle (rad) of the start of the period.
    pub t0: f64,
    pub phi0: f64,
    /// The state at t0 (the map's state: (q, v), or (q, v, a) for the generalized-alpha scheme).
    pub x0: Vec<f64>,
    /// dx(T)/dx(0) at the orbit.
    pub monodromy: Mat<f64>,
    pub floquet: Floquet,
    pub autonomous: bool,
    /// The requested [`ShootingOptions::derivatives`] at the orbit.
    pub derivatives: Vec<Vec<f64>>,
    /// Scaled residual at the orbit.
    pub residual: f64,
    /// Newton updates, monodromy evaluations and trajectories (with or without tangents).
    pub iterations: usize,
    pub monodromies: usize,
    pub trajectories: usize,
}

impl PeriodicOrbit {
    /// The states at every step of the orbit (re-integrated with `newmark`, which should be the
    /// options the orbit was found with).
    pub fn trajectory(&self, asm: &Assembled, newmark: &NewmarkOptions) -> Result<Trajectory> {
        let mut map = PeriodMap::new(asm, self.speed, self.steps, newmark.clone())?
            .with_start(self.t0, self.phi0);
        map.trajectory(&self.x0, self.period)
    }
}

/// Why shooting failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ShootingError {
    /// Invalid settings or guess.
    Invalid(Error),
    /// Newton did not converge; the last iterate is kept.
    NoConvergence {
        reason: String,
        iterations: usize,
        x: Vec<f64>,
        period: f64,
        residual: f64,
    },
}

impl std::fmt::Display for ShootingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShootingError::Invalid(e) => write!(f, "{e}"),
            ShootingError::NoConvergence { reason, iterations, period, residual, .. } => write!(
                f,
                "periodic orbit: {reason} (after {iterations} Newton updates; last iterate: period {period:e} s, scaled residual {residual:e})"
            ),
        }
    }
}

impl std::error::Error for ShootingError {}

impl From<Error> for ShootingError {
    fn from(e: Error) -> Self {
        ShootingError::Invalid(e)
    }
}

impl From<ShootingError> for Error {
    fn from(e: ShootingError) -> Self {
        match e {
            ShootingError::Invalid(e) => e,
            ShootingError::NoConvergence {
                ref x,
                iterations,
                period,
                residual,
                ..
            } => ConvergenceFailure::new(Solver::Shooting, e.to_string())
                .with_iterations(iterations)
                .with_residual(residual)
                .with_period(period)
                .with_state(x.clone())
                .into(),
        }
    }
}

/// The periodic orbit of `asm` at constant `speed` (rad/s) through the state `guess` (the map's
/// state at t0; see [`super::map`]) with the given period, with every load of the model.
pub fn periodic_orbit(
    asm: &Assembled,
    speed: f64,
    period: &Period,
    guess: &[f64],
    opts: &ShootingOptions,
) -> std::result::Result<PeriodicOrbit, ShootingError> {
    shoot(&mut shooting_map(asm, speed, opts)?, period, guess, opts)
}

/// [`periodic_orbit`] polling `interrupt` between the integration steps (see
/// [`PeriodMap::with_interrupt`]): once it returns false the shooting ends with
/// `ShootingError::Invalid(Error::Interrupted { .. })`.
pub fn periodic_orbit_interruptible(
    asm: &Assembled,
    speed: f64,
    period: &Period,
    guess: &[f64],
    opts: &ShootingOptions,
    interrupt: impl FnMut() -> bool,
) -> std::result::Result<PeriodicOrbit, ShootingError> {
    let mut map = shooting_map(asm, speed, opts)?.with_interrupt(interrupt);
    shoot(&mut map, period, guess, opts)
}

/// The period map of [`periodic_orbit`] after checking `opts`: their steps per period, start
/// and integrator, its Newton tolerance tightened to the shooting's.
fn shooting_map<'a>(
    asm: &'a Assembled,
    speed: f64,
    opts: &ShootingOptions,
) -> std::result::Result<PeriodMap<'a>, ShootingError> {
    opts.validate()?;
    let mut newmark = opts.newmark.clone();
    newmark.newton_rel_tol = newmark
        .newton_rel_tol
        .min(opts.tol * std::f64::consts::PI / (10.0 * opts.steps_per_period as f64));
    Ok(PeriodMap::new(asm, speed, opts.steps_per_period, newmark)?
        .with_start(opts.start.0, opts.start.1))
}

/// [`periodic_orbit`] on a period map built by the caller (e.g. with an extra load): its steps
/// per period, start and integrator options are the map's (`opts.steps_per_period`, `start` and
/// `newmark` are not used; see [`ShootingOptions::tol`] for the Newton tolerance it needs).
pub fn shoot(
    map: &mut PeriodMap<'_>,
    period: &Period,
    guess: &[f64],
    opts: &ShootingOptions,
) -> std::result::Result<PeriodicOrbit, ShootingError> {
    opts.validate()?;
    let speed = map.speed();
    let (t_guess, phase) = match *period {
        Period::Forced { revolutions } => {
            if !(1..=1000).contains(&revolutions) {
                return Err(
                    Error::invalid("revolutions", revolutions, "must be in 1..=1000").into(),
                );
            }
            if !(speed.is_finite() && speed != 0.0) {
                return Err(Error::invalid(
                    "speed",
                    speed,
                    "a forced orbit needs a finite, nonzero speed",
                )
                .into());
            }
            (
                revolutions as f64 * std::f64::consts::TAU / speed.abs(),
                None,
            )
        }
        Period::Autonomous { guess, phase } => {
            if !(guess.is_finite() && guess > 0.0) {
                return Err(Error::invalid("period guess", guess, "must be finite and > 0").into());
            }
            let asm = map.model();
            if asm.unbalances.iter().any(|u| u.me != 0.0)
                || has_misalignment(asm)
                || map.has_external_load()
            {
                return Err(Error::invalid(
                    "period",
                    "autonomous",
                    "the model has unbalance, misalignment or external forcing: its orbits are forced (Period::Forced)",
                )
                .into());
            }
            (guess, Some(phase))
        }
    };
    let dim = map.dim();
    if guess.len() != dim {
        return Err(
            Error::invalid("guess", guess.len(), format!("the state has {dim} values")).into(),
        );
    }
    if let Some(i) = guess.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("guess[{i}]"), guess[i], "must be finite").into());
    }
    if let Some(PhaseCondition::Plane { index, value }) = phase {
        if index >= dim || !value.is_finite() {
            return Err(Error::invalid(
                "phase.index",
                index,
                format!("must be < {dim} with a finite value"),
            )
            .into());
        }
    }
    Shooter {
        map,
        opts,
        phase,
        dim,
        iterations: 0,
        monodromies: 0,
        trajectories: 0,
    }
    .solve(guess.to_vec(), t_guess)
}

struct Shooter<'m, 'a> {
    map: &'m mut PeriodMap<'a>,
    opts: &'m ShootingOptions,
    phase: Option<PhaseCondition>,
    dim: usize,
    iterations: usize,
    monodromies: usize,
    trajectories: usize,
}

/// A linearization of the shooting equations at one iterate.
struct Linear {
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    /// the phase row (scaled) and the reference state of an orthogonality condition
    row: Vec<f64>,
    x_ref: Vec<f64>,
}

impl Shooter<'_, '_> {
    fn autonomous(&self) -> bool {
        self.phase.is_some()
    }

    /// The scaled Newton update (the state, then the relative period change of an autonomous
    /// orbit) at `x` with residual `r`: the solution with the factors of `lin` for minus the
    /// scaled residual and phase residual.
    fn newton_update(&self, lin: &Linear, x: &[f64], r: &[f64], scale: &[f64]) -> Mat<f64> {
        let g = self.phase_residual(Some(lin), x, scale);
        let n_aug = self.dim + usize::from(self.autonomous());
        let mut rhs = Mat::from_fn(
            n_aug,
            1,
            |i, _| {
                if i < self.dim {
                    -r[i] / scale[i]
                } else {
                    -g
                }
            },
        );
        lin.lu.solve_in_place(rhs.as_mut());
        rhs
    }

    /// Scaled residual norm of (P(x) - x, phase) and the phase residual.
    fn norm(&self, r: &[f64], g: f64, scale: &[f64]) -> f64 {
        r.iter()
            .zip(scale)
            .fold(g.abs(), |m, (v, s)| m.max((v / s).abs()))
    }

    fn phase_residual(&self, lin: Option<&Linear>, x: &[f64], scale: &[f64]) -> f64 {
        match self.phase {
            None => 0.0,
            Some(PhaseCondition::Plane { index, value }) => (x[index] - value) / scale[index],
            Some(PhaseCondition::Orthogonal) => match lin {
                None => 0.0,
                Some(l) => (0..self.dim)
                    .map(|i| l.row[i] * (x[i] - l.x_ref[i]) / scale[i])
                    .sum(),
            },
        }
    }

    fn fail(&self, reason: String, x: &[f64], period: f64, residual: f64) -> ShootingError {
        // a trajectory cut short by the map's interrupt hook: no convergence failure
        if let Some(time) = self.map.interrupted() {
            return ShootingError::Invalid(Error::Interrupted { time });
        }
        ShootingError::NoConvergence {
            reason,
            iterations: self.iterations,
            x: x.to_vec(),
            period,
            residual,
        }
    }

    /// The flow (v, qdd) at x: the time derivative of the state (zero for the acceleration rows
    /// of the generalized-alpha state).
    fn flow(&mut self, x: &[f64]) -> Result<Vec<f64>> {
        let (t0, phi0) = self.map.start();
        let st = self.map.stepper();
        st.set_map_state(t0, phi0, x)?;
        let s = st.state();
        let mut f = s.v.clone();
        f.extend(&s.a);
        f.resize(x.len(), 0.0);
        Ok(f)
    }

    /// What the classification of the multipliers needs: the scales, the step and the flow.
    fn context(&mut self, x: &[f64], period: f64) -> Result<MapContext> {
        let scale = self.map.scale(period);
        let omega_scale = std::f64::consts::TAU / period;
        let flow = if self.autonomous() {
            let f = self.flow(x)?;
            Some(f.iter().zip(&scale).map(|(fi, s)| fi / s).collect())
        } else {
            None
        };
        Ok(MapContext {
            n: self.map.model().n_dof,
            scale,
            omega_scale,
            dt: period / self.map.steps() as f64,
            flow,
            min_steps_per_cycle: self.opts.min_steps_per_cycle,
        })
    }

    /// The converged orbit at x with its monodromy and multipliers.
    fn finish(
        &mut self,
        x: Vec<f64>,
        period: f64,
        tan: MapTangent,
        res: f64,
        params: &[MapParameter],
    ) -> std::result::Result<PeriodicOrbit, ShootingError> {
        let ctx = self.context(&x, period)?;
        let floquet = Floquet::with_context(tan.monodromy.as_ref(), self.autonomous(), &ctx)?;
        let derivatives = self
            .opts
            .derivatives
            .iter()
            .map(|p| {
                tan.derivatives[params.iter().position(|q| q == p).expect("requested")].clone()
            })
            .collect();
        let (t0, phi0) = self.map.start();
        Ok(PeriodicOrbit {
            speed: self.map.speed(),
            period,
            steps: self.map.steps(),
            t0,
            phi0,
            x0: x,
            monodromy: tan.monodromy,
            floquet,
            autonomous: self.autonomous(),
            derivatives,
            residual: res,
            iterations: self.iterations,
            monodromies: self.monodromies,
            trajectories: self.trajectories,
        })
    }

    fn solve(
        mut self,
        mut x: Vec<f64>,
        mut period: f64,
    ) -> std::result::Result<PeriodicOrbit, ShootingError> {
        let n_aug = self.dim + usize::from(self.autonomous());
        let mut params = self.opts.derivatives.clone();
        if self.autonomous() && !params.contains(&MapParameter::Period) {
            params.push(MapParameter::Period);
        }
        loop {
            // full evaluation: residual and monodromy
            let scale = self.map.scale(period);
            let tan = match self.map.eval_tangent(&x, period, &params) {
                Ok(t) => t,
                Err(e) => {
                    return Err(self.fail(
                        format!("the trajectory from the iterate failed: {e}"),
                        &x,
                        period,
                        f64::NAN,
                    ))
                }
            };
            self.monodromies += 1;
            self.trajectories += 1;
            let mut r: Vec<f64> = tan.x_end.iter().zip(&x).map(|(a, b)| a - b).collect();
            let g = self.phase_residual(None, &x, &scale);
            let mut res = self.norm(&r, g, &scale);
            if !res.is_finite() {
                return Err(self.fail("non-finite residual".into(), &x, period, res));
            }
            // the scaled, bordered Jacobian [[S^-1 (M - I) S, S^-1 dP/dT T], [row, 0]]
            let row = match self.phase {
                None => vec![],
                Some(PhaseCondition::Plane { index, .. }) => {
                    (0..self.dim).map(|i| f64::from(i == index)).collect()
                }
                Some(PhaseCondition::Orthogonal) => {
                    let f = self.flow(&x)?;
                    let w = std::f64::consts::TAU / period;
                    let row: Vec<f64> = f.iter().zip(&scale).map(|(fi, s)| fi / (s * w)).collect();
                    let nrm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !(nrm.is_finite() && nrm > 0.0) {
                        return Err(self.fail(
                            "the flow vanishes at the iterate: an equilibrium, not an orbit".into(),
                            &x,
                            period,
                            res,
                        ));
                    }
                    row.iter().map(|v| v / nrm).collect()
                }
            };
            let dpdt = tan.derivatives.get(
                params
                    .iter()
                    .position(|p| *p == MapParameter::Period)
                    .unwrap_or(usize::MAX),
            );
            let mono = &tan.monodromy;
            let jac = Mat::from_fn(n_aug, n_aug, |i, j| match (i < self.dim, j < self.dim) {
                (true, true) => (mono[(i, j)] - f64::from(i == j)) * scale[j] / scale[i],
                (true, false) => dpdt.map_or(0.0, |d| d[i] * period / scale[i]),
                (false, true) => row[j],
                (false, false) => 0.0,
            });
            let lin = Linear {
                lu: jac.partial_piv_lu(),
                row,
                x_ref: x.clone(),
            };
            // converged when Newton's own estimate of the error, the next step, is below tol in
            // the displacements over the clearance (and the period): a small residual alone is
            // not enough where a multiplier sits near 1 (a stiff mode, a fold), and the velocity
            // components of an unresolved stiff mode carry no accuracy anyone needs
            let newton_step = {
                let rhs = self.newton_update(&lin, &x, &r, &scale);
                let n_dof = self.map.model().n_dof;
                let dq = (0..n_dof.min(self.dim)).fold(0.0f64, |m, i| m.max(rhs[(i, 0)].abs()));
                if self.autonomous() {
                    dq.max(rhs[(self.dim, 0)].abs())
                } else {
                    dq
                }
            };
            if newton_step.is_finite() && newton_step <= self.opts.tol {
                return self.finish(x, period, tan, res, &params);
            }
            if self.iterations >= self.opts.max_iter {
                return Err(self.fail(
                    format!("no convergence in {} Newton updates", self.opts.max_iter),
                    &x,
                    period,
                    res,
                ));
            }
            // Newton step, then chord steps while the residual falls fast
            let mut newton = true;
            loop {
                let rhs = self.newton_update(&lin, &x, &r, &scale);
                let step: Vec<f64> = (0..self.dim).map(|i| rhs[(i, 0)] * scale[i]).collect();
                let dt_rel = if self.autonomous() {
                    rhs[(self.dim, 0)]
                } else {
                    0.0
                };
                if !step.iter().all(|v| v.is_finite()) || !dt_rel.is_finite() {
                    return Err(self.fail(
                        "singular shooting Jacobian (a multiplier at 1?)".into(),
                        &x,
                        period,
                        res,
                    ));
                }
                // backtracking line search on the scaled residual; a failed trajectory shortens too
                let mut alpha = if dt_rel.abs() > 0.5 {
                    0.5 / dt_rel.abs()
                } else {
                    1.0
                };
                let mut accepted = None;
                for _ in 0..=self.opts.max_backtracks {
                    let xt: Vec<f64> = x.iter().zip(&step).map(|(a, d)| a + alpha * d).collect();
                    let pt = period * (1.0 + alpha * dt_rel);
                    self.trajectories += 1;
                    if let Ok(end) = self.map.eval(&xt, pt) {
                        let rt: Vec<f64> = end.iter().zip(&xt).map(|(a, b)| a - b).collect();
                        let st = self.map.scale(pt);
                        let gt = self.phase_residual(Some(&lin), &xt, &st);
                        let rest = self.norm(&rt, gt, &st);
                        if rest.is_finite() && rest < (1.0 - 1e-4 * alpha) * res {
                            accepted = Some((xt, pt, rt, rest));
                            break;
                        }
                    }
                    alpha *= 0.5;
                }
                let Some((xt, pt, rt, rest)) = accepted else {
                    if newton && newton_step <= STAGNATION {
                        // rounding keeps the residual from falling (a stiff shaft): the orbit
                        // is as converged as its evaluation allows
                        return self.finish(x, period, tan, res, &params);
                    }
                    if newton {
                        let why = if res < 1e3 * self.opts.tol {
                            "the residual stagnates near the tolerance (the integrator's accuracy: tighten newmark.newton_rel_tol or loosen tol)"
                        } else {
                            "the line search found no decrease of the residual"
                        };
                        return Err(self.fail(why.into(), &x, period, res));
                    }
                    break; // a chord step that does not help: new monodromy at x
                };
                self.iterations += 1;
                let contraction = rest / res;
                x = xt;
                period = pt;
                r = rt;
                res = rest;
                if res <= self.opts.tol
                    || contraction > self.opts.chord_contraction
                    || self.iterations >= self.opts.max_iter
                {
                    break; // confirm (and get the monodromy) with a full evaluation
                }
                newton = false;
            }
        }
    }
}
