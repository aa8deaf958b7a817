//! One eigen path for every stability verdict of the package: the eigenvalues of a rotor
//! linearized at its static equilibrium (`linear_stability`, `modal`, continuation of
//! equilibria) and the Floquet multipliers of a period map (`periodic_orbit`, continuation of
//! orbits), each value with its eigenvector, the frequency of its mode and whether the verdict
//! may use it.
//!
//! # Eigenvalues: the inverted pencil
//! The linearized rotor `M q'' + D q' + K q = 0` has the first-order matrix
//! `A = [[0, I], [-M^-1 K, -M^-1 D]]`. A stiff, light shaft puts structural eigenvalues at
//! 1e9 1/s and more next to whirl modes at 1e2: a backward-stable QR iteration on A errs by about
//! `eps |A|` in every eigenvalue, 1e-7 1/s on a 1e9 scale and far more after the nonnormality of
//! A, enough to move a Hopf point by 1e-4 (measured on a rigid rotor modelled with a stiff,
//! nearly massless shaft). The eigenvalues are therefore computed from the inverse
//! `(A - sigma I)^-1` (sigma = 0, or a small shift when K is singular),
//!
//! ```text
//! (A - sigma I)^-1 = [[-P^-1 (D + sigma M),             -P^-1 M      ],
//!                     [ I - sigma P^-1 (D + sigma M),   -sigma P^-1 M ]],   P = K + sigma D + sigma^2 M
//! ```
//!
//! which needs neither M^-1 nor A: the eigenvalues of the bearing and whirl modes are the
//! largest of this matrix and come out with a relative accuracy of a few eps, the stiff ones
//! become tiny and lose accuracy that no verdict needs (they are heavily damped or, without
//! damping, neutral: see [`Mode::tol`]). Massless DOFs (a singular M) give zero eigenvalues of
//! the inverse, infinite ones of the pencil, which the QR iteration returns as values of about
//! `sqrt(eps) |B|`; every value that small (a mode a million times and more stiffer than the
//! softest) is beyond the solve's resolution and, like an unresolved multiplier, reported but
//! kept out of the verdict.
//!
//! # Multipliers: the modes the time step resolves
//! Newmark's average-acceleration rule is the trapezoidal rule on (q, v): one step maps a mode
//! `exp(lambda t)` onto `c = (1 + h lambda / 2) / (1 - h lambda / 2)`, the imaginary axis onto
//! the unit circle (so Hopf and Neimark-Sacker points of resolved modes are those of the
//! differential equations), and `v = lambda q` holds exactly in the step's eigenvector. A mode
//! with `|lambda| h >> 1` (a stiff shaft, a light journal on its film) has `c` near -1: over a
//! period its multiplier sits on or near the unit circle, at an angle that says nothing, and the
//! time-varying coefficients of a forced orbit can push it across. Such modes carry no physics;
//! they are identified by the frequency of their eigenvector, `omega = |v| / |q|` in
//! length-scaled components (the continuous |lambda| for a mode of constant coefficients), and
//! kept out of the verdict when the step gives them fewer than `min_steps_per_cycle` steps per
//! cycle (`omega h > 2 pi / min_steps_per_cycle`). They are still reported, with their count
//! outside the circle.
//!
//! The trivial multiplier of an autonomous orbit (the phase along it, 1 for the exact flow) is
//! the one whose eigenvector's displacements are the flow's `v` at the orbit's start, not merely
//! the real multiplier nearest 1 (a stiff mode's multiplier can be nearer).

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::analysis::eigen::balanced_eigen_norm;
use crate::error::{Error, Result, Solver};

/// A multiplier counts as on the unit circle within this distance (|mu| - 1): the accuracy of
/// a monodromy computed through steps converged to ~1e-12, with margin.
pub const MULTIPLIER_TOL: f64 = 1e-8;

/// Default of [`MapContext::min_steps_per_cycle`]: a mode with fewer steps per cycle of its own
/// is not resolved (at 6 steps the rule's frequency error is 8 % and its damping 80 % of the
/// true one; the modes that decide the stability of a rotor on films, at 0.3-3 times the speed,
/// get 80-800 steps at 256 steps per revolution).
pub const MIN_STEPS_PER_CYCLE: f64 = 6.0;

