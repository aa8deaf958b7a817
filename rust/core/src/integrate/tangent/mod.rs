//! The exact tangent of the stepper's discrete map, applied to batches of tangent vectors.
//!
//! # The map
//! For Newmark's average acceleration (`rho_inf = 1`) the state of the map is `x = (q, v)`
//! (dimension 2n): the acceleration is not a state of its own but follows from the equation of
//! motion at (t, q, v), as the integrator's initial acceleration does (each step enforces the
//! equation at its end, so the acceleration stays on that manifold). Treating the acceleration as
//! an independent state would add n spurious multipliers at -1 (an acceleration error alternates
//! in sign from step to step). For the generalized-alpha scheme the algorithmic acceleration `a`
//! carries the scheme's memory and the state is `x = (q, v, a)` (dimension 3n); its n extra
//! multipliers are the spurious root `(1 - 2 rho) / (2 - rho)` of the scheme, damped for
//! `rho_inf < 1`.
//!
//! # The tangent of one step
//! A step solves `R(q') = M qdd' + D v' + K q' - F - P_B F_b(q'_B, v'_B) = 0` with
//! `v' = a1 (q' - q) - a4 v - a5 a` and `a' = a0 (q' - q) - a2 v - a3 a`. Its derivative with
//! respect to the state before it uses the operators already factorized for the step and the
//! bearing Jacobians at the converged Newton iterate, in push-through (Woodbury) form:
//!
//! ```text
//! u      = K_hat^-1 (M ds + D dt)          = md [ds; dt]        (one batched product)
//! dvc_B  = -a1 dq_B - a4 dv_B - a5 da_B                          (the velocity's explicit part)
//! dq'_B  = (I - S J)^-1 (u_B + S dF/dv dvc_B),    J = dF/dq + a1 dF/dv
//! dF     = J dq'_B + dF/dv dvc_B
//! dq'    = u + Z dF,      dv' = a1 (dq' - dq) - a4 dv - a5 da,    da' = a0 (dq' - dq) - ...
//! ```
//!
//! i.e. `L^-1 r = K_hat^-1 r + Z J (I - S J)^-1 P_B^T K_hat^-1 r` with `L` the Jacobian of R,
//! applied to all columns of a batch at once; a step split by halvings contributes the product of
//! its substeps' tangents. A monodromy matrix is the batch seeded with the identity and carried
//! over a period.
//!
//! For average acceleration the batch holds (dq, dv) only (`average.rs`): with the equation of
//! motion at the step's start, `M ds + D dt = (a0 M + a1 D - K) dq + a2 M dv + P_B dF_n + f_n`,
//! so `u = [E | a2 K_hat^-1 M] [dq; dv] + Z dF_n + K_hat^-1 f_n` with `E = 2 (a0 K_hat^-1 M +
//! a1 K_hat^-1 D) - I`, the bearing force perturbation dF_n of the previous step and the
//! parameters' explicit forcing f_n there: one product of n x 2n, no acceleration rows. The
//! generalized-alpha scheme carries (dq, dv, da, dqdd) (`general.rs`).
//!
//! # Parameters
//! A batch can also carry the derivative of the map with respect to a [`Parameter`], as extra
//! columns `g` propagated by `g <- (step tangent) g + d(step)/dp`:
//! * [`Parameter::Speed`]: the speed at a fixed time grid, with the shaft angle fixed at the
//!   batch's start (phi = phi_0 + w (t - t_0)): the gyroscopic term `-G v'`, the unbalance
//!   `m e (2 w (cos, sin) + w^2 (t - t_0) (-sin, cos))`, the external load (its
//!   [`ExternalLoad::add_derivative`]) and the bearings' explicit speed dependence (a central
//!   difference of the law in the speed, relative step 1e-5);
//! * [`Parameter::TimeScale`]: a uniform stretch of the time grid about the batch's start (every
//!   step size and every `t - t_0` multiplied by `1 + s`, derivative at s = 0); the derivative of
//!   the N-step map with respect to its period T is this column divided by T.
//!
//! Any other model parameter enters the assembled matrices and needs the map's central difference
//! (see `analysis::periodic`).
//!
//! Tangents need a constant speed profile (the levels are then exact: no speed-difference
//! passes).
//!
//! [`ExternalLoad::add_derivative`]: super::load::ExternalLoad::add_derivative

mod average;
mod general;
mod operators;

use faer::{Mat, MatRef};

