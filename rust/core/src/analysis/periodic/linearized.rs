//! Stability of the static equilibrium: the eigenvalues of the system linearized there (from the
//! balanced matrix, see [`crate::analysis::eigen`]),
//!
//! ```text
//! A = [[0, I], [-M^-1 K_e, -M^-1 D_e]],   K_e = K - P_B dF/dq P_B^T,   D_e = C + w G - P_B dF/dv P_B^T
//! ```
//!
//! with the bearing Jacobians at the equilibrium ([`crate::analysis::equilibrium`]). The state
//! is (q, v) as for the period map. An eigenvalue pair crossing the imaginary axis is a Hopf
//! bifurcation (the onset of oil whirl); [`LinearStability::limit_cycle_guess`] turns the
//! critical eigenvector into a start for [`super::periodic_orbit`] with an autonomous period.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::analysis::eigen::balanced_eigen;
use crate::analysis::equilibrium::{static_equilibrium, Equilibrium, EquilibriumOptions};
use crate::error::{Error, Result};
use crate::fe::Assembled;
use crate::integrate::load::ExternalLoad;

/// The linearized system at the static equilibrium and its eigenvalues.
#[derive(Debug, Clone)]
pub struct LinearStability {
    /// rad/s
    pub speed: f64,
    pub equilibrium: Equilibrium,
    /// The first-order matrix A (2n x 2n) on (q, v).
    pub a: Mat<f64>,
    /// Eigenvalues (1/s) by decreasing real part.
    pub eigenvalues: Vec<c64>,
    /// The matching eigenvectors (columns of unit 2-norm, 2n rows: q then v), from the balanced
    /// matrix ([`crate::analysis::eigen`]).
    pub eigenvectors: Mat<c64>,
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
    /// Every eigenvalue in the open left half-plane.
    pub fn stable(&self) -> bool {
        self.eigenvalues.iter().all(|z| z.re < 0.0)
    }

    /// The eigenvalue of largest real part with a positive imaginary part (the whirl mode), and
    /// its index.
    pub fn critical(&self) -> Option<(usize, c64)> {
        self.eigenvalues.iter().enumerate().find(|(_, z)| z.im > 0.0).map(|(i, z)| (i, *z))
    }

    /// The equilibrium plus the real part of the critical eigenvector, scaled so that the largest
    /// journal displacement is `amplitude` (m), and the period of the critical pair.
    pub fn limit_cycle_guess(&self, asm: &Assembled, amplitude: f64) -> Result<LimitCycleGuess> {
        let (i, z) = self.critical().ok_or_else(|| Error::invalid("eigenvalues", "all real", "no oscillating mode to start a limit cycle from"))?;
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
            return Err(Error::invalid("eigenvector", "zero", "the critical mode does not move the journals"));
        }
        let rot = c64::new(u[k].re / best, -u[k].im / best);
        let mut x0: Vec<f64> = self.equilibrium.q.clone();
        x0.resize(2 * n, 0.0);
        for j in 0..2 * n {
            let v = u[j] * rot;
            x0[j] += amplitude * v.re / best;
        }
        Ok(LimitCycleGuess { x0, period: std::f64::consts::TAU / z.im })
    }
}

/// The static equilibrium of `asm` at `speed` (rad/s) and the eigenvalues of the system
/// linearized about it (the static load hook as in [`static_equilibrium`]).
pub fn linear_stability(
    asm: &Assembled,
    speed: f64,
    static_load: Option<&mut dyn ExternalLoad>,
    opts: &EquilibriumOptions,
) -> Result<LinearStability> {
    let equilibrium = static_equilibrium(asm, speed, 0.0, static_load, opts)?;
    let n = asm.n_dof;
    let mut k = asm.k.to_dense();
    let (g, c) = (asm.g.to_dense(), asm.c.to_dense());
    let mut d = Mat::from_fn(n, n, |i, j| speed * g[(i, j)] + c[(i, j)]);
    for (b, lb) in asm.bearings.iter().zip(&equilibrium.bearings) {
        // LinearizedBearing: k = -dF/dq, c = -dF/dv of the relative motion; on a support the
        // film pushes the support back: +-k on the four DOFs
        let journal = [b.dof_x, b.dof_y];
        let mut ends = vec![(journal, 1.0)];
        if let Some((sx, sy)) = b.support {
            ends.push(([sx, sy], -1.0));
        }
        for &(rows, sr) in &ends {
            for &(cols, sc) in &ends {
                for r in 0..2 {
                    for c in 0..2 {
                        k[(rows[r], cols[c])] += sr * sc * lb.k[r][c];
                        d[(rows[r], cols[c])] += sr * sc * lb.c[r][c];
                    }
                }
            }
        }
    }
    let a = first_order(asm, &k, &d)?;
    let (s, u) = balanced_eigen(&a).map_err(|e| Error::NoConvergence(format!("the linearized system: {e}")))?;
    let mut order: Vec<usize> = (0..2 * n).collect();
    order.sort_by(|&i, &j| s[j].re.total_cmp(&s[i].re).then(s[j].im.total_cmp(&s[i].im)));
    let eigenvalues = order.iter().map(|&i| s[i]).collect();
    let eigenvectors = Mat::from_fn(2 * n, 2 * n, |i, j| u[(i, order[j])]);
    Ok(LinearStability { speed, equilibrium, a, eigenvalues, eigenvectors })
}

/// The first-order matrix A = [[0, I], [-M^-1 K_e, -M^-1 D_e]] on (q, v).
pub(crate) fn first_order(asm: &Assembled, ke: &Mat<f64>, de: &Mat<f64>) -> Result<Mat<f64>> {
    let n = asm.n_dof;
    let lu = asm.m.to_dense().partial_piv_lu();
    let mk = lu.solve(ke);
    let md = lu.solve(de);
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(i + n == j),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -md[(i - n, j - n)],
    });
    if (0..2 * n).any(|j| (0..2 * n).any(|i| !a[(i, j)].is_finite())) {
        return Err(Error::invalid("m", "singular", "the mass matrix must be invertible"));
    }
    Ok(a)
}
