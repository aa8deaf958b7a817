//! Squeeze-film damper (SFD): a non-rotating short film around the outer ring of a rolling bearing,
//! in parallel with a centring spring (squirrel cage), Newtonian or magnetorheological.
//!
//! # Film
//! The damper journal precesses but does not spin, so the Reynolds equation keeps only the squeeze
//! term. Short length (axial flow only; Vance, *Rotordynamics of Turbomachinery*, 1988, ch. 6;
//! San Andres, *Squeeze film dampers*, lecture notes):
//!
//! ```text
//! p(T, z) = (6 mu / h^3) (z^2 - L^2/4) dh/dt,  h = c - x cos T - y sin T,  dh/dt = -vx cos T - vy sin T
//! F = -R int int p (cos T, sin T) dz dT = -(R L^3 / 2) int mu g (cos T, sin T) / h^3 dT,  g = -2 dh/dt
//! ```
//!
//! (the short journal bearing of [`super::short`] at zero spin). Cavitation:
//! * pi film (Gumbel): p = max(p, 0); the pressurised half circle is where the gap closes
//!   (g > 0), centred on the velocity direction; closed form (the short-bearing one at Omega = 0).
//! * 2 pi film (no cavitation: pressurised supply, end seals that keep the film full): the whole
//!   circle; the force is linear in the velocity, F = -R L^3 mu M v, M_ij = int u_i u_j / h^3 dT =
//!   pi (delta_ij w^(-3/2) + 3 x_i x_j w^(-5/2)), w = c^2 - e^2 (closed form, zero stiffness).
//!
//! # End seals
//! A clearance seal (gap c_s, axial length l_s) at each end passes an axial flow q = k_s p per unit
//! circumference, k_s = c_s^3 / (12 mu l_s). Solved exactly for the centred damper with the
//! circumferential flow (P'' - P / R^2 = -12 mu v / c^3 on the first harmonic, with
//! -(c^3 / 12 mu) P' = k_s P at z = L/2), the damping relative to the open-ended film is
//!
//! ```text
//! f_s = cosh(x) (x sinh x + b s(x)) / ((sinh x + b cosh x) s(x)),  x = L / (2 R),
//! s(x) = x cosh x - sinh x,  b = 12 mu R k_s / c^3 = (R / l_s) (c_s / c)^3,
//! ```
//!
//! 1 for open ends (b -> infinity) and 1 / (1 - tanh(x) / x) ~ 12 (R / L)^2 (the long-bearing
//! damping over the short one) for tight seals (b = 0). The film force is the short-length force
//! times f_s: the seal raises the level of the pressure field; its eccentricity dependence stays
//! that of the short film (a tightly sealed damper tends to the long-bearing dependence; use the
//! factor there as the centred-damper calibration it is).
//!
//! # MR fluid
//! The shared bi-viscous law of [`super::rheology`] with the field of a magnetic circuit
//! ([`super::field`]) and, because the film does not spin, the squeeze-flow shear rate instead of
//! R Omega / h. With the apparent viscosity uniform across the film, the Bingham slot-flow
//! relation (Buckingham-Reiner; the basis of Zapomel & Ferfecki's MR damper models) gives the
//! axial pressure gradient G = 12 mu_f q / h^3 + 3 tau0 / h to first order in the plug thickness,
//! q = |dh/dt z| the axial flow; integrating twice over z, the force per unit circumference is
//! mu_f L^3 |dh/dt| / h^3 + 3 tau0 L^2 / (4 h). The short film with mu = mu_f + tau0 / gd_r
//! reproduces it exactly when
//!
//! ```text
//! gd_r = (4/3) L |dh/dt| / h^2 = (2/3) L |g| / h^2   (representative squeeze shear rate)
//! ```
//!
//! so the post-yield film is the Newtonian one plus a rate-independent (Coulomb-like) yield
//! force -(3 R L^2 / 4) int tau0(h) / h (cos T, sin T) sgn(g) dT. Pre-yield (gd_r < gd_c =
//! tau0 / (mu_p - mu_f), always near g = 0) the film is viscous with mu_p. The film is integrated
//! by Gauss-Legendre quadrature in the Sommerfeld variable, split at the yield switch points (the
//! sign changes of (2/3) L (mu_p - mu_f) |g| - h^2 tau0(h) on the arc, found by sampling and the
//! Illinois method); the integrand is continuous there and vanishes at the pi-film arc ends, so
//! the Jacobian is the quadrature of the integrand's derivative (no boundary terms).
//!
//! # Magnetic pull and spring
//! The circuit's Maxwell stress ([`super::field::MagneticCircuit::pull`]) and the centring spring
//! F = F_0 - k (x, y) - c_s (vx, vy) (preload F_0, e.g. to centre the damper under a weight) are
//! part of the force on the journal, so that the damper is one element.
//!
//! # Limits
//! Short length (L/D <= 0.5: a warning beyond), no fluid inertia (squeeze Reynolds numbers
//! rho omega c^2 / mu < 1), isoviscous, the first-order Bingham closure above (it overestimates the
//! yield force where the plug fills the gap, at small squeeze rates, where the bi-viscous cap takes
//! over). e >= c is contact: an error.

