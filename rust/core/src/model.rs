//! The model description, field for field what a user writes (a model file, or the Python model
//! classes: `rotor.model_dump()` deserializes into [`RotorSpec`] as is), validated here once.
//!
//! * Every struct refuses unknown fields; bearings are tagged by `kind` (`"linear"`, `"short"`,
//!   `"mr"`, `"finite"`): adding a bearing kind means adding a variant to [`BearingSpec`] and its
//!   arms.
//! * [`RotorSpec::validate`] checks ranges and cross-field rules and names the offending field by
//!   its path (`shafts[0].element_lengths[2]`); [`RotorSpec::warnings`] reports valid but
//!   implausible models (units slips, approximations outside their range).
//! * [`RotorSpec::topology`] owns the node numbering: nodes are numbered globally from the left
//!   end, 0-based; a shaft of k elements adds k + 1 nodes; a [`RigidCoupling`] ties the last node
//!   of one shaft to the first node of the next, and the two flange nodes share their DOFs (the
//!   misalignment is a prescribed offset between them, see [`crate::misalignment`]). Every node
//!   has the DOFs `[x, y, rx, ry]`.

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, IntoDeserializer};
use serde::{Deserialize, Deserializer, Serialize};

use crate::bearing;
use crate::bearing::finite::FiniteBearingSpec;
use crate::error::{show, Error, Result};
use crate::fe::beam;

mod element;
mod supports;
mod tabulated;

pub use element::{
    ElementOptions, Indices, Layer, LayerSection, ShearCoefficient, Span, MAX_LAYER_ELEMENTS,
};
pub use supports::{PointMass, Support};
pub use tabulated::{
    Extrapolation, Interpolation, TabulatedBearingSpec, MAX_TABLE_SPEEDS, TABLE_NAMES,
};

// ---------------------------------------------------------------------------------------------
// checks

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite and >= 0"))
    }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite"))
    }
}

/// A plausibility warning: the model is valid but probably not what was meant.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Path of the component or field, e.g. `bearings[1]`.
    pub field: String,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

// ---------------------------------------------------------------------------------------------
// components

/// Isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

    /// Ranges; `path` is put in front of the field names (`shafts[0].material.`).
    pub fn validate(&self, path: &str) -> Result<()> {
        positive(&format!("{path}density"), self.density)?;
        positive(&format!("{path}youngs_modulus"), self.youngs_modulus)?;
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(Error::invalid_number(
                format!("{path}poisson_ratio"),
                nu,
                "must lie in (-1, 0.5)",
            ));
        }
        Ok(())
    }
}

/// One value for every element of a shaft, or a list with one value per element.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerElement<T> {
    One(T),
    Each(Vec<T>),
}

impl<T> PerElement<T> {
    /// The value of element `i` (`None` past the end of a list).
    pub fn at(&self, i: usize) -> Option<&T> {
        match self {
            PerElement::One(v) => Some(v),
            PerElement::Each(v) => v.get(i),
        }
    }

    /// Check that a list has `n` values (one per element).
    fn check_len(&self, n: usize, field: &str) -> Result<()> {
        self.check_count(n, field, "element")
    }

    /// Check that a list has `n` values, one per `unit` ("element", "speed").
    fn check_count(&self, n: usize, field: &str, unit: &str) -> Result<()> {
        match self {
            PerElement::Each(v) if v.len() != n => Err(Error::invalid(
                field,
                format!("{} values", v.len()),
                format!("give one value for every {unit} or a list of {n} (one per {unit})"),
            )),
            _ => Ok(()),
        }
    }

    /// (path of element i's value, value) for i < n.
    fn entries<'a>(
        &'a self,
        field: &'a str,
        n: usize,
    ) -> impl Iterator<Item = (String, &'a T)> + 'a {
        (0..n).filter_map(move |i| {
            let v = self.at(i)?;
            let path = match self {
                PerElement::One(_) => field.to_string(),
                PerElement::Each(_) => format!("{field}[{i}]"),
            };
            Some((path, v))
        })
    }
}

impl Default for PerElement<f64> {
    fn default() -> Self {
        PerElement::One(0.0)
    }
}

/// A sequence is the per-element list; anything else is the one value (a number, a table).
/// Written by hand rather than `untagged` so that errors keep their path and the real cause.
impl<'de, T: Deserialize<'de>> Deserialize<'de> for PerElement<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> de::Visitor<'de> for V<T> {
            type Value = PerElement<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("one value for every element or a list with one value per element")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(
                self,
                a: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                Vec::<T>::deserialize(SeqAccessDeserializer::new(a)).map(PerElement::Each)
            }
            fn visit_map<A: de::MapAccess<'de>>(
                self,
                a: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                T::deserialize(MapAccessDeserializer::new(a)).map(PerElement::One)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerElement::One)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerElement::One)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerElement::One)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerElement::One)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> std::result::Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(PerElement::One)
            }
            fn visit_unit<E: de::Error>(self) -> std::result::Result<Self::Value, E> {
                T::deserialize(().into_deserializer()).map(PerElement::One)
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// One Timoshenko beam element of a shaft (the assembly works element by element).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// m
    pub length: f64,
    /// m
    pub outer_diameter: f64,
    /// m (0 for a solid section)
    pub inner_diameter: f64,
    pub material: Material,
}

/// Element quantities must stay within this range (SI units) so that products of two matrix
/// entries remain finite and normal: no physical rotor comes within tens of orders of magnitude
/// of it, while a diameter or density off by hundreds of orders would make M or K singular.
pub const REPRESENTABLE: (f64, f64) = (1e-60, 1e60);

/// The mass, bending and shear stiffness and rotary inertia of one layer of an element (at its
/// mid-section) lie in [`REPRESENTABLE`].
fn representable(who: &str, layer: &LayerSection, length: f64) -> Result<()> {
    let s = beam::layer_section(layer, length, true);
    let m = &layer.material;
    let (lo, hi) = REPRESENTABLE;
    let quantities = [
        ("mass", m.density * s.area * length, "kg"),
        (
            "bending stiffness E I / l^3",
            m.youngs_modulus * s.second_moment / length.powi(3),
            "N/m",
        ),
        (
            "shear stiffness kappa G A / l",
            s.kappa * m.shear_modulus() * s.area / length,
            "N/m",
        ),
        (
            "rotary inertia rho I l",
            m.density * s.second_moment * length,
            "kg m^2",
        ),
    ];
    for (what, v, unit) in quantities {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(Error::invalid(
                who,
                format!("{what} {} {unit}", show(v)),
                format!("outside the representable range {lo:e}..{hi:e}: check the units of the length, diameters, density and modulus"),
            ));
        }
    }
    Ok(())
}

/// Reference steel for the plausibility warnings: 7850 kg/m^3, 210 GPa.
pub const STEEL: (f64, f64) = (7850.0, 210e9);

/// Mass per length and E I relative to a solid steel shaft of the same outer diameter outside
/// these bounds raise a warning: real shaft materials and tubes lie well inside (aluminium 0.34
/// and 0.33, polymer tubes above 1e-2 and 1e-3, tungsten 2.5 and 1.9), while a density in
/// g/cm^3 gives 1e-3 and a modulus in GPa or MPa 1e-9 or 1e-6.
pub const MASS_RATIO: (f64, f64) = (1e-2, 10.0);
/// See [`MASS_RATIO`].
pub const STIFFNESS_RATIO: (f64, f64) = (1e-4, 10.0);
/// Outer diameters (m) and element lengths (m) above these raise a warning (the largest
/// turbine-generator shafts are about 2 m in diameter): dimensions entered in mm.
pub const MAX_PLAUSIBLE: (f64, f64) = (5.0, 50.0);

