//! The recorded run, a user of the [`Stepper`]: fixed steps from an initial state to an end
//! time (the last step shortened to end exactly there), recording, a progress callback by wall
//! time, and the one-call entry points with the coupling misalignment loads wired in.

use std::time::Instant;

use super::load::ExternalLoad;
use super::options::NewmarkOptions;
use super::profile::SpeedProfile;
use super::response::{InitialState, Outcome, Response};
use super::stepper::Stepper;
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::misalignment::{CouplingLoadTable, SinCosRecurrence};

/// Newmark-Newton integrator for one assembled rotor: runs of fixed steps, recorded.
pub struct Simulator<'a> {
    stepper: Stepper<'a>,
}

impl<'a> Simulator<'a> {
    /// Prepare an integrator for `asm` (options and dimensions are checked here).
    pub fn new(asm: &'a Assembled, opts: NewmarkOptions) -> crate::Result<Self> {
        Ok(Simulator {
            stepper: Stepper::new(asm, opts)?,
        })
    }

    /// Add a time-dependent load (called once per step and substep at the new time).
    ///
    /// Panics if the load declares a DOF out of range.
    pub fn with_external_load(self, load: impl ExternalLoad + 'a) -> Self {
        Simulator {
            stepper: self.stepper.with_external_load(load),
        }
    }

    pub fn options(&self) -> &NewmarkOptions {
        self.stepper.options()
    }

    /// The stepper (its state is the end of the last run).
    pub fn stepper(&mut self) -> &mut Stepper<'a> {
        &mut self.stepper
    }

    pub fn into_stepper(self) -> Stepper<'a> {
        self.stepper
    }

    /// Integrate from the initial state to `t_end` (s) with step `dt` (s).
    pub fn run(
        &mut self,
        profile: &SpeedProfile,
        t_end: f64,
        dt: f64,
        initial: &InitialState,
    ) -> Outcome {
        self.run_with_callback(profile, t_end, dt, initial, &mut |_| true)
    }

    /// As [`Simulator::run`], calling `callback(t)` when `callback_interval` seconds of wall
    /// time have passed since the last call (and every `callback_every` steps if nonzero);
    /// returning false stops the run with [`Error::Interrupted`] (the response so far is kept).
    ///
    /// The steps end at `t0 + k dt`; the last one is shortened to end exactly at `t_end` (one
    /// more factorization) unless `(t_end - t0) / dt` is an integer to 1e-9.
    pub fn run_with_callback(
        &mut self,
        profile: &SpeedProfile,
        t_end: f64,
        dt: f64,
        initial: &InitialState,
        callback: &mut dyn FnMut(f64) -> bool,
    ) -> Outcome {
        let st = &mut self.stepper;
        st.reset_stats();
        let n = st.cfg.n;
        let rec = st.cfg.opts.record.clone();
        let rec_dofs: Vec<usize> = rec.dofs.clone().unwrap_or_else(|| (0..n).collect());
        let mut resp = Response {
            dofs: rec_dofs,
            ..Default::default()
        };
        let t0 = initial.start().0;
        let (n_steps, whole) = match step_count(profile, initial, t_end, dt, st.cfg.opts.max_steps)
        {
            Ok(counted) => counted,
            Err(e) => return outcome(st, resp, Some(e)),
        };
        let dec = rec.decimation;
        let n_samples = n_steps / dec + 1;
        let m = resp.dofs.len();
        let per_sample = 3
            + m * (1 + rec.velocities as usize)
            + if rec.bearing_forces {
                st.cfg.bd.len()
            } else {
                0
            };
        let max_values = st.cfg.opts.max_record_values;
        if (n_samples as f64) * (per_sample as f64) > max_values as f64 {
            return outcome(
                st,
                resp,
                Some(Error::invalid(
                    "record",
                    format!("{n_samples} samples x {per_sample} values"),
                    format!(
                        "exceeds max_record_values = {max_values}: record fewer DOFs or decimate"
                    ),
                )),
            );
        }
        if let Err(e) = st.start(profile, initial, dt) {
            return outcome(st, resp, Some(e));
        }
        resp.time.reserve_exact(n_samples);
        resp.speed.reserve_exact(n_samples);
        resp.phi.reserve_exact(n_samples);
        resp.q.reserve_exact(n_samples * m);
        if rec.velocities {
            resp.v.reserve_exact(n_samples * m);
        }
        if rec.bearing_forces {
            resp.bearing_forces
                .reserve_exact(n_samples * st.state.fb.len());
        }
        record(st, &mut resp, rec.velocities, rec.bearing_forces);

        let mut timer =
            CallbackTimer::new(st.cfg.opts.callback_interval, st.cfg.opts.callback_every);
        let mut error = None;
        for step in 1..=n_steps {
            let (t_to, h) = if step == n_steps && !whole {
                (t_end, t_end - st.state.t)
            } else {
                (t0 + step as f64 * dt, dt)
            };
            if let Err(e) = st.advance_to(t_to, h) {
                error = Some(e.into());
                break;
            }
            if step % dec == 0 {
                record(st, &mut resp, rec.velocities, rec.bearing_forces);
            }
            if timer.due(step) && !callback(t_to) {
                error = Some(Error::Interrupted { time: t_to });
                break;
            }
        }
        outcome(st, resp, error)
    }
}

