//! Banded Cholesky factorization of the symmetric positive definite film matrix.
//!
//! The finite-volume Reynolds matrix is a symmetric M-matrix (positive diagonal, non-positive
//! couplings, diagonally dominant, with Dirichlet rows at the bearing ends): Cholesky needs no
//! pivoting, and with the folded ordering of [`super::grid`] it is banded with half-bandwidth
//! 2 n_z / 2, so the factor has no fill outside the band and no symbolic phase at all. Storage is
//! the lower band by columns: `band[k * (bw + 1) + d] = A[k + d][k]`. The kernels are compiled
//! for AVX2 + FMA with run-time dispatch (the default x86-64 target only has SSE2).

/// Lower-band storage of an n x n symmetric matrix with half-bandwidth `bw`.
#[derive(Debug, Clone, Default)]
pub struct Band {
    pub n: usize,
    pub bw: usize,
    pub a: Vec<f64>,
}

impl Band {
    pub fn new(n: usize, bw: usize) -> Self {
        let mut b = Self::default();
        b.reset(n, bw);
        b
    }

    /// Zero all entries (keeps the allocation).
    pub fn clear(&mut self) {
        self.a.fill(0.0);
    }

    /// Resize to an n x n matrix of half-bandwidth at least `bw`, all entries zero (reuses the
    /// allocation). The stored bandwidth is rounded up to a multiple of 4 (up to 32) so that
    /// a kernel with a compile-time bandwidth applies; the extra diagonals stay zero through the
    /// factorization (the fill of a banded Cholesky stays inside the band).
    pub fn reset(&mut self, n: usize, bw: usize) {
        self.n = n;
        self.bw = if bw <= 32 {
            bw.div_ceil(4).max(1) * 4
        } else {
            bw
        };
        self.a.clear();
        self.a.resize(n * (self.bw + 1), 0.0);
    }

    /// A[i][j] += v for i >= j, i - j <= bw.
    #[inline(always)]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(i >= j && i - j <= self.bw);
        self.a[j * (self.bw + 1) + (i - j)] += v;
    }

    /// In-place Cholesky A = L L^T. Returns false when a pivot is not positive (the matrix is not
    /// positive definite; cannot happen for a valid film matrix, checked all the same).
    pub fn factor(&mut self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            if crate::simd::avx2_fma() {
                // SAFETY: the CPU supports the enabled features (checked above).
                return unsafe { factor_fma(self) };
            }
        }
        factor_dispatch(self)
    }

    /// Solve L L^T x = b in place for `m` right-hand sides stored one after another.
    pub fn solve(&self, b: &mut [f64]) {
        if self.n == 0 {
            return;
        }
        debug_assert_eq!(b.len() % self.n, 0);
        for rhs in b.chunks_exact_mut(self.n) {
            #[cfg(target_arch = "x86_64")]
            {
                if crate::simd::avx2_fma() {
                    // SAFETY: the CPU supports the enabled features (checked above).
                    unsafe { solve_fma(self, rhs) };
                    continue;
                }
            }
            solve_dispatch(self, rhs);
        }
    }
}

/// The kernels for the bandwidths of [`Band::reset`], generic beyond.
macro_rules! by_width {
    ($m:expr, $f:ident, $g:ident $(, $arg:expr)*) => {
        match $m.bw {
            4 => $f::<4>($m $(, $arg)*),
            8 => $f::<8>($m $(, $arg)*),
            12 => $f::<12>($m $(, $arg)*),
            16 => $f::<16>($m $(, $arg)*),
            20 => $f::<20>($m $(, $arg)*),
            24 => $f::<24>($m $(, $arg)*),
            28 => $f::<28>($m $(, $arg)*),
            32 => $f::<32>($m $(, $arg)*),
            _ => $g($m, 0 $(, $arg)*),
        }
    };
}

#[inline(always)]
fn factor_dispatch(m: &mut Band) -> bool {
    by_width!(m, factor_fixed, factor_from)
}

