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
            let mut asm = oscillator(m, k, c);
            asm.unbalances.push(unbalance(0, u, 0.0));
            let ring = ContactLaw::new(&ContactParams {
                node: 0,
                clearance: delta,
                offset: [0.0, 0.0],
                stiffness: kc,
                exponent: 1.0,
                damping: ContactDamping::None,
                friction: mu,
                // the slip is w (R + rs) ~ 6 m/s: friction at mu F_n to 1e-12
                stick_velocity: 1e-3,
                surface_radius: rs,
            })
            .unwrap();
            asm.bearings.push(nonlinear(0, ring));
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
    let mut asm = oscillator(m, k, c);
    asm.unbalances.push(unbalance(0, u, 0.0));
    let ring = ContactLaw::new(&ContactParams {
        node: 0,
        clearance: delta,
        offset: [0.0, 0.0],
        stiffness: kc,
        exponent: 1.0,
        damping: ContactDamping::None,
        friction: 0.1,
        stick_velocity: 1e-3,
        surface_radius: rs,
    })
    .unwrap();
    asm.bearings.push(nonlinear(0, ring));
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