/// A shaft segment of Timoshenko beam elements, left to right (stepped: per-element values).
///
/// Per element (one value for all or a list): diameters and material; a conical element has
/// right-end diameters (`outer_diameters_right`, `inner_diameters_right`, default: uniform);
/// the effects its matrices include (`shear_deformation`, `rotary_inertia`, `gyroscopic`, all
/// on by default) and the `shear_coefficient` (None: Cowper's formula for the hollow circle,
/// "hutchinson", or a number). `layers` stack further sections (sleeves, hubs) on elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shaft {
    /// m, one per element, left to right.
    pub element_lengths: Vec<f64>,
    /// m (at the left node of a conical element)
    pub outer_diameters: PerElement<f64>,
    /// m (0: solid)
    #[serde(default)]
    pub inner_diameters: PerElement<f64>,
    pub material: PerElement<Material>,
    /// m, at the right node (conical elements); None: equal to `outer_diameters`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outer_diameters_right: Option<PerElement<f64>>,
    /// m, at the right node; None: equal to `inner_diameters`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_diameters_right: Option<PerElement<f64>>,
    #[serde(default = "PerElement::on")]
    pub shear_deformation: PerElement<bool>,
    #[serde(default = "PerElement::on")]
    pub rotary_inertia: PerElement<bool>,
    #[serde(default = "PerElement::on")]
    pub gyroscopic: PerElement<bool>,
    #[serde(default)]
    pub shear_coefficient: PerElement<ShearCoefficient>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub layers: Vec<Layer>,
}

impl Shaft {
    /// The shaft made of these uniform elements (per-element lists, default options).
    pub fn from_elements(elements: &[Element]) -> Self {
        Shaft {
            element_lengths: elements.iter().map(|e| e.length).collect(),
            outer_diameters: PerElement::Each(elements.iter().map(|e| e.outer_diameter).collect()),
            inner_diameters: PerElement::Each(elements.iter().map(|e| e.inner_diameter).collect()),
            material: PerElement::Each(elements.iter().map(|e| e.material).collect()),
            outer_diameters_right: None,
            inner_diameters_right: None,
            shear_deformation: PerElement::on(),
            rotary_inertia: PerElement::on(),
            gyroscopic: PerElement::on(),
            shear_coefficient: PerElement::default(),
            layers: vec![],
        }
    }

    /// The spans (elements with all their layers and options), left to right (after
    /// [`Shaft::validate`]: one per length).
    pub fn spans(&self) -> Vec<Span> {
        let n = self.n_elements();
        let mut out: Vec<Span> = (0..n)
            .filter_map(|i| {
                let (ol, il) = (*self.outer_diameters.at(i)?, *self.inner_diameters.at(i)?);
                let right = |r: &Option<PerElement<f64>>, left: f64| {
                    r.as_ref().and_then(|r| r.at(i).copied()).unwrap_or(left)
                };
                let base = LayerSection {
                    outer: (ol, right(&self.outer_diameters_right, ol)),
                    inner: (il, right(&self.inner_diameters_right, il)),
                    material: *self.material.at(i)?,
                    mass_only: false,
                    shear_coefficient: *self.shear_coefficient.at(i)?,
                };
                let options = ElementOptions {
                    shear_deformation: *self.shear_deformation.at(i)?,
                    rotary_inertia: *self.rotary_inertia.at(i)?,
                    gyroscopic: *self.gyroscopic.at(i)?,
                };
                Some(Span {
                    length: self.element_lengths[i],
                    layers: vec![base],
                    options,
                })
            })
            .collect();
        for layer in &self.layers {
            let (outer, inner) = layer.diameters();
            for &e in &layer.elements.0 {
                if let Some(span) = out.get_mut(e) {
                    let kappa = layer
                        .shear_coefficient
                        .unwrap_or(span.layers[0].shear_coefficient);
                    span.layers.push(LayerSection {
                        outer,
                        inner,
                        material: layer.material,
                        mass_only: layer.mass_only,
                        shear_coefficient: kappa,
                    });
                }
            }
        }
        out
    }

    pub fn n_elements(&self) -> usize {
        self.element_lengths.len()
    }

    /// The elements, left to right (after [`Shaft::validate`]: one per length).
    pub fn elements(&self) -> Vec<Element> {
        (0..self.n_elements())
            .filter_map(|i| {
                Some(Element {
                    length: self.element_lengths[i],
                    outer_diameter: *self.outer_diameters.at(i)?,
                    inner_diameter: *self.inner_diameters.at(i)?,
                    material: *self.material.at(i)?,
                })
            })
            .collect()
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.element_lengths.iter().sum()
    }

    /// Ranges, list lengths, inner < outer diameter and representable element matrices.
    pub fn validate(&self, path: &str) -> Result<()> {
        let n = self.n_elements();
        let f = |name: &str| format!("{path}{name}");
        if n == 0 {
            return Err(Error::invalid(
                f("element_lengths"),
                "[]",
                "at least one element is needed",
            ));
        }
        for (i, &l) in self.element_lengths.iter().enumerate() {
            positive(&f(&format!("element_lengths[{i}]")), l)?;
        }
        let (fo, fi, fm) = (f("outer_diameters"), f("inner_diameters"), f("material"));
        self.outer_diameters.check_len(n, &fo)?;
        self.inner_diameters.check_len(n, &fi)?;
        self.material.check_len(n, &fm)?;
        for (p, &d) in self.outer_diameters.entries(&fo, n) {
            positive(&p, d)?;
        }
        for (p, &d) in self.inner_diameters.entries(&fi, n) {
            non_negative(&p, d)?;
        }
        for (p, m) in self.material.entries(&fm, n) {
            m.validate(&format!("{p}."))?;
        }
        for (i, e) in self.elements().iter().enumerate() {
            if e.inner_diameter >= e.outer_diameter {
                let p = self
                    .inner_diameters
                    .entries(&fi, n)
                    .nth(i)
                    .map(|(p, _)| p)
                    .unwrap_or_else(|| fi.clone());
                return Err(Error::invalid_number(
                    p,
                    e.inner_diameter,
                    format!(
                        "must be smaller than the outer diameter {}",
                        show(e.outer_diameter)
                    ),
                ));
            }
        }
        let (for_, fir) = (f("outer_diameters_right"), f("inner_diameters_right"));
        if let Some(r) = &self.outer_diameters_right {
            r.check_len(n, &for_)?;
            for (p, &d) in r.entries(&for_, n) {
                positive(&p, d)?;
            }
        }
        if let Some(r) = &self.inner_diameters_right {
            r.check_len(n, &fir)?;
            for (p, &d) in r.entries(&fir, n) {
                non_negative(&p, d)?;
            }
        }
        for name in ["shear_deformation", "rotary_inertia", "gyroscopic"] {
            let flags = match name {
                "shear_deformation" => &self.shear_deformation,
                "rotary_inertia" => &self.rotary_inertia,
                _ => &self.gyroscopic,
            };
            flags.check_len(n, &f(name))?;
        }
        let fk = f("shear_coefficient");
        self.shear_coefficient.check_len(n, &fk)?;
        for (p, k) in self.shear_coefficient.entries(&fk, n) {
            k.validate(&p)?;
        }
        for (j, layer) in self.layers.iter().enumerate() {
            layer.validate(&f(&format!("layers[{j}].")), n)?;
        }
        for (i, span) in self.spans().iter().enumerate() {
            let base = &span.layers[0];
            if base.inner.1 >= base.outer.1 {
                let p = match &self.inner_diameters_right {
                    Some(r) => r
                        .entries(&fir, n)
                        .nth(i)
                        .map(|(p, _)| p)
                        .unwrap_or_else(|| fir.clone()),
                    None => self
                        .inner_diameters
                        .entries(&fi, n)
                        .nth(i)
                        .map(|(p, _)| p)
                        .unwrap_or_else(|| fi.clone()),
                };
                return Err(Error::invalid_number(
                    p,
                    base.inner.1,
                    format!(
                        "must be smaller than the outer diameter {} at the right node",
                        show(base.outer.1)
                    ),
                ));
            }
            for (k, layer) in span.layers.iter().enumerate() {
                let who = if k == 0 {
                    format!("{path}element {i}")
                } else {
                    format!("{path}element {i} layer {}", k - 1)
                };
                representable(&who, layer, span.length)?;
            }
        }
        Ok(())
    }

