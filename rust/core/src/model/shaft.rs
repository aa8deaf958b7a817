//! Shafts: the material, per-element values, the elements and their validation and plausibility
//! warnings.

use std::fmt;
use std::marker::PhantomData;

use schemars::JsonSchema;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, IntoDeserializer};
use serde::{Deserialize, Deserializer, Serialize};

use super::section::{layer_section, section};
use super::{
    non_negative, positive, ElementOptions, Layer, LayerSection, ShearCoefficient, Span, Warning,
};
use crate::error::{show, Error, Result};

/// Isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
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
    pub(super) fn check_len(&self, n: usize, field: &str) -> Result<()> {
        self.check_count(n, field, "element")
    }

    /// Check that a list has `n` values, one per `unit` ("element", "speed").
    pub(super) fn check_count(&self, n: usize, field: &str, unit: &str) -> Result<()> {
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
    pub(super) fn entries<'a>(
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

/// The one value or the list of values (inlined where it is used).
impl<T: JsonSchema> JsonSchema for PerElement<T> {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("PerElement_{}", T::schema_name()).into()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let one = g.subschema_for::<T>();
        schemars::json_schema!({"anyOf": [one, {"type": "array", "items": one}]})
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
    let s = layer_section(layer, length, true);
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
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
    /// None (null, the default as the model file and the Python model write it): Cowper's
    /// formula for every element
    #[serde(default)]
    #[schemars(extend("default" = null))]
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
            let s = section(e);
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
pub(super) fn element_list(elements: &[usize]) -> String {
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
pub(crate) fn index_ranges(elements: &[usize]) -> String {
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
