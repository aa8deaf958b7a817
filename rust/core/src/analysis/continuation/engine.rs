//! Pseudo-arclength predictor-corrector on a [`Problem`] in scaled unknowns w = (z, pi):
//! Euler predictor along the unit tangent, Newton corrector on
//! `[G(w); c . (w - w_pred)] = 0` (c the last tangent, so that the corrector moves across the
//! branch and folds are passed), step control on the corrector's iterations, the predictor's
//! error and the turn of the tangent; stability changes found by sign changes of test functions
//! and located by the Illinois method along the arclength.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::problem::{Lin, Problem, Spectrum};
use super::{BranchPoint, ContinuationOptions, Progress, SpecialKind};
use crate::error::{Error, Result};

/// A corrected point in scaled unknowns with its linearization.
pub struct Solved {
    pub w: Vec<f64>,
    pub lin: Lin,
    pub iterations: usize,
}

pub struct Engine<'p, P: Problem> {
    pub problem: &'p mut P,
    pub opts: &'p ContinuationOptions,
    /// scaled parameter bounds
    pub lo: f64,
    pub hi: f64,
}

/// A point on the branch with what the next step and the detection need.
pub struct Current {
    pub w: Vec<f64>,
    pub t: Vec<f64>,
    pub lin: Lin,
    pub spectrum: Spectrum,
}

/// A located special point (scaled unknowns), before it is described.
pub struct Located {
    pub kind: SpecialKind,
    pub at: Current,
    pub refined: bool,
    /// the equilibrium's or orbit's unstable side: sign of d(test)/d(pi) (Hopf criticality)
    pub test_slope: f64,
    /// index of the branch point before the special point
    pub after: usize,
}

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn normalize(v: &mut [f64]) {
    let n = dot(v, v).sqrt();
    v.iter_mut().for_each(|x| *x /= n);
}