/// One eigenvalue or multiplier with its mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// The eigenvalue lambda (1/s) or the multiplier mu.
    pub value: c64,
    /// Its right eigenvector in length-scaled components (see [`MapContext::scale`]), unit
    /// 2-norm: the state (q, v) (or (q, v, a)).
    pub vector: Vec<c64>,
    /// Frequency of the mode, rad/s: |lambda|, or |v| / |q| of the multiplier's eigenvector.
    pub omega: f64,
    /// The verdict uses it (an eigenvalue; a multiplier the time step resolves).
    pub resolved: bool,
    /// Half-width of the neutral band of its margin: a value within it counts as on the
    /// boundary (neither stable nor unstable; the verdict calls it not unstable).
    pub tol: f64,
}

impl Mode {
    /// Signed distance to the stability boundary: |mu| - 1, or Re lambda (1/s).
    pub fn margin(&self, discrete: bool) -> f64 {
        if discrete {
            self.value.norm() - 1.0
        } else {
            self.value.re
        }
    }

    /// +1 beyond the boundary (unstable), -1 inside or on it.
    pub fn side(&self, discrete: bool) -> i8 {
        if self.margin(discrete) > self.tol {
            1
        } else {
            -1
        }
    }

    /// The margin in units comparable across modes: |mu| - 1, or Re lambda / |lambda| (minus
    /// the damping ratio).
    pub fn relative_margin(&self, discrete: bool) -> f64 {
        if discrete {
            self.margin(true)
        } else {
            self.value.re / self.value.norm().max(f64::MIN_POSITIVE)
        }
    }
}

/// The spectrum of one linearization.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Multipliers (true) or eigenvalues.
    pub discrete: bool,
    /// The nontrivial modes by decreasing margin.
    pub modes: Vec<Mode>,
    /// The trivial multiplier of an autonomous orbit.
    pub trivial: Option<Mode>,
    /// Resolved modes beyond the boundary.
    pub unstable: usize,
    /// Modes the step does not resolve that lie beyond the boundary (not in the verdict).
    pub unresolved_unstable: usize,
    /// Infinite eigenvalues of the pencil (exactly singular M), dropped.
    pub infinite: usize,
}

impl Spectrum {
    pub fn stable(&self) -> bool {
        self.unstable == 0
    }

    /// The values by decreasing margin.
    pub fn values(&self) -> Vec<c64> {
        self.modes.iter().map(|m| m.value).collect()
    }

    fn finish(
        discrete: bool,
        mut modes: Vec<Mode>,
        trivial: Option<Mode>,
        infinite: usize,
    ) -> Spectrum {
        modes.sort_by(|a, b| {
            b.margin(discrete)
                .total_cmp(&a.margin(discrete))
                .then(b.value.im.total_cmp(&a.value.im))
        });
        let unstable = modes
            .iter()
            .filter(|m| m.resolved && m.side(discrete) > 0)
            .count();
        let unresolved_unstable = modes
            .iter()
            .filter(|m| !m.resolved && m.side(discrete) > 0)
            .count();
        Spectrum {
            discrete,
            modes,
            trivial,
            unstable,
            unresolved_unstable,
            infinite,
        }
    }
}

fn unit(v: Vec<c64>) -> Vec<c64> {
    let n = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    if n > 0.0 && n.is_finite() {
        v.into_iter().map(|z| z / n).collect()
    } else {
        v
    }
}

