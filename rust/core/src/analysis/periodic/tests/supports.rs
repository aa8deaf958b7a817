//! A rotor whose bearings sit on support masses (the film acts between journal and housing):
//! the forced orbit by shooting against a long transient, its multipliers against the decay of
//! the transient's sections, and the forced-orbit branch over the speed against transients.

use faer::Mat;

use crate::analysis::continuation::{continuation, BranchKind, ContinuationOptions, Family, Kind};
use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::analysis::periodic::*;
use crate::fe::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, RecordOptions, Simulator};

const STEPS: usize = 128;

/// The short-bearing rotor with each bearing on a support mass (0.8 kg, 2e6 N/m and 300 N s/m
/// to ground in x and y, its weight included): two support DOFs per bearing after the shaft's.
pub(crate) fn rotor_on_supports() -> Assembled {
    let base = short_bearing_rotor();
    let n0 = base.n_dof;
    let n = n0 + 4;
    let grow = |a: &crate::linalg::SparseMatrix| {
        let d = a.to_dense();
        Mat::from_fn(n, n, |i, j| if i < n0 && j < n0 { d[(i, j)] } else { 0.0 })
    };
    let (mut m, g, mut k, mut c) = (grow(&base.m), grow(&base.g), grow(&base.k), grow(&base.c));
    for s in n0..n {
        m[(s, s)] = 0.8;
        k[(s, s)] = 2e6;
        c[(s, s)] = 300.0;
    }
    let mut asm = assembled(m, g, k, c);
    asm.node_dof = base.node_dof.clone();
    asm.gravity[..n0].copy_from_slice(&base.gravity);
    asm.unbalances = base.unbalances.clone();
    for (i, mut b) in base.bearings.into_iter().enumerate() {
        let (sx, sy) = (n0 + 2 * i, n0 + 2 * i + 1);
        b.support = Some((sx, sy));
        asm.gravity[sy] = -9.81 * 0.8;
        asm.bearings.push(b);
    }
    asm
}

/// Sections (the state once per revolution, at shaft angle 0) of a transient of `revs`
/// revolutions at `w` from the static equilibrium, with STEPS steps per revolution.
fn sections(asm: &Assembled, w: f64, revs: usize) -> Vec<Vec<f64>> {
    let n = asm.n_dof;
    let eq = static_equilibrium(asm, w, 0.0, None, &EquilibriumOptions::default()).unwrap();
    let period = std::f64::consts::TAU / w;
    let rec = RecordOptions {
        dofs: None,
        decimation: STEPS,
        velocities: true,
        ..Default::default()
    };
    let mut sim = Simulator::new(
        asm,
        NewmarkOptions {
            record: rec,
            ..Default::default()
        },
    )
    .unwrap();
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: eq.q,
        v: vec![0.0; n],
    };
    let out = sim.run(
        &SpeedProfile::Constant(w),
        revs as f64 * period,
        period / STEPS as f64,
        &init,
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    let r = &out.response;
    (0..r.n_samples())
        .map(|k| {
            r.q[n * k..n * (k + 1)]
                .iter()
                .chain(&r.v[n * k..n * (k + 1)])
                .copied()
                .collect()
        })
        .collect()
}

fn max_dev(a: &[f64], b: &[f64], n: usize) -> f64 {
    a[..n]
        .iter()
        .zip(&b[..n])
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn forced_orbit_with_bearings_on_supports_against_a_transient() {
    let asm = rotor_on_supports();
    let n = asm.n_dof;
    let w = 300.0;
    let s = sections(&asm, w, 400);
    let last = &s[s.len() - 1];
    // the transient has settled on the 1T orbit
    assert!(
        max_dev(last, &s[s.len() - 2], n) < 1e-12,
        "{:e}",
        max_dev(last, &s[s.len() - 2], n)
    );
    let eq = static_equilibrium(&asm, w, 0.0, None, &EquilibriumOptions::default()).unwrap();
    let mut guess = eq.q.clone();
    guess.resize(2 * n, 0.0);
    let opts = ShootingOptions {
        steps_per_period: STEPS,
        ..Default::default()
    };
    let orbit = periodic_orbit(&asm, w, &Period::Forced { revolutions: 1 }, &guess, &opts).unwrap();
    let dev = max_dev(&orbit.x0, last, n);
    eprintln!(
        "bearings on supports at {w} rad/s: orbit vs transient {dev:.2e} m; multipliers {:?}",
        &orbit.floquet.multipliers[..3]
    );
    assert!(dev < 1e-11, "{dev:e}");
    // the support DOFs move: the orbit is not that of grounded bearings
    let sy = asm.bearings[0].support.unwrap().1;
    assert!(orbit.x0[sy] < -1e-6, "{}", orbit.x0[sy]);
    assert!(orbit.floquet.stable);
    // the dominant multiplier against the decay of the transient's deviation from the orbit:
    // a least-squares fit of its logarithm over sections 20..80 (the next pair, |mu| 0.80, is
    // close: 1 %)
    let ks: Vec<f64> = (20..80).map(|k| k as f64).collect();
    let ls: Vec<f64> = (20..80)
        .map(|k| max_dev(&s[k], &orbit.x0, n).ln())
        .collect();
    let (mk, ml) = (
        ks.iter().sum::<f64>() / ks.len() as f64,
        ls.iter().sum::<f64>() / ls.len() as f64,
    );
    let slope = ks
        .iter()
        .zip(&ls)
        .map(|(k, l)| (k - mk) * (l - ml))
        .sum::<f64>()
        / ks.iter().map(|k| (k - mk) * (k - mk)).sum::<f64>();
    let rate = slope.exp();
    let mu = orbit.floquet.multipliers[0].norm();
    eprintln!("decay per revolution {rate:.5} vs |mu_1| {mu:.5}");
    assert!((rate / mu - 1.0).abs() < 0.01, "{rate} {mu}");
}

#[test]
fn forced_branch_with_bearings_on_supports_against_transients() {
    let asm = rotor_on_supports();
    let n = asm.n_dof;
    let family = Family::over_speed(&asm);
    let opts = ContinuationOptions {
        observe: vec![(8, 9)],
        steps_per_rev: STEPS,
        max_points: 400,
        ..Default::default()
    };
    let (start, stop) = (250.0, 350.0);
    let out = continuation(
        &family,
        Kind::Periodic,
        start,
        stop,
        None,
        &opts,
        &mut |_| true,
    )
    .unwrap();
    let b = &out.branches[0];
    assert_eq!(b.kind, BranchKind::Forced { revolutions: 1 });
    assert!(b.end.starts_with("reached the end"), "{}", b.end);
    let last = b.points.last().unwrap();
    assert_eq!(last.parameter, stop);
    let s = sections(&asm, stop, 400);
    let dev = max_dev(&last.state, &s[s.len() - 1], n);
    eprintln!(
        "branch end at {stop} rad/s vs transient: {dev:.2e} m ({} points)",
        b.points.len()
    );
    assert!(dev < 1e-11, "{dev:e}");
}
