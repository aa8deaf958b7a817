//! The period map of a rotor at constant speed: N steps of size T/N of the integrator, from the
//! state x(0) at time t0 and shaft angle phi0 to x(T), with its monodromy matrix and parameter
//! derivatives.
//!
//! The state `x` is the integrator's map state ([`Stepper::map_state`]): `(q, v)` (2n values:
//! displacements in m or rad, then velocities in m/s or rad/s, in the model's DOF order) for
//! Newmark's average acceleration, `(q, v, a)` (3n) for the generalized-alpha scheme.

use faer::{Mat, MatRef};

use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::load::ExternalLoad;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run::{stepper_for, CallbackTimer};
use crate::integrate::{InitialState, NewmarkOptions, Parameter, Stepper};

/// A parameter of the period map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapParameter {
    /// The period T (s), the speed held: dx(T)/dT.
    Period,
    /// The speed (rad/s) at a fixed period (autonomous orbits).
    Speed,
    /// The speed with the period tied to it, T = k 2 pi / speed (forced orbits): the forcing
    /// phases at the steps stay fixed.
    ForcedSpeed,
}

/// The map's value and derivatives at one state.
#[derive(Debug, Clone)]
pub struct MapTangent {
    /// x(T).
    pub x_end: Vec<f64>,
    /// dx(T)/dx(0), dim x dim.
    pub monodromy: Mat<f64>,
    /// dx(T)/dp for every requested parameter, in order.
    pub derivatives: Vec<Vec<f64>>,
}

/// The states along one period.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// s, steps + 1 values
    pub time: Vec<f64>,
    /// shaft angle, rad
    pub phi: Vec<f64>,
    /// row-major (step, state component), (steps + 1) x dim
    pub states: Vec<f64>,
    pub dim: usize,
}

impl Trajectory {
    /// The state at step k.
    pub fn state(&self, k: usize) -> &[f64] {
        &self.states[k * self.dim..(k + 1) * self.dim]
    }

    /// Component i over the period.
    pub fn series(&self, i: usize) -> Vec<f64> {
        (0..self.time.len())
            .map(|k| self.states[k * self.dim + i])
            .collect()
    }
}

/// Upper bound of the steps per period.
pub const MAX_STEPS_PER_PERIOD: usize = 1 << 20;

/// Wall time (s) between two polls of a map's interrupt hook.
pub const INTERRUPT_INTERVAL: f64 = 0.05;

/// A hook polled between the steps of a map's evaluations (every [`INTERRUPT_INTERVAL`] s of
/// wall time): returning false interrupts them (e.g. Ctrl-C from the Python binding).
pub type Interrupt<'a> = Box<dyn FnMut() -> bool + 'a>;

/// The period map of `asm` at constant `speed` with every load of the model (gravity,
/// unbalance, coupling misalignment).
pub struct PeriodMap<'a> {
    st: Stepper<'a>,
    speed: f64,
    t0: f64,
    phi0: f64,
    steps: usize,
    /// per-DOF length scale: the smallest clearance for translations, that over the rotor
    /// length for rotations
    q_scale: Vec<f64>,
    external: bool,
    interrupt: Option<(Interrupt<'a>, CallbackTimer)>,
    /// the time at which the hook said stop: every later evaluation fails at once
    interrupted: Option<f64>,
}

impl<'a> PeriodMap<'a> {
    /// The map with `steps` steps per period, starting at t0 = 0 with the shaft at angle 0.
    pub fn new(asm: &'a Assembled, speed: f64, steps: usize, opts: NewmarkOptions) -> Result<Self> {
        if !speed.is_finite() {
            return Err(Error::invalid("speed", speed, "must be finite"));
        }
        if !(4..=MAX_STEPS_PER_PERIOD).contains(&steps) {
            return Err(Error::invalid(
                "steps_per_period",
                steps,
                format!("must be in 4..={MAX_STEPS_PER_PERIOD}"),
            ));
        }
        let reference = opts.reference_length;
        let mut st = stepper_for(asm, opts)?;
        st.start(&SpeedProfile::Constant(speed), &InitialState::Rest, 1.0)?;
        let q_scale = asm.q_scale(reference);
        Ok(PeriodMap {
            st,
            speed,
            t0: 0.0,
            phi0: 0.0,
            steps,
            q_scale,
            external: false,
            interrupt: None,
            interrupted: None,
        })
    }

    /// Add a load (e.g. a harmonic force for a test oscillator). It replaces the model's coupling
    /// misalignment loads, if any: combine both in one [`ExternalLoad`] when both are needed.
    pub fn with_external_load(mut self, load: impl ExternalLoad + 'a) -> Self {
        let opts = self.st.options().clone();
        let asm = self.st.model();
        let mut st = Stepper::new(asm, opts)
            .expect("options validated")
            .with_external_load(load);
        st.start(
            &SpeedProfile::Constant(self.speed),
            &InitialState::Rest,
            1.0,
        )
        .expect("started before");
        self.st = st;
        self.external = true;
        self
    }