impl<P: Problem> Engine<'_, P> {
    fn m(&self) -> usize {
        self.problem.dim()
    }

    /// u and p from the scaled unknowns.
    pub fn unscale(&self, w: &[f64]) -> (Vec<f64>, f64) {
        let s = self.problem.scale();
        (w[..s.len()].iter().zip(s).map(|(z, s)| z * s).collect(), w[s.len()] * self.problem.p_scale())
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
        let m = self.m();
        Mat::from_fn(m + 1, m + 1, |i, j| match (i < m, j < m) {
            (true, true) => lin.j[(i, j)],
            (true, false) => lin.jp[i],
            (false, _) => c[j],
        })
    }

    /// The unit tangent at a point: [[J, jp], [c^T]] t = [0, 1], oriented along c.
    pub fn tangent(&self, lin: &Lin, c: &[f64]) -> Result<Vec<f64>> {
        let m = self.m();
        let mut rhs = Mat::from_fn(m + 1, 1, |i, _| f64::from(i == m));
        self.bordered(lin, c).partial_piv_lu().solve_in_place(rhs.as_mut());
        let mut t: Vec<f64> = (0..=m).map(|i| rhs[(i, 0)]).collect();
        if !t.iter().all(|v| v.is_finite()) || dot(&t, &t) == 0.0 {
            return Err(Error::NoConvergence("singular continuation system: no tangent".into()));
        }
        normalize(&mut t);
        Ok(t)
    }

    /// Newton on [G(w); c . w - cv] = 0 from `w`.
    pub fn correct(&mut self, mut w: Vec<f64>, c: &[f64], cv: f64) -> Result<Solved> {
        let m = self.m();
        let mut last = f64::INFINITY;
        for it in 0..=self.opts.corrector_max_iter {
            let lin = self.linearize(&w)?;
            let g = dot(c, &w) - cv;
            let res = lin.r.iter().fold(g.abs(), |a, v| a.max(v.abs()));
            if !res.is_finite() {
                return Err(Error::NoConvergence("non-finite residual".into()));
            }
            if res <= self.opts.tol {
                return Ok(Solved { w, lin, iterations: it });
            }
            if it == self.opts.corrector_max_iter {
                return Err(Error::NoConvergence(format!("corrector: no convergence in {it} Newton iterations (residual {res:.2e})")));
            }
            if it >= 2 && res > 0.5 * last {
                return Err(Error::NoConvergence(format!("corrector: Newton does not converge (residual {res:.2e} after {last:.2e})")));
            }
            last = res;
            let mut rhs = Mat::from_fn(m + 1, 1, |i, _| if i < m { -lin.r[i] } else { -g });
            self.bordered(&lin, c).partial_piv_lu().solve_in_place(rhs.as_mut());
            if !(0..=m).all(|i| rhs[(i, 0)].is_finite()) {
                return Err(Error::NoConvergence("corrector: singular Jacobian".into()));
            }
            for (i, wi) in w.iter_mut().enumerate() {
                *wi += rhs[(i, 0)];
            }
        }
        unreachable!()
    }

    /// Correct at a fixed parameter value (scaled) from w.
    pub fn correct_at(&mut self, w: Vec<f64>, pi: f64) -> Result<Solved> {
        let m = self.m();
        let c: Vec<f64> = (0..=m).map(|i| f64::from(i == m)).collect();
        let mut w = w;
        w[m] = pi;
        self.correct(w, &c, pi)
    }

    pub fn point(&mut self, cur: &Current, iterations: usize, step: f64, observe: &[(usize, usize)]) -> Result<BranchPoint> {
        let (u, p) = self.unscale(&cur.w);
        let measures = self.problem.measures(&u, p, observe)?;
        let sp = &cur.spectrum;
        Ok(BranchPoint {
            parameter: p,
            period: self.problem.period(&u, p),
            state: self.problem.state(&u).to_vec(),
            spectrum: sp.values.clone(),
            trivial: sp.trivial,
            stable: sp.stable(),
            unstable: sp.unstable,
            measures,
            iterations,
            step,
            tangent_p: cur.t[self.m()],
        })
    }

    /// Follow the branch from `start` until the range, `max_points`, a lost branch or the
    /// callback ends it. Returns the points, the located special points and the reason it ended.
    pub fn run(
        &mut self,
        start: Current,
        observe: &[(usize, usize)],
        progress: &mut dyn FnMut(&Progress) -> bool,
        branch: usize,
    ) -> (Vec<BranchPoint>, Vec<Located>, String) {
        let m = self.m();
        let mut points = vec![];
        let mut found = vec![];
        match self.point(&start, 0, 0.0, observe) {
            Ok(p) => points.push(p),
            Err(e) => return (points, found, format!("the first point failed: {e}")),
        }
        let mut cur = start;
        let mut ds = self.opts.step;
        let reason = loop {
            if points.len() >= self.opts.max_points {
                break format!("reached max_points = {}", self.opts.max_points);
            }
            let last = points.last().expect("a point");
            if !progress(&Progress { branch, points: points.len(), parameter: last.parameter, stable: last.stable }) {
                break "interrupted".to_string();
            }
            let (u, p) = self.unscale(&cur.w);
            if let Err(e) = self.problem.set_reference(&u, p) {
                break format!("lost: {e}");
            }
            let mut pred: Vec<f64> = cur.w.iter().zip(&cur.t).map(|(w, t)| w + ds * t).collect();
            let bound = if pred[m] > self.hi {
                Some(self.hi)
            } else if pred[m] < self.lo {
                Some(self.lo)
            } else {
                None
            };
            let solved = match bound {
                Some(b) if cur.t[m] != 0.0 => {
                    let sigma = (b - cur.w[m]) / cur.t[m];
                    pred = cur.w.iter().zip(&cur.t).map(|(w, t)| w + sigma * t).collect();
                    self.correct_at(pred.clone(), b)
                }
                _ => {
                    let cv = dot(&cur.t, &pred);
                    let t = cur.t.clone();
                    self.correct(pred.clone(), &t, cv)
                }
            };
            let accepted = solved.and_then(|s| {
                let t = self.tangent(&s.lin, &cur.t)?;
                let spectrum = self.problem.spectrum(&s.lin)?;
                Ok((s, t, spectrum))
            });
            let (s, t, spectrum) = match accepted {
                Ok(v) => v,
                Err(e) => {
                    ds *= 0.5;
                    if ds < self.opts.min_step {
                        break format!("lost: {e} (step below min_step = {:e})", self.opts.min_step);
                    }
                    continue;
                }
            };
            let err = s.w.iter().zip(&pred).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            let turn = dot(&t, &cur.t);
            if bound.is_none() && (err > self.opts.max_predictor_error || turn < 0.8) && ds > 2.0 * self.opts.min_step {
                ds *= 0.5;
                continue;
            }
            let iterations = s.iterations;
            let next = Current { w: s.w, t, lin: s.lin, spectrum };
            let step = dot(&next.w, &cur.t) - dot(&cur.w, &cur.t);
            // test functions between the two points
            if let Some(kind) = event(&cur, &next, m) {
                let after = points.len() - 1;
                match self.locate(kind, &cur, &next, step, progress, branch) {
                    Ok(mut l) => {
                        l.after = after;
                        found.push(l);
                    }
                    Err(e) => {
                        // keep the end point as the estimate
                        found.push(Located {
                            kind,
                            at: Current { w: next.w.clone(), t: next.t.clone(), lin: self.linearize(&next.w).unwrap_or(clone_lin(&next.lin)), spectrum: next.spectrum.clone() },
                            refined: false,
                            test_slope: 0.0,
                            after,
                        });
                        let _ = e;
                    }
                }
            }
            match self.point(&next, iterations, step, observe) {
                Ok(pt) => points.push(pt),
                Err(e) => break format!("lost: {e}"),
            }
            cur = next;
            if bound.is_some() {
                break "reached the end of the parameter range".to_string();
            }
            let f = match iterations {
                0..=2 => 1.6,
                3 => 1.25,
                4 => 1.0,
                5 => 0.7,
                _ => 0.5,
            };
            ds = (ds * f).min(self.opts.max_step);
            if err > 0.5 * self.opts.max_predictor_error {
                ds *= 0.7;
            }
        };
        (points, found, reason)
    }

    /// Locate a special point between `a` and `b` (arclength `step` apart along a's tangent):
    /// the Illinois method on the kind's test function, each value from a corrected point.
    fn locate(
        &mut self,
        kind: SpecialKind,
        a: &Current,
        b: &Current,
        step: f64,
        progress: &mut dyn FnMut(&Progress) -> bool,
        branch: usize,
    ) -> Result<Located> {
        let m = self.m();
        let ta = test(kind, a, m);
        let tb = test(kind, b, m);
        let slope = (tb - ta) * (b.w[m] - a.w[m]).signum();
        if !(ta.is_finite() && tb.is_finite()) || ta * tb > 0.0 {
            return Err(Error::NoConvergence(format!("{kind:?}: the test function does not change sign ({ta:e}, {tb:e})")));
        }
        let (mut s_lo, mut f_lo, mut p_lo) = (0.0, ta, a.w[m]);
        let (mut s_hi, mut f_hi, mut p_hi) = (step, tb, b.w[m]);
        let mut side = 0i8;
        let mut best: Option<Current> = None;
        let cv0 = dot(&a.t, &a.w);
        let p_tol = self.opts.refine_rtol * (a.w[m].abs().max(b.w[m].abs())).max(1e-6);
        for _ in 0..self.opts.max_refine_iter {
            if (p_hi - p_lo).abs() <= p_tol && (kind != SpecialKind::Fold || (s_hi - s_lo).abs() <= 1e-6 * step.abs()) {
                break;
            }
            if !progress(&Progress { branch, points: 0, parameter: a.w[m] * self.problem.p_scale(), stable: false }) {
                break;
            }
            let mut s = (s_lo * f_hi - s_hi * f_lo) / (f_hi - f_lo);
            if !s.is_finite() || (s - s_lo) * (s - s_hi) >= 0.0 {
                s = 0.5 * (s_lo + s_hi);
            }
            // start from the chord between a and b
            let frac = s / step;
            let w0: Vec<f64> = a.w.iter().zip(&b.w).map(|(x, y)| x + frac * (y - x)).collect();
            let sol = self.correct(w0, &a.t, cv0 + s)?;
            let t = self.tangent(&sol.lin, &a.t)?;
            let spectrum = self.problem.spectrum(&sol.lin)?;
            let c = Current { w: sol.w, t, lin: sol.lin, spectrum };
            let f = test(kind, &c, m);
            let pc = c.w[m];
            if f == 0.0 {
                best = Some(c);
                break;
            }
            if f * f_lo > 0.0 {
                (s_lo, f_lo, p_lo) = (s, f, pc);
                if side == -1 {
                    f_hi *= 0.5;
                }
                side = -1;
            } else {
                (s_hi, f_hi, p_hi) = (s, f, pc);
                if side == 1 {
                    f_lo *= 0.5;
                }
                side = 1;
            }
            best = Some(c);
        }
        let at = match best {
            Some(c) => c,
            None => Current { w: b.w.clone(), t: b.t.clone(), lin: clone_lin(&b.lin), spectrum: b.spectrum.clone() },
        };
        Ok(Located { kind, at, refined: true, test_slope: slope, after: 0 })
    }
}

