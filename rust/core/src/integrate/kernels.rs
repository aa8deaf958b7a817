//! Dense linear kernels of the step: matrix-vector products (AVX2+FMA with run-time dispatch,
//! portable otherwise), small dense LU factorizations and the fixed-size Newton elimination.

/// y += A x for a column-major A with y.len() rows. Runtime-dispatched to AVX2+FMA where
/// available (the default x86-64 target only has SSE2), since this product is the linear part of
/// every step.
#[inline]
pub(super) fn gemv_add(y: &mut [f64], a: &[f64], x: &[f64]) {
    debug_assert_eq!(a.len(), y.len() * x.len());
    #[cfg(target_arch = "x86_64")]
    {
        if crate::simd::has_avx2_fma() {
            // SAFETY: the CPU supports the enabled features (checked above).
            unsafe { gemv_add_fma(y, a, x) };
            return;
        }
    }
    gemv_add_portable(y, a, x);
}

/// y += A x with AVX2 + FMA: each y_i is `acc = a_ij.mul_add(x_j, acc)` over the columns j in
/// order (the portable loop rounds differently: see [`crate::simd`]).
///
/// # Safety
/// The CPU must support AVX2 and FMA ([`crate::simd::has_avx2_fma`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn gemv_add_fma(y: &mut [f64], a: &[f64], x: &[f64]) {
    let n = y.len();
    assert_eq!(a.len(), n * x.len());
    // rows in blocks of up to 32 kept in registers over all columns; each y_i is the same
    // sequence of fused multiply-adds over the columns whatever the blocking
    let mut r = 0;
    while n - r >= 32 {
        // SAFETY: this function's features; gemv_rows_fma checks its rows are in bounds.
        unsafe { gemv_rows_fma::<8>(y, a, x, r) };
        r += 32;
    }
    // SAFETY: as above (at most 4 x 7 rows from r, fewer than the n - r < 32 left).
    unsafe {
        match (n - r) / 4 {
            0 => {}
            1 => gemv_rows_fma::<1>(y, a, x, r),
            2 => gemv_rows_fma::<2>(y, a, x, r),
            3 => gemv_rows_fma::<3>(y, a, x, r),
            4 => gemv_rows_fma::<4>(y, a, x, r),
            5 => gemv_rows_fma::<5>(y, a, x, r),
            6 => gemv_rows_fma::<6>(y, a, x, r),
            _ => gemv_rows_fma::<7>(y, a, x, r),
        }
    }
    r += (n - r) / 4 * 4;
    for (i, yi) in y.iter_mut().enumerate().skip(r) {
        let mut acc = *yi;
        for (col, &xj) in a.chunks_exact(n).zip(x) {
            acc = col[i].mul_add(xj, acc);
        }
        *yi = acc;
    }
}

/// y[r..r + 4V] += A[r..r + 4V, :] x with the 4V rows in V AVX registers.
///
/// # Safety
/// The CPU must support AVX2 and FMA (the bounds are checked here).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn gemv_rows_fma<const V: usize>(y: &mut [f64], a: &[f64], x: &[f64], r: usize) {
    use std::arch::x86_64::*;
    let n = y.len();
    assert!(r + 4 * V <= n && a.len() == n * x.len());
    // SAFETY: rows r..r + 4V of y and of every column of A are in bounds (checked above).
    unsafe {
        let yp = y.as_mut_ptr().add(r);
        let mut acc = [_mm256_setzero_pd(); V];
        for (v, accv) in acc.iter_mut().enumerate() {
            *accv = _mm256_loadu_pd(yp.add(4 * v));
        }
        let ap = a.as_ptr().add(r);
        for (j, &xj) in x.iter().enumerate() {
            let xv = _mm256_set1_pd(xj);
            let col = ap.add(j * n);
            for (v, accv) in acc.iter_mut().enumerate() {
                *accv = _mm256_fmadd_pd(_mm256_loadu_pd(col.add(4 * v)), xv, *accv);
            }
        }
        for (v, accv) in acc.iter().enumerate() {
            _mm256_storeu_pd(yp.add(4 * v), *accv);
        }
    }
}

