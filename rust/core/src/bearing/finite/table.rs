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
//! package version, the format and solver versions, the solver's settings, L/D, grid,
//! cavitation model and table sizes ([`key_text`]); the file ends with an FNV-1a checksum of its
//! content. A file that is short, damaged or of another key is rebuilt (see [`super::cache`],
//! which also keeps the tables in memory).

use std::f64::consts::TAU;

use rayon::prelude::*;

use super::reynolds::{Raw, MAX_ACTIVE_SET_STEPS};
use super::spec::TableSpec;
use super::FiniteBearing;
use crate::bearing::lanes::Lane;
use crate::error::{Error, Result, Solver};

/// Format version of the cache file (bump on any change of layout or meaning).
pub const FORMAT_VERSION: u32 = 1;
/// Version of the film solver and of the table's construction from it (bump on any change of
/// the discretization, the cavitation solvers or the node values that keeps the format: the
/// package version in the key covers releases, this covers changes between them).
pub const SOLVER_VERSION: u32 = 1;
/// Size of the file header: magic, format version, key, sizes, largest eccentricity, length.
const HEAD: usize = 8 + 4 + 8 + 4 + 4 + 8 + 8;
const MAGIC: &[u8; 8] = b"MRRFTAB\0";
/// Below this eccentricity ratio the table is evaluated at it (the polar frame is singular at 0).
pub(super) const EPS_MIN: f64 = 1e-9;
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
    /// 1 / du and 1 / dpsi
    inv_du: f64,
    inv_dpsi: f64,
    eps: Vec<f64>,
    data: Vec<f64>,
    /// 1 / (eps_{i+1} - eps_i) per eccentricity interval
    inv_he: Vec<f64>,
    /// per cell (i, j), per component: the 16 coefficients c[m][n] of the bicubic
    /// sum c_mn t^m s^n in the cell's unit coordinates (t in eps, s in psi)
    cells: Vec<[f64; 32]>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Everything a table's values depend on, as text: the package, format and solver versions,
/// the solver's settings, L/D, the grid, the cavitation model and the table's sizes.
pub fn key_text(b: &FiniteBearing, t: &TableSpec) -> String {
    let s = &b.spec;
    let ld = s.length / (2.0 * s.radius);
    format!(
        "mrrotor {};format {FORMAT_VERSION};solver {SOLVER_VERSION};active_set_steps={MAX_ACTIVE_SET_STEPS};eps_min={EPS_MIN:e};\
         ld={:016x};nt={};nz={};cav={:?};ne={};np={};em={:016x}",
        env!("CARGO_PKG_VERSION"),
        ld.to_bits(),
        s.n_theta,
        s.n_z,
        s.cavitation,
        t.eccentricity_points,
        t.angle_points,
        t.max_eccentricity.to_bits()
    )
}

/// Cache key of a bearing's table: the FNV-1a hash of [`key_text`].
pub fn table_key(b: &FiniteBearing, t: &TableSpec) -> u64 {
    fnv1a(key_text(b, t).as_bytes())
}

