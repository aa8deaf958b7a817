//! One step attempt of the [`Stepper`] and the halving of a failed one: the factorization
//! level, the linear predictor, the Newton iteration on the bearing DOFs ([`super::newton`]),
//! the speed-difference passes and the velocity and acceleration updates, each a function.

use super::banded::BandModel;
use super::fail::Fail;
use super::kernels::{gemv_add, gemv_add_sparse};
use super::level::Level;
use super::newton::{newton, Problem};
use super::options::Refactorization;
use super::scheme::Coefs;
use super::stepper::Stepper;
use crate::linalg::BandMatrix;

/// One (sub)step from `t_from` to `t_to` of nominal size `h` with the factorization at halving
/// depth `lvl` of the level set `set`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Substep {
    pub set: usize,
    pub lvl: usize,
    pub t_from: f64,
    pub t_to: f64,
    pub h: f64,
}

impl Stepper<'_> {
    /// Make sure level (`set`, `lvl`) is factorized for a step of size `dt` at a speed
    /// acceptable for `w` (exactly `w` while tangents are tracked).
    pub(super) fn ensure_level(
        &mut self,
        set: usize,
        lvl: usize,
        dt: f64,
        w: f64,
    ) -> std::result::Result<(), Fail> {
        let need_y =
            (self.varying || self.tracking) && !self.ops.g_is_zero && self.ops.band.is_none();
        let ok = match self.ops.levels.get(set, lvl) {
            None => false,
            // levels are keyed by the nominal step size, exactly
            Some(l) if l.dt != dt => false,
            Some(_) if self.ops.g_is_zero => true,
            // dense K_hat^-1 G is built only for runs whose speed varies and for tangents (the
            // speed parameter): without it the level serves its own speed only
            Some(l) if l.band.is_none() && l.y.is_empty() && (need_y || l.speed != w) => false,
            Some(l) if self.tracking => l.speed == w,
            Some(l) => match self.cfg.opts.refactorization {
                Refactorization::EveryChange => l.speed == w,
                Refactorization::RelativeSpeedChange(tol) => {
                    (w - l.speed).abs() <= tol * w.abs().max(l.speed.abs()).max(1.0)
                }
            },
        };
        if !ok {
            let ext = self.ext_cols();
            let level = Level::build(
                self.asm,
                self.ops.band.as_ref(),
                &self.cfg.bd,
                &self.cfg.bs,
                &ext,
                need_y,
                &self.ops.scheme,
                dt,
                w,
            )?;
            self.stats.factorizations += 1;
            *self.ops.levels.slot(set, lvl) = Some(level);
        }
        Ok(())
    }

    /// Advance the committed state over the (sub)step `sub`, splitting on failure. On error
    /// returns the failure and the time of the failed (sub)step.
    pub(super) fn advance(&mut self, sub: Substep) -> std::result::Result<(), Box<(Fail, f64)>> {
        let Substep {
            set,
            lvl,
            t_from,
            t_to,
            h,
        } = sub;
        match self.step_attempt(sub) {
            Ok(evals) => {
                if self.tracking {
                    self.record_substep(set, lvl, t_from, t_to);
                }
                let phi = self.clock.eval(t_to).0;
                self.state.commit(h, t_to, phi);
                self.stats.steps += 1;
                if lvl > 0 {
                    self.stats.substeps += 1;
                }
                self.stats.newton_evaluations += evals;
                self.stats.max_evaluations = self.stats.max_evaluations.max(evals);
                Ok(())
            }
            Err(f) if f.retryable() && lvl < self.cfg.opts.max_halvings as usize => {
                let t_mid = 0.5 * (t_from + t_to);
                let half = Substep {
                    lvl: lvl + 1,
                    h: 0.5 * h,
                    ..sub
                };
                self.advance(Substep {
                    t_to: t_mid,
                    ..half
                })?;
                self.advance(Substep {
                    t_from: t_mid,
                    ..half
                })
            }
            Err(f) => Err(Box::new((f, t_to))),
        }
    }

    crate::simd::compiled_twice! {
        /// One step attempt from the committed state (x, fb) to t_to; writes x_new, fb_new.
        /// Returns the number of bearing evaluations. The step (Newton iteration included) is
        /// compiled twice: for the baseline target and, dispatched at run time, for AVX2 + FMA,
        /// so that its small dense loops use 4-wide vectors (no floating-point contraction is
        /// enabled by this: both give the same results).
        fn step_attempt(&mut self, sub: Substep) -> std::result::Result<usize, Fail>
            => step_impl, step_avx2;
    }

    /// The step attempt: the linear predictor, the bearing velocities' constant part, the
    /// Newton iteration (with the speed-difference passes when the factorization's speed is not
    /// the step's), the velocity and acceleration updates.
    #[inline(always)]
    fn step_impl(&mut self, sub: Substep) -> std::result::Result<usize, Fail> {
        let Substep {
            set, lvl, t_to, h, ..
        } = sub;
        let (phi, w, dw) = self.clock.eval(t_to);
        self.set_currents(t_to, w);
        self.ensure_level(set, lvl, h, w)?;
        self.predict(set, lvl, t_to, (phi, w, dw));
        let lv = self.ops.levels.get(set, lvl).expect("level built");
        let (c, speed) = (lv.c, lv.speed);
        self.bearing_velocity_offsets(&c);
        // the speed enters only through G
        let delta = if self.ops.g_is_zero { 0.0 } else { w - speed };
        let evals = if delta == 0.0 {
            let evals = self.solve_bearings(set, lvl, w, false, false)?;
            self.compose(set, lvl, false);
            evals
        } else {
            self.speed_passes(sub, w, delta)?
        };
        self.update_kinematics(&c)?;
        if !self.cfg.contacts.is_empty() && lvl < self.cfg.opts.max_halvings as usize {
            self.check_onsets()?;
        }
        Ok(evals)
    }

    /// Every contact that begins in the step ends within its onset tolerance; else the step
    /// is to be halved (at the last halving level the step is taken as it is).
    fn check_onsets(&self) -> std::result::Result<(), Fail> {
        let n = self.cfg.n;
        let (x0, x1) = (&self.state.x, &self.state.x_new);
        for &i in &self.cfg.contacts {
            let b = &self.asm.bearings[i];
            let before = b.relative(&x0[..n], &x0[n..2 * n]);
            let after = b.relative(&x1[..n], &x1[n..2 * n]);
            if !b.law.onset_resolved(&before, &after) {
                return Err(Fail::ContactOnset {
                    bearing: i,
                    state: after,
                });
            }
        }
        Ok(())
    }

    /// The linear predictor without the bearing forces into `qlin_base`: K_hat^-1 (M s_n + D t_n
    /// + W + F_u + F_ext) at t_to (`pwd`: shaft angle, speed and acceleration there).
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn predict(&mut self, set: usize, lvl: usize, t_to: f64, pwd: (f64, f64, f64)) {
        let lv = self.ops.levels.get(set, lvl).expect("level built");
        if let (Some(bl), Some(bm)) = (&lv.band, &self.ops.band) {
            let n = self.cfg.n;
            let (b, ord) = (bm.b, bm.ord.old());
            let (s, t) = (&mut self.work.sp[b..b + n], &mut self.work.tp[b..b + n]);
            newmark_rhs(&lv.c, &self.state.x, n, |k| ord[k], s, t);
            // r = M s_n + D t_n + W + F_u + F_ext, then K_hat^-1 r in the band
            let p = bm.pad;
            let (sp, tp) = (&self.work.sp, &self.work.tp);
            BandMatrix::mul2_padded(&mut self.work.wp[p..p + n], &bm.m, sp, &bl.d, tp);
            let r = &mut self.work.wp[p..p + n];
            for (ri, wi) in r.iter_mut().zip(&bm.w) {
                *ri += wi;
            }
            let (phi, w, dw) = pwd;
            for u in &self.asm.unbalances {
                let (s, co) = (phi + u.phase).sin_cos();
                r[bm.ord.new_of(u.dof_x)] += u.me * (w * w * co + dw * s);
                r[bm.ord.new_of(u.dof_y)] += u.me * (w * w * s - dw * co);
            }
            if let Some(ext) = self.external.as_mut() {
                let fext = &mut self.work.fext;
                fext.fill(0.0);
                ext.add_load(t_to, phi, w, dw, fext);
                match &self.ext_rows {
                    Some(rows) => rows.iter().for_each(|&i| r[bm.ord.new_of(i)] += fext[i]),
                    None => (0..n).for_each(|i| r[bm.ord.new_of(i)] += fext[i]),
                }
            }
            bl.lu.solve_padded(&mut self.work.wp);
            for k in 0..n {
                self.work.qlin_base[ord[k]] = self.work.wp[p + k];
            }
        } else {
            let n = self.cfg.n;
            let qlin = &mut self.work.qlin_base;
            qlin.copy_from_slice(&lv.hw);
            let (s, t) = self.work.st.split_at_mut(n);
            newmark_rhs(&lv.c, &self.state.x, n, |i| i, &mut s[..n], &mut t[..n]);
            gemv_add(qlin, &lv.md, &self.work.st);
            let (phi, w, dw) = pwd;
            for (k, u) in self.asm.unbalances.iter().enumerate() {
                let (s, co) = (phi + u.phase).sin_cos();
                let fx = u.me * (w * w * co + dw * s);
                let fy = u.me * (w * w * s - dw * co);
                gemv_add(qlin, &lv.hu[2 * k * n..(2 * k + 2) * n], &[fx, fy]);
            }
            let fext_rows = &mut self.work.fext_rows;
            if let Some(ext) = self.external.as_mut() {
                let fext = &mut self.work.fext;
                fext.fill(0.0);
                ext.add_load(t_to, phi, w, dw, fext);
                match &self.ext_rows {
                    Some(rows) => {
                        for (fk, &r) in fext_rows.iter_mut().zip(rows) {
                            *fk = fext[r];
                        }
                        gemv_add(qlin, &lv.kinv, fext_rows);
                    }
                    None => gemv_add_sparse(qlin, &lv.kinv, fext),
                }
            }
        }
    }

    /// v_{n+1} = a1 q_{n+1} + vc on the bearing DOFs (relative to a support): vc from the
    /// committed state.
    #[inline(always)]
    fn bearing_velocity_offsets(&mut self, c: &Coefs) {
        let n = self.cfg.n;
        for (k, &d) in self.cfg.bd.iter().enumerate() {
            let x = &self.state.x;
            let rel = |o: usize| x[o + d] - self.cfg.bs[k].map_or(0.0, |s| x[o + s]);
            self.work.newton.vc[k] = -c.a1 * rel(0) - c.a4 * rel(n) - c.a5 * rel(2 * n);
        }
    }

    /// q_{n+1} = q_lin + Z F_b into `x_new` (`use_qlin`: the predictor with the speed term).
    #[inline(always)]
    fn compose(&mut self, set: usize, lvl: usize, use_qlin: bool) {
        let n = self.cfg.n;
        let lv = self.ops.levels.get(set, lvl).expect("level built");
        let qlin = if use_qlin {
            &self.work.qlin
        } else {
            &self.work.qlin_base
        };
        self.state.x_new[..n].copy_from_slice(qlin);
        gemv_add(&mut self.state.x_new[..n], &lv.z, &self.state.fb_new);
    }

    /// The Newton iteration of `sub` with the term -(w - speed_f) G v_{n+1} (`delta` = w -
    /// speed_f) iterated to the speed tolerance (see the module docs of [`super`]), started from
    /// the velocity extrapolated with a_n over the substep. Returns the bearing evaluations.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn speed_passes(
        &mut self,
        sub: Substep,
        w: f64,
        delta: f64,
    ) -> std::result::Result<usize, Fail> {
        let (set, lvl, dt) = (sub.set, sub.lvl, sub.t_to - sub.t_from);
        let n = self.cfg.n;
        let x = &self.state.x;
        for i in 0..n {
            self.work.vtmp[i] = x[n + i] + dt * x[2 * n + i];
        }
        self.apply_y(set, lvl);
        self.work.corr.iter_mut().for_each(|x| *x *= -delta);
        let mut evals = 0;
        let mut change = f64::INFINITY;
        for pass in 0..self.cfg.opts.max_speed_passes {
            for i in 0..n {
                self.work.qlin[i] = self.work.qlin_base[i] + self.work.corr[i];
            }
            evals += self.solve_bearings(set, lvl, w, true, pass > 0)?;
            self.compose(set, lvl, true);
            let (x, c) = (
                &self.state.x,
                self.ops.levels.get(set, lvl).expect("level").c,
            );
            for i in 0..n {
                self.work.vtmp[i] =
                    c.a1 * (self.state.x_new[i] - x[i]) - c.a4 * x[n + i] - c.a5 * x[2 * n + i];
            }
            // corr_new - corr = -delta Y v_new - corr, computed in qlin (free now)
            self.work.qlin.copy_from_slice(&self.work.corr);
            self.apply_y(set, lvl);
            change = 0.0;
            let work = &mut self.work;
            for i in 0..n {
                work.corr[i] *= -delta;
                change = f64::max(change, (work.corr[i] - work.qlin[i]).abs());
            }
            if pass > 0 {
                self.stats.speed_passes += 1;
            }
            if change <= self.cfg.speed_tol {
                return Ok(evals);
            }
            for (k, &d) in self.cfg.bd.iter().enumerate() {
                work.newton.qb[k] += work.corr[d]
                    - work.qlin[d]
                    - self.cfg.bs[k].map_or(0.0, |s| work.corr[s] - work.qlin[s]);
            }
        }
        Err(Fail::SpeedPasses { change })
    }

    /// corr = K_hat^-1 G vtmp (dense: the operator Y; band: a product with G and a band
    /// solve in the padded work vectors).
    #[inline(always)]
    fn apply_y(&mut self, set: usize, lvl: usize) {
        let lv = self.ops.levels.get(set, lvl).expect("level built");
        let w = &mut self.work;
        apply_y(
            lv,
            self.ops.band.as_ref(),
            &w.vtmp,
            &mut w.sp,
            &mut w.wp,
            &mut w.corr,
        );
    }

    /// The velocity and acceleration updates into `x_new` (and the physical acceleration of the
    /// generalized-alpha scheme), checked finite and below the divergence limit.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn update_kinematics(&mut self, c: &Coefs) -> std::result::Result<(), Fail> {
        let n = self.cfg.n;
        let mut qmax = 0.0f64;
        let mut bad = false;
        let x = &self.state.x;
        let (q0s, v0s, a0s) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n]);
        let (q1s, rest) = self.state.x_new.split_at_mut(n);
        let (v1s, rest) = rest.split_at_mut(n);
        let (a1s, qdd1s) = rest.split_at_mut(n);
        let (v1s, a1s) = (&mut v1s[..n], &mut a1s[..n]);
        for i in 0..n {
            let (q0, v0, a0) = (q0s[i], v0s[i], a0s[i]);
            let q1 = q1s[i];
            let dqi = q1 - q0;
            let (v1, acc1) = (
                c.a1 * dqi - c.a4 * v0 - c.a5 * a0,
                c.a0 * dqi - c.a2 * v0 - c.a3 * a0,
            );
            v1s[i] = v1;
            a1s[i] = acc1;
            qmax = qmax.max(q1.abs());
            bad |= !q1.is_finite() | !v1.is_finite() | !acc1.is_finite();
        }
        if let Some(al) = c.alpha {
            let qdd0s = &x[3 * n..4 * n];
            for i in 0..n {
                let qdd1 = al.cm * a1s[i] + al.ba * a0s[i] - al.bq * qdd0s[i];
                qdd1s[i] = qdd1;
                bad |= !qdd1.is_finite();
            }
        }
        if bad || !qmax.is_finite() {
            return Err(Fail::NonFinite);
        }
        if qmax > self.cfg.opts.divergence_limit {
            return Err(Fail::Diverged { max: qmax });
        }
        Ok(())
    }

    /// The Newton iteration of a step on the bearing DOFs for the predictor `qlin`
    /// (`use_qlin`) or `qlin_base` with the operators of level (`set`, `lvl`) at speed `w`
    /// (see [`newton`]).
    fn solve_bearings(
        &mut self,
        set: usize,
        lvl: usize,
        w: f64,
        use_qlin: bool,
        warm: bool,
    ) -> std::result::Result<usize, Fail> {
        let work = &mut self.work;
        let p = Problem {
            bearings: &self.asm.bearings,
            batches: &self.batches,
            cfg: &self.cfg,
            lv: self.ops.levels.get(set, lvl).expect("level built"),
            x: &self.state.x,
            fb: &self.state.fb,
            fb_prev: &self.state.fb_prev,
            prev_dt: self.state.prev_dt,
            qlin: if use_qlin {
                &work.qlin
            } else {
                &work.qlin_base
            },
            cur: &self.state.cur,
            w,
            tracking: self.tracking,
        };
        newton(&p, &mut work.newton, &mut self.state.fb_new, warm)
    }
}

