//! A linear oscillator's forced orbit against the closed-form periodic solution of the Newmark
//! (trapezoidal) recursion, its multipliers against the trapezoidal map of the continuous
//! eigenvalues, and the map's parameter derivatives against differences and the closed form.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::analysis::periodic::*;
use crate::fe::Assembled;
use crate::integrate::testutil::*;
use crate::integrate::NewmarkOptions;

const M: f64 = 2.0;
const C: f64 = 3.0;
const ME: f64 = 1e-4;
const PHASE: f64 = 0.4;
/// The stiffness, speed and steps a period of the forced orbits.
const K: f64 = 800.0;
const W: f64 = 13.0;
const N_STEPS: usize = 32;

/// x, y: mass M, stiffness k, damping C; rotations light, stiff and damped; an unbalance.
fn oscillator_with(k: f64) -> Assembled {
    let mut asm = assembled(
        diag(&[M, M, 1e-3, 1e-3]),
        Mat::zeros(4, 4),
        diag(&[k, k, 10.0, 10.0]),
        diag(&[C, C, 0.01, 0.01]),
    );
    asm.unbalances.push(unbalance(0, ME, PHASE));
    asm
}

/// The periodic solution of the trapezoidal recursion for the forcing F e^{i W t}: with
/// z = e^{i W h} and s = (2 / h)(z - 1)/(z + 1) = (2 i / h) tan(W h / 2), x_n = X z^n,
/// v_n = s X z^n, X = F / (k + C s + M s^2).
fn discrete_amplitude(k: f64, w: f64, h: f64) -> (c64, c64) {
    let s = c64::new(0.0, 2.0 / h * (0.5 * w * h).tan());
    let f = c64::new((PHASE).cos(), PHASE.sin()) * (ME * w * w);
    let x = f / (c64::new(k, 0.0) + s * C + s * s * M);
    (x, s * x)
}

/// (x, y, vx, vy) of the complex amplitudes of displacement and velocity of the forcing in x
/// (F_x = Re(F e^{i phi}), F_y = Re(-i F e^{i phi})).
fn xy_response(x: c64, v: c64) -> [f64; 4] {
    let minus_i = c64::new(0.0, -1.0);
    [x.re, (x * minus_i).re, v.re, (v * minus_i).re]
}

/// The forced orbit (one revolution, N_STEPS steps) of `oscillator_with(K)` at W from rest
/// (`dim` the map's state size), with `opts` for the rest; the model and the orbit.
fn forced_orbit(opts: &ShootingOptions, dim: usize) -> (Assembled, PeriodicOrbit) {
    let asm = oscillator_with(K);
    let guess = vec![0.0; dim];
    let orbit = periodic_orbit(&asm, W, &Period::Forced { revolutions: 1 }, &guess, opts);
    (asm, orbit.unwrap())
}

