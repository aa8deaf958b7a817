//! The two families of solutions continued: static equilibria `G(q; p) = 0` and periodic orbits
//! `P(x; p) - x = 0` (with the period and a phase condition for autonomous orbits), each as a
//! [`Problem`] in scaled unknowns: `z = u / s` (s the clearance-based scale of every component),
//! residuals divided by their own scale, the parameter divided by the length of its range.

use std::ops::Deref;

use faer::{c64, Mat};

use crate::analysis::eigen::balanced_eigenvalues;
use crate::analysis::periodic::{Floquet, MapParameter, PeriodMap};
use crate::bearing::JournalState;
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::NewmarkOptions;

/// The continuation parameter: the speed, or any model parameter through a builder.
pub enum Parameter<'a> {
    /// The running speed (rad/s); forced orbits keep T = k 2 pi / speed.
    Speed,
    /// A model parameter: `build(p)` assembles the model at the value p (a path such as
    /// `couplings[0].radial_offset`, named by `name`); the map's derivative with respect to it
    /// is a central difference.
    Model { name: String, build: Box<dyn Fn(f64) -> Result<Assembled> + Send + Sync + 'a> },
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

impl Family<'_> {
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
    pub fn map<'m>(&self, asm: &'m Assembled, p: f64, steps: usize, newmark: &NewmarkOptions) -> Result<PeriodMap<'m>> {
        let map = PeriodMap::new(asm, self.speed_at(p), steps, newmark.clone())?;
        Ok(match self.load {
            Some(l) => map.with_external_load(l),
            None => map,
        })
    }

    pub fn is_speed(&self) -> bool {
        matches!(self.parameter, Parameter::Speed)
    }

    /// The step of the central difference in a model parameter.
    fn difference_step(&self, p: f64, p_scale: f64) -> f64 {
        1e-5 * p.abs().max(p_scale)
    }
}

/// The spectrum that decides stability: Floquet multipliers (discrete) or eigenvalues.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Nontrivial multipliers by decreasing modulus, or eigenvalues by decreasing real part.
    pub values: Vec<c64>,
    /// The trivial multiplier of an autonomous orbit.
    pub trivial: Option<c64>,
    /// Multipliers outside the unit circle / eigenvalues in the right half-plane.
    pub unstable: usize,
    pub discrete: bool,
}

impl Spectrum {
    pub fn stable(&self) -> bool {
        self.unstable == 0
    }

    /// The signed distance of a value to the stability boundary (|mu| - 1 or Re lambda).
    pub fn margin(&self, z: c64) -> f64 {
        if self.discrete {
            z.norm() - 1.0
        } else {
            z.re
        }
    }
}

/// A linearization of a problem at one point, in scaled unknowns.
pub struct Lin {
    /// Scaled residual, m values.
    pub r: Vec<f64>,
    /// dr/dz, m x m.
    pub j: Mat<f64>,
    /// dr/d(pi), m values (pi = p / p_scale).
    pub jp: Vec<f64>,
    /// The unscaled matrix whose spectrum decides stability: the monodromy or the first-order
    /// system matrix A.
    pub raw: Mat<f64>,
}

/// A family of solutions in scaled unknowns.
pub trait Problem {
    /// Number of unknowns m (without the parameter).
    fn dim(&self) -> usize;
    /// The scale of every unknown.
    fn scale(&self) -> &[f64];
    fn p_scale(&self) -> f64;
    fn linearize(&mut self, u: &[f64], p: f64) -> Result<Lin>;
    fn spectrum(&self, lin: &Lin) -> Result<Spectrum>;
    /// Called at each accepted point before the next step (the phase condition's reference).
    fn set_reference(&mut self, u: &[f64], p: f64) -> Result<()>;
    /// Per observed node (x dof, y dof): max x, min x, max y, min y, and the largest distance
    /// from the orbit's mean point (m).
    fn measures(&mut self, u: &[f64], p: f64, observe: &[(usize, usize)]) -> Result<Vec<[f64; 5]>>;
    /// Period (s) at u (NaN for equilibria).
    fn period(&self, u: &[f64], p: f64) -> f64;
    /// The state part of u (the map state, or q).
    fn state<'u>(&self, u: &'u [f64]) -> &'u [f64] {
        u
    }
}