/// The number of steps of a run from the `initial` state to `t_end` with step `dt`, and whether
/// `(t_end - t0) / dt` is an integer to 1e-9 (else the last step is shortened), after checking
/// the start, the profile and the times.
fn step_count(
    profile: &SpeedProfile,
    initial: &InitialState,
    t_end: f64,
    dt: f64,
    max_steps: usize,
) -> Result<(usize, bool)> {
    let (t0, _) = initial.checked_start()?;
    profile.validate()?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::invalid("dt", dt, "must be finite and > 0"));
    }
    if !(t_end.is_finite() && t_end > t0) {
        return Err(Error::invalid(
            "t_end",
            t_end,
            format!("must be finite and > the initial time {t0}"),
        ));
    }
    let ratio = (t_end - t0) / dt;
    let whole = (ratio - ratio.round()).abs() <= 1e-9 * ratio.max(1.0);
    let steps_f = if whole { ratio.round() } else { ratio.ceil() }.max(1.0);
    if steps_f > max_steps as f64 {
        return Err(Error::invalid(
            "t_end",
            t_end,
            format!("(t_end - t0) / dt = {steps_f:e} steps exceeds max_steps = {max_steps}"),
        ));
    }
    Ok((steps_f as usize, whole))
}

fn outcome(st: &Stepper<'_>, mut response: Response, error: Option<Error>) -> Outcome {
    response.final_state = st.state();
    Outcome {
        response,
        stats: st.stats(),
        error,
    }
}

fn record(st: &Stepper<'_>, resp: &mut Response, velocities: bool, forces: bool) {
    let (phi, w, _) = st.clock.eval(st.state.t);
    resp.time.push(st.state.t);
    resp.speed.push(w);
    resp.phi.push(phi);
    let (q, v) = (st.q(), st.v());
    resp.q.extend(resp.dofs.iter().map(|&d| q[d]));
    if velocities {
        resp.v.extend(resp.dofs.iter().map(|&d| v[d]));
    }
    if forces {
        resp.bearing_forces.extend_from_slice(&st.state.fb);
    }
}

/// When to call the progress callback: every `interval` seconds of wall time (the clock is read
/// about four times per interval, at a stride in steps adapted to the measured step time, so it
/// costs nothing for fast steps and reacts within the interval for slow ones), and every
/// `every` steps if nonzero.
pub(crate) struct CallbackTimer {
    interval: f64,
    every: usize,
    last_call: Instant,
    last_check: Instant,
    stride: usize,
    since_check: usize,
}

impl CallbackTimer {
    pub(crate) fn new(interval: f64, every: usize) -> Self {
        let now = Instant::now();
        CallbackTimer {
            interval,
            every,
            last_call: now,
            last_check: now,
            stride: 1,
            since_check: 0,
        }
    }

    #[inline]
    pub(crate) fn due(&mut self, step: usize) -> bool {
        let mut due = self.every > 0 && step.is_multiple_of(self.every);
        if self.interval.is_finite() {
            self.since_check += 1;
            if self.since_check >= self.stride {
                let now = Instant::now();
                let per_step = (now - self.last_check).as_secs_f64() / self.since_check as f64;
                self.last_check = now;
                self.since_check = 0;
                self.stride = if per_step > 0.0 {
                    (0.25 * self.interval / per_step).clamp(1.0, 1e6) as usize
                } else {
                    1024
                };
                due |= (now - self.last_call).as_secs_f64() >= self.interval;
            }
        }
        if due {
            self.last_call = Instant::now();
        }
        due
    }
}

