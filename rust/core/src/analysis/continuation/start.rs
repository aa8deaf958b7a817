//! The first point of a branch: the equilibrium or orbit at the start of the range, by Newton
//! from the guess, else (orbits) from the end of a transient started there, else at a few
//! parameter values inside the range (the result then says where the branch started and why).

use super::engine::{Engine, Point};
use super::problem::{Family, Problem};
use super::{
    follow, BranchKind, ContinuationOptions, EquilibriumProblem, Followed, Lineage,
    PeriodicProblem, Progress, Start,
};
use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::analysis::periodic::{shoot, Period, PhaseCondition};
use crate::error::{Error, Result, Solver};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::{InitialState, NewmarkOptions, Simulator};

/// What every start needs.
pub(crate) struct Context<'c, 'f> {
    pub family: &'c Family<'f>,
    pub opts: &'c ContinuationOptions,
    pub start: f64,
    pub stop: f64,
    /// scaled parameter bounds
    pub lo: f64,
    pub hi: f64,
    pub p_scale: f64,
    /// the index of the branch to be
    pub index: usize,
}

/// Fractions of the range tried when the start itself fails.
const RETRIES: [f64; 5] = [0.01, 0.03, 0.06, 0.1, 0.15];

/// The first point at the parameter value `p`, and its tangent towards `stop`.
pub(crate) fn start_at<P: Problem>(
    eng: &mut Engine<'_, P>,
    w0: Vec<f64>,
    p: f64,
    stop: f64,
) -> Result<Point> {
    let m = eng.problem.dim();
    let pi = p / eng.problem.p_scale();
    let s = eng.correct_at(w0, pi, eng.opts.tol)?;
    let e: Vec<f64> = (0..=m).map(|i| f64::from(i == m)).collect();
    let mut pt = eng.complete(s, &e)?;
    if (stop - p) * pt.t[m] < 0.0 {
        pt.t.iter_mut().for_each(|v| *v = -*v);
        pt.tp = -pt.tp;
    }
    Ok(pt)
}

/// The first branch from `first`, retried inside the range when its start fails.
pub(crate) fn first_branch(
    ctx: &Context<'_, '_>,
    first: Start,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let mut errors = vec![];
    let dir = (ctx.stop - ctx.start).signum();
    let tries = std::iter::once(0.0).chain(RETRIES);
    for (k, frac) in tries.enumerate() {
        let p = ctx.start + dir * frac * ctx.p_scale;
        let attempt = match &first {
            Start::Equilibrium(q) => {
                let guess = if k == 0 {
                    q.clone()
                } else {
                    let asm = ctx.family.model_at(p)?;
                    static_equilibrium(
                        &asm,
                        ctx.family.speed_at(p),
                        0.0,
                        None,
                        &EquilibriumOptions::default(),
                    )
                    .map(|e| e.q)
                    .unwrap_or_else(|_| q.clone())
                };
                equilibrium_branch(ctx, &guess, p, progress)
            }
            Start::Forced { revolutions, x } => forced_branch(ctx, *revolutions, x, p, progress),
            Start::Autonomous { x, period } => autonomous_branch(ctx, x, *period, p, progress),
            Start::Hopf(_) | Start::Doubling(_) => unreachable!("switches start elsewhere"),
        };
        match attempt {
            Ok(mut f) => {
                if k > 0 {
                    f.branch.note = format!(
                        "no solution could be started at {:.6e} ({}); the branch starts at {p:.6e}",
                        ctx.start,
                        errors.first().map_or("", String::as_str)
                    );
                }
                return Ok(f);
            }
            Err(e) => {
                if matches!(first, Start::Autonomous { .. })
                    || k == 0 && matches!(e, Error::InvalidModel { .. })
                {
                    return Err(e);
                }
                errors.push(e.to_string());
            }
        }
    }
    Err(Error::no_convergence(Solver::ContinuationStart, format!(
        "the first point: no solution at the start {:.6e} nor at {} points inside the range (first error: {})",
        ctx.start,
        RETRIES.len(),
        errors.first().map_or("", String::as_str)
    )))
}

fn equilibrium_branch(
    ctx: &Context<'_, '_>,
    q: &[f64],
    p: f64,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let mut pb = EquilibriumProblem::new(
        ctx.family,
        q,
        p,
        ctx.p_scale,
        ctx.opts.newmark.reference_length,
    )?;
    follow_from(ctx, &mut pb, q, p, BranchKind::Equilibrium, 1.0, progress)
}

