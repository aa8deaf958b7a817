//! The discrete Reynolds problem, its cavitation conditions and the exact sensitivities of the
//! discrete force.
//!
//! # Equations
//! With H = h / c, Z = z / R, m = mu / mu_ref and p = (6 mu_ref R^2 / c^3) P (P in m/s), the
//! Reynolds equation with the wedge and squeeze terms,
//! div(h^3 / (12 mu) grad p) / R^2 = (Omega / 2) dh/dtheta + dh/dt, becomes
//!
//! ```text
//! d/dtheta(H^3/m dP/dtheta) + d/dZ(H^3/m dP/dZ) = -(A cos theta + B sin theta),
//! A = 2 vx + Omega y,  B = 2 vy - Omega x,  H = 1 - X cos theta - Y sin theta,
//! ```
//!
//! (the same A, B as the short bearing: (Omega/2) h_theta + h_t = -(A cos + B sin) / 2).
//! Finite volumes: K P = A r_c + B r_s, with K the symmetric M-matrix of the face fluxes and
//! r_c, r_s the exact control-volume integrals of cos and sin (conservative wedge term).
//! The force on the journal is F = -(12 mu_ref R^4 / c^3) Phi, Phi = int_half int P (cos, sin)
//! dtheta dZ, integrated exactly over the piecewise-linear (in theta) interpolant of
//! max(P, 0), by Simpson's rule in Z: Phi is continuously differentiable in the nodal pressures.
//!
//! # Cavitation
//! Gumbel: P from the full-film system, negative values clipped in Phi. Reynolds
//! (Swift-Stieber): the complementarity problem P >= 0, K P - r >= 0, P (K P - r) = 0, solved by
//! the primal-dual active-set (semismooth Newton) method, each step a banded Cholesky solve of the
//! system with the active nodes fixed at zero; it ends in finitely many steps for an M-matrix.
//!
//! # Sensitivities (adjoint)
//! On the converged free set F, K_FF P_F = r_F, so for any parameter s,
//! dPhi/ds = lambda^T (dr/ds - dK/ds P) with K_FF lambda = (dPhi/dP)_F (two adjoint solves with
//! the same factor, one per force component). dK/dX P paired with lambda is a sum over faces of
//! dcoef/dX (P_a - P_b)(lambda_a - lambda_b), dcoef/dX = d(H^3/m)/dH * (-cos theta_face).

use super::band::Band;
use super::grid::{Grid, END};
use super::separable::{AxialModes, ModalFactors};
use super::spec::Cavitation;
use crate::bearing::mr::Operating;
use crate::bearing::mr::{MrBearing, Zone};
use crate::error::{Error, Result, Solver};
use std::cell::RefCell;

/// Most active-set steps before the Reynolds solve gives up (it ends far sooner in practice).
pub const MAX_ACTIVE_SET_STEPS: usize = 200;

/// Film viscosity model for one evaluation.
#[derive(Clone, Copy)]
pub(crate) enum Film<'a> {
    Newtonian,
    /// MR film at this speed (the yield zone depends on |Omega|), viscosity relative to mu_f.
    Mr {
        law: &'a MrBearing,
        zone: Zone,
        op: Operating,
        clearance: f64,
    },
}

impl Film<'_> {
    /// (H^3 / m, d(H^3 / m)/dH) at the dimensionless film thickness H.
    #[inline(always)]
    fn coef(&self, hh: f64) -> (f64, f64) {
        let h2 = hh * hh;
        match *self {
            Film::Newtonian => (h2 * hh, 3.0 * h2),
            Film::Mr {
                law,
                zone,
                op,
                clearance,
            } => {
                let h = hh * clearance;
                let pre = zone
                    .pre_yield(h)
                    .unwrap_or_else(|| law.pre_yield_at(h, law.yield_shear(op.speed), op.current));
                // no warm start: the film model here has no iterative field solve to seed
                let mut guess = 0.0;
                let (mu, dmu) = law.mu(pre, h, op.speed.abs(), op.current, &mut guess);
                let mu_f = law.spec.viscosity;
                let m = mu / mu_f;
                let dm = dmu * clearance / mu_f;
                let c = h2 * hh / m;
                (c, 3.0 * h2 / m - c * dm / m)
            }
        }
    }
}