/// True when some coupling has a nonzero offset (only then is a per-step load needed).
pub fn has_misalignment(asm: &Assembled) -> bool {
    asm.couplings
        .iter()
        .any(|c| c.coupling.radial_offset != 0.0 || c.coupling.angular_offset != 0.0)
}

/// The coupling misalignment loads of a model as an [`ExternalLoad`], nonzero only on the rows of
/// the couplings' flange elements (the values of [`crate::misalignment::coupling_loads`] to
/// rounding; sin and cos of the shaft angle by [`SinCosRecurrence`] while it advances steadily).
#[derive(Debug, Clone)]
pub struct CouplingLoads {
    table: CouplingLoadTable,
    angle: SinCosRecurrence,
}

impl CouplingLoads {
    pub fn new(asm: &Assembled) -> Self {
        CouplingLoads {
            table: CouplingLoadTable::new(asm),
            angle: SinCosRecurrence::default(),
        }
    }
}

impl ExternalLoad for CouplingLoads {
    fn add_load(&mut self, _t: f64, phi: f64, speed: f64, accel: f64, f: &mut [f64]) {
        let sc = self.angle.sin_cos(phi);
        self.table.add_sin_cos(sc, speed, accel, f)
    }

    fn rows(&self) -> Option<Vec<usize>> {
        Some(self.table.rows())
    }

    /// Exact: the load is a first harmonic of the shaft angle (so d/dphi f(phi) = f(phi + pi/2))
    /// and a quadratic in the speed (so the central difference is exact); it does not depend on
    /// the time itself.
    fn add_derivative(
        &mut self,
        _t: f64,
        phi: f64,
        speed: f64,
        accel: f64,
        dir: [f64; 3],
        out: &mut [f64],
    ) {
        if dir[1] != 0.0 {
            let mut f = vec![0.0; out.len()];
            self.table
                .add(phi + std::f64::consts::FRAC_PI_2, speed, accel, &mut f);
            for (o, fi) in out.iter_mut().zip(&f) {
                *o += dir[1] * fi;
            }
        }
        if dir[2] != 0.0 {
            let h = speed.abs().max(1.0);
            let (mut fp, mut fm) = (vec![0.0; out.len()], vec![0.0; out.len()]);
            self.table.add(phi, speed + h, accel, &mut fp);
            self.table.add(phi, speed - h, accel, &mut fm);
            for ((o, p), m) in out.iter_mut().zip(&fp).zip(&fm) {
                *o += dir[2] * (p - m) / (2.0 * h);
            }
        }
    }
}

/// A simulator for `asm` with every load of the model: gravity, unbalance and (when present) the
/// rigid-coupling misalignment.
pub fn simulator(asm: &Assembled, opts: NewmarkOptions) -> crate::Result<Simulator<'_>> {
    Ok(Simulator {
        stepper: stepper_for(asm, opts)?,
    })
}

/// A [`Stepper`] for `asm` with every load of the model (as [`simulator`]), not started.
pub fn stepper_for(asm: &Assembled, opts: NewmarkOptions) -> crate::Result<Stepper<'_>> {
    let st = Stepper::new(asm, opts)?;
    Ok(if has_misalignment(asm) {
        st.with_external_load(CouplingLoads::new(asm))
    } else {
        st
    })
}

/// A [`Stepper`] for `asm` with every load of the model, started from `initial` under `profile`
/// with step `dt` (s).
pub fn stepper<'a>(
    asm: &'a Assembled,
    opts: NewmarkOptions,
    profile: &SpeedProfile,
    initial: &InitialState,
    dt: f64,
) -> crate::Result<Stepper<'a>> {
    let mut st = stepper_for(asm, opts)?;
    st.start(profile, initial, dt)?;
    Ok(st)
}

