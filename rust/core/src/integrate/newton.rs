//! The condensed Newton iteration on the bearing DOFs.

use super::kernels::{lu_factor, lu_solve, newton_residual, NewtonLu};
use super::options::CHORD_INCREMENT;
use super::stepper::Stepper;
use crate::bearing::finite::batch::TableBatch;
use crate::bearing::finite::FiniteBearing;
use crate::bearing::short::{ShortBatch, ShortBearing, LANES};
use crate::bearing::{ForceJacobian, JournalState, Operating};
use crate::error::Error;
use crate::fe::assemble::Assembled;

/// An increment (over the clearance) that stops falling below this marks a step converged to
/// the precision of the bearing forces (see the convergence test of the Newton iteration): a
/// nanometre on a 1 mm clearance, far below what any analysis resolves.
const STALL_FLOOR: f64 = 1e-9;

/// Short bearings evaluated together: the batch and the bearing index of each lane.
pub(super) type ShortGroup = (ShortBatch, [usize; LANES]);
/// Finite bearings on their force tables evaluated together: the batch and the bearing index of
/// each lane.
pub(super) type TableGroup = (TableBatch, [usize; LANES]);

/// The bearings of a model by how the Newton iteration evaluates them.
pub(super) struct BearingGroups {
    pub(super) short: Vec<ShortGroup>,
    pub(super) table: Vec<TableGroup>,
    /// the others, one by one through the bearing trait
    pub(super) single: Vec<usize>,
}

/// Why a step attempt failed.
#[derive(Debug, Clone)]
pub(super) enum Fail {
    NotConverged {
        bearing: usize,
        increment: f64,
        residual: f64,
        state: JournalState,
        limited: bool,
    },
    Bearing {
        bearing: usize,
        error: Error,
        state: JournalState,
    },
    SpeedPasses {
        change: f64,
    },
    NonFinite,
    Diverged {
        max: f64,
    },
    Singular {
        dt: f64,
        speed: f64,
    },
}

impl Fail {
    pub(super) fn retryable(&self) -> bool {
        !matches!(self, Fail::Diverged { .. } | Fail::Singular { .. })
    }
}

/// The short bearings of `asm` in groups of up to [`LANES`], likewise the finite bearings on
/// their force tables (groups of one are left single, a batch does not pay for them), and the
/// other bearings; all single without `batch`.
pub(super) fn bearing_groups(asm: &Assembled, batch: bool) -> BearingGroups {
    let nb = asm.bearings.len();
    let mut batched = vec![false; nb];
    let mut groups = |of: &dyn Fn(usize) -> bool| -> Vec<Vec<usize>> {
        let members: Vec<usize> = if batch {
            (0..nb).filter(|&i| of(i)).collect()
        } else {
            Vec::new()
        };
        let chunks: Vec<Vec<usize>> = members
            .chunks(LANES)
            .filter(|c| c.len() > 1)
            .map(|c| c.to_vec())
            .collect();
        chunks.iter().flatten().for_each(|&i| batched[i] = true);
        chunks
    };
    let lanes = |chunk: &[usize]| {
        let mut idx = [0; LANES];
        idx[..chunk.len()].copy_from_slice(chunk);
        idx
    };
    let short = groups(&|i| asm.bearings[i].law.as_short().is_some())
        .iter()
        .map(|chunk| {
            let laws: Vec<&ShortBearing> = chunk
                .iter()
                .map(|&i| asm.bearings[i].law.as_short().expect("short"))
                .collect();
            (
                ShortBatch::new(&laws).expect("1..=LANES bearings"),
                lanes(chunk),
            )
        })
        .collect();
    let table = groups(&|i| asm.bearings[i].law.as_table_batchable().is_some())
        .iter()
        .map(|chunk| {
            let laws: Vec<&FiniteBearing> = chunk
                .iter()
                .map(|&i| asm.bearings[i].law.as_table_batchable().expect("table"))
                .collect();
            (
                TableBatch::new(&laws).expect("1..=LANES bearings on tables"),
                lanes(chunk),
            )
        })
        .collect();
    BearingGroups {
        short,
        table,
        single: (0..nb).filter(|&i| !batched[i]).collect(),
    }
}

