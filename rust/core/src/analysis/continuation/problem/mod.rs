//! The families of solutions continued, each a [`Problem`] in scaled unknowns (`z = u / s`, s
//! the clearance-based scale of every component; residuals over their own scale; the parameter
//! over the length of its range): static equilibria `G(q; p) = 0` ([`equilibrium`]) and periodic
//! orbits `P(x; p) - x = 0`, forced or autonomous with the period unknown and a phase condition
//! ([`periodic`]). A problem knows its residual, Jacobian and parameter derivative, the matrices
//! whose spectrum decides its stability, and the second and third derivatives that decide the
//! criticality of its bifurcations; it knows nothing of steps or events.

pub mod equilibrium;
pub mod periodic;

use std::ops::Deref;

use faer::Mat;

use crate::analysis::periodic::PeriodMap;
use crate::analysis::spectrum::{multiplier_spectrum, pencil_spectrum, MapContext, Mode, Spectrum};
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::NewmarkOptions;

pub use equilibrium::EquilibriumProblem;
pub use periodic::PeriodicProblem;

/// The continuation parameter: the speed, or any model parameter through a builder.
pub enum Parameter<'a> {
    /// The running speed (rad/s); forced orbits keep T = k 2 pi / speed.
    Speed,
    /// A model parameter: `build(p)` assembles the model at the value p (a path such as
    /// `couplings[0].radial_offset`, named by `name`); the derivatives with respect to it are
    /// central differences.
    Model {
        name: String,
        build: Box<dyn Fn(f64) -> Result<Assembled> + Send + Sync + 'a>,
    },
}

impl Parameter<'_> {
    pub fn name(&self) -> &str {
        match self {
            Parameter::Speed => "speed",
            Parameter::Model { name, .. } => name,
        }
    }
}

/// A rotor model as a function of the parameter.
pub struct Family<'a> {
    /// The model (for [`Parameter::Speed`], at every point; otherwise the model at the start,
    /// used for the scales and to tell forced from autonomous motion).
    pub base: &'a Assembled,
    pub parameter: Parameter<'a>,
    /// The running speed (rad/s) when the parameter is not the speed.
    pub speed: f64,
    /// An extra load of the time, shaft angle, speed and acceleration (e.g. the harmonic force
    /// of a test oscillator); it replaces the model's coupling misalignment loads.
    pub load: Option<LoadFn>,
    /// Polled by every period map between its steps (every few tens of milliseconds): a point
    /// of a large model takes seconds, and Ctrl-C must not wait for it.
    pub interrupt: Option<&'a Interrupt<'a>>,
}

/// A hook that says whether to go on (false: stop), and whether it ever said stop.
pub struct Interrupt<'a> {
    hook: &'a (dyn Fn() -> bool + Sync),
    fired: std::sync::atomic::AtomicBool,
}

impl<'a> Interrupt<'a> {
    pub fn new(hook: &'a (dyn Fn() -> bool + Sync)) -> Self {
        Interrupt {
            hook,
            fired: std::sync::atomic::AtomicBool::new(false),
        }
    }

    /// True to go on; once false, false ever after (without calling the hook again).
    pub fn go(&self) -> bool {
        use std::sync::atomic::Ordering::Relaxed;
        if self.fired.load(Relaxed) {
            return false;
        }
        let go = (self.hook)();
        if !go {
            self.fired.store(true, Relaxed);
        }
        go
    }

    pub fn fired(&self) -> bool {
        self.fired.load(std::sync::atomic::Ordering::Relaxed)
    }
}

/// A load `f(t, phi, speed, accel, out)` added to `out` (N, N m).
pub type LoadFn = fn(f64, f64, f64, f64, &mut [f64]);

/// A model borrowed (speed) or built for one parameter value.
pub enum ModelAt<'x> {
    Borrowed(&'x Assembled),
    Owned(Box<Assembled>),
}

