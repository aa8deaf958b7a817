//! Poincare sections and peak sampling of recorded responses.
//!
//! A steady response is recorded at the integrator's steps; the section points are taken where the
//! shaft angle crosses `phi0 + 2 pi k`, by cubic Hermite interpolation between the two steps that
//! bracket the crossing (positions and velocities are both known at the steps, so the
//! interpolation is as accurate as the integration itself).

/// Cubic Hermite interpolation on [t0, t1] at fraction s in [0, 1] with values and derivatives.
#[inline]
pub fn hermite(s: f64, h: f64, y0: f64, d0: f64, y1: f64, d1: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * y0
        + (s3 - 2.0 * s2 + s) * h * d0
        + (-2.0 * s3 + 3.0 * s2) * y1
        + (s3 - s2) * h * d1
}

/// One sampled point of a section: time and the sampled coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionPoint {
    pub time: f64,
    pub values: Vec<f64>,
}

/// Indices and fractions where `phi` (non-decreasing) crosses `phi0 + 2 pi k`.
///
/// Returns `(i, s)` pairs: the crossing lies between samples i and i + 1 at fraction s.
pub fn angle_crossings(phi: &[f64], phi0: f64) -> Vec<(usize, f64)> {
    let two_pi = std::f64::consts::TAU;
    // The revolution count of every sample is computed once, so a crossing that falls (to
    // rounding) on a sample is reported exactly once.
    let rev = |p: f64| ((p - phi0) / two_pi).floor();
    let mut out = Vec::new();
    for i in 0..phi.len().saturating_sub(1) {
        let (a, b) = (phi[i], phi[i + 1]);
        if b <= a {
            continue;
        }
        let (ka, kb) = (rev(a), rev(b));
        let mut k = ka + 1.0;
        while k <= kb {
            let target = phi0 + two_pi * k;
            out.push((i, ((target - a) / (b - a)).clamp(0.0, 1.0)));
            k += 1.0;
        }
    }
    out
}

/// The crossings of a record that spans `revs` whole revolutions from its first sample: the
/// first `revs` crossings after it. The accumulated shaft angle can fall short of the record's
/// last crossing by rounding when the record starts just past a crossing (a sweep continued
/// from the previous point's final state starts there); that crossing, less than a thousandth
/// of a step past the end, is then taken at the last sample instead of being lost.
pub fn revolution_crossings(phi: &[f64], phi0: f64, revs: usize) -> Vec<(usize, f64)> {
    let mut out = angle_crossings(phi, phi0);
    out.truncate(revs);
    let n = phi.len();
    if out.len() + 1 == revs && n >= 2 {
        let two_pi = std::f64::consts::TAU;
        let (a, b) = (phi[n - 2], phi[n - 1]);
        let last = phi0 + two_pi * (((phi[0] - phi0) / two_pi).floor() + revs as f64);
        if b > a && last > b && last - b <= 1e-3 * (b - a) {
            out.push((n - 2, 1.0));
        }
    }
    out
}

/// Sample signals `y` (each with derivative `dy`) on a time grid at the crossings of phi.
///
/// The fraction along phi is mapped to time assuming the speed is constant over one step (the
/// step is much shorter than a revolution); `y[j][i]` is signal j at step i.
pub fn poincare(
    time: &[f64],
    phi: &[f64],
    phi0: f64,
    y: &[&[f64]],
    dy: &[&[f64]],
) -> Vec<SectionPoint> {
    sample_at(time, &angle_crossings(phi, phi0), y, dy)
}

/// [`poincare`] of a record of `revs` whole revolutions: one point per revolution
/// ([`revolution_crossings`]).
pub fn poincare_revs(
    time: &[f64],
    phi: &[f64],
    phi0: f64,
    revs: usize,
    y: &[&[f64]],
    dy: &[&[f64]],
) -> Vec<SectionPoint> {
    sample_at(time, &revolution_crossings(phi, phi0, revs), y, dy)
}

fn sample_at(
    time: &[f64],
    crossings: &[(usize, f64)],
    y: &[&[f64]],
    dy: &[&[f64]],
) -> Vec<SectionPoint> {
    crossings
        .iter()
        .copied()
        .map(|(i, s)| {
            let h = time[i + 1] - time[i];
            SectionPoint {
                time: time[i] + s * h,
                values: y
                    .iter()
                    .zip(dy.iter())
                    .map(|(yj, dj)| hermite(s, h, yj[i], dj[i], yj[i + 1], dj[i + 1]))
                    .collect(),
            }
        })
        .collect()
}

