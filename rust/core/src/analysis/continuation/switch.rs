//! Branch switching: the limit cycles born at a Hopf point of the equilibria, and the period-2k
//! orbits born at a period doubling.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::engine::{dot, Engine};
use super::problem::Problem;
use super::start::Context;
use super::{
    follow, BranchKind, Followed, Lineage, Origin, PeriodicProblem, Progress, SpecialPoint,
};
use crate::analysis::periodic::PeriodMap;
use crate::error::{Error, Result, Solver};

/// The limit-cycle branch from a Hopf point: x0 = x_eq + eps Re(v) (v the critical eigenvector,
/// its largest journal component real), T from the trapezoidal map of i omega, the corrector
/// held on the hyperplane through x0 normal to Re(v) so that it finds the small cycle on
/// whichever side of the Hopf point it lies.
pub(crate) fn from_hopf(
    ctx: &Context<'_, '_>,
    sp: &SpecialPoint,
    origin: &Origin,
    parent: usize,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let (family, opts) = (ctx.family, ctx.opts);
    let asm = family.model_at(sp.parameter)?;
    let n = asm.n_dof;
    let mode = origin.mode.as_ref().ok_or_else(|| {
        Error::no_convergence(Solver::BranchSwitch, "the Hopf point has no critical mode")
    })?;
    let flip = mode.value.im < 0.0;
    let lam = if flip { mode.value.conj() } else { mode.value };
    // the eigenvector (q, v) in SI components
    let u: Vec<c64> = (0..2 * n)
        .map(|i| {
            let z = mode.vector[i] * origin.scale[i % n];
            if flip {
                z.conj()
            } else {
                z
            }
        })
        .collect();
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
        (best, k) = (0..n)
            .map(|d| (u[d].norm(), d))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    }
    if best == 0.0 {
        return Err(Error::no_convergence(
            Solver::BranchSwitch,
            "the critical mode does not move the rotor",
        ));
    }
    let rot = u[k].conj() / (best * best);
    let steps = opts.steps_per_rev;
    let nm = opts.newmark_for(steps);
    let dim = PeriodMap::new(&asm, family.speed_at(sp.parameter), steps, nm.clone())?.dim();
    let eps = opts.switch_amplitude * asm.length_scale(opts.newmark.reference_length);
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
    let om = lam.im.abs();
    let period = 2.0 * steps as f64 * (std::f64::consts::PI / steps as f64).tan() / om;
    let mut pb = PeriodicProblem::new(
        family,
        true,
        1,
        steps,
        nm,
        sp.parameter,
        period,
        origin.p_scale,
        opts.min_steps_per_cycle,
    )?;
    pb.set_phase_reference(&x, period, sp.parameter)?;
    let omega_scale = pb.omega_scale();
    let mut eng = Engine::new(&mut pb, opts, ctx.lo, ctx.hi);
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
    let s = eng.correct(w_pred, &c, cv, opts.tol)?;
    let cur = eng.complete(s, &c)?;
    let omega_ref = family.speed_at(sp.parameter).abs().max(1.0);
    Ok(follow(
        &mut eng,
        cur,
        Lineage {
            kind: BranchKind::Autonomous { multiple: 1 },
            index: ctx.index,
            parent: Some(parent),
        },
        omega_ref,
        omega_scale,
        progress,
    ))
}

