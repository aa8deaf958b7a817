//! Continuation of static equilibria and periodic orbits in the speed or any model parameter,
//! with the bifurcation points on the way and the branches that start there.
//!
//! The layers, each knowing only the one below (in the manner of BifurcationKit's problem /
//! continuation parameters / events / results):
//!
//! * [`problem`]: the families continued (the equilibrium `K q - W - P F_B(q) = 0`, the period
//!   map `P(x) - x = 0`, forced or autonomous), in scaled unknowns, with their Jacobians, the
//!   matrices whose spectrum decides stability, and the derivatives behind the normal forms.
//! * [`engine`]: pseudo-arclength predictor-corrector and step control; no bifurcation kinds.
//! * [`events`]: the modes tracked from point to point, the test functions, the location of
//!   each special point, its criticality and the labels of its mode.
//! * [`start`] and [`switch`]: the first point of a branch, and the branches born at Hopf and
//!   period-doubling points.
//! * here: the settings, the results, and the driver that queues the branches.
//!
//! Keller's pseudo-arclength method follows Seydel, *Practical Bifurcation and Stability
//! Analysis* (2010), ch. 4-7; the test functions and normal forms Kuznetsov, *Elements of Applied
//! Bifurcation Theory* (2004), ch. 3, 4 and 10.

pub mod engine;
pub mod events;
pub mod problem;
pub mod start;
pub mod switch;

#[cfg(test)]
mod tests;

use std::collections::VecDeque;

use faer::c64;

use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::analysis::periodic::{PeriodMap, ShootingOptions};
use crate::analysis::spectrum::MIN_STEPS_PER_CYCLE;
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::run::has_misalignment;
use crate::integrate::NewmarkOptions;
use engine::Engine;
use events::mode::{label, ModeLabel};
use events::{Detector, Located, Unresolved};
pub use problem::{
    EquilibriumProblem, Family, Interrupt, LoadFn, NormalForm, Parameter, PeriodicProblem, Problem,
    Scaling,
};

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
    Forced {
        revolutions: usize,
    },
    /// Autonomous orbits (free whirl), period unknown; `multiple` periods of the first cycle.
    Autonomous {
        multiple: usize,
    },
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
    /// Per value: the verdict uses it (the time step resolves its mode).
    pub resolved: Vec<bool>,
    /// Per value: the frequency of its mode, rad/s.
    pub frequencies: Vec<f64>,
    /// The trivial multiplier of an autonomous orbit.
    pub trivial: Option<c64>,
    pub stable: bool,
    pub unstable: usize,
    /// Values of unresolved modes beyond the boundary (not in the verdict).
    pub unresolved_unstable: usize,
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

/// Super- or subcritical bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criticality {
    /// The new solutions exist where the old one is unstable and are stable: a small whirl
    /// (cycle, torus, doubled orbit) grows from zero.
    Supercritical,
    /// They exist where the old one is stable and are unstable: a jump and hysteresis.
    Subcritical,
}

impl Criticality {
    pub fn name(self) -> &'static str {
        match self {
            Criticality::Supercritical => "supercritical",
            Criticality::Subcritical => "subcritical",
        }
    }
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
    /// The multiplier or eigenvalue at the crossing (of the tracked critical mode).
    pub critical: c64,
    /// Hopf: the frequency Im(lambda) of the critical pair, rad/s (NaN otherwise).
    pub frequency: f64,
    /// Neimark-Sacker: the angle arg(mu) of the critical pair, rad (NaN otherwise).
    pub angle: f64,
    /// The critical mode: whirl direction, shape, frequency.
    pub mode: Option<ModeLabel>,
    /// Located to `refine_rtol` (points that are not are reported as [`Unresolved`]).
    pub refined: bool,
    /// The branch that starts here, if one was switched to.
    pub child: Option<usize>,
    /// From the normal form where there is one (Hopf, and period doubling / Neimark-Sacker of
    /// forced orbits), else from the side of the born branch.
    pub criticality: Option<Criticality>,
    /// The normal form's coefficient (first Lyapunov coefficient l1 at a Hopf or
    /// Neimark-Sacker point: negative is supercritical; b at a period doubling: positive is);
    /// NaN when there is none.
    pub normal_form: f64,
    /// Why there is no normal form, or "".
    pub normal_form_note: String,
    /// The criticality the born branch shows (the side of its first point against the
    /// unstable side): a check of the normal form.
    pub branch_criticality: Option<Criticality>,
    /// Branch points with a born branch: (p1 - p) / a^2, p1 the parameter of its first point,
    /// a its amplitude over the smallest clearance.
    pub branch_coefficient: f64,
    /// +1 when the old solution is unstable above the point, -1 below, 0 for folds.
    pub unstable_side: f64,
}

