//! Speed profiles: constant, ramp, tabulated. The speed is piecewise linear in time (constant
//! outside the given range), so the shaft angle phi(t) = integral_0^t speed is exact (piecewise
//! quadratic). Speeds in rad/s, accelerations in rad/s^2, angles in rad, times in s.

use crate::error::{Error, Result};

/// Shaft speed as a function of time.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// Constant speed, rad/s.
    Constant(f64),
    /// Linear change from `start_speed` at `start_time` to `end_speed` at `end_time`, constant
    /// before and after (rad/s, s).
    Ramp {
        start_speed: f64,
        end_speed: f64,
        start_time: f64,
        end_time: f64,
    },
    /// Piecewise-linear interpolation of (times, speeds), constant outside `[times[0],
    /// times[last]]`. Times strictly increasing (s), speeds in rad/s.
    Tabulated { times: Vec<f64>, speeds: Vec<f64> },
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "must be finite"))
    }
}

impl SpeedProfile {
    /// A validated tabulated profile.
    pub fn tabulated(times: Vec<f64>, speeds: Vec<f64>) -> Result<Self> {
        let p = SpeedProfile::Tabulated { times, speeds };
        p.validate()?;
        Ok(p)
    }

    /// Check the parameters: finite values, a ramp with end_time > start_time, a table with
    /// matching lengths, at least one point and strictly increasing times.
    pub fn validate(&self) -> Result<()> {
        match self {
            SpeedProfile::Constant(w) => finite("speed", *w),
            SpeedProfile::Ramp {
                start_speed,
                end_speed,
                start_time,
                end_time,
            } => {
                finite("start_speed", *start_speed)?;
                finite("end_speed", *end_speed)?;
                finite("start_time", *start_time)?;
                finite("end_time", *end_time)?;
                if end_time <= start_time {
                    return Err(Error::invalid(
                        "end_time",
                        end_time,
                        format!("must be > start_time = {start_time}"),
                    ));
                }
                Ok(())
            }
            SpeedProfile::Tabulated { times, speeds } => {
                if times.is_empty() {
                    return Err(Error::invalid(
                        "times",
                        "[]",
                        "at least one point is needed",
                    ));
                }
                if times.len() != speeds.len() {
                    return Err(Error::invalid(
                        "speeds",
                        format!("{} values", speeds.len()),
                        format!("must have the length of times ({})", times.len()),
                    ));
                }
                for (i, (&t, &w)) in times.iter().zip(speeds).enumerate() {
                    finite(&format!("times[{i}]"), t)?;
                    finite(&format!("speeds[{i}]"), w)?;
                    if i > 0 && t <= times[i - 1] {
                        return Err(Error::invalid(
                            format!("times[{i}]"),
                            t,
                            format!(
                                "times must be strictly increasing (times[{}] = {})",
                                i - 1,
                                times[i - 1]
                            ),
                        ));
                    }
                }
                Ok(())
            }
        }
    }

    /// Largest |speed| of the profile, rad/s.
    pub fn max_speed(&self) -> f64 {
        match self {
            SpeedProfile::Constant(w) => w.abs(),
            SpeedProfile::Ramp {
                start_speed,
                end_speed,
                ..
            } => start_speed.abs().max(end_speed.abs()),
            SpeedProfile::Tabulated { speeds, .. } => {
                speeds.iter().fold(0.0, |m: f64, w| m.max(w.abs()))
            }
        }
    }

    /// A precomputed evaluator (cumulative integrals at the knots, binary search per call),
    /// for evaluation at every time step.
    pub fn evaluator(&self) -> ProfileEvaluator {
        let (times, speeds) = match self {
            SpeedProfile::Constant(w) => (vec![0.0], vec![*w]),
            SpeedProfile::Ramp {
                start_speed,
                end_speed,
                start_time,
                end_time,
            } => (vec![*start_time, *end_time], vec![*start_speed, *end_speed]),
            SpeedProfile::Tabulated { times, speeds } => (times.clone(), speeds.clone()),
        };
        let mut cumulative = Vec::with_capacity(times.len());
        let mut acc = 0.0;
        cumulative.push(0.0);
        for i in 1..times.len() {
            acc += 0.5 * (speeds[i - 1] + speeds[i]) * (times[i] - times[i - 1]);
            cumulative.push(acc);
        }
        let mut ev = ProfileEvaluator {
            times,
            speeds,
            cumulative,
            offset: 0.0,
        };
        ev.offset = ev.antiderivative(0.0).0;
        ev
    }