/// Result of one solve in the reduced variables: Phi and its derivatives with respect to
/// X = x / c, Y = y / c, A and B (m/s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Raw {
    pub phi: [f64; 2],
    pub d_x: [f64; 2],
    pub d_y: [f64; 2],
    pub d_a: [f64; 2],
    pub d_b: [f64; 2],
    /// active-set steps taken (0 for Gumbel)
    pub steps: usize,
}

/// Node status.
const FREE: u8 = 0;
const FIXED: u8 = 1;
const ACTIVE: u8 = 2;

/// Buffers reused between evaluations on one thread.
#[derive(Debug, Default)]
pub struct Workspace {
    band: Band,
    p: Vec<f64>,
    rhs: Vec<f64>,
    lam: Vec<f64>,
    mask: Vec<u8>,
    /// numbering of the free nodes in the banded factor and its inverse (see [`order_free`])
    perm: Vec<u32>,
    free: Vec<u32>,
    /// right-hand sides on the free nodes
    cr: Vec<f64>,
    coef: Vec<f64>,
    dcoef: Vec<f64>,
    modal: ModalFactors,
    /// converged active sets of the last Reynolds solves on this thread, one per grid (bearing),
    /// most recent first: a rotor's bearings are evaluated in turn, each starts from its own
    warm: Vec<((usize, usize, usize), Vec<u8>)>,
}

/// Bearings whose last active set a thread keeps.
const WARM_SLOTS: usize = 16;
/// Active-set steps from a warm start before falling back to the full-film start.
const WARM_STEPS: usize = 12;

impl Workspace {
    fn fit(&mut self, g: &Grid) {
        for v in [&mut self.p, &mut self.rhs] {
            v.resize(g.n, 0.0);
        }
        self.lam.resize(2 * g.n, 0.0);
        self.mask.resize(g.n, FREE);
        self.coef.resize(2 * g.n_theta, 0.0);
        self.dcoef.resize(2 * g.n_theta, 0.0);
    }
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

/// Run `f` with this thread's workspace (a fresh one if it is already borrowed).
pub(crate) fn with_workspace<T>(f: impl FnOnce(&mut Workspace) -> T) -> T {
    WORKSPACE.with(|w| match w.try_borrow_mut() {
        Ok(mut ws) => f(&mut ws),
        Err(_) => f(&mut Workspace::default()),
    })
}

/// What the solver needs besides the state.
pub(crate) struct Problem<'a> {
    pub grid: &'a Grid,
    pub modes: &'a AxialModes,
    pub cavitation: Cavitation,
    /// theta lines held at the supply pressure
    pub fixed_lines: &'a [usize],
    /// dimensionless supply pressure (P units)
    pub supply: f64,
    pub film: Film<'a>,
}

