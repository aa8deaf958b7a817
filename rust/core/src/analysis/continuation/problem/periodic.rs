//! Periodic orbits of the integrator's period map as a [`Problem`]: forced (T = k 2 pi / speed,
//! unknowns x) or autonomous (unknowns (x, T), with the phase condition `<x - x_ref, f(x_ref)> = 0`,
//! f the flow at the last accepted point, in scaled components), their multipliers classified
//! by the modes the step resolves, and the normal forms of their period doublings and
//! Neimark-Sacker points.

use faer::Mat;

use super::{Family, Lin, NormalForm, Parameter, Problem, Scaling, Stability};
use crate::analysis::continuation::events::criticality::map_normal_form;
use crate::analysis::continuation::SpecialKind;
use crate::analysis::periodic::{MapParameter, PeriodMap};
use crate::analysis::spectrum::{regularized_monodromy, MapContext, Mode};
use crate::error::{Error, Result, Solver};
use crate::fe::Assembled;
use crate::integrate::NewmarkOptions;

fn steps_even(steps: usize) -> bool {
    steps.is_multiple_of(2)
}

/// Periodic orbits in scaled unknowns.
pub struct PeriodicProblem<'f, 'a> {
    family: &'f Family<'a>,
    pub revolutions: usize,
    pub autonomous: bool,
    steps: usize,
    newmark: NewmarkOptions,
    dim_x: usize,
    n_dof: usize,
    /// the velocities scaled with `omega_scale`
    scaling: Scaling,
    /// the frequency (rad/s) that scales velocities
    omega_scale: f64,
    min_steps_per_cycle: f64,
    /// scaled phase row and reference state (autonomous)
    row: Vec<f64>,
    x_ref: Vec<f64>,
    /// the period map of a speed family, kept from one evaluation to the next
    cached: Option<PeriodMap<'a>>,
    /// a doubled period (a branch born at a period doubling): the last orbit's defect
    doubled: bool,
    defect: Option<f64>,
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
        min_steps_per_cycle: f64,
    ) -> Result<Self> {
        let asm = family.model_at(p0)?;
        let w = family.speed_at(p0);
        let map = PeriodMap::new(&asm, w, steps, newmark.clone())?;
        let dim_x = map.dim();
        let n_dof = asm.n_dof;
        // velocity scales from the shaft frequency (forced) or the whirl frequency (autonomous)
        let t_scale = if autonomous {
            period0
        } else {
            std::f64::consts::TAU / w.abs()
        };
        let mut scale = map.scale(t_scale);
        let mut weights: Vec<f64> = (0..dim_x).map(|i| f64::from(i < n_dof)).collect();
        if autonomous {
            scale.push(period0);
            weights.push(1.0);
        }
        Ok(PeriodicProblem {
            family,
            revolutions,
            autonomous,
            steps,
            newmark,
            dim_x,
            n_dof,
            scaling: Scaling {
                scale,
                weights,
                p_scale,
            },
            omega_scale: std::f64::consts::TAU / t_scale,
            min_steps_per_cycle,
            row: vec![],
            x_ref: vec![],
            cached: None,
            doubled: false,
            defect: None,
        })
    }

    /// Mark the orbits as of a doubled period (born at a period doubling), so that their return
    /// to the parent orbit is seen.
    pub fn doubled(mut self) -> Self {
        self.doubled = steps_even(self.steps);
        self
    }

    /// The frequency (rad/s) that scales velocities against displacements.
    pub fn omega_scale(&self) -> f64 {
        self.omega_scale
    }

    fn forced_period(&self, p: f64) -> f64 {
        self.revolutions as f64 * std::f64::consts::TAU / self.family.speed_at(p).abs()
    }

    /// The flow (v, a) at x, scaled (not normalized).
    fn scaled_flow(map: &mut PeriodMap<'_>, x: &[f64], scale: &[f64]) -> Result<Vec<f64>> {
        let (t0, phi0) = map.start();
        let st = map.stepper();
        st.set_map_state(t0, phi0, x)?;
        let s = st.state();
        let mut f = s.v.clone();
        f.extend(&s.a);
        f.resize(x.len(), 0.0);
        Ok(f.iter().zip(scale).map(|(fi, s)| fi / s).collect())
    }

    /// The flow at x, scaled and normalized: the phase row.
    fn phase_row(&self, asm: &Assembled, p: f64, x: &[f64], period: f64) -> Result<Vec<f64>> {
        let mut map = self.family.map(asm, p, self.steps, &self.newmark)?;
        let om = std::f64::consts::TAU / period;
        let row: Vec<f64> = Self::scaled_flow(&mut map, x, &self.scaling.scale)?
            .iter()
            .map(|f| f * self.omega_scale / om)
            .collect();
        let nrm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return Err(Error::no_convergence(
                Solver::Shooting,
                "the flow vanishes at the orbit: an equilibrium, not an orbit",
            ));
        }
        Ok(row.iter().map(|v| v / nrm).collect())
    }

    fn map<'m>(&self, asm: &'m Assembled, p: f64) -> Result<PeriodMap<'m>>
    where
        'a: 'm,
    {
        self.family.map(asm, p, self.steps, &self.newmark)
    }

    /// Run `f` on the period map at p: for a speed family one map kept across evaluations (set
    /// to the speed), else a map of the model built at p.
    fn with_map<T>(
        &mut self,
        p: f64,
        f: impl FnOnce(&mut PeriodMap<'_>) -> Result<T>,
    ) -> Result<T> {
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
        self.row = self.phase_row(&asm, p, x, period)?;
        self.x_ref = x.to_vec();
        Ok(())
    }

    fn phase_residual(&self, x: &[f64]) -> f64 {
        (0..self.dim_x)
            .map(|i| self.row[i] * (x[i] - self.x_ref[i]) / self.scaling.scale[i])
            .sum()
    }
}

