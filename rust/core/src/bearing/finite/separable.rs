//! Fast direct solver of the full-film system by separation of variables in z.
//!
//! Without journal tilt the film thickness, and so every coefficient h^3 / mu, depends on theta
//! only. The finite-volume matrix is then a sum of Kronecker products,
//! K = D (x) A_theta + T (x) C, with D = diag(control-volume heights in Z), T the axial stiffness
//! (Neumann at the mid-plane, Dirichlet at the end), A_theta the cyclic tridiagonal theta operator
//! and C = diag(h^3/mu dtheta). The generalized eigenvectors of T v = lambda D v (fixed per grid:
//! V^T D V = I, V^T T V = Lambda) decouple it into n_z / 2 cyclic tridiagonal systems of size
//! n_theta, (A_theta + lambda_m C) q_m = (V^T r)_m, solved by the Thomas algorithm with a
//! Sherman-Morrison correction for the periodic coupling: O(n_theta n_z^2) work instead of the
//! O(n_theta n_z^3) of the banded factorization. Fixed theta lines (supply grooves, held at one
//! pressure over the length) stay separable: their modal values are V^T D (p 1).
//! The Reynolds (complementarity) film fixes single nodes, which breaks the separation; it uses
//! the banded factorization of [`super::band`].

#![allow(clippy::needless_range_loop)]

use faer::{Mat, Side};

use super::grid::Grid;

/// The axial modes of a grid.
#[derive(Debug, Clone)]
pub struct AxialModes {
    pub nzh: usize,
    /// V[j * nzh + m]
    pub v: Vec<f64>,
    /// V^T[m * nzh + j] (the right-hand side transform)
    pub vt: Vec<f64>,
    pub lambda: Vec<f64>,
    /// V^T D 1 (modal values of a line held at unit pressure)
    pub unit: Vec<f64>,
}

impl AxialModes {
    pub fn new(g: &Grid) -> Self {
        let n = g.nzh;
        let dz = g.dz;
        // T: faces j - 1/2 (j >= 1) and j + 1/2 (the last one to the Dirichlet end), / dZ
        let t = |i: usize, j: usize| -> f64 {
            if i == j {
                if i == 0 {
                    1.0 / dz
                } else {
                    2.0 / dz
                }
            } else if i.abs_diff(j) == 1 {
                -1.0 / dz
            } else {
                0.0
            }
        };
        let isd: Vec<f64> = g.dzw.iter().map(|d| 1.0 / d.sqrt()).collect();
        let s = Mat::<f64>::from_fn(n, n, |i, j| isd[i] * t(i, j) * isd[j]);
        let eig = s
            .self_adjoint_eigen(Side::Lower)
            .expect("symmetric tridiagonal eigenproblem");
        let u = eig.U();
        let lam = eig.S().column_vector();
        let mut v = vec![0.0; n * n];
        let mut vt = vec![0.0; n * n];
        let mut unit = vec![0.0; n];
        let mut lambda = vec![0.0; n];
        for m in 0..n {
            lambda[m] = lam[m];
            for j in 0..n {
                let vjm = isd[j] * u[(j, m)];
                v[j * n + m] = vjm;
                vt[m * n + j] = vjm;
                unit[m] += vjm * g.dzw[j];
            }
        }
        Self {
            nzh: n,
            v,
            vt,
            lambda,
            unit,
        }
    }
}

/// Per-evaluation factors of the modal cyclic tridiagonal systems, stored line-major
/// (`[i * nzh + m]`) so that every sweep runs over all modes at once (vectorized).
#[derive(Debug, Default)]
pub struct ModalFactors {
    nt: usize,
    nzh: usize,
    /// off-diagonal between theta lines i and i + 1 (0 where a line is fixed), per theta line
    off: Vec<f64>,
    /// Thomas: inverse pivots and multipliers
    dinv: Vec<f64>,
    mult: Vec<f64>,
    /// Sherman-Morrison: z = T^-1 u, and per mode (alpha / gamma, 1 / denominator)
    z: Vec<f64>,
    ag: Vec<f64>,
    iden: Vec<f64>,
    fixed: Vec<bool>,
    work: Vec<f64>,
    tmp: Vec<f64>,
}

