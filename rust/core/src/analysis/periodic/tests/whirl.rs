//! A rigid rotor on two short journal bearings above its whirl threshold: the limit cycle by
//! autonomous shooting against a long transient (period, amplitude) and its nontrivial
//! multipliers against those fitted from transients' (stroboscopic) Poincare sections.

use faer::{c64, Mat};

use crate::analysis::equilibrium::EquilibriumOptions;
use crate::analysis::periodic::*;
use crate::bearing::short::ShortBearing;
use crate::fe::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, Outcome, RecordOptions, Simulator};
use crate::reference::table1_bearing;

/// A transient of `asm` at the constant speed `w` over (t_end, dt) from (q, v) at time 0,
/// recording `dofs` (`None`: all) with their velocities every `decimation` steps; checked free
/// of errors.
fn transient(
    asm: &Assembled,
    w: f64,
    (t_end, dt): (f64, f64),
    (q, v): (Vec<f64>, Vec<f64>),
    dofs: Option<Vec<usize>>,
    decimation: usize,
) -> Outcome {
    let record = RecordOptions {
        dofs,
        decimation,
        velocities: true,
        ..Default::default()
    };
    let mut sim = Simulator::new(
        asm,
        NewmarkOptions {
            record,
            ..Default::default()
        },
    )
    .unwrap();
    let initial = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q,
        v,
    };
    let out = sim.run(&SpeedProfile::Constant(w), t_end, dt, &initial);
    assert!(out.error.is_none(), "{:?}", out.error);
    out
}

/// A rigid rotor (mass MASS, transverse inertia ID about its centre, polar IP) of length LEN with
/// a short bearing at each end; DOFs [x, y, rx, ry] at the two ends, the end translations as
/// coordinates of the rigid body (x_c = (x1 + x2) / 2, tilt (x2 - x1) / LEN), the rotations of
/// the nodes as light, stiff, damped dummies.
const MASS: f64 = 6.0;
const LEN: f64 = 0.5;
const ID: f64 = MASS * LEN * LEN / 8.0;
const IP: f64 = 0.0075;

pub(crate) fn rigid_rotor() -> Assembled {
    let n = 8;
    let mut m = Mat::<f64>::zeros(n, n);
    let mut g = Mat::<f64>::zeros(n, n);
    let (a, b) = (MASS / 4.0 + ID / (LEN * LEN), MASS / 4.0 - ID / (LEN * LEN));
    for (i, j) in [(0, 4), (1, 5)] {
        m[(i, i)] = a;
        m[(j, j)] = a;
        m[(i, j)] = b;
        m[(j, i)] = b;
    }
    // gyroscopic moments of the tilt: ry = (x2 - x1) / L, rx = -(y2 - y1) / L; G_rot = Ip [[0, 1], [-1, 0]] on (rx, ry)
    // -> G = T^T G_rot T with T the map from (x1, y1, x2, y2) to (rx, ry)
    let t_rx = [(1usize, 1.0 / LEN), (5usize, -1.0 / LEN)];
    let t_ry = [(0usize, -1.0 / LEN), (4usize, 1.0 / LEN)];
    for &(i, ti) in &t_rx {
        for &(j, tj) in &t_ry {
            g[(i, j)] += ti * IP * tj;
            g[(j, i)] -= ti * IP * tj;
        }
    }
    let mut k = Mat::<f64>::zeros(n, n);
    let mut c = Mat::<f64>::zeros(n, n);
    for d in [2, 3, 6, 7] {
        m[(d, d)] = 1e-3;
        k[(d, d)] = 1e3;
        c[(d, d)] = 1.0;
    }
    let mut asm = assembled(m, g, k, c);
    // the paper's Table 1 bearings
    for node in [0, 1] {
        let law = ShortBearing::new(&table1_bearing(node)).unwrap();
        asm.bearings.push(nonlinear(node, law));
    }
    // weight: M times the gravity field on the y translations
    for i in [1, 5] {
        asm.gravity[i] = -9.81 * (asm.m[(1, i)] + asm.m[(5, i)]);
    }
    asm
}

