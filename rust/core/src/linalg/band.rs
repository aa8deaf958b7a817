//! Band matrices: products in diagonal storage and the LU factorization with partial pivoting
//! inside the band (LAPACK's `gbtf2`/`gbtrs`, Golub & Van Loan 2013, sec. 4.3), with a fast
//! solve in row form when no row was swapped (the usual case for the effective matrix of an
//! implicit step, whose symmetric part is dominated by the mass term).

use super::order::Ordering;
use super::sparse::SparseMatrix;

/// A square band matrix of half bandwidth `b` (in a given numbering), by diagonals: diagonal
/// `k` (0..2b+1) holds `A[i, i + k - b]` at position i (0 outside the matrix).
#[derive(Debug, Clone)]
pub struct BandMatrix {
    n: usize,
    b: usize,
    d: Vec<f64>,
}

impl BandMatrix {
    /// `sum_t alpha_t A_t` in the numbering `ord` (entries outside the band panic: the band must
    /// come from the patterns of the terms).
    pub fn from_sparse(terms: &[(f64, &SparseMatrix)], ord: &Ordering, b: usize) -> Self {
        let n = ord.len();
        let mut d = vec![0.0; (2 * b + 1) * n];
        for &(alpha, a) in terms {
            for (i, j, v) in a.iter() {
                let (pi, pj) = (ord.new_of(i), ord.new_of(j));
                let k = (pj + b)
                    .checked_sub(pi)
                    .filter(|k| *k <= 2 * b)
                    .expect("entry outside the band");
                d[k * n + pi] += alpha * v;
            }
        }
        BandMatrix { n, b, d }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Half bandwidth.
    pub fn b(&self) -> usize {
        self.b
    }

    /// y = A x (+ y when `ACC`), with `xp` the input padded by b zeros at both ends (length
    /// n + 2b, xp[b + i] = x_i).
    #[inline(always)]
    pub fn mul_padded<const ACC: bool>(&self, y: &mut [f64], xp: &[f64]) {
        let (n, b) = (self.n, self.b);
        let y = &mut y[..n];
        if !ACC {
            y.fill(0.0);
        }
        for k in 0..2 * b + 1 {
            let dk = &self.d[k * n..(k + 1) * n];
            let xk = &xp[k..k + n];
            for i in 0..n {
                y[i] += dk[i] * xk[i];
            }
        }
    }

    /// y = A xa + B xb for two matrices of the same band (padded inputs as [`Self::mul_padded`]).
    #[inline(always)]
    pub fn mul2_padded(y: &mut [f64], a: &BandMatrix, xa: &[f64], bm: &BandMatrix, xb: &[f64]) {
        let (n, b) = (a.n, a.b);
        debug_assert_eq!((bm.n, bm.b), (n, b));
        let y = &mut y[..n];
        y.fill(0.0);
        for k in 0..2 * b + 1 {
            let (ak, bk) = (&a.d[k * n..(k + 1) * n], &bm.d[k * n..(k + 1) * n]);
            let (xak, xbk) = (&xa[k..k + n], &xb[k..k + n]);
            for i in 0..n {
                y[i] += ak[i] * xak[i] + bk[i] * xbk[i];
            }
        }
    }

    /// Y += alpha A X for a row-major X, Y (n rows of `cols` values).
    pub fn mul_rows_add(&self, y: &mut [f64], alpha: f64, x: &[f64], cols: usize) {
        let (n, b) = (self.n, self.b);
        for i in 0..n {
            let yi = &mut y[i * cols..(i + 1) * cols];
            for k in 0..2 * b + 1 {
                let a = self.d[k * n + i];
                if a == 0.0 {
                    continue;
                }
                let j = i + k - b;
                let xj = &x[j * cols..(j + 1) * cols];
                let s = alpha * a;
                for (u, v) in yi.iter_mut().zip(xj) {
                    *u += s * v;
                }
            }
        }
    }
}

/// Row width of the fast solve's factors for half bandwidths (kl, ku): 8 up to 8 (one fixed-size
/// kernel, the usual case: 4 DOFs per node give 7), else the larger of the two.
pub fn row_width(kl: usize, ku: usize) -> usize {
    kl.max(ku).max(8)
}

/// The factorization failed: a zero (or non-finite) pivot in column `column`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularPivot {
    pub column: usize,
}

