//! Integrator behaviour: accuracy against closed forms, the condensed Newton iteration, step
//! halving, failures, recording.

use faer::linalg::solvers::Solve;
use faer::Mat;

use crate::bearing::JournalState;
use crate::error::Error;
use crate::fe::assemble::Assembled;
use crate::fe::assemble::Unbalance;
use crate::integrate::level::{Coefs, Scheme};
use crate::integrate::newmark::*;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;

fn all_q(r: &Response, dof: usize) -> Vec<f64> {
    r.series(dof).unwrap()
}

#[test]
fn free_vibration_is_exact_discrete_solution() {
    let (m, k) = (2.0f64, 800.0f64);
    let w = (k / m).sqrt(); // 20 rad/s
    let asm = oscillator(m, k, 0.0);
    let dt = 0.01;
    let x0 = 1e-3;
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: vec![x0, 0.0, 0.0, 0.0],
        v: vec![0.0; 4],
    };
    let out = sim.run(&SpeedProfile::Constant(0.0), 20.0, dt, &init);
    assert!(out.error.is_none(), "{:?}", out.error);
    let x = all_q(&out.response, 0);
    assert_eq!(x.len(), 2001);
    // trapezoidal rule: x_n = x0 cos(n theta), tan(theta/2) = w dt / 2
    let theta = 2.0 * (w * dt / 2.0).atan();
    let err = x
        .iter()
        .enumerate()
        .map(|(i, xi)| (xi - x0 * (i as f64 * theta).cos()).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-12 * x0 * 2000.0, "err {err:e}");
    // period elongation T_num / T = w dt / theta ~ 1 + (w dt)^2 / 12
    let elong = w * dt / theta;
    assert!((elong - 1.0 - (w * dt).powi(2) / 12.0).abs() < 0.02 * (w * dt).powi(2));
    // and it does not match the exact period: after 20 s the phase lags visibly
    let exact_end = x0 * (w * 20.0).cos();
    assert!((x[2000] - exact_end).abs() > 1e-2 * x0);
}

/// Exact forced response of x'' + 2 z w x' + w^2 x = (F/m) cos(W t) from rest.
fn forced_exact(w: f64, z: f64, f_m: f64, ww: f64, t: f64) -> f64 {
    let den_r = w * w - ww * ww;
    let den_i = 2.0 * z * w * ww;
    let d2 = den_r * den_r + den_i * den_i;
    // X = f_m / (den_r + i den_i) ; x_p = Re(X e^{iWt})
    let (xr, xi) = (f_m * den_r / d2, -f_m * den_i / d2);
    let xp = |t: f64| xr * (ww * t).cos() - xi * (ww * t).sin();
    let vp0 = -xi * ww;
    let wd = w * (1.0 - z * z).sqrt();
    let a = -xp(0.0);
    let b = (z * w * a - vp0) / wd;
    xp(t) + (-z * w * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin())
}

#[test]
fn forced_vibration_second_order_convergence() {
    let (m, k, z) = (2.0f64, 800.0f64, 0.05);
    let w = (k / m).sqrt();
    let cd = 2.0 * z * w * m;
    let mut asm = oscillator(m, k, cd);
    let ww = 13.0; // forcing frequency, rad/s
    let me = 1e-3;
    asm.unbalances.push(unbalance(0, me, 0.0));
    let t_end = 3.0;
    // average acceleration and the generalized-alpha method: both second order
    for rho_inf in [1.0, 0.8, 0.5] {
        let mut errs = vec![];
        for dt in [4e-3, 2e-3, 1e-3, 5e-4] {
            let opts = NewmarkOptions {
                rho_inf,
                ..Default::default()
            };
            let out = run_from_rest(&asm, opts, ww, t_end, dt);
            assert!(out.error.is_none());
            let x = all_q(&out.response, 0);
            let err = out
                .response
                .time
                .iter()
                .zip(&x)
                .map(|(&t, &xi)| (xi - forced_exact(w, z, me * ww * ww / m, ww, t)).abs())
                .fold(0.0, f64::max);
            errs.push(err);
        }
        let amp = me * ww * ww / (k - m * ww * ww);
        eprintln!(
            "rho_inf {rho_inf}: forced oscillator errors {errs:?}, ratios {:?}",
            errs.windows(2).map(|p| p[0] / p[1]).collect::<Vec<_>>()
        );
        assert!(errs[3] < 1e-3 * amp, "{errs:?}");
        for p in errs.windows(2) {
            let ratio = p[0] / p[1];
            assert!(
                (ratio - 4.0).abs() < 0.3,
                "rho_inf {rho_inf}: convergence ratio {ratio} ({errs:?})"
            );
        }
    }
}

