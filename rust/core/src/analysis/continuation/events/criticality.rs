//! The coefficients of the normal forms that decide whether a bifurcation is super- or
//! subcritical (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., 2004, eqs. (3.20),
//! (4.23) and (4.28); the same formulas as MatCont's):
//!
//! ```text
//! Hopf (flow x' = f(x), A q = i w q, p^T A = i w p^T, p^T q = 1):
//!   l1 = 1/(2w) Re[ p.C(q,q,conj q) - 2 p.B(q, A^-1 B(q,conj q)) + p.B(conj q, (2iw - A)^-1 B(q,q)) ]
//! period doubling (map x -> P(x), A q = -q, p^T A = -p^T, p^T q = 1):
//!   b = 1/6 p.[ C(q,q,q) + 3 B(q, (I - A)^-1 B(q,q)) ]
//! Neimark-Sacker (A q = e^{i t} q, p^T A = e^{i t} p^T, p^T q = 1):
//!   d = 1/2 Re{ e^{-i t} p.[ C(q,q,conj q) + 2 B(q, (I - A)^-1 B(q,conj q))
//!                            + B(conj q, (e^{2 i t} - A)^-1 B(q,q)) ] }
//! ```
//!
//! B and C are the second and third derivatives of the vector field or the map. Supercritical:
//! l1 < 0, d < 0 (a small stable cycle or torus on the unstable side), b > 0 (a small stable
//! period-2 orbit there).
//!
//! * Equilibria: the only nonlinear terms are the bearings', local in the four variables
//!   (x, y, vx, vy) of each journal; B and C are central differences of the bearings' analytic
//!   Jacobians, and every solve with A goes through the pencil (`(A - s)^-1 (0, M^-1 b) =
//!   (a, s a)`, `a = -(K + s D + s^2 M)^-1 b`), so a stiff shaft costs no accuracy.
//! * Forced orbits: B and C are differences of the monodromy applied to the needed directions
//!   (one period with a few tangent columns at x +- eps u), eps of 1e-3 of the clearance.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::analysis::continuation::SpecialKind;
use crate::analysis::periodic::PeriodMap;
use crate::bearing::JournalState;
use crate::error::{Error, Result, Solver};
use crate::fe::Assembled;

use super::super::problem::NormalForm;

/// A bearing's 2 x 4 derivative block (forces by journal state).
type Block = [[f64; 4]; 2];
/// Derivative columns of the map, one per seed direction.
type Columns = Vec<Vec<f64>>;

const ZERO: c64 = c64 { re: 0.0, im: 0.0 };
const ONE: c64 = c64 { re: 1.0, im: 0.0 };

fn cmat(a: &Mat<f64>) -> Mat<c64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| c64::new(a[(i, j)], 0.0))
}

fn matvec(a: &Mat<c64>, x: &[c64]) -> Vec<c64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum())
        .collect()
}

fn tdot(y: &[c64], x: &[c64]) -> c64 {
    y.iter().zip(x).map(|(a, b)| a * b).sum()
}

/// A null vector of the (nearly singular) square matrix `a` by two steps of inverse iteration.
fn null_vector(a: &Mat<c64>) -> Result<Vec<c64>> {
    let n = a.nrows();
    let lu = a.partial_piv_lu();
    let mut x = Mat::<c64>::from_fn(n, 1, |i, _| {
        c64::new(1.0 + (i % 7) as f64 / 7.0, (i % 3) as f64 / 5.0)
    });
    for _ in 0..2 {
        x = lu.solve(&x);
        let nx = (0..n).map(|i| x[(i, 0)].norm_sqr()).sum::<f64>().sqrt();
        if !(nx.is_finite() && nx > 0.0) {
            return Err(Error::no_convergence(
                Solver::NormalForm,
                "normal form: inverse iteration for the critical vector failed",
            ));
        }
        for i in 0..n {
            x[(i, 0)] /= nx;
        }
    }
    Ok((0..n).map(|i| x[(i, 0)]).collect())
}

