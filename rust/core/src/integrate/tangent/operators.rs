//! Small operators of the tangent propagation.

use super::super::kernels::{lu_factor, lu_solve};
use super::super::scheme::Coefs;
use super::SubstepRecord;
use crate::error::{Error, Result};

/// The Newmark update of one tangent column: q' = u, v' = a1 (u - q) - a4 v - a5 a,
/// a' = a0 (u - q) - a2 v - a3 a (equal lengths, so that the loop vectorizes).
#[inline(always)]
pub(super) fn update_columns(c: &Coefs, u: &[f64], q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
    let n = u.len();
    let (q, v, a) = (&mut q[..n], &mut v[..n], &mut a[..n]);
    let (a0, a1, a2, a3, a4, a5) = (c.a0, c.a1, c.a2, c.a3, c.a4, c.a5);
    for i in 0..n {
        let d = u[i] - q[i];
        let (vi, ai) = (v[i], a[i]);
        v[i] = a1 * d - a4 * vi - a5 * ai;
        a[i] = a0 * d - a2 * vi - a3 * ai;
        q[i] = u[i];
    }
}

/// The small operators of the bearing correction of substep `rec`: with J = dF/dq + a1 dF/dv
/// (`rec.jq`, 2 x 2 per bearing), dF/dv (`rec.jv`) and W = (I - S J)^-1, P1 = J W, P3 = J W S +
/// I and P2 = P3 dF/dv (all nb x nb, column-major), into `pm` = [P1 | P2 | P3 | work] (5 nb^2
/// entries at least; the work space serves other sizes than 2, 4, 6, 8). An error if I - S J
/// is singular.
pub(super) fn bearing_operators(
    s: &[f64],
    rec: &SubstepRecord,
    nb: usize,
    pm: &mut [f64],
) -> Result<()> {
    let (jq, jv) = (&rec.jq[..], &rec.jv[..]);
    let (p1, rest) = pm.split_at_mut(nb * nb);
    let (p2, rest) = rest.split_at_mut(nb * nb);
    let (p3, rest) = rest.split_at_mut(nb * nb);
    let (wm, a) = rest.split_at_mut(nb * nb);
    let regular = match nb {
        2 => operators_fixed::<2>(s, jq, jv, p1, p2, p3),
        4 => operators_fixed::<4>(s, jq, jv, p1, p2, p3),
        6 => operators_fixed::<6>(s, jq, jv, p1, p2, p3),
        8 => operators_fixed::<8>(s, jq, jv, p1, p2, p3),
        _ => operators_any(s, jq, jv, nb, p1, p2, p3, wm, &mut a[..nb * nb]),
    };
    if regular {
        Ok(())
    } else {
        Err(Error::Simulation {
            time: rec.t_to,
            reason: "tangent: the Newton matrix I - S J is singular".into(),
        })
    }
}

