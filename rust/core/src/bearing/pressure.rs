//! Film pressure of a bearing at points of the film, for plots and checks: for the short and MR
//! bearings the same short-bearing solution the forces integrate, with the local apparent
//! viscosity; for the finite bearing the discrete Reynolds solution, interpolated linearly
//! between the grid nodes (as the force integrates it in theta).

use super::finite::FiniteBearing;
use super::mr::MrBearing;
use super::sfd::SqueezeFilmDamper;
use super::short::ShortBearing;
use super::{Bearing, JournalState, Operating};
use crate::error::{Error, Result};
use crate::model::BearingSpec;

/// Gauge pressure (Pa) at angle `theta` (rad, from +x towards +y) and axial position `z` (m, from
/// the bearing mid-plane), with the Gumbel condition (negative pressures set to zero).
pub fn pressure(
    spec: &BearingSpec,
    s: &JournalState,
    speed: f64,
    theta: f64,
    z: f64,
) -> Result<f64> {
    Ok(pressures(spec, s, speed, &[theta], z)?[0])
}

/// Gauge pressures (Pa) at the angles `thetas` (rad) and the axial position `z` (m from the
/// mid-plane): one film solve for all the angles. Short and MR bearings use the Gumbel
/// condition; a finite bearing its own cavitation model.
pub fn pressures(
    spec: &BearingSpec,
    s: &JournalState,
    speed: f64,
    thetas: &[f64],
    z: f64,
) -> Result<Vec<f64>> {
    let current = match spec {
        BearingSpec::Mr(b) => b.current,
        BearingSpec::SqueezeFilmDamper(d) => d.mr.as_ref().map_or(0.0, |m| m.current),
        _ => 0.0,
    };
    pressures_at(spec, s, Operating { speed, current }, thetas, z)
}

/// [`pressures`] at an operating point (speed rad/s, coil current A; the current is ignored by
/// films without a coil; a finite bearing uses its own current). A squeeze-film damper's film
/// does not spin: the speed is not used.
pub fn pressures_at(
    spec: &BearingSpec,
    s: &JournalState,
    op: Operating,
    thetas: &[f64],
    z: f64,
) -> Result<Vec<f64>> {
    let speed = op.speed;
    if let BearingSpec::Finite(b) = spec {
        let law = FiniteBearing::direct(b)?;
        check_point(thetas, z, b.length)?;
        let field = law.pressure_field(s, speed)?;
        return Ok(thetas
            .iter()
            .map(|&t| interpolate(&field, t, z.abs() / b.length))
            .collect());
    }
    thetas
        .iter()
        .map(|&t| short_pressure(spec, s, op, t, z))
        .collect()
}

fn check_point(thetas: &[f64], z: f64, length: f64) -> Result<()> {
    if let Some(t) = thetas.iter().find(|t| !t.is_finite()) {
        return Err(Error::invalid("theta", t, "must be finite"));
    }
    if !z.is_finite() {
        return Err(Error::invalid("z", z, "must be finite"));
    }
    if z.abs() > 0.5 * length {
        return Err(Error::invalid(
            "z",
            z,
            format!("must lie within +-L/2 = {}", 0.5 * length),
        ));
    }
    Ok(())
}

/// Bilinear interpolation of the half-bearing field `p[i][j]` (theta_i = 2 pi i / n, periodic;
/// z_j = j L / n_z from the mid-plane) at angle `theta` and `zl` = |z| / L in [0, 1/2].
fn interpolate(p: &[Vec<f64>], theta: f64, zl: f64) -> f64 {
    let n = p.len();
    let nzh = p[0].len() - 1;
    let u = theta.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * n as f64;
    let i0 = (u.floor() as usize).min(n - 1);
    let (i1, a) = ((i0 + 1) % n, u - i0 as f64);
    let v = (zl * 2.0 * nzh as f64).min(nzh as f64);
    let j0 = (v.floor() as usize).min(nzh.saturating_sub(1));
    let b = v - j0 as f64;
    let at = |i: usize| p[i][j0] * (1.0 - b) + p[i][j0 + 1] * b;
    at(i0) * (1.0 - a) + at(i1) * a
}

