//! Pseudo-arclength predictor-corrector on a [`Problem`] in scaled unknowns w = (z, pi), with
//! its step control. The engine knows no kinds of bifurcation: a [`Monitor`] looks at every
//! corrected step (it may ask for a shorter one) and at every accepted one (it finds and locates
//! events, correcting points through the engine).
//!
//! * Predictor: `w_pred = w_k + ds t_k`, t_k the unit tangent in the metric
//!   `|w|^2 = theta |z|_w^2 + pi^2`, `|z|_w` over the displacements and the period only (the
//!   problem's weights): the velocities of a stiff mode are its displacements times
//!   |lambda| / omega, hundreds of times larger in scaled units, and would turn the measured
//!   direction of the branch with every digit of noise.
//! * Corrector: Newton on `[G(w); c . (w - w_pred)] = 0` with `c = W t_k` (the hyperplane normal
//!   to the tangent, so that folds are passed), converged when Newton's next step is below `tol`
//!   in the displacements over the clearance and in the parameter (a residual test would leave a
//!   stiff shaft's equilibria 1e-5 of the clearance from converged).
//! * Step control: the corrector's iterations, the distance from the predictor, the turn of the
//!   tangent, a largest step in parameter units, and the monitor's verdict on the change of the
//!   spectrum; a failed or rejected step is halved down to `min_step`.
//! * Metric: theta = 1 / max(1, |z|)^2 follows the size of the state, so that a resonance whose
//!   amplitude grows to many clearances (linear bearings) does not starve the parameter.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::problem::{Lin, Problem};
use super::{BranchPoint, ContinuationOptions, EndReason, Progress};
use crate::analysis::spectrum::Spectrum;
use crate::error::{ConvergenceFailure, Error, Result, Solver};

/// A corrected point in scaled unknowns with its linearization.
pub struct Solved {
    pub w: Vec<f64>,
    pub lin: Lin,
    pub iterations: usize,
}

/// A point on the branch with what the next step and the monitor need.
pub struct Point {
    pub w: Vec<f64>,
    /// unit tangent in the engine's metric: the direction of the next step
    pub t: Vec<f64>,
    /// the parameter component of the map's own unit tangent: its sign change is a fold
    pub tp: f64,
    pub lin: Lin,
    pub spectrum: Spectrum,
    pub iterations: usize,
}

/// The verdict of a monitor on a corrected step.
pub enum Check {
    /// Accept; the next step may grow by at most this factor (< 1: shrink).
    Accept(f64),
    /// Reject and retry with the step times this factor (< 1), for the reason given.
    Reject(f64, String),
}

/// What watches a branch as it is followed; by default nothing (every step accepted, none
/// stopping the branch).
pub trait Monitor<P: Problem> {
    /// A corrected step from `_a` to `_b` (before it is accepted). `_last_chance`: the step is
    /// at its minimum, a rejection ends the branch.
    fn check(&mut self, _a: &Point, _b: &Point, _last_chance: bool) -> Check {
        Check::Accept(f64::INFINITY)
    }
    /// An accepted step: find and locate what happened between `_a` and `_b`; `_after` is the
    /// index of `_a` on the branch. Returns false to stop (interrupted).
    fn accepted(
        &mut self,
        _eng: &mut Engine<'_, P>,
        _a: &Point,
        _b: &Point,
        _after: usize,
        _progress: &mut dyn FnMut(&Progress) -> bool,
    ) -> bool {
        true
    }
}

/// The monitor of a branch that needs none.
pub struct Silent;

impl<P: Problem> Monitor<P> for Silent {}

pub struct Engine<'p, P: Problem> {
    pub problem: &'p mut P,
    pub opts: &'p ContinuationOptions,
    /// scaled parameter bounds
    pub lo: f64,
    pub hi: f64,
    /// weight of the state in the arclength metric
    pub theta: f64,
}