/// Local maxima of a sampled signal, refined by a parabola through the three samples around
/// each maximum. Returns (time, value) pairs.
pub fn local_maxima(time: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..y.len().saturating_sub(1) {
        let (a, b, c) = (y[i - 1], y[i], y[i + 1]);
        if b > a && b >= c {
            let den = a - 2.0 * b + c;
            let (dt, val) = if den < 0.0 {
                let p = 0.5 * (a - c) / den;
                (p, b - 0.25 * (a - c) * p)
            } else {
                (0.0, b)
            };
            let h = 0.5 * (time[i + 1] - time[i - 1]);
            out.push((time[i] + dt * h, val));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn hermite_is_exact_for_cubics() {
        let f = |t: f64| 1.0 + 2.0 * t - 0.5 * t * t + 0.3 * t * t * t;
        let df = |t: f64| 2.0 - t + 0.9 * t * t;
        let (t0, t1) = (0.3, 0.8);
        for s in [0.0, 0.25, 0.5, 0.9, 1.0] {
            let v = hermite(s, t1 - t0, f(t0), df(t0), f(t1), df(t1));
            assert!((v - f(t0 + s * (t1 - t0))).abs() < 1e-14);
        }
    }

    #[test]
    fn crossings_once_per_revolution() {
        let w = 100.0;
        let dt = 1e-4;
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * dt).collect();
        let phi: Vec<f64> = t.iter().map(|t| w * t).collect();
        let c = angle_crossings(&phi, 0.5);
        let revs = ((phi.last().unwrap() - 0.5) / TAU).floor() as usize + 1;
        assert_eq!(c.len(), revs);
        for (k, (i, s)) in c.iter().enumerate() {
            let p = phi[*i] + s * (phi[i + 1] - phi[*i]);
            assert!((p - (0.5 + TAU * k as f64)).abs() < 1e-9);
        }
    }

    #[test]
    fn crossings_on_samples_are_reported_once() {
        // 64 steps per revolution: every 64th sample lies on a crossing up to rounding
        let dphi = TAU / 64.0;
        let phi: Vec<f64> = (0..64 * 40 + 1)
            .map(|i| 40.0 * TAU + i as f64 * dphi)
            .collect();
        let c = angle_crossings(&phi, 0.0);
        assert!(c.len() == 40 || c.len() == 41, "{}", c.len());
        for w in c.windows(2) {
            let t0 = w[0].0 as f64 + w[0].1;
            let t1 = w[1].0 as f64 + w[1].1;
            assert!((t1 - t0 - 64.0).abs() < 1e-6, "{t0} {t1}");
        }
    }

    #[test]
    fn poincare_of_a_synchronous_signal_is_one_point() {
        let w = 50.0;
        let dt = 2e-4;
        let t: Vec<f64> = (0..20000).map(|i| i as f64 * dt).collect();
        let phi: Vec<f64> = t.iter().map(|t| w * t).collect();
        let x: Vec<f64> = t.iter().map(|t| (w * t + 0.3).cos()).collect();
        let vx: Vec<f64> = t.iter().map(|t| -w * (w * t + 0.3).sin()).collect();
        let pts = poincare(&t, &phi, 0.0, &[&x], &[&vx]);
        assert_eq!(pts.len(), 31); // phi runs over [0, 200) rad: crossings after the start, at 2 pi .. 31 * 2 pi
        for p in &pts {
            assert!((p.values[0] - 0.3f64.cos()).abs() < 1e-8, "{}", p.values[0]);
        }
    }

    #[test]
    fn maxima_refined_by_parabola() {
        let dt = 1e-3;
        let t: Vec<f64> = (0..5000).map(|i| i as f64 * dt).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (7.0 * t).sin()).collect();
        let m = local_maxima(&t, &y);
        assert!(m.len() >= 5);
        for (tm, v) in m {
            assert!((v - 2.0).abs() < 1e-6);
            let phase = (7.0 * tm - std::f64::consts::FRAC_PI_2).rem_euclid(TAU);
            assert!(phase.min(TAU - phase) < 1e-5);
        }
    }

    #[test]
    fn a_record_of_whole_revolutions_keeps_its_last_crossing_through_rounding() {
        let tau = std::f64::consts::TAU;
        let spr = 16;
        let revs = 2;
        // started just past a crossing, the accumulated angle ends a rounding short of the last
        let start = 12.0 * tau + 1e-13;
        let mut phi = vec![start];
        for _ in 0..revs * spr {
            let p = *phi.last().unwrap();
            phi.push(p + tau / spr as f64);
        }
        let n = phi.len();
        phi[n - 1] = 14.0 * tau - 1e-12;
        assert_eq!(angle_crossings(&phi, 0.0).len(), revs - 1);
        let c = revolution_crossings(&phi, 0.0, revs);
        assert_eq!(c.len(), revs);
        assert_eq!(c[revs - 1], (n - 2, 1.0));
        // a record that ends well short of the crossing does not get it
        phi[n - 1] = 14.0 * tau - 1e-2;
        assert_eq!(revolution_crossings(&phi, 0.0, revs).len(), revs - 1);
        // never more than one point per revolution
        let full: Vec<f64> = (0..=40).map(|k| k as f64 * tau / 8.0 - 1e-9).collect();
        assert_eq!(revolution_crossings(&full, 0.0, 3).len(), 3);
    }
}