/// A stability change between two points of a branch that could not be located (and is not
/// reported as a special point).
#[derive(Debug, Clone, PartialEq)]
pub struct UnresolvedPoint {
    /// What it looked like.
    pub kind: SpecialKind,
    pub branch: usize,
    /// Index of the branch point before it.
    pub point: usize,
    /// The parameter values around it.
    pub lo: f64,
    pub hi: f64,
    pub reason: String,
}

/// Why a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndReason {
    /// It reached the end of the range asked for (or turned back to its start).
    RangeEnd,
    /// `max_points`.
    MaxPoints,
    /// The corrector failed below `min_step`, or a point could not be evaluated.
    Lost,
    /// The callback asked to stop (Ctrl-C).
    Interrupted,
    /// A branch of a doubled period came back to its parent orbit (at another period doubling).
    Rejoined,
}

impl EndReason {
    pub fn name(self) -> &'static str {
        match self {
            EndReason::RangeEnd => "range_end",
            EndReason::MaxPoints => "max_points",
            EndReason::Lost => "lost",
            EndReason::Interrupted => "interrupted",
            EndReason::Rejoined => "rejoined",
        }
    }
}

/// A branch: its points in order of arclength and why it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    pub kind: BranchKind,
    /// The special point it started from.
    pub parent: Option<usize>,
    pub points: Vec<BranchPoint>,
    pub end_reason: EndReason,
    /// Why it ended, in words (with where).
    pub end: String,
    /// How it started when not at the start of the range ("" otherwise).
    pub note: String,
    /// The multipliers the time step does not resolve near the unit circle at its last point,
    /// where it was lost ([`engine::unresolved_near_circle`]; 0 when it was not lost): what
    /// makes the average-acceleration map ill-conditioned.
    pub lost_unresolved: usize,
}