#[inline]
fn gemv_add_portable(y: &mut [f64], a: &[f64], x: &[f64]) {
    let n = y.len();
    let rest_cols = x.len() / 4 * 4;
    for (cols, xs) in a.chunks_exact(4 * n).zip(x.chunks_exact(4)) {
        let (c0, r) = cols.split_at(n);
        let (c1, r) = r.split_at(n);
        let (c2, c3) = r.split_at(n);
        let (x0, x1, x2, x3) = (xs[0], xs[1], xs[2], xs[3]);
        for i in 0..n {
            y[i] += c0[i] * x0 + c1[i] * x1 + c2[i] * x2 + c3[i] * x3;
        }
    }
    for (col, &xj) in a[rest_cols * n..].chunks_exact(n).zip(&x[rest_cols..]) {
        for (yi, ai) in y.iter_mut().zip(col) {
            *yi += ai * xj;
        }
    }
}

/// y += A x skipping zero entries of x.
#[inline]
pub(super) fn gemv_add_sparse(y: &mut [f64], a: &[f64], x: &[f64]) {
    let n = y.len();
    for (col, &xj) in a.chunks_exact(n).zip(x) {
        if xj != 0.0 {
            for (yi, ai) in y.iter_mut().zip(col) {
                *yi += ai * xj;
            }
        }
    }
}

/// The LU factors of the condensed Newton matrix J = I - S blockdiag(jq) for NB bearing DOFs
/// (fixed size: unrolled, on the stack): `a[col][row]` holds U on and above the diagonal and the
/// multipliers of L below it (rows swapped as the later pivots swap them), `piv[k]` the row
/// exchanged with row k at step k.
#[derive(Clone, Copy)]
pub(super) struct NewtonLu<const NB: usize> {
    a: [[f64; NB]; NB],
    piv: [usize; NB],
}

impl<const NB: usize> NewtonLu<NB> {
    /// Factor J = I - S blockdiag(jq) (S column-major NB x NB) by Gaussian elimination with
    /// partial pivoting. None if J is singular (a zero or non-finite pivot).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    pub(super) fn factor(s: &[f64], jq: &[[[f64; 2]; 2]]) -> Option<Self> {
        let s: &[f64] = &s[..NB * NB];
        let mut a = [[0.0; NB]; NB];
        for i in 0..NB / 2 {
            let (s0, s1) = (
                &s[2 * i * NB..(2 * i + 1) * NB],
                &s[(2 * i + 1) * NB..(2 * i + 2) * NB],
            );
            let jqi = jq[i];
            for c in 0..2 {
                for k in 0..NB {
                    a[2 * i + c][k] = -(s0[k] * jqi[0][c] + s1[k] * jqi[1][c]);
                }
                a[2 * i + c][2 * i + c] += 1.0;
            }
        }
        let mut piv = [0usize; NB];
        for k in 0..NB {
            let p = pivot_row(&a[k], k)?;
            piv[k] = p;
            if p != k {
                for j in 0..NB {
                    a[j].swap(k, p);
                }
            }
            // multipliers, zero on rows <= k so that the updates run over whole columns (a - 0 x
            // = a exactly: the result is that of the usual triangular update)
            let inv = 1.0 / a[k][k];
            let mut l = [0.0; NB];
            for i in k + 1..NB {
                l[i] = a[k][i] * inv;
            }
            for col in a.iter_mut().skip(k + 1) {
                let akj = col[k];
                for i in 0..NB {
                    col[i] -= l[i] * akj;
                }
            }
            a[k][k + 1..].copy_from_slice(&l[k + 1..]);
        }
        Some(NewtonLu { a, piv })
    }

    /// Solve J x = b in place with the factors (the row exchanges first, then the unit lower
    /// and the upper triangle: the same operations, in the same order for every entry, as an
    /// elimination carrying b along).
    #[inline(always)]
    pub(super) fn solve(&self, b: &mut [f64; NB]) {
        lu_solve_by(|col, row| self.a[col][row], &self.piv, b);
    }
}

/// The pivot row of step k of an elimination with partial pivoting in column `col`: the first
/// row i >= k of largest |col[i]|; None if that is zero or not finite (a singular matrix).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(super) fn pivot_row(col: &[f64], k: usize) -> Option<usize> {
    let mut p = k;
    let mut best = col[k].abs();
    for i in k + 1..col.len() {
        let v = col[i].abs();
        if v > best {
            best = v;
            p = i;
        }
    }
    if best == 0.0 || !best.is_finite() {
        None
    } else {
        Some(p)
    }
}

