//! Location of a special point between two points of a branch.
//!
//! The point solves the augmented system `G(w) = 0, psi(w) = 0`: psi the tangent's parameter
//! component (a fold) or the margin of the tracked critical mode (|mu| - 1, Re lambda). The state
//! is eliminated: every evaluation of psi is a point corrected on the branch (on the hyperplane
//! at arclength s from the first point, to a tolerance 100 times tighter than the branch's), with
//! its spectrum and the critical mode found again by its value and eigenvector; psi(s) = 0 is
//! then solved by the Illinois method, safeguarded by bisection. The result does not depend on
//! the step that found it: the same root is found from any bracket. It is refined when the
//! bracket in the parameter is below `refine_rtol` (relative) with psi of opposite signs at its
//! ends; otherwise it is reported unresolved, with why.

use super::super::engine::{Engine, Point};
use super::super::problem::Problem;
use super::super::{Progress, SpecialKind};
use super::track::find;
use super::{kind_of, Detector, Event, Located};
use crate::analysis::spectrum::Mode;

/// Why a location did not succeed.
pub enum Failure {
    Interrupted,
    Unresolved(String),
}

/// The test function at a point, and the tracked mode there.
fn test<P: Problem>(
    eng: &Engine<'_, P>,
    ev: &Event,
    c: &Point,
    reference: Option<&Mode>,
) -> Result<(f64, Option<Mode>), String> {
    let _ = eng;
    let discrete = c.spectrum.discrete;
    if ev.by_tangent {
        return Ok((c.tp, None));
    }
    let r = reference.ok_or("no mode to follow")?;
    let (j, cost) = find(r, &c.spectrum.modes, discrete).ok_or("an empty spectrum")?;
    let md = c.spectrum.modes[j].clone();
    if !md.resolved {
        return Err(format!(
            "the critical mode at {:.6} left the resolved range (omega = {:.3e} rad/s)",
            md.value, md.omega
        ));
    }
    if cost > 0.5 {
        return Err(format!(
            "lost track of the critical mode (it was {:.6}; nearest now {:.6})",
            r.value, md.value
        ));
    }
    Ok((md.margin(discrete), Some(md)))
}