/// Solve the film at (X, Y) with right-hand side (A, B); `pressure` receives P per unknown when
/// given (in the grid's folded order).
pub(crate) fn solve(
    pb: &Problem,
    xx: f64,
    yy: f64,
    a: f64,
    b: f64,
    ws: &mut Workspace,
    pressure: Option<&mut Vec<f64>>,
) -> Result<Raw> {
    let g = pb.grid;
    ws.fit(g);
    let nt = g.n_theta;
    for (ci, &(c, s)) in g.cs.iter().enumerate() {
        let hh = 1.0 - xx * c - yy * s;
        let (k, dk) = pb.film.coef(hh);
        ws.coef[ci] = k;
        ws.dcoef[ci] = dk;
    }
    debug_assert_eq!(ws.coef.len(), 2 * nt);
    ws.mask.fill(FREE);
    ws.p.fill(0.0);
    for &i in pb.fixed_lines {
        for j in 0..g.nzh {
            let k = g.idx(i, j);
            ws.mask[k] = FIXED;
            ws.p[k] = pb.supply;
        }
    }
    let mut banded = false;
    let mut steps = 0;
    let reynolds = pb.cavitation == Cavitation::Reynolds;
    let key = (g as *const Grid as usize, g.n, g.bw);
    let slot = if reynolds {
        ws.warm
            .iter()
            .position(|(k, m)| *k == key && m.len() == g.n)
    } else {
        None
    };
    let mut settled = false;
    if let Some(si) = slot {
        // Warm start from this bearing's last converged active set (consecutive states of a
        // time loop are close), without the full-film solve. The complementarity problem of an
        // M-matrix has one solution and the active-set method reaches it from any start, so the
        // result does not depend on the start; a start that has not settled within
        // WARM_STEPS steps falls back to the full-film start.
        let mut any = false;
        for (k, &w) in ws.warm[si].1.iter().enumerate().take(g.n) {
            if ws.mask[k] == FREE && w == ACTIVE {
                ws.mask[k] = ACTIVE;
                any = true;
            }
        }
        if any {
            assemble_and_solve(g, a, b, ws)?;
            banded = true;
            if let Some(s) = active_set(g, a, b, ws, WARM_STEPS)? {
                steps = s;
                settled = true;
            } else {
                steps = WARM_STEPS;
                for m in ws.mask.iter_mut() {
                    if *m == ACTIVE {
                        *m = FREE;
                    }
                }
                banded = false;
            }
        }
    }
    if !settled {
        // Full film by separation of variables (the Gumbel solution and the cold start of the
        // Reynolds iteration).
        ws.modal.factor(g, pb.modes, &ws.coef, pb.fixed_lines);
        for k in 0..g.n {
            ws.p[k] = if ws.mask[k] == FIXED {
                pb.supply
            } else {
                a * g.rc[k] + b * g.rs[k]
            };
        }
        ws.modal.solve(g, pb.modes, &ws.coef, &mut ws.p, pb.supply);
        if reynolds {
            let s = active_set(g, a, b, ws, MAX_ACTIVE_SET_STEPS)?.ok_or_else(|| {
                Error::no_convergence(Solver::ReynoldsFilm, format!("Reynolds cavitation: the active set did not settle in {MAX_ACTIVE_SET_STEPS} steps"))
            })?;
            banded |= s > 0;
            steps += s;
        }
    }
    if reynolds {
        let mut entry = match slot {
            Some(i) => ws.warm.remove(i),
            None if ws.warm.len() >= WARM_SLOTS => ws.warm.pop().unwrap_or_default(),
            None => Default::default(),
        };
        entry.0 = key;
        entry.1.clear();
        entry.1.extend_from_slice(&ws.mask);
        ws.warm.insert(0, entry);
    }
    // Force and its gradient with respect to the nodal pressures.
    let degenerate = a == 0.0 && b == 0.0 && (pb.supply == 0.0 || pb.fixed_lines.is_empty());
    let mut raw = Raw {
        steps,
        ..Raw::default()
    };
    let (lx, ly) = ws.lam.split_at_mut(g.n);
    lx.fill(0.0);
    ly.fill(0.0);
    for j in 0..g.nzh {
        let w = g.qw[j] * g.dtheta;
        for i in 0..nt {
            let i1 = if i + 1 == nt { 0 } else { i + 1 };
            let (k0, k1) = (g.idx(i, j), g.idx(i1, j));
            let (c0, s0) = g.node_cs[i];
            let (c1, s1) = g.node_cs[i1];
            let (p0, p1) = if degenerate {
                (1.0, 1.0)
            } else {
                (ws.p[k0], ws.p[k1])
            };
            let (ic, g0c, g1c) = segment(p0, p1, c0, c1);
            let (is, g0s, g1s) = segment(p0, p1, s0, s1);
            raw.phi[0] += w * ic;
            raw.phi[1] += w * is;
            lx[k0] += w * g0c;
            lx[k1] += w * g1c;
            ly[k0] += w * g0s;
            ly[k1] += w * g1s;
        }
    }
    if degenerate {
        // Zero film: the force is not differentiable (the film's sign is undefined). Return the
        // average over all squeeze-wedge directions: half the full-film sensitivities.
        raw.phi = [0.0; 2];
        for v in lx.iter_mut().chain(ly.iter_mut()) {
            *v *= 0.5;
        }
    }
    for k in 0..g.n {
        if ws.mask[k] != FREE {
            lx[k] = 0.0;
            ly[k] = 0.0;
        }
    }
    if banded {
        // the factor of K_FF on the converged set, in its numbering
        let nf = ws.free.len();
        ws.cr.clear();
        ws.cr.extend(ws.free.iter().map(|&k| ws.lam[k as usize]));
        ws.cr
            .extend(ws.free.iter().map(|&k| ws.lam[g.n + k as usize]));
        ws.band.solve(&mut ws.cr);
        for (q, &k) in ws.free.iter().enumerate() {
            ws.lam[k as usize] = ws.cr[q];
            ws.lam[g.n + k as usize] = ws.cr[nf + q];
        }
    } else {
        let (lx, ly) = ws.lam.split_at_mut(g.n);
        ws.modal.solve(g, pb.modes, &ws.coef, lx, 0.0);
        ws.modal.solve(g, pb.modes, &ws.coef, ly, 0.0);
    }
    let (lx, ly) = ws.lam.split_at(g.n);
    for k in 0..g.n {
        if ws.mask[k] == FREE {
            raw.d_a[0] += lx[k] * g.rc[k];
            raw.d_a[1] += ly[k] * g.rc[k];
            raw.d_b[0] += lx[k] * g.rs[k];
            raw.d_b[1] += ly[k] * g.rs[k];
        }
    }
    if !degenerate {
        for f in &g.faces {
            let ci = f.ci as usize;
            let dk = ws.dcoef[ci] * f.geo;
            let (c, s) = g.cs[ci];
            let ia = f.a as usize;
            let (dp, dlx, dly) = if f.b == END {
                (ws.p[ia], lx[ia], ly[ia])
            } else {
                let ib = f.b as usize;
                (ws.p[ia] - ws.p[ib], lx[ia] - lx[ib], ly[ia] - ly[ib])
            };
            // dPhi/dX = -lambda^T dK/dX P, dK/dX = dk * (-cos)
            let (qx, qy) = (dk * dp * dlx, dk * dp * dly);
            raw.d_x[0] += qx * c;
            raw.d_x[1] += qy * c;
            raw.d_y[0] += qx * s;
            raw.d_y[1] += qy * s;
        }
    }
    if let Some(out) = pressure {
        out.clear();
        out.extend_from_slice(&ws.p);
    }
    Ok(raw)
}