use super::state::SubstepRecord;
use super::stepper::Stepper;
use crate::bearing::JournalState;
use crate::error::{Error, Result};
use crate::fe::NonlinearBearing;

/// A parameter whose derivative a [`TangentBatch`] carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// The shaft speed (rad/s), at a fixed time grid and a fixed shaft angle at the batch's
    /// start.
    Speed,
    /// A uniform stretch of the time grid about the batch's start (dimensionless).
    TimeScale,
}

/// Tangent vectors of the stepper's map (and parameter derivatives), propagated step by step by
/// [`Stepper::apply_tangent`]. Column-major; every column holds `[dq; dv]` (average
/// acceleration) or `[dq; dv; da; dqdd]` (generalized alpha) internally, of which
/// [`TangentBatch::columns`] shows the map's state rows (see the module docs).
#[derive(Debug, Clone)]
pub struct TangentBatch {
    n: usize,
    rows: usize,
    dim: usize,
    cols: usize,
    n_state: usize,
    params: Vec<Parameter>,
    /// rows x cols: row-major for average acceleration (each row one state component over all
    /// columns, so that the products and updates run along rows), column-major otherwise
    data: Vec<f64>,
    row_major: bool,
    t_start: f64,
    /// average acceleration: the parameters' explicit forcing at the current time
    pstart: Vec<ParamForce>,
    // work space
    st: Vec<f64>,
    ql: Vec<f64>,
    df: Vec<f64>,
    /// per column: [u_B; dvc] (2 nb)
    x2: Vec<f64>,
    /// [P1 | P2 | P3 | W | LU] (nb x nb each)
    pm: Vec<f64>,
    /// the explicit terms of the last substep, kept for their allocations
    explicit: Explicit,
    /// per step: [u (n) | st (2n) | g (nb)]
    wk: Vec<f64>,
}

/// The explicit derivative of the forcing with respect to a parameter at one time: per
/// unbalance (x, y), the external load (all DOFs; empty without one) and, for the speed, the
/// velocity whose gyroscopic force -G v it differentiates (empty otherwise).
#[derive(Debug, Clone, Default)]
struct ParamForce {
    unbalance: Vec<[f64; 2]>,
    external: Vec<f64>,
    v: Vec<f64>,
}

impl ParamForce {
    /// Copy `other` into self, keeping the allocations.
    fn copy_from(&mut self, other: &ParamForce) {
        self.unbalance.clone_from(&other.unbalance);
        self.external.clone_from(&other.external);
        self.v.clone_from(&other.v);
    }
}

impl TangentBatch {
    /// Dimension of the map's state (2n, or 3n for the generalized-alpha scheme).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of state columns (the seed's columns).
    pub fn n_state(&self) -> usize {
        self.n_state
    }

    /// The parameters of the trailing columns.
    pub fn params(&self) -> &[Parameter] {
        &self.params
    }

    /// Time (s) at which the batch was seeded (the origin of the parameter derivatives).
    pub fn t_start(&self) -> f64 {
        self.t_start
    }

    /// All columns (state columns, then one per parameter) on the map's state rows:
    /// `dim x (n_state + params)`.
    pub fn columns(&self) -> MatRef<'_, f64> {
        if self.row_major {
            MatRef::from_row_major_slice_with_stride(
                &self.data[..self.dim * self.cols],
                self.dim,
                self.cols,
                self.cols,
            )
        } else {
            MatRef::from_column_major_slice_with_stride(
                &self.data[..],
                self.dim,
                self.cols,
                self.rows,
            )
        }
    }

    /// The state columns: the derivative of the current state with respect to the seeded
    /// directions (after a period from the identity seed: the monodromy matrix).
    pub fn state_columns(&self) -> MatRef<'_, f64> {
        self.columns().subcols(0, self.n_state)
    }

    /// The derivative of the current state with respect to parameter `i` of [`Self::params`].
    pub fn parameter_column(&self, i: usize) -> Vec<f64> {
        let j = self.n_state + i;
        let c = self.columns();
        (0..self.dim).map(|r| c[(r, j)]).collect()
    }
}

impl<'a> Stepper<'a> {
    /// Dimension of the map's state: 2n (q, v) for Newmark's average acceleration, 3n (q, v, a)
    /// for the generalized-alpha scheme.
    pub fn map_dim(&self) -> usize {
        if self.ops.scheme.is_average_acceleration() {
            2 * self.cfg.n
        } else {
            3 * self.cfg.n
        }
    }