impl ModalFactors {
    /// Factor the modal systems for the coefficients `coef` (theta faces, then nodes) with the
    /// theta lines `fixed_lines` held.
    pub fn factor(&mut self, g: &Grid, modes: &AxialModes, coef: &[f64], fixed_lines: &[usize]) {
        let (nt, nzh) = (g.n_theta, g.nzh);
        self.nt = nt;
        self.nzh = nzh;
        self.fixed.clear();
        self.fixed.resize(nt, false);
        for &i in fixed_lines {
            self.fixed[i] = true;
        }
        let idt = 1.0 / g.dtheta;
        self.off.clear();
        self.off.extend((0..nt).map(|i| {
            let i1 = if i + 1 == nt { 0 } else { i + 1 };
            if self.fixed[i] || self.fixed[i1] {
                0.0
            } else {
                -coef[i] * idt
            }
        }));
        for v in [&mut self.dinv, &mut self.mult, &mut self.z] {
            v.resize(nzh * nt, 0.0);
        }
        self.ag.resize(nzh, 0.0);
        self.iden.resize(nzh, 0.0);
        let alpha = self.off[nt - 1];
        let lam = &modes.lambda;
        // diagonal of line i for all modes
        let diag = |i: usize, out: &mut [f64]| {
            if self.fixed[i] {
                out.fill(1.0);
            } else {
                let im = if i == 0 { nt - 1 } else { i - 1 };
                let base = (coef[i] + coef[im]) * idt;
                let cz = coef[nt + i] * g.dtheta;
                for (o, l) in out.iter_mut().zip(lam) {
                    *o = base + l * cz;
                }
            }
        };
        let mut d = vec![0.0; nzh];
        diag(0, &mut d);
        let d0 = d.clone();
        // gamma = -d0 per mode: first pivot d0 - gamma = 2 d0, last diagonal - alpha^2 / gamma
        for m in 0..nzh {
            let piv = if alpha != 0.0 { 2.0 * d0[m] } else { d0[m] };
            self.dinv[m] = 1.0 / piv;
        }
        for i in 1..nt {
            diag(i, &mut d);
            let o = self.off[i - 1];
            let (prev, cur) = self.dinv.split_at_mut(i * nzh);
            let prev = &prev[(i - 1) * nzh..];
            let mult = &mut self.mult[i * nzh..(i + 1) * nzh];
            for m in 0..nzh {
                let w = o * prev[m];
                mult[m] = w;
                let mut dd = d[m];
                if i == nt - 1 && alpha != 0.0 {
                    dd += alpha * alpha / d0[m];
                }
                cur[m] = 1.0 / (dd - w * o);
            }
        }
        if alpha != 0.0 {
            self.z.fill(0.0);
            for m in 0..nzh {
                self.z[m] = -d0[m];
                self.z[(nt - 1) * nzh + m] = alpha;
            }
            let mut z = std::mem::take(&mut self.z);
            self.thomas(&mut z);
            for m in 0..nzh {
                let ag = -alpha / d0[m];
                self.ag[m] = ag;
                self.iden[m] = 1.0 / (1.0 + z[m] + ag * z[(nt - 1) * nzh + m]);
            }
            self.z = z;
        } else {
            self.iden.fill(0.0);
        }
    }

