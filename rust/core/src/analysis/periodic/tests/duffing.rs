//! A Duffing oscillator m x'' + c x' + k1 x + k3 x^3 = F cos(W t): the shooting orbit against a
//! multi-harmonic balance of the continuous equation (agreement to the Newmark error, second
//! order in the step), and its multipliers against those fitted from a transient's sections.

use faer::{c64, Mat};

use crate::analysis::periodic::*;
use crate::fe::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, RecordOptions, Simulator};

const M: f64 = 2.0;
const C: f64 = 2.4;
const K1: f64 = 800.0;
const K3: f64 = 4e9;
const F: f64 = 0.2;
const W: f64 = 15.0;

/// One node: x, y on the cubic law (isotropic, so y stays 0), rotations light and damped; the
/// forcing F cos(phi) on x, with phi = W t.
fn duffing() -> Assembled {
    let mut asm = assembled(
        diag(&[M, M, 1e-3, 1e-3]),
        Mat::zeros(4, 4),
        diag(&[0.0, 0.0, 10.0, 10.0]),
        diag(&[C, C, 0.01, 0.01]),
    );
    asm.bearings
        .push(nonlinear(0, CubicBearing::new(K1, K3, 0.0, 0.0, 1e-2)));
    asm
}

fn simulator_opts() -> NewmarkOptions {
    NewmarkOptions {
        newton_rel_tol: 1e-12,
        ..Default::default()
    }
}

/// The forced orbit with the forcing wired in as an external load.
fn orbit(steps: usize) -> (PeriodicOrbit, Assembled) {
    let asm = duffing();
    // the guess: the linear response
    let mut guess = vec![0.0; 8];
    guess[0] = F / (K1 - M * W * W);
    let opts = ShootingOptions::default();
    let mut map = PeriodMap::new(&asm, W, steps, simulator_opts())
        .unwrap()
        .with_external_load(load);
    let orbit = shoot(&mut map, &Period::Forced { revolutions: 1 }, &guess, &opts).unwrap();
    eprintln!(
        "Duffing, {steps} steps: {} Newton updates, {} monodromies, {} trajectories",
        orbit.iterations, orbit.monodromies, orbit.trajectories
    );
    drop(map);
    (orbit, asm)
}

fn load(_t: f64, phi: f64, _w: f64, _dw: f64, f: &mut [f64]) {
    f[0] += F * phi.cos();
}

/// Harmonic balance of the continuous Duffing equation with `nh` harmonics (alternating
/// frequency-time, 8 nh collocation points, Newton with a difference Jacobian): the
/// coefficients [a0, a1, b1, ..., a_nh, b_nh] of x(t) = a0 + sum a_j cos(j W t) + b_j sin(j W t).
fn harmonic_balance(nh: usize) -> Vec<f64> {
    let np = 8 * nh;
    let nc = 2 * nh + 1;
    let t: Vec<f64> = (0..np)
        .map(|p| std::f64::consts::TAU / W * p as f64 / np as f64)
        .collect();
    let residual = |c: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; nc];
        for &tp in &t {
            let (mut x, mut xd, mut xdd) = (c[0], 0.0, 0.0);
            for j in 1..=nh {
                let (s, co) = (j as f64 * W * tp).sin_cos();
                let jw = j as f64 * W;
                let (a, b) = (c[2 * j - 1], c[2 * j]);
                x += a * co + b * s;
                xd += jw * (-a * s + b * co);
                xdd += -jw * jw * (a * co + b * s);
            }
            let r = M * xdd + C * xd + K1 * x + K3 * x * x * x - F * (W * tp).cos();
            out[0] += r / np as f64;
            for j in 1..=nh {
                let (s, co) = (j as f64 * W * tp).sin_cos();
                out[2 * j - 1] += 2.0 * r * co / np as f64;
                out[2 * j] += 2.0 * r * s / np as f64;
            }
        }
        out
    };
    let mut c = vec![0.0; nc];
    c[1] = F / (K1 - M * W * W);
    for _ in 0..50 {
        let r0 = residual(&c);
        let norm = r0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if norm < 1e-15 {
            break;
        }
        let h = 1e-9;
        let jac = Mat::from_fn(nc, nc, |i, j| {
            let mut cp = c.clone();
            cp[j] += h;
            (residual(&cp)[i] - r0[i]) / h
        });
        let d = faer::linalg::solvers::Solve::solve(
            &jac.partial_piv_lu(),
            &Mat::from_fn(nc, 1, |i, _| -r0[i]),
        );
        for i in 0..nc {
            c[i] += d[(i, 0)];
        }
    }
    c
}

/// (a1, b1) of the sampled orbit x_n (n = 0..N-1) by the discrete Fourier sum.
fn fundamental(orbit: &PeriodicOrbit, asm: &Assembled) -> (f64, f64) {
    let tr = trajectory_with_load(orbit, asm);
    let nn = orbit.steps;
    let (mut a, mut b) = (0.0, 0.0);
    for k in 0..nn {
        let (s, c) = (W * tr.time[k]).sin_cos();
        a += 2.0 * tr.state(k)[0] * c / nn as f64;
        b += 2.0 * tr.state(k)[0] * s / nn as f64;
    }
    (a, b)
}

