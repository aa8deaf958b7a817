//! Linear bearing or seal with coefficients tabulated over the shaft speed W:
//! `F = -K(W) q - C(W) q'` on the journal (the mass coefficients, constant, are in M).
//!
//! The integrator runs it like a film, with the instantaneous speed: Jacobian `-K(W)`, `-C(W)`.
//! The tables are interpolated by PCHIP (Fritsch and Carlson 1980, with the slopes of Fritsch
//! and Butland 1984 and the three-point end slopes of Moler, *Numerical Computing with MATLAB*,
//! 2004, sec. 3.6: SciPy's `PchipInterpolator`), which passes through the points, is monotone
//! between monotone data and does not overshoot; outside the speed range either linearly from
//! the end slopes (as ROSS does) or clamped.

use super::{check_state, Bearing, ForceJacobian, JournalState};
use crate::error::{Error, Result};
use crate::model::{Extrapolation, Interpolation, TabulatedBearingSpec};

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// One-sided three-point end slope, limited to keep the shape (Moler's `pchiptx`).
fn edge_slope(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if sign(d) != sign(m0) {
        0.0
    } else if sign(m0) != sign(m1) && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

/// Slopes of the PCHIP interpolant of (x, y) at the points (x strictly increasing, 2+ points).
pub fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let m: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![m[0], m[0]];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (m[k - 1], m[k]);
        if sign(a) != sign(b) || a == 0.0 || b == 0.0 {
            continue;
        }
        let (w1, w2) = (2.0 * h[k] + h[k - 1], h[k] + 2.0 * h[k - 1]);
        d[k] = (w1 + w2) / (w1 / a + w2 / b);
    }
    d[0] = edge_slope(h[0], h[1], m[0], m[1]);
    d[n - 1] = edge_slope(h[n - 2], h[n - 3], m[n - 2], m[n - 3]);
    d
}

/// `N` coefficient tables over one speed axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Tables<const N: usize> {
    x: Vec<f64>,
    y: Vec<[f64; N]>,
    /// slopes at the points (PCHIP, or the secants for linear interpolation)
    d: Vec<[f64; N]>,
    interpolation: Interpolation,
    extrapolation: Extrapolation,
}

impl<const N: usize> Tables<N> {
    /// Tables with values `y[point][column]` at the strictly increasing speeds `x`.
    pub fn new(
        x: Vec<f64>,
        y: Vec<[f64; N]>,
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Self {
        let n = x.len();
        let mut d = vec![[0.0; N]; n];
        if n >= 2 {
            for c in 0..N {
                let col: Vec<f64> = y.iter().map(|r| r[c]).collect();
                let s = match interpolation {
                    Interpolation::Pchip => pchip_slopes(&x, &col),
                    // a linear table extrapolates with its end segments
                    Interpolation::Linear => {
                        let mut s = vec![0.0; n];
                        s[0] = (col[1] - col[0]) / (x[1] - x[0]);
                        s[n - 1] = (col[n - 1] - col[n - 2]) / (x[n - 1] - x[n - 2]);
                        s
                    }
                };
                for (k, v) in s.into_iter().enumerate() {
                    d[k][c] = v;
                }
            }
        }
        Tables {
            x,
            y,
            d,
            interpolation,
            extrapolation,
        }
    }

    /// The values at speed `w`.
    pub fn eval(&self, w: f64) -> [f64; N] {
        let n = self.x.len();
        if n == 1 {
            return self.y[0];
        }
        let (x0, xn) = (self.x[0], self.x[n - 1]);
        if w < x0 || w > xn {
            let (k, dx) = if w < x0 { (0, w - x0) } else { (n - 1, w - xn) };
            return match self.extrapolation {
                Extrapolation::Clamp => self.y[k],
                Extrapolation::Linear => std::array::from_fn(|c| self.y[k][c] + self.d[k][c] * dx),
            };
        }
        // interval [x_k, x_k+1] holding w
        let k = (self.x.partition_point(|&xi| xi <= w).max(1) - 1).min(n - 2);
        let h = self.x[k + 1] - self.x[k];
        let s = (w - self.x[k]) / h;
        let (y0, y1) = (&self.y[k], &self.y[k + 1]);
        match self.interpolation {
            Interpolation::Linear => std::array::from_fn(|c| y0[c] + s * (y1[c] - y0[c])),
            Interpolation::Pchip => {
                let (d0, d1) = (&self.d[k], &self.d[k + 1]);
                let t = 1.0 - s;
                let (h00, h10, h01, h11) = (
                    (1.0 + 2.0 * s) * t * t,
                    s * t * t,
                    s * s * (3.0 - 2.0 * s),
                    -s * s * t,
                );
                std::array::from_fn(|c| {
                    h00 * y0[c] + h10 * h * d0[c] + h01 * y1[c] + h11 * h * d1[c]
                })
            }
        }
    }
}

/// The force law of a [`TabulatedBearingSpec`].
#[derive(Debug, Clone)]
pub struct TabulatedBearing {
    node: usize,
    /// kxx kxy kyx kyy cxx cxy cyx cyy over the speed
    tables: Tables<8>,
}

impl TabulatedBearing {
    /// The law of a validated spec.
    pub fn new(spec: &TabulatedBearingSpec) -> Result<Self> {
        if spec.speeds.is_empty() {
            return Err(Error::invalid(
                "speeds",
                "[]",
                "give at least one speed (rad/s)",
            ));
        }
        let tables = Tables::new(
            spec.speeds.clone(),
            spec.rows(),
            spec.interpolation,
            spec.extrapolation,
        );
        Ok(TabulatedBearing {
            node: spec.node,
            tables,
        })
    }