/// The finite eigenpairs of `M q'' + D q' + K q = 0` (n DOFs) from the inverted pencil (module
/// docs), eigenvectors (q, v) with q scaled by `q_scale` (per DOF; the velocity rows by the same
/// factors), unit 2-norm. `K`, `D`, `M` are n x n and finite.
pub fn pencil_spectrum(
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    q_scale: &[f64],
) -> Result<Spectrum> {
    let n = k.nrows();
    for (name, a) in [("m", m), ("d", d), ("k", k)] {
        if a.nrows() != n || a.ncols() != n {
            return Err(Error::invalid(
                name,
                format!("{}x{}", a.nrows(), a.ncols()),
                format!("must be {n}x{n}"),
            ));
        }
        if (0..n).any(|j| (0..n).any(|i| !a[(i, j)].is_finite())) {
            return Err(Error::invalid(
                name,
                "non-finite",
                "every entry must be finite",
            ));
        }
    }
    if q_scale.len() != n || q_scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(Error::invalid(
            "q_scale",
            q_scale.len(),
            format!("needs {n} finite, positive scales"),
        ));
    }
    let (b, sigma) = inverse_first_order(m, d, k)?;
    let (nu, w, norm_b) = balanced_eigen_norm(&b).map_err(|e| {
        Error::no_convergence(Solver::Spectrum, format!("the linearized system: {e}"))
    })?;
    // the rounding of nu: eps |B| for a simple eigenvalue (times a condition number taken as
    // 1e3); sqrt(eps) |B| where a massless DOF makes nu = 0 a defective eigenvalue
    let (round, defective) = (
        1e3 * f64::EPSILON * norm_b,
        10.0 * f64::EPSILON.sqrt() * norm_b,
    );
    let mut modes = Vec::with_capacity(2 * n);
    let mut infinite = 0;
    for (j, &nuj) in nu.iter().enumerate() {
        let lam = c64::new(sigma, 0.0) + c64::new(1.0, 0.0) / nuj;
        if nuj.norm() == 0.0 || !(lam.re.is_finite() && lam.im.is_finite()) {
            infinite += 1;
            continue;
        }
        let vector = unit((0..2 * n).map(|i| w[(i, j)] / q_scale[i % n]).collect());
        // that error seen in lambda
        let tol = round * (lam - c64::new(sigma, 0.0)).norm_sqr();
        // beyond the solve's resolution: an infinite eigenvalue of a massless DOF, or a mode
        // 1e6 and more times stiffer than the softest; reported, not in the verdict
        let resolved = nuj.norm() > defective;
        modes.push(Mode {
            value: lam,
            vector,
            omega: lam.norm(),
            resolved,
            tol,
        });
    }
    Ok(Spectrum::finish(false, modes, None, infinite))
}

/// `(A - sigma I)^-1` of the first-order system without M^-1 (module docs), and sigma: 0, or
/// -1 1/s when K is singular (rigid-body motion, a static fold).
fn inverse_first_order(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>) -> Result<(Mat<f64>, f64)> {
    let n = k.nrows();
    for sigma in [0.0, -1.0, -1e3] {
        let p = Mat::from_fn(n, n, |i, j| {
            k[(i, j)] + sigma * d[(i, j)] + sigma * sigma * m[(i, j)]
        });
        let dm = Mat::from_fn(n, n, |i, j| d[(i, j)] + sigma * m[(i, j)]);
        let lu = p.partial_piv_lu();
        let x1 = lu.solve(&dm);
        let Some(x2) = solve_checked(&lu, &p, m, 1e-6) else {
            continue;
        };
        if !all_finite(&x1) {
            continue;
        }
        let b = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => -x1[(i, j)],
            (true, false) => -x2[(i, j - n)],
            (false, true) => f64::from(i - n == j) - sigma * x1[(i - n, j)],
            (false, false) => -sigma * x2[(i - n, j - n)],
        });
        return Ok((b, sigma));
    }
    Err(Error::no_convergence(
        Solver::Spectrum,
        "the linearized system: K + sigma D + sigma^2 M is singular at every shift tried",
    ))
}

/// The 1-norm (largest absolute column sum).
fn norm1(a: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn all_finite(a: &Mat<f64>) -> bool {
    (0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite()))
}

/// `a^-1 b` from the LU of `a`, or None where `a` is singular: a non-finite solution, or a
/// residual beyond `rtol |a| |x|` (a backward-stable solve leaves about `eps |a| |x|`).
fn solve_checked(
    lu: &faer::linalg::solvers::PartialPivLu<f64>,
    a: &Mat<f64>,
    b: &Mat<f64>,
    rtol: f64,
) -> Option<Mat<f64>> {
    let x = lu.solve(b);
    let ok = all_finite(&x) && norm1(&(a * &x - b)) <= rtol * norm1(a) * norm1(&x) + 1e-300;
    ok.then_some(x)
}

/// What the classification of multipliers needs to know of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapContext {
    /// DOFs n: the state is (q, v) (2n) or (q, v, a) (3n).
    pub n: usize,
    /// Scale of every state component: lengths for q, lengths x `omega_scale` for v, x
    /// `omega_scale`^2 for a.
    pub scale: Vec<f64>,
    /// The frequency (rad/s) that scales velocities against displacements in `scale`.
    pub omega_scale: f64,
    /// Time step, s.
    pub dt: f64,
    /// The flow (v, a) at the orbit's start in scaled components (autonomous orbits): the
    /// eigenvector of the trivial multiplier.
    pub flow: Option<Vec<f64>>,
    /// A mode with fewer steps per cycle is not resolved ([`MIN_STEPS_PER_CYCLE`]).
    pub min_steps_per_cycle: f64,
}

