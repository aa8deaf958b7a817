//! The bearing specs, tagged by `kind`, and their range checks.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::MagneticBearingSpec;
use super::{finite, non_negative, positive, TabulatedBearingSpec};
use super::{ContactRingSpec, FiniteBearingSpec, MagneticCircuitSpec, SqueezeFilmDamperSpec};
use crate::error::{show, Error, Result};

/// Linear bearing or seal: 8 coefficients and 4 mass coefficients, force on the journal
/// F = -K q - C q' - M_b q''. With `support = k` it acts on the motion of the journal relative
/// to support k, and opposite on the support.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct LinearBearing {
    pub node: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<usize>,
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
    /// kg (added mass, e.g. the fluid inertia of a seal)
    #[serde(default)]
    pub mxx: f64,
    #[serde(default)]
    pub mxy: f64,
    #[serde(default)]
    pub myx: f64,
    #[serde(default)]
    pub myy: f64,
}

impl LinearBearing {
    /// (mxx, mxy, myx, myy), kg.
    pub fn masses(&self) -> [f64; 4] {
        [self.mxx, self.mxy, self.myx, self.myy]
    }

    /// (name, value) of the 8 coefficients, N/m then N s/m.
    pub fn coefficients(&self) -> [(&'static str, f64); 8] {
        [
            ("kxx", self.kxx),
            ("kxy", self.kxy),
            ("kyx", self.kyx),
            ("kyy", self.kyy),
            ("cxx", self.cxx),
            ("cxy", self.cxy),
            ("cyx", self.cyx),
            ("cyy", self.cyy),
        ]
    }
}

/// Short journal bearing, Newtonian film, Gumbel (pi-film) condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShortBearingSpec {
    pub node: usize,
    /// support mass the bearing housing sits on (None: ground)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<usize>,
    /// m (journal radius)
    pub radius: f64,
    /// m (axial length)
    pub length: f64,
    /// m (radial clearance)
    pub clearance: f64,
    /// Pa s
    pub viscosity: f64,
}

/// Yield-stress law tau0(H) of an MR fluid, H in A/m, tau0 in Pa (built from the flat fields of
/// [`MrBearingSpec`] by [`MrBearingSpec::yield_law`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YieldLaw {
    /// tau0 = A H^2 (paper).
    Quadratic { coefficient: f64 },
    /// tau0 = k H^n.
    Power { coefficient: f64, exponent: f64 },
    /// tau0 = tau_sat tanh((A H^2) / tau_sat): quadratic at low field, saturating.
    Saturating { coefficient: f64, saturation: f64 },
}

impl YieldLaw {
    /// The law of the flat fields of an MR spec (kind, A, n of the power law, tau_s of the
    /// saturating law), its parameters checked (field names as the user writes them).
    pub fn from_fields(
        kind: YieldLawKind,
        coefficient: f64,
        exponent: f64,
        saturation: Option<f64>,
    ) -> Result<Self> {
        non_negative("yield_coefficient", coefficient)?;
        Ok(match kind {
            YieldLawKind::Quadratic => YieldLaw::Quadratic { coefficient },
            YieldLawKind::Power => {
                positive("yield_exponent", exponent)?;
                YieldLaw::Power {
                    coefficient,
                    exponent,
                }
            }
            YieldLawKind::Saturating => match saturation {
                None => {
                    return Err(Error::invalid(
                        "yield_saturation",
                        "None",
                        "the saturating yield law needs it (Pa)",
                    ))
                }
                Some(s) => {
                    positive("yield_saturation", s)?;
                    YieldLaw::Saturating {
                        coefficient,
                        saturation: s,
                    }
                }
            },
        })
    }

    /// Write the law into the flat fields (those the law does not use are left as they are).
    pub fn to_fields(
        self,
        kind: &mut YieldLawKind,
        coefficient: &mut f64,
        exponent: &mut f64,
        saturation: &mut Option<f64>,
    ) {
        match self {
            YieldLaw::Quadratic { coefficient: a } => {
                *kind = YieldLawKind::Quadratic;
                *coefficient = a;
            }
            YieldLaw::Power {
                coefficient: a,
                exponent: n,
            } => {
                *kind = YieldLawKind::Power;
                *coefficient = a;
                *exponent = n;
            }
            YieldLaw::Saturating {
                coefficient: a,
                saturation: s,
            } => {
                *kind = YieldLawKind::Saturating;
                *coefficient = a;
                *saturation = Some(s);
            }
        }
    }
}