    /// Tridiagonal sweeps over all modes at once (symmetric: sub = super = off).
    #[inline(always)]
    fn thomas(&self, r: &mut [f64]) {
        let (nt, nzh) = (self.nt, self.nzh);
        for i in 1..nt {
            let (prev, cur) = r.split_at_mut(i * nzh);
            let prev = &prev[(i - 1) * nzh..];
            for ((c, p), w) in cur[..nzh]
                .iter_mut()
                .zip(prev)
                .zip(&self.mult[i * nzh..(i + 1) * nzh])
            {
                *c -= w * p;
            }
        }
        let last = (nt - 1) * nzh;
        for (c, d) in r[last..].iter_mut().zip(&self.dinv[last..]) {
            *c *= d;
        }
        for i in (0..nt - 1).rev() {
            let o = self.off[i];
            let (cur, next) = r.split_at_mut((i + 1) * nzh);
            let cur = &mut cur[i * nzh..];
            for ((c, nx), d) in cur
                .iter_mut()
                .zip(&next[..nzh])
                .zip(&self.dinv[i * nzh..(i + 1) * nzh])
            {
                *c = (*c - o * nx) * d;
            }
        }
    }

    crate::simd::compiled_twice! {
        /// Solve K x = r in place (grid order); `fixed_value` is the pressure of the fixed lines
        /// (their entries of r are ignored, their couplings lifted into the right-hand side).
        pub fn solve(
            &mut self,
            g: &Grid,
            modes: &AxialModes,
            coef: &[f64],
            x: &mut [f64],
            fixed_value: f64,
        ) => solve_body, solve_fma;
    }

    #[inline(always)]
    fn solve_body(
        &mut self,
        g: &Grid,
        modes: &AxialModes,
        coef: &[f64],
        x: &mut [f64],
        fixed_value: f64,
    ) {
        let (nt, nzh) = (self.nt, self.nzh);
        let idt = 1.0 / g.dtheta;
        let mut rhat = std::mem::take(&mut self.work);
        rhat.resize(nzh * nt, 0.0);
        // modal right-hand sides: rhat[i][:] = V^T r_i = sum_j r_ij V[j][:]
        for i in 0..nt {
            let line = &x[g.pos[i] * nzh..(g.pos[i] + 1) * nzh];
            let out = &mut rhat[i * nzh..(i + 1) * nzh];
            out.fill(0.0);
            for (j, &r) in line.iter().enumerate() {
                for (o, v) in out.iter_mut().zip(&modes.v[j * nzh..(j + 1) * nzh]) {
                    *o += r * v;
                }
            }
        }
        for i in 0..nt {
            if self.fixed[i] {
                let (im, ip) = (
                    if i == 0 { nt - 1 } else { i - 1 },
                    if i + 1 == nt { 0 } else { i + 1 },
                );
                for m in 0..nzh {
                    let q = fixed_value * modes.unit[m];
                    rhat[i * nzh + m] = q;
                    // lift into the free neighbours
                    if !self.fixed[im] {
                        rhat[im * nzh + m] += coef[im] * idt * q;
                    }
                    if !self.fixed[ip] {
                        rhat[ip * nzh + m] += coef[i] * idt * q;
                    }
                }
            }
        }
        self.thomas(&mut rhat);
        if self.iden.iter().any(|&v| v != 0.0) {
            let last = (nt - 1) * nzh;
            let mut f = std::mem::take(&mut self.tmp);
            f.clear();
            f.extend((0..nzh).map(|m| (rhat[m] + self.ag[m] * rhat[last + m]) * self.iden[m]));
            for (ri, zi) in rhat.chunks_exact_mut(nzh).zip(self.z.chunks_exact(nzh)) {
                for ((r, z), fm) in ri.iter_mut().zip(zi).zip(&f) {
                    *r -= fm * z;
                }
            }
            self.tmp = f;
        }
        // back to the nodes: x_i = V rhat_i = sum_m rhat_im V^T[m][:]
        for i in 0..nt {
            let line = &mut x[g.pos[i] * nzh..(g.pos[i] + 1) * nzh];
            line.fill(0.0);
            for (m, &q) in rhat[i * nzh..(i + 1) * nzh].iter().enumerate() {
                for (o, v) in line.iter_mut().zip(&modes.vt[m * nzh..(m + 1) * nzh]) {
                    *o += q * v;
                }
            }
        }
        self.work = rhat;
    }
}