/// Upward crossings of y = 0 in samples (t, y, vy) by cubic Hermite interpolation: (time,
/// fraction, sample index).
fn crossings(t: &[f64], y: &[f64], vy: &[f64]) -> Vec<(f64, f64, usize)> {
    let mut out = vec![];
    for k in 0..t.len() - 1 {
        if y[k] < 0.0 && y[k + 1] >= 0.0 {
            let h = t[k + 1] - t[k];
            let f =
                |s: f64| crate::analysis::section::hermite(s, h, y[k], vy[k], y[k + 1], vy[k + 1]);
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if f(mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let s = 0.5 * (lo + hi);
            out.push((t[k] + s * h, s, k));
        }
    }
    out
}

#[test]
fn whirl_limit_cycle_against_a_long_transient() {
    let asm = rigid_rotor();
    let w = 600.0;
    let ls = linear_stability(&asm, w, None, &EquilibriumOptions::default()).unwrap();
    assert!(
        !ls.stable(),
        "the equilibrium must be unstable at {w} rad/s"
    );
    // transient from the equilibrium pushed sideways, recorded at every step
    let dt = std::f64::consts::TAU / w / 128.0;
    let mut v = vec![0.0; 8];
    v[0] = 1e-3;
    v[4] = 1e-3;
    let out = transient(&asm, w, (1.6, dt), (ls.equilibrium.q.clone(), v), None, 1);
    let r = &out.response;
    let ns = r.n_samples();
    let col = |j: usize, src: &[f64]| -> Vec<f64> { (0..ns).map(|k| src[8 * k + j]).collect() };
    let (x1, y1, vy1) = (col(0, &r.q), col(1, &r.q), col(1, &r.v));
    let cr = crossings(&r.time, &y1, &vy1);
    // the crossing times carry the interpolation's O(h^4) jitter (~1e-7): average 20 periods
    let last: Vec<f64> = cr[cr.len() - 21..]
        .windows(2)
        .map(|p| p[1].0 - p[0].0)
        .collect();
    let t_tr = last.iter().sum::<f64>() / last.len() as f64;
    let spread = last.iter().fold(0.0f64, |m, p| m.max((p - t_tr).abs()));
    assert!(
        spread < 1e-6 * t_tr,
        "the transient has not settled: {last:?}"
    );
    // the amplitude: the largest x1 over the last periods (parabola through the top samples; the
    // maximum is near the crossings)
    let k_end = cr.last().unwrap().2;
    let k_start = cr[cr.len() - 3].2;
    let max_of = |t: &[f64], y: &[f64]| {
        crate::analysis::section::local_maxima(t, y)
            .iter()
            .map(|p| p.1)
            .fold(f64::MIN, f64::max)
    };
    let amp_tr = max_of(&r.time[k_start..k_end], &x1[k_start..k_end]);

    // shooting from the transient's state just after its last crossing, with the plane y1 = 0
    let steps = (t_tr / dt).round() as usize;
    let k = k_end + 1;
    let (base_q, base_v) = (
        r.q[8 * k..8 * k + 8].to_vec(),
        r.v[8 * k..8 * k + 8].to_vec(),
    );
    let guess: Vec<f64> = base_q.iter().chain(&base_v).copied().collect();
    let opts = ShootingOptions {
        steps_per_period: steps,
        ..Default::default()
    };
    let period = Period::Autonomous {
        guess: t_tr,
        phase: PhaseCondition::Plane {
            index: 1,
            value: 0.0,
        },
    };
    let orbit = periodic_orbit(&asm, w, &period, &guess, &opts).unwrap();
    eprintln!(
        "whirl at {w} rad/s: transient period {t_tr:.9e} s, shooting {:.9e} s ({} steps, {} updates, {} monodromies); trivial multiplier {:?}",
        orbit.period, steps, orbit.iterations, orbit.monodromies, orbit.floquet.trivial
    );
    let rel = (orbit.period - t_tr).abs() / t_tr;
    assert!(rel < 1e-5, "period: {rel:e}");
    // two periods of the orbit, so that its maximum is inside
    let tr = orbit.trajectory(&asm, &opts.newmark).unwrap();
    let (mut t2, mut x2) = (tr.time.clone(), tr.series(0));
    t2.extend(tr.time[1..].iter().map(|t| t + orbit.period));
    x2.extend(tr.series(0)[1..].iter());
    let amp = max_of(&t2, &x2);
    eprintln!("whirl amplitude (max x1): transient {amp_tr:.9e} m, shooting {amp:.9e} m");
    assert!(
        (amp - amp_tr).abs() < 1e-5 * amp_tr,
        "{amp:e} vs {amp_tr:e}"
    );
    let triv = orbit.floquet.trivial.unwrap();
    assert!((triv.re - 1.0).hypot(triv.im) < 1e-6, "{triv:?}");
    assert!(orbit.floquet.stable, "{:?}", orbit.floquet);

    // The nontrivial multipliers from transients' sections: the long transient's end state (on
    // the cycle, found without shooting) and the same state kicked in turn along x, y, vx and vy
    // of both journals, in phase (cylindrical) and in opposition (conical), by 1e-6 of the
    // amplitude; all integrated with the orbit's step T / N and sampled every N steps
    // (stroboscopic sections: exact samples, no interpolation). The kicked runs' deviations from
    // the unkicked one evolve linearly, d_{k+1} = B d_k on (x, y, vx, vy) of both journals: B by
    // least squares over the eight runs; its eigenvalues are the trivial multiplier (~1) and the
    // others.
    let h = orbit.period / steps as f64;
    let run_from = |kick: [f64; 4], sign: f64| -> Vec<[f64; 8]> {
        let (mut q, mut v) = (base_q.clone(), base_v.clone());
        for (node, s) in [(0, 1.0), (4, sign)] {
            q[node] += s * kick[0] * amp;
            q[node + 1] += s * kick[1] * amp;
            v[node] += s * kick[2] * amp * w;
            v[node + 1] += s * kick[3] * amp * w;
        }
        let dofs = Some(vec![0, 1, 4, 5]);
        let out = transient(&asm, w, (30.0 * orbit.period, h), (q, v), dofs, steps);
        let r = &out.response;
        let (a, vv) = (amp, amp * w);
        (0..r.n_samples())
            .map(|k| {
                std::array::from_fn(|i| {
                    if i < 4 {
                        r.q[4 * k + i] / a
                    } else {
                        r.v[4 * k + i - 4] / vv
                    }
                })
            })
            .collect()
    };
    let reference = run_from([0.0; 4], 1.0);
    let mut pairs: Vec<([f64; 8], [f64; 8])> = vec![];
    for sign in [1.0, -1.0] {
        for j in 0..4 {
            let mut kick = [0.0; 4];
            kick[j] = 1e-6;
            let sec = run_from(kick, sign);
            let d: Vec<[f64; 8]> = sec
                .iter()
                .zip(&reference)
                .map(|(p, q)| std::array::from_fn(|i| p[i] - q[i]))
                .collect();
            pairs.extend(d.windows(2).map(|p| (p[0], p[1])));
        }
    }
    let design = Mat::from_fn(pairs.len(), 8, |row, j| pairs[row].0[j]);
    let qr = design.qr();
    let mut b = Mat::<f64>::zeros(8, 8);
    for comp in 0..8 {
        let rhs = Mat::from_fn(pairs.len(), 1, |row, _| pairs[row].1[comp]);
        let sol = faer::linalg::solvers::SolveLstsq::solve_lstsq(&qr, &rhs);
        for j in 0..8 {
            b[(comp, j)] = sol[(j, 0)];
        }
    }
    let mut fitted: Vec<c64> = b.eigenvalues().unwrap();
    fitted.sort_by(|p, q| q.norm().total_cmp(&p.norm()));
    assert!(
        (fitted[0].re - 1.0).abs() < 1e-4 && fitted[0].im == 0.0,
        "{fitted:?}"
    );
    let shot = &orbit.floquet.multipliers[..3];
    let err = shot
        .iter()
        .zip(&fitted[1..])
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "whirl multipliers: shooting {shot:?}, fitted from {} section pairs {:?}: {err:e}",
        pairs.len(),
        &fitted[1..]
    );
    assert!(err < 1e-4, "{shot:?} vs {fitted:?}");
    // the others are far smaller, in both
    assert!(orbit.floquet.multipliers[3].norm() < 1e-3 && fitted[4].norm() < 1e-3);
}