/// Primal-dual active-set steps from the current mask and pressure (the pressure solved with
/// that mask): release active nodes whose multiplier K P - r is negative, activate free nodes of
/// negative pressure, re-solve; until the set is unchanged. The number of steps taken, `None`
/// when it has not settled within `limit` steps.
fn active_set(g: &Grid, a: f64, b: f64, ws: &mut Workspace, limit: usize) -> Result<Option<usize>> {
    let mut steps = 0;
    loop {
        let mut changed = false;
        // Residual lambda = K P - r on the active nodes decides their release.
        for k in 0..g.n {
            if ws.mask[k] == ACTIVE {
                ws.rhs[k] = 0.0;
            }
        }
        for f in &g.faces {
            let c = ws.coef[f.ci as usize] * f.geo;
            let (ia, pa) = (f.a as usize, ws.p[f.a as usize]);
            let pb_ = if f.b == END { 0.0 } else { ws.p[f.b as usize] };
            if ws.mask[ia] == ACTIVE {
                ws.rhs[ia] += c * (pa - pb_);
            }
            if f.b != END && ws.mask[f.b as usize] == ACTIVE {
                ws.rhs[f.b as usize] += c * (pb_ - pa);
            }
        }
        for k in 0..g.n {
            match ws.mask[k] {
                FREE if ws.p[k] < 0.0 => {
                    ws.mask[k] = ACTIVE;
                    changed = true;
                }
                ACTIVE if ws.rhs[k] - (a * g.rc[k] + b * g.rs[k]) < 0.0 => {
                    ws.mask[k] = FREE;
                    changed = true;
                }
                _ => {}
            }
        }
        if !changed {
            return Ok(Some(steps));
        }
        if steps == limit {
            return Ok(None);
        }
        steps += 1;
        for k in 0..g.n {
            if ws.mask[k] == ACTIVE {
                ws.p[k] = 0.0;
            }
        }
        assemble_and_solve(g, a, b, ws)?;
    }
}