    /// The model.
    pub fn model(&self) -> &'a Assembled {
        self.st.model()
    }

    /// True when a load was added with [`PeriodMap::with_external_load`].
    pub fn has_external_load(&self) -> bool {
        self.external
    }

    /// Run the map at another constant `speed` (rad/s), keeping the stepper (its work space and
    /// the factorizations, rebuilt only where they depend on the speed).
    pub fn set_speed(&mut self, speed: f64) -> Result<()> {
        if !speed.is_finite() {
            return Err(Error::invalid("speed", speed, "must be finite"));
        }
        if speed != self.speed {
            self.st
                .start(&SpeedProfile::Constant(speed), &InitialState::Rest, 1.0)?;
            // exact at the new speed also for evaluations without tangents (the refactorization
            // policy would accept a nearby speed)
            self.st.clear_factorizations();
            self.speed = speed;
        }
        Ok(())
    }

    /// Poll `hook` between steps (see [`Interrupt`]): once it returns false, this evaluation
    /// and every later one fail with [`Error::Interrupted`].
    pub fn with_interrupt(mut self, hook: impl FnMut() -> bool + 'a) -> Self {
        self.interrupt = Some((Box::new(hook), CallbackTimer::new(INTERRUPT_INTERVAL, 0)));
        self
    }

    /// The time (s) of the step at which the interrupt hook stopped the map, if it did.
    pub fn interrupted(&self) -> Option<f64> {
        self.interrupted
    }

    /// Start the period at time `t0` (s) with the shaft at angle `phi0` (rad).
    pub fn with_start(mut self, t0: f64, phi0: f64) -> Self {
        self.t0 = t0;
        self.phi0 = phi0;
        self
    }

    /// Dimension of the state.
    pub fn dim(&self) -> usize {
        self.st.map_dim()
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// (t0, phi0).
    pub fn start(&self) -> (f64, f64) {
        (self.t0, self.phi0)
    }

    /// The stepper (its state is the end of the last evaluation).
    pub fn stepper(&mut self) -> &mut Stepper<'a> {
        &mut self.st
    }

    /// Scale of every state component for a period T (s): lengths for q (m, rad), lengths x
    /// 2 pi / T for v, x (2 pi / T)^2 for a. The shooting norms are relative to it.
    pub fn scale(&self, period: f64) -> Vec<f64> {
        let w = std::f64::consts::TAU / period;
        let n = self.q_scale.len();
        (0..self.dim())
            .map(|i| self.q_scale[i % n] * w.powi((i / n) as i32))
            .collect()
    }

    fn begin(&mut self, x: &[f64], period: f64) -> Result<()> {
        if !(period.is_finite() && period > 0.0) {
            return Err(Error::invalid("period", period, "must be finite and > 0"));
        }
        self.st.track_tangents(false);
        self.st.set_dt(period / self.steps as f64)?;
        self.st.set_map_state(self.t0, self.phi0, x)
    }

    fn steps_to_end(
        &mut self,
        period: f64,
        mut each: impl FnMut(&mut Stepper<'a>) -> Result<()>,
    ) -> Result<()> {
        let dt = period / self.steps as f64;
        for k in 1..=self.steps {
            self.poll(k)?;
            let t = if k == self.steps {
                self.t0 + period
            } else {
                self.t0 + k as f64 * dt
            };
            self.st.advance_to(t, dt)?;
            each(&mut self.st)?;
        }
        Ok(())
    }

    /// The interrupt hook, when due (before step `k`).
    #[inline]
    fn poll(&mut self, k: usize) -> Result<()> {
        if let Some(time) = self.interrupted {
            return Err(Error::Interrupted { time });
        }
        if let Some((hook, timer)) = self.interrupt.as_mut() {
            if timer.due(k) && !hook() {
                let time = self.st.time();
                self.interrupted = Some(time);
                return Err(Error::Interrupted { time });
            }
        }
        Ok(())
    }

    /// x(T) from x(0) (s for T).
    pub fn eval(&mut self, x: &[f64], period: f64) -> Result<Vec<f64>> {
        self.begin(x, period)?;
        self.steps_to_end(period, |_| Ok(()))?;
        Ok(self.st.map_state())
    }

    /// x(T), the monodromy matrix (the product of the step tangents, propagated as one batch) and
    /// the derivatives with respect to `params`.
    pub fn eval_tangent(
        &mut self,
        x: &[f64],
        period: f64,
        params: &[MapParameter],
    ) -> Result<MapTangent> {
        self.begin(x, period)?;
        // the integrator's parameter columns these need
        let need_w = params
            .iter()
            .any(|p| matches!(p, MapParameter::Speed | MapParameter::ForcedSpeed));
        let need_s = params
            .iter()
            .any(|p| matches!(p, MapParameter::Period | MapParameter::ForcedSpeed));
        let mut cols_p = Vec::new();
        if need_w {
            cols_p.push(Parameter::Speed);
        }
        if need_s {
            cols_p.push(Parameter::TimeScale);
        }
        let mut batch = self.st.identity_batch(&cols_p)?;
        self.steps_to_end(period, |st| st.apply_tangent(&mut batch))?;
        let x_end = self.st.map_state();
        let dim = self.dim();
        let cols = batch.columns();
        let monodromy = Mat::from_fn(dim, dim, |i, j| cols[(i, j)]);
        let col = |p: Parameter| {
            batch
                .params()
                .iter()
                .position(|q| *q == p)
                .map(|i| batch.parameter_column(i))
        };
        let (dw, ds) = (col(Parameter::Speed), col(Parameter::TimeScale));
        let (dw, ds) = (dw.as_deref(), ds.as_deref());
        let derivatives = params
            .iter()
            .map(|p| match p {
                MapParameter::Period => ds
                    .expect("time-scale column")
                    .iter()
                    .map(|v| v / period)
                    .collect(),
                MapParameter::Speed => dw.expect("speed column").to_vec(),
                // T = k 2 pi / w: d/dw = d/dw|_grid - (1 / w) d/d(stretch)
                MapParameter::ForcedSpeed => dw
                    .expect("speed column")
                    .iter()
                    .zip(ds.expect("time-scale column"))
                    .map(|(a, b)| a - b / self.speed)
                    .collect(),
            })
            .collect();
        Ok(MapTangent {
            x_end,
            monodromy,
            derivatives,
        })
    }

    /// x(T) and the images `dx(T)/dx(0) d` of the columns d of `seed` (dim x k): the monodromy
    /// applied to a few directions, at the cost of a period with k tangent columns.
    pub fn eval_directions(
        &mut self,
        x: &[f64],
        period: f64,
        seed: MatRef<'_, f64>,
    ) -> Result<(Vec<f64>, Mat<f64>)> {
        self.begin(x, period)?;
        let mut batch = self.st.tangent_batch(seed, &[])?;
        self.steps_to_end(period, |st| st.apply_tangent(&mut batch))?;
        let cols = batch.state_columns();
        Ok((
            self.st.map_state(),
            Mat::from_fn(cols.nrows(), cols.ncols(), |i, j| cols[(i, j)]),
        ))
    }

    /// The flow (v, a) at the state x (the time derivative of the map's state; zero for the
    /// acceleration rows of the generalized-alpha state).
    pub fn flow(&mut self, x: &[f64]) -> Result<Vec<f64>> {
        self.st.set_map_state(self.t0, self.phi0, x)?;
        let s = self.st.state();
        let mut f = s.v.clone();
        f.extend(&s.a);
        f.resize(x.len(), 0.0);
        Ok(f)
    }

    /// The states at every step of the period from x(0).
    pub fn trajectory(&mut self, x: &[f64], period: f64) -> Result<Trajectory> {
        self.begin(x, period)?;
        let dim = self.dim();
        let mut tr = Trajectory {
            time: vec![self.t0],
            phi: vec![self.phi0],
            states: x.to_vec(),
            dim,
        };
        self.steps_to_end(period, |st| {
            tr.time.push(st.time());
            tr.phi.push(st.phi());
            tr.states.extend(st.map_state());
            Ok(())
        })?;
        Ok(tr)
    }
}

/// The derivative of the period map with respect to any model parameter p, by a central
/// difference: `(P(x; p + h) - P(x; p - h)) / 2h`, with `build(p)` assembling the model at p
/// and the same speed, steps, start and options (error O(h^2) + rounding / h; h ~ 1e-4 |p| is
/// a good first choice for smooth dependences).
#[allow(clippy::too_many_arguments)]
pub fn map_parameter_derivative(
    build: impl Fn(f64) -> Result<Assembled>,
    p: f64,
    h: f64,
    speed: f64,
    steps: usize,
    start: (f64, f64),
    x: &[f64],
    period: f64,
    opts: &NewmarkOptions,
) -> Result<Vec<f64>> {
    if !(h.is_finite() && h > 0.0) {
        return Err(Error::invalid("h", h, "must be finite and > 0"));
    }
    let eval = |pv: f64| -> Result<Vec<f64>> {
        let asm = build(pv)?;
        let mut m = PeriodMap::new(&asm, speed, steps, opts.clone())?.with_start(start.0, start.1);
        m.eval(x, period)
    };
    let (fp, fm) = (eval(p + h)?, eval(p - h)?);
    Ok(fp
        .iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect())
}