fn energy(asm: &Assembled, q: &[f64], v: &[f64]) -> f64 {
    let n = asm.n_dof;
    let mut e = 0.0;
    for i in 0..n {
        for j in 0..n {
            e += 0.5 * (v[i] * asm.m[(i, j)] * v[j] + q[i] * asm.k[(i, j)] * q[j]);
        }
    }
    e
}

#[test]
fn undamped_energy_is_conserved_with_gyroscopic_terms() {
    let asm = shaft(4, 0.2, 0.03, 2, (5.0, 0.02, 0.04), (1e6, 0.0));
    let n = asm.n_dof;
    let q0: Vec<f64> = (0..n).map(|i| 1e-5 * ((i as f64) * 0.7).sin()).collect();
    let v0: Vec<f64> = (0..n).map(|i| 1e-3 * ((i as f64) * 1.3).cos()).collect();
    let mut opts = NewmarkOptions::default();
    opts.record.velocities = true;
    opts.record.decimation = 10;
    let mut sim = Simulator::new(&asm, opts).unwrap();
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: q0,
        v: v0,
    };
    let out = sim.run(&SpeedProfile::Constant(3000.0), 0.2, 1e-5, &init);
    assert!(out.error.is_none());
    let r = &out.response;
    let e0 = energy(&asm, &r.q[..n], &r.v[..n]);
    let mut drift = 0.0f64;
    for s in 0..r.n_samples() {
        let e = energy(&asm, &r.q[s * n..(s + 1) * n], &r.v[s * n..(s + 1) * n]);
        drift = drift.max((e - e0).abs() / e0);
    }
    assert_eq!(out.stats.steps, 20000);
    eprintln!("energy drift over 20000 steps: {drift:e}");
    assert!(drift < 1e-10, "energy drift {drift:e}");
}

/// Solve (-W^2 M + i W (W G + C) + K) Q = F for the unbalance at `node`, return Q (re, im).
fn frequency_response(asm: &Assembled, ww: f64, u: &Unbalance) -> (Vec<f64>, Vec<f64>) {
    let n = asm.n_dof;
    let a = Mat::from_fn(n, n, |i, j| asm.k[(i, j)] - ww * ww * asm.m[(i, j)]);
    let b = Mat::from_fn(n, n, |i, j| ww * (ww * asm.g[(i, j)] + asm.c[(i, j)]));
    let big = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -b[(i, j - n)],
        (false, true) => b[(i - n, j)],
        (false, false) => a[(i - n, j - n)],
    });
    // F_x = me W^2 e^{i ph}, F_y = -i me W^2 e^{i ph}
    let f = u.me * ww * ww;
    let mut rhs = Mat::<f64>::zeros(2 * n, 1);
    rhs[(u.dof_x, 0)] = f * u.phase.cos();
    rhs[(n + u.dof_x, 0)] = f * u.phase.sin();
    rhs[(u.dof_y, 0)] = f * u.phase.sin();
    rhs[(n + u.dof_y, 0)] = -f * u.phase.cos();
    big.partial_piv_lu().solve_in_place(rhs.as_mut());
    (
        (0..n).map(|i| rhs[(i, 0)]).collect(),
        (0..n).map(|i| rhs[(n + i, 0)]).collect(),
    )
}

