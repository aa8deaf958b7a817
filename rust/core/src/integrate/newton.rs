//! The condensed Newton iteration on the bearing DOFs: the guess, then per iteration the bearing
//! forces ([`evaluate_forces`]), the increment ([`solve_increment`]), the convergence test
//! ([`converged`]) and the step limiter ([`limit_step`]).

use super::fail::Fail;
use super::kernels::{lu_factor, lu_solve, newton_residual, NewtonLu};
use super::level::Level;
use super::options::CHORD_INCREMENT;
use super::settings::Settings;
use super::workspace::NewtonWork;
use crate::bearing::batch::{Batches, BearingBatch};
use crate::bearing::{ForceJacobian, JournalState, Operating};
use crate::fe::assemble::NonlinearBearing;

/// An increment (over the clearance) that stops falling below this marks a step converged to
/// the precision of the bearing forces (see the convergence test of the Newton iteration): a
/// nanometre on a 1 mm clearance, far below what any analysis resolves.
const STALL_FLOOR: f64 = 1e-9;

/// What the Newton iteration of one step reads: the bearings, the settings, the level's
/// operators, the committed state and the predictor.
pub(super) struct Problem<'s, 'a> {
    pub bearings: &'s [NonlinearBearing],
    pub batches: &'s Batches<'a>,
    pub cfg: &'s Settings,
    pub lv: &'s Level,
    /// the committed state [q | v | a ...] and its bearing forces, those of the state before it
    /// and the size of the step between them
    pub x: &'s [f64],
    pub fb: &'s [f64],
    pub fb_prev: &'s [f64],
    pub prev_dt: f64,
    /// the linear predictor (all DOFs)
    pub qlin: &'s [f64],
    /// the coil current per bearing, A, and the speed, rad/s
    pub cur: &'s [f64],
    pub w: f64,
    /// keep the Jacobians of the converged iterate (for the step's tangent)
    pub tracking: bool,
}

/// The bearing forces and their Jacobians at an iterate: F_b, dF/dq + a1 dF/dv, dF/dv.
struct Forces<'s> {
    f: &'s mut [f64],
    jq: &'s mut [[[f64; 2]; 2]],
    jv: &'s mut [[[f64; 2]; 2]],
}

/// Newton iteration on the bearing DOFs for the predictor `p.qlin`; leaves the converged bearing
/// forces in `fb_new`, positions in `work.qb` and (when tracking) the bearing Jacobians of the
/// last iterate in `work.jq` (dF/dq + a1 dF/dv) and `work.jv` (dF/dv). `warm`: start from the
/// positions in `work.qb` (a later speed pass). Up to 4 bearings the iteration runs on
/// fixed-size arrays on the stack (unrolled, no bounds checks); each size is compiled for the
/// baseline target and for AVX2 + FMA.
pub(super) fn newton(
    p: &Problem<'_, '_>,
    work: &mut NewtonWork,
    fb_new: &mut [f64],
    warm: bool,
) -> Result<usize, Fail> {
    match p.cfg.bd.len() {
        0 => Ok(0),
        2 => dispatch::<2>(p, work, fb_new, warm),
        4 => dispatch::<4>(p, work, fb_new, warm),
        6 => dispatch::<6>(p, work, fb_new, warm),
        8 => dispatch::<8>(p, work, fb_new, warm),
        _ => dispatch::<0>(p, work, fb_new, warm),
    }
}

/// [`newton_nb`] on the build for the CPU.
fn dispatch<const NB: usize>(
    p: &Problem<'_, '_>,
    work: &mut NewtonWork,
    fb_new: &mut [f64],
    warm: bool,
) -> Result<usize, Fail> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2_fma() {
        // SAFETY: the CPU supports the enabled features (checked above).
        return unsafe { newton_avx2::<NB>(p, work, fb_new, warm) };
    }
    newton_nb::<NB>(p, work, fb_new, warm)
}

/// [`newton_nb`] compiled for AVX2 + FMA (the same operations as the baseline build; see
/// [`crate::simd`]).
///
/// # Safety
/// The CPU must support AVX2 and FMA ([`crate::simd::avx2_fma`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn newton_avx2<const NB: usize>(
    p: &Problem<'_, '_>,
    work: &mut NewtonWork,
    fb_new: &mut [f64],
    warm: bool,
) -> Result<usize, Fail> {
    newton_nb::<NB>(p, work, fb_new, warm)
}

