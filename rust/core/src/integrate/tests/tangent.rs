//! The stepper's tangent against independent references: the trapezoidal amplification matrix
//! of a linear rotor built from M, C, G, K, and central differences of the map for a rotor on
//! short journal bearings (state columns, halved steps, speed and time-scale derivatives).

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::fe::assemble::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run::stepper_for;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, Parameter, Refactorization, Stepper};

/// The first-order matrix A_c = [[0, I], [-M^-1 K, -M^-1 (w G + C)]] of the linear part plus
/// linear bearing laws given as (dof_x, dof_y, [[kxx, kxy], [kyx, kyy]], [[cxx, ...]]) with
/// F = -k q - c v.
/// A linear bearing: (dof_x, dof_y, stiffness, damping).
type LinearLaw = (usize, usize, [[f64; 2]; 2], [[f64; 2]; 2]);

fn first_order(asm: &Assembled, w: f64, extra: &[LinearLaw]) -> Mat<f64> {
    let n = asm.n_dof;
    let mut k = asm.k.to_dense();
    let mut d = Mat::from_fn(n, n, |i, j| w * asm.g[(i, j)] + asm.c[(i, j)]);
    for (dx, dy, kb, cb) in extra {
        let dofs = [*dx, *dy];
        for r in 0..2 {
            for c in 0..2 {
                k[(dofs[r], dofs[c])] += kb[r][c];
                d[(dofs[r], dofs[c])] += cb[r][c];
            }
        }
    }
    let lu = asm.m.to_dense().partial_piv_lu();
    let mk = lu.solve(&k);
    let md = lu.solve(&d);
    Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(i == j - n),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -md[(i - n, j - n)],
    })
}

/// The trapezoidal rule's amplification matrix (I - h/2 A)^-1 (I + h/2 A): Newmark's average
/// acceleration on (q, v) with the acceleration from the equation of motion.
fn trapezoidal(a: &Mat<f64>, h: f64) -> Mat<f64> {
    let m = a.nrows();
    let lhs = Mat::from_fn(m, m, |i, j| f64::from(i == j) - 0.5 * h * a[(i, j)]);
    let rhs = Mat::from_fn(m, m, |i, j| f64::from(i == j) + 0.5 * h * a[(i, j)]);
    lhs.partial_piv_lu().solve(&rhs)
}

fn max_rel(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    let mut err = 0.0f64;
    let mut scale = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            err = err.max((a[(i, j)] - b[(i, j)]).abs());
            scale = scale.max(b[(i, j)].abs());
        }
    }
    err / scale
}

#[test]
fn linear_rotor_tangent_is_the_trapezoidal_amplification_matrix() {
    // two bearings (the fixed-size kernels) and five (the general ones)
    for nodes in [vec![1, 3], vec![0, 1, 2, 3, 4]] {
        linear_rotor_case(&nodes);
    }
}