#[inline(always)]
fn solve_dispatch(m: &Band, b: &mut [f64]) {
    by_width!(m, solve_fixed, solve_from, b)
}

/// The pivot a[i] replaced by its square root l; 1 / l, or None where the pivot is not positive
/// and finite (the matrix is not positive definite).
#[inline(always)]
fn pivot(a: &mut [f64], i: usize) -> Option<f64> {
    let d = a[i];
    if !(d > 0.0 && d.is_finite()) {
        return None;
    }
    let lkk = d.sqrt();
    a[i] = lkk;
    Some(1.0 / lkk)
}

/// Columns k with k + W < n have exactly W subdiagonal entries: fixed-length loops the
/// compiler unrolls and vectorizes; the last W columns by the generic code.
#[inline(always)]
fn factor_fixed<const W: usize>(m: &mut Band) -> bool {
    let n = m.n;
    let s = W + 1;
    let main = n.saturating_sub(W);
    let a = &mut m.a[..];
    for k in 0..main {
        let Some(inv) = pivot(a, k * s) else {
            return false;
        };
        let mut col = [0.0; W];
        for (c, v) in col.iter_mut().zip(&mut a[k * s + 1..k * s + 1 + W]) {
            *v *= inv;
            *c = *v;
        }
        let tail = &mut a[(k + 1) * s..(k + 1 + W) * s];
        for t in 0..W {
            let l = col[t];
            let dst = &mut tail[t * s..t * s + (W - t)];
            for (x, &c) in dst.iter_mut().zip(&col[t..]) {
                *x = (-c).mul_add(l, *x);
            }
        }
    }
    factor_from(m, main)
}

/// The right-looking banded Cholesky from column `start` on (the columns before it done).
#[inline(always)]
fn factor_from(m: &mut Band, start: usize) -> bool {
    let (n, bw) = (m.n, m.bw);
    let s = bw + 1;
    let a = &mut m.a[..];
    for k in start..n {
        let Some(inv) = pivot(a, k * s) else {
            return false;
        };
        let len = bw.min(n - 1 - k);
        let (head, tail) = a.split_at_mut((k + 1) * s);
        let col = &mut head[k * s + 1..k * s + 1 + len];
        for v in col.iter_mut() {
            *v *= inv;
        }
        // Trailing update: column k + t (t = 1..len) loses L[k+t..k+len][k] * L[k+t][k].
        for t in 1..=len {
            let ljk = col[t - 1];
            if ljk == 0.0 {
                continue;
            }
            let dst = &mut tail[(t - 1) * s..(t - 1) * s + (len - t + 1)];
            for (x, &l) in dst.iter_mut().zip(&col[t - 1..len]) {
                *x = (-l).mul_add(ljk, *x);
            }
        }
    }
    true
}

#[inline(always)]
fn solve_fixed<const W: usize>(m: &Band, b: &mut [f64]) {
    let n = m.n;
    let s = W + 1;
    let main = n.saturating_sub(W);
    let a = &m.a[..];
    // L y = b (column-oriented)
    for k in 0..main {
        let yk = b[k] / a[k * s];
        b[k] = yk;
        for (x, &l) in b[k + 1..k + 1 + W]
            .iter_mut()
            .zip(&a[k * s + 1..k * s + 1 + W])
        {
            *x = (-l).mul_add(yk, *x);
        }
    }
    forward_from(m, b, main);
    backward_to(m, b, main);
    // L^T x = y (row-oriented dot products over the stored columns)
    for k in (0..main).rev() {
        let mut acc = [0.0; 4];
        let (xs, ls) = (&b[k + 1..k + 1 + W], &a[k * s + 1..k * s + 1 + W]);
        for (x4, l4) in xs.chunks_exact(4).zip(ls.chunks_exact(4)) {
            for q in 0..4 {
                acc[q] = l4[q].mul_add(x4[q], acc[q]);
            }
        }
        b[k] = (b[k] - ((acc[0] + acc[1]) + (acc[2] + acc[3]))) / a[k * s];
    }
}