/// [`newton`] for NB bearing DOFs on stack arrays, or any number (NB = 0) on the workspace.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn newton_nb<const NB: usize>(
    p: &Problem<'_, '_>,
    work: &mut NewtonWork,
    fb_new: &mut [f64],
    warm: bool,
) -> Result<usize, Fail> {
    let cfg = p.cfg;
    let nb = if NB == 0 { cfg.bd.len() } else { NB };
    let (s, a1) = (&p.lv.s[..nb * nb], p.lv.c.a1);
    let (bd, bs) = (&cfg.bd[..nb], &cfg.bs[..nb]);
    let opts = &cfg.opts;
    let NewtonWork {
        qb: w_qb,
        vc: w_vc,
        r: w_r,
        dq: w_dq,
        jq: w_jq,
        jv: w_jv,
        jmat,
        piv,
        states,
        out,
    } = work;
    // the factors of the last Newton matrix, and whether the last increment allows keeping them
    let mut lu: Option<NewtonLu<NB>> = None;
    let mut keep = false;

    // working vectors: on the stack for a fixed NB
    let (mut qb_a, mut r_a, mut dq_a, mut f_a, mut vc_a, mut ql_a) = (
        [0.0; NB], [0.0; NB], [0.0; NB], [0.0; NB], [0.0; NB], [0.0; NB],
    );
    let (mut jq_a, mut jv_a) = ([[[0.0; 2]; 2]; NB], [[[0.0; 2]; 2]; NB]);
    let (qb, r, dq, vc): (&mut [f64], &mut [f64], &mut [f64], &[f64]);
    let mut forces;
    if NB == 0 {
        (qb, r, dq, vc) = (&mut w_qb[..], &mut w_r[..], &mut w_dq[..], &w_vc[..]);
        forces = Forces {
            f: &mut fb_new[..],
            jq: &mut w_jq[..],
            jv: &mut w_jv[..],
        };
    } else {
        qb_a.copy_from_slice(&w_qb[..NB]);
        vc_a.copy_from_slice(&w_vc[..NB]);
        (qb, r, dq, vc) = (&mut qb_a[..], &mut r_a[..], &mut dq_a[..], &vc_a[..]);
        forces = Forces {
            f: &mut f_a[..],
            jq: &mut jq_a[..NB / 2],
            jv: &mut jv_a[..NB / 2],
        };
    }
    // the predictor on the bearing DOFs (relative to a support)
    let rel = |v: &[f64], k: usize| v[bd[k]] - bs[k].map_or(0.0, |s| v[s]);
    let ql: &[f64] = if NB == 0 {
        p.qlin
    } else {
        for k in 0..NB {
            ql_a[k] = rel(p.qlin, k);
        }
        &ql_a
    };
    let qlb = |k: usize| if NB == 0 { rel(ql, k) } else { ql[k] };

    if !warm {
        guess(p, nb, &qlb, r, qb);
    }
    pull_inside(cfg, nb, &|k| rel(p.x, k), qb);

    // bit i: the step of bearing i was limited in the last iteration
    let mut limited: u64 = 0;
    let mut evals = 0;
    // the smallest over the iterations of the largest increment over its tolerance (stall
    // detection), and the ratio at which an increment is at the stall floor
    let mut best_ratio = f64::INFINITY;
    let stall_ratio = (STALL_FLOOR / opts.newton_rel_tol).max(1.0);
    while evals < opts.max_iter {
        evals += 1;
        evaluate_forces(p, a1, qb, vc, &mut forces, states, out)?;
        // r = q_B - q_lin_B - S F_b ; J = I - S blockdiag(jq) ; J dq = -r
        for k in 0..nb {
            r[k] = qb[k] - qlb(k);
        }
        let ok = solve_increment::<NB>(s, &forces, r, dq, &mut lu, keep, jmat, piv);
        if !ok {
            return Err(Fail::NonFinite);
        }
        let (mut done, ratio) = converged(cfg, qb, r, dq);
        // Newton stalled at the precision of the force law itself (near the wall a film's force
        // carries a relative rounding of ~1e-9, which S amplifies past a tight tolerance): an
        // increment below the stall floor that no longer falls (not below half the best one so
        // far: rounding noise goes up and down) is converged
        done |= evals >= 3 && ratio <= stall_ratio && ratio >= 0.5 * best_ratio;
        best_ratio = best_ratio.min(ratio);
        if done {
            accept_linearised(&mut forces, qb, dq);
            break;
        }
        if !dq.iter().all(|d| d.is_finite()) {
            return Err(Fail::NonFinite);
        }
        if evals == opts.max_iter {
            return Err(worst_bearing(cfg, a1, qb, vc, r, dq, limited));
        }
        limited = limit_step(cfg, qb, dq);
        // a chord step next if every journal moved by a small fraction of its clearance (the
        // Jacobian then changed by about that fraction: the step contracts the error by as much)
        keep = opts.newton_chord
            && limited == 0
            && (0..nb / 2).all(|i| {
                let c = cfg.clearance[i];
                c.is_finite() && dq[2 * i].abs().max(dq[2 * i + 1].abs()) <= CHORD_INCREMENT * c
            });
    }
    if evals == 0 {
        // max_iter == 0 (refused by the options' validation)
        return Err(Fail::NotConverged {
            bearing: 0,
            increment: 0.0,
            residual: 0.0,
            state: JournalState::default(),
            limited: false,
        });
    }
    if NB > 0 {
        w_qb[..NB].copy_from_slice(&qb_a);
        fb_new[..NB].copy_from_slice(&f_a);
        if p.tracking {
            // the Jacobians of the converged iterate, for the step's tangent
            w_jq[..NB / 2].copy_from_slice(&jq_a[..NB / 2]);
            w_jv[..NB / 2].copy_from_slice(&jv_a[..NB / 2]);
        }
    }
    Ok(evals)
}