pub fn clone_lin(l: &Lin) -> Lin {
    Lin { r: l.r.clone(), j: l.j.clone(), jp: l.jp.clone(), raw: l.raw.clone() }
}

/// Values counted as real: |Im| below this fraction of the modulus (or 1). Loose: two real
/// multipliers near 1 (a fold of cycles next to the trivial one) come out of the eigenvalue
/// solver as a pair with Im ~ sqrt(rounding).
const REAL: f64 = 1e-5;

fn is_real(z: c64) -> bool {
    z.im.abs() <= REAL * z.norm().max(1.0)
}

/// The kind of stability change between two points, if any: the unstable count changes (the
/// value nearest the boundary on the more unstable side says how) or the branch turns back in
/// the parameter (a fold).
pub fn event(a: &Current, b: &Current, m: usize) -> Option<SpecialKind> {
    let turned = a.t[m] * b.t[m] < 0.0;
    let (ua, ub) = (a.spectrum.unstable, b.spectrum.unstable);
    if ua == ub {
        return turned.then_some(SpecialKind::Fold);
    }
    let more = if ub > ua { &b.spectrum } else { &a.spectrum };
    // the unstable value nearest the boundary
    let z = more.values.iter().filter(|z| more.margin(**z) > 0.0).min_by(|x, y| more.margin(**x).total_cmp(&more.margin(**y))).copied()?;
    Some(if is_real(z) {
        if more.discrete && z.re < 0.0 {
            SpecialKind::PeriodDoubling
        } else if turned {
            SpecialKind::Fold
        } else {
            SpecialKind::BranchPoint
        }
    } else if more.discrete {
        SpecialKind::NeimarkSacker
    } else {
        SpecialKind::Hopf
    })
}

