//! The public stepper: one Newmark (or generalized-alpha) step at a time, with the state
//! readable and settable between steps and the step size chosen by the caller, in the manner of
//! diffsol's `OdeSolverMethod`. [`super::run::Simulator`] (the recorded run), steady-state
//! analyses and shooting are users of it.
//!
//! ```text
//! let mut st = Stepper::new(&asm, NewmarkOptions::default())?;
//! st.start(&SpeedProfile::Constant(300.0), &InitialState::Rest, 1e-4)?;
//! for _ in 0..1000 { st.step()?; }
//! let s = st.state();           // t, phi, q, v, a
//! ```
//!
//! The exact tangent of the last step (its derivative with respect to the state before it) is in
//! [`super::tangent`].

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;

use super::banded::BandModel;
use super::current::CurrentSchedule;
use super::error::{BearingFailure, StepError, StepErrorKind};
use super::kernels::{gemv_add, gemv_add_sparse};
use super::level::{same_dt, Level, LevelCache, Scheme};
use super::load::ExternalLoad;
use super::newton::{bearing_groups, newton, BearingGroups, Fail};
use super::options::{NewmarkOptions, Refactorization, DENSE_MAX_DOF};
use super::profile::{RunClock, SpeedProfile};
use super::response::{InitialState, State, Stats};
use super::tangent::SubstepRecord;
use crate::bearing::{JournalState, Operating};
use crate::error::{Error, FailureKind, Result, SimulationFailure};
use crate::fe::assemble::Assembled;
use crate::linalg::BandMatrix;

/// What one call of [`Stepper::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Time reached, s.
    pub time: f64,
    /// Size of the step, s.
    pub dt: f64,
    /// Number of accepted substeps (1 unless the step was halved).
    pub substeps: usize,
    /// Bearing-law evaluations (Newton iterations) over all attempts.
    pub evaluations: usize,
}

/// Newmark-Newton stepper for one assembled rotor (see the module docs of [`super`]).
pub struct Stepper<'a> {
    pub(super) asm: &'a Assembled,
    pub(super) opts: NewmarkOptions,
    pub(super) scheme: Scheme,
    pub(super) external: Option<Box<dyn ExternalLoad + 'a>>,
    /// the DOFs the external load declares (`None`: any)
    pub(super) ext_rows: Option<Vec<usize>>,
    pub(super) n: usize,
    /// bearing DOFs: [x0, y0, x1, y1, ...]
    pub(super) bd: Vec<usize>,
    /// per bearing DOF: the support DOF the bearing state is relative to (None: ground)
    pub(super) bs: Vec<Option<usize>>,
    /// per bearing: (increment tolerance, residual tolerance), m
    pub(super) tol: Vec<(f64, f64)>,
    /// per bearing: clearance used for the step limiter (m, may be infinite)
    pub(super) clearance: Vec<f64>,
    pub(super) speed_tol: f64,
    pub(super) g_is_zero: bool,
    pub(super) levels: LevelCache,
    /// the band form of the linear part (None: dense operators)
    pub(super) band: Option<BandModel>,
    /// dense LU of M (without `band`): initial accelerations and the acceleration rows of
    /// tangents
    pub(super) m_lu: Option<PartialPivLu<f64>>,
    /// the speed profile varies: levels keep K_hat^-1 G for the speed-difference passes
    pub(super) varying: bool,
    pub(super) clock: RunClock,
    /// the step size of [`Stepper::step`], s (NaN until set)
    pub(super) dt: f64,
    // state: x = [q | v | a] (generalized alpha: [q | v | a | qdd], a the algorithmic
    // acceleration, qdd the physical one); fb = bearing forces at x
    pub(super) x: Vec<f64>,
    pub(super) x_new: Vec<f64>,
    pub(super) fb: Vec<f64>,
    pub(super) fb_new: Vec<f64>,
    /// bearing forces of the state before x and the size of the step between them (NaN: none)
    pub(super) fb_prev: Vec<f64>,
    pub(super) prev_dt: f64,
    pub(super) t: f64,
    /// shaft angle at t, rad
    pub(super) phi: f64,
    // step buffers
    pub(super) qlin_base: Vec<f64>,
    pub(super) qlin: Vec<f64>,
    pub(super) corr: Vec<f64>,
    pub(super) vtmp: Vec<f64>,
    /// [s_n | t_n], the right-hand side M s_n + D t_n
    pub(super) st: Vec<f64>,
    pub(super) fext: Vec<f64>,
    /// fext on ext_rows
    pub(super) fext_rows: Vec<f64>,
    /// band path: s_n and t_n in the band order, padded by b zeros at both ends, and the
    /// padded work vector of the band solve (length n + 2b)
    pub(super) sp: Vec<f64>,
    pub(super) tp: Vec<f64>,
    pub(super) wp: Vec<f64>,
    pub(super) qb: Vec<f64>,
    pub(super) vc: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) dq: Vec<f64>,
    pub(super) jq: Vec<[[f64; 2]; 2]>,
    pub(super) jv: Vec<[[f64; 2]; 2]>,
    pub(super) jmat: Vec<f64>,
    /// row exchanges of the LU of `jmat`
    pub(super) piv: Vec<usize>,
    pub(super) stats: Stats,
    /// keep what the tangent of the last step needs (see [`super::tangent`])
    pub(super) tracking: bool,
    pub(super) records: Vec<SubstepRecord>,
    pub(super) n_records: usize,
    /// per bearing: the coil current of the step being taken, A (the nominal one without a
    /// schedule)
    pub(super) cur: Vec<f64>,
    /// (bearing, schedule) of the bearings with a current schedule
    pub(super) schedules: Vec<(usize, CurrentSchedule)>,
    /// the bearings by how the Newton iteration evaluates them (groups of short bearings and
    /// of finite bearings on tables evaluated together, the others one by one)
    pub(super) groups: BearingGroups,
}

