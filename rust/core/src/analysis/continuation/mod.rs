//! Continuation of static equilibria and periodic orbits in the speed or any model parameter,
//! with the bifurcation points on the way and the branches that start there.
//!
//! * [`problem`]: the equilibrium `K q - W - P F_B(q) = 0` and the period map `P(x) - x = 0`
//!   (forced, or autonomous with the period unknown and a phase condition) as problems in scaled
//!   unknowns, with their Jacobians (the monodromy from the step tangents; the bearing
//!   Jacobians) and the parameter derivative (exact for the speed, central differences for a
//!   model parameter).
//! * [`engine`]: pseudo-arclength predictor-corrector with step control, test functions and
//!   their refinement (Illinois method along the arclength).
//! * [`continuation`]: the driver: the first branch from a converged start, then a period-2k
//!   branch at every period doubling and a limit-cycle branch at every Hopf point.
//!
//! Keller's pseudo-arclength method and the test functions follow Seydel, *Practical Bifurcation
//! and Stability Analysis* (2010), ch. 4-7, and Kuznetsov, *Elements of Applied Bifurcation
//! Theory* (2004), ch. 10.

pub mod engine;
pub mod problem;

#[cfg(test)]
mod tests;

use std::collections::VecDeque;

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::analysis::eigen::balanced_eigen;
use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::analysis::periodic::{shoot, Period, PeriodMap, PhaseCondition, ShootingOptions};
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run::has_misalignment;
use crate::integrate::{InitialState, NewmarkOptions, Simulator};
use engine::{dot, Current, Engine, Located};
pub use problem::{length_scale, EquilibriumProblem, Family, Parameter, PeriodicProblem, Problem, Spectrum};

/// What is continued.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Equilibrium,
    Periodic,
    /// Periodic orbits of a forced rotor, equilibria (then limit cycles from their Hopf points)
    /// of an unforced one.
    Auto,
}

/// The kinds of special points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecialKind {
    /// The branch turns back in the parameter (a multiplier at +1 / an eigenvalue at 0).
    Fold,
    /// A multiplier through +1 (an eigenvalue through 0) without a turn: a pitchfork or
    /// transcritical branch point.
    BranchPoint,
    /// A multiplier through -1.
    PeriodDoubling,
    /// A complex pair of multipliers through the unit circle.
    NeimarkSacker,
    /// A complex pair of eigenvalues of an equilibrium through the imaginary axis.
    Hopf,
}

impl SpecialKind {
    pub fn name(self) -> &'static str {
        match self {
            SpecialKind::Fold => "fold",
            SpecialKind::BranchPoint => "branch_point",
            SpecialKind::PeriodDoubling => "period_doubling",
            SpecialKind::NeimarkSacker => "neimark_sacker",
            SpecialKind::Hopf => "hopf",
        }
    }
}

/// The kinds of branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchKind {
    Equilibrium,
    /// Forced orbits of `revolutions` shaft revolutions.
    Forced { revolutions: usize },
    /// Autonomous orbits (free whirl), period unknown; `multiple` periods of the first cycle.
    Autonomous { multiple: usize },
}

impl BranchKind {
    pub fn name(self) -> &'static str {
        match self {
            BranchKind::Equilibrium => "equilibrium",
            BranchKind::Forced { .. } => "forced",
            BranchKind::Autonomous { .. } => "limit_cycle",
        }
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The parameter value (rad/s for the speed, the model's unit otherwise).
    pub parameter: f64,
    /// s (NaN for equilibria).
    pub period: f64,
    /// The map state x(t0) = (q, v) of an orbit, or q of an equilibrium.
    pub state: Vec<f64>,
    /// Nontrivial Floquet multipliers by decreasing modulus, or eigenvalues (1/s) by decreasing
    /// real part.
    pub spectrum: Vec<c64>,
    /// The trivial multiplier of an autonomous orbit.
    pub trivial: Option<c64>,
    pub stable: bool,
    pub unstable: usize,
    /// Per observed node: max x, min x, max y, min y over the orbit and the largest distance
    /// from its mean point (m).
    pub measures: Vec<[f64; 5]>,
    /// Corrector iterations.
    pub iterations: usize,
    /// The scaled arclength step to this point.
    pub step: f64,
    /// d(parameter)/d(arclength), scaled: its sign change is a fold.
    pub tangent_p: f64,
}

/// Super- or subcritical Hopf point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criticality {
    /// The limit cycles exist where the equilibrium is unstable (a stable whirl grows from zero).
    Supercritical,
    /// The cycles exist where the equilibrium is stable (unstable cycles; a jump and hysteresis).
    Subcritical,
}