/// The guess: predictor plus the response to the bearing forces extrapolated linearly from the
/// last two states when the last step had the same size, else to the last forces (for a later
/// speed pass the caller has left the previous solution shifted by the change of the
/// predictor). `r` is scratch.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn guess(
    p: &Problem<'_, '_>,
    nb: usize,
    qlb: &impl Fn(usize) -> f64,
    r: &mut [f64],
    qb: &mut [f64],
) {
    let s = &p.lv.s[..nb * nb];
    let extrapolate = (p.prev_dt - p.lv.dt).abs() <= 1e-9 * p.lv.dt;
    for j in 0..nb {
        let f = p.fb[j];
        r[j] = if extrapolate {
            f + (f - p.fb_prev[j])
        } else {
            f
        };
    }
    for k in 0..nb {
        let mut g = qlb(k);
        for j in 0..nb {
            g += s[j * nb + k] * r[j];
        }
        qb[k] = g;
    }
}

/// Keep the guess inside the admissible region: pull it towards the committed position
/// `committed(k)`.
#[inline(always)]
fn pull_inside(cfg: &Settings, nb: usize, committed: &impl Fn(usize) -> f64, qb: &mut [f64]) {
    let emax = cfg.opts.max_eccentricity_ratio;
    for i in 0..nb / 2 {
        let c = cfg.wall[i];
        if !c.is_finite() {
            continue;
        }
        let (x0, y0) = (committed(2 * i), committed(2 * i + 1));
        let (mut gx, mut gy) = (qb[2 * i], qb[2 * i + 1]);
        let mut it = 0;
        let lim2 = (emax * c) * (emax * c);
        while gx * gx + gy * gy >= lim2 && it < 60 {
            gx = 0.5 * (gx + x0);
            gy = 0.5 * (gy + y0);
            it += 1;
        }
        qb[2 * i] = gx;
        qb[2 * i + 1] = gy;
    }
}

/// The journal state of bearing `i` at the iterate `qb` (v_B = a1 q_B + vc).
#[inline(always)]
fn journal(a1: f64, qb: &[f64], vc: &[f64], i: usize) -> JournalState {
    let (x, y) = (qb[2 * i], qb[2 * i + 1]);
    JournalState {
        x,
        y,
        vx: a1 * x + vc[2 * i],
        vy: a1 * y + vc[2 * i + 1],
    }
}

