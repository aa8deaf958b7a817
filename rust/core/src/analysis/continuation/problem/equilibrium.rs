//! Static equilibria `K q - W - P_B F_B(q, 0; p) = 0` of an unforced rotor, the stability of
//! each from its linearized pencil, and the first Lyapunov coefficient of a Hopf point.

use faer::Mat;

use super::{Family, Lin, NormalForm, Problem, Scaling, Stability};
use crate::analysis::continuation::events::criticality::hopf_lyapunov;
use crate::analysis::continuation::SpecialKind;
use crate::analysis::periodic::linearized::static_residual;
use crate::analysis::spectrum::Mode;
use crate::error::{Error, Result, Solver};

/// Static equilibria as a [`Problem`]: unknowns q / s (s the clearance for translations, over
/// the rotor length for rotations), residual rows over the size of their stiffness terms.
pub struct EquilibriumProblem<'f, 'a> {
    family: &'f Family<'a>,
    scaling: Scaling,
    r_scale: Vec<f64>,
    /// the mass matrix (dense) of a speed family, kept
    mass: Option<Mat<f64>>,
}

impl<'f, 'a> EquilibriumProblem<'f, 'a> {
    /// The problem around the equilibrium `q0` at `p0`; residual scales from the Jacobian there.
    pub fn new(
        family: &'f Family<'a>,
        q0: &[f64],
        p0: f64,
        p_scale: f64,
        reference: f64,
    ) -> Result<Self> {
        let asm = family.model_at(p0)?;
        let scale = asm.q_scale(reference);
        let (_, jac) = static_residual(&asm, q0, family.speed_at(p0), true)?;
        let (k, _) = jac.expect("asked");
        let n = asm.n_dof;
        let r_scale = (0..n)
            .map(|i| {
                let v = (0..n)
                    .fold(0.0f64, |m, j| m.max((k[(i, j)] * scale[j]).abs()))
                    .max(asm.gravity[i].abs());
                if v > 0.0 {
                    v
                } else {
                    1.0
                }
            })
            .collect();
        let mass = family.is_speed().then(|| asm.m.to_dense());
        Ok(EquilibriumProblem {
            family,
            scaling: Scaling {
                scale,
                weights: vec![1.0; n],
                p_scale,
            },
            r_scale,
            mass,
        })
    }
}

impl Problem for EquilibriumProblem<'_, '_> {
    fn scaling(&self) -> &Scaling {
        &self.scaling
    }

    fn linearize(&mut self, q: &[f64], p: f64) -> Result<Lin> {
        let asm = self.family.model_at(p)?;
        let w = self.family.speed_at(p);
        let (r, jac) = static_residual(&asm, q, w, true)?;
        let (ke, de) = jac.expect("asked");
        let n = self.dim();
        let h = self.family.difference_step(p, self.scaling.p_scale);
        let (rp, rm) = if self.family.is_speed() {
            (
                static_residual(&asm, q, p + h, false)?.0,
                static_residual(&asm, q, p - h, false)?.0,
            )
        } else {
            let (ap, am) = (self.family.model_at(p + h)?, self.family.model_at(p - h)?);
            (
                static_residual(&ap, q, w, false)?.0,
                static_residual(&am, q, w, false)?.0,
            )
        };
        let (s, rs, ps) = (&self.scaling.scale, &self.r_scale, self.scaling.p_scale);
        let m = match &self.mass {
            Some(m) => m.clone(),
            None => asm.m.to_dense(),
        };
        let lin = Lin {
            r: r.iter().zip(rs).map(|(v, f)| v / f).collect(),
            j: Mat::from_fn(n, n, |i, j| ke[(i, j)] * s[j] / rs[i]),
            jp: (0..n)
                .map(|i| (rp[i] - rm[i]) / (2.0 * h) * ps / rs[i])
                .collect(),
            stability: Stability::Pencil {
                m,
                d: de,
                k: ke,
                q_scale: self.scaling.scale.clone(),
            },
            spectrum: None,
            j_tangent: None,
        };
        if lin.r.iter().chain(&lin.jp).any(|v| !v.is_finite()) {
            return Err(Error::no_convergence(
                Solver::Equilibrium,
                "non-finite static residual",
            ));
        }
        Ok(lin)
    }

    fn residual(&mut self, q: &[f64], p: f64) -> Result<Vec<f64>> {
        let asm = self.family.model_at(p)?;
        let (r, _) = static_residual(&asm, q, self.family.speed_at(p), false)?;
        Ok(r.iter().zip(&self.r_scale).map(|(v, f)| v / f).collect())
    }

    fn set_reference(&mut self, _u: &[f64], _p: f64) -> Result<()> {
        Ok(())
    }

    fn measures(
        &mut self,
        q: &[f64],
        _p: f64,
        observe: &[(usize, usize)],
    ) -> Result<Vec<[f64; 5]>> {
        Ok(observe
            .iter()
            .map(|&(dx, dy)| [q[dx], q[dx], q[dy], q[dy], 0.0])
            .collect())
    }

    fn period(&self, _u: &[f64], _p: f64) -> f64 {
        f64::NAN
    }

    fn normal_form(
        &mut self,
        kind: SpecialKind,
        q: &[f64],
        p: f64,
        mode: &Mode,
        lin: &Lin,
    ) -> Result<NormalForm> {
        if kind != SpecialKind::Hopf {
            return Err(Error::invalid(
                "criticality",
                kind.name(),
                "only Hopf points of equilibria have a normal form here",
            ));
        }
        let Stability::Pencil { m, d, k, .. } = &lin.stability else {
            return Err(Error::invalid(
                "criticality",
                "hopf",
                "an equilibrium's linearization needs its pencil",
            ));
        };
        let asm = self.family.model_at(p)?;
        let l1 = hopf_lyapunov(&asm, q, self.family.speed_at(p), m, d, k, mode.value)?;
        Ok(NormalForm {
            coefficient: l1,
            supercritical: l1 < 0.0,
        })
    }
}
