//! A rigid rotor on two short bearings without unbalance: the equilibrium branch over the speed,
//! its Hopf point against the linear stability threshold (bisection on the eigenvalues of the
//! independently linearized system), and the limit-cycle branch started there.

use crate::analysis::continuation::*;
use crate::analysis::equilibrium::EquilibriumOptions;
use crate::analysis::periodic::linear_stability;
use crate::analysis::periodic::tests::whirl::rigid_rotor;

fn growth(asm: &crate::fe::Assembled, w: f64) -> f64 {
    let ls = linear_stability(asm, w, None, &EquilibriumOptions::default()).unwrap();
    ls.eigenvalues[0].re
}

#[test]
fn hopf_point_equals_the_linear_threshold_and_starts_the_whirl_branch() {
    let asm = rigid_rotor();
    let (mut a, mut b) = (100.0, 900.0);
    assert!(growth(&asm, a) < 0.0 && growth(&asm, b) > 0.0);
    while b - a > 1e-11 * b {
        let mid = 0.5 * (a + b);
        if growth(&asm, mid) < 0.0 {
            a = mid;
        } else {
            b = mid;
        }
    }
    let threshold = 0.5 * (a + b);
    let ls = linear_stability(&asm, threshold, None, &EquilibriumOptions::default()).unwrap();
    let omega = ls.critical().unwrap().1.im;
    let family = Family::over_speed(&asm);
    let opts = ContinuationOptions {
        observe: vec![(0, 1)],
        max_points: 60,
        max_branches: 2,
        ..Default::default()
    };
    let out = continuation(&family, Kind::Auto, 100.0, 900.0, None, &opts, &mut |_| {
        true
    })
    .unwrap();
    for (i, b) in out.branches.iter().enumerate() {
        eprintln!(
            "branch {i} ({:?}): {} points, {}",
            b.kind,
            b.points.len(),
            b.end
        );
    }
    let hopf: Vec<&SpecialPoint> = out
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Hopf)
        .collect();
    // the cylindrical whirl mode first, then the conical one
    assert_eq!(hopf.len(), 2, "{:?}", out.special_points);
    let h = hopf[0];
    assert!(hopf[1].parameter > h.parameter && hopf[1].frequency > h.frequency);
    eprintln!("Hopf at {:.12} rad/s (threshold {threshold:.12}), omega {:.9} ({omega:.9}), {:?}, coefficient {:e}", h.parameter, h.frequency, h.criticality, h.branch_coefficient);
    assert!(h.refined && h.branch == 0);
    assert!((h.parameter - threshold).abs() < 1e-8 * threshold);
    assert!((h.frequency - omega).abs() < 1e-6 * omega);
    // the equilibrium branch: stable below, unstable above
    let eq = &out.branches[0];
    assert_eq!(eq.kind, BranchKind::Equilibrium);
    assert!(eq
        .points
        .iter()
        .all(|p| p.stable == (p.parameter < h.parameter)));
    assert!(eq.points.iter().all(|p| p.unstable
        == 2 * usize::from(p.parameter > h.parameter)
            + 2 * usize::from(p.parameter > hopf[1].parameter)));
    // the whirl branch from it
    let child = h.child.expect("a limit-cycle branch");
    let lc = &out.branches[child];
    assert_eq!(lc.kind, BranchKind::Autonomous { multiple: 1 });
    assert_eq!(lc.parent, Some(0));
    let p0 = &lc.points[0];
    assert!(
        (p0.parameter - h.parameter).abs() < 0.05 * h.parameter,
        "{}",
        p0.parameter
    );
    assert!(
        (p0.period * omega / std::f64::consts::TAU - 1.0).abs() < 0.02,
        "{}",
        p0.period
    );
    // the amplitude grows away from the Hopf point
    let amp: Vec<f64> = lc.points.iter().map(|p| p.measures[0][4]).collect();
    assert!(amp[amp.len() - 1] > 5.0 * amp[0], "{amp:?}");
    // the criticality says on which side the cycles are, and a supercritical cycle is stable
    let crit = h.criticality.expect("criticality");
    assert_eq!(
        crit == Criticality::Supercritical,
        p0.parameter > h.parameter
    );
    if crit == Criticality::Supercritical {
        assert!(p0.stable);
    }
}