/// Everything computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuation {
    pub parameter: String,
    pub branches: Vec<Branch>,
    pub special_points: Vec<SpecialPoint>,
    pub unresolved: Vec<UnresolvedPoint>,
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
    /// Largest step in the parameter's own unit (rad/s for the speed); None: no bound beyond
    /// `max_step`.
    pub max_parameter_step: Option<f64>,
    /// Points per branch (default 500, at most 100 000).
    pub max_points: usize,
    /// Branches in all (default 8, at most 100).
    pub max_branches: usize,
    /// Newton iterations of the corrector (default 8).
    pub corrector_max_iter: usize,
    /// Largest distance (scaled) between predictor and corrected point (default 0.2).
    pub max_predictor_error: f64,
    /// Newton's error estimate at a converged point, in displacements over the clearance and
    /// in the scaled parameter (default 1e-9, at most 1e-4); located points use 1/100 of it.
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
    /// A mode with fewer integration steps per cycle of its own is not resolved and stays out of
    /// the stability verdict (default 6; see [`crate::analysis::spectrum`]).
    pub min_steps_per_cycle: f64,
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
            max_parameter_step: None,
            max_points: 500,
            max_branches: 8,
            corrector_max_iter: 8,
            max_predictor_error: 0.2,
            tol: 1e-9,
            refine_rtol: 1e-10,
            max_refine_iter: 60,
            switch: true,
            revolutions: 1,
            steps_per_rev: 256,
            min_steps_per_cycle: MIN_STEPS_PER_CYCLE,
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
        let within_f = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v > lo && v <= hi {
                Ok(())
            } else {
                Err(Error::invalid_number(
                    name,
                    v,
                    format!("must be finite, > {lo:e} and <= {hi:e}"),
                ))
            }
        };
        within_f("step", self.step, 0.0, 1.0)?;
        within_f("min_step", self.min_step, 0.0, 1.0)?;
        within_f("max_step", self.max_step, 0.0, 1.0)?;
        within_f("max_predictor_error", self.max_predictor_error, 0.0, 1.0)?;
        // a corrector tolerance coarser than 1e-6 of the clearance could accept predicted points
        // uncorrected (the first step is 0.02 of the range); one finer than the map's rounding
        // ends at the noise floor (a stalled Newton accepted there, see engine::STAGNATION)
        if !(self.tol.is_finite() && (1e-14..=1e-6).contains(&self.tol)) {
            return Err(Error::invalid_number(
                "tol",
                self.tol,
                "must be in [1e-14, 1e-6] (of the clearance)",
            ));
        }
        if !(self.refine_rtol.is_finite() && (1e-14..=1e-3).contains(&self.refine_rtol)) {
            return Err(Error::invalid_number(
                "refine_rtol",
                self.refine_rtol,
                "must be in [1e-14, 1e-3]",
            ));
        }
        within_f("switch_amplitude", self.switch_amplitude, 0.0, 0.5)?;
        if !(self.min_steps_per_cycle.is_finite()
            && (2.0..=1e6).contains(&self.min_steps_per_cycle))
        {
            return Err(Error::invalid_number(
                "min_steps_per_cycle",
                self.min_steps_per_cycle,
                "must be in [2, 1e6]",
            ));
        }
        if let Some(d) = self.max_parameter_step {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::invalid_number(
                    "max_parameter_step",
                    d,
                    "must be finite and > 0 (in the parameter's unit)",
                ));
            }
        }
        if !(self.min_step <= self.step && self.step <= self.max_step) {
            return Err(Error::invalid_number(
                "step",
                self.step,
                format!(
                    "must be in [min_step, max_step] = [{:e}, {:e}]",
                    self.min_step, self.max_step
                ),
            ));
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
                return Err(Error::invalid(
                    format!("observe[{i}]"),
                    format!("({dx}, {dy})"),
                    format!("DOFs must be < {n_dof}"),
                ));
            }
        }
        Ok(())
    }

    /// The integrator's settings for a map of `steps` steps: the period map is only as smooth as
    /// (N / pi) x the integrator's tolerance, and located points are corrected to tol / 100.
    pub(crate) fn newmark_for(&self, steps: usize) -> NewmarkOptions {
        let mut nm = self.newmark.clone();
        // not below 1e-11 of the clearance: near the wall the films' forces carry a relative
        // rounding of ~1e-9, and the step's Newton iteration cannot go further there
        nm.newton_rel_tol = nm
            .newton_rel_tol
            .min((self.tol * std::f64::consts::PI / (10.0 * steps as f64)).max(1e-11));
        nm
    }

    /// The shooting's settings for a map of `steps` steps with the integrator `nm`.
    pub(crate) fn shooting_for(&self, steps: usize, nm: &NewmarkOptions) -> ShootingOptions {
        ShootingOptions {
            steps_per_period: steps,
            tol: self.tol,
            newmark: nm.clone(),
            min_steps_per_cycle: self.min_steps_per_cycle,
            ..Default::default()
        }
    }
}

/// True when the model is forced (unbalance or coupling misalignment): its steady motions are
/// forced orbits, and it has no static equilibrium.
pub fn is_forced(asm: &Assembled) -> bool {
    asm.unbalances.iter().any(|u| u.me != 0.0) || has_misalignment(asm)
}

/// What a pending branch starts from.
pub(crate) enum Start {
    Equilibrium(Vec<f64>),
    Forced { revolutions: usize, x: Vec<f64> },
    Autonomous { x: Vec<f64>, period: f64 },
    Hopf(usize),
    Doubling(usize),
}

