//! Force table of a plain Newtonian finite bearing over the reduced state, for the time loop.
//!
//! # Reduced variables
//! The discrete film force is Phi(X, Y, A, B) (see [`super::reynolds`]). Two exact properties
//! reduce it to a function of two variables:
//! * homogeneity: P(X, Y, s A, s B) = s P(X, Y, A, B) for s > 0 (the right-hand side is linear in
//!   (A, B), and both the clipping of the Gumbel film and the complementarity conditions of the
//!   Reynolds film are positively homogeneous);
//! * rotational invariance of the plain bearing: rotating (X, Y) and (A, B) together rotates the
//!   force (exact on the grid for rotations by multiples of the grid spacing, and to the
//!   discretization error otherwise).
//!
//! Hence, with G = |(A, B)|, theta_g = atan2(B, A) and the journal position (xi, eta) =
//! R(-theta_g)(X, Y) = eps (cos psi, sin psi) in the frame of the squeeze-wedge vector,
//!
//! ```text
//! Phi = G R(theta_g) f(eps, psi),   f(eps, psi) = Phi(eps cos psi, eps sin psi, 1, 0).
//! ```
//!
//! f depends only on L/D, the grid and the cavitation model: one table serves every bearing of
//! that L/D, whatever its radius, clearance, viscosity or speed (Omega = 0, pure squeeze,
//! included). The squeeze-to-wedge ratio of the state is carried by psi: a pure wedge
//! (v = 0) has psi = -pi/2 (the eccentricity lags (A, B) by 90 degrees).
//!
//! # Interpolation
//! Bicubic Hermite on nodes uniform in u = -ln(1 - eps) (spacing proportional to the distance to
//! the wall, where the force grows like a power of 1 / (1 - eps)) and uniform periodic in psi,
//! with values and the exact first derivatives f_eps, f_psi from the adjoint solve; the twist
//! f_eps_psi by fourth-order periodic differences of f_eps in psi. The interpolant is C1, and its
//! Jacobian is the exact derivative of the interpolated force (consistent for Newton).
//! Outside the table (eps > max_eccentricity) and at the non-differentiable state G = 0 the
//! bearing solves the film directly.
//!
//! # Cache
//! A versioned little-endian binary file `finite-<key>.bin`, key = 64-bit FNV-1a hash of the
//! format version, L/D, grid, cavitation model and table sizes; the file ends with an FNV-1a
//! checksum of its content. A file that is short, damaged or of another key is rebuilt.

use std::f64::consts::TAU;
use std::path::Path;

use rayon::prelude::*;

use super::reynolds::Raw;
use super::spec::TableSpec;
use super::FiniteBearing;
use crate::error::{Error, Result};

/// Format version of the cache file (bump on any change of layout or meaning).
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"MRRFTAB\0";
/// Below this eccentricity ratio the table is evaluated at it (the polar frame is singular at 0).
const EPS_MIN: f64 = 1e-9;
/// Values per node: f, f_eps, f_psi, f_eps_psi, each (x, y).
const NV: usize = 8;

/// The tabulated reduced force f(eps, psi) with its derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceTable {
    pub key: u64,
    n_eps: usize,
    n_psi: usize,
    eps_max: f64,
    du: f64,
    dpsi: f64,
    eps: Vec<f64>,
    data: Vec<f64>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Cache key of a bearing's table.
pub fn table_key(b: &FiniteBearing, t: &TableSpec) -> u64 {
    let s = &b.spec;
    let ld = s.length / (2.0 * s.radius);
    let text = format!(
        "v{FORMAT_VERSION};ld={:016x};nt={};nz={};cav={:?};ne={};np={};em={:016x}",
        ld.to_bits(),
        s.n_theta,
        s.n_z,
        s.cavitation,
        t.eccentricity_points,
        t.angle_points,
        t.max_eccentricity.to_bits()
    );
    fnv1a(text.as_bytes())
}

impl ForceTable {
    /// Load the table from `dir` when a valid file is there, else build it (in parallel) and
    /// try to store it (a cache that cannot be written is not an error).
    pub fn load_or_build(b: &FiniteBearing, t: &TableSpec, dir: Option<&Path>) -> Result<Self> {
        let key = table_key(b, t);
        let path = dir.map(|d| d.join(format!("finite-{key:016x}.bin")));
        if let Some(p) = &path {
            if let Ok(bytes) = std::fs::read(p) {
                if let Some(tab) = Self::decode(&bytes, key, t) {
                    return Ok(tab);
                }
            }
        }
        let tab = Self::build(b, t)?;
        if let (Some(p), Some(d)) = (&path, dir) {
            let _ = std::fs::create_dir_all(d);
            let tmp = p.with_extension(format!("tmp{}", std::process::id()));
            if std::fs::write(&tmp, tab.encode()).is_ok() {
                let _ = std::fs::rename(&tmp, p);
            }
            let _ = std::fs::remove_file(&tmp);
        }
        Ok(tab)
    }

