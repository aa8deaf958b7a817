//! Closed forms of the Newtonian damper film: the uncavitated (2 pi) film and the end-seal factor.

use crate::bearing::{ForceJacobian, JournalState};
use std::f64::consts::PI;

/// Full-film (2 pi) squeeze force F = -2 k M v and its Jacobian, k = mu R L^3 / 2 (times the seal
/// factor), M_ij = int_0^{2 pi} u_i u_j / h^3 dT = pi (delta_ij w^(-3/2) + 3 x_i x_j w^(-5/2)),
/// w = c^2 - e^2 > 0 (checked by the caller). dM_ij/dx_k = 3 pi (delta_ij x_k + delta_ik x_j +
/// delta_jk x_i) w^(-5/2) + 15 pi x_i x_j x_k w^(-7/2).
pub(crate) fn full_film(k: f64, c: f64, s: &JournalState) -> ForceJacobian {
    let x = [s.x, s.y];
    let v = [s.vx, s.vy];
    let e = s.x.hypot(s.y);
    let w = (c - e) * (c + e);
    let iw = 1.0 / w;
    let a = PI * iw * iw.sqrt(); // pi w^-3/2
    let b = 3.0 * a * iw; // 3 pi w^-5/2
    let d = 5.0 * b * iw; // 15 pi w^-7/2
    let xv = x[0] * v[0] + x[1] * v[1];
    let mut out = ForceJacobian::default();
    for i in 0..2 {
        // (M v)_i = a v_i + b x_i (x . v)
        out.force[i] = -2.0 * k * (a * v[i] + b * x[i] * xv);
        for kk in 0..2 {
            let dik = if i == kk { 1.0 } else { 0.0 };
            // sum_j dM_ij/dx_k v_j = b (x_k v_i + delta_ik (x . v) + x_i v_k) + d x_i x_k (x . v)
            out.jac[i][kk] =
                -2.0 * k * (b * (x[kk] * v[i] + dik * xv + x[i] * v[kk]) + d * x[i] * x[kk] * xv);
            out.jac[i][2 + kk] = -2.0 * k * (a * dik + b * x[i] * x[kk]);
        }
    }
    out
}

/// s(x) = x cosh x - sinh x, by its series at small x (no cancellation).
fn x_cosh_minus_sinh(x: f64) -> f64 {
    if x < 0.5 {
        // sum_{n >= 1} 2n x^(2n+1) / (2n+1)!
        let x2 = x * x;
        let mut term = x * x2; // x^(2n+1)
        let mut fact = 6.0; // (2n+1)!
        let mut s = 0.0;
        for n in 1..=10 {
            s += 2.0 * n as f64 * term / fact;
            term *= x2;
            fact *= ((2 * n + 2) * (2 * n + 3)) as f64;
        }
        s
    } else {
        x * x.cosh() - x.sinh()
    }
}