/// The methods of a spec that holds a yield law in the flat fields `yield_law`,
/// `yield_coefficient`, `yield_exponent` and `yield_saturation`: the law from them and back.
macro_rules! flat_yield_law_methods {
    () => {
        /// The yield law with its parameters checked (field names relative to this spec).
        pub fn yield_law(&self) -> $crate::error::Result<YieldLaw> {
            YieldLaw::from_fields(
                self.yield_law,
                self.yield_coefficient,
                self.yield_exponent,
                self.yield_saturation,
            )
        }

        /// Set the flat yield fields from a law.
        pub fn set_law(&mut self, law: YieldLaw) {
            law.to_fields(
                &mut self.yield_law,
                &mut self.yield_coefficient,
                &mut self.yield_exponent,
                &mut self.yield_saturation,
            );
        }
    };
}
pub(super) use flat_yield_law_methods;

/// Name of the yield law of an MR bearing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum YieldLawKind {
    /// tau0 = A H^2
    #[default]
    Quadratic,
    /// tau0 = A H^n
    Power,
    /// tau0 = tau_s tanh(A H^2 / tau_s)
    Saturating,
}

/// Which magnetomotive force drives the magnetic pull.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum MmfConvention {
    /// U_m = I N / 2 (two gaps in series; consistent with H = I N / (2 h)). Default.
    #[default]
    HalfTurns,
    /// U_m = I N (the paper's printed formula).
    FullTurns,
}

pub(super) fn default_turns() -> f64 {
    570.0
}
pub(super) fn default_ratio() -> f64 {
    20.0
}
pub(super) fn default_permeability() -> f64 {
    4e-7 * std::f64::consts::PI
}
fn default_exponent() -> f64 {
    2.0
}

/// Magnetorheological squeeze-film bearing (bi-viscous Bingham film + magnetic pull).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MrBearingSpec {
    pub node: usize,
    /// support mass the bearing housing sits on (None: ground)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<usize>,
    /// m
    pub radius: f64,
    /// m
    pub length: f64,
    /// m
    pub clearance: f64,
    /// Newtonian (post-yield) viscosity mu_f, Pa s
    pub viscosity: f64,
    /// A
    #[serde(default)]
    pub current: f64,
    /// number of coil turns
    #[serde(default = "default_turns")]
    pub turns: f64,
    /// A of tau0 = A H^2 (Pa m^2/A^2), or of the power and saturating laws
    #[serde(default)]
    pub yield_coefficient: f64,
    /// mu_p / mu_f (paper: 20)
    #[serde(default = "default_ratio")]
    pub plastic_viscosity_ratio: f64,
    /// magnetic permeability of the film mu_0 mu_r, H/m
    #[serde(default = "default_permeability")]
    pub permeability: f64,
    #[serde(default)]
    pub yield_law: YieldLawKind,
    /// n of the power law
    #[serde(default = "default_exponent")]
    pub yield_exponent: f64,
    /// tau_s of the saturating law, Pa
    #[serde(default)]
    pub yield_saturation: Option<f64>,
    #[serde(default)]
    pub mmf: MmfConvention,
    /// Magnetic circuit of the coil (iron path, saturation); `None`: the reference paper's local
    /// field H = I N / (2 h) and its pull formula with `permeability` and `mmf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circuit: Option<MagneticCircuitSpec>,
}

impl MrBearingSpec {
    flat_yield_law_methods!();
}

/// Any bearing of the model, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BearingSpec {
    Linear(LinearBearing),
    Short(ShortBearingSpec),
    Mr(MrBearingSpec),
    Tabulated(TabulatedBearingSpec),
    /// A squeeze-film damper with its centring spring (Newtonian or MR), acting on the node (an
    /// outer-ring or support mass) relative to ground.
    SqueezeFilmDamper(SqueezeFilmDamperSpec),
    /// Finite-length film: the 2-D Reynolds equation (see [`FiniteBearingSpec`]).
    Finite(FiniteBearingSpec),
    /// A contact ring (rub stator, seal, catcher bearing; see [`ContactRingSpec`]).
    Contact(ContactRingSpec),
    /// Active magnetic bearing under feedback control (see [`MagneticBearingSpec`]).
    Magnetic(MagneticBearingSpec),
}

impl BearingSpec {
    pub fn node(&self) -> usize {
        match self {
            BearingSpec::Linear(b) => b.node,
            BearingSpec::Short(b) => b.node,
            BearingSpec::Mr(b) => b.node,
            BearingSpec::Tabulated(b) => b.node,
            BearingSpec::SqueezeFilmDamper(b) => b.node,
            BearingSpec::Finite(b) => b.node,
            BearingSpec::Contact(b) => b.node,
            BearingSpec::Magnetic(b) => b.node,
        }
    }

    /// The support mass the bearing connects the journal to (None: ground).
    pub fn support(&self) -> Option<usize> {
        match self {
            BearingSpec::Linear(b) => b.support,
            BearingSpec::Short(b) => b.support,
            BearingSpec::Mr(b) => b.support,
            BearingSpec::Tabulated(b) => b.support,
            BearingSpec::SqueezeFilmDamper(b) => b.support,
            BearingSpec::Finite(b) => b.support,
            BearingSpec::Contact(b) => b.support,
            BearingSpec::Magnetic(b) => b.support,
        }
    }

