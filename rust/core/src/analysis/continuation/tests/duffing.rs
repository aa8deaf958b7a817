//! A Duffing oscillator m x'' + c x' + k1 x + k3 x^3 = F cos(W t) continued in the forcing
//! frequency W: the two folds of its frequency response against first-order harmonic balance
//! (closed form), second-order convergence in the step, and the middle branch unstable.

use faer::Mat;

use crate::analysis::continuation::*;
use crate::fe::Assembled;
use crate::integrate::testutil::*;
use crate::integrate::NewmarkOptions;

const M: f64 = 2.0;
const C: f64 = 2.4;
const K1: f64 = 800.0;
const K3: f64 = 4e9;
const F: f64 = 0.02;
/// y held by a stiff linear spring (far above the forcing: no parametric whirl)
const KY: f64 = 1e7;

fn duffing() -> Assembled {
    let mut asm = assembled(
        diag(&[M, M, 1e-3, 1e-3]),
        Mat::zeros(4, 4),
        diag(&[0.0, KY, 10.0, 10.0]),
        diag(&[C, C, 0.01, 0.01]),
    );
    asm.bearings
        .push(nonlinear(0, CubicBearing::new(K1, K3, 0.0, 0.0, 1e-2)));
    asm
}

fn load(_t: f64, phi: f64, _w: f64, _dw: f64, f: &mut [f64]) {
    f[0] += F * phi.cos();
}

/// First-order harmonic balance, x = A cos(W t - theta):
/// ((k1 + 3/4 k3 A^2) - m W^2)^2 + (c W)^2 = (F / A)^2, the upper root W(A) of the resonance.
fn hb_frequency(a: f64) -> f64 {
    let k = K1 + 0.75 * K3 * a * a;
    let (qa, qb, qc) = (M * M, C * C - 2.0 * M * k, k * k - (F / a).powi(2));
    ((-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa)).sqrt()
}

/// The extremum of W(A) in [lo, hi] by golden-section search: a fold (W, A).
fn hb_fold(lo: f64, hi: f64, maximum: bool) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let f = |a: f64| {
        let w = hb_frequency(a);
        if w.is_nan() {
            f64::INFINITY
        } else if maximum {
            -w
        } else {
            w
        }
    };
    let (mut a, mut b) = (lo, hi);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let x = 0.5 * (a + b);
    (hb_frequency(x), x)
}

fn run(steps: usize) -> Continuation {
    let asm = duffing();
    let family = Family {
        base: &asm,
        parameter: Parameter::Speed,
        speed: 0.0,
        load: Some(load),
        interrupt: None,
    };
    let opts = ContinuationOptions {
        steps_per_rev: steps,
        observe: vec![(0, 1)],
        max_points: 400,
        newmark: NewmarkOptions {
            newton_rel_tol: 1e-12,
            ..Default::default()
        },
        ..Default::default()
    };
    let out = continuation(
        &family,
        Kind::Periodic,
        15.0,
        35.0,
        None,
        &opts,
        &mut |_| true,
    )
    .unwrap();
    eprintln!(
        "Duffing, {steps} steps: {} points, end: {}; special points {:?}",
        out.branches[0].points.len(),
        out.branches[0].end,
        out.special_points
            .iter()
            .map(|s| (s.kind, s.parameter, s.refined))
            .collect::<Vec<_>>()
    );
    out
}

#[test]
fn duffing_folds_against_harmonic_balance() {
    let (w_lo, a_lo) = hb_fold(1.0e-4, 2.4e-4, false);
    let (w_hi, a_hi) = hb_fold(2.6e-4, 3.6e-4, true);
    eprintln!(
        "harmonic balance folds: W = {w_lo:.6} (A = {a_lo:.3e}), W = {w_hi:.6} (A = {a_hi:.3e})"
    );
    let mut folds = vec![];
    for steps in [128, 256, 512] {
        let out = run(steps);
        let b = &out.branches[0];
        assert_eq!(b.end_reason, EndReason::RangeEnd, "{}", b.end);
        assert_eq!(b.points.last().unwrap().parameter, 35.0);
        let f: Vec<&SpecialPoint> = out
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::Fold)
            .collect();
        assert_eq!(f.len(), 2, "{:?}", out.special_points);
        assert!(f.iter().all(|s| s.refined));
        // the upper fold first along the branch (the resonance bends to the right)
        let (up, down) = (f[0], f[1]);
        assert!(up.parameter > down.parameter);
        // the points between the folds are unstable (a real multiplier > 1), the others stable
        for (i, p) in b.points.iter().enumerate() {
            let middle = i > up.point && i <= down.point;
            assert_eq!(
                p.stable, !middle,
                "point {i} at W = {}: {:?}",
                p.parameter, p.spectrum[0]
            );
            if middle {
                assert!(
                    p.spectrum[0].re > 1.0 && p.spectrum[0].im == 0.0,
                    "{:?}",
                    p.spectrum[0]
                );
            }
        }
        // refined folds: no point of the branch beyond them on their side
        let near = |s: &SpecialPoint| {
            b.points[s.point.saturating_sub(3)..(s.point + 4).min(b.points.len())]
                .iter()
                .map(|p| p.parameter)
                .collect::<Vec<_>>()
        };
        assert!(
            near(up).iter().all(|&p| p <= up.parameter * (1.0 + 1e-10)),
            "{:?} vs {}",
            near(up),
            up.parameter
        );
        assert!(
            near(down)
                .iter()
                .all(|&p| p >= down.parameter * (1.0 - 1e-10)),
            "{:?} vs {}",
            near(down),
            down.parameter
        );
        // a multiplier at +1 there
        for s in [up, down] {
            assert!(
                (s.critical.re - 1.0).abs() < 1e-4 && s.critical.im == 0.0,
                "{:?}",
                s.critical
            );
        }
        folds.push((up.parameter, down.parameter));
    }
    // second order in the step: the differences shrink by 4
    for k in [0, 1] {
        let g = |i: usize| if k == 0 { folds[i].0 } else { folds[i].1 };
        let ratio = (g(0) - g(1)) / (g(1) - g(2));
        assert!(
            (ratio - 4.0).abs() < 0.4,
            "fold {k}: {folds:?}, ratio {ratio}"
        );
    }
    // against harmonic balance: its truncation (the third harmonic, a few % of the fundamental
    // at these amplitudes) dominates the 512-step error (~1e-5)
    let (up, down) = folds[2];
    let (e_up, e_down) = ((up - w_hi) / w_hi, (down - w_lo) / w_lo);
    eprintln!("folds at 512 steps: W = {up:.6}, {down:.6}; relative to harmonic balance {e_up:.2e}, {e_down:.2e}");
    assert!(e_up.abs() < 5e-3 && e_down.abs() < 5e-3);
}