/// What switching at a special point needs.
pub(crate) struct Origin {
    pub w: Vec<f64>,
    pub t: Vec<f64>,
    pub monodromy: Option<faer::Mat<f64>>,
    pub kind: BranchKind,
    pub scale: Vec<f64>,
    pub p_scale: f64,
    /// the critical mode's vector (scaled components) and value
    pub mode: Option<crate::analysis::spectrum::Mode>,
}

/// A followed branch with what the driver needs of it.
pub(crate) struct Followed {
    pub branch: Branch,
    pub located: Vec<Located>,
    pub unresolved: Vec<Unresolved>,
    pub scale: Vec<f64>,
    pub p_scale: f64,
    pub omega_scale: f64,
}

/// Which branch a run follows: its kind, its index in the result and the branch it left.
pub(crate) struct Lineage {
    pub kind: BranchKind,
    pub index: usize,
    pub parent: Option<usize>,
}

/// Follow a branch from its first point with a detector.
pub(crate) fn follow<P: Problem>(
    eng: &mut Engine<'_, P>,
    c: engine::Point,
    Lineage {
        kind,
        index,
        parent,
    }: Lineage,
    omega_ref: f64,
    omega_scale: f64,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Followed {
    let opts = eng.opts;
    let mut det = Detector::new(opts, index, omega_ref);
    let run = eng.run(c, &mut det, progress, index);
    let lost_unresolved = if run.end == EndReason::Lost {
        engine::unresolved_near_circle(&run.points)
    } else {
        0
    };
    Followed {
        branch: Branch {
            kind,
            parent,
            points: run.points,
            end_reason: run.end,
            end: run.reason,
            note: String::new(),
            lost_unresolved,
        },
        located: det.found,
        unresolved: det.unresolved,
        scale: eng.problem.scale().to_vec(),
        p_scale: eng.problem.p_scale(),
        omega_scale,
    }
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
        return Err(Error::invalid_number(
            "stop",
            stop,
            "must be finite and differ from start",
        ));
    }
    if !family.is_speed() && !family.speed.is_finite() {
        return Err(Error::invalid_number(
            "speed",
            family.speed,
            "must be finite (rad/s)",
        ));
    }
    let model0 = family.model_at(start)?;
    // forced anywhere in the range: a forcing amplitude continued from 0 is forced beyond it
    let forced = is_forced(&model0)
        || family.load.is_some()
        || (!family.is_speed() && is_forced(&*family.model_at(stop)?));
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
        return Err(Error::invalid_number(
            "speed",
            0.0,
            "a periodic orbit needs a nonzero speed",
        ));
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
            static_equilibrium(&model0, family.speed_at(start), 0.0, None, &EquilibriumOptions::default()).map(|e| e.q).unwrap_or_else(|_| vec![0.0; n]),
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
    let mut out = Continuation {
        parameter: family.parameter.name().to_string(),
        branches: vec![],
        special_points: vec![],
        unresolved: vec![],
    };
    let mut origins: Vec<Origin> = vec![];
    let mut queue = VecDeque::from([(first, None::<usize>)]);
    let mut stopped = false;
    while let Some((st, parent)) = queue.pop_front() {
        if out.branches.len() >= opts.max_branches || stopped {
            break;
        }
        let index = out.branches.len();
        let ctx = start::Context {
            family,
            opts,
            start,
            stop,
            lo,
            hi,
            p_scale,
            index,
        };
        let outcome = match st {
            Start::Hopf(sp) => {
                switch::from_hopf(&ctx, &out.special_points[sp], &origins[sp], sp, progress)
            }
            Start::Doubling(sp) => {
                switch::from_doubling(&ctx, &out.special_points[sp], &origins[sp], sp, progress)
            }
            first => start::first_branch(&ctx, first, progress),
        };
        let f = match outcome {
            Ok(v) => v,
            Err(e) if parent.is_some() => {
                // a failed switch: an empty branch that says why
                let kind = match parent.map(|p| out.special_points[p].kind) {
                    Some(SpecialKind::Hopf) => BranchKind::Autonomous { multiple: 1 },
                    _ => BranchKind::Forced { revolutions: 0 },
                };
                out.branches.push(Branch {
                    kind,
                    parent,
                    points: vec![],
                    end_reason: EndReason::Lost,
                    end: format!("branch switching failed: {e}"),
                    note: String::new(),
                    lost_unresolved: 0,
                });
                continue;
            }
            Err(e) => return Err(e),
        };
        stopped |= f.branch.end_reason == EndReason::Interrupted;
        let bkind = f.branch.kind;
        if let Some(p) = parent {
            out.special_points[p].child = Some(index);
        }
        for u in &f.unresolved {
            out.unresolved.push(UnresolvedPoint {
                kind: u.kind,
                branch: index,
                point: u.after,
                lo: u.lo,
                hi: u.hi,
                reason: u.reason.clone(),
            });
        }
        out.branches.push(f.branch);
        for l in f.located {
            let sp = describe(&l, index, &f.scale, f.p_scale, f.omega_scale, bkind, family);
            if out
                .special_points
                .iter()
                .any(|o| same_point(o, &sp, opts.refine_rtol))
            {
                // met again (a branch revisiting it, or a crossing seen from both sides of a
                // retried step): listed and switched from once
                continue;
            }
            let id = out.special_points.len();
            let switchable = opts.switch
                && match (sp.kind, bkind) {
                    (SpecialKind::Hopf, BranchKind::Equilibrium) => true,
                    (SpecialKind::PeriodDoubling, BranchKind::Forced { revolutions }) => {
                        revolutions <= 32
                    }
                    (SpecialKind::PeriodDoubling, BranchKind::Autonomous { multiple }) => {
                        multiple <= 32
                    }
                    _ => false,
                };
            out.special_points.push(sp);
            origins.push(Origin {
                w: l.at.w,
                t: l.at.t,
                monodromy: l.at.lin.stability.monodromy().cloned(),
                kind: bkind,
                scale: f.scale.clone(),
                p_scale: f.p_scale,
                mode: l.mode,
            });
            if switchable {
                queue.push_back((
                    if bkind == BranchKind::Equilibrium {
                        Start::Hopf(id)
                    } else {
                        Start::Doubling(id)
                    },
                    Some(id),
                ));
            }
        }
        if let Some(p) = parent {
            born_branch_criticality(&mut out, p, index, opts, family);
            if out.branches[index].end_reason == EndReason::Rejoined {
                rejoined(&mut out, &mut queue, p, index);
            }
        }
    }
    Ok(out)
}