/// Translation length scale of a model: the smallest bearing clearance (m), or `reference`.
pub fn length_scale(asm: &Assembled, reference: f64) -> f64 {
    let c = asm.bearings.iter().map(|b| b.law.clearance()).filter(|c| c.is_finite() && *c > 0.0).fold(f64::INFINITY, f64::min);
    if c.is_finite() {
        c
    } else {
        reference
    }
}

// ---------------------------------------------------------------------------------------------
// equilibria

/// Static equilibria `K q - W - P_B F_B(q, 0; speed) = 0` of an unforced rotor.
pub struct EquilibriumProblem<'f, 'a> {
    family: &'f Family<'a>,
    scale: Vec<f64>,
    r_scale: Vec<f64>,
    p_scale: f64,
}

/// (stiffness, damping) Jacobians of the static residual.
type StaticJacobians = (Mat<f64>, Mat<f64>);

/// Residual K q - W - P F_B(q) (N), its Jacobian K - P dF/dq P^T and the velocity Jacobian
/// D = C + w G - P dF/dv P^T (P_B with the support's reaction for a bearing on a support).
fn static_residual(asm: &Assembled, q: &[f64], speed: f64, want_jac: bool) -> Result<(Vec<f64>, Option<StaticJacobians>)> {
    let n = asm.n_dof;
    let mut r: Vec<f64> = (0..n).map(|i| (0..n).map(|j| asm.k[(i, j)] * q[j]).sum::<f64>() - asm.gravity[i]).collect();
    let mut jac = want_jac.then(|| (asm.k.to_dense(), Mat::from_fn(n, n, |i, j| asm.c[(i, j)] + speed * asm.g[(i, j)])));
    let zero = vec![0.0; n];
    for b in &asm.bearings {
        // the film acts on the journal relative to its support (or the ground) and pushes the
        // support back
        let s = b.relative(q, &zero);
        let fj = b.law.force_jacobian(&JournalState { vx: 0.0, vy: 0.0, ..s }, speed)?;
        let mut ends = vec![([b.dof_x, b.dof_y], 1.0)];
        if let Some((sx, sy)) = b.support {
            ends.push(([sx, sy], -1.0));
        }
        for &(rows, sr) in &ends {
            for row in 0..2 {
                r[rows[row]] -= sr * fj.force[row];
                if let Some((k, c)) = jac.as_mut() {
                    for &(cols, sc) in &ends {
                        for col in 0..2 {
                            k[(rows[row], cols[col])] -= sr * sc * fj.jac[row][col];
                            c[(rows[row], cols[col])] -= sr * sc * fj.jac[row][col + 2];
                        }
                    }
                }
            }
        }
    }
    Ok((r, jac))
}

/// q scale: the clearance for translations, clearance / rotor length for rotations.
fn q_scale(asm: &Assembled, reference: f64) -> Vec<f64> {
    let c = length_scale(asm, reference);
    let z = asm.node_positions();
    let length = z.iter().fold(0.0f64, |m, v| m.max(*v)) - z.iter().fold(0.0f64, |m, v| m.min(*v));
    let length = if length > 0.0 { length } else { 1.0 };
    let mut s = vec![c; asm.n_dof];
    for &b in &asm.node_dof {
        for d in [b + 2, b + 3] {
            if d < asm.n_dof {
                s[d] = c / length;
            }
        }
    }
    s
}