    /// Mass per length and E I far from a steel shaft of that diameter, or dimensions beyond any
    /// real rotor (one warning per kind and shaft).
    pub fn warnings(&self, path: &str) -> Vec<Warning> {
        let mut out = Vec::new();
        let name = path.trim_end_matches('.');
        let name = if name.is_empty() { "shaft" } else { name };
        let mut push = |msg: String| {
            if !out.iter().any(|w: &Warning| w.message == msg) {
                out.push(Warning {
                    field: name.to_string(),
                    message: msg,
                });
            }
        };
        // One warning per kind for the whole shaft: the elements concerned and the figures of
        // the first of them (a modulus in GPa would otherwise warn once per element).
        let mut kinds: [(Vec<usize>, Option<String>); 3] = Default::default();
        for (i, e) in self.elements().iter().enumerate() {
            let s = beam::section(e);
            let d = e.outer_diameter;
            let a_steel = std::f64::consts::PI * d * d / 4.0;
            let i_steel = std::f64::consts::PI * d.powi(4) / 64.0;
            let rm = e.material.density * s.area / (STEEL.0 * a_steel);
            let rk = e.material.youngs_modulus * s.second_moment / (STEEL.1 * i_steel);
            let mut note = |k: usize, detail: &dyn Fn() -> String| {
                kinds[k].0.push(i);
                kinds[k].1.get_or_insert_with(detail);
            };
            if !(MASS_RATIO.0..=MASS_RATIO.1).contains(&rm) {
                note(0, &|| {
                    format!(
                        "the mass per length {} kg/m is {rm:.2e} times that of a steel shaft of that diameter (density {} kg/m^3: in kg/m^3?)",
                        show(e.material.density * s.area),
                        show(e.material.density)
                    )
                });
            }
            if !(STIFFNESS_RATIO.0..=STIFFNESS_RATIO.1).contains(&rk) {
                note(1, &|| {
                    format!(
                        "E I = {} N m^2 is {rk:.2e} times that of a steel shaft of that diameter (youngs_modulus {} Pa: in Pa?)",
                        show(e.material.youngs_modulus * s.second_moment),
                        show(e.material.youngs_modulus)
                    )
                });
            }
            if d > MAX_PLAUSIBLE.0 || e.length > MAX_PLAUSIBLE.1 {
                note(2, &|| {
                    format!(
                        "outer diameter {} m and length {} m are beyond any real rotor: dimensions in mm? (the model is in m)",
                        show(d),
                        show(e.length)
                    )
                });
            }
        }
        for (elements, detail) in kinds {
            if let Some(detail) = detail {
                push(format!("{}: {detail}", element_list(&elements)));
            }
        }
        let spans = self.spans();
        for (j, layer) in self.layers.iter().enumerate() {
            let ((o, or), (i, ir)) = layer.diameters();
            if o.max(or) > MAX_PLAUSIBLE.0 {
                push(format!("layers[{j}]: outer diameter {} m is beyond any real rotor: in mm? (the model is in m)", show(o.max(or))));
            }
            if layer.mass_only {
                continue;
            }
            for &e in &layer.elements.0 {
                let Some(base) = spans.get(e).map(|s| s.layers[0]) else {
                    continue;
                };
                if i < base.outer.0 || ir < base.outer.1 {
                    push(format!(
                        "layers[{j}] overlaps the section of element {e} (inner diameter {} m < outer diameter {} m): the overlapping material is counted twice",
                        show(if i < base.outer.0 { i } else { ir }),
                        show(if i < base.outer.0 { base.outer.0 } else { base.outer.1 })
                    ));
                    break;
                }
            }
        }
        out
    }
}

/// "element 3", "elements 0-3" or "elements 0-2, 5" (the first element's figures follow).
fn element_list(elements: &[usize]) -> String {
    let word = if elements.len() == 1 {
        "element"
    } else {
        "elements"
    };
    let first = if elements.len() > 1 {
        " (figures of the first)"
    } else {
        ""
    };
    format!("{word} {}{first}", index_ranges(elements))
}

/// Ascending indices, runs of three or more as ranges: [0, 1, 2, 4, 6, 7] -> "0-2, 4, 6, 7".
fn index_ranges(elements: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < elements.len() {
        let mut j = k;
        while j + 1 < elements.len() && elements[j + 1] == elements[j] + 1 {
            j += 1;
        }
        match j - k {
            0 => parts.push(elements[k].to_string()),
            1 => parts.extend([elements[k].to_string(), elements[j].to_string()]),
            _ => parts.push(format!("{}-{}", elements[k], elements[j])),
        }
        k = j + 1;
    }
    parts.join(", ")
}

/// A rigid disk lumped at a node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// A rigid coupling between two consecutive shafts, with its flange misalignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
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

/// Linear bearing or seal: 8 coefficients and 4 mass coefficients, force on the journal
/// F = -K q - C q' - M_b q''. With `support = k` it acts on the motion of the journal relative
/// to support k, and opposite on the support.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// Name of the yield law of an MR bearing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MmfConvention {
    /// U_m = I N / 2 (two gaps in series; consistent with H = I N / (2 h)). Default.
    #[default]
    HalfTurns,
    /// U_m = I N (the paper's printed formula).
    FullTurns,
}

fn default_turns() -> f64 {
    570.0
}
fn default_ratio() -> f64 {
    20.0
}
fn default_permeability() -> f64 {
    4e-7 * std::f64::consts::PI
}
fn default_exponent() -> f64 {
    2.0
}

/// Magnetorheological squeeze-film bearing (bi-viscous Bingham film + magnetic pull).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    pub circuit: Option<bearing::field::MagneticCircuitSpec>,
}