impl MapContext {
    /// The largest mode frequency the step resolves, rad/s.
    pub fn omega_max(&self) -> f64 {
        std::f64::consts::TAU / (self.min_steps_per_cycle * self.dt)
    }
}

/// The multipliers of a monodromy matrix (square, finite) with their modes; `autonomous` takes
/// out the trivial one. Without a context every multiplier counts as resolved, the eigenvectors
/// are unscaled and the trivial multiplier is the one nearest 1.
pub fn multiplier_spectrum(
    monodromy: &Mat<f64>,
    autonomous: bool,
    ctx: Option<&MapContext>,
) -> Result<Spectrum> {
    decompose(monodromy, autonomous, ctx, false).map(|(s, _)| s)
}

/// [`multiplier_spectrum`], and the monodromy with the multipliers of its unresolved modes set
/// to 0 (None when every mode is resolved): `M~ = M - sum_u mu_u v_u w_u^T` over the unresolved
/// modes (v right and w left eigenvectors, `w^T v = 1`). Newton's method and the tangent of a
/// branch use it: the trapezoidal rule leaves an unresolved mode's multiplier near the unit
/// circle, which makes `M - I` nearly singular in directions that carry no physics (the
/// velocities of light DOFs on stiff springs); the differential equations damp such a mode to a
/// multiplier of ~exp(-zeta w T) ~ 0, which `M~` restores. The fixed point is the discrete map's
/// own; only the way to it and the branch's measured direction change.
pub fn regularized_monodromy(
    monodromy: &Mat<f64>,
    autonomous: bool,
    ctx: &MapContext,
) -> Result<(Spectrum, Option<Mat<f64>>)> {
    decompose(monodromy, autonomous, Some(ctx), true)
}

fn decompose(
    monodromy: &Mat<f64>,
    autonomous: bool,
    ctx: Option<&MapContext>,
    regularize: bool,
) -> Result<(Spectrum, Option<Mat<f64>>)> {
    let dim = monodromy.nrows();
    if dim == 0 || monodromy.ncols() != dim {
        return Err(Error::invalid(
            "monodromy",
            format!("{}x{}", dim, monodromy.ncols()),
            "must be square and non-empty",
        ));
    }
    if let Some(c) = ctx {
        if c.scale.len() != dim
            || c.n == 0
            || 2 * c.n > dim
            || !(c.dt.is_finite() && c.dt > 0.0)
            || !(c.omega_scale.is_finite() && c.omega_scale > 0.0)
        {
            return Err(Error::invalid(
                "context",
                dim,
                "the map context does not fit the monodromy",
            ));
        }
    }
    let (mu, v, _) = balanced_eigen_norm(monodromy)
        .map_err(|e| Error::no_convergence(Solver::Floquet, format!("Floquet multipliers: {e}")))?;
    let mut modes: Vec<Mode> = (0..dim)
        .map(|j| {
            let raw: Vec<c64> = (0..dim).map(|i| v[(i, j)]).collect();
            let (vector, omega, resolved) = match ctx {
                None => (unit(raw), f64::NAN, true),
                Some(c) => {
                    let z = unit(raw.iter().zip(&c.scale).map(|(x, s)| x / s).collect());
                    let nq = z[..c.n].iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
                    let nv = z[c.n..2 * c.n]
                        .iter()
                        .map(|x| x.norm_sqr())
                        .sum::<f64>()
                        .sqrt();
                    let omega = if nq > 0.0 {
                        c.omega_scale * nv / nq
                    } else {
                        f64::INFINITY
                    };
                    (z, omega, omega <= c.omega_max())
                }
            };
            Mode {
                value: mu[j],
                vector,
                omega,
                resolved,
                tol: MULTIPLIER_TOL,
            }
        })
        .collect();
    let modes_all: Vec<(c64, bool)> = modes.iter().map(|m| (m.value, m.resolved)).collect();
    let trivial = if autonomous {
        let near = |m: &Mode| (m.value - c64::new(1.0, 0.0)).norm();
        let flow = ctx.and_then(|c| c.flow.as_ref());
        let pick = match (flow, ctx) {
            (Some(f), Some(c)) => {
                // among the values near 1, the one whose displacements are the flow's (the
                // velocities at the start): the accelerations of stiff, light DOFs would
                // dominate a comparison of whole vectors
                let fq = &f[..c.n];
                let nf = fq.iter().map(|x| x * x).sum::<f64>().sqrt();
                modes
                    .iter()
                    .enumerate()
                    .filter(|(_, m)| near(m) < 0.5)
                    .map(|(i, m)| {
                        let zq = &m.vector[..c.n];
                        let nz = zq.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                        (
                            i,
                            zq.iter().zip(fq).map(|(z, x)| z * *x).sum::<c64>().norm()
                                / (nf * nz).max(f64::MIN_POSITIVE),
                        )
                    })
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(i, _)| i)
            }
            _ => None,
        };
        let i = pick.unwrap_or_else(|| {
            (0..modes.len())
                .min_by(|&a, &b| near(&modes[a]).total_cmp(&near(&modes[b])))
                .expect("non-empty")
        });
        Some(modes.remove(i))
    } else {
        None
    };
    let regular = if regularize {
        remove_unresolved(
            monodromy,
            &mu,
            &v,
            &modes_all.iter().map(|x| x.1).collect::<Vec<_>>(),
        )?
    } else {
        None
    };
    Ok((Spectrum::finish(true, modes, trivial, 0), regular))
}