    /// Evaluate (phi, speed, acceleration) at t. At a knot the acceleration is that of the
    /// segment that starts there (right limit).
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        match self {
            SpeedProfile::Constant(w) => (w * t, *w, 0.0),
            _ => self.evaluator().eval(t),
        }
    }

    /// Speed at t, rad/s.
    pub fn speed(&self, t: f64) -> f64 {
        self.eval(t).1
    }

    /// Angular acceleration at t, rad/s^2.
    pub fn acceleration(&self, t: f64) -> f64 {
        self.eval(t).2
    }

    /// Shaft angle phi(t) = integral from 0 to t of the speed, rad (phi(0) = 0).
    pub fn phi(&self, t: f64) -> f64 {
        self.eval(t).0
    }
}

/// A speed profile prepared for repeated evaluation: O(log n) per call, no allocation.
#[derive(Debug, Clone)]
pub struct ProfileEvaluator {
    times: Vec<f64>,
    speeds: Vec<f64>,
    /// integral of the speed from times[0] to times[i]
    cumulative: Vec<f64>,
    /// antiderivative at t = 0, subtracted so that phi(0) = 0
    offset: f64,
}

impl ProfileEvaluator {
    /// Antiderivative A(t) with A(times[0]) = 0, speed and acceleration at t.
    fn antiderivative(&self, t: f64) -> (f64, f64, f64) {
        let (ts, ws) = (&self.times, &self.speeds);
        let n = ts.len();
        if t <= ts[0] || n == 1 {
            return (ws[0] * (t - ts[0]), ws[0], 0.0);
        }
        if t >= ts[n - 1] {
            return (
                self.cumulative[n - 1] + ws[n - 1] * (t - ts[n - 1]),
                ws[n - 1],
                0.0,
            );
        }
        // segment i with ts[i] <= t < ts[i + 1]
        let i = ts.partition_point(|&x| x <= t) - 1;
        let slope = (ws[i + 1] - ws[i]) / (ts[i + 1] - ts[i]);
        let s = t - ts[i];
        (
            self.cumulative[i] + ws[i] * s + 0.5 * slope * s * s,
            ws[i] + slope * s,
            slope,
        )
    }

    /// (phi, speed, acceleration) at t: rad, rad/s, rad/s^2.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let (a, w, dw) = self.antiderivative(t);
        (a - self.offset, w, dw)
    }

    /// True when the speed never changes.
    pub fn is_constant(&self) -> bool {
        self.speeds.iter().all(|&w| w == self.speeds[0])
    }

    /// This evaluator for a run that starts at time `t0` (s) with the shaft at angle `phi0` (rad).
    pub fn started(self, t0: f64, phi0: f64) -> RunClock {
        RunClock { ev: self, t0, phi0 }
    }
}

/// The speed profile of one run: the profile's time is the time since the start of the run
/// (`t - t0`), and the shaft angle continues from the angle it had at the start,
/// `phi(t) = phi0 + integral from t0 to t of the speed`. A run continued from an earlier one
/// therefore keeps the unbalance and misalignment phases, whatever its speed.
#[derive(Debug, Clone)]
pub struct RunClock {
    ev: ProfileEvaluator,
    t0: f64,
    phi0: f64,
}