    /// The map's state vector: (q, v), or (q, v, a) for the generalized-alpha scheme.
    pub fn map_state(&self) -> Vec<f64> {
        self.state.x[..self.map_dim()].to_vec()
    }

    /// Set the map's state vector ([`Stepper::map_state`]) at time `t` (s) and shaft angle `phi`
    /// (rad); the physical acceleration follows from the equation of motion.
    pub fn set_map_state(&mut self, t: f64, phi: f64, x: &[f64]) -> Result<()> {
        let (n, dim) = (self.cfg.n, self.map_dim());
        if x.len() != dim {
            return Err(Error::invalid(
                "state",
                x.len(),
                format!("the map's state has {dim} values"),
            ));
        }
        self.set_state(t, phi, &x[..n], &x[n..2 * n])?;
        if dim == 3 * n {
            if let Some(i) = x[2 * n..].iter().position(|v| !v.is_finite()) {
                return Err(Error::invalid("state", 2 * n + i, "non-finite value"));
            }
            self.state.x[2 * n..3 * n].copy_from_slice(&x[2 * n..]);
        }
        Ok(())
    }

    /// Keep (or stop keeping) what [`Stepper::apply_tangent`] needs after every step (a copy of
    /// the state and the bearing Jacobians per substep). While on, factorizations are exact at
    /// every speed. [`Stepper::tangent_batch`] turns it on.
    pub fn track_tangents(&mut self, on: bool) {
        self.tracking = on;
        self.n_records = 0;
    }