/// `M - sum_u mu_u v_u w_u^T` over the unresolved eigenpairs u (`resolved[u]` false).
fn remove_unresolved(
    m: &Mat<f64>,
    mu: &[c64],
    v: &Mat<c64>,
    resolved: &[bool],
) -> Result<Option<Mat<f64>>> {
    let dim = m.nrows();
    let out: Vec<usize> = (0..dim).filter(|&k| !resolved[k]).collect();
    if out.is_empty() {
        return Ok(None);
    }
    // left eigenvectors: the rows of V^-1, from V^T y_k = e_k
    let vt = Mat::<c64>::from_fn(dim, dim, |i, j| v[(j, i)]);
    let lu = vt.partial_piv_lu();
    let rhs = Mat::<c64>::from_fn(dim, out.len(), |i, j| {
        if i == out[j] {
            c64::new(1.0, 0.0)
        } else {
            c64::new(0.0, 0.0)
        }
    });
    let y = lu.solve(&rhs);
    let mut r = m.clone();
    for (jj, &k) in out.iter().enumerate() {
        for i in 0..dim {
            let a = mu[k] * v[(i, k)];
            for l in 0..dim {
                r[(i, l)] -= (a * y[(l, jj)]).re;
            }
        }
    }
    if (0..dim).any(|j| (0..dim).any(|i| !r[(i, j)].is_finite())) {
        return Ok(None);
    }
    Ok(Some(r))
}

/// The eigenvalues of the linearized system `lambda^2 M + lambda D + K` for the linear analyses
/// (`linear_stability`, `modal`): [`pencil_spectrum`] with unit length scales, each pair then
/// from the better of the two transforms ([`refine_eigenpairs`]).
pub fn linear_spectrum(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>) -> Result<Spectrum> {
    let mut spectrum = pencil_spectrum(m, d, k, &vec![1.0; k.nrows()])?;
    refine_eigenpairs(m, d, k, &mut spectrum);
    Ok(spectrum)
}

