//! The tangent propagation on the (dq, dv, da, dqdd) layout of the generalized-alpha scheme.

use super::average::{add_forcing, add_md};
use super::operators::{bearing_operators, update_columns};
use super::{Explicit, Parameter, SubstepRecord, TangentBatch};
use crate::error::{Error, Result};
use crate::integrate::kernels::{gemm_add, gemm_set, gemv_add, Factors};
use crate::integrate::stepper::Stepper;

impl Stepper<'_> {
    /// The tangent of one substep for the generalized-alpha layout (dq, dv, da, dqdd).
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(super) fn apply_general(
        &mut self,
        rec: &SubstepRecord,
        batch: &mut TangentBatch,
        ex: &Explicit,
    ) -> Result<()> {
        let (n, nb) = (self.cfg.n, self.cfg.bd.len());
        let (rows, cols, n_state) = (batch.rows, batch.cols, batch.n_state);
        if self.ops.levels.get(rec.set, rec.depth).is_none() {
            return Err(Error::invalid(
                "tangent",
                "stale",
                "the step's factorization is gone",
            ));
        }
        let lv = self
            .ops
            .levels
            .get(rec.set, rec.depth)
            .expect("checked above");
        let c = lv.c;
        let (cm, ba, bq) = c.alpha.map_or((1.0, 0.0, 0.0), |al| (al.cm, al.ba, al.bq));
        let (x0, x1) = (&rec.x0[..], &rec.x1[..]);
        let TangentBatch {
            data,
            st,
            ql,
            df,
            x2,
            pm,
            params,
            ..
        } = batch;
        let _ = nb;
        let timescale = |j: usize| j >= n_state && params[j - n_state] == Parameter::TimeScale;

        // 1. [ds; dt] per column (the right-hand side M ds + D dt of the linear part)
        for j in 0..cols {
            let col = &data[j * rows..(j + 1) * rows];
            let (dq, rest) = col.split_at(n);
            let (dv, rest) = rest.split_at(n);
            let da = &rest[..n];
            let (s, t) = st[2 * n * j..2 * n * (j + 1)].split_at_mut(n);
            for ((((si, ti), &q), &v), &a) in s.iter_mut().zip(t.iter_mut()).zip(dq).zip(dv).zip(da)
            {
                *si = cm * (c.a0 * q + c.a2 * v + c.a3 * a);
                *ti = c.a1 * q + c.a4 * v + c.a5 * a;
            }
            if c.alpha.is_some() {
                let dqdd = &rest[n..2 * n];
                for ((si, &a), &qdd) in s.iter_mut().zip(da).zip(dqdd) {
                    *si += -ba * a + bq * qdd;
                }
            }
            if timescale(j) {
                for i in 0..n {
                    let dqi = x1[i] - x0[i];
                    s[i] += cm * (2.0 * c.a0 * dqi - c.a2 * x0[n + i]);
                    t[i] += c.a1 * dqi + c.a5 * x0[2 * n + i];
                }
            }
        }
        // 2. u = md [ds; dt]
        let (asm, band) = (self.asm, self.ops.band.as_ref());
        if lv.band.is_some() {
            for j in 0..cols {
                let u = &mut ql[j * n..(j + 1) * n];
                u.fill(0.0);
                add_md(u, lv, &st[2 * n * j..2 * n * (j + 1)], asm, band);
            }
        } else {
            gemm_set(ql, Factors::new(n, cols, &lv.md, 2 * n, st, 2 * n));
        }
        // 3. forcing derivatives of the parameter columns, and -G v' for the speed
        for (j, f) in &ex.forcing {
            add_forcing(
                &mut ql[j * n..(j + 1) * n],
                f,
                lv,
                self.ext_rows.as_deref(),
                !self.ops.g_is_zero,
                asm,
                band,
            );
        }
        // 4. the bearing correction: with W = (I - S J)^-1 and the velocity's explicit part dvc,
        //    dF = J W u_B + (J W S + I) (dF/dv dvc + f_B) = P1 u_B + P2 dvc + P3 f_B,
        //    one small product for all columns
        if nb > 0 {
            bearing_operators(&lv.s, rec, nb, pm)?;
            // p = [P1 | P2] (nb x 2nb, column-major) is p1 and p2 side by side
            for j in 0..cols {
                let col = &data[j * rows..(j + 1) * rows];
                let xj = &mut x2[2 * nb * j..2 * nb * (j + 1)];
                let u = &ql[j * n..(j + 1) * n];
                for (k, &d) in self.cfg.bd.iter().enumerate() {
                    // the bearing DOFs relative to a support
                    let rel =
                        |x: &[f64], o: usize| x[o + d] - self.cfg.bs[k].map_or(0.0, |sd| x[o + sd]);
                    xj[k] = rel(u, 0);
                    xj[nb + k] = -c.a1 * rel(col, 0) - c.a4 * rel(col, n) - c.a5 * rel(col, 2 * n);
                    if timescale(j) {
                        xj[nb + k] += -c.a1 * (rel(x1, 0) - rel(x0, 0)) - c.a5 * rel(x0, 2 * n);
                    }
                }
            }
            gemm_set(
                df,
                Factors::new(nb, cols, &pm[..2 * nb * nb], 2 * nb, x2, 2 * nb),
            );
            for (j, fb) in &ex.bearings {
                let dfj = &mut df[j * nb..(j + 1) * nb];
                gemv_add(dfj, &pm[2 * nb * nb..3 * nb * nb], fb);
            }
            // 5. dq' = u + Z dF
            gemm_add(ql, Factors::new(n, cols, &lv.z, nb, df, nb));
        }
        // 6. the velocity and acceleration updates
        for j in 0..cols {
            let col = &mut data[j * rows..(j + 1) * rows];
            let u = &ql[j * n..(j + 1) * n];
            let (cq, rest) = col.split_at_mut(n);
            let (cv, rest) = rest.split_at_mut(n);
            let (ca, rest) = rest.split_at_mut(n);
            if let Some(al) = c.alpha {
                let cqdd = &mut rest[..n];
                for i in 0..n {
                    let (dq, dv, da) = (cq[i], cv[i], ca[i]);
                    let d = u[i] - dq;
                    let mut da1 = c.a0 * d - c.a2 * dv - c.a3 * da;
                    let mut dv1 = c.a1 * d - c.a4 * dv - c.a5 * da;
                    if timescale(j) {
                        let dqi = x1[i] - x0[i];
                        dv1 += -c.a1 * dqi - c.a5 * x0[2 * n + i];
                        da1 += -2.0 * c.a0 * dqi + c.a2 * x0[n + i];
                    }
                    cqdd[i] = al.cm * da1 + al.ba * da - al.bq * cqdd[i];
                    cq[i] = u[i];
                    cv[i] = dv1;
                    ca[i] = da1;
                }
            } else if timescale(j) {
                for i in 0..n {
                    let (dq, dv, da) = (cq[i], cv[i], ca[i]);
                    let d = u[i] - dq;
                    let dqi = x1[i] - x0[i];
                    cv[i] = c.a1 * d - c.a4 * dv - c.a5 * da - c.a1 * dqi - c.a5 * x0[2 * n + i];
                    ca[i] = c.a0 * d - c.a2 * dv - c.a3 * da - 2.0 * c.a0 * dqi + c.a2 * x0[n + i];
                    cq[i] = u[i];
                }
            } else {
                update_columns(&c, &u[..n], cq, cv, &mut ca[..n]);
            }
        }
        Ok(())
    }
}