/// A doubled branch that came back to its parent at another period doubling connects the two:
/// that point's child is this branch, and its own switch is dropped.
fn rejoined(
    out: &mut Continuation,
    queue: &mut VecDeque<(Start, Option<usize>)>,
    parent: usize,
    index: usize,
) {
    let pts = &out.branches[index].points;
    let Some(last) = pts.last() else { return };
    let step = pts
        .len()
        .checked_sub(2)
        .map_or(0.0, |k| (last.parameter - pts[k].parameter).abs());
    let tol = (2.0 * step).max(1e-6 * last.parameter.abs());
    let origin = out.special_points[parent].branch;
    let other = out
        .special_points
        .iter()
        .enumerate()
        .filter(|&(i, s)| {
            i != parent
                && s.branch == origin
                && s.kind == SpecialKind::PeriodDoubling
                && s.child.is_none()
                && (s.parameter - last.parameter).abs() <= tol
        })
        .map(|(i, _)| i)
        .min_by(|&i, &j| {
            (out.special_points[i].parameter - last.parameter)
                .abs()
                .total_cmp(&(out.special_points[j].parameter - last.parameter).abs())
        });
    if let Some(i) = other {
        out.special_points[i].child = Some(index);
        queue.retain(|(st, _)| !matches!(st, Start::Doubling(k) if *k == i));
    }
}