impl ForceTable {
    /// Build the table by direct solves at every node (rayon over the nodes).
    pub fn build(b: &FiniteBearing, t: &TableSpec) -> Result<Self> {
        let (ne, np) = (t.eccentricity_points, t.angle_points);
        let umax = -(1.0 - t.max_eccentricity).ln();
        let du = umax / (ne - 1) as f64;
        let dpsi = TAU / np as f64;
        let eps: Vec<f64> = (0..ne)
            .map(|i| {
                if i + 1 == ne {
                    t.max_eccentricity
                } else {
                    -(-(i as f64) * du).exp_m1()
                }
            })
            .collect();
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
                    data[(i * np + j) * NV + 6 + k] =
                        (m2[2 + k] - 8.0 * m1[2 + k] + 8.0 * p1[2 + k] - p2[2 + k]) / (12.0 * dpsi);
                }
            }
        }
        let key = table_key(b, t);
        if data.iter().any(|v| !v.is_finite()) {
            return Err(Error::no_convergence(
                Solver::ForceTable,
                "finite bearing table: a node gave a non-finite force",
            ));
        }
        Ok(Self::with_cells(key, ne, np, t.max_eccentricity, data))
    }

    /// Largest tabulated eccentricity ratio.
    pub fn max_eccentricity(&self) -> f64 {
        self.eps_max
    }

    /// The table from its node data: the eccentricity nodes and the bicubic coefficients of
    /// every cell (derived data, not stored in the cache file).
    fn with_cells(key: u64, ne: usize, np: usize, em: f64, data: Vec<f64>) -> Self {
        let du = -(1.0 - em).ln() / (ne - 1) as f64;
        let dpsi = TAU / np as f64;
        let eps: Vec<f64> = (0..ne)
            .map(|i| {
                if i + 1 == ne {
                    em
                } else {
                    -(-(i as f64) * du).exp_m1()
                }
            })
            .collect();
        let inv_he: Vec<f64> = eps.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        // Hermite to power basis on [0, 1]: p(t) = [1 t t^2 t^3] M [p0 p1 p0' p1']^T
        const M: [[f64; 4]; 4] = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [-3.0, 3.0, -2.0, -1.0],
            [2.0, -2.0, 1.0, 1.0],
        ];
        let mut cells = vec![[0.0; 32]; (ne - 1) * np];
        for i in 0..ne - 1 {
            let he = eps[i + 1] - eps[i];
            for j in 0..np {
                let j1 = if j + 1 == np { 0 } else { j + 1 };
                let node =
                    |ii: usize, jj: usize| &data[(ii * np + jj) * NV..(ii * np + jj + 1) * NV];
                for k in 0..2 {
                    // G[a][b]: rows (f at t=0, f at t=1, f_t at 0, f_t at 1), columns likewise in s
                    let mut gm = [[0.0; 4]; 4];
                    for (ia, ii) in [i, i + 1].into_iter().enumerate() {
                        for (ib, jj) in [j, j1].into_iter().enumerate() {
                            let d = node(ii, jj);
                            gm[ia][ib] = d[k];
                            gm[2 + ia][ib] = he * d[2 + k];
                            gm[ia][2 + ib] = dpsi * d[4 + k];
                            gm[2 + ia][2 + ib] = he * dpsi * d[6 + k];
                        }
                    }
                    let mut mg = [[0.0; 4]; 4];
                    for m in 0..4 {
                        for b in 0..4 {
                            mg[m][b] = (0..4).map(|a| M[m][a] * gm[a][b]).sum();
                        }
                    }
                    let c = &mut cells[i * np + j][16 * k..16 * (k + 1)];
                    for m in 0..4 {
                        for n in 0..4 {
                            c[4 * m + n] = (0..4).map(|b| mg[m][b] * M[n][b]).sum();
                        }
                    }
                }
            }
        }
        Self {
            key,
            n_eps: ne,
            n_psi: np,
            eps_max: em,
            du,
            dpsi,
            inv_du: 1.0 / du,
            inv_dpsi: 1.0 / dpsi,
            eps,
            data,
            inv_he,
            cells,
        }
    }

    /// Eccentricity interval holding `e` (0 < e <= eps_max): the nodes are uniform in
    /// u = -ln(1 - eps), so a first guess from the binary exponent of 1 - e (log2 to within
    /// 0.09) is at most a step or two away; the comparisons make it exact.
    #[inline(always)]
    fn eps_cell(&self, e: f64) -> usize {
        let w = 1.0 - e;
        let bits = w.to_bits();
        let ex = ((bits >> 52) & 0x7ff) as f64 - 1023.0;
        let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
        let u = -(ex + (m - 1.0)) * std::f64::consts::LN_2;
        let last = self.n_eps - 2;
        // (a conversion to i64 is cheaper than to usize; u >= 0 up to rounding, NaN gives 0)
        let mut i = ((u * self.inv_du) as i64).clamp(0, last as i64) as usize;
        while i > 0 && e < self.eps[i] {
            i -= 1;
        }
        while i < last && e >= self.eps[i + 1] {
            i += 1;
        }
        i
    }

    /// f, f_eps, f_psi at (eps, psi) (0 <= psi <= 2 pi) from the cell's bicubic coefficients.
    #[inline]
    fn interp(&self, e: f64, psi: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let (c, t, s, ihe, idp) = self.locate(e, psi);
        let mut f = [0.0; 2];
        let mut fe = [0.0; 2];
        let mut fp = [0.0; 2];
        for k in 0..2 {
            let c = &c[16 * k..16 * (k + 1)];
            // per power of t: the cubic in s and its s-derivative (Horner)
            let mut r = [0.0; 4];
            let mut rs = [0.0; 4];
            // (plain products: mul_add is a library call on targets without FMA)
            for m in 0..4 {
                let (c0, c1, c2, c3) = (c[4 * m], c[4 * m + 1], c[4 * m + 2], c[4 * m + 3]);
                r[m] = ((c3 * s + c2) * s + c1) * s + c0;
                rs[m] = (3.0 * c3 * s + 2.0 * c2) * s + c1;
            }
            f[k] = ((r[3] * t + r[2]) * t + r[1]) * t + r[0];
            fe[k] = ((3.0 * r[3] * t + 2.0 * r[2]) * t + r[1]) * ihe;
            fp[k] = (((rs[3] * t + rs[2]) * t + rs[1]) * t + rs[0]) * idp;
        }
        (f, fe, fp)
    }

    /// The cell holding (eps, psi) (0 < eps <= eps_max, 0 <= psi <= 2 pi), its unit
    /// coordinates (t in eps, s in psi) and the factors of the derivatives,
    /// 1 / (eps_{i+1} - eps_i) and 1 / dpsi.
    #[inline(always)]
    pub(super) fn locate(&self, e: f64, psi: f64) -> (&[f64; 32], f64, f64, f64, f64) {
        let i = self.eps_cell(e);
        let t = (e - self.eps[i]) * self.inv_he[i];
        let idp = self.inv_dpsi;
        let q = psi * idp;
        let mut j = q as i64 as usize; // q >= 0: truncation is the floor
        let s = q - j as f64;
        if j >= self.n_psi {
            j -= self.n_psi;
        }
        (&self.cells[i * self.n_psi + j], t, s, self.inv_he[i], idp)
    }

    /// The interpolant in the Hermite basis at the nodes (the reference for [`Self::interp`]).
    #[cfg(test)]
    pub(crate) fn interp_hermite(&self, e: f64, psi: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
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
            (
                [2.0 * t3 - 3.0 * t2 + 1.0, -2.0 * t3 + 3.0 * t2],
                [t3 - 2.0 * t2 + t, t3 - t2],
                [6.0 * t2 - 6.0 * t, -6.0 * t2 + 6.0 * t],
                [3.0 * t2 - 4.0 * t + 1.0, 3.0 * t2 - 2.0 * t],
            )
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
                    f[k] += a[ia] * (bv[ib] * v + bbar[ib] * vp)
                        + abar[ia] * (bv[ib] * ve + bbar[ib] * vep);
                    fe[k] += da[ia] * (bv[ib] * v + bbar[ib] * vp)
                        + dabar[ia] * (bv[ib] * ve + bbar[ib] * vep);
                    fp[k] += a[ia] * (db[ib] * v + dbbar[ib] * vp)
                        + abar[ia] * (db[ib] * ve + dbbar[ib] * vep);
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
        let g2 = a * a + b * b;
        if !(eps <= self.eps_max && g2 > 0.0 && g2.is_finite()) {
            return None;
        }
        let g = g2.sqrt();
        let (cg, sg) = (a / g, b / g);
        let xi = xx * cg + yy * sg;
        let eta = -xx * sg + yy * cg;
        let (e, cp, sp, psi) = if eps > EPS_MIN {
            let psi = eta.atan2(xi);
            (
                eps,
                xi / eps,
                eta / eps,
                if psi < 0.0 { psi + TAU } else { psi },
            )
        } else {
            (EPS_MIN, 1.0, 0.0, 0.0)
        };
        let [phi, d_x, d_y, d_a, d_b] = unreduce(g, cg, sg, cp, sp, e, self.interp(e, psi));
        Some(Raw {
            phi,
            d_x,
            d_y,
            d_a,
            d_b,
            steps: 0,
        })
    }

    /// Size in bytes of the cache file of a table of sizes `t`.
    pub(super) fn file_len(t: &TableSpec) -> u64 {
        (HEAD + 8 * t.eccentricity_points * t.angle_points * NV + 8) as u64
    }

    pub(super) fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(HEAD + 8 * self.data.len() + 8);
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
    pub(super) fn decode(bytes: &[u8], key: u64, t: &TableSpec) -> Option<Self> {
        if bytes.len() < HEAD + 8 || &bytes[..8] != MAGIC {
            return None;
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(sum.try_into().ok()?) {
            return None;
        }
        let u32_at = |o: usize| u32::from_le_bytes(body[o..o + 4].try_into().unwrap());
        let u64_at = |o: usize| u64::from_le_bytes(body[o..o + 8].try_into().unwrap());
        let (ver, k, ne, np) = (
            u32_at(8),
            u64_at(12),
            u32_at(20) as usize,
            u32_at(24) as usize,
        );
        let em = f64::from_bits(u64_at(28));
        let len = u64_at(36) as usize;
        if ver != FORMAT_VERSION
            || k != key
            || ne != t.eccentricity_points
            || np != t.angle_points
            || em != t.max_eccentricity
        {
            return None;
        }
        if len != ne * np * NV || body.len() != HEAD + 8 * len {
            return None;
        }
        let data: Vec<f64> = body[HEAD..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        if data.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(Self::with_cells(key, ne, np, em, data))
    }
}

/// The reduced force and its derivatives `[phi, d/dX, d/dY, d/dA, d/dB]` from the table's
/// interpolated values `(f, df/de, df/dpsi)` at (e, psi), for the right-hand side of norm `g`
/// and direction (`cg`, `sg`) and the position angle's (`cp`, `sp`): the same operations for
/// one bearing ([`ForceTable::eval`]) and over the lanes of a batch.
#[inline(always)]
pub(super) fn unreduce<L: Lane>(
    g: L,
    cg: L,
    sg: L,
    cp: L,
    sp: L,
    e: L,
    (f, fe, fp): ([L; 2], [L; 2], [L; 2]),
) -> [[L; 2]; 5] {
    let rot = |v: [L; 2]| [cg * v[0] - sg * v[1], sg * v[0] + cg * v[1]];
    let mut fxi = [L::splat(0.0); 2];
    let mut feta = [L::splat(0.0); 2];
    for k in 0..2 {
        fxi[k] = cp * fe[k] - sp * fp[k] / e;
        feta[k] = sp * fe[k] + cp * fp[k] / e;
    }
    let q = [-f[1] - fp[0], f[0] - fp[1]];
    let phi = rot([g * f[0], g * f[1]]);
    let d_x = rot([
        g * (fxi[0] * cg - feta[0] * sg),
        g * (fxi[1] * cg - feta[1] * sg),
    ]);
    let d_y = rot([
        g * (fxi[0] * sg + feta[0] * cg),
        g * (fxi[1] * sg + feta[1] * cg),
    ]);
    let d_a = rot([cg * f[0] - sg * q[0], cg * f[1] - sg * q[1]]);
    let d_b = rot([sg * f[0] + cg * q[0], sg * f[1] + cg * q[1]]);
    [phi, d_x, d_y, d_a, d_b]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::finite::{tests::table1, Cavitation};
    use crate::bearing::test_support::uniform;

    /// The key holds the package, format and solver versions, so that a table written by
    /// another release (or solver) of the same geometry is not read: rebuilt instead.
    #[test]
    fn a_table_of_another_version_is_not_read() {
        let spec = table1(32, 8, Cavitation::Gumbel);
        let b = FiniteBearing::direct(&spec).unwrap();
        let ts = TableSpec {
            eccentricity_points: 10,
            angle_points: 16,
            max_eccentricity: 0.8,
        };
        let text = key_text(&b, &ts);
        let ours = format!(
            "mrrotor {};format {FORMAT_VERSION};solver {SOLVER_VERSION};",
            env!("CARGO_PKG_VERSION")
        );
        assert!(text.starts_with(&ours), "{text}");
        let tab = ForceTable::build(&b, &ts).unwrap();
        assert_eq!(tab.key, table_key(&b, &ts));
        assert!(ForceTable::decode(&tab.encode(), tab.key, &ts).is_some());
        for other in [
            text.replacen(env!("CARGO_PKG_VERSION"), "0.0.0-older", 1),
            text.replacen(&format!("solver {SOLVER_VERSION}"), "solver 0", 1),
        ] {
            let mut old = tab.clone();
            old.key = fnv1a(other.as_bytes());
            assert_ne!(old.key, tab.key);
            // a complete, undamaged file (its checksum is right), of another key
            let bytes = old.encode();
            assert!(ForceTable::decode(&bytes, old.key, &ts).is_some());
            assert!(ForceTable::decode(&bytes, tab.key, &ts).is_none());
        }
    }

    /// The power-basis cells equal the Hermite form at the nodes (a different evaluation of the
    /// same interpolant) to rounding, at random points, at the eccentricity nodes and on the
    /// cell edges, and the cell search agrees with the logarithm.
    #[test]
    fn cells_equal_the_hermite_form() {
        for (cav, ts) in [
            (
                Cavitation::Reynolds,
                TableSpec {
                    eccentricity_points: 12,
                    angle_points: 16,
                    max_eccentricity: 0.9,
                },
            ),
            (
                Cavitation::Gumbel,
                TableSpec {
                    eccentricity_points: 200,
                    angle_points: 24,
                    max_eccentricity: 0.995,
                },
            ),
        ] {
            let spec = table1(32, 8, cav);
            let b = FiniteBearing::direct(&spec).unwrap();
            let tab = ForceTable::build(&b, &ts).unwrap();
            let mut u = uniform(3);
            let mut pts: Vec<(f64, f64)> = (0..2000)
                .map(|_| (1e-6 + (ts.max_eccentricity - 1e-6) * u(), TAU * u()))
                .collect();
            pts.extend(tab.eps.iter().map(|&e| (e.max(1e-9), 0.0)));
            pts.extend(tab.eps.iter().map(|&e| (e.max(1e-9), tab.dpsi * 3.0)));
            pts.push((ts.max_eccentricity, TAU));
            let scale = tab.data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (e, psi) in pts {
                let i = tab.eps_cell(e);
                assert!(
                    tab.eps[i] <= e && (e < tab.eps[i + 1] || i == tab.n_eps - 2),
                    "{e}: cell {i}"
                );
                let (f, fe, fp) = tab.interp(e, psi);
                let (g, ge, gp) = tab.interp_hermite(e, psi);
                for k in 0..2 {
                    assert!(
                        (f[k] - g[k]).abs() <= 1e-12 * scale,
                        "{e} {psi}: {} {}",
                        f[k],
                        g[k]
                    );
                    assert!(
                        (fe[k] - ge[k]).abs() <= 1e-10 * scale.max(ge[k].abs()),
                        "{e} {psi}: {} {}",
                        fe[k],
                        ge[k]
                    );
                    assert!(
                        (fp[k] - gp[k]).abs() <= 1e-11 * scale,
                        "{e} {psi}: {} {}",
                        fp[k],
                        gp[k]
                    );
                }
            }
        }
    }
}