impl Deref for ModelAt<'_> {
    type Target = Assembled;
    fn deref(&self) -> &Assembled {
        match self {
            ModelAt::Borrowed(a) => a,
            ModelAt::Owned(a) => a,
        }
    }
}

impl<'a> Family<'a> {
    /// The family of `base` over its running speed: no extra load, no interrupt hook.
    pub fn over_speed(base: &'a Assembled) -> Self {
        Family {
            base,
            parameter: Parameter::Speed,
            speed: 0.0,
            load: None,
            interrupt: None,
        }
    }

    /// Whether the interrupt hook said stop.
    pub fn interrupted(&self) -> bool {
        self.interrupt.is_some_and(|i| i.fired())
    }

    pub fn model_at(&self, p: f64) -> Result<ModelAt<'_>> {
        match &self.parameter {
            Parameter::Speed => Ok(ModelAt::Borrowed(self.base)),
            Parameter::Model { build, .. } => Ok(ModelAt::Owned(Box::new(build(p)?))),
        }
    }

    pub fn speed_at(&self, p: f64) -> f64 {
        match self.parameter {
            Parameter::Speed => p,
            Parameter::Model { .. } => self.speed,
        }
    }

    /// The period map at p with the family's extra load.
    pub fn map<'m>(
        &self,
        asm: &'m Assembled,
        p: f64,
        steps: usize,
        newmark: &NewmarkOptions,
    ) -> Result<PeriodMap<'m>>
    where
        'a: 'm,
    {
        let mut map = PeriodMap::new(asm, self.speed_at(p), steps, newmark.clone())?;
        if let Some(l) = self.load {
            map = map.with_external_load(l);
        }
        if let Some(i) = self.interrupt {
            map = map.with_interrupt(move || i.go());
        }
        Ok(map)
    }

    pub fn is_speed(&self) -> bool {
        matches!(self.parameter, Parameter::Speed)
    }

    /// The step of the central difference in a model parameter.
    pub(crate) fn difference_step(&self, p: f64, p_scale: f64) -> f64 {
        1e-5 * p.abs().max(p_scale)
    }
}

/// What the spectrum of a point is computed from.
pub enum Stability {
    /// The linearized equilibrium `lambda^2 M + lambda D + K` (n x n each), eigenvectors
    /// scaled per DOF by `q_scale`.
    Pencil {
        m: Mat<f64>,
        d: Mat<f64>,
        k: Mat<f64>,
        q_scale: Vec<f64>,
    },
    /// The monodromy of the period map and what classifies its multipliers; `autonomous`
    /// takes the trivial one out.
    Map {
        monodromy: Mat<f64>,
        ctx: MapContext,
        autonomous: bool,
    },
}

impl Stability {
    pub fn spectrum(&self) -> Result<Spectrum> {
        match self {
            Stability::Pencil { m, d, k, q_scale } => pencil_spectrum(m, d, k, q_scale),
            Stability::Map {
                monodromy,
                ctx,
                autonomous,
            } => multiplier_spectrum(monodromy, *autonomous, Some(ctx)),
        }
    }

    /// The matrix whose eigenvectors switching at a period doubling needs (the monodromy), if
    /// any.
    pub fn monodromy(&self) -> Option<&Mat<f64>> {
        match self {
            Stability::Map { monodromy, .. } => Some(monodromy),
            Stability::Pencil { .. } => None,
        }
    }
}

/// A linearization of a problem at one point, in scaled unknowns.
pub struct Lin {
    /// Scaled residual, m values.
    pub r: Vec<f64>,
    /// dr/dz, m x m.
    pub j: Mat<f64>,
    /// dr/dz for the branch's direction where it differs from `j`: an orbit's without the
    /// multipliers of its unresolved modes (see [`crate::analysis::spectrum::regularized_monodromy`]).
    pub j_tangent: Option<Mat<f64>>,
    /// dr/d(pi), m values (pi = p / p_scale).
    pub jp: Vec<f64>,
    /// What decides stability.
    pub stability: Stability,
    /// Its spectrum, when the linearization computed it already.
    pub spectrum: Option<Spectrum>,
}