/// Solve with LU factors in place for one right-hand side `b`: its rows exchanged by `piv` as
/// the factorization exchanged them (L included), then the unit lower and the upper triangle;
/// `lu(col, row)` is the factors' entry.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn lu_solve_by(lu: impl Fn(usize, usize) -> f64, piv: &[usize], b: &mut [f64]) {
    let n = b.len();
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for k in 0..n {
        let bk = b[k];
        for i in k + 1..n {
            b[i] -= lu(k, i) * bk;
        }
    }
    for k in (0..n).rev() {
        let mut acc = b[k];
        for j in k + 1..n {
            acc -= lu(j, k) * b[j];
        }
        b[k] = acc / lu(k, k);
    }
}

/// The residual of one Newton iteration for NB bearing DOFs: on entry r = q_B - q_lin_B, on
/// exit r = q_B - q_lin_B - S F_b.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(super) fn newton_residual<const NB: usize>(s: &[f64], fb: &[f64], r: &mut [f64]) {
    let s: &[f64] = &s[..NB * NB];
    let fb: &[f64] = &fb[..NB];
    let mut rr = [0.0; NB];
    rr.copy_from_slice(&r[..NB]);
    for j in 0..NB {
        let col = &s[j * NB..(j + 1) * NB];
        for k in 0..NB {
            rr[k] -= col[k] * fb[j];
        }
    }
    r[..NB].copy_from_slice(&rr);
}

/// The factors of a product A B: A column-major m x p (leading dimension m), B p x k with
/// leading dimension `ldb`, column-major (B[q, j] = b[j ldb + q]) for [`gemm_add`] and
/// [`gemm_set`], row-major (B[q, j] = b[q ldb + j]) for [`gemm_rm`]. The product is m x k.
#[derive(Clone, Copy)]
pub(crate) struct Factors<'f> {
    pub m: usize,
    pub k: usize,
    pub a: &'f [f64],
    pub p: usize,
    pub b: &'f [f64],
    pub ldb: usize,
}

impl<'f> Factors<'f> {
    #[inline]
    pub(crate) fn new(
        m: usize,
        k: usize,
        a: &'f [f64],
        p: usize,
        b: &'f [f64],
        ldb: usize,
    ) -> Self {
        Factors { m, k, a, p, b, ldb }
    }

    /// Check the sizes for C (+)= A B into `c` (B row-major if `row_major`), and do the
    /// products with nothing to sum (C untouched, or zeroed for !ACC): true if nothing is left.
    #[inline]
    fn trivial<const ACC: bool>(&self, c: &mut [f64], row_major: bool) -> bool {
        let Factors { m, k, a, p, b, ldb } = *self;
        let (inner, outer) = if row_major { (k, p) } else { (p, k) };
        assert!(
            c.len() >= m * k
                && a.len() >= m * p
                && ldb >= inner
                && (outer == 0 || b.len() >= (outer - 1) * ldb + inner)
        );
        if m == 0 || k == 0 {
            return true;
        }
        if p == 0 {
            if !ACC {
                c[..m * k].iter_mut().for_each(|v| *v = 0.0);
            }
            return true;
        }
        false
    }
}

/// C += A B for column-major C (m x k, leading dimension m) and a column-major B: the batched
/// products of the tangent propagation. Dispatched at run time to an AVX-512 register-blocked
/// kernel (tiles of 32 rows x 6 columns, masked row remainder), else to faer's matmul.
pub(crate) fn gemm_add(c: &mut [f64], f: Factors<'_>) {
    gemm::<true>(c, f)
}

/// C = A B (as [`gemm_add`], C overwritten).
pub(crate) fn gemm_set(c: &mut [f64], f: Factors<'_>) {
    gemm::<false>(c, f)
}

#[inline]
fn gemm<const ACC: bool>(c: &mut [f64], f: Factors<'_>) {
    if f.trivial::<ACC>(c, false) {
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked above); the sizes are checked above.
            unsafe { gemm_avx512::<ACC>(c, f) };
            return;
        }
    }
    if !ACC {
        c[..f.m * f.k].iter_mut().for_each(|v| *v = 0.0);
    }
    gemm_add_faer(c, f);
}

pub(crate) fn gemm_add_faer(c: &mut [f64], f: Factors<'_>) {
    use faer::{Accum, MatMut, MatRef, Par};
    let Factors { m, k, a, p, b, ldb } = f;
    let cm = MatMut::from_column_major_slice_mut(&mut c[..m * k], m, k);
    let am = MatRef::from_column_major_slice(&a[..m * p], m, p);
    let bm = MatRef::from_column_major_slice_with_stride(&b[..(k - 1) * ldb + p], p, k, ldb);
    faer::linalg::matmul::matmul(cm, Accum::Add, am, bm, 1.0, Par::Seq);
}