#[test]
fn forced_orbit_is_the_discrete_periodic_solution() {
    let (k, w, n_steps) = (K, W, N_STEPS);
    let opts = ShootingOptions {
        steps_per_period: n_steps,
        ..Default::default()
    };
    let (asm, orbit) = forced_orbit(&opts, 8);
    assert!(orbit.iterations <= 2, "{}", orbit.iterations);
    let h = orbit.period / n_steps as f64;
    let (xa, va) = discrete_amplitude(k, w, h);
    let tr = orbit.trajectory(&asm, &opts.newmark).unwrap();
    let mut err = 0.0f64;
    for step in 0..=n_steps {
        let e = c64::new((w * tr.time[step]).cos(), (w * tr.time[step]).sin());
        let want = xy_response(xa * e, va * e);
        let s = tr.state(step);
        let got = [s[0], s[1], s[4], s[5]];
        for (i, (g, wv)) in got.iter().zip(want).enumerate() {
            let scale = if i < 2 { xa.norm() } else { va.norm() };
            err = err.max((g - wv).abs() / scale);
        }
        assert!(s[2].abs() < 1e-18 && s[3].abs() < 1e-18);
    }
    eprintln!("forced linear orbit vs the discrete closed form: {err:e} (relative)");
    assert!(err < 1e-11, "{err:e}");

    // multipliers: the trapezoidal map of the continuous eigenvalues, to the power N
    let mut want: Vec<c64> = vec![];
    for (m, kk, c) in [(M, k, C), (M, k, C), (1e-3, 10.0, 0.01), (1e-3, 10.0, 0.01)] {
        let re = -c / (2.0 * m);
        let im = (kk / m - re * re).sqrt();
        for sign in [1.0, -1.0] {
            let lam = c64::new(re, sign * im);
            let mut mu =
                (c64::new(1.0, 0.0) + lam * (0.5 * h)) / (c64::new(1.0, 0.0) - lam * (0.5 * h));
            let base = mu;
            for _ in 1..n_steps {
                mu *= base;
            }
            want.push(mu);
        }
    }
    let got = &orbit.floquet.multipliers;
    assert_eq!(got.len(), 8);
    // as multisets (the pairs are double): each expected value matched to a distinct multiplier
    let mut free: Vec<c64> = got.clone();
    let mut merr = 0.0f64;
    for w in &want {
        let (i, d) = free
            .iter()
            .enumerate()
            .map(|(i, z)| (i, (z - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        merr = merr.max(d);
        free.remove(i);
    }
    eprintln!("multipliers vs trapezoidal eigenvalues^N: {merr:e}; got {got:?}");
    assert!(merr < 1e-9, "{merr:e}\n{got:?}\n{want:?}");
    assert!(orbit.floquet.stable);
    assert!(matches!(
        orbit.floquet.critical.unwrap().crossing,
        Crossing::NeimarkSacker { .. }
    ));
}

#[test]
fn map_derivatives_against_differences_and_the_closed_form() {
    let (k, w, n_steps) = (K, W, N_STEPS);
    let opts = ShootingOptions {
        steps_per_period: n_steps,
        derivatives: vec![MapParameter::ForcedSpeed],
        ..Default::default()
    };
    let (asm, orbit) = forced_orbit(&opts, 8);
    let x = &orbit.x0;
    let newmark = NewmarkOptions::default();
    // the forced-speed derivative (period tied to the speed) against a central difference
    let eval = |ww: f64| {
        let mut m = PeriodMap::new(&asm, ww, n_steps, newmark.clone()).unwrap();
        m.eval(x, std::f64::consts::TAU / ww).unwrap()
    };
    let e = 1e-4 * w;
    let (p, m) = (eval(w + e), eval(w - e));
    let fd: Vec<f64> = p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * e)).collect();
    let got = &orbit.derivatives[0];
    let scale = fd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = fd
        .iter()
        .zip(got)
        .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
    eprintln!(
        "forced-speed derivative vs central difference: {:e} (relative)",
        err / scale
    );
    assert!(err < 1e-6 * scale, "{err:e} vs {scale:e}");

    // the orbit's sensitivity to the stiffness, dx*/dk = (I - M)^-1 dP/dk, against the closed form
    // dX/dk = -X / (k + C s + M s^2) of the discrete solution
    let dpdk = map_parameter_derivative(
        |kk| Ok(oscillator_with(kk)),
        k,
        1e-5 * k,
        w,
        n_steps,
        (0.0, 0.0),
        x,
        orbit.period,
        &newmark,
    )
    .unwrap();
    let a = Mat::from_fn(8, 8, |i, j| f64::from(i == j) - orbit.monodromy[(i, j)]);
    let dx = a
        .partial_piv_lu()
        .solve(&Mat::from_fn(8, 1, |i, _| dpdk[i]));
    let h = orbit.period / n_steps as f64;
    let s = c64::new(0.0, 2.0 / h * (0.5 * w * h).tan());
    let (xa, _) = discrete_amplitude(k, w, h);
    let dxa = -xa / (c64::new(k, 0.0) + s * C + s * s * M);
    let want = xy_response(dxa, s * dxa);
    let got = [dx[(0, 0)], dx[(1, 0)], dx[(4, 0)], dx[(5, 0)]];
    for (i, (g, wv)) in got.iter().zip(want).enumerate() {
        let scale = if i < 2 { dxa.norm() } else { (s * dxa).norm() };
        assert!(
            (g - wv).abs() < 1e-6 * scale,
            "component {i}: {g:e} vs {wv:e}; {got:?} vs {want:?}"
        );
    }
}

#[test]
fn invalid_shooting_input_is_refused() {
    let asm = oscillator_with(800.0);
    let o = ShootingOptions::default();
    let bad = |p: Period, g: &[f64], o: &ShootingOptions| {
        periodic_orbit(&asm, 13.0, &p, g, o).unwrap_err()
    };
    assert!(matches!(
        bad(Period::Forced { revolutions: 0 }, &[0.0; 8], &o),
        ShootingError::Invalid(_)
    ));
    assert!(matches!(
        bad(Period::Forced { revolutions: 1 }, &[0.0; 7], &o),
        ShootingError::Invalid(_)
    ));
    let mut nan = [0.0; 8];
    nan[3] = f64::NAN;
    assert!(
        matches!(bad(Period::Forced { revolutions: 1 }, &nan, &o), ShootingError::Invalid(crate::Error::InvalidModel { ref field, .. }) if field == "guess[3]")
    );
    // an autonomous orbit of a forced model
    let p = Period::Autonomous {
        guess: 0.1,
        phase: PhaseCondition::Orthogonal,
    };
    assert!(matches!(bad(p, &[0.0; 8], &o), ShootingError::Invalid(_)));
    let o2 = ShootingOptions {
        steps_per_period: 2,
        ..Default::default()
    };
    assert!(matches!(
        bad(Period::Forced { revolutions: 1 }, &[0.0; 8], &o2),
        ShootingError::Invalid(_)
    ));
    let o3 = ShootingOptions {
        tol: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        bad(Period::Forced { revolutions: 1 }, &[0.0; 8], &o3),
        ShootingError::Invalid(_)
    ));
    // no convergence in one update from far away keeps the last iterate
    let o4 = ShootingOptions {
        max_iter: 1,
        chord_contraction: 0.0,
        tol: 1e-30,
        ..Default::default()
    };
    match bad(Period::Forced { revolutions: 1 }, &[1e-3; 8], &o4) {
        ShootingError::NoConvergence { iterations, x, .. } => {
            assert!(iterations == 1 && x.len() == 8)
        }
        e => panic!("{e:?}"),
    }
    let e: crate::Error = bad(Period::Forced { revolutions: 1 }, &[1e-3; 8], &o4).into();
    assert!(matches!(e, crate::Error::NoConvergence(_)));
}