/// Newton corrections that stop falling below this (scaled: of the clearance) mark a point
/// converged to the precision its evaluation allows: the map's rounding (1e-12-1e-9 of the
/// clearance) divided by the distance of a multiplier to 1 (a whirl cycle near the wall has one
/// at 0.9986) or by a stiff shaft's conditioning.
pub const STAGNATION: f64 = 1e-5;

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// How a branch ended, with its points.
/// The generalized-alpha spectral radius suggested where unresolved modes leave the
/// average-acceleration map ill-conditioned (Python's `rho_inf=None` falls back to it).
pub const SUGGESTED_RHO_INF: f64 = 0.9;

/// The multipliers the time step does not resolve within 0.1 of the unit circle at a periodic
/// branch's last point (0 for equilibria and empty branches).
pub fn unresolved_near_circle(points: &[BranchPoint]) -> usize {
    points.last().map_or(0, |last| {
        if !last.period.is_finite() {
            return 0;
        }
        last.spectrum
            .iter()
            .zip(&last.resolved)
            .filter(|(z, r)| !**r && z.norm() > 0.9)
            .count()
    })
}

pub struct Run {
    pub points: Vec<BranchPoint>,
    pub end: EndReason,
    pub reason: String,
}

impl Run {
    fn new(points: Vec<BranchPoint>, end: EndReason, reason: impl Into<String>) -> Run {
        Run {
            points,
            end,
            reason: reason.into(),
        }
    }
}

impl<'p, P: Problem> Engine<'p, P> {
    pub fn new(problem: &'p mut P, opts: &'p ContinuationOptions, lo: f64, hi: f64) -> Self {
        Engine {
            problem,
            opts,
            lo,
            hi,
            theta: 1.0,
        }
    }

    fn m(&self) -> usize {
        self.problem.dim()
    }

    /// The metric's inner product.
    pub fn inner(&self, a: &[f64], b: &[f64]) -> f64 {
        let m = self.m();
        let w = self.problem.weights();
        self.theta * (0..m).map(|i| w[i] * a[i] * b[i]).sum::<f64>() + a[m] * b[m]
    }

    fn normalize(&self, v: &mut [f64]) {
        let n = self.inner(v, v).sqrt();
        v.iter_mut().for_each(|x| *x /= n);
    }

    /// The row c = W t of the corrector's hyperplane normal to t.
    pub fn row(&self, t: &[f64]) -> Vec<f64> {
        let m = self.m();
        let w = self.problem.weights();
        t.iter()
            .enumerate()
            .map(|(i, v)| if i < m { self.theta * w[i] * v } else { *v })
            .collect()
    }

    /// u and p from the scaled unknowns.
    pub fn unscale(&self, w: &[f64]) -> (Vec<f64>, f64) {
        let s = self.problem.scale();
        (
            w[..s.len()].iter().zip(s).map(|(z, s)| z * s).collect(),
            w[s.len()] * self.problem.p_scale(),
        )
    }

    pub fn scaled(&self, u: &[f64], p: f64) -> Vec<f64> {
        let s = self.problem.scale();
        let mut w: Vec<f64> = u.iter().zip(s).map(|(a, s)| a / s).collect();
        w.push(p / self.problem.p_scale());
        w
    }

    pub fn linearize(&mut self, w: &[f64]) -> Result<Lin> {
        let (u, p) = self.unscale(w);
        self.problem.linearize(&u, p)
    }

    /// The bordered matrix [[J, jp], [c^T]].
    fn bordered(&self, lin: &Lin, c: &[f64]) -> Mat<f64> {
        Self::bordered_with(&lin.j, lin, c)
    }

    fn bordered_with(j: &Mat<f64>, lin: &Lin, c: &[f64]) -> Mat<f64> {
        let m = j.nrows();
        Mat::from_fn(m + 1, m + 1, |i, k| match (i < m, k < m) {
            (true, true) => j[(i, k)],
            (true, false) => lin.jp[i],
            (false, _) => c[k],
        })
    }

