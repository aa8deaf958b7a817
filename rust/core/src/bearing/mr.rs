//! Magnetorheological squeeze-film bearing: bi-viscous Bingham film on the moving positive arc
//! (Gauss-Legendre quadrature after a Sommerfeld substitution) plus the magnetic pull.
//!
//! # Film
//! The short-bearing pressure is local in T, so the Newtonian force of [`super::short`] holds with
//! the local apparent viscosity inside the T-integral:
//!
//! ```text
//! F = -(R L^3 / 2) int_{g > 0} mu(h(T)) g(T) (cos T, sin T) / h^3 dT,  g = A cos T + B sin T,
//! ```
//!
//! A = 2 vx + Omega y, B = 2 vy - Omega x; mu > 0, so the pressurised arc is the same half circle
//! [T* - pi/2, T* + pi/2] as for the Newtonian film. The constitutive law is the shared one of
//! [`super::rheology`] (bi-viscous Bingham, yield stress tau0(H)) with the Couette shear rate
//! gd = R |Omega| / h: mu = mu_p if gd < gd_c = tau0(H) / (mu_p - mu_f), else mu = mu_f + tau0 / gd
//! (continuous at gd = gd_c). Equivalently pre-yield <=> R |Omega| (mu_p - mu_f) < h tau0(h), so
//! the switch points are film thicknesses h_c that depend on Omega and I only.
//!
//! # Field
//! By default the reference paper's local field H = I N / (2 h); then the switch points are in
//! closed form for the quadratic and power laws and a safeguarded Newton solve (two roots at most)
//! for the saturating law. With a magnetic circuit ([`MrBearing::with_circuit`], see
//! [`super::field`]) the field includes the iron path and saturation, and the switch points are
//! found numerically over the film's range of h.
//!
//! # Current
//! The coil current is an input of every evaluation ([`Bearing::force_jacobian_at`] with an
//! [`Operating`] point); the [`Bearing`] methods use the spec's current.
//!
//! # Quadrature
//! With h = c (1 - eps cos phi), phi = T - theta, the Sommerfeld substitution
//! 1 - eps cos phi = (1 - eps^2) / (1 + eps cos psi) gives dT / h^3 = (1 + eps cos psi)^2 /
//! (c^3 (1 - eps^2)^(5/2)) dpsi: the sharp 1/h^3 peak at high eccentricity disappears and, for the
//! Newtonian and quadratic-law films, the integrand becomes a low-degree trigonometric polynomial
//! in psi. The arc is split at the yield switch points so that each sub-arc has one smooth branch,
//! and each sub-arc gets an n-point Gauss-Legendre rule. Default n per sub-arc: 16 (quadratic
//! law), 24 (power law), 40 (saturating law or a magnetic circuit); see the tests for the
//! convergence study.
//!
//! # Jacobian
//! The integrand vanishes at the arc ends (g = 0) and is continuous at the yield switch points
//! (mu is continuous there), so no boundary terms arise: the Jacobian is the quadrature of the
//! derivative of the integrand, with dmu/dx_k = mu'(h) dh/dx_k = -mu'(h) u_k.
//!
//! # Magnetic pull
//! Paper field: F_m = k_m(e) (x, y), k_m = mu_m U_m^2 pi R L / (c^2 - e^2)^(3/2) (towards the
//! wall, smooth at e = 0, where it is a negative stiffness pi mu_m U_m^2 R L / c^3),
//! U_m = I N / 2 (default) or I N. With a circuit: the Maxwell stress of the circuit's field
//! integrated over the pole faces ([`MagneticCircuit::pull`]).
//!
//! # Model limits
//! With the prescribed Couette shear rate the steady MR force does not depend on speed in the
//! post-yield range, and the pure Bingham viscosity would diverge as Omega -> 0. The bi-viscous cap
//! keeps it finite: at Omega = 0 with I != 0, gd = 0 < gd_c everywhere and the film is Newtonian with
//! mu = mu_p (pure squeeze motion and run-ups from rest stay finite). With I = 0 (or a zero yield
//! coefficient) the film is exactly the Newtonian short bearing with mu = mu_f.

use super::field::{MagneticCircuit, MagneticCircuitSpec, DEFAULT_PULL_POINTS, MAX_PULL_POINTS};
use super::mr_lanes::{add_arc, sommerfeld_arc_lanes, ArcViscosity, Film, HalfRule, Moments};
use super::rheology::MrFluid;
use super::roots::{roots_by_sampling, MAX_ROOTS};
use super::short::{length_ratio_warning, newtonian_film};
use super::{
    at_nominal_current, check_finite, check_state, naming, require, require_count,
    require_non_negative, require_positive, Bearing, ForceJacobian, JournalState,
};
use crate::error::{Error, Result};
use crate::model::{MmfConvention, MrBearingSpec, YieldLaw};
use std::f64::consts::PI;

#[cfg(test)]
thread_local! {
    /// Tests: evaluate the film with the scalar node loop (the reference of the lane kernel).
    pub(crate) static SCALAR_NODES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Most Gauss points per sub-arc accepted by [`MrBearing::with_quadrature_points`].
pub const MAX_POINTS: usize = 256;

pub use super::Operating;

/// The Gauss-Legendre rule of `n` points per sub-arc (1..=[`MAX_POINTS`]).
pub(crate) fn quadrature_rule(n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    Ok(gauss_legendre(require_count(
        "quadrature_points",
        n,
        1..=MAX_POINTS,
    )?))
}

/// An evaluation-time current must be finite.
pub(crate) fn check_current(name: impl FnOnce() -> String, current: f64) -> Result<()> {
    if current.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid_number(
            "current",
            current,
            format!("{}: the coil current must be finite (A)", name()),
        ))
    }
}

/// MR squeeze-film bearing (bi-viscous Bingham film + magnetic pull).
#[derive(Debug, Clone)]
pub struct MrBearing {
    pub spec: MrBearingSpec,
    /// R L^3 / 2
    k: f64,
    /// the constitutive law, with the yield law built from the spec's flat fields
    fluid: MrFluid,
    /// Paper pull per squared current, mu_m (m N)^2 pi R L with U_m = m N I (m = 1/2 or 1).
    pull_per_a2: f64,
    /// Field and pull from a magnetic circuit instead of H = I N / (2 h) and eq. 10.
    circuit: Option<MagneticCircuit>,
    pull_points: usize,
    /// Gauss-Legendre nodes and weights on [-1, 1]
    nodes: Vec<f64>,
    weights: Vec<f64>,
    /// the same rule's nonnegative half in lanes (the lane kernel of [`super::mr_lanes`])
    half_rule: HalfRule,
}

/// Where the film is pre-yield (mu = mu_p), as a set of film thicknesses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Zone {
    /// Everywhere post-yield.
    Never,
    /// Everywhere pre-yield.
    Always,
    /// Pre-yield for h < h_c.
    Below(f64),
    /// Pre-yield for h > h_c.
    Above(f64),
    /// Pre-yield for h1 < h < h2.
    Between(f64, f64),
    /// Switch thicknesses found numerically (magnetic circuit); the branch is tested directly.
    Numeric([f64; MAX_ROOTS], usize),
}

impl Zone {
    /// The branch at h, or `None` when it must be tested directly.
    #[inline]
    pub(crate) fn pre_yield(&self, h: f64) -> Option<bool> {
        Some(match *self {
            Zone::Never => false,
            Zone::Always => true,
            Zone::Below(hc) => h < hc,
            Zone::Above(hc) => h > hc,
            Zone::Between(a, b) => h > a && h < b,
            Zone::Numeric(..) => return None,
        })
    }
    fn thresholds(&self) -> ([f64; MAX_ROOTS], usize) {
        let mut out = [0.0; MAX_ROOTS];
        match *self {
            Zone::Never | Zone::Always => (out, 0),
            Zone::Below(h) | Zone::Above(h) => {
                out[0] = h;
                (out, 1)
            }
            Zone::Between(a, b) => {
                out[0] = a;
                out[1] = b;
                (out, 2)
            }
            Zone::Numeric(r, n) => (r, n),
        }
    }
}