/// The same bifurcation point: its kind, its parameter to the located accuracy (within 1e3
/// times `rtol`, relative) and its state to 1e-6 of the state's size.
pub(crate) fn same_point(a: &SpecialPoint, b: &SpecialPoint, rtol: f64) -> bool {
    let p_tol = 1e3 * rtol * a.parameter.abs().max(b.parameter.abs()).max(1e-300);
    if a.kind != b.kind
        || (a.parameter - b.parameter).abs() > p_tol
        || a.state.len() != b.state.len()
    {
        return false;
    }
    let size = a
        .state
        .iter()
        .chain(&b.state)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    a.state
        .iter()
        .zip(&b.state)
        .all(|(x, y)| (x - y).abs() <= 1e-6 * size)
}

fn describe(
    l: &Located,
    branch: usize,
    scale: &[f64],
    p_scale: f64,
    omega_scale: f64,
    kind: BranchKind,
    family: &Family<'_>,
) -> SpecialPoint {
    let m = scale.len();
    let u: Vec<f64> = l.at.w[..m].iter().zip(scale).map(|(z, s)| z * s).collect();
    let p = l.at.w[m] * p_scale;
    let speed = family.speed_at(p);
    let (state, period) = match kind {
        BranchKind::Equilibrium => (u.clone(), f64::NAN),
        BranchKind::Autonomous { .. } => (u[..m - 1].to_vec(), u[m - 1]),
        BranchKind::Forced { revolutions } => (
            u.clone(),
            revolutions as f64 * std::f64::consts::TAU / speed.abs(),
        ),
    };
    let discrete = l.at.spectrum.discrete;
    let critical = l.mode.as_ref().map_or(c64::new(f64::NAN, f64::NAN), |md| {
        if md.value.im < 0.0 {
            md.value.conj()
        } else {
            md.value
        }
    });
    let mode = l.mode.as_ref().and_then(|md| {
        family.model_at(p).ok().map(|asm| {
            label(
                &asm,
                md,
                if discrete { omega_scale } else { 1.0 },
                speed,
                discrete,
            )
        })
    });
    let (criticality, normal_form, note) = match &l.normal_form {
        Ok(nf) => (
            Some(if nf.supercritical {
                Criticality::Supercritical
            } else {
                Criticality::Subcritical
            }),
            nf.coefficient,
            String::new(),
        ),
        Err(why) => (None, f64::NAN, why.clone()),
    };
    SpecialPoint {
        kind: l.kind,
        branch,
        point: l.after,
        parameter: p,
        period,
        state,
        spectrum: l.at.spectrum.values(),
        critical,
        frequency: if l.kind == SpecialKind::Hopf {
            critical.im
        } else {
            f64::NAN
        },
        angle: if l.kind == SpecialKind::NeimarkSacker {
            critical.im.atan2(critical.re)
        } else {
            f64::NAN
        },
        mode,
        refined: true,
        child: None,
        criticality,
        normal_form,
        normal_form_note: note,
        branch_criticality: None,
        branch_coefficient: f64::NAN,
        unstable_side: l.unstable_side,
    }
}

/// The side of the born branch's first point against the old solution's unstable side: the
/// criticality the branch shows; it becomes the criticality where the normal form has none.
fn born_branch_criticality(
    out: &mut Continuation,
    sp: usize,
    child: usize,
    opts: &ContinuationOptions,
    family: &Family<'_>,
) {
    let Some(first) = out.branches[child].points.first() else {
        return;
    };
    let ph = out.special_points[sp].parameter;
    let c = family.base.length_scale(opts.newmark.reference_length);
    let a = first
        .measures
        .first()
        .map_or(opts.switch_amplitude, |m| m[4] / c)
        .max(1e-300);
    let dp = first.parameter - ph;
    let s = &mut out.special_points[sp];
    s.branch_coefficient = dp / (a * a);
    // the old solution is unstable where (p - p*) * unstable_side > 0
    if s.unstable_side != 0.0 && dp != 0.0 {
        let c = if dp * s.unstable_side > 0.0 {
            Criticality::Supercritical
        } else {
            Criticality::Subcritical
        };
        s.branch_criticality = Some(c);
        if s.criticality.is_none() {
            s.criticality = Some(c);
        }
    }
}