/// Damping of the centred damper with end seals over the open-ended one, from the exact solution
/// of the 2-D Reynolds equation for small centred motions (see the module documentation):
/// `x` = L / (2 R), `b` = 12 mu R k_s / c^3 >= 0 the seal's end-flow conductance (0: sealed).
pub fn end_seal_factor(x: f64, b: f64) -> f64 {
    if b.is_infinite() {
        return 1.0;
    }
    let s = x_cosh_minus_sinh(x);
    // Very long lands (far outside the short-length range): cosh and sinh overflow, their ratio
    // is 1 to rounding.
    if x > 300.0 {
        return (x + b * (x - 1.0)) / ((1.0 + b) * (x - 1.0));
    }
    let (sh, ch) = (x.sinh(), x.cosh());
    ch * (x * sh + b * s) / ((sh + b * ch) * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seal_factor_limits_and_series() {
        for x in [1e-3, 0.05, 0.2, 0.49, 0.51, 1.0, 3.0] {
            // open ends: 1; sealed: 1 / (1 - tanh(x) / x) -> 12 (R / L)^2 = 3 / x^2 for short lands
            assert!((end_seal_factor(x, 1e300) - 1.0).abs() < 1e-12);
            assert_eq!(end_seal_factor(x, f64::INFINITY), 1.0);
            let sealed = end_seal_factor(x, 0.0);
            if x > 0.1 {
                assert!(
                    (sealed - 1.0 / (1.0 - x.tanh() / x)).abs() < 1e-12 * sealed,
                    "x {x}"
                );
            }
            if x < 0.06 {
                assert!(
                    (sealed * x * x / 3.0 - 1.0).abs() < 0.5 * x * x,
                    "x {x}: {sealed}"
                );
            }
            // monotone in the seal conductance
            let mut last = sealed;
            for b in [0.01, 0.1, 1.0, 10.0, 100.0] {
                let f = end_seal_factor(x, b);
                assert!(f < last && f > 1.0, "x {x} b {b}: {f}");
                last = f;
            }
        }
        // series and direct forms agree where both are accurate
        for x in [0.3, 0.45, 0.499] {
            let d = x * f64::cosh(x) - f64::sinh(x);
            assert!((x_cosh_minus_sinh(x) - d).abs() < 1e-13 * d);
        }
    }

    /// The 2-D centred solution the factor comes from, by finite differences in z: the damping
    /// of P'' - P / R^2 = -G with -(c^3 / 12 mu) P' = k_s P at z = L / 2, P'(0) = 0.
    #[test]
    fn seal_factor_matches_a_finite_difference_solution() {
        let (r, l, c, mu): (f64, f64, f64, f64) = (0.05, 0.02, 2e-4, 0.1);
        let x = l / (2.0 * r);
        for ks in [1e-12, 1e-11, 1e-10, 1e-9, 1e-7] {
            let b = 12.0 * mu * r * ks / c.powi(3);
            let damping = |ks: Option<f64>| {
                // solve on [0, L/2] with n cells: P_i'' - P_i / R^2 = -1 (G = 1)
                let n = 4000;
                let dz = 0.5 * l / n as f64;
                let m = n + 1;
                let (mut lo, mut di, mut up, mut rhs) =
                    (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
                for i in 0..m {
                    if i == 0 {
                        // symmetry P'(0) = 0 by a ghost node
                        di[i] = -2.0 / (dz * dz) - 1.0 / (r * r);
                        up[i] = 2.0 / (dz * dz);
                        rhs[i] = -1.0;
                    } else if i == m - 1 {
                        match ks {
                            None => {
                                di[i] = 1.0;
                                rhs[i] = 0.0;
                            }
                            Some(ks) => {
                                // ghost node from the Robin condition, second order
                                let a = 12.0 * mu * ks / c.powi(3);
                                di[i] = -2.0 / (dz * dz) - 1.0 / (r * r) - 2.0 * a / dz;
                                lo[i] = 2.0 / (dz * dz);
                                rhs[i] = -1.0;
                            }
                        }
                    } else {
                        lo[i] = 1.0 / (dz * dz);
                        up[i] = 1.0 / (dz * dz);
                        di[i] = -2.0 / (dz * dz) - 1.0 / (r * r);
                        rhs[i] = -1.0;
                    }
                }
                // Thomas algorithm
                for i in 1..m {
                    let wgt = lo[i] / di[i - 1];
                    di[i] -= wgt * up[i - 1];
                    rhs[i] -= wgt * rhs[i - 1];
                }
                let mut p = vec![0.0; m];
                p[m - 1] = rhs[m - 1] / di[m - 1];
                for i in (0..m - 1).rev() {
                    p[i] = (rhs[i] - up[i] * p[i + 1]) / di[i];
                }
                // trapezoidal integral over z
                (0..n).map(|i| 0.5 * (p[i] + p[i + 1]) * dz).sum::<f64>()
            };
            let ratio = damping(Some(ks)) / damping(None);
            let f = end_seal_factor(x, b);
            assert!((ratio - f).abs() < 1e-5 * f, "k_s {ks}: FD {ratio} vs {f}");
        }
    }
}