impl<'a> Stepper<'a> {
    /// Prepare a stepper for `asm` (options and dimensions are checked here). The state is at
    /// rest at t = 0 at zero speed until [`Stepper::start`].
    pub fn new(asm: &'a Assembled, opts: NewmarkOptions) -> Result<Self> {
        opts.validate()?;
        let n = asm.n_dof;
        if n == 0 {
            return Err(Error::invalid("n_dof", 0, "the model has no DOFs"));
        }
        for (name, m) in [("m", &asm.m), ("g", &asm.g), ("k", &asm.k), ("c", &asm.c)] {
            if m.nrows() != n || m.ncols() != n {
                return Err(Error::invalid(
                    name,
                    format!("{}x{}", m.nrows(), m.ncols()),
                    format!("must be {n}x{n}"),
                ));
            }
        }
        if asm.gravity.len() != n {
            return Err(Error::invalid(
                "gravity",
                asm.gravity.len(),
                format!("must have length {n}"),
            ));
        }
        let mut bd = Vec::new();
        let mut bs = Vec::new();
        let mut tol = Vec::new();
        let mut clearance = Vec::new();
        for (i, b) in asm.bearings.iter().enumerate() {
            if b.dof_x >= n || b.dof_y >= n || b.dof_x == b.dof_y {
                return Err(Error::invalid(
                    format!("bearings[{i}].dof_x/dof_y"),
                    format!("{}/{}", b.dof_x, b.dof_y),
                    "invalid DOFs",
                ));
            }
            if bd.contains(&b.dof_x) || bd.contains(&b.dof_y) {
                return Err(Error::invalid(
                    format!("bearings[{i}].dof_x"),
                    b.dof_x,
                    "two nonlinear bearings share a DOF",
                ));
            }
            if let Some((sx, sy)) = b.support {
                if sx >= n
                    || sy >= n
                    || sx == sy
                    || [sx, sy].iter().any(|d| *d == b.dof_x || *d == b.dof_y)
                {
                    return Err(Error::invalid(
                        format!("bearings[{i}].support"),
                        format!("{sx}/{sy}"),
                        "invalid support DOFs",
                    ));
                }
            }
            bd.push(b.dof_x);
            bd.push(b.dof_y);
            bs.push(b.support.map(|s| s.0));
            bs.push(b.support.map(|s| s.1));
            let c = b.law.clearance();
            let scale = if c.is_finite() && c > 0.0 {
                c
            } else {
                opts.reference_length
            };
            tol.push((opts.newton_rel_tol * scale, opts.residual_rel_tol * scale));
            clearance.push(c);
        }
        for (i, u) in asm.unbalances.iter().enumerate() {
            if u.dof_x >= n || u.dof_y >= n {
                return Err(Error::invalid(
                    format!("unbalances[{i}].dof_x"),
                    u.dof_x,
                    "out of range",
                ));
            }
        }
        if let Some(d) = &opts.record.dofs {
            if let Some(&bad) = d.iter().find(|&&d| d >= n) {
                return Err(Error::invalid(
                    "record.dofs",
                    bad,
                    format!("the model has DOFs 0..{}", n - 1),
                ));
            }
        }
        if opts.currents.len() > asm.bearings.len() {
            return Err(Error::invalid(
                "currents",
                format!("{} schedules", opts.currents.len()),
                format!("the model has {} nonlinear bearings", asm.bearings.len()),
            ));
        }
        let mut schedules = Vec::new();
        for (i, c) in opts.currents.iter().enumerate() {
            if let Some(c) = c {
                if !asm.bearings[i].law.is_current_driven() {
                    return Err(Error::invalid(
                        format!("currents[{i}]"),
                        asm.bearings[i].law.name(),
                        "has no coil: a current schedule applies to MR bearings, MR dampers and finite bearings with an MR film only",
                    ));
                }
                schedules.push((i, c.clone()));
            }
        }
        let cur = asm
            .bearings
            .iter()
            .map(|b| b.law.nominal_current())
            .collect();
        let groups = bearing_groups(asm, opts.batch_bearings);
        let speed_tol = tol
            .iter()
            .map(|t| t.0)
            .fold(opts.newton_rel_tol * opts.reference_length, f64::min);
        let g_is_zero = asm.g.is_zero();
        let nb = bd.len();
        let band = if opts.linear_algebra.banded(n) {
            Some(BandModel::new(asm, g_is_zero).map_err(|e| {
                Error::invalid(
                    "m",
                    format!("pivot {} of the band LU", e.column),
                    "the mass matrix is singular",
                )
            })?)
        } else if n > DENSE_MAX_DOF {
            return Err(Error::invalid("linear_algebra", "Dense", format!("dense operators are limited to {DENSE_MAX_DOF} DOFs (the model has {n}): use Band or Auto")));
        } else {
            None
        };
        let m_lu = band.is_none().then(|| asm.m.to_dense().partial_piv_lu());
        let pad = band.as_ref().map_or(0, |b| n + 2 * b.b);
        let wpad = band.as_ref().map_or(0, |b| n + 2 * b.pad);
        let scheme = Scheme::new(opts.rho_inf);
        let nx = if scheme.is_average_acceleration() {
            3 * n
        } else {
            4 * n
        };
        Ok(Stepper {
            asm,
            external: None,
            ext_rows: None,
            n,
            tol,
            clearance,
            speed_tol,
            g_is_zero,
            levels: LevelCache::new(opts.max_halvings as usize + 1),
            band,
            m_lu,
            varying: false,
            clock: SpeedProfile::Constant(0.0).evaluator().started(0.0, 0.0),
            dt: f64::NAN,
            x: vec![0.0; nx],
            x_new: vec![0.0; nx],
            fb: vec![0.0; nb],
            fb_new: vec![0.0; nb],
            fb_prev: vec![0.0; nb],
            prev_dt: f64::NAN,
            t: 0.0,
            phi: 0.0,
            qlin_base: vec![0.0; n],
            qlin: vec![0.0; n],
            corr: vec![0.0; n],
            vtmp: vec![0.0; n],
            st: vec![0.0; 2 * n],
            fext: vec![0.0; n],
            fext_rows: Vec::new(),
            sp: vec![0.0; pad],
            tp: vec![0.0; pad],
            wp: vec![0.0; wpad],
            qb: vec![0.0; nb],
            vc: vec![0.0; nb],
            r: vec![0.0; nb],
            dq: vec![0.0; nb],
            jq: vec![[[0.0; 2]; 2]; nb / 2],
            jv: vec![[[0.0; 2]; 2]; nb / 2],
            jmat: vec![0.0; nb * nb],
            piv: vec![0; nb],
            bd,
            bs,
            scheme,
            opts,
            stats: Stats::default(),
            tracking: false,
            records: Vec::new(),
            n_records: 0,
            cur,
            schedules,
            groups,
        })
    }