/// Follow the new branch `kind` of `pb` from its first point near the unknowns `u` at `p`
/// (`omega_scale`: the problem's frequency scale).
fn follow_from<P: Problem>(
    ctx: &Context<'_, '_>,
    pb: &mut P,
    u: &[f64],
    p: f64,
    kind: BranchKind,
    omega_scale: f64,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let mut eng = Engine::new(pb, ctx.opts, ctx.lo, ctx.hi);
    let w0 = eng.scaled(u, p);
    let c = start_at(&mut eng, w0, p, ctx.stop)?;
    let omega_ref = ctx.family.speed_at(p).abs().max(1.0);
    Ok(follow(
        &mut eng,
        c,
        Lineage {
            kind,
            index: ctx.index,
            parent: None,
        },
        omega_ref,
        omega_scale,
        progress,
    ))
}

fn forced_branch(
    ctx: &Context<'_, '_>,
    revolutions: usize,
    x: &[f64],
    p: f64,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let opts = ctx.opts;
    let steps = opts.steps_per_rev * revolutions;
    let nm = opts.newmark_for(steps);
    let x0 = shoot_start(ctx.family, p, revolutions, steps, &nm, x, opts)?;
    let mut pb = PeriodicProblem::new(
        ctx.family,
        false,
        revolutions,
        steps,
        nm,
        p,
        f64::NAN,
        ctx.p_scale,
        opts.min_steps_per_cycle,
    )?;
    let omega_scale = pb.omega_scale();
    let kind = BranchKind::Forced { revolutions };
    follow_from(ctx, &mut pb, &x0, p, kind, omega_scale, progress)
}

fn autonomous_branch(
    ctx: &Context<'_, '_>,
    x: &[f64],
    period: f64,
    p: f64,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let opts = ctx.opts;
    let steps = opts.steps_per_rev;
    let nm = opts.newmark_for(steps);
    let asm = ctx.family.model_at(p)?;
    let sopts = opts.shooting_for(steps, &nm);
    let mut map = ctx.family.map(&asm, p, steps, &nm)?;
    let orbit = shoot(
        &mut map,
        &Period::Autonomous {
            guess: period,
            phase: PhaseCondition::Orthogonal,
        },
        x,
        &sopts,
    )
    .map_err(Error::from)?;
    let mut pb = PeriodicProblem::new(
        ctx.family,
        true,
        1,
        steps,
        nm,
        p,
        orbit.period,
        ctx.p_scale,
        opts.min_steps_per_cycle,
    )?;
    pb.set_phase_reference(&orbit.x0, orbit.period, p)?;
    let omega_scale = pb.omega_scale();
    let mut u = orbit.x0.clone();
    u.push(orbit.period);
    let kind = BranchKind::Autonomous { multiple: 1 };
    follow_from(ctx, &mut pb, &u, p, kind, omega_scale, progress)
}

/// The first orbit of a forced branch: shooting from the guess, else from the end of a
/// transient started there.
pub(crate) fn shoot_start(
    family: &Family<'_>,
    p: f64,
    revolutions: usize,
    steps: usize,
    nm: &NewmarkOptions,
    x: &[f64],
    opts: &ContinuationOptions,
) -> Result<Vec<f64>> {
    let asm = family.model_at(p)?;
    let w = family.speed_at(p);
    let sopts = opts.shooting_for(steps, nm);
    let period = Period::Forced { revolutions };
    let mut map = family.map(&asm, p, steps, nm)?;
    if x.len() != map.dim() {
        return Err(Error::invalid(
            "initial",
            x.len(),
            format!("the map state has {} values", map.dim()),
        ));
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
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: x[..n].to_vec(),
        v: x[n..2 * n].to_vec(),
    };
    let out = sim.run(
        &SpeedProfile::Constant(w),
        periods as f64 * revolutions as f64 * t_rev,
        t_rev / opts.steps_per_rev as f64,
        &init,
    );
    if let Some(e) = out.error {
        return Err(Error::no_convergence(Solver::ContinuationStart, format!("the first orbit: shooting failed ({first}) and so did the transient from the guess ({e})")));
    }
    let fs = &out.response.final_state;
    let mut guess = fs.q.clone();
    guess.extend(&fs.v);
    guess.resize(map.dim(), 0.0);
    shoot(&mut map, &period, &guess, &sopts).map(|o| o.x0).map_err(|e| Error::no_convergence(Solver::ContinuationStart, format!("the first orbit: shooting failed from the guess and from a transient of {periods} periods: {e}")))
}
