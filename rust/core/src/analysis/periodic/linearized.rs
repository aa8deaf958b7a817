//! Stability of the static equilibrium: the eigenvalues of the system linearized there,
//!
//! ```text
//! lambda^2 M + lambda D_e + K_e,   K_e = K - P_B dF/dq P_B^T,   D_e = C + w G - P_B dF/dv P_B^T
//! ```
//!
//! (from the inverted pencil, see [`crate::analysis::spectrum`])
//!
//! with the bearing Jacobians at the equilibrium ([`crate::analysis::equilibrium`]). The state
//! is (q, v) as for the period map. An eigenvalue pair crossing the imaginary axis is a Hopf
//! bifurcation (the onset of oil whirl); [`LinearStability::limit_cycle_guess`] turns the
//! critical eigenvector into a start for [`super::periodic_orbit`] with an autonomous period.

use faer::{c64, Mat};

use crate::analysis::equilibrium::{static_equilibrium, Equilibrium, EquilibriumOptions};
use crate::analysis::spectrum::{linear_spectrum, Spectrum};
use crate::bearing::JournalState;
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::load::ExternalLoad;

/// The linearized system at the static equilibrium and its eigenvalues.
#[derive(Debug, Clone)]
pub struct LinearStability {
    /// rad/s
    pub speed: f64,
    pub equilibrium: Equilibrium,
    /// The effective stiffness `K_e = K - P_B dF/dq P_B^T` and damping
    /// `D_e = C + w G - P_B dF/dv P_B^T` (n x n, N/m and N s/m): the pencil
    /// `lambda^2 M + lambda D_e + K_e` whose eigenvalues these are.
    pub k: Mat<f64>,
    pub d: Mat<f64>,
    /// Eigenvalues (1/s) by decreasing real part (massless DOFs' infinite ones dropped).
    pub eigenvalues: Vec<c64>,
    /// The matching eigenvectors (columns of unit 2-norm, 2n rows: q then v = lambda q).
    pub eigenvectors: Mat<c64>,
    /// Every value with its mode and neutral band (see [`crate::analysis::spectrum`]).
    pub spectrum: Spectrum,
}

/// A start for a limit cycle from the critical eigenvector.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCycleGuess {
    /// The map state (q, v) at t0.
    pub x0: Vec<f64>,
    /// 2 pi / |Im(lambda)|, s.
    pub period: f64,
}

impl LinearStability {
    /// No eigenvalue in the open right half-plane beyond its rounding band (an undamped mode on
    /// the imaginary axis counts as not unstable).
    pub fn stable(&self) -> bool {
        self.spectrum.stable()
    }

    /// The eigenvalue of largest real part with a positive imaginary part (the whirl mode), and
    /// its index.
    pub fn critical(&self) -> Option<(usize, c64)> {
        self.eigenvalues
            .iter()
            .enumerate()
            .find(|(_, z)| z.im > 0.0)
            .map(|(i, z)| (i, *z))
    }

    /// The equilibrium plus the real part of the critical eigenvector, scaled so that the largest
    /// journal displacement is `amplitude` (m), and the period of the critical pair.
    pub fn limit_cycle_guess(&self, asm: &Assembled, amplitude: f64) -> Result<LimitCycleGuess> {
        let (i, z) = self.critical().ok_or_else(|| {
            Error::invalid(
                "eigenvalues",
                "all real",
                "no oscillating mode to start a limit cycle from",
            )
        })?;
        let n = asm.n_dof;
        let u = self.eigenvectors.col(i);
        // rotate the eigenvector so that the largest journal component is real
        let (mut best, mut k) = (0.0, 0);
        for b in &asm.bearings {
            for d in [b.dof_x, b.dof_y] {
                let m = u[d].re.hypot(u[d].im);
                if m > best {
                    best = m;
                    k = d;
                }
            }
        }
        if best == 0.0 {
            return Err(Error::invalid(
                "eigenvector",
                "zero",
                "the critical mode does not move the journals",
            ));
        }
        let rot = c64::new(u[k].re / best, -u[k].im / best);
        let mut x0: Vec<f64> = self.equilibrium.q.clone();
        x0.resize(2 * n, 0.0);
        for j in 0..2 * n {
            let v = u[j] * rot;
            x0[j] += amplitude * v.re / best;
        }
        Ok(LimitCycleGuess {
            x0,
            period: std::f64::consts::TAU / z.im,
        })
    }
}

/// (stiffness, damping) Jacobians of the static residual.
pub type StaticJacobians = (Mat<f64>, Mat<f64>);

/// The one linearization of the rotor at a static state q (m, rad) and speed (rad/s): the
/// residual `K q - W - P_B F_B(q)` (N), and with `want_jac` the effective stiffness
/// `K - P_B dF/dq P_B^T` and damping `C + w G - P_B dF/dv P_B^T` (the bearing Jacobians at zero
/// journal velocity; P_B with the support's reaction for a bearing on a support mass).
/// `linear_stability`, `modal` and the continuation of equilibria all use it.
pub fn static_residual(
    asm: &Assembled,
    q: &[f64],
    speed: f64,
    want_jac: bool,
) -> Result<(Vec<f64>, Option<StaticJacobians>)> {
    let n = asm.n_dof;
    let mut r: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| asm.k[(i, j)] * q[j]).sum::<f64>() - asm.gravity[i])
        .collect();
    let mut jac = want_jac.then(|| {
        (
            asm.k.to_dense(),
            Mat::from_fn(n, n, |i, j| asm.c[(i, j)] + speed * asm.g[(i, j)]),
        )
    });
    let zero = vec![0.0; n];
    for b in &asm.bearings {
        // the film acts on the journal relative to its support (or the ground) and pushes the
        // support back
        let s = b.relative(q, &zero);
        let fj = b.law.force_jacobian(
            &JournalState {
                vx: 0.0,
                vy: 0.0,
                ..s
            },
            speed,
        )?;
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

/// The static equilibrium of `asm` at `speed` (rad/s) and the eigenvalues of the system
/// linearized about it (the static load hook as in [`static_equilibrium`]), from
/// [`crate::analysis::spectrum::linear_spectrum`]: the inverted pencil, each pair from the
/// first-order matrix where that is more accurate.
pub fn linear_stability(
    asm: &Assembled,
    speed: f64,
    static_load: Option<&mut dyn ExternalLoad>,
    opts: &EquilibriumOptions,
) -> Result<LinearStability> {
    let equilibrium = static_equilibrium(asm, speed, 0.0, static_load, opts)?;
    let n = asm.n_dof;
    let (_, jac) = static_residual(asm, &equilibrium.q, speed, true)?;
    let (k, d) = jac.expect("asked");
    let m = asm.m.to_dense();
    let spectrum = linear_spectrum(&m, &d, &k)?;
    let eigenvalues = spectrum.values();
    let r = eigenvalues.len();
    let eigenvectors = Mat::from_fn(2 * n, r, |i, j| spectrum.modes[j].vector[i]);
    Ok(LinearStability {
        speed,
        equilibrium,
        k,
        d,
        eigenvalues,
        eigenvectors,
        spectrum,
    })
}