fn short_pressure(
    spec: &BearingSpec,
    s: &JournalState,
    op: Operating,
    theta: f64,
    z: f64,
) -> Result<f64> {
    let speed = op.speed;
    let (c, length, mu): (f64, f64, Box<dyn Fn(f64) -> f64>) = match spec {
        BearingSpec::Short(b) => {
            let law = ShortBearing::new(b)?;
            law.force(s, speed)?; // validates the state (contact, non-finite values)
            let mu = b.viscosity;
            (b.clearance, b.length, Box::new(move |_h| mu))
        }
        BearingSpec::Mr(b) => {
            let law = MrBearing::new(b)?;
            let law = match &b.circuit {
                Some(circuit) => law.with_circuit(circuit)?,
                None => law,
            };
            law.force_at(s, op)?;
            (
                b.clearance,
                b.length,
                Box::new(move |h| law.apparent_viscosity_at(h, op)),
            )
        }
        BearingSpec::SqueezeFilmDamper(d) => {
            return SqueezeFilmDamper::new(d)?.pressure(s, op.current, theta, z)
        }
        BearingSpec::Linear(_)
        | BearingSpec::Tabulated(_)
        | BearingSpec::Contact(_)
        | BearingSpec::Magnetic(_) => {
            let kind = spec.kind();
            return Err(Error::invalid(
                "bearing",
                kind,
                format!("a {kind} bearing has no film pressure"),
            ));
        }
        BearingSpec::Finite(b) => {
            return pressures(spec, s, speed, &[theta], z)
                .map(|p| p[0])
                .map_err(|e| e.within(&b.name()))
        }
    };
    if !(theta.is_finite() && z.is_finite()) {
        return Err(Error::invalid(
            "theta/z",
            format!("{theta}/{z}"),
            "must be finite",
        ));
    }
    if z.abs() > 0.5 * length {
        return Err(Error::invalid(
            "z",
            z,
            format!("must lie within +-L/2 = {}", 0.5 * length),
        ));
    }
    let (sn, cs) = theta.sin_cos();
    let h = c - s.x * cs - s.y * sn;
    let dh_dtheta = s.x * sn - s.y * cs;
    let dh_dt = -s.vx * cs - s.vy * sn;
    let p = 3.0 * mu(h) / (h * h * h)
        * (z * z - 0.25 * length * length)
        * (speed * dh_dtheta + 2.0 * dh_dt);
    Ok(p.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::finite::{Cavitation, FiniteBearingSpec};
    use crate::model::ShortBearingSpec;

    #[test]
    fn midplane_pressure_integrates_to_the_force() {
        let spec = ShortBearingSpec {
            node: 0,
            support: None,
            radius: 0.02,
            length: 0.015,
            clearance: 1e-4,
            viscosity: 0.05,
        };
        let b = BearingSpec::Short(spec);
        let s = JournalState {
            x: 3e-5,
            y: -4e-5,
            vx: 1e-3,
            vy: 2e-3,
        };
        let w = 300.0;
        // the z-profile is parabolic: integral over z = (2/3) L p(z = 0)
        let n = 20000;
        let (mut fx, mut fy) = (0.0, 0.0);
        for k in 0..n {
            let t = (k as f64 + 0.5) * std::f64::consts::TAU / n as f64;
            let p = pressure(&b, &s, w, t, 0.0).unwrap() * 2.0 / 3.0 * spec.length;
            fx -= spec.radius * p * t.cos() * std::f64::consts::TAU / n as f64;
            fy -= spec.radius * p * t.sin() * std::f64::consts::TAU / n as f64;
        }
        let f = ShortBearing::new(&spec).unwrap().force(&s, w).unwrap();
        assert!(
            (fx - f[0]).abs() < 1e-6 * f[0].abs().max(f[1].abs()),
            "{fx} {}",
            f[0]
        );
        assert!(
            (fy - f[1]).abs() < 1e-6 * f[0].abs().max(f[1].abs()),
            "{fy} {}",
            f[1]
        );
    }

    #[test]
    fn finite_pressure_integrates_to_the_force() {
        // -R int int p (cos, sin) dtheta dz over the whole film (midpoint rule on a grid four
        // times finer than the solver's) against the force the bearing reports
        for cav in [Cavitation::Reynolds, Cavitation::Gumbel] {
            let mut spec = FiniteBearingSpec::plain(0, 0.0115, 0.014, 0.42e-3, 0.2);
            spec.cavitation = cav;
            let b = BearingSpec::Finite(spec.clone());
            let c = spec.clearance;
            let s = JournalState {
                x: 0.3 * c,
                y: -0.5 * c,
                vx: 0.02 * c * 300.0,
                vy: 0.01 * c * 300.0,
            };
            let w = 300.0;
            let (nt, nz) = (4 * spec.n_theta, 4 * spec.n_z);
            let th: Vec<f64> = (0..nt)
                .map(|k| (k as f64 + 0.5) * std::f64::consts::TAU / nt as f64)
                .collect();
            let (dt, dz) = (std::f64::consts::TAU / nt as f64, spec.length / nz as f64);
            let (mut fx, mut fy) = (0.0, 0.0);
            for k in 0..nz {
                let z = -0.5 * spec.length + (k as f64 + 0.5) * dz;
                let p = pressures(&b, &s, w, &th, z).unwrap();
                for (t, p) in th.iter().zip(p) {
                    assert!(p >= 0.0);
                    fx -= spec.radius * p * t.cos() * dt * dz;
                    fy -= spec.radius * p * t.sin() * dt * dz;
                }
            }
            let f = FiniteBearing::direct(&spec).unwrap().force(&s, w).unwrap();
            let err = (fx - f[0]).hypot(fy - f[1]) / f[0].hypot(f[1]);
            assert!(err < 5e-3, "{cav:?}: {err:e} ({fx}, {fy}) vs {f:?}");
            // one point equals the batch, z beyond the film and NaN are refused
            let one = pressure(&b, &s, w, th[5], 0.001).unwrap();
            assert_eq!(one, pressures(&b, &s, w, &th[5..6], 0.001).unwrap()[0]);
            assert!(
                matches!(pressure(&b, &s, w, 0.0, 0.008), Err(Error::InvalidModel { field, .. }) if field == "z")
            );
            assert!(
                matches!(pressure(&b, &s, w, f64::NAN, 0.0), Err(Error::InvalidModel { field, .. }) if field == "theta")
            );
        }
    }
}