/// Visit the nodes of a symmetric Gauss rule on the interval pm +- hl: `node(cos, sin, weight,
/// side)` at the angles pm + hl x_j (side 0) and pm - hl x_j (side 1), the middle node once
/// (side 0); `(spm, cpm)` = sin_cos(pm). One sin_cos serves each pair of mirrored nodes.
#[inline]
pub(crate) fn symmetric_nodes(
    nodes: &[f64],
    weights: &[f64],
    hl: f64,
    (spm, cpm): (f64, f64),
    mut node: impl FnMut(f64, f64, f64, usize),
) {
    let n = nodes.len();
    for jn in n.div_ceil(2)..n {
        let (xj, wj) = (nodes[jn], weights[jn]);
        let (sd, cd) = (hl * xj).sin_cos();
        let (a1, a2) = (cpm * cd, spm * sd);
        let (b1, b2) = (spm * cd, cpm * sd);
        node(a1 - a2, b1 + b2, wj, 0);
        node(a1 + a2, b1 - b2, wj, 1);
    }
    if n % 2 == 1 {
        node(cpm, spm, weights[n / 2], 0);
    }
}

/// The film integrals a quadrature sums node by node: the force (f1, f2) along and across the
/// journal's direction, the stiffness terms q and the squeeze terms m (symmetric 2 x 2: 11, 12,
/// 22).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FilmSums {
    pub f1: f64,
    pub f2: f64,
    pub q11: f64,
    pub q12: f64,
    pub q22: f64,
    pub m11: f64,
    pub m12: f64,
    pub m22: f64,
}

impl FilmSums {
    /// Add a node in the direction (ctt, stt) with force density fm, stiffness density q and
    /// squeeze density mm (weights included).
    #[inline(always)]
    pub(crate) fn add(&mut self, ctt: f64, stt: f64, fm: f64, q: f64, mm: f64) {
        self.f1 += fm * ctt;
        self.f2 += fm * stt;
        let (c2, cs2, s2) = (ctt * ctt, ctt * stt, stt * stt);
        self.q11 += q * c2;
        self.q12 += q * cs2;
        self.q22 += q * s2;
        self.m11 += mm * c2;
        self.m12 += mm * cs2;
        self.m22 += mm * s2;
    }

    /// [f1, f2, q11, q12, q22, m11, m12, m22].
    #[inline(always)]
    pub(crate) fn total(&self) -> [f64; 8] {
        [
            self.f1, self.f2, self.q11, self.q12, self.q22, self.m11, self.m12, self.m22,
        ]
    }
}

/// Sommerfeld angles (psi1, psi2), psi2 > psi1, of the ends of the half circle of directions
/// within 90 degrees of (cs, sn), for a journal along (ct, st) at eccentricity ratio eps
/// (be = sqrt(1 - eps^2)).
#[inline]
pub(crate) fn sommerfeld_arc(ct: f64, st: f64, eps: f64, be: f64, cs: f64, sn: f64) -> (f64, f64) {
    // phi1 = T* - theta - pi/2
    let cp1 = sn * ct - cs * st;
    let sp1 = -(cs * ct + sn * st);
    let p1 = (be * sp1).atan2(cp1 - eps);
    let p2raw = (-be * sp1).atan2(-cp1 - eps);
    (p1, p1 + (p2raw - p1).rem_euclid(2.0 * PI))
}

impl MrBearing {
    /// Validate the parameters and precompute the constants and the quadrature rule.
    pub fn new(spec: &MrBearingSpec) -> Result<Self> {
        let who = format!("MR bearing at node {}", spec.node);
        require_positive("radius", spec.radius, &who)?;
        require_positive("length", spec.length, &who)?;
        require_positive("clearance", spec.clearance, &who)?;
        require_positive("viscosity", spec.viscosity, &who)?;
        require("current", spec.current, &who, true, "")?;
        require_non_negative("turns", spec.turns, &who)?;
        let ratio = spec.plastic_viscosity_ratio;
        require(
            "plastic_viscosity_ratio",
            ratio,
            &who,
            ratio > 1.0,
            " and > 1",
        )?;
        require_non_negative("permeability", spec.permeability, &who)?;
        let law = spec.yield_law().map_err(|e| naming(e, &who))?;
        let n = default_points(&law);
        let m = match spec.mmf {
            MmfConvention::HalfTurns => 0.5,
            MmfConvention::FullTurns => 1.0,
        };
        // Attribute overflow to the factor that causes it: the turns alone, then the permeability,
        // then the current (an operating input, checked again at every evaluation).
        let mn2 = (m * spec.turns).powi(2);
        if !mn2.is_finite() {
            return Err(Error::invalid_number(
                "turns",
                spec.turns,
                format!("{who}: N^2 is not representable"),
            ));
        }
        let pull_per_a2 = spec.permeability * mn2 * PI * spec.radius * spec.length;
        if !pull_per_a2.is_finite() {
            return Err(Error::invalid_number(
                "permeability",
                spec.permeability,
                format!("{who}: mu_m N^2 pi R L is not representable"),
            ));
        }
        let k = 0.5 * spec.radius * spec.length.powi(3);
        let mu_p = spec.plastic_viscosity_ratio * spec.viscosity;
        if !(k.is_finite() && mu_p.is_finite()) {
            return Err(Error::invalid_number(
                "length",
                spec.length,
                format!("{who}: R L^3 or mu_p is not representable"),
            ));
        }
        let b = Self {
            spec: spec.clone(),
            k,
            fluid: MrFluid {
                mu_f: spec.viscosity,
                mu_p,
                yield_law: law,
            },
            pull_per_a2,
            circuit: None,
            pull_points: DEFAULT_PULL_POINTS,
            nodes: vec![],
            weights: vec![],
            half_rule: HalfRule::default(),
        };
        b.check_operating_current(spec.current, &who)?;
        b.with_quadrature_points(n)
    }

    /// The nominal current must keep the field and the pull representable.
    fn check_operating_current(&self, current: f64, who: &str) -> Result<()> {
        let u = current.abs() * self.spec.turns;
        if !(u.is_finite() && (self.pull_per_a2 * current * current).is_finite()) {
            return Err(Error::invalid_number(
                "current",
                current,
                format!("{who}: the MMF N I or the magnetic pull is not representable"),
            ));
        }
        Ok(())
    }

    /// The same bearing with its field and pull from a magnetic circuit (iron path, saturation,
    /// Maxwell stress) instead of H = I N / (2 h) and eq. 10: the spec's `permeability` and `mmf`
    /// are then not used (the circuit's fluid curve sets the film permeability, its gaps the
    /// MMF per gap). The pole faces must fit in the film: gaps * pole_length <= length.
    pub fn with_circuit(mut self, circuit: &MagneticCircuitSpec) -> Result<Self> {
        let who = self.name();
        let ci = MagneticCircuit::new(circuit)?;
        if ci.gaps() * circuit.pole_length > self.spec.length * (1.0 + 1e-12) {
            return Err(Error::invalid_number(
                "circuit.pole_length",
                circuit.pole_length,
                format!(
                    "{who}: {} pole faces of this length do not fit in the film length {} m",
                    circuit.gaps, self.spec.length
                ),
            ));
        }
        self.pull_points = ci.default_pull_points();
        self.circuit = Some(ci);
        if self.nodes.len() < 40 {
            self = self.with_quadrature_points(40)?;
        }
        Ok(self)
    }

    /// The same bearing with `n` trapezoidal points for the circuit's pull (3..=1024; default
    /// [`MagneticCircuit::default_pull_points`]).
    pub fn with_pull_points(mut self, n: usize) -> Result<Self> {
        self.pull_points = require_count("pull_points", n, 3..=MAX_PULL_POINTS)?;
        Ok(self)
    }

    /// The same bearing with `n` Gauss points per sub-arc (1..=[`MAX_POINTS`]).
    pub fn with_quadrature_points(mut self, n: usize) -> Result<Self> {
        (self.nodes, self.weights) = quadrature_rule(n)?;
        self.half_rule = HalfRule::new(&self.nodes, &self.weights);
        Ok(self)
    }

    /// Gauss points per sub-arc.
    pub fn quadrature_points(&self) -> usize {
        self.nodes.len()
    }

    /// The shared constitutive law of this bearing's fluid.
    pub fn fluid(&self) -> &MrFluid {
        &self.fluid
    }

    /// The magnetic circuit, if any.
    pub fn circuit(&self) -> Option<&MagneticCircuit> {
        self.circuit.as_ref()
    }

    /// Messages about the validity of the model for these parameters (empty when none).
    pub fn warnings(&self) -> Vec<String> {
        let mut w: Vec<String> =
            length_ratio_warning(&self.name(), self.spec.length, self.spec.radius)
                .into_iter()
                .collect();
        if let Some(c) = &self.circuit {
            w.extend(c.spec.warnings(&format!("{}: circuit", self.name())));
        }
        w
    }