/// Integrate `asm` from `initial` to `t_end` with step `dt` under the speed `profile`.
pub fn simulate(
    asm: &Assembled,
    profile: &SpeedProfile,
    t_end: f64,
    dt: f64,
    initial: &InitialState,
    opts: NewmarkOptions,
    callback: &mut dyn FnMut(f64) -> bool,
) -> Outcome {
    match simulator(asm, opts) {
        Ok(mut sim) => sim.run_with_callback(profile, t_end, dt, initial, callback),
        Err(e) => Outcome {
            response: Default::default(),
            stats: Default::default(),
            error: Some(e),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RotorSpec;

    fn spec() -> RotorSpec {
        RotorSpec::from_json(
            r#"{"shafts": [
                {"elements": [{"length": 0.2, "outer_diameter": 0.02, "material": {"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}},
                              {"length": 0.1, "outer_diameter": 0.02, "material": {"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}}]},
                {"elements": [{"length": 0.1, "outer_diameter": 0.03, "material": {"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}},
                              {"length": 0.2, "outer_diameter": 0.02, "material": {"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}}]}],
               "couplings": [{"mass": 0.3, "polar_inertia": 1e-4, "diametral_inertia": 5e-5, "radial_offset": 2e-6, "radial_phase": 0.3,
                              "angular_offset": 1e-4, "angular_phase": -0.7}],
               "damping_beta": 1e-4}"#,
        )
        .unwrap()
    }

    #[test]
    fn coupling_load_table_matches_coupling_loads() {
        for model in [
            crate::model::MisalignmentModel::Constraint,
            crate::model::MisalignmentModel::StiffnessOnly,
        ] {
            let mut spec = spec();
            spec.misalignment_model = model;
            let asm = crate::fe::assemble(&spec).unwrap();
            let mut load = CouplingLoads::new(&asm);
            let rows = load.rows().unwrap();
            for (phi, w, acc) in [(0.0, 0.0, 0.0), (0.9, 300.0, 50.0), (-4.2, 1234.5, -7.0)] {
                let mut want = vec![0.0; asm.n_dof];
                crate::misalignment::coupling_loads(&asm, phi, w, acc, &mut want);
                let mut got = vec![0.0; asm.n_dof];
                load.add_load(0.0, phi, w, acc, &mut got);
                let scale = want.iter().fold(0.0f64, |m, f| m.max(f.abs()));
                assert!(
                    got.iter()
                        .zip(&want)
                        .all(|(g, f)| (g - f).abs() <= 1e-14 * scale),
                    "{got:?} vs {want:?}"
                );
                assert!(want
                    .iter()
                    .enumerate()
                    .all(|(i, f)| *f == 0.0 || rows.contains(&i)));
                assert!(want.iter().any(|f| *f != 0.0));
            }
        }
    }

    #[test]
    fn coupling_load_derivative_is_exact() {
        // against a Richardson-extrapolated central difference of the load itself
        let asm = crate::fe::assemble(&spec()).unwrap();
        let mut load = CouplingLoads::new(&asm);
        let n = asm.n_dof;
        for (phi, w, acc) in [(0.4, 300.0f64, 0.0), (2.0, 57.0, 12.0)] {
            for dir in [[0.0f64, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.7, -2.0]] {
                // reference steps: 1e-3 rad of shaft angle or 1e-3 of the speed
                let h = 1e-3 / dir[1].abs().max(dir[2].abs() / w);
                let mut got = vec![0.0; n];
                load.add_derivative(0.0, phi, w, acc, dir, &mut got);
                let f = |s: f64, load: &mut CouplingLoads| {
                    let mut v = vec![0.0; n];
                    load.add_load(s * dir[0], phi + s * dir[1], w + s * dir[2], acc, &mut v);
                    v
                };
                let cd = |h: f64, load: &mut CouplingLoads| -> Vec<f64> {
                    let (p, m) = (f(h, load), f(-h, load));
                    p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
                };
                let (d1, d2) = (cd(h, &mut load), cd(0.5 * h, &mut load));
                let want: Vec<f64> = d1
                    .iter()
                    .zip(&d2)
                    .map(|(a, b)| (4.0 * b - a) / 3.0)
                    .collect();
                let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let err = got
                    .iter()
                    .zip(&want)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(
                    scale > 0.0 && err < 1e-9 * scale,
                    "{dir:?}: {err:e} vs {scale:e}"
                );
                // the trait's default central difference agrees too
                let mut dflt = vec![0.0; n];
                let mut plain = |t: f64, p: f64, s: f64, a: f64, out: &mut [f64]| {
                    load.add_load(t, p, s, a, out)
                };
                ExternalLoad::add_derivative(&mut plain, 0.0, phi, w, acc, dir, &mut dflt);
                let err = dflt
                    .iter()
                    .zip(&want)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(err < 1e-8 * scale, "default {dir:?}: {err:e} vs {scale:e}");
            }
        }
    }
}
