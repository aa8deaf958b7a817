//! The serialisable description of the magnetic circuit of an MR device's coil (validated and
//! solved by the bearing layer's field module).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A magnetization curve B(H), odd in H.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "curve", rename_all = "snake_case")]
pub enum BhCurve {
    /// B = mu_0 mu_r H.
    Linear { relative_permeability: f64 },
    /// Froehlich-Kennelly: B = mu_0 H + J_s H / (|H| + H_k) with H_k = J_s / (mu_0 (mu_r - 1)),
    /// mu_r the initial relative permeability, J_s the saturation polarization (T).
    FroehlichKennelly {
        relative_permeability: f64,
        saturation_polarization: f64,
    },
    /// A measured first-magnetization curve: points (H_i, B_i) from (0, 0), both strictly
    /// increasing; H(B) is interpolated by a monotone piecewise cubic (Fritsch-Carlson), and
    /// beyond the last point B grows as mu_0 H (saturated): the table should reach saturation.
    Table {
        field: Vec<f64>,
        flux_density: Vec<f64>,
    },
}

/// The magnetic circuit of an MR device's coil (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MagneticCircuitSpec {
    /// Film gaps crossed in series by the flux of one tube (2 for a coil between two pole rings).
    #[serde(default = "default_gaps")]
    pub gaps: u32,
    /// Axial length of the pole face of one gap, m.
    pub pole_length: f64,
    /// Mean length of the iron path of a flux tube, m (0: ideal iron, H = N I / (gaps h)).
    #[serde(default)]
    pub iron_length: f64,
    /// Iron cross-section over the pole-face area of one gap (both per unit circumference), -.
    #[serde(default = "default_area_ratio")]
    pub iron_area_ratio: f64,
    /// B-H curve of the iron (ignored when `iron_length` = 0).
    #[serde(default = "default_iron")]
    pub iron: BhCurve,
    /// B-H curve of the fluid in the film.
    pub fluid: BhCurve,
}

fn default_gaps() -> u32 {
    2
}
fn default_area_ratio() -> f64 {
    1.0
}
fn default_iron() -> BhCurve {
    BhCurve::Linear {
        relative_permeability: 1000.0,
    }
}
