//! Rigid disks lumped at a node.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{finite, non_negative};
use crate::error::Result;

/// A rigid disk lumped at a node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Disk {
    pub node: usize,
    /// kg
    pub mass: f64,
    /// kg m^2 (about the spin axis)
    #[serde(default)]
    pub polar_inertia: f64,
    /// kg m^2 (about a diameter)
    #[serde(default)]
    pub diametral_inertia: f64,
    /// kg m (mass times eccentricity)
    #[serde(default)]
    pub unbalance: f64,
    /// rad, angle of the unbalance from +x at shaft angle 0
    #[serde(default)]
    pub unbalance_phase: f64,
}

impl Disk {
    pub fn validate(&self, path: &str) -> Result<()> {
        non_negative(&format!("{path}mass"), self.mass)?;
        non_negative(&format!("{path}polar_inertia"), self.polar_inertia)?;
        non_negative(&format!("{path}diametral_inertia"), self.diametral_inertia)?;
        finite(&format!("{path}unbalance"), self.unbalance)?;
        finite(&format!("{path}unbalance_phase"), self.unbalance_phase)
    }
}