/// The coefficient of a bifurcation's normal form that decides its criticality, with the sign
/// convention of Kuznetsov (2004): negative is supercritical for Hopf and Neimark-Sacker points
/// (the first Lyapunov coefficient), positive for period doubling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForm {
    pub coefficient: f64,
    pub supercritical: bool,
}

/// The scales of a problem's unknowns and of its parameter.
pub struct Scaling {
    /// The scale of every unknown.
    pub scale: Vec<f64>,
    /// Weight of every scaled unknown in the convergence test: 1 for displacements (over the
    /// clearance) and the period, 0 for velocities (see [`crate::analysis::spectrum`] for why a
    /// stiff mode's velocity is no measure of accuracy).
    pub weights: Vec<f64>,
    /// The scale of the parameter.
    pub p_scale: f64,
}

/// A family of solutions in scaled unknowns.
pub trait Problem {
    /// The scales of the unknowns and of the parameter.
    fn scaling(&self) -> &Scaling;
    /// Number of unknowns m (without the parameter).
    fn dim(&self) -> usize {
        self.scaling().scale.len()
    }
    /// The scale of every unknown.
    fn scale(&self) -> &[f64] {
        &self.scaling().scale
    }
    /// Weight of every scaled unknown in the convergence test ([`Scaling::weights`]).
    fn weights(&self) -> &[f64] {
        &self.scaling().weights
    }
    fn p_scale(&self) -> f64 {
        self.scaling().p_scale
    }
    fn linearize(&mut self, u: &[f64], p: f64) -> Result<Lin>;
    /// The scaled residual alone (cheaper than [`Problem::linearize`] for an orbit).
    fn residual(&mut self, u: &[f64], p: f64) -> Result<Vec<f64>>;
    fn spectrum(&self, lin: &Lin) -> Result<Spectrum> {
        match &lin.spectrum {
            Some(s) => Ok(s.clone()),
            None => lin.stability.spectrum(),
        }
    }
    /// Called at each accepted point before the next step (the phase condition's reference).
    fn set_reference(&mut self, u: &[f64], p: f64) -> Result<()>;
    /// Make the tangent `t` (scaled unknowns and parameter) at the point of the last
    /// [`Problem::set_reference`] tangent to the branch under the new reference (an autonomous
    /// orbit: no component along the new phase row).
    fn adjust_tangent(&self, t: &mut [f64]) {
        let _ = t;
    }
    /// Per observed node (x dof, y dof): max x, min x, max y, min y, and the largest distance
    /// from the orbit's mean point (m).
    fn measures(&mut self, u: &[f64], p: f64, observe: &[(usize, usize)]) -> Result<Vec<[f64; 5]>>;
    /// Period (s) at u (NaN for equilibria).
    fn period(&self, u: &[f64], p: f64) -> f64;
    /// The state part of u (the map state, or q).
    fn state<'u>(&self, u: &'u [f64]) -> &'u [f64] {
        u
    }
    /// Whether the family's interrupt hook stopped an evaluation (then every later one fails).
    fn interrupted(&self) -> bool {
        false
    }

    /// For an orbit of a doubled period: how far the last measured orbit is from having half
    /// its period (max |x(T/2) - x(0)| over the displacements, scaled); None otherwise.
    fn halving_defect(&self) -> Option<f64> {
        None
    }
    /// The criticality coefficient of a bifurcation of kind `kind` at (u, p) whose critical
    /// mode is `mode` (a value of [`Problem::spectrum`] at the point).
    fn normal_form(
        &mut self,
        kind: super::SpecialKind,
        u: &[f64],
        p: f64,
        mode: &Mode,
        lin: &Lin,
    ) -> Result<NormalForm> {
        let _ = (u, p, mode, lin);
        Err(Error::invalid(
            "criticality",
            kind.name(),
            "no normal form for this kind of point on this branch",
        ))
    }
}
