//! Cross-section properties of shaft elements and layers (area, second moment, shear
//! coefficient, shear parameter): the geometry the model's checks and the beam matrices share.

use super::{Element, LayerSection, ShearCoefficient};

/// Cross-section and derived element properties (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Area A = pi (do^2 - di^2) / 4, m^2.
    pub area: f64,
    /// Second moment of area I = pi (do^4 - di^4) / 64, m^4 (polar: 2 I).
    pub second_moment: f64,
    /// Shear coefficient kappa (-).
    pub kappa: f64,
    /// Shear parameter Phi = 12 E I / (kappa G A l^2) (-).
    pub phi: f64,
}

/// Shear coefficient of a circular (hollow) section, Hutchinson / Cowper form:
/// `kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)`, `m = di / do`.
/// At `m = 0` this is the solid-circle value `6 (1 + nu) / (7 + 6 nu)`.
pub fn shear_coefficient(poisson_ratio: f64, diameter_ratio: f64) -> f64 {
    let nu = poisson_ratio;
    let m2 = diameter_ratio * diameter_ratio;
    let a = (1.0 + m2) * (1.0 + m2);
    6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
}

/// Shear coefficient of a circular (hollow) section after Hutchinson (2001), identical to
/// Stephen and Levinson's (1979):
/// `kappa = 6 (1 + nu)^2 (1 + m^2)^2 / ((7 + 12 nu + 4 nu^2)(1 + m^2)^2 + 4 (5 + 6 nu + 2 nu^2) m^2)`,
/// `m = di / do`; `6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2)` for the solid circle and
/// `(1 + nu) / (2 + nu)` for the thin-walled tube.
pub fn hutchinson_shear_coefficient(poisson_ratio: f64, diameter_ratio: f64) -> f64 {
    let nu = poisson_ratio;
    let m2 = diameter_ratio * diameter_ratio;
    let a = (1.0 + m2) * (1.0 + m2);
    6.0 * (1.0 + nu) * (1.0 + nu) * a
        / ((7.0 + 12.0 * nu + 4.0 * nu * nu) * a + 4.0 * (5.0 + 6.0 * nu + 2.0 * nu * nu) * m2)
}

/// The shear coefficient of a section by the chosen method.
pub fn kappa(method: ShearCoefficient, poisson_ratio: f64, diameter_ratio: f64) -> f64 {
    match method {
        ShearCoefficient::Cowper => shear_coefficient(poisson_ratio, diameter_ratio),
        ShearCoefficient::Hutchinson => hutchinson_shear_coefficient(poisson_ratio, diameter_ratio),
        ShearCoefficient::Value(k) => k,
    }
}

pub(crate) fn annulus(d_o: f64, d_i: f64) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    (
        pi * (d_o * d_o - d_i * d_i) / 4.0,
        pi * (d_o.powi(4) - d_i.powi(4)) / 64.0,
    )
}

/// Mid-section properties of a layer of length `length` (a conical layer at half length, where
/// the diameters are the means of the end values) and its shear parameter Phi (0 without
/// shear deformation). The shear coefficient uses the mean inner / outer diameter ratio.
pub fn layer_section(layer: &LayerSection, length: f64, shear_deformation: bool) -> Section {
    let d_o = 0.5 * (layer.outer.0 + layer.outer.1);
    let d_i = 0.5 * (layer.inner.0 + layer.inner.1);
    let (area, second_moment) = annulus(d_o, d_i);
    let m = &layer.material;
    let kappa = kappa(layer.shear_coefficient, m.poisson_ratio, d_i / d_o);
    let phi = if shear_deformation {
        12.0 * m.youngs_modulus * second_moment
            / (kappa * m.shear_modulus() * area * length * length)
    } else {
        0.0
    };
    Section {
        area,
        second_moment,
        kappa,
        phi,
    }
}

/// Section properties and shear parameter of an element.
pub fn section(e: &Element) -> Section {
    let (d_o, d_i) = (e.outer_diameter, e.inner_diameter);
    let area = std::f64::consts::PI * (d_o * d_o - d_i * d_i) / 4.0;
    let second_moment = std::f64::consts::PI * (d_o.powi(4) - d_i.powi(4)) / 64.0;
    let kappa = shear_coefficient(e.material.poisson_ratio, d_i / d_o);
    let g = e.material.shear_modulus();
    let phi =
        12.0 * e.material.youngs_modulus * second_moment / (kappa * g * area * e.length * e.length);
    Section {
        area,
        second_moment,
        kappa,
        phi,
    }
}
