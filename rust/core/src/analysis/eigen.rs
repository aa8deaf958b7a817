//! Eigenvalues and eigenvectors of nonsymmetric matrices whose rows and columns span many orders
//! of magnitude: the first-order matrix of a stiff shaft on soft films (eigenvalues from 1e2 to
//! 1e6 1/s and more), monodromy matrices on (q, v). Both are balanced first; without it the
//! error of the small eigenvalues scales with the largest ones (on the overhung example rotor
//! the unbalanced QR iteration puts structural modes at 5e5 rad/s into the right half-plane).

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::error::{Error, Result, Solver};

/// Balancing of a square matrix (Parlett & Reinsch, Numer. Math. 13, 1969): `B = D^-1 A D` with
/// D a diagonal of powers of 2 that equalizes the norms of every row and column, and D. The
/// eigenvalues of B are those of A, computed far more accurately when A mixes very different
/// scales; an eigenvector w of B is `D^-1` times one of A (`A (D w) = lambda (D w)`).
pub fn balance(a: &Mat<f64>) -> (Mat<f64>, Vec<f64>) {
    let m = a.nrows();
    let mut b = a.clone();
    let mut d = vec![1.0; m];
    for _ in 0..100 {
        let mut done = true;
        for i in 0..m {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..m {
                if j != i {
                    c += b[(j, i)].abs();
                    r += b[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !(c.is_finite() && r.is_finite()) {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..m {
                    b[(i, j)] /= f;
                    b[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    (b, d)
}

/// The eigenvalues of `a` (square, finite), from its balanced form.
pub fn balanced_eigenvalues(a: &Mat<f64>) -> Result<Vec<c64>> {
    check(a)?;
    balance(a).0.eigenvalues().map_err(|e| {
        Error::no_convergence(
            Solver::Eigen,
            format!("eigenvalues: the QR iteration failed ({e:?})"),
        )
    })
}

/// The eigenvalues of `a` (square, finite) and its right eigenvectors (columns, each of unit
/// 2-norm), from its balanced form: `B = D^-1 A D`, `B w = lambda w`, `v = D w`.
pub fn balanced_eigen(a: &Mat<f64>) -> Result<(Vec<c64>, Mat<c64>)> {
    balanced_eigen_norm(a).map(|(s, v, _)| (s, v))
}

/// [`balanced_eigen`] and the 1-norm of the balanced matrix: a backward-stable QR iteration
/// computes the eigenvalues of a matrix within about `eps` times this norm of it, the scale of
/// the absolute error of every eigenvalue (times its condition number).
pub fn balanced_eigen_norm(a: &Mat<f64>) -> Result<(Vec<c64>, Mat<c64>, f64)> {
    check(a)?;
    let (b, d) = balance(a);
    let evd = b.eigen().map_err(|e| {
        Error::no_convergence(
            Solver::Eigen,
            format!("eigenvectors: the QR iteration failed ({e:?})"),
        )
    })?;
    let (s, w) = (evd.S(), evd.U());
    let m = a.nrows();
    let mut w = w.to_owned();
    // faer's vectors of a repeated eigenvalue (two identical decoupled modes) can be far off:
    // those are recomputed by inverse iteration at a slightly shifted eigenvalue
    let norm_b = (0..m)
        .map(|j| (0..m).map(|i| b[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let bc = Mat::<c64>::from_fn(m, m, |i, j| c64::new(b[(i, j)], 0.0));
    for j in 0..m {
        let lam = s[j];
        let residual = |w: &Mat<c64>| {
            let nw = (0..m).map(|i| w[(i, j)].norm_sqr()).sum::<f64>().sqrt();
            (0..m)
                .map(|i| {
                    ((0..m).map(|l| bc[(i, l)] * w[(l, j)]).sum::<c64>() - lam * w[(i, j)])
                        .norm_sqr()
                })
                .sum::<f64>()
                .sqrt()
                / nw.max(f64::MIN_POSITIVE)
        };
        if residual(&w) <= 1e-12 * norm_b {
            continue;
        }
        let shift = lam + c64::new(1e-13 * norm_b, 1e-13 * norm_b);
        let lu = Mat::<c64>::from_fn(m, m, |i, l| {
            bc[(i, l)] - if i == l { shift } else { c64::new(0.0, 0.0) }
        })
        .partial_piv_lu();
        let mut x = Mat::<c64>::from_fn(m, 1, |i, _| {
            c64::new(1.0 + (i % 7) as f64 / 7.0, (i % 3) as f64 / 3.0)
        });
        for _ in 0..3 {
            x = lu.solve(&x);
            let nx = (0..m).map(|i| x[(i, 0)].norm_sqr()).sum::<f64>().sqrt();
            if !(nx.is_finite() && nx > 0.0) {
                return Err(Error::no_convergence(
                    Solver::Eigen,
                    "eigenvectors: inverse iteration failed",
                ));
            }
            for i in 0..m {
                x[(i, 0)] /= nx;
            }
        }
        for i in 0..m {
            w[(i, j)] = x[(i, 0)];
        }
    }
    let mut v = Mat::<c64>::from_fn(m, m, |i, j| w[(i, j)] * d[i]);
    for j in 0..m {
        let norm = (0..m).map(|i| v[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        if norm > 0.0 {
            for i in 0..m {
                v[(i, j)] /= norm;
            }
        }
    }
    Ok(((0..m).map(|i| s[i]).collect(), v, norm_b))
}

fn check(a: &Mat<f64>) -> Result<()> {
    let m = a.nrows();
    if m == 0 || a.ncols() != m {
        return Err(Error::invalid(
            "matrix",
            format!("{}x{}", m, a.ncols()),
            "must be square and non-empty",
        ));
    }
    if (0..m).any(|j| (0..m).any(|i| !a[(i, j)].is_finite())) {
        return Err(Error::invalid(
            "matrix",
            "non-finite",
            "every entry must be finite",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `D Q S Q^T D^-1`: S block-diagonal with the pairs `a +- i b` (|lambda| from 1e2 to 1e6),
    /// Q a product of Householder reflections, D a diagonal from 1e-5 to 1e5 (a first-order
    /// system on (q, v) in SI units is scaled like this), and the pairs.
    fn scaled_matrix() -> (Mat<f64>, Vec<c64>) {
        let m = 12;
        let pairs = [
            (-0.5, 120.0),
            (3.0, 480.0),
            (-20.0, 2.5e3),
            (-1e2, 1.1e4),
            (-4e2, 9e4),
            (-1e3, 1e6),
        ];
        let mut s = Mat::<f64>::zeros(m, m);
        let mut want = vec![];
        for (k, &(a, b)) in pairs.iter().enumerate() {
            let i = 2 * k;
            s[(i, i)] = a;
            s[(i + 1, i + 1)] = a;
            s[(i, i + 1)] = b;
            s[(i + 1, i)] = -b;
            want.push(c64::new(a, b));
            want.push(c64::new(a, -b));
        }
        let mut q = Mat::<f64>::identity(m, m);
        for r in 0..3 {
            let u: Vec<f64> = (0..m)
                .map(|i| ((i * 7 + r * 3) % 11) as f64 - 4.5)
                .collect();
            let uu: f64 = u.iter().map(|v| v * v).sum();
            let h = Mat::<f64>::from_fn(m, m, |i, j| f64::from(i == j) - 2.0 * u[i] * u[j] / uu);
            q = &h * &q;
        }
        let d: Vec<f64> = (0..m).map(|i| 10f64.powi(i as i32 - 5)).collect();
        let qsq = &q * &s * q.transpose();
        (Mat::from_fn(m, m, |i, j| d[i] * qsq[(i, j)] / d[j]), want)
    }

    fn worst(got: &[c64], want: &[c64]) -> f64 {
        want.iter()
            .map(|w| {
                got.iter()
                    .map(|z| (z - w).norm())
                    .fold(f64::INFINITY, f64::min)
                    / w.norm()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn balanced_eigenpairs_of_a_badly_scaled_matrix_against_its_construction() {
        let (a, want) = scaled_matrix();
        let (values, vectors) = balanced_eigen(&a).unwrap();
        let err = worst(&values, &want);
        let plain = worst(&a.eigenvalues().unwrap(), &want);
        eprintln!("relative eigenvalue error: balanced {err:.1e}, unbalanced {plain:.1e}");
        assert!(err < 1e-12, "{err:e}");
        assert_eq!(balanced_eigenvalues(&a).unwrap(), values);
        // A v = lambda v for every pair, relative to |lambda| (not to |A|, which the unbalanced
        // iteration meets too), and unit vectors
        let m = a.nrows();
        for (j, lam) in values.iter().enumerate() {
            let v = vectors.col(j);
            let res = (0..m)
                .map(|i| ((0..m).map(|l| v[l] * a[(i, l)]).sum::<c64>() - lam * v[i]).norm_sqr())
                .sum::<f64>()
                .sqrt();
            let norm = (0..m).map(|i| v[i].norm_sqr()).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-14, "{norm}");
            assert!(res < 1e-10 * lam.norm(), "lambda {lam:?}: residual {res:e}");
        }
    }

    #[test]
    fn balancing_is_a_diagonal_similarity() {
        let (a, _) = scaled_matrix();
        let (b, d) = balance(&a);
        let m = a.nrows();
        for i in 0..m {
            assert_eq!(d[i].log2().fract(), 0.0, "powers of 2");
            for j in 0..m {
                // B = D^-1 A D exactly (powers of 2)
                assert_eq!(b[(i, j)], a[(i, j)] * d[j] / d[i]);
            }
        }
        assert!(balanced_eigen(&Mat::<f64>::zeros(2, 3)).is_err());
        let mut nan = a.clone();
        nan[(0, 1)] = f64::NAN;
        assert!(balanced_eigenvalues(&nan).is_err());
    }
}