#[test]
fn steady_unbalance_response_matches_frequency_domain() {
    // disk off-centre so that translations and tilts both respond
    let build = || shaft(4, 0.2, 0.03, 1, (5.0, 0.02, 0.04), (2e6, 2e3));
    let mut asm = build();
    let u = unbalance(1, 1e-4, 0.3);
    asm.unbalances.push(u);
    let ww = 400.0;
    let (qr, qi) = frequency_response(&asm, ww, &u);
    let period = 2.0 * std::f64::consts::PI / ww;
    let dt = period / 400.0;
    let mut opts = NewmarkOptions::default();
    let dofs = vec![4, 5, 6, 7];
    opts.record.dofs = Some(dofs.clone());
    let mut sim = Simulator::new(&asm, opts).unwrap();
    let t_end = 400.0 * period;
    let out = sim.run(&SpeedProfile::Constant(ww), t_end, dt, &InitialState::Rest);
    assert!(out.error.is_none());
    let r = &out.response;
    let amp_t = qr[4].hypot(qi[4]).max(qr[5].hypot(qi[5]));
    let amp_r = qr[6].hypot(qi[6]).max(qr[7].hypot(qi[7]));
    let mut err = 0.0f64;
    let last = r.n_samples();
    for s in last - 400..last {
        let t = r.time[s];
        for (j, &d) in dofs.iter().enumerate() {
            let exact = qr[d] * (ww * t).cos() - qi[d] * (ww * t).sin();
            let scale = if d % 4 < 2 { amp_t } else { amp_r };
            err = err.max((r.q[s * 4 + j] - exact).abs() / scale);
        }
    }
    eprintln!("steady unbalance response: relative error {err:e}");
    // Newmark's phase error at 400 steps per period is ~ (W dt)^2 / 12 ~ 2e-5
    assert!(err < 3e-4, "relative steady-state error {err:e}");
    // the gyroscopic term matters here: the response without it differs by far more
    let mut asm0 = build();
    asm0.g = crate::linalg::SparseMatrix::zeros(asm0.n_dof, asm0.n_dof);
    let (qr0, qi0) = frequency_response(&asm0, ww, &u);
    assert!((qr0[6] - qr[6]).hypot(qi0[6] - qi[6]) > 1e-2 * amp_r);
}