fn linear_rotor_case(nodes: &[usize]) {
    // gyroscopic shaft on linear supports plus two bearings given as (linear) nonlinear laws, so
    // that the bearing correction of the tangent is exercised exactly
    let mut asm = shaft(4, 0.2, 0.03, 1, (5.0, 0.02, 0.04), (2e6, 300.0));
    asm.c = crate::linalg::SparseMatrix::lin_comb(1.0, &asm.c, 2e-5, &asm.k);
    let (k1, kc, cd) = (3e6, 8e5, 400.0);
    for &node in nodes {
        asm.bearings
            .push(nonlinear(node, CubicBearing::new(k1, 0.0, kc, cd, 1e-3)));
    }
    asm.unbalances.push(unbalance(2, 1e-4, 0.0));
    let extra: Vec<_> = asm
        .bearings
        .iter()
        .map(|b| {
            (
                b.dof_x,
                b.dof_y,
                [[k1, kc], [-kc, k1]],
                [[cd, 0.0], [0.0, cd]],
            )
        })
        .collect();
    let w = 900.0;
    let h = 2.0 * std::f64::consts::PI / w / 64.0;
    let amp = trapezoidal(&first_order(&asm, w, &extra), h);
    let mut st = Stepper::new(&asm, NewmarkOptions::default()).unwrap();
    let n = asm.n_dof;
    let q0: Vec<f64> = (0..n).map(|i| 1e-5 * (0.3 * i as f64).sin()).collect();
    let v0: Vec<f64> = (0..n).map(|i| 1e-3 * (0.7 * i as f64).cos()).collect();
    st.start(
        &SpeedProfile::Constant(w),
        &InitialState::Given {
            time: 0.1,
            phi: 0.2,
            q: q0,
            v: v0,
        },
        h,
    )
    .unwrap();
    let mut batch = st.identity_batch(&[]).unwrap();
    st.step().unwrap();
    st.apply_tangent(&mut batch).unwrap();
    let err = max_rel(batch.state_columns(), amp.as_ref());
    eprintln!(
        "{} bearings: one-step tangent vs trapezoidal amplification: {err:e}",
        nodes.len()
    );
    assert!(err < 1e-11, "{err:e}");
    // the monodromy over a forcing period is the product: amp^64
    for _ in 1..64 {
        st.step().unwrap();
        st.apply_tangent(&mut batch).unwrap();
    }
    let mut pow = amp.clone();
    for _ in 1..64 {
        pow = &pow * &amp;
    }
    let err = max_rel(batch.state_columns(), pow.as_ref());
    eprintln!(
        "{} bearings: 64-step monodromy vs amplification^64: {err:e}",
        nodes.len()
    );
    assert!(err < 1e-10, "{err:e}");
}

/// The map over `steps` steps of size h from (t, phi, x) at speed w.
#[allow(clippy::too_many_arguments)]
fn map(
    asm: &Assembled,
    opts: &NewmarkOptions,
    w: f64,
    t: f64,
    phi: f64,
    x: &[f64],
    h: f64,
    steps: usize,
) -> Vec<f64> {
    let opts = NewmarkOptions {
        refactorization: Refactorization::EveryChange,
        ..opts.clone()
    };
    let mut st = stepper_for(asm, opts).unwrap();
    st.start(&SpeedProfile::Constant(w), &InitialState::Rest, h)
        .unwrap();
    st.set_map_state(t, phi, x).unwrap();
    for _ in 0..steps {
        st.step().unwrap();
    }
    st.map_state()
}

/// A generic state of the short-bearing rotor: 40 steps from its static equilibrium pushed with
/// a velocity.
fn generic_state(asm: &Assembled, opts: &NewmarkOptions, w: f64, h: f64) -> (f64, f64, Vec<f64>) {
    let n = asm.n_dof;
    let eq = static_equilibrium(asm, w, 0.0, None, &EquilibriumOptions::default()).unwrap();
    let v: Vec<f64> = (0..n)
        .map(|i| 2e-3 * ((1.0 + i as f64) * 0.9).sin())
        .collect();
    let mut st = stepper_for(asm, opts.clone()).unwrap();
    st.start(
        &SpeedProfile::Constant(w),
        &InitialState::Given {
            time: 0.0,
            phi: 0.0,
            q: eq.q,
            v,
        },
        h,
    )
    .unwrap();
    for _ in 0..40 {
        st.step().unwrap();
    }
    (st.time(), st.phi(), st.map_state())
}