fn trajectory_with_load(orbit: &PeriodicOrbit, asm: &Assembled) -> Trajectory {
    let mut map = PeriodMap::new(asm, W, orbit.steps, simulator_opts())
        .unwrap()
        .with_external_load(load);
    map.trajectory(&orbit.x0, orbit.period).unwrap()
}

#[test]
fn duffing_orbit_against_harmonic_balance() {
    let hb = harmonic_balance(15);
    // nonlinear: the cubic force is ~half the linear one at the amplitude, the third harmonic is
    // 3.5 % of the fundamental
    let amp = hb[1].hypot(hb[2]);
    assert!(K3 * amp * amp > 0.4 * K1, "{amp:e}");
    assert!(hb[5].hypot(hb[6]) > 0.03 * amp);
    let mut errs = vec![];
    for steps in [64, 128, 256] {
        let (o, asm) = orbit(steps);
        let (a, b) = fundamental(&o, &asm);
        errs.push((a - hb[1]).hypot(b - hb[2]) / amp);
    }
    eprintln!(
        "Duffing: fundamental vs harmonic balance, relative errors {errs:?} (64, 128, 256 steps)"
    );
    // the Newmark error: ~ (W h)^2 / 12 relative, second order
    let wh = std::f64::consts::TAU / 256.0;
    assert!(errs[2] < wh * wh, "{errs:?}");
    for p in errs.windows(2) {
        assert!((p[0] / p[1] - 4.0).abs() < 0.3, "{errs:?}");
    }
}

/// The eigenvalues of a real 2 x 2 matrix.
fn eig2(a: [[f64; 2]; 2]) -> [c64; 2] {
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        [
            c64::new(0.5 * tr + disc.sqrt(), 0.0),
            c64::new(0.5 * tr - disc.sqrt(), 0.0),
        ]
    } else {
        [
            c64::new(0.5 * tr, (-disc).sqrt()),
            c64::new(0.5 * tr, -(-disc).sqrt()),
        ]
    }
}

#[test]
fn duffing_multipliers_against_a_transient() {
    let steps = 128;
    let (o, asm) = orbit(steps);
    assert!(o.floquet.stable);
    // the (x, vx) block of the monodromy: the x motion is decoupled from y and the rotations
    let n = 4;
    let mono = &o.monodromy;
    let block = eig2([[mono[(0, 0)], mono[(0, n)]], [mono[(n, 0)], mono[(n, n)]]]);
    for z in block {
        assert!(
            o.floquet.multipliers.iter().any(|m| (m - z).norm() < 1e-12),
            "{z:?} not among {:?}",
            o.floquet.multipliers
        );
    }
    // a transient from a perturbed orbit point, sampled once per period (dt = T / N)
    let mut q = o.x0[..4].to_vec();
    let mut v = o.x0[4..].to_vec();
    q[0] *= 1.0 + 1e-4;
    v[0] += 1e-4 * W * o.x0[0].abs();
    let opts = NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![0]),
            decimation: steps,
            velocities: true,
            ..Default::default()
        },
        ..simulator_opts()
    };
    let mut sim = Simulator::new(&asm, opts).unwrap().with_external_load(load);
    let periods = 40;
    let out = sim.run(
        &SpeedProfile::Constant(W),
        periods as f64 * o.period,
        o.period / steps as f64,
        &InitialState::Given {
            time: 0.0,
            phi: 0.0,
            q,
            v,
        },
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    let r = &out.response;
    assert_eq!(r.n_samples(), periods + 1);
    // fit s_{k+1} = A s_k + b by least squares on the sections (no knowledge of the orbit)
    let s: Vec<[f64; 2]> = (0..=periods).map(|k| [r.q[k], r.v[k] / W]).collect();
    let rows = periods;
    let design = Mat::from_fn(rows, 3, |k, j| if j < 2 { s[k][j] } else { 1.0 });
    let mut a = [[0.0; 2]; 2];
    for comp in 0..2 {
        let rhs = Mat::from_fn(rows, 1, |k, _| s[k + 1][comp]);
        let qr = design.qr();
        let sol = faer::linalg::solvers::SolveLstsq::solve_lstsq(&qr, &rhs);
        a[comp] = [sol[(0, 0)], sol[(1, 0)]];
    }
    // back to (x, vx) units: s = (x, vx / W)
    let a_phys = [[a[0][0], a[0][1] / W], [a[1][0] * W, a[1][1]]];
    let mut fitted = eig2(a_phys);
    let mut block = block;
    let key = |z: &c64| z.im;
    fitted.sort_by(|p, q| key(p).total_cmp(&key(q)));
    block.sort_by(|p, q| key(p).total_cmp(&key(q)));
    let err = fitted
        .iter()
        .zip(&block)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    eprintln!("Duffing multipliers: shooting {block:?}, fitted from the transient {fitted:?}, difference {err:e}");
    assert!(err < 1e-4 * block[0].norm(), "{err:e}");
}
