//! Rigid couplings between consecutive shafts and how their misalignment enters the equations
//! of motion.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{finite, non_negative};
use crate::error::Result;

/// A rigid coupling between two consecutive shafts, with its flange misalignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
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

impl RigidCoupling {
    pub fn validate(&self, path: &str) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        non_negative(&f("mass"), self.mass)?;
        non_negative(&f("polar_inertia"), self.polar_inertia)?;
        non_negative(&f("diametral_inertia"), self.diametral_inertia)?;
        finite(&f("radial_offset"), self.radial_offset)?;
        finite(&f("radial_phase"), self.radial_phase)?;
        finite(&f("angular_offset"), self.angular_offset)?;
        finite(&f("angular_phase"), self.angular_phase)
    }
}

/// How the coupling misalignment enters the equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum MisalignmentModel {
    /// Constraint q_b = q_a + d(phi): stiffness, damping, gyroscopic and inertia terms. Default.
    #[default]
    Constraint,
    /// The paper's equivalent force F = -K d(phi) only.
    StiffnessOnly,
}