/// Assemble K_FF on the free nodes (the couplings to the fixed and active nodes lifted into the
/// right-hand side), factor it and solve for P_F.
///
/// The free nodes are numbered theta line by theta line, axial index within a line. When some
/// theta line has no free node (a line fully cavitated, or a groove) the periodic system is cut
/// there: the lines are taken in their natural order from the cut, and K_FF is banded with
/// half-bandwidth at most n_z / 2; otherwise the folded order of [`Grid`] (at most n_z). Only
/// the free nodes are factored: about a quarter to an eighth of the work of the folded full
/// system when half the film is cavitated.
fn assemble_and_solve(g: &Grid, a: f64, b: f64, ws: &mut Workspace) -> Result<()> {
    let bw = order_free(g, &ws.mask, &mut ws.perm, &mut ws.free);
    let nf = ws.free.len();
    let (band, perm, cr, p) = (&mut ws.band, &ws.perm, &mut ws.cr, &mut ws.p);
    band.reset(nf, bw);
    cr.clear();
    cr.extend(
        ws.free
            .iter()
            .map(|&k| a * g.rc[k as usize] + b * g.rs[k as usize]),
    );
    for f in &g.faces {
        let c = ws.coef[f.ci as usize] * f.geo;
        let qa = perm[f.a as usize];
        if f.b == END {
            if qa != NOT_FREE {
                band.add(qa as usize, qa as usize, c);
            }
            continue;
        }
        let qb = perm[f.b as usize];
        match (qa != NOT_FREE, qb != NOT_FREE) {
            (true, true) => {
                let (qa, qb) = (qa as usize, qb as usize);
                band.add(qa, qa, c);
                band.add(qb, qb, c);
                band.add(qa.max(qb), qa.min(qb), -c);
            }
            (true, false) => {
                band.add(qa as usize, qa as usize, c);
                cr[qa as usize] += c * p[f.b as usize];
            }
            (false, true) => {
                band.add(qb as usize, qb as usize, c);
                cr[qb as usize] += c * p[f.a as usize];
            }
            _ => {}
        }
    }
    if !band.factor() {
        return Err(Error::no_convergence(
            Solver::ReynoldsFilm,
            "finite bearing: the film matrix is not positive definite (film thickness <= 0?)",
        ));
    }
    band.solve(cr);
    for (&k, &v) in ws.free.iter().zip(cr.iter()) {
        p[k as usize] = v;
    }
    Ok(())
}

/// `perm` entry of a node that is not free.
const NOT_FREE: u32 = u32::MAX;

/// Number the free nodes for the banded factor (see [`assemble_and_solve`]): `perm[node]` is
/// the position of a free node (`NOT_FREE` otherwise), `free[position]` the node. Returns the
/// half-bandwidth of K_FF in that order.
fn order_free(g: &Grid, mask: &[u8], perm: &mut Vec<u32>, free: &mut Vec<u32>) -> usize {
    let (nt, nzh) = (g.n_theta, g.nzh);
    let line_has_free = |i: usize| mask[g.idx(i, 0)..g.idx(i, 0) + nzh].contains(&FREE);
    perm.clear();
    perm.resize(g.n, NOT_FREE);
    free.clear();
    let mut push_line = |i: usize| {
        let k0 = g.idx(i, 0);
        for k in k0..k0 + nzh {
            if mask[k] == FREE {
                perm[k] = free.len() as u32;
                free.push(k as u32);
            }
        }
    };
    match (0..nt).find(|&i| !line_has_free(i)) {
        Some(cut) => (1..nt).for_each(|o| push_line((cut + o) % nt)),
        // folded order: the lines by their position in the grid's unknowns
        None => (0..g.n)
            .step_by(nzh)
            .for_each(|k0| push_line(g.line_of[k0 / nzh])),
    }
    let mut bw = 0;
    for f in &g.faces {
        if f.b != END {
            let (qa, qb) = (perm[f.a as usize], perm[f.b as usize]);
            if qa != NOT_FREE && qb != NOT_FREE {
                bw = bw.max(qa.abs_diff(qb) as usize);
            }
        }
    }
    bw
}