    /// Set the coil currents of the bearings with a schedule for time `t` (s) at speed `w`.
    #[inline]
    pub(super) fn set_currents(&mut self, t: f64, w: f64) {
        for (i, s) in &self.schedules {
            self.cur[*i] = s.current(t, w);
        }
    }

    /// The coil current of every nonlinear bearing at the current state, A.
    pub fn currents(&self) -> &[f64] {
        &self.cur
    }

    /// Add a time-dependent load (called once per step and substep at the new time).
    ///
    /// Panics if the load declares a DOF out of range.
    pub fn with_external_load(mut self, load: impl ExternalLoad + 'a) -> Self {
        let n = self.n;
        self.ext_rows = load.rows().map(|mut rows| {
            rows.sort_unstable();
            rows.dedup();
            assert!(
                rows.iter().all(|&r| r < n),
                "external load rows out of range 0..{n}"
            );
            rows
        });
        self.fext_rows = vec![0.0; self.ext_rows.as_ref().map_or(0, |r| r.len())];
        self.external = Some(Box::new(load));
        // the K_hat^-1 columns for the load are part of the factorization
        self.levels.clear();
        self
    }

    pub fn options(&self) -> &NewmarkOptions {
        &self.opts
    }

    /// The model.
    pub fn model(&self) -> &'a Assembled {
        self.asm
    }

    /// The scheme's parameters (Newmark average acceleration or generalized alpha).
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// Start a new integration: the speed `profile` (its time counts from the initial state's
    /// time), the initial state (the acceleration follows from the equation of motion) and the
    /// step size `dt` (s) of [`Stepper::step`]. Factorizations are kept from earlier runs.
    pub fn start(&mut self, profile: &SpeedProfile, initial: &InitialState, dt: f64) -> Result<()> {
        let (t0, phi0) = initial.start();
        if !(t0.is_finite() && phi0.is_finite()) {
            return Err(Error::invalid(
                "initial state",
                format!("time {t0}, phi {phi0}"),
                "must be finite",
            ));
        }
        profile.validate()?;
        self.set_dt(dt)?;
        let n = self.n;
        let (q, v) = match initial {
            InitialState::Rest => (vec![0.0; n], vec![0.0; n]),
            InitialState::Given { q, v, .. } => (q.clone(), v.clone()),
        };
        self.clock = profile.evaluator().started(t0, phi0);
        self.varying = !self.clock.is_constant();
        self.set_state(t0, phi0, &q, &v)
    }

    /// Drop every factorization: the next steps factorize at their own step size and speed.
    pub fn clear_factorizations(&mut self) {
        self.levels.clear();
    }

    /// Set the step size (s) of [`Stepper::step`].
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::invalid("dt", dt, "must be finite and > 0"));
        }
        self.dt = dt;
        Ok(())
    }

    /// The step size (s) of [`Stepper::step`].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Set the state: time (s), shaft angle (rad), displacements (m, rad) and velocities (m/s,
    /// rad/s). The acceleration follows from the equation of motion (for the generalized-alpha
    /// scheme the algorithmic acceleration starts equal to it). The speed profile keeps its time
    /// origin; the shaft angle continues from `phi`.
    pub fn set_state(&mut self, t: f64, phi: f64, q: &[f64], v: &[f64]) -> Result<()> {
        let n = self.n;
        if q.len() != n || v.len() != n {
            return Err(Error::invalid(
                "initial state",
                format!("{}/{}", q.len(), v.len()),
                format!("q and v need {n} values"),
            ));
        }
        if let Some(i) = q.iter().chain(v).position(|x| !x.is_finite()) {
            return Err(Error::invalid("initial state", i, "non-finite value"));
        }
        if !(t.is_finite() && phi.is_finite()) {
            return Err(Error::invalid(
                "initial state",
                format!("time {t}, phi {phi}"),
                "must be finite",
            ));
        }
        self.clock = self.clock.clone().with_angle(t, phi);
        self.x[..n].copy_from_slice(q);
        self.x[n..2 * n].copy_from_slice(v);
        self.t = t;
        self.phi = phi;
        self.prev_dt = f64::NAN;
        self.n_records = 0;
        self.initial_acceleration()?;
        let nx = self.x.len();
        if nx == 4 * n {
            self.x.copy_within(2 * n..3 * n, 3 * n);
        }
        Ok(())
    }

    /// The full state: time, shaft angle, q, v and the (physical) acceleration.
    pub fn state(&self) -> State {
        let n = self.n;
        let a = if self.x.len() == 4 * n {
            &self.x[3 * n..]
        } else {
            &self.x[2 * n..3 * n]
        };
        State {
            time: self.t,
            phi: self.phi,
            q: self.x[..n].to_vec(),
            v: self.x[n..2 * n].to_vec(),
            a: a.to_vec(),
        }
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Shaft angle, rad.
    pub fn phi(&self) -> f64 {
        self.phi
    }

    /// Speed at the current time, rad/s.
    pub fn speed(&self) -> f64 {
        self.clock.eval(self.t).1
    }

    /// Displacements (m, rad).
    pub fn q(&self) -> &[f64] {
        &self.x[..self.n]
    }

    /// Velocities (m/s, rad/s).
    pub fn v(&self) -> &[f64] {
        &self.x[self.n..2 * self.n]
    }

    /// The nonlinear bearing forces on the journals at the current state (Fx, Fy per bearing,
    /// N).
    pub fn bearing_forces(&self) -> &[f64] {
        &self.fb
    }

    /// Counters since the stepper was made or [`Stepper::reset_stats`].
    pub fn stats(&self) -> Stats {
        self.stats
    }

    pub fn reset_stats(&mut self) {
        self.stats = Stats::default();
    }

    /// The speed profile of the current run.
    pub fn clock(&self) -> &RunClock {
        &self.clock
    }

    /// One step of the current size [`Stepper::dt`], halved locally (recursively, up to
    /// `max_halvings` times) when its Newton iteration fails. On error the state is that of the
    /// last accepted substep.
    pub fn step(&mut self) -> std::result::Result<StepInfo, StepError> {
        self.step_sized(self.t + self.dt, self.dt)
    }

    /// One step from the current time to `t_to` (s, > the current time), with local halving as
    /// [`Stepper::step`]. A size within 1e-9 of [`Stepper::dt`] (the rounding of a time grid
    /// `t0 + k dt`) uses the factorization of `dt`.
    pub fn step_to(&mut self, t_to: f64) -> std::result::Result<StepInfo, StepError> {
        let h = t_to - self.t;
        let h = if same_dt(h, self.dt) { self.dt } else { h };
        self.step_sized(t_to, h)
    }

    /// One step to `t_to` (s) with the factorization for the nominal size `h` (s), which
    /// `t_to - t` must equal up to rounding: a time grid with exact step sizes (e.g. T / N for a
    /// period T that changes by 1e-12 between calls).
    pub fn step_sized(&mut self, t_to: f64, h: f64) -> std::result::Result<StepInfo, StepError> {
        let (t_from, before) = (self.t, self.stats);
        self.advance_to(t_to, h)?;
        Ok(StepInfo {
            time: self.t,
            dt: t_to - t_from,
            substeps: self.stats.steps - before.steps,
            evaluations: self.stats.newton_evaluations - before.newton_evaluations,
        })
    }

    /// [`Stepper::step_sized`] without the step's summary (the run loops' path).
    #[inline]
    pub(crate) fn advance_to(&mut self, t_to: f64, h: f64) -> std::result::Result<(), StepError> {
        let t_from = self.t;
        if !(h.is_finite() && h > 0.0 && (t_to - t_from - h).abs() <= 1e-6 * h) {
            return Err(StepError {
                time: t_to,
                kind: StepErrorKind::NonFinite,
                bearing: None,
                reason: format!(
                    "step size {h:e} s does not match the step from {t_from:e} s to {t_to:e} s"
                ),
            });
        }
        self.n_records = 0;
        let set = self.levels.select(h);
        match self.advance(set, 0, t_from, t_to, h) {
            Ok(()) => Ok(()),
            Err(failure) => {
                let (fail, time) = *failure;
                Err(self.step_error(fail, time))
            }
        }
    }

    /// Bearing forces at the current state and the acceleration from the equation of motion,
    /// M a = W + F_u + F_ext - D v - K q + P_B F_b.
    #[allow(clippy::needless_range_loop)]
    fn initial_acceleration(&mut self) -> Result<()> {
        let n = self.n;
        let asm = self.asm;
        let (phi, w, dw) = self.clock.eval(self.t);
        self.set_currents(self.t, w);
        let mut rhs = asm.gravity.clone();
        for u in &asm.unbalances {
            let (s, c) = (phi + u.phase).sin_cos();
            rhs[u.dof_x] += u.me * (w * w * c + dw * s);
            rhs[u.dof_y] += u.me * (w * w * s - dw * c);
        }
        if let Some(ext) = self.external.as_mut() {
            self.fext.fill(0.0);
            ext.add_load(self.t, phi, w, dw, &mut self.fext);
            for i in 0..n {
                rhs[i] += self.fext[i];
            }
        }
        for (i, b) in asm.bearings.iter().enumerate() {
            let s = b.relative(&self.x[..n], &self.x[n..2 * n]);
            let f = b
                .law
                .force_at(
                    &s,
                    Operating {
                        speed: w,
                        current: self.cur[i],
                    },
                )
                .map_err(|e| {
                    let kind = match e {
                        Error::Contact { .. } => FailureKind::Contact,
                        Error::InvalidState { .. } => FailureKind::InvalidState,
                        _ => FailureKind::Other,
                    };
                    let reason = format!(
                        "initial state rejected by {}: {e}; {}",
                        b.law.name(),
                        fmt_state(&s, self.clearance[i])
                    );
                    let f = SimulationFailure {
                        kind,
                        ..SimulationFailure::other(self.t, reason)
                    };
                    Error::from(f.at_bearing(
                        i,
                        b.law.name(),
                        [s.x, s.y, s.vx, s.vy],
                        self.clearance[i],
                    ))
                })?;
            self.fb[2 * i] = f[0];
            self.fb[2 * i + 1] = f[1];
            for (k, (d, sign)) in b.dofs().into_iter().enumerate() {
                rhs[d] += sign * f[k % 2];
            }
        }
        let (q, v) = self.x[..2 * n].split_at(n);
        asm.k.mul_add(&mut rhs, -1.0, q);
        asm.c.mul_add(&mut rhs, -1.0, v);
        if w != 0.0 {
            asm.g.mul_add(&mut rhs, -w, v);
        }
        // non-finite loads (an unbalance force at an absurd speed, an initial state far out)
        // say more than the acceleration they give
        if let Some(i) = rhs.iter().position(|r| !r.is_finite()) {
            let reason = format!("the loads at the start are not finite (DOF {i}, speed {w:e} rad/s): is the speed, the unbalance or the initial state far too large?");
            return Err(SimulationFailure::other(self.t, reason).into());
        }
        self.solve_mass(&mut rhs);
        for i in 0..n {
            let a = rhs[i];
            if !a.is_finite() {
                return Err(SimulationFailure::other(
                    self.t,
                    "initial acceleration is not finite: is M singular?",
                )
                .into());
            }
            self.x[2 * n + i] = a;
        }
        Ok(())
    }

    /// Solve M x = r in place (original numbering).
    pub(super) fn solve_mass(&self, r: &mut [f64]) {
        match (&self.band, &self.m_lu) {
            (Some(b), _) => b.solve_original(&b.m_lu, r),
            (None, Some(lu)) => {
                let mut m = Mat::from_fn(r.len(), 1, |i, _| r[i]);
                lu.solve_in_place(m.as_mut());
                for (i, ri) in r.iter_mut().enumerate() {
                    *ri = m[(i, 0)];
                }
            }
            (None, None) => unreachable!("a stepper has a dense or a band mass solver"),
        }
    }

    /// The K_hat^-1 columns kept for the external load.
    fn ext_cols(&self) -> Vec<usize> {
        match (&self.external, &self.ext_rows) {
            (None, _) => vec![],
            (Some(_), Some(rows)) => rows.clone(),
            (Some(_), None) => (0..self.n).collect(),
        }
    }

    /// Make sure level (`set`, `lvl`) is factorized for a step of size `dt` at a speed
    /// acceptable for `w` (exactly `w` while tangents are tracked).
    fn ensure_level(
        &mut self,
        set: usize,
        lvl: usize,
        dt: f64,
        w: f64,
    ) -> std::result::Result<(), Fail> {
        let need_y = (self.varying || self.tracking) && !self.g_is_zero && self.band.is_none();
        let ok = match self.levels.get(set, lvl) {
            None => false,
            // levels are keyed by the nominal step size, exactly
            Some(l) if l.dt != dt => false,
            Some(_) if self.g_is_zero => true,
            // dense K_hat^-1 G is built only for runs whose speed varies and for tangents (the
            // speed parameter): without it the level serves its own speed only
            Some(l) if l.band.is_none() && l.y.is_empty() && (need_y || l.speed != w) => false,
            Some(l) if self.tracking => l.speed == w,
            Some(l) => match self.opts.refactorization {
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
                self.band.as_ref(),
                &self.bd,
                &self.bs,
                &ext,
                need_y,
                &self.scheme,
                dt,
                w,
            )?;
            self.stats.factorizations += 1;
            *self.levels.slot(set, lvl) = Some(level);
        }
        Ok(())
    }

    /// Advance the committed state from t_from to t_to (nominal size h) at halving level `lvl`
    /// of `set`, splitting on failure. On error returns the failure and the time of the failed
    /// (sub)step.
    fn advance(
        &mut self,
        set: usize,
        lvl: usize,
        t_from: f64,
        t_to: f64,
        h: f64,
    ) -> std::result::Result<(), Box<(Fail, f64)>> {
        match self.step_attempt(set, lvl, t_from, t_to, h) {
            Ok(evals) => {
                if self.tracking {
                    self.record_substep(set, lvl, t_from, t_to);
                }
                std::mem::swap(&mut self.x, &mut self.x_new);
                std::mem::swap(&mut self.fb_prev, &mut self.fb);
                std::mem::swap(&mut self.fb, &mut self.fb_new);
                self.prev_dt = h;
                self.t = t_to;
                self.phi = self.clock.eval(t_to).0;
                self.stats.steps += 1;
                if lvl > 0 {
                    self.stats.substeps += 1;
                }
                self.stats.newton_evaluations += evals;
                self.stats.max_evaluations = self.stats.max_evaluations.max(evals);
                Ok(())
            }
            Err(f) if f.retryable() && lvl < self.opts.max_halvings as usize => {
                let t_mid = 0.5 * (t_from + t_to);
                self.advance(set, lvl + 1, t_from, t_mid, 0.5 * h)?;
                self.advance(set, lvl + 1, t_mid, t_to, 0.5 * h)
            }
            Err(f) => Err(Box::new((f, t_to))),
        }
    }

    /// One step attempt from the committed state (x, fb) to t_to; writes x_new, fb_new.
    /// Returns the number of bearing evaluations. The step (Newton iteration included) is
    /// compiled twice: for the baseline target and, dispatched at run time, for AVX2 + FMA, so that
    /// its small dense loops use 4-wide vectors (no floating-point contraction is enabled by
    /// this: both give the same results).
    fn step_attempt(
        &mut self,
        set: usize,
        lvl: usize,
        t_from: f64,
        t_to: f64,
        h: f64,
    ) -> std::result::Result<usize, Fail> {
        #[cfg(target_arch = "x86_64")]
        {
            if crate::simd::avx2_fma() {
                // SAFETY: the CPU supports the enabled features (checked above).
                return unsafe { self.step_avx2(set, lvl, t_from, t_to, h) };
            }
        }
        self.step_impl(set, lvl, t_from, t_to, h)
    }

    /// The step attempt compiled for AVX2 + FMA (the same operations as the baseline
    /// build; see [`crate::simd`]).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA ([`crate::simd::avx2_fma`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn step_avx2(
        &mut self,
        set: usize,
        lvl: usize,
        t_from: f64,
        t_to: f64,
        h: f64,
    ) -> std::result::Result<usize, Fail> {
        self.step_impl(set, lvl, t_from, t_to, h)
    }

    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn step_impl(
        &mut self,
        set: usize,
        lvl: usize,
        t_from: f64,
        t_to: f64,
        h: f64,
    ) -> std::result::Result<usize, Fail> {
        let n = self.n;
        let (phi, w, dw) = self.clock.eval(t_to);
        let dt = t_to - t_from;
        self.set_currents(t_to, w);
        self.ensure_level(set, lvl, h, w)?;
        let lv = self.levels.get(set, lvl).expect("level built");
        let c = lv.c;
        let asm = self.asm;

        // linear predictor without the bearing forces
        if let (Some(bl), Some(bm)) = (&lv.band, &self.band) {
            let b = bm.b;
            let ord = bm.ord.old();
            {
                let (q, v, a) = (&self.x[..n], &self.x[n..2 * n], &self.x[2 * n..3 * n]);
                let (s, t) = (&mut self.sp[b..b + n], &mut self.tp[b..b + n]);
                match c.alpha {
                    None => {
                        for k in 0..n {
                            let i = ord[k];
                            s[k] = c.a0 * q[i] + c.a2 * v[i] + c.a3 * a[i];
                            t[k] = c.a1 * q[i] + c.a4 * v[i] + c.a5 * a[i];
                        }
                    }
                    Some(al) => {
                        let qdd = &self.x[3 * n..4 * n];
                        for k in 0..n {
                            let i = ord[k];
                            s[k] = al.cm * (c.a0 * q[i] + c.a2 * v[i] + c.a3 * a[i]) - al.ba * a[i]
                                + al.bq * qdd[i];
                            t[k] = c.a1 * q[i] + c.a4 * v[i] + c.a5 * a[i];
                        }
                    }
                }
            }
            // r = M s_n + D t_n + W + F_u + F_ext, then K_hat^-1 r in the band
            let p = bm.pad;
            BandMatrix::mul2_padded(&mut self.wp[p..p + n], &bm.m, &self.sp, &bl.d, &self.tp);
            {
                let r = &mut self.wp[p..p + n];
                for (ri, wi) in r.iter_mut().zip(&bm.w) {
                    *ri += wi;
                }
                for u in &asm.unbalances {
                    let (s, co) = (phi + u.phase).sin_cos();
                    r[bm.ord.new_of(u.dof_x)] += u.me * (w * w * co + dw * s);
                    r[bm.ord.new_of(u.dof_y)] += u.me * (w * w * s - dw * co);
                }
                if let Some(ext) = self.external.as_mut() {
                    self.fext.fill(0.0);
                    ext.add_load(t_to, phi, w, dw, &mut self.fext);
                    match &self.ext_rows {
                        Some(rows) => rows
                            .iter()
                            .for_each(|&i| r[bm.ord.new_of(i)] += self.fext[i]),
                        None => (0..n).for_each(|i| r[bm.ord.new_of(i)] += self.fext[i]),
                    }
                }
            }
            bl.lu.solve_padded(&mut self.wp);
            for k in 0..n {
                self.qlin_base[ord[k]] = self.wp[p + k];
            }
        } else {
            self.qlin_base.copy_from_slice(&lv.hw);
            {
                let (q, v, a) = (&self.x[..n], &self.x[n..2 * n], &self.x[2 * n..3 * n]);
                let (s, t) = self.st.split_at_mut(n);
                let (s, t) = (&mut s[..n], &mut t[..n]);
                match c.alpha {
                    None => {
                        for i in 0..n {
                            s[i] = c.a0 * q[i] + c.a2 * v[i] + c.a3 * a[i];
                            t[i] = c.a1 * q[i] + c.a4 * v[i] + c.a5 * a[i];
                        }
                    }
                    Some(al) => {
                        // M qdd_{n+1} = cm M a_{n+1} + M (ba a_n - bq qdd_n)
                        let qdd = &self.x[3 * n..4 * n];
                        for i in 0..n {
                            s[i] = al.cm * (c.a0 * q[i] + c.a2 * v[i] + c.a3 * a[i]) - al.ba * a[i]
                                + al.bq * qdd[i];
                            t[i] = c.a1 * q[i] + c.a4 * v[i] + c.a5 * a[i];
                        }
                    }
                }
            }
            gemv_add(&mut self.qlin_base, &lv.md, &self.st);
            for (k, u) in asm.unbalances.iter().enumerate() {
                let (s, co) = (phi + u.phase).sin_cos();
                let fx = u.me * (w * w * co + dw * s);
                let fy = u.me * (w * w * s - dw * co);
                gemv_add(
                    &mut self.qlin_base,
                    &lv.hu[2 * k * n..(2 * k + 2) * n],
                    &[fx, fy],
                );
            }
            if let Some(ext) = self.external.as_mut() {
                self.fext.fill(0.0);
                ext.add_load(t_to, phi, w, dw, &mut self.fext);
                match &self.ext_rows {
                    Some(rows) => {
                        for (fk, &r) in self.fext_rows.iter_mut().zip(rows) {
                            *fk = self.fext[r];
                        }
                        gemv_add(&mut self.qlin_base, &lv.kinv, &self.fext_rows);
                    }
                    None => gemv_add_sparse(&mut self.qlin_base, &lv.kinv, &self.fext),
                }
            }
        }
        // v_{n+1} = a1 q_{n+1} + vc on the bearing DOFs (relative to a support)
        for (k, &d) in self.bd.iter().enumerate() {
            let x = &self.x;
            let rel = |o: usize| x[o + d] - self.bs[k].map_or(0.0, |s| x[o + s]);
            self.vc[k] = -c.a1 * rel(0) - c.a4 * rel(n) - c.a5 * rel(2 * n);
        }

        // the speed enters only through G
        let delta = if self.g_is_zero { 0.0 } else { w - lv.speed };
        let mut evals = 0;
        if delta == 0.0 {
            evals += newton(self, set, lvl, w, false, false)?;
            let lv = self.levels.get(set, lvl).expect("level built");
            self.x_new[..n].copy_from_slice(&self.qlin_base);
            gemv_add(&mut self.x_new[..n], &lv.z, &self.fb_new);
        } else {
            // The term -(w - speed_f) G v_{n+1}, iterated (see the module docs); start from the
            // velocity extrapolated with a_n.
            for i in 0..n {
                self.vtmp[i] = self.x[n + i] + dt * self.x[2 * n + i];
            }
            apply_y(
                lv,
                self.band.as_ref(),
                &self.vtmp,
                &mut self.sp,
                &mut self.wp,
                &mut self.corr,
            );
            self.corr.iter_mut().for_each(|x| *x *= -delta);
            let mut converged = false;
            let mut change = f64::INFINITY;
            for pass in 0..self.opts.max_speed_passes {
                for i in 0..n {
                    self.qlin[i] = self.qlin_base[i] + self.corr[i];
                }
                evals += newton(self, set, lvl, w, true, pass > 0)?;
                let lv = self.levels.get(set, lvl).expect("level built");
                self.x_new[..n].copy_from_slice(&self.qlin);
                gemv_add(&mut self.x_new[..n], &lv.z, &self.fb_new);
                for i in 0..n {
                    self.vtmp[i] = c.a1 * (self.x_new[i] - self.x[i])
                        - c.a4 * self.x[n + i]
                        - c.a5 * self.x[2 * n + i];
                }
                // corr_new - corr = -delta Y v_new - corr, computed in qlin (free now)
                self.qlin.copy_from_slice(&self.corr);
                apply_y(
                    lv,
                    self.band.as_ref(),
                    &self.vtmp,
                    &mut self.sp,
                    &mut self.wp,
                    &mut self.corr,
                );
                change = 0.0;
                for i in 0..n {
                    self.corr[i] *= -delta;
                    change = f64::max(change, (self.corr[i] - self.qlin[i]).abs());
                }
                if pass > 0 {
                    self.stats.speed_passes += 1;
                }
                if change <= self.speed_tol {
                    converged = true;
                    break;
                }
                for (k, &d) in self.bd.iter().enumerate() {
                    self.qb[k] += self.corr[d]
                        - self.qlin[d]
                        - self.bs[k].map_or(0.0, |s| self.corr[s] - self.qlin[s]);
                }
            }
            if !converged {
                return Err(Fail::SpeedPasses { change });
            }
        }

        // velocity and acceleration updates, checks
        let mut qmax = 0.0f64;
        let mut bad = false;
        {
            let (q0s, v0s, a0s) = (&self.x[..n], &self.x[n..2 * n], &self.x[2 * n..3 * n]);
            let (q1s, rest) = self.x_new.split_at_mut(n);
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
                let qdd0s = &self.x[3 * n..4 * n];
                for i in 0..n {
                    let qdd1 = al.cm * a1s[i] + al.ba * a0s[i] - al.bq * qdd0s[i];
                    qdd1s[i] = qdd1;
                    bad |= !qdd1.is_finite();
                }
            }
        }
        if bad || !qmax.is_finite() {
            return Err(Fail::NonFinite);
        }
        if qmax > self.opts.divergence_limit {
            return Err(Fail::Diverged { max: qmax });
        }
        Ok(evals)
    }

    /// Turn a failure into the structured error.
    fn step_error(&self, fail: Fail, time: f64) -> StepError {
        let name = |i: usize| self.asm.bearings[i].law.name();
        let at = |i: usize, state: JournalState| BearingFailure {
            index: i,
            name: name(i),
            state,
            eccentricity_ratio: state.x.hypot(state.y) / self.clearance[i],
        };
        let (kind, bearing, reason) = match fail {
            Fail::NotConverged { bearing, increment, residual, state, limited } => {
                let what = if limited {
                    format!("the journal reaches the bearing wall (contact) in {}", name(bearing))
                } else {
                    format!("worst bearing {}", name(bearing))
                };
                let reason = format!(
                    "Newton iteration did not converge in {} iterations after {} step halvings: {what}, |increment| = {increment:e} m, |residual| = {residual:e} m, {}",
                    self.opts.max_iter,
                    self.opts.max_halvings,
                    fmt_state(&state, self.clearance[bearing])
                );
                let kind = if limited { StepErrorKind::Contact } else { StepErrorKind::NonConvergence };
                (kind, Some(at(bearing, state)), reason)
            }
            Fail::Bearing { bearing, error, state } => {
                let kind = if matches!(error, Error::Contact { .. }) { StepErrorKind::Contact } else { StepErrorKind::InvalidState };
                let reason = format!(
                    "{} failed after {} step halvings: {error}; {}",
                    name(bearing),
                    self.opts.max_halvings,
                    fmt_state(&state, self.clearance[bearing])
                );
                (kind, Some(at(bearing, state)), reason)
            }
            Fail::SpeedPasses { change } => (
                StepErrorKind::SpeedCorrection,
                None,
                format!("the speed-change correction did not converge (last change {change:e} m); use Refactorization::EveryChange"),
            ),
            Fail::NonFinite => (StepErrorKind::NonFinite, None, "the state became non-finite (NaN or infinite)".into()),
            Fail::Diverged { max } => (
                StepErrorKind::Divergence,
                None,
                format!("the response diverged: max |q| = {max:e} > divergence_limit = {:e}", self.opts.divergence_limit),
            ),
            Fail::Singular { dt, speed } => (
                StepErrorKind::Singular,
                None,
                format!("the effective matrix is singular at dt = {dt:e} s, speed = {speed} rad/s"),
            ),
        };
        StepError {
            time,
            kind,
            bearing,
            reason,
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

pub(super) fn fmt_state(s: &JournalState, clearance: f64) -> String {
    let e = s.x.hypot(s.y);
    format!(
        "journal state x = {:e} m, y = {:e} m, vx = {:e} m/s, vy = {:e} m/s, eccentricity ratio = {:.6}",
        s.x,
        s.y,
        s.vx,
        s.vy,
        e / clearance
    )
}
