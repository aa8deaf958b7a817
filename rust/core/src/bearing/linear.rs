//! Linear bearings and linearizations.
//!
//! * The linear bearing F = -K q - C q' with 8 coefficients. Assembled into the global matrices;
//!   this module also gives it the [`super::Bearing`] interface for uniform force evaluation.
//! * Linearizations of a nonlinear force law: small motions about a state (from the analytic
//!   Jacobian, [`linearized`]) and the equivalent coefficients on a circular centred orbit (the
//!   first harmonic of the force, [`circular_orbit_coefficients`]), the standard design figures of
//!   squeeze-film dampers, whose force depends strongly on the orbit size.

use super::{
    check_finite, non_finite_state, state_is_finite, Bearing, ForceJacobian, JournalState,
};
use crate::error::{Error, Result};
use crate::model::LinearBearing;

impl Bearing for LinearBearing {
    fn clearance(&self) -> f64 {
        f64::INFINITY
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        if !state_is_finite(s, speed) {
            return Err(non_finite_state(self.name(), s, speed));
        }
        let jac = [
            [-self.kxx, -self.kxy, -self.cxx, -self.cxy],
            [-self.kyx, -self.kyy, -self.cyx, -self.cyy],
        ];
        let st = [s.x, s.y, s.vx, s.vy];
        let f = |r: &[f64; 4]| r.iter().zip(st.iter()).map(|(a, b)| a * b).sum::<f64>();
        // non-finite coefficients or an overflowing product: a clear error, never NaN
        check_finite(
            || self.name(),
            s,
            ForceJacobian {
                force: [f(&jac[0]), f(&jac[1])],
                jac,
            },
        )
    }
    fn name(&self) -> String {
        format!("linear bearing at node {}", self.node)
    }
}

/// The linear bearing with the small-motion coefficients of a force law at a state:
/// k = -dF/dq, c = -dF/dq' (the force at the state itself is a static load, not included).
pub fn linearized(node: usize, fj: &ForceJacobian) -> LinearBearing {
    let j = &fj.jac;
    LinearBearing {
        node,
        kxx: -j[0][0],
        kxy: -j[0][1],
        kyx: -j[1][0],
        kyy: -j[1][1],
        cxx: -j[0][2],
        cxy: -j[0][3],
        cyx: -j[1][2],
        cyy: -j[1][3],
        ..Default::default()
    }
}

/// Equivalent coefficients of a force law on a forward circular centred orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCoefficients {
    /// k_eq = -<F . e_r> / r, N/m (negative: the force pushes outwards).
    pub stiffness: f64,
    /// c_eq = -<F . e_t> / (r w), N s/m: the viscous damper that dissipates the same energy per
    /// cycle.
    pub damping: f64,
    /// <F . e_r>, N (outward radial component, averaged over the orbit).
    pub radial_force: f64,
    /// <F . e_t>, N (component along the whirl, averaged over the orbit).
    pub tangential_force: f64,
}

/// Most orbit points accepted by [`circular_orbit_coefficients`].
pub const MAX_ORBIT_POINTS: usize = 4096;