impl<'f, 'a> EquilibriumProblem<'f, 'a> {
    /// The problem around the equilibrium `q0` at `p0`; residual scales from the Jacobian there.
    pub fn new(family: &'f Family<'a>, q0: &[f64], p0: f64, p_scale: f64, reference: f64) -> Result<Self> {
        let asm = family.model_at(p0)?;
        let scale = q_scale(&asm, reference);
        let (_, jac) = static_residual(&asm, q0, family.speed_at(p0), true)?;
        let (k, _) = jac.expect("asked");
        let n = asm.n_dof;
        let r_scale = (0..n)
            .map(|i| {
                let v = (0..n).fold(0.0f64, |m, j| m.max((k[(i, j)] * scale[j]).abs())).max(asm.gravity[i].abs());
                if v > 0.0 {
                    v
                } else {
                    1.0
                }
            })
            .collect();
        Ok(EquilibriumProblem { family, scale, r_scale, p_scale })
    }
}

impl Problem for EquilibriumProblem<'_, '_> {
    fn dim(&self) -> usize {
        self.scale.len()
    }
    fn scale(&self) -> &[f64] {
        &self.scale
    }
    fn p_scale(&self) -> f64 {
        self.p_scale
    }

    fn linearize(&mut self, q: &[f64], p: f64) -> Result<Lin> {
        let asm = self.family.model_at(p)?;
        let w = self.family.speed_at(p);
        let (r, jac) = static_residual(&asm, q, w, true)?;
        let (ke, de) = jac.expect("asked");
        let n = self.dim();
        let h = self.family.difference_step(p, self.p_scale);
        let (rp, rm) = if self.family.is_speed() {
            (static_residual(&asm, q, p + h, false)?.0, static_residual(&asm, q, p - h, false)?.0)
        } else {
            let (ap, am) = (self.family.model_at(p + h)?, self.family.model_at(p - h)?);
            (static_residual(&ap, q, w, false)?.0, static_residual(&am, q, w, false)?.0)
        };
        let (s, rs, ps) = (&self.scale, &self.r_scale, self.p_scale);
        Ok(Lin {
            r: r.iter().zip(rs).map(|(v, f)| v / f).collect(),
            j: Mat::from_fn(n, n, |i, j| ke[(i, j)] * s[j] / rs[i]),
            jp: (0..n).map(|i| (rp[i] - rm[i]) / (2.0 * h) * ps / rs[i]).collect(),
            raw: crate::analysis::periodic::linearized::first_order(&asm, &ke, &de)?,
        })
    }

    fn spectrum(&self, lin: &Lin) -> Result<Spectrum> {
        let mut values = balanced_eigenvalues(&lin.raw)?;
        values.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        let unstable = values.iter().filter(|z| z.re > 0.0).count();
        Ok(Spectrum { values, trivial: None, unstable, discrete: false })
    }

    fn set_reference(&mut self, _u: &[f64], _p: f64) -> Result<()> {
        Ok(())
    }

    fn measures(&mut self, q: &[f64], _p: f64, observe: &[(usize, usize)]) -> Result<Vec<[f64; 5]>> {
        Ok(observe.iter().map(|&(dx, dy)| [q[dx], q[dx], q[dy], q[dy], 0.0]).collect())
    }

    fn period(&self, _u: &[f64], _p: f64) -> f64 {
        f64::NAN
    }
}

// ---------------------------------------------------------------------------------------------
// periodic orbits

/// Periodic orbits of the integrator's period map: forced (T = k 2 pi / speed, unknowns x) or
/// autonomous (unknowns (x, T), with the phase condition `<x - x_ref, f(x_ref)> = 0`, f the flow
/// at the last accepted point, in scaled components).
pub struct PeriodicProblem<'f, 'a> {
    family: &'f Family<'a>,
    pub revolutions: usize,
    pub autonomous: bool,
    steps: usize,
    newmark: NewmarkOptions,
    dim_x: usize,
    scale: Vec<f64>,
    p_scale: f64,
    /// scaled phase row and reference state (autonomous)
    row: Vec<f64>,
    x_ref: Vec<f64>,
    /// the period map of a speed family, kept from one evaluation to the next
    cached: Option<PeriodMap<'a>>,
}

