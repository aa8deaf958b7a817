//! The finite-volume grid on (theta, Z = z / R) over the half bearing 0 <= z <= L/2.
//!
//! Nodes: theta_i = 2 pi i / n_theta (periodic), Z_j = j dZ for j = 0..n_z/2, the last line
//! (the bearing end, p = 0) not an unknown; the mid-plane j = 0 is a symmetry line (zero axial
//! flux), so its control volume is half as tall. Unknowns are ordered theta-major in the folded
//! sequence 0, 1, n-1, 2, n-2, ... so that periodic neighbours are at most two theta-lines apart:
//! the matrix is banded with half-bandwidth 2 n_z / 2 (see [`super::band`]).

#![allow(clippy::needless_range_loop)]

use std::f64::consts::TAU;

/// Marker for the bearing end (Dirichlet p = 0) as the second node of a face.
pub const END: u32 = u32::MAX;

/// One face of the finite-volume mesh between unknowns `a` and `b` (or `a` and the end).
/// Its coefficient is `coef[ci] * geo`, where `coef[ci]` = h^3 / mu (dimensionless) at the face
/// angle `ci` (theta-faces 0..n, at theta_{i+1/2}) or the node angle (axial faces n..2n).
#[derive(Debug, Clone, Copy)]
pub struct Face {
    pub a: u32,
    pub b: u32,
    pub ci: u32,
    pub geo: f64,
}

#[derive(Debug, Clone)]
pub struct Grid {
    pub n_theta: usize,
    /// axial unknowns per theta line (n_z / 2)
    pub nzh: usize,
    pub dtheta: f64,
    /// axial spacing in Z = z / R
    pub dz: f64,
    /// unknowns and half-bandwidth
    pub n: usize,
    pub bw: usize,
    /// folded position of theta line i
    pub pos: Vec<usize>,
    /// theta line at folded position p (the inverse of `pos`)
    pub line_of: Vec<usize>,
    /// (cos, sin) at the coefficient angles: theta-faces then nodes (2 n_theta)
    pub cs: Vec<(f64, f64)>,
    /// (cos, sin) of the node angles
    pub node_cs: Vec<(f64, f64)>,
    /// control-volume height in Z per axial index
    pub dzw: Vec<f64>,
    /// axial quadrature weights of the force integral (composite Simpson, 3/8 rule on the last
    /// three intervals when n_z / 2 is odd: exact for the parabolic axial profile of short films)
    pub qw: Vec<f64>,
    pub faces: Vec<Face>,
    /// right-hand side per unit (A, B): the control-volume integrals of cos and sin
    pub rc: Vec<f64>,
    pub rs: Vec<f64>,
}

