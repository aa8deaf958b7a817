//! Steady-state responses at constant speed: discard a transient (in revolutions), record an
//! integer number of revolutions, and sample them (Poincare section, peaks, a decimated trace for
//! spectra). [`steady_batch`] runs many independent points in parallel (rayon); every point is
//! deterministic, so the results do not depend on the number of threads.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::section::{local_maxima, poincare_revs};
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::newmark::{InitialState, NewmarkOptions, State, Stats};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run::stepper_for;
use crate::integrate::Stepper;

/// Upper bound of `steps_per_rev`, `record_revs` and `trace_per_rev`.
pub const MAX_PER_REV: usize = 1_000_000;
/// Upper bound of `transient_revs`.
pub const MAX_TRANSIENT_REVS: usize = 10_000_000;

/// What to compute for one steady point.
#[derive(Debug, Clone)]
pub struct SteadySettings {
    /// Revolutions integrated and discarded before recording (at most [`MAX_TRANSIENT_REVS`]).
    pub transient_revs: usize,
    /// Revolutions recorded (the section has one point per revolution; 1..=[`MAX_PER_REV`]).
    pub record_revs: usize,
    /// Time steps per revolution (dt = 2 pi / (speed * steps_per_rev); 8..=[`MAX_PER_REV`]).
    pub steps_per_rev: usize,
    /// Shaft angle of the Poincare section, rad (finite; taken modulo 2 pi).
    pub section_angle: f64,
    /// Nodes whose x, y are sampled.
    pub nodes: Vec<usize>,
    /// Samples per revolution kept in the trace (a divisor of steps_per_rev).
    pub trace_per_rev: usize,
    /// Integrator options (`record` is not used: the steady analysis records what it needs, and
    /// `max_steps` and `max_record_values` bound the whole analysis).
    pub newmark: NewmarkOptions,
}

impl SteadySettings {
    pub fn validate(&self, asm: &Assembled) -> Result<()> {
        self.newmark.validate()?;
        if !(1..=MAX_PER_REV).contains(&self.record_revs) {
            return Err(Error::invalid(
                "record_revs",
                self.record_revs,
                format!("must be in 1..={MAX_PER_REV}"),
            ));
        }
        if self.transient_revs > MAX_TRANSIENT_REVS {
            return Err(Error::invalid(
                "transient_revs",
                self.transient_revs,
                format!("must be <= {MAX_TRANSIENT_REVS}"),
            ));
        }
        if !(8..=MAX_PER_REV).contains(&self.steps_per_rev) {
            return Err(Error::invalid(
                "steps_per_rev",
                self.steps_per_rev,
                format!("must be in 8..={MAX_PER_REV}"),
            ));
        }
        if self.trace_per_rev == 0 || !self.steps_per_rev.is_multiple_of(self.trace_per_rev) {
            return Err(Error::invalid(
                "trace_per_rev",
                self.trace_per_rev,
                format!("must divide steps_per_rev = {}", self.steps_per_rev),
            ));
        }
        let steps =
            (self.transient_revs as f64 + self.record_revs as f64) * self.steps_per_rev as f64;
        if steps > self.newmark.max_steps as f64 {
            return Err(Error::invalid(
                "transient_revs",
                self.transient_revs,
                format!("(transient_revs + record_revs) x steps_per_rev = {steps:e} steps exceeds max_steps = {}", self.newmark.max_steps),
            ));
        }
        if !self.section_angle.is_finite() {
            return Err(Error::invalid(
                "section_angle",
                self.section_angle,
                "must be finite",
            ));
        }
        let nn = asm.n_nodes();
        if let Some(&bad) = self.nodes.iter().find(|&&n| n >= nn) {
            return Err(Error::invalid(
                "nodes",
                bad,
                format!("the rotor has nodes 0..{}", nn - 1),
            ));
        }
        if self.nodes.is_empty() {
            return Err(Error::invalid("nodes", "[]", "at least one node"));
        }
        // the record: time, phi and x, y, vx, vy per node at every step
        let values = (self.record_revs as f64 * self.steps_per_rev as f64 + 1.0)
            * (2.0 + 4.0 * self.nodes.len() as f64);
        if values > self.newmark.max_record_values as f64 {
            return Err(Error::invalid(
                "record_revs",
                self.record_revs,
                format!(
                    "the record needs {values:e} values > max_record_values = {}",
                    self.newmark.max_record_values
                ),
            ));
        }
        Ok(())
    }
}