/// Newton iteration on the bearing DOFs for the predictor in `sim.qlin` (`use_qlin`) or
/// `sim.qlin_base` with the operators of level (`set`, `lvl`); leaves the converged bearing
/// forces in `fb_new`, positions in `qb` and the bearing Jacobians of the last iterate in `jq`
/// (dF/dq + a1 dF/dv) and `jv` (dF/dv). A free
/// function so that the borrows of the level and the buffers stay disjoint. Up to 4 bearings the
/// iteration runs on fixed-size arrays on the stack (unrolled, no bounds checks).
#[inline(always)]
pub(super) fn newton(
    sim: &mut Stepper<'_>,
    set: usize,
    lvl: usize,
    w: f64,
    use_qlin: bool,
    warm: bool,
) -> Result<usize, Fail> {
    match sim.bd.len() {
        0 => Ok(0),
        2 => newton_nb::<2>(sim, set, lvl, w, use_qlin, warm),
        4 => newton_nb::<4>(sim, set, lvl, w, use_qlin, warm),
        6 => newton_nb::<6>(sim, set, lvl, w, use_qlin, warm),
        8 => newton_nb::<8>(sim, set, lvl, w, use_qlin, warm),
        _ => newton_nb::<0>(sim, set, lvl, w, use_qlin, warm),
    }
}

/// Mutable views of the Newton working vectors: q_B, r, dq, F_b, then v_B - a1 q_B and the
/// bearing Jacobians (dF/dq + a1 dF/dv and dF/dv).
type Work<'s> = (
    &'s mut [f64],
    &'s mut [f64],
    &'s mut [f64],
    &'s mut [f64],
    &'s [f64],
    &'s mut [[[f64; 2]; 2]],
    &'s mut [[[f64; 2]; 2]],
);