impl<'f, 'a> PeriodicProblem<'f, 'a> {
    /// `period0`: the period at the start (s), for the velocity scales of autonomous orbits.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        family: &'f Family<'a>,
        autonomous: bool,
        revolutions: usize,
        steps: usize,
        newmark: NewmarkOptions,
        p0: f64,
        period0: f64,
        p_scale: f64,
    ) -> Result<Self> {
        let asm = family.model_at(p0)?;
        let w = family.speed_at(p0);
        let map = PeriodMap::new(&asm, w, steps, newmark.clone())?;
        let dim_x = map.dim();
        // velocity scales from the shaft frequency (forced) or the whirl frequency (autonomous)
        let mut scale = map.scale(if autonomous { period0 } else { std::f64::consts::TAU / w.abs() });
        if autonomous {
            scale.push(period0);
        }
        Ok(PeriodicProblem { family, revolutions, autonomous, steps, newmark, dim_x, scale, p_scale, row: vec![], x_ref: vec![], cached: None })
    }

    fn forced_period(&self, p: f64) -> f64 {
        self.revolutions as f64 * std::f64::consts::TAU / self.family.speed_at(p).abs()
    }

    /// The flow (v, a) at x, scaled and normalized: the phase row.
    fn phase_row(&self, asm: &Assembled, w: f64, x: &[f64], period: f64) -> Result<Vec<f64>> {
        let mut map = PeriodMap::new(asm, w, self.steps, self.newmark.clone())?;
        let st = map.stepper();
        st.set_map_state(0.0, 0.0, x)?;
        let s = st.state();
        let mut f = s.v.clone();
        f.extend(&s.a);
        f.resize(x.len(), 0.0);
        let om = std::f64::consts::TAU / period;
        let row: Vec<f64> = f.iter().zip(&self.scale).map(|(fi, s)| fi / (s * om)).collect();
        let nrm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return Err(Error::NoConvergence("the flow vanishes at the orbit: an equilibrium, not an orbit".into()));
        }
        Ok(row.iter().map(|v| v / nrm).collect())
    }

    fn map<'m>(&self, asm: &'m Assembled, p: f64) -> Result<PeriodMap<'m>> {
        self.family.map(asm, p, self.steps, &self.newmark)
    }

    /// Run `f` on the period map at p: for a speed family one map kept across evaluations (set
    /// to the speed), else a map of the model built at p.
    fn with_map<T>(&mut self, p: f64, f: impl FnOnce(&mut PeriodMap<'_>) -> Result<T>) -> Result<T> {
        let family = self.family;
        if let Parameter::Speed = family.parameter {
            let map = match &mut self.cached {
                Some(m) => m,
                empty => empty.insert(family.map(family.base, p, self.steps, &self.newmark)?),
            };
            map.set_speed(family.speed_at(p))?;
            return f(map);
        }
        let asm = family.model_at(p)?;
        let mut map = self.map(&asm, p)?;
        f(&mut map)
    }

    /// Set the phase reference explicitly (the start of a branch from a Hopf point).
    pub fn set_phase_reference(&mut self, x: &[f64], period: f64, p: f64) -> Result<()> {
        let asm = self.family.model_at(p)?;
        self.row = self.phase_row(&asm, self.family.speed_at(p), x, period)?;
        self.x_ref = x.to_vec();
        Ok(())
    }
}

impl Problem for PeriodicProblem<'_, '_> {
    fn dim(&self) -> usize {
        self.scale.len()
    }
    fn scale(&self) -> &[f64] {
        &self.scale
    }
    fn p_scale(&self) -> f64 {
        self.p_scale
    }

