//! The model description: plain, serialisable data (JSON through serde) with validation.
//!
//! Node numbering (SPEC 1): nodes are numbered globally from the left end, 0-based; a shaft of k
//! elements adds k + 1 nodes. A [`RigidCoupling`] ties the last node of one shaft to the first node
//! of the next: the two flange nodes share their DOFs (the misalignment is a prescribed offset
//! between them, see [`crate::misalignment`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// kg/m^3
    pub density: f64,
    /// Pa
    pub youngs_modulus: f64,
    /// -
    pub poisson_ratio: f64,
}

impl Material {
    /// Shear modulus G = E / (2 (1 + nu)), Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// One Timoshenko beam element of a shaft.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Element {
    /// m
    pub length: f64,
    /// m
    pub outer_diameter: f64,
    /// m (0 for a solid section)
    #[serde(default)]
    pub inner_diameter: f64,
    pub material: Material,
}

/// A shaft segment: elements left to right.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shaft {
    pub elements: Vec<Element>,
}

/// A rigid disk lumped at a node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Disk {
    pub node: usize,
    /// kg
    pub mass: f64,
    /// kg m^2 (about the spin axis)
    pub polar_inertia: f64,
    /// kg m^2 (about a diameter)
    pub diametral_inertia: f64,
    /// kg m (mass times eccentricity)
    #[serde(default)]
    pub unbalance: f64,
    /// rad, angle of the unbalance from +x at shaft angle 0
    #[serde(default)]
    pub unbalance_phase: f64,
}

/// A rigid coupling between two consecutive shafts, with its flange misalignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct RigidCoupling {
    /// kg
    #[serde(default)]
    pub mass: f64,
    /// kg m^2
    #[serde(default)]
    pub polar_inertia: f64,
    /// kg m^2
    #[serde(default)]
    pub diametral_inertia: f64,
    /// m
    #[serde(default)]
    pub radial_offset: f64,
    /// rad
    #[serde(default)]
    pub radial_phase: f64,
    /// rad
    #[serde(default)]
    pub angular_offset: f64,
    /// rad
    #[serde(default)]
    pub angular_phase: f64,
}

/// Linear bearing: 8 coefficients, force on the journal F = -K q - C q'.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct LinearBearing {
    pub node: usize,
    #[serde(default)]
    pub kxx: f64,
    #[serde(default)]
    pub kxy: f64,
    #[serde(default)]
    pub kyx: f64,
    #[serde(default)]
    pub kyy: f64,
    #[serde(default)]
    pub cxx: f64,
    #[serde(default)]
    pub cxy: f64,
    #[serde(default)]
    pub cyx: f64,
    #[serde(default)]
    pub cyy: f64,
}

/// Short journal bearing, Newtonian film, Gumbel (pi-film) condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShortBearingSpec {
    pub node: usize,
    /// m (journal radius)
    pub radius: f64,
    /// m (axial length)
    pub length: f64,
    /// m (radial clearance)
    pub clearance: f64,
    /// Pa s
    pub viscosity: f64,
}

/// Yield-stress law tau0(H) of an MR fluid, H in A/m, tau0 in Pa.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum YieldLaw {
    /// tau0 = A H^2 (paper).
    Quadratic { coefficient: f64 },
    /// tau0 = k H^n.
    Power { coefficient: f64, exponent: f64 },
    /// tau0 = tau_sat tanh((A H^2) / tau_sat): quadratic at low field, saturating.
    Saturating { coefficient: f64, saturation: f64 },
}

/// Which magnetomotive force drives the magnetic pull.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MmfConvention {
    /// U_m = I N / 2 (two gaps in series; consistent with H = I N / (2 h)). Default.
    #[default]
    HalfTurns,
    /// U_m = I N (the paper's printed formula).
    FullTurns,
}