impl Grid {
    /// `half_length` = L / (2 R) (the Z extent of the half bearing).
    pub fn new(n_theta: usize, n_z: usize, half_length: f64) -> Self {
        let nzh = n_z / 2;
        let dtheta = TAU / n_theta as f64;
        let dz = half_length / nzh as f64;
        let mut seq = Vec::with_capacity(n_theta);
        seq.push(0);
        let (mut lo, mut hi) = (1, n_theta - 1);
        while lo <= hi {
            seq.push(lo);
            if hi != lo {
                seq.push(hi);
            }
            lo += 1;
            hi -= 1;
        }
        let mut pos = vec![0; n_theta];
        for (p, &i) in seq.iter().enumerate() {
            pos[i] = p;
        }
        let n = n_theta * nzh;
        let idx = |i: usize, j: usize| (pos[i] * nzh + j) as u32;
        let mut bw = 0;
        let node_cs: Vec<(f64, f64)> = (0..n_theta)
            .map(|i| (i as f64 * dtheta).sin_cos())
            .map(|(s, c)| (c, s))
            .collect();
        let mut cs: Vec<(f64, f64)> = (0..n_theta)
            .map(|i| ((i as f64 + 0.5) * dtheta).sin_cos())
            .map(|(s, c)| (c, s))
            .collect();
        cs.extend_from_slice(&node_cs);
        let dzw: Vec<f64> = (0..nzh)
            .map(|j| if j == 0 { 0.5 * dz } else { dz })
            .collect();
        let qw = axial_weights(nzh, dz);
        let mut faces = Vec::with_capacity(2 * n);
        for i in 0..n_theta {
            let i1 = (i + 1) % n_theta;
            for (j, &w) in dzw.iter().enumerate() {
                let (a, b) = (idx(i, j), idx(i1, j));
                bw = bw.max(a.abs_diff(b) as usize);
                faces.push(Face {
                    a,
                    b,
                    ci: i as u32,
                    geo: w / dtheta,
                });
            }
        }
        for i in 0..n_theta {
            for j in 0..nzh {
                let b = if j + 1 < nzh { idx(i, j + 1) } else { END };
                faces.push(Face {
                    a: idx(i, j),
                    b,
                    ci: (n_theta + i) as u32,
                    geo: dtheta / dz,
                });
            }
        }
        // Control-volume integrals of cos, sin over [theta_i -+ dtheta / 2] x [Z-extent].
        let sinc = 2.0 * (0.5 * dtheta).sin();
        let mut rc = vec![0.0; n];
        let mut rs = vec![0.0; n];
        for i in 0..n_theta {
            for (j, &w) in dzw.iter().enumerate() {
                let k = idx(i, j) as usize;
                rc[k] = w * sinc * node_cs[i].0;
                rs[k] = w * sinc * node_cs[i].1;
            }
        }
        Self {
            n_theta,
            nzh,
            dtheta,
            dz,
            n,
            bw: bw.max(1).min(n - 1),
            pos,
            line_of: seq,
            cs,
            node_cs,
            dzw,
            qw,
            faces,
            rc,
            rs,
        }
    }

    /// Unknown index of node (theta line i, axial line j).
    #[inline(always)]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        self.pos[i] * self.nzh + j
    }
}

/// Quadrature weights on Z_j = j dz, j = 0..nzh (the end value, where p = 0, is dropped).
fn axial_weights(nzh: usize, dz: f64) -> Vec<f64> {
    let mut w = vec![0.0; nzh + 1];
    let simpson_to = if nzh.is_multiple_of(2) { nzh } else { nzh - 3 };
    for k in (0..simpson_to).step_by(2) {
        w[k] += dz / 3.0;
        w[k + 1] += 4.0 * dz / 3.0;
        w[k + 2] += dz / 3.0;
    }
    if !nzh.is_multiple_of(2) {
        let b = simpson_to;
        for (o, c) in [1.0, 3.0, 3.0, 1.0].into_iter().enumerate() {
            w[b + o] += 3.0 * dz / 8.0 * c;
        }
    }
    w.truncate(nzh);
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folded_ordering_is_banded_and_complete() {
        for (nt, nz) in [(16, 4), (17, 6), (72, 24), (73, 8)] {
            let g = Grid::new(nt, nz, 0.6);
            let mut seen = vec![false; nt];
            for &p in &g.pos {
                assert!(!seen[p]);
                seen[p] = true;
            }
            assert_eq!(g.bw, 2 * (nz / 2), "{nt} x {nz}");
            assert_eq!(g.faces.len(), 2 * g.n);
            // the right-hand side basis integrates cos over the whole half film to ~0
            let s: f64 = g.rc.iter().sum();
            assert!(s.abs() < 1e-12);
        }
        // the weights integrate 1 - (Z / Zh)^2 exactly (the short-bearing profile)
        for nzh in 2..9 {
            let w = axial_weights(nzh, 1.0 / nzh as f64);
            let q: f64 = w
                .iter()
                .enumerate()
                .map(|(j, w)| w * (1.0 - (j as f64 / nzh as f64).powi(2)))
                .sum();
            assert!((q - 2.0 / 3.0).abs() < 1e-14, "{nzh}: {q}");
        }
    }
}
