//! The linearized system at the static equilibrium: eigenvalues against a closed form, and
//! against the multipliers of the period map at the equilibrium (a fixed point of every period
//! map: its multipliers are the trapezoidal map of the eigenvalues, to the power N).

use faer::{c64, Mat};

use crate::analysis::equilibrium::EquilibriumOptions;
use crate::analysis::periodic::*;
use crate::integrate::testutil::*;
use crate::integrate::NewmarkOptions;

#[test]
fn eigenvalues_of_a_cross_coupled_journal_against_the_closed_form() {
    // one node, translations held only by the law F = -k (x, y) - kc (y, -x) - c (vx, vy):
    // m s^2 + c s + k -+ i kc = 0 for the forward / backward circular modes
    let (m, k, kc, cd) = (3.0, 2e6, 4e5, 150.0);
    let mut asm = assembled(
        diag(&[m, m, 1e-3, 1e-3]),
        Mat::zeros(4, 4),
        diag(&[0.0, 0.0, 1e3, 1e3]),
        diag(&[0.0, 0.0, 1.0, 1.0]),
    );
    asm.bearings
        .push(nonlinear(0, CubicBearing::new(k, 0.0, kc, cd, 1e-3)));
    let ls = linear_stability(&asm, 100.0, None, &EquilibriumOptions::default()).unwrap();
    let mut want = vec![];
    for sign in [1.0, -1.0] {
        // s = (-c +- sqrt(c^2 - 4 m (k - i sign kc))) / 2m
        let disc = c64::new(cd * cd - 4.0 * m * k, 4.0 * m * sign * kc);
        let r = disc.sqrt();
        want.push((c64::new(-cd, 0.0) + r) / (2.0 * m));
        want.push((c64::new(-cd, 0.0) - r) / (2.0 * m));
    }
    for w in &want {
        let d = ls
            .eigenvalues
            .iter()
            .map(|z| (z - w).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-9 * w.norm(), "{w:?} not among {:?}", ls.eigenvalues);
    }
    // the cross-coupling destabilizes the forward mode when kc / c exceeds sqrt(k / m)
    assert_eq!(ls.stable(), kc / cd < (k / m).sqrt());
    // eigenvectors: (q, v) with v = lambda q and (lambda^2 M + lambda D + K) q = 0
    let mm = asm.m.to_dense();
    for j in 0..8 {
        let u = ls.eigenvectors.col(j);
        let lam = ls.eigenvalues[j];
        let v_err = (0..4)
            .map(|i| (u[4 + i] - lam * u[i]).norm())
            .fold(0.0, f64::max);
        assert!(v_err < 1e-10 * lam.norm().max(1.0), "{v_err:e}");
        let scale = (0..4)
            .map(|i| {
                (0..4)
                    .map(|l| {
                        (lam * lam * mm[(i, l)]).norm()
                            + (lam * ls.d[(i, l)]).norm()
                            + ls.k[(i, l)].abs()
                    })
                    .sum::<f64>()
            })
            .fold(0.0, f64::max);
        let err = (0..4)
            .map(|i| {
                (0..4)
                    .map(|l| u[l] * (lam * lam * mm[(i, l)] + lam * ls.d[(i, l)] + ls.k[(i, l)]))
                    .sum::<c64>()
                    .norm()
            })
            .fold(0.0, f64::max);
        assert!(err < 1e-12 * scale, "{err:e} vs {scale:e}");
    }
}

#[test]
fn eigenvalues_against_the_period_map_at_the_equilibrium() {
    // a shaft on two short bearings (nonlinear, speed-dependent, cross-coupled films)
    let asm = short_bearing_rotor();
    let w = 300.0;
    let ls = linear_stability(&asm, w, None, &EquilibriumOptions::default()).unwrap();
    let n = asm.n_dof;
    let steps = 64;
    let period = 0.01;
    let h = period / steps as f64;
    let mut x = ls.equilibrium.q.clone();
    x.resize(2 * n, 0.0);
    // without unbalance the equilibrium is a fixed point of the map
    let mut asm_free = short_bearing_rotor();
    asm_free.unbalances.clear();
    let mut map_free = PeriodMap::new(&asm_free, w, steps, NewmarkOptions::default()).unwrap();
    let t = map_free.eval_tangent(&x, period, &[]).unwrap();
    let fixed = t
        .x_end
        .iter()
        .zip(&x)
        .take(n)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(fixed < 1e-12, "{fixed:e}");
    let f = Floquet::new(t.monodromy.as_ref(), false).unwrap();
    for lam in &ls.eigenvalues {
        let one = c64::new(1.0, 0.0);
        let mut mu = (one + lam * (0.5 * h)) / (one - lam * (0.5 * h));
        let base = mu;
        for _ in 1..steps {
            mu *= base;
        }
        let d = f
            .multipliers
            .iter()
            .map(|z| (z - mu).norm())
            .fold(f64::INFINITY, f64::min);
        // both spectra of non-normal matrices (stiff films): eigenvalue condition numbers ~1e8
        assert!(
            d < 1e-6 * mu.norm().max(1.0),
            "lambda {lam:?}: mu {mu:?} not among the multipliers ({d:e})"
        );
    }
    // the limit-cycle start: the equilibrium moved by the critical mode, journal amplitude as asked
    let g = ls.limit_cycle_guess(&asm, 2e-6).unwrap();
    let (_, crit) = ls.critical().unwrap();
    assert!((g.period - std::f64::consts::TAU / crit.im).abs() < 1e-12 * g.period);
    let moved = asm
        .bearings
        .iter()
        .flat_map(|b| [b.dof_x, b.dof_y])
        .map(|d| (g.x0[d] - ls.equilibrium.q[d]).abs())
        .fold(0.0, f64::max);
    assert!((moved - 2e-6).abs() < 1e-15, "{moved:e}");
}