    /// The magnetic pull alone at the nominal current (force and Jacobian), towards the wall.
    pub fn magnetic_pull(&self, x: f64, y: f64) -> ForceJacobian {
        self.magnetic_pull_at(x, y, self.spec.current)
    }

    /// The magnetic pull alone at the current I (A). The caller keeps e < c.
    pub fn magnetic_pull_at(&self, x: f64, y: f64, current: f64) -> ForceJacobian {
        let c = self.spec.clearance;
        match &self.circuit {
            None => {
                let e = (x * x + y * y).sqrt();
                pull(
                    self.pull_per_a2 * current * current,
                    (c - e) * (c + e),
                    x,
                    y,
                )
            }
            Some(ci) => ci.pull(
                self.spec.radius,
                c,
                x,
                y,
                current.abs() * self.spec.turns,
                self.pull_points,
            ),
        }
    }

    /// Field in the film H (A/m) and dH/dh (A/m^2) at film thickness h (m) and current I (A).
    #[inline]
    pub fn film_field(&self, h: f64, current: f64) -> (f64, f64) {
        match &self.circuit {
            None => {
                let hf = 0.5 * current.abs() * self.spec.turns / h;
                (hf, -hf / h)
            }
            Some(ci) => ci.field(h, current.abs() * self.spec.turns),
        }
    }

    /// Local yield stress tau0 (Pa) at film thickness h (m), nominal current.
    pub fn yield_stress(&self, h: f64) -> f64 {
        self.yield_stress_at(h, self.spec.current)
    }

    /// Local yield stress tau0 (Pa) at film thickness h (m) and current I (A).
    pub fn yield_stress_at(&self, h: f64, current: f64) -> f64 {
        self.fluid.yield_stress(self.film_field(h, current).0).0
    }

    /// Apparent viscosity (Pa s) at film thickness h and speed Omega, nominal current.
    pub fn apparent_viscosity(&self, h: f64, speed: f64) -> f64 {
        self.apparent_viscosity_at(
            h,
            Operating {
                speed,
                current: self.spec.current,
            },
        )
    }

    /// Apparent viscosity (Pa s) at film thickness h (m) and the operating point: the shared
    /// bi-viscous law at the Couette shear rate R |Omega| / h and the local field.
    pub fn apparent_viscosity_at(&self, h: f64, op: Operating) -> f64 {
        if self.fluid.coefficient() == 0.0 {
            return self.fluid.mu_f;
        }
        let tau0 = self.yield_stress_at(h, op.current);
        self.fluid
            .viscosity(self.spec.radius * op.speed.abs() / h, tau0)
            .mu
    }

    /// Pre-yield at h: R |Omega| (mu_p - mu_f) < h tau0(h).
    #[inline]
    pub(crate) fn pre_yield_at(&self, h: f64, s: f64, current: f64) -> bool {
        s < h * self.yield_stress_at(h, current)
    }

    /// s = R |Omega| (mu_p - mu_f) of the pre-yield test `s < h tau0(h)`, Pa m.
    #[inline]
    pub(crate) fn yield_shear(&self, speed: f64) -> f64 {
        self.spec.radius * speed.abs() * (self.fluid.mu_p - self.fluid.mu_f)
    }

    /// Pre-yield zone at this operating point, over the film thicknesses c - e..c + e; `None` for
    /// a Newtonian (yield-free) film.
    pub(crate) fn zone(&self, op: Operating, e: f64) -> Option<Zone> {
        let u = 0.5 * op.current.abs() * self.spec.turns;
        if u == 0.0 || self.fluid.coefficient() == 0.0 {
            return None;
        }
        // pre-yield <=> s < h tau0(h) =: phi(h),  s = R |Omega| (mu_p - mu_f)
        let (mu_f, mu_p) = (self.fluid.mu_f, self.fluid.mu_p);
        let s = self.spec.radius * op.speed.abs() * (mu_p - mu_f);
        if s == 0.0 {
            return Some(Zone::Always);
        }
        if self.circuit.is_some() {
            let c = self.spec.clearance;
            let mut roots = [0.0; MAX_ROOTS];
            // The integrand is continuous at a switch point: an error d in its position costs O(d^2).
            let n = roots_by_sampling(
                &mut |h| h * self.yield_stress_at(h, op.current) - s,
                c - e,
                c + e,
                12,
                1e-9 * c,
                &mut roots,
            );
            return Some(match n {
                0 if self.pre_yield_at(c, s, op.current) => Zone::Always,
                0 => Zone::Never,
                n => Zone::Numeric(roots, n),
            });
        }
        Some(match self.fluid.yield_law {
            // phi = A u^2 / h
            YieldLaw::Quadratic { coefficient } => Zone::Below(coefficient * u * u / s),
            // phi = k u^n h^(1 - n)
            YieldLaw::Power {
                coefficient,
                exponent,
            } => {
                let ku = coefficient * u.powf(exponent);
                if exponent > 1.0 {
                    Zone::Below((ku / s).powf(1.0 / (exponent - 1.0)))
                } else if exponent < 1.0 {
                    Zone::Above((s / ku).powf(1.0 / (1.0 - exponent)))
                } else if s < ku {
                    Zone::Always
                } else {
                    Zone::Never
                }
            }
            // phi = tau_s h tanh(kappa / h^2), kappa = A u^2 / tau_s. With r = h / sqrt(kappa):
            // phi = tau_s sqrt(kappa) f(r), f(r) = r tanh(1 / r^2), f rises from 0, peaks at
            // r* (sinh(2/r*^2) = 4/r*^2) and decays as 1/r: zero or two roots.
            YieldLaw::Saturating {
                coefficient,
                saturation,
            } => {
                let kappa = coefficient * u * u / saturation;
                let sk = kappa.sqrt();
                let target = s / (saturation * sk);
                let f = |r: f64| r * (1.0 / (r * r)).tanh();
                if target.partial_cmp(&f(R_STAR)) != Some(std::cmp::Ordering::Less) {
                    Zone::Never
                } else {
                    let r1 = bisect_newton(&f, target, 0.0, R_STAR);
                    let r2 = bisect_newton(&f, target, R_STAR, R_STAR.max(2.0 / target));
                    Zone::Between(r1 * sk, r2 * sk)
                }
            }
        })
    }

    /// (mu, dmu/dh) on the given branch; `om_abs` = |Omega| > 0 on the post-yield branch;
    /// `guess` warm-starts a circuit's solve (a neighbouring node's flux density).
    #[inline(always)]
    pub(crate) fn mu(
        &self,
        pre: bool,
        h: f64,
        om_abs: f64,
        current: f64,
        guess: &mut f64,
    ) -> (f64, f64) {
        if pre {
            return (self.fluid.mu_p, 0.0);
        }
        // mu = mu_f + tau0 h / (R |Omega|); d/dh through h and through the field H(h)
        let (hf, dhf) = match &self.circuit {
            None => self.film_field(h, current),
            Some(ci) => ci.field_near(h, current.abs() * self.spec.turns, guess),
        };
        let (tau0, dtau) = self.fluid.yield_stress(hf);
        let irw = 1.0 / (self.spec.radius * om_abs);
        (
            self.fluid.mu_f + tau0 * h * irw,
            (tau0 + h * dtau * dhf) * irw,
        )
    }

    crate::simd::compiled_twice! {
        /// The film force and Jacobian by quadrature (any zone; `None` = Newtonian mu_f).
        /// Compiled twice: for the baseline target and, dispatched at run time, for AVX2 + FMA
        /// (the lane kernel's 4-wide operations become single instructions; both give the same
        /// results).
        fn film_quadrature(&self, e: f64, s: &JournalState, op: Operating, zone: Option<Zone>)
            -> ForceJacobian => film_quadrature_body, film_quadrature_avx2;
    }

    /// The lane kernel serves every film but a magnetic circuit's (whose field solve is
    /// warm-started from node to node along each side of a sub-arc).
    #[inline(always)]
    fn lane_kernel(&self) -> bool {
        #[cfg(test)]
        if SCALAR_NODES.with(|c| c.get()) {
            return false;
        }
        self.circuit.is_none()
    }