/// Columnwise error of the tangent against central differences of the map, rows scaled by the
/// clearance (positions) and clearance x speed (velocities).
fn check_columns(
    asm: &Assembled,
    opts: &NewmarkOptions,
    w: f64,
    h: f64,
    steps: usize,
) -> (f64, usize) {
    let (t, phi, x) = generic_state(
        asm,
        &NewmarkOptions {
            max_iter: 20,
            ..opts.clone()
        },
        w,
        h,
    );
    let n = asm.n_dof;
    let c = 1e-4;
    let scale: Vec<f64> = (0..x.len())
        .map(|i| {
            if i < n {
                c
            } else if i < 2 * n {
                c * w
            } else {
                c * w * w
            }
        })
        .collect();
    let mut st = stepper_for(asm, opts.clone()).unwrap();
    st.start(&SpeedProfile::Constant(w), &InitialState::Rest, h)
        .unwrap();
    st.set_map_state(t, phi, &x).unwrap();
    let mut batch = st
        .identity_batch(&[Parameter::Speed, Parameter::TimeScale])
        .unwrap();
    let mut substeps = 0;
    for _ in 0..steps {
        substeps += st.step().unwrap().substeps;
        st.apply_tangent(&mut batch).unwrap();
    }
    let cols = batch.columns();
    let mut worst = 0.0f64;
    // Richardson-extrapolated central differences (relative steps 2e-4 and 1e-4: the map is smooth
    // to ~1e-12 of the clearance, its Newton tolerance)
    let diff = |j: usize, e: f64| -> (Vec<f64>, Vec<f64>, f64) {
        if j < x.len() {
            let d = e * scale[j];
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += d;
            xm[j] -= d;
            (
                map(asm, opts, w, t, phi, &xp, h, steps),
                map(asm, opts, w, t, phi, &xm, h, steps),
                2.0 * e,
            )
        } else if j == x.len() {
            (
                map(asm, opts, w * (1.0 + e), t, phi, &x, h, steps),
                map(asm, opts, w * (1.0 - e), t, phi, &x, h, steps),
                2.0 * e,
            )
        } else {
            (
                map(asm, opts, w, t, phi, &x, h * (1.0 + e), steps),
                map(asm, opts, w, t, phi, &x, h * (1.0 - e), steps),
                2.0 * e,
            )
        }
    };
    for j in 0..x.len() + 2 {
        // derivative in scaled units: (d x_i / scale_i) / (d p / p_scale)
        let cd = |e: f64| -> Vec<f64> {
            let (p, m, width) = diff(j, e);
            (0..x.len())
                .map(|i| (p[i] - m[i]) / scale[i] / width)
                .collect()
        };
        // the map is nearly linear in the algorithmic acceleration (it enters through beta h^2):
        // larger steps there keep the differences above the noise
        let e = if j >= 2 * n && j < x.len() {
            1e-2
        } else {
            1e-4
        };
        let (d1, d2) = (cd(2.0 * e), cd(e));
        let fd: Vec<f64> = d1
            .iter()
            .zip(&d2)
            .map(|(a, b)| (4.0 * b - a) / 3.0)
            .collect();
        let col_scale = if j < x.len() {
            1.0 / scale[j]
        } else if j == x.len() {
            1.0 / w
        } else {
            1.0
        };
        let got: Vec<f64> = (0..x.len())
            .map(|i| cols[(i, j)] / scale[i] / col_scale)
            .collect();
        let norm = fd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let err = fd
            .iter()
            .zip(&got)
            .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
        if norm > 1e-6 {
            worst = worst.max(err / norm);
        }
        // columns are O(1) in these units; the floor is the differences' noise (the map is smooth
        // to ~1e-12 of the clearance) on weak columns
        assert!(
            err <= 1e-6 * norm + 2e-7,
            "column {j}: error {err:e}, column norm {norm:e}"
        );
    }
    (worst, substeps)
}

#[test]
fn short_bearing_rotor_tangent_matches_central_differences() {
    let asm = short_bearing_rotor();
    let w = 300.0;
    let h = 2.0 * std::f64::consts::PI / w / 128.0;
    let opts = NewmarkOptions::default();
    for steps in [1, 8] {
        let (worst, _) = check_columns(&asm, &opts, w, h, steps);
        eprintln!("short-bearing rotor, {steps} steps: worst relative column error {worst:e}");
    }
}