    /// The unit tangent at a point: [[J, jp], [c^T]] t = [0, 1], oriented along c, normalized
    /// in the metric.
    pub fn tangent(&self, lin: &Lin, c: &[f64]) -> Result<Vec<f64>> {
        let m = self.m();
        let mut rhs = Mat::from_fn(m + 1, 1, |i, _| f64::from(i == m));
        // the direction without the unresolved modes' spurious sensitivity, where there is one
        Self::bordered_with(lin.j_tangent.as_ref().unwrap_or(&lin.j), lin, c)
            .partial_piv_lu()
            .solve_in_place(rhs.as_mut());
        let mut t: Vec<f64> = (0..=m).map(|i| rhs[(i, 0)]).collect();
        if !t.iter().all(|v| v.is_finite()) || dot(&t, &t) == 0.0 {
            return Err(Error::no_convergence(
                Solver::ContinuationCorrector,
                "singular continuation system: no tangent",
            ));
        }
        self.normalize(&mut t);
        Ok(t)
    }

    /// Newton's next step in the convergence norm: displacements (the problem's weights) and
    /// the parameter.
    fn step_norm(&self, d: &[f64]) -> f64 {
        let m = self.m();
        let w = self.problem.weights();
        (0..m).fold(d[m].abs(), |a, i| a.max(w[i] * d[i].abs()))
    }

    /// Newton on [G(w); c . w - cv] = 0 from `w`, to Newton's error estimate `tol` (module
    /// docs). The returned point is the last iterate whose step was below `tol`, with its own
    /// linearization. Where rounding stops Newton short of `tol` (a stiff shaft: its elastic
    /// forces, 1e9 N for a 1e-5 m deflection, leave ~1e-9 of the clearance of noise in every
    /// step; a nearly neutral mode amplifies the map's noise by 1 / |1 - mu|), the iterate at which the corrections stagnate is accepted when they are
    /// below [`STAGNATION`].
    pub fn correct(&mut self, mut w: Vec<f64>, c: &[f64], cv: f64, tol: f64) -> Result<Solved> {
        let m = self.m();
        let mut last = f64::INFINITY;
        let mut prev: Option<Solved> = None;
        let mut step: Option<Vec<f64>> = None;
        for it in 0..=self.opts.corrector_max_iter {
            // an iterate the model cannot evaluate (a trajectory that fails near the wall) is
            // brought back towards the last good one, four halvings at most
            let lin = match self.linearize(&w) {
                Ok(l) => l,
                Err(e) => {
                    let Some(d) = step.as_mut() else {
                        return Err(e);
                    };
                    let mut result = Err(e);
                    for _ in 0..4 {
                        d.iter_mut().for_each(|v| *v *= 0.5);
                        for (wi, di) in w.iter_mut().zip(d.iter()) {
                            *wi -= di;
                        }
                        result = self.linearize(&w);
                        if result.is_ok() {
                            break;
                        }
                    }
                    result?
                }
            };
            let g = dot(c, &w) - cv;
            let mut rhs = Mat::from_fn(m + 1, 1, |i, _| if i < m { -lin.r[i] } else { -g });
            self.bordered(&lin, c)
                .partial_piv_lu()
                .solve_in_place(rhs.as_mut());
            let d: Vec<f64> = (0..=m).map(|i| rhs[(i, 0)]).collect();
            if !d.iter().all(|v| v.is_finite()) {
                return Err(Error::no_convergence(
                    Solver::ContinuationCorrector,
                    "corrector: singular Jacobian",
                ));
            }
            let size = self.step_norm(&d);
            if size <= tol {
                return Ok(Solved {
                    w,
                    lin,
                    iterations: it,
                });
            }
            // stalled: Newton no longer halves its correction (at it >= 2), or already at the
            // noise floor no longer contracts quadratically
            let stalled = (it >= 2 && size > 0.5 * last)
                || (it >= 1 && size <= STAGNATION && size > 0.25 * last);
            if stalled || it == self.opts.corrector_max_iter {
                if last.min(size) <= STAGNATION {
                    // at the noise floor: the better of the last two iterates; its iterations
                    // count as an easy step (the floor is no reason to shorten the next one)
                    let mut best = match prev {
                        Some(kept) if size > last => kept,
                        _ => Solved {
                            w,
                            lin,
                            iterations: it,
                        },
                    };
                    best.iterations = best.iterations.min(2);
                    return Ok(best);
                }
                let reason = if stalled {
                    format!("corrector: Newton does not converge (correction {size:.2e} after {last:.2e})")
                } else {
                    format!("corrector: no convergence in {it} Newton iterations (last correction {size:.2e})")
                };
                let (u, p) = self.unscale(&w);
                return Err(
                    ConvergenceFailure::new(Solver::ContinuationCorrector, reason)
                        .with_iterations(it)
                        .with_residual(size)
                        .with_parameter(p)
                        .with_state(u)
                        .into(),
                );
            }
            last = size;
            prev = Some(Solved {
                w: w.clone(),
                lin,
                iterations: it,
            });
            for (wi, di) in w.iter_mut().zip(&d) {
                *wi += di;
            }
            step = Some(d);
        }
        unreachable!()
    }

