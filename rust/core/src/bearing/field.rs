//! The magnetic field in the film of an MR device, from its coil: a magnetic circuit of flux tubes.
//!
//! # Model
//! The coil's magnetomotive force U = N |I| drives the flux of each flux tube (one per angle T of
//! the film) across `gaps` film gaps in series (2 for a coil between two pole rings: the flux
//! enters the journal under one pole and leaves it under the other) and along an iron path of
//! mean length l_fe and cross-section `iron_area_ratio` times the pole area of one gap:
//!
//! ```text
//! U = gaps h H_f(B) + l_fe H_fe(B / a),    a = iron_area_ratio,
//! ```
//!
//! with B the flux density in the film at the local gap h = h(T), H_f(B) and H_fe(B) the inverse
//! B-H curves of the fluid and the iron. The tubes are independent (circumferential flux in the
//! iron neglected), the same approximation as the local field of the reference paper
//! (H = I N / (2 h)), which this circuit reduces to with l_fe = 0 and a linear fluid of
//! permeability mu_0. With iron reluctance the field stays finite as h -> 0 (B -> a saturating
//! iron's limit) and with saturating curves it saturates (B -> mu_0 H + J_s).
//!
//! # Magnetic pull (Maxwell stress)
//! At constant MMF the co-energy of a tube per unit pole area is w'(h) = int_0^U B du, and
//! dw'/dh = -gaps w_f(B) exactly, whatever the iron curve, with w_f(B) = int_0^B H_f db the
//! energy density of the fluid (B^2 / (2 mu_f) for a linear fluid: the Maxwell stress on the pole
//! faces). Each gap pulls the journal surface towards the housing at T, so the force on the
//! journal is
//!
//! ```text
//! F = gaps R L_p int_0^{2 pi} w_f(B(h(T))) (cos T, sin T) dT,   h = c - x cos T - y sin T,
//! ```
//!
//! L_p the axial length of one pole face. Without iron and with a linear fluid this is
//! pi mu U^2 R L_p e / (gaps (c^2 - e^2)^(3/2)): the paper's eq. 10 with U_m = U / gaps and L the
//! total pole length gaps L_p. At e -> 0 the pull is a negative stiffness
//! k = -pi gaps R L_p dw_f/dh (h = c), for the linear circuit pi gaps R L_p B^2 / (mu (c + h')).
//!
//! # Quadrature
//! For the linear circuit B = U mu / (gaps (h + h')), h' = mu l_fe / (gaps a mu_fe), so the
//! integrand goes like 1 / (h + h')^2: the substitution 1 - e' cos phi = (1 - e'^2) /
//! (1 + e' cos psi) with e' = e / (c + h') (Sommerfeld's, on the gap h + h') turns it into a
//! trigonometric polynomial of degree 1 (degree 2 for the Jacobian), integrated exactly by the
//! periodic trapezoidal rule; saturating curves leave a smooth periodic integrand on which the
//! rule converges exponentially (h' from the initial permeabilities).

use super::ForceJacobian;
use crate::error::{Error, Result};
pub use crate::model::circuit::{BhCurve, MagneticCircuitSpec};
use std::f64::consts::PI;

/// Magnetic constant mu_0, H/m (CODATA 2018).
pub const MU0: f64 = 1.256_637_062_12e-6;
/// Most points of a tabulated B-H curve.
pub const MAX_TABLE_POINTS: usize = 4096;
/// Most film gaps of one flux tube.
pub const MAX_GAPS: u32 = 16;
/// Most trapezoidal points of the pull quadrature.
pub const MAX_PULL_POINTS: usize = 1024;
/// Trapezoidal points of the pull quadrature for a saturating circuit with iron (see the
/// convergence test; [`MagneticCircuit::default_pull_points`] picks per circuit).
pub const DEFAULT_PULL_POINTS: usize = 32;