/// Locate `ev` between `a` and `b`.
pub fn locate<P: Problem>(
    eng: &mut Engine<'_, P>,
    a: &Point,
    b: &Point,
    ev: &Event,
    det: &Detector<'_>,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Located, Failure> {
    let m = eng.problem.dim();
    let opts = eng.opts;
    let discrete = a.spectrum.discrete;
    let p_scale = eng.problem.p_scale();
    let c_a = eng.row(&a.t);
    let step = super::super::engine::dot(&c_a, &b.w) - super::super::engine::dot(&c_a, &a.w);
    let tol = (opts.tol * 1e-2).max(1e-13);
    let (ref_a, ref_b) = match ev.mode {
        Some((i, j)) => (
            Some(a.spectrum.modes[i].clone()),
            Some(b.spectrum.modes[j].clone()),
        ),
        None => (None, None),
    };
    let unresolved = |why: String| Failure::Unresolved(why);
    let (fa, _) = test(eng, ev, a, ref_a.as_ref()).map_err(unresolved)?;
    let (fb, _) = test(eng, ev, b, ref_b.as_ref()).map_err(unresolved)?;
    if !(fa.is_finite() && fb.is_finite()) || fa * fb > 0.0 {
        return Err(Failure::Unresolved(format!("the test function does not change sign between the points ({fa:.3e}, {fb:.3e}): the crossing lies within the rounding band")));
    }
    // bracket [lo, hi] in arclength, with the point, the test value and the tracked mode at each end
    let (mut s_lo, mut f_lo, mut w_lo, mut p_lo, mut r_lo) =
        (0.0, fa, a.w.clone(), a.w[m], ref_a.clone());
    let (mut s_hi, mut f_hi, mut w_hi, mut p_hi, mut r_hi) =
        (step, fb, b.w.clone(), b.w[m], ref_b.clone());
    let mut side = 0i8;
    let mut best: Option<(Point, Option<Mode>, f64)> = None;
    let p_floor = 1e-6;
    let mut converged = false;
    for _ in 0..opts.max_refine_iter {
        let p_tol = opts.refine_rtol * (p_lo.abs().max(p_hi.abs())).max(p_floor);
        let s_ok =
            !ev.by_tangent || (s_hi - s_lo).abs() <= opts.refine_rtol.sqrt().max(1e-6) * step.abs();
        if (p_hi - p_lo).abs() <= p_tol && s_ok {
            converged = true;
            break;
        }
        if !progress(&Progress {
            branch: det.branch,
            points: 0,
            parameter: 0.5 * (p_lo + p_hi) * p_scale,
            stable: false,
        }) {
            return Err(Failure::Interrupted);
        }
        let mut s = (s_lo * f_hi - s_hi * f_lo) / (f_hi - f_lo);
        if !s.is_finite() || (s - s_lo) * (s - s_hi) >= 0.0 {
            s = 0.5 * (s_lo + s_hi);
        }
        if s_hi == s_lo {
            converged = true;
            break;
        }
        let frac = (s - s_lo) / (s_hi - s_lo);
        let w0: Vec<f64> = w_lo
            .iter()
            .zip(&w_hi)
            .map(|(x, y)| x + frac * (y - x))
            .collect();
        let c = eng.point_at_arclength(a, s, w0, tol).map_err(|e| {
            Failure::Unresolved(format!("the corrector failed during the location: {e}"))
        })?;
        // follow the mode from the nearer end
        let reference = if (s - s_lo).abs() <= (s_hi - s).abs() {
            r_lo.as_ref()
        } else {
            r_hi.as_ref()
        };
        let (f, md) = test(eng, ev, &c, reference).map_err(unresolved)?;
        if !f.is_finite() {
            return Err(Failure::Unresolved("a non-finite test function".into()));
        }
        let pc = c.w[m];
        let wc = c.w.clone();
        let done = f == 0.0;
        if f * f_lo > 0.0 {
            (s_lo, f_lo, w_lo, p_lo, r_lo) = (s, f, wc, pc, md.clone());
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            (s_hi, f_hi, w_hi, p_hi, r_hi) = (s, f, wc, pc, md.clone());
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
        best = Some((c, md, f));
        if done {
            converged = true;
            break;
        }
    }
    let Some((at, md, _)) = best else {
        return Err(Failure::Unresolved("no refinement step was taken".into()));
    };
    if !converged {
        return Err(Failure::Unresolved(format!(
            "no convergence in {} refinement steps (bracket {:.12e} .. {:.12e})",
            opts.max_refine_iter,
            p_lo * p_scale,
            p_hi * p_scale
        )));
    }
    // the kind from the located mode; a fold must have its real mode at +1 (or 0)
    let (kind, mode) = if ev.by_tangent {
        let plus = plus_one(&at, discrete, det.omega_ref);
        match plus {
            Some(md) => (SpecialKind::Fold, Some(md)),
            None => {
                return Err(Failure::Unresolved(format!(
                    "the branch turns at {:.10e} but no resolved real {} there: a turn of the numerical branch, not a fold",
                    at.w[m] * p_scale,
                    if discrete { "multiplier is at +1" } else { "eigenvalue is at 0" }
                )))
            }
        }
    } else {
        let md = md.expect("a tracked mode");
        let turned = a.tp * b.tp < 0.0;
        (kind_of(md.value, discrete, turned), Some(md))
    };
    let slope = (f_hi - f_lo) * (p_hi - p_lo).signum();
    let unstable_side = if ev.by_tangent { 0.0 } else { slope.signum() };
    let normal_form = match &mode {
        Some(md)
            if matches!(
                kind,
                SpecialKind::Hopf | SpecialKind::PeriodDoubling | SpecialKind::NeimarkSacker
            ) =>
        {
            let (u, p) = eng.unscale(&at.w);
            eng.problem
                .normal_form(kind, &u, p, md, &at.lin)
                .map_err(|e| e.to_string())
        }
        _ => Err("no normal form for this kind".to_string()),
    };
    Ok(Located {
        kind,
        at,
        mode,
        after: 0,
        normal_form,
        unstable_side,
    })
}

/// The resolved mode at +1 (multipliers, within 1e-2) or 0 (eigenvalues, within 1e-3 of
/// `omega_ref`). Not required to be real: at a fold of limit cycles the fold's multiplier and the
/// trivial one form a Jordan block at 1, which rounding splits into a pair 1 +- O(sqrt(eps)) i.
fn plus_one(c: &Point, discrete: bool, omega_ref: f64) -> Option<Mode> {
    let target = if discrete {
        faer::c64::new(1.0, 0.0)
    } else {
        faer::c64::new(0.0, 0.0)
    };
    let md = c
        .spectrum
        .modes
        .iter()
        .filter(|md| md.resolved)
        .min_by(|x, y| {
            (x.value - target)
                .norm()
                .total_cmp(&(y.value - target).norm())
        })?;
    let d = (md.value - target).norm();
    let ok = if discrete {
        d <= 1e-2
    } else {
        d <= 1e-3 * omega_ref.max(1e-300)
    };
    ok.then(|| md.clone())
}
