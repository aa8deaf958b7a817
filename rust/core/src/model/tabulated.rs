//! Linear bearings and seals with speed-dependent coefficients (tables over the shaft speed).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{finite, PerElement};
use crate::error::{Error, Result};

/// How a coefficient table is interpolated between its speeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Piecewise cubic Hermite with the Fritsch-Butland slopes (PCHIP): through the points,
    /// shape preserving, no overshoot; two points give a straight line. Default.
    #[default]
    Pchip,
    /// Piecewise linear.
    Linear,
}

/// What a coefficient table gives outside its speed range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Extrapolation {
    /// Continue linearly with the end slope of the interpolant (what ROSS does). Default.
    #[default]
    Linear,
    /// Hold the end values.
    Clamp,
}

/// Most speeds a coefficient table may have.
pub const MAX_TABLE_SPEEDS: usize = 10_000;

/// Linear bearing or seal whose stiffness and damping depend on the shaft speed W:
/// force on the journal `F = -K(W) q - C(W) q' - M_b q''`, the 8 coefficients tabulated over
/// `speeds` (rad/s) and interpolated, the 4 mass coefficients (kg) constant. With `support = k`
/// the force acts on the relative motion of the journal and support k, and opposite on the
/// support.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TabulatedBearingSpec {
    pub node: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<usize>,
    /// rad/s, strictly increasing
    pub speeds: Vec<f64>,
    /// N/m, one value (constant) or one per speed
    #[serde(default)]
    pub kxx: PerElement<f64>,
    #[serde(default)]
    pub kxy: PerElement<f64>,
    #[serde(default)]
    pub kyx: PerElement<f64>,
    #[serde(default)]
    pub kyy: PerElement<f64>,
    /// N s/m, one value (constant) or one per speed
    #[serde(default)]
    pub cxx: PerElement<f64>,
    #[serde(default)]
    pub cxy: PerElement<f64>,
    #[serde(default)]
    pub cyx: PerElement<f64>,
    #[serde(default)]
    pub cyy: PerElement<f64>,
    /// kg (constant)
    #[serde(default)]
    pub mxx: f64,
    #[serde(default)]
    pub mxy: f64,
    #[serde(default)]
    pub myx: f64,
    #[serde(default)]
    pub myy: f64,
    #[serde(default)]
    pub interpolation: Interpolation,
    #[serde(default)]
    pub extrapolation: Extrapolation,
}

/// Names of the 8 tabulated coefficients, in the order of [`TabulatedBearingSpec::tables`].
pub const TABLE_NAMES: [&str; 8] = ["kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"];

impl TabulatedBearingSpec {
    /// The 8 tables in the order of [`TABLE_NAMES`].
    pub fn tables(&self) -> [&PerElement<f64>; 8] {
        [
            &self.kxx, &self.kxy, &self.kyx, &self.kyy, &self.cxx, &self.cxy, &self.cyx, &self.cyy,
        ]
    }

    /// Values of every coefficient at every speed, `[speed][coefficient]` (after validation).
    pub fn rows(&self) -> Vec<[f64; 8]> {
        let t = self.tables();
        (0..self.speeds.len())
            .map(|i| std::array::from_fn(|c| t[c].at(i).copied().unwrap_or(0.0)))
            .collect()
    }

    /// (mxx, mxy, myx, myy), kg.
    pub fn masses(&self) -> [f64; 4] {
        [self.mxx, self.mxy, self.myx, self.myy]
    }

    /// Speeds strictly increasing and finite, tables of one value per speed, finite values.
    pub fn validate(&self, path: &str) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        let n = self.speeds.len();
        if n == 0 {
            return Err(Error::invalid(
                f("speeds"),
                "[]",
                "give at least one speed (rad/s)",
            ));
        }
        if n > MAX_TABLE_SPEEDS {
            return Err(Error::invalid(
                f("speeds"),
                format!("{n} speeds"),
                format!("at most {MAX_TABLE_SPEEDS}"),
            ));
        }
        for (i, &w) in self.speeds.iter().enumerate() {
            finite(&f(&format!("speeds[{i}]")), w)?;
            if i > 0 && w <= self.speeds[i - 1] {
                return Err(Error::invalid_number(
                    f(&format!("speeds[{i}]")),
                    w,
                    format!(
                        "the speeds must increase strictly (previous {})",
                        crate::error::show(self.speeds[i - 1])
                    ),
                ));
            }
        }
        for (name, t) in TABLE_NAMES.iter().zip(self.tables()) {
            let field = f(name);
            t.check_count(n, &field, "speed")?;
            for (p, &v) in t.entries(&field, n) {
                finite(&p, v)?;
            }
        }
        for (name, v) in ["mxx", "mxy", "myx", "myy"].iter().zip(self.masses()) {
            finite(&f(name), v)?;
        }
        Ok(())
    }
}