/// A located bifurcation point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    pub kind: SpecialKind,
    pub branch: usize,
    /// Index of the branch point just before it.
    pub point: usize,
    pub parameter: f64,
    pub period: f64,
    pub state: Vec<f64>,
    pub spectrum: Vec<c64>,
    /// The multiplier or eigenvalue at the crossing.
    pub critical: c64,
    /// Hopf: the frequency Im(lambda) of the critical pair, rad/s (NaN otherwise).
    pub frequency: f64,
    /// Neimark-Sacker: the angle arg(mu) of the critical pair, rad (NaN otherwise).
    pub angle: f64,
    /// Located by the refinement to `refine_rtol` (false: the end point of the bracketing step).
    pub refined: bool,
    /// The branch that starts here, if one was switched to.
    pub child: Option<usize>,
    /// Hopf points with a limit-cycle branch.
    pub criticality: Option<Criticality>,
    /// Hopf points with a limit-cycle branch: (p1 - p_H) / a^2, p1 the parameter of the first
    /// cycle, a its amplitude over the smallest clearance (the sign with the side on which
    /// the equilibrium is unstable gives the criticality).
    pub branch_coefficient: f64,
}

/// A branch: its points in order of arclength and why it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    pub kind: BranchKind,
    /// The special point it started from.
    pub parent: Option<usize>,
    pub points: Vec<BranchPoint>,
    pub end: String,
}

/// Everything computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuation {
    pub parameter: String,
    pub branches: Vec<Branch>,
    pub special_points: Vec<SpecialPoint>,
}

/// Reported to the progress callback (returning false stops).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub branch: usize,
    pub points: usize,
    pub parameter: f64,
    pub stable: bool,
}

/// A start: a state (an equilibrium's q, an orbit's map state) and, for autonomous orbits, the
/// period (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Initial {
    pub state: Vec<f64>,
    pub period: Option<f64>,
}

/// Settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationOptions {
    /// First arclength step in scaled units (parameter over its range, displacements over the
    /// smallest clearance) (default 0.02).
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// Points per branch (default 200, at most 100 000).
    pub max_points: usize,
    /// Branches in all (default 8, at most 100).
    pub max_branches: usize,
    /// Newton iterations of the corrector (default 8).
    pub corrector_max_iter: usize,
    /// Largest distance (scaled) between predictor and corrected point (default 0.2).
    pub max_predictor_error: f64,
    /// Scaled residual tolerance (default 1e-9 of the clearance).
    pub tol: f64,
    /// Relative accuracy of a located special point in the parameter (default 1e-10).
    pub refine_rtol: f64,
    pub max_refine_iter: usize,
    /// Start new branches at period doublings and Hopf points (default true).
    pub switch: bool,
    /// Forced orbits of this many revolutions (default 1).
    pub revolutions: usize,
    /// Integration steps per shaft revolution (forced) or per period (autonomous) (default 256).
    pub steps_per_rev: usize,
    /// Size of the first step off a Hopf or period-doubling point, over the smallest clearance
    /// (default 0.01).
    pub switch_amplitude: f64,
    /// Revolutions of transient from the guess when shooting from it fails (default 200).
    pub settle_revolutions: usize,
    /// (x, y) DOFs of the nodes whose orbit measures are kept.
    pub observe: Vec<(usize, usize)>,
    pub newmark: NewmarkOptions,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            step: 0.02,
            min_step: 1e-6,
            max_step: 0.1,
            max_points: 200,
            max_branches: 8,
            corrector_max_iter: 8,
            max_predictor_error: 0.2,
            tol: 1e-9,
            refine_rtol: 1e-10,
            max_refine_iter: 40,
            switch: true,
            revolutions: 1,
            steps_per_rev: 256,
            switch_amplitude: 0.01,
            settle_revolutions: 200,
            observe: vec![],
            newmark: NewmarkOptions::default(),
        }
    }
}

/// Most points per branch.
pub const MAX_POINTS: usize = 100_000;
/// Most branches.
pub const MAX_BRANCHES: usize = 100;