/// Reference: Newmark with a full Newton on all DOFs (no condensation, dense solves).
fn reference_full_newton(asm: &Assembled, w: f64, t_end: f64, dt: f64) -> Vec<Vec<f64>> {
    let n = asm.n_dof;
    let c = Coefs::new(dt, &Scheme::new(1.0));
    let d = Mat::from_fn(n, n, |i, j| w * asm.g[(i, j)] + asm.c[(i, j)]);
    let kh = Mat::from_fn(n, n, |i, j| {
        c.a0 * asm.m[(i, j)] + c.a1 * d[(i, j)] + asm.k[(i, j)]
    });
    let fext = |t: f64| {
        let mut f = asm.gravity.clone();
        for u in &asm.unbalances {
            let ph = w * t + u.phase;
            f[u.dof_x] += u.me * w * w * ph.cos();
            f[u.dof_y] += u.me * w * w * ph.sin();
        }
        f
    };
    let bforce = |q: &[f64], v: &[f64]| {
        let mut f = vec![0.0; n];
        let mut jac = Mat::<f64>::zeros(n, n);
        for b in &asm.bearings {
            let s = JournalState {
                x: q[b.dof_x],
                y: q[b.dof_y],
                vx: v[b.dof_x],
                vy: v[b.dof_y],
            };
            let fj = b.law.force_jacobian(&s, w).unwrap();
            let dofs = [b.dof_x, b.dof_y];
            for r in 0..2 {
                f[dofs[r]] += fj.force[r];
                for cc in 0..2 {
                    jac[(dofs[r], dofs[cc])] += fj.jac[r][cc] + c.a1 * fj.jac[r][cc + 2];
                }
            }
        }
        (f, jac)
    };
    let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
    // a0 = M^-1 (F + F_b - K q - D v) at rest
    let mut a = {
        let (fb, _) = bforce(&q, &v);
        let mut rhs = Mat::from_fn(n, 1, |i, _| fext(0.0)[i] + fb[i]);
        asm.m
            .to_dense()
            .partial_piv_lu()
            .solve_in_place(rhs.as_mut());
        (0..n).map(|i| rhs[(i, 0)]).collect::<Vec<_>>()
    };
    let mut out = vec![q.clone()];
    let steps = (t_end / dt).round() as usize;
    for s in 1..=steps {
        let t = s as f64 * dt;
        let f = fext(t);
        let mut b = f.clone();
        for i in 0..n {
            for j in 0..n {
                b[i] += asm.m[(i, j)] * (c.a0 * q[j] + c.a2 * v[j] + c.a3 * a[j])
                    + d[(i, j)] * (c.a1 * q[j] + c.a4 * v[j] + c.a5 * a[j]);
            }
        }
        let mut qn = q.clone();
        for _ in 0..50 {
            let vn: Vec<f64> = (0..n)
                .map(|i| c.a1 * (qn[i] - q[i]) - c.a4 * v[i] - c.a5 * a[i])
                .collect();
            let (fb, jb) = bforce(&qn, &vn);
            let mut res = Mat::<f64>::zeros(n, 1);
            for i in 0..n {
                let mut r = -b[i] - fb[i];
                for j in 0..n {
                    r += kh[(i, j)] * qn[j];
                }
                res[(i, 0)] = -r;
            }
            let jm = Mat::from_fn(n, n, |i, j| kh[(i, j)] - jb[(i, j)]);
            jm.partial_piv_lu().solve_in_place(res.as_mut());
            let mut inc = 0.0f64;
            for i in 0..n {
                qn[i] += res[(i, 0)];
                inc = inc.max(res[(i, 0)].abs());
            }
            if inc < 1e-19 {
                break;
            }
        }
        for i in 0..n {
            let dq = qn[i] - q[i];
            let vn = c.a1 * dq - c.a4 * v[i] - c.a5 * a[i];
            let an = c.a0 * dq - c.a2 * v[i] - c.a3 * a[i];
            v[i] = vn;
            a[i] = an;
        }
        q = qn;
        out.push(q.clone());
    }
    out
}

fn nonlinear_rotor() -> Assembled {
    let mut asm = shaft(4, 0.2, 0.03, 2, (5.0, 0.02, 0.04), (0.0, 0.0));
    let cl = 1e-4;
    for (i, node) in [0, 4].into_iter().enumerate() {
        let mut b = CubicBearing::new(2e6, 2e14, 3e5, 500.0, cl);
        b.label = format!("cubic {i}");
        asm.bearings.push(nonlinear(node, b));
    }
    for i in 0..asm.n_dof {
        if i % 4 == 1 {
            asm.gravity[i] = -9.81 * asm.m[(i, i)];
        }
    }
    asm.unbalances.push(unbalance(2, 2e-4, 0.0));
    asm
}