/// C (+)= A B, AVX-512 tiles of 32 rows x 6 columns.
///
/// # Safety
/// The CPU must support AVX-512F, and the sizes satisfy the checks of [`Factors::trivial`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn gemm_avx512<const ACC: bool>(c: &mut [f64], f: Factors<'_>) {
    let mut r0 = 0;
    while r0 < f.m {
        let rows = (f.m - r0).min(32);
        // SAFETY: (all arms) this function's features; rows r0..r0 + rows of C and A exist;
        // masked lanes are not accessed.
        unsafe {
            match rows.div_ceil(8) {
                1 => gemm_tile_avx512::<1, ACC>(c, f, r0, rows),
                2 => gemm_tile_avx512::<2, ACC>(c, f, r0, rows),
                3 => gemm_tile_avx512::<3, ACC>(c, f, r0, rows),
                _ => gemm_tile_avx512::<4, ACC>(c, f, r0, rows),
            }
        }
        r0 += rows;
    }
}

/// Rows r0..r0 + rows (at most 8 R) of C (+)= A B, six columns at a time.
///
/// # Safety
/// The CPU must support AVX-512F; rows r0..r0 + rows of C and A exist, and the sizes satisfy
/// the checks of [`Factors::trivial`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn gemm_tile_avx512<const R: usize, const ACC: bool>(
    c: &mut [f64],
    f: Factors<'_>,
    r0: usize,
    rows: usize,
) {
    let mut masks = [0xFFu8; R];
    for (i, mk) in masks.iter_mut().enumerate() {
        let left = rows - 8 * i;
        if left < 8 {
            *mk = ((1u16 << left) - 1) as u8;
        }
    }
    let k = f.k;
    let mut j0 = 0;
    // SAFETY: (all calls) this function's features and rows; columns j0..j0 + C of B and C
    // exist (j0 + C <= k).
    unsafe {
        while j0 + 6 <= k {
            gemm_cols_avx512::<R, 6, ACC>(c, f, r0, &masks, j0);
            j0 += 6;
        }
        match k - j0 {
            0 => {}
            1 => gemm_cols_avx512::<R, 1, ACC>(c, f, r0, &masks, j0),
            2 => gemm_cols_avx512::<R, 2, ACC>(c, f, r0, &masks, j0),
            3 => gemm_cols_avx512::<R, 3, ACC>(c, f, r0, &masks, j0),
            4 => gemm_cols_avx512::<R, 4, ACC>(c, f, r0, &masks, j0),
            _ => gemm_cols_avx512::<R, 5, ACC>(c, f, r0, &masks, j0),
        }
    }
}

/// C[r0.., j0..j0 + C] += A[r0.., :] B[:, j0..j0 + C] with the 8R x C block in registers.
///
/// # Safety
/// The CPU must support AVX-512F; the rows r0.. selected by `masks` of C and A and the
/// columns j0..j0 + C of B and C exist.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
#[allow(clippy::needless_range_loop)]
unsafe fn gemm_cols_avx512<const R: usize, const C: usize, const ACC: bool>(
    c: &mut [f64],
    f: Factors<'_>,
    r0: usize,
    masks: &[u8; R],
    j0: usize,
) {
    use std::arch::x86_64::*;
    let Factors {
        m, a, p, b, ldb, ..
    } = f;
    debug_assert!((j0 + C - 1) * ldb + p <= b.len() && (j0 + C) * m <= c.len());
    // SAFETY: the caller guarantees the rows and columns exist; masked-off lanes of the masked
    // loads and stores are not accessed.
    unsafe {
        let mut acc = [[_mm512_setzero_pd(); C]; R];
        let ap = a.as_ptr().add(r0);
        let bp = b.as_ptr().add(j0 * ldb);
        for q in 0..p {
            let col = ap.add(q * m);
            let mut av = [_mm512_setzero_pd(); R];
            for (i, v) in av.iter_mut().enumerate() {
                *v = _mm512_maskz_loadu_pd(masks[i], col.add(8 * i));
            }
            for j in 0..C {
                let bv = _mm512_set1_pd(*bp.add(j * ldb + q));
                for i in 0..R {
                    acc[i][j] = _mm512_fmadd_pd(av[i], bv, acc[i][j]);
                }
            }
        }
        let cp = c.as_mut_ptr().add(j0 * m + r0);
        for j in 0..C {
            for i in 0..R {
                let dst = cp.add(j * m + 8 * i);
                let v = if ACC {
                    _mm512_add_pd(_mm512_maskz_loadu_pd(masks[i], dst), acc[i][j])
                } else {
                    acc[i][j]
                };
                _mm512_mask_storeu_pd(dst, masks[i], v);
            }
        }
    }
}