/// Magnetorheological squeeze-film bearing (bi-viscous Bingham film + magnetic pull).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MrBearingSpec {
    pub node: usize,
    /// m
    pub radius: f64,
    /// m
    pub length: f64,
    /// m
    pub clearance: f64,
    /// Newtonian (post-yield) viscosity mu_f, Pa s
    pub viscosity: f64,
    /// A
    pub current: f64,
    /// number of coil turns
    pub turns: f64,
    /// mu_p / mu_f (paper: 20)
    pub plastic_viscosity_ratio: f64,
    pub yield_law: YieldLaw,
    /// magnetic permeability of the film mu_0 mu_r, H/m
    pub permeability: f64,
    #[serde(default)]
    pub mmf: MmfConvention,
}

/// Any bearing of the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BearingSpec {
    Linear(LinearBearing),
    Short(ShortBearingSpec),
    Mr(MrBearingSpec),
}

impl BearingSpec {
    pub fn node(&self) -> usize {
        match self {
            BearingSpec::Linear(b) => b.node,
            BearingSpec::Short(b) => b.node,
            BearingSpec::Mr(b) => b.node,
        }
    }
}

/// How the coupling misalignment enters the equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MisalignmentModel {
    /// Constraint q_b = q_a + d(phi): stiffness, damping, gyroscopic and inertia terms. Default.
    #[default]
    Constraint,
    /// The paper's equivalent force F = -K d(phi) only.
    StiffnessOnly,
}

/// The whole rotor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotorSpec {
    /// Left to right.
    pub shafts: Vec<Shaft>,
    /// couplings[i] joins shafts[i] and shafts[i + 1]; exactly shafts.len() - 1 of them.
    #[serde(default)]
    pub couplings: Vec<RigidCoupling>,
    #[serde(default)]
    pub disks: Vec<Disk>,
    #[serde(default)]
    pub bearings: Vec<BearingSpec>,
    /// Stiffness-proportional damping C = beta K, s.
    #[serde(default)]
    pub damping_beta: f64,
    /// m/s^2, acting along -y.
    #[serde(default)]
    pub gravity: f64,
    #[serde(default)]
    pub misalignment_model: MisalignmentModel,
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "must be finite and >= 0"))
    }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "must be finite"))
    }
}

impl RotorSpec {
    /// Parse a model from JSON and validate it.
    pub fn from_json(s: &str) -> Result<Self> {
        let spec: RotorSpec =
            serde_json::from_str(s).map_err(|e| Error::invalid("model", "<json>", e.to_string()))?;
        spec.validate()?;
        Ok(spec)
    }

    /// Number of nodes, couplings' flange nodes counted separately.
    pub fn n_nodes(&self) -> usize {
        self.shafts.iter().map(|s| s.elements.len() + 1).sum()
    }

