//! The force law of an active magnetic bearing: one opposed pair of electromagnets per axis.
//!
//! Per axis, with the journal at x from the centre (gaps g0 - x and g0 + x) and the control
//! current i on top of the bias current i0,
//!
//! `F_x = k ((i0 + i)^2 / (g0 - x)^2 - (i0 - i)^2 / (g0 + x)^2)`,
//!
//! the coil currents i+ = i0 + i and i- = i0 - i held in [0, current_limit] (the amplifier's
//! saturation: a held current no longer follows i). Its exact derivatives:
//!
//! `dF/dx = 2 k (i+^2 / (g0 - x)^3 + i-^2 / (g0 + x)^3)`,
//! `dF/di = 2 k (s+ i+ / (g0 - x)^2 + s- i- / (g0 + x)^2)`,
//!
//! with s+- = 1 where the coil follows the command and 0 where it is held. About the centre
//! (x = 0, i = 0) the law is `F = ks x + ki i` with the negative stiffness `ks = 4 k i0^2 / g0^3`
//! (the force pulls away from the centre: -ks enters K) and the current gain
//! `ki = 4 k i0 / g0^2` (Schweitzer & Maslen, "Magnetic Bearings", 2009, ch. 2).
//!
//! The time loop does not take magnetic bearings yet (their controller states belong in its
//! Newton iteration): [`super::build`] refuses them with [`not_in_the_time_loop`], and the
//! linear closed-loop analyses use [`MagneticBearing::linearization`].

use crate::error::{Error, Result};
use crate::model::MagneticBearingSpec;

/// The force of a magnetic bearing on the journal and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MagneticForce {
    /// (Fx, Fy), N.
    pub force: [f64; 2],
    /// d(Fx, Fy)/d(x, y), N/m (diagonal: the axes do not couple).
    pub d_position: [[f64; 2]; 2],
    /// d(Fx, Fy)/d(ix, iy), N/A (diagonal).
    pub d_current: [[f64; 2]; 2],
}

/// The law of one magnetic bearing, built from its spec.
#[derive(Debug, Clone, PartialEq)]
pub struct MagneticBearing {
    pub spec: MagneticBearingSpec,
}

impl MagneticBearing {
    /// The law of a valid spec (its ranges are checked here again).
    pub fn new(spec: &MagneticBearingSpec) -> Result<Self> {
        spec.validate("")?;
        Ok(MagneticBearing { spec: spec.clone() })
    }

    /// Name in messages: "magnetic bearing at node 3".
    pub fn name(&self) -> String {
        format!("magnetic bearing at node {}", self.spec.node)
    }

    /// (ks, ki) of the linearisation about the centre: ks = 4 k i0^2 / g0^3 (N/m, the
    /// magnitude of the negative stiffness), ki = 4 k i0 / g0^2 (N/A).
    pub fn linearization(&self) -> (f64, f64) {
        let s = &self.spec;
        let (k, i0, g0) = (s.force_constant, s.bias_current, s.air_gap);
        (4.0 * k * i0 * i0 / (g0 * g0 * g0), 4.0 * k * i0 / (g0 * g0))
    }

    /// Force, derivative on the position and on the current of one axis (x, i).
    fn axis(&self, x: f64, i: f64) -> (f64, f64, f64) {
        let s = &self.spec;
        let (k, i0, g0, lim) = (s.force_constant, s.bias_current, s.air_gap, s.current_limit);
        let (up, um) = (i0 + i, i0 - i);
        let (ip, sp) = held(up, lim);
        let (im, sm) = held(um, lim);
        let (gp, gm) = (g0 - x, g0 + x);
        let (ap, am) = (ip / gp, im / gm);
        let f = k * (ap * ap - am * am);
        let dx = 2.0 * k * (ap * ap / gp + am * am / gm);
        let di = 2.0 * k * (sp * ap / gp + sm * am / gm);
        (f, dx, di)
    }

    /// The force on the journal at (x, y) from the bearing centre (m) with the control currents
    /// (ix, iy) (A), and its derivatives. Errors where the journal touches a pole (|x| or
    /// |y| >= g0) and on non-finite input; never NaN.
    pub fn force(&self, x: f64, y: f64, ix: f64, iy: f64) -> Result<MagneticForce> {
        let invalid = |reason: String| Error::InvalidState {
            bearing: self.name(),
            reason,
            x,
            y,
            vx: 0.0,
            vy: 0.0,
        };
        if !(x.is_finite() && y.is_finite() && ix.is_finite() && iy.is_finite()) {
            return Err(invalid(format!(
                "non-finite position or control current (ix = {ix:e} A, iy = {iy:e} A)"
            )));
        }
        let g0 = self.spec.air_gap;
        let e = x.abs().max(y.abs());
        if e >= g0 {
            return Err(Error::Contact {
                bearing: self.name(),
                eccentricity_ratio: e / g0,
            });
        }
        let (fx, kx, cx) = self.axis(x, ix);
        let (fy, ky, cy) = self.axis(y, iy);
        let out = MagneticForce {
            force: [fx, fy],
            d_position: [[kx, 0.0], [0.0, ky]],
            d_current: [[cx, 0.0], [0.0, cy]],
        };
        if [fx, fy, kx, ky, cx, cy].iter().all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(invalid(
                "the force is not representable at this state (floating-point overflow next to a pole)"
                    .into(),
            ))
        }
    }
}