/// Takes each eigenpair of `spectrum` (from [`pencil_spectrum`] of the same `m`, `d`, `k`, with
/// unit length scales) from the first-order matrix `A = [[0, I], [-M^-1 K, -M^-1 D]]` where
/// that pair has the smaller backward error in the quadratic pencil.
///
/// Why: the inverted pencil resolves the small eigenvalues (the bearing and whirl modes) to
/// their condition however stiff the shaft, but a large one only to about
/// `eps |B| |lambda - sigma|^2` (structural modes at 1e7 rad/s to 0.02 1/s), and a shifted one
/// (sigma = -1 where K is singular: a free rigid-body motion) worse; the balanced QR iteration
/// on A resolves every eigenvalue to about `eps |A|`, fine for the large ones and poor for the
/// small ones of a stiff, light shaft. Which is better is measured, not estimated: the backward
/// error `|T(lambda) x| / ((|lambda|^2 |M| + |lambda| |D| + |K|) |x|)` of each pair in
/// `T(lambda) = lambda^2 M + lambda D + K` (Tisseur, Linear Algebra Appl. 309, 2000), the pair
/// of A being the nearest unused value within 1e-4 of the pencil's (none where M is singular:
/// massless DOFs); a pair neither gives well is polished by Newton's method on T (at most 64
/// pairs, one complex LU of n x n per step). One more dense eigen decomposition of 2n and
/// O(n^2) per pair: for the linear analyses, not for the continuation's every point.
pub fn refine_eigenpairs(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>, spectrum: &mut Spectrum) {
    const MATCH: f64 = 1e-4;
    let n = k.nrows();
    if spectrum.discrete || n == 0 {
        return;
    }
    let (nm, nd, nk) = (norm1(m), norm1(d), norm1(k));
    // the backward error of (lambda, x) in T(lambda), x the displacement part of a state vector
    let backward = |lam: c64, x: &[c64]| {
        let nx: f64 = x.iter().map(|z| z.norm()).sum();
        let r = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        (lam * lam * m[(i, j)] + lam * d[(i, j)] + c64::new(k[(i, j)], 0.0)) * x[j]
                    })
                    .sum::<c64>()
                    .norm()
            })
            .sum::<f64>();
        let scale = (lam.norm_sqr() * nm + lam.norm() * nd + nk) * nx;
        if scale > 0.0 && scale.is_finite() {
            r / scale
        } else {
            f64::INFINITY
        }
    };
    // every finite pair, also one the pencil could not resolve (a shift of -1 on a rotor free
    // to tilt makes |B| huge, and the resolution with it): a pair that comes out with a
    // backward error of a few hundred roundings is resolved
    const POLISH_ABOVE: f64 = 500.0 * f64::EPSILON;
    if let Some((values, vectors, norm_a)) = first_order_eigen(m, d, k) {
        let mut used = vec![false; values.len()];
        for mode in spectrum.modes.iter_mut() {
            let nearest = values
                .iter()
                .enumerate()
                .filter(|(j, _)| !used[*j])
                .map(|(j, z)| (j, (z - mode.value).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1));
            let Some((j, dist)) = nearest else { continue };
            if dist > MATCH * mode.value.norm() {
                continue; // no value of A is this one
            }
            used[j] = true;
            let xa: Vec<c64> = (0..n).map(|i| vectors[(i, j)]).collect();
            let eta = backward(values[j], &xa);
            if eta < backward(mode.value, &mode.vector[..n]) {
                mode.resolved |= eta <= POLISH_ABOVE;
                mode.value = values[j];
                mode.vector = unit((0..2 * n).map(|i| vectors[(i, j)]).collect());
                mode.omega = values[j].norm();
                // the neutral band from A's rounding, as the pencil's from its own
                mode.tol = mode.tol.min(1e3 * f64::EPSILON * norm_a);
            }
        }
    }
    // a pair that neither transform gives to a backward error of a few hundred roundings (both
    // ill-conditioned: a light shaft on one bearing, free to tilt, needs the shift -1 and has
    // an ill-conditioned M; its translational mode was 7e-7 off) is polished by Newton's method
    // on T (inverse iteration with
    // T'(lambda) = 2 lambda M + D, quadratic convergence): one complex LU of n x n per step,
    // for the few such pairs only
    const MAX_POLISHED: usize = 64;
    let values: Vec<c64> = spectrum.modes.iter().map(|md| md.value).collect();
    let mut polished = 0;
    for idx in 0..spectrum.modes.len() {
        let mode = &spectrum.modes[idx];
        if polished >= MAX_POLISHED {
            break;
        }
        let eta = backward(mode.value, &mode.vector[..n]);
        if eta <= POLISH_ABOVE {
            continue;
        }
        polished += 1;
        let gap = values
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != idx)
            .map(|(_, z)| (z - mode.value).norm())
            .fold(f64::INFINITY, f64::min);
        if let Some((lam, x)) = newton_polish(m, d, k, mode.value, &mode.vector[..n]) {
            // kept if better and not gone to a neighbour
            let eta_new = backward(lam, &x);
            if (lam - mode.value).norm() <= gap / 3.0 && eta_new < eta {
                let mode = &mut spectrum.modes[idx];
                mode.resolved |= eta_new <= POLISH_ABOVE;
                let mut v = x.clone();
                v.extend(x.iter().map(|z| lam * z));
                mode.vector = unit(v);
                mode.value = lam;
                mode.omega = lam.norm();
            }
        }
    }
    let modes = std::mem::take(&mut spectrum.modes);
    let trivial = spectrum.trivial.take();
    *spectrum = Spectrum::finish(false, modes, trivial, spectrum.infinite);
}