/// The critical value of a kind at a point: the value nearest its crossing.
pub fn critical(kind: SpecialKind, sp: &Spectrum) -> Option<c64> {
    let target = match (kind, sp.discrete) {
        (SpecialKind::PeriodDoubling, _) => c64::new(-1.0, 0.0),
        (SpecialKind::Fold | SpecialKind::BranchPoint, true) => c64::new(1.0, 0.0),
        (SpecialKind::Fold | SpecialKind::BranchPoint, false) => c64::new(0.0, 0.0),
        (SpecialKind::NeimarkSacker | SpecialKind::Hopf, _) => {
            return sp.values.iter().filter(|z| z.im > 0.0 && !is_real(**z)).min_by(|x, y| sp.margin(**x).abs().total_cmp(&sp.margin(**y).abs())).copied();
        }
    };
    sp.values.iter().min_by(|x, y| (*x - target).norm().total_cmp(&(*y - target).norm())).copied()
}

/// The test function of a kind: the tangent's parameter component (fold), mu - 1 or lambda
/// (branch point), mu + 1 (period doubling), |mu| - 1 (Neimark-Sacker), Re lambda (Hopf).
pub fn test(kind: SpecialKind, c: &Current, m: usize) -> f64 {
    if kind == SpecialKind::Fold {
        return c.t[m];
    }
    let Some(z) = critical(kind, &c.spectrum) else { return f64::NAN };
    match kind {
        SpecialKind::PeriodDoubling => z.re + 1.0,
        SpecialKind::BranchPoint if c.spectrum.discrete => z.re - 1.0,
        _ => c.spectrum.margin(z),
    }
}