    /// A batch of tangent vectors at the current state: the columns of `seed` (dim x k, in the
    /// map's state rows) and, after them, one column per parameter (zero at the start). Turns
    /// tangent tracking on. Needs a constant speed profile.
    #[allow(clippy::needless_range_loop)]
    pub fn tangent_batch(
        &mut self,
        seed: MatRef<'_, f64>,
        params: &[Parameter],
    ) -> Result<TangentBatch> {
        if !self.clock.is_constant() {
            return Err(Error::invalid(
                "profile",
                "varying speed",
                "tangents need a constant speed profile",
            ));
        }
        let (n, dim) = (self.cfg.n, self.map_dim());
        if seed.nrows() != dim {
            return Err(Error::invalid(
                "seed",
                seed.nrows(),
                format!("the map's state has {dim} rows"),
            ));
        }
        self.track_tangents(true);
        let average = self.ops.scheme.is_average_acceleration();
        let nb = self.cfg.bd.len();
        // average acceleration: [dq; dv; dF] with dF the bearing force perturbation at the
        // current state; generalized alpha: [dq; dv; da; dqdd]
        let rows = if average { 2 * n + nb } else { 4 * n };
        let n_state = seed.ncols();
        let cols = n_state + params.len();
        let mut data = vec![0.0; rows * cols];
        // column-major while lifting; made row-major at the end for average acceleration
        for j in 0..n_state {
            for i in 0..dim {
                data[j * rows + i] = seed[(i, j)];
            }
        }
        // the physical acceleration from the linearized equation of motion (M^-1 solve)
        let asm = self.asm;
        let (phi, w, _) = self.clock.eval(self.state.t);
        let mut rhs = Mat::<f64>::zeros(n, cols);
        let mut jac = Vec::with_capacity(asm.bearings.len());
        for (i, b) in asm.bearings.iter().enumerate() {
            let s = self.journal(b, &self.state.x);
            let op = crate::bearing::Operating {
                speed: w,
                current: self.state.cur[i],
            };
            jac.push(
                b.law
                    .force_jacobian_at(&s, op)
                    .map_err(|e| Error::Simulation {
                        time: self.state.t,
                        reason: format!("tangent at {}: {e}", b.law.name()),
                    })?
                    .jac,
            );
        }
        for j in (0..n_state).filter(|_| !average) {
            let col = &data[j * rows..j * rows + 2 * n];
            let (dq, dv) = col.split_at(n);
            let mut r = vec![0.0; n];
            asm.k.mul_add(&mut r, -1.0, dq);
            asm.c.mul_add(&mut r, -1.0, dv);
            if w != 0.0 {
                asm.g.mul_add(&mut r, -w, dv);
            }
            for (b, jb) in asm.bearings.iter().zip(&jac) {
                let ((qx, qy), (vx, vy)) = (relative(dq, b), relative(dv, b));
                let d = [qx, qy, vx, vy];
                let f = [0, 1]
                    .map(|k| jb[k][0] * d[0] + jb[k][1] * d[1] + jb[k][2] * d[2] + jb[k][3] * d[3]);
                apply_force(&mut r, b, f);
            }
            for (i, ri) in r.into_iter().enumerate() {
                rhs[(i, j)] = ri;
            }
        }
        // the bearing force perturbation at the start (average acceleration)
        let mut fprev = vec![0.0; nb * cols];
        for j in 0..n_state {
            let col = &data[j * rows..j * rows + 2 * n];
            for (k, (b, jb)) in asm.bearings.iter().zip(&jac).enumerate() {
                let ((qx, qy), (vx, vy)) = (relative(&col[..n], b), relative(&col[n..], b));
                let d = [qx, qy, vx, vy];
                for r in 0..2 {
                    fprev[j * nb + 2 * k + r] =
                        jb[r][0] * d[0] + jb[r][1] * d[1] + jb[r][2] * d[2] + jb[r][3] * d[3];
                }
            }
        }
        let mut pstart = Vec::with_capacity(params.len());
        for (pi, p) in params.iter().enumerate() {
            let mut f = ParamForce::default();
            self.forcing_derivative(*p, self.state.t, phi, w, 0.0, &mut f);
            if *p == Parameter::Speed {
                f.v.extend_from_slice(&self.state.x[n..2 * n]);
            }
            pstart.push(f.clone());
            if *p == Parameter::Speed {
                let j = n_state + pi;
                for (un, fu) in asm.unbalances.iter().zip(&f.unbalance) {
                    rhs[(un.dof_x, j)] += fu[0];
                    rhs[(un.dof_y, j)] += fu[1];
                }
                for (i, fi) in f.external.iter().enumerate() {
                    rhs[(i, j)] += fi;
                }
                for (k, b) in asm.bearings.iter().enumerate() {
                    let s = self.journal(b, &self.state.x);
                    let d = bearing_speed_derivative(self, k, &s, w, self.state.t)?;
                    rhs[(b.dof_x, j)] += d[0];
                    rhs[(b.dof_y, j)] += d[1];
                    if let Some((sx, sy)) = b.support {
                        rhs[(sx, j)] -= d[0];
                        rhs[(sy, j)] -= d[1];
                    }
                    fprev[j * nb + 2 * k] = d[0];
                    fprev[j * nb + 2 * k + 1] = d[1];
                }
                let mut gv = vec![0.0; n];
                asm.g.mul_add(&mut gv, 1.0, &self.state.x[n..2 * n]);
                for (i, g) in gv.into_iter().enumerate() {
                    rhs[(i, j)] -= g;
                }
            }
        }
        if average {
            for j in 0..cols {
                data[j * rows + 2 * n..(j + 1) * rows]
                    .copy_from_slice(&fprev[j * nb..(j + 1) * nb]);
            }
            let mut rm = vec![0.0; rows * cols];
            for j in 0..cols {
                for r in 0..rows {
                    rm[r * cols + j] = data[j * rows + r];
                }
            }
            data = rm;
        } else {
            // the physical acceleration rows; the algorithmic acceleration is the seed's
            let mut col = vec![0.0; n];
            for j in 0..cols {
                for (i, ci) in col.iter_mut().enumerate() {
                    *ci = rhs[(i, j)];
                }
                self.solve_mass(&mut col);
                data[j * rows + 3 * n..j * rows + 4 * n].copy_from_slice(&col);
            }
        }
        Ok(TangentBatch {
            n,
            rows,
            dim,
            cols,
            n_state,
            params: params.to_vec(),
            data,
            row_major: average,
            t_start: self.state.t,
            pstart,
            st: vec![0.0; 2 * n * cols],
            ql: vec![0.0; n * cols],
            df: vec![0.0; self.cfg.bd.len() * cols],
            x2: vec![0.0; 2 * self.cfg.bd.len() * cols],
            pm: vec![0.0; 5 * self.cfg.bd.len() * self.cfg.bd.len()],
            explicit: Explicit::default(),
            wk: vec![0.0; 3 * n + nb],
        })
    }

    /// A batch seeded with the identity (after a period: the monodromy matrix).
    pub fn identity_batch(&mut self, params: &[Parameter]) -> Result<TangentBatch> {
        let dim = self.map_dim();
        self.tangent_batch(Mat::<f64>::identity(dim, dim).as_ref(), params)
    }

