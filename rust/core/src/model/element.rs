//! Element options and layers of a shaft: what each beam element of a span is made of.
//!
//! A span (one element of a [`super::Shaft`]) is a stack of layers: the element's own section
//! first, then the [`Layer`]s the user adds (a sleeve, an impeller hub, a mass-only shrink fit).
//! Each layer is a beam of its own section and material, possibly conical (linearly varying
//! diameters), whose matrices (the FE layer's beam element) are added at the two nodes of the
//! span.

use std::fmt;

use schemars::JsonSchema;
use serde::de::{self, Deserializer};
use serde::{Deserialize, Serialize, Serializer};

use super::{non_negative, positive, Material, PerElement};
use crate::error::{show, Error, Result};

/// How the shear coefficient kappa of a circular (hollow) section is found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ShearCoefficient {
    /// Cowper (1966): `6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)`,
    /// m = inner / outer diameter. The default (written `None` or `"cowper"`).
    #[default]
    Cowper,
    /// Hutchinson (2001), equal to Stephen and Levinson's:
    /// `6 (1 + nu)^2 (1 + m^2)^2 / ((7 + 12 nu + 4 nu^2)(1 + m^2)^2 + 4 (5 + 6 nu + 2 nu^2) m^2)`.
    Hutchinson,
    /// A given value in (0, 1.5].
    Value(f64),
}

impl ShearCoefficient {
    /// Range of a given value: real circular sections lie between 0.5 and 1.
    pub fn validate(&self, field: &str) -> Result<()> {
        match *self {
            ShearCoefficient::Value(k) if !(k.is_finite() && k > 0.0 && k <= 1.5) => {
                Err(Error::invalid_number(
                    field,
                    k,
                    "a shear coefficient must be finite, > 0 and <= 1.5 (circles: 0.5..1)",
                ))
            }
            _ => Ok(()),
        }
    }
}

impl Serialize for ShearCoefficient {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            ShearCoefficient::Cowper => s.serialize_str("cowper"),
            ShearCoefficient::Hutchinson => s.serialize_str("hutchinson"),
            ShearCoefficient::Value(v) => s.serialize_f64(*v),
        }
    }
}

/// `None` (null), "cowper", "hutchinson" or a number.
impl JsonSchema for ShearCoefficient {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "ShearCoefficient".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({"anyOf": [
            {"type": "null"},
            {"type": "string", "enum": ["cowper", "hutchinson"]},
            {"type": "number"}
        ]})
    }
}