/// The force and Jacobian of every nonlinear bearing at the iterate: through the batches, the
/// members they leave out and the other bearings through their law. `states` and `out` are the
/// batches' buffers ([`Batches::width`]).
#[inline(always)]
fn evaluate_forces(
    p: &Problem<'_, '_>,
    a1: f64,
    qb: &[f64],
    vc: &[f64],
    forces: &mut Forces<'_>,
    states: &mut [JournalState],
    out: &mut [ForceJacobian],
) -> Result<(), Fail> {
    let mut store = |i: usize, fj: &ForceJacobian| {
        forces.f[2 * i] = fj.force[0];
        forces.f[2 * i + 1] = fj.force[1];
        let j = &fj.jac;
        forces.jq[i] = [
            [j[0][0] + a1 * j[0][2], j[0][1] + a1 * j[0][3]],
            [j[1][0] + a1 * j[1][2], j[1][1] + a1 * j[1][3]],
        ];
        forces.jv[i] = [[j[0][2], j[0][3]], [j[1][2], j[1][3]]];
    };
    let single_law = |i: usize| {
        let st = journal(a1, qb, vc, i);
        p.bearings[i]
            .law
            .force_jacobian_at(
                &st,
                Operating {
                    speed: p.w,
                    current: p.cur[i],
                },
            )
            .map_err(|error| Fail::Bearing {
                bearing: i,
                error,
                state: st,
            })
    };
    for batch in p.batches.batches() {
        let members = batch.members();
        let m = members.len();
        for (st, &i) in states[..m].iter_mut().zip(members) {
            *st = journal(a1, qb, vc, i);
        }
        let flagged = batch.eval(&states[..m], p.w, p.cur, &mut out[..m]);
        for (l, &i) in members.iter().enumerate() {
            // flagged members: the scalar law decides
            let fj = if flagged & (1 << l) == 0 {
                out[l]
            } else {
                single_law(i)?
            };
            store(i, &fj);
        }
    }
    for &i in p.batches.single() {
        let fj = single_law(i)?;
        store(i, &fj);
    }
    Ok(())
}

/// The residual `r = q_B - q_lin_B - S F_b` (given `q_B - q_lin_B` in `r`) and the increment
/// `dq = -J^-1 r` with `J = I - S blockdiag(jq)`; keeps the factors in `lu` for a chord step
/// (`keep`). False if J is singular.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
#[inline(always)]
fn solve_increment<const NB: usize>(
    s: &[f64],
    forces: &Forces<'_>,
    r: &mut [f64],
    dq: &mut [f64],
    lu: &mut Option<NewtonLu<NB>>,
    keep: bool,
    jmat: &mut [f64],
    piv: &mut [usize],
) -> bool {
    let (fnew, jq) = (&*forces.f, &*forces.jq);
    if NB > 0 {
        newton_residual::<NB>(s, fnew, r);
        if !(keep && lu.is_some()) {
            *lu = NewtonLu::<NB>::factor(s, jq);
        }
        match lu {
            Some(f) => {
                let mut b = [0.0; NB];
                for k in 0..NB {
                    b[k] = -r[k];
                }
                f.solve(&mut b);
                dq[..NB].copy_from_slice(&b);
                true
            }
            None => false,
        }
    } else {
        let nb = r.len();
        for k in 0..nb {
            let mut rk = r[k];
            for j in 0..nb {
                rk -= s[j * nb + k] * fnew[j];
            }
            r[k] = rk;
            dq[k] = -rk;
        }
        for (i, jq) in jq.iter().enumerate() {
            for col in 0..2 {
                let jc = 2 * i + col;
                for k in 0..nb {
                    let v = s[2 * i * nb + k] * jq[0][col] + s[(2 * i + 1) * nb + k] * jq[1][col];
                    jmat[jc * nb + k] = if k == jc { 1.0 - v } else { -v };
                }
            }
        }
        lu_factor(jmat, nb, piv) && {
            lu_solve(jmat, nb, piv, dq);
            true
        }
    }
}