    /// First global node of each shaft.
    pub fn shaft_first_nodes(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.shafts.len());
        let mut n = 0;
        for s in &self.shafts {
            out.push(n);
            n += s.elements.len() + 1;
        }
        out
    }

    /// The checks the core relies on (the Python layer validates first with friendlier messages).
    pub fn validate(&self) -> Result<()> {
        if self.shafts.is_empty() {
            return Err(Error::invalid("shafts", "[]", "at least one shaft is needed"));
        }
        for (i, s) in self.shafts.iter().enumerate() {
            if s.elements.is_empty() {
                return Err(Error::invalid(format!("shafts[{i}].elements"), "[]", "at least one element"));
            }
            for (j, e) in s.elements.iter().enumerate() {
                let f = |n: &str| format!("shafts[{i}].elements[{j}].{n}");
                positive(&f("length"), e.length)?;
                positive(&f("outer_diameter"), e.outer_diameter)?;
                non_negative(&f("inner_diameter"), e.inner_diameter)?;
                if e.inner_diameter >= e.outer_diameter {
                    return Err(Error::invalid(f("inner_diameter"), e.inner_diameter, "must be smaller than outer_diameter"));
                }
                positive(&f("material.density"), e.material.density)?;
                positive(&f("material.youngs_modulus"), e.material.youngs_modulus)?;
                let nu = e.material.poisson_ratio;
                if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                    return Err(Error::invalid(f("material.poisson_ratio"), nu, "must lie in (-1, 0.5)"));
                }
            }
        }
        if self.couplings.len() + 1 != self.shafts.len() {
            return Err(Error::invalid(
                "couplings",
                self.couplings.len(),
                format!("{} shafts need {} couplings", self.shafts.len(), self.shafts.len() - 1),
            ));
        }
        for (i, c) in self.couplings.iter().enumerate() {
            let f = |n: &str| format!("couplings[{i}].{n}");
            non_negative(&f("mass"), c.mass)?;
            non_negative(&f("polar_inertia"), c.polar_inertia)?;
            non_negative(&f("diametral_inertia"), c.diametral_inertia)?;
            finite(&f("radial_offset"), c.radial_offset)?;
            finite(&f("radial_phase"), c.radial_phase)?;
            finite(&f("angular_offset"), c.angular_offset)?;
            finite(&f("angular_phase"), c.angular_phase)?;
        }
        let nn = self.n_nodes();
        for (i, d) in self.disks.iter().enumerate() {
            let f = |n: &str| format!("disks[{i}].{n}");
            if d.node >= nn {
                return Err(Error::invalid(f("node"), d.node, format!("the rotor has nodes 0..{}", nn - 1)));
            }
            non_negative(&f("mass"), d.mass)?;
            non_negative(&f("polar_inertia"), d.polar_inertia)?;
            non_negative(&f("diametral_inertia"), d.diametral_inertia)?;
            finite(&f("unbalance"), d.unbalance)?;
            finite(&f("unbalance_phase"), d.unbalance_phase)?;
        }
        for (i, b) in self.bearings.iter().enumerate() {
            let f = |n: &str| format!("bearings[{i}].{n}");
            if b.node() >= nn {
                return Err(Error::invalid(f("node"), b.node(), format!("the rotor has nodes 0..{}", nn - 1)));
            }
            match b {
                BearingSpec::Linear(l) => {
                    for (n, v) in [
                        ("kxx", l.kxx), ("kxy", l.kxy), ("kyx", l.kyx), ("kyy", l.kyy),
                        ("cxx", l.cxx), ("cxy", l.cxy), ("cyx", l.cyx), ("cyy", l.cyy),
                    ] {
                        finite(&f(n), v)?;
                    }
                }
                BearingSpec::Short(s) => {
                    positive(&f("radius"), s.radius)?;
                    positive(&f("length"), s.length)?;
                    positive(&f("clearance"), s.clearance)?;
                    positive(&f("viscosity"), s.viscosity)?;
                }
                BearingSpec::Mr(m) => {
                    positive(&f("radius"), m.radius)?;
                    positive(&f("length"), m.length)?;
                    positive(&f("clearance"), m.clearance)?;
                    positive(&f("viscosity"), m.viscosity)?;
                    non_negative(&f("current"), m.current.abs())?;
                    non_negative(&f("turns"), m.turns)?;
                    if !(m.plastic_viscosity_ratio.is_finite() && m.plastic_viscosity_ratio > 1.0) {
                        return Err(Error::invalid(f("plastic_viscosity_ratio"), m.plastic_viscosity_ratio, "must be > 1"));
                    }
                    non_negative(&f("permeability"), m.permeability)?;
                    match m.yield_law {
                        YieldLaw::Quadratic { coefficient } => non_negative(&f("yield_law.coefficient"), coefficient)?,
                        YieldLaw::Power { coefficient, exponent } => {
                            non_negative(&f("yield_law.coefficient"), coefficient)?;
                            positive(&f("yield_law.exponent"), exponent)?;
                        }
                        YieldLaw::Saturating { coefficient, saturation } => {
                            non_negative(&f("yield_law.coefficient"), coefficient)?;
                            positive(&f("yield_law.saturation"), saturation)?;
                        }
                    }
                }
            }
        }
        non_negative("damping_beta", self.damping_beta)?;
        finite("gravity", self.gravity)?;
        Ok(())
    }
}