impl MrBearingSpec {
    /// The yield law with its parameters checked (field names as the user writes them).
    pub fn yield_law(&self) -> Result<YieldLaw> {
        non_negative("yield_coefficient", self.yield_coefficient)?;
        let coefficient = self.yield_coefficient;
        Ok(match self.yield_law {
            YieldLawKind::Quadratic => YieldLaw::Quadratic { coefficient },
            YieldLawKind::Power => {
                positive("yield_exponent", self.yield_exponent)?;
                YieldLaw::Power {
                    coefficient,
                    exponent: self.yield_exponent,
                }
            }
            YieldLawKind::Saturating => match self.yield_saturation {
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

    /// Set the flat yield fields from a law.
    pub fn set_law(&mut self, law: YieldLaw) {
        match law {
            YieldLaw::Quadratic { coefficient } => {
                self.yield_law = YieldLawKind::Quadratic;
                self.yield_coefficient = coefficient;
            }
            YieldLaw::Power {
                coefficient,
                exponent,
            } => {
                self.yield_law = YieldLawKind::Power;
                self.yield_coefficient = coefficient;
                self.yield_exponent = exponent;
            }
            YieldLaw::Saturating {
                coefficient,
                saturation,
            } => {
                self.yield_law = YieldLawKind::Saturating;
                self.yield_coefficient = coefficient;
                self.yield_saturation = Some(saturation);
            }
        }
    }
}

/// Any bearing of the model, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BearingSpec {
    Linear(LinearBearing),
    Short(ShortBearingSpec),
    Mr(MrBearingSpec),
    Tabulated(TabulatedBearingSpec),
    /// A squeeze-film damper with its centring spring (Newtonian or MR), acting on the node (an
    /// outer-ring or support mass) relative to ground.
    SqueezeFilmDamper(bearing::sfd::SqueezeFilmDamperSpec),
    /// Finite-length film: the 2-D Reynolds equation (see [`bearing::finite`]).
    Finite(FiniteBearingSpec),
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

    /// Radial clearance, m (None for a linear or tabulated bearing).
    pub fn clearance(&self) -> Option<f64> {
        match self {
            BearingSpec::Linear(_) | BearingSpec::Tabulated(_) => None,
            BearingSpec::Short(b) => Some(b.clearance),
            BearingSpec::Mr(b) => Some(b.clearance),
            BearingSpec::SqueezeFilmDamper(b) => Some(b.clearance),
            BearingSpec::Finite(b) => Some(b.clearance),
        }
    }

    /// Journal geometry (radius, length, clearance) of a film bearing.
    fn journal(&self) -> Option<(f64, f64, f64)> {
        match self {
            BearingSpec::Linear(_) | BearingSpec::Tabulated(_) => None,
            BearingSpec::Short(b) => Some((b.radius, b.length, b.clearance)),
            BearingSpec::Mr(b) => Some((b.radius, b.length, b.clearance)),
            BearingSpec::SqueezeFilmDamper(_) => None,
            BearingSpec::Finite(b) => Some((b.radius, b.length, b.clearance)),
        }
    }

    /// Ranges and the parameters of the force law (node and support indices are the rotor's
    /// business).
    pub fn validate(&self, path: &str) -> Result<()> {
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
                if let Some(c) = &m.circuit {
                    c.validate("circuit").map_err(|e| e.within(path))?;
                }
            }
            BearingSpec::SqueezeFilmDamper(d) => d.validate().map_err(|e| e.within(path))?,
            BearingSpec::Finite(b) => {
                // the spec's own checks and derived constants, without building the force
                // table (that is done once, when the rotor is assembled)
                bearing::finite::FiniteBearing::direct(b).map_err(|e| e.within(path))?;
                return Ok(());
            }
            BearingSpec::Tabulated(t) => t.validate(path)?,
        }
        // the force law's own checks (derived constants representable)
        bearing::build(self).map_err(|e| e.within(path))?;
        Ok(())
    }

    /// L / D > 0.5: the short-bearing (Ocvirk) solution weakens (the finite film has no such
    /// limit).
    pub fn warnings(&self, path: &str) -> Vec<Warning> {
        let name = path.trim_end_matches('.');
        let name = if name.is_empty() { "bearing" } else { name };
        if let BearingSpec::SqueezeFilmDamper(d) = self {
            // the damper's own messages start with its name: keep the reason only
            return bearing::sfd::SqueezeFilmDamper::new(d)
                .map(|b| b.warnings())
                .unwrap_or_default()
                .into_iter()
                .map(|m| Warning {
                    field: name.to_string(),
                    message: m.split_once(": ").map_or(m.clone(), |(_, r)| r.to_string()),
                })
                .collect();
        }
        if let BearingSpec::Finite(_) = self {
            return vec![];
        }
        match self.journal() {
            Some((radius, length, _)) => bearing::short::length_ratio_warning(name, length, radius)
                .map(|m| Warning {
                    field: name.to_string(),
                    message: m.trim_start_matches(&format!("{name}: ")).to_string(),
                })
                .into_iter()
                .collect(),
            None => vec![],
        }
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

// ---------------------------------------------------------------------------------------------
// the rotor

/// The whole rotor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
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
    /// Lumped masses at shaft nodes (no gyroscopic effect).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_masses: Vec<PointMass>,
    /// Support masses with their own DOFs (x, y), numbered after the shaft's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub supports: Vec<Support>,
}

/// The numbering of a rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Base DOF of every node (x, y, rx, ry follow); the flange nodes of a coupling share theirs.
    pub node_dof: Vec<usize>,
    /// Axial position of every node, m, from the left end (flange nodes coincide).
    pub positions: Vec<f64>,
    /// First global node of each shaft.
    pub shaft_first_nodes: Vec<usize>,
    /// Number of independent DOFs: the shaft nodes' then two per support.
    pub n_dof: usize,
    /// First DOF (x; y follows) of every support.
    pub support_dof: Vec<usize>,
}

impl Topology {
    pub fn n_nodes(&self) -> usize {
        self.node_dof.len()
    }

    /// Global DOF of `node` in direction `dir` (0 = x, 1 = y, 2 = rx, 3 = ry), if both exist.
    pub fn dof(&self, node: usize, dir: usize) -> Option<usize> {
        (dir < 4).then_some(())?;
        self.node_dof.get(node).map(|b| b + dir)
    }

    /// Global DOF of support `k` in direction `dir` (0 = x, 1 = y), if both exist.
    pub fn support_dof(&self, k: usize, dir: usize) -> Option<usize> {
        (dir < 2).then_some(())?;
        self.support_dof.get(k).map(|b| b + dir)
    }

    /// Every y DOF of a translational mass: the shaft nodes' and the supports'.
    pub fn y_dofs(&self) -> Vec<usize> {
        let mut out: Vec<usize> = self.node_dof.iter().map(|b| b + 1).collect();
        out.dedup(); // flange nodes share their DOFs
        out.extend(self.support_dof.iter().map(|b| b + 1));
        out
    }
}

/// Node names for messages: "nodes 0..n-1".
fn node_range(n: usize) -> String {
    match n {
        0 => "no nodes".into(),
        _ => format!("the rotor has nodes 0..{}", n - 1),
    }
}

impl RotorSpec {
    /// Parse a model from JSON (the fields of the model file) and validate it. For older JSON a
    /// shaft may also be given as `{"elements": [{"length", "outer_diameter", "inner_diameter",
    /// "material"}, ...]}`.
    pub fn from_json(s: &str) -> Result<Self> {
        let mut v: serde_json::Value = serde_json::from_str(s)
            .map_err(|e| Error::invalid("model", "", format!("not valid JSON: {e}")))?;
        if let Some(shafts) = v.get_mut("shafts").and_then(|s| s.as_array_mut()) {
            for shaft in shafts.iter_mut() {
                expand_element_list(shaft);
            }
        }
        let spec: RotorSpec = serde_path_to_error::deserialize(v).map_err(|e| {
            let path = e.path().to_string();
            Error::invalid(
                if path == "." {
                    "model".to_string()
                } else {
                    path
                },
                "",
                e.inner().to_string(),
            )
        })?;
        spec.validate()?;
        Ok(spec)
    }