/// s_n and t_n of the Newmark right-hand side `M s_n + D t_n` from the committed state `x`,
/// entry k of `s` and `t` from DOF `dof(k)` (the band order, or the identity).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn newmark_rhs(
    c: &Coefs,
    x: &[f64],
    n: usize,
    dof: impl Fn(usize) -> usize,
    s: &mut [f64],
    t: &mut [f64],
) {
    let (q, v, a) = (&x[..n], &x[n..2 * n], &x[2 * n..3 * n]);
    match c.alpha {
        None => {
            for k in 0..n {
                let i = dof(k);
                s[k] = c.a0 * q[i] + c.a2 * v[i] + c.a3 * a[i];
                t[k] = c.a1 * q[i] + c.a4 * v[i] + c.a5 * a[i];
            }
        }
        Some(al) => {
            // M qdd_{n+1} = cm M a_{n+1} + M (ba a_n - bq qdd_n)
            let qdd = &x[3 * n..4 * n];
            for k in 0..n {
                let i = dof(k);
                s[k] = al.cm * (c.a0 * q[i] + c.a2 * v[i] + c.a3 * a[i]) - al.ba * a[i]
                    + al.bq * qdd[i];
                t[k] = c.a1 * q[i] + c.a4 * v[i] + c.a5 * a[i];
            }
        }
    }
}

/// out = K_hat^-1 G v (dense: the operator Y; band: a product with G and a band solve, `sp` and
/// `wp` the stepper's padded work vectors).
fn apply_y(
    lv: &Level,
    band: Option<&BandModel>,
    v: &[f64],
    sp: &mut [f64],
    wp: &mut [f64],
    out: &mut [f64],
) {
    match (&lv.band, band) {
        (Some(bl), Some(bm)) => {
            let (n, b) = (v.len(), bm.b);
            let ord = bm.ord.old();
            for k in 0..n {
                sp[b + k] = v[ord[k]];
            }
            let g =
                bm.g.as_ref()
                    .expect("G is nonzero when the speed passes run");
            let p = bm.pad;
            g.mul_padded::<false>(&mut wp[p..p + n], sp);
            bl.lu.solve_padded(wp);
            for k in 0..n {
                out[ord[k]] = wp[p + k];
            }
        }
        _ => {
            out.fill(0.0);
            gemv_add(out, &lv.y, v);
        }
    }
}