    /// Apply the tangent of the last step ([`Stepper::step`]: the product of its substeps'
    /// tangents) to every column of `batch`. Call it after each step, before the next one.
    pub fn apply_tangent(&mut self, batch: &mut TangentBatch) -> Result<()> {
        if !self.tracking {
            return Err(Error::invalid(
                "tangent",
                "off",
                "tangent tracking is off (make the batch with Stepper::tangent_batch)",
            ));
        }
        let rows = if self.ops.scheme.is_average_acceleration() {
            2 * self.cfg.n + self.cfg.bd.len()
        } else {
            4 * self.cfg.n
        };
        if batch.n != self.cfg.n || batch.rows != rows {
            return Err(Error::invalid(
                "batch",
                batch.rows,
                "the batch belongs to another model or scheme",
            ));
        }
        for k in 0..self.n_records {
            self.apply_record(k, batch)?;
        }
        Ok(())
    }

    /// The (start, end) times (s) of the substeps of the last step (while tangents are tracked).
    pub fn last_step_substeps(&self) -> Vec<(f64, f64)> {
        self.records[..self.n_records]
            .iter()
            .map(|r| (r.t_from, r.t_to))
            .collect()
    }

    pub(in crate::integrate) fn record_substep(
        &mut self,
        set: usize,
        depth: usize,
        t_from: f64,
        t_to: f64,
    ) {
        if self.n_records == self.records.len() {
            self.records.push(SubstepRecord::default());
        }
        let r = &mut self.records[self.n_records];
        r.set = set;
        r.depth = depth;
        r.t_from = t_from;
        r.t_to = t_to;
        r.x0.clear();
        r.x0.extend_from_slice(&self.state.x);
        r.x1.clear();
        r.x1.extend_from_slice(&self.state.x_new);
        r.jq.clear();
        r.jq.extend_from_slice(&self.work.newton.jq);
        r.jv.clear();
        r.jv.extend_from_slice(&self.work.newton.jv);
        self.n_records += 1;
    }

    /// The state of bearing `b`'s journal relative to its support (or the ground) in the
    /// stepper's state layout `x` ([q | v | ...]).
    fn journal(&self, b: &NonlinearBearing, x: &[f64]) -> JournalState {
        let n = self.cfg.n;
        let d = |q: &[f64]| relative(q, b);
        let (qx, qy) = d(&x[..n]);
        let (vx, vy) = d(&x[n..2 * n]);
        JournalState {
            x: qx,
            y: qy,
            vx,
            vy,
        }
    }

    /// The derivative of the unbalance and external forcing with respect to `p` at time t, angle
    /// phi and speed w (constant), with phi = phi_0 + w tau (tau: time since the batch's start),
    /// into `out` (its `unbalance` and `external`; `v` is emptied).
    fn forcing_derivative(
        &mut self,
        p: Parameter,
        t: f64,
        phi: f64,
        w: f64,
        tau: f64,
        out: &mut ParamForce,
    ) {
        // d(phi)/dp and the direction (t, phi, w) of the external load's derivative
        let (dphi, dir) = match p {
            Parameter::Speed => (tau, [0.0, tau, 1.0]),
            Parameter::TimeScale => (tau * w, [tau, tau * w, 0.0]),
        };
        let dw = if p == Parameter::Speed { 1.0 } else { 0.0 };
        out.unbalance.clear();
        out.unbalance.extend(self.asm.unbalances.iter().map(|u| {
            // F = me w^2 (cos, sin)(phi + phase)
            let (s, c) = (phi + u.phase).sin_cos();
            let (fw, fp) = (2.0 * u.me * w * dw, u.me * w * w * dphi);
            [fw * c - fp * s, fw * s + fp * c]
        }));
        out.external.clear();
        out.v.clear();
        if let Some(ext) = self.external.as_mut() {
            out.external.resize(self.cfg.n, 0.0);
            ext.add_derivative(t, phi, w, 0.0, dir, &mut out.external);
        }
    }

    /// The tangent of substep record `k` applied to `batch`.
    fn apply_record(&mut self, k: usize, batch: &mut TangentBatch) -> Result<()> {
        let rec = std::mem::take(&mut self.records[k]);
        let out = self.apply_record_dispatch(&rec, batch);
        self.records[k] = rec;
        out
    }

    /// The tangent loops compiled for AVX2 + FMA where available (run-time dispatch, as the step).
    fn apply_record_dispatch(
        &mut self,
        rec: &SubstepRecord,
        batch: &mut TangentBatch,
    ) -> Result<()> {
        let mut forcing = std::mem::take(&mut batch.explicit);
        let out = self
            .explicit_terms(rec, batch, &mut forcing)
            .and_then(|()| self.apply_record_simd(rec, batch, &forcing));
        batch.explicit = forcing;
        out
    }