/// `None` (null) or "cowper", "hutchinson", or a number.
impl<'de> Deserialize<'de> for ShearCoefficient {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl de::Visitor<'_> for V {
            type Value = ShearCoefficient;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("None, \"cowper\", \"hutchinson\" or a number")
            }
            fn visit_unit<E: de::Error>(self) -> std::result::Result<Self::Value, E> {
                Ok(ShearCoefficient::Cowper)
            }
            fn visit_none<E: de::Error>(self) -> std::result::Result<Self::Value, E> {
                Ok(ShearCoefficient::Cowper)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Self::Value, E> {
                match v {
                    "cowper" => Ok(ShearCoefficient::Cowper),
                    "hutchinson" => Ok(ShearCoefficient::Hutchinson),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
                Ok(ShearCoefficient::Value(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
                Ok(ShearCoefficient::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
                Ok(ShearCoefficient::Value(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

impl Default for PerElement<ShearCoefficient> {
    fn default() -> Self {
        PerElement::One(ShearCoefficient::Cowper)
    }
}

impl PerElement<bool> {
    /// `true` for every element (the default of the element flags).
    pub fn on() -> Self {
        PerElement::One(true)
    }
}

/// Element indices of a layer: one index or a list (`elements = 3` or `elements = [3, 4]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Indices(pub Vec<usize>);

impl Serialize for Indices {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

/// One index or a list.
impl JsonSchema for Indices {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Indices".into()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        PerElement::<usize>::json_schema(g)
    }
}

impl<'de> Deserialize<'de> for Indices {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        Ok(Indices(match PerElement::<usize>::deserialize(d)? {
            PerElement::One(i) => vec![i],
            PerElement::Each(v) => v,
        }))
    }
}

/// A layer stacked on elements of a shaft (a sleeve, a hub, a shrink-fitted part): a beam of its
/// own annular section and material between the element's two nodes. A `mass_only` layer adds
/// its mass and inertia but no stiffness (a part that does not carry bending).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// Elements of the shaft (0-based, within the shaft) that carry the layer.
    pub elements: Indices,
    /// m (at the left node if `outer_diameter_right` is given)
    pub outer_diameter: f64,
    /// m
    #[serde(default)]
    pub inner_diameter: f64,
    /// m, at the right node of each element (a conical layer); default: uniform
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outer_diameter_right: Option<f64>,
    /// m
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_diameter_right: Option<f64>,
    pub material: Material,
    /// Adds mass and inertia only (no stiffness).
    #[serde(default)]
    pub mass_only: bool,
    /// The layer's own shear coefficient (default: the element's method on the layer's section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_coefficient: Option<ShearCoefficient>,
}

/// Most elements one layer may name (a layer lists elements of one shaft).
pub const MAX_LAYER_ELEMENTS: usize = 100_000;

impl Layer {
    /// Ranges, element indices (< `n_elements`), inner < outer diameter at both ends.
    pub fn validate(&self, path: &str, n_elements: usize) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        if self.elements.0.is_empty() {
            return Err(Error::invalid(
                f("elements"),
                "[]",
                "name at least one element of the shaft",
            ));
        }
        if self.elements.0.len() > MAX_LAYER_ELEMENTS {
            return Err(Error::invalid(
                f("elements"),
                format!("{} indices", self.elements.0.len()),
                format!("at most {MAX_LAYER_ELEMENTS}"),
            ));
        }
        for (k, &e) in self.elements.0.iter().enumerate() {
            if e >= n_elements {
                let p = if self.elements.0.len() == 1 {
                    f("elements")
                } else {
                    f(&format!("elements[{k}]"))
                };
                return Err(Error::invalid(
                    p,
                    e,
                    format!("the shaft has elements 0..{}", n_elements.saturating_sub(1)),
                ));
            }
        }
        positive(&f("outer_diameter"), self.outer_diameter)?;
        non_negative(&f("inner_diameter"), self.inner_diameter)?;
        if let Some(d) = self.outer_diameter_right {
            positive(&f("outer_diameter_right"), d)?;
        }
        if let Some(d) = self.inner_diameter_right {
            non_negative(&f("inner_diameter_right"), d)?;
        }
        let (o, i) = self.diameters();
        for (side, (oo, ii)) in [("", (o.0, i.0)), ("_right", (o.1, i.1))] {
            if ii >= oo {
                return Err(Error::invalid_number(
                    f(&format!("inner_diameter{side}")),
                    ii,
                    format!("must be smaller than the outer diameter {}", show(oo)),
                ));
            }
        }
        self.material.validate(&f("material."))?;
        if let Some(k) = &self.shear_coefficient {
            k.validate(&f("shear_coefficient"))?;
        }
        Ok(())
    }

    /// ((outer left, outer right), (inner left, inner right)), m.
    pub fn diameters(&self) -> ((f64, f64), (f64, f64)) {
        (
            (
                self.outer_diameter,
                self.outer_diameter_right.unwrap_or(self.outer_diameter),
            ),
            (
                self.inner_diameter,
                self.inner_diameter_right.unwrap_or(self.inner_diameter),
            ),
        )
    }
}

/// Which effects an element's matrices include (Timoshenko beam: all on).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ElementOptions {
    /// Shear deformation: Phi = 12 E I / (kappa G A l^2); off: Phi = 0 (Euler-Bernoulli).
    pub shear_deformation: bool,
    /// Rotary (diametral) inertia of the sections.
    pub rotary_inertia: bool,
    /// Gyroscopic coupling of the sections' polar inertia.
    pub gyroscopic: bool,
}

impl Default for ElementOptions {
    fn default() -> Self {
        ElementOptions {
            shear_deformation: true,
            rotary_inertia: true,
            gyroscopic: true,
        }
    }
}

/// One layer of a span as the element matrices see it: a conical annulus of one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerSection {
    /// Outer diameter at the left and the right node, m.
    pub outer: (f64, f64),
    /// Inner diameter at the left and the right node, m.
    pub inner: (f64, f64),
    pub material: Material,
    /// Adds no stiffness; its mass matrices use the deformation field (Phi) of the span's first
    /// layer, which carries the bending.
    pub mass_only: bool,
    pub shear_coefficient: ShearCoefficient,
}

impl LayerSection {
    /// A uniform section.
    pub fn uniform(outer: f64, inner: f64, material: Material) -> Self {
        LayerSection {
            outer: (outer, outer),
            inner: (inner, inner),
            material,
            mass_only: false,
            shear_coefficient: ShearCoefficient::Cowper,
        }
    }

    pub fn is_uniform(&self) -> bool {
        self.outer.0 == self.outer.1 && self.inner.0 == self.inner.1
    }
}

/// One beam element of a shaft with all its layers (the element's own section first).
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// m
    pub length: f64,
    pub layers: Vec<LayerSection>,
    pub options: ElementOptions,
}