fn bad(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Error {
    Error::invalid(field, value, reason)
}

impl BhCurve {
    /// Check the parameters; `field` prefixes the names in the error (e.g. "circuit.iron").
    pub fn validate(&self, field: &str) -> Result<()> {
        match self {
            BhCurve::Linear {
                relative_permeability: mu,
            } => {
                if !(mu.is_finite() && *mu >= 1.0) {
                    return Err(Error::invalid_number(
                        format!("{field}.relative_permeability"),
                        *mu,
                        "must be finite and >= 1",
                    ));
                }
            }
            BhCurve::FroehlichKennelly {
                relative_permeability: mu,
                saturation_polarization: js,
            } => {
                if !(mu.is_finite() && *mu > 1.0) {
                    return Err(Error::invalid_number(
                        format!("{field}.relative_permeability"),
                        *mu,
                        "must be finite and > 1",
                    ));
                }
                if !(js.is_finite() && *js > 0.0 && *js <= 10.0) {
                    return Err(Error::invalid_number(
                        format!("{field}.saturation_polarization"),
                        *js,
                        "must lie in (0, 10] T",
                    ));
                }
            }
            BhCurve::Table {
                field: h,
                flux_density: b,
            } => {
                let n = h.len();
                if n != b.len() {
                    return Err(bad(
                        &format!("{field}.flux_density"),
                        format!("{} values", b.len()),
                        format!("needs one value per field value ({n})"),
                    ));
                }
                if !(2..=MAX_TABLE_POINTS).contains(&n) {
                    return Err(bad(
                        &format!("{field}.field"),
                        format!("{n} values"),
                        format!("a table needs 2..={MAX_TABLE_POINTS} points"),
                    ));
                }
                if h[0] != 0.0 || b[0] != 0.0 {
                    return Err(bad(
                        &format!("{field}.field"),
                        format!("({}, {})", h[0], b[0]),
                        "the table must start at H = 0, B = 0",
                    ));
                }
                for i in 1..n {
                    if !(h[i].is_finite() && h[i] > h[i - 1]) {
                        return Err(Error::invalid_number(
                            format!("{field}.field[{i}]"),
                            h[i],
                            "must be finite and strictly increasing",
                        ));
                    }
                    if !(b[i].is_finite() && b[i] > b[i - 1] && b[i] <= 100.0) {
                        return Err(Error::invalid_number(
                            format!("{field}.flux_density[{i}]"),
                            b[i],
                            "must be finite, strictly increasing and <= 100 T",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Messages about questionable data (empty when none): a table that ends before saturation.
    pub fn warnings(&self, field: &str) -> Vec<String> {
        match self {
            BhCurve::Table {
                field: h,
                flux_density: b,
            } if h.len() >= 2 => {
                let n = h.len();
                let slope = (b[n - 1] - b[n - 2]) / (h[n - 1] - h[n - 2]);
                if slope > 2.0 * MU0 {
                    vec![format!(
                        "{field}: the B-H table ends at a differential permeability of {:.1} mu_0; beyond it B is continued as \
                         mu_0 H (saturated), extend the table into saturation",
                        slope / MU0
                    )]
                } else {
                    vec![]
                }
            }
            _ => vec![],
        }
    }
}

/// A compiled B-H curve, evaluated as H(B) (the form the circuit equation needs).
#[derive(Debug, Clone)]
enum Curve {
    Linear {
        mu: f64,
    },
    /// J_s, H_k and J_s / H_k = mu_0 (mu_r - 1)
    Fk {
        js: f64,
        hk: f64,
        jsk: f64,
    },
    Table(Table),
}

/// Monotone cubic H(B) through the table points, with the running integral of H dB at the nodes.
#[derive(Debug, Clone)]
struct Table {
    b: Vec<f64>,
    h: Vec<f64>,
    /// dH/dB at the nodes
    d: Vec<f64>,
    /// int_0^{b_i} H dB
    w: Vec<f64>,
}

impl Table {
    fn new(hs: &[f64], bs: &[f64]) -> Self {
        let n = bs.len();
        let sec: Vec<f64> = (0..n - 1)
            .map(|i| (hs[i + 1] - hs[i]) / (bs[i + 1] - bs[i]))
            .collect();
        let mut d = vec![0.0; n];
        // Fritsch-Carlson: harmonic-mean interior slopes (monotone), one-sided ends.
        d[0] = sec[0];
        for i in 1..n - 1 {
            let (s0, s1) = (sec[i - 1], sec[i]);
            let (w0, w1) = (
                2.0 * (bs[i + 1] - bs[i]) + (bs[i] - bs[i - 1]),
                (bs[i + 1] - bs[i]) + 2.0 * (bs[i] - bs[i - 1]),
            );
            d[i] = (w0 + w1) / (w0 / s0 + w1 / s1);
        }
        d[n - 1] = sec[n - 2];
        let mut w = vec![0.0; n];
        for i in 0..n - 1 {
            let dl = bs[i + 1] - bs[i];
            // int_0^1 of the Hermite basis: 1/2, 1/12, 1/2, -1/12
            w[i + 1] = w[i] + dl * (0.5 * (hs[i] + hs[i + 1]) + dl * (d[i] - d[i + 1]) / 12.0);
        }
        Table {
            b: bs.to_vec(),
            h: hs.to_vec(),
            d,
            w,
        }
    }

    /// (H, dH/dB, int_0^B H dB) for B >= 0.
    fn eval(&self, bb: f64) -> (f64, f64, f64) {
        let n = self.b.len();
        if bb >= self.b[n - 1] {
            let db = bb - self.b[n - 1];
            let h = self.h[n - 1] + db / MU0;
            return (
                h,
                1.0 / MU0,
                self.w[n - 1] + self.h[n - 1] * db + 0.5 * db * db / MU0,
            );
        }
        let i = self
            .b
            .partition_point(|&v| v <= bb)
            .saturating_sub(1)
            .min(n - 2);
        let dl = self.b[i + 1] - self.b[i];
        let t = (bb - self.b[i]) / dl;
        let (t2, t3) = (t * t, t * t * t);
        let (h0, h1, m0, m1) = (self.h[i], self.h[i + 1], self.d[i] * dl, self.d[i + 1] * dl);
        let h = (2.0 * t3 - 3.0 * t2 + 1.0) * h0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * h1
            + (t3 - t2) * m1;
        let dh = ((6.0 * t2 - 6.0 * t) * h0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * h1
            + (3.0 * t2 - 2.0 * t) * m1)
            / dl;
        let t4 = t2 * t2;
        let int = dl
            * ((0.5 * t4 - t3 + t) * h0
                + (0.25 * t4 - 2.0 / 3.0 * t3 + 0.5 * t2) * m0
                + (-0.5 * t4 + t3) * h1
                + (0.25 * t4 - t3 / 3.0) * m1);
        (h, dh, self.w[i] + int)
    }
}

/// x - ln(1 + x) for x >= 0, without cancellation at small x.
fn x_minus_ln1p(x: f64) -> f64 {
    if x < 1e-2 {
        // alternating series: sum_{k >= 2} (-1)^k x^k / k, truncated after x^9 (error < x^10 / 10)
        let mut term = x * x;
        let mut s = 0.0;
        for k in 2..=9 {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            s += sign * term / k as f64;
            term *= x;
        }
        s
    } else {
        x - x.ln_1p()
    }
}

impl Curve {
    fn new(c: &BhCurve) -> Self {
        match c {
            BhCurve::Linear {
                relative_permeability,
            } => Curve::Linear {
                mu: MU0 * relative_permeability,
            },
            BhCurve::FroehlichKennelly {
                relative_permeability,
                saturation_polarization,
            } => {
                let js = *saturation_polarization;
                let jsk = MU0 * (relative_permeability - 1.0);
                Curve::Fk {
                    js,
                    hk: js / jsk,
                    jsk,
                }
            }
            BhCurve::Table {
                field,
                flux_density,
            } => Curve::Table(Table::new(field, flux_density)),
        }
    }

    /// Permeability dB/dH at H = 0, H/m.
    fn initial_permeability(&self) -> f64 {
        match self {
            Curve::Linear { mu } => *mu,
            Curve::Fk { jsk, .. } => MU0 + jsk,
            Curve::Table(t) => 1.0 / t.d[0],
        }
    }

    /// Affine lower bounds H(B) >= alpha B + beta (B >= 0) of a saturating curve: the initial
    /// tangent and, for Froehlich-Kennelly, the saturation asymptote B = mu_0 H + J_s.
    fn lower_bounds(&self) -> ([(f64, f64); 2], usize) {
        match self {
            Curve::Fk { js, .. } => (
                [
                    (1.0 / self.initial_permeability(), 0.0),
                    (1.0 / MU0, -js / MU0),
                ],
                2,
            ),
            _ => ([(1.0 / self.initial_permeability(), 0.0), (0.0, 0.0)], 1),
        }
    }

    /// (H, dH/dB) at B >= 0.
    #[inline]
    fn h_of_b(&self, b: f64) -> (f64, f64) {
        match self {
            Curve::Linear { mu } => (b / mu, 1.0 / mu),
            Curve::Fk { js, hk, jsk } => {
                // mu_0 H^2 + q H - B H_k = 0, q = mu_0 H_k + J_s - B; the positive root, written
                // without cancellation for either sign of q.
                let q = MU0 * hk + js - b;
                let disc = (q * q + 4.0 * MU0 * b * hk).sqrt();
                let h = if q > 0.0 {
                    2.0 * b * hk / (q + disc)
                } else {
                    (disc - q) / (2.0 * MU0)
                };
                let r = hk / (h + hk);
                // dB/dH = mu_0 + J_s H_k / (H + H_k)^2
                (h, 1.0 / (MU0 + jsk * r * r))
            }
            Curve::Table(t) => {
                let (h, d, _) = t.eval(b);
                (h, d)
            }
        }
    }

    /// Energy density w(B) = int_0^B H db (J/m^3) at B >= 0 with h = H(B) already known.
    fn energy_at(&self, b: f64, h: f64) -> f64 {
        match self {
            Curve::Linear { mu } => 0.5 * b * b / mu,
            Curve::Fk { js, hk, .. } => {
                // w = B H - w'(H), co-energy w' = mu_0 H^2 / 2 + J_s H_k (x - ln(1 + x)), x = H / H_k;
                // B H - mu_0 H^2 / 2 - J_s H^2/(H + H_k) collects the cancelling terms.
                let x = h / hk;
                let coenergy_fk = js * hk * x_minus_ln1p(x);
                0.5 * MU0 * h * h + js * h * x / (1.0 + x) - coenergy_fk
            }
            Curve::Table(t) => t.eval(b).2,
        }
    }

    /// B(H) for H >= 0 (by inversion for tables).
    fn b_of_h(&self, h: f64) -> f64 {
        match self {
            Curve::Linear { mu } => mu * h,
            Curve::Fk { js, hk, .. } => MU0 * h + js * h / (h + hk),
            Curve::Table(_) => {
                if h == 0.0 {
                    return 0.0;
                }
                let mut bracket = Bracket::OPEN;
                let mut b = self.initial_permeability() * h;
                for _ in 0..200 {
                    let (hb, d) = self.h_of_b(b);
                    let r = hb - h;
                    if r == 0.0 {
                        return b;
                    }
                    match bracket.newton(b, r, d, 2.0) {
                        Newton::Converged(step) => return b - step,
                        Newton::Closed(nb) => return nb,
                        Newton::Next(nb) => b = nb,
                    }
                }
                b
            }
        }
    }
}

/// The bracket (lo, hi) of the root b >= 0 of a residual that rises through it, open above
/// until a positive residual is seen.
#[derive(Debug, Clone, Copy)]
struct Bracket {
    lo: f64,
    hi: f64,
}

/// Where a safeguarded Newton step from b leaves the iteration.
enum Newton {
    /// The step is at rounding level (it may not even move b): the root is b - step.
    Converged(f64),
    /// The bracket has closed to rounding around this iterate.
    Closed(f64),
    /// The next iterate.
    Next(f64),
}

impl Bracket {
    const OPEN: Bracket = Bracket {
        lo: 0.0,
        hi: f64::INFINITY,
    };

    /// The Newton step from b with residual r != 0 and slope d: the bracket narrowed by the
    /// residual's sign, convergence and closing judged to `ulps` units of rounding.
    #[inline]
    fn newton(&mut self, b: f64, r: f64, d: f64, ulps: f64) -> Newton {
        if r > 0.0 {
            self.hi = b
        } else {
            self.lo = b
        }
        let step = r / d;
        if step.abs() <= ulps * f64::EPSILON * b {
            return Newton::Converged(step);
        }
        let nb = self.keep(b - step, b);
        if self.hi.is_finite() && self.hi - self.lo <= ulps * f64::EPSILON * self.hi {
            Newton::Closed(nb)
        } else {
            Newton::Next(nb)
        }
    }

    /// The Newton iterate `nb` from `b` kept in the bracket: where it leaves the bracket, the
    /// bracket's midpoint, or twice `b` while the bracket is open above.
    #[inline]
    fn keep(&self, nb: f64, b: f64) -> f64 {
        let (lo, hi) = (self.lo, self.hi);
        if nb > lo && nb < hi {
            nb
        } else if hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            2.0 * b
        }
    }
}

#[cfg(test)]
thread_local! {
    /// Newton iterations of the circuit solve (for the test of its convergence).
    static ITERS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The field in the film at one gap: what the MR law and the pull need.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilmField {
    /// Flux density in the film, T.
    pub flux_density: f64,
    /// Field strength in the film H_f(B), A/m (drives the yield stress).
    pub field: f64,
    /// dH_f/dh at constant MMF, A/m^2.
    pub dfield_dgap: f64,
    /// Energy density of the fluid w_f(B) = int_0^B H_f db, J/m^3 (the pull per gap and area).
    pub energy: f64,
    /// dw_f/dh = H_f dB/dh, J/m^4 (<= 0).
    pub denergy_dgap: f64,
}

/// A compiled magnetic circuit.
#[derive(Debug, Clone)]
pub struct MagneticCircuit {
    pub spec: MagneticCircuitSpec,
    gaps: f64,
    fluid: Curve,
    iron: Curve,
    /// Iron length over the area ratio, l_fe / a (m).
    l_eff: f64,
    /// Iron-equivalent film gap h' = mu_f0 l_fe / (gaps a mu_fe0) (m), for the quadrature.
    h_iron: f64,
    /// Both curves linear: closed form.
    linear: bool,
}

impl MagneticCircuitSpec {
    /// Check the parameters; `field` prefixes the names in the error (e.g. "mr.circuit").
    pub fn validate(&self, field: &str) -> Result<()> {
        if !(1..=MAX_GAPS).contains(&self.gaps) {
            return Err(bad(
                &format!("{field}.gaps"),
                self.gaps,
                format!("must lie in 1..={MAX_GAPS}"),
            ));
        }
        if !(self.pole_length.is_finite() && self.pole_length > 0.0) {
            return Err(Error::invalid_number(
                format!("{field}.pole_length"),
                self.pole_length,
                "must be finite and > 0 (m)",
            ));
        }
        if !(self.iron_length.is_finite() && self.iron_length >= 0.0) {
            return Err(Error::invalid_number(
                format!("{field}.iron_length"),
                self.iron_length,
                "must be finite and >= 0 (m)",
            ));
        }
        if !(self.iron_area_ratio.is_finite() && self.iron_area_ratio > 0.0) {
            return Err(Error::invalid_number(
                format!("{field}.iron_area_ratio"),
                self.iron_area_ratio,
                "must be finite and > 0",
            ));
        }
        self.iron.validate(&format!("{field}.iron"))?;
        self.fluid.validate(&format!("{field}.fluid"))
    }

    /// Messages about questionable data (empty when none).
    pub fn warnings(&self, field: &str) -> Vec<String> {
        let mut w = self.fluid.warnings(&format!("{field}.fluid"));
        if self.iron_length > 0.0 {
            w.extend(self.iron.warnings(&format!("{field}.iron")));
        }
        w
    }
}

impl MagneticCircuit {
    /// Validate and compile.
    pub fn new(spec: &MagneticCircuitSpec) -> Result<Self> {
        spec.validate("circuit")?;
        let gaps = spec.gaps as f64;
        let fluid = Curve::new(&spec.fluid);
        let iron = Curve::new(&spec.iron);
        let l_eff = spec.iron_length / spec.iron_area_ratio;
        let h_iron = fluid.initial_permeability() * l_eff / (gaps * iron.initial_permeability());
        let linear = matches!(fluid, Curve::Linear { .. })
            && (spec.iron_length == 0.0 || matches!(iron, Curve::Linear { .. }));
        Ok(Self {
            spec: spec.clone(),
            gaps,
            fluid,
            iron,
            l_eff,
            h_iron,
            linear,
        })
    }

    /// Trapezoidal points of the pull that reach ~1e-12 (1e-5 with tabulated curves): 8 for a
    /// linear circuit (exact), 32 with iron, 96 for a saturating fluid without iron (its knee
    /// lies on the thick side of the film, which the substitution compresses).
    pub fn default_pull_points(&self) -> usize {
        if self.linear {
            8
        } else if self.l_eff > 0.0 {
            DEFAULT_PULL_POINTS
        } else {
            96
        }
    }

    /// Film gaps of one flux tube.
    pub fn gaps(&self) -> f64 {
        self.gaps
    }

    /// Iron-equivalent film gap h' (m): the gap whose fluid reluctance equals the iron's (initial
    /// permeabilities). The field of the linear circuit is U / (gaps (h + h')) times mu_f / mu_f.
    pub fn iron_equivalent_gap(&self) -> f64 {
        self.h_iron
    }

    /// B-H curve of the fluid evaluated as B(H) (T), for checks and plots.
    pub fn fluid_flux_density(&self, field: f64) -> f64 {
        field.signum() * self.fluid.b_of_h(field.abs())
    }

    /// B-H curve of the iron evaluated as B(H) (T).
    pub fn iron_flux_density(&self, field: f64) -> f64 {
        field.signum() * self.iron.b_of_h(field.abs())
    }

    /// The circuit at gap h > 0 (m) and MMF U >= 0 (A): solves
    /// U = gaps h H_f(B) + (l_fe / a) H_fe(B / a) for the film's B, from `guess` when it is > 0
    /// (a neighbouring point's solution), else from the bounding linear circuits. Returns
    /// (B, dU/dB, H_f(B), dH_f/dB).
    fn solve(&self, h: f64, u: f64, guess: f64) -> (f64, f64, f64, f64) {
        let g = self.gaps;
        let resid = |b: f64| {
            let (hf, df) = self.fluid.h_of_b(b);
            let (r, rp) = (g * h * hf - u, g * h * df);
            if self.l_eff > 0.0 {
                let a = self.spec.iron_area_ratio;
                let (he, de) = self.iron.h_of_b(b / a);
                (r + self.spec.iron_length * he, rp + self.l_eff * de, hf, df)
            } else {
                (r, rp, hf, df)
            }
        };
        if self.linear {
            let (_, df) = self.fluid.h_of_b(1.0);
            let de = if self.l_eff > 0.0 {
                self.iron.h_of_b(1.0).1
            } else {
                0.0
            };
            let rp = g * h * df + self.l_eff * de;
            let b = u / rp;
            return (b, rp, b * df, df);
        }
        if u == 0.0 {
            let (_, rp, hf, df) = resid(0.0);
            return (0.0, rp, hf, df);
        }
        let mut b = if guess > 0.0 && guess.is_finite() {
            guess
        } else {
            self.start(h, u)
        };
        let mut bracket = Bracket::OPEN;
        for _it in 0..200 {
            #[cfg(test)]
            ITERS.with(|c| c.set(c.get() + 1));
            let (r, rp, hf, df) = resid(b);
            if !(r.is_finite() && rp.is_finite()) {
                return (f64::NAN, f64::NAN, f64::NAN, f64::NAN);
            }
            if r == 0.0 {
                return (b, rp, hf, df);
            }
            match bracket.newton(b, r, rp, 4.0) {
                // the returned H_f is corrected to first order
                Newton::Converged(step) => return (b - step, rp, hf - df * step, df),
                Newton::Closed(nb) => {
                    let (_, rp, hf, df) = resid(nb);
                    return (nb, rp, hf, df);
                }
                Newton::Next(nb) => b = nb,
            }
        }
        let (_, rp, hf, df) = resid(b);
        (b, rp, hf, df)
    }

    /// Newton's start: the smallest root of the circuits made of the affine lower bounds of H_f
    /// and H_fe (initial tangents, saturation asymptotes). For saturating (concave) curves it
    /// lies above the root, the residual is convex and Newton converges monotonically from there;
    /// the bracket in [`Self::solve`] guards the other cases (e.g. S-shaped tables).
    fn start(&self, h: f64, u: f64) -> f64 {
        let g = self.gaps;
        let mut b = u
            / (g * h / self.fluid.initial_permeability()
                + self.l_eff / self.iron.initial_permeability());
        // A Froehlich-Kennelly iron without its vacuum term, B / a = J_s x / (1 + x), x = H / H_k,
        // with the fluid at its initial permeability, is a quadratic in beta = B / a: its smaller
        // root is close to the solution where the iron's knee dominates.
        if let (Curve::Fk { js, hk, .. }, true) = (&self.iron, self.l_eff > 0.0) {
            let a = self.spec.iron_area_ratio;
            let (gg, kk) = (
                g * h * a / self.fluid.initial_permeability(),
                self.spec.iron_length * hk,
            );
            let p = gg * js + kk + u;
            let disc = p * p - 4.0 * gg * u * js;
            if disc >= 0.0 {
                b = b.min(a * 2.0 * u * js / (p + disc.sqrt()));
            }
        }
        let (bf, nf) = self.fluid.lower_bounds();
        let (be, ne) = if self.l_eff > 0.0 {
            self.iron.lower_bounds()
        } else {
            ([(0.0, 0.0); 2], 1)
        };
        for &(af, cf) in &bf[..nf] {
            for &(ae, ce) in &be[..ne] {
                // gaps h (af B + cf) + l_fe (ae B / a + ce) = U
                let bb =
                    (u - g * h * cf - self.spec.iron_length * ce) / (g * h * af + self.l_eff * ae);
                if bb > 0.0 && bb < b {
                    b = bb;
                }
            }
        }
        b
    }

    /// Field strength in the film H_f (A/m) and dH_f/dh (A/m^2) at gap h > 0 (m) under the MMF
    /// U = N |I| (A): [`MagneticCircuit::film`] without the energy.
    #[inline]
    pub fn field(&self, h: f64, mmf: f64) -> (f64, f64) {
        let mut guess = 0.0;
        self.field_near(h, mmf, &mut guess)
    }

    /// [`Self::field`] with Newton started from `guess` (a neighbouring point's flux density,
    /// T; 0 for none), which is updated: fewer iterations along a row of nearby gaps.
    #[inline]
    pub fn field_near(&self, h: f64, mmf: f64, guess: &mut f64) -> (f64, f64) {
        let (b, rp, hf, dhf_db) = self.solve(h, mmf.abs(), *guess);
        *guess = b;
        (hf, -dhf_db * self.gaps * hf / rp)
    }

    /// Field in the film at gap h > 0 (m) under the MMF U = N |I| (A).
    pub fn film(&self, h: f64, mmf: f64) -> FilmField {
        let mut guess = 0.0;
        self.film_near(h, mmf, &mut guess)
    }

    /// [`Self::film`] with a warm start (see [`Self::field_near`]).
    pub fn film_near(&self, h: f64, mmf: f64, guess: &mut f64) -> FilmField {
        let (b, rp, hf, dhf_db) = self.solve(h, mmf.abs(), *guess);
        *guess = b;
        let w = self.fluid.energy_at(b, hf);
        // dB/dh at constant U from U = gaps h H_f(B) + ...: gaps H_f + (dU/dB) dB/dh = 0
        let db_dh = -self.gaps * hf / rp;
        FilmField {
            flux_density: b,
            field: hf,
            dfield_dgap: dhf_db * db_dh,
            energy: w,
            denergy_dgap: hf * db_dh,
        }
    }

    /// Magnetic pull on the journal (N) and its Jacobian (N/m, position block only) for a film of
    /// radius R and clearance c, journal at (x, y), MMF U (A), with `points` trapezoidal points.
    /// The caller guarantees e = |(x, y)| < c.
    pub fn pull(
        &self,
        radius: f64,
        clearance: f64,
        x: f64,
        y: f64,
        mmf: f64,
        points: usize,
    ) -> ForceJacobian {
        let mut out = ForceJacobian::default();
        if mmf == 0.0 {
            return out;
        }
        let e = x.hypot(y);
        let (ct, st) = if e > 0.0 { (x / e, y / e) } else { (1.0, 0.0) };
        let cp = clearance + self.h_iron;
        let ep = e / cp;
        let be2 = (1.0 - ep) * (1.0 + ep);
        let be = be2.sqrt();
        let scale = self.gaps * radius * self.spec.pole_length * 2.0 * PI / points as f64;
        let (mut fx, mut fy, mut jxx, mut jxy, mut jyy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut guess = 0.0;
        for j in 0..points {
            let psi = -PI + 2.0 * PI * (j as f64 + 0.5) / points as f64;
            let (sp, cps) = psi.sin_cos();
            let den = 1.0 + ep * cps;
            let cf = (cps + ep) / den;
            let sf = be * sp / den;
            let (cs, sn) = (ct * cf - st * sf, st * cf + ct * sf);
            // h + h' = (c + h') (1 - e' cos phi) = (c + h') be^2 / den
            let h = cp * be2 / den - self.h_iron;
            let ff = self.film_near(h, mmf, &mut guess);
            let dt = be / den;
            let wf = ff.energy * dt;
            fx += wf * cs;
            fy += wf * sn;
            let wj = -ff.denergy_dgap * dt;
            jxx += wj * cs * cs;
            jxy += wj * cs * sn;
            jyy += wj * sn * sn;
        }
        // exactly zero at the centre (the sum cancels to rounding otherwise)
        out.force = if e > 0.0 {
            [scale * fx, scale * fy]
        } else {
            [0.0, 0.0]
        };
        out.jac = [
            [scale * jxx, scale * jxy, 0.0, 0.0],
            [scale * jxy, scale * jyy, 0.0, 0.0],
        ];
        out
    }

    /// Negative stiffness of the pull at the centred journal, N/m: -pi gaps R L_p dw_f/dh (h = c).
    pub fn centre_stiffness(&self, radius: f64, clearance: f64, mmf: f64) -> f64 {
        -PI * self.gaps * radius * self.spec.pole_length * self.film(clearance, mmf).denergy_dgap
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::test_support::assert_json_round_trip;
    use crate::reference::{IRON, MR_FLUID};
    use proptest::prelude::*;

    /// Two gaps, poles 10 mm long, iron of length `l_fe` and area ratio `area_ratio`.
    fn circuit(l_fe: f64, area_ratio: f64, iron: BhCurve, fluid: BhCurve) -> MagneticCircuit {
        MagneticCircuit::new(&MagneticCircuitSpec {
            gaps: 2,
            pole_length: 0.01,
            iron_length: l_fe,
            iron_area_ratio: area_ratio,
            iron,
            fluid,
        })
        .unwrap()
    }

    fn linear_circuit(mu_f: f64, mu_fe: f64, l_fe: f64) -> MagneticCircuit {
        let linear = |mu_r| BhCurve::Linear {
            relative_permeability: mu_r,
        };
        circuit(l_fe, 1.0, linear(mu_fe), linear(mu_f))
    }

    fn fk_circuit(l_fe: f64) -> MagneticCircuit {
        circuit(l_fe, 0.8, IRON, MR_FLUID)
    }

    /// A tabulated curve sampled from a Froehlich-Kennelly curve up to deep saturation.
    fn table_circuit(l_fe: f64) -> MagneticCircuit {
        let (mu_r, js) = (5.5, 0.9);
        let hk = js / (MU0 * (mu_r - 1.0));
        let hs: Vec<f64> = (0..60)
            .map(|i| if i == 0 { 0.0 } else { 1e3 * 1.2f64.powi(i) })
            .collect();
        let bs: Vec<f64> = hs.iter().map(|&h| MU0 * h + js * h / (h + hk)).collect();
        let fluid = BhCurve::Table {
            field: hs,
            flux_density: bs,
        };
        circuit(l_fe, 0.8, IRON, fluid)
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn linear_iron_field_by_hand() {
        // B = mu_0 N I / (2 h + l_fe / mu_r) for a vacuum-permeability film and linear iron.
        let (h, l_fe, mu_r, u) = (0.5e-3, 0.12, 800.0, 300.0);
        let c = linear_circuit(1.0, mu_r, l_fe);
        let f = c.film(h, u);
        let b = MU0 * u / (2.0 * h + l_fe / mu_r);
        assert!(rel(f.flux_density, b) < 1e-14);
        assert!(rel(f.field, b / MU0) < 1e-14);
        assert!(rel(f.energy, b * b / (2.0 * MU0)) < 1e-14);
        // dB/dh = -2 B / (2 h + l_fe / mu_r)
        let db = -2.0 * b / (2.0 * h + l_fe / mu_r);
        assert!(rel(f.dfield_dgap, db / MU0) < 1e-14);
        // The paper's field without iron: H = N I / (2 h).
        let p = linear_circuit(1.0, mu_r, 0.0).film(h, u);
        assert!(rel(p.field, u / (2.0 * h)) < 1e-15);
        // The same through the general solver (a table fluid that is linear).
        let mu = 3.0 * MU0;
        let iron = BhCurve::Linear {
            relative_permeability: 1000.0,
        };
        let fluid = BhCurve::Table {
            field: vec![0.0, 1e7],
            flux_density: vec![0.0, mu * 1e7],
        };
        let t = circuit(0.0, 1.0, iron, fluid);
        let f = t.film(h, u);
        assert!(
            rel(f.field, u / (2.0 * h)) < 1e-13 && rel(f.flux_density, mu * u / (2.0 * h)) < 1e-13
        );
        assert!(rel(f.energy, 0.5 * mu * (u / (2.0 * h)).powi(2)) < 1e-13);
    }

    #[test]
    fn saturation_limit() {
        // With a saturating fluid and no iron, B -> J_s + mu_0 H at large fields.
        let c = fk_circuit(0.0);
        let js = 0.9;
        for (h, u) in [(1e-4, 2e4), (1e-5, 1e5), (1e-6, 1e6)] {
            let f = c.film(h, u);
            let hh = u / (2.0 * h);
            assert!(rel(f.field, hh) < 1e-12, "{} vs {hh}", f.field);
            let lim = js + MU0 * hh;
            // B = mu_0 H + J_s H / (H + H_k): the gap to the limit is J_s H_k / (H + H_k)
            let hk = js / (MU0 * 4.5);
            assert!(rel(f.flux_density, lim - js * hk / (hh + hk)) < 1e-12);
            assert!(f.flux_density < lim && (lim - f.flux_density) / lim < 0.2);
        }
        // With iron, the film field stays finite as the gap closes (iron reluctance and saturation).
        let c = fk_circuit(0.1);
        let f1 = c.film(1e-7, 300.0);
        let f2 = c.film(1e-9, 300.0);
        assert!(
            f1.flux_density.is_finite()
                && (f2.flux_density - f1.flux_density).abs() < 1e-2 * f1.flux_density
        );
        // Iron linear and unsaturated at small MMF: the linear formula with the initial permeabilities.
        let (h, u) = (3e-4, 1e-6);
        let f = c.film(h, u);
        let b = u / (2.0 * h / (5.5 * MU0) + 0.1 / 0.8 / (1500.0 * MU0));
        assert!(rel(f.flux_density, b) < 1e-7);
    }

    /// The solution satisfies the circuit equation to rounding over gaps and MMFs from the
    /// linear range into deep saturation.
    #[test]
    fn circuit_equation_holds_everywhere() {
        for c in [
            fk_circuit(0.1),
            fk_circuit(0.0),
            table_circuit(0.05),
            linear_circuit(4.0, 900.0, 0.1),
        ] {
            let a = c.spec.iron_area_ratio;
            for u in [1e-3, 1.0, 50.0, 300.0, 2000.0, 3e4] {
                let mut guess = 0.0;
                for i in 0..120 {
                    let h = 1e-7 * 1.1f64.powi(i);
                    let f = c.film(h, u);
                    let ui = 2.0 * h * f.field
                        + c.spec.iron_length * c.iron.h_of_b(f.flux_density / a).0;
                    assert!(
                        (ui - u).abs() <= 1e-13 * u,
                        "h {h:e} U {u}: {ui} (B {})",
                        f.flux_density
                    );
                    // warm-started from the previous gap: the same solution
                    let w = c.film_near(h, u, &mut guess);
                    assert!(
                        (w.flux_density - f.flux_density).abs()
                            <= 1e-14 * f.flux_density.max(1e-300),
                        "h {h:e} U {u}"
                    );
                    assert!((w.dfield_dgap - f.dfield_dgap).abs() <= 1e-12 * f.dfield_dgap.abs());
                }
            }
        }
    }

    /// Newton from the bounding linear circuits: a few iterations, saturated or not.
    #[test]
    fn circuit_solve_converges_in_few_iterations() {
        let mut worst = 0;
        for c in [fk_circuit(0.1), fk_circuit(0.0), table_circuit(0.05)] {
            for h in [1e-6, 1e-5, 1e-4, 3e-4, 1e-3] {
                for u in [1.0, 30.0, 300.0, 3000.0, 3e4] {
                    ITERS.with(|k| k.set(0));
                    let f = c.film(h, u);
                    assert!(f.flux_density.is_finite());
                    worst = worst.max(ITERS.with(|k| k.get()));
                }
            }
        }
        eprintln!("circuit solve: at most {worst} Newton iterations");
        assert!(worst <= 12, "{worst}");
    }

    #[test]
    fn derivatives_match_differences() {
        for c in [
            fk_circuit(0.1),
            fk_circuit(0.0),
            table_circuit(0.05),
            linear_circuit(4.0, 900.0, 0.1),
        ] {
            for (h, u) in [(2e-4, 50.0), (5e-4, 400.0), (1e-3, 2000.0), (3e-5, 300.0)] {
                let f = c.film(h, u);
                let d = 1e-6 * h;
                let (p, m) = (c.film(h + d, u), c.film(h - d, u));
                let dh = (p.field - m.field) / (2.0 * d);
                let dw = (p.energy - m.energy) / (2.0 * d);
                assert!(rel(f.dfield_dgap, dh) < 1e-6, "{} vs {dh}", f.dfield_dgap);
                assert!(rel(f.denergy_dgap, dw) < 1e-6, "{} vs {dw}", f.denergy_dgap);
                // The energy is the integral of H dB: check against the trapezoidal rule in B.
                let n = 4000;
                let mut w = 0.0;
                let bmax = f.flux_density;
                let hb = |b: f64| c.fluid.h_of_b(b).0;
                for k in 0..n {
                    let (b0, b1) = (bmax * k as f64 / n as f64, bmax * (k + 1) as f64 / n as f64);
                    w += 0.5 * (hb(b0) + hb(b1)) * (b1 - b0);
                }
                assert!(rel(f.energy, w) < 1e-6, "{} vs {w}", f.energy);
                // The circuit equation holds.
                let a = c.spec.iron_area_ratio;
                let ui =
                    2.0 * h * f.field + c.spec.iron_length * c.iron.h_of_b(f.flux_density / a).0;
                assert!(rel(ui, u) < 1e-12);
            }
        }
    }

    #[test]
    fn table_interpolates_its_points_and_inverts() {
        let c = table_circuit(0.0);
        let BhCurve::Table {
            field,
            flux_density,
        } = &c.spec.fluid
        else {
            panic!()
        };
        for (h, b) in field.iter().zip(flux_density) {
            assert!((c.fluid.h_of_b(*b).0 - h).abs() <= 1e-9 * h.max(1.0));
            assert!((c.fluid_flux_density(*h) - b).abs() <= 1e-12 * b.max(1e-3));
        }
        // Monotone between the points and within the interpolation error (20 % steps in H) of the
        // sampled curve.
        let fk = Curve::new(&BhCurve::FroehlichKennelly {
            relative_permeability: 5.5,
            saturation_polarization: 0.9,
        });
        let mut last = 0.0;
        for k in 1..2000 {
            let b = 1.4 * k as f64 / 2000.0;
            let (h, d) = c.fluid.h_of_b(b);
            assert!(h > last && d > 0.0);
            last = h;
            assert!(
                rel(h, fk.h_of_b(b).0) < 1e-2,
                "B {b}: {h} vs {}",
                fk.h_of_b(b).0
            );
        }
        assert!(c.spec.warnings("circuit").is_empty());
    }

    #[test]
    fn pull_without_iron_matches_the_closed_form() {
        // pi mu U^2 R L_p e / (gaps (c^2 - e^2)^(3/2)), exact for the linear circuit at any points >= 3
        let mu_r = 4.0;
        let c = linear_circuit(mu_r, 1000.0, 0.0);
        let (r, cl, u) = (0.05, 4e-4, 250.0);
        let fscale = c.centre_stiffness(r, cl, u) * cl;
        for eps in [0.0, 1e-6, 0.3, 0.9, 0.99] {
            let e = eps * cl;
            let (ux, uy) = (0.6, -0.8);
            let p = c.pull(r, cl, e * ux, e * uy, u, 8);
            let f = PI * MU0 * mu_r * u * u * r * 0.01 * e / (2.0 * (cl * cl - e * e).powf(1.5));
            assert!(
                (p.force[0] - f * ux).hypot(p.force[1] - f * uy) < 1e-13 * f.max(fscale),
                "eps {eps}: {:?} vs {f}",
                p.force
            );
            // Jacobian: k(e) (I + 3 x x^T / (c^2 - e^2)), k = pi mu U^2 R L_p / (gaps (c^2 - e^2)^1.5)
            let w = cl * cl - e * e;
            let k = PI * MU0 * mu_r * u * u * r * 0.01 / (2.0 * w.powf(1.5));
            let (x, y) = (e * ux, e * uy);
            let ex = [
                [k + 3.0 * k * x * x / w, 3.0 * k * x * y / w],
                [3.0 * k * x * y / w, k + 3.0 * k * y * y / w],
            ];
            for i in 0..2 {
                for j in 0..2 {
                    assert!(
                        (p.jac[i][j] - ex[i][j]).abs() < 1e-12 * ex[0][0].abs(),
                        "eps {eps} [{i}][{j}]: {} vs {}",
                        p.jac[i][j],
                        ex[i][j]
                    );
                }
            }
        }
        // Centre stiffness by hand.
        let k0 = c.centre_stiffness(r, cl, u);
        let b = MU0 * mu_r * u / (2.0 * cl);
        assert!(rel(k0, PI * 2.0 * r * 0.01 * b * b / (MU0 * mu_r * cl)) < 1e-14);
    }

    #[test]
    fn pull_with_linear_iron_is_exact_and_stiffness_by_hand() {
        let c = linear_circuit(5.0, 1200.0, 0.15);
        let (r, cl, u) = (0.04, 3e-4, 400.0);
        let hp = c.iron_equivalent_gap();
        assert!(rel(hp, 5.0 * 0.15 / (2.0 * 1200.0)) < 1e-14);
        let b = MU0 * 5.0 * u / (2.0 * (cl + hp));
        let k0 = c.centre_stiffness(r, cl, u);
        assert!(rel(k0, PI * 2.0 * r * 0.01 * b * b / (MU0 * 5.0 * (cl + hp))) < 1e-13);
        // Small displacement: F = k0 e
        let p = c.pull(r, cl, 1e-6 * cl, 0.0, u, 8);
        assert!(rel(p.force[0], k0 * 1e-6 * cl) < 1e-8);
        // The trapezoidal rule is exact for this circuit: 8 and 200 points agree.
        let p8 = c.pull(r, cl, 0.7 * cl, -0.5 * cl, u, 8);
        let p200 = c.pull(r, cl, 0.7 * cl, -0.5 * cl, u, 200);
        assert!(
            rel(p8.force[0], p200.force[0]) < 1e-12 && rel(p8.jac[1][1], p200.jac[1][1]) < 1e-12
        );
    }

    /// The pull's Jacobian against central differences of the pull itself, saturating circuits.
    #[test]
    fn pull_jacobian_matches_finite_differences() {
        let (r, cl) = (0.04, 3e-4);
        for c in [fk_circuit(0.1), fk_circuit(0.0), table_circuit(0.05)] {
            let mut worst: f64 = 0.0;
            let n = c.default_pull_points();
            for (eps, th) in [(0.05, 0.3), (0.4, -1.2), (0.8, 2.5), (0.95, 0.0)] {
                for u in [30.0, 300.0, 3000.0] {
                    let (x, y) = (eps * cl * f64::cos(th), eps * cl * f64::sin(th));
                    let p = c.pull(r, cl, x, y, u, n);
                    let d = 1e-6 * cl;
                    let (px, mx) = (c.pull(r, cl, x + d, y, u, n), c.pull(r, cl, x - d, y, u, n));
                    let (py, my) = (c.pull(r, cl, x, y + d, u, n), c.pull(r, cl, x, y - d, u, n));
                    let scale = p.jac[0][0].abs().max(p.jac[1][1].abs());
                    for i in 0..2 {
                        let num = [
                            (px.force[i] - mx.force[i]) / (2.0 * d),
                            (py.force[i] - my.force[i]) / (2.0 * d),
                        ];
                        for (nj, aj) in num.iter().zip(&p.jac[i][..2]) {
                            worst = worst.max((nj - aj).abs() / scale);
                        }
                    }
                }
            }
            // The quadrature nodes move with the journal; the analytic Jacobian is that of the
            // exact integral, so the two differ by the quadrature error: ~3e-5 for a table.
            let tol = if matches!(c.spec.fluid, BhCurve::Table { .. }) {
                2e-4
            } else {
                1e-6
            };
            eprintln!(
                "pull Jacobian vs central differences (h' = {:.2e} m): worst {worst:.1e}",
                c.iron_equivalent_gap()
            );
            assert!(worst < tol, "{worst:e}");
        }
    }

    /// Default points against 400 for the saturating circuits, up to e/c = 0.99.
    #[test]
    fn pull_quadrature_convergence() {
        for c in [fk_circuit(0.1), fk_circuit(0.0), table_circuit(0.05)] {
            let mut report = vec![];
            let mut at_default = f64::NAN;
            for n in [16, 24, 32, 48, 64, 96] {
                let mut worst: f64 = 0.0;
                for eps in [0.1, 0.5, 0.8, 0.9, 0.95, 0.99] {
                    for u in [50.0, 300.0, 2000.0] {
                        let (r, cl) = (0.04, 3e-4);
                        let (x, y) = (eps * cl * 0.8, -eps * cl * 0.6);
                        let a = c.pull(r, cl, x, y, u, n);
                        let b = c.pull(r, cl, x, y, u, 400);
                        let s = b.force[0].hypot(b.force[1]);
                        worst =
                            worst.max((a.force[0] - b.force[0]).hypot(a.force[1] - b.force[1]) / s);
                        let js = b.jac[0][0].abs().max(b.jac[1][1].abs());
                        for i in 0..2 {
                            for j in 0..2 {
                                worst = worst.max((a.jac[i][j] - b.jac[i][j]).abs() / js);
                            }
                        }
                    }
                }
                report.push(format!("n={n}: {worst:.1e}"));
                if n == c.default_pull_points() {
                    at_default = worst;
                }
            }
            eprintln!(
                "pull quadrature (h' = {:.2e} m): {}",
                c.iron_equivalent_gap(),
                report.join(", ")
            );
            // A tabulated curve is a C1 piecewise cubic: algebraic convergence, to its own accuracy.
            let tol = if matches!(c.spec.fluid, BhCurve::Table { .. }) {
                1e-4
            } else {
                1e-9
            };
            assert!(at_default < tol, "{at_default:e}");
        }
    }

    #[test]
    fn bad_input_names_the_field() {
        let good = MagneticCircuitSpec {
            gaps: 2,
            pole_length: 0.01,
            iron_length: 0.1,
            iron_area_ratio: 1.0,
            iron: BhCurve::Linear {
                relative_permeability: 1000.0,
            },
            fluid: BhCurve::Linear {
                relative_permeability: 5.0,
            },
        };
        type Edit = Box<dyn Fn(&mut MagneticCircuitSpec)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("circuit.gaps", Box::new(|s| s.gaps = 0)),
            ("circuit.gaps", Box::new(|s| s.gaps = 1000)),
            (
                "circuit.pole_length",
                Box::new(|s| s.pole_length = f64::NAN),
            ),
            ("circuit.iron_length", Box::new(|s| s.iron_length = -1.0)),
            (
                "circuit.iron_area_ratio",
                Box::new(|s| s.iron_area_ratio = 0.0),
            ),
            (
                "circuit.iron.relative_permeability",
                Box::new(|s| {
                    s.iron = BhCurve::Linear {
                        relative_permeability: 0.5,
                    }
                }),
            ),
            (
                "circuit.fluid.saturation_polarization",
                Box::new(|s| {
                    s.fluid = BhCurve::FroehlichKennelly {
                        relative_permeability: 5.0,
                        saturation_polarization: f64::INFINITY,
                    }
                }),
            ),
            (
                "circuit.fluid.relative_permeability",
                Box::new(|s| {
                    s.fluid = BhCurve::FroehlichKennelly {
                        relative_permeability: 1.0,
                        saturation_polarization: 1.0,
                    }
                }),
            ),
            (
                "circuit.fluid.field",
                Box::new(|s| {
                    s.fluid = BhCurve::Table {
                        field: vec![1.0, 2.0],
                        flux_density: vec![0.0, 1.0],
                    }
                }),
            ),
            (
                "circuit.fluid.field[2]",
                Box::new(|s| {
                    s.fluid = BhCurve::Table {
                        field: vec![0.0, 2.0, 2.0],
                        flux_density: vec![0.0, 1.0, 1.5],
                    }
                }),
            ),
            (
                "circuit.fluid.flux_density[1]",
                Box::new(|s| {
                    s.fluid = BhCurve::Table {
                        field: vec![0.0, 2.0, 3.0],
                        flux_density: vec![0.0, f64::NAN, 1.5],
                    }
                }),
            ),
            (
                "circuit.fluid.flux_density",
                Box::new(|s| {
                    s.fluid = BhCurve::Table {
                        field: vec![0.0, 2.0, 3.0],
                        flux_density: vec![0.0, 1.0],
                    }
                }),
            ),
            (
                "circuit.fluid.field",
                Box::new(|s| {
                    s.fluid = BhCurve::Table {
                        field: vec![0.0; 5000],
                        flux_density: vec![0.0; 5000],
                    }
                }),
            ),
        ];
        for (field, edit) in cases {
            let mut s = good.clone();
            edit(&mut s);
            match MagneticCircuit::new(&s) {
                Err(Error::InvalidModel { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        // A table that stops before saturation is accepted with a warning.
        let mut s = good.clone();
        s.fluid = BhCurve::Table {
            field: vec![0.0, 1e4],
            flux_density: vec![0.0, 0.1],
        };
        assert_eq!(s.warnings("circuit").len(), 1);
    }

    #[test]
    fn serde_round_trip() {
        let mut s = table_circuit(0.05).spec;
        s.fluid = BhCurve::Table {
            field: vec![0.0, 1e4, 1e5, 1e6],
            flux_density: vec![0.0, 0.0625, 0.5, 1.75],
        };
        assert_json_round_trip(&s);
        // Defaults: two gaps, ideal iron.
        let m: MagneticCircuitSpec = serde_json::from_str(
            r#"{"pole_length": 0.01, "fluid": {"curve": "linear", "relative_permeability": 1.0}}"#,
        )
        .unwrap();
        assert_eq!((m.gaps, m.iron_length, m.iron_area_ratio), (2, 0.0, 1.0));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The field never exceeds the no-iron value and falls with the gap; the pull is isotropic.
        #[test]
        fn field_bounds_and_isotropy(h in 1e-6..1e-3f64, u in 1.0..5e3f64, eps in 0.0..0.95f64, th in -PI..PI, rot in -PI..PI) {
            let c = fk_circuit(0.08);
            let f = c.film(h, u);
            prop_assert!(f.field <= u / (2.0 * h) * (1.0 + 1e-12) && f.field > 0.0);
            prop_assert!(f.dfield_dgap < 0.0 && f.denergy_dgap < 0.0);
            let (r, cl) = (0.04, 3e-4);
            let (x, y) = (eps * cl * th.cos(), eps * cl * th.sin());
            let p = c.pull(r, cl, x, y, u, DEFAULT_PULL_POINTS);
            let (cr, sr) = (rot.cos(), rot.sin());
            let q = c.pull(r, cl, cr * x - sr * y, sr * x + cr * y, u, DEFAULT_PULL_POINTS);
            let (fx, fy) = (cr * p.force[0] - sr * p.force[1], sr * p.force[0] + cr * p.force[1]);
            let s = p.force[0].hypot(p.force[1]).max(1e-12 * c.centre_stiffness(r, cl, u) * cl);
            prop_assert!((fx - q.force[0]).hypot(fy - q.force[1]) <= 1e-9 * s);
            // towards the wall: along (x, y)
            prop_assert!(p.force[0] * x + p.force[1] * y >= 0.0);
        }
    }
}