mod film;
mod mr_film;
#[cfg(test)]
mod tests;

use super::field::{MagneticCircuit, DEFAULT_PULL_POINTS, MAX_PULL_POINTS};
use super::mr::{check_current, gauss_legendre, quadrature_rule, Operating};
use super::rheology::MrFluid;
use super::short::newtonian_film;
use super::{
    at_nominal_current, check_finite, check_state, naming, require_count, require_non_negative,
    require_positive, Bearing, ForceJacobian, JournalState,
};
use crate::error::{Error, Result};
pub use crate::model::sfd::{
    Cavitation, CentringSpring, EndSeal, MrDamperFluid, SqueezeFilmDamperSpec,
};

pub use film::end_seal_factor;

impl SqueezeFilmDamperSpec {
    fn who(&self) -> String {
        format!("squeeze-film damper at node {}", self.node)
    }

    /// Check every parameter; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        let who = self.who();
        require_positive("radius", self.radius, &who)?;
        require_positive("length", self.length, &who)?;
        require_positive("clearance", self.clearance, &who)?;
        require_positive("viscosity", self.viscosity, &who)?;
        if self.clearance >= self.radius {
            return Err(Error::invalid_number(
                "clearance",
                self.clearance,
                format!("{who}: must be smaller than the radius {} m", self.radius),
            ));
        }
        if let EndSeal::Clearance { gap, length } = self.end_seal {
            require_positive("end_seal.gap", gap, &who)?;
            require_positive("end_seal.length", length, &who)?;
        }
        let cs = &self.centring_spring;
        require_non_negative("centring_spring.stiffness", cs.stiffness, &who)?;
        require_non_negative("centring_spring.damping", cs.damping, &who)?;
        if !cs.preload_x.is_finite() {
            return Err(Error::invalid_number(
                "centring_spring.preload_x",
                cs.preload_x,
                format!("{who}: must be finite"),
            ));
        }
        if !cs.preload_y.is_finite() {
            return Err(Error::invalid_number(
                "centring_spring.preload_y",
                cs.preload_y,
                format!("{who}: must be finite"),
            ));
        }
        if let Some(m) = &self.mr {
            if !(m.plastic_viscosity_ratio.is_finite() && m.plastic_viscosity_ratio > 1.0) {
                return Err(Error::invalid_number(
                    "mr.plastic_viscosity_ratio",
                    m.plastic_viscosity_ratio,
                    format!("{who}: must be finite and > 1"),
                ));
            }
            if !(self.viscosity * m.plastic_viscosity_ratio).is_finite() {
                return Err(Error::invalid_number(
                    "mr.plastic_viscosity_ratio",
                    m.plastic_viscosity_ratio,
                    format!("{who}: mu_p = ratio * viscosity is not representable"),
                ));
            }
            m.yield_law().map_err(|e| naming(e.within("mr."), &who))?;
            require_non_negative("mr.turns", m.turns, &who)?;
            if !m.current.is_finite() {
                return Err(Error::invalid_number(
                    "mr.current",
                    m.current,
                    format!("{who}: must be finite"),
                ));
            }
            if !(m.turns * m.current).is_finite() {
                return Err(Error::invalid_number(
                    "mr.current",
                    m.current,
                    format!("{who}: the MMF N I is not representable"),
                ));
            }
            m.circuit.validate("mr.circuit")?;
            if m.circuit.gaps as f64 * m.circuit.pole_length > self.length * (1.0 + 1e-12) {
                return Err(Error::invalid_number(
                    "mr.circuit.pole_length",
                    m.circuit.pole_length,
                    format!(
                        "{who}: {} pole faces of this length do not fit in the film length {} m",
                        m.circuit.gaps, self.length
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The MR parts of a compiled damper.
#[derive(Debug, Clone)]
struct MrParts {
    fluid: MrFluid,
    turns: f64,
    circuit: MagneticCircuit,
    pull: bool,
    /// (2/3) L (mu_p - mu_f): pre-yield <=> kflow |g| < h^2 tau0(h)
    kflow: f64,
}

/// A squeeze-film damper with its centring spring, Newtonian or MR (see the module documentation).
#[derive(Debug, Clone)]
pub struct SqueezeFilmDamper {
    pub spec: SqueezeFilmDamperSpec,
    /// (R L^3 / 2) times the end-seal factor
    k: f64,
    seal_factor: f64,
    mr: Option<MrParts>,
    nodes: Vec<f64>,
    weights: Vec<f64>,
    pull_points: usize,
    /// Sample intervals of the yield switch-point search per half circle.
    samples: usize,
}

/// Default Gauss points per sub-arc of the MR film (see the convergence test).
pub const DEFAULT_POINTS: usize = 24;

impl SqueezeFilmDamper {
    /// Validate the parameters and precompute the constants.
    pub fn new(spec: &SqueezeFilmDamperSpec) -> Result<Self> {
        spec.validate()?;
        let seal_factor = match spec.end_seal {
            EndSeal::Open => 1.0,
            EndSeal::Sealed => end_seal_factor(spec.length / (2.0 * spec.radius), 0.0),
            EndSeal::Clearance { gap, length } => {
                let b = spec.radius / length * (gap / spec.clearance).powi(3);
                end_seal_factor(spec.length / (2.0 * spec.radius), b)
            }
        };
        let k = 0.5 * spec.radius * spec.length.powi(3) * seal_factor;
        if !(k.is_finite() && k > 0.0 && (k * spec.viscosity).is_finite()) {
            return Err(Error::invalid_number(
                "length",
                spec.length,
                format!("{}: R L^3 mu is not representable", spec.who()),
            ));
        }
        let mr = match &spec.mr {
            None => None,
            Some(m) => {
                let mu_p = m.plastic_viscosity_ratio * spec.viscosity;
                Some(MrParts {
                    fluid: MrFluid {
                        mu_f: spec.viscosity,
                        mu_p,
                        yield_law: m.yield_law()?,
                    },
                    turns: m.turns,
                    circuit: MagneticCircuit::new(&m.circuit)
                        .map_err(|e| prefix_field(e, "mr."))?,
                    pull: m.magnetic_pull,
                    kflow: 2.0 / 3.0 * spec.length * (mu_p - spec.viscosity),
                })
            }
        };
        let (nodes, weights) = gauss_legendre(DEFAULT_POINTS);
        let pull_points = mr
            .as_ref()
            .map_or(DEFAULT_PULL_POINTS, |m| m.circuit.default_pull_points());
        Ok(Self {
            spec: spec.clone(),
            k,
            seal_factor,
            mr,
            nodes,
            weights,
            pull_points,
            samples: 8,
        })
    }

    /// The same damper with `n` Gauss points per sub-arc of the MR film (1..=256).
    pub fn with_quadrature_points(mut self, n: usize) -> Result<Self> {
        (self.nodes, self.weights) = quadrature_rule(n)?;
        Ok(self)
    }

    /// The same damper with `n` trapezoidal points for the magnetic pull (3..=1024; default
    /// [`MagneticCircuit::default_pull_points`]).
    pub fn with_pull_points(mut self, n: usize) -> Result<Self> {
        self.pull_points = require_count("pull_points", n, 3..=MAX_PULL_POINTS)?;
        Ok(self)
    }

    /// The same damper with `n` sample intervals per half circle for the yield switch points
    /// (2..=256; more finds closer pairs of switch points).
    pub fn with_switch_samples(mut self, n: usize) -> Result<Self> {
        self.samples = require_count("switch_samples", n, 2..=256)?;
        Ok(self)
    }

    /// Damping multiplier of the end seals relative to open ends (1 for open ends).
    pub fn seal_factor(&self) -> f64 {
        self.seal_factor
    }

    /// Damping of the film for small motions about the centre, N s/m: pi mu R L^3 / c^3 times the
    /// seal factor for the 2 pi film, half of it for the pi film (averaged over the directions of
    /// motion: the pi film is not differentiable at rest), with the viscosity mu.
    pub fn centred_damping(&self, mu: f64) -> f64 {
        let c = self.spec.clearance;
        let full = 2.0 * self.k * mu * std::f64::consts::PI / (c * c * c);
        match self.spec.cavitation {
            Cavitation::FullFilm => full,
            Cavitation::PiFilm => 0.5 * full,
        }
    }

    /// The magnetic circuit of an MR damper.
    pub fn circuit(&self) -> Option<&MagneticCircuit> {
        self.mr.as_ref().map(|m| &m.circuit)
    }

    /// The MR fluid's constitutive law.
    pub fn fluid(&self) -> Option<&MrFluid> {
        self.mr.as_ref().map(|m| &m.fluid)
    }

    /// Messages about the validity of the model for these parameters (empty when none).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = vec![];
        let r = self.spec.length / (2.0 * self.spec.radius);
        if r > 0.5 {
            w.push(format!(
                "{}: L/D = {r:.3} > 0.5, the short-length film overestimates the damper forces",
                self.name()
            ));
        }
        if let Some(m) = &self.spec.mr {
            w.extend(m.circuit.warnings(&format!("{}: mr.circuit", self.name())));
        }
        w
    }

    /// Film pressure (Pa) at angle `theta` (rad, from +x towards +y) and axial position `z` (m
    /// from the mid-plane) at the coil current I (A): the short-film pressure with the local
    /// apparent viscosity, zero where the pi film cavitates, times the end-seal factor (the
    /// pressure field whose integral is the film force).
    pub fn pressure(&self, s: &JournalState, current: f64, theta: f64, z: f64) -> Result<f64> {
        check_current(|| self.name(), current)?;
        check_state(|| self.name(), s, 0.0, self.spec.clearance)?;
        if !(theta.is_finite() && z.is_finite()) {
            return Err(Error::invalid(
                "theta/z",
                format!("{theta}/{z}"),
                "must be finite",
            ));
        }
        let l = self.spec.length;
        if z.abs() > 0.5 * l {
            return Err(Error::invalid_number(
                "z",
                z,
                format!("must lie within +-L/2 = {} m", 0.5 * l),
            ));
        }
        let (sn, cs) = theta.sin_cos();
        let h = self.spec.clearance - s.x * cs - s.y * sn;
        let hdot = -s.vx * cs - s.vy * sn;
        let mu = match &self.mr {
            Some(m) if current != 0.0 && m.turns != 0.0 && m.fluid.coefficient() != 0.0 => {
                let tau0 = m
                    .fluid
                    .yield_stress(m.circuit.field(h, current.abs() * m.turns).0)
                    .0;
                m.fluid
                    .viscosity(4.0 / 3.0 * l * hdot.abs() / (h * h), tau0)
                    .mu
            }
            _ => self.spec.viscosity,
        };
        let p = self.seal_factor * 6.0 * mu / (h * h * h) * (z * z - 0.25 * l * l) * hdot;
        Ok(match self.spec.cavitation {
            Cavitation::PiFilm => p.max(0.0),
            Cavitation::FullFilm => p,
        })
    }

    /// The film force alone (no pull, no spring) for a checked state.
    fn film(&self, e: f64, s: &JournalState, current: f64) -> ForceJacobian {
        let c = self.spec.clearance;
        let newtonian = |mu: f64| match self.spec.cavitation {
            Cavitation::PiFilm => newtonian_film(self.k * mu, c, e, s, 0.0),
            Cavitation::FullFilm => film::full_film(self.k * mu, c, s),
        };
        match &self.mr {
            Some(m) if current != 0.0 && m.turns != 0.0 && m.fluid.coefficient() != 0.0 => {
                // At rest the whole film is pre-yield: Newtonian with mu_p.
                if s.vx == 0.0 && s.vy == 0.0 {
                    return newtonian(m.fluid.mu_p);
                }
                match mr_film::film(self, m, e, s, current) {
                    Some(fj) => fj,
                    None => newtonian(m.fluid.mu_p),
                }
            }
            _ => newtonian(self.spec.viscosity),
        }
    }
}

/// Prefix the field name of a model error (for errors from nested specs).
fn prefix_field(e: Error, prefix: &str) -> Error {
    e.map_model(|field, _| {
        if let Some(rest) = field.strip_prefix("circuit") {
            *field = format!("{prefix}circuit{rest}");
        }
    })
}

impl Bearing for SqueezeFilmDamper {
    fn clearance(&self) -> f64 {
        self.spec.clearance
    }
    /// The damper journal does not spin: `speed` is only checked for finiteness.
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        at_nominal_current(self, s, speed)
    }
    fn name(&self) -> String {
        format!("squeeze-film damper at node {}", self.spec.node)
    }
    fn is_current_driven(&self) -> bool {
        self.mr.is_some()
    }
    fn nominal_current(&self) -> f64 {
        self.spec.mr.as_ref().map_or(0.0, |m| m.current)
    }
    fn force_jacobian_at(&self, s: &JournalState, op: Operating) -> Result<ForceJacobian> {
        check_current(|| self.name(), op.current)?;
        let c = self.spec.clearance;
        let e = check_state(|| self.name(), s, op.speed, c)?;
        let mut fj = self.film(e, s, op.current);
        if let Some(m) = &self.mr {
            if m.pull && op.current != 0.0 && m.turns != 0.0 {
                let p = m.circuit.pull(
                    self.spec.radius,
                    c,
                    s.x,
                    s.y,
                    op.current.abs() * m.turns,
                    self.pull_points,
                );
                for i in 0..2 {
                    fj.force[i] += p.force[i];
                    for j in 0..2 {
                        fj.jac[i][j] += p.jac[i][j];
                    }
                }
            }
        }
        let sp = &self.spec.centring_spring;
        fj.force[0] += sp.preload_x - sp.stiffness * s.x - sp.damping * s.vx;
        fj.force[1] += sp.preload_y - sp.stiffness * s.y - sp.damping * s.vy;
        fj.jac[0][0] -= sp.stiffness;
        fj.jac[1][1] -= sp.stiffness;
        fj.jac[0][2] -= sp.damping;
        fj.jac[1][3] -= sp.damping;
        check_finite(|| self.name(), s, fj)
    }
}