    /// Build the table by direct solves at every node (rayon over the nodes).
    pub fn build(b: &FiniteBearing, t: &TableSpec) -> Result<Self> {
        let (ne, np) = (t.eccentricity_points, t.angle_points);
        let umax = -(1.0 - t.max_eccentricity).ln();
        let du = umax / (ne - 1) as f64;
        let dpsi = TAU / np as f64;
        let eps: Vec<f64> = (0..ne).map(|i| if i + 1 == ne { t.max_eccentricity } else { -(-(i as f64) * du).exp_m1() }).collect();
        let nodes: Vec<[f64; NV]> = (0..ne * np)
            .into_par_iter()
            .map(|idx| {
                let (i, j) = (idx / np, idx % np);
                let (sp, cp) = (j as f64 * dpsi).sin_cos();
                let e = eps[i];
                let r = b.solve_reduced(e * cp, e * sp, 1.0, 0.0, 0.0)?;
                let mut v = [0.0; NV];
                for k in 0..2 {
                    v[k] = r.phi[k];
                    v[2 + k] = cp * r.d_x[k] + sp * r.d_y[k];
                    v[4 + k] = e * (-sp * r.d_x[k] + cp * r.d_y[k]);
                }
                Ok(v)
            })
            .collect::<Result<Vec<_>>>()?;
        let mut data: Vec<f64> = nodes.iter().flatten().copied().collect();
        // twist: d/dpsi of f_eps, fourth-order periodic differences
        for i in 0..ne {
            for j in 0..np {
                let at = |jj: isize| nodes[i * np + (jj.rem_euclid(np as isize)) as usize];
                let jj = j as isize;
                let (m2, m1, p1, p2) = (at(jj - 2), at(jj - 1), at(jj + 1), at(jj + 2));
                for k in 0..2 {
                    data[(i * np + j) * NV + 6 + k] = (m2[2 + k] - 8.0 * m1[2 + k] + 8.0 * p1[2 + k] - p2[2 + k]) / (12.0 * dpsi);
                }
            }
        }
        let key = table_key(b, t);
        if data.iter().any(|v| !v.is_finite()) {
            return Err(Error::NoConvergence("finite bearing table: a node gave a non-finite force".into()));
        }
        Ok(Self { key, n_eps: ne, n_psi: np, eps_max: t.max_eccentricity, du, dpsi, eps, data })
    }

    /// Largest tabulated eccentricity ratio.
    pub fn max_eccentricity(&self) -> f64 {
        self.eps_max
    }

    /// f, f_eps, f_psi at (eps, psi) by bicubic Hermite interpolation.
    #[inline]
    fn interp(&self, e: f64, psi: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let u = -(-e).ln_1p();
        let i = ((u / self.du) as usize).min(self.n_eps - 2);
        let (e0, e1) = (self.eps[i], self.eps[i + 1]);
        let he = e1 - e0;
        let t = (e - e0) / he;
        let q = psi / self.dpsi;
        let jf = q.floor();
        let s = q - jf;
        let j0 = (jf as isize).rem_euclid(self.n_psi as isize) as usize;
        let j1 = if j0 + 1 == self.n_psi { 0 } else { j0 + 1 };
        let hp = self.dpsi;
        // Hermite basis (value part, derivative part) and their derivatives.
        let basis = |t: f64| {
            let (t2, t3) = (t * t, t * t * t);
            ([2.0 * t3 - 3.0 * t2 + 1.0, -2.0 * t3 + 3.0 * t2], [t3 - 2.0 * t2 + t, t3 - t2], [6.0 * t2 - 6.0 * t, -6.0 * t2 + 6.0 * t], [3.0 * t2 - 4.0 * t + 1.0, 3.0 * t2 - 2.0 * t])
        };
        let (a, abar, da, dabar) = basis(t);
        let (bv, bbar, db, dbbar) = basis(s);
        let mut f = [0.0; 2];
        let mut fe = [0.0; 2];
        let mut fp = [0.0; 2];
        for (ia, ii) in [i, i + 1].into_iter().enumerate() {
            for (ib, jj) in [j0, j1].into_iter().enumerate() {
                let d = &self.data[(ii * self.n_psi + jj) * NV..(ii * self.n_psi + jj + 1) * NV];
                for k in 0..2 {
                    let (v, ve, vp, vep) = (d[k], he * d[2 + k], hp * d[4 + k], he * hp * d[6 + k]);
                    f[k] += a[ia] * (bv[ib] * v + bbar[ib] * vp) + abar[ia] * (bv[ib] * ve + bbar[ib] * vep);
                    fe[k] += da[ia] * (bv[ib] * v + bbar[ib] * vp) + dabar[ia] * (bv[ib] * ve + bbar[ib] * vep);
                    fp[k] += a[ia] * (db[ib] * v + dbbar[ib] * vp) + abar[ia] * (db[ib] * ve + dbbar[ib] * vep);
                }
            }
        }
        for k in 0..2 {
            fe[k] /= he;
            fp[k] /= hp;
        }
        (f, fe, fp)
    }