    /// kxx kxy kyx kyy (N/m), cxx cxy cyx cyy (N s/m) at `speed` (rad/s).
    pub fn coefficients(&self, speed: f64) -> [f64; 8] {
        self.tables.eval(speed)
    }

    fn jacobian(&self, speed: f64) -> [[f64; 4]; 2] {
        let [kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy] = self.coefficients(speed);
        [[-kxx, -kxy, -cxx, -cxy], [-kyx, -kyy, -cyx, -cyy]]
    }
}

impl Bearing for TabulatedBearing {
    fn clearance(&self) -> f64 {
        f64::INFINITY
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        check_state(|| self.name(), s, speed, f64::INFINITY)?;
        let jac = self.jacobian(speed);
        let st = [s.x, s.y, s.vx, s.vy];
        let f = |r: &[f64; 4]| r.iter().zip(st.iter()).map(|(a, b)| a * b).sum::<f64>();
        Ok(ForceJacobian {
            force: [f(&jac[0]), f(&jac[1])],
            jac,
        })
    }
    fn name(&self) -> String {
        format!("tabulated bearing at node {}", self.node)
    }
    fn linear_coefficients(&self, speed: f64) -> Option<[[f64; 4]; 2]> {
        Some(self.jacobian(speed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::PerElement;

    fn table(x: &[f64], y: &[f64]) -> Tables<1> {
        Tables::new(
            x.to_vec(),
            y.iter().map(|v| [*v]).collect(),
            Interpolation::Pchip,
            Extrapolation::Linear,
        )
    }

    /// PCHIP reproduces a straight line and, through the Hermite form, its own points.
    #[test]
    fn pchip_is_exact_on_lines_and_through_points() {
        let x = [0.0, 100.0, 250.0, 400.0, 1000.0];
        let y: Vec<f64> = x.iter().map(|v| 3e6 + 2e4 * v).collect();
        let t = table(&x, &y);
        for w in [0.0, 37.0, 100.0, 180.0, 999.0, 1000.0, -50.0, 1300.0] {
            let want = 3e6 + 2e4 * w;
            assert!(
                (t.eval(w)[0] - want).abs() < 1e-9 * want.abs(),
                "{w}: {} vs {want}",
                t.eval(w)[0]
            );
        }
        let y = [1.0, 4.0, 2.0, 2.0, 7.0];
        let t = table(&x, &y);
        for (xi, yi) in x.iter().zip(y) {
            assert!((t.eval(*xi)[0] - yi).abs() < 1e-15);
        }
    }

    /// Monotone data give a monotone interpolant without overshoot, also next to a plateau.
    #[test]
    fn pchip_is_monotone_and_does_not_overshoot() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.0, 0.1, 0.1, 0.2, 5.0, 5.1];
        let t = table(&x, &y);
        let mut prev = f64::NEG_INFINITY;
        for i in 0..=5000 {
            let w = 5.0 * i as f64 / 5000.0;
            let v = t.eval(w)[0];
            assert!(v >= prev - 1e-15, "not monotone at {w}");
            assert!((0.0..=5.1).contains(&v));
            prev = v;
        }
        // flat between equal points
        assert!((t.eval(1.5)[0] - 0.1).abs() < 1e-15);
    }

    /// Clamped extrapolation holds the end values; linear continues with the end slopes.
    #[test]
    fn extrapolation_options() {
        let x = vec![0.0, 500.0, 1000.0];
        let y = vec![[1e7], [1.5e7], [2.5e7]];
        let lin = Tables::new(
            x.clone(),
            y.clone(),
            Interpolation::Pchip,
            Extrapolation::Linear,
        );
        let clamp = Tables::new(
            x.clone(),
            y.clone(),
            Interpolation::Pchip,
            Extrapolation::Clamp,
        );
        assert_eq!(clamp.eval(2000.0)[0], 2.5e7);
        assert_eq!(clamp.eval(-10.0)[0], 1e7);
        // end slope of the interpolant by differences inside the range
        let h = 1e-3;
        let slope = (lin.eval(1000.0)[0] - lin.eval(1000.0 - h)[0]) / h;
        assert!((lin.eval(1500.0)[0] - (2.5e7 + 500.0 * slope)).abs() < 1e-6 * 2.5e7);
        let linear = Tables::new(x, y, Interpolation::Linear, Extrapolation::Linear);
        assert!((linear.eval(750.0)[0] - 2e7).abs() < 1e-6);
        assert!((linear.eval(1500.0)[0] - 3.5e7).abs() < 1e-6);
    }

    fn spec() -> TabulatedBearingSpec {
        TabulatedBearingSpec {
            node: 3,
            support: None,
            speeds: vec![0.0, 300.0, 600.0, 1200.0],
            kxx: PerElement::Each(vec![1e7, 1.3e7, 1.8e7, 3e7]),
            kxy: PerElement::Each(vec![0.0, 2e6, 5e6, 1.2e7]),
            kyx: PerElement::Each(vec![0.0, -2e6, -5e6, -1.2e7]),
            kyy: PerElement::One(2e7),
            cxx: PerElement::Each(vec![5e3, 4e3, 3.5e3, 3e3]),
            cxy: PerElement::One(100.0),
            cyx: PerElement::One(-100.0),
            cyy: PerElement::Each(vec![6e3, 5e3, 4.5e3, 4e3]),
            mxx: 1.5,
            mxy: 0.0,
            myx: 0.0,
            myy: 1.5,
            interpolation: Interpolation::Pchip,
            extrapolation: Extrapolation::Linear,
        }
    }

    /// The force is -K(W) q - C(W) v and the Jacobian matches central differences.
    #[test]
    fn force_and_jacobian_against_differences() {
        let b = TabulatedBearing::new(&spec()).unwrap();
        let s = JournalState {
            x: 2e-5,
            y: -3e-5,
            vx: 1e-3,
            vy: 4e-4,
        };
        for w in [0.0, 150.0, 450.0, 1100.0, 1500.0] {
            let fj = b.force_jacobian(&s, w).unwrap();
            let [kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy] = b.coefficients(w);
            let fx = -(kxx * s.x + kxy * s.y + cxx * s.vx + cxy * s.vy);
            let fy = -(kyx * s.x + kyy * s.y + cyx * s.vx + cyy * s.vy);
            assert!(
                (fj.force[0] - fx).abs() < 1e-12 * fx.abs()
                    && (fj.force[1] - fy).abs() < 1e-12 * fy.abs()
            );
            let st = [s.x, s.y, s.vx, s.vy];
            for j in 0..4 {
                let h = 1e-6 * st[j].abs();
                let (mut p, mut m) = (st, st);
                p[j] += h;
                m[j] -= h;
                let at = |v: [f64; 4]| {
                    b.force(
                        &JournalState {
                            x: v[0],
                            y: v[1],
                            vx: v[2],
                            vy: v[3],
                        },
                        w,
                    )
                    .unwrap()
                };
                let (fp, fm) = (at(p), at(m));
                for i in 0..2 {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    assert!(
                        (fd - fj.jac[i][j]).abs() <= 1e-6 * fj.jac[i][j].abs().max(1.0),
                        "w {w} d{i}/d{j}: {fd} vs {}",
                        fj.jac[i][j]
                    );
                }
            }
            assert_eq!(b.linear_coefficients(w), Some(fj.jac));
        }
        // at a knot the coefficients are the table's
        assert_eq!(b.coefficients(600.0)[0], 1.8e7);
        assert!(b.force(&JournalState { x: f64::NAN, ..s }, 100.0).is_err());
        assert!(b.force(&s, f64::INFINITY).is_err());
    }
}
