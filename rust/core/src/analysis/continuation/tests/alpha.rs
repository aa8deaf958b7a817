//! Continuation on the generalized-alpha map (rho_inf = 0.9) against the average-acceleration
//! one (rho_inf = 1) on the rigid rotor on two short bearings: both schemes are second-order
//! accurate, so the discrete bifurcation points and orbits of both converge to those of the
//! differential equations, and their differences shrink as h^2 when the step is halved.

use crate::analysis::continuation::*;
use crate::analysis::periodic::tests::whirl::rigid_rotor;
use crate::integrate::testutil::unbalance;
use crate::integrate::NewmarkOptions;

fn options(rho_inf: f64, steps: usize, max_points: usize) -> ContinuationOptions {
    ContinuationOptions {
        observe: vec![(0, 1)],
        max_points,
        max_branches: 2,
        steps_per_rev: steps,
        newmark: NewmarkOptions {
            rho_inf,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// The whirl cycle at the end of the range: (period s, amplitude m).
fn whirl_at_end(rho_inf: f64, steps: usize, stop: f64) -> (f64, f64) {
    let asm = rigid_rotor();
    let family = Family::over_speed(&asm);
    let out = continuation(
        &family,
        Kind::Auto,
        100.0,
        stop,
        None,
        &options(rho_inf, steps, 120),
        &mut |_| true,
    )
    .unwrap();
    let h = out
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Hopf)
        .expect("a Hopf point");
    let lc = &out.branches[h.child.expect("a whirl branch")];
    assert!(
        lc.end.starts_with("reached the end"),
        "rho_inf {rho_inf}, {steps} steps: {}",
        lc.end
    );
    let last = lc.points.last().unwrap();
    assert_eq!(last.parameter, stop);
    assert!(last.stable);
    (last.period, last.measures[0][4])
}

/// Errors at N, 2N, 4N, ... steps of a second-order scheme: each about 4 times the next.
fn shrink_as_h2(name: &str, e: &[f64]) {
    for w in e.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.0..5.5).contains(&ratio), "{name}: {e:?}");
    }
}

/// A sequence at N, 2N, 4N, ... steps of a second-order scheme: its differences shrink as h^2.
fn second_order(name: &str, x: &[f64]) {
    let d: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    shrink_as_h2(name, &d);
}

/// Richardson's extrapolation of a second-order sequence from its last two values.
fn richardson(x: &[f64]) -> f64 {
    let k = x.len();
    x[k - 1] + (x[k - 1] - x[k - 2]) / 3.0
}

#[test]
fn whirl_cycle_of_generalized_alpha_converges_to_average_acceleration() {
    let stop = 600.0;
    let steps = [32, 64, 128];
    let (mut t1, mut a1, mut t9, mut a9) = (vec![], vec![], vec![], vec![]);
    for n in steps {
        let (t, a) = whirl_at_end(1.0, n, stop);
        t1.push(t);
        a1.push(a);
        let (t, a) = whirl_at_end(0.9, n, stop);
        t9.push(t);
        a9.push(a);
        eprintln!(
            "{n} steps: period {:.12e} / {t:.12e}, amplitude {:.9e} / {a:.9e}",
            t1.last().unwrap(),
            a1.last().unwrap()
        );
    }
    // the period: the two schemes' difference is their leading error terms' difference, O(h^2)
    let diff: Vec<f64> = t9.iter().zip(&t1).map(|(a, b)| a / b - 1.0).collect();
    shrink_as_h2("period difference", &diff);
    assert!(diff[2].abs() < 2e-6, "{diff:?}");
    // the amplitude (the largest distance of the journal from the orbit's mean, over the
    // samples): each scheme converges as h^2, to the same limit
    second_order("amplitude, rho_inf 1", &a1);
    second_order("amplitude, rho_inf 0.9", &a9);
    let (l1, l9) = (richardson(&a1), richardson(&a9));
    assert!((l9 / l1 - 1.0).abs() < 1e-5, "{l1} {l9}");
    let (p1, p9) = (richardson(&t1), richardson(&t9));
    assert!((p9 / p1 - 1.0).abs() < 1e-7, "{p1} {p9}");
}

/// The Neimark-Sacker point (the discrete map's Hopf point) of the forced orbit of a slightly
/// unbalanced rotor.
fn neimark_sacker(rho_inf: f64, steps: usize) -> f64 {
    let mut asm = rigid_rotor();
    asm.unbalances.push(unbalance(0, 2e-6, 0.0));
    asm.unbalances.push(unbalance(1, 2e-6, 0.0));
    let family = Family::over_speed(&asm);
    let opts = ContinuationOptions {
        switch: false,
        ..options(rho_inf, steps, 80)
    };
    let out = continuation(&family, Kind::Auto, 200.0, 900.0, None, &opts, &mut |_| {
        true
    })
    .unwrap();
    let ns: Vec<&SpecialPoint> = out
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::NeimarkSacker)
        .collect();
    assert!(!ns.is_empty() && ns[0].refined, "{:?}", out.special_points);
    ns[0].parameter
}

#[test]
fn neimark_sacker_point_of_generalized_alpha_converges_to_average_acceleration() {
    let mut diffs = vec![];
    for steps in [32, 64, 128] {
        let (p1, p9) = (neimark_sacker(1.0, steps), neimark_sacker(0.9, steps));
        eprintln!("{steps} steps: NS at {p1:.10} / {p9:.10} rad/s");
        diffs.push(p9 / p1 - 1.0);
    }
    shrink_as_h2("Neimark-Sacker point difference", &diffs);
}