    /// Reduced force and derivatives at (X, Y) with eccentricity ratio `eps` and right-hand side
    /// (A, B); `None` outside the table or at A = B = 0 (the caller then solves directly).
    #[inline]
    pub fn eval(&self, xx: f64, yy: f64, eps: f64, (a, b): (f64, f64)) -> Option<Raw> {
        let g = a.hypot(b);
        if eps > self.eps_max || g.is_nan() || g <= 0.0 {
            return None;
        }
        let (cg, sg) = (a / g, b / g);
        let xi = xx * cg + yy * sg;
        let eta = -xx * sg + yy * cg;
        let (e, cp, sp, psi) = if eps > EPS_MIN {
            let psi = eta.atan2(xi);
            (eps, xi / eps, eta / eps, if psi < 0.0 { psi + TAU } else { psi })
        } else {
            (EPS_MIN, 1.0, 0.0, 0.0)
        };
        let (f, fe, fp) = self.interp(e, psi);
        let rot = |v: [f64; 2]| [cg * v[0] - sg * v[1], sg * v[0] + cg * v[1]];
        let mut fxi = [0.0; 2];
        let mut feta = [0.0; 2];
        for k in 0..2 {
            fxi[k] = cp * fe[k] - sp * fp[k] / e;
            feta[k] = sp * fe[k] + cp * fp[k] / e;
        }
        let q = [-f[1] - fp[0], f[0] - fp[1]];
        let phi = rot([g * f[0], g * f[1]]);
        let d_x = rot([g * (fxi[0] * cg - feta[0] * sg), g * (fxi[1] * cg - feta[1] * sg)]);
        let d_y = rot([g * (fxi[0] * sg + feta[0] * cg), g * (fxi[1] * sg + feta[1] * cg)]);
        let d_a = rot([cg * f[0] - sg * q[0], cg * f[1] - sg * q[1]]);
        let d_b = rot([sg * f[0] + cg * q[0], sg * f[1] + cg * q[1]]);
        Some(Raw { phi, d_x, d_y, d_a, d_b, steps: 0 })
    }

    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(48 + 8 * self.data.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&self.key.to_le_bytes());
        out.extend_from_slice(&(self.n_eps as u32).to_le_bytes());
        out.extend_from_slice(&(self.n_psi as u32).to_le_bytes());
        out.extend_from_slice(&self.eps_max.to_le_bytes());
        out.extend_from_slice(&(self.data.len() as u64).to_le_bytes());
        for v in &self.data {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Parse a cache file; `None` when it is damaged or belongs to another table.
    fn decode(bytes: &[u8], key: u64, t: &TableSpec) -> Option<Self> {
        let head = 8 + 4 + 8 + 4 + 4 + 8 + 8;
        if bytes.len() < head + 8 || &bytes[..8] != MAGIC {
            return None;
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(sum.try_into().ok()?) {
            return None;
        }
        let u32_at = |o: usize| u32::from_le_bytes(body[o..o + 4].try_into().unwrap());
        let u64_at = |o: usize| u64::from_le_bytes(body[o..o + 8].try_into().unwrap());
        let (ver, k, ne, np) = (u32_at(8), u64_at(12), u32_at(20) as usize, u32_at(24) as usize);
        let em = f64::from_bits(u64_at(28));
        let len = u64_at(36) as usize;
        if ver != FORMAT_VERSION || k != key || ne != t.eccentricity_points || np != t.angle_points || em != t.max_eccentricity {
            return None;
        }
        if len != ne * np * NV || body.len() != head + 8 * len {
            return None;
        }
        let data: Vec<f64> = body[head..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
        if data.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let umax = -(1.0 - em).ln();
        let du = umax / (ne - 1) as f64;
        let eps = (0..ne).map(|i| if i + 1 == ne { em } else { -(-(i as f64) * du).exp_m1() }).collect();
        Some(Self { key, n_eps: ne, n_psi: np, eps_max: em, du, dpsi: TAU / np as f64, eps, data })
    }
}
