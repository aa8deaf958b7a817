//! The stepper's API (state, set_state, errors), the run loop around it (exact end time,
//! callback by wall time, bounds) and the generalized-alpha scheme (amplification matrix built
//! independently, spectral radius at infinite step).

use faer::linalg::solvers::Solve;
use faer::Mat;

use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, Simulator, StepErrorKind, Stepper};
use crate::Error;

#[test]
fn stepping_by_hand_is_the_recorded_run() {
    let asm = short_bearing_rotor();
    let (w, dt) = (300.0, 1e-4);
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(&SpeedProfile::Constant(w), 0.02, dt, &InitialState::Rest);
    assert!(out.error.is_none(), "{:?}", out.error);
    let mut st = Stepper::new(&asm, NewmarkOptions::default()).unwrap();
    st.start(&SpeedProfile::Constant(w), &InitialState::Rest, dt)
        .unwrap();
    let n = asm.n_dof;
    for k in 1..=200 {
        let info = st.step_to(k as f64 * dt).unwrap();
        assert_eq!(info.substeps, 1);
        assert_eq!(&out.response.q[k * n..(k + 1) * n], st.q(), "step {k}");
    }
    assert_eq!(st.state(), out.response.final_state);
    // set_state recomputes the acceleration from the equation of motion: a restart from the final
    // (q, v) gives the same acceleration as the run carried
    let s = st.state();
    st.set_state(s.time, s.phi, &s.q, &s.v).unwrap();
    let a = st.state().a;
    let err = a
        .iter()
        .zip(&s.a)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let scale = s.a.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(err < 1e-6 * scale, "{err:e} vs {scale:e}");
    // set_dt and step() take steps of that size
    st.set_dt(5e-5).unwrap();
    let info = st.step().unwrap();
    assert!((info.dt - 5e-5).abs() < 1e-12 * 5e-5 && (st.time() - s.time - 5e-5).abs() < 1e-15);
    assert!(st.set_dt(0.0).is_err() && st.set_dt(f64::NAN).is_err());
    assert!(st.step_to(st.time()).is_err());
}

#[test]
fn step_errors_are_structured() {
    let mut b = CubicBearing::new(1e4, 0.0, 0.0, 10.0, 1e-3);
    b.contact_ratio = 0.5;
    let mut asm = oscillator(2.0, 800.0, 0.0);
    asm.bearings.push(nonlinear(0, b));
    let load = |_t: f64, _phi: f64, _w: f64, _dw: f64, f: &mut [f64]| f[0] += 20.0;
    let mut st = Stepper::new(&asm, NewmarkOptions::default())
        .unwrap()
        .with_external_load(load);
    st.start(&SpeedProfile::Constant(0.0), &InitialState::Rest, 1e-3)
        .unwrap();
    let e = loop {
        if let Err(e) = st.step() {
            break e;
        }
        assert!(st.time() < 1.0);
    };
    assert_eq!(e.kind, StepErrorKind::Contact);
    let bf = e.bearing.as_ref().unwrap();
    assert_eq!(bf.index, 0);
    assert!(bf.name.contains("cubic test bearing"));
    assert!(
        bf.eccentricity_ratio >= 0.5 && bf.eccentricity_ratio < 0.6,
        "{}",
        bf.eccentricity_ratio
    );
    // the state is the last accepted substep, before the failure
    assert!(st.time() < e.time && st.q()[0] < 0.5e-3);
    let err: Error = e.clone().into();
    let Error::SimulationFailed(f) = err else {
        panic!("{err:?}")
    };
    assert_eq!(
        (f.time, f.kind.name(), f.bearing_index),
        (e.time, "contact", Some(0))
    );
    assert!(f.reason.contains("journal contact") && f.bearing.as_deref() == Some(bf.name.as_str()));
    let s = bf.state;
    assert_eq!(
        (f.state, f.eccentricity_ratio),
        (Some([s.x, s.y, s.vx, s.vy]), Some(bf.eccentricity_ratio))
    );
}

