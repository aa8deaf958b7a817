//! The tangent propagation of average acceleration on (dq, dv): the acceleration rows are
//! replaced by the equation of motion at the step's start (see the module docs of
//! [`super`]).

use super::operators::bearing_operators;
use super::{Explicit, ParamForce, Parameter, SubstepRecord, TangentBatch};
use crate::error::{Error, Result};
use crate::fe::assemble::Assembled;
use crate::integrate::banded::BandModel;
use crate::integrate::kernels::{gemm_rm, gemv_add, gemv_add_sparse, Factors};
use crate::integrate::level::Level;
use crate::integrate::stepper::Stepper;

/// `K_hat^-1 (M s + D t)` of a level, added to `u` (`st` = [s; t]).
pub(super) fn add_md(
    u: &mut [f64],
    lv: &Level,
    st: &[f64],
    asm: &Assembled,
    band: Option<&BandModel>,
) {
    match (&lv.band, band) {
        (Some(bl), Some(bm)) => {
            let n = u.len();
            let (s, t) = st.split_at(n);
            let mut r = vec![0.0; n];
            asm.m.mul_add(&mut r, 1.0, s);
            asm.c.mul_add(&mut r, 1.0, t);
            if lv.speed != 0.0 {
                asm.g.mul_add(&mut r, lv.speed, t);
            }
            bm.solve_original(&bl.lu, &mut r);
            u.iter_mut().zip(&r).for_each(|(a, b)| *a += b);
        }
        _ => gemv_add(u, &lv.md, st),
    }
}

/// `K_hat^-1 f` for an explicit forcing derivative, added to `u`.
pub(super) fn add_forcing(
    u: &mut [f64],
    f: &ParamForce,
    lv: &Level,
    ext_rows: Option<&[usize]>,
    with_g: bool,
    asm: &Assembled,
    band: Option<&BandModel>,
) {
    let n = u.len();
    if let (Some(bl), Some(bm)) = (&lv.band, band) {
        let mut r = vec![0.0; n];
        for (un, fu) in asm.unbalances.iter().zip(&f.unbalance) {
            r[un.dof_x] += fu[0];
            r[un.dof_y] += fu[1];
        }
        for (ri, e) in r.iter_mut().zip(&f.external) {
            *ri += e;
        }
        if !f.v.is_empty() && with_g {
            asm.g.mul_add(&mut r, -1.0, &f.v);
        }
        bm.solve_original(&bl.lu, &mut r);
        u.iter_mut().zip(&r).for_each(|(a, b)| *a += b);
        return;
    }
    for (kb, fu) in f.unbalance.iter().enumerate() {
        gemv_add(u, &lv.hu[2 * kb * n..(2 * kb + 2) * n], fu);
    }
    if !f.external.is_empty() {
        match ext_rows {
            Some(rws) => {
                let gr: Vec<f64> = rws.iter().map(|&r| f.external[r]).collect();
                gemv_add(u, &lv.kinv, &gr);
            }
            None => gemv_add_sparse(u, &lv.kinv, &f.external),
        }
    }
    if !f.v.is_empty() && with_g {
        // the gyroscopic force -G v of d/dw (w G + C) v
        let mut gv = vec![0.0; n];
        gemv_add(&mut gv, &lv.y, &f.v);
        for (ui, gi) in u.iter_mut().zip(&gv) {
            *ui -= gi;
        }
    }
}

/// Row `r` of a row-major matrix with `cols` columns.
#[inline(always)]
fn row(m: &[f64], r: usize, cols: usize) -> &[f64] {
    &m[r * cols..(r + 1) * cols]
}