    crate::simd::compiled_twice! {
        /// The tangent propagation of a substep, compiled twice (baseline and AVX2 + FMA).
        fn apply_record_simd(
            &mut self,
            rec: &SubstepRecord,
            batch: &mut TangentBatch,
            forcing: &Explicit,
        ) -> Result<()> => apply_record_impl, apply_record_avx2;
    }

    #[inline(always)]
    fn apply_record_impl(
        &mut self,
        rec: &SubstepRecord,
        batch: &mut TangentBatch,
        forcing: &Explicit,
    ) -> Result<()> {
        if self.ops.scheme.is_average_acceleration() {
            self.apply_average(rec, batch, forcing)
        } else {
            self.apply_general(rec, batch, forcing)
        }
    }

    /// The explicit derivatives of the step at a fixed end state for the parameter columns: the
    /// forcing and, for the speed, the bearings (a central difference of the laws), into `out`
    /// (its vectors reused).
    fn explicit_terms(
        &mut self,
        rec: &SubstepRecord,
        batch: &TangentBatch,
        out: &mut Explicit,
    ) -> Result<()> {
        let nb = self.cfg.bd.len();
        let (phi, w, _) = self.clock.eval(rec.t_to);
        let tau = rec.t_to - batch.t_start;
        let np = batch.params.len();
        out.forcing.resize_with(np, Default::default);
        let n_speed = batch
            .params
            .iter()
            .filter(|p| **p == Parameter::Speed)
            .count();
        out.bearings.resize_with(n_speed, Default::default);
        let mut kb_out = 0;
        for (pi, &p) in batch.params.iter().enumerate() {
            let j = batch.n_state + pi;
            let (col, f) = &mut out.forcing[pi];
            *col = j;
            self.forcing_derivative(p, rec.t_to, phi, w, tau, f);
            if p == Parameter::Speed {
                f.v.extend_from_slice(&rec.x1[self.cfg.n..2 * self.cfg.n]);
                let (col, fb) = &mut out.bearings[kb_out];
                kb_out += 1;
                *col = j;
                fb.clear();
                fb.resize(nb, 0.0);
                for (kb, b) in self.asm.bearings.iter().enumerate() {
                    let s = self.journal(b, &rec.x1);
                    let d = bearing_speed_derivative(self, kb, &s, w, rec.t_to)?;
                    fb[2 * kb] = d[0];
                    fb[2 * kb + 1] = d[1];
                }
            }
        }
        Ok(())
    }
}

/// The explicit end-of-step terms of the parameter columns (column index, value).
#[derive(Debug, Clone, Default)]
struct Explicit {
    forcing: Vec<(usize, ParamForce)>,
    bearings: Vec<(usize, Vec<f64>)>,
}

/// The (x, y) components of bearing `b`'s journal in the DOF vector `q`, relative to its
/// support (or the ground).
#[inline]
pub(super) fn relative(q: &[f64], b: &NonlinearBearing) -> (f64, f64) {
    match b.support {
        Some((sx, sy)) => (q[b.dof_x] - q[sx], q[b.dof_y] - q[sy]),
        None => (q[b.dof_x], q[b.dof_y]),
    }
}

/// Add the film force `f` (N) of bearing `b` to the DOF vector `r`: on the journal, and the
/// reaction on its support.
fn apply_force(r: &mut [f64], b: &NonlinearBearing, f: [f64; 2]) {
    r[b.dof_x] += f[0];
    r[b.dof_y] += f[1];
    if let Some((sx, sy)) = b.support {
        r[sx] -= f[0];
        r[sy] -= f[1];
    }
}

/// dF/dw of bearing `k` at journal state `s`, by a central difference of the law in the speed
/// (relative step 1e-5; the laws are smooth in the speed).
fn bearing_speed_derivative(
    st: &Stepper<'_>,
    k: usize,
    s: &JournalState,
    w: f64,
    time: f64,
) -> Result<[f64; 2]> {
    let b = &st.asm.bearings[k];
    let h = 1e-5 * w.abs().max(1.0);
    let err = |e: Error| Error::Simulation {
        time,
        reason: format!("speed derivative of {}: {e}", b.law.name()),
    };
    let fp = b.law.force(s, w + h).map_err(err)?;
    let fm = b.law.force(s, w - h).map_err(err)?;
    Ok([(fp[0] - fm[0]) / (2.0 * h), (fp[1] - fm[1]) / (2.0 * h)])
}