    /// The `kind` tag.
    pub fn kind(&self) -> &'static str {
        match self {
            BearingSpec::Linear(_) => "linear",
            BearingSpec::Short(_) => "short",
            BearingSpec::Mr(_) => "mr",
            BearingSpec::Tabulated(_) => "tabulated",
            BearingSpec::SqueezeFilmDamper(_) => "squeeze_film_damper",
            BearingSpec::Finite(_) => "finite",
            BearingSpec::Contact(_) => "contact",
            BearingSpec::Magnetic(_) => "magnetic",
        }
    }

    /// True for a bearing with a force law of its own (not assembled into K and C): the film
    /// bearings, and the tabulated bearings whose coefficients follow the speed.
    pub fn is_nonlinear(&self) -> bool {
        !matches!(self, BearingSpec::Linear(_))
    }

    /// Mass coefficients (mxx, mxy, myx, myy), kg, assembled into M.
    pub fn masses(&self) -> [f64; 4] {
        match self {
            BearingSpec::Linear(b) => b.masses(),
            BearingSpec::Tabulated(b) => b.masses(),
            _ => [0.0; 4],
        }
    }

    /// Radial clearance, m (None for a linear or tabulated bearing; a magnetic bearing's air gap).
    pub fn clearance(&self) -> Option<f64> {
        match self {
            BearingSpec::Linear(_) | BearingSpec::Tabulated(_) => None,
            BearingSpec::Short(b) => Some(b.clearance),
            BearingSpec::Mr(b) => Some(b.clearance),
            BearingSpec::SqueezeFilmDamper(b) => Some(b.clearance),
            BearingSpec::Finite(b) => Some(b.clearance),
            BearingSpec::Contact(b) => Some(b.clearance),
            BearingSpec::Magnetic(b) => Some(b.air_gap),
        }
    }

    /// Journal geometry (radius, length, clearance) of a film bearing.
    pub fn journal(&self) -> Option<(f64, f64, f64)> {
        match self {
            BearingSpec::Linear(_) | BearingSpec::Tabulated(_) => None,
            BearingSpec::Short(b) => Some((b.radius, b.length, b.clearance)),
            BearingSpec::Mr(b) => Some((b.radius, b.length, b.clearance)),
            BearingSpec::SqueezeFilmDamper(_)
            | BearingSpec::Contact(_)
            | BearingSpec::Magnetic(_) => None,
            BearingSpec::Finite(b) => Some((b.radius, b.length, b.clearance)),
        }
    }

    /// The ranges this layer checks (the bearing layer's `BearingSpec::validate` adds the force
    /// law's own checks after them: the circuit, the damper, the finite film and building the
    /// law once; node and support indices are the rotor's business).
    pub fn check(&self, path: &str) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        match self {
            BearingSpec::Linear(l) => {
                for (n, v) in l.coefficients() {
                    finite(&f(n), v)?;
                }
                for (n, v) in ["mxx", "mxy", "myx", "myy"].iter().zip(l.masses()) {
                    finite(&f(n), v)?;
                }
            }
            BearingSpec::Short(s) => {
                journal_ranges(path, s.radius, s.length, s.clearance, s.viscosity)?;
            }
            BearingSpec::Mr(m) => {
                journal_ranges(path, m.radius, m.length, m.clearance, m.viscosity)?;
                finite(&f("current"), m.current)?;
                non_negative(&f("turns"), m.turns)?;
                if !(m.plastic_viscosity_ratio.is_finite() && m.plastic_viscosity_ratio > 1.0) {
                    return Err(Error::invalid_number(
                        f("plastic_viscosity_ratio"),
                        m.plastic_viscosity_ratio,
                        "must be finite and > 1",
                    ));
                }
                non_negative(&f("permeability"), m.permeability)?;
                m.yield_law().map_err(|e| e.within(path))?;
            }
            BearingSpec::SqueezeFilmDamper(_) | BearingSpec::Finite(_) => {}
            BearingSpec::Tabulated(t) => t.validate(path)?,
            BearingSpec::Contact(c) => c.check(path)?,
            BearingSpec::Magnetic(m) => m.validate(path)?,
        }
        Ok(())
    }
}

fn journal_ranges(
    path: &str,
    radius: f64,
    length: f64,
    clearance: f64,
    viscosity: f64,
) -> Result<()> {
    let f = |n: &str| format!("{path}{n}");
    positive(&f("radius"), radius)?;
    positive(&f("length"), length)?;
    positive(&f("clearance"), clearance)?;
    positive(&f("viscosity"), viscosity)?;
    if clearance >= radius {
        return Err(Error::invalid_number(
            f("clearance"),
            clearance,
            format!("must be smaller than the radius {}", show(radius)),
        ));
    }
    Ok(())
}