/// The coil current the amplifier gives for the command `u` (held in [0, limit]) and whether it
/// follows the command (1) or is held (0).
fn held(u: f64, limit: f64) -> (f64, f64) {
    if u <= 0.0 {
        (0.0, 0.0)
    } else if u >= limit {
        (limit, 0.0)
    } else {
        (u, 1.0)
    }
}

/// The error of a magnetic bearing given to the time loop (`build`): a model error on its
/// `kind` that says what takes it instead.
pub fn not_in_the_time_loop(spec: &MagneticBearingSpec) -> Error {
    Error::invalid(
        "kind",
        "magnetic",
        format!(
            "magnetic bearing at node {}: the time loop (simulate, periodic orbits, continuation) does not take magnetic bearings yet; the linear closed-loop analyses do (modal, campbell, unbalance_response, sensitivity)",
            spec.node
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ControllerSpec, PidSpec, SensorSpec};
    use proptest::prelude::*;

    fn spec() -> MagneticBearingSpec {
        MagneticBearingSpec {
            node: 1,
            support: None,
            air_gap: 5e-4,
            bias_current: 2.0,
            force_constant: 2.5e-6,
            current_limit: 4.0,
            sensor: SensorSpec::default(),
            controller: ControllerSpec::Pid(PidSpec {
                kp: 4e3,
                ki: 0.0,
                kd: 4.0,
                derivative_time_constant: 1e-4,
            }),
            sampling_period: None,
            delay: 0.0,
        }
    }

    fn law() -> MagneticBearing {
        MagneticBearing::new(&spec()).unwrap()
    }

    /// The law written out for one axis, independently of `axis`.
    fn direct(x: f64, i: f64) -> f64 {
        let s = spec();
        let clamp = |u: f64| u.clamp(0.0, s.current_limit);
        s.force_constant
            * (clamp(s.bias_current + i).powi(2) / (s.air_gap - x).powi(2)
                - clamp(s.bias_current - i).powi(2) / (s.air_gap + x).powi(2))
    }

    #[test]
    fn derivatives_against_central_differences() {
        let b = law();
        // inside the linear range of both coils and in saturation of one
        for (x, y, ix, iy) in [
            (1e-4, -2e-4, 0.3, -0.7),
            (-3e-4, 2.5e-4, 1.2, 0.05),
            (2e-5, 0.0, 2.5, -2.6), // i0 + 2.5 > limit, i0 - 2.6 < 0: both held
        ] {
            let f = b.force(x, y, ix, iy).unwrap();
            // the same law in another order of operations: to rounding
            for (a, e) in [(f.force[0], direct(x, ix)), (f.force[1], direct(y, iy))] {
                assert!((a - e).abs() <= 1e-14 * e.abs(), "{a} vs {e}");
            }
            let (hx, hi) = (1e-9, 1e-6);
            let fd_x = (direct(x + hx, ix) - direct(x - hx, ix)) / (2.0 * hx);
            let fd_y = (direct(y + hx, iy) - direct(y - hx, iy)) / (2.0 * hx);
            let fd_ix = (direct(x, ix + hi) - direct(x, ix - hi)) / (2.0 * hi);
            let fd_iy = (direct(y, iy + hi) - direct(y, iy - hi)) / (2.0 * hi);
            // central differences: O(h^2) truncation and rounding ~ eps |F| / h, both < 1e-6
            for (a, e) in [
                (f.d_position[0][0], fd_x),
                (f.d_position[1][1], fd_y),
                (f.d_current[0][0], fd_ix),
                (f.d_current[1][1], fd_iy),
            ] {
                assert!(
                    (a - e).abs() <= 1e-6 * e.abs().max(1.0),
                    "{a} vs {e} at ({x}, {y}, {ix}, {iy})"
                );
            }
            assert_eq!((f.d_position[0][1], f.d_current[1][0]), (0.0, 0.0));
        }
        // both coils held: the current has no effect
        let f = b.force(2e-5, 0.0, 2.5, -2.6).unwrap();
        assert_eq!(f.d_current[0][0], 0.0);
    }

    #[test]
    fn linearisation_against_the_law_at_small_motions() {
        let b = law();
        let s = spec();
        let (ks, ki) = b.linearization();
        let (k, i0, g0) = (s.force_constant, s.bias_current, s.air_gap);
        assert_eq!(ks, 4.0 * k * i0 * i0 / g0.powi(3));
        assert_eq!(ki, 4.0 * k * i0 / g0.powi(2));
        let at0 = b.force(0.0, 0.0, 0.0, 0.0).unwrap();
        assert_eq!(at0.force, [0.0, 0.0]);
        assert!((at0.d_position[0][0] - ks).abs() <= 1e-12 * ks);
        assert!((at0.d_current[1][1] - ki).abs() <= 1e-12 * ki);
        // the pair is odd in (x, i): the remainder of the linear law is third order (halving
        // (x, i) divides it by 8), at x / g0 = 0.02, i / i0 = 0.01 about 1e-3 of the force
        let rem = |t: f64| {
            let (x, i) = (1e-5 * t, 0.02 * t);
            let f = b.force(x, 0.0, i, 0.0).unwrap().force[0];
            (f - (ks * x + ki * i)).abs()
        };
        let (r1, r2) = (rem(1.0), rem(0.5));
        assert!((r1 / r2 - 8.0).abs() < 0.1, "{r1} / {r2}");
        assert!(r1 < 2e-3 * (ks * 1e-5 + ki * 0.02));
    }

    #[test]
    fn symmetry_of_the_pair() {
        let b = law();
        for (x, i) in [(1e-4, 0.3), (-2e-4, 1.1), (3e-4, -2.9)] {
            let f = b.force(x, x, i, i).unwrap();
            let m = b.force(-x, -x, -i, -i).unwrap();
            // the mirrored state gives the mirrored force, the same derivatives
            assert_eq!(f.force[0], -m.force[0]);
            assert_eq!(f.force[0], f.force[1]);
            assert_eq!(f.d_position[0][0], m.d_position[0][0]);
            assert_eq!(f.d_current[0][0], m.d_current[0][0]);
        }
    }

    #[test]
    fn contact_and_bad_input_are_errors() {
        let b = law();
        match b.force(5e-4, 0.0, 0.0, 0.0) {
            Err(Error::Contact {
                bearing,
                eccentricity_ratio,
            }) => {
                assert_eq!(bearing, "magnetic bearing at node 1");
                assert_eq!(eccentricity_ratio, 1.0);
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            b.force(0.0, f64::NAN, 0.0, 0.0),
            Err(Error::InvalidState { .. })
        ));
        let e = not_in_the_time_loop(&spec());
        let Error::InvalidModel { field, value, .. } = &e else {
            panic!()
        };
        assert_eq!((field.as_str(), value.as_str()), ("kind", "magnetic"));
        assert!(e.to_string().contains("time loop") && e.to_string().contains("linear"));
    }

    #[test]
    fn build_refuses_a_magnetic_bearing_for_the_time_loop() {
        let e = crate::bearing::build(&crate::model::BearingSpec::Magnetic(spec())).unwrap_err();
        assert!(e.to_string().contains("magnetic bearing at node 1"), "{e}");
    }

    #[test]
    fn assembly_refuses_it_by_its_path() {
        use crate::model::tests::{json, shaft, short};
        let amb = serde_json::to_string(&crate::model::BearingSpec::Magnetic(spec())).unwrap();
        let s = json(
            &shaft(2),
            &format!(r#", "bearings": [{}, {amb}]"#, short(0)),
        );
        let rotor = crate::model::RotorSpec::from_json(&s).unwrap();
        match crate::fe::assemble(&rotor) {
            Err(Error::InvalidModel { field, .. }) => assert_eq!(field, "bearings[1].kind"),
            other => panic!("{other:?}"),
        }
    }

    proptest! {
        #[test]
        fn no_panic_and_finite_inside_the_gap(
            x in -0.999f64..0.999, y in -0.999f64..0.999,
            ix in -10.0f64..10.0, iy in -10.0f64..10.0,
        ) {
            let b = law();
            let g0 = b.spec.air_gap;
            let f = b.force(x * g0, y * g0, ix, iy).unwrap();
            for v in f.force.iter().chain(f.d_position.iter().flatten()).chain(f.d_current.iter().flatten()) {
                prop_assert!(v.is_finite());
            }
            prop_assert!(f.d_position[0][0] >= 0.0 && f.d_current[0][0] >= 0.0);
        }
    }
}
