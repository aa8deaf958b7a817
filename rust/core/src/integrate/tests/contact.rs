//! A Jeffcott rotor against a contact ring: the steady synchronous full annular rub against its
//! closed form, with and without friction, reached by the transient from the centre.

use crate::bearing::contact::{ContactDamping, ContactLaw, ContactParams};
use crate::integrate::newmark::*;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;

/// The Jeffcott rotor (m, k, c) with unbalance u (kg m) at speed w in steady synchronous full
/// annular rub on a ring of clearance delta, contact stiffness kc and friction mu: the whirl
/// radius R (m) and the phase lag of the orbit behind the unbalance (rad).
///
/// In the frame turning with the shaft the orbit is a fixed point z = R e^{-i lag}; the ring
/// pushes with kc (R - delta) inwards and the friction mu kc (R - delta) against the surface's
/// slip (the forward whirl and the shaft's rotation slip the same way):
/// ((k - m w^2) R + kc (R - delta)) + i (c w R + mu kc (R - delta)) = u w^2 e^{i lag},
/// so |A R - B|^2 = (u w^2)^2 with A = (k - m w^2 + kc, c w + mu kc), B = kc delta (1, mu): a
/// quadratic in R, its root with R > delta.
#[allow(clippy::too_many_arguments)] // the closed form of eight physical quantities
fn full_rub(m: f64, k: f64, c: f64, u: f64, w: f64, delta: f64, kc: f64, mu: f64) -> (f64, f64) {
    let (a1, a2) = (k - m * w * w + kc, c * w + mu * kc);
    let (b1, b2) = (kc * delta, mu * kc * delta);
    let f0 = u * w * w;
    let qa = a1 * a1 + a2 * a2;
    let qb = -2.0 * (a1 * b1 + a2 * b2);
    let qc = b1 * b1 + b2 * b2 - f0 * f0;
    let r = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let lag = (a2 * r - b2).atan2(a1 * r - b1);
    (r, lag)
}

/// A centred ring at node 0 of clearance `delta`, stiffness `kc` (exponent `m`), damping
/// `damping`, friction `mu` at journal radius `rs` (stick zone 1e-3 m/s).
fn ring_law(delta: f64, kc: f64, m: f64, damping: ContactDamping, mu: f64, rs: f64) -> ContactLaw {
    ContactLaw::new(&ContactParams {
        node: 0,
        clearance: delta,
        offset: [0.0, 0.0],
        stiffness: kc,
        exponent: m,
        damping,
        friction: mu,
        stick_velocity: 1e-3,
        surface_radius: rs,
    })
    .unwrap()
}

/// The Jeffcott rotor (m, k, c) with unbalance u at node 0 inside a centred linear contact ring
/// (clearance delta, stiffness kc, friction mu at a journal radius rs; no contact damping).
#[allow(clippy::too_many_arguments)]
fn jeffcott_in_ring(
    (m, k, c, u): (f64, f64, f64, f64),
    delta: f64,
    kc: f64,
    mu: f64,
    rs: f64,
) -> crate::fe::assemble::Assembled {
    let mut asm = oscillator(m, k, c);
    asm.unbalances.push(unbalance(0, u, 0.0));
    // the slip is W (R + rs), metres per second: friction at mu F_n to 1e-12 (v_stick 1e-3)
    let ring = ring_law(delta, kc, 1.0, ContactDamping::None, mu, rs);
    asm.bearings.push(nonlinear(0, ring));
    asm
}

