//! Static equilibrium on nonlinear bearings and the linearised bearing coefficients there.
//!
//! Solves `K q = W + F_b(q, 0, speed) + F_s(phi)` (F_s: a static load hook, e.g. coupling loads at
//! a shaft angle) by Newton on all DOFs with the analytic bearing Jacobians (the structural K
//! alone may be singular: a rotor held only by its nonlinear bearings). Globalised by a
//! backtracking line search on the max-norm of the residual; a step that would take a journal
//! beyond `max_eccentricity_ratio` is shortened so that it covers at most half of the remaining
//! gap to the wall, so the iterates approach a high-eccentricity solution without touching the
//! wall.
//!
//! A bearing on a support mass acts on the journal's displacement relative to the support and
//! pushes the support back with the opposite force; its Jacobian enters J on the four DOFs.

use crate::error::{ConvergenceFailure, Error, Result, Solver};
use crate::fe::assemble::Assembled;
use crate::integrate::newmark::ExternalLoad;
use crate::linalg::order::{band_ordering, Ordering};
use crate::linalg::{symmetric_pattern, BandLu, SparseMatrix};

/// Settings of [`static_equilibrium`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumOptions {
    /// Increment tolerance relative to the smallest clearance (default 1e-10).
    pub rel_tol: f64,
    /// Residual tolerance relative to the largest of |W + F_s|, |F_b|, |K q| (default 1e-9).
    pub force_rel_tol: f64,
    /// Newton iterations (default 100).
    pub max_iter: usize,
    /// Above this eccentricity ratio a step covers at most half the gap to the wall (0.99).
    pub max_eccentricity_ratio: f64,
    /// Length scale replacing the clearance when no bearing has one (default 1e-3 m).
    pub reference_length: f64,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        EquilibriumOptions {
            rel_tol: 1e-10,
            force_rel_tol: 1e-9,
            max_iter: 100,
            max_eccentricity_ratio: 0.99,
            reference_length: 1e-3,
        }
    }
}

/// A nonlinear bearing linearised at the equilibrium: F ~ F0 - k dq - c dq' (dq relative to
/// the support for a bearing on one).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearizedBearing {
    pub name: String,
    pub node: usize,
    /// DOFs (x, y) of the support the bearing sits on (None: ground)
    pub support: Option<(usize, usize)>,
    /// journal position relative to the bearing centre (the support on one), m
    pub x: f64,
    pub y: f64,
    pub eccentricity_ratio: f64,
    /// force on the journal, N
    pub force: [f64; 2],
    /// stiffness k = -dF/dq, N/m: [[kxx, kxy], [kyx, kyy]]
    pub k: [[f64; 2]; 2],
    /// damping c = -dF/dv, N s/m
    pub c: [[f64; 2]; 2],
}

/// The static equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// m, rad
    pub q: Vec<f64>,
    pub iterations: usize,
    /// final max-norm of the residual, N
    pub residual: f64,
    pub bearings: Vec<LinearizedBearing>,
}

struct Eval {
    r: Vec<f64>,
    fb_norm: f64,
    /// max_i sum_j |K_ij q_j|: the size of the terms of K q, whose rounding bounds the residual
    kq_terms: f64,
    jac: Vec<[[f64; 4]; 2]>,
    forces: Vec<[f64; 2]>,
}