#[test]
fn condensed_newton_matches_full_newton() {
    let asm = nonlinear_rotor();
    let (w, dt, t_end) = (300.0, 1e-4, 0.05);
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(&SpeedProfile::Constant(w), t_end, dt, &InitialState::Rest);
    assert!(out.error.is_none(), "{:?}", out.error);
    let reference = reference_full_newton(&asm, w, t_end, dt);
    let n = asm.n_dof;
    let r = &out.response;
    assert_eq!(r.n_samples(), reference.len());
    let mut err = 0.0f64;
    let mut amp = 0.0f64;
    for (s, qref) in reference.iter().enumerate() {
        for i in (0..n).filter(|i| i % 4 < 2) {
            err = err.max((r.q[s * n + i] - qref[i]).abs());
            amp = amp.max(qref[i].abs());
        }
    }
    // journals move by tens of percent of the clearance: a real nonlinear test
    let bx = r.series(1).unwrap();
    assert!(bx.iter().map(|x| x.abs()).fold(0.0, f64::max) > 0.1e-4);
    eprintln!("condensed vs full Newton: {err:e} m, {:?}", out.stats);
    assert!(
        err < 1e-11 * amp,
        "max difference {err:e} m (amplitude {amp:e} m)"
    );
    // true Newton: a few evaluations per step
    let mean = out.stats.newton_evaluations as f64 / out.stats.steps as f64;
    assert!(
        out.stats.max_evaluations <= 5 && mean <= 3.5,
        "{:?}",
        out.stats
    );
}

#[test]
fn newton_converges_quadratically() {
    // One large step from a violent state; the increment of the last iteration is reported
    // by the failure when max_iter is too small, which gives the increment sequence.
    let asm = nonlinear_rotor();
    let n = asm.n_dof;
    let (w, dt) = (300.0, 1e-3);
    let mut q = vec![0.0; n];
    let mut v = vec![0.0; n];
    for b in &asm.bearings {
        q[b.dof_x] = 0.5e-4;
        v[b.dof_x] = -0.05;
        v[b.dof_y] = 0.08;
    }
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q,
        v,
    };
    let mut incs = vec![];
    let mut evals_needed = 0;
    for it in 1..=12 {
        // the full iteration (chord steps would make the last iterations linear)
        let opts = NewmarkOptions {
            max_iter: it,
            max_halvings: 0,
            newton_chord: false,
            ..Default::default()
        };
        let mut sim = Simulator::new(&asm, opts).unwrap();
        let out = sim.run(&SpeedProfile::Constant(w), dt, dt, &init);
        match out.error {
            Some(Error::SimulationFailed(f)) => {
                let i = f.bearing_index.expect("the worst bearing");
                assert_eq!(f.kind.name(), "convergence", "{f}");
                assert_eq!(
                    f.bearing.as_deref(),
                    Some(asm.bearings[i].law.name().as_str())
                );
                let s = f.reason.split("|increment| = ").nth(1).unwrap();
                incs.push(s.split(' ').next().unwrap().parse::<f64>().unwrap());
            }
            None => {
                evals_needed = it;
                break;
            }
            Some(e) => panic!("{e}"),
        }
    }
    eprintln!("Newton increments (m): {incs:?}, converged with {evals_needed} evaluations");
    assert!(
        incs.len() >= 3 && evals_needed > 0 && evals_needed <= 7,
        "{incs:?}"
    );
    // quadratic convergence: e_{k+1} <= C e_k^2 with one C for the whole sequence (scaled by
    // the clearance), and much faster than linear
    let c = 1e-4;
    for p in incs.windows(2) {
        let (e0, e1) = (p[0] / c, p[1] / c);
        assert!(e1 < 1e-1 * e0 && e1 < 10.0 * e0 * e0, "{incs:?}");
    }
    // with chord steps (the default) the step converges with at most one more evaluation
    let opts = NewmarkOptions {
        max_iter: evals_needed + 1,
        max_halvings: 0,
        ..Default::default()
    };
    let out = Simulator::new(&asm, opts)
        .unwrap()
        .run(&SpeedProfile::Constant(w), dt, dt, &init);
    assert!(out.error.is_none(), "{:?}", out.error);
}

