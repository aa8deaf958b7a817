//! The serialisable description of a squeeze-film damper (Newtonian or MR) and its centring
//! spring (validated by the bearing layer).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::bearings::flat_yield_law_methods;
use super::{MagneticCircuitSpec, YieldLaw, YieldLawKind};

/// Cavitation condition of the film.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Cavitation {
    /// Gumbel: negative pressures set to zero (half film). Default.
    #[default]
    PiFilm,
    /// No cavitation (full 2 pi film: pressurised supply or seals that keep the film full).
    FullFilm,
}

/// End seals of the film land.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(tag = "seal", rename_all = "snake_case")]
pub enum EndSeal {
    /// Open ends (the short-length film). Default.
    #[default]
    Open,
    /// A clearance seal (e.g. a piston ring) at each end: radial gap (m) and axial length (m).
    Clearance { gap: f64, length: f64 },
    /// Tight seals: no end flow (the long-film damping level).
    Sealed,
}

/// Centring spring (squirrel cage) in parallel with the film.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct CentringSpring {
    /// N/m
    #[serde(default)]
    pub stiffness: f64,
    /// Structural damping of the spring, N s/m.
    #[serde(default)]
    pub damping: f64,
    /// Force of the spring on the journal at the damper centre, N (e.g. +W along y to centre the
    /// damper under a weight W).
    #[serde(default)]
    pub preload_x: f64,
    /// N
    #[serde(default)]
    pub preload_y: f64,
}

/// The MR fluid and the coil of an MR damper (the yield law in the flat fields of the MR
/// bearing's spec).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MrDamperFluid {
    /// mu_p / mu_f, > 1 (default 20).
    #[serde(default = "default_ratio")]
    pub plastic_viscosity_ratio: f64,
    #[serde(default)]
    pub yield_law: YieldLawKind,
    /// A of tau0 = A H^2 (Pa m^2/A^2), or of the power and saturating laws.
    #[serde(default)]
    pub yield_coefficient: f64,
    /// n of the power law.
    #[serde(default = "default_exponent")]
    pub yield_exponent: f64,
    /// tau_s of the saturating law, Pa.
    #[serde(default)]
    pub yield_saturation: Option<f64>,
    /// Coil turns N.
    pub turns: f64,
    /// Nominal coil current, A (the current the `Bearing` methods use).
    #[serde(default)]
    pub current: f64,
    pub circuit: MagneticCircuitSpec,
    /// Include the magnetic pull of the poles (default true).
    #[serde(default = "yes")]
    pub magnetic_pull: bool,
}

fn yes() -> bool {
    true
}
fn default_ratio() -> f64 {
    20.0
}
fn default_exponent() -> f64 {
    2.0
}

impl MrDamperFluid {
    flat_yield_law_methods!();
}

/// A squeeze-film damper with its centring spring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SqueezeFilmDamperSpec {
    pub node: usize,
    /// Damper journal radius, m.
    pub radius: f64,
    /// Film land length, m.
    pub length: f64,
    /// Radial clearance, m.
    pub clearance: f64,
    /// Viscosity, Pa s (for an MR fluid: the field-free viscosity mu_f).
    pub viscosity: f64,
    #[serde(default)]
    pub cavitation: Cavitation,
    #[serde(default)]
    pub end_seal: EndSeal,
    #[serde(default)]
    pub centring_spring: CentringSpring,
    /// MR fluid and coil; `None` for a Newtonian damper.
    #[serde(default)]
    pub mr: Option<MrDamperFluid>,
    /// support mass the damper housing sits on (None: ground): the film and the centring spring
    /// act on the ring's motion relative to it, and opposite on it
    #[serde(default)]
    pub support: Option<usize>,
}