/// The period-2k branch from a period-doubling point: the orbit plus eps times the critical
/// eigenvector of the monodromy (mu = -1), the corrector held on the hyperplane normal to it
/// (orthogonalized against the old branch's tangent).
pub(crate) fn from_doubling(
    ctx: &Context<'_, '_>,
    sp: &SpecialPoint,
    origin: &Origin,
    parent: usize,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Followed> {
    let (family, opts) = (ctx.family, ctx.opts);
    let mono = origin.monodromy.as_ref().ok_or_else(|| {
        Error::invalid("branch", "equilibrium", "no period doubling on equilibria")
    })?;
    let dim = mono.nrows();
    let s = &origin.scale;
    // inverse iteration on S^-1 M S for the multiplier at -1
    let mu = sp.critical.re;
    let b = Mat::from_fn(dim, dim, |i, j| {
        mono[(i, j)] * s[j] / s[i] - if i == j { mu * (1.0 + 1e-10) } else { 0.0 }
    });
    let lu = b.partial_piv_lu();
    let mut v = Mat::from_fn(dim, 1, |i, _| 1.0 + 0.1 * ((i * 7) % 5) as f64);
    for _ in 0..6 {
        v = lu.solve(&v);
        let nv = (0..dim).map(|i| v[(i, 0)] * v[(i, 0)]).sum::<f64>().sqrt();
        if !(nv.is_finite() && nv > 0.0) {
            return Err(Error::no_convergence(
                Solver::BranchSwitch,
                "the period-doubling eigenvector: inverse iteration failed",
            ));
        }
        v = Mat::from_fn(dim, 1, |i, _| v[(i, 0)] / nv);
    }
    let (autonomous, rev_new, multiple) = match origin.kind {
        BranchKind::Forced { revolutions } => (false, 2 * revolutions, 0),
        BranchKind::Autonomous { multiple } => (true, 1, 2 * multiple),
        BranchKind::Equilibrium => {
            return Err(Error::invalid(
                "branch",
                "equilibrium",
                "no period doubling on equilibria",
            ))
        }
    };
    let m = origin.w.len() - 1;
    // the direction in the old scaled unknowns: (v, [0 for T], 0 for pi), minus its tangent part
    let mut c = vec![0.0; m + 1];
    for i in 0..dim {
        c[i] = v[(i, 0)];
    }
    let tt = dot(&origin.t, &origin.t);
    let ct = dot(&c, &origin.t) / tt;
    c.iter_mut()
        .zip(&origin.t)
        .for_each(|(ci, ti)| *ci -= ct * ti);
    let nc = dot(&c, &c).sqrt();
    c.iter_mut().for_each(|x| *x /= nc);
    let eps = opts.switch_amplitude;
    let w_old: Vec<f64> = origin.w.iter().zip(&c).map(|(w, d)| w + eps * d).collect();
    // unscale with the old scales, rescale with the new problem's
    let u_old: Vec<f64> = w_old[..m].iter().zip(s).map(|(z, s)| z * s).collect();
    let p = w_old[m] * origin.p_scale;
    let (steps, period) = if autonomous {
        (opts.steps_per_rev * multiple, 2.0 * sp.period)
    } else {
        (opts.steps_per_rev * rev_new, f64::NAN)
    };
    let nm = opts.newmark_for(steps);
    let period0 = if autonomous { sp.period } else { f64::NAN };
    let mut pb = PeriodicProblem::new(
        family,
        autonomous,
        rev_new,
        steps,
        nm,
        p,
        period0,
        origin.p_scale,
        opts.min_steps_per_cycle,
    )?
    .doubled();
    let omega_scale = pb.omega_scale();
    let mut u = u_old[..dim].to_vec();
    if autonomous {
        pb.set_phase_reference(&u, period, p)?;
        u.push(period);
    }
    let mut eng = Engine::new(&mut pb, opts, ctx.lo, ctx.hi);
    let w_pred = eng.scaled(&u, p);
    // the same direction in the new scaling
    let mut c_new: Vec<f64> = (0..=m)
        .map(|i| {
            if i < dim {
                c[i] * s[i] / eng.problem.scale()[i]
            } else {
                0.0
            }
        })
        .collect();
    c_new[m] = c[m];
    let nc = dot(&c_new, &c_new).sqrt();
    c_new.iter_mut().for_each(|x| *x /= nc);
    let cv = dot(&c_new, &w_pred);
    let sol = eng.correct(w_pred, &c_new, cv, opts.tol)?;
    let cur = eng.complete(sol, &c_new)?;
    let kind = if autonomous {
        BranchKind::Autonomous { multiple }
    } else {
        BranchKind::Forced {
            revolutions: rev_new,
        }
    };
    let omega_ref = family.speed_at(p).abs().max(1.0);
    Ok(follow(
        &mut eng,
        cur,
        Lineage {
            kind,
            index: ctx.index,
            parent: Some(parent),
        },
        omega_ref,
        omega_scale,
        progress,
    ))
}
