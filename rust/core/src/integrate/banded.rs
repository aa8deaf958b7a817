//! The band form of the linear part for large models: M, G and C stored by diagonals in a
//! bandwidth-reducing order, and per factorization level the band LU of
//! `K_hat = m0 M + a1 (speed G + C) + K` with `D = speed G + C`. A step then costs two band
//! products and one band solve, O(n b), instead of the dense n x 2n product.

use super::scheme::Coefs;
use crate::fe::assemble::Assembled;
use crate::linalg::band::{row_width, BandLu, BandMatrix, SingularPivot};
use crate::linalg::order::{band_ordering, Ordering};
use crate::linalg::symmetric_pattern;

/// The model's matrices in band form (built once per stepper).
#[derive(Debug)]
pub(super) struct BandModel {
    pub ord: Ordering,
    /// half bandwidth in `ord`
    pub b: usize,
    /// offset of the values in the padded work vector of the band solves
    pub pad: usize,
    pub m: BandMatrix,
    /// G (None when G = 0)
    pub g: Option<BandMatrix>,
    /// the LU of M (for the accelerations from the equation of motion)
    pub m_lu: BandLu,
    /// the gravity load W in the band order
    pub w: Vec<f64>,
}

impl BandModel {
    pub fn new(asm: &Assembled, g_is_zero: bool) -> Result<BandModel, SingularPivot> {
        let n = asm.n_dof;
        let adj = symmetric_pattern(n, &[&asm.m, &asm.g, &asm.c, &asm.k]);
        let (ord, b) = band_ordering(&adj);
        let m = BandMatrix::from_sparse(&[(1.0, &asm.m)], &ord, b);
        let g = (!g_is_zero).then(|| BandMatrix::from_sparse(&[(1.0, &asm.g)], &ord, b));
        let m_lu = factor(asm, &ord, b, [1.0, 0.0, 0.0, 0.0])?;
        let w = ord.old().iter().map(|&o| asm.gravity[o]).collect();
        Ok(BandModel {
            ord,
            b,
            pad: row_width(b, b),
            m,
            g,
            m_lu,
            w,
        })
    }

    /// Solve A x = r for a right-hand side in the original numbering (`lu` in the band order).
    pub fn solve_original(&self, lu: &BandLu, r: &mut [f64]) {
        let mut p: Vec<f64> = self.ord.old().iter().map(|&o| r[o]).collect();
        lu.solve(&mut p);
        for (k, &o) in self.ord.old().iter().enumerate() {
            r[o] = p[k];
        }
    }
}

impl BandModel {
    /// X <- A^-1 X for a row-major X (n rows of `cols` values) in the original numbering (`lu` in
    /// the band order).
    pub fn solve_rows_original(&self, lu: &BandLu, x: &mut [f64], cols: usize) {
        let old = self.ord.old();
        let mut p = vec![0.0; x.len()];
        for (k, &o) in old.iter().enumerate() {
            p[k * cols..(k + 1) * cols].copy_from_slice(&x[o * cols..(o + 1) * cols]);
        }
        lu.solve_rows(&mut p, cols);
        for (k, &o) in old.iter().enumerate() {
            x[o * cols..(o + 1) * cols].copy_from_slice(&p[k * cols..(k + 1) * cols]);
        }
    }
}

/// The band LU of `cm M + cg G + cc C + ck K` in the order `ord`.
/// Without row swaps (see [`BandLu::factor_with`]) unless the factors grow, then with partial
/// pivoting.
pub(super) fn factor(
    asm: &Assembled,
    ord: &Ordering,
    b: usize,
    [cm, cg, cc, ck]: [f64; 4],
) -> Result<BandLu, SingularPivot> {
    let fill = |set: &mut dyn FnMut(usize, usize, f64)| {
        for (coef, a) in [(cm, &asm.m), (cg, &asm.g), (cc, &asm.c), (ck, &asm.k)] {
            if coef != 0.0 {
                for (i, j, v) in a.iter() {
                    set(ord.new_of(i), ord.new_of(j), coef * v);
                }
            }
        }
    };
    BandLu::factor_with(asm.n_dof, b, b, false, fill)
        .or_else(|_| BandLu::factor_with(asm.n_dof, b, b, true, fill))
}

/// The band operators of one factorization level.
#[derive(Debug)]
pub(super) struct BandLevel {
    pub lu: BandLu,
    /// D = speed G + C in the band order
    pub d: BandMatrix,
}

impl BandLevel {
    pub fn new(
        asm: &Assembled,
        model: &BandModel,
        c: &Coefs,
        speed: f64,
    ) -> Result<BandLevel, SingularPivot> {
        let lu = factor(asm, &model.ord, model.b, [c.m0, c.a1 * speed, c.a1, 1.0])?;
        let d = BandMatrix::from_sparse(&[(speed, &asm.g), (1.0, &asm.c)], &model.ord, model.b);
        Ok(BandLevel { lu, d })
    }
}