impl Stepper<'_> {
    /// The tangent of one substep on (dq, dv).
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(super) fn apply_average(
        &mut self,
        rec: &SubstepRecord,
        batch: &mut TangentBatch,
        ex: &Explicit,
    ) -> Result<()> {
        let (n, nb) = (self.cfg.n, self.cfg.bd.len());
        let (rows, cols, n_state) = (batch.rows, batch.cols, batch.n_state);
        // [E | a2 K_hat^-1 M | Z] with E = 2 (a0 K_hat^-1 M + a1 K_hat^-1 D) - I, made once per
        // level
        match self.ops.levels.slot(rec.set, rec.depth) {
            None => {
                return Err(Error::invalid(
                    "tangent",
                    "stale",
                    "the step's factorization is gone",
                ))
            }
            Some(lv) if lv.eqv.is_empty() && lv.band.is_none() => {
                let c = lv.c;
                let mut e = vec![0.0; (2 * n + nb) * n];
                let (md_m, md_d) = lv.md.split_at(n * n);
                for j in 0..n {
                    for i in 0..n {
                        let k = j * n + i;
                        e[k] = 2.0 * (c.m0 * md_m[k] + c.a1 * md_d[k]) - f64::from(i == j);
                        e[n * n + k] = c.a2 * md_m[k];
                    }
                }
                e[2 * n * n..].copy_from_slice(&lv.z);
                lv.eqv = e;
            }
            Some(_) => {}
        }
        let lv = self
            .ops
            .levels
            .get(rec.set, rec.depth)
            .expect("checked above");
        let c = lv.c;
        let (x0, x1) = (&rec.x0[..], &rec.x1[..]);
        let ext_rows = self.ext_rows.as_deref();
        let with_g = !self.ops.g_is_zero;
        let TangentBatch {
            data,
            ql,
            df,
            x2,
            pm,
            params,
            pstart,
            wk,
            ..
        } = batch;
        let (u, rest) = wk.split_at_mut(n);
        let (st, g) = rest.split_at_mut(2 * n);
        debug_assert_eq!(rows, 2 * n + nb);
        // the batch is row-major here: row r (a state component) over all columns
        let ts_col = params
            .iter()
            .position(|p| *p == Parameter::TimeScale)
            .map(|i| n_state + i);

        let (asm, band) = (self.asm, self.ops.band.as_ref());
        // 1. u = [E | a2 K_hat^-1 M | Z] [dq; dv; dF_n]
        match (&lv.band, band) {
            (Some(bl), Some(bm)) => {
                // K_hat^-1 (M (2 m0 dq + a2 dv) + D (2 a1 dq)) - dq + Z dF_n, in the band
                let (dq, dv) = (&data[..n * cols], &data[n * cols..2 * n * cols]);
                let x1: Vec<f64> = dq
                    .iter()
                    .zip(dv)
                    .map(|(q, v)| 2.0 * c.m0 * q + c.a2 * v)
                    .collect();
                let ql = &mut ql[..n * cols];
                ql.fill(0.0);
                asm.m.mul_rows_add(ql, 1.0, &x1, cols);
                asm.c.mul_rows_add(ql, 2.0 * c.a1, dq, cols);
                if lv.speed != 0.0 {
                    asm.g.mul_rows_add(ql, 2.0 * c.a1 * lv.speed, dq, cols);
                }
                bm.solve_rows_original(&bl.lu, ql, cols);
                ql.iter_mut().zip(dq).for_each(|(u, q)| *u -= q);
                if nb > 0 {
                    gemm_rm::<true>(
                        ql,
                        Factors::new(n, cols, &lv.z, nb, &data[2 * n * cols..], cols),
                    );
                }
            }
            _ => gemm_rm::<false>(ql, Factors::new(n, cols, &lv.eqv, 2 * n + nb, data, cols)),
        }
        // 2. the parameters: the explicit forcing at the start and the end of the step, and the
        //    coefficients' dependence on the step size
        for (pi, p) in params.iter().enumerate() {
            let j = n_state + pi;
            u.iter_mut().for_each(|v| *v = 0.0);
            let (_, end) = &ex.forcing[pi];
            add_forcing(u, &pstart[pi], lv, ext_rows, with_g, asm, band);
            add_forcing(u, end, lv, ext_rows, with_g, asm, band);
            if *p == Parameter::TimeScale {
                // K_hat^-1 (M s + D t) of d(a', v')/ds at a fixed end state
                for i in 0..n {
                    let dqi = x1[i] - x0[i];
                    st[i] = 2.0 * c.a0 * dqi - c.a2 * x0[n + i];
                    st[n + i] = c.a1 * dqi + c.a5 * x0[2 * n + i];
                }
                add_md(u, lv, st, asm, band);
            }
            for (i, ui) in u.iter().enumerate() {
                ql[i * cols + j] += ui;
            }
        }
        // 3. the bearing correction: u_B, dvc the velocity's explicit part,
        //    dF = P1 u_B + P2 dvc (+ P3 f_B); then dq' = u + Z dF
        if nb > 0 {
            let s = &lv.s;
            bearing_operators(s, rec, nb, pm)?;
            let (a1, a4) = (c.a1, c.a4);
            for (k, &d) in self.cfg.bd.iter().enumerate() {
                // rows of the bearing DOFs, relative to a support
                let (ub, rest) = x2[k * cols..].split_at_mut(cols);
                let xr = &mut rest[(nb - 1) * cols..nb * cols];
                let (qd, vd) = (row(data, d, cols), row(data, n + d, cols));
                ub.copy_from_slice(row(ql, d, cols));
                for j in 0..cols {
                    xr[j] = -a1 * qd[j] - a4 * vd[j];
                }
                let rel =
                    |x: &[f64], o: usize| x[o + d] - self.cfg.bs[k].map_or(0.0, |sd| x[o + sd]);
                if let Some(sd) = self.cfg.bs[k] {
                    let (qs, vs, us) = (
                        row(data, sd, cols),
                        row(data, n + sd, cols),
                        row(ql, sd, cols),
                    );
                    for j in 0..cols {
                        ub[j] -= us[j];
                        xr[j] += a1 * qs[j] + a4 * vs[j];
                    }
                }
                if let Some(j) = ts_col {
                    xr[j] += -c.a1 * (rel(x1, 0) - rel(x0, 0)) - c.a5 * rel(x0, 2 * n);
                }
            }
            gemm_rm::<false>(
                df,
                Factors::new(nb, cols, &pm[..2 * nb * nb], 2 * nb, x2, cols),
            );
            for (j, fb) in &ex.bearings {
                g.iter_mut().for_each(|v| *v = 0.0);
                gemv_add(g, &pm[2 * nb * nb..3 * nb * nb], fb);
                for (k, gk) in g.iter().enumerate() {
                    df[k * cols + j] += gk;
                }
            }
            gemm_rm::<true>(ql, Factors::new(n, cols, &lv.z, nb, df, cols));
        }
        // 4. the velocity update: dv' = a1 (dq' - dq) - a4 dv (a5 = 0 here), dq' = u, and the
        //    bearing force perturbation of the new state
        let (a1, a4) = (c.a1, c.a4);
        {
            let (dq, rest) = data.split_at_mut(n * cols);
            let (dv, df_rows) = rest.split_at_mut(n * cols);
            for ((q, v), u) in dq.iter_mut().zip(dv.iter_mut()).zip(&ql[..n * cols]) {
                *v = a1 * (u - *q) - a4 * *v;
                *q = *u;
            }
            df_rows[..nb * cols].copy_from_slice(&df[..nb * cols]);
        }
        if let Some(j) = ts_col {
            for i in 0..n {
                data[(n + i) * cols + j] += -c.a1 * (x1[i] - x0[i]) - c.a5 * x0[2 * n + i];
            }
        }
        // 5. the explicit forcing at this step's end starts the next one
        for (pi, (_, end)) in ex.forcing.iter().enumerate() {
            pstart[pi].copy_from(end);
        }
        Ok(())
    }
}