/// [`bearing_operators`] on the stack for NB bearing DOFs: W by Gauss-Jordan elimination with
/// partial pivoting; false if I - S J is singular.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn operators_fixed<const NB: usize>(
    s: &[f64],
    jq: &[[[f64; 2]; 2]],
    jv: &[[[f64; 2]; 2]],
    p1: &mut [f64],
    p2: &mut [f64],
    p3: &mut [f64],
) -> bool {
    let s = &s[..NB * NB];
    let (jq, jv) = (&jq[..NB / 2], &jv[..NB / 2]);
    // a[col][row] = I - S J ; w = I
    let mut a = [[0.0; NB]; NB];
    let mut w = [[0.0; NB]; NB];
    for i in 0..NB / 2 {
        for col in 0..2 {
            let jc = 2 * i + col;
            for k in 0..NB {
                let v = s[2 * i * NB + k] * jq[i][0][col] + s[(2 * i + 1) * NB + k] * jq[i][1][col];
                a[jc][k] = f64::from(k == jc) - v;
            }
        }
    }
    for k in 0..NB {
        w[k][k] = 1.0;
    }
    for k in 0..NB {
        let mut p = k;
        let mut best = a[k][k].abs();
        for i in k + 1..NB {
            if a[k][i].abs() > best {
                best = a[k][i].abs();
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            for j in 0..NB {
                a[j].swap(k, p);
                w[j].swap(k, p);
            }
        }
        let inv = 1.0 / a[k][k];
        for j in 0..NB {
            a[j][k] *= inv;
            w[j][k] *= inv;
        }
        for i in 0..NB {
            if i != k {
                let f = a[k][i];
                for j in 0..NB {
                    a[j][i] -= f * a[j][k];
                    w[j][i] -= f * w[j][k];
                }
            }
        }
    }
    // P1 = J W
    let mut q1 = [[0.0; NB]; NB];
    for c in 0..NB {
        for i in 0..NB / 2 {
            let (w0, w1) = (w[c][2 * i], w[c][2 * i + 1]);
            q1[c][2 * i] = jq[i][0][0] * w0 + jq[i][0][1] * w1;
            q1[c][2 * i + 1] = jq[i][1][0] * w0 + jq[i][1][1] * w1;
        }
    }
    // P3 = P1 S + I
    let mut q3 = [[0.0; NB]; NB];
    for c in 0..NB {
        for r in 0..NB {
            let mut v = f64::from(r == c);
            for k in 0..NB {
                v += q1[k][r] * s[c * NB + k];
            }
            q3[c][r] = v;
        }
    }
    for c in 0..NB {
        p1[c * NB..(c + 1) * NB].copy_from_slice(&q1[c]);
        p3[c * NB..(c + 1) * NB].copy_from_slice(&q3[c]);
    }
    // P2 = P3 dF/dv
    for i in 0..NB / 2 {
        for col in 0..2 {
            let jc = 2 * i + col;
            for r in 0..NB {
                p2[jc * NB + r] = q3[2 * i][r] * jv[i][0][col] + q3[2 * i + 1][r] * jv[i][1][col];
            }
        }
    }
    true
}

/// [`bearing_operators`] for any number of bearing DOFs (LU on the heap work space `wm`, `a`);
/// false if I - S J is singular.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn operators_any(
    s: &[f64],
    jq: &[[[f64; 2]; 2]],
    jv: &[[[f64; 2]; 2]],
    nb: usize,
    p1: &mut [f64],
    p2: &mut [f64],
    p3: &mut [f64],
    wm: &mut [f64],
    a: &mut [f64],
) -> bool {
    // a = I - S J
    for (i, jqi) in jq.iter().enumerate() {
        for col in 0..2 {
            let jc = 2 * i + col;
            for k in 0..nb {
                let v = s[2 * i * nb + k] * jqi[0][col] + s[(2 * i + 1) * nb + k] * jqi[1][col];
                a[jc * nb + k] = if k == jc { 1.0 - v } else { -v };
            }
        }
    }
    let mut p = [0usize; 64];
    let mut pv = vec![];
    let pivots: &mut [usize] = if nb <= 64 {
        &mut p[..nb]
    } else {
        pv.resize(nb, 0);
        &mut pv
    };
    if !lu_factor(a, nb, pivots) {
        return false;
    }
    for c in 0..nb {
        let wc = &mut wm[c * nb..(c + 1) * nb];
        wc.iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = f64::from(i == c));
        lu_solve(a, nb, pivots, wc);
    }
    // P1 = J W (J block diagonal)
    for c in 0..nb {
        for (i, jqi) in jq.iter().enumerate() {
            let (w0, w1) = (wm[c * nb + 2 * i], wm[c * nb + 2 * i + 1]);
            p1[c * nb + 2 * i] = jqi[0][0] * w0 + jqi[0][1] * w1;
            p1[c * nb + 2 * i + 1] = jqi[1][0] * w0 + jqi[1][1] * w1;
        }
    }
    // P3 = P1 S + I
    for c in 0..nb {
        for r in 0..nb {
            let mut v = f64::from(r == c);
            for k in 0..nb {
                v += p1[k * nb + r] * s[c * nb + k];
            }
            p3[c * nb + r] = v;
        }
    }
    // P2 = P3 dF/dv (dF/dv block diagonal)
    for (i, jvi) in jv.iter().enumerate() {
        for col in 0..2 {
            let jc = 2 * i + col;
            for r in 0..nb {
                p2[jc * nb + r] =
                    p3[2 * i * nb + r] * jvi[0][col] + p3[(2 * i + 1) * nb + r] * jvi[1][col];
            }
        }
    }
    true
}
