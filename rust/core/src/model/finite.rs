//! The serialisable description of a finite-length film bearing (validated by the bearing
//! layer, which builds the film).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::bearings::{default_permeability, default_ratio, default_turns};
use super::{MmfConvention, YieldLawKind};

/// How the film ruptures where the full-film pressure would fall below ambient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Cavitation {
    /// Half-Sommerfeld / pi-film: solve the full film, set negative pressures to zero before
    /// integrating the force (as the short bearing does).
    Gumbel,
    /// Reynolds / Swift-Stieber: p >= 0 with zero pressure gradient at the free boundary (a linear
    /// complementarity problem). Default.
    #[default]
    Reynolds,
}

/// An axial supply groove: a strip of the film, over the full bearing length, held at the
/// supply pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AxialGroove {
    /// rad, angular position of the groove centre from +x towards +y (fixed in space)
    pub angle: f64,
    /// rad, angular width of the groove
    pub width: f64,
}

/// Magnetorheological film: the constitutive laws of the short MR bearing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FiniteMrSpec {
    /// A, coil current
    #[serde(default)]
    pub current: f64,
    /// number of coil turns
    #[serde(default = "default_turns")]
    pub turns: f64,
    /// mu_p / mu_f (paper: 20)
    #[serde(default = "default_ratio")]
    pub plastic_viscosity_ratio: f64,
    /// the yield law and its parameters, as for the short MR bearing
    #[serde(default)]
    pub yield_law: YieldLawKind,
    /// A of tau0 = A H^2 (Pa m^2/A^2), or of the power and saturating laws
    #[serde(default)]
    pub yield_coefficient: f64,
    /// n of the power law
    #[serde(default = "default_exponent")]
    pub yield_exponent: f64,
    /// tau_s of the saturating law, Pa
    #[serde(default)]
    pub yield_saturation: Option<f64>,
    /// magnetic permeability of the film mu_0 mu_r, H/m (magnetic pull; 0 disables it)
    #[serde(default = "default_permeability")]
    pub permeability: f64,
    #[serde(default)]
    pub mmf: MmfConvention,
}

fn default_exponent() -> f64 {
    2.0
}

impl FiniteMrSpec {
    /// The quadratic law tau0 = A H^2.
    pub fn quadratic(
        current: f64,
        turns: f64,
        ratio: f64,
        coefficient: f64,
        permeability: f64,
    ) -> Self {
        FiniteMrSpec {
            current,
            turns,
            plastic_viscosity_ratio: ratio,
            yield_law: YieldLawKind::Quadratic,
            yield_coefficient: coefficient,
            yield_exponent: 2.0,
            yield_saturation: None,
            permeability,
            mmf: MmfConvention::default(),
        }
    }
}

/// Precomputed force table for the time loop (plain Newtonian bearings only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// nodes in eccentricity ratio, graded towards the wall (uniform in -ln(1 - eps))
    #[serde(default = "default_table_eps")]
    pub eccentricity_points: usize,
    /// nodes in the angle between the eccentricity and the squeeze-wedge vector (periodic)
    #[serde(default = "default_table_angle")]
    pub angle_points: usize,
    /// largest tabulated eccentricity ratio; beyond it the film is solved directly
    #[serde(default = "default_table_eps_max")]
    pub max_eccentricity: f64,
}

fn default_table_eps() -> usize {
    56
}
fn default_table_angle() -> usize {
    96
}
fn default_table_eps_max() -> f64 {
    0.99
}

impl Default for TableSpec {
    fn default() -> Self {
        Self {
            eccentricity_points: default_table_eps(),
            angle_points: default_table_angle(),
            max_eccentricity: default_table_eps_max(),
        }
    }
}

/// Whether the film force is tabulated (model files: `"auto"`, `"off"` or a table of sizes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TableChoice {
    /// The default table whenever the film allows one: a Newtonian film without grooves (an MR
    /// film without yield stress and pull, i.e. no current, is Newtonian). Otherwise direct
    /// solves. Default.
    #[default]
    Auto,
    /// Solve the film at every evaluation.
    Off,
    /// A table of these sizes (the film must allow one, else a model error).
    Table(TableSpec),
}

impl Serialize for TableChoice {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            TableChoice::Auto => s.serialize_str("auto"),
            TableChoice::Off => s.serialize_str("off"),
            TableChoice::Table(t) => t.serialize(s),
        }
    }
}

/// `"auto"`, `"off"` or a table.
impl JsonSchema for TableChoice {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "TableChoice".into()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let table = g.subschema_for::<TableSpec>();
        schemars::json_schema!({"anyOf": [{"type": "string", "enum": ["auto", "off"]}, table]})
    }
}

impl<'de> Deserialize<'de> for TableChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = TableChoice;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(r#""auto", "off" or a table {eccentricity_points, angle_points, max_eccentricity}"#)
            }
            fn visit_str<E: serde::de::Error>(
                self,
                v: &str,
            ) -> std::result::Result<TableChoice, E> {
                match v {
                    "auto" => Ok(TableChoice::Auto),
                    "off" => Ok(TableChoice::Off),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                a: A,
            ) -> std::result::Result<TableChoice, A::Error> {
                TableSpec::deserialize(serde::de::value::MapAccessDeserializer::new(a))
                    .map(TableChoice::Table)
            }
        }
        d.deserialize_any(V)
    }
}

pub(crate) fn default_n_theta() -> usize {
    72
}
pub(crate) fn default_n_z() -> usize {
    24
}

/// Finite-length 360-degree journal bearing: the Reynolds equation on (theta, z) with wedge and
/// squeeze terms, Newtonian or MR film, Gumbel or Reynolds cavitation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FiniteBearingSpec {
    pub node: usize,
    /// m (journal radius)
    pub radius: f64,
    /// m (axial length)
    pub length: f64,
    /// m (radial clearance)
    pub clearance: f64,
    /// Pa s (Newtonian viscosity; for an MR film the post-yield viscosity mu_f)
    pub viscosity: f64,
    /// cells around the bearing
    #[serde(default = "default_n_theta")]
    pub n_theta: usize,
    /// axial intervals over the full length (even: the symmetric half is solved)
    #[serde(default = "default_n_z")]
    pub n_z: usize,
    #[serde(default)]
    pub cavitation: Cavitation,
    /// axial supply grooves (fixed in space)
    #[serde(default)]
    pub grooves: Vec<AxialGroove>,
    /// Pa, gauge pressure in the grooves
    #[serde(default)]
    pub supply_pressure: f64,
    /// MR film parameters; `None` for a Newtonian film
    #[serde(default)]
    pub mr: Option<FiniteMrSpec>,
    /// force table: `"auto"` (default) tabulates a plain Newtonian film, `"off"` solves the
    /// film at every evaluation, a [`TableSpec`] sets the table's size
    #[serde(default)]
    pub table: TableChoice,
    /// support mass the housing sits on (None: ground): the film acts on the journal's motion
    /// relative to it, and opposite on it
    #[serde(default)]
    pub support: Option<usize>,
}