/// C (+)= A B for a row-major C (m x k, leading dimension k) and a row-major B (`f.b`: each
/// row one state component over all tangent columns): the products of the tangent propagation
/// on its row-major batch. Dispatched at run time to an AVX-512 kernel (3 rows x 64 columns in
/// registers, B rows loaded once per 3 rows of C: a batch of 2n + 2 <= 64 columns in one
/// pass), else to faer's matmul.
pub(crate) fn gemm_rm<const ACC: bool>(c: &mut [f64], f: Factors<'_>) {
    if f.trivial::<ACC>(c, true) {
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked above); the sizes are checked above.
            unsafe { gemm_rm_avx512::<ACC>(c, f) };
            return;
        }
    }
    use faer::{Accum, MatMut, MatRef, Par};
    let Factors { m, k, a, p, b, ldb } = f;
    let cm = MatMut::from_row_major_slice_mut(&mut c[..m * k], m, k);
    let am = MatRef::from_column_major_slice(&a[..m * p], m, p);
    let xm = MatRef::from_row_major_slice_with_stride(&b[..(p - 1) * ldb + k], p, k, ldb);
    faer::linalg::matmul::matmul(
        cm,
        if ACC { Accum::Add } else { Accum::Replace },
        am,
        xm,
        1.0,
        Par::Seq,
    );
}

/// Row-major C (+)= A B, AVX-512 blocks of 3 rows x 64 columns.
///
/// # Safety
/// The CPU must support AVX-512F, and the sizes satisfy the checks of [`Factors::trivial`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn gemm_rm_avx512<const ACC: bool>(c: &mut [f64], f: Factors<'_>) {
    macro_rules! block {
        ($r:expr, $v:expr, $i0:expr, $j0:expr, $mask:expr) => {
            // SAFETY: this function's features; rows i0..i0 + r of C and A and columns
            // j0..j0 + 8 v (the last masked) exist.
            unsafe { gemm_rm_block::<$r, $v, ACC>(c, f, $i0, $j0, $mask) }
        };
    }
    let (m, k) = (f.m, f.k);
    let mut j0 = 0;
    while j0 < k {
        let kc = (k - j0).min(64);
        let nv = kc.div_ceil(8);
        let last = kc - 8 * (nv - 1);
        let mask: u8 = if last == 8 {
            0xFF
        } else {
            ((1u16 << last) - 1) as u8
        };
        let mut i0 = 0;
        while i0 < m {
            let r = (m - i0).min(3);
            // the block for r rows and nv vectors (const parameters: one arm per pair)
            macro_rules! rows {
                ($r:literal) => {
                    match nv {
                        8 => block!($r, 8, i0, j0, mask),
                        7 => block!($r, 7, i0, j0, mask),
                        6 => block!($r, 6, i0, j0, mask),
                        5 => block!($r, 5, i0, j0, mask),
                        4 => block!($r, 4, i0, j0, mask),
                        3 => block!($r, 3, i0, j0, mask),
                        2 => block!($r, 2, i0, j0, mask),
                        _ => block!($r, 1, i0, j0, mask),
                    }
                };
            }
            match r {
                3 => rows!(3),
                2 => rows!(2),
                _ => rows!(1),
            }
            i0 += r;
        }
        j0 += kc;
    }
}