impl ContinuationOptions {
    pub fn validate(&self, n_dof: usize) -> Result<()> {
        self.newmark.validate()?;
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid_number(name, v, "must be finite and > 0"))
            }
        };
        pos("step", self.step)?;
        pos("min_step", self.min_step)?;
        pos("max_step", self.max_step)?;
        pos("max_predictor_error", self.max_predictor_error)?;
        pos("tol", self.tol)?;
        pos("refine_rtol", self.refine_rtol)?;
        pos("switch_amplitude", self.switch_amplitude)?;
        // A tolerance looser than the predictor's error accepts predicted points uncorrected
        // (tol = 1 gives branches 6 % off after 0 iterations): at most 1e-6 of the clearance,
        // well below the error of a predicted point (the first step is 0.02 of the range); one
        // tighter than a few hundred rounding errors of unknowns of order 1 is never met.
        const MAX_TOL: f64 = 1e-6;
        const MAX_REFINE_RTOL: f64 = 1e-3;
        const TOL_FLOOR: f64 = 1e-14;
        let bounded = |name: &str, v: f64, hi: f64, what: &str| {
            if (TOL_FLOOR..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::invalid_number(name, v, format!("must lie in [{TOL_FLOOR:e}, {hi:e}] ({what})")))
            }
        };
        bounded("tol", self.tol, MAX_TOL, "the scaled residual of a corrected point")?;
        bounded("refine_rtol", self.refine_rtol, MAX_REFINE_RTOL, "the relative accuracy of a located point in the parameter")?;
        if !(self.min_step <= self.step && self.step <= self.max_step) {
            return Err(Error::invalid_number("step", self.step, format!("must be in [min_step, max_step] = [{:e}, {:e}]", self.min_step, self.max_step)));
        }
        if self.max_step > 1.0 {
            return Err(Error::invalid_number("max_step", self.max_step, "must be <= 1 (a step of the whole range)"));
        }
        if self.switch_amplitude > 0.5 {
            return Err(Error::invalid_number("switch_amplitude", self.switch_amplitude, "must be <= 0.5 (of the clearance)"));
        }
        let within = |name: &str, v: usize, lo: usize, hi: usize| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::invalid(name, v, format!("must be in {lo}..={hi}")))
            }
        };
        within("max_points", self.max_points, 1, MAX_POINTS)?;
        within("max_branches", self.max_branches, 1, MAX_BRANCHES)?;
        within("corrector_max_iter", self.corrector_max_iter, 1, 100)?;
        within("max_refine_iter", self.max_refine_iter, 1, 200)?;
        within("revolutions", self.revolutions, 1, 64)?;
        within("steps_per_rev", self.steps_per_rev, 8, 1 << 16)?;
        within("settle_revolutions", self.settle_revolutions, 0, 100_000)?;
        for (i, &(dx, dy)) in self.observe.iter().enumerate() {
            if dx >= n_dof || dy >= n_dof {
                return Err(Error::invalid(format!("observe[{i}]"), format!("({dx}, {dy})"), format!("DOFs must be < {n_dof}")));
            }
        }
        Ok(())
    }

    fn newmark_for(&self, steps: usize) -> NewmarkOptions {
        // the period map is only as smooth as (N / pi) x the integrator's tolerance
        let mut nm = self.newmark.clone();
        nm.newton_rel_tol = nm.newton_rel_tol.min(self.tol * std::f64::consts::PI / (10.0 * steps as f64));
        nm
    }
}

/// True when the model is forced (unbalance or coupling misalignment): its steady motions are
/// forced orbits, and it has no static equilibrium.
pub fn is_forced(asm: &Assembled) -> bool {
    asm.unbalances.iter().any(|u| u.me != 0.0) || has_misalignment(asm)
}

/// What a pending branch starts from.
enum Start {
    Equilibrium(Vec<f64>),
    Forced { revolutions: usize, x: Vec<f64> },
    Autonomous { x: Vec<f64>, period: f64 },
    Hopf(usize),
    Doubling(usize),
}

/// What switching at a special point needs.
struct Origin {
    w: Vec<f64>,
    t: Vec<f64>,
    raw: Mat<f64>,
    kind: BranchKind,
    scale: Vec<f64>,
    p_scale: f64,
    test_slope: f64,
}