fn solve(a: &Mat<c64>, b: &[c64]) -> Result<Vec<c64>> {
    let n = a.nrows();
    let x = a
        .partial_piv_lu()
        .solve(Mat::<c64>::from_fn(n, 1, |i, _| b[i]));
    let v: Vec<c64> = (0..n).map(|i| x[(i, 0)]).collect();
    if v.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Ok(v)
    } else {
        Err(Error::no_convergence(
            Solver::NormalForm,
            "normal form: a singular solve",
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Hopf points of equilibria

/// The bearings' second and third derivatives at the static state q (m): per bearing its
/// relative state, and differences of its Jacobian.
struct BearingTerms<'a> {
    asm: &'a Assembled,
    q: &'a [f64],
    speed: f64,
}

impl BearingTerms<'_> {
    fn state(&self, b: usize) -> JournalState {
        let zero = vec![0.0; self.asm.n_dof];
        let s = self.asm.bearings[b].relative(self.q, &zero);
        JournalState {
            vx: 0.0,
            vy: 0.0,
            ..s
        }
    }

    /// The 4-vector (x, y, vx, vy) of bearing b in the first-order direction (phi, lambda phi)
    /// given as its (q, v) parts.
    fn local(&self, b: usize, dq: &[c64], dv: &[c64]) -> [c64; 4] {
        let nb = &self.asm.bearings[b];
        let (mut x, mut y, mut vx, mut vy) =
            (dq[nb.dof_x], dq[nb.dof_y], dv[nb.dof_x], dv[nb.dof_y]);
        if let Some((sx, sy)) = nb.support {
            x -= dq[sx];
            y -= dq[sy];
            vx -= dv[sx];
            vy -= dv[sy];
        }
        [x, y, vx, vy]
    }

    fn jacobian(&self, b: usize, s: JournalState) -> Result<[[f64; 4]; 2]> {
        Ok(self.asm.bearings[b].law.force_jacobian(&s, self.speed)?.jac)
    }

    /// The perturbation size for bearing b along the real direction d: 1e-3 of the film left
    /// between the journal and the wall.
    fn eps(&self, b: usize, d: &[f64; 4]) -> f64 {
        let s = self.state(b);
        let c = self.asm.bearings[b].law.clearance();
        let room = if c.is_finite() {
            (c - s.x.hypot(s.y)).max(1e-3 * c)
        } else {
            1e-6
        };
        let size = d[0].hypot(d[1]).max(1e-300);
        1e-3 * room / size
    }

    fn shifted(&self, b: usize, d: &[f64; 4], e: f64) -> JournalState {
        let s = self.state(b);
        JournalState {
            x: s.x + e * d[0],
            y: s.y + e * d[1],
            vx: s.vx + e * d[2],
            vy: s.vy + e * d[3],
        }
    }

    /// Second (D2 F[d, .]) and third (D3 F[d, d, .]) derivative matrices (2 x 4) of bearing b
    /// along the real direction d.
    fn derivatives(&self, b: usize, d: &[f64; 4]) -> Result<(Block, Block)> {
        if d.iter().all(|v| *v == 0.0) {
            return Ok(([[0.0; 4]; 2], [[0.0; 4]; 2]));
        }
        let e = self.eps(b, d);
        let jp = self.jacobian(b, self.shifted(b, d, e))?;
        let jm = self.jacobian(b, self.shifted(b, d, -e))?;
        let j0 = self.jacobian(b, self.state(b))?;
        let mut d2 = [[0.0; 4]; 2];
        let mut d3 = [[0.0; 4]; 2];
        for r in 0..2 {
            for c in 0..4 {
                d2[r][c] = (jp[r][c] - jm[r][c]) / (2.0 * e);
                d3[r][c] = (jp[r][c] - 2.0 * j0[r][c] + jm[r][c]) / (e * e);
            }
        }
        Ok((d2, d3))
    }

    /// Add the force vector P_b f (f on the journal, minus on its support) to `out`.
    fn scatter(&self, b: usize, f: [c64; 2], out: &mut [c64]) {
        let nb = &self.asm.bearings[b];
        out[nb.dof_x] += f[0];
        out[nb.dof_y] += f[1];
        if let Some((sx, sy)) = nb.support {
            out[sx] -= f[0];
            out[sy] -= f[1];
        }
    }
}

fn apply(m: &[[f64; 4]; 2], t: &[c64; 4]) -> [c64; 2] {
    [
        (0..4).map(|c| t[c] * m[0][c]).sum(),
        (0..4).map(|c| t[c] * m[1][c]).sum(),
    ]
}

fn re_im(z: &[c64; 4]) -> ([f64; 4], [f64; 4]) {
    (z.map(|v| v.re), z.map(|v| v.im))
}

/// The first Lyapunov coefficient (1/s times the inverse square of the eigenvector's scale:
/// its sign is what matters) of the equilibrium q (m, rad) of `asm` at `speed` (rad/s), whose
/// pencil `lambda^2 M + lambda D + K` has the critical eigenvalue `lam` ~ i w.
pub fn hopf_lyapunov(
    asm: &Assembled,
    q: &[f64],
    speed: f64,
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    lam: c64,
) -> Result<f64> {
    let n = asm.n_dof;
    let w0 = lam.im.abs();
    if !(w0.is_finite() && w0 > 0.0) {
        return Err(Error::invalid(
            "eigenvalue",
            format!("{lam}"),
            "a Hopf point needs a complex pair",
        ));
    }
    let lam = c64::new(0.0, w0);
    let (mc, dc, kc) = (cmat(m), cmat(d), cmat(k));
    let pencil = |s: c64| {
        Mat::<c64>::from_fn(n, n, |i, j| {
            s * s * mc[(i, j)] + s * dc[(i, j)] + kc[(i, j)]
        })
    };
    let p = pencil(lam);
    let phi = null_vector(&p)?;
    let psi = null_vector(&p.transpose().to_owned())?;
    // psi^T (2 lambda M + D) phi = 1
    let dp = Mat::<c64>::from_fn(n, n, |i, j| {
        c64::new(2.0, 0.0) * lam * mc[(i, j)] + dc[(i, j)]
    });
    let norm = tdot(&psi, &matvec(&dp, &phi));
    if norm.norm() == 0.0 {
        return Err(Error::no_convergence(
            Solver::NormalForm,
            "normal form: the critical eigenvalue is not simple",
        ));
    }
    let psi: Vec<c64> = psi.iter().map(|z| z / norm).collect();
    let vphi: Vec<c64> = phi.iter().map(|z| lam * z).collect();
    let bt = BearingTerms { asm, q, speed };
    let nb = asm.bearings.len();
    // per bearing: its part of q, and the derivatives along Re and Im of it
    let mut b11 = vec![ZERO; n];
    let mut b20 = vec![ZERO; n];
    let mut c21 = vec![ZERO; n];
    let mut parts = Vec::with_capacity(nb);
    for b in 0..nb {
        let s = bt.local(b, &phi, &vphi);
        let (u, v) = re_im(&s);
        let (d2u, d3u) = bt.derivatives(b, &u)?;
        let (d2v, d3v) = bt.derivatives(b, &v)?;
        let uc = u.map(|x| c64::new(x, 0.0));
        let vc = v.map(|x| c64::new(x, 0.0));
        // B(q, conj q) = D2[u,u] + D2[v,v]; B(q,q) = D2[u,u] - D2[v,v] + 2i D2[u,v]
        let (uu, vv, uv) = (apply(&d2u, &uc), apply(&d2v, &vc), apply(&d2u, &vc));
        bt.scatter(b, [uu[0] + vv[0], uu[1] + vv[1]], &mut b11);
        let i2 = c64::new(0.0, 2.0);
        bt.scatter(
            b,
            [uu[0] - vv[0] + i2 * uv[0], uu[1] - vv[1] + i2 * uv[1]],
            &mut b20,
        );
        // C(q, q, conj q) = (T_u + T_v) q
        let t = apply(&d3u, &s);
        let t2 = apply(&d3v, &s);
        bt.scatter(b, [t[0] + t2[0], t[1] + t2[1]], &mut c21);
        parts.push((s, d2u, d2v));
    }
    // w11 = A^-1 B(q, conj q) = (-K^-1 b11, 0); w20 = (2iw - A)^-1 B(q,q) = (a, 2iw a),
    // a = P(2iw)^-1 b20
    let w11 = solve(&kc, &b11)?
        .into_iter()
        .map(|z| -z)
        .collect::<Vec<_>>();
    let s2 = c64::new(0.0, 2.0 * w0);
    let a20 = solve(&pencil(s2), &b20)?;
    let v20: Vec<c64> = a20.iter().map(|z| s2 * z).collect();
    let zero_v = vec![ZERO; n];
    let mut bq_w11 = vec![ZERO; n];
    let mut bqb_w20 = vec![ZERO; n];
    for (b, (_s, d2u, d2v)) in parts.iter().enumerate() {
        // B(q, w) = D2[u, w] + i D2[v, w]; B(conj q, w) = D2[u, w] - i D2[v, w]
        let w1 = bt.local(b, &w11, &zero_v);
        let w2 = bt.local(b, &a20, &v20);
        let (u1, v1) = (apply(d2u, &w1), apply(d2v, &w1));
        let (u2, v2) = (apply(d2u, &w2), apply(d2v, &w2));
        let i1 = c64::new(0.0, 1.0);
        bt.scatter(b, [u1[0] + i1 * v1[0], u1[1] + i1 * v1[1]], &mut bq_w11);
        bt.scatter(b, [u2[0] - i1 * v2[0], u2[1] - i1 * v2[1]], &mut bqb_w20);
    }
    let total = tdot(&psi, &c21) - c64::new(2.0, 0.0) * tdot(&psi, &bq_w11) + tdot(&psi, &bqb_w20);
    let l1 = total.re / (2.0 * w0);
    if !l1.is_finite() {
        return Err(Error::no_convergence(
            Solver::NormalForm,
            "normal form: a non-finite coefficient",
        ));
    }
    Ok(l1)
}

// ---------------------------------------------------------------------------------------------
// period doubling and Neimark-Sacker points of forced orbits

/// The criticality coefficient of a period doubling (b) or Neimark-Sacker point (d) of the
/// forced orbit x (the map's state, SI) of period T, with monodromy `a`, critical multiplier
/// `mu` and its eigenvector `v` (SI components); `scale` the state's scale (the differences
/// are 1e-3 of it).
#[allow(clippy::too_many_arguments)]
pub fn map_normal_form(
    map: &mut PeriodMap<'_>,
    x: &[f64],
    period: f64,
    a: &Mat<f64>,
    kind: SpecialKind,
    mu: c64,
    v: &[c64],
    scale: &[f64],
) -> Result<NormalForm> {
    let dim = x.len();
    let ac = cmat(a);
    let (mu, q) = match kind {
        SpecialKind::PeriodDoubling => (c64::new(-1.0, 0.0), v.to_vec()),
        SpecialKind::NeimarkSacker => {
            let z = mu / mu.norm();
            if z.im < 0.0 {
                (z.conj(), v.iter().map(|c| c.conj()).collect())
            } else {
                (z, v.to_vec())
            }
        }
        other => {
            return Err(Error::invalid(
                "criticality",
                other.name(),
                "not a bifurcation of a map with a normal form here",
            ))
        }
    };
    // refine the right vector and get the left one by inverse iteration at mu
    let shifted = Mat::<c64>::from_fn(dim, dim, |i, j| ac[(i, j)] - if i == j { mu } else { ZERO });
    let qv = {
        let lu = shifted.partial_piv_lu();
        let mut x0 = Mat::<c64>::from_fn(dim, 1, |i, _| q[i]);
        for _ in 0..2 {
            x0 = lu.solve(&x0);
            let nx = (0..dim).map(|i| x0[(i, 0)].norm_sqr()).sum::<f64>().sqrt();
            if !(nx.is_finite() && nx > 0.0) {
                return Err(Error::no_convergence(
                    Solver::NormalForm,
                    "normal form: inverse iteration failed",
                ));
            }
            for i in 0..dim {
                x0[(i, 0)] /= nx;
            }
        }
        (0..dim).map(|i| x0[(i, 0)]).collect::<Vec<c64>>()
    };
    // a real period-doubling vector: drop the phase
    let q: Vec<c64> = if kind == SpecialKind::PeriodDoubling {
        let k = (0..dim)
            .max_by(|&i, &j| qv[i].norm().total_cmp(&qv[j].norm()))
            .expect("non-empty");
        let ph = qv[k].conj() / qv[k].norm();
        let r: Vec<c64> = qv.iter().map(|z| c64::new((z * ph).re, 0.0)).collect();
        let nr = r.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        r.iter().map(|z| z / nr).collect()
    } else {
        qv
    };
    let y = null_vector(&shifted.transpose().to_owned())?;
    let yq = tdot(&y, &q);
    if yq.norm() == 0.0 {
        return Err(Error::no_convergence(
            Solver::NormalForm,
            "normal form: the critical multiplier is not simple",
        ));
    }
    let y: Vec<c64> = y.iter().map(|z| z / yq).collect();
    // the difference step: 1e-3 of the scale in the largest scaled component of a direction
    let eps_of = |d: &[f64]| {
        let size = d
            .iter()
            .zip(scale)
            .fold(0.0f64, |m, (a, s)| m.max(a.abs() / s));
        1e-3 / size.max(1e-300)
    };
    // D2P[d, c] and D3P[d, d, c] for the columns c, along the real direction d
    let mut derivs = |d: &[f64], cols: &[Vec<f64>]| -> Result<(Columns, Columns)> {
        let e = eps_of(d);
        let seed = Mat::from_fn(dim, cols.len(), |i, j| cols[j][i]);
        let xp: Vec<f64> = x.iter().zip(d).map(|(a, b)| a + e * b).collect();
        let xm: Vec<f64> = x.iter().zip(d).map(|(a, b)| a - e * b).collect();
        let (_, mp) = map.eval_directions(&xp, period, seed.as_ref())?;
        let (_, mm) = map.eval_directions(&xm, period, seed.as_ref())?;
        let mut d2 = vec![];
        let mut d3 = vec![];
        for (j, c) in cols.iter().enumerate() {
            let m0: Vec<f64> = (0..dim)
                .map(|i| (0..dim).map(|l| a[(i, l)] * c[l]).sum())
                .collect();
            d2.push(
                (0..dim)
                    .map(|i| (mp[(i, j)] - mm[(i, j)]) / (2.0 * e))
                    .collect(),
            );
            d3.push(
                (0..dim)
                    .map(|i| (mp[(i, j)] - 2.0 * m0[i] + mm[(i, j)]) / (e * e))
                    .collect(),
            );
        }
        Ok((d2, d3))
    };
    let cplx = |r: &[f64], i: &[f64]| -> Vec<c64> {
        r.iter().zip(i).map(|(a, b)| c64::new(*a, *b)).collect()
    };
    let real = |r: &[f64]| -> Vec<c64> { r.iter().map(|a| c64::new(*a, 0.0)).collect() };
    let i_minus_a = Mat::<c64>::from_fn(
        dim,
        dim,
        |i, j| if i == j { ONE } else { ZERO } - ac[(i, j)],
    );
    let coefficient = if kind == SpecialKind::PeriodDoubling {
        let u: Vec<f64> = q.iter().map(|z| z.re).collect();
        let (d2, d3) = derivs(&u, std::slice::from_ref(&u))?;
        let bqq = real(&d2[0]);
        let cqqq = real(&d3[0]);
        let w = solve(&i_minus_a, &bqq)?;
        let wr: Vec<f64> = w.iter().map(|z| z.re).collect();
        let (d2w, _) = derivs(&u, &[wr])?;
        let bqw = real(&d2w[0]);
        let total: Vec<c64> = cqqq
            .iter()
            .zip(&bqw)
            .map(|(c, b)| c + c64::new(3.0, 0.0) * b)
            .collect();
        tdot(&y, &total).re / 6.0
    } else {
        let u: Vec<f64> = q.iter().map(|z| z.re).collect();
        let v: Vec<f64> = q.iter().map(|z| z.im).collect();
        let (d2u, d3u) = derivs(&u, &[u.clone(), v.clone()])?;
        let (d2v, d3v) = derivs(&v, &[u.clone(), v.clone()])?;
        // D2[u,u], D2[u,v] (= D2[v,u], averaged), D2[v,v]
        let uu = &d2u[0];
        let uv: Vec<f64> = d2u[1]
            .iter()
            .zip(&d2v[0])
            .map(|(a, b)| 0.5 * (a + b))
            .collect();
        let vv = &d2v[1];
        let bqqb: Vec<c64> = uu
            .iter()
            .zip(vv)
            .map(|(a, b)| c64::new(a + b, 0.0))
            .collect();
        let bqq: Vec<c64> = (0..dim)
            .map(|i| c64::new(uu[i] - vv[i], 2.0 * uv[i]))
            .collect();
        // C(q,q,conj q) = (T_u + T_v) q, T_d(c) = D3[d,d,c]
        let tq: Vec<c64> = (0..dim)
            .map(|i| c64::new(d3u[0][i] + d3v[0][i], d3u[1][i] + d3v[1][i]))
            .collect();
        let w1 = solve(&i_minus_a, &bqqb)?;
        let e2 = mu * mu;
        let w2 = solve(
            &Mat::<c64>::from_fn(dim, dim, |i, j| if i == j { e2 } else { ZERO } - ac[(i, j)]),
            &bqq,
        )?;
        let w1r: Vec<f64> = w1.iter().map(|z| z.re).collect();
        let (w2r, w2i): (Vec<f64>, Vec<f64>) = (
            w2.iter().map(|z| z.re).collect(),
            w2.iter().map(|z| z.im).collect(),
        );
        let cols = [w1r, w2r, w2i];
        let (du, _) = derivs(&u, &cols)?;
        let (dv, _) = derivs(&v, &cols)?;
        // B(q, w1) = D2[u,w1] + i D2[v,w1]; B(conj q, w2) = D2[u,w2r] + D2[v,w2i] + i (D2[u,w2i] - D2[v,w2r])
        let bq_w1 = cplx(&du[0], &dv[0]);
        let bqb_w2: Vec<c64> = (0..dim)
            .map(|i| c64::new(du[1][i] + dv[2][i], du[2][i] - dv[1][i]))
            .collect();
        let total: Vec<c64> = (0..dim)
            .map(|i| tq[i] + c64::new(2.0, 0.0) * bq_w1[i] + bqb_w2[i])
            .collect();
        0.5 * (mu.conj() * tdot(&y, &total)).re
    };
    if !coefficient.is_finite() {
        return Err(Error::no_convergence(
            Solver::NormalForm,
            "normal form: a non-finite coefficient",
        ));
    }
    let supercritical = if kind == SpecialKind::PeriodDoubling {
        coefficient > 0.0
    } else {
        coefficient < 0.0
    };
    Ok(NormalForm {
        coefficient,
        supercritical,
    })
}