/// The sampled steady response of one point.
#[derive(Debug, Clone, Default)]
pub struct SteadyResult {
    /// Section points, row-major (revolution, node, {x, y}), m.
    pub section: Vec<f64>,
    /// Number of section points (revolutions sampled).
    pub n_section: usize,
    /// Local maxima of x at the first node over the record (m), refined by a parabola.
    pub peaks: Vec<f64>,
    /// Trace, row-major (sample, node, {x, y}), m; `trace_per_rev` samples per revolution.
    pub trace: Vec<f64>,
    pub n_trace: usize,
    /// Time step, s, and trace sampling interval, s.
    pub dt: f64,
    pub trace_dt: f64,
    /// The state at the end (to continue a chain from).
    pub final_state: State,
    pub stats: Stats,
    pub error: Option<Error>,
}

/// Steady response of `asm` at constant `speed` (rad/s, nonzero) from `initial`: one stepper
/// for the transient and the record.
pub fn steady(
    asm: &Assembled,
    speed: f64,
    initial: &InitialState,
    s: &SteadySettings,
) -> SteadyResult {
    steady_until(asm, speed, initial, s, None)
}

/// `n` steps of `dt` ending at t0 + k dt (t0 the stepper's time), `cancelled` checked before
/// and `each` called after every one; the error of the step that failed, or
/// [`Error::Interrupted`].
fn advance_steps(
    st: &mut Stepper<'_>,
    n: usize,
    dt: f64,
    cancelled: &dyn Fn() -> bool,
    mut each: impl FnMut(&Stepper<'_>),
) -> Result<()> {
    let t0 = st.time();
    for k in 1..=n {
        if cancelled() {
            return Err(Error::Interrupted { time: st.time() });
        }
        st.advance_to(t0 + k as f64 * dt, dt)?;
        each(st);
    }
    Ok(())
}

/// [`steady`] checking `cancel` before every step: once it is set the point ends with
/// [`Error::Interrupted`] (and the state reached).
fn steady_until(
    asm: &Assembled,
    speed: f64,
    initial: &InitialState,
    s: &SteadySettings,
    cancel: Option<&AtomicBool>,
) -> SteadyResult {
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let mut out = SteadyResult::default();
    if let Err(e) = s.validate(asm) {
        out.error = Some(e);
        return out;
    }
    if !(speed.is_finite() && speed != 0.0) {
        out.error = Some(Error::invalid(
            "speed",
            speed,
            "a steady state needs a finite, nonzero speed",
        ));
        return out;
    }
    let rev = std::f64::consts::TAU / speed.abs();
    let dt = rev / s.steps_per_rev as f64;
    out.dt = dt;
    out.trace_dt = rev / s.trace_per_rev as f64;
    let started = stepper_for(asm, s.newmark.clone()).and_then(|mut st| {
        st.start(&SpeedProfile::Constant(speed), initial, dt)?;
        Ok(st)
    });
    let mut st = match started {
        Ok(st) => st,
        Err(e) => {
            out.error = Some(e);
            return out;
        }
    };
    let finish = |out: &mut SteadyResult, st: &Stepper<'_>, e: Option<Error>| {
        out.final_state = st.state();
        out.stats = st.stats();
        out.error = e;
    };
    // transient
    if let Err(e) = advance_steps(
        &mut st,
        s.transient_revs * s.steps_per_rev,
        dt,
        &cancelled,
        |_| {},
    ) {
        finish(&mut out, &st, Some(e));
        return out;
    }
    // record: x, y of the nodes with velocities at every step
    let mut dofs = Vec::with_capacity(2 * s.nodes.len());
    for &n in &s.nodes {
        dofs.push(asm.dof(n, 0));
        dofs.push(asm.dof(n, 1));
    }
    let m = dofs.len();
    let steps = s.record_revs * s.steps_per_rev;
    let (mut time, mut phi) = (Vec::with_capacity(steps + 1), Vec::with_capacity(steps + 1));
    let (mut qs, mut vs) = (
        Vec::with_capacity((steps + 1) * m),
        Vec::with_capacity((steps + 1) * m),
    );
    let sample = |st: &Stepper<'_>,
                  time: &mut Vec<f64>,
                  phi: &mut Vec<f64>,
                  qs: &mut Vec<f64>,
                  vs: &mut Vec<f64>| {
        time.push(st.time());
        // section angle measured in the shaft's own turning direction
        phi.push(st.phi() * speed.signum());
        qs.extend(dofs.iter().map(|&d| st.q()[d]));
        vs.extend(dofs.iter().map(|&d| st.v()[d]));
    };
    sample(&st, &mut time, &mut phi, &mut qs, &mut vs);
    let recorded = advance_steps(&mut st, steps, dt, &cancelled, |st| {
        sample(st, &mut time, &mut phi, &mut qs, &mut vs)
    });
    if let Err(e) = recorded {
        finish(&mut out, &st, Some(e));
        return out;
    }
    finish(&mut out, &st, None);
    let ns = time.len();
    let col = |j: usize, src: &[f64]| -> Vec<f64> { (0..ns).map(|k| src[k * m + j]).collect() };
    let ys: Vec<Vec<f64>> = (0..m).map(|j| col(j, &qs)).collect();
    let vsj: Vec<Vec<f64>> = (0..m).map(|j| col(j, &vs)).collect();
    let yr: Vec<&[f64]> = ys.iter().map(|v| v.as_slice()).collect();
    let vr: Vec<&[f64]> = vsj.iter().map(|v| v.as_slice()).collect();
    let pts = poincare_revs(
        &time,
        &phi,
        s.section_angle.rem_euclid(std::f64::consts::TAU),
        s.record_revs,
        &yr,
        &vr,
    );
    out.n_section = pts.len();
    out.section = pts.into_iter().flat_map(|p| p.values).collect();
    out.peaks = local_maxima(&time, &ys[0])
        .into_iter()
        .map(|(_, v)| v)
        .collect();
    let stride = s.steps_per_rev / s.trace_per_rev;
    // samples 1.. cover exactly record_revs revolutions (sample 0 repeats the start)
    let idx: Vec<usize> = (1..ns).step_by(stride).collect();
    out.n_trace = idx.len();
    let qs = &qs;
    out.trace = idx
        .iter()
        .flat_map(|&k| (0..m).map(move |j| qs[k * m + j]))
        .collect();
    out
}