/// Solve the complex linear system `a x = b` (dense, small) by Gaussian elimination.
#[allow(clippy::needless_range_loop)]
fn solve_complex(mut a: Vec<Vec<c64>>, mut b: Vec<c64>) -> Vec<c64> {
    let m = b.len();
    for k in 0..m {
        let p = (k..m)
            .max_by(|&i, &j| a[i][k].norm().total_cmp(&a[j][k].norm()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..m {
            let f = a[i][k] / a[k][k];
            for j in k..m {
                let v = a[k][j];
                a[i][j] -= f * v;
            }
            let v = b[k];
            b[i] -= f * v;
        }
    }
    let mut x = vec![c64::new(0.0, 0.0); m];
    for k in (0..m).rev() {
        let mut s = b[k];
        for j in k + 1..m {
            s -= a[k][j] * x[j];
        }
        x[k] = s / a[k][k];
    }
    x
}

#[test]
fn generalized_alpha_forced_orbit_is_its_discrete_periodic_solution() {
    // the map's state is (q, v, a) here: the algorithmic acceleration is part of the orbit
    let (k, w, n_steps) = (K, W, N_STEPS);
    let rho = 0.7;
    let opts = ShootingOptions {
        steps_per_period: n_steps,
        newmark: NewmarkOptions {
            rho_inf: rho,
            ..Default::default()
        },
        ..Default::default()
    };
    let (asm, orbit) = forced_orbit(&opts, 12);
    assert_eq!(orbit.x0.len(), 12);
    // the scheme's equations for x_n = X z^n etc. with z = e^{i W h} and the forcing F z^n at
    // every step (Arnold & Bruls form):
    //   (z - 1) X = h V + h^2 ((1/2 - beta) + beta z) A,   (z - 1) V = h ((1 - gamma) + gamma z) A,
    //   ((1 - am) z + am) A = ((1 - af) z + af) Q,         M Q + C V + k X = F
    let (am, af) = ((2.0 * rho - 1.0) / (rho + 1.0), rho / (rho + 1.0));
    let (gamma, beta) = (0.5 - am + af, 0.25 * (1.0 - am + af).powi(2));
    let h = orbit.period / n_steps as f64;
    let z = c64::new((w * h).cos(), (w * h).sin());
    let one = c64::new(1.0, 0.0);
    let zero = c64::new(0.0, 0.0);
    let re = |v: f64| c64::new(v, 0.0);
    let a = vec![
        vec![
            z - one,
            re(-h),
            -(re(0.5 - beta) + z * beta) * (h * h),
            zero,
        ],
        vec![zero, z - one, -(re(1.0 - gamma) + z * gamma) * h, zero],
        vec![
            zero,
            zero,
            z * (1.0 - am) + re(am),
            -(z * (1.0 - af) + re(af)),
        ],
        vec![re(k), re(C), zero, re(M)],
    ];
    let f = c64::new(PHASE.cos(), PHASE.sin()) * (ME * w * w);
    let sol = solve_complex(a, vec![zero, zero, zero, f]);
    let (xa, va, aa) = (sol[0], sol[1], sol[2]);
    let tr = orbit.trajectory(&asm, &opts.newmark).unwrap();
    let mut err = 0.0f64;
    for step in 0..=n_steps {
        let e = c64::new((w * tr.time[step]).cos(), (w * tr.time[step]).sin());
        let s = tr.state(step);
        for (got, amp) in [(s[0], xa), (s[4], va), (s[8], aa)] {
            err = err.max((got - (amp * e).re).abs() / amp.norm());
        }
        // y: F_y = Re(-i F e^{i phi})
        err = err.max((s[1] - (xa * e * c64::new(0.0, -1.0)).re).abs() / xa.norm());
    }
    eprintln!("generalized-alpha forced orbit vs its discrete closed form: {err:e} (relative)");
    assert!(err < 1e-10, "{err:e}");
    // 12 multipliers: 8 of the modes and 4 spurious (the algorithmic accelerations), all inside
    assert_eq!(orbit.floquet.multipliers.len(), 12);
    assert!(orbit.floquet.stable);
}