/// Continue `kind` in `family`'s parameter from `start` to `stop` (either order).
pub fn continuation(
    family: &Family<'_>,
    kind: Kind,
    start: f64,
    stop: f64,
    initial: Option<&Initial>,
    opts: &ContinuationOptions,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Continuation> {
    let base = family.base;
    opts.validate(base.n_dof)?;
    if !start.is_finite() {
        return Err(Error::invalid_number("start", start, "must be finite"));
    }
    if !stop.is_finite() || stop == start {
        return Err(Error::invalid_number("stop", stop, "must be finite and differ from start"));
    }
    if !family.is_speed() && !family.speed.is_finite() {
        return Err(Error::invalid_number("speed", family.speed, "must be finite (rad/s)"));
    }
    let model0 = family.model_at(start)?;
    // forced anywhere in the range: a forcing amplitude continued from 0 is forced beyond it
    let forced = is_forced(&model0) || family.load.is_some() || (!family.is_speed() && is_forced(&*family.model_at(stop)?));
    let kind = match kind {
        Kind::Auto if forced => Kind::Periodic,
        Kind::Auto => Kind::Equilibrium,
        k => k,
    };
    if kind == Kind::Equilibrium && forced {
        return Err(Error::invalid("kind", "equilibrium", "the model has unbalance or coupling misalignment: no static equilibrium (continue its periodic orbits)"));
    }
    if family.is_speed() && start * stop <= 0.0 {
        // no periodic orbit at rest, and the films carry no load there: an equilibrium branch
        // would only creep towards the walls
        return Err(Error::invalid("stop", crate::error::show(stop), "the speed range must not contain 0 rad/s (no orbit at rest, and the films carry no load there)"));
    }
    if kind == Kind::Periodic && !family.is_speed() && family.speed == 0.0 {
        return Err(Error::invalid_number("speed", 0.0, "a periodic orbit needs a nonzero speed"));
    }
    let n = base.n_dof;
    let first = match (kind, initial) {
        (Kind::Equilibrium, Some(i)) => {
            if i.state.len() != n {
                return Err(Error::invalid("initial", i.state.len(), format!("an equilibrium has {n} values (q)")));
            }
            Start::Equilibrium(i.state.clone())
        }
        (Kind::Equilibrium, None) => Start::Equilibrium(
            static_equilibrium(&model0, family.speed_at(start), 0.0, None, &EquilibriumOptions::default())
                .map_err(|e| Error::NoConvergence(format!("the equilibrium at the start ({start}): {e}")))?
                .q,
        ),
        (_, Some(i)) if !forced => match i.period {
            Some(t) if t.is_finite() && t > 0.0 => Start::Autonomous { x: i.state.clone(), period: t },
            _ => return Err(Error::invalid("initial.period", "missing", "an autonomous orbit (no unbalance or misalignment) needs the period of its start")),
        },
        (_, None) if !forced => {
            return Err(Error::invalid(
                "initial",
                "None",
                "the model has no forcing: its periodic orbits are limit cycles; give their start (state and period) or continue the equilibria (kind auto), whose Hopf points start them",
            ))
        }
        (_, Some(i)) => Start::Forced { revolutions: opts.revolutions, x: i.state.clone() },
        (_, None) => {
            let mut x = static_equilibrium(&model0, family.speed_at(start), 0.0, None, &EquilibriumOptions::default()).map(|e| e.q).unwrap_or_else(|_| vec![0.0; n]);
            x.resize(PeriodMap::new(&model0, family.speed_at(start), 8, opts.newmark.clone())?.dim(), 0.0);
            Start::Forced { revolutions: opts.revolutions, x }
        }
    };
    drop(model0);
    let p_scale = (stop - start).abs();
    let (lo, hi) = (start.min(stop) / p_scale, start.max(stop) / p_scale);
    let reference = opts.newmark.reference_length;
    let mut out = Continuation { parameter: family.parameter.name().to_string(), branches: vec![], special_points: vec![] };
    let mut origins: Vec<Origin> = vec![];
    let mut queue = VecDeque::from([(first, None::<usize>)]);
    let mut stopped = false;
    while let Some((st, parent)) = queue.pop_front() {
        if out.branches.len() >= opts.max_branches || stopped {
            break;
        }
        let index = out.branches.len();
        let outcome = match st {
            Start::Equilibrium(q) => {
                let mut pb = EquilibriumProblem::new(family, &q, start, p_scale, reference)?;
                let kind = BranchKind::Equilibrium;
                let mut eng = Engine { problem: &mut pb, opts, lo, hi };
                let w0 = eng.scaled(&q, start);
                start_at(&mut eng, w0, start, stop).map(|c| follow(&mut eng, c, kind, index, parent, progress))
            }
            Start::Forced { revolutions, x } => {
                let steps = opts.steps_per_rev * revolutions;
                let nm = opts.newmark_for(steps);
                let x0 = shoot_start(family, start, revolutions, steps, &nm, &x, opts)?;
                let mut pb = PeriodicProblem::new(family, false, revolutions, steps, nm, start, f64::NAN, p_scale)?;
                let mut eng = Engine { problem: &mut pb, opts, lo, hi };
                let w0 = eng.scaled(&x0, start);
                start_at(&mut eng, w0, start, stop).map(|c| follow(&mut eng, c, BranchKind::Forced { revolutions }, index, parent, progress))
            }
            Start::Autonomous { x, period } => {
                let steps = opts.steps_per_rev;
                let nm = opts.newmark_for(steps);
                let asm = family.model_at(start)?;
                let sopts = ShootingOptions { steps_per_period: steps, tol: opts.tol, newmark: nm.clone(), ..Default::default() };
                let mut map = family.map(&asm, start, steps, &nm)?;
                let orbit = shoot(&mut map, &Period::Autonomous { guess: period, phase: PhaseCondition::Orthogonal }, &x, &sopts).map_err(Error::from)?;
                let mut pb = PeriodicProblem::new(family, true, 1, steps, nm, start, orbit.period, p_scale)?;
                pb.set_phase_reference(&orbit.x0, orbit.period, start)?;
                let mut u = orbit.x0.clone();
                u.push(orbit.period);
                let mut eng = Engine { problem: &mut pb, opts, lo, hi };
                let w0 = eng.scaled(&u, start);
                start_at(&mut eng, w0, start, stop).map(|c| follow(&mut eng, c, BranchKind::Autonomous { multiple: 1 }, index, parent, progress))
            }
            Start::Hopf(sp) => from_hopf(family, &out.special_points[sp], &origins[sp], opts, lo, hi, index, sp, progress),
            Start::Doubling(sp) => from_doubling(family, &out.special_points[sp], &origins[sp], opts, lo, hi, index, sp, progress),
        };
        let (branch, located, scale, ps) = match outcome {
            Ok(v) => v,
            Err(e) if parent.is_some() => {
                // a failed switch: an empty branch that says why
                let kind = match parent.map(|p| out.special_points[p].kind) {
                    Some(SpecialKind::Hopf) => BranchKind::Autonomous { multiple: 1 },
                    _ => BranchKind::Forced { revolutions: 0 },
                };
                out.branches.push(Branch { kind, parent, points: vec![], end: format!("branch switching failed: {e}") });
                continue;
            }
            Err(e) => return Err(e),
        };
        stopped |= branch.end == "interrupted";
        let bkind = branch.kind;
        if let Some(p) = parent {
            out.special_points[p].child = Some(index);
        }
        out.branches.push(branch);
        for l in located {
            let sp = describe(&l, index, &scale, ps, bkind, family);
            if out.special_points.iter().any(|o| same_point(o, &sp, opts.refine_rtol)) {
                // met again (a branch revisiting it, or a crossing seen from both sides of a
                // retried step): listed and switched from once
                continue;
            }
            let id = out.special_points.len();
            let switchable = opts.switch
                && l.refined
                && match (sp.kind, bkind) {
                    (SpecialKind::Hopf, BranchKind::Equilibrium) => true,
                    (SpecialKind::PeriodDoubling, BranchKind::Forced { revolutions }) => revolutions <= 32,
                    (SpecialKind::PeriodDoubling, BranchKind::Autonomous { multiple }) => multiple <= 32,
                    _ => false,
                };
            out.special_points.push(sp);
            origins.push(Origin { w: l.at.w, t: l.at.t, raw: l.at.lin.raw, kind: bkind, scale: scale.clone(), p_scale: ps, test_slope: l.test_slope });
            if switchable {
                queue.push_back((if bkind == BranchKind::Equilibrium { Start::Hopf(id) } else { Start::Doubling(id) }, Some(id)));
            }
        }
        if let Some(p) = parent {
            hopf_criticality(&mut out, p, &origins[p], index, opts, family);
        }
    }
    Ok(out)
}

type Followed = (Branch, Vec<Located>, Vec<f64>, f64);

/// The first point at the parameter value `start`, and its tangent towards `stop`.
fn start_at<P: Problem>(eng: &mut Engine<'_, P>, w0: Vec<f64>, start: f64, stop: f64) -> Result<Current> {
    let m = eng.problem.dim();
    let pi = start / eng.problem.p_scale();
    let s = eng.correct_at(w0, pi)?;
    let e: Vec<f64> = (0..=m).map(|i| f64::from(i == m)).collect();
    let mut t = eng.tangent(&s.lin, &e)?;
    if (stop - start) * t[m] < 0.0 {
        t.iter_mut().for_each(|v| *v = -*v);
    }
    let spectrum = eng.problem.spectrum(&s.lin)?;
    Ok(Current { w: s.w, t, lin: s.lin, spectrum })
}

fn follow<P: Problem>(
    eng: &mut Engine<'_, P>,
    c: Current,
    kind: BranchKind,
    index: usize,
    parent: Option<usize>,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Followed {
    let observe = eng.opts.observe.clone();
    let (points, located, end) = eng.run(c, &observe, progress, index);
    (Branch { kind, parent, points, end }, located, eng.problem.scale().to_vec(), eng.problem.p_scale())
}

/// The first orbit of a forced branch: shooting from the guess, else from the end of a
/// transient started there.
fn shoot_start(family: &Family<'_>, p: f64, revolutions: usize, steps: usize, nm: &NewmarkOptions, x: &[f64], opts: &ContinuationOptions) -> Result<Vec<f64>> {
    let asm = family.model_at(p)?;
    let w = family.speed_at(p);
    let sopts = ShootingOptions { steps_per_period: steps, tol: opts.tol, newmark: nm.clone(), ..Default::default() };
    let period = Period::Forced { revolutions };
    let mut map = family.map(&asm, p, steps, nm)?;
    if x.len() != map.dim() {
        return Err(Error::invalid("initial", x.len(), format!("the map state has {} values", map.dim())));
    }
    let first = match shoot(&mut map, &period, x, &sopts) {
        Ok(o) => return Ok(o.x0),
        Err(e) => e,
    };
    if opts.settle_revolutions == 0 {
        return Err(first.into());
    }
    // a transient from the guess, ending at a whole number of periods (same shaft angle)
    let n = asm.n_dof;
    let t_rev = std::f64::consts::TAU / w.abs();
    let periods = opts.settle_revolutions.div_ceil(revolutions).max(1);
    let mut sim = Simulator::new(&asm, nm.clone())?;
    if let Some(l) = family.load {
        sim = sim.with_external_load(l);
    }
    let init = InitialState::Given { time: 0.0, phi: 0.0, q: x[..n].to_vec(), v: x[n..2 * n].to_vec() };
    let out = sim.run(&SpeedProfile::Constant(w), periods as f64 * revolutions as f64 * t_rev, t_rev / opts.steps_per_rev as f64, &init);
    if let Some(e) = out.error {
        return Err(Error::NoConvergence(format!("the first orbit: shooting failed ({first}) and so did the transient from the guess ({e})")));
    }
    let fs = &out.response.final_state;
    let mut guess = fs.q.clone();
    guess.extend(&fs.v);
    guess.resize(map.dim(), 0.0);
    shoot(&mut map, &period, &guess, &sopts).map(|o| o.x0).map_err(|e| Error::NoConvergence(format!("the first orbit: shooting failed from the guess and from a transient of {periods} periods: {e}")))
}

/// The same bifurcation point: its kind, its parameter to the located accuracy (within 1e3
/// times `rtol`, relative) and its state to 1e-6 of the state's size.
fn same_point(a: &SpecialPoint, b: &SpecialPoint, rtol: f64) -> bool {
    let p_tol = 1e3 * rtol * a.parameter.abs().max(b.parameter.abs()).max(1e-300);
    if a.kind != b.kind || (a.parameter - b.parameter).abs() > p_tol || a.state.len() != b.state.len() {
        return false;
    }
    let size = a.state.iter().chain(&b.state).fold(0.0f64, |m, v| m.max(v.abs()));
    a.state.iter().zip(&b.state).all(|(x, y)| (x - y).abs() <= 1e-6 * size)
}

fn describe(l: &Located, branch: usize, scale: &[f64], p_scale: f64, kind: BranchKind, family: &Family<'_>) -> SpecialPoint {
    let m = scale.len();
    let u: Vec<f64> = l.at.w[..m].iter().zip(scale).map(|(z, s)| z * s).collect();
    let p = l.at.w[m] * p_scale;
    let speed = family.speed_at(p);
    let (state, period) = match kind {
        BranchKind::Equilibrium => (u.clone(), f64::NAN),
        BranchKind::Autonomous { .. } => (u[..m - 1].to_vec(), u[m - 1]),
        BranchKind::Forced { revolutions } => (u.clone(), revolutions as f64 * std::f64::consts::TAU / speed.abs()),
    };
    let critical = engine::critical(l.kind, &l.at.spectrum).unwrap_or(c64::new(f64::NAN, f64::NAN));
    SpecialPoint {
        kind: l.kind,
        branch,
        point: l.after,
        parameter: p,
        period,
        state,
        spectrum: l.at.spectrum.values.clone(),
        critical,
        frequency: if l.kind == SpecialKind::Hopf { critical.im } else { f64::NAN },
        angle: if l.kind == SpecialKind::NeimarkSacker { critical.im.atan2(critical.re) } else { f64::NAN },
        refined: l.refined,
        child: None,
        criticality: None,
        branch_coefficient: f64::NAN,
    }
}

/// The first cycle's side of the Hopf point against the equilibrium's unstable side.
fn hopf_criticality(out: &mut Continuation, sp: usize, origin: &Origin, child: usize, opts: &ContinuationOptions, family: &Family<'_>) {
    if out.special_points[sp].kind != SpecialKind::Hopf {
        return;
    }
    let Some(first) = out.branches[child].points.first() else { return };
    let ph = out.special_points[sp].parameter;
    let c = length_scale(family.base, opts.newmark.reference_length);
    let a = first.measures.first().map_or(opts.switch_amplitude, |m| m[4] / c).max(1e-300);
    let dp = first.parameter - ph;
    out.special_points[sp].branch_coefficient = dp / (a * a);
    // the equilibrium is unstable where (p - p_H) * slope > 0
    if origin.test_slope != 0.0 && dp != 0.0 {
        out.special_points[sp].criticality =
            Some(if dp * origin.test_slope > 0.0 { Criticality::Supercritical } else { Criticality::Subcritical });
    }
}

/// The limit-cycle branch from a Hopf point: x0 = x_eq + eps Re(v) (v the critical eigenvector,
/// its largest journal component real), T from the trapezoidal map of i omega, the corrector
/// held on the hyperplane through x0 normal to Re(v) so that it finds the small cycle on
/// whichever side of the Hopf point it lies.
#[allow(clippy::too_many_arguments)]
fn from_hopf(
    family: &Family<'_>,
    sp: &SpecialPoint,
    origin: &Origin,
    opts: &ContinuationOptions,
    lo: f64,
    hi: f64,
    index: usize,
    parent: usize,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let asm = family.model_at(sp.parameter)?;
    let n = asm.n_dof;
    let (s, uvec) = balanced_eigen(&origin.raw).map_err(|e| Error::NoConvergence(format!("eigenvectors at the Hopf point: {e}")))?;
    let j = (0..2 * n).min_by(|&a, &b| (s[a] - sp.critical).norm().total_cmp(&(s[b] - sp.critical).norm())).expect("non-empty");
    let lam = s[j];
    let u: Vec<c64> = (0..2 * n).map(|i| uvec[(i, j)]).collect();
    let (mut best, mut k) = (0.0, 0);
    for b in &asm.bearings {
        for d in [b.dof_x, b.dof_y] {
            if u[d].norm() > best {
                best = u[d].norm();
                k = d;
            }
        }
    }
    if best == 0.0 {
        (best, k) = (0..n).map(|d| (u[d].norm(), d)).fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    }
    if best == 0.0 {
        return Err(Error::NoConvergence("the critical mode does not move the rotor".into()));
    }
    let rot = u[k].conj() / (best * best);
    let steps = opts.steps_per_rev;
    let nm = opts.newmark_for(steps);
    let dim = PeriodMap::new(&asm, family.speed_at(sp.parameter), steps, nm.clone())?.dim();
    let eps = opts.switch_amplitude * length_scale(&asm, opts.newmark.reference_length);
    let mut x: Vec<f64> = sp.state.clone();
    x.resize(dim, 0.0);
    let mut dir = vec![0.0; dim];
    for i in 0..2 * n {
        dir[i] = (u[i] * rot).re;
    }
    if dim > 2 * n {
        for i in 0..n {
            dir[2 * n + i] = (lam * u[n + i] * rot).re;
        }
    }
    for (xi, d) in x.iter_mut().zip(&dir) {
        *xi += eps * d;
    }
    // the trapezoidal rule maps i omega onto the unit circle at angle 2 atan(omega h / 2)
    let om = sp.frequency.abs();
    let period = 2.0 * steps as f64 * (std::f64::consts::PI / steps as f64).tan() / om;
    let mut pb = PeriodicProblem::new(family, true, 1, steps, nm, sp.parameter, period, origin.p_scale)?;
    pb.set_phase_reference(&x, period, sp.parameter)?;
    let mut eng = Engine { problem: &mut pb, opts, lo, hi };
    let mut uu = x.clone();
    uu.push(period);
    let w_pred = eng.scaled(&uu, sp.parameter);
    let mut eq = sp.state.clone();
    eq.resize(dim, 0.0);
    eq.push(period);
    let w_eq = eng.scaled(&eq, sp.parameter);
    let mut c: Vec<f64> = w_pred.iter().zip(&w_eq).map(|(a, b)| a - b).collect();
    let nc = dot(&c, &c).sqrt();
    c.iter_mut().for_each(|v| *v /= nc);
    let cv = dot(&c, &w_pred);
    let s = eng.correct(w_pred, &c, cv)?;
    let t = eng.tangent(&s.lin, &c)?;
    let spectrum = eng.problem.spectrum(&s.lin)?;
    let cur = Current { w: s.w, t, lin: s.lin, spectrum };
    Ok(follow(&mut eng, cur, BranchKind::Autonomous { multiple: 1 }, index, Some(parent), progress))
}

/// The period-2k branch from a period-doubling point: the orbit plus eps times the critical
/// eigenvector of the monodromy (mu = -1), the corrector held on the hyperplane normal to it
/// (orthogonalized against the old branch's tangent).
#[allow(clippy::too_many_arguments)]
fn from_doubling(
    family: &Family<'_>,
    sp: &SpecialPoint,
    origin: &Origin,
    opts: &ContinuationOptions,
    lo: f64,
    hi: f64,
    index: usize,
    parent: usize,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let dim = origin.raw.nrows();
    let s = &origin.scale;
    // inverse iteration on S^-1 M S for the multiplier at -1
    let mu = sp.critical.re;
    let b = Mat::from_fn(dim, dim, |i, j| origin.raw[(i, j)] * s[j] / s[i] - if i == j { mu * (1.0 + 1e-10) } else { 0.0 });
    let lu = b.partial_piv_lu();
    let mut v = Mat::from_fn(dim, 1, |i, _| 1.0 + 0.1 * ((i * 7) % 5) as f64);
    for _ in 0..6 {
        v = lu.solve(&v);
        let nv = (0..dim).map(|i| v[(i, 0)] * v[(i, 0)]).sum::<f64>().sqrt();
        if !(nv.is_finite() && nv > 0.0) {
            return Err(Error::NoConvergence("the period-doubling eigenvector: inverse iteration failed".into()));
        }
        v = Mat::from_fn(dim, 1, |i, _| v[(i, 0)] / nv);
    }
    let (autonomous, rev_new, multiple) = match origin.kind {
        BranchKind::Forced { revolutions } => (false, 2 * revolutions, 0),
        BranchKind::Autonomous { multiple } => (true, 1, 2 * multiple),
        BranchKind::Equilibrium => return Err(Error::invalid("branch", "equilibrium", "no period doubling on equilibria")),
    };
    let m = origin.w.len() - 1;
    // the direction in the old scaled unknowns: (v, [0 for T], 0 for pi), minus its tangent part
    let mut c = vec![0.0; m + 1];
    for i in 0..dim {
        c[i] = v[(i, 0)];
    }
    let ct = dot(&c, &origin.t);
    c.iter_mut().zip(&origin.t).for_each(|(ci, ti)| *ci -= ct * ti);
    let nc = dot(&c, &c).sqrt();
    c.iter_mut().for_each(|x| *x /= nc);
    let eps = opts.switch_amplitude;
    let w_old: Vec<f64> = origin.w.iter().zip(&c).map(|(w, d)| w + eps * d).collect();
    // unscale with the old scales, rescale with the new problem's
    let u_old: Vec<f64> = w_old[..m].iter().zip(s).map(|(z, s)| z * s).collect();
    let p = w_old[m] * origin.p_scale;
    let (steps, period) = if autonomous { (opts.steps_per_rev * multiple, 2.0 * sp.period) } else { (opts.steps_per_rev * rev_new, f64::NAN) };
    let nm = opts.newmark_for(steps);
    let period0 = if autonomous { sp.period } else { f64::NAN };
    let mut pb = PeriodicProblem::new(family, autonomous, rev_new, steps, nm, p, period0, origin.p_scale)?;
    let mut u = u_old[..dim].to_vec();
    if autonomous {
        pb.set_phase_reference(&u, period, p)?;
        u.push(period);
    }
    let mut eng = Engine { problem: &mut pb, opts, lo, hi };
    let w_pred = eng.scaled(&u, p);
    // the same direction in the new scaling
    let mut c_new: Vec<f64> = (0..=m).map(|i| if i < dim { c[i] * s[i] / eng.problem.scale()[i] } else { 0.0 }).collect();
    c_new[m] = c[m];
    let nc = dot(&c_new, &c_new).sqrt();
    c_new.iter_mut().for_each(|x| *x /= nc);
    let cv = dot(&c_new, &w_pred);
    let sol = eng.correct(w_pred, &c_new, cv)?;
    let t = eng.tangent(&sol.lin, &c_new)?;
    let spectrum = eng.problem.spectrum(&sol.lin)?;
    let cur = Current { w: sol.w, t, lin: sol.lin, spectrum };
    let kind = if autonomous { BranchKind::Autonomous { multiple } } else { BranchKind::Forced { revolutions: rev_new } };
    Ok(follow(&mut eng, cur, kind, index, Some(parent), progress))
}