#[test]
fn last_step_ends_at_the_requested_time() {
    let (m, k) = (2.0f64, 800.0f64);
    let asm = oscillator(m, k, 0.0);
    let x0 = 1e-3;
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: vec![x0, 0.0, 0.0, 0.0],
        v: vec![0.0; 4],
    };
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(&SpeedProfile::Constant(0.0), 0.5, 7e-3, &init);
    assert!(out.error.is_none());
    let r = &out.response;
    // 71 steps of 7 ms and a last one of 3 ms (with its own factorization)
    assert_eq!(r.n_samples(), 73);
    assert_eq!(*r.time.last().unwrap(), 0.5);
    assert_eq!(r.final_state.time, 0.5);
    assert!((r.time[71] - 0.497).abs() < 1e-15);
    assert_eq!(out.stats.factorizations, 2);
    assert_eq!(out.stats.steps, 72);
    // and it is a true step of that size: the discrete solution x_n = x0 cos(n theta) up to the
    // last step, then a trapezoidal step of 3 ms, against the amplification matrix
    let wn = (k / m).sqrt();
    let theta = 2.0 * (wn * 7e-3 / 2.0).atan();
    let (x71, v71) = (x0 * (71.0 * theta).cos(), -x0 * wn * (71.0 * theta).sin());
    let h = 3e-3;
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-wn * wn, 0.0]][i][j]);
    let lhs = Mat::from_fn(2, 2, |i, j| f64::from(i == j) - 0.5 * h * a[(i, j)]);
    let rhs = Mat::from_fn(2, 1, |i, _| {
        [x71, v71][i] + 0.5 * h * (a[(i, 0)] * x71 + a[(i, 1)] * v71)
    });
    let want = lhs.partial_piv_lu().solve(&rhs);
    assert!(
        (r.q[71 * 4] - x71).abs() < 1e-12 * x0,
        "{} vs {x71}",
        r.q[71 * 4]
    );
    assert!(
        (r.final_state.q[0] - want[(0, 0)]).abs() < 1e-12 * x0,
        "{} vs {}",
        r.final_state.q[0],
        want[(0, 0)]
    );
    // a whole number of steps (to rounding) has no extra step
    let out = sim.run(&SpeedProfile::Constant(0.0), 0.7, 7e-3, &init);
    assert_eq!(
        (out.response.n_samples(), out.stats.factorizations),
        (101, 0)
    );
    assert!((out.response.final_state.time - 0.7).abs() < 1e-15);
}

#[test]
fn callback_by_wall_time() {
    let asm = oscillator(2.0, 800.0, 0.0);
    let run = |interval: f64, every: usize, load_sleep_ms: u64| {
        let sleepy = move |_t: f64, _phi: f64, _w: f64, _dw: f64, _f: &mut [f64]| {
            if load_sleep_ms > 0 {
                std::thread::sleep(std::time::Duration::from_millis(load_sleep_ms));
            }
        };
        let opts = NewmarkOptions {
            callback_interval: interval,
            callback_every: every,
            ..Default::default()
        };
        let mut sim = Simulator::new(&asm, opts)
            .unwrap()
            .with_external_load(sleepy);
        let mut calls = 0;
        let out = sim.run_with_callback(
            &SpeedProfile::Constant(0.0),
            0.05,
            1e-3,
            &InitialState::Rest,
            &mut |_| {
                calls += 1;
                true
            },
        );
        assert!(out.error.is_none());
        calls
    };
    assert_eq!(run(0.0, 0, 0), 50, "interval 0: after every step");
    assert_eq!(run(f64::INFINITY, 0, 0), 0, "never");
    assert_eq!(run(f64::INFINITY, 10, 0), 5, "every 10 steps");
    // steps of >= 1 ms with a 5 ms interval: called about every 5 ms, whatever the step count
    let calls = run(5e-3, 0, 1);
    assert!((5..=50).contains(&calls), "{calls}");
}

#[test]
fn runs_are_bounded_up_front() {
    let asm = oscillator(2.0, 800.0, 0.0);
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(&SpeedProfile::Constant(0.0), 1e9, 1e-6, &InitialState::Rest);
    assert!(
        matches!(out.error, Some(Error::InvalidModel { ref field, .. }) if field == "t_end"),
        "{:?}",
        out.error
    );
    let opts = NewmarkOptions {
        max_record_values: 1000,
        ..Default::default()
    };
    let mut sim = Simulator::new(&asm, opts).unwrap();
    let out = sim.run(&SpeedProfile::Constant(0.0), 1.0, 1e-3, &InitialState::Rest);
    assert!(
        matches!(out.error, Some(Error::InvalidModel { ref field, .. }) if field == "record"),
        "{:?}",
        out.error
    );
    assert!(matches!(
        Simulator::new(
            &asm,
            NewmarkOptions {
                max_halvings: 40,
                ..Default::default()
            }
        ),
        Err(Error::InvalidModel { .. })
    ));
}