    /// Correct at a fixed parameter value (scaled) from w.
    pub fn correct_at(&mut self, w: Vec<f64>, pi: f64, tol: f64) -> Result<Solved> {
        let m = self.m();
        let c: Vec<f64> = (0..=m).map(|i| f64::from(i == m)).collect();
        let mut w = w;
        w[m] = pi;
        self.correct(w, &c, pi, tol)
    }

    /// A corrected point with its tangent (oriented along `along`) and spectrum.
    pub fn complete(&mut self, s: Solved, along: &[f64]) -> Result<Point> {
        let c = self.row(along);
        let t = self.tangent(&s.lin, &c)?;
        // the fold's test function from the map's own Jacobian (the direction may come from
        // one without the unresolved modes, whose turns are not the map's)
        let tp = match &s.lin.j_tangent {
            None => t[self.m()],
            Some(_) => {
                let m = self.m();
                let mut rhs = Mat::from_fn(m + 1, 1, |i, _| f64::from(i == m));
                self.bordered(&s.lin, &c)
                    .partial_piv_lu()
                    .solve_in_place(rhs.as_mut());
                let mut tt: Vec<f64> = (0..=m).map(|i| rhs[(i, 0)]).collect();
                if !tt.iter().all(|v| v.is_finite()) {
                    return Err(Error::no_convergence(
                        Solver::ContinuationCorrector,
                        "singular continuation system: no tangent",
                    ));
                }
                self.normalize(&mut tt);
                tt[m]
            }
        };
        let spectrum = self.problem.spectrum(&s.lin)?;
        Ok(Point {
            w: s.w,
            t,
            tp,
            lin: s.lin,
            spectrum,
            iterations: s.iterations,
        })
    }

    /// The point at arclength `s` from `a` along its tangent: corrected on the hyperplane
    /// `c_a . w = c_a . w_a + s`, from `w0`.
    pub fn point_at_arclength(
        &mut self,
        a: &Point,
        s: f64,
        w0: Vec<f64>,
        tol: f64,
    ) -> Result<Point> {
        let c = self.row(&a.t);
        let cv = dot(&c, &a.w) + s;
        let sol = self.correct(w0, &c, cv, tol)?;
        self.complete(sol, &a.t)
    }

    /// The branch point record of a point.
    pub fn record(
        &mut self,
        cur: &Point,
        step: f64,
        observe: &[(usize, usize)],
    ) -> Result<BranchPoint> {
        let (u, p) = self.unscale(&cur.w);
        let measures = self.problem.measures(&u, p, observe)?;
        let sp = &cur.spectrum;
        Ok(BranchPoint {
            parameter: p,
            period: self.problem.period(&u, p),
            state: self.problem.state(&u).to_vec(),
            spectrum: sp.values(),
            resolved: sp.modes.iter().map(|m| m.resolved).collect(),
            frequencies: sp.modes.iter().map(|m| m.omega).collect(),
            trivial: sp.trivial.as_ref().map(|m| m.value),
            stable: sp.stable(),
            unstable: sp.unstable,
            unresolved_unstable: sp.unresolved_unstable,
            measures,
            iterations: cur.iterations,
            step,
            tangent_p: cur.tp,
        })
    }