/// C[i0..i0 + R, j0..j0 + 8V] (+)= A[i0..i0 + R, :] B[:, j0..j0 + 8V], the last vector of each
/// row masked by `mask`.
///
/// # Safety
/// The CPU must support AVX-512F; rows i0..i0 + R of C and A and the columns j0..j0 + 8V of
/// C and B selected by `mask` exist.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
#[allow(clippy::needless_range_loop)]
unsafe fn gemm_rm_block<const R: usize, const V: usize, const ACC: bool>(
    c: &mut [f64],
    f: Factors<'_>,
    i0: usize,
    j0: usize,
    mask: u8,
) {
    use std::arch::x86_64::*;
    let Factors { m, k, a, p, b, ldb } = f;
    debug_assert!(i0 + R <= m && j0 + 8 * (V - 1) < k);
    // SAFETY: the caller guarantees the rows and columns exist; masked-off lanes are not accessed.
    unsafe {
        let mut acc = [[_mm512_setzero_pd(); V]; R];
        for q in 0..p {
            // R broadcasts, then one B vector at a time: R V accumulators + R + 1 registers
            // (28 of the 32 for 3 x 8)
            let ac = a.as_ptr().add(q * m + i0);
            let mut av = [_mm512_setzero_pd(); R];
            for i in 0..R {
                av[i] = _mm512_set1_pd(*ac.add(i));
            }
            let xr = b.as_ptr().add(q * ldb + j0);
            for v in 0..V {
                let xv = _mm512_maskz_loadu_pd(if v + 1 == V { mask } else { 0xFF }, xr.add(8 * v));
                for i in 0..R {
                    acc[i][v] = _mm512_fmadd_pd(av[i], xv, acc[i][v]);
                }
            }
        }
        for i in 0..R {
            let cr = c.as_mut_ptr().add((i0 + i) * k + j0);
            for v in 0..V {
                let mk = if v + 1 == V { mask } else { 0xFF };
                let val = if ACC {
                    _mm512_add_pd(_mm512_maskz_loadu_pd(mk, cr.add(8 * v)), acc[i][v])
                } else {
                    acc[i][v]
                };
                _mm512_mask_storeu_pd(cr.add(8 * v), mk, val);
            }
        }
    }
}

/// LU factorization with partial pivoting of a column-major m x m matrix in place; `piv[k]` is
/// the row swapped with row k. Returns false if the matrix is singular.
pub(crate) fn lu_factor(a: &mut [f64], m: usize, piv: &mut [usize]) -> bool {
    for k in 0..m {
        let Some(p) = pivot_row(&a[k * m..(k + 1) * m], k) else {
            return false;
        };
        piv[k] = p;
        if p != k {
            for j in 0..m {
                a.swap(j * m + k, j * m + p);
            }
        }
        let inv = 1.0 / a[k * m + k];
        for i in k + 1..m {
            a[k * m + i] *= inv;
        }
        for j in k + 1..m {
            let akj = a[j * m + k];
            if akj != 0.0 {
                for i in k + 1..m {
                    a[j * m + i] -= a[k * m + i] * akj;
                }
            }
        }
    }
    true
}

