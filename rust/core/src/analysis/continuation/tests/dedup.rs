//! A special point met twice is listed once.

use super::super::{same_point, SpecialKind, SpecialPoint};
use faer::c64;

fn point(kind: SpecialKind, p: f64, state: Vec<f64>) -> SpecialPoint {
    SpecialPoint {
        kind,
        branch: 0,
        point: 3,
        parameter: p,
        period: f64::NAN,
        state,
        spectrum: vec![],
        critical: c64::new(-1.0, 0.0),
        frequency: f64::NAN,
        angle: f64::NAN,
        mode: None,
        refined: true,
        child: None,
        criticality: None,
        normal_form: f64::NAN,
        normal_form_note: String::new(),
        branch_criticality: None,
        branch_coefficient: f64::NAN,
        unstable_side: 0.0,
    }
}

#[test]
fn the_same_point_within_the_located_accuracy_and_nothing_else() {
    let a = point(
        SpecialKind::PeriodDoubling,
        346.169690607,
        vec![1e-4, -2e-4, 3e-3],
    );
    let rtol = 1e-10;
    // located twice: parameters 1e-9 apart (relative), states equal to rounding
    let b = point(
        SpecialKind::PeriodDoubling,
        346.169690607 * (1.0 + 1e-9),
        vec![1e-4, -2e-4, 3e-3 * (1.0 + 1e-12)],
    );
    assert!(same_point(&a, &b, rtol));
    // another kind, another parameter (1e-6 relative) or another state: distinct
    assert!(!same_point(
        &a,
        &point(SpecialKind::NeimarkSacker, a.parameter, a.state.clone()),
        rtol
    ));
    assert!(!same_point(
        &a,
        &point(
            SpecialKind::PeriodDoubling,
            a.parameter * (1.0 + 1e-6),
            a.state.clone()
        ),
        rtol
    ));
    assert!(!same_point(
        &a,
        &point(
            SpecialKind::PeriodDoubling,
            a.parameter,
            vec![1e-4, -2e-4, -3e-3]
        ),
        rtol
    ));
    assert!(!same_point(
        &a,
        &point(SpecialKind::PeriodDoubling, a.parameter, vec![1e-4, -2e-4]),
        rtol
    ));
}