/// The generalized-alpha amplification matrix of m x'' + c x' + k x = 0 on (q, v, a), built from
/// the scheme's defining equations (Arnold & Bruls form) by a 4 x 4 solve per column.
fn alpha_amplification(m: f64, c: f64, k: f64, h: f64, rho: f64) -> Mat<f64> {
    let am = (2.0 * rho - 1.0) / (rho + 1.0);
    let af = rho / (rho + 1.0);
    let gamma = 0.5 - am + af;
    let beta = 0.25 * (1.0 - am + af).powi(2);
    let lhs = Mat::from_fn(4, 4, |i, j| {
        [
            [1.0, 0.0, -beta * h * h, 0.0],
            [0.0, 1.0, -gamma * h, 0.0],
            [0.0, 0.0, 1.0 - am, -(1.0 - af)],
            [k, c, 0.0, m],
        ][i][j]
    });
    let lu = lhs.partial_piv_lu();
    let mut amp = Mat::zeros(3, 3);
    for col in 0..3 {
        let (q0, v0, a0) = (
            [1.0, 0.0, 0.0][col],
            [0.0, 1.0, 0.0][col],
            [0.0, 0.0, 1.0][col],
        );
        let qdd0 = -(c * v0 + k * q0) / m;
        let rhs = Mat::from_fn(4, 1, |i, _| {
            [
                q0 + h * v0 + h * h * (0.5 - beta) * a0,
                v0 + h * (1.0 - gamma) * a0,
                af * qdd0 - am * a0,
                0.0,
            ][i]
        });
        let y = lu.solve(&rhs);
        for r in 0..3 {
            amp[(r, col)] = y[(r, 0)];
        }
    }
    amp
}

fn spectral_radius(a: &Mat<f64>) -> f64 {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re.hypot(z.im))
        .fold(0.0, f64::max)
}

#[test]
fn generalized_alpha_amplification_and_spectral_radius() {
    let (m, c, k) = (2.0, 3.0, 800.0);
    let asm = oscillator(m, k, c);
    let n = asm.n_dof;
    for rho in [0.0, 0.5, 0.8, 0.95] {
        for h in [1e-2, 1e3] {
            let opts = NewmarkOptions {
                rho_inf: rho,
                ..Default::default()
            };
            let mut st = Stepper::new(&asm, opts).unwrap();
            let init = InitialState::Given {
                time: 0.0,
                phi: 0.0,
                q: vec![1e-3, 0.0, 0.0, 0.0],
                v: vec![0.0; 4],
            };
            st.start(&SpeedProfile::Constant(0.0), &init, h).unwrap();
            assert_eq!(st.map_dim(), 3 * n);
            let mut b = st.identity_batch(&[]).unwrap();
            st.step().unwrap();
            st.apply_tangent(&mut b).unwrap();
            let t = b.state_columns();
            // the x DOF's (q, v, a) block against the independent construction
            let want = alpha_amplification(m, c, k, h, rho);
            let got = Mat::from_fn(3, 3, |i, j| t[(i * n, j * n)]);
            let scale = (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| want[(i, j)].abs())
                .fold(0.0, f64::max);
            let err = (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| (got[(i, j)] - want[(i, j)]).abs())
                .fold(0.0, f64::max);
            assert!(
                err < 1e-11 * scale,
                "rho {rho}, h {h}: {err:e} vs {scale:e}\n{got:?}\n{want:?}"
            );
            // w h = 2e4 for the x mode and 1e5 for the rotations: the spectral radius of the whole
            // tangent is close to rho_inf
            if h == 1e3 {
                let full = Mat::from_fn(3 * n, 3 * n, |i, j| t[(i, j)]);
                let r = spectral_radius(&full);
                eprintln!("rho_inf {rho}: spectral radius at w dt >= 2e4: {r}");
                assert!((r - rho).abs() < 5e-3, "rho {rho}: {r}");
            }
        }
    }
    // average acceleration keeps every mode undamped at any step (|lambda| = 1 without damping)
    let asm0 = oscillator(m, k, 0.0);
    let mut st = Stepper::new(&asm0, NewmarkOptions::default()).unwrap();
    st.start(&SpeedProfile::Constant(0.0), &InitialState::Rest, 10.0)
        .unwrap();
    let mut b = st.identity_batch(&[]).unwrap();
    st.step().unwrap();
    st.apply_tangent(&mut b).unwrap();
    let t = Mat::from_fn(2 * n, 2 * n, |i, j| b.state_columns()[(i, j)]);
    assert!((spectral_radius(&t) - 1.0).abs() < 1e-12);
}

#[test]
fn generalized_alpha_tends_to_average_acceleration() {
    let asm = short_bearing_rotor();
    let run = |rho_inf: f64| {
        let opts = NewmarkOptions {
            rho_inf,
            ..Default::default()
        };
        let out = run_from_rest(&asm, opts, 300.0, 0.02, 1e-4);
        assert!(out.error.is_none(), "{:?}", out.error);
        out.response.q
    };
    let (a, b) = (run(1.0), run(1.0 - 1e-9));
    let scale = a.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let err = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "rho_inf 1 - 1e-9 vs average acceleration: {:e} (relative)",
        err / scale
    );
    assert!(err < 1e-6 * scale, "{err:e} vs {scale:e}");
}