    #[inline(always)]
    fn film_quadrature_body(
        &self,
        e: f64,
        s: &JournalState,
        op: Operating,
        zone: Option<Zone>,
    ) -> ForceJacobian {
        let c = self.spec.clearance;
        let om = op.speed;
        let (x, y) = (s.x, s.y);
        let ga = 2.0 * s.vx + om * y;
        let gb = 2.0 * s.vy - om * x;
        // hypot: no overflow of the squares at extreme (but representable) speeds and velocities
        let g = ga.hypot(gb);
        let eps = e / c;
        let be2 = (1.0 - eps) * (1.0 + eps);
        let be = be2.sqrt();
        let (ct, st) = if e > 0.0 { (x / e, y / e) } else { (1.0, 0.0) };
        let lanes = self.lane_kernel();
        // psi range of the pressurised arc, and the weight of the damping moments.
        let (psi1, psi2, half) = if g == 0.0 {
            (-PI, PI, 0.5)
        } else {
            let (p1, p2) = if lanes {
                sommerfeld_arc_lanes(ct, st, eps, be, ga / g, gb / g)
            } else {
                sommerfeld_arc(ct, st, eps, be, ga / g, gb / g)
            };
            (p1, p2, 1.0)
        };
        let zone = zone.unwrap_or(Zone::Never);
        // Break points: h(psi) = c be^2 / (1 + eps cos psi) = h_c.
        let mut brk = [0.0f64; 2 * MAX_ROOTS + 2];
        brk[0] = psi1;
        let mut nb = 1;
        let (hs, nh) = zone.thresholds();
        if eps > 0.0 {
            for &hc in &hs[..nh] {
                let cc = (c * be2 / hc - 1.0) / eps;
                if cc.abs() < 1.0 {
                    let a0 = cc.acos();
                    for base in [a0, -a0] {
                        let p = psi1 + (base - psi1).rem_euclid(2.0 * PI);
                        if p > psi1 && p < psi2 {
                            brk[nb] = p;
                            nb += 1;
                        }
                    }
                }
            }
        }
        brk[nb] = psi2;
        nb += 1;
        brk[..nb].sort_unstable_by(|a, b| a.total_cmp(b));
        let om_abs = om.abs();
        let s_yield = self.spec.radius * om_abs * (self.fluid.mu_p - self.fluid.mu_f);
        let iw0 = 1.0 / (c * c * c * be2 * be2 * be);
        let cbe2 = c * be2;
        let mut sums = FilmSums::default();
        let mut guesses = [0.0f64; 2];
        let film = Film {
            eps,
            be,
            cbe2,
            ct,
            st,
            ga,
            gb,
            iw0,
        };
        let mut acc = Moments::zero();
        // post-yield viscosity of the lane kernel: the quadratic law in closed form, others per node
        let quadratic = match self.fluid.yield_law {
            YieldLaw::Quadratic { coefficient } => {
                let u = 0.5 * op.current.abs() * self.spec.turns;
                Some(coefficient * u * u / (self.spec.radius * om_abs))
            }
            _ => None,
        };
        let per_node = |h: f64| self.mu(false, h, om_abs, op.current, &mut 0.0);
        for w in brk[..nb].windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a {
                continue;
            }
            let pm = 0.5 * (a + b);
            let hl = 0.5 * (b - a);
            let (spm, cpm) = pm.sin_cos();
            let hm = cbe2 / (1.0 + eps * cpm);
            let pre = zone
                .pre_yield(hm)
                .unwrap_or_else(|| self.pre_yield_at(hm, s_yield, op.current));
            if lanes {
                let visc = match (pre, quadratic) {
                    (true, _) => ArcViscosity::Constant(self.fluid.mu_p),
                    (false, Some(kq)) => ArcViscosity::Quadratic {
                        mu_f: self.fluid.mu_f,
                        kq,
                    },
                    (false, None) => ArcViscosity::PerNode(&per_node),
                };
                add_arc(&mut acc, &self.half_rule, &film, hl, (spm, cpm), &visc);
                continue;
            }
            let node = |cp: f64, sp: f64, wj: f64, side: usize| {
                let den = 1.0 + eps * cp;
                let iden = 1.0 / den;
                let cf = (cp + eps) * iden;
                let sf = be * sp * iden;
                let ctt = ct * cf - st * sf;
                let stt = st * cf + ct * sf;
                let h = cbe2 * iden;
                let wt = wj * hl * den * den * iw0;
                let g = ga * ctt + gb * stt;
                let (mu, dmu) = self.mu(pre, h, om_abs, op.current, &mut guesses[side]);
                let (fm, q, mm) = (mu * g * wt, (3.0 * mu / h - dmu) * g * wt, mu * wt);
                sums.add(ctt, stt, fm, q, mm);
            };
            symmetric_nodes(&self.nodes, &self.weights, hl, (spm, cpm), node);
        }
        let [f1, f2, q11, q12, q22, m11, m12, m22] = if lanes { acc.total() } else { sums.total() };
        let k = self.k;
        let (m11, m12, m22) = (half * m11, half * m12, half * m22);
        ForceJacobian {
            force: [-k * f1, -k * f2],
            jac: [
                [
                    -k * (q11 - om * m12),
                    -k * (q12 + om * m11),
                    -2.0 * k * m11,
                    -2.0 * k * m12,
                ],
                [
                    -k * (q12 - om * m22),
                    -k * (q22 + om * m12),
                    -2.0 * k * m12,
                    -2.0 * k * m22,
                ],
            ],
        }
    }

    /// Film force (without the pull) for a checked state.
    fn film(&self, e: f64, s: &JournalState, op: Operating) -> ForceJacobian {
        let c = self.spec.clearance;
        match self.zone(op, e) {
            None => newtonian_film(self.k * self.fluid.mu_f, c, e, s, op.speed),
            Some(Zone::Always) => newtonian_film(self.k * self.fluid.mu_p, c, e, s, op.speed),
            z => self.film_quadrature(e, s, op, z),
        }
    }
}

/// Default Gauss points per sub-arc of the MR bearing for a yield law (see the convergence test).
pub(crate) fn default_points(law: &YieldLaw) -> usize {
    match law {
        YieldLaw::Quadratic { .. } => 16,
        YieldLaw::Power { .. } => 24,
        YieldLaw::Saturating { .. } => 40,
    }
}

/// Root of f(r) = target on [lo, hi] for a function monotone there (bisection-safeguarded Newton
/// with a numerical slope; converges to rounding).
fn bisect_newton(f: &dyn Fn(f64) -> f64, target: f64, lo: f64, hi: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    let fa0 = if a > 0.0 { f(a) - target } else { -target };
    let rising = fa0 < 0.0;
    let mut r = 0.5 * (a + b);
    for _ in 0..200 {
        let fr = f(r) - target;
        if (fr < 0.0) == rising {
            a = r
        } else {
            b = r
        }
        let d = 1e-7 * r.max(1e-300);
        let slope = (f(r + d) - f(r - d)) / (2.0 * d);
        let mut next = r - fr / slope;
        if !(next > a && next < b) {
            next = 0.5 * (a + b);
        }
        if (next - r).abs() <= 4.0 * f64::EPSILON * r || b - a <= 4.0 * f64::EPSILON * b {
            return next;
        }
        r = next;
    }
    r
}

/// r* = argmax r tanh(1/r^2): sinh(2 s) = 4 s with s = 1/r^2.
const R_STAR: f64 = 0.958_415_807_627_590_4;

