//! Film pressure of the short and MR bearings at a point of the film, for plots and checks: the
//! same short-bearing solution the forces integrate, with the local apparent viscosity.

use super::mr::MrBearing;
use super::short::ShortBearing;
use super::{Bearing, JournalState};
use crate::error::{Error, Result};
use crate::model::BearingSpec;

/// Gauge pressure (Pa) at angle `theta` (rad, from +x towards +y) and axial position `z` (m, from
/// the bearing mid-plane), with the Gumbel condition (negative pressures set to zero).
pub fn pressure(spec: &BearingSpec, s: &JournalState, speed: f64, theta: f64, z: f64) -> Result<f64> {
    let (c, length, mu): (f64, f64, Box<dyn Fn(f64) -> f64>) = match spec {
        BearingSpec::Short(b) => {
            let law = ShortBearing::new(b)?;
            law.force(s, speed)?; // validates the state (contact, non-finite values)
            let mu = b.viscosity;
            (b.clearance, b.length, Box::new(move |_h| mu))
        }
        BearingSpec::Mr(b) => {
            let law = MrBearing::new(b)?;
            law.force(s, speed)?;
            (b.clearance, b.length, Box::new(move |h| law.apparent_viscosity(h, speed)))
        }
        BearingSpec::Linear(_) | BearingSpec::Tabulated(_) => {
            let kind = spec.kind();
            return Err(Error::invalid("bearing", kind, format!("a {kind} bearing has no film pressure")));
        }
    };
    if !(theta.is_finite() && z.is_finite()) {
        return Err(Error::invalid("theta/z", format!("{theta}/{z}"), "must be finite"));
    }
    if z.abs() > 0.5 * length {
        return Err(Error::invalid("z", z, format!("must lie within +-L/2 = {}", 0.5 * length)));
    }
    let (sn, cs) = theta.sin_cos();
    let h = c - s.x * cs - s.y * sn;
    let dh_dtheta = s.x * sn - s.y * cs;
    let dh_dt = -s.vx * cs - s.vy * sn;
    let p = 3.0 * mu(h) / (h * h * h) * (z * z - 0.25 * length * length) * (speed * dh_dtheta + 2.0 * dh_dt);
    Ok(p.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ShortBearingSpec;

    #[test]
    fn midplane_pressure_integrates_to_the_force() {
        let spec = ShortBearingSpec { node: 0, support: None, radius: 0.02, length: 0.015, clearance: 1e-4, viscosity: 0.05 };
        let b = BearingSpec::Short(spec);
        let s = JournalState { x: 3e-5, y: -4e-5, vx: 1e-3, vy: 2e-3 };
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
        assert!((fx - f[0]).abs() < 1e-6 * f[0].abs().max(f[1].abs()), "{fx} {}", f[0]);
        assert!((fy - f[1]).abs() < 1e-6 * f[0].abs().max(f[1].abs()), "{fy} {}", f[1]);
    }
}