impl Problem for PeriodicProblem<'_, '_> {
    fn interrupted(&self) -> bool {
        self.family.interrupted()
    }

    fn scaling(&self) -> &Scaling {
        &self.scaling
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
        let (autonomous, scale) = (self.autonomous, self.scaling.scale[..n].to_vec());
        let (tan, flow) = self.with_map(p, |map| {
            let tan = map.eval_tangent(x, period, &params)?;
            let flow = if autonomous {
                Some(Self::scaled_flow(map, x, &scale)?)
            } else {
                None
            };
            Ok((tan, flow))
        })?;
        let dpdp: Vec<f64> = if self.family.is_speed() {
            tan.derivatives.last().expect("speed column").clone()
        } else {
            let h = self.family.difference_step(p, self.scaling.p_scale);
            let ev = |pv: f64| -> Result<Vec<f64>> {
                let a = self.family.model_at(pv)?;
                let mut map = self.map(&a, pv)?;
                map.eval(x, period)
            };
            let (fp, fm) = (ev(p + h)?, ev(p - h)?);
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        let m = self.dim();
        let s = &self.scaling.scale;
        let ctx = MapContext {
            n: self.n_dof,
            scale: s[..n].to_vec(),
            omega_scale: self.omega_scale,
            dt: period / self.steps as f64,
            flow,
            min_steps_per_cycle: self.min_steps_per_cycle,
        };
        // the tangent on the monodromy without its unresolved modes (see regularized_monodromy),
        // Newton and the spectrum on the map's own
        let (spectrum, regular) = regularized_monodromy(&tan.monodromy, self.autonomous, &ctx)?;
        let mono = &tan.monodromy;
        let mut r: Vec<f64> = (0..n).map(|i| (tan.x_end[i] - x[i]) / s[i]).collect();
        let ps = self.scaling.p_scale;
        let mut jp: Vec<f64> = (0..n).map(|i| dpdp[i] * ps / s[i]).collect();
        if self.autonomous {
            if self.row.is_empty() {
                return Err(Error::invalid(
                    "phase",
                    "unset",
                    "an autonomous orbit needs a phase reference",
                ));
            }
            r.push(self.phase_residual(x));
            jp.push(0.0);
        }
        let jacobian = |mono: &Mat<f64>| {
            if self.autonomous {
                let dpdt = &tan.derivatives[0];
                Mat::from_fn(m, m, |i, j| match (i < n, j < n) {
                    (true, true) => (mono[(i, j)] - f64::from(i == j)) * s[j] / s[i],
                    (true, false) => dpdt[i] * s[n] / s[i],
                    (false, true) => self.row[j],
                    (false, false) => 0.0,
                })
            } else {
                Mat::from_fn(n, n, |i, j| {
                    (mono[(i, j)] - f64::from(i == j)) * s[j] / s[i]
                })
            }
        };
        let j = jacobian(mono);
        let j_tangent = regular.as_ref().map(jacobian);
        if r.iter().chain(&jp).any(|v| !v.is_finite()) {
            return Err(Error::no_convergence(
                Solver::Shooting,
                "non-finite shooting residual",
            ));
        }
        Ok(Lin {
            r,
            j,
            j_tangent,
            jp,
            stability: Stability::Map {
                monodromy: tan.monodromy,
                ctx,
                autonomous: self.autonomous,
            },
            spectrum: Some(spectrum),
        })
    }

    fn residual(&mut self, u: &[f64], p: f64) -> Result<Vec<f64>> {
        let n = self.dim_x;
        let x = &u[..n];
        let period = self.period(u, p);
        let end = self.with_map(p, |map| map.eval(x, period))?;
        let mut r: Vec<f64> = (0..n)
            .map(|i| (end[i] - x[i]) / self.scaling.scale[i])
            .collect();
        if self.autonomous {
            r.push(self.phase_residual(x));
        }
        if r.iter().any(|v| !v.is_finite()) {
            return Err(Error::no_convergence(
                Solver::Shooting,
                "non-finite shooting residual",
            ));
        }
        Ok(r)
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
        if self.doubled {
            let (x0, xh) = (tr.state(0), tr.state(k / 2));
            self.defect = Some(
                (0..self.n_dof)
                    .map(|i| (xh[i] - x0[i]).abs() / self.scaling.scale[i])
                    .fold(0.0, f64::max),
            );
        }
        Ok(observe
            .iter()
            .map(|&(dx, dy)| {
                let (xs, ys) = (&tr.series(dx)[..k], &tr.series(dy)[..k]);
                let (mx, my) = (
                    xs.iter().sum::<f64>() / k as f64,
                    ys.iter().sum::<f64>() / k as f64,
                );
                let fold = |v: &[f64], f: fn(f64, f64) -> f64, init: f64| {
                    v.iter().fold(init, |m, a| f(m, *a))
                };
                let amp = xs
                    .iter()
                    .zip(ys)
                    .map(|(a, b)| (a - mx).hypot(b - my))
                    .fold(0.0, f64::max);
                [
                    fold(xs, f64::max, f64::MIN),
                    fold(xs, f64::min, f64::MAX),
                    fold(ys, f64::max, f64::MIN),
                    fold(ys, f64::min, f64::MAX),
                    amp,
                ]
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

    fn adjust_tangent(&self, t: &mut [f64]) {
        // the branch under the new phase condition <row, x - x_ref> = 0 has <row, t_x> = 0;
        // the row is the unit flow, the direction in which the condition moves the point
        if self.autonomous && self.row.len() == self.dim_x {
            let c: f64 = self.row.iter().zip(t.iter()).map(|(r, v)| r * v).sum();
            for (v, r) in t.iter_mut().zip(&self.row) {
                *v -= c * r;
            }
        }
    }

    fn halving_defect(&self) -> Option<f64> {
        self.defect
    }

    fn normal_form(
        &mut self,
        kind: SpecialKind,
        u: &[f64],
        p: f64,
        mode: &Mode,
        lin: &Lin,
    ) -> Result<NormalForm> {
        if self.autonomous {
            return Err(Error::invalid("criticality", kind.name(), "the normal form of a limit cycle's bifurcation is not computed (its period map has the trivial multiplier)"));
        }
        if !matches!(
            kind,
            SpecialKind::PeriodDoubling | SpecialKind::NeimarkSacker
        ) {
            return Err(Error::invalid(
                "criticality",
                kind.name(),
                "no normal form for this kind of point on a forced branch",
            ));
        }
        let Some(monodromy) = lin.stability.monodromy() else {
            return Err(Error::invalid(
                "criticality",
                kind.name(),
                "an orbit's linearization needs its monodromy",
            ));
        };
        let n = self.dim_x;
        let x = u[..n].to_vec();
        let period = self.period(u, p);
        // the mode's eigenvector back in SI components
        let v: Vec<faer::c64> = mode
            .vector
            .iter()
            .zip(&self.scaling.scale[..n])
            .map(|(z, s)| z * *s)
            .collect();
        let scale = self.scaling.scale[..n].to_vec();
        let mono = monodromy.clone();
        self.with_map(p, |map| {
            map_normal_form(map, &x, period, &mono, kind, mode.value, &v, &scale)
        })
    }
}