/// Pull force k(e) (x, y) and its Jacobian k (I + 3 x x^T / (c^2 - e^2)); w = c^2 - e^2.
#[inline]
fn pull(kpull: f64, w: f64, x: f64, y: f64) -> ForceJacobian {
    let iw = 1.0 / w;
    let km = kpull * iw * iw.sqrt();
    let k3 = 3.0 * km * iw;
    ForceJacobian {
        force: [km * x, km * y],
        jac: [
            [km + k3 * x * x, k3 * x * y, 0.0, 0.0],
            [k3 * x * y, km + k3 * y * y, 0.0, 0.0],
        ],
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n, accurate to rounding).
pub(crate) fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 {
                1.0
            } else if n == 1 {
                z
            } else {
                p1
            };
            let pnm1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pnm1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

impl Bearing for MrBearing {
    fn clearance(&self) -> f64 {
        self.spec.clearance
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        at_nominal_current(self, s, speed)
    }
    fn name(&self) -> String {
        format!("MR bearing at node {}", self.spec.node)
    }
    fn is_current_driven(&self) -> bool {
        true
    }
    fn nominal_current(&self) -> f64 {
        self.spec.current
    }
    fn force_jacobian_at(&self, s: &JournalState, op: Operating) -> Result<ForceJacobian> {
        let c = self.spec.clearance;
        check_current(|| self.name(), op.current)?;
        let e = check_state(|| self.name(), s, op.speed, c)?;
        let mut fj = self.film(e, s, op);
        if op.current != 0.0 && (self.pull_per_a2 > 0.0 || self.circuit.is_some()) {
            let p = self.magnetic_pull_at(s.x, s.y, op.current);
            for i in 0..2 {
                fj.force[i] += p.force[i];
                for j in 0..2 {
                    fj.jac[i][j] += p.jac[i][j];
                }
            }
        }
        check_finite(|| self.name(), s, fj)
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::bearing::short::tests::{
        fd_check, lcg_states, make_state, piecewise_circle, rotation_error,
    };
    use crate::bearing::short::ShortBearing;
    use crate::bearing::test_support::{
        assert_finite, jac_err, st, uniform, vec_err, yield_laws as laws,
    };
    use crate::model::ShortBearingSpec;
    use crate::reference::{table2_bearing, IRON, MR_FLUID};
    use proptest::prelude::*;

    const MU0: f64 = 4e-7 * PI;

    /// The paper's Table 2 MR bearing with A = 1e-10 and mu_r = 5.
    fn table2() -> MrBearingSpec {
        MrBearingSpec {
            permeability: 5.0 * MU0,
            mmf: MmfConvention::HalfTurns,
            ..table2_bearing(0, 1.0)
        }
    }

    /// The short bearing of the geometry of `spec` with the Newtonian viscosity `viscosity`.
    fn newtonian_twin(spec: &MrBearingSpec, viscosity: f64) -> ShortBearing {
        ShortBearing::new(&ShortBearingSpec {
            node: 0,
            support: None,
            radius: spec.radius,
            length: spec.length,
            clearance: spec.clearance,
            viscosity,
        })
        .unwrap()
    }

    /// The film quadrature's AVX2 + FMA build gives the bits of its baseline build (every
    /// yield law, with and without a magnetic circuit, at currents from 0 to 3 A).
    #[test]
    fn avx2_build_of_the_film_quadrature_is_the_portable_build() {
        if !crate::simd::has_avx2_fma() {
            eprintln!("no AVX2 + FMA on this CPU: both runs take the portable build");
        }
        let circuit: crate::bearing::field::MagneticCircuitSpec = serde_json::from_str(
            r#"{"gaps": 2, "pole_length": 0.02, "iron_length": 0.1, "iron_area_ratio": 0.8,
                "iron": {"curve": "froehlich_kennelly", "relative_permeability": 2000, "saturation_polarization": 1.6},
                "fluid": {"curve": "froehlich_kennelly", "relative_permeability": 5, "saturation_polarization": 0.8}}"#,
        )
        .unwrap();
        let bits = |f: &ForceJacobian| -> Vec<u64> {
            f.force
                .iter()
                .chain(f.jac.iter().flatten())
                .map(|v| v.to_bits())
                .collect()
        };
        let mut compared = 0;
        for (k, law) in laws().into_iter().enumerate() {
            for with_circuit in [false, true] {
                let mut spec = table2();
                spec.set_law(law);
                spec.circuit = with_circuit.then(|| circuit.clone());
                let b = match &spec.circuit {
                    Some(c) => MrBearing::new(&spec).unwrap().with_circuit(c).unwrap(),
                    None => MrBearing::new(&spec).unwrap(),
                };
                for (i, p) in lcg_states(40, 7 + k as u64).into_iter().enumerate() {
                    let (s, om, _) = make_state(spec.clearance, p);
                    let op = Operating {
                        speed: om,
                        current: 3.0 * (i % 4) as f64 / 3.0,
                    };
                    let fast = b.force_jacobian_at(&s, op);
                    let base = crate::simd::portable(|| b.force_jacobian_at(&s, op));
                    match (fast, base) {
                        (Ok(f), Ok(g)) => {
                            assert_eq!(
                                bits(&f),
                                bits(&g),
                                "{law:?}, circuit {with_circuit}, {s:?}, {op:?}"
                            );
                            compared += 1;
                        }
                        (f, g) => assert_eq!(f.is_ok(), g.is_ok(), "{f:?} vs {g:?}"),
                    }
                }
            }
        }
        assert!(compared > 300, "{compared}");
    }

    fn film_only(mut s: MrBearingSpec) -> MrBearingSpec {
        s.permeability = 0.0;
        s
    }

    /// Independent reference: the raw pressure with the local bi-viscous viscosity, max(p, 0), and
    /// an adaptive rule in T over [0, 2 pi) with break points at the sign changes of p and at the
    /// yield switches (both found by sampling and bisection).
    fn brute(b: &MrBearing, s: &JournalState, om: f64) -> [f64; 2] {
        let sp = &b.spec;
        let (c, l, r) = (sp.clearance, sp.length, sp.radius);
        let mu_f = sp.viscosity;
        let mu_p = sp.plastic_viscosity_ratio * mu_f;
        let hh = |t: f64| c - s.x * t.cos() - s.y * t.sin();
        let mu = |h: f64| {
            let tau0 = b.yield_stress(h);
            let gd = r * om.abs() / h;
            let gdc = tau0 / (mu_p - mu_f);
            if gd < gdc {
                mu_p
            } else if tau0 == 0.0 {
                mu_f
            } else {
                mu_f + tau0 / gd
            }
        };
        let w = |t: f64| {
            let (ct, sn) = (t.cos(), t.sin());
            om * (s.x * sn - s.y * ct) + 2.0 * (-s.vx * ct - s.vy * sn)
        };
        let pre = |t: f64| {
            let h = hh(t);
            r * om.abs() * (mu_p - mu_f) < h * b.yield_stress(h)
        };
        let f = |t: f64| {
            let (ct, sn) = (t.cos(), t.sin());
            let h = hh(t);
            // int_{-L/2}^{L/2} max(p, 0) dz with p = 3 mu / h^3 (z^2 - L^2/4) W
            let pz = (-(l.powi(3)) / 6.0 * 3.0 * mu(h) / (h * h * h) * w(t)).max(0.0);
            [-r * pz * ct, -r * pz * sn]
        };
        let sign_w = |t: f64| w(t) > 0.0;
        piecewise_circle(&f, &sign_w, &pre)
    }

    #[test]
    fn zero_current_equals_newtonian() {
        let mut spec = table2();
        spec.current = 0.0;
        let mr = MrBearing::new(&spec).unwrap();
        let sb = newtonian_twin(&spec, spec.viscosity);
        let (mut wf, mut wj) = (0.0f64, 0.0f64);
        for p in lcg_states(200, 11) {
            let (s, om, _) = make_state(spec.clearance, p);
            let a = mr.force_jacobian(&s, om).unwrap();
            let b = sb.force_jacobian(&s, om).unwrap();
            assert_eq!(a, b);
            // The quadrature path itself, run on the Newtonian film, against the closed form.
            let e = s.x.hypot(s.y);
            let q = mr.film_quadrature(
                e,
                &s,
                Operating {
                    speed: om,
                    current: 0.0,
                },
                None,
            );
            if b.force != [0.0, 0.0] {
                wf = wf.max(vec_err(q.force, b.force));
                wj = wj.max(jac_err(&q.jac, &b.jac));
            }
        }
        eprintln!("MR quadrature (16 points) on a Newtonian film vs closed form: force {wf:e}, Jacobian {wj:e}");
        assert!(wf < 1e-12 && wj < 1e-11);
    }

    #[test]
    fn zero_speed_is_newtonian_with_plastic_viscosity() {
        let spec = film_only(table2());
        let mr = MrBearing::new(&spec).unwrap();
        let sb = newtonian_twin(&spec, spec.viscosity * spec.plastic_viscosity_ratio);
        let c = spec.clearance;
        let s = st(0.3 * c, -0.2 * c, 1e-4, -3e-4);
        let (a, b) = (
            mr.force_jacobian(&s, 0.0).unwrap(),
            sb.force_jacobian(&s, 0.0).unwrap(),
        );
        assert!(vec_err(a.force, b.force) < 1e-14 && jac_err(&a.jac, &b.jac) < 1e-14);
        // At rest: zero film force, finite Jacobian; the pull remains.
        let fj = mr.force_jacobian(&st(0.3 * c, 0.0, 0.0, 0.0), 0.0).unwrap();
        assert_eq!(fj.force, [0.0, 0.0]);
        assert!(fj.jac.iter().flatten().all(|v| v.is_finite()));
        let full = MrBearing::new(&table2()).unwrap();
        let fj = full.force_jacobian(&st(0.0, 0.0, 0.0, 0.0), 0.0).unwrap();
        assert_eq!(fj.force, [0.0, 0.0]);
        assert!(fj.jac.iter().flatten().all(|v| v.is_finite()));
        // Rest with rotation but no squeeze in a yield-affected film: A = B = 0 at the centre.
        let fj = full.force_jacobian(&st(0.0, 0.0, 0.0, 0.0), 300.0).unwrap();
        assert_eq!(fj.force, [0.0, 0.0]);
        assert!(fj.jac.iter().flatten().all(|v| v.is_finite()));
    }

    /// Convergence of the Gauss rule per sub-arc: default points vs 200 points, eps up to 0.95.
    #[test]
    fn quadrature_convergence() {
        let mut states = lcg_states(60, 5);
        for k in 0..12 {
            states.push((
                0.95,
                -3.0 + 0.5 * k as f64,
                0.3 * (k as f64 - 6.0),
                0.7,
                400.0 - 70.0 * k as f64,
            ));
        }
        for law in laws() {
            let mut spec = film_only(table2());
            spec.set_law(law);
            let b = MrBearing::new(&spec).unwrap();
            let fine = b.clone().with_quadrature_points(200).unwrap();
            let mut report = Vec::new();
            for n in [8usize, 12, 15, 16, 24, 32, 40] {
                let bn = b.clone().with_quadrature_points(n).unwrap();
                let (mut wf, mut wj) = (0.0f64, 0.0f64);
                for &(eps, th, vx, vy, om) in &states {
                    for om in [om, 0.05 * om] {
                        let (s, om, _) = make_state(spec.clearance, (eps, th, vx, vy, om));
                        let r = fine.force_jacobian(&s, om).unwrap();
                        if r.force == [0.0, 0.0] {
                            continue;
                        }
                        let a = bn.force_jacobian(&s, om).unwrap();
                        wf = wf.max(vec_err(a.force, r.force));
                        wj = wj.max(jac_err(&a.jac, &r.jac));
                    }
                }
                report.push(format!("n={n}: F {wf:.1e} J {wj:.1e}"));
                if n == b.quadrature_points() {
                    assert!(wf < 1e-8 && wj < 1e-7, "{law:?} n={n}: {wf:e} {wj:e}");
                }
            }
            eprintln!(
                "{law:?} (default n = {}): {}",
                b.quadrature_points(),
                report.join(", ")
            );
        }
    }

    #[test]
    fn matches_brute_force_pressure_quadrature() {
        for law in laws() {
            let mut spec = film_only(table2());
            spec.set_law(law);
            let b = MrBearing::new(&spec).unwrap();
            let mut worst: f64 = 0.0;
            for p in lcg_states(25, 3) {
                for scale in [1.0, 0.02] {
                    let (s, om, _) = make_state(spec.clearance, (p.0, p.1, p.2, p.3, p.4 * scale));
                    let f = b.force(&s, om).unwrap();
                    let r = brute(&b, &s, om);
                    worst = worst.max(vec_err(f, r));
                }
            }
            eprintln!("{law:?}: brute-force worst rel. error {worst:e}");
            assert!(worst < 1e-8, "{law:?}: {worst:e}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let c = table2().clearance;
        let mut worst: f64 = 0.0;
        for law in laws() {
            for mmf in [MmfConvention::HalfTurns, MmfConvention::FullTurns] {
                for (current, perm) in [
                    (0.3, 0.0),
                    (1.0, 0.0),
                    (2.0, 0.0),
                    (1.0, 5.0 * MU0),
                    (-0.7, 2.0 * MU0),
                ] {
                    let mut spec = table2();
                    spec.set_law(law);
                    spec.mmf = mmf;
                    spec.current = current;
                    spec.permeability = perm;
                    let b = MrBearing::new(&spec).unwrap();
                    for (k, p) in lcg_states(12, 17).into_iter().enumerate() {
                        let om = [500.0, 50.0, 5.0, -300.0][k % 4];
                        let (s, om, vs) = make_state(c, (p.0, p.1, p.2, p.3, om));
                        let g = (2.0 * s.vx + om * s.y).hypot(2.0 * s.vy - om * s.x);
                        if g < 1e-2 * vs {
                            continue;
                        }
                        let err = fd_check(&b, &s, om, vs);
                        assert!(
                            err < 1e-6,
                            "{law:?} {mmf:?} I={current} state {s:?} om {om}: {err:e}"
                        );
                        worst = worst.max(err);
                    }
                }
            }
        }
        eprintln!("MR FD Jacobian worst rel. error {worst:e}");
    }

    /// The local viscosity never decreases with the current, so the film force grows with it. For
    /// the saturating law only the first statement is exact: once the film saturates, the extra
    /// viscosity sits on the thick side of the arc and can turn the force slightly, so there the
    /// magnitude is only checked against the Newtonian film.
    #[test]
    fn force_grows_with_current() {
        let c = table2().clearance;
        for law in laws() {
            let saturating = matches!(law, YieldLaw::Saturating { .. });
            for p in lcg_states(10, 23) {
                let (s, om, _) = make_state(c, p);
                let mut last = 0.0;
                for current in [0.0, 0.25, 0.5, 1.0, 2.0] {
                    let mut spec = film_only(table2());
                    spec.set_law(law);
                    spec.current = current;
                    let b = MrBearing::new(&spec).unwrap();
                    let f = b.force(&s, om).unwrap();
                    let m = f[0].hypot(f[1]);
                    assert!(
                        m >= last * (1.0 - 1e-12),
                        "{law:?} I={current}: {m} < {last}"
                    );
                    if !saturating || current == 0.0 {
                        last = m;
                    }
                    let mut lower = spec.clone();
                    lower.current = 0.9 * current;
                    let bl = MrBearing::new(&lower).unwrap();
                    for h in [1e-6, 3e-6, 1e-5, 1.9e-5] {
                        assert!(b.apparent_viscosity(h, om) >= bl.apparent_viscosity(h, om));
                    }
                }
            }
        }
    }

    #[test]
    fn magnetic_pull_formula_and_stiffness() {
        let spec = table2();
        let b = MrBearing::new(&spec).unwrap();
        let (c, r, l) = (spec.clearance, spec.radius, spec.length);
        let um = spec.current * spec.turns / 2.0;
        let k0 = PI * spec.permeability * um * um * r * l / c.powi(3);
        let p0 = b.magnetic_pull(0.0, 0.0);
        assert_eq!(p0.force, [0.0, 0.0]);
        assert!((p0.jac[0][0] - k0).abs() < 1e-12 * k0 && (p0.jac[1][1] - k0).abs() < 1e-12 * k0);
        assert!(p0.jac[0][1] == 0.0 && p0.jac[1][0] == 0.0);
        for eps in [1e-9, 0.2, 0.7, 0.95] {
            let e = eps * c;
            let (ux, uy) = (0.6, -0.8);
            let p = b.magnetic_pull(e * ux, e * uy);
            let fm = spec.permeability * um * um * PI * r * l * e / (c * c - e * e).powf(1.5);
            assert!((p.force[0] - fm * ux).hypot(p.force[1] - fm * uy) < 1e-12 * fm);
        }
        // FullTurns uses U_m = I N: four times the pull.
        let mut s2 = spec.clone();
        s2.mmf = MmfConvention::FullTurns;
        let p4 = MrBearing::new(&s2).unwrap().magnetic_pull(0.3 * c, 0.1 * c);
        let p1 = b.magnetic_pull(0.3 * c, 0.1 * c);
        assert!((p4.force[0] - 4.0 * p1.force[0]).abs() < 1e-12 * p4.force[0].abs());
        // The bearing force is film + pull.
        let s = st(0.4 * c, 0.1 * c, 1e-3, -2e-3);
        let tot = b.force(&s, 200.0).unwrap();
        let film = MrBearing::new(&film_only(spec))
            .unwrap()
            .force(&s, 200.0)
            .unwrap();
        let p = b.magnetic_pull(s.x, s.y);
        assert!((tot[0] - film[0] - p.force[0]).abs() < 1e-9 * tot[0].abs().max(p.force[0].abs()));
    }

    #[test]
    fn saturating_switch_points_solve_the_yield_condition() {
        let mut spec = table2();
        spec.set_law(YieldLaw::Saturating {
            coefficient: 1e-10,
            saturation: 5e4,
        });
        let b = MrBearing::new(&spec).unwrap();
        let om = 5.0;
        let s = spec.radius * om * (b.fluid.mu_p - b.fluid.mu_f);
        match b.zone(
            Operating {
                speed: om,
                current: spec.current,
            },
            0.0,
        ) {
            Some(Zone::Between(h1, h2)) => {
                for h in [h1, h2] {
                    assert!((h * b.yield_stress(h) - s).abs() < 1e-12 * s, "{h}");
                }
                assert!(h1 < h2);
            }
            z => panic!("{z:?}"),
        }
        assert_eq!(
            b.zone(
                Operating {
                    speed: 5000.0,
                    current: spec.current
                },
                0.0
            ),
            Some(Zone::Never)
        );
    }

    /// Force and Jacobian of `b` through the scalar node loop (the reference of the lane kernel).
    fn scalar_nodes(b: &MrBearing, s: &JournalState, op: Operating) -> ForceJacobian {
        SCALAR_NODES.with(|c| c.set(true));
        let r = b.force_jacobian_at(s, op).unwrap();
        SCALAR_NODES.with(|c| c.set(false));
        r
    }

    /// The lane kernel against the scalar node loop: every yield law (the quadratic law in closed
    /// form, the others per node), eccentricities up to 0.99, currents 0..2 A, speeds
    /// -800..800 rad/s and slow ones (pre-yield arcs), the pull off (film only) and on.
    #[test]
    fn lane_kernel_matches_scalar_nodes() {
        let mut u = uniform(0x5eed);
        let (mut wf, mut wj, mut differ, mut total, mut quadrature) = (0.0f64, 0.0f64, 0, 0, 0);
        for (il, law) in laws().into_iter().enumerate() {
            for pull in [false, true] {
                let mut spec = table2();
                spec.set_law(law);
                if !pull {
                    spec = film_only(spec);
                }
                let b = MrBearing::new(&spec).unwrap();
                let c = spec.clearance;
                for k in 0..1000 {
                    // a third of the states at eps 0.95..0.99
                    let eps = if k % 3 == 0 {
                        0.95 + 0.04 * u()
                    } else {
                        0.95 * u()
                    };
                    let om = if k % 4 == 0 {
                        20.0 * u() - 10.0
                    } else {
                        1600.0 * u() - 800.0
                    };
                    let (s, om, _) = make_state(
                        c,
                        (
                            eps,
                            PI * (2.0 * u() - 1.0),
                            4.0 * u() - 2.0,
                            4.0 * u() - 2.0,
                            om,
                        ),
                    );
                    let op = Operating {
                        speed: om,
                        current: 2.0 * u(),
                    };
                    let new = b.force_jacobian_at(&s, op).unwrap();
                    let old = scalar_nodes(&b, &s, op);
                    total += 1;
                    if matches!(b.zone(op, eps * c), Some(z) if z != Zone::Always) {
                        quadrature += 1;
                    }
                    if new != old {
                        differ += 1;
                    }
                    if old.force != [0.0, 0.0] {
                        let ef = vec_err(new.force, old.force);
                        assert!(ef < 1e-12, "law {il} {s:?} {op:?}: force {ef:e}");
                        wf = wf.max(ef);
                    }
                    let ej = jac_err(&new.jac, &old.jac);
                    assert!(ej < 1e-12, "law {il} {s:?} {op:?}: Jacobian {ej:e}");
                    wj = wj.max(ej);
                }
            }
        }
        eprintln!("MR lane kernel vs scalar nodes, {total} states ({quadrature} by quadrature, {differ} not bit-equal): force {wf:.1e}, Jacobian {wj:.1e}");
        // the comparison compares two different computations
        assert!(
            differ > total / 4 && quadrature > total / 2,
            "{differ} {quadrature} of {total}"
        );
    }

    #[test]
    fn viscosity_law() {
        let b = MrBearing::new(&table2()).unwrap();
        let (mu_f, mu_p) = (0.09, 1.8);
        // Pre-yield cap at small h (low speed), mu_f + tau0/gd at large h, continuity at h_c.
        assert!((b.apparent_viscosity(1e-6, 1.0) - mu_p).abs() < 1e-15);
        let h = 10e-6;
        let om = 500.0;
        let tau0 = b.yield_stress(h);
        let gd = 33.35e-3 * om / h;
        assert!((b.apparent_viscosity(h, om) - (mu_f + tau0 / gd)).abs() < 1e-14);
        let Some(Zone::Below(hc)) = b.zone(
            Operating {
                speed: om,
                current: 1.0,
            },
            0.0,
        ) else {
            panic!()
        };
        assert!((b.apparent_viscosity(hc * (1.0 + 1e-12), om) - mu_p).abs() < 1e-9);
        // Omega = 0: mu = mu_p everywhere.
        assert!((b.apparent_viscosity(h, 0.0) - mu_p).abs() < 1e-15);
    }

    #[test]
    fn bad_input_errors() {
        let b = MrBearing::new(&table2()).unwrap();
        let c = table2().clearance;
        assert!(matches!(
            b.force(&st(f64::NAN, 0.0, 0.0, 0.0), 1.0),
            Err(Error::InvalidState { .. })
        ));
        assert!(matches!(
            b.force(&st(0.0, 0.0, 0.0, 0.0), f64::INFINITY),
            Err(Error::InvalidState { .. })
        ));
        assert!(matches!(
            b.force(&st(0.0, c, 0.0, 0.0), 1.0),
            Err(Error::Contact { .. })
        ));
        type Edit = Box<dyn Fn(&mut MrBearingSpec)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("radius", Box::new(|s| s.radius = -1.0)),
            ("length", Box::new(|s| s.length = 0.0)),
            ("clearance", Box::new(|s| s.clearance = f64::NAN)),
            ("viscosity", Box::new(|s| s.viscosity = 0.0)),
            ("current", Box::new(|s| s.current = f64::INFINITY)),
            ("turns", Box::new(|s| s.turns = -3.0)),
            (
                "plastic_viscosity_ratio",
                Box::new(|s| s.plastic_viscosity_ratio = 1.0),
            ),
            ("permeability", Box::new(|s| s.permeability = -1.0)),
            (
                "yield_coefficient",
                Box::new(|s| s.set_law(YieldLaw::Quadratic { coefficient: -1.0 })),
            ),
            (
                "yield_exponent",
                Box::new(|s| {
                    s.set_law(YieldLaw::Power {
                        coefficient: 1.0,
                        exponent: 0.0,
                    })
                }),
            ),
            (
                "yield_saturation",
                Box::new(|s| {
                    s.set_law(YieldLaw::Saturating {
                        coefficient: 1.0,
                        saturation: 0.0,
                    })
                }),
            ),
        ];
        for (field, f) in cases {
            let mut s = table2();
            f(&mut s);
            match MrBearing::new(&s) {
                Err(Error::InvalidModel { field: got, .. }) => assert_eq!(got, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        assert!(b.clone().with_quadrature_points(0).is_err());
        // Table 2: L/D = 1.5, the short-bearing warning is raised.
        assert_eq!(b.warnings().len(), 1);
        // Near the wall: finite.
        let fj = b
            .force_jacobian(&st((1.0 - 1e-10) * c, 0.0, 1e-4, 0.0), 100.0)
            .unwrap();
        assert_finite(&fj);
    }

    /// Finite in, finite out, or a clear error: an extreme but representable speed gives the
    /// film force (not the pull alone), an overflowing velocity an error.
    #[test]
    fn extreme_speed_and_velocity() {
        let spec = table2();
        let b = MrBearing::new(&spec).unwrap();
        let c = spec.clearance;
        let sb = newtonian_twin(&spec, spec.viscosity);
        let s = st(0.3 * c, -0.2 * c, 0.0, 0.0);
        // Post-yield at this speed: mu = mu_f + tau0 h / (R Omega) = mu_f to 1e-190; the Newtonian
        // force is linear in the speed at rest.
        let f = b.force(&s, 1e200).unwrap();
        let r = sb.force(&s, 100.0).unwrap();
        assert!(vec_err(f, [r[0] * 1e198, r[1] * 1e198]) < 1e-12, "{f:?}");
        assert!(b
            .force_jacobian(&s, 1e200)
            .unwrap()
            .jac
            .iter()
            .flatten()
            .all(|v| v.is_finite()));
        assert!(matches!(
            b.force(&st(0.3 * c, -0.2 * c, 0.0, 1e300), 100.0),
            Err(Error::InvalidState { .. })
        ));
        assert!(matches!(
            b.force(&st(0.3 * c, -0.2 * c, 1e300, 0.0), 0.0),
            Err(Error::InvalidState { .. })
        ));
        for (state, speed) in [
            (s, 1e300),
            (st(0.3 * c, 0.0, 1e150, -1e150), 1e150),
            (st(0.3 * c, 0.0, 1e-300, 0.0), 0.0),
        ] {
            match b.force_jacobian(&state, speed) {
                Ok(fj) => assert_finite(&fj),
                Err(Error::InvalidState { .. }) => {}
                Err(e) => panic!("{e}"),
            }
        }
        // The same rule for the short bearing.
        let f = sb.force(&s, 1e200).unwrap();
        assert!(vec_err(f, [r[0] * 1e198, r[1] * 1e198]) < 1e-12);
        assert!(matches!(
            sb.force(&st(0.3 * c, -0.2 * c, 0.0, 1e300), 100.0),
            Err(Error::InvalidState { .. })
        ));
    }

    /// Overflow is reported against the parameter that causes it.
    #[test]
    fn overflow_names_the_right_field() {
        for (field, edit) in [
            (
                "turns",
                Box::new(|s: &mut MrBearingSpec| s.turns = 1e300)
                    as Box<dyn Fn(&mut MrBearingSpec)>,
            ),
            (
                "current",
                Box::new(|s: &mut MrBearingSpec| s.current = 1e300),
            ),
            (
                "current",
                Box::new(|s: &mut MrBearingSpec| s.current = 1e160),
            ),
            (
                "permeability",
                Box::new(|s: &mut MrBearingSpec| s.permeability = 1e306),
            ),
        ] {
            let mut s = table2();
            edit(&mut s);
            match MrBearing::new(&s) {
                Err(e @ Error::InvalidModel { .. }) => {
                    let Error::InvalidModel {
                        field: f, value, ..
                    } = &e
                    else {
                        unreachable!()
                    };
                    assert_eq!(f, field);
                    // exponent notation, not hundreds of digits
                    assert!(value.contains('e') && value.len() < 12, "{e}");
                }
                other => panic!("{field}: {other:?}"),
            }
        }
        // An evaluation-time current that overflows the pull or the field is an error too.
        let b = MrBearing::new(&table2()).unwrap();
        let s = st(1e-6, 2e-6, 1e-4, 0.0);
        assert!(matches!(
            b.force_at(
                &s,
                Operating {
                    speed: 100.0,
                    current: f64::NAN
                }
            ),
            Err(Error::InvalidModel { .. })
        ));
        assert!(matches!(
            b.force_at(
                &s,
                Operating {
                    speed: 100.0,
                    current: 1e200
                }
            ),
            Err(Error::InvalidState { .. })
        ));
    }

    #[test]
    fn current_is_an_input_of_each_call() {
        let b = MrBearing::new(&table2()).unwrap();
        let c = table2().clearance;
        for p in lcg_states(10, 29) {
            let (s, om, _) = make_state(c, p);
            for current in [0.0, 0.4, -1.3] {
                let mut spec = table2();
                spec.current = current;
                let rebuilt = MrBearing::new(&spec).unwrap();
                let op = Operating { speed: om, current };
                assert_eq!(
                    b.force_jacobian_at(&s, op).unwrap(),
                    rebuilt.force_jacobian(&s, om).unwrap()
                );
                assert_eq!(
                    b.apparent_viscosity_at(0.7 * c, op),
                    rebuilt.apparent_viscosity(0.7 * c, om)
                );
            }
        }
        assert_eq!(b.nominal_current(), 1.0);
    }

    /// The paper's field and pull are the magnetic circuit without iron (gaps = 2, pole faces of
    /// L/2, a linear fluid of the film permeability): same forces through the numerical switch
    /// points and the Maxwell-stress pull.
    #[test]
    fn paper_field_is_the_circuit_without_iron() {
        use crate::bearing::field::{BhCurve, MU0 as MU0_SI};
        let mut spec = table2();
        spec.permeability = 5.0 * MU0_SI;
        let paper = MrBearing::new(&spec)
            .unwrap()
            .with_quadrature_points(40)
            .unwrap();
        let circuit = MagneticCircuitSpec {
            gaps: 2,
            pole_length: spec.length / 2.0,
            iron_length: 0.0,
            iron_area_ratio: 1.0,
            iron: BhCurve::Linear {
                relative_permeability: 1000.0,
            },
            fluid: BhCurve::Linear {
                relative_permeability: 5.0,
            },
        };
        let mut s0 = spec.clone();
        s0.permeability = 0.0;
        let with = MrBearing::new(&s0).unwrap().with_circuit(&circuit).unwrap();
        let (mut wf, mut wj) = (0.0f64, 0.0f64);
        for law in laws() {
            let (mut p, mut w) = (paper.clone(), with.clone());
            p.spec.set_law(law);
            p.fluid.yield_law = law;
            w.spec.set_law(law);
            w.fluid.yield_law = law;
            for (k, st_) in lcg_states(30, 37).into_iter().enumerate() {
                let om = [400.0, 40.0, 4.0][k % 3];
                let (s, om, _) = make_state(spec.clearance, (st_.0, st_.1, st_.2, st_.3, om));
                let (a, b) = (
                    p.force_jacobian(&s, om).unwrap(),
                    w.force_jacobian(&s, om).unwrap(),
                );
                wf = wf.max(vec_err(b.force, a.force));
                wj = wj.max(jac_err(&b.jac, &a.jac));
            }
        }
        eprintln!(
            "MR bearing, paper field vs circuit without iron: force {wf:.1e}, Jacobian {wj:.1e}"
        );
        assert!(wf < 1e-9 && wj < 1e-8);
        // The circuit replaces the paper's pull: the spec's permeability is not used.
        let replaced = paper.clone().with_circuit(&circuit).unwrap();
        let s = st(0.5 * spec.clearance, 0.1 * spec.clearance, 0.0, 0.0);
        assert_eq!(
            replaced.magnetic_pull_at(s.x, s.y, 1.0),
            with.magnetic_pull_at(s.x, s.y, 1.0)
        );
        // Bad circuits are refused, naming the field.
        let mut long = circuit.clone();
        long.pole_length = 0.06;
        assert!(
            matches!(with.clone().with_circuit(&long), Err(Error::InvalidModel { field, .. }) if field == "circuit.pole_length")
        );
        assert!(with.clone().with_pull_points(2).is_err());
    }

    #[test]
    fn saturating_circuit_jacobian_matches_finite_differences() {
        let mut spec = table2();
        spec.permeability = 0.0;
        spec.clearance = 1e-4;
        spec.set_law(YieldLaw::Saturating {
            coefficient: 3.8e-6,
            saturation: 5e4,
        });
        let circuit = MagneticCircuitSpec {
            gaps: 2,
            pole_length: 0.03,
            iron_length: 0.15,
            iron_area_ratio: 0.7,
            iron: IRON,
            fluid: MR_FLUID,
        };
        let b = MrBearing::new(&spec)
            .unwrap()
            .with_circuit(&circuit)
            .unwrap();
        let mut worst: f64 = 0.0;
        for (k, p) in lcg_states(24, 43).into_iter().enumerate() {
            for current in [0.2, 2.0] {
                let om = [500.0, 50.0, 5.0][k % 3];
                let (s, om, vs) = make_state(spec.clearance, (p.0, p.1, p.2, p.3, om));
                let g = (2.0 * s.vx + om * s.y).hypot(2.0 * s.vy - om * s.x);
                if g < 1e-2 * vs {
                    continue;
                }
                let mut bc = b.clone();
                bc.spec.current = current;
                let err = fd_check(&bc, &s, om, vs);
                assert!(err < 1e-6, "I {current} {s:?} om {om}: {err:e}");
                worst = worst.max(err);
            }
        }
        eprintln!("MR bearing with a saturating circuit: FD Jacobian worst rel. error {worst:e}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn rotational_invariance(eps in 0.0..0.95f64, th in -PI..PI, vx in -2.0..2.0f64, vy in -2.0..2.0f64,
                                 om in -800.0..800.0f64, rot in -PI..PI, law in 0usize..5) {
            let mut spec = table2();
            spec.set_law(laws()[law]);
            let b = MrBearing::new(&spec).unwrap();
            let (s, om, _) = make_state(spec.clearance, (eps, th, vx, vy, om));
            let (err, scale) = rotation_error(&b, &s, om, rot);
            prop_assert!(err <= 1e-10 * scale);
        }
    }
}