/// The eigenvalues, eigenvectors and balanced norm of `A = [[0, I], [-M^-1 K, -M^-1 D]]`; None
/// where M is singular (a massless DOF) or the QR iteration fails.
fn first_order_eigen(
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
) -> Option<(Vec<c64>, Mat<c64>, f64)> {
    let n = k.nrows();
    let lu = m.partial_piv_lu();
    let mk = solve_checked(&lu, m, k, 1e-8)?;
    let md = lu.solve(d);
    if !all_finite(&md) {
        return None;
    }
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(i == j - n),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -md[(i - n, j - n)],
    });
    balanced_eigen_norm(&a).ok()
}

/// Newton's method on `T(lambda) x = 0` from (lam0, x0): `T(lambda) u = T'(lambda) x`,
/// `lambda -= (c^H x) / (c^H u)`, `x = u / (c^H u)` with c = x0 (at most 4 steps).
fn newton_polish(
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    lam0: c64,
    x0: &[c64],
) -> Option<(c64, Vec<c64>)> {
    let n = k.nrows();
    let mut x = unit(x0.to_vec());
    let c = x.clone();
    let mut lam = lam0;
    for _ in 0..4 {
        let t = Mat::from_fn(n, n, |i, j| {
            lam * lam * m[(i, j)] + lam * d[(i, j)] + c64::new(k[(i, j)], 0.0)
        });
        let tp_x = Mat::from_fn(n, 1, |i, _| {
            (0..n)
                .map(|j| (lam * 2.0 * m[(i, j)] + c64::new(d[(i, j)], 0.0)) * x[j])
                .sum::<c64>()
        });
        let u = t.partial_piv_lu().solve(&tp_x);
        let cu: c64 = (0..n).map(|i| c[i].conj() * u[(i, 0)]).sum();
        let cx: c64 = (0..n).map(|i| c[i].conj() * x[i]).sum();
        if !(cu.is_finite() && cu.norm() > 0.0) {
            break; // T(lambda) singular to rounding: lambda is an eigenvalue
        }
        let step = cx / cu;
        lam -= step;
        x = (0..n).map(|i| u[(i, 0)] / cu).collect();
        if !(lam.is_finite() && x.iter().all(|z| z.is_finite())) {
            return None;
        }
        if step.norm() <= 4.0 * f64::EPSILON * lam.norm() {
            break;
        }
    }
    Some((lam, x))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of n masses between springs, two of them stiff and light (a stiff shaft's
    /// journals), with damping: the pencil's eigenvalues against those of the explicit
    /// first-order matrix computed in extended care (same matrix, far better conditioned pieces
    /// tested one by one), and a massless DOF dropped as an infinite eigenvalue.
    #[test]
    fn the_inverted_pencil_keeps_the_soft_modes_of_a_stiff_light_system() {
        // 3 DOFs: a 20 kg mass between two 1e-8 kg journals, shaft springs 1e14 N/m, films
        // 1e6 N/m with 1e3 N s/m (the soft modes: sqrt(2e6 / 20) ~ 316 rad/s)
        let (ks, kf, cf, mj, md) = (1e14, 1e6, 1e3, 1e-8, 20.0);
        let k = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) | (2, 2) => ks + kf,
            (1, 1) => 2.0 * ks,
            (0, 1) | (1, 0) | (1, 2) | (2, 1) => -ks,
            _ => 0.0,
        });
        let d = Mat::from_fn(3, 3, |i, j| if i == j && i != 1 { cf } else { 0.0 });
        let m = Mat::from_fn(3, 3, |i, j| {
            if i == j {
                if i == 1 {
                    md
                } else {
                    mj
                }
            } else {
                0.0
            }
        });
        let sp = pencil_spectrum(&m, &d, &k, &[1e-4; 3]).unwrap();
        // the rigid limit: 20 kg on two films, m s^2 + 2 cf s + 2 kf = 0
        let (a, b, c) = (md, 2.0 * cf, 2.0 * kf);
        let rigid = c64::new(-b / (2.0 * a), (4.0 * a * c - b * b).sqrt() / (2.0 * a));
        let got = sp
            .modes
            .iter()
            .map(|m| m.value)
            .find(|z| z.im > 0.0 && z.norm() < 1e3)
            .expect("the soft pair");
        // the shaft's compliance moves it by kf / ks ~ 1e-8
        assert!(
            (got - rigid).norm() < 1e-7 * rigid.norm(),
            "{got:?} vs {rigid:?}"
        );
        assert!(
            sp.stable() && sp.modes.len() == 6,
            "{:?}",
            sp.modes.iter().map(|m| m.value).collect::<Vec<_>>()
        );
        // the first-order matrix through M^-1 misplaces the soft pair by far more
        let lu = m.partial_piv_lu();
        let (mk, md_) = (lu.solve(&k), lu.solve(&d));
        let a = Mat::from_fn(6, 6, |i, j| match (i < 3, j < 3) {
            (true, true) => 0.0,
            (true, false) => f64::from(i + 3 == j),
            (false, true) => -mk[(i - 3, j)],
            (false, false) => -md_[(i - 3, j - 3)],
        });
        let plain = a.eigenvalues().unwrap();
        let near = plain
            .iter()
            .map(|z| (z - rigid).norm())
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "soft pair: pencil error {:.1e}, first-order matrix {:.1e} (1/s)",
            (got - rigid).norm(),
            near
        );
        // massless journals: their relaxations (lambda ~ -(ks + kf) / cf) and, without damping,
        // the infinite eigenvalues of algebraic DOFs lie beyond the solve's resolution: kept out
        // of the verdict, the soft pair unchanged
        let m0 = Mat::from_fn(3, 3, |i, j| if i == j && i == 1 { md } else { 0.0 });
        for dd in [d.clone(), Mat::zeros(3, 3)] {
            let sp0 = pencil_spectrum(&m0, &dd, &k, &[1e-4; 3]).unwrap();
            let soft: Vec<_> = sp0.modes.iter().filter(|m| m.resolved).collect();
            assert_eq!(
                soft.len(),
                2,
                "{:?}",
                sp0.modes
                    .iter()
                    .map(|m| (m.value, m.resolved))
                    .collect::<Vec<_>>()
            );
            let got0 = soft
                .iter()
                .map(|m| m.value)
                .find(|z| z.im > 0.0)
                .expect("the soft pair");
            let want = if dd[(0, 0)] > 0.0 {
                rigid
            } else {
                c64::new(0.0, (2.0 * kf * ks / (ks + kf) / md).sqrt())
            };
            assert!(
                (got0 - want).norm() < 1e-7 * want.norm(),
                "{got0:?} vs {want:?}"
            );
            assert!(sp0.stable());
        }
    }

    #[test]
    fn a_singular_stiffness_shifts_and_an_undamped_mode_is_neutral() {
        // a free mass on a damper (K singular: lambda = 0 and -2) and an undamped oscillator
        let k = Mat::from_fn(2, 2, |i, j| if i == j && i == 1 { 4.0 } else { 0.0 });
        let d = Mat::from_fn(2, 2, |i, j| if i == j && i == 0 { 2.0 } else { 0.0 });
        let m = Mat::<f64>::identity(2, 2);
        let sp = pencil_spectrum(&m, &d, &k, &[1.0, 1.0]).unwrap();
        let vals = sp.values();
        assert_eq!(vals.len(), 4);
        assert!(
            vals.iter().any(|z| (z - c64::new(0.0, 2.0)).norm() < 1e-12),
            "{vals:?}"
        );
        assert!(
            vals.iter().any(|z| z.norm() < 1e-12) && vals.iter().any(|z| (z + 2.0).norm() < 1e-12),
            "{vals:?}"
        );
        // the undamped pair has Re ~ 0 to rounding: on the boundary, not unstable
        assert_eq!(sp.unstable, 0, "{:?}", sp.modes);
        assert!(
            pencil_spectrum(&m, &d, &Mat::from_fn(2, 2, |_, _| f64::NAN), &[1.0, 1.0]).is_err()
        );
    }
}