/// Whether every bearing has converged: `|dq| <= tol_inc` and `|r| <= tol_res` (or an increment
/// at the rounding level of the position); and the largest increment over its tolerance.
#[inline(always)]
fn converged(cfg: &Settings, qb: &[f64], r: &[f64], dq: &[f64]) -> (bool, f64) {
    let mut converged = true;
    let mut ratio = 0.0f64;
    for i in 0..dq.len() / 2 {
        let (tinc, tres) = cfg.tol[i];
        let inc = dq[2 * i].abs().max(dq[2 * i + 1].abs());
        let res = r[2 * i].abs().max(r[2 * i + 1].abs());
        // An increment at the rounding level of the position means Newton has stagnated:
        // the residual floor is then set by the accuracy of S F_b itself (stiff, strongly
        // damped films make S F_b much larger than the clearance), not by the iteration.
        let qmag = qb[2 * i].abs().max(qb[2 * i + 1].abs());
        let stagnated = inc <= 64.0 * f64::EPSILON * qmag;
        converged &= inc <= tinc && (res <= tres || stagnated);
        ratio = ratio.max(inc / tinc);
    }
    (converged, ratio)
}

/// Accept the iterate `qb + dq` with the force linearised to it (keeps `q = q_lin + Z F_b`
/// consistent to O(dq^2)).
#[inline(always)]
fn accept_linearised(forces: &mut Forces<'_>, qb: &mut [f64], dq: &[f64]) {
    for (i, jq) in forces.jq.iter().enumerate() {
        let (dx, dy) = (dq[2 * i], dq[2 * i + 1]);
        qb[2 * i] += dx;
        qb[2 * i + 1] += dy;
        forces.f[2 * i] += jq[0][0] * dx + jq[0][1] * dy;
        forces.f[2 * i + 1] += jq[1][0] * dx + jq[1][1] * dy;
    }
}

/// The failure of an iteration out of iterations: the worst bearing of the last iteration
/// (relative to its tolerance). `limited`: bit i, the step of bearing i was limited.
#[cold]
fn worst_bearing(
    cfg: &Settings,
    a1: f64,
    qb: &[f64],
    vc: &[f64],
    r: &[f64],
    dq: &[f64],
    limited: u64,
) -> Fail {
    let mut worst = (0usize, 0.0f64, 0.0f64, JournalState::default(), false);
    let mut worst_ratio = -1.0;
    for i in 0..dq.len() / 2 {
        let (tinc, tres) = cfg.tol[i];
        let inc = dq[2 * i].abs().max(dq[2 * i + 1].abs());
        let res = r[2 * i].abs().max(r[2 * i + 1].abs());
        let ratio = (inc / tinc).max(res / tres);
        if ratio > worst_ratio || ratio.is_nan() {
            worst_ratio = ratio;
            let st = journal(a1, qb, vc, i);
            worst = (i, inc, res, st, limited & (1 << i.min(63)) != 0);
        }
    }
    let (bearing, increment, residual, state, limited) = worst;
    Fail::NotConverged {
        bearing,
        increment,
        residual,
        state,
        limited,
    }
}

/// The step limiter: take `qb += alpha dq` with every journal kept inside `emax c` (at most
/// halfway to that limit). Returns the bit mask of the bearings that limited the step.
#[inline(always)]
fn limit_step(cfg: &Settings, qb: &mut [f64], dq: &[f64]) -> u64 {
    let emax = cfg.opts.max_eccentricity_ratio;
    let mut alpha = 1.0f64;
    let mut limited = 0;
    for i in 0..dq.len() / 2 {
        let c = cfg.wall[i];
        if !c.is_finite() {
            continue;
        }
        let (x, y) = (qb[2 * i], qb[2 * i + 1]);
        let (dx, dy) = (dq[2 * i], dq[2 * i + 1]);
        let (px, py) = (x + alpha * dx, y + alpha * dy);
        if px * px + py * py >= (emax * c) * (emax * c) {
            limited |= 1 << i.min(63);
            let target = 0.5 * (x.hypot(y) + emax * c);
            let mut k = 0;
            while (x + alpha * dx).hypot(y + alpha * dy) > target && k < 60 {
                alpha *= 0.5;
                k += 1;
            }
        }
    }
    for (q, d) in qb.iter_mut().zip(dq) {
        *q += alpha * d;
    }
    limited
}