    fn linearize(&mut self, u: &[f64], p: f64) -> Result<Lin> {
        let n = self.dim_x;
        let x = &u[..n];
        let period = self.period(u, p);
        let params: Vec<MapParameter> = match (self.autonomous, self.family.is_speed()) {
            (false, true) => vec![MapParameter::ForcedSpeed],
            (false, false) => vec![],
            (true, true) => vec![MapParameter::Period, MapParameter::Speed],
            (true, false) => vec![MapParameter::Period],
        };
        let tan = self.with_map(p, |map| map.eval_tangent(x, period, &params))?;
        let dpdp: Vec<f64> = if self.family.is_speed() {
            tan.derivatives.last().expect("speed column").clone()
        } else {
            let h = self.family.difference_step(p, self.p_scale);
            let ev = |pv: f64| -> Result<Vec<f64>> {
                let a = self.family.model_at(pv)?;
                let mut map = self.map(&a, pv)?;
                let end = map.eval(x, period)?;
                Ok(end)
            };
            let (fp, fm) = (ev(p + h)?, ev(p - h)?);
            fp.iter().zip(&fm).map(|(a, b)| (a - b) / (2.0 * h)).collect()
        };
        let m = self.dim();
        let s = &self.scale;
        let mono = &tan.monodromy;
        let mut r: Vec<f64> = (0..n).map(|i| (tan.x_end[i] - x[i]) / s[i]).collect();
        let ps = self.p_scale;
        let mut jp: Vec<f64> = (0..n).map(|i| dpdp[i] * ps / s[i]).collect();
        let j = if self.autonomous {
            if self.row.is_empty() {
                return Err(Error::invalid("phase", "unset", "an autonomous orbit needs a phase reference"));
            }
            let g: f64 = (0..n).map(|i| self.row[i] * (x[i] - self.x_ref[i]) / s[i]).sum();
            r.push(g);
            jp.push(0.0);
            let dpdt = &tan.derivatives[0];
            Mat::from_fn(m, m, |i, j| match (i < n, j < n) {
                (true, true) => (mono[(i, j)] - f64::from(i == j)) * s[j] / s[i],
                (true, false) => dpdt[i] * s[n] / s[i],
                (false, true) => self.row[j],
                (false, false) => 0.0,
            })
        } else {
            Mat::from_fn(n, n, |i, j| (mono[(i, j)] - f64::from(i == j)) * s[j] / s[i])
        };
        if r.iter().chain(&jp).any(|v| !v.is_finite()) {
            return Err(Error::NoConvergence("non-finite shooting residual".into()));
        }
        Ok(Lin { r, j, jp, raw: tan.monodromy })
    }

    fn spectrum(&self, lin: &Lin) -> Result<Spectrum> {
        let f = Floquet::new(lin.raw.as_ref(), self.autonomous)?;
        Ok(Spectrum { values: f.multipliers, trivial: f.trivial, unstable: f.unstable, discrete: true })
    }

    fn set_reference(&mut self, u: &[f64], p: f64) -> Result<()> {
        if self.autonomous {
            let period = self.period(u, p);
            self.set_phase_reference(&u[..self.dim_x], period, p)?;
        }
        Ok(())
    }

    fn measures(&mut self, u: &[f64], p: f64, observe: &[(usize, usize)]) -> Result<Vec<[f64; 5]>> {
        let period = self.period(u, p);
        let x = &u[..self.dim_x];
        let tr = self.with_map(p, |map| map.trajectory(x, period))?;
        let k = tr.time.len() - 1;
        Ok(observe
            .iter()
            .map(|&(dx, dy)| {
                let (xs, ys) = (&tr.series(dx)[..k], &tr.series(dy)[..k]);
                let (mx, my) = (xs.iter().sum::<f64>() / k as f64, ys.iter().sum::<f64>() / k as f64);
                let fold = |v: &[f64], f: fn(f64, f64) -> f64, init: f64| v.iter().fold(init, |m, a| f(m, *a));
                let amp = xs.iter().zip(ys).map(|(a, b)| (a - mx).hypot(b - my)).fold(0.0, f64::max);
                [fold(xs, f64::max, f64::MIN), fold(xs, f64::min, f64::MAX), fold(ys, f64::max, f64::MIN), fold(ys, f64::min, f64::MAX), amp]
            })
            .collect())
    }

    fn period(&self, u: &[f64], p: f64) -> f64 {
        if self.autonomous {
            u[self.dim_x]
        } else {
            self.forced_period(p)
        }
    }

    fn state<'u>(&self, u: &'u [f64]) -> &'u [f64] {
        &u[..self.dim_x]
    }
}