#[test]
fn refactorization_policy_does_not_change_the_result() {
    let asm = nonlinear_rotor();
    let profile = SpeedProfile::Ramp {
        start_speed: 100.0,
        end_speed: 600.0,
        start_time: 0.0,
        end_time: 0.05,
    };
    let mut runs = vec![];
    for policy in [
        Refactorization::EveryChange,
        Refactorization::RelativeSpeedChange(0.05),
    ] {
        let opts = NewmarkOptions {
            refactorization: policy,
            ..Default::default()
        };
        let mut sim = Simulator::new(&asm, opts).unwrap();
        let out = sim.run(&profile, 0.06, 1e-4, &InitialState::Rest);
        assert!(out.error.is_none(), "{:?}", out.error);
        runs.push(out);
    }
    assert!(runs[0].stats.factorizations >= 500);
    assert!(runs[1].stats.factorizations < 50, "{:?}", runs[1].stats);
    let err = runs[0]
        .response
        .q
        .iter()
        .zip(&runs[1].response.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "refactorization policies differ by {err:e} m; {:?} / {:?}",
        runs[0].stats, runs[1].stats
    );
    assert!(err < 1e-13, "policies differ by {err:e}");
    // a stale factorization without the correction would be visibly wrong: compare with a
    // constant-speed run at the ramp's start speed
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let stale = sim.run(
        &SpeedProfile::Constant(100.0),
        0.06,
        1e-4,
        &InitialState::Rest,
    );
    let diff = runs[0]
        .response
        .q
        .iter()
        .zip(&stale.response.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1e3 * err.max(1e-16));
}

fn oscillator_on(bearing: CubicBearing) -> Assembled {
    let mut asm = oscillator(2.0, 800.0, 0.0);
    asm.bearings.push(nonlinear(0, bearing));
    asm
}

#[test]
fn step_halving_recovers_and_matches_a_finer_step() {
    // A law reporting a zero Jacobian turns Newton into the paper's fixed point, which
    // diverges when k_b dt^2 / (4 m) > 1: here ~4 at dt, ~1 at dt/2, ~0.25 at dt/4.
    let mut fp = CubicBearing::new(3.2e5, 0.0, 0.0, 0.0, 1e-3);
    fp.zero_jacobian = true;
    let asm = oscillator_on(fp);
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: vec![1e-4, 0.0, 0.0, 0.0],
        v: vec![0.0; 4],
    };
    let dt = 1e-2;
    let opts = NewmarkOptions {
        max_iter: 60,
        ..Default::default()
    };
    let mut sim = Simulator::new(&asm, opts.clone()).unwrap();
    let out = sim.run(&SpeedProfile::Constant(0.0), 0.5, dt, &init);
    assert!(out.error.is_none(), "{:?}", out.error);
    assert_eq!(out.stats.substeps, 4 * 50, "{:?}", out.stats);
    assert_eq!(out.response.n_samples(), 51);
    // same as integrating with dt/4 and an exact Jacobian, sampled every 4 steps
    let asm_ref = oscillator_on(CubicBearing::new(3.2e5, 0.0, 0.0, 0.0, 1e-3));
    let mut o2 = opts.clone();
    o2.record.decimation = 4;
    let mut sim = Simulator::new(&asm_ref, o2).unwrap();
    let reference = sim.run(&SpeedProfile::Constant(0.0), 0.5, dt / 4.0, &init);
    assert_eq!(reference.stats.substeps, 0);
    let err = out
        .response
        .q
        .iter()
        .zip(&reference.response.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // the fixed point stops at the 1e-10 c tolerance: agreement ~1e-6 of the amplitude
    assert!(err < 1e-10, "{err:e}");
    assert!((out.response.time[50] - 0.5).abs() < 1e-12);

    // with one halving allowed the run fails at the first step, naming bearing and state
    let mut sim = Simulator::new(
        &asm,
        NewmarkOptions {
            max_iter: 60,
            max_halvings: 1,
            ..Default::default()
        },
    )
    .unwrap();
    let out = sim.run(&SpeedProfile::Constant(0.0), 0.5, dt, &init);
    match &out.error {
        Some(Error::SimulationFailed(f)) => {
            assert!((f.time - dt / 2.0).abs() < 1e-15, "{}", f.time);
            assert!(
                f.reason.contains("cubic test bearing") && f.reason.contains("x = "),
                "{}",
                f.reason
            );
            assert_eq!((f.kind.name(), f.bearing_index), ("convergence", Some(0)));
            assert!(f
                .bearing
                .as_deref()
                .is_some_and(|b| b.contains("cubic test bearing")));
            let [x, y, _, _] = f.state.expect("journal state");
            assert!(
                f.reason.contains(&format!("x = {x:e} m, y = {y:e} m")),
                "{}",
                f.reason
            );
        }
        e => panic!("{e:?}"),
    }
    assert_eq!(out.response.n_samples(), 1);
}

