//! Added masses at shaft nodes and support masses (pedestals, housings) with their own DOFs.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{finite, non_negative, positive};
use crate::error::Result;

/// A lumped mass at a shaft node without gyroscopic effect: the added mass of attached parts,
/// of a fluid, of instrumentation. A spinning rigid body is a [`super::Disk`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    pub node: usize,
    /// kg, on x (and on y unless `mass_y` is given)
    pub mass: f64,
    /// kg on y, if different from `mass`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_y: Option<f64>,
    /// kg m^2 on both rotations (rx, ry)
    #[serde(default)]
    pub diametral_inertia: f64,
}

impl PointMass {
    pub fn validate(&self, path: &str) -> Result<()> {
        non_negative(&format!("{path}mass"), self.mass)?;
        if let Some(m) = self.mass_y {
            non_negative(&format!("{path}mass_y"), m)?;
        }
        non_negative(&format!("{path}diametral_inertia"), self.diametral_inertia)
    }

    /// (m_x, m_y), kg.
    pub fn masses(&self) -> (f64, f64) {
        (self.mass, self.mass_y.unwrap_or(self.mass))
    }
}

/// A support mass (pedestal, bearing housing, casing) with two DOFs (x, y), held to ground by
/// its own stiffness and damping: force on the support `-K q_s - C q_s'`. Bearings connect a
/// shaft node to it with `support = k` (their force acts on the journal and, opposite, on the
/// support). Its DOFs are numbered after those of the shaft nodes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// kg, on x (and on y unless `mass_y` is given); > 0
    pub mass: f64,
    /// kg on y, if different from `mass`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_y: Option<f64>,
    /// N/m, to ground
    #[serde(default)]
    pub kxx: f64,
    #[serde(default)]
    pub kxy: f64,
    #[serde(default)]
    pub kyx: f64,
    #[serde(default)]
    pub kyy: f64,
    /// N s/m, to ground
    #[serde(default)]
    pub cxx: f64,
    #[serde(default)]
    pub cxy: f64,
    #[serde(default)]
    pub cyx: f64,
    #[serde(default)]
    pub cyy: f64,
}

impl Support {
    /// The mass is > 0 (a massless support DOF has no dynamics of its own); coefficients finite.
    pub fn validate(&self, path: &str) -> Result<()> {
        positive(&format!("{path}mass"), self.mass)?;
        if let Some(m) = self.mass_y {
            positive(&format!("{path}mass_y"), m)?;
        }
        for (n, v) in self.coefficients() {
            finite(&format!("{path}{n}"), v)?;
        }
        Ok(())
    }

    /// (m_x, m_y), kg.
    pub fn masses(&self) -> (f64, f64) {
        (self.mass, self.mass_y.unwrap_or(self.mass))
    }

    /// (name, value) of the 8 coefficients to ground, N/m then N s/m.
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

    /// Whether the support is held to ground at all.
    pub fn grounded(&self) -> bool {
        self.coefficients()[..4].iter().any(|(_, v)| *v != 0.0)
    }
}