#[inline(always)]
fn solve_from(m: &Band, start: usize, b: &mut [f64]) {
    forward_from(m, b, start);
    backward_to(m, b, start);
}

/// Forward substitution over the columns `start..n` (the earlier ones done).
#[inline(always)]
fn forward_from(m: &Band, b: &mut [f64], start: usize) {
    let (n, bw) = (m.n, m.bw);
    let s = bw + 1;
    let a = &m.a[..];
    for k in start..n {
        let yk = b[k] / a[k * s];
        b[k] = yk;
        let len = bw.min(n - 1 - k);
        if yk != 0.0 {
            for (x, &l) in b[k + 1..k + 1 + len]
                .iter_mut()
                .zip(&a[k * s + 1..k * s + 1 + len])
            {
                *x = (-l).mul_add(yk, *x);
            }
        }
    }
}

/// Back substitution over the rows `n - 1` down to `stop` (the later ones first).
#[inline(always)]
fn backward_to(m: &Band, b: &mut [f64], stop: usize) {
    let (n, bw) = (m.n, m.bw);
    let s = bw + 1;
    let a = &m.a[..];
    for k in (stop..n).rev() {
        let len = bw.min(n - 1 - k);
        let mut acc = 0.0;
        for (&x, &l) in b[k + 1..k + 1 + len]
            .iter()
            .zip(&a[k * s + 1..k * s + 1 + len])
        {
            acc = l.mul_add(x, acc);
        }
        b[k] = (b[k] - acc) / a[k * s];
    }
}

/// The banded Cholesky factorization compiled for AVX2 + FMA (the same operations as the
/// baseline build; see [`crate::simd`]).
///
/// # Safety
/// The CPU must support AVX2 and FMA ([`crate::simd::avx2_fma`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn factor_fma(m: &mut Band) -> bool {
    factor_dispatch(m)
}

/// The banded triangular solves compiled for AVX2 + FMA (the same operations as the baseline
/// build; see [`crate::simd`]).
///
/// # Safety
/// The CPU must support AVX2 and FMA ([`crate::simd::avx2_fma`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn solve_fma(m: &Band, b: &mut [f64]) {
    solve_dispatch(m, b)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::bearing::test_support::uniform;

    /// Against a dense reference: a random SPD banded matrix, A x = b with x known.
    #[test]
    fn solves_spd_banded_systems() {
        let mut u = uniform(12345);
        for (n, bw) in [
            (1usize, 0usize),
            (5, 2),
            (40, 7),
            (97, 13),
            (30, 40),
            (200, 12),
            (120, 24),
            (90, 33),
            (60, 3),
        ] {
            let bw_eff = bw.min(n.saturating_sub(1));
            let mut dense = vec![vec![0.0; n]; n];
            for i in 0..n {
                for j in i.saturating_sub(bw_eff)..i {
                    let v = u() - 0.5;
                    dense[i][j] = v;
                    dense[j][i] = v;
                }
            }
            for i in 0..n {
                let row: f64 = dense[i].iter().map(|v: &f64| v.abs()).sum();
                dense[i][i] = row + 0.1 + u();
            }
            let mut m = Band::new(n, bw_eff);
            for i in 0..n {
                for j in i.saturating_sub(bw_eff)..=i {
                    m.add(i, j, dense[i][j]);
                }
            }
            let x: Vec<f64> = (0..n).map(|_| u() - 0.5).collect();
            let b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| dense[i][j] * x[j]).sum())
                .collect();
            assert!(m.factor());
            let mut sol = [b.clone(), b].concat();
            m.solve(&mut sol);
            for (k, s) in sol.iter().enumerate() {
                assert!(
                    (s - x[k % n]).abs() < 1e-12,
                    "n {n} bw {bw}: {s} vs {}",
                    x[k % n]
                );
            }
        }
        let mut bad = Band::new(2, 1);
        bad.add(0, 0, 1.0);
        bad.add(1, 0, 2.0);
        bad.add(1, 1, 1.0);
        assert!(!bad.factor());
    }
}