/// Residual R = W + F_s + F_b(q) - K q and the bearing Jacobians.
fn evaluate(asm: &Assembled, load: &[f64], q: &[f64], speed: f64) -> Result<Eval> {
    let n = asm.n_dof;
    let mut r = load.to_vec();
    let mut kq_terms = 0.0f64;
    for (i, ri) in r.iter_mut().enumerate().take(n) {
        let (mut s, mut a) = (0.0, 0.0);
        for &(j, k) in asm.k.row(i) {
            let t = k * q[j];
            s += t;
            a += t.abs();
        }
        *ri -= s;
        kq_terms = kq_terms.max(a);
    }
    let mut jac = Vec::with_capacity(asm.bearings.len());
    let mut forces = Vec::with_capacity(asm.bearings.len());
    let mut fb_norm = 0.0f64;
    let zero = vec![0.0; n];
    for b in &asm.bearings {
        let s = b.relative(q, &zero);
        let fj = b.law.force_jacobian(&s, speed)?;
        for (k, (d, sign)) in b.dofs().into_iter().enumerate() {
            r[d] += sign * fj.force[k % 2];
        }
        fb_norm = fb_norm.max(fj.force[0].abs()).max(fj.force[1].abs());
        jac.push(fj.jac);
        forces.push(fj.force);
    }
    Ok(Eval {
        r,
        fb_norm,
        kq_terms,
        jac,
        forces,
    })
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Static equilibrium at `speed` (rad/s), with the static load hook evaluated at shaft angle `phi`
/// (called as `add_load(0, phi, speed, 0, f)`), from the centred start q = 0.
pub fn static_equilibrium(
    asm: &Assembled,
    speed: f64,
    phi: f64,
    static_load: Option<&mut dyn ExternalLoad>,
    opts: &EquilibriumOptions,
) -> Result<Equilibrium> {
    let n = asm.n_dof;
    let mut load = asm.gravity.clone();
    if let Some(l) = static_load {
        l.add_load(0.0, phi, speed, 0.0, &mut load);
    }
    let load_norm = max_abs(&load);
    let clearances: Vec<f64> = asm.bearings.iter().map(|b| b.law.clearance()).collect();
    let length = clearances
        .iter()
        .copied()
        .filter(|c| c.is_finite() && *c > 0.0)
        .fold(f64::INFINITY, f64::min);
    let length = if length.is_finite() {
        length
    } else {
        opts.reference_length
    };
    // the increment tolerance, or the rounding level of the largest displacement (a very soft
    // shaft sags by far more than the clearance)
    let inc_tol = |q: &[f64]| (opts.rel_tol * length).max(1e3 * f64::EPSILON * max_abs(q));
    let zero = vec![0.0; n];
    let rel = |q: &[f64], i: usize| {
        let s = asm.bearings[i].relative(q, &zero);
        (s.x, s.y)
    };
    let ecc = |q: &[f64], i: usize| {
        let (x, y) = rel(q, i);
        x.hypot(y) / clearances[i]
    };
    let mut q = vec![0.0; n];
    let mut ev = evaluate(asm, &load, &q, speed).map_err(|e| -> Error {
        ConvergenceFailure::new(
            Solver::Equilibrium,
            format!(
                "static equilibrium at speed {speed} rad/s: bearing error at the centred start: {e}"
            ),
        )
        .with_parameter(speed)
        .into()
    })?;
    // At rest a journal-bearing film has no wedge action: its static stiffness at the centre is
    // zero (or negative, with a magnetic pull). Said first when no equilibrium is found.
    let films_at_rest = speed == 0.0
        && !asm.bearings.is_empty()
        && ev.jac.iter().all(|j| -j[0][0] <= 0.0 && -j[1][1] <= 0.0);
    let no_conv = |what: String| -> ConvergenceFailure {
        let reason = if films_at_rest {
            format!(
                "static equilibrium at speed 0 rad/s: a journal-bearing film at rest carries no load (no wedge action without rotation); give a speed > 0 or support the rotor with linear bearings ({what})"
            )
        } else {
            format!("static equilibrium at speed {speed} rad/s: {what}")
        };
        ConvergenceFailure::new(Solver::Equilibrium, reason).with_parameter(speed)
    };
    // the band order of J = K - P_B dF/dq P_B^T (the pattern of K plus the bearing blocks)
    let mut pattern = asm.k.clone();
    // (journal and support DOFs of a bearing on a support mass couple all four)
    for b in &asm.bearings {
        let d = b.dofs();
        for &(r, _) in &d {
            for &(c, _) in &d {
                pattern.add(r, c, 0.0);
            }
        }
    }
    let (order, band) = band_ordering(&symmetric_pattern(n, &[&pattern]));
    let mut last_inc = f64::INFINITY;
    for it in 0..=opts.max_iter {
        let res = max_abs(&ev.r);
        // Relative to the load and the bearing forces, and never below the rounding level of the
        // terms of K q (eps |K| |q|: far above eps |K q| for a finely meshed or a very soft
        // shaft). At that level the increments of an ill-conditioned J are noise, so the
        // increment test is waived there, as long as the residual is small against the load.
        let force_scale = load_norm.max(ev.fb_norm);
        let floor = 1e3 * f64::EPSILON * ev.kq_terms;
        let f_tol = (opts.force_rel_tol * force_scale).max(floor);
        let at_rounding = res <= floor && res <= 1e-6 * force_scale;
        if res <= f_tol && (last_inc <= inc_tol(&q) || at_rounding || res == 0.0) {
            return Ok(finish(asm, q, it, res, &ev, &clearances));
        }
        if it == opts.max_iter {
            break;
        }
        // J = K - P_B dF/dq P_B^T ; J dq = R
        let mut jm = pattern.map(|i, j, _| asm.k.get(i, j));
        for (b, j) in asm.bearings.iter().zip(&ev.jac) {
            let d = b.dofs();
            for (r, &(dr, sr)) in d.iter().enumerate() {
                for (c, &(dc, sc)) in d.iter().enumerate() {
                    jm[(dr, dc)] -= sr * sc * j[r % 2][c % 2];
                }
            }
        }
        let Some(solver) = ScaledLu::new(&jm, &order, band) else {
            return Err(no_conv(format!(
                "singular Jacobian at iteration {it} (is the rotor held at this speed?)"
            ))
            .with_iterations(it)
            .with_state(q)
            .into());
        };
        let dq = solver.solve(&ev.r);
        if dq.iter().any(|x| !x.is_finite()) {
            return Err(no_conv(format!(
                "singular Jacobian at iteration {it} (is the rotor held at this speed?)"
            ))
            .with_iterations(it)
            .with_state(q)
            .into());
        }
        // step back: stay clear of the wall
        let mut alpha = 1.0f64;
        for (i, &ci) in clearances.iter().enumerate() {
            if !ci.is_finite() {
                continue;
            }
            let e0 = ecc(&q, i);
            let limit = opts.max_eccentricity_ratio.max(e0 + 0.5 * (1.0 - e0));
            let trial = |a: f64| {
                let qa: Vec<f64> = q.iter().zip(&dq).map(|(x, d)| x + a * d).collect();
                let (x, y) = rel(&qa, i);
                x.hypot(y) / ci
            };
            let mut k = 0;
            while trial(alpha) > limit && k < 60 {
                alpha *= 0.5;
                k += 1;
            }
        }
        // Backtracking with the natural monotonicity test (Deuflhard): the next Newton
        // correction, computed with this J, must shrink, |J^-1 R(q + a dq)| <= (1 - a/2) |dq|.
        // Unlike a test on the residual itself it does not depend on how the loads are spread
        // over the nodes (a fine mesh has small nodal loads and full steps would be refused).
        let dq_norm = max_abs(&dq);
        let mut accepted = None;
        let mut a = alpha;
        for _ in 0..40 {
            let qt: Vec<f64> = q.iter().zip(&dq).map(|(x, d)| x + a * d).collect();
            if let Ok(et) = evaluate(asm, &load, &qt, speed) {
                let next = max_abs(&solver.solve(&et.r));
                if next <= (1.0 - 0.5 * a) * dq_norm
                    || next <= inc_tol(&qt)
                    || max_abs(&et.r) <= f_tol
                {
                    accepted = Some((qt, et, a));
                    break;
                }
            }
            a *= 0.5;
        }
        let Some((qt, et, a)) = accepted else {
            return Err(no_conv(format!(
                "line search failed at iteration {it}, residual {res:e} N"
            ))
            .with_iterations(it)
            .with_residual(res)
            .with_state(q)
            .into());
        };
        last_inc = a * max_abs(&dq);
        q = qt;
        ev = et;
    }
    let worst = (0..asm.bearings.len())
        .max_by(|&a, &b| {
            ecc(&q, a)
                .partial_cmp(&ecc(&q, b))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .map(|i| {
            format!(
                ", {} at eccentricity ratio {:.6}",
                asm.bearings[i].law.name(),
                ecc(&q, i)
            )
        })
        .unwrap_or_default();
    let residual = max_abs(&ev.r);
    Err(no_conv(format!(
        "{} iterations, residual {residual:e} N{worst}",
        opts.max_iter,
    ))
    .with_iterations(opts.max_iter)
    .with_residual(residual)
    .with_state(q)
    .into())
}

/// Solves J dq = r for a finite-element Jacobian: symmetric diagonal scaling (translations in m
/// and rotations in rad of short elements differ by orders of magnitude, and the condition
/// number of the unscaled J with them), the band LU with partial pivoting in a band order, and
/// two steps of iterative refinement.
struct ScaledLu<'a> {
    jm: &'a SparseMatrix,
    order: &'a Ordering,
    d: Vec<f64>,
    lu: BandLu,
}

impl<'a> ScaledLu<'a> {
    fn new(jm: &'a SparseMatrix, order: &'a Ordering, band: usize) -> Option<Self> {
        let n = jm.nrows();
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let v = jm.get(i, i).abs();
                if v.is_normal() {
                    1.0 / v.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let lu = BandLu::factor(n, band, band, |set| {
            for (i, j, v) in jm.iter() {
                set(order.new_of(i), order.new_of(j), d[i] * v * d[j]);
            }
        })
        .ok()?;
        Some(ScaledLu { jm, order, d, lu })
    }

    fn solve_once(&self, rhs: &[f64]) -> Vec<f64> {
        let mut y: Vec<f64> = self
            .order
            .old()
            .iter()
            .map(|&i| self.d[i] * rhs[i])
            .collect();
        self.lu.solve(&mut y);
        let mut out = vec![0.0; rhs.len()];
        for (k, &i) in self.order.old().iter().enumerate() {
            out[i] = self.d[i] * y[k];
        }
        out
    }

    fn solve(&self, r: &[f64]) -> Vec<f64> {
        let mut dq = self.solve_once(r);
        for _ in 0..2 {
            if dq.iter().any(|x| !x.is_finite()) {
                break;
            }
            let mut res = r.to_vec();
            self.jm.mul_add(&mut res, -1.0, &dq);
            for (x, c) in dq.iter_mut().zip(self.solve_once(&res)) {
                *x += c;
            }
        }
        dq
    }
}

fn finish(
    asm: &Assembled,
    q: Vec<f64>,
    iterations: usize,
    residual: f64,
    ev: &Eval,
    clearances: &[f64],
) -> Equilibrium {
    let bearings = asm
        .bearings
        .iter()
        .zip(&ev.jac)
        .zip(&ev.forces)
        .zip(clearances)
        .map(|(((b, j), f), c)| {
            let s = b.relative(&q, &vec![0.0; q.len()]);
            let (x, y) = (s.x, s.y);
            LinearizedBearing {
                name: b.law.name(),
                node: b.node,
                support: b.support,
                x,
                y,
                eccentricity_ratio: x.hypot(y) / c,
                force: *f,
                k: [[-j[0][0], -j[0][1]], [-j[1][0], -j[1][1]]],
                c: [[-j[0][2], -j[0][3]], [-j[1][2], -j[1][3]]],
            }
        })
        .collect();
    Equilibrium {
        q,
        iterations,
        residual,
        bearings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::testutil::*;
    use faer::Mat;

    fn diag(v: &[f64]) -> Mat<f64> {
        Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
    }

    /// One node held only by its bearing in translation (rotations on springs).
    fn single(law: impl crate::bearing::Bearing + 'static, weight: f64) -> Assembled {
        let mut asm = assembled(
            diag(&[1.0, 1.0, 1e-3, 1e-3]),
            Mat::zeros(4, 4),
            diag(&[0.0, 0.0, 10.0, 10.0]),
            Mat::zeros(4, 4),
        );
        asm.gravity[1] = -weight;
        asm.bearings.push(nonlinear(0, law));
        asm
    }

    #[test]
    fn cubic_spring_equilibrium_closed_form() {
        let (k1, k3, cd, w) = (2e6, 2e14, 300.0, 150.0);
        let asm = single(CubicBearing::new(k1, k3, 0.0, cd, 1e-4), w);
        let eq =
            static_equilibrium(&asm, 100.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
        // k3 s^3 + k1 s - W = 0 (Cardano, one real root), y = -s
        let (p, qq) = (k1 / k3, -w / k3);
        let d = (qq / 2.0).powi(2) + (p / 3.0).powi(3);
        let s = (-qq / 2.0 + d.sqrt()).cbrt() + (-qq / 2.0 - d.sqrt()).cbrt();
        assert!((eq.q[1] + s).abs() < 1e-12 * s, "{} vs {}", eq.q[1], -s);
        assert!(eq.q[0].abs() < 1e-15);
        let b = &eq.bearings[0];
        let kyy = k1 + 3.0 * k3 * s * s;
        assert!(
            (b.k[1][1] - kyy).abs() < 1e-9 * kyy
                && (b.k[0][0] - (k1 + k3 * s * s)).abs() < 1e-9 * k1
        );
        assert_eq!(b.c, [[cd, 0.0], [0.0, cd]]);
        assert!((b.force[1] - w).abs() < 1e-9 * w);
        assert!(eq.iterations < 15, "{}", eq.iterations);
    }

    #[test]
    fn cross_coupled_spring_attitude_angle() {
        let (k1, k3, kc, w) = (2e6, 2e14, 1.5e6, 150.0);
        let asm = single(CubicBearing::new(k1, k3, kc, 0.0, 1e-4), w);
        let eq = static_equilibrium(&asm, 0.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
        // |F| = r sqrt(ks^2 + kc^2) = W : bisection on r
        let (mut lo, mut hi) = (0.0, 1e-4);
        for _ in 0..200 {
            let r = 0.5 * (lo + hi);
            if r * ((k1 + k3 * r * r).powi(2) + kc * kc).sqrt() > w {
                hi = r
            } else {
                lo = r
            }
        }
        let r = 0.5 * (lo + hi);
        let (x, y) = (eq.q[0], eq.q[1]);
        assert!((x.hypot(y) - r).abs() < 1e-12 * r);
        // the displacement turns away from the load by atan(kc / ks)
        let ks = k1 + k3 * r * r;
        let angle = (x).atan2(-y);
        assert!(
            (angle.abs() - (kc / ks).atan()).abs() < 1e-10,
            "{angle} vs {}",
            (kc / ks).atan()
        );
        assert!((eq.bearings[0].k[0][1] - (kc + 2.0 * k3 * x * y)).abs() < 1e-6 * kc);
    }

    #[test]
    fn high_eccentricity_from_the_centred_start() {
        let (k1, c, w) = (1e5, 1e-4, 1e3);
        let asm = single(
            WallBearing {
                k1,
                cd: 0.0,
                clearance: c,
            },
            w,
        );
        let eq = static_equilibrium(&asm, 0.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
        // k1 r / (1 - r^2/c^2) = W  =>  (W/c^2) r^2 + k1 r - W = 0
        let a = w / (c * c);
        let r = (-k1 + (k1 * k1 + 4.0 * a * w).sqrt()) / (2.0 * a);
        assert!(r / c > 0.99);
        assert!((eq.q[1] + r).abs() < 1e-10 * r, "{} vs {}", eq.q[1], -r);
        assert!(
            eq.bearings[0].eccentricity_ratio > 0.99 && eq.bearings[0].eccentricity_ratio < 1.0
        );
    }

    #[test]
    fn shaft_on_two_bearings_balances_weight_and_static_load() {
        let mut asm = shaft(4, 0.2, 0.03, 1, (5.0, 0.02, 0.04), (0.0, 0.0));
        for node in [0, 4] {
            asm.bearings.push(nonlinear(
                node,
                CubicBearing::new(2e6, 2e14, 3e5, 0.0, 1e-4),
            ));
        }
        for i in (1..asm.n_dof).step_by(4) {
            asm.gravity[i] = -9.81 * asm.m[(i, i)];
        }
        let mut load =
            |_t: f64, phi: f64, _w: f64, _dw: f64, f: &mut [f64]| f[8] += 40.0 * phi.cos();
        let eq = static_equilibrium(
            &asm,
            100.0,
            0.0,
            Some(&mut load),
            &EquilibriumOptions::default(),
        )
        .unwrap();
        let fx: f64 = eq.bearings.iter().map(|b| b.force[0]).sum();
        let fy: f64 = eq.bearings.iter().map(|b| b.force[1]).sum();
        let weight: f64 = -asm.gravity.iter().sum::<f64>();
        assert!((fy - weight).abs() < 1e-8 * weight, "{fy} vs {weight}");
        assert!((fx + 40.0).abs() < 1e-8 * 40.0, "{fx}");
        // no bearing: a free rotor has no equilibrium
        let mut free = shaft(2, 0.2, 0.03, 1, (5.0, 0.02, 0.04), (0.0, 0.0));
        free.gravity[1] = -10.0;
        let e =
            static_equilibrium(&free, 0.0, 0.0, None, &EquilibriumOptions::default()).unwrap_err();
        assert!(matches!(e, Error::NoConvergence(_)), "{e}");
    }

    fn short_rotor(n_el: usize, modulus: f64) -> Assembled {
        let lengths = vec![format!("{}", 1.16 / n_el as f64); n_el].join(", ");
        let spec = crate::model::RotorSpec::from_json(&format!(
            r#"{{"shafts": [{{"element_lengths": [{lengths}], "outer_diameters": 0.02,
                 "material": {{"density": 7800, "youngs_modulus": {modulus}, "poisson_ratio": 0.3}}}}],
               "bearings": [{{"kind": "short", "node": 0, "radius": 0.0115, "length": 0.014, "clearance": 4.2e-4, "viscosity": 0.2}},
                            {{"kind": "short", "node": {n_el}, "radius": 0.0115, "length": 0.014, "clearance": 4.2e-4, "viscosity": 0.2}}],
               "gravity": 9.81}}"#
        ))
        .unwrap();
        crate::fe::assemble(&spec).unwrap()
    }

    /// |sum of the film forces - weight| / weight (a single shaft: y DOFs are 1 mod 4).
    fn weight_balance(asm: &Assembled, eq: &Equilibrium) -> f64 {
        let fy: f64 = eq.bearings.iter().map(|b| b.force[1]).sum();
        let weight: f64 = -asm.gravity.iter().skip(1).step_by(4).sum::<f64>();
        (fy - weight).abs() / weight
    }

    #[test]
    fn films_at_rest_carry_no_load() {
        let asm = single(CubicBearing::new(0.0, 0.0, 0.0, 50.0, 1e-4), 10.0);
        let e =
            static_equilibrium(&asm, 0.0, 0.0, None, &EquilibriumOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("a journal-bearing film at rest carries no load"),
            "{e}"
        );
        let e = static_equilibrium(
            &short_rotor(4, 206.7e9),
            0.0,
            0.0,
            None,
            &EquilibriumOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("at rest carries no load"), "{e}");
        // at speed the same rotor has an equilibrium
        let asm = short_rotor(4, 206.7e9);
        let eq =
            static_equilibrium(&asm, 300.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
        assert!(weight_balance(&asm, &eq) < 1e-9);
    }

    #[test]
    fn newton_iterations_do_not_grow_with_the_mesh() {
        // the residual is linear but at the bearings: full Newton steps, whatever the mesh
        let its: Vec<usize> = [4, 30, 60]
            .iter()
            .map(|&n| {
                static_equilibrium(
                    &short_rotor(n, 206.7e9),
                    300.0,
                    0.0,
                    None,
                    &EquilibriumOptions::default(),
                )
                .unwrap()
                .iterations
            })
            .collect();
        assert!(its.iter().all(|&i| i <= its[0] + 1), "{its:?}");
    }

    #[test]
    fn tolerance_scales_with_load_and_stiffness() {
        // a modulus in GPa: the shaft sags by kilometres between two films that hold its ends
        let asm = short_rotor(6, 206.7);
        let eq =
            static_equilibrium(&asm, 300.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
        assert!(eq.q.iter().fold(0.0f64, |m, x| m.max(x.abs())) > 1e3);
        assert!(weight_balance(&asm, &eq) < 1e-9);
        // a fine mesh: K is ill-conditioned, the increments stay at the noise of J^-1 R
        let asm = short_rotor(100, 206.7e9);
        let eq =
            static_equilibrium(&asm, 300.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
        assert!(weight_balance(&asm, &eq) < 1e-8);
    }
}