#[test]
fn contact_stops_the_run_and_keeps_the_partial_response() {
    for (ratio, expect) in [
        (0.5, "journal contact in cubic test bearing"),
        (1.0, "bearing wall (contact)"),
    ] {
        let mut b = CubicBearing::new(1e4, 0.0, 0.0, 10.0, 1e-3);
        b.contact_ratio = ratio;
        let asm = oscillator_on(b);
        // 20 N pushes the journal towards a static deflection of 1.9 mm > clearance
        let load = |_t: f64, _phi: f64, _w: f64, _dw: f64, f: &mut [f64]| f[0] += 20.0;
        let mut sim = Simulator::new(&asm, NewmarkOptions::default())
            .unwrap()
            .with_external_load(load);
        let out = sim.run(&SpeedProfile::Constant(0.0), 1.0, 1e-3, &InitialState::Rest);
        let Some(Error::SimulationFailed(f)) = &out.error else {
            panic!("{:?}", out.error)
        };
        let (time, reason) = (&f.time, &f.reason);
        assert!(reason.contains(expect), "{reason}");
        assert!(reason.contains("eccentricity ratio"), "{reason}");
        assert_eq!((f.kind.name(), f.bearing_index), ("contact", Some(0)));
        let [x, y, _, _] = f.state.expect("journal state");
        assert!((f.eccentricity_ratio.unwrap() - x.hypot(y) / 1e-3).abs() < 1e-12);
        let r = &out.response;
        assert!(*time > 0.0 && r.n_samples() > 10);
        let xs = r.series(0).unwrap();
        assert!(xs.iter().all(|x| x.abs() < ratio * 1e-3));
        assert!(xs.last().unwrap().abs() > 0.3 * ratio * 1e-3);
        assert!(out.response.final_state.time >= *r.time.last().unwrap());
    }
}

/// RK4 reference for x'' = (me (w^2 cos phi + w' sin phi) - c x' - k x) / m.
#[allow(clippy::too_many_arguments)]
fn rk4_unbalance(
    p: &SpeedProfile,
    m: f64,
    k: f64,
    c: f64,
    me: f64,
    accel_term: bool,
    t_end: f64,
    h: f64,
) -> Vec<(f64, f64)> {
    let f = |t: f64, x: f64, v: f64| {
        let (phi, w, dw) = p.eval(t);
        let dw = if accel_term { dw } else { 0.0 };
        (
            v,
            (me * (w * w * phi.cos() + dw * phi.sin()) - c * v - k * x) / m,
        )
    };
    let (mut x, mut v) = (0.0, 0.0);
    let steps = (t_end / h).round() as usize;
    let mut out = vec![(0.0, 0.0)];
    for i in 0..steps {
        let t = i as f64 * h;
        let (k1x, k1v) = f(t, x, v);
        let (k2x, k2v) = f(t + h / 2.0, x + h / 2.0 * k1x, v + h / 2.0 * k1v);
        let (k3x, k3v) = f(t + h / 2.0, x + h / 2.0 * k2x, v + h / 2.0 * k2v);
        let (k4x, k4v) = f(t + h, x + h * k3x, v + h * k3v);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        out.push((t + h, x));
    }
    out
}