#[test]
fn jeffcott_settles_on_the_closed_form_full_annular_rub() {
    let (m, k, zeta) = (10.0f64, 1e6f64, 0.02);
    let c = 2.0 * zeta * (k * m).sqrt();
    let (u, w) = (3e-4, 400.0); // free orbit 80 um: rubs a ring of 50 um
    let (delta, kc, rs) = (5e-5, 2e6, 0.02);
    for mu in [0.0, 0.02] {
        let (r_exact, lag) = full_rub(m, k, c, u, w, delta, kc, mu);
        let pen_exact = r_exact - delta;
        assert!(pen_exact > 5e-7, "the case rubs: {pen_exact:e}");
        let mut errs = Vec::new();
        for steps in [128usize, 256] {
            let asm = jeffcott_in_ring((m, k, c, u), delta, kc, mu, rs);
            let dt = 2.0 * std::f64::consts::PI / w / steps as f64;
            let revs = 150;
            let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
            let t_end = revs as f64 * steps as f64 * dt;
            let out = sim.run(&SpeedProfile::Constant(w), t_end, dt, &InitialState::Rest);
            assert!(out.error.is_none(), "{:?}", out.error);
            let x = out.response.series(0).unwrap();
            let y = out.response.series(1).unwrap();
            let n = x.len();
            // the last revolution: a circle of the closed form's radius, lagging by its phase
            let last = n - steps..n;
            let radii: Vec<f64> = last.clone().map(|i| x[i].hypot(y[i])).collect();
            let (lo, hi) = radii
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
            assert!(hi - lo < 1e-3 * pen_exact, "not circular: {lo:e}..{hi:e}");
            let pen = 0.5 * (lo + hi) - delta;
            let i = n - 1;
            let t = out.response.time[i];
            let lag_num = (w * t - y[i].atan2(x[i])).rem_euclid(2.0 * std::f64::consts::PI);
            let dlag = (lag_num - lag + std::f64::consts::PI)
                .rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            errs.push(((pen - pen_exact) / pen_exact, dlag));
        }
        // second order in the step (the error ~ (w dt)^2 of the radius): it falls 4x when the
        // step halves, and Richardson's extrapolation of the two leaves the higher orders only
        let (coarse, fine) = (errs[0], errs[1]);
        let ratio = coarse.0 / fine.0;
        assert!((3.5..4.5).contains(&ratio), "mu {mu}: {errs:?}");
        let extrapolated = (4.0 * fine.0 - coarse.0) / 3.0;
        assert!(
            extrapolated.abs() < 2e-5,
            "mu {mu}: {extrapolated:e} {errs:?}"
        );
        assert!(
            fine.0.abs() < 2e-3 && fine.1.abs() < 1e-4,
            "mu {mu}: {errs:?}"
        );
    }
}