/// Exact integral over [0, 1] of max(p(s), 0) phi(s) for the linear interpolants p, phi between
/// (p0, p1) and (f0, f1), and its partial derivatives with respect to p0 and p1 (continuous: the
/// integrand vanishes at a sign change).
#[inline(always)]
pub fn segment(p0: f64, p1: f64, f0: f64, f1: f64) -> (f64, f64, f64) {
    let df = f1 - f0;
    if p0 >= 0.0 && p1 >= 0.0 {
        let (g0, g1) = (f0 / 3.0 + f1 / 6.0, f0 / 6.0 + f1 / 3.0);
        (p0 * g0 + p1 * g1, g0, g1)
    } else if p0 > 0.0 {
        // positive on [0, t)
        let d = p0 - p1;
        let t = p0 / d;
        let core = 0.5 * f0 + df * t / 3.0;
        let val = p0 * t * (0.5 * f0 + df * t / 6.0);
        let (dt0, dt1) = (-p1 / (d * d), p0 / (d * d));
        (
            val,
            t * (0.5 * f0 + df * t / 6.0) + p0 * core * dt0,
            p0 * core * dt1,
        )
    } else if p1 > 0.0 {
        // positive on (1 - t, 1]
        let d = p1 - p0;
        let t = p1 / d;
        let core = 0.5 * f1 - df * t / 3.0;
        let val = p1 * t * (0.5 * f1 - df * t / 6.0);
        let (dt1, dt0) = (-p0 / (d * d), p1 / (d * d));
        (
            val,
            p1 * core * dt0,
            t * (0.5 * f1 - df * t / 6.0) + p1 * core * dt1,
        )
    } else {
        (0.0, 0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_integral_and_gradient() {
        // against a fine midpoint rule and central differences
        for &(p0, p1, f0, f1) in &[
            (1.0, 2.0, 0.3, -0.5),
            (1.5, -0.7, 0.9, 0.2),
            (-0.4, 2.2, -0.3, 0.8),
            (-1.0, -2.0, 1.0, 1.0),
            (0.0, 1.0, 1.0, 2.0),
        ] {
            let n = 200_000;
            let mut r = 0.0;
            for k in 0..n {
                let s = (k as f64 + 0.5) / n as f64;
                r += (p0 + (p1 - p0) * s).max(0.0) * (f0 + (f1 - f0) * s) / n as f64;
            }
            let (v, g0, g1) = segment(p0, p1, f0, f1);
            assert!((v - r).abs() < 1e-9, "{v} {r}");
            let h = 1e-6;
            let n0 = (segment(p0 + h, p1, f0, f1).0 - segment(p0 - h, p1, f0, f1).0) / (2.0 * h);
            let n1 = (segment(p0, p1 + h, f0, f1).0 - segment(p0, p1 - h, f0, f1).0) / (2.0 * h);
            if p0 != 0.0 {
                assert!(
                    (n0 - g0).abs() < 1e-7 && (n1 - g1).abs() < 1e-7,
                    "{n0} {g0} {n1} {g1}"
                );
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod solver_tests {
    use super::*;
    use crate::bearing::finite::spec::groove_nodes;
    use crate::bearing::finite::AxialGroove;
    use crate::bearing::test_support::uniform;

    /// The solve on the free nodes (cut or folded order, fixed-width kernels) against dense
    /// Gaussian elimination of the same reduced system assembled node by node, for random
    /// active sets with and without fully cavitated theta lines, and the half-bandwidth of the
    /// cut order.
    #[test]
    fn free_system_matches_dense_elimination() {
        let mut u = uniform(7);
        for (nt, nz, cut) in [
            (24, 8, true),
            (24, 8, false),
            (37, 12, true),
            (36, 24, false),
            (20, 6, true),
        ] {
            let g = Grid::new(nt, nz, 0.6);
            let mut ws = Workspace::default();
            ws.fit(&g);
            let (xx, yy, a, b) = (0.3, 0.5, 0.8, -0.4);
            for (ci, &(c, s)) in g.cs.iter().enumerate() {
                ws.coef[ci] = Film::Newtonian.coef(1.0 - xx * c - yy * s).0;
            }
            for _ in 0..4 {
                ws.p.fill(0.0);
                for k in 0..g.n {
                    ws.mask[k] = if u() < 0.3 { ACTIVE } else { FREE };
                }
                for i in 0..nt {
                    // keep one free node per line, or cavitate a few lines fully
                    let full = cut && i % 7 == 3;
                    let keep = g.idx(i, (u() * g.nzh as f64) as usize % g.nzh);
                    for j in 0..g.nzh {
                        let k = g.idx(i, j);
                        if full {
                            ws.mask[k] = ACTIVE;
                        } else if k == keep {
                            ws.mask[k] = FREE;
                        }
                    }
                }
                // a fixed (groove) node at a nonzero value in one line
                let kf = g.idx(1, 0);
                ws.mask[kf] = FIXED;
                ws.p[kf] = 0.25;
                // dense reference on the free nodes
                let free: Vec<usize> = (0..g.n).filter(|&k| ws.mask[k] == FREE).collect();
                let pos = |k: usize| free.iter().position(|&q| q == k);
                let m = free.len();
                let mut dense = vec![vec![0.0; m + 1]; m];
                for (r, &k) in free.iter().enumerate() {
                    dense[r][m] = a * g.rc[k] + b * g.rs[k];
                }
                for f in &g.faces {
                    let c = ws.coef[f.ci as usize] * f.geo;
                    let ends: Vec<usize> = if f.b == END {
                        vec![f.a as usize]
                    } else {
                        vec![f.a as usize, f.b as usize]
                    };
                    for (t, &k) in ends.iter().enumerate() {
                        if let Some(r) = pos(k) {
                            dense[r][r] += c;
                            if ends.len() == 2 {
                                let o = ends[1 - t];
                                match pos(o) {
                                    Some(q) => dense[r][q] -= c,
                                    None => dense[r][m] += c * ws.p[o],
                                }
                            }
                        }
                    }
                }
                for col in 0..m {
                    let piv = (col..m)
                        .max_by(|&i, &j| dense[i][col].abs().total_cmp(&dense[j][col].abs()))
                        .unwrap();
                    dense.swap(col, piv);
                    for r in col + 1..m {
                        let f = dense[r][col] / dense[col][col];
                        if f != 0.0 {
                            for c2 in col..=m {
                                dense[r][c2] -= f * dense[col][c2];
                            }
                        }
                    }
                }
                let mut x = vec![0.0; m];
                for r in (0..m).rev() {
                    let s: f64 = (r + 1..m).map(|c2| dense[r][c2] * x[c2]).sum();
                    x[r] = (dense[r][m] - s) / dense[r][r];
                }
                assemble_and_solve(&g, a, b, &mut ws).unwrap();
                let scale = x.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
                for (r, &k) in free.iter().enumerate() {
                    assert!(
                        (ws.p[k] - x[r]).abs() <= 1e-11 * scale,
                        "{nt} x {nz} cut {cut}: {} vs {}",
                        ws.p[k],
                        x[r]
                    );
                }
                assert_eq!(ws.p[kf], 0.25);
                let bw = order_free(&g, &ws.mask, &mut ws.perm, &mut ws.free);
                if cut {
                    assert!(bw <= g.nzh, "{nt} x {nz}: cut order bandwidth {bw}");
                }
            }
        }
    }

    /// The separable full-film solver and the banded Cholesky solve of the assembled matrix
    /// (two different algorithms) agree, with and without fixed (groove) lines.
    #[test]
    fn separable_equals_banded() {
        for (nt, nz, grooves) in [
            (48, 12, vec![]),
            (
                37,
                10,
                vec![AxialGroove {
                    angle: 1.0,
                    width: 0.4,
                }],
            ),
            (
                64,
                8,
                vec![AxialGroove {
                    angle: 0.0,
                    width: 0.2,
                }],
            ),
        ] {
            let g = Grid::new(nt, nz, 0.7);
            let modes = AxialModes::new(&g);
            let fixed: Vec<usize> = grooves.iter().flat_map(|gr| groove_nodes(gr, nt)).collect();
            let mut ws = Workspace::default();
            ws.fit(&g);
            let (xx, yy, a, b, supply) = (0.5, -0.3, 0.7, -1.1, 0.37);
            for (ci, &(c, s)) in g.cs.iter().enumerate() {
                let (k, dk) = Film::Newtonian.coef(1.0 - xx * c - yy * s);
                ws.coef[ci] = k;
                ws.dcoef[ci] = dk;
            }
            ws.mask.fill(FREE);
            ws.p.fill(0.0);
            for &i in &fixed {
                for j in 0..g.nzh {
                    ws.mask[g.idx(i, j)] = FIXED;
                    ws.p[g.idx(i, j)] = supply;
                }
            }
            assemble_and_solve(&g, a, b, &mut ws).unwrap();
            let banded = ws.p.clone();
            ws.modal.factor(&g, &modes, &ws.coef, &fixed);
            let mut x: Vec<f64> = (0..g.n).map(|k| a * g.rc[k] + b * g.rs[k]).collect();
            ws.modal.solve(&g, &modes, &ws.coef, &mut x, supply);
            let scale = banded.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = x
                .iter()
                .zip(&banded)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(err < 1e-11 * scale, "{nt} x {nz}: {err:e} vs {scale:e}");
        }
    }
}