/// LU factors of a band matrix with partial pivoting (lower bandwidth kl, upper ku; U has
/// bandwidth kl + ku after row swaps).
#[derive(Debug, Clone)]
pub struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// LAPACK band layout: column j, row i at j ldab + (kl + ku + i - j) (U), multipliers of
    /// column j below at rows j + 1 ..= j + kl
    ab: Vec<f64>,
    ldab: usize,
    ipiv: Vec<usize>,
    /// no row was swapped: the row-form factors below are used
    fast: bool,
    /// row width of the fast path's factors ([`row_width`])
    w: usize,
    /// fast path: row i holds L[i, i - w + k] (k = 0..w; 0 outside the band and the matrix)
    lrow: Vec<f64>,
    /// fast path: row i holds U[i, i + 1 + k] / U[i, i] (k = 0..w; 0 outside)
    urow: Vec<f64>,
    dinv: Vec<f64>,
}

impl BandLu {
    /// Factorize the n x n band matrix whose entries are given by `fill(set)`: `set(i, j, v)`
    /// adds v at (i, j), |i - j| within (kl, ku).
    pub fn factor(
        n: usize,
        kl: usize,
        ku: usize,
        fill: impl FnOnce(&mut dyn FnMut(usize, usize, f64)),
    ) -> Result<BandLu, SingularPivot> {
        Self::factor_with(n, kl, ku, true, fill)
    }