/// Dry whip: with enough friction the journal rolls backwards round the ring. Rolling without
/// slip at the contact, w_b R = W rs, and the radial balance of the whirl at w_b,
/// (k - m w_b^2) R + kc (R - delta) = 0, give
/// m w_b^2 + (kc delta / (W rs)) w_b - (k + kc) = 0 (the friction then only feeds the damping:
/// mu F_n tanh(v_s / v_stick) = c w_b R at a slip of a few v_stick). The unbalance adds a forward
/// ripple of u W^2 / |k + kc - m W^2| (0.2 % of R here).
#[test]
fn jeffcott_with_friction_whips_backwards_at_the_rolling_radius() {
    let (m, k, zeta) = (10.0f64, 1e6f64, 0.02);
    let c = 2.0 * zeta * (k * m).sqrt();
    let (u, w) = (3e-4, 400.0);
    let (delta, kc, rs) = (5e-5, 2e6, 0.02);
    let b = kc * delta / (w * rs);
    let wb = (-b + (b * b + 4.0 * m * (k + kc)).sqrt()) / (2.0 * m);
    let r_roll = w * rs / wb;
    // the friction that whips
    let asm = jeffcott_in_ring((m, k, c, u), delta, kc, 0.1, rs);
    // the whirl is fast (w_b ~ 1.4 W): 256 steps per revolution of the shaft
    let dt = 2.0 * std::f64::consts::PI / w / 256.0;
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(
        &SpeedProfile::Constant(w),
        150.0 * 256.0 * dt,
        dt,
        &InitialState::Rest,
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    let x = out.response.series(0).unwrap();
    let y = out.response.series(1).unwrap();
    let n = x.len();
    let last = n - 10 * 256..n; // ten revolutions of the shaft
    let mean_r = last.clone().map(|i| x[i].hypot(y[i])).sum::<f64>() / last.len() as f64;
    // the whirl's angular speed from the unwrapped angle of the orbit
    let mut turned = 0.0;
    for i in last.clone().skip(1) {
        let d = y[i].atan2(x[i]) - y[i - 1].atan2(x[i - 1]);
        turned += (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
    }
    let whirl = turned / ((last.len() - 1) as f64 * dt);
    assert!(whirl < 0.0, "backward whirl: {whirl} rad/s");
    assert!(
        (-whirl - wb).abs() < 1e-3 * wb,
        "whirl {whirl} rad/s, closed form -{wb}"
    );
    assert!(
        (mean_r - r_roll).abs() < 1e-3 * r_roll,
        "radius {mean_r:e} m, closed form {r_roll:e}"
    );
}

/// The journal's rebound speed after an impact on the ring, from rest at the ring's radius
/// moving outwards at `v0`, with the normal law `law` only (no shaft stiffness, no friction).
fn rebound(law: ContactLaw, m: f64, v0: f64, dt: f64, t_end: f64) -> f64 {
    let mut asm = oscillator(m, 0.0, 0.0);
    let gap = 1e-7; // the touch falls inside a step
    let delta = law.params().clearance;
    asm.bearings.push(nonlinear(0, law));
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q: vec![delta - gap, 0.0, 0.0, 0.0],
        v: vec![v0, 0.0, 0.0, 0.0],
    };
    let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
    let out = sim.run(&SpeedProfile::Constant(0.0), t_end, dt, &init);
    assert!(out.error.is_none(), "{:?}", out.error);
    let fin = &out.response.final_state;
    assert!(
        fin.q[0] < delta,
        "the journal left the ring: {:e}",
        fin.q[0]
    );
    -fin.v[0]
}

/// The same impact by a fine fourth-order Runge-Kutta integration of m p'' = -N(p, p') from
/// p = 0, p' = v0 until the journal leaves (p = 0 again): the rebound speed.
fn rebound_rk4(k: f64, exponent: f64, alpha: f64, m: f64, v0: f64) -> f64 {
    let acc = |p: f64, v: f64| {
        let n = k * p.max(0.0).powf(exponent) * (1.0 + alpha * v);
        -n.max(0.0) / m
    };
    let h = 1e-9;
    let (mut p, mut v) = (0.0f64, v0);
    loop {
        let (k1p, k1v) = (v, acc(p, v));
        let (k2p, k2v) = (v + 0.5 * h * k1v, acc(p + 0.5 * h * k1p, v + 0.5 * h * k1v));
        let (k3p, k3v) = (v + 0.5 * h * k2v, acc(p + 0.5 * h * k2p, v + 0.5 * h * k2v));
        let (k4p, k4v) = (v + h * k3v, acc(p + h * k3p, v + h * k3v));
        let pn = p + h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if pn <= 0.0 && vn < 0.0 {
            // interpolate the crossing (the velocity changes by ~h * acc there: nothing)
            return -vn;
        }
        (p, v) = (pn, vn);
    }
}

#[test]
fn an_impact_keeps_its_energy_or_loses_what_hunt_crossley_damping_takes() {
    let (m, v0, kc, delta) = (1.0f64, 0.1f64, 1e8f64, 1e-4);
    // Hertz contact time 3.21 (m^2 / (kc^2 v0))^(1/5) (with kc in the p^(3/2) law, m the mass)
    let tc = 3.21 * (m * m / (kc * kc * v0)).powf(0.2);
    let ring = |damping| ring_law(delta, kc, 1.5, damping, 0.0, 0.0);
    // (1.5 tc: the journal leaves the ring and has not crossed to its far side yet)
    // elastic: the rebound speed is v0 up to the step's error, second order in the step
    let err = |steps: f64| {
        (rebound(ring(ContactDamping::None), m, v0, tc / steps, 1.5 * tc) - v0).abs() / v0
    };
    let (coarse, fine) = (err(50.0), err(100.0));
    assert!(fine < 1e-5, "elastic impact: {coarse:e} {fine:e}");
    assert!(coarse > 2.5 * fine || coarse < 1e-6, "{coarse:e} {fine:e}");
    // Hunt-Crossley with alpha for e = 0.9: the rebound as the fine Runge-Kutta integration
    // gives it, and near e (the relation is first order in 1 - e)
    let e = 0.9;
    let alpha = 1.5 * (1.0 - e) / v0;
    let reference = rebound_rk4(kc, 1.5, alpha, m, v0);
    assert!(
        (reference / v0 - e).abs() < 0.02,
        "Hunt-Crossley e {}",
        reference / v0
    );
    let got = rebound(
        ring(ContactDamping::HuntCrossley { alpha }),
        m,
        v0,
        tc / 100.0,
        1.5 * tc,
    );
    assert!(
        (got - reference).abs() < 2e-4 * v0,
        "rebound {got} m/s, reference {reference} m/s"
    );
}

/// A rotating load far beyond what a weak short film carries: alone, the film lets the journal
/// reach its wall and the run stops with a contact error; with a contact ring at its node (the
/// bearing's wall modelled), the run goes on in steady rub, the film held at its limit and the
/// ring carrying the rest.
#[test]
fn a_film_with_its_ring_runs_on_in_contact_where_the_film_alone_stops() {
    use crate::bearing::contact::FilmWithRing;
    use crate::model::{BearingSpec, ContactRingSpec};
    let c = 1e-4;
    let film = || {
        let spec: BearingSpec = serde_json::from_str(&format!(
            r#"{{"kind": "short", "node": 0, "radius": 0.02, "length": 0.005, "clearance": {c}, "viscosity": 1e-4}}"#
        ))
        .unwrap();
        crate::bearing::build(&spec).unwrap().unwrap()
    };
    let ring: ContactRingSpec = serde_json::from_str(&format!(
        r#"{{"node": 0, "clearance": {c}, "stiffness": 1e7, "damping": 100, "radius": 0.02}}"#
    ))
    .unwrap();
    let (w, steps) = (300.0f64, 256usize);
    let dt = 2.0 * std::f64::consts::PI / w / steps as f64;
    let run = |law: Box<dyn crate::bearing::Bearing>| {
        let mut asm = oscillator(5.0, 1e4, 10.0);
        asm.unbalances.push(unbalance(0, 1e-2, 0.0));
        asm.bearings.push(crate::fe::assemble::NonlinearBearing {
            node: 0,
            dof_x: 0,
            dof_y: 1,
            support: None,
            law,
        });
        let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
        let out = sim.run(
            &SpeedProfile::Constant(w),
            60.0 * steps as f64 * dt,
            dt,
            &InitialState::Rest,
        );
        let (x, y) = (
            out.response.series(0).unwrap(),
            out.response.series(1).unwrap(),
        );
        let r: Vec<f64> = x.iter().zip(&y).map(|(a, b)| a.hypot(*b)).collect();
        (out.error, r)
    };
    let (alone, _) = run(film());
    match alone.expect("the film alone reaches its wall") {
        crate::error::Error::SimulationFailed(f) => {
            assert_eq!(f.kind, crate::error::FailureKind::Contact, "{f}")
        }
        e => panic!("{e}"),
    }
    let (error, r) = run(Box::new(FilmWithRing::new(film(), &ring).unwrap()));
    assert!(error.is_none(), "{error:?}");
    // steady rub: the last revolution beyond the wall, by about the load over kc (the film's
    // force at its limit is a few N of the 450 N)
    let last = &r[r.len() - steps..];
    let (lo, hi) = last
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let load = 1e-2 * w * w;
    let rub = 0.5 * (lo + hi) - c;
    assert!(lo > c && hi - lo < 0.05 * rub, "{lo:e}..{hi:e}");
    assert!(
        (rub * 1e7 / load - 1.0).abs() < 0.1,
        "penetration {rub:e} m for a load of {load} N"
    );
}

/// The step in which a contact begins is halved until it ends within the ring's onset
/// tolerance; without that control the step's trapezoidal work of the contact force is off by
/// ~ kc p1 (v0 dt - p1) / 2 at the onset (p1 the first penetration), with it the onset is
/// resolved and the impact's rebound speed is the closer to v0 (elastic ring).
#[test]
fn the_onset_of_contact_is_resolved_within_its_tolerance() {
    let (m, v0, kc, delta) = (1.0f64, 0.1f64, 1e8f64, 1e-4);
    let ring = |fraction: f64| {
        ring_law(delta, kc, 1.0, ContactDamping::None, 0.0, 0.0)
            .with_onset_fraction(fraction)
            .unwrap()
    };
    // contact time pi sqrt(m / kc) = 314 us: 31 steps of 10 us; the first step flies 0.37 of
    // its length past the onset (3.7e-7 m, against a tolerance of 1e-7 m)
    let dt = 1e-5;
    let run = |fraction: f64| {
        let mut asm = oscillator(m, 0.0, 0.0);
        asm.bearings.push(nonlinear(0, ring(fraction)));
        let mut sim = Simulator::new(&asm, NewmarkOptions::default()).unwrap();
        let (mut q, mut v) = (vec![0.0; asm.n_dof], vec![0.0; asm.n_dof]);
        q[0] = delta - 0.63 * v0 * dt;
        v[0] = v0;
        let init = InitialState::Given {
            time: 0.0,
            phi: 0.0,
            q,
            v,
        };
        let out = sim.run(&SpeedProfile::Constant(0.0), 45.0 * dt, dt, &init);
        assert!(out.error.is_none(), "{:?}", out.error);
        let rebound = -out.response.final_state.v[0];
        (out.stats.substeps, (rebound - v0).abs() / v0)
    };
    let (sub_on, err_on) = run(1e-3);
    let (sub_off, err_off) = run(1e9);
    assert!(sub_on > 0 && sub_off == 0, "{sub_on} {sub_off}");
    assert!(err_on < 0.5 * err_off, "{err_on:e} {err_off:e}");
}