#[test]
fn tangent_of_a_halved_step_is_the_product_of_its_substeps() {
    // three Newton iterations are not enough at 64 steps per revolution from this state: the
    // step is halved; its tangent equals the product of the tangents of the same substeps taken
    // one by one (with enough iterations not to halve them)
    let asm = short_bearing_rotor();
    let w = 300.0;
    let h = 2.0 * std::f64::consts::PI / w / 64.0;
    let (t, phi, x) = generic_state(&asm, &NewmarkOptions::default(), w, h);
    let run = |opts: NewmarkOptions, ends: Option<&[(f64, f64)]>| {
        let mut st = stepper_for(&asm, opts).unwrap();
        st.start(&SpeedProfile::Constant(w), &InitialState::Rest, h)
            .unwrap();
        st.set_map_state(t, phi, &x).unwrap();
        let mut b = st
            .identity_batch(&[Parameter::Speed, Parameter::TimeScale])
            .unwrap();
        let subs = match ends {
            None => {
                let info = st.step().unwrap();
                st.apply_tangent(&mut b).unwrap();
                assert_eq!(info.substeps, st.last_step_substeps().len());
                st.last_step_substeps()
            }
            Some(ends) => {
                for &(t0, t1) in ends {
                    // the nominal size of a substep: h / 2^depth
                    let hk = h * 0.5f64.powi((h / (t1 - t0)).log2().round() as i32);
                    assert_eq!(st.step_sized(t1, hk).unwrap().substeps, 1);
                    st.apply_tangent(&mut b).unwrap();
                }
                ends.to_vec()
            }
        };
        (b.columns().to_owned(), st.map_state(), subs)
    };
    let (halved, xh, subs) = run(
        NewmarkOptions {
            max_iter: 3,
            ..Default::default()
        },
        None,
    );
    eprintln!("substeps of the halved step: {subs:?}");
    assert!(subs.len() > 1);
    let (manual, xm, _) = run(NewmarkOptions::default(), Some(&subs));
    let xerr = xh
        .iter()
        .zip(&xm)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let err = max_rel(halved.as_ref(), manual.as_ref());
    eprintln!("halved step vs its substeps one by one: state {xerr:e}, tangent (relative) {err:e}");
    assert!(xerr < 1e-15 && err < 1e-8, "{xerr:e} {err:e}");
}

#[test]
fn generalized_alpha_tangent_matches_central_differences() {
    let asm = short_bearing_rotor();
    let w = 300.0;
    let h = 2.0 * std::f64::consts::PI / w / 128.0;
    let opts = NewmarkOptions {
        rho_inf: 0.7,
        ..Default::default()
    };
    let (worst, _) = check_columns(&asm, &opts, w, h, 4);
    eprintln!("generalized alpha (rho_inf 0.7), 4 steps: worst relative column error {worst:e}");
}

#[test]
fn tangent_needs_a_constant_speed_and_a_matching_batch() {
    let asm = short_bearing_rotor();
    let mut st = stepper_for(&asm, NewmarkOptions::default()).unwrap();
    let ramp = SpeedProfile::Ramp {
        start_speed: 100.0,
        end_speed: 200.0,
        start_time: 0.0,
        end_time: 1.0,
    };
    let eq = static_equilibrium(&asm, 100.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: eq.q,
        v: vec![0.0; asm.n_dof],
    };
    st.start(&ramp, &init, 1e-4).unwrap();
    assert!(st.identity_batch(&[]).is_err());
    let other = oscillator(1.0, 1.0, 0.0);
    let mut so = Stepper::new(&other, NewmarkOptions::default()).unwrap();
    so.start(&SpeedProfile::Constant(1.0), &InitialState::Rest, 0.1)
        .unwrap();
    let mut b = so.identity_batch(&[]).unwrap();
    st.start(&SpeedProfile::Constant(100.0), &init, 1e-4)
        .unwrap();
    st.track_tangents(true);
    st.step().unwrap();
    assert!(st.apply_tangent(&mut b).is_err());
}

#[test]
fn tangent_with_bearings_on_support_masses_matches_central_differences() {
    let asm = crate::analysis::periodic::tests::supports::rotor_on_supports();
    let w = 300.0;
    let h = 2.0 * std::f64::consts::PI / w / 128.0;
    for (name, opts) in [
        ("average acceleration", NewmarkOptions::default()),
        (
            "generalized alpha",
            NewmarkOptions {
                rho_inf: 0.8,
                ..Default::default()
            },
        ),
    ] {
        let (worst, _) = check_columns(&asm, &opts, w, h, 4);
        eprintln!(
            "bearings on support masses, {name}, 4 steps: worst relative column error {worst:e}"
        );
    }
}