    /// Follow the branch from `start` until the range, `max_points`, a lost branch or the
    /// callback ends it. A branch of orbits lost where modes the step does not resolve sit near
    /// the unit circle says so, and what damps them.
    pub fn run(
        &mut self,
        start: Point,
        monitor: &mut dyn Monitor<P>,
        progress: &mut dyn FnMut(&Progress) -> bool,
        branch: usize,
    ) -> Run {
        let mut run = self.follow_branch(start, monitor, progress, branch);
        if self.problem.interrupted() && run.end != EndReason::Interrupted {
            // the hook stopped a period map inside a point: every evaluation since failed
            let p = run.points.last().map_or(f64::NAN, |q| q.parameter);
            run.end = EndReason::Interrupted;
            run.reason = format!("interrupted after {p:.6e}");
            return run;
        }
        if run.end == EndReason::Lost && self.opts.newmark.rho_inf == 1.0 {
            let near = unresolved_near_circle(&run.points);
            if near > 0 {
                run.reason.push_str(&format!(
                    "; {near} modes the time step does not resolve have multipliers near the unit circle there, which leaves the average-acceleration map ill-conditioned: the generalized-alpha map (rho_inf = {SUGGESTED_RHO_INF}) damps them"
                ));
            }
        }
        run
    }

    fn follow_branch(
        &mut self,
        start: Point,
        monitor: &mut dyn Monitor<P>,
        progress: &mut dyn FnMut(&Progress) -> bool,
        branch: usize,
    ) -> Run {
        let m = self.m();
        let observe = self.opts.observe.clone();
        let mut points = vec![];
        match self.record(&start, 0.0, &observe) {
            Ok(p) => points.push(p),
            Err(e) => {
                return Run::new(
                    points,
                    EndReason::Lost,
                    format!("the first point failed: {e}"),
                )
            }
        }
        let mut cur = start;
        self.adapt_metric(&mut cur);
        let mut ds = self.opts.step;
        let mut peak_defect = 0.0f64;
        let mut overshoot = false;
        // the largest step in scaled parameter units
        let max_dpi = self
            .opts
            .max_parameter_step
            .map(|d| d / self.problem.p_scale());
        loop {
            if points.len() >= self.opts.max_points {
                let last = points.last().expect("a point").parameter;
                return Run::new(
                    points,
                    EndReason::MaxPoints,
                    format!(
                        "reached max_points = {} at {last:.6e}",
                        self.opts.max_points
                    ),
                );
            }
            let last = points.last().expect("a point");
            if !progress(&Progress {
                branch,
                points: points.len(),
                parameter: last.parameter,
                stable: last.stable,
            }) {
                return Run::new(points, EndReason::Interrupted, "interrupted");
            }
            let (u, p) = self.unscale(&cur.w);
            if let Err(e) = self.problem.set_reference(&u, p) {
                return Run::new(points, EndReason::Lost, format!("lost at {p:.6e}: {e}"));
            }
            self.problem.adjust_tangent(&mut cur.t);
            self.normalize(&mut cur.t);
            if let Some(dp) = max_dpi {
                if cur.t[m].abs() * ds > dp {
                    ds = dp / cur.t[m].abs();
                }
            }
            let mut pred: Vec<f64> = cur.w.iter().zip(&cur.t).map(|(w, t)| w + ds * t).collect();
            let bound = if pred[m] > self.hi || (overshoot && cur.t[m] > 0.0) {
                Some(self.hi)
            } else if pred[m] < self.lo || (overshoot && cur.t[m] < 0.0) {
                Some(self.lo)
            } else {
                None
            };
            overshoot = false;
            let tol = self.opts.tol;
            let solved = match bound {
                Some(b) if cur.t[m] != 0.0 => {
                    let sigma = (b - cur.w[m]) / cur.t[m];
                    pred = cur
                        .w
                        .iter()
                        .zip(&cur.t)
                        .map(|(w, t)| w + sigma * t)
                        .collect();
                    self.correct_at(pred.clone(), b, tol)
                }
                _ => {
                    let c = self.row(&cur.t);
                    let cv = dot(&c, &pred);
                    self.correct(pred.clone(), &c, cv, tol)
                }
            };
            let last_chance = ds <= 2.0 * self.opts.min_step;
            let next = solved.and_then(|s| self.complete(s, &cur.t));
            let next = match next {
                Ok(v) => v,
                Err(e) => {
                    ds *= 0.5;
                    if ds < self.opts.min_step {
                        return Run::new(
                            points,
                            EndReason::Lost,
                            format!(
                                "lost at {p:.6e}: {e} (step below min_step = {:e})",
                                self.opts.min_step
                            ),
                        );
                    }
                    continue;
                }
            };
            if bound.is_none() && (next.w[m] > self.hi || next.w[m] < self.lo) {
                // corrected beyond the end of the range: end there instead
                overshoot = true;
                continue;
            }
            let diff: Vec<f64> = next.w.iter().zip(&pred).map(|(x, y)| x - y).collect();
            let err = self.inner(&diff, &diff).sqrt();
            let turn = self.inner(&next.t, &cur.t);
            if bound.is_none() && (err > self.opts.max_predictor_error || turn < 0.8) {
                if !last_chance {
                    ds *= 0.5;
                    continue;
                }
                if turn < 0.8 {
                    // even the smallest step turns: the tangent is ill-determined (two modes at
                    // the boundary at once, or the evaluation's rounding dominates)
                    let deg = turn.clamp(-1.0, 1.0).acos().to_degrees();
                    return Run::new(points, EndReason::Lost, format!("lost at {p:.6e}: the branch's direction is ill-determined (it turns by {deg:.0} degrees in a step of {ds:.1e}): a degenerate point, or the rounding of the evaluation dominates"));
                }
            }
            let grow = match monitor.check(&cur, &next, last_chance || bound.is_some()) {
                Check::Accept(f) => f,
                Check::Reject(f, why) => {
                    if last_chance {
                        return Run::new(
                            points,
                            EndReason::Lost,
                            format!(
                                "lost at {p:.6e}: {why} (step below min_step = {:e})",
                                self.opts.min_step
                            ),
                        );
                    }
                    ds *= f.clamp(0.1, 0.7);
                    continue;
                }
            };
            let step = {
                let c = self.row(&cur.t);
                dot(&c, &next.w) - dot(&c, &cur.w)
            };
            let interrupted = !monitor.accepted(self, &cur, &next, points.len() - 1, progress);
            match self.record(&next, step, &observe) {
                Ok(pt) => points.push(pt),
                Err(e) => return Run::new(points, EndReason::Lost, format!("lost: {e}")),
            }
            if interrupted {
                return Run::new(points, EndReason::Interrupted, "interrupted");
            }
            if let Some(d) = self.problem.halving_defect() {
                peak_defect = peak_defect.max(d);
                if points.len() > 3 && d < 0.05 * peak_defect {
                    let pe = points.last().expect("a point").parameter;
                    return Run::new(points, EndReason::Rejoined, format!("returned to the orbit of half the period at {pe:.6e} (a period doubling of the parent branch)"));
                }
            }
            let iterations = next.iterations;
            cur = next;
            if let Some(b) = bound {
                let p_end = b * self.problem.p_scale();
                return Run::new(
                    points,
                    EndReason::RangeEnd,
                    format!("reached the end of the parameter range at {p_end:.6e}"),
                );
            }
            let f: f64 = match iterations {
                0..=2 => 1.6,
                3 => 1.25,
                4 => 1.0,
                5 => 0.7,
                _ => 0.5,
            };
            ds = (ds * f.min(grow)).clamp(self.opts.min_step, self.opts.max_step);
            if err > 0.5 * self.opts.max_predictor_error {
                ds *= 0.7;
            }
            ds = ds.max(self.opts.min_step);
            self.adapt_metric(&mut cur);
        }
    }

    /// theta = 1 / max(1, |z|_w)^2 at the current point, its tangent renormalized.
    fn adapt_metric(&mut self, cur: &mut Point) {
        let m = self.m();
        let w = self.problem.weights();
        let size = (0..m).fold(0.0f64, |a, i| a.max(w[i] * cur.w[i].abs()));
        self.theta = 1.0 / size.max(1.0).powi(2);
        self.normalize(&mut cur.t);
    }
}