#[test]
fn run_up_unbalance_includes_the_acceleration_term() {
    let (m, k, c, me) = (2.0, 800.0, 4.0, 1e-3);
    let mut asm = oscillator(m, k, c);
    asm.unbalances.push(unbalance(0, me, 0.0));
    // fast run-up through the 20 rad/s resonance: large angular acceleration
    let p = SpeedProfile::Ramp {
        start_speed: 0.0,
        end_speed: 60.0,
        start_time: 0.0,
        end_time: 0.5,
    };
    let (t_end, dt) = (0.8, 1e-4);
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(&p, t_end, dt, &InitialState::Rest);
    assert!(out.error.is_none());
    let r = &out.response;
    for (s, &t) in r.time.iter().enumerate() {
        assert_eq!(r.phi[s], p.phi(t));
        assert_eq!(r.speed[s], p.speed(t));
    }
    let exact = rk4_unbalance(&p, m, k, c, me, true, t_end, dt / 10.0);
    let without = rk4_unbalance(&p, m, k, c, me, false, t_end, dt / 10.0);
    let x = r.series(0).unwrap();
    let (mut err, mut diff, mut amp) = (0.0f64, 0.0f64, 0.0f64);
    for (s, xs) in x.iter().enumerate() {
        let (te, xe) = exact[10 * s];
        assert!((te - r.time[s]).abs() < 1e-9);
        err = err.max((xs - xe).abs());
        diff = diff.max((without[10 * s].1 - xe).abs());
        amp = amp.max(xe.abs());
    }
    eprintln!(
        "run-up: Newmark error {:e}, effect of the acceleration term {:e} (relative)",
        err / amp,
        diff / amp
    );
    assert!(err < 1e-4 * amp, "{err:e} vs amplitude {amp:e}");
    assert!(diff > 100.0 * err);
}

#[test]
fn recording_decimation_and_interrupt() {
    let asm = nonlinear_rotor();
    let opts = NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![1, 17]),
            decimation: 7,
            velocities: true,
            bearing_forces: true,
        },
        callback_every: 10,
        callback_interval: f64::INFINITY,
        ..Default::default()
    };
    let mut sim = Simulator::new(&asm, opts).unwrap();
    let mut calls = 0;
    let mut cb = |t: f64| {
        calls += 1;
        t < 0.05 - 1e-12
    };
    let out = sim.run_with_callback(
        &SpeedProfile::Constant(200.0),
        1.0,
        1e-4,
        &InitialState::Rest,
        &mut cb,
    );
    match out.error {
        Some(Error::Interrupted { time }) => assert!((time - 0.05).abs() < 1e-12),
        ref e => panic!("{e:?}"),
    }
    assert_eq!(calls, 50);
    let r = &out.response;
    assert_eq!(r.n_samples(), 500 / 7 + 1);
    assert_eq!(r.q.len(), 2 * r.n_samples());
    assert_eq!(r.v.len(), 2 * r.n_samples());
    assert_eq!(r.bearing_forces.len(), 4 * r.n_samples());
    assert!((r.time[1] - 7e-4).abs() < 1e-15);
    assert!((r.final_state.time - 0.05).abs() < 1e-12);
    assert_eq!(out.stats.steps, 500);
    // the journals carry the weight (still oscillating after 50 ms)
    let fy: f64 =
        r.bearing_forces[r.bearing_forces.len() - 3] + r.bearing_forces[r.bearing_forces.len() - 1];
    let w: f64 = -asm.gravity.iter().sum::<f64>();
    assert!(fy > 0.2 * w && fy < 3.0 * w, "{fy} vs {w}");
    // invalid options are rejected up front
    let bad = NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![99]),
            ..Default::default()
        },
        ..Default::default()
    };
    assert!(matches!(
        Simulator::new(&asm, bad),
        Err(Error::InvalidModel { .. })
    ));
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(
        &SpeedProfile::Constant(200.0),
        1.0,
        -1.0,
        &InitialState::Rest,
    );
    assert!(matches!(out.error, Some(Error::InvalidModel { ref field, .. }) if field == "dt"));
}