/// Equivalent stiffness and damping of a force law on the circular centred orbit of radius r (m)
/// whirling at w (rad/s, > 0 forward): the first harmonic of the force along the orbit (the
/// describing function), averaged over `points` equally spaced orbit angles (one suffices for an
/// isotropic law). `force` evaluates the law at a journal state.
pub fn circular_orbit_coefficients(
    force: &mut dyn FnMut(&JournalState) -> Result<[f64; 2]>,
    radius: f64,
    whirl: f64,
    points: usize,
) -> Result<OrbitCoefficients> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(Error::invalid_number(
            "radius",
            radius,
            "the orbit radius must be finite and > 0 (m)",
        ));
    }
    if !(whirl.is_finite() && whirl != 0.0) {
        return Err(Error::invalid_number(
            "whirl",
            whirl,
            "the whirl speed must be finite and nonzero (rad/s)",
        ));
    }
    if !(1..=MAX_ORBIT_POINTS).contains(&points) {
        return Err(Error::invalid(
            "points",
            points,
            format!("must lie in 1..={MAX_ORBIT_POINTS}"),
        ));
    }
    let (mut fr, mut ft) = (0.0, 0.0);
    for j in 0..points {
        let th = 2.0 * std::f64::consts::PI * j as f64 / points as f64;
        let (sn, cs) = th.sin_cos();
        let s = JournalState {
            x: radius * cs,
            y: radius * sn,
            vx: -radius * whirl * sn,
            vy: radius * whirl * cs,
        };
        let f = force(&s)?;
        fr += f[0] * cs + f[1] * sn;
        ft += -f[0] * sn + f[1] * cs;
    }
    let (fr, ft) = (fr / points as f64, ft / points as f64);
    Ok(OrbitCoefficients {
        stiffness: -fr / radius,
        damping: -ft / (radius * whirl),
        radial_force: fr,
        tangential_force: ft,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::short::ShortBearing;
    use crate::model::ShortBearingSpec;

    fn lb() -> LinearBearing {
        LinearBearing {
            node: 2,
            kxx: 1e7,
            kxy: -2e6,
            kyx: 3e6,
            kyy: 2e7,
            cxx: 1e3,
            cxy: 10.0,
            cyx: -20.0,
            cyy: 2e3,
            ..Default::default()
        }
    }

    #[test]
    fn force_and_jacobian() {
        let b = lb();
        let s = JournalState {
            x: 1e-5,
            y: -2e-5,
            vx: 1e-3,
            vy: 2e-3,
        };
        let fj = b.force_jacobian(&s, 100.0).unwrap();
        assert_eq!(
            fj.force[0],
            -(1e7 * 1e-5 - 2e6 * -2e-5 + 1e3 * 1e-3 + 10.0 * 2e-3)
        );
        assert_eq!(
            fj.force[1],
            -(3e6 * 1e-5 + 2e7 * -2e-5 - 20.0 * 1e-3 + 2e3 * 2e-3)
        );
        assert_eq!(linearized(2, &fj), b);
    }

    #[test]
    fn non_finite_input_and_overflow_are_errors() {
        let b = lb();
        for s in [
            JournalState {
                x: f64::NAN,
                ..Default::default()
            },
            JournalState {
                vy: f64::INFINITY,
                ..Default::default()
            },
            JournalState {
                x: 1e305,
                ..Default::default()
            },
        ] {
            assert!(
                matches!(b.force(&s, 0.0), Err(Error::InvalidState { .. })),
                "{s:?}"
            );
        }
        assert!(matches!(
            b.force(&JournalState::default(), f64::NAN),
            Err(Error::InvalidState { .. })
        ));
        let mut bad = lb();
        bad.cyy = f64::NAN;
        assert!(matches!(
            bad.force(&JournalState::default(), 0.0),
            Err(Error::InvalidState { .. })
        ));
        // Large but representable: finite.
        assert!(b
            .force(
                &JournalState {
                    x: 1e290,
                    ..Default::default()
                },
                0.0
            )
            .unwrap()[0]
            .is_finite());
    }

    #[test]
    fn orbit_coefficients_of_a_linear_bearing_and_of_ocvirk() {
        // Isotropic linear bearing with cross-coupling: k_eq = k, c_eq = c + kxy / w-like terms.
        let b = LinearBearing {
            node: 0,
            kxx: 2e6,
            kyy: 2e6,
            kxy: 5e5,
            kyx: -5e5,
            cxx: 300.0,
            cyy: 300.0,
            ..Default::default()
        };
        let (r, w) = (1e-5, 200.0);
        let oc = circular_orbit_coefficients(&mut |s| b.force(s, 0.0), r, w, 7).unwrap();
        // F = -K q - C v on q = r e_r, v = r w e_t: F.e_r = -k r - (kxy e_t.e_r ...) = -2e6 r,
        // F.e_t = -(kyx) r - c r w  (e_t . K e_r = kyx cos^2 - kxy sin^2 = -5e5)
        assert!((oc.stiffness - 2e6).abs() < 1e-6 * 2e6);
        assert!(
            (oc.damping - (300.0 - 5e5 / w)).abs() < 1e-9 * 300.0,
            "{}",
            oc.damping
        );
        // Short bearing without spin on a circular orbit: the pi-film SFD forces (Ocvirk at -2 w).
        let sb = ShortBearing::new(&ShortBearingSpec {
            node: 0,
            support: None,
            radius: 0.04,
            length: 0.02,
            clearance: 3e-4,
            viscosity: 0.1,
        })
        .unwrap();
        let eps: f64 = 0.4;
        let oc = circular_orbit_coefficients(&mut |s| sb.force(s, 0.0), eps * 3e-4, w, 1).unwrap();
        let ct = std::f64::consts::PI * 0.1 * 0.04 * 0.02f64.powi(3)
            / (2.0 * 3e-4f64.powi(3) * (1.0 - eps * eps).powf(1.5));
        assert!((oc.damping - ct).abs() < 1e-12 * ct);
        assert!(circular_orbit_coefficients(&mut |s| sb.force(s, 0.0), 0.0, w, 1).is_err());
        assert!(circular_orbit_coefficients(&mut |s| sb.force(s, 0.0), 1e-5, f64::NAN, 1).is_err());
        assert!(circular_orbit_coefficients(&mut |s| sb.force(s, 0.0), 1e-5, w, 0).is_err());
        assert!(circular_orbit_coefficients(&mut |s| sb.force(s, 0.0), 1e-5, w, 1 << 20).is_err());
        // Errors of the law pass through (an orbit beyond the clearance).
        assert!(matches!(
            circular_orbit_coefficients(&mut |s| sb.force(s, 0.0), 4e-4, w, 4),
            Err(Error::Contact { .. })
        ));
    }
}