    /// [`Self::factor`] without row swaps when `pivoting` is false: stable for a matrix whose
    /// symmetric part is positive definite and dominates its skew part (Golub & Van Loan 2013,
    /// sec. 4.4.4), as the effective matrix of an implicit step (a0 M + a1 (C + w G) + K) and M.
    /// Partial pivoting would swap rows there only because translations and rotations have
    /// different units. Refused (`SingularPivot`) when the factors grow by more than 1e8 over the
    /// matrix, so that the caller can factorize again with pivoting.
    pub fn factor_with(
        n: usize,
        kl: usize,
        ku: usize,
        pivoting: bool,
        fill: impl FnOnce(&mut dyn FnMut(usize, usize, f64)),
    ) -> Result<BandLu, SingularPivot> {
        let ldab = 2 * kl + ku + 1;
        let kv = kl + ku;
        let mut ab = vec![0.0; ldab * n];
        fill(&mut |i: usize, j: usize, v: f64| {
            assert!(
                i <= j + kl && j <= i + ku,
                "entry ({i}, {j}) outside the band ({kl}, {ku})"
            );
            ab[j * ldab + kv + i - j] += v;
        });
        let at = |i: usize, j: usize| j * ldab + kv + i - j;
        let amax = ab.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut ipiv = vec![0usize; n];
        let mut ju = 0usize;
        let mut fast = true;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let mut p = 0;
            let mut best = ab[at(j, j)].abs();
            if pivoting {
                for i in 1..=km {
                    let v = ab[at(j + i, j)].abs();
                    if v > best {
                        best = v;
                        p = i;
                    }
                }
            } else if best <= 1e-14 * amax {
                return Err(SingularPivot { column: j });
            }
            if best == 0.0 || !best.is_finite() {
                return Err(SingularPivot { column: j });
            }
            ipiv[j] = j + p;
            ju = ju.max((j + ku + p).min(n - 1));
            if p != 0 {
                fast = false;
                for c in j..=ju {
                    ab.swap(at(j + p, c), at(j, c));
                }
            }
            let inv = 1.0 / ab[at(j, j)];
            for i in 1..=km {
                ab[at(j + i, j)] *= inv;
            }
            for c in j + 1..=ju {
                let u = ab[at(j, c)];
                if u != 0.0 {
                    for i in 1..=km {
                        ab[at(j + i, c)] -= ab[at(j + i, j)] * u;
                    }
                }
            }
        }
        if !pivoting && ab.iter().any(|v| v.abs() > 1e8 * amax) {
            return Err(SingularPivot { column: n });
        }
        let mut lu = BandLu {
            n,
            kl,
            ku,
            ab,
            ldab,
            ipiv,
            fast,
            w: row_width(kl, ku),
            lrow: vec![],
            urow: vec![],
            dinv: vec![],
        };
        if fast {
            lu.make_rows();
        }
        Ok(lu)
    }

    #[allow(clippy::needless_range_loop)]
    fn make_rows(&mut self) {
        let (n, kl, ku, w) = (self.n, self.kl, self.ku, self.w);
        let kv = kl + ku;
        let at = |i: usize, j: usize| j * self.ldab + kv + i - j;
        let mut lrow = vec![0.0; n * w];
        let mut urow = vec![0.0; n * w];
        let mut dinv = vec![0.0; n];
        for i in 0..n {
            for k in 0..w {
                // L[i, j], j = i - w + k, inside the band and the matrix
                if let Some(j) = (i + k).checked_sub(w) {
                    if i - j <= kl {
                        lrow[i * w + k] = self.ab[at(i, j)];
                    }
                }
            }
            let d = 1.0 / self.ab[at(i, i)];
            dinv[i] = d;
            for k in 0..w.min(ku) {
                let j = i + 1 + k;
                if j < n {
                    urow[i * w + k] = self.ab[at(i, j)] * d;
                }
            }
        }
        (self.lrow, self.urow, self.dinv) = (lrow, urow, dinv);
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// True when the factorization needed no row swaps.
    pub fn unpivoted(&self) -> bool {
        self.fast
    }

    /// Length of the work vector of [`Self::solve_padded`]: n + 2 [`Self::pad`].
    pub fn padded_len(&self) -> usize {
        self.n + 2 * self.w
    }

    /// Offset of the solution inside the padded work vector ([`row_width`]).
    pub fn pad(&self) -> usize {
        self.w
    }

    /// Solve in place on `v` (length [`Self::padded_len`]) holding the right-hand side at
    /// `v[pad..pad + n]`; the first and the last `pad` values must be zero (they stay zero).
    #[inline(always)]
    pub fn solve_padded(&self, v: &mut [f64]) {
        let (n, w) = (self.n, self.w);
        if !self.fast {
            self.solve_pivoted(&mut v[w..w + n]);
        } else if w == 8 {
            self.solve_rows8(&mut v[..n + 16]);
        } else {
            self.solve_rows_any(&mut v[..n + 2 * w]);
        }
    }

    /// The row-form solve for rows of 8: the terms of the older unknowns are summed as a tree
    /// off the critical path; the newest unknown enters last, so that one row waits on the one
    /// before it for a multiply and a subtraction only.
    #[inline(always)]
    fn solve_rows8(&self, v: &mut [f64]) {
        let n = self.n;
        let (lrow, urow, dinv) = (&self.lrow[..n * 8], &self.urow[..n * 8], &self.dinv[..n]);
        for i in 0..n {
            let l: &[f64; 8] = lrow[i * 8..i * 8 + 8].try_into().expect("8");
            let y: &[f64; 8] = v[i..i + 8].try_into().expect("8");
            let old = ((l[0] * y[0] + l[1] * y[1]) + (l[2] * y[2] + l[3] * y[3]))
                + ((l[4] * y[4] + l[5] * y[5]) + l[6] * y[6]);
            v[8 + i] = (v[8 + i] - old) - l[7] * y[7];
        }
        for i in (0..n).rev() {
            let u: &[f64; 8] = urow[i * 8..i * 8 + 8].try_into().expect("8");
            let x: &[f64; 8] = v[9 + i..17 + i].try_into().expect("8");
            let old = ((u[7] * x[7] + u[6] * x[6]) + (u[5] * x[5] + u[4] * x[4]))
                + ((u[3] * x[3] + u[2] * x[2]) + u[1] * x[1]);
            v[8 + i] = (v[8 + i] * dinv[i] - old) - u[0] * x[0];
        }
    }

    /// The row-form solve for any row width.
    #[allow(clippy::needless_range_loop)]
    fn solve_rows_any(&self, v: &mut [f64]) {
        let (n, w) = (self.n, self.w);
        for i in 0..n {
            let l = &self.lrow[i * w..(i + 1) * w];
            let mut acc = v[w + i];
            for k in 0..w {
                acc -= l[k] * v[i + k];
            }
            v[w + i] = acc;
        }
        for i in (0..n).rev() {
            let u = &self.urow[i * w..(i + 1) * w];
            let mut acc = v[w + i] * self.dinv[i];
            for k in (0..w).rev() {
                acc -= u[k] * v[w + i + 1 + k];
            }
            v[w + i] = acc;
        }
    }

    /// Solve in place (any pivoting).
    pub fn solve(&self, x: &mut [f64]) {
        if self.fast {
            let (p, n) = (self.pad(), self.n);
            let mut w = vec![0.0; self.padded_len()];
            w[p..p + n].copy_from_slice(x);
            self.solve_padded(&mut w);
            x.copy_from_slice(&w[p..p + n]);
        } else {
            self.solve_pivoted(x);
        }
    }

    /// `gbtrs`: the row swaps and multipliers column by column, then U.
    #[allow(clippy::needless_range_loop)]
    fn solve_pivoted(&self, x: &mut [f64]) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let kv = kl + ku;
        let at = |i: usize, j: usize| j * self.ldab + kv + i - j;
        for j in 0..n {
            let p = self.ipiv[j];
            if p != j {
                x.swap(p, j);
            }
            let xj = x[j];
            for i in 1..=kl.min(n - 1 - j) {
                x[j + i] -= self.ab[at(j + i, j)] * xj;
            }
        }
        for j in (0..n).rev() {
            x[j] /= self.ab[at(j, j)];
            let xj = x[j];
            for i in j.saturating_sub(kv)..j {
                x[i] -= self.ab[at(i, j)] * xj;
            }
        }
    }

    /// Solve for a row-major right-hand side X (n rows of `cols` values), in place.
    pub fn solve_rows(&self, x: &mut [f64], cols: usize) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let kv = kl + ku;
        let at = |i: usize, j: usize| j * self.ldab + kv + i - j;
        let row_axpy = |x: &mut [f64], dst: usize, src: usize, a: f64| {
            if a == 0.0 {
                return;
            }
            let (d, s) = if dst > src {
                let (lo, hi) = x.split_at_mut(dst * cols);
                (&mut hi[..cols], &lo[src * cols..(src + 1) * cols])
            } else {
                let (lo, hi) = x.split_at_mut(src * cols);
                (&mut lo[dst * cols..(dst + 1) * cols], &hi[..cols])
            };
            for (u, v) in d.iter_mut().zip(s) {
                *u -= a * v;
            }
        };
        for j in 0..n {
            let p = self.ipiv[j];
            if p != j {
                for c in 0..cols {
                    x.swap(p * cols + c, j * cols + c);
                }
            }
            for i in 1..=kl.min(n - 1 - j) {
                row_axpy(x, j + i, j, self.ab[at(j + i, j)]);
            }
        }
        for j in (0..n).rev() {
            let d = 1.0 / self.ab[at(j, j)];
            x[j * cols..(j + 1) * cols].iter_mut().for_each(|v| *v *= d);
            for i in j.saturating_sub(kv)..j {
                row_axpy(x, i, j, self.ab[at(i, j)]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::Mat;

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    /// A random band matrix; `dominant` makes its diagonal dominate (no pivoting needed).
    fn band(n: usize, kl: usize, ku: usize, dominant: bool, seed: &mut u64) -> Mat<f64> {
        Mat::from_fn(n, n, |i, j| {
            if i > j + kl || j > i + ku {
                0.0
            } else if i == j && dominant {
                10.0 + rnd(seed)
            } else {
                rnd(seed)
            }
        })
    }

    fn check(a: &Mat<f64>, kl: usize, ku: usize, expect_fast: bool) {
        let n = a.nrows();
        let lu = BandLu::factor(n, kl, ku, |set| {
            for i in 0..n {
                for j in 0..n {
                    if a[(i, j)] != 0.0 {
                        set(i, j, a[(i, j)]);
                    }
                }
            }
        })
        .unwrap();
        assert_eq!(lu.unpivoted(), expect_fast);
        let mut seed = 7u64;
        let x: Vec<f64> = (0..n).map(|_| rnd(&mut seed)).collect();
        let b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[(i, j)] * x[j]).sum())
            .collect();
        let mut y = b.clone();
        lu.solve(&mut y);
        // reference: faer's dense LU with partial pivoting
        let mut r = Mat::from_fn(n, 1, |i, _| b[i]);
        a.partial_piv_lu().solve_in_place(r.as_mut());
        for i in 0..n {
            assert!((y[i] - x[i]).abs() < 1e-10, "row {i}: {} vs {}", y[i], x[i]);
            assert!((y[i] - r[(i, 0)]).abs() < 1e-11);
        }
        // three right-hand sides row-major
        let cols = 3;
        let mut xr = vec![0.0; n * cols];
        for i in 0..n {
            for c in 0..cols {
                xr[i * cols + c] = b[i] * (c + 1) as f64;
            }
        }
        lu.solve_rows(&mut xr, cols);
        for i in 0..n {
            for c in 0..cols {
                assert!((xr[i * cols + c] - (c + 1) as f64 * x[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn band_lu_solves_like_the_dense_lu() {
        let mut seed = 1u64;
        for &(n, kl, ku) in &[
            (1, 0, 0),
            (5, 1, 1),
            (30, 7, 7),
            (40, 3, 5),
            (25, 6, 2),
            (9, 8, 8),
            (40, 11, 9),
            (12, 2, 10),
        ] {
            check(&band(n, kl, ku, true, &mut seed), kl, ku, true);
            // without dominance partial pivoting swaps rows
            let a = band(n, kl, ku, false, &mut seed);
            if n > 1 && kl > 0 {
                check(&a, kl, ku, false);
            }
        }
    }

    #[test]
    fn unpivoted_factors_solve_dominant_systems_and_refuse_growth() {
        let mut seed = 5u64;
        let (n, b) = (30, 5);
        let a = band(n, b, b, true, &mut seed);
        let fill = |set: &mut dyn FnMut(usize, usize, f64)| {
            for i in 0..n {
                for j in 0..n {
                    if a[(i, j)] != 0.0 {
                        set(i, j, a[(i, j)]);
                    }
                }
            }
        };
        let lu = BandLu::factor_with(n, b, b, false, fill).unwrap();
        let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[(i, j)] * x[j]).sum())
            .collect();
        lu.solve(&mut y);
        assert!(y.iter().zip(&x).all(|(u, v)| (u - v).abs() < 1e-12));
        // a tiny leading pivot: growth ~1e12 without swaps
        let r = BandLu::factor_with(2, 1, 1, false, |set| {
            set(0, 0, 1e-12);
            set(0, 1, 1.0);
            set(1, 0, 1.0);
            set(1, 1, 1.0);
        });
        assert!(r.is_err());
    }

    #[test]
    fn singular_band_is_refused() {
        let r = BandLu::factor(3, 1, 1, |set| {
            set(0, 0, 1.0);
            set(0, 1, 2.0);
            set(1, 0, 2.0);
            set(1, 1, 4.0);
            set(2, 2, 1.0);
        });
        assert_eq!(r.unwrap_err(), SingularPivot { column: 1 });
    }

    #[test]
    fn band_products_match_the_dense_product() {
        let mut seed = 3u64;
        let (n, b) = (20, 4);
        let a = band(n, b, b, false, &mut seed);
        let c = band(n, b, b, false, &mut seed);
        let ord = Ordering::identity(n);
        let (sa, sc) = (SparseMatrix::from_dense(&a), SparseMatrix::from_dense(&c));
        let ba = BandMatrix::from_sparse(&[(1.0, &sa)], &ord, b);
        let bc = BandMatrix::from_sparse(&[(2.0, &sc), (-1.0, &sc)], &ord, b);
        let x: Vec<f64> = (0..n).map(|_| rnd(&mut seed)).collect();
        let z: Vec<f64> = (0..n).map(|_| rnd(&mut seed)).collect();
        let pad = |v: &[f64]| {
            let mut p = vec![0.0; n + 2 * b];
            p[b..b + n].copy_from_slice(v);
            p
        };
        let mut y = vec![0.0; n];
        BandMatrix::mul2_padded(&mut y, &ba, &pad(&x), &bc, &pad(&z));
        let mut y1 = vec![0.0; n];
        ba.mul_padded::<false>(&mut y1, &pad(&x));
        let mut yr = vec![0.0; n];
        bc.mul_rows_add(&mut yr, 1.0, &z, 1);
        for i in 0..n {
            let want: f64 = (0..n).map(|j| a[(i, j)] * x[j] + c[(i, j)] * z[j]).sum();
            assert!((y[i] - want).abs() < 1e-13, "{} vs {want}", y[i]);
            let want1: f64 = (0..n).map(|j| a[(i, j)] * x[j]).sum();
            assert!((y1[i] - want1).abs() < 1e-13);
            assert!((yr[i] - (want - want1)).abs() < 1e-13);
        }
    }
}