/// Solve with the factors of [`lu_factor`] in place for one right-hand side `b` (length m).
pub(crate) fn lu_solve(a: &[f64], m: usize, piv: &[usize], b: &mut [f64]) {
    lu_solve_by(|col, row| a[col * m + row], &piv[..m], &mut b[..m]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(c: &mut [f64], m: usize, k: usize, a: &[f64], p: usize, b: &[f64], ldb: usize) {
        for j in 0..k {
            for i in 0..m {
                let mut s = 0.0;
                for q in 0..p {
                    s += a[q * m + i] * b[j * ldb + q];
                }
                c[j * m + i] += s;
            }
        }
    }

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    /// The AVX2 + FMA matrix-vector product is, entry by entry, the scalar loop
    /// `acc = a_ij.mul_add(x_j, acc)` over the columns (bit for bit, for every row blocking),
    /// and it differs from the portable loop (products summed in groups of four columns) by no
    /// more than the two roundings allow: |y_fma - y_portable| <= 2 gamma_(k+1) sum_j |a_ij x_j|
    /// + |y_i| terms, gamma_m = m u / (1 - m u).
    #[test]
    fn the_fma_matrix_vector_product_is_the_scalar_fma_loop_and_the_portable_one_to_rounding() {
        if !crate::simd::has_avx2_fma() {
            eprintln!("no AVX2 + FMA on this CPU: nothing to compare");
            return;
        }
        let mut seed = 5u64;
        let u = f64::EPSILON / 2.0;
        for n in [1usize, 3, 4, 5, 8, 31, 32, 33, 36, 63, 64, 65, 97, 130] {
            for k in [1usize, 2, 3, 4, 5, 8, 17, 40] {
                let a: Vec<f64> = (0..n * k)
                    .map(|_| rnd(&mut seed) * 10f64.powi((rnd(&mut seed) * 8.0) as i32))
                    .collect();
                let x: Vec<f64> = (0..k).map(|_| rnd(&mut seed)).collect();
                let y0: Vec<f64> = (0..n).map(|_| rnd(&mut seed)).collect();
                let mut fma = y0.clone();
                // SAFETY: the CPU supports AVX2 and FMA (checked above).
                unsafe { gemv_add_fma(&mut fma, &a, &x) };
                let mut port = y0.clone();
                gemv_add_portable(&mut port, &a, &x);
                let gamma = |m: usize| m as f64 * u / (1.0 - m as f64 * u);
                for i in 0..n {
                    let scalar = (0..k).fold(y0[i], |acc, j| a[j * n + i].mul_add(x[j], acc));
                    assert_eq!(fma[i].to_bits(), scalar.to_bits(), "n {n} k {k} row {i}");
                    let mag =
                        y0[i].abs() + (0..k).map(|j| (a[j * n + i] * x[j]).abs()).sum::<f64>();
                    assert!(
                        (fma[i] - port[i]).abs() <= 2.0 * gamma(k + 1) * mag,
                        "n {n} k {k} row {i}: {} vs {}",
                        fma[i],
                        port[i]
                    );
                }
                // and the dispatch takes the FMA kernel
                let mut y = y0.clone();
                gemv_add(&mut y, &a, &x);
                assert_eq!(bits(&y), bits(&fma));
            }
        }
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn gemm_matches_the_triple_loop_for_every_tile_shape() {
        let mut seed = 7;
        for &m in &[1usize, 3, 7, 8, 9, 16, 28, 31, 32, 33, 60, 71] {
            for &k in &[1usize, 2, 5, 6, 7, 13, 56] {
                for &p in &[1usize, 4, 8, 56] {
                    let ldb = p + 3;
                    let a: Vec<f64> = (0..m * p).map(|_| rnd(&mut seed)).collect();
                    let b: Vec<f64> = (0..k * ldb).map(|_| rnd(&mut seed)).collect();
                    let c0: Vec<f64> = (0..m * k).map(|_| rnd(&mut seed)).collect();
                    let mut want = c0.clone();
                    naive(&mut want, m, k, &a, p, &b, ldb);
                    for f in [gemm_add, gemm_add_faer] {
                        let mut got = c0.clone();
                        f(&mut got, Factors::new(m, k, &a, p, &b, ldb));
                        let err = got
                            .iter()
                            .zip(&want)
                            .map(|(x, y)| (x - y).abs())
                            .fold(0.0, f64::max);
                        assert!(err < 1e-13 * p as f64, "m {m} k {k} p {p}: {err:e}");
                    }
                    // overwriting: C = A B whatever C held
                    let mut got = c0.clone();
                    gemm_set(&mut got, Factors::new(m, k, &a, p, &b, ldb));
                    let mut prod = vec![0.0; m * k];
                    naive(&mut prod, m, k, &a, p, &b, ldb);
                    let err = got
                        .iter()
                        .zip(&prod)
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0, f64::max);
                    assert!(err < 1e-13 * p as f64, "set: m {m} k {k} p {p}: {err:e}");
                }
            }
        }
    }

    #[test]
    fn row_major_gemm_matches_the_triple_loop() {
        let mut seed = 11;
        for &m in &[1usize, 2, 3, 4, 7, 28, 29] {
            for &k in &[1usize, 5, 8, 9, 56, 57, 58, 63, 64, 65, 120] {
                for &p in &[1usize, 8, 64] {
                    let ldx = k + 2;
                    let a: Vec<f64> = (0..m * p).map(|_| rnd(&mut seed)).collect();
                    let x: Vec<f64> = (0..p * ldx).map(|_| rnd(&mut seed)).collect();
                    let c0: Vec<f64> = (0..m * k).map(|_| rnd(&mut seed)).collect();
                    let prod: Vec<f64> = (0..m * k)
                        .map(|ij| {
                            let (i, j) = (ij / k, ij % k);
                            (0..p).map(|q| a[q * m + i] * x[q * ldx + j]).sum()
                        })
                        .collect();
                    let mut got = c0.clone();
                    gemm_rm::<true>(&mut got, Factors::new(m, k, &a, p, &x, ldx));
                    let err = got
                        .iter()
                        .zip(&c0)
                        .zip(&prod)
                        .map(|((g, c), p)| (g - c - p).abs())
                        .fold(0.0, f64::max);
                    assert!(err < 1e-13 * p as f64, "add: m {m} k {k} p {p}: {err:e}");
                    let mut got = c0.clone();
                    gemm_rm::<false>(&mut got, Factors::new(m, k, &a, p, &x, ldx));
                    let err = got
                        .iter()
                        .zip(&prod)
                        .map(|(g, p)| (g - p).abs())
                        .fold(0.0, f64::max);
                    assert!(err < 1e-13 * p as f64, "set: m {m} k {k} p {p}: {err:e}");
                }
            }
        }
    }

    /// J = I - S blockdiag(jq) as a column-major NB x NB matrix.
    fn newton_matrix<const NB: usize>(s: &[f64], jq: &[[[f64; 2]; 2]]) -> Vec<f64> {
        let mut a = vec![0.0; NB * NB];
        for col in 0..NB {
            let (i, c) = (col / 2, col % 2);
            for row in 0..NB {
                let sj: f64 = (0..2)
                    .map(|r| s[(2 * i + r) * NB + row] * jq[i][r][c])
                    .sum();
                a[col * NB + row] = if row == col { 1.0 } else { 0.0 } - sj;
            }
        }
        a
    }

    fn newton_lu_case<const NB: usize>(seed: &mut u64) {
        let s: Vec<f64> = (0..NB * NB).map(|_| 1e-7 * rnd(seed)).collect();
        // film Jacobians of 1e7 N/m: J far from the identity, pivoting needed
        let jq: Vec<[[f64; 2]; 2]> = (0..NB / 2)
            .map(|_| {
                [
                    [3e7 * rnd(seed), 3e7 * rnd(seed)],
                    [3e7 * rnd(seed), 3e7 * rnd(seed)],
                ]
            })
            .collect();
        let b0: [f64; NB] = std::array::from_fn(|_| rnd(seed));
        let lu = NewtonLu::<NB>::factor(&s, &jq).expect("regular");
        let mut x = b0;
        lu.solve(&mut x);
        // the same factorization as the general LU, bit for bit
        let mut a = newton_matrix::<NB>(&s, &jq);
        let a0 = a.clone();
        let mut piv = vec![0; NB];
        assert!(lu_factor(&mut a, NB, &mut piv));
        let mut y = b0.to_vec();
        lu_solve(&a, NB, &piv, &mut y);
        assert_eq!(x.to_vec(), y, "NB = {NB}");
        // and J x = b to rounding (backward error against the matrix norm)
        let norm = a0.iter().fold(0.0f64, |m, v| m.max(v.abs())) * NB as f64;
        let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for row in 0..NB {
            let jx: f64 = (0..NB).map(|col| a0[col * NB + row] * x[col]).sum();
            assert!(
                (jx - b0[row]).abs() <= 1e-13 * norm * xmax.max(1.0),
                "NB = {NB}, row {row}: {jx} vs {}",
                b0[row]
            );
        }
    }

    #[test]
    fn newton_lu_equals_the_general_lu_and_solves() {
        let mut seed = 7u64;
        for _ in 0..200 {
            newton_lu_case::<2>(&mut seed);
            newton_lu_case::<4>(&mut seed);
            newton_lu_case::<8>(&mut seed);
        }
        // a singular matrix: no factors (jq = S^-1 on one bearing makes a zero column pair)
        let s = [1.0, 0.0, 0.0, 1.0];
        assert!(NewtonLu::<2>::factor(&s, &[[[1.0, 0.0], [0.0, 1.0]]]).is_none());
        assert!(NewtonLu::<2>::factor(&s, &[[[f64::NAN, 0.0], [0.0, 1.0]]]).is_none());
    }

    #[test]
    fn small_lu_solves_against_the_product() {
        let mut seed = 3;
        for m in [1usize, 2, 4, 8, 12] {
            let a: Vec<f64> = (0..m * m)
                .map(|i| rnd(&mut seed) + if i % (m + 1) == 0 { 0.1 } else { 0.0 })
                .collect();
            let x: Vec<f64> = (0..m).map(|_| rnd(&mut seed)).collect();
            let mut b = vec![0.0; m];
            for j in 0..m {
                for i in 0..m {
                    b[i] += a[j * m + i] * x[j];
                }
            }
            let mut f = a.clone();
            let mut piv = vec![0; m];
            assert!(lu_factor(&mut f, m, &mut piv));
            lu_solve(&f, m, &piv, &mut b);
            let err = b
                .iter()
                .zip(&x)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-10, "m {m}: {err:e}");
        }
        let mut z = vec![0.0; 4];
        assert!(!lu_factor(&mut z, 2, &mut [0, 0]));
    }
}