/// Many independent steady points, in parallel: `points[i] = (model, speed, initial)`.
pub fn steady_batch(
    points: &[(&Assembled, f64, InitialState)],
    s: &SteadySettings,
) -> Vec<SteadyResult> {
    points
        .par_iter()
        .map(|(asm, w, init)| steady(asm, *w, init, s))
        .collect()
}

/// [`steady_batch`] that another thread can stop (e.g. on Ctrl-C): once `cancel` is set, the
/// points running end at their next step and those not started at once, all with
/// [`Error::Interrupted`]; the points finished before keep their results.
pub fn steady_batch_until(
    points: &[(&Assembled, f64, InitialState)],
    s: &SteadySettings,
    cancel: &AtomicBool,
) -> Vec<SteadyResult> {
    points
        .par_iter()
        .map(|(asm, w, init)| steady_until(asm, *w, init, s, Some(cancel)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::testutil::*;

    fn settings() -> SteadySettings {
        SteadySettings {
            transient_revs: 20,
            record_revs: 4,
            steps_per_rev: 64,
            section_angle: 0.7,
            nodes: vec![0],
            trace_per_rev: 16,
            newmark: NewmarkOptions::default(),
        }
    }

    fn rotor() -> Assembled {
        let mut asm = oscillator(2.0, 800.0, 40.0);
        asm.unbalances.push(unbalance(0, 1e-3, 0.0));
        asm
    }

    #[test]
    fn section_angle_is_taken_modulo_two_pi() {
        let asm = rotor();
        let big = 1e20;
        let a = steady(
            &asm,
            30.0,
            &InitialState::Rest,
            &SteadySettings {
                section_angle: big,
                ..settings()
            },
        );
        let b = steady(
            &asm,
            30.0,
            &InitialState::Rest,
            &SteadySettings {
                section_angle: big.rem_euclid(std::f64::consts::TAU),
                ..settings()
            },
        );
        assert!(a.error.is_none() && b.error.is_none());
        assert_eq!(a.n_section, 4);
        assert_eq!(a.section, b.section);
        // one factorization for the transient and the record
        assert_eq!(a.stats.factorizations, 1);
        assert_eq!(a.stats.steps, 24 * 64);
        // the synchronous orbit: every section point is the same
        let r = (
            a.section[0].hypot(a.section[1]),
            a.section[6].hypot(a.section[7]),
        );
        assert!((r.0 - r.1).abs() < 1e-6 * r.0, "{r:?}");
    }

    #[test]
    fn a_cancelled_batch_ends_every_point_as_interrupted_and_an_unset_flag_changes_nothing() {
        let asm = rotor();
        let pts: Vec<(&Assembled, f64, InitialState)> = (0..4)
            .map(|i| (&asm, 30.0 + i as f64, InitialState::Rest))
            .collect();
        let free = steady_batch(&pts, &settings());
        let unset = steady_batch_until(&pts, &settings(), &AtomicBool::new(false));
        for (a, b) in free.iter().zip(&unset) {
            assert!(a.error.is_none() && b.error.is_none());
            assert_eq!(a.section, b.section);
            assert_eq!(a.trace, b.trace);
        }
        let set = steady_batch_until(&pts, &settings(), &AtomicBool::new(true));
        for r in &set {
            assert!(
                matches!(r.error, Some(Error::Interrupted { .. })),
                "{:?}",
                r.error
            );
            assert_eq!(r.stats.steps, 0);
        }
    }

    #[test]
    fn settings_are_bounded() {
        let asm = rotor();
        let small = NewmarkOptions {
            max_record_values: 1000,
            ..Default::default()
        };
        let few = NewmarkOptions {
            max_steps: 1000,
            ..Default::default()
        };
        let bad = NewmarkOptions {
            max_halvings: 99,
            ..Default::default()
        };
        let cases = [
            (
                SteadySettings {
                    steps_per_rev: 10_000_000,
                    ..settings()
                },
                "steps_per_rev",
            ),
            (
                SteadySettings {
                    steps_per_rev: 4,
                    ..settings()
                },
                "steps_per_rev",
            ),
            (
                SteadySettings {
                    record_revs: 0,
                    ..settings()
                },
                "record_revs",
            ),
            (
                SteadySettings {
                    record_revs: 2_000_000,
                    ..settings()
                },
                "record_revs",
            ),
            (
                SteadySettings {
                    transient_revs: usize::MAX,
                    ..settings()
                },
                "transient_revs",
            ),
            (
                SteadySettings {
                    trace_per_rev: 5,
                    ..settings()
                },
                "trace_per_rev",
            ),
            (
                SteadySettings {
                    section_angle: f64::NAN,
                    ..settings()
                },
                "section_angle",
            ),
            (
                SteadySettings {
                    nodes: vec![3],
                    ..settings()
                },
                "nodes",
            ),
            (
                SteadySettings {
                    newmark: small,
                    ..settings()
                },
                "record_revs",
            ),
            (
                SteadySettings {
                    newmark: few,
                    ..settings()
                },
                "transient_revs",
            ),
            (
                SteadySettings {
                    newmark: bad,
                    ..settings()
                },
                "max_halvings",
            ),
        ];
        for (s, want) in cases {
            match s.validate(&asm) {
                Err(Error::InvalidModel { field, .. }) => assert_eq!(field, want),
                r => panic!("{want}: {r:?}"),
            }
        }
    }
}