/// [`newton`] for NB bearing DOFs on stack arrays, or any number (NB = 0) on the simulator's
/// buffers.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn newton_nb<const NB: usize>(
    sim: &mut Stepper<'_>,
    set: usize,
    lvl: usize,
    w: f64,
    use_qlin: bool,
    warm: bool,
) -> Result<usize, Fail> {
    let Stepper {
        asm,
        opts,
        bd,
        bs,
        tol,
        clearance,
        levels,
        x,
        fb,
        fb_prev,
        prev_dt,
        qlin,
        qlin_base,
        qb: sim_qb,
        vc: sim_vc,
        fb_new: sim_fb_new,
        r: sim_r,
        dq: sim_dq,
        jq: sim_jq,
        jv: sim_jv,
        jmat,
        piv,
        tracking,
        cur,
        groups,
        ..
    } = sim;
    let BearingGroups {
        short,
        table,
        single,
    } = &*groups;
    let nb = if NB == 0 { bd.len() } else { NB };
    let lv = levels.get(set, lvl).expect("level built");
    let (s, a1) = (&lv.s[..nb * nb], lv.c.a1);
    let qlin: &[f64] = if use_qlin { qlin } else { qlin_base };
    let bearings = &asm.bearings[..nb / 2];
    let bd = &bd[..nb];
    let bs = &bs[..nb];
    let tol = &tol[..nb / 2];
    let clearance = &clearance[..nb / 2];
    let emax = opts.max_eccentricity_ratio;
    let max_iter = opts.max_iter;
    let chord = opts.newton_chord;
    // the factors of the last Newton matrix, and whether the last increment allows keeping them
    let mut lu: Option<NewtonLu<NB>> = None;
    let mut keep = false;

    // working vectors: on the stack for a fixed NB
    let (mut qb_a, mut r_a, mut dq_a, mut f_a, mut vc_a, mut ql_a) = (
        [0.0; NB], [0.0; NB], [0.0; NB], [0.0; NB], [0.0; NB], [0.0; NB],
    );
    let (mut jq_a, mut jv_a) = ([[[0.0; 2]; 2]; NB], [[[0.0; 2]; 2]; NB]);
    let (qb, r, dq, fnew, vc, jq, jv): Work<'_> = if NB == 0 {
        (
            &mut sim_qb[..],
            &mut sim_r[..],
            &mut sim_dq[..],
            &mut sim_fb_new[..],
            &sim_vc[..],
            &mut sim_jq[..],
            &mut sim_jv[..],
        )
    } else {
        qb_a.copy_from_slice(&sim_qb[..NB]);
        vc_a.copy_from_slice(&sim_vc[..NB]);
        (
            &mut qb_a[..],
            &mut r_a[..],
            &mut dq_a[..],
            &mut f_a[..],
            &vc_a[..],
            &mut jq_a[..NB / 2],
            &mut jv_a[..NB / 2],
        )
    };
    // the predictor on the bearing DOFs (relative to a support)
    let rel = |v: &[f64], k: usize| v[bd[k]] - bs[k].map_or(0.0, |s| v[s]);
    let ql: &[f64] = if NB == 0 {
        qlin
    } else {
        for k in 0..NB {
            ql_a[k] = rel(qlin, k);
        }
        &ql_a
    };
    let qlb = |k: usize| if NB == 0 { rel(ql, k) } else { ql[k] };

    // guess: predictor plus the response to the bearing forces extrapolated linearly from the
    // last two states when the last step had the same size, else to the last forces (for a later
    // speed pass the caller has left the previous solution shifted by the change of the
    // predictor)
    if !warm {
        let extrapolate = (*prev_dt - lv.dt).abs() <= 1e-9 * lv.dt;
        for j in 0..nb {
            let f = fb[j];
            r[j] = if extrapolate { f + (f - fb_prev[j]) } else { f };
        }
        for k in 0..nb {
            let mut g = qlb(k);
            for j in 0..nb {
                g += s[j * nb + k] * r[j];
            }
            qb[k] = g;
        }
    }
    // keep the guess inside the admissible region: pull it towards the committed position
    for i in 0..nb / 2 {
        let c = clearance[i];
        if !c.is_finite() {
            continue;
        }
        let (x0, y0) = (rel(x, 2 * i), rel(x, 2 * i + 1));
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

    // bit i: the step of bearing i was limited in the last iteration
    let mut limited: u64 = 0;
    let mut evals = 0;
    // the smallest over the iterations of the largest increment over its tolerance (stall
    // detection), and the ratio at which an increment is at the stall floor
    let mut best_ratio = f64::INFINITY;
    let stall_ratio = (STALL_FLOOR / opts.newton_rel_tol).max(1.0);
    while evals < max_iter {
        evals += 1;
        // the journal state of bearing i at the iterate
        let state = |qb: &[f64], i: usize| {
            let (x, y) = (qb[2 * i], qb[2 * i + 1]);
            JournalState {
                x,
                y,
                vx: a1 * x + vc[2 * i],
                vy: a1 * y + vc[2 * i + 1],
            }
        };
        let mut store = |i: usize, fj: &ForceJacobian| {
            fnew[2 * i] = fj.force[0];
            fnew[2 * i + 1] = fj.force[1];
            let j = &fj.jac;
            jq[i] = [
                [j[0][0] + a1 * j[0][2], j[0][1] + a1 * j[0][3]],
                [j[1][0] + a1 * j[1][2], j[1][1] + a1 * j[1][3]],
            ];
            jv[i] = [[j[0][2], j[0][3]], [j[1][2], j[1][3]]];
        };
        let single_law = |qb: &[f64], i: usize| {
            let st = state(qb, i);
            bearings[i]
                .law
                .force_jacobian_at(
                    &st,
                    Operating {
                        speed: w,
                        current: cur[i],
                    },
                )
                .map_err(|error| Fail::Bearing {
                    bearing: i,
                    error,
                    state: st,
                })
        };
        for (batch, idx) in short.iter() {
            let m = batch.len();
            let mut st = [JournalState::default(); LANES];
            for l in 0..m {
                st[l] = state(qb, idx[l]);
            }
            let mut out = [ForceJacobian::default(); LANES];
            let flagged = batch.eval(&st, w, &mut out);
            for l in 0..m {
                // flagged lanes: the scalar law decides (its checks, its degenerate branch)
                let fj = if flagged & (1 << l) == 0 {
                    out[l]
                } else {
                    single_law(qb, idx[l])?
                };
                store(idx[l], &fj);
            }
        }
        for (batch, idx) in table.iter() {
            let m = batch.len();
            let mut st = [JournalState::default(); LANES];
            for l in 0..m {
                st[l] = state(qb, idx[l]);
            }
            let mut out = [ForceJacobian::default(); LANES];
            let flagged = batch.eval(&st, w, &mut out);
            for l in 0..m {
                // flagged lanes: the scalar law decides (its direct solve outside the table)
                let fj = if flagged & (1 << l) == 0 {
                    out[l]
                } else {
                    single_law(qb, idx[l])?
                };
                store(idx[l], &fj);
            }
        }
        for &i in single.iter() {
            let fj = single_law(qb, i)?;
            store(i, &fj);
        }
        // r = q_B - q_lin_B - S F_b ; J = I - S blockdiag(jq) ; J dq = -r
        for k in 0..nb {
            r[k] = qb[k] - qlb(k);
        }
        let ok = if NB > 0 {
            newton_residual::<NB>(s, fnew, r);
            if !(keep && lu.is_some()) {
                lu = NewtonLu::<NB>::factor(s, jq);
            }
            match &lu {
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
                        let v =
                            s[2 * i * nb + k] * jq[0][col] + s[(2 * i + 1) * nb + k] * jq[1][col];
                        jmat[jc * nb + k] = if k == jc { 1.0 - v } else { -v };
                    }
                }
            }
            lu_factor(jmat, nb, piv) && {
                lu_solve(jmat, nb, piv, dq);
                true
            }
        };
        if !ok {
            return Err(Fail::NonFinite);
        }
        // convergence per bearing
        let mut converged = true;
        let mut ratio = 0.0f64;
        for i in 0..nb / 2 {
            let (tinc, tres) = tol[i];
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
        // Newton stalled at the precision of the force law itself (near the wall a film's force
        // carries a relative rounding of ~1e-9, which S amplifies past a tight tolerance): an
        // increment below the stall floor that no longer falls (not below half the best one so
        // far: rounding noise goes up and down) is converged
        converged |= evals >= 3 && ratio <= stall_ratio && ratio >= 0.5 * best_ratio;
        best_ratio = best_ratio.min(ratio);
        if converged {
            for (i, jq) in jq.iter().enumerate() {
                let (dx, dy) = (dq[2 * i], dq[2 * i + 1]);
                qb[2 * i] += dx;
                qb[2 * i + 1] += dy;
                fnew[2 * i] += jq[0][0] * dx + jq[0][1] * dy;
                fnew[2 * i + 1] += jq[1][0] * dx + jq[1][1] * dy;
            }
            break;
        }
        if !dq.iter().all(|d| d.is_finite()) {
            return Err(Fail::NonFinite);
        }
        if evals == max_iter {
            // report the worst bearing of the last iteration (relative to its tolerance)
            let mut worst = (0usize, 0.0f64, 0.0f64, JournalState::default(), false);
            let mut worst_ratio = -1.0;
            for i in 0..nb / 2 {
                let (tinc, tres) = tol[i];
                let inc = dq[2 * i].abs().max(dq[2 * i + 1].abs());
                let res = r[2 * i].abs().max(r[2 * i + 1].abs());
                let ratio = (inc / tinc).max(res / tres);
                if ratio > worst_ratio || ratio.is_nan() {
                    worst_ratio = ratio;
                    let (x, y) = (qb[2 * i], qb[2 * i + 1]);
                    let st = JournalState {
                        x,
                        y,
                        vx: a1 * x + vc[2 * i],
                        vy: a1 * y + vc[2 * i + 1],
                    };
                    worst = (i, inc, res, st, limited & (1 << i.min(63)) != 0);
                }
            }
            let (bearing, increment, residual, state, limited) = worst;
            return Err(Fail::NotConverged {
                bearing,
                increment,
                residual,
                state,
                limited,
            });
        }
        // step limiter: keep every journal inside emax c (at most halfway to that limit)
        let mut alpha = 1.0f64;
        limited = 0;
        for i in 0..nb / 2 {
            let c = clearance[i];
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
        for k in 0..nb {
            qb[k] += alpha * dq[k];
        }
        // a chord step next if every journal moved by a small fraction of its clearance (the
        // Jacobian then changed by about that fraction: the step contracts the error by as much)
        keep = chord
            && limited == 0
            && (0..nb / 2).all(|i| {
                let c = clearance[i];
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
        sim_qb[..NB].copy_from_slice(&qb_a);
        sim_fb_new[..NB].copy_from_slice(&f_a);
        if *tracking {
            // the Jacobians of the converged iterate, for the step's tangent
            sim_jq[..NB / 2].copy_from_slice(&jq_a[..NB / 2]);
            sim_jv[..NB / 2].copy_from_slice(&jv_a[..NB / 2]);
        }
    }
    Ok(evals)
}
