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

use super::banded::BandModel;
use super::current::CurrentSchedule;
use super::error::{BearingFailure, StepError, StepErrorKind};
use super::fail::Fail;
use super::level::{same_dt, LevelCache};
use super::load::ExternalLoad;
use super::operators::Operators;
use super::options::{NewmarkOptions, DENSE_MAX_DOF};
use super::profile::{RunClock, SpeedProfile};
use super::response::{InitialState, State, Stats};
use super::scheme::Scheme;
use super::settings::Settings;
use super::state::{StepState, SubstepRecord};
use super::step::Substep;
use super::workspace::{NewtonWork, Workspace};
use crate::bearing::batch::{Batches, BearingBatch};
use crate::bearing::{Bearing, JournalState, Operating};
use crate::error::{Error, FailureKind, Result, SimulationFailure};
use crate::fe::assemble::Assembled;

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

/// Newmark-Newton stepper for one assembled rotor (see the module docs of [`super`]): the
/// options and per-bearing settings, the operators, the state, the workspace and the bearings
/// in batches, each its own struct.
pub struct Stepper<'a> {
    pub(super) asm: &'a Assembled,
    pub(super) cfg: Settings,
    pub(super) ops: Operators,
    pub(super) state: StepState,
    pub(super) work: Workspace,
    /// the nonlinear bearings by how the Newton iteration evaluates them
    pub(super) batches: Batches<'a>,
    pub(super) external: Option<Box<dyn ExternalLoad + 'a>>,
    /// the DOFs the external load declares (`None`: any)
    pub(super) ext_rows: Option<Vec<usize>>,
    /// (bearing, schedule) of the bearings with a current schedule
    pub(super) schedules: Vec<(usize, CurrentSchedule)>,
    /// the speed profile varies: levels keep K_hat^-1 G for the speed-difference passes
    pub(super) varying: bool,
    pub(super) clock: RunClock,
    /// the step size of [`Stepper::step`], s (NaN until set)
    pub(super) dt: f64,
    pub(super) stats: Stats,
    /// keep what the tangent of the last step needs (see [`super::tangent`])
    pub(super) tracking: bool,
    pub(super) records: Vec<SubstepRecord>,
    pub(super) n_records: usize,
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
        let mut walls = Vec::new();
        let contacts = (asm.bearings.iter().enumerate())
            .filter_map(|(i, b)| b.law.has_contact().then_some(i))
            .collect();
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
            // the wall the iterates stay inside (the clearance of a film)
            walls.push(b.law.wall());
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
        let laws: Vec<&dyn Bearing> = asm.bearings.iter().map(|b| &*b.law).collect();
        let batches = Batches::builtin(&laws, opts.batch_bearings);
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
            ops: Operators {
                scheme,
                g_is_zero,
                levels: LevelCache::new(opts.max_halvings as usize + 1),
                band,
                m_lu,
            },
            state: StepState::new(nx, nb, cur),
            work: Workspace::new(n, pad, wpad, NewtonWork::new(nb, batches.width())),
            cfg: Settings {
                opts,
                n,
                bd,
                bs,
                tol,
                clearance,
                wall: walls,
                contacts,
                speed_tol,
            },
            batches,
            external: None,
            ext_rows: None,
            schedules,
            varying: false,
            clock: SpeedProfile::Constant(0.0).evaluator().started(0.0, 0.0),
            dt: f64::NAN,
            stats: Stats::default(),
            tracking: false,
            records: Vec::new(),
            n_records: 0,
        })
    }

    /// Evaluate the members of `batch` (bearings evaluated one by one so far: a kind without
    /// a built-in batch) together through it at every Newton iteration.
    pub fn with_bearing_batch(mut self, batch: Box<dyn BearingBatch + 'a>) -> Result<Self> {
        self.batches.add(batch)?;
        self.work.newton.fit_batches(self.batches.width());
        Ok(self)
    }

    /// Set the coil currents of the bearings with a schedule for time `t` (s) at speed `w`.
    #[inline]
    pub(super) fn set_currents(&mut self, t: f64, w: f64) {
        for (i, s) in &self.schedules {
            self.state.cur[*i] = s.current(t, w);
        }
    }

    /// The coil current of every nonlinear bearing at the current state, A.
    pub fn currents(&self) -> &[f64] {
        &self.state.cur
    }

    /// Add a time-dependent load (called once per step and substep at the new time).
    ///
    /// Panics if the load declares a DOF out of range.
    pub fn with_external_load(mut self, load: impl ExternalLoad + 'a) -> Self {
        let n = self.cfg.n;
        self.ext_rows = load.rows().map(|mut rows| {
            rows.sort_unstable();
            rows.dedup();
            assert!(
                rows.iter().all(|&r| r < n),
                "external load rows out of range 0..{n}"
            );
            rows
        });
        self.work.fext_rows = vec![0.0; self.ext_rows.as_ref().map_or(0, |r| r.len())];
        self.external = Some(Box::new(load));
        // the K_hat^-1 columns for the load are part of the factorization
        self.ops.levels.clear();
        self
    }

    pub fn options(&self) -> &NewmarkOptions {
        &self.cfg.opts
    }

    /// The model.
    pub fn model(&self) -> &'a Assembled {
        self.asm
    }

    /// The scheme's parameters (Newmark average acceleration or generalized alpha).
    pub fn scheme(&self) -> Scheme {
        self.ops.scheme
    }

    /// Start a new integration: the speed `profile` (its time counts from the initial state's
    /// time), the initial state (the acceleration follows from the equation of motion) and the
    /// step size `dt` (s) of [`Stepper::step`]. Factorizations are kept from earlier runs.
    pub fn start(&mut self, profile: &SpeedProfile, initial: &InitialState, dt: f64) -> Result<()> {
        let (t0, phi0) = initial.checked_start()?;
        profile.validate()?;
        self.set_dt(dt)?;
        let n = self.cfg.n;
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
        self.ops.levels.clear();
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
        let n = self.cfg.n;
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
        self.state.x[..n].copy_from_slice(q);
        self.state.x[n..2 * n].copy_from_slice(v);
        self.state.t = t;
        self.state.phi = phi;
        self.state.prev_dt = f64::NAN;
        self.n_records = 0;
        self.initial_acceleration()?;
        let nx = self.state.x.len();
        if nx == 4 * n {
            self.state.x.copy_within(2 * n..3 * n, 3 * n);
        }
        Ok(())
    }

    /// The full state: time, shaft angle, q, v and the (physical) acceleration.
    pub fn state(&self) -> State {
        let n = self.cfg.n;
        let a = if self.state.x.len() == 4 * n {
            &self.state.x[3 * n..]
        } else {
            &self.state.x[2 * n..3 * n]
        };
        State {
            time: self.state.t,
            phi: self.state.phi,
            q: self.state.x[..n].to_vec(),
            v: self.state.x[n..2 * n].to_vec(),
            a: a.to_vec(),
        }
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Shaft angle, rad.
    pub fn phi(&self) -> f64 {
        self.state.phi
    }

    /// Speed at the current time, rad/s.
    pub fn speed(&self) -> f64 {
        self.clock.eval(self.state.t).1
    }

    /// Displacements (m, rad).
    pub fn q(&self) -> &[f64] {
        &self.state.x[..self.cfg.n]
    }

    /// Velocities (m/s, rad/s).
    pub fn v(&self) -> &[f64] {
        &self.state.x[self.cfg.n..2 * self.cfg.n]
    }

    /// The nonlinear bearing forces on the journals at the current state (Fx, Fy per bearing,
    /// N).
    pub fn bearing_forces(&self) -> &[f64] {
        &self.state.fb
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
        self.step_sized(self.state.t + self.dt, self.dt)
    }

    /// One step from the current time to `t_to` (s, > the current time), with local halving as
    /// [`Stepper::step`]. A size within 1e-9 of [`Stepper::dt`] (the rounding of a time grid
    /// `t0 + k dt`) uses the factorization of `dt`.
    pub fn step_to(&mut self, t_to: f64) -> std::result::Result<StepInfo, StepError> {
        let h = t_to - self.state.t;
        let h = if same_dt(h, self.dt) { self.dt } else { h };
        self.step_sized(t_to, h)
    }

    /// One step to `t_to` (s) with the factorization for the nominal size `h` (s), which
    /// `t_to - t` must equal up to rounding: a time grid with exact step sizes (e.g. T / N for a
    /// period T that changes by 1e-12 between calls).
    pub fn step_sized(&mut self, t_to: f64, h: f64) -> std::result::Result<StepInfo, StepError> {
        let (t_from, before) = (self.state.t, self.stats);
        self.advance_to(t_to, h)?;
        Ok(StepInfo {
            time: self.state.t,
            dt: t_to - t_from,
            substeps: self.stats.steps - before.steps,
            evaluations: self.stats.newton_evaluations - before.newton_evaluations,
        })
    }

    /// [`Stepper::step_sized`] without the step's summary (the run loops' path).
    #[inline]
    pub(crate) fn advance_to(&mut self, t_to: f64, h: f64) -> std::result::Result<(), StepError> {
        let t_from = self.state.t;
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
        let set = self.ops.levels.select(h);
        match self.advance(Substep {
            set,
            lvl: 0,
            t_from,
            t_to,
            h,
        }) {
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
        let n = self.cfg.n;
        let asm = self.asm;
        let (phi, w, dw) = self.clock.eval(self.state.t);
        self.set_currents(self.state.t, w);
        let mut rhs = asm.gravity.clone();
        for u in &asm.unbalances {
            let (s, c) = (phi + u.phase).sin_cos();
            rhs[u.dof_x] += u.me * (w * w * c + dw * s);
            rhs[u.dof_y] += u.me * (w * w * s - dw * c);
        }
        if let Some(ext) = self.external.as_mut() {
            self.work.fext.fill(0.0);
            ext.add_load(self.state.t, phi, w, dw, &mut self.work.fext);
            for i in 0..n {
                rhs[i] += self.work.fext[i];
            }
        }
        for (i, b) in asm.bearings.iter().enumerate() {
            let s = b.relative(&self.state.x[..n], &self.state.x[n..2 * n]);
            let f = b
                .law
                .force_at(
                    &s,
                    Operating {
                        speed: w,
                        current: self.state.cur[i],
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
                        fmt_state(&s, self.cfg.clearance[i])
                    );
                    let f = SimulationFailure {
                        kind,
                        ..SimulationFailure::other(self.state.t, reason)
                    };
                    Error::from(f.at_bearing(
                        i,
                        b.law.name(),
                        [s.x, s.y, s.vx, s.vy],
                        self.cfg.clearance[i],
                    ))
                })?;
            self.state.fb[2 * i] = f[0];
            self.state.fb[2 * i + 1] = f[1];
            for (k, (d, sign)) in b.dofs().into_iter().enumerate() {
                rhs[d] += sign * f[k % 2];
            }
        }
        let (q, v) = self.state.x[..2 * n].split_at(n);
        asm.k.mul_add(&mut rhs, -1.0, q);
        asm.c.mul_add(&mut rhs, -1.0, v);
        if w != 0.0 {
            asm.g.mul_add(&mut rhs, -w, v);
        }
        // non-finite loads (an unbalance force at an absurd speed, an initial state far out)
        // say more than the acceleration they give
        if let Some(i) = rhs.iter().position(|r| !r.is_finite()) {
            let reason = format!("the loads at the start are not finite (DOF {i}, speed {w:e} rad/s): is the speed, the unbalance or the initial state far too large?");
            return Err(SimulationFailure::other(self.state.t, reason).into());
        }
        self.solve_mass(&mut rhs);
        for i in 0..n {
            let a = rhs[i];
            if !a.is_finite() {
                return Err(SimulationFailure::other(
                    self.state.t,
                    "initial acceleration is not finite: is M singular?",
                )
                .into());
            }
            self.state.x[2 * n + i] = a;
        }
        Ok(())
    }

    /// Solve M x = r in place (original numbering).
    pub(super) fn solve_mass(&self, r: &mut [f64]) {
        self.ops.solve_mass(r)
    }

    /// The K_hat^-1 columns kept for the external load.
    pub(super) fn ext_cols(&self) -> Vec<usize> {
        match (&self.external, &self.ext_rows) {
            (None, _) => vec![],
            (Some(_), Some(rows)) => rows.clone(),
            (Some(_), None) => (0..self.cfg.n).collect(),
        }
    }

    /// Turn a failure into the structured error.
    fn step_error(&self, fail: Fail, time: f64) -> StepError {
        let name = |i: usize| self.asm.bearings[i].law.name();
        let at = |i: usize, state: JournalState| BearingFailure {
            index: i,
            name: name(i),
            state,
            eccentricity_ratio: state.x.hypot(state.y) / self.cfg.clearance[i],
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
                    self.cfg.opts.max_iter,
                    self.cfg.opts.max_halvings,
                    fmt_state(&state, self.cfg.clearance[bearing])
                );
                let kind = if limited { StepErrorKind::Contact } else { StepErrorKind::NonConvergence };
                (kind, Some(at(bearing, state)), reason)
            }
            Fail::Bearing { bearing, error, state } => {
                let kind = if matches!(error, Error::Contact { .. }) { StepErrorKind::Contact } else { StepErrorKind::InvalidState };
                let reason = format!(
                    "{} failed after {} step halvings: {error}; {}",
                    name(bearing),
                    self.cfg.opts.max_halvings,
                    fmt_state(&state, self.cfg.clearance[bearing])
                );
                (kind, Some(at(bearing, state)), reason)
            }
            Fail::SpeedPasses { change } => (
                StepErrorKind::SpeedCorrection,
                None,
                format!("the speed-change correction did not converge (last change {change:e} m); use Refactorization::EveryChange"),
            ),
            Fail::ContactOnset { bearing, state } => {
                let reason = format!(
                    "the onset of contact in {} is not resolved after {} step halvings; {}",
                    name(bearing),
                    self.cfg.opts.max_halvings,
                    fmt_state(&state, self.cfg.clearance[bearing])
                );
                (StepErrorKind::Contact, Some(at(bearing, state)), reason)
            }
            Fail::NonFinite => (StepErrorKind::NonFinite, None, "the state became non-finite (NaN or infinite)".into()),
            Fail::Diverged { max } => (
                StepErrorKind::Divergence,
                None,
                format!("the response diverged: max |q| = {max:e} > divergence_limit = {:e}", self.cfg.opts.divergence_limit),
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