    /// Number of nodes, couplings' flange nodes counted separately.
    pub fn n_nodes(&self) -> usize {
        self.shafts.iter().map(|s| s.n_elements() + 1).sum()
    }

    /// First global node of each shaft.
    pub fn shaft_first_nodes(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.shafts.len());
        let mut n = 0;
        for s in &self.shafts {
            out.push(n);
            n += s.n_elements() + 1;
        }
        out
    }

    /// Node numbering, DOF numbering and node positions (computed from the shafts alone).
    pub fn topology(&self) -> Topology {
        let mut node_dof = Vec::with_capacity(self.n_nodes());
        let mut positions = Vec::with_capacity(self.n_nodes());
        let mut next = 0;
        let mut z = 0.0;
        for (si, s) in self.shafts.iter().enumerate() {
            for k in 0..=s.n_elements() {
                match node_dof.last() {
                    // flange node b reuses the DOFs of flange node a
                    Some(&a) if k == 0 && si > 0 => node_dof.push(a),
                    _ => {
                        node_dof.push(next);
                        next += 4;
                    }
                }
                if k > 0 {
                    z += s.element_lengths[k - 1];
                }
                positions.push(z);
            }
        }
        let support_dof = (0..self.supports.len()).map(|k| next + 2 * k).collect();
        let n_dof = next + 2 * self.supports.len();
        Topology {
            node_dof,
            positions,
            shaft_first_nodes: self.shaft_first_nodes(),
            n_dof,
            support_dof,
        }
    }

    /// Every check the core relies on, once: ranges of every field, list lengths, node indices,
    /// the coupling count, and no two nonlinear bearings on the same DOFs (one node, or the two
    /// flange nodes of a rigid coupling).
    pub fn validate(&self) -> Result<()> {
        if self.shafts.is_empty() {
            return Err(Error::invalid(
                "shafts",
                "[]",
                "at least one shaft is needed",
            ));
        }
        for (i, s) in self.shafts.iter().enumerate() {
            s.validate(&format!("shafts[{i}]."))?;
        }
        if self.couplings.len() + 1 != self.shafts.len() {
            let need = self.shafts.len() - 1;
            return Err(Error::invalid(
                "couplings",
                format!("{} given", self.couplings.len()),
                format!(
                    "{} shafts need {need} coupling{}",
                    self.shafts.len(),
                    if need == 1 { "" } else { "s" }
                ),
            ));
        }
        for (i, c) in self.couplings.iter().enumerate() {
            c.validate(&format!("couplings[{i}]."))?;
        }
        let top = self.topology();
        let nn = top.n_nodes();
        for (i, d) in self.disks.iter().enumerate() {
            if d.node >= nn {
                return Err(Error::invalid(
                    format!("disks[{i}].node"),
                    d.node,
                    node_range(nn),
                ));
            }
            d.validate(&format!("disks[{i}]."))?;
        }
        for (i, p) in self.point_masses.iter().enumerate() {
            if p.node >= nn {
                return Err(Error::invalid(
                    format!("point_masses[{i}].node"),
                    p.node,
                    node_range(nn),
                ));
            }
            p.validate(&format!("point_masses[{i}]."))?;
        }
        for (k, s) in self.supports.iter().enumerate() {
            s.validate(&format!("supports[{k}]."))?;
        }
        let mut owners: Vec<(usize, usize)> = Vec::new(); // (base DOF, bearing index)
        for (i, b) in self.bearings.iter().enumerate() {
            let node = b.node();
            if node >= nn {
                return Err(Error::invalid(
                    format!("bearings[{i}].node"),
                    node,
                    node_range(nn),
                ));
            }
            if let Some(k) = b.support() {
                if k >= self.supports.len() {
                    let why = match self.supports.len() {
                        0 => "the rotor has no supports".to_string(),
                        n => format!("the rotor has supports 0..{}", n - 1),
                    };
                    return Err(Error::invalid(format!("bearings[{i}].support"), k, why));
                }
            }
            b.validate(&format!("bearings[{i}]."))?;
            if b.is_nonlinear() {
                let base = top.node_dof[node];
                if let Some(&(_, j)) = owners.iter().find(|(d, _)| *d == base) {
                    let other = self.bearings[j].node();
                    let why = if other == node {
                        format!("bearings[{j}] already acts on node {node}")
                    } else {
                        format!("bearings[{j}] acts on node {other}, the other flange node of the same rigid coupling (they share their DOFs)")
                    };
                    let hint = if matches!(b, BearingSpec::Tabulated(_))
                        || matches!(self.bearings[j], BearingSpec::Tabulated(_))
                    {
                        " (a tabulated bearing has a force law that follows the speed: give the coefficients of one node in one table)"
                    } else {
                        ""
                    };
                    return Err(Error::invalid(
                        format!("bearings[{i}].node"),
                        node,
                        format!("{why}: two nonlinear bearings cannot act on the same DOFs{hint}"),
                    ));
                }
                owners.push((base, i));
            }
        }
        non_negative("damping_beta", self.damping_beta)?;
        finite("gravity", self.gravity)?;
        Ok(())
    }

    /// Every plausibility warning: the components' own ([`RotorSpec::component_warnings`]) and
    /// those that need the whole rotor ([`RotorSpec::rotor_warnings`]).
    pub fn warnings(&self) -> Vec<Warning> {
        let mut w = self.component_warnings();
        w.extend(self.rotor_warnings());
        w
    }

    /// Warnings of single components: shafts (mass, stiffness, dimensions), bearings (L/D).
    /// Bearings with the same message share one warning (`bearings[0-3]`): the four equal
    /// bearings of a rotor give one line, not four.
    pub fn component_warnings(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        for (i, s) in self.shafts.iter().enumerate() {
            out.extend(s.warnings(&format!("shafts[{i}].")));
        }
        let mut bearings: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, b) in self.bearings.iter().enumerate() {
            for w in b.warnings(&format!("bearings[{i}].")) {
                match bearings.iter_mut().find(|(m, _)| *m == w.message) {
                    Some((_, at)) => at.push(i),
                    None => bearings.push((w.message, vec![i])),
                }
            }
        }
        for (message, at) in bearings {
            out.push(Warning {
                field: format!("bearings[{}]", index_ranges(&at)),
                message,
            });
        }
        out
    }

    /// Warnings that need the whole rotor: a coupling offset larger than the smallest film
    /// clearance (the offset alone would push a journal into its wall).
    pub fn rotor_warnings(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        let cmin = self
            .bearings
            .iter()
            .filter_map(|b| b.clearance())
            .fold(f64::INFINITY, f64::min);
        if cmin.is_finite() {
            for (i, c) in self.couplings.iter().enumerate() {
                if c.radial_offset.abs() > cmin {
                    out.push(Warning {
                        field: format!("couplings[{i}].radial_offset"),
                        message: format!(
                            "{} m is larger than the smallest bearing clearance {} m: the journals will likely touch their walls",
                            show(c.radial_offset),
                            show(cmin)
                        ),
                    });
                }
            }
        }
        for (k, sup) in self.supports.iter().enumerate() {
            let linked = self.bearings.iter().any(|b| b.support() == Some(k));
            if !linked {
                out.push(Warning {
                    field: format!("supports[{k}]"),
                    message: "no bearing connects a shaft node to this support (give a bearing `support = k`)".into(),
                });
            } else if !sup.grounded() {
                out.push(Warning {
                    field: format!("supports[{k}]"),
                    message: "no stiffness to ground (kxx = kxy = kyx = kyy = 0): the support moves freely with the rotor".into(),
                });
            }
        }
        out
    }
}