impl RunClock {
    /// (phi, speed, acceleration) at the absolute time t: rad, rad/s, rad/s^2.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let (p, w, dw) = self.ev.eval(t - self.t0);
        (self.phi0 + p, w, dw)
    }

    /// Start time (s) and shaft angle (rad) of the run.
    pub fn start(&self) -> (f64, f64) {
        (self.t0, self.phi0)
    }

    /// The same profile (same time origin) with the shaft at angle `phi` (rad) at time `t` (s).
    pub fn with_angle(self, t: f64, phi: f64) -> RunClock {
        let p = self.ev.eval(t - self.t0).0;
        RunClock {
            phi0: phi - p,
            ..self
        }
    }

    /// True when the speed never changes.
    pub fn is_constant(&self) -> bool {
        self.ev.is_constant()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Simpson integral of the speed from 0 to t, split at the knots so it is exact for
    /// each quadratic piece (used as an independent reference for phi).
    fn simpson_phi(p: &SpeedProfile, t: f64, knots: &[f64]) -> f64 {
        let mut pts: Vec<f64> = vec![0.0, t];
        let (lo, hi) = (t.min(0.0), t.max(0.0));
        pts.extend(knots.iter().copied().filter(|&k| k > lo && k < hi));
        pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut s = 0.0;
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let m = 64;
            let h = (b - a) / m as f64;
            let mut acc = p.speed(a) + p.speed(b);
            for k in 1..m {
                let x = a + k as f64 * h;
                acc += if k % 2 == 1 { 4.0 } else { 2.0 } * p.speed(x);
            }
            s += acc * h / 3.0;
        }
        if t < 0.0 {
            -s
        } else {
            s
        }
    }

    #[test]
    fn constant_profile() {
        let p = SpeedProfile::Constant(100.0);
        assert_eq!(p.eval(0.5), (50.0, 100.0, 0.0));
        assert_eq!(p.phi(0.0), 0.0);
    }

    #[test]
    fn ramp_phi_speed_accel() {
        let p = SpeedProfile::Ramp {
            start_speed: 10.0,
            end_speed: 110.0,
            start_time: 0.2,
            end_time: 1.2,
        };
        p.validate().unwrap();
        assert_eq!(p.phi(0.0), 0.0);
        assert_eq!(p.speed(0.1), 10.0);
        assert_eq!(p.acceleration(0.1), 0.0);
        assert!((p.speed(0.7) - 60.0).abs() < 1e-12);
        assert!((p.acceleration(0.7) - 100.0).abs() < 1e-12);
        assert_eq!(p.speed(2.0), 110.0);
        assert_eq!(p.acceleration(2.0), 0.0);
        // closed form: 10*0.2 + (10+110)/2*1 + 110*(t-1.2)
        let t = 1.7;
        let exact = 10.0 * 0.2 + 60.0 + 110.0 * 0.5;
        assert!((p.phi(t) - exact).abs() < 1e-12);
        for &t in &[0.05, 0.3, 0.9, 1.2, 1.5, 3.0] {
            let num = simpson_phi(&p, t, &[0.2, 1.2]);
            assert!(
                (p.phi(t) - num).abs() < 1e-10 * (1.0 + num.abs()),
                "t={t}: {} vs {num}",
                p.phi(t)
            );
        }
    }

    #[test]
    fn tabulated_phi_matches_quadrature() {
        let times = vec![-0.5, 0.25, 0.5, 1.0, 2.0];
        let speeds = vec![5.0, 20.0, -3.0, 40.0, 40.0];
        let p = SpeedProfile::tabulated(times.clone(), speeds).unwrap();
        assert_eq!(p.phi(0.0), 0.0);
        for &t in &[-1.0, -0.2, 0.1, 0.25, 0.3, 0.75, 1.5, 2.5] {
            let num = simpson_phi(&p, t, &times);
            assert!(
                (p.phi(t) - num).abs() < 1e-10 * (1.0 + num.abs()),
                "t={t}: {} vs {num}",
                p.phi(t)
            );
        }
        // the speed is the derivative of phi and the acceleration that of the speed
        let h = 1e-6;
        for &t in &[0.1, 0.3, 0.75, 1.5] {
            let dphi = (p.phi(t + h) - p.phi(t - h)) / (2.0 * h);
            assert!((dphi - p.speed(t)).abs() < 1e-6);
            let dw = (p.speed(t + h) - p.speed(t - h)) / (2.0 * h);
            assert!((dw - p.acceleration(t)).abs() < 1e-5);
        }
    }

    #[test]
    fn run_clock_continues_the_angle() {
        let p = SpeedProfile::Ramp {
            start_speed: 10.0,
            end_speed: 110.0,
            start_time: 0.2,
            end_time: 1.2,
        };
        let c = p.evaluator().started(5.0, 123.0);
        assert_eq!(c.eval(5.0), (123.0, 10.0, 0.0));
        let (phi, w, dw) = c.eval(5.7);
        let (p0, w0, dw0) = p.eval(0.7);
        assert!(
            (phi - 123.0 - p0).abs() < 1e-12 && (w - w0).abs() < 1e-12 && (dw - dw0).abs() < 1e-9
        );
    }

    #[test]
    fn validation_names_the_field() {
        let e = SpeedProfile::tabulated(vec![0.0, 1.0, 1.0], vec![0.0, 1.0, 2.0]).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidModel { field, .. } if field == "times[2]"),
            "{e}"
        );
        let e = SpeedProfile::tabulated(vec![0.0, f64::NAN], vec![0.0, 1.0]).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidModel { field, .. } if field == "times[1]"),
            "{e}"
        );
        let e = SpeedProfile::tabulated(vec![0.0, 1.0], vec![0.0]).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidModel { field, .. } if field == "speeds"),
            "{e}"
        );
        let e = SpeedProfile::tabulated(vec![], vec![]).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidModel { field, .. } if field == "times"),
            "{e}"
        );
        let e = SpeedProfile::Ramp {
            start_speed: 0.0,
            end_speed: 1.0,
            start_time: 1.0,
            end_time: 1.0,
        }
        .validate()
        .unwrap_err();
        assert!(
            matches!(&e, Error::InvalidModel { field, .. } if field == "end_time"),
            "{e}"
        );
        let e = SpeedProfile::Constant(f64::INFINITY)
            .validate()
            .unwrap_err();
        assert!(
            matches!(&e, Error::InvalidModel { field, .. } if field == "speed"),
            "{e}"
        );
    }
}
