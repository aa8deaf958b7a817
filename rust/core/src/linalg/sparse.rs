//! A square sparse matrix stored by rows (sorted column lists): the storage of the assembled
//! finite-element matrices. Reading `a[(i, j)]` gives 0 outside the pattern; writing
//! `a[(i, j)] += v` inserts the entry, so that assembly code reads like dense code.

use std::ops::{Index, IndexMut};

use faer::Mat;

static ZERO: f64 = 0.0;

/// Sparse matrix by rows. Rows hold `(column, value)` sorted by column; explicit zeros may be
/// kept.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SparseMatrix {
    nrows: usize,
    ncols: usize,
    rows: Vec<Vec<(usize, f64)>>,
}

impl SparseMatrix {
    /// The zero matrix of the given shape.
    pub fn zeros(nrows: usize, ncols: usize) -> Self {
        SparseMatrix {
            nrows,
            ncols,
            rows: vec![Vec::new(); nrows],
        }
    }

    /// The entries of `a` that are not zero.
    pub fn from_dense(a: &Mat<f64>) -> Self {
        let mut s = SparseMatrix::zeros(a.nrows(), a.ncols());
        for i in 0..a.nrows() {
            s.rows[i] = (0..a.ncols())
                .filter(|&j| a[(i, j)] != 0.0)
                .map(|j| (j, a[(i, j)]))
                .collect();
        }
        s
    }

    /// `f(i, j)` on the pattern of `self` (and nothing outside it).
    pub fn map(&self, mut f: impl FnMut(usize, usize, f64) -> f64) -> Self {
        let rows = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| r.iter().map(|&(j, v)| (j, f(i, j, v))).collect())
            .collect();
        SparseMatrix {
            nrows: self.nrows,
            ncols: self.ncols,
            rows,
        }
    }

    /// `alpha a + beta b` (entries on the union of the patterns).
    pub fn lin_comb(alpha: f64, a: &SparseMatrix, beta: f64, b: &SparseMatrix) -> Self {
        assert_eq!((a.nrows, a.ncols), (b.nrows, b.ncols), "shapes differ");
        let mut out = a.map(|_, _, v| alpha * v);
        for (i, r) in b.rows.iter().enumerate() {
            for &(j, v) in r {
                out.add(i, j, beta * v);
            }
        }
        out
    }

    pub fn nrows(&self) -> usize {
        self.nrows
    }

    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Stored entries.
    pub fn nnz(&self) -> usize {
        self.rows.iter().map(Vec::len).sum()
    }

    /// Row `i`: `(column, value)` sorted by column.
    pub fn row(&self, i: usize) -> &[(usize, f64)] {
        &self.rows[i]
    }

    /// All stored entries `(row, column, value)`, row by row.
    pub fn iter(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.rows
            .iter()
            .enumerate()
            .flat_map(|(i, r)| r.iter().map(move |&(j, v)| (i, j, v)))
    }

    /// True when every stored entry is zero.
    pub fn is_zero(&self) -> bool {
        self.iter().all(|(_, _, v)| v == 0.0)
    }

    /// Entry (i, j) (0 outside the pattern).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self.rows[i].binary_search_by_key(&j, |e| e.0) {
            Ok(p) => self.rows[i][p].1,
            Err(_) => 0.0,
        }
    }

    fn entry(&mut self, i: usize, j: usize) -> &mut f64 {
        assert!(
            i < self.nrows && j < self.ncols,
            "index ({i}, {j}) out of range for a {}x{} matrix",
            self.nrows,
            self.ncols
        );
        let row = &mut self.rows[i];
        let p = match row.binary_search_by_key(&j, |e| e.0) {
            Ok(p) => p,
            Err(p) => {
                row.insert(p, (j, 0.0));
                p
            }
        };
        &mut row[p].1
    }

    /// a[(i, j)] += v.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        *self.entry(i, j) += v;
    }

    /// y += alpha A x.
    pub fn mul_add(&self, y: &mut [f64], alpha: f64, x: &[f64]) {
        for (yi, r) in y.iter_mut().zip(&self.rows) {
            let mut s = 0.0;
            for &(j, v) in r {
                s += v * x[j];
            }
            *yi += alpha * s;
        }
    }

    /// Y += alpha A X for row-major X, Y (rows of `cols` values).
    pub fn mul_rows_add(&self, y: &mut [f64], alpha: f64, x: &[f64], cols: usize) {
        for (i, r) in self.rows.iter().enumerate() {
            let yi = &mut y[i * cols..(i + 1) * cols];
            for &(j, v) in r {
                let s = alpha * v;
                for (u, w) in yi.iter_mut().zip(&x[j * cols..(j + 1) * cols]) {
                    *u += s * w;
                }
            }
        }
    }

    /// Largest |i - j| over the stored entries below (lower) and above (upper) the diagonal.
    pub fn bandwidths(&self) -> (usize, usize) {
        let (mut lo, mut up) = (0, 0);
        for (i, j, _) in self.iter() {
            if j < i {
                lo = lo.max(i - j);
            } else {
                up = up.max(j - i);
            }
        }
        (lo, up)
    }

    /// The dense copy (for small models and tests).
    pub fn to_dense(&self) -> Mat<f64> {
        let mut a = Mat::zeros(self.nrows, self.ncols);
        for (i, j, v) in self.iter() {
            a[(i, j)] = v;
        }
        a
    }
}

impl Index<(usize, usize)> for SparseMatrix {
    type Output = f64;
    #[inline]
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        match self.rows[i].binary_search_by_key(&j, |e| e.0) {
            Ok(p) => &self.rows[i][p].1,
            Err(_) => &ZERO,
        }
    }
}

impl IndexMut<(usize, usize)> for SparseMatrix {
    /// Inserts the entry (as 0) when it is not stored yet.
    #[inline]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        self.entry(i, j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_writes_and_products_match_the_dense_matrix() {
        let d = Mat::from_fn(5, 5, |i, j| {
            if (i as i64 - j as i64).abs() <= 1 || (i == 4 && j == 0) {
                (1 + i * 5 + j) as f64
            } else {
                0.0
            }
        });
        let mut s = SparseMatrix::from_dense(&d);
        assert_eq!(s.nnz(), 14);
        assert_eq!(s.bandwidths(), (4, 1));
        assert_eq!(s[(2, 4)], 0.0);
        s[(2, 4)] += 3.0;
        assert_eq!(s.get(2, 4), 3.0);
        s[(2, 4)] -= 3.0;
        assert_eq!(s.to_dense(), d);
        let x = [1.0, -2.0, 0.5, 4.0, 3.0];
        let mut y = vec![1.0; 5];
        s.mul_add(&mut y, 2.0, &x);
        for i in 0..5 {
            let want = 1.0 + 2.0 * (0..5).map(|j| d[(i, j)] * x[j]).sum::<f64>();
            assert_eq!(y[i], want);
        }
        let mut yr = vec![0.5; 10];
        let xr: Vec<f64> = x.iter().flat_map(|&v| [v, 2.0 * v]).collect();
        s.mul_rows_add(&mut yr, 2.0, &xr, 2);
        for i in 0..5 {
            assert_eq!(yr[2 * i], 0.5 + y[i] - 1.0);
            assert!((yr[2 * i + 1] - (0.5 + 2.0 * (y[i] - 1.0))).abs() < 1e-12);
        }
        let t = SparseMatrix::lin_comb(2.0, &s, -1.0, &s.map(|_, _, v| v));
        assert_eq!(t.to_dense(), d);
    }
}