/// `{"elements": [...]}` -> per-element lists (the older JSON form of a shaft).
fn expand_element_list(shaft: &mut serde_json::Value) {
    let Some(obj) = shaft.as_object_mut() else {
        return;
    };
    let Some(serde_json::Value::Array(elements)) = obj.remove("elements") else {
        return;
    };
    let pick = |key: &str, default: serde_json::Value| -> serde_json::Value {
        serde_json::Value::Array(
            elements
                .iter()
                .map(|e| e.get(key).cloned().unwrap_or(default.clone()))
                .collect(),
        )
    };
    obj.insert(
        "element_lengths".into(),
        pick("length", serde_json::Value::Null),
    );
    obj.insert(
        "outer_diameters".into(),
        pick("outer_diameter", serde_json::Value::Null),
    );
    obj.insert("inner_diameters".into(), pick("inner_diameter", 0.0.into()));
    obj.insert("material".into(), pick("material", serde_json::Value::Null));
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEEL_JSON: &str = r#"{"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}"#;

    fn json(shafts: &str, rest: &str) -> String {
        format!(r#"{{"shafts": [{shafts}]{rest}}}"#)
    }

    fn shaft(n: usize) -> String {
        format!(
            r#"{{"element_lengths": [{}], "outer_diameters": 0.05, "material": {STEEL_JSON}}}"#,
            vec!["0.1"; n].join(", ")
        )
    }

    fn err(s: &str) -> (String, String) {
        match RotorSpec::from_json(s) {
            Err(Error::InvalidModel { field, reason, .. }) => (field, reason),
            other => panic!("expected a model error, got {other:?}"),
        }
    }

    fn short(node: usize) -> String {
        format!(
            r#"{{"kind": "short", "node": {node}, "radius": 0.01, "length": 0.01, "clearance": 1e-4, "viscosity": 0.1}}"#
        )
    }

    #[test]
    fn user_format_with_per_element_lists() {
        let s = json(
            &format!(
                r#"{{"element_lengths": [0.1, 0.2], "outer_diameters": [0.05, 0.06], "inner_diameters": 0.01, "material": [{STEEL_JSON}, {STEEL_JSON}]}}"#
            ),
            "",
        );
        let spec = RotorSpec::from_json(&s).unwrap();
        let e = spec.shafts[0].elements();
        assert_eq!(e.len(), 2);
        assert_eq!(
            (e[1].length, e[1].outer_diameter, e[1].inner_diameter),
            (0.2, 0.06, 0.01)
        );
        assert_eq!(spec.shafts[0].length(), 0.1 + 0.2);
    }

    #[test]
    fn older_element_list_form_still_reads() {
        let s = json(
            &format!(
                r#"{{"elements": [{{"length": 0.2, "outer_diameter": 0.02, "material": {STEEL_JSON}}}]}}"#
            ),
            "",
        );
        let spec = RotorSpec::from_json(&s).unwrap();
        assert_eq!(spec.shafts[0].elements()[0].inner_diameter, 0.0);
        assert_eq!(spec.shafts[0].element_lengths, vec![0.2]);
    }

    #[test]
    fn unknown_fields_and_types_name_their_path() {
        let s = json(
            &shaft(2),
            r#", "disks": [{"node": 1, "mass": 1.0, "masss": 2.0}]"#,
        );
        let (field, reason) = err(&s);
        assert_eq!(field, "disks[0].masss");
        assert!(reason.contains("unknown field `masss`"), "{reason}");
        let s = json(
            r#"{"element_lengths": [0.1, "a"], "outer_diameters": 0.05, "material": {"density": 1}}"#,
            "",
        );
        assert_eq!(err(&s).0, "shafts[0].element_lengths[1]");
        let s = json(
            &shaft(2),
            r#", "bearings": [{"kind": "tilting", "node": 0}]"#,
        );
        let (field, reason) = err(&s);
        assert_eq!(field, "bearings[0].kind");
        assert!(reason.contains("unknown variant `tilting`"), "{reason}");
        let s = json(&shaft(2), r#", "disks": [{"node": 1.5, "mass": 1.0}]"#);
        assert_eq!(err(&s).0, "disks[0].node");
    }

    #[test]
    fn ranges_and_cross_field_rules() {
        let cases: Vec<(String, &str)> = vec![
            (
                json(&shaft(2).replace("0.05", "-0.05"), ""),
                "shafts[0].outer_diameters",
            ),
            (
                json(
                    &shaft(2).replace("\"outer_diameters\": 0.05", "\"outer_diameters\": [0.05]"),
                    "",
                ),
                "shafts[0].outer_diameters",
            ),
            (
                json(
                    &shaft(2).replace(
                        "\"outer_diameters\": 0.05",
                        "\"outer_diameters\": 0.05, \"inner_diameters\": [0.0, 0.05]",
                    ),
                    "",
                ),
                "shafts[0].inner_diameters[1]",
            ),
            (
                json(&shaft(2).replace("0.3}", "0.5}"), ""),
                "shafts[0].material.poisson_ratio",
            ),
            (
                json(&format!("{}, {}", shaft(1), shaft(1)), ""),
                "couplings",
            ),
            (
                json(&shaft(2), r#", "disks": [{"node": 3, "mass": 1.0}]"#),
                "disks[0].node",
            ),
            (
                json(
                    &shaft(2),
                    &format!(r#", "bearings": [{}, {}]"#, short(1), short(1)),
                ),
                "bearings[1].node",
            ),
            (
                json(
                    &format!("{}, {}", shaft(1), shaft(1)),
                    &format!(
                        r#", "couplings": [{{}}], "bearings": [{}, {}]"#,
                        short(1),
                        short(2)
                    ),
                ),
                "bearings[1].node",
            ),
            (
                json(
                    &shaft(2),
                    &format!(r#", "bearings": [{}]"#, short(0).replace("1e-4", "0.02")),
                ),
                "bearings[0].clearance",
            ),
            (json(&shaft(2), r#", "damping_beta": -1"#), "damping_beta"),
            (
                json(
                    &shaft(2),
                    r#", "bearings": [{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-5, "viscosity": 0.1, "yield_law": "saturating"}]"#,
                ),
                "bearings[0].yield_saturation",
            ),
            (
                json(
                    &shaft(2),
                    r#", "bearings": [{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-5, "viscosity": 0.1, "yield_law": "power", "yield_exponent": 0}]"#,
                ),
                "bearings[0].yield_exponent",
            ),
            (
                json(
                    &shaft(2),
                    r#", "bearings": [{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-5, "viscosity": 0.1, "plastic_viscosity_ratio": 1}]"#,
                ),
                "bearings[0].plastic_viscosity_ratio",
            ),
            (
                json(&shaft(2).replace("0.05", "1e-100"), ""),
                "shafts[0].element 0",
            ),
            (
                json(&shaft(2).replace("7800", "1e-200"), ""),
                "shafts[0].element 0",
            ),
        ];
        for (s, want) in cases {
            let (field, reason) = err(&s);
            assert_eq!(field, want, "{reason}");
        }
        // linear bearings may share a node with anything
        let s = json(
            &shaft(2),
            &format!(
                r#", "bearings": [{}, {{"kind": "linear", "node": 1, "kxx": 1e6}}]"#,
                short(1)
            ),
        );
        RotorSpec::from_json(&s).unwrap();
    }

    fn finite(node: usize, extra: &str) -> String {
        format!(
            r#"{{"kind": "finite", "node": {node}, "radius": 0.0115, "length": 0.014, "clearance": 4.2e-4, "viscosity": 0.2{extra}}}"#
        )
    }

    #[test]
    fn finite_bearing_reads_validates_and_round_trips() {
        let s = json(
            &shaft(2),
            &format!(
                r#", "bearings": [{}]"#,
                finite(
                    0,
                    r#", "cavitation": "gumbel", "n_theta": 48, "table": "off""#
                )
            ),
        );
        let spec = RotorSpec::from_json(&s).unwrap();
        let BearingSpec::Finite(b) = &spec.bearings[0] else {
            panic!("{:?}", spec.bearings[0])
        };
        assert_eq!(
            (b.n_theta, b.n_z, b.cavitation, b.table),
            (
                48,
                24,
                bearing::finite::Cavitation::Gumbel,
                bearing::finite::TableChoice::Off
            )
        );
        assert_eq!(
            (spec.bearings[0].kind(), spec.bearings[0].clearance()),
            ("finite", Some(4.2e-4))
        );
        assert!(spec.bearings[0].is_nonlinear());
        let back = RotorSpec::from_json(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
        // L/D = 1.5 is no reason for a warning with the finite film
        let long = json(
            &shaft(2),
            &format!(
                r#", "bearings": [{}]"#,
                finite(0, "").replace("0.014", "0.0345")
            ),
        );
        assert!(RotorSpec::from_json(&long).unwrap().warnings().is_empty());
        // the default table is "auto", and a table of sizes reads as one
        let t = json(
            &shaft(2),
            &format!(
                r#", "bearings": [{}]"#,
                finite(0, r#", "table": {"angle_points": 32}"#)
            ),
        );
        let BearingSpec::Finite(b) = &RotorSpec::from_json(&t).unwrap().bearings[0] else {
            panic!()
        };
        assert_eq!(
            b.table_spec()
                .map(|t| (t.angle_points, t.eccentricity_points)),
            Some((32, 56))
        );
        // (field, a word of the reason); serde reports the errors of a tagged variant's fields at
        // the bearing (its content is buffered), with the field named in the reason
        let cases = [
            (
                finite(0, r#", "n_theta": 8"#),
                "bearings[0].n_theta",
                "16..=2048",
            ),
            (finite(0, r#", "n_z": 7"#), "bearings[0].n_z", "even"),
            (
                finite(0, "").replace("4.2e-4", "0.02"),
                "bearings[0].clearance",
                "radius",
            ),
            (
                finite(0, r#", "cavitation": "swift""#),
                "bearings[0]",
                "`swift`",
            ),
            (finite(0, r#", "table": "on""#), "bearings[0]", "\"on\""),
            (
                finite(0, r#", "table": {"points": 3}"#),
                "bearings[0]",
                "`points`",
            ),
            (
                finite(0, r#", "table": {"angle_points": 3}"#),
                "bearings[0].table.angle_points",
                "8..=1024",
            ),
            (
                finite(
                    0,
                    r#", "grooves": [{"angle": 0, "width": 0.3, "depth": 1}]"#,
                ),
                "bearings[0]",
                "`depth`",
            ),
            (
                finite(
                    0,
                    r#", "mr": {"current": 1, "turns": 570, "plastic_viscosity_ratio": 20, "yield_coefficient": 1e-10, "permeability": 0}, "table": {}"#,
                ),
                "bearings[0].table",
                "Newtonian",
            ),
            (
                finite(
                    0,
                    r#", "mr": {"current": 1, "turns": 570, "plastic_viscosity_ratio": 0.5, "permeability": 0}"#,
                ),
                "bearings[0].mr.plastic_viscosity_ratio",
                "> 1",
            ),
            (
                finite(0, r#", "viscositty": 1"#),
                "bearings[0]",
                "`viscositty`",
            ),
        ];
        for (b, want, why) in cases {
            let (field, reason) = err(&json(&shaft(2), &format!(r#", "bearings": [{b}]"#)));
            assert!(
                field == want && reason.contains(why),
                "{want}: {field}: {reason}"
            );
        }
        // two nonlinear bearings on one node, whatever their kinds
        let (field, _) = err(&json(
            &shaft(2),
            &format!(r#", "bearings": [{}, {}]"#, short(1), finite(1, "")),
        ));
        assert_eq!(field, "bearings[1].node");
    }

    #[test]
    fn nan_in_a_list_is_reported_with_its_path_and_value() {
        let mut spec = RotorSpec::from_json(&json(&shaft(3), "")).unwrap();
        spec.shafts[0].element_lengths[0] = f64::NAN;
        assert_eq!(
            spec.validate().unwrap_err().to_string(),
            "shafts[0].element_lengths[0] = nan: must be finite and > 0"
        );
    }

    #[test]
    fn topology_numbers_nodes_and_shares_flange_dofs() {
        let s = json(
            &format!("{}, {}", shaft(3), shaft(2)),
            r#", "couplings": [{}]"#,
        );
        let t = RotorSpec::from_json(&s).unwrap().topology();
        assert_eq!(t.node_dof, vec![0, 4, 8, 12, 12, 16, 20]);
        assert_eq!(t.n_dof, 24);
        assert_eq!(t.shaft_first_nodes, vec![0, 4]);
        let want = [0.0, 0.1, 0.2, 0.3, 0.3, 0.4, 0.5];
        assert!(
            t.positions
                .iter()
                .zip(want)
                .all(|(a, b)| (a - b).abs() < 1e-15),
            "{:?}",
            t.positions
        );
        assert_eq!(t.dof(6, 3), Some(23));
        assert_eq!(t.dof(7, 0), None);
        assert_eq!(t.dof(0, 4), None);
    }

    fn steel_shaft_warnings(density: f64, modulus: f64, d: f64, l: f64) -> Vec<Warning> {
        let m = Material {
            density,
            youngs_modulus: modulus,
            poisson_ratio: 0.3,
        };
        Shaft::from_elements(&[Element {
            length: l,
            outer_diameter: d,
            inner_diameter: 0.0,
            material: m,
        }])
        .warnings("shafts[0].")
    }

    #[test]
    fn plausibility_thresholds() {
        // steel, aluminium, a polymer tube and tungsten are plausible
        assert!(steel_shaft_warnings(7800.0, 206.7e9, 0.05, 0.1).is_empty());
        assert!(steel_shaft_warnings(2700.0, 70e9, 0.05, 0.1).is_empty());
        assert!(steel_shaft_warnings(19300.0, 400e9, 0.05, 0.1).is_empty());
        let tube = Material {
            density: 1200.0,
            youngs_modulus: 3e9,
            poisson_ratio: 0.35,
        };
        let e = Element {
            length: 0.1,
            outer_diameter: 0.05,
            inner_diameter: 0.04,
            material: tube,
        };
        assert!(Shaft::from_elements(&[e]).warnings("").is_empty());
        // E in GPa, density in g/cm^3, a shaft in mm
        let w = steel_shaft_warnings(7800.0, 206.7, 0.05, 0.1);
        assert_eq!(w.len(), 1);
        assert!(
            w[0].message.contains("E I") && w[0].message.contains("in Pa?"),
            "{}",
            w[0]
        );
        let w = steel_shaft_warnings(7.8, 206.7e9, 0.05, 0.1);
        assert!(
            w.len() == 1 && w[0].message.contains("mass per length"),
            "{w:?}"
        );
        let w = steel_shaft_warnings(7800.0, 206.7e9, 50.0, 100.0);
        assert!(w.len() == 1 && w[0].message.contains("mm?"), "{w:?}");
        assert_eq!(w[0].field, "shafts[0]");
        // a modulus in GPa on many elements: one warning naming them
        let gpa = Material {
            density: 7800.0,
            youngs_modulus: 206.7,
            poisson_ratio: 0.3,
        };
        let el = |d: f64| Element {
            length: 0.1,
            outer_diameter: d,
            inner_diameter: 0.0,
            material: gpa,
        };
        let steel = Element {
            material: Material {
                youngs_modulus: 206.7e9,
                ..gpa
            },
            ..el(0.05)
        };
        let w = Shaft::from_elements(&[el(0.05), el(0.05), el(0.04), steel, el(0.05)]).warnings("");
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].message
                .starts_with("elements 0-2, 4 (figures of the first): E I = "),
            "{}",
            w[0].message
        );
        assert_eq!(element_list(&[3]), "element 3");
    }

    #[test]
    fn rotor_warnings_length_ratio_and_coupling_offset() {
        let s = json(
            &format!("{}, {}", shaft(2), shaft(2)),
            &format!(
                r#", "couplings": [{{"radial_offset": 2e-4}}], "bearings": [{}, {}]"#,
                short(0),
                short(5).replace("\"length\": 0.01", "\"length\": 0.03")
            ),
        );
        let spec = RotorSpec::from_json(&s).unwrap();
        let w = spec.warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert_eq!(w[0].field, "bearings[1]");
        assert!(w[0].message.contains("L/D = 1.5"), "{}", w[0]);
        assert_eq!(w[1].field, "couplings[0].radial_offset");
        assert_eq!(spec.component_warnings().len(), 1);
        // equal bearings share one warning, listing them
        let long = |n: usize| short(n).replace("\"length\": 0.01", "\"length\": 0.03");
        let rotor = |b: [String; 3]| {
            RotorSpec::from_json(&json(
                &shaft(4),
                &format!(r#", "bearings": [{}]"#, b.join(", ")),
            ))
            .unwrap()
            .warnings()
        };
        let w = rotor([long(0), long(2), long(4)]);
        assert!(
            w.len() == 1 && w[0].field == "bearings[0-2]" && w[0].message.contains("L/D = 1.5"),
            "{w:?}"
        );
        let w = rotor([long(0), short(2), long(4)]);
        assert!(w.len() == 1 && w[0].field == "bearings[0, 2]", "{w:?}");
        assert_eq!(index_ranges(&[0, 1, 2, 4, 6, 7]), "0-2, 4, 6, 7");
    }

    const DAMPER: &str = r#"{"kind": "squeeze_film_damper", "node": 1, "radius": 0.035, "length": 0.02, "clearance": 5e-4, "viscosity": 0.1,
        "cavitation": "pi_film", "end_seal": {"seal": "open"}, "centring_spring": {"stiffness": 2.5e5, "preload_y": 54.5},
        "mr": {"turns": 15, "current": 1.0, "yield_law": "saturating", "yield_coefficient": 3.8e-6, "yield_saturation": 5e4,
               "circuit": {"gaps": 2, "pole_length": 0.008, "iron_length": 0.12, "iron_area_ratio": 0.6,
                           "iron": {"curve": "froehlich_kennelly", "relative_permeability": 1500, "saturation_polarization": 1.7},
                           "fluid": {"curve": "froehlich_kennelly", "relative_permeability": 5.5, "saturation_polarization": 0.9}}}}"#;

    #[test]
    fn damper_and_circuit_in_the_schema() {
        let s = json(
            &shaft(2),
            &format!(r#", "bearings": [{}, {DAMPER}]"#, short(0)),
        );
        let spec = RotorSpec::from_json(&s).unwrap();
        let BearingSpec::SqueezeFilmDamper(d) = &spec.bearings[1] else {
            panic!()
        };
        assert_eq!((d.node, d.mr.as_ref().unwrap().turns), (1, 15.0));
        assert_eq!(spec.bearings[1].kind(), "squeeze_film_damper");
        assert_eq!(spec.bearings[1].clearance(), Some(5e-4));
        let law = bearing::build(&spec.bearings[1]).unwrap().unwrap();
        assert!(law.is_current_driven() && law.nominal_current() == 1.0);
        // round trip through serde
        let back: RotorSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
        // errors carry the bearing's path
        let bad = DAMPER.replace(r#""pole_length": 0.008"#, r#""pole_length": 0.015"#);
        let (field, reason) = err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#)));
        assert_eq!(field, "bearings[0].mr.circuit.pole_length", "{reason}");
        let bad = DAMPER.replace(r#""stiffness": 2.5e5"#, r#""stiffness": -1"#);
        assert_eq!(
            err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#))).0,
            "bearings[0].centring_spring.stiffness"
        );
        let bad = DAMPER.replace(r#""seal": "open""#, r#""seal": "glued""#);
        let (field, reason) = err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#)));
        assert!(
            field.starts_with("bearings[0]") && reason.contains("glued"),
            "{field}: {reason}"
        );
        // a damper and a journal bearing may not share a node's DOFs
        let s = json(
            &shaft(2),
            &format!(r#", "bearings": [{}, {DAMPER}]"#, short(1)),
        );
        assert_eq!(err(&s).0, "bearings[1].node");
    }

    #[test]
    fn mr_bearing_with_a_circuit() {
        use crate::bearing::Bearing;
        let mr = r#"{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-4, "viscosity": 0.1, "current": 1.0,
            "yield_coefficient": 3.8e-6, "yield_law": "saturating", "yield_saturation": 5e4, "permeability": 0,
            "circuit": {"pole_length": 0.01, "fluid": {"curve": "linear", "relative_permeability": 5}}}"#;
        let spec =
            RotorSpec::from_json(&json(&shaft(2), &format!(r#", "bearings": [{mr}]"#))).unwrap();
        let BearingSpec::Mr(m) = &spec.bearings[0] else {
            panic!()
        };
        let circuit = m.circuit.clone().unwrap();
        let with = bearing::build(&spec.bearings[0]).unwrap().unwrap();
        let direct = bearing::mr::MrBearing::new(m)
            .unwrap()
            .with_circuit(&circuit)
            .unwrap();
        let paper = bearing::mr::MrBearing::new(&MrBearingSpec {
            circuit: None,
            ..m.clone()
        })
        .unwrap();
        let s = bearing::JournalState {
            x: 3e-5,
            y: -2e-5,
            vx: 1e-3,
            vy: 0.0,
        };
        assert_eq!(
            with.force(&s, 200.0).unwrap(),
            direct.force(&s, 200.0).unwrap()
        );
        assert_ne!(
            with.force(&s, 200.0).unwrap(),
            paper.force(&s, 200.0).unwrap()
        );
        let bad = mr.replace(r#""pole_length": 0.01"#, r#""pole_length": -0.01"#);
        assert_eq!(
            err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#))).0,
            "bearings[0].circuit.pole_length"
        );
        // without a circuit the model file does not mention one
        let plain: serde_json::Value = serde_json::to_value(&paper.spec).unwrap();
        assert!(plain.get("circuit").is_none());
    }
}
